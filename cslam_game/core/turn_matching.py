"""Matching over the four quarter turns of map B (issue 6: unknown headings).

With unknown start headings two maps may line up only after one is turned. We
keep A fixed and turn B clockwise by k = 0, 1, 2, 3 quarter turns (landmark
values turned with the map), match each turned B with SPEC's exact matcher and
take the best. Ties between turns go to the smallest k (turn 0 first), and within
a turn SPEC's row-major order of A's window, then the turned B's.

Each turn keeps its own incremental ``PairMatcher``, so a step re-examines only
the windows that changed in any of the four; the turned windows come from B's
candidate windows by permuting cells (``rotation.turn_windows``), never from a
new search.
"""

from __future__ import annotations

from dataclasses import dataclass

from .local_map import LocalMap
from .matching import Match, Windows
from .pair_matching import PairMatcher
from .rotation import TurnCache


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

    def __init__(self, ws: int, need: int, turns: tuple[int, ...] = (0, 1, 2, 3)):
        self.turns = turns
        self._pairs = {k: PairMatcher(ws, need) for k in turns}

    def match(
        self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows, cache: TurnCache
    ) -> TurnMatch | None:
        if not len(wa.rows) or not len(wb.rows):  # no window can reach AP in any turn
            return None  # (the incremental matchers' states stay valid: see PairMatcher)
        found = []
        for k in self.turns:
            b_k, wb_k = cache.get(b, wb, k)
            m = self._pairs[k].match(a, b_k, wa, wb_k)
            if m is not None:
                found.append(TurnMatch(m, k, b_k))
        if not found:
            return None
        found.sort(key=lambda t: -t.match.agree)  # stable: equal scores keep the turn order
        return TurnMatch(found[0].match, found[0].turn, found[0].b_turned, tuple(found[1:]))

    def pairs_above(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows):
        """The merge guard's list of window pairs reaching AP (north headings only: turn 0)."""
        return self._pairs[0].pairs_above(a, b, wa, wb)
