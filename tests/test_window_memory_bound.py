"""A WS whose windows would not fit in memory for a world-sized map is refused up front,
and the estimate it is refused by bounds what the windows really take."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_game import SimConfig
from cslam_game.core import window_table
from cslam_game.core.local_map import LocalMap
from cslam_game.core.matching import Need, Windows, pair_blocks
from cslam_game.core.rotation import turn_stack
from cslam_game.core.window_table import MAX_MAP_WINDOW_BYTES, WindowTable, window_bytes
from cslam_game.core.world import WorldMap
from cslam_game.errors import ConfigError
from tests.helpers import kernel, run_cli


def held_arrays(windows: Windows, seen: dict) -> None:
    """Every array a window list holds, with what it derived and cached (sub-lists,
    turn stacks), once each: what stays in memory with the map's version."""
    for array in (windows.rows, windows.cols, windows.cells):
        seen.setdefault(id(array), array)
    for value in windows._onehot.values():
        for item in value if isinstance(value, tuple) else (value,):
            if isinstance(item, np.ndarray):
                seen.setdefault(id(item), item)
            elif isinstance(item, Windows):
                held_arrays(item, seen)


def matched_bytes(ws: int, turns: tuple[int, ...], compiled: bool) -> tuple[int, int]:
    """(bytes held, estimate) for a fully known map after matching it both ways against
    another with B turned: the table's arrays and every array its windows cached."""
    rng = np.random.default_rng(ws)
    maps = [LocalMap(rng.integers(-1, 16, (40, 52)).astype(np.int8), (0, 0)) for _ in "ab"]
    tables = [WindowTable(ws) for _ in maps]
    wa, wb = (t.windows(m, need=1) for t, m in zip(tables, maps))
    assert len(wa.rows) == (40 - ws + 1) * (52 - ws + 1)  # every window a candidate
    stack = turn_stack(wb, "thesis", turns)
    floor = Need(ws * ws * 6 // 10)
    with kernel("pairs_reaching", compiled):
        list(pair_blocks(wa, None, stack.windows, None, floor))
        list(pair_blocks(wb, None, wa, None, floor))
        stack.windows.able(floor.cells)
    seen: dict = {}
    for table, windows in zip(tables, (wa, wb)):
        for array in (table.cells, table.bits, table.informed):
            seen.setdefault(id(array), array)
        held_arrays(windows, seen)
    held = sum(a.nbytes for a in seen.values())
    return held, window_bytes((40, 52), ws) + window_bytes((40, 52), ws, len(turns))


@pytest.mark.parametrize("ws", [3, 5, 8, 11])
@pytest.mark.parametrize("turns", [(0,), (0, 1, 2, 3)])
@pytest.mark.parametrize("compiled", [False, True])
def test_the_estimate_bounds_what_matched_maps_hold(ws, turns, compiled):
    """What a map's windows hold once matched, counted array by array, is at most the
    estimate; close to it with the compiled scorer, which large runs (the ones the bound
    is for) load; the estimate counts that scorer's bit planes for every run."""
    held, estimate = matched_bytes(ws, turns, compiled)
    assert held <= estimate < (1.5 if compiled else 2.5) * held


def open_world(side: int) -> WorldMap:
    return WorldMap(np.ones((side, side), bool), name="open")


def test_a_ws_too_large_for_the_world_is_refused_with_the_largest_that_fits():
    world = open_world(700)
    shape = (702, 702)  # the border walls a map holds too
    assert window_bytes(shape, 60) > MAX_MAP_WINDOW_BYTES
    with pytest.raises(ConfigError) as info:
        SimConfig(ws=60).check_world(world)
    message = str(info.value)
    fits = int(message.split("; WS ")[1].split()[0])
    assert message.startswith("WS 60 on open (700x700): a map's windows would take about ")
    assert f"more than the {MAX_MAP_WINDOW_BYTES >> 30} GiB allowed" in message
    assert window_bytes(shape, fits) <= MAX_MAP_WINDOW_BYTES < window_bytes(shape, fits + 1)
    SimConfig(ws=fits).check_world(world)  # accepted


def test_windows_nearly_as_large_as_the_map_fit_again_and_the_message_says_so():
    """Few windows fit a map at a WS close to its side: WS 420 on 500x500 is refused,
    WS 67 and below fit, and so does a WS from some size on (named in the message)."""
    world = open_world(500)
    with pytest.raises(ConfigError) as info:
        SimConfig(ws=420).check_world(world)
    larger = int(str(info.value).split("(and WS ")[1].split()[0])
    assert 420 < larger <= 502
    assert window_bytes((502, 502), larger) <= MAX_MAP_WINDOW_BYTES
    assert window_bytes((502, 502), larger - 1) > MAX_MAP_WINDOW_BYTES
    SimConfig(ws=larger).check_world(world)


def test_random_headings_count_their_four_turns():
    world = open_world(700)
    fits_north = SimConfig(ws=40).check_world(world)
    assert fits_north is world
    assert window_bytes((702, 702), 40, turns=4) > MAX_MAP_WINDOW_BYTES
    with pytest.raises(ConfigError, match="random headings keep four turns"):
        SimConfig(ws=40, headings="random").check_world(world)


def test_the_game_slider_and_the_largest_map_always_fit():
    """WS 2-8 (the game's slider) on a 2048x2048 map, even with random headings."""
    for ws in range(2, 9):
        assert window_bytes((2050, 2050), ws, turns=4) <= MAX_MAP_WINDOW_BYTES


def test_the_command_line_says_so_in_one_line(capsys, monkeypatch):
    monkeypatch.setattr(window_table, "MAX_MAP_WINDOW_BYTES", 1 << 20)
    code, out, err = run_cli(capsys, "run", "--map", "maze61", "--ws", "20")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "WS 20 on maze61 (61x61)" in err and "or less fits" in err
    code, _, _ = run_cli(capsys, "run", "--map", "maze61", "--ws", "3", "--max-steps", "5")
    assert code == 0
