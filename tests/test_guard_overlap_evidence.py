"""The guard's view of every translation: the correlations count what a cell-by-cell look
counts, and the ambiguity test finds the rival those counts give."""

from __future__ import annotations

from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game.core import family_rival, guard
from cslam_game.core.guard import overlap_evidence
from cslam_game.core.local_map import UNKNOWN, WALL, LocalMap
from cslam_game.core.merging import AGREES, CONFLICTS, pair_codes
from cslam_game.core.overlap import conflict_cells

CODES = st.integers(min_value=UNKNOWN, max_value=12)


def grids(max_side: int = 7):
    shape = st.tuples(st.integers(1, max_side), st.integers(1, max_side))
    return shape.flatmap(
        lambda s: st.lists(CODES, min_size=s[0] * s[1], max_size=s[0] * s[1]).map(
            lambda v: np.array(v, np.int8).reshape(s)
        )
    )


def naive(a: np.ndarray, b: np.ndarray, dr: int, dc: int) -> tuple[int, int]:
    """Agreeing and conflicting cells with B shifted by (dr, dc) array cells onto A."""
    agree = conflict = 0
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            bi, bj = i - dr, j - dc
            if 0 <= bi < b.shape[0] and 0 <= bj < b.shape[1]:
                code = pair_codes(a[i : i + 1, j : j + 1], b[bi : bi + 1, bj : bj + 1])
                agree += int(AGREES.take(code)[0, 0])
                conflict += int(CONFLICTS.take(code)[0, 0])
    return agree, conflict


@settings(max_examples=60, deadline=None)
@given(grids(), grids())
def test_every_shifts_agreement_and_conflicts_equal_a_cell_by_cell_count(a, b):
    agree, conflicts = overlap_evidence(a, b)
    h, w = agree.shape
    for dr in range(-(b.shape[0] - 1), a.shape[0]):
        for dc in range(-(b.shape[1] - 1), a.shape[1]):
            got = int(agree[dr % h, dc % w]), int(conflicts[dr % h, dc % w])
            assert got == naive(a, b, dr, dc), (dr, dc)


def test_a_hand_made_pair_walls_and_landmarks():
    """B's wall on A's free 3 conflicts, B's 5 on A's 4 conflicts, the wall pair agrees."""
    a = np.array([[WALL, 3, 4]], np.int8)
    b = np.array([[WALL, WALL, 5]], np.int8)
    agree, conflicts = overlap_evidence(a, b)
    assert (int(agree[0, 0]), int(conflicts[0, 0])) == (1, 2)


def offsets_of(clean: np.ndarray, a: LocalMap, b: LocalMap) -> dict[tuple[int, int], int]:
    """Every translation's clean agreement (-1: conflict) by frame offset."""
    h, w = clean.shape
    found = {}
    for dr in range(-(b.shape[0] - 1), a.shape[0]):
        for dc in range(-(b.shape[1] - 1), a.shape[1]):
            offset = (dr - a.origin[0] + b.origin[0], dc - a.origin[1] + b.origin[1])
            found[offset] = int(clean[dr % h, dc % w])
    return found


@settings(max_examples=60, deadline=None)
@given(grids(), grids(), st.tuples(st.integers(-3, 3), st.integers(-3, 3)), st.data())
def test_the_ambiguity_tests_rival_is_the_best_other_clean_translation(ga, gb, origin, data):
    """``_rivalled`` (bounds, then exact counts where they leave a translation) says yes
    exactly when some other translation's clean agreement reaches the floor; asked
    again and again of one pair (one verdict's candidates), with the bounds made once."""
    a, b = LocalMap(ga, origin), LocalMap(gb, (0, 0))
    clean = offsets_of(guard._clean(a, b), a, b)
    made = []

    def counted(*args):
        made.append(1)
        return family_rival.ShiftBounds(*args)

    with mock.patch.object(guard, "ShiftBounds", counted):
        rivalled = guard._rivalled(a, b, guard.SpectraCache())
        for _ in range(3):
            offset = data.draw(st.sampled_from(sorted(clean)))
            floor = data.draw(st.floats(0.5, 12))
            expected = any(v >= floor for o, v in clean.items() if o != offset)
            assert rivalled(offset, floor) == expected
            assert made == [1]  # the bounds made once for all the questions


@settings(max_examples=40, deadline=None)
@given(grids(), grids(), st.tuples(st.integers(-4, 4), st.integers(-4, 4)), st.integers(0, 5))
def test_a_refusals_cells_are_the_overlaps_conflicts_row_major_in_as_frame(ga, gb, offset, limit):
    a, b = LocalMap(ga, (1, 0)), LocalMap(gb, (0, 2))
    naive_cells = []
    for i in range(ga.shape[0]):
        for j in range(ga.shape[1]):
            fr, fc = i - a.origin[0], j - a.origin[1]  # A's frame
            bi, bj = fr - offset[0] + b.origin[0], fc - offset[1] + b.origin[1]
            if 0 <= bi < gb.shape[0] and 0 <= bj < gb.shape[1]:
                code = pair_codes(ga[i : i + 1, j : j + 1], gb[bi : bi + 1, bj : bj + 1])
                if CONFLICTS.take(code)[0, 0]:
                    naive_cells.append((fr, fc))
    count, cells = conflict_cells(a, b, offset, limit)
    assert count == len(naive_cells) and cells == tuple(naive_cells[:limit])
    assert all(type(v) is int for cell in cells for v in cell)  # plain ints: JSON, hashing
