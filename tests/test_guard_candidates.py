"""The merge guard's fast paths give the verdicts of plain loops.

The guard ranks each translation's best window pair (``best_per_translation``),
skips offsets it already knows conflict (``Offsets``), keeps each translation's
best between proposals (``PairMatcher.pairs_above``) and the simulation reuses a
verdict while neither map changed. Each is checked here against a reference that
recomputes everything with loops, on random maps.
"""

from __future__ import annotations

import copy
from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation
from cslam_game.core import guard, pair_matching, translation_rank
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.matching import candidate_windows
from cslam_game.core.pair_matching import PairMatcher, TranslationBests, pairs_reaching
from cslam_game.core.rotation import TurnCache, turn_windows
from cslam_game.core.translation_rank import best_per_translation


def naive_best_per_translation(pairs: np.ndarray) -> list[list[int]]:
    """Rows sorted by (most agreeing, A window, B window); the first of each translation."""
    rows = sorted(pairs.tolist(), key=lambda r: (-r[4], r[0], r[1], r[2], r[3]))
    out, seen = [], set()
    for row in rows:
        shift = (row[0] - row[2], row[1] - row[3])
        if shift not in seen:
            seen.add(shift)
            out.append(row)
    return out


def random_pairs(rng: np.random.Generator, n: int, span: int) -> np.ndarray:
    corners = rng.integers(-span, span + 1, size=(3 * n + 4, 4))
    corners = np.unique(corners, axis=0)[:n]  # a window pair is listed once
    agree = rng.integers(3, 7, size=len(corners))
    return np.column_stack([corners, agree]).astype(np.intp)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 300), st.sampled_from([3, 40, 2**40]))
def test_each_translations_best_is_the_plain_sorts(seed, n, span):
    """Few rows (Python lists), many (packed keys) and huge spans (the lexsort fallback)."""
    pairs = random_pairs(np.random.default_rng(seed), n, span)
    got = best_per_translation(pairs)
    assert got.tolist() == naive_best_per_translation(pairs)
    assert best_per_translation(got) is got  # a ranked list is not ranked again


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(-50, 50), st.integers(-50, 50)), max_size=40))
def test_known_offsets_are_tested_like_a_set(offsets):
    known = guard.Offsets()
    for offset in offsets[::2]:
        known.add(offset)
    probe = np.array(offsets + [(0, 0), (-50, 50)], np.intp).reshape(-1, 2)
    held = known.holds(probe[:, 0], probe[:, 1])
    assert held.tolist() == [tuple(p) in set(offsets[::2]) for p in probe.tolist()]
    copied = copy.deepcopy(known)  # (a simulation may be copied whole)
    assert copied == known and copied.holds(probe[:, 0], probe[:, 1]).tolist() == held.tolist()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(-9, 9), st.integers(-9, 9)), min_size=1, max_size=30))
def test_unsettled_candidates_follow_the_known_conflicts(offsets):
    """The candidates not known to conflict, asked again and again of one list while
    conflicts are added: always what a plain set says; the same answer object while
    neither the list nor the set changed (kept, not recomputed)."""
    rows = np.array([(r + 20, c + 20, 20, 20, 5) for r, c in offsets], np.int32)
    known = guard.Offsets()
    for offset in offsets:
        known.add(offset)
        got = guard._unsettled(rows, known)
        plain = [k for k, (r, c) in enumerate(offsets) if (r, c) not in set(known)]
        assert got == plain
        assert guard._unsettled(rows, known) is got
        assert guard._unsettled(rows.copy(), known) == plain  # another list: computed


SMALL_OFFSETS = st.tuples(st.integers(-9, 9), st.integers(-9, 9))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(SMALL_OFFSETS, max_size=8), max_size=8))
def test_known_offsets_merged_batch_after_batch_hold_each_offset_once(batches):
    """Offsets added between reads (some again) are merged into the sorted keys: the set
    reads as the plain set of everything added, each offset once; merged in plain
    Python (small sets) or by numpy (``SMALL_SET`` 0: every merge)."""
    old = guard.SMALL_SET
    try:
        for small in (old, 0):
            guard.SMALL_SET = small
            known, plain = guard.Offsets(), set()
            for batch in batches:
                for offset in batch:
                    known.add(offset)
                    plain.add(offset)
                assert len(known) == len(plain) and list(known) == sorted(plain)
                probe = np.array(batch + [(9, 9)], np.intp).reshape(-1, 2)
                held = known.holds(probe[:, 0], probe[:, 1]).tolist()
                assert held == [tuple(o) in plain for o in probe.tolist()]
    finally:
        guard.SMALL_SET = old


def test_known_offsets_cost_about_eight_bytes_each():
    """A swarm's pairs know millions of conflicting offsets: 200,000 of them held (and
    tested) in well under the ~26 MB a Python set of tuples takes."""
    import tracemalloc

    rng = np.random.default_rng(3)
    offsets = {tuple(o) for o in rng.integers(-3000, 3000, (200_000, 2)).tolist()}
    tracemalloc.start()
    known = guard.Offsets()
    for offset in offsets:
        known.add(offset)
    probe = np.array(sorted(offsets)[:1000], np.int64)
    assert known.holds(probe[:, 0], probe[:, 1]).all() and len(known) == len(offsets)
    held, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert held < 4 * 2**20, held
    assert set(known) == offsets


def random_map(rng: np.random.Generator, shape) -> LocalMap:
    codes = np.array([UNKNOWN, WALL, WALL, YELLOW, 0, 1, 2], np.int8)
    grid = codes[rng.integers(0, len(codes), size=shape)]
    return LocalMap(grid, (int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))))


def related_maps(rng: np.random.Generator) -> tuple[LocalMap, LocalMap]:
    """Two maps, often B a partly hidden piece of A (so some translations fit)."""
    a = random_map(rng, tuple(rng.integers(4, 10, size=2)))
    h, w = a.shape
    if rng.random() < 0.3:
        return a, random_map(rng, tuple(rng.integers(4, 10, size=2)))
    top, left = int(rng.integers(0, h - 2)), int(rng.integers(0, w - 2))
    piece = a.grid[top : top + int(rng.integers(3, 8)), left : left + int(rng.integers(3, 8))]
    piece = np.where(rng.random(piece.shape) < 0.2, UNKNOWN, piece).astype(np.int8)
    return a, LocalMap(piece, (int(rng.integers(0, piece.shape[0])), 0))


def clean_by_loops(a: LocalMap, b: LocalMap, offset) -> int:
    """Agreeing cells of B laid on A at ``offset``, -1 on any conflict (SPEC's rule)."""
    agree = 0
    top, left, bottom, right = a.frame_bounds()
    for r in range(top, bottom):
        for c in range(left, right):
            x, y = a.get(r, c), b.get(r - offset[0], c - offset[1])
            if UNKNOWN in (x, y):
                continue
            if (x == WALL) != (y == WALL) or (x >= 0 and y >= 0 and x != y):
                return -1
            agree += x == y and x >= WALL
    return agree


def choose_by_loops(a, b, ws, pairs, min_overlap, rivals):
    """The guard's rule (module docstring), every number recomputed with loops."""
    at, al, ab, ar = a.frame_bounds()
    bt, bl, bb, br = b.frame_bounds()
    clean = {
        (dr, dc): clean_by_loops(a, b, (dr, dc))
        for dr in range(at - bb + 1, ab - bt)
        for dc in range(al - br + 1, ar - bl)
    }
    need = max(min_overlap * ws * ws, 1)
    first = None
    ranked = naive_best_per_translation(pairs)
    for k, row in enumerate(ranked):
        offset = (row[0] - row[2], row[1] - row[3])
        agree = clean[offset]
        reason = "conflict" if agree < 0 else "thin" if agree < need else "ambiguous"
        if reason == "ambiguous":
            rival = max([v for o, v in clean.items() if o != offset] + [0])
            if rivals is not None and rival < guard.AMBIGUITY * agree:
                rival = max(rival, rivals())
            if rival < guard.AMBIGUITY * agree:
                return offset, row[4], k, first
        if first is None:
            first = (offset, row[4], (row[0], row[1]), (row[2], row[3]), reason)
    return None, 0, len(ranked), first


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_verdict_is_the_plain_loops_verdict(seed):
    """Random maps and their window pairs; asked twice, the second time with the
    conflicts the first call learnt (skipped without a look)."""
    rng = np.random.default_rng(seed)
    a, b = related_maps(rng)
    ws, need = int(rng.integers(2, 4)), int(rng.integers(1, 4))
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    pairs = pairs_reaching(a, b, wa, wb, need)
    min_overlap = float(rng.choice([0.5, 1.0, 1.5]))
    rival = int(rng.integers(0, 12))
    rivals = None if rng.random() < 0.5 else (lambda: rival)
    expected = choose_by_loops(a, b, ws, pairs, min_overlap, rivals)
    known = guard.Offsets()
    for _ in range(2):
        got = guard.choose(a, b, ws, pairs, min_overlap, rivals, known)
        assert (got.offset, got.agree, got.refused, got.first_refused) == expected


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_a_later_candidate_waiting_for_confirmation_is_not_weighed_against_the_family(seed, waits):
    """The family test stubbed to contest everything: the verdict equals the plain loops'
    except where the family is asked, at most once (once a candidate passes its pair's own
    tests no later one can: it rivals them), and never for a candidate after the first
    that ``waits`` says is waiting (it cannot merge this step either way)."""
    rng = np.random.default_rng(seed)
    a, b = related_maps(rng)
    ws, need = int(rng.integers(2, 4)), int(rng.integers(1, 4))
    wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    pairs = pairs_reaching(a, b, wa, wb, need)
    offset, agree, k, first = choose_by_loops(a, b, ws, pairs, 1.0, None)
    asked = []
    with mock.patch.object(guard, "contested", lambda *args: asked.append(args[2]) or True):
        got = guard.choose(a, b, ws, pairs, 1.0, others=lambda: [], waits=lambda o: waits)
    if offset is not None and k > 0 and waits:
        assert (got.offset, got.agree, got.refused, got.first_refused) == (offset, agree, k, first)
        assert got.waiting and asked == []
    else:
        assert asked == ([] if offset is None else [offset])
        assert got.offset is None and not got.waiting
        assert got.refused == (len(naive_best_per_translation(pairs)) if len(pairs) else 0)
        if offset is not None and k > 0:  # the best candidate's refusal, as if accepted
            assert got.first_refused == first


def grow(rng: np.random.Generator, local: LocalMap, cells: int) -> None:
    """Gain knowledge as sensing does: unknown becomes wall or yellow, yellow a landmark,
    sometimes beyond the extent (the map grows)."""
    top, left, bottom, right = local.frame_bounds()
    for _ in range(cells):
        r = int(rng.integers(top - 1, bottom + 1))
        c = int(rng.integers(left - 1, right + 1))
        code = local.get(r, c)
        if code == UNKNOWN:
            local.set(r, c, int(rng.choice([WALL, YELLOW])))
        elif code == YELLOW:
            local.set(r, c, int(rng.integers(0, 3)))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([4, 10**6]))
def test_kept_translation_bests_equal_a_fresh_listing_as_maps_grow(seed, kept):
    """``pairs_above`` between steps (matched or not, few pairs kept or all) gives the
    candidates of every pair listed afresh."""
    with mock.patch.object(pair_matching, "MAX_KEPT", kept):
        with mock.patch.object(pair_matching, "INCREMENTAL_MIN", 0):
            grow_and_compare(np.random.default_rng(seed))


def grow_and_compare(rng: np.random.Generator) -> None:
    a, b = related_maps(rng)
    ws, need = 2, int(rng.integers(1, 3))
    matcher = PairMatcher(ws, need, every=True)
    for _ in range(6):
        grow(rng, a, int(rng.integers(0, 6)))
        grow(rng, b, int(rng.integers(0, 6)))
        wa, wb = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
        if rng.random() < 0.5:
            matcher.match(a, b, wa, wb)
        got = guard.candidates(matcher.pairs_above(a, b, wa, wb))
        fresh = naive_best_per_translation(pairs_reaching(a, b, wa, wb, need))
        assert got.tolist() == fresh


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3))
def test_kept_translation_bests_of_a_turned_map_equal_a_fresh_listing(seed, turn):
    """Random headings: B's windows turned, its changes read from the unturned map."""
    rng = np.random.default_rng(seed)
    a, b = related_maps(rng)
    ws, need = 2, int(rng.integers(1, 3))
    bests, turns = TranslationBests(ws, need), TurnCache("thesis")
    for _ in range(6):
        grow(rng, a, int(rng.integers(0, 6)))
        grow(rng, b, int(rng.integers(0, 6)))
        wa, base = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
        turned, wb = turns.turned(b, turn), turn_windows(base, b.shape, "thesis", turn)
        got = guard.candidates(bests.pairs(a, turned, wa, wb, b, base, turn))
        fresh = naive_best_per_translation(pairs_reaching(a, turned, wa, wb, need))
        assert got.tolist() == fresh


def test_unchanged_kept_candidates_come_back_as_the_same_ranked_list(monkeypatch):
    """Maps that did not change: ``TranslationBests`` hands back its kept list itself,
    known as ranked, so the guard does not sort it again (a swarm's thousands of pairs
    whose maps changed elsewhere); once a map gains cells, a fresh list is ranked."""
    rng = np.random.default_rng(5)
    a, b = related_maps(rng)
    ws, need = 2, 1
    bests = TranslationBests(ws, need)
    windows = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    first = bests.pairs(a, b, *windows)
    ranked = []
    real = translation_rank._ranked
    monkeypatch.setattr(translation_rank, "_ranked", lambda p: ranked.append(1) or real(p))
    again = bests.pairs(a, b, *windows)
    assert again is first and guard.candidates(again) is again and not ranked
    assert again.tolist() == naive_best_per_translation(pairs_reaching(a, b, *windows, need))
    grow(rng, a, 6)
    windows = candidate_windows(a.grid, ws, need), candidate_windows(b.grid, ws, need)
    grown = bests.pairs(a, b, *windows)
    assert grown is not first and grown.tolist() == naive_best_per_translation(
        pairs_reaching(a, b, *windows, need)
    )


class Forgetful(dict):
    """A cache that never keeps anything."""

    def __setitem__(self, key, value) -> None:
        pass


def test_reused_verdicts_leave_whole_runs_as_they_were():
    """Guarded runs (coordinated, random headings) with the verdict and rival caches and
    against ones that recompute every proposal: the same steps, merges, refusals, maps."""
    configs = [
        SimConfig(map="map2", robots=6, strategy="coordinated", merge_guard=True, ws=3, seed=1),
        SimConfig(map="map1", robots=5, headings="random", merge_guard=True, ap=60, seed=2),
    ]
    for config in configs:
        runs = []
        for keep in (True, False):
            sim = Simulation(config)
            if not keep:
                sim.proposer.verdicts, sim.proposer.best_cleans = Forgetful(), Forgetful()
            result = sim.run()
            maps = [(g.members, g.map.origin, g.map.grid.tobytes()) for g in sim.groups]
            runs.append((result.behaviour(), maps, sim.guarded_out, sim.refusals))
        assert runs[0] == runs[1]
        assert runs[0][2] > 0  # the guard refused something (the cached path was taken)
