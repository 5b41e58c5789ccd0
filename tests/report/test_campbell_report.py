"""Order-crossing finder, resonance table, order tracking and the figures (exudyn_model.report.campbell,
exudyn_model.report.waterfall).

References: crossings of analytic mode tracks with order lines solved in closed form (a
linear track: exact; a quadratic one: the root of the quadratic, to one speed step, the
check of issue 14); order amplitudes of synthetic sines of known amplitude on the FFT grid
(the Hann window's amplitude correction: exact on a bin).
"""
import numpy as np
import pytest

from exudyn_model.report.analysis import amplitude_spectrum
from exudyn_model.report.campbell import (Crossing, find_crossings, modes_table_md, plot_campbell, resonance_rows,
                                          resonance_table_md, resonances)
from exudyn_model.report.waterfall import order_amplitudes, plot_order_map, plot_waterfall

SPEEDS = np.arange(800.0, 2401.0, 50.0)
STEP = 50.0


def test_crossing_of_a_linear_track_is_exact():
    """f = 300 + 0.05 n [Hz] meets order 12 (f = n / 5) at n = 2000 r/min, f = 400 Hz."""
    F = (300.0 + 0.05 * SPEEDS)[:, None]
    (c,) = find_crossings(SPEEDS, F, {"engine 12": 12.0}, labels=["bending output"])
    assert c.speed_rpm == pytest.approx(2000.0, abs=1e-9) and c.frequency_Hz == pytest.approx(400.0)
    assert (c.source, c.mode, c.label) == ("engine 12", 0, "bending output")


@pytest.mark.parametrize("a, c", [(4e-5, 100.0), (-5e-5, 200.0)])
def test_crossing_of_a_curved_track_within_one_speed_step(a, c):
    """f = c + a n^2 against order 8 (f = 2 n / 15): the roots n* of a n^2 - 2 n / 15 + c = 0
    in the sweep (1139 and 2194 r/min; 1071 r/min), each found within one speed step (and
    within a tenth of it)."""
    F = (c + a * SPEEDS**2)[:, None]
    roots = np.roots([a, -8.0 / 60.0, c]).real
    roots = roots[(roots >= SPEEDS[0]) & (roots <= SPEEDS[-1])]
    found = find_crossings(SPEEDS, F, {"engine 8": 8.0})
    assert len(found) == len(roots) >= 1
    for c, r in zip(found, np.sort(roots)):
        assert abs(c.speed_rpm - r) <= STEP, (c.speed_rpm, r)
        assert abs(c.speed_rpm - r) <= 0.1 * STEP


def test_no_crossing_when_the_mode_stays_above_the_line_and_f_max():
    """Modes at 5000 and 600 Hz: order 4 (at most 160 Hz) meets neither; order 33 meets the
    600 Hz mode at 600 * 60 / 33 r/min, unless f_max lies below it."""
    F = np.column_stack([np.full(len(SPEEDS), 5000.0), np.full(len(SPEEDS), 600.0)])
    assert find_crossings(SPEEDS, F, {"engine 4": 4.0}) == []
    assert find_crossings(SPEEDS, F, {"mesh pair1": 33.0}, f_max=500.0) == []
    (c,) = find_crossings(SPEEDS, F, {"mesh pair1": 33.0})
    assert c.mode == 1 and c.speed_rpm == pytest.approx(600 * 60 / 33)
    with pytest.raises(ValueError, match="frequencies"):
        find_crossings(SPEEDS, F[:-1], {"engine 4": 4.0})
    with pytest.raises(ValueError, match="speeds_rpm"):
        find_crossings(SPEEDS[::-1], F, {"engine 4": 4.0})


def _peaked(center, width=100.0, base=10.0, height=200.0):
    return base + height * np.exp(-0.5 * ((SPEEDS - center) / width) ** 2)


def test_resonance_needs_the_response_to_peak_at_the_crossing():
    """Two crossings at 1500 and 2000 r/min: the response of their orders peaks at 1500 (within
    two steps) and rises monotonically through 2000: one resonance, at 1500, naming the signal
    with the most prominent peak."""
    cs = [Crossing("engine 8", 8.0, 3, 1510.0, 8 * 1510.0 / 60, "torsion input"),
          Crossing("mesh pair1", 33.0, 5, 2000.0, 33 * 2000.0 / 60, "mesh pair1")]
    amps = {"bearing:B1:Fy": {"engine 8": _peaked(1500.0), "mesh pair1": 1.0 + SPEEDS / 100.0},
            "mesh:pair1:force": {"engine 8": _peaked(1500.0, height=30.0), "mesh pair1": SPEEDS.copy()}}
    (r,) = resonances(cs, SPEEDS, amps)
    assert (r.source, r.mode, r.label, r.signal) == ("engine 8", 3, "torsion input", "bearing:B1:Fy")
    assert r.peak_speed_rpm == 1500.0 and r.crossing_speed_rpm == 1510.0
    assert r.amplitude == pytest.approx(210.0) and r.prominence > 2.0
    # a peak three steps away is outside the default window of two
    assert resonances([Crossing("engine 8", 8.0, 3, 1650.0, 220.0)], SPEEDS, amps) == []
    # two crossings of the same order within reach of one peak: one resonance, the nearer crossing
    both = [Crossing("engine 8", 8.0, 2, 1420.0, 8 * 1420.0 / 60), Crossing("engine 8", 8.0, 3, 1530.0, 204.0)]
    (one,) = resonances(both, SPEEDS, amps)
    assert one.mode == 3 and one.peak_speed_rpm == 1500.0
    # a peak must dominate its +-2 steps: a second, larger maximum 100 r/min away takes it
    bumpy = {"s": {"engine 8": _peaked(1500.0) + np.where(SPEEDS == 1600.0, 400.0, 0.0)}}
    (two,) = resonances(cs[:1], SPEEDS, bumpy)
    assert two.peak_speed_rpm == 1600.0
    md = resonance_table_md([r])
    assert "| engine 8 | 8 | torsion input |" in md and "1500" in md
    assert resonance_rows([r])[0]["signal"] == "bearing:B1:Fy"
    assert "(none)" in resonance_table_md([])


def test_order_amplitudes_recover_the_sine_amplitudes():
    """Signals with sines at orders 4 and 33 of known speed-dependent amplitude, their
    frequencies on the FFT grid (0.2 s window, 5 Hz bins; speeds in steps of 300 r/min):
    the order amplitudes equal the amplitudes to 1e-6."""
    speeds = np.arange(900.0, 2401.0, 300.0)
    t = np.arange(0.0, 0.2, 1e-4)
    rows = []
    a4, a33 = 50 + speeds / 10, 300 - speeds / 10
    for n, p, q in zip(speeds, a4, a33):
        x = 7.0 + p * np.cos(2 * np.pi * 4 * n / 60 * t) + q * np.sin(2 * np.pi * 33 * n / 60 * t + 0.3)
        f, amp = amplitude_spectrum(t, x)
        rows.append(amp)
    got = order_amplitudes(speeds, f, np.array(rows), {"engine 4": 4.0, "mesh pair1": 33.0, "far": 1e6})
    np.testing.assert_allclose(got["engine 4"], a4, rtol=1e-6)
    np.testing.assert_allclose(got["mesh pair1"], a33, rtol=1e-6)
    assert np.all(np.isnan(got["far"]))


def test_modes_table():
    F = np.column_stack([300.0 + 0.05 * SPEEDS, np.full(len(SPEEDS), 600.0)])
    md = modes_table_md(SPEEDS, F, ["bending output", "bearing B4"], np.ones_like(F))
    assert "| 0 | bending output | 340.0 | 420.0 | +23.53 | 1.000 |" in md
    assert "| 1 | bearing B4 | 600.0 | 600.0 | +0.00 | 1.000 |" in md


def test_figures_are_written(tmp_path):
    F = np.column_stack([300.0 + 0.05 * SPEEDS, 900.0 - 0.1 * SPEEDS])
    orders = {"engine 12": 12.0, "mesh pair1": 33.0}
    cs = find_crossings(SPEEDS, F, orders)
    p = plot_campbell(SPEEDS, F, ["bending output", "mesh pair1"], orders, tmp_path / "c.png", f_max=1500, marks=cs)
    f = np.linspace(0, 2000, 401)
    A = np.abs(np.sin(np.outer(SPEEDS, f) / 1e5))
    q = plot_order_map(SPEEDS, f, A, orders, tmp_path / "m.png", "order map")
    w = plot_waterfall(SPEEDS, f, A, orders, tmp_path / "w.png", "waterfall", f_max=1500)
    for path in (p, q, w):
        assert path.stat().st_size > 10_000
    with pytest.raises(ValueError, match="amplitudes"):
        plot_order_map(SPEEDS, f, A[:, :-1], orders, tmp_path / "x.png", "x")
