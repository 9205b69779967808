"""Map files: read, validate, write, find and generate true maps (SPEC "World", "Map files").

Format: one grid row per line, ``#`` wall, ``.`` free, a digit ``1``-``9`` a free
cell that is the fixed start of that robot. Lines starting with ``;`` are
comments; trailing whitespace and blank lines before or after the grid are
ignored, a blank line between grid rows is an error. A leading UTF-8 BOM is
dropped. Every error is a ``MapError`` reading ``file:line:col: problem`` with
the real 1-based file line (comments counted) and 1-based column; problems
with the whole file (missing, unreadable) use line 0, col 0.

Since a digit *is* a free cell, "start marker on a wall" cannot occur in the
text format; ``validate_world`` still refuses it for a ``WorldMap`` built in
code. No pygame here.
"""

from __future__ import annotations

import os
import re
from collections import deque
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import CslamError, MapError
from ..wording import counted
from .world import WorldMap

WALL, FREE = "#", "."
_HINT = "(use '#' wall, '.' free, 1-9 start)"
_NEIGHBOURS = ((-1, 0), (0, 1), (1, 0), (0, -1))  # N, E, S, W
MAX_SIDE = 1000


# --- reading ---------------------------------------------------------------


def load_map(path: str | os.PathLike[str]) -> WorldMap:
    """Read and validate a map file; any problem becomes a one-line ``MapError``."""
    source = str(path)
    data = _read_bytes(Path(path), source)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line, col = _byte_position(data, err.start)
        bad = data[err.start]
        raise MapError(source, line, col, f"not UTF-8 text (byte 0x{bad:02x})") from None
    return parse_map(text, source, name=Path(path).stem)


def open_map(name_or_path: str | os.PathLike[str]) -> WorldMap:
    """Load a map given by file path or by name in ``maps_dir()`` (what front ends accept)."""
    return load_map(resolve_map(name_or_path))


def parse_map(text: str, source: str = "<string>", *, name: str | None = None) -> WorldMap:
    """Parse map text; ``source`` names the file in error messages."""
    rows, lines = _grid_rows(text.removeprefix("\ufeff"), source)
    free = np.array([[ch != WALL for ch in row] for row in rows], dtype=bool)
    markers = _markers(rows, lines, source)
    world = WorldMap(free=free, name=name or _name_of(source), markers=markers)
    validate_world(world, source, lines)
    return world


def _read_bytes(path: Path, source: str) -> bytes:
    if path.exists() and not path.is_file() and not path.is_dir():  # a FIFO would hang
        raise MapError(source, 0, 0, "not a regular file, not a map file")
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise MapError(source, 0, 0, "no such map file") from None
    except IsADirectoryError:
        raise MapError(source, 0, 0, "is a directory, not a map file") from None
    except OSError as err:
        raise MapError(source, 0, 0, f"cannot read map file: {err.strerror or err}") from None


def _byte_position(data: bytes, index: int) -> tuple[int, int]:
    """1-based line and character column of byte ``index`` (the text before it is valid)."""
    before = data[:index]
    start = before.rfind(b"\n") + 1
    return before.count(b"\n") + 1, len(data[start:index].decode("utf-8")) + 1


def _name_of(source: str) -> str:
    return "map" if source.startswith("<") else Path(source).stem


def _grid_rows(text: str, source: str) -> tuple[list[str], list[int]]:
    """The grid rows and the file line number of each; checks characters and widths."""
    rows: list[str] = []
    lines: list[int] = []
    blank_at = 0  # first blank line after the grid started
    for number, raw in enumerate(text.split("\n"), start=1):
        line = raw.rstrip()
        if line.startswith(";"):
            continue
        if not line:
            blank_at = blank_at or (number if rows else 0)
            continue
        if blank_at:
            raise MapError(source, blank_at, 1, "blank line inside the grid")
        _check_row(line, number, rows, lines, source)
        rows.append(line)
        lines.append(number)
    if not rows:
        raise MapError(source, 1, 1, f"empty map: no grid rows {_HINT}")
    return rows, lines


def _check_row(line: str, number: int, rows: list[str], lines: list[int], source: str) -> None:
    for col, ch in enumerate(line, start=1):
        if ch not in "#.123456789":
            raise MapError(source, number, col, f"unknown character {ch!r} {_HINT}")
    if rows and len(line) != len(rows[0]):
        width = len(rows[0])
        problem = f"row has {len(line)} cells, expected {width} like line {lines[0]}"
        raise MapError(source, number, min(len(line), width) + 1, problem)


def _markers(rows: list[str], lines: list[int], source: str) -> dict[int, tuple[int, int]]:
    """Digit cells -> {robot: (row, col)}; a robot number may appear once."""
    found: dict[int, tuple[int, int]] = {}
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if not ch.isdigit():
                continue
            robot = int(ch)
            if robot in found:
                fr, fc = found[robot]
                first = f"first at line {lines[fr]}, col {fc + 1}"
                raise MapError(source, lines[r], c + 1, f"duplicate start marker {ch} ({first})")
            found[robot] = (r, c)
    return found


# --- validation ------------------------------------------------------------


def validate_world(
    world: WorldMap, source: str | None = None, lines: Sequence[int] | None = None
) -> None:
    """Refuse a world no run could use (SPEC "World"): no free cell, bad marker, split space.

    ``lines[r]`` is the file line of grid row ``r`` (default ``r + 1``), so
    errors point into the file; columns are ``c + 1``.
    """
    source = world.name if source is None else source
    free = world.free
    if not isinstance(free, np.ndarray) or free.ndim != 2 or free.dtype != bool or 0 in free.shape:
        raise MapError(source, 0, 0, "the grid must be a non-empty 2-D bool array")

    def where(r: int, c: int) -> tuple[int, int]:
        return (lines[r] if lines else r + 1), c + 1

    if not free.any():
        raise MapError(source, where(0, 0)[0], 1, "no free cell: the map needs a '.' somewhere")
    _check_markers(world, source, where)
    _check_connected(free, source, where)


def _check_markers(world: WorldMap, source: str, where) -> None:
    h, w = world.free.shape
    for robot, cell in sorted(world.markers.items()):
        if not isinstance(robot, int) or not 1 <= robot <= 9:
            raise MapError(source, 0, 0, f"start marker {robot!r} is not a robot number 1-9")
        r, c = cell
        if not (0 <= r < h and 0 <= c < w):
            raise MapError(source, 0, 0, f"start marker {robot} at {cell} is outside the grid")
        if not world.free[r, c]:
            raise MapError(source, *where(r, c), f"start marker {robot} on a wall")


def _check_connected(free: np.ndarray, source: str, where) -> None:
    labels, count = components(free)
    if count == 1:
        return
    first = np.argwhere(free)[0]
    other = np.argwhere((labels != labels[tuple(first)]) & free)[0]
    line, col = where(*first)
    problem = (
        f"free space is not connected: {count} separate regions; "
        f"this cell cannot be reached from line {line}, col {col}"
    )
    raise MapError(source, *where(*other), problem)


def components(free: np.ndarray) -> tuple[np.ndarray, int]:
    """4-neighbour regions of free cells: labels (0 on walls, 1.. on free) and their count."""
    h, w = free.shape
    labels = np.zeros(free.shape, dtype=np.int32)
    count = 0
    for r0, c0 in np.argwhere(free).tolist():
        if labels[r0, c0]:
            continue
        count += 1
        labels[r0, c0] = count
        queue = deque([(r0, c0)])
        while queue:
            r, c = queue.popleft()
            for dr, dc in _NEIGHBOURS:
                nr, nc = r + dr, c + dc
                if 0 <= nr < h and 0 <= nc < w and free[nr, nc] and not labels[nr, nc]:
                    labels[nr, nc] = count
                    queue.append((nr, nc))
    return labels, count


# --- writing ---------------------------------------------------------------


def format_map(world: WorldMap) -> str:
    """The file text of a world (markers as digits); ``parse_map`` reads it back equal."""
    validate_world(world)
    grid = [[FREE if f else WALL for f in row] for row in world.free.tolist()]
    for robot, (r, c) in sorted(world.markers.items()):
        if grid[r][c] != FREE:
            raise CslamError(
                f"robots {grid[r][c]} and {robot} share start cell {(r, c)}; "
                "a map file holds one marker per cell"
            )
        grid[r][c] = str(robot)
    return "".join("".join(row) + "\n" for row in grid)


def write_map(world: WorldMap, path: str | os.PathLike[str], comment: str | None = None) -> None:
    """Write ``world`` to ``path``; each line of ``comment`` becomes a ``;`` header line."""
    header = (
        "" if comment is None else "".join(f"; {ln}".rstrip() + "\n" for ln in comment.split("\n"))
    )
    if Path(path).is_dir():
        raise MapError(str(path), 0, 0, "is a directory; give a file name for the map")
    try:
        Path(path).write_text(header + format_map(world), encoding="utf-8", newline="\n")
    except OSError as err:
        raise MapError(str(path), 0, 0, f"cannot write map file: {err.strerror or err}") from None


# --- finding shipped maps --------------------------------------------------


def maps_dir() -> Path:
    """The shipped maps folder (the repo's ``maps/``), or ``$CSLAM_MAPS_DIR`` if set."""
    env = os.environ.get("CSLAM_MAPS_DIR")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "maps"


def list_maps() -> list[str]:
    """Names (file stems) of the ``*.txt`` maps in ``maps_dir()``, numbers in natural order."""
    folder = maps_dir()
    if not folder.is_dir():
        return []
    return sorted((p.stem for p in folder.glob("*.txt") if p.is_file()), key=_natural)


def _natural(name: str) -> list[int | str]:
    """Sort key putting maze61 before maze121."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def resolve_map(name_or_path: str | os.PathLike[str]) -> Path:
    """An existing path as is, else a map name (``.txt`` optional) in ``maps_dir()``.

    A missing path with a folder part is "no such map file"; a missing bare
    name lists the known names.
    """
    if not str(name_or_path).strip():
        raise MapError("--map", 0, 0, "empty map name; see 'cslam maps list'")
    path = Path(name_or_path)
    if path.exists():
        return path
    if path.parent != Path("."):
        raise MapError(str(name_or_path), 0, 0, "no such map file")
    candidate = maps_dir() / f"{path.name.removesuffix('.txt')}.txt"
    if path.name and candidate.is_file():
        return candidate
    known = ", ".join(list_maps()) or "none"
    raise MapError(str(name_or_path), 0, 0, f"no such map; known maps: {known}")


# --- generator -------------------------------------------------------------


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
    limit = _capacity(h, w) if rooms == 0 else (h - 2) * (w - 2)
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
    validate_world(world)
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


def _capacity(h: int, w: int) -> int:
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
        placed = _place_rooms(h, w, rooms, rng)
        if placed is None or not _join_rooms(grid, allowed, placed):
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


def _fits(grid: np.ndarray, r: int, c: int) -> bool:
    """Freeing (r, c) completes no 2x2 free block (keeps alleys and crisp room walls)."""
    for dr in (-1, 1):
        for dc in (-1, 1):
            if grid[r + dr, c] and grid[r, c + dc] and grid[r + dr, c + dc]:
                return False
    return True


def _fits_mask(grid: np.ndarray) -> np.ndarray:
    """``_fits`` for every cell at once."""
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
        ends = np.flatnonzero(grid & ~keep & (_neighbour_count(grid) == 1))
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
        dr, dc = _NEIGHBOURS[k]
        nr, nc, er, ec = r + 2 * dr, c + 2 * dc, r + dr, c + dc
        if not (0 < nr < h - 1 and 0 < nc < w - 1) or grid[nr, nc] or grid[er, ec]:
            continue
        if _fits(grid, er, ec):
            grid[er, ec] = True
            if _fits(grid, nr, nc):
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
        loop, touch = open_ & _closes_loop(grid), open_ & _touches(grid)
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


def _touches(grid: np.ndarray) -> np.ndarray:
    p = np.pad(grid, 1)
    return p[:-2, 1:-1] | p[2:, 1:-1] | p[1:-1, :-2] | p[1:-1, 2:]


Room = tuple[int, int, int, int]  # r0, c0, rows, cols


def _place_rooms(h: int, w: int, k: int, rng: np.random.Generator) -> list[Room] | None:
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


def _join_rooms(grid: np.ndarray, allowed: np.ndarray, rooms: list[Room]) -> bool:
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
        if not _fits(grid, *cell):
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
        for r, c in np.argwhere(_touches(inside) & ~inside & allowed).tolist():
            door_of[(r, c)] = room
    passable = allowed & ~grid & ~near
    parent: dict[tuple[int, int], tuple[int, int] | None] = {}
    queue = deque()
    for cell in map(tuple, np.argwhere(grid).tolist()):
        parent[cell] = None
        queue.append(cell)
    while queue:
        r, c = queue.popleft()
        for dr, dc in _NEIGHBOURS:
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


def has_cycle(free: np.ndarray) -> bool:
    """A connected grid graph has a loop iff it has at least as many edges as cells."""
    edges = int((free[1:] & free[:-1]).sum() + (free[:, 1:] & free[:, :-1]).sum())
    return edges >= int(free.sum())


def has_dead_end(free: np.ndarray) -> bool:
    """Some free cell has exactly one free neighbour."""
    return bool((free & (_neighbour_count(free) == 1)).any())


def _neighbour_count(free: np.ndarray) -> np.ndarray:
    p = np.pad(free, 1).astype(np.int8)
    return p[:-2, 1:-1] + p[2:, 1:-1] + p[1:-1, :-2] + p[1:-1, 2:]
