"""The match inspector's state: which pair is looked at, and its verdict at the shown step.

The verdict comes from ``core.inspection`` (pure logic), fed from the shown
snapshot rather than the live simulation, so it is right in the past too.
Computed once per (run, step, pair): a full best match can take a while.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core import inspection
from ..core.inspection import Inspection
from ..core.local_map import LocalMap
from .snapshot import MapView, Snapshot


def group_of(shot: Snapshot, robot: int) -> MapView | None:
    """The live group of a 0-based robot."""
    for view in shot.groups:
        if robot in view.members:
            return view
    return None


def in_range(shot: Snapshot, a: MapView, b: MapView) -> bool:
    """Could the two groups exchange maps this step (the snapshot's radio links)?"""
    if shot.comm_range is None:
        return True
    links = set(shot.links)
    return any((min(i, j), max(i, j)) in links for i in a.members for j in b.members)


def inspect(shot: Snapshot, ra: int, rb: int) -> Inspection:
    """The verdict on robots ``ra`` and ``rb`` (1-based) as the snapshot stood."""
    ga, gb = group_of(shot, ra - 1), group_of(shot, rb - 1)
    if ga is None or gb is None or ga is gb:
        undone = [index for index, _ in shot.undone]
        record = inspection.joining_merge(shot.merges, undone, ra, rb)
        if record is not None:
            return inspection.merged((ra, rb), record, shot.ap, shot.ws)
    if ga.key > gb.key:
        ga, gb = gb, ga
    turns = (0, 1, 2, 3) if shot.headings == "random" else (0,)
    return inspection.judge(
        LocalMap(ga.grid, ga.origin),
        LocalMap(gb.grid, gb.origin),
        robots=(ga.key + 1, gb.key + 1),
        members=(tuple(m + 1 for m in ga.members), tuple(m + 1 for m in gb.members)),
        ws=shot.ws,
        ap=shot.ap,
        turns=turns,
        table=shot.landmarks,
        in_range=in_range(shot, ga, gb),
        lost=(ga.key, gb.key) in shot.lost,
        refusals=shot.refusals,
        confirmations=None if shot.confirm_log is None else (shot.confirm_log, shot.confirm_count),
    )


#: while the run plays, the verdict is worked out again at most this often (a full best
#: match of two large maps takes most of a second: maze121 at step 600, 0.7 s)
REFRESH_S = 1.0


@dataclass
class Inspector:
    """The pair looked at (1-based robots, the groups' keys when chosen) or None: closed."""

    pair: tuple[int, int] | None = None
    _key: tuple | None = None
    _result: Inspection | None = None
    _at: float = -1e9
    #: the step the shown verdict is of (it may lag the run while it plays)
    step: int = 0

    def result(self, shot: Snapshot, running: bool = False, now: float = 0.0):
        """The verdict at ``shot``; while ``running``, an older step's for up to REFRESH_S."""
        if self.pair is None:
            return None
        key = (shot.generation, shot.step, self.pair)
        fresh = self._key is not None and self._key[0::2] == key[0::2]
        if key != self._key and not (running and fresh and now - self._at < REFRESH_S):
            self._key, self._result, self._at = key, inspect(shot, *self.pair), now
            self.step = shot.step
        return self._result

    def open(self, pair: tuple[int, int]) -> None:
        self.pair = pair

    def close(self) -> None:
        self.pair, self._key, self._result = None, None, None

    def cycle(self, pairs: list[tuple[int, int]]) -> None:
        """I: the next of ``pairs`` (the unmerged pairs, best first); after the last, close."""
        if not pairs:
            self.close()
            return
        if self.pair not in pairs:
            self.open(pairs[0])
            return
        k = pairs.index(self.pair) + 1
        if k == len(pairs):
            self.close()
        else:
            self.open(pairs[k])
