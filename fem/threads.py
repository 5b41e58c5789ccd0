"""The BLAS thread count of the FE reductions (one thread by default).

OpenBLAS starts one thread per core for every large dense product (the Gram matrices of
the FFRF precomputation, ARPACK's orthogonalization, SuperLU's supernode updates) and its
idle threads spin while they wait for work. On a machine whose cores are already busy,
those threads compete with the main thread and with each other: on the shared 2-core
machine under load 2-5 the crankshaft's 110 x 110 Gram product took 6.3 s with the default
two threads and 0.15 s with one (docs/performance.md, "Crankshaft FFRF precomputation"). The
reductions therefore run their BLAS calls on one thread; ``POWERTRAIN_BLAS_THREADS=N`` (an
integer 1-256, or "default" for the BLAS library's own choice) changes that.
"""
from __future__ import annotations

from contextlib import contextmanager
import os
from typing import Iterator

from threadpoolctl import threadpool_limits

ENV = "POWERTRAIN_BLAS_THREADS"
DEFAULT_THREADS = 1
MAX_THREADS = 256


def blas_thread_limit() -> int | None:
    """The thread count for the BLAS calls of a reduction: ``POWERTRAIN_BLAS_THREADS`` (1-256),
    None for "default" (no limit), else DEFAULT_THREADS (1)."""
    v = os.environ.get(ENV, "").strip().lower()
    if v == "":
        return DEFAULT_THREADS
    if v == "default":
        return None
    try:
        n = int(v)
    except ValueError:
        n = 0
    if not 1 <= n <= MAX_THREADS:
        raise ValueError(f"{ENV} must be an integer 1 to {MAX_THREADS} or 'default', got {v!r}")
    return n


@contextmanager
def reduction_threads() -> Iterator[None]:
    """Run the block with the BLAS thread count of :func:`blas_thread_limit` (restored after)."""
    n = blas_thread_limit()
    if n is None:
        yield
        return
    with threadpool_limits(limits=n, user_api="blas"):
        yield
