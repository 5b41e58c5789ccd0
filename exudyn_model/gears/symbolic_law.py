"""The force laws of a gear mesh's flanks as Exudyn symbolic (C++) expressions of per-step variables.

The per-step part of the law (k, e, de/dt of exudyn_model.gears.law at the predicted end-of-step
pinion angle, the Fourier sums) is evaluated once per step in Python; the part that depends on
the flank approach is evaluated by Exudyn in C++ in every Newton iteration::

    drive flank:  F = max(k R(p) + c R'(p) p', 0),  p = delta - e,        p' = delta' - de/dt
    coast flank:  the same with p = delta_c - (b - e),  p' = delta_c' + de/dt
    linear law (Eq. 9, and the static preload): F = k (delta - e) + c (delta' - de/dt)

k, e and de/dt enter as the named symbolic variables of :class:`MeshVariables` (three writes per
step, shared by both flanks) instead of spring parameters (six writes per step with a coast
flank). Measured (docs/performance.md, "rotor hot path"): this is not faster than the parameter
path of method "step", which therefore stays the train's; and the whole law in C++, Fourier
sums included, is slower still: Exudyn evaluates a symbolic expression as a tree without
common subexpressions, so the 32-harmonic stiffness and the mesh phase inside it are
re-evaluated in every use and every Newton iteration (ODE2RHS 2.5x).
"""
from __future__ import annotations

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from exudyn_model.gears.law import MeshLaw


def _real(x):
    return exu.symbolic.Real(float(x))


class MeshVariables:
    """k [N/m], e [m] and de/dt [m/s] of one mesh as named symbolic variables
    (``exudyn.symbolic.Real``), the expressions the flank laws use."""

    def __init__(self, tag: str, k: float, e: float, e_rate: float) -> None:
        esym = exu.symbolic
        self.k = esym.Real(f"{tag}_k", float(k))
        self.e = esym.Real(f"{tag}_e", float(e))
        self.e_rate = esym.Real(f"{tag}_e_rate", float(e_rate))

    def set(self, k: float, e: float, e_rate: float) -> None:
        self.k.SetValue(k)
        self.e.SetValue(e)
        self.e_rate.SetValue(e_rate)

    def values(self) -> tuple[float, float, float]:
        return self.k.Evaluate(), self.e.Evaluate(), self.e_rate.Evaluate()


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

