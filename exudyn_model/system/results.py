"""Results of a power-train run: signals, metadata, save/load.

:class:`TrainResults` holds the sampled signals (SI units) of one run and
everything needed to reproduce it (config source, options, solver
settings, provenance: system.provenance). ``save(dir)`` writes ``results.nc`` (every signal with its
unit and the provenance, system.run_file; the format studies use too), ``signals.csv`` (the main
signals) only with ``csv=True``, and ``metadata.json`` last; ``load(dir)`` reads them back, and still
reads the folders of earlier versions (``results.npz`` + ``metadata.json``).
``report.analysis.summary`` gives the numbers of the paper's section 5.2
(docs/system_model.md says how each is computed).
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
import json
import os
from pathlib import Path
import signal
import threading

import numpy as np

from exudyn_model.bearings.base import support_force
from exudyn_model.config.files import write_atomic, write_path_atomic
from exudyn_model.system import run_file
from exudyn_model.system.provenance import basic_provenance, versions


@dataclass
class TrainResults:
    """t [s]; signals: name -> array over t (see `SIGNALS` in docs);
    meta: JSON-able dict; completed/stopped_at/message: how the run ended."""

    t: np.ndarray
    signals: dict
    meta: dict
    completed: bool = True
    stopped_at: float = 0.0
    message: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def status(self) -> str:
        """"complete", "interrupted" (SIGINT, SIGTERM, Ctrl-C) or "failed" (the solver stopped)."""
        if self.completed:
            return "complete"
        return "interrupted" if "interrupted" in self.message else "failed"

    # -------------------------------------------------------------- access
    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no signal '{name}' (available: {sorted(self.signals)})") from None

    def window(self, t_start: float | None = None) -> np.ndarray:
        """Boolean mask of the steady-state window t >= t_start (default: the
        last 60 % of the run, after the start-up transient)."""
        if t_start is None:
            t_start = self.t[0] + 0.4 * (self.t[-1] - self.t[0])
        return self.t >= t_start

    # -------------------------------------------------------------- files
    def save(self, out_dir, csv: bool = False) -> Path:
        """Write results.nc (and signals.csv if `csv`) and metadata.json into `out_dir`. Every file goes
        to a temporary name and is renamed into place, and metadata.json (which says whether the run
        completed, where it stopped and why) is removed first and written last: a folder without
        metadata.json holds no consistent result, whatever was interrupted. Files of an earlier
        format (results.npz) and a signals.csv not asked for are removed."""
        with signals_deferred():  # SIGINT / SIGTERM take effect after the folder is complete
            return self._save(Path(out_dir), csv)

    def _save(self, out: Path, csv: bool) -> Path:
        out.mkdir(parents=True, exist_ok=True)
        (out / "metadata.json").unlink(missing_ok=True)
        (out / "results.npz").unlink(missing_ok=True)
        if not csv:
            (out / "signals.csv").unlink(missing_ok=True)
        meta = dict(self.meta, status=self.status, completed=self.completed, stopped_at=self.stopped_at,
                    message=self.message)
        meta.setdefault("provenance", basic_provenance())
        ds = run_file.to_dataset(self.t, self.signals, meta, {k: signal_unit(k) for k in self.signals})
        write_path_atomic(out / "results.nc", lambda path: run_file.write(path, ds))
        if csv:
            self.write_csv(out / "signals.csv")
        text = json.dumps(meta, indent=2, default=run_file.jsonable)
        write_atomic(out / "metadata.json", lambda f: f.write(text.encode()))
        return out

    def write_csv(self, path) -> Path:
        """The main signals (mesh, speeds, bearings, engine, gears, coupling) as CSV, the SI unit of each
        column in its header name (``mesh:pair1:force_N``), written atomically."""
        main = [k for k in self.signals if k.startswith(("mesh:", "omega:", "bearing:", "engine:", "gear:",
                                                         "coupling:")) and self.signals[k].ndim == 1]
        data = np.column_stack([self.t] + [self.signals[k] for k in main])
        header = ",".join(["t_s"] + [f"{k}_{signal_unit(k)}" for k in main])
        return write_atomic(Path(path), lambda f: np.savetxt(f, data, delimiter=",", header=header, comments=""))

    @classmethod
    def load(cls, out_dir) -> "TrainResults":
        """The run saved in `out_dir` (results.nc, or results.npz of the earlier format, + metadata.json)."""
        out = Path(out_dir)
        meta = json.loads((out / "metadata.json").read_text())
        if (out / "results.nc").exists():
            t, signals, _ = run_file.read(out / "results.nc")
        else:  # the format before results.nc: every signal in results.npz (":" written as "__")
            with np.load(out / "results.npz") as z:
                t = z["t"]
                signals = {k.replace("__", ":"): z[k] for k in z.files if k != "t"}
        meta.pop("status", None)  # derived from completed and message
        return cls(t, signals, meta, meta.pop("completed", True), meta.pop("stopped_at", 0.0), meta.pop("message", ""))


_UNITS = {"force": "N", "force_coast": "N", "deflection": "m", "deflection_coast": "m", "torque": "Nm",
          "Fx": "N", "Fy": "N", "Fz": "N", "ux": "m", "uy": "m", "uz": "m", "torsional_te": "m"}


def signal_unit(name: str) -> str:
    """SI unit of a signal, from its last name part (omega:<gear> in rad/s)."""
    if name.startswith("omega:"):
        return "rad_per_s"
    return _UNITS.get(name.rsplit(":", 1)[-1], "SI")


@contextmanager
def signals_deferred():
    """SIGINT and SIGTERM received inside are delivered when it ends (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    old = {s: signal.signal(s, lambda signum, frame: caught.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        for s in caught[:1]:
            os.kill(os.getpid(), s)


def _resample(t_ref, data):
    """Sensor data [t, c...] onto t_ref (sensors share the write period; this
    guards against a sample more or less at the ends). Always a copy: Exudyn's
    stored sensor data may be a view into memory that dies with its system."""
    data = np.array(data, dtype=float, copy=True)
    if len(data) == len(t_ref) and np.allclose(data[:, 0], t_ref):
        return data[:, 1:]
    return np.column_stack([np.interp(t_ref, data[:, 0], data[:, j]) for j in range(1, data.shape[1])])


def collect_results(model, settings, wall: float, completed: bool, stopped_at: float, message: str):
    """Read the sensors of a solved TrainModel into a TrainResults."""

    mbs = model.mbs
    ref = np.array(mbs.GetSensorStoredData(model.sensors[f"mesh:{model.train.gear_pairs[0].name}:force"]), copy=True)
    t = ref[:, 0].copy()
    sig = {}
    for key, sn in model.sensors.items():
        if isinstance(sn, list):  # a group of sensors, one 2-D signal (system.animation: shaft:<name>:q, ...)
            sig[key] = np.hstack([_resample(t, mbs.GetSensorStoredData(s)) for s in sn])
            kind = key.split(":")
            if kind[0] == "shaft" and kind[2] == "q" and kind[1] in model.shafts:  # in the reduction's coordinates
                sig[key] = model.shafts[kind[1]].reduction_coordinates(sig[key])
            continue
        data = _resample(t, mbs.GetSensorStoredData(sn))
        kind = key.split(":")
        if kind[0] == "mesh" and kind[2] in ("force", "deflection", "force_coast", "deflection_coast"):
            sig[key] = data[:, 0]
        elif kind[0] == "gear" and kind[2] == "position":
            for j, c in enumerate("xyz"):
                sig[f"gear:{kind[1]}:u{c}"] = data[:, j]
        elif kind[0] == "gear" and kind[2] == "omega":
            sig[f"omega:{kind[1]}"] = data[:, 5]
    for name, brg in model.bearings.items():
        F = support_force(mbs, brg)
        F = _resample(t, F)
        for j, c in enumerate("xyz"):
            sig[f"bearing:{name}:F{c}"] = F[:, j]
    eng = model.engine.governor if model.engine is not None else None
    if eng is not None and eng.log_t:
        tt, TT = np.asarray(eng.log_t), np.asarray(eng.log_T)
        keep = np.r_[np.diff(tt) > 0, True]  # static/initial calls may repeat a time
        sig["engine:torque"] = np.interp(t, tt[keep], TT[keep])
        F = np.asarray(getattr(eng, "log_force", ()), float)
        if len(F) == len(tt):  # the coupling's load (engine.flexible_coupling.coupling_load), bearing sign convention
            for j, c in enumerate("xyz"):
                sig[f"coupling:F{c}"] = np.interp(t, tt[keep], F[keep, j])
    n_steps = int(round(stopped_at / settings.step))
    op = model.op
    meta = {
        "config": model.train.source,
        "title": model.train.title,
        "options": asdict(model.options),
        "solver": asdict(settings),
        "versions": versions(),
        "wall_time_s": wall,
        "steps": n_steps,
        "steps_per_s": n_steps / wall if wall > 0 else float("nan"),
        "gear_ratio": model.gear_ratio,
        "input_gear": model.input_gear,
        "output_gear": model.output_gear,
        "operating_point": {
            "engine_speed_rad_s": op.engine_speed, "engine_torque_Nm": op.engine_torque,
            "output_torque_Nm": op.output_torque, "vehicle_mass_kg": op.vehicle_mass,
            "vehicle_speed_m_s": op.vehicle_speed, "shaft_speeds_rad_s": op.shaft_speeds,
            "mean_mesh_force_N": {k: v.force for k, v in op.pairs.items()},
            "bearing_loads_N": op.bearing_loads,
        },
        "bearings": {name: {"shaft": model.train.bearing(name).shaft} for name in model.bearings},
        "pairs": {s.name: {"pinion": s.pinion, "gear": s.gear} for s in model.train.gear_pairs},
        "teeth": {g: model.gears[g].params.n_teeth for g in model.gears},
        "gear_shaft": {g.name: g.shaft for g in model.train.gears},
        "line_of_action": {k: [float(x) for x in v.n] for k, v in op.pairs.items()},
        # coast flank (contact law with backlash): its line of action, and the mesh law's contact parameters
        "line_of_action_coast": {k: [float(x) for x in m.n_coast] for k, m in model.meshes.items()
                                 if m.n_coast is not None},
        "mesh_backlash_m": {k: float(m.law.backlash) for k, m in model.meshes.items()},
        "gear_polar_inertia_kgm2": {g: float(model.gears[g].polar_inertia) for g in model.gears},
        "shaft_polar_inertia_kgm2": {s: float(b.polar_inertia) for s, b in model.shafts.items()},
        "mesh_damping_Ns_per_m": {k: float(v.law.damping) for k, v in model.meshes.items()},
        # the values outside the plausible ranges that the train file's allow_implausible let through
        "implausible_values": list(getattr(model.train, "implausible", ())),
    }
    meta["sane_until_s"] = sane_until(t, sig, {f"omega:{g.name}": op.shaft_speeds[g.shaft] for g in model.train.gears})
    return TrainResults(t, sig, meta, completed, stopped_at, message)


SANE_SPEED_DEVIATION = 0.5  # a gear more than 50 % off its steady speed: the run has run away


def sane_until(t, signals: dict, speeds: dict) -> float:
    """The last time [s] up to which every sample is physically sane: every signal finite and
    every gear speed `speeds` {signal: steady omega [rad/s]} within SANE_SPEED_DEVIATION of it.
    A diverged run's last samples are runaway values; this says where they begin."""
    ok = np.ones(len(t), bool)
    for v in signals.values():
        f = np.isfinite(v)
        ok &= f if f.ndim == 1 else f.all(axis=tuple(range(1, f.ndim)))  # 2-D signals (system.animation)
    for key, w0 in speeds.items():
        if key in signals:
            ok &= np.abs(signals[key] - w0) <= SANE_SPEED_DEVIATION * abs(w0)
    bad = np.flatnonzero(~ok)
    if len(bad) == 0:
        return float(t[-1]) if len(t) else 0.0
    return float(t[bad[0] - 1]) if bad[0] > 0 else float("nan")
