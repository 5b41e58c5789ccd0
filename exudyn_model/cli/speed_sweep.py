"""Speed sweep (issue 14 item 3): steady runs over a range of engine speeds, the whole-train
Campbell diagram, order maps and waterfalls of the mesh and support forces, the resonance table.

For every engine speed from --from to --to in steps of --step [r/min] the train (default
model: rotor shafts, tooth contact with backlash, every excitation on) runs --t-end seconds
through the study runner (exudyn_model.studies: a local process pool, or a Dask cluster with
--scheduler; finished runs are skipped on a rerun), and the linearized running train gives its
gyroscopic modes at that speed (exudyn_model.system.campbell). Written into --out:

  campbell.png                  modes against speed with the engine orders 4, 8, ... and the mesh orders
  campbell.md                   the tracked modes: label, frequency at the first and last speed
  order_map_<signal>.png        spectra against speed (dB), same order lines: each pair's mesh force and
  waterfall_<signal>.png        the support forces (the largest amplitude over the bearings per bin)
  resonances.md, .json          where an order line crosses a mode AND the response peaks there
  sweep.nc                      spectra, order amplitudes and Campbell data (xarray, reopen with xarray.open_dataset)
  runs/, study.nc               the runs and the study store of the runner

exudyn_model.studies.speed_sweep does the work; docs/speed_sweep.md says how each piece is computed and
what one speed costs.
"""
from __future__ import annotations

import argparse
import time

from exudyn_model.cli.common import fail, interrupted
from exudyn_model.config.params import ConfigError
from exudyn_model.config.parts import load_checked
from exudyn_model.config.run_limits import check_out_dir, check_train_run, output_step
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.studies.speed_sweep import (DEFAULT_FROM, DEFAULT_F_MAX, DEFAULT_STEP, DEFAULT_TO, DEFAULT_T_END,
                                              run_sweep, sweep_speeds)
from exudyn_model.system.campbell import SPEED_KEY
from exudyn_model.system.options import ModelOptions


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=None, help="train TOML (default: the embedded paper train)")
    ap.add_argument("--from", dest="start", type=float, default=DEFAULT_FROM,
                    help="lowest engine speed [r/min] (default: %(default)s)")
    ap.add_argument("--to", dest="stop", type=float, default=DEFAULT_TO,
                    help="highest engine speed [r/min] (default: %(default)s)")
    ap.add_argument("--step", type=float, default=DEFAULT_STEP, help="speed step [r/min] (default: %(default)s)")
    ap.add_argument("--out", default="results/speed_sweep", help="output folder (default: %(default)s)")
    ap.add_argument("--scheduler", default=None,
                    help="Dask scheduler address (tcp://host:8786): run the speeds on that cluster")
    ap.add_argument("--workers", type=int, default=None,
                    help="local worker processes (default: one per core; 1: in this process)")
    ap.add_argument("--t-end", type=float, default=DEFAULT_T_END,
                    help="simulated time per speed [s]; the last 60 %% is the steady window, its length sets the "
                         "spectra's bin width (0.2 s: 8.3 Hz) (default: %(default)s)")
    ap.add_argument("--time-step", type=float, default=1e-5, help="solver time step [s] (default: %(default)s)")
    ap.add_argument("--f-max", type=float, default=DEFAULT_F_MAX,
                    help="highest frequency of the diagrams and spectra [Hz] (default: %(default)s)")
    ap.add_argument("--quiet", action="store_true", help="print errors only (no progress)")
    a = ap.parse_args(argv)
    say = (lambda m: None) if a.quiet else (lambda m: print(m, flush=True))
    try:
        speeds = sweep_speeds(a.start, a.stop, a.step)
        for n in (speeds[0], speeds[-1]):  # the train file checks the speed range and the step at both ends
            check_train_run(load_checked(a.config, {SPEED_KEY: float(n)}), a.t_end, a.time_step)
        if not 50.0 <= a.f_max <= 20000.0:
            raise ValueError(f"--f-max {a.f_max!r} Hz is outside the allowed range [50, 20000] Hz")
        if a.workers is not None and a.workers < 1:
            raise ValueError(f"--workers {a.workers!r} must be >= 1")
        settings = SolverSettings(t_end=a.t_end, step=a.time_step, output_step=output_step(a.time_step))
        out = check_out_dir("--out", a.out)
    except (ConfigError, ValueError) as e:
        return fail(e)
    options = ModelOptions()  # the default model: rotor shafts, tooth contact (mesh_law "contact")
    t0 = time.perf_counter()
    try:
        done = run_sweep(a.config, speeds, options, settings, out, workers=a.workers, scheduler=a.scheduler,
                         f_max=a.f_max, say=say, progress=not a.quiet)
    except (ConfigError, ValueError, RuntimeError, OSError) as e:
        return fail(e)
    except KeyboardInterrupt:
        return interrupted(out)
    say(f"done in {time.perf_counter() - t0:.0f} s: {len(done['speeds'])} of {len(speeds)} speeds, "
        f"{len(done['resonances'])} resonances; results in {out}/")
    for p in done["files"]:
        say(f"  {p}")
    return 0
