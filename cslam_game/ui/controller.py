"""The game's state and commands, without a window: the run, its speed, what the log says.

``Controller`` owns the simulation (through a runner), the shown snapshot,
the highlights of recent merges, the banner and the log. ``App`` (``app.py``)
adds the window, the widgets and the drawing on top; tests drive either.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..config import SimConfig
from ..core.simulation import Simulation
from ..errors import CslamError
from ..wording import counted
from . import gamelog, palette
from .gamelog import GameLog
from .runner import UNLIMITED, SyncRunner, ThreadRunner
from .snapshot import MergeEvent, Snapshot
from .stats import MatchStats, ThreadedStats

#: steps per second; None: as fast as it can
SPEEDS: tuple[int | None, ...] = (1, 2, 5, 10, 20, 50, 100, 200, 500, None)
START_SPEED = 3  #: 10 steps per second
FLASH_S = 2.5  #: how long a merge's matched windows stay highlighted
BANNER_S = 6.0
FRAME_BUDGET_S = 0.012  #: stepping time per frame when stepping in the caller
#: the status bar's best-match percentages are refreshed at most this often (they are costly)
STATS_PERIOD_S = 0.25


@dataclass
class Flash:
    event: MergeEvent
    until: float


@dataclass
class Banner:
    message: str
    error: bool
    until: float


class Controller:
    """The run and the commands on it; ``update`` advances the game clock."""

    def __init__(self, config: SimConfig, *, threaded: bool = False):
        self.config = config
        sim = Simulation(config)
        self.runner = ThreadRunner(sim) if threaded else SyncRunner(sim)
        self.stats = ThreadedStats() if threaded else MatchStats()
        self.paused = True
        self.autoplay = True  #: False in headless mode: steps are asked for one by one
        self.speed_index = START_SPEED
        self.running = True
        self.fps = 0.0
        self.now = 0.0
        self.banner: Banner | None = None
        self.flashes: list[Flash] = []
        self.log = GameLog()
        self.place_next = 0
        self._credit = 0.0
        self._stats_at = -1.0
        self._finished_logged = False
        self._undone_logged = 0  #: entries of the snapshot's ``undone`` already in the log
        self.snapshot: Snapshot = self.runner.poll()
        self._log_start()

    # -- the clock ------------------------------------------------------------------

    def update(self, dt: float) -> None:
        """Advance ``dt`` seconds: ask for steps at the chosen speed, take the results."""
        self.now += dt
        self._ask_for_steps(dt)
        budget = (
            FRAME_BUDGET_S if self.speed is None or isinstance(self.runner, ThreadRunner) else None
        )
        self.snapshot = self.runner.poll(budget if self.autoplay else None)
        for event in self.runner.take_events():
            self._on_merge(event)
        self._log_undone()
        if self.snapshot.finished and not self._finished_logged:
            self._on_finished()
        if not self.autoplay or self.now - self._stats_at >= STATS_PERIOD_S:
            self._stats_at = self.now
            self.stats.refresh(self.snapshot, None if not self.autoplay else 0.004)
        self.flashes = [f for f in self.flashes if f.until > self.now]
        if self.banner and self.banner.until <= self.now:
            self.banner = None

    def _ask_for_steps(self, dt: float) -> None:
        if not self.autoplay:
            return
        if self.paused or self.snapshot.finished:
            self._credit = 0.0
            return  # a single step asked for by Right / S stays pending
        if self.speed is None:
            self.runner.request(UNLIMITED)
            return
        self._credit = min(self._credit + self.speed * dt, max(1.0, self.speed / 4))
        whole = int(self._credit)
        if whole and not self.runner.busy:
            self.runner.request(whole)
            self._credit -= whole

    @property
    def speed(self) -> int | None:
        return SPEEDS[self.speed_index]

    def state_word(self) -> str:
        if self.snapshot.finished:
            return "finished"
        return "paused" if self.paused else "running"

    # -- what happened ------------------------------------------------------------------

    def _on_merge(self, event: MergeEvent) -> None:
        self.flashes.append(Flash(event, self.now + FLASH_S))
        self.log.add(*gamelog.merge_line(event.record))

    def _log_undone(self) -> None:
        """One line per merge the guard undid since the last look, in the "wrong" colour."""
        shot = self.snapshot
        for index, step in shot.undone[self._undone_logged :]:
            self.log.add(*gamelog.undone_line(shot.merges[index], step))
        self._undone_logged = len(shot.undone)

    def _on_finished(self) -> None:
        self._finished_logged = True
        shot = self.snapshot
        if shot.explored:
            self.add_log(f"finished: explored in {shot.step} steps", palette.FINISHED)
        else:
            self.add_log(
                f"stopped at the step cap ({shot.step}): not explored", palette.MATCH_WRONG
            )

    def add_log(self, line: str, colour=palette.TEXT) -> None:
        self.log.add(line, colour)

    def _log_start(self) -> None:
        """Log the run's settings, once for a series of restarts at step 0 (placing robots)."""
        c = self.config
        line = f"start: {counted(c.robots, 'robot')}, WS {c.ws}, AP {c.ap:g}, seed {c.seed}"
        if self.log and self.log[-1][0] == line:
            return
        self.add_log(line, palette.TEXT_DIM)

    def show_banner(self, message: str, error: bool = True) -> None:
        self.banner = Banner(message, error, self.now + BANNER_S)

    # -- commands -------------------------------------------------------------------

    def toggle_pause(self) -> None:
        self.paused = not self.paused
        if self.paused:
            self.runner.request(0)  # stop at once, even at full speed in the worker

    def step_once(self) -> None:
        if self.paused and not self.snapshot.finished:
            self.runner.request(1)

    def restart(self, config: SimConfig | None = None) -> bool:
        """Start the run again (with ``config`` if given); an error leaves the current run."""
        config = self.config if config is None else config
        try:
            sim = Simulation(config)
        except CslamError as err:
            self.show_banner(str(err))
            return False
        self.config = config
        self.runner.restart(sim)
        self.stats.reset()
        self.snapshot = self.runner.poll()
        self.flashes.clear()
        self._credit = 0.0
        self._finished_logged = False
        self._undone_logged = 0
        self.place_next = 0 if config.starts is None else self.place_next
        self._log_start()
        return True

    def new_starts(self) -> None:
        self.restart(self.config.replace(seed=self.config.seed + 1, starts=None))

    def faster(self) -> None:
        self.speed_index = min(self.speed_index + 1, len(SPEEDS) - 1)

    def slower(self) -> None:
        self.speed_index = max(self.speed_index - 1, 0)

    def quit(self) -> None:
        self.running = False

    def close(self) -> None:
        self.runner.close()
        if isinstance(self.stats, ThreadedStats):
            self.stats.close()
