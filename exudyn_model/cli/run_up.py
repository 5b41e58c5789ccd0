"""Run-up: the train driven through an engine-speed ramp as one transient, and its order tracking.

The train is built and statically preloaded at the --from speed; the governor then follows
the ramp to the --to speed (at --rate r/min per s, or in --duration s; the acceleration
rises and falls over --blend s), and holds it for --settle s (exudyn_model.system.run_up,
docs/run_up.md). Writes into DIR (default results/run_up): the run (results.nc,
metadata.json), order_tracking.png (order map and order tracks of the mesh
forces and the largest support force against speed), order_tracks.csv and
order_peaks.json.
"""
from __future__ import annotations

import argparse
import json

from exudyn_model.cli.common import fail, warn_implausible
from exudyn_model.config.files import write_text_atomic
from exudyn_model.config.params import ConfigError
from exudyn_model.config.parts import load_checked
from exudyn_model.config.run_limits import check_option, check_out_dir
from exudyn_model.config.speed_ramp import SpeedRamp
from exudyn_model.report.order_figures import order_peaks, order_table_csv, order_tracking_figure
from exudyn_model.report.order_tracking import pair_orders, result_order_tracks
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.run_up import default_settings, run_up

MAX_STEPS = 2_000_000  # a longer ramp is a study for the runner, not one transient


def parse(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=None, help="train TOML (default: the embedded paper train)")
    ap.add_argument("--from", dest="start", type=float, default=800.0,
                    help="start speed [r/min] (default: %(default)s)")
    ap.add_argument("--to", dest="end", type=float, default=2400.0, help="end speed [r/min] (default: %(default)s)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--rate", type=float, default=None,
                   help="ramp rate [r/min per s] of the constant-acceleration part (default: 1000)")
    g.add_argument("--duration", type=float, default=None, help="ramp duration [s], blends included")
    ap.add_argument("--hold", type=float, default=0.05, help="time at the start speed before the ramp [s] "
                    "(default: %(default)s)")
    ap.add_argument("--blend", type=float, default=0.05, help="rise and fall time of the acceleration [s] "
                    "(default: %(default)s)")
    ap.add_argument("--settle", type=float, default=0.05, help="time at the end speed after the ramp [s] "
                    "(default: %(default)s)")
    ap.add_argument("--shafts", choices=("rotor", "ffrf", "rigid"), default="rotor",
                    help="shaft model: rotor (stationary-frame rotors, gyroscopic term at the start speed; "
                         "docs/run_up.md shows by measurement that this is within the FFRF reference on a "
                         "ramp), ffrf (the reference, ~10x slower) or rigid (default: %(default)s)")
    ap.add_argument("--follow-spin", action="store_true",
                    help="rotor shafts: re-set the gyroscopic and rotating-damping terms to the measured spin "
                         "whenever it drifts by more than 1 %% (shafts.rotor_spin)")
    ap.add_argument("--step", type=float, default=1e-5,
                    help="time step [s], at most 1/20 of the shortest mesh period at the highest speed "
                         "(default: %(default)s)")
    ap.add_argument("--rel-tol", type=float, default=1e-5, help="Newton relative tolerance (default: %(default)s)")
    ap.add_argument("--revs-per-block", type=float, default=4.0,
                    help="revolutions per order-tracking block: order resolution 1/N, speed resolution the speed "
                         "change over N revolutions (default: %(default)s)")
    ap.add_argument("--out", default="results/run_up", help="output folder (default: %(default)s)")
    ap.add_argument("--quiet", action="store_true", help="print errors only (no progress)")
    return ap.parse_args(argv)


def main(argv=None) -> int:
    a = parse(argv)
    say = (lambda m: None) if a.quiet else (lambda m: print(m, flush=True))
    try:
        train = load_checked(a.config, {"engine.speed_rpm": a.start})
        load_checked(a.config, {"engine.speed_rpm": a.end})  # the end speed in the engine's range, too
        for name in ("--hold", "--blend", "--settle"):
            v = getattr(a, name[2:])
            if not v >= 0:
                raise ValueError(f"{name} must be >= 0 s, got {v!r}")
        check_option("--rel-tol", a.rel_tol)
        if not a.revs_per_block > 0:
            raise ValueError(f"--revs-per-block must be > 0, got {a.revs_per_block!r}")
        rate = 1000.0 if a.rate is None and a.duration is None else a.rate
        ramp = SpeedRamp.from_rpm(a.start, a.end, rate_rpm_per_s=rate, duration_s=a.duration, hold_s=a.hold,
                                  blend_s=a.blend)
        settings = default_settings(ramp, a.step, a.settle, relative_tolerance=a.rel_tol)
        steps = settings.t_end / settings.step
        if steps > MAX_STEPS:
            raise ValueError(f"the ramp needs {steps:.0f} steps of {a.step:g} s (> {MAX_STEPS}): raise --rate or "
                             "shorten the speed range")
        if a.follow_spin and a.shafts != "rotor":
            raise ValueError("--follow-spin needs --shafts rotor")
        options = ModelOptions(shafts=a.shafts)
        out = check_out_dir("--out", a.out)
    except (ConfigError, ValueError) as e:
        return fail(e)
    warn_implausible(train)
    say(f"run-up {a.start:g} -> {a.end:g} r/min at {ramp.meta()['rate_rpm_per_s']:.0f} r/min/s: "
        f"{settings.t_end:.3f} s simulated, {steps:.0f} steps, {a.shafts} shafts")
    try:
        res = run_up(train, ramp, options, settings, follow_spin=a.follow_spin, progress=not a.quiet, say=say)
        res.save(out)
    except (ConfigError, ValueError, RuntimeError, OSError) as e:
        return fail(e)
    if not res.completed:
        print(f"error: stopped at {res.stopped_at:.4f} s: {res.message} (saved to {out})")
        return 1
    mesh = pair_orders(res.meta)
    tracks = result_order_tracks(res, revs_per_block=a.revs_per_block)
    fig = order_tracking_figure(tracks, mesh, out)
    write_text_atomic(out / "order_tracks.csv", order_table_csv(tracks, mesh))
    write_text_atomic(out / "order_peaks.json", json.dumps(order_peaks(tracks, mesh), indent=1))
    say(f"done in {res.meta['wall_time_s']:.1f} s; results in {out}/")
    for f in (fig, out / "order_tracks.csv", out / "order_peaks.json"):
        say(f"  {f}")
    return 0
