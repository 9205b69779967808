"""Compiled kernels (optional ``numba``: ``pip install 'cslam-game[fast]'``).

Each kernel is plain Python that numba compiles; the callers keep a plain-Python
way as the reference and the fallback (numba missing, or ``CSLAM_NO_NUMBA=1``),
and the tests check them equal on random inputs. Compiled with ``cache=True``:
the first call of a fresh install compiles (2-7 s on a loaded 2-core machine) and
writes the cache beside the module; later processes load it (~0.5 s with the
import of numba, paid only by runs that use a kernel).
"""

from __future__ import annotations

import os

import numpy as np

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
            _compiled[name] = njit(cache=True, nogil=True)(globals()[f"_{name}"])
    return _compiled[name]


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


def _pairs_reaching(xb, xs, yb, ys, need, dense):
    """Window pairs agreeing on at least ``need`` cells: (i, j, agree) int64, row-major;
    None once more than ``dense`` of the pairs seen (after a first 4,096) pass the bound.

    ``xb``/``yb``: packed wall and landmark bits (``matching.pack_bits``), ``xs``/``ys``:
    the windows' codes. The common bits bound a pair's agreement; agreement is that
    bound less the cells where both hold different landmark values, counted until
    the pair cannot reach ``need`` (the same pairs as ``matching._block_pairs``). When
    most pairs pass the bound (a low AP) one matrix product scores them faster: the
    caller does that on None.
    """
    n, m = xs.shape[0], ys.shape[0]
    words, size = xb.shape[1], xs.shape[1]
    cap = 64
    out = np.empty((3, cap), np.int64)
    count = passed = 0
    for i in range(n):
        for j in range(m):
            common = 0
            for w in range(words):  # popcount (SWAR: LLVM makes it one instruction)
                v = xb[i, w] & yb[j, w]
                v = v - ((v >> np.uint64(1)) & np.uint64(_M1))
                v = (v & np.uint64(_M2)) + ((v >> np.uint64(2)) & np.uint64(_M2))
                v = (v + (v >> np.uint64(4))) & np.uint64(_M4)
                common += np.int64((v * np.uint64(_H01)) >> np.uint64(56))
            if common < need:
                continue
            passed += 1
            for k in range(size):
                a, b = xs[i, k], ys[j, k]
                if a >= 0 and b >= 0 and a != b:  # two landmarks, different values
                    common -= 1
                    if common < need:
                        break
            if common < need:
                continue
            if count == cap:
                cap *= 2
                grown = np.empty((3, cap), np.int64)
                grown[:, :count] = out[:, :count]
                out = grown
            out[0, count], out[1, count], out[2, count] = i, j, common
            count += 1
        seen = (i + 1) * m
        if seen >= 4096 and passed > dense * seen:
            return None
    return out[0, :count], out[1, :count], out[2, :count]


#: the plain-Python twin (the reference in tests; numpy warns of the popcount's
#: wrapping multiply there, which the compiled kernel does silently)
pairs_reaching_py = _pairs_reaching
