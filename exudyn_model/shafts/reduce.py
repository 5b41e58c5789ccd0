"""Reduced shaft models of a train: TrainParams -> fem pipeline (+ FFRF data).

The only place where the train description meets the FE pipeline. The FFRF
precomputations of Exudyn are stored in the same cache entry as the
Craig-Bampton model, so a cached shaft needs neither the mesh matrices nor a
new reduction.
"""
from __future__ import annotations

from dataclasses import replace
from functools import partial
from typing import Callable

from exudyn_model.config.params import TrainParams
from exudyn_model.shafts.ffrf import ffrf_precompute
from exudyn_model.shafts.rotor import rotor_precompute
from fem.cache import cache_key
from fem.cache_lock import locked
from fem.pipeline import ReducedShaft, ReductionSettings, reduce_shaft


def reduction_settings(train: TrainParams, **overrides) -> ReductionSettings:
    """The train's [fe] section as :class:`ReductionSettings` (keyword overrides allowed)."""
    return replace(train.fe, **overrides) if overrides else train.fe


def reduce_train_shaft(train: TrainParams, name: str, *, with_ffrf: bool = True, with_rotor: bool = False,
                       progress: Callable[[str], None] | None = None, **overrides) -> ReducedShaft:
    """Mesh, assemble and reduce shaft `name` of `train` (cached). with_ffrf:
    store Exudyn's FFRF precomputations; with_rotor: store the gyroscopic
    matrix of the stationary-frame rotor (exudyn_model.shafts.rotor)."""
    extra = {}
    if with_ffrf:
        extra["ffrf"] = ffrf_precompute
    if with_rotor:
        extra["rotor"] = partial(rotor_precompute, density=train.shaft(name).geometry.material.density)
    geometry, settings = train.shaft(name).geometry, reduction_settings(train, **overrides)
    # one process reduces a shaft, the others wait and load it (fem.cache_lock; studies run many at once)
    with locked("shaft", cache_key(geometry, settings, sorted(extra))[:32]):
        return reduce_shaft(geometry, settings, extra=extra, progress=progress)
