"""The match inspector's verdicts (core/inspection.py) on hand-made pairs and on a real run."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from cslam_game.config import SimConfig
from cslam_game.core import confirmation
from cslam_game.core import inspection as ins
from cslam_game.core.local_map import WALL, YELLOW, LocalMap
from cslam_game.core.result import MergeRecord, RefusalRecord
from cslam_game.core.simulation import Simulation

W = WALL
#: A: three rows of distinct values over a row of walls; frame = array (origin 0, 0)
A_GRID = [
    [1, 2, 3, 4, 5],
    [6, 7, 8, 0, 1],
    [2, 3, 4, 5, 6],
    [W, W, W, W, W],
]
#: B: its columns 0-2 are A's columns 2-4 (rows 0-2); its row 3 is free where A has walls
B_GRID = [
    [3, 4, 5, 9, 9],
    [8, 0, 1, 9, 9],
    [4, 5, 6, 9, 9],
    [7, 7, 7, 9, 9],
]
MEMBERS = ((1,), (2,))


def maps(b_grid=B_GRID) -> tuple[LocalMap, LocalMap]:
    return LocalMap(np.array(A_GRID), (0, 0)), LocalMap(np.array(b_grid), (0, 0))


def judge(a, b, **kw):
    args = dict(robots=(1, 2), members=MEMBERS, ws=3, ap=80.0)
    args.update(kw)
    return ins.judge(a, b, **args)


def test_a_conflicting_overlap_is_refused_with_its_cells():
    got = judge(*maps())
    assert got.verdict == ins.REFUSED
    assert got.percent == 100.0 and got.offset == (0, 2)  # B's column 0 lies on A's column 2
    # the overlap is A's columns 2-4 over B's 0-2; row 3: A's walls under B's free 7s
    assert got.conflicts == ((3, 2), (3, 3), (3, 4)) and got.conflict_count == 3
    assert got.counts == {ins.AGREE: 9, ins.DISAGREE: 0, ins.UNINFORMATIVE: 0}
    assert "3 conflicting cells" in got.words


def test_below_ap_counts_agreeing_disagreeing_and_uninformative_cells():
    b = [row[:] for row in B_GRID]
    b[1][1] = 9  # disagrees with A's 0
    b[0][0] = YELLOW  # tells nothing
    got = judge(*maps(b), ap=90.0)
    assert got.verdict == ins.BELOW_AP
    assert got.counts == {ins.AGREE: 7, ins.DISAGREE: 1, ins.UNINFORMATIVE: 1}
    assert got.percent == 100 * 7 / 9
    assert got.cells[1, 1] == ins.DISAGREE and got.cells[0, 0] == ins.UNINFORMATIVE
    assert "below AP" in got.words and "78 %" in got.words


def test_without_conflict_the_pair_reaches_ap():
    b = [row[:] for row in B_GRID]
    b[3] = [W, W, W, 9, 9]  # B's fourth row now agrees with A's walls
    got = judge(*maps(b))
    assert got.verdict == ins.REACHES_AP and got.conflict_count == 0


def test_with_the_guard_a_clean_pair_waits_for_its_confirmation_in_bits():
    """The placement at offset (0, 2) was accepted at step 5 with only B's top row
    agreeing; since then rows 1-3 came to agree: the inspector weighs them as the
    guard does, each value by -log2 of its share of both maps' informative cells."""
    b = [row[:] for row in B_GRID]
    b[3] = [W, W, W, 9, 9]
    a, bk = maps(b)
    then = np.bincount(np.array([3, 4, 5]) - WALL)  # the top row agreed then
    log = [(5, ((0,), (1,), 0, (0, 2)), then)]
    got = judge(a, bk, confirmations=(log, 1))
    assert got.verdict == ins.CONFIRMING
    values = [v for grid in (A_GRID, b) for row in grid for v in row]  # all informative
    share = {v: values.count(v) / len(values) for v in set(values)}
    fresh = [8, 0, 1, 4, 5, 6, W, W, W]  # rows 1-3 of the overlap
    bits = sum(-np.log2(share[v]) for v in fresh)
    assert "accepted by the guard at step 5" in got.words
    assert f"weigh {confirmation.EVIDENCE_BITS:.1f} bits ({bits:.1f} so far)" in got.words
    # before the record was made (count 0), or once it was dropped, nothing waits
    assert (
        "merges it once new observations confirm it" in judge(a, bk, confirmations=(log, 0)).words
    )
    log.append((6, ((0,), (1,), 0, (0, 2)), None))
    assert "merges it once" in judge(a, bk, confirmations=(log, 2)).words
    other = [(5, ((0,), (1,), 0, (1, 1)), then)]
    assert "another placement (offset (1, 1)" in judge(a, bk, confirmations=(other, 1)).words


def test_a_guarded_run_shows_its_waiting_placements():
    """In a real guarded run, some step has a pair waiting; the inspector says so with the
    step the guard first accepted it."""
    sim = Simulation(SimConfig(map="map1", robots=5, seed=0, merge_guard=True))
    while not sim.finished:
        sim.step()
        first = sim.proposer.confirmations.first
        for (ma, mb, turn, offset), (step, _) in first.items():
            got = ins.inspect_pair(sim, ma[0] + 1, mb[0] + 1)
            if got.verdict == ins.CONFIRMING and (got.turn, got.offset) == (turn, offset):
                assert f"at step {step}:" in got.words
                return
    raise AssertionError("no step had a placement waiting for its confirmation")


def test_out_of_range_and_lost_come_before_the_match():
    a, b = maps()
    assert judge(a, b, in_range=False).verdict == ins.OUT_OF_RANGE
    assert judge(a, b, lost=True).verdict == ins.LOST
    assert judge(a, b, in_range=False).percent == 100.0  # the match is still shown


def test_the_guards_reason_is_the_verdict():
    a, b = maps()
    rec = RefusalRecord(
        step=4, robots=(1, 2), members=MEMBERS, percent=100.0, offset=(0, 2), rotation=None,
        conflicts=0, cells=(), window_a=(0, 2), window_b=(0, 0), reason="ambiguous",
    )  # fmt: skip
    got = judge(a, b, refusals=[rec])
    assert got.verdict == ins.GUARDED and "ambiguous" in got.words and got.refusal is rec


def test_too_small_maps_wait():
    a = LocalMap(np.zeros((2, 2), dtype=np.int8), (0, 0))
    assert judge(a, a).verdict == ins.TOO_SMALL


def test_merged_names_the_merge_that_joined_the_robots():
    merges = [
        MergeRecord(3, (1, 2), 80.0, (0, 1), True, members=((1,), (2,))),
        MergeRecord(9, (1, 3), 84.0, (2, 1), False, members=((1, 2), (3,))),
    ]
    assert ins.joining_merge(merges, [], 2, 3) is merges[1]
    assert ins.joining_merge(merges, [], 1, 2) is merges[0]
    assert ins.joining_merge(merges, [1], 2, 3) is None  # undone
    got = ins.merged((2, 3), merges[1], 80.0, 5)
    assert got.verdict == ins.MERGED and "step 9" in got.words and "WRONG" in got.words


def test_a_real_refusal_is_seen_as_refused_at_its_alignment():
    sim = Simulation(SimConfig(map="map1", robots=5, seed=0))
    while not sim.refusals:
        sim.step()
    rec = sim.refusals[0]
    got = ins.inspect_pair(sim, *rec.robots)
    assert got.verdict == ins.REFUSED and got.offset == rec.offset
    assert got.conflict_count == rec.conflicts and got.percent == rec.percent
    steps = sim.step_count
    ins.inspect_pair(sim, *rec.robots)
    assert sim.step_count == steps and sim.refusals[0] is rec  # read only


def test_out_of_range_in_a_real_run():
    sim = Simulation(SimConfig(map="map1", robots=2, seed=0, comm_range=0))
    for _ in range(5):
        sim.step()
    assert ins.inspect_pair(sim, 1, 2).verdict in (ins.OUT_OF_RANGE, ins.TOO_SMALL)
    for _ in range(10):
        sim.step()
    assert ins.inspect_pair(sim, 1, 2).verdict == ins.OUT_OF_RANGE


def test_inspection_imports_without_pygame():
    code = "import sys, cslam_game.core.inspection; print('pygame' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr
