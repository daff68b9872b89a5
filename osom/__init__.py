"""osom - Offshore Ship Operation Model.

Marine crane operations on dynamically positioned vessels, with the crane's
hydraulic system, simulated in C (SUNDIALS) behind a small Python layer.
"""
from . import _core
from .model import Case, Component, Fluid, Node, SolverSettings, component_types
from .results import Results
from .simulator import Simulator, SolverError
from . import cases
from .sweep import sweep
from .waves import WaveWarning  # binds osom.waves (irregular seas) and osom.WaveWarning

__version__ = "0.1.0"
__all__ = ["Case", "Component", "Fluid", "Node", "SolverSettings", "Results", "Simulator",
           "SolverError", "cases", "sweep", "component_types"]
