"""Drawing the local-map panels: one per live group, plus (briefly) a merged-away map.

Each panel: colour chips and names, the map in its own frame, the start X, the
matched windows of highlighted merges, then targets and robots.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import pygame

from ..core.result import RefusalRecord
from . import conflicts, hud, layout, palette, render
from .names import ranges
from .snapshot import MapView, MergeEvent, Snapshot
from .truemap_view import inside


@dataclass(frozen=True)
class Entry:
    """One panel: a live group's map, or (briefly) a merged-away map with its merge."""

    view: MapView
    ghost: MergeEvent | None = None


def frame_note(turn: int) -> str:
    """A panel's turn label: the frame's north is the true north turned this far clockwise."""
    return f"frame turned {90 * (turn % 4)}°"


def frame_notes(turn: int) -> tuple[str, ...]:
    """``frame_note`` and shorter wordings of it, longest first (small panels)."""
    return frame_note(turn), f"turned {90 * (turn % 4)}°", f"{90 * (turn % 4)}°"


def entries(shot: Snapshot, flashes: Sequence[MergeEvent]) -> list[Entry]:
    """Live groups and, while a merge is highlighted, the merged-away map, in key order."""
    live = {view.key for view in shot.groups}
    items = [Entry(view) for view in shot.groups]
    for event in flashes:
        before = event.b_before
        if before is not None and before.key not in live:
            items.append(Entry(before, event))
    return sorted(items, key=lambda e: (e.view.key, e.ghost is not None))


def geometry(
    area: pygame.Rect, items: list[Entry], label_h: int = layout.LABEL_H
) -> tuple[list[pygame.Rect], int]:
    """The panels' cells and the one tile size they share (``label_h``: the title line)."""
    shapes = [e.view.grid.shape for e in items]
    cells = layout.grid_cells(area, len(items), shapes)
    tile = min(
        (layout.fit_tile(layout.map_box(c, label_h).size, s, 32) for c, s in zip(cells, shapes)),
        default=1,
    )
    return cells, tile


class PanelsView:
    def __init__(self, tiles: render.TileCache, text: hud.Text):
        self.tiles = tiles
        self.text = text
        self.painters: dict[tuple, render.MapPainter] = {}
        self._refusals: Sequence[RefusalRecord] = ()
        self.label_h = layout.LABEL_H

    def clear(self) -> None:
        self.painters.clear()

    def draw(
        self,
        target: pygame.Surface,
        area: pygame.Rect,
        shot: Snapshot,
        flashes: Sequence[MergeEvent],
        refusals: Sequence[RefusalRecord] = (),
    ) -> None:
        items = entries(shot, flashes)
        self._refusals = refusals
        self.label_h = max(layout.LABEL_H, self.text.line(hud.SMALL) + 2)
        cells, tile = geometry(area, items, self.label_h)
        used = set()
        for entry, cell in zip(items, cells):
            key = ("ghost" if entry.ghost else "live", entry.view.uid)
            used.add(key)
            painter = self.painters.get(key) or self.painters.setdefault(
                key, render.MapPainter(self.tiles)
            )
            picture = painter.paint(entry.view, tile)
            self._draw_panel(target, cell, entry, picture, tile, shot, flashes)
        self.painters = {k: p for k, p in self.painters.items() if k in used}

    def _draw_panel(self, target, cell, entry: Entry, picture, tile, shot, flashes) -> None:
        view = entry.view
        target.fill(palette.PANEL_BG, cell)
        self._title(target, cell, entry, shot.headings == "random")
        box = layout.map_box(cell, self.label_h)
        picture = render.fit_surface(picture, box.size)
        scaled = picture.get_width() != view.grid.shape[1] * tile
        rect = picture.get_rect(center=box.center)
        target.blit(picture, rect)
        if scaled:
            return  # too big to mark cells on
        clip = target.get_clip()
        target.set_clip(box.clip(clip))  # an outline at the map's edge stays in its panel
        self._marks(target, entry, tile, rect.topleft, shot, flashes)
        target.set_clip(clip)

    def _marks(self, target, entry: Entry, tile: int, at, shot: Snapshot, flashes) -> None:
        """The start X, matched windows while they flash, then targets and robots (live only)."""
        view = entry.view
        render.draw_start(target, view.index_of((0, 0)), tile, palette.robot_colour(view.key), at)
        for event in flashes:
            rec = event.record
            colour = palette.MATCH_OK if rec.correct else palette.MATCH_WRONG
            window = None
            if entry.ghost is event:  # B's map in its own frame, unturned
                window = view.index_of(event.b_window_own(shot.ws))
            elif entry.ghost is None and view.key == rec.robots[0] - 1:
                window = view.index_of(rec.window_a)
            if window is not None:
                render.draw_window(target, window, shot.ws, tile, colour, at)
                number = self._number(shot, event, colour)
                if number is not None:
                    render.draw_number(target, number, window, tile, at)
        if entry.ghost is None:
            for rec in self._refusals:
                for cell in conflicts.panel_cells(rec, view):
                    if inside(cell, view.grid.shape):
                        render.draw_conflict(target, cell, tile, at)
            self._robots(target, view, tile, at, shot)

    def _number(self, shot: Snapshot, event: MergeEvent, colour):
        from .controller import merge_number

        number = merge_number(shot, event)
        return None if number is None else self.text.render(f"#{number}", hud.SMALL, colour)

    @staticmethod
    def _robots(target, view: MapView, tile: int, at, shot: Snapshot) -> None:
        """Target brackets first, then discs: a mark never hides a robot.

        No line from robot to target: it would cut across walls and tile centres,
        and the bracket's colour already says whose target it is.
        """
        robots = [shot.robots[index] for index in view.members]
        for robot in robots:
            cell = view.index_of(robot.aim) if robot.aim is not None else None
            if cell is not None and inside(cell, view.grid.shape):
                render.draw_target(target, cell, tile, palette.robot_colour(robot.index), at)
        for robot in robots:
            colour = palette.robot_colour(robot.index)
            cell = view.index_of(robot.frame_pos)
            render.draw_robot(target, cell, tile, colour, robot.heading, at)

    def _title(self, target, cell: pygame.Rect, entry: Entry, turned: bool) -> None:
        """Colour chips, the robots, and (random headings) how the frame is turned.

        The panel keeps the robots' own frame, as they know it; the turn label
        tells the viewer how to hold it against the true map.
        """
        right = cell.right - 4
        x = cell.x + 4
        names = ranges([m + 1 for m in entry.view.members])
        if turned:  # the longest wording that leaves the robot numbers room
            room = right - x - 10 - self.text.width(names, hud.SMALL)
            widest = [self.text.width(n, hud.SMALL) for n in frame_notes(3)]  # one wording
            form = next((k for k, w in enumerate(widest) if w <= room), len(widest) - 1)
            note = frame_notes(entry.view.turn)[form]  # for every turn, room as for "270°"
            at = right - self.text.width(note, hud.SMALL)
            self.text.draw(target, note, (at, cell.y + 2), hud.SMALL, palette.TEXT_DIM)
            right -= widest[form] + 8
        side = self.text.px(10)
        plural = "s" if len(entry.view.members) > 1 else ""
        chips = len(entry.view.members) * (side + 2)
        if x + chips + self.text.width(f"robot{plural} {names}", hud.SMALL) < right:
            for index in entry.view.members:  # the colour chips, where they leave room
                chip = pygame.Rect(x, cell.y + 3, side, side)
                target.fill(palette.robot_colour(index), chip)
                x += side + 2
        if entry.ghost:
            into = entry.ghost.record.robots[0]
            for label in (  # the longest wording that fits; the last one is clipped
                f"robot{plural} {names}: merged into {into}",
                f"{names} in {into} (merged)",
                f"{names} in {into}",
            ):
                if self.text.width(label, hud.SMALL) <= right - x - 2:
                    break
            colour = palette.TEXT_DIM
        else:
            label = f"robot{plural} {names}"
            if self.text.width(label, hud.SMALL) > right - x - 2:
                label = names  # small panels (many robots): the numbers before the word
            colour = palette.TEXT
        label = self.text.clipped(label, hud.SMALL, right - x - 2)
        self.text.draw(target, label, (x + 2, cell.y + 2), hud.SMALL, colour)
