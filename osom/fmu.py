"""A case as an FMI 2.0 or 3.0 co-simulation FMU (issue 19): ``export(case, path)``, ``osom fmu``.

The FMU's binary is one generic library built with osom (``csrc/fmu/``: ``fmi2.c`` and
``fmi3.c`` over ``instance.c``; installed in the wheel as ``osom/_fmu/linux64/osom_fmu.so``):
osom's C core with SUNDIALS linked in statically, which reads the case from the FMU's
``resources/case.osom`` when it is instantiated (``csrc/core/describe.c``) and builds it with the same model building the
Python layer uses.  So exporting needs no compiler and no Python at run time: the export
writes the description and ``modelDescription.xml`` and zips them with the library.  (The
alternative, generating C and compiling per case, would need a compiler wherever a case is
exported and gains nothing: building the model takes milliseconds of a run.)  With KLU
(the sparse Newton matrix of large models) SuiteSparse's shared libraries ride along in
the binaries folder (Debian's static archives of it are not position-independent); the
library finds them through its RPATH ``$ORIGIN``.

The model's ``description`` ends with the factory call that made the case
(:func:`built_with`: ``osom.cases.crane_operation(hs=0.0)``, the arguments that differ from
the defaults, then the settings made after it), and ``documentation/index.html`` (FMI's
entry point of an FMU's documentation, :func:`documentation`) lists the factory's arguments
with their values and units and the inputs with their units, start values and docs.

What the FMU exposes (``modelDescription.xml``, made from the C name table):

* parameters (``causality="parameter"``): every number of the case's description, with the name
  ``Case.with_params`` takes (``cylinder.load``, ``controller.schedule_x[1]`` for entry 1 of
  an array, ``supply.volume``, ``fluid.beta``), its unit, start, min and max and doc.
  Setting one is ``case.with_params({name: value})``.  Factory arguments (``load`` of
  ``single_cylinder``, ``hs``) rebuild the case through Python and are frozen at export:
  set them there (``export(case.with_params(hs=3.0), ...)``, ``osom fmu CASE --set hs=3``).
  A parameter that changes the number of states (a wire's segments) is refused at
  initialisation with a message saying so.  ``variability="tunable"``: those the name
  table marks tunable (``component_types()[type]["params"][i]["tunable"]``: read by the C
  model at each evaluation only: the DP's gains, limits and set-points, a controller's
  gains, filters and limits, the crane's speed limits and the winch's speed limit,
  acceleration limit and time constant); set between steps, the parameter changes at
  that communication point and the solver restarts there, as at an input jump (the
  type's checks run again: a refused value leaves it unchanged).  The others are
  ``"fixed"`` (read or derived when the model is built: schedules, initial values,
  geometry, the fluid, the nodes): set after initialisation they are refused with an
  error status and a message naming them.
* FMI 3.0 adds ``time``, the independent variable;
* ``vtf`` (a String parameter: a file name, empty for none) and ``vtf_fps`` (default 50):
  the 3D scene streamed to a GLview VTF file while the FMU runs, as
  ``Simulator.run(vtf=..., fps=...)`` writes it (closed, every frame committed, at
  terminate);
* inputs: the model's external inputs (``valve.u``, ``vessel.fx``, the DP set-point
  ``dp.n_ref``, ...), held over a step, with their units, the allowed range as min/max
  where the name table gives one (``Simulator.input_ranges``: an e-stop's hold in [0, 1])
  and the model's starting value as start;
* outputs: every state and every recorded signal (a run's Results columns), or ``outputs``;
  an output whose name is also a parameter's or an input's (a state or a signal: a node's
  ``volume``, a valve's ``u``, the crane vessel's state ``wire_length`` beside its parameter
  of the initial paid-out length) is ``NAME.signal``: the Results column NAME.

A step (``fmi2DoStep``, ``fmi3DoStep``) advances the integrator to the master's
communication point t + h exactly as ``Simulator.run`` advances to an output row (its dense
output; the input breakpoints stop it as they do there), so the FMU's outputs at a grid
equal a run's rows at that grid, and an input the master changes at a point restarts the
solver there, as ``Simulator.set_input`` does.  Errors (a bad parameter, a solver failure)
are the messages the Python layer raises, through the FMU's logger, with an error status
(``fmi2Error``, ``fmi3Error``).  The FMU state is (t, states, inputs, parameters); restoring one
restarts the integrator there, as ``Simulator.set_state`` does; it holds the parameters
too, so a tunable one set since comes back.  A state pointer that is not live (freed, or
never made by this FMU) is an error status, not a crash; an instance's states are freed
with it (``tests/test_fmu_host.py``).
"""
from __future__ import annotations

import hashlib
import math
import os
import re
import uuid
import zipfile
from collections.abc import Iterable
from pathlib import Path
from xml.sax.saxutils import quoteattr

from . import __version__
from ._files import atomic_write
from .model import FLUID_SETTINGS, NODE_SETTINGS, Case, component_types

__all__ = ["export", "describe", "model_description", "token", "library_dir", "model_identifier", "built_with",
           "documentation"]

def library_dir() -> Path:
    """The folder of the FMU's generic library and what it needs (``osom/_fmu/linux64``)."""
    return Path(__file__).resolve().parent / "_fmu" / "linux64"


def model_identifier(case: Case) -> str:
    """The FMU's modelIdentifier (and its library's name): the case's name as a C identifier."""
    ident = re.sub(r"\W", "_", case.name, flags=re.ASCII) or "osom_case"
    return "_" + ident if ident[0].isdigit() else ident


def _num(v: float) -> str:
    return repr(float(v))


def _values(case: Case):
    """The numbers of the description in its order, each (name, value, unit, lo, hi, doc,
    tunable), and the description's text (csrc/core/describe.c's format).  Tunable: a scalar
    component parameter the name table marks so (the C model reads it at each evaluation
    only); the fluid, the nodes, the initial states and arrays are fixed."""
    core_nodes, core_comps, fluid, sea, hydro = case.to_core()
    types = component_types()
    values, lines = [], ["osom-case 1"]

    def name_ok(n):
        if not n or re.search(r"\s", n):
            raise ValueError(f"name {n!r}: an FMU's case needs names without blanks")
        return n

    s = case.solver.checked()
    lines.append(f"solver {s['method']} {_num(s['rtol'])} {_num(s['atol_scale'])} {_num(s['h'])} "
                 f"{int(s['max_steps'])} {s['jacobian']} {_num(s['h_slow'])} {_num(s['h_min'])}")
    for key, v in fluid.items():
        a = FLUID_SETTINGS[key]
        lines.append(f"fluid {key} {_num(v)}")
        values.append((f"fluid.{key}", v, a.unit, a.lo, a.hi, a.doc, False))
    for (nname, tank, volume, p0) in core_nodes:
        lines.append(f"node {name_ok(nname)} {int(tank)} {_num(volume)} {_num(p0)}")
        vol = NODE_SETTINGS["volume"]
        values.append(None if tank else (f"{nname}.volume", volume, vol.unit, vol.lo, vol.hi, vol.doc, False))
        p = NODE_SETTINGS["p0"]
        values.append((f"{nname}.p0", p0, p.unit, p.lo, p.hi, p.doc, False))
    for (ctype, cname, ports, links, params, init) in core_comps:
        lines.append(f"comp {name_ok(ctype)} {name_ok(cname)} {len(ports)} {' '.join(map(str, ports))} "
                     f"{len(links)} {' '.join(map(str, links))}".replace("  ", " "))
        for spec in types[ctype]["params"]:
            key = spec["name"]
            given = key in params
            if not given and spec["len"] > 1:
                continue                    # an array not given stays empty (its default)
            v = params[key] if given else spec["default"]
            vals = [float(x) for x in (v if isinstance(v, (list, tuple)) or hasattr(v, "__len__") else [v])]
            if not vals or (not given and not all(math.isfinite(x) for x in vals)):
                continue
            lines.append(f"param {key} {len(vals)} {' '.join(_num(x) for x in vals)}")
            unit = case.param_unit(f"{cname}.{key}")
            for k, x in enumerate(vals):
                name = f"{cname}.{key}" if spec["len"] == 1 else f"{cname}.{key}[{k + 1}]"
                values.append((name, x, unit, spec["lo"], spec["hi"], spec["doc"],
                               spec["tunable"] and spec["len"] == 1))
        for key, v in init.items():
            lines.append(f"init {key} {_num(v)}")
            values.append((f"{cname}.init.{key}", float(v), case.param_unit(f"{cname}.init.{key}"),
                           -math.inf, math.inf, f"initial value of {cname}.{key}", False))
    if sea is not None:
        omega, amp, phase, direction, depth = sea
        lines.append(f"sea {len(omega)} {_num(depth)}")
        for label, arr in (("omega", omega), ("amplitude", amp), ("phase", phase), ("direction", direction)):
            lines.append(label + " " + " ".join(_num(x) for x in arr))
    if hydro is not None:               # the BEM database (hydro='bem'), its arrays as the extension takes them
        import numpy as np
        arrays = [np.ascontiguousarray(a, dtype=float).ravel() if a is not None else None for a in hydro]
        nr = math.isqrt(arrays[7].size)
        lines.append(f"hydro {arrays[0].size} {arrays[1].size} {nr} {int(arrays[4] is not None)}")
        keys = ("omega", "heading", "exc_re", "exc_im", "drift", "added_mass_inf", "hydrostatic_stiffness",
                "rad_A", "rad_B", "rad_C")
        lines += [" ".join([k, *map(_num, a)]) for k, a in zip(keys, arrays) if a is not None]
    return values, lines


def _build(case: Case):
    """The case built once, for the description and the model description both: its
    Simulator (names, units, counts) and :func:`_values` (numbers, description lines)."""
    from .simulator import Simulator
    sim = Simulator(case)
    return (sim, *_values(case))


def describe(case: Case, *, _built=None) -> str:
    """The case as the text the FMU's library reads (``csrc/core/describe.c`` gives the
    format): solver, fluid, nodes, components with every parameter, the sea, and the counts
    of states, signals and inputs the model has.  (``_built``: :func:`_build`'s, reused.)"""
    sim, _, lines = _built or _build(case)
    lines = list(lines)
    if not re.search(r"\s", case.name) and 0 < len(case.name) < 64:
        lines.insert(1, f"case {case.name}")
    lines.insert(1, f"counts {len(sim.state_names)} {len(sim.signal_names)} {len(sim.input_names)}")
    text = "\n".join(lines + ["end", ""])
    return text.replace("\n", f"\ntoken {token(text)}\n", 1)


def _factory_args(case: Case) -> list:
    """[(name, value, unit, doc, default?)] of the factory call that built ``case`` (its
    declared arguments, :func:`osom.cases.arguments`); [] for a case built by hand."""
    from . import cases
    try:
        decl = cases.arguments(case.factory) if case.factory else {}
    except (KeyError, ValueError, TypeError):
        decl = {}
    out = []
    for k, v in (case.args or {}).items():
        d = decl.get(k)
        out.append((k, v, getattr(d, "unit", ""), getattr(d, "doc", ""),
                    d is not None and getattr(d, "default", object()) == v))
    return out


def _shown_arg(v) -> str:
    """An argument as the call would give it; an object (a hydrodynamic database) by its type."""
    if v is None or isinstance(v, (bool, int, float, str)):
        return repr(v)
    return f"<{type(v).__name__}>"


def built_with(case: Case) -> str:
    """How ``case`` was made, in one line: ``osom.cases.NAME(k=v, ...)`` with the arguments
    that differ from the factory's defaults, and the settings made after it
    (``Case.with_params`` on component parameters), or "" for a case built by hand."""
    if not case.factory:
        return ""
    changed = [f"{k}={_shown_arg(v)}" for k, v, _u, _d, default in _factory_args(case) if not default]
    out = f"osom.cases.{case.factory}({', '.join(changed)})" + ("" if changed else " (its defaults)")
    over = getattr(case, "overrides", None) or {}
    if over:
        out += " with " + ", ".join(f"{k}={_shown_arg(v)}" for k, v in over.items())
    return out


#: how each solver.method integrates a communication step
_METHODS = {"bdf": "CVODE's BDF (variable order and step)", "adams": "CVODE's Adams-Moulton (variable order and step)",
            "euler": "explicit Euler at the fixed step solver.h", "rk4": "classical Runge-Kutta at the fixed step solver.h",
            "mri": "ARKODE's MRIStep multirate (the vessel's pose and the DP at the fixed slow step solver.h_slow, the rest adaptive)"}


def documentation(case: Case, outputs=None, *, _built=None) -> str:
    """The FMU's ``documentation/index.html`` (FMI 2.0 and 3.0: the documentation's entry
    point): the case, how it was made, its factory's arguments, the inputs to drive, what
    the outputs (``outputs``: as :func:`export` declares them) and parameters are."""
    from html import escape
    built = _built or _build(case)
    sim = built[0]
    n_out = len(_variables(case, outputs, built)[1])
    method = case.solver.method
    _docs, input_docs = _column_docs(sim)
    e = lambda x: escape(str(x))            # noqa: E731
    rows = "".join(f"<tr><td>{e(k)}</td><td>{e(v)}</td><td>{e(u)}</td><td>{e(d)}</td></tr>"
                   for k, v, u, d, _ in _factory_args(case))
    ins = "".join(f"<tr><td>{e(n)}</td><td>{e(u)}</td><td>{e(sim.get_input(n))}</td><td>{e(input_docs.get(n, ''))}</td></tr>"
                  for n, u in zip(sim.input_names, sim.input_units))
    how = built_with(case)
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(case.name)}: an osom FMU</title></head><body>",
        f"<h1>{e(case.name)}</h1>", f"<p>{e(case.description or case.name)}</p>",
        f"<p>Made by osom {e(__version__)}" + (f" from <code>{e(how)}</code>" if how else "") + ".</p>",
        f"<p>Default experiment: 0 to {e(case.t_end)} s, outputs every {e(case.dt_out)} s. Co-simulation: each "
        f"step integrates the model over the communication step with osom's own solver, "
        f"{e(_METHODS.get(method, method))} (solver.method = {e(method)}), the inputs held over it.</p>",
        "<h2>Inputs</h2><p>External inputs, held over a step (name, unit, start value, what it is):</p>",
        f"<table border=1><tr><th>input</th><th>unit</th><th>start</th><th>doc</th></tr>{ins}</table>",
        (f"<h2>Outputs</h2><p>Every recorded state ({len(sim.state_names)}) and signal ({len(sim.signal_names)}): "
         if outputs is None else f"<h2>Outputs</h2><p>{n_out} of the {len(sim.state_names)} recorded states and "
         f"{len(sim.signal_names)} signals (chosen at export): ")
        + "the columns of osom's Results of the same name and unit (an output named as a parameter or an "
        "input carries <code>.signal</code> after its name); each variable's description says what it "
        "is.</p>",
        "<h2>Parameters</h2><p>Every number of the case (resources/case.osom), with its unit, range and "
        "doc; those the model reads at each evaluation only are tunable between steps, the others fixed "
        "after initialisation. <code>vtf</code> (a file name) streams the 3D scene as osom's VTF export.</p>",
        "<h2>The case's arguments</h2>" + (f"<table border=1><tr><th>argument</th><th>value</th><th>unit</th>"
                                           f"<th>doc</th></tr>{rows}</table>" if rows else "<p>(built by hand)</p>"),
        "</body></html>", ""])


def _attrs(name, vr, causality, variability, desc, unit, start=None, lo=None, hi=None, initial=None):
    """A variable's (name, attributes) for either version's element."""
    attrs = [f"name={quoteattr(name)}", f'valueReference="{vr}"', f'causality="{causality}"',
             f'variability="{variability}"']
    if initial:
        attrs.append(f'initial="{initial}"')
    if desc:
        attrs.append(f"description={quoteattr(desc)}")
    real = []
    if unit:
        real.append(f"unit={quoteattr(unit)}")
    if start is not None:
        real.append(f'start="{_num(start)}"')
    for key, b in (("min", lo), ("max", hi)):
        if b is not None and math.isfinite(b):
            real.append(f'{key}="{_num(b)}"')
    return " ".join(attrs), " ".join(real)


def _joined(head: str, doc: str | None) -> str:
    return f"{head}: {doc}" if doc else head


def _column_docs(sim) -> tuple:
    """({state or signal name: its one-line doc}, {input name: its doc}) from the C name
    tables (the descriptions of the FMU's outputs and inputs; apart, since a signal may be
    named as an input: a valve's u)."""
    from .model import component_types
    cols = sim.describe_columns()
    docs, inputs = dict(zip(cols["name"], cols["doc"])), {}
    types = component_types()
    kinds = {c.name: c.type for c in sim.case.components}
    for name in sim.input_names:
        head, _, local = name.partition(".")
        table = types.get(kinds.get(head), {}).get("inputs", ())
        inputs.update({name: d for n, _u, _s, d in table if n == local})
    return docs, inputs


def _variables(case: Case, outputs=None, built=None):
    """(variables, output value references, units): each variable the _attrs arguments;
    value references by instance.h's rule (the description's numbers, inputs, states,
    signals, the time).  ``built``: :func:`_build`'s, or None to build the case."""
    sim, values, _ = built or _build(case)
    states, signals, inputs = sim.state_names, sim.signal_names, sim.input_names
    units = dict(zip(states, sim.state_units))
    units.update(zip(signals, sim._core.signal_units))
    if isinstance(outputs, (str, bytes)) or not (outputs is None or isinstance(outputs, Iterable)):
        eg = outputs.decode(errors="replace") if isinstance(outputs, bytes) else outputs
        eg = eg if isinstance(eg, str) else next(iter(units))
        raise ValueError(f"outputs = {outputs!r}: allowed a list of state or signal names, e.g. [{eg!r}]")
    want = None if outputs is None else list(outputs)
    unknown = [] if want is None else [o for o in want if not (isinstance(o, str) and o in units)]
    if unknown:
        raise ValueError(f"outputs: {', '.join(dict.fromkeys(map(repr, unknown)))} are no state or signal of "
                         f"case {case.name!r}")
    want = None if want is None else set(want)
    var, seen, outs = [], set(), []

    def add(*args, **kw):
        if args[0] in seen:
            raise ValueError(f"the FMU's variable {args[0]!r} is named twice in case {case.name!r}")
        seen.add(args[0])
        var.append((args, kw))

    for vr, v in enumerate(values):
        if v is None or not math.isfinite(v[1]):
            continue
        name, x, unit, lo, hi, doc, tunable = v
        add(name, vr, "parameter", "tunable" if tunable else "fixed", doc, unit, x, lo, hi, initial="exact")
    base = len(values)
    docs, input_docs = _column_docs(sim)
    for i, (name, unit, rng) in enumerate(zip(inputs, sim.input_units, sim.input_ranges)):
        lo, hi = rng or (None, None)
        add(name, base + i, "input", "continuous", _joined("external input, held over a step", input_docs.get(name)),
            unit, sim.get_input(name), lo, hi)
    base += len(inputs)
    for i, name in enumerate(list(states) + list(signals)):
        if want is not None and name not in want:
            continue
        kind = "state" if i < len(states) else "signal"
        # a state or signal named as a parameter or an input (a node's volume, a valve's u, the
        # crane vessel's wire_length) gets ".signal" after it
        add(name + ".signal" if name in seen else name, base + i, "output", "continuous",
            _joined(f"recorded {kind} {name}", docs.get(name)), units[name])
        outs.append((len(var), base + i))
    used = sorted({v[2] for v in values if v is not None and v[2]} | {u for u in units.values() if u}
                  | {u for u in sim.input_units if u} | {"s"})
    return var, outs, used, base + len(states) + len(signals)


def token(text: str) -> str:
    """The GUID (FMI 2.0) or instantiation token (3.0) of a description: a UUID from the
    SHA-256 of its text, its own ``token`` line left out."""
    body = "".join(line for line in text.splitlines(keepends=True) if not line.startswith("token "))
    return "{%s}" % uuid.UUID(hashlib.sha256(body.encode()).hexdigest()[:32])


def model_description(case: Case, text: str, outputs=None, fmi_version: str = "2.0", *, _built=None) -> str:
    """``modelDescription.xml`` (FMI ``fmi_version`` "2.0" or "3.0", co-simulation) for the
    case whose description is ``text`` (see :func:`describe`).  (``_built``: :func:`_build`'s,
    reused.)"""
    var, outs, used, time_vr = _variables(case, outputs, _built)
    token_ = token(text)
    # the 3D scene streamed from inside the FMU (instance.h: the two after the time)
    vtf = _attrs("vtf", time_vr + 1, "parameter", "fixed", "GLview VTF file the 3D scene is streamed to while "
                 "the FMU runs, as Simulator.run(vtf=...) (empty: none)", "", initial="exact")[0]
    # FMI's min is inclusive and vtf_fps = 0 is refused: the declared range starts at 1e-3
    # (a frame every 1000 s); the FMU itself takes any rate in (0, 1e4]
    fps = (("vtf_fps", time_vr + 2, "parameter", "fixed", "frames per simulated second of the VTF file",
            "1/s", 50.0, 1e-3, 1e4), {"initial": "exact"})
    used = sorted(set(used) | {"1/s"})
    ident = model_identifier(case)
    how = built_with(case)
    desc = (case.description or case.name) + (f"; made from {how}" if how else "")
    head = (f'modelName={quoteattr(case.name)} description={quoteattr(desc)}'
            f' generationTool="osom {__version__}" variableNamingConvention="flat"')
    common = (f'modelIdentifier="{ident}" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0"')
    if fmi_version == "2.0":
        root = f'<fmiModelDescription fmiVersion="2.0" {head} guid="{token_}" numberOfEventIndicators="0">'
        cosim = (f'  <CoSimulation {common} canInterpolateInputs="false" canRunAsynchronuously="false"'
                 ' canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"'
                 ' canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>')
        elems = [f"    <ScalarVariable {a}>\n      <Real {r}/>\n    </ScalarVariable>"
                 for a, r in (_attrs(*args, **kw) for args, kw in var + [fps])]
        elems.append(f'    <ScalarVariable {vtf}>\n      <String start=""/>\n    </ScalarVariable>')
        structure = ["    <Outputs>", *[f'      <Unknown index="{k}"/>' for k, _ in outs], "    </Outputs>",
                     "    <InitialUnknowns>", *[f'      <Unknown index="{k}"/>' for k, _ in outs],
                     "    </InitialUnknowns>"] if outs else []      # the schema refuses them empty
    elif fmi_version == "3.0":
        root = f'<fmiModelDescription fmiVersion="3.0" {head} instantiationToken="{token_}">'
        cosim = (f'  <CoSimulation {common} canGetAndSetFMUState="true" canSerializeFMUState="true"'
                 ' providesDirectionalDerivatives="false" providesAdjointDerivatives="false" hasEventMode="false"'
                 ' providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>')
        time = _attrs("time", time_vr, "independent", "continuous", "simulation time", "s")
        elems = [f"    <Float64 {time[0]} {time[1]}/>"]
        elems += [f"    <Float64 {a} {r}/>".replace(" />", "/>")
                  for a, r in (_attrs(*args, **kw) for args, kw in var + [fps])]
        elems.append(f'    <String {vtf}>\n      <Start value=""/>\n    </String>')
        structure = [f'    <Output valueReference="{vr}"/>' for _, vr in outs]
        structure += [f'    <InitialUnknown valueReference="{vr}"/>' for _, vr in outs]
    else:
        raise ValueError(f"fmi_version = {fmi_version!r}: allowed '2.0' or '3.0'")
    return "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>', root, cosim,
        "  <UnitDefinitions>", *[f"    <Unit name={quoteattr(u)}/>" for u in used], "  </UnitDefinitions>",
        "  <LogCategories>",
        '    <Category name="logStatusError" description="errors: bad parameters, solver failures"/>',
        '    <Category name="logAll" description="information"/>',
        "  </LogCategories>",
        f'  <DefaultExperiment startTime="0.0" stopTime="{_num(case.t_end)}"'
        f' tolerance="{_num(case.solver.rtol)}" stepSize="{_num(case.dt_out)}"/>',
        "  <ModelVariables>", *elems, "  </ModelVariables>",
        "  <ModelStructure>", *structure, "  </ModelStructure>",
        "</fmiModelDescription>", ""])


#: the binaries folder of each FMI version's platform (linux, x86-64)
_PLATFORM = {"2.0": "linux64", "3.0": "x86_64-linux"}


def export(case: Case, path, *, outputs=None, fmi_version: str = "2.0") -> Path:
    """Write ``case`` as an FMI co-simulation FMU to ``path`` (a ``.fmu`` zip) and return it:
    ``fmi_version`` "2.0" (default) or "3.0".

    No compiler is needed: the FMU holds osom's prebuilt generic library (linux, x86-64),
    the case's description in ``resources/case.osom`` (with the sea and, for hydro='bem',
    the hydrodynamic database's arrays) and ``modelDescription.xml`` (the
    module docstring says what is exposed).  ``outputs``: the states and signals to declare
    as outputs (default all).  The file is written under a temporary name and renamed, so an
    interrupted export leaves the old file or none.  Raises ValueError for a case that does
    not build (the message names the parameter) or an unknown version, FileNotFoundError
    when this osom was built without the FMU library."""
    if not isinstance(case, Case):
        raise TypeError(f"export needs an osom.Case, got {type(case).__name__}")
    if not isinstance(fmi_version, str) or fmi_version not in _PLATFORM:
        raise ValueError(f"fmi_version = {fmi_version!r}: allowed '2.0' or '3.0'")
    text = os.fspath(path) if isinstance(path, (str, os.PathLike)) else path
    if not isinstance(text, str) or not text:
        raise TypeError(f"path must be a file name (str or os.PathLike), not {type(path).__name__} ({path!r})")
    if Path(text).is_dir() or text.endswith(("/", os.sep)):
        raise ValueError(f"path = {text!r} is a folder: export writes one .fmu file, give its name "
                         f"(e.g. {str(Path(text) / (case.name + '.fmu'))!r})")
    if Path(text).suffix.lower() != ".fmu":
        raise ValueError(f"path = {text!r} has no .fmu suffix: an FMU is a zip file named *.fmu (FMI 2.0 and "
                         f"3.0, 'FMU distribution'), which importers look for; e.g. {str(Path(text).with_suffix('.fmu'))!r}")
    lib = library_dir() / "osom_fmu.so"
    if not lib.is_file():
        raise FileNotFoundError(f"osom's FMU library {lib} is not installed (osom built without csrc/fmu)")
    built = _build(case)                  # once: the description and the model description share it
    text = describe(case, _built=built)
    xml = model_description(case, text, outputs, fmi_version, _built=built)
    doc = documentation(case, outputs, _built=built)
    ident = model_identifier(case)
    bins = f"binaries/{_PLATFORM[fmi_version]}"

    def write(tmp):
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", xml)
            z.writestr("resources/case.osom", text)
            z.writestr("documentation/index.html", doc)
            for f in sorted(library_dir().iterdir()):
                z.write(f, f"{bins}/{ident}.so" if f.name == lib.name else f"{bins}/{f.name}")
            for f in sorted((library_dir().parent / "licenses").glob("*.txt")):
                z.write(f, f"documentation/licenses/{f.name}")
    return atomic_write(path, write)
