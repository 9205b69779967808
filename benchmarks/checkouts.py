"""Same-run comparisons: run a script of this checkout with another checkout's code.

The benchmarks and ``tools/compare_speed.py`` time the code before a change (a
read-only checkout) against this one, one configuration right after the other, so
the ratio shares the machine's noise. Each side is a subprocess of the same script
with ``PYTHONPATH`` (and the working folder) at its checkout. Maps that only this
checkout can make (perfect mazes) are written to files first, which every checkout
reads.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAZES = Path(tempfile.gettempdir()) / "cslam-bench-mazes"


def run_with(checkout: str, script: str, args: list[str], stdin: str | None = None) -> list[str]:
    """The script's output lines, run with ``checkout``'s cslam_game; raises
    ``RuntimeError`` with the last line of its stderr when it fails."""
    proc = subprocess.run(
        [sys.executable, script, *args],
        input=stdin,
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=checkout),
        cwd=checkout,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError((proc.stderr.strip().splitlines() or ["?"])[-1])
    return proc.stdout.splitlines()


def worker_result(checkout: str, script: str, spec: dict) -> dict:
    """One ``--worker SPEC`` run's JSON (its last line), or ``{"error": ...}``."""
    try:
        return json.loads(run_with(checkout, script, ["--worker", json.dumps(spec)])[-1])
    except RuntimeError as err:
        return {"error": str(err)}


def maze_file(side: int, seed: int = 0) -> str:
    """A ``side`` x ``side`` perfect maze (``cslam maps generate --perfect``, this
    checkout), written once to a map file any checkout can load."""
    sys.path.insert(0, str(ROOT))
    from cslam_game.core.mapfile import perfect_maze, write_map

    path = MAZES / f"perfect{side}_{seed}.txt"
    if not path.exists():
        MAZES.mkdir(parents=True, exist_ok=True)
        part = path.with_name(f"{path.stem}.{os.getpid()}.txt")
        made_by = f"cslam maps generate --size {side} --perfect --seed {seed}"
        write_map(perfect_maze(side, seed), part, made_by)
        part.replace(path)
    return str(path)
