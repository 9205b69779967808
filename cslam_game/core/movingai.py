"""The Moving AI benchmark map format (``*.map``, SPEC "Moving AI maps").

Sturtevant's grid benchmarks (2012) write a header of four lines, ``type
NAME``, ``height H``, ``width W`` (these two in either order) and ``map``, then
H rows of W characters: ``.``, ``G`` and ``S`` are free, ``@``, ``O``, ``T`` and
``W`` are walls. Outside the grid is wall. The header must agree with the rows;
everything else is refused as ``file:line:col: problem``. Trailing whitespace,
CRLF or CR-only line ends, a UTF-8 BOM and blank lines after the grid are
accepted. The format has no start markers.
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import CslamError, MapError
from .mapcheck import check_grid, validate_world
from .maptext import Grid, name_of, split_lines
from .world import MAX_MAP_SIDE, WorldMap

FREE_CHARS, WALL_CHARS = ".GS", "@OTW"
HINT = "(Moving AI: '.', 'G', 'S' free; '@', 'O', 'T', 'W' wall)"
HEADER = "the header is 'type NAME', 'height H', 'width W', 'map'"
_BAD = re.compile(r"[^.GS@OTW]")
_SIDE = re.compile(r"0*[1-9][0-9]{0,6}")  # at most 9,999,999: bounds int() and messages


def parse_movingai(text: str, source: str = "<string>", *, name: str | None = None) -> WorldMap:
    """A Moving AI map as a ``WorldMap`` (one connected free area, as every map)."""
    grid = read_movingai(text, source)
    check_grid(grid.free, {}, source, grid.lines)
    return WorldMap.checked(grid.free, name or name_of(source), {})


def read_movingai(text: str, source: str = "<string>") -> Grid:
    """Header and rows checked against each other; connectivity is left to the caller."""
    raw = split_lines(text)
    lines = [line.rstrip() for line in raw]
    while lines and not lines[-1]:  # blank lines at the end
        lines.pop()
    height, width, start = _header(lines, source)
    rows = lines[start:]
    for i, row in enumerate(rows):
        number = start + i + 1
        if i == height:  # (blank lines after the grid are fine: name the row past them)
            number += next(k for k, later in enumerate(rows[i:]) if later)
            problem = f"more grid rows than the header's height {height}"
            raise MapError(source, number, 1, problem)
        if not row:  # (a row follows: blank lines at the end were dropped)
            raise MapError(source, number, 1, "blank line inside the grid")
        bad = _BAD.search(row)
        if bad:
            raise MapError(source, number, bad.start() + 1, f"unknown character {bad[0]!r} {HINT}")
        if len(row) != width:
            problem = f"row has {len(row)} cells, the header's width is {width}"
            if len(raw[number - 1].rstrip("\r\n")) != len(row):
                problem += " (the spaces at its end are not cells)"
            raise MapError(source, number, min(len(row), width) + 1, problem)
    if len(rows) < height:
        problem = f"the header's height is {height} but the grid has {len(rows)} rows"
        raise MapError(source, start + len(rows) + 1, 1, problem)
    codes = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(height, width)
    free = np.isin(codes, np.frombuffer(FREE_CHARS.encode("ascii"), dtype=np.uint8))
    return Grid(free, list(range(start + 1, start + height + 1)))


def _header(lines: list[str], source: str) -> tuple[int, int, int]:
    """Height, width and the index of the first grid line."""
    first = lines[0].split() if lines else []
    if len(first) != 2 or first[0] != "type":
        if not any(lines):
            raise MapError(source, 1, 1, f"empty map: {HEADER}")
        raise MapError(source, 1, 1, f"expected 'type NAME' on the first line; {HEADER}")
    sides: dict[str, int] = {}
    for index in range(1, len(lines)):
        number, words = index + 1, lines[index].split()
        if words == ["map"]:
            for key in ("height", "width"):
                if key not in sides:
                    raise MapError(source, number, 1, f"no '{key}' line before 'map'; {HEADER}")
            return sides["height"], sides["width"], index + 1
        if len(words) == 2 and words[0] in ("height", "width"):
            key, value = words
            if key in sides:
                raise MapError(source, number, 1, f"a second '{key}' line")
            if not _SIDE.fullmatch(value):
                col = lines[index].index(value) + 1
                problem = f"{key} must be a whole number from 1 to {MAX_MAP_SIDE}, not {value!r}"
                raise MapError(source, number, col, problem)
            sides[key] = int(value)
            if sides[key] > MAX_MAP_SIDE:
                col = lines[index].index(value) + 1
                problem = f"{key} {value} is more than the {MAX_MAP_SIDE} cells a side a run reads"
                raise MapError(source, number, col, problem)
            continue
        if lines[index] and not _BAD.search(lines[index]) and len(sides) == 2:
            raise MapError(source, number, 1, f"grid row before the 'map' line; {HEADER}")
        found = repr(lines[index][:40]) if lines[index] else "a blank line"
        raise MapError(source, number, 1, f"expected a header line, found {found}; {HEADER}")
    raise MapError(source, len(lines) + 1, 1, f"the file ends before the 'map' line; {HEADER}")


def format_movingai(world: WorldMap, kind: str = "octile") -> str:
    """The Moving AI text of a world ('.' free, '@' wall); it has no start markers."""
    validate_world(world)
    if world.markers:
        raise CslamError(
            f"{world.name} has start markers ({len(world.markers)}) and a Moving AI map has "
            "none: write it as *.txt, or remove the markers from the map first"
        )
    h, w = world.shape
    rows = "".join("".join("." if f else "@" for f in row) + "\n" for row in world.free.tolist())
    return f"type {kind}\nheight {h}\nwidth {w}\nmap\n{rows}"
