"""The log column's lines: what happened, worded once (merges, undos, the end).

Plain data and wording, no drawing: ``hud.draw_log`` shows the lines, the
controller adds them as the run's events arrive.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..core.result import MergeRecord, RefusalRecord
from ..wording import counted
from . import palette
from .names import ranges

#: lines kept; past it the oldest refusal lines go first: merges, undos and a run's end
#: stay (at most a few per robot), so looking back always shows the run's decisions
LOG_LINES = 200
#: refusal lines listed for one step; the rest are counted in one line, so a guarded
#: swarm refusing hundreds of placements a step cannot bury that step's merges
REFUSALS_PER_STEP = 3
#: the text of the line a restart leaves between two runs
DIVIDER = "—" * 4 + " new run " + "—" * 4  #: em dashes: the font has no box-drawing lines

Colour = tuple[int, int, int]


@dataclass
class GameLog:
    """The log's lines with their colours and steps: the newest ``LOG_LINES``, and every
    merge, undo and end line of the run however old.

    A line of the current run carries the step it tells of: looking at the past
    shows only the lines up to the shown step, so the log reads as it did then.
    ``scroll`` counts lines up from the newest shown (the mouse wheel). Lines let go
    are counted (``dropped``) and the log says so at its top.
    """

    lines: list[tuple[str, Colour]] = field(default_factory=list)
    steps: list[int | None] = field(default_factory=list)  #: None: an earlier run's line
    #: per line: a refusal's (or a count of refusals): the lines let go first
    refusals: list[bool] = field(default_factory=list)
    scroll: int = 0
    dropped: int = 0  #: lines let go for newer ones
    _refused: tuple[int | None, int, int] = (None, 0, -1)  #: step, refusals, summary line

    def add(
        self,
        line: str,
        colour: Colour = palette.TEXT,
        step: int | None = None,
        refusal: bool = False,
    ) -> None:
        self.lines.append((line, colour))
        self.steps.append(step)
        self.refusals.append(refusal)
        if len(self.lines) > LOG_LINES:
            self._let_go()
        if self.scroll:
            self.scroll = min(self.scroll + 1, len(self.lines) - 1)

    def _let_go(self) -> None:
        """Drop the oldest refusal line, never the one just added; with none left, keep
        everything (decisions: a few per robot at most)."""
        index = next((k for k, r in enumerate(self.refusals[:-1]) if r), None)
        if index is None:
            return
        del self.lines[index], self.steps[index], self.refusals[index]
        self.dropped += 1
        at, count, summary = self._refused
        if summary == index:
            summary = -1
        self._refused = (at, count, summary - (0 <= index < summary))

    def add_refusal(self, line: str, colour: Colour, step: int) -> None:
        """A refusal's line, or past ``REFUSALS_PER_STEP`` of one step, one more counted
        in that step's "more refused" line."""
        at, count, summary = self._refused
        count = count + 1 if at == step else 1
        if count <= REFUSALS_PER_STEP:
            self.add(line, colour, step, refusal=True)
            summary = self._refused[2]  # (moved up if an older line was let go)
        elif summary >= 0 and self.steps[summary] == step:
            self.lines[summary] = (more_refused_line(step, count - REFUSALS_PER_STEP), colour)
        else:
            self.add(more_refused_line(step, count - REFUSALS_PER_STEP), colour, step, True)
            summary = len(self.lines) - 1
        self._refused = (step, count, summary)

    def new_run(self, divider: bool) -> None:
        """The lines so far belong to an ended run; ``divider``: draw a line under them."""
        self.steps = [None] * len(self.lines)
        self.refusals = [True] * len(self.lines)  # an ended run's lines go first
        self._refused = (None, 0, -1)
        if divider and self.lines and self.lines[-1][0] != DIVIDER:
            self.add(DIVIDER, palette.TEXT_DIM)
        self.scroll = 0

    def scroll_by(self, lines: int) -> None:
        """Positive: back toward older lines; the view never leaves the log."""
        self.scroll = max(0, min(self.scroll + lines, max(len(self.lines) - 1, 0)))

    def upto(self, step: int) -> list[tuple[str, Colour]]:
        """The lines as they stood when ``step`` was the newest step, under a note when
        older lines were let go (else a look into the past could show an empty log)."""
        kept = [line for line, at in zip(self.lines, self.steps) if at is None or at <= step]
        if not self.dropped:
            return kept
        return [(dropped_line(self.dropped), palette.TEXT_DIM), *kept]

    def visible(self, step: int, fit: int) -> list[tuple[str, Colour]]:
        """The ``fit`` lines to show at ``step``, ending ``scroll`` lines above the newest."""
        if fit <= 0:
            return []
        lines = self.upto(step)
        end = max(len(lines) - self.scroll, min(fit, len(lines)))
        return lines[max(0, end - fit) : end]

    # list-like reading, as tests and older code use ``app.log``
    def __len__(self) -> int:
        return len(self.lines)

    def __getitem__(self, index):
        return self.lines[index]

    def __iter__(self):
        return iter(self.lines)


def members_text(rec: MergeRecord | RefusalRecord) -> tuple[str, str]:
    """The robots of both sides of a merge or refusal, as the log names them ("1, 3-12"
    and "2": a group of many robots stays short)."""
    return ranges(rec.members[0] or (rec.robots[0],)), ranges(rec.members[1] or (rec.robots[1],))


def merge_line(rec: MergeRecord, number: int | None = None) -> tuple[str, Colour]:
    """``#2 step 37: 1 + 3 at 80%, correct`` (or WRONG, in the wrong-merge colour); the
    number is the one on the merge's matched windows."""
    a, b = members_text(rec)
    verdict = "correct" if rec.correct else "WRONG"
    colour = palette.TEXT if rec.correct else palette.MATCH_WRONG
    head = f"#{number} " if number is not None else ""
    return f"{head}step {rec.step}: {a} + {b} at {rec.percent:.0f}%, {verdict}", colour


def undone_line(rec: MergeRecord, step: int) -> tuple[str, Colour]:
    a, b = members_text(rec)
    return f"step {step}: merge of {a} + {b} (step {rec.step}) undone", palette.MATCH_WRONG


def more_refused_line(step: int, count: int) -> str:
    return f"step {step}: {counted(count, 'more refusal')}, not listed"


def dropped_line(count: int) -> str:
    return f"({counted(count, 'older line')} not kept: refusals go first, merges stay)"


def refusal_line(rec: RefusalRecord) -> tuple[str, Colour]:
    """``step 37: 1 + 3 at 80 %: refused, 2 conflicting cells`` (or the guard's reason)."""
    a, b = members_text(rec)
    if rec.reason == "conflict":
        why = f"refused, {counted(rec.conflicts, 'conflicting cell')}"
    else:
        why = f"refused by the guard ({rec.reason})"
    return f"step {rec.step}: {a} + {b} at {rec.percent:.0f} %: {why}", palette.REFUSED
