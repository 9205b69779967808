import numpy as np

from cslam_game.core.landmarks import table
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.sensing import sense
from tests.helpers import world

W = world("""
    #####
    #...#
    #.#.#
    #...#
    #####
""")


def test_initial_map_is_3x3_with_unknown_diagonals():
    local = LocalMap.initial()
    assert sense(W, (1, 2), local, (0, 0), table("thesis")) == 0
    expected = np.array(
        [
            [UNKNOWN, WALL, UNKNOWN],
            [YELLOW, 0, YELLOW],  # open E and W: a straight corridor has value 0
            [UNKNOWN, WALL, UNKNOWN],
        ]
    )
    assert local.grid.shape == (3, 3)
    assert (local.grid == expected).all()
    assert local.origin == (1, 1)
    assert local.yellow == 2


def test_corner_value_and_growth():
    local = LocalMap.initial()
    values = table("thesis")
    sense(W, (1, 1), local, (0, 0), values)  # corner open E and S -> 6
    assert local.get(0, 0) == 6
    sense(W, (2, 1), local, (1, 0), values)  # moved south: straight N-S
    assert local.grid.shape == (4, 3)
    assert local.get(1, 0) == 0
    assert local.get(2, 0) == YELLOW and local.get(1, -1) == WALL and local.get(1, 1) == WALL


def test_contradictions_are_overwritten_and_counted():
    local = LocalMap.initial()
    values = table("thesis")
    local.set(-1, 0, YELLOW)  # truly a wall
    local.set(0, 1, WALL)  # truly free
    local.set(0, 0, 9)  # wrong landmark for the robot's own cell
    assert sense(W, (1, 2), local, (0, 0), values) == 3
    assert local.get(-1, 0) == WALL and local.get(0, 1) == YELLOW and local.get(0, 0) == 0


def test_visited_neighbour_keeps_its_value():
    local = LocalMap.initial()
    values = table("thesis")
    sense(W, (1, 1), local, (0, 0), values)
    sense(W, (1, 2), local, (0, 1), values)
    assert local.get(0, 0) == 6  # not turned back to yellow
    assert local.yellow == int(np.count_nonzero(local.grid == YELLOW))


def test_around_reads_the_four_neighbours_then_the_cell_inside_and_at_the_edge():
    grid = np.arange(20, dtype=np.int8).reshape(4, 5)
    m = LocalMap(grid, (1, 1))
    for row in range(-2, 4):
        for col in range(-2, 5):
            expected = tuple(
                m.get(row + dr, col + dc) for dr, dc in [(-1, 0), (0, 1), (1, 0), (0, -1), (0, 0)]
            )
            assert m.around(row, col) == expected
