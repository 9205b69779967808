"""What is drawn: panels exactly as goldens, the window within a tolerance, what pixels mean."""

from __future__ import annotations

import numpy as np
import pygame
import pytest
from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.core.local_map import YELLOW
from cslam_game.ui import hud, palette, render, sprites
from cslam_game.ui.app import App
from cslam_game.ui.snapshot import MapView


def pixels(surface: pygame.Surface) -> np.ndarray:
    """(height, width, 3) uint8."""
    return pygame.surfarray.array3d(surface).swapaxes(0, 1)


def load(path) -> np.ndarray:
    return pixels(pygame.image.load(str(path)))


@pytest.mark.parametrize("tile", scenes.PANEL_TILES)
def test_panel_matches_its_golden_exactly(tile):
    drawn = pixels(scenes.render_panel(tile))
    golden = load(scenes.panel_path(tile))
    assert drawn.shape == golden.shape
    assert np.array_equal(drawn, golden), "run tools/make_goldens.py and look at the PNGs"


def test_window_matches_its_golden_within_a_tolerance():
    """The sidebar is left out: its widgets come from SimConfig's fields and grow with them."""
    app, surface = scenes.render_window()
    try:
        drawn = pixels(surface).astype(int)
        golden = load(scenes.window_path()).astype(int)
        assert drawn.shape == golden.shape
        main = np.s_[:, 250:]
        diff = np.abs(drawn[main] - golden[main]).max(axis=2)
        assert (diff > 40).mean() < 0.01, "more than 1% of the pixels changed"
        assert diff.mean() < 2.0
    finally:
        app.close()


def test_golden_scene_shows_a_merge():
    app, surface = scenes.render_window()
    try:
        assert app.flashes and app.flashes[0].event.record.correct
        assert any(e.ghost for e in app.entries(app.snapshot))
        rect, tile = app.true_map_geometry()
        rec = app.flashes[0].event.record
        start = app.snapshot.robots[rec.robots[0] - 1].start
        top_left = (
            rect.y + (rec.window_a[0] + start[0]) * tile,
            rect.x + (rec.window_a[1] + start[1]) * tile,
        )
        # the outline runs just outside the window's top edge, in the "correct" colour
        y, x = top_left[0] - 1, top_left[1] + tile
        assert tuple(pixels(surface)[y, x]) == palette.MATCH_OK
    finally:
        app.close()


def panel_yellow_tiles(surface: pygame.Surface, view: MapView, tile: int) -> int:
    img = pixels(surface)
    h, w = view.grid.shape
    centres = img[tile // 2 : h * tile : tile, tile // 2 : w * tile : tile]
    return int(np.all(centres == palette.YELLOW, axis=2).sum())


@pytest.mark.parametrize("steps", [0, 5, 20])
def test_pixel_meaning_robots_and_yellow_fields(steps):
    app = scenes.headless_app(SimConfig(map="map1", robots=5, seed=2))
    try:
        for _ in range(steps):
            app.runner.request(1)
            app.update(0.05)
        app.flashes.clear()  # no window outlines over tile centres
        screen = pixels(app.draw())
        shot = app.snapshot
        rect, tile = app.true_map_geometry()
        cells = [r.pos for r in shot.robots]
        for robot in shot.robots:
            if (
                cells.count(robot.pos) > 1
                and cells[::-1].index(robot.pos) != len(cells) - 1 - robot.index
            ):
                continue  # another robot on the cell is drawn over it
            x, y = render.cell_centre(robot.pos, tile)
            assert tuple(screen[rect.y + y, rect.x + x]) == palette.robot_colour(robot.index)
        # yellow fields: the painters' pictures, and the same cells on screen
        entries = app.entries(shot)
        cells_, ptile = app.panel_geometry(app.layout.panels, entries)
        drawn = 0
        for entry, cell in zip(entries, cells_):
            picture = app.painters[("live", entry.view.uid)].surface
            assert panel_yellow_tiles(picture, entry.view, ptile) == entry.view.yellow
            box = picture.get_rect(center=app_map_box(cell).center)
            on_screen = pygame.Surface(box.size)
            on_screen.blit(app.screen, (0, 0), box)
            drawn += panel_yellow_tiles(on_screen, entry.view, ptile)
        assert drawn == sum(g.map.yellow for g in app.runner.sim.groups)
    finally:
        app.close()


def app_map_box(cell):
    from cslam_game.ui.layout import map_box

    return map_box(cell)


def test_painter_repaints_only_changed_cells_and_equals_a_full_paint():
    tiles = render.TileCache()
    grid = scenes.panel_grid()
    painter = render.MapPainter(tiles)
    painter.paint(MapView(grid, (0, 0), 1, 1, (0,)), 12)
    assert painter.repainted == grid.size
    changed = grid.copy()
    changed[1, 1] = 5
    changed[5, 7] = YELLOW
    surface = painter.paint(MapView(changed, (0, 0), 1, 2, (0,)), 12)
    assert painter.repainted == 2
    fresh = render.paint_grid(changed, 12, tiles)
    assert np.array_equal(pixels(surface), pixels(fresh))
    painter.paint(MapView(changed, (0, 0), 1, 2, (0,)), 12)
    assert painter.repainted == 0


def test_small_tiles_are_flat_colours_and_large_ones_show_the_value():
    tiles = render.TileCache()
    small = pixels(tiles.tile(YELLOW, 6))
    assert np.all(small == palette.YELLOW)
    big = pixels(tiles.tile(7, 24))
    assert (np.all(big == palette.VALUE_INK, axis=2)).any()  # the digit's ink
    assert not np.array_equal(pixels(tiles.tile(7, 24)), pixels(tiles.tile(8, 24)))


def test_assets_on_disk_are_what_the_script_draws():
    for code in sprites.codes():
        on_disk = load(sprites.assets_dir() / sprites.sprite_name(code))
        assert np.array_equal(on_disk, pixels(sprites.draw_sprite(code))), (
            "run tools/make_assets.py"
        )


def test_missing_assets_are_drawn_in_memory(tmp_path):
    loaded = sprites.load_sprites(tmp_path)
    assert set(loaded) == set(sprites.codes())
    assert np.array_equal(pixels(loaded[3]), pixels(sprites.draw_sprite(3)))


def test_big_map_with_16_robots_draws_and_marks_every_robot():
    app = App(SimConfig(map="maze121", robots=16, seed=1), (1280, 800), resizable=False)
    try:
        app.autoplay = False
        for _ in range(3):
            app.runner.request(1)
            app.update(0.1)
        screen = pixels(app.draw())
        rect, tile = app.true_map_geometry()
        assert tile >= 3
        for robot in app.snapshot.robots:
            x, y = render.cell_centre(robot.pos, tile)
            assert tuple(screen[rect.y + y, rect.x + x]) == palette.robot_colour(robot.index)
        assert len(app.entries(app.snapshot)) == len(app.snapshot.groups)
    finally:
        app.close()


def test_robots_sharing_a_cell_show_how_many_they_are():
    """Robots 1 and 2 start on one cell: robot 2 (drawn on top) keeps its number chip in its
    colour, and a dark "×2" badge with a light edge joins it on the right; robot 3's cell,
    alone, has its number and no badge."""
    world = scenes.world()
    free = world.free_list()
    config = SimConfig(map=world, robots=3, starts=(free[0], free[0], free[-1]))
    app = App(config, (900, 600), resizable=False)
    try:
        image = pixels(app.draw())
        rect, tile = app.true_map_geometry()
        radius = max(4, int(tile * 0.4))

        def chip(index: int) -> pygame.Rect:  # where draw_robot_number puts the label
            label = app.text.render(str(index + 1), hud.SMALL)
            cx, cy = render.cell_centre(app.snapshot.robots[index].pos, tile)
            return label.get_rect(bottomleft=(rect.x + cx + radius - 1, rect.y + cy - radius + 3))

        def share(box: pygame.Rect, colour) -> float:
            area = image[box.top : box.bottom, box.left : box.right]
            return float(np.all(area == colour, axis=2).mean())

        for index in (1, 2):  # the number chips show, in the robots' colours
            assert share(chip(index), palette.robot_colour(index)) > 0.3
        for index, badge in ((1, True), (2, False)):
            box = chip(index)
            right = pygame.Rect(box.right + 2, box.top - 1, 3 * box.width, box.height + 2)
            assert (share(right, palette.TEXT) > 0.05) == badge, index  # the light edge
            assert (share(right, palette.OUTLINE) > 0.3) == badge, index  # the dark chip
        assert render.count_text(2) == "×2"
    finally:
        app.close()


def test_a_window_off_the_true_map_is_not_drawn_in_the_margin():
    """A wrong merge can place its window off the true map: it is cut at the map's edge."""
    from types import SimpleNamespace

    app = App(scenes.window_config(), (900, 600), resizable=False)
    try:
        area = app.layout.true_map
        rect, tile = app.true_map_geometry()

        def true_map(flashes) -> np.ndarray:
            surface = pygame.Surface(app.screen.get_size())
            app.true_view.draw(surface, area, app.snapshot, flashes)
            return pixels(surface)

        wrong = SimpleNamespace(
            record=SimpleNamespace(correct=False), true_windows=lambda ws: [(-3, 0)]
        )
        clean, drawn = true_map([]), true_map([wrong])
        # the window spans rows -3 .. ws - 4: above the map, then its first rows
        margin = (slice(rect.y - 2 * tile, rect.y), slice(rect.x, rect.x + 3 * tile))
        inside = (slice(rect.y, rect.y + tile), slice(rect.x, rect.x + 3 * tile))
        assert rect.y - 2 * tile >= area.y  # there is a margin above the map
        assert np.array_equal(drawn[margin], clean[margin])  # nothing over the margin
        assert not np.array_equal(drawn[inside], clean[inside])  # the window's corner shows
    finally:
        app.close()
