"""The generator's incremental trimming and loop opening pick exactly what a full rescan
would, stay linear in the area, refuse impossible rooms up front and report progress."""

from __future__ import annotations

import io
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game.core import mapgen
from cslam_game.core.rankset import RankedSet
from cslam_game.errors import CslamError


def nbs(grid: np.ndarray, r: int, c: int) -> int:
    h, w = grid.shape
    return sum(
        0 <= a < h and 0 <= b < w and bool(grid[a, b])
        for a, b in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1))
    )


def no_block(grid: np.ndarray, r: int, c: int) -> bool:
    """Freeing (r, c) completes no 2x2 free block (plain loops)."""
    for dr in (-1, 1):
        for dc in (-1, 1):
            if grid[r + dr, c] and grid[r, c + dc] and grid[r + dr, c + dc]:
                return False
    return True


def reference_prune(grid, target, rng, keep) -> bool:
    """The rule as first written: rescan every dead end in row-major order, pick one."""
    h, w = grid.shape
    while int(grid.sum()) > target:
        ends = [
            r * w + c
            for r in range(h)
            for c in range(w)
            if grid[r, c] and not keep[r, c] and nbs(grid, r, c) == 1
        ]
        if not ends:
            return False
        grid.flat[ends[rng.integers(len(ends))]] = False
    return True


def reference_fill(grid, allowed, target, rng) -> bool:
    h, w = grid.shape
    while int(grid.sum()) < target:
        dead_end = any(grid[r, c] and nbs(grid, r, c) == 1 for r in range(h) for c in range(w))
        loop, stub = [], []
        for r in range(h):
            for c in range(w):
                if not allowed[r, c] or grid[r, c] or not no_block(grid, r, c):
                    continue
                if (grid[r - 1, c] and grid[r + 1, c]) or (grid[r, c - 1] and grid[r, c + 1]):
                    loop.append(r * w + c)
                elif nbs(grid, r, c):
                    stub.append(r * w + c)
        touch = sorted(loop + stub)
        for cells in (loop, touch) if dead_end else (stub, loop, touch):
            if cells:
                grid.flat[cells[rng.integers(len(cells))]] = True
                break
        else:
            return False
    return True


def quiet(phase: str, done: int, total: int) -> None:
    """A progress tick that says nothing."""


def tree(h: int, w: int, seed: int) -> np.ndarray:
    grid = np.zeros((h, w), dtype=bool)
    grid[1, 1] = True
    mapgen._grow_tree(grid, np.random.default_rng(seed), quiet)
    return grid


@settings(max_examples=30, deadline=None)
@given(h=st.integers(3, 17), w=st.integers(3, 17), seed=st.integers(0, 10**6), data=st.data())
def test_trimming_picks_what_a_full_rescan_picks(h, w, seed, data):
    grid = tree(h, w, seed)
    keep = np.zeros_like(grid)
    keep[1, 1] = True
    target = data.draw(st.integers(0, int(grid.sum())))
    fast, slow = grid.copy(), grid.copy()
    ok_fast = mapgen._prune(fast, target, np.random.default_rng(seed), keep, quiet)
    ok_slow = reference_prune(slow, target, np.random.default_rng(seed), keep)
    assert ok_fast == ok_slow
    if ok_fast:
        assert np.array_equal(fast, slow)


@settings(max_examples=30, deadline=None)
@given(h=st.integers(3, 17), w=st.integers(3, 17), seed=st.integers(0, 10**6), data=st.data())
def test_loop_opening_picks_what_a_full_rescan_picks(h, w, seed, data):
    grid = tree(h, w, seed)
    allowed = mapgen._allowed(h, w)
    start = data.draw(st.integers(1, int(grid.sum())))
    reference_prune(grid, start, np.random.default_rng(seed + 1), np.zeros_like(grid))
    target = data.draw(st.integers(start, int(allowed.sum()) + 1))
    fast, slow = grid.copy(), grid.copy()
    ok_fast = mapgen._fill_single(fast, allowed, target, np.random.default_rng(seed), quiet)
    ok_slow = reference_fill(slow, allowed, target, np.random.default_rng(seed))
    assert ok_fast == ok_slow
    if ok_fast:
        assert np.array_equal(fast, slow)


@settings(max_examples=50, deadline=None)
@given(n=st.integers(1, 200), data=st.data())
def test_ranked_set_equals_a_sorted_list(n, data):
    start = data.draw(st.sets(st.integers(0, n - 1)))
    ranked, plain = RankedSet(n, start), set(start)
    for op, i in data.draw(st.lists(st.tuples(st.booleans(), st.integers(0, n - 1)))):
        if op:
            ranked.add(i)
            plain.add(i)
        else:
            ranked.discard(i)
            plain.discard(i)
        assert len(ranked) == len(plain) and (i in ranked) == (i in plain)
    order = sorted(plain)
    assert [ranked.kth(k) for k in range(len(order))] == order


def test_whole_map_scans_do_not_grow_with_the_cells_changed(monkeypatch):
    """Trimming a 201x201 maze to 5 cells once rescanned the whole map per removed cell
    (about 20,000 scans, 5 s); now each attempt scans a fixed number of times."""
    calls = {"scans": 0}
    for name in ("neighbour_count", "_fits_mask", "_closes_loop", "touches"):
        real = getattr(mapgen, name)

        def counted(*args, real=real):
            calls["scans"] += 1
            return real(*args)

        monkeypatch.setattr(mapgen, name, counted)
    for side, free in ((201, 5), (101, 3000)):
        calls["scans"] = 0
        world = mapgen.generate_map(side, free, 1)
        assert world.free_cells == free
        assert calls["scans"] <= 3 * 6, (side, calls)  # 3 attempts at most, 6 scans each


@pytest.mark.parametrize(
    "size, free, rooms, words",
    [
        (1000, 1, 50, "need at least 298"),
        (30, 4, 2, "need at least 10"),
        (9, 40, 5, "at most 4 fit"),
        (1000, 5000, 62501, "at most 62500 fit"),
    ],
)
def test_rooms_that_cannot_fit_are_refused_at_once(size, free, rooms, words):
    start = time.perf_counter()
    with pytest.raises(CslamError, match="could not fit") as info:
        mapgen.generate_map(size, free, 0, rooms=rooms)
    assert words in str(info.value)
    assert time.perf_counter() - start < 0.5


def test_progress_reports_each_phase(monkeypatch):
    lines: list[str] = []
    monkeypatch.setattr(mapgen, "TICK_EVERY", 50)
    mapgen.generate_map(41, 30, 2, progress=lines.append)
    phases = {line.split(": ", 1)[1].rsplit(" ", 1)[0] for line in lines}
    assert {"growing the maze", "trimming dead ends"} <= phases
    assert all(line.startswith("attempt ") for line in lines)
    shares = [int(line.rsplit(" ", 1)[1].rstrip("%")) for line in lines]
    assert all(0 <= s <= 100 for s in shares)


@pytest.mark.parametrize("start", [1, 3, 8])
def test_loop_opening_from_a_few_cells_matches_the_rescan(start):
    """Growing from one cell to a full map passes through every rule of the order."""
    for seed in range(12):
        grid = tree(9, 11, seed)
        reference_prune(grid, start, np.random.default_rng(seed), np.zeros_like(grid))
        allowed = mapgen._allowed(9, 11)
        target = int(allowed.sum()) - seed % 3
        fast, slow = grid.copy(), grid.copy()
        ok_fast = mapgen._fill_single(fast, allowed, target, np.random.default_rng(seed), quiet)
        ok_slow = reference_fill(slow, allowed, target, np.random.default_rng(seed))
        assert ok_fast == ok_slow and np.array_equal(fast, slow), seed


class FakeTerminal(io.StringIO):
    def __init__(self, tty: bool):
        super().__init__()
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


@pytest.mark.parametrize("tty", [True, False])
def test_cli_progress_only_on_a_terminal_and_only_after_the_delay(tty, monkeypatch):
    from cslam_game.cli.maps import _Progress

    monkeypatch.setattr(mapgen, "TICK_EVERY", 50)
    late = _Progress(FakeTerminal(tty), after_s=0.0)
    mapgen.generate_map(41, 30, 2, progress=late)
    late.close()
    shown = late.stream.getvalue()
    assert ("attempt 1 of at most 20: growing the maze" in shown) == tty
    assert shown.endswith("\r") == tty  # the line is wiped before the result is printed
    early = _Progress(FakeTerminal(True), after_s=60.0)
    mapgen.generate_map(41, 30, 2, progress=early)
    assert early.stream.getvalue() == ""
