"""The merge guard's rivals from the other live maps (``core/family_rival.py``, issue 12 §2).

HOOKS holds one hook shape twice, at columns 1-3 and 5-7: a robot that walked either
hook senses the same map. Below the left hook the corridor turns east ((3, 3) is a
corner, value 5), below the right one it ends ((3, 7) is a dead end, value 0).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation
from cslam_game.core import family_rival, guard
from cslam_game.core.family_rival import (
    Spectra,
    SpectraCache,
    contested,
    placements,
    shift_bounds,
    size_class,
)
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.mapfile import perfect_maze
from cslam_game.core.matching import candidate_windows, required_agree
from cslam_game.core.overlap import overlap_conflicts
from cslam_game.core.pair_matching import pairs_reaching
from tests.helpers import world
from tests.test_guard_turns import explored

HOOKS = world("""
    #########
    #...#...#
    #.#.#.#.#
    #.#...#.#
    #########
""")
LEFT = [(1, 1), (1, 2), (1, 3), (2, 3)]  # the left hook, walked from its corner (1, 1)
RIGHT = [(r, c + 4) for r, c in LEFT]  # the right hook, from (1, 5)
CHANCE = (0, 0)  # both robots think they started at the same hook corner
TRUE = (0, 4)  # B's start (1, 5) minus A's start (1, 1)
WS = 3


def verdict(a, b, others=None):
    need = required_agree(80, WS)
    wa, wb = candidate_windows(a.grid, WS, need), candidate_windows(b.grid, WS, need)
    return guard.choose(a, b, WS, pairs_reaching(a, b, wa, wb, need), others=others)


def test_a_chance_fit_alone_in_its_pair_is_accepted():
    """With only A and B, nothing tells the two hooks apart: the guard takes the wrong place."""
    a = explored(HOOKS, LEFT + [(3, 3)], (1, 1))
    b = explored(HOOKS, RIGHT, (1, 5))
    assert verdict(a, b).offset == CHANCE != TRUE
    assert verdict(a, b, others=lambda: []).offset == CHANCE


def test_a_third_map_that_places_b_elsewhere_makes_the_chance_fit_ambiguous():
    """C saw the right hook and its dead end: B fits C as well as A, and that placement
    lays C's dead end on A's corner (a conflict), so B's place is not settled."""
    a = explored(HOOKS, LEFT + [(3, 3)], (1, 1))
    b = explored(HOOKS, RIGHT, (1, 5))
    c = explored(HOOKS, RIGHT + [(3, 7)], (1, 5))
    agree = guard.clean_agreement(a, b, CHANCE)
    assert guard.clean_agreement(c, b, (0, 0)) == agree  # B lies inside C at C's start
    assert contested(a, b, CHANCE, [c], 0.6 * agree)
    refused = verdict(a, b, others=lambda: [c])
    assert refused.offset is None and refused.first_refused[-1] == "ambiguous"


def test_a_third_map_placing_itself_on_a_is_a_rival_too():
    """Now B knows the dead end and A only the hook; C saw the left hook and its corner.
    C fits A, and then B's dead end lies on C's corner: the C-on-A side finds it."""
    a = explored(HOOKS, LEFT, (1, 1))
    b = explored(HOOKS, RIGHT + [(3, 7)], (1, 5))
    c = explored(HOOKS, LEFT + [(3, 3)], (1, 1))
    assert verdict(a, b).offset == CHANCE
    assert verdict(a, b, others=lambda: [c]).offset is None


def test_a_third_map_that_confirms_the_placement_is_no_rival():
    """A third robot that saw A's own hook agrees with A where B puts it: the same place
    seen three times, not a rival (the guard cannot tell the hooks apart and still errs)."""
    a = explored(HOOKS, LEFT + [(3, 3)], (1, 1))
    b = explored(HOOKS, RIGHT, (1, 5))
    c = explored(HOOKS, LEFT + [(3, 3), (3, 4)], (1, 1))
    assert not contested(a, b, CHANCE, [c], 1)
    assert verdict(a, b, others=lambda: [c]).offset == CHANCE


def test_a_third_map_too_small_to_agree_that_much_is_skipped():
    a = explored(HOOKS, LEFT + [(3, 3)], (1, 1))
    b = explored(HOOKS, RIGHT, (1, 5))
    c = explored(HOOKS, RIGHT + [(3, 7)], (1, 5))
    informative = int((c.grid >= -1).sum())
    assert not contested(a, b, CHANCE, [c], informative + 1)


@pytest.mark.parametrize("floor", [1, 5, 10])
def test_placements_are_the_offsets_whose_whole_overlap_agrees_on_floor_cells(floor):
    """Every frame offset checked one by one on the overlap's slices."""
    a = explored(HOOKS, HOOKS.free_list(), (1, 1))  # the whole world
    b = explored(HOOKS, RIGHT + [(3, 7)], (1, 5))
    expected = {
        (dr, dc)
        for dr in range(-8, 9)
        for dc in range(-12, 13)
        if guard.clean_agreement(a, b, (dr, dc)) >= floor
    }
    found, best = placements(a, b, floor)
    assert set(found) == expected
    assert best >= guard._clean(a, b).max()  # a bound on the best conflict-free agreement
    assert guard.clean_agreement(a, b, TRUE) == np.count_nonzero(b.grid >= WALL)  # B's place


def test_forty_robots_on_a_perfect_maze_merge_only_where_they_truly_overlap():
    """A real run (33x33 perfect maze, 40 robots): the pair-only rule merges wrongly and
    undoes it; with the other maps as rivals (alone, and with confirmation) every merge is
    right (the simulator's truth labels: both robots' true start cells)."""
    config = SimConfig(map=perfect_maze(33, 2), robots=40, seed=1, ap=80, merge_guard=True)
    pair_only = Simulation(config)  # the guard before issue 12 §2: rivals in the pair only,
    pair_only.proposer.other_maps = lambda ga, gb: (None, [])  # merge at the first acceptance
    pair_only.proposer.confirmed = lambda *placement: True
    assert pair_only.run().wrong_merges >= 1
    family_only = Simulation(config)
    family_only.proposer.confirmed = lambda *placement: True
    assert family_only.run().wrong_merges == 0
    result = Simulation(config).run()
    assert len(result.merges) == 39 and all(m.correct for m in result.merges)
    assert result.undone_merges == 0 and result.explored and result.map_accuracy == 1.0


CODES = st.sampled_from([UNKNOWN, UNKNOWN, YELLOW, WALL, WALL, 0, 3, 7, 12])


@st.composite
def local_maps(draw):
    h, w = draw(st.integers(1, 9)), draw(st.integers(1, 9))
    cells = draw(st.lists(CODES, min_size=h * w, max_size=h * w))
    origin = (draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1)))
    return LocalMap(np.array(cells, dtype=np.int8).reshape(h, w), origin)


@settings(max_examples=60, deadline=None)
@given(local_maps(), local_maps(), st.integers(0, 6), st.integers(0, 6), st.integers(1, 12))
def test_placements_at_a_shared_size_equal_the_guards_own_evidence(
    x, y, extra_rows, extra_cols, floor
):
    """``placements`` at any size at least the pair's (the family test transforms every
    map once at one size): the offsets where ``guard._clean`` reaches the floor, and a
    bound at least its best; ``shift_bounds`` holds every conflict-free shift's
    agreement and clashes only where the overlap conflicts."""
    reference = guard._clean(x, y)
    rows = x.shape[0] + y.shape[0] - 1 + extra_rows
    cols = x.shape[1] + y.shape[1] - 1 + extra_cols
    sx, sy = Spectra(x, (rows, cols)), Spectra(y, (rows, cols))
    found, best = placements(x, y, floor, sx, sy)
    clash, bound = shift_bounds(sx, sy)
    expected = set()
    for dr in range(-y.shape[0] + 1, x.shape[0]):
        for dc in range(-y.shape[1] + 1, x.shape[1]):
            want = reference[dr % reference.shape[0], dc % reference.shape[1]]
            assert clash[dr % rows, dc % cols] == 0 or want == -1, (dr, dc)
            assert bound[dr % rows, dc % cols] >= want, (dr, dc)
            if want >= floor:
                expected.add((dr - x.origin[0] + y.origin[0], dc - x.origin[1] + y.origin[1]))
    assert set(found) == expected and best >= reference.max()


def test_the_pass_cache_follows_map_versions_and_keeps_within_its_budget():
    """A map that changed is transformed anew; beyond the budget transforms are not kept
    but still right."""
    a = explored(HOOKS, LEFT + [(3, 3)], (1, 1))
    b = explored(HOOKS, RIGHT, (1, 5))
    shape = (16, 16)
    cache = SpectraCache()

    def same(x, y):
        return all((u == v).all() for u, v in zip(x, y))

    before = shift_bounds(cache.get(a, shape), cache.get(b, shape))
    assert cache.get(a, shape) is cache.get(a, shape)  # kept within the pass
    a.set(2, 0, WALL)  # a new observation: a new version
    after = shift_bounds(cache.get(a, shape), cache.get(b, shape))
    assert same(after, shift_bounds(Spectra(a, shape), Spectra(b, shape)))
    assert not same(after, before)
    tiny = SpectraCache(budget=1)
    assert tiny.get(a, shape) is not tiny.get(a, shape)  # nothing kept, values still right
    assert same(shift_bounds(tiny.get(a, shape), tiny.get(b, shape)), after)


def test_a_new_pass_keeps_the_transforms_of_maps_that_did_not_change():
    """After a merge (a new pass) only the changed maps are transformed again; what the
    last pass did not ask for is let go."""
    a = explored(HOOKS, LEFT + [(3, 3)], (1, 1))
    b = explored(HOOKS, RIGHT, (1, 5))
    shape = (16, 16)
    cache = SpectraCache()
    sa, sb = cache.get(a, shape), cache.get(b, shape)
    cache.new_pass()
    assert cache.get(a, shape) is sa and cache.get(b, shape) is sb  # unchanged: kept
    cache.new_pass()
    a.set(2, 0, WALL)  # a changes; this pass asks for its new version only
    fresh = cache.get(a, shape)
    assert fresh is not sa and (fresh.stack == Spectra(a, shape).stack).all()
    assert cache.get(b, shape) is sb
    cache.new_pass()
    assert set(cache._kept.values()) == {fresh, sb}  # the old version went
    assert cache._bytes == fresh.nbytes + sb.nbytes
    cache.new_pass()  # a pass that asked for nothing
    assert not cache._kept and cache._bytes == 0


@given(st.integers(1, 5000))
def test_size_classes_hold_the_need_with_fast_factors_and_little_waste(n):
    size = size_class(n)
    assert size >= n and size >= 16
    assert n <= 16 or size * 3 <= n * 4  # at most a third more than needed per side
    rest = size
    for p in (2, 3, 5):
        while rest % p == 0:
            rest //= p
    assert rest == 1


def clean_offsets(x, y, floor):
    """Frame offsets of Y's conflict-free placements on X reaching ``floor``, read from
    the guard's own evidence (``guard._clean``, at the pair's own size)."""
    clean = guard._clean(x, y)
    h, w = clean.shape
    for i, j in zip(*np.nonzero(clean >= floor)):
        dr = int(i) if i < x.shape[0] else int(i) - h
        dc = int(j) if j < x.shape[1] else int(j) - w
        yield dr - x.origin[0] + y.origin[0], dc - x.origin[1] + y.origin[1]


def naive_contested(a, b, offset, family, floor) -> bool:
    """``contested`` from the guard's own evidence, third map by third map."""
    for c in family:
        for o_cb in clean_offsets(c, b, floor):
            if overlap_conflicts(a, c, (offset[0] - o_cb[0], offset[1] - o_cb[1])):
                return True
        for o_ac in clean_offsets(a, c, floor):
            if overlap_conflicts(c, b, (offset[0] - o_ac[0], offset[1] - o_ac[1])):
                return True
    return False


@settings(max_examples=60, deadline=None)
@given(
    local_maps(),
    local_maps(),
    st.lists(local_maps(), min_size=1, max_size=4),
    st.tuples(st.integers(-6, 6), st.integers(-6, 6)),
    st.integers(1, 6),
    st.booleans(),
)
def test_contested_equals_the_pairwise_reference_for_maps_of_any_sizes(
    a, b, family, offset, floor, big
):
    """Third maps of mixed sizes (one grown large: its size class differs from the
    others'), with and without a pass cache shared between calls."""
    if big:
        grown = np.pad(family[0].grid, ((0, 30), (0, 17)), constant_values=WALL)
        family[0] = LocalMap(grown, family[0].origin)
    expected = naive_contested(a, b, offset, family, floor)
    cache = SpectraCache()
    assert contested(a, b, offset, family, floor, cache) == expected
    assert contested(a, b, offset, family, floor, cache) == expected  # from the cache
    assert contested(a, b, offset, family, floor) == expected


@settings(max_examples=60, deadline=None)
@given(
    local_maps(),
    local_maps(),
    st.lists(local_maps(), min_size=1, max_size=3),
    st.tuples(st.integers(-6, 6), st.integers(-6, 6)),
    st.integers(1, 5),
    st.lists(
        st.tuples(st.integers(0, 4), st.integers(-3, 11), st.integers(-3, 11), CODES),
        max_size=40,
    ),
)
def test_bounds_kept_across_steps_never_hide_a_placement(a, b, family, offset, floor, news):
    """Maps gaining knowledge step after step (unknown cells become known, maps grow), one
    cache kept throughout as in a run: a pair the kept bound rules out truly has no
    conflict-free shift reaching the floor, and each answer is the pairwise reference's."""
    maps = [a, b, *family]
    cache = SpectraCache()
    for step in range(0, len(news) + 1, 8):
        cache.new_pass()
        assert contested(a, b, offset, family, floor, cache) == naive_contested(
            a, b, offset, family, floor
        )
        for x in maps:
            for y in maps:
                cells = [np.count_nonzero(m.grid >= WALL) for m in (x, y)]
                got = cache.bounds.evidence(
                    x, y, *cells, floor, lambda x=x, y=y: placements(x, y, floor)
                )
                if got is None:
                    assert guard._clean(x, y).max() < floor
        for which, row, col, code in news[step : step + 8]:
            local = maps[which % len(maps)]
            r, c = row - local.origin[0], col - local.origin[1]  # frame coordinates
            inside = 0 <= row < local.grid.shape[0] and 0 <= col < local.grid.shape[1]
            if not inside or local.grid[row, col] == UNKNOWN:  # only gains knowledge
                local.set(r, c, code)


def test_a_third_map_far_below_the_floor_is_not_transformed_again(monkeypatch):
    """Once a pair's best conflict-free agreement is known, the same maps (or maps that
    gained too few cells to reach the floor) cost no new transform."""
    a = explored(HOOKS, LEFT, (1, 1))
    b = explored(HOOKS, RIGHT, (1, 5))
    c = explored(HOOKS, [(1, 1), (2, 1), (3, 1)], (1, 1))  # a scrap of the left hook
    floor = 1 + max(guard._clean(c, b).max(), guard._clean(a, c).max())
    assert np.count_nonzero(c.grid >= WALL) >= floor  # C itself could hold that many
    cache, made = SpectraCache(), []
    real = family_rival.placements
    monkeypatch.setattr(family_rival, "placements", lambda *args: made.append(1) or real(*args))
    assert not contested(a, b, (0, 4), [c], floor, cache)
    assert len(made) == 2 and len(cache.bounds) == 2  # C against B, A against C
    cache.new_pass()
    assert not contested(a, b, (0, 4), [c], floor, cache)
    assert len(made) == 2  # both pairs ruled out by their kept bounds


def test_a_pairs_kept_bound_rules_out_its_mirror_too(monkeypatch):
    """B on C agrees and conflicts where C on B does at the opposite shift: once one
    order is known far below the floor, the other costs no transform either."""
    b = explored(HOOKS, RIGHT, (1, 5))
    c = explored(HOOKS, [(1, 1), (2, 1), (3, 1)], (1, 1))
    assert guard._clean(c, b).max() == guard._clean(b, c).max()
    floor = 1 + guard._clean(c, b).max()
    cells = [int(np.count_nonzero(m.grid >= WALL)) for m in (b, c)]
    made, bounds = [], family_rival.BestBounds()
    bounds.evidence(
        c, b, cells[1], cells[0], floor, lambda: made.append(1) or placements(c, b, floor)
    )
    assert bounds.evidence(b, c, *cells, floor, lambda: made.append(1) or ([], 0)) is None
    assert made == [1]


def test_an_open_room_settles_the_ambiguity_test_with_one_count(monkeypatch):
    """Two maps of the same open room: hundreds of shifts reach the floor, the first
    one counted (highest bound) already places B elsewhere; asked again (the verdict's
    next candidate) nothing is counted twice."""
    room = np.full((10, 10), 0, np.int8)  # landmark value 0: the middle of an open floor
    a, b = LocalMap(room.copy(), (0, 0)), LocalMap(room.copy(), (0, 0))
    bounds = family_rival.ShiftBounds(a, b)
    floor = 40
    shifts, _ = bounds.open_shifts(floor)
    assert len(shifts) > 20
    counted = []
    real = family_rival.clean_agreement
    monkeypatch.setattr(
        family_rival, "clean_agreement", lambda *args: counted.append(args[2]) or real(*args)
    )
    assert shifts[0] == (0, 0)  # the whole overlap: the highest bound
    assert bounds.placed_elsewhere((0, 0), floor)  # (0, 0) is skipped: the next settles it
    assert counted == [shifts[1]]
    assert bounds.placed_elsewhere(shifts[1], floor)  # the best, counted now
    assert bounds.placed_elsewhere((0, 0), floor)  # nothing counted twice
    assert counted == [shifts[1], shifts[0]]
    found, best = placements(a, b, floor)
    assert set(found) == {o for o in shifts if real(a, b, o) >= floor}
