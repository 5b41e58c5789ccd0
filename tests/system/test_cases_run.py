"""cases/run_2000rpm.py end to end (rigid shafts and the default rotor shafts, a
short run): every figure, the summary and the saved results are written and read back."""
import hashlib
import json
import tomllib

import numpy as np
import pytest

from exudyn_model.system.results import TrainResults


@pytest.mark.parametrize("shafts", ["rigid", None])  # None: the default (rotor)
def test_main_case_writes_figures_summary_and_results(tmp_path, load_case, shafts):
    args = (["--shafts", shafts] if shafts else []) + ["--t-end", "0.03", "--out", str(tmp_path), "--csv"]
    assert load_case("run_2000rpm").main(args) == 0
    for name in ("fig13_mesh_force", "fig14_gear_centres", "fig15a_output_speed_bearings",
                 "fig15b_output_speed_engine", "fig16_support_forces", "fig17_support_force_y"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) == {"baseline", "rigid_bearings", "average_engine"}
    b = summary["baseline"]
    for key in ("mean_input_speed_rpm", "speed_ratio", "max_output_speed_error_percent", "support_force_peaks",
                "gear_centre_phase_deg", "mesh", "bearings", "wall_time_s", "steps_per_s"):
        assert key in b
    assert abs(b["speed_ratio_error"]) < 1e-3
    assert "4.61" in (tmp_path / "summary.md").read_text()
    r = TrainResults.load(tmp_path / "baseline")
    assert r.completed and r.meta["options"]["shafts"] == (shafts or "rotor")
    assert np.all(np.isfinite(r["mesh:pair1:force"]))
    header = (tmp_path / "baseline" / "signals.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,") and "mesh:pair1:force" in header


def test_bad_arguments_are_reported(tmp_path, capsys, load_case):
    case = load_case("run_2000rpm")
    assert case.main(["--variants", "nonsense", "--out", str(tmp_path)]) == 2
    assert case.main(["--t-end", "-1", "--out", str(tmp_path)]) == 2
    assert "error" in capsys.readouterr().err


def test_speed_and_quiet_options(tmp_path, capsys, load_case):
    """--speed-rpm sets the engine speed of the train file (checked against its range: 50 r/min
    is refused naming the key), --quiet prints nothing but errors."""
    case = load_case("run_2000rpm")
    assert case.main(["--speed-rpm", "1400", "--shafts", "rigid", "--t-end", "0.02", "--variants", "baseline",
                      "--quiet", "--out", str(tmp_path)]) == 0
    io = capsys.readouterr()
    assert io.out == "" and io.err == ""
    r = TrainResults.load(tmp_path / "baseline")
    assert r.meta["operating_point"]["engine_speed_rad_s"] == pytest.approx(1400 * np.pi / 30, rel=1e-9)
    prov = r.meta["provenance"]  # the resolved TOML carries the override and reproduces the run's train
    assert tomllib.loads(prov["resolved_toml"])["engine"]["speed_rpm"] == 1400
    assert prov["config_hash"] == hashlib.sha256(prov["resolved_toml"].encode()).hexdigest()
    assert prov["overrides"] == {"engine.speed_rpm": 1400.0} and prov["exudyn_version"]
    assert sorted(p.name for p in (tmp_path / "baseline").iterdir()) == ["metadata.json", "results.nc"]
    # 20 ms from the static preload: within 3 % (the governor's time constant is 50 ms; measured 1.2 %),
    # the default 2000 r/min would be 43 % off
    assert abs(r["omega:G33"][r.window()].mean()) == pytest.approx(1400 * np.pi / 30, rel=0.03)
    assert case.main(["--speed-rpm", "50", "--out", str(tmp_path / "x")]) == 2
    assert "engine.speed_rpm" in capsys.readouterr().err
