"""One sweep per output folder: ``OUT/experiment.lock`` names the sweep writing there.

Two sweeps into one folder would both run everything and double the rows, so
the second is refused while the first lives. The lock is an ``flock`` on the
file, which the kernel drops when its holder dies (even by ``kill -9``): a lock
file left by a dead sweep is detected and taken over, with a note. The file's
text (pid, host, start time, command) is for the message, never the verdict,
so a reused pid cannot keep a folder locked.
"""

from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path

from ..errors import CslamError

try:
    import fcntl
except ImportError:  # not POSIX (Windows): the lock file is written, but nothing enforces it
    fcntl = None

LOCK_NAME = "experiment.lock"

#: descriptors of the locks this process holds: a forked child (a pool worker) closes its
#: copies, so the lock lives exactly as long as its sweep, not as long as a dying worker
_HELD: set[int] = set()


def _close_in_child() -> None:
    for fd in list(_HELD):
        try:
            os.close(fd)  # the parent's descriptor keeps the flock
        except OSError:
            pass
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_in_child)


class FolderLock:
    """``with FolderLock(out, command):`` holds ``out/experiment.lock`` or refuses in one line."""

    def __init__(self, folder: str | os.PathLike[str], command: str = ""):
        self.path = Path(folder) / LOCK_NAME
        self.command = command
        self.notes: list[str] = []  #: e.g. a stale lock taken over
        self._fd: int | None = None

    def acquire(self) -> FolderLock:
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                if fcntl is not None:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = describe(_read(fd))
                os.close(fd)
                raise CslamError(
                    f"{self.path.parent} is in use by another sweep ({holder}); wait for it "
                    "to end, or use another --out"
                ) from None
            except OSError:
                os.close(fd)
                raise
            if _same_file(fd, self.path):
                break
            os.close(fd)  # the holder removed that file as we opened it: lock the new one
        old = _read(fd)
        if old:  # a lock file nobody holds: its sweep died without removing it
            self.notes.append(
                f"{self.path}: took over the lock of a sweep that ended ({describe(old)})"
            )
        mine = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "started": time.strftime("%Y-%m-%d %H:%M:%S %z"),
            "command": self.command,
        }
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(mine) + "\n").encode(), 0)
        self._fd = fd
        _HELD.add(fd)
        return self

    def release(self) -> None:
        if self._fd is not None:
            fd, self._fd = self._fd, None
            _HELD.discard(fd)
            try:
                self.path.unlink(missing_ok=True)  # still ours: nobody else could take it
            finally:
                os.close(fd)  # the flock goes with the last descriptor

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def _same_file(fd: int, path: Path) -> bool:
    try:
        here, there = os.fstat(fd), os.stat(path)
    except FileNotFoundError:
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)


def _read(fd: int) -> dict:
    try:
        data = os.pread(fd, 4096, 0)
        found = json.loads(data.decode("utf-8")) if data.strip() else {}
    except (OSError, ValueError):
        return {"pid": "?"}  # unreadable text: still someone's lock
    return found if isinstance(found, dict) else {"pid": "?"}


def describe(holder: dict) -> str:
    """``pid 123 on host, since 2026-12-14 22:00:00 +0000`` from a lock file's text."""
    words = f"pid {holder.get('pid', '?')}"
    if holder.get("host"):
        words += f" on {holder['host']}"
    if holder.get("started"):
        words += f", since {holder['started']}"
    return words
