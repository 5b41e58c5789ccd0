"""The engine's reduced crankshaft against the full FE model up to 1.5 x engine order 24.

Limit: order 24 at 2000 r/min = 800 Hz, x 1.5 = 1200 Hz (issue 13 item 4). Reference: the full
FE model with the same RBE2 rings (fem.reduction.rbe2_constraint_basis), solved by
fem.modal.free_modes / supported_modes (shift-invert on the unreduced model): free-free, and on
radial springs on the five journal masters (the engine's main bearings act there;
3e8-1e11 N/m spans soft to stiff oil films). The default run uses the coarse tet4 mesh (30 mm,
no fillets), the slow one the engine's default tet10 mesh (32 / 8 mm, 58k nodes).
"""
import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from exudyn_model.engine.crankshaft import CrankshaftReductionSettings, interface_names, reduce_crankshaft
from fem.assembly import assemble
from fem.crankshaft import CrankshaftGeometry
from fem.modal import free_modes, supported_modes
from fem.modal_pairing import compare
from fem.modal_report import ModeSet
from fem.reduction import node_dofs, rbe2_constraint_basis, rigid_body_modes, rigid_map

F_LIMIT = 1.5 * 24 * 2000 / 60     # Hz
COARSE = CrankshaftReductionSettings(element_size=0.03, order=1)
SMALL = dataclasses.replace(CrankshaftGeometry(), fillet_radius=0.0)


def _errors(geometry, settings, k_journal=None):
    """Relative errors (reduced / full - 1) of all full-FE modes up to F_LIMIT, free-free
    (k_journal None, paired by MAC) or on radial journal springs k_journal [N/m] (in order)."""
    red = reduce_crankshaft(geometry, settings)
    mesh = red.mesh
    K, M = assemble(mesh, geometry.material)
    ifs = [(n, mesh.node_set(n)) for n in interface_names(settings)]
    T = rbe2_constraint_basis(mesh.nodes, ifs)
    Kt, Mt = (T.T @ K @ T).tocsr(), (T.T @ M @ T).tocsr()
    if k_journal is None:
        full = free_modes(Kt, Mt, 12)
        f, X = red.model.free_modes()
        c = compare(ModeSet("rbe2", full.frequencies, (), T @ full.shapes), ModeSet("cb", f, (), X), M, F_LIMIT)
        assert c.mac_diagonal.min() > 0.99
        return c.error
    n_free = T.shape[1] - 6 * len(ifs)
    d = np.zeros(T.shape[1])
    for j in range(1, 6):  # main1..main5: u_x, u_y of their masters
        d[n_free + 6 * j + np.array([0, 1])] = k_journal
    fr = supported_modes((Kt + sp.diags(d)).tocsr(), Mt, 10, [], n_rigid=2).frequencies   # axial, spin free
    B = np.hstack([rigid_body_modes(mesh.nodes), np.asarray(red.model.mode_basis)])
    Kr, Mr = B.T @ (K @ B), B.T @ (M @ B)
    for j in range(1, 6):
        ring = ifs[j][1]
        P = np.linalg.lstsq(rigid_map(mesh.nodes[ring], mesh.nodes[ring].mean(axis=0)), B[node_dofs(ring)],
                            rcond=None)[0][:2]  # the ring's master translations (exact: the ring is rigid)
        Kr += k_journal * P.T @ P
    f = np.sqrt(np.abs(sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True)))[2:] / (2 * np.pi)
    sel = fr <= F_LIMIT
    assert sel.sum() >= 3
    return f[:sel.sum()] / fr[sel] - 1


@pytest.mark.parametrize("k_journal, old_misses", [(None, True), (1e9, False), (5e9, True)])
def test_coarse_crankshaft_within_1_percent_up_to_1200_hz(k_journal, old_misses):
    """Default settings (static u_x, u_y at journals and pins + 10 free-free modes): within 1 %
    (measured: free-free 1e-8, on springs <= 0.71 %). The classic fixed-interface basis (8 modes)
    misses it free-free (1.9 %) and on stiff springs (2.1 %), so the comparison can fail."""
    err = _errors(SMALL, COARSE, k_journal)
    assert np.abs(err).max() < 0.01, err
    assert err.min() > -1e-7   # a Ritz basis is stiffer
    if old_misses:
        old = _errors(SMALL, dataclasses.replace(COARSE, modes="fixed-interface", n_eigenmodes=8), k_journal)
        assert np.abs(old).max() > 0.01, old


@pytest.mark.slow
@pytest.mark.parametrize("k_journal", [None, 1e9])
def test_default_crankshaft_within_1_percent_up_to_1200_hz(k_journal):
    """The engine's default crankshaft (tet10, 58k nodes; minutes): within 1 % up to 1200 Hz."""
    err = _errors(CrankshaftGeometry(), CrankshaftReductionSettings(), k_journal)
    assert np.abs(err).max() < 0.01, err
