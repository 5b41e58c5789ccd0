"""The run-up command (exudyn_model.cli.run_up, cases/run_up.py): options, refused input, the files."""
import json

import pytest

from exudyn_model.cli.run_up import main
from exudyn_model.system.results import TrainResults


def test_help_lists_the_ramp_options(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    out = capsys.readouterr().out
    assert e.value.code == 0
    assert all(f in out for f in ("--from", "--to", "--rate", "--duration", "--shafts", "--out"))


@pytest.mark.parametrize("argv, match", [
    (["--from", "1000", "--to", "9000"], "engine.speed_rpm"),
    (["--blend", "-1"], "--blend"),
    (["--rate", "0"], "rate"),
    (["--from", "1000", "--to", "1000"], "differ"),
    (["--rate", "1"], "steps"),
    (["--shafts", "ffrf", "--follow-spin"], "--follow-spin"),
    (["--step", "5e-5"], "step"),
])
def test_bad_input_is_refused_before_anything_runs(argv, match, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_short_ramp_writes_the_run_and_its_order_tracks(tmp_path):
    out = tmp_path / "ramp"
    argv = ["--from", "1000", "--to", "1100", "--duration", "0.03", "--hold", "0.005", "--blend", "0.005",
            "--settle", "0.005", "--shafts", "rigid", "--revs-per-block", "0.5", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    for f in ("order_tracking.png", "order_tracks.csv", "order_peaks.json", "metadata.json", "results.nc"):
        assert (out / f).is_file(), f
    r = TrainResults.load(out)
    assert r.meta["run_up"]["end_rpm"] == 1100.0 and r.completed
    peaks = json.loads((out / "order_peaks.json").read_text())
    assert {p["label"] for p in peaks} >= {"EO 4", "pair1 mesh (33)"}
