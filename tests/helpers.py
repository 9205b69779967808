"""Small independent helpers for the tests: truth computed with plain loops."""

from __future__ import annotations

from contextlib import contextmanager

from cslam_game.core import kernels
from cslam_game.core.local_map import UNKNOWN, WALL, YELLOW
from cslam_game.core.mapfile import parse_map

N, E, S, W = 1, 2, 4, 8
THESIS = {  # SPEC "Landmark values", written out by hand
    E | W | S: 1, N | W | S: 2, N | E | W: 3, N | E | S: 4,
    N | E: 5, E | S: 6, S | W: 7, W | N: 8, N | E | S | W: 9,
}  # fmt: skip


def world(text: str, name: str = "test"):
    return parse_map("\n".join(line.strip() for line in text.strip().splitlines()), name)


def free_at(w, r, c) -> bool:
    h, wd = w.free.shape
    return 0 <= r < h and 0 <= c < wd and bool(w.free[r, c])


def mask_at(w, r, c) -> int:
    return (
        N * free_at(w, r - 1, c)
        + E * free_at(w, r, c + 1)
        + S * free_at(w, r + 1, c)
        + W * free_at(w, r, c - 1)
    )


def landmark_at(w, r, c, table="thesis") -> int:
    m = mask_at(w, r, c)
    return m if table == "mask16" else THESIS.get(m, 0)


def truth_code(w, r, c, table="thesis") -> int:
    """What a perfect map says about true cell (r, c) once visited."""
    return landmark_at(w, r, c, table) if free_at(w, r, c) else WALL


def assert_map_matches_truth(local, anchor, w, table="thesis", complete=False):
    """Every known cell agrees with the truth; with complete, every free cell is visited."""
    h, wd = local.grid.shape
    for i in range(h):
        for j in range(wd):
            code = int(local.grid[i, j])
            r, c = i - local.origin[0] + anchor[0], j - local.origin[1] + anchor[1]
            if code == UNKNOWN:
                continue
            if code == YELLOW:
                assert free_at(w, r, c), (r, c)
                assert not complete
            else:
                assert code == truth_code(w, r, c, table), (r, c, code)
    if complete:
        for r, c in w.free_list():
            assert local.get(r - anchor[0], c - anchor[1]) == truth_code(w, r, c, table)


def force_wrong_merge(sim) -> None:
    """Merge a two-robot simulation's groups at a wrong offset that does not conflict yet.

    The 3x3 start maps overlap a little there, so only later sensing can show it wrong.
    """
    import numpy as np

    from cslam_game.core.merging import merge

    ga, gb = sim.groups
    true = tuple(np.subtract(sim.robots[1].start, sim.robots[0].start).tolist())
    wrong = next(
        (r, c)
        for r in range(-2, 3)
        for c in range(-2, 3)
        if (r, c) not in ((0, 0), true) and merge(ga.map, gb.map, (r, c)) is not None
    )
    assert sim.merge_groups(ga, gb, wrong, agree=0)


def turned_value(value: int, k: int, table: str = "thesis") -> int:
    """A landmark value after the map turns clockwise k times, from the hand-written table."""
    for mask in range(16):
        if (mask if table == "mask16" else THESIS.get(mask, 0)) == value:
            turned = 0
            for bit in range(4):  # N -> E -> S -> W -> N
                if mask & (1 << bit):
                    turned |= 1 << ((bit + k) % 4)
            return turned if table == "mask16" else THESIS.get(turned, 0)
    raise ValueError(value)


def run_cli(capsys, *argv):
    """``cslam ARGV`` in-process: (exit code, stdout, stderr); argparse's exits included."""
    from cslam_game.cli import main

    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def edit_and_match(matcher, rng, ws: int, need: int, rounds: int, shape, full=True, windows=None):
    """Grow and edit two maps at random (scores can fall: an overwritten landmark) and,
    after each round, check ``matcher`` against the plain loops of ``tests/reference``
    and, with ``full``, against the full matcher ``best_match``. ``windows``: how a
    map's candidate windows are made (``candidate_windows`` by default)."""
    import numpy as np

    from cslam_game.core.local_map import LocalMap
    from cslam_game.core.matching import best_match, candidate_windows
    from tests.reference import reference_best_match

    codes = [UNKNOWN, YELLOW, WALL, 0, 1, 2]
    maps = [LocalMap(rng.choice(codes, size=shape).astype(np.int8), (1, 1))]
    maps.append(LocalMap(maps[0].grid.copy(), (0, 2)))
    for _ in range(rounds):
        for local in maps:
            for _ in range(int(rng.integers(1, 4))):
                r, c = (int(v) for v in rng.integers(-3, 8, 2))
                local.set(r, c, int(rng.choice(codes[1:])))
        a, b = maps
        make = windows or (lambda m: candidate_windows(m.grid, ws, need))
        got = matcher.match(a, b, *(make(m) for m in maps))
        ref = reference_best_match(a.grid.tolist(), b.grid.tolist(), ws)
        expected = ref if ref is not None and ref[0] >= need else None
        assert (None if got is None else (got.agree, got.a_window, got.b_window)) == expected
        if full:
            assert got == best_match(a.grid, b.grid, ws, need)
    return got, maps


@contextmanager
def kernel(name: str, on: bool):
    """Within the block, compiled kernel ``name`` is loaded (``on``; numba must be there)
    or unavailable: the engine's numpy or plain-Python path runs instead."""
    missing = object()
    saved = kernels._compiled.pop(name, missing)
    try:
        if on:
            assert kernels.compiled(name) is not None, "numba is not installed"
        else:
            kernels._compiled[name] = None
        yield
    finally:
        kernels._compiled.pop(name, None)
        if saved is not missing:
            kernels._compiled[name] = saved


def sweep_in_background(argv: list[str], rows: int = 2, timeout: float = 60):
    """``cslam ARGV`` (a sweep) in its own process group, once ``rows`` rows of its
    ``--out``'s results.csv are written (the caller signals it, then reads stderr)."""
    import os
    import subprocess
    import sys
    import time
    from pathlib import Path

    repo = Path(__file__).resolve().parents[1]
    results = Path(argv[argv.index("--out") + 1]) / "results.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cslam_game.cli", *argv],
        env={**os.environ, "PYTHONPATH": str(repo)}, stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE, start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if results.exists() and results.read_bytes().count(b"\n") >= rows + 1:  # + header
            break
        time.sleep(0.02)
    assert proc.poll() is None, proc.stderr.read()
    return proc


class FullDisk:
    """An ``os.write`` whose disk fills after ``room`` bytes: writes what fits, then
    ENOSPC. ``only``: a part of the file's name; other files write normally."""

    def __init__(self, room: int, only: str | None = None):
        self.room, self.only = room, only

    def __call__(self, fd: int, data: bytes) -> int:
        import errno
        import os

        if self.only is not None and self.only not in os.readlink(f"/proc/self/fd/{fd}"):
            return os.write(fd, data)
        if self.room <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        part = data[: self.room]
        self.room -= len(part)
        return os.write(fd, part)
