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

from collections.abc import Iterable, Iterator

import numpy as np

from .local_map import WALL, LocalMap, free_mask
from .matching import fft_size
from .overlap import overlap_conflicts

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

    Every correlation shares one transform size (twice the largest side among the maps,
    rounded to a fast size), so each map's code planes are transformed once for both
    sides and, through ``spectra``, once for every candidate of the same pass (before:
    each pair of maps transformed both again; the values are the same).
    """
    family = [c for c in others if np.count_nonzero(c.grid >= WALL) >= floor]
    if not family:  # no C can agree on that many cells with anything
        return False
    maps = [a, b, *family]
    shape = (
        fft_size(2 * max(m.shape[0] for m in maps) - 1),
        fft_size(2 * max(m.shape[1] for m in maps) - 1),
    )
    spectra = SpectraCache() if spectra is None else spectra
    sa, sb = spectra.get(a, shape), spectra.get(b, shape)
    for c in family:
        sc = spectra.get(c, shape)
        for o_cb in placements(c, b, floor, clean_evidence(sc, sb)):  # then C on A at offset - o_cb
            if overlap_conflicts(a, c, (offset[0] - o_cb[0], offset[1] - o_cb[1])):
                return True
        for o_ac in placements(a, c, floor, clean_evidence(sa, sc)):  # then B on C at offset - o_ac
            if overlap_conflicts(c, b, (offset[0] - o_ac[0], offset[1] - o_ac[1])):
                return True
    return False


def placements(
    a: LocalMap, b: LocalMap, floor: float, clean: np.ndarray | None = None
) -> Iterator[tuple[int, int]]:
    """Frame offsets (B's frame x is A's x + offset) of B's conflict-free placements on A
    that agree on at least ``floor`` cells; ``clean``: ``clean_evidence`` of the two maps
    (computed here at their own size when not given)."""
    if clean is None:
        shape = (fft_size(a.shape[0] + b.shape[0] - 1), fft_size(a.shape[1] + b.shape[1] - 1))
        clean = clean_evidence(Spectra(a, shape), Spectra(b, shape))
    h, w = clean.shape
    for i, j in zip(*np.nonzero(clean >= floor)):
        dr = int(i) if i < a.shape[0] else int(i) - h  # shifts >= 0 first, negative ones wrap
        dc = int(j) if j < a.shape[1] else int(j) - w
        yield dr - a.origin[0] + b.origin[0], dc - a.origin[1] + b.origin[1]


class Spectra:
    """One map's code planes (each informative value, free cells, landmark cells) as
    2-D real FFTs at a given size, for ``clean_evidence`` against any other map."""

    def __init__(self, local: LocalMap, shape: tuple[int, int]):
        grid = local.grid
        self.shape = shape
        self.codes = {int(v) for v in np.unique(grid[grid >= WALL])}
        self.planes = {code: np.fft.rfft2(grid == code, shape) for code in self.codes}
        self.free = np.fft.rfft2(free_mask(grid), shape)
        self.landmark = np.fft.rfft2(grid >= 0, shape)
        self.none = np.zeros_like(self.free)  #: the transform of an empty plane

    def wall(self) -> np.ndarray:
        return self.planes.get(WALL, self.none)

    @property
    def nbytes(self) -> int:
        return (len(self.planes) + 3) * self.none.nbytes


class SpectraCache:
    """The transforms of one pass of the guard over the pairs (the family test asks for
    the same maps for every candidate it weighs), within ``SPECTRA_BUDGET`` bytes.

    ``new_pass`` empties it: the caller calls it whenever a live map may have changed
    (a step's sensing, a merge); a map is known by (uid, version) and the size."""

    def __init__(self, budget: int = SPECTRA_BUDGET):
        self.budget = budget
        self._kept: dict[tuple, Spectra] = {}
        self._bytes = 0

    def new_pass(self) -> None:
        self._kept.clear()
        self._bytes = 0

    def get(self, local: LocalMap, shape: tuple[int, int]) -> Spectra:
        key = (local.uid, local.version, shape)
        got = self._kept.get(key)
        if got is None:
            got = Spectra(local, shape)
            if self._bytes + got.nbytes <= self.budget:
                self._kept[key] = got
                self._bytes += got.nbytes
        return got


def clean_evidence(x: Spectra, y: Spectra) -> np.ndarray:
    """Agreeing cells of every shift of Y's map onto X's, -1 where the overlap conflicts:
    ``guard._clean``'s values (its ``overlap_evidence``: walls and equal landmarks agree;
    a wall on a free cell or two different landmarks conflict), laid out
    [dr % H, dc % W] at the spectra's size."""
    common = x.codes & y.codes
    same = sum((x.planes[c] * np.conj(y.planes[c]) for c in common if c >= 0), x.none)
    walls = x.wall() * np.conj(y.wall())
    clash = x.wall() * np.conj(y.free) + x.free * np.conj(y.wall())
    clash = clash + x.landmark * np.conj(y.landmark) - same
    agree = np.rint(np.fft.irfft2(same + walls, x.shape)).astype(np.int32)
    conflicts = np.rint(np.fft.irfft2(clash, x.shape)).astype(np.int32)
    return np.where(conflicts == 0, agree, -1)
