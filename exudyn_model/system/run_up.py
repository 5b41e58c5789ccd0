"""Run-up: the train driven through a speed ramp as one transient (docs/run_up.md).

The train is built at the ramp's start speed (shaft spins, bearing coefficients, static
preload under the mean torque T0 and the road load that balances it), then the engine
governor (engine.drive.EngineAndGovernor) follows the reference w(t) of a
config.speed_ramp.SpeedRamp: PI on w - w(t) plus the feed-forward torque J_eq dw/dt, so
the mean torque above T0 is what accelerates the engine and train inertias while the road
load stays at its start value (constant rolling-resistance torque). The engine torque
series follows the actual crank angle (orders track the speed by construction), its
reciprocating-inertia part is scaled by (w / w_0)^2 (paper Eq. 1: F_inertia = -m_rec w^2
s''(theta)); the gas part keeps the train file's indicator diagram at every speed
(full load). TVMS, mesh error and bearing ripple follow the actual shaft angles.

Rotor shafts (shafts.rotor) carry the gyroscopic and rotating-damping terms at a fixed
spin Omega_0; ``follow_spin=True`` (shafts.rotor_spin) re-sets them to the measured spin
whenever it has drifted by more than ``spin_tolerance``. Which to use is a measured
choice, docs/run_up.md.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from exudyn_model.config import parts as tp
from exudyn_model.config.params import TrainParams
from exudyn_model.config.run_limits import STEPS_PER_MESH_PERIOD, output_step
from exudyn_model.config.speed_ramp import RPM, SpeedRamp
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.physics.engine_orders import torque_fourier
from exudyn_model.physics.indicator import default_indicator
from exudyn_model.shafts.rotor_spin import follow_rotor_spin
from exudyn_model.system.build import build_train
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.results import sane_until
from exudyn_model.system.simulate import run

SETTLE_S = 0.05  # default time at the end speed after the ramp [s]


def check_ramp_step(train: TrainParams, ramp: SpeedRamp, step: float) -> None:
    """Refuse a step too coarse for the highest mesh frequency reached on the ramp (the
    steady check, system.simulate.check_step, sees the start speed only)."""
    ratios = tp.shaft_speed_ratios(train)
    w_max = max(ramp.start, ramp.end)
    for spec in train.gear_pairs:
        z = tp.gear_params(train, spec.pinion).n_teeth
        f_mesh = z * abs(ratios[train.gear(spec.pinion).shaft]) * w_max / (2 * np.pi)
        if step * f_mesh * STEPS_PER_MESH_PERIOD > 1.0:
            raise ValueError(f"step {step:g} s resolves the mesh frequency of {spec.name} at {w_max / RPM:.0f} r/min "
                             f"({f_mesh:.1f} Hz) with only {1.0 / (f_mesh * step):.1f} steps per period; use step <= "
                             f"{1.0 / (STEPS_PER_MESH_PERIOD * f_mesh):.3g} s")


def build_run_up(train: TrainParams, ramp: SpeedRamp, options: ModelOptions = ModelOptions(), *,
                 follow_spin: bool = False, spin_tolerance: float = 0.01, progress=None):
    """The TrainModel of `train` (whose engine speed must be the ramp's start speed) with the
    governor on the ramp (module docstring). Only the analytic engine drive: the two-stage
    series is a steady-speed engine run, the coupled engine has its own governor."""
    w0 = tp.engine_params(train).speed
    if abs(w0 - ramp.start) > 1e-9 * ramp.start:
        raise ValueError(f"the train's engine speed ({w0 / RPM:.6g} r/min) must be the ramp's start speed "
                         f"({ramp.start / RPM:.6g} r/min): load it with engine.speed_rpm = the start speed")
    if options.engine_model != "analytic":
        raise ValueError(f"a run-up needs engine_model 'analytic', got {options.engine_model!r} (the two-stage "
                         "series is a steady-speed engine run; the coupled engine has its own governor)")
    if follow_spin and options.shafts != "rotor":
        raise ValueError(f"follow_spin is for shafts 'rotor' only, got shafts {options.shafts!r}")
    # the gears stay rigid bodies, whose gyroscopic term follows the instantaneous spin: folded into a rotor
    # shaft's constant matrices it would stay at the start speed's (ModelOptions.fold_gears; docs/run_up.md)
    model = build_train(train, replace(options, fold_gears=False), progress=progress)
    gov = model.engine.governor
    gov.ramp = ramp
    if options.engine == "dynamic":
        gov.inertia_series = torque_fourier(tp.engine_params(train), default_indicator(), options.n_engine_orders,
                                            component="inertia")
    if follow_spin:
        follow_rotor_spin(model.mbs, model.shafts.values(), options.shaft_damping, spin_tolerance)
    return model


def run_up(train: TrainParams, ramp: SpeedRamp, options: ModelOptions = ModelOptions(),
           settings: SolverSettings | None = None, *, follow_spin: bool = False, spin_tolerance: float = 0.01,
           progress: bool = True, say=None):
    """Build and run the ramp; returns TrainResults with ``meta["run_up"]`` (the ramp in r/min and s)
    and ``sane_until_s`` against the ramp's reference speeds. settings: default h = 1e-5 s,
    t_end = the ramp's end + SETTLE_S."""
    if settings is None:
        settings = default_settings(ramp)
    check_ramp_step(train, ramp, settings.step)
    model = build_run_up(train, ramp, options, follow_spin=follow_spin, spin_tolerance=spin_tolerance,
                         progress=say)
    res = run(model, settings, progress=progress)
    res.meta["run_up"] = dict(ramp.meta(), follow_spin=follow_spin,
                              spin_tolerance=spin_tolerance if follow_spin else None)
    # the steady check compares each gear with its start speed; along the ramp, with the reference
    scale = np.array([ramp.start / ramp.speed(float(x)) for x in res.t])
    speeds = {f"omega:{g.name}": model.op.shaft_speeds[g.shaft] for g in train.gears}
    sig = {k: (v * scale if k in speeds else v) for k, v in res.signals.items()}
    res.meta["sane_until_s"] = sane_until(res.t, sig, speeds)
    return res


def default_settings(ramp: SpeedRamp, step: float = 1e-5, settle_s: float = SETTLE_S, **kw) -> SolverSettings:
    """SolverSettings for the ramp: t_end = ramp end + settle_s, signals every config.run_limits.output_step(step)."""
    return replace(SolverSettings(), t_end=ramp.end_s + settle_s, step=step, output_step=output_step(step), **kw)
