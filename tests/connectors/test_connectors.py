"""Gear-mesh and bearing connectors (exudyn_model.mbs.stepping) on rigid bodies.

Model: paper gear pair 1 (z1 = 33, z2 = 26, m = 9 mm, alpha = 20 deg, Table 1),
rigid spur gears (NodeRigidBodyRxyz) on rigid shafts (ObjectRigidBody, Euler
parameters, like exudyn_model.shafts.body' rigid kind) through ideal hubs, each
shaft on two ball bearings (one locating). Independent references: statics
of a spur pair (F_t = T / r_1, F = F_t / cos(alpha), Shigley's Mechanical
Engineering Design, 10th ed., Sec. 13-14), the 1-DOF torsional gear-pair
model (Kahraman & Singh 1990: m_e = J1 J2 / (J1 rb2^2 + J2 rb1^2)), the mesh
frequency f_m = z1 n / 60, Hooke's law for the bearing, and a per-Newton-
iteration Python evaluation of the same force law.
"""
import dataclasses
import math

import numpy as np
import pytest

exu = pytest.importorskip("exudyn")
from exudyn.itemInterface import (LoadForceVector, LoadTorqueVector, MarkerBodyPosition,  # noqa: E402
                                  MarkerBodyRigid, MarkerNodeCoordinate, MassPoint, NodePoint,
                                  ObjectConnectorCoordinate, NodeRigidBodyRxyz,
                                  ObjectRigidBody)

from exudyn.utilities import InertiaCylinder  # noqa: E402

from exudyn_model.bearings.base import add_bearing_sensor, support_force, support_force_now  # noqa: E402
from exudyn_model.bearings.connector import add_bearing  # noqa: E402
from exudyn_model.bearings.law import BearingLaw, ripple_factor  # noqa: E402
from exudyn_model.gears.hub import add_gear_hub  # noqa: E402
from exudyn_model.gears.law import MeshGeometry, MeshLaw, damping_from_ratio, mesh_force, mesh_stiffness  # noqa: E402
from exudyn_model.gears.mesh import add_gear_mesh, add_mesh_sensors, mesh_results  # noqa: E402
from exudyn_model.mbs.stepping import SpinReader, step_updater  # noqa: E402
from exudyn_model.physics.gear_pair import line_of_action  # noqa: E402
from exudyn_model.physics.mesh_error import equivalent_mass  # noqa: E402

OV = exu.OutputVariableType
RHO, BW = 7850.0, 0.05
MODULE, Z1, Z2, ALPHA = 9e-3, 33, 26, math.radians(20.0)
R1, R2 = MODULE * Z1 / 2, MODULE * Z2 / 2
RB1, RB2 = R1 * math.cos(ALPHA), R2 * math.cos(ALPHA)
A_CENTER = R1 + R2
W_2000 = 2000.0 * 2.0 * math.pi / 60.0
R_SHAFT, L_SHAFT, Z_BEAR = 0.03, 0.3, 0.1


def disc_J(r, b):
    """Polar moment of inertia of a solid steel disc, m r^2 / 2 [kg m^2]."""
    return 0.5 * RHO * math.pi * r * r * b * r * r


J1 = disc_J(R1, BW) + disc_J(R_SHAFT, L_SHAFT)
J2 = disc_J(R2, BW) + disc_J(R_SHAFT, L_SHAFT)
M_E = equivalent_mass(J1, J2, RB1, RB2)


def settings(t_end, h=1e-5, rho=0.8):
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime, ti.numberOfSteps = t_end, int(round(t_end / h))
    ti.newton.relativeTolerance, ti.newton.absoluteTolerance = 1e-7, 1e-6
    ti.generalizedAlpha.spectralRadius = rho
    ti.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = h
    ss.show.computationTime = False
    ss.show.statistics = False
    return ss


def static_settings():
    ss = exu.SimulationSettings()
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.newton.relativeTolerance = 1e-10
    ss.staticSolver.newton.absoluteTolerance = 1e-6
    ss.solution.file.write = False
    return ss


def build_pair(law, method="step", bearing=None, torque=0.0, speed=W_2000, sense=1,
               center_angle=0.0, lock_gear=False, load_torque=True):
    """Two rigid shafts + gears on two bearings each; pinion torque `torque`
    (about +z, times sense), load torque on the gear balancing it (if
    load_torque); lock_gear adds a (releasable) lock of the gear rotation."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    if bearing is None:
        c_b = damping_from_ratio(5e8, 10.0, 0.1)
        bearing = dict(kxx=5e8, kyy=5e8, cxx=c_b, cyy=c_b)
    c = np.array([math.cos(center_angle), math.sin(center_angle), 0.0])
    out = {"SC": SC, "mbs": mbs, "bearings": [[], []]}
    ratio = Z1 / Z2
    for i, (pos, r, w) in enumerate(((np.zeros(3), R1, sense * speed),
                                     (A_CENTER * c, R2, -sense * speed * ratio))):
        g = mbs.CreateRigidBody(inertia=InertiaCylinder(RHO, BW, r, axis=2),
                                referencePosition=list(pos), initialAngularVelocity=[0, 0, w],
                                nodeType=exu.NodeType.RotationRxyz, returnDict=True)
        sh = mbs.CreateRigidBody(inertia=InertiaCylinder(RHO, L_SHAFT, R_SHAFT, axis=2),
                                 referencePosition=list(pos), initialAngularVelocity=[0, 0, w],
                                 nodeType=exu.NodeType.RotationEulerParameters, returnDict=True)
        mg = mbs.AddMarker(MarkerBodyRigid(bodyNumber=g["bodyNumber"]))
        ms = mbs.AddMarker(MarkerBodyRigid(bodyNumber=sh["bodyNumber"]))
        add_gear_hub(mbs, ms, mg)
        for zb, locating in ((-Z_BEAR, True), (Z_BEAR, False)):
            kw = dict(bearing)
            if locating and not kw.get("rigid", False):
                kw.update(kzz=kw["kxx"], czz=kw.get("cxx", 0.0))
            mb = mbs.AddMarker(MarkerBodyPosition(bodyNumber=sh["bodyNumber"], localPosition=[0, 0, zb]))
            b = add_bearing(mbs, mb, BearingLaw(locating=locating, **kw))
            add_bearing_sensor(mbs, b)
            out["bearings"][i].append(b)
        out[f"node{i}"], out[f"marker{i}"] = g["nodeNumber"], mg
    geo = MeshGeometry(RB1, RB2, ALPHA, sense)
    mesh = add_gear_mesh(mbs, out["node0"], out["node1"], law, geo, method=method)
    out["mesh"], out["sensors"] = mesh, add_mesh_sensors(mbs, mesh)
    if torque:
        mbs.AddLoad(LoadTorqueVector(markerNumber=out["marker0"], loadVector=[0, 0, sense * torque]))
        if load_torque:
            mbs.AddLoad(LoadTorqueVector(markerNumber=out["marker1"],
                                         loadVector=[0, 0, sense * torque / ratio]))
    if lock_gear:
        mgc = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=out["node1"], coordinate=5))
        mgr = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(exu.itemInterface.NodePointGround()),
                                                 coordinate=0))
        out["lock"] = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[mgr, mgc]))
    mbs.Assemble()
    return out


def run(model, t_end, **kw):
    mbs = model["mbs"]
    mbs.SolveDynamic(settings(t_end, **kw), autoAssemble=False)
    F = np.asarray(mbs.GetSensorStoredData(model["sensors"]["force"]))
    return F[:, 0], F[:, 1]


def start_from_static(model, static_model=None):
    """Static solve with the gear rotation locked, then use it as the initial
    state of the dynamic run (lock released, spin velocities as built). With
    static_model (same topology, e.g. without contact loss, whose open
    contact would make the static start singular) the static state of that
    model is used."""
    src = model["mbs"] if static_model is None else static_model["mbs"]
    src.SolveStatic(static_settings(), autoAssemble=False)
    q, a = src.systemData.GetODE2Coordinates(), src.systemData.GetAECoordinates()
    mbs = model["mbs"]
    sd = mbs.systemData
    sd.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Initial)
    sd.SetAECoordinates(a, configuration=exu.ConfigurationType.Initial)
    mbs.SetObjectParameter(model["lock"], "activeConnector", False)
    step_updater(mbs).refresh(mbs)


def peak_frequency(t, x, t_skip):
    """Frequency [Hz] of the largest spectral line (Hann window, 16x zero
    padding, parabolic interpolation of the log magnitude)."""
    sel = t >= t_skip
    y = x[sel] - np.mean(x[sel])
    dt = t[1] - t[0]
    n = 16 * len(y)
    Y = np.abs(np.fft.rfft(y * np.hanning(len(y)), n))
    f = np.fft.rfftfreq(n, dt)
    i = int(np.argmax(Y[1:])) + 1
    la, lb, lc = np.log(Y[i - 1:i + 2])
    p = 0.5 * (la - lc) / (la - 2 * lb + lc)
    return f[i] + p * (f[1] - f[0])


C_MESH = damping_from_ratio(1e9, M_E, 0.05)


# ------------------------------------------------------------------ laws --
def test_law_validation():
    """Bad parameters raise ValueError naming the parameter."""
    with pytest.raises(ValueError, match="k0"):
        MeshLaw(k0=-1.0, z_pinion=33)
    with pytest.raises(ValueError, match="z_pinion"):
        MeshLaw(k0=1e9, z_pinion=0)
    with pytest.raises(ValueError, match="stay > 0"):
        MeshLaw(k0=1e9, z_pinion=33, cos_coeffs=(8e8,), sin_coeffs=(8e8,))  # |.| = 1.13e9
    with pytest.raises(ValueError, match="backlash"):
        MeshLaw(k0=1e9, z_pinion=33, backlash=1e-5)
    with pytest.raises(ValueError, match="pressure_angle"):
        MeshGeometry(RB1, RB2, 2.0)
    with pytest.raises(ValueError, match="kzz"):
        BearingLaw(kxx=1e8, kyy=1e8, locating=True)
    with pytest.raises(ValueError, match="kzz"):
        BearingLaw(kxx=1e8, kyy=1e8, kzz=1e8)
    with pytest.raises(ValueError, match="kxx"):
        BearingLaw(kxx=0.0, kyy=1e8)
    with pytest.raises(ValueError, match="ball_pass"):
        BearingLaw(kxx=1e8, kyy=1e8, ripple_amplitudes=(0.01,))
    with pytest.raises(ValueError, match="sum of"):
        BearingLaw(kxx=1e8, kyy=1e8, ripple_amplitudes=(0.7, 0.4), ball_pass_frequency=100.0)


def test_line_of_action_geometry():
    """n is a unit vector at the pressure angle to the common tangent, its
    line through the pitch point lies at rb1 / rb2 from the two centres
    (tangent to both base circles, Shigley Sec. 13-5)."""
    for ang in (0.0, 0.7, -2.0):
        for s in (1, -1):
            c = np.array([math.cos(ang), math.sin(ang), 0.0])
            n = line_of_action(c, ALPHA, s)
            P = R1 * c  # pitch point
            d1 = np.linalg.norm(np.cross(P - 0.0, n))
            d2 = np.linalg.norm(np.cross(P - A_CENTER * c, n))
            assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-14)
            assert d1 == pytest.approx(RB1, rel=1e-12) and d2 == pytest.approx(RB2, rel=1e-12)
            assert np.dot(n, c) == pytest.approx(math.sin(ALPHA), abs=1e-14)  # separating


# ------------------------------------------------- (i) static force balance --
@pytest.mark.parametrize("sense,center_angle", [(1, 0.0), (-1, 0.9)])
def test_static_mesh_force_and_bearing_balance(sense, center_angle):
    """(i) static: F = T / rb1 along n = s cos(a) t + sin(a) c (Shigley:
    F_t = T/r1, F_r = F_t tan(a)); lock reaction torque = T z2/z1; bearing
    loads of each shaft balance the mesh force (1e-6 relative)."""
    T = 1500.0
    law = MeshLaw(k0=9.3e8, z_pinion=Z1, cos_coeffs=(1e8,), error_amplitude=5e-6, damping=C_MESH)
    m = build_pair(law, torque=T, sense=sense, center_angle=center_angle, lock_gear=True,
                   load_torque=False)
    mbs = m["mbs"]
    mbs.SolveStatic(static_settings(), autoAssemble=False)
    F = mbs.GetSensorValues(m["sensors"]["force"])
    assert F == pytest.approx(T / RB1, rel=1e-6)
    lock = mbs.GetObjectOutput(m["lock"], OV.Force)
    assert abs(lock) == pytest.approx(T * Z2 / Z1, rel=1e-6)
    c = np.array([math.cos(center_angle), math.sin(center_angle), 0.0])
    t_dir = np.cross([0, 0, 1.0], c)
    Ft, Fr = T / R1, T / R1 * math.tan(ALPHA)
    f_on_gear = sense * Ft * t_dir + Fr * c  # textbook decomposition
    for i, sign in ((0, -1.0), (1, 1.0)):
        loads = sum(support_force_now(mbs, b) for b in m["bearings"][i])
        np.testing.assert_allclose(loads, sign * f_on_gear, rtol=0, atol=1e-6 * np.linalg.norm(f_on_gear))


def test_dynamic_mean_force_and_balance():
    """(i) steady dynamics at 2000 r/min with TVMS and error: the mean mesh
    force over whole mesh periods equals T / rb1 (angular momentum balance of
    a periodic state), bearing loads balance it (1e-3)."""
    T = 1500.0
    law = MeshLaw(k0=9.3e8, z_pinion=Z1, cos_coeffs=(1e8,), error_amplitude=5e-6, damping=C_MESH)
    m = build_pair(law, torque=T, lock_gear=True)
    start_from_static(m)
    t, F = run(m, 20 / 1100.0)
    sel = t > t[-1] - 10 / 1100.0 + 1e-9  # last 10 mesh periods
    assert F[sel].std() > 0.01 * T / RB1  # really dynamic
    assert np.mean(F[sel]) == pytest.approx(T / RB1, rel=1e-3)
    n = m["mesh"].n
    for i, sign in ((0, -1.0), (1, 1.0)):
        loads = sum(support_force(m["mbs"], b)[:, 1:] for b in m["bearings"][i])
        mean = loads[sel].mean(axis=0)
        np.testing.assert_allclose(mean, sign * np.mean(F[sel]) * n, atol=1e-3 * T / RB1)


# --------------------------------------------- (ii) torsional eigenfrequency --
def test_torsional_natural_frequency():
    """(ii) constant k, rigid bearings: a torque step makes the pair ring at
    f = sqrt(k / m_e) / (2 pi), m_e = J1 J2 / (J1 rb2^2 + J2 rb1^2) (1 %)."""
    k = 9.3e8
    m = build_pair(MeshLaw(k0=k, z_pinion=Z1), bearing=dict(kxx=0.0, kyy=0.0, rigid=True),
                   torque=1000.0)
    t, F = run(m, 0.006, rho=1.0)
    y = F - 1000.0 / RB1
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    f_sim = (len(tc) - 1) / (tc[-1] - tc[0])
    f_ref = math.sqrt(k / M_E) / (2 * math.pi)
    assert len(tc) > 8
    assert f_sim == pytest.approx(f_ref, rel=0.01)
    # outputs: rigid supports -> the LOA deflection is the torsional TE, F = k delta
    r = mesh_results(m["mbs"], m["mesh"])
    np.testing.assert_allclose(r["deflection"], r["torsional_te"], rtol=0,
                               atol=1e-9 * np.max(r["deflection"]))
    np.testing.assert_allclose(r["force"], k * r["deflection"], rtol=1e-9, atol=1e-6)


# -------------------------------------- (iii)/(iv) TVMS frequency and angle --
@pytest.mark.parametrize("rpm", [2000.0, 1200.0])
def test_tvms_spectrum_peak_at_mesh_frequency(rpm):
    """(iii)/(iv) TVMS cosine ripple: the mesh-force spectrum peaks at
    f_m = z1 n / 60 (1100 Hz at 2000 r/min, 660 Hz at 1200 r/min) within
    1 %: the stiffness follows the pinion angle, so the frequency scales with
    the speed. Ripple 5 % of k0: with 16 % the 2 f_m line (2200 Hz, next to
    the ~2 kHz mesh mode of this pair) outgrows the f_m line - physics, not
    a connector error (docs/connectors.md)."""
    w = rpm * 2 * math.pi / 60
    fm = Z1 * rpm / 60.0
    law = MeshLaw(k0=9.3e8, z_pinion=Z1, cos_coeffs=(5e7,), damping=C_MESH)
    m = build_pair(law, torque=1500.0, speed=w, lock_gear=True)
    start_from_static(m)
    t, F = run(m, 20 / fm)
    assert peak_frequency(t, F, 4 / fm) == pytest.approx(fm, rel=0.01)


def test_stiffness_follows_actual_pinion_angle():
    """(iv) accelerating pinion (unbalanced torque): the stiffness used in
    each step equals k(theta1(t_end)) of the *actual* pinion angle at the end
    of the step (prediction error O(h^2 dw/dt)), not k(w0 t). Read from the springs' stiffness, i.e.
    of the implicit form ("step-implicit"; the default "step" holds k0 there and the rest in the
    offset, tests/connectors/test_mesh_split.py)."""
    law = MeshLaw(k0=9.3e8, z_pinion=Z1, cos_coeffs=(1.5e8,), sin_coeffs=(5e7,), damping=C_MESH)
    m = build_pair(law, method="step-implicit", torque=0.0, speed=W_2000)
    mbs = m["mbs"]
    mbs.AddLoad(LoadTorqueVector(markerNumber=m["marker0"], loadVector=[0, 0, 3000.0]))
    mbs.Assemble()
    rec = []
    spring = m["mesh"].spring
    step_updater(mbs).add(lambda mbs, t, h: rec.append((t, mbs.GetObjectParameter(spring, "stiffness"))))
    mbs.SolveDynamic(settings(0.01), autoAssemble=False)
    th = np.asarray(mbs.GetSensorStoredData(m["sensors"]["pinion"]))
    rec = np.array(rec)
    theta_end = np.interp(rec[:, 0], th[:, 0], th[:, 6])
    w_end = (theta_end[-1] - theta_end[-2]) / (rec[-1, 0] - rec[-2, 0])
    assert w_end > 1.05 * W_2000  # the speed really changed
    k_ref = mesh_stiffness(law, theta_end)
    np.testing.assert_allclose(rec[:, 1], k_ref, rtol=0, atol=1e-4 * law.k0)
    k_time = mesh_stiffness(law, W_2000 * rec[:, 0])
    assert np.max(np.abs(rec[:, 1] - k_time)) > 0.5 * 1.5e8  # time-based law would be wrong


# ---------------------------------------------------------- (v) contact loss --
def test_contact_loss_force_never_negative():
    """(v) error amplitude 4x the static deflection: with contact loss the
    force is >= 0 and the flanks do separate (F = 0 phases); the linear law
    would pull (F < 0) - the check can fail."""
    T = 1000.0
    kw = dict(k0=9.3e8, z_pinion=Z1, error_amplitude=4 * T / RB1 / 9.3e8, damping=C_MESH)
    res = {}
    lin = build_pair(MeshLaw(**kw), torque=T, lock_gear=True)
    for cl in (True, False):
        m = build_pair(MeshLaw(contact_loss=cl, **kw), torque=T, lock_gear=True)
        start_from_static(m, lin)
        res[cl] = run(m, 10 / 1100.0)[1]
    assert np.min(res[False]) < -0.1 * T / RB1
    assert np.min(res[True]) >= 0.0
    assert np.mean(res[True] == 0.0) > 0.01  # separation phases exist


# ---------------------------------------------- (vii) per step vs per iteration --
@pytest.mark.parametrize("contact", [False, True])
def test_step_update_matches_per_iteration_python(contact):
    """(vii) per-step update (k, e, de/dt at the predicted end-of-step angle,
    Newton in C++) vs the same law in a Python user function reading the
    pinion state in every Newton iteration: RMS of the dynamic mesh force
    agrees within 0.5 %, samples within 1 % of the RMS."""
    T = 1500.0
    law = MeshLaw(k0=9.3e8, z_pinion=Z1, cos_coeffs=(1.5e8, -4e7), sin_coeffs=(0.0, 3e7),
                  error_amplitude=(4 * T / RB1 / 9.3e8 if contact else 5e-6), damping=C_MESH,
                  contact_loss=contact)
    F = {}
    lin = build_pair(dataclasses.replace(law, contact_loss=False), torque=T, lock_gear=True)
    for method in ("step", "python"):
        m = build_pair(law, method=method, torque=T, lock_gear=True)
        start_from_static(m, lin)
        F[method] = run(m, 12 / 1100.0)[1]
    rms = {k: np.std(v) for k, v in F.items()}
    if contact:
        assert np.mean(F["python"] == 0.0) > 0.01  # the flanks really separate
    assert rms["step"] == pytest.approx(rms["python"], rel=5e-3)
    assert np.max(np.abs(F["step"] - F["python"])) < 0.01 * rms["python"]


def test_mesh_force_reference_function():
    """mesh_force (the law used by tests and post-processing) equals the
    defining formula, and contact loss clamps it."""
    law = MeshLaw(k0=1e9, z_pinion=Z1, cos_coeffs=(1e8,), error_amplitude=2e-6, damping=1e4,
                  contact_loss=True, backlash=2e-5)
    th = np.linspace(0, 0.3, 7)
    k = 1e9 + 1e8 * np.cos(Z1 * th)
    e = 2e-6 * np.sin(Z1 * th)
    ed = 2e-6 * Z1 * 200.0 * np.cos(Z1 * th)
    d, dd = 3e-5, 0.01
    ref = np.maximum(k * (d - e) + 1e4 * (dd - ed), 0)
    np.testing.assert_allclose(mesh_force(law, d, dd, th, 200.0), ref, rtol=1e-13)
    assert np.all(mesh_force(law, -1.5e-5, 0.0, th, 0.0) == 0.0)  # inside backlash
    assert np.all(mesh_force(law, -5e-5, 0.0, th, 0.0) < 0.0)  # back flank


# ---------------------------------------------------------------- (vi) bearings --
def _point_on_bearing(law, force, spin=0.0, tilt_torque=None):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    if tilt_torque is None:
        n = mbs.AddNode(NodePoint(referenceCoordinates=[0.1, 0.2, 0.3]))
        b = mbs.AddObject(MassPoint(nodeNumber=n, mass=3.0))
        mk = mbs.AddMarker(MarkerBodyPosition(bodyNumber=b))
    else:
        n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.1, 0.2, 0.3, 0, 0, 0],
                                          initialVelocities=[0, 0, 0, 0, 0, spin]))
        b = mbs.AddObject(ObjectRigidBody(nodeNumber=n, mass=3.0, inertia=[0.02, 0.02, 0.01, 0, 0, 0]))
        mk = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b))
        mbs.AddLoad(LoadTorqueVector(markerNumber=mk, loadVector=list(tilt_torque)))
    tm = None
    if law.tilt_stiffness > 0:
        tm = [mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=[0, 0, z]))
              for z in (-0.012, 0.012)]
    br = add_bearing(mbs, mk, law, tilt_markers=tm)
    add_bearing_sensor(mbs, br)
    mbs.AddLoad(LoadForceVector(markerNumber=mk, loadVector=list(force)))
    mbs.Assemble()
    return SC, mbs, n, br


@pytest.mark.parametrize("rigid", [False, True])
def test_bearing_static_deflection(rigid):
    """(vi) u_i = F_i / k_ii per global direction (Hooke); rigid switch:
    u = 0 and the bearing carries the full load (same sign convention)."""
    F = np.array([1200.0, -3400.0, 560.0])
    k = np.array([2e8, 7e8, 3e8])
    law = BearingLaw(kxx=k[0], kyy=k[1], locating=True, kzz=k[2], rigid=rigid)
    SC, mbs, n, br = _point_on_bearing(law, F)
    mbs.SolveStatic(static_settings(), autoAssemble=False)
    u = mbs.GetNodeOutput(n, OV.Displacement)
    np.testing.assert_allclose(u, 0.0 if rigid else F / k, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(support_force_now(mbs, br, static=True), F, rtol=1e-9)


@pytest.mark.parametrize("rigid", [False, True])
def test_bearing_carries_the_load_in_a_dynamic_run(rigid):
    """Newton's third law in a dynamic run: a body held by the bearing under a constant force F
    (at rest after the start transient is damped out, or held by the joint from the start) puts
    the load +F on the bearing, for the spring bushing and the ideal support alike; Exudyn's
    joint multiplier has the opposite sign after a static solve (static=True above), which
    made the rigid-support variant of the train report the reaction instead of the load."""
    F = np.array([1200.0, -3400.0, 560.0])
    k = np.array([2e8, 7e8, 3e8])
    law = BearingLaw(kxx=k[0], kyy=k[1], locating=True, kzz=k[2], cxx=2e5, cyy=7e5, czz=3e5, rigid=rigid)
    SC, mbs, n, br = _point_on_bearing(law, F)
    ss = static_settings()
    ss.timeIntegration.numberOfSteps = 2000
    ss.timeIntegration.endTime = 0.02
    ss.timeIntegration.newton.useModifiedNewton = True
    ss.timeIntegration.generalizedAlpha.spectralRadius = 0.5
    ss.timeIntegration.verboseMode = 0
    ss.solution.sensors.writePeriod = 1e-4
    mbs.SolveDynamic(ss, autoAssemble=False)
    np.testing.assert_allclose(support_force(mbs, br)[-1, 1:], F, rtol=1e-3)
    np.testing.assert_allclose(support_force_now(mbs, br), F, rtol=1e-3)


def test_bearing_global_axes_and_tilt_while_spinning():
    """(vi) anisotropic bearing with tilt stiffness under a spinning shaft
    (2000 r/min): deflection stays F/k in *global* axes, axis tilt = M / k_t
    (the spin does not rotate the stiffness, no angle wrap; Hooke)."""
    k = np.array([2e8, 6e8, 3e8])
    kt = 2e6
    c = [damping_from_ratio(ki, 3.0, 0.3) for ki in k]
    law = BearingLaw(kxx=k[0], kyy=k[1], cxx=c[0], cyy=c[1], locating=True, kzz=k[2], czz=c[2],
                     tilt_stiffness=kt, tilt_damping=damping_from_ratio(kt, 0.02, 0.3))
    F, M = np.array([2000.0, 1000.0, -500.0]), np.array([300.0, -100.0, 0.0])
    SC, mbs, n, br = _point_on_bearing(law, F, spin=W_2000, tilt_torque=M)
    sA = mbs.AddSensor(exu.itemInterface.SensorNode(nodeNumber=n, outputVariableType=OV.RotationMatrix,
                                                    storeInternal=True))
    mbs.Assemble()
    mbs.SolveDynamic(settings(0.03), autoAssemble=False)
    u = mbs.GetNodeOutput(n, OV.Displacement)
    np.testing.assert_allclose(u, F / k, rtol=1e-4)
    A = np.asarray(mbs.GetSensorStoredData(sA))[-1, 1:].reshape(3, 3)
    tilt = np.array([-A[1, 2], A[0, 2]])  # small rotation about x, y of the axis
    np.testing.assert_allclose(tilt, M[:2] / kt, rtol=1e-4)
    assert mbs.GetNodeOutput(n, OV.Coordinates)[5] > 6.0  # really spun > 1 rev


@pytest.mark.parametrize("max_hold", [1, None])
def test_bearing_ripple_time_and_angle(monkeypatch, max_hold):
    """(vi) ripple r = 1 + sum a_n cos(n phi + psi_n): time-based phase
    2 pi f_bp t and angle-based phase order * theta (Euler-parameter node,
    unwrapped) - the applied stiffness per step equals k r(phi(t_end)), with
    bearings.base.RIPPLE_MAX_HOLD = 1; with the default hold of n steps, r(phi)
    at the middle of the hold's end times (the free rotor spins at constant speed,
    so the predicted phase is the exact one)."""
    import exudyn_model.bearings.base as bb

    if max_hold is not None:
        monkeypatch.setattr(bb, "RIPPLE_MAX_HOLD", max_hold)
    for angle_based in (False, True):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        rb = mbs.CreateRigidBody(inertia=InertiaCylinder(RHO, 0.1, 0.05, axis=2),
                                 initialAngularVelocity=[0, 0, W_2000], returnDict=True,
                                 nodeType=exu.NodeType.RotationEulerParameters)
        mk = mbs.AddMarker(MarkerBodyPosition(bodyNumber=rb["bodyNumber"]))
        kw = dict(ball_pass_order=6.4) if angle_based else dict(ball_pass_frequency=213.0)
        law = BearingLaw(kxx=3e8, kyy=2e8, cxx=1e3, cyy=1e3, locating=True, kzz=1e8,
                         ripple_amplitudes=(0.05, 0.01), ripple_phases=(0.3, 0.0), **kw)
        br = add_bearing(mbs, mk, law, spin_node=rb["nodeNumber"])
        sr = SpinReader(mbs, rb["nodeNumber"])
        rec = []
        mbs.SetPostStepUserFunction(lambda mbs, t: rec.append(
            [t, sr.angle_rate(mbs, exu.ConfigurationType.Current)[0]]
            + list(mbs.GetObjectParameter(br.obj, "stiffness"))) or True)
        mbs.Assemble()
        mbs.SolveDynamic(settings(0.01), autoAssemble=False)
        rec = np.array(rec)
        assert rec[-1, 1] == pytest.approx(W_2000 * 0.01, rel=1e-6)  # unwrapped, > 3 turns
        n = br.ripple.hold_steps
        assert n == (1 if max_hold == 1 else 4)  # 1 + 2 * 0.05 / (1340 rad/s * 1e-5 s * 2 harmonics) = 4.7
        h = 1e-5
        k = np.round(rec[:, 0] / h).astype(int)  # step number (0: the initial state's record)
        first = ((k - 1) // n) * n + 1  # the step that starts each step's hold
        t_mid = (first + 0.5 * (n - 1)) * h  # the middle of the hold's end times
        th_mid = np.interp(t_mid, rec[:, 0], rec[:, 1], right=np.nan)
        keep = np.isfinite(th_mid) & (k > 0)  # the last hold may reach past the end
        phi = 6.4 * th_mid if angle_based else 2 * math.pi * 213.0 * t_mid
        r = ripple_factor(law, phi)
        np.testing.assert_allclose(rec[keep, 2], 3e8 * r[keep], rtol=1e-9 if not angle_based else 1e-6)
        np.testing.assert_allclose(rec[keep, 4], 1e8 * r[keep], rtol=1e-9 if not angle_based else 1e-6)


def test_tilt_needs_axis_markers():
    """A tilt stiffness needs the two axis markers (ValueError)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(NodePoint())
    b = mbs.AddObject(MassPoint(nodeNumber=n, mass=1.0))
    mk = mbs.AddMarker(MarkerBodyPosition(bodyNumber=b))
    with pytest.raises(ValueError, match="tilt_markers"):
        add_bearing(mbs, mk, BearingLaw(kxx=1e8, kyy=1e8, tilt_stiffness=1e5))


def test_bearings_on_ffrf_seat_markers():
    """The bearing connector needs only seat markers: on an FFRF shaft
    (scikit-fem box beam, Craig-Bampton RBE2 seats, MarkerSuperElementPosition)
    a centre load F between two bearings gives F/2 per bearing (statics of a
    symmetric beam) and seat deflections F / (2 k) (Hooke)."""
    skfem = pytest.importorskip("skfem")
    from skfem.models.elasticity import lame_parameters, linear_elasticity
    from exudyn.FEM import FEMinterface, HCBstaticModeSelection, ObjectFFRFreducedOrderInterface
    from exudyn.itemInterface import (MarkerSuperElementPosition, MarkerSuperElementRigid,
                                      ObjectJointGeneric)

    mesh = skfem.MeshHex.init_tensor(np.linspace(-0.03, 0.03, 3), np.linspace(-0.03, 0.03, 3),
                                     np.linspace(0.0, 0.6, 25))
    basis = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementHex1()), intorder=2)
    K = linear_elasticity(*lame_parameters(2.1e11, 0.3)).assemble(basis)

    @skfem.BilinearForm
    def mass(u, v, w):
        return RHO * skfem.helpers.dot(u, v)

    M = mass.assemble(basis)
    perm = basis.nodal_dofs.T.ravel()
    nodes = mesh.p.T
    fem = FEMinterface()
    fem.nodes = {"Position": nodes}
    fem.massMatrix, fem.stiffnessMatrix = M[perm][:, perm].tocsr(), K[perm][:, perm].tocsr()
    sets = [np.flatnonzero(np.isclose(nodes[:, 2], z)) for z in (0.1, 0.3, 0.5)]
    fem.nodeSets = [{"Name": f"s{i}", "NodeNumbers": s, "NodeWeights": np.full(len(s), 1 / len(s)),
                     "type": "boundary"} for i, s in enumerate(sets)]
    bnl, bnw = fem.GetBoundaryNodeSetsAsLists()
    fem.ComputeHurtyCraigBamptonModes(boundaryNodesList=bnl, nEigenModes=2, useSparseSolver=True,
                                      computationMode=HCBstaticModeSelection.RBE2, boundaryNodesWeights=bnw)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    body = ObjectFFRFreducedOrderInterface(fem).AddObjectFFRFreducedOrder(mbs)["oFFRFreducedOrder"]
    w = lambda s: list(np.full(len(s), 1 / len(s)))  # noqa: E731
    mk = [mbs.AddMarker(MarkerSuperElementPosition(bodyNumber=body, meshNodeNumbers=list(s),
                                                   weightingFactors=w(s))) for s in sets]
    k = 2e8
    brs = [add_bearing(mbs, mk[0], BearingLaw(kxx=k, kyy=k, locating=True, kzz=k)),
           add_bearing(mbs, mk[2], BearingLaw(kxx=k, kyy=k))]
    mr = mbs.AddMarker(MarkerSuperElementRigid(bodyNumber=body, meshNodeNumbers=list(sets[1]),
                                               weightingFactors=w(sets[1])))
    mg = mbs.AddMarker(MarkerBodyRigid(bodyNumber=mbs.AddObject(exu.itemInterface.ObjectGround(
        referencePosition=[0, 0, 0.3]))))
    mbs.AddObject(ObjectJointGeneric(markerNumbers=[mg, mr], constrainedAxes=[0, 0, 0, 0, 0, 1]))  # spin lock
    F = np.array([8000.0, -3000.0, 0.0])
    mbs.AddLoad(LoadForceVector(markerNumber=mk[1], loadVector=list(F)))
    mbs.Assemble()
    mbs.SolveStatic(static_settings(), autoAssemble=False)
    for b, m in zip(brs, (mk[0], mk[2])):
        np.testing.assert_allclose(support_force_now(mbs, b), F / 2, rtol=1e-6, atol=1e-6 * np.linalg.norm(F))
        ref = mbs.GetMarkerOutput(m, OV.Position, configuration=exu.ConfigurationType.Reference)
        u = mbs.GetMarkerOutput(m, OV.Position) - ref
        np.testing.assert_allclose(u[:2], F[:2] / (2 * k), rtol=1e-6)


@pytest.mark.parametrize("elastic", [False, True])
def test_gear_hub(elastic):
    """Hub: ideal joint (no relative motion) or 6x6 spring: static u = F/k,
    twist = T/k_t (Hooke, small rotations)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    seat = mbs.AddMarker(MarkerBodyRigid(bodyNumber=mbs.AddObject(exu.itemInterface.ObjectGround(
        referencePosition=[0.2, 0.0, 0.1]))))
    n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.2, 0.0, 0.1, 0, 0, 0]))
    b = mbs.AddObject(ObjectRigidBody(nodeNumber=n, mass=5.0, inertia=[0.05, 0.05, 0.1, 0, 0, 0]))
    mg = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b))
    kd = np.array([1e9, 2e9, 3e9, 1e7, 2e7, 5e6])
    add_gear_hub(mbs, seat, mg, stiffness=np.diag(kd) if elastic else None)
    F, T = np.array([1e4, -2e4, 3e3]), np.array([0.0, 0.0, 2500.0])
    mbs.AddLoad(LoadForceVector(markerNumber=mg, loadVector=list(F)))
    mbs.AddLoad(LoadTorqueVector(markerNumber=mg, loadVector=list(T)))
    mbs.Assemble()
    mbs.SolveStatic(static_settings(), autoAssemble=False)
    q = mbs.GetNodeOutput(n, OV.Coordinates)
    np.testing.assert_allclose(q[:3], F / kd[:3] if elastic else 0.0, rtol=1e-6, atol=1e-15)
    assert q[5] == pytest.approx(T[2] / kd[5] if elastic else 0.0, rel=1e-6, abs=1e-15)
