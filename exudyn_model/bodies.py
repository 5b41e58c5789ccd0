"""Shaft bodies in Exudyn: flexible (ObjectFFRFreducedOrder) or rigid, one interface.

Both kinds are built from the same :class:`fem.pipeline.ReducedShaft`, so
the rigid variant has exactly the FE mass and inertia, and both expose a
rigid marker and a position marker at every seat centre. Connectors only
ever see those markers, so the rest of the train does not know which kind a
shaft is.

Seat markers of an FFRF body use four nodes of the seat's interface ring at
90 deg spacing with equal weights. With RBE2 interfaces the ring moves
rigidly in every mode, so four nodes give the exact seat motion at a fraction
of the cost of an all-node marker (docs/fem.md, "interfaces"); the position
markers use two opposite nodes of the four, which is just as exact (the
midpoint of a rigidly moving diameter is the ring centre) and cheaper
(docs/performance.md).

Floating frame of an FFRF body (``frame``): "mean_axis" (default) or
"interface". The Craig-Bampton basis Psi keeps its reference interface fixed,
so with ``frame="interface"`` the frame is that interface and the frame-mode
mass coupling (mPhitTPsi, mXRefTildePsi) is large; it is expressed through
the frame's rotation matrix, so for a shaft spinning at 200-470 rad/s the
Newton Jacobian is outdated after 2-3 steps of 1e-5 s (measured:
docs/performance.md). "mean_axis" removes the rigid-body content of every
mode by mass-orthogonal projection (Buckens / Tisserand mean-axis
conditions, Canavin & Likins 1977, J. Spacecraft 14(12); Schwertassek &
Wallrapp, Dynamik flexibler Mehrkoerpersysteme, 1999, Sec. 6.1):

    Psi_m = Psi - Phi (Phi^T M Phi)^-1 Phi^T M Psi,    Phi = rigid-body modes

so Phi^T M Psi_m = 0 (mPhitTPsi = mXRefTildePsi = 0) and the Jacobian stays
valid for ~50 steps. span(Phi, Psi_m) = span(Phi, Psi): the same model, the
modal coordinates keep their Craig-Bampton meaning (interface motion
relative to the reference interface, u_rel = Psi q); only the frame moves
from the reference interface to the mean axis (by the small rigid motion
of the deformation). Frame rotation: Euler parameters (Exudyn's
ObjectFFRFreducedOrder with Rxyz frame nodes misses the G_t theta_t terms,
measured in docs/performance.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fem.pipeline import ReducedShaft
from fem.reduction import rigid_body_modes

FFRF_FRAMES = ("mean_axis", "interface")
SHAFT_BODY_KINDS = ("ffrf", "rigid", "rotor")

# keys of ObjectFFRFreducedOrderInterface.GetDictionary() that are arrays
_FFRF_ARRAYS = ("modeBasis", "massMatrixReduced", "stiffnessMatrixReduced", "xRef", "inertiaLocal", "Mtt",
                "chiU", "chiUtilde", "mPsiTildePsi", "mPsiTildePsiTilde", "mPhitTPsi", "mPhitTPsiTilde",
                "mXRefTildePsi", "mXRefTildePsiTilde")
# prefix of the interface-frame arrays stored next to the mean-axis ones (modeBasis: cb.mode_basis)
_IF = "interface_"


class _FEMData:
    """The part of exudyn.FEM.FEMinterface that ObjectFFRFreducedOrderInterface reads."""

    def __init__(self, nodes, K, M, Psi):
        self.modeBasis = {"matrix": np.asarray(Psi), "type": "HCBmodes"}
        self.postProcessingModes = {}
        self._nodes, self._K, self._M = np.asarray(nodes), K, M

    def GetNodePositionsAsArray(self):
        return self._nodes

    def GetSurfaceTriangles6(self):
        return []

    def GetSurfaceTriangles(self):
        return []

    def GetStiffnessMatrix(self, sparse=True):
        return self._K

    def GetMassMatrix(self, sparse=True):
        return self._M


def rigid_modes(nodes: np.ndarray) -> np.ndarray:
    """(3N, 6) rigid-body modes of the mesh about the local origin (unit
    translations x, y, z, then small rotations): fem.reduction.rigid_body_modes."""
    return rigid_body_modes(nodes)


def mean_axis_basis(nodes: np.ndarray, M, Psi: np.ndarray) -> np.ndarray:
    """Mass-orthogonal projection of the mode basis `Psi` (3N x m) off the
    rigid-body modes: Psi - Phi (Phi^T M Phi)^-1 Phi^T M Psi (mean-axis
    conditions, see module docstring); M: (3N x 3N) mass matrix [kg]."""
    Phi = rigid_modes(nodes)
    MPhi = M @ Phi
    C = np.linalg.solve(Phi.T @ MPhi, MPhi.T @ np.asarray(Psi, float))
    return np.asarray(Psi, float) - Phi @ C


def _exudyn_arrays(nodes, K, M, Psi, stiffness_reduced=None) -> dict[str, np.ndarray]:
    """Exudyn's FFRF reduced-order precomputations for basis Psi (optionally
    with a given reduced stiffness Psi^T K Psi instead of K)."""
    import scipy.sparse as sp
    from exudyn.FEM import ObjectFFRFreducedOrderInterface

    if K is None:
        K = sp.csr_matrix(M.shape)
    d = ObjectFFRFreducedOrderInterface(_FEMData(nodes, K, M, Psi)).GetDictionary()
    out = {k: np.asarray(d[k], dtype=float) for k in _FFRF_ARRAYS}
    if stiffness_reduced is not None:
        out["stiffnessMatrixReduced"] = np.asarray(stiffness_reduced, float)
    out["infoList"] = np.asarray(d["infoList"], dtype=np.int64)
    out["totalMass"] = np.asarray(d["totalMass"], dtype=float)
    return out


def ffrf_precompute(mesh, K, M, cb) -> dict[str, np.ndarray]:
    """Exudyn's FFRF reduced-order precomputations (mass-weighted mode
    projections) of the mean-axis frame (``frameType = "mean_axis"``),
    computed once from the full matrices; an `extra` product for
    :func:`fem.pipeline.reduce_shaft`. (The reference-interface frame, an A/B
    option, is computed on demand by :func:`ffrf_arrays`.)"""
    out = _exudyn_arrays(mesh.nodes, K, M, mean_axis_basis(mesh.nodes, M, cb.mode_basis))
    out["frameType"] = np.asarray("mean_axis")
    return out


def ffrf_arrays(reduced: ReducedShaft, frame: str = "mean_axis") -> dict[str, np.ndarray]:
    """The FFRF precomputations of `reduced` for the floating frame `frame`
    ("mean_axis" | "interface"). A cache entry written before the mean-axis
    frame existed holds interface-frame arrays only; then the mean-axis
    arrays are computed here from the mesh's mass matrix (~2 s per shaft).
    The interface-frame arrays (an A/B option) are computed here on demand in
    the same way unless the cache entry holds them."""
    if frame not in FFRF_FRAMES:
        raise ValueError(f"frame must be one of {FFRF_FRAMES}, got {frame!r}")
    a = reduced.extra.get("ffrf")
    if a is None:
        raise ValueError("reduced shaft lacks the 'ffrf' precomputations: call reduce_shaft(..., "
                         "extra={'ffrf': ffrf_precompute})")
    new = "frameType" in a and str(np.asarray(a["frameType"])) == "mean_axis"
    if frame == "mean_axis":
        if new:
            return {k: a[k] for k in (*_FFRF_ARRAYS, "infoList", "totalMass")}
        from fem.assembly import assemble_mass

        mesh = reduced.mesh
        M = assemble_mass(mesh, reduced.geometry.material.density)
        Psi = mean_axis_basis(mesh.nodes, M, a["modeBasis"])
        return _exudyn_arrays(mesh.nodes, None, M, Psi, stiffness_reduced=a["stiffnessMatrixReduced"])
    if not new:
        return {k: a[k] for k in (*_FFRF_ARRAYS, "infoList", "totalMass")}
    if _IF + "Mtt" in a:  # cache entries of pipeline version 2 carry them
        out = {k: a[_IF + k] for k in (*_FFRF_ARRAYS, "infoList", "totalMass") if k not in ("modeBasis", "xRef")}
        out["modeBasis"], out["xRef"] = np.asarray(reduced.model.mode_basis), a["xRef"]
        return out
    from fem.assembly import assemble_mass

    M = assemble_mass(reduced.mesh, reduced.geometry.material.density)
    return _exudyn_arrays(reduced.mesh.nodes, None, M, np.asarray(reduced.model.mode_basis),
                          stiffness_reduced=reduced.model.stiffness_reduced)


def _ffrf_interface(arrays, stiffness_scale: float):
    from exudyn.FEM import ObjectFFRFreducedOrderInterface

    data = {k: np.array(arrays[k]) for k in _FFRF_ARRAYS}
    data["stiffnessMatrixReduced"] = data["stiffnessMatrixReduced"] * stiffness_scale
    data.update(infoList=[int(i) for i in arrays["infoList"]], totalMass=float(arrays["totalMass"]),
                trigList=[], postProcessingModes={}, rigidBodyNodeType="NodeType.RotationEulerParameters")
    cms = ObjectFFRFreducedOrderInterface()
    cms.SetWithDictionary(data)
    return cms


def ring_quadrant_nodes(nodes: np.ndarray, ring: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Four nodes of `ring` closest to 0, 90, 180, 270 deg about the z axis
    through `center` (a symmetric subset that represents the rigid ring)."""
    d = nodes[ring] - center
    phi = np.arctan2(d[:, 1], d[:, 0])
    picks = []
    for target in (0.0, 0.5 * np.pi, np.pi, -0.5 * np.pi):
        diff = np.abs(np.angle(np.exp(1j * (phi - target))))
        picks.append(ring[int(np.argmin(diff))])
    picks = np.array(picks)
    if len(set(picks.tolist())) != 4:
        raise ValueError("seat ring has too few nodes for a four-node marker")
    return picks


@dataclass
class ShaftBody:
    """A shaft in an Exudyn system and its seat markers.

    kind: "ffrf", "rigid" or "rotor" (exudyn_model.rotor_body); mass [kg]; polar_inertia about the shaft axis
    [kg m^2]; frame_node: rigid-body node (FFRF frame or rigid
    body node); modal_node: FFRF modal coordinates node (None when rigid);
    seat_markers: seat -> rigid marker at the seat centre; seat_position_markers:
    seat -> position marker; seat_positions: seat -> global reference position [m];
    frame: FFRF floating frame ("mean_axis" | "interface"; "" when rigid);
    mode_basis: the (3N x m) basis of the FFRF object (local displacements
    u = mode_basis q relative to the frame; None when rigid); seat_nodes: seat ->
    Rxyz node of the seat masters ("rotor" only; a gear may sit on it directly).
    """

    name: str
    kind: str
    body: int
    frame_node: int
    modal_node: int | None
    mass: float
    polar_inertia: float = 0.0
    seat_markers: dict = field(default_factory=dict)
    seat_position_markers: dict = field(default_factory=dict)
    seat_positions: dict = field(default_factory=dict)
    seat_mesh_nodes: dict = field(default_factory=dict)
    frame: str = ""
    mode_basis: np.ndarray | None = None
    seat_nodes: dict = field(default_factory=dict)


def add_shaft(mbs, reduced: ReducedShaft, origin, *, kind: str = "ffrf", omega: float = 0.0,
              stiffness_scale: float = 1.0, stiffness_damping: float = 3e-6, gravity=(0.0, 0.0, 0.0),
              frame: str = "mean_axis") -> ShaftBody:
    """Add one shaft to `mbs`.

    origin: global position of the shaft's local origin (axis along global z)
    [m]; omega: initial spin about z [rad/s]; stiffness_scale: factor on the
    reduced stiffness (FFRF only; 1e4 makes it practically rigid);
    stiffness_damping: stiffness-proportional Rayleigh factor beta [s] of the
    modal coordinates (zeta = beta omega_n / 2; 3e-6 s gives 1 % at 1 kHz);
    frame: FFRF floating frame, "mean_axis" (default, fast) or "interface"
    (the first seat, as in Exudyn's Craig-Bampton examples; see the module
    docstring).
    """
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyPosition, MarkerBodyRigid, MarkerSuperElementPosition, \
        MarkerSuperElementRigid

    if kind not in SHAFT_BODY_KINDS:
        raise ValueError(f"kind must be one of {SHAFT_BODY_KINDS}, got {kind!r}")
    if not stiffness_scale > 0:
        raise ValueError(f"stiffness_scale must be > 0, got {stiffness_scale!r}")
    if kind == "rotor":
        from exudyn_model.rotor_body import add_rotor_shaft

        return add_rotor_shaft(mbs, reduced, origin, omega=omega, stiffness_scale=stiffness_scale,
                               stiffness_damping=stiffness_damping, gravity=gravity)
    if frame not in FFRF_FRAMES:
        raise ValueError(f"frame must be one of {FFRF_FRAMES}, got {frame!r}")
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
        cms = _ffrf_interface(arrays, stiffness_scale)
        d = cms.AddObjectFFRFreducedOrder(mbs, positionRef=list(origin), initialVelocity=[0.0, 0.0, 0.0],
                                          initialAngularVelocity=w, stiffnessProportionalDamping=stiffness_damping,
                                          gravity=list(gravity), name=geom.name)
        body.body, body.frame_node, body.modal_node = d["oFFRFreducedOrder"], d["nRigidBody"], d["nGenericODE2"]
        body.frame, body.mode_basis = frame, np.asarray(arrays["modeBasis"])
        for s in seats:
            q = [int(i) for i in quads[s]]
            body.seat_markers[s] = mbs.AddMarker(MarkerSuperElementRigid(
                bodyNumber=body.body, meshNodeNumbers=q, weightingFactors=[0.25] * 4))
            body.seat_position_markers[s] = mbs.AddMarker(MarkerSuperElementPosition(
                bodyNumber=body.body, meshNodeNumbers=[q[0], q[2]], weightingFactors=[0.5, 0.5]))
    else:
        from exudyn.utilities import RigidBodyInertia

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
