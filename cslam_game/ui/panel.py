"""The settings column (pygame_gui): widgets built from ``SimConfig``'s fields.

Robot count, WS and AP are sliders; the map, landmark table and strategy are
drop-downs whose choices come from ``maps/``, ``landmarks.TABLES`` and
``planning.STRATEGIES``; any other field (added to ``SimConfig`` later) gets a
generic widget from its default's type. ``build`` turns the widgets into a
``SimConfig`` exactly as the CLI would, so a bad value raises the same
``ConfigError``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import pygame
import pygame_gui
from pygame_gui.elements import (
    UIButton,
    UIDropDownMenu,
    UIHorizontalSlider,
    UILabel,
    UITextEntryLine,
)

from ..config import SimConfig
from ..core import landmarks, mapfile, planning
from ..core.world import WorldMap
from ..errors import ConfigError

RANDOM = "random"
#: a random map is like the thesis's: about 100 free cells on a 15 x 15 grid
RANDOM_SIZE, RANDOM_FREE = 15, 100
#: fields the panel does not show: starts are placed by clicking on the map
HIDDEN = ("starts",)

ROW_H = 30
LABEL_W = 88
PAD = 10


@dataclass(frozen=True)
class SliderSpec:
    low: int
    high: int
    label: str


SLIDERS = {
    "robots": SliderSpec(1, 16, "robots"),
    "ws": SliderSpec(2, 8, "WS"),
    "ap": SliderSpec(0, 100, "AP %"),
}


#: communication ranges offered (the CLI's ``none``, the thesis's unlimited radio, is
#: worded as the status bar words it)
UNLIMITED = "unlimited"
COMM_RANGES = [UNLIMITED, "0", "2", "4", "6", "8", "10", "15", "20", "30"]
HEADINGS = ["north", "random"]


def choices_for(name: str) -> list[str] | None:
    """Drop-down choices of a field, read from the core (None: not a choice field)."""
    if name == "strategy":
        return list(planning.STRATEGIES)
    if name == "headings":
        return list(HEADINGS)
    if name == "comm_range":
        return list(COMM_RANGES)
    if name == "landmarks":
        return sorted(landmarks.TABLES)
    return None


def map_choices(current: object) -> list[str]:
    """The maps in ``maps/``, the current map if it came from elsewhere, and ``random``."""
    names = mapfile.list_maps()
    if isinstance(current, str) and current not in names:
        names.append(current)
    elif not isinstance(current, (str, WorldMap)):
        names.append(str(current))
    return names + [RANDOM]


def random_map(seed: int) -> WorldMap:
    """The generated map for ``random`` (the same seed gives the same map)."""
    return mapfile.generate_map(RANDOM_SIZE, RANDOM_FREE, seed)


def row_count() -> int:
    """Rows the column needs: the title, one per shown field, Apply."""
    return 2 + sum(f.name not in HIDDEN for f in fields(SimConfig))


class SettingsPanel:
    """The widgets for one ``SimConfig``; ``build`` reads them back into a new one."""

    def __init__(
        self,
        manager: pygame_gui.UIManager,
        rect: pygame.Rect,
        config: SimConfig,
        row_h: int = ROW_H,
        label_w: int = LABEL_W,
    ):
        self.manager = manager
        self.rect = rect
        self.row_h, self.label_w = row_h, label_w
        self.widgets: dict[str, object] = {}
        self.labels: dict[str, UILabel] = {}
        self.sliders: dict[str, SliderSpec] = {}  #: each slider's range as built
        self._y = rect.y + PAD
        head = pygame.Rect(rect.x + PAD, self._y, rect.width - 2 * PAD, row_h - 4)
        UILabel(head, "Settings", manager)
        self._y += row_h - 4
        self._add_dropdown("map", "map", map_choices(config.map), _map_label(config.map))
        for f in fields(SimConfig):
            if f.name not in HIDDEN and f.name != "map":
                self._add_field(f.name, getattr(config, f.name), f.default)
        self.apply = UIButton(
            pygame.Rect(rect.x + PAD, self._y + 4, rect.width - 2 * PAD, row_h - 2),
            "Apply (restart)",
            manager,
        )
        self.bottom = self._y + row_h + 10

    # -- building -----------------------------------------------------------------

    def _add_field(self, name: str, value, default) -> None:
        if name in SLIDERS:
            self._add_slider(name, SLIDERS[name], value)
        elif choices_for(name) is not None:
            options = choices_for(name)
            shown = _choice_label(name, value)
            if shown not in options:  # a value from the command line the list lacks
                options.append(shown)
            self._add_dropdown(name, name.replace("_", " "), options, shown)
        elif isinstance(default, bool):
            self._add_dropdown(
                name, name.replace("_", " "), ["on", "off"], "on" if value else "off"
            )
        else:
            self._add_entry(name, name.replace("_", " "), "" if value is None else str(value))

    def _cells(self) -> tuple[pygame.Rect, pygame.Rect]:
        x, y, w = self.rect.x + PAD, self._y, self.rect.width - 2 * PAD
        h, lw = self.row_h, self.label_w
        self._y += h
        return pygame.Rect(x, y, lw, h - 4), pygame.Rect(x + lw, y, w - lw, h - 4)

    def _add_slider(self, name: str, spec: SliderSpec, value) -> None:
        label_rect, rect = self._cells()
        start = int(round(value))
        # a value from the command line beyond the range (--robots 100) widens it, as a
        # drop-down gains the value it lacks: clamping would show 16 and Apply would restart
        # with 16 without a word
        spec = SliderSpec(min(spec.low, start), max(spec.high, start), spec.label)
        self.sliders[name] = spec
        self.labels[name] = UILabel(label_rect, f"{spec.label} {start}", self.manager)
        self.widgets[name] = UIHorizontalSlider(rect, start, (spec.low, spec.high), self.manager)

    def _add_dropdown(self, name: str, label: str, options: list[str], value: str) -> None:
        label_rect, rect = self._cells()
        self.labels[name] = UILabel(label_rect, label, self.manager)
        start = value if value in options else options[0]
        self.widgets[name] = UIDropDownMenu(options, start, rect, self.manager)

    def _add_entry(self, name: str, label: str, value: str) -> None:
        label_rect, rect = self._cells()
        self.labels[name] = UILabel(label_rect, label, self.manager)
        entry = UITextEntryLine(rect, self.manager, placeholder_text="auto")
        entry.set_text(value)
        self.widgets[name] = entry

    # -- reading ------------------------------------------------------------------

    def process_event(self, event: pygame.event.Event) -> bool:
        """Keep slider labels current; True when Apply was pressed."""
        if event.type == pygame_gui.UI_HORIZONTAL_SLIDER_MOVED:
            for name, widget in self.widgets.items():
                if widget is event.ui_element:
                    self.labels[name].set_text(
                        f"{self.sliders[name].label} {int(widget.get_current_value())}"
                    )
        return event.type == pygame_gui.UI_BUTTON_PRESSED and event.ui_element is self.apply

    def value(self, name: str) -> str | int:
        widget = self.widgets[name]
        if isinstance(widget, UIHorizontalSlider):
            return int(round(widget.get_current_value()))
        if isinstance(widget, UIDropDownMenu):
            return widget.selected_option[0]
        return widget.get_text().strip()

    def set_value(self, name: str, value) -> None:
        """Set a widget as a user would (tests, and the app after N changes the seed)."""
        widget = self.widgets[name]
        if isinstance(widget, UIHorizontalSlider):
            spec = self.sliders[name]
            widget.set_current_value(min(max(int(value), spec.low), spec.high))
            self.labels[name].set_text(f"{spec.label} {int(widget.get_current_value())}")
        elif isinstance(widget, UIDropDownMenu):
            widget.selected_option = (str(value), str(value))
            widget.rebuild()
        else:
            widget.set_text(str(value))

    def show(self, config: SimConfig) -> None:
        """Make the widgets show ``config`` (after a restart by key, click or code)."""
        for name in self.widgets:
            value = _map_label(config.map) if name == "map" else getattr(config, name)
            if choices_for(name) is not None:
                value = _choice_label(name, value)
            if isinstance(value, bool):
                value = "on" if value else "off"
            value = "" if value is None else value
            if str(self.value(name)) != str(value):  # rebuilding a widget is not free
                self.set_value(name, value)

    def release_keyboard(self) -> None:
        """Leave any text field, so the game's keys work again."""
        for widget in self.widgets.values():
            if isinstance(widget, UITextEntryLine) and widget.is_focused:
                widget.unfocus()

    def typing(self) -> bool:
        """True while a text field has the keyboard (game keys must not fire then)."""
        return any(isinstance(w, UITextEntryLine) and w.is_focused for w in self.widgets.values())

    def build(self, base: SimConfig) -> SimConfig:
        """The ``SimConfig`` the widgets describe; raises ConfigError or MapError when invalid."""
        changes = {}
        for f in fields(SimConfig):
            if f.name in self.widgets and f.name != "map":
                changes[f.name] = _parse(f.name, self.value(f.name), f.default)
        changes["map"] = self._map(base, changes.get("seed", base.seed))
        if changes["robots"] != base.robots or not same_map(changes["map"], base.map):
            changes["starts"] = None
        return base.replace(**changes)

    def _map(self, base: SimConfig, seed: int):
        name = self.value("map")
        if name != RANDOM:
            return name
        if isinstance(base.map, WorldMap) and seed == base.seed:
            return base.map  # the map on screen (a generated one, or one given in code)
        return random_map(seed)


def same_map(a: object, b: object) -> bool:
    """Whether two ``SimConfig.map`` values name the same map (WorldMaps compare by content)."""
    if isinstance(a, WorldMap) or isinstance(b, WorldMap):
        if not (isinstance(a, WorldMap) and isinstance(b, WorldMap)):
            return False
        return a is b or (
            a.name == b.name and a.free.shape == b.free.shape and bool((a.free == b.free).all())
        )
    return str(a) == str(b)


def _choice_label(name: str, value) -> str:
    """A choice field's value as its drop-down shows it (``UNLIMITED`` for no limit)."""
    return UNLIMITED if value is None else str(value)


def _map_label(current: object) -> str:
    return RANDOM if isinstance(current, WorldMap) else str(current)


def _parse(name: str, text, default):
    """A widget's text as the field's type (the default's type; empty means None)."""
    if not isinstance(text, str):
        return text
    if isinstance(default, bool):
        return text == "on"
    if name == "comm_range":
        return None if text == UNLIMITED else int(text)
    if choices_for(name) is not None:
        return text
    if text == "" or text.lower() in ("auto", "none"):
        if default is None:
            return None
        raise ConfigError(f"{name} needs a value")
    kind = type(default) if default is not None else int
    try:
        return kind(text) if kind in (int, float, str) else int(text)
    except ValueError:
        raise ConfigError(
            f"{name} must be a {'whole number' if kind is int else 'number'}, got {text!r}"
        ) from None
