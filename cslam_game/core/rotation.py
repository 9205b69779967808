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
  of each window instead of searching the turned grid again.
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


class _TurnedLog:
    """A map's change log read in turned frame coordinates (only ``len`` and slices)."""

    __slots__ = ("base", "k")

    def __init__(self, base: list[tuple[int, int]], k: int):
        self.base, self.k = base, k

    def __len__(self) -> int:
        return len(self.base)

    def __getitem__(self, item):
        if isinstance(item, slice):
            return [turn_pos(p, self.k) for p in self.base[item]]
        return turn_pos(self.base[item], self.k)


def turned_map(local: LocalMap, table_name: str, k: int) -> LocalMap:
    """The map turned clockwise ``k`` times: a new LocalMap in the turned frame.

    It keeps the original's ``uid`` and reads its log turned, so incremental
    matching can follow it across versions as it follows the original.
    """
    if k % 4 == 0:
        return local
    h, w = local.grid.shape
    turned = LocalMap(turn_grid(local.grid, table_name, k), turn_index(local.origin, (h, w), k))
    turned.uid = local.uid
    turned.version = local.version
    turned.log = _TurnedLog(local.log, k)  # type: ignore[assignment]
    return turned


def turn_windows(windows: Windows, shape: tuple[int, int], table_name: str, k: int) -> Windows:
    """``candidate_windows`` of the turned grid, built by turning each window of the original.

    The same windows qualify (a window's count of informative cells does not
    depend on the turn); only their corners, cell order and landmark values
    change, and the list is sorted again into the turned grid's row-major order.
    """
    k %= 4
    if k == 0 or len(windows.rows) == 0:
        return windows
    ws = windows.ws
    rows, cols, (h, w) = windows.rows, windows.cols, shape
    for _ in range(k):  # a window's top-left after one clockwise turn
        rows, cols, h, w = cols, h - ws - rows, w, h
    cells = np.rot90(windows.cells.reshape(-1, ws, ws), -k, axes=(1, 2)).reshape(-1, ws * ws)
    order = np.lexsort((cols, rows))
    cells = turn_codes(cells[order], table_name, k)
    return Windows(rows[order], cols[order], np.ascontiguousarray(cells), ws, windows.need)


@dataclass
class TurnCache:
    """Turned maps and windows per (map uid, turn), rebuilt only when the map changed."""

    table_name: str

    def __post_init__(self) -> None:
        self._maps: dict[tuple[int, int], tuple[int, LocalMap, Windows]] = {}

    def get(self, local: LocalMap, windows: Windows, k: int) -> tuple[LocalMap, Windows]:
        if k % 4 == 0:
            return local, windows
        key = (local.uid, k % 4)
        cached = self._maps.get(key)
        if cached is None or cached[0] != local.version:
            turned = turned_map(local, self.table_name, k)
            cached = (local.version, turned, turn_windows(windows, local.shape, self.table_name, k))
            self._maps[key] = cached
        return cached[1], cached[2]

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
