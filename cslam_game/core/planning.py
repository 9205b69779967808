"""Where each robot goes next (thesis §4.2.2, SPEC "Planning").

``thesis`` strategy: step onto a neighbouring yellow field if there is one,
preferring left, then straight, then right, then back ("always prefer left");
otherwise take the first step of a breadth-first path over known free cells to
the nearest yellow field, neighbours expanded N, E, S, W. Re-planned every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels
from .directions import DIRECTIONS, Heading
from .local_map import YELLOW, LocalMap

#: ``thesis``: the thesis's rule per robot. ``coordinated``: robots sharing a map split
#: the yellow fields (module ``coordination``). ``oracle``: all robots share one map
#: from step 0 (relative poses known) and coordinate: a best-case reference only.
STRATEGIES = ("thesis", "coordinated", "oracle")

HEADINGS = tuple(Heading)
#: per heading, the moves in order of preference: left, straight, right, back
PREFERENCE = {h: (h.left(), h, h.right(), h.back()) for h in Heading}


def neighbour_yellow(local: LocalMap, pos: tuple[int, int], heading: Heading) -> Heading | None:
    """The preferred neighbouring yellow field (left, straight, right, back), if any."""
    codes = local.around(*pos)
    for d in PREFERENCE[heading]:
        if codes[d] == YELLOW:
            return d
    return None


def first_step_to_nearest_yellow(local: LocalMap, pos: tuple[int, int]) -> Heading | None:
    """The first move of the BFS path to the nearest yellow field (None: none reachable)."""
    found = nearest_yellow(local, pos)
    return None if found is None else found[0]


def nearest_yellow(local: LocalMap, pos: tuple[int, int]) -> tuple[Heading, tuple[int, int]] | None:
    """BFS over known free cells to the nearest yellow field: (first move, that field)."""
    found = route_to_yellow(local, pos)
    return None if found is None else (found.first_move, found.target)


@dataclass(frozen=True)
class Route:
    """The path the last search gave a robot, reused while no change to its map can alter it.

    Why it can be reused: the BFS (FIFO, neighbours N, E, S, W) path to the first
    yellow field it finds is the lexicographically first shortest path to any
    yellow field, so every suffix of it is that path from its own first cell.
    Only a change that opens a cell can make a shorter or earlier path: a path
    through a newly opened cell is at least as long as the Manhattan distance to
    it. Closing cells off the route, or a yellow field elsewhere being visited,
    only removes competitors. So the route stands while every cell written since
    it was found is off the route and either closed or farther than its length.
    """

    uid: int
    cursor: int  #: the map's change log length when the route was last checked
    start: tuple[int, int]
    moves: tuple[int, ...]  #: headings from ``start`` to the yellow field
    target: tuple[int, int]

    @property
    def first_move(self) -> Heading:
        return HEADINGS[self.moves[0]]

    @property
    def cells(self) -> tuple[tuple[int, int], ...]:
        """The cells after ``start``, ending on the yellow field."""
        out, (r, c) = [], self.start
        for move in self.moves:
            dr, dc = DIRECTIONS[move]
            r, c = r + dr, c + dc
            out.append((r, c))
        return tuple(out)

    def rest_from(self, local: LocalMap, pos: tuple[int, int]) -> Route | None:
        """This route continued from ``pos`` (its start or next cell), if it still stands."""
        if self.uid != local.uid:
            return None
        if pos == self.start:
            rest = self
        else:
            dr, dc = DIRECTIONS[self.moves[0]]
            if pos != (self.start[0] + dr, self.start[1] + dc) or len(self.moves) == 1:
                return None
            rest = Route(self.uid, self.cursor, pos, self.moves[1:], self.target)
        if len(local.log) == self.cursor:
            return rest
        if not rest._stands(local):
            return None
        return Route(self.uid, len(local.log), rest.start, rest.moves, rest.target)

    def _stands(self, local: LocalMap) -> bool:
        """No cell written since ``cursor`` can change this route (see the class)."""
        reach = len(self.moves)
        route = None
        for row, col in local.log[self.cursor :]:
            if abs(row - self.start[0]) + abs(col - self.start[1]) > reach:
                continue
            code = local.get(row, col)
            if code == YELLOW or code >= 0:  # open: may shorten or precede the route
                return False
            route = set(self.cells) if route is None else route
            if (row, col) in route:  # a route cell closed
                return False
        return True


def route_to_yellow(
    local: LocalMap, pos: tuple[int, int], last: Route | None = None
) -> Route | None:
    """The BFS path to the nearest yellow field (None: none reachable), reusing ``last``."""
    if last is not None:
        rest = last.rest_from(local, pos)
        if rest is not None:
            return rest
    flat, width, blocked = local.padded_flat()
    r, c = pos[0] + local.origin[0] + 1, pos[1] + local.origin[1] + 1
    if not (0 < r < len(flat) // width - 1 and 0 < c < width - 1):
        return None
    seen = bytearray(blocked)  # walls and unknown cells are never entered
    seen[r * width + c] = 1
    queue, back = [r * width + c], [-1]  # cells, and the queue index each came from
    deltas = (-width, 1, width, -1)  # N, E, S, W
    i = 0
    while i < len(queue):
        cell = queue[i]
        for delta in deltas:
            nxt = cell + delta
            if seen[nxt]:
                continue
            seen[nxt] = 1
            queue.append(nxt)
            back.append(i)
            if flat[nxt] == YELLOW:
                return _route(local, pos, queue, back, width)
        i += 1
    return None


def _route(local: LocalMap, pos, queue: list[int], back: list[int], width: int) -> Route:
    """Follow the search's back links from the last queued cell to the start."""
    move_of = {-width: 0, 1: 1, width: 2, -1: 3}
    moves = []
    k = len(queue) - 1
    while k > 0:
        moves.append(move_of[queue[k] - queue[back[k]]])
        k = back[k]
    target = _frame_cell(local, queue[-1], width)
    return Route(local.uid, len(local.log), pos, tuple(reversed(moves)), target)


def yellow_distances(
    local: LocalMap, positions: list[tuple[int, int]]
) -> list[dict[tuple[int, int], tuple[int, int]]]:
    """Per robot: every reachable yellow field -> (path length, first move), in one search."""
    return search_yellow(local, positions)


#: searches smaller than this (map cells x robots) stay in Python until the process has
#: the compiled one loaded: that pays numba's import and first call (~0.5 s a process)
#: only where it saves more; once paid, every search takes it (~30x faster); a large
#: run loads it at its start (``kernels.expect_run``)
KERNEL_MIN = 50_000


@dataclass(frozen=True)
class YellowTable:
    """Every robot's search to every yellow field as arrays (a swarm's group has hundreds
    of each): ``cells`` (n, 2) in frame coordinates, row-major; per robot and cell the
    path length (0: not reached) and the first move."""

    cells: np.ndarray
    lengths: np.ndarray
    moves: np.ndarray


def yellow_table(local: LocalMap, positions: list[tuple[int, int]]) -> YellowTable:
    """``search_yellow`` as a ``YellowTable``."""
    if _compiled_search(local, positions):
        return _searched(local, positions)
    found = search_yellow_py(local, positions)
    rows, cols = np.divmod(np.flatnonzero(local.grid == YELLOW), local.grid.shape[1])
    cells = np.column_stack((rows - local.origin[0], cols - local.origin[1]))
    column = {cell: k for k, cell in enumerate(map(tuple, cells.tolist()))}
    lengths = np.zeros((len(positions), len(cells)), np.int32)
    moves = np.zeros((len(positions), len(cells)), np.int8)
    for who, fields in enumerate(found):
        for cell, (d, m) in fields.items():
            lengths[who, column[cell]], moves[who, column[cell]] = d, m
    return YellowTable(cells, lengths, moves)


def search_yellow(
    local: LocalMap, positions: list[tuple[int, int]]
) -> list[dict[tuple[int, int], tuple[int, int]]]:
    """Per position: yellow field (frame coordinates) -> (path length, first move), by
    breadth-first search over known free cells (neighbours N, E, S, W).

    The compiled search (``kernels._bfs_to_yellow``, with numba) when available and
    the search is large (``KERNEL_MIN``) or the kernel already loaded, else the
    plain-Python one (``search_yellow_py``); the tests check them equal.
    """
    if not _compiled_search(local, positions):
        return search_yellow_py(local, positions)
    table = _searched(local, positions)
    cells = list(map(tuple, table.cells.tolist()))
    found = []
    for length, move in zip(table.lengths.tolist(), table.moves.tolist()):
        found.append({cell: (d, m) for cell, d, m in zip(cells, length, move) if d > 0})
    return found


def _compiled_search(local: LocalMap, positions) -> bool:
    """Does this search take the compiled kernel (``search_yellow``)?"""
    if local.grid.size * len(positions) < KERNEL_MIN and not kernels.loaded("bfs_to_yellow"):
        return False
    return kernels.compiled("bfs_to_yellow") is not None


def _searched(local: LocalMap, positions) -> YellowTable:
    """The compiled search's table."""
    _, width, blocked = local.padded_flat()
    o_r, o_c = local.origin
    h, w = local.grid.shape
    starts = np.array(
        [(r + o_r + 1) * width + c + o_c + 1 if 0 <= r + o_r < h and 0 <= c + o_c < w else -1
         for r, c in positions],
        dtype=np.int64,
    )  # fmt: skip
    rows, cols = np.divmod(np.flatnonzero(local.grid == YELLOW), w)
    yellow = (rows + 1) * width + cols + 1
    lengths, moves = kernels.compiled("bfs_to_yellow")(
        np.frombuffer(blocked, dtype=np.uint8), width, starts, yellow.astype(np.int64)
    )
    np.maximum(lengths, 0, out=lengths)  # (-1: not reached)
    return YellowTable(np.column_stack((rows - o_r, cols - o_c)), lengths, moves)


def search_yellow_py(
    local: LocalMap, positions: list[tuple[int, int]]
) -> list[dict[tuple[int, int], tuple[int, int]]]:
    """Breadth-first search over known free cells from every position at once.

    Per position: yellow field (frame coordinates) -> (path length, first move).
    One queue carries (cell, searcher, first move, length), so each searcher's
    cells come out in its own BFS order (neighbours N, E, S, W) and no path is
    rebuilt; the work is that of one search per position. It runs to the end,
    passing through yellow fields (they are known free).
    """
    flat, width, blocked = local.padded_flat()
    size, height = len(flat), len(flat) // width
    found: list[dict[tuple[int, int], tuple[int, int]]] = [{} for _ in positions]
    seen = bytearray(blocked * len(positions))  # walls and unknown cells are never entered
    queue: list[tuple[int, int, int, int]] = []
    for who, pos in enumerate(positions):
        r, c = pos[0] + local.origin[0] + 1, pos[1] + local.origin[1] + 1
        if 0 < r < height - 1 and 0 < c < width - 1:
            queue.append((r * width + c, who, -1, 0))
            seen[who * size + r * width + c] = 1
    deltas = (-width, 1, width, -1)  # N, E, S, W
    i = 0
    while i < len(queue):
        cell, who, move, dist = queue[i]
        i += 1
        base = who * size
        for d, delta in enumerate(deltas):
            nxt = cell + delta
            if seen[base + nxt]:
                continue
            seen[base + nxt] = 1
            first = d if move < 0 else move
            if flat[nxt] == YELLOW:
                found[who][_frame_cell(local, nxt, width)] = (dist + 1, first)
            queue.append((nxt, who, first, dist + 1))
    return found


def _frame_cell(local: LocalMap, index: int, width: int) -> tuple[int, int]:
    """A padded flat index -> frame coordinates."""
    row, col = divmod(index, width)
    return row - 1 - local.origin[0], col - 1 - local.origin[1]


def plan_thesis(local: LocalMap, pos: tuple[int, int], heading: Heading) -> Heading | None:
    """The thesis strategy for one robot; None means stay (nothing left to explore)."""
    planned = plan_thesis_target(local, pos, heading)
    return None if planned is None else planned[0]


def plan_thesis_target(
    local: LocalMap, pos: tuple[int, int], heading: Heading, last: Route | None = None
) -> tuple[Heading, tuple[int, int], Route | None] | None:
    """The thesis strategy's move, the yellow field it heads for and the route taken
    (None next to a yellow field); ``last``: the robot's previous route, reused when valid."""
    move = neighbour_yellow(local, pos, heading)
    if move is not None:
        dr, dc = DIRECTIONS[move]
        return move, (pos[0] + dr, pos[1] + dc), None
    route = route_to_yellow(local, pos, last)
    if route is None:
        return None
    return route.first_move, route.target, route
