"""Coupling of the multibody engine to the transmission: options and the two-stage path.

Two ways (``train.ModelOptions(engine_model="multibody", coupling=...)``):

* ``"two-stage"`` (the paper's way, section 2.3 and 5.2: "engine fluctuant
  excitation is equivalently taken to the input gear"): the multibody engine
  (exudyn_model.engine.system, rigid or FFRF crankshaft) runs alone at 2000 r/min;
  the flange torque over its last full 720 deg cycle is fitted by a Fourier
  series in half engine orders of the crank angle,
  T(alpha) = T0 + sum_k a_k cos(k alpha/2) + b_k sin(k alpha/2) (paper Eq. 1; the
  form of physics.engine_orders.torque_fourier), and this series replaces the
  analytic one on the train's existing per-step torque path (train_loads.EngineAndGovernor).
* ``"coupled"``: the engine in the train's own system, its flange joined to the
  input shaft by a flexible coupling (exudyn_model.engine.coupled).

In both (and with the analytic engine) the engine's rotating inertia sits in front
of the same flexible coupling: the two-stage series acts on a rigid engine body of
that inertia (exudyn_model.engine.inertia). This is how the paper's "engine
fluctuant excitation is equivalently taken to the input gear" is read here: the
torque of the engine-alone run (at constant speed: the torque on the crank's
inertia) is carried over to the transmission input, and so is the inertia it acts
on, instead of applying it to the light transmission alone.

Mean torque balance (two-stage): the road load is set from the analytic
indicated mean torque (operating_point, lossless balance at 2000 r/min); the
fitted T0 of the multibody run is smaller by what the engine's bearing and modal
damping dissipate (rigid crankshaft, prescribed speed: 0.01 %). The train's PI
governor (integral action) supplies that difference, so the mean speed stays
2000 r/min; its mean torque is part of ``engine:torque``.

No Exudyn import at module level.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import exudyn as exu
import numpy as np

from exudyn_model.engine.crankshaft import CrankshaftReductionSettings, reduce_crankshaft
from exudyn_model.engine.system import EngineMbsOptions, build_engine, engine_from_train, simulate_engine
from exudyn_model.config.params import load_train
from exudyn_model.config.parts import flywheel_params
from exudyn_model.mbs.progress import Reporter, callback_phase
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.physics.engine_orders import fourier_eval
from fem.cache import cache_key, cached
from fem.cache_lock import locked

ENGINE_MODELS = ("analytic", "multibody")
COUPLINGS = ("two-stage", "coupled")
CRANKSHAFTS = ("rigid", "ffrf")
TWO_STAGE_DRIVES = ("prescribed", "flywheel")


def check_options(engine_model: str, coupling: str, crankshaft: str, engine: str) -> None:
    """ValueError for an unknown engine_model / coupling / crankshaft or the
    impossible combination coupled + average engine torque."""
    if engine_model not in ENGINE_MODELS:
        raise ValueError(f"engine_model must be one of {ENGINE_MODELS}, got {engine_model!r}")
    if coupling not in COUPLINGS:
        raise ValueError(f"coupling must be one of {COUPLINGS}, got {coupling!r}")
    if crankshaft not in CRANKSHAFTS:
        raise ValueError(f"crankshaft must be one of {CRANKSHAFTS}, got {crankshaft!r}")
    if engine_model == "multibody" and coupling == "coupled" and engine == "average":
        raise ValueError("engine='average' (mean torque only) cannot be combined with the coupled multibody engine "
                         "(its torque comes from the gas forces); use coupling='two-stage'")


# the version of the two-stage series in the cache (engine_series entries): bump it when the multibody
# engine, its run or the series fit changes, so that cached series are computed again
SERIES_VERSION = 1


@dataclass(frozen=True)
class TwoStageSettings:
    """The engine-alone run of the two-stage path.

    drive: "prescribed" (constant 2000 r/min: the torque the engine delivers into
    an infinitely heavy load, as the paper's Fig. 6 and the analytic series) or
    "flywheel" (engine_mbs flywheel + governor); step [s] > 0: time step;
    settle [s] >= 0 or None: time simulated before the evaluated 720 deg cycle
    (None: 0.01 s for the rigid crankshaft (start ringing of the constraint
    multipliers lasts about 0.5 ms, docs/engine_mbs.md), 0.12 s = 2 cycles for the
    FFRF one (its torsional transient decays by 90 % in 0.12 s))."""

    drive: str = "prescribed"
    step: float = 1e-5
    settle: float | None = None

    def __post_init__(self) -> None:
        if self.drive not in TWO_STAGE_DRIVES:
            raise ValueError(f"two-stage drive must be one of {TWO_STAGE_DRIVES}, got {self.drive!r}")
        if not (isinstance(self.step, (int, float)) and 0 < self.step <= 1e-3):
            raise ValueError(f"two-stage step must be in (0, 1e-3] s, got {self.step!r}")
        if self.settle is not None and not (isinstance(self.settle, (int, float)) and 0 <= self.settle < 10):
            raise ValueError(f"two-stage settle must be in [0, 10) s or None, got {self.settle!r}")

    def settle_time(self, crankshaft: str) -> float:
        if self.settle is not None:
            return float(self.settle)
        return 0.01 if crankshaft == "rigid" else 0.12


@dataclass(frozen=True)
class EngineTorqueSeries:
    """Fourier series of an engine's flange torque in the crank angle (half orders).

    t0 [N m]; a, b (n,) [N m]: coefficients of cos / sin(k alpha / 2), k = 1..n;
    rel_rms_error: RMS of (fit - samples) / RMS of the samples' fluctuation over the
    fitted cycle; crankshaft, drive: the engine run; cycle: (t_start, t_end) [s]."""

    t0: float
    a: tuple
    b: tuple
    rel_rms_error: float = 0.0
    crankshaft: str = "rigid"
    drive: str = "prescribed"
    cycle: tuple = (0.0, 0.0)

    def as_tuple(self):
        """(t0, a, b) in the form train_loads.engine_series returns."""
        return float(self.t0), np.asarray(self.a, float), np.asarray(self.b, float)

    def __call__(self, alpha):

        return fourier_eval(self.t0, self.a, self.b, alpha)


def fourier_in_angle(alpha, torque, n_orders: int):
    """Least-squares Fourier series of `torque` sampled at crank angles `alpha`
    [rad] (any spacing, one or more full 4 pi cycles) in half orders 1..n_orders:
    returns (t0, a (n,), b (n,), fitted values). For samples uniform in alpha over
    whole cycles this is the truncated DFT (the basis is orthogonal on the samples)."""
    al = np.asarray(alpha, float)
    T = np.asarray(torque, float)
    if al.shape != T.shape or al.ndim != 1:
        raise ValueError("alpha and torque must be 1-D arrays of equal length")
    if not (isinstance(n_orders, int) and n_orders >= 1):
        raise ValueError(f"n_orders must be an integer >= 1, got {n_orders!r}")
    if al.size < 2 * n_orders + 1:
        raise ValueError(f"{al.size} samples cannot determine {2 * n_orders + 1} Fourier coefficients")
    ph = np.multiply.outer(al, 0.5 * np.arange(1, n_orders + 1))
    A = np.column_stack([np.ones_like(al), np.cos(ph), np.sin(ph)])
    c, *_ = np.linalg.lstsq(A, T, rcond=None)
    return float(c[0]), c[1:n_orders + 1], c[n_orders + 1:], A @ c


def last_cycle(alpha) -> np.ndarray:
    """Boolean mask of the samples of the last full 720 deg cycle of an increasing
    crank angle (alpha > alpha_end - 4 pi)."""
    al = np.asarray(alpha, float)
    if al.size < 2 or al[-1] - al[0] < 4 * math.pi:
        raise ValueError("the run does not contain a full 720 deg cycle")
    return al > al[-1] - 4 * math.pi + 1e-12


def run_engine_alone(train=None, crankshaft: str = "rigid", settings: TwoStageSettings = TwoStageSettings(),
                     gravity: bool = False, reduced=None, progress=None):
    """The multibody engine of `train` alone for settle + one 720 deg cycle at its
    speed; returns engine_results.EngineResults (every step stored)."""
    train = load_train() if train is None else train
    engine, geometry, indicator = engine_from_train(train)
    if crankshaft == "ffrf" and reduced is None:
        reduced = reduced_crankshaft(geometry, progress)
    period = 4 * math.pi / engine.speed
    t_end = settings.settle_time(crankshaft) + period + 2 * settings.step
    mbs = exu.SystemContainer().AddSystem()
    Jf, mf = flywheel_params(train)  # the train file's flywheel for drive "flywheel"
    fw = {"flywheel_inertia": Jf, "flywheel_mass": mf} if Jf > 0 else {}
    system = build_engine(mbs, engine, indicator, geometry,
                          EngineMbsOptions(crankshaft=crankshaft, drive=settings.drive, gravity=bool(gravity), **fw),
                          reduced=reduced)
    res = simulate_engine(system, SolverSettings(t_end=t_end, step=settings.step, output_step=settings.step),
                          progress=progress if isinstance(progress, Reporter) else progress is not None)
    if not res.completed:
        raise RuntimeError(f"two-stage engine run failed: {res.message}")
    return res


def reduced_crankshaft(geometry, progress=None):
    """The default cached Craig-Bampton crankshaft (crankshaft_reduction); a ``mbs.progress.Reporter`` as
    `progress` shows the reduction as one phase. One process reduces it, the others wait and load it
    (fem.cache_lock)."""
    settings = CrankshaftReductionSettings()
    with locked("crankshaft", cache_key(geometry, settings)[:32]), \
            callback_phase(progress, "crankshaft reduction") as say:
        return reduce_crankshaft(geometry, settings, progress=say)


def series_from_results(results, n_orders: int, crankshaft: str = "rigid", drive: str = "prescribed"):
    """EngineTorqueSeries of the flange torque of an EngineResults over its last
    full cycle, in the engine crank angle (0 = cylinder 1 firing TDC)."""
    m = last_cycle(results.alpha)
    al, T = results.alpha[m], results.torque[m]
    t0, a, b, fit = fourier_in_angle(al, T, n_orders)
    err = float(np.sqrt(np.mean((fit - T) ** 2)) / np.std(T))
    return EngineTorqueSeries(t0, tuple(float(v) for v in a), tuple(float(v) for v in b), err, crankshaft, drive,
                              (float(results.t[m][0]), float(results.t[m][-1])))


def series_key(train, crankshaft: str, n_orders: int, settings: TwoStageSettings, gravity: bool) -> str:
    """The cache key of a two-stage series: everything the engine-alone run reads from the train (the
    engine, its geometry, the indicator diagram, the flywheel), the crankshaft model, the orders, the
    run settings, gravity and SERIES_VERSION."""
    engine, geometry, indicator = engine_from_train(train)
    return cache_key("two-stage-series", SERIES_VERSION, engine, geometry, indicator.angles, indicator.pressures,
                     flywheel_params(train), crankshaft, int(n_orders), settings, bool(gravity))


def _series_arrays(s: EngineTorqueSeries) -> dict:
    return {"t0": np.array(s.t0), "a": np.asarray(s.a, float), "b": np.asarray(s.b, float),
            "rel_rms_error": np.array(s.rel_rms_error), "crankshaft": np.array(s.crankshaft),
            "drive": np.array(s.drive), "cycle": np.asarray(s.cycle, float)}


def _series_of(arrays) -> EngineTorqueSeries:
    return EngineTorqueSeries(float(arrays["t0"]), tuple(float(v) for v in arrays["a"]),
                              tuple(float(v) for v in arrays["b"]), float(arrays["rel_rms_error"]),
                              str(arrays["crankshaft"]), str(arrays["drive"]), tuple(float(v) for v in arrays["cycle"]))


def two_stage_series(train=None, crankshaft: str = "rigid", n_orders: int = 48,
                     settings: TwoStageSettings = TwoStageSettings(), gravity: bool = False, reduced=None,
                     progress=None, use_cache: bool = True) -> EngineTorqueSeries:
    """Run the multibody engine alone and return its flange-torque series (module
    docstring). n_orders: half orders kept (train.ModelOptions.n_engine_orders).
    use_cache: look the series up in the reduction cache first (fem.cache, kind "engine_series", key
    :func:`series_key`; a study's variants and a repeated case run the engine once); one process computes
    it, the others wait and load (fem.cache_lock). A given `reduced` crankshaft is always run."""
    if crankshaft not in CRANKSHAFTS:
        raise ValueError(f"crankshaft must be one of {CRANKSHAFTS}, got {crankshaft!r}")
    train = load_train() if train is None else train

    def compute():
        res = run_engine_alone(train, crankshaft, settings, gravity, reduced, progress)
        return series_from_results(res, n_orders, crankshaft, settings.drive)

    if not use_cache or reduced is not None:
        return compute()
    key = series_key(train, crankshaft, n_orders, settings, gravity)
    with locked("engine_series", key[:32]):
        arrays, _ = cached("engine_series", key, lambda: _series_arrays(compute()))
    return _series_of(arrays)


def variant_options(options, variant: dict):
    """The options of a case variant (cases/run_2000rpm.py): `variant` updates
    `options`; a coupled multibody engine asked for the average torque becomes the
    two-stage multibody engine's mean torque (the coupled engine has no mean-only
    mode). Returns the new ModelOptions."""
    from dataclasses import replace

    v = dict(variant)
    if options.engine_model == "multibody" and options.coupling == "coupled" and v.get("engine") == "average":
        v["coupling"] = "two-stage"
    return replace(options, **v)


def describe(model) -> dict:
    """JSON-able record of the engine drive of a built TrainModel (for run metadata)."""
    o = model.options
    out = {"engine_model": o.engine_model, "coupling": o.coupling if o.engine_model == "multibody" else None,
           "crankshaft": o.crankshaft if o.engine_model == "multibody" else None, "torque_mode": o.engine}
    out.update(model.engine.meta)
    return out
