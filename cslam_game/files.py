"""Writing files so that a kill or a full disk never leaves half of one.

Maps (``cslam maps import/generate``), experiment outputs and the results file all
write through here: the new text goes to a temporary file beside the target, is
flushed to disk, and replaces the target in one rename, so what is on disk is
always either the old file or the whole new one.
"""

from __future__ import annotations

import itertools
import os
from pathlib import Path


def write_all(fd: int, data: bytes) -> None:
    """Write all of ``data`` to an open descriptor (``os.write`` may write less)."""
    done = 0
    while done < len(data):
        done += _write(fd, data[done:])


def _write(fd: int, data: bytes) -> int:
    """``os.write`` (a test replaces it with a writer whose disk fills up)."""
    return os.write(fd, data)


def replace_file(path: str | os.PathLike[str], data: bytes | str) -> None:
    """Write ``path`` whole through a temporary file beside it (text as UTF-8).

    What the rename costs, on purpose: the folder must be writable (not only the file);
    the new file has mode 0644 (less the umask) and replaces a symbolic link at ``path``
    rather than writing through it; the folder is not flushed, so after a power cut the
    old file may come back, never half of either. Each writer has its own temporary
    name (``temp_beside``), so two commands writing one file at once both finish and
    the last rename wins."""
    data = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = temp_beside(path)
    try:
        try:
            write_all(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:  # a full disk, or Ctrl-C / SIGTERM while writing: no part left
        drop_temp(tmp)
        raise


def temp_beside(path: str | os.PathLike[str]) -> tuple[int, Path]:
    """A new, empty file in ``path``'s folder, named for it and this writer
    (``.NAME.PID-K.tmp``, never one that exists): its descriptor and path."""
    path = Path(path)
    name = os.fsencode(path.name)[:TEMP_NAME_PART].decode(errors="ignore")  # (NAME_MAX)
    while True:
        tmp = path.with_name(f".{name}.{os.getpid()}-{next(_TEMPS)}.tmp")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644), tmp
        except FileExistsError:
            continue


def drop_temp(tmp: Path) -> None:
    """Remove a temporary file if the folder lets us (an append-only one does not)."""
    try:
        tmp.unlink(missing_ok=True)
    except OSError:
        pass


_TEMPS = itertools.count()
#: bytes of the target's name a temporary name keeps: with its dot, pid, count and suffix
#: it stays within 255 (NAME_MAX), however long a legal target name is
TEMP_NAME_PART = 200
