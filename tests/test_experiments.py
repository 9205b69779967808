"""``cslam experiment``: exact rows, summary statistics, report, plots and bad options."""

from __future__ import annotations

import csv
import math
from dataclasses import fields

import pytest

from cslam_game import SimConfig, simulate
from cslam_game.core.mapfile import load_map
from cslam_game.experiments.grid import build_grid
from cslam_game.experiments.runner import Experiment, grid_for, run_experiment
from cslam_game.experiments.store import COLUMNS, TIMING_COLUMNS, csv_value, key_of, read_rows
from cslam_game.experiments.summary import describe, t_critical
from tests.helpers import run_cli as cli

TINY = """\
#######
#.....#
#.#.#.#
#.....#
#.#.#.#
#.....#
#######
"""


@pytest.fixture
def tiny(tmp_path):
    path = tmp_path / "tiny.txt"
    path.write_text(TINY)
    return str(path)


def run_cli(capsys, *argv):
    return cli(capsys, "experiment", *argv)


def expected_keys(map_, robots, aps, runs, ws=5):
    return {
        key_of(
            {
                "map": map_, "robots": str(r), "ws": str(ws), "ap": str(ap), "seed": str(s),
                "starts": "", "strategy": "thesis", "landmarks": "thesis", "max_steps": "",
                **{f.name: csv_value(f.default) for f in fields(SimConfig) if f.name not in (
                    "map", "robots", "ws", "ap", "seed", "starts", "strategy", "landmarks",
                    "max_steps")},
            }
        )
        for r in robots for ap in aps for s in range(runs)
    }  # fmt: skip


def without_timing(rows):
    return sorted(tuple((k, v) for k, v in r.items() if k not in TIMING_COLUMNS) for r in rows)


def test_small_sweep_gives_exactly_the_expected_rows(tmp_path, tiny, capsys):
    out = tmp_path / "out"
    code, stdout, err = run_cli(
        capsys, "sweep", "--maps", tiny, "--robots", 1, 2, "--ap", 70, 90,
        "--runs", 3, "--out", out, "--jobs", 2,
    )  # fmt: skip
    assert code == 0, err
    rows = read_rows(out / "results.csv")
    with open(out / "results.csv", newline="") as f:
        header = next(csv.reader(f))
    # every SimConfig field is a parameter column, in order, then the results and the version
    assert header[: len(fields(SimConfig))] == [f.name for f in fields(SimConfig)]
    assert header == list(COLUMNS) and header[-1] == "version"
    assert len(rows) == 2 * 2 * 3
    keys = [key_of(r) for r in rows]
    assert len(set(keys)) == len(keys)
    assert set(keys) == expected_keys(tiny, [1, 2], [70, 90], 3)
    assert {r["version"] for r in rows} == {__import__("cslam_game").__version__}
    # the summary: one row per cell in grid order (robots outer, AP inner)
    summary = read_rows(out / "summary.csv")
    assert [(s["robots"], s["ap"], s["runs"]) for s in summary] == [
        ("1", "70", "3"), ("1", "90", "3"), ("2", "70", "3"), ("2", "90", "3"),
    ]  # fmt: skip
    report = (out / "report.md").read_text()
    assert "## Table 5.1" in report and "*ap 70*" in report and "## Every cell" in report
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert "steps_vs_robots_tiny_ap_70.png" in pngs and "steps_time_vs_ap.png" in pngs
    assert "wrong_merges_vs_ap.png" in pngs and "first_merge_vs_ap.png" in pngs
    assert all((out / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    assert "experiment sweep" in stdout and "12 runs" in stdout


def test_a_row_is_the_public_api_result(tmp_path, tiny, capsys):
    out = tmp_path / "out"
    assert run_cli(capsys, "sweep", "--maps", tiny, "--robots", 2, "--ap", 60, "--runs", 4,
                   "--out", out, "--no-plots", "--quiet")[0] == 0  # fmt: skip
    world = load_map(tiny)
    for row in read_rows(out / "results.csv"):
        seed = int(row["seed"])
        result = simulate(SimConfig(map=world, robots=2, ap=60, seed=seed))
        assert int(row["steps"]) == result.steps
        assert row["explored"] == str(result.explored)
        assert int(row["merge_count"]) == len(result.merges)
        first = str(result.merges[0].step) if result.merges else ""
        assert row["first_merge_step"] == first
        assert row["start_cells"] == str([list(s) for s in result.starts]).replace(" ", "")


def test_rows_do_not_depend_on_executor_or_jobs(tmp_path, tiny, capsys):
    common = ("sweep", "--maps", tiny, "--robots", 1, 2, 3, "--ap", 60, 80, "--runs", 4,
              "--no-plots", "--quiet")  # fmt: skip
    runs = {}
    for name, extra in {"serial": ("--executor", "serial"), "pool2": ("--jobs", 2),
                        "pool1": ("--jobs", 1)}.items():  # fmt: skip
        out = tmp_path / name
        assert run_cli(capsys, *common, "--out", out, *extra)[0] == 0
        runs[name] = (read_rows(out / "results.csv"), read_rows(out / "summary.csv"))
    base_rows, base_summary = runs["serial"]
    for rows, summary in runs.values():
        assert without_timing(rows) == without_timing(base_rows)
        strip = [{k: v for k, v in s.items() if "elapsed" not in k and "match_s" not in k}
                 for s in summary]  # fmt: skip
        assert strip == [{k: v for k, v in s.items() if "elapsed" not in k and "match_s" not in k}
                         for s in base_summary]  # fmt: skip


def test_markers_are_ignored_unless_kept(tmp_path, capsys):
    path = tmp_path / "marked.txt"
    path.write_text(TINY.replace("#.....#\n#.#", "#1....#\n#.#", 1))
    for flag, name in (((), "free"), (("--keep-markers",), "kept")):
        run_cli(capsys, "sweep", "--maps", path, "--robots", 1, "--runs", 4, "--out",
                tmp_path / name, "--no-plots", "--quiet", *flag)  # fmt: skip
    free = {r["start_cells"] for r in read_rows(tmp_path / "free" / "results.csv")}
    kept = {r["start_cells"] for r in read_rows(tmp_path / "kept" / "results.csv")}
    assert kept == {"[[1,1]]"} and len(free) > 1


def test_resume_extends_a_grid_and_reruns_nothing(tmp_path, tiny, capsys):
    out = tmp_path / "out"
    args = ("sweep", "--maps", tiny, "--runs", 3, "--out", out, "--no-plots", "--quiet")
    assert run_cli(capsys, *args, "--robots", 1)[0] == 0
    before = (out / "results.csv").read_text()
    code, _, err = run_cli(capsys, *args, "--robots", 1)
    assert code == 2 and "--resume" in err and "--overwrite" in err
    assert run_cli(capsys, *args, "--robots", 1, 2, "--resume")[0] == 0
    after = (out / "results.csv").read_text()
    assert after.startswith(before)  # old rows untouched, new ones appended
    assert len(read_rows(out / "results.csv")) == 6
    assert [s["robots"] for s in read_rows(out / "summary.csv")] == ["1", "2"]
    assert run_cli(capsys, *args, "--robots", 2, "--overwrite")[0] == 0
    assert len(read_rows(out / "results.csv")) == 3


def test_report_puts_the_thesis_numbers_beside_ours(tmp_path, capsys):
    out = tmp_path / "t51"
    code, _, err = run_cli(capsys, "robots", "--maps", "map1", "map4", "--robots", 5,
                           "--runs", 2, "--out", out, "--no-plots", "--quiet")  # fmt: skip
    assert code == 0, err
    report = (out / "report.md").read_text()
    assert "## Table 5.1" in report
    line = next(ln for ln in report.splitlines() if ln.startswith("| map1 |"))
    assert "(57.21)" in line  # Table 5.1, map 1, 5 robots
    map4 = next(ln for ln in report.splitlines() if ln.startswith("| map4 |"))
    assert "(" not in map4  # the thesis's Table 5.1 has no Map 4
    # another AP is not the thesis's experiment: no thesis numbers
    out2 = tmp_path / "ap70"
    run_cli(capsys, "robots", "--maps", "map1", "--robots", 5, "--ap", 70, "--runs", 2,
            "--out", out2, "--no-plots", "--quiet")  # fmt: skip
    line = next(ln for ln in (out2 / "report.md").read_text().splitlines()
                if ln.startswith("| map1 |"))  # fmt: skip
    assert "(" not in line
    assert (
        "cslam experiment robots --maps map1 --robots 5 --ws 5 --ap 70"
        in (out2 / "report.md").read_text()
    )


def test_kind_defaults():
    t51 = grid_for("robots")
    assert t51.maps == ("map1", "map2", "map3", "map4", "map5") and t51.runs == 30
    values = dict(t51.values)
    assert values["robots"] == (1, 2, 3, 4, 5) and values["ws"] == (5,) and values["ap"] == (80,)
    t52 = dict(grid_for("ap").values)
    assert grid_for("ap").maps == ("map1", "map2", "map5")
    assert t52["ap"] == (40, 50, 60, 70, 80, 90) and t52["robots"] == (5,)
    assert len(grid_for("robots").tasks()) == 750


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (("robots", "--maps", "nosuchmap"), "--maps nosuchmap: no such map"),
        (("ap", "--ap", 150), "--ap 150"),
        (("ap", "--ap", -1), "--ap -1"),
        (("robots", "--runs", 0), "--runs must be"),
        (("robots", "--runs", -3), "--runs must be"),
        (("robots", "--jobs", 0), "--jobs must be"),
        (("robots", "--robots", 0), "--robots 0"),
        (("ws", "--ws", 1), "--ws 1"),
        (("sweep", "--set", "nosuch=1"), "--set nosuch"),
        (("sweep", "--set", "seed=1"), "--set seed"),
        (("sweep", "--set", "ws"), "expected FIELD=V1,V2"),
        (("sweep", "--robots", 2, "--set", "robots=3"), "robots is already given by --robots"),
        (("sweep", "--set", "ws=3", "--set", "ws=4"), "ws is already given by --set ws"),
        (("sweep", "--scheduler", "tcp://x:1"), "--scheduler needs --executor dask"),
        (("sweep", "--resume", "--overwrite"), "exclude each other"),
    ],
)
def test_bad_options_exit_2_with_a_clear_message(tmp_path, capsys, argv, needle):
    code, out, err = run_cli(capsys, *argv, "--out", tmp_path / "o", "--quiet")
    assert code == 2
    assert needle in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o" / "results.csv").exists()


def test_too_many_robots_for_a_map_exit_2(tmp_path, tiny, capsys):
    code, _, err = run_cli(capsys, "sweep", "--maps", tiny, "--robots", 30, "--out",
                           tmp_path / "o", "--quiet")  # fmt: skip
    assert code == 2 and "30 robots do not fit" in err


def test_argparse_errors_exit_2(tmp_path, capsys):
    assert run_cli(capsys, "robots", "--robots", "two")[0] == 2
    assert run_cli(capsys, "nosuchkind")[0] == 2


def test_api_without_the_cli(tmp_path, tiny):
    exp = Experiment("sweep", build_grid([tiny], {"robots": [1, 2]}, 2), tmp_path / "api",
                     executor="serial", plots=False)  # fmt: skip
    seen = []
    outcome = run_experiment(exp, on_start=lambda todo, done: seen.append((todo, done)))
    assert seen == [(4, 0)] and outcome.ran == 4 and len(outcome.summary) == 2
    exp.resume = True
    again = run_experiment(exp, on_start=lambda todo, done: seen.append((todo, done)))
    assert seen[-1] == (0, 4) and again.ran == 0 and again.kept == 4


def test_confidence_interval():
    d = describe([1.0, 2.0, 3.0])
    assert d["n"] == 3 and d["mean"] == 2.0 and d["sd"] == pytest.approx(1.0)
    half = 4.303 / math.sqrt(3)
    assert (d["ci_low"], d["ci_high"]) == (pytest.approx(2 - half), pytest.approx(2 + half))
    one = describe([5.0])
    assert one["mean"] == 5.0 and math.isnan(one["sd"]) and math.isnan(one["ci_low"])
    assert describe([])["n"] == 0
    assert t_critical(29) == 2.045 and t_critical(45) == pytest.approx(2.014, abs=1e-3)
    assert t_critical(10**6) == pytest.approx(1.96, abs=1e-3)
    ts = [t_critical(df) for df in range(1, 400)]
    assert all(a >= b for a, b in zip(ts, ts[1:]))


def test_set_sweeps_any_field_like_its_own_option(tmp_path, tiny, capsys):
    common = ("sweep", "--maps", tiny, "--runs", 2, "--no-plots", "--quiet")
    assert run_cli(capsys, *common, "--out", tmp_path / "a", "--ws", 3, 4)[0] == 0
    assert run_cli(capsys, *common, "--out", tmp_path / "b", "--set", "ws=3,4")[0] == 0
    a, b = (read_rows(tmp_path / n / "results.csv") for n in "ab")
    assert without_timing(a) == without_timing(b) and {r["ws"] for r in a} == {"3", "4"}
    code, _, err = run_cli(capsys, *common, "--out", tmp_path / "c", "--set", "ws=x")
    assert code == 2 and "--set ws=x" in err


def test_error_bars_stop_at_zero():
    """A 95 % t interval of three runs can reach below 0; steps and times cannot."""
    from matplotlib.figure import Figure

    from cslam_game.experiments import plots

    ax = Figure().add_subplot()
    items = [{"ap": 40, "m_mean": 2.0, "m_ci_low": -3.0, "m_ci_high": 7.0},
             {"ap": 80, "m_mean": 9.0, "m_ci_low": 8.0, "m_ci_high": 10.0}]  # fmt: skip
    plots._plot_mean(ax, items, "ap", "m")
    segments = ax.containers[0].lines[2][0].get_segments()
    assert [(s[0][1], s[1][1]) for s in segments] == [(0.0, 7.0), (8.0, 10.0)]


def test_maps_sharing_a_file_name_get_a_figure_each(tmp_path, capsys):
    other = tmp_path / "other"
    other.mkdir()
    (other / "map1.txt").write_text(TINY)
    out = tmp_path / "out"
    code, _, _ = cli(
        capsys, "experiment", "robots", "--maps", "map1", other / "map1.txt",
        "--robots", "1", "2", "--runs", "2", "--out", out,
    )  # fmt: skip
    assert code == 0
    figures = sorted(p.name for p in out.glob("steps_vs_robots_*.png"))
    assert len(figures) == 2 and "steps_vs_robots_map1.png" in figures
    report = (out / "report.md").read_text()
    assert all(f"({name})" in report for name in figures)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--out", ""], "an empty name"),
        (["--set", "ws=1e1"], "expected a whole number"),
        (["--runs", "100001"], "split it"),
    ],
)
def test_sweep_messages_say_what_to_do(tmp_path, capsys, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)  # (the default --out is results/sweep here)
    code, _, err = cli(capsys, "experiment", "sweep", "--maps", "map1", *argv)
    assert code == 2 and needle in err and err.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_overwrite_drops_the_old_sweeps_figures(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli(capsys, "experiment", "robots", "--maps", "map1", "--robots", "1", "2",
               "--runs", "2", "--out", out)[0] == 0  # fmt: skip
    assert (out / "steps_vs_robots_map1.png").exists()
    mine = out / "notes.png"  # a file of the user's own stays
    mine.write_bytes(b"x")
    assert cli(capsys, "experiment", "sweep", "--maps", "map2", "--ap", "60", "80",
               "--runs", "2", "--out", out, "--overwrite")[0] == 0  # fmt: skip
    figures = sorted(p.name for p in out.glob("*.png"))
    assert "steps_vs_robots_map1.png" not in figures and "notes.png" in figures
    assert all("vs_ap" in name or name == "notes.png" for name in figures), figures


def test_figure_names_stay_short_and_distinct_for_deep_paths():
    from cslam_game.experiments.plots import map_names

    deep = ["/a/" + "d" * 200 + "/map1.txt", "/b/" + "d" * 200 + "/map1.txt", "map1"]
    names = map_names(deep)
    assert len(set(names.values())) == 3 and names["map1"] == "map1"
    assert all(len(f"steps_vs_robots_{n}.png") < 120 for n in names.values())


def test_a_panel_with_nothing_to_show_says_no_data(tmp_path, capsys, monkeypatch):
    """max_steps 0: no run explores, so "steps to explore" has no point at all; the panel
    says so instead of an empty scale around zero."""
    from cslam_game.experiments import plots

    made, real_finish = [], plots._finish

    def finish(fig, axes, path):
        made.extend(axes)
        return real_finish(fig, axes, path)

    monkeypatch.setattr(plots, "_finish", finish)
    code, _, _ = cli(capsys, "experiment", "sweep", "--maps", "map1", "--max-steps", 0, 5,
                     "--runs", 2, "--out", tmp_path / "o", "--quiet")  # fmt: skip
    assert code == 0
    said = {ax.get_title(): [t.get_text() for t in ax.texts] for ax in made}
    assert said["steps vs max_steps"] == ["no data"]
    assert said["compute time vs max_steps"] == []
