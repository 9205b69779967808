"""The experiment grid (SPEC "Experiments"): cells, each run once per seed 0 .. runs-1.

A *cell* is one combination of parameters: every ``SimConfig`` field except
``seed`` (the run) and ``starts`` (random by seed, so runs differ). A grid is the
product of the values given per field, maps outermost, then the fields in
``SimConfig``'s order; fields not given keep ``SimConfig``'s defaults, which are
the thesis's behaviour. The grid is derived from ``dataclasses.fields``, so a
field added to ``SimConfig`` later is a parameter here (and a CSV column) at
once.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, fields

from ..config import SimConfig
from ..core.world import WorldMap
from ..errors import ConfigError, CslamError, MapError

#: every SimConfig field, in order: the parameter columns of results.csv
PARAMS: tuple[str, ...] = tuple(f.name for f in fields(SimConfig))
#: fields a grid never sweeps: the map has its own list, the seed is the run, starts are random
FIXED = ("map", "seed", "starts")
#: fields a cell holds besides its map
CELL_PARAMS: tuple[str, ...] = tuple(p for p in PARAMS if p not in FIXED)
#: the option that sets each field (for messages); others are set with --set FIELD=...
OPTION = {"map": "--maps", "robots": "--robots", "ws": "--ws", "ap": "--ap",
          "strategy": "--strategy", "landmarks": "--landmarks",
          "max_steps": "--max-steps", "merge_guard": "--merge-guard", "headings": "--headings",
          "comm_range": "--comm-range", "comm_loss": "--comm-loss"}  # fmt: skip

DEFAULT = SimConfig()


@dataclass(frozen=True)
class Cell:
    """One parameter combination. ``map`` is the name or path as the user gave it."""

    map: str
    params: tuple[tuple[str, object], ...]

    def __getitem__(self, name: str) -> object:
        if name == "map":
            return self.map
        for key, value in self.params:
            if key == name:
                return value
        raise KeyError(name)

    def config(self, world: WorldMap, seed: int) -> SimConfig:
        """The run's ``SimConfig``: this cell on the loaded ``world`` with ``seed``."""
        return SimConfig(map=world, seed=seed, **dict(self.params))

    def label(self, names: Iterable[str]) -> str:
        """``map1, robots 3`` for the named parameters (a plot legend, a table row)."""
        return ", ".join(self.map if n == "map" else f"{n} {fmt_value(self[n])}" for n in names)


@dataclass(frozen=True)
class Grid:
    """Maps x the values of each swept field, each cell run ``runs`` times (seeds 0..runs-1)."""

    maps: tuple[str, ...]
    values: tuple[tuple[str, tuple], ...]  #: (field, values) for every field in CELL_PARAMS
    runs: int

    def cells(self) -> list[Cell]:
        names = [name for name, _ in self.values]
        out = []
        for map_ in self.maps:
            for combo in itertools.product(*(vals for _, vals in self.values)):
                out.append(Cell(map_, tuple(zip(names, combo))))
        return out

    def tasks(self) -> list[tuple[int, int]]:
        """(cell index, seed) of every run, in grid order."""
        return [(i, seed) for i in range(len(self.cells())) for seed in range(self.runs)]

    def swept(self) -> list[str]:
        """Parameters with more than one value (``map`` first if several maps)."""
        out = ["map"] if len(self.maps) > 1 else []
        return out + [name for name, vals in self.values if len(vals) > 1]

    def fixed_values(self) -> dict[str, object]:
        """Parameters with one value in this grid, and that value."""
        return {name: vals[0] for name, vals in self.values if len(vals) == 1}


def build_grid(maps: Sequence[str], values: Mapping[str, Sequence], runs: int) -> Grid:
    """Check every value on its own (clear messages naming the option) and build the grid.

    ``values`` maps a ``SimConfig`` field to its values; fields left out keep
    the default. Repeated values are dropped, the order given is kept.
    """
    if not isinstance(runs, int) or isinstance(runs, bool) or runs < 1:
        raise CslamError(f"--runs must be a whole number of at least 1, got {runs!r}")
    if not maps:
        raise CslamError("--maps needs at least one map name or path")
    for name in values:
        if name in FIXED:
            raise CslamError(f"{name} cannot be swept (maps have --maps; seeds are 0..runs-1)")
        if name not in CELL_PARAMS:
            raise CslamError(f"unknown parameter {name!r}; choose from {', '.join(CELL_PARAMS)}")
    swept = []
    for name in CELL_PARAMS:
        given = values.get(name)
        if given is None:
            swept.append((name, (getattr(DEFAULT, name),)))
            continue
        if len(given) == 0:
            raise CslamError(f"{option_of(name)} needs at least one value")
        checked = []
        base = DEFAULT.replace(merge_guard=True) if name == "guard_overlap" else DEFAULT
        for value in given:
            try:
                normal = getattr(base.replace(**{name: value}), name)
            except ConfigError as err:
                option = option_of(name)
                given_as = f"{option}{'' if option.endswith('=') else ' '}{fmt_value(value)}"
                raise CslamError(f"{given_as}: {err}") from None
            if normal not in checked:
                checked.append(normal)
        swept.append((name, tuple(checked)))
    chosen = dict(swept)
    if chosen["guard_overlap"] != (DEFAULT.guard_overlap,) and False in chosen["merge_guard"]:
        raise CslamError(
            "--set guard_overlap works with --merge-guard on only (it sets the guard's rule)"
        )
    _check_size(maps, swept, runs)
    _check_map_names(maps)
    return Grid(tuple(dict.fromkeys(str(m) for m in maps)), tuple(swept), runs)


#: most runs one sweep may hold: its task list and run keys stay in memory (about
#: 600 B a run, 60 MB here), 130 times the thesis's largest table (750 runs)
MAX_RUNS = 100_000


def _check_size(maps: Sequence[str], swept: Sequence[tuple[str, tuple]], runs: int) -> None:
    """Refuse a grid too large to hold, before building it (``--runs 100000000``)."""
    cells = len(dict.fromkeys(str(m) for m in maps))
    for _, vals in swept:
        cells *= len(vals)
    if cells * runs > MAX_RUNS:
        raise CslamError(
            f"the grid has {cells:,} cells x {runs:,} runs = {cells * runs:,} runs; "
            f"at most {MAX_RUNS:,} in one sweep: split it (fewer maps or values per sweep, "
            "each with its own --out)"
        )


def _check_map_names(maps: Sequence[str]) -> None:
    """A map name is a column of results.csv, one physical line per row: no line breaks."""
    for spec in maps:
        if any(ch in str(spec) for ch in "\r\n\x00"):
            raise CslamError(f"--maps {str(spec)!r}: a map name or path cannot hold a line break")


def option_of(name: str) -> str:
    return OPTION.get(name, f"--set {name}=")


def load_worlds(maps: Iterable[str], keep_markers: bool = False) -> dict[str, WorldMap]:
    """Load each map once. Start markers are dropped unless ``keep_markers``.

    The thesis's experiments start the robots on random distinct cells; a
    map's fixed start markers would make all runs of a cell start alike.
    """
    from ..core.mapfile import load_map, resolve_map

    worlds = {}
    for spec in maps:
        try:
            world = load_map(resolve_map(spec))
        except MapError as err:
            if err.line == 0:  # missing or unreadable: name the option, not a line
                raise CslamError(f"--maps {spec}: {err.problem}") from None
            raise
        worlds[spec] = world if keep_markers else WorldMap(world.free, world.name)
    return worlds


def check_cells(cells: Iterable[Cell], worlds: Mapping[str, WorldMap]) -> None:
    """Refuse a cell no run could use (more robots than free cells, ...) before starting."""
    for cell in cells:
        try:
            cell.config(worlds[cell.map], 0).load_world()
        except ConfigError as err:
            raise CslamError(f"{cell.label(['map', 'robots'])}: {err}") from None


def fmt_value(value: object) -> str:
    """How a parameter value reads in a message, a label and the CSV (``80.0`` -> ``80``)."""
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value)


def parse_value(name: str, text: str) -> object:
    """Read one ``--set`` value with the type of the field's default (``none`` is None)."""
    default = getattr(DEFAULT, name)
    text = text.strip()
    if text.lower() == "none":
        return None
    if isinstance(default, bool):
        if text.lower() in ("true", "yes", "on", "1"):
            return True
        if text.lower() in ("false", "no", "off", "0"):
            return False
        raise CslamError(f"--set {name}={text}: expected true or false")
    kinds = {int: (int,), float: (float,), type(None): (int, float)}.get(type(default), ())
    for kind in kinds:
        try:
            return kind(text)
        except ValueError:
            continue
    if default is not None and kinds:
        wanted = "a whole number" if kinds == (int,) else "a number"
        raise CslamError(f"--set {name}={text}: expected {wanted}")
    return text
