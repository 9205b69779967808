"""The log column's lines: what happened, worded once (merges, undos, the end).

Plain data and wording, no drawing: ``hud.draw_log`` shows the lines, the
controller adds them as the run's events arrive.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..core.result import MergeRecord
from . import palette

LOG_LINES = 200
#: the text of the line a restart leaves between two runs
DIVIDER = "─" * 6 + " new run " + "─" * 6

Colour = tuple[int, int, int]


@dataclass
class GameLog:
    """The newest ``LOG_LINES`` lines with their colours; ``scroll`` lines up from the end."""

    lines: list[tuple[str, Colour]] = field(default_factory=list)
    scroll: int = 0

    def add(self, line: str, colour: Colour = palette.TEXT) -> None:
        self.lines.append((line, colour))
        del self.lines[:-LOG_LINES]
        if self.scroll:
            self.scroll = min(self.scroll + 1, len(self.lines) - 1)

    def divider(self) -> None:
        """A visible break between two runs (never two in a row)."""
        if self.lines and self.lines[-1][0] != DIVIDER:
            self.add(DIVIDER, palette.TEXT_DIM)

    def scroll_by(self, lines: int) -> None:
        """Positive: back toward older lines; the view never leaves the log."""
        self.scroll = max(0, min(self.scroll + lines, max(len(self.lines) - 1, 0)))

    def visible(self, fit: int) -> list[tuple[str, Colour]]:
        """The ``fit`` lines to show, ending ``scroll`` lines above the newest."""
        if fit <= 0:
            return []
        end = len(self.lines) - self.scroll
        return self.lines[max(0, end - fit) : end]

    # list-like reading, as tests and older code use ``app.log``
    def __len__(self) -> int:
        return len(self.lines)

    def __getitem__(self, index):
        return self.lines[index]

    def __iter__(self):
        return iter(self.lines)


def members_text(rec: MergeRecord) -> tuple[str, str]:
    """The robots of both sides of a merge, as the log names them ("1,5" and "4")."""
    a = ",".join(map(str, rec.members[0] or (rec.robots[0],)))
    b = ",".join(map(str, rec.members[1] or (rec.robots[1],)))
    return a, b


def merge_line(rec: MergeRecord) -> tuple[str, Colour]:
    """``step 37: 1 + 3 at 80%, correct`` (or WRONG, in the wrong-merge colour)."""
    a, b = members_text(rec)
    verdict = "correct" if rec.correct else "WRONG"
    colour = palette.TEXT if rec.correct else palette.MATCH_WRONG
    return f"step {rec.step}: {a} + {b} at {rec.percent:.0f}%, {verdict}", colour


def undone_line(rec: MergeRecord, step: int) -> tuple[str, Colour]:
    a, b = members_text(rec)
    return f"step {step}: merge of {a} + {b} (step {rec.step}) undone", palette.MATCH_WRONG
