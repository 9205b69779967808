"""Processes loading the compiled kernels together on a cold cache: do any crash?

    python tools/cache_race.py [--rounds 12] [--processes 8] [--slow 0.3] [--no-lock]

numba's cache is not safe for processes that write it at once (numba issue 4807), so
``kernels.compiled`` holds a lock while it compiles or loads a kernel. Each round copies
the package to a fresh temporary folder (its cache beside the modules is then cold),
starts ``--processes`` processes that each load every kernel (in an order of their own),
then checks every kernel against its plain-Python twin in one more process. ``--slow``
sleeps that long inside numba's cache-index save to widen its read-modify-write window
(without it the window is microseconds and crashes are rare); ``--no-lock`` runs the
processes without the lock, to see what it prevents. Prints the crashed processes and
wrong checks per round and in all (docs/RESULTS.md, session 11). Needs numba.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

LOADER = """
import contextlib, random, sys, time
import numba.core.caching as caching
from cslam_game.core import kernels
seed, slow, lock = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3] == "lock"
save = caching.IndexDataCacheFile._save_index
def slowed(self, overloads):
    time.sleep(slow)
    save(self, overloads)
caching.IndexDataCacheFile._save_index = slowed
if not lock:
    kernels._cache_lock = contextlib.nullcontext
names = ["bfs_to_yellow", "packed", "pairs_reaching", "clean_overlap", "clean_overlaps"]
random.Random(seed).shuffle(names)
for name in names:
    kernels.compiled(name)
"""

CHECK = """
import numpy as np
from cslam_game.core import kernels
from cslam_game.core.merging import AGREES, CONFLICTS
rng, wrong = np.random.default_rng(0), set()
one, many = kernels.compiled("clean_overlap"), kernels.compiled("clean_overlaps")
pack, pairs = kernels.compiled("packed"), kernels.compiled("pairs_reaching")
search = kernels.compiled("bfs_to_yellow")
for _ in range(50):
    a, b = (rng.integers(0, 6, (7, 9)).astype(np.uint8) for _ in range(2))
    for x in (a, a[:, 1:]):
        for y in (b, b[:, 1:]):
            if one(x, y, CONFLICTS, AGREES) != kernels.clean_overlap_py(x, y, CONFLICTS, AGREES):
                wrong.add("clean_overlap")
    offsets, corner = rng.integers(-3, 4, (5, 2)), np.zeros(2, np.int64)
    args = (a, b, corner, corner, offsets, CONFLICTS, AGREES)
    if not np.array_equal(many(*args), kernels.clean_overlaps_py(*args)):
        wrong.add("clean_overlaps")
    cells = rng.integers(-2, 10, (4, 25)).astype(np.int8)
    packed = pack(cells, 4)
    if not np.array_equal(packed, kernels.packed_py(cells, 4)):
        wrong.add("packed")
    got, want = pairs(packed, packed, 4, 3), kernels.pairs_reaching_py(packed, packed, 4, 3)
    if not all(np.array_equal(g, w) for g, w in zip(got, want)):
        wrong.add("pairs_reaching")
    walled = np.ones((7, 7), np.uint8)  # (a padded grid: the search reads no bounds)
    walled[1:-1, 1:-1] = rng.integers(0, 2, (5, 5))
    blocked = walled.ravel()
    starts, yellow = np.array([24], np.int64), np.flatnonzero(blocked == 0).astype(np.int64)
    blocked[24] = 0
    got = search(blocked, 7, starts, yellow)
    want = kernels.bfs_to_yellow_py(blocked, 7, starts, yellow)
    if not all(np.array_equal(g, w) for g, w in zip(got, want)):
        wrong.add("bfs_to_yellow")
print(" ".join(sorted(wrong)))
"""


def one_round(processes: int, slow: float, lock: bool) -> tuple[int, list[str]]:
    """(processes that crashed, kernels the check found wrong) for one cold cache."""
    with tempfile.TemporaryDirectory(prefix="cslam-cache-race-") as folder:
        shutil.copytree(ROOT / "cslam_game", Path(folder) / "cslam_game",
                        ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
        env = dict(os.environ, PYTHONPATH=folder, TMPDIR=folder)  # (the lock file goes too)
        env.pop("CSLAM_NO_NUMBA", None)
        started = [
            subprocess.Popen(
                [
                    sys.executable,
                    "-W",
                    "ignore",
                    "-c",
                    LOADER,
                    str(k),
                    str(slow),
                    "lock" if lock else "none",
                ],
                env=env,
                cwd=folder,  # (``-c`` puts the working folder first on the path)
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )  # fmt: skip
            for k in range(processes)
        ]
        crashed = sum(process.wait() != 0 for process in started)
        check = subprocess.run(
            [sys.executable, "-W", "ignore", "-c", CHECK],
            env=env,
            cwd=folder,
            capture_output=True,
            text=True,
        )
        wrong = check.stdout.split() if check.returncode == 0 else ["(the check crashed)"]
        return crashed, wrong


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=12, help="cold caches to try (default 12)")
    p.add_argument("--processes", type=int, default=8, help="processes a round (default 8)")
    p.add_argument(
        "--slow", type=float, default=0.3, help="seconds slept in numba's index save (0: none)"
    )
    p.add_argument("--no-lock", action="store_true", help="load without the kernels' lock")
    args = p.parse_args()
    crashed = wrong = 0
    for k in range(args.rounds):
        dead, bad = one_round(args.processes, args.slow, not args.no_lock)
        crashed, wrong = crashed + dead, wrong + bool(bad)
        bad = " ".join(bad) or "none"
        print(f"round {k + 1}: {dead} of {args.processes} processes crashed; wrong: {bad}")
    lock = "without" if args.no_lock else "with"
    print(f"{lock} the lock: {crashed} of {args.rounds * args.processes} processes crashed, "
          f"{wrong} of {args.rounds} checks found a wrong kernel")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
