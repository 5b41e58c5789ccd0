"""Run-up shaft models side by side (docs/run_up.md, "Which shafts"): one short ramp with rotor shafts at
constant spin, rotor shafts following the measured spin (shafts.rotor_spin) and FFRF shafts, each saved
to OUT/<case>; then `--compare` prints the RMS differences of the mesh and support forces against FFRF and
the tracked order amplitudes. Run: python benchmarks/run_up_compare.py --cases rotor rotor-follow ffrf
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import resource
import time

import numpy as np

from exudyn_model.config.parts import load_checked
from exudyn_model.config.speed_ramp import SpeedRamp
from exudyn_model.report.order_tracking import result_order_tracks, support_signal
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.results import TrainResults
from exudyn_model.system.run_up import default_settings, run_up

CASES = {"rotor": ("rotor", False), "rotor-follow": ("rotor", True), "ffrf": ("ffrf", False),
         "rotor-steady": ("rotor", False), "ffrf-steady": ("ffrf", False)}


def rms_table(r0, r) -> dict:
    """RMS of r - r0 for the mesh forces and the radial support forces, after the first 10 ms."""
    keys = [k for k in r0.signals if k.startswith("mesh:") and k.endswith(":force")]
    keys += [k for k in r0.signals if k.startswith("bearing:") and k[-2:] in ("Fx", "Fy")]
    m = r0.t >= 0.01
    row = {}
    for k in keys:
        a, b = r0[k][m], np.interp(r0.t[m], r.t, r[k])
        d = b - a
        rms = float(np.sqrt(np.mean(d ** 2)))
        row[k] = {"rms_diff_rel": rms / float(np.std(a)), "rms_diff_N": rms, "rms_ref_dyn_N": float(np.std(a))}
    return row


def order_table(r0, r, revs_per_block: float = 1.0) -> dict:
    """Per signal and order: max over blocks of |A - A_ref|, and that over the order's largest A_ref."""
    sig = [f"mesh:{p}:force" for p in r0.meta["pairs"]] + [support_signal(r0)]  # the same signals in both
    t0 = result_order_tracks(r0, signals=sig, revs_per_block=revs_per_block)
    t1 = result_order_tracks(r, signals=sig, revs_per_block=revs_per_block)
    out = {}
    for sig, a in t0.items():
        b = t1[sig]
        n = min(len(a.speed_rpm), len(b.speed_rpm))
        for j, o in enumerate(a.orders):
            d = np.abs(b.amplitude[:n, j] - a.amplitude[:n, j]).max()
            out[f"{sig} order {o:.4g}"] = {"max_abs_diff_N": float(d), "ref_peak_N": float(a.amplitude[:n, j].max()),
                                          "rel_to_peak": float(d / a.amplitude[:n, j].max())}
    return out


def compare(out: Path, pairs) -> dict:
    runs = {}
    res = {}
    for ref, c in pairs:
        for x in (ref, c):
            if x not in runs and (out / x / "metadata.json").exists():
                runs[x] = TrainResults.load(out / x)
        if ref in runs and c in runs:
            res[f"{c} vs {ref}"] = {"rms": rms_table(runs[ref], runs[c]), "orders": order_table(runs[ref], runs[c])}
    return {"comparisons": res, "wall_s": {c: r.meta["wall_time_s"] for c, r in runs.items()}}


PAIRS = [("ffrf", "rotor"), ("ffrf", "rotor-follow"), ("rotor-follow", "rotor"), ("ffrf-steady", "rotor-steady")]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cases", nargs="+", default=["rotor", "rotor-follow", "ffrf"], choices=list(CASES))
    ap.add_argument("--from", dest="start", type=float, default=1000.0)
    ap.add_argument("--to", dest="end", type=float, default=1400.0)
    ap.add_argument("--duration", type=float, default=0.25)
    ap.add_argument("--hold", type=float, default=0.03)
    ap.add_argument("--blend", type=float, default=0.03)
    ap.add_argument("--settle", type=float, default=0.02)
    ap.add_argument("--step", type=float, default=1e-5)
    ap.add_argument("--out", default="/tmp/runup_compare")
    ap.add_argument("--compare", action="store_true", help="only compare the saved runs")
    a = ap.parse_args()
    out = Path(a.out)
    if not a.compare:
        for c in a.cases:
            shafts, follow = CASES[c]
            end = a.start if c.endswith("steady") else a.end
            train = load_checked(None, {"engine.speed_rpm": a.start})
            if end == a.start:  # the same run length at constant speed (a ramp of zero rate is refused)
                ramp = SpeedRamp.from_rpm(a.start, a.start * (1 + 1e-9), duration_s=a.duration, hold_s=a.hold,
                                          blend_s=a.blend)
            else:
                ramp = SpeedRamp.from_rpm(a.start, end, duration_s=a.duration, hold_s=a.hold, blend_s=a.blend)
            t0, c0 = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF).ru_utime
            r = run_up(train, ramp, ModelOptions(shafts=shafts), default_settings(ramp, a.step, a.settle),
                       follow_spin=follow, progress=False)
            wall, cpu = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_utime - c0
            r.save(out / c)
            with open("/proc/loadavg") as f:
                load = f.read().split()[0]
            print(f"{c}: {r.status}, wall {wall:.1f} s, cpu {cpu:.1f} s, solve {r.meta['wall_time_s']:.1f} s, "
                  f"load {load}", flush=True)
    res = compare(out, PAIRS)
    (out / "compare.json").write_text(json.dumps(res, indent=1))
    for name, cmp in res["comparisons"].items():
        rows = cmp["rms"]
        mesh = {k: v for k, v in rows.items() if k.startswith("mesh:")}
        brg = max((v["rms_diff_rel"], k) for k, v in rows.items()
                  if k.startswith("bearing:") and v["rms_ref_dyn_N"] > 500)
        text = ", ".join(f"{k} {v['rms_diff_N']:.1f} N ({100 * v['rms_diff_rel']:.2f} %)" for k, v in mesh.items())
        print(f"{name}: {text}; worst support (dyn > 500 N) {brg[1]} {100 * brg[0]:.2f} %")
        worst = sorted(cmp["orders"].items(), key=lambda kv: -kv[1]["rel_to_peak"])[:4]
        for k, v in worst:
            print(f"    {k:40s} max |dA| {v['max_abs_diff_N']:8.1f} N = {100 * v['rel_to_peak']:5.2f} % of its peak "
                  f"{v['ref_peak_N']:8.1f} N")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
