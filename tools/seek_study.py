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
from cslam_game.core.guard import overlap_evidence  # noqa: E402
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap  # noqa: E402
from cslam_game.core.matching import box_sums, onehot  # noqa: E402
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


def near_misses(a: LocalMap, b: LocalMap, ws: int, need: int, slack: int, only=None):
    """Seek cells of a pair of maps: (cells in A's frame, cells in B's frame), each a dict
    frame cell -> smallest shortfall of a near-miss window pair that the cell helps close.
    ``only``: keep the window pairs of this frame offset alone (diagnostic: the truth)."""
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
    if only is not None:  # frame offset = array shift - A's origin + B's origin
        ok &= (dr - a.origin[0] + b.origin[0] == only[0]) & (
            dc - a.origin[1] + b.origin[1] == only[1]
        )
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


def window_gain(local: LocalMap, ws: int, need: int, slack: int) -> np.ndarray:
    """Per cell of the map's array: how many nearly matchable windows cover it (windows
    inside the extent with need - slack .. need - 1 informative cells)."""
    grid = local.grid
    h, w = grid.shape
    gain = np.zeros((h, w), np.int32)
    if min(h, w) < ws:
        return gain
    count = box_sums(grid >= WALL, ws)
    near = ((count >= need - slack) & (count < need)).astype(np.int32)
    # each window adds 1 to its ws x ws cells: a box sum of the padded indicator
    padded = np.zeros((h + ws - 1, w + ws - 1), np.int32)
    padded[ws - 1 : ws - 1 + near.shape[0], ws - 1 : ws - 1 + near.shape[1]] = near
    c = padded.cumsum(0).cumsum(1)
    c = np.pad(c, ((1, 0), (1, 0)))
    return c[ws:, ws:] - c[:-ws, ws:] - c[ws:, :-ws] + c[:-ws, :-ws]


def compact_single(local: LocalMap, robot, ws: int, need: int, weight: float, slack: int):
    """A lone robot's (move, target): the yellow field with the least path length minus
    ``weight`` x its window gain; ties to the thesis order (neighbours left, straight, right,
    back, then nearest). None: no yellow field reachable."""
    found = search_yellow(local, [robot.frame_pos])[0]
    if not found:
        return None
    gain = window_gain(local, ws, need, slack)
    oy, ox = local.origin
    heading = robot.heading
    rank = {d: k for k, d in enumerate(planner_study.PREFERENCE[heading])}
    best = None
    for cell, (d, move) in found.items():
        key = (d - weight * gain[cell[0] + oy, cell[1] + ox], d, rank[HEADINGS[move]], cell)
        if best is None or key < best[0]:
            best = (key, HEADINGS[move], cell)
    return best[1], best[2]


class Seek(Simulation):
    """The shipped planner, with near-miss detours (``slack`` 0: the shipped planner)."""

    slack = 0
    radius = 4
    #: detour robots per group
    per_group = 1
    #: only groups of one robot detour
    singles_only = False
    #: diagnostic only (reads the truth): keep just the near misses at the true alignment
    truth_filter = False
    #: compact exploration for lone robots: weight of a yellow field's window gain (0: off)
    compact = 0.0
    #: a window counts as nearly matchable with at least need - ``compact_slack`` informative cells
    compact_slack = 4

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
        if self.compact > 0 and len(self.groups) > 1:
            for group in self.groups:
                if len(group.members) == 1:
                    robot = self.robots[group.members[0]]
                    planned = compact_single(
                        group.map,
                        robot,
                        self.config.ws,
                        self.need,
                        self.compact,
                        self.compact_slack,
                    )
                    if planned is not None:
                        moves[robot.index], robot.target = planned
                        robot.route = None
        if self.slack <= 0 or len(self.groups) < 2:
            return moves
        seek = {g.key: {} for g in self.groups}
        for ga, gb in self.unmerged_pairs():
            if not self.radio.exchange(ga, gb):
                continue
            stamp = (ga.map.uid, ga.map.version, gb.map.uid, gb.map.version)
            got = self._seek_cache.get((ga.key, gb.key))
            if got is None or got[0] != stamp:
                truth = self.true_alignment(ga, gb)[0] if self.truth_filter else None
                found = near_misses(ga.map, gb.map, self.config.ws, self.need, self.slack, truth)
                got = (stamp, found)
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
            for _d, _s, k, cell, move in options:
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


def true_window_scores(sim: Simulation, ga, gb):
    """Diagnostic (reads the truth): at the true alignment, the best window's agreeing cells
    and its agreeing-or-closable cells (landmark in one map, yellow in the other)."""
    offset, _ = sim.true_alignment(ga, gb)
    a, b = ga.map, gb.map
    h, w = a.grid.shape
    ws = sim.config.ws
    if min(h, w) < ws:
        return 0, 0
    rows = np.arange(h)[:, None] - a.origin[0] - offset[0] + b.origin[0]
    cols = np.arange(w)[None, :] - a.origin[1] - offset[1] + b.origin[1]
    inside = (rows >= 0) & (rows < b.grid.shape[0]) & (cols >= 0) & (cols < b.grid.shape[1])
    laid = np.full((h, w), UNKNOWN, np.int8)
    laid[inside] = b.grid[(rows + 0 * cols)[inside], (cols + 0 * rows)[inside]]
    agree = (a.grid == laid) & (a.grid >= WALL)
    closable = agree | ((a.grid >= 0) & (laid == YELLOW)) | ((a.grid == YELLOW) & (laid >= 0))
    return int(box_sums(agree, ws).max()), int(box_sums(closable, ws).max())


class Truth(Seek):
    """Diagnostic only (robots read the truth): how much would earlier merges save?

    ``truth_slack``: merge two groups at their true alignment once the true alignment's best
    window is within ``truth_slack`` agreeing cells of AP (-1: once the shortfall is closable by
    visiting yellow cells = perfect near-miss verification). ``truth_at``: merge everything
    at the truth at this step. The planner is the shipped one."""

    truth_slack: int | None = None
    truth_at: int | None = None

    def _match_and_merge(self) -> None:
        merged = True
        while merged:
            merged = False
            for ga, gb in self.unmerged_pairs():
                agree, closable = true_window_scores(self, ga, gb)
                # ">": the round after T, as when the study was measured (the counter then
                # moved on after matching)
                at_step = self.truth_at is not None and self.step_count > self.truth_at
                if self.truth_slack is None:
                    ready = at_step
                elif self.truth_slack < 0:
                    ready = closable >= self.need
                else:
                    ready = agree >= self.need - self.truth_slack
                if ready or at_step:
                    offset, _ = self.true_alignment(ga, gb)
                    if self.merge_groups(ga, gb, offset, agree):
                        merged = True
                        break
        super()._match_and_merge()


VARIANTS = {
    "shipped": dict(slack=0),
    "seek-s2-r4": dict(slack=2, radius=4),
    "seek-s3-r4": dict(slack=3, radius=4),
    "seek-s5-r4": dict(slack=5, radius=4),
    "seek-s3-r2": dict(slack=3, radius=2),
    "seek-s3-r3": dict(slack=3, radius=3),
    "seek-s5-r2": dict(slack=5, radius=2),
    "seek-s1-r2": dict(slack=1, radius=2),
    "seek-s3-r8": dict(slack=3, radius=8),
    "seek-s3-r4-all": dict(slack=3, radius=4, per_group=5),
    "seek-s3-r4-single": dict(slack=3, radius=4, singles_only=True),
    "compact-w05": dict(compact=0.5),
    "compact-w1": dict(compact=1.0),
    "compact-w2": dict(compact=2.0),
    "compact-w1-k2": dict(compact=1.0, compact_slack=2),
    "compact-w1+seek-s3-r4": dict(compact=1.0, slack=3, radius=4),
    # diagnostics: read the truth, not strategies
    "truth-seek-s5-r8": dict(slack=5, radius=8, truth_filter=True),
    "truth-closable": dict(base=Truth, truth_slack=-1),
    "truth-slack2": dict(base=Truth, truth_slack=2),
    "truth-slack5": dict(base=Truth, truth_slack=5),
    "truth-all-at-10": dict(base=Truth, truth_at=10),
    "truth-all-at-17": dict(base=Truth, truth_at=17),
    "truth-all-at-30": dict(base=Truth, truth_at=30),
}


def one(job):
    variant, world, strategy, robots, seed = job
    params = dict(VARIANTS[variant])
    cls = type("V", (params.pop("base", Seek),), params)
    sim = cls(planner_study.study_config(world, strategy, robots, seed))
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
        return [
            planner_study.generate_map(15, free=90 + (s * 7) % 31, seed=s) for s in range(201, 206)
        ]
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
    head = "variant | case | steps | first merge | all merged (runs) | wrong merges | acc<1"
    print(f"| {head} | not explored |")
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
