"""The console scripts ``cslam`` and ``cslam-game``: import the command, then run it.

The commands import numpy, the engine and (for the game) pygame, which takes a moment;
a Ctrl-C in that moment would print a traceback from inside an import. Here the import
happens inside the handler, so it stops with "interrupted" and exit 130 like a Ctrl-C
later on (this module and the package's ``__init__`` import nothing heavy). A SIGTERM
in that moment stops it the same way (exit 143); the command then sets its own.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys


def cslam() -> int:
    """``cslam``: the headless commands (``cli.main``)."""
    return _run("cslam_game.cli", "cslam")


def game() -> int:
    """``cslam-game``: the interactive game (``ui.app.main``)."""
    return _run("cslam_game.ui.app", "cslam-game")


def _run(module: str, name: str) -> int:
    before = on_sigterm()
    try:
        main = importlib.import_module(module).main
    except (KeyboardInterrupt, Terminated) as caught:
        return stopped_by(caught, name, "; nothing done")
    finally:  # (the default again: SDL, for one, takes SIGTERM only where none is set)
        signal.signal(signal.SIGTERM, before)
    return main()


class Terminated(BaseException):
    """SIGTERM, raised where the program stood. A ``BaseException``, as
    ``KeyboardInterrupt`` is: no ``except Exception`` on the way may swallow it."""


def on_sigterm():
    """Make SIGTERM stop this process's command (``terminate``); the handler before."""
    global _owner
    _owner = os.getpid()
    return signal.signal(signal.SIGTERM, terminate)


#: the process that set ``terminate`` (``on_sigterm``)
_owner = 0


def terminate(signum, frame) -> None:
    """A SIGTERM handler: stop the way Ctrl-C does (the commands report it, exit 143).

    A child forked since exits at once (``leave_if_forked``)."""
    leave_if_forked(_owner, signum)
    raise Terminated


def leave_if_forked(owner: int, signum: int) -> None:
    """In a child forked since process ``owner`` set a signal handler, exit at once: it
    inherits the handler but not the command (a pool's worker still starting, where
    Python's own start-up code would print the handler's exception as a traceback)."""
    if owner and os.getpid() != owner:
        os._exit(128 + signum)


def interrupt_within(err: BaseException) -> BaseException | None:
    """The Ctrl-C or SIGTERM an exception stands for, if any. Raised while a compiled
    kernel (numba) runs, the handler's exception comes out as a ``SystemError``
    ("returned a result with an exception set") with the interrupt as its cause."""
    seen: set[int] = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, (KeyboardInterrupt, Terminated)):
            return err
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return None


def stopped_by(caught: BaseException, name: str, done: str = "") -> int | None:
    """Say what stopped the command, if a Ctrl-C or SIGTERM did (``interrupt_within``),
    and give its exit code (130, 143); None when ``caught`` is a real error. ``done``:
    what the SIGTERM line adds (e.g. "; nothing saved")."""
    signalled = interrupt_within(caught)
    if signalled is None:
        return None
    if isinstance(signalled, Terminated):
        print(f"{name}: stopped (SIGTERM){done}", file=sys.stderr)
        return 143
    print("interrupted", file=sys.stderr)
    return 130
