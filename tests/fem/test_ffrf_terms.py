"""fem.ffrf_terms: the FFRF mass projections, vectorized.

References: Exudyn's own ``ObjectFFRFreducedOrderInterface`` (the loops this module replaces)
on the same mesh and basis; closed forms for a box: mass rho V, centre of mass at the box
centre, inertia about the origin; skew(v) a = v x a (numpy.cross).
"""
import numpy as np
import pytest
import scipy.sparse as sp

from fem.ffrf_terms import ffrf_terms, skew_blocks
from fem.reduction import craig_bampton

skfem = pytest.importorskip("skfem")
exudyn_fem = pytest.importorskip("exudyn.FEM")


@pytest.fixture(scope="module")
def box():
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    m = skfem.MeshHex.init_tensor(np.linspace(0, 0.04, 3), np.linspace(0, 0.05, 3), np.linspace(0, 0.3, 13))
    b = skfem.Basis(m, skfem.ElementVector(skfem.ElementHex1()), intorder=3)
    rho = 7850.0
    K = linear_elasticity(*lame_parameters(2.1e11, 0.3)).assemble(b)

    @skfem.BilinearForm
    def mass(u, v, w):
        return rho * skfem.helpers.dot(u, v)

    M = mass.assemble(b)
    perm = b.nodal_dofs.T.ravel()
    K, M = K[perm][:, perm].tocsr(), M[perm][:, perm].tocsr()
    nodes = m.p.T
    ifs = [(f"s{i}", np.flatnonzero(np.isclose(nodes[:, 2], z))) for i, z in enumerate([0.0, 0.15, 0.3])]
    cb = craig_bampton(K, M, nodes, ifs, 5)
    return K, M, nodes, np.asarray(cb.mode_basis), rho


class _FEM:  # what ObjectFFRFreducedOrderInterface reads from a FEMinterface
    def __init__(self, nodes, K, M, Psi):
        self.modeBasis = {"matrix": Psi, "type": "HCBmodes"}
        self.postProcessingModes = {}
        self._n, self._K, self._M = nodes, K, M

    def GetNodePositionsAsArray(self):
        return self._n

    def GetSurfaceTriangles6(self):
        return []

    def GetSurfaceTriangles(self):
        return []

    def GetStiffnessMatrix(self, sparse=True):
        return self._K

    def GetMassMatrix(self, sparse=True):
        return self._M


def test_skew_blocks_is_the_cross_product():
    rng = np.random.default_rng(3)
    v, a = rng.standard_normal((12, 4)), rng.standard_normal(3 * 4)
    S = skew_blocks(v)
    assert S.shape == (12, 12)
    for i in range(4):
        for j in range(4):
            np.testing.assert_allclose(S[3 * i:3 * i + 3, 3 * j:3 * j + 3] @ a[3 * j:3 * j + 3],
                                       np.cross(v[3 * i:3 * i + 3, j], a[3 * j:3 * j + 3]), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(skew_blocks(v[:, 1]), S[:, 3:6])
    with pytest.raises(ValueError, match="skew_blocks"):
        skew_blocks(np.zeros(7))


def test_same_arrays_as_exudyn(box):
    K, M, nodes, Psi, _ = box
    ref = exudyn_fem.ObjectFFRFreducedOrderInterface(_FEM(nodes, K, M, Psi)).GetDictionary()
    got = ffrf_terms(nodes, M, Psi, K)
    scale = {"massMatrixReduced": 1.0, "stiffnessMatrixReduced": 1.0}
    for key in ("modeBasis", "massMatrixReduced", "stiffnessMatrixReduced", "xRef", "inertiaLocal", "Mtt", "chiU",
                "chiUtilde", "mPsiTildePsi", "mPsiTildePsiTilde", "mPhitTPsi", "mPhitTPsiTilde", "mXRefTildePsi",
                "mXRefTildePsiTilde", "totalMass"):
        a, b = np.asarray(ref[key], float), np.asarray(got[key], float)
        assert a.shape == b.shape, key
        # projections of a mass-orthonormal basis: the mass scale of the whole body bounds round-off
        tol = 1e-12 * max(np.abs(a).max(), scale.get(key, 0.0), 1e-30)
        np.testing.assert_allclose(b, a, rtol=0, atol=tol, err_msg=key)
    np.testing.assert_array_equal(got["infoList"], np.asarray(ref["infoList"]))


def test_rigid_terms_closed_form(box):
    """Box 40 x 50 x 300 mm from the origin: m = rho V, chiU = box centre, inertia about the
    origin J = int (|x|^2 I - x x^T) dm (Pilkey: J_c + m (|c|^2 I - c c^T), J_c = m/12 diag(b^2 + l^2, ...))."""
    K, M, nodes, Psi, rho = box
    d = ffrf_terms(nodes, M, Psi, K)
    a, b, c = 0.04, 0.05, 0.3
    m = rho * a * b * c
    ctr = np.array([a, b, c]) / 2
    assert float(d["totalMass"]) == pytest.approx(m, rel=1e-12)
    np.testing.assert_allclose(d["Mtt"], m * np.eye(3), rtol=0, atol=1e-12 * m)
    np.testing.assert_allclose(d["chiU"], ctr, rtol=1e-12)
    Jc = m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    J = Jc + m * (ctr @ ctr * np.eye(3) - np.outer(ctr, ctr))
    # inertiaLocal = xRef~^T M xRef~ = int x~^T x~ dm = J (x~^T x~ = |x|^2 I - x x^T)
    np.testing.assert_allclose(d["inertiaLocal"], J, rtol=1e-12, atol=1e-14 * np.abs(J).max())


def test_given_reduced_stiffness_and_bad_input(box):
    K, M, nodes, Psi, _ = box
    Kr = Psi.T @ (K @ Psi)
    d = ffrf_terms(nodes, M, Psi, None, stiffness_reduced=Kr)
    np.testing.assert_array_equal(d["stiffnessMatrixReduced"], Kr)
    with pytest.raises(ValueError, match="stiffness_reduced"):
        ffrf_terms(nodes, M, Psi)
    with pytest.raises(ValueError, match="Psi"):
        ffrf_terms(nodes, M, Psi[:-1], K)
    with pytest.raises(ValueError, match="M must be"):
        ffrf_terms(nodes, sp.eye(3), Psi, K)
