"""The fast matcher gives exactly SPEC's definition (the plain-loop reference in tests/)."""

from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game.core import matching
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW
from cslam_game.core.matching import best_match, required_agree
from tests.helpers import kernel
from tests.reference import reference_best_match

CODES = [UNKNOWN, YELLOW, WALL, 0, 1, 2, 5]


@st.composite
def map_pairs(draw, max_side=11):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    ws = draw(st.integers(2, 5))
    shapes = [draw(st.integers(2, max_side)) for _ in range(4)]
    p = rng.dirichlet(np.ones(len(CODES)))
    a = rng.choice(CODES, size=shapes[:2], p=p).astype(np.int8)
    b = rng.choice(CODES, size=shapes[2:], p=p).astype(np.int8)
    if draw(st.booleans()) and min(shapes) >= ws:  # plant a shared patch: a real match
        h, w = min(shapes[0], shapes[2]), min(shapes[1], shapes[3])
        b[:h, :w] = a[:h, :w]
    return a, b, ws


@contextmanager
def code_path(path):
    old = matching.DENSE_LIMIT, matching.SPARSE, matching.CHUNK
    matching.DENSE_LIMIT, matching.SPARSE, matching.CHUNK = PATHS[path]
    try:
        yield
    finally:
        matching.DENSE_LIMIT, matching.SPARSE, matching.CHUNK = old


def as_tuple(m):
    return None if m is None else (m.agree, m.a_window, m.b_window)


PATHS = {  # (DENSE_LIMIT, SPARSE, CHUNK): force each code path of the translation matcher
    "dense": (10**9, 0.3, 1 << 20),
    "dense-chunked": (10**9, 0.3, 1),
    "fft-then-dense": (0, 0.0, 1 << 20),
    "fft-pruned": (0, 1.01, 1 << 20),
}


@settings(max_examples=120, deadline=None)
@given(map_pairs(), st.sampled_from(sorted(PATHS)))
def test_best_match_equals_reference(pair, path):
    a, b, ws = pair
    with code_path(path):
        assert as_tuple(best_match(a, b, ws)) == reference_best_match(a.tolist(), b.tolist(), ws)


@settings(max_examples=150, deadline=None)
@given(map_pairs(), st.floats(0, 100), st.sampled_from([0, 10**12]), st.booleans())
def test_thresholded_match_equals_reference_above_ap(pair, ap, direct_cells, compiled):
    """Every way of scoring window pairs: packed bound then cells, one exact product, or
    the compiled scorer (``kernels._pairs_reaching``)."""
    a, b, ws = pair
    need = required_agree(ap, ws)
    ref = reference_best_match(a.tolist(), b.tolist(), ws)
    expected = ref if ref is not None and 100 * ref[0] >= ap * ws * ws else None
    old, matching.DIRECT_CELLS = matching.DIRECT_CELLS, direct_cells
    try:
        with kernel("pairs_reaching", compiled):
            assert as_tuple(best_match(a, b, ws, need)) == expected
    finally:
        matching.DIRECT_CELLS = old


def test_larger_maps_use_pruned_paths_and_agree():
    rng = np.random.default_rng(7)
    a = rng.choice(CODES, size=(18, 16)).astype(np.int8)
    b = rng.choice(CODES, size=(15, 19)).astype(np.int8)
    b[3:12, 4:14] = a[6:15, 2:12]
    ref = reference_best_match(a.tolist(), b.tolist(), 4)
    assert as_tuple(best_match(a, b, 4)) == ref
    assert as_tuple(best_match(a, b, 4, 12)) == (ref if ref[0] >= 12 else None)
    assert ref[1][0] - ref[2][0] == 3 and ref[1][1] - ref[2][1] == -2  # the planted shift


def test_large_window_sums_do_not_wrap():
    a = np.zeros((17, 17), np.int8)
    assert best_match(a, a.copy(), 16).agree == 256


def test_unknown_and_yellow_never_agree():
    a = np.full((3, 3), UNKNOWN, np.int8)
    a[1] = YELLOW
    assert best_match(a, a.copy(), 3).agree == 0
    a[0] = WALL
    assert best_match(a, a.copy(), 3).agree == 3


def test_maps_smaller_than_window_are_not_matched():
    a = np.zeros((4, 6), np.int8)
    assert best_match(a, a, 5) is None


@pytest.mark.parametrize(
    "ap, ws, need", [(80, 5, 20), (80.0, 4, 13), (0, 5, 0), (100, 3, 9), (33.4, 3, 4), (44.4, 3, 4)]
)
def test_required_agree(ap, ws, need):
    assert required_agree(ap, ws) == need
    assert 100 * need >= ap * ws * ws
    assert need == 0 or 100 * (need - 1) < ap * ws * ws


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 12))
def test_packed_bound_counts_walls_on_walls_and_landmarks_on_landmarks(seed, ws):
    """The bound the matcher prunes with, against a count cell by cell (any WS, 1-5 words)."""
    rng = np.random.default_rng(seed)
    codes = [UNKNOWN, YELLOW, WALL, 0, 1, 9]
    x = rng.choice(codes, size=(7, ws * ws)).astype(np.int8)
    y = rng.choice(codes, size=(5, ws * ws)).astype(np.int8)
    none = np.zeros(0, np.intp)
    wx = matching.Windows(none, none, x, ws, 0)
    wy = matching.Windows(none, none, y, ws, 0)
    bound = matching._common_bits(wx.bits(), wy.bits())
    for i in range(len(x)):
        for j in range(len(y)):
            walls = np.sum((x[i] == WALL) & (y[j] == WALL))
            landmarks = np.sum((x[i] >= 0) & (y[j] >= 0))
            agree = np.sum((x[i] == y[j]) & (x[i] >= WALL))
            assert bound[i, j] == walls + landmarks >= agree


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 8), st.sampled_from([(0, 0), (0, 40), (2, 3)]))
def test_box_sums_equal_window_sums(seed, ws, extra):
    """Both ways of summing (band products on small images, shifted adds otherwise)."""
    rng = np.random.default_rng(seed)
    lead = () if extra == (0, 0) or extra == (0, 40) else extra
    grow = 40 if extra == (0, 40) else 0
    shape = (*lead, ws + grow + int(rng.integers(0, 9)), ws + grow + int(rng.integers(0, 9)))
    images = rng.random(shape) < 0.5
    windows = np.lib.stride_tricks.sliding_window_view(images, (ws, ws), axis=(-2, -1))
    assert np.array_equal(matching.box_sums(images, ws), windows.sum(axis=(-2, -1)))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 9), st.integers(0, 9))
def test_nonzero_2d_equals_numpy(seed, h, w):
    mask = np.random.default_rng(seed).random((h, w)) < 0.3
    got, expected = matching.nonzero_2d(mask), np.nonzero(mask)
    assert all(np.array_equal(g, e) and g.dtype == e.dtype for g, e in zip(got, expected))
