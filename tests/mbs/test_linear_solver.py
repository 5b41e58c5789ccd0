"""SolverSettings.linear_solver (exudyn_model.mbs.solve): the choice, its check, and that it only changes
the linear algebra. Reference for the last: the same small spring-mass system solved with both Exudyn
solvers and its closed-form period."""
import exudyn as exu
from exudyn.itemInterface import (MarkerNodeCoordinate, NodePoint, NodePointGround,
                                  ObjectConnectorCoordinateSpringDamper, ObjectMassPoint, SensorNode)
import numpy as np
import pytest

from exudyn_model.mbs.solve import (LINEAR_SOLVERS, SPARSE_MIN_COORDINATES, SolverSettings, exudyn_settings,
                                    linear_solver_type, system_size)


def _oscillator():
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(NodePoint(referenceCoordinates=[0.0, 0.0, 0.0], initialCoordinates=[1e-3, 0.0, 0.0]))
    mbs.AddObject(ObjectMassPoint(nodeNumber=n, mass=2.0))
    g = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    for i in range(3):
        stiffness = 8e4 if i == 0 else 1e9  # the y and z directions: stiff, far above the x period
        mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=0)),
                           mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=i))], stiffness=stiffness))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=n, storeInternal=True,
                                                       outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()
    return mbs, sensor


def test_bad_linear_solver_is_refused_naming_the_option():
    with pytest.raises(ValueError, match="linear_solver must be one of"):
        SolverSettings(linear_solver="pardiso")
    assert LINEAR_SOLVERS == ("auto", "dense", "sparse")


def test_auto_is_dense_without_ffrf_bodies():
    mbs, _ = _oscillator()
    assert linear_solver_type(SolverSettings(), mbs) == exu.LinearSolverType.EXUdense
    assert linear_solver_type(SolverSettings()) == exu.LinearSolverType.EXUdense
    assert linear_solver_type(SolverSettings(linear_solver="sparse"), mbs) == exu.LinearSolverType.EigenSparse
    ss = exudyn_settings(SolverSettings(linear_solver="sparse"), mbs)
    assert ss.linearSolver.solverType == exu.LinearSolverType.EigenSparse


def test_auto_is_sparse_for_a_large_system():
    """SPARSE_MIN_COORDINATES mass points' coordinates (3 each) or more: EigenSparse; the count is read
    from the assembled system (before Assemble it is 0, and auto stays dense)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n_points = -(-SPARSE_MIN_COORDINATES // 3)
    for i in range(n_points):
        n = mbs.AddNode(NodePoint(referenceCoordinates=[float(i), 0.0, 0.0]))
        mbs.AddObject(ObjectMassPoint(nodeNumber=n, mass=1.0))
    assert system_size(mbs) == 0
    assert linear_solver_type(SolverSettings(), mbs) == exu.LinearSolverType.EXUdense
    mbs.Assemble()
    assert system_size(mbs) == 3 * n_points >= SPARSE_MIN_COORDINATES
    assert linear_solver_type(SolverSettings(), mbs) == exu.LinearSolverType.EigenSparse
    assert linear_solver_type(SolverSettings(linear_solver="dense"), mbs) == exu.LinearSolverType.EXUdense


def test_dense_and_sparse_give_the_same_motion():
    """Only the linear algebra changes: the same oscillation (period 2 pi sqrt(m/k) = 31.4 ms)."""
    out = {}
    for choice in ("dense", "sparse"):
        mbs, sensor = _oscillator()
        st = SolverSettings(t_end=0.0314, step=1e-4, output_step=1e-4, spectral_radius=1.0, linear_solver=choice)
        assert mbs.SolveDynamic(exudyn_settings(st, mbs), autoAssemble=False)
        out[choice] = np.asarray(mbs.GetSensorStoredData(sensor))[:, 1]
    np.testing.assert_allclose(out["sparse"], out["dense"], rtol=0, atol=1e-12)
    assert abs(out["dense"][-1] - 1e-3) < 2e-5  # back at the start after one period
