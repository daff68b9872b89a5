"""Declared arguments: the type, unit, range and one-line doc of every case-factory argument.

The C name table (``osom.component_types()``) declares every component parameter; this
module does the same for the arguments of the factories in :mod:`osom.cases` and for the
case-level settings (``t_end``, ``dt_out``, ``solver.*``).  Each factory carries one table,
a sequence of :class:`Arg`, attached by :func:`declare`; ``osom.cases.arguments(name)``
returns it.  Calling a factory (directly, through ``osom.cases.get`` or through
``Case.with_params``) checks and converts every argument against that table before the
case is built, so a bad value is refused naming the argument the user set, its value and
its allowed range, never an internal parameter derived from it.

Types are strict, as Python code expects: ``float`` takes ints, floats and NumPy scalars
(finite only, never bool); ``int`` takes integers and integral floats (not bool); ``bool``
takes only ``True``/``False`` (and NumPy bools); ``str`` takes a string from ``choices``;
``object`` takes any value and leaves its checks to the factory (a BEM database, ``hydro_db``;
on the command line a path);
``optional`` arguments also take ``None``.  A value of the wrong type raises
:class:`ParamTypeError` (a ``TypeError`` that is also a ``ValueError``, so code relying on osom's contract,
"bad parameters raise ValueError", still catches it); a value out
of range raises ``ValueError``.  :meth:`Arg.parse` turns a command-line string into the
declared type (``"true"``, ``"20e3"``, ``"none"``, ...) and then checks it.

A range may depend on other arguments (``target`` at most ``stroke``, ``load`` at most
what the relief valve holds on the piston): :class:`Limit` gives such a bound as a
function of the other (already converted) arguments, with the reason, which names them.
"""
from __future__ import annotations

import difflib
import functools
import inspect
import math
import numbers
import re
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, Callable, Mapping

__all__ = ["Arg", "Limit", "ParamTypeError", "declare", "check_args", "factory_arguments", "factory", "TYPES"]

TYPES = (float, int, bool, str, object)   # object: data the factory checks itself (a database)
_NO_DEFAULT = inspect.Parameter.empty
_TABLES: dict = {}        # factory name -> its declared table, filled by declare()


class ParamTypeError(TypeError, ValueError):
    """A parameter of the wrong type (a string for a number, 1 for a bool, ...).

    Both a ``TypeError`` (what Python raises for a wrong type) and a ``ValueError`` (what
    osom's contract promises for every bad parameter)."""


@dataclass(frozen=True)
class Limit:
    """A bound that depends on other arguments: ``fn(args) -> float`` over the converted
    arguments (a dict), ``why`` the reason, formatted with ``args`` (``{stroke}`` is the
    value of stroke), which should name the arguments it depends on.  ``open``: the bound
    itself is excluded.  ``fn`` may return None when the bound does not apply."""

    fn: Callable[[Mapping[str, Any]], float | None]
    why: str
    open: bool = False

    def value(self, args: Mapping[str, Any]) -> float | None:
        """The bound for the converted arguments ``args`` (None: it does not apply)."""
        return self.fn(args)


def _is_bool(v) -> bool:
    """True for a Python or NumPy bool (NumPy's is not a subclass of bool)."""
    return isinstance(v, bool) or (type(v).__module__ == "numpy" and type(v).__name__ in ("bool", "bool_"))


def _scalar(v):
    """A NumPy 0-d array (``np.array(2.5)``, what NumPy reductions and indexing give) as the
    Python scalar it holds; anything else unchanged (an array of ndim >= 1 stays one, refused
    by the checks naming its shape)."""
    if type(v).__module__ == "numpy" and type(v).__name__ == "ndarray" and v.ndim == 0:
        return v.item()
    return v


def _check_bool(name: str, v) -> bool:
    """``v`` as a bool, refusing anything else (a string 'false' would be true), naming ``name``."""
    v = _scalar(v)
    if not _is_bool(v):
        raise ParamTypeError(f"{name} = {v!r} ({type(v).__name__}) has the wrong type: allowed True or False")
    return bool(v)


def _cut(v) -> str:
    """``v``'s repr for a message, cut at 60 characters."""
    text = re.sub(r"\s*\n\s*", " ", repr(v)) if type(v).__module__ == "numpy" else repr(v)   # an array on one line
    return text if len(text) <= 60 else text[:57] + "..."


def _shown(v) -> str:
    """``v`` for a message: its repr (cut at 60 characters) and its type (an array's shape)."""
    shape = getattr(v, "shape", None) if type(v).__module__ == "numpy" else None
    return f"{_cut(v)} ({type(v).__name__}{f' of shape {shape}' if shape else ''})"


def _real(name: str, v, finite: bool = False) -> float:
    """v as a float if it is a real number (int, float, NumPy scalar; not bool, str, None or
    an array; a 0-d array is its scalar), else ParamTypeError naming ``name``; with ``finite``,
    nan/inf are refused."""
    v = _scalar(v)
    if _is_bool(v) or not isinstance(v, numbers.Real):
        raise ParamTypeError(f"{name} = {_shown(v)} has the wrong type: allowed a number")
    try:
        x = float(v)
    except OverflowError:                       # an int beyond the floats (10**400)
        raise ValueError(f"{name} = {_huge(v)} is out of range: beyond the largest float (1.8e308)") from None
    if finite and not math.isfinite(x):
        raise ValueError(f"{name} = {x!r} is not a finite number")
    return x


def _huge(v: int) -> str:
    """An int too large for a float, shown by its order of magnitude."""
    digits = str(abs(int(v)))
    return f"{'-' if v < 0 else ''}{digits[0]}e+{len(digits) - 1}"


def _fmt(x) -> str:
    if isinstance(x, float):
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return f"{x:.6g}"
    if isinstance(x, int) and abs(x) >= 10**20:
        return f"{float(x):.6g}" if len(str(abs(x))) < 300 else _huge(x)
    return repr(x)


@dataclass(frozen=True)
class Arg:
    """One declared argument.

    name      the argument's name (as the factory and ``with_params`` take it)
    type      float, int, bool or str
    unit      SI unit ('-' for none); degrees only where the factory takes degrees
    lo, hi    the static range, always shown; lo_open / hi_open exclude the end
    doc       one line: what it is
    why       where the range comes from (thesis table, standard, model validity)
    choices   the allowed strings of a str argument
    optional  None is allowed (doc says what None means)
    lo_limit, hi_limit   :class:`Limit` (or a tuple of them): bounds that depend on other arguments
    default   filled in from the factory's signature by :func:`declare`
    """

    name: str
    type: type
    unit: str = "-"
    lo: float = -math.inf
    hi: float = math.inf
    doc: str = ""
    lo_open: bool = False
    hi_open: bool = False
    why: str = ""
    choices: tuple | None = None
    optional: bool = False
    lo_limit: Limit | tuple | None = None
    hi_limit: Limit | tuple | None = None
    default: Any = field(default=_NO_DEFAULT, compare=False)

    def __post_init__(self):
        if self.type not in TYPES:
            raise TypeError(f"Arg {self.name!r}: type must be one of float, int, bool, str")
        if self.type is str and not self.choices:
            raise TypeError(f"Arg {self.name!r}: a str argument needs its choices")

    # -- describing ---------------------------------------------------------------------
    @property
    def type_name(self) -> str:
        """The type as a listing shows it: 'float', 'int', 'bool', 'str', '... or None'."""
        return self.type.__name__ + (" or None" if self.optional else "")

    def range_text(self, args: Mapping[str, Any] | None = None) -> str:
        """'[0, 30]', '(0, 1e+06]', "'bdf', 'adams'", 'True or False'; with ``args`` the
        dependent bounds resolved for those arguments (else the static range)."""
        if self.type is bool:
            return "True or False"
        if self.type is str:
            return ", ".join(repr(c) for c in self.choices)
        if self.type is object:
            return self.why or "any (checked by the factory)"
        (lo, lo_open, _), (hi, hi_open, _) = self._bounds(args)
        if self.type is int:
            lo, hi = (int(b) if math.isfinite(b) else b for b in (lo, hi))
        else:
            lo, hi = float(lo), float(hi)
        return f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"

    def bounds(self, args: Mapping[str, Any] | None = None) -> tuple:
        """(lo, hi): the static range, narrowed by the dependent limits for ``args`` (the
        factory's arguments, e.g. the defaults updated by the user's settings)."""
        (lo, _, _), (hi, _, _) = self._bounds(args)
        return lo, hi

    def as_dict(self, args: Mapping[str, Any] | None = None) -> dict:
        """The row a parameter listing prints: name, type, unit, default, range, doc, why;
        with ``args`` (a case's arguments) the range as resolved for them."""
        dep = "; ".join(_fill(l.why, args) for l in _limits(self.lo_limit) + _limits(self.hi_limit))
        return {"name": self.name, "type": self.type_name, "unit": self.unit,
                "default": None if self.default is _NO_DEFAULT else self.default,
                "range": self.range_text(args), "doc": self.doc,
                "why": "; ".join(w for w in (self.why, dep) if w)}

    # -- checking -----------------------------------------------------------------------
    def convert(self, value: Any) -> Any:
        """The value in the declared type (a float for an int argument stays a float until
        check() finds it whole); ParamTypeError if it has the wrong type.  No range check."""
        value = _scalar(value)
        if value is None and self.optional:
            return None
        t = self.type
        if t is object:
            return value
        if t is bool:
            if _is_bool(value):
                return bool(value)
            raise self._type_error(value, "True or False")
        if t is str:
            if not isinstance(value, str):
                raise self._type_error(value, "one of " + self.range_text())
            if value not in self.choices:
                close = difflib.get_close_matches(value, self.choices, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise ValueError(f"{self.name} = {value!r} is unknown: allowed {self.range_text()}{hint}")
            return value
        if _is_bool(value) or not isinstance(value, numbers.Real):
            raise self._type_error(value, "an integer" if t is int else "a number")
        if t is int and isinstance(value, numbers.Integral):
            return int(value)
        try:
            return float(value)
        except OverflowError:                   # an int beyond the floats (10**400): out of any range
            return math.inf if value > 0 else -math.inf

    def check(self, value: Any, args: Mapping[str, Any] | None = None) -> Any:
        """Convert ``value`` and check its range (the dependent bounds too when ``args``,
        the other arguments already converted, are given).  Returns the converted value."""
        v = self.convert(value)
        if v is None or self.type in (bool, str, object):
            return v
        (lo, lo_open, lo_why), (hi, hi_open, hi_why) = self._bounds(args)

        def reason(dep: str) -> str:
            why = dep.format(**args) if dep else self.why
            return f"; {why}" if why else ""

        allowed = f"{self.range_text(args)}{self._unit()}"
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"{self.name} = {_fmt(v)} is not a finite number: allowed {allowed}"
                             f"{reason(hi_why or lo_why)}")
        if self.type is int and isinstance(v, float):
            if not v.is_integer():
                raise ValueError(f"{self.name} = {_fmt(v)} is not a whole number: allowed integers in {allowed}"
                                 f"{reason(hi_why or lo_why)}")
            v = int(v)
        below = v <= lo if lo_open else v < lo
        above = v >= hi if hi_open else v > hi
        if below or above:
            if lo > hi or (lo == hi and (lo_open or hi_open)):
                raise ValueError(f"{self.name} = {_fmt(v)}{self._unit()} cannot be met: no value fits; "
                                 + " and ".join(w.format(**args) for w in (lo_why, hi_why) if w))
            raise ValueError(f"{self.name} = {_fmt(v)}{self._unit()} is out of range: allowed {allowed}"
                             f"{reason(lo_why if below else hi_why)}")
        return v

    def parse(self, text: str, args: Mapping[str, Any] | None = None) -> Any:
        """A command-line string in the declared type, checked: 'true'/'false' (also yes/no,
        on/off, 1/0) for bool, '20e3' for float, '3' or '3e3' for int, 'none' for optional."""
        s = text.strip()
        if self.optional and s.lower() in ("none", "null", ""):
            return None
        if self.type is bool:
            low = s.lower()
            if low in ("true", "yes", "on", "1"):
                return True
            if low in ("false", "no", "off", "0"):
                return False
            raise ParamTypeError(f"{self.name} = {text!r} is not a boolean: allowed true or false")
        if self.type in (str, object):
            return self.check(s, args)        # object: a path, read by the factory
        try:
            x = int(s) if self.type is int and s.lstrip("+-").isdigit() else float(s)
        except ValueError:
            raise ParamTypeError(f"{self.name} = {text!r} is not a number "
                                 f"(allowed {self.range_text()}{self._unit()})") from None
        return self.check(x, args)

    # -- helpers ------------------------------------------------------------------------
    def _bounds(self, args):
        """((lo, lo_open, why), (hi, hi_open, why)): the static range narrowed by the
        dependent limits that bind for ``args`` (why is '' for a static bound)."""
        lo, lo_open, lo_why = self.lo, self.lo_open, ""
        hi, hi_open, hi_why = self.hi, self.hi_open, ""
        if args is not None:
            for lim in _limits(self.lo_limit):
                b = lim.value(args)
                if b is not None and (b > lo or (b == lo and lim.open)):
                    lo, lo_open, lo_why = b, lim.open, lim.why
            for lim in _limits(self.hi_limit):
                b = lim.value(args)
                if b is not None and (b < hi or (b == hi and lim.open)):
                    hi, hi_open, hi_why = b, lim.open, lim.why
        return (lo, lo_open, lo_why), (hi, hi_open, hi_why)

    def _unit(self) -> str:
        return "" if self.unit in ("-", "") else f" {self.unit}"

    def _type_error(self, value, wanted: str) -> ParamTypeError:
        if self.type in (int, float):
            wanted += f" in {self.range_text()}{self._unit()}"
        return ParamTypeError(f"{self.name} = {_shown(value)} has the wrong type: allowed {wanted}")


def _fill(why: str, args: Mapping[str, Any] | None) -> str:
    """A Limit's reason with the arguments' values, or without them '<name>' placeholders."""
    return why.format(**args) if args is not None else re.sub(r"\{(\w+)[^}]*\}", r"<\1>", why)


def _limits(lim) -> tuple:
    return () if lim is None else (lim,) if isinstance(lim, Limit) else tuple(lim)


def _document(doc: str | None, name: str, table: Mapping[str, Arg]) -> str:
    """A factory's docstring with its declared arguments appended, one entry each (type,
    unit, default, static range, doc, and the arguments a dependent limit reads), so that
    ``help()`` shows what the table checks."""
    lines = [f"Arguments (declared: ``osom.cases.arguments({name!r})`` gives the table with the",
             "sources of the ranges; a value out of range raises ValueError, one of the wrong type",
             "osom.params.ParamTypeError, both naming the argument and its allowed range):", ""]
    for a in table.values():
        unit = "" if a.unit in ("-", "") else f", {a.unit}"
        default = "" if a.default is _NO_DEFAULT else f", default {a.default!r}"
        deps = sorted({m for l in _limits(a.lo_limit) + _limits(a.hi_limit) for m in re.findall(r"\{(\w+)", l.why)}
                      - {a.name})
        dep = f"; the range also depends on {', '.join(deps)}" if deps else ""
        lines += [f"{a.name} : {a.type_name}{unit}{default}, {a.range_text()}{dep}", f"    {a.doc}"]
    body = inspect.cleandoc(doc or "")
    return (body + "\n\n" if body else "") + "\n".join(lines)


def check_args(table: Mapping[str, Arg], values: Mapping[str, Any]) -> dict:
    """Every argument of ``values`` converted and checked against ``table`` (name -> Arg):
    first each on its own (type; the range of those without dependent limits), then, with
    the others known, the range of those with limits (static and dependent, whichever
    binds, so the message gives the tightest range and its reason)."""
    out = {}
    for name, value in values.items():
        arg = table[name]
        out[name] = arg.convert(value) if (arg.lo_limit or arg.hi_limit) else arg.check(value)
    for name, arg in table.items():
        if name in out and (arg.lo_limit or arg.hi_limit):
            out[name] = arg.check(out[name], out)
    return out


def factory_arguments(factory: str) -> Mapping[str, Arg]:
    """The declared table (name -> Arg, read-only) of the factory named ``factory``, as
    recorded on a case (``case.factory``); KeyError if no declared factory has that name.
    The tables register themselves when their module (:mod:`osom.cases`) is imported, so
    code below the factories (``Case.describe``) reads them without importing it."""
    return _TABLES[factory]


def _naming_args(e: ValueError, factory: str, given: dict) -> ValueError:
    """The built case's error (from the C model's checks: e.g. a payload that heels the hull
    until its bottom leaves the water) with the arguments the caller set, when it does not
    name them itself: the user learns which of their settings led to it."""
    msg = str(e)
    if not given or any(re.search(rf"(?<![\w.]){re.escape(k)}(?![\w])", msg) for k in given):
        return e
    said = ", ".join(f"{k} = {v!r}" for k, v in given.items())
    return type(e)(f"{msg} (the case as made by {factory}({said}): change one of these)")
#: every declared case factory by its name (:func:`declare` registers it), for
#: :func:`factory`: a case records its factory's name, and ``Case.with_params`` rebuilds it
#: through this table, so that osom.model need not import osom.cases (which imports it).
_FACTORIES: dict[str, Callable] = {}


def factory(name: str) -> Callable:
    """The declared case factory called ``name`` (what a case's ``factory`` names): every
    factory decorated with :func:`declare`, those of :mod:`osom.cases` and a user's own."""
    try:
        return _FACTORIES[name]
    except KeyError:
        raise ValueError(f"no declared case factory is called {name!r} (declared: "
                         f"{', '.join(sorted(_FACTORIES))})") from None


def _register(name: str, make: Callable) -> None:
    old = _FACTORIES.get(name)
    where = lambda f: f"{f.__module__}.{f.__qualname__}"
    if old is not None and where(old) != where(make):    # the same function declared again replaces it
        raise TypeError(f"a case factory called {name!r} is declared already ({where(old)}): a case records "
                        f"only its factory's name, so give {where(make)} another name")
    _FACTORIES[name] = make


def declare(*table: Arg):
    """Decorator of a case factory: ``table`` declares every argument of the function, in
    the order of its signature (defaults come from the signature).  The wrapped factory
    checks and converts its arguments before it builds the case, then records the
    factory's name and the converted arguments on the case (``case.factory``,
    ``case.args``).  The table is ``factory.arguments`` (name -> Arg, read-only).  The
    factory is registered by its name (:func:`factory`); a second factory of the same
    name from elsewhere raises TypeError."""
    def wrap(fn):
        sig = inspect.signature(fn)
        names = [a.name for a in table]
        if names != list(sig.parameters):
            raise TypeError(f"{fn.__name__}: declared arguments {names} differ from the signature "
                            f"{list(sig.parameters)}")
        spec = MappingProxyType({a.name: replace(a, default=sig.parameters[a.name].default) for a in table})

        @functools.wraps(fn)
        def make(*args, **kw):
            try:
                bound = sig.bind(*args, **kw)
            except TypeError as e:
                unknown = [k for k in kw if k not in spec]
                hint = ""
                if unknown:
                    close = difflib.get_close_matches(unknown[0], list(spec), n=2)
                    hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
                raise TypeError(f"{fn.__name__}(): {e}{hint} (its arguments: {', '.join(spec)})") from None
            given = dict(bound.arguments)           # what the caller set, before the defaults
            bound.apply_defaults()
            values = check_args(spec, bound.arguments)
            case = fn(**values)
            case.factory, case.args = fn.__name__, dict(values)
            try:
                case.validate()                     # the C model's own checks, before anyone runs it
            except ValueError as e:
                raise _naming_args(e, fn.__name__, {k: values[k] for k in given}) from None
            return case

        make.__doc__ = _document(fn.__doc__, fn.__name__, spec)
        make.arguments = spec
        _TABLES[fn.__name__] = spec
        _register(fn.__name__, make)
        return make
    return wrap
