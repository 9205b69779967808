"""Command-line options shared by every front end that builds a ``SimConfig``."""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields
from typing import NoReturn

from ..config import HEADINGS, MAX_ROBOTS, SimConfig, parse_starts
from ..core import landmarks, planning
from ..errors import ConfigError

DEFAULTS = SimConfig()


class OneLineParser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line on stderr (exit 2), with ``--help``
    as the hint instead of argparse's 7-16 lines of usage. ``cslam`` and ``cslam-game``
    both use it (sub-commands too: ``parser_class=OneLineParser``)."""

    def error(self, message: str) -> NoReturn:
        text = " ".join(message.split())  # argparse's messages may wrap
        self.exit(2, f"{self.prog}: error: {text} (see '{self.prog} --help')\n")

    def exit(self, status: int = 0, message: str | None = None) -> NoReturn:
        if message:
            sys.stderr.write(message)
        sys.exit(status)


def add_sim_options(parser: argparse.ArgumentParser) -> None:
    """The options of one run: map, robots, WS, AP, seed, starts, strategy, landmarks, cap."""
    g = parser.add_argument_group("simulation")
    g.add_argument(
        "--map",
        default=DEFAULTS.map,
        help="map name in maps/ (see 'cslam maps list') or path to a map file "
        f"(default {DEFAULTS.map})",
    )
    g.add_argument(
        "--robots",
        type=int,
        default=DEFAULTS.robots,
        help=f"number of robots, 1 to the map's free cells and at most {MAX_ROBOTS:,} "
        f"(default {DEFAULTS.robots})",
    )
    g.add_argument(
        "--ws",
        type=int,
        default=DEFAULTS.ws,
        help=f"window size WS: matching compares WS x WS windows, >= 2 (default {DEFAULTS.ws})",
    )
    g.add_argument(
        "--ap",
        type=float,
        default=DEFAULTS.ap,
        help="acceptance percentage AP, 0-100: a match must agree on at least AP %% "
        f"of a window (default {DEFAULTS.ap:g})",
    )
    g.add_argument(
        "--seed",
        type=int,
        default=DEFAULTS.seed,
        help=f"random seed for the start cells (default {DEFAULTS.seed})",
    )
    g.add_argument(
        "--starts",
        metavar='"R,C;R,C"',
        help="fixed start cells, one row,col per robot separated by ';' "
        "(default: the map's markers, then random by seed); a value starting with '-' "
        "needs '=': --starts=-1,2",
    )
    g.add_argument(
        "--strategy",
        default=DEFAULTS.strategy,
        choices=planning.STRATEGIES,
        help="exploration strategy: thesis (each robot to its nearest yellow field, prefer "
        "left), coordinated (merged robots split the yellow fields), oracle (relative "
        f"poses known from the start: a best-case reference) (default {DEFAULTS.strategy})",
    )
    g.add_argument(
        "--landmarks",
        default=DEFAULTS.landmarks,
        choices=sorted(landmarks.TABLES),
        help="landmark value table: thesis (Table 4.1) or mask16 (16 values) "
        f"(default {DEFAULTS.landmarks})",
    )
    g.add_argument(
        "--max-steps",
        type=int,
        default=None,
        help="safety cap on steps (default 50 x free cells + 100)",
    )
    add_guard_option(g)
    add_heading_and_comm_options(g)


def add_heading_and_comm_options(g, many: bool = False) -> None:
    """Headings and communication (issue 6); ``many``: each option takes a list (experiments)."""
    nargs = "+" if many else None
    g.add_argument(
        "--headings",
        nargs=nargs,
        default=None if many else DEFAULTS.headings,
        choices=HEADINGS,
        help="start headings: north (thesis: all robots face north) or random (seeded; "
        f"matching then tries all four rotations) (default {DEFAULTS.headings})",
    )
    g.add_argument(
        "--comm-range",
        nargs=nargs,
        type=comm_range,
        default=None,
        metavar="STEPS",
        help="communication range in grid steps, Manhattan distance through walls; "
        "0: no communication; 'none': unlimited (default none, as the thesis)",
    )
    g.add_argument(
        "--comm-loss",
        nargs=nargs,
        type=float,
        default=None if many else DEFAULTS.comm_loss,
        metavar="P",
        help="probability 0-1 that one exchange of maps between two groups is lost "
        f"in a step, seeded (default {DEFAULTS.comm_loss:g})",
    )


def comm_range(text: str) -> int | None:
    """``--comm-range``: a whole number of grid steps, or ``none``/``inf`` for unlimited."""
    if text.strip().lower() in ("none", "inf", "unlimited"):
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number of grid steps or 'none', got {text!r}"
        ) from None


def add_guard_option(g) -> None:
    g.add_argument(
        "--merge-guard",
        action="store_true",
        help="accept only unambiguous, well-supported merges and undo merges that the "
        "robots' own observations later contradict (default off: the thesis)",
    )
    g.add_argument(
        "--guard-overlap",
        type=float,
        default=None,
        metavar="X",
        help="with --merge-guard: agreeing cells the whole overlap must hold, in multiples "
        f"of WS² (default {SimConfig.guard_overlap:g})",
    )


def config_from_args(args: argparse.Namespace) -> SimConfig:
    """Build the run's ``SimConfig`` from every option named like one of its fields.

    Bad values raise ConfigError (exit 2 in the CLI).
    """
    values = {f.name: getattr(args, f.name) for f in fields(SimConfig) if hasattr(args, f.name)}
    values["starts"] = parse_starts(args.starts) if args.starts is not None else None
    if values.get("guard_overlap", 0) is None:
        del values["guard_overlap"]  # not given: SimConfig's default
    elif "guard_overlap" in values and not values.get("merge_guard"):
        raise ConfigError("--guard-overlap works with --merge-guard only")
    return SimConfig(**values)
