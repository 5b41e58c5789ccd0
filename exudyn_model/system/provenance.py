"""Where a run came from: the resolved train TOML, its hash, the versions, the command line, the machine load.

``provenance(config, overrides)`` is stored with every run (``meta["provenance"]`` in metadata.json
and as global attributes of results.nc, system.run_file). ``resolved_toml`` is the train file with the
overrides set (config.params.apply_overrides), written back as TOML (tomli-w), so
``powertrain-run --config resolved.toml`` repeats the run; ``config_hash`` is the SHA-256 of that text.
"""
from __future__ import annotations

from datetime import datetime, timezone
import hashlib
from importlib import metadata, resources
import os
import platform
import socket
import sys
import tomllib
from typing import Any, Mapping

import exudyn
import numpy as np
import scipy
import tomli_w

from exudyn_model.config.params import DEFAULT_TRAIN, apply_overrides, read_text_file

PACKAGE = "powertrain-mbd"


def package_version() -> str:
    """The installed version of the project (pyproject [project] version); "unknown" outside an install."""
    try:
        return metadata.version(PACKAGE)
    except metadata.PackageNotFoundError:
        return "unknown"


def resolved_toml(config=None, overrides: Mapping[str, Any] | None = None) -> str:
    """The train TOML `config` (None: the embedded paper train) with `overrides` applied, as TOML text."""
    if config is None:
        text = resources.files("exudyn_model.data").joinpath(DEFAULT_TRAIN).read_text(encoding="utf-8")
    else:
        text = read_text_file(config)
    raw = tomllib.loads(text)
    if overrides:
        apply_overrides(raw, dict(overrides))
    return tomli_w.dumps(raw)


def versions() -> dict:
    """Versions of the project, Exudyn, Python, NumPy and SciPy."""
    return {"package": package_version(), "exudyn": exudyn.__version__, "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__}


def machine() -> dict:
    """Host, CPU count, the 1/5/15-min load average and the UTC time, when the run was made."""
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover (not on every platform)
        load = []
    return {"host": socket.gethostname(), "cpu_count": os.cpu_count(), "load_average": load,
            "created_utc": datetime.now(timezone.utc).isoformat(timespec="seconds")}


def provenance(config=None, overrides: Mapping[str, Any] | None = None, command_line=None) -> dict:
    """The provenance record of a run (module docstring); command_line: default sys.argv."""
    toml = resolved_toml(config, overrides)
    v = versions()
    return {"config": None if config is None else str(config), "overrides": dict(overrides or {}),
            "resolved_toml": toml, "config_hash": hashlib.sha256(toml.encode()).hexdigest(),
            "package_version": v["package"], "exudyn_version": v["exudyn"], "python_version": v["python"],
            "versions": v, "command_line": " ".join(command_line if command_line is not None else sys.argv),
            **machine()}


def basic_provenance() -> dict:
    """What is known of any run without its train file: versions, command line, machine."""
    v = versions()
    return {"package_version": v["package"], "exudyn_version": v["exudyn"], "python_version": v["python"],
            "versions": v, "command_line": " ".join(sys.argv), **machine()}
