"""Compare runs of this checkout with another (the pristine baseline), step for step.

Usage (two processes, one per code version, each with its own PYTHONPATH):

    PYTHONPATH=. python tools/compare_baseline.py ours > ours.jsonl
    PYTHONPATH=/work/wt/baseline python tools/compare_baseline.py base ours.jsonl > base.jsonl
    python tools/compare_baseline.py diff ours.jsonl base.jsonl

``ours`` runs every config to its end. ``base`` runs the same configs; a run that ours
ended as stalled is run by the baseline to exactly that step (``max_steps``), so the
two must agree on every robot's trail, every merge and every map up to there.
"""

from __future__ import annotations

import hashlib
import json
import sys

MAPS = ("map1", "map2", "map3", "map4", "map5", "rooms1", "rooms2", "maze61")


def configs(quick: bool = False):
    """(name, SimConfig keyword arguments) of the compared runs."""
    seeds = range(3) if quick else range(6)
    for mapname in MAPS:
        for seed in seeds:
            for robots in (2, 5, 9):
                base = {"map": mapname, "robots": robots, "seed": seed}
                yield base
                yield {**base, "ap": 60}
                yield {**base, "headings": "random"}
                yield {**base, "comm_range": 8, "comm_loss": 0.2}
                yield {**base, "strategy": "coordinated", "ap": 60}
                if mapname != "maze61":
                    yield {**base, "ap": 40}


def state_of(sim) -> dict:
    """Everything the run did, hashed: trails, merges, group maps, step count."""
    digest = hashlib.sha256()
    for robot in sim.robots:
        digest.update(repr(robot.trail).encode())
    for group in sim.groups:
        digest.update(repr((group.members, group.map.origin)).encode())
        digest.update(group.map.grid.tobytes())
    merges = [(m.step, m.robots, m.offset, m.correct, m.rotation) for m in sim.merges]
    return {"steps": sim.step_count, "hash": digest.hexdigest(), "merges": merges,
            "explored": sim.explored}  # fmt: skip


def main(argv: list[str]) -> int:
    from cslam_game import SimConfig, Simulation

    mode = argv[0]
    if mode == "diff":
        ours = [json.loads(line) for line in open(argv[1])]
        base = [json.loads(line) for line in open(argv[2])]
        bad = [(o["config"], o, b) for o, b in zip(ours, base) if o["state"] != b["state"]]
        stalled = sum(o["stalled"] for o in ours)
        print(f"{len(ours)} runs, {len(bad)} differ; {stalled} ended stalled")
        for config, o, b in bad[:10]:
            print("DIFF", config, o["state"], b["state"])
        return 1 if bad or len(ours) != len(base) else 0
    quick = "--quick" in argv
    stalled_at = {}
    if mode == "base":
        for line in open(argv[1]):
            row = json.loads(line)
            if row["stalled"]:
                stalled_at[json.dumps(row["config"], sort_keys=True)] = row["state"]["steps"]
    for kwargs in configs(quick):
        key = json.dumps(kwargs, sort_keys=True)
        if key in stalled_at:
            kwargs = {**kwargs, "max_steps": stalled_at[key]}
        sim = Simulation(SimConfig(**kwargs))
        while not sim.finished:
            sim.step()
        row = {"config": json.loads(key), "state": state_of(sim),
               "stalled": bool(getattr(sim, "stalled", False))}  # fmt: skip
        print(json.dumps(row), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
