"""Merged groups and how they were built, so a wrong merge can be undone (issue 5).

A group's map is the union of its members' own maps, each laid at its offset.
The group remembers its merges as a tree: a leaf is a robot, a node joins the
group on its left (which keeps its frame: it holds the lowest robot) with the
group on its right, turned clockwise by the merge's turn (random headings, issue
12) and laid at the merge's offset. With the merge guard every robot also
keeps its own map, written only by its own sensing and therefore always true.
Rebuilding a group from those own maps, bottom-up, stops at the lowest merge
whose two sides no longer fit together: that merge is undone and its right side
becomes a group again.
"""

from __future__ import annotations

from dataclasses import dataclass

from .local_map import LocalMap
from .merging import merge
from .rotation import turn_pos, turned_map

#: a robot index, or (left tree, right tree, offset of right's frame in left's, merge index,
#: quarter turns clockwise of right's frame before the offset)
Tree = int | tuple


@dataclass
class Group:
    """Robots sharing one map; the frame is that of the lowest-numbered member (``key``)."""

    members: list[int]
    map: LocalMap
    tree: Tree | None = None  #: None when not tracked (no merge guard, or the oracle)

    @property
    def key(self) -> int:
        return self.members[0]


def members_of(tree: Tree) -> list[int]:
    if isinstance(tree, int):
        return [tree]
    return sorted(members_of(tree[0]) + members_of(tree[1]))


def member_frames(tree: Tree) -> dict[int, tuple[int, tuple[int, int]]]:
    """Each member's own frame -> the tree's frame (the left-most robot's), as (turn, offset):
    own frame cell x lies at ``turn_pos(x, turn) + offset`` in the tree's frame."""
    if isinstance(tree, int):
        return {tree: (0, (0, 0))}
    left, right, (dr, dc), _, k = tree
    frames = member_frames(left)
    for robot, (turn, pos) in member_frames(right).items():
        r, c = turn_pos(pos, k)
        frames[robot] = ((turn + k) % 4, (r + dr, c + dc))
    return frames


def member_offsets(tree: Tree) -> dict[int, tuple[int, int]]:
    """Each member's own frame -> the tree's frame, for trees without turns (north headings)."""
    return {robot: pos for robot, (_, pos) in member_frames(tree).items()}


def compose(
    tree: Tree, own_maps: list[LocalMap], table_name: str = "thesis"
) -> tuple[LocalMap, Tree, list[Tree], list[int]]:
    """Rebuild a group from its members' own maps (``table_name``: how landmarks turn).

    Returns the map and tree of what still fits together, the right sides that were
    split off, and the indices of the merges undone to split them.
    """
    if isinstance(tree, int):
        return own_maps[tree].copy(), tree, [], []
    left, right, offset, index, turn = tree
    left_map, left_tree, left_off, left_undone = compose(left, own_maps, table_name)
    right_map, right_tree, right_off, right_undone = compose(right, own_maps, table_name)
    split, undone = left_off + right_off, left_undone + right_undone
    joined = merge(left_map, turned_map(right_map, table_name, turn), offset)
    if joined is None:
        return left_map, left_tree, [*split, right_tree], [*undone, index]
    return joined, (left_tree, right_tree, offset, index, turn), split, undone
