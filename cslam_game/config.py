"""``SimConfig``: the one place simulation parameters live, validated on creation.

The CLI, the game's settings panel and the experiment runner all build one of
these; nothing else passes parameters around.
"""

from __future__ import annotations

import math
import numbers
import operator
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from .core import landmarks, planning
from .core.world import WorldMap
from .errors import ConfigError
from .wording import counted

#: Bounds of the numeric fields (docs/DECISIONS.md "Hostile input"): far above any
#: useful value, low enough that every product the engine forms (WS², AP x WS², the
#: step counter) stays exact and fast. ``load_world`` bounds robots by the map; a WS
#: larger than the map is legal (no window fits, so nothing merges).
MAX_WS = 10_000
#: robots: every pair of unmerged groups is matched each step, robots² / 2 pairs; 1,000
#: robots are 500,000 pairs (~0.5 GB, seconds a step), 6,400 filled 4 GB in step 0
MAX_ROBOTS = 1_000
MAX_SEED = 2**64 - 1  #: what a uint64 column (numpy, pandas) holds
MAX_STEPS = 10**9
MAX_COMM_RANGE = 10**7
MAX_GUARD_OVERLAP = 10**6


@dataclass(frozen=True)
class SimConfig:
    """Parameters of one run. Defaults are the thesis's experiment (5 robots, WS 5, AP 80)."""

    #: a map name in ``maps/`` (e.g. ``"map1"``), a path to a map file, or a ``WorldMap``
    map: str | Path | WorldMap = "map1"
    #: number of robots (1 .. free cells of the map)
    robots: int = 5
    #: window size WS: matching compares WS x WS windows (>= 2)
    ws: int = 5
    #: acceptance percentage AP: the best window pair must agree on at least AP % of its cells
    ap: float = 80.0
    #: seed of the one random generator (random start cells); run k of an experiment uses seed k
    seed: int = 0
    #: fixed start cells ((row, col), ...), one per robot; None: map markers, then random by seed
    starts: tuple[tuple[int, int], ...] | None = None
    #: exploration strategy (``thesis``)
    strategy: str = "thesis"
    #: landmark value table: ``thesis`` (Table 4.1, 10 values) or ``mask16`` (16 values)
    landmarks: str = "thesis"
    #: safety cap on steps; None: 50 x free cells + 100 (far above any real run)
    max_steps: int | None = None
    #: accept only unambiguous (also against the other live maps), well-supported merges that
    #: a later step's observations confirmed, and undo merges later contradicted
    merge_guard: bool = False
    #: merge guard: agreeing cells the whole overlap must hold, in multiples of WS² (1.5: half
    #: a window more than one matched window holds; issue 12, perfect mazes); with
    #: ``merge_guard`` only
    guard_overlap: float = 1.5
    #: start headings: ``north`` (thesis: every robot faces north) or ``random`` (seeded; each
    #: robot maps in its own turned frame and matching tries all four rotations)
    headings: str = "north"
    #: communication range in grid steps (Manhattan distance, through walls); None: unlimited
    #: (thesis); 0: no communication
    comm_range: int | None = None
    #: probability (0-1) that one exchange of maps between two groups is lost in a step (seeded)
    comm_loss: float = 0.0

    def __post_init__(self) -> None:
        _check_int(self, "robots", low=1, high=MAX_ROBOTS)
        _check_int(self, "ws", low=2, high=MAX_WS)
        _check_int(self, "seed", low=0, high=MAX_SEED)
        if not isinstance(self.merge_guard, (bool, np.bool_)):
            raise ConfigError(f"merge_guard must be True or False, got {self.merge_guard!r}")
        object.__setattr__(self, "merge_guard", bool(self.merge_guard))
        overlap = _check_float(
            self,
            "guard_overlap",
            0,
            MAX_GUARD_OVERLAP,
            f"a number >= 0 (at most {MAX_GUARD_OVERLAP:,})",
        )
        if not self.merge_guard and overlap != GUARD_OVERLAP:
            raise ConfigError(
                "guard_overlap works with merge_guard only (it sets the guard's rule)"
            )
        if self.max_steps is not None:
            _check_int(self, "max_steps", low=0, high=MAX_STEPS)
        _check_float(self, "ap", 0, 100, "from 0 to 100")
        if not isinstance(self.strategy, str) or self.strategy not in planning.STRATEGIES:
            raise ConfigError(
                f"unknown strategy {self.strategy!r}; choose from {', '.join(planning.STRATEGIES)}"
            )
        if not isinstance(self.landmarks, str) or self.landmarks not in landmarks.TABLES:
            raise ConfigError(
                f"unknown landmark table {self.landmarks!r}; "
                f"choose from {', '.join(landmarks.TABLES)}"
            )
        _check_comm(self)
        if self.starts is not None:
            object.__setattr__(self, "starts", _normalise_starts(self.starts, self.robots))
        if not isinstance(self.map, (str, Path, WorldMap)):
            raise ConfigError(f"map must be a name, a path or a WorldMap, got {self.map!r}")

    def replace(self, **changes) -> SimConfig:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def load_world(self) -> WorldMap:
        """The true map, loaded and checked against the robot count and start cells."""
        world = self.map
        if not isinstance(world, WorldMap):
            from .core.mapfile import load_map, resolve_map

            world = load_map(resolve_map(world))
        return self.check_world(world)

    def check_world(self, world: WorldMap) -> WorldMap:
        """The robot count and start cells checked against a world (``Simulation`` calls
        this for a world passed directly, so it gets the checks a loaded one gets)."""
        if not isinstance(world, WorldMap):
            raise ConfigError(f"a world must be a WorldMap, got {type(world).__name__}")
        if self.robots > world.free_cells:
            raise ConfigError(
                f"{counted(self.robots, 'robot')} do not fit on {world.name}: it has "
                f"{counted(world.free_cells, 'free cell')}"
            )
        self._check_window_memory(world)
        for number, (row, col) in enumerate(self.starts or (), start=1):
            h, w = world.shape
            if not (0 <= row < h and 0 <= col < w):
                raise ConfigError(
                    f"start {row},{col} of robot {number} is outside the {h}x{w} map {world.name}"
                )
            if not world.free[row, col]:
                raise ConfigError(
                    f"start {row},{col} of robot {number} is on a wall of {world.name}"
                )
        return world

    def _check_window_memory(self, world: WorldMap) -> None:
        """Refuse a WS whose windows, for one map as large as the world, would not fit in
        ``MAX_MAP_WINDOW_BYTES``, and name the largest WS below it that does."""
        from .core.window_table import MAX_MAP_WINDOW_BYTES, window_bytes

        turns = 4 if self.headings == "random" else 1
        shape = (world.shape[0] + 2, world.shape[1] + 2)  # a map holds the border walls too
        need = window_bytes(shape, self.ws, turns)
        if need <= MAX_MAP_WINDOW_BYTES:
            return

        def fits(sizes) -> int | None:
            budget = MAX_MAP_WINDOW_BYTES
            return next((ws for ws in sizes if window_bytes(shape, ws, turns) <= budget), None)

        smaller = fits(range(self.ws - 1, 1, -1))
        larger = fits(range(self.ws + 1, max(shape) + 1))  # windows as large as the map fit few
        h, w = world.shape
        raise ConfigError(
            f"WS {self.ws} on {world.name} ({h}x{w}): a map's windows would take about "
            f"{need / 2**30:.2f} GiB, more than the {MAX_MAP_WINDOW_BYTES >> 30} GiB allowed"
            + (f"; WS {smaller} or less fits" if smaller else "")
            + (f" (and WS {larger} or more, few windows in the map)" if larger else "")
            + (" (random headings keep four turns of each window)" if turns > 1 else "")
        )

    def field_names(self) -> list[str]:
        return [f.name for f in fields(self)]


HEADINGS = ("north", "random")
GUARD_OVERLAP = SimConfig.guard_overlap  #: the default, the only value without the guard


def _check_comm(config: SimConfig) -> None:
    """Headings, communication range and loss (issue 6)."""
    if not isinstance(config.headings, str) or config.headings not in HEADINGS:
        raise ConfigError(
            f"unknown heading mode {config.headings!r}; choose from {', '.join(HEADINGS)}"
        )
    if config.comm_range is not None:
        _check_int(config, "comm_range", low=0, high=MAX_COMM_RANGE)
    _check_float(config, "comm_loss", 0, 1, "a probability from 0 to 1")


def _check_int(config: SimConfig, name: str, low: int, high: int) -> None:
    """A whole number in [low, high], stored as a plain ``int`` (numpy integers would
    break ``json.dumps`` of the result later)."""
    value = getattr(config, name)
    if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)):
        raise ConfigError(f"{name} must be a whole number, got {value!r}")
    value = operator.index(value)
    if value < low:
        raise ConfigError(f"{name} must be at least {low}, got {value}")
    if value > high:
        raise ConfigError(f"{name} must be at most {high:,}, got {_short(value)}")
    object.__setattr__(config, name, value)


def _check_float(config: SimConfig, name: str, low: float, high: float, what: str) -> float:
    """A finite number in [low, high], stored as a plain ``float``; NaN and inf fail.

    ``what`` says the rule (``from 0 to 100``) for the messages."""
    value = getattr(config, name)
    if not isinstance(value, numbers.Real) or isinstance(value, (bool, np.bool_)):
        raise ConfigError(f"{name} must be {what}, got {value!r}")
    try:
        number = float(value)
    except OverflowError:  # a huge int or Fraction
        number = math.inf
    if not (low <= number <= high):  # NaN fails too
        raise ConfigError(f"{name} must be {what}, got {_short(value)}")
    object.__setattr__(config, name, number)
    return number


def _short(value: object) -> str:
    """A value for a message, a huge number cut to its first digits."""
    text = str(value)
    return text if len(text) <= 24 else f"{text[:12]}...({len(text)} digits)"


def _normalise_starts(starts, robots: int) -> tuple[tuple[int, int], ...]:
    try:
        cells = tuple((_whole(r), _whole(c)) for r, c in starts)
    except (TypeError, ValueError):
        raise ConfigError(
            f"starts must be (row, col) pairs of whole numbers, got {starts!r}"
        ) from None
    if len(cells) != robots:
        raise ConfigError(
            f"{counted(len(cells), 'start cell')} given for {counted(robots, 'robot')}"
        )
    return cells


def _whole(value: object) -> int:
    """A start coordinate: a whole number (numpy integers too), never 1.5, inf or True."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(value)
    return operator.index(value)


def parse_starts(text: str) -> tuple[tuple[int, int], ...]:
    """Parse ``"r,c;r,c"`` (the CLI's ``--starts``)."""
    if not text.strip():
        raise ConfigError('--starts is empty: give "row,col" per robot, e.g. "1,1;3,5"')
    cells = []
    for part in text.split(";"):
        pieces = part.strip().split(",")
        if len(pieces) != 2:
            raise ConfigError(f"--starts: {part.strip()!r} is not 'row,col' (expected \"r,c;r,c\")")
        try:
            cells.append((int(pieces[0]), int(pieces[1])))
        except ValueError:
            raise ConfigError(f"--starts: {part.strip()!r} is not two whole numbers") from None
    return tuple(cells)
