"""Where the runs of a study execute: in this process, a local process pool, or a Dask cluster.

``make_executor(workers, scheduler)`` is a context manager giving a ``concurrent.futures.Executor``:

* ``workers=1`` (and no scheduler): :class:`InProcessExecutor`, every task run in this process at
  ``submit`` (no pool, no pickling; the reference the pools are checked against);
* default: ``concurrent.futures.ProcessPoolExecutor`` with ``workers`` processes (default: one per
  core, ``os.cpu_count()``), started with "spawn" (no fork of a process holding Exudyn or threads);
* ``scheduler="tcp://host:8786"`` or a ``distributed.Client``: ``client.get_executor()`` of that Dask
  cluster (a ``dask_jobqueue.SLURMCluster``'s client works the same way, docs/studies.md).

``completed(futures)`` yields the futures as they finish, for both kinds: ``distributed.as_completed``
for Dask futures (``concurrent.futures.as_completed`` does not work on them, dask/distributed#3695).
Tasks must be module-level functions (picklable); every task builds its own Exudyn system.

``SOLVER_WORKER_CONFIG`` is the Dask configuration for workers that run solves (docs/studies.md): the
worker's event loop runs beside the solve in the same process, and its 20 ms ticks and 10 ms profiler
samples each take the GIL from the solve's per-step Python; ``solver_worker_environ()`` gives the same
as environment variables (DASK_...) for job scripts.
"""
from __future__ import annotations

from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
import multiprocessing
import os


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
    with ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


def is_dask(futures) -> bool:
    """True if the futures are Dask futures (distributed.Future)."""
    return any(type(f).__module__.startswith("distributed") for f in futures)


def completed(futures):
    """The futures in the order they finish (Dask or concurrent.futures ones)."""
    futures = list(futures)
    if is_dask(futures):
        from distributed import as_completed as dask_completed  # optional (extra "cluster"), as above

        yield from dask_completed(futures)
    else:
        yield from as_completed(futures)
