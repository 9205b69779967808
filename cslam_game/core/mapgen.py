"""The map generator: seeded random maps with a walled border and one free region.

Alleys-only mazes (no 2x2 free block, the thesis's assumption) with loops and
dead ends, optionally with open rooms (``maprooms``). Only
``numpy.random.default_rng(seed)`` is used, so a seed gives one map.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import CslamError
from ..wording import counted
from .mapcheck import NEIGHBOURS, has_cycle, has_dead_end, neighbour_count
from .maprooms import join_rooms, place_rooms, touches
from .rankset import RankedSet
from .world import WorldMap

MAX_SIDE = 1000
Progress = Callable[[str], None]
Tick = Callable[[str, int, int], None]  # phase, done, total
TICK_EVERY = 20000  # cells between two progress lines


def generate_map(
    size: int | tuple[int, int],
    free: int,
    seed: int,
    rooms: int = 0,
    progress: Progress | None = None,
) -> WorldMap:
    """A seeded random map: walled border, one connected region of exactly ``free`` cells.

    With ``rooms=0`` it is alleys only: a maze grown over the whole lattice of
    odd cells (so no 2x2 block can ever be free), trimmed at random dead ends
    down to the count, then given about one extra opening per 25 cells for
    loops. ``rooms=K`` first carves K open rectangles (2x2 up to 4x5, either
    way round, two walls apart) and joins them by alleys.
    Only ``numpy.random.default_rng(seed)`` is used, so a seed gives one map.
    Time and memory grow about linearly with the area; ``progress`` (if given)
    gets a line like "attempt 1 of 3: trimming dead ends 40%" now and then.
    """
    h, w = check_size(size)
    check_int("free", free, 1)
    check_int("seed", seed, 0)
    check_int("rooms", rooms, 0)
    limit = capacity(h, w) if rooms == 0 else (h - 2) * (w - 2)
    if free > limit:
        kind = "an alleys-only" if rooms == 0 else "a"
        raise CslamError(f"free={free} does not fit: {kind} {h}x{w} map holds at most {limit}")
    _check_rooms(h, w, free, rooms)
    grid = _best_attempt(h, w, free, rooms, np.random.default_rng(seed), progress)
    if grid is None:
        raise CslamError(
            f"could not fit {counted(free, 'free cell')} with {counted(rooms, 'room')} into "
            f"{h}x{w}; try another --rooms, other --free or a bigger --size"
        )
    suffix = f"-rooms{rooms}" if rooms else ""
    return WorldMap(free=grid, name=f"gen{h}x{w}-free{free}-seed{seed}{suffix}")


def _check_rooms(h: int, w: int, free: int, rooms: int) -> None:
    """Refuse up front what no attempt can make: rooms are at least 2x2 and two walls apart,
    and each room after the first needs an alley of at least two cells to join it."""
    if not rooms:
        return
    most = (h // 4) * (w // 4)
    if rooms > most:
        raise CslamError(
            f"could not fit {counted(rooms, 'room')} into {h}x{w}: rooms are at least 2x2 and "
            f"two walls apart, so at most {most} fit; try fewer --rooms or a bigger --size"
        )
    least = 6 * rooms - 2
    if free < least:
        raise CslamError(
            f"could not fit {counted(rooms, 'room')} into {counted(free, 'free cell')}: "
            f"rooms and their joining alleys need at least {least}; try more --free"
        )


def check_size(size: int | tuple[int, int]) -> tuple[int, int]:
    dims = (size, size) if isinstance(size, int) and not isinstance(size, bool) else size
    if not isinstance(dims, tuple) or len(dims) != 2:
        raise CslamError(f"size must be an int or a (rows, cols) pair, not {size!r}")
    for side in dims:
        check_int("size", side, 3)
        if side > MAX_SIDE:
            raise CslamError(f"size must be at most {MAX_SIDE}, not {side}")
    return int(dims[0]), int(dims[1])


def check_int(what: str, value: object, low: int) -> None:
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
    h: int, w: int, free: int, rooms: int, rng: np.random.Generator, progress: Progress | None
) -> np.ndarray | None:
    """Retry until the map has a loop and a dead end (when that is possible at all)."""
    best = None
    tries = 20 if h * w <= 2500 else 3
    for number in range(1, tries + 1):

        def tick(phase: str, done: int, total: int, number: int = number) -> None:
            if progress is not None:
                share = f" {100 * done // max(total, 1)}%" if total else ""
                progress(f"attempt {number} of at most {tries}: {phase}{share}")

        grid = _attempt(h, w, free, rooms, rng, tick)
        if grid is not None:
            best = grid
            if has_cycle(grid) and has_dead_end(grid):
                break
    return best


def _attempt(
    h: int, w: int, target: int, rooms: int, rng: np.random.Generator, tick: Tick
) -> np.ndarray | None:
    """One try: rooms and their joining alleys, maze, trim, loops; None if it cannot fit."""
    grid = np.zeros((h, w), dtype=bool)
    allowed = _allowed(h, w)
    if rooms:
        tick("placing and joining rooms", 0, 0)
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
    _grow_tree(grid, rng, tick)
    if not _prune(grid, target - loops, rng, keep, tick):
        return None
    return grid if _fill_single(grid, allowed, target, rng, tick) else None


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


def _grow_tree(grid: np.ndarray, rng: np.random.Generator, tick: Tick) -> None:
    """Growing-tree maze over the whole odd lattice: each step frees a passage and a node.

    Mostly it extends the newest node (long winding corridors), sometimes a
    random one (side branches). Works on a flat list (cell ``i``, row stride
    ``w``): the border is wall, so ``i +- 1`` and ``i +- w`` never leave it.
    """
    h, w = grid.shape
    cells = grid.ravel().tolist()
    active = [i for i in np.flatnonzero(grid).tolist() if (i // w) % 2 and (i % w) % 2]
    total, done = (h // 2) * (w // 2), 0
    while active:
        i = len(active) - 1 if rng.random() < 0.75 else int(rng.integers(len(active)))
        step = _grow_from(cells, h, w, active[i], rng)
        if step is None:
            active.pop(i)
        else:
            active.append(step)
            done += 1
            if not done % TICK_EVERY:
                tick("growing the maze", done, total)
    grid[...] = np.array(cells, dtype=bool).reshape(h, w)


def _grow_from(cells: list[bool], h: int, w: int, i: int, rng: np.random.Generator) -> int | None:
    """Free a passage and the node behind it in a random open direction; the new node."""
    r, c = divmod(i, w)
    for k in rng.permutation(4).tolist():
        dr, dc = NEIGHBOURS[k]
        if not (0 < r + 2 * dr < h - 1 and 0 < c + 2 * dc < w - 1):
            continue
        edge, node = i + dr * w + dc, i + 2 * (dr * w + dc)
        if cells[node] or cells[edge]:
            continue
        if _fits_at(cells, w, edge):
            cells[edge] = True
            if _fits_at(cells, w, node):
                cells[node] = True
                return node
            cells[edge] = False
    return None


def _fits_at(cells: list[bool], w: int, i: int) -> bool:
    """``maprooms.fits`` on the flat list: freeing ``i`` completes no 2x2 free block."""
    for dr in (-w, w):
        for dc in (-1, 1):
            if cells[i + dr] and cells[i + dc] and cells[i + dr + dc]:
                return False
    return True


def _prune(
    grid: np.ndarray, target: int, rng: np.random.Generator, keep: np.ndarray, tick: Tick
) -> bool:
    """Remove random dead-end cells down to ``target``: the maze still spans the square.

    Each removal picks ``ends[rng.integers(len(ends))]`` over the dead ends in
    row-major order, as a full rescan would, but the ends are kept up to date
    from the four cells each removal touches (``RankedSet``): linear in the map.
    """
    count = int(grid.sum())
    if count <= target:
        return True
    h, w = grid.shape
    cells, kept = grid.ravel().tolist(), keep.ravel().tolist()
    near = neighbour_count(grid)
    nb = near.ravel().tolist()
    ends = RankedSet(h * w, np.flatnonzero(grid & ~keep & (near == 1)).tolist())
    total = count - target
    while count > target:
        if not len(ends):
            return False
        i = ends.kth(int(rng.integers(len(ends))))
        cells[i] = False
        ends.discard(i)
        count -= 1
        for j in (i - w, i + 1, i + w, i - 1):
            nb[j] -= 1
            if cells[j] and not kept[j]:
                if nb[j] == 1:
                    ends.add(j)
                elif nb[j] == 0:
                    ends.discard(j)
        if not count % TICK_EVERY:
            tick("trimming dead ends", total - (count - target), total)
    grid[...] = np.array(cells, dtype=bool).reshape(h, w)
    return True


_NONE, _STUB, _LOOP = 0, 1, 2  # what freeing a cell would add: nothing allowed, a stub, a loop


def _fill_single(
    grid: np.ndarray, allowed: np.ndarray, target: int, rng: np.random.Generator, tick: Tick
) -> bool:
    """Add single cells up to ``target``: loop openings first, then stubs (a stub first if
    there is no dead end yet).

    Picks as a full rescan of the candidate masks would (row-major order, one
    ``rng.integers`` per cell), but each added cell only updates the 3x3
    around it.
    """
    count = int(grid.sum())
    if count >= target:
        return True
    h, w = grid.shape
    open_ = allowed & ~grid & _fits_mask(grid)
    loop, touch = open_ & _closes_loop(grid), open_ & touches(grid)
    sets = {
        _LOOP: RankedSet(h * w, np.flatnonzero(loop).tolist()),
        _STUB: RankedSet(h * w, np.flatnonzero(touch & ~loop).tolist()),
    }
    touching = RankedSet(h * w, np.flatnonzero(touch).tolist())
    cells, ok = grid.ravel().tolist(), allowed.ravel().tolist()
    near = neighbour_count(grid)
    nb = near.ravel().tolist()
    status = np.where(loop, _LOOP, np.where(touch, _STUB, _NONE)).ravel().tolist()
    ends = int((grid & (near == 1)).sum())
    total = target - count
    while count < target:
        order = (sets[_LOOP], touching) if ends else (sets[_STUB], sets[_LOOP], touching)
        chosen = next((s for s in order if len(s)), None)
        if chosen is None:
            return False
        i = chosen.kth(int(rng.integers(len(chosen))))
        cells[i] = True
        count += 1
        ends += nb[i] == 1
        for j in (i - w, i + 1, i + w, i - 1):
            if cells[j]:
                ends += (nb[j] == 0) - (nb[j] == 1)
            nb[j] += 1
        for j in (i - w - 1, i - w, i - w + 1, i - 1, i, i + 1, i + w - 1, i + w, i + w + 1):
            new = _status(cells, ok, w, j)
            old = status[j]
            if new == old:
                continue
            status[j] = new
            if old:
                sets[old].discard(j)
            else:
                touching.add(j)
            if new:
                sets[new].add(j)
            else:
                touching.discard(j)
        if not count % TICK_EVERY:
            tick("opening loops", total - (target - count), total)
    grid[...] = np.array(cells, dtype=bool).reshape(h, w)
    return True


def _status(cells: list[bool], ok: list[bool], w: int, j: int) -> int:
    """Whether freeing ``j`` is allowed and would close a loop or add a stub."""
    if cells[j] or not ok[j] or not _fits_at(cells, w, j):
        return _NONE
    n, s, e, west = cells[j - w], cells[j + w], cells[j + 1], cells[j - 1]
    if (n and s) or (e and west):
        return _LOOP
    return _STUB if n or s or e or west else _NONE


def _closes_loop(grid: np.ndarray) -> np.ndarray:
    """Cells whose two opposite neighbours (N+S or E+W) are free: freeing one makes a loop."""
    p = np.pad(grid, 1)
    return (p[:-2, 1:-1] & p[2:, 1:-1]) | (p[1:-1, :-2] & p[1:-1, 2:])
