"""Merge precision and step cost of the merge guard (issue 12), against another checkout.

    PYTHONPATH=. python tools/trust_study.py run SET > new.jsonl
    PYTHONPATH=/work/wt/baseline python tools/trust_study.py run SET > old.jsonl
    python tools/trust_study.py compare old.jsonl new.jsonl

SET: ``shipped`` (map1-map5, rooms1, rooms2; 5 robots; seeds 0-9; AP 60 and 80),
``maze33`` (perfect 33x33 mazes from ``cslam maps generate --perfect`` in MAZES, 16 robots),
``maze128`` (perfect 128x128 mazes, 16 robots) or ``maze128x100`` (100 robots). Every run
has the guard on; ``APS=80`` limits the maze sets to one AP. ``compare`` prints, per group
of runs, merges, precision (correct / merges), undone merges per 100 merges, wrong final
maps, and the mean steps of the runs both explored with their ratio new / old (the same
runs, so the ratio is paired).
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

MAZES = Path(os.environ.get("MAZES", "/tmp/trust/mazes"))
#: the APs of the maze sets, e.g. APS=80 for the 100-robot runs (minutes each)
APS = [float(ap) if "." in ap else int(ap) for ap in os.environ.get("APS", "60,80").split(",")]


def configs(name: str):
    if name == "shipped":
        for m in ("map1", "map2", "map3", "map4", "map5", "rooms1", "rooms2"):
            for ap in (60, 80):
                for seed in range(10):
                    yield {"map": m, "robots": 5, "ap": ap, "seed": seed}
    elif name.startswith("maze"):
        size, _, robots = name[4:].partition("x")
        for path in sorted(MAZES.glob(f"perfect{size}_*.txt")):
            for seed in range(3 if size == "33" else 1):
                for ap in APS:
                    yield {"map": str(path), "robots": int(robots or 16), "ap": ap, "seed": seed}


def run(name: str) -> None:
    from cslam_game import SimConfig, simulate

    for kwargs in configs(name):
        t0, cpu0 = time.perf_counter(), time.process_time()
        extra = json.loads(os.environ.get("EXTRA", "{}"))  # e.g. EXTRA='{"guard_overlap": 2}'
        r = simulate(SimConfig(merge_guard=True, **kwargs, **extra))
        row = {
            "config": kwargs, "steps": r.steps, "explored": r.explored,
            "merges": len(r.merges), "correct": sum(m.correct for m in r.merges),
            "undone": r.undone_merges, "accuracy": r.map_accuracy,
            "seconds": time.perf_counter() - t0, "cpu_s": time.process_time() - cpu0,
        }  # fmt: skip
        print(json.dumps(row), flush=True)


def compare(old_path: str, new_path: str) -> None:
    old = {json.dumps(r["config"], sort_keys=True): r for r in map(json.loads, open(old_path))}
    new = {json.dumps(r["config"], sort_keys=True): r for r in map(json.loads, open(new_path))}
    groups: dict[tuple, list[str]] = {}
    for key in new:
        if key in old:
            c = json.loads(key)
            name = Path(c["map"]).stem.split("_")[0]
            groups.setdefault((name, c["robots"], c["ap"]), []).append(key)
    print(
        "| maps | robots | AP | runs | merges old/new | precision old/new | undone per 100 "
        "merges old/new | wrong final maps old/new | steps old/new (both explored) | ratio |"
    )
    print("|---|---:|---:|---:|---|---|---|---|---|---:|")
    for (m, robots, ap), keys in sorted(groups.items()):
        line = []
        for side in (old, new):
            rows = [side[k] for k in keys]
            merges = sum(r["merges"] for r in rows)
            line.append((merges, sum(r["correct"] for r in rows) / max(merges, 1),
                         100 * sum(r["undone"] for r in rows) / max(merges, 1),
                         sum(r["accuracy"] < 1 for r in rows)))  # fmt: skip
        both = [k for k in keys if old[k]["explored"] and new[k]["explored"]]
        so = sum(old[k]["steps"] for k in both) / max(len(both), 1)
        sn = sum(new[k]["steps"] for k in both) / max(len(both), 1)
        (mo, po, uo, wo), (mn, pn, un, wn) = line
        print(
            f"| {m} | {robots} | {ap:g} | {len(keys)} | {mo}/{mn} | {po:.3f}/{pn:.3f} | "
            f"{uo:.1f}/{un:.1f} | {wo}/{wn} | {so:.1f}/{sn:.1f} | {sn / so if so else 0:.3f} |"
        )


if __name__ == "__main__":
    if sys.argv[1] == "run":
        run(sys.argv[2])
    else:
        compare(sys.argv[2], sys.argv[3])
