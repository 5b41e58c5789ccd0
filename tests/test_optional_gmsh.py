"""gmsh is optional (the `crankshaft` extra, fem.optional): without it every default case works, and what needs it
(the crankshaft's mesh) stops with one line naming the extra to install, or the system libraries when gmsh is
installed but cannot load them (the PyPI wheel needs libGLU & co., an OSError on a headless machine)."""
import sys

import pytest

from exudyn_model.cli import main as dispatcher
from fem import optional
from fem.optional import MissingDependency, require


@pytest.fixture()
def no_gmsh(monkeypatch):
    monkeypatch.setitem(sys.modules, "gmsh", None)  # `import gmsh` raises ImportError


def test_missing_gmsh_names_the_extra(no_gmsh):
    with pytest.raises(MissingDependency, match=r'gmsh is not installed; it is needed for meshing the crankshaft.*'
                                                r'pip install "powertrain-mbd\[crankshaft\]"'):
        require("gmsh")


def test_gmsh_without_its_system_libraries_names_them(monkeypatch):
    def broken(name):
        raise OSError("libGLU.so.1: cannot open shared object file: No such file or directory")

    monkeypatch.setattr(optional, "import_module", broken)
    with pytest.raises(MissingDependency, match=r"gmsh is installed but cannot be loaded \(libGLU.so.1.*"
                                                r"apt-get install libglu1-mesa"):
        require("gmsh")


def test_the_engine_with_an_ffrf_crankshaft_says_what_to_install(no_gmsh, monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("POWERTRAIN_CACHE", "off")  # a cached crankshaft would need no mesher
    assert dispatcher.main(["engine", "--crankshaft", "ffrf", "--cycles", "1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: gmsh is not installed") and "[crankshaft]" in err and "Traceback" not in err


def test_no_program_imports_gmsh_at_import_time():
    """Every program imports (what --help and a default run load) in a fresh process where gmsh cannot be
    imported."""
    import subprocess

    code = ("import sys; sys.modules['gmsh'] = None\n"
            "from exudyn_model.cli import main\n"
            "import importlib\n"
            "for sub, (module, _) in main.SUBCOMMANDS.items():\n"
            "    if main.available(sub):\n"
            "        importlib.import_module('exudyn_model.cli.' + module)\n"
            "print('ok')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr
