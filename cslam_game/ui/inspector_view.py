"""Drawing the match inspector: the best window pair side by side, cell by cell, and why.

Big on purpose (a class reads it from the back of the room): A's window, B's
window (turned as matched) and their comparison in three colours, the
percentage against AP, the verdict in words; for a refused merge, A's whole map
with every conflicting overlap cell marked.
"""

from __future__ import annotations

import numpy as np
import pygame

from ..core import inspection as ins
from ..core.inspection import Inspection
from . import palette, render
from .hud import Text

VERDICT_COLOUR = {
    ins.BELOW_AP: palette.TEXT,
    ins.MERGED: palette.FINISHED,
    ins.REFUSED: palette.REFUSED,
    ins.GUARDED: palette.REFUSED,
    ins.OUT_OF_RANGE: palette.PAUSED,
    ins.LOST: palette.PAUSED,
    ins.TOO_SMALL: palette.TEXT_DIM,
    ins.REACHES_AP: palette.RUNNING,
    ins.CONFIRMING: palette.RUNNING,
}
CELL_COLOUR = {
    ins.AGREE: palette.AGREE,
    ins.DISAGREE: palette.DISAGREE,
    ins.UNINFORMATIVE: palette.UNINFORMATIVE,
}
CELL_WORD = {ins.AGREE: "agree", ins.DISAGREE: "disagree", ins.UNINFORMATIVE: "tell nothing"}


def draw_inspector(
    target: pygame.Surface,
    rect: pygame.Rect,
    text: Text,
    tiles: render.TileCache,
    got: Inspection,
    a_map: tuple[np.ndarray, tuple[int, int]] | None = None,
    scale: float = 1.0,
    note: str = "",
) -> list[pygame.Rect]:
    """The overlay in ``rect``; ``a_map``: A's (grid, origin) for a refusal's overlap.

    Returns the rectangles drawn (text and pictures), for layout tests.
    """
    big, mid, small = round(34 * scale), round(26 * scale), round(20 * scale)
    shade = pygame.Surface(rect.size, pygame.SRCALPHA)
    shade.fill((10, 12, 16, 240))
    target.blit(shade, rect)
    pygame.draw.rect(target, palette.TEXT_DIM, rect, 2)
    drawn: list[pygame.Rect] = []
    pad = round(16 * scale)
    x, y = rect.x + pad, rect.y + pad
    width = rect.width - 2 * pad
    title = f"match inspector: robots {got.title}" + (f" ({note})" if note else "")
    drawn.append(text.draw(target, text.clipped(title, big, width), (x, y), big))
    y = drawn[-1].bottom + pad // 2
    colour = VERDICT_COLOUR.get(got.verdict, palette.TEXT)
    for line in wrap(text, got.words, mid, width):
        drawn.append(text.draw(target, line, (x, y), mid, colour))
        y = drawn[-1].bottom + 2
    if got.percent is not None:
        line = f"best window pair {got.percent:.0f} %   AP {got.ap:g} %   WS {got.ws}"
        if got.turn:
            line += f"   B turned {90 * got.turn}°"
        drawn.append(text.draw(target, text.clipped(line, small, width), (x, y + 4), small))
        y = drawn[-1].bottom + pad
    hint = "I: next pair   Esc: close"
    if got.cells is None:
        drawn.append(
            text.draw(target, hint, (x, rect.bottom - pad - small), small, palette.TEXT_DIM)
        )
        return drawn
    legend_h = small + 8
    extra = a_map is not None and got.conflicts
    room_h = rect.bottom - pad - y - legend_h - 2 * small - 8
    if extra:  # A's map with the conflicts takes the lower half
        room_h //= 2
    gap = pad
    tile = max(4, min(72, (width - 2 * gap) // (3 * got.ws), room_h // got.ws))
    boxes = []
    for k, (label, grid) in enumerate(
        (("A's window", got.window_a), ("B's window", got.window_b), ("compared", None))
    ):
        bx = x + k * (got.ws * tile + gap)
        drawn.append(text.draw(target, label, (bx, y), small, palette.TEXT_DIM))
        box = pygame.Rect(bx, y + small + 4, got.ws * tile, got.ws * tile)
        if grid is not None:
            target.blit(render.paint_grid(grid, tile, tiles), box)
        else:
            for (r, c), code in np.ndenumerate(got.cells):
                cell = pygame.Rect(box.x + c * tile, box.y + r * tile, tile, tile)
                target.fill(CELL_COLOUR[int(code)], cell.inflate(-2, -2))
        pygame.draw.rect(target, palette.TEXT, box.inflate(4, 4), 2)
        boxes.append(box)
        drawn.append(box)
    y = boxes[0].bottom + pad // 2 + 4
    lx = x
    for code in (ins.AGREE, ins.DISAGREE, ins.UNINFORMATIVE):
        chip = pygame.Rect(lx, y + 3, small, small - 4)
        target.fill(CELL_COLOUR[code], chip)
        label = f"{got.counts.get(code, 0)} {CELL_WORD[code]}"
        drawn.append(text.draw(target, label, (chip.right + 6, y), small))
        lx = drawn[-1].right + 2 * pad
    if extra:
        y = drawn[-1].bottom + pad
        label = f"A's map: the {got.conflict_count} conflicting cells of the overlap"
        drawn.append(text.draw(target, text.clipped(label, small, width), (x, y), small,
                               palette.REFUSED))  # fmt: skip
        top = drawn[-1].bottom + 4
        area = pygame.Rect(x, top, width, rect.bottom - pad - 2 * small - top)
        drawn.append(_draw_conflicts(target, area, tiles, got, *a_map))
    drawn.append(text.draw(target, hint, (x, rect.bottom - pad - small), small, palette.TEXT_DIM))
    return drawn


def _draw_conflicts(target, area: pygame.Rect, tiles, got: Inspection, grid, origin) -> pygame.Rect:
    """A's whole map, fitted to ``area``, with the conflicting cells of the overlap marked."""
    rows, cols = grid.shape
    tile = max(1, min(area.width // max(cols, 1), area.height // max(rows, 1), 40))
    picture = render.paint_grid(grid, tile, tiles)
    at = pygame.Rect(area.x, area.y, cols * tile, rows * tile)
    target.blit(picture, at)
    for cell in got.conflicts:
        index = (cell[0] + origin[0], cell[1] + origin[1])
        render.draw_conflict(target, index, tile, at.topleft)
    return at


def wrap(text: Text, line: str, size: int, width: int) -> list[str]:
    """Words of ``line`` on as many lines as ``width`` pixels need (a word too long is cut)."""
    out: list[str] = []
    current = ""
    for word in line.split():
        trial = f"{current} {word}".strip()
        if text.width(trial, size) <= width or not current:
            current = trial
        else:
            out.append(current)
            current = word
    if current:
        out.append(current)
    return [text.clipped(part, size, width) for part in out]
