"""results.csv under faults: repeated rows, a BOM, blank lines, a bad value, a full disk,
a folder where the file goes; each gives one clear verdict and a file --resume accepts."""

from __future__ import annotations

import csv
import errno
import io
import os
from pathlib import Path

import pytest

from cslam_game import files
from cslam_game.experiments import store as store_module
from cslam_game.experiments.store import (
    COLUMNS,
    TIMING_COLUMNS,
    ResultStore,
    key_of,
    read_rows,
)
from tests import helpers
from tests.helpers import run_cli


def sweep(out, *extra):
    return ["experiment", "sweep", "--maps", "map1", "--robots", "2", "--runs", "4",
            "--out", out, "--no-plots", "--quiet", "--executor", "serial", *extra]  # fmt: skip


@pytest.fixture
def finished(tmp_path, capsys):
    out = tmp_path / "out"
    assert run_cli(capsys, *sweep(out))[0] == 0
    return out


def lines_of(path):
    return path.read_bytes().split(b"\n")


def test_resume_removes_repeated_rows_keeping_the_first_and_says_so(finished, capsys):
    results = finished / "results.csv"
    lines = lines_of(results)  # header, 4 rows, b""
    first_copy = lines[2]
    changed = lines[2].replace(b",True,", b",True, ", 1)  # same run, other bytes: a 2nd copy
    assert changed != first_copy
    results.write_bytes(b"\n".join([*lines[:-1], changed, lines[1], b""]))
    code, _, err = run_cli(capsys, *sweep(finished, "--resume"))
    assert code == 0 and "removed 2 repeated runs (kept the first copy of each)" in err
    after = lines_of(results)
    assert after == lines  # the file is again exactly the sweep's rows, first copies
    assert len(read_rows(results)) == 4


def test_read_rows_never_returns_a_run_twice(finished):
    results = finished / "results.csv"
    lines = lines_of(results)
    results.write_bytes(b"\n".join([*lines[:-1], lines[3], lines[1], lines[3], b""]))
    rows = read_rows(results)
    keys = [key_of(r) for r in rows]
    assert len(rows) == 4 and len(set(keys)) == 4
    assert rows[2]["seed"] == lines[3].decode().split(",")[COLUMNS.index("seed")]  # first kept


def test_a_bom_is_removed_not_read_as_other_columns(finished, capsys):
    results = finished / "results.csv"
    before = results.read_bytes()
    results.write_bytes("\ufeff".encode() + before)
    assert read_rows(results)[0]["map"] == "map1"  # the first column's name is clean
    code, out, err = run_cli(capsys, *sweep(finished, "--resume"))
    assert code == 0 and "removed a byte order mark" in err and "columns differ" not in err
    assert results.read_bytes() == before


@pytest.mark.parametrize("blanks", [b"\n", b"\n\n", b"\n\n\n"])
def test_trailing_blank_lines_are_removed(finished, capsys, blanks):
    results = finished / "results.csv"
    before = results.read_bytes()
    results.write_bytes(before + blanks)
    code, _, err = run_cli(capsys, *sweep(finished, "--resume"))
    n = len(blanks)
    assert code == 0 and f"removed {n} empty line" in err
    assert results.read_bytes() == before


def test_a_blank_line_in_the_middle_is_removed_too(finished, capsys):
    results = finished / "results.csv"
    before = results.read_bytes()
    lines = lines_of(results)
    results.write_bytes(b"\n".join([*lines[:3], b"", *lines[3:]]))
    assert run_cli(capsys, *sweep(finished, "--resume"))[0] == 0
    assert results.read_bytes() == before


@pytest.mark.parametrize(
    "column, bad",
    [("robots", "x2"), ("ws", "1"), ("ap", "150"), ("strategy", "nope"), ("merge_guard", "maybe")],
)
def test_a_bad_parameter_in_a_middle_row_is_refused_with_its_line(finished, capsys, column, bad):
    results = finished / "results.csv"
    lines = lines_of(results)
    values = lines[2].decode().split(",")
    values[COLUMNS.index(column)] = bad
    lines[2] = ",".join(values).encode()
    results.write_bytes(b"\n".join(lines))
    before = results.read_bytes()
    code, _, err = run_cli(capsys, *sweep(finished, "--resume"))
    assert code == 2 and err.count("\n") == 1
    assert f"results.csv:3: corrupt row: column {column} '{bad}'" in err
    assert results.read_bytes() == before  # refused: nothing changed


def test_a_bad_parameter_in_the_last_row_is_an_interrupted_write(finished, capsys):
    results = finished / "results.csv"
    lines = lines_of(results)
    values = lines[-2].decode().split(",")
    values[COLUMNS.index("robots")] = "x2"
    lines[-2] = ",".join(values).encode()
    results.write_bytes(b"\n".join(lines))
    code, _, err = run_cli(capsys, *sweep(finished, "--resume"))
    assert code == 0 and "dropped a corrupt last line" in err
    assert len(read_rows(results)) == 4


def results_disk(room: int) -> helpers.FullDisk:
    """A writer whose disk fills after ``room`` bytes of results.csv (experiment.json is
    not on this disk)."""
    return helpers.FullDisk(room, only="results.csv")


def test_disk_full_is_one_line_and_the_file_resumes_exactly(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    assert run_cli(capsys, *sweep(out))[0] == 0
    whole = (out / "results.csv").read_bytes()
    header_and_two = b"".join(line + b"\n" for line in whole.split(b"\n")[:3])
    (out / "results.csv").unlink()
    # room for the header, two rows and half of the third
    monkeypatch.setattr(files, "_write", results_disk(len(header_and_two) + 40))
    code, outtext, err = run_cli(capsys, *sweep(out))
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "no space left on device" in err and "its 2 finished runs are kept" in err
    cut = (out / "results.csv").read_bytes()
    assert cut.count(b"\n") == 3 and cut.endswith(b"\n")  # the half row cut back
    assert without_timing_bytes(cut) == without_timing_bytes(header_and_two)
    monkeypatch.undo()
    code, _, err = run_cli(capsys, *sweep(out, "--resume"))
    assert code == 0
    assert without_timing(out / "results.csv") == without_timing_bytes(whole)


def without_timing(path):
    return without_timing_bytes(path.read_bytes())


def without_timing_bytes(data):
    rows = csv.DictReader(io.StringIO(data.decode()))
    return sorted(tuple(v for k, v in r.items() if k not in TIMING_COLUMNS) for r in rows)


def test_disk_full_while_writing_the_header_leaves_no_file_behind(tmp_path, monkeypatch):
    monkeypatch.setattr(files, "_write", results_disk(10))
    path = tmp_path / "results.csv"
    with pytest.raises(store_module.CslamError, match="no space left"):
        ResultStore(path).open()
    assert not path.exists() and list(tmp_path.iterdir()) == []


def test_results_csv_that_is_a_folder_is_one_line(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "results.csv").mkdir(parents=True)
    code, _, err = run_cli(capsys, *sweep(out))
    assert code == 2 and err.count("\n") == 1
    assert "results.csv is a folder, not a results file" in err


def test_out_naming_an_existing_file_is_one_line(tmp_path, capsys):
    out = tmp_path / "afile"
    out.write_text("x")
    code, _, err = run_cli(capsys, *sweep(out))
    assert code == 2 and err.count("\n") == 1 and "is a file, not a folder" in err
    assert out.read_text() == "x"


def test_out_with_a_name_too_long_is_one_line(tmp_path, capsys):
    code, _, err = run_cli(capsys, *sweep(tmp_path / ("x" * 300)))
    assert code == 2 and err.count("\n") == 1 and "at most 255" in err


def test_out_in_an_unwritable_place_is_one_line(tmp_path, capsys):
    """A read-only folder (or, for root, who writes anywhere else, /sys)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    place = folder / "out" if not os.access(folder, os.W_OK) else Path("/sys/cslam-out")
    try:
        code, _, err = run_cli(capsys, *sweep(place))
    finally:
        folder.chmod(0o700)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert f"--out {place}: " in err
    assert "permission denied" in err or "operation not permitted" in err


def test_a_map_path_with_a_line_break_is_refused_up_front(tmp_path, capsys):
    odd = tmp_path / "odd\nname.txt"
    odd.write_text((Path(__file__).resolve().parents[1] / "maps" / "map1.txt").read_text())
    code, _, err = run_cli(capsys, "experiment", "sweep", "--maps", odd, "--runs", "1",
                           "--out", tmp_path / "o", "--no-plots", "--quiet")  # fmt: skip
    assert code == 2 and err.count("\n") == 1 and "cannot hold a line break" in err
    assert not (tmp_path / "o").exists()


def test_too_many_runs_are_refused_before_any_work(tmp_path, capsys):
    import time

    t0 = time.perf_counter()
    code, _, err = run_cli(capsys, "experiment", "sweep", "--maps", "map1",
                           "--runs", "100000000", "--out", tmp_path / "o")  # fmt: skip
    assert time.perf_counter() - t0 < 2
    assert code == 2 and err.count("\n") == 1 and "at most 100,000 in one sweep" in err
    code, _, err = run_cli(capsys, "experiment", "sweep", "--maps", "map1", "map2",
                           "--robots", *range(1, 101), "--ws", *range(2, 102),
                           "--runs", "10", "--out", tmp_path / "o")  # fmt: skip
    assert code == 2 and "2 cells x" not in err and "= 200,000 runs" in err


def test_too_many_jobs_are_refused(tmp_path, capsys):
    from cslam_game.experiments.executors import max_jobs

    code, _, err = run_cli(capsys, *sweep(tmp_path / "o", "--jobs", "500"))
    assert code == 2 and err.count("\n") == 1 and f"at most {max_jobs()}" in err
    assert not (tmp_path / "o").exists()


def test_disk_full_after_the_runs_is_one_line_and_results_stay_whole(tmp_path, capsys,
                                                                     monkeypatch):  # fmt: skip
    from cslam_game.experiments import runner

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp_path / "out/summary.csv"))

    monkeypatch.setattr(runner, "write_summary", full)
    out = tmp_path / "out"
    code, _, err = run_cli(capsys, *sweep(out))
    assert code == 2 and err.count("\n") == 1 and "no space left on device" in err
    assert len(read_rows(out / "results.csv")) == 4 and not (out / "experiment.lock").exists()
    monkeypatch.undo()
    code, _, err = run_cli(capsys, *sweep(out, "--resume"))
    assert code == 0 and (out / "summary.csv").exists()


def test_output_file_checks_for_the_game(tmp_path):
    """The helper --screenshot / --record call: one line for each way a path is unusable."""
    from cslam_game.cli.paths import check_out_file
    from cslam_game.errors import CslamError

    assert check_out_file(tmp_path / "new" / "shot.png", "--screenshot").name == "shot.png"
    (tmp_path / "afolder").mkdir()
    (tmp_path / "afile").write_text("x")
    cases = [
        (tmp_path / "afolder", "is a folder, not a file"),
        (tmp_path / "afile" / "shot.png", "is a file, not a folder"),
        (tmp_path / ("y" * 300 + ".png"), "this file system allows at most"),
        (tmp_path / "a\nb.png", "not a usable path"),
    ]
    for path, needle in cases:
        with pytest.raises(CslamError) as info:
            check_out_file(path, "--screenshot")
        assert needle in str(info.value) and str(info.value).startswith("--screenshot ")
        assert "\n" not in str(info.value)


def test_a_process_limit_when_starting_workers_is_one_line(tmp_path, capsys, monkeypatch):
    from cslam_game.experiments import executors

    class NoForks:
        def Pool(self, *args, **kwargs):  # noqa: N802 - multiprocessing's name
            raise BlockingIOError(errno.EAGAIN, os.strerror(errno.EAGAIN))

    monkeypatch.setattr(executors, "_context", NoForks)
    out = tmp_path / "out"
    code, _, err = run_cli(capsys, *sweep(out)[:-2], "--jobs", "2")  # the pool, not serial
    assert code == 2 and err.count("\n") == 1
    assert "cannot start 2 worker processes (resource temporarily unavailable" in err.lower()
    assert not (out / "experiment.lock").exists()
    assert read_rows(out / "results.csv") == []  # the header alone: --resume starts there


def test_a_full_disk_while_repairing_leaves_the_file_as_it_was(finished, capsys, monkeypatch):
    results = finished / "results.csv"
    lines = lines_of(results)
    results.write_bytes(b"\n".join([*lines[:-1], lines[1], b""]))  # a repeat: a rewrite
    before = results.read_bytes()
    monkeypatch.setattr(files, "_write", results_disk(100))
    code, _, err = run_cli(capsys, *sweep(finished, "--resume"))
    assert code == 2 and err.count("\n") == 1 and "no space left on device" in err
    assert results.read_bytes() == before  # old file whole; no temporary left behind
    assert sorted(p.name for p in finished.iterdir()) == sorted(
        ["results.csv", "summary.csv", "report.md", "experiment.json"]
    )
