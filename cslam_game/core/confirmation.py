"""The merge guard merges only a placement that new observations confirmed (issue 12 §2).

The guard's choice is the best of many hypotheses: every translation of every pair
of maps, thousands of pairs a step with 100 robots. A placement chosen as the best of
so many is partly chosen for its luck, so the cells that chose it cannot also prove
it. What can is evidence that did not take part in the choice: cells observed *after*
the guard first accepted it. So a first acceptance only records the placement and
its agreement; the merge happens at a later step when the guard accepts the same
placement of the same groups again and its overlap has gained agreeing cells (new
observations fell into it and none conflicted). A wrong placement of a perfect maze
is usually contradicted by the next cells the robots see (the reason it was undone
before); a right one keeps agreeing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: (A's members, B's members, B's turn, frame offset)
Key = tuple[tuple[int, ...], tuple[int, ...], int, tuple[int, int]]


@dataclass
class Confirmations:
    """Placements the guard accepted once, with the step and agreeing cells then."""

    first: dict[Key, tuple[int, int]] = field(default_factory=dict)

    def confirmed(self, key: Key, step: int, agree: int) -> bool:
        """Is this acceptance a confirmation (a later step, more agreeing cells than at
        the first acceptance)? The first one is recorded."""
        seen = self.first.setdefault(key, (step, agree))
        return step > seen[0] and agree > seen[1]

    def keep_only(self, live: set[tuple[int, ...]]) -> None:
        """Forget placements of groups that no longer exist (merged or split)."""
        for key in [k for k in self.first if not (k[0] in live and k[1] in live)]:
            del self.first[key]
