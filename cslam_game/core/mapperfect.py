"""Perfect mazes: one path between any two free cells (no loops), every alley one cell
wide, like the Moving AI benchmark's ``maze512-1-*`` maps.

The most self-similar kind of map (issues 12 and 13): the benchmarks and the trust
studies measure on them because nobody tuned anything for them. Cells sit on odd rows
and columns; a seeded depth-first backtracker (an explicit stack) opens the wall
between a cell and a random unvisited neighbour (tried N, E, S, W), so the free cells
form one tree. Only ``numpy.random.default_rng(seed)`` is used: a seed gives one map.
"""

from __future__ import annotations

import numpy as np

from .mapgen import check_int, check_size
from .world import WorldMap

_STEPS = ((-1, 0), (0, 1), (1, 0), (0, -1))  # N, E, S, W on the lattice of cells


def perfect_maze(size: int | tuple[int, int], seed: int = 0) -> WorldMap:
    """A perfect maze with a wall border: ``size`` N or (rows, cols), each side >= 3.

    Cells at rows and columns 1, 3, ..., so an even side leaves one more wall row or
    column at the far edge; the free cell count is fixed by the size
    (2 x cells - 1 for cells = ((rows - 1) // 2) x ((cols - 1) // 2)).
    """
    h, w = check_size(size)
    check_int("seed", seed, 0)
    rows, cols = (h - 1) // 2, (w - 1) // 2
    free = np.zeros((h, w), dtype=bool)
    seen = np.zeros((rows, cols), dtype=bool)
    rng = np.random.default_rng(seed)
    stack = [(0, 0)]
    seen[0, 0] = free[1, 1] = True
    while stack:
        r, c = stack[-1]
        options = [
            (r + dr, c + dc)
            for dr, dc in _STEPS
            if 0 <= r + dr < rows and 0 <= c + dc < cols and not seen[r + dr, c + dc]
        ]
        if not options:
            stack.pop()
            continue
        nr, nc = options[int(rng.integers(len(options)))]
        seen[nr, nc] = free[2 * nr + 1, 2 * nc + 1] = True
        free[r + nr + 1, c + nc + 1] = True  # the wall between the two cells
        stack.append((nr, nc))
    return WorldMap(free=free, name=f"perfect{h}x{w}-seed{seed}")
