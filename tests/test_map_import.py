"""``cslam maps import`` and ``maps generate`` in both formats (SPEC "Moving AI maps")."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
import pytest

from cslam_game.cli import main
from cslam_game.core.mapfile import generate_map, load_map, parse_movingai, resolve_map

SPLIT = (  # three free areas: 5 cells (left), 7 cells (right), 1 cell (bottom)
    "type octile\nheight 6\nwidth 9\nmap\n"
    "@@@@@@@@@\n"
    "@.G.@.S.@\n"
    "@..@@...@\n"
    "@@@@@T.W@\n"
    "@@.@@@@@@\n"
    "@@@@@@@@@\n"
)


def flood_regions(rows: list[str], free_chars: str = ".GS") -> list[set[tuple[int, int]]]:
    """Free areas of hand-read rows by breadth-first flood fill (not the module's own)."""
    free = {(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in free_chars}
    regions, seen = [], set()
    for start in sorted(free):
        if start in seen:
            continue
        region, todo = {start}, deque([start])
        seen.add(start)
        while todo:
            r, c = todo.popleft()
            for nxt in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                if nxt in free and nxt not in seen:
                    seen.add(nxt)
                    region.add(nxt)
                    todo.append(nxt)
        regions.append(region)
    return regions


def cells_of(free: np.ndarray) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in np.argwhere(free)}


def test_import_keeps_the_largest_area_and_says_so(tmp_path, capsys):
    src = tmp_path / "split.map"
    src.write_text(SPLIT)
    out = tmp_path / "kept.txt"
    assert main(["maps", "import", str(src), "--out", str(out)]) == 0
    said = capsys.readouterr().out
    regions = flood_regions(SPLIT.splitlines()[4:])
    largest = max(regions, key=len)
    assert [len(r) for r in regions] == [5, 7, 1]
    assert "kept the largest of 3 free areas: 7 of 13 free cells (6 dropped)" in said
    world = load_map(out)
    assert cells_of(world.free) == largest and world.shape == (6, 9)
    assert out.read_text().startswith("; imported from split.map")


def test_import_of_a_connected_map_round_trips(tmp_path, capsys):
    world = generate_map(31, 300, 5, rooms=2)
    src = tmp_path / "gen.map"
    assert main(["maps", "generate", "--size", "31", "--free", "300", "--seed", "5",
                 "--rooms", "2", "--out", str(src)]) == 0  # fmt: skip
    assert src.read_text().startswith("type octile\nheight 31\nwidth 31\nmap\n")
    out = tmp_path / "gen.txt"
    assert main(["maps", "import", str(src), "--out", str(out)]) == 0
    assert "kept the largest" not in capsys.readouterr().out
    assert np.array_equal(load_map(out).free, world.free)
    back = tmp_path / "back.map"  # and back to Moving AI: same free cells again
    assert main(["maps", "import", str(out), "--out", str(back)]) == 0
    assert np.array_equal(parse_movingai(back.read_text(), "b.map").free, world.free)


def test_import_drops_markers_outside_the_kept_area(tmp_path, capsys):
    src = tmp_path / "two.txt"
    src.write_text("#######\n#1.#..#\n###.2.#\n#######\n")
    out = tmp_path / "one.txt"
    assert main(["maps", "import", str(src), "--out", str(out)]) == 0
    assert "dropped start markers 1 outside it" in capsys.readouterr().out
    assert load_map(out).markers == {2: (2, 4)}


def test_import_refusals(tmp_path, capsys):
    src = tmp_path / "walls.map"
    src.write_text("type octile\nheight 1\nwidth 3\nmap\n@@@\n")
    out = tmp_path / "x.txt"
    assert main(["maps", "import", str(src), "--out", str(out)]) == 2
    assert capsys.readouterr().err.strip().endswith("no free cell: nothing to import")
    out.write_text("keep")
    src.write_text(SPLIT)
    assert main(["maps", "import", str(src), "--out", str(out)]) == 2
    assert "exists; use --force" in capsys.readouterr().err
    assert out.read_text() == "keep"
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 2\nwidth 3\nmap\n@.@\n")
    assert main(["maps", "import", str(bad), "--out", str(tmp_path / "y.txt")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{bad}:6:1: the header's height is 2" in err[0]


@pytest.mark.parametrize("fmt", ["text", "movingai"])
def test_generate_either_format_to_stdout(fmt, capsys):
    argv = ["maps", "generate", "--size", "13", "--free", "50", "--seed", "7", "--format", fmt]
    assert main(argv) == 0
    text = capsys.readouterr().out
    want = generate_map(13, 50, 7).free
    if fmt == "movingai":
        rows = text.splitlines()
        assert rows[:4] == ["type octile", "height 13", "width 13", "map"]
        assert np.array_equal(np.array([[ch == "." for ch in row] for row in rows[4:]]), want)
    else:
        rows = [line for line in text.splitlines() if not line.startswith(";")]
        assert np.array_equal(np.array([[ch == "." for ch in row] for row in rows]), want)


def test_generate_format_must_agree_with_the_suffix(tmp_path, capsys):
    out = tmp_path / "m.txt"
    argv = ["maps", "generate", "--size", "9", "--free", "20", "--format", "movingai"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "names the text format" in capsys.readouterr().err
    assert not Path(out).exists()


def test_import_to_moving_ai_drops_the_start_markers_and_says_so(tmp_path, capsys):
    out = tmp_path / "demo.map"
    assert main(["maps", "import", "markers_demo", "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "dropped start markers 1, 2, 3: a *.map has none" in said and "outside" not in said
    assert load_map(out).free.tolist() == load_map(resolve_map("markers_demo")).free.tolist()
