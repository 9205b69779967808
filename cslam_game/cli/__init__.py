"""``cslam``: the headless commands. Each sub-command lives in its own module."""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading

from ..entry import Terminated, on_sigterm, stopped_by
from ..errors import CslamError
from . import experiment, maps, run
from .options import OneLineParser as _Parser

COMMANDS = (run, maps, experiment)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="cslam",
        description="Headless C-SLAM simulator: run simulations, check and generate maps.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for module in COMMANDS:
        module.add_parser(sub)
    _know_yourself(parser)
    return parser


def _know_yourself(parser: argparse.ArgumentParser) -> None:
    """Each parser, down to ``maps generate``, sets ``args.parser`` to itself (the one a
    command line reaches last wins), so an unknown option is reported by the command it
    was given to, pointing at that command's --help."""
    parser.set_defaults(parser=parser)
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                _know_yourself(child)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # the sub-command's own error, pointing at its own --help
        args.parser.error(f"unrecognized arguments: {' '.join(extra)}")
    main_thread = threading.current_thread() is threading.main_thread()  # (signals need it)
    before = on_sigterm() if main_thread else None
    try:  # (a command's own ``Stop`` overrides that handler while it works)
        return int(args.func(args) or 0)
    except CslamError as err:
        print(f"cslam {args.command}: error: {err}", file=sys.stderr)
        return 2
    except (Terminated, KeyboardInterrupt, SystemError) as caught:
        # (SIGTERM outside a command's own handling, e.g. while it prints its result)
        code = stopped_by(caught, f"cslam {args.command}")
        if code is None:  # a real SystemError
            raise
        return code
    except BrokenPipeError:  # e.g. `cslam maps list | head`: the reader left, not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as err:  # the file system said no (full, read-only, ...): one line
        where = f"{err.filename}: " if err.filename else ""
        print(f"cslam {args.command}: error: {where}{err.strerror or err}", file=sys.stderr)
        return 2
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, before)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
