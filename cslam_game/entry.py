"""The console scripts ``cslam`` and ``cslam-game``: import the command, then run it.

The commands import numpy, the engine and (for the game) pygame, which takes a moment;
a Ctrl-C in that moment would print a traceback from inside an import. Here the import
happens inside the handler, so it stops with "interrupted" and exit 130 like a Ctrl-C
later on (this module and the package's ``__init__`` import nothing heavy). A SIGTERM
in that moment stops it the same way (exit 143); the command then sets its own.
"""

from __future__ import annotations

import importlib
import signal
import sys


def cslam() -> int:
    """``cslam``: the headless commands (``cli.main``)."""
    return _run("cslam_game.cli", "cslam")


def game() -> int:
    """``cslam-game``: the interactive game (``ui.app.main``)."""
    return _run("cslam_game.ui.app", "cslam-game")


def _run(module: str, name: str) -> int:
    before = signal.signal(signal.SIGTERM, _terminated)
    try:
        main = importlib.import_module(module).main
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        print(f"{name}: stopped (SIGTERM); nothing done", file=sys.stderr)
        return 143
    finally:  # (the default again: SDL, for one, takes SIGTERM only where none is set)
        signal.signal(signal.SIGTERM, before)
    return main()


class _Terminated(Exception):
    """SIGTERM arrived while the command was being imported."""


def _terminated(signum, frame) -> None:
    raise _Terminated
