"""The full-FE part of a modal report, computed once and then loaded from the cache.

A report (``fem.modal_report``) solves four large eigenproblems of the unreduced body (free-free;
free-free with RBE2 interfaces; on bearing springs; on rigid bearings) and one static problem
(reference interface clamped, a radial force on a seat's RBE2 master). For the crankshaft
(174k DOF) that is minutes; everything else in the report (the Craig-Bampton modes, pairing,
MAC, Campbell, figures) takes seconds. These results depend only on the mesh (nodes, elements),
the material, the interface node sets, the supports and the report settings, so they are
stored in the reduction cache (``fem.cache``, kind "modal") under a key of exactly these
inputs and ``MODAL_CACHE_VERSION`` (bump it when the solvers below change their results).
The Craig-Bampton side is never cached here: a changed reduction is always re-analysed.
"""
from __future__ import annotations

import json
from typing import Callable, Mapping, Sequence

import numpy as np

from fem import cache
from fem.modal import free_modes, supported_modes
from fem.modal_supports import SeatSupport, n_rigid_modes, support_matrices
from fem.reduction import rbe2_constraint_basis
from fem.sparse_solve import factorize

MODAL_CACHE_VERSION = 1
FULL_CASES = ("free", "rbe2", "springs", "fixed")
TITLES = {"free": "free-free modes", "rbe2": "free-free modes with RBE2 interfaces",
          "springs": "modes on bearing springs", "fixed": "modes on rigid bearings"}


def covering(solve, n0: int, f_max: float, n_limit: int):
    """Call solve(n) with n doubled until the highest frequency exceeds 1.2 f_max."""
    n = n0
    while True:
        res = solve(n)
        if res.frequencies[-1] > 1.2 * f_max or n >= n_limit:
            return res
        n = min(2 * n, n_limit)


def static_master_displacement(K, nodes, interfaces, seat: str, force: float) -> np.ndarray:
    """(6,) master displacements [m, rad] of interface `seat` of the full FE model with RBE2
    interfaces, the first interface clamped, under the radial force F_x = `force` [N] on the
    seat's master (sparse direct solve)."""
    names = [n for n, _ in interfaces]
    j = names.index(seat)
    T = rbe2_constraint_basis(nodes, interfaces)
    n_free = T.shape[1] - 6 * len(names)
    keep = np.setdiff1d(np.arange(T.shape[1]), n_free + np.arange(6))
    Kt = (T.T @ K @ T).tocsc()[keep][:, keep]
    f = np.zeros(keep.size)
    master = np.searchsorted(keep, n_free + 6 * j + np.arange(6))
    f[master[0]] = force
    return np.asarray(factorize(Kt.tocsc(), symmetric_mode=True)(f))[master]


def full_fe_key(mesh, material, interfaces: Sequence[tuple[str, np.ndarray]], supports: Sequence[SeatSupport],
                settings, seat: str | None) -> str:
    """Cache key of the full-FE results: mesh content, material, interface node sets,
    supports, the settings that change them (f_max, n_modes, static force) and the seat."""
    return cache.cache_key("modal-full-fe", MODAL_CACHE_VERSION, mesh.element_type, mesh.nodes, mesh.elements,
                           material, [[n, np.asarray(i, dtype=np.int64)] for n, i in interfaces], list(supports),
                           settings.f_max, settings.n_modes, settings.static_force, seat)


def full_fe_results(K, M, nodes, interfaces, supports, settings, seat: str | None, step: Callable,
                    key: str | None = None) -> tuple[dict[str, tuple], np.ndarray | None, bool]:
    """({case: (frequencies [Hz], shapes (3N, n), n_rigid)} for FULL_CASES, the static master
    displacements (or None without a seat), from_cache). `step(label, fn)` runs and times a
    step; `key` (full_fe_key) loads / stores the results, None computes them uncached."""
    if key is not None:
        hit = cache.load("modal", key)
        if hit is not None:
            cases = {c: (hit[f"{c}_f"], hit[f"{c}_X"], int(hit[f"{c}_rigid"])) for c in FULL_CASES}
            return cases, (hit["static"] if "static" in hit else None), True
    limit = max(settings.n_modes, K.shape[0] // 3 - 8)
    f_max, n0 = settings.f_max, settings.n_modes
    cases = {}
    r = step(TITLES["free"], lambda: covering(lambda n: free_modes(K, M, n), n0, f_max, limit))
    cases["free"] = (r.frequencies, r.shapes, 0)
    T = rbe2_constraint_basis(nodes, interfaces)
    Kt, Mt = (T.T @ K @ T).tocsr(), (T.T @ M @ T).tocsr()
    r = step(TITLES["rbe2"], lambda: covering(lambda n: free_modes(Kt, Mt, n), n0, f_max, limit))
    cases["rbe2"] = (r.frequencies, T @ r.shapes, 0)
    nr = n_rigid_modes(nodes, interfaces, supports)
    for c, sup in (("springs", supports), ("fixed", tuple(s.rigid() for s in supports))):
        Ks, Tc = support_matrices(K.shape[0], interfaces, sup)
        Kc, Mc = (Tc.T @ (K + Ks) @ Tc).tocsr(), (Tc.T @ M @ Tc).tocsr()
        r = step(TITLES[c], lambda: covering(lambda n: supported_modes(Kc, Mc, n, [], n_rigid=nr), n0, f_max, limit))
        cases[c] = (r.frequencies, Tc @ r.shapes, nr)
    static = None
    if seat is not None:
        static = step("static check (full FE)",
                      lambda: static_master_displacement(K, nodes, interfaces, seat, settings.static_force))
    if key is not None:
        arrays: Mapping[str, np.ndarray] = {
            **{f"{c}_f": np.asarray(f) for c, (f, _, _) in cases.items()},
            **{f"{c}_X": np.asarray(X) for c, (_, X, _) in cases.items()},
            **{f"{c}_rigid": np.asarray(nrig) for c, (_, _, nrig) in cases.items()},
            "info": np.asarray(json.dumps({"version": MODAL_CACHE_VERSION, "seat": seat}))}
        if static is not None:
            arrays = {**arrays, "static": np.asarray(static)}
        cache.store("modal", key, arrays)
    return cases, static, False
