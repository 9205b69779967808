"""Readability at 1280x800 and 1920x1080: legend text size and marks, robot number ink,
the comm link's look, timeline tick width."""

from __future__ import annotations

import numpy as np
import pygame
import pytest
from golden.scenes import drawn_texts, stepped_app

from cslam_game.config import SimConfig
from cslam_game.ui import hud, legend, palette, render
from cslam_game.ui.timeline import MERGE, REFUSAL, UNDO, Event


def pixels(surface: pygame.Surface) -> np.ndarray:
    return pygame.surfarray.array3d(surface).swapaxes(0, 1)


def contrast(a, b) -> float:
    la, lb = sorted((palette.luminance(a), palette.luminance(b)), reverse=True)
    return (la + 0.05) / (lb + 0.05)


@pytest.mark.parametrize("size", [(1280, 800), (1920, 1080)])
@pytest.mark.parametrize("robots", [5, 16])
def test_the_legend_is_drawn_larger_than_the_log_and_nothing_in_it_is_cut(size, robots):
    app = stepped_app(SimConfig(map="map1", robots=robots, seed=0), 5, size)
    try:
        texts = drawn_texts(app, screen_only=True)
        box = app.legend_rect
        assert box.height, "the legend is shown"
        assert app.legend_size >= 20  # 1.25 to 1.5 times the log's 16
        if robots == 5:
            assert app.legend_size == legend.SIZES[0]
        labels = [t for t, r in texts if box.contains(r) and t != "legend"]
        wanted = [label for row in legend.ROWS for _, _, label in row]
        assert labels == wanted  # every meaning, none cut with an ellipsis
        assert app.text.line(app.legend_size) >= 1.3 * app.text.line(hud.SMALL)
        assert app.log_rect.height >= hud.log_height(app.text, 5)  # a title and five lines
    finally:
        app.close()


def test_legend_marks_look_as_on_the_maps():
    """Window swatches are hollow frames (not white squares, as "visited" is); the conflict
    swatch has its slash, so it is not the wrong merge's red; the link has its dark edge."""
    app = stepped_app(SimConfig(map="map1", robots=5, seed=0), 1, (1280, 800))
    try:
        image = pixels(app.draw())
        placed, _ = legend.place(app.text, app.legend_rect, 5, app.legend_size)
        by_kind = {}
        for item in placed:
            by_kind.setdefault((item.kind, str(item.value)), item.box)
        for colour in (palette.MATCH_OK, palette.MATCH_WRONG):
            box = by_kind[(legend.WINDOW, str(colour))]
            assert tuple(image[box.centery, box.centerx]) == palette.BACKGROUND  # hollow
            ring = image[box.top : box.bottom, box.left : box.right]
            assert np.all(ring == colour, axis=2).sum() >= 2 * box.width
        box = by_kind[(legend.CONFLICT, str(palette.REFUSED))]
        slash = [  # the line from the bottom-left corner to the top-right one
            any(tuple(image[box.bottom - k - d, box.left + k]) == palette.REFUSED for d in (0, 1))
            for k in range(1, box.width - 1)
        ]
        assert all(slash)
        box = by_kind[(legend.LINK, str(palette.COMM_LINK))]
        area = image[box.top : box.bottom, box.left : box.right]
        assert np.all(area == palette.COMM_LINK, axis=2).any()
        assert np.all(area == palette.OUTLINE, axis=2).any()
    finally:
        app.close()


def test_robot_numbers_take_white_or_black_ink_by_their_chips_luminance():
    assert palette.ink_on(palette.robot_colour(11)) == palette.INK_LIGHT  # 12 maroon
    assert palette.ink_on(palette.robot_colour(2)) == palette.INK_LIGHT  # 3 blue
    assert palette.ink_on(palette.robot_colour(14)) == palette.OUTLINE  # 15 olive
    assert palette.ink_on(palette.robot_colour(12)) == palette.OUTLINE  # 13 mint
    for colour in palette.ROBOTS:
        assert contrast(colour, palette.ink_on(colour)) >= 4.5, colour


def test_a_robots_number_is_drawn_on_a_chip_in_its_colour():
    surface = pygame.Surface((80, 80))
    surface.fill(palette.FREE)
    colour = palette.robot_colour(11)
    text = hud.Text()
    label = text.render("12", hud.SMALL, palette.ink_on(colour))
    box = render.draw_robot_number(surface, label, (1, 1), 30, (0, 0), colour)
    chip = pixels(surface)[box.top : box.bottom, box.left : box.right]
    assert np.all(chip == colour, axis=2).mean() > 0.4
    assert np.all(chip == palette.INK_LIGHT, axis=2).any()  # white digits on maroon


def test_the_comm_link_is_light_edged_and_no_other_colour():
    surface = pygame.Surface((200, 100))
    surface.fill(palette.WALL)
    surface.fill(palette.FREE, pygame.Rect(100, 0, 100, 100))
    render.draw_link(surface, (1, 0), (1, 5), 32)  # a horizontal link, over wall and floor
    column = pixels(surface)[:, 60]
    core = [y for y in range(100) if tuple(column[y]) == palette.COMM_LINK]
    assert len(core) >= 2
    assert tuple(column[min(core) - 1]) == palette.OUTLINE
    assert tuple(column[max(core) + 1]) == palette.OUTLINE
    others = [*palette.ROBOTS, palette.WALL, palette.FREE, palette.YELLOW, palette.MATCH_OK]
    others += [palette.MATCH_WRONG, palette.REFUSED, palette.UNKNOWN]
    distance = min(float(np.linalg.norm(np.subtract(palette.COMM_LINK, c))) for c in others)
    assert distance > 50
    assert palette.luminance(palette.COMM_LINK) > 0.6  # light: it shows on the brown walls


def test_timeline_ticks_are_three_pixels_wide_and_merges_and_undos_full_height():
    surface = pygame.Surface((400, 40))
    strip = pygame.Rect(10, 10, 300, 10)
    events = [Event(20, MERGE), Event(50, UNDO, False), Event(80, REFUSAL, False)]
    hud.draw_timeline(surface, strip, hud.Timeline(shown=100, head=100, events=events))
    image = pixels(surface)
    for event, colour, top in (
        (events[0], palette.MATCH_OK, strip.y + 1),
        (events[1], palette.MATCH_WRONG, strip.y + 1),
        (events[2], palette.REFUSED, strip.y + strip.height // 2),
    ):
        x = hud.timeline_x(strip, 100, event.step)
        row = image[strip.bottom - 2, x - 3 : x + 4]
        assert np.all(row == colour, axis=1).sum() == hud.TICK_W == 3
        assert tuple(image[top, x]) == colour
        assert tuple(image[top - 1, x]) != colour
