"""Shaft geometry -> solid mesh -> K, M -> Craig-Bampton model, cached on disk.

``reduce_shaft`` is the one entry point the multibody model and the reports
use; it refuses settings whose estimated memory exceeds ``fem.mesh_size.MEMORY_LIMIT``
before meshing. The cache key covers the geometry (with material), the mesh and
reduction settings, the names of the `extra` products and ``PIPELINE_VERSION``
(bump it when the mesher, elements or reduction change their results).

`extra` lets a caller compute more arrays from the full matrices while they
exist (e.g. the Exudyn FFRF precomputations, which need the full mass matrix)
and store them in the same cache entry: ``extra = {"ffrf": fn}`` with
``fn(mesh, K, M, cb) -> dict of arrays``.
"""
from __future__ import annotations

from dataclasses import dataclass
import time
from typing import Callable, Mapping

import numpy as np

from fem import cache
from fem.assembly import assemble
from fem.geometry import ShaftGeometry
from fem.mesh import SolidMesh
from fem.mesh_size import check_reduction_size
from fem.reduction import CraigBamptonModel, craig_bampton
from fem.settings import BOUNDARIES, ReductionSettings
from fem.shaft_mesh import mesh_shaft
from fem.threads import reduction_threads

PIPELINE_VERSION = 3  # 2: FFRF extra products in mean-axis and interface frames; 3: boundary setting
# boundary = "loaded": the Craig-Bampton boundary masters of each seat kind (indices into
# u_x, u_y, u_z, theta_x, theta_y, theta_z): what the part on the seat loads. Bearings:
# radial and axial forces (locating or not; no tilting stiffness in the train model);
# gears: all six (the rigid gear is joined on all six and its mass and inertia load
# every master; without u_z the input shaft's 3.3 kHz axial mode is 1.1 % off, docs/fem.md);
# couplings: all six (a coupling may transmit any load); road-load seats: the load torque.
LOADED_COMPONENTS = {"bearing": (0, 1, 2), "gear": (0, 1, 2, 3, 4, 5), "coupling": (0, 1, 2, 3, 4, 5),
                     "load": (5,)}
# boundary = "loaded-tilt": as "loaded", and the bearings carry moments too (tilting terms of Eq. 8)
TILT_BEARING_COMPONENTS = (0, 1, 2, 3, 4)


@dataclass(frozen=True, eq=False)
class ReducedShaft:
    """What the pipeline gives: the mesh, the reduced model, extra products,
    whether it came from the cache, and the timings [s] of the steps run."""

    geometry: ShaftGeometry
    settings: ReductionSettings
    mesh: SolidMesh
    model: CraigBamptonModel
    extra: Mapping[str, Mapping[str, np.ndarray]]
    from_cache: bool
    timings: Mapping[str, float]


def interface_sets(geometry: ShaftGeometry, mesh: SolidMesh, interface: str) -> list[tuple[str, np.ndarray]]:
    """[(seat name, node indices)] in seat order (first = FFRF reference)."""
    suffix = "" if interface == "ring" else ":surface"
    return [(s.name, mesh.node_set(s.name + suffix)) for s in geometry.seats]


def boundary_components(geometry: ShaftGeometry, boundary: str) -> list[tuple[int, ...]]:
    """Boundary master components of seats 2..n (the first seat is the FFRF reference)."""
    if boundary not in BOUNDARIES:
        raise ValueError(f"boundary must be one of {BOUNDARIES}, got {boundary!r}")
    full = tuple(range(6))
    comps = dict(LOADED_COMPONENTS, bearing=TILT_BEARING_COMPONENTS) if boundary == "loaded-tilt" else LOADED_COMPONENTS
    return [full if boundary == "full" else comps[s.kind] for s in geometry.seats[1:]]


def build_mesh(geometry: ShaftGeometry, settings: ReductionSettings) -> SolidMesh:

    return mesh_shaft(geometry, element_type=settings.element_type, n_circ=settings.n_circumferential,
                      element_length=settings.element_length)


def reduce_shaft(geometry: ShaftGeometry, settings: ReductionSettings = ReductionSettings(),
                 extra: Mapping[str, Callable] | None = None, use_cache: bool = True,
                 progress: Callable[[str], None] | None = None) -> ReducedShaft:
    """Mesh, assemble and reduce `geometry` (or load all of it from the cache)."""
    extra = dict(extra or {})
    key = cache.cache_key("shaft-cb", PIPELINE_VERSION, geometry, settings, sorted(extra),
                          boundary_components(geometry, settings.boundary))
    if use_cache:
        hit = cache.load("shaft", key)
        if hit is not None:
            t0 = time.perf_counter()
            model = CraigBamptonModel.from_arrays({k[3:]: v for k, v in hit.items() if k.startswith("cb_")})
            ex = {name: {k[len(name) + 3:]: v for k, v in hit.items() if k.startswith(f"x_{name}_")}
                  for name in extra}
            return ReducedShaft(geometry, settings, SolidMesh.from_arrays(hit), model, ex, True,
                                {"load": time.perf_counter() - t0})

    check_reduction_size(geometry, settings)  # ValueError before anything large is allocated
    with reduction_threads():  # one BLAS thread (fem.threads: spinning BLAS threads under load)
        mesh, model, ex, timings = _compute(geometry, settings, extra, progress or (lambda msg: None))
    if use_cache:
        arrays = {**mesh.as_arrays(), **{"cb_" + k: v for k, v in model.as_arrays().items()}}
        for name, d in ex.items():
            arrays.update({f"x_{name}_{k}": v for k, v in d.items()})
        cache.store("shaft", key, arrays)
    return ReducedShaft(geometry, settings, mesh, model, ex, False, timings)


def _compute(geometry, settings, extra, say):

    timings = {}
    t0 = time.perf_counter()
    mesh = build_mesh(geometry, settings)
    timings["mesh"] = time.perf_counter() - t0
    say(f"{geometry.name}: {mesh.n_nodes} nodes, {mesh.n_elements} {mesh.element_type} elements "
        f"({timings['mesh']:.1f} s); assembling")
    t0 = time.perf_counter()
    K, M = assemble(mesh, geometry.material)
    timings["assembly"] = time.perf_counter() - t0
    say(f"{geometry.name}: assembled {mesh.n_dofs} DOF ({timings['assembly']:.1f} s); Craig-Bampton reduction")
    t0 = time.perf_counter()
    model = craig_bampton(K, M, mesh.nodes, interface_sets(geometry, mesh, settings.interface),
                          settings.n_eigenmodes, boundary_components(geometry, settings.boundary))
    timings["reduction"] = time.perf_counter() - t0
    ex = {}
    for name, fn in extra.items():
        t0 = time.perf_counter()
        ex[name] = dict(fn(mesh, K, M, model))
        timings[name] = time.perf_counter() - t0
    say(f"{geometry.name}: {model.n_modes} modes ({timings['reduction']:.1f} s)")
    return mesh, model, ex, timings
