"""Targets and undone merges on screen: what the pixels and the log lines mean."""

from __future__ import annotations

import numpy as np
import pygame
from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.ui import palette, render
from cslam_game.ui.layout import map_box
from tests.helpers import force_wrong_merge


def pixels(surface: pygame.Surface) -> np.ndarray:
    """(height, width, 3) uint8."""
    return pygame.surfarray.array3d(surface).swapaxes(0, 1)


def corner(screen: np.ndarray, top_left: tuple[int, int], cell: tuple[int, int], tile: int):
    """Colour just inside the top-left corner of array ``cell``, picture placed at ``top_left``."""
    return tuple(screen[top_left[1] + cell[0] * tile + 1, top_left[0] + cell[1] * tile + 1])


def expected_colours(robots) -> dict[tuple[int, int], tuple]:
    """Cell -> colour of the bracket drawn last there (robots are drawn in index order)."""
    return {cell: palette.robot_colour(index) for index, cell in robots}


def stepped_app(config: SimConfig, steps: int, size=(1280, 800)):
    app = scenes.headless_app(config, size)
    for _ in range(steps):
        app.runner.request(1)
        app.update(0.05)
    app.flashes.clear()  # no window outlines over the tiles
    return app


def test_draw_target_marks_the_corners_and_leaves_the_middle():
    surface = pygame.Surface((60, 60))
    surface.fill(palette.YELLOW)
    render.draw_target(surface, (1, 1), 20, palette.robot_colour(2))
    img = pixels(surface)
    for y, x in ((21, 21), (21, 38), (38, 21), (38, 38)):
        assert tuple(img[y, x]) == palette.robot_colour(2)
    assert tuple(img[30, 30]) == palette.YELLOW
    assert tuple(img[5, 5]) == palette.YELLOW  # nothing spills into the next tile


def test_snapshot_copies_each_robots_target():
    app = stepped_app(SimConfig(map="map1", robots=5, seed=2, strategy="coordinated"), 12)
    try:
        for view, robot in zip(app.snapshot.robots, app.runner.sim.robots):
            assert view.target == robot.target
    finally:
        app.close()


def test_coordinated_targets_show_on_panels_and_true_map_in_each_robots_colour():
    app = stepped_app(SimConfig(map="map1", robots=5, seed=1, strategy="coordinated"), 31)
    try:
        screen = pixels(app.draw())
        shot = app.snapshot
        assert shot.wrong_merges == 0  # so the group frame sits on the key robot's start
        entries = app.entries(shot)
        cells, tile = app.panel_geometry(app.layout.panels, entries)
        assert tile >= 10  # brackets in tile corners, clear of discs
        shared = False
        for entry, cell in zip(entries, cells):
            if entry.ghost is not None:
                continue
            view = entry.view
            h, w = view.grid.shape
            picture = pygame.Rect(0, 0, w * tile, h * tile)
            picture.center = map_box(cell).center
            aiming = [
                (i, (t[0] + view.origin[0], t[1] + view.origin[1]))
                for i in view.members
                if (t := shot.robots[i].target) is not None and t != shot.robots[i].frame_pos
            ]
            for at, colour in expected_colours(aiming).items():
                assert corner(screen, picture.topleft, at, tile) == colour, (view.members, at)
            shared |= len(aiming) >= 2 and len({a for _, a in aiming}) == len(aiming)
        assert shared, "a merged group whose robots head for distinct fields"
        rect, ttile = app.true_map_geometry()
        aiming = []
        for view in shot.groups:
            key_start = shot.robots[view.key].start
            for i in view.members:
                robot = shot.robots[i]
                if robot.target is not None and robot.target != robot.frame_pos:
                    t = robot.target
                    aiming.append((i, (key_start[0] + t[0], key_start[1] + t[1])))
        assert aiming
        for at, colour in expected_colours(sorted(aiming)).items():
            assert corner(screen, rect.topleft, at, ttile) == colour, at
    finally:
        app.close()


def test_an_undone_merge_gives_exactly_one_log_line_and_shows_in_the_status():
    app = scenes.headless_app(SimConfig(map="map1", robots=2, seed=3, merge_guard=True, ap=100))
    try:
        force_wrong_merge(app.runner.sim)
        for _ in range(200):
            if app.snapshot.undone:
                break
            app.runner.request(1)
            app.update(0.05)
        assert app.snapshot.undone == tuple(app.runner.sim.undone)
        ((index, step),) = app.snapshot.undone
        for _ in range(5):  # later frames add nothing
            app.runner.request(1)
            app.update(0.05)
        rec = app.runner.sim.merges[index]
        lines = [(line, colour) for line, colour in app.log if "undone" in line]
        expected = f"step {step}: merge of 1 + 2 (step {rec.step}) undone"
        assert lines == [(expected, palette.MATCH_WRONG)]
        status = app.status()
        assert status.guard and status.undone == 1
        app.draw()  # status bar and legend draw with the guard on
        app.restart()
        app.update(0.05)
        assert app.snapshot.undone == () and app.status().undone == 0
        assert sum("undone" in line for line, _ in app.log) == 1  # the old run's line only
    finally:
        app.close()


def test_without_the_guard_the_status_says_nothing_of_it():
    app = stepped_app(SimConfig(map="map1", robots=3, seed=1), 3)
    try:
        assert not app.status().guard and not app.snapshot.guard
    finally:
        app.close()
