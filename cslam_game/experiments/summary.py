"""Per-cell statistics: mean, standard deviation and 95 % confidence interval.

The interval is Student's t: mean +- t(0.975, n - 1) * sd / sqrt(n), with t
from a table (no scipy). Runs are taken in seed order, so the numbers do not
depend on the order rows arrived in.

Which runs count (decisions SPEC leaves open):

- ``steps``: runs that explored the map (the end condition, not the safety
  cap). A capped run would put the cap, thousands of steps, into a mean of
  tens; how many runs were capped is ``explored_rate``.
- ``first_merge_step``: runs with at least one merge (a run with one robot, or
  one that finished before any merge, has none); ``first_merge_n`` says how many.
- ``wrong_merge_rate``: the share of runs with at least one wrong merge;
  ``wrong_merges_mean`` is the mean count per run.
- times (``elapsed_s``, ``match_s``): every run.
- trust (issue 12): ``stalled_rate`` (runs ended as stalled) apart from
  ``capped_rate`` (runs stopped at the safety cap); ``wrong_final_rate``, the share
  of runs whose final map is wrong (``map_accuracy`` below 1);
  ``merge_precision``, correct merges / merges over all the cell's runs (undone
  merges included: they were made), empty when no run merged;
  ``undone_merges_mean`` per run.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Iterable, Sequence

from ..files import replace_file
from .grid import CELL_PARAMS, Cell
from .store import cell_key, cell_key_of, csv_value

#: t(0.975, df) for a two-sided 95 % interval
_T975 = {
    1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
    9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131,
    16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093, 20: 2.086, 21: 2.080, 22: 2.074,
    23: 2.069, 24: 2.064, 25: 2.060, 26: 2.056, 27: 2.052, 28: 2.048, 29: 2.045,
    30: 2.042, 40: 2.021, 50: 2.009, 60: 2.000, 80: 1.990, 100: 1.984, 120: 1.980,
}  # fmt: skip
_Z975 = 1.959964


def t_critical(df: int) -> float:
    """t(0.975, df); between table entries linear in 1/df, beyond 120 towards 1.96."""
    if df < 1:
        return math.nan
    if df in _T975:
        return _T975[df]
    known = sorted(_T975)
    upper = next((k for k in known if k > df), None)
    lower = max(k for k in known if k < df)
    t_lo, inv_lo = _T975[lower], 1 / lower
    t_hi, inv_hi = (_T975[upper], 1 / upper) if upper else (_Z975, 0.0)
    share = (inv_lo - 1 / df) / (inv_lo - inv_hi)
    return t_lo + share * (t_hi - t_lo)


def describe(values: Sequence[float]) -> dict[str, float]:
    """n, mean, sd (n - 1), and the 95 % interval; NaN where n is too small."""
    n = len(values)
    nan = math.nan
    if n == 0:
        return {"n": 0, "mean": nan, "sd": nan, "ci_low": nan, "ci_high": nan}
    mean = math.fsum(values) / n
    if n == 1:
        return {"n": 1, "mean": mean, "sd": nan, "ci_low": nan, "ci_high": nan}
    sd = math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1))
    half = t_critical(n - 1) * sd / math.sqrt(n)
    return {"n": n, "mean": mean, "sd": sd, "ci_low": mean - half, "ci_high": mean + half}


def _median(values: Sequence[float]) -> float:
    s = sorted(values)
    if not s:
        return math.nan
    mid = len(s) // 2
    return float(s[mid]) if len(s) % 2 else (s[mid - 1] + s[mid]) / 2


#: the statistics columns of summary.csv, after the cell's parameters
STAT_COLUMNS = (
    "runs", "explored_rate", "all_merged_rate",
    "steps_n", "steps_mean", "steps_sd", "steps_ci_low", "steps_ci_high",
    "steps_median", "steps_min", "steps_max", "lower_bound",
    "elapsed_s_mean", "elapsed_s_sd", "elapsed_s_ci_low", "elapsed_s_ci_high", "match_s_mean",
    "wrong_merge_rate", "wrong_merges_mean", "merges_mean",
    "first_merge_n", "first_merge_step_mean", "first_merge_step_sd",
    "first_merge_step_ci_low", "first_merge_step_ci_high",
    "map_accuracy_mean", "inconsistencies_mean", "versions",
    "stalled_rate", "capped_rate", "wrong_final_rate", "merge_precision", "undone_merges_mean",
)  # fmt: skip
SUMMARY_COLUMNS = ("map", *CELL_PARAMS, *STAT_COLUMNS)


def _put(out: dict, prefix: str, stats: dict[str, float], keys=("mean", "sd", "ci_low", "ci_high")):
    for key in keys:
        out[f"{prefix}_{key}"] = stats[key]


def summarize_cell(rows: Sequence[dict[str, str]]) -> dict[str, object]:
    """The statistics of one cell's runs (rows as read from results.csv)."""
    rows = sorted(rows, key=lambda r: int(r["seed"]))
    n = len(rows)
    explored = [r for r in rows if r["explored"] == "True"]
    steps = [float(r["steps"]) for r in explored]
    firsts = [float(r["first_merge_step"]) for r in rows if r["first_merge_step"]]
    out: dict[str, object] = {
        "runs": n,
        "explored_rate": len(explored) / n if n else math.nan,
        "all_merged_rate": _rate(r["all_merged"] == "True" for r in rows),
    }
    st = describe(steps)
    out["steps_n"] = st["n"]
    _put(out, "steps", st)
    out["steps_median"] = _median(steps)
    out["steps_min"] = min(steps) if steps else math.nan
    out["steps_max"] = max(steps) if steps else math.nan
    out["lower_bound"] = int(rows[0]["lower_bound"]) if rows else math.nan
    _put(out, "elapsed_s", describe([float(r["elapsed_s"]) for r in rows]))
    out["match_s_mean"] = _mean(float(r["match_s"]) for r in rows)
    out["wrong_merge_rate"] = _rate(int(r["wrong_merges"]) > 0 for r in rows)
    out["wrong_merges_mean"] = _mean(float(r["wrong_merges"]) for r in rows)
    out["merges_mean"] = _mean(float(r["merge_count"]) for r in rows)
    fm = describe(firsts)
    out["first_merge_n"] = fm["n"]
    _put(out, "first_merge_step", fm)
    out["map_accuracy_mean"] = _mean(float(r["map_accuracy"]) for r in rows)
    out["inconsistencies_mean"] = _mean(float(r["inconsistencies"]) for r in rows)
    out["versions"] = " ".join(sorted({r["version"] for r in rows}))
    out.update(trust(rows))
    return out


def trust(rows: Sequence[dict[str, str]]) -> dict[str, float]:
    """How far the cell's runs can be trusted: stalled, capped, wrong final maps, precision."""
    stalled = [r.get("stalled") == "True" for r in rows]
    capped = [r["explored"] != "True" and not s for r, s in zip(rows, stalled)]
    merges = sum(int(r["merge_count"]) for r in rows)
    wrong = sum(int(r["wrong_merges"]) for r in rows)
    return {
        "stalled_rate": _rate(stalled),
        "capped_rate": _rate(capped),
        "wrong_final_rate": _rate(float(r["map_accuracy"]) < 1.0 for r in rows),
        "merge_precision": (merges - wrong) / merges if merges else math.nan,
        "undone_merges_mean": _mean(float(r["undone_merges"] or 0) for r in rows),
    }


def _mean(values: Iterable[float]) -> float:
    vals = list(values)
    return math.fsum(vals) / len(vals) if vals else math.nan


def _rate(flags: Iterable[bool]) -> float:
    return _mean(1.0 if f else 0.0 for f in flags)


def summarize(cells: Sequence[Cell], rows: Iterable[dict[str, str]]) -> list[dict[str, object]]:
    """One summary per cell, in grid order; rows of cells not in ``cells`` are ignored."""
    by_cell: dict[tuple[str, ...], list[dict[str, str]]] = {}
    for row in rows:
        by_cell.setdefault(cell_key_of(row), []).append(row)
    out = []
    for cell in cells:
        stats = summarize_cell(by_cell.get(cell_key(cell), []))
        out.append({"cell": cell, "map": cell.map, **dict(cell.params), **stats})
    return out


def write_summary(path: str | os.PathLike[str], summary: Sequence[dict[str, object]]) -> None:
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(SUMMARY_COLUMNS)
    for item in summary:
        writer.writerow(_cell_text(item[c]) for c in SUMMARY_COLUMNS)
    replace_file(path, text.getvalue())


def _cell_text(value: object) -> str:
    if isinstance(value, float) and math.isnan(value):
        return ""
    return csv_value(value)
