"""`powertrain modal --shaft FILE.toml` (exudyn_model.cli.shaft_modal): a shaft file alone, no train.

A uniform steel rod, L = 600 mm, D = 30 mm, on two bearing seats 15 mm from its ends, coarse mesh (8 around,
25 mm, 8 eigenmodes). References (closed form, Euler-Bernoulli beam, EI/(rho A) = (E/rho) D^2/16):
* free-free first bending pair: f = (4.730041^2 / (2 pi L^2)) sqrt(EI / rho A) = 383.7 Hz; the solid is a
  Timoshenko beam, lower by shear and rotary inertia (~0.6 % at L/D = 20), so within 1 % and below;
* on rigid bearings (pinned at the seat centres, span l = 570 mm, 15 mm overhangs): f = (pi^2 / (2 pi l^2))
  sqrt(EI / rho A) = 187.5 Hz, within 1 %.
"""
import json
import math

import pytest

from exudyn_model.cli import main as dispatcher

ROD = """
title = "a uniform rod"
[materials.steel]
youngs_modulus_GPa = 210.0
poisson_ratio = 0.3
density_kg_per_m3 = 7850.0

[fe]
n_circumferential = 8
element_length_mm = 25.0
n_eigenmodes = 8

[[shafts]]
name = "rod"
segments = [{ length_mm = 600.0, outer_diameter_mm = 30.0 }]
seats = [
  { name = "B1", kind = "bearing", z_center_mm = 15.0, width_mm = 20.0 },
  { name = "G", kind = "gear", z_center_mm = 300.0, width_mm = 30.0 },
  { name = "B2", kind = "bearing", z_center_mm = 585.0, width_mm = 20.0 },
]
"""
E, RHO, L, D, SPAN = 210e9, 7850.0, 0.6, 0.03, 0.57


def test_a_shaft_file_alone_gets_the_modal_report(tmp_path, capsys):
    f = tmp_path / "rod.toml"
    f.write_text(ROD, encoding="utf-8")
    out = tmp_path / "out"
    assert dispatcher.main(["modal", "--shaft", str(f), "--out", str(out), "--f-max", "1500", "--quiet"]) == 0
    assert capsys.readouterr().out == ""  # --quiet
    report = (out / "report.md").read_text()
    assert "# Modal report: a uniform rod" in report and "## rod" in report
    d = json.loads((out / "rod.json").read_text())
    c = math.sqrt(E / RHO) * D / 4  # sqrt(EI / (rho A))
    free = [f for f, t in zip(d["cases"]["free"]["frequencies"], d["cases"]["free"]["types"]) if t == "bending"]
    f_free = 4.730041 ** 2 / (2 * math.pi * L ** 2) * c
    assert free[0] == pytest.approx(free[1], rel=1e-6)  # the pair of an axisymmetric shaft
    assert -0.01 < free[0] / f_free - 1 < 0
    fixed = [f for f, t in zip(d["cases"]["fixed"]["frequencies"], d["cases"]["fixed"]["types"]) if t == "bending"]
    assert fixed[0] == pytest.approx(math.pi ** 2 / (2 * math.pi * SPAN ** 2) * c, rel=0.01)
    # the supports the option asked for: 3e8 N/m radial on both, axial on the first
    assert [(s["seat"], s["radial"], s["axial"]) for s in d["supports"]] == [("B1", [3e8, 3e8], 3e8),
                                                                           ("B2", [3e8, 3e8], 0.0)]
    for name in ("rod_modes.png", "rod_campbell.png", "rod.vtu"):
        assert (out / name).stat().st_size > 0


@pytest.mark.parametrize("args, match", [
    (["--config", "x.toml"], "--config and --speed-rpm belong to a train"),
    (["--bearing-load", "5000"], "--bearing-load needs a train's bearings"),
    (["--support-stiffness", "1e20"], "--support-stiffness"),
    (["--shafts", "nope"], "'nope' is not a shaft of"),
])
def test_options_that_need_a_train_are_refused(tmp_path, capsys, args, match):
    f = tmp_path / "rod.toml"
    f.write_text(ROD, encoding="utf-8")
    assert dispatcher.main(["modal", "--shaft", str(f), "--out", str(tmp_path / "o"), *args]) == 2
    assert match in capsys.readouterr().err


def test_a_shaft_without_bearing_seats_is_refused(tmp_path, capsys):
    f = tmp_path / "rod.toml"
    f.write_text(ROD.replace('kind = "bearing"', 'kind = "gear"'), encoding="utf-8")
    assert dispatcher.main(["modal", "--shaft", str(f), "--out", str(tmp_path / "o")]) == 2
    assert "shaft 'rod' has no seat of kind 'bearing'" in capsys.readouterr().err
