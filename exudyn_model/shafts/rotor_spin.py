"""Rotor shafts whose gyroscopic and rotating-damping terms follow the measured spin.

A rotor shaft (shafts.rotor, Eq. 1 there) has D = beta K + Omega G and
K_eff = K - beta Omega K J, linear in the spin Omega, built at the steady spin Omega_0.
For a run-up (system.run_up) :func:`follow_rotor_spin` registers one per-step update
(mbs.stepping.StepUpdater) per rotor shaft: it reads the spin of the shaft's first seat
node at the start of the step and, when it differs from the spin the matrices hold by more
than ``tolerance`` (relative), writes D and K_eff at the measured spin
(``SetObjectParameter`` of the shaft's ObjectGenericODE2). Piecewise-constant in the spin,
so the per-step cost is one comparison and the Jacobian stays valid between updates;
the error against the exact Omega(t) G is at most tolerance x the gyroscopic term.
"""
from __future__ import annotations

import numpy as np

from exudyn_model.mbs.stepping import SpinReader, step_updater


class RotorSpinUpdate:
    """The per-step update of one rotor shaft (module docstring); ``log``: (t [s], Omega [rad/s])
    of every rewrite."""

    def __init__(self, mbs, body, tolerance: float):
        if not tolerance > 0:
            raise ValueError(f"spin tolerance must be > 0 (relative), got {tolerance!r}")
        terms = getattr(body, "spin_terms", None)
        if terms is None:
            raise ValueError(f"shaft {body.name!r} ({body.kind}) has no spin-dependent terms: rotor shafts only")
        self.body, self.terms, self.tolerance = body, terms, tolerance
        self.omega = terms["omega"]
        self.reader = SpinReader(mbs, body.frame_node)
        self.log = []

    def set_spin(self, mbs, omega: float) -> None:
        """Write D and K_eff of the shaft at spin `omega` [rad/s]."""
        t = self.terms
        mbs.SetObjectParameter(self.body.body, "dampingMatrix", np.asarray(t["D0"] + omega * t["D1"]))
        mbs.SetObjectParameter(self.body.body, "stiffnessMatrix", np.asarray(t["K0"] + omega * t["K1"]))
        self.omega = omega

    def __call__(self, mbs, t_end, h):
        if h <= 0:
            return
        _, w = self.reader.angle_rate(mbs)
        if abs(w - self.omega) > self.tolerance * max(abs(self.omega), 1e-12):
            self.set_spin(mbs, w)
            self.log.append((t_end - h, w))


def follow_rotor_spin(mbs, bodies, shaft_damping: float, tolerance: float = 0.01) -> list[RotorSpinUpdate]:
    """Register a :class:`RotorSpinUpdate` for every rotor shaft among `bodies` (ShaftBody).
    shaft_damping: the beta [s] the shafts were built with (checked against their terms)."""
    out = []
    for b in bodies:
        if b.kind != "rotor":
            continue
        u = RotorSpinUpdate(mbs, b, tolerance)
        if not np.allclose(u.terms["D0"], shaft_damping * u.terms["K0"]):
            raise ValueError(f"shaft {b.name!r}: its damping was not built with beta = {shaft_damping:g} s")
        step_updater(mbs).add(u)
        out.append(u)
    return out
