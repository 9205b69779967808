"""Finding map files: the shipped maps folder, its listing, names to paths.

Both formats are maps: ``*.txt`` (ours) and ``*.map`` (Moving AI). Every
file-system problem (missing, too long a name, no permission, a link loop)
becomes a one-line ``MapError`` about the whole file.
"""

from __future__ import annotations

import errno
import os
import re
import stat
from pathlib import Path

from ..errors import MapError

SUFFIXES = (".txt", ".map")  # ours first: a bare name that has both means the .txt


def maps_dir() -> Path:
    """The shipped maps folder (the repo's ``maps/``), or ``$CSLAM_MAPS_DIR`` if set."""
    env = os.environ.get("CSLAM_MAPS_DIR")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "maps"


def list_maps() -> list[str]:
    """Names of the maps in ``maps_dir()``, numbers in natural order (what the game lists).

    A ``.txt`` map is listed by its stem; a ``.map`` file too, unless a ``.txt``
    of that stem exists, then as ``stem.map``. Each name is one ``resolve_map``
    accepts.
    """
    folder = maps_dir()
    try:
        files = [p for p in folder.iterdir() if p.suffix in SUFFIXES and p.is_file()]
    except OSError:
        return []
    stems = {p.stem for p in files if p.suffix == ".txt"}
    names = [p.stem if p.suffix == ".txt" or p.stem not in stems else p.name for p in files]
    return sorted(names, key=_natural)


def _natural(name: str) -> list[int | str]:
    """Sort key putting maze61 before maze121."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def resolve_map(name_or_path: str | os.PathLike[str]) -> Path:
    """An existing path as is, else a map name (``.txt`` or ``.map`` optional) in ``maps_dir()``.

    A missing path with a folder part is "no such map file"; a missing bare
    name lists the known names.
    """
    text = os.fspath(name_or_path) if isinstance(name_or_path, os.PathLike) else name_or_path
    if not isinstance(text, str):
        raise MapError("--map", 0, 0, f"a map is a name or a path, not {name_or_path!r}")
    if not text.strip():
        raise MapError("--map", 0, 0, "empty map name; see 'cslam maps list'")
    if "\0" in text:
        raise MapError(repr(text), 0, 0, "a map name cannot hold a NUL character")
    source, path = shown(text), Path(text)
    if _exists(path, source):
        return path
    if path.parent != Path(".") or path.name in ("", ".", ".."):
        raise MapError(source, 0, 0, _missing(path))
    stem = path.name
    if path.suffix in SUFFIXES:
        stem, suffixes = path.stem, (path.suffix,)
    else:
        suffixes = SUFFIXES
    for suffix in suffixes:
        candidate = maps_dir() / f"{stem}{suffix}"
        if _exists(candidate, source):
            return candidate
    known = ", ".join(list_maps()) or "none"
    raise MapError(source, 0, 0, f"no such map; known maps: {known}")


def shown(text: str) -> str:
    """A path as messages show it: as is, or quoted when it holds a line break or another
    control character (an error stays one line)."""
    return text if text.isprintable() else repr(text)


def _exists(path: Path, source: str) -> bool:
    """Whether ``path`` names something; False when missing, a MapError for other trouble."""
    try:
        os.stat(path)
    except FileNotFoundError:
        return False
    except NotADirectoryError:
        raise MapError(source, 0, 0, "no such map file (a part of the path is a file)") from None
    except OSError as err:
        raise MapError(source, 0, 0, problem_of(err, path)) from None
    return True


def _missing(path: Path) -> str:
    """Why a path that does not stat is missing: a dangling link or nothing there."""
    if path.is_symlink():
        return f"no such map file (a symbolic link to the missing {os.readlink(path)})"
    return "no such map file"


def problem_of(err: OSError, path: Path, verb: str = "read") -> str:
    """One line for a file-system error on a map path (``verb``: read or write)."""
    if err.errno == errno.ENAMETOOLONG:
        return f"file name too long for the file system ({len(str(path))} characters)"
    if err.errno == errno.ELOOP:
        return "symbolic link loop, not a map file"
    if err.errno in (errno.EACCES, errno.EPERM):
        return f"permission denied: cannot {verb} the map file or its folder"
    return f"cannot {verb} map file: {err.strerror or err}"


def is_regular(path: Path) -> bool:
    """A regular file (after links); a FIFO or device would hang or never end."""
    return stat.S_ISREG(os.stat(path).st_mode)
