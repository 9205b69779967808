"""One memory budget for the one-hot rows of every window list (issue 14's bound).

A list's one-hot rows (``matching.onehot``: WS² x channels float32 per window,
~2.5 KB at WS 8) pay while other pairs of the same step score against them, but
cached inside each list they grew with the number of live maps and their size:
hundreds of megabytes on a 121x121 maze at WS 8, gigabytes for many large maps.
Here all lists share one budget; past it the rows used least recently are dropped
(and rebuilt if asked for again), so a result never changes, only the time of a
rebuild. Rows of a list that dies go with it (a weak reference, no cycle).
"""

from __future__ import annotations

import threading
import weakref
from collections import OrderedDict

import numpy as np

#: bytes of one-hot rows cached over all window lists at most
BUDGET = 1 << 26


class OneHotBudget:
    """Cached arrays keyed by (owner, key), least recently used first, within ``budget``
    bytes (one array larger than the budget is kept alone until the next one).

    Locked (re-entrantly: an owner's death may run ``_drop`` inside ``put``), as the
    game steps its run in a worker thread and an owner may die in any thread.
    """

    def __init__(self, budget: int = BUDGET):
        self.budget = budget
        self.bytes = 0
        self._lock = threading.RLock()
        self._held: OrderedDict[tuple[int, object], tuple[weakref.ref, np.ndarray]] = OrderedDict()

    def get(self, owner: object, key: object) -> np.ndarray | None:
        """The array cached for ``owner`` under ``key``, or None; marks it used."""
        with self._lock:
            entry = self._held.get((id(owner), key))
            if entry is None or entry[0]() is not owner:
                return None
            self._held.move_to_end((id(owner), key))
            return entry[1]

    def put(self, owner: object, key: object, array: np.ndarray) -> np.ndarray:
        """Cache ``array`` for ``owner`` (dropped when the owner dies), evicting the
        least recently used arrays beyond the budget; returns ``array``."""
        slot = (id(owner), key)
        with self._lock:
            self._drop(slot)
            ref = weakref.ref(owner, lambda ref, slot=slot: self._drop(slot, ref))
            self._held[slot] = (ref, array)
            self.bytes += array.nbytes
            while self.bytes > self.budget and len(self._held) > 1:
                self._drop(next(iter(self._held)))
        return array

    def _drop(self, slot: tuple[int, object], ref: weakref.ref | None = None) -> None:
        """Forget ``slot`` (only if it still belongs to ``ref``, when given: an id can
        be reused by a new owner after the old one died)."""
        with self._lock:
            entry = self._held.get(slot)
            if entry is not None and (ref is None or entry[0] is ref):
                del self._held[slot]
                self.bytes -= entry[1].nbytes

    def __len__(self) -> int:
        return len(self._held)


#: the budget every ``matching.Windows`` shares
ONEHOT_ROWS = OneHotBudget()
