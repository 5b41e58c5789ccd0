"""Optional dependencies: imported where a feature needs them, with an error that says how to install them.

gmsh (the crankshaft's tet mesh, fem.crankshaft_mesh) is the optional one:
``pip install "powertrain-mbd[crankshaft]"`` (from a checkout: ``pip install ".[crankshaft]"``). Its PyPI wheel
also needs the X11/OpenGL libraries of the system (libGLU, libGL, libXcursor, libXft, libXinerama: on
Debian/Ubuntu ``apt-get install libglu1-mesa libxcursor1 libxft2 libxinerama1``); without them ``import gmsh``
fails with an OSError, reported the same way.
"""
from __future__ import annotations

from importlib import import_module

# module -> (the extra that installs it, what needs it)
OPTIONAL = {"gmsh": ("crankshaft", "meshing the crankshaft (--crankshaft ffrf, the crankshaft's modal report)")}
SYSTEM_LIBRARIES = {"gmsh": "apt-get install libglu1-mesa libxcursor1 libxft2 libxinerama1"}


class MissingDependency(ImportError):
    """An optional dependency is not installed or cannot be loaded; the message says what to install."""


def require(module: str):
    """The imported optional `module` (a key of OPTIONAL); MissingDependency naming the extra, or the system
    libraries when the module is installed but cannot load them."""
    extra, purpose = OPTIONAL[module]
    try:
        return import_module(module)  # optional and heavy: imported only when a feature needs it
    except OSError as e:  # installed, but a system library is missing (ctypes.CDLL)
        raise MissingDependency(f"{module} is installed but cannot be loaded ({e}); it is needed for {purpose}; "
                                f"install its system libraries, e.g. {SYSTEM_LIBRARIES.get(module, '')}") from None
    except ImportError:
        raise MissingDependency(f"{module} is not installed; it is needed for {purpose}: "
                                f"pip install \"powertrain-mbd[{extra}]\" (from a checkout: pip install "
                                f"\".[{extra}]\")") from None
