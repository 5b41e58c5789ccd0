"""Run-up: an engine-speed ramp as one transient, and its order tracking (docs/run_up.md).

The program is exudyn_model.cli.run_up (installed as `powertrain-run-up`); `python cases/run_up.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.run_up import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
