"""The steady 2000 r/min case of the paper (section 5.2), figures and summary.

Runs the train three times (exudyn_model.system.steady_case): the baseline with every
excitation (TVMS, mesh error, tooth contact with backlash, flexible bearings, dynamic engine
torque behind the engine inertia and the flexible coupling), rigid supports (paper
Fig. 15 a, 16 b) and the average engine torque (Fig. 15 b, 17); writes the
results of each run (results.nc with units and provenance, metadata.json; signals.csv with --csv;
`powertrain-report DIR` redraws the figures and the summary from them), Fig. 13-17 as PNG and
summary.json + summary.md into DIR (default results/run_2000rpm).

--engine multibody replaces the analytic engine torque by the multibody engine
(exudyn_model.engine.coupling; --crankshaft rigid|ffrf): --coupling two-stage
runs the engine alone once and applies its flange-torque series (the paper's
way), --coupling coupled puts the engine into the train behind the flexible
coupling of the train file's [coupling] section. The average-engine variant of a
coupled run uses the two-stage multibody engine's mean torque. The choice is
recorded in each run's metadata.json ("engine").
"""
from __future__ import annotations

import argparse
import sys

from exudyn_model.cli.common import add_train_arguments, fail, load_train_arguments, warn_implausible
from exudyn_model.config.params import ConfigError
from exudyn_model.config.parts import check_crankshaft_matches_engine
from exudyn_model.config.run_limits import check_option, check_out_dir, check_train_run, output_step
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.report.case_report import write_case_report
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.provenance import provenance
from exudyn_model.system.steady_case import VARIANTS, check_variants, run_variants


def _backlash(text, train):
    """--backlash: None, a number [m] or 'pair1=3e-4,pair2=2.5e-4' (pairs of the train)."""
    if text is None:
        return None
    items = [("", text)] if "=" not in text else [item.partition("=")[::2] for item in text.split(",")]
    pairs = [p.name for p in train.gear_pairs]
    out = {}
    for name, value in items:
        name = name.strip()
        if "=" in text and name not in pairs:
            raise ValueError(f"--backlash: {name!r} is not a gear pair of the train (pairs: {pairs})")
        try:
            v = float(value)
        except ValueError:
            raise ValueError(f"--backlash {text!r}: {value.strip()!r} is not a number [m]") from None
        out[name] = check_option("--backlash", v)
    return out[""] if "=" not in text else out


def _overrides(a) -> dict:
    """The train-file overrides of the command line (cli.common.load_train_arguments)."""
    return {"engine.speed_rpm": a.speed_rpm} if a.speed_rpm is not None else {}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_train_arguments(ap)
    ap.add_argument("--quiet", action="store_true", help="print errors only (no progress)")
    ap.add_argument("--out", default="results/run_2000rpm", help="output folder (default: %(default)s)")
    ap.add_argument("--csv", action="store_true",
                    help="also write each run's main signals as signals.csv (SI units in the header); results.nc "
                         "holds every signal in any case")
    ap.add_argument("--shafts", choices=("rotor", "ffrf", "rigid"), default="rotor",
                    help="shaft model: rotor (the Craig-Bampton shafts as linear rotors in the non-rotating "
                         "frame, docs/rotor_body.md), ffrf (the same shafts as ObjectFFRFreducedOrder bodies, "
                         "about 10x slower, the reference) or rigid (default: %(default)s)")
    ap.add_argument("--t-end", type=float, default=0.5,
                    help="simulated time per run [s]; the last 60 %% is the steady window, its length sets the "
                         "spectrum's bin width (0.5 s: 3.3 Hz); at least 10 periods of the slowest mesh "
                         "(default: %(default)s)")
    ap.add_argument("--step", type=float, default=1e-5,
                    help="time step [s]: at most 1/20 of the shortest mesh period (31.9 us for the paper train) and "
                         "at most 1,000,000 steps per run; signals are sampled every 2e-5 s or the multiple of "
                         "the step closest to it (default: %(default)s)")
    ap.add_argument("--rel-tol", type=float, default=1e-5,
                    help="Newton relative tolerance (default: %(default)s; 1e-4 is 17 %% faster and within 2 N "
                         "RMS with the analytic engine, too coarse for the multibody engine)")
    ap.add_argument("--adaptive-step", action="store_true",
                    help="halve the step where Newton fails (Exudyn adaptiveStep; not needed by the default "
                         "contact law)")
    ap.add_argument("--variants", default=",".join(VARIANTS),
                    help="comma-separated runs among " + ", ".join(VARIANTS) + " (default: all)")
    ap.add_argument("--mesh-law", choices=("contact", "linear"), default="contact",
                    help="contact: the flanks separate and impact, drive and (across the backlash) coast flank; "
                         "linear: paper Eq. 9, pulls when they would separate (default: %(default)s)")
    ap.add_argument("--contact-loss", action="store_true", help="deprecated: same as --mesh-law contact (the default)")
    ap.add_argument("--backlash", default=None,
                    help="normal backlash [m], for every pair (3e-4) or per pair (pair1=3e-4,pair2=2.5e-4) "
                         "(default: the train file's, 7GJ: 0.248 mm)")
    ap.add_argument("--contact-smoothing", type=float, default=None,
                    help="half-width w [m] of the rounded contact ramp (default: 1e-6; docs/gear_mesh.md)")
    ap.add_argument("--mesh-error-scale", type=float, default=1.0,
                    help="factor on the mesh-error amplitude of the accuracy grade (default: %(default)s)")
    ap.add_argument("--bearing-tilt", action="store_true",
                    help="full Eq. 8 bearing matrices with tilting and cross terms (docs/connectors.md)")
    ap.add_argument("--engine", choices=("analytic", "multibody"), default="analytic",
                    help="engine model (default: %(default)s)")
    ap.add_argument("--coupling", choices=("two-stage", "coupled"), default="two-stage",
                    help="multibody engine to transmission (default: %(default)s)")
    ap.add_argument("--crankshaft", choices=("rigid", "ffrf"), default="rigid",
                    help="crankshaft of the multibody engine (default: %(default)s)")
    a = ap.parse_args(argv)
    say = (lambda m: None) if a.quiet else (lambda m: print(m, flush=True))
    try:
        try:
            names = check_variants(a.variants.split(","))
        except ValueError as e:
            raise ValueError(f"--variants {a.variants!r}: {e}") from None
        train = load_train_arguments(a)
        if a.engine == "multibody":
            check_crankshaft_matches_engine(train)
        check_train_run(train, a.t_end, a.step)
        check_option("--rel-tol", a.rel_tol)
        check_option("--mesh-error-scale", a.mesh_error_scale)
        settings = SolverSettings(t_end=a.t_end, step=a.step, output_step=output_step(a.step),
                                  relative_tolerance=a.rel_tol, adaptive_step=a.adaptive_step)
        mesh = dict(mesh_law="contact" if a.contact_loss else a.mesh_law, backlash=_backlash(a.backlash, train),
                    mesh_error_scale=a.mesh_error_scale)
        if a.contact_smoothing is not None:
            mesh["contact_smoothing"] = check_option("--contact-smoothing", a.contact_smoothing)
        options = ModelOptions(shafts=a.shafts, engine_model=a.engine, coupling=a.coupling,
                               crankshaft=a.crankshaft, bearing_tilt=a.bearing_tilt, **mesh)
        out = check_out_dir("--out", a.out)
    except (ConfigError, ValueError) as e:
        return fail(e)
    warn_implausible(train)
    try:
        runs = run_variants(train, options, settings, names, out, say=say, progress=not a.quiet, csv=a.csv,
                            provenance=provenance(a.config, _overrides(a)))
    except (ConfigError, ValueError, RuntimeError, OSError) as e:
        return fail(e)
    if not runs.completed:
        print(f"[{runs.stopped}] stopped: {runs.results[runs.stopped].message} (saved to {out / runs.stopped})",
              file=sys.stderr)
        return 1
    files = write_case_report(runs.results, out)  # the same writer as powertrain-report (cli.report)
    say(f"done in {runs.wall_s:.1f} s; results in {out}/")
    for f in files:
        say(f"  {f}")
    return 0

