"""Massless seat nodes of FFRF shafts (exudyn_model.shafts.ffrf.seat_node_rows, add_shaft(ffrf_markers=...)).

References: the FE mode basis itself (a point rigidly attached to an RBE2 seat ring, placed at a
ring node, must have that node's basis rows; at the ring's centre, the mean of opposite ring
nodes); the FFRF train with the seat markers on the ring's own mesh nodes (the model before the
seat nodes) for the dynamics.
"""
import functools

import exudyn as exu
import numpy as np
import pytest

from exudyn_model.config.params import load_train
from exudyn_model.mbs.solve import SolverSettings, linear_solver_type
from exudyn_model.shafts import body
from exudyn_model.shafts.base import ring_quadrant_nodes
from exudyn_model.shafts.ffrf import ffrf_arrays, seat_node_rows, with_seat_nodes
from exudyn_model.shafts.reduce import reduce_train_shaft
import exudyn_model.system.build as build
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.simulate import run


@pytest.fixture(scope="module")
def shaft():
    return reduce_train_shaft(load_train(), "output")


def test_seat_node_rows_are_the_ring_node_rows(shaft):
    """At a ring node's own position the rigid-ring rows equal that node's FE rows; at the centre
    they equal the mean of two opposite quadrant nodes (the old position marker)."""
    basis = np.asarray(ffrf_arrays(shaft)["modeBasis"])
    nodes = shaft.mesh.nodes
    scale = np.abs(basis).max()
    for seat in shaft.geometry.seats:
        ring = shaft.mesh.node_set(seat.name)
        c = np.array([0.0, 0.0, seat.z_center])
        picks = ring[:: max(1, len(ring) // 7)]
        rows = seat_node_rows(basis, nodes, ring, c, nodes[picks])
        expected = basis.reshape(-1, 3, basis.shape[1])[picks].reshape(-1, basis.shape[1])
        assert np.abs(rows - expected).max() <= 1e-10 * scale, seat.name
        q = ring_quadrant_nodes(nodes, ring, c)
        centre = seat_node_rows(basis, nodes, ring, c, [c])
        mid = 0.5 * (basis[3 * q[0]:3 * q[0] + 3] + basis[3 * q[2]:3 * q[2] + 3])
        assert np.abs(centre - mid).max() <= 1e-10 * scale, seat.name


def test_seat_node_rows_refuse_a_ring_that_deforms(shaft):
    basis = np.array(ffrf_arrays(shaft)["modeBasis"])
    seat = shaft.geometry.seats[0]
    ring = shaft.mesh.node_set(seat.name)
    basis[3 * ring[0], 0] += 1e-3 * np.abs(basis).max()  # one ring node leaves the rigid motion
    with pytest.raises(ValueError, match="does not move rigidly"):
        seat_node_rows(basis, shaft.mesh.nodes, ring, [0.0, 0.0, seat.z_center], [[0.0, 0.0, seat.z_center]])


def test_with_seat_nodes_appends_massless_nodes_only(shaft):
    a = ffrf_arrays(shaft)
    m = np.asarray(a["modeBasis"]).shape[1]
    out, n0 = with_seat_nodes(a, np.ones((6, m)), np.zeros((2, 3)))
    assert n0 == len(shaft.mesh.nodes) and int(out["infoList"][1]) == n0 + 2
    assert np.array_equal(out["modeBasis"][: 3 * n0], a["modeBasis"])
    for k in ("massMatrixReduced", "inertiaLocal", "mPsiTildePsi", "totalMass"):
        assert np.array_equal(out[k], a[k])


def test_auto_linear_solver_is_sparse_with_an_ffrf_shaft(shaft):
    mbs = exu.SystemContainer().AddSystem()
    body.add_shaft(mbs, shaft, (0.0, 0.0, 0.0), kind="ffrf")
    assert linear_solver_type(SolverSettings(), mbs) == exu.LinearSolverType.EigenSparse
    rigid = exu.SystemContainer().AddSystem()
    body.add_shaft(rigid, shaft, (0.0, 0.0, 0.0), kind="rigid")
    assert linear_solver_type(SolverSettings(), rigid) == exu.LinearSolverType.EXUdense


def _mesh_forces(markers, exponential_map, monkeypatch, t_end=2e-3):
    monkeypatch.setattr(build, "add_shaft", functools.partial(build.add_shaft, ffrf_markers=markers))
    monkeypatch.setattr(body, "SEAT_MARKER_EXPONENTIAL_MAP", exponential_map)
    model = build.build_train(load_train(), ModelOptions(shafts="ffrf"))
    monkeypatch.undo()
    res = run(model, SolverSettings(t_end=t_end), progress=False)
    assert res.completed
    return {p: np.asarray(res[f"mesh:{p}:force"]) for p in ("pair1", "pair2")}


@pytest.mark.parametrize("exponential_map", [2, body.SEAT_MARKER_EXPONENTIAL_MAP])
def test_train_with_seat_nodes_equals_the_ring_node_markers(exponential_map, monkeypatch):
    """Same model, other marker nodes (and the default rotation map of the seat markers against
    Exudyn's default 2, the tangent map on the angular velocity): the mesh forces agree with the
    ring-node markers of Exudyn's default to 1e-6 of their RMS (measured: 1e-8 and 1e-7)."""
    ring, seat = _mesh_forces("ring", 2, monkeypatch), _mesh_forces("seat", exponential_map, monkeypatch)
    for p in ring:
        rms = np.sqrt(np.mean(ring[p] ** 2))
        assert np.sqrt(np.mean((seat[p] - ring[p]) ** 2)) <= 1e-6 * rms, p
