"""Beyond the thesis (issue 5): coordinated targets, the oracle, the merge guard and undo."""

import numpy as np
import pytest

from cslam_game import SimConfig, Simulation, simulate
from cslam_game.core import guard
from cslam_game.core.landmarks import table
from cslam_game.core.local_map import YELLOW, LocalMap
from cslam_game.core.matching import best_match, candidate_windows, required_agree
from cslam_game.core.pair_matching import PairMatcher
from cslam_game.core.sensing import sense
from tests.helpers import assert_map_matches_truth, force_wrong_merge, world
from tests.test_simulation import SMALL

PERIODIC = world("""
    #############
    #...........#
    #.#.#.#.#.#.#
    #...........#
    #############
""", "periodic")  # fmt: skip


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("mapname", ["map1", "map4", "rooms1"])
def test_merged_robots_never_share_a_target_while_fields_remain(mapname, seed):
    sim = Simulation(SimConfig(map=mapname, robots=4, seed=seed, strategy="coordinated"))
    checked = 0
    while not sim.finished:
        before = [(list(g.members), g.map.yellow) for g in sim.groups]
        sim.step()
        for members, yellow in before:
            if len(members) < 2:
                continue
            targets = [sim.robots[i].target for i in members]
            assert len(set(targets)) == min(len(members), yellow), (sim.step_count, targets)
            checked += 1
    assert checked > 0, "no merged group was ever checked"


def test_coordinated_is_the_thesis_until_the_first_merge():
    for seed in range(5):
        a = simulate(SimConfig(map="map2", robots=3, seed=seed))
        b = simulate(SimConfig(map="map2", robots=3, seed=seed, strategy="coordinated"))
        assert a.merges[0].step == b.merges[0].step and a.merges[0].offset == b.merges[0].offset


@pytest.mark.parametrize("mapname", ["map1", "map3", "markers_demo", "rooms2"])
@pytest.mark.parametrize("robots", [1, 3, 5])
def test_oracle_never_merges_and_respects_the_lower_bound(mapname, robots):
    for seed in range(3):
        sim = Simulation(SimConfig(map=mapname, robots=robots, seed=seed, strategy="oracle"))
        r = sim.run()
        assert r.merges == () and r.all_merged and len(sim.groups) == 1
        assert r.explored and r.map_accuracy == 1.0
        assert r.steps >= r.lower_bound


def explored(w, cells, anchor):
    """The map of a robot that visited ``cells`` (true coordinates), in the frame of ``anchor``."""
    local = LocalMap.initial()
    for r, c in cells:
        sense(w, (r, c), local, (r - anchor[0], c - anchor[1]), table("thesis"))
    return local


def test_guard_refuses_an_ambiguous_match_on_a_periodic_map():
    """Two robots each saw a stretch of a periodic corridor: shifts by 2 fit equally well."""
    a = explored(PERIODIC, [(1, c) for c in range(1, 8)], (1, 1))
    b = explored(PERIODIC, [(3, c) for c in range(4, 12)], (3, 4))
    ws, need = 3, required_agree(60, 3)
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    pairs = PairMatcher(ws, need).pairs_above(a, b, wa, wb)
    assert len(guard.candidates(pairs)) >= 2  # several translations reach AP
    thesis = best_match(a.grid, b.grid, ws, need)
    assert thesis is not None  # the thesis would merge at its best window pair
    verdict = guard.choose(a, b, ws, pairs)
    assert verdict.offset is None and verdict.refused == len(guard.candidates(pairs))


def test_guard_accepts_a_clear_match():
    a = explored(SMALL, [(1, c) for c in range(1, 6)] + [(2, 5), (3, 5), (3, 6), (3, 7)], (1, 1))
    b = explored(SMALL, [(3, 7), (3, 6), (3, 5), (2, 5), (1, 5), (1, 4), (2, 7), (1, 7)], (3, 7))
    ws, need = 3, required_agree(60, 3)
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    pairs = PairMatcher(ws, need).pairs_above(a, b, wa, wb)
    assert guard.choose(a, b, ws, pairs).offset == (2, 6)  # start (3, 7) minus start (1, 1)


def test_a_forced_wrong_merge_is_detected_and_undone():
    cfg = SimConfig(map="map1", robots=2, seed=3, merge_guard=True, ap=100)
    sim = Simulation(cfg)
    force_wrong_merge(sim)
    assert not sim.merges[0].correct and len(sim.groups) == 1
    while not sim.finished and not sim.undone:
        sim.step()
    assert sim.undone and sim.undone[0][0] == 0  # merge 0 was undone
    result = sim.run()
    assert result.undone_merges >= 1 and result.explored
    for group in sim.groups:
        anchor = sim.robots[group.key].start
        assert_map_matches_truth(group.map, anchor, sim.world)
        for i in group.members:  # every robot's pose agrees with the truth in its group frame
            robot = sim.robots[i]
            assert np.array_equal(np.add(anchor, robot.frame_pos), robot.pos)
    assert result.map_accuracy == 1.0


@pytest.mark.parametrize("ap", [60, 80])
def test_guard_leaves_no_wrong_final_map(ap):
    for mapname in ("map1", "map3"):
        for seed in range(8):
            r = simulate(SimConfig(map=mapname, robots=5, seed=seed, ap=ap, merge_guard=True))
            assert r.explored and r.map_accuracy == 1.0, (mapname, seed)


def test_own_maps_are_the_truth_and_group_maps_their_union():
    sim = Simulation(SimConfig(map="map2", robots=3, seed=1, ap=60, merge_guard=True))
    for _ in range(40):
        sim.step()
    for robot in sim.robots:
        assert_map_matches_truth(robot.own, robot.start, sim.world)
    for group in sim.groups:
        assert int(np.count_nonzero(group.map.grid == YELLOW)) == group.map.yellow


def test_json_has_guarded_out_only_with_the_guard_and_undone_merges_always():
    plain = simulate(SimConfig(map="map1", robots=2)).to_dict()
    guarded = simulate(SimConfig(map="map1", robots=2, merge_guard=True)).to_dict()
    assert "guarded_out" not in plain and plain["undone_merges"] == 0
    assert {"guarded_out", "undone_merges"} <= set(guarded)
