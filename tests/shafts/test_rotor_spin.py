"""Rotor shafts whose spin-dependent terms follow the measured spin (exudyn_model.shafts.rotor_spin).

References: (1) a rotor built at 3000 rad/s and re-set to 6000 rad/s has the matrices of the same
rotor built at 6000 rad/s (add_rotor_shaft, Eq. 1 of shafts.rotor), and its linearized system
in Exudyn whirls at the exact simply supported gyroscopic Timoshenko beam's backward and
forward frequencies at 6000 rad/s (fem.beam_reference.simply_supported_whirl; the same case
as tests/shafts/test_rotor_body.py); (2) in a time integration whose spin changes, the update
rewrites the matrices only when the spin has drifted by more than the tolerance.
"""
from functools import partial

import exudyn as exu
from exudyn.itemInterface import (LoadTorqueVector, MarkerNodePosition, MarkerNodeRigid, NodePointGround,
                                  ObjectConnectorCartesianSpringDamper)
import numpy as np
import pytest

from exudyn_model.mbs.solve import SolverSettings, exudyn_settings
from exudyn_model.mbs.stepping import step_updater
from exudyn_model.shafts.rotor import add_rotor_shaft, rotor_precompute
from exudyn_model.shafts.rotor_spin import RotorSpinUpdate, follow_rotor_spin
from fem.beam_reference import simply_supported_whirl
from fem.geometry import STEEL, Seat, Segment, ShaftGeometry
from fem.pipeline import ReductionSettings, reduce_shaft
from fem.spin import whirl_modes

D, L, W = 0.1, 1.0, 0.025


@pytest.fixture(scope="module")
def shaft():
    geom = ShaftGeometry("ss", (Segment(L, D),), (Seat("A", "bearing", W / 2, W), Seat("B", "bearing", L - W / 2, W)))
    return reduce_shaft(geom, ReductionSettings(boundary="full", n_eigenmodes=8, element_length=0.05,
                                                n_circumferential=8),
                        extra={"rotor": partial(rotor_precompute, density=STEEL.density)}, use_cache=False)


def supported(shaft, omega, beta=0.0):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    body = add_rotor_shaft(mbs, shaft, (0.0, 0.0, 0.0), omega=omega, stiffness_damping=beta)
    for s, kz in (("A", 1e9), ("B", 0.0)):
        p = body.seat_positions[s]
        g = mbs.AddMarker(MarkerNodePosition(nodeNumber=mbs.AddNode(NodePointGround(referenceCoordinates=list(p)))))
        mbs.AddObject(ObjectConnectorCartesianSpringDamper(markerNumbers=[g, body.seat_position_markers[s]],
                                                           stiffness=[1e12, 1e12, kz]))
    return SC, mbs, body


def test_re_set_spin_gives_the_rotor_built_at_that_spin_and_the_exact_whirl(shaft):
    _, mbs_ref, ref = supported(shaft, 6000.0, beta=3e-6)
    SC, mbs, body = supported(shaft, 3000.0, beta=3e-6)
    RotorSpinUpdate(mbs, body, 0.01).set_spin(mbs, 6000.0)
    for name in ("dampingMatrix", "stiffnessMatrix"):
        a = np.asarray(mbs.GetObjectParameter(body.body, name).Convert2DenseMatrix())
        b = np.asarray(mbs_ref.GetObjectParameter(ref.body, name).Convert2DenseMatrix())
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    # without damping: the whirl of the linearized Exudyn system at the new spin
    SC, mbs, body = supported(shaft, 3000.0)
    RotorSpinUpdate(mbs, body, 0.01).set_spin(mbs, 6000.0)
    mbs.Assemble()
    M, K, Dm = (np.asarray(x, float) for x in mbs.ComputeLinearizedSystem()[:3])
    om, _ = whirl_modes(0.5 * (K + K.T), 0.5 * (M + M.T), Dm, 1.0)
    bw, fw = simply_supported_whirl(L - W, STEEL, 6000.0, D)
    got = om[np.flatnonzero(om > 0.3 * bw)[:2]]
    assert got[0] == pytest.approx(bw, rel=5e-3) and got[1] == pytest.approx(fw, rel=5e-3), (got, bw, fw)


def test_update_rewrites_only_after_the_spin_drifts(shaft):
    SC, mbs, body = supported(shaft, 100.0, beta=3e-6)
    torque = 50.0  # N m on seat A: the spin grows by torque / J_polar per second
    mbs.AddLoad(LoadTorqueVector(markerNumber=mbs.AddMarker(MarkerNodeRigid(nodeNumber=body.seat_nodes["A"])),
                                 loadVector=[0.0, 0.0, torque]))
    (upd,) = follow_rotor_spin(mbs, [body], 3e-6, tolerance=0.01)
    assert len(step_updater(mbs)) == 1
    mbs.Assemble()
    settings = SolverSettings(t_end=0.05, step=1e-4, output_step=1e-4)
    exu.SolveDynamic(mbs, exudyn_settings(settings), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    alpha = torque / body.polar_inertia
    w_end = 100.0 + alpha * 0.05
    assert w_end > 1.1 * 100.0  # the spin changes by more than 10 %
    ws = np.array([w for _, w in upd.log])
    # a rewrite every ~1 % of spin: about log(w_end / 100) / log(1.01) of them, each > 1.01 x the last one
    n = np.log(w_end / 100.0) / np.log(1.01)
    assert 0.8 * n <= len(ws) <= n + 1
    # (the seat's spin also carries the torsional vibration of the suddenly applied torque: up to ~0.1 %)
    assert np.all(ws[1:] / ws[:-1] > 1.01) and np.all(ws[1:] / ws[:-1] < 1.0125)
    assert upd.omega == pytest.approx(ws[-1])
    with pytest.raises(ValueError, match="tolerance"):
        RotorSpinUpdate(mbs, body, 0.0)
