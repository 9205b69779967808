"""The scenes behind the golden PNGs: used by the tests and by ``tools/make_goldens.py``.

Change a scene only together with its goldens (run the script and look at the PNGs).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cslam_game.config import SimConfig
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW
from cslam_game.core.world import WorldMap

HERE = Path(__file__).resolve().parent
PANEL_TILES = (
    6,
    12,
    24,
    32,
)  #: flat fills below 10 px, scaled sprites above, the sprite size itself
WINDOW_SIZE = (1000, 640)
WINDOW_STEPS = 9  #: a merge happened on step 9: its windows are highlighted

_MAZE = [
    "###############",
    "#.....#.......#",
    "#.###.#.#####.#",
    "#.#...#.....#.#",
    "#.#.#######.#.#",
    "#...#.....#...#",
    "###.#.###.###.#",
    "#...#...#.....#",
    "#.#####.#####.#",
    "#.....#.#.....#",
    "#.###.#.#.###.#",
    "#...#...#...#.#",
    "###.#######.#.#",
    "#.............#",
    "###############",
]


def panel_grid() -> np.ndarray:
    """A 6 x 8 local map holding every code: unknown, wall, yellow and values 0-15."""
    grid = np.full((6, 8), UNKNOWN, dtype=np.int8)
    grid[0, :] = WALL
    grid[1, 1:7] = [YELLOW, 0, 1, 2, 3, YELLOW]
    grid[2, 1:7] = [4, 5, 6, 7, 8, 9]
    grid[3, 1:7] = [10, 11, 12, 13, 14, 15]
    grid[4, 0:8] = WALL
    grid[5, 2:5] = YELLOW
    return grid


def panel_path(tile: int) -> Path:
    return HERE / f"panel_tile{tile}.png"


def world() -> WorldMap:
    free = np.array([[ch == "." for ch in row] for row in _MAZE], dtype=bool)
    return WorldMap(free=free, name="golden15")


def window_config() -> SimConfig:
    return SimConfig(map=world(), robots=3, ws=4, ap=75, seed=4)


def window_path() -> Path:
    return HERE / "window.png"


def render_panel(tile: int):
    """The panel picture of ``panel_grid()`` at ``tile`` pixels a cell."""
    from cslam_game.ui.render import MapPainter, TileCache
    from cslam_game.ui.snapshot import MapView

    view = MapView(panel_grid(), (2, 3), uid=1, version=1, members=(0,))
    return MapPainter(TileCache()).paint(view, tile)


def headless_app(config: SimConfig, size=WINDOW_SIZE):
    """An App stepped by the caller, as ``--headless`` uses it."""
    from cslam_game.ui.app import App

    app = App(config, size, resizable=False)
    app.autoplay, app.paused = False, False
    return app


def stepped_app(config: SimConfig, steps: int, size=WINDOW_SIZE):
    """A paused App after ``steps`` single steps, each followed by a frame's update."""
    app = headless_app(config, size)
    app.paused = True
    app.update(0.0)
    for _ in range(steps):
        app.step_once()
        app.update(0.3)
    return app


def drawn_texts(app, screen_only: bool = False) -> list[tuple[str, object]]:
    """Draw the window once and return every text the game drew (not the widgets) with
    its rectangle; ``screen_only``: only what went straight onto the window."""
    from cslam_game.ui import hud

    drawn = []
    original = app.text.draw

    def draw(target, text, pos, size=hud.NORMAL, colour=(0, 0, 0)):
        rect = original(target, text, pos, size, colour)
        if not screen_only or target is app.screen:
            drawn.append((text, rect))
        return rect

    app.text.draw = draw
    try:
        app.draw()
    finally:
        app.text.draw = original
    return drawn


def render_window(steps: int = WINDOW_STEPS):
    """The whole window after ``steps`` steps of ``window_config()``, drawn headless."""
    from cslam_game.ui.modes import RECORD_DT

    app = headless_app(window_config())
    app.update(0.0)
    for _ in range(steps):
        app.runner.request(1)
        app.update(RECORD_DT)
    return app, app.draw()
