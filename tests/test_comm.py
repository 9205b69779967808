"""Limited communication (issue 6): range, loss, relays through groups, determinism."""

import random

import numpy as np
import pytest

from cslam_game import SimConfig, Simulation, simulate
from cslam_game.core.comm import comm_links


def test_unlimited_range_links_every_pair():
    sim = Simulation(SimConfig(map="map1", robots=4))
    assert comm_links(sim) == [(i, j) for i in range(4) for j in range(i + 1, 4)]


@pytest.mark.parametrize("headings", ["north", "random"])
@pytest.mark.parametrize("seed", range(4))
def test_range_zero_never_merges(seed, headings):
    sim = Simulation(SimConfig(map="map1", seed=seed, comm_range=0, headings=headings))
    while not sim.finished:
        assert comm_links(sim) == []
        sim.step()
    result = sim.result()
    assert result.merges == () and len(sim.groups) == 5 and result.explored


def test_links_are_manhattan_within_range():
    free = SimConfig(map="map1").load_world().free_list()
    near = next(c for c in free[1:] if 0 < abs(c[0] - free[0][0]) + abs(c[1] - free[0][1]) <= 3)
    starts = (free[0], near, free[len(free) // 2], free[-1])
    sim = Simulation(SimConfig(map="map1", robots=4, starts=starts, comm_range=3))
    expected = [
        (i, j)
        for i in range(4)
        for j in range(i + 1, 4)
        if abs(starts[i][0] - starts[j][0]) + abs(starts[i][1] - starts[j][1]) <= 3
    ]
    assert comm_links(sim) == expected
    assert (0, 1) in expected and (0, 3) not in expected


def test_merges_happen_only_between_groups_in_range():
    sim = Simulation(SimConfig(map="map3", seed=1, comm_range=4))
    seen = 0
    while not sim.finished:
        before = len(sim.merges)
        members = {tuple(g.members) for g in sim.groups}
        sim.step()
        links = set(comm_links(sim))
        for m in sim.merges[before:]:
            a, b = m.members
            assert any((min(x, y) - 1, max(x, y) - 1) in links for x in a for y in b)
            assert tuple(x - 1 for x in a) in members or m.step == sim.step_count - 1
            seen += 1
    assert seen > 0


def test_full_loss_never_merges_and_no_loss_is_the_thesis():
    assert simulate(SimConfig(map="map2", seed=2, comm_loss=1.0)).merges == ()
    thesis = simulate(SimConfig(map="map2", seed=2)).behaviour()
    assert simulate(SimConfig(map="map2", seed=2, comm_loss=0.0)).behaviour() == thesis
    assert simulate(SimConfig(map="map2", seed=2, comm_range=None)).behaviour() == thesis


@pytest.mark.parametrize("headings", ["north", "random"])
def test_same_seed_same_run_with_loss(headings):
    config = SimConfig(map="map3", seed=5, comm_loss=0.4, comm_range=8, headings=headings)
    first = simulate(config).behaviour()
    random.seed(123)  # disturbing the global random state changes nothing
    np.random.seed(456)
    np.random.random(10)
    assert simulate(config).behaviour() == first
    other = [simulate(config.replace(seed=s)).behaviour() for s in (6, 7)]
    assert first not in other


def test_loss_delays_merges():
    steps = {}
    for loss in (0.0, 0.9):
        merges = simulate(SimConfig(map="map1", seed=0, comm_loss=loss)).merges
        steps[loss] = merges[0].step if merges else 10**9
    assert steps[0.9] > steps[0.0]
