"""Modal analysis report of the train's shafts (and the crankshaft).

Per shaft and for the crankshaft (default; --no-crankshaft skips it): mass and inertia,
free-free modes without and with the RBE2
interfaces of the reduction, the Craig-Bampton reduced modes (the cached
reduced model of the train's [fe] settings) with their error and MAC against
the full FE model with the same interfaces, modes on the bearings (ball
bearing tangent stiffness at the mean operating-point load, or a nominal
load) and on rigid bearings, the 1D Timoshenko reference, a Campbell diagram
over engine speed with the engine and gear-mesh orders, mode-shape and MAC
figures and a VTU file for ParaView. Written to DIR (default results/modal):
report.md, <body>.json, <body>_*.png, <body>.vtu. The full-FE results of each body are cached
with the reduced models (fem.modal_full): a second report of the same train takes seconds per
body. See docs/modal_report.md.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
import math
from pathlib import Path
import re
import time

from exudyn_model.cli.common import (add_progress_arguments, add_train_arguments, fail, load_train_arguments,
                                     reporter, warn_implausible)
from exudyn_model.cli.shaft_modal import add_shaft_arguments, shaft_report
from exudyn_model.config import parts as tp
from exudyn_model.config.operating_point import operating_point
from exudyn_model.config.run_limits import check_crank_element_size, check_option, check_out_dir
from exudyn_model.engine.crankshaft import CrankshaftReductionSettings, interface_names, reduce_crankshaft
from exudyn_model.physics.bearing_dynamics import BearingDynamics
from exudyn_model.physics.slide_bearing import SlideBearingParams, dynamic_coefficients, isotropic_coefficients
from exudyn_model.shafts.reduce import reduce_train_shaft
from fem.crankshaft_mass import mass_properties
from fem.modal_report import ModalReportSettings, run_modal_report
from fem.modal_supports import SeatSupport
from fem.pipeline import interface_sets

NOMINAL_LOAD = 10e3        # N, ball bearings with --bearing-load nominal (docs/modal_report.md)
MAIN_BEARING_LOAD = 30e3   # N, crankshaft main bearings (~ lowest cycle-mean main load, docs/engine.md)
ENGINE_ORDERS = (4.0, 8.0)
CRANK_ORDERS = (0.5, 1.0, 2.0, 4.0, 8.0)
# the crankshaft's excitations are engine orders, up to order 24 in the train's torque series
# (ModelOptions.n_engine_orders = 48 half orders); compared up to 1.5 x that at the engine speed
CRANK_HIGHEST_ORDER = 24.0


def ball_bearing_supports(train, shaft: str, loads, speeds):
    """SeatSupport per bearing of `shaft`: mean tangent stiffness (ball-pass
    average) of the lubricated bearing model at its radial load; axial
    stiffness only on the locating bearing. loads: bearing -> (F_x, F_y) [N]."""
    import numpy as np

    out = []
    for m in (b for b in train.bearings if b.shaft == shaft):
        b = tp.bearing_params(train, m.name)
        F = np.asarray(loads[m.name], float)
        Fr = float(np.hypot(*F))
        phi = 2 * np.pi / b.n_balls * np.arange(16) / 16
        _, _, Kt, _ = BearingDynamics(b, float(speeds[shaft])).state(np.array([[Fr, 0.0]]), None, phi)
        K = Kt.mean(axis=0)  # bearing frame: 0 axial, 1 along the load, 2 perpendicular
        kz = float(K[0, 0]) if tp.is_locating(train, m.name) else 0.0
        out.append(SeatSupport(m.seat, (float(K[1, 1]), float(K[2, 2])), kz, math.atan2(F[1], F[0])))
    return out


def shaft_orders(train, shaft: str, ratios) -> list[tuple[str, float]]:
    """Campbell orders per engine revolution: the shaft's own speed, the
    engine firing orders on the input shaft, mesh orders z |ratio| and their
    2nd harmonic for every pair with a gear on the shaft."""
    r = abs(ratios[shaft])
    orders = [(f"1x shaft ({r:.4g})", r)]
    if shaft == train.shafts[0].name:
        orders += [(f"engine order {o:g}", o) for o in ENGINE_ORDERS]
    for p in train.gear_pairs:
        g = train.gear(p.pinion)
        if shaft in (g.shaft, train.gear(p.gear).shaft):
            zr = int(g.values["n_teeth"]) * abs(ratios[g.shaft])
            orders += [(f"mesh {p.name} ({zr:.4g})", zr), (f"2x mesh {p.name} ({2 * zr:.4g})", 2 * zr)]
    return orders


def crankshaft_case(train, main_load: float, say, element_size: float | None = None):
    """(geometry, mesh, interfaces, supports, exact mass properties, reduced model) of
    the train's crankshaft; interfaces in the order of exudyn_model.engine.crankshaft:
    flange (reference), main1..5, pin1..4; main bearings as isotropic slide-bearing
    springs. The reduced model is the one the multibody engine uses
    (exudyn_model.engine.crankshaft.reduce_crankshaft with its default settings, cached)."""

    geom = tp.crankshaft_geometry(train)
    t0 = time.perf_counter()
    st = CrankshaftReductionSettings()
    st = st if element_size is None else replace(st, element_size=element_size)
    red = reduce_crankshaft(geom, st, progress=say)
    mesh = red.mesh
    say(f"crankshaft: {mesh.n_nodes} nodes, {mesh.n_elements} {mesh.element_type}, {red.model.n_modes} modes "
        f"({'from the cache' if red.from_cache else 'computed'}, {time.perf_counter() - t0:.1f} s)")
    interfaces = [(n, mesh.node_set(n)) for n in interface_names(st, len(geom.throw_angles))]
    sb = SlideBearingParams(diameter=geom.main_journal_diameter, length=geom.main_journal_length)
    k, _ = isotropic_coefficients(dynamic_coefficients(sb, main_load, tp.engine_params(train).speed))
    supports = [SeatSupport(f"main{i}", (float(k), float(k))) for i in range(1, 6)]
    mp = mass_properties(geom)
    return geom, mesh, interfaces, supports, {"mass": float(mp.mass), "inertia_axis": mp.polar_inertia}, red.model


def file_stem(name: str) -> str:
    """A file-name stem for a body name: letters, digits, '_' and '-' only, at most 64
    characters (train names are already safe, config.validation.NAME_PATTERN; this keeps
    any other name inside --out)."""
    return re.sub(r"[^A-Za-z0-9_-]", "_", name)[:64].strip("_-") or "body"


def write_body(rep, out: Path) -> dict[str, str]:
    """JSON, PNG figures and VTU of one report; returns label -> file name."""
    n = file_stem(rep.name)
    files = {"mode shapes": f"{n}_modes.png", "interfaces and reduction": f"{n}_frequencies.png",
             "MAC": f"{n}_mac.png"}
    rep.plot_mode_shapes(out / files["mode shapes"])
    rep.plot_frequencies(out / files["interfaces and reduction"])
    rep.plot_mac(out / files["MAC"])
    if rep.campbell is not None:
        files["Campbell"] = f"{n}_campbell.png"
        rep.plot_campbell(out / files["Campbell"])
    rep.to_json(out / f"{n}.json")
    rep.write_vtu(out / f"{n}.vtu")
    files.update({"JSON": f"{n}.json", "VTU (ParaView)": f"{n}.vtu"})
    return files


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_train_arguments(ap)
    ap.add_argument("--out", default="results/modal", help="output folder (default: %(default)s)")
    ap.add_argument("--shafts", nargs="*", default=None, help="shaft names (default: all)")
    ap.add_argument("--bearing-load", default="operating",
                    help="'operating' (mean operating-point loads, default) or a nominal radial load in N")
    ap.add_argument("--f-max", type=float, default=5000.0,
                    help="highest frequency of interest [Hz], 50 to 20000 (default: %(default)s)")
    ap.add_argument("--no-crankshaft", dest="crankshaft", action="store_false",
                    help="skip the crankshaft (analysed by default: gmsh tet10 mesh, minutes the first time, "
                         "then cached; see docs/modal_report.md)")
    ap.add_argument("--crankshaft", dest="crankshaft", action="store_true",
                    help="analyse the crankshaft (the default; kept for older command lines)")
    ap.add_argument("--crank-element-size", type=float, default=None,
                    help="crankshaft element size [m], 0.016 to crankpin diameter / 2 (default: the mesher's "
                         "default)")
    add_shaft_arguments(ap)
    add_progress_arguments(ap)
    a = ap.parse_args(argv)
    t_start = time.perf_counter()
    if a.shaft is not None:  # a shaft file alone (exudyn_model.cli.shaft_modal)
        return shaft_report(a, write_body, reporter(a))

    def say(msg):
        if not a.quiet:
            print(f"[{time.perf_counter() - t_start:7.1f} s] {msg}", flush=True)

    try:  # the whole train file and every option, before any mesh
        train = load_train_arguments(a)
        ratios = tp.shaft_speed_ratios(train)
        shafts = [s.name for s in train.shafts]
        names = a.shafts or shafts
        for n in names:
            if n not in shafts:
                raise ValueError(f"--shafts: {n[:60]!r} is not a shaft of the train (shafts: {shafts})")
        check_option("--f-max", a.f_max)
        if a.crankshaft:
            tp.check_crankshaft_matches_engine(train)
            if a.crank_element_size is not None:
                check_crank_element_size("--crank-element-size", a.crank_element_size, train)
        if a.bearing_load == "operating":
            op = operating_point(train)
            loads, speeds = op.bearing_loads, op.shaft_speeds
            load_note = (f"mean operating-point bearing loads at {op.engine_speed * 30 / math.pi:.0f} r/min, "
                         f"engine torque {op.engine_torque:.0f} N m")
        else:
            try:
                F = float(a.bearing_load)
            except ValueError:
                raise ValueError(f"--bearing-load must be 'operating' or a load in N, got {a.bearing_load!r}") from None
            check_option("--bearing-load", F)
            loads = {b.name: (F, 0.0) for b in train.bearings}
            w = tp.engine_params(train).speed
            speeds = {s: w * r for s, r in ratios.items()}
            load_note = f"nominal radial load {F:.0f} N along x at {w * 30 / math.pi:.0f} r/min engine speed"
        settings = ModalReportSettings(f_max=a.f_max)
        out = check_out_dir("--out", a.out)
    except ValueError as e:  # ConfigError included
        return fail(e)
    warn_implausible(train)
    out.mkdir(parents=True, exist_ok=True)
    md = [f"# Modal report: {train.title}", "", f"Source: {train.source}. Frequencies up to {a.f_max:g} Hz are "
          f"compared (1.5 x the highest excitation, the 2nd mesh harmonic). Ball-bearing stiffness: {load_note} "
          "(lubricated tangent stiffness, ball-pass average). MAC: mass-weighted, degenerate pairs aligned. "
          "See docs/modal_report.md for the definitions.", ""]
    summary = []
    for name in names:
        rs = reduce_train_shaft(train, name, with_ffrf=False, progress=say)
        say(f"{name}: reduced model {'from the cache' if rs.from_cache else 'computed'} "
            f"({sum(rs.timings.values()):.1f} s)")
        geom = rs.geometry
        rep = run_modal_report(name, rs.mesh, geom.material, interface_sets(geom, rs.mesh, rs.settings.interface),
                               ball_bearing_supports(train, name, loads, speeds), model=rs.model, geometry=geom,
                               settings=settings, speed_ratio=abs(ratios[name]),
                               orders=shaft_orders(train, name, ratios), progress=say, cache=True)
        t0 = time.perf_counter()
        md.append(rep.markdown(write_body(rep, out)))
        say(f"{name}: JSON, figures and VTU written ({time.perf_counter() - t0:.1f} s)")
        summary.append(rep)
    if a.crankshaft:
        t0 = time.perf_counter()
        try:
            geom, mesh, ifs, sup, exact, cb = crankshaft_case(train, MAIN_BEARING_LOAD, say, a.crank_element_size)
            f_crank = 1.5 * CRANK_HIGHEST_ORDER * tp.engine_params(train).speed / (2 * math.pi)
            rep = run_modal_report("crankshaft", mesh, geom.material, ifs, sup, model=cb,
                                   settings=replace(settings, f_max=f_crank), speed_ratio=1.0, exact=exact,
                                   progress=say, orders=[(f"engine order {o:g}", o) for o in CRANK_ORDERS],
                                   cache=True)
            md.append(rep.markdown(write_body(rep, out)))
            summary.append(rep)
        except Exception as e:  # noqa: BLE001 - the crankshaft is reported as open, the shafts stay valid
            say(f"crankshaft not analysed after {time.perf_counter() - t0:.1f} s: {type(e).__name__}: {e}")
            md += ["## crankshaft", "", f"Not analysed: {type(e).__name__}: {e}", ""]
    else:
        md += ["## crankshaft", "", "Not part of this run (`--no-crankshaft`; docs/modal_report.md gives its "
               "status).", ""]
    (out / "report.md").write_text("\n".join(md), encoding="utf-8")
    for rep in summary:
        c = rep.comparisons["cb_vs_rbe2"]
        say(f"{rep.name}: CB vs RBE2 full FE up to {rep.settings.f_max:g} Hz: max |error| {100 * abs(c.error).max():.3f} %, "
            f"min MAC {c.mac_diagonal.min():.4f} ({c.error.size} modes)")
    say(f"wrote {out / 'report.md'}")
    return 0

