"""Modal analysis report of one solid body (shaft or crankshaft): free-free,
supported, RBE2-constrained and Craig-Bampton reduced modes, their comparison,
the 1D beam reference and Campbell data. Pure analysis: no Exudyn, no TOML.

Cases (all full-FE ones from the same K, M; ``fem.modal``):

* ``free``: free-free, no interfaces;
* ``rbe2``: free-free with every interface made rigid (RBE2,
  ``fem.reduction.rbe2_constraint_basis``): the reference for the reduction;
* ``cb``: the Craig-Bampton reduced body free-free (``CraigBamptonModel.free_modes``);
* ``springs``: bearings as springs, ``fixed``: bearings rigid (no interfaces);
* ``cb_springs``: the reduced body on the same springs (what the system model
  sees at standstill; small dense problem).

Supports: ``fem.modal_supports`` (springs / constraints on the mean
translation of a seat's interface nodes). Pairing of two models' modes:
``fem.modal_pairing`` (mass-weighted MAC after degenerate alignment).
Figures and the Markdown section: ``fem.modal_report_figures``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import json
import math
import time
from typing import Callable, Mapping, Sequence

import numpy as np

from fem.assembly import assemble
from fem.beam_reference import timoshenko_reference
from fem.export import write_vtu
from fem.geometry import ShaftGeometry
from fem.mesh import SolidMesh
from fem.modal import campbell, classify_modes
from fem.modal_full import full_fe_key, full_fe_results, static_master_displacement
from fem.modal_pairing import Comparison, compare
from fem.modal_report_figures import markdown_section, plot_campbell, plot_frequencies, plot_mac, plot_mode_shapes
from fem.modal_supports import SeatSupport, cb_supported_modes, seat_nodes
from fem.reduction import craig_bampton, node_dofs, rigid_body_inertia, rigid_map

CASES = ("free", "rbe2", "cb", "springs", "fixed", "cb_springs")
CASE_TITLES = {
    "free": "free-free, full FE, no interfaces",
    "rbe2": "free-free, full FE with RBE2 interfaces",
    "cb": "free-free, Craig-Bampton reduced",
    "springs": "on bearing springs, full FE, no interfaces",
    "fixed": "on rigid bearings, full FE, no interfaces",
    "cb_springs": "on bearing springs, Craig-Bampton reduced",
}


def _pos(name: str, v, unit: str) -> None:
    if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a finite number > 0 [{unit}], got {v!r}")


@dataclass(frozen=True)
class ModalReportSettings:
    """f_max [Hz] > 0: modes up to f_max are compared (default 5000: 1.5 x the
    train's highest excitation, the 2nd mesh harmonic 3130 Hz, rounded up);
    n_modes >= 4: elastic modes per full-FE solve (doubled until f_max is
    covered); degenerate_rtol in (0, 0.1): relative gap of a degenerate
    cluster; speed_max [r/min] > 0, n_speeds >= 2: Campbell speed axis;
    static_force [N] > 0: radial force of the static check (None: no check);
    static_seat: loaded interface (None: first gear seat, else the last)."""

    f_max: float = 5000.0
    n_modes: int = 16
    degenerate_rtol: float = 1e-4
    speed_max: float = 5000.0
    n_speeds: int = 201
    static_force: float | None = 1e4
    static_seat: str | None = None

    def __post_init__(self) -> None:
        _pos("f_max", self.f_max, "Hz")
        _pos("speed_max", self.speed_max, "r/min")
        if not (isinstance(self.n_modes, int) and self.n_modes >= 4):
            raise ValueError(f"n_modes must be an integer >= 4, got {self.n_modes!r}")
        if not (isinstance(self.n_speeds, int) and self.n_speeds >= 2):
            raise ValueError(f"n_speeds must be an integer >= 2, got {self.n_speeds!r}")
        if not (isinstance(self.degenerate_rtol, float) and 0 < self.degenerate_rtol < 0.1):
            raise ValueError(f"degenerate_rtol must be in (0, 0.1), got {self.degenerate_rtol!r}")
        if self.static_force is not None:
            _pos("static_force", self.static_force, "N")


@dataclass(frozen=True, eq=False)
class ModeSet:
    """One case: frequencies (n,) [Hz], types, full-field shapes (3N, n),
    M-orthonormal; rigid: number of rigid-body modes left out."""

    key: str
    frequencies: np.ndarray
    types: tuple[str, ...]
    shapes: np.ndarray
    rigid: int = 0

    @property
    def title(self) -> str:
        return CASE_TITLES.get(self.key, self.key)

    def upto(self, f_max: float) -> np.ndarray:
        return np.flatnonzero(self.frequencies <= f_max)


def static_check(K, nodes, interfaces, model, seat: str, force: float, master_fe=None) -> dict:
    """Reference interface clamped, radial force F_x on the master of `seat`:
    full FE with RBE2 interfaces vs the CB model (statically exact for master loads);
    master_fe: the full-FE master displacements if already known (fem.modal_full)."""
    names = [n for n, _ in interfaces]
    if list(model.interface_names) != names or seat not in names[1:]:
        raise ValueError(f"static_check: seat '{seat}' must be one of the interfaces {names[1:]} (not the "
                         f"clamped reference), and the model's interfaces must be {names}")
    j = names.index(seat)
    u_fe = np.asarray(master_fe if master_fe is not None else
                      static_master_displacement(K, nodes, interfaces, seat, force), dtype=float)
    # CB: the seat's 6 master motions per mode (rigid ring: exact least-squares fit of its nodes),
    # generalized force by virtual work, F delta u_x(master) = fg . delta q

    ring = np.asarray(interfaces[j][1])
    G = rigid_map(nodes[ring], nodes[ring].mean(axis=0))
    P = np.linalg.lstsq(G, np.asarray(model.mode_basis)[node_dofs(ring)], rcond=None)[0]  # (6, m)
    q = np.linalg.solve(model.stiffness_reduced, force * P[0])
    u_cb = P @ q
    return {"seat": seat, "clamped": names[0], "force": force, "master_fe": u_fe.tolist(), "master_cb": u_cb.tolist(),
            "deflection_fe": float(u_fe[0]), "deflection_cb": float(u_cb[0]),
            "rel_error": float(np.linalg.norm(u_cb - u_fe) / np.linalg.norm(u_fe))}


# ------------------------------------------------------------------ the report
@dataclass(frozen=True, eq=False)
class ModalReport:
    """Modal analysis of one body (all SI; frequencies in Hz).

    mass [kg], center_of_mass [m], inertia [kg m^2] tensor about the centre of
    mass, axial_inertia [kg m^2] about the body axis (z through x = y = 0);
    exact: mass properties of the ideal geometry (if known); cases: key ->
    ModeSet (CASES); comparisons: "cb_vs_rbe2", "rbe2_vs_free" (interface
    stiffening), "springs_vs_cb_springs"; beam: 1D Timoshenko reference
    frequencies [Hz] per case and kind; campbell: fem.modal.CampbellData over
    engine speed of the ``springs`` case; interface_centers (n_I, 3) [m]; orders: (label, order per engine
    revolution); static: the static-load check (or None); timings [s].
    """

    name: str
    mesh: SolidMesh
    settings: ModalReportSettings
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    axial_inertia: float
    cases: Mapping[str, ModeSet]
    comparisons: Mapping[str, Comparison]
    supports: tuple[SeatSupport, ...]
    interfaces: tuple[str, ...]
    interface_centers: np.ndarray
    n_eigenmodes: int
    speed_ratio: float
    orders: tuple[tuple[str, float], ...]
    campbell: object
    beam: Mapping[str, Mapping[str, list]] = field(default_factory=dict)
    exact: Mapping[str, float] = field(default_factory=dict)
    static: Mapping[str, object] | None = None
    timings: Mapping[str, float] = field(default_factory=dict)
    n_static: int = 0

    def to_dict(self) -> dict:
        """Plain JSON-ready dict (no shapes)."""
        f_max = self.settings.f_max
        cases = {k: {"title": c.title, "n_rigid": c.rigid, "frequencies": c.frequencies.tolist(),
                     "types": list(c.types), "n_upto_f_max": int(c.upto(f_max).size)} for k, c in self.cases.items()}
        comps = {k: {"reference": c.reference, "candidate": c.candidate, "weighting": c.weighting,
                     "pairs": c.pairs.tolist(), "f_reference": c.f_reference.tolist(),
                     "f_candidate": c.f_candidate.tolist(), "error": c.error.tolist(),
                     "max_abs_error": float(np.abs(c.error).max(initial=0.0)),
                     "mac_diagonal": c.mac_diagonal.tolist(), "min_mac_diagonal": float(c.mac_diagonal.min(initial=1)),
                     "mac": c.mac.tolist()} for k, c in self.comparisons.items()}
        cd = self.campbell
        return {
            "name": self.name, "f_max": f_max,
            "mesh": {"element_type": self.mesh.element_type, "n_nodes": self.mesh.n_nodes,
                     "n_elements": self.mesh.n_elements, "n_dofs": self.mesh.n_dofs},
            "mass": self.mass, "center_of_mass": np.asarray(self.center_of_mass).tolist(),
            "inertia_tensor_com": np.asarray(self.inertia).tolist(), "inertia_axis": self.axial_inertia,
            "exact": dict(self.exact), "interfaces": list(self.interfaces), "n_eigenmodes": self.n_eigenmodes,
            "n_static_modes": self.n_static,
            "n_cb_modes": int(self.cases["cb"].frequencies.size + 0) if "cb" in self.cases else 0,
            "supports": [{"seat": s.seat, "radial": [_num(v) for v in s.radial], "axial": _num(s.axial),
                          "angle": s.angle} for s in self.supports],
            "cases": cases, "comparisons": comps, "beam_reference": {k: dict(v) for k, v in self.beam.items()},
            "speed_ratio": self.speed_ratio, "orders": [{"label": a, "order": o} for a, o in self.orders],
            "campbell_crossings": [{"order": o, "mode": m, "speed_rpm": v, "frequency": f, "type":
                                    self.cases["springs"].types[m] if self.cases["springs"].types else ""}
                                   for o, m, v, f in (cd.crossings if cd is not None else ())],
            "static_check": dict(self.static) if self.static else None, "timings": dict(self.timings),
            "settings": {k: getattr(self.settings, k) for k in self.settings.__dataclass_fields__},
        }

    def to_json(self, path=None) -> str:
        text = json.dumps(self.to_dict(), indent=1, default=_plain)
        if path is not None:
            from pathlib import Path
            Path(path).write_text(text, encoding="utf-8")
        return text

    def write_vtu(self, path):
        """Mesh with the shapes of the free, rbe2, cb and springs modes <= f_max."""

        cols, labels = [], []
        for key in ("free", "rbe2", "cb", "springs"):
            c = self.cases.get(key)
            for i in (c.upto(self.settings.f_max) if c is not None else ()):
                cols.append(c.shapes[:, i])
                labels.append(f"{key}_{i + 1:02d}_{c.frequencies[i]:.0f}Hz_{c.types[i] if c.types else ''}")
        return write_vtu(path, self.mesh, np.column_stack(cols) if cols else None, labels or None)

    def plot_mode_shapes(self, path, n_modes: int = 8):
        return plot_mode_shapes(self, path, n_modes)

    def plot_campbell(self, path):
        return plot_campbell(self, path)

    def plot_mac(self, path):
        return plot_mac(self, path)

    def plot_frequencies(self, path):
        return plot_frequencies(self, path)

    def markdown(self, figures: Mapping[str, str] | None = None) -> str:
        return markdown_section(self, figures or {})


def _plain(o):
    """json default: numpy scalars and arrays as Python numbers and lists."""
    if isinstance(o, (np.generic, np.ndarray)):
        return o.tolist()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


def _num(v: float):
    return "inf" if math.isinf(v) else v


def run_modal_report(name: str, mesh: SolidMesh, material, interfaces: Sequence[tuple[str, np.ndarray]],
                     supports: Sequence[SeatSupport], *, n_eigenmodes: int = 12, model=None, geometry=None,
                     settings: ModalReportSettings = ModalReportSettings(), speed_ratio: float = 1.0,
                     orders: Sequence[tuple[str, float]] = (), exact: Mapping[str, float] | None = None,
                     K=None, M=None, progress: Callable[[str], None] | None = None,
                     cache: bool = False) -> ModalReport:
    """Run all cases of the module docstring for one body.

    interfaces: [(name, node indices)] exactly as for the reduction (first =
    FFRF reference); supports: bearing seats (interface names); model: a
    CraigBamptonModel of the same mesh/interfaces (e.g. from the pipeline
    cache; None = reduce here with n_eigenmodes); geometry: a ShaftGeometry
    for the beam reference (optional); orders: Campbell excitation orders
    per engine revolution, speed_ratio = body speed / engine speed; cache: load / store the
    full-FE results in the reduction cache (fem.modal_full; the reduced side is always recomputed).
    """

    if not isinstance(mesh, SolidMesh):
        raise ValueError(f"mesh must be a fem.mesh.SolidMesh, got {type(mesh).__name__}")
    interfaces = [(str(n), np.asarray(i, dtype=np.int64)) for n, i in interfaces]
    if not interfaces:
        raise ValueError(f"'{name}': no interfaces (seats) given; the reduction needs at least one")
    seen = np.zeros(mesh.n_nodes, dtype=bool)
    for n, idx in interfaces:
        if idx.size < 3 or idx.min() < 0 or idx.max() >= mesh.n_nodes or np.any(seen[idx]):
            raise ValueError(f"'{name}': interface '{n}' must be >= 3 mesh nodes (indices in [0, {mesh.n_nodes})) "
                             f"shared with no other interface, got {idx.size} nodes")
        seen[idx] = True
    supports = tuple(supports)
    for s in supports:
        seat_nodes(interfaces, s.seat)
    if not supports:
        raise ValueError(f"'{name}': no bearing seats (supports) given")
    if not (math.isfinite(speed_ratio) and speed_ratio != 0):
        raise ValueError(f"speed_ratio must be finite and non-zero, got {speed_ratio!r}")
    seat = None
    if settings.static_force is not None and len(interfaces) >= 2:
        seat = settings.static_seat or _default_static_seat(geometry, interfaces)
        if seat not in [n for n, _ in interfaces[1:]]:
            raise ValueError(f"static_seat '{seat}' must be an interface other than the reference "
                             f"'{interfaces[0][0]}'")
    say = progress or (lambda msg: None)
    st, f_max, nodes = settings, settings.f_max, mesh.nodes
    timings: dict[str, float] = {}

    def step(label, fn):
        t0 = time.perf_counter()
        out = fn()
        timings[label] = time.perf_counter() - t0
        say(f"{name}: {label} ({timings[label]:.1f} s)")
        return out

    if K is None or M is None:
        K, M = step(f"assembled {mesh.n_dofs} DOF", lambda: assemble(mesh, material))

    def typed(key, f, X, rigid=0):
        return ModeSet(key, f, classify_modes(nodes, X, 2, M=M), X, rigid)

    key = full_fe_key(mesh, material, interfaces, supports, st, seat) if cache else None
    full, master_fe, hit = full_fe_results(K, M, nodes, interfaces, supports, st, seat, step, key)
    if hit:
        say(f"{name}: full-FE modes and static check from the cache")
    cases = {c: typed(c, *full[c]) for c in ("free", "rbe2")}
    if model is None:
        model = step(f"Craig-Bampton reduction ({n_eigenmodes} eigenmodes)",
                     lambda: craig_bampton(K, M, nodes, interfaces, n_eigenmodes))
    if model.nodes.shape != nodes.shape or not np.allclose(model.nodes, nodes) or \
            list(model.interface_names) != [n for n, _ in interfaces]:
        raise ValueError(f"'{name}': the reduced model does not belong to this mesh and interface list")
    f, X = model.free_modes()
    cases["cb"] = typed("cb", f, X)
    cases.update({c: typed(c, *full[c]) for c in ("springs", "fixed")})
    f, X, nrc = cb_supported_modes(model, interfaces, supports)
    cases["cb_springs"] = typed("cb_springs", f, X, nrc)
    comps = {"cb_vs_rbe2": compare(cases["rbe2"], cases["cb"], M, f_max, st.degenerate_rtol),
             "rbe2_vs_free": compare(cases["free"], cases["rbe2"], M, f_max, st.degenerate_rtol),
             "cb_springs_vs_springs": compare(cases["springs"], cases["cb_springs"], M, f_max, st.degenerate_rtol)}
    static = None
    if seat is not None:
        static = static_check(K, nodes, interfaces, model, seat, st.static_force, master_fe)
    mass, com, J0 = rigid_body_inertia(M, nodes)
    Jc = J0 - mass * (np.dot(com, com) * np.eye(3) - np.outer(com, com))
    beam = step("beam reference", lambda: timoshenko_reference(geometry, supports, f_max)) \
        if isinstance(geometry, ShaftGeometry) else {}
    ex = dict(exact or {})
    if isinstance(geometry, ShaftGeometry) and not ex:
        ex = {"mass": geometry.mass, "inertia_axis": geometry.polar_inertia}
    orders = tuple((str(a), float(o)) for a, o in orders)
    cd = None
    if orders:
        speeds = np.linspace(0.0, st.speed_max, st.n_speeds)
        fs = cases["springs"].frequencies
        cd = campbell(fs[fs <= 1.2 * f_max], speeds, [o for _, o in orders])
    return ModalReport(name, mesh, st, mass, com, Jc, float(J0[2, 2]), cases, comps, supports,
                       tuple(n for n, _ in interfaces), np.array([nodes[i].mean(axis=0) for _, i in interfaces]),
                       int(model.n_eigen), float(speed_ratio), orders, cd,
                       beam, ex, static, timings, int(model.n_static))


def _default_static_seat(geometry, interfaces) -> str:
    names = [n for n, _ in interfaces]
    kinds = {s.name: s.kind for s in getattr(geometry, "seats", ())}
    gears = [n for n in names[1:] if kinds.get(n) == "gear"]
    return gears[0] if gears else names[-1]
