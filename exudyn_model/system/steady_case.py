"""The steady 2000 r/min case of the paper (section 5.2): the baseline and its variants.

``run_variants`` builds and runs the train once per variant (baseline with every excitation,
rigid supports for Fig. 15 a / 16 b, average engine torque for Fig. 15 b / 17), saves each run
into ``out/<variant>`` and returns the results and their summaries; a run that stops early
is saved and reported, and the remaining variants are not run. The case scripts
(cases/run_2000rpm.py, cases/validate_paper.py) are argument parsing around it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import tempfile
import time
from typing import Callable

from exudyn_model.config.params import TrainParams
from exudyn_model.engine.coupling import describe, two_stage_series, variant_options
from exudyn_model.mbs.progress import as_reporter
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.system.animation import AnimationSpec, add_animation_sensors, write_animation
from exudyn_model.system.build import build_train
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.simulate import run

VARIANTS = {
    "baseline": {},
    "rigid_bearings": {"bearing_flexibility": False},
    "average_engine": {"engine": "average"},
}


@dataclass
class CaseRuns:
    """results: variant -> TrainResults (completed runs and the one that stopped, if any);
    stopped: the variant that did not complete ('' if none); wall_s: wall time of all runs [s]."""

    results: dict = field(default_factory=dict)
    stopped: str = ""
    wall_s: float = 0.0

    @property
    def completed(self) -> bool:
        return not self.stopped


def check_variants(names) -> list[str]:
    """The variant names, validated: known ones, baseline included (ValueError otherwise)."""
    names = [v.strip() for v in names if v.strip()]
    unknown = sorted(set(names) - set(VARIANTS))
    if unknown or "baseline" not in names:
        raise ValueError(f"variants must include 'baseline' and name only {list(VARIANTS)}, got {names}")
    # in the order of VARIANTS, whatever order they were given in: the summaries list the runs in it, and
    # a stored case reopened by `powertrain report` (cli.report) lists them in the same order
    return [v for v in VARIANTS if v in names]


# what a run of the case writes into its folder besides the variants' subfolders
CASE_OUTPUTS = ("summary.json", "summary.md", "validation.md", "validation.json", "fig1*.png")


def prepare_out(out) -> Path:
    """Make `out` ready before any work: create it, check that it can be written (OSError
    naming the folder otherwise) and remove the previous run's summaries and figures, so
    that a run that stops leaves no summary claiming success beside its results."""
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as e:
        raise OSError(f"output folder {out} cannot be written: {e.strerror or e}") from None
    for pattern in CASE_OUTPUTS:
        for f in out.glob(pattern):
            f.unlink()
    return out


def run_variants(train: TrainParams, options: ModelOptions, settings: SolverSettings, names, out,
                 say: Callable[[str], None] = print, progress=True,
                 animation: AnimationSpec | None = None, csv: bool = False,
                 provenance: dict | None = None) -> CaseRuns:
    """Run the variants `names` of the case (module docstring) into folder `out` (prepare_out). progress: a
    ``mbs.progress.Reporter`` (its messages, a bar or sparse lines per reduction, preload and run, an overall
    ETA), or True / False: a new one whose messages go to `say`; animation: also write each run's ParaView
    animation into ``out/<variant>/animation`` (exudyn_model.system.animation; None: no animation sensors, the
    plain run); csv: also write each run's signals.csv; provenance: system.provenance.provenance of the train
    file (stored with each run; default: the versions, command line and machine only)."""
    names = check_variants(names)
    out = prepare_out(out)
    rep = as_reporter(progress, say)
    runs = CaseRuns()
    series = None  # the two-stage engine series, computed once and shared by the variants
    t0 = time.perf_counter()
    with rep.overall(len(names) * settings.t_end):
        for name in names:
            opts = variant_options(options, VARIANTS[name])
            step = rep.child(f"[{name}] ")
            step.say(f"building the {opts.shafts} model (engine: {opts.engine_model}"
                     + (f", {opts.coupling}, {opts.crankshaft} crankshaft" if opts.engine_model == "multibody" else "")
                     + ") ...")
            if opts.engine_model == "multibody" and opts.coupling == "two-stage" and series is None:
                step.say(f"  two-stage: the {opts.crankshaft}-crankshaft engine alone at its speed ...")
                series = two_stage_series(train, opts.crankshaft, opts.n_engine_orders, gravity=opts.gravity,
                                          progress=step.child("  "))
                step.say(f"  engine series: T0 = {series.t0:.1f} N m, fit error {100 * series.rel_rms_error:.3f} %")
            model = build_train(train, opts, progress=step.child("  "),
                                engine_series=series if opts.coupling == "two-stage" else None)
            if animation is not None:
                add_animation_sensors(model)
            r = run(model, settings, progress=step)
            r.meta["engine"] = describe(model)
            r.meta["variant"] = name
            if animation is not None:  # what was asked for; the frames are in out/<variant>/animation
                r.meta["animation"] = {"window_s": animation.window, "fps": animation.fps, "scale": animation.scale}
            if provenance is not None:
                r.meta["provenance"] = provenance
            r.save(out / name, csv=csv)
            runs.results[name] = r
            if animation is not None:
                _animate(model, r, out / name / "animation", animation, rep.say, name)
            if not r.completed:
                runs.stopped = name  # the caller reports it
                break
            step.say(f"done in {r.meta['wall_time_s']:.1f} s ({r.meta['steps_per_s']:.0f} steps/s)")
    runs.wall_s = time.perf_counter() - t0
    return runs


def _animate(model, results, folder, spec, say, name) -> None:
    say(f"[{name}] writing the ParaView animation ...")
    try:
        pvd = write_animation(model, results, folder, spec)
    except ValueError as e:  # e.g. a run that stopped before the window
        say(f"[{name}] animation not written: {e}")
        return
    say(f"[{name}] animation: {pvd} (docs/paraview.md)")
