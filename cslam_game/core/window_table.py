"""Every window of one map, kept in place while the map grows (issue 13 §2).

``matching.candidate_windows`` gathers the cells of every candidate window of a
map afresh; a matcher needs them once per map version, which late in a run is
once per step per map, and gathering them costs more than comparing the few
windows that changed. A map changes in a few cells a step (its log) and grows by
whole rows and columns, so we keep one row per window position (its cells, its
wall / landmark bits, its count of informative cells) and rewrite only the rows
of windows that cover a changed cell or reach beyond the old extent. A
version's candidate windows are then one selection of rows, equal to
``candidate_windows`` (the tests compare them on random maps).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .local_map import WALL, LocalMap
from .matching import Windows, box_sums, candidate_windows, pack_bits, window_offsets

#: bytes one map's windows may take at most (``window_bytes``); a run whose world-sized
#: map would need more is refused before it starts (``SimConfig.check_world``): the
#: windows grow with the map times WS², so a large WS on a large map would otherwise
#: run until the machine ran out of memory (WS 64 on a 2048x2048 map: ~55 GiB a map).
#: Every game setting (WS 2-8, either heading mode) fits on the largest map (2048 a
#: side: 3.8 GiB at WS 8 with random headings)
MAX_MAP_WINDOW_BYTES = 4 << 30

#: bytes of the transient a rewrite of rows gathers at once (each cell's int64 offset into
#: the grid, its packed-bit flags): a new map's table is written in slices of this size,
#: so the table, not its making, is what memory holds (a whole 2048x2048 map at WS 13
#: gathered at once peaked at three times the table)
GATHER_BYTES = 1 << 25

#: below this many window positions a map's windows are gathered afresh each version:
#: fewer numpy calls than keeping rows in place (measured crossover: 24x24-32x32 maps)
TABLE_MIN = 600


@dataclass
class WindowTable:
    """One row per WS x WS window position of a map (row-major), as of its ``version``."""

    ws: int
    uid: int = -1
    version: int = -1
    cursor: int = 0  #: the map's log length when the rows were last brought up to date
    bounds: tuple[int, int, int, int] = (0, 0, 0, 0)  #: the map's frame extent then
    cells: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), np.int8))
    bits: np.ndarray = field(default_factory=lambda: np.zeros((0, 1), np.uint64))
    informed: np.ndarray = field(default_factory=lambda: np.zeros(0, np.intp))
    #: (log cursor, extent) of the version before the last and ``touched_windows`` since
    #: then, or None (the last rows were all read anew)
    moved: tuple | None = None

    def windows(self, local: LocalMap, need: int) -> Windows:
        """``candidate_windows(local.grid, ws, need)``, from the rows brought up to date."""
        ws = self.ws
        h, w = local.grid.shape
        if min(h, w) < ws or (h - ws + 1) * (w - ws + 1) < TABLE_MIN:
            self.uid = -1  # small: gathering afresh costs less (all rows anew once large)
            return candidate_windows(local.grid, ws, need)
        self._sync(local)
        index = np.flatnonzero(self.informed >= max(need, 1))
        rows, cols = np.divmod(index, w - ws + 1)
        found = Windows(rows, cols, np.take(self.cells, index, axis=0), ws, need)
        found._onehot["bits"] = np.take(self.bits, index, axis=0)
        found._onehot["informed"] = np.take(self.informed, index)
        if self.moved is not None:  # what a matcher last here one version ago asks again
            cursor, bounds, stale = self.moved
            found._onehot[("touched", cursor, bounds)] = stale
        return found

    def _sync(self, local: LocalMap) -> None:
        """Rewrite the rows of windows that changed since the last call (all of them for
        another map, or when the map changed without logging the cells). The map holds a
        window (``windows`` gathers small maps' windows afresh)."""
        if (local.uid, local.version) == (self.uid, self.version):
            return
        ws = self.ws
        h, w = local.grid.shape
        bounds = local.frame_bounds()
        logged = len(local.log) > self.cursor or bounds != self.bounds
        self.moved = None
        if local.uid != self.uid or not logged or len(local.log) < self.cursor:
            self._grow(h, w, 0, 0, 0, 0)  # another map, or unlogged writes: every row anew
            stale = np.ones((h - ws + 1, w - ws + 1), bool)
        else:
            stale = self._moved(local, bounds)
            self.moved = (self.cursor, self.bounds, stale)
        index = np.flatnonzero(stale)
        step = max(1, GATHER_BYTES // (12 * ws * ws))  # (a cell's int64 offset, 4 flag bytes)
        for start in range(0, len(index), step):
            part = index[start : start + step]
            rows, cols = np.divmod(part, w - ws + 1)
            cells = local.grid.ravel()[(rows * w + cols)[:, None] + window_offsets(ws, w)]
            self.cells[part] = cells
            self.bits[part] = pack_bits(cells)
            self.informed[part] = np.count_nonzero(cells >= WALL, axis=1)
        self.uid, self.version, self.cursor, self.bounds = (
            local.uid, local.version, len(local.log), bounds
        )  # fmt: skip

    def _moved(self, local: LocalMap, bounds) -> np.ndarray:
        """Per window position of the grid now: is its row stale? Rows of the old extent
        move to their new positions; windows over logged cells or beyond the old extent
        are stale (``touched_windows``)."""
        h, w = local.grid.shape
        old_h, old_w = self.bounds[2] - self.bounds[0], self.bounds[3] - self.bounds[1]
        if (old_h, old_w) != (h, w):
            o_r, o_c = self.bounds[0] - bounds[0], self.bounds[1] - bounds[1]
            self._grow(h, w, old_h, old_w, o_r, o_c)
        return touched_windows(local, self.cursor, self.bounds, self.ws)

    def _grow(self, h: int, w: int, old_h: int, old_w: int, o_r: int, o_c: int) -> None:
        """New arrays for a grid of (h, w), the old rows moved to their new positions."""
        ws = self.ws
        ph, pw = h - ws + 1, w - ws + 1
        cells = np.zeros((ph * pw, ws * ws), np.int8)
        bits = np.zeros((ph * pw, _words(ws)), np.uint64)
        informed = np.zeros(ph * pw, np.intp)
        if min(old_h, old_w) >= ws and len(self.cells):
            oh, ow = old_h - ws + 1, old_w - ws + 1
            for new, old in ((cells, self.cells), (bits, self.bits), (informed, self.informed)):
                view = new.reshape(ph, pw, *new.shape[1:])
                view[o_r : o_r + oh, o_c : o_c + ow] = old.reshape(oh, ow, *old.shape[1:])
        self.cells, self.bits, self.informed = cells, bits, informed


#: up to this many changed cells, mark their windows one box each (else box-sum an image)
FEW_CHANGES = 32


def touched_windows(local: LocalMap, cursor: int, old_bounds, ws: int) -> np.ndarray:
    """Per window position (top-left, array coordinates): does the window cover a cell
    changed since log ``cursor`` or reach beyond the old extent ``old_bounds``?"""
    o_r, o_c = local.origin
    top, left, bottom, right = old_bounds
    top, left, bottom, right = top + o_r, left + o_c, bottom + o_r, right + o_c
    cells = local.log[cursor:]
    if len(cells) > FEW_CHANGES:
        changed = np.ones(local.grid.shape, dtype=bool)
        changed[top:bottom, left:right] = False
        at = np.array(cells, dtype=np.intp)
        changed[at[:, 0] + o_r, at[:, 1] + o_c] = True
        return box_sums(changed, ws) > 0
    h, w = local.grid.shape
    touched = np.zeros((h - ws + 1, w - ws + 1), dtype=bool)
    touched[: max(top, 0)] = touched[max(bottom - ws + 1, 0) :] = True  # new rows
    touched[:, : max(left, 0)] = touched[:, max(right - ws + 1, 0) :] = True  # new columns
    for row, col in cells:  # the windows covering the cell: top-left within ws - 1 above-left
        r, c = row + o_r, col + o_c
        touched[max(r - ws + 1, 0) : r + 1, max(c - ws + 1, 0) : c + 1] = True
    return touched


def window_bytes(shape: tuple[int, int], ws: int, turns: int = 1) -> int:
    """Bytes the windows of a map of ``shape`` may hold at WS ``ws`` once matched: the
    table's row per window position (cells, packed bits, informed count), the current
    version's candidate list (corners, cells, bits, count, and what the matchers derive
    from it: sure cells for numpy's scorer or bit planes for the compiled one), and
    with ``turns`` > 1 its stack of turned windows (as much again per turn).
    Every position counted: late in a run nearly every window is a candidate."""
    positions = max(shape[0] - ws + 1, 0) * max(shape[1] - ws + 1, 0)
    cells, bits = ws * ws, 8 * _words(ws)
    row = cells + bits + 8
    planes = 8 * (2 + 7) * -(-cells // 64)  # wall, landmark and up to 7 value-bit planes
    derived = max(cells, planes)  # a run scores with one of the two
    listed = 16 + row + derived
    stacked = turns * listed if turns > 1 else 0
    return positions * (row + listed + stacked)


def _words(ws: int) -> int:
    """64-bit words of a window's packed wall / landmark bits (``pack_bits``)."""
    return -(-2 * ws * ws // 64)
