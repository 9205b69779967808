"""Planning on hand-made local maps (SPEC "Planning")."""

from collections import deque

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cslam_game.core.directions import DIRECTIONS, Heading
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.planning import (
    first_step_to_nearest_yellow,
    plan_thesis,
    route_to_yellow,
    yellow_distances,
)

CODES = {"#": WALL, "y": YELLOW, "?": UNKNOWN, ".": 0}


def local_map(text: str) -> tuple[LocalMap, tuple[int, int]]:
    """'R' marks the robot (a visited cell) at frame (0, 0)."""
    rows = [line.strip() for line in text.strip().splitlines()]
    grid = np.array([[CODES.get(ch, 0) for ch in row] for row in rows], dtype=np.int8)
    (r,), (c,) = np.nonzero(np.array([[ch == "R" for ch in row] for row in rows]))
    return LocalMap(grid, (int(r), int(c))), (0, 0)


def test_prefers_left_then_straight_then_right_then_back():
    m, pos = local_map("""
        #y#
        yRy
        #y#
    """)
    assert plan_thesis(m, pos, Heading.N) == Heading.W  # left of north
    assert plan_thesis(m, pos, Heading.E) == Heading.N
    assert plan_thesis(m, pos, Heading.S) == Heading.E
    assert plan_thesis(m, pos, Heading.W) == Heading.S


def test_straight_when_no_left():
    m, pos = local_map("""
        #y#
        #Ry
        #y#
    """)
    assert plan_thesis(m, pos, Heading.N) == Heading.N
    m, pos = local_map("""
        ###
        #Ry
        #y#
    """)
    assert plan_thesis(m, pos, Heading.N) == Heading.E  # right
    m, pos = local_map("""
        ###
        #R#
        #y#
    """)
    assert plan_thesis(m, pos, Heading.N) == Heading.S  # back


def test_bfs_goes_to_nearest_yellow():
    m, pos = local_map("""
        #######
        #y....#
        #.###.#
        #..R..#
        ###.###
        ###.###
        ###y###
    """)
    # nearest yellow: down 3 cells (distance 3) vs up-left (distance 4)
    assert plan_thesis(m, pos, Heading.N) == Heading.S


def test_bfs_tie_broken_n_e_s_w():
    m, pos = local_map("""
        ##y##
        ##.##
        y.R.y
        ##.##
        ##y##
    """)
    assert first_step_to_nearest_yellow(m, pos) == Heading.N
    m.set(-2, 0, 0)
    assert first_step_to_nearest_yellow(m, pos) == Heading.E


def test_bfs_never_walks_through_unknown_or_walls():
    m, pos = local_map("""
        ?????
        ?R?y?
        ?.#.?
        ?...?
    """)
    assert first_step_to_nearest_yellow(m, pos) == Heading.S


def test_nothing_to_explore():
    m, pos = local_map("""
        ###
        #R#
        ###
    """)
    assert plan_thesis(m, pos, Heading.N) is None


def reference_first_step(grid, start):
    """The nearest yellow field's first move: least path length, then BFS discovery order."""
    found = reference_yellow_distances(grid, start)
    if not found:
        return None
    _, (_, move) = min(found.items(), key=lambda item: item[1][0])
    return Heading(move)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 12), st.integers(3, 12))
def test_bfs_equals_textbook_bfs(seed, h, w):
    rng = np.random.default_rng(seed)
    grid = rng.choice([UNKNOWN, WALL, YELLOW, 0, 3], size=(h, w), p=[0.15, 0.3, 0.1, 0.3, 0.15])
    start = (int(rng.integers(h)), int(rng.integers(w)))
    grid[start] = 0
    m = LocalMap(grid.astype(np.int8), start)
    assert first_step_to_nearest_yellow(m, (0, 0)) == reference_first_step(grid, start)


def reference_yellow_distances(grid, start):
    """Textbook BFS through every known free cell: yellow -> (length, first move of its path)."""
    h, w = grid.shape
    parent, dist = {start: None}, {start: 0}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        for dr, dc in DIRECTIONS:
            nxt = (cell[0] + dr, cell[1] + dc)
            if 0 <= nxt[0] < h and 0 <= nxt[1] < w and nxt not in parent:
                if grid[nxt] == YELLOW or grid[nxt] >= 0:
                    parent[nxt], dist[nxt] = cell, dist[cell] + 1
                    queue.append(nxt)
    out = {}
    for cell in parent:
        if grid[cell] == YELLOW and cell != start:
            step = cell
            while parent[step] != start:
                step = parent[step]
            move = DIRECTIONS.index((step[0] - start[0], step[1] - start[1]))
            out[(cell[0] - start[0], cell[1] - start[1])] = (dist[cell], move)
    return out


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 12), st.integers(3, 12))
def test_group_search_equals_one_textbook_bfs_per_robot(seed, h, w):
    rng = np.random.default_rng(seed)
    grid = rng.choice([UNKNOWN, WALL, YELLOW, 0, 3], size=(h, w), p=[0.15, 0.3, 0.1, 0.3, 0.15])
    starts = [(int(rng.integers(h)), int(rng.integers(w))) for _ in range(3)]
    for s in starts:
        grid[s] = 0
    origin = starts[0]
    m = LocalMap(grid.astype(np.int8), origin)
    frame = [(r - origin[0], c - origin[1]) for r, c in starts]
    got = yellow_distances(m, frame)
    for pos, start, found in zip(frame, starts, got):
        expected = {
            (dr + pos[0], dc + pos[1]): v
            for (dr, dc), v in reference_yellow_distances(grid, start).items()
        }
        assert found == expected


def random_local_map(seed: int, h: int, w: int) -> tuple[np.ndarray, tuple[int, int], LocalMap]:
    rng = np.random.default_rng(seed)
    grid = rng.choice([UNKNOWN, WALL, YELLOW, 0, 3], size=(h, w), p=[0.15, 0.3, 0.1, 0.3, 0.15])
    start = (int(rng.integers(h)), int(rng.integers(w)))
    grid[start] = 0
    return grid, start, LocalMap(grid.astype(np.int8), start)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 12), st.integers(3, 12))
def test_route_is_a_shortest_path_to_the_nearest_yellow(seed, h, w):
    grid, start, m = random_local_map(seed, h, w)
    route = route_to_yellow(m, (0, 0))
    found = reference_yellow_distances(grid, start)
    if not found:
        assert route is None
        return
    path = [(0, 0), *route.cells]
    assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in zip(path, path[1:]))
    assert all(m.get(*cell) >= 0 for cell in path[1:-1])  # through visited cells
    assert m.get(*path[-1]) == YELLOW
    assert len(route.cells) == min(d for d, _ in found.values())


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 12), st.integers(3, 12))
def test_reused_route_equals_a_fresh_search_while_the_map_is_unchanged(seed, h, w):
    _, _, m = random_local_map(seed, h, w)
    route = route_to_yellow(m, (0, 0))
    assume(route is not None)
    for pos in route.cells[:-1]:  # walk the route: the map does not change
        reused = route_to_yellow(m, pos, route)
        assert reused is not None and reused.uid == m.uid
        assert reused.cells == route_to_yellow(m, pos).cells
        route = reused


CHANGES = st.lists(
    st.tuples(
        st.integers(-3, 14), st.integers(-3, 14), st.sampled_from([UNKNOWN, WALL, YELLOW, 0, 3])
    ),
    max_size=6,
)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 12), st.integers(3, 12), CHANGES, st.booleans())
def test_a_route_reused_after_changes_is_what_a_fresh_search_finds(seed, h, w, changes, moved):
    """Whatever cells change (opened, closed, near or far), a reused route is a fresh one."""
    _, _, m = random_local_map(seed, h, w)
    route = route_to_yellow(m, (0, 0))
    assume(route is not None and len(route.moves) > 1)
    pos = route.cells[0] if moved else route.start
    for row, col, code in changes:
        if (row, col) != pos:  # the robot's own cell stays visited
            m.set(row, col, code)
    reused, fresh = route_to_yellow(m, pos, route), route_to_yellow(m, pos)
    assert (reused is None) == (fresh is None)
    if fresh is not None:
        assert (reused.cells, reused.target) == (fresh.cells, fresh.target)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(-6, 6), st.integers(-6, 6), st.sampled_from([WALL, YELLOW, 0, 4]))
    )
)
def test_search_grid_kept_current_by_writes_equals_a_rebuilt_one(writes):
    m = LocalMap.initial()
    m.padded_flat()  # built before the writes: every write must update it (or drop it on growth)
    for row, col, code in writes:
        m.set(row, col, code)
        m.padded_flat()
    fresh = LocalMap(m.grid.copy(), m.origin)
    assert m.padded_flat() == fresh.padded_flat()
