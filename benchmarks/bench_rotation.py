"""Rotation benchmark (issue 6): what matching over four turns costs on identical states.

    python benchmarks/bench_rotation.py [--seeds 5] [--maze-seeds 2] [--maps map1,...,maze61]

1. Fair factor. A random-heading run drives the maps; at every comparison the
   same two maps go to three matchers, each with its own caches: the four-turn
   matcher, a one-turn matcher on the true turn only, and four independent
   one-turn matchers (one per turn). Their CPU times (``time.process_time``,
   order rotated per call) give the cost of four turns relative to the true turn
   and relative to four separate matchers. The four-turn answer is checked
   against the run's and the one-turn answers on the way.
2. Per step, as ``simulate`` reports it: ``match_s / steps`` with north and with
   random headings (different runs: turned runs merge differently).

Prints figures, asserts nothing (machines are shared and noisy).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cslam_game import SimConfig, Simulation, simulate  # noqa: E402
from cslam_game.core.matching import Windows, candidate_windows  # noqa: E402
from cslam_game.core.rotation import TurnCache  # noqa: E402
from cslam_game.core.turn_matching import TurnMatcher  # noqa: E402

MAPS = ("map1", "map2", "map3", "map4", "map5", "maze61")


class _Side:
    """One way of matching, with its own matchers and caches, and the CPU time it took."""

    def __init__(self, sim: Simulation, turn_sets):
        self.sim, self.turn_sets = sim, turn_sets
        self.cache = TurnCache(sim.config.landmarks)
        self.matchers: dict[tuple, list[TurnMatcher]] = {}
        self.windows: dict[int, tuple[int, Windows]] = {}
        self.seconds = 0.0

    def window(self, local) -> Windows:
        """Own candidate windows (their derived arrays are built, and timed, like the run's)."""
        got = self.windows.get(local.uid)
        if got is None or got[0] != local.version:
            got = (local.version, candidate_windows(local.grid, self.sim.config.ws, self.sim.need))
            self.windows[local.uid] = got
        return got[1]

    def match(self, ga, gb, turns_for_pair):
        key = (ga.key, gb.key)
        if key not in self.matchers:
            ws, need = self.sim.config.ws, self.sim.need
            self.matchers[key] = [TurnMatcher(ws, need, t) for t in turns_for_pair]
        wa, wb = self.window(ga.map), self.window(gb.map)
        t0 = time.process_time()
        found = [m.match(ga.map, gb.map, wa, wb, self.cache) for m in self.matchers[key]]
        self.seconds += time.process_time() - t0
        return found


class SideBySide(Simulation):
    """A random-heading run whose every comparison is also timed on the three matchers."""

    def __init__(self, config: SimConfig):
        self.sides: dict[str, _Side] = {}
        self.calls = 0
        super().__init__(config)

    def _match(self, ga, gb):
        stamp = (ga.map.uid, ga.map.version, gb.map.uid, gb.map.version)
        cached = self._match_cache.get((ga.key, gb.key))
        fresh = self.radio.exchange(ga, gb) and (cached is None or cached[0] != stamp)
        match = super()._match(ga, gb)
        if fresh:
            self._compare(ga, gb, match)
        return match

    def _compare(self, ga, gb, match) -> None:
        if not self.sides:
            self.sides = {name: _Side(self, None) for name in ("four", "true", "each")}
        true_turn = self.true_alignment(ga, gb)[1]
        plans = {
            "four": [(0, 1, 2, 3)],
            "true": [(true_turn,)],
            "each": [(0,), (1,), (2,), (3,)],
        }
        names = list(plans)
        shift = self.calls % len(names)
        found = {}
        for name in names[shift:] + names[:shift]:
            found[name] = self.sides[name].match(ga, gb, plans[name])
        self.calls += 1
        assert _key(found["four"][0]) == _key(match), "four-turn matcher differs from the run's"
        ranked = found["four"][0].ranked() if found["four"][0] else ()
        per_turn = {t.turn: _key(t) for t in ranked}
        assert per_turn.get(true_turn) == _key(found["true"][0]), "true turn differs"


def _key(found):
    if found is None:
        return None
    return (found.match.agree, found.turn, found.match.a_window, found.match.b_window)


def fair_factor(name: str, seeds: int) -> None:
    totals = {"four": 0.0, "true": 0.0, "each": 0.0}
    calls = 0
    for seed in range(seeds):
        sim = SideBySide(SimConfig(map=name, robots=5, seed=seed, headings="random"))
        sim.run()
        calls += sim.calls
        for side, t in sim.sides.items():
            totals[side] += t.seconds
    per = {k: 1e3 * v / max(calls, 1) for k, v in totals.items()}
    print(
        f"  {name:7s} {calls:6d} calls  true turn {per['true']:.3f}  four turns {per['four']:.3f}"
        f"  4 separate {per['each']:.3f} ms/call   four/true {totals['four'] / totals['true']:.2f}"
        f"  four/separate {totals['four'] / totals['each']:.2f}"
    )


def per_step(name: str, seeds: int) -> None:
    out = []
    for headings in ("north", "random"):
        match_s = steps = 0
        for seed in range(seeds):
            r = simulate(SimConfig(map=name, robots=5, seed=seed, headings=headings))
            match_s, steps = match_s + r.match_s, steps + r.steps
        out.append(1e3 * match_s / steps)
    print(f"  {name:7s} north {out[0]:.3f}  random {out[1]:.3f} ms/step  ({out[1] / out[0]:.1f}x)")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=5, help="seeds per ~100-cell map")
    p.add_argument("--maze-seeds", type=int, default=2, help="seeds on maze maps")
    p.add_argument("--maps", default=",".join(MAPS))
    args = p.parse_args()
    maps = args.maps.split(",")
    print("Fair factor: matching CPU per comparison on identical states (random headings)")
    for name in maps:
        fair_factor(name, args.maze_seeds if name.startswith("maze") else args.seeds)
    print("Per step, north vs random headings (different runs; match_s / steps)")
    for name in maps:
        per_step(name, args.maze_seeds if name.startswith("maze") else args.seeds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
