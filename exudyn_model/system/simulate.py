"""Solving a TrainModel: the static preload, then the time integration (exudyn_model.mbs.solve).

The step must resolve the highest
mesh frequency: fewer than ``config.run_limits.STEPS_PER_MESH_PERIOD`` steps per mesh
period raises ValueError before anything runs.

A run that diverges or is interrupted (Ctrl-C) keeps every sensor sample up
to the last converged step; ``run`` returns the results with
``completed=False`` and ``stopped_at`` [s] and a message saying why.
"""
from __future__ import annotations

import exudyn as exu
import numpy as np

from exudyn_model.config.run_limits import STEPS_PER_MESH_PERIOD
from exudyn_model.gears.mesh import linear_for_static
from exudyn_model.mbs.progress import as_reporter
from exudyn_model.mbs.solve import SolverSettings, exudyn_settings, newton_statistics, solve_dynamic, track
from exudyn_model.mbs.stepping import step_updater
from exudyn_model.system.results import collect_results



def check_step(model, settings: SolverSettings) -> None:
    """Refuse a step too large for the highest mesh frequency of the train."""
    op = model.op
    for spec in model.train.gear_pairs:
        z = model.gears[spec.pinion].params.n_teeth
        w = abs(op.shaft_speeds[model.train.gear(spec.pinion).shaft])
        f_mesh = z * w / (2 * np.pi)
        steps = 1.0 / (f_mesh * settings.step)
        if steps < STEPS_PER_MESH_PERIOD:
            raise ValueError(
                f"solver step {settings.step:g} s resolves the mesh frequency of {spec.name} ({f_mesh:.1f} Hz) "
                f"with only {steps:.1f} steps per period; use step <= "
                f"{1.0 / (STEPS_PER_MESH_PERIOD * f_mesh):.3g} s")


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
    is for the per-iteration Python mesh law (docs/system_model.md)."""
    mbs = model.mbs
    eng = model.engine.governor
    eng.static = True
    ss = exudyn_settings(settings)
    ss.staticSolver.newton.relativeTolerance = 1e-8
    ss.staticSolver.newton.absoluteTolerance = 1e-6
    ss.staticSolver.numberOfLoadSteps = 1
    ss.staticSolver.verboseMode = 0
    C = exu.ConfigurationType
    previous = None
    # contact law: the unloaded start (delta = 0) has open flanks, i.e. no mesh stiffness and a
    # singular static problem; the loaded equilibrium has the drive flank closed and the coast flank
    # open, where the contact law equals the linear one, so the static solve uses the linear law
    for m in model.meshes.values():
        linear_for_static(mbs, m, True)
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
        for m in model.meshes.values():
            linear_for_static(mbs, m, False)
    # the laws were refreshed at the final state inside the loop; releasing the lock changes no law
    mbs.SetObjectParameter(model.spin_lock, "activeConnector", False)


def run(model, settings: SolverSettings = SolverSettings(), progress: bool = True, preload: bool = True):
    """Assemble and solve `model` (from the static preload unless
    ``preload=False``: then from the unloaded initial state, the torques applied
    suddenly at t = 0, input-spin lock released); returns
    :class:`exudyn_model.system.results.TrainResults`. progress: a ``mbs.progress.Reporter`` (a phase for the
    static preload and one for the time integration) or True (bars on a terminal, sparse lines elsewhere) /
    False (silent)."""
    check_step(model, settings)
    mbs = model.mbs
    reporter = as_reporter(progress)  # progress: a mbs.progress.Reporter, or True / False
    tracker = track(mbs, settings, reporter)
    mbs.Assemble()
    if preload:
        with reporter.phase("static preload"):
            static_preload(model, settings)
    elif model.spin_lock is not None:
        # the input-spin lock exists only for the static preload (static_preload releases it);
        # without the preload it would hold the input gear's angle and stop the train
        mbs.SetObjectParameter(model.spin_lock, "activeConnector", False)
    out = solve_dynamic(mbs, settings, tracker)
    res = collect_results(model, settings, out.wall, completed=out.completed, stopped_at=out.stopped_at,
                          message=out.message)
    res.meta["newton"] = newton_statistics(mbs)
    return res
