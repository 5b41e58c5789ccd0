"""Excitation figures of the paper (Fig. 3, 5, 6, 7, 8, 10) as PNG + CSV.

The program is exudyn_model.cli.excitations (installed as `powertrain excitations` and `powertrain-excitations`);
`python cases/excitations.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.excitations import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
