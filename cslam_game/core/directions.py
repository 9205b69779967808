"""The four moves of the grid, in the fixed order N, E, S, W used for every tie."""

from __future__ import annotations

from enum import IntEnum


class Heading(IntEnum):
    N = 0
    E = 1
    S = 2
    W = 3

    def left(self) -> Heading:
        return Heading((self - 1) % 4)

    def right(self) -> Heading:
        return Heading((self + 1) % 4)

    def back(self) -> Heading:
        return Heading((self + 2) % 4)


# (drow, dcol) per heading; north is row - 1
DIRECTIONS: tuple[tuple[int, int], ...] = ((-1, 0), (0, 1), (1, 0), (0, -1))
