"""Mesh + assembly + Craig-Bampton time and peak memory per shaft (issue 2 targets).

    python benchmarks/bench_fem.py [--config FILE.toml]

Targets on the 2-core reference machine: all four shafts (three transmission
shafts and the crankshaft) cold under 60 s in total, cached loads under 1 s in
total, peak memory under 4 GB. Each shaft runs in a fresh process so that its
peak resident memory is its own. Run by hand; prints, asserts nothing. The
header names the sparse-solver backend (fem/sparse_solve.py; POWERTRAIN_SOLVER
selects another), the BLAS thread count of the reductions (fem/threads.py) and the 1-minute
load average before and after each phase: on the shared
machine the wall times scale with the load; the CPU time (all threads of the
job, time.process_time) is much less sensitive to it.
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _shaft_job(config, name, cache_dir, q):
    os.environ["POWERTRAIN_CACHE"] = cache_dir
    from exudyn_model.config.params import load_train
    from exudyn_model.shafts.reduce import reduce_train_shaft, reduction_settings

    train = load_train(config)
    t0, c0 = time.perf_counter(), time.process_time()
    r = reduce_train_shaft(train, name)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # MiB (Linux: KiB)
    q.put(dict(name=name, wall=wall, cpu=cpu, cached=r.from_cache, timings=dict(r.timings), nodes=r.mesh.n_nodes,
               modes=r.model.n_modes, peak=peak, settings=str(reduction_settings(train))))


def _crank_job(config, cache_dir, q):
    os.environ["POWERTRAIN_CACHE"] = cache_dir
    from exudyn_model.engine.crankshaft import reduce_crankshaft
    from exudyn_model.engine.system import engine_from_train
    from exudyn_model.config.params import load_train

    _, geometry, _ = engine_from_train(load_train(config))
    t0, c0 = time.perf_counter(), time.process_time()
    r = reduce_crankshaft(geometry)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    q.put(dict(name="crankshaft", wall=wall, cpu=cpu, cached=r.from_cache, timings=dict(r.timings), nodes=r.mesh.n_nodes,
               modes=r.model.n_modes, peak=peak, settings=""))


def _run(target, args):
    q = mp.Queue()
    p = mp.Process(target=target, args=(*args, q))
    p.start()
    p.join()
    if p.exitcode != 0:
        raise SystemExit(f"benchmark job {args} failed (exit {p.exitcode})")
    return q.get()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=None, help="train TOML (default: embedded paper train)")
    a = ap.parse_args(argv)
    from exudyn_model.config.params import load_train

    from fem.sparse_solve import backend
    from fem.threads import blas_thread_limit

    names = [s.name for s in load_train(a.config).shafts]
    print(f"sparse solver backend: {backend()}; BLAS threads in the reductions: "
          f"{blas_thread_limit() or 'library default'} (fem/threads.py, POWERTRAIN_BLAS_THREADS)")
    with tempfile.TemporaryDirectory() as cache_dir:
        for phase in ("cold", "cached"):
            load = os.getloadavg()[0]
            rows = [_run(_shaft_job, (a.config, n, cache_dir)) for n in names]
            rows.append(_run(_crank_job, (a.config, cache_dir)))
            print(f"\n{phase} (load average before: {load:.2f}, after: {os.getloadavg()[0]:.2f}):")
            print(f"{'shaft':14s} {'nodes':>7s} {'modes':>5s} {'wall s':>8s} {'cpu s':>8s} {'peak MiB':>9s}  steps")
            for r in rows:
                steps = ", ".join(f"{k} {v:.2f}" for k, v in r["timings"].items())
                print(f"{r['name']:14s} {r['nodes']:7d} {r['modes']:5d} {r['wall']:8.2f} {r['cpu']:8.2f} "
                      f"{r['peak']:9.0f}  {steps}")
            print(f"{'total':14s} {'':7s} {'':5s} {sum(r['wall'] for r in rows):8.2f} {sum(r['cpu'] for r in rows):8.2f} "
                  f"{max(r['peak'] for r in rows):9.0f}  (targets: cold < 60 s, cached < 1 s, peak < 4096 MiB)")


if __name__ == "__main__":
    main()
