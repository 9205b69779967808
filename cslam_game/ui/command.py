"""``cslam-game``'s command line: the simulation options of ``cslam run`` plus the window's.

Every bad value is refused before a run starts (one line, exit 2); then
``modes`` opens the window or runs headless.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

from ..cli.paths import check_out_file
from ..entry import Terminated, on_sigterm, stopped_by
from ..errors import CslamError
from ..files import temp_beside
from . import controls, layout, modes
from .record import MAX_FRAME_MS


def build_parser() -> argparse.ArgumentParser:
    from ..cli.options import OneLineParser, add_sim_options

    parser = OneLineParser(
        prog="cslam-game",
        description="Watch robots explore a grid world and merge their maps (C-SLAM). "
        "Opens a window; with --headless renders to files instead.",
        epilog="Keys in the window: "
        + "; ".join(f"{b.label}: {b.meaning}" for b in controls.BINDINGS),
    )
    add_sim_options(parser)
    g = parser.add_argument_group("window and output")
    g.add_argument(
        "--size",
        type=_size,
        default=(1280, 800),
        metavar="WxH",
        help="window size, 640x400 to 7680x4320 (default 1280x800)",
    )
    g.add_argument(
        "--headless", action="store_true", help="no window: step and write --screenshot / --record"
    )
    g.add_argument(
        "--steps", type=int, default=None, help="headless: steps to run (default: to the end)"
    )
    g.add_argument(
        "--screenshot", metavar="PNG", help="headless: save the window after the steps as PNG"
    )
    g.add_argument(
        "--record",
        metavar="GIF",
        help="headless: save an animated GIF, one frame per step (narrower than 1000 "
        "pixels: the maps only, no settings column)",
    )
    g.add_argument(
        "--force", action="store_true", help="overwrite --screenshot / --record if they exist"
    )
    g.add_argument(
        "--frame-ms",
        type=int,
        default=200,
        help="GIF frame duration in ms, 10 to 655350, kept in hundredths of a second "
        "(default 200; the last frame stays at least 2 s)",
    )
    g.add_argument(
        "--fps", type=int, default=60, help="window frame rate cap, 0 = none (default 60)"
    )
    return parser


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not WIDTHxHEIGHT, e.g. 1280x800") from None
    if w < layout.MIN_WINDOW[0] or h < layout.MIN_WINDOW[1]:
        raise argparse.ArgumentTypeError(
            f"window must be at least {layout.MIN_WINDOW[0]}x{layout.MIN_WINDOW[1]}"
        )
    if w > layout.MAX_WINDOW[0] or h > layout.MAX_WINDOW[1]:
        raise argparse.ArgumentTypeError(
            f"window must be at most {layout.MAX_WINDOW[0]}x{layout.MAX_WINDOW[1]}"
        )
    return w, h


#: image formats pygame writes, by file suffix
PNG_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tga")


def check_window_options(args: argparse.Namespace) -> None:
    """Refuse bad output options before a run, not after it (nothing lost)."""
    if args.steps is not None and args.steps < 0:
        raise CslamError(f"--steps must be 0 or more, got {args.steps}")
    if args.frame_ms < 10:  # GIF frame times are whole hundredths of a second
        raise CslamError(f"--frame-ms must be at least 10, got {args.frame_ms}")
    if args.frame_ms > MAX_FRAME_MS:  # a GIF stores them in 16 bits
        raise CslamError(f"--frame-ms must be at most {MAX_FRAME_MS} (a GIF's longest frame)")
    if args.fps < 0:
        raise CslamError(f"--fps must be 0 (no cap) or more, got {args.fps}")
    outputs = [
        (option, Path(path), suffixes)
        for option, path, suffixes in (
            ("--screenshot", args.screenshot, PNG_SUFFIXES),
            ("--record", args.record, (".gif",)),
        )
        if path is not None
    ]
    for option, path, suffixes in outputs:
        check_output_file(option, path, suffixes)
    there = [f"{option} {path}" for option, path, _ in outputs if path.exists()]
    if there and not args.force:  # (like ``cslam maps``' outputs: a rerun loses nothing)
        verb = "exists" if len(there) == 1 else "exist"
        raise CslamError(f"{' and '.join(there)}: {verb}; add --force to overwrite")


def check_output_file(option: str, path: Path, suffixes: tuple[str, ...]) -> None:
    """The checks every output path gets (``cli.paths``), then the game's own: an image
    suffix pygame writes, a folder that exists, and a real probe of what the save will
    do, a new file beside the target (``files.temp_beside``; as root, ``os.access`` says
    yes even where the kernel refuses, /proc for one)."""
    check_out_file(path, option)
    if path.suffix.lower() not in suffixes:
        raise CslamError(f"{option} {path}: the file name must end in {' or '.join(suffixes)}")
    if not path.parent.is_dir():
        raise CslamError(f"{option} {path}: folder {path.parent} does not exist")
    try:
        fd, tmp = temp_beside(path)
        os.close(fd)
        tmp.unlink()  # (an append-only folder refuses: then so would the final rename)
    except OSError as err:
        raise CslamError(f"{option} {path}: cannot write there ({err.strerror})") from None


def main(argv: list[str] | None = None) -> int:
    """``cslam-game``: exit 0 on success, 2 on bad input (message, no traceback), 130 on
    Ctrl-C, 143 on SIGTERM (headless)."""
    import pygame

    stop = signal.getsignal(signal.SIGTERM)
    try:
        args = build_parser().parse_args(argv)
        headless = args.headless or bool(args.screenshot or args.record)
        if headless:
            os.environ["SDL_VIDEODRIVER"] = "dummy"
            os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
            # before SDL starts: it takes SIGTERM for itself only where none is set, and
            # headless nobody reads the quit event it would post (the run went on)
            on_sigterm()
        from ..cli.options import config_from_args

        config = config_from_args(args)
        config.load_world()
        check_window_options(args)
        if headless:
            return modes.run_headless(
                config, args.size, args.steps, args.screenshot, args.record, args.frame_ms
            )
        return modes.run_window(config, args.size, args.fps)
    except CslamError as err:
        print(f"cslam-game: error: {err}", file=sys.stderr)
        return 2
    except pygame.error as err:
        print(f"cslam-game: error: cannot open a window ({err}); try --headless", file=sys.stderr)
        return 2
    except modes.NoDisplay as err:
        print(f"cslam-game: error: {err}", file=sys.stderr)
        return 2
    except (Terminated, KeyboardInterrupt, SystemError) as caught:
        code = stopped_by(caught, "cslam-game", "; nothing saved")
        if code is None:  # a real SystemError
            raise
        return code
    finally:
        signal.signal(signal.SIGTERM, stop)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
