"""The study runner's speed-up: 8 runs on 1 and 2 workers, local process pool and Dask LocalCluster.

    python benchmarks/bench_sweep.py [--runs 8] [--t-end 0.1] [--shafts rotor] [--cases pool1 pool2 dask1 dask2]

Each case runs the same `--runs` engine speeds (800-2400 r/min) into a fresh folder (no resume), the
reduction cache warm (the first run of the script warms it). Wall time includes starting the workers.
Prints wall time, CPU time of this process and of the workers (getrusage of the reaped children: on a
loaded machine the CPU time is the fair comparison), the load average before and after, the speed-up of 2
workers over 1 (target >= 1.8x) and the Dask overhead against the local pool (target <= 10 %), and
checks that every case's mesh forces are bit-identical. Results: docs/performance.md, last section.
"""
from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
import multiprocessing
import os
from pathlib import Path
import resource
import shutil
import tempfile
import time

import numpy as np

from exudyn_model.studies.executors import SOLVER_WORKER_CONFIG, solver_worker_environ
from exudyn_model.studies.runner import run_study
from exudyn_model.studies.spec import RunSpec
from exudyn_model.studies.warm import warm_reductions


def specs(n: int, t_end: float, shafts: str) -> list[RunSpec]:
    return [RunSpec(overrides={"engine.speed_rpm": float(s)}, options={"shafts": shafts}, solver={"t_end": t_end},
                    labels={"speed_rpm": float(s)}) for s in np.linspace(800.0, 2400.0, n)]


def run_case(case: str, sp, out: Path, dask_defaults: bool = False):
    workers = int(case[-1])
    t0, c0, l0 = time.perf_counter(), time.process_time(), os.getloadavg()[0]
    k0 = _children_cpu()
    if case.startswith("pool"):
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as ex:
            study = run_study(sp, out, executor=ex, say=lambda m: None)
    else:
        import dask  # the "cluster" extra
        from distributed import Client, LocalCluster

        # the solver-worker settings (studies.executors.SOLVER_WORKER_CONFIG: the profiler off, slow event-loop
        # ticks), in the config the nannies hand to their workers and in the environment the workers inherit;
        # --dask-defaults: Dask's own defaults (the profiler alone cost +82 % CPU on 2 workers)
        config = {} if dask_defaults else SOLVER_WORKER_CONFIG
        os.environ.update({} if dask_defaults else solver_worker_environ())
        with dask.config.set(config), LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
                Client(cl) as client:
            study = run_study(sp, out, scheduler=client, say=lambda m: None)
    wall = time.perf_counter() - t0
    assert (study.dataset["status"].values == "complete").all(), study.dataset["error"].values
    return wall, time.process_time() - c0, _children_cpu() - k0, l0, os.getloadavg()[0], study


def _children_cpu() -> float:
    """User + system CPU time [s] of the finished (waited-for) child processes and theirs: the workers
    once their pool or cluster is closed (a Dask worker is a child of its nanny, a child of this process)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--shafts", default="rotor", choices=("rotor", "rigid", "ffrf"))
    ap.add_argument("--dask-defaults", action="store_true",
                    help="Dask's default worker settings instead of studies.executors.SOLVER_WORKER_CONFIG")
    ap.add_argument("--cases", nargs="+", default=["pool1", "pool2", "dask1", "dask2"],
                    choices=["pool1", "pool2", "dask1", "dask2"])
    a = ap.parse_args(argv)
    sp = specs(a.runs, a.t_end, a.shafts)
    warm_reductions(sp, say=lambda m: None)
    root = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    res, cpu_w, ref = {}, {}, None
    print(f"{a.runs} runs, {a.shafts} shafts, t_end {a.t_end} s, {os.cpu_count()} cores")
    print("| case | wall s | CPU s main process | CPU s workers | load before / after |")
    print("|---|---|---|---|---|")
    for case in a.cases:
        wall, cpu, cpu_workers, l0, l1, study = run_case(case, sp, root / case, a.dask_defaults)
        res[case], cpu_w[case] = wall, cpu + cpu_workers
        forces = [study.load(i)["mesh:pair1:force"] for i in range(a.runs)]
        if ref is None:
            ref = forces
        assert all(np.array_equal(x, y) for x, y in zip(forces, ref)), f"{case}: results differ"
        print(f"| {case} | {wall:.1f} | {cpu:.1f} | {cpu_workers:.1f} | {l0:.1f} / {l1:.1f} |", flush=True)
    for kind in ("pool", "dask"):
        if f"{kind}1" in res and f"{kind}2" in res:
            print(f"{kind}: 2 workers {res[f'{kind}1'] / res[f'{kind}2']:.2f}x faster than 1 (target >= 1.8x)")
    for w in ("1", "2"):
        if f"pool{w}" in res and f"dask{w}" in res:
            print(f"Dask overhead on {w} worker(s): wall {100 * (res[f'dask{w}'] / res[f'pool{w}'] - 1):+.1f} %, "
                  f"CPU (main + workers) {100 * (cpu_w[f'dask{w}'] / cpu_w[f'pool{w}'] - 1):+.1f} % (target <= 10 %)")
    print("all cases bit-identical")
    shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
