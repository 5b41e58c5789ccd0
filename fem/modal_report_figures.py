"""Figures and the Markdown section of a ``fem.modal_report.ModalReport``.

Mode shapes are drawn as beam kinematics along the axis (``axis_line``: mean
lateral, axial displacement and twist of each cross-section station, the
same decomposition as ``fem.modal.mode_participation``), coloured by mode
type. matplotlib is imported lazily with the Agg backend (headless).
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

TYPE_COLORS = {"bending": "tab:blue", "torsion": "tab:red", "axial": "tab:green", "other": "tab:gray",
               "rigid": "black"}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def axis_line(nodes: np.ndarray, shapes: np.ndarray, n_bins: int = 80):
    """Beam kinematics of each shape along z: (z (s,) [m], U (k, s, 4)) with the
    mean u_x, u_y, u_z of the nodes of each station and the twist
    sum(x u_y - y u_x) / sum(x^2 + y^2) [rad per unit shape]. Stations are the
    node planes of a structured mesh, else n_bins equal bins in z."""
    X = np.asarray(nodes, float)
    zu, inv = np.unique(np.round(X[:, 2], 9), return_inverse=True)
    if zu.size > 2 * n_bins:
        edges = np.linspace(zu[0], zu[-1], n_bins + 1)
        inv = np.clip(np.searchsorted(edges, X[:, 2], side="right") - 1, 0, n_bins - 1)
        zu = 0.5 * (edges[1:] + edges[:-1])
    cnt = np.maximum(np.bincount(inv, minlength=zu.size), 1)
    U = np.asarray(shapes, float).reshape(len(X), 3, -1)
    x, y = X[:, 0:1], X[:, 1:2]

    def bsum(a):
        return np.stack([np.bincount(inv, weights=col, minlength=zu.size) for col in a.T], axis=1)
    mean = [bsum(U[:, d]) / cnt[:, None] for d in range(3)]
    r2 = np.bincount(inv, weights=(x**2 + y**2).ravel(), minlength=zu.size)
    twist = bsum(x * U[:, 1] - y * U[:, 0]) / np.maximum(r2, 1e-300)[:, None]
    return zu, np.stack(mean + [twist], axis=-1).transpose(1, 0, 2)


def dominant_line(U: np.ndarray, kind: str, radius: float) -> tuple[np.ndarray, str]:
    """One curve (s,) of a station array U (s, 4), normalised to max |.| = 1:
    bending -> lateral displacement along its principal direction, torsion ->
    twist x radius, axial -> u_z; 'other' -> the largest of the three."""
    _, _, vt = np.linalg.svd(U[:, :2], full_matrices=False)
    lines = {"bending": U[:, :2] @ vt[0], "torsion": U[:, 3] * radius, "axial": U[:, 2]}
    if kind not in lines:
        kind = max(lines, key=lambda k: np.abs(lines[k]).max())
    v = lines[kind]
    peak = np.abs(v).max()
    return (v / peak if peak > 0 else v), kind


def plot_mode_shapes(report, path, n_modes: int = 8, cases=("free", "springs")):
    """Axis-line shapes of the first n_modes of each case (columns)."""
    plt = _plt()
    radius = float(np.hypot(report.mesh.nodes[:, 0], report.mesh.nodes[:, 1]).max())
    fig, axes = plt.subplots(n_modes, len(cases), figsize=(5.5 * len(cases), 1.25 * n_modes + 0.6),
                             sharex=True, squeeze=False)
    for j, key in enumerate(cases):
        c = report.cases[key]
        k = min(n_modes, c.frequencies.size)
        z, U = axis_line(report.mesh.nodes, c.shapes[:, :k])
        axes[0, j].set_title(c.title, fontsize=9)
        for i in range(n_modes):
            ax = axes[i, j]
            for zc in report.interface_centers[:, 2]:
                ax.axvline(1e3 * zc, color="0.85", lw=0.8, zorder=0)
            if i >= k:
                ax.axis("off")
                continue
            t = c.types[i] if c.types else "other"
            v, comp = dominant_line(U[i], t, radius)
            ax.plot(1e3 * z, v, color=TYPE_COLORS.get(t, "tab:gray"), lw=1.6)
            ax.axhline(0, color="0.6", lw=0.5)
            ax.set_ylim(-1.15, 1.15)
            ax.set_yticks([])
            ax.text(0.01, 0.92, f"{i + 1}: {c.frequencies[i]:.0f} Hz, {t} ({comp})", transform=ax.transAxes,
                    fontsize=8, va="top")
        axes[-1, j].set_xlabel("z [mm] (grey: interfaces)")
    fig.tight_layout()
    return _save(fig, path)


def plot_campbell(report, path):
    """Natural frequencies on bearing springs vs engine speed with the excitation orders."""
    plt = _plt()
    cd = report.campbell
    fig, ax = plt.subplots(figsize=(7.5, 5))
    c = report.cases["springs"]
    f_top = 1.2 * report.settings.f_max
    for i in range(cd.natural.shape[1]):
        t = c.types[i] if c.types else "other"
        ax.plot(cd.speeds, cd.natural[:, i], color=TYPE_COLORS.get(t, "tab:gray"), lw=1.0)
    for (label, _), k in zip(report.orders, range(cd.orders.size)):
        ax.plot(cd.speeds, cd.excitation[:, k], "--", lw=0.9, label=label)
    for o, m, v, f in cd.crossings:
        ax.plot(v, f, "ko", ms=3)
    for t, col in TYPE_COLORS.items():
        if t in c.types:
            ax.plot([], [], color=col, label=f"mode: {t}")
    ax.set_xlim(cd.speeds[0], cd.speeds[-1])
    ax.set_ylim(0, f_top)
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(f"{report.name}: Campbell diagram ({c.title}; body speed = {report.speed_ratio:.4g} x engine)",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_mac(report, path, key: str = "cb_vs_rbe2"):
    """MAC matrix image (reference rows, candidate columns) with values."""
    plt = _plt()
    c = report.comparisons[key]
    A = c.mac
    fig, ax = plt.subplots(figsize=(1.0 + 0.55 * A.shape[1], 1.0 + 0.5 * A.shape[0]))
    im = ax.imshow(A, vmin=0, vmax=1, cmap="viridis")
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            ax.text(j, i, f"{A[i, j]:.2f}", ha="center", va="center", fontsize=6,
                    color="black" if A[i, j] > 0.5 else "white")
    ax.set_xticks(range(A.shape[1]), [f"{j + 1}" for j in range(A.shape[1])], fontsize=7)
    ax.set_yticks(range(A.shape[0]), [f"{i + 1}: {f:.0f} Hz" for i, f in enumerate(c.f_reference)], fontsize=7)
    ax.set_xlabel(f"{c.candidate} mode")
    ax.set_ylabel(f"{c.reference} mode")
    ax.set_title(f"{report.name}: MAC ({c.weighting}-weighted), {c.candidate} vs {c.reference}", fontsize=9)
    fig.colorbar(im, ax=ax, shrink=0.8)
    fig.tight_layout()
    return _save(fig, path)


def plot_frequencies(report, path):
    """Stiffening by the RBE2 interfaces and the Craig-Bampton error per mode [%]."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for key, label, mk in (("rbe2_vs_free", "RBE2 interfaces vs none (full FE)", "o"),
                           ("cb_vs_rbe2", "Craig-Bampton vs full FE with RBE2", "s"),
                           ("cb_springs_vs_springs", "CB with interfaces vs full FE, on springs", "^")):
        c = report.comparisons[key]
        ax.plot(c.f_reference, 100 * c.error, mk, label=label, ms=5)
    ax.axhline(0, color="0.5", lw=0.6)
    ax.axhline(1, color="tab:red", lw=0.6, ls=":")
    ax.set_xlabel("reference frequency [Hz]")
    ax.set_ylabel("frequency change [%]")
    ax.set_title(f"{report.name}: effect of interfaces and reduction (modes <= {report.settings.f_max:g} Hz)",
                 fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


# ------------------------------------------------------------------ Markdown
def _beam_value(beam: Mapping, case: str, types, i: int) -> str:
    """1D beam frequency of FE mode i by type rank (bending modes are pairs)."""
    b = beam.get(case)
    if not b or not types or types[i] not in ("bending", "torsion", "axial"):
        return "–"
    t = types[i]
    rank = sum(1 for x in types[:i] if x == t)
    if t == "bending":
        vals = sorted(b.get("bending_x", []) + b.get("bending_y", [])) if "bending_x" in b else \
            [v for v in b.get("bending", []) for _ in (0, 1)]
    else:
        vals = b.get(t, [])
    return f"{vals[rank]:.1f}" if rank < len(vals) else "–"


def _inverse(pairs: np.ndarray) -> dict[int, int]:
    return {int(j): i for i, j in enumerate(pairs)}


def markdown_section(report, figures: Mapping[str, str]) -> str:
    """The report's Markdown section (tables; `figures`: label -> relative path)."""
    r, f_max = report, report.settings.f_max
    L = [f"## {r.name}", ""]
    L.append(f"Mesh: {r.mesh.n_nodes} nodes, {r.mesh.n_elements} {r.mesh.element_type} elements, "
             f"{r.mesh.n_dofs} DOF; interfaces (RBE2, first = FFRF reference): {', '.join(r.interfaces)}; "
             f"Craig-Bampton: {r.n_eigenmodes} fixed-interface modes + {r.n_static} static "
             f"modes.")
    ex = r.exact
    L.append(f"Mass {r.mass:.4f} kg" + (f" (exact geometry {ex['mass']:.4f} kg)" if "mass" in ex else "")
             + f"; inertia about the axis {r.axial_inertia:.5g} kg m^2"
             + (f" (exact {ex['inertia_axis']:.5g})" if "inertia_axis" in ex else "")
             + f"; centre of mass {np.round(1e3 * np.asarray(r.center_of_mass), 3).tolist()} mm; inertia tensor "
             f"about it [kg m^2]: {np.round(np.asarray(r.inertia), 6).tolist()}.")
    L += ["", f"### Free-free modes up to {f_max:g} Hz: interfaces and reduction", "",
          "| # | type | no interfaces [Hz] | 1D beam [Hz] | RBE2 interfaces [Hz] | stiffening [%] | "
          "Craig-Bampton [Hz] | CB error [%] | MAC |", "|---|---|---|---|---|---|---|---|---|"]
    fr, cb = r.comparisons["rbe2_vs_free"], r.comparisons["cb_vs_rbe2"]
    free, rbe = r.cases["free"], r.cases["rbe2"]
    rows = [(i, int(fr.pairs[i])) for i in range(fr.pairs.size)]
    rows += [(None, j) for j in range(cb.pairs.size) if j not in _inverse(fr.pairs)]
    for i, j in rows:
        t = rbe.types[j] if rbe.types else ""
        a = f"{free.frequencies[i]:.1f}" if i is not None else "–"
        st = f"{100 * fr.error[i]:+.2f}" if i is not None else "–"
        beam = _beam_value(r.beam, "free", free.types, i) if i is not None else "–"
        if j < cb.pairs.size:
            c3 = f"{cb.f_candidate[j]:.1f} | {100 * cb.error[j]:+.3f} | {cb.mac_diagonal[j]:.4f}"
        else:
            c3 = "– | – | –"
        L.append(f"| {j + 1} | {t} | {a} | {beam} | {rbe.frequencies[j]:.1f} | {st} | {c3} |")
    L += ["", f"Craig-Bampton vs full FE with the same RBE2 interfaces, modes <= {f_max:g} Hz: max |error| "
          f"{100 * np.abs(cb.error).max(initial=0):.3f} %, min MAC (mass-weighted, degenerate pairs aligned) "
          f"{cb.mac_diagonal.min(initial=1):.4f}. Next modes above {f_max:g} Hz (RBE2 / CB): "
          + ", ".join(f"{a:.0f}/{b:.0f}" for a, b in zip(rbe.frequencies[rbe.upto(f_max).size:][:3],
                                                         r.cases['cb'].frequencies[rbe.upto(f_max).size:][:3]))
          + " Hz.", ""]
    L += _supported_tables(r, f_max)
    if r.static:
        s = r.static
        L += [f"Static check: {s['force']:.0f} N radial on seat {s['seat']}, {s['clamped']} clamped: seat "
              f"deflection full FE {1e6 * s['deflection_fe']:.4f} um, CB {1e6 * s['deflection_cb']:.4f} um "
              f"(relative difference of the master motion {s['rel_error']:.2e}).", ""]
    if r.campbell is not None:
        L += ["Resonance speeds (Campbell crossings, modes on bearing springs, engine speed "
              f"0-{r.settings.speed_max:g} r/min):", "", "| excitation | order | mode | speed [r/min] | f [Hz] |",
              "|---|---|---|---|---|"]
        label = {o: a for a, o in r.orders}
        sp = r.cases["springs"]
        for o, m, v, f in r.campbell.crossings:
            if v > 0:
                L.append(f"| {label.get(o, '')} | {o:.4g} | {m + 1} ({sp.types[m]}) | {v:.0f} | {f:.0f} |")
        L.append("")
    L += [f"![{k}]({p})" for k, p in figures.items() if str(p).endswith(".png")]
    L += [f"[{k}]({p})" for k, p in figures.items() if not str(p).endswith(".png")]
    L += ["", "Timings [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in r.timings.items()), ""]
    return "\n".join(L)


def _supported_tables(r, f_max: float) -> list[str]:
    L = ["### Supported modes", "", "| seat | k_1 [N/m] (along the angle) | k_2 [N/m] | angle [deg] | k_z [N/m] |",
         "|---|---|---|---|---|"]
    L += [f"| {s.seat} | {s.radial[0]:.4g} | {s.radial[1]:.4g} | {np.degrees(s.angle):.1f} | {s.axial:.4g} |"
          for s in r.supports]
    sp, fx = r.cases["springs"], r.cases["fixed"]
    cmp_ = r.comparisons["cb_springs_vs_springs"]
    L += ["", f"Torsion about the axis stays free ({sp.rigid} rigid-body mode(s) left out).", "",
          "| # | type | springs, full FE [Hz] | 1D beam [Hz] | springs, CB with RBE2 [Hz] | diff [%] | MAC | "
          "rigid bearings, full FE [Hz] | type | 1D beam [Hz] |", "|---|---|---|---|---|---|---|---|---|---|"]
    n = max(sp.upto(f_max).size, fx.upto(f_max).size)
    for i in range(n):
        a = (f"{sp.frequencies[i]:.1f} | {_beam_value(r.beam, 'springs', sp.types, i)} | "
             f"{cmp_.f_candidate[i]:.1f} | {100 * cmp_.error[i]:+.2f} | {cmp_.mac_diagonal[i]:.4f}"
             if i < cmp_.pairs.size else "– | – | – | – | –")
        t = sp.types[i] if i < cmp_.pairs.size else ""
        b = (f"{fx.frequencies[i]:.1f} | {fx.types[i]} | {_beam_value(r.beam, 'fixed', fx.types, i)}"
             if fx.frequencies[i] <= f_max else "– | – | –")
        L.append(f"| {i + 1} | {t} | {a} | {b} |")
    return L + [""]
