"""results.csv survives a kill: resume ends with every run exactly once; bad tails are handled."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cslam_game.cli import main
from cslam_game.experiments.store import COLUMNS, ResultStore, key_of, read_rows

REPO = Path(__file__).resolve().parents[1]
SWEEP = ["experiment", "sweep", "--maps", "map1", "--robots", "3", "4", "5", "--runs", "30",
         "--no-plots", "--quiet"]  # fmt: skip
EXPECTED = 3 * 30


def cli(*argv) -> int:
    try:
        return main([str(a) for a in argv])
    except SystemExit as exc:
        return exc.code


def data_lines(path: Path) -> list[bytes]:
    return path.read_bytes().split(b"\n")[1:]


def test_killed_sweep_resumes_with_every_run_once(tmp_path):
    out = tmp_path / "out"
    results = out / "results.csv"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cslam_game.cli", *SWEEP, "--out", str(out), "--jobs", "2"],
        env=env,
        start_new_session=True,  # its own process group: the kill takes the pool too
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if results.exists() and len(results.read_bytes().split(b"\n")) > 3:
            break
        time.sleep(0.01)
    assert proc.poll() is None, f"the sweep ended before it could be killed: {proc.stderr.read()}"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(10)
    done = [ln for ln in data_lines(results) if ln]
    assert 0 < len(done) < EXPECTED
    # as if the kill had cut a write in half
    with open(results, "ab") as f:
        f.write(b"map1,5,5,80,29,,thes")
    before = results.read_bytes()
    assert cli(*SWEEP, "--out", out, "--resume", "--executor", "serial") == 0
    after = results.read_bytes()
    assert after.endswith(b"\n")
    rows = read_rows(results)
    keys = [key_of(r) for r in rows]
    assert len(rows) == EXPECTED and len(set(keys)) == EXPECTED
    assert {(r["robots"], r["seed"]) for r in rows} == {
        (str(n), str(s)) for n in (3, 4, 5) for s in range(30)
    }
    # the finished rows were kept as they were, not run again
    complete = before[: before.rfind(b"\n") + 1]
    assert after.startswith(complete)
    summary = read_rows(out / "summary.csv")
    assert [s["runs"] for s in summary] == ["30", "30", "30"]


@pytest.fixture
def finished(tmp_path):
    """A small finished sweep: (folder, argv to repeat it)."""
    out = tmp_path / "out"
    argv = ["experiment", "sweep", "--maps", "map1", "--robots", "2", "--runs", "4",
            "--out", out, "--no-plots", "--quiet", "--executor", "serial"]  # fmt: skip
    assert cli(*argv) == 0
    return out, argv


def test_corrupt_last_line_is_dropped_and_rerun(finished, capsys):
    out, argv = finished
    results = out / "results.csv"
    lines = results.read_bytes().split(b"\n")
    good = lines[:-2]  # drop the last row (and the empty piece after its newline)
    bad = lines[-2].replace(b",", b";", 3)  # a whole line with the wrong field count
    results.write_bytes(b"\n".join([*good, bad, b""]))
    capsys.readouterr()
    assert cli(*argv, "--resume") == 0
    assert "dropped a corrupt last line" in capsys.readouterr().err
    rows = read_rows(results)
    assert len(rows) == 4 and len({key_of(r) for r in rows}) == 4


def test_partial_last_line_without_newline_is_dropped(finished, capsys):
    out, argv = finished
    results = out / "results.csv"
    data = results.read_bytes()
    cut = data[: data.rfind(b"\n", 0, len(data) - 1) + 1 + 17]  # last row cut after 17 bytes
    results.write_bytes(cut)
    capsys.readouterr()
    assert cli(*argv, "--resume") == 0
    assert "dropped a partial last line" in capsys.readouterr().err
    rows = read_rows(results)
    assert len(rows) == 4 and len({key_of(r) for r in rows}) == 4
    assert results.read_bytes().endswith(b"\n")


def test_corrupt_line_in_the_middle_is_refused(finished, capsys):
    out, argv = finished
    results = out / "results.csv"
    lines = results.read_bytes().split(b"\n")
    lines[2] = b"garbage"
    results.write_bytes(b"\n".join(lines))
    capsys.readouterr()
    assert cli(*argv, "--resume") == 2
    err = capsys.readouterr().err
    assert "results.csv:3: corrupt row" in err and len(err.strip().splitlines()) == 1


def test_other_columns_are_refused(finished, capsys):
    out, argv = finished
    results = out / "results.csv"
    text = results.read_text().replace("version", "old_version", 1)
    results.write_text(text)
    assert cli(*argv, "--resume") == 2
    assert "columns differ" in capsys.readouterr().err


def test_resuming_another_sweeps_folder_is_refused_and_changes_nothing(finished, capsys):
    out, argv = finished
    before = {name: (out / name).read_bytes() for name in ("results.csv", "experiment.json")}
    other = [("3" if a == "2" else a) for a in argv]  # robots 3, not 2: another grid
    capsys.readouterr()
    assert cli(*other, "--resume") == 2
    err = capsys.readouterr().err
    assert "none of its 4 runs is in this sweep" in err and "robots 2" in err
    assert {name: (out / name).read_bytes() for name in before} == before


def test_resuming_with_more_runs_adds_the_new_seeds(finished, capsys):
    out, argv = finished
    more = [("6" if a == "4" else a) for a in argv]  # --runs 6: seeds 4 and 5 are new
    assert cli(*more, "--resume") == 0
    rows = read_rows(out / "results.csv")
    assert sorted(int(r["seed"]) for r in rows) == list(range(6))


def test_repeated_runs_count_once(finished, capsys):
    out, argv = finished
    results = out / "results.csv"
    lines = results.read_text().splitlines(keepends=True)
    results.write_text("".join(lines + lines[1:3]))
    store = ResultStore(results).open(resume=True)
    store.close()
    assert len(store.rows) == 4 and any("repeated" in n for n in store.notes)


@pytest.mark.parametrize("content", [b"", b"map,robots,ws"])
def test_empty_or_partial_header_starts_again(tmp_path, content):
    path = tmp_path / "results.csv"
    path.write_bytes(content)
    store = ResultStore(path).open(resume=True)
    store.close()
    assert store.rows == [] and path.read_text().strip().split(",") == list(COLUMNS)


SMALL = """\
#######
#.....#
#.#.#.#
#..1..#
#######
"""


def test_resume_refuses_runs_made_on_a_map_since_edited(tmp_path, capsys):
    """Runs on the old file and the new one would be averaged into one cell."""
    world = tmp_path / "small.txt"
    world.write_text(SMALL)
    args = ["experiment", "sweep", "--maps", world, "--robots", "2", "--no-plots", "--quiet",
            "--out", tmp_path / "out"]  # fmt: skip
    assert cli(*args, "--runs", "2") == 0
    before = (tmp_path / "out" / "results.csv").read_bytes()
    for edited in (
        SMALL.replace("#.#.#.#", "#.###.#"),  # one free cell fewer
        SMALL.replace("#.#.#.#", "#..##.#"),  # a wall moved: as many free cells
    ):
        world.write_text(edited)
        capsys.readouterr()
        assert cli(*args, "--runs", "4", "--resume") == 2
        err = capsys.readouterr().err
        assert "made on another version of that map (its cells differ)" in err
        assert err.count("\n") == 1
        assert (tmp_path / "out" / "results.csv").read_bytes() == before  # nothing added
    assert cli(*args, "--runs", "4", "--overwrite") == 0


def test_resume_of_an_older_folder_compares_the_free_cells(tmp_path, capsys):
    """A folder from before the maps' digests were recorded: the rows' free cells."""
    import json

    world = tmp_path / "small.txt"
    world.write_text(SMALL)
    out = tmp_path / "out"
    args = ["experiment", "sweep", "--maps", world, "--robots", "2", "--no-plots", "--quiet",
            "--out", out]  # fmt: skip
    assert cli(*args, "--runs", "2") == 0
    meta = json.loads((out / "experiment.json").read_text())
    del meta["map_digests"]
    (out / "experiment.json").write_text(json.dumps(meta))
    world.write_text(SMALL.replace("#.#.#.#", "#.###.#"))
    capsys.readouterr()
    assert cli(*args, "--runs", "4", "--resume") == 2
    assert "(13 free cells then, 12 now)" in capsys.readouterr().err


@pytest.mark.parametrize("first, then", [([], ["--keep-markers"]), (["--keep-markers"], [])])
def test_resume_refuses_a_change_of_start_markers(tmp_path, capsys, first, then):
    world = tmp_path / "small.txt"
    world.write_text(SMALL)
    args = ["experiment", "sweep", "--maps", world, "--robots", "1", "--no-plots", "--quiet",
            "--out", tmp_path / "out"]  # fmt: skip
    assert cli(*args, "--runs", "2", *first) == 0
    capsys.readouterr()
    assert cli(*args, "--runs", "3", "--resume", *then) == 2
    err = capsys.readouterr().err
    assert "--keep-markers (see experiment.json)" in err
    assert cli(*args, "--runs", "3", "--resume", *first) == 0  # the same options: resumed
