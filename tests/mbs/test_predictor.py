"""mbs.predictor.ExtrapolatedStart: the Newton start of each generalized-alpha step from the extrapolated
accelerations. References: the exact solution of a linear oscillator (both starts converge to the same
step equations), scipy's solve_ivp (rtol 1e-10) for a parametric oscillator whose stiffness a per-step
update changes (the stale-Jacobian case the start is for), and Exudyn's own start for the iteration count."""
import math

import exudyn as exu
from exudyn.itemInterface import (LoadCoordinate, MarkerNodeCoordinate, NodePoint, NodePointGround,
                                  NodeRigidBodyRotVecLG, ObjectConnectorCoordinate,
                                  ObjectConnectorCoordinateSpringDamper, ObjectMassPoint, SensorNode)
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from exudyn_model.mbs.predictor import ExtrapolatedStart, alpha_parameters, supports
from exudyn_model.mbs.solve import Progress, SolverSettings, exudyn_settings, solve_dynamic
from exudyn_model.mbs.stepping import step_updater

M, K0, X0 = 2.0, 8e4, 1e-3  # kg, N/m, m: period 2 pi sqrt(m/k) = 31.4 ms


def _oscillator(parametric=False):
    """A mass point on a spring in x, held in y by a constraint that carries a 100 N load (Exudyn restarts
    its multiplier from zero every step, as it does the train's: the scale of the relative tolerance), a
    stiff spring in z."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(NodePoint(referenceCoordinates=[0.0, 0.0, 0.0], initialCoordinates=[X0, 0.0, 0.0]))
    mbs.AddObject(ObjectMassPoint(nodeNumber=n, mass=M))
    g = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=0))
    coord = [mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=i)) for i in range(3)]
    springs = [mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[ground, coord[i]], stiffness=k))
               for i, k in ((0, K0), (2, 1e9))]
    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[ground, coord[1]]))
    mbs.AddLoad(LoadCoordinate(markerNumber=coord[1], load=100.0))
    if parametric:  # k(t) = K0 (1 + 0.5 sin(300 t)), set once per step as the connector laws are
        step_updater(mbs).add(lambda mbs, t, h: mbs.SetObjectParameter(springs[0], "stiffness",
                                                                       K0 * (1 + 0.5 * math.sin(300.0 * t))))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=n, storeInternal=True,
                                      outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()
    return mbs, sensor


def _run(start, parametric=False):
    mbs, sensor = _oscillator(parametric)
    st = SolverSettings(t_end=0.0314, step=1e-4, output_step=1e-4, spectral_radius=1.0, newton_start=start)
    out = solve_dynamic(mbs, st, Progress(st.t_end))
    assert out.completed, out.message
    d = np.asarray(mbs.GetSensorStoredData(sensor))
    return d[:, 0], d[:, 1], mbs.sys["dynamicSolver"].it.newtonStepsCount / st.n_steps


def test_alpha_parameters_are_exudyns():
    """Exudyn prints alphaM=0.333333, alphaF=0.444444, beta=0.308642, gamma=0.611111 for rho = 0.8."""
    am, af, gamma, beta = alpha_parameters(0.8)
    assert (am, af, gamma, beta) == pytest.approx((1 / 3, 4 / 9, 0.611111, 0.308642), abs=1e-6)


def test_both_starts_solve_the_same_linear_steps():
    """A linear oscillator: one Newton step from either start (the Jacobian is exact), the same motion to
    round-off, and one period brings it back (closed form x0 cos(w t))."""
    t, x_zero, it_zero = _run("zero")
    _, x_extra, it_extra = _run("extrapolated")
    np.testing.assert_allclose(x_extra, x_zero, rtol=0, atol=1e-9 * X0)
    assert abs(x_zero[-1] - X0) < 2e-5
    assert it_zero == pytest.approx(1.0, abs=0.02) and it_extra == pytest.approx(1.0, abs=0.02)


def test_the_extrapolated_start_needs_fewer_iterations_for_a_stiffness_the_jacobian_lags():
    """k(t) changes every step, the Jacobian is the first step's: Exudyn's zero start needs more iterations
    than the extrapolated one; both converge to the reference solution of m x'' + k(t) x = 0."""
    t, x_zero, it_zero = _run("zero", parametric=True)
    _, x_extra, it_extra = _run("extrapolated", parametric=True)
    ref = solve_ivp(lambda t_, y: [y[1], -K0 * (1 + 0.5 * math.sin(300.0 * t_)) * y[0] / M], (0.0, t[-1]),
                    [X0, 0.0], t_eval=t, rtol=1e-10, atol=1e-15).y[0]
    for x in (x_zero, x_extra):  # the per-step stiffness (taken at the step's end) is h-accurate
        assert np.max(np.abs(x - ref)) < 2e-2 * X0
    np.testing.assert_allclose(x_extra, x_zero, rtol=0, atol=1e-5 * X0)  # the same step equations (relTol 1e-5)
    assert it_extra < 1.05 and it_zero > it_extra + 0.5, (it_zero, it_extra)  # measured 1.64 and 1.00


def test_supports_is_false_for_newmark_and_lie_group_nodes():
    mbs, _ = _oscillator()
    ss = exudyn_settings(SolverSettings(), mbs)
    assert supports(mbs, ss)
    ss.timeIntegration.generalizedAlpha.useNewmark = True
    assert not supports(mbs, ss)
    SC = exu.SystemContainer()
    lg = SC.AddSystem()
    lg.AddNode(NodeRigidBodyRotVecLG())
    assert not supports(lg, exudyn_settings(SolverSettings()))


def test_bad_newton_start_is_refused_naming_the_option():
    with pytest.raises(ValueError, match="newton_start must be one of"):
        SolverSettings(newton_start="warm")
    assert isinstance(ExtrapolatedStart(_oscillator()[0], 0.8).steps, int)
