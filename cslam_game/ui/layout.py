"""Where everything goes in the window, as plain rectangles (no drawing here).

+-----------+----------------------+----------------------+
| settings  |                      |  panel   panel       |
|           |      true map        |  (one per robot or   |
| legend    |                      |   merged group)      |
| log       |                      |                      |
+-----------+----------------------+----------------------+
| status bar                                              |
+---------------------------------------------------------+
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pygame

SIDEBAR_W = 250
STATUS_H = 60
TIMELINE_H = 10  #: the timeline strip at the foot of the status bar
GAP = 8
LABEL_H = 18  #: a panel's title line
MAX_TILE = 40
MIN_WINDOW = (640, 400)
#: the largest window (or headless picture) drawn: 8K; a frame of it is ~130 MB of pixels
MAX_WINDOW = (7680, 4320)


@dataclass(frozen=True)
class Layout:
    size: tuple[int, int]
    sidebar: pygame.Rect  #: settings widgets, then the legend, then the log, stacked by the app
    true_map: pygame.Rect
    panels: pygame.Rect
    status: pygame.Rect
    scale: float = 1.0  #: text and widgets, against 1280x800


def compute(size: tuple[int, int], sidebar: bool = True) -> Layout:
    """The rectangles for a window of ``size`` (smaller sizes are laid out as the minimum).

    The sidebar and the status bar grow with the window (``ui_scale``), so text stays
    readable at 1920x1080 and 2560x1440. ``sidebar=False``: no settings column (a small
    recording: the maps take the width).
    """
    w, h = max(size[0], MIN_WINDOW[0]), max(size[1], MIN_WINDOW[1])
    scale = ui_scale((w, h))
    side_w, status_h = round(SIDEBAR_W * scale) if sidebar else 0, round(STATUS_H * scale)
    body_h = h - status_h
    sidebar = pygame.Rect(0, 0, side_w, body_h)
    main = pygame.Rect(side_w, 0, w - side_w, body_h)
    half = (main.width - GAP) // 2
    true_map = pygame.Rect(main.x + GAP, GAP, half - GAP, body_h - 2 * GAP)
    panels = pygame.Rect(
        true_map.right + GAP, GAP, main.right - true_map.right - 2 * GAP, body_h - 2 * GAP
    )
    status = pygame.Rect(0, body_h, w, status_h)
    return Layout((w, h), sidebar, true_map, panels, status, scale)


def grid_cells(
    area: pygame.Rect, count: int, shapes: list[tuple[int, int]] | None = None
) -> list[pygame.Rect]:
    """``count`` equal cells filling ``area``, the column count chosen for the largest tiles.

    ``shapes`` (rows, cols of each map) lets the choice favour the maps' own aspect.
    """
    if count <= 0:
        return []
    rows_max = max((s[0] for s in shapes), default=1) if shapes else 1
    cols_max = max((s[1] for s in shapes), default=1) if shapes else 1
    best, best_cols = -1.0, 1
    for cols in range(1, count + 1):
        rows = math.ceil(count / cols)
        cell_w = (area.width - GAP * (cols - 1)) / cols
        cell_h = (area.height - GAP * (rows - 1)) / rows - LABEL_H
        scale = min(cell_w / cols_max, cell_h / rows_max)
        if scale > best:
            best, best_cols = scale, cols
    cols = best_cols
    rows = math.ceil(count / cols)
    cell_w = (area.width - GAP * (cols - 1)) // cols
    cell_h = (area.height - GAP * (rows - 1)) // rows
    return [
        pygame.Rect(
            area.x + (k % cols) * (cell_w + GAP),
            area.y + (k // cols) * (cell_h + GAP),
            cell_w,
            cell_h,
        )
        for k in range(count)
    ]


def fit_tile(box: tuple[int, int], shape: tuple[int, int], max_tile: int = MAX_TILE) -> int:
    """Largest whole tile size (pixels) at which a grid of ``shape`` fits ``box``; at least 1."""
    rows, cols = shape
    return max(1, min(max_tile, box[0] // max(cols, 1), box[1] // max(rows, 1)))


def map_box(cell: pygame.Rect, label_h: int = LABEL_H) -> pygame.Rect:
    """The part of a panel cell below its title line, where the map is drawn."""
    return pygame.Rect(cell.x, cell.y + label_h, cell.width, max(cell.height - label_h, 1))


def timeline_rect(status: pygame.Rect) -> pygame.Rect:
    """The clickable timeline strip along the foot of the status bar."""
    return pygame.Rect(status.x + 10, status.bottom - TIMELINE_H - 4, status.width - 20, TIMELINE_H)


def ui_scale(size: tuple[int, int]) -> float:
    """How much bigger than at 1280x800 text and widgets are drawn (never smaller than 1)."""
    return max(1.0, min(size[0] / 1280, size[1] / 800))
