"""What every bearing model shares: the handle, the ball-pass ripple update, the force sensors.

A bearing model (exudyn_model.bearings.connector) puts its Exudyn connectors between a shaft
seat and the ground and returns a :class:`Bearing` handle. The handle carries the Exudyn output
variable of its connectors' force and the sign that turns that output into the load the shaft
seat exerts on the bearing (global axes, N): :func:`support_force` reads it with one convention
for every model.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import MarkerBodyPosition, ObjectGround, SensorObject, VObjectGround
import numpy as np

from exudyn_model.bearings.law import BearingLaw
from exudyn_model.mbs.stepping import SpinReader, keep_alive, step_updater


@dataclass
class Bearing:
    """Handle of a bearing built by a bearing model (not a parameter set).

    kind: the model's name ('cartesian', 'tilt', 'rigid', 'bushing'); objects:
    connector object numbers (centre first); ground_markers: matching ground
    markers; force_output: the Exudyn OutputVariableType name of the connectors'
    force; force_sign: factor that turns the summed force output of a dynamic
    run into the load on the bearing; static_force_sign: the same after a static
    solve, where it differs for joints (Exudyn's static solver returns joint
    multipliers with the opposite sign; None: as force_sign); sensors: force
    sensors (add_bearing_sensor).
    """

    law: BearingLaw
    kind: str
    objects: list
    ground_markers: list
    seat_marker: int
    force_output: str = "Force"
    force_sign: float = 1.0
    static_force_sign: float | None = None
    sensors: list = field(default_factory=list)
    ripple: object = None  # the per-step RippleUpdate, the SymbolicRipple that replaced it, or None

    @property
    def obj(self):
        """The (centre) connector object."""
        return self.objects[0]


def reference_position(mbs, marker) -> np.ndarray:
    """Global reference position [m] of a marker."""
    return np.asarray(mbs.GetMarkerOutput(marker, exu.OutputVariableType.Position,
                                          configuration=exu.ConfigurationType.Reference), float)


def ground_marker(mbs, position) -> int:
    """A position marker on a new (hidden) ground object at `position` [m]."""
    og = mbs.AddObject(ObjectGround(referencePosition=[float(x) for x in position],
                                    visualization=VObjectGround(show=False)))
    return mbs.AddMarker(MarkerBodyPosition(bodyNumber=og))


# the ripple update holds r(phi) over several time steps, evaluated at the hold's middle, while the highest
# harmonic's phase moves by at most RIPPLE_HOLD_PHASE [rad] from there (at most RIPPLE_MAX_HOLD steps): the
# default train at 2000 r/min holds 4 steps (40 us, 1/117 of the ball-pass period); the bearing forces stay
# within 0.3 % of their fluctuation of a per-step update, the mesh forces within 0.003 % of their RMS
# (docs/performance.md, "Rotor hot path, round 2"; halving h changes the bearing forces by 12 %)
RIPPLE_HOLD_PHASE = 0.05
RIPPLE_MAX_HOLD = 8


class RippleUpdate:
    """Ripple update of a bearing's stiffness and damping at the predicted ball-pass phase (law in
    exudyn_model.bearings.law): once per time step in a static solve or a refresh; in a time integration
    held over n steps (n from RIPPLE_HOLD_PHASE and the phase rate, 1 <= n <= RIPPLE_MAX_HOLD) and
    evaluated at the middle of the hold (the midpoint rule: its error in the mean force is second order)."""

    def __init__(self, mbs, bearing: Bearing, springs, spin_node):
        law = bearing.law
        self.items = [(o, [float(x) for x in k], [float(x) for x in c])
                      for o, (k, c) in zip(bearing.objects, springs)]
        self.harm = list(enumerate(zip(law.ripple_amplitudes, law.ripple_phases), start=1))
        self.f_bp, self.order = law.ball_pass_frequency, law.ball_pass_order
        self.reader = SpinReader(mbs, spin_node) if self.order > 0 else None
        self.n_max = max(1, len(self.harm))
        self.hold_left = 0  # steps of the current hold still to come
        self.hold_steps = 1  # length of the last hold (for tests and reports)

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
        self.hold_left = 0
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
        self.write(mbs, self.factor(phase))

    def write(self, mbs, r: float) -> None:
        """Scale the springs' stiffness and damping by r."""
        for o, k, c in self.items:
            mbs.SetObjectParameter(o, "stiffness", [r * k[0], r * k[1], r * k[2]])
            mbs.SetObjectParameter(o, "damping", [r * c[0], r * c[1], r * c[2]])

    def hold(self, h: float, rate: float) -> int:
        """Steps to hold r at the phase rate `rate` [rad/s] and step h [s] (module constants)."""
        step = abs(rate) * h * self.n_max
        if step <= 0:
            return RIPPLE_MAX_HOLD
        return max(1, min(RIPPLE_MAX_HOLD, int(1 + 2 * RIPPLE_HOLD_PHASE / step)))

    def __call__(self, mbs, t, h):
        if self.hold_left > 0:
            self.hold_left -= 1
            return
        if self.reader is None:
            rate = 2.0 * math.pi * self.f_bp
            th0 = 2.0 * math.pi * self.f_bp * (t - h)  # phase at the start of the step
        else:
            th, w = self.reader.angle_rate(mbs)
            rate, th0 = self.order * w, self.order * th
        if h <= 0 or abs(rate * h) > 0.5 * math.pi:  # not a resolved time step (a static solve)
            self.apply(mbs, th0 if self.reader is not None else 2.0 * math.pi * self.f_bp * t)
            return
        n = self.hold(h, rate)
        self.hold_steps, self.hold_left = n, n - 1
        self.apply(mbs, th0 + rate * h * (1 + 0.5 * (n - 1)))  # the end times of the n steps: their middle


class SymbolicRipple(RippleUpdate):
    """:class:`RippleUpdate` whose factor r(phi) goes to C++ as one symbolic variable: each
    Cartesian spring-damper of the bearing gets the symbolic springForceUserFunction

        F_i = r (k_i (d_i - offset_i) + c_i v_i)

    (k, c nominal, kept in the spring's parameters), and the per-step update writes r once
    (same phase as RippleUpdate) instead of stiffness and damping of every spring. Measured
    slower than RippleUpdate in the train (docs/performance.md, "rotor hot path": the symbolic
    spring law costs more in the Newton iterations than the parameter writes it saves); kept as
    the tested C++ form of the law (system.build.LAW_METHOD = "symbolic")."""

    def __init__(self, mbs, bearing: Bearing, update: RippleUpdate):
        self.__dict__.update(update.__dict__)
        self.r = exu.symbolic.Real(f"ripple{int(bearing.obj)}_r", 1.0)
        self.functions = []
        for o, k, c in self.items:
            mbs.SetObjectParameter(o, "stiffness", list(k))
            mbs.SetObjectParameter(o, "damping", list(c))
            f = CreateSymbolicUserFunction(mbs, self._function(k, c), "springForceUserFunction", o)
            mbs.SetObjectParameter(o, "springForceUserFunction", f)
            keep_alive(mbs, f)
            self.functions.append(f)
        self.apply(mbs, self.phase0(mbs))

    def _function(self, k, c):
        esym, r = exu.symbolic, self.r

        def uf(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            return [r * (esym.Real(k[i]) * (displacement[i] - offset[i]) + esym.Real(c[i]) * velocity[i])
                    for i in range(3)]

        return uf

    def write(self, mbs, r: float) -> None:
        self.r.SetValue(r)


def symbolic_ripple(mbs, bearing: Bearing) -> bool:
    """Replace the bearing's per-step ripple update (a :class:`RippleUpdate` on Cartesian
    spring-dampers) by a :class:`SymbolicRipple`; returns False (and changes nothing) for a
    bearing without one, or with another update (the 6x6 matrix bushing's)."""
    upd = bearing.ripple
    if type(upd) is not RippleUpdate or any(
            mbs.GetObject(o)["objectType"] != "ConnectorCartesianSpringDamper" for o in bearing.objects):
        return False
    updater = step_updater(mbs)
    updater.remove(upd)
    bearing.ripple = SymbolicRipple(mbs, bearing, upd)
    updater.add(bearing.ripple)
    return True


def add_bearing_sensor(mbs, bearing: Bearing, store=True):
    """Add force sensors (global x, y, z [N]) for all connectors of the
    bearing; read them with support_force (which sums them and fixes the
    sign). Returns the list of sensor numbers."""
    ov = getattr(exu.OutputVariableType, bearing.force_output)
    bearing.sensors = [mbs.AddSensor(SensorObject(objectNumber=o, outputVariableType=ov, storeInternal=store))
                       for o in bearing.objects]
    return bearing.sensors


def support_force(mbs, bearing: Bearing):
    """Stored bearing force history [t, Fx, Fy, Fz] [s, N]: the load the shaft
    seat exerts on the bearing/ground, in global axes (the support reaction on
    the shaft is its negative)."""
    if not bearing.sensors:
        raise ValueError("support_force: call add_bearing_sensor before the simulation")
    d = [np.asarray(mbs.GetSensorStoredData(s), float) for s in bearing.sensors]
    out = d[0][:, :4].copy()
    out[:, 1:] = bearing.force_sign * sum(x[:, 1:4] for x in d)
    return out


def support_force_now(mbs, bearing: Bearing, static: bool = False):
    """Current bearing load [Fx, Fy, Fz] [N] (same convention as
    support_force); static=True after a static solve (SolveStatic)."""
    ov = getattr(exu.OutputVariableType, bearing.force_output)
    f = sum(np.asarray(mbs.GetObjectOutput(o, ov), float)[:3] for o in bearing.objects)
    sign = bearing.static_force_sign if static and bearing.static_force_sign is not None else bearing.force_sign
    return sign * f
