"""The colour legend in the sidebar: each mark drawn as the maps draw it, then its meaning.

A window outline is a hollow frame, a conflicting cell has its slash, the comm
link its edged line, the tiles are the map's own tiles: nothing in the legend
looks like something else on the maps. One layout function places everything,
so the height the app reserves is the height drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from ..core.directions import Heading
from ..core.local_map import UNKNOWN, WALL, YELLOW
from . import hud, palette, render

#: legend text sizes (at 1280x800), largest first: 24 is 1.5 x the log's; the app takes
#: the largest that leaves the log its lines, else the smallest that fits
SIZES = (24, 22, 20, 18, hud.SMALL)

TILE, WINDOW, CONFLICT, LINK, ROBOT, TRAIL, START, TARGET, BADGE, CHIP = (
    "tile", "window", "conflict", "link", "robot", "trail", "start", "target", "badge", "chip",
)  # fmt: skip

#: the robots' own marks are shown in one robot's colour (robot 4's orange)
SAMPLE = palette.robot_colour(3)

#: one tuple per line: (swatch kind, its colour or cell code, meaning)
ROWS: tuple[tuple[tuple[str, object, str], ...], ...] = (
    ((TILE, UNKNOWN, "unknown"), (TILE, WALL, "wall")),
    ((TILE, YELLOW, "yellow field: not visited"),),
    ((TILE, 0, "visited · true map: free"),),
    ((WINDOW, palette.MATCH_OK, "matched window: correct"),),
    ((WINDOW, palette.MATCH_WRONG, "matched window: wrong"),),
    ((CONFLICT, palette.REFUSED, "conflict: refused merge"),),
    ((LINK, palette.COMM_LINK, "robots in comm range"),),
    ((ROBOT, SAMPLE, "robot, nose = heading"),),
    ((TRAIL, SAMPLE, "trail"), (START, SAMPLE, "start"), (TARGET, SAMPLE, "target")),
    ((BADGE, 4, "robots on one cell"),),
)


@dataclass(frozen=True)
class Placed:
    """One thing the legend draws: a swatch (``kind``, ``value``) in ``box``, then ``label``
    at ``at`` (a robot chip: its number inside the box)."""

    kind: str
    value: object
    box: pygame.Rect
    label: str = ""
    at: tuple[int, int] = (0, 0)


def badge_size(size: int) -> int:
    """The count badge's text size: the map's, or smaller so it keeps to a legend row."""
    return min(hud.SMALL, size - 4)


def place(text: hud.Text, rect: pygame.Rect, robots: int, size: int) -> tuple[list[Placed], int]:
    """Everything the legend draws from the top of ``rect`` at text ``size``, and the y below
    it. A row's entries wrap onto the next line where the column is too narrow."""
    line = text.line(size)
    side = max(7, line - 3)  # a swatch's square (its edge leaves a pixel between rows)
    gap, space = text.px(5), text.px(12)
    out: list[Placed] = []
    y = rect.y + text.line(hud.SMALL)  # below the title
    for row in ROWS:
        x = rect.x
        for kind, value, label in row:
            width = side
            if kind == BADGE:  # a number chip with its badge, as on the true map
                small = badge_size(size)
                width = text.width(str(value), small) + text.width(render.count_text(2), small) + 11
            need = width + gap + text.width(label, size)
            if x > rect.x and x + need > rect.right:
                x, y = rect.x, y + line
            box = pygame.Rect(x, y + (line - side) // 2, width, side)
            at = (box.right + gap, y)
            out.append(Placed(kind, value, box, text.clipped(label, size, rect.right - at[0]), at))
            x += need + space
        y += line
    x = rect.x
    for k in range(robots):
        number = str(k + 1)
        chip = pygame.Rect(x, y, max(text.px(16), text.width(number, size) + 6), line)
        if chip.right > rect.right and x > rect.x:
            x, y = rect.x, y + line + 1
            chip.topleft = (x, y)
        out.append(Placed(CHIP, k, chip, number))
        x = chip.right + 3
    return out, y + line + 2


def height(text: hud.Text, width: int, robots: int, size: int) -> int:
    """How tall ``draw`` draws at ``size`` in a column ``width`` wide."""
    _, bottom = place(text, pygame.Rect(0, 0, width, 0), robots, size)
    return bottom


def fit(text: hud.Text, width: int, robots: int, room: int, keep: int) -> tuple[int, int] | None:
    """(text size, height) of the legend in ``room`` pixels: the largest of ``SIZES``
    that leaves ``keep`` pixels below it (for the log), else the smallest that fits at
    all; None when not even that fits."""
    for size in SIZES:
        need = height(text, width, robots, size)
        if need + keep <= room or (size == SIZES[-1] and need <= room):
            return size, need
    return None


def draw(
    target: pygame.Surface,
    rect: pygame.Rect,
    text: hud.Text,
    robots: int,
    size: int,
    tiles: render.TileCache,
) -> int:
    """Draw the legend from the top of ``rect``; returns the y below it."""
    text.draw(target, "legend", rect.topleft, hud.SMALL, palette.TEXT_DIM)
    placed, bottom = place(text, rect, robots, size)
    clip = target.get_clip()
    target.set_clip(rect.clip(clip) if rect.height else clip)
    for item in placed:
        _swatch(target, item, text, size, tiles)
        if item.kind != CHIP:
            text.draw(target, item.label, item.at, size)
    target.set_clip(clip)
    return bottom


def _swatch(
    target: pygame.Surface, item: Placed, text: hud.Text, size: int, tiles: render.TileCache
) -> None:
    box, value = item.box, item.value
    side = box.height
    if item.kind == TILE:
        target.fill(palette.OUTLINE, box.inflate(2, 2))
        target.blit(tiles.tile(int(value), side), box)
    elif item.kind == WINDOW:  # the maps' frame: a dark edge, the coloured ring, hollow
        pygame.draw.rect(target, palette.OUTLINE, box, 1)
        pygame.draw.rect(target, value, box.inflate(-2, -2), max(1, round(side / 7)))
    elif item.kind == CONFLICT:
        render.draw_conflict(target, (0, 0), side, box.topleft)
    elif item.kind == LINK:
        width = max(2, round(2 * text.scale))
        render.draw_link_line(target, (box.x, box.bottom - 2), (box.right - 1, box.y + 1), width)
    elif item.kind == ROBOT:
        render.draw_robot(target, (0, 0), side, value, Heading.E, box.topleft)
    elif item.kind == TRAIL:
        y = box.centery
        pygame.draw.line(target, value, (box.x, y), (box.right - 1, y), render.trail_width(side))
    elif item.kind == START:
        render.draw_start(target, (0, 0), side, value, box.topleft)
    elif item.kind == TARGET:
        render.draw_target(target, (0, 0), side, value, box.topleft)
    elif item.kind == BADGE:  # robot ``value`` on top of two
        small, colour = badge_size(size), palette.robot_colour(int(value) - 1)
        number = text.render(str(value), small, palette.ink_on(colour))
        at = number.get_rect(midleft=(box.x + 2, box.centery))
        render.draw_chip(target, number, at, colour)
        render.draw_count_badge(target, text.render(render.count_text(2), small), at)
    elif item.kind == CHIP:
        colour = palette.robot_colour(int(value))
        target.fill(colour, box)
        label = text.render(item.label, size, palette.ink_on(colour))
        target.blit(label, label.get_rect(center=box.center))
