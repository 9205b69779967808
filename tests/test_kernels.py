"""The compiled kernels equal their plain-Python references (``core/kernels.py``)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_game import SimConfig, simulate
from cslam_game.core import kernels, matching, overlap, planning
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW, LocalMap
from cslam_game.core.matching import pack_bits, sure_cells
from cslam_game.core.merging import AGREES, CONFLICTS
from tests.helpers import kernel

CODES = np.array([UNKNOWN, YELLOW, WALL, 0, 3, 7], np.int8)


def random_map(rng: np.random.Generator) -> tuple[LocalMap, list[tuple[int, int]]]:
    h, w = (int(v) for v in rng.integers(1, 25, 2))
    grid = rng.choice(CODES, size=(h, w), p=[0.15, 0.2, 0.25, 0.2, 0.1, 0.1])
    local = LocalMap(grid, (int(rng.integers(0, h)), int(rng.integers(0, w))))
    positions = [  # inside, on the edge and outside the known extent
        (
            int(rng.integers(-2, h + 2)) - local.origin[0],
            int(rng.integers(-2, w + 2)) - local.origin[1],
        )
        for _ in range(int(rng.integers(0, 6)))
    ]
    return local, positions


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_compiled_search_equals_the_plain_python_search(seed):
    """Distances and first moves to every yellow field, per robot, on random maps."""
    local, positions = random_map(np.random.default_rng(seed))
    expected = planning.search_yellow_py(local, positions)
    old_min, old_kernel = planning.KERNEL_MIN, kernels.compiled("bfs_to_yellow")
    planning.KERNEL_MIN = 0  # the kernel even on small maps
    try:
        assert planning.search_yellow(local, positions) == expected
        # the kernel's own logic, uncompiled (numba or not): the same search
        kernels._compiled["bfs_to_yellow"] = kernels.bfs_to_yellow_py
        assert planning.search_yellow(local, positions) == expected
    finally:
        planning.KERNEL_MIN = old_min
        kernels._compiled["bfs_to_yellow"] = old_kernel


def test_the_search_reports_paths_a_hand_made_map_has():
    """A corridor: yellow at both ends, the robot two cells from the west end."""
    grid = np.array([[YELLOW, 0, 0, 0, 0, YELLOW]], np.int8)
    local = LocalMap(grid, (0, 2))  # the robot at frame (0, 0) = array column 2
    for kernel_min in (0, 10**9):
        planning.KERNEL_MIN, old = kernel_min, planning.KERNEL_MIN
        try:
            (found,) = planning.search_yellow(local, [(0, 0)])
        finally:
            planning.KERNEL_MIN = old
        assert found == {(0, -2): (2, 3), (0, 3): (3, 1)}  # west = move 3, east = move 1


def test_runs_without_numba_fall_back_to_plain_python():
    """``CSLAM_NO_NUMBA=1`` (or numba missing): numpy's matcher and the pure-Python
    search, same run as with every kernel loaded from the start (guarded, coordinated)."""
    code = (
        "from cslam_game.core import kernels, planning; from cslam_game import SimConfig, simulate;"
        "planning.KERNEL_MIN = 0; kernels.RUN_MIN = 0;"
        "r = simulate(SimConfig(map='map2', robots=6, strategy='coordinated', seed=3,"
        " merge_guard=True, ap=60));"
        "print(*(kernels.loaded(k) for k in ('bfs_to_yellow', 'pairs_reaching', 'packed',"
        " 'clean_overlap', 'clean_overlaps')), r.steps, [(m.step, m.offset) for m in r.merges],"
        " [(x.step, x.offset, x.reason, x.conflicts) for x in r.refusals])"
    )
    env = dict(os.environ, CSLAM_NO_NUMBA="1")
    plain = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    env.pop("CSLAM_NO_NUMBA")
    usual = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert plain.stdout.split()[:5] == ["False"] * 5, plain.stderr
    assert usual.stdout.split()[:5] == ["True"] * 5, usual.stderr
    assert plain.stdout.split()[5:] == usual.stdout.split()[5:]
    assert len(usual.stdout.split()) > 6, usual.stderr  # the run merged


def random_windows(rng: np.random.Generator, n: int, ws: int, top: int) -> np.ndarray:
    """``n`` windows of WS x WS codes (landmark values up to ``top``), some cells shared
    with a common pattern (so some pairs agree on nearly all cells), the rest random."""
    codes = np.array([UNKNOWN, YELLOW, WALL, 0, 1, 2, 5, 9, top], np.int8)
    p = rng.dirichlet(np.ones(len(codes)))
    cells = rng.choice(codes, size=(n, ws * ws), p=p)
    pattern = rng.choice(codes, size=ws * ws, p=p)
    shared = rng.random((n, ws * ws)) < rng.random()
    return np.where(shared, pattern, cells).astype(np.int8)


def block_pairs(xs: np.ndarray, ys: np.ndarray, need: int):
    """``matching._block_pairs`` (the numpy path) on two lists of window codes."""
    channels = int(max(xs.max(initial=0), ys.max(initial=0))) + 2
    ws = int(round(xs.shape[1] ** 0.5))
    y = matching.Windows(np.arange(len(ys)), np.zeros(len(ys), np.intp), ys, ws, need)
    return matching._block_pairs(
        pack_bits(xs), sure_cells(xs), pack_bits(ys), ys, need, channels, (y, None)
    )


@settings(max_examples=150, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from([2, 3, 5, 8, 9, 12]),
    st.floats(0, 1),
    st.sampled_from([15, 16, 127]),
)
def test_the_compiled_pair_scorer_equals_numpy_and_its_plain_python_twin(seed, ws, ap, top):
    """Every window pair reaching ``need`` with its agreement, row-major: windows of one
    word and values below 16 (the unrolled loop), of two and three words (WS 9, 12) or
    with larger values (more value bits); with ``rising``, the first best last."""
    rng = np.random.default_rng(seed)
    xs = random_windows(rng, int(rng.integers(0, 120)), ws, top)
    ys = random_windows(rng, int(rng.integers(1, 120)), ws, top)
    need = max(1, round(ap * ws * ws))
    with kernel("pairs_reaching", False):
        expected = block_pairs(xs, ys, need)
    vbits = 4 if top < 16 else 7
    compiled, packed = kernels.compiled("pairs_reaching"), kernels.compiled("packed")
    xp, yp = packed(xs, vbits), packed(ys, vbits)
    twin = [kernels.pairs_reaching_py] if len(xs) * len(ys) <= 3000 else []  # slow
    if len(xs) * len(ys) <= 3000:
        assert np.array_equal(kernels.packed_py(xs, vbits), xp)
    with np.errstate(over="ignore"):  # the popcount's multiply wraps (on purpose)
        for scorer in [compiled, *twin]:
            got = scorer(xp, yp, vbits, need)
            assert all(np.array_equal(g, e) for g, e in zip(got, expected))
            assert all(g.dtype == e.dtype for g, e in zip(got, expected))
            rising = scorer(xp, yp, vbits, need, True)
            first = int(expected[2].argmax()) if len(expected[2]) else -1
            last = [g[-1] for g in rising] if len(rising[2]) else None
            assert last == (None if first < 0 else [e[first] for e in expected])
    with kernel("pairs_reaching", True):  # the engine's path with it: the same pairs
        got = block_pairs(xs, ys, need)
    assert all(np.array_equal(g, e) for g, e in zip(got, expected))


def test_the_compiled_pair_scorer_counts_walls_and_equal_landmarks_only():
    """Hand-made windows: walls on walls and equal values agree; unknown, yellow, a wall
    on a landmark and two different values do not (values 3 and 19 share their low
    four bits: told apart by the fifth)."""
    x = np.array([[WALL, 3, 3, UNKNOWN, YELLOW, WALL, 0, 19, 19]], np.int8)
    y = np.array([[WALL, 3, 19, UNKNOWN, YELLOW, 0, 0, 19, 3]], np.int8)
    packed = kernels.compiled("packed")
    i, j, agree = kernels.compiled("pairs_reaching")(packed(x, 7), packed(y, 7), 7, 1)
    assert (i.tolist(), j.tolist(), agree.tolist()) == ([0], [0], [4])  # wall, 3, 0, 19


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_compiled_overlap_count_equals_the_pair_tables(seed):
    """Agreeing cells, or -1 on a conflict, of two random maps at a random offset:
    the compiled loop, its plain-Python twin and numpy's table look-ups."""
    rng = np.random.default_rng(seed)
    a, _ = random_map(rng)
    b, _ = random_map(rng)
    if rng.random() < 0.5:  # B a copy of part of A: overlaps that agree
        b = LocalMap(a.grid[: b.grid.shape[0], : b.grid.shape[1]].copy(), b.origin)
    offset = tuple(int(v) for v in rng.integers(-25, 25, 2))
    if rng.random() < 0.3:
        offset = (a.origin[0] - b.origin[0], a.origin[1] - b.origin[1])  # cell on cell
    with kernel("clean_overlap", False):
        expected = overlap.clean_agreement(a, b, offset)
        conflicts = overlap.overlap_conflicts(a, b, offset)
    assert conflicts == (expected < 0)
    sub_a, sub_b, _ = overlap.overlap_slices(a, b, offset)
    args = (sub_a.view(np.uint8), sub_b.view(np.uint8), CONFLICTS, AGREES)
    assert kernels.clean_overlap_py(*args) == expected
    with kernel("clean_overlap", True):
        assert overlap.clean_agreement(a, b, offset) == expected
        assert overlap.overlap_conflicts(a, b, offset) == conflicts


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_batched_overlap_count_equals_one_count_per_offset(seed):
    """The guard's candidates of one pair in one call: the compiled loop, its twin and
    ``clean_agreements`` without the kernel give ``clean_agreement`` at every offset."""
    rng = np.random.default_rng(seed)
    a, _ = random_map(rng)
    b, _ = random_map(rng)
    if rng.random() < 0.5:
        b = LocalMap(a.grid[: b.grid.shape[0], : b.grid.shape[1]].copy(), b.origin)
    offsets = rng.integers(-25, 25, (int(rng.integers(0, 12)), 2))
    offsets[: len(offsets) // 3] = (a.origin[0] - b.origin[0], a.origin[1] - b.origin[1])
    with kernel("clean_overlap", False), kernel("clean_overlaps", False):
        expected = [overlap.clean_agreement(a, b, (int(r), int(c))) for r, c in offsets]
        assert overlap.clean_agreements(a, b, offsets) == expected
    corners = [np.array([-m.origin[0], -m.origin[1]], np.int64) for m in (a, b)]
    args = (a.grid.view(np.uint8), b.grid.view(np.uint8), *corners, offsets, CONFLICTS, AGREES)
    assert kernels.clean_overlaps_py(*args).tolist() == expected
    with kernel("clean_overlaps", True):
        assert overlap.clean_agreements(a, b, offsets) == expected


def test_kernels_are_ready_for_every_call_a_run_makes(monkeypatch):
    """Loading a kernel warms every specialisation the engine calls (layouts, read-only
    tables, the rising bar), so no step of a run pays numba's cache read or a compile:
    a guarded coordinated run with random headings adds no signature."""
    names = ("bfs_to_yellow", "packed", "pairs_reaching", "clean_overlap", "clean_overlaps")
    monkeypatch.setattr(kernels, "RUN_MIN", 0)
    monkeypatch.setattr(planning, "KERNEL_MIN", 0)
    for name in names:
        monkeypatch.delitem(kernels._compiled, name, raising=False)
    ready = {name: set(kernels.compiled(name).signatures) for name in names}
    config = dict(map="maze61", robots=8, strategy="coordinated", merge_guard=True, seed=1)
    simulate(SimConfig(**config, max_steps=120))
    simulate(SimConfig(**config, headings="random", max_steps=120))
    assert {name: set(kernels.compiled(name).signatures) for name in names} == ready


#: a child process that loads kernels ``sys.argv[2:]`` and prints, per kernel, whether
#: ``sys.argv[1]`` (the parent's mark of its release) existed once the kernel's build
#: began (under the lock), and how long it waited for it (the first: from the start;
#: the others: since the kernel before was ready)
LOADER = """
import json, pathlib, sys, time
import numba  # (before the ready line: what the parent times is the lock)
from cslam_game.core import kernels
WAIT
mark, began, ready, jit, warm = pathlib.Path(sys.argv[1]), [], [], kernels._jit, kernels._warm
def watched_jit(njit, kernel):
    began.append((mark.exists(), time.monotonic()))
    return jit(njit, kernel)
def watched_warm(name, kernel):
    warm(name, kernel)
    ready.append(time.monotonic())
kernels._jit, kernels._warm = watched_jit, watched_warm
print(kernels.cache_lock_path(), flush=True)
start = time.monotonic()
for name in sys.argv[2:]:
    kernels.compiled(name)
after = [start] + ready[:-1]
print(json.dumps([[seen, at - since] for (seen, at), since in zip(began, after)]))
"""


def load_while_locked(tmp_path, names, hold_s: float, wait_s: float | None = None):
    """A child loads kernels ``names`` while this process holds the kernels' cache lock
    for ``hold_s`` seconds (``wait_s``: the child's ``LOCK_WAIT_S``); per kernel, (was
    the lock released when its build began, seconds it waited). The child's caches are
    its own (a cold compile, not the install's cache written without the real lock)."""
    import fcntl
    import json
    import time

    mark = tmp_path / "released"
    code = LOADER.replace("WAIT", "" if wait_s is None else f"kernels.LOCK_WAIT_S = {wait_s}")
    env = dict(os.environ, TMPDIR=str(tmp_path), NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    env.pop("CSLAM_NO_NUMBA", None)
    lock = tmp_path / os.path.basename(kernels.cache_lock_path())  # (same install, user)
    child = None
    try:
        with open(lock, "a") as held:
            fcntl.flock(held, fcntl.LOCK_EX)
            child = subprocess.Popen(
                [sys.executable, "-c", code, str(mark), *names],
                env=env, stdout=subprocess.PIPE, text=True,
            )  # fmt: skip
            assert child.stdout.readline().strip() == str(lock)  # up, about to load
            end = time.monotonic() + hold_s
            while time.monotonic() < end and child.poll() is None:
                time.sleep(0.05)
            mark.touch()
        out, _ = child.communicate(timeout=300)
    finally:
        if child is not None and child.poll() is None:
            child.kill()
    assert child.returncode == 0
    return [tuple(row) for row in json.loads(out)]


def test_a_process_builds_kernels_only_while_no_other_one_does(tmp_path):
    """numba's cache breaks when processes save it at once (a data file listed under
    another signature; the process that loads it runs the wrong code): a kernel's build
    waits while another process holds the cache lock, and begins once it is released."""
    ((released, _),) = load_while_locked(tmp_path, ["packed"], hold_s=3)
    assert released  # (without the lock the build begins at once: ms, not 3 s)


def test_a_stopped_lock_holder_delays_a_process_once_and_never_blocks_it(tmp_path):
    """A holder stopped with Ctrl-Z would keep the lock for ever: a process waits for it
    ``LOCK_WAIT_S`` at most over all its kernels, then builds them unlocked."""
    first, second = load_while_locked(tmp_path, ["packed", "pairs_reaching"], 60, wait_s=1)
    assert first[0] is False and first[1] >= 0.9  # waited its second, then went on
    assert second[0] is False and second[1] < 0.5  # no second wait


def test_the_cache_lock_gives_way_where_no_lock_can_be_had(monkeypatch, tmp_path):
    """A temporary folder without locks (NFS without lockd: ENOLCK), or none usable at
    all: kernels load unlocked rather than the run failing."""
    import errno
    import fcntl
    import tempfile

    def no_locks(*args):
        raise OSError(errno.ENOLCK, "No locks available")

    def no_folder():
        raise FileNotFoundError("No usable temporary directory found")

    monkeypatch.setattr(kernels, "_lock_deadline", [])
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path))
    monkeypatch.setattr(fcntl, "flock", no_locks)
    ran = []
    with kernels._cache_lock():
        ran.append("no locks")
    monkeypatch.setattr(tempfile, "gettempdir", no_folder)
    with kernels._cache_lock():
        ran.append("no folder")
    assert ran == ["no locks", "no folder"]


def test_every_warming_call_is_valid_input_for_the_plain_twins():
    """``_warm`` runs each kernel once on tiny inputs, compiled without bounds checks: an
    input that runs off its arrays corrupts the process's memory (an unwalled grid for
    the search did: glibc aborted later, far from the cause). The plain-Python twins
    check every index, so the same calls on them must not raise."""
    twins = {
        "bfs_to_yellow": kernels.bfs_to_yellow_py,
        "packed": kernels.packed_py,
        "pairs_reaching": kernels.pairs_reaching_py,
        "clean_overlap": kernels.clean_overlap_py,
        "clean_overlaps": kernels.clean_overlaps_py,
    }
    with np.errstate(over="ignore"):  # (the popcount's multiply wraps, on purpose)
        for name, twin in twins.items():
            kernels._warm(name, twin)


def test_the_engine_calls_the_kernels_within_their_arrays(tmp_path):
    """Compiled without bounds checks, a kernel indexing off its arrays corrupts memory
    silently. Compiled with them (``NUMBA_BOUNDSCHECK``, in a cache of its own: numba's
    cache key ignores the flag), every kernel the engine calls on guarded, coordinated
    runs (rooms, random headings, a limited radio) raises no ``IndexError``."""
    code = (
        "from cslam_game.core import kernels, planning; from cslam_game import SimConfig,"
        " simulate; planning.KERNEL_MIN = 0; kernels.RUN_MIN = 0;"
        "base = dict(robots=6, strategy='coordinated', merge_guard=True, max_steps=150);"
        "runs = [dict(map='maze61', seed=1), dict(map='rooms2', headings='random', seed=2),"
        " dict(map='map3', comm_range=4, comm_loss=0.3, seed=3, ap=60)];"
        "results = [simulate(SimConfig(**base, **run)) for run in runs];"
        "print(all(kernels.loaded(k) for k in ('bfs_to_yellow', 'pairs_reaching', 'packed',"
        " 'clean_overlap', 'clean_overlaps')), sum(len(r.merges) for r in results))"
    )
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path))
    env.pop("CSLAM_NO_NUMBA", None)
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]
    loaded, merges = done.stdout.split()
    assert loaded == "True" and int(merges) > 0
