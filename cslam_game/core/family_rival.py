"""The merge guard's rivals from the other live maps (issue 12 §2: many robots).

The guard's ambiguity test (``guard.choose``) compares a candidate placement of B on A
with B's other placements on A. With many robots the engine tests thousands of pairs
a step, so a fit that is unique within its own pair is still expected by chance
somewhere: in a perfect maze two robots that walked the same shape of corridor at two
different places fit each other well, and nothing else in A comes close. The other
live maps are samples of the same world, so they show how common the overlap's
pattern is: if B also fits some third map C, or C fits A, about as well, and that
placement contradicts the candidate, the evidence does not single out one place.

A third map's placement *contradicts* the candidate when, together with it, it lays
A and C (or B and C) on each other with a conflict. One that agrees there, or does
not touch them there, is no rival: the same place seen by three robots. The test
grows with the number of hypotheses by itself (one more map, one more chance for a
rival) and with how self-similar the world is (measured on the maps, not assumed).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

import numpy as np

from .local_map import WALL, LocalMap
from .overlap import overlap_conflicts

#: clean agreement of every array shift of B onto A (``guard._clean``'s layout)
CleanFn = Callable[[LocalMap, LocalMap], np.ndarray]


def contested(
    a: LocalMap,
    b: LocalMap,
    offset: tuple[int, int],
    others: Iterable[LocalMap],
    floor: float,
    clean: CleanFn,
) -> bool:
    """Does another map hold a placement agreeing on at least ``floor`` cells that
    contradicts B on A at ``offset``: B on some C, or some C on A?"""
    for c in others:
        if np.count_nonzero(c.grid >= WALL) < floor:
            continue  # C cannot agree on that many cells with anything
        for o_cb in placements(c, b, floor, clean):  # B on C: then C lies on A at offset - o_cb
            if overlap_conflicts(a, c, (offset[0] - o_cb[0], offset[1] - o_cb[1])):
                return True
        for o_ac in placements(a, c, floor, clean):  # C on A: then B lies on C at offset - o_ac
            if overlap_conflicts(c, b, (offset[0] - o_ac[0], offset[1] - o_ac[1])):
                return True
    return False


def placements(a: LocalMap, b: LocalMap, floor: float, clean: CleanFn) -> Iterator[tuple[int, int]]:
    """Frame offsets (B's frame x is A's x + offset) of B's conflict-free placements on A
    that agree on at least ``floor`` cells."""
    agree = clean(a, b)
    h, w = agree.shape
    for i, j in zip(*np.nonzero(agree >= floor)):
        dr = int(i) if i < a.shape[0] else int(i) - h  # shifts >= 0 first, negative ones wrap
        dc = int(j) if j < a.shape[1] else int(j) - w
        yield dr - a.origin[0] + b.origin[0], dc - a.origin[1] + b.origin[1]
