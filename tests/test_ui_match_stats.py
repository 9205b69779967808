"""The status bar's pair percentages: every unmerged pair, best first, never stale."""

from __future__ import annotations

from cslam_game.config import SimConfig
from cslam_game.core.matching import best_match
from cslam_game.core.simulation import Simulation
from cslam_game.ui.snapshot import Snapshotter
from cslam_game.ui.stats import TOO_SMALL, MatchStats


def _naive(shot) -> dict[tuple[int, int], float]:
    """Best window percentage per pair, straight from the matcher (north headings)."""
    out = {}
    gs = shot.groups
    for i in range(len(gs)):
        for j in range(i + 1, len(gs)):
            match = best_match(gs[i].grid, gs[j].grid, shot.ws)
            out[(gs[i].key, gs[j].key)] = TOO_SMALL if match is None else match.percent
    return out


def test_percents_follow_each_new_snapshot_and_are_sorted_best_first():
    shots = Snapshotter(Simulation(SimConfig(map="map3", robots=5, seed=2)), 0)
    stats = MatchStats()
    for _ in range(12):
        shot = shots.step()
        stats.refresh(shot)
        listed = stats.percents(shot)
        assert dict(listed) == _naive(shot)
        values = [p for _, p in listed]
        assert values == sorted(values, reverse=True)


def test_percents_change_when_the_values_do_for_the_same_snapshot():
    shots = Snapshotter(Simulation(SimConfig(map="map1", robots=3, seed=0)), 0)
    for _ in range(8):
        shot = shots.step()
    stats = MatchStats()
    assert {p for _, p in stats.percents(shot)} == {None}  # nothing computed yet
    stats.refresh(shot)
    assert dict(stats.percents(shot)) == _naive(shot)
    stats.reset()
    assert {p for _, p in stats.percents(shot)} == {None}
