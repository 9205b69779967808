"""``--executor dask``: a LocalCluster gives the same rows as the process pool and serial runs."""

from __future__ import annotations

import os
import signal

import pytest

from cslam_game.experiments.grid import build_grid
from cslam_game.experiments.runner import Experiment, run_experiment
from cslam_game.experiments.store import TIMING_COLUMNS, read_rows
from tests.helpers import sweep_in_background

pytest.importorskip("distributed", reason="the [cluster] extra (dask.distributed) is not installed")

TINY = "#######\n#.....#\n#.#.#.#\n#.....#\n#.#.#.#\n#.....#\n#######\n"


def rows_of(out):
    rows = read_rows(out / "results.csv")
    return sorted(tuple((k, v) for k, v in r.items() if k not in TIMING_COLUMNS) for r in rows)


def test_local_cluster_rows_equal_serial_and_pool(tmp_path):
    path = tmp_path / "tiny.txt"
    path.write_text(TINY)
    grid = build_grid([str(path), "map1"], {"robots": [1, 3], "ap": [60, 80]}, 3)
    runs = {
        "serial": {"executor": "serial"},
        "pool": {"executor": "process", "jobs": 2},
        "dask": {"executor": "dask", "jobs": 2, "executor_options": {"processes": False}},
    }
    got = {}
    for name, options in runs.items():
        exp = Experiment("sweep", grid, tmp_path / name, plots=False, **options)
        outcome = run_experiment(exp)
        assert outcome.ran == len(grid.tasks()) == 2 * 2 * 2 * 3
        got[name] = rows_of(tmp_path / name)
    assert got["dask"] == got["serial"] == got["pool"]
    summary = {n: read_rows(tmp_path / n / "summary.csv") for n in runs}
    steps = {n: [s["steps_mean"] + s["steps_ci_low"] for s in summary[n]] for n in runs}
    assert steps["dask"] == steps["serial"] == steps["pool"]


def test_cli_dask_with_worker_processes(tmp_path, capsys):
    """The default LocalCluster (worker processes) through the CLI, same rows as serial."""
    from cslam_game.cli import main

    path = tmp_path / "tiny.txt"
    path.write_text(TINY)
    common = ["experiment", "sweep", "--maps", str(path), "--robots", "1", "2", "--runs", "3",
              "--no-plots", "--quiet"]  # fmt: skip
    assert main([*common, "--out", str(tmp_path / "d"), "--executor", "dask", "--jobs", "2"]) == 0
    assert main([*common, "--out", str(tmp_path / "s"), "--executor", "serial"]) == 0
    assert rows_of(tmp_path / "d") == rows_of(tmp_path / "s")


def test_ctrl_c_stops_a_dask_sweep_without_worker_tracebacks(tmp_path):
    """Ctrl-C reaches the whole process group: the workers ignore it, the sweep stops,
    says what it kept (exit 130), and every written row is whole."""
    out = tmp_path / "out"
    results = out / "results.csv"
    argv = ["experiment", "sweep", "--maps", "maze61", "--robots", "3", "--runs", "40",
            "--out", str(out), "--no-plots", "--quiet", "--executor", "dask",
            "--jobs", "2"]  # fmt: skip
    proc = sweep_in_background(argv, timeout=90)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal sends Ctrl-C: to every process
    _, err = proc.communicate(timeout=60)
    text = err.decode()
    assert proc.returncode == 128 + signal.SIGINT, text
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text
    assert "CancelledError" not in text, text
    assert text.strip().splitlines() == [
        f"interrupted: finished runs are in {results}; run the same command with --resume to finish"
    ]
    rows = read_rows(results)
    assert 2 <= len(rows) < 40 and len({r["seed"] for r in rows}) == len(rows)
