"""The compiled kernels equal their plain-Python references (``core/kernels.py``)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game.core import kernels, matching, planning
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.matching import pack_bits, sure_cells
from tests.helpers import kernel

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


def random_windows(rng: np.random.Generator, n: int, ws: int) -> np.ndarray:
    """``n`` windows of WS x WS codes, some cells shared with a common pattern (so some
    pairs agree on nearly all cells), the rest random."""
    codes = np.array([UNKNOWN, YELLOW, WALL, 0, 1, 2, 5, 9], np.int8)
    p = rng.dirichlet(np.ones(len(codes)))
    cells = rng.choice(codes, size=(n, ws * ws), p=p)
    pattern = rng.choice(codes, size=ws * ws, p=p)
    shared = rng.random((n, ws * ws)) < rng.random()
    return np.where(shared, pattern, cells).astype(np.int8)


def block_pairs(xs: np.ndarray, ys: np.ndarray, need: int):
    """``matching._block_pairs`` (the numpy path) on two lists of window codes."""
    channels = int(max(xs.max(initial=0), ys.max(initial=0))) + 2
    ws = int(round(xs.shape[1] ** 0.5))
    y = matching.Windows(np.arange(len(ys)), np.zeros(len(ys), np.intp), ys, ws, need)
    return matching._block_pairs(
        pack_bits(xs), sure_cells(xs), pack_bits(ys), ys, need, channels, (y, None)
    )


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 3, 5, 6, 8]), st.floats(0, 1))
def test_the_compiled_pair_scorer_equals_numpy_and_its_plain_python_twin(seed, ws, ap):
    """Every window pair reaching ``need`` with its agreement, row-major: WS 6 and 8
    need two and three words of bits; a dense block (most pairs pass the bound) is
    handed back (None) only when more than the given share pass it."""
    rng = np.random.default_rng(seed)
    xs = random_windows(rng, int(rng.integers(0, 120)), ws)
    ys = random_windows(rng, int(rng.integers(0, 120)), ws)
    need = max(1, round(ap * ws * ws))
    with kernel("pairs_reaching", False):
        expected = block_pairs(xs, ys, need)
    args = (pack_bits(xs), sure_cells(xs), pack_bits(ys), ys, need)
    compiled = kernels.compiled("pairs_reaching")
    with np.errstate(over="ignore"):  # the popcount's multiply wraps (on purpose)
        twin = [kernels.pairs_reaching_py] if len(xs) * len(ys) <= 5000 else []  # slow
        for scorer in [compiled, *twin]:
            got = scorer(*args, 2.0)  # never hands back
            assert all(np.array_equal(g, e) for g, e in zip(got, expected))
            assert all(g.dtype == e.dtype for g, e in zip(got, expected))
            share = float(rng.random()) * 0.5
            passed = np.cumsum((matching._common_bits(args[0], args[2]) >= need).sum(1))
            seen = np.arange(1, len(xs) + 1) * len(ys)
            dense = ((seen >= 4096) & (passed > share * seen)).any()
            handed = scorer(*args, share)
            assert (handed is None) == dense
            if handed is not None:
                assert all(np.array_equal(g, e) for g, e in zip(handed, expected))
    with kernel("pairs_reaching", True):  # the engine's path with it: the same pairs
        got = block_pairs(xs, ys, need)
    assert all(np.array_equal(g, e) for g, e in zip(got, expected))


def test_the_compiled_pair_scorer_hands_back_dense_blocks_only():
    """Walls everywhere: every pair passes the bound, so past 4,096 pairs seen a block
    is handed back for the one-hot product; a need above the bound is never dense."""
    xs = np.full((100, 25), WALL, np.int8)
    args = (pack_bits(xs), xs, pack_bits(xs), xs)
    scorer = kernels.compiled("pairs_reaching")
    assert scorer(*args, 25, 0.15) is None
    i, j, agree = scorer(*args, 25, 2.0)
    assert len(i) == 100 * 100 and set(agree.tolist()) == {25}
    assert [len(a) for a in scorer(*args[:2], *[a[:40] for a in args[2:]], 25, 0.15)] == [
        4000
    ] * 3  # 100 x 40 = 4,000 pairs: fewer than 4,096, never handed back
