"""Case definitions: nodes, components, fluid and solver settings as dataclasses.

A :class:`Case` is plain data (SI units throughout) that pickles, so it can be
sent to process pools and Dask workers.  It is turned into the compiled model
by :class:`osom.Simulator`; every parameter name, unit, default and allowed
range comes from the C name table (``osom._core.component_types()``), except the
case-level settings (``t_end``, ``dt_out``, ``solver.*``: CASE_SETTINGS and
SOLVER_SETTINGS below) and the case factories' arguments (``osom.cases.arguments``),
which are declared with :class:`osom.params.Arg`.
"""
from __future__ import annotations

import copy
import difflib
import math
import numbers
import os
import re
import sys
import warnings
from dataclasses import dataclass, field, fields, replace
from functools import lru_cache
from typing import Any, Callable, Mapping, Sequence

from . import _core
from . import waves as _waves
from .params import Arg, Limit, ParamTypeError, _check_bool, _is_bool, _real, _scalar, _shown, check_args, factory as _declared_factory, factory_arguments
from .waves import G as _WAVE_G, WaveWarning

__all__ = ["Node", "Component", "Fluid", "SolverSettings", "Case", "component_types", "CASE_SETTINGS",
           "SOLVER_SETTINGS", "FLUID_SETTINGS", "NODE_SETTINGS", "SEA_SETTINGS"]


#: a unit of the name table that stands for the unit of the output a component's link
#: reads (comp.h's OSOM_UNIT_LINK): a controller's is its actuator's position unit
LINK_UNIT = "[link]"


@lru_cache(maxsize=1)
def component_types() -> dict:
    """The C name table: type -> ports, params (name, unit, default, range, len, doc and
    ``tunable``: read at each evaluation only, so an FMU may change it between steps,
    ``osom.fmu``), states, signals.
    A unit holding ``[link]`` (LINK_UNIT) is the unit of the output the component's link
    reads, resolved per case by :meth:`Case.param_unit` and in a run's ``Results.units``."""
    return _core.component_types()


@dataclass
class Node:
    """A hydraulic node: a control volume whose absolute pressure is a state, or a tank.

    name    unique within the case; its pressure is the state ``NAME.p`` (Pa, absolute)
    volume  fluid volume of the lines and fittings (m^3)
    p0      initial pressure (Pa, absolute); a tank's fixed pressure
    tank    True: fixed pressure p0, no state
    """

    name: str
    volume: float = 1e-3        # m^3, fluid volume of lines and fittings
    p0: float = 1e5             # Pa (absolute), initial pressure
    tank: bool = False          # fixed pressure p0, no state


@dataclass
class Component:
    """One component of a case.

    type    a component type of the C name table (``osom.component_types()``)
    name    unique within the case; its parameters are ``NAME.PARAM``
    ports   the node names its ports connect to, in the type's port order
    links   names of the components whose outputs it reads (a valve its controller, ...)
    params  parameter name -> value (SI units; the table's defaults fill the rest)
    init    state name -> initial value, replacing the type's own
    """

    type: str
    name: str
    ports: tuple = ()
    links: tuple = ()
    params: dict = field(default_factory=dict)
    init: dict = field(default_factory=dict)


@dataclass
class Fluid:
    """Hydraulic oil, the same in every node; set on a case as ``fluid.NAME``.

    rho            density (kg/m^3)
    nu             kinematic viscosity (m^2/s; ISO VG 46 at 40 C)
    p_tank         tank pressure (Pa, absolute)
    variable_beta  True: the bulk modulus of eq. 6.4 (beta_f, beta_wall, air_ratio), not beta
    beta           constant bulk modulus (Pa; Table 6.2)
    beta_f, beta_wall   oil and pipe-wall moduli of eq. 6.4 (Pa)
    air_ratio      entrained air n = V_gas / V_fluid of eq. 6.4
    p_min          width of the zero-pressure barrier of the compliance laws (Pa)
    p_cav          below it the constant modulus collapses, as in cavitation (Pa)
    dp_lam         laminar transition of the orifice law (Pa)
    """

    rho: float = 870.0          # kg/m^3
    nu: float = 4.6e-5          # m^2/s (ISO VG 46 at 40 C)
    p_tank: float = 1e5         # Pa (absolute)
    variable_beta: bool = False
    beta: float = 1.6e9         # Pa, constant bulk modulus (Table 6.2)
    beta_f: float = 1.6e9       # Pa, fluid modulus in eq. 6.4
    beta_wall: float = 200e9    # Pa, pipe modulus in eq. 6.4
    air_ratio: float = 3e-4     # n = V_gas / V_fluid (thesis default)
    p_min: float = 100.0        # Pa, width of the zero-pressure barrier in the compliance laws
    p_cav: float = 0.5e5        # Pa, below it the constant modulus collapses (cavitation)
    dp_lam: float = 1e3         # Pa, laminar transition of the orifice law

    def as_dict(self) -> dict:
        """Every field as a float (variable_beta 0 or 1), type-checked naming fluid.<field>;
        the C fluid table checks the ranges."""
        out = {}
        for f in fields(self):
            v, name = getattr(self, f.name), f"fluid.{f.name}"
            if f.name == "variable_beta":
                out[f.name] = float(_check_bool(name, v))
            else:
                out[f.name] = _real(name, v)
        return out


@dataclass
class SolverSettings:
    """Integrator: 'bdf' (CVODE, default), 'adams', fixed-step 'euler' / 'rk4' with step h,
    or 'mri' (ARKODE MRIStep multirate: the vessel's pose and the DP's states at the fixed
    slow step h_slow, everything else in an adaptive implicit inner stepper at rtol).

    ``jacobian`` chooses CVODE's Newton matrix: 'dense' (LU, CVODE's own difference
    quotients, one right-hand side per state), 'sparse' (a sparse LU, splu.c's up to 512
    states and KLU above, over the model's structural
    pattern, one right-hand side per colour of columns that share no row), or 'auto'
    (the default: sparse for 40 or more dynamic states when the pattern is at most half
    full and the build has KLU, else dense; with a BEM vessel's radiation memory, assembled
    as 'analytic' does: the memory's columns all reach the vessel's accelerations, so
    differences would need one right-hand side each), or 'analytic' (the Jacobian assembled by the
    chain rule from each component's partial derivatives, closed-form where the component
    type has them and a difference quotient of that component alone where it has not; in
    the matrix 'auto' would choose).  All give the same solution to the solver's
    tolerance; only the cost differs.  'mri' keeps its own Newton matrix.

    ``h``: the fixed step of 'euler'/'rk4', at least 1e-9 s; for CVODE and 'mri' the largest
    (inner) step, 0 (the default) for none or at least 1e-9 s.  ``h_slow``: at least 1e-9 s.
    (Below 1e-9 s, CVODE's first step, a simulated second takes over 1e9 steps.)

    ``max_steps``: the most steps the solver takes between two stops of a run (an output row,
    a VTF frame, an input breakpoint) before it gives up with :class:`osom.SolverError`:
    CVODE's steps over every call between the two stops (a range check's false alarm ends a
    call and the next goes on; the count runs across them), the steps of 'euler' and 'rk4', the slow steps of 'mri', and the
    inner steps of 'mri' in one slow stage.  A solver that makes no progress stops earlier
    (see :class:`osom.SolverError`).

    ``h_min``: the smallest step of 'bdf', 'adams' and the inner stepper of 'mri' (CVODE's
    and ARKStep's hmin), 0 (the default) for none.  Set, a run whose step must fall below it
    (a collapse: a model driven outside its range, a singularity) stops at once with a
    :class:`osom.SolverError` naming it, instead of grinding on through ``max_steps`` tiny
    steps.  The steps are the solver's own, but the first is at least h_min (CVODE's first
    step is otherwise 1e-9 s), so the records differ within the tolerance.  It binds every
    step: the crane operation needs steps near 1e-9 s at its start and stops at once with
    h_min = 1e-8 s; the free vessel runs with 1e-4 s.  Not for 'euler' and 'rk4' (their step
    is ``h``)."""

    method: str = "bdf"
    rtol: float = 1e-6
    atol_scale: float = 1.0
    h: float = 0.0              # fixed step (euler/rk4) or max (inner) step (CVODE, mri) if > 0; >= 1e-9 s
    max_steps: int = 500000     # steps between two stops of a run (output, frame, breakpoint)
    jacobian: str = "auto"      # 'auto', 'dense', 'sparse' or 'analytic' (CVODE's Newton matrix)
    h_slow: float = 0.01        # s, the slow step of 'mri'
    h_min: float = 0.0          # s, the smallest step of bdf, adams and mri's inner stepper; 0: none

    def checked(self) -> dict:
        """The settings converted and checked against SOLVER_SETTINGS (ValueError or
        ParamTypeError naming ``solver.<field>`` and its range)."""
        return check_args(SOLVER_SETTINGS, {f.name: getattr(self, f.name) for f in fields(self)})

    def apply(self, core) -> None:
        """Set these options on an osom._core.Simulator (raises ValueError when out of range)."""
        v = self.checked()
        core.set_solver(v["method"], v["rtol"], v["atol_scale"], v["h"], v["max_steps"],
                        jacobian=v["jacobian"], h_slow=v["h_slow"], h_min=v["h_min"])


_FIXED_STEP = ("euler", "rk4")

#: the solver settings' declared types, units and ranges (the C core checks them again)
SOLVER_SETTINGS = {a.name.partition(".")[2]: a for a in (
    Arg("solver.method", str, choices=("bdf", "adams", "euler", "rk4", "mri"),
        doc="integrator: CVODE BDF or Adams, fixed-step Euler or RK4, or ARKODE MRIStep multirate"),
    Arg("solver.rtol", float, "-", 1e-14, 1.0, hi_open=True, doc="relative tolerance of the adaptive methods",
        why="below about 100 machine epsilons no step can meet it"),
    Arg("solver.atol_scale", float, "-", 0.0, 1e10, lo_open=True,
        doc="factor on every state's absolute tolerance (the name table's atol)"),
    Arg("solver.h", float, "s", 0.0, 1e6, doc="fixed step of euler/rk4; largest (inner) step of bdf, adams, mri if > 0",
        lo_limit=Limit(lambda a: 0.0 if a.get("method") in _FIXED_STEP else None,
                       "solver.method = {method!r} is a fixed-step method: it needs solver.h > 0", open=True)),
    Arg("solver.max_steps", int, "-", 1, 2**31 - 1, doc="most internal steps between two stops of a run (an output row, a VTF frame, an input breakpoint)",
        why="a C long on every platform, 32 bits on Windows"),
    Arg("solver.jacobian", str, choices=("auto", "dense", "sparse", "analytic"),
        doc="CVODE's Newton matrix: auto, dense LU, sparse LU, or analytic partial derivatives"),
    Arg("solver.h_min", float, "s", 0.0, 1e6,
        doc="smallest step of bdf, adams and mri's inner stepper (CVODE's hmin): a run that needs smaller steps "
            "stops; 0: none",
        hi_limit=(Limit(lambda a: 0.0 if a.get("method") in _FIXED_STEP else None,
                        "solver.method = {method!r} is a fixed-step method: its steps are solver.h"),
                  Limit(lambda a: a["h"] if a.get("method") not in _FIXED_STEP and a.get("h", 0.0) > 0 else None,
                        "solver.h = {h} s is the largest step"))),
    Arg("solver.h_slow", float, "s", 1e-9, math.inf, hi_open=True,
        doc="the slow step of 'mri' (the vessel's pose and the DP)",
        why="the steps' floor OSOM_H_MIN (csrc/core/sim.h), CVODE's first step: a smaller step is lost in "
            "the rounding of t long before a run ends"),
)}

#: the case-level settings (every factory's t_end takes the same declaration)
CASE_SETTINGS = {
    "t_end": Arg("t_end", float, "s", 0.0, 1e6, lo_open=True, doc="end of the run (simulated time)",
                 why="a sea state is usually taken as stationary over 3 hours (10 800 s); 1e6 s (11.6 days) "
                     "bounds any operation"),
    "dt_out": Arg("dt_out", float, "s", 0.0, 1e6, lo_open=True, doc="interval of the recorded rows",
                  why="at most t_end's bound"),
}
_CASE_KEYS = tuple(CASE_SETTINGS)

#: the fluid's fields: csrc/sim.c's fluid table (fluid_keys) gives the ranges, which the C core
#: checks; the units and docs are Fluid's.  tests/test_cli.py checks every bound against the C.
FLUID_SETTINGS = {a.name.partition(".")[2]: a for a in (
    Arg("fluid.rho", float, "kg/m^3", 1.0, 1e5, doc="oil density",
        why="from 1 kg/m^3 (air at sea level), below every liquid the laws are written for (mineral oil "
            "870, water 1000); below 1.1e-308 the orifice law's 2 / rho overflows"),
    Arg("fluid.nu", float, "m^2/s", 0.0, 1.0, lo_open=True, doc="kinematic viscosity (ISO VG 46 at 40 C: 4.6e-5)"),
    Arg("fluid.p_tank", float, "Pa", 0.0, 1e9, doc="tank pressure (absolute)"),
    Arg("fluid.variable_beta", bool, doc="bulk modulus of eq. 6.4 (oil, air, pipe wall) instead of beta"),
    Arg("fluid.beta", float, "Pa", 0.0, 1e13, lo_open=True, doc="constant bulk modulus (Table 6.2)"),
    Arg("fluid.beta_f", float, "Pa", 0.0, 1e13, lo_open=True, doc="oil modulus in eq. 6.4"),
    Arg("fluid.beta_wall", float, "Pa", 0.0, 1e15, lo_open=True, doc="pipe wall modulus in eq. 6.4"),
    Arg("fluid.air_ratio", float, "-", 0.0, 1.0, doc="entrained air n = V_gas / V_fluid in eq. 6.4"),
    Arg("fluid.p_min", float, "Pa", 0.0, 1e9, lo_open=True,
        doc="width of the zero-pressure barrier in the compliance laws"),
    Arg("fluid.p_cav", float, "Pa", 0.0, 1e9, lo_open=True,
        doc="below it the constant modulus collapses (cavitation)"),
    Arg("fluid.dp_lam", float, "Pa", 1e-9, 1e8, doc="laminar transition of the orifice law",
        why="from 1e-9 Pa: below any orifice's laminar transition (rho/2 (Re nu / (cd D))^2 is 1.4e-7 Pa for "
            "water through a 1 m orifice at Re 10), and the law's (dp^2 + dp_lam^2)^(1/4) is 0 at dp = 0 "
            "once dp_lam^2 underflows (below 1.5e-154 Pa): 0/0"),
)}

#: a node's fields: the ranges osom_model_add_node (csrc/sim.c) checks
NODE_SETTINGS = {
    "volume": Arg("volume", float, "m^3", 0.0, 1e6, lo_open=True, doc="fluid volume of the lines and fittings"),
    "p0": Arg("p0", float, "Pa", 0.0, 1e10, doc="initial pressure (absolute; a tank's fixed pressure)"),
}

#: the fields of a case's sea (osom.waves.Sea), the ranges its constructor checks
SEA_SETTINGS = {a.name.partition(".")[2]: a for a in (
    Arg("sea.hs", float, "m", 0.0, math.inf, lo_open=True, hi_open=True, optional=True,
        doc="significant wave height (None: a spectrum table)"),
    Arg("sea.tp", float, "s", *_waves._PERIODS, optional=True, doc="peak period (None: a spectrum table)"),
    Arg("sea.gamma", float, "-", 1.0, _waves.GAMMA_MAX, doc="JONSWAP peak enhancement (1: Pierson-Moskowitz)"),
    Arg("sea.nw", int, "-", 1, 1_000_000, doc="frequency components"),
    Arg("sea.t_up", float, "s", *_waves._PERIODS, optional=True, doc="longest period of the band (None: 2.5 tp)"),
    Arg("sea.t_dwn", float, "s", *_waves._PERIODS, optional=True, doc="shortest period of the band (None: tp / 5)"),
    Arg("sea.seed", int, "-", 0, 2**64 - 1, doc="seed of the phases and frequencies"),
    Arg("sea.heading", float, "rad", *_waves.HEADING_RANGE,
        doc="mean direction the waves travel towards, from north towards east",
        why="one turn either way (a larger value is probably in degrees)"),
    Arg("sea.spreading", str, choices=tuple(x for x in _waves._SPREADINGS if x), optional=True,
        doc="directional spreading (None: long-crested)"),
    Arg("sea.s", float, "-", 0.0, _waves._SPREAD_MAX, lo_open=True, optional=True,
        doc="width of the cos2s spreading (None: 5)"),
    Arg("sea.n", float, "-", 0.0, _waves._SPREAD_MAX, lo_open=True, optional=True,
        doc="width of the cosn spreading (None: 2)"),
    Arg("sea.nd", int, "-", 1, 10_000, optional=True, doc="directions (None: 15 when spread, else 1)"),
    Arg("sea.discretisation", str, choices=_waves._DISCRETISATIONS, doc="how the spectrum is cut into components"),
    Arg("sea.random_frequency", bool, doc="each component's frequency drawn uniformly in its bin"),
    Arg("sea.depth", float, "m", 0.0, math.inf, lo_open=True, hi_open=True, optional=True,
        doc="water depth (None: deep water)"),
)}


@dataclass
class Case:
    """A complete simulation case.

    Parameters are addressed by dotted names: ``"cylinder.load"`` (component
    parameter), ``"supply.volume"`` (node), ``"fluid.beta"``, ``"solver.rtol"``,
    ``"t_end"``, or a factory argument such as ``"load"`` for cases made by a
    factory in :mod:`osom.cases`.

    Build one with a factory (``osom.cases.single_cylinder()``, ``osom.cases.get(name)``)
    and change it with :meth:`with_params`, or from its fields: ``nodes`` (:class:`Node`),
    ``components`` (:class:`Component`), ``fluid``, ``solver`` (:class:`SolverSettings`),
    ``t_end`` and ``dt_out`` (s; what ``Simulator.run()`` uses by default), ``sea``
    (an :class:`osom.waves.Sea`, or None for calm water), ``hydro`` (the BEM database that
    vessels with ``hydro_model = 1`` read, see :mod:`osom.vessel_hydro`, or None); ``factory``, ``args`` and
    ``overrides`` record how a factory made it.  Building one warns
    (:class:`osom.WaveWarning`) when wave components are too short for a vessel's panels.
    """

    name: str
    nodes: list
    components: list
    fluid: Fluid = field(default_factory=Fluid)
    solver: SolverSettings = field(default_factory=SolverSettings)
    t_end: float = 30.0
    dt_out: float = 0.01
    description: str = ""
    sea: Any = None                     # osom.waves.Sea, or None for calm water
    hydro: Any = None                   # the BEM database of hydro_model = 1 vessels (osom.vessel_hydro), or None
    factory: str | None = None          # name of its declared factory (osom.params.factory)
    args: dict = field(default_factory=dict)       # its arguments
    overrides: dict = field(default_factory=dict)  # dotted params set after the factory

    def __post_init__(self):
        _warn_short_waves(self)

    # -- lookup ----------------------------------------------------------------
    def node(self, name: str) -> Node:
        """The :class:`Node` called ``name``; KeyError if the case has none."""
        for n in self.nodes:
            if n.name == name:
                return n
        raise KeyError(f"case {self.name!r} has no node {name!r}")

    def component(self, name: str) -> Component:
        """The :class:`Component` called ``name``; KeyError if the case has none."""
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"case {self.name!r} has no component {name!r}")

    def param_names(self) -> list[str]:
        """Every dotted parameter name this case accepts."""
        names = list(self.args) + list(_CASE_KEYS)
        names += [f"fluid.{f.name}" for f in fields(Fluid)]
        names += [f"solver.{f.name}" for f in fields(SolverSettings)]
        for n in self.nodes:
            names += ([] if n.tank else [f"{n.name}.volume"]) + [f"{n.name}.p0"]
        if self.sea is not None:
            names += [f"sea.{f.name}" for f in fields(self.sea) if not f.name.startswith("_")
                      and f.name != "spectrum_table"]
        types = component_types()
        for c in self.components:
            names += [f"{c.name}.{p['name']}" for p in types[c.type]["params"]]
            names += [f"{c.name}.init.{s[0]}" for s in types[c.type]["states"]]
        return list(dict.fromkeys(names))        # once each: a factory's t_end is also the case's

    def param_unit(self, key: str) -> str:
        """The unit of a component's parameter or initial state, ``"slew_ctrl.v_max"`` or
        ``"slew_ctrl.init.ie"``: the C name table's, where ``[link]`` (LINK_UNIT, a
        controller's reference and error: the unit of its actuator's position) becomes
        the unit of the output the component's first link reads, as the core does for the
        recorded states and signals (rad/s on the slew motor, m/s on a cylinder's rod)."""
        head, _, tail = key.partition(".")
        types = component_types()
        comp = self.component(head)
        T = types[comp.type]
        if tail.startswith("init."):
            unit = next((u for name, u, *_ in T["states"] if name == tail[5:]), None)
        else:
            unit = next((p["unit"] for p in T["params"] if p["name"] == tail), None)
        if unit is None:
            raise KeyError(f"component {head!r} ({comp.type}) has no parameter or state {tail!r}")
        if LINK_UNIT not in unit or not comp.links:
            return unit
        linked = self.component(comp.links[0])
        out = next(u for name, u, *_ in types[linked.type]["outputs"] if name == T["link_out"])
        return unit.replace(LINK_UNIT, out, 1)

    def params(self) -> dict:
        """Every scalar parameter with its current value (defaults filled in)."""
        out: dict[str, Any] = dict(self.args)
        out["t_end"], out["dt_out"] = self.t_end, self.dt_out
        out.update({f"fluid.{k}": v for k, v in self.fluid.as_dict().items()})
        for n in self.nodes:
            if not n.tank:
                out[f"{n.name}.volume"] = n.volume
            out[f"{n.name}.p0"] = n.p0
        types = component_types()
        for c in self.components:
            for p in types[c.type]["params"]:
                out[f"{c.name}.{p['name']}"] = c.params.get(p["name"], p["default"] if p["len"] == 1 else [])
        return out

    def describe(self, states: bool = False):
        """Every parameter of the case as a pandas DataFrame, one row each, in the order
        factory arguments, case settings (t_end, dt_out), solver settings, the sea's fields,
        component parameters, node parameters, fluid.  Columns: ``name`` (the dotted name
        ``with_params`` and ``osom run --set`` take), ``value`` (now), ``unit``, ``range``
        (as resolved for the case's arguments), ``doc``, ``type`` and ``group``.  What
        ``osom params CASE`` prints.  ``states=True`` adds the components' initial states
        (``NAME.init.STATE``; value None: the model's own initial value)."""
        import pandas as pd
        rows = [d.row(self.args) for d in _declared(self, _check_bool("states", states)).values()]
        return pd.DataFrame(rows, columns=list(_ROW_COLUMNS))

    def parse_param(self, name: str, text: str) -> Any:
        """A command-line string as the value of parameter ``name`` in its declared type:
        a factory argument by its :class:`osom.params.Arg` (``"3"`` for an int, ``"1.2"``
        for a str choice, ``"true"``, ``"none"``), ``solver.*`` and ``t_end``/``dt_out`` by
        SOLVER_SETTINGS and CASE_SETTINGS, component parameters by the C name table (a
        number, ``"true"``/``"false"`` for a 0/1 switch, ``"[0, 1, 2]"`` for a list), nodes,
        fluid and sea by NODE_SETTINGS, FLUID_SETTINGS and SEA_SETTINGS.  The value is
        checked against the declared range (ValueError, or ParamTypeError for the wrong type,
        naming the parameter, the value and the allowed range).  An unknown name returns the
        text unchanged: :meth:`with_params` then refuses it with a suggestion."""
        if not isinstance(text, str):           # a number here: parse is for the command line's text
            raise ParamTypeError(f"parse_param({name!r}, {text!r}): the value must be the text of a value, e.g. "
                                 f"{str(text)!r}; set a number with with_params({{{name!r}: {text!r}}})")
        d = _declared(self, True).get(name)
        return text if d is None else d.parse(text)

    # -- modification ------------------------------------------------------------
    def with_params(self, params: Mapping[str, Any] | None = None, **kw) -> "Case":
        """A copy with parameters changed; unknown names raise ValueError with a suggestion,
        values out of range raise ValueError naming the parameter and its range, values of
        the wrong type raise osom.params.ParamTypeError (a TypeError and a ValueError).
        A factory argument (``"load"``) rebuilds the case through its factory, checked
        against the factory's declared table (``osom.cases.arguments``); ``t_end``,
        ``dt_out`` and ``solver.*`` are checked against CASE_SETTINGS and SOLVER_SETTINGS
        at once; component, node and fluid parameters against the C name table when the
        case is validated (an error from a consistency check there is reported with the
        settings that led to it)."""
        try:                                  # "load=3" or 0 would have been no change, or dict()'s error
            if isinstance(params, (str, bytes)):
                raise TypeError
            changes = {} if params is None else dict(params)
        except (TypeError, ValueError):
            raise ParamTypeError(f"params = {_shown(params)} has the wrong type: allowed a dict "
                                 "of parameter name -> value, e.g. {'cylinder.load': 3e4}, or keywords") from None
        changes.update(kw)
        changes = {k: _scalar(v) for k, v in changes.items()}      # np.array(2.5): the 2.5 it holds
        known = set(self.param_names())
        for key in changes:
            if not isinstance(key, str):
                raise ParamTypeError(f"parameter names are dotted strings such as 'cylinder.load', not {key!r}")
            if key not in known:
                close = difflib.get_close_matches(key, sorted(known), n=3, cutoff=0.5)
                hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
                raise ValueError(f"unknown parameter {key!r} for case {self.name!r}{hint}")
        arg_changes = {k: v for k, v in changes.items() if k in self.args}
        new = self
        if arg_changes and self.factory:
            make = _declared_factory(self.factory)
            args = dict(self.args)
            args.update(arg_changes)
            new = make(**args)
            direct = dict(self.overrides)
            direct.update({k: v for k, v in changes.items() if k not in self.args})
            if direct:
                # a direct setting that the factory would now set differently would mask the change
                before, after = _settings(make(**self.args)), _settings(new)
                for key, value in direct.items():
                    if key in before and _differ(before[key], after.get(key, _ABSENT)):
                        raise ValueError(
                            f"{', '.join(repr(k) for k in arg_changes)} changes {key!r}, which is set "
                            f"directly to {value!r}; set it through one of the two only")
            new.overrides = dict(self.overrides)
            new = new._apply(self.overrides)
        rest = {k: v for k, v in changes.items() if k not in self.args}
        new = new._apply(rest)                   # a deep copy, also when rest is empty
        new.overrides.update(rest)
        try:
            new.validate()
        except ValueError as e:
            raise _naming(e, changes) from None
        return new

    def _apply(self, changes: Mapping[str, Any]) -> "Case":
        """A copy with dotted parameters set directly (not through the factory).  Each value
        is type-checked here, naming its key; the ranges of component, node and fluid
        parameters are the C name table's, checked by validate()."""
        new = copy.deepcopy(self)
        for key, value in changes.items():
            head, _, tail = key.partition(".")
            if key in _CASE_KEYS:
                setattr(new, key, CASE_SETTINGS[key].check(value))
            elif head == "fluid":
                setattr(new.fluid, tail, value)
                new.fluid.as_dict()                             # type check, naming fluid.<tail>
            elif head == "solver":
                setattr(new.solver, tail, SOLVER_SETTINGS[tail].check(value))
            elif head == "sea":
                new.sea = _replace_sea(new.sea, tail, value)    # rebuilt and checked
            elif any(n.name == head for n in new.nodes):
                setattr(new.node(head), tail, _real(key, value))
            else:
                comp = new.component(head)
                if tail.startswith("init."):
                    comp.init[tail[5:]] = _real(key, value, finite=True)
                else:
                    comp.params[tail] = _param_value(key, comp.type, tail, value)
        return new

    def validate(self) -> None:
        """Build the compiled model and its solver once; raises ValueError on any bad parameter
        (and warns, osom.WaveWarning, of wave components too short for a vessel's panels)."""
        sim = _core.Simulator(*self.to_core())
        self.solver.apply(sim)
        _warn_short_waves(self)

    @classmethod
    def from_provenance(cls, source) -> "Case":
        """The case a run's provenance describes, ready to run again (``Simulator(case).run()``
        gives the same records bit for bit): ``source`` is ``res.provenance``, a Results, or
        the path of a file osom wrote (``osom run``'s summary ``.json``, a ``.nc`` from
        ``Results.to_netcdf``, a ``.csv`` from ``Results.to_csv``).  See
        :func:`osom.provenance.to_case`."""
        from .provenance import to_case
        return to_case(source)

    # -- compiled form -----------------------------------------------------------
    def _check_fields(self) -> None:
        """The fields of a case built by hand have the types its parts need: ParamTypeError
        naming the field (else an AttributeError or a C argument error, naming nothing)."""
        if not isinstance(self.name, str):
            raise ParamTypeError(f"case name = {_shown(self.name)} has the wrong type: allowed a str")
        for what, items, kind in (("nodes", self.nodes, Node), ("components", self.components, Component)):
            if isinstance(items, (str, bytes, Mapping)) or not isinstance(items, (list, tuple)):
                raise ParamTypeError(f"case {self.name!r}: {what} = {_shown(items)} has the wrong type: allowed a "
                                     f"list of osom.{kind.__name__}")
            for i, x in enumerate(items):
                if not isinstance(x, kind):
                    raise ParamTypeError(f"case {self.name!r}: {what}[{i}] = {_shown(x)} has the wrong type: "
                                         f"allowed an osom.{kind.__name__}")
                for f in (("name",) if kind is Node else ("type", "name")):
                    if not isinstance(getattr(x, f), str):
                        raise ParamTypeError(f"case {self.name!r}: {what}[{i}].{f} = {_shown(getattr(x, f))} has the "
                                             "wrong type: allowed a str")
                for f in (() if kind is Node else ("params", "init")):
                    if not isinstance(getattr(x, f), Mapping):
                        raise ParamTypeError(f"component {x.name!r}: {f} = {_shown(getattr(x, f))} has the wrong "
                                             "type: allowed a dict of name -> value")
        for f, kind in (("fluid", Fluid), ("solver", SolverSettings), ("sea", (_waves.Sea, type(None)))):
            if not isinstance(getattr(self, f), kind):
                allowed = "an osom.waves.Sea or None (calm water)" if f == "sea" else f"an osom.{kind.__name__}"
                raise ParamTypeError(f"case {self.name!r}: {f} = {_shown(getattr(self, f))} has the wrong type: "
                                     f"allowed {allowed}")

    def to_core(self):
        """(nodes, components, fluid, sea, hydro) in the form osom._core.Simulator takes."""
        self._check_fields()
        index = {n.name: i for i, n in enumerate(self.nodes)}
        cindex = {c.name: i for i, c in enumerate(self.components)}
        nodes = []
        for n in self.nodes:
            tank = _check_bool(f"{n.name}.tank", n.tank)        # tank="no" would be a tank
            volume = 0.0 if tank else _real(f"{n.name}.volume", n.volume)
            nodes.append((n.name, tank, volume, _real(f"{n.name}.p0", n.p0)))
        comps = []
        for c in self.components:
            for k, v in c.params.items():
                _param_value(f"{c.name}.{k}", c.type, k, v)
            for k, v in c.init.items():
                _real(f"{c.name}.init.{k}", v, finite=True)
            for what in ("ports", "links"):     # a string is a sequence too: of one-letter names
                if isinstance(getattr(c, what), str):
                    raise ParamTypeError(f"component {c.name!r}: {what} = {getattr(c, what)!r} is a string, not a "
                                         f"sequence of names: e.g. ({getattr(c, what)!r},)")
            try:
                ports = [index[p] for p in c.ports]
            except KeyError as e:
                raise ValueError(f"component {c.name!r}: port node {e.args[0]!r} is not a node of the case") from None
            try:
                links = [cindex[l] for l in c.links]
            except KeyError as e:
                raise ValueError(f"component {c.name!r}: linked component {e.args[0]!r} is not in the case") from None
            if c.type == "crane_vessel" and c.params.get("winch_drive", 0) and c.params.get("payload", 1) and not any(
                    self.components[j].type == "winch" for j in links):
                raise ValueError(f"component {c.name!r}: winch_drive = 1 drives the drum from a linked hydraulic winch, "
                                 f"but none of its links ({', '.join(c.links) or 'none'}) is a component of type "
                                 "'winch': link one (osom.cases.hydraulic_winch) or set winch_drive = 0")
            comps.append((c.type, c.name, ports, links, dict(c.params), dict(c.init)))
        fluid = self.fluid.as_dict()
        sea = None
        if self.sea is not None:
            c = self.sea.components
            depth = math.inf if self.sea.depth is None else float(self.sea.depth)
            sea = (c["omega"], c["amplitude"], c["phase"], c["direction"], depth)
        hydro = None
        if self.hydro is not None:
            from .vessel_hydro import to_core
            hydro = to_core(self.hydro)
        return nodes, comps, fluid, sea, hydro


def _warn_short_waves(case: Case) -> None:
    """osom.WaveWarning for each vessel whose bottom panels are too coarse for the sea.

    The wave loads sample the pressure at the panel centres, dx = length / panels_x apart
    along the hull and dy = beam / panels_y across.  A component of wavelength 2 pi / k below
    two panel lengths (k max(dx, dy) > pi, the grid's Nyquist limit in its coarser direction,
    whatever the heading) aliases: the grid sees it as a longer wave and its load is wrong.
    The message names what to change: the sea's band (sea.t_dwn) or the panel counts.
    Parameters that are not valid numbers are left to the model's own checks."""
    sea = case.sea
    if not isinstance(sea, _waves.Sea):         # None (calm), or a field set by hand: to_core names it
        return
    c = sea.components
    live = c["amplitude"] > 0
    if not live.any():
        return
    k = c["k"]
    types = component_types()
    for comp in case.components if isinstance(case.components, (list, tuple)) else ():
        if not (isinstance(comp, Component) and isinstance(comp.type, str) and isinstance(comp.params, Mapping)):
            continue                            # a field set by hand: to_core names it
        spec = {p["name"]: p["default"] for p in types.get(comp.type, {}).get("params", ())}
        if "panels_x" not in spec:
            continue
        spec.update(comp.params)
        try:
            length, beam, nx, ny, on = (float(spec[n]) for n in ("length", "beam", "panels_x", "panels_y",
                                                                  "wave_loads"))
        except (TypeError, ValueError):
            continue
        if not (length > 0 and beam > 0 and nx >= 1 and ny >= 1 and on != 0) or not math.isfinite(length * beam):
            continue
        if spec.get("hydro_model") == 1:
            _warn_beyond_database(case, comp, live)
            continue
        dx, dy = length / nx, beam / ny
        k_lim = math.pi / max(dx, dy)
        short = live & (k > k_lim)
        if not short.any():
            continue
        e = c["amplitude"] ** 2
        h = math.inf if sea.depth is None else float(sea.depth)
        w_lim = math.sqrt(_WAVE_G * k_lim * (math.tanh(k_lim * h) if math.isfinite(h) else 1.0))
        k_max = float(k[short].max())
        need = {f"{comp.name}.panels_{a}": math.ceil(size * k_max / math.pi)
                for a, size, n in (("x", length, nx), ("y", beam, ny)) if math.ceil(size * k_max / math.pi) > n}
        band = (f"drop the components above {w_lim:.3g} rad/s" if sea.band is None else
                f"set sea.t_dwn >= {2 * math.pi / w_lim:.3g} s (the band now reaches {sea.band[1]:.3g} rad/s)")
        panels = (", or use " + " and ".join(f"{name} >= {v}" for name, v in need.items())
                  if max(need.values()) <= 1000 else "")
        msg = (f"vessel {comp.name!r}: {int(short.sum())} of the sea's {len(k)} wave components "
               f"({100 * e[short].sum() / e.sum():.3g} % of its m0; wavelengths down to "
               f"{2 * math.pi / k_max:.3g} m) are shorter than two bottom panels ({dx:.3g} m = "
               f"{comp.name}.length / {comp.name}.panels_x along the hull, {dy:.3g} m = "
               f"{comp.name}.beam / {comp.name}.panels_y across): they alias on the panel grid and "
               f"their wave loads are wrong; {band}{panels}")
        warnings.warn(msg, WaveWarning, stacklevel=_user_stacklevel())


def _warn_beyond_database(case: Case, comp, live) -> None:
    """osom.WaveWarning for a bem vessel (hydro_model = 1) in a sea with components above the
    database's last frequency: the C model takes their excitation as zero (hydro_db.h)."""
    try:
        w_max = max(float(w) for w in _vessel_hydro_get(case.hydro, "omega"))
    except (TypeError, ValueError):
        return                                  # no usable database: to_core's check names it
    c = case.sea.components
    above = live & (c["omega"] > w_max)
    if above.any():
        e = c["amplitude"] ** 2
        warnings.warn(f"vessel {comp.name!r}: {int(above.sum())} of the sea's {len(e)} wave components "
                      f"({100 * e[above].sum() / e.sum():.3g} % of its m0) lie above hydro_db.omega's last "
                      f"frequency {w_max:.3g} rad/s: the bem model takes their excitation as zero; extend "
                      f"the database or narrow the sea's band", WaveWarning, stacklevel=_user_stacklevel())


def _vessel_hydro_get(db, key):
    return db.get(key) if isinstance(db, dict) else getattr(db, key, None)


def _user_stacklevel() -> int:
    """The stacklevel, for its caller's warnings.warn, of the first frame outside osom
    (and outside the dataclass-generated __init__ of a Case)."""
    pkg = os.path.dirname(os.path.abspath(__file__)) + os.sep
    f, level = sys._getframe(1), 1
    while f is not None and (f.f_code.co_filename.startswith(pkg)
                             or (f.f_code.co_filename == "<string>" and f.f_code.co_name == "__init__")):
        f, level = f.f_back, level + 1
    return level


_ABSENT = object()


def _settings(case: Case) -> dict:
    """What a direct setting may set, as the case has it: :meth:`Case.params` and the
    solver's, the sea's and the components' initial states (``sea.hs``, which a factory's
    ``hs`` sets, is not among the params)."""
    out = case.params()
    out.update({f"solver.{f.name}": getattr(case.solver, f.name) for f in fields(SolverSettings)})
    if case.sea is not None:
        out.update({f"sea.{f.name}": getattr(case.sea, f.name) for f in fields(case.sea)
                    if not f.name.startswith("_")})
    for c in case.components:
        out.update({f"{c.name}.init.{k}": v for k, v in c.init.items()})
    return out


def _differ(a, b) -> bool:
    try:
        return bool(a != b) if not isinstance(a, (list, tuple)) else list(a) != list(b)
    except Exception:
        return True


def _naming(e: ValueError, changes: Mapping[str, Any]) -> ValueError:
    """The C layer's error about the built case, with the settings that led to it when it
    does not name them itself (a consistency check names the component, e.g. "check_valve
    'check': p_open must be greater than p_close")."""
    msg = str(e)
    if any(re.search(rf"(?<![\w.]){re.escape(k)}(?![\w])", msg) for k in changes):
        return e
    said = ", ".join(f"{k} = {v!r}" for k, v in changes.items())
    return type(e)(f"{msg} (the case as set by with_params: {said})")


def _input_value(names, ranges, name: str, value) -> float:
    """An external input's value as a float: a real number, or a bool for an input whose
    range is [0, 1] (a hold); anything else (a text "1.5", True for a force) a
    ParamTypeError naming the input.  ``names``, ``ranges``: the Simulator's input_names
    and input_ranges (an unknown name is left to the C layer, which lists the inputs)."""
    if _is_bool(value) and name in names and ranges[names.index(name)] == (0.0, 1.0):
        return float(value)
    return _real(f"input {name}", value)


@lru_cache(maxsize=None)
def _param_spec(ctype: str, pname: str):
    """(length, is_switch) of a component parameter from the C name table, or None if unknown."""
    for p in component_types().get(ctype, {}).get("params", ()):
        if p["name"] == pname:
            switch = p["unit"] == "-" and p["lo"] == 0.0 and p["hi"] == 1.0 and not p["lo_open"]
            return p["len"], switch
    return None


def _param_value(name: str, ctype: str, pname: str, v):
    """Type check of a component parameter (the C table checks length and range): a real
    number, or for a list parameter (len > 1) a flat sequence of them; bool only for a
    0/1 switch.  Returns v unchanged, but an iterator (a generator) as the list it gave:
    the check has consumed it."""
    v = _scalar(v)
    spec = _param_spec(ctype, pname)
    if spec is None:
        return v                          # unknown name: the C layer names it with a suggestion
    length, switch = spec
    if switch and _is_bool(v):
        return v
    if length > 1 and not isinstance(v, (str, bytes)) and not isinstance(v, numbers.Real) and v is not None:
        try:
            items = list(v)
        except TypeError:
            items = None
        if items is not None:
            for i, x in enumerate(items):
                _real(f"{name}[{i}]", x)
            scalars = [_scalar(x) for x in items]
            return scalars if iter(v) is v or any(a is not b for a, b in zip(scalars, items)) else v
    _real(name, v)
    return v


def _replace_sea(sea, field_name: str, value):
    """The sea rebuilt with one field changed; its errors name ``sea.<field>``."""
    key = f"sea.{field_name}"
    try:
        return replace(sea, **{field_name: value})
    except (ValueError, TypeError) as e:
        msg = str(e)
        msg = "sea." + msg if msg.startswith(field_name) else f"{key} = {value!r}: {msg}"
        cls = ValueError if type(e) is ValueError else ParamTypeError
        raise cls(msg) from None


# -- the parameter listing (Case.describe) and the typed parsing of --set (Case.parse_param) --------

_ROW_COLUMNS = ("name", "value", "unit", "range", "doc", "type", "group")


@dataclass(frozen=True)
class _Declared:
    """One parameter of a case: its group, its declaration, its value now.  ``length`` > 1:
    a list of up to that many values, each in ``arg``'s range (the C table's array
    parameters); ``switch``: a 0/1 component parameter, which also takes a bool."""

    group: str
    arg: Arg
    value: Any
    length: int = 1
    switch: bool = False

    def row(self, args: Mapping[str, Any]) -> dict:
        a = self.arg
        if self.length > 1:
            typ, rng = f"list of up to {self.length} float", f"each in {a.range_text()}"
        else:
            typ = a.type_name + (" (or True/False)" if self.switch else "")
            rng = a.range_text(args if self.group == "argument" else None)
        value = list(self.value) if isinstance(self.value, (list, tuple)) else self.value
        return dict(zip(_ROW_COLUMNS, (a.name, value, a.unit, rng, a.doc, typ, self.group)))

    def parse(self, text: str) -> Any:
        a, s = self.arg, text.strip()
        if self.length > 1:
            inner = s[1:-1] if s.startswith("[") and s.endswith("]") else s
            items = [x for x in inner.split(",") if x.strip()]
            if len(items) > self.length:
                raise ValueError(f"{a.name} takes at most {self.length} numbers, got {len(items)}")
            return [_c_number(replace(a, name=f"{a.name}[{i}]"), x) for i, x in enumerate(items)]
        if self.switch and s.lower() in ("true", "false"):
            return s.lower() == "true"
        return _c_number(a, s) if self.group in ("component", "state") else a.parse(s)


def _c_number(a: Arg, text: str) -> float:
    """Arg.parse, and +inf where the C table's upper bound is inf (the C core takes it: no limit)."""
    if math.isinf(a.hi) and text.strip().lower() in ("inf", "+inf", "infinity"):
        return math.inf
    return a.parse(text)


def _declared(case: Case, states: bool = False) -> dict:
    """dotted name -> _Declared, every parameter of ``case`` in the listing's order."""
    out: dict[str, _Declared] = {}

    def add(group, arg, value, **kw):
        out.setdefault(arg.name, _Declared(group, arg, value, **kw))

    if case.factory and case.args:
        try:
            table = factory_arguments(case.factory)
        except KeyError:
            table = {}
        for name, value in case.args.items():
            if name in table:
                add("argument", table[name], value)
    for name, arg in CASE_SETTINGS.items():
        add("case", arg, getattr(case, name))
    for name, arg in SOLVER_SETTINGS.items():
        add("solver", arg, getattr(case.solver, name))
    if case.sea is not None:
        for name, arg in SEA_SETTINGS.items():
            add("sea", arg, getattr(case.sea, name))
    types = component_types()
    for c in case.components:
        for p in types[c.type]["params"]:
            key = f"{c.name}.{p['name']}"
            arg = Arg(key, float, case.param_unit(key), p["lo"], p["hi"], lo_open=p["lo_open"], doc=p["doc"])
            length, switch = _param_spec(c.type, p["name"])
            value = c.params.get(p["name"], p["default"] if length == 1 else [])
            add("component", arg, value, length=length, switch=switch and length == 1)
        if states:
            for sname, _unit, _scale, sdoc in types[c.type]["states"]:
                key = f"{c.name}.init.{sname}"
                add("state", Arg(key, float, case.param_unit(key), doc=f"initial {sname}: {sdoc} (None: the model's)"),
                    c.init.get(sname))
    for n in case.nodes:
        for name, arg in NODE_SETTINGS.items():
            if name == "volume" and n.tank:
                continue
            add("node", replace(arg, name=f"{n.name}.{name}"), getattr(n, name))
    for name, arg in FLUID_SETTINGS.items():
        add("fluid", arg, getattr(case.fluid, name))
    return out
