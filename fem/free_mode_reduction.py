"""Static modes + free-free modes of the RBE2 model: a Ritz basis exact up to a chosen mode.

``fem.reduction.craig_bampton`` completes the static (constraint) modes with fixed-interface
eigenmodes. With a partial boundary (only the loaded masters, e.g. the crankshaft's radial
u_x, u_y at journals and pins) the free-free modes that move the other masters converge slowly
in the number of fixed-interface modes (crankshaft: 1.5-2 % at 834-1148 Hz with 8-16 of them,
docs/crankshaft.md). Here the static modes are completed with the lowest free-free modes of the
full FE model with the same RBE2 interfaces instead (free-interface component modes with static
completion; MacNeal, Computers & Structures 1 (1971) 581; Rubin, AIAA J. 13 (1975) 995; Craig &
Kurdila, *Fundamentals of Structural Dynamics*, 2006, ch. 19). Since those modes lie in the span
[rigid-body modes, basis], Rayleigh-Ritz returns them and their frequencies exactly; the static
modes keep the basis statically exact for loads on the boundary masters.

Everything comes from one sparse factorization, of the RBE2 model with the reference (first)
interface clamped, K_c:

* static modes: A = K_c^-1 E_b (unit loads on the boundary masters b), scaled to unit boundary
  motion, A (A_bb)^-1: the constraint modes -K_ii^-1 K_ib of craig_bampton (the same space and,
  with unit boundary values, the same columns; Craig & Kurdila 2006, sec. 18.2);
* free-free modes by inertia relief: for a load f, u = P K_c^-1 P^T f with the mass-orthogonal
  projector off the rigid-body modes R, P = I - R (R^T M R)^-1 R^T M, is the elastic response of
  the free body (the clamped reference carries no reaction for a self-equilibrated load); the
  eigenvectors of P K_c^-1 P^T M are the elastic free-free modes, with eigenvalues 1 / omega^2
  (shift-invert Lanczos, ARPACK, with this operator; the rigid-body modes get 0);
* each free mode minus the rigid motion of the reference ring (so that it vanishes there, as
  every column of a Craig-Bampton basis does), M-orthogonalized against the static modes and
  mass-normalized.

The model has the layout of ``craig_bampton``'s: n_static static modes, then n_eigen columns;
``fixed_interface_frequencies`` holds the free-free frequencies [Hz] of the kept modes.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fem.reduction import (CraigBamptonModel, check_reduction_input, node_dofs, rbe2_constraint_basis, reduced_model,
                           rigid_body_modes, rigid_map)
from fem.sparse_solve import factorize


def rigid_modes_rbe2(nodes: np.ndarray, interfaces) -> np.ndarray:
    """(n_t, 6) rigid-body modes about the origin in the coordinates of
    ``fem.reduction.rbe2_constraint_basis`` (free DOFs ascending, then per interface the master
    translation at its centroid and the rotation), so that T R_t = R exactly."""
    N = len(nodes)
    is_b = np.zeros(3 * N, dtype=bool)
    for _, idx in interfaces:
        is_b[node_dofs(np.asarray(idx, dtype=np.int64))] = True
    R = rigid_body_modes(nodes)
    rows = [R[np.flatnonzero(~is_b)]]
    for _, idx in interfaces:
        c = nodes[np.asarray(idx, dtype=np.int64)].mean(axis=0)
        rows += [rigid_map(c[None, :], np.zeros(3)), np.hstack([np.zeros((3, 3)), np.eye(3)])]
    return np.vstack(rows)


def static_and_free_modes(K, M, nodes: np.ndarray, interfaces: Sequence[tuple[str, np.ndarray]], n_free_modes: int,
                          components: Sequence[Sequence[int]] | None = None) -> CraigBamptonModel:
    """Static modes of the boundary masters (`components` per interface 2..n as in
    ``fem.reduction.craig_bampton``; default all six) and the `n_free_modes` >= 1 lowest
    free-free elastic modes of the full model with RBE2 interfaces (module docstring).
    K, M: (3N, 3N) sparse [N/m, kg]; nodes (N, 3) [m]; interfaces: [(name, node indices)],
    disjoint, first = reference (FFRF frame)."""
    nodes = np.asarray(nodes, float)
    if isinstance(n_free_modes, bool) or not (isinstance(n_free_modes, (int, np.integer)) and n_free_modes >= 1):
        raise ValueError(f"n_free_modes must be an integer >= 1, got {n_free_modes!r}")
    comps = check_reduction_input(K, M, nodes, interfaces, components)
    K, M = sp.csr_matrix(K), sp.csr_matrix(M)
    T = rbe2_constraint_basis(nodes, interfaces)
    n_t = T.shape[1]
    n_free = n_t - 6 * len(interfaces)
    ref = n_free + np.arange(6)                        # the reference interface's masters (clamped)
    keep = np.setdiff1d(np.arange(n_t), ref)
    b = np.array([n_free + 6 * j + c for j, cs in enumerate(comps, start=1) for c in cs], dtype=np.int64)
    Kt, Mt = (T.T @ K @ T).tocsr(), (T.T @ M @ T).tocsr()
    solve = factorize(Kt[keep][:, keep].tocsc())

    def clamped(f):  # K_c^-1 on the kept DOFs, zero at the reference masters
        u = np.zeros((n_t,) + f.shape[1:])
        u[keep] = np.asarray(solve(np.asarray(f)[keep])).reshape((keep.size,) + f.shape[1:])
        return u

    S = np.zeros((n_t, b.size))
    if b.size:
        E = np.zeros((n_t, b.size))
        E[b, np.arange(b.size)] = 1.0
        A = clamped(E)
        S = A @ np.linalg.inv(A[b])                    # unit motion of one boundary master, the others 0
    R_t = rigid_modes_rbe2(nodes, interfaces)
    MR = Mt @ R_t
    G_inv = np.linalg.inv(R_t.T @ MR)

    def relief(x):  # P K_c^-1 P^T x
        g = x - MR @ (G_inv @ (R_t.T @ x))
        u = clamped(g)
        return u - R_t @ (G_inv @ (MR.T @ u))

    op = spla.LinearOperator((n_t, n_t), matvec=relief, dtype=float)
    v0 = np.random.default_rng(11).standard_normal(n_t)  # fixed start: reproducible
    # eigsh returns omega^2 = 1 / nu of the operator's eigenvalues nu (shift-invert about 0)
    w2, X = spla.eigsh(Kt, k=int(n_free_modes), M=Mt, sigma=0.0, which="LM", OPinv=op, v0=v0, tol=1e-10)
    order = np.argsort(w2)
    w2, X = w2[order], X[:, order]
    freqs = np.sqrt(np.abs(w2)) / (2 * np.pi)
    # vanish on the reference ring: subtract the rigid motion that moves its masters like the mode
    X = X - R_t @ np.linalg.solve(R_t[ref], X[ref])
    X[ref] = 0.0                                       # (round-off of the line above)
    if b.size:
        MS = Mt @ S
        X = X - S @ np.linalg.solve(S.T @ MS, MS.T @ X)
    X /= np.sqrt(np.einsum("ij,ij->j", X, Mt @ X))
    Psi = np.asarray(T @ np.hstack([S, X]))
    return reduced_model(K, M, nodes, interfaces, Psi, int(b.size), freqs, comps)

