"""Hostile command lines and SimConfig fields: exit 0 or 2, one stderr line for 2, never a
traceback, always within a time bound (hypothesis, derandomized and small for CI)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, simulate
from cslam_game.errors import ConfigError, CslamError
from tests.helpers import run_cli

REPO = Path(__file__).resolve().parents[1]
BOUND_S = 20  #: no single command may take longer (a real run on these maps: milliseconds)
FUZZ = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

HUGE = ["99999999999999999999", "3037000500", str(2**64), "1e309", "-1e309", "1" * 5000]
ODD = ["", " ", "x", "-1", "0", "nan", "inf", "-inf", "1.5", "0x10", "1_000", "é", "none",
       "\x00", "5\n", "-0", "+5", "1e3"]  # fmt: skip


def number_text(low: int, high: int):
    return st.one_of(
        st.integers(low, high).map(str),
        st.sampled_from(HUGE + ODD),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
    )


# each option of `cslam run` with values from plausible to hostile (small maps only, so a
# run that is accepted ends in milliseconds)
RUN_OPTIONS = {
    "--map": st.sampled_from(
        ["map1", "map2", "rooms1", "nosuchmap", "", "x" * 300, "maps", "/dev/null", "map1\n"]
    ),  # fmt: skip
    "--robots": number_text(0, 8),
    "--ws": number_text(0, 20),
    "--ap": number_text(-5, 105),
    "--seed": number_text(-2, 10**6),
    "--starts": st.sampled_from(
        [
            "1,1",
            "1,5;1,6",
            "a,b",
            ";",
            "1,1;1,1",
            "1e9,1",
            "-1,-1",
            "inf,1",
            "99999999999999999999,1",
        ]
    ),  # fmt: skip
    "--strategy": st.sampled_from(["thesis", "coordinated", "oracle", "", "THESIS"]),
    "--landmarks": st.sampled_from(["thesis", "mask16", "x"]),
    "--max-steps": number_text(-1, 500),
    "--guard-overlap": number_text(-1, 5),
    "--headings": st.sampled_from(["north", "random", "south"]),
    "--comm-range": st.one_of(number_text(-1, 30), st.sampled_from(["none", "inf"])),
    "--comm-loss": number_text(-1, 2),
}
RUN_FLAGS = ["--merge-guard", "--json", "--quiet"]


def command_line(options: dict, flags: list[str]):
    return st.tuples(
        st.dictionaries(st.sampled_from(sorted(options)), st.none(), max_size=5).flatmap(
            lambda chosen: st.fixed_dictionaries({k: options[k] for k in chosen})
        ),
        st.lists(st.sampled_from(flags), unique=True, max_size=len(flags)),
    ).map(lambda t: [w for k, v in t[0].items() for w in (k, v)] + t[1])


def assert_clean(code, out, err, seconds):
    assert seconds < BOUND_S
    assert code in (0, 2), (code, err)
    assert "Traceback" not in err and "Traceback" not in out
    if code == 2:
        assert err.count("\n") == 1 and "error:" in err, err
    else:
        assert out.strip(), "exit 0 printed no result"


@FUZZ
@given(argv=command_line(RUN_OPTIONS, RUN_FLAGS))
def test_cslam_run_with_any_options(capsys, argv):
    t0 = time.perf_counter()
    code, out, err = run_cli(capsys, "run", *argv)
    assert_clean(code, out, err, time.perf_counter() - t0)
    if code == 0 and "--json" in argv:
        json.loads(out)


SWEEP_OPTIONS = {
    "--maps": st.sampled_from(["map1", "nosuchmap", "x" * 300, "map1\nmap2"]),
    "--robots": number_text(0, 4),
    "--ws": number_text(1, 8),
    "--ap": number_text(-5, 105),
    "--runs": number_text(0, 2),
    "--jobs": number_text(0, 3),
    "--max-steps": number_text(-1, 300),
    "--merge-guard": st.sampled_from(["on", "off", "maybe"]),
    "--headings": st.sampled_from(["north", "random", "x"]),
    "--comm-range": st.one_of(number_text(-1, 30), st.just("none")),
    "--comm-loss": number_text(-1, 2),
    "--set": st.sampled_from(
        [
            "guard_overlap=2",
            "guard_overlap=x",
            "seed=1",
            "nosuch=1",
            "ws",
            "ws=",
            "comm_loss=0.5,0.5",
            "ws=10000000",
        ]
    ),  # fmt: skip
    "--executor": st.sampled_from(["serial", "x"]),
    "--strategy": st.sampled_from(["thesis", "coordinated", "oracle", "x"]),
    "--landmarks": st.sampled_from(["thesis", "mask16", ""]),
    "--scheduler": st.sampled_from(["tcp://127.0.0.1:1", "x"]),  # without dask: refused
}
SWEEP_FLAGS = ["--resume", "--overwrite", "--keep-markers"]


@FUZZ
@given(argv=command_line(SWEEP_OPTIONS, SWEEP_FLAGS))
def test_cslam_experiment_with_any_options(tmp_path_factory, capsys, argv):
    out = tmp_path_factory.mktemp("sweep")
    if "--runs" not in argv:
        argv += ["--runs", "1"]
    if "--executor" not in argv:
        argv += ["--executor", "serial"]
    t0 = time.perf_counter()
    code, stdout, err = run_cli(capsys, "experiment", "sweep", "--out", out, "--no-plots",
                                "--quiet", *argv)  # fmt: skip
    assert seconds_ok(t0)
    assert code in (0, 2), (code, err)
    assert "Traceback" not in err
    if code == 2:
        assert err.count("\n") == 1 and "error:" in err, err


def seconds_ok(t0: float) -> bool:
    return time.perf_counter() - t0 < BOUND_S


def field_values(name: str, default: object):
    hostile = st.sampled_from([None, [], {}, (), "", "x", math.nan, math.inf, -math.inf,
                               10**30, -(10**30), True, 1.5, np.int64(3), np.float32(0.5),
                               np.bool_(True), b"5", object()])  # fmt: skip
    plausible = {
        "map": st.sampled_from(["map1", "map2"]),
        "robots": st.integers(1, 6),
        "ws": st.integers(2, 12),
        "ap": st.floats(0, 100),
        "seed": st.integers(0, 2**70),
        "starts": st.just(None),
        "strategy": st.sampled_from(["thesis", "coordinated", "oracle"]),
        "landmarks": st.sampled_from(["thesis", "mask16"]),
        "max_steps": st.one_of(st.none(), st.integers(0, 400)),
        "merge_guard": st.booleans(),
        "guard_overlap": st.floats(0, 3),
        "headings": st.sampled_from(["north", "random"]),
        "comm_range": st.one_of(st.none(), st.integers(0, 40)),
        "comm_loss": st.floats(0, 1),
    }[name]
    return st.one_of(plausible, plausible, hostile)


CONFIG_FIELDS = st.fixed_dictionaries(
    {}, optional={f.name: field_values(f.name, f.default) for f in fields(SimConfig)}
)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(values=CONFIG_FIELDS)
@example(values={"strategy": []})
@example(values={"landmarks": {}})
@example(values={"headings": []})
@example(values={"robots": 1, "starts": ((math.inf, 1),)})
@example(values={"robots": np.int64(3), "ws": np.int32(4), "seed": np.uint64(7)})
@example(values={"comm_range": np.int8(3), "max_steps": np.int64(9), "ap": np.float32(50)})
@example(values={"merge_guard": np.bool_(True), "guard_overlap": np.float32(1)})
@example(values={"ws": 10**30})
def test_simconfig_with_any_fields(values):
    try:
        config = SimConfig(**values)
    except ConfigError:
        return
    for f in fields(SimConfig):  # only plain Python values are stored
        value = getattr(config, f.name)
        assert type(value) in (int, float, str, bool, tuple, type(None)), (f.name, value)
    json.dumps({f.name: getattr(config, f.name) for f in fields(SimConfig)})


@settings(max_examples=25, deadline=None, derandomize=True)
@given(values=CONFIG_FIELDS)
def test_an_accepted_config_runs_and_its_result_is_json(values):
    try:
        config = SimConfig(**values)
        world = config.load_world()
    except CslamError:  # ConfigError, or MapError for a map name that is not a map
        return
    t0 = time.perf_counter()
    result = simulate(config.replace(map=world))
    assert time.perf_counter() - t0 < BOUND_S
    assert result.steps <= (config.max_steps if config.max_steps is not None else 10**9)
    json.dumps(result.to_dict())


@pytest.mark.parametrize(
    "argv",
    [
        ["cslam_game.cli", "run", "--ws", "99999999999999999999"],
        ["cslam_game.cli", "run", "--ws", "x"],
        ["cslam_game.cli", "experiment", "sweep", "--jobs", "500", "--runs", "1"],
        ["cslam_game.cli", "experiment", "sweep", "--runs", "100000000"],
        ["cslam_game.ui.app", "--ws", "x"],
    ],
)
def test_a_few_as_real_processes(argv):
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", *argv],
        capture_output=True, text=True, timeout=BOUND_S, cwd=REPO,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin", "SDL_VIDEODRIVER": "dummy",
             "SDL_AUDIODRIVER": "dummy", "PYGAME_HIDE_SUPPORT_PROMPT": "1"},
    )  # fmt: skip
    assert time.perf_counter() - t0 < BOUND_S
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "error:" in proc.stderr
    if "x" in argv:  # argparse's own error: the hint, not the usage block
        assert "--help" in proc.stderr and "usage:" not in proc.stderr
