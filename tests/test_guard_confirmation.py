"""The guard merges only placements that later observations confirmed (``core/confirmation.py``)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from cslam_game import SimConfig, Simulation
from cslam_game.core.confirmation import (
    EVIDENCE_BITS,
    Confirmations,
    fresh_bits,
    surprisal,
    waiting,
)
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.mapfile import perfect_maze
from cslam_game.core.overlap import agreeing_codes

KEY = ((0, 3), (5,), 0, (2, -1))
#: a maze's worth of values: walls half the cells, landmark value 3 an eighth, value 9 a
#: sixty-fourth (the rest value 0): a chance agreement weighs 1, 3 and 6 bits
COUNTS = np.array([32, 23, 0, 0, 8, 0, 0, 0, 0, 0, 1])  # index: code - WALL
TOTAL = COUNTS.sum()


def agreeing(walls=0, threes=0, nines=0) -> np.ndarray:
    """An overlap's agreeing cells per code (index code - WALL)."""
    codes = np.zeros(11, np.intp)
    codes[0], codes[4], codes[10] = walls, threes, nines
    return codes


def weights() -> np.ndarray:
    return surprisal(COUNTS)


def test_a_chance_agreement_weighs_minus_log2_of_its_values_share():
    bits = surprisal(COUNTS[:5], COUNTS[5:] * 0, np.pad(COUNTS[5:], (5, 0)))  # pooled
    assert TOTAL == 64
    assert bits[[0, 4, 10]].tolist() == pytest.approx([1.0, 3.0, 6.0])
    assert bits[1] == pytest.approx(math.log2(64 / 23))
    assert bits[2] == 0  # a code no map holds


def test_a_first_acceptance_only_records_the_placement():
    book = Confirmations()
    assert not book.confirmed(KEY, 7, agreeing(walls=40), weights)
    step, codes = book.first[KEY]
    assert step == 7 and codes.tolist() == agreeing(walls=40).tolist()


def test_the_same_step_is_no_confirmation_even_with_more_agreement():
    """A pass after a merge in the same step sees the same observations."""
    book = Confirmations()
    book.confirmed(KEY, 7, agreeing(walls=40), weights)
    assert not book.confirmed(KEY, 7, agreeing(walls=40, nines=5), weights)


def test_a_later_step_confirms_once_the_new_agreeing_cells_weigh_enough():
    """Walls weigh ~1 bit here: six new ones fall short of log2(99) = 6.63 bits, seven
    reach it; one rare value (6 bits) and one wall do too."""
    wall_bits = math.log2(TOTAL / 32)
    need = math.ceil(EVIDENCE_BITS / wall_bits)
    book = Confirmations()
    book.confirmed(KEY, 7, agreeing(walls=40), weights)
    assert not book.confirmed(KEY, 8, agreeing(walls=40), weights)  # nothing new
    assert not book.confirmed(KEY, 9, agreeing(walls=40 + need - 1), weights)
    assert book.confirmed(KEY, 10, agreeing(walls=40 + need), weights)
    assert book.first[KEY][0] == 7  # always weighed against the first acceptance
    rare = Confirmations()
    rare.confirmed(KEY, 7, agreeing(walls=40), weights)
    assert not rare.confirmed(KEY, 8, agreeing(walls=40, nines=1), weights)  # 6.0 bits
    assert rare.confirmed(KEY, 9, agreeing(walls=41, nines=1), weights)  # 7.0


def test_fresh_bits_count_only_cells_that_came_to_agree():
    then, now = agreeing(walls=5, threes=2), agreeing(walls=7, threes=1, nines=1)
    expected = 2 * math.log2(TOTAL / 32) + math.log2(TOTAL / 1)  # a three no longer agrees
    assert fresh_bits(now, then, weights()) == pytest.approx(expected)


def test_the_overlaps_agreeing_cells_are_counted_per_code():
    a = LocalMap(np.array([[WALL, 3, 9], [YELLOW, WALL, UNKNOWN]], np.int8), (0, 0))
    b = LocalMap(np.array([[3, 9, WALL], [WALL, WALL, 4]], np.int8), (0, 0))
    # B one column right of A: overlap A[:, 1:] against B[:, :2]
    codes = agreeing_codes(a, b, (0, 1))
    naive = Counter(
        int(x) for x, y in zip(a.grid[:, 1:].ravel(), b.grid[:, :2].ravel()) if x == y and x >= WALL
    )
    assert (
        {k + WALL: int(n) for k, n in enumerate(codes) if n} == dict(naive) == {3: 1, 9: 1, WALL: 1}
    )


def test_placements_of_groups_that_changed_are_forgotten():
    book = Confirmations()
    book.confirmed(KEY, 7, agreeing(walls=40), weights)
    other = ((1,), (2,), 0, (0, 0))
    book.confirmed(other, 7, agreeing(walls=30), weights)
    book.keep_only({(1,), (2,), (5,)}, step=8)  # robots 0 and 3 merged into a new group
    assert list(book.first) == [other]
    assert [(step, key, codes is None) for step, key, codes in book.log] == [
        (7, KEY, False), (7, other, False), (8, KEY, True),
    ]  # fmt: skip
    # the log tells what waited at any point: KEY until its drop, ``other`` still
    assert [key for key, _, _ in waiting(book.log, 2, KEY[:2])] == [KEY]
    assert waiting(book.log, 3, KEY[:2]) == []
    assert [(key, step) for key, step, _ in waiting(book.log, 3, other[:2])] == [(other, 7)]


def test_waits_answers_what_confirmed_would_and_records_nothing():
    book = Confirmations()
    assert not book.waits(KEY, 7, agreeing(walls=40), weights)  # never accepted: not waiting
    assert book.first == {} and book.log == []
    book.confirmed(KEY, 7, agreeing(walls=40), weights)
    need = math.ceil(EVIDENCE_BITS)  # walls weigh 1 bit each
    assert book.waits(KEY, 8, agreeing(walls=40 + need - 1), weights)
    assert not book.waits(KEY, 8, agreeing(walls=40 + need), weights)  # it would merge
    assert len(book.log) == 1 and book.first[KEY][0] == 7


def test_skipping_the_family_for_waiting_placements_leaves_whole_runs_as_they_were(monkeypatch):
    """Guarded runs where later candidates wait for confirmation: the same steps, merges,
    refusals, counters and maps as runs that weigh every one against the other maps."""
    from cslam_game.core import guard_proposal

    configs = [
        SimConfig(map="maze61", robots=16, strategy="coordinated", merge_guard=True, seed=0),
        SimConfig(map="map2", robots=6, strategy="coordinated", merge_guard=True, ws=3, seed=1),
    ]
    accepted = guard_proposal.GuardProposer._accepted
    waited = Counter()

    def counting(self, ga, gb, b_map, turn, verdict):
        waited[id(self.sim)] += verdict.waiting
        return accepted(self, ga, gb, b_map, turn, verdict)

    monkeypatch.setattr(guard_proposal.GuardProposer, "_accepted", counting)
    for config in configs:
        runs = []
        for skip in (True, False):
            sim = Simulation(config)
            if not skip:
                sim.proposer._waits = lambda *args: None
            result = sim.run()
            maps = [(g.members, g.map.origin, g.map.grid.tobytes()) for g in sim.groups]
            runs.append((result.to_dict() | {"elapsed_s": 0, "match_s": 0}, maps, sim.refusals))
            assert (waited[id(sim)] > 0) == skip  # the shortcut was taken, and only there
        assert runs[0] == runs[1]


def test_confirmed_merges_on_a_perfect_maze_with_forty_robots_are_all_right():
    """The run where the pair-only guard merges wrongly (``test_guard_family_rival``):
    waiting for confirmation alone (no rivals from other maps) merges only right."""
    config = SimConfig(map=perfect_maze(33, 2), robots=40, seed=1, ap=80, merge_guard=True)
    sim = Simulation(config)
    sim.proposer.other_maps = lambda ga, gb: (None, [])
    result = sim.run()
    assert len(result.merges) == 39 and all(m.correct for m in result.merges)
    assert result.undone_merges == 0 and result.explored
