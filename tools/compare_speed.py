"""Whole runs of this checkout against the original code: same steps, merges, offsets, maps.

    python tools/compare_speed.py [--baseline /work/wt/baseline] [--quick] [--only SUBSTR]

Each configuration runs in two subprocesses, one with ``PYTHONPATH`` at the
baseline checkout (the code before the speed work, commit f148e91) and one at
this checkout; each prints per run its ``RunResult.behaviour()`` (every field
that must repeat: steps, merges with offsets, windows and turns, accuracy...)
and a digest of every group's final map (codes, origin, members). Any difference
is printed and the exit code is 1. CPU times of both sides are printed with
their ratio (measured in the same run, so the ratio holds on a noisy machine).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from checkouts import run_with  # noqa: E402

BASELINE = "/work/wt/baseline"


def configurations(quick: bool) -> list[dict]:
    """Shipped maps, rooms, random headings, the merge guard, limited radio, strategies."""
    seeds = range(2) if quick else range(4)
    out = []
    for name in ("map1", "map2", "map3", "map4", "map5", "rooms1", "rooms2"):
        for seed in seeds:
            out.append(dict(map=name, robots=5, seed=seed))
            out.append(dict(map=name, robots=4, seed=seed, headings="random"))
            out.append(dict(map=name, robots=5, seed=seed, merge_guard=True, ap=60))
            out.append(dict(map=name, robots=3, seed=seed, comm_range=4, comm_loss=0.3))
            out.append(dict(map=name, robots=6, seed=seed, strategy="coordinated", ws=4))
    for seed in seeds:
        out.append(dict(map="maze61", robots=5, seed=seed))
        out.append(dict(map="maze61", robots=5, seed=seed, headings="random"))
        out.append(
            dict(map="maze61", robots=8, seed=seed, strategy="coordinated", merge_guard=True)
        )
        out.append(dict(map="maze61", robots=6, seed=seed, comm_range=10, comm_loss=0.2))
        out.append(dict(map="rooms2", robots=8, seed=seed, ws=8, ap=28, headings="random"))
        out.append(dict(map="map3", robots=5, seed=seed, ws=2, ap=0, headings="random"))
        # the guard's own paths: coordinated, random headings (rivals), low AP (capped)
        out.append(
            dict(map="rooms1", robots=6, seed=seed, strategy="coordinated", merge_guard=True)
        )
        out.append(dict(map="maze61", robots=6, seed=seed, headings="random", merge_guard=True))
        out.append(
            dict(map="rooms2", robots=5, seed=seed, headings="random", merge_guard=True, ap=60)
        )
        out.append(
            dict(map="maze61", robots=8, seed=seed, ws=8, ap=28, merge_guard=True, max_steps=150)
        )
    if not quick:
        out.append(dict(map="maze121", robots=5, seed=0))
        out.append(dict(map="maze121", robots=16, seed=0, strategy="coordinated", merge_guard=True))
        out.append(dict(map="maze61", robots=16, seed=0, ws=8, ap=28, headings="random"))
        for headings in ("north", "random"):  # issue 14's guarded cliff, capped
            out.append(
                dict(map="maze121", robots=16, seed=0, ws=8, ap=28, merge_guard=True,
                     headings=headings, max_steps=120)
            )  # fmt: skip
        out.append(
            dict(map="maze121", robots=100, seed=0, strategy="coordinated", merge_guard=True,
                 max_steps=60)
        )  # fmt: skip
    return out


def map_digest(sim) -> str:
    """Every group's final map (codes, origin) and members, hashed."""
    h = hashlib.sha256()
    for group in sim.groups:
        h.update(repr((group.members, group.map.origin, group.map.grid.shape)).encode())
        h.update(group.map.grid.tobytes())
    return h.hexdigest()[:16]


def worker() -> None:
    """Run the configurations on stdin (one JSON list) with the cslam_game on the path."""
    from cslam_game import SimConfig, Simulation

    for spec in json.load(sys.stdin):
        c0 = time.process_time()
        sim = Simulation(SimConfig(**spec))
        result = sim.run()
        cpu = time.process_time() - c0
        out = {"behaviour": result.behaviour(), "maps": map_digest(sim), "cpu": cpu}
        print(json.dumps(out, default=list), flush=True)


def run_side(path: str, specs: list[dict]) -> list[dict]:
    try:
        lines = run_with(path, __file__, ["--worker"], stdin=json.dumps(specs))
    except RuntimeError as err:
        sys.exit(f"worker at {path} failed: {err}")
    return [json.loads(line) for line in lines]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--baseline", default=BASELINE)
    p.add_argument("--quick", action="store_true", help="two seeds, no maze121")
    p.add_argument("--only", default="", help="only configurations whose text holds this")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        worker()
        return 0
    specs = [s for s in configurations(args.quick) if args.only in json.dumps(s)]
    bad = 0
    total = {"baseline": 0.0, "now": 0.0}
    for spec in specs:  # one configuration at a time, both sides: the ratio shares the noise
        old, new = run_side(args.baseline, [spec])[0], run_side(str(ROOT), [spec])[0]
        total["baseline"] += old["cpu"]
        total["now"] += new["cpu"]
        shared = [k for k in old["behaviour"] if k in new["behaviour"]]  # fields added later
        ratio = old["cpu"] / max(new["cpu"], 1e-9)
        same = old["maps"] == new["maps"] and all(  # (other work) are not the baseline's
            old["behaviour"][k] == new["behaviour"][k] for k in shared
        )
        bad += not same
        print(
            f"{'same' if same else 'DIFFERENT':9s} {json.dumps(spec)}: "
            f"{new['behaviour']['steps']} steps, {len(new['behaviour']['merges'])} merges; "
            f"cpu {old['cpu']:.2f} s -> {new['cpu']:.2f} s (x{ratio:.2f})",
            flush=True,
        )
        if not same:
            if old["maps"] != new["maps"]:
                print("    final maps differ")
            for key in shared:
                if old["behaviour"][key] != new["behaviour"][key]:
                    print(f"    {key}: {old['behaviour'][key]!r} != {new['behaviour'].get(key)!r}")
    print(
        f"{len(specs) - bad}/{len(specs)} identical; total cpu {total['baseline']:.1f} s -> "
        f"{total['now']:.1f} s (x{total['baseline'] / max(total['now'], 1e-9):.2f})"
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
