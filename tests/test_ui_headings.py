"""Unknown headings on screen (issue 6): frame cells land on their true cells.

Expected places are computed apart from the game's ``frame_to_true``: windows
with the core's grid turns (``turned_map`` and ``turn_index``), targets with
complex numbers, and both are checked against what the true map shows there.
"""

from __future__ import annotations

import numpy as np
import pygame
from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.core.landmarks import true_landmarks
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.rotation import turn_grid, turn_index, turned_map
from cslam_game.ui import hud, palette
from cslam_game.ui.layout import map_box
from cslam_game.ui.names import ranges
from cslam_game.ui.panels_view import frame_note, frame_notes
from cslam_game.ui.snapshot import MapView
from cslam_game.ui.stats import best_percent

#: map3, seed 3: robot 5 (turn 0) merges into robot 1 (turn 1) in step 19, turned 3 times
CONFIG = SimConfig(map="map3", robots=5, seed=3, headings="random")
MERGE_STEP = 19  #: the move round whose matching merged them


def step_to_merge(app):
    """Step until the merge of MERGE_STEP flashes; keep only its highlight."""
    step_to(app, MERGE_STEP)
    app.flashes = [f for f in app.flashes if f.event.record.step == MERGE_STEP]
    assert len(app.flashes) == 1
    return app.flashes[0].event


def pixels(surface: pygame.Surface) -> np.ndarray:
    return pygame.surfarray.array3d(surface).swapaxes(0, 1)


def step_to(app, step: int) -> None:
    while app.snapshot.step < step:
        app.runner.request(1)
        app.update(0.05)


def expected_true_window(local: LocalMap, window: tuple[int, int], ws: int, k: int, start):
    """True top-left of a frame window: the map turned to true north by the core, placed at
    the key's start."""
    first = (window[0] + local.origin[0], window[1] + local.origin[1])
    last = (first[0] + ws - 1, first[1] + ws - 1)
    a, b = (turn_index(i, local.shape, k) for i in (first, last))
    turned = turned_map(local, "thesis", k)
    top, left = min(a[0], b[0]), min(a[1], b[1])
    return top - turned.origin[0] + start[0], left - turned.origin[1] + start[1]


def window_agrees_with_truth(local: LocalMap, window, ws: int, k: int, true_top_left, world):
    """Every known cell of the window, turned to true north, says what the true map says."""
    turned = turned_map(local, "thesis", k)
    first = turn_index((window[0] + local.origin[0], window[1] + local.origin[1]), local.shape, k)
    last = turn_index(
        (window[0] + local.origin[0] + ws - 1, window[1] + local.origin[1] + ws - 1),
        local.shape,
        k,
    )
    r0, c0 = min(first[0], last[0]), min(first[1], last[1])
    codes = turned.grid[r0 : r0 + ws, c0 : c0 + ws]
    tr, tc = true_top_left
    truth = np.where(world.free, true_landmarks(world.free, "thesis"), WALL)[
        tr : tr + ws, tc : tc + ws
    ]
    known = codes != UNKNOWN
    same = np.where(codes == YELLOW, truth != WALL, codes == truth)
    return bool(known.any()) and bool(same[known].all())


def edge_colour_share(screen, rect: pygame.Rect, colour) -> float:
    """Share of the pixels just above the rectangle's top edge drawn in ``colour``."""
    row = screen[rect.y - 1, rect.x + 2 : rect.right - 2]
    return float(np.all(row == colour, axis=1).mean())


def test_frame_to_true_puts_every_robot_on_its_true_cell():
    app = scenes.headless_app(CONFIG, (1280, 800))
    try:
        for _ in range(40):
            shot = app.snapshot
            assert shot.wrong_merges == 0
            for view in shot.groups:
                for i in view.members:
                    robot = shot.robots[i]
                    assert view.true_cell(robot.frame_pos) == robot.pos
                    assert robot.true_heading == app.runner.sim.robots[i].true_heading
            app.runner.request(1)
            app.update(0.05)
    finally:
        app.close()


def test_merge_windows_sit_on_the_true_cells_of_the_match():
    app = scenes.headless_app(CONFIG, (1280, 800))
    try:
        event, sim, ws = step_to_merge(app), app.runner.sim, app.snapshot.ws
        rec = event.record
        assert rec.correct and rec.rotation == 3
        a_key, b_key = (sim.robots[k - 1] for k in rec.robots)
        a_local = LocalMap(event.a_before.grid.copy(), event.a_before.origin)
        b_local = turned_map(
            LocalMap(event.b_before.grid.copy(), event.b_before.origin), "thesis", rec.rotation
        )  # the window is in B's map as the matcher turned it
        sides = [
            (a_local, rec.window_a, a_key.turn, a_key.start),
            (b_local, rec.window_b, b_key.turn, b_key.start),  # b's turn: after the merge
        ]
        expected = [expected_true_window(m, w, ws, k, s) for m, w, k, s in sides]
        assert a_key.turn == 1 and expected[0] == expected[1]  # a correct merge: one place
        assert tuple(event.true_windows(ws)) == tuple(expected)
        unturned = (rec.window_a[0] + a_key.start[0], rec.window_a[1] + a_key.start[1])
        assert unturned != expected[0]  # the pre-issue-6 formula would miss it
        for (local, window, k, _), top_left in zip(sides, expected):
            assert window_agrees_with_truth(local, window, ws, k, top_left, sim.world)
        screen = pixels(app.draw())
        rect, tile = app.true_map_geometry()
        top, left = expected[0]
        outline = pygame.Rect(rect.x + left * tile, rect.y + top * tile, ws * tile, ws * tile)
        assert edge_colour_share(screen, outline, palette.MATCH_OK) > 0.6
    finally:
        app.close()


def test_ghost_panel_outlines_the_matched_window_in_bs_own_frame():
    app = scenes.headless_app(CONFIG, (1280, 800))
    try:
        event, ws = step_to_merge(app), app.snapshot.ws
        rec, a, b = event.record, event.a_before, event.b_before
        br, bc = b.index_of(event.b_window_own(ws))
        ar, ac = a.index_of(rec.window_a)
        b_cells = turn_grid(b.grid[br : br + ws, bc : bc + ws], "thesis", rec.rotation)
        a_cells = a.grid[ar : ar + ws, ac : ac + ws]
        agree = int(np.sum((a_cells == b_cells) & (a_cells != UNKNOWN)))
        assert 100.0 * agree / ws**2 >= rec.percent  # the outline holds the cells that matched
        screen = pixels(app.draw())
        entries = app.entries(app.snapshot)
        cells, tile = app.panel_geometry(app.layout.panels, entries)
        (cell,) = [c for e, c in zip(entries, cells) if e.ghost is not None]
        h, w = b.grid.shape
        picture = pygame.Rect(0, 0, w * tile, h * tile)
        picture.center = map_box(cell).center
        outline = pygame.Rect(picture.x + bc * tile, picture.y + br * tile, ws * tile, ws * tile)
        assert edge_colour_share(screen, outline, palette.MATCH_OK) > 0.6
    finally:
        app.close()


def test_targets_on_the_true_map_are_the_true_cells_of_the_targets():
    config = CONFIG.replace(strategy="coordinated")
    app = scenes.headless_app(config, (1280, 800))
    try:
        step_to(app, 45)
        app.flashes.clear()
        screen = pixels(app.draw())
        shot = app.snapshot
        assert shot.wrong_merges == 0 and len(shot.groups) < len(shot.robots)
        rect, tile = app.true_map_geometry()
        marks = {}
        for view in shot.groups:
            key = shot.robots[view.key]
            for i in view.members:
                robot = shot.robots[i]
                if robot.target is None or robot.target == robot.frame_pos:
                    continue
                z = complex(robot.target[1], robot.target[0]) * 1j**view.turn  # x + iy, y down
                cell = (key.start[0] + round(z.imag), key.start[1] + round(z.real))
                assert shot.world.free[cell] and robot.true_target() == cell
                marks[cell] = palette.robot_colour(i)  # drawn in index order: the last one shows
        assert any(shot.robots[v.key].turn for v in shot.groups if len(v.members) > 1)
        assert marks
        for (r, c), colour in marks.items():
            assert tuple(screen[rect.y + r * tile + 1, rect.x + c * tile + 1]) == colour
    finally:
        app.close()


def test_panels_say_how_their_frame_is_turned_only_with_random_headings():
    assert [frame_note(k) for k in range(4)] == [f"frame turned {d}°" for d in (0, 90, 180, 270)]
    for headings, labelled in (("random", True), ("north", False)):
        app = scenes.headless_app(CONFIG.replace(headings=headings), (1280, 800))
        try:
            app.update(0.0)
            shot = app.snapshot
            assert [v.turn for v in shot.groups] == [
                app.runner.sim.robots[v.key].turn for v in shot.groups
            ]
            entries = app.entries(shot)
            cells, _ = app.panel_geometry(app.layout.panels, entries)
            screen = pixels(app.draw())
            right = [screen[c.y + 2 : c.y + 16, c.right - 60 : c.right - 4] for c in cells]
            assert all(np.any(np.all(p == palette.TEXT_DIM, axis=2)) == labelled for p in right)
        finally:
            app.close()


def test_best_match_in_the_status_bar_searches_the_turns_with_random_headings():
    free = np.zeros((7, 7), bool)
    free[1:6, 1] = free[1, 1:6] = free[3, 1:4] = free[5, 1:3] = True  # no symmetry
    grid = np.where(free, true_landmarks(free, "thesis"), WALL).astype(np.int8)
    a = MapView(grid, (0, 0), 1, 1, (0,))
    b = MapView(turn_grid(grid, "thesis", 1), (0, 0), 2, 1, (1,))
    assert best_percent(a, b, 7, (0, 1, 2, 3)) == 100.0  # B turned 3 more times is A
    assert best_percent(a, b, 7) < 100.0


def test_small_turned_panels_keep_their_robot_numbers_and_shorten_the_turn_note(monkeypatch):
    """16 robots with random headings at 1280x800: sixteen small panels. Each title must
    still name its robots whole (the turn note shortens first: "turned 90°", "90°"), and
    the note drawn must say the panel's true turn."""
    drawn: list[tuple[str, tuple[int, int]]] = []
    real = hud.Text.draw

    def record(self, target, text, pos, *args, **kwargs):
        drawn.append((text, tuple(pos)))
        return real(self, target, text, pos, *args, **kwargs)

    config = SimConfig(map="maze121", robots=16, seed=0, headings="random")
    app = scenes.headless_app(config, (1280, 800))
    try:
        app.update(0.0)
        shot = app.snapshot
        entries = app.entries(shot)
        cells, _ = app.panel_geometry(app.layout.panels, entries)
        monkeypatch.setattr(hud.Text, "draw", record)
        app.draw()
        for entry, cell in zip(entries, cells):
            title = [t for t, (x, y) in drawn if y == cell.y + 2 and cell.x <= x < cell.right]
            names = ranges([m + 1 for m in entry.view.members])
            degrees = f"{90 * (entry.view.turn % 4)}°"
            assert any(t.endswith(names) for t in title), (title, names)
            assert any(t in frame_notes(entry.view.turn) for t in title), title
            assert all("…" not in t for t in title) and any(t.endswith(degrees) for t in title)
    finally:
        app.close()
