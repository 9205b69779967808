"""A few thousand frames at full speed, with random keys and settings changes: nothing raises."""

from __future__ import annotations

import numpy as np
import pygame
import pygame_gui

from cslam_game.config import SimConfig
from cslam_game.core import landmarks, planning
from cslam_game.ui import controller as app_module
from cslam_game.ui.app import App
from cslam_game.ui.controller import SPEEDS
from cslam_game.ui.panel import RANDOM

FRAMES = 2400
SMALL_MAPS = ["map1", "map2", "map3", "map4", "map5", "rooms1", RANDOM]
KEYS = [pygame.K_SPACE, pygame.K_RIGHT, pygame.K_s, pygame.K_r, pygame.K_n, pygame.K_PLUS,
        pygame.K_MINUS, pygame.K_h]  # fmt: skip


def random_settings(app: App, rng: np.random.Generator) -> None:
    panel = app.panel
    panel.set_value("robots", int(rng.integers(1, 17)))
    panel.set_value("ws", int(rng.integers(2, 9)))
    panel.set_value("ap", int(rng.integers(0, 101)))
    panel.set_value("seed", int(rng.integers(0, 1000)) if rng.random() < 0.9 else "x")
    panel.set_value("map", SMALL_MAPS[int(rng.integers(len(SMALL_MAPS)))])
    panel.set_value("strategy", planning.STRATEGIES[int(rng.integers(len(planning.STRATEGIES)))])
    panel.set_value("landmarks", sorted(landmarks.TABLES)[int(rng.integers(len(landmarks.TABLES)))])
    app.handle_event(pygame.event.Event(pygame_gui.UI_BUTTON_PRESSED, ui_element=panel.apply))


def test_soak(monkeypatch):
    monkeypatch.setattr(app_module, "FRAME_BUDGET_S", 0.001)
    rng = np.random.default_rng(0)
    app = App(SimConfig(map="map1"), (640, 400), resizable=False)
    try:
        app.speed_index = len(SPEEDS) - 1
        app.toggle_pause()
        steps = 0
        for frame in range(FRAMES):
            if frame % 60 == 0:
                random_settings(app, rng)
            if rng.random() < 0.02:
                k = KEYS[int(rng.integers(len(KEYS)))]
                app.handle_event(pygame.event.Event(pygame.KEYDOWN, key=k, mod=0, unicode=""))
            if rng.random() < 0.005:
                app.speed_index = len(SPEEDS) - 1
            if app.paused and rng.random() < 0.05:
                app.toggle_pause()
            before = app.snapshot.step
            app.update(1 / 60)
            steps += max(app.snapshot.step - before, 0)
            app.draw()
        assert steps > FRAMES  # it really ran at full speed
        assert app.running
    finally:
        app.close()
