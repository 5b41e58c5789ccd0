"""Redraw the figures and the summary of stored runs, without running anything.

RUN_DIR is one of:
* a case folder (powertrain-run --out DIR): its variant folders (baseline, rigid_bearings,
  average_engine) are reloaded and summary.json, summary.md and Fig. 13-17 are written again, the
  same files (byte for byte for the summaries) as at run time;
* one run folder (results.nc + metadata.json, e.g. DIR/baseline or a study's runs/<key>): its
  summary and the figures of one run (Fig. 13, 14);
* a study folder (study.nc: powertrain ablation, a speed sweep, run_study): the ablation table and bar
  chart for an ablation study, otherwise a table of the runs (labels, status, mesh-force RMS).

--csv also writes each reloaded run's main signals as signals.csv (units in the header).
"""
from __future__ import annotations

import argparse
from pathlib import Path

from exudyn_model.cli.common import add_progress_arguments, fail
from exudyn_model.config.files import write_text_atomic
from exudyn_model.report.case_report import write_case_report
from exudyn_model.studies.ablation_report import write_ablation_report
from exudyn_model.studies.runner import Study
from exudyn_model.studies.store import STORE, study_markdown
from exudyn_model.system.results import TrainResults
from exudyn_model.system.steady_case import VARIANTS


def _runs(run_dir: Path) -> dict:
    """{variant: TrainResults} of a case folder, or {"baseline": run} of one run folder."""
    if (run_dir / "metadata.json").is_file():
        return {"baseline": TrainResults.load(run_dir)}
    names = sorted(p.name for p in run_dir.iterdir() if (p / "metadata.json").is_file())
    if "baseline" not in names:
        raise ValueError(f"{run_dir} holds no stored run: no metadata.json, no study.nc and no baseline/ "
                         f"folder (found run folders: {names})")
    # the order of the run-time summaries (steady_case.check_variants), then any other run folders
    order = [n for n in VARIANTS if n in names] + [n for n in names if n not in VARIANTS]
    return {n: TrainResults.load(run_dir / n) for n in order}


def report(run_dir, out=None, figures: bool = True, csv: bool = False, say=print) -> list[Path]:
    """Write the report of the stored runs in `run_dir` (module docstring) into `out` (default:
    run_dir); the files written."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ValueError(f"RUN_DIR {run_dir} is not a folder")
    out = Path(out) if out is not None else run_dir
    out.mkdir(parents=True, exist_ok=True)
    if (run_dir / STORE).is_file():
        study = Study.open(run_dir)
        if study.dataset.attrs.get("study") == "ablation":
            return write_ablation_report(study, out, figures=figures)
        return [write_text_atomic(out / "study.md", study_markdown(study.dataset))]
    runs = _runs(run_dir)
    if csv:
        for name, r in runs.items():
            folder = run_dir if (run_dir / "metadata.json").is_file() else run_dir / name
            r.write_csv(folder / "signals.csv")
            say(f"  {folder / 'signals.csv'}")
    return write_case_report(runs, out, figures=figures)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", metavar="RUN_DIR", help="a case, run or study folder (see above)")
    ap.add_argument("--out", default=None, help="where the report goes (default: RUN_DIR)")
    ap.add_argument("--no-figures", action="store_true", help="the summary only, no figures")
    ap.add_argument("--csv", action="store_true", help="also write each run's signals.csv")
    add_progress_arguments(ap)
    a = ap.parse_args(argv)
    say = (lambda m: None) if a.quiet else (lambda m: print(m, flush=True))
    try:
        files = report(a.run_dir, a.out, figures=not a.no_figures, csv=a.csv, say=say)
    except (ValueError, OSError, KeyError) as e:
        return fail(e)
    for f in files:
        say(f"  {f}")
    return 0
