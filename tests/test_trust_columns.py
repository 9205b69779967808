"""Trust columns of experiments (issue 12): stalled apart from capped, wrong final maps,
merge precision; ``cslam experiment ap`` with and without the guard."""

import math

from cslam_game import SimConfig, simulate
from cslam_game.experiments.runner import grid_for
from cslam_game.experiments.store import read_rows
from cslam_game.experiments.summary import summarize_cell
from tests.helpers import run_cli


def row(seed, explored=True, stalled=False, merges=2, wrong=0, accuracy=1.0, undone=0):
    """A results.csv row, only what the summary reads."""
    return {
        "seed": str(seed), "explored": str(explored), "stalled": str(stalled),
        "all_merged": "True", "steps": "50", "first_merge_step": "3", "lower_bound": "10",
        "elapsed_s": "0.1", "match_s": "0.05", "wrong_merges": str(wrong),
        "merge_count": str(merges), "map_accuracy": str(accuracy), "inconsistencies": "0",
        "version": "x", "undone_merges": str(undone),
    }  # fmt: skip


def test_trust_statistics_of_hand_made_runs():
    rows = [
        row(0),
        row(1, explored=False, stalled=True, merges=3, wrong=1, accuracy=0.9),
        row(2, explored=False, merges=1, wrong=1, accuracy=0.5),  # capped
        row(3, merges=4, wrong=1, undone=1),  # wrong, undone: the final map is right
    ]
    out = summarize_cell(rows)
    assert out["stalled_rate"] == 0.25 and out["capped_rate"] == 0.25
    assert out["wrong_final_rate"] == 0.5 and out["wrong_merge_rate"] == 0.75
    assert out["merge_precision"] == (10 - 3) / 10 and out["undone_merges_mean"] == 0.25
    assert out["steps_n"] == 2  # means stay over the explored runs
    none = summarize_cell([row(0, merges=0), row(1, merges=0)])
    assert math.isnan(none["merge_precision"])


def test_the_ap_experiment_runs_with_and_without_the_guard_by_default():
    values = dict(grid_for("ap").values)
    assert values["merge_guard"] == (False, True)


def test_experiment_ap_reports_trust_from_known_runs(tmp_path, capsys):
    out = tmp_path / "ap"
    code, stdout, err = run_cli(
        capsys, "experiment", "ap", "--maps", "map1", "--ap", "40", "80", "--runs", "6",
        "--out", out, "--executor", "serial",
    )  # fmt: skip
    assert code == 0, err
    summary = {(s["ap"], s["merge_guard"]): s for s in read_rows(out / "summary.csv")}
    assert set(summary) == {("40", "False"), ("40", "True"), ("80", "False"), ("80", "True")}
    for (ap, guard), item in summary.items():
        results = [
            simulate(SimConfig(map="map1", ap=float(ap), merge_guard=guard == "True", seed=s))
            for s in range(6)
        ]
        stalled = sum(r.stalled for r in results) / 6
        capped = sum(not r.explored and not r.stalled for r in results) / 6
        wrong_final = sum(r.map_accuracy < 1 for r in results) / 6
        merges = sum(len(r.merges) for r in results)
        correct = sum(m.correct for r in results for m in r.merges)
        assert float(item["stalled_rate"]) == stalled
        assert float(item["capped_rate"]) == capped
        assert float(item["wrong_final_rate"]) == wrong_final
        assert math.isclose(float(item["merge_precision"]), correct / merges)
    assert float(summary[("40", "False")]["stalled_rate"]) > 0  # the thesis at AP 40 stalls
    report = (out / "report.md").read_text()
    assert "## Trust" in report and "merge precision" in report
    assert (out / "trust_vs_ap.png").read_bytes()[:4] == b"\x89PNG"
    assert "precision" in stdout and "stalled" in stdout
