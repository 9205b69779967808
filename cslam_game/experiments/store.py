"""``results.csv``: one row per run, appended as each run finishes; resume after a kill.

Columns: every ``SimConfig`` field (the run's parameters, ``seed`` among them),
then every field of the run's JSON result that is not a parameter, a few
derived ones (``merge_count``, ``first_merge_step``, ``refused_merges``,
``guarded_out``, ``undone_merges``, ``stalled``) and
the package ``version``. A run is identified by its parameter columns.

Each row is one physical line (the JSON fields hold no newline), written and
flushed as it arrives, so a killed sweep leaves every finished row and at most
one partial last line. ``--resume`` drops that line (and a last line that does
not parse), keeps the first copy of any repeated run, and runs the rest. A bad
line anywhere else is not what an interruption leaves; it is refused with its
line number rather than silently lost.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Iterable
from pathlib import Path

from .. import __version__
from ..core.result import RunResult
from ..errors import CslamError
from .grid import PARAMS, Cell, fmt_value

#: result fields whose name is also a parameter, kept under another name
#: (the others, robots/ws/ap/seed, only repeat the parameter and are left out)
RENAMED = {"map": "map_name", "starts": "start_cells"}
DERIVED = (
    "merge_count", "first_merge_step", "refused_merges", "guarded_out", "undone_merges", "stalled",
)  # fmt: skip
RESULT_COLUMNS: tuple[str, ...] = (
    tuple(
        RENAMED.get(key, key) for key in RunResult.JSON_KEYS if key not in PARAMS or key in RENAMED
    )
    + DERIVED
)
COLUMNS: tuple[str, ...] = PARAMS + RESULT_COLUMNS + ("version",)
TIMING_COLUMNS = ("elapsed_s", "match_s")  #: the only columns that differ between repeats


def csv_value(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float):
        return fmt_value(value) if value.is_integer() else repr(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value, separators=(",", ":"))
    return str(value)


def make_row(cell: Cell, seed: int, result: RunResult) -> dict[str, str]:
    """The CSV row of one finished run (strings, in ``COLUMNS`` order)."""
    row = {}
    for name in PARAMS:
        if name == "map":
            row[name] = cell.map
        elif name == "seed":
            row[name] = str(seed)
        elif name == "starts":  # random by seed: the cells drawn are in start_cells
            row[name] = ""
        else:
            row[name] = csv_value(cell[name])
    data = result.to_dict()
    for key in RunResult.JSON_KEYS:
        if key not in PARAMS or key in RENAMED:
            row[RENAMED.get(key, key)] = csv_value(data[key])
    row["merge_count"] = str(len(result.merges))
    row["first_merge_step"] = str(result.merges[0].step) if result.merges else ""
    row["refused_merges"] = str(result.refused_merges)
    row["guarded_out"] = str(result.guarded_out)
    row["undone_merges"] = str(result.undone_merges)
    row["stalled"] = str(result.stalled)
    row["version"] = __version__
    return row


def key_of(row: dict[str, str]) -> tuple[str, ...]:
    """What identifies a run: its parameters (seed included)."""
    return tuple(row[name] for name in PARAMS)


def cell_key_of(row: dict[str, str]) -> tuple[str, ...]:
    """What identifies a row's cell: its parameters without seed and starts."""
    return tuple(row[name] for name in PARAMS if name not in ("seed", "starts"))


def run_key(cell: Cell, seed: int) -> tuple[str, ...]:
    """``key_of`` of the row that run ``seed`` of ``cell`` makes, before running it."""
    return tuple(
        cell.map if name == "map" else str(seed) if name == "seed" else
        "" if name == "starts" else csv_value(cell[name])
        for name in PARAMS
    )  # fmt: skip


def cell_key(cell: Cell) -> tuple[str, ...]:
    """``cell_key_of`` of the rows ``cell`` makes."""
    return tuple(
        cell.map if name == "map" else csv_value(cell[name])
        for name in PARAMS
        if name not in ("seed", "starts")
    )


def _line(values: Iterable[str]) -> str:
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow(values)
    return out.getvalue()


def _parse(line: bytes) -> list[str] | None:
    try:
        text = line.decode("utf-8")
    except UnicodeDecodeError:
        return None
    try:
        rows = list(csv.reader([text], strict=True))
    except csv.Error:
        return None
    return rows[0] if len(rows) == 1 else None


def _valid(values: list[str] | None) -> bool:
    if values is None or len(values) != len(COLUMNS):
        return False
    row = dict(zip(COLUMNS, values))
    try:
        int(row["seed"]), int(row["steps"]), float(row["elapsed_s"])
    except ValueError:
        return False
    return row["explored"] in ("True", "False") and bool(row["version"])


class ResultStore:
    """The append-only CSV of one experiment folder."""

    def __init__(self, path: str | os.PathLike[str]):
        self.path = Path(path)
        self.rows: list[dict[str, str]] = []  #: every valid row, first copy of each run
        self.keys: set[tuple[str, ...]] = set()
        self.notes: list[str] = []  #: what was repaired, for the user
        self._file = None

    def open(self, resume: bool = False, overwrite: bool = False) -> ResultStore:
        """Start a new file, or with ``resume`` load and repair the existing one."""
        exists = self.path.exists() and self.path.stat().st_size > 0
        if exists and not (resume or overwrite):
            raise CslamError(
                f"{self.path} already exists: add --resume to finish that sweep "
                "or --overwrite to start again"
            )
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if exists and resume:
            self._load()
        else:
            self.path.write_text(_line(COLUMNS), encoding="utf-8", newline="")
        self._file = open(self.path, "a", encoding="utf-8", newline="")
        return self

    def _load(self) -> None:
        data = self.path.read_bytes()
        lines = data.split(b"\n")
        partial = lines.pop()  # after the last newline: b"" unless the last write was cut
        if not lines:  # not even a whole header: start again
            self.notes.append(f"{self.path}: dropped a partial header")
            self.path.write_text(_line(COLUMNS), encoding="utf-8", newline="")
            return
        header = _parse(lines[0])
        if header != list(COLUMNS):
            raise CslamError(
                f"{self.path}: its columns differ from this version's ({__version__}); "
                "resume it with the version that wrote it, or use another --out"
            )
        keep = len(lines[0]) + 1
        repeated = 0
        for number, line in enumerate(lines[1:], start=2):
            values = _parse(line)
            if not _valid(values):
                if number == len(lines):  # the last whole line: an interrupted write
                    self.notes.append(f"{self.path}:{number}: dropped a corrupt last line")
                    break
                raise CslamError(
                    f"{self.path}:{number}: corrupt row (expected {len(COLUMNS)} fields); "
                    "delete or repair that line, then --resume"
                )
            row = dict(zip(COLUMNS, values))
            keep += len(line) + 1
            if key_of(row) in self.keys:
                repeated += 1
                continue
            self.keys.add(key_of(row))
            self.rows.append(row)
        if partial:
            self.notes.append(f"{self.path}:{len(lines) + 1}: dropped a partial last line")
        if repeated:
            self.notes.append(f"{self.path}: {repeated} repeated run(s) ignored")
        if keep < len(data):
            with open(self.path, "r+b") as f:
                f.truncate(keep)

    def append(self, row: dict[str, str]) -> None:
        """Write one finished run and flush it, so a kill keeps it."""
        assert self._file is not None, "open() first"
        self._file.write(_line(row[name] for name in COLUMNS))
        self._file.flush()
        self.keys.add(key_of(row))
        self.rows.append(row)

    def close(self) -> None:
        if self._file is not None:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()
            self._file = None

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_rows(path: str | os.PathLike[str]) -> list[dict[str, str]]:
    """Every row of a results.csv (for tests and notebooks), as string dicts."""
    with open(path, encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))
