"""The report of a steady case from its runs: summary.json, summary.md and Fig. 13-17.

``write_case_report(results, out)`` is the one writer used at run time (cli.run_2000rpm) and when a
stored run is reopened (cli.report): the same TrainResults-like objects (``t``, ``signals``,
``meta``, ``completed``, ``window``) give the same files, byte for byte.
"""
from __future__ import annotations

import json
from pathlib import Path

from exudyn_model.config.files import write_text_atomic
from exudyn_model.report.analysis import summary
from exudyn_model.report.figures import case_figures
from exudyn_model.report.summary import case_markdown


def case_summaries(results: dict) -> dict:
    """{variant: report.analysis.summary(run) with the run's engine record} (baseline first)."""
    return {name: summary(r) | {"engine": r.meta.get("engine", {})} for name, r in results.items()}


def write_case_report(results: dict, out, figures: bool = True) -> list[Path]:
    """Write summary.json, summary.md and (if `figures`) the case figures of {variant: results} into
    `out`; the files written (figures first)."""
    out = Path(out)
    summaries = case_summaries(results)
    files = case_figures(results, out) if figures else []
    write_text_atomic(out / "summary.json", json.dumps(summaries, indent=2))
    write_text_atomic(out / "summary.md", case_markdown(summaries))
    return files + [out / "summary.json", out / "summary.md"]
