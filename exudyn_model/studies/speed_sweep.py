"""The speed sweep as a study (issue 14 item 3): the runs, the Campbell data, the analysis.

``run_sweep`` computes the Campbell data of the train at every speed (exudyn_model.system.campbell)
and runs the train at every speed through the study runner (exudyn_model.studies.runner, one
RunSpec per speed with ``engine.speed_rpm`` overridden, labelled ``speed_rpm``), both on the same
executor; then ``collect_spectra`` reads the amplitude spectra of every mesh and support force from
the saved runs and ``analyse`` finds the crossings and resonances (exudyn_model.report.campbell),
draws the Campbell diagram, the order maps and the waterfalls (exudyn_model.report.waterfall) and
writes the table and ``sweep.nc``. docs/speed_sweep.md.
"""
from __future__ import annotations

from dataclasses import asdict
import json
from pathlib import Path
import time

import numpy as np

from exudyn_model.config.files import write_text_atomic
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.report.analysis import contact_shares
from exudyn_model.report.campbell import (find_crossings, modes_table_md, plot_campbell, resonance_rows,
                                          resonance_table_md, resonances)
from exudyn_model.report.waterfall import order_amplitudes, plot_order_map, plot_waterfall, run_spectra
from exudyn_model.studies.executors import make_executor
from exudyn_model.studies.runner import run_study
from exudyn_model.studies.spec import RunSpec
from exudyn_model.system.campbell import SPEED_KEY, Campbell, campbell
from exudyn_model.system.options import ModelOptions

DEFAULT_FROM, DEFAULT_TO, DEFAULT_STEP = 800.0, 2400.0, 50.0
DEFAULT_T_END = 0.2   # s per speed: 0.12 s steady window, 8.3 Hz bins
DEFAULT_F_MAX = 2500.0  # Hz: above the highest mesh frequency at 2400 r/min (pair 2: 1878 Hz)
SUPPORT = "support"  # the envelope of the bearings' spectra


def sweep_speeds(start: float, stop: float, step: float) -> np.ndarray:
    """start, start + step, ... <= stop [r/min] (ValueError naming the option otherwise)."""
    for flag, v in (("--from", start), ("--to", stop), ("--step", step)):
        if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
            raise ValueError(f"{flag} {v!r} r/min must be a finite number > 0")
    if not stop > start:
        raise ValueError(f"--to {stop!r} r/min must be above --from {start!r} r/min")
    if step > stop - start:
        raise ValueError(f"--step {step!r} r/min must be at most --to - --from = {stop - start:g} r/min")
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(n)


def sweep_specs(config, speeds, options: ModelOptions, settings: SolverSettings, overrides=None) -> list:
    """One RunSpec per speed: the train at engine.speed_rpm = n, the sweep's options and solver."""
    return [RunSpec(config=config, overrides={**(overrides or {}), SPEED_KEY: float(n)}, options=asdict(options),
                    solver=asdict(settings), labels={"speed_rpm": float(n)}) for n in speeds]


def sweep_reduce(results) -> dict:
    """Per-run numbers for the study store: each pair's dynamic RMS mesh force [N] and share of the
    time with both flanks free (contact law; report.analysis.contact_shares) and each bearing's peak
    radial support force [N], over the steady window."""
    m = results.window()
    out = {}
    for name in results.meta.get("pairs", {}):
        F = results[f"mesh:{name}:force"][m]
        out[f"{name}_rms_dynamic_N"] = float(np.std(F))
        coast = results.signals.get(f"mesh:{name}:force_coast")
        if coast is not None:  # contact law: the share of the time both flanks are free
            out[f"{name}_fraction_separated"] = contact_shares(results.t[m], F, coast[m])["fraction_separated"]
    for name in results.meta.get("bearings", {}):
        out[f"{name}_peak_radial_N"] = float(np.max(np.hypot(results[f"bearing:{name}:Fx"][m],
                                                             results[f"bearing:{name}:Fy"][m])))
    return out


def collect_spectra(study, speeds, f_max: float, say=print) -> tuple[np.ndarray, np.ndarray, dict]:
    """(speeds with a finished run, f [Hz], {signal: (n_s, n_f)}) from the runs of `study`; a run
    that failed or did not complete is left out (and said)."""
    ds = study.dataset
    by_speed = {float(ds["speed_rpm"].values[i]): i for i in range(ds.sizes["run"])}
    got, f, rows = [], None, {}
    for n in speeds:
        i = by_speed.get(float(n))
        try:
            r = study.load(i) if i is not None else None
        except Exception as e:  # a failed run has no results folder
            say(f"  {n:g} r/min: no results ({e})")
            r = None
        if r is None or not r.completed:
            say(f"  {n:g} r/min: left out ({'not run' if r is None else r.message})")
            continue
        spec = run_spectra(r, f_max)
        if f is not None and (len(spec["frequency_Hz"]) != len(f) or not np.allclose(spec["frequency_Hz"], f)):
            raise RuntimeError(f"the run at {n:g} r/min has another frequency grid (step or t_end differ)")
        f = spec.pop("frequency_Hz")
        for k, v in spec.items():
            rows.setdefault(k, []).append(v)
        got.append(float(n))
    if len(got) < 3:
        raise RuntimeError(f"only {len(got)} speeds finished; a sweep needs at least 3")
    spectra = {k: np.array(v) for k, v in rows.items()}
    bearings = [k for k in spectra if k.startswith("bearing:")]
    if bearings:
        spectra[SUPPORT] = np.max([spectra[k] for k in bearings], axis=0)
    return np.array(got), f, spectra


def _slug(name: str) -> str:
    return name.replace(":force", "").replace(":", "_")


def analyse(speeds, f, spectra: dict, camp: Campbell, out: Path, f_max: float) -> dict:
    """Crossings, resonances and figures of a finished sweep; returns what was written."""
    if not np.array_equal(camp.speeds_rpm, speeds):  # the Campbell data at the speeds that ran
        rows = [int(np.flatnonzero(camp.speeds_rpm == n)[0]) for n in speeds]
        camp = Campbell(camp.speeds_rpm[rows], camp.frequencies[rows], camp.damping_ratio[rows],
                        camp.labels[rows], camp.mac[rows], camp.orders)
    labels = [camp.track_label(j) for j in range(camp.frequencies.shape[1])]
    crossings = find_crossings(speeds, camp.frequencies, camp.orders, labels=labels, f_max=f_max)
    amps = {k: order_amplitudes(speeds, f, A, camp.orders) for k, A in spectra.items() if k != SUPPORT}
    found = resonances(crossings, speeds, amps)
    files = [plot_campbell(speeds, camp.frequencies, labels, camp.orders, out / "campbell.png", f_max=f_max,
                           marks=found)]
    for name in [k for k in spectra if k.startswith("mesh:")] + [SUPPORT]:
        what = "support forces (largest over the bearings)" if name == SUPPORT else f"{name} spectrum"
        files.append(plot_order_map(speeds, f, spectra[name], camp.orders, out / f"order_map_{_slug(name)}.png",
                                    f"order map: {what}", f_max=f_max))
        files.append(plot_waterfall(speeds, f, spectra[name], camp.orders, out / f"waterfall_{_slug(name)}.png",
                                    f"waterfall: {what}", f_max=f_max))
    write_text_atomic(out / "campbell.md", "# Modes of the running train over the sweep\n\n"
                      + modes_table_md(speeds, camp.frequencies, labels, camp.mac))
    write_text_atomic(out / "resonances.json", json.dumps(resonance_rows(found), indent=2))
    write_text_atomic(out / "resonances.md", "# Resonances of the speed sweep\n\n" + resonance_table_md(found))
    files += [out / "campbell.md", out / "resonances.json", out / "resonances.md"]
    files.append(write_store(out / "sweep.nc", speeds, f, spectra, amps, camp))
    return {"files": files, "resonances": found, "crossings": crossings}


def write_store(path: Path, speeds, f, spectra: dict, amps: dict, camp: Campbell) -> Path:
    """sweep.nc: spectra (signal, speed, frequency) [N], order amplitudes (signal, speed, order) [N]
    and the Campbell data (speed, mode); written to a temporary name and renamed."""
    import xarray as xr  # heavy optional import: only when a sweep is written

    signals = [k for k in spectra if k != SUPPORT]
    names = list(camp.orders)
    ds = xr.Dataset(
        {"spectrum": (("signal", "speed_rpm", "frequency_Hz"), np.array([spectra[k] for k in signals]),
                      {"units": "N", "long_name": "amplitude spectrum over the steady window (Hann)"}),
         "order_amplitude": (("signal", "speed_rpm", "order"), np.array([[amps[k][o] for o in names]
                                                                          for k in signals]).transpose(0, 2, 1),
                             {"units": "N"}),
         "mode_frequency": (("speed_rpm", "mode"), camp.frequencies, {"units": "Hz"}),
         "mode_damping_ratio": (("speed_rpm", "mode"), camp.damping_ratio, {"units": "1"}),
         "mode_label": (("speed_rpm", "mode"), camp.labels.astype(str)),
         "mode_mac": (("speed_rpm", "mode"), camp.mac, {"units": "1"})},
        coords={"signal": signals, "speed_rpm": ("speed_rpm", np.asarray(speeds, float), {"units": "r/min"}),
                "frequency_Hz": ("frequency_Hz", np.asarray(f, float), {"units": "Hz"}),
                "order": names, "order_per_rev": ("order", [camp.orders[o] for o in names], {"units": "1/rev"})},
        attrs={"title": "powertrain-mbd speed sweep", "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
    tmp = path.with_name(path.name + ".tmp")
    ds.to_netcdf(tmp, engine="h5netcdf")
    tmp.replace(path)
    return path



def run_sweep(config, speeds, options: ModelOptions, settings: SolverSettings, out, *, workers=None, scheduler=None,
              f_max: float = DEFAULT_F_MAX, say=print, progress: bool = True) -> dict:
    """The whole sweep into folder `out` (module docstring); returns analyse's dict plus "speeds"
    (the speeds whose run finished) and "study"."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with make_executor(workers=workers, scheduler=scheduler) as ex:
        say(f"Campbell: the linearized running train at {len(speeds)} speeds ...")
        camp = campbell(config, speeds, options, f_max=f_max, say=say, map_=ex.map)
        say(f"runs: {len(speeds)} speeds x {settings.t_end:g} s ...")
        study = run_study(sweep_specs(config, speeds, options, settings), out, executor=ex, reduce=sweep_reduce,
                          say=say, progress=progress, attrs={"study": "speed_sweep"})
    ran, f, spectra = collect_spectra(study, speeds, f_max, say=say)
    return analyse(ran, f, spectra, camp, out, f_max) | {"speeds": ran, "study": study}
