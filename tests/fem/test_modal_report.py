"""Modal report of one body (fem.modal_report and its helpers) and the
`cases/modal_report.py` CLI.

Fast tests run a small stepped shaft (coarse hex8 mesh, ~1400 DOF) and, for
the CLI, the default train's input shaft on a coarse mesh. The slow test runs
the verification of the default train's shafts at the default [fe] settings.
"""
from dataclasses import replace
import json
import math
from pathlib import Path
import re
import sys

import numpy as np
import pytest
import scipy.linalg as sla

from fem.assembly import assemble
from fem.export import read_vtu
from fem.geometry import Seat, Segment, ShaftGeometry
from fem.modal import supported_modes
from fem.modal_pairing import compare
from fem.modal_report import ModalReportSettings, ModeSet, run_modal_report, static_check
from fem.modal_report_figures import axis_line
from fem.modal_supports import SeatSupport, n_rigid_modes, support_matrices
from fem.pipeline import interface_sets
from fem.reduction import rbe2_constraint_basis, rigid_body_modes
from fem.shaft_mesh import mesh_shaft

ROOT = Path(__file__).resolve().parents[2]
GEOM = ShaftGeometry("small", (Segment(0.06, 0.035), Segment(0.12, 0.045), Segment(0.12, 0.04)),
                     (Seat("B1", "bearing", 0.03, 0.02), Seat("G", "gear", 0.12, 0.04),
                      Seat("B2", "bearing", 0.27, 0.02)))
SUPPORTS = (SeatSupport("B1", (3e8, 2e8), 1e8, 0.3), SeatSupport("B2", (3e8, 2e8), 0.0, 1.0))
SETTINGS = ModalReportSettings(f_max=12000.0, n_modes=8)
N_EIGEN = 6


@pytest.fixture(scope="module")
def small():
    mesh = mesh_shaft(GEOM, element_type="hex8", n_circ=8, element_length=0.02)
    K, M = assemble(mesh, GEOM.material)
    ifs = interface_sets(GEOM, mesh, "ring")
    rep = run_modal_report("small", mesh, GEOM.material, ifs, SUPPORTS, n_eigenmodes=N_EIGEN, geometry=GEOM,
                           settings=SETTINGS, orders=[("mesh", 33.0)], K=K, M=M)
    return mesh, K, M, ifs, rep


def _dense_cb_frequencies(Kt, Mt, n_master, n_eigen):
    """Independent Craig-Bampton of the RBE2 model in dense algebra: boundary =
    all master DOFs (the last n_master), static modes [-Kii^-1 Kib; I] and the
    lowest n_eigen fixed-interface modes, Rayleigh-Ritz (Craig & Bampton 1968)."""
    n = Kt.shape[0]
    i, b = np.arange(n - n_master), np.arange(n - n_master, n)
    Kii, Kib = Kt[np.ix_(i, i)], Kt[np.ix_(i, b)]
    _, phi = sla.eigh(Kii, Mt[np.ix_(i, i)], subset_by_index=[0, n_eigen - 1])
    B = np.zeros((n, n_master + n_eigen))
    B[i, :n_master] = -np.linalg.solve(Kii, Kib)
    B[b, :n_master] = np.eye(n_master)
    B[i, n_master:] = phi
    w2 = sla.eigh(B.T @ Kt @ B, B.T @ Mt @ B, eigvals_only=True)
    return np.sqrt(np.abs(w2[6:])) / (2 * np.pi)


def test_json_keys_and_cb_error_match_dense_recomputation(small):
    """Reference: dense (LAPACK) eigen-solutions of the full FE model with the
    same RBE2 interfaces and an independently built dense Craig-Bampton basis
    (Craig & Bampton 1968, all masters as boundary); the JSON errors must be
    f_CB / f_full - 1 of these values."""
    mesh, K, M, ifs, rep = small
    d = json.loads(rep.to_json())
    for key in ("name", "mass", "inertia_axis", "inertia_tensor_com", "mesh", "cases", "comparisons",
                "beam_reference", "supports", "campbell_crossings", "static_check", "timings"):
        assert key in d
    assert set(d["cases"]) == {"free", "rbe2", "cb", "springs", "fixed", "cb_springs"}
    assert d["mesh"]["n_nodes"] == mesh.n_nodes and d["mesh"]["n_elements"] == mesh.n_elements
    T = rbe2_constraint_basis(mesh.nodes, ifs)
    Kt, Mt = (T.T @ K @ T).toarray(), (T.T @ M @ T).toarray()
    f_full = np.sqrt(np.abs(sla.eigh(Kt, Mt, eigvals_only=True)[6:])) / (2 * np.pi)
    f_cb = _dense_cb_frequencies(Kt, Mt, 6 * len(ifs), N_EIGEN)
    c = d["comparisons"]["cb_vs_rbe2"]
    n = len(c["f_reference"])
    assert n == np.count_nonzero(f_full <= SETTINGS.f_max) >= 8
    assert np.array(c["f_reference"]) == pytest.approx(f_full[:n], rel=1e-7)
    assert np.array(c["f_candidate"]) == pytest.approx(f_cb[c["pairs"]], rel=1e-7)
    assert np.array(c["error"]) == pytest.approx(f_cb[c["pairs"]] / f_full[:n] - 1, abs=1e-7)
    assert c["max_abs_error"] == pytest.approx(np.abs(f_cb[c["pairs"]] / f_full[:n] - 1).max(), abs=1e-7)
    assert d["cases"]["free"]["frequencies"][0] < d["cases"]["rbe2"]["frequencies"][0]


def test_interfaces_and_reduction_only_stiffen(small):
    """Reference: Rayleigh's principle / Courant-Fischer: constraining the
    interfaces rigid (RBE2) cannot lower any eigenvalue of the free body, and
    a Rayleigh-Ritz reduction (Craig-Bampton) gives upper bounds of the model
    it reduces. Every paired mode therefore has error >= 0."""
    rep = small[4]
    stiff = rep.comparisons["rbe2_vs_free"]
    assert np.all(stiff.error > -1e-9)
    assert stiff.error.max() > 1e-3  # the interfaces are visible
    assert np.all(rep.comparisons["cb_vs_rbe2"].error > -1e-9)
    assert np.all(stiff.mac_diagonal > 0.99)


def test_stiff_springs_converge_to_fixed_supports(small):
    """Reference: the penalty method converges to the constrained problem as
    k -> inf (the supported eigenvalues rise monotonically with k and the gap
    closes like 1/k; Zienkiewicz & Taylor, vol. 1, sec. 3.11)."""
    mesh, K, M, ifs, rep = small
    fixed = rep.cases["fixed"].frequencies[:8]
    nr = n_rigid_modes(mesh.nodes, ifs, SUPPORTS)
    prev, gaps = None, []
    for k in (1e9, 1e11, 1e13):
        sup = [SeatSupport(s.seat, (k, k), k if s.axial > 0 else 0.0, s.angle) for s in SUPPORTS]
        Ks, Tc = support_matrices(K.shape[0], ifs, sup)
        f = supported_modes((Tc.T @ (K + Ks) @ Tc).tocsr(), (Tc.T @ M @ Tc).tocsr(), 8, [], n_rigid=nr).frequencies
        if prev is not None:
            assert np.all(f >= prev * (1 - 1e-9))
        prev = f
        gaps.append(np.abs(f / fixed - 1).max())
    assert gaps[2] < 1e-3 < gaps[0]
    assert gaps[2] < 0.05 * gaps[1]


def test_rigid_mode_count_of_supports(small):
    """Reference: rigid-body kinematics of a shaft on bearing points: two radial
    supports leave torsion and axial sliding (2), an axial spring removes the
    sliding (1); one radial+axial seat leaves the three rotations (3)."""
    mesh, _, _, ifs, rep = small
    k = 1e8
    assert n_rigid_modes(mesh.nodes, ifs, [SeatSupport("B1", (k, k)), SeatSupport("B2", (k, k))]) == 2
    assert n_rigid_modes(mesh.nodes, ifs, SUPPORTS) == 1 == rep.cases["springs"].rigid
    assert n_rigid_modes(mesh.nodes, ifs, [SeatSupport("G", (k, k), k)]) == 3


def test_degenerate_pairs_are_aligned(small):
    """Reference: a rotation inside a degenerate eigenspace is again a set of
    eigenvectors; the aligned MAC must be 1 while the plain MAC of the rotated
    pair is cos^2(37 deg) = 0.638."""
    mesh, K, M, ifs, rep = small
    free = rep.cases["free"]
    assert free.frequencies[1] / free.frequencies[0] - 1 < 1e-6  # bending pair
    a = np.radians(37.0)
    Phi = free.shapes.copy()
    Phi[:, :2] = free.shapes[:, :2] @ np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    rotated = ModeSet("rotated", free.frequencies, free.types, Phi)
    c = compare(free, rotated, M, SETTINGS.f_max)
    assert c.mac_diagonal == pytest.approx(1.0, abs=1e-9)
    assert c.error == pytest.approx(0.0, abs=1e-12)
    plain = float((free.shapes[:, 0] @ (M @ Phi[:, 0])) ** 2)
    assert plain == pytest.approx(math.cos(a) ** 2, rel=1e-6)


def test_axis_line_of_rigid_motions(small):
    """Reference: closed form: a rigid translation gives u = 1 at every
    station, a small rotation theta about z gives the twist theta."""
    mesh = small[0]
    R = rigid_body_modes(mesh.nodes)
    z, U = axis_line(mesh.nodes, R[:, [0, 5]])
    assert z[0] == pytest.approx(0.0) and z[-1] == pytest.approx(GEOM.length)
    assert U[0, :, 0] == pytest.approx(1.0) and U[0, :, 3] == pytest.approx(0.0, abs=1e-12)
    assert U[1, :, 3] == pytest.approx(1.0) and U[1, :, 2] == pytest.approx(0.0, abs=1e-12)


def test_static_check_is_exact_and_mass_properties(small):
    """Reference: Guyan/Craig-Bampton static completeness (Guyan 1965): a load
    on an interface master gives the full-FE (same RBE2 interfaces) answer to
    round-off; mass and inertia from the mass matrix (1^T M 1, R^T M R) equal
    the direct quadrature of rho over the elements
    (fem.assembly.rigid_body_properties, an independent code path)."""
    from fem.assembly import rigid_body_properties

    mesh, K, M, ifs, rep = small
    s = rep.static
    assert s["seat"] == "G" and s["clamped"] == "B1"
    assert s["rel_error"] < 1e-8
    assert s["deflection_fe"] > 0
    rb = rigid_body_properties(mesh, GEOM.material.density)
    assert rep.mass == pytest.approx(rb.mass, rel=1e-10)
    assert rep.inertia == pytest.approx(rb.inertia_about_com, rel=1e-8, abs=1e-12)
    assert rep.axial_inertia == pytest.approx(rb.inertia[2, 2], rel=1e-10)
    assert rep.exact["mass"] == pytest.approx(GEOM.mass)


def test_bad_input_gives_clear_errors(small):
    """Reference: the house rule: bad input raises ValueError naming the problem."""
    mesh, K, M, ifs, _ = small
    run = lambda sup, i=ifs: run_modal_report("small", mesh, GEOM.material, i, sup, K=K, M=M,  # noqa: E731
                                              settings=SETTINGS)
    with pytest.raises(ValueError, match="no bearing seats"):
        run(())
    with pytest.raises(ValueError, match="'X' is not an interface"):
        run([SeatSupport("X", (1e8, 1e8))])
    with pytest.raises(ValueError, match="no interfaces"):
        run(SUPPORTS, [])
    with pytest.raises(ValueError, match="interface 'G' must be >= 3 mesh nodes"):
        run(SUPPORTS, [ifs[0], ("G", np.zeros(0, dtype=int)), ifs[2]])
    with pytest.raises(ValueError, match="radial"):
        SeatSupport("B1", (-1.0, 1e8))
    with pytest.raises(ValueError, match="angle must be 0"):
        SeatSupport("B1", (math.inf, 1e8), 0.0, 0.5)
    with pytest.raises(ValueError, match="f_max"):
        ModalReportSettings(f_max=0.0)
    with pytest.raises(ValueError, match="static_seat"):
        run_modal_report("small", mesh, GEOM.material, ifs, SUPPORTS, K=K, M=M,
                         settings=ModalReportSettings(f_max=12000.0, static_seat="B1"))


def _coarse_config(tmp_path) -> Path:
    text = (ROOT / "exudyn_model" / "data" / "paper_train.toml").read_text()
    text, n0 = re.subn(r'(?m)^element_type = "hex20"', 'element_type = "hex8"', text)
    text, n1 = re.subn(r"(?m)^n_circumferential = \d+", "n_circumferential = 8", text)
    text, n2 = re.subn(r"(?m)^element_length_mm = [\d.]+", "element_length_mm = 40.0", text)
    assert n0 == n1 == n2 == 1
    p = tmp_path / "coarse.toml"
    p.write_text(text)
    return p


def _cli():
    sys.path.insert(0, str(ROOT / "cases"))
    try:
        import modal_report
    finally:
        sys.path.pop(0)
    return modal_report


def test_cli_end_to_end_writes_report(tmp_path, monkeypatch, capsys):
    """Reference: the files the brief lists (report.md, JSON with the keys,
    PNG figures, a VTU that meshio reads back with one field per mode <= f_max)."""
    monkeypatch.setenv("POWERTRAIN_CACHE", "off")
    out = tmp_path / "modal"
    rc = _cli().main(["--config", str(_coarse_config(tmp_path)), "--out", str(out), "--shafts", "input",
                      "--bearing-load", "10000", "--no-crankshaft"])
    assert rc == 0
    for f in ("report.md", "input.json", "input.vtu", "input_modes.png", "input_campbell.png", "input_mac.png",
              "input_frequencies.png"):
        assert (out / f).is_file() and (out / f).stat().st_size > 0, f
    d = json.loads((out / "input.json").read_text())
    assert d["orders"][0]["order"] == pytest.approx(1.0)
    assert {o["order"] for o in d["orders"]} >= {4.0, 8.0, 33.0, 66.0}
    assert [s["seat"] for s in d["supports"]] == ["B1", "B2", "B3"]
    assert d["supports"][0]["axial"] > 0 and d["supports"][1]["axial"] == 0
    n_fields = sum(c["n_upto_f_max"] for k, c in d["cases"].items() if k in ("free", "rbe2", "cb", "springs"))
    vtu = read_vtu(out / "input.vtu")
    assert sum(1 for k in vtu.point_data if not k.startswith("set_")) == n_fields
    md = (out / "report.md").read_text()
    assert "## input" in md and "input_campbell.png" in md and "stiffening" in md
    assert "input: free-free modes" in capsys.readouterr().out


def test_cli_unknown_shaft(tmp_path, capsys):
    """Reference: bad input stops with exit code 2 and names the shaft."""
    assert _cli().main(["--shafts", "nope", "--out", str(tmp_path)]) == 2
    assert "'nope' is not a shaft of the train" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("name", ["input", "intermediate", "output"])
def test_default_train_reduction_meets_the_verification(name):
    """Reference: the full FE model with the same RBE2 interfaces (sparse
    shift-invert eigen-solution and sparse direct static solution). At the
    TOML's [fe] settings the Craig-Bampton free-free frequencies must be within
    1 % for all modes up to 5 kHz, MAC diagonal > 0.99, and the seat deflection
    under a gear-seat force with the reference bearing clamped within 0.5 %."""
    from exudyn_model.config.params import load_train
    from exudyn_model.shafts.reduce import reduce_train_shaft
    from fem.modal import free_modes

    train = load_train()
    rs = reduce_train_shaft(train, name, with_ffrf=False)
    ifs = interface_sets(rs.geometry, rs.mesh, rs.settings.interface)
    K, M = assemble(rs.mesh, rs.geometry.material)
    T = rbe2_constraint_basis(rs.mesh.nodes, ifs)
    r = free_modes((T.T @ K @ T).tocsr(), (T.T @ M @ T).tocsr(), 12)
    full = ModeSet("rbe2", r.frequencies, (), T @ r.shapes)
    f, X = rs.model.free_modes()
    c = compare(full, ModeSet("cb", f, (), X), M, 5000.0)
    assert c.f_reference.size >= 5
    assert np.abs(c.error).max() < 0.01, f"n_eigenmodes = {rs.settings.n_eigenmodes}: errors {c.error}"
    assert c.mac_diagonal.min() > 0.99
    gear = next(s.name for s in rs.geometry.seats if s.kind == "gear")
    s = static_check(K, rs.mesh.nodes, ifs, rs.model, gear, 1e4)
    assert abs(s["deflection_cb"] / s["deflection_fe"] - 1) < 0.005


@pytest.mark.slow
def test_cli_crankshaft_reports_the_engine_model(tmp_path, monkeypatch, capsys):
    """The crankshaft (by default) on a coarse mesh (50 mm elements): the report analyses the
    reduced model the multibody engine uses (exudyn_model.engine.crankshaft: radial
    boundary, 18 static + 10 free-free modes) up to 1.5 x engine order 24, within 1 % of the
    full FE model there, and its mass equals the analytic primitives (1 %). A second run loads
    the full-FE results from the cache; --no-crankshaft leaves the crankshaft out."""
    monkeypatch.setenv("POWERTRAIN_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "modal"
    rc = _cli().main(["--config", str(_coarse_config(tmp_path)), "--out", str(out), "--shafts", "input",
                      "--bearing-load", "10000", "--crank-element-size", "0.05"])
    assert rc == 0
    d = json.loads((out / "crankshaft.json").read_text())
    assert d["n_static_modes"] == 18 and d["n_eigenmodes"] == 10
    assert d["f_max"] == pytest.approx(1.5 * 24 * 2000 / 60)
    assert d["mass"] == pytest.approx(d["exact"]["mass"], rel=0.01)
    assert d["comparisons"]["cb_vs_rbe2"]["pairs"] and d["comparisons"]["cb_vs_rbe2"]["max_abs_error"] < 0.01
    capsys.readouterr()
    assert _cli().main(["--config", str(_coarse_config(tmp_path)), "--out", str(out), "--shafts", "input",
                        "--bearing-load", "10000", "--crank-element-size", "0.05"]) == 0
    assert "crankshaft: full-FE modes and static check from the cache" in capsys.readouterr().out
    assert json.loads((out / "crankshaft.json").read_text())["comparisons"] == d["comparisons"]
    assert _cli().main(["--config", str(_coarse_config(tmp_path)), "--out", str(tmp_path / "m2"), "--shafts",
                        "input", "--bearing-load", "10000", "--no-crankshaft"]) == 0
    assert not (tmp_path / "m2" / "crankshaft.json").exists()


def test_full_fe_results_are_cached_and_keyed_on_their_inputs(small, tmp_path, monkeypatch):
    """Reference: the uncached report of the fixture. A cached rerun gives the same
    frequencies, shapes and static deflection without solving (the solvers are replaced by
    a stub that fails); a changed support or interface set is a new key (solved again)."""
    import fem.modal_full as modal_full

    mesh, K, M, ifs, ref = small
    monkeypatch.setenv("POWERTRAIN_CACHE", str(tmp_path))
    args = ("small", mesh, GEOM.material, ifs)
    kw = dict(n_eigenmodes=N_EIGEN, geometry=GEOM, settings=SETTINGS, orders=[("mesh", 33.0)], K=K, M=M, cache=True)
    first = run_modal_report(*args, SUPPORTS, **kw)
    assert len(list((tmp_path / "modal").glob("*.npz"))) == 1

    def no_solve(*a, **k):
        raise AssertionError("full-FE solve although cached")

    monkeypatch.setattr(modal_full, "free_modes", no_solve)
    monkeypatch.setattr(modal_full, "supported_modes", no_solve)
    monkeypatch.setattr(modal_full, "static_master_displacement", no_solve)
    again = run_modal_report(*args, SUPPORTS, **kw)
    for rep in (first, again):
        for c in ("free", "rbe2", "springs", "fixed", "cb", "cb_springs"):
            np.testing.assert_array_equal(rep.cases[c].frequencies, ref.cases[c].frequencies)
            np.testing.assert_array_equal(rep.cases[c].shapes, ref.cases[c].shapes)
        assert rep.static == ref.static
        np.testing.assert_array_equal(rep.comparisons["cb_vs_rbe2"].error, ref.comparisons["cb_vs_rbe2"].error)
    other = (SeatSupport("B1", (3e8, 2e8), 1e8, 0.3), SeatSupport("B2", (3e8, 2.5e8), 0.0, 1.0))
    with pytest.raises(AssertionError, match="although cached"):
        run_modal_report(*args, other, **kw)
    with pytest.raises(AssertionError, match="although cached"):
        run_modal_report(*args, SUPPORTS, **{**kw, "settings": replace(SETTINGS, f_max=11000.0)})
