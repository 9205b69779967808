"""What only the simulator knows (SPEC "End of a run"): the start cells it draws, how
right a map is against the truth, and the run's result with its truth labels.

No robot decision reads anything here; the step loop (``simulation.py``) calls it
at the start and at the end.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..config import SimConfig
from .landmarks import true_landmarks
from .local_map import UNKNOWN, WALL, YELLOW, LocalMap
from .result import RunResult
from .rotation import turned_map
from .world import WorldMap

if TYPE_CHECKING:
    from .groups import Group
    from .simulation import Simulation


def choose_starts(world: WorldMap, config: SimConfig, rng: np.random.Generator):
    """Given starts, else the map's markers for their robots and random distinct free cells."""
    if config.starts is not None:
        return list(config.starts)
    fixed = {i: world.markers[i + 1] for i in range(config.robots) if i + 1 in world.markers}
    taken = set(fixed.values())
    pool = [cell for cell in world.free_list() if cell not in taken]
    drawn = rng.choice(len(pool), size=config.robots - len(fixed), replace=False)
    drawn_cells = iter(pool[k] for k in drawn.tolist())
    return [fixed[i] if i in fixed else next(drawn_cells) for i in range(config.robots)]


def map_accuracy(
    local: LocalMap, anchor: tuple[int, int], world: WorldMap, table_name: str
) -> float:
    """SPEC's ``map_accuracy``: wall on wall, yellow on free, the true landmark on a landmark."""
    rows, cols = np.nonzero(local.grid != UNKNOWN)
    if rows.size == 0:
        return 1.0
    codes = local.grid[rows, cols]
    true_r = rows - local.origin[0] + anchor[0]
    true_c = cols - local.origin[1] + anchor[1]
    h, w = world.shape
    inside = (true_r >= 0) & (true_r < h) & (true_c >= 0) & (true_c < w)
    truth = np.full(codes.shape, WALL, dtype=np.int8)
    values = true_landmarks(world.free, table_name)
    truth[inside] = values[true_r[inside], true_c[inside]]
    ok = np.where(
        codes == WALL,
        truth == WALL,
        np.where(codes == YELLOW, truth != WALL, codes == truth),
    )
    return float(ok.mean())


def group_accuracy(sim: Simulation, group: Group) -> float:
    """A group's map placed on the truth by its key robot's start, turned to true north."""
    key = sim.robots[group.key]
    local = turned_map(group.map, sim.config.landmarks, key.turn)
    return map_accuracy(local, key.start, sim.world, sim.config.landmarks)


def all_merged_step(sim: Simulation) -> int | None:
    """The step of the merge that left one group for good (0: one group from the start)."""
    if len(sim.groups) != 1:
        return None
    undone = {index for index, _ in sim.undone}
    kept = [m.step for i, m in enumerate(sim.merges) if i not in undone]
    return max(kept, default=0)


def run_result(sim: Simulation) -> RunResult:
    n, free = len(sim.robots), sim.world.free_cells
    return RunResult(
        steps=sim.step_count,
        explored=sim.explored,
        all_merged=len(sim.groups) == 1,
        robots=n,
        ws=sim.config.ws,
        ap=sim.config.ap,
        seed=sim.config.seed,
        map=sim.world.name,
        free_cells=free,
        lower_bound=math.ceil((free - n) / n),
        merges=tuple(sim.merges),
        wrong_merges=sum(not m.correct for m in sim.merges),
        inconsistencies=sim.inconsistencies,
        map_accuracy=group_accuracy(sim, sim.finishing_group()),
        elapsed_s=sim.elapsed_s,
        match_s=sim.match_s,
        starts=tuple(r.start for r in sim.robots),
        refused_merges=sim.refused_merges,
        merge_guard=sim.guard,
        guarded_out=sim.guarded_out,
        undone_merges=len(sim.undone),
        refusals=tuple(sim.refusals),
        stalled=sim.stalled,
        undone=tuple(sim.undone),
        all_merged_step=all_merged_step(sim),
        final_groups=tuple(tuple(m + 1 for m in g.members) for g in sim.groups),
    )
