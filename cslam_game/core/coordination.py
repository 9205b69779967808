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
from .planning import HEADINGS, yellow_distances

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
    searches = yellow_distances(local, positions)
    targets = sorted(set().union(*searches))
    plan: list[Plan] = [(None, None)] * len(positions)
    if not targets:
        return plan
    column = {t: k for k, t in enumerate(targets)}
    value = _initial_values(searches, previous, column)
    cells = np.array(targets)
    utility = np.ones(len(targets))
    claimed = np.zeros(len(targets), dtype=bool)
    for _ in positions:
        score = utility[None, :] + value
        open_for = np.where((~claimed) & np.isfinite(value), score, -np.inf)
        has_open = np.isfinite(open_for).any(axis=1, keepdims=True)
        score = np.where(has_open, open_for, score)  # share only when nothing is left open
        if not np.isfinite(score).any():
            break
        robot, k = np.unravel_index(int(np.argmax(score)), score.shape)
        target = targets[k]
        plan[robot] = (HEADINGS[searches[robot][target][1]], target)
        value[robot] = -np.inf
        claimed[k] = True
        near = np.abs(cells - cells[k]).sum(axis=1)
        utility -= np.clip(1 - near / (DISCOUNT_RADIUS + 1), 0, None)
    return plan


def _initial_values(searches, previous, column) -> np.ndarray:
    """-cost of each robot reaching each field (-inf: unreachable), plus the hysteresis bonus."""
    value = np.full((len(searches), len(column)), -np.inf)
    for robot, found in enumerate(searches):
        for target, (d, _) in found.items():
            value[robot, column[target]] = -COST_PER_STEP * d
        k = column.get(previous[robot]) if previous[robot] is not None else None
        if k is not None and np.isfinite(value[robot, k]):
            value[robot, k] += HYSTERESIS
    return value
