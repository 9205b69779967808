"""Write perfect mazes (one path between any two cells: no loops) for measurements.

Depth-first backtracker over the odd lattice of an N x N grid with a wall border,
seeded; corridors and walls one cell wide, like the Moving AI ``maze512-1-*``
maps. Usage: ``python tools/perfect_maze.py OUT_DIR [--size 128] [--seeds 0 1 2]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def perfect_maze(size: int, seed: int) -> np.ndarray:
    """Free-cell mask of a perfect maze: nodes at odd (row, col), passages between."""
    rng = np.random.default_rng(seed)
    free = np.zeros((size, size), dtype=bool)
    last = size - 2 if size % 2 == 0 else size - 1  # nodes lie at odd indices < last
    start = (1, 1)
    free[start] = True
    stack = [start]
    while stack:
        r, c = stack[-1]
        options = [
            (dr, dc)
            for dr, dc in ((-2, 0), (0, 2), (2, 0), (0, -2))
            if 1 <= r + dr < last and 1 <= c + dc < last and not free[r + dr, c + dc]
        ]
        if not options:
            stack.pop()
            continue
        dr, dc = options[rng.integers(len(options))]
        free[r + dr // 2, c + dc // 2] = free[r + dr, c + dc] = True
        stack.append((r + dr, c + dc))
    return free


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("out", type=Path)
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for seed in args.seeds:
        free = perfect_maze(args.size, seed)
        text = "\n".join("".join("." if f else "#" for f in row) for row in free) + "\n"
        path = args.out / f"perfect{args.size}_{seed}.txt"
        path.write_text(text)
        print(path, int(free.sum()), "free cells")


if __name__ == "__main__":
    main()
