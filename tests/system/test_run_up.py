"""A run-up of the train as one transient (exudyn_model.system.run_up), rigid shafts (fast).

References: (1) Newton's law for the rigid train turning as one body: the mean coupling
torque into the input shaft is the road load reflected to the input (T0 at the operating
point) plus J_train alpha, J_train = sum J_s (w_s / w_e)^2 (system.loads.train_inertia); (2) the
speed follows the ramp reference: PI on the speed error plus the feed-forward J_eq alpha
leaves a mean error far below the speed change; (3) the mesh frequency of every pair
follows the speed (order tracking, report.order_tracking: the largest order of the mesh force's
order map is a harmonic of the mesh order in every block).
"""
import numpy as np
import pytest

from exudyn_model.config.parts import load_checked
from exudyn_model.config.speed_ramp import SpeedRamp
from exudyn_model.report.order_tracking import pair_orders, result_order_tracks
from exudyn_model.system.loads import train_inertia
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.run_up import build_run_up, check_ramp_step, default_settings
from exudyn_model.system.simulate import run


@pytest.fixture(scope="module")
def ramp_run():
    train = load_checked(None, {"engine.speed_rpm": 1000.0})
    ramp = SpeedRamp.from_rpm(1000.0, 1300.0, duration_s=0.12, hold_s=0.02, blend_s=0.02)
    model = build_run_up(train, ramp, ModelOptions(shafts="rigid"))
    res = run(model, default_settings(ramp, 1e-5, settle_s=0.03), progress=False)
    return model, ramp, res


def test_the_speed_follows_the_ramp(ramp_run):
    model, ramp, r = ramp_run
    w = r[f"omega:{model.input_gear}"]
    ref = np.array([ramp.speed(t) for t in r.t])
    m = (r.t > ramp.hold_s + ramp.blend_s) & (r.t < ramp.end_s - ramp.blend_s)
    dw = ramp.end - ramp.start
    assert abs(np.mean(w[m] - ref[m])) < 0.03 * dw
    end = r.t > ramp.end_s + 0.01
    assert np.mean(w[end]) == pytest.approx(ramp.end, rel=0.01)
    assert r.meta["sane_until_s"] == pytest.approx(r.t[-1])


def test_the_mean_torque_accelerates_the_train(ramp_run):
    model, ramp, r = ramp_run
    m = (r.t > ramp.hold_s + ramp.blend_s + 0.01) & (r.t < ramp.end_s - ramp.blend_s)
    wgt = np.hanning(int(m.sum()))
    T = float(wgt @ r["engine:torque"][m] / wgt.sum())
    J = train_inertia(model)
    T_acc = J * ramp.rate
    assert T - model.op.engine_torque == pytest.approx(T_acc, rel=0.15), (T, model.op.engine_torque, T_acc)


def test_mesh_order_follows_the_speed(ramp_run):
    model, ramp, r = ramp_run
    orders = pair_orders(r.meta)
    tr = result_order_tracks(r, signals=["mesh:pair1:force"], orders=[orders["pair1"]], revs_per_block=1)
    t = tr["mesh:pair1:force"]
    k = np.argmax(t.map_amplitude[:, 5:], axis=1) + 5
    # the largest order of every block is a harmonic of the mesh order (a fixed frequency would drift
    # by 30 % in order over the ramp)
    h = t.map_orders[k] / orders["pair1"]
    np.testing.assert_allclose(h, np.round(h), atol=1.0 / orders["pair1"])
    assert np.all(np.round(h) >= 1)


def test_a_step_too_coarse_for_the_end_speed_is_refused():
    train = load_checked(None, {"engine.speed_rpm": 1000.0})
    ramp = SpeedRamp.from_rpm(1000.0, 2400.0, rate_rpm_per_s=1000.0)
    with pytest.raises(ValueError, match="2400 r/min"):
        check_ramp_step(train, ramp, 3e-5)  # fine at 1000 r/min, too coarse at 2400
    with pytest.raises(ValueError, match="start speed"):
        build_run_up(load_checked(None), ramp)
    with pytest.raises(ValueError, match="engine_model"):
        build_run_up(train, ramp, ModelOptions(engine_model="multibody"))
