"""What a robot learns on a cell (thesis §4.2.4, SPEC "Sensing on a cell").

The robot sees which of its four true neighbours are free. Each neighbour becomes
wall or (if not yet visited) yellow, and its own cell gets its landmark value. A
robot trusts its own eyes: a contradiction with its map (only possible after a
wrong merge) is overwritten and counted as one inconsistency per cell.
"""

from __future__ import annotations

import numpy as np

from .directions import DIRECTIONS
from .landmarks import MASK_BITS, rotate_mask_cw
from .local_map import WALL, YELLOW, LocalMap
from .world import WorldMap


def sense(
    world: WorldMap,
    true_pos: tuple[int, int],
    local: LocalMap,
    frame_pos: tuple[int, int],
    values: np.ndarray,
    turn: int = 0,
) -> int:
    """Write one observation into ``local``; return the number of contradicted cells.

    ``turn``: the true direction of the frame's north in quarter turns clockwise
    (issue 6); the robot sees its neighbours relative to itself, so the true open
    mask is turned back into the frame.
    """
    (tr, tc), (fr, fc) = true_pos, frame_pos
    mask = world.open_masks[tr][tc]
    if turn:
        mask = rotate_mask_cw(mask, -turn)
    inconsistencies = 0
    *neighbours, here = local.around(fr, fc)
    for (dr, dc), bit, known in zip(DIRECTIONS, MASK_BITS, neighbours):
        if mask & bit:
            if known == WALL:
                inconsistencies += 1
            if known < YELLOW or known == WALL:  # unknown or contradicted
                local.set(fr + dr, fc + dc, YELLOW)
        elif known != WALL:
            inconsistencies += known >= YELLOW  # map said free
            local.set(fr + dr, fc + dc, WALL)
    value = values.item(mask)
    if here != value:
        inconsistencies += here == WALL or here >= 0
        local.set(fr, fc, value)
    return inconsistencies
