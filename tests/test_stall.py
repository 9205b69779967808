"""Stalled runs (issue 12): no knowledge gained, no new true cell for free-cells steps."""

import json

import numpy as np

from cslam_game import SimConfig, Simulation, simulate
from cslam_game.cli.run import summary
from cslam_game.core.local_map import UNKNOWN
from tests.helpers import force_wrong_merge


def wrongly_merged(mapname="map1", seed=0):
    sim = Simulation(SimConfig(map=mapname, robots=2, seed=seed, ap=100))
    force_wrong_merge(sim)
    return sim


def test_a_wrong_merge_that_never_resolves_ends_stalled_not_capped():
    sim = wrongly_merged()
    result = sim.run()
    assert result.stalled and not result.explored and sim.finished
    assert result.steps < sim.max_steps  # not the cap
    assert sim.quiet_steps == sim.stall_after == sim.world.free_cells
    data = result.to_dict()
    assert data["stalled"] is True and data["explored"] is False
    assert "STALLED at step" in summary(result)


def test_the_run_is_unchanged_up_to_the_stall():
    stalled = wrongly_merged().run()
    reference = wrongly_merged()
    reference.stall_after = 10**9  # no stall rule: the old run, to the same step
    reference.max_steps = stalled.steps
    old = reference.run()
    assert not old.stalled and old.steps == stalled.steps
    ours = wrongly_merged()
    ours.run()
    assert [r.trail for r in ours.robots] == [r.trail for r in reference.robots]
    assert old.merges == stalled.merges and old.inconsistencies == stalled.inconsistencies
    for a, b in zip(ours.groups, reference.groups, strict=True):
        np.testing.assert_array_equal(a.map.grid, b.map.grid)


def score(local) -> int:
    """Known cells plus landmark cells, by a plain count."""
    grid = local.grid
    return int((grid != UNKNOWN).sum()) + int((grid >= 0).sum())


def test_quiet_steps_follow_a_plain_reference_of_the_rule():
    for mapname, seed in (("map1", 0), ("map2", 4), ("map1", 5)):
        sim = wrongly_merged(mapname, seed)
        visited = {r.pos for r in sim.robots}
        best = {g.map.uid: score(g.map) for g in sim.groups}
        quiet = 0
        while not sim.finished:
            sim.step()
            progress = False
            for robot in sim.robots:
                if robot.pos not in visited:
                    visited.add(robot.pos)
                    progress = True
            now = {}
            for group in sim.groups:
                s = score(group.map)
                if group.map.uid in best and s > best[group.map.uid]:
                    progress = True
                now[group.map.uid] = max(s, best.get(group.map.uid, s))
            best = now
            quiet = 0 if progress else quiet + 1
            if not sim.explored:
                assert sim.quiet_steps == quiet, (mapname, seed, sim.step_count)
        assert sim.stalled == (quiet >= sim.world.free_cells)
        assert sim.stalled, (mapname, seed)


def test_runs_without_wrong_merges_never_stall():
    for mapname in ("map1", "map2", "map3", "map4", "map5", "rooms1"):
        for seed in range(3):
            for ap in (60, 80):
                r = simulate(SimConfig(map=mapname, seed=seed, ap=ap))
                if r.wrong_merges == 0:
                    assert r.explored and not r.stalled, (mapname, seed, ap)


def test_stalled_is_in_the_json_of_cslam_run(capsys):
    from tests.helpers import run_cli

    code, out, _ = run_cli(capsys, "run", "--map", "map1", "--robots", "5", "--seed", "5",
                           "--ap", "40", "--json")  # fmt: skip
    data = json.loads(out)
    assert code == 0 and data["stalled"] is True and data["explored"] is False
    assert data["wrong_merges"] >= 1
