"""Linearized natural modes of an assembled train, their energy split and labels.

Exudyn linearizes the system at its initial state and projects it into the
nullspace N of the constraints (``ComputeLinearizedSystem``): M_r = N^T M N,
K_r = N^T K N. The undamped modes v of (K_r, M_r) map back to all
coordinates as q = N v. A gear pair's *coupled mesh mode* is the mode in
which the mesh spring stores the largest share of the modal strain energy,
e = k0 delta^2 / (v^T K_r v), with delta = s1 - s2 the difference of the two
line-of-action coordinates of the mesh (docs/connectors.md).

``gyroscopic=True`` solves the running system instead: M q'' + D q' + K q = 0 with the
velocity matrix D of the linearization, which holds the gyroscopic matrices of the
spinning rotor shafts (Omega_0 G, exudyn_model.shafts.rotor) and of the spinning gear
bodies, so the whirl modes split into backward and forward whirl with speed. By default
only the skew part of D (gyroscopic) and the symmetric part of K enter (the conservative
gyroscopic system of a Campbell diagram); ``damped=True`` takes D and K as they are and
gives each mode its damping ratio zeta = -Re(lambda) / |lambda| and the damped frequency
Im(lambda) / 2 pi. First-order form: [[0, I], [-K, -D]] z = lambda [[I, 0], [0, M]] z
(Meirovitch, *Computational Methods in Structural Dynamics*, 1980, ch. 9).

Energy split and labels (docs/speed_sweep.md): the modal strain energy
E = Re(q^H K_s q) / 2 (K_s the symmetric part of K) is divided over the parts that store
it. Each spring connector's stiffness K_c is the change of K when the connector is
switched off (activeConnector): every mesh pair's drive flank ("mesh:<pair>"), every
flexible bearing ("bearing:<name>") and the engine's flexible coupling ("coupling"); what
remains is block-diagonal over the shafts' own coordinates ("shaft:<name>"), and any
rest is "other" (the fractions sum to 1 by construction). The modal kinetic energy
Re(conj(q_i) (M q)_i) is split by coordinate kind of the rigid-body (Rxyz) nodes:
"torsion" (spin angles theta_z), "lateral" (u_x, u_y, theta_x, theta_y), "axial" (u_z)
and "other" (modal coordinates, aux nodes). A mode's label names the part with the largest
strain energy: "mesh <pair>", "bearing <name>" (the bearings together dominate; the
largest named), "torsion coupling", and for a shaft "torsion <shaft>" when the torsion
share of the kinetic energy is at least one half, else "bending <shaft>" or
"axial <shaft>", whichever of the lateral and axial shares is larger.

The modes are those of the running system: the input-spin lock that only the
static preload needs (system.build._add_spin_lock; system.simulate.static_preload releases it
before the dynamic run) is switched off for the linearization and restored
afterwards, so the drive line (engine inertia - coupling - transmission) is free
as in the run and the lowest elastic mode is its two-inertia mode
(exudyn_model.engine.inertia), not the engine against a grounded train. The meshes are
linearized with their drive flanks in contact (the linear law of Eq. 9), coast flanks open.

`model` is a TrainModel or any object with ``mbs`` and, optionally, ``meshes``,
``bearings``, ``shafts``, ``engine`` and ``spin_lock`` of the same kinds (missing ones
are left out of the split).
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from exudyn_model.gears.mesh import linear_for_static

KINETIC_KINDS = ("lateral", "axial", "torsion", "other")
_RXYZ_KINDS = ("lateral", "lateral", "axial", "lateral", "lateral", "torsion")


@dataclass(frozen=True)
class LinearModes:
    """frequencies [Hz] (ascending, rigid-body modes < f_min left out; damped frequencies with
    ``damped=True``), mesh_energy {pair: fraction of modal strain energy in that mesh, per mode},
    shapes (n_ODE2, n_modes): the mode shapes in all ODE2 coordinates (q = N v, index with
    mbs.GetNodeODE2Index; complex for the gyroscopic system), damping_ratio (n_modes,) (zeros
    unless damped), energy {part: strain-energy fraction per mode} (module docstring),
    kinetic {kind: kinetic-energy fraction per mode} and labels (one per mode)."""

    frequencies: np.ndarray
    mesh_energy: dict
    shapes: np.ndarray | None = None
    damping_ratio: np.ndarray | None = None
    energy: dict = field(default_factory=dict)
    kinetic: dict = field(default_factory=dict)
    labels: tuple = ()

    def mesh_mode(self, pair: str) -> tuple[float, float]:
        """(frequency [Hz], energy fraction) of the coupled mesh mode of `pair`."""
        e = self.mesh_energy[pair]
        i = int(np.argmax(e))
        return float(self.frequencies[i]), float(e[i])


@contextmanager
def running_state(model):
    """Inside: the spin lock released and the meshes on their linear drive-flank law (module
    docstring); both restored on exit."""
    mbs = model.mbs
    if not mbs.systemIsConsistent:
        mbs.Assemble()
    lock = getattr(model, "spin_lock", None)
    locked = lock is not None and bool(mbs.GetObjectParameter(lock, "activeConnector"))
    meshes = getattr(model, "meshes", {}) or {}
    if locked:
        mbs.SetObjectParameter(lock, "activeConnector", False)
    # the modes of the meshing train: the drive flanks in contact (linear law), the coast flanks open;
    # the contact law at an unloaded start has open flanks and no mesh stiffness
    for mesh in meshes.values():
        linear_for_static(mbs, mesh, True)
    try:
        yield mbs
    finally:
        if locked:
            mbs.SetObjectParameter(lock, "activeConnector", True)
        for mesh in meshes.values():
            linear_for_static(mbs, mesh, False)


def _linearize(mbs):
    """(M, K, D, B): the full linearized matrices and the constraint nullspace basis (n_ODE2, n_free)."""
    out = mbs.ComputeLinearizedSystem(projectIntoConstraintNullspace=False,
                                      returnConstraintJacobian=True, returnConstraintNullspace=True)
    M, K, D = (np.asarray(x, float) for x in out[:3])
    n = M.shape[0]
    if len(out) < 5:  # no constraints: Exudyn returns M, K, D only
        return M, K, D, np.eye(n)
    C, N = (np.asarray(x, float) for x in out[3:5])
    B = N if N.shape[0] == n else N.T
    if np.abs(C.T @ B if C.shape[0] == n else C @ B).max() > 1e-6 * max(1.0, np.abs(C).max()):
        raise RuntimeError("the constraint nullspace returned by Exudyn does not annihilate the constraints")
    return M, K, D, B


def connector_groups(model) -> dict[str, list[int]]:
    """part name -> the spring connectors whose stiffness the part is (module docstring)."""
    groups = {}
    for name, mesh in (getattr(model, "meshes", {}) or {}).items():
        groups[f"mesh:{name}"] = [mesh.spring]
    for name, brg in (getattr(model, "bearings", {}) or {}).items():
        if getattr(brg, "kind", "") != "rigid":  # ideal supports are joints: no strain energy
            groups[f"bearing:{name}"] = list(brg.objects)
    body = getattr(getattr(model, "engine", None), "body", None)
    if getattr(body, "coupling", None) is not None:
        groups["coupling"] = [body.coupling]
    return groups


def part_stiffness(model, mbs, K: np.ndarray) -> dict[str, np.ndarray]:
    """part -> its symmetric stiffness in all ODE2 coordinates: K minus K with the part's connectors off."""
    parts = {}
    for part, objects in connector_groups(model).items():
        for o in objects:
            mbs.SetObjectParameter(o, "activeConnector", False)
        try:
            K_off = np.asarray(mbs.ComputeLinearizedSystem()[1], float)
        finally:
            for o in objects:
                mbs.SetObjectParameter(o, "activeConnector", True)
        Kp = K - K_off
        parts[part] = 0.5 * (Kp + Kp.T)
    return parts


def _node_coordinates(mbs, node) -> np.ndarray:
    n = len(np.atleast_1d(mbs.GetNodeParameter(node, "referenceCoordinates")))
    return mbs.GetNodeODE2Index(node) + np.arange(n)


def shaft_coordinates(model, mbs) -> dict[str, np.ndarray]:
    """shaft name -> the ODE2 indices of its own coordinates (rotor: seat nodes and modal
    node; FFRF: frame and modal node; rigid: its node)."""
    out = {}
    for name, body in (getattr(model, "shafts", {}) or {}).items():
        nodes = list(body.seat_nodes.values()) if body.seat_nodes else [body.frame_node]
        if body.modal_node is not None:
            nodes.append(body.modal_node)
        out[name] = np.unique(np.concatenate([_node_coordinates(mbs, nd) for nd in nodes]))
    return out


def interior_couplings(model, mbs) -> list:
    """(seat ODE2 indices, modal ODE2 indices, A) of every rotor shaft with interior_coupling
    (exudyn_model.shafts.rotor: Exudyn's modal coordinates eta' = eta + A s_b)."""
    out = []
    for body in (getattr(model, "shafts", {}) or {}).values():
        A = getattr(body, "interior_coupling", None)
        if A is None:
            continue
        nodes = [int(n) for n in mbs.GetObjectParameter(body.body, "nodeNumbers")]
        idx_b = np.concatenate([_node_coordinates(mbs, nd) for nd in nodes[:-1]])
        out.append((idx_b, _node_coordinates(mbs, nodes[-1]), np.asarray(A)))
    return out


def coordinate_kinds(mbs, n: int) -> np.ndarray:
    """Kind of each ODE2 coordinate (KINETIC_KINDS): from the Rxyz nodes, the rest "other"."""
    kinds = np.full(n, "other", dtype=object)
    for nd in range(mbs.systemData.NumberOfNodes()):
        if str(mbs.GetNode(nd)["nodeType"]) == "RigidBodyRxyz":
            i0 = mbs.GetNodeODE2Index(nd)
            kinds[i0:i0 + 6] = _RXYZ_KINDS
    return kinds


def _quadratic(Q, AQ):
    """Re(q^H A q) per column q of Q, given AQ = A Q."""
    return np.real(np.einsum("ij,ij->j", Q.conj(), AQ))


def energy_split(Q, K, M, parts, shafts, kinds, couplings=()) -> tuple[dict, dict]:
    """(strain fractions {part: (n_modes,)}, kinetic fractions {kind: (n_modes,)}) of shapes Q
    (n_ODE2, n_modes) (module docstring). couplings: (seat indices, modal indices, A) of the rotor
    shafts whose Exudyn modal coordinates are eta' = eta + A s_b (:func:`interior_couplings`): the
    kinetic split is per coordinate, so it is taken in the reduction's coordinates [s_b, eta]."""
    Ks = 0.5 * (K + K.T)
    total = _quadratic(Q, Ks @ Q)
    strain = {}
    rest = Ks.copy()
    for part, Kp in parts.items():
        strain[part] = _quadratic(Q, Kp @ Q) / total
        rest -= Kp
    for name, idx in shafts.items():
        R = rest[np.ix_(idx, idx)]
        strain[f"shaft:{name}"] = _quadratic(Q[idx], R @ Q[idx]) / total
    strain["other"] = 1.0 - sum(strain.values())
    MQ = M @ Q
    if couplings:  # rotor shafts' eta' = eta + A s_b: the split in the reduction's coordinates (shafts.rotor)
        Q, MQ = Q.copy(), MQ.copy()
        for idx_b, idx_i, A in couplings:
            Q[idx_i] -= A @ Q[idx_b]  # eta = eta' - A s_b
            MQ[idx_b] += A.T @ MQ[idx_i]  # M q in those coordinates: T^-T (M q), T^-T = [[I, A^T], [0, I]]
    per = np.real(Q.conj() * MQ)
    kin_total = per.sum(axis=0)
    kinetic = {k: per[kinds == k].sum(axis=0) / kin_total for k in KINETIC_KINDS}
    return strain, kinetic


def mode_label(strain: dict, kinetic: dict, j: int) -> str:
    """Label of mode j from its energy split (module docstring)."""
    groups = {}
    for part, e in strain.items():
        key = "bearings" if part.startswith("bearing:") else part
        groups[key] = groups.get(key, 0.0) + float(e[j])
    top = max(groups, key=groups.get)
    if top.startswith("mesh:"):
        return f"mesh {top[5:]}"
    if top == "bearings":
        name = max((p for p in strain if p.startswith("bearing:")), key=lambda p: strain[p][j])
        return f"bearing {name[8:]}"
    if top == "coupling":
        return "torsion coupling"
    if top.startswith("shaft:"):
        shaft = top[6:]
        if kinetic["torsion"][j] >= 0.5:
            return f"torsion {shaft}"
        return f"{'axial' if kinetic['axial'][j] > kinetic['lateral'][j] else 'bending'} {shaft}"
    return "other"


def _undamped(M, K, B):
    Mr, Kr = B.T @ M @ B, B.T @ K @ B
    Ks = 0.5 * (Kr + Kr.T)
    # general eigensolver: the projected mass matrix of Euler-parameter nodes need not be
    # numerically positive definite; the physical modes have real, positive w^2
    w2, V = sla.eig(Ks, Mr)
    ok = np.isfinite(w2) & (np.abs(w2.imag) <= 1e-6 * np.abs(w2.real) + 1e-9)
    w2, V = w2[ok].real, V[:, ok].real
    order = np.argsort(w2)
    w2, V = w2[order], V[:, order]
    f = np.sign(w2) * np.sqrt(np.abs(w2)) / (2 * np.pi)
    return f, np.zeros_like(f), V


def _running(M, K, D, B, damped: bool):
    Mr, Kr, Dr = B.T @ M @ B, B.T @ K @ B, B.T @ D @ B
    if not damped:
        Kr, Dr = 0.5 * (Kr + Kr.T), 0.5 * (Dr - Dr.T)
    n = Mr.shape[0]
    I, Z = np.eye(n), np.zeros((n, n))
    lam, W = sla.eig(np.block([[Z, I], [-Kr, -Dr]]), np.block([[I, Z], [Z, Mr]]))
    ok = np.isfinite(lam) & (lam.imag > 0)
    lam, V = lam[ok], W[:n, ok]
    order = np.argsort(lam.imag)
    lam, V = lam[order], V[:, order]
    return lam.imag / (2 * np.pi), -lam.real / np.abs(lam), V


def linear_modes(model, f_min: float = 1.0, gyroscopic: bool = False, damped: bool = False) -> LinearModes:
    """Modes of the assembled TrainModel at its initial state, spin lock released and the
    meshes' drive flanks in contact (module docstring): undamped (K, M) by default; with
    `gyroscopic` the running system with the gyroscopic matrices (and with `damped` its full
    damping); with energy split and labels."""
    if damped and not gyroscopic:
        raise ValueError("damped=True needs gyroscopic=True (the damped system has the velocity matrix)")
    with running_state(model) as mbs:
        M, K, D, B = _linearize(mbs)
        parts = part_stiffness(model, mbs, K)
    if gyroscopic:
        f, zeta, V = _running(M, K, D, B, damped)
    else:
        f, zeta, V = _undamped(M, K, B)
    keep = f >= f_min
    f, zeta, V = f[keep], zeta[keep], V[:, keep]
    Q = B @ V
    strain, kinetic = energy_split(Q, K, M, parts, shaft_coordinates(model, mbs), coordinate_kinds(mbs, M.shape[0]),
                                   interior_couplings(model, mbs))
    total = _quadratic(Q, 0.5 * (K + K.T) @ Q)
    mesh_energy = {}
    for name, mesh in (getattr(model, "meshes", {}) or {}).items():
        i1 = mbs.GetNodeODE2Index(mesh.aux_nodes[0])
        i2 = mbs.GetNodeODE2Index(mesh.aux_nodes[1])
        mesh_energy[name] = mesh.law.k0 * np.abs(Q[i1] - Q[i2]) ** 2 / total
    labels = tuple(mode_label(strain, kinetic, j) for j in range(len(f)))
    return LinearModes(f, mesh_energy, Q, zeta, strain, kinetic, labels)
