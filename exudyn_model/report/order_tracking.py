"""Order tracking of a run-up: order amplitudes against the instantaneous speed.

Computed order tracking (COT; Fyfe & Munck, Mech. Syst. Signal Process. 11 (1997) 187;
Brandt, *Noise and Vibration Analysis*, 2011, ch. 12): the signal x(t) is resampled at
uniform increments of the shaft angle phi (``samples_per_rev`` per revolution; the
instants t(phi) by inverting the monotonic phi(t), x at those instants by a cubic
spline), so every order k (k cycles per revolution) becomes a fixed "frequency" in the
angle domain. The angle record is cut into blocks of ``revs_per_block`` revolutions
(overlap ``overlap``); in each block

    A_k = 2 |sum_n w_n x_n exp(-i k phi_n)| / sum_n w_n        (Hann window w)

is the amplitude of order k, evaluated at the exact order (no scalloping loss: a
component at order k of amplitude A gives A, whatever k; other orders leak in by less
than the Hann side lobes when they are more than 2 / revs_per_block away). The block's
speed is its mean speed (angle span / time span). The full order spectrum of each block
(FFT, bins 1 / revs_per_block apart, Hann amplitude-corrected) is the order map.

The angle comes from the speed signal of the input gear (``omega:<input gear>``,
integrated with the trapezoidal rule), so engine orders are orders of the input shaft;
mesh orders are z_pinion x (pinion shaft speed / input speed). Units: the signal's; speed
in r/min, t in s.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exudyn_model.config.speed_ramp import RPM


@dataclass(frozen=True)
class OrderTrack:
    """Order tracks of one signal. t_mid [s], speed_rpm: per block; orders: the tracked
    orders; amplitude: (n_blocks, n_orders), the signal's unit; map_orders, map_amplitude:
    the order spectrum of every block (n_blocks, n_bins)."""

    t_mid: np.ndarray
    speed_rpm: np.ndarray
    orders: np.ndarray
    amplitude: np.ndarray
    map_orders: np.ndarray
    map_amplitude: np.ndarray


def shaft_angle(t, omega) -> np.ndarray:
    """phi(t) = int omega dt [rad], phi(t_0) = 0 (trapezoidal rule)."""
    t, w = np.asarray(t, float), np.asarray(omega, float)
    return np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))])


def resample_to_angle(t, x, phi, samples_per_rev: int = 512):
    """(phi_u [rad], t_u [s], x_u): x at uniform angle steps 2 pi / samples_per_rev over the
    record (phi must increase strictly, or decrease strictly: a run-down is tracked by |phi|)."""
    t, x, phi = (np.asarray(v, float) for v in (t, x, phi))
    if not (len(t) == len(x) == len(phi) and len(t) >= 8):
        raise ValueError(f"t, x and phi need the same length >= 8, got {len(t)}, {len(x)}, {len(phi)}")
    if not (isinstance(samples_per_rev, int) and samples_per_rev >= 8):
        raise ValueError(f"samples_per_rev must be an integer >= 8, got {samples_per_rev!r}")
    d = np.diff(phi)
    if np.all(d < 0):
        phi = -phi
    elif not np.all(d > 0):
        raise ValueError("the shaft angle must be strictly monotonic over the record (the shaft must not stop)")
    dphi = 2.0 * np.pi / samples_per_rev
    phi_u = phi[0] + dphi * np.arange(int(np.floor((phi[-1] - phi[0]) / dphi)) + 1)
    t_u = np.interp(phi_u, phi, t)
    # scipy.interpolate costs the run-up program ~0.4 s of start-up (its --help included); only this needs it
    from scipy.interpolate import CubicSpline

    return phi_u, t_u, CubicSpline(t, x)(t_u)


def order_track(t, x, phi, orders, *, revs_per_block: float = 4.0, overlap: float = 0.5,
                samples_per_rev: int = 512) -> OrderTrack:
    """Computed order tracking of x(t) against the shaft angle phi(t) (module docstring).
    orders: the orders to track (cycles per revolution, <= samples_per_rev / 2)."""
    orders = np.atleast_1d(np.asarray(orders, float))
    if not revs_per_block > 0:
        raise ValueError(f"revs_per_block must be > 0, got {revs_per_block!r}")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap!r}")
    if np.any(orders <= 0) or np.any(orders > samples_per_rev / 2):
        raise ValueError(f"orders must be in (0, samples_per_rev / 2 = {samples_per_rev / 2:g}], got {orders}")
    phi_u, t_u, x_u = resample_to_angle(t, x, phi, samples_per_rev)
    n = int(round(revs_per_block * samples_per_rev))
    if n > len(phi_u):
        raise ValueError(f"the record has {len(phi_u) / samples_per_rev:.2f} revolutions, fewer than "
                         f"revs_per_block = {revs_per_block:g}")
    hop = max(1, int(round(n * (1.0 - overlap))))
    starts = np.arange(0, len(phi_u) - n + 1, hop)
    w = np.hanning(n)
    rel = phi_u[:n] - phi_u[0]  # the angle in the block
    kernel = np.exp(-1j * np.multiply.outer(rel, orders))  # (n, n_orders)
    amps, maps, t_mid, speed = [], [], [], []
    for s in starts:
        blk = x_u[s:s + n]
        blk = (blk - blk.mean()) * w
        amps.append(2.0 * np.abs(blk @ kernel) / w.sum())
        maps.append(2.0 * np.abs(np.fft.rfft(blk)) / w.sum())
        t_mid.append(0.5 * (t_u[s] + t_u[s + n - 1]))
        speed.append((phi_u[s + n - 1] - phi_u[s]) / (t_u[s + n - 1] - t_u[s]) / RPM)
    map_orders = np.fft.rfftfreq(n, 1.0 / samples_per_rev)
    return OrderTrack(np.array(t_mid), np.array(speed), orders, np.array(amps), map_orders, np.array(maps))


def engine_orders(max_order: float = 24.0, step: float = 4.0) -> np.ndarray:
    """The firing orders of the V8 (4, 8, 12, ... up to max_order)."""
    return step * np.arange(1, int(max_order // step) + 1)


def pair_orders(meta: dict) -> dict[str, float]:
    """Mesh order of each gear pair against the input shaft: z_pinion |w_pinion shaft / w_input|
    (from a run's metadata: teeth, gear_shaft, the operating point's shaft speeds)."""
    op = meta["operating_point"]
    w_in = abs(op["shaft_speeds_rad_s"][meta["gear_shaft"][meta["input_gear"]]])
    return {name: meta["teeth"][p["pinion"]] * abs(op["shaft_speeds_rad_s"][meta["gear_shaft"][p["pinion"]]]) / w_in
            for name, p in meta["pairs"].items()}


def support_signal(results) -> str:
    """The support-force signal tracked by default: the radial force (x) of the bearing with the
    largest dynamic force (std over the run)."""
    keys = [k for k in results.signals if k.startswith("bearing:") and k.endswith(":Fx")]
    if not keys:
        raise ValueError("the run has no bearing force signal")
    return max(keys, key=lambda k: float(np.std(results[k])))


def result_order_tracks(results, signals=None, orders=None, t_start: float = 0.0, **kw) -> dict[str, OrderTrack]:
    """Order tracks of a run's signals (default: the first pair's mesh force and the support force
    of :func:`support_signal`) against the input gear's angle, at the engine orders 2, 4, 8, 12 and
    the mesh orders and their second harmonics (default `orders`), from t >= t_start [s]."""
    meta = results.meta
    if signals is None:
        signals = [f"mesh:{p}:force" for p in meta["pairs"]] + [support_signal(results)]
    mesh = pair_orders(meta)
    if orders is None:
        orders = sorted({2.0, 4.0, 8.0, 12.0} | set(mesh.values()) | {2 * v for v in mesh.values()})
    m = results.t >= t_start
    t = results.t[m]
    phi = shaft_angle(t, results[f"omega:{meta['input_gear']}"][m])
    return {s: order_track(t, results[s][m], phi, orders, **kw) for s in signals}
