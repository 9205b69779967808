"""Windows kept in place (``window_table``) equal the windows gathered afresh, and the
filters that skip windows never lose a pair the naive comparison finds."""

from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation
from cslam_game.core import pair_matching, window_table
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.matching import candidate_windows, pairs_at_least, required_agree
from cslam_game.core.pair_matching import PairMatcher, _first_in_order
from cslam_game.core.window_table import WindowTable
from tests.helpers import edit_and_match

CODES = [UNKNOWN, YELLOW, WALL, 0, 1, 2, 3]


def same_windows(got, expected) -> None:
    for name in ("rows", "cols", "cells"):
        assert np.array_equal(getattr(got, name), getattr(expected, name)), name
    assert (got.ws, got.need) == (expected.ws, expected.need)
    assert np.array_equal(got.bits(), expected.bits())
    assert np.array_equal(got.informed(), expected.informed())


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 6), st.integers(0, 36), st.sampled_from([1, 500]))
def test_windows_kept_in_place_equal_windows_gathered_afresh(seed, ws, need, gather):
    """A map grows (in every direction), is edited in few and in many cells, is
    written to without its log, and is swapped for another map: after each, the
    table's windows are ``candidate_windows`` exactly, whether the rows are rewritten
    in slices of one window or a few (``GATHER_BYTES``) or, by default, at once."""
    rng = np.random.default_rng(seed)
    table = WindowTable(ws)
    local = LocalMap(rng.choice(CODES, size=(3, 3)).astype(np.int8), (1, 1))
    small = mock.patch.object(window_table, "TABLE_MIN", 0)  # keep rows even on tiny maps
    small.start()
    sliced = mock.patch.object(window_table, "GATHER_BYTES", gather)
    sliced.start()
    for round_ in range(14):
        edits = int(rng.choice([1, 3, 60]))  # few (boxes marked one by one) or many cells
        for _ in range(edits):
            r, c = (int(v) for v in rng.integers(-9, 12, 2))
            local.set(r, c, int(rng.choice(CODES)))
        if round_ == 9:  # a new version the log does not explain: every row read anew
            same_windows(table.windows(local, need), candidate_windows(local.grid, ws, need))
            local.grid[0, 0] = WALL if local.grid[0, 0] != WALL else 0
            local.version += 1
        if round_ == 11:  # another map in the same table
            local = LocalMap(rng.choice(CODES, size=local.shape).astype(np.int8), (2, 2))
        same_windows(table.windows(local, need), candidate_windows(local.grid, ws, need))
    sliced.stop()
    small.stop()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 4), st.sampled_from([30, 60, 90]))
def test_incremental_matcher_on_windows_kept_in_place_tracks_the_reference(seed, ws, ap):
    """The incremental matcher fed by the tables: the plain loops' best after each edit."""
    rng = np.random.default_rng(seed)
    need = required_agree(ap, ws)
    tables: dict[int, WindowTable] = {}

    def windows(local):
        return tables.setdefault(local.uid, WindowTable(ws)).windows(local, need)

    with (
        mock.patch.multiple(pair_matching, INCREMENTAL_MIN=0),
        mock.patch.object(window_table, "TABLE_MIN", 0),  # keep rows even on tiny maps
    ):
        edit_and_match(PairMatcher(ws, need), rng, ws, need, 12, (ws + 1, ws + 2), windows=windows)


def naive_pairs(wa, wb, need):
    """Every window pair's agreement by broadcasting all cells: (i, j, agree) reaching need."""
    a, b = wa.cells[:, None, :], wb.cells[None, :, :]
    agree = ((a == b) & (a >= WALL)).sum(axis=2)
    i, j = np.nonzero(agree >= need)
    return i, j, agree[i, j]


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 5), st.integers(0, 100), st.integers(0, 25))
def test_windows_too_poor_for_a_floor_lose_no_pair_reaching_it(seed, ws, ap, rise):
    """Comparing only the windows with at least ``need`` informative cells (``able``)
    finds every pair the naive all-pairs comparison finds at that need."""
    rng = np.random.default_rng(seed)
    low = required_agree(ap, ws)
    need = min(max(low, 1) + rise, ws * ws)
    grids = [rng.choice(CODES, size=rng.integers(ws, ws + 8, 2)).astype(np.int8) for _ in "ab"]
    wa, wb = (candidate_windows(g, ws, low) for g in grids)
    (sa, at_a), (sb, at_b) = wa.able(need), wb.able(need)
    for windows, (sub, at) in ((wa, (sa, at_a)), (wb, (sb, at_b))):
        index = np.arange(len(windows.rows)) if at is None else at
        assert np.array_equal(index, np.flatnonzero(windows.informed() >= need))
        assert np.array_equal(sub.cells, windows.cells[index])
    i, j, agree = pairs_at_least(sa, None, sb, None, need)
    i = i if at_a is None else at_a[i]
    j = j if at_b is None else at_b[j]
    expected = naive_pairs(wa, wb, need)
    assert [x.tolist() for x in (i, j, agree)] == [x.tolist() for x in expected]


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 400), st.integers(1, 40))
def test_first_window_pair_by_one_key_is_the_lexicographic_first(seed, n, span):
    """``_first_in_order`` (one combined key) against a lexsort of the four columns."""
    rng = np.random.default_rng(seed)
    rows = np.unique(rng.integers(-span, span, (n, 4)), axis=0)
    rows = rows[rng.permutation(len(rows))]
    cols = [rows[:, k] for k in range(4)]
    expected = min(range(len(rows)), key=lambda k: tuple(rows[k]))
    assert _first_in_order(*cols) == expected


def test_whole_runs_identical_with_windows_gathered_afresh():
    """Runs with the tables and with ``candidate_windows`` per map version: the same."""
    cases = [
        SimConfig(map="map2", robots=4, seed=1),
        SimConfig(map="rooms1", robots=5, seed=2, headings="random"),
        SimConfig(map="map3", robots=4, seed=0, merge_guard=True, ap=60),
        SimConfig(map="rooms2", robots=3, seed=3, ws=3, ap=40, comm_loss=0.4),
    ]

    def afresh(self, local, need):
        return candidate_windows(local.grid, self.ws, need)

    fast = [Simulation(cfg).run().behaviour() for cfg in cases]
    with mock.patch.object(WindowTable, "windows", afresh):
        plain = [Simulation(cfg).run().behaviour() for cfg in cases]
    assert fast == plain
