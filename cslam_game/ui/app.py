"""The game window: the controller's run, drawn by the views, driven by keys and widgets.

``App`` adds to the ``Controller`` (the run, its clock and commands) the
pygame window, the settings widgets and the drawing; ``modes.py`` runs it
interactively or headless, ``command.py`` is the ``cslam-game`` command line
(``main`` is re-exported here for the console script).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pygame

from ..config import SimConfig
from ..errors import CslamError
from ..wording import counted
from . import controls, hud, inspector_view, layout, legend, palette, panels_view, render
from .controller import Controller
from .hud import Status, Text
from .inspector import Inspector
from .modes import save_png
from .panels_view import Entry, PanelsView
from .snapshot import Snapshot
from .truemap_view import TrueMapView
from .viewport import Viewport

#: log lines the legend leaves room for when it picks its text size
LOG_KEEP = 5


class App(Controller):
    """The controller in a window; input comes in through ``handle_event``."""

    def __init__(
        self,
        config: SimConfig,
        size: tuple[int, int] = (1280, 800),
        *,
        threaded: bool = False,
        resizable: bool = True,
        sidebar: bool = True,
    ):
        self.sidebar = sidebar  #: False: no settings column, legend or log (small recordings)
        pygame.display.init()
        pygame.font.init()
        flags = pygame.RESIZABLE if resizable else 0
        self.screen = pygame.display.set_mode(size, flags)
        self.text = Text()
        self._build_widgets(config)
        self.tiles = render.TileCache()
        self.true_view = TrueMapView(self.tiles, self.text)
        self.panels_view = PanelsView(self.tiles, self.text)
        self.help = False
        self.log_rect = pygame.Rect(0, 0, 0, 0)
        self.legend_rect = pygame.Rect(0, 0, 0, 0)
        self.legend_size = legend.SIZES[0]  #: the legend's text size (``sidebar_rects``)
        self.inspector = Inspector()
        self.viewport = Viewport()  #: the true map's zoom (wheel) and pan (drag)
        self.pair_rects: list[tuple[str, pygame.Rect]] = []
        self.inspector_rects: list[pygame.Rect] = []
        self.last_screenshot: Path | None = None
        self.screenshot_dir = Path(".")
        super().__init__(config, threaded=threaded)
        self._caption()

    def _build_widgets(self, config: SimConfig) -> None:
        """The settings column for the window's size: fonts and rows scaled with it, rows
        squeezed in a short window so the column never runs into the status bar."""
        import pygame_gui

        from .panel import SettingsPanel, row_count

        lay = layout.compute(self.screen.get_size(), self.sidebar)
        self.text.set_scale(lay.scale)
        free = max(lay.sidebar.height, layout.compute(lay.size).sidebar.height) - 20
        row_h = max(16, min(round(30 * lay.scale), free // row_count()))
        font = max(9, min(round(14 * lay.scale), row_h - 10))
        kinds = ("label", "button", "text_entry_line", "drop_down_menu", "horizontal_slider")
        theme = {k: {"font": {"name": "noto_sans", "size": str(font)}} for k in kinds}
        self.manager = pygame_gui.UIManager(self.screen.get_size(), theme)
        rect = pygame.Rect(0, 0, lay.sidebar.width, 0)
        label_w = round(104 * font / 14)  # "guard overlap" fits at any scale
        self.panel = SettingsPanel(self.manager, rect, config, row_h, label_w)

    def update(self, dt: float) -> None:
        super().update(dt)
        self.manager.update(dt)

    @property
    def layout(self) -> layout.Layout:
        return layout.compute(self.screen.get_size(), self.sidebar)

    @property
    def painters(self) -> dict:
        return self.panels_view.painters

    # -- drawing --------------------------------------------------------------------

    def draw(self, target: pygame.Surface | None = None) -> pygame.Surface:
        """Draw the whole window (onto the screen unless ``target`` is given)."""
        target = self.screen if target is None else target
        target.fill(palette.BACKGROUND)
        lay = layout.compute(target.get_size(), self.sidebar)
        shot, flashes, refusals = self.snapshot, self.shown_flashes(), self.shown_refusals()
        self.true_view.draw(
            target, lay.true_map, shot, flashes, self.history.lengths, refusals,
            self.viewport.zoom, self.viewport.pan,
        )  # fmt: skip
        self.panels_view.draw(target, lay.panels, shot, flashes, refusals)
        self.legend_rect, self.log_rect = self.sidebar_rects(lay)
        if self.legend_rect.height and self.sidebar:
            legend.draw(
                target, self.legend_rect, self.text, len(shot.robots), self.legend_size, self.tiles
            )
        if self.log_rect.height and self.sidebar:
            lines = self.log.upto(shot.step)
            hud.draw_log(target, self.log_rect, self.text, lines, self.log.scroll)
        self.pair_rects = hud.draw_status(target, lay.status, self.text, self.status())
        hud.draw_timeline(target, layout.timeline_rect(lay.status), self.timeline())
        self._draw_inspector(target, lay)
        if self.sidebar:
            self.manager.draw_ui(target)
        if self.banner:
            hud.draw_banner(
                target, self.banner_area(lay), self.text, self.banner.message, self.banner.error
            )
        if self.show_hint and not self.help and self.inspector.pair is None:
            keep_clear = self.robot_rects() + ([self.banner_rect(lay)] if self.banner else [])
            hud.draw_hint(target, lay.true_map, self.text, self.hint_lines(), keep_clear)
        if self.help:
            hud.draw_help(target, self.text, controls.help_rows())
        return target

    def sidebar_rects(self, lay: layout.Layout) -> tuple[pygame.Rect, pygame.Rect]:
        """The legend and the log below the settings; each empty where it does not fit
        (the legend's text size: ``legend.fit``, kept in ``legend_size``)."""
        side = lay.sidebar.inflate(-2 * layout.GAP, 0)
        top, bottom = self.panel.bottom, lay.status.y - self.text.px(6)
        gap = self.text.px(6)
        room, keep = bottom - top, gap + hud.log_height(self.text, LOG_KEEP)
        robots = len(self.snapshot.robots)
        legend_rect = pygame.Rect(side.x, top, side.width, 0)
        fitted = legend.fit(self.text, side.width, robots, room, keep)
        if fitted is not None:
            self.legend_size, legend_rect.height = fitted
            top = legend_rect.bottom + gap
        log = pygame.Rect(side.x, top, side.width, max(bottom - top, 0))
        if log.height < 3 * self.text.line(hud.SMALL):
            log.height = 0  # not even a title and two lines
        return legend_rect, log

    @staticmethod
    def banner_area(lay: layout.Layout) -> pygame.Rect:
        return pygame.Rect(lay.sidebar.right, 0, lay.size[0] - lay.sidebar.right, lay.status.y)

    def banner_rect(self, lay: layout.Layout) -> pygame.Rect:
        """Where the banner's bar is drawn (the hint keeps clear of it)."""
        return hud.banner_box(self.banner_area(lay), self.text, self.banner.message)

    def _draw_inspector(self, target: pygame.Surface, lay: layout.Layout) -> None:
        running = not self.paused and self.cursor is None and self.autoplay
        got = self.inspector.result(self.snapshot, running, self.now)
        if got is None:
            return
        rect = lay.true_map.union(lay.panels)
        a_map = None
        for view in self.snapshot.groups:
            if view.key == got.robots[0] - 1:
                a_map = (view.grid, view.origin)
        scale = layout.ui_scale(lay.size)
        late = self.inspector.step != self.snapshot.step
        note = f"at step {self.inspector.step}, updating" if late else ""
        self.inspector_rects = inspector_view.draw_inspector(
            target, rect, self.text, self.tiles, got, a_map, scale, note
        )

    def frame_key(self) -> tuple:
        """What the picture depends on besides the widgets: unchanged, the frame need not be
        drawn again (paused and idle, the window then costs next to nothing)."""
        return (
            id(self.snapshot),
            self.cursor,
            self.paused,
            self.speed_index,
            id(self.banner),
            len(self.log),
            self.log.scroll,
            self.help,
            self.inspector.pair,
            self.place_next,
            self.pause_at_merge,
            self.stats.version,
            self.viewport.zoom,
            self.viewport.pan,
            tuple(id(f) for f in self.flashes),
            self.screen.get_size(),
        )

    def overlays_shown(self) -> bool:
        """Something drawn over several regions (help, hint, banner) or a text field is active."""
        return (
            self.help
            or self.show_hint
            or self.banner is not None
            or self.typing()
            or self.inspector.pair is not None
        )

    def live_rects(self) -> list[pygame.Rect]:
        """The regions that change while a run plays: maps, status bar, legend and log."""
        lay = self.layout
        below = self.panel.bottom
        side = pygame.Rect(0, below, lay.sidebar.width, max(lay.status.y - below, 0))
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
            refused=shot.refusal_count,
            ending=shot.ending,
            comm=comm_text(shot),
            fps=self.fps,
            speed=speed,
            pairs=pairs,
            ap=shot.ap,
            title=f"{shot.world.name} · {counted(len(shot.robots), 'robot')} · WS {shot.ws} · "
            f"AP {shot.ap:g} · seed {self.config.seed}",
        )

    def timeline(self) -> hud.Timeline:
        return hud.Timeline(
            shown=self.snapshot.step,
            head=self.head_step,
            events=list(self.history.events),
            pause_at_merge=self.pause_at_merge,
        )

    # -- geometry (for clicks and tests) ----------------------------------------------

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
        return self.viewport.geometry(area, self.snapshot.world.shape)

    def entries(self, shot: Snapshot) -> list[Entry]:
        return panels_view.entries(shot, self.shown_flashes())

    def panel_geometry(
        self, area: pygame.Rect, entries: list[Entry]
    ) -> tuple[list[pygame.Rect], int]:
        return panels_view.geometry(area, entries, self.panels_view.label_h)

    # -- commands the window adds -----------------------------------------------------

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

    def restart(self, config: SimConfig | None = None) -> bool:
        if not super().restart(config):
            return False
        self.panels_view.clear()
        self.panel.show(self.config)
        self._caption()
        return True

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

    def toggle_help(self) -> None:
        self.help = not self.help

    def inspect_next(self) -> None:
        """I: the match inspector on the next unmerged pair, best match first."""
        pairs = [(a + 1, b + 1) for (a, b), _ in self.stats.percents(self.snapshot)]
        if not pairs:
            self.show_banner("no pair to inspect: every robot shares one map", error=False)
        self.inspector.cycle(pairs)

    def escape(self) -> None:
        """Esc: close the help or the inspector; with neither open, quit."""
        if self.help:
            self.help = False
        elif self.inspector.pair is not None:
            self.inspector.close()
        else:
            self.quit()

    def screenshot(self) -> Path:
        """Save what the window shows as the next free ``cslam-shot-NNN.png``."""
        for k in range(1, 10_000):
            path = self.screenshot_dir / f"cslam-shot-{k:03d}.png"
            if not path.exists():
                break
        self.draw()
        try:
            save_png(self.screen, str(path))  # whole or not at all (a full disk says so)
        except CslamError as err:
            self.show_banner(str(err))
            return path
        self.last_screenshot = path
        self.show_banner(f"saved screenshot {path}", error=False)
        self.add_log(f"saved {path}", palette.TEXT_DIM)
        return path

    def resize(self, size: tuple[int, int]) -> None:
        """A new window size: the settings column is built again at its scale (its
        widgets show the run's settings)."""
        surface = pygame.display.get_surface()
        if surface is not None:
            self.screen = surface
        self.panels_view.clear()
        self._build_widgets(self.config)

    def wheel(self, pos: tuple[int, int], lines: int) -> None:
        """The mouse wheel scrolls the log (up: older lines) or zooms the true map."""
        lay = self.layout
        if self.log_rect.collidepoint(pos):
            self.log.scroll_by(lines)
        elif lay.true_map.collidepoint(pos):
            self.viewport.zoom_at(lay.true_map, self.snapshot.world.shape, pos, lines)

    def drag(self, pos: tuple[int, int], rel: tuple[int, int]) -> None:
        """Dragging with the left button held pans the zoomed true map."""
        lay = self.layout
        if lay.true_map.collidepoint(pos):
            self.viewport.pan_by(lay.true_map, self.snapshot.world.shape, rel)

    @property
    def zoom(self) -> int:
        return self.viewport.zoom

    def click(self, pos: tuple[int, int]) -> None:
        """A click on the timeline jumps there; paused at step 0, a click on a free cell of
        the true map moves the next robot there."""
        strip = layout.timeline_rect(self.layout.status)
        if strip.collidepoint(pos):
            self.jump_to(hud.timeline_step(strip, self.head_step, pos[0]))
            return
        for name, rect in self.pair_rects:
            if rect.collidepoint(pos):
                a, b = (int(v) for v in name.split("-"))
                self.inspector.open((a, b))
                return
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

    def _caption(self) -> None:
        pygame.display.set_caption(
            f"cslam-game: {self.snapshot.world.name}, {counted(self.config.robots, 'robot')}"
        )


def comm_text(shot: Snapshot) -> str:
    """The status bar's word on communication: unlimited draws no links, so it says so."""
    if shot.comm_range is None:
        text = "comm: unlimited"
    elif shot.comm_range == 0:
        text = "comm: off"
    else:
        text = f"comm: range {shot.comm_range}"
    return text + (f", loss {shot.comm_loss:.0%}" if shot.comm_loss > 0 else "")


def main(argv: list[str] | None = None) -> int:
    """``cslam-game`` (the console script, ``entry.game``, calls this): see ``command.py``."""
    from .command import main as command_main

    return command_main(argv)


if __name__ == "__main__":  # pragma: no cover - ``python -m cslam_game.ui.app``
    sys.exit(main())
