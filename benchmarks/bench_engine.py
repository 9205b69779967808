"""Engine benchmark: prints figures, asserts nothing (machines are shared and noisy).

    python benchmarks/bench_engine.py [--quick]

1. exact vectorized matcher vs the plain-loop reference (tests/reference.py) on
   20x20 and 60x60 partially known maps, and the ratio, measured in this run;
2. median time of a 5-robot run on the ~100-cell maps (target <= 10 ms);
3. time per step of a 5-robot run on maze61 (target <= 0.2 ms).
Run times are this process's CPU time (wall time beside it), the least of three
runs of each configuration: on a shared machine the rest measures the neighbours.
The plain loop takes minutes at 60x60, so there it runs over the first rows of
A's windows and is scaled by the number of rows (its work per row is uniform).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cslam_game import SimConfig, Simulation  # noqa: E402
from cslam_game.core.landmarks import true_landmarks  # noqa: E402
from cslam_game.core.local_map import UNKNOWN, YELLOW  # noqa: E402
from cslam_game.core.mapfile import generate_map, load_map, resolve_map  # noqa: E402
from cslam_game.core.matching import best_match, required_agree  # noqa: E402
from tests.reference import reference_best_match  # noqa: E402


def partial_maps(side: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Two overlapping crops of one true map, each with a third unknown and some yellow."""
    rng = np.random.default_rng(seed)
    world = generate_map(side + 12, (side + 10) ** 2 // 2, seed)
    truth = true_landmarks(world.free, "thesis")
    crops = [truth[:side, :side].copy(), truth[5 : 5 + side, 7 : 7 + side].copy()]
    for grid in crops:
        grid[(grid >= 0) & (rng.random(grid.shape) < 0.15)] = YELLOW
        grid[rng.random(grid.shape) < 0.33] = UNKNOWN
    return crops[0], crops[1]


def timed(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_matcher(side: int, ws: int, rows: int | None) -> None:
    a, b = partial_maps(side)
    fast = timed(lambda: best_match(a, b, ws), 5)
    need = required_agree(80, ws)
    fast_ap = timed(lambda: best_match(a, b, ws, need), 5)
    total_rows = a.shape[0] - ws + 1
    part = a if rows is None else a[: rows + ws - 1]
    t0 = time.perf_counter()
    ref = reference_best_match(part.tolist(), b.tolist(), ws)
    slow = (time.perf_counter() - t0) * (total_rows / (rows or total_rows))
    m = best_match(a, b, ws)
    if rows is None:
        assert (m.agree, m.a_window, m.b_window) == ref, "fast matcher disagrees with the reference"
    note = "" if rows is None else f" (plain loop over {rows}/{total_rows} window rows, scaled)"
    print(
        f"matcher {side}x{side}, WS {ws}: plain loop {slow:8.2f} s, vectorized exact best "
        f"{fast * 1e3:7.2f} ms (x{slow / fast:,.0f}), with AP 80 cut-off {fast_ap * 1e3:7.2f} ms "
        f"(x{slow / fast_ap:,.0f}){note}"
    )


def run_times(config: SimConfig, repeat: int) -> tuple[float, float, int]:
    """Least CPU and wall time of ``repeat`` runs of one configuration, and its steps."""
    cpu = wall = float("inf")
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        result = Simulation(config).run()
        cpu = min(cpu, time.process_time() - c0)
        wall = min(wall, time.perf_counter() - t0)
    return cpu, wall, result.steps


def bench_small_runs(seeds: int, repeat: int) -> None:
    cpu, wall = [], []
    for name in ["map1", "map2", "map3", "map4", "map5"]:
        world = load_map(resolve_map(name))
        for seed in range(seeds):
            c, w, _ = run_times(SimConfig(map=world, robots=5, seed=seed), repeat)
            cpu.append(c)
            wall.append(w)
    print(
        f"5-robot run on map1-map5 (~100 cells), {len(cpu)} runs (least of {repeat} each): "
        f"median {statistics.median(cpu) * 1e3:.2f} ms CPU, mean {statistics.mean(cpu) * 1e3:.2f}"
        f" ms (wall median {statistics.median(wall) * 1e3:.2f} ms; target <= 10 ms; "
        f"the thesis reports 3-39 s per run)"
    )


def bench_large_steps(seeds: int, repeat: int) -> None:
    world = load_map(resolve_map("maze61"))
    cpu, wall, steps = 0.0, 0.0, 0
    for seed in range(seeds):
        c, w, n = run_times(SimConfig(map=world, robots=5, seed=seed), repeat)
        cpu, wall, steps = cpu + c, wall + w, steps + n
    print(
        f"5-robot run on maze61 ({world.free_cells} free cells), {seeds} runs (least of "
        f"{repeat} each), {steps} steps: {cpu / steps * 1e3:.3f} ms CPU per step "
        f"(wall {wall / steps * 1e3:.3f}; target <= 0.2 ms)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer runs, shorter plain loops")
    args = parser.parse_args()
    bench_matcher(20, 5, None)
    bench_matcher(60, 5, 1 if args.quick else 4)
    repeat = 1 if args.quick else 3
    bench_small_runs(4 if args.quick else 20, repeat)
    bench_large_steps(1 if args.quick else 5, repeat)


if __name__ == "__main__":
    main()
