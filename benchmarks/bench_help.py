"""How fast every `powertrain SUBCOMMAND --help` answers (issue 15: under 1 s).

    python benchmarks/bench_help.py [--repeat 3]

Each subcommand runs once to write its byte code (PYTHONDONTWRITEBYTECODE is dropped: a user's first call
writes it), then `--repeat` times; printed: the least CPU time (user + system of the child) and the least wall
time, and the load average before and after. CPU time is the fair figure on a shared machine; the same code
measured 0.3-0.7 s and 1.0-1.2 s of CPU on this 2-core machine on different days at load ~1.
tests/test_commands.py checks, without timing, that no --help imports a heavy module.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time

from exudyn_model.cli import main as dispatcher

TARGET_S = 1.0


def child_times(args, repeat: int) -> tuple[float, float]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run(args, capture_output=True, timeout=60, env=env, check=True)
    cpu, wall = [], []
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(args, capture_output=True, timeout=60, env=env, check=True)
        wall.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
    return min(cpu), min(wall)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="timed calls per subcommand (default 3)")
    a = ap.parse_args(argv)
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    slow = []
    for sub in dispatcher.SUBCOMMANDS:
        if not dispatcher.available(sub):
            continue
        cpu, wall = child_times([sys.executable, "-m", "exudyn_model.cli.main", sub, "--help"], a.repeat)
        flag = "" if cpu < TARGET_S else f"  > {TARGET_S} s"
        slow += [sub] if flag else []
        print(f"  {sub:<12} CPU {cpu:5.2f} s   wall {wall:5.2f} s{flag}")
    print(f"load average after: {os.getloadavg()[0]:.2f}; over {TARGET_S} s of CPU: {slow or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
