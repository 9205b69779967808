"""Checks on a true map: what makes a grid usable for a run (SPEC "World").

One place for the rules, so a ``WorldMap`` built in code, one read from a
file and one made by the generator are refused alike. Errors are
``MapError``s; ``lines`` maps grid rows to file lines so they point into the
file. Also the grid measures other modules need (regions, loops, dead ends).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..errors import MapError

NEIGHBOURS = ((-1, 0), (0, 1), (1, 0), (0, -1))  # N, E, S, W

Where = Callable[[int, int], tuple[int, int]]


def validate_world(world, source: str | None = None, lines: Sequence[int] | None = None) -> None:
    """Refuse a world no run could use: no free cell, bad marker, split free space.

    ``lines[r]`` is the file line of grid row ``r`` (default ``r + 1``), so
    errors point into the file; columns are ``c + 1``.
    """
    check_grid(world.free, world.markers, world.name if source is None else source, lines)


def check_grid(
    free: object,
    markers: object,
    source: object,
    lines: Sequence[int] | None = None,
) -> None:
    """``validate_world`` on the parts of a world (before a ``WorldMap`` exists)."""
    source = source if isinstance(source, str) else repr(source)
    if not isinstance(free, np.ndarray) or free.ndim != 2 or free.dtype != bool or 0 in free.shape:
        raise MapError(source, 0, 0, "the grid must be a non-empty 2-D bool array")

    def where(r: int, c: int) -> tuple[int, int]:
        return (lines[r] if lines else r + 1), c + 1

    if not free.any():
        raise MapError(source, where(0, 0)[0], 1, "no free cell: the map needs a '.' somewhere")
    _check_markers(free, markers, source, where)
    _check_connected(free, source, where)


def _check_markers(free: np.ndarray, markers: object, source: str, where: Where) -> None:
    if not isinstance(markers, Mapping):
        raise MapError(source, 0, 0, f"markers must be a dict robot -> (row, col), not {markers!r}")
    h, w = free.shape
    for robot in markers:
        number = isinstance(robot, int | np.integer) and not isinstance(robot, bool)
        if not number or not 1 <= robot <= 9:
            raise MapError(source, 0, 0, f"start marker {robot!r} is not a robot number 1-9")
    for robot, cell in sorted(markers.items()):
        if not _is_cell(cell):
            raise MapError(source, 0, 0, f"start marker {robot} at {cell!r} is not a (row, col)")
        r, c = cell
        if not (0 <= r < h and 0 <= c < w):
            raise MapError(source, 0, 0, f"start marker {robot} at {cell} is outside the grid")
        if not free[r, c]:
            raise MapError(source, *where(r, c), f"start marker {robot} on a wall")


def _is_cell(cell: object) -> bool:
    if not isinstance(cell, tuple | list) or len(cell) != 2:
        return False
    return all(isinstance(v, int | np.integer) and not isinstance(v, bool) for v in cell)


def _check_connected(free: np.ndarray, source: str, where: Where) -> None:
    labels, count = components(free)
    if count == 1:
        return
    first = np.argwhere(free)[0]
    other = np.argwhere((labels != labels[tuple(first)]) & free)[0]
    line, col = where(*first)
    problem = (
        f"free space is not connected: {count} separate regions; "
        f"this cell cannot be reached from line {line}, col {col}; "
        "'cslam maps import' keeps the largest area"
    )
    raise MapError(source, *where(*other), problem)


def components(free: np.ndarray) -> tuple[np.ndarray, int]:
    """4-neighbour regions of free cells: labels (0 on walls, 1.. on free) and their count.

    Regions are numbered in row-major order of their first cell. A depth-first
    fill over a flat, padded list: linear in the area, no numpy scalar indexing.
    """
    h, w = free.shape
    width = w + 2
    padded = np.pad(free, 1)
    cells = padded.ravel().tolist()
    labels = [0] * len(cells)
    steps = (-width, 1, width, -1)
    count = 0
    for start in np.flatnonzero(padded).tolist():
        if labels[start]:
            continue
        count += 1
        labels[start] = count
        stack = [start]
        while stack:
            i = stack.pop()
            for d in steps:
                j = i + d
                if cells[j] and not labels[j]:
                    labels[j] = count
                    stack.append(j)
    grid = np.array(labels, dtype=np.int32).reshape(h + 2, width)
    return grid[1:-1, 1:-1], count


def largest_region(free: np.ndarray) -> tuple[np.ndarray, int]:
    """The largest 4-connected free region (the first in row-major order on a tie) and the
    number of regions there were."""
    labels, count = components(free)
    if count <= 1:
        return free.copy(), count
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    sizes[0] = -1
    return labels == int(np.argmax(sizes)), count


def has_cycle(free: np.ndarray) -> bool:
    """A connected grid graph has a loop iff it has at least as many edges as cells."""
    edges = int((free[1:] & free[:-1]).sum() + (free[:, 1:] & free[:, :-1]).sum())
    return edges >= int(free.sum())


def has_dead_end(free: np.ndarray) -> bool:
    """Some free cell has exactly one free neighbour."""
    return bool((free & (neighbour_count(free) == 1)).any())


def neighbour_count(free: np.ndarray) -> np.ndarray:
    """Per cell, how many of its 4 neighbours are free."""
    p = np.pad(free, 1).astype(np.int8)
    return p[:-2, 1:-1] + p[2:, 1:-1] + p[1:-1, :-2] + p[1:-1, 2:]
