"""Per-step updates of connector laws, and the spin reader they share.

* :class:`StepUpdater` - one ``preStepUserFunction`` per system that calls the
  registered per-step updates of all connectors (the "off the hot path"
  technique: parameters that depend on a rotation angle are evaluated in
  Python once per time step, the Newton iterations stay entirely in C++).
* :class:`SpinReader` - reads the spin angle and speed of a node about the
  global z axis (coordinate of an Rxyz node, or an unwrapped angle of any
  rotation node, e.g. the Euler-parameter frame node of an FFRF body).
* :func:`keep_alive` - keeps user-function objects referenced for the life of a system.

Conventions: SI units; shaft and gear axes are parallel to the global z axis.
See docs/connectors.md for the technique and its measurements.
"""
from __future__ import annotations

import math

import exudyn as exu
from exudyn import rigidBodyUtilities as rbu
import numpy as np

_UPDATER_KEY = "_connectorsStepUpdater"
_KEEPALIVE_KEY = "_connectorsKeepAlive"


class StepUpdater:
    """Per-time-step parameter updates of connectors (one per MainSystem).

    Registered callables ``fn(mbs, t_end, h)`` are called at the start of
    every time step, before the Newton iteration, with the time ``t_end`` at
    the *end* of the step (Exudyn passes the new time to the pre-step
    function; the system state is still the converged state at
    ``t_end - h``). Updates should therefore evaluate their law at the
    predicted end-of-step state (e.g. ``theta + h*omega``), which is where
    generalized-alpha enforces equilibrium. The instance is installed as the
    system's ``preStepUserFunction``; model code that needs its own pre-step
    work must register it here instead of calling
    ``mbs.SetPreStepUserFunction`` (which would silently drop the connector
    updates).

    Static solves call the pre-step function once per load step, at the
    start configuration; the connectors then use their law at that state.
    After changing the initial state (e.g. copying a static solution into the
    initial configuration), call :meth:`refresh` so that the initial
    accelerations of the dynamic run see the law at the new initial state.

    ``stop_requested``: set it (e.g. from a signal handler) to end the time
    integration after the current step (Exudyn stops when the pre-step function
    returns False); the results up to there are kept.
    """

    def __init__(self) -> None:
        self._functions: list = []
        self.stop_requested = False
        self._in_step = False
        self._state = None
        self._acceleration = None

    def add(self, function) -> None:
        """Register ``function(mbs, t_end, h)``; called in registration order.
        If it has a ``refresh(mbs, configuration)`` method, refresh calls it."""
        if not callable(function):
            raise ValueError("StepUpdater.add: function must be callable")
        self._functions.append(function)

    def remove(self, function) -> None:
        """Unregister `function` (e.g. to replace a per-step update by a faster one)."""
        self._functions.remove(function)

    def __len__(self) -> int:
        return len(self._functions)

    def __call__(self, mbs, t) -> bool:
        h = t - mbs.systemData.GetTime(exu.ConfigurationType.StartOfStep)
        self._in_step, self._state, self._acceleration = True, None, None
        try:
            for f in self._functions:
                f(mbs, t, h)
        finally:
            self._in_step, self._state, self._acceleration = False, None, None
        return not self.stop_requested

    def start_of_step_state(self, mbs):
        """(q, q_t): all ODE2 coordinates and velocities at the start of the step, read once per
        step for every reader (one read instead of two per reader and step); None outside a step."""
        state = self._state
        if state is None and self._in_step:
            sd, C = mbs.systemData, exu.ConfigurationType.StartOfStep
            state = self._state = (sd.GetODE2Coordinates(C), sd.GetODE2Coordinates_t(C))
        return state

    def start_of_step_acceleration(self, mbs):
        """All ODE2 accelerations at the start of the step, read once per step; None outside a step."""
        if not self._in_step:
            return None
        if self._acceleration is None:
            self._acceleration = mbs.systemData.GetODE2Coordinates_tt(exu.ConfigurationType.StartOfStep)
        return self._acceleration

    def refresh(self, mbs, configuration=None) -> None:
        """Evaluate all connector laws at the given configuration (default:
        Initial) without prediction; needs an assembled system."""

        cfg = exu.ConfigurationType.Initial if configuration is None else configuration
        for f in self._functions:
            r = getattr(f, "refresh", None)
            if r is not None:
                r(mbs, cfg)


def step_updater(mbs) -> StepUpdater:
    """Return the system's :class:`StepUpdater`, creating and installing it as
    the ``preStepUserFunction`` of ``mbs`` on first use."""
    upd = mbs.variables.get(_UPDATER_KEY)
    if upd is None:
        upd = StepUpdater()
        mbs.variables[_UPDATER_KEY] = upd
        mbs.SetPreStepUserFunction(upd)
    return upd


def keep_alive(mbs, obj) -> None:
    """Keep ``obj`` (e.g. a symbolic user function and its expression tree)
    referenced for the lifetime of ``mbs`` (exudyn notes, pitfall 3)."""
    mbs.variables.setdefault(_KEEPALIVE_KEY, []).append(obj)


class SpinReader:
    """Spin angle [rad] and spin speed [rad/s] of a rigid-body node about the
    global z axis.

    For a ``NodeRigidBodyRxyz`` the angle is the third Tait-Bryan coordinate
    (reference + displacement; exact for spin about z with small tilts). For
    any other rotation node (Euler parameters, rotation vector) the angle is
    ``atan2(A[1,0], A[0,0])`` of the rotation matrix, unwrapped between
    successive reads; this needs reads at least every half revolution (one
    per time step is plenty). The speed is the global z component of the
    angular velocity. ``configuration`` selects the Exudyn configuration
    (default: start of the current step, i.e. the last converged state).
    """

    def __init__(self, mbs, node) -> None:
        self._exu = exu
        self.node = node
        self._index = None  # the node's first ODE2 coordinate (known after Assemble)
        self._updater = None
        d = mbs.GetNode(node)
        self.node_type = str(d["nodeType"])
        self.is_rxyz = self.node_type == "RigidBodyRxyz"
        ref = np.asarray(d["referenceCoordinates"], float)
        q0 = np.asarray(d["initialCoordinates"], float)
        self._ref = float(ref[5]) if self.is_rxyz else 0.0
        self._last = self._initial_raw(ref, q0)
        self._turns = 0.0

    def _initial_raw(self, ref, q0):
        if self.is_rxyz:
            return None
        x = ref[3:] + q0[3:]
        if self.node_type == "RigidBodyEP":
            A = rbu.EulerParameters2RotationMatrix(x)
        elif self.node_type == "RigidBodyRotVecLG" or self.node_type == "RigidBodyRotVec":
            A = rbu.RotationVector2RotationMatrix(x)
        else:
            raise ValueError(f"SpinReader: unsupported node type {self.node_type!r} (use Rxyz, EP "
                             "or rotation-vector rigid-body nodes)")
        return math.atan2(A[1][0], A[0][0])

    def initial_angle(self) -> float:
        """Spin angle of the node's initial configuration (from its
        parameters; works before Assemble)."""
        if self.is_rxyz:
            raise RuntimeError("use angle_rate for Rxyz nodes")
        return self._last + self._turns

    def angle_rate(self, mbs, configuration=None):
        """Return (angle, rate) of the node for the given configuration."""
        if self.is_rxyz and configuration is None:
            upd = self._updater
            if upd is None:  # the system's StepUpdater, looked up once (it lives as long as mbs)
                upd = self._updater = mbs.variables.get(_UPDATER_KEY)
            state = upd.start_of_step_state(mbs) if upd is not None else None
            if state is not None:  # inside a step: the step's one read of all coordinates
                i = self._index
                if i is None:
                    i = self._index = mbs.GetNodeODE2Index(self.node) + 5
                return self._ref + float(state[0][i]), float(state[1][i])
        exu = self._exu
        OV = exu.OutputVariableType
        cfg = exu.ConfigurationType.StartOfStep if configuration is None else configuration
        if self.is_rxyz:
            q = mbs.GetNodeOutput(self.node, OV.Coordinates, configuration=cfg)
            v = mbs.GetNodeOutput(self.node, OV.Coordinates_t, configuration=cfg)
            return self._ref + float(q[5]), float(v[5])
        A = mbs.GetNodeOutput(self.node, OV.RotationMatrix, configuration=cfg)
        w = mbs.GetNodeOutput(self.node, OV.AngularVelocity, configuration=cfg)
        raw = math.atan2(A[3], A[0])  # A is returned row-major flattened: A[1,0] = A[3]
        d = raw - self._last
        if d > math.pi:
            self._turns -= 2.0 * math.pi
        elif d < -math.pi:
            self._turns += 2.0 * math.pi
        self._last = raw
        return raw + self._turns, float(w[2])
