"""Why two maps merged or did not: the best window pair, cell by cell, and the verdict.

The match inspector (issue 11 §2) shows the thesis's comparison of two local
maps (§4.2.6, the "4-D matrix" of window pairs reduced to its best pair) and
the reason for what happened to it (§4.2.7's conflict check, the merge guard,
the radio). This module only reads: grids, the refusal and merge records, and
whether the two groups could talk this step; it never changes a simulation.
``inspect_pair`` gathers those from a live ``Simulation``; the game passes
them from its snapshots (so the inspector can look at the past).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from . import confirmation
from .local_map import WALL, LocalMap
from .matching import Match, best_match
from .merging import frame_offset
from .overlap import agreeing_codes, conflict_cells
from .result import MAX_REFUSAL_CELLS, MergeRecord, RefusalRecord
from .rotation import turned_map

#: cell codes of the comparison grid
UNINFORMATIVE, AGREE, DISAGREE = 0, 1, 2

#: verdicts
BELOW_AP = "below AP"
MERGED = "merged"
REFUSED = "refused"
GUARDED = "refused by the guard"
OUT_OF_RANGE = "out of radio range"
LOST = "message lost"
TOO_SMALL = "maps smaller than WS x WS"
REACHES_AP = "reaches AP"
CONFIRMING = "waiting for confirmation"


def informative(codes: np.ndarray) -> np.ndarray:
    """Cells that can agree (SPEC "Matching"): walls and landmark values, not yellow/unknown."""
    return (codes == WALL) | (codes >= 0)


def compare(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """AGREE / DISAGREE / UNINFORMATIVE per cell of two aligned windows (int8)."""
    both = informative(a) & informative(b)
    out = np.full(a.shape, UNINFORMATIVE, dtype=np.int8)
    out[both & (a == b)] = AGREE
    out[both & (a != b)] = DISAGREE
    return out


@dataclass(frozen=True)
class Inspection:
    """The best window pair of two groups' maps and what became of it."""

    robots: tuple[int, int]  #: the groups' lowest robots, 1-based
    verdict: str
    words: str  #: the verdict as a sentence for the overlay
    ap: float
    ws: int
    percent: float | None = None  #: None while a map is smaller than WS x WS
    turn: int = 0  #: B's quarter turns clockwise for the best pair
    window_a: np.ndarray | None = None  #: A's WS x WS codes
    window_b: np.ndarray | None = None  #: B's WS x WS codes, turned
    cells: np.ndarray | None = None  #: AGREE / DISAGREE / UNINFORMATIVE
    offset: tuple[int, int] | None = None  #: B frame (turned) -> A frame of the best pair
    #: conflicting cells of the whole overlap at ``offset`` in A's frame (refused), bounded
    conflicts: tuple[tuple[int, int], ...] = ()
    conflict_count: int = 0
    refusal: RefusalRecord | None = None
    merge: MergeRecord | None = None
    counts: dict = field(default_factory=dict)  #: cells per AGREE / DISAGREE / UNINFORMATIVE
    members: tuple[tuple[int, ...], tuple[int, ...]] = ((), ())  #: both groups, 1-based

    @property
    def title(self) -> str:
        """``1,5 + 3``: the groups as the log names them."""
        a = ",".join(map(str, self.members[0] or (self.robots[0],)))
        b = ",".join(map(str, self.members[1] or (self.robots[1],)))
        return f"{a} + {b}"


def best_turned(a: LocalMap, b: LocalMap, ws: int, turns: Sequence[int], table: str):
    """(match, turn, B turned) of the best window pair over B's ``turns``; first turn wins ties."""
    best: tuple[Match, int, LocalMap] | None = None
    for k in turns:
        bk = turned_map(b, table, k)
        match = best_match(a.grid, bk.grid, ws)
        if match is not None and (best is None or match.agree > best[0].agree):
            best = (match, k, bk)
    return best


def judge(
    a: LocalMap,
    b: LocalMap,
    *,
    robots: tuple[int, int],
    members: tuple[tuple[int, ...], tuple[int, ...]],
    ws: int,
    ap: float,
    turns: Sequence[int] = (0,),
    table: str = "thesis",
    in_range: bool = True,
    lost: bool = False,
    refusals: Sequence[RefusalRecord] = (),
    confirmations: tuple[list, int] | None = None,
) -> Inspection:
    """The verdict on two unmerged groups' maps (A: the lower key), from the records given.

    Order of reasons: the radio first (no exchange, no match this step), then the
    maps' size, then AP, then the refusal records of these very groups at this
    alignment (the conflict check, or the guard's reason), then, with the merge guard
    (``confirmations``: its log and how much of it had happened), what the placement
    waits for (``core/confirmation.py``).
    """
    base = dict(robots=robots, ap=ap, ws=ws, members=members)
    found = best_turned(a, b, ws, turns, table)
    if found is None:
        return Inspection(verdict=TOO_SMALL, words="a map is still smaller than WS x WS", **base)
    match, turn, bk = found
    (ar, ac), (br, bc) = match.a_window, match.b_window
    wa = a.grid[ar : ar + ws, ac : ac + ws].copy()
    wb = bk.grid[br : br + ws, bc : bc + ws].copy()
    cells = compare(wa, wb)
    offset = frame_offset(a, bk, match.shift)
    detail = dict(
        percent=match.percent,
        turn=turn,
        window_a=wa,
        window_b=wb,
        cells=cells,
        offset=offset,
        counts={k: int(np.count_nonzero(cells == k)) for k in (AGREE, DISAGREE, UNINFORMATIVE)},
    )
    pct = f"{match.percent:.0f} %"
    if not in_range:
        words = f"out of radio range: no exchange this step (best pair {pct})"
        return Inspection(verdict=OUT_OF_RANGE, words=words, **base, **detail)
    if lost:
        words = f"message lost this step (best pair {pct})"
        return Inspection(verdict=LOST, words=words, **base, **detail)
    if match.percent < ap:
        words = f"below AP: best pair {pct} < AP {ap:g} %"
        return Inspection(verdict=BELOW_AP, words=words, **base, **detail)
    refusal = _refusal_for(refusals, members, turn, offset, len(turns) > 1)
    if refusal is not None and refusal.reason != "conflict":
        words = f"{pct} >= AP, refused by the merge guard: {refusal.reason}"
        return Inspection(verdict=GUARDED, words=words, refusal=refusal, **base, **detail)
    count, where = conflict_cells(a, bk, offset, MAX_REFUSAL_CELLS)
    if count or refusal is not None:
        words = f"{pct} >= AP, refused: {count} conflicting cell{'s' * (count != 1)} in the overlap"
        return Inspection(
            verdict=REFUSED,
            words=words,
            conflicts=where,
            conflict_count=count,
            refusal=refusal,
            **base,
            **detail,
        )
    if confirmations is not None:
        words = _awaiting(a, bk, members, turn, offset, confirmations, pct)
        return Inspection(verdict=CONFIRMING, words=words, **base, **detail)
    words = f"{pct} >= AP and no conflict: they merge"
    return Inspection(verdict=REACHES_AP, words=words, **base, **detail)


def _awaiting(a, bk, members, turn: int, offset, confirmations, pct: str) -> str:
    """What the guard's placement of B on A waits for: the bits its newly agreeing cells
    weigh so far against what a confirmation takes."""
    zero_based = tuple(tuple(m - 1 for m in side) for side in members)
    open_ = confirmation.waiting(*confirmations, zero_based)
    for key, step, then in open_:
        if key[2:] == (turn, offset):
            weights = confirmation.surprisal(
                confirmation.value_counts(a.grid), confirmation.value_counts(bk.grid)
            )
            bits = confirmation.fresh_bits(agreeing_codes(a, bk, offset), then, weights)
            return (
                f"{pct} >= AP, no conflict; accepted by the guard at step {step}: it merges"
                f" once new observations that agree weigh {confirmation.EVIDENCE_BITS:.1f}"
                f" bits ({bits:.1f} so far)"
            )
    if open_:
        key, step, _ = open_[0]
        return (
            f"{pct} >= AP, no conflict; the guard waits to confirm another placement"
            f" (offset {key[3]}, accepted at step {step})"
        )
    return f"{pct} >= AP, no conflict; the guard merges it once new observations confirm it"


def _refusal_for(refusals, members, turn: int, offset, turned: bool) -> RefusalRecord | None:
    """The newest refusal of exactly these groups at this alignment (the engine's key)."""
    rotation = turn if turned else None
    for rec in reversed(refusals):
        if rec.members == members and rec.offset == offset and rec.rotation == rotation:
            return rec
    for rec in reversed(refusals):  # the guard refuses the pair, whichever alignment
        if rec.members == members and rec.reason != "conflict":
            return rec
    return None


def merged(robots: tuple[int, int], record: MergeRecord, ap: float, ws: int) -> Inspection:
    """The verdict once the two robots share a map: the merge that joined them."""
    words = f"merged at step {record.step} at {record.percent:.0f} % (AP {ap:g} %)"
    if not record.correct:
        words += ": a WRONG merge"
    return Inspection(
        robots=robots, verdict=MERGED, words=words, ap=ap, ws=ws, percent=record.percent,
        merge=record, members=record.members,
    )  # fmt: skip


def joining_merge(
    merges: Sequence[MergeRecord], undone: Sequence[int], ra: int, rb: int
) -> MergeRecord | None:
    """The newest standing merge that put robots ``ra`` and ``rb`` (1-based) on one map."""
    gone = set(undone)
    for index in range(len(merges) - 1, -1, -1):
        rec = merges[index]
        if index in gone:
            continue
        a, b = rec.members
        if (ra in a and rb in b) or (ra in b and rb in a):
            return rec
    return None


def inspect_pair(sim, ra: int, rb: int) -> Inspection:
    """The verdict on robots ``ra`` and ``rb`` (1-based) in a live simulation, read only."""
    from .comm import _in_range

    ga, gb = sim.group_of(ra - 1), sim.group_of(rb - 1)
    config = sim.config
    if ga is gb:
        undone = [index for index, _ in sim.undone]
        record = joining_merge(sim.merges, undone, ra, rb)
        if record is not None:
            return merged((ra, rb), record, config.ap, config.ws)
    if ga.key > gb.key:
        ga, gb = gb, ga
    reach = _in_range(sim)
    near = bool(reach[ga.members][:, gb.members].any())
    lost = bool(getattr(sim.radio, "_lost", {}).get((ga.key, gb.key), False))
    return judge(
        ga.map,
        gb.map,
        robots=(ga.key + 1, gb.key + 1),
        members=(tuple(m + 1 for m in ga.members), tuple(m + 1 for m in gb.members)),
        ws=config.ws,
        ap=config.ap,
        turns=sim.turns,
        table=config.landmarks,
        in_range=near,
        lost=lost,
        refusals=sim.refusals,
        confirmations=_confirmations(sim),
    )


def _confirmations(sim) -> tuple[list, int] | None:
    """The guard's confirmation log as ``judge`` reads it (None without the guard)."""
    if sim.proposer is None:
        return None
    log = sim.proposer.confirmations.log
    return log, len(log)
