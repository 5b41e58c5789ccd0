"""Bounds of the run settings the case scripts take on their command line (docs/configuration.md).

A train run's time step must resolve the fastest gear mesh (at least STEPS_PER_MESH_PERIOD
steps per mesh period: its 10th harmonic below the Nyquist frequency of the steps), the run
must cover MIN_MESH_PERIODS periods of the slowest mesh, and it holds at most MAX_STEPS steps
(about 10 minutes per variant at the rotor model's ~1,500 steps/s, and at most MAX_STEPS / 2
samples of every signal). The output step follows the step (``output_step``). The engine
alone: at most ENGINE_STEP_DEG crank angle per step, the same MAX_STEPS, and at least
ENGINE_SAMPLES_PER_CYCLE coarse samples per 720 deg cycle. Every other number option has a
range in OPTION_RANGES. Errors are ValueError naming the option and its allowed range, raised
before anything is built.
"""
from __future__ import annotations

import math
from pathlib import Path

from exudyn_model.config import parts as tp
from exudyn_model.config.params import TrainParams

MAX_STEPS = 1_000_000
STEPS_PER_MESH_PERIOD = 20  # the model's own minimum (system.simulate.check_step uses it too)
MIN_MESH_PERIODS = 10
OUTPUT_STEP = 2e-5          # s, sensor sampling of a train run at the default step 1e-5 s (every 2nd step)
ENGINE_STEP_DEG = 1.0       # largest crank angle per step of the engine alone [deg]
ENGINE_SAMPLES_PER_CYCLE = 16
CRANK_ELEMENT_SIZE_MIN = 0.016  # m: the finest mesh of the convergence study (95k nodes, docs/crankshaft.md)
# option -> (lowest, highest, unit, why)
OPTION_RANGES = {
    "--rel-tol": (1e-10, 1e-2, "", "Newton relative tolerance (docs/performance.md: 1e-5 default, 1e-4 coarse)"),
    "--mesh-error-scale": (0.0, 10.0, "", "factor on the accuracy grade's mesh error"),
    "--contact-smoothing": (1e-9, 1e-4, "m", "half-width of the rounded contact ramp (default 1e-6 m)"),
    "--backlash": (0.0, 5e-3, "m", "normal backlash (7GJ: 2.48e-4 m)"),
    "--f-max": (50.0, 20000.0, "Hz", "highest frequency of the modal comparison"),
    "--bearing-load": (1.0, 1e6, "N", "nominal radial bearing load"),
    "--eigenmodes": (1, 200, "", "eigenmodes of the crankshaft after its static modes (default 10)"),
    "--support-stiffness": (1e4, 1e12, "N/m", "radial stiffness of a shaft file's bearing seats (ball bearings "
                                              "~1e8 .. 1e9 N/m)"),
}


def check_option(flag: str, value, lo: float | None = None, hi: float | None = None, unit: str | None = None):
    """`value` if it is a finite number in [lo, hi] (default: OPTION_RANGES[flag]), else ValueError."""
    if lo is None:
        lo, hi, unit, _ = OPTION_RANGES[flag]
    u = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not lo <= value <= hi:
        raise ValueError(f"{flag} {value!r}{u} is outside the allowed range [{lo:g}, {hi:g}]{u}")
    return value


def mesh_periods(train: TrainParams) -> dict[str, float]:
    """Mesh period [s] of every gear pair at the engine speed: 2 pi / (z_pinion |omega_pinion|)."""
    speed = tp.engine_params(train).speed
    ratios = tp.shaft_speed_ratios(train)
    out = {}
    for spec in train.gear_pairs:
        p = train.gear(spec.pinion)
        out[spec.name] = 2 * math.pi / (int(p.values["n_teeth"]) * abs(speed * ratios[p.shaft]))
    return out


def check_train_run(train: TrainParams, t_end: float, step: float, step_is_option: bool = True) -> None:
    """--step and --t-end of a train run (module docstring); ValueError naming the option."""
    periods = mesh_periods(train)
    fast, slow = min(periods, key=periods.get), max(periods, key=periods.get)
    h_max = periods[fast] / STEPS_PER_MESH_PERIOD
    t_min = MIN_MESH_PERIODS * periods[slow]
    t_max = MAX_STEPS * h_max
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_min <= t_end <= t_max):
        raise ValueError(f"--t-end {t_end!r} s is outside the allowed range [{t_min:.3g}, {t_max:.3g}] s: at least "
                         f"{MIN_MESH_PERIODS} periods of the slowest mesh ({slow}, {periods[slow] * 1e3:.3g} ms) and "
                         f"at most {MAX_STEPS:,} steps of the largest step")
    step_name = "--step" if step_is_option else "the step"
    if not (isinstance(step, (int, float)) and math.isfinite(step) and t_end / MAX_STEPS <= step <= h_max):
        raise ValueError(f"{step_name} {step!r} s is outside the allowed range [{t_end / MAX_STEPS:.3g}, {h_max:.3g}] s: "
                         f"at least --t-end / {MAX_STEPS:,} steps (--t-end {t_end:g} s) and at most 1/"
                         f"{STEPS_PER_MESH_PERIOD} of the shortest mesh period ({fast}, {periods[fast] * 1e3:.3g} ms)")


def output_step(step: float) -> float:
    """Sensor sampling period [s] for time step `step`: the multiple of the step closest to
    OUTPUT_STEP, at least the step itself."""
    return step * max(1, round(OUTPUT_STEP / step))


def check_engine_run(engine_speed: float, cycles: int, step: float, sample: float) -> float:
    """--cycles, --step and --sample of the engine alone (module docstring); returns the
    cycle period 4 pi / speed [s]."""
    period = 4 * math.pi / engine_speed
    h_min, h_max = period / MAX_STEPS, period * ENGINE_STEP_DEG / 720.0
    if not (isinstance(step, (int, float)) and math.isfinite(step) and h_min <= step <= h_max):
        raise ValueError(f"--step {step!r} s is outside the allowed range [{h_min:.3g}, {h_max:.3g}] s: at most "
                         f"{ENGINE_STEP_DEG:g} deg crank angle per step at {engine_speed * 30 / math.pi:.0f} r/min "
                         f"and at most {MAX_STEPS:,} steps per 720 deg cycle")
    n_max = int(MAX_STEPS * step / period)
    if isinstance(cycles, bool) or not isinstance(cycles, int) or not 1 <= cycles <= n_max:
        raise ValueError(f"--cycles {cycles!r} is outside the allowed range [1, {n_max}]: at most "
                         f"{MAX_STEPS:,} steps of --step {step:g} s ({period * 1e3:.4g} ms per cycle)")
    check_option("--sample", sample, step, period / ENGINE_SAMPLES_PER_CYCLE, "s")
    return period


def check_crank_element_size(flag: str, size: float, train: TrainParams) -> float:
    """Crankshaft element size [m] in [CRANK_ELEMENT_SIZE_MIN, crankpin_diameter / 2] (the mesher's limit)."""
    hi = 0.5 * tp.crankshaft_geometry(train).crankpin_diameter
    return check_option(flag, size, CRANK_ELEMENT_SIZE_MIN, hi, "m")


def check_out_dir(flag: str, path) -> Path:
    """An output folder: `path` unless it names something that is not a folder."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{flag} '{p}' exists and is not a folder")
    return p
