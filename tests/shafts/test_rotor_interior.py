"""The rotor shafts' decoupled interior coordinates eta' = eta + A s_b (exudyn_model.shafts.rotor).

References: (1) the change of coordinates is a congruence T^T X T of the reduction's own matrices
(exact: the decoupled object's M, K, D equal T^T M T, T^T K T, T^T D T of the coupled one), its mass
matrix is block-diagonal, and the linearized system has the same natural and whirl frequencies as
the coupled one (eigenvalues are invariant under a change of coordinates); (2) a free shaft spinning
at a constant rate stays rigid (its reduction coordinates eta stay zero), which holds only with the
initial modal velocity eta'_t = A s_b_t; started at eta'_t = 0 instead it vibrates; (3) the modal
kinetic-energy split of the train's linear modes, taken per coordinate, is the same in both
coordinate sets (system.linear_modes maps the shapes back); the labels too.
"""
from functools import partial
from types import SimpleNamespace

import exudyn as exu
from exudyn.itemInterface import MarkerNodePosition, NodePointGround, ObjectConnectorCartesianSpringDamper
import numpy as np
import pytest

from exudyn_model.mbs.solve import SolverSettings, exudyn_settings
from exudyn_model.shafts.rotor import add_rotor_shaft, interior_decoupling, interior_transform, rotor_precompute
from exudyn_model.system.linear_modes import linear_modes
from fem.geometry import STEEL, Seat, Segment, ShaftGeometry
from fem.pipeline import ReductionSettings, reduce_shaft
from fem.spin import whirl_modes

SPIN = 3000.0  # [rad/s]


@pytest.fixture(scope="module")
def shaft():
    geom = ShaftGeometry("ss", (Segment(1.0, 0.1),), (Seat("A", "bearing", 0.0125, 0.025),
                                                     Seat("G", "gear", 0.5, 0.05),
                                                     Seat("B", "bearing", 0.9875, 0.025)))
    return reduce_shaft(geom, ReductionSettings(boundary="full", n_eigenmodes=8, element_length=0.05,
                                                n_circumferential=8),
                        extra={"rotor": partial(rotor_precompute, density=STEEL.density)}, use_cache=False)


def supported(shaft, decouple, supports=True, beta=3e-6, gravity=(0.0, 0.0, 0.0)):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    body = add_rotor_shaft(mbs, shaft, (0.0, 0.0, 0.0), omega=SPIN, stiffness_damping=beta, decouple=decouple,
                           gravity=gravity)
    for s, kz in ((("A", 1e9), ("B", 0.0)) if supports else ()):
        g = mbs.AddMarker(MarkerNodePosition(nodeNumber=mbs.AddNode(NodePointGround(
            referenceCoordinates=list(body.seat_positions[s])))))
        mbs.AddObject(ObjectConnectorCartesianSpringDamper(markerNumbers=[g, body.seat_position_markers[s]],
                                                           stiffness=[1e9, 1e9, kz], damping=[1e3, 1e3, 0.0]))
    mbs.Assemble()
    return SC, mbs, body


def _dense(mbs, body, name):
    return np.asarray(mbs.GetObjectParameter(body.body, name).Convert2DenseMatrix(), float)


def test_the_decoupled_matrices_are_the_congruence_and_the_mass_is_block_diagonal(shaft):
    _, mbs0, b0 = supported(shaft, False)
    _, mbs1, b1 = supported(shaft, True)
    assert b0.interior_coupling is None and b1.interior_coupling is not None
    M0 = _dense(mbs0, b0, "massMatrix")
    nb = 6 * len(b0.seat_nodes)
    A = interior_decoupling(M0, nb)
    np.testing.assert_array_equal(A, b1.interior_coupling)
    T = interior_transform(A)
    for name in ("massMatrix", "stiffnessMatrix", "dampingMatrix"):
        X0, X1 = _dense(mbs0, b0, name), _dense(mbs1, b1, name)
        np.testing.assert_allclose(X1, T.T @ X0 @ T, rtol=0, atol=1e-12 * np.abs(X0).max())
    M1 = _dense(mbs1, b1, "massMatrix")
    assert not np.any(M1[:nb, nb:]) and not np.any(M1[nb:, :nb])
    assert np.count_nonzero(M1) < 0.3 * np.count_nonzero(M0)  # the point of it: few triplets in M a
    # a wrong coupling (A of a perturbed mass) leaves a mass coupling: the check above can fail
    Mt = interior_transform(1.01 * A).T @ M0 @ interior_transform(1.01 * A)
    assert np.abs(Mt[:nb, nb:]).max() > 1e-3 * np.abs(M0[:nb, nb:]).max()


def test_the_linearized_system_has_the_same_natural_and_whirl_frequencies(shaft):
    freqs = {}
    for dec in (False, True):
        _, mbs, _ = supported(shaft, dec, beta=0.0)
        M, K, D = (np.asarray(x, float) for x in mbs.ComputeLinearizedSystem()[:3])
        om, _ = whirl_modes(0.5 * (K + K.T), 0.5 * (M + M.T), D, 1.0)
        freqs[dec] = om[om > 1.0][:12]
    assert freqs[True].size == 12
    np.testing.assert_allclose(freqs[True], freqs[False], rtol=1e-8)


@pytest.mark.parametrize("right_start", [True, False])
def test_a_free_spinning_shaft_stays_rigid_only_from_the_consistent_modal_velocity(shaft, right_start):
    _, mbs, body = supported(shaft, True, supports=False, beta=0.0)
    if not right_start:  # eta'_t = 0: the reduction's eta then starts at -A s_b_t, a vibration
        n = len(body.interior_coupling)
        mbs.SetNodeParameter(body.modal_node, "initialCoordinates_t", [0.0] * n)
        mbs.Assemble()
    mbs.SolveDynamic(exudyn_settings(SolverSettings(t_end=2e-3, step=1e-5, output_step=1e-5)))
    nodes = [int(n) for n in mbs.GetObjectParameter(body.body, "nodeNumbers")]
    s = np.concatenate([np.asarray(mbs.GetNodeOutput(nd, exu.OutputVariableType.Coordinates), float)
                        for nd in nodes])
    q = body.reduction_coordinates(s)
    nb = 6 * len(body.seat_nodes)
    eta = q[nb:]
    spin = q[5:nb:6]
    if right_start:
        assert spin == pytest.approx(np.full(len(spin), SPIN * 2e-3), rel=1e-9)
        assert np.abs(eta).max() < 1e-12 and np.abs(np.delete(q[:nb], np.s_[5::6])).max() < 1e-12
    else:
        assert np.abs(eta).max() > 1e-6


def test_a_run_under_gravity_gives_the_same_motion_in_the_reduction_coordinates(shaft):
    """Supported, spinning, suddenly loaded by gravity (the force vector transforms as T^T f): the seats'
    motion and the reduction's eta from the decoupled run equal the coupled run's."""
    q = {}
    for dec in (False, True):
        _, mbs, body = supported(shaft, dec, gravity=(0.0, -9.81, 0.0))
        mbs.SolveDynamic(exudyn_settings(SolverSettings(t_end=2e-3, step=1e-5, output_step=1e-5)))
        nodes = [int(n) for n in mbs.GetObjectParameter(body.body, "nodeNumbers")]
        s = np.concatenate([np.asarray(mbs.GetNodeOutput(nd, exu.OutputVariableType.Coordinates), float)
                            for nd in nodes])
        q[dec] = body.reduction_coordinates(s)
    nb = 6 * 3
    tilt_and_shift = np.delete(np.arange(len(q[False])), np.arange(5, nb, 6))  # all but the spin angles
    ref = q[False][tilt_and_shift]
    assert np.abs(ref).max() > 1e-7  # it sagged and vibrated
    np.testing.assert_allclose(q[True][tilt_and_shift], ref, rtol=0, atol=1e-9 * np.abs(ref).max())


def test_the_kinetic_split_and_labels_do_not_depend_on_the_coordinates(shaft):
    out = {}
    for dec in (False, True):
        _, mbs, body = supported(shaft, dec, beta=0.0)
        out[dec] = linear_modes(SimpleNamespace(mbs=mbs, shafts={"ss": body}), f_min=1.0)
    a, b = out[False], out[True]
    np.testing.assert_allclose(b.frequencies, a.frequencies, rtol=1e-8)
    for kind in a.kinetic:
        np.testing.assert_allclose(b.kinetic[kind], a.kinetic[kind], rtol=0, atol=1e-7)
    assert b.labels == a.labels
    assert set(a.labels) >= {"torsion ss"}  # the split is exercised: a torsion and a bending mode
    assert any(lbl.startswith("bending") for lbl in a.labels)
