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
