"""The settings panel builds the CLI's SimConfig; Apply restarts with it; bad input: a banner."""

from __future__ import annotations

import argparse
import dataclasses
import shutil

import numpy as np
import pygame
import pygame_gui
import pytest
from golden import scenes

from cslam_game.cli.options import add_sim_options, config_from_args
from cslam_game.config import SimConfig
from cslam_game.core import landmarks, mapfile, planning
from cslam_game.core.world import WorldMap
from cslam_game.ui.app import App
from cslam_game.ui.panel import HIDDEN, RANDOM, RANDOM_FREE


@pytest.fixture
def app():
    app = App(SimConfig(map="map1"), (1000, 650), resizable=False)
    yield app
    app.close()


def press_apply(app: App) -> None:
    """Apply as the user does: pygame_gui's button event through the app's handler."""
    event = pygame.event.Event(pygame_gui.UI_BUTTON_PRESSED, ui_element=app.panel.apply)
    app.handle_event(event)


def choose_map(app: App, name: str) -> None:
    app.panel.set_value("map", name)
    widget = app.panel.widgets["map"]
    app.handle_event(
        pygame.event.Event(pygame_gui.UI_DROP_DOWN_MENU_CHANGED, ui_element=widget, text=name)
    )


def test_every_config_field_has_a_widget_with_the_cores_choices(app):
    names = {f.name for f in dataclasses.fields(SimConfig)} - set(HIDDEN)
    assert set(app.panel.widgets) == names
    strategy = app.panel.widgets["strategy"]
    assert [o[0] for o in strategy.options_list] == list(planning.STRATEGIES)
    assert [o[0] for o in app.panel.widgets["landmarks"].options_list] == sorted(landmarks.TABLES)
    maps = [o[0] for o in app.panel.widgets["map"].options_list]
    assert maps == mapfile.list_maps() + [RANDOM]


def test_apply_restarts_with_the_new_config(app):
    app.handle_event(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_RIGHT, mod=0, unicode=""))
    app.update(0.0)
    panel = app.panel
    panel.set_value("robots", 3)
    panel.set_value("ws", 4)
    panel.set_value("ap", 60)
    panel.set_value("seed", 7)
    panel.set_value("landmarks", "mask16")
    panel.set_value("strategy", planning.STRATEGIES[-1])
    choose_map(app, "map2")
    press_apply(app)
    c = app.config
    assert (c.map, c.robots, c.ws, c.ap, c.seed, c.landmarks) == ("map2", 3, 4, 60.0, 7, "mask16")
    assert c.strategy == planning.STRATEGIES[-1]
    assert app.runner.sim.config is c
    assert app.snapshot.step == 0 and len(app.snapshot.robots) == 3 and app.snapshot.ws == 4
    assert app.panel.labels["robots"].text == "robots 3"


def test_panel_and_cli_build_the_same_config(app):
    panel = app.panel
    panel.set_value("robots", 4)
    panel.set_value("ws", 3)
    panel.set_value("ap", 55)
    panel.set_value("seed", 12)
    panel.set_value("landmarks", "mask16")
    choose_map(app, "map3")
    built = panel.build(app.config)
    parser = argparse.ArgumentParser()
    add_sim_options(parser)
    args = parser.parse_args(
        "--map map3 --robots 4 --ws 3 --ap 55 --seed 12 --landmarks mask16".split()
    )
    assert built == config_from_args(args)


def test_a_bad_value_shows_a_banner_and_keeps_the_run(app):
    before = app.config
    app.panel.set_value("seed", "abc")
    press_apply(app)
    assert app.banner.error and "seed" in app.banner.message
    assert app.config is before
    app.draw()  # the banner draws


def test_too_many_robots_for_the_map_is_refused(app):
    tiny = WorldMap(free=np.ones((1, 3), dtype=bool), name="tiny")
    assert app.restart(app.config.replace(map=tiny, robots=1))
    before = app.config
    app.panel.set_value("robots", 9)
    press_apply(app)
    assert app.banner.error and "9 robots do not fit on tiny" in app.banner.message
    assert app.config is before and app.snapshot.world is tiny


def test_random_map_is_generated_from_the_seed(app):
    app.panel.set_value("seed", 5)
    choose_map(app, RANDOM)
    press_apply(app)
    world = app.snapshot.world
    assert isinstance(app.config.map, WorldMap) and world.free_cells == RANDOM_FREE
    press_apply(app)  # same seed, same map
    assert (app.snapshot.world.free == world.free).all()


@pytest.fixture
def maps_with_a_bad_one(tmp_path, monkeypatch):
    shutil.copy(mapfile.maps_dir() / "map1.txt", tmp_path / "good.txt")
    (tmp_path / "broken.txt").write_text("#####\n#.x.#\n#####\n")
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path))
    return tmp_path


def test_a_bad_map_in_maps_shows_its_error_and_the_map_stays(maps_with_a_bad_one):
    app = App(SimConfig(map="good"), (1000, 650), resizable=False)
    try:
        assert "broken" in [o[0] for o in app.panel.widgets["map"].options_list]
        choose_map(app, "broken")
        assert app.banner.error and "broken.txt:2:3" in app.banner.message
        assert app.panel.value("map") == "good"
        app.panel.set_value("map", "broken")  # even if it is applied anyway
        press_apply(app)
        assert app.config.map == "good" and app.snapshot.world.name == "good"
        app.draw()
    finally:
        app.close()


def test_starts_survive_apply_unless_robots_or_map_change(app):
    starts = tuple(app.snapshot.world.free_list()[:5])
    app.restart(app.config.replace(starts=starts))
    press_apply(app)
    assert app.config.starts == starts
    app.panel.set_value("robots", 2)
    press_apply(app)
    assert app.config.starts is None and app.config.robots == 2


def test_window_draws_with_the_golden_scene_and_a_dropdown_open():
    app = scenes.headless_app(scenes.window_config())
    try:
        widget = app.panel.widgets["strategy"]
        rect = widget.rect
        down = pygame.event.Event(pygame.MOUSEBUTTONDOWN, button=1, pos=rect.center)
        up = pygame.event.Event(pygame.MOUSEBUTTONUP, button=1, pos=rect.center)
        for event in (down, up):
            app.handle_event(event)
        app.update(0.1)
        app.draw()
    finally:
        app.close()


def test_a_slider_holds_a_command_line_value_beyond_its_range():
    """`cslam-game --robots 40 --ws 9`: the sliders show 40 and 9 and Apply keeps them."""
    app = App(SimConfig(map="map1", robots=40, ws=9), (1000, 650), resizable=False)
    try:
        assert app.panel.labels["robots"].text == "robots 40"
        assert app.panel.labels["ws"].text == "WS 9"
        built = app.panel.build(app.config)
        assert (built.robots, built.ws) == (40, 9)
        app.panel.set_value("robots", 3)  # the usual range still works
        assert app.panel.build(app.config).robots == 3
    finally:
        app.close()
