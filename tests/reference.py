"""Plain-loop reference implementations, written straight from SPEC.md's text.

They are deliberately slow and obvious: the fast code is proven against them.
"""

from __future__ import annotations

from cslam_game.core.local_map import WALL


def reference_best_match(a, b, ws):
    """Return (agree, (i, j), (k, l)) of the best window pair, or None if a map is too small."""
    ha, wa = len(a), len(a[0])
    hb, wb = len(b), len(b[0])
    if min(ha, wa, hb, wb) < ws:
        return None
    best = None
    for i in range(ha - ws + 1):
        for j in range(wa - ws + 1):
            for k in range(hb - ws + 1):
                for m in range(wb - ws + 1):
                    agree = 0
                    for u in range(ws):
                        for v in range(ws):
                            x = int(a[i + u][j + v])
                            if x >= WALL and x == int(b[k + u][m + v]):
                                agree += 1
                    if best is None or agree > best[0]:
                        best = (agree, (i, j), (k, m))
    return best


def reference_turn_grid(grid, turned_value, k):
    """Turn a grid clockwise k times with plain loops: new[i][j] = old[h - 1 - j][i]."""
    g = [list(map(int, row)) for row in grid]
    for _ in range(k % 4):
        h, w = len(g), len(g[0])
        g = [[g[h - 1 - j][i] for j in range(h)] for i in range(w)]
    return [[turned_value(x, k) if x >= 0 else x for x in row] for row in g]


def reference_best_turned_match(a, b, ws, turned_value):
    """Best over B turned 0..3 quarter turns clockwise; ties to the smallest turn.

    Returns (agree, turn, (i, j), (k, l)) with B's window in the turned grid, or None.
    """
    best = None
    for k in range(4):
        found = reference_best_match(a, reference_turn_grid(b, turned_value, k), ws)
        if found is not None and (best is None or found[0] > best[0]):
            best = (found[0], k, found[1], found[2])
    return best
