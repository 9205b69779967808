import numpy as np
import pytest

from cslam_game.core import landmarks
from tests.helpers import THESIS, world


@pytest.mark.parametrize("mask", range(16))
def test_thesis_table_every_mask(mask):
    assert landmarks.table("thesis")[mask] == THESIS.get(mask, 0)


@pytest.mark.parametrize("mask", range(16))
def test_mask16_table_every_mask(mask):
    assert landmarks.table("mask16")[mask] == mask


def test_thesis_named_examples():
    t = landmarks.table("thesis")
    assert t[landmarks.open_mask(False, True, True, True)] == 1  # open E, W, S (Fig. 4.3a)
    assert t[landmarks.open_mask(True, False, True, True)] == 2  # open N, W, S (Fig. 4.3b)
    assert t[landmarks.open_mask(True, True, True, True)] == 9  # crossing (Fig. 4.3c)
    assert t[landmarks.open_mask(True, False, True, False)] == 0  # straight N-S
    assert t[landmarks.open_mask(False, False, True, False)] == 0  # dead end


def test_unknown_table_refused():
    with pytest.raises(ValueError, match="unknown landmark table"):
        landmarks.table("nope")


@pytest.mark.parametrize("name", ["thesis", "mask16"])
@pytest.mark.parametrize("turns", [1, 2, 3])
def test_rotation_is_exact_for_every_mask(name, turns):
    values = landmarks.table(name)
    rot = landmarks.rotation_table(name, turns)
    for mask in range(16):
        assert rot[values[mask]] == values[landmarks.rotate_mask_cw(mask, turns)]


def test_true_landmarks_matches_hand_truth():
    w = world("""
        #####
        #...#
        #.#.#
        #...#
        ##.##
    """)
    values = landmarks.true_landmarks(w.free, "thesis")
    from tests.helpers import truth_code

    expected = np.array([[truth_code(w, r, c) for c in range(5)] for r in range(5)])
    assert (values == expected).all()
    assert values[3, 2] == 1  # open E, W, S
