"""Swarm benchmark (issue 6): 100 robots on maze121 run to the end; target <= 20 s.

    python benchmarks/bench_swarm.py [--robots 100] [--map maze121] [--seed 0] [--ws 5]
                                     [--headings north|random] [--comm-range N] [--repeat 1]

Fewer robots on a large map are the harder case for matching (maps grow large
before they merge): ``--robots 16`` is the game's large-map example.

Prints steps, merges (wrong), wall time, the share spent in matching and a
verdict against the target; asserts nothing (machines are shared and noisy: the
best of ``--repeat`` runs counts). Importing cslam_game first keeps BLAS on one
thread (see cslam_game/__init__.py).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cslam_game import SimConfig, Simulation  # noqa: E402
from cslam_game.cli.options import comm_range  # noqa: E402

TARGET_S = 20.0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, default=100)
    p.add_argument("--map", default="maze121")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--ws", type=int, default=5)
    p.add_argument("--headings", default="north", choices=("north", "random"))
    p.add_argument("--comm-range", type=comm_range, default=None)
    p.add_argument("--repeat", type=int, default=1)
    args = p.parse_args()
    config = SimConfig(
        map=args.map,
        robots=args.robots,
        seed=args.seed,
        ws=args.ws,
        headings=args.headings,
        comm_range=args.comm_range,
    )
    print(
        f"{args.robots} robots on {args.map}, WS {args.ws}, seed {args.seed}, "
        f"headings {args.headings}, "
        f"comm range {args.comm_range}"
    )
    best = None
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        sim = Simulation(config)
        result = sim.run()
        wall = time.perf_counter() - t0
        print(
            f"  {result.steps} steps, explored {result.explored}, {len(result.merges)} merges "
            f"({result.wrong_merges} wrong), {result.refused_merges} refused; wall {wall:.2f} s, "
            f"matching {result.match_s:.2f} s ({100 * result.match_s / wall:.0f} %)"
        )
        best = wall if best is None else min(best, wall)
    verdict = "meets" if best <= TARGET_S else "MISSES"
    print(f"best wall {best:.2f} s: {verdict} the target of {TARGET_S:g} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
