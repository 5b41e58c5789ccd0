"""Redraw the figures and the summary of stored runs (a case, one run or a study folder).

The program is exudyn_model.cli.report (installed as `powertrain-report`); `python cases/report.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.report import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
