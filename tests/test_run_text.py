"""``cslam run``'s text (issue 11): groups named 1,3 + 2,4, refusals, undone merges, success."""

from cslam_game import SimConfig, Simulation, simulate
from cslam_game.cli.run import SHOWN_REFUSALS, summary
from cslam_game.wording import group_name, pair_name
from tests.helpers import force_wrong_merge, run_cli


def test_groups_are_named_by_their_robots():
    assert group_name((1, 3)) == "1,3" and pair_name((1, 3), (2, 4)) == "1,3 + 2,4"


def test_text_names_groups_counts_refusals_and_says_success(capsys):
    code, out, _ = run_cli(capsys, "run", "--map", "map1", "--seed", "0")
    result = simulate(SimConfig(map="map1", seed=0))
    assert code == 0 and result.all_merged and result.refusals
    last = result.merges[-1]
    assert f"success: every robot merged into one map at step {last.step}" in out
    assert f"final map accuracy {result.map_accuracy:.3f}" in out
    assert f"refused: {result.refused_merges} ({len(result.refusals)} distinct" in out
    for m in result.merges:  # each merge names both groups in full
        assert f"step {m.step:4d}: {pair_name(*m.members)} merged at {m.percent:.0f}%" in out
    first = result.refusals[0]
    assert f"{pair_name(*first.members)} refused at {first.percent:.0f}%" in out
    assert f"({first.conflicts} conflicting cells)" in out
    shown = min(len(result.refusals), SHOWN_REFUSALS)
    assert out.count(" refused at ") == shown


def test_text_lists_an_undone_merge_as_undone_and_no_success_when_split():
    sim = Simulation(SimConfig(map="map1", robots=2, seed=3, merge_guard=True, ap=100))
    force_wrong_merge(sim)
    result = sim.run()
    undone_step = dict(result.undone)[0]
    text = summary(result)
    assert f"(WRONG, undone at step {undone_step})" in text
    assert f"undone: {result.undone_merges}" in text
    if result.all_merged_step is None:
        groups = " + ".join(group_name(g) for g in result.final_groups)
        assert f"no success: the robots ended in {len(result.final_groups)} maps ({groups})" in text
    else:  # merged again, correctly, after the undo
        assert result.all_merged_step > undone_step
        assert f"at step {result.all_merged_step}" in text


def test_one_map_made_by_a_wrong_merge_is_no_success():
    """The thesis calls "every robot in one map" a success; through a wrong merge that
    stayed (no guard to undo it) the text says no success, and why."""
    sim = Simulation(SimConfig(map="map1", robots=2, seed=3))
    force_wrong_merge(sim)
    result = sim.run()
    assert result.all_merged_step == 0 and result.wrong_merges == 1
    assert summary(result).splitlines()[2] == (
        "no success: every robot merged into one map at step 0, but through 1 WRONG merge; "
        f"final map accuracy {result.map_accuracy:.3f}"
    )
