"""The power-train system model (rigid shafts: fast) against independent references.

References: kinematics of rigid gear teeth (speed ratio = product of tooth
ratios); Newton's third law / static equilibrium (mean bearing forces balance
the mean mesh forces); energy conservation (input power = output power +
power absorbed by the meshes + change of kinetic energy); the mesh
frequencies z n / 60 (1100 Hz, 1565.4 Hz); the engine's firing order
frequency 4 x 2000/60 = 133.3 Hz (order 4); time-step convergence of generalized-alpha.
"""
import math

import numpy as np
import pytest

from exudyn_model.report.analysis import amplitude_at, amplitude_spectrum
from exudyn_model.config.params import load_train
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.system.simulate import run
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.build import build_train

T_END = 0.1


@pytest.fixture(scope="module")
def train():
    return load_train()


@pytest.fixture(scope="module")
def base(train):
    return run(build_train(train, ModelOptions(shafts="rigid")), SolverSettings(t_end=T_END), progress=False)


@pytest.fixture(scope="module")
def average(train):
    return run(build_train(train, ModelOptions(shafts="rigid", engine="average")), SolverSettings(t_end=T_END),
               progress=False)


def test_speed_ratio_equals_tooth_ratios(base, train):
    """Rigid teeth: mean output / input speed = (33/26)(37/21), up to what the flank approach of each
    pair changes over the window. On rigid shafts, s (rb_p dphi_p + rb_g dphi_g) = d delta - n . d(u_p - u_g)
    for a pair (delta: mesh:<pair>:deflection, u: the gear centres, |n| = 1), so the window's ratio is off
    the tooth ratio by at most sum (|d delta| + |d(u_p - u_g)|) / (rb_gear |d phi_gear|) (+ 2e-5 for the
    sampled means). The teeth rattle across the
    backlash (docs/gear_mesh.md), so that term is up to ~1e-4 and differs between runs that agree to the
    Newton tolerance (the rattling train is sensitive to its start): the identity, not a fixed 1e-4, is the
    check."""
    from exudyn_model.config import parts as tp

    m = base.window()
    w_in, w_out = base["omega:G33"][m].mean(), base["omega:G21"][m].mean()
    span = base.t[m][-1] - base.t[m][0]
    slack = 0.0
    for pair, pinion, gear in (("pair1", "G33", "G26"), ("pair2", "G37", "G21")):
        d = base[f"mesh:{pair}:deflection"][m]
        du = [base[f"gear:{pinion}:u{c}"][m] - base[f"gear:{gear}:u{c}"][m] for c in "xy"]
        change = abs(d[-1] - d[0]) + math.hypot(du[0][-1] - du[0][0], du[1][-1] - du[1][0])
        rb_gear = tp.gear_pair(train, pair).gear.base_radius
        slack += change / (rb_gear * abs(base[f"omega:{gear}"][m].mean()) * span)
    assert abs(abs(w_out / w_in) / ((33 / 26) * (37 / 21)) - 1) <= slack + 2e-5
    assert slack < 1e-3  # the flank approach stays within the backlash: no slip of the train
    assert base.completed


def test_mean_bearing_forces_balance_mean_mesh_forces(base, shaft_force_balance):
    """Per shaft: sum of mean bearing loads = sum of mean mesh forces on its gears (1 %)."""
    balance = shaft_force_balance(base)
    assert set(balance) == {"input", "intermediate", "output"}
    for shaft, (Fb, Fg) in balance.items():
        assert np.linalg.norm(Fb - Fg) < 0.01 * np.linalg.norm(Fg), shaft


@pytest.mark.parametrize("shafts", ["rotor", "rigid"])
def test_rigid_supports_report_the_load_on_the_bearing(train, shaft_force_balance, shafts):
    """Rigid supports (paper Fig. 16 b; ideal joints under flexible shafts, stiff springs under
    rigid ones): per shaft, the bearing loads balance the mesh forces with the same sign
    convention as the flexible bearings (Newton's third law, 1 %). The joints' force sign was
    reversed before (the per-shaft sums came out mirrored)."""
    r = run(build_train(train, ModelOptions(shafts=shafts, bearing_flexibility=False, engine="average")),
            SolverSettings(t_end=T_END), progress=False)
    for shaft, (Fb, Fg) in shaft_force_balance(r).items():
        assert np.linalg.norm(Fb - Fg) < 0.01 * np.linalg.norm(Fg), shaft


def test_power_balance(base):
    """P_engine = P_road + P_meshes + dE_kin/dt, averaged over the steady window (1 %)."""
    m = base.window()
    t = base.t[m]
    meta = base.meta
    op = meta["operating_point"]
    w = {s: None for s in meta["shaft_polar_inertia_kgm2"]}
    J = dict(meta["shaft_polar_inertia_kgm2"])
    for g, s in meta["gear_shaft"].items():
        J[s] += meta["gear_polar_inertia_kgm2"][g]
        w[s] = base[f"omega:{g}"][m]
    P_in = np.mean(base["engine:torque"][m] * np.abs(w["input"]))
    P_out = op["output_torque_Nm"] * np.mean(np.abs(w["output"]))
    P_mesh = 0.0
    for pair in meta["pairs"]:
        for flank in ("", "_coast"):  # drive flank and, with the contact law, the coast flank
            if f"mesh:{pair}:force{flank}" in base.signals:
                d = base[f"mesh:{pair}:deflection{flank}"][m]
                P_mesh += np.mean(base[f"mesh:{pair}:force{flank}"][m] * np.gradient(d, t))
    E = sum(0.5 * J[s] * w[s] ** 2 for s in J)
    dE = (E[-1] - E[0]) / (t[-1] - t[0])
    assert P_in == pytest.approx(P_out + P_mesh + dE, rel=0.01)
    assert P_in == pytest.approx(op["engine_torque_Nm"] * op["engine_speed_rad_s"], rel=0.05)


@pytest.fixture(scope="module")
def linear(train):
    return run(build_train(train, ModelOptions(shafts="rigid", mesh_law="linear")), SolverSettings(t_end=T_END),
               progress=False)


def test_support_force_spectrum_peaks_at_mesh_frequencies(linear):
    """With the linear mesh law of Eq. 9 (the paper's model; with the default contact law the
    impacts of the separating teeth spread the lines into a broadband spectrum)."""
    m = linear.window()
    f, a = amplitude_spectrum(linear.t[m], linear["bearing:B4:Fy"][m])
    df = f[1] - f[0]
    for fm in (33 * 2000 / 60, 37 * 2000 * 33 / 26 / 60):
        fp, ap = amplitude_at(f, a, fm, half_width_bins=1)
        assert abs(fp - fm) <= df
        k = int(round(fp / df))
        # a true local maximum, well above the spectrum around it
        assert ap >= a[k - 1] and ap >= a[k + 1]
        assert ap > 10 * np.median(a[(f > fm - 150) & (f < fm + 150)])


@pytest.fixture(scope="module")
def linear_average(train):
    return run(build_train(train, ModelOptions(shafts="rigid", engine="average", mesh_law="linear")),
               SolverSettings(t_end=T_END), progress=False)


def test_engine_orders_only_with_dynamic_torque(linear, linear_average):
    """With the linear mesh law of Eq. 9 (the impacts of the contact law put broadband content
    into every bin, also at the engine orders)."""
    f_order = 4 * 2000 / 60  # engine order 4 (firing frequency of the 4-stroke V8), 133.3 Hz
    amps = {}
    for name, r in (("dynamic", linear), ("average", linear_average)):
        m = r.window()
        f, a = amplitude_spectrum(r.t[m], r["bearing:B4:Fy"][m])
        amps[name] = amplitude_at(f, a, f_order)[1]
    assert amps["dynamic"] > 20 * amps["average"]


@pytest.mark.parametrize("shafts", ["rigid", "rotor"])
def test_time_step_convergence(train, shafts):
    """Halving the step changes the RMS mesh force by < 2 % (both pairs; rigid and
    the default flexible rotor shafts)."""
    rms = []
    for h in (1e-5, 5e-6):
        r = run(build_train(train, ModelOptions(shafts=shafts, engine="average")),
                SolverSettings(t_end=0.02, step=h, output_step=2e-5), progress=False)
        rms.append([np.sqrt(np.mean(r[f"mesh:{p}:force"][r.window()] ** 2)) for p in ("pair1", "pair2")])
    np.testing.assert_array_less(np.abs(np.array(rms[1]) / np.array(rms[0]) - 1), 0.02)


def test_step_too_large_for_the_mesh_frequency(train):
    model = build_train(train, ModelOptions(shafts="rigid"))
    with pytest.raises(ValueError, match="steps per period"):
        run(model, SolverSettings(t_end=0.01, step=5e-5, output_step=5e-5), progress=False)


def test_diverging_solve_keeps_results_and_says_where(train):
    """A load that turns NaN at t = 2 ms makes Newton fail: the run reports
    where it stopped and keeps the samples up to there."""
    from exudyn_model.mbs.stepping import step_updater

    model = build_train(train, ModelOptions(shafts="rigid", engine="average"))
    eng = model.engine.governor

    def poison(mbs, t_end, h):
        if 2e-3 < t_end and h < 1e-3:  # dynamic steps only (the static preload passes h = 1)
            mbs.SetLoadParameter(eng.load, "loadVector", [0.0, 0.0, math.nan])

    step_updater(model.mbs).add(poison)
    r = run(model, SolverSettings(t_end=0.01), progress=False)
    assert not r.completed
    assert "t = " in r.message
    assert 1.9e-3 <= r.stopped_at <= 2.2e-3
    assert r.t[-1] <= r.stopped_at + 1e-9 and r.t[-1] > 1.5e-3
    assert np.all(np.isfinite(r["mesh:pair1:force"][r.t < 1.9e-3]))
    # the runaway samples after the NaN load are flagged: sane up to the poisoning at most
    assert 1.5e-3 < r.meta["sane_until_s"] <= 2.0e-3 + 1e-9
    assert r.status == "failed"


def test_run_without_preload_releases_the_spin_lock(train):
    """run(preload=False) starts from the unloaded state with the torques applied at t = 0.
    The input-spin lock belongs to the static preload only; left active, it held the input
    gear's angle and the input speed fell from 209 rad/s to 0 within 5 ms. Reference: with the
    lock released the train keeps turning near its steady speed (the sudden torques excite the
    38 Hz drive-line mode, a few per cent of speed at most within 5 ms)."""
    model = build_train(train, ModelOptions(shafts="rigid", engine="average"))
    r = run(model, SolverSettings(t_end=0.005), progress=False, preload=False)
    assert r.completed
    w_nom = r.meta["operating_point"]["engine_speed_rad_s"]
    w_in = np.abs(r[f"omega:{r.meta['input_gear']}"])
    assert np.all(np.abs(w_in / w_nom - 1) < 0.05)
    assert not model.mbs.GetObjectParameter(model.spin_lock, "activeConnector")


def test_static_preload_is_the_equilibrium_of_the_start_laws(train):
    """Reference: statics of the intermediate shaft (no other torque on it): the mesh
    forces after the preload satisfy F1 rb(G26) = F2 rb(G37) (1e-6), with the per-step
    mesh laws (TVMS and mesh error on) evaluated at the preloaded state - the state the
    dynamic run starts from. (With a single static solve the laws were evaluated at the
    pre-static angles and pair 2 started 26 % off this balance.)"""
    from exudyn_model.system.simulate import static_preload

    model = build_train(train, ModelOptions(shafts="rigid"))
    mbs = model.mbs
    mbs.Assemble()
    static_preload(model, SolverSettings(t_end=0.01))
    F = {name: float(mbs.GetSensorValues(m.sensors["force"])) for name, m in model.meshes.items()}
    g1, g2 = model.meshes["pair1"].geometry, model.meshes["pair2"].geometry
    assert F["pair1"] * g1.base_radius_gear == pytest.approx(F["pair2"] * g2.base_radius_pinion, rel=1e-6)


def test_contact_loss_train_starts_from_the_loaded_equilibrium(train):
    """With contact loss the unloaded start has open flanks (no mesh stiffness): the
    static preload solves with the linear law and switches the contact law back on.
    References: the same torque balance of the intermediate shaft as above at t = 0
    (the loaded flanks are closed, where both laws agree) and F >= 0 over the run
    (the law itself)."""
    model = build_train(train, ModelOptions(shafts="rigid", contact_loss=True))
    r = run(model, SolverSettings(t_end=0.005), progress=False)
    assert r.completed
    g1, g2 = model.meshes["pair1"].geometry, model.meshes["pair2"].geometry
    F1, F2 = r["mesh:pair1:force"], r["mesh:pair2:force"]
    assert F1[0] * g1.base_radius_gear == pytest.approx(F2[0] * g2.base_radius_pinion, rel=1e-3)
    assert F1.min() >= 0.0 and F2.min() >= 0.0
    assert F1.max() > 2 * F1[0]  # the run is dynamic (the start transient), not a copy of the statics
