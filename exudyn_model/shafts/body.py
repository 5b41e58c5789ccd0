"""Shaft bodies in Exudyn: one entry point, :func:`add_shaft`, for the three kinds.

* ``"rotor"`` (default of the train): the stationary-frame Craig-Bampton rotor
  (exudyn_model.shafts.rotor, docs/rotor_body.md);
* ``"ffrf"``: ``ObjectFFRFreducedOrder`` (exudyn_model.shafts.ffrf), the reference;
* ``"rigid"``: a rigid body with the FE mass and inertia of the same reduced model.

Seat markers of an FFRF body use four nodes of the seat's interface ring at
90 deg spacing with equal weights. With RBE2 interfaces the ring moves
rigidly in every mode, so four nodes give the exact seat motion at a fraction
of the cost of an all-node marker (docs/fem.md, "interfaces"); the position
markers use two opposite nodes of the four, which is just as exact (the
midpoint of a rigidly moving diameter is the ring centre). Floating frame of an
FFRF body: "mean_axis" (default) or "interface" (exudyn_model.shafts.ffrf;
Euler-parameter frame nodes, docs/performance.md).

FFRF seat markers (``ffrf_markers``): "seat" (default) puts them on massless seat nodes
appended to the FFRF basis (exudyn_model.shafts.ffrf.seat_node_rows: the centre for the
position marker, three points at 120 deg on the ring circle for the rigid marker; exact
for RBE2 rings, fewer marker nodes); "ring" uses the ring's own mesh nodes as above.
"""
from __future__ import annotations

import exudyn as exu
from exudyn.itemInterface import (MarkerBodyPosition, MarkerBodyRigid, MarkerSuperElementPosition,
                                  MarkerSuperElementRigid)
from exudyn.utilities import RigidBodyInertia
import numpy as np

from exudyn_model.shafts.base import SHAFT_BODY_KINDS, ShaftBody, ring_quadrant_nodes
from exudyn_model.shafts.ffrf import FFRF_FRAMES, ffrf_arrays, ffrf_interface, seat_node_rows, with_seat_nodes
from exudyn_model.shafts.rotor import add_rotor_shaft
from fem.pipeline import ReducedShaft

FFRF_MARKERS = ("seat", "ring")
# Exudyn's MarkerSuperElementRigid.rotationsExponentialMap for the FFRF seat markers: 1 = exponential map
# for the rotation, linear angular velocity (Exudyn's default 2 adds the tangent map to the angular
# velocity; the seat's modal rotations are <= 1e-4 rad, and the mesh forces agree to 0.01 N of 24 kN
# RMS; 0, the linearized rotation matrix, is 12 N off); docs/performance.md, "FFRF speed"
SEAT_MARKER_EXPONENTIAL_MAP = 1


def add_shaft(mbs, reduced: ReducedShaft, origin, *, kind: str = "ffrf", omega: float = 0.0,
              stiffness_scale: float = 1.0, stiffness_damping: float = 3e-6, gravity=(0.0, 0.0, 0.0),
              frame: str = "mean_axis", ffrf_markers: str = "seat") -> ShaftBody:
    """Add one shaft to `mbs`.

    origin: global position of the shaft's local origin (axis along global z)
    [m]; omega: initial spin about z [rad/s]; stiffness_scale: factor on the
    reduced stiffness (FFRF only; 1e4 makes it practically rigid);
    stiffness_damping: stiffness-proportional Rayleigh factor beta [s] of the
    modal coordinates (zeta = beta omega_n / 2; 3e-6 s gives 1 % at 1 kHz);
    frame: FFRF floating frame, "mean_axis" (default, fast) or "interface"
    (the first seat, as in Exudyn's Craig-Bampton examples; see the module
    docstring); ffrf_markers: FFRF seat markers on massless seat nodes ("seat", default)
    or on the ring's mesh nodes ("ring"; module docstring).
    """
    if kind not in SHAFT_BODY_KINDS:
        raise ValueError(f"kind must be one of {SHAFT_BODY_KINDS}, got {kind!r}")
    if not stiffness_scale > 0:
        raise ValueError(f"stiffness_scale must be > 0, got {stiffness_scale!r}")
    if kind == "rotor":
        return add_rotor_shaft(mbs, reduced, origin, omega=omega, stiffness_scale=stiffness_scale,
                               stiffness_damping=stiffness_damping, gravity=gravity)
    if frame not in FFRF_FRAMES:
        raise ValueError(f"frame must be one of {FFRF_FRAMES}, got {frame!r}")
    if ffrf_markers not in FFRF_MARKERS:
        raise ValueError(f"ffrf_markers must be one of {FFRF_MARKERS}, got {ffrf_markers!r}")
    geom, cb, mesh = reduced.geometry, reduced.model, reduced.mesh
    origin = np.asarray(origin, float)
    w = [0.0, 0.0, float(omega)]
    seats = [s.name for s in geom.seats]
    quads = {}
    for s in seats:
        ring = mesh.node_set(s)
        center = np.array([0.0, 0.0, geom.seat(s).z_center])
        quads[s] = ring_quadrant_nodes(mesh.nodes, ring, center)
    body = ShaftBody(name=geom.name, kind=kind, body=-1, frame_node=-1, modal_node=None, mass=cb.mass,
                     polar_inertia=float(cb.inertia[2, 2]))
    if kind == "ffrf":
        arrays = ffrf_arrays(reduced, frame)
        mode_basis = np.asarray(arrays["modeBasis"])
        marker_nodes = {s: ([int(i) for i in quads[s]], [int(quads[s][0]), int(quads[s][2])]) for s in seats}
        if ffrf_markers == "seat":
            arrays, marker_nodes = _seat_nodes(arrays, mesh, geom, seats, quads)
        cms = ffrf_interface(arrays, stiffness_scale)
        d = cms.AddObjectFFRFreducedOrder(mbs, positionRef=list(origin), initialVelocity=[0.0, 0.0, 0.0],
                                          initialAngularVelocity=w, stiffnessProportionalDamping=stiffness_damping,
                                          gravity=list(gravity), name=geom.name)
        body.body, body.frame_node, body.modal_node = d["oFFRFreducedOrder"], d["nRigidBody"], d["nGenericODE2"]
        body.frame, body.mode_basis = frame, mode_basis
        for s in seats:
            rigid, position = marker_nodes[s]
            body.seat_markers[s] = mbs.AddMarker(MarkerSuperElementRigid(
                bodyNumber=body.body, meshNodeNumbers=rigid, weightingFactors=[1.0 / len(rigid)] * len(rigid),
                rotationsExponentialMap=SEAT_MARKER_EXPONENTIAL_MAP))
            body.seat_position_markers[s] = mbs.AddMarker(MarkerSuperElementPosition(
                bodyNumber=body.body, meshNodeNumbers=position, weightingFactors=[1.0 / len(position)] * len(position)))
    else:
        com = cb.center_of_mass
        J_com = cb.inertia - cb.mass * (np.dot(com, com) * np.eye(3) - np.outer(com, com))
        inertia = RigidBodyInertia(mass=cb.mass, inertiaTensor=J_com)
        r = mbs.CreateRigidBody(inertia=inertia, referencePosition=list(origin + com), initialAngularVelocity=w,
                                gravity=list(gravity), nodeType=exu.NodeType.RotationEulerParameters,
                                name=geom.name, returnDict=True)
        body.body, body.frame_node = r["bodyNumber"], r["nodeNumber"]
        for s in seats:
            local = list(np.array([0.0, 0.0, geom.seat(s).z_center]) - com)
            body.seat_markers[s] = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body.body, localPosition=local))
            body.seat_position_markers[s] = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body.body,
                                                                             localPosition=local))
    for s in seats:
        body.seat_positions[s] = origin + np.array([0.0, 0.0, geom.seat(s).z_center])
        body.seat_mesh_nodes[s] = quads[s]
    return body


def _seat_nodes(arrays, mesh, geom, seats, quads):
    """FFRF arrays with the massless seat nodes of every seat appended (module docstring)
    and seat -> (rigid-marker nodes, position-marker nodes)."""
    rows, points, picks = [], [], {}
    n = len(mesh.nodes)
    basis = np.asarray(arrays["modeBasis"], float)[: 3 * n]
    for s in seats:
        c = np.array([0.0, 0.0, geom.seat(s).z_center])
        r = float(np.mean(np.linalg.norm(mesh.nodes[quads[s]][:, :2], axis=1)))
        pts = [c] + [c + r * np.array([np.cos(a), np.sin(a), 0.0]) for a in (0.0, 2 * np.pi / 3, 4 * np.pi / 3)]
        rows.append(seat_node_rows(basis, mesh.nodes, mesh.node_set(s), c, pts))
        k = n + len(points)
        picks[s] = ([k + 1, k + 2, k + 3], [k])
        points.extend(pts)
    out, _ = with_seat_nodes(arrays, np.vstack(rows), np.array(points))
    return out, picks
