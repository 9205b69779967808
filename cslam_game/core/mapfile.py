"""Map files and true maps, one import for callers (SPEC "World", "Map files",
"Moving AI maps").

Each job lives in its own module; this one gathers their public names:
``maptext`` (our format), ``movingai`` (``*.map``), ``mapio`` (reading and
writing files of either format), ``mapfind`` (the maps folder and names),
``mapcheck`` (what makes a map usable), ``mapgen`` and ``maprooms`` (the
generator), ``mapperfect`` (perfect mazes). No pygame here.
"""

from __future__ import annotations

from .mapcheck import (
    components,
    has_cycle,
    has_dead_end,
    largest_region,
    validate_world,
)
from .mapfind import list_maps, maps_dir, resolve_map
from .mapgen import MAX_SIDE, capacity, generate_map
from .mapio import check_out, format_for, is_movingai, load_map, open_map, read_map_grid, write_map
from .mapperfect import perfect_maze
from .maptext import FREE, WALL, format_map, parse_map
from .movingai import format_movingai, parse_movingai

__all__ = [
    "FREE",
    "MAX_SIDE",
    "WALL",
    "capacity",
    "check_out",
    "components",
    "format_for",
    "format_map",
    "format_movingai",
    "generate_map",
    "has_cycle",
    "has_dead_end",
    "is_movingai",
    "largest_region",
    "list_maps",
    "load_map",
    "maps_dir",
    "open_map",
    "parse_map",
    "parse_movingai",
    "perfect_maze",
    "read_map_grid",
    "resolve_map",
    "validate_world",
    "write_map",
]
