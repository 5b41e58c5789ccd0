"""fem.free_mode_reduction: static modes + free-free modes of the RBE2 model.

Independent references: the full FE model with the same RBE2 interfaces, assembled by
scikit-fem, its free-free eigen-solution by fem.modal.free_modes (shifted factorization of
K - sigma M, no inertia relief, no clamped reference) and its static solutions by a sparse
direct solve; the constraint modes of fem.reduction.craig_bampton (a different factorization,
of K_ii).
"""
import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fem.free_mode_reduction import static_and_free_modes
from fem.modal import free_modes
from fem.reduction import craig_bampton, node_dofs, rbe2_constraint_basis, rigid_map

skfem = pytest.importorskip("skfem")


@pytest.fixture(scope="module")
def beam():
    """Box beam 60 x 40 x 600 mm, hex8, three RBE2 rings (reference at one end)."""
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    m = skfem.MeshHex.init_tensor(np.linspace(0, 0.06, 4), np.linspace(0, 0.04, 3), np.linspace(0, 0.6, 31))
    b = skfem.Basis(m, skfem.ElementVector(skfem.ElementHex1()), intorder=3)
    K = linear_elasticity(*lame_parameters(2.1e11, 0.3)).assemble(b)

    @skfem.BilinearForm
    def mass(u, v, w):
        return 7850.0 * skfem.helpers.dot(u, v)

    M = mass.assemble(b)
    perm = b.nodal_dofs.T.ravel()
    K, M = K[perm][:, perm].tocsr(), M[perm][:, perm].tocsr()
    nodes = m.p.T
    ifs = [(f"s{i}", np.flatnonzero(np.isclose(nodes[:, 2], z))) for i, z in enumerate([0.0, 0.3, 0.6])]
    T = rbe2_constraint_basis(nodes, ifs)
    full = free_modes((T.T @ K @ T).tocsr(), (T.T @ M @ T).tocsr(), 8)
    return K, M, nodes, ifs, T, full


RADIAL = [(0, 1), (0, 1)]


def test_free_frequencies_and_shapes_are_the_full_models(beam):
    """The kept free-free modes of the RBE2 model are in the span: the reduced body's
    frequencies equal the full model's (1e-8) and its shapes match (MAC 1 - 1e-8); the
    next ones lie above the full model's (Rayleigh-Ritz)."""
    K, M, nodes, ifs, T, full = beam
    red = static_and_free_modes(K, M, nodes, ifs, 5, RADIAL)
    assert (red.n_static, red.n_eigen, red.n_modes) == (4, 5, 9)
    np.testing.assert_allclose(red.fixed_interface_frequencies, full.frequencies[:5], rtol=1e-8)
    f, X = red.free_modes()
    np.testing.assert_allclose(f[:5], full.frequencies[:5], rtol=1e-8)
    assert np.all(f[5:8] >= full.frequencies[5:8] * (1 - 1e-9))
    Xf = T @ full.shapes[:, :5]
    fr = full.frequencies
    for k in range(5):
        gap = min(abs(fr[k] / fr[i] - 1) for i in range(len(fr)) if i != k)
        assert gap > 1e-3, "the box's modes are distinct (60 x 40 mm section)"
        c = (X[:, k] @ (M @ Xf[:, k])) ** 2 / ((X[:, k] @ (M @ X[:, k])) * (Xf[:, k] @ (M @ Xf[:, k])))
        assert c > 1 - 1e-8, (k, c)


def test_static_modes_are_the_constraint_modes(beam):
    """The static columns equal craig_bampton's constraint modes -K_ii^-1 K_ib (same boundary,
    unit boundary motion; 1e-8 of the largest entry), and the basis vanishes on the reference ring."""
    K, M, nodes, ifs, _, _ = beam
    red = static_and_free_modes(K, M, nodes, ifs, 3, RADIAL)
    cb = craig_bampton(K, M, nodes, ifs, 3, RADIAL)
    S, C = np.asarray(red.mode_basis)[:, :4], np.asarray(cb.mode_basis)[:, :4]
    np.testing.assert_allclose(S, C, rtol=0, atol=1e-8 * np.abs(C).max())
    assert np.abs(red.mode_basis[node_dofs(ifs[0][1])]).max() == 0.0


def test_statically_exact_for_a_boundary_load(beam):
    """Reference: full RBE2 model, reference ring clamped, F_x = 1 kN on ring 2's master (direct
    solve): the reduced stiffness gives the same master deflection (1e-8)."""
    K, M, nodes, ifs, T, _ = beam
    red = static_and_free_modes(K, M, nodes, ifs, 4, RADIAL)
    n_free = T.shape[1] - 18
    keep = np.setdiff1d(np.arange(T.shape[1]), n_free + np.arange(6))
    f = np.zeros(keep.size)
    j = np.searchsorted(keep, n_free + 6 * 2)
    f[j] = 1e3
    u_fe = spla.spsolve((T.T @ K @ T).tocsc()[keep][:, keep], f)[j]
    ring = ifs[2][1]
    P = np.linalg.lstsq(rigid_map(nodes[ring], nodes[ring].mean(axis=0)), np.asarray(red.mode_basis)[node_dofs(ring)],
                        rcond=None)[0]
    u_red = P[0] @ np.linalg.solve(red.stiffness_reduced, 1e3 * P[0])
    assert u_red == pytest.approx(u_fe, rel=1e-8)


def test_bad_input(beam):
    K, M, nodes, ifs, _, _ = beam
    for n in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="n_free_modes"):
            static_and_free_modes(K, M, nodes, ifs, n, RADIAL)
    with pytest.raises(ValueError, match="components"):
        static_and_free_modes(K, M, nodes, ifs, 2, [(0, 1)])
    with pytest.raises(ValueError, match="K and M"):
        static_and_free_modes(K[:-3, :-3], M, nodes, ifs, 2, RADIAL)


def test_rigid_modes_in_rbe2_coordinates(beam):
    """T R_t equals the rigid-body modes of the whole mesh (exactly, up to round-off)."""
    from fem.free_mode_reduction import rigid_modes_rbe2
    from fem.reduction import rigid_body_modes

    _, _, nodes, ifs, T, _ = beam
    np.testing.assert_allclose(T @ rigid_modes_rbe2(nodes, ifs), rigid_body_modes(nodes), rtol=0, atol=1e-14)
