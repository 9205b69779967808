"""Window matching between two local maps (thesis §4.2.6, SPEC "Matching").

Definition: every WS x WS window fully inside map A is compared with every
WS x WS window fully inside map B; a cell pair agrees when both cells are
informative (wall or landmark value) and equal. The best pair wins, ties going
to the first in row-major order of A's window, then of B's.

A window pair (A at (i, j), B at (k, l)) implies the translation
t = (i - k, j - l) carrying B's array indices onto A's. For one translation the
scores of all its window pairs are box sums of one agreement image, so we
evaluate translations, not window pairs. On larger maps a cheap upper bound
first discards translations that cannot win: the agreement summed over the
whole overlap, computed for every translation at once by FFT correlation of
the per-code indicator images.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from . import kernels
from .local_map import UNKNOWN, WALL
from .onehot_budget import ONEHOT_ROWS

#: a code no map holds: A's uninformative cells become it, so plain equality is agreement
NEVER = -128
#: above this many (translation x cell) comparisons, prune translations by the FFT bound
DENSE_LIMIT = 60_000
#: above this many (window pair x cell) comparisons, match by translation instead
PAIR_LIMIT = 1 << 32
#: translations gathered per batch when the FFT bound prunes (bounds memory)
BATCH = 256
#: translations probed first, to set the pruning floor
PROBE = 64
#: prune only when fewer than this share of translations survive the bound
SPARSE = 0.3
#: (translation x cell) comparisons per dense block: keeps blocks in cache
CHUNK = 1 << 20


@dataclass(frozen=True)
class Match:
    """The best window pair: top-left array indices in A and in B, and its agreeing cells."""

    agree: int
    ws: int
    a_window: tuple[int, int]
    b_window: tuple[int, int]

    @property
    def percent(self) -> float:
        return 100.0 * self.agree / (self.ws * self.ws)

    @property
    def shift(self) -> tuple[int, int]:
        """Array translation: B's cell (r, c) lies on A's cell (r + dr, c + dc)."""
        return (self.a_window[0] - self.b_window[0], self.a_window[1] - self.b_window[1])


def required_agree(ap: float, ws: int) -> int:
    """Fewest agreeing cells whose percentage reaches AP (exact, no float rounding at the edge)."""
    need = int(np.ceil(ap * ws * ws / 100.0 - 1e-9))
    while need > 0 and (need - 1) * 100 >= ap * ws * ws:
        need -= 1
    while need * 100 < ap * ws * ws:
        need += 1
    return need


#: ``Windows.able``'s cached answer when every window is able
_EVERY = "every"


@dataclass(frozen=True)
class Windows:
    """A map's WS x WS windows that hold at least ``need`` informative cells, in row-major order.

    Only such windows can reach ``need`` agreeing cells, so a matcher needing AP
    compares these alone. Built once per map version and reused for every pair.
    """

    rows: np.ndarray  #: top-left array row of each window
    cols: np.ndarray  #: top-left array column of each window
    cells: np.ndarray  #: (n, ws * ws) the windows' codes
    ws: int
    need: int
    #: derived arrays (packed bits, sure cells, what changed, turn stacks), built on
    #: first use and dropped with the windows (one map version); one-hot rows are
    #: cached apart, within one budget for all lists (``onehot_budget``)
    _onehot: dict = field(default_factory=dict, compare=False, repr=False)

    def onehot(self, channels: int) -> np.ndarray:
        """The windows as float32 one-hot rows (see ``onehot``), cached within the budget
        all lists share (``onehot_budget``)."""
        got = ONEHOT_ROWS.get(self, channels)
        if got is None:
            got = ONEHOT_ROWS.put(self, channels, onehot(self.cells, channels))
        return got

    def sure(self) -> np.ndarray:
        """``sure_cells`` of the windows (cached)."""
        got = self._onehot.get("sure")
        if got is None:
            got = self._onehot["sure"] = sure_cells(self.cells)
        return got

    def channels(self) -> int:
        """One-hot channels this list needs: wall and landmark values 0 .. max."""
        got = self._onehot.get("channels")
        if got is None:
            got = self._onehot["channels"] = int(self.cells.max(initial=0)) + 2
        return got

    def informed(self) -> np.ndarray:
        """(n,) informative cells of each window (cached): a pair can agree on no more."""
        got = self._onehot.get("informed")
        if got is None:
            got = self._onehot["informed"] = np.count_nonzero(self.cells >= WALL, axis=1)
        return got

    def able(self, need: int) -> tuple[Windows, np.ndarray | None]:
        """The windows holding at least ``need`` informative cells, and their indices here
        (None: all of them), cached per ``need``: only these can reach ``need`` agreeing
        cells with any window, so a matcher needing more than the list's own ``need``
        compares these alone (exact, and most of a list late in a run when the
        matcher's floor has risen to a perfect 25 of 25)."""
        key = ("able", need)
        got = self._onehot.get(key)
        if got is None:
            index = np.flatnonzero(self.informed() >= need)
            if len(index) == len(self.rows):
                got = _EVERY  # not (self, None): a cycle through the cache outlives the map
            else:
                sub = Windows(self.rows[index], self.cols[index], self.cells[index], self.ws, need)
                sub._onehot["informed"] = self.informed()[index]
                if "bits" in self._onehot:
                    sub._onehot["bits"] = self._onehot["bits"][index]
                got = (sub, index)
            self._onehot[key] = got
        return (self, None) if got is _EVERY else got

    def planes(self, vbits: int) -> np.ndarray:
        """The windows packed for the compiled scorer (``kernels._packed``: wall,
        landmark and ``vbits`` value-bit planes; cached per ``vbits``)."""
        key = ("planes", vbits)
        got = self._onehot.get(key)
        if got is None:
            pack = kernels.compiled("packed") or kernels.packed_py  # (numba is there when
            got = self._onehot[key] = pack(self.cells, vbits)  # the scorer is loaded)
        return got

    def bits(self) -> np.ndarray:
        """(n, words) uint64: per cell 'is a wall' and 'is a landmark' bits, packed (cached).

        Two windows agree on a cell only if both are walls or both landmarks, so
        the number of common set bits of two rows bounds their agreement from
        above; AND and a popcount give it for many pairs in two vector operations.
        """
        got = self._onehot.get("bits")
        if got is None:
            got = self._onehot["bits"] = pack_bits(self.cells)
        return got


def pack_bits(cells: np.ndarray) -> np.ndarray:
    """(n, ws²) codes -> (n, words) uint64: per cell 'is a wall', then per cell 'is a
    landmark', packed little-endian into whole 64-bit words (``Windows.bits``)."""
    n, size = cells.shape
    flags = np.zeros((n, 64 * -(-2 * size // 64)), bool)
    np.equal(cells, WALL, out=flags[:, :size])
    np.greater_equal(cells, 0, out=flags[:, size : 2 * size])
    return np.packbits(flags, axis=1, bitorder="little").view(np.uint64)


def sure_cells(cells: np.ndarray) -> np.ndarray:
    """Codes with unknown and yellow made ``NEVER``: then equality is agreement."""
    sure = cells.copy()
    sure[cells < WALL] = NEVER
    return sure


def onehot(cells: np.ndarray, channels: int) -> np.ndarray:
    """(n, ws²) codes -> (n, ws² x channels) float32: a 1 for each informative cell's code.

    Channel 0 is wall, channel v + 1 landmark value v. The dot product of two rows
    is exactly the number of cells where two windows agree (both informative and
    equal), so scoring many window pairs is one matrix product (BLAS), exact in
    float32 for any window of up to 2^24 cells.
    """
    n, size = cells.shape
    hot = cells[:, :, None] == _channel_codes(channels)  # unknown and yellow match no channel
    return hot.reshape(n, size * channels).astype(np.float32)


def nonzero_2d(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.nonzero`` of a 2-D mask, row-major: the same arrays, 4x faster on small masks
    (numpy's n-dimensional path costs ~10 us a call; the flat one ~1 us)."""
    if mask.shape[1] == 0:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    return np.divmod(np.flatnonzero(mask), mask.shape[1])


@lru_cache(maxsize=64)
def _channel_codes(channels: int) -> np.ndarray:
    """The code of each one-hot channel: wall, then landmark values 0 .. channels - 2."""
    return _frozen(np.arange(WALL, channels - 1, dtype=np.int8))


def agreement(x: Windows, y: Windows) -> np.ndarray:
    """(len(x), len(y)) agreeing cells of every window pair, as exact float32 integers."""
    channels = max(x.channels(), y.channels())
    return counts_product(x.onehot(channels), y.onehot(channels).T)


#: bytes of the AND image per block of window pairs (bounds memory)
BLOCK = 1 << 22
#: up to this many (window pair x cell) comparisons, score every pair exactly at once
DIRECT_CELLS = 1 << 14
#: exact scoring by gathering cells pays while fewer than this share of pairs pass the bound
GATHER_SHARE = 0.15


def pairs_at_least(x: Windows, ia, y: Windows, jb, need: int, block: int | None = None):
    """Window pairs agreeing on at least ``need`` >= 1 cells: (i, j, agree), row-major.

    ``ia``/``jb`` select subsets (None: all); i and j index the subsets. The wall /
    landmark bound (``Windows.bits``) discards most pairs cheaply; the rest are
    scored exactly by comparing their cells (or, when many pass, by the one-hot
    product), so the result is exact.
    """
    parts = list(pair_blocks(x, ia, y, jb, Need(need), block))
    if len(parts) == 1:
        return parts[0]
    if not parts:
        return _NO_PAIRS
    return tuple(np.concatenate([part[k] for part in parts]) for k in range(3))


@dataclass
class Need:
    """The fewest agreeing cells a pair must have; a consumer of ``pair_blocks`` may raise
    it between blocks (pairs below what it keeps need not be scored at all)."""

    cells: int


def pair_blocks(x: Windows, ia, y: Windows, jb, need: Need, block: int | None = None):
    """``pairs_at_least`` in blocks of rows of ``x``, each (i, j, agree) as there (i into
    the subset), reading ``need.cells`` anew before each block.

    Memory stays bounded by the block (the AND image, ``block`` bytes) and what the
    consumer keeps, however many pairs reach ``need``. The compiled scorer, once the
    run loaded it, takes every block (``kernels._pairs_reaching``).
    """
    if kernels.loaded("pairs_reaching"):
        yield from _compiled_blocks(x, ia, y, jb, need, block)
        return
    if len(x.cells) * len(y.cells) * x.ws**2 <= DIRECT_CELLS:  # whole lists: cheap one-hot rows
        got = _pairs_scored(x, ia, y, jb, max(need.cells, 1))
        if len(got[0]):
            yield got
        return
    xb, xs = (x.bits(), x.sure()) if ia is None else (x.bits()[ia], sure_cells(x.cells[ia]))
    yb, ys = (y.bits(), y.cells) if jb is None else (y.bits()[jb], y.cells[jb])
    if not len(xs) or not len(ys):
        return
    channels = max(x.channels(), y.channels())
    y_hot = (y, jb)  # for B's one-hot rows, should a block need them
    block = BLOCK if block is None else block
    step = max(1, block // (8 * len(ys) * xb.shape[1]))  # bytes of the AND image
    for k in range(0, len(xs), step):
        i, j, agree = _block_pairs(
            xb[k : k + step], xs[k : k + step], yb, ys, max(need.cells, 1), channels, y_hot
        )
        if len(i):
            yield i + k, j, agree


def _compiled_blocks(x: Windows, ia, y: Windows, jb, need: Need, block: int | None):
    """``pair_blocks`` by the compiled scorer, in blocks of rows of X as numpy's path
    cuts them (``BLOCK`` bytes at 8 a pair): the consumer may raise ``need`` between."""
    vbits = value_bits(x, y)
    xp = x.planes(vbits) if ia is None else x.planes(vbits)[ia]
    yp = y.planes(vbits) if jb is None else y.planes(vbits)[jb]
    if not len(xp) or not len(yp):
        return
    scorer = kernels.compiled("pairs_reaching")
    step = max(1, (BLOCK if block is None else block) // (8 * len(yp)))
    for k in range(0, len(xp), step):
        i, j, agree = scorer(xp[k : k + step], yp, vbits, max(need.cells, 1))
        if len(i):
            yield i + k, j, agree


def value_bits(x: Windows, y: Windows) -> int:
    """Landmark value bits two lists are packed with for the compiled scorer: four for
    every shipped table (values 0-15), else all seven of an int8."""
    return 4 if max(x.channels(), y.channels()) - 2 < 16 else 7


_NO_PAIRS = (np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros(0, np.intp))


def _block_pairs(xb, xs, yb, ys, need: int, channels: int, y_hot):
    """One block of ``pairs_at_least``: ``xs`` are sure cells (see ``Windows.sure``);
    ``y_hot`` = (B's windows, subset): its one-hot rows, cached for a whole list."""
    i, j = nonzero_2d(_common_bits(xb, yb) >= need)
    if len(i) == 0:
        return _NO_PAIRS
    if len(i) > GATHER_SHARE * len(xs) * len(ys) and onehot_fits(len(ys), xs.shape[1], channels):
        y, jb = y_hot
        y_rows = y.onehot(channels) if jb is None else onehot(ys, channels)
        return _reaching_scores(counts_product(onehot(xs, channels), y_rows.T), need)
    agree = (xs[i] == ys[j]).sum(axis=1)
    keep = np.flatnonzero(agree >= need)
    return i[keep], j[keep], agree[keep]


#: bytes of one list's one-hot rows at most (else pairs are scored by gathering cells:
#: a whole-maze map's four turns at WS 8 would hold ~250 MB of them per map version)
ONEHOT_BYTES = 1 << 25


def onehot_fits(windows: int, size: int, channels: int) -> bool:
    """Are the one-hot rows of this many windows small enough to build (and cache)?"""
    return windows * size * channels * 4 <= ONEHOT_BYTES


def _common_bits(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(len(x), len(y)) counts of set bits two packed rows share."""
    common = np.bitwise_count(x[:, None, 0] & y[None, :, 0])  # uint8: up to 64 per word
    if x.shape[1] > 1:
        common = common.astype(np.int32)
    for word in range(1, x.shape[1]):
        common += np.bitwise_count(x[:, None, word] & y[None, :, word])
    return common


def _pairs_scored(x: Windows, ia, y: Windows, jb, need: int):
    """``pairs_at_least`` by one exact one-hot product: on few pairs, fewer numpy calls
    (the bound's bookkeeping costs more than scoring every pair)."""
    channels = max(x.channels(), y.channels())
    xo, yo = x.onehot(channels), y.onehot(channels)
    x_rows, y_rows = (xo if ia is None else xo[ia]), (yo if jb is None else yo[jb])
    return _reaching_scores(counts_product(x_rows, y_rows.T), need)


def _reaching_scores(scores: np.ndarray, need: int):
    """(i, j, agree) of the entries of an exact score matrix reaching ``need``, row-major."""
    i, j = nonzero_2d(scores >= need)
    return i, j, scores[i, j].astype(np.intp)


def candidate_windows(grid: np.ndarray, ws: int, need: int) -> Windows:
    """The windows of ``grid`` that could take part in a match of ``need`` agreeing cells."""
    h, w = grid.shape
    informative = grid >= WALL
    if min(h, w) < ws or np.count_nonzero(informative) < need:
        none = np.zeros(0, np.intp)
        return Windows(none, none, np.zeros((0, ws * ws), np.int8), ws, need)
    counts = box_sums(informative, ws)
    rows, cols = nonzero_2d(counts >= max(need, 1))
    cells = grid.ravel()[(rows * w + cols)[:, None] + window_offsets(ws, w)]
    return Windows(rows, cols, cells, ws, need)


def _frozen(array: np.ndarray) -> np.ndarray:
    """A cached array, read-only: every caller shares it."""
    array.flags.writeable = False
    return array


@lru_cache(maxsize=64)
def window_offsets(ws: int, width: int) -> np.ndarray:
    """Flat offsets of a window's cells from its top-left cell, in a grid of ``width``."""
    return _frozen((np.arange(ws)[:, None] * width + np.arange(ws)[None, :]).ravel())


def best_match(
    a: np.ndarray,
    b: np.ndarray,
    ws: int,
    min_agree: int = 0,
    windows: tuple[Windows, Windows] | None = None,
) -> Match | None:
    """The best window pair of SPEC's definition, or None.

    None when either map is smaller than WS x WS, or when the best pair has fewer
    than ``min_agree`` agreeing cells (so callers needing AP can skip work).
    ``windows`` may pass both maps' ``candidate_windows`` for ``min_agree``, cached.
    """
    if min(*a.shape, *b.shape) < ws:
        return None
    if min_agree >= 1:
        if windows is None:
            windows = candidate_windows(a, ws, min_agree), candidate_windows(b, ws, min_agree)
        wa, wb = windows
        if len(wa.cells) == 0 or len(wb.cells) == 0:
            return None
        if len(wa.cells) * len(wb.cells) * ws * ws <= PAIR_LIMIT:
            return best_window_pair(wa, wb)
    return best_by_translation(a, b, ws, min_agree)


def best_window_pair(wa: Windows, wb: Windows) -> Match | None:
    """Compare candidate windows pairwise; the first best in (A, B) row-major order wins."""
    if len(wa.cells) == 0 or len(wb.cells) == 0:
        return None
    need = max(wa.need, wb.need)
    few = len(wa.cells) * len(wb.cells) * wa.ws**2 <= DIRECT_CELLS
    if need >= 1 and kernels.loaded("pairs_reaching"):  # compiled, the bar rising as it goes
        scorer = kernels.compiled("pairs_reaching")
        vbits = value_bits(wa, wb)
        i, j, agree = scorer(wa.planes(vbits), wb.planes(vbits), vbits, need, True)
        return _window_match(wa, wb, i, j, agree, len(agree) - 1)
    if need >= 1 and not few:
        # only pairs reaching need can be returned: filter by the bound first
        i, j, agree = pairs_at_least(wa, None, wb, None, need)
        return _window_match(wa, wb, i, j, agree, int(agree.argmax()) if len(agree) else -1)
    scores = agreement(wa, wb)  # few pairs (or AP 0): score them all at once
    flat = int(scores.argmax())
    ia, ib = divmod(flat, scores.shape[1])
    agree = int(scores[ia, ib])
    if agree < max(wa.need, wb.need):
        return None
    a_window = (int(wa.rows[ia]), int(wa.cols[ia]))
    return Match(agree, wa.ws, a_window, (int(wb.rows[ib]), int(wb.cols[ib])))


def _window_match(wa: Windows, wb: Windows, i, j, agree, k: int) -> Match | None:
    """The ``k``-th of the listed window pairs (i, j, agree) as a Match (None: k < 0).
    Pairs come in row-major order, so the first maximum is the first best."""
    if k < 0:
        return None
    ia, ib = int(i[k]), int(j[k])
    a_window = (int(wa.rows[ia]), int(wa.cols[ia]))
    return Match(int(agree[k]), wa.ws, a_window, (int(wb.rows[ib]), int(wb.cols[ib])))


def best_by_translation(a: np.ndarray, b: np.ndarray, ws: int, min_agree: int = 0) -> Match | None:
    """Exact best over all translations.

    On large maps an FFT bound (agreement over the whole overlap) first discards
    translations that cannot beat a probe of the most promising ones, when that
    discards enough to pay for gathering the rest.
    """
    ha, wa = a.shape
    views = _aligned_views(a, b, ws)
    n_r, n_c = views.shape[:2]
    best = _Best(a.shape, b.shape, ws, min_agree)
    a = sure_cells(a)  # unknown and yellow agree with nothing
    if n_r * n_c * ha * wa > DENSE_LIMIT:
        bound = _overlap_totals(a, b, ws).ravel()
        probe = np.argsort(-bound, kind="stable")[:PROBE]
        best.offer(*_gathered(views, a, ws, probe))
        cand = np.flatnonzero(bound >= max(min_agree, best.agree, 1))
        if len(cand) < SPARSE * n_r * n_c:
            for start in range(0, len(cand), BATCH):
                best.offer(*_gathered(views, a, ws, cand[start : start + BATCH]))
            return best.match()
    rows = max(1, CHUNK // (n_c * ha * wa))
    o_c = np.arange(n_c)[None, :]
    for r0 in range(0, n_r, rows):
        block = views[r0 : r0 + rows]
        o_r = np.arange(r0, r0 + len(block))[:, None]
        best.offer(_window_scores(block, a, ws), o_r + 0 * o_c, o_c + 0 * o_r)
    return best.match()


def _gathered(views, a, ws, flat):
    """Scores of the listed translations (flat indices into the views), as a (n, 1) stack."""
    o_r, o_c = np.divmod(flat, views.shape[1])
    block = views[o_r, o_c][:, None]
    return _window_scores(block, a, ws), o_r[:, None], o_c[:, None]


def _window_scores(block: np.ndarray, a: np.ndarray, ws: int) -> np.ndarray:
    """Agreeing cells of every A window against the shifted B images of a (..., ha, wa) block."""
    return box_sums(block == a, ws)


def box_sums(images: np.ndarray, ws: int) -> np.ndarray:
    """WS x WS window sums of boolean images over the last two axes.

    Summed as WS shifted slices per axis: plain vector additions of one-byte
    values (small unsigned ints), far faster than running sums along an inner
    axis. A small single image is summed as two products with 0/1 band matrices
    instead: two calls instead of 2 x WS, the counts exact in float32.
    """
    h, w = images.shape[-2:]
    if images.ndim == 2 and h * w <= BAND_CELLS:
        return counts_product(
            counts_product(_band(h, ws), images.astype(np.float32)), _band(w, ws).T
        )
    dtype = np.uint8 if ws * ws <= 255 else np.uint16
    data = images.view(np.uint8) if dtype is np.uint8 else images.astype(dtype)
    rows = data[..., : h - ws + 1, :].copy()
    for u in range(1, ws):
        rows += data[..., u : u + h - ws + 1, :]
    out = rows[..., :, : w - ws + 1].copy()
    for v in range(1, ws):
        out += rows[..., :, v : v + w - ws + 1]
    return out


#: a single image of up to this many cells is box-summed by band matrix products
BAND_CELLS = 48 * 48


def counts_product(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``x @ y`` of 0/1 (or count) float32 matrices: exact counts. OpenBLAS can leave a
    stale floating-point "invalid" flag after a product (numpy issue 24067, OpenBLAS
    issue 1924), which numpy reports as a RuntimeWarning on valid results; no product
    of counts is invalid, so that flag is ignored here."""
    with np.errstate(invalid="ignore"):
        return x @ y


@lru_cache(maxsize=256)
def _band(n: int, ws: int) -> np.ndarray:
    """(n - ws + 1, n) float32: row i has ones in columns i .. i + ws - 1."""
    start = np.arange(n - ws + 1)[:, None]
    cols = np.arange(n)[None, :]
    return _frozen(((cols >= start) & (cols < start + ws)).astype(np.float32))


class _Best:
    """Running best window pair over blocks of translations, with SPEC's tie order."""

    def __init__(self, a_shape, b_shape, ws: int, min_agree: int):
        self.ha, self.wa = a_shape
        self.hb, self.wb = b_shape
        self.ws, self.min_agree = ws, min_agree
        self.agree, self.key = 0, None

    def offer(self, scores: np.ndarray, o_r: np.ndarray, o_c: np.ndarray) -> None:
        """Scores (L1, L2, ni, nj) of the translations at view indices o_r, o_c (L1, L2)."""
        ws = self.ws
        dr = (self.ha - ws - o_r)[..., None, None]
        dc = (self.wa - ws - o_c)[..., None, None]
        i = np.arange(self.ha - ws + 1)[:, None]
        j = np.arange(self.wa - ws + 1)[None, :]
        valid = (i >= dr) & (i - dr <= self.hb - ws) & (j >= dc) & (j - dc <= self.wb - ws)
        scores = scores * valid  # pairs with B's window off the map score 0, below any top
        top = int(scores.max())
        if top == 0 or top < self.agree:
            return
        t1, t2, ii, jj = np.nonzero(scores == top)
        kk, ll = ii - dr[t1, t2, 0, 0], jj - dc[t1, t2, 0, 0]
        first = np.lexsort((ll, kk, jj, ii))[0]
        key = (int(ii[first]), int(jj[first]), int(kk[first]), int(ll[first]))
        if top > self.agree or key < self.key:
            self.agree, self.key = top, key

    def match(self) -> Match | None:
        if self.key is None:  # every valid pair scores 0: the first pair in order wins
            return Match(0, self.ws, (0, 0), (0, 0)) if self.min_agree <= 0 else None
        if self.agree < self.min_agree:
            return None
        return Match(self.agree, self.ws, self.key[:2], self.key[2:])


def _aligned_views(a: np.ndarray, b: np.ndarray, ws: int) -> np.ndarray:
    """views[o_r, o_c] is B shifted onto A's array for translation (ha-ws-o_r, wa-ws-o_c)."""
    ha, wa = a.shape
    hb, wb = b.shape
    pr, pc = ha - ws, wa - ws
    padded = np.full((hb + 2 * pr, wb + 2 * pc), UNKNOWN, dtype=np.int8)
    padded[pr : pr + hb, pc : pc + wb] = b
    return sliding_window_view(padded, (ha, wa))


def _overlap_totals(a: np.ndarray, b: np.ndarray, ws: int) -> np.ndarray:
    """Agreeing cells over the whole overlap, per translation, laid out like the views."""
    ha, wa = a.shape
    hb, wb = b.shape
    codes = np.intersect1d(np.unique(a[a >= WALL]), np.unique(b[b >= WALL]))
    corr = shift_correlation([(a == code, b == code) for code in codes], a.shape, b.shape)
    dr = ha - ws - np.arange(ha + hb - 2 * ws + 1)
    dc = wa - ws - np.arange(wa + wb - 2 * ws + 1)
    return corr[np.ix_(dr % corr.shape[0], dc % corr.shape[1])]


def shift_correlation(pairs, a_shape, b_shape) -> np.ndarray:
    """Sum over (A image, B image) pairs of how many cells are set in both, per shift.

    Entry [dr % H, dc % W] counts cells x with A[x] and B[x - (dr, dc)] set: B shifted
    by (dr, dc) array cells onto A. Shifts range over every non-empty overlap. One FFT
    correlation (exact after rounding) serves all shifts at once.
    """
    shape = correlation_shape(a_shape, b_shape)
    return from_spectrum(shift_spectrum(pairs, shape), shape)


def correlation_shape(a_shape, b_shape) -> tuple[int, int]:
    """The FFT size ``shift_correlation`` lays every shift of B onto A in."""
    return fft_size(a_shape[0] + b_shape[0] - 1), fft_size(a_shape[1] + b_shape[1] - 1)


def shift_spectrum(pairs, shape) -> np.ndarray:
    """The summed spectrum of ``shift_correlation``'s pairs at FFT size ``shape``: spectra
    add, so sums and differences of correlations cost one inverse transform."""
    spectrum = np.zeros((shape[0], shape[1] // 2 + 1), dtype=np.complex128)
    for image_a, image_b in pairs:
        spectrum += np.fft.rfft2(image_a, shape) * np.conj(np.fft.rfft2(image_b, shape))
    return spectrum


def from_spectrum(spectrum: np.ndarray, shape) -> np.ndarray:
    """Counts per shift from a summed spectrum (exact after rounding)."""
    return np.rint(np.fft.irfft2(spectrum, shape)).astype(np.int32)


def fft_size(n: int) -> int:
    """A size >= n with only small prime factors (fast FFT)."""
    size = n
    while True:
        m = size
        for p in (2, 3, 5):
            while m % p == 0:
                m //= p
        if m == 1:
            return size
        size += 1
