"""Per-step cost against robots and map size, this checkout against the original code.

    python benchmarks/bench_scale.py [--steps 100] [--robots 1,5,16,50,100]
        [--sides 15,61,121,512] [--strategy thesis] [--guard] [--baseline DIR]

Maps are perfect mazes (``cslam maps generate --perfect``: one-cell alleys, no loops, like
Moving AI's ``maze512-1-0``), never tuned for. Each cell of the table runs the
first ``--steps`` steps (or the whole run if it ends sooner) of one seeded run
(WS 5, AP 80, seed 0; the setup and step 0 not counted) in a subprocess,
once with ``PYTHONPATH`` at the baseline checkout (commit f148e91, before the
speed work) and once at this one, one right after the other, and prints ms of
CPU per step for both and their ratio
(measured in the same run: the machine is shared and noisy). Both sides must
make the same merges; a difference is flagged. A configuration with more robots
than free cells prints ``-``. Asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from checkouts import ROOT, maze_file, worker_result

BASELINE = "/work/wt/baseline"


def worker(spec: dict) -> dict:
    """Run one configuration for ``steps`` steps with the cslam_game on the path."""
    import cslam_game
    from cslam_game import SimConfig, Simulation
    from cslam_game.core.mapfile import load_map

    assert Path(cslam_game.__file__).resolve().is_relative_to(Path.cwd().resolve())

    world = load_map(spec["map"])
    if spec["robots"] > world.free_cells:
        return {"fits": False}
    config = SimConfig(
        map=world,
        robots=spec["robots"],
        strategy=spec["strategy"],
        merge_guard=spec["guard"],
        seed=0,
    )
    sim = Simulation(config)  # setup (start cells, the world's masks) is not a step
    c0 = time.process_time()
    while not sim.finished and sim.step_count < spec["steps"]:
        sim.step()
    cpu = time.process_time() - c0
    known = sum(g.map.known_cells() for g in sim.groups)
    merges = [(m.step, m.robots, m.offset) for m in sim.merges]
    return {"fits": True, "cpu": cpu, "steps": max(sim.step_count, 1), "merges": merges,
            "known": known, "match_s": sim.match_s}  # fmt: skip


def side_run(path: str, spec: dict) -> dict:
    return {"fits": True, **worker_result(path, __file__, spec)}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--robots", default="1,5,16,50,100")
    p.add_argument("--sides", default="15,61,121,512")
    p.add_argument("--strategy", default="thesis")
    p.add_argument("--guard", action="store_true")
    p.add_argument("--baseline", default=BASELINE)
    p.add_argument("--no-baseline", action="store_true", help="this checkout only")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return 0
    robots = [int(r) for r in args.robots.split(",")]
    sides = [int(s) for s in args.sides.split(",")]
    print(
        f"ms CPU per step over the first {args.steps} steps, {args.strategy}"
        f"{' + guard' if args.guard else ''}, WS 5, AP 80, seed 0; "
        "baseline -> now (x speed-up)"
    )
    print("| robots | " + " | ".join(f"{s}x{s}" for s in sides) + " |")
    print("|---" * (len(sides) + 1) + "|")
    for n in robots:
        cells = []
        for side in sides:
            spec = dict(map=maze_file(side), robots=n, steps=args.steps,
                        strategy=args.strategy, guard=args.guard)  # fmt: skip
            new = side_run(str(ROOT), spec)
            if not new.get("fits"):
                cells.append("-")
                continue
            if "error" in new:
                cells.append(f"error: {new['error']}")
                continue
            now = 1e3 * new["cpu"] / new["steps"]
            if args.no_baseline:
                cells.append(f"{now:.2f}")
                continue
            old = side_run(args.baseline, spec)
            if "error" in old:
                cells.append(f"? -> {now:.2f}")
                continue
            before = 1e3 * old["cpu"] / old["steps"]
            flag = "" if old["merges"] == new["merges"] else " MERGES DIFFER"
            cells.append(f"{before:.2f} -> {now:.2f} (x{before / now:.1f}){flag}")
        print(f"| {n} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
