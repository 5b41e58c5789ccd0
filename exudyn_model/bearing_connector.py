"""Ball-bearing bushing connector between a shaft seat and the ground
(paper Eq. 8 and 10, Fig. 11-2).

Force law (paper Eq. 10 without the neutral part's mass, which the paper
introduces only to carry ADAMS' planar joint)::

    F_i = r(phi) * (k_ii u_i + c_ii du_i/dt),   i = x, y (radial), z (axial)
    M_j = r(phi) * (k_t th_j + c_t dth_j/dt),   j = x, y (tilt, optional)
    r(phi) = 1 + sum_n a_n cos(n phi + psi_n)   (ball-pass ripple, Fig. 10)

``u`` is the seat displacement relative to the ground point (global axes:
the shaft spins, the bearing stiffness does not), ``th_x, th_y`` the tilt of
the seat axis. The ripple phase is ``phi = 2 pi f_bp t`` (given ball-pass
frequency) or ``phi = order * theta_shaft`` (given ball-pass order and the
shaft's spin node, so the ripple follows speed fluctuations); the ripple
scales stiffness and damping alike (paper Fig. 10: both vary with the same
tendency). It is updated once per time step (``StepUpdater``) at the
predicted end-of-step phase; the Newton iterations stay in C++.

Exudyn realisation: ``ObjectConnectorCartesianSpringDamper`` with the
ground marker first (global axes; any position or rigid seat marker). Tilt
(optional): two extra Cartesian spring-dampers at points on the shaft axis
at -+ arm from the seat (``tilt_split``) - wrap-free, and since points on the
spin axis have no spin velocity, the damping acts on the tilt rate only.
(A RigidBodySpringDamper with the ground marker first gives the right tilt
stiffness, but its damping acts on the angular velocity, whose x, y
components are w_spin * tilt for a tilted spinning shaft: a spurious
cross-coupled torque c_t w tilt, measured 1.3 % of the load at 2000 r/min;
therefore not used.) Rigid supports (paper Fig. 16 b): ``ObjectJointSpherical``
with ``constrainedAxes = [1, 1, locating]`` (ideal constraint; the tilt stays
free like in a ball bearing). See docs/connectors.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
import numbers

import numpy as np

from exudyn_model.connectors import SpinReader, step_updater


def _nonneg(name, v):
    if isinstance(v, bool) or not (isinstance(v, numbers.Real) and math.isfinite(v) and v >= 0):
        raise ValueError(f"BearingLaw.{name} must be a finite number >= 0, got {v!r}")


@dataclass(frozen=True)
class BearingLaw:
    """Stiffness/damping law of a ball bearing (global axes, shaft axis = z).

    kxx, kyy: radial stiffness [N/m], > 0 (may be 0 only if rigid).
    cxx, cyy: radial damping [N s/m], >= 0.
    locating: True for a locating (axially fixed) bearing.
    kzz, czz: axial stiffness [N/m] and damping [N s/m]; kzz > 0 required for
        a flexible locating bearing, kzz = czz = 0 for a non-locating one.
    tilt_stiffness, tilt_damping: [N m/rad], [N m s/rad] about x and y,
        >= 0; > 0 needs tilt_markers in add_bearing.
    ripple_amplitudes, ripple_phases: relative amplitudes a_n [-] and phases
        psi_n [rad] of harmonic n of the ball-pass phase; 1 - sum|a_n| > 0.
    ball_pass_frequency: f_bp [Hz] >= 0 (time-based ripple) or
    ball_pass_order: cycles per shaft revolution [-] >= 0 (angle-based;
        needs spin_node in add_bearing); exactly one > 0 if there is ripple.
    rigid: ideal support (constraint) instead of springs (paper Fig. 16 b).
    stiffness_matrix, damping_matrix: optional full 6x6 global matrices of
        Eq. 8 (exudyn_model.bearing_bushing.eq8_global) [N/m, N/rad, N m/rad]
        and [N s/m, N s/rad, N m s/rad]; then add_bearing builds a
        RigidBodySpringDamper bushing on a rigid seat marker, the diagonal
        must repeat kxx, kyy, kzz (and cxx, cyy, czz) and tilt_stiffness,
        tilt_damping stay 0 (the matrix carries the tilt).
    """

    kxx: float
    kyy: float
    cxx: float = 0.0
    cyy: float = 0.0
    locating: bool = False
    kzz: float = 0.0
    czz: float = 0.0
    tilt_stiffness: float = 0.0
    tilt_damping: float = 0.0
    ripple_amplitudes: tuple = ()
    ripple_phases: tuple = ()
    ball_pass_frequency: float = 0.0
    ball_pass_order: float = 0.0
    rigid: bool = False
    stiffness_matrix: tuple = ()
    damping_matrix: tuple = ()

    def __post_init__(self):
        for name in ("kxx", "kyy", "cxx", "cyy", "kzz", "czz", "tilt_stiffness", "tilt_damping",
                     "ball_pass_frequency", "ball_pass_order"):
            _nonneg(name, getattr(self, name))
        for name in ("locating", "rigid"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"BearingLaw.{name} must be True or False, got {getattr(self, name)!r}")
        if not self.rigid:
            for name in ("kxx", "kyy"):
                if getattr(self, name) <= 0:
                    raise ValueError(f"BearingLaw.{name} must be > 0 N/m for a flexible bearing")
            if self.locating and self.kzz <= 0:
                raise ValueError("BearingLaw.kzz must be > 0 N/m for a flexible locating bearing")
        if not self.locating and (self.kzz > 0 or self.czz > 0):
            raise ValueError("BearingLaw.kzz and czz must be 0 for a non-locating bearing "
                             "(set locating=True for axial stiffness)")
        a = np.asarray(self.ripple_amplitudes, float).ravel()
        p = np.asarray(self.ripple_phases, float).ravel()
        if p.size and p.size != a.size:
            raise ValueError("BearingLaw.ripple_phases must have as many entries as "
                             "ripple_amplitudes (or be empty = zero phases)")
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(p))):
            raise ValueError("BearingLaw.ripple_amplitudes/ripple_phases must be finite")
        if np.sum(np.abs(a)) >= 1.0:
            raise ValueError("BearingLaw.ripple_amplitudes: sum of |a_n| must be < 1 "
                             "(stiffness must stay positive)")
        object.__setattr__(self, "ripple_amplitudes", tuple(float(x) for x in a))
        object.__setattr__(self, "ripple_phases", tuple(float(x) for x in p) or (0.0,) * a.size)
        if self.has_ripple:
            if (self.ball_pass_frequency > 0) == (self.ball_pass_order > 0):
                raise ValueError("BearingLaw: with ripple_amplitudes give exactly one of "
                                 "ball_pass_frequency [Hz] > 0 or ball_pass_order [-] > 0")
        if self.rigid and self.has_ripple:
            raise ValueError("BearingLaw: a rigid bearing cannot have a stiffness ripple")
        if len(self.stiffness_matrix) or len(self.damping_matrix):
            self._check_matrices()

    def _check_matrices(self):
        from exudyn_model.bearing_bushing import check_matrix

        if self.rigid or self.tilt_stiffness > 0 or self.tilt_damping > 0:
            raise ValueError("BearingLaw: stiffness_matrix/damping_matrix exclude rigid=True and the scalar "
                             "tilt_stiffness/tilt_damping (the matrix carries the tilt)")
        K = check_matrix("stiffness_matrix", self.stiffness_matrix, positive=True)
        C = check_matrix("damping_matrix", self.damping_matrix if len(self.damping_matrix) else np.zeros((6, 6)),
                         positive=False)
        for i, (k, c) in enumerate((("kxx", "cxx"), ("kyy", "cyy"), ("kzz", "czz"))):
            for name, m in ((k, K), (c, C)):
                if not math.isclose(m[i, i], getattr(self, name), rel_tol=1e-12, abs_tol=0.0):
                    raise ValueError(f"BearingLaw: the matrix diagonal [{i}, {i}] = {m[i, i]!r} must equal "
                                     f"{name} = {getattr(self, name)!r}")
        object.__setattr__(self, "stiffness_matrix", tuple(map(tuple, K)))
        object.__setattr__(self, "damping_matrix", tuple(map(tuple, C)))

    @property
    def has_matrix(self) -> bool:
        return len(self.stiffness_matrix) > 0

    @property
    def has_ripple(self) -> bool:
        return any(a != 0.0 for a in self.ripple_amplitudes)

    def stiffness_vector(self):
        """[kxx, kyy, kzz, k_t, k_t, 0] [N/m, N m/rad] (no ripple)."""
        return np.array([self.kxx, self.kyy, self.kzz, self.tilt_stiffness, self.tilt_stiffness, 0.0])

    def damping_vector(self):
        """[cxx, cyy, czz, c_t, c_t, 0] [N s/m, N m s/rad] (no ripple)."""
        return np.array([self.cxx, self.cyy, self.czz, self.tilt_damping, self.tilt_damping, 0.0])


def ripple_factor(law: BearingLaw, phase):
    """r(phi) = 1 + sum_n a_n cos(n phi + psi_n) [-] (vectorized in phase)."""
    ph = np.asarray(phase, float)
    r = np.ones_like(ph)
    for n, (a, p) in enumerate(zip(law.ripple_amplitudes, law.ripple_phases), start=1):
        r = r + a * np.cos(n * ph + p)
    return r


def ball_pass_order_outer(n_balls, ball_diameter, pitch_diameter, contact_angle):
    """Ball-pass order of the outer race (stationary outer ring, rotating
    inner ring): BPFO / f_shaft = z/2 (1 - D cos(alpha)/d_m) [-] (Harris &
    Kotzalas, Rolling Bearing Analysis, 5th ed., Ch. 8). The load-zone
    stiffness varies at this order."""
    if n_balls < 1 or ball_diameter <= 0 or pitch_diameter <= ball_diameter:
        raise ValueError("ball_pass_order_outer: n_balls >= 1 and 0 < ball_diameter < "
                         "pitch_diameter [m] required")
    return 0.5 * n_balls * (1.0 - ball_diameter * math.cos(contact_angle) / pitch_diameter)


@dataclass
class Bearing:
    """Handle of a bearing built by add_bearing (not a parameter set).

    kind: 'cartesian' (one CartesianSpringDamper), 'tilt' (centre + two axial
    points, see add_bearing) or 'rigid' (JointSpherical); objects: connector
    object numbers (centre first); ground_markers: matching ground markers;
    sensors: force sensors (add_bearing_sensor).
    """

    law: BearingLaw
    kind: str
    objects: list
    ground_markers: list
    seat_marker: int
    sensors: list = field(default_factory=list)

    @property
    def obj(self):
        """The (centre) connector object."""
        return self.objects[0]


def _ref_position(mbs, marker):
    import exudyn as exu

    return np.asarray(mbs.GetMarkerOutput(marker, exu.OutputVariableType.Position,
                                          configuration=exu.ConfigurationType.Reference), float)


def tilt_split(law: BearingLaw, arm):
    """Spring vectors (centre, each axial point) [N/m] and damper vectors
    [N s/m] for the two-point tilt model: points at +-arm [m] on the axis get
    k_p = k_t / (2 arm^2) (c_p likewise) in x and y, the centre keeps
    k_ii - 2 k_p (may be negative; the 3-spring set has exactly the radial
    stiffness k_ii and the tilt stiffness 2 k_p arm^2 = k_t, no coupling)."""
    if not arm > 0:
        raise ValueError(f"tilt_split: arm must be > 0 m, got {arm!r}")
    kp = law.tilt_stiffness / (2.0 * arm * arm)
    cp = law.tilt_damping / (2.0 * arm * arm)
    kc = np.array([law.kxx - 2 * kp, law.kyy - 2 * kp, law.kzz])
    cc = np.array([law.cxx - 2 * cp, law.cyy - 2 * cp, law.czz])
    return kc, cc, np.array([kp, kp, 0.0]), np.array([cp, cp, 0.0])


def add_bearing(mbs, seat_marker, law: BearingLaw, ground_position=None, spin_node=None,
                tilt_markers=None):
    """Add a ball-bearing bushing (or ideal support) between ``seat_marker``
    (position or rigid marker of the shaft seat; rigid for a law with
    stiffness_matrix, see exudyn_model.bearing_bushing) and the ground.

    ground_position: global point [m] of the bearing centre; default: the
    seat marker's reference position (zero force in the reference state).
    spin_node: rigid-body node of the shaft (or of a gear on it) whose spin
    sets the ripple phase; required for an angle-based ripple
    (law.ball_pass_order > 0). tilt_markers: (m_minus, m_plus) position
    markers on the shaft axis at the seat centre -+ arm*e_z, required when
    law.tilt_stiffness or tilt_damping > 0 (two-point tilt model, see
    tilt_split; points on the spin axis see no spin velocity, so the tilt
    damping acts on the tilt rate only). Returns a :class:`Bearing` handle.
    """
    from exudyn.itemInterface import (ObjectGround, MarkerBodyPosition,
                                      ObjectConnectorCartesianSpringDamper, ObjectJointSpherical,
                                      VObjectGround, VObjectJointSpherical,
                                      VObjectConnectorCartesianSpringDamper)

    p0 = _ref_position(mbs, seat_marker) if ground_position is None else \
        np.asarray(ground_position, float).ravel()
    if p0.size != 3 or not np.all(np.isfinite(p0)):
        raise ValueError("add_bearing: ground_position must be a finite 3-vector [m]")
    if law.ball_pass_order > 0 and law.has_ripple and spin_node is None:
        raise ValueError("add_bearing: an angle-based ripple (ball_pass_order > 0) needs spin_node")
    tilt = law.tilt_stiffness > 0 or law.tilt_damping > 0

    def ground_marker(p):
        og = mbs.AddObject(ObjectGround(referencePosition=[float(x) for x in p],
                                        visualization=VObjectGround(show=False)))
        return mbs.AddMarker(MarkerBodyPosition(bodyNumber=og))

    def spring(mg, mk, k, c):
        return mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            markerNumbers=[mg, mk], stiffness=[float(x) for x in k], damping=[float(x) for x in c],
            visualization=VObjectConnectorCartesianSpringDamper(show=False)))

    mg = ground_marker(p0)
    if law.has_matrix:
        from exudyn_model.bearing_bushing import add_bushing

        return add_bushing(mbs, seat_marker, law, p0, spin_node)
    if law.rigid:
        obj = mbs.AddObject(ObjectJointSpherical(markerNumbers=[mg, seat_marker],
                                                 constrainedAxes=[1, 1, int(law.locating)],
                                                 visualization=VObjectJointSpherical(show=False)))
        return Bearing(law, "rigid", [obj], [mg], seat_marker)
    if not tilt:
        K, D = law.stiffness_vector()[:3], law.damping_vector()[:3]
        b = Bearing(law, "cartesian", [spring(mg, seat_marker, K, D)], [mg], seat_marker)
        springs = [(K, D)]
    else:
        if tilt_markers is None or len(tilt_markers) != 2:
            raise ValueError("add_bearing: tilt_stiffness/tilt_damping > 0 need tilt_markers = "
                             "(m_minus, m_plus), position markers on the shaft axis at the seat "
                             "centre -+ arm along z")
        pm, pp = (_ref_position(mbs, m) for m in tilt_markers)
        ps = _ref_position(mbs, seat_marker)
        arm = 0.5 * float(np.linalg.norm(pp - pm))
        d = (pp - pm) / max(2 * arm, 1e-300)
        if arm <= 0 or abs(d[2]) < 1 - 1e-9 or d[2] < 0 or \
                np.linalg.norm(0.5 * (pm + pp) - ps) > 1e-9 + 1e-6 * arm:
            raise ValueError("add_bearing: tilt_markers must lie on the shaft axis (global z) "
                             "symmetrically about the seat marker, m_minus at -z, m_plus at +z")
        kc, cc, kp, cp = tilt_split(law, arm)
        objs, gms = [spring(mg, seat_marker, kc, cc)], [mg]
        for m, p in zip(tilt_markers, (pm, pp)):
            gm = ground_marker(p0 + (p - ps))
            objs.append(spring(gm, m, kp, cp))
            gms.append(gm)
        b = Bearing(law, "tilt", objs, gms, seat_marker)
        springs = [(kc, cc), (kp, cp), (kp, cp)]
    if law.has_ripple:
        upd = _BearingStepUpdate(mbs, b, springs, spin_node)
        upd.apply(mbs, upd.phase0(mbs))
        step_updater(mbs).add(upd)
    return b


class _BearingStepUpdate:
    """Per-step ripple update of stiffness and damping at the predicted
    end-of-step ball-pass phase."""

    def __init__(self, mbs, bearing: Bearing, springs, spin_node):
        law = bearing.law
        self.items = [(o, [float(x) for x in k], [float(x) for x in c])
                      for o, (k, c) in zip(bearing.objects, springs)]
        self.harm = list(enumerate(zip(law.ripple_amplitudes, law.ripple_phases), start=1))
        self.f_bp, self.order = law.ball_pass_frequency, law.ball_pass_order
        self.reader = SpinReader(mbs, spin_node) if self.order > 0 else None

    def phase0(self, mbs):
        """Ripple phase of the initial configuration (from node parameters,
        works before Assemble)."""
        if self.reader is None:
            return 0.0
        if self.reader.is_rxyz:
            d = mbs.GetNode(self.reader.node)
            return self.order * float(d["referenceCoordinates"][5] + d["initialCoordinates"][5])
        return self.order * self.reader.initial_angle()

    def refresh(self, mbs, configuration):
        """Set the parameters for the state of ``configuration`` (no prediction)."""
        if self.reader is None:
            self.apply(mbs, 2.0 * math.pi * self.f_bp * mbs.systemData.GetTime(configuration))
        else:
            self.apply(mbs, self.order * self.reader.angle_rate(mbs, configuration)[0])

    def factor(self, phase) -> float:
        """r(phi) of the law's ripple harmonics."""
        r = 1.0
        for n, (a, p) in self.harm:
            r += a * math.cos(n * phase + p)
        return r

    def apply(self, mbs, phase):
        r = self.factor(phase)
        for o, k, c in self.items:
            mbs.SetObjectParameter(o, "stiffness", [r * k[0], r * k[1], r * k[2]])
            mbs.SetObjectParameter(o, "damping", [r * c[0], r * c[1], r * c[2]])

    def __call__(self, mbs, t, h):
        if self.reader is None:
            phase = 2.0 * math.pi * self.f_bp * t
        else:
            th, w = self.reader.angle_rate(mbs)
            dth = h * w
            if abs(self.order * dth) > 0.5 * math.pi:  # not a resolved time step (static solve)
                dth = 0.0
            phase = self.order * (th + dth)
        self.apply(mbs, phase)


def add_bearing_sensor(mbs, bearing: Bearing, store=True):
    """Add force sensors (global x, y, z [N]) for all connectors of the
    bearing; read them with support_force (which sums them and fixes the
    sign). Returns the list of sensor numbers."""
    import exudyn as exu
    from exudyn.itemInterface import SensorObject

    OV = exu.OutputVariableType
    ov = _force_output(bearing)
    bearing.sensors = [mbs.AddSensor(SensorObject(objectNumber=o, outputVariableType=ov, storeInternal=store))
                       for o in bearing.objects]
    return bearing.sensors


def _force_output(bearing: Bearing):
    # the RigidBodySpringDamper bushing has its ground marker (global axes) first: local = global
    import exudyn as exu

    OV = exu.OutputVariableType
    return OV.ForceLocal if bearing.kind == "bushing" else OV.Force


# sign that turns the raw Force output into the load the shaft exerts on the
# bearing (measured, tests/test_connectors.py::test_bearing_static_deflection):
# CartesianSpringDamper and RigidBodySpringDamper report k (p_seat - p_ground),
# JointSpherical the reaction on the seat.
_SENSOR_SIGN = {"cartesian": 1.0, "tilt": 1.0, "rigid": -1.0, "bushing": 1.0}


def support_force(mbs, bearing: Bearing):
    """Stored bearing force history [t, Fx, Fy, Fz] [s, N]: the load the shaft
    seat exerts on the bearing/ground, in global axes (the support reaction on
    the shaft is its negative)."""
    if not bearing.sensors:
        raise ValueError("support_force: call add_bearing_sensor before the simulation")
    d = [np.asarray(mbs.GetSensorStoredData(s), float) for s in bearing.sensors]
    out = d[0][:, :4].copy()
    out[:, 1:] = _SENSOR_SIGN[bearing.kind] * sum(x[:, 1:4] for x in d)
    return out


def support_force_now(mbs, bearing: Bearing):
    """Current bearing load [Fx, Fy, Fz] [N] (same convention as
    support_force; e.g. after a static solve)."""
    ov = _force_output(bearing)
    f = sum(np.asarray(mbs.GetObjectOutput(o, ov), float)[:3] for o in bearing.objects)
    return _SENSOR_SIGN[bearing.kind] * f
