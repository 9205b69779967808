"""Issue 13's speed targets, this checkout against the original code in the same run.

    python benchmarks/bench_targets.py [--only NAME] [--baseline DIR] [--no-baseline] [--repeat K]

Each target runs in a subprocess with ``PYTHONPATH`` at the baseline checkout
(commit f148e91) and at this one, one right after the other; CPU seconds (and peak
RSS) are printed with their ratio and a verdict against the target. Runs that take
too long at the baseline are capped in steps (``cap``) and compared per step.
With ``--repeat K`` each configuration runs K times, the two sides alternating, and
the totals take each side's median CPU (the machine is shared: one run against one run
can be off by 20 %). Asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import sys
import time
from pathlib import Path

from checkouts import ROOT, maze_file, worker_result

BASELINE = "/work/wt/baseline"

#: name -> (configurations, per-step target ms or None, whole-run target s or None, cap)
TARGETS = {
    "maze61-5-thesis": (
        [dict(map="maze61", robots=5, seed=s) for s in range(5)]
        + [dict(side=61, robots=5, seed=s) for s in range(5)],
        0.3, None, None,
    ),
    "maze121-16-coordinated-guard": (
        [dict(map="maze121", robots=16, strategy="coordinated", merge_guard=True, seed=0)],
        None, 10.0, None,
    ),
    "maze121-100-coordinated-guard": (
        [dict(map="maze121", robots=100, strategy="coordinated", merge_guard=True, seed=0)],
        None, 20.0, 400,
    ),
    "maze512-100-coordinated-guard": (
        [dict(side=512, robots=100, strategy="coordinated", merge_guard=True, seed=0)],
        None, 300.0, 200,
    ),
}  # fmt: skip


def worker(spec: dict) -> dict:
    import cslam_game
    from cslam_game import SimConfig, Simulation

    assert Path(cslam_game.__file__).resolve().is_relative_to(Path.cwd().resolve())

    spec = dict(spec)
    cap = spec.pop("cap", None)
    c0 = time.process_time()
    sim = Simulation(SimConfig(**spec))
    while not sim.finished and (cap is None or sim.step_count < cap):
        sim.step()
    cpu = time.process_time() - c0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"cpu": cpu, "steps": sim.step_count, "finished": sim.finished,
            "merges": len(sim.merges), "rss": rss, "match_s": sim.match_s}  # fmt: skip


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", default="", help="only the targets whose name holds this")
    p.add_argument("--baseline", default=BASELINE, help="the checkout to compare against")
    p.add_argument("--no-baseline", action="store_true", help="run this checkout only")
    p.add_argument("--repeat", type=int, default=1, help="runs per side, alternating (medians)")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return 0
    for name, (specs, step_ms, run_s, cap) in TARGETS.items():
        if args.only not in name:
            continue
        totals = {"now": [0.0, 0], "baseline": [0.0, 0]}
        for spec in specs:
            spec = dict(spec, cap=cap)
            if "side" in spec:  # a perfect maze, written by this checkout for both sides
                spec["map"] = maze_file(spec.pop("side"), spec["seed"])
            sides = [("now", str(ROOT))] + (
                [] if args.no_baseline else [("baseline", args.baseline)]
            )
            cpus: dict[str, list[float]] = {label: [] for label, _ in sides}
            steps: dict[str, int] = {}
            for _ in range(max(args.repeat, 1)):
                for label, path in sides:
                    got = worker_result(path, __file__, spec)
                    if "error" in got:
                        print(f"  {label} {spec}: error {got['error']}")
                        continue
                    cpus[label].append(got["cpu"])
                    steps[label] = got["steps"]
                    print(
                        f"  {label:8s} {json.dumps(spec)}: {got['steps']} steps"
                        f"{'' if got['finished'] else ' (capped)'}, {got['merges']} merges, "
                        f"{got['cpu']:.2f} s CPU (matching {got['match_s']:.2f} s wall), "
                        f"peak RSS {got['rss']:.0f} MB",
                        flush=True,
                    )
            for label, runs in cpus.items():
                if runs:
                    totals[label][0] += statistics.median(runs)
                    totals[label][1] += steps[label]
        now_s, now_steps = totals["now"]
        base_s, base_steps = totals["baseline"]
        per_step = 1e3 * now_s / max(now_steps, 1)
        line = f"{name}: now {now_s:.2f} s CPU, {per_step:.3f} ms per step"
        if base_steps:
            base_step = 1e3 * base_s / base_steps
            ratio = base_step / per_step
            line += f"; baseline {base_s:.2f} s, {base_step:.3f} ms per step (x{ratio:.2f})"
        if step_ms is not None:
            line += (
                f"; target <= {step_ms} ms per step: {'meets' if per_step <= step_ms else 'MISSES'}"
            )
        if run_s is not None and cap is None:
            line += f"; target <= {run_s} s a run: {'meets' if now_s <= run_s else 'MISSES'}"
        elif run_s is not None:
            line += f" (capped at {cap} steps: the {run_s} s target is for the whole run)"
        if args.repeat > 1:
            line += f" (medians of {args.repeat} alternating runs a configuration)"
        print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
