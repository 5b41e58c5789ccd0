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
from exudyn_model.report.order_tracking import pair_orders, result_order_tracks
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.results import TrainResults
from exudyn_model.system.run_up import default_settings, run_up

CASES = {"rotor": ("rotor", False), "rotor-follow": ("rotor", True), "ffrf": ("ffrf", False),
         "rotor-steady": ("rotor", False), "ffrf-steady": ("ffrf", False)}


def compare(out: Path, cases, ref: str) -> dict:
    runs = {c: TrainResults.load(out / c) for c in cases if (out / c / "metadata.json").exists()}
    r0 = runs[ref]
    keys = [k for k in r0.signals if k.startswith("mesh:") and k.endswith(":force")]
    keys += [k for k in r0.signals if k.startswith("bearing:") and k[-2:] in ("Fx", "Fy")]
    table = {}
    m = r0.t >= 0.01  # after the first 10 ms (the dynamic start)
    for c, r in runs.items():
        if c == ref:
            continue
        row = {}
        for k in keys:
            a, b = r[k][m], np.interp(r0.t[m], r.t, r[k])  # same output times
            a = r0[k][m]
            d = b - a
            row[k] = {"rms_diff_rel": float(np.sqrt(np.mean(d ** 2)) / np.sqrt(np.mean((a - a.mean()) ** 2))),
                      "rms_diff_N": float(np.sqrt(np.mean(d ** 2))), "rms_ref_dyn_N": float(np.std(a))}
        table[c] = row
    orders = {}
    for c, r in runs.items():
        tr = result_order_tracks(r, revs_per_block=1)
        orders[c] = {sig: {f"{o:g}": [float(x) for x in amp] for o, amp in zip(t.orders, t.amplitude.T)}
                     for sig, t in tr.items()} | {"speed_rpm": [float(x) for x in next(iter(tr.values())).speed_rpm]}
    return {"rms": table, "orders": orders, "wall_s": {c: r.meta["wall_time_s"] for c, r in runs.items()},
            "pair_orders": pair_orders(r0.meta)}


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
    res = compare(out, a.cases, "ffrf" if "ffrf" in a.cases else a.cases[0])
    (out / "compare.json").write_text(json.dumps(res, indent=1))
    for c, row in res["rms"].items():
        for k, v in row.items():
            print(f"{c:14s} {k:28s} rms diff {v['rms_diff_N']:9.2f} N = {100 * v['rms_diff_rel']:6.2f} % of "
                  f"dyn rms {v['rms_ref_dyn_N']:9.1f} N")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
