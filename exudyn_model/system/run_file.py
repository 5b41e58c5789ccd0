"""The results file of one run: an xarray Dataset in netCDF-4 (HDF5, h5netcdf engine), zlib-compressed.

One format for a single run (``<run dir>/results.nc``, written by system.results.TrainResults.save)
and for every run of a study (exudyn_model.studies: ``<study>/runs/<key>/results.nc``):

* coordinate ``t`` [s]; one variable per signal, named as the signal (``mesh:pair1:force``), over ``t``
  (a 2-D signal gets a second dim ``<name>:component``); each variable carries ``units`` (SI, from
  the signal name: system.results.signal_unit) and ``long_name``;
* global attributes: ``status``, ``completed``, ``stopped_at_s``, ``message``, ``title``, ``config``,
  ``config_hash`` (SHA-256 of the resolved TOML), ``resolved_toml``, ``package_version``,
  ``exudyn_version``, ``python_version``, ``command_line``, ``load_average``, ``created_utc`` (the
  provenance, system.provenance), and ``meta_json``: the complete run metadata as JSON (the same
  dict as metadata.json), from which ``read`` restores ``TrainResults.meta``.

Why netCDF-4/h5netcdf and not netCDF-3 (scipy) or Zarr: docs/studies.md, "The result format"
(measured on a 0.5 s run: 7.6 MB against 11.2 MB of netCDF-3 and 44 MB of the earlier npz + CSV, for
~0.6 s CPU per write; one file per run instead of a folder of chunk files per variable). Values are
stored as float64: they reload bit-identical.
"""
from __future__ import annotations

import json

import numpy as np

ENGINE = "h5netcdf"
# zlib level 1: as small as levels 4 and 9, and faster (docs/studies.md)
COMPRESSION = {"zlib": True, "complevel": 1, "shuffle": True}
# provenance keys copied from meta["provenance"] into the global attributes (ncdump shows them)
PROVENANCE_ATTRS = ("config_hash", "resolved_toml", "package_version", "exudyn_version", "python_version",
                    "command_line", "load_average", "created_utc", "host")


def to_dataset(t, signals: dict, meta: dict, units: dict):
    """xarray Dataset of a run (module docstring); units: signal -> SI unit string."""
    import xarray as xr  # heavy import (pandas, ~0.6 s): only where a results file is written or read

    data = {}
    for name, v in signals.items():
        v = np.asarray(v)
        dims = ("t",) if v.ndim == 1 else ("t", f"{name}:component")
        data[name] = xr.Variable(dims, v, attrs={"units": units.get(name, ""), "long_name": name})
    ds = xr.Dataset(data, coords={"t": xr.Variable("t", np.asarray(t, float), attrs={"units": "s",
                                                                                 "long_name": "time"})})
    prov = meta.get("provenance") or {}
    attrs = {"status": meta.get("status", ""), "completed": int(bool(meta.get("completed", True))),
             "stopped_at_s": float(meta.get("stopped_at", 0.0)), "message": str(meta.get("message", "")),
             "title": str(meta.get("title", "")), "config": str(meta.get("config", ""))}
    attrs.update({k: _attr(prov[k]) for k in PROVENANCE_ATTRS if k in prov})
    attrs["meta_json"] = json.dumps(meta, default=jsonable)
    ds.attrs.update(attrs)
    return ds


def write(path, ds) -> None:
    """Write `ds` to the (temporary) file `path`, every variable compressed (COMPRESSION)."""
    encoding = {name: dict(COMPRESSION) for name in ds.data_vars}
    ds.to_netcdf(path, engine=ENGINE, encoding=encoding)


def read(path) -> tuple[np.ndarray, dict, dict]:
    """(t, signals, meta) of a results.nc (the arrays in memory; the file is closed)."""
    import xarray as xr  # heavy import (pandas, ~0.6 s): only where a results file is written or read

    with xr.open_dataset(path, engine=ENGINE) as ds:
        t = np.asarray(ds["t"].values)
        signals = {name: np.asarray(ds[name].values) for name in ds.data_vars}
        meta = json.loads(ds.attrs["meta_json"])
    return t, signals, meta


def _attr(v):
    """A netCDF attribute value: numbers and strings as they are, the rest as JSON text."""
    if isinstance(v, (str, int, float)) and not isinstance(v, bool):
        return v
    return json.dumps(v, default=jsonable)


def jsonable(o):
    """json.dumps default: arrays as lists, numpy scalars as Python numbers, the rest as str."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)
