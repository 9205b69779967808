"""Refusal records (issue 11): every refused alignment is recorded once, with its conflicts."""

import json

import numpy as np
import pytest

from cslam_game import SimConfig, Simulation, simulate
from cslam_game.core.local_map import WALL, YELLOW, LocalMap
from cslam_game.core.result import MAX_REFUSAL_CELLS
from tests.helpers import run_cli


def plain_conflicts(a, b, offset):
    """Conflicting frame cells (in A's frame) of B laid on A, by a plain loop over A's cells."""
    top, left, bottom, right = a.frame_bounds()
    found = []
    for r in range(top, bottom):
        for c in range(left, right):
            x, y = a.get(r, c), b.get(r - offset[0], c - offset[1])
            free_x, free_y = x == YELLOW or x >= 0, y == YELLOW or y >= 0
            if (x == WALL and free_y) or (y == WALL and free_x) or (x >= 0 and y >= 0 and x != y):
                found.append((r, c))
    return found


def conflicting_offset(sim):
    """A small offset at which the two groups' maps conflict (several cells)."""
    ga, gb = sim.groups
    for r in range(-3, 4):
        for c in range(-3, 4):
            if len(plain_conflicts(ga.map, gb.map, (r, c))) >= 2:
                return (r, c)
    raise AssertionError("no conflicting offset")


def two_robot_sim(**changes):
    sim = Simulation(SimConfig(map="map1", robots=2, seed=3, ap=100, **changes))
    for _ in range(4):  # grow the maps a little so overlaps can conflict
        sim.step()
    assert len(sim.groups) == 2
    return sim


def test_a_refused_merge_records_its_conflicting_cells():
    sim = two_robot_sim()
    ga, gb = sim.groups
    offset = conflicting_offset(sim)
    expected = plain_conflicts(ga.map, gb.map, offset)
    before = sim.refused_merges
    assert not sim.merge_groups(ga, gb, offset, agree=20, window_a=(1, 2), window_b=(3, 4))
    (record,) = sim.refusals
    assert record.step == sim.step_count and record.robots == (1, 2)
    assert record.members == ((1,), (2,)) and record.offset == offset
    assert record.conflicts == len(expected) and list(record.cells) == expected
    assert record.percent == 100.0 * 20 / 25 and record.rotation is None
    assert (record.window_a, record.window_b, record.reason) == ((1, 2), (3, 4), "conflict")
    assert sim.refused_merges == before + 1


def test_the_same_alignment_refused_again_is_one_record_two_events():
    sim = two_robot_sim()
    ga, gb = sim.groups
    offset = conflicting_offset(sim)
    before = sim.refused_merges
    assert not sim.merge_groups(ga, gb, offset, agree=20)
    assert not sim.merge_groups(ga, gb, offset, agree=20)
    assert len(sim.refusals) == 1 and sim.refused_merges == before + 2


def test_cells_are_bounded_but_the_count_is_exact():
    sim = Simulation(SimConfig(map="map1", robots=2, seed=3))
    ga, gb = sim.groups
    ga.map = LocalMap(np.full((12, 12), WALL, dtype=np.int8), (2, 3))  # hand-made maps:
    gb.map = LocalMap(np.full((12, 12), YELLOW, dtype=np.int8), (0, 0))  # all wall, all free
    assert not sim.merge_groups(ga, gb, (1, 1), agree=0)
    (record,) = sim.refusals
    expected = [(r, c) for r in range(-2, 10) for c in range(-3, 9) if r >= 1 and c >= 1]
    assert record.conflicts == len(expected) == 8 * 9
    assert list(record.cells) == expected[:MAX_REFUSAL_CELLS]


@pytest.mark.parametrize(
    "changes",
    [{}, {"merge_guard": True}, {"headings": "random"}, {"comm_range": 6}],
    ids=["thesis", "guard", "random", "radio"],
)
def test_refusal_invariants_on_real_runs(changes):
    for mapname in ("map1", "map3"):
        for seed in range(3):
            sim = Simulation(SimConfig(map=mapname, robots=5, seed=seed, **changes))
            seen = 0
            while not sim.finished:
                sim.step()
                for record in sim.refusals[seen:]:  # new records belong to this step
                    assert record.step == sim.step_count
                    assert record.percent >= sim.config.ap
                    if record.reason == "conflict":
                        assert record.conflicts >= 1
                        assert len(record.cells) == min(record.conflicts, MAX_REFUSAL_CELLS)
                    else:
                        assert record.reason in ("ambiguous", "thin") and record.conflicts == 0
                    assert (record.rotation is None) == ("headings" not in changes)
                seen = len(sim.refusals)
            result = sim.result()
            keys = {(r.members, r.rotation, r.offset) for r in result.refusals}
            assert len(keys) == len(result.refusals)  # one record per distinct alignment
            conflict = sum(r.reason == "conflict" for r in result.refusals)
            assert conflict <= result.refused_merges
            assert (conflict == 0) == (result.refused_merges == 0)


def test_json_carries_refusals_undone_and_stalled(capsys):
    code, out, _ = run_cli(capsys, "run", "--map", "map1", "--seed", "0", "--json")
    assert code == 0
    data = json.loads(out)
    result = simulate(SimConfig(map="map1", seed=0))
    assert data["refused_merges"] == result.refused_merges > 0
    assert data["refusals"] == [
        {
            "step": r.step,
            "robots": list(r.robots),
            "percent": r.percent,
            "offset": list(r.offset),
            "rotation": None,
            "conflicts": r.conflicts,
        }
        for r in result.refusals
    ]
    assert data["undone_merges"] == 0 and data["stalled"] is False
    assert np.all([r["conflicts"] >= 1 for r in data["refusals"]])
