"""Waterfall and order map of spectra against engine speed, and order tracking from them.

Input: the engine speeds n [r/min] (ascending) of a speed sweep, one frequency grid f [Hz]
(every run of a sweep has the same step and window, hence the same FFT grid) and the
amplitude spectra A (n_s, n_f) of one signal, one row per speed
(exudyn_model.report.analysis.amplitude_spectrum: Hann window, amplitude-corrected, so a sine
of amplitude a shows a peak a when its frequency falls on a bin).

Order amplitude (order tracking from steady spectra): at each speed the largest bin within
+-``half_width_bins`` of the order frequency k n / 60 (analysis.amplitude_at; one bin each
side catches a frequency between two bins, where the Hann window's scalloping loss is at most
15 %).

Order map: A in dB re the largest amplitude of the map, speed on x, frequency on y, the order
lines f = k n / 60 drawn over it. Waterfall: each speed's spectrum as one line, offset by its
speed, the order frequencies marked.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from exudyn_model.report.analysis import amplitude_at, amplitude_spectrum
from exudyn_model.report.figures import _plt, _save

ORDER_MAP_RANGE_DB = 60.0  # colour range of the order map below its largest amplitude
SWEEP_SIGNAL_PREFIXES = ("mesh:", "bearing:")
SWEEP_SIGNAL_ENDS = (":force", ":Fx", ":Fy")


def sweep_signals(results) -> list[str]:
    """The signals a speed sweep analyses: each pair's drive-flank mesh force and each bearing's
    radial support forces Fx, Fy."""
    return sorted(k for k in results.signals if k.startswith(SWEEP_SIGNAL_PREFIXES) and k.endswith(SWEEP_SIGNAL_ENDS))


def run_spectra(results, f_max: float, t_start: float | None = None) -> dict[str, np.ndarray]:
    """{"frequency_Hz": f (n_f,), signal: amplitude (n_f,) [signal unit]} of one run over its steady
    window (results.window(t_start): by default the last 60 %), bins up to f_max [Hz]."""
    if not f_max > 0:
        raise ValueError(f"f_max must be > 0 Hz, got {f_max!r}")
    m = results.window(t_start)
    out = {}
    for name in sweep_signals(results):
        f, a = amplitude_spectrum(results.t[m], results[name][m])
        keep = f <= f_max
        out.setdefault("frequency_Hz", f[keep])
        out[name] = a[keep]
    return out


def _check(speeds_rpm, f, amp):
    n = np.asarray(speeds_rpm, float)
    f = np.asarray(f, float)
    A = np.asarray(amp, float)
    if n.ndim != 1 or len(n) < 2 or np.any(np.diff(n) <= 0):
        raise ValueError(f"speeds_rpm must be at least two ascending speeds, got {speeds_rpm!r}")
    if f.ndim != 1 or len(f) < 3 or np.any(np.diff(f) <= 0):
        raise ValueError("f must be an ascending frequency grid of at least 3 bins [Hz]")
    if A.shape != (len(n), len(f)):
        raise ValueError(f"amplitudes must be (n_speeds, n_frequencies) = ({len(n)}, {len(f)}), got {A.shape}")
    return n, f, A


def order_amplitudes(speeds_rpm, f, amp, orders: dict, half_width_bins: int = 1) -> dict[str, np.ndarray]:
    """{order name: (n_s,) amplitude at f = k n / 60} (module docstring); NaN where the order
    frequency lies above the grid."""
    n, f, A = _check(speeds_rpm, f, amp)
    out = {}
    for name, k in orders.items():
        a = np.full(len(n), np.nan)
        for s, ns in enumerate(n):
            f0 = float(k) * ns / 60.0
            if f0 <= f[-1]:
                a[s] = amplitude_at(f, A[s], f0, half_width_bins)[1]
        out[name] = a
    return out


def _order_lines(ax, n, orders, f_top):
    for name, k in orders.items():
        mesh = name.startswith("mesh")
        ax.plot(n, k * n / 60.0, ls="-" if mesh else "--", color="w" if mesh else "0.85", lw=0.8)
        x = min(n[-1], f_top * 60.0 / k) if k > 0 else n[-1]
        ax.annotate(name, (x, k * x / 60.0), color="w", fontsize=7, ha="right", va="bottom")


def plot_order_map(speeds_rpm, f, amp, orders: dict, out_path, title: str, unit: str = "N",
                   f_max: float | None = None) -> Path:
    """Order map of one signal (module docstring) as a PNG at `out_path`."""
    plt = _plt()
    n, f, A = _check(speeds_rpm, f, amp)
    f_top = float(f[-1] if f_max is None else min(f_max, f[-1]))
    sel = f <= f_top
    ref = float(np.nanmax(A[:, sel])) if np.any(A[:, sel] > 0) else 1.0
    dB = 20 * np.log10(np.maximum(A[:, sel], ref * 10 ** (-ORDER_MAP_RANGE_DB / 20)) / ref)
    fig, ax = plt.subplots(figsize=(8, 6))
    # one cell per speed and bin, centred on them
    pc = ax.pcolormesh(n, f[sel], dB.T, shading="nearest", cmap="viridis", vmin=-ORDER_MAP_RANGE_DB, vmax=0.0)
    fig.colorbar(pc, ax=ax, label=f"amplitude [dB re {ref:.3g} {unit}]")
    _order_lines(ax, n, orders, f_top)
    ax.set_xlim(n[0] - 0.5 * (n[1] - n[0]), n[-1] + 0.5 * (n[-1] - n[-2]))
    ax.set_ylim(0, f_top)
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(title)
    out_path = Path(out_path)
    return _save(fig, out_path.parent, out_path.name)


def plot_waterfall(speeds_rpm, f, amp, orders: dict, out_path, title: str, unit: str = "N",
                   f_max: float | None = None) -> Path:
    """Waterfall of one signal (module docstring) as a PNG at `out_path`: spectra stacked by
    speed (height scaled to 1.5 speed steps at the largest amplitude), order frequencies dotted."""
    plt = _plt()
    n, f, A = _check(speeds_rpm, f, amp)
    f_top = float(f[-1] if f_max is None else min(f_max, f[-1]))
    sel = f <= f_top
    peak = float(np.nanmax(A[:, sel])) or 1.0
    scale = 1.5 * float(np.min(np.diff(n))) / peak
    fig, ax = plt.subplots(figsize=(8, 7))
    for s in range(len(n))[::-1]:
        y = n[s] + scale * A[s, sel]
        ax.fill_between(f[sel], n[s], y, color="w", zorder=len(n) - s)
        ax.plot(f[sel], y, color="k", lw=0.6, zorder=len(n) - s)
    for name, k in orders.items():
        fo = k * n / 60.0
        ok = fo <= f_top
        ax.plot(fo[ok], n[ok], ":" if name.startswith("engine") else "-", color="tab:red", lw=0.8,
                zorder=len(n) + 1)
    ax.set_xlim(0, f_top)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"engine speed [r/min] (spectra: {1 / scale:.3g} {unit} per r/min)")
    ax.set_title(title)
    out_path = Path(out_path)
    return _save(fig, out_path.parent, out_path.name)
