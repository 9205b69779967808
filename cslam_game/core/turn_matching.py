"""Matching over the four quarter turns of map B (issue 6: unknown headings).

With unknown start headings two maps may line up only after one is turned. We
keep A fixed and turn B clockwise by k = 0, 1, 2, 3 quarter turns (landmark
values turned with the map), match each turned B with SPEC's exact matcher and
take the best. Ties between turns go to the smallest k (turn 0 first), and within
a turn SPEC's row-major order of A's window, then the turned B's.

One incremental ``PairMatcher`` serves all turns: B's candidate windows,
turned by permuting cells (never a new search), are stacked into one list
(``rotation.TurnStack``), so the bookkeeping of a step (which windows changed,
which kept pairs still hold) is done once, on B unturned, not once per turn.
"""

from __future__ import annotations

from dataclasses import dataclass

from .local_map import LocalMap
from .matching import Match, Windows, best_match, best_window_pair
from .pair_matching import PairMatcher
from .rotation import TurnCache, turn_stack, turn_windows


@dataclass(frozen=True)
class TurnMatch:
    """The best window pair over the turns: ``match`` indexes A and B turned by ``turn``."""

    match: Match
    turn: int
    b_turned: LocalMap  #: B turned clockwise by ``turn`` (B itself for turn 0)
    #: the other turns' best pairs reaching AP, best first (ties: smaller turn first)
    others: tuple[TurnMatch, ...] = ()

    def ranked(self) -> tuple[TurnMatch, ...]:
        """This match, then the other turns' best matches: the order merging tries them."""
        return (self, *self.others)


class TurnMatcher:
    """Exact AP-thresholded matching of one pair of maps over the given turns of B."""

    def __init__(
        self, ws: int, need: int, turns: tuple[int, ...] = (0, 1, 2, 3), every: bool = False
    ):
        self.ws, self.need, self.turns = ws, need, turns
        self._pairs = PairMatcher(ws, need, every)  # every: keep all pairs (the merge guard)

    def match(
        self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows, cache: TurnCache
    ) -> TurnMatch | None:
        if self.turns == (0,) and self.need >= 1 and not self._pairs.keeps(wa, wb):
            # north headings, few window pairs: the full matcher, with no bookkeeping to keep
            # (the incremental matcher's state stays exact when it skips a comparison)
            m = best_window_pair(wa, wb)
            return None if m is None else TurnMatch(m, 0, b)
        best = self._pairs.match_turns(a, b, wa, turn_stack(wb, cache.table_name, self.turns))
        if best is None:  # not worth listing pairs: the full matcher, turn by turn
            best = {k: self._full(a, b, wa, wb, cache, k) for k in self.turns}
        found = [TurnMatch(best[k], k, cache.turned(b, k)) for k in self.turns if best.get(k)]
        if not found:
            return None
        found.sort(key=lambda t: -t.match.agree)  # stable: equal scores keep the turn order
        return TurnMatch(found[0].match, found[0].turn, found[0].b_turned, tuple(found[1:]))

    def _full(self, a, b, wa: Windows, wb: Windows, cache: TurnCache, k: int) -> Match | None:
        wb_k = turn_windows(wb, b.shape, cache.table_name, k)
        return best_match(a.grid, cache.turned(b, k).grid, self.ws, self.need, (wa, wb_k))

    def pairs_above(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows):
        """The merge guard's list of window pairs reaching AP (north headings only: turn 0)."""
        return self._pairs.pairs_above(a, b, wa, wb)
