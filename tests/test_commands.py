"""The installed commands (pyproject [project.scripts]) answer --help, each with its own options; the one
`powertrain` command dispatches to every subcommand, none of whose --help loads a heavy module, and a subcommand whose
module is missing or cannot be imported leaves the others working."""
import os
import shutil
import subprocess
import sys

import pytest

from exudyn_model.cli import main as dispatcher

COMMANDS = {"powertrain-run": "--mesh-law", "powertrain-validate": "--shafts", "powertrain-engine": "--crankshaft",
            "powertrain-modal": "--f-max", "powertrain-excitations": "--bearing",
            "powertrain-ablation": "--scheduler", "powertrain-report": "RUN_DIR", "powertrain-sweep": "--t-end",
            "powertrain-run-up": "--follow-spin"}
# one option each subcommand's --help must list (its own parser answered)
SUBCOMMAND_OPTION = {"run": "--mesh-law", "validate": "--shafts", "engine": "--crankshaft", "modal": "--f-max",
                     "excitations": "--bearing", "ablation": "--scheduler", "report": "RUN_DIR", "sweep": "--t-end",
                     "run-up": "--follow-spin"}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_command_help(command):
    exe = shutil.which(command) or shutil.which(command, path=os.path.dirname(sys.executable))
    if exe is None:
        pytest.skip(f"{command} is not installed (pip install .)")
    r = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "usage:" in r.stdout and COMMANDS[command] in r.stdout and r.stderr == ""


# what no subcommand's --help may load: each is a heavy import (0.1-1 s) that only some work needs, and
# --help must answer fast (the 1 s; measured by benchmarks/bench_help.py, not in a timed test)
HEAVY_MODULES = ("matplotlib", "matplotlib.pyplot", "xarray", "h5netcdf", "h5py", "dask", "distributed", "gmsh",
                 "pandas", "scipy.interpolate", "sympy", "meshio")
_PROBE = """
import sys
from exudyn_model.cli import main as dispatcher
try:
    code = dispatcher.main([sys.argv[1], "--help"])
except SystemExit as e:
    code = e.code
print("HEAVY:" + ",".join(m for m in sys.argv[2].split(",") if m in sys.modules))
sys.exit(code or 0)
"""


@pytest.mark.parametrize("sub", [n for n in dispatcher.SUBCOMMANDS if dispatcher.available(n)])
def test_every_subcommand_help_answers_without_heavy_imports(sub):
    r = subprocess.run([sys.executable, "-c", _PROBE, sub, ",".join(HEAVY_MODULES)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert r.stdout.startswith(f"usage: powertrain {sub} ")
    if sub in SUBCOMMAND_OPTION:
        assert SUBCOMMAND_OPTION[sub] in r.stdout
    heavy = r.stdout.rsplit("HEAVY:", 1)[1].strip()
    assert heavy == "", f"powertrain {sub} --help imports {heavy}"


def test_every_option_has_help_text(monkeypatch):
    """Every option of every subcommand says what it does (an option without help prints as its bare flag), and
    the --crankshaft choice has the same default wherever it is offered."""
    import argparse
    import importlib

    class Stop(Exception):
        pass

    parsers = []

    def parse_args(self, args=None, namespace=None):
        parsers.append(self)
        raise Stop

    monkeypatch.setattr(argparse.ArgumentParser, "parse_args", parse_args)
    for sub in SUBCOMMAND_OPTION:
        module = importlib.import_module(f"exudyn_model.cli.{dispatcher.SUBCOMMANDS[sub][0]}")
        with pytest.raises(Stop):
            module.main([])
        actions = [a for a in parsers[-1]._actions if a.option_strings and a.help is not argparse.SUPPRESS]
        missing = [a.option_strings[0] for a in actions if not a.help]
        assert not missing, f"powertrain {sub}: options without help text: {missing}"
        for a in actions:
            if "--crankshaft" in a.option_strings and a.choices:
                assert a.default == "rigid", f"powertrain {sub} --crankshaft default {a.default!r}"
        assert any("--quiet" in a.option_strings for a in actions), f"powertrain {sub} has no --quiet"


def test_top_level_help_lists_the_available_subcommands(capsys):
    assert dispatcher.main(["--help"]) == 0
    text = capsys.readouterr().out
    for sub in SUBCOMMAND_OPTION:
        assert f"\n  {sub} " in text
    assert dispatcher.main([]) == 2 and capsys.readouterr().out == text  # no subcommand: the same help, exit 2
    assert dispatcher.main(["--version"]) == 0 and capsys.readouterr().out.startswith("powertrain ")


def test_unknown_and_missing_subcommands_leave_the_others_working(monkeypatch, capsys):
    monkeypatch.setitem(dispatcher.SUBCOMMANDS, "future", ("no_such_module_xyz", "a program not written yet"))
    assert not dispatcher.available("future")
    assert dispatcher.main(["--help"]) == 0
    assert "future" not in capsys.readouterr().out  # not offered
    assert dispatcher.main(["future", "--help"]) == 2
    err = capsys.readouterr().err
    assert "'future' is not part of this installation" in err and "no_such_module_xyz" in err and "run" in err
    assert dispatcher.main(["bogus"]) == 2 and "unknown subcommand 'bogus'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:  # argparse's --help of a working subcommand exits 0
        dispatcher.main(["excitations", "--help"])
    assert e.value.code == 0 and "usage: powertrain excitations" in capsys.readouterr().out


def test_a_subcommand_that_fails_to_import_is_reported(monkeypatch, capsys):
    real = dispatcher.import_module

    def broken(name):
        if name.endswith(".excitations"):
            raise ImportError("No module named 'dask'")
        return real(name)

    monkeypatch.setattr(dispatcher, "import_module", broken)
    assert dispatcher.main(["excitations", "--help"]) == 2
    assert "'excitations' cannot start: No module named 'dask'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        dispatcher.main(["validate", "--help"])
    assert e.value.code == 0


def test_installed_powertrain_command():
    exe = shutil.which("powertrain") or shutil.which("powertrain", path=os.path.dirname(sys.executable))
    if exe is None:
        pytest.skip("powertrain is not installed (pip install .)")
    r = subprocess.run([exe, "run", "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "usage: powertrain run" in r.stdout and "--mesh-law" in r.stdout
