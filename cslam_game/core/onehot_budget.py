"""One memory budget for the one-hot rows of every window list (issue 14's bound).

A list's one-hot rows (``matching.onehot``: WS² x channels float32 per window,
~2.5 KB at WS 8) pay while other pairs of the same step score against them, but
cached inside each list they grew with the number of live maps and their size:
hundreds of megabytes on a 121x121 maze at WS 8, gigabytes for many large maps.
Here all lists share one budget; past it the rows used least recently are dropped
(and rebuilt if asked for again), so a result never changes, only the time of a
rebuild. Rows of a list that dies go at the next use of the budget (a weak reference,
no cycle).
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
    bytes (one array larger than the budget is kept alone until the next one). Anything
    with ``nbytes`` can be held: the pair matcher's kept lists share one such budget
    too (``pair_matching.KEPT_LISTS``).

    An owner's death only appends its weak reference to a list (a C call, not Python
    code: a signal's exception, a sweep worker's SIGTERM, cannot land in it and be
    lost); its arrays go at the next use of the budget. Locked, as the game steps its
    run in a worker thread.
    """

    def __init__(self, budget: int = BUDGET):
        self.budget = budget
        self.bytes = 0
        self._lock = threading.Lock()
        self._held: OrderedDict[tuple[int, object], tuple[weakref.ref, np.ndarray]] = OrderedDict()
        self._dead: list[weakref.ref] = []  #: references whose owner died
        self._slots: dict[int, tuple[int, object]] = {}  #: id of a held reference -> slot

    def get(self, owner: object, key: object) -> np.ndarray | None:
        """The array cached for ``owner`` under ``key``, or None; marks it used."""
        with self._lock:
            self._purge()
            entry = self._held.get((id(owner), key))
            if entry is None or entry[0]() is not owner:
                return None
            self._held.move_to_end((id(owner), key))
            return entry[1]

    def put(self, owner: object, key: object, array: np.ndarray) -> np.ndarray:
        """Cache ``array`` for ``owner`` (dropped once the owner dies), evicting the
        least recently used arrays beyond the budget; returns ``array``."""
        slot = (id(owner), key)
        with self._lock:
            self._purge()
            self._drop(slot)
            ref = weakref.ref(owner, self._dead.append)
            self._held[slot] = (ref, array)
            self._slots[id(ref)] = slot
            self.bytes += array.nbytes
            while self.bytes > self.budget and len(self._held) > 1:
                self._drop(next(iter(self._held)))
        return array

    def drop(self, owner: object, key: object) -> None:
        """Forget what ``owner`` holds under ``key`` (nothing if it holds nothing)."""
        with self._lock:
            self._purge()
            slot = (id(owner), key)
            entry = self._held.get(slot)
            if entry is not None and entry[0]() is owner:
                self._drop(slot)

    def _purge(self) -> None:
        """Drop the arrays of owners that died (caller holds the lock)."""
        while self._dead:
            ref = self._dead.pop()
            slot = self._slots.get(id(ref))
            entry = None if slot is None else self._held.get(slot)
            if entry is not None and entry[0] is ref:
                self._drop(slot)

    def _drop(self, slot: tuple[int, object]) -> None:
        """Forget ``slot`` (caller holds the lock)."""
        entry = self._held.pop(slot, None)
        if entry is not None:
            self._slots.pop(id(entry[0]), None)
            self.bytes -= entry[1].nbytes

    def __len__(self) -> int:
        with self._lock:
            self._purge()
            return len(self._held)


#: the budget every ``matching.Windows`` shares
ONEHOT_ROWS = OneHotBudget()
