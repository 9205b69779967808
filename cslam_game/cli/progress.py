"""``cslam run``'s progress bar: shown on a terminal once a run has taken ~2 s.

Short runs (the thesis's maps take milliseconds) print nothing extra; a long
one shows the step, the explored share, the groups left and the merges so far,
on stderr, so stdout stays the summary or the JSON alone.
"""

from __future__ import annotations

import time

import numpy as np

from ..core.local_map import free_mask
from ..core.simulation import Simulation
from .interrupt import Stop

SHOW_AFTER_S = 2.0  #: a run shorter than this shows no bar
REFRESH_S = 0.1  #: the bar's fields are recomputed at most this often


def explored_share(sim: Simulation) -> float:
    """Free cells the best-informed group knows, as a share of the map's free cells
    (1.0 when the run ends explored)."""
    free = sim.world.free_cells
    known = max(int(np.count_nonzero(free_mask(g.map.grid))) for g in sim.groups)
    return min(1.0, known / free) if free else 1.0


class RunProgress:
    """A rich bar on ``console`` (stderr), started after ``after_s`` seconds of running."""

    def __init__(self, console, after_s: float = SHOW_AFTER_S):
        self.console, self.after_s = console, after_s
        self.bar = self.task = None
        self.shown = False  #: the bar appeared at least once (for tests)
        self._t0 = time.perf_counter()
        self._last = 0.0

    def update(self, sim: Simulation, force: bool = False) -> None:
        now = time.perf_counter()
        if now - self._t0 < self.after_s or (not force and now - self._last < REFRESH_S):
            return
        self._last = now
        if self.bar is None:
            self._start(sim)
        seconds = int(now - self._t0)
        fields = {
            "elapsed": f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}",
            "step": sim.step_count,
            "groups": len(sim.groups),
            "merges": len(sim.merges),
        }
        self.bar.update(self.task, completed=explored_share(sim) * 100, **fields)

    def _start(self, sim: Simulation) -> None:
        from rich.progress import (
            BarColumn,
            Progress,
            TaskProgressColumn,
            TextColumn,
        )

        self.bar = Progress(
            TextColumn("[bold]{task.description}"),
            TextColumn("step {task.fields[step]}"),
            BarColumn(),
            TaskProgressColumn(),
            TextColumn("explored, {task.fields[groups]} groups left, {task.fields[merges]} merges"),
            TextColumn("{task.fields[elapsed]}"),  # since the run began, not the bar
            console=self.console,
            transient=True,  # the summary that follows is what stays on screen
        )
        self.bar.start()
        self.task = self.bar.add_task(
            sim.world.name, total=100, step=0, groups=0, merges=0, elapsed=""
        )
        self.shown = True

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def run_steps(sim: Simulation, stop: Stop, progress: RunProgress | None = None) -> None:
    """Step ``sim`` to its end, or until ``stop`` is requested (between two steps)."""
    try:
        while not sim.finished and not stop.requested:
            sim.step()
            if progress is not None:
                progress.update(sim)
    finally:
        if progress is not None:
            progress.stop()
