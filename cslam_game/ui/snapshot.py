"""Read-only copies of the simulation's state, taken after each step.

The renderer draws snapshots, never the live ``Simulation``: the simulation
may step in a worker thread while a frame is drawn, and a snapshot keeps each
frame consistent. Grids are copied only when their map's ``version`` changed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.directions import Heading
from ..core.local_map import YELLOW, LocalMap
from ..core.result import MergeRecord
from ..core.simulation import Simulation
from ..core.world import WorldMap


@dataclass(frozen=True)
class MapView:
    """One local map as it stood: codes, where frame (0, 0) sits, and its identity."""

    grid: np.ndarray  #: int8 codes, never written after the copy
    origin: tuple[int, int]
    uid: int
    version: int
    members: tuple[int, ...]  #: 0-based robots sharing the map

    @property
    def key(self) -> int:
        return self.members[0]

    @property
    def yellow(self) -> int:
        return int(np.count_nonzero(self.grid == YELLOW))

    def index_of(self, frame: tuple[int, int]) -> tuple[int, int]:
        """Array (row, col) of a frame cell."""
        return frame[0] + self.origin[0], frame[1] + self.origin[1]


@dataclass(frozen=True)
class RobotView:
    index: int  #: 0-based
    start: tuple[int, int]
    pos: tuple[int, int]  #: true cell
    frame_pos: tuple[int, int]  #: cell in its group's frame
    heading: Heading
    #: the core's append-only list of true cells visited; only ``trail[:trail_len]`` is this step's
    trail: list[tuple[int, int]]
    trail_len: int
    #: the yellow field it heads for, in its group's frame (like ``frame_pos``); None: none
    target: tuple[int, int] | None = None

    def path(self) -> list[tuple[int, int]]:
        """The true cells visited up to this snapshot, in order."""
        return self.trail[: self.trail_len]

    @property
    def aim(self) -> tuple[int, int] | None:
        """The target, unless the robot already stands on it.

        The core plans before it moves, so a robot that stepped onto the yellow
        field it chose stands on its target until it plans again: marking that
        would only repeat where the robot is.
        """
        return None if self.target == self.frame_pos else self.target

    def true_target(self) -> tuple[int, int] | None:
        """The true cell the robot heads for (its ``aim``), placed relative to where it stands.

        Relative to the robot rather than to the group key's start, so that after
        a wrong merge the mark still shows where this robot will really go; for a
        correct map both placements are the same cell.
        """
        aim = self.aim
        if aim is None:
            return None
        return self.pos[0] + aim[0] - self.frame_pos[0], self.pos[1] + aim[1] - self.frame_pos[1]


@dataclass(frozen=True)
class MergeEvent:
    """A merge with both maps as they were when it happened (thesis Figures 4.4-4.6)."""

    record: MergeRecord
    a_before: MapView | None
    b_before: MapView | None


@dataclass(frozen=True)
class Snapshot:
    generation: int  #: which run (restarts count up), so stale frames can be told apart
    step: int
    finished: bool
    explored: bool
    world: WorldMap
    robots: tuple[RobotView, ...]
    groups: tuple[MapView, ...]  #: ordered by key
    merges: tuple[MergeRecord, ...]
    events: tuple[MergeEvent, ...]  #: merges of the last step, with their before-maps
    ws: int
    ap: float
    guard: bool = False  #: the merge guard is on: contradicted merges are undone
    #: (index into ``merges``, step) of every merge undone so far, oldest first
    undone: tuple[tuple[int, int], ...] = ()

    @property
    def wrong_merges(self) -> int:
        return sum(not m.correct for m in self.merges)


class Snapshotter:
    """Builds snapshots of one simulation, reusing grid copies whose map did not change."""

    def __init__(self, sim: Simulation, generation: int):
        self.sim = sim
        self.generation = generation
        self._copies: dict[int, MapView] = {}
        self._before: dict[int, LocalMap] = {}

    def step(self) -> Snapshot:
        """Step the simulation once and snapshot it, keeping the maps that merged."""
        self._before = {g.key: g.map for g in self.sim.groups}
        seen = len(self.sim.merges)
        self.sim.step()
        return self.take(self.sim.merges[seen:])

    def take(self, new_merges=()) -> Snapshot:
        sim = self.sim
        groups = tuple(self._view(g.map, tuple(g.members)) for g in sim.groups)
        self._copies = {view.uid: view for view in groups}
        events = tuple(self._event(m) for m in new_merges)
        return Snapshot(
            generation=self.generation,
            step=sim.step_count,
            finished=sim.finished,
            explored=sim.explored,
            world=sim.world,
            robots=tuple(self._robot(r) for r in sim.robots),
            groups=groups,
            merges=tuple(sim.merges),
            events=events,
            ws=sim.config.ws,
            ap=sim.config.ap,
            guard=sim.guard,
            undone=tuple(sim.undone),
        )

    def _view(self, local: LocalMap, members: tuple[int, ...]) -> MapView:
        old = self._copies.get(local.uid)
        if old is not None and old.version == local.version and old.members == members:
            return old
        view = MapView(local.grid.copy(), local.origin, local.uid, local.version, members)
        view.grid.setflags(write=False)
        return view

    @staticmethod
    def _robot(r) -> RobotView:
        return RobotView(
            r.index, r.start, r.pos, r.frame_pos, r.heading, r.trail, len(r.trail), r.target
        )

    def _event(self, record: MergeRecord) -> MergeEvent:
        a = self._before.get(record.robots[0] - 1)
        b = self._before.get(record.robots[1] - 1)
        return MergeEvent(
            record,
            _frozen(a, record.members[0]) if a is not None else None,
            _frozen(b, record.members[1]) if b is not None else None,
        )


def _frozen(local: LocalMap, members_1based: tuple[int, ...]) -> MapView:
    grid = local.grid.copy()
    grid.setflags(write=False)
    members = tuple(m - 1 for m in members_1based) or (0,)
    return MapView(grid, local.origin, local.uid, local.version, members)
