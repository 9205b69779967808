"""The step loop (thesis §4.2, SPEC "One step" and "End of a run").

Every step: all robots plan on their maps as they stand, move together in the
true world, sense and build their maps, communicate, then matching and merging
repeat over the unmerged groups until a full pass merges nothing. The run ends
when some map holds no yellow field, or at the safety cap.

The simulator knows the truth only to move robots, to feed their sensors and to
audit the result (merge labels, map accuracy); no robot decision reads it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..config import SimConfig
from . import kernels
from .audit import choose_starts, run_result
from .comm import Radio
from .coordination import assign_targets
from .directions import DIRECTIONS, Heading
from .groups import Group, compose, member_frames, members_of
from .guard_proposal import GuardProposer
from .landmarks import table
from .local_map import LocalMap
from .matching import Match, Windows, required_agree
from .merging import frame_offset, merge
from .overlap import conflict_cells, overlap_conflicts
from .planning import Route, plan_thesis_target
from .result import MAX_REFUSAL_CELLS, MergeRecord, RefusalRecord, RunResult
from .rotation import TurnCache, start_turns, turn_pos
from .sensing import sense
from .turn_matching import TurnMatch, TurnMatcher
from .window_table import WindowTable
from .world import WorldMap


@dataclass
class Robot:
    """A robot's true state (for the simulator) and its pose in its group's frame."""

    index: int  #: 0-based; robots are numbered index + 1 for people
    start: tuple[int, int]
    pos: tuple[int, int]
    frame_pos: tuple[int, int] = (0, 0)
    heading: Heading = Heading.N
    trail: list[tuple[int, int]] = field(default_factory=list)
    #: the yellow field it heads for, in its group's frame (None: nothing to explore)
    target: tuple[int, int] | None = None
    #: the thesis planner's last search path, reused while no change to the map can alter it
    route: Route | None = None
    #: with the merge guard: the robot's own observations, in its own frame, and its pose there
    own: LocalMap | None = None
    own_pos: tuple[int, int] = (0, 0)
    #: simulator's truth only: the true direction of the frame's north, in quarter turns
    #: clockwise (0 with the thesis's north headings); ``heading`` is in the group's frame
    turn: int = 0
    #: simulator's truth only: the true direction of the robot's own frame's north (its
    #: start heading); ``own`` is kept in that frame
    own_turn: int = 0

    @property
    def true_heading(self) -> Heading:
        return Heading((self.heading + self.turn) % 4)


class Simulation:
    """A steppable run. The game steps it; ``simulate`` runs it to the end."""

    def __init__(self, config: SimConfig, world: WorldMap | None = None):
        self.config = config
        self.world = config.load_world() if world is None else config.check_world(world)
        self.values = table(config.landmarks)
        self.need = required_agree(config.ap, config.ws)
        free = self.world.free_cells
        self.max_steps = config.max_steps if config.max_steps is not None else 50 * free + 100
        self.rng = np.random.default_rng(config.seed)
        starts = choose_starts(self.world, config, self.rng)
        self.robots = [Robot(i, s, s, trail=[s]) for i, s in enumerate(starts)]
        self._progress = True  #: a robot reached a new true cell this step (step 0: all did)
        if config.strategy == "oracle":  # relative poses known: one shared map from step 0
            self.groups = [Group([r.index for r in self.robots], LocalMap.initial())]
            for robot in self.robots:
                robot.frame_pos = (robot.start[0] - starts[0][0], robot.start[1] - starts[0][1])
        else:
            self.groups = [Group([r.index], LocalMap.initial()) for r in self.robots]
        self.guard = config.merge_guard and config.strategy != "oracle"
        if self.guard:
            for robot, group in zip(self.robots, self.groups):
                robot.own, group.tree = LocalMap.initial(), robot.index
        self.guarded_out = 0
        #: (merge index, step) of every merge undone after its inconsistency showed
        self.undone: list[tuple[int, int]] = []
        self.step_count = 0
        self.finished = False
        self.explored = False
        self.merges: list[MergeRecord] = []
        self.refused_merges = 0
        #: one record per distinct refused alignment (groups' members, turn, offset), in the
        #: step it was first refused; the game logs the new ones by comparing lengths
        self.refusals: list[RefusalRecord] = []
        self._refusal_keys: set[tuple] = set()
        #: the run ended as stalled (see ``_check_end``)
        self.stalled = False
        #: stall rule: true cells any robot has stood on, each live map's best knowledge so far
        #: (uid -> (version, known + landmark cells)), and steps since either last grew
        self._visited = np.zeros(self.world.shape, dtype=bool)
        self._knowledge: dict[int, tuple[int, int]] = {}
        self.quiet_steps = 0
        self.stall_after = free
        self.inconsistencies = 0
        self.match_s = 0.0
        self.elapsed_s = 0.0
        self._match_cache: dict[tuple[int, int], tuple[tuple, Match | None]] = {}
        self._window_cache: dict[int, tuple[int, Windows]] = {}
        #: per map uid, its windows kept in place across versions (``window_table``)
        self._window_tables: dict[int, WindowTable] = {}
        self._pair_matchers: dict[tuple[int, int], TurnMatcher] = {}
        self._setup_headings_and_radio()
        searches = () if config.strategy == "thesis" else ("bfs_to_yellow",)
        guarded = ("clean_overlaps",) if config.merge_guard else ()
        kernels.expect_run(
            free, len(self.robots),
            ("pairs_reaching", "packed", "clean_overlap", *searches, *guarded),
        )  # fmt: skip
        t0 = time.perf_counter()
        for robot in self.robots:
            self._sense(robot)
        self._communicate()
        self._match_and_merge()
        self._check_end()
        self.elapsed_s += time.perf_counter() - t0

    # -- the step ---------------------------------------------------------------

    def step(self) -> None:
        """One move round for every robot, then map building, matching and merging."""
        if self.finished:
            return
        t0 = time.perf_counter()
        moves = self._plan()
        for robot, move in zip(self.robots, moves):
            self._move(robot, move)
        self.step_count += 1  # what follows (sensing, undoing, merging) belongs to this step
        for robot in self.robots:
            self._sense(robot)
        self._communicate()
        self._match_and_merge()
        self._check_end()
        self.elapsed_s += time.perf_counter() - t0

    def run(self) -> RunResult:
        while not self.finished:
            self.step()
        return self.result()

    def group_of(self, robot: int) -> Group:
        for group in self.groups:
            if robot in group.members:
                return group
        raise KeyError(robot)

    def _plan(self) -> list[Heading | None]:
        """Every robot's move, planned on the maps as they stand at the start of the step."""
        moves: list[Heading | None] = [None] * len(self.robots)
        for group in self.groups:
            members = [self.robots[i] for i in group.members]
            if self.config.strategy == "thesis" or len(members) == 1:
                for robot in members:
                    moves[robot.index] = self._plan_thesis(group.map, robot)
                continue
            positions = [r.frame_pos for r in members]
            plans = assign_targets(group.map, positions, [r.target for r in members])
            for robot, plan in zip(members, plans):
                moves[robot.index], robot.target = plan
        return moves

    def _plan_thesis(self, local: LocalMap, robot: Robot) -> Heading | None:
        planned = plan_thesis_target(local, robot.frame_pos, robot.heading, robot.route)
        if planned is None:
            robot.target = robot.route = None
            return None
        move, robot.target, robot.route = planned
        return move

    def _move(self, robot: Robot, move: Heading | None) -> None:
        """Move in the true world; a move into a true wall fails (sensing records the wall)."""
        if move is None:
            return
        dr, dc = DIRECTIONS[move]  # in the frame; the world turns it by the robot's true turn
        tr, tc = DIRECTIONS[(move + robot.turn) % 4]
        target = (robot.pos[0] + tr, robot.pos[1] + tc)
        if not self.world.is_free(*target):
            return
        robot.pos = target
        if not self._visited[target]:
            self._visited[target] = self._progress = True
        robot.frame_pos = (robot.frame_pos[0] + dr, robot.frame_pos[1] + dc)
        if robot.own is not None:  # the same move in the robot's own frame
            or_, oc = DIRECTIONS[(move + robot.turn - robot.own_turn) % 4]
            robot.own_pos = (robot.own_pos[0] + or_, robot.own_pos[1] + oc)
        robot.heading = move
        robot.trail.append(target)

    def _sense(self, robot: Robot) -> None:
        group = self.group_of(robot.index)
        if robot.own is not None:
            sense(self.world, robot.pos, robot.own, robot.own_pos, self.values, robot.own_turn)
        found = sense(self.world, robot.pos, group.map, robot.frame_pos, self.values, robot.turn)
        self.inconsistencies += found
        if found and group.tree is not None:
            self._repair(group)

    def _repair(self, group: Group) -> None:
        """Undo the merges that the robots' own observations now contradict."""
        own, table_name = [robot.own for robot in self.robots], self.config.landmarks
        rebuilt, tree, split, undone = compose(group.tree, own, table_name)
        self.undone += [(index, self.step_count) for index in undone]
        self.groups.remove(group)
        self._turn_cache.forget(group.map.uid)
        parts = [Group(members_of(tree), rebuilt, tree)]
        for piece in split:
            local, piece_tree, _, _ = compose(piece, own, table_name)
            parts.append(Group(members_of(piece_tree), local, piece_tree))
        for part in parts:  # every robot re-localized from its own frame: pose, heading, turn
            for index, (turn, (dr, dc)) in member_frames(part.tree).items():
                robot = self.robots[index]
                own_heading = (robot.heading + robot.turn - robot.own_turn) % 4
                r, c = turn_pos(robot.own_pos, turn)
                robot.frame_pos = (r + dr, c + dc)
                robot.heading = Heading((own_heading + turn) % 4)
                robot.turn = (robot.own_turn - turn) % 4
                robot.target = None
        self.groups = sorted(self.groups + parts, key=lambda g: g.key)

    def _communicate(self) -> None:
        """Who can exchange maps this step (``core/comm.py``); unlimited by default (thesis)."""
        self.radio.new_step(self)

    def _setup_headings_and_radio(self) -> None:
        """Start headings (turned frames), the radio and turned-map caches."""
        turns = start_turns(self.config.headings, self.config.seed, len(self.robots))
        for robot, turn in zip(self.robots, turns):
            robot.turn = robot.own_turn = turn
        for group in self.groups:  # one shared map from the start (oracle): the key's frame
            key = self.robots[group.key]
            for robot in (self.robots[i] for i in group.members):
                robot.heading = Heading((robot.turn - key.turn) % 4)
                robot.frame_pos = turn_pos(robot.frame_pos, -key.turn)
                robot.turn = key.turn
        self.turns = (0, 1, 2, 3) if self.config.headings == "random" else (0,)
        self.radio = Radio(self)
        self._turn_cache = TurnCache(self.config.landmarks)
        #: alignments (map uids, turn, offset) whose merge conflicted, with the inconsistency
        #: count then: maps only gain knowledge (unknown -> known, yellow -> landmark) unless
        #: sensing overwrites a cell, so a conflict stays until the count changes
        self._refused: dict[tuple, int] = {}
        #: the merge guard's proposals and their caches (None without the guard)
        self.proposer = GuardProposer(self) if self.guard else None

    # -- matching and merging ----------------------------------------------------

    def _match_and_merge(self) -> None:
        merged = True
        while merged:
            merged = False
            if self.proposer is not None:
                self.proposer.new_pass()  # sensing or a merge changed the live maps
            for ga, gb in self.unmerged_pairs():
                match = self._match(ga, gb)
                if match is not None and self._try_merge(ga, gb, match):
                    merged = True
                    break
        self._forget_old_pairs()

    def _forget_old_pairs(self) -> None:
        """Drop the matchers and cached matches of groups that merged or split away (a
        matcher may hold a long list of window pairs)."""
        live = {g.key for g in self.groups}
        if len(self._pair_matchers) > len(live) * (len(live) - 1) // 2:
            for cache in (self._pair_matchers, self._match_cache):
                for key in [k for k in cache if not (k[0] in live and k[1] in live)]:
                    del cache[key]
        maps = {g.map.uid for g in self.groups}  # maps replaced by an undo (merge guard)
        if len(self._window_cache) > len(maps):
            for uid in [u for u in self._window_cache if u not in maps]:
                del self._window_cache[uid]
                self._window_tables.pop(uid, None)
            self._turn_cache.keep_only(maps)
        if self.proposer is not None:
            self.proposer.forget(live, maps)

    def _proposal(
        self, ga: Group, gb: Group, match: Match, b_map: LocalMap | None = None, turn: int = 0
    ):
        """(frame offset, agreeing cells, window A, window B) to merge at, or None.

        ``b_map``: B's map turned ``turn`` times as the match found it (issue 6); B's map
        by default.
        """
        b_map = gb.map if b_map is None else b_map
        if not self.guard:
            offset = frame_offset(ga.map, b_map, match.shift)
            return (
                offset,
                match.agree,
                _frame_of(ga.map, match.a_window),
                _frame_of(b_map, match.b_window),
            )
        return self.proposer.propose(ga, gb, b_map, turn)

    def unmerged_pairs(self) -> list[tuple[Group, Group]]:
        gs = self.groups
        return [(gs[i], gs[j]) for i in range(len(gs)) for j in range(i + 1, len(gs))]

    def _match(self, ga: Group, gb: Group) -> Match | None:
        """The best window pair if it reaches AP, cached while neither map changes."""
        if not self.radio.exchange(ga, gb):
            return None
        key = (ga.key, gb.key)
        stamp = (ga.map.uid, ga.map.version, gb.map.uid, gb.map.version)
        cached = self._match_cache.get(key)
        if cached is not None and cached[0] == stamp:
            return cached[1]
        t0 = time.perf_counter()
        matcher = self._pair_matchers.get(key)
        if matcher is None:
            matcher = self._pair_matchers[key] = TurnMatcher(
                self.config.ws, self.need, self.turns, every=self.guard
            )
        match = matcher.match(
            ga.map, gb.map, self._windows(ga.map), self._windows(gb.map), self._turn_cache
        )
        self.match_s += time.perf_counter() - t0
        self._match_cache[key] = (stamp, match)
        return match

    def _windows(self, local: LocalMap) -> Windows:
        """The map's candidate windows for AP, brought up to date only when the map changed
        (from its ``WindowTable``: only the windows over changed cells are read anew)."""
        cached = self._window_cache.get(local.uid)
        if cached is None or cached[0] != local.version:
            table = self._window_tables.get(local.uid)
            if table is None:
                table = self._window_tables[local.uid] = WindowTable(self.config.ws)
            cached = (local.version, table.windows(local, self.need))
            self._window_cache[local.uid] = cached
        return cached[1]

    def _try_merge(self, ga: Group, gb: Group, match: TurnMatch) -> bool:
        for turned in match.ranked():  # one turn only unless headings are random
            proposal = self._proposal(ga, gb, turned.match, turned.b_turned, turned.turn)
            if proposal is not None and self.merge_groups(ga, gb, *proposal, turn=turned.turn):
                return True
        return False

    def merge_groups(
        self,
        ga: Group,
        gb: Group,
        offset,
        agree: int,
        window_a=(0, 0),
        window_b=(0, 0),
        turn: int = 0,
    ) -> bool:
        """Merge B, turned clockwise ``turn`` times, into A at a frame offset unless the
        overlap conflicts; record it.

        Public so tests can force a (wrong) merge; the step loop calls it with the
        matcher's (or the guard's) choice.
        """
        offset = (int(offset[0]), int(offset[1]))
        b_map = self._turn_cache.turned(gb.map, turn)
        refusal = (ga.map.uid, gb.map.uid, turn, offset)
        if self._refused.get(refusal) == self.inconsistencies:  # see _setup_headings_and_radio
            self.refused_merges += 1
            return False
        joined = None if overlap_conflicts(ga.map, b_map, offset) else merge(ga.map, b_map, offset)
        if joined is None:
            self.refused_merges += 1
            self._refused[refusal] = self.inconsistencies
            self.record_refusal(ga, gb, b_map, offset, agree, window_a, window_b, turn)
            return False
        true_offset, true_turn = self.true_alignment(ga, gb)
        self.merges.append(
            MergeRecord(
                step=self.step_count,
                robots=(ga.key + 1, gb.key + 1),
                percent=100.0 * agree / self.config.ws**2,
                offset=offset,
                correct=offset == true_offset and turn == true_turn,
                members=(
                    tuple(m + 1 for m in ga.members),
                    tuple(m + 1 for m in gb.members),
                ),
                window_a=window_a,
                window_b=window_b,
                rotation=turn if len(self.turns) > 1 else None,
            )
        )
        for index in gb.members:
            robot = self.robots[index]
            robot.frame_pos = turn_pos(robot.frame_pos, turn)
            robot.frame_pos = (robot.frame_pos[0] + offset[0], robot.frame_pos[1] + offset[1])
            robot.heading = Heading((robot.heading + turn) % 4)
            robot.turn = (robot.turn - turn) % 4
            if robot.target is not None:
                robot.target = turn_pos(robot.target, turn)
                robot.target = (robot.target[0] + offset[0], robot.target[1] + offset[1])
        ga.members = sorted(ga.members + gb.members)
        self._turn_cache.forget(ga.map.uid, gb.map.uid)
        for uid in (ga.map.uid, gb.map.uid):  # their windows (and one-hot rows) are not needed
            self._window_cache.pop(uid, None)
            self._window_tables.pop(uid, None)
        ga.map = joined
        if ga.tree is not None:
            ga.tree = (ga.tree, gb.tree, offset, len(self.merges) - 1, turn)
        self.groups.remove(gb)
        return True

    def record_refusal(
        self,
        ga: Group,
        gb: Group,
        b_map: LocalMap,
        offset: tuple[int, int],
        agree: int,
        window_a: tuple[int, int],
        window_b: tuple[int, int],
        turn: int,
        reason: str = "conflict",
    ) -> None:
        """Record a refused alignment the first time it is refused (issue 11).

        ``b_map``: B's map turned by ``turn``; the conflicting cells are counted on it.
        """
        key = (tuple(ga.members), tuple(gb.members), turn, offset)
        if key in self._refusal_keys:
            return
        self._refusal_keys.add(key)
        count, cells = conflict_cells(ga.map, b_map, offset, MAX_REFUSAL_CELLS)
        self.refusals.append(
            RefusalRecord(
                step=self.step_count,
                robots=(ga.key + 1, gb.key + 1),
                members=(tuple(m + 1 for m in ga.members), tuple(m + 1 for m in gb.members)),
                percent=100.0 * agree / self.config.ws**2,
                offset=offset,
                rotation=turn if len(self.turns) > 1 else None,
                conflicts=count,
                cells=cells,
                window_a=window_a,
                window_b=window_b,
                reason=reason,
            )
        )

    def true_alignment(self, ga: Group, gb: Group) -> tuple[tuple[int, int], int]:
        """Truth (simulator only): the offset and turn that carry B's frame onto A's.

        A frame is its key robot's: origin at its start, north at its true turn.
        """
        a, b = self.robots[ga.key], self.robots[gb.key]
        gap = tuple(np.subtract(b.start, a.start).tolist())
        return turn_pos(gap, -a.turn), (b.turn - a.turn) % 4

    # -- the end -----------------------------------------------------------------

    def _check_end(self) -> None:
        if any(g.map.yellow == 0 for g in self.groups):
            self.finished, self.explored = True, True
        elif self._stalled_now():
            self.finished = self.stalled = True
        elif self.step_count >= self.max_steps:
            self.finished = True

    def _stalled_now(self) -> bool:
        """No map gained knowledge and no robot reached a new true cell for ``stall_after``
        steps (the world's free cells; why that is long enough: DECISIONS, "Stalled runs").

        Knowledge of a map: its known cells plus its landmark cells. Correct maps only gain
        it; a wrong map's overwrites can trade it back and forth forever, so a map gains only
        when it exceeds its own best so far. A map new from a merge or undo starts at its own.
        """
        if self.step_count == 0:
            for start in (r.start for r in self.robots):
                self._visited[start] = True
        progress, self._progress = self._progress, False
        seen = {}
        for group in self.groups:
            local = group.map
            known = self._knowledge.get(local.uid)
            if known is not None and known[0] == local.version:
                seen[local.uid] = known
                continue
            score = local.known_cells() + int(np.count_nonzero(local.grid >= 0))
            if known is not None and score > known[1]:
                progress = True
            seen[local.uid] = (local.version, max(score, known[1]) if known else score)
        self._knowledge = seen
        self.quiet_steps = 0 if progress else self.quiet_steps + 1
        return self.quiet_steps >= self.stall_after

    def finishing_group(self) -> Group:
        """The first group whose map has no yellow field; robot 1's group at the cap."""
        for group in self.groups:
            if group.map.yellow == 0:
                return group
        return self.group_of(0)

    def result(self) -> RunResult:
        return run_result(self)


def _frame_of(local: LocalMap, index: tuple[int, int]) -> tuple[int, int]:
    return (index[0] - local.origin[0], index[1] - local.origin[1])


def simulate(config: SimConfig) -> RunResult:
    """Run one simulation to its end and return its result."""
    return Simulation(config).run()
