"""The merge guard (beyond the thesis; issue 5, ``SimConfig.merge_guard``).

The thesis merges at the best window pair whenever it reaches AP and the overlap
does not conflict. In corridors that repeat (a corridor turning a corner looks
like itself two cells on) that best pair can be a wrong place, with a small
overlap that happens not to conflict. The guard accepts a translation only when

1. its best window pair reaches AP,
2. the whole overlap agrees (no conflict),
3. the overlap carries evidence: at least ``min_overlap`` x WS² agreeing cells
   (``SimConfig.guard_overlap``, default 1.5: the overlap must agree on half a window
   more than one matched window can hold; in self-similar maps such as perfect mazes
   one window reaching AP is often chance, issue 12), and
4. it is unambiguous: no other conflict-free translation agrees on as much as
   ``AMBIGUITY`` times its agreement; with random headings (issue 12) none in any of
   B's four turns; and (``others``, issue 12 §2) no placement through another live map
   that contradicts it (``family_rival``).

Candidates are tried best first (SPEC's order), so when the best is refused the
next ones above AP get their chance in the same step. Agreement and conflicts of
every translation come from one set of FFT correlations.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from .family_rival import contested
from .local_map import WALL, YELLOW, LocalMap
from .matching import shift_correlation
from .overlap import overlap_conflict_mask
from .pair_matching import best_per_translation as candidates

#: refuse when another conflict-free translation agrees on this share of the candidate's cells
AMBIGUITY = 0.6


@dataclass(frozen=True)
class Verdict:
    """The accepted translation (None: all refused), its best window pair, and refusals."""

    offset: tuple[int, int] | None
    agree: int = 0
    window_a: tuple[int, int] = (0, 0)
    window_b: tuple[int, int] = (0, 0)
    refused: int = 0
    #: the best candidate (the thesis's choice) when it was refused: (offset, agreeing cells
    #: of its window pair, window A, window B, reason)
    first_refused: tuple | None = None


def choose(
    a: LocalMap,
    b: LocalMap,
    ws: int,
    pairs: np.ndarray,
    min_overlap: float = 0.5,
    rivals: Callable[[], int] | None = None,
    conflicting: set | None = None,
    others: Callable[[], Iterable[LocalMap]] | None = None,
) -> Verdict:
    """Pick the first candidate translation that passes the guard.

    ``pairs``: every window pair reaching AP, rows of (A window frame row, col,
    B window frame row, col, agreeing cells). ``rivals``: the agreement of the best
    conflict-free alignment of B's other turns (random headings); asked only when a
    candidate passes everything else. Each candidate's own overlap is counted on two
    array slices; the correlations of every translation (for rivals) are computed only
    once a candidate has passed the conflict and overlap tests. ``conflicting``: offsets
    known to conflict (maps only gain knowledge, so a conflict stays until a robot's
    sensing overwrites a cell; the caller forgets them then); new ones are added.
    ``others``: the other live maps, in every turn that is searched (asked only when a
    candidate passes everything else): a contradicting placement through one of them
    that agrees nearly as much makes the candidate ambiguous too.
    """
    if len(pairs) == 0:
        return Verdict(None)
    whole: list = []  # (clean agreement per translation, its two best), when first needed
    refused, first = 0, None
    need = max(min_overlap * ws * ws, 1)
    for row in candidates(pairs):
        offset = (int(row[0] - row[2]), int(row[1] - row[3]))
        window_a, window_b = (int(row[0]), int(row[1])), (int(row[2]), int(row[3]))
        if conflicting is not None and offset in conflicting:
            agree = -1
        else:
            agree = clean_agreement(a, b, offset)
            if agree < 0 and conflicting is not None:
                conflicting.add(offset)
        reason = "conflict" if agree < 0 else "thin" if agree < need else "ambiguous"
        if reason == "ambiguous":
            if not whole:
                clean = _clean(a, b)
                whole += [clean.ravel(), np.argsort(clean.ravel())[-2:], clean.shape]
            clean, top2, shape = whole
            shift = (offset[0] + a.origin[0] - b.origin[0], offset[1] + a.origin[1] - b.origin[1])
            at = (shift[0] % shape[0]) * shape[1] + shift[1] % shape[1]
            rival = clean[top2[0]] if top2[-1] == at else clean[top2[-1]]
            if rival < AMBIGUITY * agree and rivals is not None:
                rival = max(rival, rivals())
            floor = AMBIGUITY * agree
            if (
                rival < floor
                and others is not None
                and contested(a, b, offset, others(), floor, _clean)
            ):
                rival = floor  # a contradicting placement through another map
            if rival < AMBIGUITY * agree:
                return Verdict(offset, int(row[4]), window_a, window_b, refused, first)
        if first is None:
            first = (offset, int(row[4]), window_a, window_b, reason)
        refused += 1
    return Verdict(None, refused=refused, first_refused=first)


def clean_agreement(a: LocalMap, b: LocalMap, offset: tuple[int, int]) -> int:
    """Agreeing cells (walls, equal landmarks) of B laid on A at ``offset``; -1 if any cell
    of the overlap conflicts (``merging.conflicts``)."""
    mask, (top, left) = overlap_conflict_mask(a, b, offset)
    if mask.any():
        return -1
    if mask.size == 0:
        return 0
    h, w = mask.shape
    ra, ca = top + a.origin[0], left + a.origin[1]
    rb, cb = top - offset[0] + b.origin[0], left - offset[1] + b.origin[1]
    sub_a, sub_b = a.grid[ra : ra + h, ca : ca + w], b.grid[rb : rb + h, cb : cb + w]
    return int(np.count_nonzero((sub_a == sub_b) & (sub_a >= WALL)))


def _clean(a: LocalMap, b: LocalMap) -> np.ndarray:
    agree, conflicts = overlap_evidence(a.grid, b.grid)
    return np.where(conflicts == 0, agree, -1)


def best_clean(a: LocalMap, b: LocalMap) -> int:
    """Agreeing cells of B's best conflict-free translation onto A (-1: none)."""
    agree, conflicts = overlap_evidence(a.grid, b.grid)
    return int(np.where(conflicts == 0, agree, -1).max())


def overlap_evidence(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Agreeing and conflicting cells of the whole overlap, for every array shift of B onto A.

    Laid out as ``matching.shift_correlation``: index [dr % H, dc % W].
    """
    codes = np.intersect1d(np.unique(a[a >= WALL]), np.unique(b[b >= WALL]))
    agree = shift_correlation([(a == c, b == c) for c in codes], a.shape, b.shape)
    free_a, free_b = (a == YELLOW) | (a >= 0), (b == YELLOW) | (b >= 0)
    landmarks = [c for c in codes if c >= 0]
    clash = shift_correlation(
        [(a == WALL, free_b), (free_a, b == WALL), (a >= 0, b >= 0)], a.shape, b.shape
    )
    same_landmark = shift_correlation([(a == c, b == c) for c in landmarks], a.shape, b.shape)
    return agree, clash - same_landmark
