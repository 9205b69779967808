"""``cslam maps``: check, list, import and generate map files (SPEC "Map files",
"Moving AI maps")."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..core.mapfile import (
    MAX_SIDE,
    check_out,
    format_map,
    format_movingai,
    generate_map,
    is_movingai,
    largest_region,
    list_maps,
    load_map,
    maps_dir,
    perfect_maze,
    read_map_grid,
    resolve_map,
    write_map,
)
from ..core.world import WorldMap
from ..errors import CslamError, MapError
from ..wording import counted

FORMATS = ("text", "movingai")


def add_parser(subparsers) -> None:
    """Register ``maps`` and its actions ``check``, ``list``, ``generate``."""
    parser = subparsers.add_parser(
        "maps",
        help="check, list, import and generate map files",
        description="Check, list, import and generate map files: ours (*.txt: '#' wall, "
        "'.' free, 1-9 start) and Moving AI benchmark maps (*.map).",
    )
    actions = parser.add_subparsers(dest="action", metavar="ACTION", parser_class=type(parser))
    actions.required = True
    _add_check(actions)
    _add_list(actions)
    _add_import(actions)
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


def _add_import(actions) -> None:
    p = actions.add_parser(
        "import",
        help="convert a map (e.g. Moving AI *.map) to our format",
        description="Read a map file of either format and write it to --out (format by its "
        "suffix: *.map Moving AI, else ours). A map split into several free areas keeps "
        "the largest one (the first on a tie) and says so.",
    )
    p.add_argument("file", metavar="FILE", help="map file to read (*.map or *.txt)")
    p.add_argument("--out", required=True, type=Path, metavar="FILE", help="file to write")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(func=run_import)


def _add_generate(actions) -> None:
    p = actions.add_parser(
        "generate",
        help="write a random connected map",
        description="Write a seeded random map with a wall border and exactly --free connected "
        "free cells: an alleys-only maze with loops and dead ends, plus --rooms open rooms. "
        "With --perfect: a perfect maze instead (one path between any two cells).",
    )
    p.add_argument(
        "--size",
        required=True,
        type=_size,
        metavar="N|HxW",
        help=f"grid size: N for NxN, or HxW (each side 3 to {MAX_SIDE})",
    )
    p.add_argument(
        "--free",
        type=int,
        metavar="N",
        help="number of free cells, all connected (needed unless --perfect)",
    )
    p.add_argument(
        "--perfect",
        action="store_true",
        help="a perfect maze: no loops, alleys one cell wide, like Moving AI's maze512-1-*; "
        "its free cell count follows from --size (no --free, no --rooms)",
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
        "--out",
        type=Path,
        metavar="FILE",
        help="write to FILE (default: standard output); *.map writes the Moving AI format",
    )
    p.add_argument(
        "--format",
        choices=FORMATS,
        metavar="FMT",
        help="text (ours) or movingai; default: by --out's suffix, text on standard output",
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
        raise CslamError(f"no maps (*.txt, *.map) in {folder}")
    failed = 0
    for name in names:
        try:
            world = load_map(resolve_map(name))
        except MapError as err:
            print(err, file=sys.stderr)
            failed += 1
            continue
        h, w = world.shape
        alleys = "alleys only" if world.alleys_only() else "rooms"
        print(f"{name:<16} {h:>4}x{w:<4} {world.free_cells:>6} free  {alleys}")
    return 2 if failed else 0


def run_import(args: argparse.Namespace) -> int:
    """Read FILE, keep its largest free area, write --out (never over a file without --force)."""
    _check_out(args.out, args.force)
    source = str(args.file)
    grid = read_map_grid(resolve_map(args.file))
    if not grid.free.any():
        raise MapError(source, 0, 0, "no free cell: nothing to import")
    kept, regions = largest_region(grid.free)
    markers = {k: cell for k, cell in grid.markers.items() if kept[cell]}
    dropped = sorted(set(grid.markers) - set(markers))
    unmarked = sorted(markers) if is_movingai(args.out) else []  # the format has none
    if unmarked:
        markers = {}
    world = WorldMap(free=kept, name=args.out.stem, markers=markers)
    total, left = int(grid.free.sum()), world.free_cells
    comment = f"imported from {Path(source).name} by: cslam maps import"
    note = ""
    if regions > 1:
        note = (
            f"; kept the largest of {regions} free areas: {left} of {total} free cells "
            f"({total - left} dropped)"
        )
        comment += f"\nkept the largest of {regions} free areas ({left} of {total} free cells)"
    if dropped:
        note += f"; dropped start markers {', '.join(map(str, dropped))} outside it"
    if unmarked:
        note += f"; dropped start markers {', '.join(map(str, unmarked))}: a *.map has none"
    write_map(world, args.out, comment)
    print(f"wrote {args.out}: {describe(world)}{note}")
    return 0


def _generated(args: argparse.Namespace) -> tuple[WorldMap, str]:
    """The map ``generate`` asked for, and the options that make it again."""
    size = args.size if isinstance(args.size, int) else "x".join(map(str, args.size))
    if args.perfect:
        if args.free is not None or args.rooms:
            raise CslamError(
                "--perfect takes no --free or --rooms: the size fixes the maze's cells"
            )
        return perfect_maze(args.size, args.seed), f"--size {size} --perfect --seed {args.seed}"
    if args.free is None:
        raise CslamError("--free N is needed (or --perfect for a perfect maze)")
    progress = _Progress()
    try:
        world = generate_map(args.size, args.free, args.seed, rooms=args.rooms, progress=progress)
    finally:
        progress.close()
    rooms = f" --rooms {args.rooms}" if args.rooms else ""
    return world, f"--size {size} --free {args.free} --seed {args.seed}{rooms}"


def _check_out(out: Path | None, force: bool) -> None:
    if out is not None:
        check_out(out, force)


def _format_of(args: argparse.Namespace) -> str:
    """The format to write: --format, else --out's suffix, else ours."""
    by_suffix = None if args.out is None else ("movingai" if is_movingai(args.out) else "text")
    if args.format and by_suffix and args.format != by_suffix:
        raise CslamError(
            f"--format {args.format} but --out {args.out} names the {by_suffix} format "
            "(*.map is Moving AI, anything else ours)"
        )
    return args.format or by_suffix or "text"


class _Progress:
    """Progress lines on a terminal's stderr once a generation has taken more than 2 s."""

    def __init__(self, stream=sys.stderr, after_s: float = 2.0):
        self.stream, self.after, self.start = stream, after_s, time.monotonic()
        self.shown = False

    def __call__(self, line: str) -> None:
        if time.monotonic() - self.start < self.after or not self.stream.isatty():
            return
        self.stream.write(f"\r{line[:78]:<78}")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\r" + " " * 78 + "\r")
            self.stream.flush()


def run_generate(args: argparse.Namespace) -> int:
    """Generate, then write to --out (never over a file without --force) or stdout."""
    _check_out(args.out, args.force)
    kind = _format_of(args)
    world, made_by = _generated(args)
    comment = f"made by: cslam maps generate {made_by}"
    if args.out is None:
        text = (
            format_movingai(world) if kind == "movingai" else f"; {comment}\n" + format_map(world)
        )
        sys.stdout.write(text)
        return 0
    write_map(world, args.out, comment)
    print(f"wrote {args.out}: {describe(world)}")
    return 0
