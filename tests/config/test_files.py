"""config.files: atomic writes leave the old file or the new one, with the permissions of a plain file."""
import os
from pathlib import Path
import stat

import pytest

from exudyn_model.config.files import write_atomic, write_path_atomic, write_text_atomic


def _mode(p: Path) -> int:
    return stat.S_IMODE(p.stat().st_mode)


@pytest.fixture()
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_atomic_files_get_the_mode_of_a_plainly_created_file(tmp_path, umask_022):
    """Reference: open() creates 0o666 & ~umask = 0o644 (a temporary file alone would be 0o600)."""
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    a = write_text_atomic(tmp_path / "a.txt", "a")
    b = write_path_atomic(tmp_path / "b.txt", lambda p: Path(p).write_text("b"))
    assert _mode(a) == _mode(b) == _mode(plain) == 0o644
    assert a.read_text() == "a" and b.read_text() == "b"


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "r.bin"
    write_atomic(target, lambda f: f.write(b"old"))

    def broken(f):
        f.write(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomic(target, broken)
    with pytest.raises(OSError, match="disk full"):
        write_path_atomic(target, lambda p: (_ for _ in ()).throw(OSError("disk full")))
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.bin"]
