"""Crankshaft mesh -> Craig-Bampton model with RBE2 interfaces -> cached FFRF data.

Interfaces (RBE2 node rings of ``fem.crankshaft_mesh``): the output flange
(bolt circle, first = FFRF reference, so the floating frame *is* the flange),
the five main journals ``main1..5`` and the crankpins, either one ring per pin
(``pin1..4``, both rods of a pin act at its centre plane) or one ring per rod
centre plane (``pin1a, pin1b, ..., pin4b``).

Boundary (master) components. Every interface ring is rigid (RBE2: its 3N
displacements follow 6 master coordinates, ``fem.reduction.rbe2_constraint_basis``).
With ``boundary="full"`` all 6 masters of every non-reference interface get a
static (constraint) mode: the classic Craig-Bampton basis of
``fem.reduction.craig_bampton`` (6 (n_I - 1) static modes). With
``boundary="radial"`` (default) only the in-plane translations (u_x, u_y) of the
journal and pin rings are boundary DOFs; their other four masters are treated
as interior DOFs, i.e. statically condensed into the static modes and free in
the fixed-interface eigenmodes [Craig & Kurdila, *Fundamentals of Structural
Dynamics*, 2006, sec. 18.3: any partition of the DOFs into boundary and
interior sets gives a valid CB basis; the basis is exact in statics for loads on
the boundary DOFs]. All loads of the engine model act there: bearing forces and
rod forces lie in the engine plane (x, y). This cuts the static modes from 54
to 18 (4 pins) and the FFRF cost, which grows about with the square of the
number of modes (shared/design/exudyn-notes.md, sec. 3.2).

Modes after the static ones (``modes``). "free" (default): the ``n_eigenmodes`` lowest
free-free modes of the full FE model with the same RBE2 rings (``fem.free_mode_reduction``,
from the one factorization the static modes need): their frequencies are reproduced exactly,
the 10 default ones reach 1260 Hz, above 1.5 x engine order 24 at 2000 r/min (1200 Hz). With
"fixed-interface" (classic Craig-Bampton, before REDUCTION_VERSION 4) the radial boundary left
the free-free modes at 834-1148 Hz 1.2-2.0 % high (docs/crankshaft.md, "Reduction accuracy").

Floating frame (``frame``): "mean_axis" (default) projects the rigid-body
content out of every mode, Psi_m = Psi - Phi (Phi^T M Phi)^-1 Phi^T M Psi
(Buckens / Tisserand mean-axis conditions; Canavin & Likins 1977, J.
Spacecraft 14(12); Schwertassek & Wallrapp 1999, sec. 6.1): the same model
(span(Phi, Psi_m) = span(Phi, Psi)), but the frame-mode mass coupling
vanishes. With the flange as frame ("interface") the coupling is large and,
being expressed through the spinning frame's rotation, the Newton Jacobian
ages within a step (docs/engine_mbs.md). The flange
is then not the frame: its motion is read from its (rigid, RBE2) ring marker.

Markers: a rigid (position + orientation) marker uses 4 ring nodes (near
0/90/180/270 deg) with weights that put their weighted centre exactly on the
ring centre (the RBE2 master point); a position marker uses two diametrically
opposite ring nodes with weights 1/2 (their midpoint is the ring centre; gmsh
rings have exactly opposite node pairs), or the 4-node set if there is no such
pair. Either way the marker gives exactly the master translation of the rigid
ring (u_p = u_c + theta x (x_p - x_c) averages to u_c) at the lowest cost: the
marker cost grows with its node count (shared/design/exudyn-notes.md, sec. 1.6).

The result of ``reduce_crankshaft`` is cached on disk (``fem.cache``); the key
covers geometry, settings and ``REDUCTION_VERSION``.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
import time
from typing import Callable, Mapping

import numpy as np

from exudyn_model.shafts.ffrf import mean_axis_basis
from fem import cache
from fem.assembly import assemble
from fem.crankshaft_mesh import mesh_crankshaft
from fem.ffrf_terms import ffrf_terms
from fem.free_mode_reduction import static_and_free_modes
from fem.mesh import SolidMesh
from fem.optional import require
from fem.reduction import CraigBamptonModel, craig_bampton
from fem.threads import reduction_threads

REDUCTION_VERSION = 4  # 4: settings.modes, "free" (static + free-free RBE2 modes) the default
FRAMES = ("mean_axis", "interface")
PIN_INTERFACES = ("pin", "rod_planes")
BOUNDARIES = ("radial", "full")
MODES = ("free", "fixed-interface")
RADIAL = (0, 1)   # master components u_x, u_y


@dataclass(frozen=True)
class CrankshaftReductionSettings:
    """Mesh and reduction settings of the crankshaft.

    element_size   gmsh maximum element size [m] (fem.crankshaft_mesh), > 0
    order          2 (tet10, default) or 1 (tet4)
    n_eigenmodes   eigenmodes kept after the static modes [-], >= 1 (default 10: the free-free modes
                   up to 1260 Hz of the default crankshaft, above 1.5 x engine order 24 at 2000 r/min)
    modes          "free" (default: the lowest free-free modes of the full FE model with the RBE2
                   rings, fem.free_mode_reduction; exact frequencies up to the last kept mode) or
                   "fixed-interface" (classic Craig-Bampton, fem.reduction.craig_bampton)
    pin_interfaces "pin" (one ring per crankpin, default) or "rod_planes" (one per rod)
    boundary       "radial" (u_x, u_y masters at journals and pins, default) or "full" (6)
    frame          FFRF floating frame: "mean_axis" (default) or "interface" (the flange)
    """

    element_size: float = 0.032  # the converged default of fem.crankshaft_mesh (58k nodes; docs/crankshaft.md)
    order: int = 2
    n_eigenmodes: int = 10
    modes: str = "free"
    pin_interfaces: str = "pin"
    boundary: str = "radial"
    frame: str = "mean_axis"

    def __post_init__(self) -> None:
        if not (isinstance(self.element_size, (int, float)) and math.isfinite(self.element_size)
                and self.element_size > 0):
            raise ValueError(f"element_size must be a finite number > 0 [m], got {self.element_size!r}")
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 (tet4) or 2 (tet10), got {self.order!r}")
        if isinstance(self.n_eigenmodes, bool) or not isinstance(self.n_eigenmodes, int) or self.n_eigenmodes < 1:
            raise ValueError(f"n_eigenmodes must be an integer >= 1, got {self.n_eigenmodes!r}")
        if self.modes not in MODES:
            raise ValueError(f"modes must be one of {MODES}, got {self.modes!r}")
        if self.pin_interfaces not in PIN_INTERFACES:
            raise ValueError(f"pin_interfaces must be one of {PIN_INTERFACES}, got {self.pin_interfaces!r}")
        if self.boundary not in BOUNDARIES:
            raise ValueError(f"boundary must be one of {BOUNDARIES}, got {self.boundary!r}")
        if self.frame not in FRAMES:
            raise ValueError(f"frame must be one of {FRAMES}, got {self.frame!r}")


def interface_names(settings: CrankshaftReductionSettings, n_throws: int = 4) -> list[str]:
    """Interface order: flange (FFRF reference), main1..n+1, then the pin rings."""
    pins = [f"pin{i}" for i in range(1, n_throws + 1)] if settings.pin_interfaces == "pin" else \
        [f"pin{i}{s}" for i in range(1, n_throws + 1) for s in "ab"]
    return ["flange"] + [f"main{i}" for i in range(1, n_throws + 2)] + pins


def marker_nodes(nodes: np.ndarray, ring: np.ndarray, n: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """`n` nodes of an interface ring near equally spaced angles about the ring
    centre and weights (sum 1, least-norm correction of 1/n) whose weighted centre
    is exactly the ring centre (mean of all ring nodes). Returns (indices, weights)."""
    ring = np.asarray(ring, dtype=np.int64)
    X = np.asarray(nodes, float)[ring]
    c = X.mean(axis=0)
    d = X - c
    # ring plane: the two largest principal directions of the ring
    _, _, Vt = np.linalg.svd(d, full_matrices=False)
    e1, e2 = Vt[0], Vt[1]
    phi = np.arctan2(d @ e2, d @ e1)
    picks = []
    for target in 2 * math.pi * np.arange(n) / n:
        k = int(np.argmin(np.abs(np.angle(np.exp(1j * (phi - target))))))
        picks.append(k)
    if len(set(picks)) != n:
        raise ValueError(f"interface ring with {ring.size} nodes has too few nodes for a {n}-node marker")
    P = X[picks]
    A = np.vstack([np.ones(n), (P - c) @ e1, (P - c) @ e2])      # sum w = 1, sum w (x - c) = 0
    w0 = np.full(n, 1.0 / n)
    w = w0 - A.T @ np.linalg.solve(A @ A.T, A @ w0 - np.array([1.0, 0.0, 0.0]))
    if np.any(w <= 0.05 / n):
        raise ValueError("interface ring nodes too unevenly spaced for positive marker weights")
    return ring[picks], w


def opposite_pair(nodes: np.ndarray, ring: np.ndarray, rtol: float = 1e-9) -> np.ndarray | None:
    """Two ring nodes whose midpoint is the ring centre (within rtol x ring radius),
    the pair closest to the ring's first principal direction; None if there is none."""
    ring = np.asarray(ring, dtype=np.int64)
    X = np.asarray(nodes, float)[ring]
    c = X.mean(axis=0)
    d = X - c
    R = np.linalg.norm(d, axis=1).max()
    e = np.linalg.norm(d[:, None, :] + d[None, :, :], axis=-1)
    np.fill_diagonal(e, np.inf)
    i, j = np.nonzero(e < rtol * R)
    if i.size == 0:
        return None
    _, _, Vt = np.linalg.svd(d, full_matrices=False)
    k = int(np.argmax(np.abs(d[i] @ Vt[0])))
    return ring[[i[k], j[k]]]


@dataclass(frozen=True, eq=False)
class ReducedCrankshaft:
    """Mesh, Craig-Bampton model, Exudyn FFRF arrays and marker nodes of a crankshaft.

    marker_nodes / marker_weights: interface -> 4 node indices / weights of a rigid marker,
    position_nodes / position_weights: those of a position marker (module docstring);
    ffrf: Exudyn FFRF arrays (fem.ffrf_terms.ffrf_terms) for settings.frame; timings [s]."""

    geometry: object
    settings: CrankshaftReductionSettings
    mesh: object
    model: object
    ffrf: Mapping[str, np.ndarray]
    marker_nodes: Mapping[str, np.ndarray]
    marker_weights: Mapping[str, np.ndarray]
    position_nodes: Mapping[str, np.ndarray]
    position_weights: Mapping[str, np.ndarray]
    from_cache: bool
    timings: Mapping[str, float]


def build_mesh(geometry, settings: CrankshaftReductionSettings):
    require("gmsh")  # the optional mesher: a clear MissingDependency (pip install ".[crankshaft]") if it is missing
    return mesh_crankshaft(geometry, element_size=settings.element_size, order=settings.order)


def reduce_crankshaft(geometry, settings: CrankshaftReductionSettings = CrankshaftReductionSettings(),
                      use_cache: bool = True, progress: Callable[[str], None] | None = None) -> ReducedCrankshaft:
    """Mesh, assemble and reduce the crankshaft `geometry` (fem.crankshaft.CrankshaftGeometry),
    compute the FFRF arrays, or load all of it from the cache."""

    if not isinstance(settings, CrankshaftReductionSettings):
        raise ValueError(f"settings must be a CrankshaftReductionSettings, got {type(settings).__name__}")
    names = interface_names(settings, len(geometry.throw_angles))
    key = cache.cache_key("crankshaft-cb", REDUCTION_VERSION, geometry, settings)
    if use_cache:
        hit = cache.load("crankshaft", key)
        if hit is not None:
            return _from_arrays(geometry, settings, hit, names)
    with reduction_threads():  # one BLAS thread (fem.threads: spinning BLAS threads under load)
        arrays, red = _compute(geometry, settings, names, progress or (lambda msg: None))
    if use_cache:
        cache.store("crankshaft", key, arrays)
    return red


def _compute(geometry, settings, names, say):

    timings = {}
    t0 = time.perf_counter()
    mesh = build_mesh(geometry, settings)
    timings["mesh"] = time.perf_counter() - t0
    say(f"crankshaft: {mesh.n_nodes} nodes, {mesh.n_elements} {mesh.element_type} ({timings['mesh']:.1f} s); "
        "assembling")
    t0 = time.perf_counter()
    K, M = assemble(mesh, geometry.material)
    timings["assembly"] = time.perf_counter() - t0
    say(f"crankshaft: {mesh.n_dofs} DOF assembled ({timings['assembly']:.1f} s); Craig-Bampton reduction")
    t0 = time.perf_counter()
    interfaces = [(n, mesh.node_set(n)) for n in names]
    comps = [RADIAL if settings.boundary == "radial" else tuple(range(6))] * (len(names) - 1)
    reduce = static_and_free_modes if settings.modes == "free" else craig_bampton
    cb = reduce(K, M, mesh.nodes, interfaces, settings.n_eigenmodes, comps)
    timings["reduction"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    Psi = cb.mode_basis if settings.frame == "interface" else mean_axis_basis(mesh.nodes, M, cb.mode_basis)
    ffrf = ffrf_terms(mesh.nodes, M, Psi, K)
    timings["ffrf"] = time.perf_counter() - t0
    say(f"crankshaft: {cb.n_modes} modes ({cb.n_static} static + {cb.n_eigen} eigen), reduction "
        f"{timings['reduction']:.1f} s, FFRF terms {timings['ffrf']:.1f} s")
    mk = {n: marker_nodes(mesh.nodes, mesh.node_set(n)) for n in names}
    pk = {}
    for n in names:
        pair = opposite_pair(mesh.nodes, mesh.node_set(n))
        pk[n] = mk[n] if pair is None else (pair, np.array([0.5, 0.5]))
    arrays = {**mesh.as_arrays(), **{"cb_" + k: v for k, v in cb.as_arrays().items()},
              **{"x_" + k: v for k, v in ffrf.items()},
              **{f"mk_{n}": mk[n][0] for n in names}, **{f"mw_{n}": mk[n][1] for n in names},
              **{f"pk_{n}": pk[n][0] for n in names}, **{f"pw_{n}": pk[n][1] for n in names}}
    return arrays, ReducedCrankshaft(geometry, settings, mesh, cb, ffrf, {n: v[0] for n, v in mk.items()},
                                     {n: v[1] for n, v in mk.items()}, {n: v[0] for n, v in pk.items()},
                                     {n: v[1] for n, v in pk.items()}, False, timings)


def _from_arrays(geometry, settings, d, names) -> ReducedCrankshaft:

    t0 = time.perf_counter()
    cb = CraigBamptonModel.from_arrays({k[3:]: v for k, v in d.items() if k.startswith("cb_")})
    ffrf = {k[2:]: v for k, v in d.items() if k.startswith("x_")}
    return ReducedCrankshaft(geometry, settings, SolidMesh.from_arrays(d), cb, ffrf,
                             {n: d[f"mk_{n}"] for n in names}, {n: d[f"mw_{n}"] for n in names},
                             {n: d[f"pk_{n}"] for n in names}, {n: d[f"pw_{n}"] for n in names}, True,
                             {"load": time.perf_counter() - t0})
