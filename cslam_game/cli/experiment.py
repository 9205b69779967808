"""``cslam experiment robots|ap|ws|sweep``: the thesis's Chapter 5 and your own sweeps.

A progress bar with ETA on the terminal (stderr), a summary table at the end
(stdout); ``results.csv``, ``summary.csv``, ``report.md``, plots and
``experiment.json`` in ``--out``. See docs/EXPERIMENTS.md.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from ..core import landmarks, planning
from ..entry import interrupt_within
from ..errors import CslamError
from ..experiments.executors import (
    EXECUTORS,
    check_jobs,
    check_scheduler,
    default_jobs,
    max_jobs,
)
from ..experiments.grid import CELL_PARAMS, DEFAULT, FIXED, OPTION, fmt_value, parse_value
from ..experiments.runner import KINDS, Experiment, grid_for, run_experiment
from ..wording import counted
from .interrupt import Stop
from .options import add_heading_and_comm_options
from .paths import check_out_dir

_KIND_HELP = {
    "robots": "Table 5.1 / Figures 5.2-5.5: steps vs robots (default maps map1-map5, "
    "robots 1-5, WS 5, AP 80)",
    "ap": "Table 5.2 (a) steps and (b) time vs AP (default maps map1 map2 map5, 5 robots, "
    "WS 5, AP 40-90 by 10), and trust vs AP (wrong merges, wrong final maps, stalled runs, "
    "merge precision) with the merge guard off and on",
    "ws": "steps vs window size (default maps map1-map5, 5 robots, WS 3-7, AP 80)",
    "sweep": "any grid: the product of every value given (default: SimConfig's defaults, "
    "maps map1-map5)",
}


def add_parser(sub) -> None:
    p = sub.add_parser(
        "experiment",
        help="run the thesis's experiments (Chapter 5) or any parameter sweep",
        description="Run every cell of a grid (maps x robots x WS x AP x ...) --runs times "
        "(run k uses seed k), in parallel, writing one CSV row per run as it finishes; "
        "then summary.csv, report.md (tables beside the thesis's numbers) and PNG plots. "
        "Kinds: " + "; ".join(f"{k}: {v}" for k, v in _KIND_HELP.items()) + ".",
    )
    p.add_argument("kind", choices=tuple(KINDS), help="which experiment (defaults differ)")
    g = p.add_argument_group("grid (each option takes one or more values)")
    g.add_argument(
        "--maps",
        nargs="+",
        metavar="MAP",
        help="map names in maps/ or paths to map files (default: per kind, see above)",
    )
    g.add_argument("--robots", nargs="+", type=int, metavar="N", help="robot counts")
    g.add_argument("--ws", nargs="+", type=int, metavar="WS", help="window sizes (>= 2)")
    g.add_argument("--ap", nargs="+", type=float, metavar="AP", help="acceptance percentages 0-100")
    g.add_argument(
        "--strategy",
        nargs="+",
        choices=planning.STRATEGIES,
        help=f"exploration strategies (default {planning.STRATEGIES[0]})",
    )
    g.add_argument(
        "--landmarks",
        nargs="+",
        choices=sorted(landmarks.TABLES),
        help="landmark value tables (default thesis)",
    )
    g.add_argument(
        "--max-steps",
        nargs="+",
        type=int,
        metavar="N",
        help="safety cap on steps (default 50 x free cells + 100)",
    )
    g.add_argument(
        "--merge-guard",
        nargs="+",
        type=_on_off,
        metavar="on|off",
        help="merge guard off and/or on (default off): only unambiguous, well-supported "
        "merges, undone when later contradicted",
    )
    add_heading_and_comm_options(g, many=True)
    others = [p for p in CELL_PARAMS if p not in OPTION]
    g.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=V1,V2",
        help="sweep any SimConfig field, values separated by commas; repeatable (fields "
        f"without an option of their own: {', '.join(others) or 'none yet'})",
    )
    g.add_argument(
        "--runs",
        type=int,
        default=30,
        help="runs per cell; run k uses seed k (default 30, as the thesis)",
    )
    g.add_argument(
        "--keep-markers",
        action="store_true",
        help="start robots on the maps' start markers (default: ignore them, so every "
        "run starts on random distinct cells as in the thesis)",
    )
    o = p.add_argument_group("output and execution")
    o.add_argument("--out", type=_folder, help="output folder (default results/KIND)")
    o.add_argument(
        "--resume",
        action="store_true",
        help="keep the rows already in OUT/results.csv and run only the missing ones",
    )
    o.add_argument(
        "--overwrite", action="store_true", help="start OUT/results.csv again from nothing"
    )
    o.add_argument(
        "--jobs",
        type=int,
        default=None,
        help=f"parallel workers, at most 4 per core (default: all cores, here "
        f"{default_jobs()}; at most {max_jobs()})",
    )
    o.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="process",
        help="process pool (default), dask.distributed (needs the [cluster] extra) "
        "or serial in this process",
    )
    o.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="dask scheduler address, e.g. tcp://host:8786 (default with --executor dask: "
        "a LocalCluster of --jobs workers on this machine)",
    )
    o.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    o.add_argument("--quiet", action="store_true", help="no progress bar and no summary table")
    p.set_defaults(func=main)


def _on_off(text: str) -> bool:
    """``--merge-guard on|off`` (true/false, yes/no, 1/0 too, as in ``--set``); argparse
    words any other error as ``invalid _on_off value``."""
    try:
        return bool(parse_value("merge_guard", text))
    except CslamError:
        raise argparse.ArgumentTypeError(f"expected on or off, got {text!r}") from None


def _values(args: argparse.Namespace) -> dict[str, list]:
    values: dict[str, list] = {}
    for name in CELL_PARAMS:
        given = getattr(args, name, None) if name in OPTION else None
        if given:
            values[name] = list(given)
    from_set: set[str] = set()
    for item in args.set:
        field, sep, text = item.partition("=")
        field = field.strip()
        if not sep or not text.strip():
            raise CslamError(f"--set {item}: expected FIELD=V1,V2,...")
        if field in FIXED or field not in CELL_PARAMS:
            raise CslamError(
                f"--set {field}: not a parameter that can be swept; choose from "
                f"{', '.join(p for p in CELL_PARAMS)}"
            )
        if field in values:
            option = f"--set {field}" if field in from_set else f"--{field.replace('_', '-')}"
            raise CslamError(f"--set {field}: {field} is already given by {option}; give it once")
        from_set.add(field)
        values[field] = [parse_value(field, v) for v in text.split(",")]
    return values


def experiment_from_args(args: argparse.Namespace) -> Experiment:
    if args.resume and args.overwrite:
        raise CslamError("--resume and --overwrite exclude each other")
    grid = grid_for(args.kind, args.maps, _values(args), args.runs)
    jobs = default_jobs() if args.jobs is None else check_jobs(args.jobs)
    if args.scheduler is not None:
        if args.executor != "dask":
            raise CslamError("--scheduler needs --executor dask")
        check_scheduler(args.scheduler)  # before the folder is touched
    out = check_out_dir(args.out or Path("results") / args.kind)
    return Experiment(
        kind=args.kind,
        grid=grid,
        out=out,
        executor=args.executor,
        jobs=jobs,
        scheduler=args.scheduler,
        resume=args.resume,
        overwrite=args.overwrite,
        plots=not args.no_plots,
        keep_markers=args.keep_markers,
        command=command_of(args.kind, grid, out, args.keep_markers),
    )


def command_of(kind: str, grid, out: Path, keep_markers: bool) -> str:
    """The command that makes these results, every grid value spelled out (for report.md)."""
    words = ["cslam", "experiment", kind, "--maps", *grid.maps]
    sets = []
    for name, vals in grid.values:
        if name not in ("robots", "ws", "ap") and vals == (getattr(DEFAULT, name),):
            continue
        texts = [fmt_value(v) for v in vals]
        if name in OPTION:
            words += [OPTION[name], *texts]
        else:
            sets.append(f"{name}={','.join(texts)}")
    for item in sets:
        words += ["--set", item]
    words += ["--runs", str(grid.runs), "--out", str(out)]
    if keep_markers:
        words.append("--keep-markers")
    return " ".join(shlex.quote(w) for w in words)


def _folder(text: str) -> Path:
    """``--out``: a folder name (an empty one would silently mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty name; give a folder (e.g. --out .)")
    return Path(text)


def main(args: argparse.Namespace) -> int:
    exp = experiment_from_args(args)
    from rich.console import Console

    err = Console(stderr=True, quiet=args.quiet)
    out = Console(quiet=args.quiet, width=None if sys.stdout.isatty() else 120)
    progress = _Progress(err, exp)
    stop = Stop(at_once=True)  # Ctrl-C or SIGTERM: the pool ends, written rows stay
    try:
        with stop:
            outcome = run_experiment(exp, on_start=progress.start, on_row=progress.advance)
    except (KeyboardInterrupt, SystemError) as caught:
        if interrupt_within(caught) is None:  # a real SystemError
            raise
        progress.stop()
        print(
            f"interrupted: finished runs are in {exp.out / 'results.csv'}; "
            "run the same command with --resume to finish",
            file=sys.stderr,
        )
        return stop.exit_code
    finally:
        progress.stop()
    for note in outcome.notes:  # repairs of results.csv: said even with --quiet
        print(f"cslam experiment: note: {note}", file=sys.stderr)
    out.print(summary_table(exp, outcome.summary))
    done = f"{outcome.ran} runs in {outcome.seconds:.1f} s"
    if outcome.kept:
        done += f" ({outcome.kept} already in results.csv)"
    plots = len(outcome.files) - 3
    if not args.quiet:
        names = ", ".join(f.name for f in outcome.files[:3])
        print(f"{done}; wrote {exp.out}/: {names}" + (f" and {plots} plots" if plots else ""))
    return 0


class _Progress:
    """A rich progress bar with ETA, started once the work is known."""

    def __init__(self, console, exp: Experiment):
        self.console, self.exp = console, exp
        self.bar = self.task = None

    def start(self, todo: int, kept: int) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TaskProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        if kept:
            self.console.print(f"resuming: {kept} runs already done, {todo} to go")
        if not todo:
            return
        self.bar = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TaskProgressColumn(),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=self.console,
            disable=self.console.quiet,
        )
        self.bar.start()
        how = self.exp.executor if self.exp.executor != "process" else f"{self.exp.jobs} jobs"
        self.task = self.bar.add_task(f"{self.exp.kind} ({how})", total=todo)

    def advance(self, row: dict) -> None:
        if self.bar is not None:
            self.bar.advance(self.task)

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


#: column titles of swept parameters whose names are long for a terminal table
_SHORT = {"merge_guard": "guard", "comm_range": "range", "comm_loss": "loss"}


def summary_table(exp: Experiment, summary):
    """The rich table printed at the end: one line per cell."""
    from rich.table import Table

    swept = exp.grid.swept() or ["map"]
    table = Table(
        title=f"experiment {exp.kind}: {counted(exp.grid.runs, 'run')} per cell",
        title_justify="left",
    )
    for name in swept:
        table.add_column(_SHORT.get(name, name))
    for name in ("steps", "± 95% CI", "explored", "all merged", "wrong", "1st merge", "ms/run",
                 "wrong map", "stalled", "precision"):  # fmt: skip
        table.add_column(name, justify="right")
    for item in summary:
        half = (item["steps_ci_high"] - item["steps_ci_low"]) / 2
        precision = item["merge_precision"]
        table.add_row(
            *(fmt_value(item[n]) for n in swept),
            _f(item["steps_mean"]),
            _f(half),
            _pct(item["explored_rate"]),
            _pct(item["all_merged_rate"]),
            _pct(item["wrong_merge_rate"]),
            _f(item["first_merge_step_mean"]),
            _f(item["elapsed_s_mean"] * 1000),
            _pct(item["wrong_final_rate"]),
            _pct(item["stalled_rate"]),
            "–" if precision != precision else f"{precision:.3f}",
        )
    return table


def _f(value: float) -> str:
    return "–" if value != value else f"{value:.1f}"


def _pct(value: float) -> str:
    return "–" if value != value else f"{value * 100:.0f}%"
