"""Reading and writing map files of either format, chosen by the file's suffix.

``*.map`` is the Moving AI format (``movingai``), anything else ours
(``maptext``). Reading turns every problem, from the file system to the last
row, into a one-line ``MapError``.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import CslamError, MapError
from ..files import replace_file
from . import maptext, movingai
from .mapfind import is_regular, problem_of, resolve_map, shown
from .maptext import Grid
from .world import WorldMap


def is_movingai(path: str | os.PathLike[str]) -> bool:
    """Whether a path names a Moving AI map (by its ``.map`` suffix)."""
    return Path(path).suffix.lower() == ".map"


def load_map(path: str | os.PathLike[str]) -> WorldMap:
    """Read and validate a map file; any problem becomes a one-line ``MapError``."""
    source, text = _read_text(path)
    parse = movingai.parse_movingai if is_movingai(path) else maptext.parse_map
    return parse(text, source, name=Path(path).stem)


def read_map_grid(path: str | os.PathLike[str]) -> Grid:
    """A map file's grid with rows checked, before the connectivity check (for import)."""
    source, text = _read_text(path)
    read = movingai.read_movingai if is_movingai(path) else maptext.read_grid
    return read(text, source)


def open_map(name_or_path: str | os.PathLike[str]) -> WorldMap:
    """Load a map given by file path or by name in ``maps_dir()`` (what front ends accept)."""
    return load_map(resolve_map(name_or_path))


def format_for(world: WorldMap, path: str | os.PathLike[str]) -> str:
    """The text of ``world`` in the format ``path``'s suffix names."""
    return movingai.format_movingai(world) if is_movingai(path) else maptext.format_map(world)


def write_map(world: WorldMap, path: str | os.PathLike[str], comment: str | None = None) -> None:
    """Write ``world`` to ``path``; each line of ``comment`` becomes a ``;`` header line
    (our format only: a Moving AI file has no comments)."""
    header = ""
    if comment is not None and not is_movingai(path):
        header = "".join(f"; {ln}".rstrip() + "\n" for ln in comment.split("\n"))
    check_out(path, force=True)
    text = header + format_for(world, path)
    try:
        replace_file(path, text)  # never half a map: the old file or the whole new one
    except OSError as err:
        raise MapError(shown(str(path)), 0, 0, problem_of(err, Path(path), "write")) from None


def check_out(path: str | os.PathLike[str], force: bool) -> None:
    """Refuse, before any work, a map file to write that is a folder, that the file system
    rejects (too long a name, no permission) or that exists (unless ``force``)."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return  # a missing folder is reported by the write itself
    except (OSError, ValueError) as err:  # ValueError: a NUL in the path
        problem = problem_of(err, Path(path), "write") if isinstance(err, OSError) else str(err)
        raise MapError(shown(str(path)), 0, 0, problem) from None
    if stat.S_ISDIR(mode):
        raise MapError(shown(str(path)), 0, 0, "is a directory; give a file name for the map")
    if not force:
        raise CslamError(f"{path} exists; use --force to overwrite it")


def _read_text(path: str | os.PathLike[str]) -> tuple[str, str]:
    """The file's name for messages and its text (UTF-8, checked)."""
    source = shown(str(path))
    data = _read_bytes(Path(path), source)
    try:
        return source, data.decode("utf-8")
    except UnicodeDecodeError as err:
        line, col = _byte_position(data, err.start)
        bad = data[err.start]
        raise MapError(source, line, col, f"not UTF-8 text (byte 0x{bad:02x})") from None


def _read_bytes(path: Path, source: str) -> bytes:
    if "\0" in str(path):
        raise MapError(source, 0, 0, "a map path cannot hold a NUL character")
    try:
        if path.is_dir():
            raise MapError(source, 0, 0, "is a directory, not a map file")
        if not is_regular(path):  # a FIFO would hang
            raise MapError(source, 0, 0, "not a regular file, not a map file")
        return path.read_bytes()
    except FileNotFoundError:
        raise MapError(source, 0, 0, "no such map file") from None
    except OSError as err:
        raise MapError(source, 0, 0, problem_of(err, path)) from None


def _byte_position(data: bytes, index: int) -> tuple[int, int]:
    """1-based line and character column of byte ``index`` (the text before it is valid).

    CRLF, LF and a lone CR each end a line, as the readers count them.
    """
    before = data[:index].replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    start = before.rfind(b"\n") + 1
    return before.count(b"\n") + 1, len(before[start:].decode("utf-8")) + 1
