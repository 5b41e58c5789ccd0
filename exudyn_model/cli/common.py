"""What every program reads the same way: the train file, its engine speed, --quiet and the progress display."""
from __future__ import annotations

import argparse
import sys

from exudyn_model.config.params import TrainParams
from exudyn_model.config.parts import load_checked
from exudyn_model.mbs.progress import Reporter


def add_train_arguments(ap: argparse.ArgumentParser) -> None:
    """--config and --speed-rpm."""
    ap.add_argument("--config", default=None, help="train TOML (default: the embedded paper train)")
    ap.add_argument("--speed-rpm", type=float, default=None,
                    help="engine speed [r/min] instead of the train file's [engine] speed_rpm (checked against its "
                         "plausible range)")


def load_train_arguments(a: argparse.Namespace) -> TrainParams:
    """The checked train of --config with the --speed-rpm override (ConfigError naming the key)."""
    return load_checked(a.config, {"engine.speed_rpm": a.speed_rpm} if a.speed_rpm is not None else None)


def fail(error: Exception) -> int:
    """Print the one-line error of a rejected input or a stopped step; the exit code 2."""
    print(f"error: {error}", file=sys.stderr)
    return 2


def interrupted(out) -> int:
    """A study stopped by Ctrl-C or SIGTERM (studies.runner): say what is kept and how to go on; exit code 130."""
    print(f"interrupted: the runs that finished are in {out}; run the same command again to complete the rest",
          file=sys.stderr)
    return 130


def warn_implausible(train: TrainParams) -> None:
    """One warning line per value that allow_implausible let through."""
    for note in train.implausible:
        print(f"warning: {note}", file=sys.stderr)


def add_progress_arguments(ap: argparse.ArgumentParser) -> None:
    """--quiet."""
    ap.add_argument("--quiet", action="store_true",
                    help="print errors and warnings only: no progress and no messages (without it: a bar per phase "
                         "on a terminal, one line per 10 %% of each run in a log)")


def reporter(a: argparse.Namespace) -> Reporter:
    """The progress display of a program (exudyn_model.mbs.progress): quiet with --quiet, else bars on a
    terminal and sparse lines when stdout is a file or a pipe."""
    return Reporter("quiet" if a.quiet else "auto")
