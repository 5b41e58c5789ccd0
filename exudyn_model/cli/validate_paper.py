"""The paper's section 5.2 side by side with ours: runs the steady case and writes validation.md.

Runs the baseline, rigid-support and average-engine variants of the 2000 r/min case
(exudyn_model.system.steady_case), draws Fig. 13-17 and writes DIR/validation.md and
DIR/validation.json: one row per fact of section 5.2 (paper value, our value, our definition,
verdict; exudyn_model.report.validation) with the date, the command and the machine load.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time

from exudyn_model.cli.common import (add_progress_arguments, add_train_arguments, fail, load_train_arguments,
                                     reporter, warn_implausible)
from exudyn_model.config.files import write_text_atomic
from exudyn_model.config.params import ConfigError
from exudyn_model.config.run_limits import check_out_dir, check_train_run
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.report.figures import case_figures
from exudyn_model.report.validation import markdown, paper_facts
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.steady_case import VARIANTS, run_variants


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_train_arguments(ap)
    add_progress_arguments(ap)
    ap.add_argument("--out", default="results/validate_paper", help="output folder (default: %(default)s)")
    ap.add_argument("--shafts", choices=("rotor", "ffrf", "rigid"), default="rotor",
                    help="shaft model (default: %(default)s)")
    ap.add_argument("--t-end", type=float, default=0.5,
                    help="simulated time per run [s]; the last 60 %% is evaluated; at least 10 periods of the "
                         "slowest mesh, at most 1,000,000 steps of 1e-5 s (default: %(default)s)")
    a = ap.parse_args(argv)
    rep = reporter(a)
    say = rep.say
    try:
        train = load_train_arguments(a)
        check_train_run(train, a.t_end, SolverSettings.step, step_is_option=False)
        settings = SolverSettings(t_end=a.t_end)
        options = ModelOptions(shafts=a.shafts)
        out = check_out_dir("--out", a.out)
        out.mkdir(parents=True, exist_ok=True)
    except (ConfigError, ValueError, OSError) as e:
        return fail(e)
    warn_implausible(train)
    cpu0, load0 = time.process_time(), os.getloadavg()
    try:
        runs = run_variants(train, options, settings, list(VARIANTS), out, say=say, progress=rep)
    except (ConfigError, ValueError, RuntimeError, OSError) as e:
        return fail(e)
    if not runs.completed:
        print(f"error: the {runs.stopped} run stopped ({runs.results[runs.stopped].message}); no validation written",
              file=sys.stderr)
        return 1
    case_figures(runs.results, out)
    facts = paper_facts(runs.results)
    load1 = os.getloadavg()
    header = (f"Written {datetime.date.today().isoformat()} by `python cases/validate_paper.py "
              f"{' '.join(argv if argv is not None else sys.argv[1:])}` ({a.shafts} shafts, {a.t_end:g} s per run, "
              f"steady window the last 60 %). Machine: {platform.node()}, {os.cpu_count()} cores, load average "
              f"{load0[0]:.1f} at the start and {load1[0]:.1f} at the end; {runs.wall_s:.0f} s wall, "
              f"{time.process_time() - cpu0:.0f} s CPU. Figures in this folder.")
    write_text_atomic(out / "validation.md", markdown(facts, header))
    write_text_atomic(out / "validation.json", json.dumps({"header": header, "facts": [f.as_dict() for f in facts]},
                                                          indent=2))
    for f in facts:
        say(f"  {f.verdict:8s} {f.id}: {f.value}")
    say(f"written {out / 'validation.md'}")
    return 0

