"""The multibody engine at 2000 r/min (paper section 2, Fig. 5 and 6).

The program is exudyn_model.cli.run_engine (installed as `powertrain engine` and `powertrain-engine`);
`python cases/run_engine.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.run_engine import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
