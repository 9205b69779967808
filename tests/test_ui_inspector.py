"""The match inspector in the window: I cycles pairs, a click opens one, Esc closes, it follows
the shown step (also in the past)."""

from __future__ import annotations

import pygame
from golden.scenes import stepped_app as stepped

from cslam_game.config import SimConfig
from cslam_game.core import inspection as ins

CONFIG = SimConfig(map="map1", robots=5, seed=0)


def key(k: int) -> pygame.event.Event:
    return pygame.event.Event(pygame.KEYDOWN, key=k, mod=0, unicode="", scancode=0)


def test_i_cycles_the_unmerged_pairs_best_first_then_closes():
    app = stepped(CONFIG, 15, (1280, 800))
    try:
        pairs = [(a + 1, b + 1) for (a, b), _ in app.stats.percents(app.snapshot)]
        assert len(pairs) == len(app.snapshot.groups) * (len(app.snapshot.groups) - 1) // 2
        seen = []
        for _ in pairs:
            app.handle_event(key(pygame.K_i))
            seen.append(app.inspector.pair)
        assert seen == pairs
        app.handle_event(key(pygame.K_i))
        assert app.inspector.pair is None
    finally:
        app.close()


def test_a_refusal_step_shows_refused_with_the_records_cells_and_esc_closes():
    probe = stepped(CONFIG, 60, (1280, 800))
    rec = probe.runner.sim.refusals[0]
    probe.close()
    app = stepped(CONFIG, rec.step, (1280, 800))
    try:
        app.inspector.open(rec.robots)
        app.draw()
        got = app.inspector.result(app.snapshot)
        assert got.verdict == ins.REFUSED and got.conflict_count == rec.conflicts
        assert got.percent == rec.percent
        screen = app.screen.get_rect()
        assert all(screen.contains(r) for r in app.inspector_rects)
        app.handle_event(key(pygame.K_ESCAPE))
        assert app.inspector.pair is None and app.running  # Esc closed it, did not quit
        app.handle_event(key(pygame.K_ESCAPE))
        assert not app.running
    finally:
        app.close()


def test_clicking_a_best_match_entry_opens_that_pair():
    app = stepped(CONFIG, 12, (1280, 800))
    try:
        app.draw()
        name, rect = app.pair_rects[0]
        app.click(rect.center)
        a, b = (int(v) for v in name.split("-"))
        assert app.inspector.pair == (a, b)
        assert app.inspector.result(app.snapshot).verdict in (ins.BELOW_AP, ins.REFUSED)
    finally:
        app.close()


def test_the_verdict_follows_the_shown_step_forward_and_back():
    probe = stepped(CONFIG, 40, (1280, 800))
    first = probe.snapshot.merges[0]
    probe.close()
    app = stepped(CONFIG, first.step - 1, (1280, 800))
    try:
        app.inspector.open(first.robots)
        assert app.inspector.result(app.snapshot).verdict != ins.MERGED
        app.step_once()
        app.update(0.3)
        got = app.inspector.result(app.snapshot)
        assert got.verdict == ins.MERGED and got.merge == first
        app.step_back()
        assert app.inspector.result(app.snapshot).verdict != ins.MERGED
    finally:
        app.close()


def test_while_running_the_verdict_is_refreshed_at_most_once_a_second():
    from cslam_game.ui.inspector import REFRESH_S, Inspector

    app = stepped(CONFIG, 5, (1280, 800))
    try:
        inspector = Inspector()
        inspector.open((1, 2))
        first = inspector.result(app.snapshot, running=True, now=0.0)
        app.step_once()
        app.update(0.3)
        assert inspector.result(app.snapshot, running=True, now=0.5) is first  # kept
        assert inspector.step == 5
        later = inspector.result(app.snapshot, running=True, now=REFRESH_S + 0.1)
        assert later is not first and inspector.step == 6
        app.step_once()
        app.update(0.3)
        assert inspector.result(app.snapshot) is not later  # paused: at once
    finally:
        app.close()


def test_i_with_every_robot_in_one_map_says_so():
    app = stepped(SimConfig(map="map1", robots=1, seed=0), 3)
    try:
        app.handle_event(key(pygame.K_i))
        assert app.inspector.pair is None
        assert app.banner.message == "no pair to inspect: every robot shares one map"
        assert not app.banner.error
    finally:
        app.close()
