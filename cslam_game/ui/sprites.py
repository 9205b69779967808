"""The tile sprites: one 32x32 picture per cell code, drawn from flat fills only.

``tools/make_assets.py`` saves them into ``assets/`` (so they can be looked at
or replaced); the renderer loads them from there and, if the folder is missing
(an installed package), draws the same pictures in memory. Digits come from a
3x5 pixel font, so the pictures never depend on a font library's version.
"""

from __future__ import annotations

from pathlib import Path

import pygame

from ..core.local_map import UNKNOWN, WALL, YELLOW
from . import palette

SPRITE_SIZE = 32
#: landmark values the sprites cover: 0-9 for the thesis table, 0-15 for mask16
MAX_VALUE = 15
EDGE = 2  #: darker right and bottom edge, so neighbouring tiles stay apart

# 3x5 pixel digits, one string per row, '#' = ink
_DIGITS = {
    "0": ("###", "#.#", "#.#", "#.#", "###"),
    "1": (".#.", "##.", ".#.", ".#.", "###"),
    "2": ("###", "..#", "###", "#..", "###"),
    "3": ("###", "..#", ".##", "..#", "###"),
    "4": ("#.#", "#.#", "###", "..#", "..#"),
    "5": ("###", "#..", "###", "..#", "###"),
    "6": ("###", "#..", "###", "#.#", "###"),
    "7": ("###", "..#", ".#.", ".#.", ".#."),
    "8": ("###", "#.#", "###", "#.#", "###"),
    "9": ("###", "#.#", "###", "..#", "###"),
}


def assets_dir() -> Path:
    """The repository's ``assets/`` folder."""
    return Path(__file__).resolve().parents[2] / "assets"


def codes() -> list[int]:
    """Every cell code that has a sprite."""
    return [UNKNOWN, WALL, YELLOW, *range(MAX_VALUE + 1)]


def sprite_name(code: int) -> str:
    """File name of a code's sprite in ``assets/``."""
    names = {UNKNOWN: "unknown", WALL: "wall", YELLOW: "yellow"}
    return f"tile_{names[code]}.png" if code in names else f"tile_value_{code}.png"


def fill_colour(code: int) -> palette.Colour:
    """The flat colour of a code, used where a tile is too small for its sprite."""
    if code == UNKNOWN:
        return palette.UNKNOWN
    if code == WALL:
        return palette.WALL
    if code == YELLOW:
        return palette.YELLOW
    return palette.VISITED


def _edge_colour(code: int) -> palette.Colour:
    if code == WALL:
        return palette.WALL_EDGE
    if code == YELLOW:
        return palette.YELLOW_EDGE
    if code >= 0:
        return palette.VISITED_EDGE
    return palette.UNKNOWN


def draw_sprite(code: int) -> pygame.Surface:
    """The 32x32 picture of one cell code (no display needed)."""
    size = SPRITE_SIZE
    surface = pygame.Surface((size, size))
    surface.fill(_edge_colour(code))
    surface.fill(fill_colour(code), pygame.Rect(0, 0, size - EDGE, size - EDGE))
    if code >= 0:
        _draw_number(surface, str(code), palette.VALUE_INK)
    return surface


def _draw_number(surface: pygame.Surface, text: str, ink: palette.Colour) -> None:
    """Pixel-font digits centred in the tile's inner square, as large as fit."""
    inner = SPRITE_SIZE - EDGE
    width = 4 * len(text) - 1  # 3 columns a digit, 1 column between digits
    scale = min((inner - 6) // width, (inner - 6) // 5)
    left = (inner - width * scale) // 2
    top = (inner - 5 * scale) // 2
    for k, ch in enumerate(text):
        for row, bits in enumerate(_DIGITS[ch]):
            for col, bit in enumerate(bits):
                if bit == "#":
                    x = left + (4 * k + col) * scale
                    surface.fill(ink, pygame.Rect(x, top + row * scale, scale, scale))


def load_sprites(folder: Path | None = None) -> dict[int, pygame.Surface]:
    """Sprites by code from ``folder`` (default ``assets/``), drawn in memory where missing."""
    folder = assets_dir() if folder is None else folder
    sprites = {}
    for code in codes():
        path = folder / sprite_name(code)
        try:
            image = pygame.image.load(str(path))
        except (FileNotFoundError, pygame.error):
            image = draw_sprite(code)
        if image.get_size() != (SPRITE_SIZE, SPRITE_SIZE):
            image = draw_sprite(code)
        sprites[code] = image
    return sprites
