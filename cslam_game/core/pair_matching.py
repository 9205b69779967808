"""Matching one pair of maps step after step, re-examining only what changed.

Between two steps a map changes in a few cells near each robot. A window that
neither covers a changed cell nor reaches beyond the map's old extent holds
exactly what it held, so a window pair of two such *clean* windows scores what
it scored last time. We therefore keep, per pair of maps, every window pair
that reached AP at the last comparison (in frame coordinates, which do not move
when a map grows); the next comparison keeps the clean ones and scores only the
pairs with a dirty window. The best of that complete list is SPEC's best, so
the result is always exactly the full matcher's. A comparison may be skipped
(no candidate windows, no radio link): the next one then looks at every change
since the last one it made, so it stays exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .local_map import LocalMap
from .matching import Match, Windows, best_match, box_sums, pairs_at_least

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
    #: (n, 5): A window frame row, col, B window frame row, col, agreeing cells
    above: np.ndarray


class PairMatcher:
    """Exact AP-thresholded matching of one pair of maps, incremental across steps."""

    def __init__(self, ws: int, need: int):
        self.ws, self.need = ws, need
        self._checked: _Checked | None = None

    def match(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows) -> Match | None:
        """SPEC's best window pair if it reaches AP, else None. ``wa``/``wb``: candidate windows."""
        above = self._update(a, b, wa, wb)
        if above is None:
            self._checked = None
            return best_match(a.grid, b.grid, self.ws, self.need, (wa, wb))
        self._checked = None
        if len(above) <= MAX_KEPT:
            self._checked = _Checked(
                a.uid, b.uid, len(a.log), len(b.log), a.frame_bounds(), b.frame_bounds(), above
            )
        return self._best(above, a, b)

    def pairs_above(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows) -> np.ndarray:
        """Every window pair reaching AP, as (A frame row, col, B frame row, col, agreeing)."""
        seen = self._checked
        if seen is not None and (seen.uid_a, seen.uid_b) == (a.uid, b.uid):
            if (seen.cursor_a, seen.cursor_b) == (len(a.log), len(b.log)):
                return seen.above
        return self._listed(a, b, wa, wb)

    def _listed(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows) -> np.ndarray:
        """Every window pair reaching AP, listed from scratch."""
        i, j, agree = pairs_at_least(wa, None, wb, None, max(self.need, 1), BLOCK)
        return _kept_rows(wa, i, wb, j, agree, a, b)

    def _update(self, a, b, wa, wb) -> np.ndarray | None:
        """Every window pair reaching AP now, or None when listing them is not worth it."""
        if len(wa.rows) * len(wb.rows) < INCREMENTAL_MIN:
            return None
        seen = self._checked
        if seen is None or seen.uid_a != a.uid or seen.uid_b != b.uid:
            if len(wa.rows) * len(wb.rows) * self.ws**2 > MAX_FULL:
                return None
            return self._listed(a, b, wa, wb)
        ca = changes_since(a, seen.cursor_a, seen.bounds_a, wa, self.ws)
        cb = changes_since(b, seen.cursor_b, seen.bounds_b, wb, self.ws)
        kept = seen.above
        if len(kept) and (ca.touched is not None or cb.touched is not None):
            kept = kept[_unchanged(kept, a, b, ca, cb)]
        if not len(ca.index) and not len(cb.index):
            return kept
        parts = [kept]
        need = max(self.need, 1)
        if len(ca.index):  # A's dirty windows against all of B's
            i, j, agree = pairs_at_least(wa, ca.index, wb, None, need, BLOCK)
            parts.append(_kept_rows(wa, ca.index[i], wb, j, agree, a, b))
        if len(cb.index):  # B's dirty windows against A's clean ones, scored from B's side
            j, i, agree = pairs_at_least(wb, cb.index, wa, None, need, BLOCK)
            if len(ca.index):
                clean = np.flatnonzero(~ca.dirty[i])
                i, j, agree = i[clean], j[clean], agree[clean]
            parts.append(_kept_rows(wa, i, wb, cb.index[j], agree, a, b))
        return np.concatenate(parts)

    def _best(self, above: np.ndarray, a: LocalMap, b: LocalMap) -> Match | None:
        if len(above) == 0:
            return None
        top = above[:, 4].max()
        ties = above[above[:, 4] == top]
        first = ties[np.lexsort(ties[:, 3::-1].T)[0]]  # row-major: A row, A col, B row, B col
        a_window = (int(first[0]) + a.origin[0], int(first[1]) + a.origin[1])
        b_window = (int(first[2]) + b.origin[0], int(first[3]) + b.origin[1])
        return Match(int(top), self.ws, a_window, b_window)


@dataclass(frozen=True)
class Changes:
    """What changed in a map since a comparison, seen from its current candidate windows."""

    dirty: np.ndarray  #: per window: covers a changed cell or new extent
    index: np.ndarray  #: the dirty windows' indices
    touched: np.ndarray | None  #: the same flag for every window position; None: nothing changed


def changes_since(
    local: LocalMap, cursor: int, old_bounds: tuple[int, int, int, int], windows: Windows, ws: int
) -> Changes:
    """The map's changes since log ``cursor`` and extent ``old_bounds``.

    Cached with this map version's windows: every pair compared last step asks the same.
    """
    if (cursor, old_bounds) == (len(local.log), local.frame_bounds()):
        return Changes(np.zeros(len(windows.rows), bool), np.zeros(0, np.intp), None)
    if min(local.grid.shape) < ws:  # no window fits yet (nor did one before: maps only grow)
        return Changes(np.zeros(0, bool), np.zeros(0, np.intp), None)
    key = ("changes", cursor, old_bounds)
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
    got = windows._onehot[key] = Changes(dirty, np.flatnonzero(dirty), touched)
    return got


def _kept_rows(wa: Windows, i, wb: Windows, j, agree, a: LocalMap, b: LocalMap) -> np.ndarray:
    """Window index pairs -> rows of (A frame row, col, B frame row, col, agreeing)."""
    return np.concatenate([wa.frame(a.origin)[i], wb.frame(b.origin)[j], agree[:, None]], axis=1)


def _unchanged(above, a: LocalMap, b: LocalMap, ca: Changes, cb: Changes) -> np.ndarray:
    """Which kept pairs have two windows whose cells did not change (their score holds).

    A kept window lay inside the map's old extent, so ``touched`` covers it.
    """
    same = np.ones(len(above), bool)
    for (row, col), local, change in (((0, 1), a, ca), ((2, 3), b, cb)):
        if change.touched is not None:
            rows, cols = above[:, row] + local.origin[0], above[:, col] + local.origin[1]
            same &= ~change.touched[rows, cols]
    return same
