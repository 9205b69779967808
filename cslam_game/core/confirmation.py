"""The merge guard merges only a placement that new observations confirmed (issue 12 §2).

The guard's choice is the best of many hypotheses: every translation of every pair
of maps, thousands of pairs a step with 100 robots. A placement chosen as the best of
so many is partly chosen for its luck, so the cells that chose it cannot also prove
it. What can is evidence that did not take part in the choice: cells observed *after*
the guard first accepted it. So a first acceptance only records the placement and
which values its overlap agreed on; the merge happens at a later step when the guard
accepts the same placement of the same groups again and the cells that came to agree
since (new observations fell into the overlap and none conflicted) are evidence
enough.

How much is enough is a likelihood ratio. A fresh cell of value v agrees with
probability about f(v), the value's share of the two maps' informative cells, if
the placement is wrong (B's cell is then some other cell of the world) and always
if it is right: it weighs log2(1 / f(v)) bits, so a wall of a maze (half the cells)
weighs about one bit and a rare landmark value four or more. The placement is
merged once the fresh cells' bits reach the odds ``CONFIDENCE`` asks for, from even
odds: a more self-similar world (values more alike) asks for more cells. Treating
cells as independent overstates the evidence (the next cell of a corridor is
partly predictable), even odds understate it (the placement already passed the
guard's tests); measured, not assumed, in ``docs/RESULTS.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .local_map import WALL

#: a confirmed placement's posterior probability of being right, from even odds: the
#: guard aims at one wrong merge in a hundred (issue 12's goal for perfect mazes)
CONFIDENCE = 0.99
#: the evidence that takes: log2 of the odds ``CONFIDENCE`` stands for
EVIDENCE_BITS = math.log2(CONFIDENCE / (1 - CONFIDENCE))

#: (A's members, B's members, B's turn, frame offset)
Key = tuple[tuple[int, ...], tuple[int, ...], int, tuple[int, int]]


def value_counts(grid: np.ndarray) -> np.ndarray:
    """Informative cells of a grid per code (index: code - WALL, so walls first)."""
    codes = grid[grid >= WALL]
    return np.bincount(codes.astype(np.intp) - WALL)


def surprisal(*counts: np.ndarray) -> np.ndarray:
    """Bits a chance agreement on each code is worth where maps hold ``counts`` (per
    code, pooled): -log2 of the code's share (codes nobody holds weigh nothing: no
    cell can agree on them)."""
    pooled = np.zeros(max(len(c) for c in counts))
    for c in counts:
        pooled[: len(c)] += c
    bits = np.zeros(len(pooled))
    held = pooled > 0
    bits[held] = np.log2(pooled.sum() / pooled[held])
    return bits


def fresh_bits(now: np.ndarray, then: np.ndarray, weights: np.ndarray) -> float:
    """Bits of the agreeing cells in ``now`` beyond ``then`` (per-code counts)."""
    size = max(len(now), len(then))
    gained = np.zeros(size, np.intp)
    gained[: len(now)] += now
    gained[: len(then)] -= then
    np.clip(gained, 0, None, out=gained)
    bits = np.zeros(size)
    bits[: min(size, len(weights))] = weights[:size]
    return float(gained @ bits)


#: what happened to the placements, oldest first: (step, key, agreeing cells per code
#: at the first acceptance), or (step, key, None) when the record was dropped
LogEntry = tuple[int, Key, "np.ndarray | None"]


@dataclass
class Confirmations:
    """Placements the guard accepted once, with the step and agreeing cells per code then.

    ``log`` keeps every record made and dropped (append-only, like the refusal records),
    so the inspector can tell, at any past step, what a placement was waiting for."""

    first: dict[Key, tuple[int, np.ndarray]] = field(default_factory=dict)
    log: list[LogEntry] = field(default_factory=list)

    def confirmed(
        self, key: Key, step: int, agreeing: np.ndarray, weights: Callable[[], np.ndarray]
    ) -> bool:
        """Is this acceptance a confirmation: a later step whose newly agreeing cells
        weigh at least ``EVIDENCE_BITS`` (``weights``: bits per code, asked only then)?
        The first one is recorded."""
        if key not in self.first:
            self.first[key] = (step, agreeing)
            self.log.append((step, key, agreeing))
        return self.ready(key, step, agreeing, weights)

    def waits(
        self, key: Key, step: int, agreeing: np.ndarray, weights: Callable[[], np.ndarray]
    ) -> bool:
        """Was the placement accepted before, and is this acceptance no confirmation yet?
        Then ``confirmed`` would answer False and record nothing."""
        return key in self.first and not self.ready(key, step, agreeing, weights)

    def ready(
        self, key: Key, step: int, agreeing: np.ndarray, weights: Callable[[], np.ndarray]
    ) -> bool:
        """``confirmed``'s answer for a recorded placement (nothing is recorded)."""
        seen = self.first[key]
        if step <= seen[0] or agreeing.sum() <= seen[1].sum():
            return False
        return fresh_bits(agreeing, seen[1], weights()) >= EVIDENCE_BITS

    def keep_only(self, live: set[tuple[int, ...]], step: int) -> None:
        """Forget placements of groups that no longer exist (merged or split)."""
        for key in [k for k in self.first if not (k[0] in live and k[1] in live)]:
            del self.first[key]
            self.log.append((step, key, None))


def waiting(log: list[LogEntry], count: int, members: tuple) -> list[tuple[Key, int, np.ndarray]]:
    """The placements of groups ``members`` (0-based) waiting for confirmation after the
    first ``count`` log entries: (key, step first accepted, agreeing cells per code then)."""
    open_: dict[Key, tuple[int, np.ndarray]] = {}
    for step, key, codes in log[:count]:
        if (key[0], key[1]) != members:
            continue
        if codes is None:
            open_.pop(key, None)
        else:
            open_[key] = (step, codes)
    return [(key, step, codes) for key, (step, codes) in open_.items()]
