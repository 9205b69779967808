"""Matching one pair of maps step after step, re-examining only what changed.

Between two steps a map changes in a few cells near each robot. A window that
neither covers a changed cell nor reaches beyond the map's old extent holds
exactly what it held, so a window pair of two such *clean* windows scores what
it scored last time. We therefore keep, per pair of maps, every window pair
that reached AP at the last comparison (in frame coordinates, which do not move
when a map grows); the next comparison keeps the clean ones and scores only the
pairs with a dirty window. The best of that complete list is SPEC's best, so
the result is always exactly the full matcher's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .local_map import WALL, LocalMap
from .matching import Match, Windows, best_match, box_sums, pairs_at_least
from .rotation import TurnStack, turn_corners, turn_stack

#: (window x window x cell) comparisons per block
BLOCK = 1 << 22
#: below this many candidate window pairs the full matcher is cheaper than bookkeeping
INCREMENTAL_MIN = 2_000
#: more window pairs above AP than this (low AP on large maps): stop keeping the list
MAX_KEPT = 200_000
#: a first full listing costlier than this many comparisons falls back to the full matcher
MAX_FULL = 1 << 32


@dataclass(frozen=True)
class _Checked:
    """Both maps at the last comparison, and every window pair that reached AP then."""

    uid_a: int
    uid_b: int
    cursor_a: int
    cursor_b: int
    bounds_a: tuple[int, int, int, int]
    bounds_b: tuple[int, int, int, int]
    #: (n, 6): A window frame row, col, B window frame row, col (B unturned), turn of B,
    #: agreeing cells
    above: np.ndarray


class PairMatcher:
    """Exact AP-thresholded matching of one pair of maps, incremental across steps.

    B's windows come as a ``TurnStack``: one or more turns of B in one list, so
    the bookkeeping (dirty masks, kept pairs) is done once for all turns.
    """

    def __init__(self, ws: int, need: int):
        self.ws, self.need = ws, need
        self._checked: _Checked | None = None

    def match(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows) -> Match | None:
        """SPEC's best window pair if it reaches AP, else None. ``wa``/``wb``: candidate windows."""
        best = self.match_turns(a, b, wa, turn_stack(wb, "", (0,)))
        if best is None:
            return best_match(a.grid, b.grid, self.ws, self.need, (wa, wb))
        return best.get(0)

    def match_turns(
        self, a: LocalMap, b: LocalMap, wa: Windows, stack: TurnStack
    ) -> dict[int, Match] | None:
        """Per turn of ``stack``: SPEC's best pair reaching AP (A against B so turned).

        None when listing the pairs is not worth it (small maps with B unturned,
        AP 0, huge maps): the caller then runs the full matcher per turn.
        """
        seen, self._checked = self._checked, None
        if self.need >= 1 and (len(wa.rows) == 0 or len(stack.windows.rows) == 0):
            return {}  # no window can reach AP (AP 0 accepts even these: the full matcher)
        above = self._update(a, b, wa, stack, seen)
        if above is None:
            return None
        if len(wa.rows) * len(stack.windows.rows) >= INCREMENTAL_MIN and len(above) <= MAX_KEPT:
            self._checked = _Checked(
                a.uid, b.uid, len(a.log), len(b.log), a.frame_bounds(), b.frame_bounds(), above
            )
        return _best_per_turn(above, a, b, stack, self.ws)

    def pairs_above(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows) -> np.ndarray:
        """Every window pair reaching AP, as (A frame row, col, B frame row, col, agreeing).

        For the merge guard, which runs with north headings only (turn 0).
        """
        seen = self._checked
        if seen is not None and (seen.uid_a, seen.uid_b) == (a.uid, b.uid):
            if (seen.cursor_a, seen.cursor_b) == (len(a.log), len(b.log)):
                return seen.above[:, [0, 1, 2, 3, 5]]
        return _frames(pairs_reaching(wa.cells, wb.cells, self.need), wa, wb, a, b)

    def _update(self, a, b, wa, stack: TurnStack, seen: _Checked | None) -> np.ndarray | None:
        """Every window pair reaching AP now, or None when listing them is not worth it."""
        wb, ws = stack.windows, self.ws
        pairs = len(wa.rows) * len(wb.rows)
        if pairs < INCREMENTAL_MIN:  # small: keep nothing; B unturned: the full matcher is cheaper
            if self.need < 1 or stack.turns == (0,):
                return None
            return _listed(_tops(_reaching(wa, None, wb, None, self.need), stack), wa, a, b, stack)
        if seen is None or seen.uid_a != a.uid or seen.uid_b != b.uid:
            if pairs * ws**2 > MAX_FULL:
                return None
            return _listed(_reaching(wa, None, wb, None, self.need), wa, a, b, stack)
        dirty_a, image_a = dirty_windows(a, seen.cursor_a, seen.bounds_a, wa, ws)
        dirty_b, image_b = dirty_windows(b, seen.cursor_b, seen.bounds_b, stack.base, ws)
        kept = seen.above[_clean(seen.above, a, b, image_a, image_b)]
        ia, ib = np.flatnonzero(dirty_a), np.flatnonzero(~dirty_a)
        jb = np.flatnonzero(stack.tiled(dirty_b))
        dirty_vs_all = _reindex(_reaching(wa, ia, wb, None, self.need), ia, None)
        clean_vs_dirty = _reindex(_reaching(wa, ib, wb, jb, self.need), ib, jb)
        fresh = np.concatenate([dirty_vs_all, clean_vs_dirty])
        return np.concatenate([kept, _listed(fresh, wa, a, b, stack)])


def _listed(pairs: np.ndarray, wa: Windows, a: LocalMap, b: LocalMap, stack: TurnStack):
    """Stacked window index pairs -> rows of ``_Checked.above`` (frames, turn, score)."""
    if len(pairs) == 0:  # the common case: nothing reaches AP (skip the per-call overhead)
        return np.zeros((0, 6), np.intp)
    i, j, wb = pairs[:, 0], pairs[:, 1], stack.windows
    return _columns(
        wa.rows[i] - a.origin[0], wa.cols[i] - a.origin[1],
        wb.rows[j] - b.origin[0], wb.cols[j] - b.origin[1],
        stack.turn_of(j), pairs[:, 2],
    )  # fmt: skip


def _columns(*columns: np.ndarray) -> np.ndarray:
    """1-D arrays of one length as the columns of an (n, k) array (np.stack costs 4x more)."""
    return np.array(columns, dtype=np.intp).T


def _tops(pairs: np.ndarray, stack: TurnStack) -> np.ndarray:
    """The pairs scoring their turn's top: the only ones that can be a turn's best."""
    if len(pairs) == 0:
        return pairs
    agree = pairs[:, 2]
    if len(stack.turns) == 1:
        return pairs[agree == agree.max()]
    block = pairs[:, 1] // len(stack.base.rows)
    top = np.zeros(len(stack.turns), agree.dtype)
    np.maximum.at(top, block, agree)
    return pairs[agree == top[block]]


def _best_per_turn(above: np.ndarray, a: LocalMap, b: LocalMap, stack: TurnStack, ws: int):
    """Per turn present in ``above``: its best pair (see ``_first_best``), as {turn: Match}."""
    if len(above) == 0:
        return {}
    turn, agree = above[:, 4], above[:, 5]
    if len(stack.turns) == 1:
        return {stack.turns[0]: _first_best(above[agree == agree.max()], a, b, ws)}
    # scores are small ints: one count per (turn, score) gives every turn's top in one pass
    counts = np.bincount(turn * (ws * ws + 1) + agree, minlength=4 * (ws * ws + 1))
    seen = counts.reshape(4, ws * ws + 1) > 0
    top = ws * ws - np.argmax(seen[:, ::-1], axis=1)
    ties = above[agree == top[turn]]
    present = np.flatnonzero(seen.any(axis=1)).tolist()
    return {k: _first_best(ties[ties[:, 4] == k], a, b, ws) for k in present}


def _first_best(ties: np.ndarray, a: LocalMap, b: LocalMap, ws: int) -> Match:
    """Of one turn's pairs at its top score, the first: row-major A window, then B *turned*."""
    k = int(ties[0, 4])
    if len(ties) == 1:  # the usual case: plain ints, no sorting
        a_r, a_c, b_r, b_c = ties[0, :4].tolist()
        b_window = turn_corners(b_r + b.origin[0], b_c + b.origin[1], b.shape, ws, k)
    else:
        b_rows, b_cols = ties[:, 2] + b.origin[0], ties[:, 3] + b.origin[1]
        b_rows, b_cols = turn_corners(b_rows, b_cols, b.shape, ws, k)
        first = np.lexsort((b_cols, b_rows, ties[:, 1], ties[:, 0]))[0]
        a_r, a_c = ties[first, :2].tolist()
        b_window = (b_rows[first], b_cols[first])
    a_window = (a_r + a.origin[0], a_c + a.origin[1])
    return Match(int(ties[0, 5]), ws, a_window, (int(b_window[0]), int(b_window[1])))


def dirty_windows(
    local: LocalMap, cursor: int, old_bounds: tuple[int, int, int, int], windows: Windows, ws: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per window of ``windows``: does it cover a cell changed since ``cursor``, or new extent?

    Also that answer as an image indexed by window top-left, where a position that
    holds no window reads dirty (a kept pair there is no candidate any more).
    """
    if len(windows.rows) == 0:
        return np.zeros(0, bool), np.ones(local.grid.shape, dtype=bool)
    # every pair compared last step asks the same: keep both with this map version's windows
    key = ("dirty", cursor, old_bounds)
    cached = windows._onehot.get(key)
    if cached is not None:
        return cached
    o_r, o_c = local.origin
    top, left, bottom, right = old_bounds
    changed = np.ones(local.grid.shape, dtype=bool)
    changed[top + o_r : bottom + o_r, left + o_c : right + o_c] = False
    if cursor < len(local.log):
        cells = np.array(local.log[cursor:], dtype=np.intp)
        changed[cells[:, 0] + o_r, cells[:, 1] + o_c] = True
    touched = box_sums(changed, ws) > 0
    dirty = touched[windows.rows, windows.cols]
    image = np.ones(local.grid.shape, dtype=bool)
    image[windows.rows, windows.cols] = dirty
    windows._onehot[key] = (dirty, image)
    return dirty, image


def pairs_reaching(x: np.ndarray, y: np.ndarray, need: int) -> np.ndarray:
    """(n, 3) rows: index into x, index into y, agreeing cells, for pairs agreeing on >= need."""
    found = [np.zeros((0, 3), np.intp)]
    if len(x) and len(y):
        step = max(1, BLOCK // (len(y) * x.shape[1]))
        for start in range(0, len(x), step):
            part = x[start : start + step]
            agree = (part[:, None, :] == y[None, :, :]) & (part >= WALL)[:, None, :]
            scores = agree.sum(axis=2, dtype=np.int32)
            i, j = np.nonzero(scores >= max(need, 1))
            found.append(np.stack([i + start, j, scores[i, j]], axis=1))
    return np.concatenate(found)


def _reaching(wa: Windows, ia, wb: Windows, jb, need: int) -> np.ndarray:
    """``pairs_reaching`` on subsets of two window lists (None: all), bound first."""
    i, j, agree = pairs_at_least(wa, ia, wb, jb, max(need, 1), BLOCK)
    if len(i) == 0:
        return np.zeros((0, 3), np.intp)
    return _columns(i, j, agree)


def _reindex(pairs: np.ndarray, ia: np.ndarray, jb: np.ndarray | None) -> np.ndarray:
    """Map subset indices back to indices into the full window lists."""
    out = pairs.copy()
    out[:, 0] = ia[pairs[:, 0]]
    if jb is not None:
        out[:, 1] = jb[pairs[:, 1]]
    return out


def _frames(pairs, wa: Windows, wb: Windows, a: LocalMap, b: LocalMap) -> np.ndarray:
    """Window index pairs -> frame coordinates of both windows, with the score (B unturned)."""
    return _listed(pairs, wa, a, b, turn_stack(wb, "", (0,)))[:, [0, 1, 2, 3, 5]]


def _clean(above: np.ndarray, a: LocalMap, b: LocalMap, image_a, image_b) -> np.ndarray:
    """Which kept pairs have two clean windows (their score still holds)."""
    if len(above) == 0:
        return np.zeros(0, bool)
    dirty_a = image_a[above[:, 0] + a.origin[0], above[:, 1] + a.origin[1]]
    dirty_b = image_b[above[:, 2] + b.origin[0], above[:, 3] + b.origin[1]]
    return ~(dirty_a | dirty_b)
