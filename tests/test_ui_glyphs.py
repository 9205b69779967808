"""Every character the game draws exists in its font: a missing glyph shows as an empty
box (the default font has no arrows or box-drawing lines)."""

from __future__ import annotations

import pygame
from golden.scenes import drawn_texts, stepped_app

from cslam_game.config import SimConfig
from cslam_game.ui import hud
from cslam_game.ui.gamelog import DIVIDER

#: a private-use code point no font draws: its metrics are the missing-glyph box's
MISSING = "\ue000"


def drawn_strings(app) -> set[str]:
    return {text for text, _ in drawn_texts(app)}


def missing_glyphs(font: pygame.font.Font, texts) -> set[str]:
    box = font.metrics(MISSING)[0]
    chars = {ch for text in texts for ch in text if not ch.isspace()}
    return {ch for ch in chars if font.metrics(ch)[0] in (None, box)}


def test_the_game_draws_no_missing_glyph():
    """16 panels (short titles of merged robots), refusals in the log, a restart
    divider, the help overlay and the inspector."""
    config = SimConfig(map="map1", robots=16, seed=0)
    app = stepped_app(config, 20, (1280, 800))
    try:
        texts = drawn_strings(app)
        app.restart()
        texts |= drawn_strings(app) | {DIVIDER}
        for key in (pygame.K_h, pygame.K_i):
            app.handle_event(pygame.event.Event(pygame.KEYDOWN, key=key, mod=0, unicode=""))
            texts |= drawn_strings(app)
        font = app.text.font(hud.SMALL)
        assert any(t.endswith("(merged)") for t in texts)  # the short title is drawn
        assert missing_glyphs(font, texts) == set()
    finally:
        app.close()
