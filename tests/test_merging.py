"""Merging refuses every conflict kind; a correct merge equals the truth (SPEC "Merging")."""

import numpy as np
import pytest

from cslam_game.core.landmarks import table
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.merging import AGREES, conflicts, frame_offset, merge, pair_codes
from cslam_game.core.sensing import sense
from tests.helpers import assert_map_matches_truth, world


def one(code):
    return LocalMap(np.array([[code]], np.int8), (0, 0))


@pytest.mark.parametrize(
    "a, b",
    [(WALL, YELLOW), (YELLOW, WALL), (WALL, 3), (3, WALL), (3, 4), (0, 9)],
)
def test_every_conflict_kind_is_refused(a, b):
    assert merge(one(a), one(b), (0, 0)) is None


@pytest.mark.parametrize(
    "a, b, out",
    [
        (UNKNOWN, WALL, WALL), (WALL, UNKNOWN, WALL), (YELLOW, 5, 5), (5, YELLOW, 5),
        (YELLOW, YELLOW, YELLOW), (UNKNOWN, YELLOW, YELLOW), (7, 7, 7), (WALL, WALL, WALL),
    ],
)  # fmt: skip
def test_union_rules(a, b, out):
    merged = merge(one(a), one(b), (0, 0))
    assert merged is not None and merged.get(0, 0) == out


def test_conflict_anywhere_in_overlap_refuses():
    a = LocalMap(np.array([[1, 2, WALL]], np.int8), (0, 0))
    b = LocalMap(np.array([[2, YELLOW]], np.int8), (0, 0))
    assert merge(a, b, (0, 1)) is None  # B's yellow on A's wall
    assert merge(a, b, (5, 5)) is not None  # no overlap, no conflict


W = world("""
    ###########
    #.....#...#
    #.###.#.#.#
    #...#...#.#
    ###.#####.#
    #.........#
    ###########
""")


def explore(cells, anchor):
    """A map built by a robot that visited ``cells`` (true coordinates), framed at ``anchor``."""
    local = LocalMap.initial()
    for r, c in cells:
        sense(W, (r, c), local, (r - anchor[0], c - anchor[1]), table("thesis"))
    return local


def test_correct_merge_equals_truth_on_union():
    start_a, start_b = (1, 1), (5, 9)
    a = explore([(1, 1), (1, 2), (1, 3), (1, 4), (1, 5), (2, 5), (3, 5)], start_a)
    b = explore(
        [(5, 9), (4, 9), (3, 9), (2, 9), (1, 9), (1, 8), (1, 7), (2, 7), (3, 7), (3, 6)], start_b
    )
    offset = (start_b[0] - start_a[0], start_b[1] - start_a[1])
    merged = merge(a, b, offset)
    assert merged is not None
    assert_map_matches_truth(merged, start_a, W)
    # every cell known to either map is known in the union
    assert merged.known_cells() >= max(a.known_cells(), b.known_cells())
    assert merged.yellow == int(np.count_nonzero(merged.grid == YELLOW))
    assert merged.get(3 - 1, 6 - 1) != UNKNOWN  # a cell only B visited, in A's frame


def test_wrong_offset_conflicts():
    start_a, start_b = (1, 1), (5, 9)
    a = explore([(1, 1), (1, 2), (1, 3), (1, 4), (1, 5), (2, 5), (3, 5)], start_a)
    b = explore([(5, 9), (4, 9), (3, 9), (2, 9), (1, 9), (1, 8), (1, 7)], start_b)
    assert merge(a, b, (0, 0)) is None


def test_frame_offset_from_array_shift():
    a = LocalMap(np.zeros((4, 4), np.int8), (1, 2))
    b = LocalMap(np.zeros((3, 3), np.int8), (2, 0))
    # B's array cell (0, 0) lies on A's (2, 3): B frame (-2, 0) == A frame (1, 1)
    assert frame_offset(a, b, (2, 3)) == (3, 1)


def plain_conflict(x: int, y: int) -> bool:
    """SPEC's rule for one cell pair, in plain Python."""
    free_x, free_y = x == YELLOW or x >= 0, y == YELLOW or y >= 0
    return (x == WALL and free_y) or (y == WALL and free_x) or (x >= 0 and y >= 0 and x != y)


def test_the_pair_tables_hold_the_rules_for_every_pair_of_codes():
    codes = np.arange(256, dtype=np.uint8).view(np.int8)
    for x in codes.tolist():
        row = conflicts(np.full(256, x, np.int8), codes)
        assert row.tolist() == [plain_conflict(x, y) for y in codes.tolist()]
        agree = AGREES.take(pair_codes(np.full(256, x, np.int8), codes))
        assert agree.tolist() == [x == y and x >= WALL for y in codes.tolist()]


def test_conflicts_of_sliced_grids_are_the_cell_by_cell_rule():
    """Overlaps are slices of larger maps (not contiguous): the table reads them as they are."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        a = rng.integers(-3, 16, size=(12, 15)).astype(np.int8)
        b = rng.integers(-3, 16, size=(9, 11)).astype(np.int8)
        sub_a, sub_b = a[2:9, 3:13:2], b[1:8, 0:10:2]
        got = conflicts(sub_a, sub_b)
        want = [
            [plain_conflict(x, y) for x, y in zip(ra, rb)]
            for ra, rb in zip(sub_a.tolist(), sub_b.tolist())
        ]
        assert got.shape == sub_a.shape and got.tolist() == want
