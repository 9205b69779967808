"""Map files and the generator (SPEC "World", "Map files")."""

from __future__ import annotations

import random
import subprocess
import sys
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cslam_game.core import mapfile
from cslam_game.core.mapcheck import check_grid
from cslam_game.core.mapfile import (
    format_map,
    generate_map,
    list_maps,
    load_map,
    maps_dir,
    open_map,
    parse_map,
    resolve_map,
    validate_world,
    write_map,
)
from cslam_game.core.world import WorldMap
from cslam_game.errors import CslamError, MapError

REPO = Path(__file__).resolve().parents[1]


# --- helpers independent of the module under test ----------------------------


def regions(free: np.ndarray) -> int:
    """Count 4-neighbour regions by flood fill (not the module's own)."""
    seen = np.zeros_like(free)
    count = 0
    for start in zip(*np.nonzero(free)):
        if seen[start]:
            continue
        count += 1
        seen[start] = True
        todo = deque([start])
        while todo:
            r, c = todo.popleft()
            for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                inside = 0 <= nr < free.shape[0] and 0 <= nc < free.shape[1]
                if inside and free[nr, nc] and not seen[nr, nc]:
                    seen[nr, nc] = True
                    todo.append((nr, nc))
    return count


def degrees(free: np.ndarray) -> dict[tuple[int, int], int]:
    h, w = free.shape
    out = {}
    for r, c in zip(*np.nonzero(free)):
        near = [(r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)]
        out[(r, c)] = sum(0 <= a < h and 0 <= b < w and free[a, b] for a, b in near)
    return out


def has_loop(free: np.ndarray) -> bool:
    """A connected graph has a cycle iff edges >= vertices."""
    return sum(degrees(free).values()) // 2 >= int(free.sum())


def has_dead_end(free: np.ndarray) -> bool:
    return 1 in degrees(free).values()


def has_2x2(free: np.ndarray) -> bool:
    h, w = free.shape
    return any(free[r : r + 2, c : c + 2].all() for r in range(h - 1) for c in range(w - 1))


def error_of(text: str, source: str = "m.txt") -> MapError:
    with pytest.raises(MapError) as info:
        parse_map(text, source)
    return info.value


def where(err: MapError) -> tuple[int, int]:
    return err.line, err.col


# --- parsing -----------------------------------------------------------------


def test_parse_simple_map_with_markers_and_comments():
    world = parse_map("; a comment\n#####\n#1.2#\n; inside\n#.###\n#####\n", "x/demo.txt")
    assert world.shape == (4, 5)
    assert world.free_cells == 4
    assert world.markers == {1: (1, 1), 2: (1, 3)}
    assert world.free[1, 1] and world.free[1, 3]  # a digit is a free cell
    assert world.name == "demo"


def test_trailing_whitespace_crlf_bom_and_blank_edges_are_ignored():
    text = "\ufeff\n\n###  \r\n#.#\t\r\n###\r\n\n\n; end\n\n"
    world = parse_map(text)
    assert world.shape == (3, 3) and world.free_cells == 1


def test_error_str_is_file_line_col_problem():
    err = error_of("###\n#x#\n###\n", "maps/bad.txt")
    assert str(err).startswith("maps/bad.txt:2:2: unknown character 'x'")


def test_unknown_character_position_counts_comment_lines():
    err = error_of("; one\n; two\n#####\n#..x#\n#####\n")
    assert where(err) == (4, 4)
    assert "unknown character 'x'" in err.problem and "'#' wall" in err.problem


@pytest.mark.parametrize("ch", [" ", "\t", "0", "o", "é"])
def test_unknown_characters_are_named(ch):
    err = error_of(f"###\n#{ch}#\n###\n")
    assert where(err) == (2, 2)
    assert repr(ch) in err.problem


def test_ragged_short_row():
    err = error_of("#####\n#...#\n; note\n###\n#####\n")
    assert where(err) == (4, 4)
    assert err.problem == "row has 3 cells, expected 5 like line 1"


def test_ragged_long_row_names_first_grid_line():
    err = error_of("; header\n#####\n#....#\n")
    assert where(err) == (3, 6)
    assert err.problem == "row has 6 cells, expected 5 like line 2"


def test_no_free_cell():
    err = error_of("; walls only\n###\n###\n")
    assert where(err) == (2, 1)
    assert "no free cell" in err.problem


def test_disconnected_free_space_names_a_second_region():
    err = error_of("; c\n#######\n#.#.#.#\n#######\n")
    assert where(err) == (3, 4)
    assert "3 separate regions" in err.problem
    assert "line 3, col 2" in err.problem


def test_disconnected_diagonal_is_not_connected():
    err = error_of("####\n#.##\n##.#\n####\n")
    assert where(err) == (3, 3)
    assert "2 separate regions" in err.problem


def test_duplicate_marker_names_the_first():
    err = error_of("#####\n#3..#\n; x\n#..3#\n#####\n")
    assert where(err) == (4, 4)
    assert err.problem == "duplicate start marker 3 (first at line 2, col 2)"


@pytest.mark.parametrize("text", ["", "\n\n", "; only\n; comments\n", "   \n\t\n"])
def test_empty_file(text):
    err = error_of(text)
    assert where(err) == (1, 1)
    assert "empty map" in err.problem


def test_blank_line_inside_grid():
    err = error_of("; c\n###\n#.#\n\n; x\n###\n")
    assert where(err) == (4, 1)
    assert err.problem == "blank line inside the grid"


def test_not_utf8_points_at_the_bad_byte(tmp_path):
    path = tmp_path / "bin.txt"
    path.write_bytes(b"; caf\xc3\xa9\n###\n#.\xff\n###\n")
    with pytest.raises(MapError) as info:
        load_map(path)
    assert (info.value.file, *where(info.value)) == (str(path), 3, 3)
    assert "not UTF-8" in info.value.problem and "0xff" in info.value.problem


def test_not_utf8_column_counts_characters_not_bytes(tmp_path):
    path = tmp_path / "bin.txt"
    path.write_bytes(b"; \xc3\xa9\xc3\xa9\x80\n")
    with pytest.raises(MapError) as info:
        load_map(path)
    assert where(info.value) == (1, 5)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(MapError) as info:
        load_map(tmp_path / "nope.txt")
    assert where(info.value) == (0, 0) and info.value.problem == "no such map file"
    assert str(info.value) == f"{tmp_path / 'nope.txt'}: no such map file"
    with pytest.raises(MapError, match="is a directory"):
        load_map(tmp_path)


def test_map_error_is_a_cslam_error():
    assert issubclass(MapError, CslamError)


# --- validate_world for worlds built in code ---------------------------------


def small_free() -> np.ndarray:
    free = np.zeros((3, 4), dtype=bool)
    free[1, 1:3] = True
    return free


def test_world_built_in_code_with_marker_on_wall_is_refused():
    with pytest.raises(MapError) as info:
        WorldMap(free=small_free(), name="code", markers={2: (0, 3)})
    assert str(info.value) == "code:1:4: start marker 2 on a wall"


def test_grid_check_uses_file_lines():
    with pytest.raises(MapError) as info:
        check_grid(small_free(), {2: (2, 0)}, "f.txt", lines=[5, 7, 9])
    assert where(info.value) == (9, 1)


@pytest.mark.parametrize(
    "markers",
    [{0: (1, 1)}, {10: (1, 1)}, {1: (5, 1)}, {1: (1, -1)}, {1: (1,)}, {1: "a"}, {"1": (1, 1)}],
)
def test_world_built_in_code_with_bad_markers_is_refused(markers):
    with pytest.raises(MapError, match="start marker"):
        WorldMap(free=small_free(), markers=markers)


@pytest.mark.parametrize("free", [np.zeros((0, 3), bool), np.ones(4, bool), np.ones((2, 2), int)])
def test_world_built_in_code_with_bad_arrays_is_refused(free):
    with pytest.raises(MapError, match="2-D bool"):
        WorldMap(free=free)


def test_world_built_in_code_disconnected_or_empty_is_refused():
    free = small_free()
    free[1, 2] = False
    free[1, 3] = True
    with pytest.raises(MapError, match="2 separate regions"):
        WorldMap(free=free)
    with pytest.raises(MapError, match="no free cell"):
        WorldMap(free=np.zeros((2, 2), bool))


def test_validate_world_on_a_world_changed_after_creation():
    world = WorldMap(free=small_free())
    world.free[1, 1:3] = False  # the array is the caller's: a later check still sees it
    with pytest.raises(MapError, match="no free cell"):
        validate_world(world)


# --- writing -----------------------------------------------------------------


def test_format_map_text():
    world = WorldMap(free=small_free(), markers={4: (1, 2)})
    assert format_map(world) == "####\n#.4#\n####\n"


def test_format_map_refuses_shared_marker_cell():
    world = WorldMap(free=small_free(), markers={1: (1, 1), 2: (1, 1)})
    with pytest.raises(CslamError, match="share start cell"):
        format_map(world)


def test_write_and_load_round_trip_with_comment(tmp_path):
    world = WorldMap(free=small_free(), name="x", markers={9: (1, 1)})
    path = tmp_path / "rt.txt"
    write_map(world, path, comment="first\n\nthird")
    text = path.read_text()
    assert text.startswith("; first\n;\n; third\n####\n")
    back = load_map(path)
    assert np.array_equal(back.free, world.free) and back.markers == world.markers
    assert back.name == "rt"


def test_write_map_to_missing_folder_is_a_map_error(tmp_path):
    with pytest.raises(MapError, match="cannot write"):
        write_map(WorldMap(free=small_free()), tmp_path / "no" / "such.txt")


@settings(max_examples=30, deadline=None)
@given(
    size=st.integers(5, 15),
    share=st.floats(0.1, 0.7),
    seed=st.integers(0, 2**32),
    robots=st.integers(0, 9),
)
def test_round_trip_random_maps(size, share, seed, robots):
    world = generate_map(size, max(1, int(mapfile.capacity(size, size) * share)), seed)
    cells = world.free_list()
    rng = np.random.default_rng(seed)
    picks = rng.choice(len(cells), size=min(robots, len(cells)), replace=False)
    marked = WorldMap(world.free, "m", {k + 1: cells[i] for k, i in enumerate(picks)})
    back = parse_map(format_map(marked))
    assert np.array_equal(back.free, marked.free)
    assert back.markers == marked.markers


# --- finding maps ------------------------------------------------------------


def test_maps_dir_default_and_env(monkeypatch, tmp_path):
    monkeypatch.delenv("CSLAM_MAPS_DIR", raising=False)
    assert maps_dir() == REPO / "maps"
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path))
    assert maps_dir() == tmp_path


def test_list_and_resolve_maps(monkeypatch, tmp_path):
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path))
    for name in ("b", "maze121", "a", "maze61"):
        (tmp_path / f"{name}.txt").write_text("###\n#.#\n###\n")
    (tmp_path / "notes.md").write_text("x")
    assert list_maps() == ["a", "b", "maze61", "maze121"]
    assert resolve_map("b") == tmp_path / "b.txt"
    assert resolve_map("b.txt") == tmp_path / "b.txt"
    assert resolve_map(tmp_path / "a.txt") == tmp_path / "a.txt"
    assert open_map("a").name == "a"
    with pytest.raises(MapError) as info:
        resolve_map("zzz")
    assert str(info.value) == "zzz: no such map; known maps: a, b, maze61, maze121"
    with pytest.raises(MapError) as info:
        resolve_map(tmp_path / "zzz.txt")
    assert str(info.value) == f"{tmp_path / 'zzz.txt'}: no such map file"


def test_list_maps_missing_folder(monkeypatch, tmp_path):
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path / "none"))
    assert list_maps() == []
    with pytest.raises(MapError, match="known maps: none"):
        resolve_map("map1")


# --- shipped maps ------------------------------------------------------------

SHIPPED = sorted((REPO / "maps").glob("*.txt"))


def test_shipped_maps_exist():
    names = {p.stem for p in SHIPPED}
    wanted = {f"map{i}" for i in range(1, 6)} | {"maze61", "maze121", "rooms1", "rooms2"}
    assert wanted <= names


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_map_loads_with_walled_border(path):
    world = load_map(path)
    f = world.free
    assert not (f[0].any() or f[-1].any() or f[:, 0].any() or f[:, -1].any())
    assert regions(f) == 1
    assert path.read_text().startswith(";")  # a header says what it is
    assert bool(world.markers) == (path.stem == "markers_demo")


@pytest.mark.parametrize("name", [f"map{i}" for i in range(1, 6)])
def test_thesis_like_maps(name):
    world = load_map(REPO / "maps" / f"{name}.txt")
    h, w = world.shape
    assert h == w and 15 <= h <= 21
    assert 90 <= world.free_cells <= 120
    assert world.alleys_only() and not has_2x2(world.free)
    assert has_loop(world.free) and has_dead_end(world.free)


def test_thesis_like_maps_differ():
    grids = [load_map(REPO / "maps" / f"map{i}.txt").free for i in range(1, 6)]
    shapes = {(g.shape, g.tobytes()) for g in grids}
    assert len(shapes) == 5


def test_large_mazes_and_room_maps():
    for name, side in (("maze61", 61), ("maze121", 121)):
        world = load_map(REPO / "maps" / f"{name}.txt")
        assert world.shape == (side, side) and world.alleys_only()
    for name in ("rooms1", "rooms2"):
        world = load_map(REPO / "maps" / f"{name}.txt")
        assert 20 <= world.shape[0] <= 30 and not world.alleys_only()


def test_shipped_maps_match_their_recipes():
    tool = [sys.executable, str(REPO / "tools" / "make_maps.py"), "--check"]
    out = subprocess.run(tool, capture_output=True, text=True, cwd=REPO)
    assert out.returncode == 0, out.stderr


# --- generator ---------------------------------------------------------------


def check_generated(world: WorldMap, free: int) -> None:
    f = world.free
    assert f.dtype == bool and int(f.sum()) == free
    assert not (f[0].any() or f[-1].any() or f[:, 0].any() or f[:, -1].any())
    assert regions(f) == 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    h=st.integers(7, 31),
    w=st.integers(7, 31),
    share=st.floats(0.15, 0.6),
    seed=st.integers(0, 2**63),
)
def test_generated_alleys(h, w, share, seed):
    free = max(20, int(mapfile.capacity(h, w) * share))
    world = generate_map((h, w), free, seed)
    check_generated(world, free)
    assert world.shape == (h, w)
    assert not has_2x2(world.free)
    assert has_loop(world.free) and has_dead_end(world.free)


@settings(max_examples=25, deadline=None)
@given(size=st.integers(3, 12), seed=st.integers(0, 1000), data=st.data())
def test_generated_any_count_up_to_capacity(size, seed, data):
    free = data.draw(st.integers(1, mapfile.capacity(size, size)))
    world = generate_map(size, free, seed)
    check_generated(world, free)
    assert not has_2x2(world.free)


@settings(max_examples=25, deadline=None)
@given(size=st.integers(18, 32), rooms=st.integers(1, 4), seed=st.integers(0, 10**6))
def test_generated_rooms(size, rooms, seed):
    free = max((size - 2) ** 2 // 3, 30 * rooms + 40)
    world = generate_map(size, free, seed, rooms=rooms)
    check_generated(world, free)
    assert has_2x2(world.free) and not world.alleys_only()
    assert has_dead_end(world.free)


def test_room_count_and_shape():
    world = generate_map(25, 200, 3, rooms=3)
    f = world.free
    blocks = np.zeros_like(f)
    for r in range(f.shape[0] - 1):
        for c in range(f.shape[1] - 1):
            if f[r : r + 2, c : c + 2].all():
                blocks[r : r + 2, c : c + 2] = True
    assert regions(blocks) == 3  # three separate open rooms


def test_generator_is_deterministic_and_ignores_global_random_state():
    np.random.seed(1)
    random.seed(1)
    first = generate_map(19, 110, 42, rooms=1)
    np.random.seed(2)
    random.seed(2)
    np.random.random(100)
    again = generate_map(19, 110, 42, rooms=1)
    assert np.array_equal(first.free, again.free)
    assert first.name == again.name


def test_generator_differs_per_seed():
    grids = {generate_map(17, 100, seed).free.tobytes() for seed in range(10)}
    assert len(grids) == 10


def test_generator_full_capacity_and_tiny():
    for h, w in ((3, 3), (3, 9), (9, 3), (6, 7), (12, 12)):
        cap = mapfile.capacity(h, w)
        check_generated(generate_map((h, w), cap, 0), cap)
        check_generated(generate_map((h, w), 1, 0), 1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"size": 2, "free": 1, "seed": 0}, "size"),
        ({"size": (3, 2), "free": 1, "seed": 0}, "size"),
        ({"size": (3, 3, 3), "free": 1, "seed": 0}, "size"),
        ({"size": "9", "free": 1, "seed": 0}, "size"),
        ({"size": True, "free": 1, "seed": 0}, "size"),
        ({"size": 5000, "free": 1, "seed": 0}, "at most"),
        ({"size": 9, "free": 0, "seed": 0}, "free"),
        ({"size": 9, "free": 41, "seed": 0}, "at most 40"),
        ({"size": 9, "free": 50, "seed": 0, "rooms": 1}, "at most 49"),
        ({"size": 9, "free": 10, "seed": -1}, "seed"),
        ({"size": 9, "free": 10, "seed": 1.5}, "seed"),
        ({"size": 9, "free": 10, "seed": 0, "rooms": -1}, "rooms"),
        ({"size": 9, "free": 40, "seed": 0, "rooms": 5}, "could not fit"),
        ({"size": 30, "free": 4, "seed": 0, "rooms": 2}, "could not fit"),
    ],
)
def test_generator_bad_arguments(kwargs, match):
    with pytest.raises(CslamError, match=match):
        generate_map(**kwargs)


def test_mapfile_imports_without_pygame():
    code = "import sys, cslam_game.core.mapfile; print('pygame' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert out.stdout.strip() == "False", out.stderr


def test_a_map_larger_than_a_run_reads_is_refused_where_it_passes_the_limit():
    """2048 cells a side at most (``world.MAX_MAP_SIDE``): a 2049th column or row is named
    by its line and column, before the grid is built."""
    from cslam_game.core.world import MAX_MAP_SIDE

    wide = "#" * (MAX_MAP_SIDE + 1) + "\n"
    with pytest.raises(MapError) as info:
        parse_map(wide, "wide.txt")
    assert (info.value.line, info.value.col) == (1, MAX_MAP_SIDE + 1)
    assert f"row has {MAX_MAP_SIDE + 1} cells" in info.value.problem
    tall = "#.#\n" * (MAX_MAP_SIDE + 1)
    with pytest.raises(MapError) as info:
        parse_map(tall, "tall.txt")
    assert (info.value.line, info.value.col) == (MAX_MAP_SIDE + 1, 1)
    square = (
        "#" * MAX_MAP_SIDE
        + "\n"
        + ("#" + "." * (MAX_MAP_SIDE - 2) + "#\n")
        + "#" * MAX_MAP_SIDE
        + "\n"
    )
    assert parse_map(square, "ok.txt").free.shape == (3, MAX_MAP_SIDE)  # the limit itself reads
