"""The coordinated strategy's target assignment (``core/coordination.py``) is the
greedy rule of its docstring, recomputed here pick by pick in plain Python."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game.core import coordination, planning
from cslam_game.core.coordination import COST_PER_STEP, DISCOUNT_RADIUS, HYSTERESIS
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.planning import HEADINGS
from tests.helpers import kernel


def assign_by_loops(local: LocalMap, positions, previous):
    """Every score recomputed for every pick; distances from the plain-Python search."""
    searches = planning.search_yellow_py(local, positions)
    targets = sorted(set().union(*searches))
    value = [{t: -COST_PER_STEP * found[t][0] for t in targets if t in found} for found in searches]
    for robot, target in enumerate(previous):
        if target in value[robot]:
            value[robot][target] += HYSTERESIS
    utility = {t: 1.0 for t in targets}
    claimed, plan = set(), [(None, None)] * len(positions)
    for _ in positions:
        best = None
        for robot, values in enumerate(value):
            open_ = [t for t in targets if t in values and t not in claimed]
            for t in open_ or targets:  # share a field only when none is left open
                if t in values and (best is None or utility[t] + values[t] > best[0]):
                    best = (utility[t] + values[t], robot, t)
        if best is None:
            break
        _, robot, target = best
        plan[robot] = (HEADINGS[searches[robot][target][1]], target)
        value[robot], claimed = {}, claimed | {target}
        for t in targets:
            near = abs(t[0] - target[0]) + abs(t[1] - target[1])
            utility[t] -= max(1 - near / (DISCOUNT_RADIUS + 1), 0.0)
    return plan


def random_group(rng: np.random.Generator):
    """A group's map with open areas (so teammates compete for fields), its robots on
    free cells, and previous targets: yellow fields, stale cells or none."""
    h, w = (int(v) for v in rng.integers(3, 16, 2))
    grid = rng.choice(
        np.array([UNKNOWN, WALL, YELLOW, 0, 5], np.int8), size=(h, w), p=[0.1, 0.2, 0.3, 0.3, 0.1]
    )
    free = np.argwhere((grid == 0) | (grid == 5))
    if len(free) == 0:
        grid[0, 0], free = 0, np.array([[0, 0]])
    origin = tuple(int(v) for v in free[0])
    local = LocalMap(grid, origin)
    picks = rng.integers(0, len(free), int(rng.integers(1, 9)))
    positions = [(int(r) - origin[0], int(c) - origin[1]) for r, c in free[picks]]
    yellow = [(int(r) - origin[0], int(c) - origin[1]) for r, c in np.argwhere(grid == YELLOW)]
    previous = []
    for _ in positions:
        kind = rng.integers(0, 3)
        if kind == 0 and yellow:
            previous.append(yellow[int(rng.integers(0, len(yellow)))])
        else:
            previous.append(None if kind < 2 else (int(rng.integers(-3, h)), 0))
    return local, positions, previous


@pytest.mark.parametrize("compiled", [False, True])
@settings(max_examples=120, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_the_assignment_is_the_plain_greedy_rule(compiled, seed):
    """Random groups, with the plain-Python search and with the compiled one."""
    local, positions, previous = random_group(np.random.default_rng(seed))
    expected = assign_by_loops(local, positions, previous)
    old = planning.KERNEL_MIN
    planning.KERNEL_MIN = 0  # the kernel even on small maps, when it is on
    try:
        with kernel("bfs_to_yellow", on=compiled):
            assert coordination.assign_targets(local, positions, previous) == expected
    finally:
        planning.KERNEL_MIN = old


def test_teammates_in_a_corridor_head_for_opposite_ends():
    """Two robots in a corridor with a yellow field at each end: each takes its nearer
    one (the other end loses no utility: it is far from the first pick)."""
    grid = np.array([[WALL] * 9, [WALL, YELLOW, 0, 0, 0, 0, 0, YELLOW, WALL], [WALL] * 9], np.int8)
    local = LocalMap(grid, (1, 4))
    positions = [(0, 1), (0, -1)]  # frame: array columns 5 and 3
    plan = coordination.assign_targets(local, positions, [None, None])
    assert plan == [(HEADINGS[1], (0, 3)), (HEADINGS[3], (0, -3))]  # east, west
