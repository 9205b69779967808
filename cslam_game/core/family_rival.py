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

import math
from collections.abc import Iterable

import numpy as np

from .local_map import WALL, LocalMap, free_mask
from .matching import correlation_shape
from .overlap import clean_agreement, overlap_conflicts

#: bytes of transforms a ``SpectraCache`` keeps (beyond it, transforms are made and let go)
SPECTRA_BUDGET = 128 * 2**20


def contested(
    a: LocalMap,
    b: LocalMap,
    offset: tuple[int, int],
    others: Iterable[LocalMap],
    floor: float,
    spectra: SpectraCache | None = None,
) -> bool:
    """Does another map hold a placement agreeing on at least ``floor`` cells that
    contradicts B on A at ``offset``: B on some C, or some C on A?

    Each third map C is correlated with A and with B at one size from a coarse ladder
    (``size_class``) just above C's extent plus the larger of A's and B's, so C's
    planes (``Spectra``) are transformed once, A's and B's once per size on the ladder, and through
    ``spectra`` once for every candidate of the same pass. (One size for the whole
    family, twice its largest map, made every small map pay for the largest; the values
    are the same at any size that holds the pair.)
    """
    spectra = SpectraCache() if spectra is None else spectra
    others, informed = list(others), {}
    for m in (a, b, *others):
        informed[id(m)] = spectra.informed(m)
    family = [c for c in others if informed[id(c)] >= floor]
    if not family:  # no C can agree on that many cells with anything
        return False
    rows, cols = max(a.shape[0], b.shape[0]), max(a.shape[1], b.shape[1])
    for c in family:
        shape = size_class(c.shape[0] + rows - 1), size_class(c.shape[1] + cols - 1)

        def reaching(x: LocalMap, y: LocalMap, shape=shape):
            """``placements`` of Y on X, none when the kept bound rules them all out."""
            found = spectra.bounds.evidence(
                x, y, informed[id(x)], informed[id(y)], floor,
                lambda: placements(x, y, floor, spectra.get(x, shape), spectra.get(y, shape)),
            )  # fmt: skip
            return () if found is None else found

        for o_cb in reaching(c, b):  # then C on A at offset - o_cb
            if overlap_conflicts(a, c, (offset[0] - o_cb[0], offset[1] - o_cb[1])):
                return True
        for o_ac in reaching(a, c):  # then B on C at offset - o_ac
            if overlap_conflicts(c, b, (offset[0] - o_ac[0], offset[1] - o_ac[1])):
                return True
    return False


def size_class(n: int) -> int:
    """The smallest of 16, 20, 24, 32, 40, 48, 64, ... (2^k times 1, 1.25 or 1.5) holding
    ``n``: few sizes, so a map's transforms serve many partners, each within 1.33x of
    the need per side (and fast: only factors 2, 3 and 5)."""
    need = max(n, 16)
    power = 1 << (need - 1).bit_length()  # the smallest power of two holding it
    half = power // 2
    return next(size for size in (half * 5 // 4, half * 3 // 2, power) if size >= need)


def placements(
    a: LocalMap,
    b: LocalMap,
    floor: float,
    sa: Spectra | None = None,
    sb: Spectra | None = None,
) -> tuple[list[tuple[int, int]], int]:
    """The frame offsets (B's frame x is A's x + offset) of B's conflict-free placements
    on A that agree on at least ``floor`` cells, and an upper bound on B's best
    conflict-free agreement on A (``BestBounds`` keeps it).

    ``sa``/``sb``: the maps' ``Spectra`` at one size holding the pair (made here when not
    given). Their correlations give, per shift, the walls on free cells (a conflict)
    and an upper bound on agreement (walls on walls, landmarks on landmarks); only the
    few shifts with no such conflict and a bound reaching the floor are counted
    exactly, on the overlap's cells (``overlap.clean_agreement``).
    """
    shifts, best = ShiftBounds(a, b, sa, sb).open_shifts(floor)
    found = []
    for offset in shifts:
        agree = clean_agreement(a, b, offset)
        best = max(best, agree)
        if agree >= floor:
            found.append(offset)
    return found, best


#: shifts ``ShiftBounds.placed_elsewhere`` turns into frame offsets at a time
PLACED_CHUNK = 16


class ShiftBounds:
    """Per shift of B onto A: the walls on free cells and the bound on agreement
    (``shift_bounds``), made once for every question a verdict asks of the pair, with
    each exact count kept."""

    def __init__(
        self, a: LocalMap, b: LocalMap, sa: Spectra | None = None, sb: Spectra | None = None
    ):
        if sa is None or sb is None:
            shape = correlation_shape(a.shape, b.shape)
            sa, sb = Spectra(a, shape), Spectra(b, shape)
        self.a, self.b = a, b
        clash, self.bound = shift_bounds(sa, sb)
        self.open = clash == 0
        self._agree: dict[tuple[int, int], int] = {}
        #: for ``placed_elsewhere``, asked of many floors: every open shift ranked once
        #: (flat indices, their bounds), and the first ones' frame offsets as asked
        self._ranked: tuple[np.ndarray, np.ndarray] | None = None
        self._offsets: list[tuple[int, int]] = []

    def open_shifts(self, floor: float) -> tuple[list[tuple[int, int]], int]:
        """The frame offsets whose shift puts no wall on a free cell and whose bound
        reaches ``floor``, highest bound first (ties row-major), and the best bound of
        the other shifts without such a conflict."""
        at, best = self._reaching(floor)
        return self._frame_offsets(at), best

    def _reaching(self, floor: float) -> tuple[np.ndarray, int]:
        """``open_shifts`` as flat indices [dr % H, dc % W]."""
        bound = self.bound.ravel()
        check = self.open.ravel() & (bound >= floor)
        best = int(bound[self.open.ravel() & ~check].max(initial=0))  # not counted: below
        at = np.flatnonzero(check)
        return at[np.argsort(-bound[at], kind="stable")], best

    def _frame_offsets(self, at: np.ndarray) -> list[tuple[int, int]]:
        """Flat indices [dr % H, dc % W] -> frame offsets (B's frame x is A's x + offset)."""
        (h, w), a, b = self.bound.shape, self.a, self.b
        rows, cols = np.divmod(at, w)
        rows = np.where(rows < a.shape[0], rows, rows - h)  # shifts >= 0, then the wrapped
        cols = np.where(cols < a.shape[1], cols, cols - w)
        rows += b.origin[0] - a.origin[0]
        cols += b.origin[1] - a.origin[1]
        return list(zip(rows.tolist(), cols.tolist()))

    def agreement(self, offset: tuple[int, int]) -> int:
        """``clean_agreement`` at a frame offset, counted once."""
        got = self._agree.get(offset)
        if got is None:
            got = self._agree[offset] = clean_agreement(self.a, self.b, offset)
        return got

    def placed_elsewhere(self, offset: tuple[int, int], floor: float) -> bool:
        """Is there a conflict-free placement of B on A other than ``offset`` agreeing on
        at least ``floor`` cells? ``placements``' answer, found sooner: the shifts are
        counted most promising first and the first one settles it (in an open room
        hundreds of shifts reach the floor: counting them all was 60 % of a run)."""
        if self._ranked is None:
            at, _ = self._reaching(-np.inf)
            self._ranked = at, -self.bound.ravel()[at]  # (negated: ascending, for searchsorted)
        at, bounds = self._ranked
        reach = int(np.searchsorted(bounds, -floor, side="right"))  # bounds >= floor
        for k in range(reach):
            if k == len(self._offsets):  # (thousands in an open room: framed as reached)
                self._offsets += self._frame_offsets(at[k : k + PLACED_CHUNK])
            o = self._offsets[k]
            if o != offset and self.agreement(o) >= floor:
                return True
        return False


class Spectra:
    """One map's wall, free and landmark cells as 2-D real FFTs at a given size, for
    ``shift_bounds`` against any other map; the three planes transformed by one call."""

    def __init__(self, local: LocalMap, shape: tuple[int, int]):
        grid = local.grid
        self.shape = shape
        planes = np.empty((3, *grid.shape), bool)
        np.equal(grid, WALL, out=planes[0])
        planes[1], planes[2] = free_mask(grid), grid >= 0
        self.stack = np.fft.rfft2(planes, shape)

    @property
    def wall(self) -> np.ndarray:
        return self.stack[0]

    @property
    def free(self) -> np.ndarray:
        return self.stack[1]

    @property
    def landmark(self) -> np.ndarray:
        return self.stack[2]

    @property
    def nbytes(self) -> int:
        return self.stack.nbytes


def shift_bounds(x: Spectra, y: Spectra) -> tuple[np.ndarray, np.ndarray]:
    """Per shift of Y's map onto X's, laid out [dr % H, dc % W] at the spectra's size:
    the walls lying on free cells (each a conflict, ``merging.conflicts``), and the
    walls on walls plus landmarks on landmarks (agreement can be no more: two
    landmarks may differ, which is a conflict too)."""
    sums = np.empty((2, *x.wall.shape), x.wall.dtype)
    np.multiply(x.wall, np.conj(y.free), out=sums[0])
    sums[0] += x.free * np.conj(y.wall)
    np.multiply(x.wall, np.conj(y.wall), out=sums[1])
    sums[1] += x.landmark * np.conj(y.landmark)
    clash, bound = np.rint(np.fft.irfft2(sums, x.shape)).astype(np.int32)
    return clash, bound


class SpectraCache:
    """The transforms of the guard's passes over the pairs (the family test asks for the
    same maps for every candidate it weighs), within ``SPECTRA_BUDGET`` bytes.

    A map is known by (uid, version) and the size, so a transform never outlives what
    it was made of. ``new_pass`` (called whenever a live map may have changed: a
    step's sensing, a merge) keeps only the transforms the last pass asked for: a map
    that changed is asked for under its new version, so its old ones go one pass
    later; one that did not (most of them after a merge) keeps its own."""

    def __init__(self, budget: int = SPECTRA_BUDGET):
        self.budget = budget
        self._kept: dict[tuple, Spectra] = {}
        self._used: set[tuple] = set()
        self._bytes = 0
        #: informative cells per (uid, version): every candidate of a pass counts the family
        self._informed: dict[tuple[int, int], int] = {}
        #: kept across passes: what each pair's evidence allowed (see ``BestBounds``)
        self.bounds = BestBounds()

    def new_pass(self) -> None:
        self._kept = {key: got for key, got in self._kept.items() if key in self._used}
        self._bytes = sum(got.nbytes for got in self._kept.values())
        self._used = set()
        self._informed = {}

    def informed(self, local: LocalMap) -> int:
        """The map's informative cells (walls and landmarks)."""
        key = (local.uid, local.version)
        got = self._informed.get(key)
        if got is None:
            got = self._informed[key] = int(np.count_nonzero(local.grid >= WALL))
        return got

    def get(self, local: LocalMap, shape: tuple[int, int]) -> Spectra:
        key = (local.uid, local.version, shape)
        self._used.add(key)
        got = self._kept.get(key)
        if got is None:
            got = Spectra(local, shape)
            if self._bytes + got.nbytes <= self.budget:
                self._kept[key] = got
                self._bytes += got.nbytes
        return got


class BestBounds:
    """Upper bounds on each ordered pair of maps' best conflict-free agreement, kept
    across steps: most third maps cannot reach the family test's floor anywhere, and
    this says so without transforming them again.

    While a map keeps its uid its cells only gain knowledge (a cell sensing overwrites
    makes the guard give the group a new map, ``pair_matching.TranslationBests`` relies
    on the same): a shift that conflicted still does, and a conflict-free shift gains at
    most one agreeing cell per cell either map newly knows. So a pair's best then, plus
    the informative cells both maps gained since, bounds its best now (a shift without
    overlap then started from 0). What is kept is itself a bound (``placements``
    counts only the shifts that could reach the floor), which serves the same. It
    serves the mirrored pair too: X on Y at a shift agrees and conflicts where Y on X
    does at the opposite shift, so both have the same best.
    """

    def __init__(self):
        #: (X uid, Y uid) -> (bound on the best clean agreement, X's and Y's informative
        #: cells then)
        self._seen: dict[tuple[int, int], tuple[int, int, int]] = {}

    def evidence(self, x: LocalMap, y: LocalMap, x_cells: int, y_cells: int, floor: float, make):
        """The placements ``make()`` finds (``placements``: offsets and a bound on the
        best, which is recorded), or None when the kept bound shows no shift can reach
        ``floor``; ``x_cells``/``y_cells``: informative cells now."""
        if self.bound(x, y, x_cells, y_cells) < floor:
            return None
        found, best = make()
        self._seen[(x.uid, y.uid)] = (max(best, 0), x_cells, y_cells)
        return found

    def bound(self, x: LocalMap, y: LocalMap, x_cells: int, y_cells: int) -> float:
        """The kept bound on Y's best conflict-free agreement on X, from the pair or its
        mirror, grown by the cells gained since (infinite when neither was seen)."""
        best = math.inf
        seen = self._seen.get((x.uid, y.uid))
        if seen is not None:
            best = seen[0] + (x_cells - seen[1]) + (y_cells - seen[2])
        seen = self._seen.get((y.uid, x.uid))
        if seen is not None:
            best = min(best, seen[0] + (y_cells - seen[1]) + (x_cells - seen[2]))
        return best

    def keep_only(self, uids: set[int]) -> None:
        """Forget pairs with a map that is gone (merged, replaced, or a turned copy)."""
        for key in [k for k in self._seen if not (k[0] in uids and k[1] in uids)]:
            del self._seen[key]

    def __len__(self) -> int:
        return len(self._seen)
