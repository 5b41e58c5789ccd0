"""Excitation ablation at one engine speed: every excitation on, each one off in turn, all off.

The program is exudyn_model.cli.ablation (installed as `powertrain-ablation`); `python cases/ablation.py --help`
lists its options.
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.ablation import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
