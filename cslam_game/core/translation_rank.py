"""Each translation's best window pair, in SPEC's order: the merge guard's candidates.

Rows (A window frame row, col, B window frame row, col, agreeing cells, ...) come from
the pair matcher; the guard tries translations best first (most agreeing cells, then A's
window row-major, B's following from the offset), one row per translation. The guard
asks for this on every proposal of a swarm, so it is tuned for thousands of short lists.
"""

from __future__ import annotations

import weakref

import numpy as np

#: up to this many rows ``best_per_translation`` sorts Python lists
FEW_PAIRS = 48


def best_per_translation(pairs: np.ndarray) -> np.ndarray:
    """Of rows (A frame row, col, B frame row, col, agreeing), each translation's first
    best: most agreeing, then A's window row-major (B's then follows from the offset).

    The guard asks for this on every proposal, so the five sort keys are packed into
    one integer (and the translation into another) where they fit in 63 bits: two
    1-D sorts instead of a five-key ``lexsort`` and a row-wise ``np.unique``.
    """
    if _RANKED.get(id(pairs)) is pairs:  # the guard ranks what ``pairs_above`` ranked
        return pairs
    ranked = _ranked(pairs)
    ranked.flags.writeable = False  # (so it stays what was ranked)
    _RANKED[id(ranked)] = ranked
    return ranked


def ranked_copy(ranked: np.ndarray, dtype) -> np.ndarray:
    """A list ``best_per_translation`` returned, copied to ``dtype`` (to keep it smaller)
    and known as ranked too: a kept copy handed back unchanged is not ranked again."""
    copy = ranked.astype(dtype)
    copy.flags.writeable = False
    _RANKED[id(copy)] = copy
    return copy


#: the lists ``best_per_translation`` returned and still alive (an entry leaves with its
#: list, so an id is never mistaken for a later list's)
_RANKED: weakref.WeakValueDictionary = weakref.WeakValueDictionary()


def _ranked(pairs: np.ndarray) -> np.ndarray:
    if len(pairs) <= FEW_PAIRS:  # numpy's per-call cost would dominate: sort Python rows
        rows = sorted(pairs.tolist(), key=lambda r: (-r[4], r[0], r[1], r[2], r[3]))
        firsts, seen = [], set()
        for row in rows:
            shift = (row[0] - row[2], row[1] - row[3])
            if shift not in seen:
                seen.add(shift)
                firsts.append(row)
        return np.array(firsts, dtype=pairs.dtype).reshape(-1, pairs.shape[1])
    keys = (-pairs[:, 4], pairs[:, 0], pairs[:, 1], pairs[:, 2], pairs[:, 3])
    rank = _packed(keys)
    order = np.lexsort(keys[::-1]) if rank is None else np.argsort(rank, kind="stable")
    ranked = pairs[order]
    shift = _packed((ranked[:, 0] - ranked[:, 2], ranked[:, 1] - ranked[:, 3]))
    if shift is None:
        _, first = np.unique(ranked[:, 0:2] - ranked[:, 2:4], axis=0, return_index=True)
    else:
        _, first = np.unique(shift, return_index=True)
    return ranked[np.sort(first)]


def _packed(columns: tuple[np.ndarray, ...]) -> np.ndarray | None:
    """One int64 per row ordering as the columns do lexicographically (first column
    first), or None when their spans do not fit in 63 bits."""
    key, span = np.zeros(len(columns[0]), np.int64), 1
    for column in columns:
        low = int(column.min())
        width = int(column.max()) - low + 1
        span *= width
        if span >= 1 << 62:
            return None
        key = key * width + (column - low)
    return key
