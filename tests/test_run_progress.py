"""``cslam run`` on a terminal: a progress bar for long runs, --quiet hides only the bar,
Ctrl-C stops between two steps with the result so far."""

from __future__ import annotations

import io
import os
import signal
import threading

import numpy as np
import pytest
from rich.console import Console

from cslam_game import SimConfig
from cslam_game.cli.interrupt import Stop
from cslam_game.cli.progress import RunProgress, explored_share, run_steps
from cslam_game.core.local_map import YELLOW
from cslam_game.core.simulation import Simulation
from tests.helpers import run_cli

CONFIG = SimConfig(map="maze61", robots=3)


def terminal() -> tuple[Console, io.StringIO]:
    buffer = io.StringIO()
    return Console(file=buffer, force_terminal=True, width=160), buffer


def share_by_hand(sim: Simulation) -> float:
    best = 0
    for group in sim.groups:
        grid = group.map.grid
        known = sum(
            1
            for i in range(grid.shape[0])
            for j in range(grid.shape[1])
            if grid[i, j] == YELLOW or grid[i, j] >= 0
        )
        best = max(best, known)
    return best / int(np.count_nonzero(sim.world.free))


class StopAfter(RunProgress):
    """A bar that asks to stop after ``steps`` steps (as a Ctrl-C would)."""

    def __init__(self, console, stop: Stop, steps: int):
        super().__init__(console, after_s=0)
        self.stop_, self.steps = stop, steps
        self.shares: list[tuple[float, float]] = []

    def update(self, sim, force=False):
        super().update(sim, force=True)
        self.shares.append((explored_share(sim), share_by_hand(sim)))
        if sim.step_count == self.steps:
            self.stop_.signum = signal.SIGINT


def test_the_bar_shows_step_share_groups_and_merges():
    console, buffer = terminal()
    stop = Stop()
    bar = StopAfter(console, stop, steps=40)
    sim = Simulation(CONFIG)
    run_steps(sim, stop, bar)
    text = buffer.getvalue()
    assert bar.shown and "maze61" in text and "step 40" in text
    assert f"{len(sim.groups)} groups left, {len(sim.merges)} merges" in text
    for fast, slow in bar.shares:  # the share the bar shows, against plain loops
        assert fast == pytest.approx(slow)
    assert 0 < bar.shares[-1][0] < 1


def test_a_stop_ends_between_steps_with_the_result_so_far():
    stop = Stop()
    sim = Simulation(CONFIG)
    run_steps(sim, stop, StopAfter(terminal()[0], stop, steps=25))
    assert sim.step_count == 25 and not sim.finished
    same = Simulation(CONFIG)
    for _ in range(25):
        same.step()
    got, want = sim.result().to_dict(), same.result().to_dict()
    for timing in ("elapsed_s", "match_s"):
        del got[timing], want[timing]
    assert got == want


def test_short_runs_show_no_bar_and_the_share_ends_at_one():
    console, buffer = terminal()
    bar = RunProgress(console)  # appears after 2 s; map1 takes milliseconds
    sim = Simulation(SimConfig())
    run_steps(sim, Stop(), bar)
    assert sim.explored and not bar.shown and buffer.getvalue() == ""
    assert explored_share(sim) == 1.0 == share_by_hand(sim)


def test_quiet_keeps_the_summary_and_the_json(capsys):
    code, out, err = run_cli(capsys, "run", "--quiet")
    assert code == 0 and "explored in 46 steps" in out and err == ""
    code, out, _ = run_cli(capsys, "run", "--quiet", "--json")
    assert code == 0 and out.startswith("{") and '"steps": 46' in out


def test_one_signal_waits_for_the_step_a_second_stops_at_once():
    before = signal.getsignal(signal.SIGINT)  # SIG_IGN when pytest runs as a background job
    with Stop() as stop:
        os.kill(os.getpid(), signal.SIGINT)
        assert stop.requested and stop.exit_code == 130  # no KeyboardInterrupt yet
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGTERM)
        assert stop.exit_code == 143
    assert signal.getsignal(signal.SIGINT) is before  # restored


def _read_all(fd: int) -> None:
    try:
        while os.read(fd, 4096):
            pass
    except OSError:  # the terminal closed
        pass


def test_on_a_real_terminal_the_bar_appears_and_ctrl_c_prints_the_result():
    """End to end: stderr on a pseudo-terminal, a long run, Ctrl-C after the bar showed."""
    import pty
    import subprocess
    import sys
    import time
    from pathlib import Path

    repo = Path(__file__).resolve().parents[1]
    main_end, term_end = pty.openpty()
    proc = subprocess.Popen(
        [sys.executable, "-m", "cslam_game.cli", "run", "--map", "maze121", "--robots", "50",
         "--strategy", "coordinated"],
        env={**os.environ, "PYTHONPATH": str(repo), "COLUMNS": "160"},
        stdout=subprocess.PIPE, stderr=term_end, text=True,
    )  # fmt: skip
    os.close(term_end)
    seen, deadline = b"", time.monotonic() + 30
    try:
        while b"groups left" not in seen and time.monotonic() < deadline:
            seen += os.read(main_end, 4096)
        assert b"groups left" in seen and b"step " in seen and b"merges" in seen
        drain = threading.Thread(target=_read_all, args=(main_end,), daemon=True)
        drain.start()  # a full terminal buffer must not block the child's last writes
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        proc.kill()
        os.close(main_end)
    assert proc.returncode == 130
    assert out.startswith("maze121: 6400 free cells, 50 robots") and "interrupted" in out
