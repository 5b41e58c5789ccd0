"""Computed order tracking (exudyn_model.report.order_tracking).

Reference: synthetic run-ups with known order content. A linear chirp of the shaft speed
800 -> 2400 r/min in 4 s (400 r/min per s, blocks of 4 revolutions; the angle in closed form)
carries an engine order 4 whose amplitude grows with speed^2 (A = 100 (w / w_0)^2), a
non-integer mesh order 47.3 of constant amplitude 30 and a fixed-frequency component (a "resonance" at 350 Hz, which is no order
and must not show in the tracks away from its crossings). Tracked amplitudes must equal the
known ones at each block's mean speed within 1 %, and the speed axis the chirp's.
"""
import numpy as np
import pytest

from exudyn_model.report.order_tracking import order_track, resample_to_angle, shaft_angle

RPM = 2 * np.pi / 60


def chirp(fs=50_000.0, T=4.0, w0=800 * RPM, w1=2400 * RPM):
    t = np.arange(0.0, T, 1.0 / fs)
    alpha = (w1 - w0) / T
    w = w0 + alpha * t
    phi = w0 * t + 0.5 * alpha * t * t
    return t, w, phi


def test_order_amplitudes_of_a_chirp():
    t, w, phi = chirp()
    x = 100.0 * (w / w[0]) ** 2 * np.cos(4 * phi + 0.4) + 30.0 * np.sin(47.3 * phi) \
        + 5.0 * np.cos(2 * np.pi * 350.0 * t) + 1000.0
    tr = order_track(t, x, shaft_angle(t, w), [4.0, 47.3, 12.0], revs_per_block=4, overlap=0.5)
    w_blk = tr.speed_rpm * RPM
    # speed axis: the chirp's speed at the block's mid time (linear ramp: mean speed = mid speed)
    np.testing.assert_allclose(w_blk, np.interp(tr.t_mid, t, w), rtol=2e-3)
    np.testing.assert_allclose(tr.amplitude[:, 0], 100.0 * (w_blk / w[0]) ** 2, rtol=0.01)
    np.testing.assert_allclose(tr.amplitude[:, 1], 30.0, rtol=0.01)
    # order 12 is absent: only the leakage of the 350 Hz component where order 12 crosses it (1750 r/min)
    far = np.abs(tr.speed_rpm - 350.0 * 60 / 12) > 300.0
    assert np.all(tr.amplitude[far, 2] < 0.5)
    # the order map has its peaks at orders 4 and 47.3 (bins 1/4 apart)
    k = np.argmax(tr.map_amplitude[:, 1:], axis=1) + 1
    assert np.allclose(tr.map_orders[k], 4.0)
    j = np.searchsorted(tr.map_orders, 47.3)
    assert np.all(tr.map_amplitude[:, j - 1:j + 1].max(axis=1) > 20.0)


def test_the_angle_from_the_speed_signal_is_the_chirps_angle():
    t, w, phi = chirp()
    np.testing.assert_allclose(shaft_angle(t, w), phi, atol=1e-9)
    phi_u, t_u, x_u = resample_to_angle(t, np.cos(7 * phi), phi, 64)
    np.testing.assert_allclose(x_u, np.cos(7 * phi_u), atol=1e-6)


def test_a_run_down_is_tracked_and_bad_input_refused():
    t, w, phi = chirp(w0=2400 * RPM, w1=800 * RPM)
    x = 10.0 * np.cos(8 * phi)
    tr = order_track(t, x, -phi, [8.0], revs_per_block=4)  # a shaft turning about -z
    np.testing.assert_allclose(tr.amplitude[:, 0], 10.0, rtol=0.01)
    assert tr.speed_rpm[0] > tr.speed_rpm[-1]
    with pytest.raises(ValueError, match="monotonic"):
        order_track(t, x, np.sin(phi), [8.0])
    with pytest.raises(ValueError, match="orders"):
        order_track(t, x, phi, [300.0], samples_per_rev=512)
    with pytest.raises(ValueError, match="revolutions"):
        order_track(t[:1000], x[:1000], phi[:1000], [8.0], revs_per_block=4)
