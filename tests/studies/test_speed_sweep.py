"""The speed sweep (exudyn_model.studies.speed_sweep, exudyn_model.cli.speed_sweep): its speeds and
options, the analysis of a finished sweep, and a three-speed sweep end to end through the study runner.

References: the crossing of a linear mode track with an order line (closed form) and a response
peaked at it (synthetic spectra) for the analysis; the runs themselves are the study runner's
(tests/studies) and the figures' (tests/report/test_campbell_report.py).
"""
import json

import numpy as np
import pytest

from exudyn_model.cli.speed_sweep import main
from exudyn_model.studies.runner import Study
from exudyn_model.studies.speed_sweep import SUPPORT, analyse, sweep_reduce, sweep_speeds
from exudyn_model.system.campbell import Campbell


def test_sweep_speeds_and_their_errors():
    np.testing.assert_array_equal(sweep_speeds(800, 2400, 50), np.arange(800.0, 2401.0, 50.0))
    np.testing.assert_array_equal(sweep_speeds(800, 1000, 150), [800.0, 950.0])
    for args, flag in (((800, 700, 50), "--to"), ((800, 2400, 0), "--step"), ((800, 900, 200), "--step"),
                       ((float("nan"), 2400, 50), "--from")):
        with pytest.raises(ValueError, match=flag):
            sweep_speeds(*args)


@pytest.mark.parametrize("argv, says", [(["--from", "100"], "speed_rpm"), (["--step", "-5"], "--step"),
                                        (["--f-max", "1"], "--f-max"), (["--workers", "0"], "--workers"),
                                        (["--t-end", "1e-4"], "--t-end")])
def test_bad_options_are_refused_naming_them(argv, says, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert says in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_analyse_finds_the_resonance_of_a_peaked_response(tmp_path):
    """One mode at 300 + 0.05 n Hz meets order 12 at 2000 r/min; the synthetic B1 spectrum has
    its order-12 line peaked there, pair 1's mesh force has a flat one: one resonance, named
    with B1 and the mode's label, and every figure and file written."""
    speeds = np.arange(1000.0, 3001.0, 100.0)
    f = np.arange(0.0, 1500.0, 5.0)
    F = np.column_stack([300.0 + 0.05 * speeds, np.full(len(speeds), 1400.0)])
    camp = Campbell(speeds, F, np.zeros_like(F), np.array([["bending output", "torsion input"]] * len(speeds)),
                    np.ones_like(F), {"engine 12": 12.0})
    peak = 10.0 + 500.0 * np.exp(-0.5 * ((speeds - 2000.0) / 150.0) ** 2)
    spectra = {"bearing:B1:Fy": np.zeros((len(speeds), len(f))), "mesh:pair1:force": np.ones((len(speeds), len(f)))}
    for s, n in enumerate(speeds):
        spectra["bearing:B1:Fy"][s, int(round(12 * n / 60 / 5.0))] = peak[s]
    spectra[SUPPORT] = spectra["bearing:B1:Fy"]
    done = analyse(speeds, f, spectra, camp, tmp_path, f_max=1500.0)
    (r,) = done["resonances"]
    assert (r.source, r.label, r.signal, r.peak_speed_rpm) == ("engine 12", "bending output", "bearing:B1:Fy", 2000.0)
    assert r.crossing_speed_rpm == pytest.approx(2000.0)
    rows = json.loads((tmp_path / "resonances.json").read_text())
    assert rows[0]["mode_frequency_Hz"] == pytest.approx(400.0)
    for p in done["files"]:
        assert p.exists() and p.stat().st_size > 0
    import xarray as xr

    with xr.open_dataset(tmp_path / "sweep.nc", engine="h5netcdf") as ds:
        assert ds["spectrum"].sel(signal="bearing:B1:Fy").shape == (len(speeds), len(f))
        assert float(ds["order_amplitude"].sel(signal="bearing:B1:Fy", order="engine 12", speed_rpm=2000.0)) == 510.0
        assert str(ds["mode_label"].values[0, 0]) == "bending output"


def test_three_speed_sweep_end_to_end(tmp_path):
    """1600, 2000, 2400 r/min, 0.02 s each, in this process: every speed runs, the store holds the
    per-run numbers of sweep_reduce, sweep.nc the spectra of every mesh and support force at every
    speed and finite Campbell data. (Resume and the pools are the runner's, tests/studies.)"""
    out = tmp_path / "sweep"
    argv = ["--from", "1600", "--to", "2400", "--step", "400", "--t-end", "0.02", "--workers", "1", "--out", str(out),
            "--quiet"]
    assert main(argv) == 0
    study = Study.open(out)
    assert list(study.dataset["status"].values) == ["complete"] * 3
    assert set(sweep_reduce(study.load(0))) >= {"pair1_rms_dynamic_N", "pair2_fraction_separated", "B1_peak_radial_N"}
    import xarray as xr

    with xr.open_dataset(out / "sweep.nc", engine="h5netcdf") as ds:
        assert ds.sizes["speed_rpm"] == 3 and ds.sizes["signal"] == 2 + 2 * 9
        assert np.all(np.isfinite(ds["mode_frequency"].values))
    for name in ("campbell.png", "order_map_support.png", "waterfall_mesh_pair2.png", "resonances.md"):
        assert (out / name).stat().st_size > 0
