"""Perfect alley mazes (one path between any two cells), like Moving AI's ``maze512-*-0``.

    python benchmarks/perfect_maze.py SIDE [--seed S] [--out FILE]

The benchmarks need maps nobody tuned for: ``perfect_maze(512)`` stands in for
``maze512-1-0`` (corridors one cell wide, 130,049 free cells against its
131,071). Cells sit on odd rows and columns; a seeded depth-first search (an
explicit stack, no recursion) knocks out the wall between a cell and an unvisited
neighbour, so every free cell is connected and there are no loops.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

if __name__ == "__main__":  # as a script: this checkout's package (imported, the caller's)
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cslam_game.core.mapfile import write_map  # noqa: E402
from cslam_game.core.world import WorldMap  # noqa: E402


def perfect_maze(side: int, seed: int = 0) -> WorldMap:
    """A ``side`` x ``side`` perfect maze with a wall border (``side`` >= 3)."""
    cells = (side - 1) // 2  # cells per axis, at rows/cols 1, 3, ..., 2 * cells - 1
    free = np.zeros((side, side), dtype=bool)
    seen = np.zeros((cells, cells), dtype=bool)
    rng = np.random.default_rng(seed)
    stack = [(0, 0)]
    seen[0, 0] = True
    free[1, 1] = True
    steps = ((-1, 0), (0, 1), (1, 0), (0, -1))
    while stack:
        r, c = stack[-1]
        options = [
            (r + dr, c + dc)
            for dr, dc in steps
            if 0 <= r + dr < cells and 0 <= c + dc < cells and not seen[r + dr, c + dc]
        ]
        if not options:
            stack.pop()
            continue
        nr, nc = options[int(rng.integers(len(options)))]
        seen[nr, nc] = True
        free[2 * nr + 1, 2 * nc + 1] = True
        free[r + nr + 1, c + nc + 1] = True  # the wall between the two cells
        stack.append((nr, nc))
    return WorldMap(free, name=f"perfect{side}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("side", type=int)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="map file to write (default: print the free cell count)")
    args = p.parse_args()
    world = perfect_maze(args.side, args.seed)
    if args.out:
        write_map(world, args.out, f"perfect maze {args.side}x{args.side}, seed {args.seed}")
    print(f"{args.side}x{args.side} perfect maze, {world.free_cells} free cells")
    return 0


if __name__ == "__main__":
    sys.exit(main())
