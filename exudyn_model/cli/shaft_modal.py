"""`powertrain modal --shaft FILE.toml`: the modal report of shafts without a train.

The shafts of a shaft file (exudyn_model.config.shaft_file: only [materials], [fe], [[shafts]]) get the same
report as a train's shafts (fem.modal_report: free-free with and without the RBE2 interfaces, Craig-Bampton
against full FE, on supports and on rigid supports, the 1D Timoshenko beam, a Campbell diagram, VTU), with
supports at the seats of kind "bearing": radial stiffness --support-stiffness, the first bearing seat also
axial (the locating one). Its default, 3e8 N/m, is the paper train's angular-contact ball bearings at the
report's nominal 10 kN radial load (3.1-3.3e8 N/m along the load, exudyn_model.cli.modal_report); the
report's rigid-bearing case is computed as well. Campbell orders: 1x and 2x the shaft speed (the Campbell axis is
the shaft's own speed). The train's options that need a train (--config, --speed-rpm, --bearing-load other
than 'operating') are refused with --shaft.
"""
from __future__ import annotations

import argparse
from pathlib import Path
import time
from typing import Callable

from exudyn_model.cli.common import fail, warn_implausible
from exudyn_model.config.run_limits import check_option, check_out_dir
from exudyn_model.config.shaft_file import load_shafts
from exudyn_model.mbs.progress import Reporter
from exudyn_model.shafts.reduce import reduce_train_shaft
from fem.modal_report import ModalReportSettings, run_modal_report
from fem.modal_supports import SeatSupport
from fem.pipeline import interface_sets

SHAFT_ORDERS = (("1x shaft", 1.0), ("2x shaft", 2.0))
SUPPORT_STIFFNESS = 3e8  # N/m, module docstring


def add_shaft_arguments(ap: argparse.ArgumentParser) -> None:
    """--shaft and --support-stiffness."""
    ap.add_argument("--shaft", default=None, metavar="FILE.toml",
                    help="analyse the shafts of a shaft file (only [materials], [fe], [[shafts]]; example: "
                         "exudyn_model/data/example_shaft.toml) instead of a train's shafts")
    ap.add_argument("--support-stiffness", type=float, default=SUPPORT_STIFFNESS,
                    help="with --shaft: radial stiffness of every bearing seat [N/m], 1e4 to 1e12 (the first one "
                         "also axial; the rigid case is in the report too) (default: %(default)g, ball bearings "
                         "at 10 kN)")


def seat_supports(geometry, k: float) -> list[SeatSupport]:
    """A SeatSupport of radial stiffness k [N/m] on each bearing seat; the first one also axial."""
    seats = [s.name for s in geometry.seats if s.kind == "bearing"]
    if not seats:
        raise ValueError(f"--shaft: shaft '{geometry.name}' has no seat of kind 'bearing' to support it")
    return [SeatSupport(name, (k, k), k if i == 0 else 0.0) for i, name in enumerate(seats)]


def shaft_report(a: argparse.Namespace, write_body: Callable, say: Callable[[str], None] | Reporter) -> int:
    """Run the standalone report of `a.shaft` into `a.out` (a: the parsed modal_report options; write_body:
    modal_report.write_body, the files of one body). Exit code 0, or 2 with one line naming the bad input."""
    try:
        if a.config is not None or a.speed_rpm is not None:
            raise ValueError("--shaft analyses a shaft file alone: --config and --speed-rpm belong to a train")
        if a.bearing_load != "operating":
            raise ValueError("--bearing-load needs a train's bearings; with --shaft use --support-stiffness")
        shafts = load_shafts(a.shaft)
        available = [s.name for s in shafts.shafts]
        names = a.shafts or available
        for n in names:
            if n not in available:
                raise ValueError(f"--shafts: {n[:60]!r} is not a shaft of {a.shaft} (shafts: {available})")
        k = check_option("--support-stiffness", a.support_stiffness)
        supports = {n: seat_supports(shafts.shaft(n).geometry, k) for n in names}
        settings = ModalReportSettings(f_max=check_option("--f-max", a.f_max))
        out = check_out_dir("--out", a.out)
    except ValueError as e:  # ConfigError included
        return fail(e)
    warn_implausible(shafts)  # stderr, also with --quiet
    Path(out).mkdir(parents=True, exist_ok=True)
    support = f"{k:.3g} N/m radial (the first also axial)"
    md = [f"# Modal report: {shafts.title or a.shaft}", "", f"Source: {shafts.source} (a shaft file, no train). "
          f"Frequencies up to {a.f_max:g} Hz are compared. Supports on the bearing seats: {support}. Campbell "
          "axis: the shaft's own speed. See docs/modal_report.md for the definitions.", ""]
    t_start = time.perf_counter()
    for name in names:
        rs = reduce_train_shaft(shafts, name, with_ffrf=False, progress=say)
        geom = rs.geometry
        rep = run_modal_report(name, rs.mesh, geom.material, interface_sets(geom, rs.mesh, rs.settings.interface),
                               supports[name], model=rs.model, geometry=geom, settings=settings, speed_ratio=1.0,
                               orders=list(SHAFT_ORDERS), progress=say)
        md.append(rep.markdown(write_body(rep, out)))
        c = rep.comparisons["cb_vs_rbe2"]
        say(f"{name}: CB vs RBE2 full FE up to {a.f_max:g} Hz: max |error| {100 * abs(c.error).max():.3f} %, "
            f"min MAC {c.mac_diagonal.min():.4f} ({c.error.size} modes)")
    (Path(out) / "report.md").write_text("\n".join(md), encoding="utf-8")
    say(f"wrote {Path(out) / 'report.md'} ({time.perf_counter() - t_start:.1f} s)")
    return 0
