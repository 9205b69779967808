"""One sweep per folder (a live holder refuses, a dead one's lock is taken over); a killed
parent takes its workers along; SIGTERM stops a sweep or a run cleanly."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from cslam_game.experiments.lock import LOCK_NAME, FolderLock
from cslam_game.experiments.store import ResultStore, key_of, read_rows
from tests.helpers import run_cli, sweep_in_background

REPO = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(REPO)}


def sweep(out, *extra):
    return ["experiment", "sweep", "--maps", "map1", "--robots", "2", "3", "--runs", "3",
            "--out", out, "--no-plots", "--quiet", "--executor", "serial", *extra]  # fmt: skip


def test_a_folder_held_by_a_live_sweep_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\n"
         "from cslam_game.experiments.lock import FolderLock\n"
         "FolderLock(sys.argv[1], 'cslam experiment sweep (the other)').acquire()\n"
         "print('held', flush=True); time.sleep(60)", str(out)],
        env=ENV, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "held"
        code, _, err = run_cli(capsys, *sweep(out))
        assert code == 2 and err.count("\n") == 1
        assert f"is in use by another sweep (pid {holder.pid} on " in err
        assert not (out / "results.csv").exists()  # refused before touching anything
    finally:
        holder.kill()  # kill -9: its lock file stays, naming a dead process
        holder.wait(10)
    assert json.loads((out / LOCK_NAME).read_text())["pid"] == holder.pid
    code, _, err = run_cli(capsys, *sweep(out))
    assert code == 0 and f"took over the lock of a sweep that ended (pid {holder.pid}" in err
    assert len(read_rows(out / "results.csv")) == 6
    assert not (out / LOCK_NAME).exists()  # released at the end


def test_a_lock_file_naming_a_dead_process_is_taken_over(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / LOCK_NAME).write_text(json.dumps({"pid": dead.pid, "host": "elsewhere"}))
    code, _, err = run_cli(capsys, *sweep(out))
    assert code == 0 and f"took over the lock of a sweep that ended (pid {dead.pid}" in err


def test_the_lock_is_exclusive_within_one_process_too(tmp_path):
    first = FolderLock(tmp_path, "a").acquire()
    try:
        second = FolderLock(tmp_path, "b")
        try:
            second.acquire()
        except Exception as err:  # noqa: BLE001 - the type is asserted below
            assert type(err).__name__ == "CslamError" and f"pid {os.getpid()}" in str(err)
        else:
            raise AssertionError("two holders of one folder")
    finally:
        first.release()
    FolderLock(tmp_path, "c").acquire().release()  # free again


def children_of(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(p) for p in path.read_text().split()] if path.exists() else []


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return False
    return state != "Z"  # a zombie is dead, only not reaped


def start_sweep(out: Path, runs: int = 10):
    argv = ["experiment", "sweep", "--maps", "maze61", "--robots", "3", "--runs", str(runs),
            "--out", str(out), "--no-plots", "--quiet", "--jobs", "2"]  # fmt: skip
    return sweep_in_background(argv), argv


def test_kill_9_of_the_parent_takes_the_workers_and_resume_is_exact(tmp_path, capsys):
    out = tmp_path / "out"
    proc, argv = start_sweep(out)
    workers = children_of(proc.pid)
    assert len(workers) == 2
    os.kill(proc.pid, signal.SIGKILL)  # the parent alone, not its process group
    proc.wait(10)
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(alive(w) for w in workers):
        time.sleep(0.02)
    assert not any(alive(w) for w in workers), "workers outlived their parent"
    written = (out / "results.csv").read_bytes()
    code, _, err = run_cli(capsys, *argv, "--resume")  # its own --jobs 2: a pool again
    assert code == 0 and "took over the lock" in err
    rows = read_rows(out / "results.csv")
    assert sorted(int(r["seed"]) for r in rows) == list(range(10))
    assert len({key_of(r) for r in rows}) == 10
    assert (out / "results.csv").read_bytes().startswith(written[: written.rfind(b"\n") + 1])


def test_sigterm_stops_a_sweep_cleanly_and_resume_finishes_it(tmp_path, capsys):
    out = tmp_path / "out"
    proc, argv = start_sweep(out)
    workers = children_of(proc.pid)
    os.killpg(proc.pid, signal.SIGTERM)  # as a shell or a service manager sends it: to all
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 128 + signal.SIGTERM
    assert "Traceback" not in err.decode() and "BrokenPipeError" not in err.decode()
    assert "interrupted: finished runs are in" in err.decode()
    assert not any(alive(w) for w in workers)
    assert not (out / LOCK_NAME).exists()
    store = ResultStore(out / "results.csv").open(resume=True)  # what --resume reads
    store.close()
    assert store.notes == [] and 2 <= len(store.rows) < 12  # whole rows only, none repeated
    assert len({int(r["seed"]) for r in store.rows}) == len(store.rows)


def test_sigterm_to_the_parent_alone_is_clean_too(tmp_path):
    out = tmp_path / "out"
    proc, _ = start_sweep(out)
    workers = children_of(proc.pid)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 128 + signal.SIGTERM and "Traceback" not in err.decode()
    time.sleep(0.2)
    assert not any(alive(w) for w in workers)


def test_sigterm_to_a_run_prints_the_partial_result(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "cslam_game.cli", "run", "--map", "maze121", "--robots", "50",
         "--strategy", "coordinated", "--json"],  # far longer than the 2.5 s waited
        env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    time.sleep(2.5)  # imports and some steps; the whole run takes far longer
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 128 + signal.SIGTERM
    assert "Traceback" not in err and err.count("\n") == 1
    result = json.loads(out)
    assert not result["explored"] and 0 < result["steps"]
    assert f"interrupted at step {result['steps']}" in err


def _slow_first(cell, world, seed):
    if seed == 0:
        time.sleep(1.5)
    return {"seed": str(seed)}


def test_each_row_comes_back_as_its_run_ends_not_with_a_chunk(monkeypatch):
    """Run 0 is slow; the other 63 must not wait behind it in a chunk (a kill would
    lose them all)."""
    from cslam_game.experiments import executors
    from cslam_game.experiments.grid import build_grid

    monkeypatch.setattr(executors, "run_one", _slow_first)  # the forked workers inherit it
    grid = build_grid(["map1"], {}, 64)
    with executors.ProcessExecutor(grid.cells(), {"map1": None}, jobs=2) as pool:
        order = [row["seed"] for row in pool.run(grid.tasks())]
    assert sorted(order, key=int) == [str(s) for s in range(64)]
    assert order[-1] == "0"  # the 63 fast runs all came back while run 0 was running


def test_a_forked_child_does_not_keep_its_parents_lock(tmp_path, capsys):
    """A worker that outlives a killed sweep (no death signal) must not hold the folder."""
    script = (
        "import os, sys, time\n"
        "from cslam_game.experiments.lock import FolderLock\n"
        "FolderLock(sys.argv[1]).acquire()\n"
        "child = os.fork()\n"
        "if child == 0:\n"
        "    open(sys.argv[2], 'w').close(); time.sleep(30); os._exit(0)\n"
        "print(child, flush=True); time.sleep(30)\n"
    )
    ready = tmp_path / "child-ready"
    holder = subprocess.Popen([sys.executable, "-c", script, str(tmp_path), str(ready)],
                              env=ENV, stdout=subprocess.PIPE, text=True)  # fmt: skip
    child = int(holder.stdout.readline())
    deadline = time.monotonic() + 20
    while not ready.exists() and time.monotonic() < deadline:  # its fork hooks have run
        time.sleep(0.01)
    try:
        holder.kill()
        holder.wait(10)
        assert alive(child)
        lock = FolderLock(tmp_path).acquire()  # the child lives, the folder is free
        assert any("took over" in note for note in lock.notes)
        lock.release()
    finally:
        os.kill(child, signal.SIGKILL)


def _exit_code_of(child) -> int:
    """Run ``child()`` in a forked process; its exit code (``child`` writes nothing)."""
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        try:
            child()
        except SystemExit as done:
            os._exit(int(done.code or 0))
        except BaseException:  # never go on running pytest in the child
            os._exit(98)
        os._exit(99)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status)


def test_sigterm_in_a_worker_mid_run_exits_at_once(tmp_path):
    """Inside a run a worker exits without unwinding: an exception raised there may land
    inside a compiled kernel, where numba turns it into a SystemError the pool took for
    a failed run (and the worker went back for a task while the parent waited)."""
    from cslam_game.experiments import executors

    unwound = tmp_path / "unwound"

    def mid_run():
        executors._IN_RUN = True
        try:
            executors._leave(signal.SIGTERM, None)
        finally:
            unwound.write_text("the run's code went on")

    assert _exit_code_of(mid_run) == 143 and not unwound.exists()

    def waiting_for_a_task():  # unwinding: the pool's queue lock is released
        executors._IN_RUN = False
        try:
            executors._leave(signal.SIGTERM, None)
        finally:
            unwound.write_text("unwound")

    assert _exit_code_of(waiting_for_a_task) == 143 and unwound.read_text() == "unwound"


def kernel_interrupted():
    """What numba raises when Ctrl-C's handler runs inside a compiled call."""
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as err:
        raise SystemError("CPUDispatcher(...) returned a result with an exception set") from err


def test_ctrl_c_inside_a_compiled_kernel_is_an_interrupt_not_a_traceback(capsys, monkeypatch):
    from cslam_game.cli import run as run_command

    monkeypatch.setattr(run_command, "run_steps", lambda *a: kernel_interrupted())
    code, out, err = run_cli(capsys, "run", "--map", "map1")
    assert code == 130 and err == "interrupted\n"

    def plain_fault(*a):
        raise SystemError("a real fault")

    monkeypatch.setattr(run_command, "run_steps", plain_fault)
    try:
        run_cli(capsys, "run", "--map", "map1")
    except SystemError as err:  # not mistaken for an interrupt
        assert str(err) == "a real fault"
    else:
        raise AssertionError("a SystemError without an interrupt was swallowed")


def test_a_sweep_interrupted_inside_a_compiled_kernel_says_so(tmp_path, capsys, monkeypatch):
    """``--jobs 1`` runs in the sweep's own process: Ctrl-C's handler raised inside a
    kernel came out as a SystemError traceback with exit 1."""
    from cslam_game.cli import experiment as experiment_command

    def interrupted(exp, **hooks):
        os.kill(os.getpid(), signal.SIGINT)  # the sweep's handler: raises at once
        time.sleep(5)

    def run_then_kernel(exp, **hooks):
        try:
            interrupted(exp)
        except KeyboardInterrupt as err:
            raise SystemError("returned a result with an exception set") from err

    monkeypatch.setattr(experiment_command, "run_experiment", run_then_kernel)
    code, _, err = run_cli(
        capsys, "experiment", "sweep", "--maps", "map1", "--runs", "1", "--out", tmp_path / "o"
    )
    assert code == 130 and "interrupted: finished runs are in" in err and "Traceback" not in err


def test_a_worker_is_inside_a_run_exactly_while_it_runs_one(monkeypatch):
    from cslam_game.experiments import executors

    seen = []
    monkeypatch.setattr(executors, "run_one", lambda *a: seen.append(executors._IN_RUN) or {})

    class Cell:
        map = "m"

    monkeypatch.setattr(executors, "_CELLS", [Cell()])
    monkeypatch.setattr(executors, "_WORLDS", {"m": None})
    assert executors._pool_task((0, 0)) == {}
    assert seen == [True] and executors._IN_RUN is False


def test_sigterm_outside_a_commands_own_handling_is_one_line(capsys, monkeypatch):
    """A SIGTERM after a command's work (its handlers restored: e.g. while it prints its
    result) had ended the process with -15 and no word."""
    from cslam_game.cli import run as run_command

    def prints_then_terminated(args):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)

    monkeypatch.setattr(run_command, "main", prints_then_terminated)
    before = signal.getsignal(signal.SIGTERM)
    code, _, err = run_cli(capsys, "run", "--map", "map1")
    assert code == 143 and err == "cslam run: stopped (SIGTERM)\n"
    assert signal.getsignal(signal.SIGTERM) is before  # restored


def _stubborn_task(task):
    """A run that ignores SIGTERM (as a worker the pool started too late to be told)."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    time.sleep(60)
    return {}


def test_a_stopped_pool_ends_even_when_a_worker_will_not(monkeypatch):
    """The pool's own terminate waits for every worker; one that never ends would hang
    the sweep (and hold its folder's lock) forever: it is killed after TERMINATE_S."""
    from cslam_game.experiments import executors

    monkeypatch.setattr(executors, "_pool_task", _stubborn_task)
    monkeypatch.setattr(executors, "TERMINATE_S", 1.0)
    t0 = time.monotonic()
    try:
        with executors.ProcessExecutor([], {}, 2) as pool:
            pool.pool.imap_unordered(executors._pool_task, [(0, 0), (0, 1)], chunksize=1)
            time.sleep(1.0)  # both workers are in their task
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        pass
    assert time.monotonic() - t0 < 15
    assert executors.mp.active_children() == []


def _report_interrupt(queue) -> None:
    """Is SIGINT ignored in this process?"""
    queue.put(signal.getsignal(signal.SIGINT) == signal.SIG_IGN)


def test_a_forked_child_leaves_ctrl_c_to_its_parent():
    """A worker the pool starts in place of one that ended can be hit by a Ctrl-C to the
    group before its initializer ignores it: with the parent's handler it printed a
    traceback while starting. From the fork on, a child ignores Ctrl-C."""
    import multiprocessing as mp

    import cslam_game.experiments.executors  # noqa: F401 (registers the fork hook)

    before = signal.signal(signal.SIGINT, signal.default_int_handler)  # (CI may ignore it)
    try:
        ctx = mp.get_context("fork")
        queue = ctx.Queue()
        child = ctx.Process(target=_report_interrupt, args=(queue,))
        child.start()
        ignored = queue.get(timeout=30)
        child.join(30)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the parent's
    finally:
        signal.signal(signal.SIGINT, before)
    assert ignored is True


def _exit_of_a_forked_child_sent_sigterm() -> int:
    """Fork; the child sends itself SIGTERM (and never returns into pytest); its status."""
    pid = os.fork()
    if pid == 0:
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)
        finally:
            os._exit(1)
    _, status = os.waitpid(pid, 0)
    return os.WEXITSTATUS(status) if os.WIFEXITED(status) else -1


def test_a_child_forked_under_a_commands_sigterm_handler_exits_quietly_on_sigterm():
    """Python's own fork hooks run in a new pool worker before any hook of ours can
    reset its handlers; a SIGTERM there ran the command's handler (``cslam``'s, or a
    sweep's ``Stop``), whose exception printed a traceback ("Process ForkPoolWorker-3:
    Traceback ... _bootstrap"). In a child forked since the handler was set, either
    exits at once with 143 instead."""
    from cslam_game import entry
    from cslam_game.cli.interrupt import Stop

    before = entry.on_sigterm()
    try:
        assert _exit_of_a_forked_child_sent_sigterm() == 128 + signal.SIGTERM
    finally:
        signal.signal(signal.SIGTERM, before)
    with Stop(at_once=True):
        assert _exit_of_a_forked_child_sent_sigterm() == 128 + signal.SIGTERM
