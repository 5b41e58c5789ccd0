"""Solving a TrainModel: solver settings, progress with ETA, failures kept.

Generalized-alpha (spectral radius 0.8), modified Newton with the
tolerances that work for spinning FFRF bodies at h = 1e-5 s (relative 1e-5,
absolute 1e-3: the defaults 1e-8/1e-10 stall, shared/design/exudyn-notes.md),
``jacobianConnectorDerivative = False``. The step must resolve the highest
mesh frequency: fewer than ``MIN_STEPS_PER_MESH_PERIOD`` steps per mesh
period raises ValueError before anything runs.

A run that diverges or is interrupted (Ctrl-C) keeps every sensor sample up
to the last converged step; ``run`` returns the results with
``completed=False`` and ``stopped_at`` [s] and a message saying why.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
import sys
import time

import numpy as np

MIN_STEPS_PER_MESH_PERIOD = 20


@dataclass(frozen=True)
class SolverSettings:
    """t_end [s] > 0; step [s] > 0; spectral_radius in [0, 1];
    relative_tolerance, absolute_tolerance: Newton tolerances (> 0);
    output_step [s]: sensor sampling period (>= step).

    relative_tolerance 1e-5 (Exudyn: residual reduction per step; the absolute
    one never governs here). Measured on the default train over 0.01 s against
    relTol 1e-7: mesh forces 0.2 / 0.3 N RMS off at 1e-5, 1.6 / 2.0 N at 1e-4
    (17 % faster; 1 % of the time-step error at h = 1e-5 s), 50 N at 1e-3. The
    default stays 1e-5 because the multibody engine (alone or coupled) needs it:
    at 1e-4 its rigid-crank flange torque is 5.7 % RMS off the analytic one
    (docs/performance.md, section 0). For parameter studies of the train with the
    analytic engine, 1e-4 is a sound choice (``run_2000rpm.py --rel-tol 1e-4``)."""

    t_end: float = 0.2
    step: float = 1e-5
    spectral_radius: float = 0.8
    relative_tolerance: float = 1e-5
    absolute_tolerance: float = 1e-3
    output_step: float = 2e-5

    def __post_init__(self) -> None:
        for k in ("t_end", "step", "relative_tolerance", "absolute_tolerance", "output_step"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and v > 0 and np.isfinite(v)):
                raise ValueError(f"solver {k} must be > 0, got {v!r}")
        if not (0.0 <= self.spectral_radius <= 1.0):
            raise ValueError(f"solver spectral_radius must be in [0, 1], got {self.spectral_radius!r}")
        if self.step > self.t_end:
            raise ValueError(f"solver step {self.step!r} s exceeds t_end {self.t_end!r} s")
        if self.output_step < self.step:
            raise ValueError(f"solver output_step ({self.output_step!r} s) must be >= step ({self.step!r} s)")

    @property
    def n_steps(self) -> int:
        return int(round(self.t_end / self.step))


def check_step(model, settings: SolverSettings) -> None:
    """Refuse a step too large for the highest mesh frequency of the train."""
    op = model.op
    for spec in model.train.gear_pairs:
        z = model.gears[spec.pinion]["params"].n_teeth
        w = abs(op.shaft_speeds[model.train.gear(spec.pinion).shaft])
        f_mesh = z * w / (2 * np.pi)
        steps = 1.0 / (f_mesh * settings.step)
        if steps < MIN_STEPS_PER_MESH_PERIOD:
            raise ValueError(
                f"solver step {settings.step:g} s resolves the mesh frequency of {spec.name} ({f_mesh:.1f} Hz) "
                f"with only {steps:.1f} steps per period; use step <= "
                f"{1.0 / (MIN_STEPS_PER_MESH_PERIOD * f_mesh):.3g} s")


def exudyn_settings(settings: SolverSettings):
    """Exudyn SimulationSettings for `settings`. Modified Newton refreshes its
    Jacobian as soon as an iteration contracts the residual by less than
    10 x (modifiedNewtonContractivity 0.1 instead of Exudyn's 0.5): with
    mean-axis FFRF shafts the Jacobian ages by ~omega*h per step, and a
    refresh every ~20 steps costs less than the extra iterations of an old
    one (docs/performance.md: 3.75 instead of 5.9 iterations per step,
    +25 % steps/s; rigid shafts +20 %)."""
    import exudyn as exu

    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = settings.t_end
    ti.numberOfSteps = settings.n_steps
    ti.generalizedAlpha.spectralRadius = settings.spectral_radius
    ti.newton.useModifiedNewton = True
    ti.newton.modifiedNewtonContractivity = 0.1
    ti.newton.relativeTolerance = settings.relative_tolerance
    ti.newton.absoluteTolerance = settings.absolute_tolerance
    ti.verboseMode = 0
    ti.adaptiveStep = False
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = settings.output_step
    ss.displayStatistics = False
    ss.displayComputationTime = False
    ti.newton.numericalDifferentiation.jacobianConnectorDerivative = False
    ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
    ss.parallel.numberOfThreads = 1
    return ss


@contextmanager
def quiet_allocation_check():
    """Silence Exudyn's end-of-run warning "detected large amount of memory
    allocations ... solver may be slow" during a solve. Its cause here is
    known and cheap: the once-per-step parameter updates of the mesh,
    bearing and engine laws (``connectors.step_updater``) allocate ~20 small
    arrays per step (411,601 in 20,000 steps of the default case), about
    2 us against ~2 ms per FFRF step. The threshold is restored afterwards."""
    import exudyn.solver as es

    old = getattr(es, "solverCheckMemoryAllocationsThreshold", None)
    if old is None:  # other Exudyn versions: leave it alone
        yield
        return
    es.solverCheckMemoryAllocationsThreshold = float("inf")
    try:
        yield
    finally:
        es.solverCheckMemoryAllocationsThreshold = old


class _Progress:
    def __init__(self, t_end, stream=sys.stdout, every=2.0):
        self.t_end, self.stream, self.every = t_end, stream, every
        self.t0 = time.perf_counter()
        self.last = self.t0
        self.t_sim = 0.0

    def __call__(self, mbs, t_end, h):
        self.t_sim = t_end
        now = time.perf_counter()
        if now - self.last >= self.every:
            self.last = now
            wall = now - self.t0
            frac = t_end / self.t_end
            eta = wall * (1 - frac) / max(frac, 1e-12)
            print(f"  t = {t_end:.4f} / {self.t_end:g} s ({100 * frac:5.1f} %), wall {wall:6.1f} s, "
                  f"ETA {eta:6.1f} s", file=self.stream, flush=True)


PRELOAD_PASSES = 6  # fixed-point passes of the static preload (the default train needs 4; see static_preload)


def static_preload(model, settings: SolverSettings) -> None:
    """Start the run from the statically loaded train: solve the static
    equilibrium under the mean engine torque and road load (input spin
    locked), copy it into the initial configuration (velocities stay at the
    steady speeds), then release the lock. This removes the start-up
    transient of suddenly applied torques.

    The per-step connector laws (mesh stiffness and error, bearing ripple)
    are evaluated once per solve, at the configuration the solve starts
    from; the static solution turns the free shafts by up to ~2 mrad, which
    moves the mesh phase (z theta) by up to 0.07 rad and, near a change of the
    number of teeth in contact, the stiffness by 30 %. So the solve is
    repeated from its own solution with the laws refreshed there until the
    coordinates stop changing (relative 1e-10; at most ``PRELOAD_PASSES``):
    the start state is then the equilibrium of the laws it starts with, as it
    is for the per-iteration Python mesh law (measured: pair-2 force at t = 0
    10558 N after one pass, 14322 N = the torque balance F1 z26 / z37, after
    two)."""
    import exudyn as exu
    from exudyn_model.connectors import step_updater

    mbs = model.mbs
    eng = model.records["engine"]
    eng.static = True
    ss = exudyn_settings(settings)
    ss.staticSolver.newton.relativeTolerance = 1e-8
    ss.staticSolver.newton.absoluteTolerance = 1e-6
    ss.staticSolver.numberOfLoadSteps = 1
    ss.staticSolver.verboseMode = 0
    C = exu.ConfigurationType
    previous = None
    # contact loss: the unloaded start (delta = 0) has open flanks, i.e. no mesh stiffness and a
    # singular static problem; the loaded equilibrium has closed flanks, where the contact law
    # equals the linear one, so the static solve uses the linear law
    contact = [m for m in model.meshes.values() if m.law.contact_loss and m.user_function is not None]
    for m in contact:
        mbs.SetObjectParameter(m.spring, "springForceUserFunction", 0)
    try:
        for _ in range(PRELOAD_PASSES):
            try:
                ok = mbs.SolveStatic(ss)
            except Exception as e:
                raise RuntimeError(f"static preload failed: {e}") from None
            if not ok:
                raise RuntimeError("static preload did not converge (check loads and supports)")
            q = np.asarray(mbs.systemData.GetODE2Coordinates(C.Current), float)
            mbs.systemData.SetODE2Coordinates(q, C.Initial)
            mbs.systemData.SetAECoordinates(mbs.systemData.GetAECoordinates(C.Current), C.Initial)
            step_updater(mbs).refresh(mbs)
            if previous is not None and np.max(np.abs(q - previous)) <= 1e-10 * (1.0 + np.max(np.abs(q))):
                break
            previous = q
    finally:
        eng.static = False
        for m in contact:
            mbs.SetObjectParameter(m.spring, "springForceUserFunction", m.user_function)
    # the laws were refreshed at the final state inside the loop; releasing the lock changes no law
    mbs.SetObjectParameter(model.records["spin_lock"], "activeConnector", False)


def run(model, settings: SolverSettings = SolverSettings(), progress: bool = True, preload: bool = True):
    """Assemble and solve `model` (from the static preload unless
    ``preload=False``); returns :class:`exudyn_model.results.TrainResults`."""
    from exudyn_model.connectors import step_updater
    from exudyn_model.results import collect_results

    check_step(model, settings)
    mbs = model.mbs
    prog = _Progress(settings.t_end) if progress else None
    tracker = prog or _Progress(settings.t_end, every=float("inf"))
    step_updater(mbs).add(tracker)
    mbs.Assemble()
    if preload:
        static_preload(model, settings)
    ss = exudyn_settings(settings)
    t0 = time.perf_counter()
    message, ok = "", True
    try:
        with quiet_allocation_check():
            ok = bool(mbs.SolveDynamic(ss, autoAssemble=False))
        if not ok:
            message = "the solver did not converge"
    except KeyboardInterrupt:
        ok, message = False, "interrupted by the user"
    except Exception as e:  # Exudyn raises on divergence (Newton failure, NaN)
        ok, message = False, f"the solver stopped: {e}"
    wall = time.perf_counter() - t0
    stopped_at = settings.t_end if ok else tracker.t_sim
    if not ok:
        message += f" at t = {stopped_at:.6g} s; results up to the last converged step are kept"
    return collect_results(model, settings, wall, completed=ok, stopped_at=stopped_at, message=message)
