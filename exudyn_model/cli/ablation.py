"""Excitation ablation at one engine speed: every excitation on, each one off in turn, all off.

Sources (exudyn_model.studies.ablation): TVMS, mesh error, dynamic engine torque, bearing ripple,
bearing flexibility, shaft flexibility, tooth separation. The runs go through a local process pool
(--workers, default one per core) or a Dask cluster (--scheduler tcp://host:8786) into DIR/runs/,
the store into DIR/study.nc; the table goes to DIR/ablation.md + ablation.json and the bar chart to
DIR/ablation.png (`powertrain report DIR` redraws them). A rerun into the same DIR runs only what is
missing.
"""
from __future__ import annotations

import argparse
import sys

from exudyn_model.cli.common import (add_progress_arguments, add_train_arguments, fail, interrupted,
                                     load_train_arguments, warn_implausible)
from exudyn_model.config.params import ConfigError
from exudyn_model.config.run_limits import check_option, check_out_dir, check_train_run, output_step
from exudyn_model.studies.ablation import ablation_features, ablation_specs, check_variants, variants
from exudyn_model.studies.ablation_report import write_ablation_report
from exudyn_model.studies.runner import run_study


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_train_arguments(ap)
    ap.add_argument("--out", default="results/ablation", help="output folder (default: %(default)s)")
    ap.add_argument("--scheduler", default=None,
                    help="address of a Dask scheduler (tcp://host:8786) to run on; needs the 'cluster' extra "
                         "(default: a local process pool)")
    ap.add_argument("--workers", type=int, default=None,
                    help="local worker processes (default: one per core; 1: in this process)")
    ap.add_argument("--shafts", choices=("rotor", "ffrf", "rigid"), default="rotor",
                    help="shaft model of the all-on runs (default: %(default)s)")
    ap.add_argument("--t-end", type=float, default=0.5, help="simulated time per run [s] (default: %(default)s)")
    ap.add_argument("--step", type=float, default=1e-5, help="time step [s] (default: %(default)s)")
    ap.add_argument("--rel-tol", type=float, default=1e-5, help="Newton relative tolerance (default: %(default)s)")
    ap.add_argument("--variants", default=",".join(variants()),
                    help="comma-separated variants among " + ", ".join(variants()) + " (default: all)")
    ap.add_argument("--no-figures", action="store_true", help="the table only, no bar chart")
    add_progress_arguments(ap)
    a = ap.parse_args(argv)
    say = (lambda m: None) if a.quiet else (lambda m: print(m, flush=True))
    try:
        names = check_variants(a.variants.split(","))
        train = load_train_arguments(a)
        check_train_run(train, a.t_end, a.step)
        check_option("--rel-tol", a.rel_tol)
        if a.workers is not None and a.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {a.workers}")
        out = check_out_dir("--out", a.out)
    except (ConfigError, ValueError) as e:
        return fail(e)
    warn_implausible(train)
    solver = {"t_end": a.t_end, "step": a.step, "output_step": output_step(a.step), "relative_tolerance": a.rel_tol}
    specs = ablation_specs(a.speed_rpm, a.config, {"shafts": a.shafts}, solver, names)
    try:
        study = run_study(specs, out, workers=a.workers, scheduler=a.scheduler, reduce=ablation_features, say=say,
                          attrs={"study": "ablation"})
        files = write_ablation_report(study, out, figures=not a.no_figures)
    except (ValueError, RuntimeError, OSError) as e:
        return fail(e)
    except KeyboardInterrupt:
        return interrupted(out)
    for f in files:
        say(f"  {f}")
    bad = [str(v) for v, s in zip(study.dataset["variant"].values, study.dataset["status"].values) if s != "complete"]
    if bad:
        print(f"error: runs not complete: {bad} (rerun the same command to complete them)", file=sys.stderr)
        return 1
    return 0
