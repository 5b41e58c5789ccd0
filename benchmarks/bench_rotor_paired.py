"""Paired CPU time per step of variants of the default case, all built in one process.

    python benchmarks/bench_rotor_paired.py [--variants rotor-unfolded rotor ...] [--rounds 16] [--steps 300]

On a shared machine the load swings the CPU time of one run by +-25 %, more than the effects
measured here (docs/performance.md, "Rotor hot path"). This benchmark builds every variant in
one process (static preload each), then runs ``--steps`` time steps of each in turn, ``--rounds``
times, so that neighbouring chunks see the same load, and prints per variant the median CPU time
per step and the median over the rounds of (first variant's time / this variant's time).

Variants (the model switches of exudyn_model.system.build and exudyn_model.engine.drive):

  rotor-unfolded  the gears as rigid bodies on the rotor seat nodes, the engine a rigid body
                  (the model of 739c8f2)
  rotor-foldonly  gears folded into the rotor shafts, the engine still a rigid body
  rotor           the default: gears folded, constant-mass engine body
  rotor-symbolic  the default with the mesh and ripple laws as symbolic connector laws
  rotor-oldlog    the default with the engine coupling log read in every step (EngineAndGovernor)
  rotor-frozen    the default with the per-step laws frozen after the preload (no per-step Python:
                  the floor; results differ)
  rotor-dense     the default with EXUdense (the linear solver before "auto" chose EigenSparse for it)
  rotor-tol4      the default with relative tolerance 1e-4
  rotor-symripple the default with the bearing ripple as symbolic spring laws of one per-step variable
  rotor-implicit  the default with the mesh stiffness implicit (method "step-implicit": k(theta) written
                  into the springs; the default "step" splits it, gears.step_update.SplitMeshStepUpdate)
  rotor-coupled   the default with the rotor shafts' modal coordinates eta of the reduction (the dense
                  Craig-Bampton mass matrix; the default has eta' = eta + A s_b, shafts.rotor.DECOUPLE_INTERIOR)
  rigid           rigid shafts (rigid-dense: with EXUdense)
  ffrf            FFRF shafts
"""
from __future__ import annotations

import argparse
import dataclasses
import os
from pathlib import Path
import sys
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from exudyn_model.bearings.base import symbolic_ripple  # noqa: E402
import exudyn_model.engine.drive as drive  # noqa: E402
from exudyn_model.config.params import load_train  # noqa: E402
from exudyn_model.mbs.solve import Progress, solve_dynamic  # noqa: E402
from exudyn_model.mbs.stepping import step_updater  # noqa: E402
import exudyn_model.shafts.rotor as rotor  # noqa: E402
import exudyn_model.system.build as build  # noqa: E402
from exudyn_model.system.options import ModelOptions  # noqa: E402
import exudyn_model.system.simulate as simulate  # noqa: E402

# name: (LAW_METHOD, FOLD_GEARS, CONSTANT_MASS_ENGINE, shafts)
VARIANTS = {"rotor-unfolded": ("step", False, False, "rotor"), "rotor-foldonly": ("step", True, False, "rotor"),
            "rotor": ("step", True, True, "rotor"), "rotor-symbolic": ("symbolic", True, True, "rotor"),
            "rotor-oldlog": ("step", True, True, "rotor"), "rotor-frozen": ("step", True, True, "rotor"),
            "rotor-dense": ("step", True, True, "rotor"), "rotor-tol4": ("step", True, True, "rotor"),
            "rotor-symripple": ("step", True, True, "rotor"), "rotor-implicit": ("step-implicit", True, True, "rotor"),
            "rotor-coupled": ("step", True, True, "rotor"),
            "rigid": ("step", True, True, "rigid"), "rigid-implicit": ("step-implicit", True, True, "rigid"),
            "rigid-dense": ("step", True, True, "rigid"), "ffrf": ("step", True, True, "ffrf")}
# solver settings of the variants that differ from the defaults
SOLVER = {"rotor-dense": dict(linear_solver="dense"), "rotor-tol4": dict(relative_tolerance=1e-4),
          "rigid-dense": dict(linear_solver="dense")}


def build_variant(name: str, settings):
    """The default train built with the variant's switches (restored afterwards), preloaded."""
    law, fold, constant_mass, shafts = VARIANTS[name]
    saved = (build.LAW_METHOD, build.FOLD_GEARS, drive.CONSTANT_MASS_ENGINE, drive.SensorLogGovernor,
             rotor.DECOUPLE_INTERIOR)
    build.LAW_METHOD, build.FOLD_GEARS, drive.CONSTANT_MASS_ENGINE = law, fold, constant_mass
    if name == "rotor-oldlog":
        drive.SensorLogGovernor = lambda mbs, *a, **k: drive.EngineAndGovernor(*a, **k)
    rotor.DECOUPLE_INTERIOR = name != "rotor-coupled"
    try:
        model = build.build_train(load_train(), ModelOptions(shafts=shafts))
    finally:
        (build.LAW_METHOD, build.FOLD_GEARS, drive.CONSTANT_MASS_ENGINE, drive.SensorLogGovernor,
         rotor.DECOUPLE_INTERIOR) = saved
    if name == "rotor-symripple":
        for bearing in model.bearings.values():
            symbolic_ripple(model.mbs, bearing)
    model.mbs.Assemble()
    simulate.static_preload(model, settings)
    if name == "rotor-frozen":
        step_updater(model.mbs)._functions = []  # the floor: no per-step laws at all
    return model


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variants", nargs="+", default=["rotor-unfolded", "rotor", "rigid"], choices=list(VARIANTS))
    p.add_argument("--rounds", type=int, default=16, help="chunks per variant")
    p.add_argument("--steps", type=int, default=300, help="time steps per chunk (h = 1e-5 s)")
    a = p.parse_args(argv)
    base_settings = simulate.SolverSettings(t_end=a.steps * 1e-5, step=1e-5, output_step=2e-5)
    models = {}
    for n in a.variants:
        st = dataclasses.replace(base_settings, **SOLVER.get(n, {}))
        models[n] = (build_variant(n, st), st)
    times = {n: [] for n in a.variants}
    for _ in range(a.rounds):
        for n, (m, st) in models.items():
            c0 = time.process_time()
            out = solve_dynamic(m.mbs, st, Progress(st.t_end))  # the solve of every run (linear solver "auto")
            times[n].append(1e6 * (time.process_time() - c0) / st.n_steps)
            if not out.completed:
                raise RuntimeError(f"{n}: {out.message}")
    base = a.variants[0]
    print(f"{a.rounds} rounds of {a.steps} steps, load average {os.getloadavg()[0]:.1f}")
    print(f"{'variant':16s} {'median us/step':>14s} {'min':>7s} {base + ' / this':>24s} {'it/step':>8s}")
    for n, (m, _) in models.items():
        t = sorted(times[n])
        r = sorted(b / x for x, b in zip(times[n], times[base]))
        it = m.mbs.sys["dynamicSolver"].it.newtonStepsCount / base_settings.n_steps
        print(f"{n:16s} {t[len(t) // 2]:14.1f} {t[0]:7.1f} {r[len(r) // 2]:24.3f} {it:8.2f}")


if __name__ == "__main__":
    main()
