"""Matching stays within a memory bound at low AP, and long runs keep no dead maps.

At WS 8 and AP 28 most window pairs of two maze maps reach AP: listing them all
took 5.75 GB on maze61 with 16 robots. Pairs now stream in blocks and only the
best are kept (``pair_matching._Keeper``), so a step's peak stays small.
"""

from __future__ import annotations

import gc
import subprocess
import sys
import tracemalloc
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation
from cslam_game.core import confirmation, matching, pair_matching
from cslam_game.core.guard import candidates
from cslam_game.core.local_map import UNKNOWN, YELLOW, LocalMap
from cslam_game.core.matching import best_match, candidate_windows, required_agree
from cslam_game.core.pair_matching import PairMatcher, pairs_reaching
from tests.helpers import edit_and_match

#: traced bytes one step may allocate at its peak (the code before took 178 MB here)
STEP_PEAK = 40 * 2**20


#: the resource cliff in small: WS 8, AP 20, random headings on maze61 with 4 robots
LOW_AP = SimConfig(map="maze61", robots=4, ws=8, ap=20, headings="random", seed=1)


def traced_steps(sim: Simulation, steps: int, collector: bool = True) -> tuple[int, int]:
    """(largest traced peak of one step, bytes held after the last) over ``steps`` steps;
    ``collector=False`` runs them with Python's cyclic garbage collector off."""
    if not collector:
        gc.disable()
    tracemalloc.start()
    try:
        peak = 0
        for _ in range(steps):
            tracemalloc.reset_peak()
            sim.step()
            peak = max(peak, tracemalloc.get_traced_memory()[1])
        return peak, tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
        gc.enable()


def test_a_low_ap_run_with_random_headings_stays_within_a_memory_bound():
    """150 steps of ``LOW_AP``. Before streaming, a step's peak grew with the listed
    pairs to 178 MB."""
    sim = Simulation(LOW_AP)
    peak, held = traced_steps(sim, 150)
    assert sim.step_count == 150 and len(sim.groups) > 1  # still matching unmerged maps
    assert peak < STEP_PEAK, f"a step peaked at {peak / 2**20:.0f} MB"
    assert held < STEP_PEAK


#: peak resident memory of the whole command below (it took 5.75 GB before streaming;
#: about 90 MB now, of which ~40 MB are the interpreter and numpy)
COMMAND_RSS = 512 * 2**20

#: the issue's command, run whole in a child process that reports its own peak RSS in KiB:
#: the kernel's high-water mark of its address space (``VmHWM``; ``ru_maxrss`` would
#: count the forking test process too, whose pages the child held before its exec)
_MEASURED = """
import sys
from cslam_game.cli import main
code = main(["run", "--map", "maze61", "--ws", "8", "--ap", "28", "--robots", "16",
             "--headings", "random", "--quiet"])
with open("/proc/self/status") as status:
    print(next(line.split()[1] for line in status if line.startswith("VmHWM")), file=sys.stderr)
sys.exit(code)
"""


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads Linux's VmHWM")
def test_the_low_ap_random_heading_command_runs_whole_within_a_resident_memory_bound():
    """``cslam run --map maze61 --ws 8 --ap 28 --robots 16 --headings random`` (inside the
    game's sliders) to its end: exit 0 and a peak RSS far below the 5.75 GB it took."""
    done = subprocess.run(
        [sys.executable, "-c", _MEASURED], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert "steps" in done.stdout  # the summary was printed
    peak_kib = int(done.stderr.strip().splitlines()[-1])
    assert peak_kib * 1024 < COMMAND_RSS, f"peak RSS {peak_kib // 1024} MB"


def test_the_guard_at_low_ap_frees_old_map_versions_without_the_cyclic_collector():
    """100 steps of ``LOW_AP`` with the merge guard and the cyclic garbage collector off:
    a map version's caches (turned windows, one-hot encodings) must go when the version
    does. A cache entry that referred back to its windows kept 116 MB after 150 steps
    until a collection ran (15 MB once freed)."""
    sim = Simulation(LOW_AP.replace(merge_guard=True))
    peak, held = traced_steps(sim, 100, collector=False)
    assert sim.step_count == 100 and len(sim.groups) > 1 and sim.refusals  # the guard works
    assert peak < STEP_PEAK, f"a step peaked at {peak / 2**20:.0f} MB"
    assert held < STEP_PEAK


def test_caches_hold_only_the_live_maps_after_undone_merges(monkeypatch):
    """The merge guard undoes merges and replaces maps: their windows, turned copies and
    value counts must go with them, or a long run keeps every map it ever had. (A
    weaker confirmation, one fresh agreeing cell, so the guard merges wrongly and undoes.)"""
    monkeypatch.setattr(confirmation, "EVIDENCE_BITS", 0.0)
    for seed in range(3):
        config = SimConfig(map="map1", robots=6, ws=3, ap=50, merge_guard=True, seed=seed)
        sim = Simulation(config)
        while not sim.finished:
            sim.step()
            live = {g.map.uid for g in sim.groups}
            assert set(sim._window_cache) <= live
            assert {uid for uid, _ in sim._turn_cache._maps} <= live
            assert set(sim.proposer.value_counts) <= live
        if sim.undone:
            return
    raise AssertionError("no run undid a merge: the test proves nothing")


def test_streamed_guard_pairs_give_the_guard_the_same_candidates(monkeypatch):
    """``pairs_reaching`` thins a long list to each translation's best pair: the guard's
    ``candidates`` are those of the full list."""
    rng = np.random.default_rng(5)
    codes = np.array([UNKNOWN, YELLOW, -1, -1, 0, 1, 2], np.int8)
    a = LocalMap(rng.choice(codes, size=(14, 13)), (3, 2))
    b = LocalMap(rng.choice(codes, size=(12, 15)), (1, 4))
    ws, need = 3, 2
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    every = pairs_reaching(a, b, wa, wb, need)
    assert len(every) > 2000  # every pair, unthinned
    monkeypatch.setattr(pair_matching, "MAX_KEPT", 50)
    monkeypatch.setattr(matching, "DIRECT_CELLS", 0)  # blocks of the bound's path
    thinned = pair_matching.pairs_reaching(a, b, wa, wb, need)
    assert len(thinned) < len(every)
    assert np.array_equal(candidates(thinned), candidates(every))


@settings(max_examples=25, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(2, 4),
    st.sampled_from([20, 50, 90]),
    st.booleans(),
    st.sampled_from([(1, 1), (1, 3), (256, 10**6)]),
)
def test_streamed_thinned_lists_track_the_reference(seed, ws, ap, every, thin):
    """Random edits of two maps; pairs stream in blocks of one row and the list is
    thinned (and, with ``MAX_TIES`` 1 or 3, cut to each turn's first best) after every
    block: each answer must still be the plain loops'."""
    thin_min, ties = thin
    rng = np.random.default_rng(seed)
    need = required_agree(ap, ws)
    thinning = dict(INCREMENTAL_MIN=0, MAX_KEPT=2, TOPS=1, MAX_TIES=ties, THIN_MIN=thin_min)
    with (
        mock.patch.multiple(pair_matching, **thinning),
        mock.patch.multiple(matching, BLOCK=1, DIRECT_CELLS=0),  # one window of A per block
    ):
        got, (a, b) = edit_and_match(
            PairMatcher(ws, need, every), rng, ws, need, 10, (ws + 2, ws + 3), full=False
        )
    assert best_match(a.grid, b.grid, ws, need) == got
