"""Tooth contact that separates (the default mesh law) against closed forms.

Model: a spur pair of the paper's geometry (z1 = 33, z2 = 26, m = 9 mm,
alpha = 20 deg) as two rigid gears on fixed centres (every coordinate but the
spin locked to ground), joined by the real connector ``add_gear_mesh`` with the
contact law (drive flank, free flight across the backlash, coast flank on the
mirrored line of action) and solved with the project's solver settings
(``simulate.exudyn_settings``: generalized-alpha, modified Newton). On fixed
centres the mesh is one degree of freedom, the flank approach delta with the
equivalent mass m_e = J1 J2 / (J1 rb2^2 + J2 rb1^2) (Kahraman & Singh 1990).

References:
* free flight: constant relative speed v across the free gap b - 2 w (the
  rounded ramps of both flanks start at p = -w): t = (b - 2 w) / v;
* one impact on the penalty spring, undamped: contact time pi sqrt(m_e / k);
* one impact with damping ratio zeta (Kelvin-Voigt with the no-tension clamp
  F >= 0: the contact ends when k p + c p' = 0, at omega_d t = pi - 2 asin(zeta)):
  contact time (pi - 2 asin zeta) / omega_d and restitution
  exp(-zeta (pi - 2 asin zeta) / sqrt(1 - zeta^2)); the textbook
  exp(-zeta pi / sqrt(1 - zeta^2)) belongs to a contact that ends at p = 0 and
  pulls at its end, 1 % lower at zeta = 0.07;
* energy: undamped rattling across the backlash, 100 impacts, no energy change;
* mesh-frequency excitation: the steady response of the same one-DOF law
  (m_e p'' + F(p, p') = F0 + m_e e_r W^2 sin(W t), e = e_r sin(W t) the mesh
  error) by harmonic balance (mean + first harmonic, Fourier integrals of the
  law by quadrature; the method of Comparin & Singh 1989 and Kahraman & Singh
  1990, whose published curves assume viscous damping also out of contact, so
  they are not this law's), with both branches of the jump.
"""
import math
import warnings

import numpy as np
import pytest

exu = pytest.importorskip("exudyn")
from exudyn.itemInterface import (MarkerNodeCoordinate, NodePointGround, NodeRigidBodyRxyz,  # noqa: E402
                                  ObjectConnectorCoordinate, ObjectRigidBody, SensorObject)

from exudyn_model.gears.law import (MeshGeometry, MeshLaw, contact_ramp, flank_force, iso_min_backlash,  # noqa: E402
                                    mesh_force)
from exudyn_model.gears.mesh import add_gear_mesh, add_mesh_sensors  # noqa: E402
from exudyn_model.mbs.solve import SolverSettings, exudyn_settings, quiet_allocation_check  # noqa: E402
from exudyn_model.physics.mesh_error import equivalent_mass  # noqa: E402

OV = exu.OutputVariableType
MODULE, Z1, Z2, ALPHA = 9e-3, 33, 26, math.radians(20.0)
RB1, RB2 = MODULE * Z1 / 2 * math.cos(ALPHA), MODULE * Z2 / 2 * math.cos(ALPHA)
A_CENTRE = MODULE * (Z1 + Z2) / 2
K = 1e9  # mesh stiffness [N/m]
W = 1e-6  # contact smoothing [m] (the default)
J1, J2 = 0.5, 0.4  # polar inertias [kg m^2]
M_E = equivalent_mass(J1, J2, RB1, RB2)
OMEGA_N = math.sqrt(K / M_E)


def gear_pair(law, w1=0.0, approach_rate=0.0, delta0=0.0, J=(J1, J2), torques=None):
    """Two gears on fixed centres, meshing through add_gear_mesh(law). Initial
    flank approach delta0 [m] (by the gear angle) and rate [m/s] on top of the
    pinion speed w1 [rad/s] (the gear turns at the matching speed). torques:
    (pinion, gear) torques about +z [N m]."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    w2 = (approach_rate - RB1 * w1) / RB2  # delta_dot = rb1 w1 + rb2 w2 (drive sense +1)
    nodes = []
    for x, J_, w, phi in ((0.0, J[0], w1, 0.0), (A_CENTRE, J[1], w2, delta0 / RB2)):
        n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[x, 0, 0, 0, 0, 0],
                                          initialCoordinates=[0, 0, 0, 0, 0, phi],
                                          initialVelocities=[0, 0, 0, 0, 0, w]))
        mbs.AddObject(ObjectRigidBody(nodeNumber=n, mass=10.0, inertia=[J_, J_, J_, 0, 0, 0]))
        for c in range(5):  # only the spin is free
            mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[
                ground, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=c))]))
        nodes.append(n)
    mesh = add_gear_mesh(mbs, nodes[0], nodes[1], law, MeshGeometry(RB1, RB2, ALPHA))
    sensors = add_mesh_sensors(mbs, mesh)
    sensors["rate"] = mbs.AddSensor(SensorObject(objectNumber=mesh.spring, outputVariableType=OV.Velocity,
                                                 storeInternal=True))
    if torques is not None:
        from exudyn.itemInterface import LoadTorqueVector, MarkerNodeRigid

        for n, T in zip(nodes, torques):
            mbs.AddLoad(LoadTorqueVector(markerNumber=mbs.AddMarker(MarkerNodeRigid(nodeNumber=n)),
                                         loadVector=[0, 0, T]))
    mbs.Assemble()
    return mbs, mesh, sensors


def solve(mbs, t_end, h, rho=0.8, write=None):
    """The project's solver settings (simulate.exudyn_settings), tighter Newton tolerances."""
    ss = exudyn_settings(SolverSettings(t_end=t_end, step=h, spectral_radius=rho, relative_tolerance=1e-8,
                                        absolute_tolerance=1e-6, output_step=write or h))
    with quiet_allocation_check():
        assert mbs.SolveDynamic(ss, autoAssemble=False)


def signals(mbs, sensors):
    out = {}
    for key in ("force", "force_coast", "deflection", "deflection_coast", "rate"):
        if key in sensors:
            d = np.asarray(mbs.GetSensorStoredData(sensors[key]), float)
            out["t"], out[key] = d[:, 0], d[:, 1]
    return out


def crossings(t, x, level=0.0):
    """Times where x crosses `level` (linear interpolation), with the sign of the slope."""
    s = x - level
    i = np.flatnonzero(np.sign(s[1:]) != np.sign(s[:-1]))
    i = i[(s[i] != 0) | (s[i + 1] != 0)]
    tc = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])
    return tc, np.sign(s[i + 1] - s[i])


# ------------------------------------------------------------------ the law --
def test_rounded_ramp_is_c1_exact_beyond_w_and_force_continuous():
    """R(p) = max(p, 0) rounded over |p| < w: value and slope continuous at
    p = +-w, R = p for p >= w, max deviation w/4 at p = 0; the flank force has
    no jump at impact (the plain Kelvin-Voigt law jumps by c p')."""
    for p in (-W, W):
        lo, hi = contact_ramp(np.array([p - 1e-12, p + 1e-12]), W)
        assert abs(lo[1] - lo[0]) < 1e-11 and abs(hi[1] - hi[0]) < 1e-6
    p = np.linspace(W, 50 * W, 7)
    np.testing.assert_allclose(contact_ramp(p, W)[0], p, rtol=1e-14)
    assert contact_ramp(0.0, W)[0] == pytest.approx(W / 4, rel=1e-12)
    assert np.all(contact_ramp(np.array([-2 * W, -W]), W)[0] == 0.0)
    c, v = 2e4, 1.0  # approach at 1 m/s
    p = np.array([-W - 1e-12, -W + 1e-12])
    assert np.ptp(flank_force(K, c, W, p, v)) < 1e-5 * c * v  # continuous
    assert np.ptp(flank_force(K, c, 0.0, np.array([-1e-12, 1e-12]), v)) == pytest.approx(c * v, rel=1e-6)
    assert np.all(flank_force(K, c, W, np.array([2 * W, 5e-5]), -1e3) == 0.0)  # no tension


def test_symbolic_connector_law_equals_the_reference_function():
    """The C++ (symbolic) law of both flanks in the connector equals
    mesh_law.flank_force at sample states spanning free flight, the rounded
    zones, contact and the no-tension clamp (1e-9 relative)."""
    b, c = 1e-4, 2e4
    law = MeshLaw(k0=K, z_pinion=Z1, damping=c, contact_loss=True, backlash=b, contact_smoothing=W)
    mbs, mesh, _ = gear_pair(law)
    sd = mbs.systemData
    C = exu.ConfigurationType.Current
    q, v = np.array(sd.GetODE2Coordinates(C)), np.array(sd.GetODE2Coordinates_t(C))
    checked = 0
    for spring, aux, off in ((mesh.spring, mesh.aux_nodes, 0.0), (mesh.coast_spring, mesh.coast_aux_nodes, b)):
        i1, i2 = (mbs.GetNodeODE2Index(n) for n in aux)
        for p in (-3 * W, -0.5 * W, 0.0, 0.7 * W, 1.5 * W, 4e-5):
            for pd in (-2.0, -0.01, 0.0, 0.3):
                qq, vv = q.copy(), v.copy()
                qq[i1], qq[i2], vv[i1], vv[i2] = p + off, 0.0, pd, 0.0
                sd.SetODE2Coordinates(qq, C)
                sd.SetODE2Coordinates_t(vv, C)
                F = float(mbs.GetObjectOutput(spring, OV.Force, configuration=C))
                ref = float(flank_force(K, c, W, p, pd))
                assert F == pytest.approx(ref, rel=1e-9, abs=1e-6), (spring, p, pd)
                checked += ref > 0
    assert checked >= 10


def test_mesh_force_of_rigid_centres_has_both_flanks():
    """mesh_force (torsional, rigid centres): drive flank for delta - e > 0,
    zero inside the backlash, minus the coast-flank force beyond it."""
    b = 3e-4
    law = MeshLaw(k0=K, z_pinion=Z1, contact_loss=True, backlash=b)
    assert mesh_force(law, 2e-5, 0.0, 0.0, 0.0) == pytest.approx(K * 2e-5, rel=1e-12)
    assert mesh_force(law, -b / 2, 0.0, 0.0, 0.0) == 0.0
    assert mesh_force(law, -b - 2e-5, 0.0, 0.0, 0.0) == pytest.approx(-K * 2e-5, rel=1e-12)


def test_iso_minimum_backlash_for_the_paper_pairs():
    """ISO/TR 10064-2: 2/3 (0.06 + 0.0005 a + 0.03 m) mm: 0.3085 mm for a = 265.5 mm, m = 9 mm."""
    assert iso_min_backlash(0.2655, 9e-3) == pytest.approx(2 / 3 * (0.06 + 0.13275 + 0.27) * 1e-3, rel=1e-12)


# ------------------------------------------------------------- closed forms --
def test_free_flight_across_the_backlash():
    """Released at the drive flank's edge (p = -w, no force) moving away at
    v = 0.2 m/s: no force in flight, constant rate, and the coast flank
    engages after (b - 2 w) / v (to 0.1 %)."""
    b, v, h = 1e-4, 0.2, 1e-6
    law = MeshLaw(k0=K, z_pinion=Z1, damping=2e4, contact_loss=True, backlash=b)
    mbs, mesh, sensors = gear_pair(law, w1=50.0, approach_rate=-v, delta0=-W)
    t_ref = (b - 2 * W) / v
    solve(mbs, 1.2 * t_ref, h)
    s = signals(mbs, sensors)
    flight = s["t"] < t_ref - h
    assert np.all(s["force"][flight] == 0.0) and np.all(s["force_coast"][flight] == 0.0)
    np.testing.assert_allclose(s["rate"][flight], -v, rtol=1e-9)
    t_first = s["t"][np.argmax(s["force_coast"] > 0)]  # first sample with a coast-flank force
    t_hit = crossings(s["t"], s["deflection_coast"] - b, -W)[0][0]  # its penetration reaches -w
    assert t_first - h <= t_hit <= t_first
    assert t_hit == pytest.approx(t_ref, rel=1e-3)
    assert s["force_coast"].max() > 1e3  # it did impact


def test_skipped_coast_writes_leave_the_flight_and_the_coast_impact_bit_identical(monkeypatch):
    """The per-step update skips the coast flank's writes while it is open by more than
    w + 2 e_r + COAST_SKIP_MARGIN (gears.step_update.MeshStepUpdate.coast_far_open): released from the drive
    flank across a 100 um backlash (with a mesh error, so the update runs), the run that skips equals the
    run that always writes, sample for sample, through the coast-flank impact; and it did skip."""
    from exudyn_model.gears import step_update

    b, v, h = 1e-4, 0.2, 1e-6
    law = MeshLaw(k0=K, z_pinion=Z1, damping=2e4, contact_loss=True, backlash=b, error_amplitude=2e-6)
    t_ref = (b - 2 * W) / v
    real = step_update.MeshStepUpdate.coast_far_open
    out, skipped = {}, []

    def counting(self, mbs, h_, e):
        r = real(self, mbs, h_, e)
        skipped.append(r)
        return r

    for variant, fn in (("skip", counting), ("always", lambda self, mbs, h_, e: False)):
        monkeypatch.setattr(step_update.MeshStepUpdate, "coast_far_open", fn)
        mbs, mesh, sensors = gear_pair(law, w1=50.0, approach_rate=-v, delta0=-W)
        solve(mbs, 1.2 * t_ref, h)
        out[variant] = signals(mbs, sensors)
    for key, x in out["skip"].items():
        np.testing.assert_array_equal(x, out["always"][key], err_msg=key)
    assert out["skip"]["force_coast"].max() > 1e3  # the coast flank did impact
    assert 0.3 < np.mean(skipped) < 1.0  # skipped in the first part of the flight, written near the coast flank


@pytest.mark.parametrize("zeta", [0.0, 0.07])
def test_single_impact_duration_and_restitution(zeta):
    """An impact at v = 0.9 m/s on the drive flank (largest penetration
    v / omega_n = 1e-4 m = 100 w): contact time (p > 0 to F = 0; for zeta = 0
    pi sqrt(m_e / k)) and restitution against the closed forms of the module
    docstring (0.3 % and 0.1 %; measured 1.5e-6 / 7.7e-4 and 1e-7 / 5e-6)."""
    v, h = 0.9, 5e-7
    c = 2 * zeta * math.sqrt(K * M_E)
    law = MeshLaw(k0=K, z_pinion=Z1, damping=c, contact_loss=True, backlash=5e-4)
    mbs, mesh, sensors = gear_pair(law, w1=50.0, approach_rate=v, delta0=-5 * W)
    wd = OMEGA_N * math.sqrt(1 - zeta**2)
    phase = math.pi - 2 * math.asin(zeta)
    t_contact, e_ref = phase / wd, math.exp(-zeta * phase / math.sqrt(1 - zeta**2))
    solve(mbs, 1.5 * t_contact, h)
    s = signals(mbs, sensors)
    t0 = crossings(s["t"], s["deflection"])[0][0]  # p = 0 on the way in (rate > 0)
    on = s["force"] > 0
    i_end = np.flatnonzero(on[:-1] & ~on[1:])[0]
    t1 = s["t"][i_end] + h * s["force"][i_end] / (s["force"][i_end] - s["force"][i_end + 1] + 1e-300)
    if zeta == 0.0:  # elastic: the contact ends at p = 0 (the rounded zone is symmetric in time)
        t1 = crossings(s["t"], s["deflection"])[0][1]
    assert t1 - t0 == pytest.approx(t_contact, rel=3e-3)
    e = -s["rate"][-1] / v
    assert e == pytest.approx(e_ref, rel=1e-3)
    if zeta > 0:  # the textbook formula (contact to p = 0, pulling at its end) is 1 % off: the test sees it
        assert abs(e / math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)) - 1) > 5e-3


def test_energy_is_conserved_over_100_undamped_impacts():
    """No damping, no load: the gears rattle across a 100 um backlash,
    alternately on the drive and the coast flank; after 100 impacts the
    flight speed (kinetic energy of the relative motion) is unchanged
    (energy to 0.1 %; generalized-alpha rho = 0.8 at h = 2 us, 180 steps per
    contact)."""
    b, v, h = 1e-4, 0.9, 2e-6
    law = MeshLaw(k0=K, z_pinion=Z1, contact_loss=True, backlash=b)
    mbs, mesh, sensors = gear_pair(law, w1=50.0, approach_rate=v, delta0=-5 * W)
    period = 2 * (math.pi / OMEGA_N + (b - 2 * W) / v)  # two impacts
    solve(mbs, 50.5 * period, h, write=h)
    s = signals(mbs, sensors)
    free = (s["force"] == 0) & (s["force_coast"] == 0)
    starts = np.flatnonzero(~free[:-1] & free[1:]) + 1  # flights after each impact
    assert len(starts) >= 100
    speeds = np.abs(s["rate"][starts[:100] + 2])
    energy = (speeds / v) ** 2
    assert np.max(np.abs(energy - 1)) < 1e-3, np.max(np.abs(energy - 1))


# ------------------------------------------------- mesh-frequency excitation --
HB = dict(zeta=0.05, F0=2e4, e_r=6e-6, b=2e-5)  # static penetration F0/k = 20 um, backlash 20 um
J_DRIVER = 1e3  # the pinion: a (nearly) constant-speed driver; the gear is the degree of freedom
N_HB = 2048  # quadrature points of the Fourier integrals


def _hb_residual(X, Om, m, c, F0, e_r, b):
    """Harmonic balance of m p'' + F(p, p') = F0 + m e_r Om^2 sin(Om t) for
    p = pm + a cos + b sin (X in um), residuals in units of F0."""
    th = 2 * np.pi * np.arange(N_HB) / N_HB
    C, S = np.cos(th), np.sin(th)
    pm, a, bs = np.asarray(X) * 1e-6
    p, pd = pm + a * C + bs * S, Om * (-a * S + bs * C)
    f = flank_force(K, c, W, p, pd) - flank_force(K, c, W, -p - b, -pd)  # rigid centres: coast approach = -delta
    return np.array([f.mean() - F0, 2 * (f * C).mean() - m * Om**2 * a,
                     2 * (f * S).mean() - m * Om**2 * bs - m * e_r * Om**2]) / F0


def harmonic_balance(ratios, m, c, F0, e_r, b):
    """Natural continuation over Om / omega_n = ratios (from the linear solution at
    the first): {ratio: (pm, a, b) [m]}, up to where the branch ends (a fold)."""
    from scipy.optimize import fsolve

    wn = math.sqrt(K / m)
    z = m * e_r * (ratios[0] * wn) ** 2 / (K - m * (ratios[0] * wn) ** 2 + 1j * c * ratios[0] * wn)
    X, out = np.array([F0 / K, z.imag, z.real]) * 1e6, {}
    for r in ratios:
        with warnings.catch_warnings():  # "not making good progress" near xtol: the residual is checked below
            warnings.simplefilter("ignore", RuntimeWarning)
            sol = fsolve(_hb_residual, X, args=(r * wn, m, c, F0, e_r, b), xtol=1e-13)
        if np.max(np.abs(_hb_residual(sol, r * wn, m, c, F0, e_r, b))) > 1e-9:
            break
        X = sol
        out[round(float(r), 4)] = sol * 1e-6
    return out


def _driven_pair_response(ratio, X, periods=80, measured=20, steps_per_period=128):
    """Steady response of the driven pair (real connector, gear-mesh error
    e = e_r sin(z1 theta1)) started on the harmonic-balance state X: mean and
    first harmonic of p = delta - e over the last `measured` periods, and the
    shares of drive-flank separation and coast-flank contact."""
    m = equivalent_mass(J_DRIVER, J2, RB1, RB2)
    Om = ratio * math.sqrt(K / m)
    c = 2 * HB["zeta"] * math.sqrt(K * m)
    law = MeshLaw(k0=K, z_pinion=Z1, error_amplitude=HB["e_r"], damping=c, contact_loss=True, backlash=HB["b"],
                  contact_smoothing=W)
    pm, a, bs = X
    mbs, mesh, sensors = gear_pair(law, w1=Om / Z1, approach_rate=Om * bs + HB["e_r"] * Om, delta0=pm + a,
                                   J=(J_DRIVER, J2), torques=(HB["F0"] * RB1, HB["F0"] * RB2))
    T = 2 * math.pi / Om
    h = T / steps_per_period
    solve(mbs, periods * T, h)
    s = signals(mbs, sensors)
    keep = slice(len(s["t"]) - 1 - measured * steps_per_period, len(s["t"]) - 1)
    t = s["t"][keep]
    p = s["deflection"][keep] - HB["e_r"] * np.sin(Om * t)
    return dict(mean=p.mean(), amplitude=math.hypot(2 * np.mean(p * np.cos(Om * t)), 2 * np.mean(p * np.sin(Om * t))),
                separated=np.mean((s["force"][keep] == 0) & (s["force_coast"][keep] == 0)),
                coast=np.mean(s["force_coast"][keep] > 0))


def test_frequency_response_with_the_jump_against_harmonic_balance():
    """Mesh-error excitation e_r = 6 um against a 20 um static penetration
    (zeta = 0.05 in contact, backlash 20 um): the contact loss softens the
    mesh, the resonance leans to lower frequencies and at 0.86 omega_n two
    steady responses coexist (the jump): the lower one in permanent contact
    (first-harmonic amplitude 16.2 um), the upper one with separation and
    double-sided (coast-flank) impacts (54.0 um). Both, and the single-sided
    impacting response at omega_n (31.3 um), against the harmonic-balance
    solution of the same one-DOF law: first-harmonic amplitude within 3 %, mean
    within 3 % of the static penetration (measured 1.9 % and 0.9 % on the
    impacting branches: the truncation of the harmonic balance; 0.2 % in
    permanent contact)."""
    m = equivalent_mass(J_DRIVER, J2, RB1, RB2)
    c = 2 * HB["zeta"] * math.sqrt(K * m)
    args = (m, c, HB["F0"], HB["e_r"], HB["b"])
    lower = harmonic_balance(np.round(np.arange(0.6, 0.8601, 0.005), 4), *args)  # sweep up: stays in contact
    upper = harmonic_balance(np.round(np.arange(1.2, 0.8599, -0.005), 4), *args)  # sweep down: the impacting branch
    assert max(upper) > 1.0 and min(upper) <= 0.86 and max(lower) >= 0.86
    p0 = HB["F0"] / K
    cases = {"lower 0.86": (0.86, lower[0.86]), "upper 0.86": (0.86, upper[0.86]), "upper 1.0": (1.0, upper[1.0])}
    res = {}
    for name, (ratio, X) in cases.items():
        r = _driven_pair_response(ratio, X)
        res[name] = r
        A_hb = math.hypot(X[1], X[2])
        assert r["amplitude"] == pytest.approx(A_hb, rel=0.03), (name, r["amplitude"], A_hb)
        assert abs(r["mean"] - X[0]) < 0.03 * p0, (name, r["mean"], X[0])
    assert res["upper 0.86"]["amplitude"] > 3 * res["lower 0.86"]["amplitude"]  # the jump
    assert res["lower 0.86"]["separated"] == 0.0 and res["lower 0.86"]["coast"] == 0.0
    assert res["upper 0.86"]["separated"] > 0.1 and res["upper 0.86"]["coast"] > 0.1  # double-sided impacts
    assert res["upper 1.0"]["separated"] > 0.1 and res["upper 1.0"]["coast"] == 0.0  # single-sided impacts


# ----------------------------------------------------------- the default train --
def _train_run(t_end, step=1e-5, **options):
    from exudyn_model.report.analysis import summary
    from exudyn_model.config.params import load_train
    from exudyn_model.system.simulate import run
    from exudyn_model.system.options import ModelOptions
    from exudyn_model.system.build import build_train

    r = run(build_train(load_train(), ModelOptions(**options)), SolverSettings(t_end=t_end, step=step,
                                                                               output_step=2e-5), progress=False)
    return r, summary(r)


def test_default_train_separates_impacts_and_converges_in_the_step():
    """The default case (rotor shafts, dynamic engine behind its inertia and the coupling,
    contact law, 7GJ backlash) over 0.05 s from the static preload: the run completes at
    h = 1e-5 s, no flank pulls (both flank forces >= 0), the teeth of pair 2 separate (its
    mesh error; reported share > 10 %; pair 1, driven through the engine inertia, stays in
    contact) and halving the step changes the RMS mesh force by < 2 % (docs/gear_mesh.md)."""
    runs = {h: _train_run(0.05, step=h) for h in (1e-5, 5e-6)}
    for h, (r, s) in runs.items():
        assert r.completed, r.message
        for pair, v in s["mesh"].items():
            assert r[f"mesh:{pair}:force"].min() >= 0.0 and r[f"mesh:{pair}:force_coast"].min() >= 0.0
        assert s["mesh"]["pair2"]["fraction_separated"] > 0.1, (h, s["mesh"]["pair2"])
        # the backlash of "7GJ" (GB 10095-88), the mean of E_s = -6 f_pt .. -10 f_pt on both gears
        assert r.meta["mesh_backlash_m"]["pair1"] == pytest.approx(0.2481e-3, rel=1e-3)
    s1, s2 = runs[1e-5][1], runs[5e-6][1]
    for pair in s1["mesh"]:
        assert s2["mesh"][pair]["rms_N"] == pytest.approx(s1["mesh"][pair]["rms_N"], rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("scale", [1.0, 2.0])
def test_full_default_run_survives_the_contact(scale):
    """The whole default run (0.5 s at h = 1e-5 s), also with twice the mesh
    error: it runs to the end, the flanks separate and impact (~25 s each)."""
    r, s = _train_run(0.5, mesh_error_scale=scale)
    assert r.completed, r.message
    assert r.meta["newton"]["steps"] == 50000
    for pair, v in s["mesh"].items():
        assert v["fraction_separated"] > 0.1 and v["impacts_per_s"] > 100 and v["min_drive_N"] >= 0.0
