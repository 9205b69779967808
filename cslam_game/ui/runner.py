"""Who steps the simulation: the caller (headless, tests) or a worker thread (the window).

On a big map with many robots one step can take far longer than a frame, so
the window steps in a worker thread and draws the newest snapshot; headless
runs and tests step in the caller, so every frame is reproducible. Both give
the same interface: ask for steps, ``poll`` for the newest snapshot, take the
merge events that happened since the last look.
"""

from __future__ import annotations

import threading
import time

from ..core.simulation import Simulation
from .snapshot import MergeEvent, Snapshot, Snapshotter
from .timeline import History

#: ``request(UNLIMITED)``: step as fast as possible until told otherwise
UNLIMITED = -1
#: at full speed the worker steps for this long per frame's request, then waits for the next
#: frame: the window (and the X server drawing it) keep their share of the CPU on small machines
SLICE_S = 0.014


class SyncRunner:
    """Steps in the caller's thread, inside ``poll``."""

    def __init__(self, sim: Simulation):
        self._generation = 0
        self._pending = 0
        self._events: list[MergeEvent] = []
        self._load(sim)

    def _load(self, sim: Simulation) -> None:
        self._generation += 1
        self._shots = Snapshotter(sim, self._generation)
        self.snapshot: Snapshot = self._shots.take()
        self.history = History()  #: every step's snapshot, for stepping back
        self.history.add(self.snapshot)
        self._pending = 0
        self._events.clear()

    @property
    def sim(self) -> Simulation:
        return self._shots.sim

    def restart(self, sim: Simulation) -> None:
        """Replace the run; nothing of the old one shows up afterwards."""
        self._load(sim)

    def request(self, steps: int) -> None:
        """Ask for ``steps`` more steps, or UNLIMITED; 0 cancels what is pending."""
        self._pending = steps if steps in (0, UNLIMITED) else max(self._pending, 0) + steps

    @property
    def busy(self) -> bool:
        return self._pending != 0 and not self.snapshot.finished

    def poll(self, budget_s: float | None = None) -> Snapshot:
        """Do pending steps (within ``budget_s`` seconds if given) and return the newest state.

        Without a budget, UNLIMITED runs to the end of the run (the core's cap bounds it).
        """
        deadline = None if budget_s is None else time.perf_counter() + budget_s
        while self._pending != 0 and not self.sim.finished:
            self.snapshot = self._shots.step()
            self.history.add(self.snapshot)
            self._events.extend(self.snapshot.events)
            if self._pending > 0:
                self._pending -= 1
            if deadline is not None and time.perf_counter() >= deadline:
                break
        return self.snapshot

    def take_events(self) -> list[MergeEvent]:
        events, self._events = self._events, []
        return events

    def close(self) -> None:
        self._pending = 0


class ThreadRunner(SyncRunner):
    """Steps in a daemon thread; ``poll`` only picks up what the thread published."""

    def __init__(self, sim: Simulation):
        self._lock = threading.Condition()
        self._closed = False
        self._slice_end = 0.0
        super().__init__(sim)
        self._thread = threading.Thread(target=self._work, name="cslam-sim", daemon=True)
        self._thread.start()

    def restart(self, sim: Simulation) -> None:
        with self._lock:
            self._load(sim)
            self._lock.notify_all()

    def request(self, steps: int) -> None:
        with self._lock:
            super().request(steps)
            self._slice_end = time.perf_counter() + SLICE_S
            self._lock.notify_all()

    def _idle(self) -> bool:
        if self._closed:
            return False
        if self._pending == 0 or self._shots.sim.finished:
            return True
        return self._pending == UNLIMITED and time.perf_counter() >= self._slice_end

    def poll(self, budget_s: float | None = None) -> Snapshot:
        with self._lock:
            return self.snapshot

    def take_events(self) -> list[MergeEvent]:
        with self._lock:
            return super().take_events()

    def close(self) -> None:
        with self._lock:
            self._closed = True
            self._pending = 0
            self._lock.notify_all()
        self._thread.join(timeout=5)

    def _work(self) -> None:
        while True:
            with self._lock:
                while self._idle():
                    self._lock.wait()
                if self._closed:
                    return
                shots = self._shots
            shot = shots.step()  # outside the lock: the window keeps drawing meanwhile
            with self._lock:
                if shots is not self._shots:
                    continue  # restarted while stepping: drop the old run's state
                self.snapshot = shot
                self.history.add(shot)
                self._events.extend(shot.events)
                if self._pending > 0:
                    self._pending -= 1
