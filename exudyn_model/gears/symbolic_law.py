"""The force laws of a gear mesh's flanks as Exudyn symbolic (C++) expressions of per-step variables.

The per-step part of the law (k, e, de/dt of exudyn_model.gears.law at the predicted end-of-step
pinion angle, the Fourier sums) is evaluated once per step in Python; the part that depends on
the flank approach is evaluated by Exudyn in C++ in every Newton iteration::

    drive flank:  F = max(k R(p) + c R'(p) p', 0),  p = delta - e,        p' = delta' - de/dt
    coast flank:  the same with p = delta_c - (b - e),  p' = delta_c' + de/dt
    linear law (Eq. 9, and the static preload): F = k (delta - e) + c (delta' - de/dt)

k, e and de/dt enter as the named symbolic vector of :class:`MeshVariables` (one write per step,
shared by both flanks; :class:`MeshGroup` computes them for all meshes of a system in one call),
not as spring parameters (one write per parameter and flank). Why not the whole law, Fourier
sums included, in C++: Exudyn evaluates a symbolic expression as a tree without common subexpressions, so the 32-harmonic stiffness and the mesh
phase inside it are re-evaluated in every use and every Newton iteration; measured 2.5x slower
in ODE2RHS than the per-step Python (docs/performance.md, "rotor hot path").
"""
from __future__ import annotations

import math

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
import numpy as np

from exudyn_model.gears.law import MeshLaw


def _real(x):
    return exu.symbolic.Real(float(x))


class MeshVariables:
    """k [N/m], e [m] and de/dt [m/s] of one mesh as one named symbolic vector
    (``exudyn.symbolic.Vector``, one write per step: a third of the cost of three scalar
    writes); ``k``, ``e``, ``e_rate`` are its entries as expressions."""

    def __init__(self, tag: str, k: float, e: float, e_rate: float) -> None:
        self.vector = exu.symbolic.Vector(f"{tag}_k_e_rate", [float(k), float(e), float(e_rate)])
        self.k, self.e, self.e_rate = self.vector[0], self.vector[1], self.vector[2]

    def set(self, k: float, e: float, e_rate: float) -> None:
        self.vector.SetVector([k, e, e_rate])

    def values(self) -> tuple[float, float, float]:
        k, e, e_rate = self.vector.Evaluate()
        return float(k), float(e), float(e_rate)


def flank_expr(k, c, w: float, p, pd):
    """One flank's contact force max(k R(p) + c R'(p) p', 0) (law.flank_force) as an expression
    (k, c: numbers or expressions; w [m] a number)."""
    esym = exu.symbolic
    zero, one = _real(0.0), _real(1.0)
    if w <= 0:  # plain Kelvin-Voigt contact
        return esym.IfThenElse(p > zero, esym.max(k * p + c * pd, zero), zero)
    q = p + _real(w)
    inside = esym.IfThenElse(p > _real(-w), one, zero)  # 1 inside the rounded zone or beyond
    full = p >= _real(w)
    R = esym.IfThenElse(full, p, inside * q * q * _real(0.25 / w))
    dR = esym.IfThenElse(full, one, inside * q * _real(0.5 / w))
    return esym.max(k * R + c * dR * pd, zero)


FLANKS = ("drive", "coast", "linear")


def mesh_force_function(mbs, spring, law: MeshLaw, variables: MeshVariables, flank: str = "drive"):
    """The symbolic springForceUserFunction of `spring` (a CoordinateSpringDamperExt whose
    displacement is the flank approach) for `flank`: "drive", "coast" (across the backlash b) or
    "linear" (Eq. 9), with k, e, de/dt from `variables`. Returns the recorded function (keep it
    alive with the system)."""
    if flank not in FLANKS:
        raise ValueError(f"mesh_force_function: flank must be one of {FLANKS}, got {flank!r}")
    c, w, b = _real(law.damping), law.contact_smoothing, law.backlash
    k, e, e_t = variables.k, variables.e, variables.e_rate

    def uf(mbs, t, itemNumber, u, v, k_, d_, off_, voff_, fd, fs, ed, fv, fz):
        if flank == "linear":
            return k * (u - e) + c * (v - e_t)
        if flank == "drive":
            return flank_expr(k, c, w, u - e, v - e_t)
        return flank_expr(k, c, w, u - (_real(b) - e), v + e_t)

    return CreateSymbolicUserFunction(mbs, uf, "springForceUserFunction", spring)


GROUP_KEY = "_gearsMeshGroup"


class MeshGroup:
    """The per-step k, e, de/dt of every 'symbolic' mesh of a system in one call, vectorized
    over the meshes and harmonics, from the StepUpdater's one state read::

        th1 = s (theta_ref + q5),  w1 = s q5',  x = z1 (th1 + dth1)   (dth1 = h w1, or 0 beyond
        a quarter mesh cycle: law._prediction),  k = k0 + sum_n a_n cos(n x) + b_n sin(n x),
        e = e_r sin(x + phi),  de/dt = e_r z1 w1 cos(x + phi)

    then one symbolic-vector write per mesh. The same numbers as the meshes' own per-step
    update (which stays for refreshes): numpy's cos(n x) instead of the angle-addition
    recurrence, round-off. `updater`: the system's StepUpdater (its start-of-step state)."""

    def __init__(self, updater) -> None:
        self.updater = updater
        self.items: list = []  # (update, variables): the meshes' own per-step updates
        self._arrays = None

    def add(self, update, variables) -> None:
        self.items.append((update, variables))
        self._arrays = None

    def _build(self, mbs):
        n_h = max([len(u.harm) for u, _ in self.items] + [1])
        A, B = np.zeros((len(self.items), n_h)), np.zeros((len(self.items), n_h))
        for i, (u, _) in enumerate(self.items):
            for n, (a, b) in enumerate(u.harm):
                A[i, n], B[i, n] = a, b
        idx = np.array([mbs.GetNodeODE2Index(u.reader.node) + 5 for u, _ in self.items])
        ref = np.array([float(mbs.GetNode(u.reader.node)["referenceCoordinates"][5]) for u, _ in self.items])
        col = np.array([[getattr(u, k) for u, _ in self.items] for k in ("sense", "z", "k0", "er", "phi")])
        self._arrays = idx, ref, col, A, B, np.arange(1, n_h + 1, dtype=float)

    def __call__(self, mbs, t, h):
        state = self.updater.start_of_step_state(mbs)
        if state is None:
            for u, _ in self.items:
                u(mbs, t, h)
            return
        if self._arrays is None:
            self._build(mbs)
        idx, ref, (sense, z, k0, er, phi), A, B, n = self._arrays
        q, q_t = state
        th, w = sense * (ref + q[idx]), sense * q_t[idx]
        d = h * w
        x = z * (th + np.where(np.abs(z * d) <= 0.5 * math.pi, d, 0.0))
        nx = x[:, None] * n
        k = k0 + np.sum(A * np.cos(nx) + B * np.sin(nx), axis=1)
        e, e_t = er * np.sin(x + phi), er * z * w * np.cos(x + phi)
        for (_, var), values in zip(self.items, np.column_stack([k, e, e_t]).tolist()):
            var.vector.SetVector(values)

    def refresh(self, mbs, configuration):
        for u, _ in self.items:
            u.refresh(mbs, configuration)
