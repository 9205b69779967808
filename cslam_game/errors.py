"""Errors a user can cause. Front ends print them in one line and exit with code 2."""

from __future__ import annotations


class CslamError(ValueError):
    """Bad input: a message for the user, never a traceback."""


class ConfigError(CslamError):
    """A ``SimConfig`` field (or the option that set it) is out of range or malformed."""


class MapError(CslamError):
    """A map file is unreadable or invalid. ``str()`` reads ``file:line:col: problem``
    (``file: problem`` when it concerns the whole file)."""

    def __init__(self, file: str, line: int, col: int, problem: str):
        self.file, self.line, self.col, self.problem = str(file), line, col, problem
        where = f"{self.file}:{line}:{col}" if line else self.file  # line 0: the whole file
        super().__init__(f"{where}: {problem}")
