"""What a run reports (SPEC "End of a run")."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


@dataclass(frozen=True)
class MergeRecord:
    """One accepted merge. Robots are numbered from 1; ``robots`` names the two groups' keys."""

    step: int
    robots: tuple[int, int]
    percent: float
    offset: tuple[int, int]
    correct: bool
    #: every robot of each side, and the matched windows' top-left in each side's frame
    members: tuple[tuple[int, ...], tuple[int, ...]] = ((), ())
    window_a: tuple[int, int] = (0, 0)
    window_b: tuple[int, int] = (0, 0)
    #: quarter turns clockwise applied to B's map before the offset (``headings="random"``);
    #: None when the run does not search turns (thesis: every robot faces north)
    rotation: int | None = None

    def to_dict(self) -> dict:
        out = {
            "step": self.step,
            "robots": list(self.robots),
            "percent": self.percent,
            "offset": list(self.offset),
            "correct": self.correct,
        }
        if self.rotation is not None:
            out["rotation"] = self.rotation
        return out


#: conflicting cells kept per refusal record (the count is always exact); see DECISIONS
MAX_REFUSAL_CELLS = 64


@dataclass(frozen=True)
class RefusalRecord:
    """One distinct alignment that was refused a merge, recorded the step it was first refused.

    Robots are numbered from 1, like ``MergeRecord``. ``cells`` are the conflicting overlap
    cells in A's frame, at most ``MAX_REFUSAL_CELLS`` of them (``conflicts`` counts them all).
    ``reason``: ``"conflict"`` (the thesis's check, §4.2.7), or the merge guard's reason for
    refusing a conflict-free best match (``"ambiguous"``, ``"thin"``), then ``conflicts`` is 0.
    """

    step: int
    robots: tuple[int, int]
    members: tuple[tuple[int, ...], tuple[int, ...]]
    percent: float
    offset: tuple[int, int]
    rotation: int | None
    conflicts: int
    cells: tuple[tuple[int, int], ...]
    window_a: tuple[int, int]
    window_b: tuple[int, int]
    reason: str = "conflict"

    def to_dict(self) -> dict:
        out = {
            "step": self.step,
            "robots": list(self.robots),
            "percent": self.percent,
            "offset": list(self.offset),
            "rotation": self.rotation,
            "conflicts": self.conflicts,
        }
        if self.reason != "conflict":
            out["reason"] = self.reason
        return out


@dataclass(frozen=True)
class RunResult:
    steps: int
    explored: bool
    all_merged: bool
    robots: int
    ws: int
    ap: float
    seed: int
    map: str
    free_cells: int
    lower_bound: int
    merges: tuple[MergeRecord, ...]
    wrong_merges: int
    inconsistencies: int
    map_accuracy: float
    elapsed_s: float
    match_s: float
    starts: tuple[tuple[int, int], ...]
    #: merges the matcher proposed at >= AP that the conflict check refused (not in the JSON)
    refused_merges: int = field(default=0, compare=False)
    #: whether the merge guard ran; then the JSON also carries the next two fields
    merge_guard: bool = False
    #: times (pair and step) the merge guard refused the match the thesis would have merged at
    guarded_out: int = 0
    #: merges undone after the robots' own observations contradicted them
    undone_merges: int = 0
    #: one record per distinct refused alignment, in the order first refused
    refusals: tuple[RefusalRecord, ...] = field(default=(), compare=False)
    #: the run ended as stalled: no map gained knowledge, no robot reached a new true cell
    stalled: bool = False
    #: (merge index, step) of every undone merge, in the order undone
    undone: tuple[tuple[int, int], ...] = ()
    #: the thesis's success: the step from which every robot shared one map (None: never)
    all_merged_step: int | None = None
    #: every group's robots at the end, numbered from 1, by lowest robot
    final_groups: tuple[tuple[int, ...], ...] = ()

    JSON_KEYS = (
        "steps", "explored", "all_merged", "robots", "ws", "ap", "seed", "map", "free_cells",
        "lower_bound", "merges", "wrong_merges", "inconsistencies", "map_accuracy",
        "elapsed_s", "match_s", "starts",
    )  # fmt: skip

    def to_dict(self) -> dict:
        """The JSON object of ``cslam run --json``."""
        out = {key: getattr(self, key) for key in self.JSON_KEYS}
        out["merges"] = [m.to_dict() for m in self.merges]
        out["starts"] = [list(s) for s in self.starts]
        out["refused_merges"] = self.refused_merges
        out["refusals"] = [r.to_dict() for r in self.refusals]
        out["undone_merges"] = self.undone_merges
        out["stalled"] = self.stalled
        out["all_merged_step"] = self.all_merged_step
        out["final_groups"] = [list(g) for g in self.final_groups]
        if self.merge_guard:
            out["guarded_out"] = self.guarded_out
        undone_at = dict(self.undone)
        for index, merge in enumerate(out["merges"]):
            if index in undone_at:
                merge["undone_at"] = undone_at[index]
        return out

    def behaviour(self) -> dict:
        """Every field that must repeat exactly for the same config (timings left out)."""
        out = asdict(self)
        del out["elapsed_s"], out["match_s"]
        return out
