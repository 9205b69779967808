"""CLI: headings and communication options in run and experiment; bad input exits 2."""

import json

import pytest

from cslam_game import SimConfig, simulate
from cslam_game.errors import ConfigError
from tests.helpers import run_cli

BAD = [
    (["--headings", "sideways"], "invalid choice"),
    (["--comm-range", "-1"], "comm_range must be at least 0"),
    (["--comm-range", "far"], "expected a whole number of grid steps or 'none'"),
    (["--comm-loss", "1.5"], "comm_loss must be a probability from 0 to 1"),
    (["--comm-loss", "-0.1"], "comm_loss must be a probability from 0 to 1"),
    (["--comm-loss", "nan"], "comm_loss must be a probability from 0 to 1"),
    (["--comm-loss", "often"], "invalid float value"),
]


@pytest.mark.parametrize("args, needle", BAD)
def test_run_refuses_bad_values_with_exit_2(capsys, args, needle):
    code, out, err = run_cli(capsys, "run", *args)
    assert code == 2 and needle in err
    assert "Traceback" not in err and out == ""


@pytest.mark.parametrize("args, needle", BAD + [(["--set", "comm_loss=2"], "comm_loss must")])
def test_experiment_refuses_bad_values_with_exit_2(capsys, tmp_path, args, needle):
    code, out, err = run_cli(
        capsys, "experiment", "sweep", "--maps", "map1", "--runs", "1", "--out",
        str(tmp_path / "x"), "--quiet", "--no-plots", *args,
    )  # fmt: skip
    assert code == 2 and needle in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "changes",
    [
        {"headings": "up"},
        {"comm_range": -3},
        {"comm_range": 2.5},
        {"comm_loss": 7},
        {"comm_loss": "x"},
    ],
)
def test_config_refuses_bad_values(changes):
    with pytest.raises(ConfigError):
        SimConfig(**changes)


def test_run_json_with_every_new_option(capsys):
    code, out, _ = run_cli(
        capsys, "run", "--map", "map1", "--seed", "1", "--headings", "random",
        "--comm-range", "6", "--comm-loss", "0.2", "--json",
    )  # fmt: skip
    assert code == 0
    data = json.loads(out)
    config = SimConfig(map="map1", seed=1, headings="random", comm_range=6, comm_loss=0.2)
    expected = simulate(config).to_dict()
    for key in ("elapsed_s", "match_s"):
        del data[key], expected[key]
    assert data == expected
    assert all("rotation" in m for m in data["merges"])


def test_experiment_sweeps_the_new_fields(capsys, tmp_path):
    out = tmp_path / "sweep"
    code, _, err = run_cli(
        capsys, "experiment", "sweep", "--maps", "map1", "--robots", "2", "--runs", "1",
        "--headings", "north", "random", "--comm-range", "none", "5", "--comm-loss", "0.5",
        "--executor", "serial", "--out", str(out), "--quiet", "--no-plots",
    )  # fmt: skip
    assert code == 0, err
    rows = (out / "results.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert {"headings", "comm_range", "comm_loss"} <= set(header)
    assert len(rows) == 1 + 4


def test_an_empty_starts_is_refused_not_ignored(capsys):
    code, _, err = run_cli(capsys, "run", "--map", "map1", "--starts", "")
    assert code == 2 and err.count("\n") == 1 and "--starts is empty" in err
