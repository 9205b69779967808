"""A quick refusal test for merging (issue 6, swarm scale).

``merging.merge`` lays both maps on a canvas the size of their union before it
checks the overlap. In a large swarm most proposed merges are refused, so we
first check only the overlap, on two array slices, with the same rule
(``merging.conflicts``); a merge this passes is then built by ``merge`` as before.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .local_map import WALL, LocalMap
from .merging import AGREES, CONFLICTS, pair_codes


def overlap_conflicts(a: LocalMap, b: LocalMap, offset: tuple[int, int]) -> bool:
    """Does B, laid on A at ``offset`` (B's frame x is A's x + offset), contradict A?"""
    if kernels.loaded("clean_overlap"):
        return clean_agreement(a, b, offset) < 0
    mask, _ = overlap_conflict_mask(a, b, offset)
    return bool(mask.any())


def clean_agreement(a: LocalMap, b: LocalMap, offset: tuple[int, int]) -> int:
    """Agreeing cells (walls, equal landmarks) of B laid on A at ``offset``; -1 if any cell
    of the overlap conflicts (``merging.conflicts``). The compiled loop once the run
    loaded it (it stops at the first conflict: most of a guarded swarm's do)."""
    if kernels.loaded("clean_overlap"):
        sub_a, sub_b, _ = overlap_slices(a, b, offset)
        kernel = kernels.compiled("clean_overlap")
        return kernel(sub_a.view(np.uint8), sub_b.view(np.uint8), CONFLICTS, AGREES)
    pairs, _ = overlap_pairs(a, b, offset)
    if CONFLICTS.take(pairs).any():
        return -1
    return int(np.count_nonzero(AGREES.take(pairs)))


def agreeing_codes(a: LocalMap, b: LocalMap, offset: tuple[int, int]) -> np.ndarray:
    """The overlap's agreeing cells per code (index code - WALL; ``AGREES``: equal walls
    or landmark values), what the guard's confirmation weighs."""
    sub_a, sub_b, _ = overlap_slices(a, b, offset)
    agree = AGREES.take(pair_codes(sub_a, sub_b))
    return np.bincount(sub_a[agree].astype(np.intp) - WALL)


def clean_agreements(a: LocalMap, b: LocalMap, offsets: np.ndarray) -> list[int]:
    """``clean_agreement`` at each frame offset (rows of ``offsets``): one compiled call
    for all of them once the run loaded the kernel (the guard checks thousands of a
    pair's candidates a step), else one count each."""
    if not kernels.loaded("clean_overlaps") or len(offsets) == 0:
        return [clean_agreement(a, b, (int(r), int(c))) for r, c in offsets.tolist()]
    kernel = kernels.compiled("clean_overlaps")
    corners = np.array([[-a.origin[0], -a.origin[1]], [-b.origin[0], -b.origin[1]]], np.int64)
    return kernel(
        a.grid.view(np.uint8), b.grid.view(np.uint8), corners[0], corners[1],
        np.ascontiguousarray(offsets, np.int64), CONFLICTS, AGREES,
    ).tolist()  # fmt: skip


def conflict_cells(a: LocalMap, b: LocalMap, offset: tuple[int, int], limit: int):
    """(number of conflicting overlap cells, the first ``limit`` of them row-major in A's frame).

    What a refused merge reports (issue 11): the same rule and overlap as ``overlap_conflicts``.
    """
    mask, (top, left) = overlap_conflict_mask(a, b, offset)
    rows, cols = np.nonzero(mask)
    cells = tuple(zip((rows[:limit] + top).tolist(), (cols[:limit] + left).tolist()))
    return int(rows.size), cells


def overlap_conflict_mask(a: LocalMap, b: LocalMap, offset: tuple[int, int]):
    """The conflict mask of the overlap and the frame cell (in A) of its top-left corner."""
    pairs, corner = overlap_pairs(a, b, offset)
    return CONFLICTS.take(pairs), corner


def overlap_pairs(a: LocalMap, b: LocalMap, offset: tuple[int, int]):
    """The overlap's cell pairs (``merging.pair_codes``: index ``CONFLICTS`` or ``AGREES``
    with them) and the frame cell (in A) of its top-left corner."""
    sub_a, sub_b, corner = overlap_slices(a, b, offset)
    return pair_codes(sub_a, sub_b), corner


def overlap_slices(a: LocalMap, b: LocalMap, offset: tuple[int, int]):
    """The overlap as two aligned slices of A's and B's grids (empty when they do not
    touch) and the frame cell (in A) of its top-left corner ((0, 0) when empty)."""
    at, al, ab, ar = a.frame_bounds()
    bt, bl, bb, br = b.frame_bounds()
    top, left = max(at, bt + offset[0]), max(al, bl + offset[1])
    bottom, right = min(ab, bb + offset[0]), min(ar, br + offset[1])
    if top >= bottom or left >= right:
        return a.grid[:0, :0], b.grid[:0, :0], (0, 0)
    sub_a = a.grid[top - at : bottom - at, left - al : right - al]
    sub_b = b.grid[
        top - offset[0] - bt : bottom - offset[0] - bt,
        left - offset[1] - bl : right - offset[1] - bl,
    ]
    return sub_a, sub_b, (top, left)
