"""Campbell (interference) diagram, order-crossing finder and resonance table, from arrays.

Inputs are plain arrays (exudyn_model.system.campbell computes them): the engine speeds
n [r/min] (ascending), the tracked mode frequencies F (n_s, n_m) [Hz] and the excitation
orders {name: k} per engine revolution; an order line is f = k n / 60.

Crossings: for each mode j and order k, g(n) = F_j(n) - k n / 60 changes sign between two
consecutive speeds; the crossing speed is the zero of g interpolated linearly between them
(exact for a mode whose frequency is linear in n over the step; for a curved track the
error is O(step^2 F'') and stays within one speed step).

Resonances: a crossing is a resonance when the response at that order peaks there, i.e.
some signal's order amplitude A(n) (exudyn_model.report.waterfall.order_amplitudes) has a
peak within ``window_steps`` speed steps w of the crossing speed: a speed (not at either end of
the sweep) where A is the largest within +-w steps and at least ``prominence`` times the
median of A over the sweep. One peak of one order is one resonance: of the crossings that
claim it, the one nearest to the peak's speed (modes lie closer together than the speed
resolution of a sweep, so several crossings fall within reach of one peak). The table
row names the source (the order: engine order or the mesh order of a pair), the mode (its
label and frequency at the crossing), the crossing and peak speeds, and the signal with
the most prominent peak.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from exudyn_model.report.figures import _plt, _save

DEFAULT_PROMINENCE = 2.0  # a resonance peak stands at least 2x above the order's median amplitude
DEFAULT_WINDOW_STEPS = 2  # the peak lies within 2 speed steps of the crossing


@dataclass(frozen=True)
class Crossing:
    """An order line meeting a mode: source (order name), order [per rev], mode (column),
    speed_rpm [r/min], frequency_Hz (= order speed / 60), label of the mode."""

    source: str
    order: float
    mode: int
    speed_rpm: float
    frequency_Hz: float
    label: str = ""


@dataclass(frozen=True)
class Resonance:
    """A crossing where the response peaks (module docstring); amplitude in the signal's unit,
    prominence = peak amplitude / median of the order amplitude over the sweep."""

    source: str
    order: float
    mode: int
    label: str
    mode_frequency_Hz: float
    crossing_speed_rpm: float
    peak_speed_rpm: float
    peak_frequency_Hz: float
    signal: str
    amplitude: float
    prominence: float


def _speeds(speeds_rpm) -> np.ndarray:
    n = np.asarray(speeds_rpm, float)
    if n.ndim != 1 or len(n) < 2 or np.any(np.diff(n) <= 0) or not np.all(np.isfinite(n)):
        raise ValueError(f"speeds_rpm must be at least two finite ascending speeds, got {speeds_rpm!r}")
    return n


def find_crossings(speeds_rpm, frequencies, orders: dict, labels=None, f_max: float | None = None) -> list[Crossing]:
    """Every crossing of an order line with a mode track (module docstring), by speed.
    frequencies (n_s, n_m) [Hz]; labels: one per mode (optional); f_max [Hz]: ignore crossings above."""
    n = _speeds(speeds_rpm)
    F = np.asarray(frequencies, float)
    if F.ndim != 2 or F.shape[0] != len(n):
        raise ValueError(f"frequencies must be (n_speeds, n_modes) = ({len(n)}, m), got {F.shape}")
    out = []
    for source, k in orders.items():
        g = F - float(k) * n[:, None] / 60.0
        for j in range(F.shape[1]):
            gj = g[:, j]
            for s in range(len(n) - 1):
                a, b = gj[s], gj[s + 1]
                if not (np.isfinite(a) and np.isfinite(b)):
                    continue
                if a == 0.0 and s == 0:
                    t = 0.0
                elif a * b < 0 or (b == 0.0 and a != 0.0):
                    t = a / (a - b)
                else:
                    continue
                nc = n[s] + t * (n[s + 1] - n[s])
                fc = float(k) * nc / 60.0
                if f_max is None or fc <= f_max:
                    out.append(Crossing(source, float(k), j, float(nc), float(fc),
                                        "" if labels is None else str(labels[j])))
    return sorted(out, key=lambda c: (c.speed_rpm, c.frequency_Hz))


def resonances(crossings, speeds_rpm, order_amplitudes: dict, window_steps: int = DEFAULT_WINDOW_STEPS,
               prominence: float = DEFAULT_PROMINENCE) -> list[Resonance]:
    """The crossings where the response peaks (module docstring). order_amplitudes:
    {signal: {source: (n_s,) amplitude at that order per speed}}."""
    n = _speeds(speeds_rpm)
    if not prominence > 0:
        raise ValueError(f"prominence must be > 0, got {prominence!r}")
    if not (isinstance(window_steps, int) and window_steps >= 0):
        raise ValueError(f"window_steps must be an integer >= 0, got {window_steps!r}")
    step = float(np.max(np.diff(n)))
    w = window_steps
    found = {}
    for c in crossings:
        near = np.flatnonzero(np.abs(n - c.speed_rpm) <= w * step + 1e-9 * step)
        near = near[(near > 0) & (near < len(n) - 1)]  # a maximum at an end of the sweep is no peak
        best = None
        for signal, per_order in order_amplitudes.items():
            A = np.asarray(per_order.get(c.source, ()), float)
            if A.shape != n.shape or not np.any(np.isfinite(A)):
                continue
            med = float(np.nanmedian(A))
            for i in near:
                # a peak: the largest amplitude within +-w steps, prominent against the median
                if A[i] > 0 and A[i] >= np.nanmax(A[max(i - w, 0):i + w + 1]) and A[i] >= prominence * med:
                    p = A[i] / med if med > 0 else np.inf
                    if best is None or p > best[0]:
                        best = (p, signal, i, A[i])
        if best is None:
            continue
        p, signal, i, a = best
        r = Resonance(c.source, c.order, c.mode, c.label, c.frequency_Hz, c.speed_rpm, float(n[i]),
                      float(c.order * n[i] / 60.0), signal, float(a), float(p))
        # one peak of one order is one resonance: the crossing nearest to it
        old = found.get((c.source, i))
        if old is None or abs(c.speed_rpm - n[i]) < abs(old.crossing_speed_rpm - n[i]):
            found[(c.source, i)] = r
    return sorted(found.values(), key=lambda r: (r.crossing_speed_rpm, r.source))


def resonance_rows(rows) -> list[dict]:
    """The resonances as JSON-able dicts."""
    return [asdict(r) for r in rows]


def resonance_table_md(rows, unit: str = "N") -> str:
    """A markdown table of the resonances (one line each, by speed)."""
    head = ("| source | order | mode | mode f [Hz] | crossing [r/min] | peak [r/min] | signal | "
            f"amplitude [{unit}] | x median |\n|---|---|---|---|---|---|---|---|---|\n")
    lines = [f"| {r.source} | {r.order:.3g} | {r.label or r.mode} | {r.mode_frequency_Hz:.1f} | "
             f"{r.crossing_speed_rpm:.0f} | {r.peak_speed_rpm:.0f} | {r.signal} | {r.amplitude:.4g} | "
             f"{r.prominence:.1f} |" for r in sorted(rows, key=lambda r: r.crossing_speed_rpm)]
    return head + ("\n".join(lines) if lines else "| (none) | | | | | | | | |") + "\n"


def modes_table_md(speeds_rpm, frequencies, labels, mac=None) -> str:
    """A markdown table of the tracked modes: label, frequency at the first and last speed [Hz],
    their change [%] (whirl split, spin softening of the bearings) and the smallest MAC along."""
    n = _speeds(speeds_rpm)
    F = np.asarray(frequencies, float)
    head = (f"| mode | label | f at {n[0]:.0f} r/min [Hz] | f at {n[-1]:.0f} r/min [Hz] | change [%] | min MAC |\n"
            "|---|---|---|---|---|---|\n")
    lines = []
    for j in range(F.shape[1]):
        m = "" if mac is None else f"{float(np.min(np.asarray(mac)[:, j])):.3f}"
        change = 100 * (F[-1, j] / F[0, j] - 1)
        lines.append(f"| {j} | {labels[j]} | {F[0, j]:.1f} | {F[-1, j]:.1f} | {change:+.2f} | {m} |")
    return head + "\n".join(lines) + "\n"


_KIND_COLORS = {"mesh": "tab:red", "torsion": "tab:purple", "bending": "tab:blue", "bearing": "tab:green",
                "axial": "tab:olive", "other": "tab:gray"}


def label_kind(label: str) -> str:
    """The first word of a mode label (mesh, torsion, bending, bearing, axial, other)."""
    k = str(label).split(" ", 1)[0]
    return k if k in _KIND_COLORS else "other"


def plot_campbell(speeds_rpm, frequencies, labels, orders: dict, out_path, f_max: float | None = None,
                  marks=(), title: str = "Campbell diagram of the running train") -> Path:
    """Campbell diagram: the mode tracks (coloured by the kind of their label, each labelled with its
    number and label in the right margin), the order lines (engine orders grey dashed, mesh orders
    black), `marks` (Crossing or Resonance) circled at their crossing."""
    plt = _plt()
    n = _speeds(speeds_rpm)
    F = np.asarray(frequencies, float)
    f_top = float(np.nanmax(F)) if f_max is None else float(f_max)
    fig, ax = plt.subplots(figsize=(10, 7))
    seen, shown = set(), []
    for j in range(F.shape[1]):
        if np.nanmin(F[:, j]) > f_top:
            continue
        kind = label_kind(labels[j])
        ax.plot(n, F[:, j], color=_KIND_COLORS[kind], lw=1.0, label=None if kind in seen else kind)
        seen.add(kind)
        if F[-1, j] <= f_top:
            shown.append(j)
    # each mode's label in the right margin, spread to at least 1/45 of the height apart
    gap = f_top / 45.0
    y_text = []
    for j in sorted(shown, key=lambda j: F[-1, j]):
        y_text.append((j, max(F[-1, j], y_text[-1][1] + gap) if y_text else F[-1, j]))
    for j, y in y_text:
        ax.annotate(f"{j} {labels[j]}", (n[-1], F[-1, j]), xytext=(n[-1] + 0.03 * (n[-1] - n[0]), y),
                    fontsize=6, va="center", color=_KIND_COLORS[label_kind(labels[j])], annotation_clip=False,
                    arrowprops={"arrowstyle": "-", "lw": 0.4, "color": "0.6"})
    for name, k in orders.items():
        mesh = name.startswith("mesh")
        ax.plot(n, k * n / 60.0, ls="-" if mesh else "--", color="k" if mesh else "0.6", lw=1.2 if mesh else 0.8)
        x = min(n[-1], f_top * 60.0 / k) if k > 0 else n[-1]
        ax.annotate(name, (x, k * x / 60.0), fontsize=7, ha="right", va="bottom")
    for m in marks:  # at the crossing (a Resonance's crossing speed)
        s = getattr(m, "crossing_speed_rpm", None) or m.speed_rpm
        ax.plot([s], [m.order * s / 60.0], "o", mfc="none", mec="red", ms=9)
    ax.set_xlim(n[0], n[-1])
    ax.set_ylim(0, f_top)
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize=8)
    out_path = Path(out_path)
    return _save(fig, out_path.parent, out_path.name)
