"""The guard merges only placements that later observations confirmed (``core/confirmation.py``)."""

from __future__ import annotations

from cslam_game import SimConfig, Simulation
from cslam_game.core.confirmation import Confirmations
from cslam_game.core.mapfile import perfect_maze

KEY = ((0, 3), (5,), 0, (2, -1))


def test_a_first_acceptance_only_records_the_placement():
    book = Confirmations()
    assert not book.confirmed(KEY, step=7, agree=40)
    assert book.first[KEY] == (7, 40)


def test_the_same_step_is_no_confirmation_even_with_more_agreement():
    """A pass after a merge in the same step sees the same observations."""
    book = Confirmations()
    book.confirmed(KEY, step=7, agree=40)
    assert not book.confirmed(KEY, step=7, agree=45)


def test_a_later_step_confirms_only_when_the_overlap_gained_agreeing_cells():
    book = Confirmations()
    book.confirmed(KEY, step=7, agree=40)
    assert not book.confirmed(KEY, step=8, agree=40)  # nothing new fell into the overlap
    assert not book.confirmed(KEY, step=9, agree=40)
    assert book.confirmed(KEY, step=10, agree=41)  # compared with the first acceptance
    assert book.first[KEY] == (7, 40)


def test_placements_of_groups_that_changed_are_forgotten():
    book = Confirmations()
    book.confirmed(KEY, step=7, agree=40)
    other = ((1,), (2,), 0, (0, 0))
    book.confirmed(other, step=7, agree=30)
    book.keep_only({(1,), (2,), (5,)})  # robots 0 and 3 merged into a new group
    assert list(book.first) == [other]


def test_confirmed_merges_on_a_perfect_maze_with_forty_robots_are_all_right():
    """The run where the pair-only guard merges wrongly (``test_guard_family_rival``):
    waiting for confirmation alone (no rivals from other maps) merges only right."""
    config = SimConfig(map=perfect_maze(33, 2), robots=40, seed=1, ap=80, merge_guard=True)
    sim = Simulation(config)
    sim.proposer.other_maps = lambda ga, gb: (None, [])
    result = sim.run()
    assert len(result.merges) == 39 and all(m.correct for m in result.merges)
    assert result.undone_merges == 0 and result.explored
