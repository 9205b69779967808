"""Layout at 640x400, 1280x800, 1920x1080 and 2560x1440: no overlapping regions, widgets in
their column above the status bar, every text inside a region, text growing with the window."""

from __future__ import annotations

import pygame
import pytest
from golden import scenes
from golden.scenes import drawn_texts, stepped_app

from cslam_game.config import SimConfig
from cslam_game.ui import hud, layout

SIZES = [(640, 400), (1280, 800), (1920, 1080), (2560, 1440)]
CONFIG = SimConfig(map="map1", robots=16, seed=0)


@pytest.mark.parametrize("size", SIZES)
def test_regions_do_not_overlap_and_text_stays_inside(size):
    app = stepped_app(CONFIG, 60, size)
    try:
        lay = app.layout
        texts = [rect for _, rect in drawn_texts(app, screen_only=True)]
        settings = pygame.Rect(0, 0, lay.sidebar.width, app.panel.bottom)
        regions = {
            "settings": settings,
            "legend": app.legend_rect,
            "log": app.log_rect,
            "true map": lay.true_map,
            "panels": lay.panels,
            "status": lay.status,
        }
        shown = {k: r for k, r in regions.items() if r.width and r.height}
        names = list(shown)
        for i, a in enumerate(names):
            assert pygame.Rect((0, 0), size).contains(shown[a]), a
            for b in names[i + 1 :]:
                assert not shown[a].colliderect(shown[b]), f"{a} overlaps {b} at {size}"
        assert settings.bottom <= lay.status.y  # the column never runs into the status bar
        widgets = [*app.panel.widgets.values(), *app.panel.labels.values(), app.panel.apply]
        for widget in widgets:
            assert settings.contains(widget.rect), (widget, size)
        boxes = list(shown.values())
        for rect in texts:
            assert any(box.contains(rect) for box in boxes), f"text at {rect} outside, {size}"
        log_lines = [r for r in texts if app.log_rect.contains(r)]
        if app.log_rect.height:
            assert log_lines and all(r.right <= app.log_rect.right for r in log_lines)
    finally:
        app.close()


def test_text_and_widgets_grow_with_the_window():
    heights = {}
    for size in ((1280, 800), (2560, 1440)):
        app = stepped_app(CONFIG, 60, size)
        try:
            heights[size] = (app.text.line(hud.SMALL), app.panel.row_h, app.layout.status.height)
        finally:
            app.close()
    small, big = heights[(1280, 800)], heights[(2560, 1440)]
    assert all(b >= 1.6 * s for s, b in zip(small, big))  # 1440 / 800 = 1.8
    assert layout.ui_scale((2560, 1440)) == 1.8


def test_long_log_lines_wrap_instead_of_being_cut():
    app = stepped_app(CONFIG, 60, (1280, 800))
    try:
        long = "step 99: 1,2,3,4,5,6,7,8 + 9,10,11,12,13,14,15,16 at 100 %: refused, 85 cells"
        app.add_log(long)
        joined = " ".join(t.strip() for t, _ in drawn_texts(app))
        assert long in joined and "…" not in joined.split("step 99")[1]
    finally:
        app.close()


@pytest.mark.parametrize("size", [(640, 400), (1280, 800)])
def test_the_step_0_hint_never_covers_the_error_banner(size):
    app = scenes.headless_app(SimConfig(map="map1", robots=3), size)
    try:
        app.autoplay, app.paused = True, True  # as in the window: the hint shows at step 0
        app.update(0.0)
        rect, tile = app.true_map_geometry()
        app.click((rect.x + 1, rect.y + 1))  # cell 0,0 is a wall: an error banner
        assert app.banner.error and "wall" in app.banner.message
        boxes = []
        original = hud.draw_hint

        def spy(*args, **kwargs):
            boxes.append(original(*args, **kwargs))
            return boxes[-1]

        hud.draw_hint = spy
        try:
            app.draw()
        finally:
            hud.draw_hint = original
        assert app.show_hint and boxes
        assert not boxes[0].colliderect(app.banner_rect(app.layout))
    finally:
        app.close()


def test_the_wheel_zooms_the_true_map_and_a_drag_pans_it_within_its_area():
    app = scenes.headless_app(SimConfig(map="maze121", robots=4, seed=0), (1280, 800))
    try:
        area = app.layout.true_map
        rect, tile = app.true_map_geometry()
        centre = area.center
        cell = ((centre[1] - rect.y) // tile, (centre[0] - rect.x) // tile)
        app.wheel(centre, 1)
        app.wheel(centre, 1)
        zoomed, ztile = app.true_map_geometry()
        assert app.zoom == 3 and ztile == 3 * tile
        # the cell under the mouse stays under it
        assert ((centre[1] - zoomed.y) // ztile, (centre[0] - zoomed.x) // ztile) == cell
        assert zoomed.contains(area)  # larger than its area: it covers it
        app.drag(centre, (10_000, 10_000))  # far right and down: stops at the map's corner
        moved, _ = app.true_map_geometry()
        assert moved.topleft == area.topleft
        app.draw()  # draws clipped to its area
        for _ in range(5):
            app.wheel(centre, -1)
        assert app.zoom == 1 and app.true_map_geometry() == (rect, tile)
    finally:
        app.close()


def test_small_panels_still_name_their_robots():
    """With 60 robots the panels are too narrow for "robot 42": the number shows, not "robot…"."""
    app = stepped_app(SimConfig(map="maze61", robots=60, seed=0), 1, (1280, 800))
    try:
        texts = {t.strip() for t, _ in drawn_texts(app)}
        alone = [g.members[0] + 1 for g in app.snapshot.groups if len(g.members) == 1]
        assert len(alone) > 40
        assert all(f"robot {k}" in texts or str(k) in texts for k in alone)
        assert not any(t.startswith("robot") and t.endswith("…") for t in texts)
    finally:
        app.close()
