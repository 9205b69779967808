"""The merge guard's proposals: where (if anywhere) to merge a matched pair of groups.

``guard.choose`` decides one pair; this part of the run feeds it (the pair's
candidates, B's other turns as rivals, the other live maps as the family, the
offsets known to conflict), keeps what it read so a pass that changed none of it
replays the verdict, and holds an accepted placement until new observations
confirm it (``confirmation``). The step loop (``simulation``) owns the groups
and the counters; this holds only the guard's caches.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .confirmation import Confirmations, surprisal, value_counts
from .family_rival import SpectraCache
from .groups import Group
from .guard import Offsets, Verdict, best_clean, choose
from .local_map import LocalMap
from .overlap import agreeing_codes
from .pair_matching import TranslationBests
from .rotation import turn_windows

if TYPE_CHECKING:
    from .simulation import Simulation


class GuardProposer:
    """The guard's side of ``Simulation._proposal``, with its caches per map uids."""

    def __init__(self, sim: Simulation):
        self.sim = sim
        #: per (map uids, turn): the offsets that conflicted, with the run's inconsistency
        #: count then (a conflict stays until sensing overwrites a cell)
        self.conflicts: dict[tuple, tuple[int, Offsets]] = {}
        #: the last verdict per (map uids, turn), with both maps' versions and, when the
        #: verdict asked the other live maps (``family_rival``), the family's epoch: a
        #: pass after a merge proposes again every pair whose maps did not change
        self.verdicts: dict[tuple, tuple[tuple[int, int], int | None, Verdict]] = {}
        #: changes whenever a live map may have changed (a new step's sensing, a merge),
        #: with the family test's transforms of the live maps kept for one such pass
        self.family_epoch = 0
        self.spectra = SpectraCache()
        #: with random headings: the candidates per (group keys, turn of B)
        self.turned_bests: dict[tuple, TranslationBests] = {}
        #: per (map uids, turn of B): the best conflict-free agreement, with the versions
        self.best_cleans: dict[tuple, tuple[tuple[int, int], int]] = {}
        #: placements waiting for new observations to confirm them
        self.confirmations = Confirmations()
        #: per map uid: its informative cells per code, with its version (``_counts``)
        self.value_counts: dict[int, tuple[tuple[int, int], np.ndarray]] = {}

    def new_pass(self) -> None:
        """A pass over the pairs begins: sensing or a merge may have changed live maps."""
        self.family_epoch += 1
        self.spectra.new_pass()

    def propose(self, ga: Group, gb: Group, b_map: LocalMap, turn: int):
        """(frame offset, agreeing cells, window A, window B) to merge B (turned ``turn``
        times: ``b_map``) into A at, or None."""
        key = (ga.map.uid, gb.map.uid, turn)
        stamp = (ga.map.version, gb.map.version)
        seen = self.verdicts.get(key)
        if seen is not None and seen[0] == stamp and seen[1] in (None, self.family_epoch):
            return self._accepted(ga, gb, b_map, turn, seen[2])  # nothing it read changed
        sim = self.sim
        others, asked = self.other_maps(ga, gb)
        verdict = choose(
            ga.map, b_map, sim.config.ws, self._candidates(ga, gb, b_map, turn),
            sim.config.guard_overlap, self._rivals(ga.map, gb.map, turn), self._known(key),
            others=others, spectra=self.spectra, waits=self._waits(ga, gb, b_map, turn),
        )  # fmt: skip
        # (a waiting verdict asked no family and replays while both maps keep their
        # versions: its answer, no merge, holds as long, since the placement's agreeing
        # cells, and so its bits, change only with the maps)
        self.verdicts[key] = (stamp, self.family_epoch if asked else None, verdict)
        return self._accepted(ga, gb, b_map, turn, verdict)

    def _candidates(self, ga: Group, gb: Group, b_map: LocalMap, turn: int):
        """The window pairs reaching AP that ``choose`` weighs (each translation's best)."""
        sim = self.sim
        if len(sim.turns) == 1:
            windows = (sim._windows(ga.map), sim._windows(gb.map))
            return sim._pair_matchers[(ga.key, gb.key)].pairs_above(ga.map, gb.map, *windows)
        # B turned: each turn's candidates kept apart; rivals come from all four turns
        base = sim._windows(gb.map)
        wb = turn_windows(base, gb.map.shape, sim.config.landmarks, turn)
        bests = self.turned_bests.get((ga.key, gb.key, turn))
        if bests is None:
            bests = self.turned_bests[(ga.key, gb.key, turn)] = TranslationBests(
                sim.config.ws, sim.need
            )
        return bests.pairs(ga.map, b_map, sim._windows(ga.map), wb, gb.map, base, turn)

    def _known(self, key: tuple) -> Offsets:
        """The offsets of this pair of maps and turn known to conflict."""
        known = self.conflicts.get(key)
        if known is None or known[0] != self.sim.inconsistencies:
            known = self.conflicts[key] = (self.sim.inconsistencies, Offsets())
        return known[1]

    def _accepted(self, ga: Group, gb: Group, b_map: LocalMap, turn: int, verdict: Verdict):
        """Count and record the verdict; the proposal it accepts once confirmed, or None."""
        sim = self.sim
        sim.guarded_out += verdict.refused > 0  # the thesis's best match was refused
        if verdict.first_refused is not None:
            offset, agree, window_a, window_b, reason = verdict.first_refused
            sim.refused_merges += reason == "conflict"
            sim.record_refusal(ga, gb, b_map, offset, agree, window_a, window_b, turn, reason)
        if verdict.offset is None or verdict.waiting:
            return None
        if not self.confirmed(ga, gb, b_map, turn, verdict.offset):
            return None
        return verdict.offset, verdict.agree, verdict.window_a, verdict.window_b

    def confirmed(self, ga: Group, gb: Group, b_map: LocalMap, turn: int, offset) -> bool:
        """Has the placement been confirmed by observations made since the guard first
        accepted it (``core/confirmation.py``)?"""
        return self.confirmations.confirmed(*self._evidence(ga, gb, b_map, turn, offset))

    def _waits(self, ga: Group, gb: Group, b_map: LocalMap, turn: int):
        """``choose``'s ``waits``: was the placement accepted before, and do the
        observations since still not confirm it?"""

        def waits(offset) -> bool:
            return self.confirmations.waits(*self._evidence(ga, gb, b_map, turn, offset))

        return waits

    def _evidence(self, ga: Group, gb: Group, b_map: LocalMap, turn: int, offset):
        """What ``Confirmations`` weighs for a placement: (key, step, agreeing cells per
        code, the bits a chance agreement on each code is worth in these two maps)."""
        key = (tuple(ga.members), tuple(gb.members), turn, offset)
        agreeing = agreeing_codes(ga.map, b_map, offset)

        def weights():
            return surprisal(self._counts(ga.map), self._counts(b_map))

        return key, self.sim.step_count, agreeing, weights

    def _counts(self, local: LocalMap) -> np.ndarray:
        """``value_counts`` of a map, kept while it does not change."""
        stamp = (local.uid, local.version)
        seen = self.value_counts.get(local.uid)
        if seen is None or seen[0] != stamp:
            seen = self.value_counts[local.uid] = (stamp, value_counts(local.grid))
        return seen[1]

    def other_maps(self, ga: Group, gb: Group):
        """The family (``family_rival``): the other live maps that A or B hear this step
        (the radio), in every searched turn; asked for lazily. Returns the asking
        function and a list that is non-empty once it was asked (the verdict then
        depends on the family, see ``verdicts``)."""
        sim, asked = self.sim, []
        turned = sim._turn_cache.turned

        def others() -> list[LocalMap]:
            asked.append(True)
            heard = sim.radio.exchange
            family = [g for g in sim.groups if g is not ga and g is not gb]
            return [
                turned(g.map, k) for g in family if heard(ga, g) or heard(gb, g) for k in sim.turns
            ]

        return others, asked

    def _rivals(self, a: LocalMap, b: LocalMap, turn: int):
        """The rival from B's other turns (random headings; None with north headings):
        asked for lazily, computed once."""
        turns = self.sim.turns
        if len(turns) == 1:
            return None

        def best() -> int:
            return max(self._best_clean(a, b, k) for k in turns if k != turn)

        return best

    def _best_clean(self, a: LocalMap, b: LocalMap, turn: int) -> int:
        """``guard.best_clean`` of A against B turned, kept while neither map changes (each
        of B's turns is the others' rival)."""
        key, stamp = (a.uid, b.uid, turn), (a.version, b.version)
        seen = self.best_cleans.get(key)
        if seen is None or seen[0] != stamp:
            turned = self.sim._turn_cache.turned(b, turn)
            seen = self.best_cleans[key] = (stamp, best_clean(a, turned))
        return seen[1]

    def forget(self, live: set[int], maps: set[int]) -> None:
        """Drop what belongs to groups (keys ``live``) and maps (uids ``maps``) no longer
        alive."""
        turns = len(self.sim.turns)
        if len(self.turned_bests) > turns * len(live) * (len(live) - 1) // 2:
            for key in [k for k in self.turned_bests if not (k[0] in live and k[1] in live)]:
                del self.turned_bests[key]
        self.confirmations.keep_only(
            {tuple(g.members) for g in self.sim.groups}, self.sim.step_count
        )
        self.spectra.bounds.keep_only(maps)
        for uid in [u for u in self.value_counts if u not in maps]:  # (and turned copies:
            del self.value_counts[uid]  # a new uid a version)
        for cache in (self.conflicts, self.verdicts, self.best_cleans):
            if len(cache) > 2 * turns * len(maps) ** 2:
                for key in [k for k in cache if not {k[0], k[1]} <= maps]:
                    del cache[key]
