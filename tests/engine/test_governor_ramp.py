"""The engine governor on a speed ramp (exudyn_model.engine.drive.EngineAndGovernor).

References: (1) the torque series at another crank speed w, computed from scratch by
physics.engine_orders.torque_fourier with EngineParams.speed = w (Eq. 1: the gas and
gravity parts do not depend on the speed, the reciprocating inertia force is
-m_rec w^2 s''(theta)); (2) without a ramp the governor's reference is the steady speed and
no feed-forward torque (the steady runs are unchanged); (3) on a ramp, the reference and
the feed-forward torque J_eq dw/dt of config.speed_ramp.
"""
import dataclasses

import numpy as np
import pytest

from exudyn_model.config import parts as tp
from exudyn_model.config.params import load_train
from exudyn_model.config.speed_ramp import SpeedRamp
from exudyn_model.engine.drive import EngineAndGovernor
from exudyn_model.physics.engine_orders import fourier_eval, torque_fourier
from exudyn_model.physics.indicator import default_indicator


def governor(eng, n=48):
    series = torque_fourier(eng, default_indicator(), n)
    g = EngineAndGovernor(None, None, series, 1, 4.0, eng.speed, 0.05, 0.2, coupling=None, engine_marker=None)
    return g, series


@pytest.mark.parametrize("factor", [0.5, 1.2, 2.0])
def test_inertia_torque_scales_with_the_square_of_the_speed(factor):
    eng = tp.engine_params(load_train())
    g, _ = governor(eng)
    g.inertia_series = torque_fourier(eng, default_indicator(), 48, component="inertia")
    ref = torque_fourier(dataclasses.replace(eng, speed=factor * eng.speed), default_indicator(), 48)
    theta = np.linspace(0.0, 4 * np.pi, 97)
    got = np.array([g.engine_torque(th, factor * eng.speed) for th in theta])
    np.testing.assert_allclose(got, fourier_eval(*ref, theta), rtol=1e-9, atol=1e-9 * np.abs(ref[1]).max())
    # the inertia part matters: the series at the steady speed is off by more than 1 % of its fluctuation there
    steady = np.array([g.engine_torque(th) for th in theta])
    assert np.abs(steady - got).max() > 0.01 * np.abs(got - got.mean()).max()


def test_reference_without_and_with_a_ramp():
    eng = tp.engine_params(load_train())
    g, _ = governor(eng)
    assert g.reference(0.3) == (eng.speed, 0.0)
    g.ramp = SpeedRamp(eng.speed, 1.5 * eng.speed, rate=200.0, hold_s=0.1, blend_s=0.05)
    w, T = g.reference(0.1 + 0.5)
    assert w == pytest.approx(g.ramp.speed(0.6)) and T == pytest.approx(4.0 * 200.0)
