"""The run's past: every step's snapshot, kept so the game can step back exactly.

Chosen by measurement (docs/DECISIONS.md, "Game: time travel"): a snapshot
shares every map copy that did not change with the step before, so keeping one
per step costs 10-26 KB a step on maze121 (39 MiB after 1,500 steps with 16
robots, 50 MB for 5,000 steps with 2), and stepping back is a dictionary
look-up (18 ms median with the redraw). Replaying from ``copy.deepcopy``
checkpoints would cost 27-87 ms and 1-8 MB per checkpoint plus 9-27 ms per
replayed step on the same map.
A byte budget bounds huge runs: past it, every second old step is dropped
(never step 0 nor the newest ``KEEP_RECENT``), and a dropped step shows the
nearest older one kept.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

from .snapshot import MergeEvent, Snapshot

#: map copies the history may hold before it thins its older half (bytes)
BUDGET_BYTES = 256 * 2**20
KEEP_RECENT = 1000  #: the newest steps are never thinned

MERGE, UNDO, REFUSAL = "merge", "undo", "refusal"


@dataclass(frozen=True)
class Event:
    """Something to jump to: the step it happened in and what it was."""

    step: int
    kind: str  #: MERGE, UNDO or REFUSAL
    correct: bool = True  #: for a merge: whether it was right (the strip colours it)


def refusals_of(shot: Snapshot) -> tuple:
    """The snapshot's refusal records (empty until the engine records them)."""
    return getattr(shot, "refusals", ())


class History:
    """Snapshots of one run by step, the events in them, and a bound on their size."""

    def __init__(self, budget: int = BUDGET_BYTES):
        self.budget = budget
        self.shots: dict[int, Snapshot] = {}
        self.steps: list[int] = []  #: the kept steps, ascending
        self.events: list[Event] = []
        self.bytes = 0
        self._own: dict[int, int] = {}  #: bytes of the map copies each step added

    @property
    def head(self) -> int:
        """The newest step recorded (-1 before the first)."""
        return self.steps[-1] if self.steps else -1

    def add(self, shot: Snapshot) -> None:
        """Record the newest step (an older or repeated step is ignored)."""
        if shot.step <= self.head:
            return
        before = self.shots.get(self.head)
        old = {id(v.grid) for v in before.groups} if before is not None else set()
        own = sum(v.grid.nbytes for v in shot.groups if id(v.grid) not in old)
        own += sum(
            v.grid.nbytes for e in shot.events for v in (e.a_before, e.b_before) if v is not None
        )
        self._events(before, shot)
        self.shots[shot.step] = shot
        self.steps.append(shot.step)
        self._own[shot.step] = own
        self.bytes += own
        if self.bytes > self.budget:
            self._thin()

    def _events(self, before: Snapshot | None, shot: Snapshot) -> None:
        for event in shot.events:
            self.events.append(Event(shot.step, MERGE, event.record.correct))
        if before is not None and len(shot.undone) > len(before.undone):
            self.events.append(Event(shot.step, UNDO, False))
        if before is not None and len(refusals_of(shot)) > len(refusals_of(before)):
            self.events.append(Event(shot.step, REFUSAL, False))

    def _thin(self) -> None:
        """Drop every second kept step older than the newest KEEP_RECENT (never step 0)."""
        old = [s for s in self.steps if 0 < s < self.head - KEEP_RECENT]
        drop = set(old[1::2])
        if not drop:
            return
        shots = {s: v for s, v in self.shots.items() if s not in drop}
        self.bytes -= sum(self._own.pop(s, 0) for s in drop)
        self.steps = [s for s in self.steps if s not in drop]
        self.shots = shots

    def at(self, step: int) -> Snapshot:
        """The snapshot of ``step``, or of the nearest older step kept."""
        steps = self.steps
        k = bisect.bisect_right(steps, step) - 1
        return self.shots[steps[max(k, 0)]]

    def lengths(self, step: int) -> tuple[int, ...]:
        """Each robot's trail length at ``step`` (the true map draws trails step by step)."""
        return tuple(r.trail_len for r in self.at(step).robots)

    def merges_between(self, first: int, last: int) -> list[MergeEvent]:
        """The merge events of steps ``first`` to ``last``, oldest first."""
        out: list[MergeEvent] = []
        shots = self.shots
        for step in range(max(first, 0), last + 1):
            shot = shots.get(step)
            if shot is not None:
                out.extend(shot.events)
        return out

    def event_before(self, step: int) -> Event | None:
        """The newest event strictly before ``step``."""
        k = bisect.bisect_left([e.step for e in self.events], step) - 1
        return self.events[k] if k >= 0 else None

    def event_after(self, step: int) -> Event | None:
        """The oldest event strictly after ``step``."""
        k = bisect.bisect_right([e.step for e in self.events], step)
        return self.events[k] if k < len(self.events) else None
