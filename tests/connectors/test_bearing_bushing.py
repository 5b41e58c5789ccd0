"""Full-matrix bearing bushing (exudyn_model.bearings.bushing).

References: Hooke's law with the full 6x6 matrix, u = K^-1 f (linear algebra,
numpy.linalg.solve); the rank of Eq. 8 for a single-row angular-contact bearing
(all contact normals pass through the pressure centre on the axis at r tan(alpha)
from the bearing plane: Harris & Kotzalas, Rolling Bearing Analysis, 5th ed.,
ch. 1; the zero-stiffness motion is the tilt about that point).
"""
import math

import numpy as np
import pytest

exu = pytest.importorskip("exudyn")
from exudyn.itemInterface import (CoordinateConstraint, LoadForceVector, LoadTorqueVector,  # noqa: E402
                                  MarkerBodyRigid, MarkerNodeCoordinate, NodePointGround, NodeRigidBodyEP,
                                  NodeRigidBodyRxyz, ObjectRigidBody)
from exudyn.utilities import InertiaCylinder  # noqa: E402

from exudyn_model.bearings.bushing import eq8_global  # noqa: E402
from exudyn_model.bearings.law import BearingLaw
from exudyn_model.bearings.connector import add_bearing
from exudyn_model.bearings.base import add_bearing_sensor, support_force_now  # noqa: E402

OV = exu.OutputVariableType
W_2000 = 2000.0 * 2.0 * math.pi / 60.0
F = np.array([2000.0, -9000.0, 500.0])   # N
M = np.array([30.0, -50.0, 0.0])          # N m


def _matrices():
    """A full-rank, coupled 6x6 (radial cross term, radial-tilt and axial-tilt coupling)."""
    K = np.diag([2.3e8, 3.3e8, 2.7e8, 8.0e5, 5.5e5, 0.0])
    K[0, 1] = K[1, 0] = -2.4e7
    K[0, 4] = K[4, 0] = -1.1e6
    K[1, 3] = K[3, 1] = 1.6e6
    K[2, 3] = K[3, 2] = -1.4e6
    C = 4e-6 * K
    return K, C


def _law(K, C, **kw):
    return BearingLaw(kxx=K[0, 0], kyy=K[1, 1], kzz=K[2, 2], cxx=C[0, 0], cyy=C[1, 1], czz=C[2, 2], locating=True,
                      stiffness_matrix=K, damping_matrix=C, **kw)


def _body_on_bushing(law, node):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    inert = InertiaCylinder(7850.0, 0.3, 0.04, axis=2)
    n = mbs.AddNode(node)
    b = mbs.AddObject(ObjectRigidBody(nodeNumber=n, mass=inert.mass, inertia=inert.GetInertia6D()))
    mk = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b))
    br = add_bearing(mbs, mk, law)
    add_bearing_sensor(mbs, br)
    mbs.AddLoad(LoadForceVector(markerNumber=mk, loadVector=list(F)))
    mbs.AddLoad(LoadTorqueVector(markerNumber=mk, loadVector=list(M)))
    return SC, mbs, n, br


def test_static_deflection_is_hookes_law_with_the_full_matrix():
    """Static: (u, tilt) = K[:5, :5]^-1 (F, M_x, M_y) to 1e-9, spin held by a constraint;
    the support force is the applied force (global axes, bearing-load sign)."""
    K, C = _matrices()
    SC, mbs, n, br = _body_on_bushing(_law(K, C), NodeRigidBodyRxyz(referenceCoordinates=[0.1, 0.2, 0.3, 0, 0, 0]))
    g = mbs.AddNode(NodePointGround())
    mbs.AddObject(CoordinateConstraint(markerNumbers=[mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=0)),
                                                      mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=5))]))
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.staticSolver.verboseMode = 0
    s.staticSolver.newton.relativeTolerance = 1e-12
    mbs.SolveStatic(s)
    q = np.asarray(mbs.GetNodeOutput(n, OV.Coordinates))[:5]
    ref = np.linalg.solve(K[:5, :5], np.r_[F, M[:2]])
    np.testing.assert_allclose(q, ref, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(support_force_now(mbs, br), F, rtol=1e-9)


def test_tilt_stiffness_survives_the_spin():
    """Spinning at 2000 r/min (Euler-parameter node, as the FFRF frames): after the start
    transient has decayed, displacement and axis tilt equal the static Hooke solution.
    Tolerance 1 %: the damping acts on the angular velocity, whose x, y part includes
    omega * tilt (module docstring), a steady tilt error of about c_t omega / k_t; with
    C = 3e-5 s K (heavy, so that the start transient dies within the run) that is
    3e-5 * 209 = 0.6 % (measured 0.70 %; the displacement 6e-5). With the intrinsic
    (rotation-vector) formulation the large spin angle mixes into the tilt terms: 107 %."""
    K, C = _matrices()
    C = 3e-5 * K
    node = NodeRigidBodyEP(referenceCoordinates=[0.1, 0.2, 0.3, 1, 0, 0, 0],
                           initialVelocities=[0, 0, 0] + list(0.5 * np.array([0, 0, 0, W_2000])))
    SC, mbs, n, br = _body_on_bushing(_law(K, C), node)
    mbs.Assemble()
    # EP velocities: d(ep)/dt = 0.5 G^T omega_local; for ep = (1,0,0,0) and omega = W e_z: (0,0,0,W/2)
    s = exu.SimulationSettings()
    s.timeIntegration.endTime = 0.08
    s.timeIntegration.numberOfSteps = 8000
    s.timeIntegration.verboseMode = 0
    s.timeIntegration.newton.relativeTolerance = 1e-8
    s.timeIntegration.generalizedAlpha.spectralRadius = 0.6
    mbs.SolveDynamic(s)
    u = np.asarray(mbs.GetNodeOutput(n, OV.Displacement))
    A = np.asarray(mbs.GetNodeOutput(n, OV.RotationMatrix)).reshape(3, 3)
    tilt = np.array([-A[1, 2], A[0, 2]])
    ref = np.linalg.solve(K[:5, :5], np.r_[F, M[:2]])
    np.testing.assert_allclose(u, ref[:3], rtol=1e-2)
    np.testing.assert_allclose(tilt, ref[3:], rtol=1e-2)
    w = np.asarray(mbs.GetNodeOutput(n, OV.AngularVelocity))
    assert w[2] == pytest.approx(W_2000, rel=1e-3)   # it really spins (> 2 revolutions)


def test_eq8_of_an_angular_contact_bearing_has_rank_three():
    """Eq. 8 as printed for one row of balls: every contact normal passes through the
    pressure centre, so tilt about it (u_y = r tan(alpha) theta_z) costs no energy:
    rank 3 of 5. Mapped to global axes the null motion is the same tilt."""
    from exudyn_model.physics.ball_bearing import eq8_b_matrix

    z, alpha, r = 15, math.radians(35.0), 0.07
    B = eq8_b_matrix(z, alpha, r)
    assert np.linalg.matrix_rank(B, tol=1e-9 * np.abs(B).max()) == 3
    null = np.array([0.0, r * math.tan(alpha), 0.0, 0.0, 1.0])   # (x_a, y, z, theta_y, theta_z)
    assert np.abs(B @ null).max() < 1e-12 * np.abs(B).max()
    G = eq8_global(B)
    assert np.abs(G[:5, :5] @ np.array([r * math.tan(alpha), 0, 0, 0, 1.0])).max() < 1e-12 * np.abs(B).max()


def test_bad_matrices_are_refused():
    K, C = _matrices()
    with pytest.raises(ValueError, match="symmetric"):
        Kb = K.copy()
        Kb[0, 1] += 1e6
        _law(Kb, C)
    with pytest.raises(ValueError, match="spin"):
        Kb = K.copy()
        Kb[5, 5] = 1.0
        _law(Kb, C)
    with pytest.raises(ValueError, match="diagonal"):
        BearingLaw(kxx=1.0, kyy=K[1, 1], kzz=K[2, 2], locating=True, stiffness_matrix=K)
    with pytest.raises(ValueError, match="semi-definite"):
        Kb = K.copy()
        Kb[3, 3] = -1.0
        _law(Kb, C)
    with pytest.raises(ValueError, match="tilt"):
        _law(K, C, tilt_stiffness=1e5)
    with pytest.raises(ValueError, match="5x5"):
        eq8_global(np.eye(4))


def test_ripple_scales_both_matrices():
    """Ball-pass ripple r = 1 + sum a_n cos(n phi + psi_n) with a time-based phase
    2 pi f_bp t: after every step the bushing's stiffness and damping matrices are
    r(phi(t)) K and r(phi(t)) C (closed form, bearing_connector.ripple_factor)."""
    from exudyn_model.bearings.law import ripple_factor

    K, C = _matrices()
    law = _law(K, C, ripple_amplitudes=(0.05, 0.01), ripple_phases=(0.3, 0.0), ball_pass_frequency=213.0)
    node = NodeRigidBodyEP(referenceCoordinates=[0.1, 0.2, 0.3, 1, 0, 0, 0])
    SC, mbs, n, br = _body_on_bushing(law, node)
    rec = []
    mbs.SetPostStepUserFunction(lambda mbs, t: rec.append(
        (t, np.array(mbs.GetObjectParameter(br.obj, "stiffness")), np.array(mbs.GetObjectParameter(br.obj, "damping"))))
        or True)
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.timeIntegration.endTime = 0.005
    s.timeIntegration.numberOfSteps = 100
    s.timeIntegration.verboseMode = 0
    mbs.SolveDynamic(s)
    assert len(rec) >= 100  # every step (and the initial state)
    for t, Kt, Ct in rec:
        r = float(ripple_factor(law, 2 * math.pi * 213.0 * t))
        np.testing.assert_allclose(Kt, r * K, rtol=1e-12, atol=0)
        np.testing.assert_allclose(Ct, r * C, rtol=1e-12, atol=0)


# ------------------------------------------------- the option in the train (rigid and rotor shafts: fast)
@pytest.fixture(scope="module", params=["rigid", "rotor"])
def tilt_run(request):
    from exudyn_model.config.params import load_train
    from exudyn_model.mbs.solve import SolverSettings
    from exudyn_model.system.simulate import run
    from exudyn_model.system.options import ModelOptions
    from exudyn_model.system.build import build_train

    model = build_train(load_train(), ModelOptions(shafts=request.param, bearing_tilt=True))
    return model, run(model, SolverSettings(t_end=0.1), progress=False)


def test_train_bushing_matrices_extend_the_cartesian_law():
    """Reference: the bearing model's tangent matrices (physics.ball_bearing, Eq. 8
    generalized). The 6x6 law has the Cartesian bushing's radial diagonal (the ball-pass
    mean of k_yy, k_zz, 1e-12), the spin row zero, no axial terms for a non-locating
    bearing, and the rank of Eq. 8 for one row of balls: 2 without / 3 with the axial row."""
    from exudyn_model.bearings.bushing import train_bushing_matrices
    from exudyn_model.physics.bearing_dynamics import BearingDynamics
    from exudyn_model.config.params import load_train
    import exudyn_model.config.parts as tp

    train = load_train()
    dyn = BearingDynamics(tp.bearing_params(train, "B5"), 300.0)
    F = np.array([2000.0, -9000.0])
    rip = dyn.ripple(F, n_harmonics=2)
    K, C = train_bushing_matrices(dyn, F, locating=False)
    assert K[0, 0] == pytest.approx(rip.mean["kyy"], rel=1e-12) and K[1, 1] == pytest.approx(rip.mean["kzz"], rel=1e-12)
    assert C[0, 0] == pytest.approx(rip.mean["cyy"], rel=1e-12)
    assert np.all(K[2] == 0) and np.all(K[5] == 0) and np.all(C[:, 2] == 0)
    assert np.linalg.matrix_rank(K, tol=1e-9 * np.abs(K).max()) == 2
    Kq, Cq = dyn.eq8_matrices(F, ball_load="mean")
    K, C = train_bushing_matrices(dyn, F, locating=True, axial_stiffness=float(Kq[0, 0]), axial_damping=float(Cq[0, 0]))
    assert K[2, 2] == float(Kq[0, 0]) and np.linalg.eigvalsh(K).min() > -1e-9 * np.abs(K).max()
    with pytest.raises(ValueError, match="below the load-zone"):
        train_bushing_matrices(dyn, F, locating=True, axial_stiffness=1.0, axial_damping=0.0)


def test_train_with_bearing_tilt_balances_forces(tilt_run, shaft_force_balance):
    """Newton's law per shaft with moment-carrying bearings: the sum of the mean bearing
    forces equals the sum of the mean mesh forces on the shaft's gears (1 %), as without
    tilt (tests/system/test_system_model.py); every bearing is the full-matrix bushing."""
    model, r = tilt_run
    assert r.completed
    assert all(b.kind == "bushing" for b in model.bearings.values())
    balance = shaft_force_balance(r)
    assert set(balance) == {"input", "intermediate", "output"}
    for shaft, (Fb, Fg) in balance.items():
        assert np.linalg.norm(Fb - Fg) < 0.01 * np.linalg.norm(Fg), shaft


@pytest.mark.parametrize("side, z_sign", [("-z", -1.0), ("+z", 1.0)])
def test_pressure_centre_side(side, z_sign):
    """Reference: rigid-body kinematics. The zero-energy motion of the single-row bearing is
    the tilt about its pressure centre P = (0, 0, z_p) on the axis: u = -theta x P, i.e.
    (u_x, theta_y) = (-z_p, 1); z_p = -r tan(alpha) for Eq. 8 as printed ("-z") and
    +r tan(alpha) for the bearing mounted the other way ("+z", the mirror image)."""
    from exudyn_model.bearings.bushing import train_bushing_matrices
    from exudyn_model.physics.bearing_dynamics import BearingDynamics
    from exudyn_model.config.params import load_train
    import exudyn_model.config.parts as tp

    b = tp.bearing_params(load_train(), "B5")
    dyn = BearingDynamics(b, 300.0)
    K, _ = train_bushing_matrices(dyn, np.array([2000.0, -9000.0]), locating=False, pressure_centre=side)
    z_p = z_sign * b.pitch_radius * math.tan(b.contact_angle)
    null = np.array([-z_p, 0.0, 0.0, 0.0, 1.0, 0.0])    # (u_x, u_y, u_z, theta_x, theta_y, theta_z)
    assert np.abs(K @ null).max() < 1e-9 * np.abs(K).max()
    wrong = np.array([z_p, 0.0, 0.0, 0.0, 1.0, 0.0])
    assert np.abs(K @ wrong).max() > 1e-3 * np.abs(K).max()


def test_pressure_centre_key_in_the_train_file():
    import tomllib
    from importlib import resources

    from exudyn_model.config.params import ConfigError, parse_train
    import exudyn_model.config.parts as tp

    raw = tomllib.loads(resources.files("exudyn_model.data").joinpath("paper_train.toml").read_text())
    raw["bearings"][4]["pressure_centre"] = "+z"
    train = parse_train(raw)
    name = raw["bearings"][4]["name"]
    assert tp.pressure_centre(train, name) == "+z" and tp.pressure_centre(train, "B1") == "-z"
    tp.bearing_params(train, name)   # the key does not reach the ball-bearing parameters
    raw["bearings"][4]["pressure_centre"] = "up"
    with pytest.raises(ConfigError, match="pressure_centre must be one of"):
        tp.check_train(parse_train(raw))
