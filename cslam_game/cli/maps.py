"""``cslam maps``: check, list and generate map files (SPEC "Map files")."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..core.mapfile import (
    format_map,
    generate_map,
    list_maps,
    load_map,
    maps_dir,
    resolve_map,
    write_map,
)
from ..core.world import WorldMap
from ..errors import CslamError, MapError
from ..wording import counted


def add_parser(subparsers) -> None:
    """Register ``maps`` and its actions ``check``, ``list``, ``generate``."""
    parser = subparsers.add_parser(
        "maps",
        help="check, list and generate map files",
        description="Check, list and generate map files ('#' wall, '.' free, 1-9 start).",
    )
    actions = parser.add_subparsers(dest="action", metavar="ACTION", parser_class=type(parser))
    actions.required = True
    _add_check(actions)
    _add_list(actions)
    _add_generate(actions)


def _add_check(actions) -> None:
    p = actions.add_parser(
        "check",
        help="validate map files",
        description="Validate map files; print each one's size, free cells, alleys and markers. "
        "Errors go to stderr as file:line:col: problem; exit code 2 if any map is invalid.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="map file, or name of a shipped map")
    p.set_defaults(func=run_check)


def _add_list(actions) -> None:
    p = actions.add_parser(
        "list",
        help="list the shipped maps",
        description="List the maps in the maps folder ($CSLAM_MAPS_DIR overrides it).",
    )
    p.set_defaults(func=run_list)


def _add_generate(actions) -> None:
    p = actions.add_parser(
        "generate",
        help="write a random connected map",
        description="Write a seeded random map with a wall border and exactly --free connected "
        "free cells: an alleys-only maze with loops and dead ends, plus --rooms open rooms.",
    )
    p.add_argument(
        "--size",
        required=True,
        type=_size,
        metavar="N|HxW",
        help="grid size: N for NxN, or HxW (each side at least 3)",
    )
    p.add_argument(
        "--free", required=True, type=int, metavar="N", help="number of free cells (all connected)"
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="S",
        help="random seed (default 0); one seed always gives one map",
    )
    p.add_argument(
        "--rooms",
        type=int,
        default=0,
        metavar="K",
        help="number of open rectangular rooms (default 0: alleys only)",
    )
    p.add_argument(
        "--out", type=Path, metavar="FILE", help="write to FILE (default: standard output)"
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.set_defaults(func=run_generate)


def _size(text: str) -> int | tuple[int, int]:
    """``N`` or ``HxW``; a bad value becomes a one-line usage error."""
    try:
        sides = [int(part) for part in text.lower().split("x")]
    except ValueError:
        sides = []
    if len(sides) not in (1, 2):
        raise argparse.ArgumentTypeError(f"expected N or HxW (e.g. 17 or 15x21), not {text!r}")
    return sides[0] if len(sides) == 1 else (sides[0], sides[1])


def describe(world: WorldMap) -> str:
    """One line about a valid map: name, size, free cells, alleys only, markers."""
    h, w = world.shape
    alleys = "yes" if world.alleys_only() else "no"
    marks = ", ".join(f"{k} at {v}" for k, v in sorted(world.markers.items())) or "none"
    return (
        f"{world.name}: {h}x{w}, {counted(world.free_cells, 'free cell')}, alleys only: {alleys}, "
        f"markers (row, col from 0): {marks}"
    )


def run_check(args: argparse.Namespace) -> int:
    """Check every file, report each, fail (2) at the end if any was invalid."""
    failed = 0
    for name in args.files:
        try:
            world = load_map(resolve_map(name))
        except MapError as err:
            print(err, file=sys.stderr)
            failed += 1
            continue
        print(f"{name}: ok: {describe(world)}")
    if failed:
        print(f"{failed} of {len(args.files)} maps invalid", file=sys.stderr)
    return 2 if failed else 0


def run_list(args: argparse.Namespace) -> int:
    """The shipped maps with size and free cells; an invalid one is reported, not skipped."""
    folder = maps_dir()
    names = list_maps()
    if not names:
        raise CslamError(f"no maps (*.txt) in {folder}")
    failed = 0
    for name in names:
        try:
            world = load_map(folder / f"{name}.txt")
        except MapError as err:
            print(err, file=sys.stderr)
            failed += 1
            continue
        h, w = world.shape
        alleys = "alleys only" if world.alleys_only() else "rooms"
        print(f"{name:<16} {h:>4}x{w:<4} {world.free_cells:>6} free  {alleys}")
    return 2 if failed else 0


def run_generate(args: argparse.Namespace) -> int:
    """Generate, then write to --out (never over a file without --force) or stdout."""
    if args.out is not None and args.out.is_file() and not args.force:  # a folder: write_map
        raise CslamError(f"{args.out} exists; use --force to overwrite it")
    world = generate_map(args.size, args.free, args.seed, rooms=args.rooms)
    size = args.size if isinstance(args.size, int) else "x".join(map(str, args.size))
    rooms = f" --rooms {args.rooms}" if args.rooms else ""
    comment = f"made by: cslam maps generate --size {size} --free {args.free} --seed {args.seed}"
    comment += rooms
    if args.out is None:
        sys.stdout.write(f"; {comment}\n" + format_map(world))
        return 0
    write_map(world, args.out, comment)
    print(f"wrote {args.out}: {describe(world)}")
    return 0
