"""The thesis's own numbers (thesis.txt, Chapter 5), to print beside ours.

Table 5.1 has no row for Map 4 in the thesis (Figures 5.2-5.5 also skip it);
Table 5.2 used Maps 1, 2 and 5 only. Keys are our map names ``map1`` .. ``map5``
(our maps are not the thesis's maps: only their size, 90-120 free cells, is
known; SPEC "Experiments").
"""

from __future__ import annotations

#: Table 5.1: average steps to explore, AP 80, WS 5, 30 runs; map -> {robots: steps}
TABLE_5_1: dict[str, dict[int, float]] = {
    "map1": {1: 165.82, 2: 134.39, 3: 81.17, 4: 67.56, 5: 57.21},
    "map2": {1: 162.39, 2: 114.78, 3: 80.65, 4: 70.91, 5: 59.52},
    "map3": {1: 129.26, 2: 111.21, 3: 80.39, 4: 70.56, 5: 62.26},
    "map5": {1: 167.04, 2: 126.52, 3: 80.56, 4: 68.91, 5: 57.69},
}

#: Table 5.2(a): average steps, 5 robots, WS 5, 30 runs; map -> {AP: steps}
#: ("standard deviations range from 5.4 to 10.3")
TABLE_5_2_STEPS: dict[str, dict[int, float]] = {
    "map1": {40: 51.73, 50: 51.13, 60: 53.4, 70: 52.73, 80: 59.66, 90: 68.86},
    "map2": {40: 52.53, 50: 49.1, 60: 51.0, 70: 52.53, 80: 61.1, 90: 68.3},
    "map5": {40: 50.5, 50: 50.93, 60: 54.13, 70: 56.7, 80: 58.46, 90: 66.6},
}

#: Table 5.2(b): average compute time in seconds, 5 robots, WS 5, 30 runs; map -> {AP: s}
TABLE_5_2_TIME: dict[str, dict[int, float]] = {
    "map1": {40: 3.30, 50: 3.74, 60: 3.87, 70: 4.34, 80: 7.02, 90: 15.13},
    "map2": {40: 2.59, 50: 2.95, 60: 4.36, 70: 4.56, 80: 22.73, 90: 39.13},
    "map5": {40: 3.59, 50: 4.37, 60: 4.28, 70: 5.50, 80: 8.69, 90: 12.76},
}


def lookup(table: dict[str, dict[int, float]], map_: str, x: float) -> float | None:
    """The thesis's value for our map name and column value, or None."""
    row = table.get(map_)
    if row is None or float(x) != int(x):
        return None
    return row.get(int(x))
