"""``report.md``: our numbers in the thesis's table layout, its numbers beside them.

A table runs maps down and the experiment's parameter (robots, AP, WS, ...)
across, one table per combination of the other swept parameters. The thesis's
value of a cell is shown in brackets only where that cell is the thesis's
experiment: every other parameter at ``SimConfig``'s default (the thesis's
behaviour) and, for Table 5.1, WS 5 and AP 80; for Table 5.2, 5 robots, WS 5.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

from .. import __version__
from ..files import replace_file
from ..wording import counted
from .grid import CELL_PARAMS, DEFAULT, fmt_value
from .thesis import TABLE_5_1, TABLE_5_2_STEPS, TABLE_5_2_TIME, lookup


def _num(value: float, digits: int = 1) -> str:
    return (
        "–"
        if value is None or (isinstance(value, float) and math.isnan(value))
        else (f"{value:.{digits}f}")
    )


def _half(item: dict, prefix: str) -> float:
    return (item[f"{prefix}_ci_high"] - item[f"{prefix}_ci_low"]) / 2


def steps_text(item: dict) -> str:
    """``57.3 ± 2.1`` (mean and 95 % CI half-width); ``*`` if some runs hit the cap."""
    text = f"{_num(item['steps_mean'])} ± {_num(_half(item, 'steps'))}"
    return text + ("*" if item["steps_n"] < item["runs"] else "")


def time_text(item: dict) -> str:
    return f"{_num(item['elapsed_s_mean'] * 1000)} ms"


def _groups(summary: Sequence[dict], x: str, swept: Sequence[str]):
    """Summary items grouped by the swept parameters other than map and ``x``."""
    others = [p for p in swept if p not in ("map", x)]
    groups: dict[tuple, list[dict]] = {}
    for item in summary:
        groups.setdefault(tuple(item[p] for p in others), []).append(item)
    return others, groups


def is_thesis_setting(item: dict, x: str) -> bool:
    """Every parameter but the map and ``x`` at its default (the thesis's behaviour)."""
    return all(item[p] == getattr(DEFAULT, p) for p in CELL_PARAMS if p != x)


def pivot(
    summary: Sequence[dict],
    x: str,
    swept: Sequence[str],
    text,
    thesis: dict | None = None,
    thesis_text=lambda v: f"{v:g}",
) -> list[str]:
    """Markdown tables: maps x values of ``x``; ``(thesis)`` beside ours where it applies."""
    lines: list[str] = []
    others, groups = _groups(summary, x, swept)
    for key, items in groups.items():
        if others:
            lines.append(f"*{', '.join(f'{p} {fmt_value(v)}' for p, v in zip(others, key))}*")
            lines.append("")
        xs = list(dict.fromkeys(item[x] for item in items))
        maps = list(dict.fromkeys(item["map"] for item in items))
        cells = {(item["map"], item[x]): item for item in items}
        lines.append("| Map | " + " | ".join(f"{x} {fmt_value(v)}" for v in xs) + " |")
        lines.append("|---|" + "---:|" * len(xs))
        for map_ in maps:
            row = [f"| {map_} "]
            for v in xs:
                item = cells.get((map_, v))
                if item is None:
                    row.append("| ")
                    continue
                cell = text(item)
                if thesis is not None and is_thesis_setting(item, x):
                    ref = lookup(thesis, map_, v)
                    if ref is not None:
                        cell += f" ({thesis_text(ref)})"
                row.append(f"| {cell} ")
            lines.append("".join(row) + "|")
        lines.append("")
    return lines


def detail_table(summary: Sequence[dict], swept: Sequence[str]) -> list[str]:
    """Every cell with the other measures: success, first merge, wrong merges, accuracy."""
    cols = list(swept) or ["map"]
    head = cols + ["runs", "explored", "all merged", "steps (mean ± CI)", "sd", "median",
                   "lower bound", "first merge", "wrong-merge runs", "wrong merges/run",
                   "map accuracy", "time/run"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for item in summary:
        first = (
            f"{_num(item['first_merge_step_mean'])} (n {item['first_merge_n']})"
            if item["first_merge_n"]
            else "–"
        )
        values = [fmt_value(item[c]) for c in cols] + [
            str(item["runs"]),
            _pct(item["explored_rate"]),
            _pct(item["all_merged_rate"]),
            steps_text(item),
            _num(item["steps_sd"]),
            _num(item["steps_median"]),
            _num(item["lower_bound"], 0),
            first,
            _pct(item["wrong_merge_rate"]),
            _num(item["wrong_merges_mean"], 2),
            _num(item["map_accuracy_mean"], 3),
            time_text(item),
        ]
        lines.append("| " + " | ".join(values) + " |")
    return lines + [""]


def trust_table(summary: Sequence[dict], swept: Sequence[str]) -> list[str]:
    """Every cell's trust measures (issue 12): what a user picks AP (and the guard) by."""
    cols = list(swept) or ["map"]
    head = cols + ["steps (mean ± CI)", "wrong-merge runs", "wrong final map", "stalled",
                   "capped", "merge precision", "undone merges/run"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for item in summary:
        precision = item["merge_precision"]
        values = [fmt_value(item[c]) for c in cols] + [
            steps_text(item),
            _pct(item["wrong_merge_rate"]),
            _pct(item["wrong_final_rate"]),
            _pct(item["stalled_rate"]),
            _pct(item["capped_rate"]),
            "–" if math.isnan(precision) else f"{precision:.3f}",
            _num(item["undone_merges_mean"], 2),
        ]
        lines.append("| " + " | ".join(values) + " |")
    return lines + [""]


def _pct(rate: float) -> str:
    return "–" if math.isnan(rate) else f"{rate * 100:.0f} %"


def render(exp, summary: Sequence[dict], pictures: Sequence[Path]) -> str:
    grid, x = exp.grid, exp.x
    swept = grid.swept()
    fixed = grid.fixed_values()
    lines = [
        f"# Experiment `{exp.kind}`",
        "",
        f"cslam-game {__version__}; {counted(grid.runs, 'run')} per cell "
        f"(seeds 0-{grid.runs - 1}), {counted(len(summary), 'cell')}. "
        f"Maps: {', '.join(grid.maps)}.",
        "Fixed: "
        + ", ".join(f"{k} {'default' if v is None else fmt_value(v)}" for k, v in fixed.items())
        + ".",
        "",
    ]
    if exp.command:
        lines += ["```", exp.command, "```", ""]
    lines += [
        "Cells read *mean ± half-width of the 95 % confidence interval* (Student's t) "
        "over the runs that explored the map; `*` marks a cell where some runs stalled or "
        "hit the safety cap (see `explored` below and the trust table). The thesis's "
        "number, where the cell is its experiment, is in brackets. Our maps are not the "
        "thesis's maps (only their size is known), so compare trends and magnitudes, not "
        "single cells.",
        "",
    ]
    if x == "robots":
        lines += ["## Table 5.1: steps to explore, maps x robots", ""]
        lines += pivot(summary, x, swept, steps_text, TABLE_5_1)
    elif x == "ap":
        lines += ["## Table 5.2 (a): steps to explore, maps x AP", ""]
        lines += pivot(summary, x, swept, steps_text, TABLE_5_2_STEPS)
        lines += [
            "## Table 5.2 (b): compute time per run, maps x AP",
            "",
            "Ours in milliseconds per run, the thesis's in seconds (its Python "
            "implementation and hardware differ; compare the trend).",
            "",
        ]
        lines += pivot(summary, x, swept, time_text, TABLE_5_2_TIME, lambda v: f"{v:.2f} s")
    elif x is not None:
        lines += [f"## Steps to explore, maps x {x}", ""]
        lines += pivot(summary, x, swept, steps_text)
        lines += [f"## Compute time per run, maps x {x}", ""]
        lines += pivot(summary, x, swept, time_text)
    lines += ["## Every cell", ""]
    lines += detail_table(summary, swept)
    lines += [
        "`explored`: runs ended by the end condition (not the cap); `all merged`: every "
        "robot merged before the end (the thesis's success); `first merge`: mean step of "
        "the first merge over the runs with one (n); `wrong-merge runs`: runs with at "
        "least one wrong merge.",
        "",
    ]
    lines += ["## Trust: wrong merges, wrong final maps, stalled runs, precision", ""]
    lines += trust_table(summary, swept)
    lines += [
        "`wrong-merge runs`: runs with at least one wrong merge (undone or not); `wrong "
        "final map`: runs whose final map has a wrong cell (map accuracy below 1); "
        "`stalled`: runs ended because no map gained knowledge and no robot reached a new "
        "cell for as many steps as the map has free cells; `capped`: runs stopped at the "
        "safety cap; `merge precision`: correct merges / merges over the cell's runs. Steps "
        "are over the explored runs only.",
        "",
    ]
    if pictures:
        lines += ["## Plots", ""]
        lines += [f"![{p.stem}]({p.name})" for p in pictures]
        lines.append("")
    return "\n".join(lines)


def write_report(path: str | os.PathLike[str], exp, summary, pictures) -> None:
    replace_file(path, render(exp, summary, pictures))
