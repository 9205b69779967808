"""Quarter turns of local maps, windows and frame coordinates (issue 6: unknown headings).

A robot that starts facing east builds its map in its own frame: its "north" is
the true east. Two such maps line up only after one is turned. Everything here
turns *clockwise* by ``k`` quarter turns (``k`` taken mod 4):

- a frame coordinate (row, col) becomes (col, -row): north (-1, 0) becomes east
  (0, 1). Frame coordinates turn about the frame's origin (the robot's start),
  so a turned coordinate never moves when the map grows;
- a grid turns like ``np.rot90(grid, -k)``; walls, unknown and yellow stay, and a
  landmark value becomes the value of the turned open mask
  (``landmarks.rotation_table``; both shipped tables turn exactly);
- a map's candidate windows are the same windows, turned: we permute the cells
  of each window instead of searching the turned grid again, and stack the
  turns into one list (``TurnStack``) so one incremental matcher serves all.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from .landmarks import rotation_table
from .local_map import LocalMap
from .matching import Windows


def turn_pos(pos: tuple[int, int], k: int) -> tuple[int, int]:
    """A frame coordinate (or offset) turned clockwise ``k`` times about the origin."""
    r, c = pos
    for _ in range(k % 4):
        r, c = c, -r
    return (r, c)


def turn_codes(codes: np.ndarray, table_name: str, k: int) -> np.ndarray:
    """Landmark values (>= 0) replaced by their turned values; other codes unchanged."""
    if k % 4 == 0:
        return codes
    return _code_lut(table_name, k % 4)[codes.view(np.uint8)]


@cache
def _code_lut(table_name: str, k: int) -> np.ndarray:
    """256-entry lookup by the code's byte: landmark values turned, every other code kept."""
    lut = np.arange(256, dtype=np.uint8).view(np.int8).copy()
    rt = rotation_table(table_name, k)
    lut[: len(rt)] = rt
    return lut


def turn_grid(grid: np.ndarray, table_name: str, k: int) -> np.ndarray:
    """The grid turned clockwise ``k`` times, landmark values turned with it."""
    return np.ascontiguousarray(turn_codes(np.rot90(grid, -(k % 4)), table_name, k))


def turn_index(index: tuple[int, int], shape: tuple[int, int], k: int) -> tuple[int, int]:
    """An array index of a grid of ``shape`` after the grid turns clockwise ``k`` times."""
    (i, j), (h, w) = index, shape
    for _ in range(k % 4):
        i, j, h, w = j, h - 1 - i, w, h
    return (i, j)


def turned_map(local: LocalMap, table_name: str, k: int) -> LocalMap:
    """The map turned clockwise ``k`` times: a new LocalMap in the turned frame."""
    if k % 4 == 0:
        return local
    h, w = local.grid.shape
    return LocalMap(turn_grid(local.grid, table_name, k), turn_index(local.origin, (h, w), k))


def turn_corners(rows, cols, shape: tuple[int, int], ws: int, k) -> tuple[np.ndarray, np.ndarray]:
    """Top-left corners of WS x WS windows after their grid of ``shape`` turns clockwise ``k``
    times (``k`` one number, or one per window).

    The four candidates of a corner are (r, c), (c, h-ws-r), (h-ws-r, w-ws-c),
    (w-ws-c, r): turn k's row is candidate k and its column candidate k + 1.
    """
    h, w = shape
    rows, cols = np.asarray(rows), np.asarray(cols)
    if np.ndim(k) == 0:  # one turn for all (the usual case): two expressions, not four
        return _corner(rows, cols, h, w, ws, k % 4), _corner(rows, cols, h, w, ws, (k + 1) % 4)
    options = np.stack([rows, cols, h - ws - rows, w - ws - cols])
    at = np.arange(len(rows))
    k = np.broadcast_to(np.asarray(k) % 4, at.shape)
    return options[k, at], options[(k + 1) % 4, at]


def _corner(rows, cols, h: int, w: int, ws: int, option: int) -> np.ndarray:
    """Candidate ``option`` of ``turn_corners`` (see there)."""
    if option == 0:
        return rows
    if option == 1:
        return cols
    return h - ws - rows if option == 2 else w - ws - cols


def turned_cells(windows: Windows, table_name: str, k: int) -> np.ndarray:
    """Each window's codes as they read in the turned grid (row-major in the turned window)."""
    ws = windows.ws
    cells = np.rot90(windows.cells.reshape(-1, ws, ws), -(k % 4), axes=(1, 2))
    return turn_codes(np.ascontiguousarray(cells.reshape(-1, ws * ws)), table_name, k)


def turn_windows(windows: Windows, shape: tuple[int, int], table_name: str, k: int) -> Windows:
    """``candidate_windows`` of the turned grid, built by turning each window of the original.

    The same windows qualify (a window's count of informative cells does not
    depend on the turn); only their corners, cell order and landmark values
    change, and the list is sorted again into the turned grid's row-major order.
    """
    if k % 4 == 0 or len(windows.rows) == 0:
        return windows
    rows, cols = turn_corners(windows.rows, windows.cols, shape, windows.ws, k)
    order = np.lexsort((cols, rows))
    cells = turned_cells(windows, table_name, k)[order]
    return Windows(rows[order], cols[order], cells, windows.ws, windows.need)


@dataclass(frozen=True)
class TurnStack:
    """A map's candidate windows under several turns, stacked: one list for one matcher.

    Block t (``len(base)`` rows) holds every window of ``base`` turned by
    ``turns[t]``, in ``base``'s order; ``windows.rows``/``cols`` keep the corners
    in the *unturned* map, so a stacked window is named by (base window, turn)
    and the bookkeeping of the unturned map (dirty masks) serves all turns.
    """

    base: Windows
    windows: Windows
    turns: tuple[int, ...]

    def tiled(self, mask: np.ndarray) -> np.ndarray:
        """A per-base-window mask repeated for every turn (the stacked windows' mask)."""
        return mask if len(self.turns) == 1 else np.tile(mask, len(self.turns))

    def turn_of(self, j: np.ndarray) -> np.ndarray:
        """The turn of stacked windows ``j``."""
        if len(self.turns) == 1:
            return np.full(len(j), self.turns[0], dtype=np.intp)
        return np.asarray(self.turns, dtype=np.intp)[j // len(self.base.rows)]


def turn_stack(windows: Windows, table_name: str, turns: tuple[int, ...]) -> TurnStack:
    """``windows`` under ``turns``, stacked (the stacked windows are cached with the
    windows: one map version).

    Only the stacked windows are cached, never the ``TurnStack``: it refers back to
    ``windows``, and a cycle through the cache would keep every old map version (and
    its one-hot encodings, ~4 KB a window at WS 8) until the cyclic garbage collector
    ran: 116 MB held after 150 steps at WS 8 / AP 20 with the guard, 15 MB once freed.
    """
    if turns == (0,):
        return TurnStack(windows, windows, turns)
    key = ("turns", table_name, turns)
    stacked = windows._onehot.get(key)
    if stacked is None:
        n = len(windows.rows)
        stacked = windows._onehot[key] = Windows(
            np.tile(windows.rows, len(turns)),
            np.tile(windows.cols, len(turns)),
            np.concatenate([turned_cells(windows, table_name, k) for k in turns])
            if n
            else np.zeros((0, windows.ws**2), np.int8),
            windows.ws,
            windows.need,
        )
    return TurnStack(windows, stacked, turns)


@dataclass
class TurnCache:
    """Turned maps per (map uid, turn), rebuilt only when the map changed."""

    table_name: str

    def __post_init__(self) -> None:
        self._maps: dict[tuple[int, int], tuple[int, LocalMap]] = {}

    def turned(self, local: LocalMap, k: int) -> LocalMap:
        if k % 4 == 0:
            return local
        key = (local.uid, k % 4)
        cached = self._maps.get(key)
        if cached is None or cached[0] != local.version:
            cached = self._maps[key] = (local.version, turned_map(local, self.table_name, k))
        return cached[1]

    def keep_only(self, uids: set[int]) -> None:
        """Drop the turned copies of every map not in ``uids`` (maps replaced by an undo)."""
        for key in [key for key in self._maps if key[0] not in uids]:
            del self._maps[key]

    def forget(self, *uids: int) -> None:
        """Drop the turned copies of maps that are gone (merged into another)."""
        for uid in uids:
            for k in (1, 2, 3):
                self._maps.pop((uid, k), None)


#: spawn key of the generator that draws start headings (a child of the run's seed)
HEADING_STREAM = 601


def start_turns(headings: str, seed: int, robots: int) -> list[int]:
    """Each robot's true start heading as quarter turns clockwise from north (0 = N, 1 = E, ...).

    ``north``: all 0 (thesis). ``random``: drawn from a child of the run's seed,
    independent of the start cells and of everything else drawn in the run.
    """
    if headings == "north":
        return [0] * robots
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(HEADING_STREAM,)))
    return rng.integers(0, 4, size=robots).tolist()
