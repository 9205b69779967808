"""``cslam maps check | list | generate``."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cslam_game.cli import main
from cslam_game.core.mapfile import load_map, parse_map

REPO = Path(__file__).resolve().parents[1]
GOOD = "; ok\n#####\n#1..#\n#.#.#\n#####\n"
BAD = "; bad\n; two comments\n#####\n#.x.#\n#####\n"


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    good = tmp_path / "good.txt"
    good.write_text(GOOD)
    bad = tmp_path / "bad.txt"
    bad.write_text(BAD)
    return {"good": good, "bad": bad}


def test_check_ok(files, capsys):
    assert main(["maps", "check", str(files["good"])]) == 0
    out = capsys.readouterr().out
    assert "good: 4x5, 5 free cells, alleys only: yes" in out
    assert "1 at (1, 1)" in out


def test_check_reports_every_bad_file_and_goes_on(files, capsys, tmp_path):
    missing = tmp_path / "missing.txt"
    argv = ["maps", "check", str(files["bad"]), str(missing), str(files["good"])]
    assert main(argv) == 2
    captured = capsys.readouterr()
    err_lines = captured.err.splitlines()
    assert f"{files['bad']}:4:3: unknown character 'x'" in err_lines[0]
    assert err_lines[1] == f"{missing}: no such map file"
    assert "2 of 3 maps invalid" in captured.err
    assert "good: 4x5" in captured.out  # the good file after them was still checked


def test_check_not_utf8(tmp_path, capsys):
    path = tmp_path / "latin1.txt"
    path.write_bytes(b"###\n#.#\n#\xe9#\n")
    assert main(["maps", "check", str(path)]) == 2
    assert f"{path}:3:2: not UTF-8" in capsys.readouterr().err


def test_check_shipped_map_by_name(capsys):
    assert main(["maps", "check", "map1", "rooms1"]) == 0
    out = capsys.readouterr().out
    assert "alleys only: yes" in out and "alleys only: no" in out


def test_list(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path))
    (tmp_path / "one.txt").write_text(GOOD)
    (tmp_path / "two.txt").write_text("####\n#..#\n#..#\n####\n")
    assert main(["maps", "list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["one", "4x5", "5", "free", "alleys", "only"]
    assert lines[1].split() == ["two", "4x4", "4", "free", "rooms"]


def test_list_reports_invalid_and_empty(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path))
    assert main(["maps", "list"]) == 2
    assert "no maps" in capsys.readouterr().err
    (tmp_path / "bad.txt").write_text(BAD)
    (tmp_path / "good.txt").write_text(GOOD)
    assert main(["maps", "list"]) == 2
    captured = capsys.readouterr()
    assert "bad.txt:4:3: unknown character" in captured.err
    assert captured.out.startswith("good")


def test_list_shipped(monkeypatch, capsys):
    monkeypatch.delenv("CSLAM_MAPS_DIR", raising=False)
    assert main(["maps", "list"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert {"map1", "map5", "maze61", "maze121", "rooms1", "rooms2"} <= set(names)


def test_generate_to_file(tmp_path, capsys):
    out = tmp_path / "gen.txt"
    argv = ["maps", "generate", "--size", "15x17", "--free", "90", "--seed", "3", "--out", str(out)]
    assert main(argv) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    world = load_map(out)
    assert world.shape == (15, 17) and world.free_cells == 90 and world.alleys_only()
    assert out.read_text().startswith("; made by: cslam maps generate --size 15x17 --free 90")


def test_generate_refuses_overwrite_unless_forced(tmp_path, capsys):
    out = tmp_path / "gen.txt"
    out.write_text("keep me")
    argv = ["maps", "generate", "--size", "11", "--free", "30", "--out", str(out)]
    assert main(argv) == 2
    assert "exists; use --force" in capsys.readouterr().err
    assert out.read_text() == "keep me"
    assert main([*argv, "--force", "--rooms", "1"]) == 0
    assert load_map(out).free_cells == 30


def test_generate_to_stdout_is_deterministic(capsys):
    argv = ["maps", "generate", "--size", "13", "--free", "50", "--seed", "7"]
    assert main(argv) == 0
    first = capsys.readouterr().out
    assert main(argv) == 0
    assert capsys.readouterr().out == first
    world = parse_map(first)
    assert world.free_cells == 50 and not np.any(world.free[0])


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--size", "2", "--free", "1"], "size must be an integer >= 3"),
        (["--size", "9", "--free", "500"], "does not fit"),
        (["--size", "9", "--free", "10", "--seed", "-4"], "seed must be"),
        (["--size", "9", "--free", "40", "--rooms", "6"], "could not fit"),
    ],
)
def test_generate_bad_values_exit_2_with_one_line(argv, message, capsys):
    assert main(["maps", "generate", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "argv",
    [
        ["generate", "--size", "9q", "--free", "3"],
        ["generate", "--free", "3"],
        ["generate", "--size", "9", "--free", "x"],
        ["check"],
        [],
    ],
)
def test_usage_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(["maps", *argv])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error:" in err and "--help" in err  # one line, a hint


@pytest.mark.parametrize("action", ["check", "list", "import", "generate"])
def test_every_option_has_help(action, capsys):
    with pytest.raises(SystemExit) as info:
        main(["maps", action, "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for line in text.splitlines():
        if line.strip().startswith("--"):
            assert len(line.split()) > 2, f"no help for {line!r}"


def test_module_entry_point_gives_no_traceback(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text(BAD)
    command = [sys.executable, "-m", "cslam_game.cli", "maps", "check", str(bad), "nosuchmap"]
    run = subprocess.run(command, capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 2
    assert "Traceback" not in run.stderr
    assert f"{bad}:4:3:" in run.stderr and "nosuchmap: no such map; known maps:" in run.stderr


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_generate_into_a_folder_is_refused(tmp_path, capsys, force):
    argv = ["maps", "generate", "--size", "9", "--free", "20", "--out", str(tmp_path), *force]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and f"{tmp_path}: is a directory; give a file name" in err


def test_counts_of_one_are_singular(tmp_path, capsys):
    one = tmp_path / "one.txt"
    one.write_text("###\n#.#\n###\n")
    assert main(["maps", "check", str(one)]) == 0
    assert "1 free cell," in capsys.readouterr().out
    assert main(["run", "--map", str(one), "--robots", "1"]) == 0
    assert "1 free cell, 1 robot, WS 5" in capsys.readouterr().out


def test_a_reader_that_leaves_early_is_no_error(monkeypatch):
    """``cslam maps list | head -1``: the pipe's reader is gone when the list is written;
    the command stops quietly with exit 0 (it is not a bad map or a full disk)."""
    read, write = os.pipe()
    os.close(read)  # the reader left: every write now fails with a broken pipe
    gone, err = os.fdopen(write, "w", buffering=1), io.StringIO()  # each line written
    monkeypatch.setattr(sys, "stdout", gone)
    monkeypatch.setattr(sys, "stderr", err)
    code = main(["maps", "list"])
    monkeypatch.undo()
    with contextlib.suppress(BrokenPipeError):  # (what the list left in the buffer)
        gone.close()
    assert (code, err.getvalue()) == (0, "")


def test_an_unknown_option_of_a_maps_command_points_to_that_commands_help(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["maps", "generate", "--size", "5", "--perfect", "--bogus"])
    assert stop.value.code == 2
    assert capsys.readouterr().err == (
        "cslam maps generate: error: unrecognized arguments: --bogus "
        "(see 'cslam maps generate --help')\n"
    )
