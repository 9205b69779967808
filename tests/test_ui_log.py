"""The log: a divider between runs, the wheel scrolls it, the past shows the lines of its time."""

from __future__ import annotations

from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.core.result import MergeRecord, RefusalRecord
from cslam_game.ui import gamelog, palette
from cslam_game.ui.gamelog import DIVIDER, GameLog, merge_line, refusal_line, undone_line
from cslam_game.ui.names import ranges


def test_a_restart_after_steps_leaves_one_divider_and_placing_robots_none():
    app = scenes.headless_app(SimConfig(map="map1", robots=3))
    try:
        app.restart()  # still at step 0 (placing robots): no divider
        assert DIVIDER not in [line for line, _ in app.log]
        for _ in range(5):
            app.runner.request(1)
            app.update(0.1)
        app.restart()
        app.restart()
        lines = [line for line, _ in app.log]
        assert lines.count(DIVIDER) == 1
        assert lines.index(DIVIDER) == len(lines) - 2 and lines[-1].startswith("start:")
    finally:
        app.close()


def test_scrolling_shows_older_lines_and_stays_in_the_log():
    log = GameLog()
    for k in range(30):
        log.add(f"line {k}", step=k)
    assert [t for t, _ in log.visible(29, 5)] == [f"line {k}" for k in range(25, 30)]
    log.scroll_by(3)
    assert [t for t, _ in log.visible(29, 5)] == [f"line {k}" for k in range(22, 27)]
    log.scroll_by(1000)
    assert [t for t, _ in log.visible(29, 5)] == [f"line {k}" for k in range(0, 5)]
    log.scroll_by(-1000)
    assert log.scroll == 0
    assert [t for t, _ in log.visible(10, 3)] == ["line 8", "line 9", "line 10"]  # the past


def test_the_wheel_over_the_log_scrolls_it():
    app = scenes.headless_app(SimConfig(map="map1", robots=3), (1280, 800))
    try:
        for k in range(40):
            app.add_log(f"note {k}")
        app.draw()
        app.wheel(app.log_rect.center, 2)
        assert app.log.scroll == 2
        app.wheel(app.log_rect.center, -5)
        assert app.log.scroll == 0
    finally:
        app.close()


def test_log_lines_name_large_groups_by_runs_of_robot_numbers():
    """A merge of robot 2 into eleven others and its refusals: "1, 3-12 + 2", not eleven
    numbers (the log's column is narrow)."""
    many = tuple(n for n in range(1, 13) if n != 2)
    merge = MergeRecord(
        step=153, robots=(1, 2), percent=92.0, offset=(0, 0), correct=True, members=(many, (2,))
    )
    assert merge_line(merge, 11)[0] == "#11 step 153: 1, 3-12 + 2 at 92%, correct"
    assert undone_line(merge, 160)[0] == "step 160: merge of 1, 3-12 + 2 (step 153) undone"
    refusal = RefusalRecord(
        step=145, robots=(1, 2), members=(many, (2,)), percent=100.0, offset=(1, 1),
        rotation=None, conflicts=88, cells=(), window_a=(0, 0), window_b=(0, 0),
    )  # fmt: skip
    assert (
        refusal_line(refusal)[0] == "step 145: 1, 3-12 + 2 at 100 %: refused, 88 conflicting cells"
    )
    assert [ranges(x) for x in ([4], [1, 2], [1, 2, 3], [5, 1, 2, 9])] == [
        "4",
        "1, 2",
        "1-3",
        "1, 2, 5, 9",
    ]


def test_a_step_lists_its_first_refusals_and_counts_the_rest_in_one_line():
    log = GameLog()
    cap = gamelog.REFUSALS_PER_STEP
    log.add("step 4: a merge", step=4)
    for k in range(cap + 30):
        log.add_refusal(f"step 5: refusal {k}", palette.REFUSED, 5)
    log.add_refusal("step 6: refusal 0", palette.REFUSED, 6)
    texts = [t for t, _ in log]
    assert texts == [
        "step 4: a merge",
        *[f"step 5: refusal {k}" for k in range(cap)],
        "step 5: 30 more refusals, not listed",
        "step 6: refusal 0",
    ]
    assert [t for t, _ in log.upto(5)][-1] == "step 5: 30 more refusals, not listed"


def test_a_look_into_the_past_says_when_older_lines_were_let_go():
    log = GameLog()
    for k in range(gamelog.LOG_LINES + 7):
        log.add_refusal(f"line {k}", palette.REFUSED, step=k)
    assert log.dropped == 7 and len(log) == gamelog.LOG_LINES
    older = log.upto(3)  # every line of steps up to 3 is gone: the note, not an empty log
    assert older == [("(7 older lines not kept: refusals go first, merges stay)", palette.TEXT_DIM)]
    assert [t for t, _ in log.upto(10)][1:] == ["line 7", "line 8", "line 9", "line 10"]


def test_merges_and_undos_outlive_any_number_of_refusals():
    """Looking back at a merge's step shows the merge, however many refusals came after
    it (they are let go first, oldest first); the log stays near ``LOG_LINES`` lines."""
    log = GameLog()
    log.add("step 3: 1 + 2 at 80%, correct", step=3)
    for step in range(4, 400):
        for k in range(5):
            log.add_refusal(f"step {step}: refusal {k}", palette.REFUSED, step)
        if step == 50:
            log.add("step 50: merge of 1 + 2 (step 3) undone", palette.MATCH_WRONG, step=50)
    assert len(log) <= gamelog.LOG_LINES + 1
    assert [t for t, _ in log.upto(3)][1:] == ["step 3: 1 + 2 at 80%, correct"]
    assert [t for t, _ in log.upto(60)][1:] == [
        "step 3: 1 + 2 at 80%, correct",
        "step 50: merge of 1 + 2 (step 3) undone",
    ]
    newest = [t for t, _ in log][-4:]  # the newest step's refusals, as they came
    assert newest == [f"step 399: refusal {k}" for k in range(3)] + [
        "step 399: 2 more refusals, not listed"
    ]


def test_the_count_of_unlisted_refusals_survives_older_lines_being_let_go():
    log = GameLog()
    for k in range(gamelog.LOG_LINES - 3):
        log.add(f"line {k}", step=0)
    for k in range(gamelog.REFUSALS_PER_STEP + 5):
        log.add_refusal(f"refusal {k}", palette.REFUSED, 1)
    for k in range(10):
        log.add(f"late {k}", step=1)
        log.add_refusal("one more", palette.REFUSED, 1)
    more = [t for t, _ in log if "more refusal" in t]
    assert more == ["step 1: 15 more refusals, not listed"]
