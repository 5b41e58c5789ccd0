"""Kinematics of the animation frames: a shaft's FE mesh and a gear body placed by their recorded coordinates.

A frame of a shaft is its mesh nodes X (shaft-local, axis = local z) turned by the shaft's spin
and displaced by its elastic motion; ``shaft_frame`` returns the turned reference positions and
the displacement [m] from them, per kind:

* ``rotor`` (exudyn_model.shafts.rotor, docs/rotor_body.md): coordinates s = [six seat masters per
  seat, global frame; fixed-interface modal coordinates eta]. The displacement field in the
  non-rotating frame is u = B T s (B = [rigid-body modes, Craig-Bampton basis], T =
  ``rotor.seat_coordinates``): an Eulerian field, u(y) is the motion of the material point that
  the spin has brought to y. The rigid spin phi = e^T M s / e^T M e (the mass-weighted spin of
  the seats, e = theta_z at every seat) is taken out of s and applied as an exact rotation R(phi)
  of the mesh; the rest is pulled back to the material points, v(X) = R(-phi) u(R(phi) X):
  exactly for the seat part (each seat's translation and rotation vector turned by R(-phi): the
  static modes of an axisymmetric shaft turn with their seat), and as exp(-phi J) eta for the
  modal part (J: the Galerkin generator of a rotation about the axis on the eigenmodes, from
  ``rotor.rotor_precompute``; exact for the bending pairs of an axisymmetric mesh, exp(2 pi J)
  = I to 1e-4 on the train's shafts). Node positions x = R(phi) X + R(phi) v(X): on a seat ring
  (RBE2, rigid) this is u_j + theta'_j x (R(phi) X - c_j) exactly, theta'_j the seat rotation
  with phi taken off its z component.
* ``ffrf``: q = [frame position (3), frame rotation matrix (9, row-major), modal coordinates]:
  x = p + A (X + Psi q) (Exudyn's ObjectFFRFreducedOrder; Psi the body's mode basis);
  reference A X + origin, displacement p - origin + A Psi q.
* ``rigid``: q = [centre-of-mass position (3), rotation matrix (9)]: x = p + A (X - c).

Gears are annuli from the hub bore to the reference (pitch) radius over the face width, 2 z
hexahedra around with a cell flag ``tooth`` alternating per half pitch, so that the turning
shows. A gear sits on its seat (an ideal hub), so the seat's pose places it (``seat_pose``: Rxyz
coordinates [u, theta_x, theta_y, theta_z]; ``gear_frame``).
The scale factor multiplies the small motions only (displacements, tilts); spins stay exact.
"""
from __future__ import annotations

from dataclasses import dataclass

from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix, RotationVector2RotationMatrix
import numpy as np

from exudyn_model.shafts.rotor import rotor_matrices, seat_coordinates, spin_vector
from fem.pipeline import ReducedShaft
from fem.reduction import rigid_body_modes

SHAPE_KINDS = ("rotor", "ffrf", "rigid")


@dataclass(frozen=True, eq=False)
class ShaftShape:
    """What a frame of one shaft needs: kind; nodes X (N, 3) shaft-local [m]; cells and meshio
    cell type; origin [m] (global position of the local origin); field: rotor B T (3N x n), ffrf
    the mode basis (3N x m), rigid None; spin_weights: rotor e^T M / e^T M e; eta_generator: the
    rotor's J on its eigenmodes; center_of_mass: rigid, local [m]; rings: seat -> ring nodes;
    seat_centers: seat -> local centre [m]."""

    name: str
    kind: str
    nodes: np.ndarray
    cells: np.ndarray
    cell_type: str
    origin: np.ndarray
    field: np.ndarray | None = None
    n_seats: int = 0
    spin_weights: np.ndarray | None = None
    eta_generator: np.ndarray | None = None
    center_of_mass: np.ndarray | None = None
    rings: dict | None = None
    seat_centers: dict | None = None

    @property
    def n_coordinates(self) -> int:
        """Length of the recorded coordinate vector q of this shaft (module docstring)."""
        if self.kind == "rotor":
            return self.field.shape[1]
        return 12 + (self.field.shape[1] if self.kind == "ffrf" else 0)


def rotation_z(phi: float) -> np.ndarray:
    """Rotation matrix about the z axis by phi [rad]."""
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def eta_generator(reduced: ReducedShaft) -> np.ndarray:
    """J on the fixed-interface eigenmodes: M_ee^-1 Phi_e^T (M Z - C~) Phi_e, the eigenmode block of
    the free-basis generator B^T (M Z - C~) B = M_B J_free (``rotor.rotor_precompute``)."""
    cb = reduced.model
    ne = cb.n_eigen
    A = np.asarray(cb.free_basis_mass) @ np.asarray(reduced.extra["rotor"]["rotation_generator_free"])
    return np.linalg.solve(np.asarray(cb.free_basis_mass)[-ne:, -ne:], A[-ne:, -ne:])


def shaft_shape(name: str, kind: str, reduced: ReducedShaft, origin, mode_basis=None) -> ShaftShape:
    """The :class:`ShaftShape` of a shaft of kind `kind` built from `reduced` at `origin` [m];
    mode_basis: the FFRF body's basis (ShaftBody.mode_basis; the mean-axis projection of Psi)."""
    if kind not in SHAPE_KINDS:
        raise ValueError(f"shaft kind must be one of {SHAPE_KINDS}, got {kind!r}")
    mesh, cb = reduced.mesh, reduced.model
    common = dict(name=name, kind=kind, nodes=np.asarray(mesh.nodes, float), cells=np.asarray(mesh.elements),
                  cell_type=mesh.meshio_cell_type, origin=np.asarray(origin, float),
                  rings={s: np.asarray(mesh.node_set(s)) for s in cb.interface_names},
                  seat_centers={s: np.array([0.0, 0.0, reduced.geometry.seat(s).z_center])
                                for s in cb.interface_names})
    if kind == "rigid":
        return ShaftShape(**common, center_of_mass=np.asarray(cb.center_of_mass, float))
    if kind == "ffrf":
        if mode_basis is None:
            raise ValueError(f"shaft {name!r}: an FFRF shape needs the body's mode basis")
        return ShaftShape(**common, field=np.asarray(mode_basis, float))
    if "rotor" not in reduced.extra:
        raise ValueError(f"shaft {name!r}: the rotor shape needs the reduction's 'rotor' precomputations")
    T, _ = seat_coordinates(cb)
    B = np.hstack([rigid_body_modes(mesh.nodes), np.asarray(cb.mode_basis)])
    n_seats = len(cb.interface_names)
    e = spin_vector(n_seats, cb.n_eigen)
    Me = rotor_matrices(cb)["mass"] @ e
    return ShaftShape(**common, field=B @ T, n_seats=n_seats, spin_weights=Me / (e @ Me),
                      eta_generator=eta_generator(reduced) if cb.n_eigen else np.zeros((0, 0)))


def _check_q(shape: ShaftShape, q) -> np.ndarray:
    q = np.asarray(q, float)
    if q.shape != (shape.n_coordinates,):
        raise ValueError(f"shaft {shape.name!r} ({shape.kind}): {shape.n_coordinates} coordinates expected, "
                         f"got shape {q.shape}")
    return q


def rotor_spin(shape: ShaftShape, q) -> float:
    """The rigid spin phi [rad] of a rotor shaft's coordinates (mass-weighted mean of the seats' theta_z)."""
    return float(shape.spin_weights @ _check_q(shape, q))


def shaft_frame(shape: ShaftShape, q) -> tuple[np.ndarray, np.ndarray]:
    """(reference positions turned by the spin (N, 3), displacement from them (N, 3)) [m], global,
    of the shaft's mesh nodes at coordinates q (module docstring)."""
    q = _check_q(shape, q)
    X = shape.nodes
    if shape.kind == "rotor":
        phi = rotor_spin(shape, q)
        R = rotation_z(phi)
        s = q.copy()
        ns = shape.n_seats
        s[5:6 * ns:6] -= phi  # the rigid spin leaves; the twist relative to it stays
        seats = s[:6 * ns].reshape(-1, 3)  # u_1, theta_1, u_2, ...: each turned back by R(-phi)
        s[:6 * ns] = (seats @ R).ravel()
        if len(s) > 6 * ns:
            # scipy.linalg costs every program ~0.4 s of start-up (its --help included); only a frame needs it
            from scipy.linalg import expm

            wrapped = float(np.angle(np.exp(1j * phi)))  # a rotation by 2 pi is the identity
            s[6 * ns:] = expm(-wrapped * shape.eta_generator) @ s[6 * ns:]
        v = (shape.field @ s).reshape(-1, 3)
        return X @ R.T + shape.origin, v @ R.T
    p, A = q[:3], q[3:12].reshape(3, 3)
    if shape.kind == "ffrf":
        w = (shape.field @ q[12:]).reshape(-1, 3)
        return X @ A.T + shape.origin, (p - shape.origin) + w @ A.T
    c = shape.center_of_mass
    ref = shape.origin + c + (X - c) @ A.T
    return ref, np.broadcast_to(p - shape.origin - c, X.shape).copy()


def rxyz_angles(A: np.ndarray) -> np.ndarray:
    """Tait-Bryan x-y-z angles [rad] of a rotation matrix A = Ax Ay Az (inverse of exudyn's
    RotXYZ2RotationMatrix; theta_z in (-pi, pi])."""
    return np.array([np.arctan2(-A[1, 2], A[2, 2]), np.arcsin(np.clip(A[0, 2], -1.0, 1.0)),
                     np.arctan2(-A[0, 1], A[0, 0])])


def seat_pose(shape: ShaftShape, q, seat: str) -> np.ndarray:
    """Rxyz coordinates [u (3) from the seat's reference centre [m], theta_x, theta_y, theta_z [rad]] of
    the rigid seat `seat` at the shaft's coordinates q: the pose of a gear on it (an ideal hub).
    Rotor: the seat's own coordinates (the gear sits on the seat node). FFRF: the ring's rigid motion
    (t, theta) fitted to Psi q at its nodes (exact: the ring is rigid in every mode), placed by the
    frame, x_c = p + A (c + t), rotation A R(theta). Rigid: x_c = p + A (c - c_m), rotation A."""
    q = _check_q(shape, q)
    if seat not in shape.rings:
        raise KeyError(f"shaft {shape.name!r} has no seat {seat!r} (seats: {list(shape.rings)})")
    c = shape.seat_centers[seat]
    if shape.kind == "rotor":
        j = list(shape.rings).index(seat)
        return q[6 * j:6 * j + 6].copy()
    p, A = q[:3], q[3:12].reshape(3, 3)
    if shape.kind == "ffrf":
        ring = shape.rings[seat]
        w = (shape.field[(3 * ring[:, None] + np.arange(3)).ravel()] @ q[12:]).reshape(-1, 3)
        r = shape.nodes[ring] - c
        rows = np.zeros((len(ring), 3, 6))
        rows[:, :, :3] = np.eye(3)
        rows[:, :, 3:] = -np.array([[[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]] for x, y, z in r])  # -r x
        sol = np.linalg.lstsq(rows.reshape(-1, 6), w.ravel(), rcond=None)[0]
        centre, R = p + A @ (c + sol[:3]), A @ np.asarray(RotationVector2RotationMatrix(sol[3:]))
    else:
        centre, R = p + A @ (c - shape.center_of_mass), A
    return np.concatenate([centre - shape.origin - c, rxyz_angles(R)])


@dataclass(frozen=True, eq=False)
class GearShape:
    """A gear's annulus: points (P, 3) in the gear frame [m], hexahedra (C, 8), the cells' tooth
    flag (C,), the reference centre (3,) [m] global."""

    name: str
    points: np.ndarray
    cells: np.ndarray
    tooth: np.ndarray
    center: np.ndarray


def gear_shape(name: str, n_teeth: int, inner_radius: float, outer_radius: float, face_width: float,
               center) -> GearShape:
    """The annulus of a gear (module docstring): radii and face width [m], centre [m]."""
    if not (0 <= inner_radius < outer_radius and face_width > 0 and n_teeth >= 1):
        raise ValueError(f"gear {name!r}: need 0 <= inner_radius < outer_radius, face_width > 0 and n_teeth >= 1, "
                         f"got {inner_radius!r}, {outer_radius!r}, {face_width!r}, {n_teeth!r}")
    n = 2 * int(n_teeth)
    a = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(a), np.sin(a)], axis=1)
    pts = [np.column_stack([r * ring, np.full(n, z)]) for z in (-0.5 * face_width, 0.5 * face_width)
           for r in (inner_radius, outer_radius)]
    k, k1 = np.arange(n), (np.arange(n) + 1) % n
    # hexahedron: bottom face (z-) inner k, outer k, outer k+1, inner k+1; then the same at z+
    cells = np.column_stack([k, n + k, n + k1, k1, 2 * n + k, 3 * n + k, 3 * n + k1, 2 * n + k1])
    return GearShape(name, np.vstack(pts), cells, (k % 2).astype(float), np.asarray(center, float))


def gear_frame(shape: GearShape, q, scale: float = 1.0) -> np.ndarray:
    """Global points (P, 3) [m] of a gear at its Rxyz coordinates q = [u (3), theta_x, theta_y, theta_z]:
    centre + scale u + A(scale theta_x, scale theta_y, theta_z) X (exudyn RotXYZ2RotationMatrix)."""
    q = np.asarray(q, float)
    if q.shape != (6,):
        raise ValueError(f"gear {shape.name!r}: 6 Rxyz coordinates expected, got shape {q.shape}")
    A = RotXYZ2RotationMatrix([scale * q[3], scale * q[4], q[5]])
    return shape.center + scale * q[:3] + shape.points @ A.T
