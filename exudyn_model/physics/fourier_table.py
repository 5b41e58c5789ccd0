"""A periodic Fourier series evaluated at one point by a cubic Hermite table: the per-step laws' fast path.

    f(x) = c0 + sum_{n=1..N} [a_n cos(n x) + b_n sin(n x)]        (x: phase of the fundamental [rad])

The laws evaluated once per time step in Python (the mesh stiffness k(z1 theta1) of gears.law, the engine
torque T(theta) of engine.drive) are such series with N = 32-48 terms; summing them costs ~10 us per call
in Python, more than the rest of the law. :class:`FourierTable` samples f and f' = df/dx exactly (numpy)
at M points per period once and evaluates the cubic Hermite interpolant between two samples (~1 us).

Error bound of cubic Hermite interpolation with exact nodal values and slopes (de Boor, *A Practical
Guide to Splines*, 2001, ch. IV): |f - p| <= dx^4 / 384 max|f''''| <= dx^4 / 384 sum n^4 (|a_n| + |b_n|)
with dx = 2 pi / M; :func:`table_size` picks the smallest power-of-two M that keeps it below
``rel_error`` times sum(|a_n| + |b_n|). Pure numpy, no Exudyn.
"""
from __future__ import annotations

import math

import numpy as np

DEFAULT_REL_ERROR = 1e-13  # of sum |a_n| + |b_n|: near round-off (tables of 2^13-2^16 points, <= 4 MB)
MAX_TABLE_SIZE = 1 << 20


def error_bound(a, b, size: int) -> float:
    """The Hermite bound dx^4 / 384 sum n^4 (|a_n| + |b_n|) for a table of `size` points per period."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = np.arange(1, max(a.size, b.size) + 1, dtype=float)
    c = np.zeros(n.size)
    c[:a.size] += np.abs(a)
    c[:b.size] += np.abs(b)
    return (2 * math.pi / size) ** 4 / 384.0 * float(np.sum(n ** 4 * c))


def table_size(a, b, rel_error: float = DEFAULT_REL_ERROR) -> int:
    """Smallest power of two M >= 64 with error_bound(a, b, M) <= rel_error * sum(|a_n| + |b_n|)."""
    if not (rel_error > 0 and math.isfinite(rel_error)):
        raise ValueError(f"rel_error must be a finite number > 0, got {rel_error!r}")
    scale = float(np.sum(np.abs(a)) + np.sum(np.abs(b)))
    size = 64
    while scale > 0 and error_bound(a, b, size) > rel_error * scale:
        size *= 2
        if size > MAX_TABLE_SIZE:
            raise ValueError(f"FourierTable: {max(len(a), len(b))} harmonics need more than {MAX_TABLE_SIZE} "
                             f"points for a relative error of {rel_error:g}")
    return size


def fourier_series(c0: float, a, b, x):
    """f(x) of the module docstring, vectorized over x (the reference the table is tested against)."""
    x = np.asarray(x, float)
    f = np.full_like(x, float(c0))
    for n, an in enumerate(np.asarray(a, float), start=1):
        f = f + an * np.cos(n * x)
    for n, bn in enumerate(np.asarray(b, float), start=1):
        f = f + bn * np.sin(n * x)
    return f


class FourierTable:
    """f(x) of the module docstring at a scalar phase x [rad] (any real x: the table is periodic).

    c0: mean; a, b: cosine and sine coefficients of n x, n = 1, 2, ... (same length or one empty);
    rel_error: the bound of the interpolation error relative to sum(|a_n| + |b_n|) (table_size).
    Call ``table(x)``; ``table.size`` is M. The samples are Python lists: indexing them is what
    makes the scalar evaluation fast (numpy scalars cost more per access)."""

    def __init__(self, c0: float, a=(), b=(), rel_error: float = DEFAULT_REL_ERROR) -> None:
        a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
        if not (math.isfinite(c0) and np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise ValueError("FourierTable: c0, a and b must be finite numbers")
        self.c0 = float(c0)
        self.size = table_size(a, b, rel_error)
        dx = 2 * math.pi / self.size
        x = dx * np.arange(self.size + 1)  # one extra sample: no wrap-around in the lookup
        f = fourier_series(c0, a, b, x)
        df = np.zeros_like(x)
        for n, an in enumerate(a, start=1):
            df -= n * an * np.sin(n * x)
        for n, bn in enumerate(b, start=1):
            df += n * bn * np.cos(n * x)
        self._f = f.tolist()
        self._d = (df * dx).tolist()  # slopes per table interval
        self._inv_dx = 1.0 / dx
        self._mask = self.size - 1

    def __call__(self, x: float) -> float:
        u = x * self._inv_dx
        i = math.floor(u)
        t = u - i
        i &= self._mask
        f0, f1 = self._f[i], self._f[i + 1]
        d0, d1 = self._d[i], self._d[i + 1]
        # cubic Hermite: f0 + t (d0 + t (3 (f1 - f0) - 2 d0 - d1 + t (2 (f0 - f1) + d0 + d1)))
        df = f1 - f0
        return f0 + t * (d0 + t * (3.0 * df - 2.0 * d0 - d1 + t * (d0 + d1 - 2.0 * df)))
