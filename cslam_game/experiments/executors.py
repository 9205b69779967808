"""Where the runs happen: in this process, a process pool (default) or dask.distributed.

Every executor calls the same ``run_one`` on the same (cell, world, seed), so
the rows are the same whichever runs them and however many jobs there are;
only the timing columns differ. Rows come back in any order.

To keep the per-run overhead low, the cells and the loaded maps go to each
worker once (pool initializer; one broadcast ``scatter`` on dask) and a task is
just ``(cell index, seed)``. The process pool hands out one task at a time, so
each row comes back (and is written) as soon as its run ends; a worker dies
with its parent (Linux: ``PR_SET_PDEATHSIG``), so a killed sweep leaves no
workers computing rows nobody will write.
"""

from __future__ import annotations

import importlib.util
import logging
import math
import multiprocessing as mp
import os
import signal
import sys
import threading
from collections.abc import Iterator, Sequence

from ..core.simulation import simulate
from ..core.world import WorldMap
from ..errors import CslamError
from .grid import Cell
from .store import make_row

EXECUTORS = ("process", "dask", "serial")

Task = tuple[int, int]  #: (cell index, seed)


def run_one(cell: Cell, world: WorldMap, seed: int) -> dict[str, str]:
    """One run through the public API, as its CSV row."""
    return make_row(cell, seed, simulate(cell.config(world, seed)))


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


#: most workers per core: more only add memory (a forked worker holds the maps) and
#: switching, and ``--jobs 500`` would fork 500 processes
JOBS_PER_CORE = 4


def max_jobs() -> int:
    return JOBS_PER_CORE * default_jobs()


def check_jobs(jobs: object) -> int:
    """``--jobs``: a whole number from 1 to ``max_jobs()``."""
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise CslamError(f"--jobs must be at least 1, got {jobs!r}")
    if jobs > max_jobs():
        raise CslamError(
            f"--jobs {jobs}: at most {max_jobs()} ({JOBS_PER_CORE} per core, "
            f"{default_jobs()} cores here)"
        )
    return jobs


def chunk_size(tasks: int, jobs: int) -> int:
    """Enough chunks per worker to balance slow and fast cells, few enough to stay cheap."""
    return max(1, min(16, math.ceil(tasks / (jobs * 4))))


# -- serial --------------------------------------------------------------------


class SerialExecutor:
    """Runs in this process, one run after another (``--jobs 1``, debugging)."""

    name = "serial"

    def __init__(self, cells: Sequence[Cell], worlds: dict[str, WorldMap], jobs: int = 1):
        self.cells, self.worlds = cells, worlds

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass

    def run(self, tasks: Sequence[Task]) -> Iterator[dict[str, str]]:
        for index, seed in tasks:
            cell = self.cells[index]
            yield run_one(cell, self.worlds[cell.map], seed)


# -- process pool ----------------------------------------------------------------

_CELLS: Sequence[Cell] = ()
_WORLDS: dict[str, WorldMap] = {}


def _init_worker(cells: Sequence[Cell], worlds: dict[str, WorldMap], parent: int) -> None:
    global _CELLS, _WORLDS
    _CELLS, _WORLDS = cells, worlds
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, _leave)
    _die_with_parent(parent)


def _leave(signum, frame) -> None:
    """SIGTERM in a worker (the pool's terminate, or a signal to the whole group): exit
    quietly. Outside a run, unwinding, so a lock of the pool's queues the worker holds is
    released (a worker killed outright while waiting for a task keeps the queue's lock,
    and the parent's ``terminate`` then waits for it forever). Within a run at once: it
    holds no such lock, and an exception raised there may land inside a compiled kernel,
    which numba turns into a ``SystemError``: the pool took that for a failed run, and
    the worker went back for the next task while the parent waited for it forever.
    Replaces the parent's handler, inherited by fork, which would print a traceback."""
    if _IN_RUN:
        os._exit(128 + signum)
    raise SystemExit(128 + signum)


#: is this worker inside a run (``_pool_task``)?
_IN_RUN = False


def _quiet_child() -> None:
    """Just after a fork, Ctrl-C is the parent's (as in a worker, whose initializer has
    not run yet): fork copies the parent's handler, and a Ctrl-C to the group reaching a
    worker still starting printed its traceback. (SIGTERM: ``entry.terminate`` exits at
    once in a child, even within Python's own fork hooks, which run before this one.)"""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_quiet_child)


def _die_with_parent(parent: int) -> None:
    """Ask the kernel for SIGKILL when the parent dies (Linux; elsewhere a no-op)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # no libc prctl: the worker outlives a kill -9
        return
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _pool_task(task: Task) -> dict[str, str]:
    global _IN_RUN
    index, seed = task
    cell = _CELLS[index]
    _IN_RUN = True
    try:
        return run_one(cell, _WORLDS[cell.map], seed)
    finally:
        _IN_RUN = False


def _context():
    # fork is the cheapest start on Linux (the pool starts before any thread of
    # ours, e.g. the progress bar); elsewhere spawn, the safe default.
    if sys.platform.startswith("linux"):
        return mp.get_context("fork")
    return mp.get_context("spawn")


#: seconds the pool's own ``terminate`` gets before every worker left is killed: a worker
#: the pool starts in place of one that just ended (the pool keeps its size) can miss
#: the pool's SIGTERM and then wait forever for the task queue's lock, which ``terminate``
#: itself holds, while the pool waits for it (a sweep left hung for half an hour by a
#: SIGTERM to its process group on a loaded machine)
TERMINATE_S = 5.0


class ProcessExecutor:
    """A ``multiprocessing`` pool of ``jobs`` worker processes (the default)."""

    name = "process"

    def __init__(self, cells: Sequence[Cell], worlds: dict[str, WorldMap], jobs: int):
        self.cells, self.worlds, self.jobs = cells, worlds, jobs
        self.pool = None

    def __enter__(self):
        try:
            self.pool = _context().Pool(
                self.jobs,
                initializer=_init_worker,
                initargs=(list(self.cells), self.worlds, os.getpid()),
            )
        except OSError as err:  # BlockingIOError under a process limit, out of memory
            raise CslamError(
                f"cannot start {self.jobs} worker processes ({err.strerror or err}): "
                "try fewer --jobs"
            ) from None
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is None:
            self.pool.close()
            self.pool.join()
            return
        stopping = threading.Thread(target=self._terminate, daemon=True)
        stopping.start()
        stopping.join(TERMINATE_S)
        while stopping.is_alive():  # a worker that will not end: see ``TERMINATE_S``
            for child in mp.active_children():
                child.kill()
            stopping.join(0.5)

    def _terminate(self) -> None:
        try:
            self.pool.terminate()
            self.pool.join()
        except Exception:  # (a worker killed under it: the sweep is stopping anyway)
            logging.getLogger(__name__).debug("pool terminate", exc_info=True)

    def run(self, tasks: Sequence[Task]) -> Iterator[dict[str, str]]:
        if not tasks:
            return
        # one task at a time: a row is written as its run ends, not when a chunk does
        # (a task is two integers; the pipe's cost is small beside a run)
        yield from self.pool.imap_unordered(_pool_task, tasks, chunksize=1)


# -- dask.distributed --------------------------------------------------------------

#: schemes of a scheduler reached at HOST:PORT (dask.distributed's comm backends, less
#: ``inproc``: that one names a scheduler inside the same process, never another one's)
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def check_scheduler(address: str) -> str:
    """``--scheduler``: ``[SCHEME://]HOST:PORT`` as dask.distributed reads it (no scheme:
    tcp), checked before connecting: a typo is one line now, not a traceback from deep in
    dask or a 10 s wait for a port that cannot exist."""
    where = f"--scheduler {address}"
    scheme, sep, loc = address.rpartition("://")
    scheme = scheme if sep else "tcp"
    if scheme == "inproc":
        raise CslamError(f"{where}: inproc:// is a scheduler inside one process; give a tcp:// one")
    if scheme not in SCHEDULER_SCHEMES:
        raise CslamError(
            f"{where}: unknown scheme {scheme!r}; choose from {', '.join(SCHEDULER_SCHEMES)}"
        )
    if scheme == "ucx" and importlib.util.find_spec("distributed_ucxx") is None:
        raise CslamError(f"{where}: ucx:// needs the distributed-ucxx package")
    if loc.startswith("["):  # IPv6: [::1]:8786
        host, bracket, port = loc[1:].partition("]")
        ok = bool(bracket) and port.startswith(":")
    else:
        host, colon, port = loc.rpartition(":")
        ok = bool(colon) and ":" not in host
    port = port.removeprefix(":")
    if not ok or not host or not port:
        ipv6 = " (an IPv6 host in brackets: [::1]:8786)" if loc.count(":") > 1 else ""
        problem = f"no HOST:PORT{ipv6}"
    elif not (port.isascii() and port.isdigit() and 1 <= int(port) <= 65535):
        problem = f"port {port} is not a number from 1 to 65535"
    else:
        return address
    raise CslamError(f"{where}: {problem}; expected SCHEME://HOST:PORT, e.g. tcp://host:8786")


def dask_setup(worker) -> None:
    """dask's preload hook, run in each worker process of our LocalCluster once it has
    started: ignore SIGINT, so Ctrl-C (sent to the whole process group) is handled by the
    sweep's own process, which closes the cluster, instead of printing a KeyboardInterrupt
    traceback from every worker. (A Ctrl-C in the second or so while the workers still
    import can still make them print one: nothing of ours runs in them before this.)"""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _quiet_cancelled_runs() -> None:
    """In a worker: no warning for a run cancelled by closing (``Async instruction ...
    ended with CancelledError``): the sweep was stopped on purpose."""
    logging.getLogger("distributed.worker.state_machine").setLevel(logging.ERROR)


def _tls_configured() -> bool:
    """Whether dask's configuration gives a client TLS certificates (or a loader of them)."""
    import dask
    from distributed.security import Security

    if dask.config.get("distributed.client.security-loader", None):
        return True
    return Security().get_connection_args("client").get("ssl_context") is not None


def _dask_chunk(chunk: Sequence[Task], payload) -> list[dict[str, str]]:
    cells, worlds = payload
    return [run_one(cells[i], worlds[cells[i].map], seed) for i, seed in chunk]


class DaskExecutor:
    """dask.distributed: a scheduler at ``scheduler`` (a cluster), else a LocalCluster.

    The LocalCluster has ``jobs`` single-threaded worker processes
    (``processes=False`` puts them in threads of this process, for tests).
    Workers of a remote cluster need this package importable.
    """

    name = "dask"

    def __init__(
        self,
        cells: Sequence[Cell],
        worlds: dict[str, WorldMap],
        jobs: int,
        scheduler: str | None = None,
        processes: bool = True,
    ):
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise CslamError(
                "--executor dask needs dask.distributed: pip install 'cslam-game[cluster]'"
            ) from None
        self.cells, self.worlds, self.jobs = cells, worlds, jobs
        self.scheduler = None if scheduler is None else check_scheduler(scheduler)
        self.processes = processes
        self.client = self.cluster = None

    def __enter__(self):
        from distributed import Client, LocalCluster

        if self.scheduler:
            self.client = self._connect(Client)
        else:
            self.cluster = LocalCluster(
                n_workers=self.jobs,
                threads_per_worker=1,
                processes=self.processes,
                dashboard_address=None,
                preload=[__name__] if self.processes else [],  # dask_setup: no Ctrl-C
            )
            self.client = Client(self.cluster)
        return self

    def _connect(self, client_class: type):
        """A client of the scheduler at ``self.scheduler``, or one line saying why not."""
        where = f"--scheduler {self.scheduler}"
        try:
            if not self.scheduler.startswith("tls://") or _tls_configured():
                return client_class(self.scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as err:  # refused, no such host, dask's
            raise CslamError(f"{where}: cannot connect ({err})") from None
        raise CslamError(  # dask would raise a TypeError from deep inside
            f"{where}: tls:// needs the client's certificates in dask's configuration "
            "(distributed.comm.tls.ca-file, .client.cert, .client.key)"
        )

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is not None and self.cluster is not None and self.processes:
            try:  # stopped (Ctrl-C): closing cancels the runs, each worker would warn of it
                self.client.run(_quiet_cancelled_runs)
            except Exception:
                pass  # a worker already gone: its warning is all that is lost
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def workers(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def run(self, tasks: Sequence[Task]) -> Iterator[dict[str, str]]:
        from distributed import as_completed

        if not tasks:
            return
        payload = self.client.scatter([(list(self.cells), self.worlds)], broadcast=True)[0]
        size = chunk_size(len(tasks), self.workers())
        chunks = [list(tasks[i : i + size]) for i in range(0, len(tasks), size)]
        futures = self.client.map(_dask_chunk, chunks, payload=payload, pure=False)
        try:
            for future in as_completed(futures):
                yield from future.result()
        finally:
            self.client.cancel(futures)


def make_executor(
    name: str,
    cells: Sequence[Cell],
    worlds: dict[str, WorldMap],
    jobs: int,
    scheduler: str | None = None,
    **options,
):
    """The executor called ``name`` (``process`` with one job runs serially: same rows)."""
    if name not in EXECUTORS:
        raise CslamError(f"unknown executor {name!r}; choose from {', '.join(EXECUTORS)}")
    if scheduler and name != "dask":
        raise CslamError("--scheduler needs --executor dask")
    if name == "dask":
        return DaskExecutor(cells, worlds, jobs, scheduler, **options)
    if name == "serial" or jobs == 1:
        return SerialExecutor(cells, worlds)
    return ProcessExecutor(cells, worlds, jobs)
