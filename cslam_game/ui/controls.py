"""Keys and mouse: one table of bindings, and one plain function per event.

The help overlay is printed from the same table, so it always lists every key.
Tests drive ``handle_event`` with ``pygame.event.Event`` objects.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import pygame


class Commands(Protocol):
    """What the app must offer to the controls."""

    def toggle_pause(self) -> None: ...
    def step_once(self) -> None: ...
    def step_back(self) -> None: ...
    def to_start(self) -> None: ...
    def previous_event(self) -> None: ...
    def next_event(self) -> None: ...
    def toggle_merge_pause(self) -> None: ...
    def wheel(self, pos: tuple[int, int], lines: int) -> None: ...
    def drag(self, pos: tuple[int, int], rel: tuple[int, int]) -> None: ...
    def restart(self) -> None: ...
    def new_starts(self) -> None: ...
    def faster(self) -> None: ...
    def slower(self) -> None: ...
    def toggle_help(self) -> None: ...
    def screenshot(self) -> None: ...
    def quit(self) -> None: ...
    def escape(self) -> None: ...
    def inspect_next(self) -> None: ...
    def resize(self, size: tuple[int, int]) -> None: ...
    def click(self, pos: tuple[int, int]) -> None: ...
    def typing(self) -> bool: ...


@dataclass(frozen=True)
class Binding:
    keys: tuple[int, ...]
    label: str  #: how the help overlay names the keys
    meaning: str
    command: str  #: the ``Commands`` method it calls


BINDINGS: tuple[Binding, ...] = (
    Binding((pygame.K_SPACE,), "Space", "pause / resume", "toggle_pause"),
    Binding((pygame.K_RIGHT, pygame.K_s), "Right, S", "one step (while paused)", "step_once"),
    Binding((pygame.K_LEFT, pygame.K_b), "Left, B", "one step back (pauses)", "step_back"),
    Binding((pygame.K_HOME,), "Home", "back to step 0", "to_start"),
    Binding(
        (pygame.K_LEFTBRACKET,), "[", "previous event (merge, refusal, undo)", "previous_event"
    ),
    Binding((pygame.K_RIGHTBRACKET,), "]", "next event (runs on to it)", "next_event"),
    Binding((pygame.K_m,), "M", "pause at every merge: on / off", "toggle_merge_pause"),
    Binding((pygame.K_r,), "R", "restart the run", "restart"),
    Binding((pygame.K_n,), "N", "new start cells (next seed)", "new_starts"),
    Binding((pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS), "+", "faster", "faster"),
    Binding((pygame.K_MINUS, pygame.K_KP_MINUS), "-", "slower", "slower"),
    Binding((pygame.K_h,), "H", "show / hide this help", "toggle_help"),
    Binding((pygame.K_p,), "P", "save a screenshot (PNG)", "screenshot"),
    Binding((pygame.K_i,), "I", "match inspector: next unmerged pair", "inspect_next"),
    Binding((pygame.K_ESCAPE,), "Esc", "close help / inspector, else quit", "escape"),
    Binding((pygame.K_q,), "Q", "quit", "quit"),
)

_BY_KEY = {key: b.command for b in BINDINGS for key in b.keys}

#: what the mouse does, for the help overlay
MOUSE_HELP = (
    ("click map", "place the next robot (paused, step 0)"),
    ("click timeline", "show that step (the strip under the status bar)"),
    ("click best match", "inspect that pair"),
    ("wheel on log", "scroll the log"),
    ("wheel / drag on map", "zoom the true map / move it when zoomed"),
    ("Apply", "restart with the settings on the left"),
)


def help_rows() -> list[tuple[str, str]]:
    return [(b.label, b.meaning) for b in BINDINGS] + list(MOUSE_HELP)


def handle_event(app: Commands, event: pygame.event.Event) -> bool:
    """Act on one event; True when it was ours. Keys are ignored while a text field has focus."""
    if event.type == pygame.QUIT:
        app.quit()
        return True
    if event.type == pygame.VIDEORESIZE:
        app.resize((event.w, event.h))
        return True
    if event.type == pygame.KEYDOWN:
        command = _BY_KEY.get(event.key)
        if command is None or app.typing():
            return False
        getattr(app, command)()
        return True
    if event.type == pygame.MOUSEWHEEL:
        app.wheel(pygame.mouse.get_pos(), event.y)
        return True
    if event.type == pygame.MOUSEMOTION and event.buttons and event.buttons[0]:
        app.drag(event.pos, event.rel)
        return False
    if event.type == pygame.MOUSEBUTTONDOWN and event.button == 1:
        app.click(event.pos)
        return False  # the settings widgets may want the click too
    return False
