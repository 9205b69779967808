"""Keys and mouse through the event handler: pause, step, restart, speed, help, screenshot, quit."""

from __future__ import annotations

import pygame
import pytest
from golden import scenes

from cslam_game.ui import controls
from cslam_game.ui.app import App
from cslam_game.ui.controller import SPEEDS, START_SPEED


def key(k: int) -> pygame.event.Event:
    return pygame.event.Event(pygame.KEYDOWN, key=k, mod=0, unicode="", scancode=0)


@pytest.fixture
def app():
    app = App(scenes.window_config(), (900, 600), resizable=False)
    yield app
    app.close()


def frames(app: App, n: int, dt: float = 0.1) -> None:
    for _ in range(n):
        app.update(dt)


def test_starts_paused_on_step_zero_with_the_hint(app):
    app.update(0.5)
    assert app.snapshot.step == 0 and app.paused and app.show_hint
    assert app.state_word() == "paused"
    assert any("H: help" in line for line in app.hint_lines())


def test_the_hint_covers_no_robot_while_a_place_is_free(app):
    from cslam_game.ui import hud

    rect, surface = app.layout.true_map, app.draw()
    assert app.robot_rects() and all(rect.contains(r) for r in app.robot_rects())
    lines = app.hint_lines()
    first = hud.draw_hint(surface, rect, app.text, lines, ())
    assert first.midbottom == rect.midbottom  # nothing to avoid: at the map's foot
    below = [pygame.Rect(first.centerx, first.bottom - 5, 4, 4)]  # a robot there
    moved = hud.draw_hint(surface, rect, app.text, lines, below)
    assert moved.midtop == rect.midtop and moved.collidelist(below) < 0
    everywhere = [first, moved, pygame.Rect(rect.centerx, rect.centery, 2, 2)]
    assert hud.draw_hint(surface, rect, app.text, lines, everywhere).center == rect.center
    shown = hud.draw_hint(surface, rect, app.text, lines, app.robot_rects())
    assert shown.collidelist(app.robot_rects()) < 0 or shown.center == rect.center


def test_space_runs_at_the_chosen_speed_and_pauses(app):
    assert SPEEDS[START_SPEED] == 10
    app.handle_event(key(pygame.K_SPACE))
    frames(app, 5)  # 10 steps a second, 0.1 s a frame: one step a frame
    assert app.snapshot.step == 5 and app.state_word() == "running"
    app.handle_event(key(pygame.K_SPACE))
    frames(app, 5)
    assert app.snapshot.step == 5 and app.state_word() == "paused"


def test_right_and_s_step_once_only_while_paused(app):
    app.handle_event(key(pygame.K_RIGHT))
    app.update(0.0)
    assert app.snapshot.step == 1
    app.handle_event(key(pygame.K_s))
    app.update(0.0)
    assert app.snapshot.step == 2
    assert not app.show_hint  # the hint goes once the run moved
    app.handle_event(key(pygame.K_SPACE))
    app.handle_event(key(pygame.K_RIGHT))  # running: no extra step
    app.update(0.1)
    assert app.snapshot.step == 3


def test_r_restarts_the_same_run_and_n_takes_the_next_seed(app):
    starts = [r.start for r in app.snapshot.robots]
    app.handle_event(key(pygame.K_RIGHT))
    app.update(0.0)
    app.handle_event(key(pygame.K_r))
    app.update(0.0)
    assert app.snapshot.step == 0 and [r.start for r in app.snapshot.robots] == starts
    seed = app.config.seed
    app.handle_event(key(pygame.K_n))
    app.update(0.0)
    assert app.config.seed == seed + 1 and app.panel.value("seed") == str(seed + 1)
    assert [r.start for r in app.snapshot.robots] != starts


def test_plus_and_minus_change_speed_within_bounds(app):
    for _ in range(20):
        app.handle_event(key(pygame.K_PLUS))
    assert app.speed is None and app.status().speed == "max"
    app.handle_event(key(pygame.K_MINUS))
    assert app.speed == SPEEDS[-2]
    for _ in range(20):
        app.handle_event(key(pygame.K_KP_MINUS))
    assert app.speed == 1
    app.handle_event(key(pygame.K_EQUALS))  # '+' without shift
    assert app.speed == 2


def test_full_speed_steps_many_per_frame(app):
    app.speed_index = len(SPEEDS) - 1
    app.handle_event(key(pygame.K_SPACE))
    frames(app, 3)
    assert app.snapshot.step > 3 or app.snapshot.finished


def test_help_lists_every_key(app):
    app.handle_event(key(pygame.K_h))
    assert app.help
    rows = dict(controls.help_rows())
    for binding in controls.BINDINGS:
        assert rows[binding.label] == binding.meaning
    named = {pygame.key.name(k) for b in controls.BINDINGS for k in b.keys}
    assert {"space", "right", "s", "r", "n", "h", "p", "escape", "q"} <= named
    app.draw()
    app.handle_event(key(pygame.K_h))
    assert not app.help


def test_p_saves_a_screenshot_and_names_it(app, tmp_path):
    app.screenshot_dir = tmp_path
    app.handle_event(key(pygame.K_p))
    shot = tmp_path / "cslam-shot-001.png"
    assert shot.is_file() and app.last_screenshot == shot
    assert str(shot) in app.banner.message and not app.banner.error
    assert pygame.image.load(str(shot)).get_size() == (900, 600)
    app.handle_event(key(pygame.K_p))
    assert (tmp_path / "cslam-shot-002.png").is_file()


def test_p_on_a_full_disk_says_so_and_leaves_no_file(app, tmp_path, monkeypatch):
    """pygame's file writer had left an empty PNG and the banner said "saved"."""
    from cslam_game import files
    from tests.helpers import FullDisk

    app.screenshot_dir = tmp_path
    monkeypatch.setattr(files, "_write", FullDisk(100))
    app.handle_event(key(pygame.K_p))
    assert app.banner.error and "No space left on device" in app.banner.message
    assert list(tmp_path.iterdir()) == [] and app.last_screenshot is None


@pytest.mark.parametrize("k", [pygame.K_ESCAPE, pygame.K_q])
def test_escape_and_q_quit(app, k):
    app.handle_event(key(k))
    assert not app.running


def test_window_close_quits(app):
    app.handle_event(pygame.event.Event(pygame.QUIT))
    assert not app.running


def test_keys_do_nothing_while_typing_a_seed(app):
    app.panel.widgets["seed"].focus()
    app.handle_event(key(pygame.K_r))
    app.handle_event(key(pygame.K_SPACE))
    app.handle_event(key(pygame.K_q))
    assert app.paused and app.running
    app.handle_event(key(pygame.K_ESCAPE))  # leaves the field, does not quit
    assert app.running and not app.typing()
    app.handle_event(key(pygame.K_SPACE))
    assert not app.paused


def click(app: App, cell: tuple[int, int]) -> None:
    rect, tile = app.true_map_geometry()
    pos = (rect.x + cell[1] * tile + tile // 2, rect.y + cell[0] * tile + tile // 2)
    app.handle_event(pygame.event.Event(pygame.MOUSEBUTTONDOWN, button=1, pos=pos))


def test_clicks_place_robots_in_turn_before_the_first_step(app):
    free = app.snapshot.world.free_list()
    click(app, free[0])
    click(app, free[1])
    starts = [r.start for r in app.snapshot.robots]
    assert starts[:2] == [free[0], free[1]]
    assert app.config.starts is not None and app.snapshot.step == 0
    assert "robot 2" in app.banner.message
    starts_logged = [line for line, _ in app.log if line.startswith("start:")]
    assert len(starts_logged) == 1  # placing robots restarts the run, but it is one start


def test_click_on_a_wall_is_refused(app):
    before = [r.start for r in app.snapshot.robots]
    click(app, (0, 0))
    assert app.banner.error and "wall" in app.banner.message
    assert [r.start for r in app.snapshot.robots] == before


def test_clicks_do_nothing_once_the_run_moved(app):
    app.handle_event(key(pygame.K_RIGHT))
    app.update(0.0)
    before = [r.start for r in app.snapshot.robots]
    click(app, app.snapshot.world.free_list()[0])
    assert [r.start for r in app.snapshot.robots] == before and app.snapshot.step == 1


def test_resize_relays_out(app):
    app.screen = pygame.display.set_mode((1200, 700))
    app.handle_event(pygame.event.Event(pygame.VIDEORESIZE, w=1200, h=700, size=(1200, 700)))
    small_tile = app.true_map_geometry()[1]
    app.draw()
    assert app.layout.size == (1200, 700)
    app.screen = pygame.display.set_mode((700, 450))
    app.handle_event(pygame.event.Event(pygame.VIDEORESIZE, w=700, h=450, size=(700, 450)))
    assert app.true_map_geometry()[1] < small_tile
    app.draw()
