"""powertrain-report (exudyn_model.cli.report): a stored case reopened gives the summary written at run
time, byte for byte, and its figures, without running anything."""
from exudyn_model.cli import report as report_cli


def test_reopened_case_gives_the_run_time_summary(tmp_path, load_case, monkeypatch):
    out = tmp_path / "case"
    # every variant, given in another order than the case's own (the summaries list them in the case's)
    assert load_case("run_2000rpm").main(["--shafts", "rigid", "--t-end", "0.02", "--variants",
                                          "average_engine,rigid_bearings,baseline", "--out", str(out),
                                          "--quiet"]) == 0
    at_run = {n: (out / n).read_bytes() for n in ("summary.json", "summary.md")}
    redraw = tmp_path / "redraw"
    assert load_case("report").main([str(out), "--out", str(redraw), "--quiet"]) == 0
    for name, data in at_run.items():
        assert (redraw / name).read_bytes() == data, name
    for fig in ("fig13_mesh_force", "fig14_gear_centres", "fig15b_output_speed_engine", "fig17_support_force_y"):
        assert (redraw / f"{fig}.png").stat().st_size > 10_000
    # one run folder, and the CSV export on request
    assert report_cli.main([str(out / "baseline"), "--out", str(tmp_path / "one"), "--csv", "--no-figures",
                            "--quiet"]) == 0
    assert (out / "baseline" / "signals.csv").read_text().startswith("t_s,")
    assert (tmp_path / "one" / "summary.md").is_file()


def test_report_of_a_folder_without_runs_fails_clearly(tmp_path, capsys):
    assert report_cli.main([str(tmp_path)]) == 2
    assert "holds no stored run" in capsys.readouterr().err
