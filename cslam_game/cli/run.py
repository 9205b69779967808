"""``cslam run``: one headless simulation, printed as a summary or as JSON."""

from __future__ import annotations

import argparse
import json
import sys

from ..core.result import RunResult
from ..core.simulation import Simulation
from ..wording import counted, group_name, pair_name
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


#: refused alignments listed in the text output (all are in ``--json``)
SHOWN_REFUSALS = 10


def summary(r: RunResult) -> str:
    """A few lines a person reads at a glance."""
    if r.explored:
        ended = f"explored in {counted(r.steps, 'step')}"
    elif r.stalled:
        ended = f"STALLED at step {r.steps}: no map gained knowledge, no robot reached a new cell"
    else:
        ended = f"NOT explored: stopped at the cap, {counted(r.steps, 'step')}"
    lines = [
        f"{r.map}: {counted(r.free_cells, 'free cell')}, {counted(r.robots, 'robot')}, "
        f"WS {r.ws}, AP {r.ap:g}, seed {r.seed}",
        f"{ended} (lower bound {r.lower_bound})",
        success(r),
        f"merges: {len(r.merges)}, wrong: {r.wrong_merges}, undone: {r.undone_merges}; "
        f"refused: {r.refused_merges} "
        f"({counted(len(r.refusals), 'distinct alignment')}); "
        f"inconsistencies: {r.inconsistencies}",
    ]
    undone_at = dict(r.undone)
    for index, m in enumerate(r.merges):
        mark = "correct" if m.correct else "WRONG"
        if index in undone_at:
            mark += f", undone at step {undone_at[index]}"
        turned = f", B turned {90 * m.rotation} deg" if m.rotation is not None else ""
        lines.append(
            f"  step {m.step:4d}: {pair_name(*m.members)} merged at {m.percent:.0f}%, "
            f"offset {m.offset[0]:+d},{m.offset[1]:+d}{turned} ({mark})"
        )
    for f in r.refusals[:SHOWN_REFUSALS]:
        turned = f", B turned {90 * f.rotation} deg" if f.rotation is not None else ""
        why = (
            f"{counted(f.conflicts, 'conflicting cell')}"
            if f.reason == "conflict"
            else f"the guard: {f.reason}"
        )
        lines.append(
            f"  step {f.step:4d}: {pair_name(*f.members)} refused at {f.percent:.0f}%, "
            f"offset {f.offset[0]:+d},{f.offset[1]:+d}{turned} ({why})"
        )
    if len(r.refusals) > SHOWN_REFUSALS:
        lines.append(f"  ... {len(r.refusals) - SHOWN_REFUSALS} more refusals (see --json)")
    lines.append(f"time {r.elapsed_s * 1000:.1f} ms (matching {r.match_s * 1000:.1f} ms)")
    return "\n".join(lines)


def success(r: RunResult) -> str:
    """The thesis's success (every robot merged into one map), the final map's accuracy."""
    accuracy = f"final map accuracy {r.map_accuracy:.3f}"
    undone = {index for index, _ in r.undone}
    wrong = sum(1 for k, m in enumerate(r.merges) if not m.correct and k not in undone)
    if r.all_merged_step is not None and wrong:  # the thesis counts it, nobody should
        return (
            f"no success: every robot merged into one map at step {r.all_merged_step}, "
            f"but through {counted(wrong, 'WRONG merge')}; {accuracy}"
        )
    if r.all_merged_step is not None:
        return f"success: every robot merged into one map at step {r.all_merged_step}; {accuracy}"
    groups = " + ".join(group_name(g) for g in r.final_groups)
    return f"no success: the robots ended in {len(r.final_groups)} maps ({groups}); {accuracy}"
