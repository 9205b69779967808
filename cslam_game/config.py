"""``SimConfig``: the one place simulation parameters live, validated on creation.

The CLI, the game's settings panel and the experiment runner all build one of
these; nothing else passes parameters around.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields, replace
from pathlib import Path

from .core import landmarks, planning
from .core.world import WorldMap
from .errors import ConfigError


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
    #: accept only unambiguous, well-supported merges, and undo merges later contradicted
    merge_guard: bool = False
    #: merge guard: agreeing cells the whole overlap must hold, in multiples of WS² (1.5: half
    #: a window more than one matched window holds; issue 12, perfect mazes)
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
        _check_int("robots", self.robots, low=1)
        _check_int("ws", self.ws, low=2)
        _check_int("seed", self.seed, low=0)
        if not isinstance(self.merge_guard, bool):
            raise ConfigError(f"merge_guard must be True or False, got {self.merge_guard!r}")
        if not isinstance(self.guard_overlap, numbers.Real) or not 0 <= self.guard_overlap:
            raise ConfigError(f"guard_overlap must be a number >= 0, got {self.guard_overlap!r}")
        if self.max_steps is not None:
            _check_int("max_steps", self.max_steps, low=0)
        if not isinstance(self.ap, numbers.Real) or isinstance(self.ap, bool):
            raise ConfigError(f"ap must be a number from 0 to 100, got {self.ap!r}")
        if not (0 <= float(self.ap) <= 100) or math.isnan(float(self.ap)):
            raise ConfigError(f"ap must be from 0 to 100, got {self.ap}")
        object.__setattr__(self, "ap", float(self.ap))
        if self.strategy not in planning.STRATEGIES:
            raise ConfigError(
                f"unknown strategy {self.strategy!r}; choose from {', '.join(planning.STRATEGIES)}"
            )
        if self.landmarks not in landmarks.TABLES:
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
        if self.robots > world.free_cells:
            raise ConfigError(
                f"{self.robots} robots do not fit on {world.name}: it has "
                f"{world.free_cells} free cells"
            )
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

    def field_names(self) -> list[str]:
        return [f.name for f in fields(self)]


HEADINGS = ("north", "random")


def _check_comm(config: SimConfig) -> None:
    """Headings, communication range and loss (issue 6)."""
    if config.headings not in HEADINGS:
        raise ConfigError(
            f"unknown heading mode {config.headings!r}; choose from {', '.join(HEADINGS)}"
        )
    if config.comm_range is not None:
        _check_int("comm_range", config.comm_range, low=0)
    loss = config.comm_loss
    if not isinstance(loss, numbers.Real) or isinstance(loss, bool):
        raise ConfigError(f"comm_loss must be a probability from 0 to 1, got {loss!r}")
    if not (0 <= float(loss) <= 1):  # NaN fails too
        raise ConfigError(f"comm_loss must be a probability from 0 to 1, got {loss}")
    object.__setattr__(config, "comm_loss", float(loss))


def _check_int(name: str, value: object, low: int) -> None:
    if not isinstance(value, numbers.Integral) or isinstance(value, bool):
        raise ConfigError(f"{name} must be a whole number, got {value!r}")
    if value < low:
        raise ConfigError(f"{name} must be at least {low}, got {value}")


def _normalise_starts(starts, robots: int) -> tuple[tuple[int, int], ...]:
    try:
        cells = tuple((int(r), int(c)) for r, c in starts)
    except (TypeError, ValueError):
        raise ConfigError(f"starts must be (row, col) pairs, got {starts!r}") from None
    if len(cells) != robots:
        raise ConfigError(f"{len(cells)} start cells given for {robots} robots")
    return cells


def parse_starts(text: str) -> tuple[tuple[int, int], ...]:
    """Parse ``"r,c;r,c"`` (the CLI's ``--starts``)."""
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
