"""Perfect mazes (``maps generate --perfect``): one free tree over the odd lattice."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game.cli import main
from cslam_game.core.mapfile import load_map, perfect_maze
from cslam_game.errors import CslamError


def _reached(free: np.ndarray) -> int:
    """Free cells a plain BFS reaches from the first free cell (independent of mapcheck)."""
    start = tuple(np.argwhere(free)[0])
    seen, queue = {start}, deque([start])
    while queue:
        r, c = queue.popleft()
        for nxt in ((r - 1, c), (r, c + 1), (r + 1, c), (r, c - 1)):
            if free[nxt] and nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return len(seen)


@settings(max_examples=40, deadline=None)
@given(st.integers(3, 40), st.integers(3, 40), st.integers(0, 2**31))
def test_perfect_maze_is_one_tree_of_alleys(h, w, seed):
    free = perfect_maze((h, w), seed).free
    cells = ((h - 1) // 2) * ((w - 1) // 2)
    assert free.sum() == 2 * cells - 1  # every lattice cell, one opening per tree edge
    assert _reached(free) == free.sum()  # connected
    edges = (free[1:] & free[:-1]).sum() + (free[:, 1:] & free[:, :-1]).sum()
    assert edges == free.sum() - 1  # connected with cells - 1 edges: no loop
    assert not (free[1:, 1:] & free[:-1, 1:] & free[1:, :-1] & free[:-1, :-1]).any()
    assert not free[0].any() and not free[-1].any()
    assert not free[:, 0].any() and not free[:, -1].any()


def test_perfect_maze_repeats_per_seed_and_differs_across_seeds():
    assert (perfect_maze(31, 4).free == perfect_maze(31, 4).free).all()
    assert (perfect_maze(31, 4).free != perfect_maze(31, 5).free).any()


@pytest.mark.parametrize("size, seed", [(2, 0), (15, -1), ((15, 1001), 0)])
def test_perfect_maze_refuses_bad_sizes_and_seeds(size, seed):
    with pytest.raises(CslamError):
        perfect_maze(size, seed)


def test_cli_writes_the_same_perfect_maze_in_both_formats(tmp_path, capsys):
    for name in ("m.txt", "m.map"):
        assert main(["maps", "generate", "--size", "21x33", "--perfect", "--seed", "3",
                     "--out", str(tmp_path / name)]) == 0  # fmt: skip
        assert (load_map(tmp_path / name).free == perfect_maze((21, 33), 3).free).all()
    assert "--perfect --seed 3" in (tmp_path / "m.txt").read_text().splitlines()[0]


@pytest.mark.parametrize(
    "extra, words",
    [(["--perfect", "--free", "40"], "--perfect takes no --free"),
     (["--perfect", "--rooms", "2"], "--perfect takes no --free or --rooms"),
     ([], "--free N is needed")],
)  # fmt: skip
def test_cli_refuses_free_with_perfect_and_needs_it_without(extra, words, capsys):
    assert main(["maps", "generate", "--size", "15", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
