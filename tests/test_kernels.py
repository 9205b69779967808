"""The compiled kernels equal their plain-Python references (``core/kernels.py``)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game.core import kernels, planning
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap

CODES = np.array([UNKNOWN, YELLOW, WALL, 0, 3, 7], np.int8)


def random_map(rng: np.random.Generator) -> tuple[LocalMap, list[tuple[int, int]]]:
    h, w = (int(v) for v in rng.integers(1, 25, 2))
    grid = rng.choice(CODES, size=(h, w), p=[0.15, 0.2, 0.25, 0.2, 0.1, 0.1])
    local = LocalMap(grid, (int(rng.integers(0, h)), int(rng.integers(0, w))))
    positions = [  # inside, on the edge and outside the known extent
        (
            int(rng.integers(-2, h + 2)) - local.origin[0],
            int(rng.integers(-2, w + 2)) - local.origin[1],
        )
        for _ in range(int(rng.integers(0, 6)))
    ]
    return local, positions


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_compiled_search_equals_the_plain_python_search(seed):
    """Distances and first moves to every yellow field, per robot, on random maps."""
    local, positions = random_map(np.random.default_rng(seed))
    expected = planning.search_yellow_py(local, positions)
    old_min, old_kernel = planning.KERNEL_MIN, kernels.compiled("bfs_to_yellow")
    planning.KERNEL_MIN = 0  # the kernel even on small maps
    try:
        assert planning.search_yellow(local, positions) == expected
        # the kernel's own logic, uncompiled (numba or not): the same search
        kernels._compiled["bfs_to_yellow"] = kernels.bfs_to_yellow_py
        assert planning.search_yellow(local, positions) == expected
    finally:
        planning.KERNEL_MIN = old_min
        kernels._compiled["bfs_to_yellow"] = old_kernel


def test_the_search_reports_paths_a_hand_made_map_has():
    """A corridor: yellow at both ends, the robot two cells from the west end."""
    grid = np.array([[YELLOW, 0, 0, 0, 0, YELLOW]], np.int8)
    local = LocalMap(grid, (0, 2))  # the robot at frame (0, 0) = array column 2
    for kernel_min in (0, 10**9):
        planning.KERNEL_MIN, old = kernel_min, planning.KERNEL_MIN
        try:
            (found,) = planning.search_yellow(local, [(0, 0)])
        finally:
            planning.KERNEL_MIN = old
        assert found == {(0, -2): (2, 3), (0, 3): (3, 1)}  # west = move 3, east = move 1


def test_runs_without_numba_fall_back_to_plain_python():
    """``CSLAM_NO_NUMBA=1`` (or numba missing): the pure-Python search, same run."""
    code = (
        "from cslam_game.core import kernels; from cslam_game import SimConfig, simulate;"
        "from cslam_game.core import planning; planning.KERNEL_MIN = 0;"
        "r = simulate(SimConfig(map='map2', robots=6, strategy='coordinated', seed=3));"
        "print(kernels.compiled('bfs_to_yellow') is not None, r.steps,"
        " [m.step for m in r.merges])"
    )
    env = dict(os.environ, CSLAM_NO_NUMBA="1")
    plain = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    env.pop("CSLAM_NO_NUMBA")
    usual = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert plain.stdout.split()[0] == "False"
    assert plain.stdout.split()[1:] == usual.stdout.split()[1:]
    assert usual.stdout.split()[1:], usual.stderr
