"""Best match percentage of every unmerged pair, for the status bar.

The simulation only asks the matcher whether a pair reaches AP; the status bar
shows how close each pair is, which needs the full best match (``min_agree``
0). On big maps that costs up to a few hundred milliseconds a pair, so results
are cached by both maps' (uid, version) and, in the window, computed in a
background thread that the frame never waits for: a shown value may be a
little older than the maps.
"""

from __future__ import annotations

import threading
import time

from ..core.matching import best_match
from ..core.rotation import turn_grid
from .snapshot import MapView, Snapshot

PAUSE_S = 0.2  #: the worker's rest between sweeps
Pair = tuple[int, int]  #: the two groups' keys, 0-based, lower first


def pair_stamp(a: MapView, b: MapView) -> tuple[int, int, int, int]:
    return (a.uid, a.version, b.uid, b.version)


#: the percentage shown while a map is still smaller than WS x WS (matching waits, SPEC)
TOO_SMALL = -1.0


def best_percent(
    a: MapView, b: MapView, ws: int, turns: tuple[int, ...] = (0,), table: str = "thesis"
) -> float:
    """The best window pair's percentage over B turned by ``turns``, TOO_SMALL while a map
    is smaller than WS x WS.

    With random headings the engine matches B turned four ways, so the bar shows
    the best of those (four times the work, only then).
    """
    best = TOO_SMALL
    for k in turns:
        match = best_match(a.grid, turn_grid(b.grid, table, k), ws)
        best = best if match is None else max(best, match.percent)
    return best


def shot_percent(a: MapView, b: MapView, shot: Snapshot) -> float:
    """``best_percent`` with the snapshot's WS, turns and landmark table."""
    turns = (0, 1, 2, 3) if shot.headings == "random" else (0,)
    return best_percent(a, b, shot.ws, turns, shot.landmarks)


class MatchStats:
    """Percentages by pair; ``refresh`` computes what changed (all of it, or within a budget)."""

    def __init__(self) -> None:
        self._values: dict[Pair, tuple[tuple, float]] = {}
        self._ws = 0
        self.version = 0  #: counts changes of the values (the window redraws on a change)
        #: the last ``percents`` answer, (snapshot, version, list): every frame asks, and
        #: with 100 robots sorting the 4,950 pairs again took a third of a frame
        self._listed: tuple | None = None

    def refresh(self, shot: Snapshot, budget_s: float | None = None) -> None:
        if shot.ws != self._ws:
            self._values.clear()
            self._ws = shot.ws
        deadline = None if budget_s is None else time.perf_counter() + budget_s
        for a, b in unmerged(shot):
            stamp = pair_stamp(a, b)
            old = self._values.get((a.key, b.key))
            if old is not None and old[0] == stamp:
                continue
            self._values[(a.key, b.key)] = (stamp, shot_percent(a, b, shot))
            self.version += 1
            if deadline is not None and time.perf_counter() >= deadline:
                return

    def percents(self, shot: Snapshot) -> list[tuple[Pair, float | None]]:
        """(pair, percent) of the unmerged pairs, best first; TOO_SMALL, then None (unknown)."""
        listed = self._listed
        if listed is not None and listed[0] is shot and listed[1] == self.version:
            return listed[2]
        out = []
        for a, b in unmerged(shot):
            value = self._values.get((a.key, b.key))
            out.append(((a.key, b.key), None if value is None else value[1]))
        out.sort(key=lambda item: 2.0 if item[1] is None else -item[1])
        self._listed = (shot, self.version, out)
        return out

    def reset(self) -> None:
        self._values.clear()
        self.version += 1


def unmerged(shot: Snapshot) -> list[tuple[MapView, MapView]]:
    gs = shot.groups
    return [(gs[i], gs[j]) for i in range(len(gs)) for j in range(i + 1, len(gs))]


class ThreadedStats(MatchStats):
    """Computes in a daemon thread on the newest snapshot it was shown."""

    def __init__(self) -> None:
        super().__init__()
        self._lock = threading.Condition()
        self._latest: Snapshot | None = None
        self._closed = False
        self._thread = threading.Thread(target=self._work, name="cslam-stats", daemon=True)
        self._thread.start()

    def refresh(self, shot: Snapshot, budget_s: float | None = None) -> None:
        with self._lock:
            if shot is not self._latest:
                self._latest = shot
                self._lock.notify_all()

    def percents(self, shot: Snapshot) -> list[tuple[Pair, float | None]]:
        with self._lock:
            return super().percents(shot)

    def reset(self) -> None:
        with self._lock:
            super().reset()

    def close(self) -> None:
        with self._lock:
            self._closed = True
            self._lock.notify_all()
        self._thread.join(timeout=5)

    def _work(self) -> None:
        done = None
        while True:
            with self._lock:
                while not self._closed and self._latest is done:
                    self._lock.wait()
                if self._closed:
                    return
                shot = self._latest
                if shot.ws != self._ws:
                    self._values.clear()
                    self._ws = shot.ws
                todo = [
                    (a, b)
                    for a, b in unmerged(shot)
                    if self._values.get((a.key, b.key), ((),))[0] != pair_stamp(a, b)
                ]
            for a, b in todo:
                value = shot_percent(a, b, shot)
                with self._lock:
                    self._values[(a.key, b.key)] = (pair_stamp(a, b), value)
                    self.version += 1
                    if self._closed or self._latest is not shot:
                        break
            else:
                done = shot
            time.sleep(PAUSE_S)  # at most a few sweeps a second: the window and the run come first
