"""Write the shipped maps in ``maps/`` from fixed seeds, so they can be rebuilt and checked.

python tools/make_maps.py           # (re)write every map
python tools/make_maps.py --check   # exit 1 if a shipped map differs from its recipe
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cslam_game.core.mapfile import (  # noqa: E402
    format_map,
    format_movingai,
    generate_map,
    maps_dir,
)
from cslam_game.core.world import WorldMap  # noqa: E402


@dataclass(frozen=True)
class Recipe:
    name: str
    size: int
    free: int
    seed: int
    rooms: int = 0
    about: str = "a maze like the thesis's Figure 5.1 maps (which have 90-120 free cells)"
    suffix: str = ".txt"  # ".map": the Moving AI format (no header lines there)


RECIPES = (
    Recipe("map1", 15, 96, 101),
    Recipe("map2", 17, 104, 202),
    Recipe("map3", 17, 112, 303),
    Recipe("map4", 19, 108, 404),
    Recipe("map5", 21, 118, 505),
    Recipe("maze61", 61, 1600, 6161, about="a large maze"),
    Recipe("maze121", 121, 6400, 121121, about="a very large maze"),
    Recipe("rooms1", 21, 170, 7001, rooms=3, about="alleys joining open rectangular rooms"),
    Recipe("rooms2", 29, 330, 7002, rooms=5, about="alleys joining open rectangular rooms"),
    Recipe("markers_demo", 9, 30, 9, about="a small demo map with fixed start cells"),
    Recipe("rooms3", 33, 500, 7003, rooms=8, suffix=".map"),  # a Moving AI example
)


def build(recipe: Recipe) -> WorldMap:
    """The recipe's world; the demo also gets start markers on three spread-out free cells."""
    world = generate_map(recipe.size, recipe.free, recipe.seed, rooms=recipe.rooms)
    markers = {}
    if recipe.name == "markers_demo":
        cells = world.free_list()
        markers = {1: cells[0], 2: cells[len(cells) // 2], 3: cells[-1]}
    return WorldMap(free=world.free, name=recipe.name, markers=markers)


def text(recipe: Recipe, world: WorldMap) -> str:
    """File text: a ``;`` header saying what the map is and how it was made, then the grid
    (a Moving AI file is just its own header and grid)."""
    if recipe.suffix == ".map":
        return format_movingai(world)
    f = world.free
    edges = int((f[1:] & f[:-1]).sum() + (f[:, 1:] & f[:, :-1]).sum())
    p = np.pad(f, 1).astype(int)
    ends = int((f & (p[:-2, 1:-1] + p[2:, 1:-1] + p[1:-1, :-2] + p[1:-1, 2:] == 1)).sum())
    h, w = f.shape
    call = f"generate_map({recipe.size}, free={recipe.free}, seed={recipe.seed}"
    call += f", rooms={recipe.rooms})" if recipe.rooms else ")"
    alleys = "yes" if world.alleys_only() else "no"
    header = [
        f"{recipe.name}: {h}x{w}, {world.free_cells} free cells, alleys only: {alleys}, "
        f"independent loops: {edges - world.free_cells + 1}, dead ends: {ends}",
        recipe.about,
        f"made by tools/make_maps.py: {call}",
    ]
    if world.markers:
        header.append("digits 1-3 are the fixed start cells of robots 1-3")
    return "".join(f"; {line}\n" for line in header) + format_map(world)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare, do not write")
    parser.add_argument("--out", type=Path, default=maps_dir(), help="folder (default: maps/)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    stale = []
    for recipe in RECIPES:
        path = args.out / f"{recipe.name}{recipe.suffix}"
        wanted = text(recipe, build(recipe))
        if args.check:
            if not path.is_file() or path.read_text(encoding="utf-8") != wanted:
                stale.append(path.name)
        else:
            path.write_text(wanted, encoding="utf-8", newline="\n")
            print(f"wrote {path}")
    if stale:
        print(f"differ from their recipe: {', '.join(stale)}", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
