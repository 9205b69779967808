"""The console scripts ``cslam`` and ``cslam-game``: import the command, then run it.

The commands import numpy, the engine and (for the game) pygame, which takes a moment;
a Ctrl-C in that moment would print a traceback from inside an import. Here the import
happens inside the handler, so it stops with "interrupted" and exit 130 like a Ctrl-C
later on (this module and the package's ``__init__`` import nothing heavy).
"""

from __future__ import annotations

import importlib
import sys


def cslam() -> int:
    """``cslam``: the headless commands (``cli.main``)."""
    return _run("cslam_game.cli")


def game() -> int:
    """``cslam-game``: the interactive game (``ui.app.main``)."""
    return _run("cslam_game.ui.app")


def _run(module: str) -> int:
    try:
        main = importlib.import_module(module).main
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return main()
