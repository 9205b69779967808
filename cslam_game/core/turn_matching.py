"""Matching over the four quarter turns of map B (issue 6: unknown headings).

With unknown start headings two maps may line up only after one is turned. We
keep A fixed and turn B clockwise by k = 0, 1, 2, 3 quarter turns (landmark
values turned with the map), match each turned B with SPEC's exact matcher and
take the best. Ties between turns go to the smallest k (turn 0 first), and within
a turn SPEC's row-major order of A's window, then the turned B's.

Each turn keeps its own incremental ``PairMatcher``, so a step re-examines only
the windows that changed in any of the four; the turned windows come from B's
candidate windows by permuting cells (``rotation.turn_windows``), never from a
new search. Small pairs, which the matcher scores in full anyway, score all four
turns in one call (A's windows against the four turned lists stacked), so the
per-call cost is paid once, not four times.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .local_map import LocalMap
from .matching import Match, Windows, pairs_at_least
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
        self.turns, self.need = turns, need
        self._pairs = {k: PairMatcher(ws, need) for k in turns}

    def match(
        self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows, cache: TurnCache
    ) -> TurnMatch | None:
        turned = [(k, *cache.get(b, wb, k)) for k in self.turns]
        if self.need >= 1 and self._pairs[self.turns[0]].is_small(wa, wb):
            for pairs in self._pairs.values():
                pairs.forget()
            best = best_over_turns(wa, [wb_k for _, _, wb_k in turned], self.need)
            found = [TurnMatch(m, k, b_k) for (k, b_k, _), m in zip(turned, best) if m]
        else:
            found = []
            for k, b_k, wb_k in turned:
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


def best_over_turns(wa: Windows, turned: list[Windows], need: int) -> list[Match | None]:
    """Per turned window list: SPEC's best pair with A reaching ``need`` (>= 1), in one call.

    The same answer as ``matching.best_window_pair`` per list: pairs come out in
    row-major order of (A window, stacked B window), so within each list the first
    best is its own first best.
    """
    if len(wa.rows) == 0 or any(len(w.rows) == 0 for w in turned):
        return [None] * len(turned)
    stacked = Windows(
        np.concatenate([w.rows for w in turned]),
        np.concatenate([w.cols for w in turned]),
        np.concatenate([w.cells for w in turned]),
        wa.ws,
        need,
    )
    i, j, agree = pairs_at_least(wa, None, stacked, None, need)
    starts = np.cumsum([0] + [len(w.rows) for w in turned])
    best: list[Match | None] = []
    for t, wb in enumerate(turned):
        mask = (j >= starts[t]) & (j < starts[t + 1])
        if not mask.any():
            best.append(None)
            continue
        it, jt, at = i[mask], j[mask] - starts[t], agree[mask]
        first = int(at.argmax())
        a_window = (int(wa.rows[it[first]]), int(wa.cols[it[first]]))
        b_window = (int(wb.rows[jt[first]]), int(wb.cols[jt[first]]))
        best.append(Match(int(at[first]), wa.ws, a_window, b_window))
    return best
