"""A set of small integers kept in sorted order, with the k-th smallest in O(log n).

What the generator needs to pick "a random dead end" exactly as
``np.flatnonzero(mask)[rng.integers(count)]`` would, without recomputing the
mask over the whole map after every change (a Fenwick tree over 0..n-1).
"""

from __future__ import annotations

from collections.abc import Iterable


class RankedSet:
    """Members of ``range(n)``; ``add``/``discard``/``kth`` cost O(log n)."""

    def __init__(self, n: int, members: Iterable[int] = ()):
        counts = [0] * (n + 1)
        size = 0
        for i in members:
            if not counts[i + 1]:
                counts[i + 1] = 1
                size += 1
        self._has = counts[1:]
        for i in range(1, n + 1):  # turn the 0/1 counts into Fenwick sums in O(n)
            j = i + (i & -i)
            if j <= n:
                counts[j] += counts[i]
        self._tree, self._n, self._size = counts, n, size
        self._top = 1 << (n.bit_length() - 1) if n else 0

    def __len__(self) -> int:
        return self._size

    def __contains__(self, i: int) -> bool:
        return bool(self._has[i])

    def add(self, i: int) -> None:
        if not self._has[i]:
            self._has[i] = 1
            self._size += 1
            tree, n = self._tree, self._n
            i += 1
            while i <= n:
                tree[i] += 1
                i += i & -i

    def discard(self, i: int) -> None:
        if self._has[i]:
            self._has[i] = 0
            self._size -= 1
            tree, n = self._tree, self._n
            i += 1
            while i <= n:
                tree[i] -= 1
                i += i & -i

    def kth(self, k: int) -> int:
        """The k-th smallest member (0-based); ``0 <= k < len(self)``."""
        tree, n = self._tree, self._n
        pos, step = 0, self._top
        while step:
            nxt = pos + step
            if nxt <= n and tree[nxt] <= k:
                pos = nxt
                k -= tree[nxt]
            step >>= 1
        return pos
