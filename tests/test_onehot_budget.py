"""All window lists' one-hot rows share one memory budget, and it changes no result."""

from __future__ import annotations

import sys
import threading

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, Simulation
from cslam_game.core import onehot_budget
from cslam_game.core.matching import candidate_windows, onehot
from cslam_game.core.onehot_budget import OneHotBudget


class Owner:
    """Something that can die (what ``matching.Windows`` is to the budget)."""


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 2), st.integers(0, 40)), max_size=60))
def test_the_budget_keeps_the_most_recently_used_arrays_within_its_bytes(calls):
    """Against a naive model: a list of (owner, key, bytes), oldest use first."""
    budget = OneHotBudget(budget=100)
    owners = [Owner() for _ in range(6)]
    model: list[tuple[int, int, int]] = []
    for who, key, size in calls:
        held = budget.get(owners[who], key)
        entry = next((e for e in model if e[:2] == (who, key)), None)
        assert (held is None) == (entry is None)
        if entry is not None:
            assert held.nbytes == entry[2]
            model.remove(entry)
            model.append(entry)
            continue
        budget.put(owners[who], key, np.zeros(size, np.uint8))
        model.append((who, key, size))
        while sum(e[2] for e in model) > 100 and len(model) > 1:
            model.pop(0)
        assert budget.bytes == sum(e[2] for e in model) and len(budget) == len(model)


def test_an_owner_that_dies_takes_its_arrays_with_it():
    budget = OneHotBudget(budget=1000)
    owner, other = Owner(), Owner()
    budget.put(owner, 3, np.zeros(100, np.uint8))
    budget.put(other, 3, np.zeros(50, np.uint8))
    del owner
    assert budget.get(other, 3) is not None  # the next use lets the dead owner's go
    assert budget.bytes == 50 and len(budget) == 1
    reborn = Owner()  # may reuse the dead owner's id: it must not see the old array
    assert budget.get(reborn, 3) is None


def test_windows_rows_are_the_one_hot_encoding_and_stay_within_the_shared_budget():
    rng = np.random.default_rng(0)
    grids = [rng.integers(-1, 6, (30, 30)).astype(np.int8) for _ in range(40)]
    lists = [candidate_windows(grid, 5, 1) for grid in grids]
    for windows in lists:
        rows = windows.onehot(7)
        assert np.array_equal(rows, onehot(windows.cells, 7))
        assert onehot_budget.ONEHOT_ROWS.bytes <= onehot_budget.BUDGET


def test_a_run_is_the_same_when_every_one_hot_row_must_be_rebuilt(monkeypatch):
    """A budget of one byte keeps one list at a time: the guarded low-AP run that
    leans on the cached rows ends exactly as with the default budget."""
    config = SimConfig(map="map3", robots=6, ws=5, ap=40, headings="random", merge_guard=True)
    wide = Simulation(config).run().behaviour()
    monkeypatch.setattr(onehot_budget, "ONEHOT_ROWS", OneHotBudget(budget=1))
    monkeypatch.setattr("cslam_game.core.matching.ONEHOT_ROWS", onehot_budget.ONEHOT_ROWS)
    tight = Simulation(config).run().behaviour()
    assert tight == wide
    assert len(onehot_budget.ONEHOT_ROWS) <= 1


def test_threads_sharing_the_budget_keep_its_bytes_exact():
    """The game steps its run in a worker thread: puts, gets and owners dying from
    several threads at once leave the count equal to what is held, within the budget."""
    budget = OneHotBudget(budget=4000)
    errors: list[BaseException] = []

    def work(seed: int) -> None:
        rng = np.random.default_rng(seed)
        owners = [Owner() for _ in range(8)]
        try:
            for _ in range(3000):
                k = int(rng.integers(8))
                if rng.random() < 0.1:
                    owners[k] = Owner()  # the old owner dies (its arrays go)
                elif budget.get(owners[k], 0) is None:
                    budget.put(owners[k], 0, np.zeros(int(rng.integers(1, 400)), np.uint8))
        except BaseException as error:  # noqa: BLE001 - reported by the main thread
            errors.append(error)

    threads = [threading.Thread(target=work, args=(seed,)) for seed in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors
    held = sum(entry[1].nbytes for entry in budget._held.values())
    assert budget.bytes == held and held <= budget.budget


def test_an_owners_death_runs_no_python_code():
    """A sweep worker's SIGTERM raises SystemExit in whatever Python code runs: inside a
    weak reference's callback it would be printed as "Exception ignored" and lost (the
    worker would not stop). So an owner's death only calls a C function."""
    budget = OneHotBudget()
    owner = Owner()
    budget.put(owner, 0, np.zeros(4, np.uint8))
    calls: list[str] = []

    def profile(frame, event, arg) -> None:
        if event == "call":
            calls.append(frame.f_code.co_filename)

    sys.setprofile(profile)
    try:
        del owner
    finally:
        sys.setprofile(None)
    assert not [name for name in calls if name.endswith("onehot_budget.py")]
    assert len(budget) == 0  # and its array went at the next use
