"""A Newton start for Exudyn's generalized-alpha step from the extrapolated accelerations.

Exudyn starts every step's Newton iteration from zero accelerations (Arnold & Bruls 2007,
Multibody Syst. Dyn. 18, Algorithm 1: qdd_{n+1} := 0, the positions and velocities predicted from
the algorithmic accelerations alone; CSolverImplicitSecondOrderTimeInt::ComputeNewtonUpdate). The
first Newton correction is then the whole acceleration of the step, and any part of the system whose
stiffness differs from the once-per-run Jacobian's (the time-varying mesh stiffness, a separated
tooth pair) leaves a residual of (K - K_J) times that correction: a second iteration in most steps.

:class:`ExtrapolatedStart` moves the start to the extrapolated accelerations
qdd* = qdd_n + (h_n / h_{n-1}) (qdd_n - qdd_{n-1}) (qdd_n alone in the first step) before the first
residual, as one Newton increment of Exudyn's own update (same file)::

    qdd += qdd*,   q += c_q qdd*,   qd += c_v qdd*,
    c_q = h^2 beta (1 - alpha_f) / (1 - alpha_m),   c_v = h gamma (1 - alpha_f) / (1 - alpha_m)

with Exudyn's parameters of the spectral radius rho_inf (alpha_m = (2 rho - 1)/(rho + 1),
alpha_f = rho/(rho + 1), gamma = 1/2 + alpha_f - alpha_m, beta = (gamma + 1/2)^2 / 4; Chung &
Hulbert 1993, J. Appl. Mech. 60, 371). Newton then solves the same step equations from a closer
point: the converged step is the same to the Newton tolerance, with fewer iterations (measured in
docs/performance.md, "Rotor hot path, round 2"). The Lagrange multipliers keep Exudyn's zero start
(it sets the scale of the relative tolerance). Only for Exudyn's generalized-alpha without Newmark
and without Lie-group nodes (whose update differs); :func:`supports` says whether it applies.
"""
from __future__ import annotations

import exudyn as exu

# node types integrated by Exudyn's Lie-group update, whose Newton update differs from the one above
EXTRAPOLATE = True  # False: start from qdd_n itself
LIE_GROUP_NODE_TYPES = ("RigidBodyRotVecLG", "RigidBodyRotVecDataLG")


def alpha_parameters(spectral_radius: float) -> tuple[float, float, float, float]:
    """(alpha_m, alpha_f, gamma, beta) of Exudyn's generalized-alpha for rho_inf = spectral_radius."""
    rho = float(spectral_radius)
    alpha_m, alpha_f = (2 * rho - 1) / (rho + 1), rho / (rho + 1)
    gamma = 0.5 + alpha_f - alpha_m
    return alpha_m, alpha_f, gamma, 0.25 * (gamma + 0.5) ** 2


def supports(mbs, simulation_settings) -> bool:
    """True if the system's time integration is the one ExtrapolatedStart is written for."""
    ti = simulation_settings.timeIntegration
    if ti.generalizedAlpha.useNewmark:
        return False
    return not any(str(mbs.GetNode(i)["nodeType"]) in LIE_GROUP_NODE_TYPES for i in range(mbs.systemData.NumberOfNodes()))


class ExtrapolatedStart:
    """The PreNewtonResidualUserFunction of the module docstring for `spectral_radius` (rho_inf)."""

    def __init__(self, mbs, spectral_radius: float) -> None:
        am, af, gamma, beta = alpha_parameters(spectral_radius)
        self._cq, self._cv = beta * (1 - af) / (1 - am), gamma * (1 - af) / (1 - am)  # times h^2 and h
        self._sd = mbs.systemData
        self._t_start = None  # start time of the step the stored accelerations belong to
        self._acc = None  # qdd_n (start of the current step)
        self._acc_previous, self._h_previous = None, None
        self.steps = 0  # steps whose start was moved

    def __call__(self, mbs, t, newton_iteration, discontinuous_iteration) -> None:
        if newton_iteration != 0 or discontinuous_iteration != 0:
            return
        sd, C = self._sd, exu.ConfigurationType
        t_start = sd.GetTime(C.StartOfStep)
        h = t - t_start
        if h <= 0:
            return
        if t_start != self._t_start:  # a new step (a repeated step keeps its start accelerations)
            if self._acc is not None:
                self._acc_previous, self._h_previous = self._acc, self._step_h
            self._t_start, self._step_h = t_start, h
            self._acc = sd.GetODE2Coordinates_tt(C.StartOfStep)
        a = self._acc
        if EXTRAPOLATE and self._acc_previous is not None and self._h_previous and self._h_previous > 0:
            a = a + (h / self._h_previous) * (a - self._acc_previous)
        sd.SetODE2Coordinates(sd.GetODE2Coordinates(C.Current) + (self._cq * h * h) * a, C.Current)
        sd.SetODE2Coordinates_t(sd.GetODE2Coordinates_t(C.Current) + (self._cv * h) * a, C.Current)
        sd.SetODE2Coordinates_tt(a, C.Current)
        self.steps += 1
