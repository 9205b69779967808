"""``cslam run``: one headless simulation, printed as a summary or as JSON."""

from __future__ import annotations

import argparse
import json
import sys

from ..core.result import RunResult
from ..core.simulation import Simulation
from ..wording import counted
from .options import add_sim_options, config_from_args


def add_parser(sub) -> None:
    p = sub.add_parser(
        "run",
        help="run one simulation headless",
        description="Run one simulation to its end and print what happened. "
        "Defaults are the thesis's experiment: 5 robots, WS 5, AP 80.",
    )
    add_sim_options(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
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
    result = Simulation(config, world).run()  # the map read once
    print(json.dumps(result.to_dict()) if args.json else summary(result))
    return 0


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
