"""Drawing the true map: trails, starts, comm links, matched windows, targets, robots.

Only draws what a snapshot (and the merges highlighted now) says; owns its
painter cache, nothing else.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import pygame

from ..core.result import RefusalRecord
from . import conflicts, hud, layout, palette, render
from .snapshot import MergeEvent, Snapshot


def inside(cell: tuple[int, int], shape: tuple[int, int]) -> bool:
    """Whether an array cell lies in a grid of ``shape`` (marks outside would spill over)."""
    return 0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]


#: the zoomed picture's longest side at most (a 512-cell maze at 20 px would be 10,240 px)
MAX_PICTURE = 4096


def max_zoom(area: pygame.Rect, shape: tuple[int, int]) -> int:
    tile = layout.fit_tile(area.size, shape)
    return max(1, MAX_PICTURE // (tile * max(shape)))


def geometry(
    area: pygame.Rect, shape: tuple[int, int], zoom: int = 1, pan: tuple[int, int] = (0, 0)
) -> tuple[pygame.Rect, int]:
    """Where the true map's picture sits in ``area`` and its tile size.

    ``zoom`` multiplies the tile that fits; ``pan`` moves the picture (pixels), kept so a
    picture larger than the area still covers it (zoom 1: centred, no pan).
    """
    rows, cols = shape
    tile = layout.fit_tile(area.size, (rows, cols)) * max(1, min(zoom, max_zoom(area, shape)))
    rect = pygame.Rect(0, 0, cols * tile, rows * tile)
    rect.center = (area.centerx + pan[0], area.centery + pan[1])
    for lo, size, a_lo, a_size, axis in (
        (rect.x, rect.width, area.x, area.width, 0),
        (rect.y, rect.height, area.y, area.height, 1),
    ):
        if size <= a_size:  # smaller than the area: centred on that axis
            lo = a_lo + (a_size - size) // 2
        else:
            lo = min(a_lo, max(lo, a_lo + a_size - size))
        if axis == 0:
            rect.x = lo
        else:
            rect.y = lo
    return rect, tile


class TrueMapView:
    def __init__(self, tiles: render.TileCache, text: hud.Text):
        self.painter = render.TrueMapPainter(tiles)
        self.text = text

    def draw(
        self,
        target: pygame.Surface,
        area: pygame.Rect,
        shot: Snapshot,
        flashes: Sequence[MergeEvent],
        lengths=None,
        refusals: Sequence[RefusalRecord] = (),
        zoom: int = 1,
        pan: tuple[int, int] = (0, 0),
    ) -> None:
        """Trails, starts, links, matched windows, targets, then robots on top of all.

        Matched windows are clipped to the map's picture (a wrong merge's window may lie
        off the true map); the rest to the map's area (a disc may be wider than its tile).
        ``lengths(step)``: the robots' trail lengths at a step (the history), so trails are
        drawn in step order and going back shows the past exactly.
        """
        rect, tile = geometry(area, shot.world.shape, zoom, pan)
        picture = self.painter.paint(
            shot.world, shot.robots, tile, shot.generation, shot.step, lengths
        )
        at, clip = rect.topleft, target.get_clip()
        target.set_clip(area.clip(clip))  # zoomed in, the picture is larger than its area
        target.blit(picture, rect)
        target.set_clip(rect.clip(area).clip(clip))
        for event in flashes:
            colour = palette.MATCH_OK if event.record.correct else palette.MATCH_WRONG
            number = self.number_label(shot, event, colour)
            for top_left in event.true_windows(shot.ws):
                render.draw_window(target, top_left, shot.ws, tile, colour, at)
                if number is not None:
                    render.draw_number(target, number, top_left, tile, at)
        for rec in refusals:
            for cell in conflicts.true_cells(rec, shot.groups):
                if inside(cell, shot.world.shape):
                    render.draw_conflict(target, cell, tile, at)
        target.set_clip(area.clip(clip))
        for robot in shot.robots:
            render.draw_start(target, robot.start, tile, palette.robot_colour(robot.index), at)
        for i, j in shot.links:
            render.draw_link(target, shot.robots[i].pos, shot.robots[j].pos, tile, at)
        for robot in shot.robots:
            cell = robot.true_target()
            if cell is not None and inside(cell, shot.world.shape):
                render.draw_target(target, cell, tile, palette.robot_colour(robot.index), at)
        self._draw_numbers(target, shot, tile, at)
        for robot in shot.robots:
            colour = palette.robot_colour(robot.index)
            render.draw_robot(target, robot.pos, tile, colour, robot.true_heading, at)
        target.set_clip(clip)

    def _draw_numbers(self, target: pygame.Surface, shot: Snapshot, tile: int, at) -> None:
        """Every robot's number chip, before the discs (a disc is never hidden by a number).

        Robots on one cell are drawn in index order, so the last one's disc and number
        show; its chip then carries a dark "×2" badge: how many stand there.
        """
        count = Counter(robot.pos for robot in shot.robots)
        top = {robot.pos: robot.index for robot in shot.robots}
        for robot in shot.robots:
            colour = palette.robot_colour(robot.index)
            label = self.text.render(str(robot.index + 1), hud.SMALL, palette.ink_on(colour))
            box = render.draw_robot_number(target, label, robot.pos, tile, at, colour)
            if count[robot.pos] > 1 and top[robot.pos] == robot.index:
                badge = self.text.render(render.count_text(count[robot.pos]), hud.SMALL)
                render.draw_count_badge(target, badge, box)

    def number_label(self, shot: Snapshot, event: MergeEvent, colour):
        """The merge's number as a picture (None: not in the snapshot's merges)."""
        from .controller import merge_number

        number = merge_number(shot, event)
        return None if number is None else self.text.render(f"#{number}", hud.SMALL, colour)
