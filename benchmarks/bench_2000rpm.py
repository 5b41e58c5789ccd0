"""Speed of the default power train at 2000 r/min: FFRF vs rotor vs rigid shafts vs Python mesh law.

    python benchmarks/bench_2000rpm.py [--t-end 0.01] [--repeat 1] [--cases ffrf rotor rigid ffrf-python rotor-python]
                                       [--baseline] [--step 1e-5] [--against REV]

Each case is the default train (``load_train()``, ``ModelOptions()``) solved
with ``exudyn_model.system.simulate.run`` (static preload, h = 1e-5 s, generalized-
alpha rho 0.8, modified Newton, relTol 1e-5, absTol 1e-3, one thread) in a
fresh subprocess, so build time, caches and peak memory do not leak from one
case into the next:

  ffrf         FFRF (Craig-Bampton, ObjectFFRFreducedOrder) shafts, C++ per-step connector path
  rotor        the Craig-Bampton shafts (boundary "full") as linear rotors in the non-rotating
               frame (exudyn_model.shafts.rotor: constant-matrix ObjectGenericODE2 on Rxyz seat nodes)
  rigid        the same train with rigid shafts
  ffrf-python  FFRF shafts, gear-mesh law in a plain Python user function per Newton
               iteration (``add_gear_mesh(method="python")``) instead of the per-step update
  rotor-python the same with rotor shafts (where the Python callbacks are a larger share)
  rotor-unfolded the rotor case with the gears as rigid bodies on the seat nodes and the engine as a
               rigid body (no constant mass matrix: the state before issue 13 item 2)
  rotor-symbolic the rotor case with the mesh and ripple laws as symbolic (C++) connector laws of
               per-step symbolic variables (``build.LAW_METHOD = "symbolic"``; measured slower)
  rotor-linear the rotor case with the linear mesh law of paper Eq. 9 (``mesh_law="linear"``)
               instead of the default contact law (separation, backlash, coast flank)
  rigid-linear, ffrf-linear  likewise
  ffrf-interface  (only with --baseline) FFRF with the pre-fix settings: floating frame
               on the first seat (``add_shaft(frame="interface")``), four-node seat
               position markers, Exudyn's modifiedNewtonContractivity 0.5
  ffrf-full-boundary  (only with --baseline) FFRF with the classic Craig-Bampton basis
               ([fe] boundary = "full": six static modes at every seat) instead of "loaded"

``--against REV`` also runs every case with the code of git revision REV (a temporary
``git worktree`` of it, removed afterwards; the measuring code is this file in both), the two
checkouts alternating in each repeat, so both see the same machine load; the table then has
a row "case@REV" per case and the ratio of the CPU times.

Printed per case: steps/s (wall and CPU time of SolveDynamic), wall seconds
per simulated second, Newton iterations per step, steps per Jacobian, build
and preload time, peak resident memory (``resource.getrusage``). Best of
``--repeat`` runs (the machine is shared; single runs vary by +-20 %). Run by
hand; prints a table, asserts nothing. docs/performance.md has the numbers.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")
CHECKOUT_ENV = "BENCH_CHECKOUT"  # the checkout whose packages a worker imports (--against)
sys.path.insert(0, os.environ.get(CHECKOUT_ENV) or str(Path(__file__).resolve().parents[1]))

CASES = ("ffrf", "rotor", "rigid", "ffrf-python", "rotor-python", "rotor-linear")
OPTIONAL_CASES = ("rigid-linear", "ffrf-linear", "rotor-unfolded", "rotor-symbolic")
BASELINE_CASES = ("ffrf-interface", "ffrf-full-boundary")


def _patch_baseline() -> None:
    """Pre-fix configuration: interface frame, 4-node position markers, contractivity 0.5."""
    import functools

    import exudyn.itemInterface as ii
    import exudyn_model.shafts.body as bodies
    import exudyn_model.system.simulate as simulate

    add_shaft = bodies.add_shaft
    bodies.add_shaft = functools.partial(add_shaft, frame="interface")
    marker = ii.MarkerSuperElementPosition

    def four_nodes(**kw):
        if len(kw.get("meshNodeNumbers", ())) == 2:  # widen to the seat's four quadrant nodes
            body, n = int(kw["bodyNumber"]), tuple(int(i) for i in kw["meshNodeNumbers"])
            kw["meshNodeNumbers"] = list(_QUADS.get((body, n), n))
            kw["weightingFactors"] = [1.0 / len(kw["meshNodeNumbers"])] * len(kw["meshNodeNumbers"])
        return marker(**kw)

    rigid_marker = ii.MarkerSuperElementRigid

    def remember(**kw):  # rigid markers are created first and carry the four quadrant nodes
        n = [int(i) for i in kw["meshNodeNumbers"]]
        _QUADS[(int(kw["bodyNumber"]), (n[0], n[2]))] = n
        return rigid_marker(**kw)

    ii.MarkerSuperElementPosition, ii.MarkerSuperElementRigid = four_nodes, remember
    settings = simulate.exudyn_settings

    def legacy(st):
        ss = settings(st)
        ss.timeIntegration.newton.modifiedNewtonContractivity = 0.5
        return ss

    simulate.exudyn_settings = legacy


_QUADS: dict = {}


def worker(case: str, t_end: float, step: float) -> dict:
    """Run one case in this process; returns the measurements."""
    import resource

    t0 = time.perf_counter()
    import exudyn as exu
    import exudyn_model.system.simulate as simulate
    from exudyn_model.config.params import load_train
    from exudyn_model.system.options import ModelOptions
    from exudyn_model.system.build import build_train

    if case == "ffrf-interface":
        _patch_baseline()
    if case == "rotor-unfolded":
        import exudyn_model.engine.drive as drive
        import exudyn_model.system.build as build

        build.FOLD_GEARS = drive.CONSTANT_MASS_ENGINE = False
    if case == "rotor-symbolic":
        import exudyn_model.system.build as build

        build.LAW_METHOD = "symbolic"
    if case.endswith("-python"):
        import functools
        import exudyn_model.system.build as build

        if hasattr(build, "LAW_METHOD"):
            build.LAW_METHOD = "python"
        else:  # before the laws moved into C++: build calls add_gear_mesh without a method
            build.add_gear_mesh = functools.partial(build.add_gear_mesh, method="python")
    timing = {}
    solve_dynamic = exu.MainSystem.SolveDynamic

    def timed_solve(self, *a, **k):
        c0, w0 = time.process_time(), time.perf_counter()
        try:
            return solve_dynamic(self, *a, **k)
        finally:
            timing["cpu"], timing["wall"] = time.process_time() - c0, time.perf_counter() - w0

    exu.MainSystem.SolveDynamic = timed_solve
    kind = case.split("-")[0] if case.split("-")[0] in ("rigid", "rotor") else "ffrf"
    train = load_train()
    if case == "ffrf-full-boundary":  # classic Craig-Bampton: all six masters of every seat
        import dataclasses

        train = dataclasses.replace(train, fe=dataclasses.replace(train.fe, boundary="full"))
    model = build_train(train, ModelOptions(shafts=kind, mesh_law="linear" if case.endswith("-linear") else "contact"))
    t_build = time.perf_counter() - t0
    st = simulate.SolverSettings(t_end=t_end, step=step, output_step=max(2e-5, step))
    t1 = time.perf_counter()
    res = simulate.run(model, st, progress=False)
    t_run = time.perf_counter() - t1
    solver = model.mbs.sys["dynamicSolver"]
    n = st.n_steps
    return dict(case=case, completed=bool(res.completed), steps=n, t_end=t_end, step=step,
                wall=timing["wall"], cpu=timing["cpu"], sps_wall=n / timing["wall"], sps_cpu=n / timing["cpu"],
                wall_per_s=timing["wall"] / t_end, cpu_per_s=timing["cpu"] / t_end,
                it_per_step=solver.it.newtonStepsCount / n, steps_per_jac=n / max(1, solver.it.newtonJacobiCount),
                build=t_build, preload=t_run - timing["wall"],
                peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)


def run_case(case: str, t_end: float, step: float, checkout: str | None = None) -> dict:
    cmd = [sys.executable, __file__, "--worker", case, "--t-end", repr(t_end), "--step", repr(step)]
    env = dict(os.environ)
    if checkout:
        env[CHECKOUT_ENV] = checkout
        env["PYTHONPATH"] = checkout + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    out = subprocess.run(cmd, capture_output=True, text=True, env=env)
    for line in reversed(out.stdout.splitlines()):
        if line.startswith("{"):
            return json.loads(line)
    raise RuntimeError(f"case {case} failed:\n{out.stdout[-2000:]}\n{out.stderr[-4000:]}")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--t-end", type=float, default=0.01, help="simulated time per case [s]")
    p.add_argument("--step", type=float, default=1e-5, help="time step [s]")
    p.add_argument("--repeat", type=int, default=1, help="runs per case, best is reported")
    p.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES + OPTIONAL_CASES + BASELINE_CASES)
    p.add_argument("--baseline", action="store_true", help="also run the pre-fix FFRF configurations (ffrf-interface, ffrf-full-boundary)")
    p.add_argument("--against", metavar="REV", help="also run every case with git revision REV (a temporary "
                   "worktree), alternating with this checkout")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        print(json.dumps(worker(a.worker, a.t_end, a.step)))
        return
    cases = list(a.cases) + [c for c in BASELINE_CASES if a.baseline and c not in a.cases]
    with _worktree(a.against) as other:
        rows = _measure(cases, a, other)
    head = (f"{'case':18s} {'steps/s':>8s} {'steps/s':>8s} {'wall s':>8s} {'it/':>5s} {'steps/':>7s} "
            f"{'build':>6s} {'preload':>7s} {'peak':>7s}")
    print(f"default train, 2000 r/min, h = {a.step:g} s, {a.t_end:g} s simulated, one thread")
    print(head)
    print(f"{'':18s} {'(wall)':>8s} {'(CPU)':>8s} {'per s':>8s} {'step':>5s} {'Jac':>7s} {'[s]':>6s} {'[s]':>7s} "
          f"{'[MB]':>7s}")
    for r in rows:
        print(f"{r['case']:18s} {r['sps_wall']:8.0f} {r['sps_cpu']:8.0f} {r['wall_per_s']:8.1f} {r['it_per_step']:5.2f} "
              f"{r['steps_per_jac']:7.1f} {r['build']:6.1f} {r['preload']:7.1f} {r['peak_mb']:7.0f}"
              + ("" if r["completed"] else "  (did not complete)"))
    by = {r["case"]: r for r in rows}
    if a.against:
        for case in cases:
            o = by.get(f"{case}@{a.against}")
            if o and case in by:
                print(f"{case}: {a.against} / this checkout CPU time {o['cpu'] / by[case]['cpu']:.2f} x "
                      f"(wall: {o['wall'] / by[case]['wall']:.2f} x)")
    if "ffrf" in by and "rigid" in by:
        print(f"FFRF / rigid wall time: {by['ffrf']['wall'] / by['rigid']['wall']:.1f} x "
              f"(CPU: {by['ffrf']['cpu'] / by['rigid']['cpu']:.1f} x)")
    if "rotor" in by and "rigid" in by:
        print(f"rotor / rigid wall time: {by['rotor']['wall'] / by['rigid']['wall']:.1f} x "
              f"(CPU: {by['rotor']['cpu'] / by['rigid']['cpu']:.1f} x)")
    for kind in ("rotor", "rigid", "ffrf"):
        if kind in by and f"{kind}-linear" in by:
            print(f"{kind}: contact / linear mesh law CPU time: {by[kind]['cpu'] / by[kind + '-linear']['cpu']:.2f} x "
                  f"(wall: {by[kind]['wall'] / by[kind + '-linear']['wall']:.2f} x)")
    if "ffrf" in by and "ffrf-interface" in by:
        print(f"speed-up of the fix (CPU): {by['ffrf-interface']['cpu'] / by['ffrf']['cpu']:.2f} x")


def _measure(cases, a, other) -> list:
    """Best-of-repeat rows of every case (and of every case at --against, alternating)."""
    sides = [(None, "")] + ([(other, f"@{a.against}")] if other else [])
    best = {}
    for case in cases:
        for _ in range(max(1, a.repeat)):
            for checkout, suffix in sides:
                r = run_case(case, a.t_end, a.step, checkout)
                r["case"] = case + suffix
                if r["case"] not in best or r["cpu"] < best[r["case"]]["cpu"]:
                    best[r["case"]] = r
        print(f"  {case}: done ({best[case]['wall']:.1f} s solve)", file=sys.stderr, flush=True)
    rows = []
    for case in cases:
        rows += [best[case + suffix] for _, suffix in sides]
    return rows


@contextlib.contextmanager
def _worktree(rev):
    """A temporary detached git worktree of `rev` (None: no worktree), removed on exit."""
    if not rev:
        yield None
        return
    repo = Path(__file__).resolve().parents[1]
    path = Path(tempfile.mkdtemp(prefix="bench_against_"))
    subprocess.run(["git", "-C", str(repo), "worktree", "add", "--detach", str(path), rev], check=True,
                   capture_output=True)
    try:
        yield str(path)
    finally:
        subprocess.run(["git", "-C", str(repo), "worktree", "remove", "--force", str(path)], capture_output=True)
        shutil.rmtree(path, ignore_errors=True)


if __name__ == "__main__":
    main()
