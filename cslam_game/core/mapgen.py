"""The map generator: seeded random maps with a walled border and one free region.

Alleys-only mazes (no 2x2 free block, the thesis's assumption) with loops and
dead ends, optionally with open rooms (``maprooms``). Only
``numpy.random.default_rng(seed)`` is used, so a seed gives one map.
"""

from __future__ import annotations

import numpy as np

from ..errors import CslamError
from ..wording import counted
from .mapcheck import NEIGHBOURS, has_cycle, has_dead_end, neighbour_count
from .maprooms import fits, join_rooms, place_rooms, touches
from .world import WorldMap

MAX_SIDE = 1000


def generate_map(size: int | tuple[int, int], free: int, seed: int, rooms: int = 0) -> WorldMap:
    """A seeded random map: walled border, one connected region of exactly ``free`` cells.

    With ``rooms=0`` it is alleys only: a maze grown over the whole lattice of
    odd cells (so no 2x2 block can ever be free), trimmed at random dead ends
    down to the count, then given about one extra opening per 25 cells for
    loops. ``rooms=K`` first carves K open rectangles (2x2 up to 4x5, either
    way round, two walls apart) and joins them by alleys.
    Only ``numpy.random.default_rng(seed)`` is used, so a seed gives one map.
    """
    h, w = _check_size(size)
    _check_int("free", free, 1)
    _check_int("seed", seed, 0)
    _check_int("rooms", rooms, 0)
    limit = capacity(h, w) if rooms == 0 else (h - 2) * (w - 2)
    if free > limit:
        kind = "an alleys-only" if rooms == 0 else "a"
        raise CslamError(f"free={free} does not fit: {kind} {h}x{w} map holds at most {limit}")
    grid = _best_attempt(h, w, free, rooms, np.random.default_rng(seed))
    if grid is None:
        raise CslamError(
            f"could not fit {counted(free, 'free cell')} with {counted(rooms, 'room')} into "
            f"{h}x{w}; try another --rooms, other --free or a bigger --size"
        )
    suffix = f"-rooms{rooms}" if rooms else ""
    world = WorldMap(free=grid, name=f"gen{h}x{w}-free{free}-seed{seed}{suffix}")
    return world


def _check_size(size: int | tuple[int, int]) -> tuple[int, int]:
    dims = (size, size) if isinstance(size, int) and not isinstance(size, bool) else size
    if not isinstance(dims, tuple) or len(dims) != 2:
        raise CslamError(f"size must be an int or a (rows, cols) pair, not {size!r}")
    for side in dims:
        _check_int("size", side, 3)
        if side > MAX_SIDE:
            raise CslamError(f"size must be at most {MAX_SIDE}, not {side}")
    return int(dims[0]), int(dims[1])


def _check_int(what: str, value: object, low: int) -> None:
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < low:
        raise CslamError(f"{what} must be an integer >= {low}, not {value!r}")


def _allowed(h: int, w: int) -> np.ndarray:
    """Interior cells not at (even, even): any subset of them is alleys only."""
    rows, cols = np.indices((h, w))
    inside = (rows > 0) & (rows < h - 1) & (cols > 0) & (cols < w - 1)
    return inside & ~((rows % 2 == 0) & (cols % 2 == 0))


def capacity(h: int, w: int) -> int:
    """Most free cells of an alleys-only map this generator makes (all allowed cells)."""
    return (h - 2) * (w - 2) - ((h - 2) // 2) * ((w - 2) // 2)


def _best_attempt(
    h: int, w: int, free: int, rooms: int, rng: np.random.Generator
) -> np.ndarray | None:
    """Retry until the map has a loop and a dead end (when that is possible at all)."""
    best = None
    for _ in range(20 if h * w <= 2500 else 3):
        grid = _attempt(h, w, free, rooms, rng)
        if grid is not None:
            best = grid
            if has_cycle(grid) and has_dead_end(grid):
                break
    return best


def _attempt(
    h: int, w: int, target: int, rooms: int, rng: np.random.Generator
) -> np.ndarray | None:
    """One try: rooms and their joining alleys, maze, trim, loops; None if it cannot fit."""
    grid = np.zeros((h, w), dtype=bool)
    allowed = _allowed(h, w)
    if rooms:
        placed = place_rooms(h, w, rooms, rng)
        if placed is None or not join_rooms(grid, allowed, placed):
            return None
    else:
        nodes = np.argwhere(allowed & (np.indices((h, w)) % 2 == 1).all(axis=0))
        grid[tuple(nodes[rng.integers(len(nodes))])] = True
    base = int(grid.sum())
    if base > target:
        return None
    extra = target - base
    loops = 0 if extra < 8 else max(1, extra // 25)
    keep = grid.copy()  # the rooms and their joins (or the start cell) are never trimmed
    _grow_tree(grid, rng)
    if not _prune(grid, target - loops, rng, keep):
        return None
    return grid if _fill_single(grid, allowed, target, rng) else None


def _fits_mask(grid: np.ndarray) -> np.ndarray:
    """``fits`` for every cell at once."""
    h, w = grid.shape
    p = np.pad(grid, 1)

    def at(dr: int, dc: int) -> np.ndarray:
        return p[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]

    ok = np.ones_like(grid)
    for dr in (-1, 1):
        for dc in (-1, 1):
            ok &= ~(at(dr, 0) & at(0, dc) & at(dr, dc))
    return ok


def _grow_tree(grid: np.ndarray, rng: np.random.Generator) -> None:
    """Growing-tree maze over the whole odd lattice: each step frees a passage and a node.

    Mostly it extends the newest node (long winding corridors), sometimes a
    random one (side branches).
    """
    active = [(r, c) for r, c in np.argwhere(grid).tolist() if r % 2 and c % 2]
    while active:
        i = len(active) - 1 if rng.random() < 0.75 else int(rng.integers(len(active)))
        step = _grow_from(grid, *active[i], rng)
        if step is None:
            active.pop(i)
        else:
            active.append(step)


def _prune(grid: np.ndarray, target: int, rng: np.random.Generator, keep: np.ndarray) -> bool:
    """Remove random dead-end cells down to ``target``: the maze still spans the square."""
    count = int(grid.sum())
    while count > target:
        ends = np.flatnonzero(grid & ~keep & (neighbour_count(grid) == 1))
        if not len(ends):
            return False
        grid.flat[ends[rng.integers(len(ends))]] = False
        count -= 1
    return True


def _grow_from(
    grid: np.ndarray, r: int, c: int, rng: np.random.Generator
) -> tuple[int, int] | None:
    """Free a passage and the node behind it in a random open direction; the new node."""
    h, w = grid.shape
    for k in rng.permutation(4).tolist():
        dr, dc = NEIGHBOURS[k]
        nr, nc, er, ec = r + 2 * dr, c + 2 * dc, r + dr, c + dc
        if not (0 < nr < h - 1 and 0 < nc < w - 1) or grid[nr, nc] or grid[er, ec]:
            continue
        if fits(grid, er, ec):
            grid[er, ec] = True
            if fits(grid, nr, nc):
                grid[nr, nc] = True
                return nr, nc
            grid[er, ec] = False
    return None


def _fill_single(
    grid: np.ndarray, allowed: np.ndarray, target: int, rng: np.random.Generator
) -> bool:
    """Add single cells up to ``target``: loop openings first, then stubs (a stub first if
    there is no dead end yet)."""
    count = int(grid.sum())
    while count < target:
        open_ = allowed & ~grid & _fits_mask(grid)
        loop, touch = open_ & _closes_loop(grid), open_ & touches(grid)
        order = (loop, touch) if has_dead_end(grid) else (touch & ~loop, loop, touch)
        for mask in order:
            cells = np.flatnonzero(mask)
            if len(cells):
                grid.flat[cells[rng.integers(len(cells))]] = True
                count += 1
                break
        else:
            return False
    return True


def _closes_loop(grid: np.ndarray) -> np.ndarray:
    """Cells whose two opposite neighbours (N+S or E+W) are free: freeing one makes a loop."""
    p = np.pad(grid, 1)
    return (p[:-2, 1:-1] & p[2:, 1:-1]) | (p[1:-1, :-2] & p[1:-1, 2:])
