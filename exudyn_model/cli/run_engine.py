"""The multibody engine at 2000 r/min (paper section 2, Fig. 5 and 6).

Builds the V8 engine of the train description (pistons, rods, crankshaft on
slide bearings, gas forces from the indicator diagram, flywheel with a
speed-dependent load holding 2000 r/min), simulates N 720 deg cycles and writes
into DIR (default results/run_engine):

* engine.npz (full resolution and 1 ms samples, order spectra), engine_full.csv,
  engine_1ms.csv (time, crank angle, speed, output torque, crankpin loads,
  main-bearing forces, throw twist), engine_orders.csv, engine_summary.json;
* fig5_crankpin_load.png (connecting-rod journal loads over the last cycle),
  fig6_output_torque.png (output torque: full resolution, 1 ms samples and the
  analytic constant-speed torque), fig6_orders.png (order spectrum, exact and of
  the 1 ms samples: aliasing), main_bearings.png.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import time

from exudyn_model.cli.common import (add_progress_arguments, add_train_arguments, fail, load_train_arguments,
                                     reporter, warn_implausible)
from exudyn_model.config.params import ConfigError
from exudyn_model.config.parts import check_crankshaft_matches_engine, flywheel_params
from exudyn_model.config.run_limits import check_crank_element_size, check_engine_run, check_option, check_out_dir
from exudyn_model.engine.crankshaft import CrankshaftReductionSettings, reduce_crankshaft
from exudyn_model.engine.results import save_results
from exudyn_model.engine.system import EngineMbsOptions, build_engine, engine_from_train, simulate_engine
from exudyn_model.mbs.progress import callback_phase
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.physics.engine import engine_torque
from exudyn_model.physics.engine_loads import crankpin_loads
from fem.optional import MissingDependency


def _figures(res, engine, indicator, summ, out: Path, sample_dt: float) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    w = res.window(summ["cycle_start"])
    s1 = w.sampled(sample_dt)
    deg = np.degrees(np.mod(w.alpha, 4 * math.pi))
    order = np.argsort(deg)
    names = []
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ref, _ = crankpin_loads(engine, indicator, w.alpha)
    for k in range(w.pin_loads.shape[0]):
        F = np.linalg.norm(w.pin_loads[k], axis=-1)
        ax.plot(deg[order], F[order] / 1e3, label=f"crankpin {k + 1}")
    ax.plot(deg[order], np.linalg.norm(ref[0], axis=-1)[order] / 1e3, "k:", lw=0.8,
            label="crankpin 1, analytic (constant speed)")
    ax.set(xlabel="crank angle [deg] (0 = cylinder 1 firing TDC)", ylabel="load [kN]",
           title="Connecting-rod journal load (paper Fig. 5), last cycle")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig5_crankpin_load.png", dpi=130)
    plt.close(fig)
    names.append("fig5_crankpin_load.png")

    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(res.t, res.torque / 1e3, lw=0.7, label=f"multibody, every step ({res.dt * 1e6:.0f} us)")
    s_all = res.sampled(sample_dt)
    ax.plot(s_all.t, s_all.torque / 1e3, "o-", ms=3, lw=0.8, label=f"multibody, sampled every {sample_dt * 1e3:g} ms")
    ax.plot(res.t, engine_torque(engine, indicator, res.alpha).total / 1e3, "k:", lw=0.8,
            label="analytic slider crank (constant speed)")
    ax.set(xlabel="time [s]", ylabel="torque [kN m]", title="Crankshaft output torque (paper Fig. 6)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig6_output_torque.png", dpi=130)
    plt.close(fig)
    names.append("fig6_output_torque.png")

    fig, ax = plt.subplots(figsize=(8, 4.5))
    o, a = w.torque_orders()
    o1, a1 = s1.torque_orders()
    ax.bar(o, a, width=0.3, label="full resolution")
    ax.plot(o1, a1, "rx", label=f"{sample_dt * 1e3:g} ms samples (orders > {math.pi / (np.mean(w.speed) * sample_dt):.0f} alias)")
    ax.set(xlim=(0, 32), xlabel="engine order", ylabel="amplitude [N m]", title="Output-torque order spectrum")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig6_orders.png", dpi=130)
    plt.close(fig)
    names.append("fig6_orders.png")

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for j in range(w.bearing_forces.shape[0]):
        ax.plot(deg[order], np.linalg.norm(w.bearing_forces[j], axis=-1)[order] / 1e3, label=f"main bearing {j + 1}")
    ax.set(xlabel="crank angle [deg]", ylabel="force [kN]", title="Main-bearing forces, last cycle")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "main_bearings.png", dpi=130)
    plt.close(fig)
    names.append("main_bearings.png")
    return names


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_train_arguments(ap)
    add_progress_arguments(ap)
    ap.add_argument("--out", default="results/run_engine", help="output folder (default: %(default)s)")
    ap.add_argument("--crankshaft", choices=("rigid", "ffrf"), default="rigid",
                    help="crankshaft: rigid, or ffrf (the gmsh-meshed Craig-Bampton crankshaft, reduced once and "
                         "cached; docs/crankshaft.md); the same default as powertrain run (default: %(default)s)")
    ap.add_argument("--drive", choices=("flywheel", "prescribed"), default="flywheel",
                    help="flywheel: the train file's flywheel with a speed-dependent load holding the speed; "
                         "prescribed: the crank turns at the constant engine speed (default: %(default)s)")
    ap.add_argument("--cycles", type=int, default=3,
                    help="720 deg cycles to simulate, at most 1,000,000 steps in all (default: %(default)s)")
    ap.add_argument("--step", type=float, default=1e-5,
                    help="time step [s], at most 1 deg crank angle (default: %(default)s)")
    ap.add_argument("--sample", type=float, default=1e-3,
                    help="coarse output sampling [s], from --step to 1/16 cycle (default: %(default)s, the paper's "
                         "1 ms)")
    ap.add_argument("--element-size", type=float, default=None,
                    help="crankshaft FE element size [m], 0.016 to crankpin diameter / 2 (default: 0.032)")
    ap.add_argument("--eigenmodes", type=int, default=None,
                    help="eigenmodes of the crankshaft after its static modes (free-free modes), 1 to 200 "
                         "(default: 10)")
    ap.add_argument("--no-figures", action="store_true",
                    help="write the results (NPZ, CSV, JSON) without the PNG figures")
    a = ap.parse_args(argv)
    rep = reporter(a)
    import dataclasses

    import exudyn as exu

    t_start = time.perf_counter()
    try:  # the whole train file and every option, before anything is built
        train = load_train_arguments(a)
        check_crankshaft_matches_engine(train)
        engine, geometry, indicator = engine_from_train(train)
        J_f, m_f = flywheel_params(train)  # the train file's flywheel (drive "flywheel")
        check_engine_run(engine.speed, a.cycles, a.step, a.sample)
        if a.element_size is not None:
            check_crank_element_size("--element-size", a.element_size, train)
        if a.eigenmodes is not None:
            check_option("--eigenmodes", a.eigenmodes)
        out = check_out_dir("--out", a.out)
    except (ConfigError, ValueError) as e:
        return fail(e)
    warn_implausible(train)
    reduced = None
    if a.crankshaft == "ffrf":

        st = CrankshaftReductionSettings()
        if a.element_size is not None:
            st = dataclasses.replace(st, element_size=a.element_size)
        if a.eigenmodes is not None:
            st = dataclasses.replace(st, n_eigenmodes=a.eigenmodes)
        rep.say(f"crankshaft: Craig-Bampton model ({st})")
        try:
            with callback_phase(rep.child("  "), "crankshaft reduction") as say:
                reduced = reduce_crankshaft(geometry, st, progress=say)
        except MissingDependency as e:  # gmsh, an optional dependency (fem.optional)
            return fail(e)
        rep.say(f"  {reduced.model.n_modes} modes, {'from the cache' if reduced.from_cache else 'computed'}")
    period = 4 * math.pi / engine.speed
    settings = SolverSettings(t_end=a.cycles * period, step=a.step, output_step=a.step)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    fw = {"flywheel_inertia": J_f, "flywheel_mass": m_f} if J_f > 0 else {}
    system = build_engine(mbs, engine, indicator, geometry,
                          EngineMbsOptions(crankshaft=a.crankshaft, drive=a.drive, **fw), reduced=reduced)
    rep.say(f"engine: {a.crankshaft} crankshaft, drive {a.drive}, {a.cycles} cycles = {settings.t_end:.4f} s, "
            f"h = {a.step:g} s")
    res = simulate_engine(system, settings, progress=rep)
    rep.say(f"  {'done' if res.completed else 'STOPPED: ' + res.message}: wall {res.meta['wall']:.1f} s, "
            f"{res.meta['steps_per_second']:.0f} steps/s")
    summ = save_results(res, out, engine, indicator, sample_dt=a.sample)
    if not a.no_figures and res.t.size > 10:
        summ["figures"] = _figures(res, engine, indicator, summ, out, a.sample)
    summ["total_wall"] = time.perf_counter() - t_start
    (out / "engine_summary.json").write_text(json.dumps(summ, indent=2, default=float), encoding="utf-8")
    rep.say(f"mean speed {summ['mean_speed_rpm']:.2f} r/min (fluctuation {summ['speed_fluctuation_rpm']:.2f} r/min), "
            f"mean torque {summ['mean_torque']:.1f} N m (indicated {summ['mean_torque_indicated']:.1f}), "
            f"torque {summ['torque_min']:.0f} .. {summ['torque_max']:.0f} N m")
    rep.say("orders: " + ", ".join(f"{o:.1f}: {v:.0f} N m" for o, v in summ["torque_orders"][:4]))
    rep.say(f"crankpin load max [kN]: {[round(v / 1e3, 1) for v in summ['pin_load_max']]}; "
            f"main bearings mean [kN]: {[round(v / 1e3, 1) for v in summ['bearing_force_mean']]}")
    rep.say(f"written to {out}/")
    return 0 if res.completed else 1

