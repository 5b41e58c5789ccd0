"""Flexible shafts as linear Craig-Bampton rotors in the non-rotating frame.

An axisymmetric shaft spinning about its axis has, in the non-rotating
(inertial) frame, constant mass and stiffness matrices: rotating the body
about its axis leaves its elastic and kinetic energy unchanged, so the
linear equations of a reduced model written in inertial coordinates are

    M s'' + (beta K + Omega G) s' + (K - beta Omega K J) s = f      (1)

with the spin Omega = theta_z' of the shaft entering only through the
gyroscopic matrix G and the rotating-damping term of the body-frame damping
beta K (J: the generator of a rotation about the axis, :func:`rotor_precompute`)
(the Eulerian / stationary-frame rotor formulation;
Geradin & Kill, Eng. Comput. 1 (1984) 52; Genta, *Dynamics of Rotating
Systems*, 2005, ch. 4; ANSYS and ROSS use it for axisymmetric rotors). The
large spin angle is a coordinate like any other: the stiffness depends on
differences of the seats' spin angles only (K annihilates rigid rotation),
so (1) holds for any spin angle, not only for small ones.

Coordinates ``s``: the six masters (u_x, u_y, u_z, theta_x, theta_y,
theta_z) of every seat, in the global frame, then the fixed-interface modal
coordinates. They come from the same cached Craig-Bampton model as the FFRF
body (``fem.reduction``, boundary "full": all six masters of every seat), by
an exact linear change of coordinates of its free basis [rigid modes, Psi]
(:func:`seat_coordinates`). Each seat is an Exudyn ``NodeRigidBodyRxyz``
(Tait-Bryan x-y-z: small tilts theta_x, theta_y about the global axes, then
the spin theta_z), the shaft one ``ObjectGenericODE2`` on those nodes and a
modal ``NodeGenericODE2`` with constant M, D, K: no user function and no
floating frame, so the per-step cost is a few small dense products instead
of the FFRF object's inertia terms (docs/rotor_body.md, docs/performance.md).

What is approximated, against the FFRF body: (a) the shaft is taken as
axisymmetric (the mesh has n_circumferential-fold symmetry; its reduced
matrices are invariant under a rotation of the 1-harmonic (bending) pairs);
(b) the gyroscopic matrix uses the shaft's steady spin Omega_0 instead of
the actual one (speed fluctuation < 5 % of a term that is itself small: the
shaft's own polar inertia), likewise in the rotating-damping term and in the
gyroscopic term of the gears folded into the shaft's matrices
(exudyn_model.gears.hub.fold_gear_into_rotor; with ``fold=False`` the gears are
exact rigid bodies on the seat nodes); (c) spin softening and centrifugal prestress
(order (Omega / omega)^2, ~1 % in a few output-shaft modes) are left out; the
FFRF body has the spin softening, not the prestress. tests/shafts/test_rotor_body.py
measures the whole against the FFRF model and against the gyroscopic
Timoshenko beam.

Exudyn's modal coordinates are eta' = eta + A s_b with A = M_ii^-1 M_ib
(:func:`interior_decoupling`; s_b the seat masters): an exact change of the
interior coordinates that moves the Craig-Bampton mass coupling M_ib into the
stiffness and damping matrices, so that M is block-diagonal (the seat block and
M_ii) and its product with the accelerations, which Exudyn's sparse solver
forms from triplets at every residual, has a few hundred instead of n^2 terms.
K and D stay dense, as they were. ``ShaftBody.reduction_coordinates`` maps
Exudyn's coordinates back to the reduction's [s_b, eta].
"""
from __future__ import annotations

from exudyn.itemInterface import (MarkerNodePosition, MarkerNodeRigid, NodeGenericODE2, NodeRigidBodyRxyz,
                                  ObjectGenericODE2, VNodeRigidBodyRxyz, VObjectGenericODE2)
import numpy as np
import scipy.sparse as sp

from exudyn_model.shafts.base import ShaftBody
from fem.pipeline import ReducedShaft
from fem.reduction import rigid_body_modes, rigid_map
from fem.spin import gyroscopic_matrix, reduced_gyroscopic

AXIS_TOLERANCE = 1e-9  # [m] seat centres must lie on the shaft axis (x = y = 0) within this
# the rotor shafts' interior coordinates eta' = eta + A s_b that make the mass matrix block-diagonal (module
# docstring; False: Exudyn's coordinates are the reduction's own, the model before 2026-12-18)
DECOUPLE_INTERIOR = True
# [-] entries of the block-diagonal mass matrix below this share of its largest are round-off of the shaft's
# axisymmetry (x-y and seat-to-seat terms of a dense CB matrix, ~1e-17 relative) and are set to zero, so that
# Exudyn's triplets hold only the physical terms
MASS_ROUNDOFF = 1e-14


def seat_coordinates(cb) -> tuple[np.ndarray, np.ndarray]:
    """Change of coordinates of a Craig-Bampton model to global seat masters.

    The free basis of `cb` has coordinates z = [r (6 rigid-body amplitudes
    about the mesh origin), q (static-mode amplitudes of seats 2..n, six per
    seat), eta (fixed-interface modes)]. Seat j moves by
    s_j = R_j r + q_j (q_1 = 0 for the reference seat), with R_j the rigid map
    of the seat centre (u = t + theta x c_j, theta), and eta stays. Returns
    (T, T^-1) with T mapping s = [s_1, ..., s_n, eta] to z (z = T s), so
    M_s = T^T M_z T, K_s = T^T K_z T. Needs all six masters at every seat.
    """
    n_seats = len(cb.interface_names)
    full = tuple(range(6))
    if any(tuple(c) != full for c in cb.boundary_components):
        raise ValueError("seat coordinates need all six masters at every seat: reduce the shaft with "
                         "boundary = 'full' (got components "
                         f"{[tuple(c) for c in cb.boundary_components]})")
    centers = np.array(cb.interface_centers, float)
    if np.any(np.abs(centers[:, :2]) > AXIS_TOLERANCE):
        raise ValueError(f"seat centres must lie on the shaft axis (|x|, |y| <= {AXIS_TOLERANCE} m), got "
                         f"{centers[:, :2].tolist()}")
    centers[:, :2] = 0.0
    n_eta = cb.n_eigen
    n = 6 * n_seats + n_eta
    if cb.free_basis_mass.shape != (n, n):
        raise ValueError(f"free basis of size {cb.free_basis_mass.shape} does not match {n_seats} seats "
                         f"and {n_eta} eigenmodes")
    R = [np.vstack([rigid_map(c[None, :], np.zeros(3)), np.hstack([np.zeros((3, 3)), np.eye(3)])]) for c in centers]
    # z = T s: r = R_1^-1 s_1; q_j = s_j - R_j r; eta = eta
    T = np.zeros((n, n))
    R1inv = np.linalg.inv(R[0])
    T[0:6, 0:6] = R1inv
    for j in range(1, n_seats):
        rows = slice(6 * j, 6 * j + 6)
        T[rows, rows] = np.eye(6)
        T[rows, 0:6] = -R[j] @ R1inv
    T[6 * n_seats:, 6 * n_seats:] = np.eye(n_eta)
    return T, np.linalg.inv(T)


def spin_vector(n_seats: int, n_eta: int) -> np.ndarray:
    """The rigid rotation about the axis in seat coordinates: theta_z = 1 at every seat."""
    e = np.zeros(6 * n_seats + n_eta)
    e[5:6 * n_seats:6] = 1.0
    return e


def rotor_matrices(cb, gyroscopic_free=None, stiffness_scale: float = 1.0,
                   rotation_generator_free=None) -> dict[str, np.ndarray]:
    """Constant M, K (and G, J if the free-basis arrays of
    :func:`rotor_precompute` are given) of Eq. (1) in seat coordinates. The
    rigid-body rows of the free-basis stiffness are zero analytically
    (K Phi = 0) and are set to exactly zero, so K s = 0 for any rigid motion,
    whatever the spin angle. G (per rad/s) and the rotation generator J are
    restricted to the complement of the rigid spin (P^T G P and J P,
    P = I - e e^T M / (e^T M e)): the spin itself is the coordinate theta_z,
    not a vibration. J transforms as an operator (J_s = T^-1 J_z T)."""
    if not stiffness_scale > 0:
        raise ValueError(f"stiffness_scale must be > 0, got {stiffness_scale!r}")
    T, T_inv = seat_coordinates(cb)
    Kz = np.array(cb.free_basis_stiffness, float)
    Kz[:6, :] = 0.0
    Kz[:, :6] = 0.0
    M = T.T @ np.asarray(cb.free_basis_mass, float) @ T
    K = stiffness_scale * (T.T @ Kz @ T)
    out = {"mass": 0.5 * (M + M.T), "stiffness": 0.5 * (K + K.T)}
    e = spin_vector(len(cb.interface_names), cb.n_eigen)
    Me = out["mass"] @ e
    P = np.eye(len(e)) - np.outer(e, Me) / (e @ Me)  # M-orthogonal complement of the rigid spin
    if gyroscopic_free is not None:
        G = P.T @ (T.T @ np.asarray(gyroscopic_free, float) @ T) @ P
        out["gyroscopic"] = 0.5 * (G - G.T)
    if rotation_generator_free is not None:
        out["rotation_generator"] = T_inv @ np.asarray(rotation_generator_free, float) @ T @ P
    return out


def interior_decoupling(M, n_boundary: int) -> np.ndarray:
    """A = M_ii^-1 M_ib (n_i x n_boundary) of a mass matrix partitioned after its first `n_boundary`
    coordinates (the seat masters s_b; then the interior coordinates eta). The coordinates
    [s_b, eta' = eta + A s_b], i.e. [s_b, eta] = T [s_b, eta'] with T = [[I, 0], [-A, I]], have the mass
    matrix T^T M T = diag(M_bb - M_bi A, M_ii): the static condensation of the mass coupling (Guyan's
    step applied to the mass instead of the stiffness)."""
    M = np.asarray(M, float)
    nb = int(n_boundary)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or not 0 < nb < M.shape[0]:
        raise ValueError(f"interior_decoupling: need a square matrix with 0 < n_boundary < n, got shape "
                         f"{M.shape} and n_boundary {n_boundary!r}")
    return np.linalg.solve(M[nb:, nb:], M[nb:, :nb])


def interior_transform(A) -> np.ndarray:
    """T = [[I, 0], [-A, I]]: [s_b, eta] = T [s_b, eta'] for the A of :func:`interior_decoupling`."""
    A = np.asarray(A, float)
    ni, nb = A.shape
    T = np.eye(nb + ni)
    T[nb:, :nb] = -A
    return T


def decoupled_matrices(A, mass, others=()) -> tuple[np.ndarray, list[np.ndarray]]:
    """(T^T M T with its off-diagonal blocks exactly zero and its round-off below MASS_ROUNDOFF removed,
    [T^T X T for X in others]) for T = interior_transform(A)."""
    T = interior_transform(A)
    nb = A.shape[1]
    Mt = T.T @ np.asarray(mass, float) @ T
    Mt = 0.5 * (Mt + Mt.T)
    Mt[:nb, nb:] = 0.0
    Mt[nb:, :nb] = 0.0
    Mt[np.abs(Mt) < MASS_ROUNDOFF * np.abs(Mt).max()] = 0.0
    return Mt, [T.T @ np.asarray(X, float) @ T for X in others]


def rotor_precompute(mesh, K, M, cb, *, density: float) -> dict[str, np.ndarray]:
    """`extra` product of fem.pipeline.reduce_shaft (bind `density` [kg/m^3]
    with functools.partial), in the free basis B = [rigid modes, Psi]:

    * ``gyroscopic_free``: B^T G B per rad/s of spin, G from fem.spin;
    * ``rotation_generator_free``: J = (B^T M B)^-1 B^T (M Z - C~) B, the
      Galerkin projection of the generator of a rigid rotation of a
      displacement field about the axis, (J u)(x) = z^ x u - du/dtheta
      (Z: z^ x per node; C~ = G / 2: d/dtheta, fem.spin). It carries the
      body-frame (rotating) damping into the non-rotating frame (rotor_matrices).
    """
    B = np.hstack([rigid_body_modes(mesh.nodes), np.asarray(cb.mode_basis)])
    G = reduced_gyroscopic(gyroscopic_matrix(mesh, density), B)
    zx = sp.kron(sp.identity(mesh.n_nodes), sp.csr_matrix(np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0],
                                                                     [0.0, 0.0, 0.0]])), format="csr")
    MZ = B.T @ np.asarray(M @ (zx @ B))
    J = np.linalg.solve(np.asarray(cb.free_basis_mass), MZ - 0.5 * G)
    return {"gyroscopic_free": G, "rotation_generator_free": J}


def add_rotor_shaft(mbs, reduced: ReducedShaft, origin, *, omega: float = 0.0, stiffness_scale: float = 1.0,
                    stiffness_damping: float = 3e-6, gravity=(0.0, 0.0, 0.0), decouple: bool | None = None):
    """Add one shaft as the rotor of Eq. (1) to `mbs`; returns a
    :class:`exudyn_model.shafts.base.ShaftBody` (kind "rotor") whose seat markers
    are node markers of the seat nodes (``seat_nodes``).

    origin: global position of the shaft's local origin [m]; omega: initial
    spin [rad/s], also the steady spin Omega_0 of the gyroscopic and
    rotating-damping terms;
    stiffness_damping: beta [s] of D = beta K (the FFRF body's
    stiffness-proportional damping); gravity: [m/s^2] (global vector);
    decouple: Exudyn's modal coordinates eta' = eta + A s_b with the block-diagonal
    mass matrix (module docstring; None: DECOUPLE_INTERIOR).
    """
    if not stiffness_damping >= 0:
        raise ValueError(f"stiffness_damping must be >= 0 s, got {stiffness_damping!r}")
    geom, cb = reduced.geometry, reduced.model
    origin = np.asarray(origin, float)
    ex = reduced.extra.get("rotor")
    if ex is None:
        raise ValueError("reduced shaft lacks the 'rotor' precomputations: call reduce_shaft(..., extra={'rotor': "
                         "partial(rotor_precompute, density=...)}) (exudyn_model.shafts.reduce.reduce_train_shaft(..., "
                         "with_rotor=True))")
    mats = rotor_matrices(cb, ex["gyroscopic_free"], stiffness_scale, ex["rotation_generator_free"])
    names = list(cb.interface_names)
    nb = 6 * len(names)
    # the spin-dependent terms as D = D_0 + Omega D_1, K = K_0 + Omega K_1 (for shafts.rotor_spin, which re-sets
    # them at the measured spin during a run-up); the object holds them at Omega = omega. Body-frame damping
    # beta K (s'_body) seen in the non-rotating frame: beta K (s' - Omega J s)
    M = mats["mass"]
    terms = {"D0": stiffness_damping * mats["stiffness"], "D1": mats["gyroscopic"], "K0": mats["stiffness"],
             "K1": -stiffness_damping * (mats["stiffness"] @ mats["rotation_generator"])}
    g = np.asarray(gravity, float)
    force = np.zeros(len(M))
    if np.any(g):  # gravity: M times the uniform translation field with acceleration g
        a = np.zeros(len(M))
        for j in range(len(names)):
            a[6 * j:6 * j + 3] = g
        force = M @ a
    A = None
    if (DECOUPLE_INTERIOR if decouple is None else decouple) and cb.n_eigen:
        A = interior_decoupling(M, nb)
        M, parts = decoupled_matrices(A, M, list(terms.values()))
        terms = dict(zip(terms, parts))
        force = interior_transform(A).T @ force
    D = terms["D0"] + omega * terms["D1"]
    K = terms["K0"] + omega * terms["K1"]
    body = ShaftBody(name=geom.name, kind="rotor", body=-1, frame_node=-1, modal_node=None, mass=cb.mass,
                     polar_inertia=float(cb.inertia[2, 2]), interior_coupling=A)
    nodes = []
    for s in names:
        pos = origin + np.array([0.0, 0.0, geom.seat(s).z_center])
        nd = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[*pos, 0.0, 0.0, 0.0],
                                           initialVelocities=[0.0, 0.0, 0.0, 0.0, 0.0, float(omega)],
                                           visualization=VNodeRigidBodyRxyz(show=False)))
        nodes.append(nd)
        body.seat_nodes[s] = nd
        body.seat_markers[s] = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nd))
        body.seat_position_markers[s] = mbs.AddMarker(MarkerNodePosition(nodeNumber=nd))
        body.seat_positions[s] = pos
    if cb.n_eigen:
        # eta' = eta + A s_b starts at A times the seats' initial spin rate (eta and s_b themselves at rest)
        v_b = np.zeros(nb)
        v_b[5::6] = float(omega)
        v_eta = (A @ v_b).tolist() if A is not None else [0.0] * cb.n_eigen
        body.modal_node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * cb.n_eigen,
                                                      initialCoordinates=[0.0] * cb.n_eigen,
                                                      initialCoordinates_t=v_eta,
                                                      numberOfODE2Coordinates=cb.n_eigen))
        nodes.append(body.modal_node)
    body.body = mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=M, stiffnessMatrix=K,
                                                dampingMatrix=D, forceVector=force.tolist() if np.any(g) else [],
                                                name=geom.name, visualization=VObjectGenericODE2(show=False)))
    body.frame_node = nodes[0]
    body.spin_terms = {"omega": float(omega), **terms}
    return body
