"""PNG plots with matplotlib's Agg canvas (no pyplot, no window, never ``show()``).

- ``steps_vs_robots_<map>.png``: box plots of the steps per robot count, one
  per map (the thesis's Figures 5.2-5.5), Table 5.1's mean marked where it applies;
- for each swept numeric parameter X (``ap``, ``ws``, ``robots``, ...):
  ``steps_time_vs_X.png`` (steps and compute time, mean and 95 % CI),
  ``wrong_merges_vs_X.png`` (share of runs with a wrong merge, and of stalled runs
  where there are any) and
  ``first_merge_vs_X.png`` (step of the first merge). One line per map (and per
  combination of the other swept parameters); the thesis's Table 5.2 dashed;
- ``trust_vs_ap.png`` (AP swept): steps, merge precision and the shares of runs
  with a wrong final map or stalled against AP, one line per map and guard setting:
  the trade-off a user picks AP from (issue 12).
"""

from __future__ import annotations

import hashlib
import io
import math
import numbers
import re
from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..files import replace_file
from .grid import fmt_value
from .report import is_thesis_setting
from .store import cell_key, cell_key_of
from .thesis import TABLE_5_1, TABLE_5_2_STEPS, TABLE_5_2_TIME, lookup

DPI = 100


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    image = io.BytesIO()
    fig.savefig(image, dpi=DPI, format=path.suffix.lstrip(".") or "png")
    replace_file(path, image.getvalue())  # never half a picture
    return path


def _finish(fig: Figure, axes, path: Path) -> Path:
    """Grid on every axis, the legend on the first, a word on an axis with nothing to
    show (an empty panel with a made-up scale reads as a fault), then lay out and save."""
    for ax in axes:
        ax.grid(alpha=0.3)
        if not _has_data(ax):  # (e.g. steps to explore when no run explored its map)
            ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center",
                    color="0.4")  # fmt: skip
            ax.set_yticks([])
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path)


def _has_data(ax) -> bool:
    """Does any line or error bar on the axis have a finite point?"""
    return any(math.isfinite(float(y)) for line in ax.get_lines() for y in line.get_ydata())


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.]+", "_", text).strip("_")


#: every figure file ``make_plots`` may write (a sweep started over drops the old ones)
FIGURES = (
    "steps_vs_robots_*.png", "steps_time_vs_*.png", "wrong_merges_vs_*.png",
    "first_merge_vs_*.png", "trust_vs_ap.png",
)  # fmt: skip


def map_names(maps: Sequence[str]) -> dict[str, str]:
    """A file-name part per map: its file's stem, or where two maps share one (``map1``
    and ``other/map1.txt``) the whole name as given, so no figure overwrites another."""
    stems: dict[str, list[str]] = {}
    for map_ in dict.fromkeys(str(m) for m in maps):
        stems.setdefault(_slug(Path(map_).stem), []).append(map_)
    names = {}
    for stem, group in stems.items():
        for k, map_ in enumerate(group):
            whole = _short(_slug(map_)) if len(group) > 1 else _short(stem)
            names[map_] = whole if whole not in names.values() else f"{whole}_{k + 1}"
    return names


def _short(name: str, most: int = 80) -> str:
    """A name part short enough for a file name (a deep path's end and a hash of all)."""
    if len(name) <= most:
        return name
    return f"{name[-(most - 9) :]}_{hashlib.sha256(name.encode()).hexdigest()[:8]}"


def _numeric(values: Sequence) -> bool:
    return all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in values)


def make_plots(out: Path, exp, summary: Sequence[dict], rows: Sequence[dict]) -> list[Path]:
    """Every plot the grid supports; returns the files written."""
    swept = exp.grid.swept()
    values = dict(exp.grid.values)
    files: list[Path] = []
    if "robots" in swept:
        files += box_plots(out, summary, rows, swept)
    for x in swept:
        if x != "map" and _numeric(values[x]):
            files += line_plots(out, summary, x, swept)
    if "ap" in swept:
        files.append(trust_plot(out, summary, swept))
    return files


def trust_plot(out: Path, summary, swept) -> Path:
    """Steps, precision and failure shares against AP: what each AP costs and buys."""
    fig = Figure(figsize=(15, 4.2))
    ax_steps, ax_prec, ax_fail = (fig.add_subplot(1, 3, k) for k in (1, 2, 3))
    for label, items in _lines(summary, "ap", swept):
        xs = [i["ap"] for i in items]
        color = _plot_mean(ax_steps, items, "ap", "steps", label=label)
        ax_prec.plot(xs, [i["merge_precision"] for i in items], "o-", color=color, label=label)
        ax_fail.plot(xs, [i["wrong_final_rate"] * 100 for i in items], "o-", color=color,
                     label=f"{label}: wrong final map")  # fmt: skip
        stalled = [i["stalled_rate"] * 100 for i in items]  # hollow: a circle on it shows
        ax_fail.plot(xs, stalled, "s--", color=color, mfc="none", ms=9, label=f"{label}: stalled")
        for ax in (ax_prec, ax_fail):
            ax.set_xticks(sorted(set(xs)), [fmt_value(v) for v in sorted(set(xs))])
    ax_steps.set(xlabel="AP", ylabel="steps to explore (mean, 95 % CI)", title="steps vs AP")
    ax_prec.set(xlabel="AP", ylabel="correct merges / merges", title="merge precision vs AP")
    ax_prec.set_ylim(top=1.02)
    ax_fail.set(xlabel="AP", ylabel="share of runs, %", title="wrong final map (solid), "
                "stalled (dashed)")  # fmt: skip
    ax_fail.set_ylim(bottom=0)
    return _finish(fig, (ax_steps, ax_prec, ax_fail), out / "trust_vs_ap.png")


def _others(swept: Sequence[str], *skip: str) -> list[str]:
    return [p for p in swept if p not in skip]


def box_plots(out: Path, summary, rows, swept) -> list[Path]:
    """Steps vs robots, one figure per map (and per combination of other swept values)."""
    steps: dict[tuple, list[float]] = {}
    for row in rows:
        if row["explored"] == "True":
            steps.setdefault(cell_key_of(row), []).append(float(row["steps"]))
    others = _others(swept, "map", "robots")
    figures: dict[tuple, list[dict]] = {}
    for item in summary:
        figures.setdefault((item["map"], *(item[p] for p in others)), []).append(item)
    files = []
    names = map_names([key[0] for key in figures])
    for key, items in figures.items():
        map_ = key[0]
        extra = ", ".join(f"{p} {fmt_value(v)}" for p, v in zip(others, key[1:]))
        fig = Figure(figsize=(6, 4.2))
        ax = fig.add_subplot()
        data = [steps.get(cell_key(item["cell"]), []) for item in items]
        positions = list(range(1, len(items) + 1))
        ax.boxplot([d or [math.nan] for d in data], positions=positions, widths=0.6)
        ax.set_xticks(positions, [str(item["robots"]) for item in items])
        refs = [
            (pos, lookup(TABLE_5_1, map_, item["robots"]))
            for pos, item in zip(positions, items)
            if is_thesis_setting(item, "robots")
        ]
        refs = [(p, v) for p, v in refs if v is not None]
        if refs:
            ax.plot(*zip(*refs), "rx", markersize=9, label="thesis mean (Table 5.1)")
            ax.legend()
        ax.set_xlabel("number of robots")
        ax.set_ylabel("steps to explore")
        # WS and AP in the title unless swept (then they are in ``extra``)
        fixed = [f"{p.upper()} {fmt_value(items[0][p])}" for p in ("ws", "ap") if p not in others]
        fixed.append(f"{items[0]['runs']} runs")
        title = f"{map_}: steps vs robots ({', '.join(fixed)})"
        ax.set_title(title + (f"\n{extra}" if extra else ""), fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        name = f"steps_vs_robots_{names[map_]}"
        if extra:
            name += "_" + _slug(extra)
        files.append(_save(fig, out / f"{name}.png"))
    return files


def _lines(summary, x, swept):
    """(label, items in x order, thesis-comparable) per line."""
    others = _others(swept, x)
    lines: dict[tuple, list[dict]] = {}
    for item in summary:
        lines.setdefault(tuple(item[p] for p in others), []).append(item)
    out = []
    for key, items in lines.items():
        label = (
            ", ".join(v if p == "map" else f"{p} {fmt_value(v)}" for p, v in zip(others, key))
            or items[0]["map"]
        )
        out.append((label, items))
    return out


def _plot_mean(ax, items, x, prefix, scale=1.0, label=None, color=None):
    xs = [item[x] for item in items]
    mean = [item[f"{prefix}_mean"] * scale for item in items]
    low = [(item[f"{prefix}_mean"] - item[f"{prefix}_ci_low"]) * scale for item in items]
    high = [(item[f"{prefix}_ci_high"] - item[f"{prefix}_mean"]) * scale for item in items]
    # every plotted quantity is >= 0: a t interval of a few runs may reach below, not the data
    low = [0.0 if math.isnan(v) else min(v, m) for v, m in zip(low, mean)]
    high = [0.0 if math.isnan(v) else v for v in high]
    line = ax.errorbar(xs, mean, yerr=[low, high], marker="o", capsize=3, label=label, color=color)
    ax.set_xticks(sorted(set(xs)), [fmt_value(v) for v in sorted(set(xs))])
    return line.lines[0].get_color()


def _thesis_line(ax, table, items, x, color, label):
    if x != "ap":
        return False
    points = [
        (item[x], lookup(table, item["map"], item[x]))
        for item in items
        if is_thesis_setting(item, x)
    ]
    points = [(a, b) for a, b in points if b is not None]
    if points:
        ax.plot(*zip(*points), linestyle="--", marker="x", color=color, alpha=0.7, label=label)
    return bool(points)


def line_plots(out: Path, summary, x, swept) -> list[Path]:
    lines = _lines(summary, x, swept)
    files = []

    fig = Figure(figsize=(11, 4.2))
    ax_steps, ax_time = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    ax_ref = None
    for label, items in lines:
        color = _plot_mean(ax_steps, items, x, "steps", label=label)
        _thesis_line(ax_steps, TABLE_5_2_STEPS, items, x, color, f"{label} thesis")
        _plot_mean(ax_time, items, x, "elapsed_s", 1000, label=label, color=color)
        if x == "ap" and any(is_thesis_setting(i, x) for i in items):
            ax_ref = ax_ref or ax_time.twinx()
            _thesis_line(ax_ref, TABLE_5_2_TIME, items, x, color, f"{label} thesis")
    ax_steps.set(xlabel=x, ylabel="steps to explore (mean, 95 % CI)", title=f"steps vs {x}")
    ax_time.set(xlabel=x, ylabel="compute time per run, ms", title=f"compute time vs {x}")
    if ax_ref is not None and ax_ref.lines:
        ax_ref.set_ylabel("thesis time per run, s (dashed)")
    ax_time.set_ylim(bottom=0)
    files.append(_finish(fig, (ax_steps, ax_time), out / f"steps_time_vs_{x}.png"))

    fig = Figure(figsize=(6, 4.2))
    ax = fig.add_subplot()
    for label, items in lines:
        xs = [i[x] for i in items]
        line = ax.plot(xs, [i["wrong_merge_rate"] * 100 for i in items], "o-", label=label)
        if any(i["stalled_rate"] > 0 for i in items):  # stalled runs, apart from capped ones
            stalled = [i["stalled_rate"] * 100 for i in items]  # hollow: a circle on it shows
            ax.plot(xs, stalled, "s--", color=line[0].get_color(), mfc="none", ms=9,
                    label=f"{label}: stalled")  # fmt: skip
        ax.set_xticks(sorted(set(xs)), [fmt_value(v) for v in sorted(set(xs))])
    ax.set(xlabel=x, ylabel="runs with a wrong merge (solid), stalled (dashed), %",
           title=f"wrong merges vs {x}")  # fmt: skip
    ax.set_ylim(bottom=0)
    files.append(_finish(fig, (ax,), out / f"wrong_merges_vs_{x}.png"))

    fig = Figure(figsize=(6, 4.2))
    ax = fig.add_subplot()
    for label, items in lines:
        _plot_mean(ax, items, x, "first_merge_step", label=label)
    ax.set(xlabel=x, ylabel="step of the first merge (mean, 95 % CI)",
           title=f"first merge vs {x}")  # fmt: skip
    files.append(_finish(fig, (ax,), out / f"first_merge_vs_{x}.png"))
    return files
