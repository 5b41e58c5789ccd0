"""Excitation figures of the paper (Fig. 3, 5, 6, 7, 8, 10) as PNG + CSV.

Engine (indicator diagram, crankpin load, output torque and its orders),
gear mesh (time-varying mesh stiffness, mesh error) for both pairs of the
train, and the bearing stiffness/damping over time for the bearing of
Fig. 10 (bearing 4 by default) at its mean operating load.
"""
from __future__ import annotations

import argparse
import time

from exudyn_model.cli.common import (add_progress_arguments, add_train_arguments, fail, load_train_arguments,
                                     reporter, warn_implausible)
from exudyn_model.config import parts as tp
from exudyn_model.config.operating_point import operating_point
from exudyn_model.config.params import ConfigError
from exudyn_model.config.run_limits import check_out_dir
from exudyn_model.physics.indicator import default_indicator
from exudyn_model.report.bearing_figures import write_bearing_figures
from exudyn_model.report.engine_figures import write_engine_figures
from exudyn_model.report.gear_figures import write_gear_figures


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_train_arguments(ap)
    add_progress_arguments(ap)
    ap.add_argument("--out", default="results/excitations", help="output folder (default: %(default)s)")
    ap.add_argument("--bearing", default="B4", help="bearing for the Fig. 10 equivalent (default: %(default)s)")
    a = ap.parse_args(argv)
    say = reporter(a).say
    import numpy as np

    try:  # the whole train file, as every case script
        train = load_train_arguments(a)
        if a.bearing not in [b.name for b in train.bearings]:
            raise ConfigError(f"--bearing {a.bearing!r} is not a bearing of the train (bearings: "
                              f"{[b.name for b in train.bearings]})")
        engine = tp.engine_params(train)
        pairs = [tp.gear_pair(train, p.name) for p in train.gear_pairs]
        bearing = tp.bearing_params(train, a.bearing)
        out = check_out_dir("--out", a.out)
    except ValueError as e:  # ConfigError included
        return fail(e)
    warn_implausible(train)
    t0 = time.perf_counter()
    written = []
    written += write_engine_figures(engine, default_indicator(), out)
    say(f"engine figures ({time.perf_counter() - t0:.1f} s)")
    written += write_gear_figures(pairs, out, pinion_speed=engine.speed)
    say(f"gear figures ({time.perf_counter() - t0:.1f} s)")
    op = operating_point(train)
    load = np.hypot(*op.bearing_loads[a.bearing])
    shaft = train.bearing(a.bearing).shaft
    written += write_bearing_figures(bearing, out, shaft_speed=abs(op.shaft_speeds[shaft]), radial_load=float(load))
    say(f"bearing figures ({time.perf_counter() - t0:.1f} s; {a.bearing} at its mean load {load / 1e3:.2f} kN)")
    for p in written:
        say(f"  {p}")
    return 0

