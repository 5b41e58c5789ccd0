"""The installed commands (pyproject [project.scripts]) answer --help, each with its own options."""
import os
import shutil
import subprocess
import sys

import pytest

COMMANDS = {"powertrain-run": "--mesh-law", "powertrain-validate": "--shafts", "powertrain-engine": "--crankshaft",
            "powertrain-modal": "--f-max", "powertrain-excitations": "--bearing",
            "powertrain-ablation": "--scheduler", "powertrain-report": "RUN_DIR", "powertrain-sweep": "--t-end"}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_command_help(command):
    exe = shutil.which(command) or shutil.which(command, path=os.path.dirname(sys.executable))
    if exe is None:
        pytest.skip(f"{command} is not installed (pip install .)")
    r = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "usage:" in r.stdout and COMMANDS[command] in r.stdout and r.stderr == ""
