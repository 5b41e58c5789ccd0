"""The multibody engine coupled to the transmission (issue 5, part 3): two-stage
and coupled, rigid shafts and rigid crankshaft, short runs.

References: both ways have the same drive line (the engine's rotating inertia in
front of the train file's flexible coupling, exudyn_model.engine.inertia) and the
same engine (the rigid crank's constant-speed torque is the two-stage series), so
they must give the same mean speeds and the same forced peaks - the mesh
frequencies z n / 60 (1100, 1565.4 Hz) and the engine orders (133.3 Hz = order 4) -
with the same amplitudes; least squares / the DFT for the Fourier fit (exact for a
band-limited signal); the analytic constant-speed slider crank
(physics.engine_orders) for the two-stage series of the rigid engine at
prescribed speed.
"""
import json
import math

import numpy as np
import pytest

from exudyn_model.report.analysis import amplitude_at, amplitude_spectrum, spectrum_peaks
from exudyn_model.engine.coupling import (EngineTorqueSeries, TwoStageSettings, fourier_in_angle, last_cycle, run_engine_alone, series_from_results)
from exudyn_model.config.params import ConfigError, load_train, parse_train
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.system.simulate import run
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.build import build_train

T_END = 0.1          # steady window = last 60 % = 0.06 s = one 720 deg cycle, bins of 16.7 Hz


@pytest.fixture(scope="module")
def train():
    return load_train()


@pytest.fixture(scope="module")
def engine_run(train):
    # rigid crankshaft, prescribed 2000 r/min, h = 2e-5 s (rigid engine: within 0.05 % of the analytic
    # torque for h <= 5e-5 s, docs/engine_mbs.md)
    return run_engine_alone(train, "rigid", TwoStageSettings(step=2e-5))


@pytest.fixture(scope="module")
def series(engine_run):
    return series_from_results(engine_run, 48)


# The two-stage / coupled comparisons use the linear mesh law of Eq. 9: with the default contact
# law the teeth rattle across the backlash, which moves the mean speed ratio by up to b / (rb T)
# (2e-4 over the window) and spreads the mesh-frequency lines into a broadband spectrum; these
# tests are about the engine coupling.
LINEAR = dict(mesh_law="linear")


@pytest.fixture(scope="module")
def two_stage(train, series):
    model = build_train(train, ModelOptions(shafts="rigid", engine_model="multibody", **LINEAR), engine_series=series)
    return run(model, SolverSettings(t_end=T_END), progress=False)


@pytest.fixture(scope="module")
def coupled(train):
    model = build_train(train, ModelOptions(shafts="rigid", engine_model="multibody", coupling="coupled", **LINEAR))
    return run(model, SolverSettings(t_end=T_END), progress=False)


def test_two_stage_and_coupled_give_the_same_mean_speeds(two_stage, coupled):
    """Mean input and output speeds agree within 0.5 r/min (0.025 %): same drive line
    (J_e = 3.78 kg m^2 behind the coupling, J_t = 1.77 kg m^2), same start (2000 r/min at
    crank angle 0, off the periodic orbit by a few r/min, which the governor removes with
    tau = 0.05 s in both alike), same mean torque (the two-stage T0 is 0.01 % below the
    analytic one). The gear ratio holds in both (1e-4), the mean speed is 2000 r/min (1 %)."""
    assert two_stage.completed and coupled.completed
    out = {}
    for name, r in (("two", two_stage), ("cpl", coupled)):
        m = r.window()
        out[name] = (r["omega:G33"][m].mean() * 30 / math.pi, r["omega:G21"][m].mean() * 30 / math.pi)
        assert abs(out[name][1] / out[name][0]) == pytest.approx((33 / 26) * (37 / 21), rel=1e-4)
    assert abs(out["two"][0] - out["cpl"][0]) < 0.5
    assert abs(out["two"][1] - out["cpl"][1]) < 0.5 * (33 / 26) * (37 / 21)
    assert abs(out["cpl"][0] - 2000) < 0.01 * 2000


@pytest.mark.parametrize("bearing", ["B1", "B4"])
def test_two_stage_and_coupled_give_the_same_support_force_peaks(two_stage, coupled, bearing):
    """Support-force (y) spectrum: the mesh-frequency peaks (1100, 1565.4 Hz) and the
    two leading peaks below 500 Hz lie in the same bin (+-1) in both, and the order-4
    (133.3 Hz) amplitudes agree within 5 % (the same engine on the same drive line;
    before the engine inertia was on the two-stage input, they differed 12-fold)."""
    spec = {}
    for name, r in (("two", two_stage), ("cpl", coupled)):
        m = r.window()
        spec[name] = amplitude_spectrum(r.t[m], r[f"bearing:{bearing}:Fy"][m])
    df = spec["two"][0][1] - spec["two"][0][0]
    for fm in (33 * 2000 / 60, 37 * 2000 * 33 / 26 / 60):
        fp = {}
        for name, (f, a) in spec.items():
            fp[name], ap = amplitude_at(f, a, fm, half_width_bins=1)
            k = int(round(fp[name] / df))
            assert abs(fp[name] - fm) <= df and ap >= a[k - 1] and ap >= a[k + 1], (name, fm)
            assert ap > 5 * np.median(a[(f > fm - 150) & (f < fm + 150)]), (name, fm)
        assert abs(fp["two"] - fp["cpl"]) <= df
    lead = {}
    for name, (f, a) in spec.items():
        low = f < 500.0
        lead[name] = sorted(p for p, _ in spectrum_peaks(f[low], a[low], n=2, f_min=20.0))
    assert len(lead["two"]) == len(lead["cpl"]) == 2
    assert np.all(np.abs(np.subtract(lead["two"], lead["cpl"])) <= df), lead
    a4 = {name: amplitude_at(f, a, 4 * 2000 / 60)[1] for name, (f, a) in spec.items()}
    assert a4["two"] == pytest.approx(a4["cpl"], rel=0.05), a4


def test_fourier_in_angle_recovers_a_known_series():
    """A band-limited series sampled at non-uniform crank angles over 1.3 cycles is
    recovered exactly (least squares, 1e-9)."""
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=12) * 100, rng.normal(size=12) * 100
    al = np.sort(rng.uniform(0, 1.3 * 4 * np.pi, 900))
    k = 0.5 * np.arange(1, 13)
    T = 2844 + np.cos(np.outer(al, k)) @ a + np.sin(np.outer(al, k)) @ b
    t0, aa, bb, fit = fourier_in_angle(al, T, 12)
    assert t0 == pytest.approx(2844, abs=1e-9)
    assert np.allclose(aa, a, atol=1e-9) and np.allclose(bb, b, atol=1e-9)


def test_two_stage_series_reproduces_the_engine_flange_torque(engine_run, series):
    """The 48-half-order series reproduces the engine run's flange torque over the last
    cycle to 0.5 % RMS of its fluctuation (truncation above order 24 and the rest of the
    start transient; measured 0.08 %)."""
    m = last_cycle(engine_run.alpha)
    assert engine_run.alpha[m][-1] - engine_run.alpha[m][0] == pytest.approx(4 * np.pi, rel=1e-3)
    fit = series(engine_run.alpha[m])
    err = np.sqrt(np.mean((fit - engine_run.torque[m]) ** 2)) / np.std(engine_run.torque[m])
    assert err < 5e-3
    assert series.rel_rms_error == pytest.approx(err, rel=1e-6)
    assert series.cycle[1] - series.cycle[0] == pytest.approx(0.06, abs=5e-5)


def test_two_stage_series_of_the_rigid_engine_equals_the_analytic_series(train, series):
    """Rigid crankshaft at prescribed speed = the analytic slider crank: T0 within
    0.05 % and the series within 0.5 % RMS of the fluctuation (the multibody torque
    matches the analytic one to 0.04 %, docs/engine_mbs.md)."""
    from exudyn_model.physics.engine_orders import fourier_eval, torque_fourier
    from exudyn_model.physics.indicator import default_indicator
    from exudyn_model.config.parts import engine_params

    t0, a, b = torque_fourier(engine_params(train), default_indicator(), 48)
    assert series.t0 == pytest.approx(t0, rel=5e-4)
    al = np.linspace(0, 4 * np.pi, 2001)
    ref = fourier_eval(t0, a, b, al)
    assert np.sqrt(np.mean((series(al) - ref) ** 2)) < 5e-3 * np.std(ref)


def test_two_stage_train_applies_the_series(train, series):
    model = build_train(train, ModelOptions(shafts="rigid", engine_model="multibody"), engine_series=series)
    t0, a, b = model.engine_series
    assert t0 == series.t0 and np.array_equal(a, series.a) and np.array_equal(b, series.b)
    eng = model.engine.governor
    assert eng.engine_torque(1.234) == pytest.approx(float(series(1.234)), rel=1e-12)
    avg = build_train(train, ModelOptions(shafts="rigid", engine_model="multibody", engine="average"),
                      engine_series=series)
    assert avg.engine_series[0] == series.t0 and len(avg.engine_series[1]) == 0


@pytest.mark.parametrize("kw, message", [
    ({"engine_model": "hydraulic"}, "engine_model must be one of"),
    ({"engine_model": "multibody", "coupling": "welded"}, "coupling must be one of"),
    ({"engine_model": "multibody", "crankshaft": "soft"}, "crankshaft must be one of"),
    ({"engine_model": "multibody", "coupling": "coupled", "engine": "average"}, "cannot be combined"),
])
def test_bad_options_are_refused(kw, message):
    with pytest.raises(ValueError, match=message):
        ModelOptions(**kw)


@pytest.mark.parametrize("key, value, message", [
    ("torsional_stiffness_Nm_per_rad", -1.0, r"coupling.torsional_stiffness_Nm_per_rad = -1.0 is outside the plausible"),
    ("torsional_damping_Nms_per_rad", -0.1, r"coupling.torsional_damping_Nms_per_rad = -0.1 is outside the plausible "
                                            r"range \[0, 10000\]"),
    ("radial_stiffness_N_per_m", 0.0, r"coupling.radial_stiffness_N_per_m = 0.0 is outside"),
    ("twist_deg", 1.0, r"coupling: .*allowed keys"),
])
def test_bad_coupling_section_names_the_key(key, value, message):
    import tomllib
    from importlib import resources

    raw = tomllib.loads(resources.files("exudyn_model.data").joinpath("paper_train.toml").read_text())
    raw["coupling"][key] = value
    with pytest.raises(ConfigError, match=message):
        parse_train(raw)


def test_bad_two_stage_inputs(train):
    with pytest.raises(ValueError, match="two-stage drive"):
        TwoStageSettings(drive="belt")
    with pytest.raises(ValueError, match="step"):
        TwoStageSettings(step=-1e-5)
    s = EngineTorqueSeries(2844.0, (0.0,), (0.0,), crankshaft="ffrf")
    with pytest.raises(ValueError, match="ffrf crankshaft"):
        build_train(train, ModelOptions(shafts="rigid", engine_model="multibody"), engine_series=s)


def test_case_script_with_the_multibody_engine(tmp_path, load_case):
    """cases/run_2000rpm.py --engine multibody: coupled baseline and the (two-stage) average
    variant run, the summary and metadata record the choice."""
    case = load_case("run_2000rpm")
    assert case.main(["--shafts", "rigid", "--engine", "multibody", "--coupling", "coupled", "--t-end", "0.01",
                      "--variants", "baseline,average_engine", "--out", str(tmp_path)]) == 0
    meta = json.loads((tmp_path / "baseline" / "metadata.json").read_text())
    assert meta["engine"]["engine_model"] == "multibody" and meta["engine"]["coupling"] == "coupled"
    assert meta["options"]["crankshaft"] == "rigid"
    avg = json.loads((tmp_path / "average_engine" / "metadata.json").read_text())["engine"]
    assert avg["coupling"] == "two-stage" and avg["torque_mode"] == "average"
    s = json.loads((tmp_path / "summary.json").read_text())
    assert abs(s["baseline"]["speed_ratio_error"]) < 1e-3
    assert (tmp_path / "fig15b_output_speed_engine.png").stat().st_size > 10_000


def test_the_two_stage_series_is_computed_once_and_loaded_bit_identical(train, monkeypatch):
    """engine.coupling.two_stage_series with the cache (fem.cache, kind "engine_series"): the second call
    for the same engine loads the first one's series without running the engine (bit-identical), and a
    change of anything the engine run reads (here the IMEP, the orders, the crankshaft model) is a new key."""
    import exudyn_model.engine.coupling as coupling
    from exudyn_model.config.params import apply_overrides
    import tomllib
    from importlib import resources

    settings = TwoStageSettings(step=2e-5)
    first = coupling.two_stage_series(train, "rigid", 24, settings)
    monkeypatch.setattr(coupling, "run_engine_alone", lambda *a, **k: pytest.fail("the engine ran again"))
    assert coupling.two_stage_series(load_train(), "rigid", 24, settings) == first
    raw = tomllib.loads(resources.files("exudyn_model.data").joinpath("paper_train.toml").read_text(encoding="utf-8"))
    apply_overrides(raw, {"engine.imep_MPa": 1.6})
    key = coupling.series_key(train, "rigid", 24, settings, False)
    assert coupling.series_key(parse_train(raw), "rigid", 24, settings, False) != key
    assert coupling.series_key(train, "rigid", 48, settings, False) != key
    assert coupling.series_key(train, "ffrf", 24, settings, False) != key
    assert coupling.series_key(train, "rigid", 24, settings, True) != key
