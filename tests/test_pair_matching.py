"""Incremental pair matching gives exactly the full matcher's answer, step after step."""

from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation
from cslam_game.core import pair_matching, window_table
from cslam_game.core.local_map import UNKNOWN, YELLOW, LocalMap
from cslam_game.core.matching import best_match, candidate_windows, required_agree
from cslam_game.core.pair_matching import PairMatcher
from tests.helpers import edit_and_match


def run_all(incremental: bool | int, cases) -> list[dict]:
    """``incremental``: True (always), False (never), or the pair count from which it is."""
    old = pair_matching.INCREMENTAL_MIN
    if isinstance(incremental, bool):
        incremental = 0 if incremental else 10**18
    pair_matching.INCREMENTAL_MIN = incremental
    try:
        return [Simulation(cfg).run().behaviour() for cfg in cases]
    finally:
        pair_matching.INCREMENTAL_MIN = old


def test_whole_runs_identical_with_and_without_incremental_matching():
    cases = [
        SimConfig(map=m, robots=r, ap=ap, ws=ws, seed=s)
        for m in ("map1", "rooms1")
        for r, ap, ws in ((2, 80, 5), (5, 60, 4), (4, 40, 3))
        for s in range(3)
    ]
    assert run_all(True, cases) == run_all(False, cases)


def test_runs_identical_when_pairs_switch_between_full_and_incremental_matching():
    """A threshold inside the runs' pair counts, and lost exchanges: a pair's incremental
    matcher is skipped (small pair, or no exchange this step) and resumes from its old
    state later, looking at every change since its own last comparison."""
    cases = [
        SimConfig(map=m, robots=r, ap=ap, ws=ws, seed=s, headings=h, comm_loss=loss)
        for m in ("map1", "rooms1")
        for r, ap, ws in ((3, 80, 5), (5, 60, 4))
        for h in ("north", "random")
        for loss in (0.0, 0.6)
        for s in range(2)
    ]
    full = run_all(False, cases)
    for threshold in (15, 60, 200):
        assert run_all(threshold, cases) == full


def test_runs_identical_when_only_the_best_scores_are_kept(monkeypatch):
    """A tiny ``MAX_KEPT`` raises the per-turn floors at once (what large self-similar
    maps do at 200,000 pairs): kept lists thin to each turn's best, a turn whose kept
    best is overwritten is listed afresh, and the guard still sees every pair."""
    cases = [
        SimConfig(map=m, robots=r, ap=ap, ws=ws, seed=s, headings=h, merge_guard=g)
        for m in ("map1", "rooms1")
        for r, ap, ws in ((3, 80, 5), (5, 40, 3))
        for h, g in (("north", False), ("random", False), ("north", True))
        for s in range(2)
    ]
    full = run_all(False, cases)
    for cap, ties in ((1, 1), (1, 10**6), (5, 10**6), (40, 10**6)):
        monkeypatch.setattr(pair_matching, "MAX_KEPT", cap)
        monkeypatch.setattr(pair_matching, "MAX_TIES", ties)
        assert run_all(True, cases) == full


def test_floors_thin_to_each_turns_best_and_stay_exact():
    """``_floors`` on a made-up list: a common threshold, never above a turn's top."""
    rows = [(0, 0, 0, 0, 0, s) for s in (20, 21, 21, 25)] + [(0, 0, 0, 0, 2, s) for s in (20, 22)]
    above = np.array(rows, np.intp)
    old = pair_matching.MAX_KEPT, pair_matching.MAX_TIES
    pair_matching.MAX_KEPT, pair_matching.MAX_TIES = 3, 30
    try:
        floors = pair_matching._floors(above, None, 5, 20)
        pair_matching.MAX_KEPT = 1  # turn 0 keeps its 25, turn 2 its 22: two pairs > 1
        tops = pair_matching._floors(above, None, 5, 20)
        pair_matching.MAX_TIES = 1  # ... and even the two tops are too many
        refused = pair_matching._floors(above, None, 5, 20)
    finally:
        pair_matching.MAX_KEPT, pair_matching.MAX_TIES = old
    # threshold 22: turn 0 keeps 25 (one pair), turn 2 keeps 22 (one): 2 <= 3; 21 would keep 4
    assert floors.tolist() == [22, 20, 22, 20]
    assert tops.tolist() == [25, 20, 22, 20]
    assert refused is False
    assert pair_matching._holds(above, floors, 20)  # turns 1 and 3: no pairs, no floor
    assert not pair_matching._holds(above[above[:, 5] < 22], floors, 20)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(2, 4),
    st.sampled_from([30, 60, 90]),
    st.sampled_from([pair_matching.MAX_KEPT, 1, 3]),
)
def test_random_edits_track_the_reference(seed, ws, ap, cap):
    """Grow and edit two maps at random; after each edit compare with the plain loops.
    Random edits also lower scores (an overwritten landmark), so with a small ``cap``
    a turn's kept best can vanish and the list must be made afresh."""
    rng = np.random.default_rng(seed)
    need = required_agree(ap, ws)
    with mock.patch.multiple(pair_matching, INCREMENTAL_MIN=0, MAX_KEPT=cap):
        edit_and_match(PairMatcher(ws, need), rng, ws, need, 12, (ws + 1, ws + 2))


def test_ap_0_with_no_agreeing_cell_gives_the_full_matchers_zero_match():
    """At AP 0 even a pair of windows agreeing nowhere is a match (SPEC): the incremental
    matcher, which lists pairs with agreeing cells, must hand this case to the full one."""
    from cslam_game.core.local_map import WALL
    from cslam_game.core.rotation import TurnCache
    from cslam_game.core.turn_matching import TurnMatcher

    a = LocalMap(np.full((20, 20), WALL, np.int8), (0, 0))
    b = LocalMap(np.zeros((20, 20), np.int8), (0, 0))
    wa, wb = candidate_windows(a.grid, 3, 0), candidate_windows(b.grid, 3, 0)
    expected = best_match(a.grid, b.grid, 3, 0)
    assert expected is not None and expected.agree == 0
    for turns in ((0,), (0, 1, 2, 3)):
        got = TurnMatcher(3, 0, turns).match(a, b, wa, wb, TurnCache("thesis"))
        assert got is not None and got.match == expected and got.turn == 0


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 5), st.integers(0, 60))
def test_touched_windows_are_those_covering_a_change_or_new_extent(seed, ws, edits):
    """Both ways of marking touched windows (one box per changed cell, or box sums of a
    changed image when many cells changed) against a cell-by-cell check of each window."""
    rng = np.random.default_rng(seed)
    local = LocalMap(np.full((ws + 1, ws), UNKNOWN, np.int8), (0, 0))
    for _ in range(int(rng.integers(0, 6))):  # an old extent, not at the origin
        local.set(*(int(v) for v in rng.integers(-4, 9, 2)), YELLOW)
    cursor, bounds = len(local.log), local.frame_bounds()
    for _ in range(edits):
        local.set(*(int(v) for v in rng.integers(-6, 12, 2)), YELLOW)
    o_r, o_c = local.origin
    top, left, bottom, right = bounds
    changed = {(r + o_r, c + o_c) for r, c in local.log[cursor:]}
    h, w = local.grid.shape
    expected = np.zeros((h - ws + 1, w - ws + 1), bool)
    for pr in range(h - ws + 1):
        for pc in range(w - ws + 1):
            cells = {(pr + i, pc + j) for i in range(ws) for j in range(ws)}
            old = all(top <= r - o_r < bottom and left <= c - o_c < right for r, c in cells)
            expected[pr, pc] = not old or bool(cells & changed)
    for few in (0, 10**9):  # force the image, then the boxes
        with mock.patch.object(window_table, "FEW_CHANGES", few):
            got = window_table.touched_windows(local, cursor, bounds, ws)
        assert np.array_equal(got, expected)


def test_ap_0_keeps_a_turn_where_no_cell_agrees_among_the_ranked_turns():
    """Landmark 1 (closed to the north) turns into 2, 3, 4: B turned agrees with A nowhere,
    but at AP 0 that turn's 0 % match still ranks, as the full matcher per turn finds."""
    from cslam_game.core.rotation import TurnCache
    from cslam_game.core.turn_matching import TurnMatcher

    a = LocalMap(np.ones((20, 20), np.int8), (0, 0))
    b = LocalMap(np.ones((20, 20), np.int8), (0, 0))
    wa, wb = candidate_windows(a.grid, 3, 0), candidate_windows(b.grid, 3, 0)
    cache = TurnCache("thesis")
    got = TurnMatcher(3, 0, (0, 1, 2, 3)).match(a, b, wa, wb, cache)
    assert [(t.turn, t.match.agree) for t in got.ranked()] == [(0, 9), (1, 0), (2, 0), (3, 0)]
    for t in got.ranked():
        assert t.match == best_match(a.grid, cache.turned(b, t.turn).grid, 3, 0)


def test_a_run_is_the_same_when_every_kept_list_must_be_listed_again(monkeypatch):
    """The kept lists of every pair share one budget (``KEPT_LISTS``): with room for one
    list only, pairs are listed afresh again and again, and the run (guarded, where
    every pair reaching AP is kept) is the same in every field and final map."""
    from cslam_game.core.onehot_budget import OneHotBudget

    config = SimConfig(map="maze61", robots=8, seed=2, merge_guard=True, max_steps=300)
    usual = Simulation(config)
    expected = usual.run().behaviour(), [g.map.grid.tolist() for g in usual.groups]

    class Counted(OneHotBudget):
        puts = 0

        def put(self, owner, key, array):
            Counted.puts += 1
            return super().put(owner, key, array)

    tiny = Counted(budget=1)
    monkeypatch.setattr(pair_matching, "KEPT_LISTS", tiny)
    squeezed = Simulation(config)
    got = squeezed.run().behaviour(), [g.map.grid.tolist() for g in squeezed.groups]
    assert got == expected
    assert len(tiny) <= 1 and Counted.puts > 50 and expected[0]["merges"]
    assert pair_matching.KEPT_LISTS is tiny
