"""Output paths checked before any work: one line naming the option, never a traceback.

``cslam experiment --out`` and the game's ``--screenshot``/``--record`` call these
so a typo costs nothing: an existing file where a folder is wanted, a folder
where a file is wanted, a name longer than the file system allows, a place the
user may not write.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import CslamError


def check_out_dir(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """A folder that exists and is writable, or can be created (nothing is created)."""
    path = Path(path)
    _check_names(path, option)
    if path.exists():
        if not path.is_dir():
            raise CslamError(f"{option} {path}: is a file, not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise CslamError(f"{option} {path}: cannot write in that folder (permission denied)")
        return path
    _check_parent(path, option)
    return path


def check_out_file(path: str | os.PathLike[str], option: str) -> Path:
    """A file that may be written: not a folder, its folder writable or creatable."""
    path = Path(path)
    _check_names(path, option)
    if path.is_dir():
        raise CslamError(f"{option} {path}: is a folder, not a file")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise CslamError(f"{option} {path}: cannot write that file (permission denied)")
        return path
    _check_parent(path, option)
    return path


def _check_names(path: Path, option: str) -> None:
    if not str(path) or any(ch in str(path) for ch in "\0\r\n"):
        raise CslamError(f"{option} {str(path)!r}: not a usable path (empty or a line break)")
    limit = _name_max(path)
    for part in path.parts:
        if len(os.fsencode(part)) > limit:
            raise CslamError(
                f"{option} {part[:20]}...: a name of {len(os.fsencode(part))} bytes; "
                f"this file system allows at most {limit}"
            )


def _name_max(path: Path) -> int:
    """The longest file name the nearest existing folder's file system takes."""
    for folder in path.absolute().parents:
        try:
            if folder.is_dir():
                return os.pathconf(folder, "PC_NAME_MAX")
        except (OSError, ValueError):
            break
    return 255


def _check_parent(path: Path, option: str) -> None:
    """The nearest existing ancestor must be a folder we may write in."""
    for folder in path.absolute().parents:
        if folder.exists():
            if not folder.is_dir():
                raise CslamError(f"{option} {path}: {folder} is a file, not a folder")
            if not os.access(folder, os.W_OK | os.X_OK):
                raise CslamError(f"{option} {path}: cannot write in {folder} (permission denied)")
            return
