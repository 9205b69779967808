"""A ``WorldMap`` built in code is checked like a loaded one (SPEC "World"): nothing
reaches ``Simulation`` that a map file could not hold."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cslam_game import SimConfig
from cslam_game.core.simulation import Simulation
from cslam_game.core.world import WorldMap
from cslam_game.errors import ConfigError, MapError

CORRIDOR = np.array(
    [
        [0, 0, 0, 0, 0],
        [0, 1, 1, 1, 0],
        [0, 0, 0, 0, 0],
    ],
    dtype=bool,
)


def test_a_valid_world_runs_through_simulation():
    world = WorldMap(CORRIDOR.copy(), "corridor", {1: (1, 1)})
    config = SimConfig(map=world, robots=1, ws=2, ap=50)
    sim = Simulation(config, world)
    assert sim.robots[0].pos == (1, 1)  # the marker is the start
    result = sim.run()
    assert result.explored == 1.0 and result.steps >= 2  # three cells: it had to walk


@pytest.mark.parametrize(
    "markers, words",
    [
        ({1: (0, 0)}, "start marker 1 on a wall"),
        ({1: (7, 1)}, "outside the grid"),
        ({1: (1, -1)}, "outside the grid"),
        ({12: (1, 1)}, "not a robot number 1-9"),
        ({1: (1.0, 1)}, "is not a (row, col)"),
    ],
)
def test_bad_markers_never_reach_a_run(markers, words):
    with pytest.raises(MapError, match=words.replace("(", r"\(").replace(")", r"\)")):
        WorldMap(CORRIDOR.copy(), "code", markers)


def test_split_world_is_refused_not_explored_at_step_0():
    free = CORRIDOR.copy()
    free[1, 2] = False
    with pytest.raises(MapError, match="not connected: 2 separate regions"):
        WorldMap(free, "split")


@pytest.mark.parametrize(
    "free, words",
    [
        (np.zeros((3, 3), bool), "no free cell"),
        (CORRIDOR.astype(int), "2-D bool array"),
        (CORRIDOR[1], "2-D bool array"),
        ([[True]], "2-D bool array"),
    ],
)
def test_bad_grids_are_refused(free, words):
    with pytest.raises(MapError, match=words):
        WorldMap(free, "code")


def test_replace_checks_again_and_the_name_must_be_text():
    world = WorldMap(CORRIDOR.copy(), "ok")
    with pytest.raises(MapError, match="on a wall"):
        dataclasses.replace(world, markers={2: (2, 2)})
    with pytest.raises(MapError, match="name must be a string"):
        WorldMap(CORRIDOR.copy(), name=3)


@pytest.mark.parametrize(
    "fields, words",
    [
        ({"robots": 4}, "4 robots do not fit"),
        ({"robots": 1, "starts": ((0, 0),)}, "is on a wall"),
        ({"robots": 1, "starts": ((5, 1),)}, "outside the 3x5 map"),
    ],
)
def test_a_world_passed_to_simulation_gets_the_config_checks(fields, words):
    """Robots that do not fit and starts on walls are refused as for a loaded map, not
    left to fail deep inside the run (a numpy error) or to start a robot in a wall."""
    world = WorldMap(CORRIDOR.copy(), "corridor", {})
    config = SimConfig(ws=2, ap=50, **fields)  # the config names another map: world wins
    with pytest.raises(ConfigError, match=words):
        Simulation(config, world)
