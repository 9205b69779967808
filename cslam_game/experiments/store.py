"""``results.csv``: one row per run, appended as each run finishes; resume after a kill.

Columns: every ``SimConfig`` field (the run's parameters, ``seed`` among them),
then every field of the run's JSON result that is not a parameter, a few
derived ones (``merge_count``, ``first_merge_step``, ``refused_merges``,
``guarded_out``, ``undone_merges``, ``stalled``) and
the package ``version``. A run is identified by its parameter columns.

Each row is one physical line (the JSON fields hold no newline; map names with
a line break are refused), written with one unbuffered ``os.write`` as it
arrives, so a killed sweep leaves every finished row and at most one partial
last line; a failed write (a full disk) is cut back to the last whole row.
``--resume`` drops that line (and a last line that does not parse or holds a
parameter value no run could have), removes repeated runs (keeping the first),
empty lines and a byte order mark, says what it did, and runs the rest. A bad
line anywhere else is not what an interruption leaves; it is refused with its
line number rather than silently lost. A file holding only the header (a sweep
that failed to start) holds no run: a new sweep starts it again without a flag.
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
from ..files import replace_file, write_all
from ..wording import counted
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


#: (column, text) -> the problem with that parameter value, or "" (values repeat a lot)
_CHECKED: dict[tuple[str, str], str] = {}


def bad_parameter(row: dict[str, str]) -> str:
    """The first parameter column whose value no run could have (``robots`` = ``x2``),
    as ``column 'text': problem``; "" when every one is a value ``SimConfig`` takes."""
    from .grid import CELL_PARAMS, DEFAULT, parse_value

    for name in CELL_PARAMS:
        text = row[name]
        problem = _CHECKED.get((name, text))
        if problem is None:
            base = DEFAULT.replace(merge_guard=True) if name == "guard_overlap" else DEFAULT
            try:
                value = None if text == "" else parse_value(name, text)
                base.replace(**{name: value})
                problem = ""
            except CslamError as err:
                problem = str(err)
            if len(_CHECKED) < 10_000:
                _CHECKED[(name, text)] = problem
        if problem:
            return f"column {name} {text!r}: {problem}"
    return ""


BOM = "\ufeff".encode()


class ResultStore:
    """The append-only CSV of one experiment folder."""

    def __init__(self, path: str | os.PathLike[str]):
        self.path = Path(path)
        self.rows: list[dict[str, str]] = []  #: every valid row, first copy of each run
        self.keys: set[tuple[str, ...]] = set()
        self.notes: list[str] = []  #: what was repaired, for the user
        self._fd: int | None = None
        self._size = 0  #: bytes of whole lines in the file: what a failed write returns to

    def open(self, resume: bool = False, overwrite: bool = False) -> ResultStore:
        """Start a new file, or with ``resume`` load and repair the existing one."""
        try:
            return self._open(resume, overwrite)
        except OSError as err:
            raise CslamError(os_problem(self.path, err)) from None

    def _open(self, resume: bool, overwrite: bool) -> ResultStore:
        if self.path.is_dir():
            raise CslamError(f"{self.path} is a folder, not a results file: use another --out")
        if self.path.parent.exists() and not self.path.parent.is_dir():
            raise CslamError(f"{self.path.parent} is a file, not a folder: use another --out")
        exists = self.path.exists() and self.path.stat().st_size > 0
        if exists and not (resume or overwrite) and not self._header_only():
            raise CslamError(
                f"{self.path} already exists: add --resume to finish that sweep "
                "or --overwrite to start again"
            )
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if exists and resume:
            self._load()
        else:
            replace_file(self.path, _line(COLUMNS).encode())
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        self._size = os.fstat(self._fd).st_size
        return self

    def _header_only(self) -> bool:
        """The file holds this version's header and nothing else, as a sweep that failed
        to start (or was stopped before its first run ended) leaves it: no run to lose,
        so a new sweep may start it again without --resume or --overwrite."""
        header = _line(COLUMNS).encode()
        with open(self.path, "rb") as f:
            return f.read(len(header) + 1) == header

    def _load(self) -> None:
        data = self.path.read_bytes()
        lines = data.split(b"\n")
        partial = lines.pop()  # after the last newline: b"" unless the last write was cut
        if not lines:  # not even a whole header: start again
            self.notes.append(f"{self.path}: dropped a partial header")
            replace_file(self.path, _line(COLUMNS).encode())
            return
        rewrite = False  # True: what stays is not a prefix of the file (write it anew)
        if lines[0].startswith(BOM):  # an editor's byte order mark: not part of the header
            lines[0] = lines[0][len(BOM) :]
            self.notes.append(f"{self.path}: removed a byte order mark (BOM)")
            rewrite = True
        header = _parse(lines[0].rstrip(b"\r"))
        if header != list(COLUMNS):
            raise CslamError(
                f"{self.path}: its columns differ from this version's ({__version__}); "
                "resume it with the version that wrote it, or use another --out"
            )
        kept = [lines[0]]
        last = max((i for i, ln in enumerate(lines) if ln.strip()), default=0)
        repeated = blank = 0
        for number, line in enumerate(lines[1:], start=2):
            if not line.strip():  # an empty line (an editor's, the end of a file): nothing
                blank += 1
                rewrite = True
                continue
            values = _parse(line)
            problem = f"corrupt row (expected {len(COLUMNS)} fields)"
            if _valid(values):
                row = dict(zip(COLUMNS, values))
                bad = bad_parameter(row)
                problem = f"corrupt row: {bad}" if bad else ""
            if problem:
                if number - 1 == last:  # the last whole line: an interrupted write
                    self.notes.append(f"{self.path}:{number}: dropped a corrupt last line")
                    break
                raise CslamError(
                    f"{self.path}:{number}: {problem}; delete or repair that line, then --resume"
                )
            if key_of(row) in self.keys:
                repeated += 1
                rewrite = True
                continue
            self.keys.add(key_of(row))
            self.rows.append(row)
            kept.append(line)
        if partial:
            self.notes.append(f"{self.path}:{len(lines) + 1}: dropped a partial last line")
        if blank:
            self.notes.append(f"{self.path}: removed {counted(blank, 'empty line')}")
        if repeated:
            self.notes.append(
                f"{self.path}: removed {counted(repeated, 'repeated run')} "
                "(kept the first copy of each)"
            )
        text = b"".join(line + b"\n" for line in kept)
        if rewrite:
            replace_file(self.path, text)
        elif len(text) < len(data):  # only a cut tail to drop: the rest stays as it is
            with open(self.path, "r+b") as f:
                f.truncate(len(text))

    def append(self, row: dict[str, str]) -> None:
        """Write one finished run at once (no buffer), so a kill keeps it. A failed
        write (disk full) is cut back to the last whole row and refused in one line."""
        assert self._fd is not None, "open() first"
        data = _line(row[name] for name in COLUMNS).encode("utf-8")
        try:
            write_all(self._fd, data)
        except OSError as err:
            try:
                os.ftruncate(self._fd, self._size)  # no partial line left behind
            except OSError:
                pass  # --resume drops a partial last line anyway
            raise CslamError(
                f"{os_problem(self.path, err)}; its {len(self.rows)} finished runs are "
                "kept: make room, then run the same command with --resume"
            ) from None
        self._size += len(data)
        self.keys.add(key_of(row))
        self.rows.append(row)

    def close(self) -> None:
        if self._fd is not None:
            fd, self._fd = self._fd, None
            try:
                os.fsync(fd)
            except OSError:
                pass  # what was written is there; fsync failing (a pipe, a full disk) is not
            finally:
                os.close(fd)

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def os_problem(path: Path, err: OSError) -> str:
    """``path: problem`` for an OSError, in words (no errno numbers, no traceback)."""
    where = err.filename if err.filename else path
    return f"{where}: {(err.strerror or str(err)).lower()}"


def read_rows(path: str | os.PathLike[str]) -> list[dict[str, str]]:
    """Every row of a CSV (results.csv, summary.csv; for tests and notebooks) as string
    dicts; of a run repeated in a results.csv, only the first copy. A BOM is skipped."""
    with open(path, encoding="utf-8-sig", newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or not set(PARAMS) <= set(rows[0]):
        return rows
    seen: set[tuple[str | None, ...]] = set()
    unique = []
    for row in rows:
        key = tuple(row.get(name) for name in PARAMS)
        if key not in seen:
            seen.add(key)
            unique.append(row)
    return unique
