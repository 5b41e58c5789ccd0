"""Modal analysis report of the train's shafts (and the crankshaft).

The program is exudyn_model.cli.modal_report (installed as `powertrain modal` and `powertrain-modal`);
`python cases/modal_report.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.modal_report import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
