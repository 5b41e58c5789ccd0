"""The constant mass-weighted projections of the FFRF reduced-order body, vectorized.

The floating frame of reference formulation with a modal basis Psi (3N x m, DOFs
interleaved per node) needs, besides Psi^T M Psi and Psi^T K Psi, the mass-weighted
projections of the rigid translations Phi_t (3N x 3, identity per node), the skew
matrices of the reference positions xRef~ (3N x 3, per node skew(x_i)) and of the
modes Psi~ (3N x 3m, column block j per node skew(psi_ij)) [Zwoelfer & Gerstmayr,
"The nodal-based floating frame of reference formulation with modal reduction",
Acta Mech. 232 (2021) 835-851, eq. 50-56; the same products as Exudyn's
``exudyn.FEM.ObjectFFRFreducedOrderInterface``]:

    Mtt = Phi_t^T M Phi_t,  chiU = Phi_t^T M xRef / m,  inertiaLocal = xRef~^T M xRef~,
    mPsiTildePsi = Psi~^T M Psi,  mPsiTildePsiTilde = Psi~^T M Psi~,
    mPhitTPsi = Phi_t^T M Psi,  mPhitTPsiTilde = Phi_t^T M Psi~,
    mXRefTildePsi = xRef~^T M Psi,  mXRefTildePsiTilde = xRef~^T M Psi~  [kg, kg m, kg m^2].

Exudyn builds Psi~ with a Python loop over nodes x modes (1.5 M iterations for the
crankshaft, 58k nodes x 26 modes) and forms each product separately. Here Psi~ is
built with array operations, M is applied once to all 3 + 3 + 4m columns
B = [Phi_t, xRef~, Psi, Psi~] (one sparse multi-vector product) and every term is a
block of the single Gram matrix B^T (M B). Same numbers to round-off
(tests/fem/test_ffrf_terms.py checks against Exudyn's class); measured cost in
docs/performance.md ("Crankshaft FFRF precomputation").
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

# Exudyn's ObjectFFRFreducedOrderInterface defaults: entries of the reduced mass and
# stiffness matrices below this fraction of their largest entry are set to zero
ROUND_RELATIVE = 1e-13
N_ROT_EULER = 4   # Euler-parameter frame node (the interface's default rigidBodyNodeType)


def skew_blocks(v: np.ndarray) -> np.ndarray:
    """(3N, 3m) per-node skew matrices of the columns of v (3N, m): block (i, j) is
    skew(v[3i:3i+3, j]) = [[0, -z, y], [z, 0, -x], [-y, x, 0]], so that block (i, j) @ a =
    v_ij x a. A 1-D v (3N,) gives (3N, 3)."""
    v = np.asarray(v, dtype=float)
    flat = v.ndim == 1
    if flat:
        v = v[:, None]
    if v.ndim != 2 or v.shape[0] % 3:
        raise ValueError(f"skew_blocks needs a (3N,) or (3N, m) array, got shape {v.shape}")
    n, m = v.shape[0] // 3, v.shape[1]
    x, y, z = (v.reshape(n, 3, m)[:, k, :] for k in range(3))
    S = np.zeros((n, 3, m, 3))
    S[:, 0, :, 1], S[:, 0, :, 2] = -z, y
    S[:, 1, :, 0], S[:, 1, :, 2] = z, -x
    S[:, 2, :, 0], S[:, 2, :, 1] = -y, x
    return S.reshape(3 * n, 3 * m)


def _rounded(A: np.ndarray, relative: float) -> np.ndarray:
    A = np.array(A, dtype=float)
    A[np.abs(A) < relative * np.abs(A).max(initial=0.0)] = 0.0
    return A


def ffrf_terms(nodes: np.ndarray, M, Psi: np.ndarray, K=None, stiffness_reduced=None) -> dict[str, np.ndarray]:
    """The arrays of Exudyn's ``ObjectFFRFreducedOrderInterface.GetDictionary()`` (module
    docstring) for the mesh `nodes` (N, 3) [m], the mass matrix M (3N x 3N sparse) [kg]
    and the basis Psi (3N, m); stiffnessMatrixReduced = Psi^T K Psi [N/m], or the given
    `stiffness_reduced` if K is None. Keys: modeBasis, massMatrixReduced,
    stiffnessMatrixReduced, xRef, inertiaLocal, Mtt, chiU, chiUtilde, the six mass terms,
    infoList (m, N, 3, 4, 7, 7 + m: Euler-parameter frame node) and totalMass [kg]."""
    nodes = np.asarray(nodes, dtype=float)
    Psi = np.asarray(Psi, dtype=float)
    n_nodes = len(nodes)
    if nodes.ndim != 2 or nodes.shape[1] != 3 or Psi.ndim != 2 or Psi.shape[0] != 3 * n_nodes:
        raise ValueError(f"nodes must be (N, 3) and Psi (3N, m), got {nodes.shape} and {Psi.shape}")
    if M.shape != (3 * n_nodes, 3 * n_nodes):
        raise ValueError(f"M must be (3N, 3N) = ({3 * n_nodes}, {3 * n_nodes}), got {M.shape}")
    if K is None and stiffness_reduced is None:
        raise ValueError("give K (3N x 3N) or stiffness_reduced (m x m)")
    m = Psi.shape[1]
    x_ref = nodes.ravel()
    phit = np.tile(np.eye(3), (n_nodes, 1))
    B = np.hstack([phit, skew_blocks(x_ref), Psi, skew_blocks(Psi)])   # (3N, 6 + 4m)
    G = B.T @ np.asarray(sp.csr_matrix(M) @ B)
    G = 0.5 * (G + G.T)
    t, r, p, s = slice(0, 3), slice(3, 6), slice(6, 6 + m), slice(6 + m, 6 + 4 * m)
    mtt = G[t, t]
    total_mass = float(mtt[0, 0])
    chi = (np.asarray(sp.csr_matrix(M) @ x_ref) @ phit) / total_mass
    # as Exudyn: the computed Psi^T K Psi is rounded, a given one is kept as it is
    Kr = _rounded(Psi.T @ np.asarray(K @ Psi), ROUND_RELATIVE) if K is not None else \
        np.array(stiffness_reduced, dtype=float)
    return {
        "modeBasis": Psi, "massMatrixReduced": _rounded(G[p, p], ROUND_RELATIVE),
        "stiffnessMatrixReduced": Kr, "xRef": x_ref, "inertiaLocal": G[r, r].copy(),
        "Mtt": mtt.copy(), "chiU": chi, "chiUtilde": skew_blocks(chi),
        "mPsiTildePsi": G[s, p].copy(), "mPsiTildePsiTilde": G[s, s].copy(), "mPhitTPsi": G[t, p].copy(),
        "mPhitTPsiTilde": G[t, s].copy(), "mXRefTildePsi": G[r, p].copy(), "mXRefTildePsiTilde": G[r, s].copy(),
        "infoList": np.array([m, n_nodes, 3, N_ROT_EULER, 3 + N_ROT_EULER, 3 + N_ROT_EULER + m], dtype=np.int64),
        "totalMass": np.asarray(total_mass),
    }
