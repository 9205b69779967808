"""Fuzzed map files: either reader answers a valid map or a one-line ``MapError``, never
another exception, and quickly."""

from __future__ import annotations

import time

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cslam_game.core.mapfile import load_map, parse_map, parse_movingai
from cslam_game.core.world import WorldMap
from cslam_game.errors import MapError

BOUND_S = 1.0  # one read of a fuzzed file this size is far below this, even on a busy machine

ours_line = st.text(alphabet="#.123456789; x\t\r\ufeff0", max_size=12)
header = st.sampled_from(
    ["type octile", "type", "height 3", "width 4", "height 0", "width x", "map", "", "map 2"]
)
grid_line = st.text(alphabet=".GS@OTW #\r", max_size=8)
movingai_text = st.lists(st.one_of(header, grid_line), max_size=12).map("\n".join)
ours_text = st.lists(ours_line, max_size=12).map("\n".join)


def check_outcome(read, text: str) -> None:
    start = time.perf_counter()
    try:
        world = read(text)
    except MapError as err:
        message = str(err)
        assert "\n" not in message and message.startswith("f.")
        assert err.line >= 0 and err.col >= 0
    else:
        assert isinstance(world, WorldMap) and world.free.dtype == bool and world.free.any()
        assert all(world.free[cell] for cell in world.markers.values())
    assert time.perf_counter() - start < BOUND_S


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=ours_text)
def test_our_reader_on_random_lines(text):
    check_outcome(lambda t: parse_map(t, "f.txt"), text)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=movingai_text)
def test_moving_ai_reader_on_random_lines(text):
    check_outcome(lambda t: parse_movingai(t, "f.map"), text)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.binary(max_size=200), suffix=st.sampled_from([".txt", ".map"]))
def test_both_readers_on_random_bytes(tmp_path_factory, data, suffix):
    path = tmp_path_factory.mktemp("fuzz") / f"f{suffix}"
    path.write_bytes(data)
    start = time.perf_counter()
    try:
        world = load_map(path)
    except MapError as err:
        assert "\n" not in str(err) and str(err).startswith(str(path))
    else:
        assert world.free.any()
    assert time.perf_counter() - start < BOUND_S


@settings(max_examples=40, deadline=None)
@given(h=st.integers(1, 6), w=st.integers(1, 6), seed=st.integers(0, 10**6))
def test_a_valid_random_moving_ai_grid_reads_as_written(h, w, seed):
    rng = np.random.default_rng(seed)
    rows = ["".join(rng.choice(list(".GS@OTW"), size=w)) for _ in range(h)]
    text = f"type octile\nheight {h}\nwidth {w}\nmap\n" + "\n".join(rows) + "\n"
    want = [[ch in ".GS" for ch in row] for row in rows]
    try:
        world = parse_movingai(text, "f.map")
    except MapError as err:  # only the whole-map rules may refuse a well-formed grid
        assert "no free cell" in err.problem or "not connected" in err.problem
    else:
        assert world.free.tolist() == want


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    name=st.one_of(
        st.text(max_size=20),
        st.text(alphabet="m/.\0~ \r\n", max_size=12),
        st.integers(200, 5000).map(lambda n: "m" * n),
        st.integers(2, 80).map(lambda n: "x/" * n + "m" * 300),
    )
)
def test_any_map_name_is_a_map_or_a_map_error(name):
    from cslam_game.core.mapfile import open_map

    start = time.perf_counter()
    try:
        world = open_map(name)
    except MapError as err:
        assert "\n" not in str(err) and "\r" not in str(err)
    else:
        assert isinstance(world, WorldMap)
    assert time.perf_counter() - start < BOUND_S
