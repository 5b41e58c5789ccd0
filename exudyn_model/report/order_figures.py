"""The order-tracking figure of a run-up and its table (report.order_tracking).

One row per signal (the mesh forces and a support force): left the order map (order
spectrum of every block of revolutions against the block's speed, amplitude in dB re the
largest), with the engine firing orders and the mesh orders drawn; right the tracked
amplitudes of the engine orders and the mesh orders against speed. Matplotlib (Agg) is
imported inside the function only (a heavy import; the module imports fast).
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from exudyn_model.config.files import write_atomic
from exudyn_model.report.order_tracking import OrderTrack


def order_label(order: float, mesh: dict[str, float]) -> str:
    """'EO 4' for an engine order, 'pair1 x2 (66)' for a mesh harmonic."""
    for name, m in mesh.items():
        h = order / m
        if abs(h - round(h)) < 1e-9 and round(h) >= 1:
            return f"{name} x{round(h)} ({order:.4g})" if round(h) > 1 else f"{name} mesh ({order:.4g})"
    return f"EO {order:g}"


def order_tracking_figure(tracks: dict[str, OrderTrack], mesh: dict[str, float], out_dir,
                          name: str = "order_tracking.png", max_order: float | None = None) -> Path:
    """Write the figure (module docstring) of `tracks` {signal: OrderTrack} into out_dir/name.
    mesh: {pair: mesh order}; max_order: the order map's upper limit (default 2.2 x the
    highest mesh order)."""
    import matplotlib  # heavy optional import: only when a figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    top = max_order or 2.2 * max(mesh.values())
    fig, axes = plt.subplots(len(tracks), 2, figsize=(13, 3.6 * len(tracks)), squeeze=False)
    for (sig, tr), (a0, a1) in zip(tracks.items(), axes):
        keep = tr.map_orders <= top
        amp = tr.map_amplitude[:, keep]
        db = 20 * np.log10(np.maximum(amp, 1e-12) / max(amp.max(), 1e-12))
        mesh_img = a0.pcolormesh(tr.speed_rpm, tr.map_orders[keep], db.T, shading="nearest", vmin=-60, vmax=0,
                                 cmap="viridis")
        for o in np.arange(4.0, top, 4.0):
            a0.axhline(o, color="w", lw=0.4, alpha=0.35)
        for pn, m in mesh.items():
            for h in (1, 2):
                if h * m <= top:
                    a0.axhline(h * m, color="r", lw=0.8, ls="--", alpha=0.7)
                    a0.text(tr.speed_rpm[0], h * m, f" {pn} x{h}", color="r", fontsize=7, va="bottom")
        a0.set(xlabel="engine speed [r/min]", ylabel="order (per input revolution)", title=f"{sig}: order map")
        fig.colorbar(mesh_img, ax=a0, label="dB re max")
        unit = "N"
        for j, o in enumerate(tr.orders):
            a1.plot(tr.speed_rpm, tr.amplitude[:, j] / 1e3, label=order_label(o, mesh),
                    ls="-" if order_label(o, mesh).startswith("EO") else "--")
        a1.set(xlabel="engine speed [r/min]", ylabel=f"amplitude [k{unit}]", title=f"{sig}: order tracks")
        a1.grid(alpha=0.3)
        a1.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    p = Path(out_dir) / name
    p.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(p, lambda f: fig.savefig(f, format="png", dpi=110, bbox_inches="tight"))
    plt.close(fig)
    return p


def order_table_csv(tracks: dict[str, OrderTrack], mesh: dict[str, float]) -> str:
    """CSV text: signal, order, label, speed_rpm, t_s, amplitude (the signal's unit, N)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["signal", "order", "label", "speed_rpm", "t_s", "amplitude_N"])
    for sig, tr in tracks.items():
        for j, o in enumerate(tr.orders):
            for s, t, a in zip(tr.speed_rpm, tr.t_mid, tr.amplitude[:, j]):
                w.writerow([sig, f"{o:.6g}", order_label(o, mesh), f"{s:.3f}", f"{t:.5f}", f"{a:.6g}"])
    return buf.getvalue()


def order_peaks(tracks: dict[str, OrderTrack], mesh: dict[str, float]) -> list[dict]:
    """The largest amplitude of every tracked order of every signal, with the speed where it occurs."""
    out = []
    for sig, tr in tracks.items():
        for j, o in enumerate(tr.orders):
            i = int(np.argmax(tr.amplitude[:, j]))
            out.append({"signal": sig, "order": float(o), "label": order_label(o, mesh),
                        "peak_N": float(tr.amplitude[i, j]), "at_rpm": float(tr.speed_rpm[i])})
    return out
