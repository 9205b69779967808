"""Words for people: counts with the right number ("1 robot", "2 robots")."""

from __future__ import annotations


def counted(n: int, noun: str) -> str:
    """``n`` and ``noun``, plural unless n is 1 (nouns here take a plain 's')."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def group_name(members) -> str:
    """A group by its robots, numbered from 1: ``1,3`` (the game and ``cslam run`` agree)."""
    return ",".join(str(m) for m in members)


def pair_name(a, b) -> str:
    """Two groups about to merge: ``1,3 + 2,4``."""
    return f"{group_name(a)} + {group_name(b)}"
