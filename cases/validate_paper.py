"""The paper's section 5.2 side by side with ours: runs the steady case and writes validation.md.

The program is exudyn_model.cli.validate_paper (installed as `powertrain validate` and `powertrain-validate`);
`python cases/validate_paper.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.validate_paper import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
