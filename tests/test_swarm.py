"""Swarm scale (issue 6): the shortcuts give exactly the plain results."""

import numpy as np
import pytest

from cslam_game import SimConfig, Simulation
from cslam_game.core.local_map import LocalMap
from cslam_game.core.merging import merge
from cslam_game.core.overlap import overlap_conflicts
from cslam_game.core.rotation import turn_pos
from tests.helpers import kernel


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "compiled"])
def test_overlap_check_refuses_exactly_what_merge_refuses(compiled):
    with kernel("clean_overlap", compiled):
        _overlap_check_refuses_what_merge_refuses()


def _overlap_check_refuses_what_merge_refuses():
    rng = np.random.default_rng(0)
    for _ in range(2000):
        maps = [
            LocalMap(
                rng.choice([-3, -2, -1, 0, 1], size=rng.integers(1, 7, 2)).astype(np.int8),
                tuple(int(x) for x in rng.integers(0, 3, 2)),
            )
            for _ in range(2)
        ]
        offset = tuple(int(x) for x in rng.integers(-6, 7, 2))
        assert overlap_conflicts(*maps, offset) == (merge(*maps, offset) is None)


@pytest.mark.parametrize("headings", ["north", "random"])
def test_many_robots_on_a_large_maze_label_every_merge_by_the_truth(headings):
    sim = Simulation(SimConfig(map="maze61", robots=16, seed=1, headings=headings, max_steps=40))
    turns = [r.turn for r in sim.robots]
    result = sim.run()
    assert result.merges
    for m in result.merges:
        a, b = (sim.robots[i - 1] for i in m.robots)
        gap = np.subtract(b.start, a.start)
        right = turn_pos(tuple(gap.tolist()), -turns[a.index]) == m.offset
        turn = 0 if m.rotation is None else m.rotation
        assert m.correct == (right and turn == (turns[b.index] - turns[a.index]) % 4)


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "compiled"])
@pytest.mark.parametrize("share", [0.0, 1.0])  # 0: always the one-hot product; 1: gather cells
def test_bounded_matcher_equals_reference_at_every_ap(share, compiled, monkeypatch):
    from cslam_game.core import matching

    monkeypatch.setattr(matching, "GATHER_SHARE", share)
    monkeypatch.setattr(
        matching, "DIRECT_CELLS", 0
    )  # the bound and the block loop, not one product
    with kernel("pairs_reaching", compiled):
        _bounded_matcher_equals_reference()


def _bounded_matcher_equals_reference():
    from cslam_game.core.matching import best_match, candidate_windows, pairs_at_least
    from tests.reference import reference_best_match

    rng = np.random.default_rng(7)
    codes = [-3, -2, -1, 0, 1, 2, 5]
    for _ in range(150):
        a = rng.choice(codes, size=rng.integers(3, 11, 2)).astype(np.int8)
        b = rng.choice(codes, size=rng.integers(3, 11, 2)).astype(np.int8)
        b[:3, :3] = a[:3, :3]
        ws = int(rng.integers(2, min(*a.shape, *b.shape, 7)))  # up to 6: two-word bit bound
        need = int(rng.integers(1, ws * ws + 1))
        ref = reference_best_match(a.tolist(), b.tolist(), ws)
        got = best_match(a, b, ws, need)
        want = ref if ref is not None and ref[0] >= need else None
        assert (None if got is None else (got.agree, got.a_window, got.b_window)) == want
        wa, wb = candidate_windows(a, ws, need), candidate_windows(b, ws, need)
        i, j, agree = pairs_at_least(wa, None, wb, None, need, block=64)
        dense = ((wa.cells[:, None] == wb.cells[None]) & (wa.cells[:, None] >= -1)).sum(2)
        di, dj = np.nonzero(dense >= need)
        assert np.array_equal(i, di) and np.array_equal(j, dj)
        assert np.array_equal(agree, dense[di, dj])
