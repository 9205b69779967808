"""Rooms for the generator: open rectangles two walls apart, joined by alleys."""

from __future__ import annotations

from collections import deque

import numpy as np

Room = tuple[int, int, int, int]  # r0, c0, rows, cols


def place_rooms(h: int, w: int, k: int, rng: np.random.Generator) -> list[Room] | None:
    """K rectangles (r0, c0, rows, cols) inside the border, two wall cells apart."""
    placed: list[Room] = []
    for _ in range(k):
        for _try in range(200):
            rh, rw = int(rng.integers(2, 5)), int(rng.integers(2, 6))
            if rng.random() < 0.5:
                rh, rw = rw, rh
            if rh > h - 2 or rw > w - 2:
                continue
            room = (int(rng.integers(1, h - rh)), int(rng.integers(1, w - rw)), rh, rw)
            if all(_apart(room, other) for other in placed):
                placed.append(room)
                break
        else:
            return None
    return placed


def _apart(a: Room, b: Room) -> bool:
    ar, ac, ah, aw = a
    br, bc, bh, bw = b
    return ar >= br + bh + 2 or br >= ar + ah + 2 or ac >= bc + bw + 2 or bc >= ac + aw + 2


def _room_mask(shape: tuple[int, int], room: Room, grow: int = 0) -> np.ndarray:
    r0, c0, rh, rw = room
    mask = np.zeros(shape, dtype=bool)
    mask[max(r0 - grow, 0) : r0 + rh + grow, max(c0 - grow, 0) : c0 + rw + grow] = True
    return mask


def join_rooms(grid: np.ndarray, allowed: np.ndarray, rooms: list[Room]) -> bool:
    """Free the first room, then walk alleys to each nearest pending room and free it."""
    grid |= _room_mask(grid.shape, rooms[0])
    pending = list(rooms[1:])
    forbidden = np.zeros_like(grid)
    while pending:
        found = _path_to_room(grid, allowed & ~forbidden, pending)
        if found is None:
            return False
        path, room = found
        bad = _free_path(grid, path)
        if bad is not None:
            forbidden[bad] = True
            continue
        grid |= _room_mask(grid.shape, room)
        pending.remove(room)
    return True


def _free_path(grid: np.ndarray, path: list[tuple[int, int]]) -> tuple[int, int] | None:
    """Free the path cell by cell; on a cell that would make a 2x2 block undo and return it."""
    for i, cell in enumerate(path):
        if not fits(grid, *cell):
            for done in path[:i]:
                grid[done] = False
            return cell
        grid[cell] = True
    return None


def _path_to_room(
    grid: np.ndarray, allowed: np.ndarray, pending: list[Room]
) -> tuple[list[tuple[int, int]], Room] | None:
    """Breadth-first from the free region to a door cell of the nearest pending room.

    Sources in row-major order, neighbours N, E, S, W; on flat lists (cell
    ``i``, row stride ``w``: free and passable cells are inside the border, so
    ``i +- 1`` and ``i +- w`` stay on the map).
    """
    h, w = grid.shape
    near = np.zeros(grid.shape, dtype=bool)
    door_of: dict[int, Room] = {}  # the doors of two rooms never coincide (two walls apart)
    for room in pending:
        r0, c0, rh, rw = room
        near[max(r0 - 1, 0) : r0 + rh + 1, max(c0 - 1, 0) : c0 + rw + 1] = True
        sides = [(r0 - 1, c) for c in range(c0, c0 + rw)] + [
            (r0 + rh, c) for c in range(c0, c0 + rw)
        ]
        sides += [(r, c0 - 1) for r in range(r0, r0 + rh)] + [
            (r, c0 + rw) for r in range(r0, r0 + rh)
        ]
        for r, c in sides:
            if 0 <= r < h and 0 <= c < w and allowed[r, c]:
                door_of[r * w + c] = room
    passable = (allowed & ~grid & ~near).ravel().tolist()
    free = grid.ravel().tolist()
    parent = [-2] * (h * w)  # -2 not reached, -1 a source (a free cell)
    sources = np.flatnonzero(grid).tolist()
    for i in sources:
        parent[i] = -1
    queue = deque(sources)
    steps = (-w, 1, w, -1)  # N, E, S, W, the order of mapcheck.NEIGHBOURS
    while queue:
        i = queue.popleft()
        for d in steps:
            j = i + d
            if parent[j] != -2:
                continue
            if j in door_of:
                parent[j] = i
                return _unwind(parent, j, free, w), door_of[j]
            if passable[j]:
                parent[j] = i
                queue.append(j)
    return None


def _unwind(parent: list[int], cell: int, free: list[bool], w: int) -> list[tuple[int, int]]:
    """The path's new cells, from the free region out to ``cell``."""
    path = []
    while cell >= 0 and not free[cell]:
        path.append(divmod(cell, w))
        cell = parent[cell]
    return path[::-1]


def touches(grid: np.ndarray) -> np.ndarray:
    """Cells with a free 4-neighbour."""
    p = np.pad(grid, 1)
    return p[:-2, 1:-1] | p[2:, 1:-1] | p[1:-1, :-2] | p[1:-1, 2:]


def fits(grid: np.ndarray, r: int, c: int) -> bool:
    """Freeing (r, c) completes no 2x2 free block (keeps alleys and crisp room walls)."""
    for dr in (-1, 1):
        for dc in (-1, 1):
            if grid[r + dr, c] and grid[r, c + dc] and grid[r + dr, c + dc]:
                return False
    return True
