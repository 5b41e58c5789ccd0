"""Warm the reduction cache once, in the main process, before the runs of a study fan out.

Every distinct shaft set (train shafts, gears and [fe] section, with the shaft kind and bearing-tilt
option, which choose the reduction's boundary masters) is built once with system.build.build_train,
which makes exactly the reductions a run makes and stores them in the cache (fem.cache); a multibody
engine's FFRF crankshaft is reduced once the same way. The workers then load them (well under a
second each) instead of each repeating a 20-90 s reduction. Building the Exudyn system costs a
fraction of a second; it is not solved.
"""
from __future__ import annotations

from typing import Callable

from exudyn_model.config.parts import crankshaft_geometry
from exudyn_model.engine.coupling import reduced_crankshaft
from exudyn_model.studies.spec import RunSpec
from exudyn_model.system.build import build_train
from exudyn_model.system.options import ModelOptions
from fem.cache import cache_dir, cache_key


def reduction_signature(train, options: ModelOptions) -> str:
    """What the reductions of a run depend on (module docstring), as a hash."""
    return cache_key(train.shafts, train.gears, train.fe, train.materials, options.shafts, options.bearing_tilt)


def warm_reductions(specs: list[RunSpec], say: Callable[[str], None] = print) -> int:
    """Build each distinct shaft set of `specs` once (module docstring); returns how many were built.
    Specs that do not resolve are left to their run (which records the error). Nothing to do when
    caching is off (POWERTRAIN_CACHE=off): every run then reduces its own shafts."""
    if cache_dir() is None:
        say("study: the reduction cache is off (POWERTRAIN_CACHE=off); every run reduces its own shafts")
        return 0
    seen, crank = set(), set()
    for spec in specs:
        try:
            train, options = spec.train(), spec.model_options()
            sig = reduction_signature(train, options)
            if options.engine_model == "multibody" and options.crankshaft == "ffrf":
                geometry = crankshaft_geometry(train)
                ck = cache_key(geometry)
                if ck not in crank:
                    crank.add(ck)
                    reduced_crankshaft(geometry, progress=lambda m: say("  " + m))
            if sig in seen:
                continue
            seen.add(sig)
            # the analytic engine: the drive's own parts need no reduction, only the shafts are wanted here
            build_train(train, ModelOptions(shafts=options.shafts, bearing_tilt=options.bearing_tilt),
                        progress=lambda m: say("  " + m))
        except Exception:  # noqa: BLE001,S112 -- the run itself reports what is wrong with its spec
            continue
    if seen:
        say(f"study: reduction cache warm for {len(seen)} shaft set(s)")
    return len(seen)
