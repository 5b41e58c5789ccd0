"""SIGINT and SIGTERM mid-run: the run ends after the current step, its results are saved with
the time reached, the case exits 1 with a one-line message and no traceback."""
import json
import os
from pathlib import Path
import signal
import subprocess
import sys

import pytest

from exudyn_model.system.results import TrainResults

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_mid_run_keeps_the_results(tmp_path, sig):
    p = subprocess.Popen([sys.executable, str(ROOT / "cases" / "run_2000rpm.py"), "--shafts", "rigid", "--t-end", "2",
                          "--variants", "baseline", "--out", str(tmp_path)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    for line in p.stdout:  # wait until the time integration runs (its first progress line)
        if "time integration:" in line:
            break
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 1, err
    assert "Traceback" not in err and f"interrupted ({sig.name}) at t = " in err
    meta = json.loads((tmp_path / "baseline" / "metadata.json").read_text())
    assert meta["status"] == "interrupted" and meta["completed"] is False and sig.name in meta["message"]
    assert 0 < meta["stopped_at"] < 2
    r = TrainResults.load(tmp_path / "baseline")  # the partial results reload, up to where the run stopped
    assert not r.completed and 0 < r.t[-1] <= meta["stopped_at"] + 1e-9 and len(r["mesh:pair1:force"]) == len(r.t)
