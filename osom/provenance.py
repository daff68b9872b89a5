"""What a run was: the provenance osom records with its results.

Every :class:`osom.Results` from :meth:`osom.Simulator.run` carries ``res.provenance``,
a plain dict (JSON-safe) that ``osom run`` writes into ``CASE_summary.json``, the CSV
header and the netCDF attributes:

``osom_version``, ``date`` (UTC, ISO 8601), ``command`` (the command line when the run
came from ``osom run``, else None), ``case`` and ``description``, ``factory`` (the
:mod:`osom.cases` factory that built the case, or None), ``arguments`` (the factory's
arguments), ``overrides`` (the dotted parameters set after the factory, as
``Case.with_params`` recorded them), ``parameters`` (every parameter the case accepts,
``Case.param_names()``, dotted name -> value; an ``init.*`` that was not set is None: the
model computes that initial state itself and the first row of the records holds it),
``solver`` (the solver settings), ``seed`` (the sea's, None in calm water), ``run``
(``t_start``, ``t_end`` and ``dt_out`` of the call) and ``platform`` (Python, NumPy,
SUNDIALS, OS, CPU).

:func:`to_case` (``osom.Case.from_provenance``) rebuilds the case from it: the factory
with its arguments, then the overrides, with the run's ``t_end`` and ``dt_out``; a fresh
``Simulator(case).run()`` then gives the same records bit for bit (on the same platform and
osom version: the solver's arithmetic is IEEE 754 but not every libm rounds alike).
"""
from __future__ import annotations

import json
import math
import os
import platform as _platform
from dataclasses import fields
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ._files import read_netcdf
from .params import _shown

__all__ = ["of_run", "parameters", "platform_info", "to_case", "load", "plain"]


def plain(v: Any) -> Any:
    """v as JSON-safe Python data: NumPy scalars and arrays to numbers and lists, tuples
    to lists, mappings to dicts with str keys; other objects as their repr."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, (int, float)):
        return v
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, Mapping):
        return {str(k): plain(x) for k, x in v.items()}
    return repr(v)


def _plain_arg(name: str, v: Any) -> Any:
    """plain(v), but a BEM database given as an object (hydro_db) as its summary: its arrays
    do not belong in a run's provenance (a netCDF path is kept as it is, and rebuilds)."""
    if name == "hydro_db" and v is not None and not isinstance(v, (str, os.PathLike)):
        from .vessel_hydro import summary
        return plain(summary(v))
    return plain(v)


@lru_cache(maxsize=1)
def platform_info() -> dict:
    """Python, NumPy and SUNDIALS versions, the OS and the CPU of this machine."""
    from . import _core
    cpu = ""
    try:
        with open("/proc/cpuinfo") as f:        # Linux: the CPU's name without a subprocess
            for line in f:
                if line.startswith("model name"):
                    cpu = line.partition(":")[2].strip()
                    break
    except OSError:
        pass
    sundials = getattr(_core, "sundials_version", None)
    return {"python": f"{_platform.python_implementation()} {_platform.python_version()}",
            "numpy": np.__version__, "sundials": plain(sundials), "os": _platform.platform(),
            "machine": _platform.machine(), "cpu": cpu or _platform.processor() or _platform.machine(),
            "cpu_count": os.cpu_count()}


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("osom")
    except Exception:                            # noqa: BLE001  (not installed as a distribution)
        from . import __version__
        return __version__


def parameters(case) -> dict:
    """Every parameter the case accepts (``case.param_names()``) with its value, typed as
    ``Case.with_params`` takes it: a factory argument as given, ``fluid.*``, ``solver.*``
    and ``sea.*`` as their fields, a component parameter as set or the name table's default
    (``[]`` for a list nobody set), an ``init.*`` as set, else None (the model's own
    initial value)."""
    out: dict[str, Any] = {}
    params = case.params()
    for name in case.param_names():
        head, _, tail = name.partition(".")
        if name in case.args:
            v = case.args[name]
        elif head == "fluid":
            v = getattr(case.fluid, tail)
        elif head == "solver":
            v = getattr(case.solver, tail)
        elif head == "sea" and case.sea is not None:
            v = getattr(case.sea, tail)
        elif tail.startswith("init."):
            v = case.component(head).init.get(tail[5:])
        else:
            v = params[name]
        out[name] = _plain_arg(name, v)
    return out


def of_run(case, t_start: float, t_end: float, dt_out: float, command: str | None = None) -> dict:
    """The provenance of a run of ``case`` from ``t_start`` to ``t_end`` every ``dt_out``."""
    solver = {f.name: plain(getattr(case.solver, f.name)) for f in fields(case.solver)}
    seed = plain(case.sea.seed) if case.sea is not None else None
    return {"osom_version": _version(),
            "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "command": command, "case": case.name, "description": case.description,
            "factory": case.factory, "arguments": {k: _plain_arg(k, v) for k, v in case.args.items()}, "overrides": plain(case.overrides),
            "solver": solver, "seed": seed,
            "run": {"t_start": float(t_start), "t_end": float(t_end), "dt_out": float(dt_out)},
            "platform": platform_info(), "parameters": parameters(case)}


def load(source) -> dict:
    """The provenance in ``source``: a dict (a provenance, or an ``osom run`` summary that
    holds one), an :class:`osom.Results`, or the path of a file osom wrote (the summary
    ``.json``, a ``.nc`` from ``Results.to_netcdf``, a ``.csv`` from ``Results.to_csv``)."""
    where = "the provenance"
    if hasattr(source, "provenance") and hasattr(source, "names"):
        prov = source.provenance
    elif isinstance(source, Mapping):
        prov = source
    else:
        path = Path(source)
        where = str(path)
        suffix = path.suffix.lower()
        if suffix == ".json":
            try:
                prov = json.loads(path.read_text())
            except ValueError as e:
                raise ValueError(f"{path}: not an osom summary (JSON): {e}") from None
        elif suffix == ".nc":
            text = read_netcdf(path, "source").attrs.get("provenance", "{}")
            try:
                prov = json.loads(text)
            except (TypeError, ValueError) as e:    # not JSON text (an attribute edited or cut)
                raise ValueError(f"{path}: its attribute 'provenance' is not the JSON osom wrote: {e}") from None
        elif suffix == ".csv":
            from .results import Results
            prov = Results.from_csv(path).provenance
        else:
            raise ValueError(f"{path}: a provenance comes from a .json summary, a .nc or a .csv file osom "
                             f"wrote, not a {suffix or 'suffix-less'} file")
    if isinstance(prov, Mapping) and "provenance" in prov and "parameters" not in prov:   # an osom run summary
        prov = prov["provenance"]
    if not isinstance(prov, Mapping) or not prov or "parameters" not in prov:
        raise ValueError(f"{where}: no osom provenance found (it has no 'parameters')")
    for key, kinds, what in _SHAPES:
        if not isinstance(prov.get(key), kinds):
            raise ValueError(f"{where}: its {key!r} is {_shown(prov.get(key))}, not {what} as osom records it")
    return dict(prov)


#: the items :func:`to_case` reads, what each must be, and how a message says it
_SHAPES = (("parameters", Mapping, "a mapping of dotted name -> value"),
           ("factory", (str, type(None)), "a factory's name or None"),
           ("arguments", (Mapping, type(None)), "a mapping of argument -> value"),
           ("overrides", (Mapping, type(None)), "a mapping of dotted name -> value"),
           ("run", (Mapping, type(None)), "a mapping with t_start, t_end and dt_out"))


def to_case(source):
    """The case a provenance describes (see :func:`load` for ``source``), ready to run again.

    Built by its factory from the recorded arguments, with the recorded overrides, and the
    run's ``t_end`` and ``dt_out``; its parameters are then compared with the recorded ones,
    so a case that this osom builds differently (another version) is refused, naming the
    parameters that differ.  A case that no factory built cannot be rebuilt from its
    parameters alone (they do not record which components it has): ValueError."""
    from .params import factory as _factory      # the declared factories (not osom.cases: no import cycle)
    prov = load(source)
    factory = prov.get("factory")
    if not factory:
        raise ValueError(f"case {prov.get('case')!r} was not built by an osom.cases factory: its provenance "
                         "lists its parameters but not its components, so it cannot be rebuilt from it")
    try:
        make = _factory(factory)
    except ValueError as e:
        raise ValueError(f"the provenance names the factory {factory!r}, which this osom does not have: {e}") from None
    args = prov.get("arguments", {})
    try:
        case = make(**args)                      # not cases.get: an argument may be 'name'
    except TypeError as e:                       # an argument this osom's factory does not take
        import inspect
        known = set(inspect.signature(make).parameters)
        extra = sorted(set(args) - known)
        if not extra:
            raise
        raise ValueError(f"the provenance gives {factory}() the argument(s) {extra}, which this osom's "
                         f"{factory} does not take (it takes {sorted(known)})") from None

    if prov.get("overrides"):
        case = case.with_params(prov["overrides"])
    run = prov.get("run") or {}
    case = case.with_params({k: run[k] for k in ("t_end", "dt_out") if k in run})
    now, then = parameters(case), prov["parameters"]
    differ = [k for k in sorted(set(now) | set(then))
              if k not in ("t_end", "dt_out") and not _same(now.get(k, _MISSING), then.get(k, _MISSING))]
    if differ:
        shown = ", ".join(f"{k} (recorded {then.get(k, 'absent')!r}, now {now.get(k, 'absent')!r})"
                          for k in differ[:5])
        more = f" and {len(differ) - 5} more" if len(differ) > 5 else ""
        raise ValueError(f"osom {_version()} builds {factory}({prov.get('arguments')}) differently from the "
                         f"recorded run (osom {prov.get('osom_version')}): {shown}{more}")
    return case


_MISSING = object()


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b
