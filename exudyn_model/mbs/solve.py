"""Solver settings and the one solve loop of every Exudyn system of the project (train, engine).

Generalized-alpha (spectral radius 0.8), modified Newton with the
tolerances that work for spinning FFRF bodies at h = 1e-5 s (relative 1e-5,
absolute 1e-3: the defaults 1e-8/1e-10 stall, shared/design/exudyn-notes.md),
``jacobianConnectorDerivative = False``.

A run that diverges or is interrupted (Ctrl-C) keeps every sensor sample up
to the last converged step: :func:`solve_dynamic` returns a
:class:`SolveOutcome` with ``completed=False``, the time reached and a message.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
import signal
import threading
import time

import exudyn as exu
import exudyn.solver as es
import numpy as np

from exudyn_model.mbs.progress import Reporter, as_reporter
from exudyn_model.mbs.stepping import step_updater

LINEAR_SOLVERS = ("auto", "dense", "sparse")
# object types for which "auto" picks the sparse solver (docs/performance.md, "FFRF speed")
SPARSE_OBJECT_TYPES = ("FFRFreducedOrder",)
# and the size (ODE2 + algebraic coordinates) from which "auto" picks it for any system: the rotor (169) and
# rigid (100) trains run 12-25 % faster with EigenSparse (the constant mass matrix times the accelerations and
# the solves; docs/performance.md, "Rotor hot path, round 2"); small systems keep EXUdense
SPARSE_MIN_COORDINATES = 80


@dataclass(frozen=True)
class SolverSettings:
    """t_end [s] > 0; step [s] > 0; spectral_radius in [0, 1];
    relative_tolerance, absolute_tolerance: Newton tolerances (> 0);
    output_step [s]: sensor sampling period (>= step); adaptive_step: Exudyn's
    step reduction when Newton fails (halve the step, grow it back after 10
    good steps; off by default: the default contact law needs none,
    docs/gear_mesh.md section 9).

    relative_tolerance: Exudyn's residual reduction per step (the absolute one
    never governs here); the default 1e-5 is what the multibody engine needs,
    1e-4 suits studies of the train with the analytic engine (the trade-off
    is measured in docs/performance.md, section 0).

    linear_solver: the Newton matrix's solver, one of LINEAR_SOLVERS: "dense"
    (Exudyn's EXUdense: names the equation of a singular Jacobian), "sparse"
    (EigenSparse), "auto" (default: sparse for a system with an
    ObjectFFRFreducedOrder or with SPARSE_MIN_COORDINATES or more coordinates, where it was
    measured to win, dense otherwise; docs/performance.md)."""

    t_end: float = 0.2
    step: float = 1e-5
    spectral_radius: float = 0.8
    relative_tolerance: float = 1e-5
    absolute_tolerance: float = 1e-3
    output_step: float = 2e-5
    adaptive_step: bool = False
    linear_solver: str = "auto"

    def __post_init__(self) -> None:
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"solver linear_solver must be one of {LINEAR_SOLVERS}, got {self.linear_solver!r}")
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


def system_size(mbs) -> int:
    """Number of ODE2 plus algebraic coordinates of an assembled system (0 before Assemble)."""
    sd = mbs.systemData
    try:
        return len(sd.GetODE2Coordinates()) + len(sd.GetAECoordinates())
    except Exception:  # not assembled yet
        return 0


def linear_solver_type(settings: SolverSettings, mbs=None):
    """Exudyn's LinearSolverType for `settings.linear_solver`; "auto" reads the object types
    and the size of `mbs` (None: dense)."""
    choice = settings.linear_solver
    if choice == "auto":
        sparse = mbs is not None and (
            system_size(mbs) >= SPARSE_MIN_COORDINATES
            or any(str(mbs.GetObject(i)["objectType"]) in SPARSE_OBJECT_TYPES
                   for i in range(mbs.systemData.NumberOfObjects())))
        choice = "sparse" if sparse else "dense"
    return exu.LinearSolverType.EigenSparse if choice == "sparse" else exu.LinearSolverType.EXUdense


def exudyn_settings(settings: SolverSettings, mbs=None):
    """Exudyn SimulationSettings for `settings`. Modified Newton refreshes its
    Jacobian as soon as an iteration contracts the residual by less than
    10 x (modifiedNewtonContractivity 0.1 instead of Exudyn's 0.5): with
    mean-axis FFRF shafts the Jacobian ages by ~omega*h per step, and a
    refresh every ~20 steps costs less than the extra iterations of an old
    one (measured in docs/performance.md). The linear solver follows
    ``settings.linear_solver`` (:func:`linear_solver_type`; "auto" needs `mbs`)."""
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
    ti.adaptiveStep = bool(settings.adaptive_step)
    ti.minimumStepSize = settings.step / 1024
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = settings.output_step
    ss.displayStatistics = False
    ss.displayComputationTime = False
    ti.newton.numericalDifferentiation.jacobianConnectorDerivative = False
    ss.linearSolver.solverType = linear_solver_type(settings, mbs)
    ss.parallel.numberOfThreads = 1
    return ss


@contextmanager
def quiet_allocation_check():
    """Silence Exudyn's end-of-run warning "detected large amount of memory
    allocations ... solver may be slow" during a solve. Its cause here is
    known and cheap: the once-per-step parameter updates of the mesh,
    bearing and engine laws (``mbs.stepping.step_updater``) allocate ~20 small
    arrays per step (411,601 in 20,000 steps of the default case), about
    2 us against ~2 ms per FFRF step. The threshold is restored afterwards."""
    old = getattr(es, "solverCheckMemoryAllocationsThreshold", None)
    if old is None:  # other Exudyn versions: leave it alone
        yield
        return
    es.solverCheckMemoryAllocationsThreshold = float("inf")
    try:
        yield
    finally:
        es.solverCheckMemoryAllocationsThreshold = old


class Progress:
    """A per-step tracker of the simulated time (``t_sim`` [s], what a stopped run reached); feeds the phase
    `label` of `reporter` (exudyn_model.mbs.progress: a bar, or a line per 10 %; None: silent) at most every
    `every` seconds of wall time. Counts from :meth:`start` on (the static preload also calls the step
    updater, at its load-step "time" 1): the phase opens at the first step after it and closes in
    :meth:`finish`."""

    def __init__(self, t_end, reporter: Reporter | None = None, label: str = "time integration", every: float = 0.2):
        self.t_end, self.reporter, self.label, self.every = t_end, reporter, label, every
        self.last = time.perf_counter()
        self.t_sim = 0.0
        self.phase = None
        self.active = False

    def start(self) -> None:
        """The time integration begins (solve_dynamic calls it)."""
        self.active, self.t_sim = True, 0.0

    def __call__(self, mbs, t_end, h):
        if not self.active:
            return
        self.t_sim = t_end
        if self.reporter is None:
            return
        now = time.perf_counter()
        if now - self.last >= self.every or self.phase is None:
            self.last = now
            if self.phase is None:
                self.phase = self.reporter.phase(self.label, total=self.t_end, unit="s", overall=True)
            self.phase.update(t_end)

    def finish(self) -> None:
        """Show the time reached and close the phase (solve_dynamic calls it when the integration ends)."""
        if self.phase is not None:
            self.phase.update(self.t_sim)
            self.phase.close()


def track(mbs, settings: SolverSettings, progress=True, stream=None) -> Progress:
    """Register a :class:`Progress` tracker on the system's step updater. progress: a
    ``mbs.progress.Reporter``, or True (a new one on `stream`, default the sys.stdout of the call: bars on a
    terminal, sparse lines elsewhere) or False (silent)."""
    reporter = as_reporter(progress, stream=stream) if progress is not False and progress is not None else None
    tracker = Progress(settings.t_end, reporter if reporter is not None and reporter.mode != "quiet" else None)
    step_updater(mbs).add(tracker)
    return tracker


@dataclass(frozen=True)
class SolveOutcome:
    """completed: the run reached t_end; message: why not ('' when completed); wall [s];
    stopped_at [s]: the last converged time."""

    completed: bool
    message: str
    wall: float
    stopped_at: float


@contextmanager
def stop_on_signals(mbs):
    """While inside: SIGINT and SIGTERM end the time integration after the current step (the
    system's StepUpdater.stop_requested) instead of killing the process or raising inside a
    user function; yields a list that receives the signal's name. Only in the main thread
    (elsewhere signals cannot be handled and nothing changes)."""
    caught: list = []
    if threading.current_thread() is not threading.main_thread():
        yield caught
        return
    updater = step_updater(mbs)

    def handler(signum, frame):
        caught.append(signal.Signals(signum).name)
        updater.stop_requested = True

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield caught
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def solve_dynamic(mbs, settings: SolverSettings, tracker: Progress) -> SolveOutcome:
    """Time integration of an assembled system; failures, SIGINT and SIGTERM are caught and
    reported (the results up to the last completed step are kept)."""
    ss = exudyn_settings(settings, mbs)
    t0 = time.perf_counter()
    message, ok = "", True
    tracker.start()
    try:
        with quiet_allocation_check(), stop_on_signals(mbs) as caught:
            ok = bool(mbs.SolveDynamic(ss, autoAssemble=False))
        if caught:
            ok, message = False, f"interrupted ({caught[0]})"
        elif not ok:
            message = "the solver did not converge"
    except KeyboardInterrupt:
        ok, message = False, "interrupted by the user"
    except Exception as e:  # Exudyn raises on divergence (Newton failure, NaN)
        ok, message = False, f"the solver stopped: {e}"
    wall = time.perf_counter() - t0
    tracker.finish()
    stopped_at = settings.t_end if ok else tracker.t_sim
    if not ok:
        message += f" at t = {stopped_at:.6g} s; results up to the last converged step are kept"
    return SolveOutcome(ok, message, wall, stopped_at)


def newton_statistics(mbs) -> dict:
    """Newton iterations and Jacobian evaluations of the last dynamic solve
    (Exudyn's solver counters), per step and in total."""
    try:
        it = mbs.sys["dynamicSolver"].it
        n = max(1, int(it.currentStepIndex) - 1)  # Exudyn's index is one past the last completed step
        tol = mbs.sys["simulationSettings"].timeIntegration.newton.relativeTolerance
        return {"steps": n, "iterations": int(it.newtonStepsCount), "jacobians": int(it.newtonJacobiCount),
                "relative_tolerance": float(tol),
                "iterations_per_step": it.newtonStepsCount / n, "steps_per_jacobian": n / max(1, it.newtonJacobiCount)}
    except (KeyError, AttributeError):  # no dynamic solve yet, or another Exudyn version
        return {}
