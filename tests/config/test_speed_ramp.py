"""The run-up speed schedule (exudyn_model.config.speed_ramp).

References: the speed is the integral of the acceleration and the angle the integral of
the speed, both checked against adaptive quadrature (scipy.integrate.quad) of the
schedule's own acceleration and speed; the end speed w_1 = w_0 + alpha (D - b) is the
closed form of the raised-cosine blends (module docstring).
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from exudyn_model.config.speed_ramp import RPM, SpeedRamp


@pytest.mark.parametrize("blend", [0.0, 0.03])
@pytest.mark.parametrize("start, end", [(1000.0, 1400.0), (2400.0, 800.0)])
def test_speed_and_angle_are_the_integrals_of_acceleration_and_speed(start, end, blend):
    r = SpeedRamp.from_rpm(start, end, duration_s=0.25, hold_s=0.05, blend_s=blend)
    for t in np.linspace(0.0, 0.4, 23):
        pts = [p for p in (r.hold_s, r.hold_s + blend, r.end_s - blend, r.end_s) if p < t]
        w = r.start + quad(r.acceleration, 0.0, t, points=pts or None, limit=200, epsabs=1e-12)[0]
        phi = quad(r.speed, 0.0, t, points=pts or None, limit=200, epsabs=1e-12)[0]
        assert r.speed(t) == pytest.approx(w, rel=1e-10, abs=1e-9)
        assert r.angle(t) == pytest.approx(phi, rel=1e-9, abs=1e-9)
    assert r.speed(r.end_s) == pytest.approx(end * RPM, rel=1e-12)
    assert r.speed(r.end_s + 1.0) == pytest.approx(end * RPM, rel=1e-12)
    assert r.speed(r.hold_s) == pytest.approx(start * RPM, rel=1e-12)


def test_rate_and_duration_describe_the_same_ramp():
    a = SpeedRamp.from_rpm(800.0, 2400.0, rate_rpm_per_s=400.0, hold_s=0.1, blend_s=0.2)
    b = SpeedRamp.from_rpm(800.0, 2400.0, duration_s=a.ramp_s, hold_s=0.1, blend_s=0.2)
    assert a.ramp_s == pytest.approx(1600.0 / 400.0 + 0.2)
    assert b.rate == pytest.approx(a.rate, rel=1e-12)
    # the constant-rate part has the stated rate; the blends are continuous in acceleration
    assert a.acceleration(a.hold_s + 1.0) == pytest.approx(400.0 * RPM)
    assert a.acceleration(a.hold_s + 1e-9) == pytest.approx(0.0, abs=1e-6)
    assert math.isclose(a.meta()["rate_rpm_per_s"], 400.0)


@pytest.mark.parametrize("kw, match", [
    (dict(rate_rpm_per_s=None, duration_s=None), "exactly one"),
    (dict(rate_rpm_per_s=100.0, duration_s=1.0), "exactly one"),
    (dict(rate_rpm_per_s=-100.0), "rate"),
    (dict(duration_s=0.1, blend_s=0.06), "duration_s"),
    (dict(rate_rpm_per_s=100.0, hold_s=-1.0), "hold_s"),
    (dict(rate_rpm_per_s=float("nan")), "rate"),
])
def test_bad_ramps_are_refused_naming_the_value(kw, match):
    with pytest.raises(ValueError, match=match):
        SpeedRamp.from_rpm(1000.0, 1400.0, **kw)
    with pytest.raises(ValueError, match="differ"):
        SpeedRamp.from_rpm(1000.0, 1000.0, rate_rpm_per_s=10.0)
    with pytest.raises(ValueError, match="start speed"):
        SpeedRamp.from_rpm(0.0, 1000.0, rate_rpm_per_s=10.0)
