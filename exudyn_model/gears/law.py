"""Gear-mesh force law (paper Eq. 5 and 9): parameters and pure functions.

    F = k(th1) * (delta - e(th1)) + c * (d(delta)/dt - de/dt)
    k(th1) = k0 + sum_n [a_n cos(n z1 th1) + b_n sin(n z1 th1)]
    e(th1) = e_r sin(z1 th1 + phi),  de/dt = e_r z1 w1 cos(z1 th1 + phi)

(Kahraman & Singh 1990, J. Sound Vib. 142(1), 49-75: the mesh as a
time-varying spring-damper in series with the static transmission error;
paper Eq. 5 with e0 = 0, the mesh period expressed through the pinion angle
so that stiffness and error follow speed fluctuations.) ``th1`` is the
pinion *roll angle*: its spin angle about +z times the drive sense, so it
grows while the pinion drives. ``delta`` is the approach of the flanks along
the line of action (compression positive); ``e > 0`` means missing flank
material (less force).

Contact law (``contact_loss=True``, the default of the train): each flank is
a one-sided Kelvin-Voigt contact of its penetration p (drive flank
p = delta - e; coast flank, across the normal backlash b, p = delta_c - (b - e)
with delta_c the approach along the mirrored line of action, = -delta on rigid
centres)::

    F(p, p') = max(k R(p) + c R'(p) p', 0)                  (>= 0, no tension)
    R(p) = 0 (p <= -w),  (p + w)^2 / (4 w) (|p| < w),  p (p >= w)

``w`` = ``contact_smoothing``: R is the ramp max(p, 0) rounded over +-w (C1),
R' its slope, so the damper acts only in contact and the force is continuous
when a flank engages (the plain Kelvin-Voigt law jumps by c p' at impact, and
then no Newton iterate satisfies the step equations: docs/gear_mesh.md,
section 9). For p >= w the law is exactly Eq. 9; the largest change is k w / 4
at p = 0. ``w = 0`` gives the plain (discontinuous) law. No Exudyn here; the
connector is in exudyn_model.gears.mesh. The Fourier convention matches
exudyn_model.physics.gear_stiffness.MeshStiffness.fourier.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
import numbers

import numpy as np

DEFAULT_CONTACT_SMOOTHING = 1e-6  # w [m]: half-width of the rounded contact ramp (docs/gear_mesh.md, section 9)


def _finite(name, value):
    if isinstance(value, bool) or not (isinstance(value, numbers.Real) and math.isfinite(value)):
        raise ValueError(f"{name} must be a finite number, got {value!r}")


@dataclass(frozen=True)
class MeshLaw:
    """Force law of one gear mesh.

    k0: mean mesh stiffness [N/m], > 0.
    z_pinion: tooth number z1 of the pinion (the gear whose angle sets the
        mesh phase), integer >= 1.
    cos_coeffs, sin_coeffs: stiffness harmonics a_n, b_n [N/m] of
        n*z1*theta1 (theta1: pinion roll angle [rad], see module docstring),
        n = 1, 2, ...; k(theta1) must stay > 0. Same convention as
        physics.gear_stiffness.MeshStiffness.fourier.
    error_amplitude: e_r [m], >= 0 (paper Eq. 5, e0 = 0).
    error_phase: phi [rad].
    damping: mesh damping c [N s/m], >= 0 (see damping_from_ratio).
    contact_loss: if True, the contact law of the module docstring: each flank
        pushes only (F >= 0), damping acts only in contact, the flanks
        separate; False: the linear law of Eq. 9 (it pulls when delta < e).
    backlash: normal backlash b [m] (along the line of action), >= 0: the
        coast flank engages for delta - e < -b (on the mirrored line of action
        in the connector); only with contact_loss; 0 = no coast flank (drive
        flank only, not zero backlash).
    contact_smoothing: w [m], >= 0: half-width of the rounded contact ramp
        (module docstring; 0 = plain Kelvin-Voigt contact, whose force jumps
        at impact). Only with contact_loss.
    time_varying: if False the stiffness is k0 (harmonics ignored); the mesh
        error is governed by error_amplitude alone.
    """

    k0: float
    z_pinion: int
    cos_coeffs: tuple = ()
    sin_coeffs: tuple = ()
    error_amplitude: float = 0.0
    error_phase: float = 0.0
    damping: float = 0.0
    contact_loss: bool = False
    backlash: float = 0.0
    time_varying: bool = True
    contact_smoothing: float = DEFAULT_CONTACT_SMOOTHING

    def __post_init__(self):
        _finite("MeshLaw.k0", self.k0)
        if self.k0 <= 0:
            raise ValueError(f"MeshLaw.k0 must be > 0 N/m, got {self.k0!r}")
        if isinstance(self.z_pinion, bool) or not isinstance(self.z_pinion, (int, np.integer)) \
                or self.z_pinion < 1:
            raise ValueError(f"MeshLaw.z_pinion must be an integer >= 1, got {self.z_pinion!r}")
        a = np.asarray(self.cos_coeffs, float).ravel()
        b = np.asarray(self.sin_coeffs, float).ravel()
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise ValueError("MeshLaw.cos_coeffs/sin_coeffs must be finite numbers [N/m]")
        object.__setattr__(self, "cos_coeffs", tuple(float(x) for x in a))
        object.__setattr__(self, "sin_coeffs", tuple(float(x) for x in b))
        if self.time_varying and (a.size or b.size):
            th = np.linspace(0.0, 2 * np.pi / self.z_pinion, 4096, endpoint=False)
            kmin = float(np.min(mesh_stiffness(self, th)))
            if kmin <= 0:
                raise ValueError("MeshLaw: k0 + harmonics (cos_coeffs, sin_coeffs) must stay > 0 "
                                 f"N/m over a mesh period; minimum is {kmin:.4g} N/m")
        for name in ("error_amplitude", "damping", "backlash", "contact_smoothing"):
            v = getattr(self, name)
            _finite(f"MeshLaw.{name}", v)
            if v < 0:
                raise ValueError(f"MeshLaw.{name} must be >= 0, got {v!r}")
        _finite("MeshLaw.error_phase", self.error_phase)
        for name in ("contact_loss", "time_varying"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"MeshLaw.{name} must be True or False, got {getattr(self, name)!r}")
        if self.backlash > 0 and not self.contact_loss:
            raise ValueError("MeshLaw.backlash > 0 requires contact_loss=True")
        if self.backlash > 0 and self.backlash <= 2 * self.contact_smoothing:
            raise ValueError(f"MeshLaw.backlash ({self.backlash!r} m) must exceed twice the contact_smoothing "
                             f"({self.contact_smoothing!r} m): the two flanks' rounded ramps would overlap")

    @property
    def needs_update(self) -> bool:
        """True if k or e depend on the pinion angle (per-step update needed)."""
        return bool((self.time_varying and any(self.cos_coeffs + self.sin_coeffs))
                    or self.error_amplitude > 0)


@dataclass(frozen=True)
class MeshGeometry:
    """Geometry of an external spur-gear mesh.

    base_radius_pinion, base_radius_gear: rb1, rb2 [m], > 0.
    pressure_angle: operating transverse pressure angle alpha_w [rad], in
        (0, pi/2); must satisfy a cos(alpha_w) = rb1 + rb2 for the centre
        distance a of the two gear nodes (checked in add_gear_mesh).
    drive_sense: +1 if the pinion drives turning positively about +z
        (contact on the flank that pushes in +z rotation), -1 otherwise.
    """

    base_radius_pinion: float
    base_radius_gear: float
    pressure_angle: float
    drive_sense: int = 1

    def __post_init__(self):
        for name in ("base_radius_pinion", "base_radius_gear"):
            v = getattr(self, name)
            _finite(f"MeshGeometry.{name}", v)
            if v <= 0:
                raise ValueError(f"MeshGeometry.{name} must be > 0 m, got {v!r}")
        _finite("MeshGeometry.pressure_angle", self.pressure_angle)
        if not (0.0 < self.pressure_angle < 0.5 * math.pi):
            raise ValueError("MeshGeometry.pressure_angle must be in (0, pi/2) rad, "
                             f"got {self.pressure_angle!r}")
        if self.drive_sense not in (1, -1):
            raise ValueError(f"MeshGeometry.drive_sense must be +1 or -1, got {self.drive_sense!r}")


def mesh_stiffness(law: MeshLaw, theta1):
    """k(theta1) [N/m] = k0 + sum a_n cos(n z1 theta1) + b_n sin(n z1 theta1)."""
    th = np.asarray(theta1, float)
    k = np.full_like(th, law.k0)
    if law.time_varying:
        for n, a in enumerate(law.cos_coeffs, start=1):
            k = k + a * np.cos(n * law.z_pinion * th)
        for n, b in enumerate(law.sin_coeffs, start=1):
            k = k + b * np.sin(n * law.z_pinion * th)
    return k


def mesh_error(law: MeshLaw, theta1):
    """e(theta1) [m] = e_r sin(z1 theta1 + phi) (paper Eq. 5 with e0 = 0 and
    the mesh period expressed through the pinion angle)."""
    th = np.asarray(theta1, float)
    return law.error_amplitude * np.sin(law.z_pinion * th + law.error_phase)


def mesh_error_rate(law: MeshLaw, theta1, omega1):
    """de/dt [m/s] = e_r z1 omega1 cos(z1 theta1 + phi)."""
    th = np.asarray(theta1, float)
    return law.error_amplitude * law.z_pinion * np.asarray(omega1, float) \
        * np.cos(law.z_pinion * th + law.error_phase)


def mesh_force(law: MeshLaw, delta, delta_dot, theta1, omega1):
    """Mesh force F [N] along the drive line of action for flank approach
    delta [m], its rate [m/s], pinion angle theta1 [rad] and speed omega1
    [rad/s], on rigid centres (coast-flank approach = -delta): with the contact
    law the drive-flank force minus the coast-flank force (module docstring);
    otherwise Eq. 9."""
    k = mesh_stiffness(law, theta1)
    g = np.asarray(delta, float) - mesh_error(law, theta1)
    gd = np.asarray(delta_dot, float) - mesh_error_rate(law, theta1, omega1)
    if not law.contact_loss:
        return k * g + law.damping * gd
    f = flank_force(k, law.damping, law.contact_smoothing, g, gd)
    if law.backlash > 0:
        f = f - flank_force(k, law.damping, law.contact_smoothing, -g - law.backlash, -gd)
    return f


def contact_ramp(p, w):
    """(R(p), R'(p)) of the rounded contact ramp (module docstring) for
    penetration p [m] and half-width w [m] >= 0 (w = 0: max(p, 0), step)."""
    p = np.asarray(p, float)
    if w <= 0:
        return np.maximum(p, 0.0), (p > 0).astype(float)
    q = np.clip(p + w, 0.0, 2 * w)
    R = np.where(p >= w, p, q * q / (4 * w))
    return R, q / (2 * w)


def contact_ramp_scalar(p: float, w: float) -> float:
    """R(p) of contact_ramp for a Python float (the per-step update)."""
    if w > 0:
        if p <= -w:
            return 0.0
        if p < w:
            q = p + w
            return q * q / (4 * w)
        return p
    return p if p > 0 else 0.0


def flank_force(k, c, w, p, p_dot):
    """One flank's contact force max(k R(p) + c R'(p) p', 0) [N] for stiffness
    k [N/m], damping c [N s/m], smoothing w [m], penetration p [m] and its
    rate [m/s] (vectorized; module docstring)."""
    R, dR = contact_ramp(p, w)
    return np.maximum(k * R + c * dR * np.asarray(p_dot, float), 0.0)


def flank_force_scalar(k, c, w, p, pd):
    """flank_force for Python floats (the per-iteration Python connector)."""
    if w > 0:
        if p <= -w:
            return 0.0
        if p < w:
            q = p + w
            return max(k * q * q / (4 * w) + c * q / (2 * w) * pd, 0.0)
    elif p <= 0:
        return 0.0
    return max(k * p + c * pd, 0.0)


def iso_min_backlash(centre_distance, module):
    """Minimum normal backlash j_bn,min [m] that ISO/TR 10064-2:1996
    recommends for industrial drives (ferrous gears in a ferrous housing):
    j_bn,min = 2/3 (0.06 + 0.0005 a + 0.03 m_n) mm with a and m_n in mm
    (0.31 mm for module 9 mm at a = 265 mm)."""
    if not (centre_distance > 0 and module > 0):
        raise ValueError("iso_min_backlash: centre_distance and module must be > 0 m")
    return 2.0 / 3.0 * (0.06 + 0.0005 * centre_distance * 1e3 + 0.03 * module * 1e3) * 1e-3


def damping_from_ratio(k, m_e, zeta):
    """Mesh damping c = 2 zeta sqrt(k m_e) [N s/m] for a damping ratio zeta
    (0.03-0.17 in the literature, Kahraman & Singh 1990)."""
    if k <= 0 or m_e <= 0 or zeta < 0:
        raise ValueError("damping_from_ratio: k > 0 N/m, m_e > 0 kg and zeta >= 0 required")
    return 2.0 * zeta * math.sqrt(k * m_e)


def _prediction(dtheta, cycles_per_rad):
    """Angle increment used for the end-of-step prediction: dtheta, unless it
    exceeds a quarter cycle of the law (then the 'step' is not a time step of
    a resolved dynamic run - e.g. a static solve, whose pre-step call passes
    the load-step size and the initial velocities - and the current angle is
    used)."""
    return dtheta if abs(cycles_per_rad * dtheta) <= 0.5 * math.pi else 0.0


def _harmonics(law: MeshLaw):
    """[(a_n, b_n), ...] for n = 1.. (empty if not time_varying)."""
    if not law.time_varying:
        return []
    a, b = list(law.cos_coeffs), list(law.sin_coeffs)
    m = max(len(a), len(b))
    return list(zip(a + [0.0] * (m - len(a)), b + [0.0] * (m - len(b))))


def _k_scalar(k0, harm, x):
    """k0 + sum a_n cos(n x) + b_n sin(n x) for a scalar x; cos/sin of n x by
    the angle-addition recurrence (two trig calls for any number of terms)."""
    if not harm:
        return k0
    c1, s1 = math.cos(x), math.sin(x)
    c, s = c1, s1
    k = k0
    for a, b in harm:
        k += a * c + b * s
        c, s = c * c1 - s * s1, s * c1 + c * s1
    return k
