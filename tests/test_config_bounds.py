"""SimConfig refuses what no run can use (huge, non-finite, wrongly typed) and stores plain
Python values, so a result always goes through ``json.dumps``."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest

from cslam_game import SimConfig, simulate
from cslam_game.config import MAX_SEED, MAX_WS
from cslam_game.errors import ConfigError, CslamError
from cslam_game.experiments.grid import build_grid
from tests.helpers import run_cli


@pytest.mark.parametrize(
    "changes, needle",
    [
        ({"ws": 10**30}, "ws must be at most 10,000"),
        ({"ws": 3037000500}, "ws must be at most 10,000"),
        ({"ws": 99999999999999999999}, "ws must be at most"),
        ({"robots": 10**30}, "robots must be at most"),
        ({"robots": 1001}, "robots must be at most 1,000"),
        ({"seed": MAX_SEED + 1}, "seed must be at most"),
        ({"max_steps": 10**30}, "max_steps must be at most"),
        ({"comm_range": 10**30}, "comm_range must be at most"),
        ({"merge_guard": True, "guard_overlap": math.inf}, "guard_overlap must be a number >= 0"),
        ({"merge_guard": True, "guard_overlap": 1e300}, "guard_overlap must be a number >= 0"),
        ({"merge_guard": True, "guard_overlap": math.nan}, "guard_overlap must be a number >= 0"),
        ({"ap": math.inf}, "ap must be from 0 to 100"),
        ({"ap": 10**400}, "ap must be from 0 to 100"),  # too big for a float
        ({"comm_loss": math.inf}, "comm_loss must be a probability from 0 to 1"),
        ({"strategy": []}, "unknown strategy []"),
        ({"strategy": ["thesis"]}, "unknown strategy"),
        ({"landmarks": {}}, "unknown landmark table {}"),
        ({"headings": ["north"]}, "unknown heading mode"),
        ({"starts": ((math.inf, 1),), "robots": 1}, "starts must be (row, col) pairs"),
        ({"starts": ((1.5, 1),), "robots": 1}, "starts must be (row, col) pairs"),
        ({"starts": ((True, 1),), "robots": 1}, "starts must be (row, col) pairs"),
        ({"ws": np.bool_(True)}, "ws must be a whole number"),
        ({"ws": 5.0}, "ws must be a whole number"),
        ({"guard_overlap": 2.0}, "guard_overlap works with merge_guard only"),
    ],
)
def test_out_of_bounds_or_wrong_type_is_a_config_error(changes, needle):
    with pytest.raises(ConfigError) as info:
        SimConfig(**changes)
    assert needle in str(info.value)
    assert len(str(info.value)) < 200  # a huge number is cut in the message


def test_the_bounds_themselves_are_accepted():
    config = SimConfig(ws=MAX_WS, seed=MAX_SEED, max_steps=10**9, comm_range=10**7)
    assert (config.ws, config.seed) == (MAX_WS, MAX_SEED)
    assert SimConfig(merge_guard=True, guard_overlap=10**6).guard_overlap == 1e6


def test_the_largest_ws_runs_fast_and_merges_nothing():
    """WS 10,000 on a 15x15 map: no window fits (nothing merges); no endless loop."""
    t0 = time.perf_counter()
    result = simulate(SimConfig(ws=MAX_WS))
    assert time.perf_counter() - t0 < 5
    assert result.explored and result.merges == ()
    same_steps = simulate(SimConfig(ws=16))  # also larger than map1: the same run
    assert result.steps == same_steps.steps


def test_numpy_values_become_plain_python_and_the_result_is_json():
    config = SimConfig(
        robots=np.int64(3),
        ws=np.int32(5),
        ap=np.float32(80),
        seed=np.uint8(2),
        max_steps=np.int16(500),
        comm_range=np.int64(50),
        comm_loss=np.float16(0),
        merge_guard=np.bool_(True),
        guard_overlap=np.float64(0.5),
        starts=np.array([[1, 5], [1, 6], [1, 7]]),
    )
    for name in ("robots", "ws", "seed", "max_steps", "comm_range"):
        assert type(getattr(config, name)) is int, name
    for name in ("ap", "comm_loss", "guard_overlap"):
        assert type(getattr(config, name)) is float, name
    assert type(config.merge_guard) is bool
    assert all(type(v) is int for cell in config.starts for v in cell)
    plain = SimConfig(robots=3, ws=5, ap=80, seed=2, max_steps=500, comm_range=50,
                      merge_guard=True, guard_overlap=0.5,
                      starts=((1, 5), (1, 6), (1, 7)))  # fmt: skip
    assert config == plain
    data = json.loads(json.dumps(simulate(config).to_dict()))
    assert data["robots"] == 3 and data["seed"] == 2
    assert data["steps"] == simulate(plain).steps


def test_guard_overlap_without_the_guard_is_refused_everywhere(tmp_path, capsys):
    """cslam run, the API and experiment --set give the same verdict."""
    code, _, err = run_cli(capsys, "run", "--guard-overlap", "2")
    assert code == 2 and "--guard-overlap works with --merge-guard only" in err
    with pytest.raises(ConfigError, match="guard_overlap works with merge_guard only"):
        SimConfig(guard_overlap=2)
    code, _, err = run_cli(capsys, "experiment", "sweep", "--maps", "map1", "--runs", "1",
                           "--set", "guard_overlap=2", "--out", tmp_path / "x")  # fmt: skip
    assert code == 2 and "guard_overlap works with --merge-guard on only" in err
    assert len(err.strip().splitlines()) == 1
    with pytest.raises(CslamError, match="--merge-guard on only"):
        build_grid(["map1"], {"merge_guard": [True, False], "guard_overlap": [2]}, 1)
    # with the guard on: accepted, and the value reaches the cells
    grid = build_grid(["map1"], {"merge_guard": [True], "guard_overlap": [2]}, 1)
    assert [cell["guard_overlap"] for cell in grid.cells()] == [2.0]


def test_huge_ws_from_the_command_line_is_one_line(capsys):
    for value in ("99999999999999999999", "3037000500"):
        t0 = time.perf_counter()
        code, out, err = run_cli(capsys, "run", "--ws", value)
        assert code == 2 and out == "" and time.perf_counter() - t0 < 5
        assert err.count("\n") == 1 and "ws must be at most 10,000" in err


def test_counts_of_one_are_worded_in_the_singular():
    from cslam_game.core.world import WorldMap

    one = np.zeros((3, 3), bool)
    one[1, 1] = True
    with pytest.raises(ConfigError, match="^2 robots do not fit on tiny: it has 1 free cell$"):
        SimConfig(robots=2).check_world(WorldMap(one, "tiny"))
    with pytest.raises(ConfigError, match="^1 start cell given for 2 robots$"):
        SimConfig(robots=2, starts=((1, 1),))
