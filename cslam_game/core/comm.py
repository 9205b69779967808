"""Limited communication (issue 6; the thesis assumes perfect communication, §6.1).

Two robots can talk in a step when their Manhattan distance in grid steps (on
their true cells, through walls: a radio, not a line of sight) is at most
``comm_range``; ``comm_range=None`` is the thesis's unlimited communication and
``0`` switches communication off (not even robots sharing a cell talk).

Maps are exchanged between *groups*: two groups can exchange when some member
of one can talk to some member of the other (a merged group shares its map, so
its members relay for each other; third groups never relay). Each exchange —
one pair of groups in one step — is lost with probability ``comm_loss``, drawn
from the run's own seeded generator the first time the pair is needed in that
step, so a run repeats exactly for the same seed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the simulation imports this module
    from .simulation import Group, Simulation

#: spawn key of the generator that draws losses (a child of the run's seed)
LOSS_STREAM = 602


def comm_links(sim: Simulation) -> list[tuple[int, int]]:
    """Robot index pairs (i < j, 0-based) that can talk this step, in row-major order."""
    i, j = np.nonzero(np.triu(_in_range(sim), 1))
    return list(zip(i.tolist(), j.tolist()))


def _in_range(sim: Simulation) -> np.ndarray:
    n, reach = len(sim.robots), sim.config.comm_range
    if reach is None:
        return np.ones((n, n), dtype=bool)
    if reach == 0:
        return np.zeros((n, n), dtype=bool)
    pos = np.array([r.pos for r in sim.robots], dtype=np.int64)
    dist = np.abs(pos[:, None, :] - pos[None, :, :]).sum(axis=2)
    return dist <= reach


class Radio:
    """Which pairs of groups exchange maps in the current step."""

    def __init__(self, sim: Simulation):
        config = sim.config
        self.unlimited = config.comm_range is None and config.comm_loss == 0
        self.loss = config.comm_loss
        seq = np.random.SeedSequence(config.seed, spawn_key=(LOSS_STREAM,))
        self.rng = np.random.default_rng(seq)
        self._reach: np.ndarray | None = None
        self._lost: dict[tuple[int, int], bool] = {}

    def new_step(self, sim: Simulation) -> None:
        """Called once per step after sensing: robots' true cells are final for the step."""
        if self.unlimited:
            return
        self._reach = _in_range(sim)
        self._lost.clear()

    def exchange(self, ga: Group, gb: Group) -> bool:
        """Can the two groups exchange maps now (in range, and this step's exchange not lost)?"""
        if self.unlimited:
            return True
        if self._reach is None or not self._reach[np.ix_(ga.members, gb.members)].any():
            return False
        if self.loss <= 0:
            return True
        key = (ga.key, gb.key)
        lost = self._lost.get(key)
        if lost is None:
            lost = self._lost[key] = bool(self.rng.random() < self.loss)
        return not lost
