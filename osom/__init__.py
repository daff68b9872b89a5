"""osom - Offshore Ship Operation Model.

Marine crane operations on dynamically positioned vessels, with the crane's
hydraulic system, simulated in C (SUNDIALS) behind a small Python layer.
"""
# The one place of osom's version: pyproject.toml reads it from here (scikit-build-core's
# regex provider), so the wheel's metadata and osom.__version__ cannot differ.
__version__ = "0.1.0"


def _import_core():
    """osom._core, the compiled extension; a clear ImportError where it is missing, as in
    the source tree, whose osom/ folder shadows the installed package when Python is
    started from the repository's root (the cwd comes first on sys.path)."""
    import os
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        from . import _core
    except ImportError as e:
        if any(n.startswith("_core") and n.endswith((".so", ".pyd")) for n in os.listdir(here)):
            raise                                   # built, but it does not load: keep the real cause
        raise ImportError(
            f"osom's compiled core (osom/_core) is not in {here}: this is osom's source tree, not the "
            "installed package.  Install osom with `pip install .` (from the repository's root) and run "
            "Python from another folder, or with `python -P` (Python 3.11+), which keeps the current "
            "folder off sys.path.", name="osom._core", path=here) from None
    return _core


_core = _import_core()

from .model import Case, Component, Fluid, Node, SolverSettings, component_types  # noqa: E402
from .results import Results  # noqa: E402
from .simulator import Simulator, SolverError  # noqa: E402
from . import cases  # noqa: E402
from .sweep import sweep  # noqa: E402
from .waves import WaveWarning  # noqa: E402  (binds osom.waves, irregular seas, and osom.WaveWarning)
from . import vtf  # noqa: E402  (osom.vtf.read: the GLview VTF reader)
from . import live  # noqa: E402  (osom.live.replay: a recorded live session played back)

#: the subpackages imported on first use (``osom.fmu.export(...)`` after ``import osom``):
#: each pulls in what it needs (matplotlib, xarray, starlette, ...) only when reached
_LAZY = ("circuit", "fmu", "hydro", "live_server", "operability", "report", "splash", "studies", "vessel_hydro",
         "viz", "weather")


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'osom' has no attribute {name!r}")


__all__ = ["Case", "Component", "Fluid", "Node", "SolverSettings", "Results", "Simulator",
           "SolverError", "WaveWarning", "cases", "sweep", "component_types", "vtf", "waves", "live",
           "__version__"]
