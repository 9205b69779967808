"""Time travel: the picture of a step is the same reached forward or backward; events to jump to."""

from __future__ import annotations

import numpy as np
import pygame
import pytest
from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.ui import hud, layout
from cslam_game.ui.timeline import MERGE, History


def pixels(surface: pygame.Surface) -> np.ndarray:
    return pygame.surfarray.array3d(surface).swapaxes(0, 1).copy()


def picture(app) -> np.ndarray:
    """The window without the status bar (it says "past" and where the head is)."""
    lay = app.layout
    return pixels(app.draw())[: lay.status.y]


def paused_app(config: SimConfig, size=(1000, 640)):
    app = scenes.headless_app(config, size)
    app.paused = True
    app.update(0.0)
    return app


def forward(app, steps: int) -> list[np.ndarray]:
    """Pictures of the steps shown, one Right at a time (the first is the current step)."""
    shots = [picture(app)]
    for _ in range(steps):
        app.step_once()
        app.update(0.3)
        shots.append(picture(app))
    return shots


CASES = {
    "north": SimConfig(map="map1", robots=4, seed=0),
    "random headings": SimConfig(map="map3", robots=5, seed=3, headings="random"),
    "guard": SimConfig(map="map1", robots=4, seed=2, merge_guard=True),
}


@pytest.mark.parametrize("name", list(CASES))
def test_the_picture_after_going_back_is_the_picture_first_shown(name):
    app = paused_app(CASES[name])
    try:
        steps = 45
        first = forward(app, steps)
        assert app.snapshot.step == steps and app.snapshot.merges  # merges happened meanwhile
        for k in range(steps - 1, -1, -1):
            app.step_back()
            app.update(0.3)
            assert app.snapshot.step == k
            assert np.array_equal(picture(app), first[k]), f"step {k} differs going back"
        again = forward(app, steps)  # forward through the past replays the same run
        for k in range(steps + 1):
            assert np.array_equal(again[k], first[k]), f"step {k} differs replayed"
        assert app.cursor is None  # back at the head: the run goes on live
        app.to_start()
        assert app.snapshot.step == 0
        app.update(0.3)
        assert np.array_equal(picture(app), first[0])
    finally:
        app.close()


def test_stepping_back_does_not_touch_the_run():
    config = CASES["north"]
    app = paused_app(config)
    try:
        forward(app, 30)
        sim = app.runner.sim
        for _ in range(10):
            app.step_back()
        assert app.snapshot.step == 20 and sim.step_count == 30
        for _ in range(10):
            app.step_once()
        assert app.cursor is None and app.snapshot.step == 30
        app.step_once()
        app.update(0.3)
        assert sim.step_count == 31  # live again: a new step
    finally:
        app.close()


def test_event_jumps_land_on_the_merge_steps():
    app = paused_app(CASES["north"])
    try:
        forward(app, 80)
        sim = app.runner.sim  # the events, from the engine's own records
        steps = sorted(
            {m.step for m in sim.merges}
            | {r.step for r in sim.refusals}
            | {step for _, step in sim.undone}
        )
        assert len({m.step for m in sim.merges}) >= 2 and sim.refusals
        app.to_start()
        seen = []
        for _ in steps:
            app.next_event()
            seen.append(app.snapshot.step)
        assert seen == steps
        app.previous_event()
        assert app.snapshot.step == steps[-2]
    finally:
        app.close()


def test_pause_at_every_merge_stops_on_each_merge_step():
    app = paused_app(CASES["north"])
    try:
        app.autoplay = True  # stepping at the chosen speed, in the caller
        app.toggle_merge_pause()
        app.toggle_pause()
        stops = []
        for _ in range(4000):
            app.update(0.1)
            if app.paused:
                stops.append(app.snapshot.step)
                assert app.banner.message == (
                    f"paused at the merge of step {stops[-1]} (M: pause at every merge)"
                )
                if len(stops) == 3:
                    break
                app.toggle_pause()
        recorded = sorted({e.step for e in app.history.events if e.kind == MERGE})
        assert stops == recorded[:3]
        assert all(app.snapshot.step == stops[-1] for _ in [0])
    finally:
        app.close()


def test_a_click_on_the_timeline_shows_that_step():
    app = paused_app(CASES["north"], size=(1280, 800))
    try:
        forward(app, 40)
        strip = layout.timeline_rect(app.layout.status)
        x = hud.timeline_x(strip, app.head_step, 10)
        app.click((x, strip.centery))
        assert app.snapshot.step == 10 and app.paused
    finally:
        app.close()


def run_history(budget: int, keep_recent: int) -> tuple[History, int]:
    from cslam_game.core.simulation import Simulation
    from cslam_game.ui import timeline
    from cslam_game.ui.snapshot import Snapshotter

    shots = Snapshotter(Simulation(SimConfig(map="map3", robots=2, seed=0)), 1)
    history = History(budget=budget)
    history.add(shots.take())
    keep, timeline.KEEP_RECENT = timeline.KEEP_RECENT, keep_recent
    try:
        while not shots.sim.finished:
            history.add(shots.step())
    finally:
        timeline.KEEP_RECENT = keep
    return history, shots.sim.step_count


def test_history_thins_old_steps_within_its_budget_and_keeps_step_zero():
    full, steps = run_history(2**40, 5)
    assert len(full.shots) == steps + 1  # under budget every step is kept
    budget = full.bytes // 4
    history, _ = run_history(budget, 5)
    newest = max(history._own.values())
    assert history.bytes <= budget + newest  # thinned as soon as a step goes over
    assert 0 in history.shots and history.head == steps
    dropped = [s for s in range(history.head) if s not in history.shots]
    assert dropped and all(s < steps - 5 for s in dropped)  # the newest steps stay
    for k in dropped[:20]:  # a dropped step shows the nearest older one kept
        assert history.at(k).step == max(s for s in history.steps if s <= k)
