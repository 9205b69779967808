"""Swarm scale (issue 6): the shortcuts give exactly the plain results."""

import numpy as np
import pytest

from cslam_game import SimConfig, Simulation
from cslam_game.core.local_map import LocalMap
from cslam_game.core.merging import merge
from cslam_game.core.overlap import overlap_conflicts
from cslam_game.core.rotation import turn_pos


def test_overlap_check_refuses_exactly_what_merge_refuses():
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
