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
from .timeline import MERGE, History

#: steps per second; None: as fast as it can
SPEEDS: tuple[int | None, ...] = (1, 2, 5, 10, 20, 50, 100, 200, 500, None)
START_SPEED = 3  #: 10 steps per second
FLASH_S = 2.5  #: how long a merge's matched windows stay highlighted while running
#: a still picture highlights the merges of this many steps up to the shown one, so the
#: picture of a step is the same reached forward or backward (DECISIONS, time travel)
FLASH_STEPS = 10
#: refusals whose cells a picture marks at most (the newest): a large swarm refuses
#: hundreds of alignments a step, and marking them all would bury the maps
MAX_MARKED = 6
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
        #: the step shown when looking at the past; None: the newest step (the run's head)
        self.cursor: int | None = None
        self.pause_at_merge = False  #: M: pause at every merge
        self._stop_at_event = False  #: ]: running on to the next event
        self._credit = 0.0
        self._stats_at = -1.0
        self._finished_logged = False
        self._undone_logged = 0  #: entries of the snapshot's ``undone`` already in the log
        self._refusals_logged = 0
        self._seen_events = 0  #: history events already looked at for M and ]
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
        head = self.runner.poll(budget if self.autoplay else None)
        events = self.runner.take_events()
        for event in events:
            self._on_merge(event)
        self.snapshot = head
        self._log_undone()
        self._log_refusals()
        if head.finished and not self._finished_logged:
            self._on_finished()
        self._pause_at_events(events, head)
        if self.cursor is not None:
            self.snapshot = self.history.at(self.cursor)
        if not self.autoplay or self.now - self._stats_at >= STATS_PERIOD_S:
            self._stats_at = self.now
            self.stats.refresh(self.snapshot, None if not self.autoplay else 0.004)
        self.flashes = [f for f in self.flashes if f.until > self.now]
        if self.banner and self.banner.until <= self.now:
            self.banner = None

    def _ask_for_steps(self, dt: float) -> None:
        if not self.autoplay:
            return
        if self.paused or (self.cursor is None and self.snapshot.finished):
            self._credit = 0.0
            return  # a single step asked for by Right / S stays pending
        if self.speed is None:
            if self.cursor is not None:
                self._replay(self.history.head)
            else:
                self.runner.request(UNLIMITED)
            return
        self._credit = min(self._credit + self.speed * dt, max(1.0, self.speed / 4))
        whole = int(self._credit)
        if whole and self.cursor is not None:
            self._credit -= whole
            self._replay(self.cursor + whole)
        elif whole and not self.runner.busy:
            self.runner.request(whole)
            self._credit -= whole

    def _replay(self, step: int) -> None:
        """Running while looking at the past: move through the recorded steps (the same run),
        stopping at a merge if asked; at the head the run goes on live."""
        if self.pause_at_merge or self._stop_at_event:
            event = self.history.event_after(self.cursor)
            kinds = None if self._stop_at_event else (MERGE,)
            while event is not None and kinds is not None and event.kind not in kinds:
                event = self.history.event_after(event.step)
            if event is not None and event.step <= step:
                self._show_step(event.step)
                self._halt()
                self._say_merge_pause(event)
                return
        self._show_step(step)

    def shown_refusals(self) -> list:
        """The refusals whose conflicting cells this picture marks: those first refused in
        the last FLASH_STEPS steps up to the shown one (like a merge's windows)."""
        shot = self.snapshot
        out = []
        for rec in reversed(shot.refusals):
            if rec.step <= shot.step - FLASH_STEPS or len(out) == MAX_MARKED:
                break
            out.append(rec)
        return out[::-1]

    def _pause_at_events(self, events: list[MergeEvent], head: Snapshot) -> None:
        """M (pause at every merge) and ] (run to the next event): stop on the event's step.

        The worker may have gone a step or two further before it heard; the picture goes
        back to the event's step, which the history holds.
        """
        if self.cursor is not None or not (self.pause_at_merge or self._stop_at_event):
            return
        before = self._seen_events
        self._seen_events = len(self.history.events)
        new = self.history.events[before:]
        if not self._stop_at_event:
            new = [e for e in new if e.kind == MERGE]
        if new and not self.paused:
            self._halt()
            self._say_merge_pause(new[0])
            if new[0].step < head.step:
                self.cursor = new[0].step

    def _say_merge_pause(self, event: MergeEvent) -> None:
        """Why the run stopped, when M stopped it at a merge (a stop asked for by ] needs
        no word)."""
        if self.pause_at_merge and event.kind == MERGE:
            self.show_banner(
                f"paused at the merge of step {event.step} (M: pause at every merge)", error=False
            )

    def _halt(self) -> None:
        self._stop_at_event = False
        if not self.paused:
            self.toggle_pause()

    @property
    def history(self) -> History:
        return self.runner.history

    @property
    def head_step(self) -> int:
        return self.history.head

    @property
    def speed(self) -> int | None:
        return SPEEDS[self.speed_index]

    def state_word(self) -> str:
        if self.snapshot.finished:
            return "finished"
        if self.cursor is not None:
            return "replay" if not self.paused else "past"
        return "paused" if self.paused else "running"

    def shown_flashes(self) -> list[MergeEvent]:
        """The merges whose matched windows this picture highlights, oldest first.

        A still picture (paused, or looking at the past) shows the merges of the last
        FLASH_STEPS steps: a function of the step alone. While running, a merge also
        stays for FLASH_S seconds, so it can be seen at full speed.
        """
        step = self.snapshot.step
        events = self.history.merges_between(step - FLASH_STEPS + 1, step)
        if self.cursor is None and not self.paused:
            shown = {id(e) for e in events}
            events += [f.event for f in self.flashes if id(f.event) not in shown]
        return events

    # -- what happened ------------------------------------------------------------------

    def _on_merge(self, event: MergeEvent) -> None:
        self.flashes.append(Flash(event, self.now + FLASH_S))
        number = merge_number(self.runner.snapshot, event)
        self.log.add(*gamelog.merge_line(event.record, number), step=event.record.step)

    def _log_undone(self) -> None:
        """One line per merge the guard undid since the last look, in the "wrong" colour."""
        shot = self.snapshot
        for index, step in shot.undone[self._undone_logged :]:
            self.log.add(*gamelog.undone_line(shot.merges[index], step), step=step)
        self._undone_logged = len(shot.undone)

    def _log_refusals(self) -> None:
        """One line per refused alignment, the step it was first refused (up to
        ``gamelog.REFUSALS_PER_STEP`` a step, the rest counted)."""
        shot = self.snapshot
        for rec in shot.refusal_list[self._refusals_logged : shot.refusal_count]:
            self.log.add_refusal(*gamelog.refusal_line(rec), step=rec.step)
        self._refusals_logged = shot.refusal_count

    def _on_finished(self) -> None:
        self._finished_logged = True
        shot = self.snapshot
        if shot.explored:
            line, colour = f"finished: explored in {counted(shot.step, 'step')}", palette.FINISHED
        elif shot.stalled:
            line = f"stalled at step {shot.step}: no map gains knowledge any more"
            colour = palette.MATCH_WRONG
        else:
            line = f"stopped at the step cap ({shot.step}): not explored"
            colour = palette.MATCH_WRONG
        self.log.add(line, colour, step=shot.step)
        if shot.ending:
            good = shot.ending.startswith("success")
            self.log.add(
                shot.ending, palette.FINISHED if good else palette.MATCH_WRONG, step=shot.step
            )

    def add_log(self, line: str, colour=palette.TEXT) -> None:
        self.log.add(line, colour, step=self.snapshot.step)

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
        else:
            self._seen_events = len(self.history.events)

    def step_once(self) -> None:
        """One step forward: through the recorded past, then live."""
        if not self.paused:
            return
        if self.cursor is not None:
            self._show_step(self.cursor + 1)
        elif not self.snapshot.finished:
            self.runner.request(1)

    # -- time travel ------------------------------------------------------------------

    def _show_step(self, step: int) -> None:
        """Look at ``step`` (clamped to the recorded steps); the head means live again."""
        step = max(0, step)
        self.cursor = None if step >= self.head_step else step
        self.snapshot = self.history.at(step) if self.cursor is not None else self.runner.poll()
        self.flashes = [f for f in self.flashes if f.event.record.step <= self.snapshot.step]

    def _pause_for_travel(self) -> None:
        if not self.paused:
            self.toggle_pause()
        self._stop_at_event = False

    def step_back(self) -> None:
        """Left / B: back one step (pauses)."""
        self._pause_for_travel()
        self._show_step(self.snapshot.step - 1)

    def to_start(self) -> None:
        """Home: back to step 0 (pauses)."""
        self._pause_for_travel()
        self._show_step(0)

    def jump_to(self, step: int) -> None:
        """A click on the timeline: show that step (pauses)."""
        self._pause_for_travel()
        self._show_step(step)

    def previous_event(self) -> None:
        """[: the step of the newest merge, refusal or undo before the shown step."""
        self._pause_for_travel()
        event = self.history.event_before(self.snapshot.step)
        self._show_step(event.step if event is not None else 0)

    def next_event(self) -> None:
        """]: the next recorded event; past the last one, run on until the next happens."""
        event = self.history.event_after(self.snapshot.step)
        if event is not None:
            self._pause_for_travel()
            self._show_step(event.step)
        elif not self.snapshot.finished or self.cursor is not None:
            self._show_step(self.head_step)
            self._stop_at_event = True
            self._seen_events = len(self.history.events)
            if self.paused:
                self.paused = False

    def toggle_merge_pause(self) -> None:
        """M: pause at every merge (in the recorded past too)."""
        self.pause_at_merge = not self.pause_at_merge
        self._seen_events = len(self.history.events)
        word = "on" if self.pause_at_merge else "off"
        self.show_banner(f"pause at every merge: {word}", error=False)

    def restart(self, config: SimConfig | None = None) -> bool:
        """Start the run again (with ``config`` if given); an error leaves the current run."""
        config = self.config if config is None else config
        try:
            sim = Simulation(config)
        except CslamError as err:
            self.show_banner(str(err))
            return False
        self.config = config
        self.log.new_run(divider=self.head_step > 0)
        self.runner.restart(sim)
        self.stats.reset()
        self.snapshot = self.runner.poll()
        self.flashes.clear()
        self.cursor = None
        self._stop_at_event = False
        self._seen_events = 0
        self._credit = 0.0
        self._finished_logged = False
        self._undone_logged = 0
        self._refusals_logged = 0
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


def merge_number(shot: Snapshot, event: MergeEvent) -> int | None:
    """A merge's number (1 = the run's first), drawn on its matched windows and in the log."""
    for k in range(len(shot.merges) - 1, -1, -1):
        if shot.merges[k] is event.record:
            return k + 1
    return None
