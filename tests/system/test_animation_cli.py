"""--animate on the main case (exudyn_model.cli.run_2000rpm): the options are checked before any
run, each naming itself, and a run writes its .pvd with the frames of the window asked for."""
import pytest

from exudyn_model.system.animation import read_pvd
from exudyn_model.system.results import TrainResults


@pytest.mark.parametrize("args, expected", [
    (["--animate-fps", "500"], "--animate-fps needs --animate"),
    (["--animate-window", "0.01", "0.02"], "--animate-window needs --animate"),
    (["--animate", "--animate-fps", "0"], "--animate-fps"),
    (["--animate", "--animate-fps", "1e6"], "--animate-fps"),  # above the 50 kHz sample rate
    (["--animate", "--animate-scale", "-1"], "--animate-scale"),
    (["--animate", "--animate-window", "0.02", "0.01"], "--animate-window"),
    (["--animate", "--animate-window", "0.01", "0.9"], "--animate-window"),  # beyond --t-end 0.5
])
def test_bad_animation_options_are_refused_up_front(tmp_path, capsys, load_case, args, expected):
    out = tmp_path / "out"
    assert load_case("run_2000rpm").main(args + ["--out", str(out)]) == 2
    assert expected in capsys.readouterr().err
    assert not out.exists()


def test_animate_writes_the_window_at_the_frame_rate(tmp_path, load_case):
    args = ["--shafts", "rigid", "--t-end", "0.02", "--variants", "baseline", "--quiet", "--animate",
            "--animate-window", "0.01", "0.015", "--animate-fps", "1000", "--out", str(tmp_path)]
    assert load_case("run_2000rpm").main(args) == 0
    entries = read_pvd(tmp_path / "baseline" / "animation" / "train.pvd")
    times = sorted({e["timestep"] for e in entries})
    assert times == pytest.approx([0.010, 0.011, 0.012, 0.013, 0.014, 0.015], abs=1e-9)
    assert all(e["file"].exists() for e in entries)
    r = TrainResults.load(tmp_path / "baseline")  # the 2-D signals are stored and read back
    assert r["shaft:input:q"].shape == (len(r.t), 12)
    assert r.meta["animation"] == {"window_s": [0.01, 0.015], "fps": 1000.0, "scale": 1.0}
