"""The ablation case (cases/ablation.py, exudyn_model.studies.ablation): all excitations off leaves the
mesh forces constant and no support-force peak, against the all-on run of the same model; the table
and chart are written and redrawn identically from the store (powertrain-report)."""
import json

import numpy as np

from exudyn_model.cli.report import report
from exudyn_model.report.analysis import amplitude_spectrum
from exudyn_model.studies.ablation import SOURCES, ablation_specs, variants
from exudyn_model.studies.runner import Study

# With every source off the train is a steady rotation under constant torque: what varies is the Newton
# residual left at each step (relative tolerance 1e-5) and the governor's settling after the static
# preload. Floors: mesh-force standard deviation 1e-4 of its mean (measured 2e-5 and 7e-5 over the last
# 30 ms of 50 ms, rigid shafts), support-force spectrum peaks above 20 Hz below 10 N (measured at most
# 3.3 N; 0.1 % of the ~10 kN bearing loads; the all-on peaks are 1-20 kN).
REL_STD_FLOOR = 1e-4
SUPPORT_PEAK_FLOOR_N = 10.0


def test_variants_switch_each_source_off_once():
    v = variants()
    assert list(v)[0] == "all_on" and list(v)[-1] == "all_off" and len(v) == len(SOURCES) + 2
    assert v["all_on"] == {}
    assert v["all_off"] == {"tvms": False, "mesh_error": False, "engine": "average", "bearing_ripple": False,
                            "bearing_flexibility": False, "shafts": "rigid", "mesh_law": "linear"}
    specs = ablation_specs(1400.0, None, {"shafts": "rotor"}, {"t_end": 0.05})
    assert [s.labels["variant"] for s in specs] == list(v)
    assert all(s.overrides == {"engine.speed_rpm": 1400.0} for s in specs)
    assert specs[0].options["shafts"] == "rotor" and specs[-1].options["shafts"] == "rigid"


def test_all_off_leaves_constant_mesh_forces_and_no_support_peak(tmp_path, load_case):
    out = tmp_path / "abl"
    assert load_case("ablation").main(["--shafts", "rigid", "--t-end", "0.05", "--workers", "1", "--variants",
                                       "all_on,all_off", "--out", str(out), "--quiet"]) == 0
    study = Study.open(out)
    assert list(study.dataset["variant"].values) == ["all_on", "all_off"]
    peaks = {}
    for i, name in enumerate(study.dataset["variant"].values):
        r = study.load(i)
        m = r.window()
        rel = [r[f"mesh:{p}:force"][m].std() / r[f"mesh:{p}:force"][m].mean() for p in r.meta["pairs"]]
        top = 0.0
        for b in r.meta["bearings"]:
            f, a = amplitude_spectrum(r.t[m], r[f"bearing:{b}:Fy"][m])
            top = max(top, float(a[f > 20.0].max()))
        peaks[str(name)] = (max(rel), top)
    assert peaks["all_off"][0] < REL_STD_FLOOR and peaks["all_off"][1] < SUPPORT_PEAK_FLOOR_N
    assert peaks["all_on"][0] > 100 * REL_STD_FLOOR and peaks["all_on"][1] > 100 * SUPPORT_PEAK_FLOOR_N
    rows = json.loads((out / "ablation.json").read_text())
    assert [r["variant"] for r in rows] == ["all_on", "all_off"]
    assert rows[1]["support_Fy_at_pair1_N"] < SUPPORT_PEAK_FLOOR_N < rows[0]["support_Fy_at_pair1_N"]
    assert (out / "ablation.png").stat().st_size > 10_000
    table = (out / "ablation.md").read_text()
    assert "| all_off |" in table
    redraw = tmp_path / "redraw"
    report(out, redraw, say=lambda m: None)
    assert (redraw / "ablation.md").read_text() == table
    assert (redraw / "ablation.json").read_text() == (out / "ablation.json").read_text()
    assert np.isfinite(study.dataset["pair1.rms_dynamic_N"].values).all()
