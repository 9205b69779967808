"""The game: one ``App`` that steps a run, draws it and reacts to input; ``main`` picks the mode.

Interactive: a resizable window, the simulation stepping in a worker thread so
the picture stays smooth however long a step takes. Headless (``--headless``):
the same App and the same drawing onto an SDL dummy display, stepped in the
caller, saved as a PNG (``--screenshot``) or an animated GIF (``--record``).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import pygame

from ..config import SimConfig
from ..core.result import MergeRecord
from ..core.simulation import Simulation
from ..errors import CslamError
from ..wording import counted
from . import controls, hud, layout, palette, render
from .hud import Status, Text
from .runner import UNLIMITED, SyncRunner, ThreadRunner
from .snapshot import MapView, MergeEvent, Snapshot
from .stats import MatchStats, ThreadedStats

#: steps per second; None: as fast as it can
SPEEDS: tuple[int | None, ...] = (1, 2, 5, 10, 20, 50, 100, 200, 500, None)
START_SPEED = 3  #: 10 steps per second
FLASH_S = 2.5  #: how long a merge's matched windows stay highlighted
BANNER_S = 6.0
FRAME_BUDGET_S = 0.012  #: stepping time per frame when stepping in the caller
LOG_LINES = 200
#: the status bar's best-match percentages are refreshed at most this often (they are costly)
STATS_PERIOD_S = 0.25


@dataclass
class Flash:
    event: MergeEvent
    until: float


@dataclass
class Banner:
    message: str
    error: bool
    until: float


@dataclass(frozen=True)
class Entry:
    """One panel: a live group's map, or (briefly) a merged-away map with its window."""

    view: MapView
    ghost: Flash | None = None


class App:
    """State and commands of the game; input comes in through ``handle_event``."""

    def __init__(
        self,
        config: SimConfig,
        size: tuple[int, int] = (1280, 800),
        *,
        threaded: bool = False,
        resizable: bool = True,
    ):
        pygame.display.init()
        pygame.font.init()
        flags = pygame.RESIZABLE if resizable else 0
        self.screen = pygame.display.set_mode(size, flags)
        import pygame_gui

        from .panel import SettingsPanel

        self.manager = pygame_gui.UIManager(size)
        self.config = config
        sim = Simulation(config)
        self.runner = ThreadRunner(sim) if threaded else SyncRunner(sim)
        self.stats = ThreadedStats() if threaded else MatchStats()
        self.panel = SettingsPanel(self.manager, pygame.Rect(0, 0, layout.SIDEBAR_W, 0), config)
        self.text = Text()
        self.tiles = render.TileCache()
        self.true_painter = render.TrueMapPainter(self.tiles)
        self.painters: dict[tuple, render.MapPainter] = {}
        self.paused = True
        self.autoplay = True  #: False in headless mode: steps are asked for one by one
        self.speed_index = START_SPEED
        self.help = False
        self.running = True
        self.fps = 0.0
        self.now = 0.0
        self.banner: Banner | None = None
        self.flashes: list[Flash] = []
        self.log: list[tuple[str, tuple]] = []
        self.place_next = 0
        self.last_screenshot: Path | None = None
        self.screenshot_dir = Path(".")
        self._credit = 0.0
        self._stats_at = -1.0
        self._finished_logged = False
        self._undone_logged = 0  #: entries of the snapshot's ``undone`` already in the log
        self.snapshot: Snapshot = self.runner.poll()
        self._log_start()
        self._caption()

    # -- the frame ----------------------------------------------------------------

    def update(self, dt: float) -> None:
        """Advance ``dt`` seconds: ask for steps at the chosen speed, take the results."""
        self.now += dt
        self._ask_for_steps(dt)
        budget = (
            FRAME_BUDGET_S if self.speed is None or isinstance(self.runner, ThreadRunner) else None
        )
        self.snapshot = self.runner.poll(budget if self.autoplay else None)
        for event in self.runner.take_events():
            self._on_merge(event)
        self._log_undone()
        if self.snapshot.finished and not self._finished_logged:
            self._on_finished()
        if not self.autoplay or self.now - self._stats_at >= STATS_PERIOD_S:
            self._stats_at = self.now
            self.stats.refresh(self.snapshot, None if not self.autoplay else 0.004)
        self.flashes = [f for f in self.flashes if f.until > self.now]
        if self.banner and self.banner.until <= self.now:
            self.banner = None
        self.manager.update(dt)

    def _ask_for_steps(self, dt: float) -> None:
        if not self.autoplay:
            return
        if self.paused or self.snapshot.finished:
            self._credit = 0.0
            return  # a single step asked for by Right / S stays pending
        if self.speed is None:
            self.runner.request(UNLIMITED)
            return
        self._credit = min(self._credit + self.speed * dt, max(1.0, self.speed / 4))
        whole = int(self._credit)
        if whole and not self.runner.busy:
            self.runner.request(whole)
            self._credit -= whole

    @property
    def speed(self) -> int | None:
        return SPEEDS[self.speed_index]

    @property
    def layout(self) -> layout.Layout:
        return layout.compute(self.screen.get_size())

    def draw(self, target: pygame.Surface | None = None) -> pygame.Surface:
        """Draw the whole window (onto the screen unless ``target`` is given)."""
        target = self.screen if target is None else target
        target.fill(palette.BACKGROUND)
        lay = layout.compute(target.get_size())
        shot = self.snapshot
        self._draw_true_map(target, lay.true_map, shot)
        self._draw_panels(target, lay.panels, shot)
        side = lay.sidebar.inflate(-2 * layout.GAP, 0)
        legend = pygame.Rect(side.x, self.panel.bottom, side.width, 0)
        below = hud.draw_legend(target, legend, self.text, len(shot.robots))
        log_rect = pygame.Rect(side.x, below + 6, side.width, lay.status.y - below - 12)
        hud.draw_log(target, log_rect, self.text, self.log)
        hud.draw_status(target, lay.status, self.text, self.status())
        self.manager.draw_ui(target)
        if self.banner:
            hud.draw_banner(
                target,
                pygame.Rect(layout.SIDEBAR_W, 0, lay.size[0] - layout.SIDEBAR_W, lay.status.y),
                self.text,
                self.banner.message,
                self.banner.error,
            )
        if self.show_hint and not self.help:
            hud.draw_hint(target, lay.true_map, self.text, self.hint_lines(), self.robot_rects())
        if self.help:
            hud.draw_help(target, self.text, controls.help_rows())
        return target

    def overlays_shown(self) -> bool:
        """Something drawn over several regions (help, hint, banner) or a text field is active."""
        return self.help or self.show_hint or self.banner is not None or self.typing()

    def live_rects(self) -> list[pygame.Rect]:
        """The regions that change while a run plays: maps, status bar, legend and log."""
        lay = self.layout
        below = self.panel.bottom
        side = pygame.Rect(0, below, layout.SIDEBAR_W, lay.status.y - below)
        return [lay.true_map, lay.panels, lay.status, side]

    @property
    def show_hint(self) -> bool:
        return self.paused and self.snapshot.step == 0 and self.autoplay

    def hint_lines(self) -> list[str]:
        return [
            "Paused at step 0",
            "Space: run    Right / S: one step    H: help",
            f"click a free cell to place robot {self.place_next + 1}",
        ]

    def state_word(self) -> str:
        if self.snapshot.finished:
            return "finished"
        return "paused" if self.paused else "running"

    def status(self) -> Status:
        shot = self.snapshot
        pairs = [(f"{a + 1}-{b + 1}", p) for (a, b), p in self.stats.percents(shot)]
        speed = "max" if self.speed is None else f"{self.speed}/s"
        return Status(
            step=shot.step,
            state=self.state_word(),
            merges=len(shot.merges),
            wrong=shot.wrong_merges,
            guard=shot.guard,
            undone=len(shot.undone),
            comm=comm_text(shot),
            fps=self.fps,
            speed=speed,
            pairs=pairs,
            ap=shot.ap,
            title=f"{shot.world.name} · {len(shot.robots)} robots · WS {shot.ws} · "
            f"AP {shot.ap:g} · seed {self.config.seed}",
        )

    # -- true map -------------------------------------------------------------------

    def robot_rects(self) -> list[pygame.Rect]:
        """The true map's tiles under the robots, on the screen."""
        rect, tile = self.true_map_geometry()
        return [
            pygame.Rect(rect.x + col * tile, rect.y + row * tile, tile, tile)
            for row, col in (r.pos for r in self.snapshot.robots)
        ]

    def true_map_geometry(self, area: pygame.Rect | None = None) -> tuple[pygame.Rect, int]:
        """Where the true map's picture sits and its tile size."""
        area = self.layout.true_map if area is None else area
        rows, cols = self.snapshot.world.shape
        tile = layout.fit_tile(area.size, (rows, cols))
        rect = pygame.Rect(0, 0, cols * tile, rows * tile)
        rect.center = area.center
        return rect, tile

    def _draw_true_map(self, target: pygame.Surface, area: pygame.Rect, shot: Snapshot) -> None:
        """Trails, starts, links, matched windows, targets, then robots on top of all.

        Matched windows are clipped to the map's picture (a wrong merge's window may lie
        off the true map); the rest to the map's area (a disc may be wider than its tile).
        """
        rect, tile = self.true_map_geometry(area)
        picture = self.true_painter.paint(shot.world, shot.robots, tile, shot.generation)
        target.blit(picture, rect)
        at, clip = rect.topleft, target.get_clip()
        target.set_clip(rect.clip(clip))
        for flash in self.flashes:
            colour = palette.MATCH_OK if flash.event.record.correct else palette.MATCH_WRONG
            for top_left in flash.event.true_windows(shot.ws):
                render.draw_window(target, top_left, shot.ws, tile, colour, at)
        target.set_clip(area.clip(clip))
        for robot in shot.robots:
            render.draw_start(target, robot.start, tile, palette.robot_colour(robot.index), at)
        for i, j in shot.links:
            render.draw_link(target, shot.robots[i].pos, shot.robots[j].pos, tile, at)
        for robot in shot.robots:
            cell = robot.true_target()
            if cell is not None and _inside(cell, shot.world.shape):
                render.draw_target(target, cell, tile, palette.robot_colour(robot.index), at)
        for robot in shot.robots:
            colour = palette.robot_colour(robot.index)
            render.draw_robot(target, robot.pos, tile, colour, robot.true_heading, at)
        self._draw_shared_cells(target, shot, tile, at)
        target.set_clip(clip)

    def _draw_shared_cells(self, target: pygame.Surface, shot: Snapshot, tile: int, at) -> None:
        """How many robots stand on a cell they share (only the last one drawn shows)."""
        count = Counter(robot.pos for robot in shot.robots)
        for (row, col), k in count.items():
            if k > 1:
                label = self.text.render(str(k), hud.SMALL)
                box = label.get_rect(bottomleft=(at[0] + (col + 1) * tile, at[1] + row * tile + 2))
                target.fill(palette.OUTLINE, box.inflate(4, 0))
                target.blit(label, box)

    # -- panels ---------------------------------------------------------------------

    def entries(self, shot: Snapshot) -> list[Entry]:
        """Live groups and, while a merge is highlighted, the merged-away map, in key order."""
        live = {view.key for view in shot.groups}
        items = [Entry(view) for view in shot.groups]
        for flash in self.flashes:
            before = flash.event.b_before
            if before is not None and before.key not in live:
                items.append(Entry(before, flash))
        return sorted(items, key=lambda e: (e.view.key, e.ghost is not None))

    def panel_geometry(
        self, area: pygame.Rect, entries: list[Entry]
    ) -> tuple[list[pygame.Rect], int]:
        shapes = [e.view.grid.shape for e in entries]
        cells = layout.grid_cells(area, len(entries), shapes)
        tile = min(
            (layout.fit_tile(layout.map_box(c).size, s, 32) for c, s in zip(cells, shapes)),
            default=1,
        )
        return cells, tile

    def _draw_panels(self, target: pygame.Surface, area: pygame.Rect, shot: Snapshot) -> None:
        entries = self.entries(shot)
        cells, tile = self.panel_geometry(area, entries)
        used = set()
        for entry, cell in zip(entries, cells):
            key = ("ghost" if entry.ghost else "live", entry.view.uid)
            used.add(key)
            painter = self.painters.get(key) or self.painters.setdefault(
                key, render.MapPainter(self.tiles)
            )
            self._draw_panel(target, cell, entry, painter.paint(entry.view, tile), tile, shot)
        self.painters = {k: p for k, p in self.painters.items() if k in used}

    def _draw_panel(
        self, target, cell: pygame.Rect, entry: Entry, picture, tile: int, shot: Snapshot
    ) -> None:
        view = entry.view
        target.fill(palette.PANEL_BG, cell)
        self._panel_title(target, cell, entry, shot.headings == "random")
        box = layout.map_box(cell)
        picture = render.fit_surface(picture, box.size)
        scaled = picture.get_width() != view.grid.shape[1] * tile
        rect = picture.get_rect(center=box.center)
        target.blit(picture, rect)
        if scaled:
            return  # too big to mark cells on
        clip = target.get_clip()
        target.set_clip(box.clip(clip))  # an outline at the map's edge stays in its panel
        self._draw_panel_marks(target, entry, tile, rect.topleft, shot)
        target.set_clip(clip)

    def _draw_panel_marks(self, target, entry: Entry, tile: int, at, shot: Snapshot) -> None:
        """The start X, matched windows while they flash, then targets and robots (live only)."""
        view = entry.view
        render.draw_start(target, view.index_of((0, 0)), tile, palette.robot_colour(view.key), at)
        for flash in self.flashes:
            rec = flash.event.record
            colour = palette.MATCH_OK if rec.correct else palette.MATCH_WRONG
            if entry.ghost is flash:  # B's map in its own frame, unturned
                window = view.index_of(flash.event.b_window_own(shot.ws))
                render.draw_window(target, window, shot.ws, tile, colour, at)
            elif entry.ghost is None and view.key == rec.robots[0] - 1:
                render.draw_window(target, view.index_of(rec.window_a), shot.ws, tile, colour, at)
        if entry.ghost is None:
            self._draw_panel_robots(target, view, tile, at, shot)

    @staticmethod
    def _draw_panel_robots(target, view: MapView, tile: int, at, shot: Snapshot) -> None:
        """Target brackets first, then discs: a mark never hides a robot.

        No line from robot to target: it would cut across walls and tile centres,
        and the bracket's colour already says whose target it is.
        """
        robots = [shot.robots[index] for index in view.members]
        for robot in robots:
            cell = view.index_of(robot.aim) if robot.aim is not None else None
            if cell is not None and _inside(cell, view.grid.shape):
                render.draw_target(target, cell, tile, palette.robot_colour(robot.index), at)
        for robot in robots:
            colour = palette.robot_colour(robot.index)
            cell = view.index_of(robot.frame_pos)
            render.draw_robot(target, cell, tile, colour, robot.heading, at)

    def _panel_title(self, target, cell: pygame.Rect, entry: Entry, turned: bool) -> None:
        """Colour chips, the robots, and (random headings) how the frame is turned.

        The panel keeps the robots' own frame, as they know it; the turn label
        tells the viewer how to hold it against the true map.
        """
        right = cell.right - 4
        if turned:
            note = frame_note(entry.view.turn)
            right -= self.text.width(note, hud.SMALL)
            self.text.draw(target, note, (right, cell.y + 2), hud.SMALL, palette.TEXT_DIM)
            right -= 8
        x = cell.x + 4
        for index in entry.view.members:
            chip = pygame.Rect(x, cell.y + 3, 10, 10)
            target.fill(palette.robot_colour(index), chip)
            x += 12
        names = ", ".join(str(m + 1) for m in entry.view.members)
        plural = "s" if len(entry.view.members) > 1 else ""
        if entry.ghost:
            rec = entry.ghost.event.record
            label = f"robot{plural} {names}: merged into {rec.robots[0]}"
            colour = palette.TEXT_DIM
        else:
            label = f"robot{plural} {names}"
            colour = palette.TEXT
        label = self.text.clipped(label, hud.SMALL, right - x - 2)
        self.text.draw(target, label, (x + 2, cell.y + 2), hud.SMALL, colour)

    # -- what happened -------------------------------------------------------------

    def _on_merge(self, event: MergeEvent) -> None:
        rec = event.record
        self.flashes.append(Flash(event, self.now + FLASH_S))
        a, b = _members_text(rec)
        verdict = "correct" if rec.correct else "WRONG"
        colour = palette.TEXT if rec.correct else palette.MATCH_WRONG
        self.add_log(f"step {rec.step}: {a} + {b} at {rec.percent:.0f}%, {verdict}", colour)

    def _log_undone(self) -> None:
        """One line per merge the guard undid since the last look, in the "wrong" colour."""
        shot = self.snapshot
        for index, step in shot.undone[self._undone_logged :]:
            rec = shot.merges[index]
            a, b = _members_text(rec)
            self.add_log(
                f"step {step}: merge of {a} + {b} (step {rec.step}) undone", palette.MATCH_WRONG
            )
        self._undone_logged = len(shot.undone)

    def _on_finished(self) -> None:
        self._finished_logged = True
        shot = self.snapshot
        if shot.explored:
            self.add_log(f"finished: explored in {shot.step} steps", palette.FINISHED)
        else:
            self.add_log(
                f"stopped at the step cap ({shot.step}): not explored", palette.MATCH_WRONG
            )

    def add_log(self, line: str, colour=palette.TEXT) -> None:
        self.log.append((line, colour))
        del self.log[:-LOG_LINES]

    def _log_start(self) -> None:
        """Log the run's settings, once for a series of restarts at step 0 (placing robots)."""
        c = self.config
        line = f"start: {counted(c.robots, 'robot')}, WS {c.ws}, AP {c.ap:g}, seed {c.seed}"
        if self.log and self.log[-1][0] == line:
            return
        self.add_log(line, palette.TEXT_DIM)

    def show_banner(self, message: str, error: bool = True) -> None:
        self.banner = Banner(message, error, self.now + BANNER_S)

    def _caption(self) -> None:
        pygame.display.set_caption(
            f"cslam-game: {self.snapshot.world.name}, {self.config.robots} robots"
        )

    # -- commands (called by the controls) ----------------------------------------

    def handle_event(self, event: pygame.event.Event) -> None:
        """Give one event to the widgets, then to the game's keys and mouse."""
        import pygame_gui

        self.manager.process_events(event)
        if self.panel.process_event(event):
            self.apply_settings()
        if (
            event.type == pygame_gui.UI_DROP_DOWN_MENU_CHANGED
            and event.ui_element is self.panel.widgets.get("map")
        ):
            self._check_chosen_map()
        leave = event.type == pygame_gui.UI_TEXT_ENTRY_FINISHED or (
            event.type == pygame.KEYDOWN and event.key == pygame.K_ESCAPE and self.typing()
        )
        if leave:  # Enter or Esc in a text field hands the keyboard back to the game
            self.panel.release_keyboard()
            return
        controls.handle_event(self, event)

    def typing(self) -> bool:
        return self.panel.typing()

    def toggle_pause(self) -> None:
        self.paused = not self.paused
        if self.paused:
            self.runner.request(0)  # stop at once, even at full speed in the worker

    def step_once(self) -> None:
        if self.paused and not self.snapshot.finished:
            self.runner.request(1)

    def restart(self, config: SimConfig | None = None) -> bool:
        """Start the run again (with ``config`` if given); an error leaves the current run."""
        config = self.config if config is None else config
        try:
            sim = Simulation(config)
        except CslamError as err:
            self.show_banner(str(err))
            return False
        self.config = config
        self.runner.restart(sim)
        self.stats.reset()
        self.snapshot = self.runner.poll()
        self.flashes.clear()
        self.painters.clear()
        self._credit = 0.0
        self._finished_logged = False
        self._undone_logged = 0
        self.place_next = 0 if config.starts is None else self.place_next
        self.panel.show(config)
        self._log_start()
        self._caption()
        return True

    def new_starts(self) -> None:
        self.restart(self.config.replace(seed=self.config.seed + 1, starts=None))

    def apply_settings(self) -> None:
        try:
            config = self.panel.build(self.config)
        except CslamError as err:
            self.show_banner(str(err))
            return
        self.restart(config)

    def _check_chosen_map(self) -> None:
        """A bad map chosen in the drop-down is refused at once; the current one stays selected."""
        from .panel import RANDOM, _map_label

        name = self.panel.value("map")
        if name == RANDOM:
            return
        try:
            self.config.replace(map=name, starts=None).load_world()
        except CslamError as err:
            self.show_banner(str(err))
            self.panel.set_value("map", _map_label(self.config.map))

    def faster(self) -> None:
        self.speed_index = min(self.speed_index + 1, len(SPEEDS) - 1)

    def slower(self) -> None:
        self.speed_index = max(self.speed_index - 1, 0)

    def toggle_help(self) -> None:
        self.help = not self.help

    def screenshot(self) -> Path:
        """Save what the window shows as the next free ``cslam-shot-NNN.png``."""
        for k in range(1, 10_000):
            path = self.screenshot_dir / f"cslam-shot-{k:03d}.png"
            if not path.exists():
                break
        self.draw()
        try:
            pygame.image.save(self.screen, str(path))
        except (pygame.error, OSError) as err:
            self.show_banner(f"cannot save {path}: {err}")
            return path
        self.last_screenshot = path
        self.show_banner(f"saved screenshot {path}", error=False)
        self.add_log(f"saved {path}", palette.TEXT_DIM)
        return path

    def quit(self) -> None:
        self.running = False

    def resize(self, size: tuple[int, int]) -> None:
        surface = pygame.display.get_surface()
        if surface is not None:
            self.screen = surface
        self.manager.set_window_resolution(self.screen.get_size())

    def click(self, pos: tuple[int, int]) -> None:
        """Paused at step 0, a click on a free cell of the true map moves the next robot there."""
        rect, tile = self.true_map_geometry()
        if not rect.collidepoint(pos) or not self.show_hint:
            return
        cell = ((pos[1] - rect.y) // tile, (pos[0] - rect.x) // tile)
        if not self.snapshot.world.is_free(*cell):
            self.show_banner(f"cell {cell[0]},{cell[1]} is a wall: robots start on free cells")
            return
        robot = self.place_next % len(self.snapshot.robots)
        starts = [r.start for r in self.snapshot.robots]
        starts[robot] = cell
        self.place_next = (robot + 1) % len(starts)
        if self.restart(self.config.replace(starts=tuple(starts))):
            self.show_banner(f"robot {robot + 1} starts at {cell[0]},{cell[1]}", error=False)

    def close(self) -> None:
        self.runner.close()
        if isinstance(self.stats, ThreadedStats):
            self.stats.close()


def _members_text(rec: MergeRecord) -> tuple[str, str]:
    """The robots of both sides of a merge, as the log names them ("1,5" and "4")."""
    a = ",".join(map(str, rec.members[0] or (rec.robots[0],)))
    b = ",".join(map(str, rec.members[1] or (rec.robots[1],)))
    return a, b


def frame_note(turn: int) -> str:
    """A panel's turn label: the frame's north is the true north turned this far clockwise."""
    return f"frame turned {90 * (turn % 4)}°"


def comm_text(shot: Snapshot) -> str:
    """The status bar's word on communication: unlimited draws no links, so it says so."""
    if shot.comm_range is None:
        text = "comm: unlimited"
    elif shot.comm_range == 0:
        text = "comm: off"
    else:
        text = f"comm: range {shot.comm_range}"
    return text + (f", loss {shot.comm_loss:.0%}" if shot.comm_loss > 0 else "")


def _inside(cell: tuple[int, int], shape: tuple[int, int]) -> bool:
    """Whether an array cell lies in a grid of ``shape`` (marks outside would spill over)."""
    return 0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]


# -- modes ----------------------------------------------------------------------


def run_window(config: SimConfig, size: tuple[int, int], fps_cap: int = 60) -> int:
    """The interactive window; returns when the user quits."""
    app = App(config, size, threaded=True)
    try:
        run_loop(app, fps_cap)
    finally:
        app.close()
        pygame.quit()
    return 0


def run_loop(app: App, fps_cap: int, seconds: float | None = None, on_frame=None) -> int:
    """Events, update, draw, flip until quit (or ``seconds`` pass); returns frames drawn."""
    clock = pygame.time.Clock()
    frames, elapsed, quiet = 0, 0.0, 0
    while app.running and (seconds is None or elapsed < seconds):
        dt = clock.tick(fps_cap) / 1000.0
        elapsed += dt
        events = pygame.event.get()
        for event in events:
            app.handle_event(event)
        quiet = 0 if events else quiet + 1
        app.fps = clock.get_fps()
        app.update(min(dt, 0.25))
        app.draw()
        if quiet < QUIET_FRAMES or app.overlays_shown():
            pygame.display.flip()  # widgets may be animating: send the whole window
        else:
            pygame.display.update(app.live_rects())
        frames += 1
        if on_frame is not None:
            on_frame(app)
    return frames


#: after this many frames without input only the live regions are sent to the display
QUIET_FRAMES = 30

RECORD_DT = 0.25  #: seconds of game time per recorded step (how long highlights last in a GIF)


def run_headless(
    config: SimConfig,
    size: tuple[int, int],
    steps: int | None,
    screenshot: str | None,
    record: str | None,
    frame_ms: int = 200,
) -> int:
    """Step without a window, drawing every frame as the window would; save a PNG and/or a GIF."""
    from .record import GifRecorder

    app = App(config, size, resizable=False)
    app.autoplay, app.paused = False, False
    recorder = GifRecorder(record, frame_ms) if record else None
    try:
        app.update(0.0)
        if recorder:
            recorder.add(app.draw())
        while not app.snapshot.finished and (steps is None or app.snapshot.step < steps):
            app.runner.request(1)
            app.update(RECORD_DT)
            if recorder:
                recorder.add(app.draw())
        app.draw()
        if screenshot:
            save_png(app.screen, screenshot)
            print(f"wrote {screenshot} (step {app.snapshot.step}, {app.state_word()})")
        if recorder:
            recorder.save()
            print(f"wrote {record} ({len(recorder.frames)} frames)")
        if not screenshot and not record:
            print(
                f"step {app.snapshot.step}, {app.state_word()}; "
                "nothing saved (use --screenshot or --record)"
            )
    finally:
        app.close()
        pygame.quit()
    return 0


def save_png(surface: pygame.Surface, path: str) -> None:
    try:
        pygame.image.save(surface, path)
    except (pygame.error, OSError) as err:
        raise CslamError(f"cannot write {path}: {err}") from None


# -- command line ---------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    from ..cli.options import OneLineParser, add_sim_options

    parser = OneLineParser(
        prog="cslam-game",
        description="Watch robots explore a grid world and merge their maps (C-SLAM). "
        "Opens a window; with --headless renders to files instead.",
        epilog="Keys in the window: "
        + "; ".join(f"{b.label}: {b.meaning}" for b in controls.BINDINGS),
    )
    add_sim_options(parser)
    g = parser.add_argument_group("window and output")
    g.add_argument(
        "--size",
        type=_size,
        default=(1280, 800),
        metavar="WxH",
        help="window size (default 1280x800)",
    )
    g.add_argument(
        "--headless", action="store_true", help="no window: step and write --screenshot / --record"
    )
    g.add_argument(
        "--steps", type=int, default=None, help="headless: steps to run (default: to the end)"
    )
    g.add_argument(
        "--screenshot", metavar="PNG", help="headless: save the window after the steps as PNG"
    )
    g.add_argument(
        "--record", metavar="GIF", help="headless: save an animated GIF, one frame per step"
    )
    g.add_argument(
        "--frame-ms", type=int, default=200, help="GIF frame duration in ms, >= 10 (default 200)"
    )
    g.add_argument(
        "--fps", type=int, default=60, help="window frame rate cap, 0 = none (default 60)"
    )
    return parser


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not WIDTHxHEIGHT, e.g. 1280x800") from None
    if w < layout.MIN_WINDOW[0] or h < layout.MIN_WINDOW[1]:
        raise argparse.ArgumentTypeError(
            f"window must be at least {layout.MIN_WINDOW[0]}x{layout.MIN_WINDOW[1]}"
        )
    return w, h


#: image formats pygame writes, by file suffix
PNG_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tga")


def check_window_options(args: argparse.Namespace) -> None:
    """Refuse bad output options before a run, not after it (nothing lost)."""
    if args.steps is not None and args.steps < 0:
        raise CslamError(f"--steps must be 0 or more, got {args.steps}")
    if args.frame_ms < 10:  # GIF frame times are whole hundredths of a second
        raise CslamError(f"--frame-ms must be at least 10, got {args.frame_ms}")
    if args.fps < 0:
        raise CslamError(f"--fps must be 0 (no cap) or more, got {args.fps}")
    for option, path, suffixes in (
        ("--screenshot", args.screenshot, PNG_SUFFIXES),
        ("--record", args.record, (".gif",)),
    ):
        if path is not None:
            check_output_file(option, Path(path), suffixes)


def check_output_file(option: str, path: Path, suffixes: tuple[str, ...]) -> None:
    if path.is_dir():
        raise CslamError(f"{option} {path}: is a directory; give a file name")
    if path.suffix.lower() not in suffixes:
        raise CslamError(f"{option} {path}: the file name must end in {' or '.join(suffixes)}")
    if not path.parent.is_dir():
        raise CslamError(f"{option} {path}: folder {path.parent} does not exist")


def main(argv: list[str] | None = None) -> int:
    """``cslam-game``: exit 0 on success, 2 on bad input (message, no traceback)."""
    args = build_parser().parse_args(argv)
    headless = args.headless or bool(args.screenshot or args.record)
    if headless:
        os.environ["SDL_VIDEODRIVER"] = "dummy"
        os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    try:
        from ..cli.options import config_from_args

        config = config_from_args(args)
        config.load_world()
        check_window_options(args)
        if headless:
            return run_headless(
                config, args.size, args.steps, args.screenshot, args.record, args.frame_ms
            )
        return run_window(config, args.size, args.fps)
    except CslamError as err:
        print(f"cslam-game: error: {err}", file=sys.stderr)
        return 2
    except pygame.error as err:
        print(f"cslam-game: error: cannot open a window ({err}); try --headless", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
