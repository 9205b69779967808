"""Merge-seeking exploration study: do detours that complete near-miss windows merge sooner?

Not part of the engine. Each variant replaces only ``Simulation._plan`` (in a
subclass); matching, merging, the guard and the end rule are the engine's. The
planning reads only the robots' maps (their own and, by radio, the other
groups'), never the truth.

Idea ("active verification of near misses"): for every pair of unmerged groups
(A, B), look at window pairs that fall short of the required agreement by at
most ``slack`` cells, whose windows hold no conflict (wall against free, two
different landmarks), whose whole overlap at the implied translation holds no
conflict, and whose shortfall could be closed by visits: cells that are a
landmark in one map and yellow in the other (visiting the yellow cell writes
its landmark, which then agrees if the hypothesis is right). Those yellow cells
become "seek" cells of the group lacking them. One robot per group (the one
nearest a seek cell) takes the nearest seek cell as its target if it is within
``radius`` steps; every other robot keeps the shipped plan.

    python tools/seek_study.py                     # map1-map5
    python tools/seek_study.py --generated         # the planner study's generated maps
    python tools/seek_study.py --variants shipped seek-s3-r4 --cases coordinated:5
"""

from __future__ import annotations

import argparse
import sys
from multiprocessing import Pool
from pathlib import Path
from statistics import mean

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import planner_study  # noqa: E402

from cslam_game import SimConfig, Simulation  # noqa: E402
from cslam_game.core.directions import DIRECTIONS  # noqa: E402
from cslam_game.core.guard import overlap_evidence  # noqa: E402
from cslam_game.core.local_map import WALL, YELLOW, LocalMap  # noqa: E402
from cslam_game.core.matching import onehot  # noqa: E402
from cslam_game.core.planning import HEADINGS, search_yellow  # noqa: E402


def _windows(grid: np.ndarray, ws: int):
    """All WS x WS windows of a grid: (rows, cols, cells (n, ws²))."""
    h, w = grid.shape
    if min(h, w) < ws:
        return None
    view = sliding_window_view(grid, (ws, ws))
    n_r, n_c = view.shape[:2]
    rows, cols = np.divmod(np.arange(n_r * n_c), n_c)
    return rows, cols, view.reshape(n_r * n_c, ws * ws)


def near_misses(a: LocalMap, b: LocalMap, ws: int, need: int, slack: int):
    """Seek cells of a pair of maps: (cells in A's frame, cells in B's frame), each a dict
    frame cell -> smallest shortfall of a near-miss window pair that the cell helps close."""
    wa, wb = _windows(a.grid, ws), _windows(b.grid, ws)
    seek_a: dict[tuple[int, int], int] = {}
    seek_b: dict[tuple[int, int], int] = {}
    if wa is None or wb is None:
        return seek_a, seek_b
    ra, ca, xa = wa
    rb, cb, xb = wb
    # only windows that could reach ``need`` once their yellow cells are visited
    keep_a = np.flatnonzero(((xa >= WALL) | (xa == YELLOW)).sum(axis=1) >= need)
    keep_b = np.flatnonzero(((xb >= WALL) | (xb == YELLOW)).sum(axis=1) >= need)
    if not len(keep_a) or not len(keep_b):
        return seek_a, seek_b
    ra, ca, xa = ra[keep_a], ca[keep_a], xa[keep_a]
    rb, cb, xb = rb[keep_b], cb[keep_b], xb[keep_b]
    channels = int(max(xa.max(initial=0), xb.max(initial=0))) + 2
    agree = onehot(xa, channels) @ onehot(xb, channels).T
    f = np.float32
    lm_a, lm_b = (xa >= 0).astype(f), (xb >= 0).astype(f)
    y_a, y_b = (xa == YELLOW).astype(f), (xb == YELLOW).astype(f)
    wall_a, wall_b = (xa == WALL).astype(f), (xb == WALL).astype(f)
    closable = lm_a @ y_b.T + y_a @ lm_b.T
    walls = wall_a @ wall_b.T
    conflict = wall_a @ (lm_b + y_b).T + (lm_a + y_a) @ wall_b.T + lm_a @ lm_b.T - (agree - walls)
    short = need - agree
    near = (conflict == 0) & (short >= 1) & (short <= slack) & (closable >= short)
    i, j = np.nonzero(near)
    if not len(i):
        return seek_a, seek_b
    # the whole overlap at the implied translation must be conflict-free too
    _, clash = overlap_evidence(a.grid, b.grid)
    dr, dc = ra[i] - rb[j], ca[i] - cb[j]
    ok = clash[dr % clash.shape[0], dc % clash.shape[1]] == 0
    i, j = i[ok], j[ok]
    for ii, jj in zip(i.tolist(), j.tolist()):
        s = int(short[ii, jj])
        cells_a, cells_b = xa[ii], xb[jj]
        for u in np.flatnonzero((cells_a == YELLOW) & (cells_b >= 0)).tolist():
            r, c = divmod(u, ws)
            cell = (int(ra[ii]) + r - a.origin[0], int(ca[ii]) + c - a.origin[1])
            seek_a[cell] = min(seek_a.get(cell, slack + 1), s)
        for u in np.flatnonzero((cells_b == YELLOW) & (cells_a >= 0)).tolist():
            r, c = divmod(u, ws)
            cell = (int(rb[jj]) + r - b.origin[0], int(cb[jj]) + c - b.origin[1])
            seek_b[cell] = min(seek_b.get(cell, slack + 1), s)
    return seek_a, seek_b


class Seek(Simulation):
    """The shipped planner, with near-miss detours (``slack`` 0: the shipped planner)."""

    slack = 0
    radius = 4
    #: detour robots per group
    per_group = 1
    #: only groups of one robot detour
    singles_only = False

    def __init__(self, config, world=None):
        self.first_all = None
        self._seek_cache: dict = {}
        super().__init__(config, world)

    def step(self) -> None:
        super().step()
        if self.first_all is None and len(self.groups) == 1:
            self.first_all = self.step_count

    def _plan(self):
        moves = super()._plan()
        if self.slack <= 0 or len(self.groups) < 2:
            return moves
        seek = {g.key: {} for g in self.groups}
        for ga, gb in self.unmerged_pairs():
            if not self.radio.exchange(ga, gb):
                continue
            stamp = (ga.map.uid, ga.map.version, gb.map.uid, gb.map.version)
            got = self._seek_cache.get((ga.key, gb.key))
            if got is None or got[0] != stamp:
                got = (stamp, near_misses(ga.map, gb.map, self.config.ws, self.need, self.slack))
                self._seek_cache[(ga.key, gb.key)] = got
            for group, cells in ((ga, got[1][0]), (gb, got[1][1])):
                mine = seek[group.key]
                for cell, s in cells.items():
                    mine[cell] = min(mine.get(cell, s), s)
        for group in self.groups:
            cells = seek[group.key]
            if not cells or (self.singles_only and len(group.members) > 1):
                continue
            members = [self.robots[i] for i in group.members]
            found = search_yellow(group.map, [r.frame_pos for r in members])
            options = sorted(
                (d, cells[cell], k, cell, move)
                for k, per in enumerate(found)
                for cell, (d, move) in per.items()
                if cell in cells and d <= self.radius
            )
            used_robots, used_cells = set(), set()
            for d, s, k, cell, move in options:
                if len(used_robots) >= self.per_group:
                    break
                if k in used_robots or cell in used_cells:
                    continue
                robot = members[k]
                moves[robot.index] = HEADINGS[move]
                robot.target = cell
                robot.route = None
                used_robots.add(k)
                used_cells.add(cell)
        return moves


VARIANTS = {
    "shipped": dict(slack=0),
    "seek-s2-r4": dict(slack=2, radius=4),
    "seek-s3-r4": dict(slack=3, radius=4),
    "seek-s5-r4": dict(slack=5, radius=4),
    "seek-s3-r2": dict(slack=3, radius=2),
    "seek-s3-r8": dict(slack=3, radius=8),
    "seek-s3-r4-all": dict(slack=3, radius=4, per_group=5),
    "seek-s3-r4-single": dict(slack=3, radius=4, singles_only=True),
}


def one(job):
    variant, world, strategy, robots, seed = job
    cls = type("V", (Seek,), VARIANTS[variant])
    config = SimConfig(
        map=world,
        robots=robots,
        ws=5,
        ap=80,
        strategy=strategy,
        merge_guard=strategy == "coordinated",
        seed=seed,
    )
    sim = cls(config)
    result = sim.run()
    first = result.merges[0].step if result.merges else result.steps
    last = sim.first_all if sim.first_all is not None else result.steps
    return (
        result.steps,
        first,
        last,
        sim.first_all is not None,
        result.wrong_merges,
        result.map_accuracy,
        result.explored,
    )


def worlds_for(generated: bool):
    if generated:
        return [planner_study.generate_map(15, free=90 + (s * 7) % 31, seed=s) for s in range(201, 206)]
    return [SimConfig(map=f"map{k}").load_world() for k in range(1, 6)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--cases", nargs="+", default=["coordinated:5", "coordinated:2"])
    parser.add_argument("--generated", action="store_true")
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    worlds = worlds_for(args.generated)
    print("| variant | case | steps | first merge | all merged (runs) | wrong merges | acc<1 | not explored |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    with Pool(args.jobs) as pool:
        for variant in args.variants:
            for case in args.cases:
                strategy, robots = case.split(":")
                jobs = [
                    (variant, w, strategy, int(robots), s) for w in worlds for s in range(args.runs)
                ]
                out = pool.map(one, jobs, chunksize=5)
                steps, first, last, allm, wrong, acc, explored = zip(*out)
                print(
                    f"| {variant} | {case} | {mean(steps):.2f} | {mean(first):.1f} | "
                    f"{mean(last):.1f} ({sum(allm)}) | {sum(wrong)} | "
                    f"{sum(a < 1.0 for a in acc)} | {sum(not e for e in explored)} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
