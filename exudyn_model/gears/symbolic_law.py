"""The gear-mesh law of exudyn_model.gears.law as Exudyn symbolic (C++) expressions.

The same equations as the Python law (the reference, exudyn_model.gears.law), written with
``exudyn.symbolic`` so that Exudyn evaluates them in C++ inside the spring's
``springForceUserFunction``, in every Newton iteration, with no Python in the step::

    x = z1 (th1 + dth1)            (dth1 = h w1, or 0 if |z1 h w1| > pi/2: law._prediction)
    k = k0 + sum_n a_n cos(n x) + b_n sin(n x)
    e = e_r sin(x + phi),   de/dt = e_r z1 w1 cos(x + phi)
    drive flank:  F = max(k R(p) + c R'(p) p', 0),  p = delta - e,        p' = delta' - de/dt
    coast flank:  the same with p = delta_c - (b - e),  p' = delta_c' + de/dt
    linear law (Eq. 9, and the static preload): F = k (delta - e) + c (delta' - de/dt)

th1, w1 (pinion roll angle and speed: spin times drive sense) and h w1 are the pinion node's
:class:`exudyn_model.mbs.stepping.SpinVariables`, set once per step at the start-of-step state,
so x is the predicted end-of-step mesh phase, exactly as in the per-step parameter path
(gears.mesh, method "step"). The sums use cos(n x) directly where the Python path uses the
angle-addition recurrence (law._k_scalar): the two agree to round-off (tests/connectors).
"""
from __future__ import annotations

import math

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from exudyn_model.gears.law import MeshLaw, _harmonics


def _real(x):
    return exu.symbolic.Real(float(x))


def mesh_phase(law: MeshLaw, sense: int, spin):
    """(x, w1): the predicted mesh phase z1 (th1 + dth1) [rad] and the pinion roll speed [rad/s] as
    expressions of the pinion's SpinVariables `spin` (drive sense `sense` = +-1)."""
    esym = exu.symbolic
    z, s = law.z_pinion, float(sense)
    th = _real(s) * spin.theta
    d = _real(s) * spin.increment
    d = esym.IfThenElse(esym.abs(_real(z) * d) <= _real(0.5 * math.pi), d, _real(0.0))
    return _real(z) * (th + d), _real(s) * spin.omega


def mesh_stiffness_expr(law: MeshLaw, x):
    """k(x) [N/m] = k0 + sum a_n cos(n x) + b_n sin(n x) (law.mesh_stiffness with x = z1 th1)."""
    esym = exu.symbolic
    k = _real(law.k0)
    for n, (a, b) in enumerate(_harmonics(law), start=1):
        arg = _real(n) * x
        if a:
            k = k + _real(a) * esym.cos(arg)
        if b:
            k = k + _real(b) * esym.sin(arg)
    return k


def mesh_error_expr(law: MeshLaw, x, w):
    """(e, de/dt) [m, m/s] (law.mesh_error, law.mesh_error_rate) at phase x, pinion speed w."""
    esym = exu.symbolic
    if law.error_amplitude <= 0:
        return _real(0.0), _real(0.0)
    arg = x + _real(law.error_phase)
    return _real(law.error_amplitude) * esym.sin(arg), _real(law.error_amplitude * law.z_pinion) * w * esym.cos(arg)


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


def mesh_force_function(mbs, spring, law: MeshLaw, sense: int, spin, flank: str = "drive"):
    """The symbolic springForceUserFunction of `spring` (a CoordinateSpringDamperExt whose
    displacement is the flank approach) for `flank`: "drive", "coast" (across the backlash) or
    "linear" (Eq. 9). Returns the recorded function (keep it alive with the system)."""
    if flank not in FLANKS:
        raise ValueError(f"mesh_force_function: flank must be one of {FLANKS}, got {flank!r}")
    c, w, b = _real(law.damping), law.contact_smoothing, law.backlash

    def uf(mbs, t, itemNumber, u, v, k_, d_, off_, voff_, fd, fs, ed, fv, fz):
        x, om = mesh_phase(law, sense, spin)
        k = mesh_stiffness_expr(law, x)
        e, e_t = mesh_error_expr(law, x, om)
        if flank == "linear":
            return k * (u - e) + c * (v - e_t)
        if flank == "drive":
            return flank_expr(k, c, w, u - e, v - e_t)
        return flank_expr(k, c, w, u - (_real(b) - e), v + e_t)

    return CreateSymbolicUserFunction(mbs, uf, "springForceUserFunction", spring)
