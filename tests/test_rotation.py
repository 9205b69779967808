"""Unknown headings (issue 6): turned maps, matching over four turns, merges that turn back."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation, simulate
from cslam_game.core import pair_matching
from cslam_game.core.landmarks import TABLES, rotate_mask_cw, rotation_table, true_landmarks
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.mapfile import load_map, resolve_map
from cslam_game.core.matching import candidate_windows, required_agree
from cslam_game.core.merging import frame_offset, merge
from cslam_game.core.rotation import (
    TurnCache,
    start_turns,
    turn_corners,
    turn_grid,
    turn_pos,
    turn_stack,
    turn_windows,
    turned_map,
)
from cslam_game.core.turn_matching import TurnMatcher
from tests.helpers import assert_map_matches_truth, turned_value
from tests.reference import reference_best_turned_match, reference_turn_grid

CODES = [UNKNOWN, YELLOW, WALL, 0, 1, 2, 5, 6, 9]


@pytest.mark.parametrize("name", sorted(TABLES))
@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_turned_landmark_values_are_the_values_of_the_turned_map_for_every_mask(name, k):
    for mask in range(16):
        free = np.zeros((3, 3), bool)
        free[1, 1] = True
        for bit, (r, c) in zip((1, 2, 4, 8), ((0, 1), (1, 2), (2, 1), (1, 0))):
            free[r, c] = bool(mask & bit)
        value = true_landmarks(free, name)[1, 1]
        turned = true_landmarks(np.rot90(free, -k), name)[1, 1]
        assert rotation_table(name, k)[value] == turned, (mask, k)
        assert TABLES[name][rotate_mask_cw(mask, k)] == turned
        assert turned_value(int(value), k, name) == turned  # the tests' own table agrees


@pytest.mark.parametrize("name", sorted(TABLES))
def test_turned_true_map_is_the_true_map_of_the_turned_world(name):
    free = load_map(resolve_map("rooms1")).free
    for k in range(4):
        assert np.array_equal(
            turn_grid(true_landmarks(free, name), name, k), true_landmarks(np.rot90(free, -k), name)
        )


@st.composite
def grids(draw, max_side=9):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    h, w = draw(st.integers(2, max_side)), draw(st.integers(2, max_side))
    p = rng.dirichlet(np.ones(len(CODES)))
    return rng.choice(CODES, size=(h, w), p=p).astype(np.int8)


@settings(max_examples=60, deadline=None)
@given(grids(), st.integers(2, 4), st.integers(0, 16), st.integers(0, 3))
def test_turned_windows_equal_the_windows_of_the_turned_grid(grid, ws, need, k):
    base = candidate_windows(grid, ws, need)
    turned = turn_windows(base, grid.shape, "thesis", k)
    fresh = candidate_windows(turn_grid(grid, "thesis", k), ws, need)
    assert np.array_equal(turned.rows, fresh.rows) and np.array_equal(turned.cols, fresh.cols)
    assert np.array_equal(turned.cells, fresh.cells)
    assert turn_grid(grid, "thesis", k).tolist() == reference_turn_grid(grid, turned_value, k)


@settings(max_examples=60, deadline=None)
@given(grids(), st.integers(2, 4), st.integers(0, 16), st.lists(st.integers(0, 3), min_size=1))
def test_turn_stack_holds_every_turn_of_every_window(grid, ws, need, turns):
    """Block t of the stack is turn_windows(turns[t]) in the unturned windows' order."""
    turns = tuple(dict.fromkeys(turns))
    base = candidate_windows(grid, ws, need)
    stack = turn_stack(base, "thesis", turns)
    n = len(base.rows)
    assert len(stack.windows.rows) == n * len(turns)
    for t, k in enumerate(turns):
        block = slice(t * n, (t + 1) * n)
        rows, cols = turn_corners(base.rows, base.cols, grid.shape, ws, k)
        order = np.lexsort((cols, rows))
        fresh = turn_windows(base, grid.shape, "thesis", k)
        assert np.array_equal(stack.windows.cells[block][order], fresh.cells)
        assert np.array_equal(rows[order], fresh.rows) and np.array_equal(cols[order], fresh.cols)
        assert np.array_equal(stack.windows.rows[block], base.rows)  # corners stay unturned
        assert (stack.turn_of(np.arange(n * len(turns))[block]) == k).all()
        one = turn_corners(int(base.rows[0]), int(base.cols[0]), grid.shape, ws, k) if n else None
        assert one is None or (int(one[0]), int(one[1])) == (int(rows[0]), int(cols[0]))


def _as_tuple(found):
    if found is None:
        return None
    m = found.match
    return (m.agree, found.turn, m.a_window, m.b_window)


@st.composite
def map_pairs(draw):
    a, b = draw(grids(8)), draw(grids(8))
    ws = draw(st.integers(2, 4))
    if draw(st.booleans()) and min(*a.shape, *b.shape) >= ws:  # plant a turned shared patch
        k = draw(st.integers(0, 3))
        patch = turn_grid(a[:ws, :ws], "thesis", k)
        b[: patch.shape[0], : patch.shape[1]] = patch
    return a, b, ws, draw(st.integers(1, 100))  # AP 0 (accept anything) is not incremental


@settings(max_examples=80, deadline=None)
@given(map_pairs(), st.booleans())
def test_turn_matcher_equals_reference_over_four_turns(pair, incremental):
    a, b, ws, ap = pair
    need = required_agree(ap, ws)
    with pytest.MonkeyPatch.context() as mp:
        if incremental:  # force the incremental path even on tiny maps
            mp.setattr(pair_matching, "INCREMENTAL_MIN", 0)
        matcher, cache = TurnMatcher(ws, need), TurnCache("thesis")
        la, lb = LocalMap(a.copy(), (0, 0)), LocalMap(b.copy(), (1, 1))
        rng = np.random.default_rng(abs(int(a.sum()) + 7 * int(b.sum())))
        for _ in range(3):  # the maps change between comparisons, as in a run
            found = matcher.match(la, lb, _windows(la, ws, need), _windows(lb, ws, need), cache)
            ref = reference_best_turned_match(la.grid.tolist(), lb.grid.tolist(), ws, turned_value)
            expected = ref if ref is not None and ref[0] >= max(need, 1) else None
            assert _as_tuple(found) == expected
            for local in (la, lb):
                top, left, bottom, right = local.frame_bounds()
                r = int(rng.integers(top - 1, bottom + 1))
                c = int(rng.integers(left, right))
                local.set(r, c, int(rng.choice(CODES)))


def _windows(local, ws, need):
    return candidate_windows(local.grid, ws, need)


def _explored_map(name):
    """The map one robot builds exploring a shipped map alone (seed 0)."""
    sim = Simulation(SimConfig(map=name, robots=1))
    sim.run()
    return sim.groups[0].map


def _true_local_map(name):
    free = load_map(resolve_map(name)).free
    return LocalMap(true_landmarks(free, "thesis").copy(), (1, 1))


@pytest.mark.parametrize("k", [0, 1, 2, 3])
@pytest.mark.parametrize("name", ["map2", "map3", "rooms1"])  # their best window pair is unique
def test_turned_copy_merges_back_at_the_right_turn_and_translation(name, k):
    a = _explored_map(name)
    part = LocalMap(a.grid[3:, 2:-1].copy(), (5, 4))  # frame (0,0) at A's index (8, 6)
    shift = (8 - a.origin[0], 6 - a.origin[1])  # part's frame -> A's frame
    b = turned_map(part, "thesis", k)
    ws, need = 5, required_agree(80, 5)
    found = TurnMatcher(ws, need).match(
        a, b, _windows(a, ws, need), _windows(b, ws, need), TurnCache("thesis")
    )
    assert found is not None and found.match.agree == 25
    assert found.turn == (-k) % 4
    offset = frame_offset(a, found.b_turned, found.match.shift)
    assert offset == shift
    joined = merge(a, found.b_turned, offset)
    assert joined is not None
    assert np.array_equal(joined.grid, a.grid) and joined.origin == a.origin


def test_turn_pos_and_turned_map_agree():
    local = _true_local_map("map2")
    for k in range(4):
        turned = turned_map(local, "thesis", k)
        for pos in [(0, 0), (1, 2), (-3, 4), (5, -1)]:
            code = local.get(*pos)
            want = code if code < 0 else rotation_table("thesis", k)[code]
            assert turned.get(*turn_pos(pos, k)) == want


def test_north_headings_search_one_turn_and_keep_the_thesis_json():
    sim = Simulation(SimConfig(map="map1", seed=2))
    assert sim.turns == (0,) and all(r.turn == 0 for r in sim.robots)
    result = sim.run()
    assert all(m.rotation is None for m in result.merges)
    assert all("rotation" not in m for m in result.to_dict()["merges"])


def test_random_headings_are_seeded_and_independent_of_the_starts():
    assert start_turns("random", 5, 8) == start_turns("random", 5, 8)
    assert start_turns("random", 5, 8) != start_turns("random", 6, 8)
    assert start_turns("north", 5, 8) == [0] * 8
    plain = Simulation(SimConfig(map="map1", seed=4))
    turned = Simulation(SimConfig(map="map1", seed=4, headings="random"))
    assert [r.start for r in plain.robots] == [r.start for r in turned.robots]
    assert [r.turn for r in turned.robots] == start_turns("random", 4, 5)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("name", ["map1", "map3"])
def test_random_headings_runs_label_merges_by_turn_and_offset(name, seed):
    sim = Simulation(SimConfig(map=name, seed=seed, headings="random"))
    turns = [r.turn for r in sim.robots]
    result = sim.run()
    for m in result.merges:
        assert m.rotation in (0, 1, 2, 3)
        a, b = m.robots[0] - 1, m.robots[1] - 1
        right_turn = m.rotation == (turns[b] - turns[a]) % 4
        assert m.correct == (right_turn and _true_offset(sim, a, b, turns) == m.offset)
    if result.wrong_merges == 0:
        assert result.map_accuracy == 1.0
        group = sim.finishing_group()
        key = sim.robots[group.key]
        true_north = turned_map(group.map, "thesis", key.turn)
        assert_map_matches_truth(true_north, key.start, sim.world, complete=result.explored)
        for index in group.members:  # every member's pose is right in the key's frame
            robot = sim.robots[index]
            assert robot.turn == key.turn
            gap = np.subtract(robot.pos, key.start)
            assert turn_pos(robot.frame_pos, key.turn) == tuple(gap.tolist())
    assert result.explored or result.wrong_merges > 0


def _true_offset(sim, a, b, turns):
    gap = np.subtract(sim.robots[b].start, sim.robots[a].start)
    return turn_pos(tuple(gap.tolist()), -turns[a])


def test_random_headings_run_is_deterministic():
    config = SimConfig(map="map2", seed=3, headings="random")
    assert simulate(config).behaviour() == simulate(config).behaviour()


@settings(max_examples=40, deadline=None)
@given(map_pairs())
def test_turns_are_ranked_by_score_then_turn(pair):
    a, b, ws, ap = pair
    need = max(1, required_agree(ap, ws))
    la, lb = LocalMap(a.copy(), (0, 0)), LocalMap(b.copy(), (0, 0))
    found = TurnMatcher(ws, need).match(
        la, lb, _windows(la, ws, need), _windows(lb, ws, need), TurnCache("thesis")
    )
    expected = []
    for k in range(4):
        one = reference_best_match_turned_only(a, b, ws, k)
        if one is not None and one[0] >= need:
            expected.append((one[0], k, one[1], one[2]))
    expected.sort(key=lambda t: -t[0])
    got = [] if found is None else [_as_tuple(t) for t in found.ranked()]
    assert got == expected


@settings(max_examples=40, deadline=None)
@given(map_pairs(), st.integers(0, 3), st.booleans())
def test_one_turn_matcher_equals_reference_for_that_turn(pair, k, incremental):
    """A matcher of one turn k (the benchmark's true-turn matcher) is SPEC's best for B turned k."""
    a, b, ws, ap = pair
    need = max(1, required_agree(ap, ws))
    with pytest.MonkeyPatch.context() as mp:
        if incremental:
            mp.setattr(pair_matching, "INCREMENTAL_MIN", 0)
        la, lb = LocalMap(a.copy(), (0, 0)), LocalMap(b.copy(), (2, 1))
        found = TurnMatcher(ws, need, (k,)).match(
            la, lb, _windows(la, ws, need), _windows(lb, ws, need), TurnCache("thesis")
        )
    one = reference_best_match_turned_only(a, b, ws, k)
    expected = (one[0], k, one[1], one[2]) if one is not None and one[0] >= need else None
    assert _as_tuple(found) == expected


def reference_best_match_turned_only(a, b, ws, k):
    from tests.reference import reference_best_match

    return reference_best_match(a.tolist(), reference_turn_grid(b, turned_value, k), ws)
