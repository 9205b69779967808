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
        if self.merge_guard:
            out["guarded_out"] = self.guarded_out
            out["undone_merges"] = self.undone_merges
        return out

    def behaviour(self) -> dict:
        """Every field that must repeat exactly for the same config (timings left out)."""
        out = asdict(self)
        del out["elapsed_s"], out["match_s"]
        return out
