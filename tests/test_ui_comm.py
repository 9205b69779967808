"""Limited communication on screen (issue 6): a line between robots that can talk, nothing else."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pygame
from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.core.comm import comm_links
from cslam_game.ui import palette, render
from cslam_game.ui.app import comm_text

CONFIG = SimConfig(map="map3", robots=6, seed=3, comm_range=8)


def pixels(surface: pygame.Surface) -> np.ndarray:
    return pygame.surfarray.array3d(surface).swapaxes(0, 1)


def stepped(config: SimConfig, steps: int):
    app = scenes.headless_app(config, (1280, 800))
    for _ in range(steps):
        app.runner.request(1)
        app.update(0.05)
    app.flashes.clear()
    return app


def link_share(screen, rect: pygame.Rect, tile: int, a, b) -> float:
    """Share of points between two cells' centres (clear of the discs) with a link pixel near."""
    (ax, ay), (bx, by) = render.cell_centre(a, tile), render.cell_centre(b, tile)
    length = max(abs(bx - ax), abs(by - ay))
    clear = tile  # discs, noses and outlines stay within a tile of the centre
    hits = []
    for t in np.linspace(clear / length, 1 - clear / length, 25):
        x, y = rect.x + round(ax + t * (bx - ax)), rect.y + round(ay + t * (by - ay))
        near = screen[y - 1 : y + 2, x - 1 : x + 2]
        hits.append(bool(np.all(near == palette.COMM_LINK, axis=2).any()))
    return float(np.mean(hits))


def far_pairs(robots, linked: bool, links) -> list[tuple[int, int]]:
    """Robot pairs at least three cells apart that are (or are not) linked."""
    n = len(robots)
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n) if ((i, j) in links) == linked]
    return [(i, j) for i, j in pairs if max(abs(np.subtract(robots[i].pos, robots[j].pos))) >= 3]


def test_snapshot_carries_the_links_of_the_step():
    app = stepped(CONFIG, 12)
    try:
        assert list(app.snapshot.links) == comm_links(app.runner.sim)
        assert app.snapshot.comm_range == 8
    finally:
        app.close()


def test_a_line_joins_robots_that_can_talk_and_none_joins_those_that_cannot():
    app = stepped(CONFIG, 25)
    try:
        shot = app.snapshot
        screen = pixels(app.draw())
        rect, tile = app.true_map_geometry()
        linked = far_pairs(shot.robots, True, shot.links)
        apart = far_pairs(shot.robots, False, shot.links)
        assert linked and apart
        for i, j in linked:
            share = link_share(screen, rect, tile, shot.robots[i].pos, shot.robots[j].pos)
            assert share > 0.6, (i, j)
        for i, j in apart:
            share = link_share(screen, rect, tile, shot.robots[i].pos, shot.robots[j].pos)
            assert share < 0.2, (i, j)  # other links may cross it once or twice
    finally:
        app.close()


def test_unlimited_communication_draws_no_link_and_says_so():
    app = stepped(CONFIG.replace(comm_range=None), 25)
    try:
        assert app.snapshot.links == ()
        screen = pixels(app.draw())
        rect, _ = app.true_map_geometry()
        area = screen[rect.top : rect.bottom, rect.left : rect.right]
        assert not np.all(area == palette.COMM_LINK, axis=2).any()
        assert app.status().comm == "comm: unlimited"
    finally:
        app.close()


def test_status_names_the_range_and_the_loss():
    app = stepped(CONFIG.replace(comm_loss=0.25), 0)
    try:
        assert app.status().comm == "comm: range 8, loss 25%"
        assert comm_text(replace(app.snapshot, comm_range=0)) == "comm: off, loss 25%"
    finally:
        app.close()
