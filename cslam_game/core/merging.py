"""Joining two maps at a translation (thesis §4.2.7, SPEC "Merging").

Map B is laid on map A. Any conflict in the overlap (wall against free, or two
different landmark values) refuses the merge. Otherwise the union is one map in
A's frame: unknown takes the known value, yellow takes an overlapping landmark.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .local_map import UNKNOWN, WALL, YELLOW, LocalMap


@dataclass(frozen=True)
class Overlay:
    """Both maps placed on one canvas in A's frame (the union's extent)."""

    a: np.ndarray
    b: np.ndarray
    origin: tuple[int, int]


def overlay(a: LocalMap, b: LocalMap, offset: tuple[int, int]) -> Overlay:
    """Lay B (whose frame coordinate x is A's x + offset) on A, padding with unknown."""
    at, al, ab, ar = a.frame_bounds()
    bt, bl, bb, br = b.frame_bounds()
    bt, bl, bb, br = bt + offset[0], bl + offset[1], bb + offset[0], br + offset[1]
    top, left = min(at, bt), min(al, bl)
    shape = (max(ab, bb) - top, max(ar, br) - left)
    canvas_a = np.full(shape, UNKNOWN, dtype=np.int8)
    canvas_b = np.full(shape, UNKNOWN, dtype=np.int8)
    canvas_a[at - top : ab - top, al - left : ar - left] = a.grid
    canvas_b[bt - top : bb - top, bl - left : br - left] = b.grid
    return Overlay(canvas_a, canvas_b, (-top, -left))


def conflicts_by_rule(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cells where two aligned grids contradict each other: a wall against a free cell
    (yellow or landmark), or two different landmark values."""
    free_a = (a == YELLOW) | (a >= 0)
    free_b = (b == YELLOW) | (b >= 0)
    wall_vs_free = ((a == WALL) & free_b) | ((b == WALL) & free_a)
    return wall_vs_free | ((a >= 0) & (b >= 0) & (a != b))


def _pair_table(rule) -> np.ndarray:
    """``rule`` for every pair of int8 codes, indexed by (A's byte << 8) | B's byte."""
    codes = np.arange(256, dtype=np.uint8).view(np.int8)
    grid_a, grid_b = np.meshgrid(codes, codes, indexing="ij")
    table = rule(grid_a, grid_b).ravel()
    table.flags.writeable = False
    return table


#: ``conflicts_by_rule`` of every code pair: a guarded swarm tests ~1,000 small overlaps
#: a step, where one table look-up costs a third of the rule's ten array operations
CONFLICTS = _pair_table(conflicts_by_rule)


#: both cells informative (wall or landmark) and equal: they agree (SPEC "Matching")
AGREES = _pair_table(lambda a, b: (a == b) & (a >= WALL))


def pair_codes(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Each cell pair of two aligned int8 grids as one index into ``CONFLICTS``/``AGREES``."""
    index = a.view(np.uint8).astype(np.uint16) << 8
    index |= b.view(np.uint8)
    return index


def conflicts(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cells where two aligned int8 grids contradict each other (``conflicts_by_rule``)."""
    return CONFLICTS.take(pair_codes(a, b))


def union(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Union of two aligned, conflict-free grids: the more informed code wins per cell."""
    take_b = (a == UNKNOWN) | ((a == YELLOW) & (b >= 0))
    return np.where(take_b, b, a).astype(np.int8)


def merge(a: LocalMap, b: LocalMap, offset: tuple[int, int]) -> LocalMap | None:
    """The merged map in A's frame, or None when the overlap conflicts."""
    laid = overlay(a, b, offset)
    if conflicts(laid.a, laid.b).any():
        return None
    return LocalMap(union(laid.a, laid.b), laid.origin)


def frame_offset(a: LocalMap, b: LocalMap, shift: tuple[int, int]) -> tuple[int, int]:
    """Turn an array translation (B index -> A index) into a frame offset (B frame -> A frame)."""
    return (
        shift[0] - a.origin[0] + b.origin[0],
        shift[1] - a.origin[1] + b.origin[1],
    )
