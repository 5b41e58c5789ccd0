"""Engine drives of the power train: one interface, three drives.

* :class:`AnalyticDrive` - the analytic engine torque (paper Eq. 1 as a Fourier series in
  half orders of the crank angle, physics.engine_orders) on the input shaft's coupling seat;
* :class:`TwoStageDrive` - the same torque path with the multibody engine's flange-torque
  series (exudyn_model.engine.coupling, the paper's "engine fluctuant excitation is
  equivalently taken to the input gear");
* :class:`CoupledDrive` - the multibody engine in the train's own system behind the flexible
  coupling (exudyn_model.engine.coupled).

In every drive the engine's rotating inertia (crankshaft, flywheel, the rods' rotating
share and the cycle mean of the reciprocating masses; engine.inertia) sits behind the train
file's flexible [coupling] (docs/system_model.md). The torque drives carry a PI governor on the engine speed (:class:`EngineAndGovernor`),
evaluated at the predicted end-of-step angle like the mesh law. ``ModelOptions``
(engine_model, coupling) names the drive; :func:`engine_drive` is the only place that
reads those strings. ``add`` returns an :class:`EngineHandle` (``TrainModel.engine``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import exudyn as exu
from exudyn.itemInterface import LoadTorqueVector, SensorNode, SensorObject
import numpy as np

from exudyn_model.config import parts as tp
from exudyn_model.engine.coupled import add_coupled_engine
from exudyn_model.engine.coupling import EngineTorqueSeries, two_stage_series
from exudyn_model.engine.flexible_coupling import coupling_load, coupling_torque
from exudyn_model.engine.inertia import add_engine_body, engine_inertia
from exudyn_model.mbs.stepping import SpinReader, step_updater
from exudyn_model.physics.engine_orders import torque_fourier
from exudyn_model.physics.fourier_table import FourierTable
from exudyn_model.physics.indicator import default_indicator

# the analytic drives' engine body as a constant-mass ObjectGenericODE2 with rotor shafts
# (engine.inertia.add_engine_body); False: a rigid body, as before
CONSTANT_MASS_ENGINE = True


@dataclass
class EngineHandle:
    """What a drive put into the system. drive: its name; governor: the per-step object
    (``static`` switched on during the static preload; ``log_t``, ``log_T``: the torque it
    applied [s, N m]; ``load``: its Exudyn load); series: (T0 [N m], cos, sin) of the torque
    series ((0, [], []) for the coupled engine); meta: JSON-able description; body: the
    engine's bodies (engine.inertia.EngineBody, or engine.coupled.CoupledEngine)."""

    drive: str
    governor: object
    series: tuple
    meta: dict = field(default_factory=dict)
    body: object = None


class EngineAndGovernor:
    """Per-step engine torque T(theta) (Eq. 1 Fourier series in the crank angle theta, the
    engine body's actual angle) plus a PI speed governor on the engine speed, both applied to
    the engine body. Gains: k_p = J_eq / governor_time, k_i = k_p / governor_integral_time,
    J_eq = engine inertia + train inertia reflected to the input (the inertia the governor
    moves). log_t / log_T: the coupling torque into the input shaft (``engine:torque``) at the
    start of each step; log_force: the coupling's load (``coupling:F*``) then; log_applied:
    the torque applied to the engine body."""

    def __init__(self, load, reader, series, sense, J_eq, speed, governor_time, governor_integral_time,
                 coupling, engine_marker):
        self.load, self.reader, self.coupling, self.engine_marker = load, reader, coupling, engine_marker
        self.t0, self.a, self.b = series
        self.torque_of = FourierTable(self.t0, self.a, self.b)  # T at the phase theta / 2 of the half orders
        self.sense = sense
        self.w0 = speed
        self.J_eq = J_eq
        self.kp = J_eq / governor_time
        self.ki = self.kp / governor_integral_time
        self.integral = 0.0
        self.t_last = 0.0
        self.static = False  # True during the static preload: apply the mean torque T0 only
        # run-up (system.run_up): `ramp` (config.speed_ramp.SpeedRamp) makes the speed reference w(t) and adds
        # the feed-forward torque J_eq dw/dt; `inertia_series` (T0, a, b): the reciprocating-inertia part of
        # the series at the speed w0, rescaled by (w / w0)^2 at the actual speed w
        self.ramp = None
        self._inertia_series, self._inertia_of = None, None
        self._log_t, self._log_T, self.log_applied, self._log_force = [], [], [], []

    @property
    def log_t(self) -> list:
        return self._log_t

    @property
    def log_T(self) -> list:
        return self._log_T

    @property
    def log_force(self) -> list:
        return self._log_force

    @property
    def inertia_series(self):
        """(T0, a, b) of the reciprocating-inertia part of the series at the speed w0, or None."""
        return self._inertia_series

    @inertia_series.setter
    def inertia_series(self, series) -> None:
        self._inertia_series = series
        self._inertia_of = None if series is None else FourierTable(*series)

    def engine_torque(self, theta, w=None):
        """T(theta) [N m] of the series at crank angle theta [rad] (Eq. 1 in half orders, evaluated by a
        physics.fourier_table.FourierTable at the phase theta / 2); with ``inertia_series`` set and the
        crank speed w [rad/s] given, its inertia part scaled to w (T_inertia ~ w^2, paper Eq. 1)."""
        T = self.torque_of(0.5 * theta)
        if self._inertia_of is not None and w is not None:
            T += ((w / self.w0) ** 2 - 1.0) * self._inertia_of(0.5 * theta)
        return T

    def reference(self, t):
        """(speed reference [rad/s], feed-forward torque [N m]) at time t [s]: (w0, 0) without a ramp."""
        if self.ramp is None:
            return self.w0, 0.0
        return self.ramp.speed(t), self.J_eq * self.ramp.acceleration(t)

    def governor(self, mbs, t_end, h):
        """(theta, w, governor torque [N m], dynamic): the crank angle where the series is evaluated
        (the predicted end-of-step angle theta + h w in a resolved time step, else the start
        angle), the crank speed w [rad/s] and T_ff - k_p (w - w_ref) - k_i int (w - w_ref) dt
        (rectangle rule over the steps; w_ref = w0 and T_ff = 0 without a ramp, see `reference`)."""
        th, w = self.reader.angle_rate(mbs)
        th, w = self.sense * th, self.sense * w
        dynamic = 0 < h and abs(h * w) < 1.0
        w_ref, T_ff = self.reference(t_end)
        if dynamic:
            th += h * w
            err = w - w_ref
            self.integral += err * (t_end - self.t_last)
            self.t_last = t_end
        else:
            err = w - w_ref
        return th, w, T_ff - self.kp * err - self.ki * self.integral, dynamic

    def __call__(self, mbs, t_end, h):
        if self.static:
            mbs.SetLoadParameter(self.load, "loadVector", [0.0, 0.0, self.sense * self.t0])
            return
        th, w, g, dynamic = self.governor(mbs, t_end, h)
        T = self.engine_torque(th, w) + g
        mbs.SetLoadParameter(self.load, "loadVector", [0.0, 0.0, self.sense * T])
        if dynamic:
            self.log(mbs, t_end - h)
        self.log_applied.append(T)

    def log(self, mbs, t):
        """Record the coupling torque and load of the start-of-step state (time t)."""
        self._log_t.append(t)
        self._log_T.append(coupling_torque(mbs, self.coupling, self.sense))
        self._log_force.append(coupling_load(mbs, self.coupling, self.engine_marker))


class SensorLogGovernor(EngineAndGovernor):
    """:class:`EngineAndGovernor` whose coupling torque and load (log_t, log_T, log_force) come
    from three sensors (the coupling's TorqueLocal and ForceLocal, the engine body's rotation) at
    the output times instead of three output reads at the start of every step: the same states
    (a step's start is the previous step's end), hence the same values at the output times, and
    the per-step Python is the torque series and one load write."""

    def __init__(self, mbs, *args, **kwargs):
        super().__init__(*args, **kwargs)
        OV = exu.OutputVariableType
        self._mbs = mbs
        self.sensors = [mbs.AddSensor(SensorObject(objectNumber=self.coupling, outputVariableType=ov,
                                                   storeInternal=True)) for ov in (OV.TorqueLocal, OV.ForceLocal)]
        self.sensors.append(mbs.AddSensor(SensorNode(nodeNumber=self.reader.node,  # the engine marker's frame
                                                     outputVariableType=OV.RotationMatrix, storeInternal=True)))

    def log(self, mbs, t):
        pass

    def _stored(self, i: int) -> np.ndarray:
        width = 4 if i < 2 else 10
        try:
            d = np.array(self._mbs.GetSensorStoredData(self.sensors[i]), dtype=float, copy=True)
        except Exception:  # nothing stored yet (before a solve)
            return np.zeros((0, width))
        return d if d.ndim == 2 and d.shape[1] == width else np.zeros((0, width))

    @property
    def log_t(self) -> list:
        return self._stored(0)[:, 0].tolist()

    @property
    def log_T(self) -> list:
        return (-self.sense * self._stored(0)[:, 3]).tolist()

    @property
    def log_force(self) -> np.ndarray:
        F, A = self._stored(1)[:, 1:4], self._stored(2)[:, 1:10].reshape(-1, 3, 3)
        return np.einsum("nij,nj->ni", A, F) if len(F) == len(A) else np.zeros((0, 3))


class EngineDrive(Protocol):
    """One way of driving the train's input: the engine's rotating inertia behind the train
    file's flexible [coupling] on the input shaft's coupling seat `seat` (rigid marker
    `seat_marker`), and its torque. J_train: the train's inertia reflected to the input
    [kg m^2]; sense: +1 if the input turns about +z."""

    name: str

    def add(self, model, mbs, seat: str, seat_marker: int, J_train: float, sense: int,
            precomputed=None, say=None) -> EngineHandle: ...


class AnalyticDrive:
    """Eq. 1 series of the analytic engine (or its mean T0 with options.engine = "average")."""

    name = "analytic"

    def series(self, model, precomputed=None):
        o = model.options
        if o.engine == "average":
            return model.op.engine_torque, np.zeros(0), np.zeros(0)
        return torque_fourier(tp.engine_params(model.train), default_indicator(), o.n_engine_orders)

    def add(self, model, mbs, seat, seat_marker, J_train, sense, precomputed=None, say=None):
        """A rigid engine body of the engine's inertia (engine.inertia) joined to the seat by the
        coupling; the torque series and the governor act on it."""
        series = self.series(model, precomputed)
        o, train = model.options, model.train
        shaft_in = train.shafts[0]
        # with rotor shafts (gears folded in) every body then has a constant mass matrix
        body = add_engine_body(mbs, shaft_in.seat_position(seat), model.op.shaft_speeds[shaft_in.name],
                               engine_inertia(train), seat_marker, train.coupling,
                               constant_mass=CONSTANT_MASS_ENGINE and o.shafts == "rotor")
        load = mbs.AddLoad(LoadTorqueVector(markerNumber=body.marker, loadVector=[0.0, 0.0, sense * series[0]]))
        ctrl = SensorLogGovernor(mbs, load, SpinReader(mbs, body.node), series, sense, J_train + body.inertia.total,
                                 model.op.engine_speed, o.governor_time, o.governor_integral_time,
                                 coupling=body.coupling, engine_marker=body.marker)
        step_updater(mbs).add(ctrl)
        meta = {**body.meta, "J_eq_kgm2": float(ctrl.J_eq), "coupling_params_SI": vars(train.coupling).copy(),
                **self.meta(series, precomputed)}
        return EngineHandle(self.name, ctrl, series, meta, body)

    def meta(self, series, precomputed) -> dict:
        return {}


class TwoStageDrive(AnalyticDrive):
    """The multibody engine's flange-torque series (`precomputed` EngineTorqueSeries, else the
    engine is run alone here); only its mean with options.engine = "average"."""

    name = "two-stage"

    def series(self, model, precomputed=None):
        o = model.options
        s = precomputed
        if s is None:
            s = two_stage_series(model.train, o.crankshaft, o.n_engine_orders, gravity=o.gravity)
        elif not isinstance(s, EngineTorqueSeries):
            raise ValueError(f"engine_series must be an EngineTorqueSeries, got {type(s).__name__}")
        elif s.crankshaft != o.crankshaft:
            raise ValueError(f"engine_series was computed with the {s.crankshaft} crankshaft, options say "
                             f"{o.crankshaft!r}")
        t0, a, b = s.as_tuple()
        if o.engine == "average":
            return t0, np.zeros(0), np.zeros(0)
        n = o.n_engine_orders
        return t0, a[:n], b[:n]

    def meta(self, series, precomputed) -> dict:
        out = {"series_mean_torque_Nm": float(series[0])}
        if isinstance(precomputed, EngineTorqueSeries):
            out.update(series_drive=precomputed.drive, series_cycle_s=list(precomputed.cycle),
                       series_rel_rms_error=precomputed.rel_rms_error)
        return out


class CoupledDrive:
    """The multibody engine in the train's system behind the flexible coupling."""

    name = "coupled"

    def add(self, model, mbs, seat, seat_marker, J_train, sense, precomputed=None, say=None):
        ce = add_coupled_engine(model, mbs, seat, seat_marker, J_train, sense, progress=say)
        return EngineHandle(self.name, ce.governor, (0.0, np.zeros(0), np.zeros(0)), dict(ce.meta), ce)


DRIVES = {"analytic": AnalyticDrive, "two-stage": TwoStageDrive, "coupled": CoupledDrive}


def engine_drive(options) -> EngineDrive:
    """The drive that ModelOptions (engine_model, coupling) name."""
    return DRIVES["analytic" if options.engine_model == "analytic" else options.coupling]()
