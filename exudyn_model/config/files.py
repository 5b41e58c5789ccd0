"""Writing result files so that a folder never holds a half-written one.

Every file is written to a temporary name in its own folder and renamed into place
(os.replace is atomic on one file system): a reader, a crash or a kill sees the old file or the
new one, never part of it. The file gets the permissions of a plainly created one (0o666 less the
umask; a temporary file alone would be private to its owner).
"""
from __future__ import annotations

import os
from pathlib import Path
import tempfile
from typing import Callable


def _plain_mode() -> int:
    """The mode of a file created by open(): 0o666 less the process umask."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def write_atomic(path, write: Callable) -> Path:
    """Call write(binary file) on a temporary file in path's folder, then rename it to path."""
    def to_file(tmp):
        with open(tmp, "wb") as f:
            write(f)

    return write_path_atomic(path, to_file)


def write_path_atomic(path, write: Callable) -> Path:
    """Call write(temporary path) in path's folder, then rename it to `path` (for writers that want a
    path, not a file object: netCDF); the temporary file is removed if the write fails."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, _plain_mode())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def write_text_atomic(path, text: str) -> Path:
    """write_atomic of a UTF-8 text."""
    return write_atomic(path, lambda f: f.write(text.encode("utf-8")))
