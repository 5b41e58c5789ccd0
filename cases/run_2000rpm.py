"""The steady 2000 r/min case of the paper (section 5.2), figures and summary.

The program is exudyn_model.cli.run_2000rpm (installed as `powertrain run` and `powertrain-run`);
`python cases/run_2000rpm.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.run_2000rpm import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
