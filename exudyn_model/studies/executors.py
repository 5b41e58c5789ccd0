"""Where the runs of a study execute: in this process, a local process pool, or a Dask cluster.

``make_executor(workers, scheduler)`` is a context manager giving a ``concurrent.futures.Executor``:

* ``workers=1`` (and no scheduler): :class:`InProcessExecutor`, every task run in this process at
  ``submit`` (no pool, no pickling; the reference the pools are checked against);
* default: ``concurrent.futures.ProcessPoolExecutor`` with ``workers`` processes (default: one per
  core, ``os.cpu_count()``), started with "spawn" (no fork of a process holding Exudyn or threads);
* ``scheduler="tcp://host:8786"`` or a ``distributed.Client``: ``client.get_executor()`` of that Dask
  cluster (a ``dask_jobqueue.SLURMCluster``'s client works the same way, docs/studies.md).

``completed(futures, check)`` yields the futures as they finish, for both kinds (``distributed.wait`` for
Dask futures: ``concurrent.futures`` functions do not work on them, dask/distributed#3695), and calls
``check`` between waits (the runner's signal flag).
Tasks must be module-level functions (picklable); every task builds its own Exudyn system.

``stop(executor, futures)`` ends an interrupted study's runs: it cancels those not started and asks a
local pool's running ones to stop (SIGINT to its workers: each run's solve ends after its current step
and saves its partial results, status "interrupted"); a pool left by an exception cancels what has not
started instead of running it. A Dask cluster's running tasks cannot be interrupted from the client;
they finish on their workers (their records are kept), the pending ones are cancelled.

``SOLVER_WORKER_CONFIG`` is the Dask configuration for workers that run solves (docs/studies.md): the
worker's event loop runs beside the solve in the same process, and its 20 ms ticks and 10 ms profiler
samples each take the GIL from the solve's per-step Python; ``solver_worker_environ()`` gives the same
as environment variables (DASK_...) for job scripts.
"""
from __future__ import annotations

from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
import multiprocessing
import os
import signal


STOP_GRACE_S = 20.0  # [s] how long stop() waits for interrupted runs to save their partial results
POLL_S = 0.5  # [s] completed() looks at its check (a received signal) at least this often

# measured in benchmarks/bench_sweep.py (docs/performance.md, "study runner"): the Dask defaults cost
# +16-24 % wall time against the local pool on 0.2 s rotor runs, these settings -3 %
SOLVER_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,  # the statistical profiler: a stack sample every 10 ms
    "distributed.admin.tick.interval": "1s",  # the event loop's blocked-loop watchdog (default 20 ms)
    "distributed.admin.tick.limit": "30s",  # warn only when the loop is blocked this long (a solve step is not)
    "distributed.admin.system-monitor.interval": "5s",  # CPU / memory / network sampling (default 500 ms)
    "distributed.worker.memory.monitor-interval": "2s",  # the memory limit check (default 100 ms)
}


def solver_worker_environ() -> dict[str, str]:
    """SOLVER_WORKER_CONFIG as Dask's environment variables (DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL=1s, ...),
    for the workers' job script or environment."""
    return {"DASK_" + key.upper().replace(".", "__").replace("-", "_"): str(value)
            for key, value in SOLVER_WORKER_CONFIG.items()}


class InProcessExecutor(Executor):
    """Runs each task at submit, in this process; the returned future is already done."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        f = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as e:  # noqa: BLE001 -- handed to the caller through the future
            if isinstance(e, KeyboardInterrupt):
                raise
            f.set_exception(e)
        return f


def check_workers(workers) -> int | None:
    """`workers` validated: None or an integer >= 1 (ValueError naming it otherwise)."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1 (or None: one per core), got {workers!r}")
    return workers


@contextmanager
def make_executor(workers: int | None = None, scheduler=None):
    """The executor of a study (module docstring); shut down (a pool) or released (a Dask client made
    here from an address) at exit. A Client passed in stays open."""
    workers = check_workers(workers)
    if scheduler is not None:
        from distributed import Client  # optional heavy dependency (extra "cluster"): only for a cluster run

        own = not isinstance(scheduler, Client)
        if own and not (isinstance(scheduler, str) and scheduler.strip()):
            raise ValueError(f"scheduler must be an address ('tcp://host:8786') or a distributed.Client, "
                             f"got {scheduler!r}")
        client = Client(scheduler) if own else scheduler
        try:
            yield client.get_executor(pure=False)  # a rerun is a new task, not a cached one
        finally:
            if own:
                client.close()
        return
    if workers == 1:
        yield InProcessExecutor()
        return
    n = workers or os.cpu_count() or 1
    pool = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_worker_init)
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)  # interrupted: what has not started is not run
        raise
    pool.shutdown(wait=True)


_stop_requested = False  # in a pool worker: SIGINT arrived outside a solve (stop_requested)


def _request_stop(signum, frame) -> None:
    global _stop_requested
    _stop_requested = True


def _worker_init() -> None:
    """Pool worker initializer: SIGINT outside a solve only sets stop_requested() (a Ctrl-C or stop() does not
    kill an idle worker or one that is building its model; a solve installs its own handler,
    mbs.solve.stop_on_signals, and ends after its current step)."""
    signal.signal(signal.SIGINT, _request_stop)


def stop_requested() -> bool:
    """True in a pool worker that has been asked to stop (SIGINT outside a solve): its next runs do not start
    their solves (studies.task.run_one)."""
    return _stop_requested


def stop(executor, futures, grace_s: float = STOP_GRACE_S) -> None:
    """Stop the runs of `futures` (module docstring): cancel the ones not started; a local pool's workers
    get SIGINT, which ends their running solves after the current step (they save their partial results);
    after `grace_s` [s] the workers still busy (e.g. building a model) are terminated (their runs have no
    record and run again on the next call). A Dask cluster's running tasks are waited for as long."""
    futures = list(futures)
    for f in futures:
        f.cancel()
    procs = list(getattr(executor, "_processes", {}).values()) if isinstance(executor, ProcessPoolExecutor) else []
    for p in procs:  # the pool's worker processes
        try:
            os.kill(p.pid, signal.SIGINT)
        except OSError:  # already gone
            pass
    running = [f for f in futures if not f.done()]
    if running and is_dask(running):
        from distributed import wait as dask_wait  # optional (extra "cluster"), as in make_executor

        try:
            dask_wait(running, timeout=grace_s)
        except Exception:  # noqa: BLE001 -- a timeout: the cluster keeps them, the study moves on
            pass
    elif running:
        wait(running, timeout=grace_s)
    for p in procs:
        if p.is_alive():
            p.terminate()


def is_dask(futures) -> bool:
    """True if the futures are Dask futures (distributed.Future)."""
    return any(type(f).__module__.startswith("distributed") for f in futures)


def completed(futures, check=None, poll_s: float = POLL_S):
    """The futures in the order they finish (Dask or concurrent.futures ones). check: called at least every
    `poll_s` [s] while waiting (it may raise, e.g. KeyboardInterrupt for a signal received meanwhile)."""
    pending = list(futures)
    dask = is_dask(pending)
    if dask:
        from distributed import wait as dask_wait  # optional (extra "cluster"), as above
    while pending:
        if check is not None:
            check()
        if dask:
            try:
                done = dask_wait(pending, timeout=poll_s, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                done = set()
        else:
            done = wait(pending, timeout=poll_s, return_when=FIRST_COMPLETED).done
        for f in [f for f in pending if f in done]:  # in submission order among those done together
            pending.remove(f)
            yield f
