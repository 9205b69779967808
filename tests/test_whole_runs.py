"""Whole runs with the fast matchers equal whole runs driven by a brute-force reference.

The reference scores every window pair of two maps cell by cell (numpy, but no
bound, no kept lists, no turn stacks, no caches: SPEC's definition written out),
turns B with the plain loops of ``tests/reference.py`` and is itself checked
against the plain-loop matcher on the first comparisons of each run. It drives the
same simulation through ``Simulation._match`` (and, with the merge guard, the list
of every pair reaching AP); every field of the result and the final maps must be
the same as with the engine's matchers.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from cslam_game import SimConfig, Simulation
from cslam_game.core.landmarks import rotation_table
from cslam_game.core.local_map import WALL, LocalMap
from cslam_game.core.matching import Match
from cslam_game.core.turn_matching import TurnMatch
from tests.helpers import kernel
from tests.reference import reference_best_match, reference_turn_grid


def brute_scores(a: np.ndarray, b: np.ndarray, ws: int) -> np.ndarray:
    """[i, j, k, l]: agreeing cells of A's window at (i, j) and B's at (k, l)."""
    va = sliding_window_view(a, (ws, ws)).reshape(a.shape[0] - ws + 1, a.shape[1] - ws + 1, -1)
    vb = sliding_window_view(b, (ws, ws)).reshape(b.shape[0] - ws + 1, b.shape[1] - ws + 1, -1)
    same = (va[:, :, None, None, :] == vb[None, None, :, :, :]) & (va[:, :, None, None, :] >= WALL)
    return same.sum(axis=-1)


def brute_best(a: np.ndarray, b: np.ndarray, ws: int):
    """(agree, A window, B window) of the first best pair in row-major order, or None."""
    if min(*a.shape, *b.shape) < ws:
        return None
    scores = brute_scores(a, b, ws)
    at = np.unravel_index(int(scores.argmax()), scores.shape)  # the first maximum
    return int(scores[at]), (int(at[0]), int(at[1])), (int(at[2]), int(at[3]))


class ReferenceMatching:
    """Stands in for the engine's matchers in one simulation."""

    def __init__(self, sim: Simulation, checks: int = 3):
        self.sim, self.checks = sim, checks
        sim._match = self.match
        self.table = rotation_table(sim.config.landmarks)  # value -> value one turn on

    def turned_value(self, value: int, k: int) -> int:
        for _ in range(k % 4):
            value = int(self.table[value])
        return value

    def turned(self, local: LocalMap, k: int) -> LocalMap:
        turned = self.sim._turn_cache.turned(local, k)
        expected = reference_turn_grid(local.grid.tolist(), self.turned_value, k)
        assert turned.grid.tolist() == expected
        return turned

    def match(self, ga, gb) -> TurnMatch | None:
        sim = self.sim
        if not sim.radio.exchange(ga, gb):
            return None
        ws, need = sim.config.ws, sim.need
        found = []
        for k in sim.turns:
            b_turned = self.turned(gb.map, k)
            best = brute_best(ga.map.grid, b_turned.grid, ws)
            if self.checks > 0:  # the brute force itself against the plain loops
                self.checks -= 1
                plain = reference_best_match(ga.map.grid.tolist(), b_turned.grid.tolist(), ws)
                assert best == plain
            if best is not None and best[0] >= need:
                found.append(TurnMatch(Match(best[0], ws, best[1], best[2]), k, b_turned))
        if sim.guard:
            sim._pair_matchers[(ga.key, gb.key)] = _GuardPairs(ws, need)
        if not found:
            return None
        found.sort(key=lambda t: -t.match.agree)  # stable: ties keep the smaller turn
        first = found[0]
        return TurnMatch(first.match, first.turn, first.b_turned, tuple(found[1:]))


class _GuardPairs:
    """Every window pair reaching AP, for the merge guard (north headings only)."""

    def __init__(self, ws: int, need: int):
        self.ws, self.need = ws, need

    def pairs_above(self, a: LocalMap, b: LocalMap, wa, wb) -> np.ndarray:
        scores = brute_scores(a.grid, b.grid, self.ws)
        at = np.nonzero(scores >= self.need)
        (ra, ca), (rb, cb) = a.origin, b.origin
        rows = [at[0] - ra, at[1] - ca, at[2] - rb, at[3] - cb, scores[at]]
        return np.stack(rows, axis=1).astype(np.intp)


def outcome(sim: Simulation) -> tuple:
    result = sim.run()
    maps = [(g.members, g.map.origin, g.map.grid.tolist()) for g in sim.groups]
    return result.behaviour(), maps


CASES = [
    dict(map="map1", robots=5, seed=0),
    dict(map="map3", robots=4, seed=1, ws=4, ap=60),
    dict(map="map2", robots=4, seed=2, headings="random"),
    dict(map="map4", robots=3, seed=0, headings="random", ws=3, ap=70),
    dict(map="rooms1", robots=5, seed=1, comm_range=5, comm_loss=0.3),
    dict(map="map5", robots=5, seed=3, merge_guard=True, ap=60),
    dict(map="map1", robots=6, seed=4, strategy="coordinated", ws=4, ap=40),
]


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "compiled"])
@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(f"{v}" for v in c.values()))
def test_whole_run_equals_the_brute_force_reference(case, compiled):
    """With the engine's numpy scorer and with the compiled one (``kernels``)."""
    config = SimConfig(**case)
    reference = _reference_run(config)
    with kernel("pairs_reaching", compiled):
        assert reference == outcome(Simulation(config))
    assert reference[0]["merges"], "a case that merges nothing proves little"


def _reference_run(config: SimConfig) -> tuple:
    """A run whose matching is the reference from step 0 on."""

    class Referenced(Simulation):
        def _match_and_merge(self):
            if not hasattr(self, "_reference"):
                self._reference = ReferenceMatching(self)
            super()._match_and_merge()

    return outcome(Referenced(config))
