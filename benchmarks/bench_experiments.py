"""Experiment benchmark: wall time of the full Table 5.1 (target <= 15 s on 2 cores).

    python benchmarks/bench_experiments.py [--jobs N] [--executor process|dask|serial]
                                           [--runs 30] [--no-plots] [--repeat K]

Runs ``cslam experiment robots`` (5 maps x 5 robot counts x 30 runs = 750 runs)
as a user would, in a fresh process, into a temporary folder, and prints:

- wall time of the whole command (start-up, runs, CSV, summary, report, plots),
  the best of ``--repeat``;
- the engine's share: the sum of the runs' own ``elapsed_s`` divided by the
  jobs (what perfect parallelism over the engine alone would take);
- the rest: process start-up, pool, CSV, report and plots (our overhead);
- the CPU load before starting (the machine is shared: a busy machine slows
  everything, so the figure is reported, not asserted).
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 15.0


def one_run(args: argparse.Namespace, out: Path) -> tuple[float, float, int]:
    cmd = [sys.executable, "-m", "cslam_game.cli", "experiment", "robots", "--runs",
           str(args.runs), "--out", str(out), "--jobs", str(args.jobs), "--executor",
           args.executor, "--quiet"]  # fmt: skip
    if args.no_plots:
        cmd.append("--no-plots")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True)
    wall = time.perf_counter() - t0
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    engine = sum(float(r["elapsed_s"]) for r in rows)
    return wall, engine, len(rows)


def main() -> None:
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=cores)
    parser.add_argument("--executor", default="process", choices=("process", "dask", "serial"))
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"Table 5.1: 5 maps x 5 robot counts x {args.runs} runs, {args.executor}, "
          f"{args.jobs} jobs on {cores} cores (load before: {load:.2f})")  # fmt: skip
    best = None
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            wall, engine, rows = one_run(args, Path(tmp) / "t51")
        jobs = 1 if args.executor == "serial" else args.jobs
        share = engine / jobs
        print(f"  {rows} runs: wall {wall:.2f} s; engine {engine:.2f} s CPU "
              f"(/{jobs} jobs = {share:.2f} s); the rest {wall - share:.2f} s")  # fmt: skip
        best = wall if best is None else min(best, wall)
    verdict = "meets" if best <= TARGET_S else "MISSES"
    print(f"best wall time {best:.2f} s: {verdict} the target of {TARGET_S:.0f} s")


if __name__ == "__main__":
    main()
