"""Where a refused merge's conflicting cells lie on A's map, B's map and the true map.

A ``RefusalRecord`` lists the cells in A's frame. B's frame carries onto A's by
turning ``rotation`` quarter turns and adding ``offset`` (as a merge moves B's
robots), so B's cell is the inverse; the true cell is A's frame placed on the
truth by A's key robot's start and turn (``MapView.true_cell``).
"""

from __future__ import annotations

from ..core.result import RefusalRecord
from ..core.rotation import turn_pos
from .snapshot import MapView

Cell = tuple[int, int]


def in_b_frame(rec: RefusalRecord, cell: Cell) -> Cell:
    """A's frame cell in B's own (unturned) frame."""
    gap = (cell[0] - rec.offset[0], cell[1] - rec.offset[1])
    return turn_pos(gap, -(rec.rotation or 0))


def panel_cells(rec: RefusalRecord, view: MapView) -> list[Cell]:
    """The record's cells as array cells of ``view`` if it is A's or B's map, else []."""
    if view.key == rec.robots[0] - 1:
        return [view.index_of(c) for c in rec.cells]
    if view.key == rec.robots[1] - 1:
        return [view.index_of(in_b_frame(rec, c)) for c in rec.cells]
    return []


def true_cells(rec: RefusalRecord, groups: tuple[MapView, ...]) -> list[Cell]:
    """The record's cells on the true map, placed by A's frame (if A's group is live)."""
    for view in groups:
        if view.key == rec.robots[0] - 1:
            return [view.true_cell(c) for c in rec.cells]
    return []
