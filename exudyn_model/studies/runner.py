"""The study runner: many runs (RunSpec) through a process pool or a Dask cluster into one store.

``run_study(specs, out)``:

1. resolves every spec and its key (studies.spec; a spec that does not resolve, e.g. a bad override,
   is recorded with its error and the rest go on); runs with the same key are made once;
2. skips the finished runs (``out/runs/<key>/record.json`` with status "complete"): a rerun after a
   crash, a lost worker or an error completes only the missing runs;
3. warms the shaft-reduction cache once in this process (studies.warm), so the workers load the
   reduced shafts instead of repeating a 20-90 s reduction each (the cache is also guarded by a file
   lock, fem.cache_lock, for processes that were not warmed);
4. submits one task per missing run (studies.task.run_one: every task builds its own Exudyn system)
   to the executor (studies.executors.make_executor, or the one given), and records each as it
   finishes; the store ``out/study.nc`` (studies.store) is rewritten atomically as runs finish (at
   most every ``STORE_INTERVAL_S``) and at the end, also when the loop is interrupted;
5. stops as a whole when interrupted: Ctrl-C, SIGTERM (:class:`StopSignals`) or a run that a
   signal stopped (status "interrupted"): the runs not started are cancelled, the running ones stopped
   (studies.executors.stop: they save their partial results), the store written, KeyboardInterrupt
   raised; the next call runs what is not complete.

Results are bit-identical whichever executor runs them (tests/studies/test_runner.py).
"""
from __future__ import annotations

from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
import signal
import threading
import time
import traceback
from typing import Any, Callable, Iterable

from exudyn_model.studies.executors import completed, make_executor, stop
from exudyn_model.studies.spec import RunSpec
from exudyn_model.studies.store import RUNS, build_dataset, open_store, read_record, write_store
from exudyn_model.studies.task import run_one, unsaved_record
from exudyn_model.studies.warm import warm_reductions
from exudyn_model.system.provenance import basic_provenance
from exudyn_model.system.results import TrainResults

STORE_INTERVAL_S = 5.0  # the store is rewritten at most this often while runs finish (and at the end)


@dataclass
class Study:
    """A study folder: out; dataset: the store (xarray Dataset over ``run``); executed: the keys run by
    the call that returned it (empty for Study.open)."""

    out: Path
    dataset: Any
    executed: tuple = ()

    @classmethod
    def open(cls, out) -> "Study":
        """Reopen the study in folder `out` (its study.nc) without running anything."""
        return cls(Path(out), open_store(out))

    def key(self, key_or_index) -> str:
        if isinstance(key_or_index, str):
            return key_or_index
        return str(self.dataset["key"].values[int(key_or_index)])

    def load(self, key_or_index) -> TrainResults:
        """The TrainResults of a run, by key or by index along ``run``."""
        return TrainResults.load(self.out / RUNS / self.key(key_or_index))

    def by_labels(self, *labels: str):
        """The store with `labels` (default: every label coordinate) as dimensions instead of ``run``
        (e.g. speed_rpm x variant), for plotting; needs each label combination once."""
        ds = self.dataset
        names = list(labels) or [c for c in ds.coords if c not in ("run", "key") and ds[c].dims == ("run",)]
        return ds.set_index(run=names).unstack("run")


def _describe(spec: RunSpec) -> str:
    return ", ".join(f"{k}={v}" for k, v in spec.labels.items()) or "run"


def _finished(future) -> dict | None:
    """The record of a future that has finished with one, else None (still running, cancelled, raised)."""
    if not future.done() or future.cancelled() or future.exception() is not None:
        return None
    return future.result()


def _interrupted(future) -> bool:
    """True for a finished future whose run was stopped by a signal (status "interrupted")."""
    rec = _finished(future)
    return rec is not None and rec.get("status") == "interrupted"


class StopSignals:
    """While inside (main thread only): SIGTERM, and SIGINT unless it is ignored, only set ``received``
    (the signal's name); :meth:`check` raises KeyboardInterrupt at a safe point of the runner's loop. So a
    terminated study stops as one interrupted by Ctrl-C (its store written, its workers stopped) instead of
    dying at once and leaving its pool's workers running, and no signal lands in the middle of an import
    or a file write. A solve in this process handles both signals itself (mbs.solve.stop_on_signals)."""

    def __init__(self):
        self.received = ""
        self._old = {}

    def _handler(self, signum, frame):
        self.received = signal.Signals(signum).name

    def check(self) -> None:
        if self.received:
            raise KeyboardInterrupt(self.received)

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                if signal.getsignal(sig) is not signal.SIG_IGN:  # a background job's ignored Ctrl-C stays so
                    self._old[sig] = signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old = {}
        return False


def run_study(specs: Iterable[RunSpec], out, *, workers: int | None = None, scheduler=None, executor=None,
              reduce: Callable | None = None, say: Callable[[str], None] = print, progress: bool = True,
              rerun_failed: bool = True, attrs: dict | None = None) -> Study:
    """Run `specs` into folder `out` (module docstring) and return the Study. workers / scheduler:
    studies.executors.make_executor; executor: any concurrent.futures.Executor-compatible one instead
    (left open; an interrupt stops its runs as it does those of a pool made here); reduce(results) ->
    dict: per-run features (a module-level function, run in the worker); say: where the sparse progress
    lines go (one per finished run if `progress`); rerun_failed: run again the runs whose solver stopped
    (status "failed"; errors are always retried); attrs: extra global attributes of the store (e.g.
    {"study": "ablation"})."""
    specs = list(specs)
    for s in specs:
        if not isinstance(s, RunSpec):
            raise ValueError(f"run_study takes RunSpec items, got {type(s).__name__}")
    if reduce is not None and not callable(reduce):
        raise ValueError(f"reduce must be a module-level function, got {reduce!r}")
    out = Path(out)
    (out / RUNS).mkdir(parents=True, exist_ok=True)
    attrs = {"title": "powertrain-mbd study", "n_runs": len(specs), **basic_provenance(), **(attrs or {})}
    keys, records = [], {}
    for spec in specs:
        try:
            keys.append(spec.key())
        except Exception as e:  # noqa: BLE001 -- a spec that does not resolve is recorded; the rest go on
            keys.append("")
            message = traceback.format_exception_only(type(e), e)[-1].strip()
            records[id(spec)] = unsaved_record(spec, "", "error", message)
    todo = {}
    for spec, key in zip(specs, keys):
        if not key or key in todo or key in records:
            continue
        rec = read_record(out / RUNS / key)
        if rec is not None and (rec["status"] == "complete" or (rec["status"] == "failed" and not rerun_failed)):
            records[key] = rec
        else:
            todo[key] = spec
    say(f"study: {len(specs)} runs, {len(set(k for k in keys if k))} distinct, {len(todo)} to run, "
        f"{len(records)} already done -> {out}")

    def row(spec, key):
        if not key:
            return records[id(spec)]
        return records.get(key) or {"key": key, "status": "pending", "error": "", "wall_s": 0.0, "summary": {},
                                    "features": {}, "labels": dict(spec.labels)}

    def store():
        rows = [row(s, k) for s, k in zip(specs, keys)]
        ds = build_dataset([dict(s.labels) for s in specs], rows, attrs)
        write_store(out, ds)
        return ds

    executed = []
    if todo:
        warm_reductions(list(todo.values()), say=say)
        with StopSignals() as signals, \
                (nullcontext(executor) if executor is not None else make_executor(workers, scheduler)) as ex:
            futures = {}
            last = time.monotonic()
            try:
                for key, spec in todo.items():
                    signals.check()
                    f = ex.submit(run_one, spec, str(out / RUNS / key), reduce)
                    futures[f] = key
                    if _interrupted(f):  # run in this process (InProcessExecutor) and stopped by a signal
                        break
                for i, f in enumerate(completed(futures, check=signals.check), 1):
                    key = futures[f]
                    try:
                        rec = f.result()
                    except Exception as e:  # noqa: BLE001 -- a lost worker, an unpicklable result, ...
                        rec = unsaved_record(todo[key], key, "error", f"{type(e).__name__}: {e}")
                    records[key] = rec
                    executed.append(key)
                    if progress:
                        say(f"[{i}/{len(todo)}] {_describe(todo[key])}: {rec['status']} in {rec['wall_s']:.1f} s"
                            + (f" ({rec['error']})" if rec["error"] else ""))
                    if rec["status"] == "interrupted":  # a signal reached the run: the whole study stops
                        raise KeyboardInterrupt(f"run {key} interrupted")
                    if time.monotonic() - last >= STORE_INTERVAL_S:
                        store()
                        last = time.monotonic()
            except BaseException as e:
                # interrupted (Ctrl-C, SIGTERM, a run stopped by a signal) or failed here: the runs not started
                # are cancelled, the running ones told to stop and recorded as they end; the rest stays "pending"
                stop(ex, [f for f in futures if futures[f] not in records])
                for f, key in futures.items():
                    rec = _finished(f) if key not in records else None
                    if rec is not None:
                        records[key] = rec
                        executed.append(key)
                store()
                why = "interrupted" if isinstance(e, KeyboardInterrupt) else f"stopped by {type(e).__name__}"
                say(f"study: {why}; {sum(r.get('status') == 'complete' for r in records.values())} runs complete, "
                    f"the others run on the next call; store {out / 'study.nc'}")
                raise
    ds = store()
    n_ok = int((ds["status"].values == "complete").sum())
    say(f"study: {n_ok}/{len(specs)} runs complete; store {out / 'study.nc'}")
    return Study(out, ds, tuple(executed))

