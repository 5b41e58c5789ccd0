"""The flank and ripple laws in C++ (symbolic user functions of per-step symbolic variables)
against the per-step parameter path and the Python laws.

Model: the rigid gear pair of tests/connectors/test_connectors.py (paper pair 1 on two rigid
shafts, two bearings each). Reference: the same system with the per-step parameter path
(method "step": k, e, de/dt evaluated in Python at the same predicted end-of-step angle and
written into the springs' parameters; the flank law of exudyn_model.gears.law); the two must
give the same forces to the Newton tolerance (relTol 1e-7 here: the per-step values are the
same numbers, only where they enter differs, so a difference beyond the solver's tolerance is a
wrong C++ law). And against the per-Newton-iteration Python law (method "python") within the
bound the step path has against it (test_step_update_matches_per_iteration_python).
"""
import dataclasses

import numpy as np
import pytest

exu = pytest.importorskip("exudyn")

from exudyn_model.gears.law import MeshLaw, flank_force  # noqa: E402
from tests.connectors.test_connectors import C_MESH, RB1, W_2000, Z1, build_pair, run, start_from_static  # noqa: E402

T = 1500.0
LAW = MeshLaw(k0=9.3e8, z_pinion=Z1, cos_coeffs=(1.5e8, -4e7, 1e7), sin_coeffs=(0.0, 3e7), error_amplitude=5e-6,
              error_phase=0.4, damping=C_MESH)


def test_flank_expressions_equal_python_law():
    """The symbolic flank functions (drive, coast, linear) evaluated by Exudyn equal
    law.flank_force / the Eq. 9 formula for the same k, e, de/dt (round-off), over the rounded
    ramp, full contact, separation and the coast side."""
    law = dataclasses.replace(LAW, contact_loss=True, backlash=2e-4)
    m = build_pair(law, method="symbolic", torque=T, lock_gear=True)
    mbs, mesh = m["mbs"], m["mesh"]
    var = mesh.variables
    w, c, b = law.contact_smoothing, law.damping, law.backlash
    for k, e, ed in ((9e8, 3e-6, 0.01), (1.1e9, -2e-6, -0.02)):
        var.set(k, e, ed)
        for u in (-3e-4, -2.0e-4, -1.5e-6, -0.5e-6, 0.0, 0.7e-6, 2e-6, 4e-5):
            for v in (-0.03, 0.0, 0.05):
                args = (mbs, 0.0, 0, u, v, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
                drive = float(flank_force(k, c, w, u - e, v - ed))
                coast = float(flank_force(k, c, w, u - (b - e), v + ed))
                assert mesh.user_function.Evaluate(*args) == pytest.approx(drive, rel=1e-12, abs=1e-9)
                assert mesh.coast_user_function.Evaluate(*args) == pytest.approx(coast, rel=1e-12, abs=1e-9)
                lin = k * (u - e) + c * (v - ed)
                assert mesh.static_function.Evaluate(*args) == pytest.approx(lin, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("contact", [False, True])
def test_symbolic_mesh_matches_step_path(contact):
    """The C++ law ('symbolic') and the per-step Python parameter path of the same implicit law
    ('step-implicit') give the same mesh force history (max difference < 1e-5 of the RMS, the Newton
    tolerance), with TVMS and mesh error, linear law and contact law (the flanks separate); they and
    the default split path ('step', gears.step_update.SplitMeshStepUpdate) within 1 % of the RMS of
    the per-iteration Python law."""
    err = 4 * T / RB1 / 9.3e8 if contact else 5e-6
    law = dataclasses.replace(LAW, error_amplitude=err, contact_loss=contact)
    lin = build_pair(dataclasses.replace(law, contact_loss=False), torque=T, lock_gear=True)
    F = {}
    for method in ("step", "step-implicit", "symbolic", "python"):
        m = build_pair(law, method=method, torque=T, lock_gear=True)
        start_from_static(m, lin)
        F[method] = run(m, 12 / 1100.0)[1]
    rms = np.std(F["step-implicit"])
    if contact:
        assert np.mean(F["symbolic"] == 0.0) > 0.01  # the flanks really separate
    assert np.max(np.abs(F["symbolic"] - F["step-implicit"])) < 1e-5 * rms
    for method in ("symbolic", "step"):
        assert np.max(np.abs(F[method] - F["python"])) < 0.01 * np.std(F["python"]), method


@pytest.mark.parametrize("angle_based, node_type", [(False, "EP"), (True, "EP"), (True, "Rxyz")])
def test_symbolic_ripple_matches_step_path(angle_based, node_type):
    """Ball-pass ripple as one symbolic variable per bearing (bearings.base.SymbolicRipple) against
    the per-step Python update (RippleUpdate: r(phi) written into stiffness and damping): a spinning rigid shaft
    (Euler parameters: unwrapped angle; Rxyz: the spin coordinate) on a locating and a free
    bearing under a lateral and an axial load; the support forces agree to the Newton tolerance
    (1e-6 of their peak), while the ripple moves them by > 1 % (so the comparison can fail)."""
    from exudyn.itemInterface import LoadForceVector, MarkerBodyPosition
    from exudyn.utilities import InertiaCylinder

    from exudyn_model.bearings.base import add_bearing_sensor, support_force, symbolic_ripple
    from exudyn_model.bearings.connector import add_bearing
    from exudyn_model.bearings.law import BearingLaw
    from tests.connectors.test_connectors import RHO, settings

    out = {}
    for method in ("none", "step", "symbolic"):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        nt = exu.NodeType.RotationEulerParameters if node_type == "EP" else exu.NodeType.RotationRxyz
        rb = mbs.CreateRigidBody(inertia=InertiaCylinder(RHO, 0.3, 0.05, axis=2),
                                 initialAngularVelocity=[0, 0, W_2000], returnDict=True, nodeType=nt)
        kw = dict(ball_pass_order=6.4) if angle_based else dict(ball_pass_frequency=213.0)
        amps = (0.05, 0.01) if method != "none" else (0.0, 0.0)
        brs = []
        for zb, loc in ((-0.1, True), (0.1, False)):
            mk = mbs.AddMarker(MarkerBodyPosition(bodyNumber=rb["bodyNumber"], localPosition=[0, 0, zb]))
            law = BearingLaw(kxx=3e8, kyy=2e8, cxx=1e3, cyy=1e3, locating=loc, kzz=1e8 if loc else 0.0,
                             ripple_amplitudes=amps, ripple_phases=(0.3, 0.0), **(kw if method != "none" else {}))
            br = add_bearing(mbs, mk, law, spin_node=rb["nodeNumber"])
            add_bearing_sensor(mbs, br)
            if method == "symbolic":
                assert symbolic_ripple(mbs, br)
            brs.append(br)
        mc = mbs.AddMarker(MarkerBodyPosition(bodyNumber=rb["bodyNumber"], localPosition=[0, 0, 0.03]))
        mbs.AddLoad(LoadForceVector(markerNumber=mc, loadVector=[2e4, -1e4, 5e3]))
        mbs.Assemble()
        mbs.SolveDynamic(settings(0.01), autoAssemble=False)
        out[method] = np.hstack([support_force(mbs, b)[:, 1:] for b in brs])
    peak = np.max(np.abs(out["step"]))
    assert np.max(np.abs(out["step"] - out["none"])) > 0.01 * peak
    assert np.max(np.abs(out["symbolic"] - out["step"])) < 1e-6 * peak
