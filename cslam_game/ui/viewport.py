"""The true map's zoom (mouse wheel) and pan (drag): plain state and the arithmetic.

Zoom is a whole multiple of the tile that fits the area, so cells stay square and
crisp; the pan is kept so a picture larger than its area always covers it.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from . import truemap_view


@dataclass
class Viewport:
    zoom: int = 1
    pan: tuple[int, int] = (0, 0)

    def geometry(self, area: pygame.Rect, shape: tuple[int, int]) -> tuple[pygame.Rect, int]:
        return truemap_view.geometry(area, shape, self.zoom, self.pan)

    def zoom_at(
        self, area: pygame.Rect, shape: tuple[int, int], pos: tuple[int, int], lines: int
    ) -> None:
        """One wheel notch (up: in) about the cell under ``pos``."""
        top = truemap_view.max_zoom(area, shape)
        zoom = max(1, min(top, self.zoom + (1 if lines > 0 else -1)))
        if zoom == self.zoom:
            return
        rect, _ = self.geometry(area, shape)
        fx, fy = (pos[0] - rect.x) / rect.width, (pos[1] - rect.y) / rect.height
        self.zoom = zoom
        new, _ = self.geometry(area, shape)
        self.pan = (
            self.pan[0] + round(pos[0] - (new.x + fx * new.width)),
            self.pan[1] + round(pos[1] - (new.y + fy * new.height)),
        )
        self.clamp(area, shape)

    def pan_by(self, area: pygame.Rect, shape: tuple[int, int], rel: tuple[int, int]) -> None:
        if self.zoom > 1:
            self.pan = (self.pan[0] + rel[0], self.pan[1] + rel[1])
            self.clamp(area, shape)

    def clamp(self, area: pygame.Rect, shape: tuple[int, int]) -> None:
        """The pan the picture really has (it never leaves a gap in its area)."""
        rect, _ = self.geometry(area, shape)
        self.pan = (rect.centerx - area.centerx, rect.centery - area.centery)
