"""Speed sweep: steady runs over engine speeds, Campbell diagram, order maps, resonance table.

The program is exudyn_model.cli.speed_sweep (installed as `powertrain-sweep`);
`python cases/speed_sweep.py --help` lists its options (docs/speed_sweep.md).
"""
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from exudyn_model.cli.speed_sweep import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
