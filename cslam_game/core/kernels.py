"""Compiled kernels (optional ``numba``: ``pip install 'cslam-game[fast]'``).

Each kernel is plain Python that numba compiles; the callers keep a plain-Python
way as the reference and the fallback (numba missing, or ``CSLAM_NO_NUMBA=1``),
and the tests check them equal on random inputs. Compiled with ``cache=True``:
the first call of a fresh install compiles (2-7 s on a loaded 2-core machine) and
writes the cache beside the module; later processes load it (~0.5 s with the
import of numba, paid only by runs that use a kernel).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
import types
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from .local_map import WALL

_compiled: dict = {}


def compiled(name: str):
    """The compiled kernel ``name`` (numba, imported on first use: thesis runs never pay
    its ~0.4 s import), or None without numba or with ``CSLAM_NO_NUMBA`` set."""
    if name not in _compiled:
        try:
            if os.environ.get("CSLAM_NO_NUMBA"):
                raise ImportError("CSLAM_NO_NUMBA is set")
            from numba import njit
        except ImportError:
            _compiled[name] = None
        else:
            with _cache_lock():
                kernel = _jit(njit, globals()[f"_{name}"])
                _warm(name, kernel)
            _compiled[name] = kernel
    return _compiled[name]


#: seconds a process waits for the kernels' cache lock at most, over all its kernels (a
#: cold compile of every kernel takes 5-30 s on a loaded 2-core machine), and how often
#: it looks again; once a wait ran out, the process loads the rest unlocked
LOCK_WAIT_S = 120.0
LOCK_POLL_S = 0.05
_lock_deadline: list[float] = []  # (set at the process's first wait)


@contextmanager
def _cache_lock() -> Iterator[None]:
    """Hold this install's cache lock while numba compiles or loads a kernel.

    numba's cache is not safe for processes that save it at once (open numba issue
    4807: a data file can be listed under another signature), and a sweep's workers
    start together on a fresh install's cold cache. Waits ``LOCK_WAIT_S`` at most (a
    holder stopped with Ctrl-Z would block for ever); without ``fcntl`` (Windows), a
    writable temporary folder or locks on it, no lock. (``experiments.lock`` refuses
    a busy folder at once instead: a sweep must not wait for another.)
    """
    handle = _opened_lock()
    if handle is None:
        yield
        return
    with handle:
        _acquire(handle)
        yield


def _opened_lock():
    """The lock file opened for appending, or None where it cannot be locked."""
    try:
        import fcntl  # noqa: F401 (POSIX only)

        return open(cache_lock_path(), "a")  # (closed by the caller)
    except (ImportError, OSError):
        return None


def _acquire(handle) -> bool:
    """Lock ``handle``, waiting until the process's deadline; False: went on unlocked."""
    import fcntl

    if not _lock_deadline:
        _lock_deadline.append(time.monotonic() + LOCK_WAIT_S)
    while True:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            if time.monotonic() >= _lock_deadline[0]:
                return False
            time.sleep(LOCK_POLL_S)
        except OSError:  # a folder without locks (NFS without lockd, Lustre): none
            return False


def cache_lock_path() -> str:
    """The file ``_cache_lock`` locks: one per user and install (its caches are apart)."""
    install = os.path.dirname(os.path.realpath(__file__))
    tag = hashlib.sha256(install.encode()).hexdigest()[:12]
    uid = getattr(os, "getuid", lambda: 0)()
    return os.path.join(tempfile.gettempdir(), f"cslam-game-kernels-{uid}-{tag}.lock")


def _warm(name: str, kernel) -> None:
    """Call ``kernel`` once on tiny inputs of each type the engine passes it, so numba
    reads its cache (or compiles) now, at a run's start, and not within some step
    (0.1-0.3 s a kernel): ``loaded`` then means a call costs microseconds."""
    if name == "bfs_to_yellow":  # a padded grid as ``padded_flat`` makes: walls all round
        blocked, one = np.ones(9, np.uint8), np.zeros(1, np.int64)
        blocked[4] = 0  # (the search reads no bounds: an unwalled grid ran off its arrays)
        kernel(blocked, 3, one + 4, one + 4)
    elif name == "packed":
        kernel(np.zeros((1, 4), np.int8), 4)
    elif name == "pairs_reaching":
        planes = np.zeros((1, 6), np.uint64)
        kernel(planes, planes, 4, 1)
        kernel(planes, planes, 4, 1, True)
    elif name == "clean_overlap":  # whole grids and slices of them, the read-only tables
        from .merging import AGREES, CONFLICTS

        whole, part = np.zeros((2, 1), np.uint8), np.zeros((2, 2), np.uint8)[:, :1]
        for a in (whole, part):
            for b in (whole, part):
                kernel(a, b, CONFLICTS, AGREES)
    elif name == "clean_overlaps":  # whole grids, corners and offsets as the guard passes them
        from .merging import AGREES, CONFLICTS

        grid, corner = np.zeros((2, 1), np.uint8), np.zeros(2, np.int64)
        kernel(grid, grid, corner, corner, np.zeros((1, 2), np.int64), CONFLICTS, AGREES)


def _jit(njit, kernel):
    """``kernel`` compiled, the helpers it calls (``_HELPERS``) compiled with it: the
    kernel is rebuilt over a copy of this module's names where each helper is its
    compiled self, so the plain functions (the references) stay plain."""
    names = dict(globals())
    for helper in _HELPERS:
        names[helper] = njit(cache=True, nogil=True)(types.FunctionType(
            globals()[helper].__code__, names, helper
        ))  # fmt: skip
    rebuilt = types.FunctionType(kernel.__code__, names, kernel.__name__, kernel.__defaults__)
    rebuilt.__qualname__, rebuilt.__module__ = kernel.__qualname__, kernel.__module__
    return njit(cache=True, nogil=True)(rebuilt)


#: a run of at least this many free cells x robots loads the kernels it uses at its start
#: (``expect_run``): numba's import and the first calls (~0.5 s a process) pay back there;
#: smaller runs stay in numpy and plain Python and never import numba
RUN_MIN = 50_000


def expect_run(cells: int, robots: int, names: tuple[str, ...]) -> None:
    """A run of ``robots`` robots on ``cells`` free cells begins: load kernels ``names``
    if it is large enough (``RUN_MIN``), so even its small early calls take them."""
    if cells * robots >= RUN_MIN:
        for name in names:
            compiled(name)


def loaded(name: str) -> bool:
    """Has this process already compiled (or loaded) kernel ``name``? Then a call costs
    microseconds, and even small work is worth handing to it."""
    return _compiled.get(name) is not None


def _bfs_to_yellow(blocked, width, starts, yellow):
    """Per start (padded flat index; -1: none), BFS over cells not ``blocked``
    (neighbours N, E, S, W, FIFO) and, per yellow cell (padded flat indices), the path
    length (-1: not reached) and the first move of the search's path to it.

    The same search as ``planning.search_yellow`` per robot: a cell's first move is
    its parent's, the start's children take their own direction.
    """
    n = blocked.shape[0]
    robots, fields = starts.shape[0], yellow.shape[0]
    lengths = np.full((robots, fields), -1, np.int32)
    moves = np.zeros((robots, fields), np.int8)
    seen = np.empty(n, np.uint8)
    dist = np.empty(n, np.int32)
    first = np.empty(n, np.int8)
    queue = np.empty(n, np.int64)
    deltas = np.array([-width, 1, width, -1], np.int64)
    for who in range(robots):
        start = starts[who]
        if start < 0:
            continue
        seen[:] = blocked
        dist[:] = -1
        seen[start] = 1
        dist[start] = 0
        first[start] = -1
        queue[0] = start
        head, tail = 0, 1
        while head < tail:
            cell = queue[head]
            head += 1
            for d in range(4):
                nxt = cell + deltas[d]
                if seen[nxt]:
                    continue
                seen[nxt] = 1
                dist[nxt] = dist[cell] + 1
                first[nxt] = d if first[cell] < 0 else first[cell]
                queue[tail] = nxt
                tail += 1
        for k in range(fields):
            at = yellow[k]
            if at != start and dist[at] > 0:
                lengths[who, k] = dist[at]
                moves[who, k] = first[at]
    return lengths, moves


#: the plain-Python twin (the reference in tests)
bfs_to_yellow_py = _bfs_to_yellow


_M1, _M2, _M4 = 0x5555555555555555, 0x3333333333333333, 0x0F0F0F0F0F0F0F0F
_H01 = 0x0101010101010101


def _pairs_reaching(xp, yp, vbits, need, rising=False):
    """Window pairs agreeing on at least ``need`` >= 1 cells: (i, j, agree) int64,
    row-major. ``xp``/``yp``: the windows packed by ``_packed`` with ``vbits`` value
    bits. ``rising``: each pair listed raises ``need`` to its agreement + 1 (a tie
    loses to the earlier pair), so the last one listed is the first best
    (``matching.best_window_pair``).

    A pair's agreement is one popcount per 64 cells: walls on walls, or landmarks on
    landmarks whose value bits all match. Windows of up to 64 cells with values
    below 16 (every shipped table) take an unrolled loop.
    """
    n, m = xp.shape[0], yp.shape[0]
    words = xp.shape[1] // (2 + vbits)
    agree, hits = np.empty(m, np.int64), np.empty(m, np.int64)
    out = np.empty((3, 64), np.int64)
    count = 0
    for i in range(n):
        if words == 1 and vbits == 4:
            _row_of_six(xp, i, yp, agree)
        else:
            _row_of_any(xp, i, yp, vbits, words, agree)
        found = 0
        for j in range(m):
            if agree[j] >= need:
                hits[found] = j
                found += 1
                if rising:
                    need = agree[j] + 1
        if found == 0:
            continue
        if count + found > out.shape[1]:  # grown once per row, not per pair: an array
            grown = np.empty((3, 2 * (count + found)), np.int64)  # assigned in the inner
            grown[:, :count] = out[:, :count]  # loop costs numba reference counting
            out = grown  # on every pass
        for k in range(found):
            out[0, count], out[1, count], out[2, count] = i, hits[k], agree[hits[k]]
            count += 1
    return out[0, :count], out[1, :count], out[2, :count]


def _packed(cells, vbits):
    """(n, (2 + vbits) x words) uint64: per window (a row of codes), its wall cells,
    landmark cells and each bit of the landmark values, one bit per cell
    (``_pairs_reaching``; ``matching.Windows.planes``)."""
    n, size = cells.shape
    words = (size + 63) // 64
    packed = np.zeros((n, (2 + vbits) * words), np.uint64)
    one = np.uint64(1)
    for r in range(n):
        for k in range(size):
            code = np.int64(cells[r, k])
            bit, w = one << np.uint64(k % 64), k // 64
            if code == WALL:
                packed[r, w] |= bit
            elif code >= 0:
                packed[r, words + w] |= bit
                for v in range(vbits):
                    if (code >> v) & 1:
                        packed[r, (2 + v) * words + w] |= bit
    return packed


def _row_of_six(xp, i, yp, agree):
    """``agree[j]``: agreeing cells of packed window ``i`` of X and each window ``j`` of
    Y, for windows of one word and four value bits (unrolled: ~1.5 ns a pair)."""
    wall, land, v0, v1, v2, v3 = xp[i, 0], xp[i, 1], xp[i, 2], xp[i, 3], xp[i, 4], xp[i, 5]
    for j in range(agree.shape[0]):
        differ = (v0 ^ yp[j, 2]) | (v1 ^ yp[j, 3]) | (v2 ^ yp[j, 4]) | (v3 ^ yp[j, 5])
        agree[j] = _popcount((wall & yp[j, 0]) | (land & yp[j, 1] & ~differ))


def _row_of_any(xp, i, yp, vbits, words, agree):
    """``_row_of_six`` for any number of words and value bits."""
    for j in range(agree.shape[0]):
        total = 0
        for w in range(words):
            differ = np.uint64(0)
            for plane in range(2 * words + w, (2 + vbits) * words, words):
                differ |= xp[i, plane] ^ yp[j, plane]
            same = (xp[i, w] & yp[j, w]) | (xp[i, words + w] & yp[j, words + w] & ~differ)
            total += _popcount(same)
        agree[j] = total


def _popcount(v):
    """Set bits of a uint64 (SWAR; LLVM makes it one instruction)."""
    v = v - ((v >> np.uint64(1)) & np.uint64(_M1))
    v = (v & np.uint64(_M2)) + ((v >> np.uint64(2)) & np.uint64(_M2))
    v = (v + (v >> np.uint64(4))) & np.uint64(_M4)
    return np.int64((v * np.uint64(_H01)) >> np.uint64(56))


#: plain functions the kernels call (numba compiles them along: see ``compiled``)
_HELPERS = ("_row_of_six", "_row_of_any", "_popcount", "_clean_overlap")


#: the plain-Python twins (the references in tests; numpy warns of the popcount's
#: wrapping multiply there, which the compiled kernel does silently)
pairs_reaching_py = _pairs_reaching
packed_py = _packed


def _clean_overlap(a, b, conflicts, agrees):
    """Agreeing cells of two aligned grids (``a``, ``b``: int8 codes viewed as uint8),
    -1 at the first conflicting cell; ``conflicts``/``agrees``: the pair tables of
    ``merging`` (indexed by A's byte << 8 | B's byte), so the rule stays written once."""
    agree = 0
    for r in range(a.shape[0]):
        for c in range(a.shape[1]):
            k = (np.int64(a[r, c]) << 8) | np.int64(b[r, c])
            if conflicts[k]:
                return -1
            agree += agrees[k]
    return agree


#: the plain-Python twin (the reference in tests)
clean_overlap_py = _clean_overlap


def _clean_overlaps(a, b, a_corner, b_corner, offsets, conflicts, agrees):
    """``_clean_overlap`` of B laid on A at each frame offset (rows of ``offsets``); the
    corners: each grid's top-left frame cell. One call for the guard's many candidates
    of one pair (most conflict), instead of one each."""
    out = np.zeros(len(offsets), np.int64)
    (at, al), (bt, bl) = (a_corner[0], a_corner[1]), (b_corner[0], b_corner[1])
    for k in range(len(offsets)):
        dr, dc = offsets[k, 0], offsets[k, 1]
        top, left = max(at, bt + dr), max(al, bl + dc)
        bottom = min(at + a.shape[0], bt + b.shape[0] + dr)
        right = min(al + a.shape[1], bl + b.shape[1] + dc)
        if top < bottom and left < right:
            sub_a = a[top - at : bottom - at, left - al : right - al]
            sub_b = b[top - dr - bt : bottom - dr - bt, left - dc - bl : right - dc - bl]
            out[k] = _clean_overlap(sub_a, sub_b, conflicts, agrees)
    return out


#: the plain-Python twin (the reference in tests)
clean_overlaps_py = _clean_overlaps
