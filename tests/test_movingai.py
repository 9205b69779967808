"""The Moving AI benchmark format (SPEC "Moving AI maps"): reading, refusals, writing."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_game.core.mapfile import (
    format_movingai,
    generate_map,
    list_maps,
    load_map,
    parse_movingai,
    resolve_map,
    write_map,
)
from cslam_game.core.movingai import read_movingai
from cslam_game.core.world import WorldMap
from cslam_game.errors import CslamError, MapError

# Every symbol once: '.', 'G', 'S' free; '@', 'O', 'T', 'W' wall.
EVERY = "type octile\nheight 4\nwidth 6\nmap\n@OTW@@\n@.GS.@\n@..@.@\n@@@@@@\n"
EVERY_FREE = [  # written out by hand from the rows above
    [0, 0, 0, 0, 0, 0],
    [0, 1, 1, 1, 1, 0],
    [0, 1, 1, 0, 1, 0],
    [0, 0, 0, 0, 0, 0],
]


def refusal(text: str) -> MapError:
    with pytest.raises(MapError) as info:
        parse_movingai(text, "m.map")
    return info.value


def test_every_symbol_reads_as_free_or_wall():
    world = parse_movingai(EVERY, "every.map")
    assert world.free.tolist() == np.array(EVERY_FREE, bool).tolist()
    assert world.name == "every" and world.markers == {}
    assert not world.alleys_only()  # the 2x2 of '.', 'G', '.', '.' is an open area


@pytest.mark.parametrize("ending", ["\r\n", "\r", "\n"], ids=["crlf", "cr-only", "lf"])
def test_line_ends_bom_and_trailing_blanks_are_accepted(ending):
    text = "\ufeff" + EVERY.replace("\n", ending) + ending + "  " + ending
    assert parse_movingai(text, "m.map").free.tolist() == np.array(EVERY_FREE, bool).tolist()


def test_width_and_height_in_either_order():
    swapped = EVERY.replace("height 4\nwidth 6", "width 6\nheight 4")
    assert parse_movingai(swapped, "m.map").shape == (4, 6)


@pytest.mark.parametrize(
    "text, line, col, words",
    [
        ("", 1, 1, "empty map"),
        ("height 4\nwidth 6\nmap\n", 1, 1, "expected 'type NAME'"),
        ("type octile\nheight 4\nwidth 6\n@OTW@@\n@.GS.@\n", 4, 1, "grid row before the 'map'"),
        ("type octile\nheight 4\nwidth 6\n", 4, 1, "ends before the 'map' line"),
        ("type octile\nwidth 6\nmap\n@@\n", 3, 1, "no 'height' line before 'map'"),
        ("type octile\nheight 4\nheight 4\n", 3, 1, "a second 'height' line"),
        ("type octile\nheight x4\nwidth 6\nmap\n", 2, 8, "height must be a whole number"),
        ("type octile\nheight 0\nwidth 6\nmap\n", 2, 8, "height must be a whole number"),
        ("type octile\nheight 4\nwidth 6\nsize 9\nmap\n", 4, 1, "expected a header line"),
        ("type octile\nheight 3\nwidth 6\nmap\n@@@@@@\n@....@\n", 7, 1, "height is 3"),
        ("type octile\nheight 1\nwidth 3\nmap\n@.@\n@.@\n", 6, 1, "more grid rows"),
        ("type octile\nheight 1\nwidth 3\nmap\n@.@\n\n@.@\n", 7, 1, "more grid rows"),
        ("type octile\nheight 1\nwidth 4\nmap\n@.@  \n", 5, 4, "spaces at its end are not"),
        ("type octile\nheight 2\nwidth 3\nmap\n@.@\n\n@.@\n", 6, 1, "blank line inside"),
        ("type octile\nheight 1\nwidth 4\nmap\n@.@\n", 5, 4, "row has 3 cells"),
        ("type octile\nheight 1\nwidth 2\nmap\n@.@\n", 5, 3, "row has 3 cells"),
        ("type octile\nheight 1\nwidth 4\nmap\n@.#@\n", 5, 3, "unknown character '#'"),
        ("type octile\nheight 1\nwidth 4\nmap\n@.g@\n", 5, 3, "unknown character 'g'"),
        ("type octile\nheight 1\nwidth 3\nmap\n@@@\n", 5, 1, "no free cell"),
        ("type octile\nheight 1\nwidth 5\nmap\n@.@.@\n", 5, 4, "not connected"),
        ("type octile\nwidth 9\nheight 2049\nmap\n", 3, 8, "more than the 2048 cells a side"),
        ("type octile\nheight 4\nwidth 5000\nmap\n", 3, 7, "width 5000 is more than the 2048"),
    ],
)
def test_bad_files_name_line_column_and_problem(text, line, col, words):
    err = refusal(text)
    assert (err.line, err.col) == (line, col), str(err)
    assert words in err.problem
    assert str(err).startswith(f"m.map:{line}:{col}: ")


def test_split_map_points_to_import():
    assert "cslam maps import" in refusal("type octile\nheight 1\nwidth 5\nmap\n.@@@.\n").problem


def test_read_keeps_a_split_grid_for_import():
    grid = read_movingai("type octile\nheight 1\nwidth 5\nmap\n.@@..\n", "m.map")
    assert grid.free.tolist() == [[True, False, False, True, True]]
    assert grid.lines == [5]


def test_write_and_load_round_trip(tmp_path):
    world = generate_map(15, 60, 4, rooms=1)
    path = tmp_path / "gen.map"
    write_map(world, path, comment="ignored: Moving AI files have no comments")
    text = path.read_text()
    assert text.startswith("type octile\nheight 15\nwidth 15\nmap\n")
    assert set(text.split("map\n", 1)[1]) <= {".", "@", "\n"}
    back = load_map(path)
    assert np.array_equal(back.free, world.free) and back.name == "gen"


def test_markers_cannot_be_written():
    world = WorldMap(free=np.array([[False, True, True]]), markers={1: (0, 1)})
    with pytest.raises(CslamError, match="start markers .* a Moving AI map has none"):
        format_movingai(world)


def test_our_reader_hints_at_the_moving_ai_format(tmp_path):
    path = tmp_path / "bench.txt"
    path.write_text(EVERY)
    with pytest.raises(MapError, match=r"a Moving AI map\? name it \*\.map"):
        load_map(path)


def test_maps_folder_lists_and_resolves_moving_ai_maps(monkeypatch, tmp_path):
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path))
    (tmp_path / "bench.map").write_text(EVERY)
    (tmp_path / "both.map").write_text(EVERY)
    (tmp_path / "both.txt").write_text("###\n#.#\n###\n")
    assert list_maps() == ["bench", "both", "both.map"]
    assert resolve_map("bench") == tmp_path / "bench.map"
    assert resolve_map("both") == tmp_path / "both.txt"
    assert resolve_map("both.map") == tmp_path / "both.map"
    for name in list_maps():  # every listed name loads (what the game's list offers)
        assert load_map(resolve_map(name)).free.any()


HALLS = """type octile
height 12
width 16
map
@@@@@@@@@@@@@@@@
@......@@@@@@@@@
@......@@.....T@
@......G......T@
@......@@.....T@
@@@.@@@@@@@.@@@@
@@@.@@@@@@@.@@@@
@@@....S.....@@@
@@@@@@@.@@@@.@@@
@@@@@@...@@@.W@@
@@@@@@...@@@..@@
@@@@@@@@@@@@@@@@
"""


def test_a_map_with_open_halls_loads_and_runs(tmp_path):
    """Dragon Age-like open areas: the run explores every cell (its landmark values are
    mostly 9, the crossing, so matching has little to go on; see docs)."""
    from cslam_game import SimConfig, simulate

    path = tmp_path / "halls.map"
    path.write_text(HALLS)
    world = load_map(path)
    assert not world.alleys_only() and world.free_cells == 66  # counted by hand, row by row
    for strategy in ("thesis", "coordinated"):
        config = SimConfig(map=str(path), robots=3, ws=3, ap=80, seed=1, strategy=strategy)
        result = simulate(config)
        assert result.explored == 1.0 and result.map == "halls"


def test_shipped_moving_ai_map_is_listed_and_loads_by_name(monkeypatch):
    monkeypatch.delenv("CSLAM_MAPS_DIR", raising=False)
    assert "rooms3" in list_maps()
    path = resolve_map("rooms3")
    assert path.suffix == ".map" and path.read_text().startswith("type octile\nheight 33\n")
    world = load_map(path)
    assert world.shape == (33, 33) and world.free_cells == 500 and not world.alleys_only()


def test_sides_with_leading_zeros_read_as_their_numbers():
    world = parse_movingai("type octile\nheight 003\nwidth 0004\nmap\n@@@@\n@..@\n@@@@\n", "m.map")
    assert world.free.shape == (3, 4) and world.free_cells == 2
