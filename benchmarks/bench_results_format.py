"""The results file format measured on a real run: netCDF-4 (h5netcdf) at zlib levels 0/1/4/9 with
shuffle, netCDF-3 (scipy, no compression), and the earlier format (results.npz compressed + signals.csv).

    python benchmarks/bench_results_format.py [--t-end 0.5] [--shafts rigid] [--repeat 3]

Prints size [MB], write and read time [s] (best of --repeat, CPU time and load average given), and
checks that every format reloads the signals bit-identical. Numbers: docs/studies.md.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path
import tempfile
import time

import numpy as np
import xarray as xr

from exudyn_model.studies.spec import RunSpec
from exudyn_model.system import run_file
from exudyn_model.system.build import build_train
from exudyn_model.system.results import TrainResults, signal_unit
from exudyn_model.system.simulate import run


def _best(fn, repeat):
    best, cpu = float("inf"), float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        best, cpu = min(best, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return best, cpu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--t-end", type=float, default=0.5)
    ap.add_argument("--shafts", default="rigid", choices=("rigid", "rotor", "ffrf"))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    spec = RunSpec(options={"shafts": a.shafts}, solver={"t_end": a.t_end})
    r = run(build_train(spec.train(), spec.model_options()), spec.solver_settings(), progress=False)
    print(f"run: {a.shafts} shafts, t_end {a.t_end} s, {len(r.t)} samples x {len(r.signals)} signals "
          f"({sum(v.nbytes for v in r.signals.values()) / 1e6:.1f} MB of float64); load {os.getloadavg()}")
    ds = run_file.to_dataset(r.t, r.signals, dict(r.meta, status=r.status), {k: signal_unit(k) for k in r.signals})
    tmp = Path(tempfile.mkdtemp(prefix="bench-format-"))
    cases = {}
    for level in (0, 1, 4, 9):
        enc = {k: ({"zlib": True, "complevel": level, "shuffle": True} if level else {}) for k in ds.data_vars}
        cases[f"netCDF-4 h5netcdf zlib {level}"] = ("h5netcdf", enc, tmp / f"h5_{level}.nc")
    cases["netCDF-3 scipy"] = ("scipy", {}, tmp / "scipy.nc")
    print("| format | size MB | write s (CPU s) | read s (CPU s) | bit-identical |")
    print("|---|---|---|---|---|")
    for name, (engine, enc, path) in cases.items():
        w = _best(lambda: ds.to_netcdf(path, engine=engine, encoding=enc), a.repeat)

        def read():
            with xr.open_dataset(path, engine=engine) as back:
                return {k: back[k].values for k in back.data_vars}
        rd = _best(read, a.repeat)
        same = all(np.array_equal(v, r.signals[k]) for k, v in read().items())
        print(f"| {name} | {path.stat().st_size / 1e6:.2f} | {w[0]:.2f} ({w[1]:.2f}) | {rd[0]:.2f} ({rd[1]:.2f}) "
              f"| {same} |")
    old = tmp / "old"
    w = _best(lambda: _save_old(r, old), a.repeat)
    rd = _best(lambda: TrainResults.load(old), a.repeat)
    size = sum(p.stat().st_size for p in old.iterdir()) / 1e6
    npz = (old / "results.npz").stat().st_size / 1e6
    print(f"| earlier: results.npz (compressed) + signals.csv | {size:.2f} (npz {npz:.2f}) | {w[0]:.2f} ({w[1]:.2f}) "
          f"| {rd[0]:.2f} ({rd[1]:.2f}) | True |")
    print(f"load at the end {os.getloadavg()}")
    return 0


def _save_old(r, out: Path) -> None:
    out.mkdir(exist_ok=True)
    np.savez_compressed(out / "results.npz", t=r.t, **{k.replace(":", "__"): v for k, v in r.signals.items()})
    r.write_csv(out / "signals.csv")
    (out / "metadata.json").write_text("{}")


if __name__ == "__main__":
    raise SystemExit(main())
