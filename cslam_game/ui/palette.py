"""Every colour the game uses, named by what it means (the legend reads from here).

Robot colours avoid the map's own colours (yellow fields, walls, visited
cells) so a robot never looks like a tile.
"""

from __future__ import annotations

from functools import cache

Colour = tuple[int, int, int]

BACKGROUND: Colour = (24, 26, 31)
PANEL_BG: Colour = (34, 37, 44)
TEXT: Colour = (225, 228, 232)
TEXT_DIM: Colour = (150, 156, 166)

UNKNOWN: Colour = (52, 56, 64)  #: the thesis's C: nothing known yet
WALL: Colour = (120, 94, 72)  #: the thesis's A: a wall (brick brown)
WALL_EDGE: Colour = (92, 70, 53)
YELLOW: Colour = (242, 201, 76)  #: the thesis's B: known free, not yet visited
YELLOW_EDGE: Colour = (214, 170, 50)
VISITED: Colour = (214, 224, 232)  #: a visited cell, drawn with its landmark value
VISITED_EDGE: Colour = (180, 192, 204)
VALUE_INK: Colour = (31, 41, 51)  #: the landmark digits
FREE: Colour = (214, 224, 232)  #: a free cell of the true map
FREE_EDGE: Colour = (196, 207, 217)

MATCH_OK: Colour = (255, 255, 255)  #: matched window of a correct merge
MATCH_WRONG: Colour = (255, 59, 48)  #: matched window of a wrong merge
#: the line between two robots that can talk (limited communication only): light cyan
#: with a dark outline, so it shows over walls and floor (and is no robot's colour)
COMM_LINK: Colour = (160, 240, 255)
#: conflicting cells of a refused merge (a frame with a slash, so not taken for a robot)
REFUSED: Colour = (255, 0, 128)
#: the match inspector: window cells that agree, disagree, or tell nothing (unknown on a side)
AGREE: Colour = (0, 200, 83)
DISAGREE: Colour = (255, 59, 48)
UNINFORMATIVE: Colour = (90, 96, 108)
OUTLINE: Colour = (0, 0, 0)  #: thin outline that keeps marks visible on any tile
INK_LIGHT: Colour = (255, 255, 255)  #: text on a dark chip (see ``ink_on``)

RUNNING: Colour = (76, 217, 100)
PAUSED: Colour = (255, 204, 0)
FINISHED: Colour = (90, 200, 250)
BANNER_ERROR: Colour = (176, 32, 40)
BANNER_INFO: Colour = (40, 96, 160)

#: one colour per robot (robot k uses ROBOTS[(k - 1) % 16]); a 16-colour set
#: chosen for contrast, with yellow and brown left out (those are map tiles)
ROBOTS: tuple[Colour, ...] = (
    (230, 25, 75),  # 1 red
    (60, 180, 75),  # 2 green
    (67, 99, 216),  # 3 blue
    (245, 130, 49),  # 4 orange
    (145, 30, 180),  # 5 purple
    (66, 212, 244),  # 6 cyan
    (240, 50, 230),  # 7 magenta
    (191, 239, 69),  # 8 lime
    (250, 190, 212),  # 9 pink
    (70, 153, 144),  # 10 teal
    (220, 190, 255),  # 11 lavender
    (128, 0, 0),  # 12 maroon
    (170, 255, 195),  # 13 mint
    (255, 216, 177),  # 14 apricot (navy was too near blue)
    (128, 128, 0),  # 15 olive
    (150, 150, 150),  # 16 grey (white read as a correct merge's frame)
)


def robot_colour(index: int) -> Colour:
    """Colour of the robot with 0-based ``index`` (shown as robot index + 1)."""
    return ROBOTS[index % len(ROBOTS)]


def _linear(channel: int) -> float:
    c = channel / 255
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def luminance(colour: Colour) -> float:
    """Relative luminance 0 (black) to 1 (white), as WCAG defines it."""
    r, g, b = (_linear(c) for c in colour[:3])
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


@cache
def ink_on(colour: Colour) -> Colour:
    """Black or white text on a chip of ``colour``: whichever contrasts more with it
    (white on maroon, blue and purple; black on the light and mid colours)."""
    lum = luminance(colour)
    return OUTLINE if (lum + 0.05) / 0.05 >= 1.05 / (lum + 0.05) else INK_LIGHT
