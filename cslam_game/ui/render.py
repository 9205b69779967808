"""Turning map arrays into pixels: tile cache, map painters, robots, matched windows.

Like Minigrid's renderer, a map picture is assembled from per-tile images kept
in a cache keyed by (cell code, tile size). A painter keeps the picture of one
map and, when the map's ``version`` moves, repaints only the cells that
changed; a new size or shape repaints it whole, with one numpy gather.
Everything here draws on plain surfaces, so what is drawn never depends on the
video driver.
"""

from __future__ import annotations

import numpy as np
import pygame

from ..core.directions import DIRECTIONS, Heading
from ..core.local_map import UNKNOWN
from ..core.world import WorldMap
from . import palette
from .snapshot import MapView, RobotView
from .sprites import MAX_VALUE, SPRITE_SIZE, fill_colour, load_sprites

#: below this tile size a sprite's digit is unreadable: tiles are flat fills
MIN_SPRITE_TILE = 10
_LOWEST = UNKNOWN  # codes run from UNKNOWN (-3) up; index = code - _LOWEST


class TileCache:
    """Tile images by (code, size), and per size one array of all of them for fast painting."""

    def __init__(self, sprites: dict[int, pygame.Surface] | None = None):
        self.sprites = sprites if sprites is not None else load_sprites()
        self._tiles: dict[tuple[int, int], pygame.Surface] = {}
        self._atlas: dict[int, np.ndarray] = {}

    def tile(self, code: int, size: int) -> pygame.Surface:
        code = _clip(code)
        key = (code, size)
        tile = self._tiles.get(key)
        if tile is None:
            tile = self._make(code, size)
            self._tiles[key] = tile
        return tile

    def _make(self, code: int, size: int) -> pygame.Surface:
        if size < MIN_SPRITE_TILE:
            tile = pygame.Surface((size, size))
            tile.fill(fill_colour(code))
            return tile
        sprite = self.sprites[code]
        if size == SPRITE_SIZE:
            return sprite.copy()
        # nearest-neighbour: pixel-art digits stay crisp and every colour stays a palette colour
        return pygame.transform.scale(sprite, (size, size))

    def atlas(self, size: int) -> np.ndarray:
        """(codes, size, size, 3) uint8: row-major pixels of every code's tile."""
        atlas = self._atlas.get(size)
        if atlas is None:
            codes = range(_LOWEST, MAX_VALUE + 1)
            atlas = np.stack(
                [pygame.surfarray.array3d(self.tile(c, size)).swapaxes(0, 1) for c in codes]
            )
            self._atlas[size] = atlas
        return atlas


def _clip(code: int) -> int:
    return min(max(int(code), _LOWEST), MAX_VALUE)


def paint_grid(grid: np.ndarray, tile: int, tiles: TileCache) -> pygame.Surface:
    """The whole picture of a code grid, gathered from the tile atlas in one go."""
    h, w = grid.shape
    index = np.clip(grid, _LOWEST, MAX_VALUE).astype(np.intp) - _LOWEST
    pixels = tiles.atlas(tile)[index]  # (h, w, tile, tile, 3)
    image = np.ascontiguousarray(pixels.transpose(0, 2, 1, 3, 4).reshape(h * tile, w * tile, 3))
    return pygame.image.frombytes(image.tobytes(), (w * tile, h * tile), "RGB")


class MapPainter:
    """Keeps one local map's picture; repaints only the cells that changed since last time."""

    def __init__(self, tiles: TileCache):
        self.tiles = tiles
        self.surface: pygame.Surface | None = None
        self._grid: np.ndarray | None = None
        self._tile = 0
        self.repainted = 0  #: cells painted on the last call (for tests and the benchmark)

    def paint(self, view: MapView, tile: int) -> pygame.Surface:
        grid = view.grid
        if self.surface is None or tile != self._tile or self._grid.shape != grid.shape:
            self.surface = paint_grid(grid, tile, self.tiles)
            self.repainted = grid.size
        elif self._grid is not grid:
            rows, cols = np.nonzero(self._grid != grid)
            self.surface.fblits(
                [
                    (self.tiles.tile(grid[r, c], tile), (c * tile, r * tile))
                    for r, c in zip(rows.tolist(), cols.tolist())
                ]
            )
            self.repainted = len(rows)
        else:
            self.repainted = 0
        self._grid, self._tile = grid, tile
        return self.surface


class TrueMapPainter:
    """The true map with every robot's trail, drawn step by step in the order they were made.

    Trails are drawn in step order (``lengths(step)`` gives each robot's trail length at
    a step), so the picture of a step does not depend on how many steps each frame
    covered; going back restores the nearest saved picture at or before the step and
    draws forward from there, so the past looks exactly as it did.
    """

    #: a copy of the picture is kept every this many steps (for going back)
    CHECK_EVERY = 64
    CHECK_BYTES = 48 * 2**20  #: the saved pictures' budget; the oldest go first

    def __init__(self, tiles: TileCache):
        self.tiles = tiles
        self.surface: pygame.Surface | None = None
        self._key: tuple | None = None
        self._step = 0
        self._lengths: tuple[int, ...] = ()
        self._saved: dict[int, tuple[pygame.Surface, tuple[int, ...]]] = {}
        self._base_surface: pygame.Surface | None = None

    def paint(
        self,
        world: WorldMap,
        robots: tuple[RobotView, ...],
        tile: int,
        generation: int,
        step: int | None = None,
        lengths=None,
    ) -> pygame.Surface:
        """The picture at ``step``; without ``lengths`` (no history) up to the trails now."""
        key = (id(world), tile, generation, len(robots))
        if key != self._key:
            self._base_surface = self._base(world, tile)
            self._key, self._saved = key, {}
            self._restore(-1)
        if lengths is None or step is None:
            self._draw_step(robots, tuple(r.trail_len for r in robots), tile)
            return self.surface
        if step < self._step:
            self._restore(step)
        for s in range(self._step + 1, step + 1):
            self._draw_step(robots, lengths(s), tile)
            self._step = s
            if s % self.CHECK_EVERY == 0:
                self._save(s)
        return self.surface

    def _restore(self, step: int) -> None:
        saved = [s for s in self._saved if s <= step]
        if saved:
            at = max(saved)
            surface, self._lengths = self._saved[at]
            self.surface, self._step = surface.copy(), at
        else:
            self.surface, self._step, self._lengths = self._base_surface.copy(), 0, ()

    def _save(self, step: int) -> None:
        self._saved[step] = (self.surface.copy(), self._lengths)
        size = self.surface.get_width() * self.surface.get_height() * 4
        while len(self._saved) * size > self.CHECK_BYTES and len(self._saved) > 1:
            del self._saved[min(self._saved)]

    def _base(self, world: WorldMap, tile: int) -> pygame.Surface:
        codes = np.where(world.free, 0, -1).astype(np.int8)
        base = paint_grid(codes, tile, _FlatTrueTiles())
        return base

    def _draw_step(self, robots: tuple[RobotView, ...], lengths: tuple[int, ...], tile) -> None:
        """The trail pieces from the lengths drawn so far to ``lengths``, robot by robot."""
        width = trail_width(tile)
        done_all = self._lengths or (0,) * len(robots)
        for robot, done, n in zip(robots, done_all, lengths):
            if n - done < 1:
                continue
            path = robot.trail[max(done - 1, 0) : n]
            points = [cell_centre(cell, tile) for cell in path]
            if len(points) >= 2:
                pygame.draw.lines(
                    self.surface, palette.robot_colour(robot.index), False, points, width
                )
        self._lengths = tuple(lengths)


class _FlatTrueTiles(TileCache):
    """True-map tiles: plain free and wall squares with a faint grid line (no digits)."""

    def __init__(self) -> None:
        self._tiles, self._atlas, self.sprites = {}, {}, {}

    def _make(self, code: int, size: int) -> pygame.Surface:
        surface = pygame.Surface((size, size))
        fill, edge = (
            (palette.FREE, palette.FREE_EDGE) if code >= 0 else (palette.WALL, palette.WALL_EDGE)
        )
        surface.fill(edge if size >= 6 else fill)
        if size >= 6:
            surface.fill(fill, pygame.Rect(0, 0, size - 1, size - 1))
        return surface


def trail_width(tile: int) -> int:
    return 1 if tile < 4 else max(2, tile // 5)


def cell_centre(cell: tuple[int, int], tile: int) -> tuple[int, int]:
    """Pixel centre of array cell (row, col) in a picture of ``tile``-pixel tiles."""
    return cell[1] * tile + tile // 2, cell[0] * tile + tile // 2


def draw_robot(
    surface: pygame.Surface,
    cell: tuple[int, int],
    tile: int,
    colour,
    heading: Heading,
    offset=(0, 0),
) -> None:
    """A disc in the robot's colour with a dark nose toward its heading.

    The disc's centre keeps the colour (tests read it there); on small tiles the
    disc is larger than its tile, so a robot stays visible on a 121 x 121 map.
    """
    cx, cy = cell_centre(cell, tile)
    cx, cy = cx + offset[0], cy + offset[1]
    radius = max(4, int(tile * 0.4))  # at least a 9-pixel disc with its nose
    pygame.draw.circle(surface, palette.OUTLINE, (cx, cy), radius + 1)
    pygame.draw.circle(surface, colour, (cx, cy), radius)
    if radius >= 4:
        dr, dc = DIRECTIONS[heading]
        nose = (cx + round(dc * radius * 0.6), cy + round(dr * radius * 0.6))
        pygame.draw.circle(surface, palette.OUTLINE, nose, max(1, radius // 3))


def draw_start(
    surface: pygame.Surface, cell: tuple[int, int], tile: int, colour, offset=(0, 0)
) -> None:
    """The thesis's X on a robot's start cell."""
    if tile < 6:
        return
    x, y = cell[1] * tile + offset[0], cell[0] * tile + offset[1]
    pad = max(2, tile // 5)
    width = max(1, tile // 8)
    for a, b in (
        ((x + pad, y + pad), (x + tile - pad - 1, y + tile - pad - 1)),
        ((x + tile - pad - 1, y + pad), (x + pad, y + tile - pad - 1)),
    ):
        pygame.draw.line(surface, palette.OUTLINE, a, b, width + 2)
        pygame.draw.line(surface, colour, a, b, width)


def draw_target(
    surface: pygame.Surface, cell: tuple[int, int], tile: int, colour, offset=(0, 0)
) -> None:
    """Corner brackets in the robot's colour on the tile it heads for.

    Brackets, not a full outline: they read as "aim" rather than as a matched
    window, and they keep to the tile's corners, so the disc of a robot that
    stands on its target leaves them visible (and tests read them there).
    """
    x, y = cell[1] * tile + offset[0], cell[0] * tile + offset[1]
    if tile < 8:
        pygame.draw.rect(surface, colour, (x, y, tile, tile), 1)
        return
    width = max(2, tile // 8)
    arm = max(width + 2, tile // 3)
    near, far_x, far_y = (x + 1, y + 1), x + tile - 1 - width, y + tile - 1 - width
    arms = []
    for cx, cy in (near, (far_x, near[1]), (near[0], far_y), (far_x, far_y)):
        ax = cx if cx == near[0] else cx + width - arm  # arms run inward from the corner
        ay = cy if cy == near[1] else cy + width - arm
        arms += [pygame.Rect(ax, cy, arm, width), pygame.Rect(cx, ay, width, arm)]
    for rect in arms:  # all outlines first, so no outline cuts into another arm
        surface.fill(palette.OUTLINE, rect.inflate(2, 2))
    for rect in arms:
        surface.fill(colour, rect)


def draw_link(
    surface: pygame.Surface, a: tuple[int, int], b: tuple[int, int], tile: int, offset=(0, 0)
) -> None:
    """A line between two robots' cells: they can exchange maps this step.

    Light with a dark edge, so it shows over walls and floor alike; straight from disc to
    disc and thinner than a trail, so it reads as a connection, not a path.
    """
    (ax, ay), (bx, by) = cell_centre(a, tile), cell_centre(b, tile)
    start, end = (ax + offset[0], ay + offset[1]), (bx + offset[0], by + offset[1])
    draw_link_line(surface, start, end, link_width(tile))


def link_width(tile: int) -> int:
    """The link's light core (pixels); a 1-pixel dark edge runs on either side."""
    return max(2, tile // 12)


def draw_link_line(surface: pygame.Surface, start, end, width: int) -> None:
    """The link's look between two points: a ``width`` light core with a dark edge."""
    pygame.draw.line(surface, palette.OUTLINE, start, end, width + 2)
    pygame.draw.line(surface, palette.COMM_LINK, start, end, width)


def draw_window(
    surface: pygame.Surface, top_left: tuple[int, int], ws: int, tile: int, colour, offset=(0, 0)
) -> None:
    """Outline of a WS x WS matched window whose top-left array cell is ``top_left``."""
    rect = pygame.Rect(
        top_left[1] * tile + offset[0], top_left[0] * tile + offset[1], ws * tile, ws * tile
    )
    width = max(2, min(4, tile // 4))
    pygame.draw.rect(surface, palette.OUTLINE, rect.inflate(2 * width, 2 * width), width)
    pygame.draw.rect(surface, colour, rect.inflate(width, width), width)


def fit_surface(surface: pygame.Surface, box: tuple[int, int]) -> pygame.Surface:
    """Shrink a picture that is larger than ``box`` (only when even 1-pixel tiles overflow)."""
    w, h = surface.get_size()
    if w <= box[0] and h <= box[1]:
        return surface
    scale = min(box[0] / w, box[1] / h)
    return pygame.transform.scale(surface, (max(1, int(w * scale)), max(1, int(h * scale))))


def draw_conflict(surface: pygame.Surface, cell: tuple[int, int], tile: int, offset=(0, 0)) -> None:
    """A conflicting cell of a refused merge: a square frame with a slash, in its own colour
    (a frame and a slash, so it is not taken for a start X or a target's brackets)."""
    x, y = cell[1] * tile + offset[0], cell[0] * tile + offset[1]
    rect = pygame.Rect(x, y, tile, tile)
    width = max(1, tile // 6)
    pygame.draw.rect(surface, palette.OUTLINE, rect, width + 1)
    pygame.draw.rect(surface, palette.REFUSED, rect.inflate(-2, -2), width)
    if tile >= 6:
        pygame.draw.line(surface, palette.REFUSED, rect.bottomleft, rect.topright, width)


def draw_number(
    surface: pygame.Surface, label: pygame.Surface, top_left: tuple[int, int], tile: int, offset
) -> None:
    """A merge's number on a dark chip just inside its matched window's top-left corner."""
    x, y = top_left[1] * tile + offset[0], top_left[0] * tile + offset[1]
    box = label.get_rect(topleft=(x + 2, y + 2))
    surface.fill(palette.OUTLINE, box.inflate(4, 0))
    surface.blit(label, box)


def draw_robot_number(
    surface: pygame.Surface,
    label: pygame.Surface,
    cell: tuple[int, int],
    tile: int,
    offset,
    colour=palette.OUTLINE,
) -> pygame.Rect:
    """The robot's number beside its disc (up and right), so robots differ beyond colour:
    on a chip in the robot's ``colour`` with a dark edge (the label's ink is chosen by
    ``palette.ink_on``, so it reads on maroon as on mint). Returns the label's rect."""
    cx, cy = cell_centre(cell, tile)
    radius = max(4, int(tile * 0.4))
    box = label.get_rect(bottomleft=(cx + offset[0] + radius - 1, cy + offset[1] - radius + 3))
    draw_chip(surface, label, box, colour)
    return box


def draw_chip(surface: pygame.Surface, label: pygame.Surface, box: pygame.Rect, colour) -> None:
    """``label`` at ``box`` on a chip of ``colour`` one pixel wider, with a dark edge."""
    surface.fill(palette.OUTLINE, box.inflate(4, 2))
    surface.fill(colour, box.inflate(2, 0))
    surface.blit(label, box)


def count_text(robots: int) -> str:
    """The shared-cell badge's text: "×2" (a count, never taken for robot 2's number)."""
    return f"×{robots}"


def draw_count_badge(
    surface: pygame.Surface, label: pygame.Surface, number: pygame.Rect
) -> pygame.Rect:
    """How many robots share a cell ("×2"), joined to the right of the number chip of the
    robot drawn on top (``number``: that label's rect): light ink on a dark chip with a
    light edge, unlike the robots' coloured chips. Returns the badge label's rect."""
    box = label.get_rect(midleft=(number.right + 5, number.centery))
    surface.fill(palette.TEXT, box.inflate(6, 2))
    surface.fill(palette.OUTLINE, box.inflate(4, 0))
    surface.blit(label, box)
    return box
