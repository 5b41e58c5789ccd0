"""Engine torque, speed governor and road load of the power train.

The analytic engine (Eq. 1 as a Fourier series in the crank angle) or the
two-stage multibody engine's flange-torque series drives the input shaft's
coupling seat through a per-step update with a PI governor on the engine
speed (:class:`EngineAndGovernor`); the coupled multibody engine is added by
``exudyn_model.engine_coupling_coupled`` instead. The road load (rolling
resistance, ``operating_point``) acts in equal parts on the output shaft's
load seats.
"""
from __future__ import annotations

import numpy as np

from exudyn_model import train_physics as tp


def engine_series(train, options, op, precomputed=None):
    """(T0 [N m], cos, sin coefficients) of the engine torque in half orders of the crank angle."""
    if options.engine_model == "multibody":
        from exudyn_model.engine_coupling import engine_series as multibody_series

        return multibody_series(train, options, op, precomputed)
    from exudyn_model.excitation.engine_orders import torque_fourier
    from exudyn_model.excitation.indicator import default_indicator

    eng = tp.engine_params(train)
    if options.engine == "average":
        return op.engine_torque, np.zeros(0), np.zeros(0)
    t0, a, b = torque_fourier(eng, default_indicator(), options.n_engine_orders)
    return t0, a, b


class EngineAndGovernor:
    """Per-step engine torque T(theta) (Eq. 1 Fourier series in the crank
    angle, the input gear's actual angle) plus a PI speed governor on the
    engine speed; the road load is constant. Evaluated at the predicted
    end-of-step angle, like the mesh law."""

    def __init__(self, model, load, reader, series, sense, J_eq):
        self.model, self.load, self.reader = model, load, reader
        self.t0, self.a, self.b = series
        self.k = 0.5 * np.arange(1, len(self.a) + 1)
        self.sense = sense
        self.w0 = model.op.engine_speed
        self.kp = J_eq / model.options.governor_time
        self.ki = self.kp / model.options.governor_integral_time
        self.integral = 0.0
        self.t_last = 0.0
        self.static = False  # True during the static preload: apply the mean torque T0 only
        self.log_t, self.log_T = [], []

    def engine_torque(self, theta):
        if len(self.a) == 0:
            return self.t0
        ph = self.k * theta
        return self.t0 + float(np.cos(ph) @ self.a + np.sin(ph) @ self.b)

    def __call__(self, mbs, t_end, h):
        if self.static:
            mbs.SetLoadParameter(self.load, "loadVector", [0.0, 0.0, self.sense * self.t0])
            return
        th, w = self.reader.angle_rate(mbs)
        th, w = self.sense * th, self.sense * w
        if 0 < h and abs(h * w) < 1.0:
            th += h * w
            err = w - self.w0
            self.integral += err * (t_end - self.t_last)
            self.t_last = t_end
        else:
            err = w - self.w0
        T = self.engine_torque(th) - self.kp * err - self.ki * self.integral
        mbs.SetLoadParameter(self.load, "loadVector", [0.0, 0.0, self.sense * T])
        self.log_t.append(t_end)
        self.log_T.append(T)


def add_loads(model, mbs, LoadTorqueVector, SpinReader, step_updater, precomputed=None, say=None):
    """Engine torque + governor (or the coupled engine) and the road load (module docstring)."""
    train, op = model.train, model.op
    shaft_in = train.shafts[0]
    coupling = next((s.name for s in shaft_in.geometry.seats if s.kind == "coupling"), shaft_in.geometry.seats[0].name)
    sense_in = 1 if op.shaft_speeds[shaft_in.name] > 0 else -1
    series = engine_series(train, model.options, op, precomputed)
    model.engine_series = series
    gin = next(g.name for g in train.gears if g.shaft == shaft_in.name)
    model.input_gear = gin
    J_eq = sum(polar_inertia(model, s.name) * (op.shaft_speeds[s.name] / op.engine_speed) ** 2
               for s in train.shafts)
    if model.options.engine_model == "multibody" and model.options.coupling == "coupled":
        from exudyn_model.engine_coupling_coupled import add_coupled_engine

        add_coupled_engine(model, mbs, coupling, model.shafts[shaft_in.name].seat_markers[coupling], J_eq,
                           sense_in, progress=say)
    else:
        load_in = mbs.AddLoad(LoadTorqueVector(markerNumber=model.shafts[shaft_in.name].seat_markers[coupling],
                                               loadVector=[0.0, 0.0, sense_in * series[0]]))
        reader = SpinReader(mbs, model.gears[gin]["node"])
        ctrl = EngineAndGovernor(model, load_in, reader, series, sense_in, J_eq)
        step_updater(mbs).add(ctrl)
        model.records["engine"] = ctrl
    out_shaft = next(s for s in train.shafts if any(x.name in train.load.load_seats for x in s.geometry.seats))
    model.output_gear = next(g.name for g in train.gears if g.shaft == out_shaft.name)
    sense_out = 1 if op.shaft_speeds[out_shaft.name] > 0 else -1
    n = len(train.load.load_seats)
    for seat in train.load.load_seats:
        mbs.AddLoad(LoadTorqueVector(markerNumber=model.shafts[out_shaft.name].seat_markers[seat],
                                     loadVector=[0.0, 0.0, -sense_out * op.output_torque / n]))


def polar_inertia(model, shaft):
    """Polar inertia [kg m^2] of a shaft with its gears."""
    sb = model.shafts[shaft]
    J = sum(g["polar_inertia"] for name, g in model.gears.items() if model.train.gear(name).shaft == shaft)
    return J + sb.polar_inertia
