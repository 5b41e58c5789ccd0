"""fem.cache_lock: concurrent processes computing one cache entry compute it once (the others wait and
load it); without the lock they compute it several times; with caching off the lock is a no-op."""
from contextlib import nullcontext
import multiprocessing
import os
from pathlib import Path
import time

import numpy as np
import pytest

from fem import cache
from fem.cache_lock import lock_path, locked

N = 3


def _load_or_compute(folder: str, use_lock: bool) -> None:
    """The pattern of shafts.reduce: under the lock, load the entry or compute (slowly) and store it.
    Each process says it is ready, waits for "go" (so that all start together) and leaves a file
    "computed-<pid>" if it computed."""
    d = Path(folder)
    (d / f"ready-{os.getpid()}").write_text("x")
    while not (d / "go").exists():
        time.sleep(0.01)
    with locked("locktest", "entry") if use_lock else nullcontext():
        if cache.load("locktest", "entry") is None:
            (d / f"computed-{os.getpid()}").write_text("x")
            time.sleep(0.5)  # the computation: the others arrive meanwhile
            cache.store("locktest", "entry", {"a": np.arange(3.0)})


def _computations(tmp_path, use_lock: bool) -> int:
    d = tmp_path / "work"
    d.mkdir()
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_load_or_compute, args=(str(d), use_lock)) for _ in range(N)]
    for p in procs:
        p.start()
    t0 = time.monotonic()
    while len(list(d.glob("ready-*"))) < N and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    (d / "go").write_text("x")
    for p in procs:
        p.join(120)
    assert all(p.exitcode == 0 for p in procs)
    return len(list(d.glob("computed-*")))


@pytest.mark.parametrize("use_lock, expected", [(True, 1), (False, N)])
def test_concurrent_processes_compute_an_entry_once_with_the_lock(tmp_path, monkeypatch, use_lock, expected):
    monkeypatch.setenv("POWERTRAIN_CACHE", str(tmp_path / "cache"))  # inherited by the spawned processes
    assert _computations(tmp_path, use_lock) == expected
    assert lock_path("locktest", "entry").parent == tmp_path / "cache" / "locks"


def test_caching_off_makes_the_lock_a_no_op(monkeypatch):
    monkeypatch.setenv("POWERTRAIN_CACHE", "off")
    assert lock_path("locktest", "entry") is None
    with locked("locktest", "entry"):
        pass
