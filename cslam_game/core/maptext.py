"""Our map text format (SPEC "Map files"): read and write ``#``/``.``/digit grids.

One grid row per line, ``#`` wall, ``.`` free, a digit ``1``-``9`` a free cell
that is the fixed start of that robot. Lines starting with ``;`` are comments;
trailing whitespace and blank lines before or after the grid are ignored, a
blank line between grid rows is an error. A leading UTF-8 BOM is dropped and
CRLF, LF and CR-only line ends are all line ends. Every error is a
``MapError`` reading ``file:line:col: problem`` with the real 1-based file line
(comments counted) and 1-based column.

Since a digit *is* a free cell, "start marker on a wall" cannot occur here;
``mapcheck`` still refuses it for a ``WorldMap`` built in code.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import CslamError, MapError
from .mapcheck import check_grid, validate_world
from .world import MAX_MAP_SIDE, WorldMap

WALL, FREE = "#", "."
HINT = "(use '#' wall, '.' free, 1-9 start)"
_BAD = re.compile(r"[^#.1-9]")
_DIGIT = re.compile(r"[1-9]")
_LINE_END = re.compile(r"\r\n|\r|\n")


@dataclass
class Grid:
    """A grid as read from a file, before the whole-map checks: cells, markers, file lines."""

    free: np.ndarray
    lines: list[int]
    markers: dict[int, tuple[int, int]] = field(default_factory=dict)


def split_lines(text: str) -> list[str]:
    """The file's lines without BOM; CRLF, LF and a lone CR each end a line."""
    return _LINE_END.split(text.removeprefix("\ufeff"))


def name_of(source: str) -> str:
    """A map's name from its file name (``<string>`` sources are just "map")."""
    return "map" if source.startswith("<") else Path(source).stem


def parse_map(text: str, source: str = "<string>", *, name: str | None = None) -> WorldMap:
    """Parse map text; ``source`` names the file in error messages."""
    grid = read_grid(text, source)
    check_grid(grid.free, grid.markers, source, grid.lines)
    return WorldMap.checked(grid.free, name or name_of(source), grid.markers)


def read_grid(text: str, source: str = "<string>") -> Grid:
    """The grid rows with their characters and widths checked (not yet connectivity)."""
    rows: list[str] = []
    lines: list[int] = []
    blank_at = 0  # first blank line after the grid started
    for number, raw in enumerate(split_lines(text), start=1):
        line = raw.rstrip()
        if line.startswith(";"):
            continue
        if not line:
            blank_at = blank_at or (number if rows else 0)
            continue
        if blank_at:
            raise MapError(source, blank_at, 1, "blank line inside the grid")
        _check_row(line, number, rows, lines, source)
        rows.append(line)
        lines.append(number)
    if not rows:
        raise MapError(source, 1, 1, f"empty map: no grid rows {HINT}")
    codes = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8)  # checked: ASCII
    free = (codes != ord(WALL)).reshape(len(rows), len(rows[0]))
    return Grid(free, lines, _markers(rows, lines, source))


def _check_row(line: str, number: int, rows: list[str], lines: list[int], source: str) -> None:
    bad = _BAD.search(line)
    if bad:
        hint = HINT
        if not rows and line.split()[0] in ("type", "height", "width", "map"):
            hint += "; a Moving AI map? name it *.map"
        raise MapError(source, number, bad.start() + 1, f"unknown character {bad[0]!r} {hint}")
    if len(line) > MAX_MAP_SIDE:
        problem = f"row has {len(line)} cells, more than the {MAX_MAP_SIDE} a side a run reads"
        raise MapError(source, number, MAX_MAP_SIDE + 1, problem)
    if len(rows) == MAX_MAP_SIDE:
        raise MapError(source, number, 1, f"more than {MAX_MAP_SIDE} rows, the most a run reads")
    if rows and len(line) != len(rows[0]):
        width = len(rows[0])
        problem = f"row has {len(line)} cells, expected {width} like line {lines[0]}"
        raise MapError(source, number, min(len(line), width) + 1, problem)


def _markers(rows: list[str], lines: list[int], source: str) -> dict[int, tuple[int, int]]:
    """Digit cells -> {robot: (row, col)}; a robot number may appear once."""
    found: dict[int, tuple[int, int]] = {}
    for r, row in enumerate(rows):
        for digit in _DIGIT.finditer(row):
            c, ch = digit.start(), digit[0]
            robot = int(ch)
            if robot in found:
                fr, fc = found[robot]
                first = f"first at line {lines[fr]}, col {fc + 1}"
                raise MapError(source, lines[r], c + 1, f"duplicate start marker {ch} ({first})")
            found[robot] = (r, c)
    return found


def format_map(world: WorldMap) -> str:
    """The file text of a world (markers as digits); ``parse_map`` reads it back equal."""
    validate_world(world)
    grid = [[FREE if f else WALL for f in row] for row in world.free.tolist()]
    for robot, (r, c) in sorted(world.markers.items()):
        if grid[r][c] != FREE:
            raise CslamError(
                f"robots {grid[r][c]} and {robot} share start cell {(r, c)}; "
                "a map file holds one marker per cell"
            )
        grid[r][c] = str(robot)
    return "".join("".join(row) + "\n" for row in grid)
