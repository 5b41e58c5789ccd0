"""A file lock around a cached computation, so that concurrent processes never compute one entry twice.

``locked(kind, key)`` holds an inter-process lock (``filelock``; fcntl/msvcrt underneath) on
``<cache folder>/locks/<kind>-<key>.lock`` while a caller loads-or-computes the entry (kind, key) of
fem.cache: a second process asking for the same entry waits, then loads what the first one stored.
The lock is advisory and released when its holder exits or dies (the OS drops it). With caching off
(fem.cache.cache_dir() is None) it is a no-op. A lock that cannot be had in ``timeout_s`` (a folder
without write permission, a stuck holder) gives a CacheWarning and the computation runs unlocked:
at worst it is repeated, never wrong (the cache writes are atomic).
"""
from __future__ import annotations

from contextlib import contextmanager
import warnings

from filelock import FileLock, Timeout

from fem.cache import CacheWarning, cache_dir, entry_name

LOCK_TIMEOUT_S = 3600.0  # longer than the longest reduction (the crankshaft, ~5 min cold under load)


def lock_path(kind: str, key: str):
    """The lock file of entry (kind, key), or None when caching is off."""
    entry_name(kind, key)  # checks the names
    d = cache_dir()
    return None if d is None else d / "locks" / f"{kind}-{key}.lock"


@contextmanager
def locked(kind: str, key: str, timeout_s: float = LOCK_TIMEOUT_S):
    """Hold the lock of entry (kind, key) inside the block (module docstring)."""
    path = lock_path(kind, key)
    if path is None:
        yield
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        lock = FileLock(str(path), timeout=timeout_s)
        lock.acquire()
    except (OSError, Timeout) as exc:
        warnings.warn(f"cache lock {path} not taken ({exc}); computing without it", CacheWarning, stacklevel=3)
        yield
        return
    try:
        yield
    finally:
        lock.release()
