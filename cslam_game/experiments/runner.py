"""One experiment from grid to files: run what is missing, then summary, report and plots.

Files in the output folder:

- ``results.csv``: one row per run (``store``), appended as runs finish;
- ``summary.csv``: statistics per cell (``summary``);
- ``report.md``: tables in the thesis's layout beside its numbers (``report``);
- ``*.png``: plots (``plots``);
- ``experiment.json``: the command, the grid and the version.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import CslamError
from ..files import replace_file
from .executors import check_jobs, default_jobs, make_executor
from .grid import Grid, build_grid, check_cells, load_worlds
from .lock import FolderLock
from .store import ResultStore, key_of, os_problem, run_key
from .summary import summarize, write_summary

ALL_MAPS = ("map1", "map2", "map3", "map4", "map5")

#: per kind: default maps, default values, the parameter its tables and plots run along
KINDS: dict[str, dict] = {
    "robots": {  # Table 5.1, Figures 5.2-5.5
        "maps": ALL_MAPS,
        "values": {"robots": [1, 2, 3, 4, 5], "ws": [5], "ap": [80]},
        "x": "robots",
    },
    "ap": {  # Table 5.2 (a) and (b): the thesis used maps 1, 2 and 5
        "maps": ("map1", "map2", "map5"),
        "values": {
            "robots": [5],
            "ws": [5],
            "ap": [40, 50, 60, 70, 80, 90],
            "merge_guard": [False, True],  # trust with and without the guard (issue 12)
        },  # fmt: skip
        "x": "ap",
    },
    "ws": {  # the thesis found no trend in WS (section 5.2, end)
        "maps": ALL_MAPS,
        "values": {"robots": [5], "ws": [3, 4, 5, 6, 7], "ap": [80]},
        "x": "ws",
    },
    "sweep": {"maps": ALL_MAPS, "values": {}, "x": None},  # any grid; defaults: SimConfig's
}


@dataclass
class Experiment:
    """What to run and where. ``grid`` comes from ``grid_for``."""

    kind: str
    grid: Grid
    out: Path
    executor: str = "process"
    jobs: int = field(default_factory=default_jobs)
    scheduler: str | None = None
    resume: bool = False
    overwrite: bool = False
    plots: bool = True
    keep_markers: bool = False
    command: str = ""
    executor_options: dict = field(default_factory=dict)

    @property
    def x(self) -> str | None:
        """The parameter the tables and plots run along."""
        x = KINDS[self.kind]["x"]
        if x is None:  # sweep: the first swept parameter besides the map
            swept = [p for p in self.grid.swept() if p != "map"]
            x = swept[0] if swept else None
        return x


@dataclass
class Outcome:
    summary: list[dict]
    ran: int  #: runs done now
    kept: int  #: runs of this grid already in results.csv
    notes: list[str]
    files: list[Path]
    seconds: float


def grid_for(kind: str, maps=None, values: dict | None = None, runs: int = 30) -> Grid:
    """The grid of ``kind`` with the user's values over its defaults."""
    if kind not in KINDS:
        raise ValueError(kind)
    merged = {**KINDS[kind]["values"], **{k: v for k, v in (values or {}).items() if v}}
    return build_grid(maps or KINDS[kind]["maps"], merged, runs)


def run_experiment(
    exp: Experiment,
    on_start: Callable[[int, int], None] | None = None,
    on_row: Callable[[dict], None] | None = None,
) -> Outcome:
    """Run the missing runs of ``exp`` (all unless resuming), then write the outputs.

    ``on_start(todo, done)`` is called once the work is known, ``on_row(row)``
    after each run is written (a progress bar hangs there).
    """
    t0 = time.perf_counter()
    check_jobs(exp.jobs)
    worlds = load_worlds(exp.grid.maps, exp.keep_markers)
    cells = exp.grid.cells()
    check_cells(cells, worlds)
    out = Path(exp.out)
    make_folder(out)
    try:
        with FolderLock(out, exp.command) as lock:  # one sweep per folder at a time
            if exp.overwrite:  # the old sweep's figures would stand beside the new ones (and
                _drop_figures(out)  # do, should this one be stopped and then resumed)
            todo, kept, rows, notes = _run_missing(exp, cells, worlds, out, on_start, on_row)
            notes[:0] = lock.notes
            summary = summarize(cells, rows)
            files = [out / "results.csv", out / "summary.csv", out / "report.md"]
            write_summary(files[1], summary)
            pictures = []
            if exp.plots:
                from .plots import make_plots

                pictures = make_plots(out, exp, summary, rows)
            from .report import write_report

            write_report(files[2], exp, summary, pictures)
    except OSError as err:  # disk full, permissions: one line, results.csv stays valid
        raise CslamError(
            f"{os_problem(out, err)} (results.csv keeps every finished run: --resume)"
        ) from None
    return Outcome(summary, len(todo), kept, notes, files + pictures, time.perf_counter() - t0)


def _drop_figures(out: Path) -> None:
    from .plots import FIGURES

    for pattern in FIGURES:
        for figure in out.glob(pattern):
            figure.unlink()


def make_folder(out: Path) -> None:
    """Create the output folder, or say in one line why it cannot be one."""
    if out.exists() and not out.is_dir():
        raise CslamError(f"--out {out}: is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise CslamError(f"--out {out}: {(err.strerror or str(err)).lower()}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise CslamError(f"--out {out}: cannot write in that folder (permission denied)")


def _run_missing(exp, cells, worlds, out, on_start, on_row):
    """Open results.csv, run what it lacks, write each row as it comes back."""
    with ResultStore(out / "results.csv").open(exp.resume, exp.overwrite) as store:
        tasks = exp.grid.tasks()
        _refuse_foreign_rows(store, {run_key(cells[i], s) for i, s in tasks})
        _refuse_changed_setting(store, worlds, exp, out / "experiment.json")
        todo = [(i, s) for i, s in tasks if run_key(cells[i], s) not in store.keys]
        kept = len(tasks) - len(todo)
        _write_meta(out / "experiment.json", exp, worlds)
        if not todo and on_start:
            on_start(0, kept)
        if todo:
            jobs = min(exp.jobs, len(todo))  # never more workers than runs
            executor = make_executor(
                exp.executor, cells, worlds, jobs, exp.scheduler, **exp.executor_options
            )
            with executor:  # workers start before the caller's progress thread
                if on_start:
                    on_start(len(todo), kept)
                for row in executor.run(todo):
                    store.append(row)
                    if on_row:
                        on_row(row)
        return todo, kept, store.rows, list(store.notes)


def _refuse_foreign_rows(store: ResultStore, keys: set) -> None:
    """Resuming into a folder that holds only another sweep would mix two grids in one
    CSV: a typo in ``--out``, not an extension (which shares runs with the folder)."""
    if store.rows and not any(key_of(row) in keys for row in store.rows):
        row = store.rows[0]
        example = ", ".join(f"{name} {row[name]}" for name in ("map", "robots", "ws", "ap", "seed"))
        raise CslamError(
            f"{store.path}: none of its {len(store.rows)} runs is in this sweep "
            f"(e.g. {example}); --resume finishes or extends the sweep a folder holds: "
            "give its options again (see experiment.json there), or use another --out"
        )


def _refuse_changed_setting(store: ResultStore, worlds, exp: Experiment, meta: Path) -> None:
    """Resuming must not average runs that are not comparable into one cell: runs made on
    a map file since edited, or with start markers kept where the new runs ignore them
    (or the other way round). ``meta``: the folder's ``experiment.json`` as the earlier
    sweep left it."""
    if not store.rows:
        return
    try:
        before = json.loads(meta.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        before = {}
    before = before if isinstance(before, dict) else {}
    said = before.get("keep_markers")
    if isinstance(said, bool) and said != exp.keep_markers:
        raise CslamError(
            f"{store.path}: its runs were made {'with' if said else 'without'} "
            f"--keep-markers (see {meta.name}): give the same options to resume, "
            "or use another --out"
        )
    _refuse_changed_maps(store, worlds, before.get("map_digests") or {})


def _refuse_changed_maps(store: ResultStore, worlds, digests: dict) -> None:
    """By the maps' digests the earlier sweep recorded, else (older folders) by each
    row's count of free cells."""
    for spec, world in worlds.items():
        if digests.get(spec) not in (None, map_digest(world)):
            raise _changed(store, spec, "its cells differ")
    for row in store.rows:
        world = worlds.get(row["map"])
        if world is not None and row["free_cells"] != str(world.free_cells):
            raise _changed(store, row["map"], f"{row['free_cells']} free cells then, "
                           f"{world.free_cells} now")  # fmt: skip


def _changed(store: ResultStore, spec: str, how: str) -> CslamError:
    return CslamError(
        f"{store.path}: its runs on {spec} were made on another version of that map "
        f"({how}): finish the sweep into another --out, or start over with --overwrite"
    )


def map_digest(world) -> str:
    """A map's cells (and start markers) as a short hash, recorded with a sweep."""
    digest = hashlib.sha256(repr((world.free.shape, sorted(world.markers.items()))).encode())
    digest.update(np.packbits(world.free).tobytes())
    return digest.hexdigest()[:16]


def _write_meta(path: Path, exp: Experiment, worlds) -> None:
    meta = {
        "kind": exp.kind,
        "command": exp.command,
        "version": __version__,
        "maps": list(exp.grid.maps),
        "values": {name: list(vals) for name, vals in exp.grid.values},
        "runs": exp.grid.runs,
        "seeds": f"0..{exp.grid.runs - 1}",
        "executor": exp.executor,
        "jobs": exp.jobs,
        "keep_markers": exp.keep_markers,
        "map_digests": {spec: map_digest(world) for spec, world in worlds.items()},
    }
    replace_file(path, (json.dumps(meta, indent=2) + "\n").encode("utf-8"))  # whole or old
