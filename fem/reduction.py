"""Hurty/Craig-Bampton reduction with RBE2 (rigid) seat interfaces.

Each interface is a set of mesh nodes that moves as a rigid body (RBE2): the
3 displacements of node p are ``u_p = u_c + theta_c x (x_p - x_c)`` with the
6 master coordinates (u_c, theta_c) at the node-set centroid x_c. The reduced
basis is the classic Craig-Bampton one (Craig & Bampton, AIAA J. 6 (1968)
1313; Craig & Kurdila, *Fundamentals of Structural Dynamics*, 2006, ch. 18):

* static (constraint) modes: unit motion of one boundary master, all other
  boundary masters fixed, interior DOFs statically condensed,
  ``u_i = -K_ii^-1 K_ib``;
* fixed-interface normal modes: the lowest eigenmodes of (K_ii, M_ii) with
  every boundary master fixed.

By default all six masters of an interface are boundary DOFs (classic
Craig-Bampton). ``components`` keeps only the loaded ones (e.g. u_x, u_y at a
radial bearing, theta_z at a torque seat) as boundary DOFs and treats the
other masters of the still rigid ring as interior DOFs: fewer static modes
for the same static exactness at the loads (Craig & Kurdila 2006, sec. 18.3).

As in ``exudyn.FEM.FEMinterface.ComputeHurtyCraigBamptonModes(RBE2,
excludeRigidBodyMotion=True)`` the static modes of the first interface are
left out: in the FFRF body the floating frame carries that interface's rigid
motion, so the basis holds ``6 (n_interfaces - 1) + n_eigenmodes`` modes (fewer with
``components``) and every mode vanishes on the first interface. The result matches the layout of
``FEMinterface.modeBasis['matrix']`` (3N x m, DOFs interleaved per node).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fem.sparse_solve import factorize


def _ro(a) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


def rigid_map(points: np.ndarray, center: np.ndarray) -> np.ndarray:
    """(3n, 6) matrix mapping (u_c, theta_c) to the displacements of `points`
    moving rigidly about `center` (small rotations): u = u_c - (x - x_c)~ theta."""
    d = np.asarray(points, float) - np.asarray(center, float)
    n = len(d)
    T = np.zeros((n, 3, 6))
    T[:, 0, 0] = T[:, 1, 1] = T[:, 2, 2] = 1.0
    # theta x d = [ty dz - tz dy, tz dx - tx dz, tx dy - ty dx]
    T[:, 0, 4], T[:, 0, 5] = d[:, 2], -d[:, 1]
    T[:, 1, 3], T[:, 1, 5] = -d[:, 2], d[:, 0]
    T[:, 2, 3], T[:, 2, 4] = d[:, 1], -d[:, 0]
    return T.reshape(3 * n, 6)


def node_dofs(node_idx: np.ndarray) -> np.ndarray:
    """Interleaved DOF indices [3i, 3i+1, 3i+2, ...] of the given nodes."""
    idx = np.asarray(node_idx, dtype=np.int64)
    return (3 * idx[:, None] + np.arange(3)[None, :]).ravel()


def rigid_body_modes(nodes: np.ndarray, center=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(3N, 6) rigid-body translations and small rotations of the whole mesh."""
    return rigid_map(nodes, np.asarray(center, float))


@dataclass(frozen=True, eq=False)
class CraigBamptonModel:
    """A Craig-Bampton reduced body (all arrays read-only, SI units).

    mode_basis:        (3N, m) Psi, static modes of interfaces 2..n then
                       fixed-interface eigenmodes
    interface_names:   names of the interfaces (seats); the first is the
                       FFRF reference
    interface_nodes:   node indices of each interface
    interface_centers: (n_I, 3) centroids of the interface nodes [m]
    fixed_interface_frequencies: [Hz] of the kept eigenmodes
    stiffness_reduced, mass_reduced: Psi^T K Psi, Psi^T M Psi
    mass [kg], center_of_mass [m], inertia (3x3 about the mesh origin) [kg m^2]
    free_basis_stiffness, free_basis_mass: K, M projected on [rigid modes, Psi]
                       (6 + m square), for free-free frequencies of the reduced body
    boundary_components: per interface 2..n, the master components (0..5 =
                       u_x, u_y, u_z, theta_x, theta_y, theta_z) with a static mode
    """

    nodes: np.ndarray
    mode_basis: np.ndarray
    interface_names: tuple[str, ...]
    interface_nodes: tuple[np.ndarray, ...]
    interface_centers: np.ndarray
    n_static: int
    n_eigen: int
    fixed_interface_frequencies: np.ndarray
    stiffness_reduced: np.ndarray
    mass_reduced: np.ndarray
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    free_basis_stiffness: np.ndarray
    free_basis_mass: np.ndarray
    boundary_components: tuple[tuple[int, ...], ...] = ()

    @property
    def n_modes(self) -> int:
        return self.mode_basis.shape[1]

    def interface(self, name: str) -> int:
        try:
            return self.interface_names.index(name)
        except ValueError:
            raise KeyError(f"no interface '{name}' (interfaces: {list(self.interface_names)})") from None

    def free_frequencies(self) -> np.ndarray:
        """Free-free natural frequencies [Hz] of the reduced body, without the
        6 rigid-body modes."""
        w2 = sla.eigh(self.free_basis_stiffness, self.free_basis_mass, eigvals_only=True)
        return np.sqrt(np.abs(np.sort(w2)[6:])) / (2 * np.pi)

    def free_modes(self) -> tuple[np.ndarray, np.ndarray]:
        """(frequencies [Hz], full-field shapes (3N, k)) of the free-free reduced
        body, rigid-body modes left out."""
        w2, v = sla.eigh(self.free_basis_stiffness, self.free_basis_mass)
        order = np.argsort(w2)[6:]
        B = np.hstack([rigid_body_modes(self.nodes), self.mode_basis])
        return np.sqrt(np.abs(w2[order])) / (2 * np.pi), B @ v[:, order]

    def as_arrays(self) -> dict[str, np.ndarray]:
        """Plain arrays for an .npz cache (inverse: :meth:`from_arrays`)."""
        d = {k: getattr(self, k) for k in (
            "nodes", "mode_basis", "interface_centers", "fixed_interface_frequencies", "stiffness_reduced",
            "mass_reduced", "center_of_mass", "inertia", "free_basis_stiffness", "free_basis_mass")}
        d["interface_names"] = np.array(self.interface_names)
        d["scalars"] = np.array([self.n_static, self.n_eigen, self.mass])
        for i, idx in enumerate(self.interface_nodes):
            d[f"interface_nodes_{i}"] = idx
        mask = np.zeros((max(len(self.interface_names) - 1, 0), 6), dtype=bool)
        for j, cs in enumerate(self.boundary_components):
            mask[j, list(cs)] = True
        d["boundary_mask"] = mask
        return d

    @classmethod
    def from_arrays(cls, d) -> "CraigBamptonModel":
        names = tuple(str(s) for s in d["interface_names"])
        n_static, n_eigen, mass = d["scalars"]
        return cls(
            nodes=_ro(d["nodes"]), mode_basis=_ro(d["mode_basis"]), interface_names=names,
            interface_nodes=tuple(_ro(d[f"interface_nodes_{i}"]) for i in range(len(names))),
            interface_centers=_ro(d["interface_centers"]), n_static=int(n_static), n_eigen=int(n_eigen),
            fixed_interface_frequencies=_ro(d["fixed_interface_frequencies"]),
            stiffness_reduced=_ro(d["stiffness_reduced"]), mass_reduced=_ro(d["mass_reduced"]), mass=float(mass),
            center_of_mass=_ro(d["center_of_mass"]), inertia=_ro(d["inertia"]),
            free_basis_stiffness=_ro(d["free_basis_stiffness"]), free_basis_mass=_ro(d["free_basis_mass"]),
            boundary_components=tuple(tuple(int(c) for c in np.flatnonzero(row)) for row in d["boundary_mask"])
            if "boundary_mask" in d else tuple([tuple(range(6))] * (len(names) - 1)),
        )


def rigid_body_inertia(M: sp.spmatrix, nodes: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and inertia tensor about the origin from the
    consistent mass matrix: m = 1^T M_xx 1, J = R^T M R with R the rotation
    part of the rigid-body modes about the origin (exact for the FE field)."""
    R = rigid_body_modes(nodes)
    MR = M @ R
    G = R.T @ MR  # 6x6 rigid-body mass matrix about the origin
    mass = float(G[0, 0])
    # G[0:3, 3:6] = m * (-c~)^T  ->  c from the skew part
    S = G[0:3, 3:6] / mass
    com = np.array([S[1, 2], S[2, 0], S[0, 1]])
    return mass, com, G[3:6, 3:6].copy()


def _check_interfaces(n_nodes: int, interfaces: Sequence[tuple[str, np.ndarray]]) -> None:
    if len(interfaces) < 1:
        raise ValueError("craig_bampton needs at least one interface (the FFRF reference)")
    seen = np.zeros(n_nodes, dtype=bool)
    for name, idx in interfaces:
        idx = np.asarray(idx)
        if idx.size < 3:
            raise ValueError(f"interface '{name}' needs >= 3 non-collinear nodes for a rigid (RBE2) interface, "
                             f"got {idx.size}")
        if np.any(seen[idx]):
            raise ValueError(f"interface '{name}' shares nodes with another interface; node sets must be disjoint")
        seen[idx] = True


COMPONENTS = ("u_x", "u_y", "u_z", "theta_x", "theta_y", "theta_z")


def _check_components(components, n_interfaces: int) -> list[tuple[int, ...]]:
    if components is None:
        return [tuple(range(6))] * (n_interfaces - 1)
    components = list(components)
    if len(components) != n_interfaces - 1:
        raise ValueError(f"components must list the boundary masters of interfaces 2..n "
                         f"({n_interfaces - 1} entries), got {len(components)}")
    comps = [tuple(sorted(set(int(c) for c in cs))) for cs in components]
    if any(not cs or cs[0] < 0 or cs[-1] > 5 for cs in comps):
        raise ValueError(f"each interface needs 1..6 master components in 0..5 {COMPONENTS}, got {components!r}")
    return comps


def check_reduction_input(K, M, nodes: np.ndarray, interfaces, components) -> list[tuple[int, ...]]:
    """Check K, M (3N x 3N), the interfaces (disjoint, >= 3 nodes each) and the boundary
    components; returns the components of interfaces 2..n (sorted, default all six)."""
    N = len(nodes)
    if K.shape != (3 * N, 3 * N) or M.shape != K.shape:
        raise ValueError(f"K and M must be (3N, 3N) = ({3 * N}, {3 * N}), got {K.shape} and {M.shape}")
    _check_interfaces(N, interfaces)
    return _check_components(components, len(interfaces))


def craig_bampton(K: sp.spmatrix, M: sp.spmatrix, nodes: np.ndarray,
                  interfaces: Sequence[tuple[str, np.ndarray]], n_eigenmodes: int,
                  components: Sequence[Sequence[int]] | None = None) -> CraigBamptonModel:
    """Craig-Bampton basis with RBE2 interfaces (see the module docstring).

    K, M: (3N, 3N) sparse stiffness and mass; nodes: (N, 3) [m];
    interfaces: [(name, node indices), ...], disjoint, first = FFRF reference;
    n_eigenmodes >= 0 fixed-interface eigenmodes;
    components: for interfaces 2..n, the master components (indices into
    ``COMPONENTS`` = u_x, u_y, u_z, theta_x, theta_y, theta_z) that are boundary
    DOFs; default all six. Every interface stays a rigid ring (RBE2); its other
    masters are interior DOFs: statically condensed in the static modes and free
    in the fixed-interface modes. Any boundary/interior partition gives a valid
    Craig-Bampton basis (Craig & Kurdila 2006, sec. 18.3); it is statically exact
    for loads on the boundary DOFs with the reference interface fixed, and loads
    on the interior masters are represented through the eigenmodes only.

    Columns of the mode basis: static modes in interface order (components
    ascending within an interface), then eigenmodes in ascending frequency.
    """
    nodes = np.asarray(nodes, float)
    if not (isinstance(n_eigenmodes, (int, np.integer)) and n_eigenmodes >= 0):
        raise ValueError(f"n_eigenmodes must be an integer >= 0, got {n_eigenmodes!r}")
    if n_eigenmodes == 0 and len(interfaces) < 2:
        raise ValueError("a reduced body needs at least one mode: use n_eigenmodes >= 1 or two interfaces")
    comps = check_reduction_input(K, M, nodes, interfaces, components)

    idx_list = tuple(np.asarray(i, dtype=np.int64) for _, i in interfaces)
    # u = T [u_free; q_masters]: every interface a rigid ring with 6 masters at its centroid
    T = rbe2_constraint_basis(nodes, interfaces)
    n_free = T.shape[1] - 6 * len(idx_list)
    b = np.array([n_free + 6 * j + c for j, cs in enumerate(comps, start=1) for c in cs], dtype=np.int64)
    interior = np.ones(T.shape[1], dtype=bool)
    interior[n_free:n_free + 6] = False  # reference interface: fixed (the floating frame carries it)
    interior[b] = False
    i_dofs = np.flatnonzero(interior)

    K = sp.csr_matrix(K)
    M = sp.csr_matrix(M)
    Kt = (T.T @ K @ T).tocsr()
    Kii = Kt[i_dofs][:, i_dofs].tocsc()
    solve = factorize(Kii)

    Pt = np.zeros((T.shape[1], b.size + n_eigenmodes))
    if b.size:  # static (constraint) modes u_i = -K_ii^-1 K_ib
        Pt[b, np.arange(b.size)] = 1.0
        Pt[i_dofs, :b.size] = -solve(np.asarray(Kt[i_dofs][:, b].todense()))
    freqs = np.zeros(0)
    if n_eigenmodes:  # fixed-interface normal modes
        Mii = (T.T @ M @ T).tocsr()[i_dofs][:, i_dofs].tocsc()
        op = spla.LinearOperator(Kii.shape, matvec=solve, dtype=float)
        v0 = np.random.default_rng(7).standard_normal(Kii.shape[0])  # fixed start: reproducible
        # tol 1e-10: eigenvalues within 2e-15 and subspaces within 1e-12 of the default tol=0
        # (machine precision), with 15-20 % fewer solves (docs/performance.md, "FE reduction speed")
        w2, phi = spla.eigsh(Kii, k=n_eigenmodes, M=Mii, sigma=0.0, which="LM", OPinv=op, v0=v0, tol=1e-10)
        order = np.argsort(w2)
        w2, phi = w2[order], phi[:, order]
        phi /= np.sqrt(np.einsum("ij,ij->j", phi, Mii @ phi))  # mass-normalized
        Pt[i_dofs, b.size:] = phi
        freqs = np.sqrt(np.abs(w2)) / (2 * np.pi)
    return reduced_model(K, M, nodes, interfaces, np.asarray(T @ Pt), int(b.size), freqs, comps)


def reduced_model(K, M, nodes: np.ndarray, interfaces: Sequence[tuple[str, np.ndarray]], Psi: np.ndarray,
                  n_static: int, frequencies: np.ndarray, components) -> CraigBamptonModel:
    """The CraigBamptonModel of the basis Psi (3N, m): its first n_static columns static modes,
    the others eigenmodes of the given `frequencies` [Hz]; reduced matrices, mass properties
    and the free-basis matrices from K, M."""
    idx_list = tuple(np.asarray(i, dtype=np.int64) for _, i in interfaces)
    KPsi, MPsi = K @ Psi, M @ Psi
    R = rigid_body_modes(nodes)
    B = np.hstack([R, Psi])
    Kf, Mf = B.T @ (K @ B), B.T @ (M @ B)
    mass, com, J = rigid_body_inertia(M, nodes)
    sym = lambda A: 0.5 * (A + A.T)  # noqa: E731
    return CraigBamptonModel(
        nodes=_ro(nodes), mode_basis=_ro(Psi), interface_names=tuple(n for n, _ in interfaces),
        interface_nodes=tuple(_ro(i) for i in idx_list),
        interface_centers=_ro(np.array([nodes[i].mean(axis=0) for i in idx_list])), n_static=int(n_static),
        n_eigen=int(Psi.shape[1] - n_static), fixed_interface_frequencies=_ro(frequencies),
        stiffness_reduced=_ro(sym(Psi.T @ KPsi)), mass_reduced=_ro(sym(Psi.T @ MPsi)), mass=mass,
        center_of_mass=_ro(com), inertia=_ro(J), free_basis_stiffness=_ro(sym(Kf)), free_basis_mass=_ro(sym(Mf)),
        boundary_components=tuple(components),
    )


def rbe2_constraint_basis(nodes: np.ndarray, interfaces: Sequence[tuple[str, np.ndarray]]) -> sp.csr_matrix:
    """Sparse T with u = T [u_free; q_masters]: the full FE model with every
    interface made rigid (RBE2), the reference for judging the reduction
    "with the same interface definition". Columns: all non-interface DOFs
    (ascending), then 6 master DOFs per interface."""
    nodes = np.asarray(nodes, float)
    N = len(nodes)
    is_b = np.zeros(3 * N, dtype=bool)
    rows, cols, vals = [], [], []
    blocks = []
    for _, idx in interfaces:
        idx = np.asarray(idx, dtype=np.int64)
        dofs = node_dofs(idx)
        is_b[dofs] = True
        blocks.append((dofs, rigid_map(nodes[idx], nodes[idx].mean(axis=0))))
    free = np.flatnonzero(~is_b)
    rows.append(free)
    cols.append(np.arange(free.size))
    vals.append(np.ones(free.size))
    c0 = free.size
    for dofs, Tm in blocks:
        r, c = np.nonzero(Tm)
        rows.append(dofs[r])
        cols.append(c0 + c)
        vals.append(Tm[r, c])
        c0 += 6
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * N, c0))
