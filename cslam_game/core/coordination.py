"""Coordinated exploration for robots that share one map (beyond the thesis; issue 5).

With the thesis rule every robot of a merged group heads for its own nearest
yellow field, so teammates often chase the same one. Here the group assigns
targets one robot at a time in the manner of Burgard et al. (2005,
"Coordinated multi-robot exploration"): every yellow field has a utility of 1;
the robot-field pair with the best utility minus travel cost is assigned next,
and the utility of fields near an assigned target drops, so the next robots
spread out. No two robots take the same field while an unclaimed one is
reachable. A robot's previous target earns a small bonus (hysteresis), so
targets do not flap from step to step.

Travel costs are true path lengths on the shared map: one multi-source
breadth-first search per group and step gives every robot's distance to every
yellow field and its first move toward each, so the chosen move needs no second
search. (Its work is still that of one search per robot: every robot-to-field
distance is needed, and no exact shortcut gives them all for less.)
"""

from __future__ import annotations

import numpy as np

from .directions import Heading
from .local_map import LocalMap
from .planning import HEADINGS, yellow_table

#: utility lost per step of travel
COST_PER_STEP = 0.05
#: fields within this many cells (Manhattan) of an assigned target lose utility
DISCOUNT_RADIUS = 3
#: bonus of a robot's previous target: it keeps it unless another is ~2 steps better
HYSTERESIS = 0.1

Target = tuple[int, int]
Plan = tuple[Heading | None, Target | None]


def assign_targets(
    local: LocalMap, positions: list[tuple[int, int]], previous: list[Target | None]
) -> list[Plan]:
    """Per robot (in the given order): its move and target yellow field, or (None, None)."""
    table = yellow_table(local, positions)
    keep = np.flatnonzero((table.lengths > 0).any(axis=0))  # the fields some robot reaches
    cells, moves = table.cells[keep], table.moves[:, keep]
    value = _initial_values(table.lengths[:, keep], cells, previous)
    plan: list[Plan] = [(None, None)] * len(positions)
    utility = np.ones(len(cells))
    claimed = np.zeros(len(cells), dtype=bool)
    for _ in positions:
        score = utility[None, :] + value
        open_for = np.where((~claimed) & np.isfinite(value), score, -np.inf)
        has_open = np.isfinite(open_for).any(axis=1, keepdims=True)
        score = np.where(has_open, open_for, score)  # share only when nothing is left open
        if not np.isfinite(score).any():
            break
        robot, k = np.unravel_index(int(np.argmax(score)), score.shape)
        plan[robot] = (HEADINGS[moves[robot, k]], (int(cells[k, 0]), int(cells[k, 1])))
        value[robot] = -np.inf
        claimed[k] = True
        near = np.abs(cells - cells[k]).sum(axis=1)
        utility -= np.clip(1 - near / (DISCOUNT_RADIUS + 1), 0, None)
    return plan


def _initial_values(lengths: np.ndarray, cells: np.ndarray, previous) -> np.ndarray:
    """-cost of each robot reaching each field (-inf: unreachable), plus the hysteresis bonus."""
    value = np.where(lengths > 0, -COST_PER_STEP * lengths, -np.inf)
    column = {cell: k for k, cell in enumerate(map(tuple, cells.tolist()))}
    for robot, target in enumerate(previous):
        k = None if target is None else column.get(tuple(target))
        if k is not None and np.isfinite(value[robot, k]):
            value[robot, k] += HYSTERESIS
    return value
