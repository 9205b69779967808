"""The true world: a grid of wall and free cells (SPEC "World").

Only the simulator sees it; robots learn it through ``sensing``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import MapError

#: the longest side of a map a run reads (Moving AI's largest benchmark maps are 1024 a
#: side): memory grows with the cells (~160 bytes a cell in a run), so a larger map is
#: refused when read, in one line, rather than filling the machine's memory
MAX_MAP_SIDE = 2048


@dataclass(frozen=True)
class WorldMap:
    """A validated true map. ``free[r, c]`` is True on free cells; outside the grid is wall.

    Built in code or read from a file, it is checked alike on creation
    (``mapcheck``): a 2-D bool grid with a free cell, one connected free region,
    markers 1-9 on free cells inside the grid; otherwise a ``MapError``.
    """

    free: np.ndarray
    name: str = "map"
    #: fixed start cells from the map file's digit markers: robot number (1-9) -> (row, col)
    markers: dict[int, tuple[int, int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from .mapcheck import check_grid  # mapcheck reads worlds; imported late to avoid a cycle

        if not isinstance(self.name, str):
            raise MapError(repr(self.name), 0, 0, "a map's name must be a string")
        check_grid(self.free, self.markers, self.name)

    @classmethod
    def checked(cls, free: np.ndarray, name: str, markers: dict[int, tuple[int, int]]) -> WorldMap:
        """A world from parts ``mapcheck.check_grid`` has just passed (a reader that checked
        them with file lines for its messages): skips the second, identical check."""
        if not isinstance(name, str):
            raise MapError(repr(name), 0, 0, "a map's name must be a string")
        world = object.__new__(cls)
        for key, value in (("free", free), ("name", name), ("markers", markers)):
            object.__setattr__(world, key, value)
        return world

    @property
    def shape(self) -> tuple[int, int]:
        return self.free.shape  # type: ignore[return-value]

    @property
    def free_cells(self) -> int:
        return int(self.free.sum())

    def is_free(self, row: int, col: int) -> bool:
        h, w = self.free.shape
        return 0 <= row < h and 0 <= col < w and bool(self.free[row, col])

    @cached_property
    def open_masks(self) -> list[list[int]]:
        """Per cell, the 4-bit mask of free neighbours (N=1, E=2, S=4, W=8), as nested lists.

        What a robot's sensors report on that cell; precomputed for the step loop.
        """
        padded = np.pad(self.free, 1, constant_values=False)
        masks = (
            padded[:-2, 1:-1] * 1
            + padded[1:-1, 2:] * 2
            + padded[2:, 1:-1] * 4
            + padded[1:-1, :-2] * 8
        )
        return masks.tolist()

    def free_list(self) -> list[tuple[int, int]]:
        """Free cells in row-major order (the order seeded start draws index into)."""
        rows, cols = np.nonzero(self.free)
        return list(zip(rows.tolist(), cols.tolist()))

    def alleys_only(self) -> bool:
        """True when no 2x2 block is entirely free (the thesis's assumption 6)."""
        f = self.free
        return not bool((f[:-1, :-1] & f[1:, :-1] & f[:-1, 1:] & f[1:, 1:]).any())
