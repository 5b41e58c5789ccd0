"""The study store: one xarray Dataset over dim ``run``, in netCDF-4 (``<out>/study.nc``, h5netcdf).

* coordinates over ``run``: every label of the specs (``speed_rpm``, ``variant``, ...) and ``key`` (the
  run's folder ``runs/<key>/``);
* ``status`` ("complete" | "failed": the solver stopped | "interrupted": Ctrl-C / SIGTERM | "error" |
  "pending"), ``error`` (the message), ``wall_s``;
* the scalar summary numbers of each run (studies.task.flat_summary: ``mesh.pair1.rms_N``, ...) and the
  features of the study's ``reduce`` (scalars over ``run``, arrays over ``run`` and their own dims;
  runs without them hold NaN);
* ``units`` on each variable (from the name's unit suffix, or the feature's own attribute), and the
  provenance as global attributes (package, Exudyn and Python versions, command line, load, time).

Each run's row is also kept in its folder as ``record.json`` (written by the worker, last), so a rerun
rebuilds the store from the finished runs without opening their results. Every file is written to a
temporary name and renamed into place: a reader or a crash sees the old store or the new one.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from exudyn_model.config.files import write_path_atomic
from exudyn_model.system.run_file import COMPRESSION, ENGINE, jsonable

STORE = "study.nc"
RUNS = "runs"
RECORD = "record.json"
# unit of a summary number from the end of its name (report.analysis.summary)
SUFFIX_UNITS = (("_per_s", "1/s"), ("_N", "N"), ("_rpm", "r/min"), ("_Hz", "Hz"), ("_percent", "%"),
                ("_deg", "deg"), ("_um", "um"), ("_s", "s"), ("_m", "m"), ("_Nm", "N m"))


def unit_of(name: str) -> str:
    """SI-style unit of a number from its name's suffix ("" for ratios, counts and shares)."""
    last = name.rsplit(".", 1)[-1]
    for suffix, unit in SUFFIX_UNITS:
        if last.endswith(suffix):
            return unit
    return "1" if last.startswith(("fraction", "speed_ratio", "gear_ratio", "correlation")) else ""


def _xr():
    import xarray as xr  # heavy import (pandas, ~0.6 s): only where a store is written or read

    return xr


def _as_variable(xr, name, value):
    """A feature of `reduce` as an xarray Variable-like: scalar, (dims, array[, attrs]) or DataArray."""
    if isinstance(value, xr.DataArray):
        return value
    if isinstance(value, tuple) and len(value) in (2, 3):
        return xr.DataArray(np.asarray(value[1]), dims=value[0], attrs=dict(value[2]) if len(value) == 3 else {})
    if np.ndim(value) == 0:
        return xr.DataArray(value)
    raise ValueError(f"reduce feature {name!r}: give a scalar, (dims, array[, attrs]) or an xarray.DataArray, "
                     f"got an array of shape {np.shape(value)} without dims")


def write_record(run_dir, record: dict) -> Path:
    """record.json of a finished run: its summary numbers and features (each feature as
    xarray.DataArray.to_dict: dims, data, coords, attrs), status, error, key, labels. JSON, not netCDF:
    a record is ~100 small numbers, and h5netcdf spends ~10 ms on each variable it creates."""
    xr = _xr()
    features = {}
    for k, v in record["features"].items():
        if k in record["summary"]:
            raise ValueError(f"reduce feature {k!r} has the name of a summary number; rename it")
        features[k] = _as_variable(xr, k, v).to_dict(data="list")
    text = json.dumps(dict(record, features=features), default=jsonable)
    return write_path_atomic(Path(run_dir) / RECORD, lambda p: Path(p).write_text(text))


def read_record(run_dir) -> dict | None:
    """The record of a finished run folder, or None (no record, or an unreadable one)."""
    path = Path(run_dir) / RECORD
    if not path.is_file():
        return None
    xr = _xr()
    try:
        rec = json.loads(path.read_text())
        rec["features"] = {k: xr.DataArray.from_dict(v) for k, v in rec["features"].items()}
    except (ValueError, KeyError, TypeError, OSError):  # a damaged record: the run is made again
        return None
    return rec


def build_dataset(labels: list[dict], records: list[dict], attrs: dict):
    """The store Dataset of rows (labels[i], records[i]) (module docstring)."""
    xr = _xr()
    n = len(records)
    names = sorted({k for lab in labels for k in lab})
    coords = {"key": ("run", np.array([r["key"] for r in records], dtype=object))}
    for k in names:
        vals = [lab.get(k) for lab in labels]
        if all(isinstance(v, str) for v in vals):
            coords[k] = ("run", np.array(vals, dtype=object))
        else:
            coords[k] = ("run", np.array([np.nan if v is None else v for v in vals]))
    data = {"status": ("run", np.array([r["status"] for r in records], dtype=object)),
            "error": ("run", np.array([r["error"] for r in records], dtype=object)),
            "wall_s": ("run", np.array([float(r["wall_s"]) for r in records]), {"units": "s"})}
    scalars = sorted({k for r in records for k in r["summary"]})
    for k in scalars:
        vals = [r["summary"].get(k) for r in records]
        if any(isinstance(v, str) for v in vals):
            data[k] = ("run", np.array(["" if v is None else str(v) for v in vals], dtype=object))
        else:
            data[k] = ("run", np.array([np.nan if v is None else float(v) for v in vals]), {"units": unit_of(k)})
    ds = xr.Dataset(data, coords={"run": np.arange(n), **coords})
    features = sorted({k for r in records for k in r["features"]})
    if features:
        rows = [xr.Dataset({k: _as_variable(xr, k, r["features"][k]) for k in features if k in r["features"]})
                for r in records]
        feat = xr.concat(rows, dim="run", join="outer", coords="minimal", data_vars="all", compat="override",
                         fill_value=np.nan)
        ds = ds.merge(feat.drop_vars([c for c in ("run",) if c in feat.coords]).assign_coords(run=ds.run))
        for k in features:
            ds[k].attrs.setdefault("units", unit_of(k))
    ds.attrs.update({k: v if isinstance(v, (str, int, float)) else json.dumps(v, default=jsonable)
                     for k, v in attrs.items()})
    return ds


def study_markdown(ds) -> str:
    """study.md: one line per run, its labels, status, wall time and mesh-force RMS values."""
    labels = [c for c in ds.coords if c not in ("run", "key") and ds[c].dims == ("run",)]
    rms = sorted(k for k in ds.data_vars if k.startswith("mesh.") and k.endswith(".rms_N"))
    head = labels + ["key", "status", "wall s"] + [k.split(".")[1] + " RMS kN" for k in rms]
    lines = [f"# {ds.attrs.get('title', 'study')}", "", f"{ds.sizes['run']} runs; {ds.attrs.get('command_line', '')}",
             "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i in range(ds.sizes["run"]):
        cells = [str(ds[c].values[i]) for c in labels] + [str(ds["key"].values[i]), str(ds["status"].values[i]),
                                                          f"{float(ds['wall_s'].values[i]):.1f}"]
        cells += [f"{float(ds[k].values[i]) / 1e3:.3f}" for k in rms]
        lines.append("| " + " | ".join(cells) + " |")
    errors = [(str(ds["key"].values[i]), str(ds["error"].values[i])) for i in range(ds.sizes["run"])
              if ds["error"].values[i]]
    if errors:
        lines += ["", "Errors:", ""] + [f"- {k or '(unresolved spec)'}: {e}" for k, e in errors]
    return "\n".join(lines) + "\n"


def write_store(out, ds) -> Path:
    """Write the store atomically to out/study.nc."""
    encoding = {k: dict(COMPRESSION) for k, v in ds.data_vars.items() if v.dtype != object}
    return write_path_atomic(Path(out) / STORE, lambda p: ds.to_netcdf(p, engine=ENGINE, encoding=encoding))


def open_store(out):
    """The store Dataset of study folder `out`, in memory (the file is closed)."""
    path = Path(out) / STORE
    if not path.is_file():
        raise FileNotFoundError(f"no study store {path} (run the study first)")
    xr = _xr()
    with xr.open_dataset(path, engine=ENGINE) as ds:
        return ds.load()
