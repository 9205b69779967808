"""Rooms for the generator: open rectangles two walls apart, joined by alleys."""

from __future__ import annotations

from collections import deque

import numpy as np

from .mapcheck import NEIGHBOURS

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
    """Breadth-first from the free region to a door cell of the nearest pending room."""
    shape = grid.shape
    near = np.zeros(shape, dtype=bool)
    door_of: dict[tuple[int, int], Room] = {}
    for room in pending:
        inside = _room_mask(shape, room)
        near |= _room_mask(shape, room, 1)
        for r, c in np.argwhere(touches(inside) & ~inside & allowed).tolist():
            door_of[(r, c)] = room
    passable = allowed & ~grid & ~near
    parent: dict[tuple[int, int], tuple[int, int] | None] = {}
    queue = deque()
    for cell in map(tuple, np.argwhere(grid).tolist()):
        parent[cell] = None
        queue.append(cell)
    while queue:
        r, c = queue.popleft()
        for dr, dc in NEIGHBOURS:
            nxt = (r + dr, c + dc)
            if nxt in parent:
                continue
            if nxt in door_of:
                parent[nxt] = (r, c)
                return _unwind(parent, nxt, grid), door_of[nxt]
            if passable[nxt]:
                parent[nxt] = (r, c)
                queue.append(nxt)
    return None


def _unwind(parent: dict, cell: tuple[int, int] | None, grid: np.ndarray) -> list[tuple[int, int]]:
    """The path's new cells, from the free region out to ``cell``."""
    path = []
    while cell is not None and not grid[cell]:
        path.append(cell)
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
