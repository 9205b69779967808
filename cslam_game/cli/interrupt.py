"""Ctrl-C and SIGTERM as a clean stop: a finished step or run is kept, nothing traced back.

``cslam run`` checks ``Stop.requested`` between steps (the first signal waits
for the step to end, so the partial result is consistent; a second one stops at
once). ``cslam experiment`` raises at once: its pool is terminated and every
row written so far stays in results.csv.
"""

from __future__ import annotations

import os
import signal
import threading

from ..entry import leave_if_forked

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Stop:
    """Within ``with Stop(...) as stop:`` SIGINT and SIGTERM set ``stop.signum``;
    ``at_once`` (or a second signal) raises ``KeyboardInterrupt`` too."""

    def __init__(self, at_once: bool = False):
        self.at_once = at_once
        self.signum: int | None = None
        self._old: dict[int, object] = {}
        self._pid = 0  #: the process that set the handlers

    @property
    def requested(self) -> bool:
        return self.signum is not None

    @property
    def exit_code(self) -> int:
        """128 + the signal's number, as a shell reports it (130 Ctrl-C, 143 SIGTERM)."""
        return 128 + (self.signum or signal.SIGINT)

    def _handle(self, signum, frame) -> None:
        leave_if_forked(self._pid, signum)
        again = self.signum is not None
        self.signum = signum
        if self.at_once or again:
            raise KeyboardInterrupt

    def __enter__(self) -> Stop:
        if threading.current_thread() is threading.main_thread():  # signals need it
            self._pid = os.getpid()
            for sig in SIGNALS:
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old.clear()
