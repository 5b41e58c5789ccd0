"""physics.fourier_table: the cubic Hermite table of a Fourier series against the series itself (numpy
sum of the terms) and against the interpolation error bound dx^4/384 max|f''''| (de Boor 2001, ch. IV)."""
import math

import numpy as np
import pytest

from exudyn_model.physics.fourier_table import FourierTable, error_bound, fourier_series, table_size


def _mesh_like(n=32, seed=1):
    """Coefficients like a spur-gear TVMS: a rectangular wave's 1/n decay, random phases [N/m]."""
    rng = np.random.default_rng(seed)
    amp = 3e8 / np.arange(1, n + 1)
    ph = rng.uniform(0, 2 * np.pi, n)
    return 1.2e9, amp * np.cos(ph), amp * np.sin(ph)


def test_table_equals_the_series_to_its_tolerance_at_any_phase():
    c0, a, b = _mesh_like()
    tab = FourierTable(c0, a, b)
    x = np.concatenate([np.random.default_rng(2).uniform(-50.0, 500.0, 20000), np.arange(-3, 4) * np.pi])
    got = np.array([tab(float(v)) for v in x])
    ref = fourier_series(c0, a, b, x)
    scale = np.sum(np.abs(a)) + np.sum(np.abs(b))
    # the bound (1e-13 of the scale) plus the round-off of the reference's 64 trig terms at n x <= 1.6e4 rad
    assert np.max(np.abs(got - ref)) <= 1e-12 * scale
    # far phases (a long run: z1 theta1 ~ 1e5 rad): both lose the phase's round-off, ulp(x) ~ 1e-11 rad
    x = np.random.default_rng(3).uniform(1e4, 1e5, 2000)
    slope = np.sum(np.arange(1, a.size + 1) * (np.abs(a) + np.abs(b)))
    far = np.max(np.abs(np.array([tab(float(v)) for v in x]) - fourier_series(c0, a, b, x)))
    assert far <= 64 * np.spacing(1e5) * slope


def test_the_error_bound_is_tight_enough_to_fail_a_coarse_table():
    """At a coarse table the error is real (the test can fail), and still below the bound."""
    c0, a, b = _mesh_like()
    tab = FourierTable(c0, a, b, rel_error=1e-3)
    x = np.linspace(0.0, 2 * np.pi, 50001)
    err = np.max(np.abs(np.array([tab(float(v)) for v in x]) - fourier_series(c0, a, b, x)))
    bound = error_bound(a, b, tab.size)
    assert bound / 1000 < err <= bound


def test_one_harmonic_is_the_cosine():
    tab = FourierTable(0.5, [2.0], [])
    for x in np.linspace(-7.0, 7.0, 101):
        assert tab(float(x)) == pytest.approx(0.5 + 2.0 * math.cos(x), abs=2e-13)  # 1e-13 of sum |a_n|
    assert tab.size == table_size([2.0], [])


def test_no_harmonics_is_the_mean_and_bad_input_is_refused():
    assert FourierTable(3.0)(123.4) == 3.0
    with pytest.raises(ValueError, match="finite"):
        FourierTable(float("nan"), [1.0])
    with pytest.raises(ValueError, match="rel_error"):
        table_size([1.0], [], rel_error=0.0)
