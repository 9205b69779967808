"""The merge guard with random headings (issue 12): turns in the merge tree, undo, ambiguity."""

import numpy as np
import pytest

from cslam_game import SimConfig, Simulation
from cslam_game.core import confirmation, guard
from cslam_game.core.directions import DIRECTIONS
from cslam_game.core.landmarks import table
from cslam_game.core.local_map import LocalMap
from cslam_game.core.matching import candidate_windows, required_agree
from cslam_game.core.merging import merge
from cslam_game.core.pair_matching import pairs_reaching
from cslam_game.core.rotation import turn_pos, turned_map
from cslam_game.core.sensing import sense
from tests.helpers import assert_map_matches_truth, kernel, world

RING = world("""
    #########
    #.......#
    #.#####.#
    #.......#
    #########
""")


def explored(w, cells, anchor, turn=0):
    """The map of a robot that visited ``cells`` (true), in its frame at ``anchor`` turned."""
    local = LocalMap.initial()
    for r, c in cells:
        frame = turn_pos((r - anchor[0], c - anchor[1]), -turn)
        sense(w, (r, c), local, frame, table("thesis"), turn)
    return local


def test_the_guard_refuses_a_match_that_another_turn_fits_as_well():
    """The ring is the same turned 180 degrees: the true place and the turned one tie."""
    cells = [(r, c) for r, c in RING.free_list()]
    a = explored(RING, cells, (1, 1))
    b = explored(RING, cells, (3, 7))  # the same ring, seen from the opposite corner
    ws, need = 3, required_agree(80, 3)
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    pairs = pairs_reaching(a, b, wa, wb, need)
    alone = guard.choose(a, b, ws, pairs)
    assert alone.offset == (2, 6)  # one turn only: the true offset, start (3, 7) - (1, 1)
    turned = turned_map(b, "thesis", 2)
    assert guard.best_clean(a, turned) == guard.best_clean(a, b)  # a perfect fit turned too
    both = guard.choose(a, b, ws, pairs, rivals=lambda: guard.best_clean(a, turned))
    assert both.offset is None and both.first_refused[-1] == "ambiguous"


def test_pairs_reaching_lists_every_window_pair_reaching_need():
    a = explored(RING, RING.free_list()[:9], (1, 1))
    b = explored(RING, RING.free_list()[5:], (1, 6), turn=1)
    ws, need = 3, 6
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    got = {tuple(row) for row in pairs_reaching(a, b, wa, wb, need).tolist()}
    expected = set()
    for i in range(len(wa.rows)):
        for j in range(len(wb.rows)):
            x, y = wa.cells[i], wb.cells[j]
            agree = int(np.count_nonzero((x == y) & (x >= -1)))  # walls and landmarks agree
            if agree >= need:
                ra, ca = wa.rows[i] - a.origin[0], wa.cols[i] - a.origin[1]
                rb, cb = wb.rows[j] - b.origin[0], wb.cols[j] - b.origin[1]
                expected.add((int(ra), int(ca), int(rb), int(cb), agree))
    assert got == expected and got


def random_two(seed_from=0):
    """A two-robot, random-heading, guarded run whose two robots face different ways."""
    for seed in range(seed_from, seed_from + 50):
        sim = Simulation(
            SimConfig(map="map1", robots=2, seed=seed, ap=100, headings="random", merge_guard=True)
        )
        if sim.robots[0].turn != sim.robots[1].turn and len(sim.groups) == 2:
            return sim
    raise AssertionError("no seed with two headings")


def force_wrong_turn_merge(sim):
    """Merge B into A at a wrong turn (and so a wrong place) that does not conflict yet."""
    ga, gb = sim.groups
    true_offset, true_turn = sim.true_alignment(ga, gb)
    for turn in (t for t in (1, 2, 3, 0) if t != true_turn):
        b_turned = turned_map(gb.map, "thesis", turn)
        for r in range(-2, 3):
            for c in range(-2, 3):
                if merge(ga.map, b_turned, (r, c)) is not None:
                    assert sim.merge_groups(ga, gb, (r, c), agree=0, turn=turn)
                    return turn
    raise AssertionError("no wrong turn fits")


def assert_poses_are_true(sim):
    """Every robot's frame pose and heading, carried to the truth by its group's frame."""
    for group in sim.groups:
        key = sim.robots[group.key]
        for robot in (sim.robots[i] for i in group.members):
            assert robot.turn == key.turn  # one frame per group
            true = np.add(key.start, turn_pos(robot.frame_pos, key.turn))
            assert tuple(true.tolist()) == robot.pos
            if len(robot.trail) > 1:  # the heading is the last successful move's direction
                move = tuple(np.subtract(robot.trail[-1], robot.trail[-2]).tolist())
                assert DIRECTIONS[robot.true_heading] == move


def test_a_wrong_turn_merge_is_undone_and_both_frames_restored_exactly():
    sim = random_two()
    own_before = [(r.own_pos, r.own_turn) for r in sim.robots]
    turn = force_wrong_turn_merge(sim)
    assert len(sim.groups) == 1 and not sim.merges[0].correct and turn != 0
    while not sim.finished and not sim.undone:
        sim.step()
    assert sim.undone and sim.undone[0][0] == 0
    assert len(sim.groups) == 2
    for robot, (_, own_turn) in zip(sim.robots, own_before):
        # alone again: the robot's frame is its own frame, exactly
        assert robot.frame_pos == robot.own_pos and robot.turn == robot.own_turn == own_turn
        np.testing.assert_array_equal(sim.group_of(robot.index).map.grid, robot.own.grid)
    assert_poses_are_true(sim)
    result = sim.run()
    assert result.explored and result.map_accuracy == 1.0
    assert_poses_are_true(sim)


def test_own_maps_are_true_in_their_turned_frames():
    sim = Simulation(SimConfig(map="map2", robots=4, seed=1, ap=60, headings="random",
                               merge_guard=True))  # fmt: skip
    for _ in range(30):
        sim.step()
    for robot in sim.robots:  # turned to true north, each own map is the truth
        assert_map_matches_truth(turned_map(robot.own, "thesis", robot.own_turn), robot.start,
                                 sim.world)  # fmt: skip


@pytest.mark.parametrize("ap", [60, 80])
def test_guard_with_random_headings_leaves_no_wrong_final_map(ap):
    for mapname in ("map1", "map3", "rooms1"):
        for seed in range(3):
            config = SimConfig(map=mapname, robots=5, seed=seed, ap=ap, merge_guard=True,
                               headings="random")  # fmt: skip
            sim = Simulation(config)
            result = sim.run()
            assert result.explored and result.map_accuracy == 1.0, (mapname, seed)
            undone = {index for index, _ in result.undone}
            if all(m.correct for i, m in enumerate(result.merges) if i not in undone):
                assert_poses_are_true(sim)


@pytest.mark.parametrize("seed", [2, 4])  # seeds with an undo that leaves only right merges
def test_undo_across_turns_along_a_run(seed, monkeypatch):
    """A run with undone merges: after each undo, every group of correct merges is true.
    (A weaker guard so it undoes: half a window of overlap, one fresh agreeing cell a
    confirmation.)"""
    monkeypatch.setattr(confirmation, "EVIDENCE_BITS", 0.0)
    config = SimConfig(
        map="map1",
        robots=5,
        seed=seed,
        ap=60,
        merge_guard=True,
        headings="random",
        guard_overlap=0.5,
    )  # fmt: skip  (more undoing)
    sim = Simulation(config)
    checked = 0
    while not sim.finished:
        sim.step()
        if sim.undone and sim.undone[-1][1] == sim.step_count:
            undone = {index for index, _ in sim.undone}
            if all(m.correct for i, m in enumerate(sim.merges) if i not in undone):
                assert_poses_are_true(sim)
                checked += 1
    assert sim.undone and checked
    assert any(m.rotation != 0 for m in sim.merges)  # merges across turns
    assert sim.result().map_accuracy == 1.0


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "compiled"])
def test_clean_agreement_is_the_correlations_value_at_every_offset(compiled):
    """The guard's slice count (numpy's tables, or the compiled loop) equals the FFT
    correlations, conflicts included."""
    with kernel("clean_overlap", compiled):
        _clean_agreement_is_the_correlations_value()


def _clean_agreement_is_the_correlations_value():
    cells = RING.free_list()
    a = explored(RING, cells[:12], (1, 1))
    b = explored(RING, cells[6:], (1, 7))
    agree, conflicts = guard.overlap_evidence(a.grid, b.grid)
    h, w = agree.shape
    seen = set()
    for dr in range(-8, 9):
        for dc in range(-12, 13):
            at_, al, ab, ar = a.frame_bounds()
            bt, bl, bb, br = b.frame_bounds()
            if max(at_, bt + dr) >= min(ab, bb + dr) or max(al, bl + dc) >= min(ar, br + dc):
                continue  # no overlap: the correlations hold no entry for this offset
            shift = (dr + a.origin[0] - b.origin[0], dc + a.origin[1] - b.origin[1])
            at = (shift[0] % h, shift[1] % w)
            expected = -1 if conflicts[at] else int(agree[at])
            assert guard.clean_agreement(a, b, (dr, dc)) == expected, (dr, dc)
            seen.add(expected > 0)
    assert seen == {True, False}


def test_a_match_no_larger_than_its_window_waits_for_the_overlap_to_grow():
    """One window reaching AP is not enough: the overlap must hold 1.5 windows' worth."""
    cells = RING.free_list()
    a = explored(RING, cells, (1, 1))
    b = explored(RING, [(1, 1), (1, 2), (1, 3)], (1, 1))  # a short stretch: a small overlap
    ws, need = 3, required_agree(60, 3)
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    pairs = pairs_reaching(a, b, wa, wb, need)
    agree = guard.clean_agreement(a, b, (0, 0))
    assert ws * ws <= agree < 1.5 * ws * ws  # more than a window, less than 1.5 windows
    assert guard.choose(a, b, ws, pairs, min_overlap=0.5).offset == (0, 0)
    verdict = guard.choose(a, b, ws, pairs, min_overlap=SimConfig().guard_overlap)
    assert verdict.offset is None and verdict.first_refused[-1] == "thin"
