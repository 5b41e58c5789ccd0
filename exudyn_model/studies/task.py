"""The task of one run, executed by a worker: build the train, solve it, save it, reduce it, record it.

``run_one(spec, run_dir, reduce)`` is a module-level function (picklable for a process pool or a
Dask cluster); it builds its own Exudyn system. It writes ``run_dir/results.nc`` + ``metadata.json``
(system.results.TrainResults.save) and then, last, ``run_dir/record.json`` (studies.store.write_record):
the run's row of the study store. A folder with a record whose status is "complete" is a finished
run. An exception inside the run is caught and returned as the record of status "error" with its
message (no record file: the run is tried again on the next call). A run in a pool worker that has been
asked to stop (studies.executors.stop_requested) returns status "interrupted" without solving (no record).
"""
from __future__ import annotations

from pathlib import Path
import time
import traceback

from exudyn_model.config.run_limits import check_train_run
from exudyn_model.engine.coupling import describe, two_stage_series
from exudyn_model.report.analysis import summary
from exudyn_model.studies.executors import stop_requested
from exudyn_model.studies.spec import RunSpec, resolved_key
from exudyn_model.studies.store import RECORD, write_record
from exudyn_model.system.build import build_train
from exudyn_model.system.provenance import provenance
from exudyn_model.system.simulate import run


def flat_summary(s: dict, prefix: str = "") -> dict:
    """The scalar numbers of report.analysis.summary, flattened to dotted names ("mesh.pair1.rms_N");
    lists (the spectrum peak tables) are left out (they stay in the run's results)."""
    out = {}
    for k, v in s.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flat_summary(v, name + "."))
        elif isinstance(v, bool):
            out[name] = int(v)
        elif isinstance(v, (int, float)):
            out[name] = float(v)
        elif isinstance(v, str):
            out[name] = v
    return out


def unsaved_record(spec: RunSpec, key: str, status: str, error: str, wall_s: float = 0.0) -> dict:
    """The record of a run that saved nothing (an error, a run stopped before its solve): no summary, no
    features, no record file (it runs again on the next call)."""
    return {"key": key, "status": status, "error": error, "wall_s": wall_s, "summary": {}, "features": {},
            "labels": dict(spec.labels)}


def run_one(spec: RunSpec, run_dir, reduce=None) -> dict:
    """Run `spec` into `run_dir` (module docstring); returns the record dict: key, status
    ("complete" | "failed": the solver stopped, the partial results are saved | "error"), error,
    wall_s, summary (flat_summary), features (reduce(results) or {})."""
    t0 = time.perf_counter()
    key = ""
    if stop_requested():  # a run still queued when the study stopped
        return unsaved_record(spec, key, "interrupted", "not started")
    run_dir = Path(run_dir)
    (run_dir / RECORD).unlink(missing_ok=True)  # a run begun again is not finished until its new record
    try:
        train = spec.train()
        options, settings = spec.model_options(), spec.solver_settings()
        key = resolved_key(train, options, settings)
        check_train_run(train, settings.t_end, settings.step, step_is_option=False)
        series = None
        if options.engine_model == "multibody" and options.coupling == "two-stage":
            series = two_stage_series(train, options.crankshaft, options.n_engine_orders, gravity=options.gravity)
        model = build_train(train, options, engine_series=series)
        if stop_requested():  # the study is stopping (studies.executors.stop): no record, it runs next time
            return unsaved_record(spec, key, "interrupted", "stopped before its solve", time.perf_counter() - t0)
        r = run(model, settings, progress=False)
        r.meta.update(engine=describe(model), key=key, labels=dict(spec.labels),
                      provenance=provenance(spec.config, spec.overrides))
        r.save(run_dir)
        summ = flat_summary(summary(r))
        features = dict(reduce(r)) if reduce is not None else {}
        record = {"key": key, "status": r.status, "error": "" if r.completed else r.message,
                  "wall_s": time.perf_counter() - t0, "summary": summ, "features": features,
                  "labels": dict(spec.labels)}
        write_record(run_dir, record)
        return record
    except Exception as e:  # noqa: BLE001 -- recorded with its error; the study goes on
        tb = traceback.format_exception_only(type(e), e)[-1].strip()
        return unsaved_record(spec, key, "error", tb, time.perf_counter() - t0)
