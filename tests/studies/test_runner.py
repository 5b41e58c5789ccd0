"""The study runner (exudyn_model.studies): the same runs in this process, in a process pool and on a
Dask LocalCluster are bit-identical; a rerun completes only the missing runs; the store is never half
written. Reference: the same runs built and solved one by one here (system.build + system.simulate),
without the runner."""
import os

import numpy as np
import pytest
import study_tasks

from exudyn_model.studies import store as store_mod
from exudyn_model.studies.runner import Study, run_study
from exudyn_model.studies.spec import RunSpec
from exudyn_model.system.build import build_train
from exudyn_model.system.simulate import run

SPEEDS = (1400.0, 2000.0, 2400.0)


def _specs():
    return [RunSpec(overrides={"engine.speed_rpm": s}, options={"shafts": "rigid"}, solver={"t_end": 0.02},
                    labels={"speed_rpm": s}) for s in SPEEDS]


@pytest.fixture(scope="module")
def reference():
    """{speed: TrainResults} of the runs made one by one in this process, without the runner."""
    out = {}
    for spec in _specs():
        model = build_train(spec.train(), spec.model_options())
        out[spec.labels["speed_rpm"]] = run(model, spec.solver_settings(), progress=False)
    return out


def _assert_identical(study, reference):
    ds = study.dataset
    assert list(ds["status"].values) == ["complete"] * len(SPEEDS)
    for i, speed in enumerate(ds["speed_rpm"].values):
        r, ref = study.load(i), reference[float(speed)]
        assert np.array_equal(r.t, ref.t)
        assert sorted(r.signals) == sorted(ref.signals)
        for k in ref.signals:
            assert np.array_equal(r[k], ref[k]), k  # bit-identical, not close
        rms = np.sqrt(np.mean(ref["mesh:pair1:force"][ref.window()] ** 2))
        assert ds["pair1_rms_N"].values[i] == rms
        assert ds["mesh.pair1.rms_N"].values[i] == rms  # the summary number, same window


def test_process_pool_resumes_after_a_killed_worker_bit_identical_to_one_by_one(tmp_path, reference, monkeypatch):
    """A worker process that dies (os._exit) in the 1400 r/min run: its run (and any the broken pool
    could not finish) is recorded as an error, the others complete; the rerun runs exactly the missing
    ones, and every run is bit-identical to the one-by-one reference."""
    flag = tmp_path / "kill"
    flag.write_text("on")
    monkeypatch.setenv("STUDY_FAIL_FLAG", str(flag))  # the spawned workers inherit it
    out = tmp_path / "study"
    first = run_study(_specs(), out, workers=2, reduce=study_tasks.kill_worker_at_1400, say=lambda m: None)
    status = list(first.dataset["status"].values)
    assert status[0] == "error" and "BrokenProcessPool" in first.dataset["error"].values[0]
    missing = {str(k) for k, s in zip(first.dataset["key"].values, status) if s != "complete"}
    flag.unlink()
    study = run_study(_specs(), out, workers=2, reduce=study_tasks.kill_worker_at_1400, say=lambda m: None)
    assert set(study.executed) == missing
    _assert_identical(study, reference)
    again = Study.open(out)  # reopened from study.nc alone
    assert list(again.dataset["key"].values) == list(study.dataset["key"].values)
    assert again.dataset["mesh.pair1.rms_N"].attrs["units"] == "N"
    assert again.dataset["pair1_spectrum_N"].dims == ("run", "frequency_Hz")
    assert again.dataset.attrs["package_version"] and again.dataset.attrs["exudyn_version"]


def test_dask_local_cluster_is_bit_identical_to_one_by_one(tmp_path, reference):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        client.run(_add_path)  # the workers find this test's study_tasks module
        # the workers use the test run's reduction cache (tests/conftest.py), not the user's
        assert set(client.run(os.environ.get, "POWERTRAIN_CACHE").values()) == {os.environ["POWERTRAIN_CACHE"]}
        study = run_study(_specs(), tmp_path, scheduler=client, reduce=study_tasks.mesh_spectrum, say=lambda m: None)
    _assert_identical(study, reference)


def _add_path():
    from pathlib import Path
    import sys

    here = str(Path(study_tasks.__file__).resolve().parent)
    if here not in sys.path:
        sys.path.insert(0, here)


def test_rerun_completes_only_the_failed_run(tmp_path, monkeypatch):
    """A run that raises is recorded with its error and the others complete; the rerun runs only it."""
    flag = tmp_path / "fail"
    flag.write_text("on")
    monkeypatch.setenv("STUDY_FAIL_FLAG", str(flag))
    out = tmp_path / "study"
    lines = []
    first = run_study(_specs(), out, workers=1, reduce=study_tasks.fail_at_1400, say=lines.append)
    ds = first.dataset
    assert list(ds["status"].values) == ["error", "complete", "complete"]
    assert "planned failure at 1400 r/min" in ds["error"].values[0]
    assert np.isnan(ds["pair1_rms_N"].values[0]) and np.all(np.isfinite(ds["pair1_rms_N"].values[1:]))
    assert len(first.executed) == 3
    done = {k: (out / "runs" / k / "record.json").stat().st_mtime_ns for k in ds["key"].values[1:]}
    flag.unlink()
    second = run_study(_specs(), out, workers=1, reduce=study_tasks.fail_at_1400, say=lines.append)
    assert second.executed == (str(ds["key"].values[0]),)
    assert list(second.dataset["status"].values) == ["complete"] * 3
    assert {k: (out / "runs" / k / "record.json").stat().st_mtime_ns for k in done} == done  # not rewritten
    third = run_study(_specs(), out, workers=1, reduce=study_tasks.fail_at_1400, say=lines.append)
    assert third.executed == ()


def test_a_spec_that_does_not_resolve_is_recorded_and_the_rest_go_on(tmp_path):
    specs = [RunSpec(overrides={"engine.nonsense_key": 1}, options={"shafts": "rigid"}, solver={"t_end": 0.02},
                     labels={"speed_rpm": 0.0})] + _specs()[:1]
    study = run_study(specs, tmp_path, workers=1, say=lambda m: None)
    assert list(study.dataset["status"].values) == ["error", "complete"]
    assert "nonsense_key" in study.dataset["error"].values[0]


def test_the_store_is_never_half_written(tmp_path, monkeypatch):
    """A write of study.nc that fails midway leaves the previous store intact and no temporary file."""
    from exudyn_model.studies.store import build_dataset, open_store, write_store

    rec = {"key": "k0", "status": "complete", "error": "", "wall_s": 1.0, "summary": {"a_N": 1.0},
           "features": {}, "labels": {"speed_rpm": 1.0}}
    write_store(tmp_path, build_dataset([rec["labels"]], [rec], {}))
    before = (tmp_path / "study.nc").read_bytes()
    real = store_mod.write_path_atomic

    def partial(path, write):
        def broken(p):
            with open(p, "wb") as f:
                f.write(b"partial")
            raise OSError("disk full")
        return real(path, broken)

    monkeypatch.setattr(store_mod, "write_path_atomic", partial)
    with pytest.raises(OSError):
        write_store(tmp_path, build_dataset([rec["labels"]], [dict(rec, summary={"a_N": 2.0})], {}))
    assert (tmp_path / "study.nc").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.nc"]
    assert open_store(tmp_path)["a_N"].values[0] == 1.0


def test_spec_key_is_the_resolved_content():
    """The key follows the resolved run: the same speed written as int or float is one key; another speed,
    option or step another; the labels are not part of it."""
    base = RunSpec(overrides={"engine.speed_rpm": 1400.0}, options={"shafts": "rigid"}, solver={"t_end": 0.02})
    assert RunSpec(overrides={"engine.speed_rpm": 1400}, options={"shafts": "rigid"}, solver={"t_end": 0.02},
                   labels={"x": 1}).key() == base.key()
    others = [RunSpec(overrides={"engine.speed_rpm": 1500.0}, options={"shafts": "rigid"}, solver={"t_end": 0.02}),
              RunSpec(overrides={"engine.speed_rpm": 1400.0}, options={"shafts": "rotor"}, solver={"t_end": 0.02}),
              RunSpec(overrides={"engine.speed_rpm": 1400.0}, options={"shafts": "rigid"}, solver={"t_end": 0.03})]
    assert len({base.key()} | {s.key() for s in others}) == 4
    with pytest.raises(ValueError, match="not ModelOptions fields"):
        RunSpec(options={"shaft": "rigid"})
    with pytest.raises(ValueError, match="label"):
        RunSpec(labels={"status": 1})


def test_labels_become_dimensions(tmp_path):
    """Study.by_labels: speed x variant instead of run, each value at its place."""
    from exudyn_model.studies.store import build_dataset

    labels = [{"speed_rpm": s, "variant": v} for s in (1000.0, 2000.0) for v in ("a", "b")]
    recs = [{"key": f"k{i}", "status": "complete", "error": "", "wall_s": 1.0, "summary": {"x_N": float(i)},
             "features": {}, "labels": lab} for i, lab in enumerate(labels)]
    grid = Study(tmp_path, build_dataset(labels, recs, {})).by_labels()
    assert dict(grid["x_N"].sizes) == {"speed_rpm": 2, "variant": 2}
    assert grid["x_N"].sel(speed_rpm=2000.0, variant="a").item() == 2.0


def test_the_cache_is_warmed_once_per_shaft_set(monkeypatch):
    """Three speeds with one shaft kind are one shaft set (built once); another shaft kind is a second;
    with caching off nothing is built."""
    from exudyn_model.studies import warm

    built = []
    monkeypatch.setattr(warm, "build_train", lambda train, options, progress=None: built.append(options.shafts))
    assert warm.warm_reductions(_specs(), say=lambda m: None) == 1 and built == ["rigid"]
    rotor = RunSpec(overrides={"engine.speed_rpm": 1400.0}, options={"shafts": "rotor"}, solver={"t_end": 0.02})
    assert warm.warm_reductions(_specs() + [rotor], say=lambda m: None) == 2 and built[1:] == ["rigid", "rotor"]
    monkeypatch.setenv("POWERTRAIN_CACHE", "off")
    assert warm.warm_reductions(_specs(), say=lambda m: None) == 0 and len(built) == 3
