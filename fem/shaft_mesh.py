"""Structured hexahedral mesh of a stepped, optionally hollow shaft.

Cross-section: an O-grid (Thompson, Soni & Weatherill, *Handbook of Grid
Generation*, 1999, ch. 3): an inner square core of n_circ/4 x n_circ/4 cells,
a transition band that blends linearly from the square to the first circle,
and rings whose nodes lie exactly on circles. The ring radii contain every
segment's outer radius and every bore radius, so each segment's section is a
subset of the common section: elements outside the local outer radius (or
inside the local bore) are dropped and the steps are sharp and conforming
(every element refers to one shared 3D lattice of points). For quadratic
elements the mid-side nodes of circumferential edges are placed on the exact
circle at the mid angle. The section is extruded along z with node planes at
every segment boundary and at every seat's z_min, z_center and z_max.
Node numbering: lattice order (z-plane major), unused lattice points removed;
deterministic, no loop over elements.
"""
from __future__ import annotations

import math

import numpy as np

from fem.geometry import ShaftGeometry
from fem.mesh import SolidMesh
from fem.mesh_size import CORE_RATIO, subdivide as _subdivide  # one subdivision rule (fem.mesh_size counts with it)

# defaults per element type: (n_circ, element_length [m], ring_size [m] or None = automatic)
MESH_DEFAULTS = {"hex20": (12, 0.025, None), "hex8": (24, 0.0125, None)}


def _check_options(element_type, n_circ, element_length, ring_size, core_ratio):
    if element_type not in MESH_DEFAULTS:
        raise ValueError(f"element_type must be one of {tuple(MESH_DEFAULTS)}, got {element_type!r}")
    if not (isinstance(n_circ, (int, np.integer)) and n_circ >= 8 and n_circ % 4 == 0):
        raise ValueError(f"n_circ must be an integer multiple of 4 and >= 8, got {n_circ!r}")
    if not (isinstance(element_length, (int, float)) and math.isfinite(element_length) and element_length > 0):
        raise ValueError(f"element_length must be a finite number > 0 m, got {element_length!r}")
    if ring_size is not None and not (math.isfinite(ring_size) and ring_size > 0):
        raise ValueError(f"ring_size must be None or a finite number > 0 m, got {ring_size!r}")
    if not (0.2 <= core_ratio <= 0.65):
        raise ValueError(f"core_ratio must be in [0.2, 0.65], got {core_ratio!r}")


def _ring_radii(shaft: ShaftGeometry, tol: float) -> np.ndarray:
    r = [s.outer_diameter / 2 for s in shaft.segments] + [s.inner_diameter / 2 for s in shaft.segments if s.inner_diameter > 0]
    r = np.sort(np.array(r))
    return r[np.concatenate([[True], np.diff(r) > tol])]


def _radial_layers(radii: np.ndarray, a: float, h: float):
    """Element-level radial layers after the core square: m0 transition layers
    (blend parameter s = k / m0 from the square to the first circle), then
    circles. Returns (s, r) per layer (r = nan inside the band, s = 1 on
    circles) and m0."""
    m0 = _subdivide(0.5 * (1 + math.sqrt(2)) * a, radii[0], h)  # mean band thickness
    s = list(np.arange(1, m0 + 1) / m0)
    r = [np.nan] * (m0 - 1) + [radii[0]]
    for r0, r1 in zip(radii[:-1], radii[1:]):
        m = _subdivide(r0, r1, h)
        s += [1.0] * m
        r += list(r0 + (r1 - r0) * np.arange(1, m + 1) / m)
    return np.array(s), np.array(r), m0


def _section(radii: np.ndarray, n_circ: int, order: int, h: float, core_ratio: float):
    """2D lattice points (P, 2), cell patches (C, o+1, o+1) of lattice indices
    and the radial band [r_in, r_out] of each cell (C, 2); the core and the
    transition band count as [0, first ring radius]."""
    n_side, o = n_circ // 4, order
    a = core_ratio * radii[0]
    s_l, r_l, m0 = _radial_layers(radii, a, h)
    n_layers = len(r_l)
    P = o * n_side + 1
    g = np.linspace(-a, a, P)
    core = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)  # point (i, j) = i * P + j
    cid = np.arange(P * P).reshape(P, P)
    Kc = o * n_circ
    boundary = np.concatenate([cid[:-1, 0], cid[-1, :-1], cid[:0:-1, -1], cid[0, :0:-1]])  # ccw from (-a, -a)
    theta = -0.75 * math.pi + 2 * math.pi * np.arange(Kc) / Kc
    e = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    sq = core[boundary]
    # element-level layer points, square boundary first; circles exactly r e(theta)
    layer = [sq] + [(1 - s) * sq + s * radii[0] * e if np.isnan(r) else r * e for s, r in zip(s_l, r_l)]
    if o == 2:  # half layers: straight radial edges -> midpoint (on the mid circle between circles)
        layer = [p for k in range(n_layers) for p in (layer[k], 0.5 * (layer[k] + layer[k + 1]))] + [layer[-1]]
    ring = np.empty((len(layer), Kc), dtype=np.int64)
    ring[0] = boundary
    ring[1:] = P * P + np.arange((len(layer) - 1) * Kc).reshape(-1, Kc)
    points = np.vstack([core] + layer[1:])
    u = np.arange(o + 1)
    ci, cj = np.meshgrid(np.arange(n_side), np.arange(n_side), indexing="ij")
    core_cells = cid[(o * ci.ravel())[:, None, None] + u[None, :, None], (o * cj.ravel())[:, None, None] + u[None, None, :]]
    # ring cells: first patch index radial (outward), second circumferential (ccw) -> ccw corners
    rl, rk = np.meshgrid(np.arange(n_layers), np.arange(n_circ), indexing="ij")
    ring_cells = ring[(o * rl.ravel())[:, None, None] + u[None, :, None],
                      ((o * rk.ravel())[:, None, None] + u[None, None, :]) % Kc]
    r_out = np.where(np.arange(n_layers) < m0, radii[0], r_l)
    r_in = np.concatenate([[0.0], r_out[:-1]])
    r_in[:m0] = 0.0
    bands = np.concatenate([np.tile([0.0, radii[0]], (n_side * n_side, 1)),
                            np.column_stack([r_in[rl.ravel()], r_out[rl.ravel()]])])
    return points, np.concatenate([core_cells, ring_cells]), bands


def _z_levels(shaft: ShaftGeometry, element_length: float, tol: float) -> np.ndarray:
    z = list(shaft.segment_bounds)
    for s in shaft.seats:
        z += [s.z_min, s.z_center, s.z_max]
    z = np.clip(np.sort(np.array(z)), 0.0, shaft.length)
    z = z[np.concatenate([[True], np.diff(z) > tol])]
    out = [z[:1]]
    for z0, z1 in zip(z[:-1], z[1:]):
        m = _subdivide(z0, z1, element_length)
        out.append(z0 + (z1 - z0) * np.arange(1, m + 1) / m)
    zz = np.concatenate(out)
    zz[-1] = shaft.length
    return zz


def _hex_connectivity(cells: np.ndarray, n_layers_z: int, order: int, n2: int) -> np.ndarray:
    """(L * C, n) hexahedra (VTK order) for all cells and z element layers."""
    o = order
    c = cells
    if o == 1:
        quad = np.stack([c[:, 0, 0], c[:, 1, 0], c[:, 1, 1], c[:, 0, 1]], axis=1)  # (C, 4)
        lay = np.arange(n_layers_z)[:, None, None] * n2
        conn = np.concatenate([quad[None] + lay, quad[None] + lay + n2], axis=2)
        return conn.reshape(-1, 8)
    corner = np.stack([c[:, 0, 0], c[:, 2, 0], c[:, 2, 2], c[:, 0, 2]], axis=1)
    mid = np.stack([c[:, 1, 0], c[:, 2, 1], c[:, 1, 2], c[:, 0, 1]], axis=1)
    lay = (2 * np.arange(n_layers_z))[:, None, None] * n2
    conn = np.concatenate([corner[None] + lay, corner[None] + lay + 2 * n2, mid[None] + lay,
                           mid[None] + lay + 2 * n2, corner[None] + lay + n2], axis=2)
    return conn.reshape(-1, 20)


def _outer_radius_at(shaft: ShaftGeometry, z: np.ndarray, side: str) -> np.ndarray:
    bounds = np.array(shaft.segment_bounds)
    ro = np.array([s.outer_diameter / 2 for s in shaft.segments])
    i = np.searchsorted(bounds, z, side="left" if side == "left" else "right") - 1
    return ro[np.clip(i, 0, len(ro) - 1)]


def _seat_sets(shaft: ShaftGeometry, nodes: np.ndarray, tol: float) -> dict[str, np.ndarray]:
    r = np.hypot(nodes[:, 0], nodes[:, 1])
    z = nodes[:, 2]
    zt = 1e-9 * shaft.length
    on_outer = (np.abs(r - _outer_radius_at(shaft, z - zt, "left")) < tol) | (
        np.abs(r - _outer_radius_at(shaft, z + zt, "left")) < tol)
    sets = {}
    for s in shaft.seats:
        plane = np.abs(z - s.z_center) < zt
        r_seat = shaft.segment_at(s.z_center).outer_diameter / 2
        sets[s.name] = np.flatnonzero(plane & (np.abs(r - r_seat) < tol))
        sets[f"{s.name}:surface"] = np.flatnonzero(on_outer & (z > s.z_min - zt) & (z < s.z_max + zt))
        sets[f"{s.name}:plane"] = np.flatnonzero(plane)
    return sets


def mesh_shaft(shaft: ShaftGeometry, *, element_type: str = "hex20", n_circ: int | None = None,
               element_length: float | None = None, ring_size: float | None = None,
               core_ratio: float = CORE_RATIO) -> SolidMesh:
    """Conforming hex8/hex20 mesh of ``shaft`` (axis = z, x = y = 0).

    n_circ: elements around the circumference (multiple of 4, >= 8; default 12
      for hex20, 24 for hex8: ``MESH_DEFAULTS``).
    element_length: maximum axial element size [m] (default 25 mm hex20,
      12.5 mm hex8); every interval between key planes is divided evenly.
    ring_size: maximum radial element size [m] of the rings and the
      transition band (default: the circumferential element size on the
      largest radius, 2 pi r_max / n_circ).
    core_ratio: half-width of the core square / smallest ring radius (0.55).

    Node sets per seat: "<seat>" (outer-surface nodes in the plane z_center),
    "<seat>:surface" (outer-surface nodes with z_min <= z <= z_max; at a step
    plane both corner circles count), "<seat>:plane" (all nodes at z_center).
    """
    if not isinstance(shaft, ShaftGeometry):
        raise ValueError(f"shaft must be a fem.geometry.ShaftGeometry, got {type(shaft).__name__}")
    d_circ, d_len, _ = MESH_DEFAULTS.get(element_type, (16, 0.025, None))
    n_circ = d_circ if n_circ is None else n_circ
    element_length = d_len if element_length is None else element_length
    _check_options(element_type, n_circ, element_length, ring_size, core_ratio)
    order = 2 if element_type == "hex20" else 1
    tol = 1e-9 * max(s.outer_diameter for s in shaft.segments)
    radii = _ring_radii(shaft, tol)
    h = ring_size if ring_size is not None else 2 * math.pi * radii[-1] / n_circ
    points2, cells, bands = _section(radii, n_circ, order, h, core_ratio)
    z_el = _z_levels(shaft, element_length, 1e-9 * shaft.length)
    n_lz = len(z_el) - 1
    z_lat = z_el if order == 1 else np.concatenate([np.column_stack([z_el[:-1], 0.5 * (z_el[:-1] + z_el[1:])]).ravel(), z_el[-1:]])
    n2 = len(points2)
    conn = _hex_connectivity(cells, n_lz, order, n2)
    # keep cells inside the local section of each z layer
    zm = 0.5 * (z_el[:-1] + z_el[1:])
    bounds = np.array(shaft.segment_bounds)
    iseg = np.clip(np.searchsorted(bounds, zm) - 1, 0, len(shaft.segments) - 1)
    ro = np.array([s.outer_diameter / 2 for s in shaft.segments])[iseg]
    ri = np.array([s.inner_diameter / 2 for s in shaft.segments])[iseg]
    keep = (bands[None, :, 0] >= ri[:, None] - tol) & (bands[None, :, 1] <= ro[:, None] + tol)
    conn = conn[keep.ravel()]
    used, inv = np.unique(conn, return_inverse=True)
    conn = inv.reshape(conn.shape)
    nodes = np.column_stack([points2[used % n2], z_lat[used // n2]])
    return SolidMesh(nodes, conn, element_type, _seat_sets(shaft, nodes, 1e-7 * radii[-1]))
