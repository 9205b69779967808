"""Landmark field values (thesis §4.2.4, Table 4.1; SPEC "Landmark values").

A cell's value depends only on which of its four neighbours are free. We write
that as a 4-bit *open mask* (N=1, E=2, S=4, W=8) and look the value up in a
16-entry table, so every table is a plain numpy array indexed by the mask.
"""

from __future__ import annotations

import numpy as np

# mask bits in N, E, S, W order (the same order as ``DIRECTIONS``)
MASK_BITS = (1, 2, 4, 8)


def _thesis_table() -> np.ndarray:
    table = np.zeros(16, dtype=np.int8)  # straight corridors, dead ends, isolated: 0
    n, e, s, w = MASK_BITS
    table[e | w | s] = 1
    table[n | w | s] = 2
    table[n | e | w] = 3
    table[n | e | s] = 4
    table[n | e] = 5
    table[e | s] = 6
    table[s | w] = 7
    table[w | n] = 8
    table[n | e | s | w] = 9
    return table


TABLES: dict[str, np.ndarray] = {
    "thesis": _thesis_table(),
    "mask16": np.arange(16, dtype=np.int8),
}
for _t in TABLES.values():
    _t.setflags(write=False)


def table(name: str) -> np.ndarray:
    """The 16-entry value table called ``name`` (``thesis`` or ``mask16``)."""
    try:
        return TABLES[name]
    except KeyError:
        raise ValueError(f"unknown landmark table {name!r}; choose from {sorted(TABLES)}") from None


def open_mask(north: bool, east: bool, south: bool, west: bool) -> int:
    return (north * 1) | (east * 2) | (south * 4) | (west * 8)


def rotate_mask_cw(mask: int, quarter_turns: int = 1) -> int:
    """The open mask of a cell after the map turns clockwise by 90° ``quarter_turns`` times."""
    k = quarter_turns % 4
    return ((mask << k) | (mask >> (4 - k))) & 0xF


def rotation_table(name: str, quarter_turns: int = 1) -> np.ndarray:
    """Map a landmark value to its value after a clockwise rotation of the map.

    Both shipped tables rotate exactly: every value's masks all rotate to masks
    sharing one value (checked in the tests for every mask).
    """
    values = table(name)
    out = np.arange(max(16, int(values.max()) + 1), dtype=np.int8)
    for mask in range(16):
        out[values[mask]] = values[rotate_mask_cw(mask, quarter_turns)]
    return out


def true_landmarks(free: np.ndarray, table_name: str) -> np.ndarray:
    """Landmark value of every cell of a true map (walls get -1)."""
    padded = np.pad(free, 1, constant_values=False)
    north = padded[:-2, 1:-1]
    east = padded[1:-1, 2:]
    south = padded[2:, 1:-1]
    west = padded[1:-1, :-2]
    masks = north * 1 + east * 2 + south * 4 + west * 8
    values = table(table_name)[masks]
    return np.where(free, values, -1).astype(np.int8)
