"""Issue 5 study: alternative group planners measured against the shipped one.

Not part of the engine. Each variant replaces only ``Simulation._plan`` (in a
subclass), so matching, merging, the guard and the end rule are the engine's.
It prints mean steps over 30 seeds per map; see docs/RESULTS.md ("Planner study").

    python tools/planner_study.py                      # shipped maps map1-map5
    python tools/planner_study.py --generated          # five generated maps (seeds 201-205)
    python tools/planner_study.py --variants shipped nearest --cases oracle:5 coordinated:2
"""

from __future__ import annotations

import argparse
import sys
from multiprocessing import Pool
from pathlib import Path
from statistics import mean

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cslam_game import SimConfig, Simulation  # noqa: E402
from cslam_game.core.coordination import assign_targets  # noqa: E402
from cslam_game.core.directions import DIRECTIONS  # noqa: E402
from cslam_game.core.local_map import UNKNOWN, YELLOW  # noqa: E402
from cslam_game.core.mapfile import generate_map  # noqa: E402
from cslam_game.core.planning import (  # noqa: E402
    HEADINGS,
    PREFERENCE,
    nearest_yellow,
    plan_thesis_target,
    search_yellow,
)

FAR = 10**6


def yellow_fields(local) -> list[tuple[int, int]]:
    rows, cols = np.nonzero(local.grid == YELLOW)
    return sorted((int(r) - local.origin[0], int(c) - local.origin[1]) for r, c in zip(rows, cols))


def distances(local, positions, with_fields: bool):
    """Robot->field lengths and first moves (and field->field lengths) from one search."""
    fields = yellow_fields(local)
    found = search_yellow(local, list(positions) + (fields if with_fields else []))
    col = {t: k for k, t in enumerate(fields)}
    dist = np.full((len(found), len(fields)), FAR, dtype=float)
    move = np.full((len(found), len(fields)), -1, dtype=int)
    for i, per in enumerate(found):
        for t, (d, m) in per.items():
            dist[i, col[t]], move[i, col[t]] = d, m
    n = len(positions)
    between = dist[n:] if with_fields else None
    if between is not None:
        np.fill_diagonal(between, 0)
    return fields, dist[:n], move[:n], between


def nearest(local, positions, previous, headings):
    """Greedy nearest distinct field (ties: the thesis's left-straight-right-back order)."""
    fields, dist, move, _ = distances(local, positions, False)
    plan = [(None, None)] * len(positions)
    if not fields:
        return plan
    rank = np.array(
        [
            [PREFERENCE[h].index(HEADINGS[m]) if m >= 0 else 0 for m in row]
            for h, row in zip(headings, move)
        ]
    )
    cost = np.where(dist >= FAR, np.inf, dist + 0.001 * rank)
    robots, open_ = np.ones(len(positions), bool), np.ones(len(fields), bool)
    for _ in positions:
        sub = open_costs(robots, open_, cost)
        if sub is None:
            break
        i, k = np.unravel_index(int(np.argmin(sub)), sub.shape)
        plan[i] = (HEADINGS[move[i, k]], fields[k])
        robots[i], open_[k] = False, False
    return plan


def shipped_values(dist, fields, previous):
    """The shipped rule's -cost per robot and field (0.05 a step), +0.1 for the previous target."""
    value = np.where(dist >= FAR, -np.inf, -0.05 * dist)
    for i, prev in enumerate(previous):
        if prev in fields and np.isfinite(value[i, fields.index(prev)]):
            value[i, fields.index(prev)] += 0.1
    return value


def open_costs(robots, open_, cost):
    """Costs of free robots to unclaimed fields; to any field when none is unclaimed;
    None when no free robot reaches a field."""
    sub = np.where(robots[:, None] & open_[None, :], cost, np.inf)
    if not np.isfinite(sub).any():
        sub = np.where(robots[:, None], cost, np.inf)
    return sub if np.isfinite(sub).any() else None


def regret(local, positions, previous, headings):
    """Assign first the field whose second-best robot is farthest behind its best one."""
    fields, dist, move, _ = distances(local, positions, False)
    plan = [(None, None)] * len(positions)
    robots, open_ = np.ones(len(positions), bool), np.ones(len(fields), bool)
    for _ in positions:
        sub = open_costs(robots, open_, dist)
        if sub is None:
            break
        order = np.sort(sub, axis=0)
        best = order[0]
        second = order[1] if len(order) > 1 else np.full_like(best, np.inf)
        second = np.where(np.isfinite(second), second, FAR)  # one robot left: nearest wins
        gap = np.where(np.isfinite(best), second - best, -np.inf)
        k = int(np.argmax(gap))
        i = int(np.argmin(sub[:, k]))
        plan[i] = (HEADINGS[move[i, k]], fields[k])
        robots[i], open_[k] = False, False
    return plan


def makespan(local, positions, previous, headings):
    """Min-makespan tours over the known fields by cheapest insertion; go to each tour's head."""
    fields, dist, move, between = distances(local, positions, True)
    plan = [(None, None)] * len(positions)
    if not fields:
        return plan
    tours: list[list[int]] = [[] for _ in positions]
    length = np.zeros(len(positions))
    left = np.ones(len(fields), bool)
    for _ in fields:
        best = None
        for i, tour in enumerate(tours):
            others = np.max(np.delete(length, i)) if len(tours) > 1 else 0.0
            for gap, delta in _insertions(tour, dist[i], between):
                added = np.where(left, delta, np.inf)
                key = np.maximum(length[i] + added, others) * 1000 + added
                k = int(np.argmin(key))
                if best is None or key[k] < best[0]:
                    best = (key[k], i, gap, k, added[k])
        _, i, gap, k, added = best
        tours[i].insert(gap, k)
        length[i] += added
        left[k] = False
    for i, tour in enumerate(tours):
        k = tour[0] if tour else int(np.argmin(dist[i]))
        plan[i] = (HEADINGS[move[i, k]], fields[k])
    return plan


def _insertions(tour, from_robot, between):
    """(gap, added length per field) for inserting a field at each gap of an open tour."""
    if not tour:
        return [(0, from_robot)]
    out = [(0, from_robot + between[:, tour[0]] - from_robot[tour[0]])]
    for g in range(1, len(tour)):
        a, b = tour[g - 1], tour[g]
        out.append((g, between[a] + between[:, b] - between[a, b]))
    out.append((len(tour), between[tour[-1]]))
    return out


def path_discount(local, positions, previous, headings, spare_idle=False):
    """The shipped utility rule with path lengths (not Manhattan) for the discount radius."""
    fields, dist, move, between = distances(local, positions, True)
    plan = [(None, None)] * len(positions)
    if not fields:
        return plan
    value = shipped_values(dist, fields, previous)
    utility, claimed = np.ones(len(fields)), np.zeros(len(fields), bool)
    for _ in positions:
        score = utility[None, :] + value
        open_for = np.where(~claimed & np.isfinite(value), score, -np.inf)
        if not spare_idle:
            has_open = np.isfinite(open_for).any(axis=1, keepdims=True)
            open_for = np.where(has_open, open_for, score)
        if not np.isfinite(open_for).any():
            break
        i, k = np.unravel_index(int(np.argmax(open_for)), open_for.shape)
        plan[i] = (HEADINGS[move[i, k]], fields[k])
        value[i], claimed[k] = -np.inf, True
        utility -= np.clip(1 - between[k] / 4, 0, None)
    return plan


def spare_idle(local, positions, previous, headings):
    """Diagnostic: robots left without an unclaimed field stay where they are."""
    return path_discount(local, positions, previous, headings, spare_idle=True)


def unknown_behind(local, fields, radius):
    """Per yellow field: the set of unknown cells reachable from it through unknown cells
    in at most ``radius`` moves (cells outside the known extent count as unknown)."""
    grid = local.grid
    h, w = grid.shape
    oy, ox = local.origin
    out = []
    for fr, fc in fields:
        start = (fr + oy, fc + ox)
        seen, frontier = {start}, [start]
        cells = set()
        for _ in range(radius):
            nxt = []
            for r, c in frontier:
                for dr, dc in DIRECTIONS:
                    cell = (r + dr, c + dc)
                    if cell in seen:
                        continue
                    seen.add(cell)
                    rr, cc = cell
                    inside = 0 <= rr < h and 0 <= cc < w
                    if not inside or grid[rr, cc] == UNKNOWN:
                        cells.add(cell)
                        nxt.append(cell)
            frontier = nxt
        out.append(cells)
    return out


def _membership(sets):
    """Sets of cells -> boolean matrix (fields x distinct cells)."""
    index = {}
    for cells in sets:
        for cell in cells:
            index.setdefault(cell, len(index))
    member = np.zeros((len(sets), max(len(index), 1)), bool)
    for k, cells in enumerate(sets):
        member[k, [index[c] for c in cells]] = True
    return member


def gain_utility(local, positions, previous, headings, radius=4, weight=0.025, idle=False):
    """Shipped utility rule plus ``weight`` per unknown cell behind a field (within ``radius``);
    cells behind an assigned target stop counting for the others (Simmons et al. 2000).
    ``idle``: a robot left without an unclaimed field heads for the biggest region instead."""
    fields, dist, move, _ = distances(local, positions, False)
    plan = [(None, None)] * len(positions)
    if not fields:
        return plan
    member = _membership(unknown_behind(local, fields, radius))
    size = member.sum(axis=1)
    covered = np.zeros(member.shape[1], bool)
    cells = np.array(fields)
    value = shipped_values(dist, fields, previous)
    base, claimed = np.ones(len(fields)), np.zeros(len(fields), bool)
    for _ in positions:
        utility = base + weight * (member & ~covered).sum(axis=1)
        score = utility[None, :] + value
        open_for = np.where(~claimed & np.isfinite(value), score, -np.inf)
        has_open = np.isfinite(open_for).any(axis=1, keepdims=True)
        if idle:  # nothing open: the biggest region's field, nearest first
            share = np.where(np.isfinite(value), size[None, :] + 0.001 * value, -np.inf)
            share = share - 1e6  # after every open assignment
        else:
            share = score
        score = np.where(has_open, open_for, share)
        if not np.isfinite(score).any():
            break
        i, k = np.unravel_index(int(np.argmax(score)), score.shape)
        plan[i] = (HEADINGS[move[i, k]], fields[k])
        value[i], claimed[k] = -np.inf, True
        covered |= member[k]
        base -= np.clip(1 - np.abs(cells - cells[k]).sum(axis=1) / 4, 0, None)
    return plan


def gain_idle(local, positions, previous, headings):
    return gain_utility(local, positions, previous, headings, idle=True)


def region_makespan(local, positions, previous, headings, radius=4, free_share=0.5):
    """Regions = yellow fields whose unknown cells (within ``radius``) overlap; a region's work
    = its yellow fields + ``free_share`` x its unknown cells. Robots are given to regions one at
    a time: unstaffed regions biggest first, each to its nearest free robot (2 steps of
    hysteresis for the region of its previous target); once all are staffed, to the region with
    the latest finish (distance + work / robots). Inside a region, the shipped rule."""
    fields, dist, move, _ = distances(local, positions, False)
    plan = [(None, None)] * len(positions)
    if not fields:
        return plan
    member = _membership(unknown_behind(local, fields, radius))
    parent = list(range(len(fields)))

    def root(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    cells = np.array(fields)
    touch = (member.astype(int) @ member.T.astype(int)) > 0
    touch |= np.abs(cells[:, None, :] - cells[None, :, :]).sum(axis=2) <= 1
    for a, b in zip(*np.nonzero(np.triu(touch, 1))):
        parent[root(a)] = root(b)
    label = np.array([root(k) for k in range(len(fields))])
    regions = sorted(set(label.tolist()))
    of = [np.flatnonzero(label == r) for r in regions]
    work = np.array([len(ks) + free_share * member[ks].any(axis=0).sum() for ks in of])
    near = np.array([dist[:, ks].min(axis=1) for ks in of]).T  # robots x regions
    prev_region = [
        int(np.flatnonzero([fields.index(p) in ks for ks in of])[0]) if p in fields else -1
        for p in previous
    ]
    cost = near.astype(float)
    for i, g in enumerate(prev_region):
        if g >= 0:
            cost[i, g] -= 2  # hysteresis: ~the shipped 0.1 utility = 2 steps
    cost[near >= FAR] = np.inf
    crew: list[list[int]] = [[] for _ in regions]
    free = set(range(len(positions)))

    def finish(g, team):
        return min(cost[i, g] for i in team) + work[g] / len(team) if team else np.inf

    while free:
        order = sorted(
            range(len(regions)),
            key=lambda g: (-finish(g, crew[g]), -work[g]),
        )
        placed = False
        for g in order:
            options = [i for i in free if np.isfinite(cost[i, g])]
            if options:
                i = min(options, key=lambda i: (finish(g, crew[g] + [i]), cost[i, g], i))
                crew[g].append(i)
                free.discard(i)
                placed = True
                break
        if not placed:
            break
    value = shipped_values(dist, fields, previous)
    for g, team in enumerate(crew):
        ks = of[g]
        utility, claimed = np.ones(len(ks)), np.zeros(len(ks), bool)
        sub = value[np.ix_(team, ks)] if team else None
        for _ in team:
            score = utility[None, :] + sub
            open_for = np.where(~claimed & np.isfinite(sub), score, -np.inf)
            has_open = np.isfinite(open_for).any(axis=1, keepdims=True)
            score = np.where(has_open, open_for, score)
            if not np.isfinite(score).any():
                break
            j, k = np.unravel_index(int(np.argmax(score)), score.shape)
            i = team[j]
            plan[i] = (HEADINGS[move[i, ks[k]]], fields[ks[k]])
            sub[j], claimed[k] = -np.inf, True
            utility -= np.clip(1 - np.abs(cells[ks] - cells[ks[k]]).sum(axis=1) / 4, 0, None)
    return plan


def shipped(local, positions, previous, headings):
    return assign_targets(local, positions, previous)


def pocket_single(local, pos, heading):
    """Lone robot: of the neighbouring yellow fields, the one with fewest unknown neighbours."""
    options = []
    for rank, d in enumerate(PREFERENCE[heading]):
        cell = (pos[0] + DIRECTIONS[d][0], pos[1] + DIRECTIONS[d][1])
        if local.get(*cell) == YELLOW:
            unknown = sum(local.get(cell[0] + r, cell[1] + c) == UNKNOWN for r, c in DIRECTIONS)
            options.append((unknown, rank, d, cell))
    if options:
        return min(options)[2:]
    return nearest_yellow(local, pos)


GROUP = {
    "shipped": shipped,
    "nearest": nearest,
    "regret": regret,
    "makespan": makespan,
    "path-discount": path_discount,
    "spare-idle": spare_idle,
    "single-pocket": shipped,
    "gain-r4-w025": gain_utility,
    "gain-r4-w05": lambda *a: gain_utility(*a, weight=0.05),
    "gain-r6-w025": lambda *a: gain_utility(*a, radius=6),
    "gain-idle": gain_idle,
    "region-makespan": region_makespan,
    "idle-to-region": lambda *a: gain_utility(*a, weight=0.0, idle=True),
}


def thesis_single(local, pos, heading):
    """The thesis rule's (move, target), without the route the engine keeps."""
    planned = plan_thesis_target(local, pos, heading)
    return None if planned is None else planned[:2]


class Study(Simulation):
    variant = "shipped"

    def _plan(self):
        moves = [None] * len(self.robots)
        for group in self.groups:
            members = [self.robots[i] for i in group.members]
            if self.config.strategy == "thesis":
                plans = [thesis_single(group.map, r.frame_pos, r.heading) for r in members]
            elif len(members) == 1:
                single = pocket_single if self.variant == "single-pocket" else thesis_single
                plans = [single(group.map, r.frame_pos, r.heading) for r in members]
            else:
                plans = GROUP[self.variant](
                    group.map,
                    [r.frame_pos for r in members],
                    [r.target for r in members],
                    [r.heading for r in members],
                )
            for robot, plan in zip(members, plans):
                moves[robot.index], robot.target = plan if plan is not None else (None, None)
        return moves


def study_config(world, strategy: str, robots: int, seed: int) -> SimConfig:
    """The studies' setting: WS 5, AP 80, the guard with ``coordinated``."""
    return SimConfig(
        map=world,
        robots=robots,
        ws=5,
        ap=80,
        strategy=strategy,
        merge_guard=strategy == "coordinated",
        seed=seed,
    )


def one(job):
    variant, world, strategy, robots, seed = job
    Study.variant = variant
    result = Study(study_config(world, strategy, robots, seed)).run()
    return result.steps, result.explored and result.map_accuracy == 1.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="+", default=list(GROUP), choices=list(GROUP))
    parser.add_argument(
        "--cases", nargs="+", default=["oracle:5", "oracle:2", "coordinated:5", "coordinated:2"]
    )
    parser.add_argument(
        "--generated",
        action="store_true",
        help="generate_map(15, free=90+7s mod 31, seed=s) for s in 201..205",
    )
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    if args.generated:
        worlds = [generate_map(15, free=90 + (s * 7) % 31, seed=s) for s in range(201, 206)]
    else:
        worlds = [SimConfig(map=f"map{k}").load_world() for k in range(1, 6)]
    print("| variant | " + " | ".join(args.cases) + " |")
    print("|---|" + "---:|" * len(args.cases))
    with Pool(args.jobs) as pool:
        for variant in args.variants:
            cells = []
            for case in args.cases:
                strategy, robots = case.split(":")
                jobs = [
                    (variant, w, strategy, int(robots), s) for w in worlds for s in range(args.runs)
                ]
                out = pool.map(one, jobs, chunksize=5)
                failed = sum(not ok for _, ok in out)
                cells.append(
                    f"{mean(s for s, _ in out):.1f}" + (f" ({failed} failed)" if failed else "")
                )
            print(f"| {variant} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
