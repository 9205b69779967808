"""Refused merges in the game: a log line each, counts in the status bar, cells marked."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pygame
from golden import scenes
from golden.scenes import stepped_app as stepped

from cslam_game.config import SimConfig
from cslam_game.ui import gamelog, palette
from cslam_game.ui.controller import FLASH_STEPS
from cslam_game.ui.names import ranges

#: README's first run: map1, seed 0; the engine refuses merges here (issue 11's example)
CONFIG = SimConfig(map="map1", robots=5, seed=0)


def test_every_refusal_has_one_log_line_and_the_counts_agree():
    app = stepped(CONFIG, 120)
    try:
        sim = app.runner.sim
        assert sim.refusals  # the example refuses merges
        for rec in sim.refusals:  # the engine's invariants, as the game shows them
            assert rec.percent >= CONFIG.ap
            assert rec.reason != "conflict" or rec.conflicts >= 1
        lines = [line for line, colour in app.log if "refused" in line]
        assert len(lines) == len(sim.refusals)
        first = sim.refusals[0]
        a, b = ranges(first.members[0]), ranges(first.members[1])
        assert lines[0] == (
            f"step {first.step}: {a} + {b} at {first.percent:.0f} %: refused, "
            f"{first.conflicts} conflicting cell{'s' * (first.conflicts != 1)}"
        )
        status = app.status()
        assert status.refused == len(sim.refusals) == len(lines)
    finally:
        app.close()


def test_refusals_past_a_steps_share_are_counted_not_lost(monkeypatch):
    """With one listed line a step, every refusal is still listed or counted."""
    monkeypatch.setattr(gamelog, "REFUSALS_PER_STEP", 1)
    app = stepped(SimConfig(map="map2", robots=12, seed=0), 200)  # up to 5 refused a step
    try:
        refusals = app.runner.sim.refusals
        per_step = Counter(rec.step for rec in refusals)
        listed = [line for line, _ in app.log if "refused" in line]
        counted = {}
        for line, _ in app.log:
            if "more refusal" in line:
                step, rest = line.removeprefix("step ").split(": ", 1)
                counted[int(step)] = int(rest.split()[0])
        assert len(listed) == len(per_step) and counted
        assert {s: n - 1 for s, n in per_step.items() if n > 1} == counted
    finally:
        app.close()


def test_the_conflicting_cells_are_marked_on_the_true_map_while_the_refusal_is_new():
    probe = stepped(CONFIG, 120)
    rec = probe.runner.sim.refusals[0]
    probe.close()
    app = stepped(CONFIG, rec.step)
    try:
        assert rec in app.shown_refusals()
        screen = pygame.surfarray.array3d(app.draw()).swapaxes(0, 1)
        rect, tile = app.true_map_geometry()
        a_start = app.runner.sim.robots[rec.robots[0] - 1].start  # north headings: no turn
        robots = {r.pos for r in app.snapshot.robots}
        marked = 0
        for cell in rec.cells:
            true = (a_start[0] + cell[0], a_start[1] + cell[1])
            if true in robots:
                continue
            x = rect.x + true[1] * tile + 1
            y = rect.y + true[0] * tile + tile // 2
            assert tuple(screen[y, x]) == palette.REFUSED, true
            marked += 1
        assert marked
        for _ in range(FLASH_STEPS):  # later the mark is gone
            app.step_once()
            app.update(0.3)
        assert rec not in app.shown_refusals()
    finally:
        app.close()


def test_the_end_of_a_run_says_success_step_and_accuracy():
    app = scenes.headless_app(SimConfig(map="map1", robots=3, seed=1))
    try:
        while not app.snapshot.finished:
            app.runner.request(1)
            app.update(0.05)
        result = app.runner.sim.result()
        assert app.status().ending == app.snapshot.ending
        text = app.snapshot.ending
        assert f"final map accuracy {result.map_accuracy:.3f}" in text
        if result.all_merged_step is not None:
            assert text.startswith("success") and f"at step {result.all_merged_step}" in text
        else:
            assert text.startswith("no success")
        assert any(line == text for line, _ in app.log)
        assert np.isfinite(result.map_accuracy)
    finally:
        app.close()
