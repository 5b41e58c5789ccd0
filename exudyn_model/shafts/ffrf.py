"""The FFRF plumbing of every flexible body (transmission shafts and the crankshaft).

Exudyn's ``ObjectFFRFreducedOrder`` needs mass-weighted projections of the mode
basis (``ObjectFFRFreducedOrderInterface``), which need the full mass matrix; they
are computed once while it exists (:func:`exudyn_arrays`, a ``fem.pipeline``
`extra` product via :func:`ffrf_precompute`), cached with the reduced model, and
turned back into an interface object by :func:`ffrf_interface`.

Mean-axis frame (docs/performance.md): the Craig-Bampton basis Psi is projected
mass-orthogonal to the rigid-body modes Phi, Psi - Phi (Phi^T M Phi)^-1 Phi^T M Psi;
the same model, but the frame-mode mass coupling vanishes and the Newton Jacobian
of a spinning body stays valid much longer. ``frame = "interface"`` keeps the
basis as reduced (the frame on the first seat, as Exudyn's Craig-Bampton examples).

Seat nodes (:func:`seat_node_rows`): an RBE2 seat ring moves rigidly in every mode, so
points rigidly attached to it (the seat centre, three points at 120 deg on the ring
circle) have exact mode-basis rows u = t + theta x (p - c), with (t, theta) the ring's
rigid motion per mode (least squares over the ring nodes, exact for a rigid ring). They
are appended to the FFRF object's basis as massless nodes (no mass, no stiffness: the
mass-weighted arrays do not change), so a seat's position marker reads one node and its
rigid marker three instead of two and four mesh nodes; Exudyn's marker cost grows with
the number of marker nodes (docs/performance.md, issue 13).
"""
from __future__ import annotations

from exudyn.FEM import ObjectFFRFreducedOrderInterface
import numpy as np

from fem.assembly import assemble_mass
from fem.ffrf_terms import ffrf_terms
from fem.pipeline import ReducedShaft
from fem.reduction import rigid_body_modes

FFRF_FRAMES = ("mean_axis", "interface")
NODE_TYPES = ("ep", "rxyz")
# keys of ObjectFFRFreducedOrderInterface.GetDictionary() that are arrays
FFRF_ARRAYS = ("modeBasis", "massMatrixReduced", "stiffnessMatrixReduced", "xRef", "inertiaLocal", "Mtt",
               "chiU", "chiUtilde", "mPsiTildePsi", "mPsiTildePsiTilde", "mPhitTPsi", "mPhitTPsiTilde",
               "mXRefTildePsi", "mXRefTildePsiTilde")


class FEMData:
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


def mean_axis_basis(nodes: np.ndarray, M, Psi: np.ndarray) -> np.ndarray:
    """Mass-orthogonal projection of the mode basis `Psi` (3N x m) off the
    rigid-body modes: Psi - Phi (Phi^T M Phi)^-1 Phi^T M Psi (mean-axis
    conditions, module docstring); M: (3N x 3N) mass matrix [kg]."""
    Phi = rigid_body_modes(nodes)
    MPhi = M @ Phi
    C = np.linalg.solve(Phi.T @ MPhi, MPhi.T @ np.asarray(Psi, float))
    return np.asarray(Psi, float) - Phi @ C


def exudyn_arrays(nodes, K, M, Psi, stiffness_reduced=None) -> dict[str, np.ndarray]:
    """Exudyn's FFRF reduced-order precomputations for the basis Psi (3N x m); K None:
    a given reduced stiffness ``stiffness_reduced`` = Psi^T K Psi is used instead. Computed by
    fem.ffrf_terms (the same arrays as ObjectFFRFreducedOrderInterface(FEMData(...)), vectorized;
    Exudyn's per-node Python loops took seconds per shaft, docs/performance.md)."""
    if stiffness_reduced is None and K is None:
        stiffness_reduced = np.zeros((np.shape(Psi)[1],) * 2)
    d = ffrf_terms(nodes, M, Psi, K if stiffness_reduced is None else None, stiffness_reduced)
    out = {k: np.asarray(d[k], dtype=float) for k in FFRF_ARRAYS}
    out["infoList"] = np.asarray(d["infoList"], dtype=np.int64)
    out["totalMass"] = np.asarray(d["totalMass"], dtype=float)
    return out


def ffrf_precompute(mesh, K, M, cb) -> dict[str, np.ndarray]:
    """The mean-axis FFRF precomputations of a reduced shaft, an `extra` product for
    :func:`fem.pipeline.reduce_shaft` (the interface-frame arrays, an A/B option, are
    computed on demand by :func:`ffrf_arrays`)."""
    out = exudyn_arrays(mesh.nodes, K, M, mean_axis_basis(mesh.nodes, M, cb.mode_basis))
    out["frameType"] = np.asarray("mean_axis")
    return out


def ffrf_arrays(reduced: ReducedShaft, frame: str = "mean_axis") -> dict[str, np.ndarray]:
    """The FFRF precomputations of `reduced` for the floating frame `frame`
    ("mean_axis": from the cache entry; "interface": computed here from the mesh's
    mass matrix)."""
    if frame not in FFRF_FRAMES:
        raise ValueError(f"frame must be one of {FFRF_FRAMES}, got {frame!r}")
    a = reduced.extra.get("ffrf")
    if a is None:
        raise ValueError("reduced shaft lacks the 'ffrf' precomputations: call reduce_shaft(..., "
                         "extra={'ffrf': ffrf_precompute})")
    if frame == "mean_axis":
        return {k: a[k] for k in (*FFRF_ARRAYS, "infoList", "totalMass")}
    M = assemble_mass(reduced.mesh, reduced.geometry.material.density)
    return exudyn_arrays(reduced.mesh.nodes, None, M, np.asarray(reduced.model.mode_basis),
                         stiffness_reduced=reduced.model.stiffness_reduced)


RING_RIGIDITY_TOLERANCE = 1e-8  # relative residual of the rigid-ring fit (an RBE2 ring: ~1e-15)


def _skew(d: np.ndarray) -> np.ndarray:
    """The cross-product matrix of d: skew(d) @ x = d x x."""
    return np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])


def seat_node_rows(basis: np.ndarray, nodes: np.ndarray, ring: np.ndarray, center, points) -> np.ndarray:
    """Mode-basis rows (3k x m) of the points `points` (k x 3, local [m]) rigidly attached
    to the seat ring `ring` (node indices) about `center` (module docstring): per mode the
    ring's rigid motion u_i = t + theta x (x_i - c) is fitted over the ring nodes and
    evaluated at the points. Raises ValueError if the ring does not move rigidly in the
    basis (relative residual above RING_RIGIDITY_TOLERANCE)."""
    ring = np.asarray(ring, int)
    c = np.asarray(center, float)
    basis = np.asarray(basis, float)
    A = np.vstack([np.hstack([np.eye(3), -_skew(nodes[i] - c)]) for i in ring])
    U = basis.reshape(-1, 3, basis.shape[1])[ring].reshape(3 * len(ring), -1)
    X, *_ = np.linalg.lstsq(A, U, rcond=None)
    resid = np.linalg.norm(A @ X - U) / max(np.linalg.norm(U), 1e-300)
    if resid > RING_RIGIDITY_TOLERANCE:
        raise ValueError(f"seat ring does not move rigidly in the mode basis (relative residual {resid:.2e}): "
                         "seat nodes need RBE2 seat interfaces")
    return np.vstack([np.hstack([np.eye(3), -_skew(np.asarray(p, float) - c)]) @ X for p in points])


def with_seat_nodes(arrays, rows: np.ndarray, positions: np.ndarray) -> tuple[dict, int]:
    """FFRF arrays with massless nodes appended: `rows` (3k x m) to the mode basis,
    `positions` (k x 3) to the reference positions; returns (arrays, index of the first
    new node). The mass-weighted arrays are unchanged (the nodes carry no mass)."""
    out = dict(arrays)
    n0 = len(np.asarray(arrays["xRef"])) // 3
    out["modeBasis"] = np.vstack([np.asarray(arrays["modeBasis"], float), np.asarray(rows, float)])
    out["xRef"] = np.concatenate([np.asarray(arrays["xRef"], float), np.asarray(positions, float).ravel()])
    info = np.array(arrays["infoList"], dtype=np.int64)
    info[1] = len(out["xRef"]) // 3  # number of nodes
    out["infoList"] = info
    return out, n0


def ffrf_interface(arrays, stiffness_scale: float = 1.0, node_type: str = "ep") -> ObjectFFRFreducedOrderInterface:
    """An ObjectFFRFreducedOrderInterface from FFRF arrays, the reduced stiffness scaled by
    `stiffness_scale`; frame node "ep" (Euler parameters, default) or "rxyz"."""
    if node_type not in NODE_TYPES:
        raise ValueError(f"node_type must be one of {NODE_TYPES}, got {node_type!r}")
    data = {k: np.array(arrays[k]) for k in FFRF_ARRAYS}
    data["stiffnessMatrixReduced"] = data["stiffnessMatrixReduced"] * stiffness_scale
    info = [int(i) for i in arrays["infoList"]]
    n_modes, dim = info[0], info[2]
    n_rot = 4 if node_type == "ep" else 3
    info[3:6] = [n_rot, dim + n_rot, dim + n_rot + n_modes]
    data.update(infoList=info, totalMass=float(arrays["totalMass"]), trigList=[], postProcessingModes={},
                rigidBodyNodeType="NodeType.RotationEulerParameters" if node_type == "ep"
                else "NodeType.RotationRxyz")
    cms = ObjectFFRFreducedOrderInterface()
    cms.SetWithDictionary(data)
    return cms
