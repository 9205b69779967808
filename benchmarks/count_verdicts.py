"""The guard's verdicts a swarm's step asks for, and how many of them an exact rule cannot skip.

    python benchmarks/count_verdicts.py [--map maze121 | --side 512] [--robots 100]
        [--steps 60] [--last 10]

SPEC compares every unmerged pair of groups every step, and the merge guard decides
every pair whose best window pair reaches AP. This runs one seeded run (coordinated +
guard, WS 5, AP 80, seed 0) for ``--steps`` steps and prints, per step over the last
``--last`` steps: the verdicts asked (a map of the pair changed since its last verdict;
passes after a merge ask again), those with candidates (window pairs reaching AP), and
those whose candidate list changed since the pair's last verdict (a new translation
reaching AP or a better window pair for one): each of these needs a fresh verdict
whatever the algorithm, so their growth with robots bounds how a step's cost can grow.
Asserts nothing (see docs/RESULTS.md, session 11).
"""

from __future__ import annotations

import argparse
import hashlib
import time
from collections import defaultdict

from checkouts import maze_file

from cslam_game import SimConfig, Simulation
from cslam_game.core import guard_proposal


def counted_run(config: SimConfig, steps: int) -> tuple[Simulation, dict[int, list[int]], float]:
    """The run, with per step [verdicts asked, with candidates, candidates changed]."""
    last: dict[tuple, bytes] = {}
    per_step: dict[int, list[int]] = defaultdict(lambda: [0, 0, 0])
    plain = guard_proposal.GuardProposer._candidates

    def candidates(self, ga, gb, b_map, turn):
        rows = plain(self, ga, gb, b_map, turn)
        key = (ga.key, gb.key, turn)
        digest = hashlib.blake2b(rows.tobytes(), digest_size=8).digest() + repr(rows.shape).encode()
        count = per_step[self.sim.step_count]
        count[0] += 1
        count[1] += len(rows) > 0
        count[2] += last.get(key) != digest
        last[key] = digest
        return rows

    guard_proposal.GuardProposer._candidates = candidates
    try:
        sim = Simulation(config)
        start = time.process_time()
        while not sim.finished and sim.step_count < steps:
            sim.step()
        return sim, per_step, time.process_time() - start
    finally:
        guard_proposal.GuardProposer._candidates = plain


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--map", default="maze121", help="a map name or file (default maze121)")
    p.add_argument("--side", type=int, help="a perfect maze of this side instead of --map")
    p.add_argument("--robots", type=int, default=100, help="robots (default 100)")
    p.add_argument("--steps", type=int, default=60, help="steps to run (default 60)")
    p.add_argument("--last", type=int, default=10, help="steps averaged at the end (default 10)")
    args = p.parse_args()
    name = maze_file(args.side, 0) if args.side else args.map
    config = SimConfig(
        map=name, robots=args.robots, strategy="coordinated", merge_guard=True, seed=0
    )
    sim, per_step, cpu = counted_run(config, args.steps)
    tail = [per_step[k] for k in sorted(per_step)[-args.last :]] or [[0, 0, 0]]
    asked, reach, changed = (sum(row[i] for row in tail) / len(tail) for i in range(3))
    groups = len(sim.groups)
    print(
        f"{name}: {args.robots} robots, {sim.step_count} steps, {groups} groups "
        f"({groups * (groups - 1) // 2} pairs) left; per step over the last {len(tail)}: "
        f"{asked:.0f} verdicts asked, {reach:.0f} with candidates, {changed:.0f} with "
        f"candidates changed; {cpu:.1f} s CPU"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
