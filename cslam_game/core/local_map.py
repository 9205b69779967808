"""A robot's (or merged group's) map in its own frame (thesis §4.2.4, SPEC "Robots and local maps").

The map is an int8 array that always spans exactly the known extent; it grows by
whole rows and columns. Frame coordinates are relative to the start cell of the
robot whose frame this is: frame (0, 0) sits at array index ``origin``.
"""

from __future__ import annotations

import itertools

import numpy as np

# Cell codes. Landmark values (visited cells) are the non-negative codes.
UNKNOWN = -3  #: the thesis's 'C'
YELLOW = -2  #: the thesis's 'B': known free, not yet visited
WALL = -1  #: the thesis's 'A'

_ids = itertools.count()


def is_free_code(code: int) -> bool:
    return code == YELLOW or code >= 0


def informative(grid: np.ndarray) -> np.ndarray:
    """Cells that can agree in matching: walls and landmark values."""
    return grid >= WALL


def free_mask(grid: np.ndarray) -> np.ndarray:
    return (grid == YELLOW) | (grid >= 0)


class LocalMap:
    """Growable grid of cell codes with a frame origin and a change counter.

    ``version`` changes on every write, so matchers and planners can cache
    per (``uid``, ``version``).
    """

    __slots__ = ("grid", "origin", "version", "yellow", "uid", "log", "_flat")

    def __init__(self, grid: np.ndarray, origin: tuple[int, int]):
        self.grid = np.ascontiguousarray(grid, dtype=np.int8)
        self.origin = (int(origin[0]), int(origin[1]))
        self.version = 0
        self.yellow = int(np.count_nonzero(self.grid == YELLOW))
        self.uid = next(_ids)
        #: frame cells in the order they were written: lets matchers re-examine only what changed
        self.log: list[tuple[int, int]] = []
        #: padded codes and not-walkable flags for searches, kept up to date by ``set``
        self._flat: tuple[list[int], bytearray] | None = None

    @classmethod
    def initial(cls) -> LocalMap:
        """The 3x3 all-unknown block around a robot at frame (0, 0), before it senses."""
        return cls(np.full((3, 3), UNKNOWN, dtype=np.int8), (1, 1))

    def copy(self) -> LocalMap:
        return LocalMap(self.grid.copy(), self.origin)

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.shape  # type: ignore[return-value]

    def frame_bounds(self) -> tuple[int, int, int, int]:
        """(top, left, bottom, right) in frame coordinates, bottom/right exclusive."""
        h, w = self.grid.shape
        top, left = -self.origin[0], -self.origin[1]
        return top, left, top + h, left + w

    def get(self, row: int, col: int) -> int:
        """Code at frame (row, col); unknown outside the known extent."""
        r, c = row + self.origin[0], col + self.origin[1]
        h, w = self.grid.shape
        if 0 <= r < h and 0 <= c < w:
            return self.grid.item(r, c)
        return UNKNOWN

    def around(self, row: int, col: int) -> tuple[int, int, int, int, int]:
        """Codes of the N, E, S, W neighbours of frame (row, col), then of the cell itself.

        Sensing and planning read these five on every step of every robot: one
        bounds check for all five where the cell lies inside the map.
        """
        r, c = row + self.origin[0], col + self.origin[1]
        h, w = self.grid.shape
        if 0 < r < h - 1 and 0 < c < w - 1:
            item = self.grid.item
            return item(r - 1, c), item(r, c + 1), item(r + 1, c), item(r, c - 1), item(r, c)
        get = self.get
        return (
            get(row - 1, col),
            get(row, col + 1),
            get(row + 1, col),
            get(row, col - 1),
            get(row, col),
        )

    def set(self, row: int, col: int, code: int) -> None:
        r, c = row + self.origin[0], col + self.origin[1]
        h, w = self.grid.shape
        if not (0 <= r < h and 0 <= c < w):
            self._grow_to(row, col)
            r, c = row + self.origin[0], col + self.origin[1]
        old = self.grid.item(r, c)
        if old == code:
            return
        self.grid[r, c] = code
        if self._flat is not None:
            index = (r + 1) * (self.grid.shape[1] + 2) + c + 1
            self._flat[0][index] = code
            self._flat[1][index] = code != YELLOW and code < 0
        self.yellow += (code == YELLOW) - (old == YELLOW)
        self.version += 1
        self.log.append((row, col))

    def _grow_to(self, row: int, col: int) -> None:
        top, left, bottom, right = self.frame_bounds()
        ntop, nleft = min(top, row), min(left, col)
        nbottom, nright = max(bottom, row + 1), max(right, col + 1)
        grid = np.full((nbottom - ntop, nright - nleft), UNKNOWN, dtype=np.int8)
        grid[top - ntop : bottom - ntop, left - nleft : right - nleft] = self.grid
        self.grid = grid
        self.origin = (-ntop, -nleft)
        self.version += 1
        self._flat = None

    def padded_flat(self) -> tuple[list[int], int, bytearray]:
        """The grid with a one-cell unknown border, flat: codes, row width, and not-walkable flags.

        Searches read Python ints with no bounds checks and start from a copy of
        the flags (walls and unknown cells count as seen). Built once per extent;
        ``set`` keeps it current, so a search costs no numpy call.
        """
        if self._flat is None:
            h, w = self.grid.shape
            padded = np.full((h + 2, w + 2), UNKNOWN, dtype=np.int8)
            padded[1:-1, 1:-1] = self.grid  # (np.pad costs more than the search itself)
            padded = padded.ravel()
            blocked = bytearray(((padded != YELLOW) & (padded < 0)).astype(np.uint8).tobytes())
            self._flat = (padded.tolist(), blocked)
        return self._flat[0], self.grid.shape[1] + 2, self._flat[1]

    def known_cells(self) -> int:
        return int(np.count_nonzero(self.grid != UNKNOWN))
