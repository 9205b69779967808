"""Where each robot goes next (thesis §4.2.2, SPEC "Planning").

``thesis`` strategy: step onto a neighbouring yellow field if there is one,
preferring left, then straight, then right, then back ("always prefer left");
otherwise take the first step of a breadth-first path over known free cells to
the nearest yellow field, neighbours expanded N, E, S, W. Re-planned every step.
"""

from __future__ import annotations

from .directions import DIRECTIONS, Heading
from .local_map import YELLOW, LocalMap

STRATEGIES = ("thesis",)

HEADINGS = tuple(Heading)
#: per heading, the moves in order of preference: left, straight, right, back
PREFERENCE = {h: (h.left(), h, h.right(), h.back()) for h in Heading}


def neighbour_yellow(local: LocalMap, pos: tuple[int, int], heading: Heading) -> Heading | None:
    """The preferred neighbouring yellow field (left, straight, right, back), if any."""
    r, c = pos
    for d in PREFERENCE[heading]:
        dr, dc = DIRECTIONS[d]
        if local.get(r + dr, c + dc) == YELLOW:
            return d
    return None


def first_step_to_nearest_yellow(local: LocalMap, pos: tuple[int, int]) -> Heading | None:
    """BFS over known free cells; the first move of the path to the nearest yellow field.

    Each queued cell carries the first move that reached it, so no path is rebuilt.
    Returns None when no yellow field is reachable in the map.
    """
    flat, width = local.padded_flat()
    r, c = pos[0] + local.origin[0] + 1, pos[1] + local.origin[1] + 1
    if not (0 < r < len(flat) // width - 1 and 0 < c < width - 1):
        return None
    start = r * width + c
    deltas = (-width, 1, width, -1)  # N, E, S, W
    seen = bytearray(len(flat))
    seen[start] = 1
    cells, moves = [start], [-1]
    i = 0
    while i < len(cells):  # a yellow is returned when discovered: FIFO order, same as dequeued
        cell, move = cells[i], moves[i]
        i += 1
        for d, delta in enumerate(deltas):
            nxt = cell + delta
            if seen[nxt]:
                continue
            seen[nxt] = 1
            code = flat[nxt]
            if code == YELLOW:
                return HEADINGS[d if move < 0 else move]
            if code >= 0:
                cells.append(nxt)
                moves.append(d if move < 0 else move)
    return None


def plan_thesis(local: LocalMap, pos: tuple[int, int], heading: Heading) -> Heading | None:
    """The thesis strategy for one robot; None means stay (nothing left to explore)."""
    move = neighbour_yellow(local, pos, heading)
    if move is not None:
        return move
    return first_step_to_nearest_yellow(local, pos)
