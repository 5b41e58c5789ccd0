"""The `powertrain` command: one program with a subcommand per case.

    powertrain run [options]          = powertrain-run = python cases/run_2000rpm.py
    powertrain SUBCOMMAND --help      the options of one subcommand

Each subcommand is a module ``exudyn_model.cli.<module>`` with a ``main(argv) -> int``; the table
``SUBCOMMANDS`` below is the one place that lists them (a new program adds one line). A subcommand
whose module is not installed, or fails to import (a missing optional dependency), is reported as
unavailable with the reason, and the others keep working: modules are imported only when their
subcommand runs, so ``powertrain --help`` imports none of them.
"""
from __future__ import annotations

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from importlib.util import find_spec
import sys

PACKAGE = "exudyn_model.cli"
PROG = "powertrain"

# subcommand: (module in exudyn_model.cli, one line for `powertrain --help`)
SUBCOMMANDS = {
    "run": ("run_2000rpm", "the steady case: baseline, rigid-support and average-engine runs, Fig. 13-17, summary"),
    "validate": ("validate_paper", "the paper's section 5.2 side by side with ours (validation.md)"),
    "engine": ("run_engine", "the multibody V8 engine alone: crankpin load, flange torque and its orders"),
    "modal": ("modal_report", "modal analysis of every shaft (or of the shafts of a --shaft FILE.toml)"),
    "excitations": ("excitations", "engine, gear-mesh and bearing excitation figures (paper Fig. 3, 5-8, 10)"),
    "sweep": ("speed_sweep", "steady runs over engine speed: waterfall, Campbell, resonance table"),
    "ablation": ("ablation", "each excitation switched off in turn: what each source contributes"),
    "report": ("report", "redraw the figures and the summary of a stored run"),
    "run-up": ("run_up", "a speed ramp as one transient, order tracking"),
}


def available(name: str) -> bool:
    """Whether the module of subcommand `name` is installed (looked up, not imported)."""
    try:
        return find_spec(f"{PACKAGE}.{SUBCOMMANDS[name][0]}") is not None
    except (ImportError, ValueError):
        return False


def package_version() -> str:
    try:
        return version("powertrain-mbd")
    except PackageNotFoundError:  # run from a checkout that is not installed
        return "unknown (not installed)"


def usage() -> str:
    width = max(len(n) for n in SUBCOMMANDS)
    rows = [f"  {n:<{width}}  {text}" for n, (_, text) in SUBCOMMANDS.items() if available(n)]
    return "\n".join([
        f"usage: {PROG} SUBCOMMAND [options]   ({PROG} SUBCOMMAND --help lists its options)", "",
        "Flexible multibody dynamics of geared power trains on Exudyn (powertrain-mbd).", "",
        "subcommands:", *rows, "",
        "options:",
        "  -h, --help     show this message and exit",
        "  --version      show the package version and exit",
    ])


def main(argv=None) -> int:
    """Run `powertrain SUBCOMMAND args...`: the subcommand's main(args); exit code 2 for an unknown or
    unavailable subcommand (the message names it and lists the available ones)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(usage())
        return 0 if argv else 2
    if argv[0] == "--version":
        print(f"{PROG} {package_version()}")
        return 0
    name, rest = argv[0], argv[1:]
    names = [n for n in SUBCOMMANDS if available(n)]
    if name not in SUBCOMMANDS:
        print(f"{PROG}: error: unknown subcommand {name[:60]!r} (available: {', '.join(names)})", file=sys.stderr)
        return 2
    module_name = f"{PACKAGE}.{SUBCOMMANDS[name][0]}"
    if not available(name):
        print(f"{PROG}: error: subcommand {name!r} is not part of this installation ({module_name} is missing; "
              f"available: {', '.join(names)})", file=sys.stderr)
        return 2
    try:
        module = import_module(module_name)
    except ImportError as e:  # e.g. an optional dependency of that one program
        print(f"{PROG}: error: subcommand {name!r} cannot start: {e}", file=sys.stderr)
        return 2
    prog = sys.argv[0]
    sys.argv[0] = f"{PROG} {name}"  # argparse's usage line names the subcommand (its prog is argv[0])
    try:
        return module.main(rest)
    finally:
        sys.argv[0] = prog


if __name__ == "__main__":  # python -m exudyn_model.cli.main SUBCOMMAND ... (from a checkout)
    raise SystemExit(main())
