"""Text on screen: fonts, the status bar, log, help overlay, banner and timeline strip
(the legend is ``legend.py``).

Fonts are pygame's bundled default font (``Font(None, size)``), each size
created once; rendered strings are cached, since most of them repeat from
frame to frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from . import palette

SMALL, NORMAL, LARGE = 16, 20, 28


class Text:
    """Fonts by size and a bounded cache of rendered strings.

    Sizes are given at 1280x800 (SMALL, NORMAL, LARGE); ``scale`` (set from the window's
    size) multiplies them, so text stays readable on large screens.
    """

    def __init__(self, scale: float = 1.0) -> None:
        self._fonts: dict[int, pygame.font.Font] = {}
        self._cache: dict[tuple, pygame.Surface] = {}
        self.wrapped: dict[tuple, list[str]] = {}  #: ``wrap_words``'s results
        self.scale = scale

    def set_scale(self, scale: float) -> None:
        if scale != self.scale:
            self.scale = scale
            self._fonts.clear()
            self._cache.clear()

    def px(self, value: float) -> int:
        """A length given at 1280x800, at the current scale."""
        return round(value * self.scale)

    def line(self, size: int = NORMAL) -> int:
        """The height of a line of text of ``size``."""
        return self.font(size).get_height()

    def font(self, size: int) -> pygame.font.Font:
        font = self._fonts.get(size)
        if font is None:
            font = self._fonts[size] = pygame.font.Font(None, round(size * self.scale))
        return font

    def render(self, text: str, size: int = NORMAL, colour=palette.TEXT) -> pygame.Surface:
        key = (text, size, colour)
        surface = self._cache.get(key)
        if surface is None:
            if len(self._cache) > 1000:
                self._cache.clear()
            surface = self._cache[key] = self.font(size).render(text, True, colour)
        return surface

    def draw(
        self, target: pygame.Surface, text: str, pos, size: int = NORMAL, colour=palette.TEXT
    ) -> pygame.Rect:
        return target.blit(self.render(text, size, colour), pos)

    def width(self, text: str, size: int = NORMAL) -> int:
        return self.font(size).size(text)[0]

    def clipped(self, text: str, size: int, max_width: int) -> str:
        """``text`` shortened with an ellipsis to fit ``max_width`` pixels (measured, not drawn)."""
        if self.width(text, size) <= max_width:
            return text
        low, high = 0, len(text)  # the longest prefix that fits, by bisection
        while low < high:
            mid = (low + high + 1) // 2
            if self.width(text[:mid] + "…", size) <= max_width:
                low = mid
            else:
                high = mid - 1
        return text[:low] + "…"


@dataclass
class Status:
    """What the status bar says (built by the app from the snapshot)."""

    step: int
    state: str  #: "running", "paused" or "finished"
    merges: int
    wrong: int
    fps: float
    speed: str
    pairs: list[tuple[str, float | None]]  #: ("1-2", percent), best first
    ap: float
    title: str
    guard: bool = False  #: the merge guard is on
    undone: int = 0  #: merges the guard undid
    comm: str = ""  #: "comm: unlimited", "comm: range 6", ...
    #: distinct refused alignments so far: one log line each (the engine's ``refused_merges``
    #: counts every attempt, thousands a step on big maps, and matches nothing on screen)
    refused: int = 0
    ending: str | None = None  #: at the end: success or not, its step, the map's accuracy


_STATE_COLOUR = {"running": palette.RUNNING, "paused": palette.PAUSED, "finished": palette.FINISHED}


def draw_status(target: pygame.Surface, rect: pygame.Rect, text: Text, s: Status) -> list:
    """The status bar's two lines; returns the best-match entries' (name, rect)."""
    target.fill(palette.PANEL_BG, rect)
    x, y = rect.x + 10, rect.y + text.px(5)
    second = y + text.line(NORMAL) + text.px(2)
    parts = [
        (f"step {s.step}", palette.TEXT),
        (s.state, _STATE_COLOUR.get(s.state, palette.TEXT)),
        (f"merges {s.merges}", palette.TEXT),
        (f"wrong {s.wrong}", palette.MATCH_WRONG if s.wrong else palette.TEXT),
        (f"refused {s.refused}", palette.REFUSED if s.refused else palette.TEXT),
        *_guard_parts(s),
        (s.comm, palette.TEXT_DIM),
        (f"speed {s.speed}", palette.TEXT),
        (f"{s.fps:.0f} fps" if s.fps > 0 else "", palette.TEXT_DIM),
        ("H: help", palette.TEXT_DIM),
        (s.title, palette.TEXT_DIM),  # last: the first part to go in a narrow window
    ]
    for label, colour in parts:
        if not label:
            continue
        width = text.width(label, NORMAL)
        if x + width > rect.right - 10 and label == s.title and rect.right - 10 - x > 60:
            label = text.clipped(label, NORMAL, rect.right - 10 - x)  # the title, shortened
        elif x + width > rect.right - 10:
            break  # the rest would run off the bar
        x = text.draw(target, label, (x, y), NORMAL, colour).right + text.px(18)
    if s.ending:
        colour = palette.FINISHED if s.ending.startswith("success") else palette.MATCH_WRONG
        text.draw(
            target, text.clipped(s.ending, SMALL, rect.width - 20), (rect.x + 10, second),
            SMALL, colour,
        )  # fmt: skip
        return []
    line = pygame.Rect(rect.x + 10, second, rect.width - 20, text.line(SMALL))
    return draw_pairs(target, line, text, s)


def draw_pairs(target: pygame.Surface, line: pygame.Rect, text: Text, s: Status) -> list:
    """The best-match line, entry by entry; returns (pair name, rect) of each entry drawn
    (a click on one opens the match inspector)."""
    x = text.draw(target, f"best match (AP {s.ap:g}%):", line.topleft, SMALL, palette.TEXT_DIM)
    x = x.right + 8
    if not s.pairs:
        text.draw(target, "all robots share one map", (x, line.y), SMALL, palette.TEXT_DIM)
        return []
    hits = []
    shown = [(name, p) for name, p in s.pairs if p is not None and p >= 0]
    for name, p in shown:
        label = f"{name} {p:.0f}%"
        w = text.width(label, SMALL)
        if x + w > line.right - text.px(40):
            text.draw(target, "…", (x, line.y), SMALL, palette.TEXT_DIM)
            return hits
        colour = palette.TEXT if p >= s.ap else palette.TEXT_DIM
        hits.append((name, text.draw(target, label, (x, line.y), SMALL, colour)))
        x += w + text.px(12)
    rest = _pairs_text([(n, p) for n, p in s.pairs if p is None or p < 0])
    if rest != "all robots share one map":
        text.draw(target, text.clipped(rest, SMALL, max(line.right - x, 0)), (x, line.y), SMALL,
                  palette.TEXT_DIM)  # fmt: skip
    return hits


def _guard_parts(s: Status) -> list[tuple[str, tuple]]:
    """The guard's state (when on) and the undone merges (always: 0 without the guard)."""
    parts = [("guard on", palette.TEXT_DIM)] if s.guard else []
    return parts + [(f"undone {s.undone}", palette.MATCH_WRONG if s.undone else palette.TEXT)]


def _pairs_text(pairs: list[tuple[str, float | None]]) -> str:
    """Known percentages best first, then how many pairs wait (maps below WS x WS, or computing)."""
    if not pairs:
        return "all robots share one map"
    shown = [f"{name} {p:.0f}%" for name, p in pairs if p is not None and p >= 0]
    small = sum(p is not None and p < 0 for _, p in pairs)
    pending = sum(p is None for _, p in pairs)
    if small:
        shown.append(f"{small} pair{'s' * (small > 1)} wait for WS x WS maps")
    if pending:
        shown.append(f"{pending} computing…")
    return "  ".join(shown)


def draw_log(
    target: pygame.Surface,
    rect: pygame.Rect,
    text: Text,
    lines: list[tuple[str, tuple]],
    scroll: int = 0,
) -> None:
    """The newest lines that fit (``scroll`` lines further up), oldest at the top.

    A line too long for the column wraps onto the next (indented), never cut off.
    """
    row, tall = _log_rows(text)
    fit = max(0, (rect.height - row - 1 - tall) // row + 1)  # the last one stays inside
    wrapped: list[tuple[str, tuple]] = []
    for line, colour in lines:
        for k, part in enumerate(wrap_words(text, line, SMALL, rect.width, text.px(10))):
            wrapped.append((("  " if k else "") + part, colour))
    end = max(len(wrapped) - scroll, min(fit, len(wrapped)))
    title = "log" if end == len(wrapped) else f"log (scrolled {len(wrapped) - end} up)"
    text.draw(target, title, (rect.x, rect.y), SMALL, palette.TEXT_DIM)
    y = rect.y + row + 1
    for line, colour in wrapped[max(0, end - fit) : end] if fit else []:
        text.draw(target, line, (rect.x, y), SMALL, colour)
        y += row


def _log_rows(text: Text) -> tuple[int, int]:
    """The log's row pitch and a drawn line's height (a little taller than the pitch)."""
    return text.line(SMALL) - 1, text.render("Ag", SMALL).get_height()


def log_height(text: Text, lines: int) -> int:
    """The height ``draw_log`` needs for its title and ``lines`` lines."""
    row, tall = _log_rows(text)
    return row + 1 + (lines - 1) * row + tall


def wrap_words(text: Text, line: str, size: int, width: int, indent: int = 0) -> list[str]:
    """``line`` on as many lines of ``width`` pixels as it needs (later lines ``indent``
    narrower); a single word wider than a line is cut with an ellipsis. Cached: the log
    wraps the same lines every frame."""
    key = (line, size, width, indent, text.scale)
    cached = text.wrapped.get(key)
    if cached is None:
        if len(text.wrapped) > 2000:
            text.wrapped.clear()
        cached = text.wrapped[key] = _wrap(text, line, size, width, indent)
    return cached


def _wrap(text: Text, line: str, size: int, width: int, indent: int) -> list[str]:
    out: list[str] = []
    current = ""
    for word in line.split(" "):
        room = width - (indent if out else 0)
        trial = f"{current} {word}" if current else word
        if text.width(trial, size) <= room or not current:
            current = trial
        else:
            out.append(current)
            current = word
    out.append(current)
    return [text.clipped(part, size, width - (indent if k else 0)) for k, part in enumerate(out)]


def draw_help(target: pygame.Surface, text: Text, rows: list[tuple[str, str]]) -> None:
    """A dimmed box in the middle listing every key."""
    w, h = target.get_size()
    row = text.line(NORMAL) + text.px(4)
    key_w = max(text.width(keys, NORMAL) for keys, _ in rows) + text.px(20)
    what_w = max(text.width(what, NORMAL) for _, what in rows)
    box = pygame.Rect(0, 0, min(w - 8, key_w + what_w + text.px(40)), text.px(60) + row * len(rows))
    box.center = (w // 2, h // 2)
    shade = pygame.Surface(box.size, pygame.SRCALPHA)
    shade.fill((10, 12, 16, 235))
    target.blit(shade, box)
    pygame.draw.rect(target, palette.TEXT_DIM, box, 1)
    text.draw(target, "Keys", (box.x + text.px(20), box.y + text.px(14)), LARGE)
    y = box.y + text.px(46)
    for keys, what in rows:
        text.draw(target, keys, (box.x + text.px(20), y), NORMAL, palette.PAUSED)
        x = box.x + text.px(20) + key_w
        text.draw(target, text.clipped(what, NORMAL, box.right - x - 8), (x, y), NORMAL)
        y += row


def banner_bar(rect: pygame.Rect, text: Text | None = None) -> pygame.Rect:
    """The banner's bar along the foot of ``rect``."""
    h = 28 if text is None else text.line(NORMAL) + text.px(10)
    return pygame.Rect(rect.x, rect.bottom - h, rect.width, h)


def banner_box(rect: pygame.Rect, text: Text, message: str) -> pygame.Rect:
    """The banner's bar for ``message``: one line, or as many as it wraps to."""
    bar = banner_bar(rect, text)
    bar.height *= len(wrap_words(text, message, NORMAL, rect.width - 20))
    bar.bottom = rect.bottom
    return bar


def draw_banner(
    target: pygame.Surface, rect: pygame.Rect, text: Text, message: str, error: bool
) -> None:
    """One line across the bottom of ``rect``: red for an error, blue for information."""
    lines = wrap_words(text, message, NORMAL, rect.width - 20)
    bar = banner_box(rect, text, message)
    target.fill(palette.BANNER_ERROR if error else palette.BANNER_INFO, bar)
    y = bar.y + text.px(5)
    for line in lines:
        y = text.draw(target, line, (bar.x + 10, y), NORMAL).bottom + text.px(10) - 2


def draw_hint(
    target: pygame.Surface, rect: pygame.Rect, text: Text, lines: list[str], keep_clear=()
) -> pygame.Rect:
    """A note over the true map (the start hint): at its foot, else its head, else its
    centre, the first place that covers none of the ``keep_clear`` rects (the robots)."""
    surfaces = [text.render(line, NORMAL) for line in lines]
    row = text.line(NORMAL) + text.px(2)
    box = pygame.Rect(0, 0, max(s.get_width() for s in surfaces) + 30, row * len(lines) + 20)
    for place in ("midbottom", "midtop", "center"):
        setattr(box, place, getattr(rect, place))
        if box.collidelist(list(keep_clear)) < 0:
            break
    shade = pygame.Surface(box.size, pygame.SRCALPHA)
    shade.fill((10, 12, 16, 215))
    target.blit(shade, box)
    y = box.y + 10
    for s in surfaces:
        target.blit(s, (box.centerx - s.get_width() // 2, y))
        y += row
    return box


@dataclass(frozen=True)
class Timeline:
    """What the timeline strip shows: the recorded steps, the events, the shown step."""

    shown: int
    head: int
    events: list  #: ``timeline.Event``s, oldest first
    pause_at_merge: bool = False


TICK_W = 3  #: an event tick's width on the timeline strip (pixels)


def timeline_x(rect: pygame.Rect, head: int, step: int) -> int:
    return rect.x + round((rect.width - 1) * step / max(head, 1))


def timeline_step(rect: pygame.Rect, head: int, x: int) -> int:
    """The step under ``x`` on the strip (the inverse of ``timeline_x``)."""
    frac = (x - rect.x) / max(rect.width - 1, 1)
    return max(0, min(head, round(frac * max(head, 0))))


def draw_timeline(target: pygame.Surface, rect: pygame.Rect, t: Timeline) -> None:
    """Steps 0 to the newest left to right: event ticks (``TICK_W`` wide; merges and undos
    full height, over refusals' half ticks), the shown step as a bright bar."""
    from .timeline import MERGE, REFUSAL, UNDO

    target.fill(palette.BACKGROUND, rect)
    pygame.draw.rect(target, palette.TEXT_DIM, rect, 1)
    inner = rect.inflate(-2, 0)  # a tick at step 0 or the head stays off the frame's sides
    for event in sorted(t.events, key=lambda e: e.kind != REFUSAL):  # merges on top
        x = timeline_x(rect, t.head, event.step)
        if event.kind == MERGE:
            colour = palette.MATCH_OK if event.correct else palette.MATCH_WRONG
        elif event.kind == UNDO:
            colour = palette.MATCH_WRONG
        else:
            colour = palette.REFUSED
        top = rect.y + (rect.height // 2 if event.kind == REFUSAL else 1)
        tick = pygame.Rect(x - TICK_W // 2, top, TICK_W, rect.bottom - 1 - top)
        target.fill(colour, tick.clamp(inner))
    x = timeline_x(rect, t.head, t.shown)
    target.fill(palette.PAUSED, pygame.Rect(x - 1, rect.y - 2, 3, rect.height + 4))
