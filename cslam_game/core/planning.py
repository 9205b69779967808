"""Where each robot goes next (thesis §4.2.2, SPEC "Planning").

``thesis`` strategy: step onto a neighbouring yellow field if there is one,
preferring left, then straight, then right, then back ("always prefer left");
otherwise take the first step of a breadth-first path over known free cells to
the nearest yellow field, neighbours expanded N, E, S, W. Re-planned every step.
"""

from __future__ import annotations

from collections import deque

from .directions import DIRECTIONS, Heading
from .local_map import YELLOW, LocalMap

STRATEGIES = ("thesis",)

PREFERENCE = (Heading.left, lambda h: h, Heading.right, Heading.back)


def neighbour_yellow(local: LocalMap, pos: tuple[int, int], heading: Heading) -> Heading | None:
    """The preferred neighbouring yellow field (left, straight, right, back), if any."""
    r, c = pos
    for turn in PREFERENCE:
        d = turn(heading)
        dr, dc = DIRECTIONS[d]
        if local.get(r + dr, c + dc) == YELLOW:
            return Heading(d)
    return None


def first_step_to_nearest_yellow(local: LocalMap, pos: tuple[int, int]) -> Heading | None:
    """BFS over known free cells; the first move of the path to the nearest yellow field.

    Returns None when no yellow field is reachable in the map.
    """
    flat = local.flat()
    h, w = local.shape
    start = (pos[0] + local.origin[0]) * w + pos[1] + local.origin[1]
    if not (0 <= pos[0] + local.origin[0] < h and 0 <= pos[1] + local.origin[1] < w):
        return None
    steps = [(d, dr * w + dc, dr, dc) for d, (dr, dc) in enumerate(DIRECTIONS)]
    first: dict[int, int] = {start: -1}  # cell -> first move taken from start to reach it
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        row, col = divmod(cell, w)
        for d, delta, dr, dc in steps:
            if not (0 <= row + dr < h and 0 <= col + dc < w):
                continue
            nxt = cell + delta
            code = flat[nxt]
            if nxt in first or not (code == YELLOW or code >= 0):
                continue
            move = d if cell == start else first[cell]
            if code == YELLOW:
                return Heading(move)
            first[nxt] = move
            queue.append(nxt)
    return None


def plan_thesis(local: LocalMap, pos: tuple[int, int], heading: Heading) -> Heading | None:
    """The thesis strategy for one robot; None means stay (nothing left to explore)."""
    move = neighbour_yellow(local, pos, heading)
    if move is not None:
        return move
    return first_step_to_nearest_yellow(local, pos)
