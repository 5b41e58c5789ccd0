"""exudyn_model.config.run_limits on the paper train: the step against the mesh periods
(pair 1: 33 x 2000/60 = 1100 Hz, pair 2: 37 x 2538.46/60 = 1565.4 Hz, docs/train_parameters.md),
the run length, and the output step that follows the step."""
import pytest

from exudyn_model.config import run_limits
from exudyn_model.config.parts import load_checked


def test_run_limits_of_the_paper_train():
    train = load_checked()
    periods = run_limits.mesh_periods(train)
    assert periods["pair1"] == pytest.approx(1 / 1100.0) and periods["pair2"] == pytest.approx(60 / (37 * 2000 * 33 / 26))
    for t_end, step in ((0.5, 1e-5), (0.03, 3e-5), (0.06, 1e-5), (10.0, 1e-5)):
        run_limits.check_train_run(train, t_end, step)
    for t_end, step, flag in ((0.5, 1e-12, "--step"), (0.5, 7e-5, "--step"), (1e9, 1e-5, "--t-end"),
                              (0.005, 1e-5, "--t-end"), (20.0, 1e-5, "--step")):
        with pytest.raises(ValueError, match=flag):
            run_limits.check_train_run(train, t_end, step)
    assert run_limits.output_step(1e-5) == 2e-5 and run_limits.output_step(3e-5) == 3e-5
    assert run_limits.output_step(5e-6) == pytest.approx(2e-5)


def test_step_3e_5_reaches_the_run_with_an_output_step_that_follows(load_case, capsys, tmp_path, monkeypatch):
    case = load_case("run_2000rpm")
    seen = {}

    def fake_run(train, options, settings, names, out, say=print, progress=True, **files):
        seen["settings"] = settings
        raise RuntimeError("stop here")

    import exudyn_model.cli.run_2000rpm as cli

    monkeypatch.setattr(cli, "run_variants", fake_run)
    assert case.main(["--step", "3e-5", "--t-end", "0.03", "--out", str(tmp_path / "o")]) == 2
    assert "stop here" in capsys.readouterr().err
    assert seen["settings"].step == 3e-5 and seen["settings"].output_step == 3e-5
