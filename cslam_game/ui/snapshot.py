"""Read-only copies of the simulation's state, taken after each step.

The renderer draws snapshots, never the live ``Simulation``: the simulation
may step in a worker thread while a frame is drawn, and a snapshot keeps each
frame consistent. Grids are copied only when their map's ``version`` changed.

Frames and the truth (issue 6): a group's frame has its origin on the key
robot's start and, with ``headings="random"``, its north turned ``turn``
quarter turns clockwise from the true north. ``frame_to_true`` is the one
place that carries a frame cell onto the true map; snapshots carry the turns
it needs, so drawing never reads the live simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.comm import comm_links
from ..core.directions import Heading
from ..core.local_map import YELLOW, LocalMap
from ..core.result import MergeRecord, RefusalRecord
from ..core.rotation import turn_pos
from ..core.simulation import Simulation
from ..core.world import WorldMap

Cell = tuple[int, int]
#: where a frame sits on the true map: (true cell of frame (0, 0), quarter turns clockwise)
Frame = tuple[Cell, int]


def frame_to_true(frame: Cell, anchor: Cell, turn: int) -> Cell:
    """The true cell of a frame cell, for a frame anchored at ``anchor`` and turned ``turn``.

    Frame coordinates turn about the frame's origin (the core's ``turn_pos``), so
    the same turn carries a cell and an offset; with north headings it is
    ``anchor + frame``, as the game drew before issue 6.
    """
    r, c = turn_pos(frame, turn)
    return anchor[0] + r, anchor[1] + c


def window_to_true(top_left: Cell, ws: int, anchor: Cell, turn: int) -> Cell:
    """True top-left cell of a WS x WS frame window: a turned square's top-left is another
    corner, the smaller of the two opposite corners' true cells."""
    a = frame_to_true(top_left, anchor, turn)
    b = frame_to_true((top_left[0] + ws - 1, top_left[1] + ws - 1), anchor, turn)
    return min(a[0], b[0]), min(a[1], b[1])


@dataclass(frozen=True)
class MapView:
    """One local map as it stood: codes, where frame (0, 0) sits, and its identity."""

    grid: np.ndarray  #: int8 codes, never written after the copy
    origin: tuple[int, int]
    uid: int
    version: int
    members: tuple[int, ...]  #: 0-based robots sharing the map
    #: truth: the key robot's start (frame (0, 0)) and the turn of the frame's north
    anchor: Cell = (0, 0)
    turn: int = 0

    @property
    def key(self) -> int:
        return self.members[0]

    def true_cell(self, frame: Cell) -> Cell:
        """Where a frame cell of this map really is, if the map is right."""
        return frame_to_true(frame, self.anchor, self.turn)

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
    #: truth: the turn of the robot's frame's north (it moves by it; equals its key's
    #: turn unless a wrong merge joined frames that do not line up)
    turn: int = 0

    @property
    def true_heading(self) -> Heading:
        """The heading on the true map (``heading`` is in the frame)."""
        return Heading((self.heading + self.turn) % 4)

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

        Relative to the robot rather than to the group key's start, and turned by
        the robot's own turn (it moves by that turn), so that after a wrong merge
        the mark still shows where this robot will really go; for a correct map
        it is the cell ``frame_to_true`` gives with the key's start and turn.
        """
        aim = self.aim
        if aim is None:
            return None
        gap = (aim[0] - self.frame_pos[0], aim[1] - self.frame_pos[1])
        return frame_to_true(gap, self.pos, self.turn)


@dataclass(frozen=True)
class MergeEvent:
    """A merge with both maps as they were when it happened (thesis Figures 4.4-4.6)."""

    record: MergeRecord
    a_before: MapView | None
    b_before: MapView | None
    #: where A's and B's frames sat on the true map just before the merge
    frames: tuple[Frame, Frame] = (((0, 0), 0), ((0, 0), 0))

    def b_window_own(self, ws: int) -> Cell:
        """B's window in B's own frame: the record has it in B's frame turned by ``rotation``."""
        return window_to_true(self.record.window_b, ws, (0, 0), -(self.record.rotation or 0))

    def true_windows(self, ws: int) -> tuple[Cell, Cell]:
        """True top-left cells of A's and B's matched windows (one place if the merge is right)."""
        (a_anchor, a_turn), (b_anchor, b_turn) = self.frames
        return (
            window_to_true(self.record.window_a, ws, a_anchor, a_turn),
            window_to_true(self.b_window_own(ws), ws, b_anchor, b_turn),
        )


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
    headings: str = "north"  #: "random": frames are turned, panels say by how much
    landmarks: str = "thesis"  #: the landmark table (turning a map turns its values)
    comm_range: int | None = None  #: None: unlimited communication (thesis)
    comm_loss: float = 0.0
    #: robot pairs (i < j, 0-based) that can talk this step; () when communication is unlimited
    links: tuple[tuple[int, int], ...] = ()
    #: the core's append-only list of refusal records; only ``[:refusal_count]`` is this step's
    refusal_list: list[RefusalRecord] = field(default_factory=list)
    refusal_count: int = 0
    refused_merges: int = 0  #: refusal events (an alignment refused again counts again)
    stalled: bool = False
    #: at the end: the thesis's success or not, with the step and the final map's accuracy
    ending: str | None = None
    #: group key pairs (0-based) whose exchange of maps was lost this step (``comm_loss``)
    lost: tuple[tuple[int, int], ...] = ()
    #: the merge guard's append-only confirmation log (``core/confirmation.py``) and how
    #: much of it had happened by this step; None without the guard
    confirm_log: list | None = None
    confirm_count: int = 0

    @property
    def wrong_merges(self) -> int:
        return sum(not m.correct for m in self.merges)

    @property
    def refusals(self) -> list[RefusalRecord]:
        """The distinct refused alignments up to this step, oldest first."""
        return self.refusal_list[: self.refusal_count]

    def new_refusals(self) -> list[RefusalRecord]:
        """The refusals first recorded in this step."""
        recs = self.refusal_list
        k = self.refusal_count
        while k > 0 and recs[k - 1].step == self.step:
            k -= 1
        return recs[k : self.refusal_count]


class Snapshotter:
    """Builds snapshots of one simulation, reusing grid copies whose map did not change."""

    def __init__(self, sim: Simulation, generation: int):
        self.sim = sim
        self.generation = generation
        self._copies: dict[int, MapView] = {}
        self._before: dict[int, LocalMap] = {}
        self._frames: dict[int, Frame] = {}  #: each robot's frame just before the step

    def step(self) -> Snapshot:
        """Step the simulation once and snapshot it, keeping the maps that merged."""
        self._before = {g.key: g.map for g in self.sim.groups}
        self._frames = {r.index: (r.start, r.turn) for r in self.sim.robots}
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
            headings=sim.config.headings,
            landmarks=sim.config.landmarks,
            comm_range=sim.config.comm_range,
            comm_loss=sim.config.comm_loss,
            links=tuple(comm_links(sim)) if sim.config.comm_range is not None else (),
            refusal_list=sim.refusals,
            refusal_count=len(sim.refusals),
            refused_merges=sim.refused_merges,
            stalled=sim.stalled,
            ending=_ending(sim) if sim.finished else None,
            lost=tuple(k for k, gone in getattr(sim.radio, "_lost", {}).items() if gone),
            confirm_log=None if sim.proposer is None else sim.proposer.confirmations.log,
            confirm_count=0 if sim.proposer is None else len(sim.proposer.confirmations.log),
        )

    def _view(self, local: LocalMap, members: tuple[int, ...]) -> MapView:
        key = self.sim.robots[members[0]]
        old = self._copies.get(local.uid)
        stamp = (local.version, members, key.turn)
        if old is not None and (old.version, old.members, old.turn) == stamp:
            return old
        return _frozen(local, members, (key.start, key.turn))

    @staticmethod
    def _robot(r) -> RobotView:
        return RobotView(
            r.index, r.start, r.pos, r.frame_pos, r.heading, r.trail, len(r.trail), r.target,
            turn=r.turn,
        )  # fmt: skip

    def _event(self, record: MergeRecord) -> MergeEvent:
        """The merge with both maps and frames as they stood before the step."""
        frames = tuple(self._frame_before(key - 1) for key in record.robots)
        a = self._before.get(record.robots[0] - 1)
        b = self._before.get(record.robots[1] - 1)
        return MergeEvent(
            record,
            _frozen(a, _zero_based(record.members[0]), frames[0]) if a is not None else None,
            _frozen(b, _zero_based(record.members[1]), frames[1]) if b is not None else None,
            frames,
        )

    def _frame_before(self, index: int) -> Frame:
        """A key robot's frame before the step (its turn changes when its group merges as B)."""
        robot = self.sim.robots[index]
        return self._frames.get(index, (robot.start, robot.turn))


def _ending(sim: Simulation) -> str:
    """The words ``cslam run`` ends with: success or not, its step, the final map's accuracy."""
    from ..cli.run import success

    return success(sim.result())


def _zero_based(members_1based: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(m - 1 for m in members_1based) or (0,)


def _frozen(local: LocalMap, members: tuple[int, ...], frame: Frame) -> MapView:
    """A read-only copy of a map, placed on the true map by ``frame``."""
    grid = local.grid.copy()
    grid.setflags(write=False)
    return MapView(grid, local.origin, local.uid, local.version, members, *frame)
