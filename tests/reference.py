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
