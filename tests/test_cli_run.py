"""``cslam run``: output and every bad input (exit 2, one clear line, no traceback)."""

import json
import os
import subprocess
import sys

import pytest

from cslam_game import SimConfig, simulate
from tests.helpers import run_cli


@pytest.fixture
def bad_map(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("#####\n#..x#\n#####\n")
    return path


def test_json_output_is_the_api_result(capsys):
    code, out, err = run_cli(capsys, "run", "--map", "map1", "--seed", "3", "--json")
    assert code == 0 and err == ""
    got = json.loads(out)
    expected = simulate(SimConfig(map="map1", seed=3)).to_dict()
    for key in ("elapsed_s", "match_s"):
        got.pop(key), expected.pop(key)
    assert got == expected
    assert got["robots"] == 5 and got["ws"] == 5 and got["ap"] == 80.0  # thesis defaults


def test_summary_output(capsys):
    code, out, _ = run_cli(capsys, "run", "--robots", "2", "--seed", "1")
    assert code == 0
    assert "map1" in out and "2 robots" in out and "steps" in out


def test_starts_option(capsys):
    code, out, _ = run_cli(capsys, "run", "--robots", "2", "--starts", "1,1;3,1", "--json")
    assert code == 0 and json.loads(out)["starts"] == [[1, 1], [3, 1]]


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--map", "no_such_map"], "no such map"),
        (["--map", "/nonexistent/dir/m.txt"], "m.txt"),
        (["--ws", "1"], "ws must be at least 2"),
        (["--ws", "five"], "invalid int value"),
        (["--ap", "150"], "ap must be from 0 to 100"),
        (["--ap", "-1"], "ap must be from 0 to 100"),
        (["--ap", "lots"], "invalid float value"),
        (["--robots", "0"], "robots must be at least 1"),
        (["--robots", "500"], "do not fit"),
        (["--robots", "100000"], "robots must be at most 1,000"),
        (["--robots", "2", "--starts", "1,1;1"], "not 'row,col'"),
        (["--robots", "2", "--starts", "1,1;a,b"], "not two whole numbers"),
        (["--robots", "2", "--starts", "1,1"], "1 start cell given for 2 robots"),
        (["--robots", "1", "--starts", "500,500"], "outside"),
        (["--robots", "1", "--starts", "0,0"], "on a wall"),
        (["--strategy", "magic"], "invalid choice"),
        (["--landmarks", "magic"], "invalid choice"),
        (["--max-steps", "-3"], "max_steps must be at least 0"),
        (["--merge-guard", "--guard-overlap", "-1"], "guard_overlap must be a number >= 0"),
        (["--guard-overlap", "2"], "--guard-overlap works with --merge-guard only"),
        (["--map", ""], "--map: empty map name"),
        (["--map", "/nonexistent/dir/m.txt"], "/nonexistent/dir/m.txt: no such map file"),
    ],
)
def test_bad_input_exits_2_with_clear_message(capsys, args, needle):
    code, out, err = run_cli(capsys, "run", *args)
    assert code == 2
    assert needle in err
    assert "Traceback" not in err and out == ""


def test_bad_map_file_names_file_line_col(capsys, bad_map):
    code, _, err = run_cli(capsys, "run", "--map", str(bad_map))
    assert code == 2
    assert f"{bad_map}:2:4:" in err and "Traceback" not in err


def test_console_script_runs():
    out = subprocess.run(
        [sys.executable, "-m", "cslam_game.cli", "run", "--robots", "1", "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert json.loads(out.stdout)["robots"] == 1


def test_a_fifo_is_refused_not_read_forever(capsys, tmp_path):
    fifo = tmp_path / "pipe.txt"
    os.mkfifo(fifo)
    code, _, err = run_cli(capsys, "run", "--map", str(fifo))
    assert code == 2 and f"{fifo}: not a regular file" in err


def test_a_window_larger_than_the_map_is_noted(capsys, tmp_path):
    thin = tmp_path / "thin.txt"
    thin.write_text("#########\n#.......#\n#########\n")
    code, out, err = run_cli(capsys, "run", "--map", str(thin), "--robots", "2", "--ws", "4")
    assert code == 0 and "merges: 0" in out
    assert "note: WS 4 is larger than the 3x9 map" in err
    code, _, err = run_cli(capsys, "run", "--map", str(thin), "--robots", "2", "--ws", "3")
    assert code == 0 and err == ""


def test_an_unknown_option_points_to_the_sub_commands_help(capsys):
    code, _, err = run_cli(capsys, "run", "--map", "map1", "--bogus", "1")
    assert code == 2 and err == (
        "cslam run: error: unrecognized arguments: --bogus 1 (see 'cslam run --help')\n"
    )
