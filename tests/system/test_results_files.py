"""Run folders stay consistent (system.results.TrainResults.save): atomic files, metadata last."""
import numpy as np
import pytest

from exudyn_model.system import results as res
from exudyn_model.system.results import TrainResults


def _results():
    t = np.linspace(0.0, 1e-3, 11)
    return TrainResults(t, {"mesh:pair1:force": np.full(11, 2.0), "omega:G33": np.ones(11),
                            "bearing:B1:Fx": np.zeros(11)}, {"note": "test"}, completed=False, stopped_at=5e-4,
                        message="interrupted")


def test_save_round_trip_with_units_in_the_csv_header(tmp_path):
    r = _results()
    r.save(tmp_path, csv=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metadata.json", "results.nc", "signals.csv"]
    header = (tmp_path / "signals.csv").read_text().splitlines()[0]
    assert header == "t_s,mesh:pair1:force_N,omega:G33_rad_per_s,bearing:B1:Fx_N"
    back = TrainResults.load(tmp_path)
    assert not back.completed and back.stopped_at == 5e-4 and back.message == "interrupted"
    np.testing.assert_array_equal(back["mesh:pair1:force"], r["mesh:pair1:force"])


def test_results_nc_holds_units_and_provenance_and_reloads_bit_identical(tmp_path):
    """Without --csv only results.nc + metadata.json; every signal with its unit, the provenance as global
    attributes; float64 values reload bit for bit; a stale signals.csv / results.npz is removed."""
    import xarray as xr

    (tmp_path / "signals.csv").write_text("old")
    (tmp_path / "results.npz").write_text("old")
    r = _results()
    r.signals["mesh:pair1:force"] = np.random.default_rng(1).normal(size=11) * 1e3  # no round numbers
    r.save(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metadata.json", "results.nc"]
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as ds:
        assert ds["mesh:pair1:force"].attrs["units"] == "N" and ds["omega:G33"].attrs["units"] == "rad_per_s"
        assert ds["t"].attrs["units"] == "s"
        assert ds.attrs["status"] == "interrupted" and ds.attrs["exudyn_version"] and ds.attrs["python_version"]
        assert ds.attrs["command_line"] and "load_average" in ds.attrs
    back = TrainResults.load(tmp_path)
    assert back["mesh:pair1:force"].tobytes() == r["mesh:pair1:force"].tobytes()
    assert back.meta["note"] == "test" and back.meta["provenance"]["versions"]["exudyn"]


def test_folders_of_the_earlier_npz_format_still_load(tmp_path):
    """results.npz (":" written as "__") + metadata.json, as written before results.nc."""
    import json

    t = np.linspace(0.0, 1e-3, 11)
    np.savez_compressed(tmp_path / "results.npz", t=t, mesh__pair1__force=np.full(11, 2.0))
    (tmp_path / "metadata.json").write_text(json.dumps({"note": "old", "status": "complete", "completed": True,
                                                        "stopped_at": 1e-3, "message": ""}))
    back = TrainResults.load(tmp_path)
    assert back.completed and back.meta == {"note": "old"}
    np.testing.assert_array_equal(back["mesh:pair1:force"], np.full(11, 2.0))


def test_a_save_that_fails_leaves_no_metadata_and_no_partial_file(tmp_path, monkeypatch):
    """A folder that held a complete run, saved over by a run whose save fails midway: the old
    metadata.json (the folder's claim of a result) is gone, no temporary file is left, and the
    old results.npz is untouched (the new one never replaced it)."""
    _results().save(tmp_path)
    old = (tmp_path / "results.nc").read_bytes()

    def broken(path, ds):
        with open(path, "wb") as f:
            f.write(b"partial")
        raise OSError("disk full")

    monkeypatch.setattr(res.run_file, "write", broken)
    with pytest.raises(OSError):
        _results().save(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.nc"]
    assert (tmp_path / "results.nc").read_bytes() == old


def test_case_folder_is_checked_and_cleared_before_any_work(tmp_path, load_case, capsys):
    """run_2000rpm with --out on a regular file fails at once with exit 2 naming the folder;
    a folder with a previous run's summary and figures is cleared before the new run starts."""
    from exudyn_model.system.steady_case import prepare_out

    blocker = tmp_path / "file"
    blocker.write_text("x")
    case = load_case("run_2000rpm")
    assert case.main(["--out", str(blocker / "sub"), "--shafts", "rigid", "--t-end", "0.01"]) == 2
    assert "cannot be written" in capsys.readouterr().err
    old = tmp_path / "old"
    old.mkdir()
    for name in ("summary.md", "summary.json", "fig13_mesh_force.png", "keep.txt"):
        (old / name).write_text("previous run")
    prepare_out(old)
    assert sorted(p.name for p in old.iterdir()) == ["keep.txt"]


def test_sane_until_finds_the_first_runaway_sample():
    """Finite signals and speeds within 50 % of their steady value are sane; the last sane time
    is the sample before the first NaN or the first runaway speed; all sane: the end."""
    t = np.arange(6) * 1e-3
    w = np.array([100.0, 101.0, 99.0, 140.0, 900.0, 1e5])
    assert res.sane_until(t, {"omega:G": w}, {"omega:G": 100.0}) == pytest.approx(3e-3)
    F = np.array([1.0, 1.0, np.nan, 1.0, 1.0, 1.0])
    assert res.sane_until(t, {"omega:G": np.full(6, 100.0), "f": F}, {"omega:G": 100.0}) == pytest.approx(1e-3)
    assert res.sane_until(t, {"omega:G": np.full(6, 100.0)}, {"omega:G": 100.0}) == pytest.approx(5e-3)


SLOW_SAVE = """
import os, sys, time
import numpy as np
from exudyn_model.system import results as res
real = res.run_file.write
def slow(path, ds):
    print("saving", flush=True)
    time.sleep(1.5)
    real(path, ds)
res.run_file.write = slow
t = np.linspace(0.0, 1e-3, 11)
res.TrainResults(t, {"mesh:pair1:force": np.ones(11)}, {}, completed=False, stopped_at=1e-3).save(sys.argv[1])
print("after save", flush=True)
"""


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_during_the_save_takes_effect_after_it(tmp_path, sig):
    """SIGINT / SIGTERM while the files are written: the save completes (every file, metadata
    last, the results reload) and the signal acts afterwards (the process stops there)."""
    import os
    import signal
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-c", SLOW_SAVE, str(tmp_path)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    assert p.stdout.readline().strip() == "saving"
    p.send_signal(getattr(signal, sig))
    out, err = p.communicate(timeout=60)
    assert p.returncode != 0 and "after save" not in out
    assert sorted(f.name for f in tmp_path.iterdir()) == ["metadata.json", "results.nc"]
    back = TrainResults.load(tmp_path)
    assert not back.completed and back.stopped_at == 1e-3


def test_values_let_through_by_allow_implausible_reach_the_metadata_and_the_summary():
    """A train file with allow_implausible and a mesh damping ratio of 0.25 (plausible: <= 0.2): the run's
    metadata lists the value and the case summary.md warns about it; the paper train lists nothing."""
    from importlib import resources
    import tomllib

    from exudyn_model.config.params import load_train, parse_train
    from exudyn_model.report.analysis import summary
    from exudyn_model.report.summary import case_markdown
    from exudyn_model.system.build import build_train
    from exudyn_model.system.options import ModelOptions
    from exudyn_model.system.simulate import SolverSettings, run

    text = resources.files("exudyn_model.data").joinpath("paper_train.toml").read_text(encoding="utf-8")
    train = parse_train(tomllib.loads("allow_implausible = true\n"
                                      + text.replace("damping_ratio = 0.07", "damping_ratio = 0.25", 1)))
    settings = SolverSettings(t_end=4e-4)
    out = {}
    for name, t in (("implausible", train), ("paper", load_train())):
        out[name] = run(build_train(t, ModelOptions(shafts="rigid")), settings, progress=False)
    notes = out["implausible"].meta["implausible_values"]
    assert len(notes) == 1 and "damping_ratio = 0.25" in notes[0]
    assert out["paper"].meta["implausible_values"] == []
    s = {"baseline": summary(out["implausible"], t_start=0.0)}
    assert "values outside the plausible ranges (allow_implausible):** " + notes[0] in case_markdown(s)
    assert "plausible ranges" not in case_markdown({"baseline": summary(out["paper"], t_start=0.0)})
