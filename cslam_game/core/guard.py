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
next ones above AP get their chance in the same step. The other translations of the
ambiguity test are bounded by three FFT correlations (walls on free cells; walls on
walls plus landmarks on landmarks) and counted exactly only where the bound leaves
them (``family_rival.placements``, shared with the family test).
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from . import kernels
from .family_rival import ShiftBounds, SpectraCache, contested, size_class
from .local_map import WALL, YELLOW, LocalMap
from .matching import correlation_shape, from_spectrum, shift_spectrum
from .overlap import clean_agreement, clean_agreements
from .translation_rank import best_per_translation as candidates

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
    #: accepted within its pair, the other live maps not asked: ``choose``'s ``waits``
    #: said the placement cannot merge this step whatever they say (it waits)
    waiting: bool = False


def choose(
    a: LocalMap,
    b: LocalMap,
    ws: int,
    pairs: np.ndarray,
    min_overlap: float = 0.5,
    rivals: Callable[[], int] | None = None,
    conflicting: Offsets | set | None = None,
    others: Callable[[], Iterable[LocalMap]] | None = None,
    spectra: SpectraCache | None = None,
    waits: Callable[[tuple[int, int]], bool] | None = None,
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
    that agrees nearly as much makes the candidate ambiguous too; ``spectra``: their
    transforms kept for the pass (``family_rival.SpectraCache``). ``waits(offset)``: is
    that placement waiting for a confirmation it cannot get this step? For a candidate
    after the first, the family's answer then changes nothing (refused, no later
    candidate can pass: it would be rivalled by this one; accepted, it waits), so it is
    not asked (``Verdict.waiting``); the first candidate's refusal is counted, so it is.
    """
    if len(pairs) == 0:
        return Verdict(None)
    spectra = SpectraCache() if spectra is None else spectra
    first = None
    need = max(min_overlap * ws * ws, 1)
    ranked = candidates(pairs)
    rivalled = _rivalled(a, b, spectra)
    for k, agree in _counted(a, b, ranked, _unsettled(ranked, conflicting)):
        row = ranked[k].tolist()
        offset = (row[0] - row[2], row[1] - row[3])
        window_a, window_b = (row[0], row[1]), (row[2], row[3])
        if agree < 0 and conflicting is not None:
            conflicting.add(offset)
        reason = "conflict" if agree < 0 else "thin" if agree < need else "ambiguous"
        if reason == "ambiguous":
            floor = AMBIGUITY * agree
            if not (
                rivalled(offset, floor) or (rivals is not None and rivals() >= floor)
            ):  # no other translation or turn comes close: the pair's one placement
                refused = _first_refused(ranked, first, k)
                if k > 0 and waits is not None and waits(offset):
                    return Verdict(offset, row[4], window_a, window_b, k, refused, waiting=True)
                if others is None or not contested(a, b, offset, others(), floor, spectra):
                    return Verdict(offset, row[4], window_a, window_b, k, refused)
        if k == 0:
            first = (offset, row[4], window_a, window_b, reason)
    return Verdict(None, refused=len(ranked), first_refused=_first_refused(ranked, first, 1))


class Offsets:
    """A growing set of offsets that also tests many at once (``holds``): a guarded swarm
    checks thousands of candidates a step against the conflicts its pairs know. Kept as
    sorted int64 keys, 8 bytes an offset (a Python set of tuples took ~130: 100 robots
    on a 512x512 maze knew 1.75 million conflicting offsets by step 400)."""

    def __init__(self, offsets=()) -> None:
        self._keys = np.zeros(0, np.int64)  # sorted keys of the offsets added before
        self._new: set[int] = set()  # keys added since (merged into ``_keys`` when read)
        #: the last ``unsettled`` answer: (its candidate list, the set's size then, answer)
        self._last: tuple | None = None
        for offset in offsets:
            self.add(offset)

    def add(self, offset: tuple[int, int]) -> None:
        self._new.add((int(offset[0]) << 32) + int(offset[1]))

    def __contains__(self, offset) -> bool:
        key = (int(offset[0]) << 32) + int(offset[1])
        return key in self._new or self._kept(key)

    def __len__(self) -> int:
        self._flush()
        return len(self._keys)

    def __iter__(self):
        self._flush()
        for key in self._keys.tolist():
            row = (key + (1 << 31)) >> 32
            yield row, key - (row << 32)

    def __eq__(self, other) -> bool:
        return set(self) == set(other)

    __hash__ = None  # a mutable set

    def unsettled(self, ranked: np.ndarray) -> list[int]:
        """Indices of the candidates (rows of ``guard.candidates``) whose offset is not in
        the set; the answer is kept while the list and the set stay the same (the set
        only grows: its size says whether it changed), as they do for most pairs of a
        swarm from one proposal to the next."""
        last = self._last
        if last is not None and last[0]() is ranked and last[1] == len(self):
            return last[2]
        rows, cols = ranked[:, 0] - ranked[:, 2], ranked[:, 1] - ranked[:, 3]
        got = np.flatnonzero(~self.holds(rows, cols)).tolist()
        self._last = (weakref.ref(ranked), len(self), got)
        return got

    def holds(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Per (row, col) offset: is it in the set?"""
        self._flush()
        keys = _key(rows, cols)
        at = np.minimum(np.searchsorted(self._keys, keys), max(len(self._keys) - 1, 0))
        return self._keys[at] == keys if len(self._keys) else np.zeros(len(keys), bool)

    def _kept(self, key: int) -> bool:
        at = int(np.searchsorted(self._keys, key))
        return at < len(self._keys) and int(self._keys[at]) == key

    def _flush(self) -> None:
        """Merge the keys added since into the sorted ones: a few new keys a step go in
        by ``searchsorted`` (O(n); re-sorting the union cost 80 ms at 200,000 keys)."""
        if not self._new:
            return
        keys = self._keys
        if len(keys) + len(self._new) <= SMALL_SET:  # most pairs know a few: no numpy calls
            self._keys = np.array(sorted(self._new.union(keys.tolist())), np.int64)
        else:
            new = np.sort(np.fromiter(self._new, np.int64, len(self._new)))
            if len(keys):
                at = np.minimum(np.searchsorted(keys, new), len(keys) - 1)
                new = new[keys[at] != new]  # each key once
            self._keys = np.insert(keys, np.searchsorted(keys, new), new)
        self._new = set()


#: up to this many offsets a set is merged in plain Python (the median pair of a guarded
#: swarm knows one; numpy's sort, search and insert cost ~8 calls whatever the size)
SMALL_SET = 64


def _key(rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    return rows.astype(np.int64) * (1 << 32) + cols


def _unsettled(ranked: np.ndarray, conflicting: Offsets | set | None) -> list[int] | range:
    """Indices of the candidates not already known to conflict (those are refused as
    "conflict" without a look: a guarded swarm refuses thousands a step)."""
    if not conflicting:
        return range(len(ranked))
    if isinstance(conflicting, Offsets):
        return conflicting.unsettled(ranked)
    rows, cols = ranked[:, 0] - ranked[:, 2], ranked[:, 1] - ranked[:, 3]
    shifts = zip(rows.tolist(), cols.tolist())
    return [k for k, shift in enumerate(shifts) if shift not in conflicting]


#: candidates counted by the first compiled call (``_counted``); each next call counts twice
#: as many: most verdicts refuse every candidate, and an accepted one wastes less than half
FIRST_COUNT = 16


def _counted(a: LocalMap, b: LocalMap, ranked: np.ndarray, todo):
    """(index, clean agreement) of the candidates in ``todo``, in order, counted as the
    caller asks for them: once the run loaded the compiled count, in doubling chunks, one
    call a chunk (a Python call per candidate cost more); else one at a time."""
    if not kernels.loaded("clean_overlaps"):
        for k in todo:
            row = ranked[k].tolist()
            yield k, clean_agreement(a, b, (row[0] - row[2], row[1] - row[3]))
        return
    index = np.asarray(todo, np.intp)
    start, size = 0, FIRST_COUNT
    while start < len(index):
        chunk = index[start : start + size]
        offsets = ranked[chunk, 0:2] - ranked[chunk, 2:4]
        yield from zip(chunk.tolist(), clean_agreements(a, b, offsets))
        start, size = start + size, 2 * size


def _first_refused(ranked: np.ndarray, first: tuple | None, k: int) -> tuple | None:
    """``Verdict.first_refused`` once candidate ``k`` is accepted (or all are refused, k
    > 0): the best candidate's, a known conflict when the loop skipped it."""
    if first is not None or k == 0:
        return first
    row = ranked[0].tolist()
    return (
        (row[0] - row[2], row[1] - row[3]),
        row[4],
        (row[0], row[1]),
        (row[2], row[3]),
        "conflict",
    )


def _clean(a: LocalMap, b: LocalMap) -> np.ndarray:
    agree, conflicts = overlap_evidence(a.grid, b.grid)
    return np.where(conflicts == 0, agree, -1)


def best_clean(a: LocalMap, b: LocalMap) -> int:
    """Agreeing cells of B's best conflict-free translation onto A (-1: none)."""
    return int(_clean(a, b).max())


def _rivalled(a: LocalMap, b: LocalMap, spectra: SpectraCache):
    """``rivalled(offset, floor)``: does a conflict-free translation of B onto A other
    than ``offset`` agree on at least ``floor`` cells? Exact: ``family_rival.ShiftBounds``
    bounds every translation from three planes per map (made at the first question and
    kept for all the verdict's candidates; the maps' transforms in ``spectra`` for the
    pass) and counts only the shifts its bounds leave."""
    kept: list[ShiftBounds] = []

    def rivalled(offset, floor: float) -> bool:
        if not kept:
            shape = (
                size_class(a.shape[0] + b.shape[0] - 1), size_class(a.shape[1] + b.shape[1] - 1)
            )  # fmt: skip
            kept.append(ShiftBounds(a, b, spectra.get(a, shape), spectra.get(b, shape)))
        return kept[0].placed_elsewhere(offset, floor)

    return rivalled


def overlap_evidence(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Agreeing and conflicting cells of the whole overlap, for every array shift of B onto A.

    Laid out as ``matching.shift_correlation``: index [dr % H, dc % W]. A conflict is a
    wall on a free cell, or two landmarks of different values (both landmarks, less the
    equal ones); the equal landmarks are part of the agreement, so one spectrum serves
    both (spectra add: two inverse transforms in all).
    """
    codes = np.intersect1d(np.unique(a[a >= WALL]), np.unique(b[b >= WALL]))
    shape = correlation_shape(a.shape, b.shape)
    walls = shift_spectrum([(a == WALL, b == WALL)] if WALL in codes else [], shape)
    landmarks = shift_spectrum([(a == c, b == c) for c in codes if c >= 0], shape)
    free_a, free_b = (a == YELLOW) | (a >= 0), (b == YELLOW) | (b >= 0)
    clash = shift_spectrum([(a == WALL, free_b), (free_a, b == WALL), (a >= 0, b >= 0)], shape)
    return from_spectrum(walls + landmarks, shape), from_spectrum(clash - landmarks, shape)
