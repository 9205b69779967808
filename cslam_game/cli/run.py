"""``cslam run``: one headless simulation, printed as a summary or as JSON."""

from __future__ import annotations

import argparse
import json
import sys

from ..core.result import RunResult
from ..core.simulation import Simulation
from ..wording import counted
from .interrupt import Stop
from .options import add_sim_options, config_from_args
from .progress import RunProgress, run_steps


def add_parser(sub) -> None:
    p = sub.add_parser(
        "run",
        help="run one simulation headless",
        description="Run one simulation to its end and print what happened. "
        "Defaults are the thesis's experiment: 5 robots, WS 5, AP 80.",
    )
    add_sim_options(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar (shown on a terminal for runs over 2 s); the result is printed",
    )
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    world = config.load_world()
    if config.robots > 1 and min(world.shape) < config.ws:  # legal, but surprising
        h, w = world.shape
        print(
            f"cslam run: note: WS {config.ws} is larger than the {h}x{w} map: no window fits, "
            "so the robots can never merge",
            file=sys.stderr,
        )
    sim = Simulation(config, world)  # the map read once
    with Stop() as stop:  # Ctrl-C / SIGTERM: stop after the step, print what there is
        run_steps(sim, stop, _progress(args))
    result = sim.result()
    text = json.dumps(result.to_dict()) if args.json else summary(result)
    if stop.requested and not args.json:
        text = text.replace("stopped at the cap", "interrupted")
    print(text)
    if stop.requested:
        print(
            f"cslam run: interrupted at step {sim.step_count}: the result so far is above",
            file=sys.stderr,
        )
        return stop.exit_code
    return 0


def _progress(args: argparse.Namespace) -> RunProgress | None:
    """The bar on a terminal's stderr, unless --quiet."""
    if args.quiet or not sys.stderr.isatty():
        return None
    from rich.console import Console

    return RunProgress(Console(stderr=True))


def summary(r: RunResult) -> str:
    """A few lines a person reads at a glance."""
    ended = (
        f"explored in {r.steps} steps"
        if r.explored
        else f"NOT explored: stopped at the cap, {r.steps} steps"
    )
    merged = "yes" if r.all_merged else "no"
    lines = [
        f"{r.map}: {counted(r.free_cells, 'free cell')}, {counted(r.robots, 'robot')}, "
        f"WS {r.ws}, AP {r.ap:g}, seed {r.seed}",
        f"{ended} (lower bound {r.lower_bound}); all robots merged: {merged}",
        f"merges: {len(r.merges)}, wrong: {r.wrong_merges}; map accuracy {r.map_accuracy:.3f}; "
        f"inconsistencies: {r.inconsistencies}",
    ]
    for m in r.merges:
        mark = "correct" if m.correct else "WRONG"
        turned = f", B turned {90 * m.rotation} deg" if m.rotation is not None else ""
        lines.append(
            f"  step {m.step:4d}: robots {m.robots[0]} + {m.robots[1]} at {m.percent:.0f}%, "
            f"offset {m.offset[0]:+d},{m.offset[1]:+d}{turned} ({mark})"
        )
    lines.append(f"time {r.elapsed_s * 1000:.1f} ms (matching {r.match_s * 1000:.1f} ms)")
    return "\n".join(lines)
