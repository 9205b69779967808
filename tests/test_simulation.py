"""The step loop: truth, determinism and invariants (SPEC "One step", "End of a run")."""

import random

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation, simulate
from cslam_game.core.mapfile import generate_map
from tests.helpers import assert_map_matches_truth, free_at, world

SMALL = world("""
    ###########
    #.....#...#
    #.###.#.#.#
    #...#...#.#
    ###.#####.#
    #.........#
    ###########
""", "small")  # fmt: skip


@pytest.mark.parametrize("start", [(1, 1), (5, 9), (3, 3)])
@pytest.mark.parametrize("table", ["thesis", "mask16"])
def test_single_robot_final_map_is_the_true_map(start, table):
    sim = Simulation(SimConfig(map=SMALL, robots=1, starts=(start,), landmarks=table))
    result = sim.run()
    assert result.explored and result.map_accuracy == 1.0
    assert_map_matches_truth(sim.groups[0].map, start, SMALL, table, complete=True)
    assert result.steps >= result.lower_bound


def test_step_counts_move_rounds_and_robot_follows_corridor():
    w = world("""
        #####
        #...#
        #####
    """)
    sim = Simulation(SimConfig(map=w, robots=1, starts=((1, 1),)))
    assert sim.step_count == 0 and not sim.finished
    sim.step()
    assert sim.robots[0].pos == (1, 2) and sim.step_count == 1
    sim.step()
    assert sim.finished and sim.explored and sim.step_count == 2


def test_one_free_cell_ends_at_step_zero():
    w = world("""
        ###
        #.#
        ###
    """)
    r = simulate(SimConfig(map=w, robots=1))
    assert r.explored and r.steps == 0 and r.lower_bound == 0


def test_two_robots_merge_correctly_and_share_one_map():
    sim = Simulation(SimConfig(map=SMALL, robots=2, ws=4, ap=80, starts=((1, 1), (5, 9))))
    result = sim.run()
    assert result.merges and all(m.correct for m in result.merges)
    assert result.all_merged and len(sim.groups) == 1
    (m,) = result.merges
    assert m.offset == (4, 8) and m.robots == (1, 2) and m.percent >= 80
    assert_map_matches_truth(sim.groups[0].map, (1, 1), SMALL)


def test_wrong_merge_is_labelled_and_lowers_accuracy():
    w = world("""
        #########
        #.......#
        #.#.#.#.#
        #.......#
        #########
    """)  # periodic: windows repeat every two columns
    result = simulate(SimConfig(map=w, robots=2, ws=3, ap=60, starts=((1, 1), (1, 7))))
    (m,) = result.merges
    assert not m.correct and m.offset != (0, 6)  # the true offset is (0, 6)
    assert result.wrong_merges == 1
    assert result.map_accuracy < 1.0 and result.inconsistencies > 0


def test_cap_reports_not_explored():
    r = simulate(SimConfig(map=SMALL, robots=1, starts=((1, 1),), max_steps=5))
    assert r.steps == 5 and not r.explored


def test_same_config_same_result_even_with_global_random_disturbed():
    cfg = SimConfig(map=SMALL, robots=3, ws=3, ap=70, seed=11)
    first = simulate(cfg).behaviour()
    random.seed(123)
    np.random.seed(456)
    random.random(), np.random.random(10)
    second = simulate(cfg).behaviour()
    assert first == second


def test_seed_changes_starts():
    starts = {simulate(SimConfig(map=SMALL, robots=3, seed=s)).starts for s in range(6)}
    assert len(starts) > 1
    for s in starts:
        assert len(set(s)) == 3 and all(free_at(SMALL, *cell) for cell in s)


def test_markers_fix_starts():
    w = world("""
        #######
        #1...2#
        #.###.#
        #.....#
        #######
    """)
    r = simulate(SimConfig(map=w, robots=3, seed=4))
    assert r.starts[:2] == ((1, 1), (1, 5)) and r.starts[2] not in r.starts[:2]


def test_result_json_keys():
    d = simulate(SimConfig(map=SMALL, robots=2, ws=4, starts=((1, 1), (5, 9)))).to_dict()
    assert list(d) == [
        "steps", "explored", "all_merged", "robots", "ws", "ap", "seed", "map", "free_cells",
        "lower_bound", "merges", "wrong_merges", "inconsistencies", "map_accuracy",
        "elapsed_s", "match_s", "starts", "refused_merges", "refusals", "undone_merges",
        "stalled", "all_merged_step", "final_groups",
    ]  # fmt: skip
    assert set(d["merges"][0]) == {"step", "robots", "percent", "offset", "correct"}
    assert d["starts"] == [[1, 1], [5, 9]] and d["free_cells"] == SMALL.free_cells


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10_000),
    size=st.integers(7, 15),
    robots=st.integers(1, 5),
    ws=st.integers(2, 5),
    ap=st.sampled_from([40, 60, 80, 100]),
    table=st.sampled_from(["thesis", "mask16"]),
)
def test_properties_on_generated_maps(seed, size, robots, ws, ap, table):
    cap_free = (size - 2) ** 2 // 2
    w = generate_map(size, max(robots, min(cap_free, size * 3)), seed)
    cfg = SimConfig(map=w, robots=robots, ws=ws, ap=ap, seed=seed, landmarks=table)
    sim = Simulation(cfg)
    while not sim.finished:
        sim.step()
        for robot in sim.robots:
            assert w.free[robot.pos], "a robot stands inside a wall"
    result = sim.result()
    assert result.steps <= sim.max_steps
    assert 0.0 <= result.map_accuracy <= 1.0
    if result.explored and result.wrong_merges == 0:
        assert result.map_accuracy == 1.0
        assert result.inconsistencies == 0
        assert result.steps >= result.lower_bound
    for m in result.merges:  # the label is the truth: correct merges carry the true offset
        a, b = m.robots
        true = tuple(np.subtract(result.starts[b - 1], result.starts[a - 1]))
        assert m.correct == (m.offset == true)


def test_core_imports_without_pygame():
    import subprocess
    import sys

    code = (
        "import sys; import cslam_game, cslam_game.cli, cslam_game.core.simulation; "
        "from cslam_game import simulate, SimConfig; "
        "assert 'pygame' not in sys.modules, 'pygame imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_merges_and_undos_carry_the_number_of_the_step_that_made_them():
    """A merge recorded during the k-th move round is labelled k (step 0: before any move),
    so `--max-steps k` shows exactly the merges labelled up to k."""
    for config in (
        SimConfig(map="map1", robots=8, ap=40, seed=0),
        SimConfig(map="map2", robots=5, ap=40, seed=1, merge_guard=True),
        SimConfig(map="map1", robots=2, ws=2, starts=((1, 1), (1, 1))),
    ):
        sim = Simulation(config)
        assert all(m.step == 0 for m in sim.merges)
        seen_merges, seen_undone = len(sim.merges), len(sim.undone)
        while not sim.finished:
            sim.step()
            assert all(m.step == sim.step_count for m in sim.merges[seen_merges:])
            assert all(step == sim.step_count for _, step in sim.undone[seen_undone:])
            seen_merges, seen_undone = len(sim.merges), len(sim.undone)
        assert seen_merges > 0
    # one start cell, WS 2: a window of the first 3x3 maps holds 3 known cells of 4
    same = SimConfig(map="map1", robots=2, ws=2, ap=75, starts=((1, 1), (1, 1)), max_steps=0)
    assert [m.step for m in simulate(same).merges] == [0]  # merged before any move
