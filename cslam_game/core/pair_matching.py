"""Matching one pair of maps step after step, re-examining only what changed.

Between two steps a map changes in a few cells near each robot. A window that
neither covers a changed cell nor reaches beyond the map's old extent holds
exactly what it held, so a window pair of two such *clean* windows scores what
it scored last time. We therefore keep, per pair of maps, every window pair
that reached AP at the last comparison (in frame coordinates, which do not move
when a map grows); the next comparison keeps the clean ones and scores only the
pairs with a dirty window. The best of that complete list is SPEC's best, so
the result is always exactly the full matcher's. A comparison may be skipped
(no radio link): the next one then looks at every change since the last one
it made, so it stays exact.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .local_map import LocalMap
from .matching import Match, Need, Windows, best_match, pair_blocks, pairs_at_least
from .onehot_budget import OneHotBudget
from .rotation import TurnStack, turn_corners, turn_stack
from .translation_rank import best_per_translation, ranked_copy
from .window_table import touched_windows

#: below this many candidate window pairs the full matcher is cheaper than bookkeeping
INCREMENTAL_MIN = 2_000
#: keep at most this many window pairs: beyond it (low AP, or large self-similar maps)
#: only each turn's best scores are kept, above a per-turn floor (every step's work is
#: proportional to the list)
MAX_KEPT = 20_000
#: ... but each turn's top score alone, up to this many pairs: listing them afresh every
#: step would cost far more
MAX_TIES = 10 * MAX_KEPT
#: without the merge guard a pair keeps up to this many pairs, beyond it only each turn's
#: top-scoring pairs: the best can only change where a window changed, and a kept best
#: that vanishes (a score falls only when sensing overwrites a wrong map) lists the pair
#: afresh (a short list is left as it is: thinning it costs more than it saves)
TOPS = 64
#: a streamed list is thinned only once it holds this many rows
THIN_MIN = 256
#: a first full listing costlier than this many comparisons falls back to the full matcher
MAX_FULL = 1 << 32
#: bytes of kept lists over every pair (and every run in the process) at most: each pair's
#: own cap (``MAX_KEPT``) times robots² pairs would allow gigabytes on large mazes; past
#: it the lists used least recently are let go and listed afresh when asked again
KEPT_BUDGET = 1 << 29
KEPT_LISTS = OneHotBudget(KEPT_BUDGET)


@dataclass(frozen=True)
class _Seen:
    """Both maps as a comparison saw them: identity, log cursor and frame bounds (what
    ``changes_since`` needs to find the windows changed since)."""

    uid_a: int
    uid_b: int
    cursor_a: int
    cursor_b: int
    bounds_a: tuple[int, int, int, int]
    bounds_b: tuple[int, int, int, int]


@dataclass(frozen=True)
class _Checked(_Seen):
    """Both maps at the last comparison, and every window pair that reached AP then."""

    #: (n, 6): A window frame row, col, B window frame row, col (B unturned), turn of B,
    #: agreeing cells
    above: np.ndarray
    #: None: ``above`` holds every pair reaching AP; else per turn 0-3, every pair of
    #: that turn scoring at least this (the list grew too long; see ``_floors``)
    floors: np.ndarray | None
    #: per turn, the row of ``above`` that is its best pair (``_best_rows``)
    best: dict
    #: the guard's candidates from ``above`` once ranked (``pairs_above``), carried to the
    #: next comparison while ``above`` stays the same list
    ranked: list = field(default_factory=list, compare=False, repr=False)

    @property
    def nbytes(self) -> int:
        """What it holds, for ``KEPT_LISTS``: ``above`` and, at most as large, its ranked
        candidates (fixed when made, so the budget's sum stays exact)."""
        return 2 * self.above.nbytes


@dataclass(frozen=True)
class _Bests(_Seen):
    """Both maps at the guard's last listing, and each translation's first best window
    pair reaching AP then (rows of ``best_per_translation``).

    Exact while no score falls: scores and candidate windows only grow as maps gain
    knowledge, and a map whose cell a robot's sensing overwrote is replaced by the
    guard's repair (a new uid), so a kept best is either unchanged or listed again.
    """

    best: np.ndarray


class PairMatcher:
    """Exact AP-thresholded matching of one pair of maps, incremental across steps.

    B's windows come as a ``TurnStack``: one or more turns of B in one list, so
    the bookkeeping (dirty masks, kept pairs) is done once for all turns.
    """

    def __init__(self, ws: int, need: int, every: bool = False):
        self.ws, self.need = ws, need
        #: pairs kept between steps: ``every`` pair reaching AP up to ``MAX_KEPT`` (the
        #: merge guard reads them all), else each turn's top-scoring pairs only (``TOPS``)
        self.cap = None if every else "tops"
        self._bests = TranslationBests(ws, need)

    @property
    def _checked(self) -> _Checked | None:
        """The last comparison's kept list, unless ``KEPT_LISTS`` let it go (then the next
        comparison lists the pair afresh, as for a new pair: the same result)."""
        return KEPT_LISTS.get(self, "checked")

    @_checked.setter
    def _checked(self, checked: _Checked | None) -> None:
        if checked is None:
            KEPT_LISTS.drop(self, "checked")
        else:
            KEPT_LISTS.put(self, "checked", checked)

    def keeps(self, wa: Windows, wb: Windows) -> bool:
        """Is this pair large enough to keep its window pairs across steps?"""
        return len(wa.rows) * len(wb.rows) >= INCREMENTAL_MIN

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
        found = self._update(a, b, wa, stack, seen)
        if found is None:
            return None
        above, floors = found
        bounds = a.frame_bounds(), b.frame_bounds()
        if floors is _SAME:  # no kept pair changed and none was added: last step's verdict
            best = seen.best
            self._checked = _Checked(
                a.uid, b.uid, len(a.log), len(b.log), *bounds, seen.above, seen.floors, best,
                seen.ranked,
            )  # fmt: skip
        else:
            best = _best_rows(above, b, stack, self.ws)
            if self.keeps(wa, stack.windows) and floors is not False:
                floors = _floors(above, floors, self.ws, max(self.need, 1), self.cap)
                if floors is not False:
                    kept = above if floors is None else above[above[:, 5] >= floors[above[:, 4]]]
                    self._checked = _Checked(
                        a.uid, b.uid, len(a.log), len(b.log), *bounds, kept, floors, best
                    )
        if self.need < 1 and len(best) < len(stack.turns):  # AP 0, a turn where no cell
            return None  # agrees: its best is a pair scoring 0, which only the full matcher lists
        return {k: _match_of(row, a, b, self.ws) for k, row in best.items()}

    def pairs_above(self, a: LocalMap, b: LocalMap, wa: Windows, wb: Windows) -> np.ndarray:
        """The merge guard's candidates: each translation's first best window pair reaching
        AP, ranked (``best_per_translation``), as (A frame row, col, B frame row, col,
        agreeing): from the kept list of every pair reaching AP when it is current (ranked
        once while the list stays the same), else from ``TranslationBests``.

        There each translation's best is kept between calls (``_Bests``) and updated from the
        pairs with a changed window only: listing every pair afresh is the cost of a
        low AP, where the kept list above holds only the tops.
        """
        seen = self._checked
        if seen is not None and (seen.uid_a, seen.uid_b) == (a.uid, b.uid):
            current = (seen.cursor_a, seen.cursor_b) == (len(a.log), len(b.log))
            if current and seen.floors is None:  # every pair reaching AP, ranked once
                if not seen.ranked:
                    seen.ranked.append(best_per_translation(seen.above[:, [0, 1, 2, 3, 5]]))
                return seen.ranked[0]
        return self._bests.pairs(a, b, wa, wb)

    def _update(self, a, b, wa, stack: TurnStack, seen: _Checked | None):
        """(window pairs, floors): per turn, every pair reaching AP now, or at least all
        those scoring the turn's floor or more (its best among them); None when listing
        them is not worth it."""
        wb, ws = stack.windows, self.ws
        pairs = len(wa.rows) * len(wb.rows)
        if not self.keeps(wa, wb):  # small: keep nothing; B unturned: the full matcher is cheaper
            if self.need < 1 or stack.turns == (0,):
                return None
            tops = _tops(_reaching(wa, None, wb, None, self.need), stack)
            return _listed(tops, wa, a, b, stack), None
        low = max(self.need, 1)
        if seen is not None and seen.uid_a == a.uid and seen.uid_b == b.uid:
            keeper = self._changed(a, b, wa, stack, seen)
            above = keeper.rows()
            if keeper.same:
                return above, _SAME
            if seen.floors is None or _holds(above, seen.floors, low):
                return above, keeper.verdict()
            # else a turn's kept best is gone, and its pairs below the floor were not kept
        if pairs * ws**2 > MAX_FULL:
            return None
        keeper = _Keeper(ws, low, None, b, stack, self.cap)
        for i, j, agree in pair_blocks(wa, None, wb, None, keeper.need):
            keeper.add(_listed(_columns(i, j, agree), wa, a, b, stack))
        return keeper.rows(), keeper.verdict()

    def _changed(self, a, b, wa, stack: TurnStack, seen: _Checked) -> _Keeper:
        """The kept pairs still unchanged, and every changed pair reaching AP (or the
        turn's floor: pairs below it would not be kept)."""
        wb, ws = stack.windows, self.ws
        ca = changes_since(a, seen.cursor_a, seen.bounds_a, wa, ws)
        cb = changes_since(b, seen.cursor_b, seen.bounds_b, stack.base, ws)
        kept = seen.above
        if len(kept) and (ca.touched is not None or cb.touched is not None):
            same = _unchanged(kept, a, b, ca.touched, cb.touched)
            if not same.all():
                kept = kept[same]
        keeper = _Keeper(ws, max(self.need, 1), seen.floors, b, stack, self.cap)
        keeper.add(kept, checked=True)
        keeper.same = len(kept) == len(seen.above)  # until a pair is added
        # only windows holding as many informative cells as the floor can reach it
        need = keeper.need.cells
        ia = _able(ca.index, wa, need)
        if len(ia):  # A's dirty windows against every turned window of B
            sub, at = wb.able(need)
            for i, j, agree in pair_blocks(wa, ia, sub, None, keeper.need):
                j = j if at is None else at[j]
                keeper.add(_listed(_columns(ia[i], j, agree), wa, a, b, stack))
        jb = _able(np.flatnonzero(stack.tiled(cb.dirty)), wb, need) if len(cb.index) else ()
        if len(jb):  # B's dirty windows (every turn) against A's clean ones, from B's side
            sub, at = wa.able(need)
            for i, j, agree in pair_blocks(wb, jb, sub, None, keeper.need):
                j = j if at is None else at[j]
                if len(ca.index):
                    clean = ~ca.dirty[j]
                    i, j, agree = i[clean], j[clean], agree[clean]
                if len(i):
                    keeper.add(_listed(_columns(j, jb[i], agree), wa, a, b, stack))
        return keeper


def _able(index: np.ndarray, windows: Windows, need: int) -> np.ndarray:
    """The windows of ``index`` holding at least ``need`` informative cells."""
    if len(index) == 0 or need <= windows.need:  # every candidate window holds ``need``
        return index
    return index[windows.informed()[index] >= need]


#: ``_update``'s floors when nothing changed since the last comparison
_SAME = "same"


class _Keeper:
    """Collects a comparison's window pairs (rows of ``_Checked.above``) as they stream
    in, raising per-turn floors whenever the list grows long, so memory stays bounded
    (``MAX_KEPT``, ``MAX_TIES``) however many pairs reach AP: a pair below its turn's
    floor is dropped at once, and ``need`` (what the next block must reach) follows
    the lowest floor. Exact: a floor never passes its turn's top score.

    Should even the tied top scores pass ``MAX_TIES``, each turn keeps only its first
    best pair (SPEC's tie order) and the list is not kept for the next step
    (``verdict`` False).
    """

    def __init__(self, ws: int, low: int, floors, b: LocalMap, stack: TurnStack, cap=None):
        self.ws, self.low, self.floors, self.b, self.stack = ws, low, floors, b, stack
        self.cap = cap  # None: MAX_KEPT; "tops": see ``_floors``
        self.need = Need(low if floors is None else max(low, self._lowest(floors)))
        self.parts: list[np.ndarray] = []
        self.size = 0
        self.limit = self._limit(0)  # rows held before the next thinning
        self.overflow = False
        #: the rows are exactly the last comparison's (set by the caller that knows)
        self.same = False

    def _lowest(self, floors: np.ndarray) -> int:
        return int(min(floors[t] for t in self.stack.turns))

    def add(self, rows: np.ndarray, checked: bool = False) -> None:
        """Take rows (``checked``: known to obey the current floors)."""
        if self.floors is not None and len(rows) and not checked:
            rows = rows[rows[:, 5] >= self.floors[rows[:, 4]]]
        if len(rows) and not checked:
            self.same = False
        elif checked and not self.parts:  # a kept list obeys its floors: no need to thin it
            self.limit = self._limit(len(rows))
        if len(rows):
            self.parts.append(rows)
            self.size += len(rows)
            if self.size > self.limit:
                self._thin()

    def _thin(self) -> None:
        above = self.rows()
        floors = _floors(above, self.floors, self.ws, self.low, self.cap)
        if floors is None:
            self.limit = self._limit(self.size)
            return
        if floors is False:  # the tops alone are too many: each turn's first best only
            self.overflow = True
            floors = _tops_floors(above, self.floors, self.low)
            above = _first_rows(above[above[:, 5] >= floors[above[:, 4]]], self.b, self.ws)
        else:
            above = above[above[:, 5] >= floors[above[:, 4]]]
        self.floors, self.parts, self.size = floors, [above], len(above)
        self.limit = self._limit(self.size)
        self.need.cells = max(self.need.cells, self._lowest(floors))

    def _limit(self, size: int) -> int:
        """Thin again when the list doubles (at least ``THIN_MIN`` rows)."""
        return 2 * max(MAX_KEPT if self.cap is None else TOPS, size, THIN_MIN)

    def rows(self) -> np.ndarray:
        if not self.parts:
            return np.zeros((0, 6), np.intp)
        if len(self.parts) > 1:
            self.parts = [np.concatenate(self.parts)]
        return self.parts[0]

    def verdict(self):
        """The floors the rows obey (None: every pair reaching AP), or False: keep nothing."""
        if self.overflow:
            return False
        return self.floors


def _tops_floors(above: np.ndarray, floors, low: int) -> np.ndarray:
    """Per turn: its top score among ``above`` (``low`` for a turn without pairs), never
    below the old floors."""
    top = np.full(4, low, np.intp)
    np.maximum.at(top, above[:, 4], above[:, 5])
    return top if floors is None else np.maximum(top, floors)


def _first_rows(above: np.ndarray, b: LocalMap, ws: int) -> np.ndarray:
    """Per turn, the first of its pairs at its top score (``_first_best``'s order)."""
    keep = []
    for k in np.unique(above[:, 4]).tolist():
        rows = above[above[:, 4] == k]
        ties = rows[rows[:, 5] == rows[:, 5].max()]
        b_rows, b_cols = turn_corners(
            ties[:, 2] + b.origin[0], ties[:, 3] + b.origin[1], b.shape, ws, k
        )
        first = _first_in_order(ties[:, 0], ties[:, 1], b_rows, b_cols)
        keep.append(ties[first : first + 1])
    return np.concatenate(keep) if keep else above


#: from this many tied pairs on, the first is found by one key (else by a lexsort)
KEY_MIN = 64


def _first_in_order(a_rows, a_cols, b_rows, b_cols) -> int:
    """Index of the first of distinct window pairs in SPEC's tie order (A's window
    row-major, then B's). A long list (a pair's tied list can hold thousands of rows)
    by one combined integer key and an argmin, O(n) where a lexsort of four keys costs
    O(n log n); a short one by the lexsort (one numpy call instead of a dozen)."""
    if len(a_rows) < KEY_MIN:
        return int(np.lexsort((b_cols, b_rows, a_cols, a_rows))[0])
    keys = []
    for values in (a_rows, a_cols, b_rows, b_cols):
        low = values.min()
        keys.append((values - low, int(values.max() - low) + 1))
    (k0, _), (k1, s1), (k2, s2), (k3, s3) = keys
    return int(np.argmin(((k0 * s1 + k1) * s2 + k2) * s3 + k3))


def _floors(above: np.ndarray, floors: np.ndarray | None, ws: int, low: int, cap=None):
    """Per-turn floors that keep ``cap`` (default ``MAX_KEPT``) pairs of ``above`` at
    most (None: keep all; ``above`` holds pairs scoring ``low`` or more). ``cap``
    "tops": up to ``TOPS`` pairs as they are, else each turn's top scores only.

    A common threshold rises from the current floors until few enough pairs
    score it, but a turn's floor never passes its own top score, so every turn
    keeps its best pairs; if even the top scores alone pass ``MAX_KEPT``, those
    (up to ``MAX_TIES``; else False: keep nothing).
    """
    tops = cap == "tops"
    cap = TOPS if tops else MAX_KEPT if cap is None else cap
    if len(above) <= cap:
        return floors
    if floors is None:
        floors = np.full(4, low)
    if tops:  # each turn's top scores only (the threshold below would climb to them)
        raised = _tops_floors(above, floors, low)
        kept = np.count_nonzero(above[:, 5] >= raised[above[:, 4]])
        return raised if kept <= MAX_TIES else False
    size = ws * ws + 1
    counts = np.bincount(above[:, 4] * size + above[:, 5], minlength=4 * size).reshape(4, size)
    at_least = counts[:, ::-1].cumsum(axis=1)[:, ::-1]  # [turn, s]: pairs scoring s or more
    top = np.where(counts.any(axis=1), size - 1 - np.argmax(counts[:, ::-1] > 0, axis=1), 0)
    for threshold in range(int(floors.min()), size):
        raised = np.maximum(floors, np.minimum(threshold, top))
        kept = at_least[np.arange(4), raised].sum()
        if kept <= cap:
            return raised
    return raised if kept <= MAX_TIES else False  # the tops alone: keep them if we can


def _holds(above: np.ndarray, floors: np.ndarray, low: int) -> bool:
    """Does every turn whose floor was raised above ``low`` still have a pair at its
    floor or above? Only then is that turn's best among ``above``."""
    top = np.zeros(4, np.intp)
    np.maximum.at(top, above[:, 4], above[:, 5])
    return bool(((top >= floors) | (floors <= low)).all())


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
    """1-D arrays of one length as the columns of an (n, k) array (np.stack costs 4x more
    on short ones)."""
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


def _best_rows(above: np.ndarray, b: LocalMap, stack: TurnStack, ws: int) -> dict:
    """Per turn present in ``above``: the row of its best pair (see ``_first_best``)."""
    if len(above) == 0:
        return {}
    turn, agree = above[:, 4], above[:, 5]
    if len(stack.turns) == 1:
        return {stack.turns[0]: _first_best(above[agree == agree.max()], b, ws)}
    # scores are small ints: one count per (turn, score) gives every turn's top in one pass
    counts = np.bincount(turn * (ws * ws + 1) + agree, minlength=4 * (ws * ws + 1))
    seen = counts.reshape(4, ws * ws + 1) > 0
    top = ws * ws - np.argmax(seen[:, ::-1], axis=1)
    ties = above[agree == top[turn]]
    present = np.flatnonzero(seen.any(axis=1)).tolist()
    return {k: _first_best(ties[ties[:, 4] == k], b, ws) for k in present}


def _first_best(ties: np.ndarray, b: LocalMap, ws: int) -> tuple[int, ...]:
    """Of one turn's pairs at its top score, the first (row-major A window, then B
    *turned*), as a row of ``_Checked.above``. The order holds while the maps grow: a
    turned corner moves with B's shape by the same amount for every pair."""
    if len(ties) == 1:  # the usual case: no sorting
        return tuple(ties[0].tolist())
    b_rows, b_cols = ties[:, 2] + b.origin[0], ties[:, 3] + b.origin[1]
    b_rows, b_cols = turn_corners(b_rows, b_cols, b.shape, ws, int(ties[0, 4]))
    return tuple(ties[_first_in_order(ties[:, 0], ties[:, 1], b_rows, b_cols)].tolist())


def _match_of(row: tuple[int, ...], a: LocalMap, b: LocalMap, ws: int) -> Match:
    """A row of ``_Checked.above`` as a Match in the maps' array indices (B turned)."""
    a_r, a_c, b_r, b_c, k, agree = row
    b_window = turn_corners(b_r + b.origin[0], b_c + b.origin[1], b.shape, ws, k)
    a_window = (a_r + a.origin[0], a_c + a.origin[1])
    return Match(agree, ws, a_window, (int(b_window[0]), int(b_window[1])))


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
    touched = windows._onehot.get(("touched", cursor, old_bounds))  # (``WindowTable``)
    if touched is None:
        touched = touched_windows(local, cursor, old_bounds, ws)
    dirty = touched[windows.rows, windows.cols]
    got = windows._onehot[key] = Changes(dirty, np.flatnonzero(dirty), touched)
    return got


def _reaching(wa: Windows, ia, wb: Windows, jb, need: int) -> np.ndarray:
    """(n, 3) rows: index into the subsets of two window lists (None: all), agreeing
    cells, for the pairs reaching ``need``."""
    i, j, agree = pairs_at_least(wa, ia, wb, jb, max(need, 1))
    if len(i) == 0:
        return np.zeros((0, 3), np.intp)
    return _columns(i, j, agree)


def _frames(pairs, wa: Windows, wb: Windows, a: LocalMap, b: LocalMap) -> np.ndarray:
    """Window index pairs -> frame coordinates of both windows, with the score (B unturned)."""
    return _listed(pairs, wa, a, b, turn_stack(wb, "", (0,)))[:, [0, 1, 2, 3, 5]]


def pairs_reaching(a: LocalMap, b: LocalMap, wa: Windows, wb: Windows, need: int) -> np.ndarray:
    """Window pairs reaching ``need`` as the merge guard takes them (A frame row, col, B
    frame row, col, agreeing; ``wb`` as B's windows read, turned or not): every pair
    while they are few, else at least the best pair of each translation (most
    agreeing, then row-major A window: ``guard.candidates``'s order), so memory stays
    bounded by the number of translations however many pairs reach ``need``.
    """
    blocks = pair_blocks(wa, None, wb, None, Need(max(need, 1)))
    return _thinned(_frames(_columns(i, j, agree), wa, wb, a, b) for i, j, agree in blocks)


def _thinned(parts) -> np.ndarray:
    """Rows as ``pairs_reaching`` gives them, streamed: cut to each translation's best
    whenever they pass twice ``MAX_KEPT`` (or twice the last cut)."""
    kept, size, limit = [], 0, 2 * MAX_KEPT
    for part in parts:
        kept.append(part)
        size += len(part)
        if size > limit:
            kept = [best_per_translation(np.concatenate(kept))]
            size = len(kept[0])
            limit = 2 * max(MAX_KEPT, size)
    if not kept:
        return np.zeros((0, 5), np.intp)
    return kept[0] if len(kept) == 1 else np.concatenate(kept)


class TranslationBests:
    """The merge guard's candidates for one pair of maps (B turned or not), kept between
    proposals: each translation's best window pair reaching AP, updated from the pairs
    with a window changed since (listing every pair afresh is the cost of a low AP)."""

    def __init__(self, ws: int, need: int):
        self.ws, self.need = ws, need
        self._kept: _Bests | None = None

    def pairs(
        self,
        a: LocalMap,
        b: LocalMap,
        wa: Windows,
        wb: Windows,
        base: LocalMap | None = None,
        base_windows: Windows | None = None,
        turn: int = 0,
    ) -> np.ndarray:
        """Rows of ``best_per_translation`` for A against ``b`` (windows ``wa``, ``wb``).
        ``b`` may be ``base`` turned ``turn`` times (``base_windows`` its windows): its
        changes are then read from the unturned map's log."""
        base, base_windows = (b, wb) if base is None else (base, base_windows)
        kept = self._kept
        if kept is not None and (kept.uid_a, kept.uid_b) == (a.uid, base.uid):
            best = self._since(kept, a, b, wa, wb, base, base_windows, turn)
        else:
            best = best_per_translation(pairs_reaching(a, b, wa, wb, self.need))
        bounds = a.frame_bounds(), base.frame_bounds()
        if kept is None or best is not kept.best:  # int32: half the memory (a row per
            best = ranked_copy(best, np.int32)  # translation), still known as ranked
        self._kept = _Bests(a.uid, base.uid, len(a.log), len(base.log), *bounds, best)
        return best

    def _since(self, kept: _Bests, a, b, wa, wb, base, base_windows, turn) -> np.ndarray:
        """The kept bests, and every pair with a window changed since (scored afresh: A's
        changed windows against all of B's, B's changed ones against A's unchanged),
        reaching ``need`` (see ``_Bests`` for why that is exact)."""
        ws, need = self.ws, Need(max(self.need, 1))
        ca = changes_since(a, kept.cursor_a, kept.bounds_a, wa, ws)
        cb = changes_since(base, kept.cursor_b, kept.bounds_b, base_windows, ws)
        dirty_b = _turned_flags(cb.dirty, base_windows, base.shape, turn)
        index_b = np.flatnonzero(dirty_b)
        if not len(ca.index) and not len(index_b):
            return kept.best

        def changed():
            yield kept.best
            if len(ca.index):
                for i, j, agree in pair_blocks(wa, ca.index, wb, None, need):
                    yield _frames(_columns(ca.index[i], j, agree), wa, wb, a, b)
            if len(index_b):
                for i, j, agree in pair_blocks(wb, index_b, wa, None, need):
                    if len(ca.index):
                        clean = ~ca.dirty[j]
                        i, j, agree = i[clean], j[clean], agree[clean]
                    yield _frames(_columns(j, index_b[i], agree), wa, wb, a, b)

        return best_per_translation(_thinned(changed()))


def _turned_flags(flags: np.ndarray, windows: Windows, shape, turn: int) -> np.ndarray:
    """Per-window flags of a map's windows, in the order of its windows turned ``turn``
    times (``rotation.turn_windows`` sorts them row-major in the turned grid)."""
    if turn % 4 == 0 or len(flags) == 0:
        return flags
    rows, cols = turn_corners(windows.rows, windows.cols, shape, windows.ws, turn)
    return flags[np.lexsort((cols, rows))]


def _unchanged(above, a: LocalMap, b: LocalMap, touched_a, touched_b) -> np.ndarray:
    """Which kept pairs have two windows whose cells did not change (their score holds),
    given each map's ``touched_windows`` (None: nothing changed).

    A kept window lay inside the map's old extent, so ``touched`` covers it; with
    its cells unchanged it is still a candidate window.
    """
    same = np.ones(len(above), bool)
    for (row, col), local, touched in (((0, 1), a, touched_a), ((2, 3), b, touched_b)):
        if touched is not None:
            rows, cols = above[:, row] + local.origin[0], above[:, col] + local.origin[1]
            same &= ~touched[rows, cols]
    return same
