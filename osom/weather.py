"""Scatter-diagram operability and weather windows for a limiting-Hs table (issue 16).

Two questions follow from a limiting-Hs table (``osom.operability``: an ``xarray.Dataset`` with
dims ``tp`` (s) and ``heading`` (rad, the convention of :class:`osom.waves.Sea`) and the
variable ``hs_limit`` (m, NaN where a cell failed)):

* **How often is the operation possible?**  :func:`operability` weighs the workable cells of an
  Hs-Tz (or Hs-Tp) scatter table, per heading and over a heading distribution.
* **How long will we wait?**  :func:`weather_windows` finds, in a hindcast time series of Hs
  and Tp, the windows in which the operation's reference period T_R = T_POP + T_C fits under the
  forecast limit OP_WF = alpha x OP_LIM (DNV's alpha factor for the planned operation period
  T_POP and the design limit OP_LIM = Hs_limit), and the waiting time from a random start to the
  next window start, per calendar month.

>>> import osom.weather as ow
>>> sc = ow.load_scatter("north_atlantic")            # DNV-RP-C205's North Atlantic Hs-Tz table
>>> res = ow.operability(lim, sc, gamma=3.3)           # lim: the limiting-Hs Dataset
>>> res["operability"], float(res["operability_total"])
>>> ww = ow.weather_windows("hindcast.csv", lim, t_pop=12 * 3600, t_c=6 * 3600,
...                         forecast_level="C", heading=0.0)
>>> ww.windows, ww.monthly, ww.gaps

Conventions and choices (stated once, here):

* **Tz -> Tp** for a JONSWAP sea: Tz/Tp = 0.6673 + 0.05037 g - 0.006230 g^2 + 0.0003341 g^3,
  1 <= g < 7 (DNV-RP-C205, sec. 3.5.5; it fits 2 pi sqrt(m0/m2) of the spectrum to 0.2 %, see
  tests/test_weather.py::test_tz_tp_relation_matches_spectral_moments).  A Tz class is mapped
  through its centre.
* **Limiting Hs between computed periods**: linear in Tp between the table's periods; **NaN
  outside** the computed Tp range and wherever a contributing cell is NaN.  A sea state whose
  limit was never computed counts as not workable (its share is reported as ``not_covered``):
  extrapolating a limit the simulations did not establish would be unsafe.
* **Scatter cells**: a cell is workable when its whole Hs class lies at or below the limit
  (upper class bound <= Hs_limit), so a limit on a class boundary gives exactly the cumulative
  share of the classes below; ``partial=True`` counts instead the fraction of the class below
  the limit, Hs taken uniform within its class.
* **Alpha factors** (``data/dnv_alpha_waves.csv``): DNV-OS-H101 (Oct. 2011) Tables 4-1 to 4-5,
  the scheme DNV-ST-N001 took over.  Rows are read as the standard labels them, "T_POP <= x h":
  T_POP selects the first row whose bound is >= T_POP (no interpolation in T_POP; the factor
  falls with T_POP, so this is the conservative reading); between the design-Hs columns
  1, 2, 4 and >= 6 m the factor is linear in OP_LIM, above 6 m it is the ">= 6 m" value.
  Below 1 m the standard leaves alpha to be set case by case, and T_POP > 72 h is not a
  weather-restricted operation: both raise ``ValueError`` (pass ``alpha=`` to set your own).
* **Time series**: each sample holds until the next one; a step longer than ``max_gap``
  (default 1.5 x the median step) is a gap after the sample's own nominal (median) step, and a
  sample with NaN Hs (or NaN Tp when the limit depends on Tp) is unknown weather.  Unknown
  weather is never workable; gaps are listed in ``WeatherWindows.gaps``.
* Times are SI seconds (numbers) or ``datetime.timedelta``/``pandas.Timedelta``; results give
  durations in seconds (columns ``*_s``), figures in hours and days.
"""
from __future__ import annotations

import datetime as _dt
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np
import pandas as pd

from ._files import read_netcdf
from .params import ParamTypeError, _check_bool, _shown
from .waves import _distinct_directions, _number

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr
    from matplotlib.figure import Figure

__all__ = ["operability", "weather_windows", "WeatherWindows", "load_scatter", "tz_to_tp",
           "tz_over_tp", "alpha_factor", "alpha_table", "plot_operability", "plot_waiting_times",
           "FORECAST_LEVELS", "EXAMPLE_SCATTER", "NORTH_ATLANTIC", "SCATTER_TABLES", "ALPHA_TABLE", "T_POP_MAX"]

DATA = Path(__file__).with_name("data")
ALPHA_TABLE = DATA / "dnv_alpha_waves.csv"       # DNV-OS-H101 (2011) Tables 4-1 .. 4-5
EXAMPLE_SCATTER = DATA / "scatter_example.csv"   # synthetic, for the format and the examples
NORTH_ATLANTIC = DATA / "scatter_north_atlantic.csv"   # DNV-RP-C205 App. C / IACS Rec. 34, Hs-Tz
#: the shipped scatter tables by name: load_scatter("north_atlantic") (and osom operability --scatter)
SCATTER_TABLES = {"north_atlantic": NORTH_ATLANTIC, "example": EXAMPLE_SCATTER}
FORECAST_LEVELS = ("A", "B", "C", "monitored", "A-monitored")
T_POP_MAX = 72 * 3600.0      # s: DNV, weather-restricted operations have T_POP <= 72 h
_GAMMA_RANGE = (1.0, 7.0)    # the Tz/Tp fit's range, 1 <= gamma < 7
_PERIODS = ("tz", "tp")
_HOUR = 3600.0
_NS = 1_000_000_000
#: s: the longest contingency time t_c and gap max_gap (158 years): the window search counts in
#: 64-bit nanoseconds, which end at 9.2e9 s (beyond, Python's int overflowed in NumPy's compare)
_SPAN_MAX = 5e9


def _xr():
    try:
        import xarray
    except ImportError:  # pragma: no cover - xarray is in the 'xarray' and 'test' extras
        raise ImportError("osom.weather needs xarray for this: pip install 'osom[xarray]'") from None
    return xarray


# ---- Tz -> Tp -----------------------------------------------------------------------------

def tz_over_tp(gamma: float = 3.3) -> float:
    """Tz/Tp of a JONSWAP spectrum (DNV-RP-C205 sec. 3.5.5), for 1 <= gamma < 7."""
    g = _number("gamma", gamma, *_GAMMA_RANGE, hi_open=True)
    return 0.6673 + 0.05037 * g - 0.006230 * g ** 2 + 0.0003341 * g ** 3


def tz_to_tp(tz, gamma: float = 3.3):
    """Peak period Tp (s) of a JONSWAP sea with zero up-crossing period ``tz`` (s, > 0):
    a float for a number, else elementwise an array of ``tz``'s shape (an empty ``tz`` gives
    an empty array, as NumPy's functions do)."""
    if isinstance(tz, (str, bytes, bool, np.bool_)) or np.asarray(tz).dtype.kind in "USb":
        raise ValueError(f"tz = {tz!r} must be a number or an array of numbers (s), not {type(tz).__name__}")
    tz_a = np.asarray(tz, dtype=float)
    bad = tz_a[~(np.isfinite(tz_a) & (tz_a > 0))]
    if bad.size:
        raise ValueError(f"tz = {float(bad.flat[0])!r} is out of range: allowed (0, inf) s")
    out = tz_a / tz_over_tp(gamma)
    return float(out) if out.ndim == 0 else out


# ---- scatter tables -----------------------------------------------------------------------

_BOUNDS = re.compile(r"^\s*([0-9.]+(?:[eE][-+]?[0-9]+)?)\s*(?:-|–|\.\.|to)\s*([0-9.]+(?:[eE][-+]?[0-9]+)?)\s*$")


def _parse_classes(labels, what: str):
    """Class labels "lo-hi" (bounds) or numbers (centres) -> (centre, lo, hi) arrays."""
    lo, hi, centres = [], [], []
    for lab in labels:
        s = str(lab).strip()
        m = _BOUNDS.match(s)
        if m:
            lo.append(float(m.group(1)))
            hi.append(float(m.group(2)))
            continue
        try:
            centres.append(float(s))
        except ValueError:
            raise ValueError(f"scatter {what} class {s!r} is neither 'lo-hi' bounds nor a number") from None
    if lo and centres:
        raise ValueError(f"scatter {what} classes mix bounds and centres: give one or the other")
    if lo:
        return _check_classes(np.asarray(lo), np.asarray(hi), what)
    return _classes_from_centres(np.asarray(centres), what)


def _classes_from_centres(c: np.ndarray, what: str):
    if c.size < 2:
        raise ValueError(f"scatter {what}: one class centre does not define its bounds; give 'lo-hi' bounds")
    if not np.all(np.isfinite(c)) or np.any(np.diff(c) <= 0):
        raise ValueError(f"scatter {what} class centres must be finite and increasing, got {c.tolist()}")
    mid = 0.5 * (c[1:] + c[:-1])
    lo = np.concatenate([[c[0] - (mid[0] - c[0])], mid])
    hi = np.concatenate([mid, [c[-1] + (c[-1] - mid[-1])]])
    return _check_classes(np.maximum(lo, 0.0), hi, what)


def _check_classes(lo: np.ndarray, hi: np.ndarray, what: str):
    ok = (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo >= 0) and np.all(hi > lo)
          and np.all(lo[1:] >= hi[:-1] - 1e-12 * np.maximum(1.0, hi[:-1])))
    if not ok:
        pairs = ", ".join(f"{a:g}-{b:g}" for a, b in zip(lo, hi))
        raise ValueError(f"scatter {what} classes must be non-negative, increasing and not overlapping: {pairs}")
    return 0.5 * (lo + hi), lo, hi


def _period_of(name: str | None, period: str | None) -> str:
    if period is not None:
        p = str(period).lower()
        if p not in _PERIODS:
            raise ValueError(f"period = {period!r} is unknown: allowed 'tz', 'tp'")
        return p
    n = (name or "").lower()
    found = [p for p in _PERIODS if p in n]
    if len(found) != 1:
        raise ValueError(f"cannot tell whether the scatter's periods are Tz or Tp from {name!r}: "
                         "name the first header cell e.g. 'hs/tz', or pass period='tz' or 'tp'")
    return found[0]


def _scatter_array(values, hs, per, period: str, source: str, units: str):
    xr = _xr()
    v = np.asarray(values, dtype=float)
    v = np.where(np.isnan(v), 0.0, v)
    if not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ValueError("scatter occurrences must be finite and non-negative")
    if v.sum() <= 0:
        raise ValueError("scatter occurrences sum to zero: the table is empty")
    (hc, hlo, hhi), (pc, plo, phi) = hs, per
    return xr.DataArray(
        v, dims=("hs", period),
        coords={"hs": ("hs", hc, {"units": "m"}), "hs_lo": ("hs", hlo, {"units": "m"}),
                "hs_hi": ("hs", hhi, {"units": "m"}), period: (period, pc, {"units": "s"}),
                f"{period}_lo": (period, plo, {"units": "s"}), f"{period}_hi": (period, phi, {"units": "s"})},
        name="occurrence", attrs={"units": units, "source": source, "total": float(v.sum())})


def load_scatter(source, *, period: str | None = None) -> "xr.DataArray":
    """A scatter table as an ``xarray.DataArray`` with dims ``(hs, tz)`` or ``(hs, tp)``.

    ``source`` is the name of a shipped table (:data:`SCATTER_TABLES`: ``"north_atlantic"``,
    DNV-RP-C205 Appendix C's North Atlantic Hs-Tz table (IACS Rec. 34), per 100 000 sea states,
    its source and checks in its file's header; ``"example"``, a synthetic table for the
    format), a CSV file (first column the Hs classes, header the period classes; classes as
    bounds ``"lo-hi"`` or as centres; lines starting with ``#`` are comments and the first one
    is kept as ``attrs["source"]``), a ``pandas.DataFrame`` laid out the same way (index Hs,
    columns periods), or a DataArray with dims ``hs`` and ``tz``/``tp`` (class bounds from the
    coords ``hs_lo``/``hs_hi``, ``tz_lo``/``tz_hi`` if present, else midway between centres).
    Whether the periods are Tz or Tp comes from ``period`` or from the first header cell
    (``"hs/tz"``), the DataFrame's index name, or the DataArray's dim.  Occurrences are in any
    unit (counts, per mille, per 100 000); empty cells are 0.
    """
    xr = _xr()
    if isinstance(source, xr.DataArray):
        return _scatter_from_dataarray(source, period)
    note = ""
    if isinstance(source, str) and source in SCATTER_TABLES and not Path(source).exists():
        source = SCATTER_TABLES[source]
    if isinstance(source, (str, Path)):
        path = Path(source)
        if not path.is_file():
            raise ValueError(f"scatter = {str(source)!r}: no such file (the shipped tables by name: "
                             f"{', '.join(map(repr, SCATTER_TABLES))})")
        try:                        # an empty, binary or ragged file: pandas' error names no file
            comments = [ln[1:].strip() for ln in path.read_text().splitlines() if ln.lstrip().startswith("#")]
            df = pd.read_csv(path, comment="#", index_col=0, dtype=str, skipinitialspace=True)
        except ValueError as e:             # EmptyDataError, ParserError, UnicodeDecodeError
            raise ValueError(f"scatter = {str(source)!r}: not a CSV scatter table (Hs classes down, periods "
                             f"across): {e}") from None
        note = comments[0] if comments else str(path)
        note = note or str(path)
    elif isinstance(source, pd.DataFrame):
        df, note = source, "pandas.DataFrame"
    else:
        raise ValueError(f"scatter must be a CSV path, a pandas.DataFrame or an xarray.DataArray, "
                         f"not {type(source).__name__}")
    p = _period_of(df.index.name, period)
    try:
        vals = df.apply(pd.to_numeric, errors="raise").to_numpy(dtype=float)
    except (ValueError, TypeError) as e:
        raise ValueError(f"scatter occurrences must be numbers: {e}") from None
    return _scatter_array(vals, _parse_classes(df.index, "hs"), _parse_classes(df.columns, p), p,
                          note, "occurrences (relative)")


def _scatter_from_dataarray(da, period):
    dims = set(da.dims)
    p = _period_of("/".join(map(str, da.dims)), period)
    if dims != {"hs", p}:
        raise ValueError(f"scatter DataArray must have dims ('hs', {p!r}), not {tuple(da.dims)}")
    da = da.transpose("hs", p)

    def classes(dim):
        c = np.asarray(da[dim].values, dtype=float)
        if f"{dim}_lo" in da.coords and f"{dim}_hi" in da.coords:
            return _check_classes(np.asarray(da[f"{dim}_lo"].values, float),
                                  np.asarray(da[f"{dim}_hi"].values, float), dim)
        return _classes_from_centres(c, dim)

    return _scatter_array(da.values, classes("hs"), classes(p), p, str(da.attrs.get("source", "DataArray")),
                          str(da.attrs.get("units", "occurrences (relative)")))


# ---- the limiting-Hs table ----------------------------------------------------------------

def _is_number(v) -> bool:
    """A single limit (a real number, not a bool) rather than a limiting-Hs table."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def _limit_table(hs_limit):
    """The ``hs_limit`` DataArray (dims tp, heading) of a Dataset or a DataArray, checked."""
    xr = _xr()
    if isinstance(hs_limit, xr.Dataset):
        if "hs_limit" not in hs_limit:
            raise ValueError(f"hs_limit Dataset has no variable 'hs_limit' (it has {list(hs_limit.data_vars)})")
        hs_limit = hs_limit["hs_limit"]
    if not isinstance(hs_limit, xr.DataArray):
        raise ValueError(f"hs_limit must be a number, an xarray.Dataset with 'hs_limit' or a DataArray "
                         f"with dims ('tp', 'heading'), not {type(hs_limit).__name__}")
    if set(hs_limit.dims) != {"tp", "heading"}:
        raise ValueError(f"hs_limit must have dims ('tp', 'heading'), not {tuple(hs_limit.dims)}")
    lim = hs_limit.transpose("tp", "heading").sortby("tp")
    tp = np.asarray(lim["tp"].values, dtype=float)
    hd = np.asarray(lim["heading"].values, dtype=float)
    if tp.size == 0 or hd.size == 0 or not np.all(np.isfinite(tp)) or np.any(tp <= 0) or np.any(np.diff(tp) <= 0):
        raise ValueError(f"hs_limit's tp must be positive, finite and distinct, got {tp.tolist()}")
    if not np.all(np.isfinite(hd)):
        raise ValueError("hs_limit's heading values must be finite (rad)")
    _distinct_directions("hs_limit's heading", hd)
    v = np.asarray(lim.values, dtype=float)
    if np.any((v < 0) | np.isinf(v)):                  # NaN (a failed cell) compares False
        raise ValueError("hs_limit values must be non-negative metres (NaN where a cell failed)")
    return tp, hd, v


def _interp_nan(x, xp, fp):
    """Linear interpolation of fp (n, ...) over xp at x; NaN outside [xp0, xp_n] and wherever a
    contributing node is NaN.  a + w (b - a) keeps a constant table exactly constant."""
    x = np.asarray(x, dtype=float)
    fp = np.asarray(fp, dtype=float)
    out_shape = x.shape + fp.shape[1:]
    if xp.size == 1:
        out = np.full(out_shape, np.nan)
        out[x == xp[0]] = fp[0]
        return out
    i = np.clip(np.searchsorted(xp, x, side="right") - 1, 0, xp.size - 2)
    w = (x - xp[i]) / (xp[i + 1] - xp[i])
    a, b = fp[i], fp[i + 1]
    w = w.reshape(w.shape + (1,) * (fp.ndim - 1))
    with np.errstate(invalid="ignore"):
        out = np.where(w == 0, a, np.where(w == 1, b, a + w * (b - a)))
    bad = ~((x >= xp[0]) & (x <= xp[-1]))
    out[bad] = np.nan
    return out


def _numbers(name: str, v, what: str) -> np.ndarray:
    """``v`` as an at least 1-d float array, or ParamTypeError naming ``name`` when it holds
    no numbers (a text, None, bools)."""
    a = np.atleast_1d(np.asarray(v))
    if a.dtype.kind not in "iuf":
        raise ParamTypeError(f"{name} = {_shown(v)} has the wrong type: allowed numbers, {what}")
    return a.astype(float)


def _heading_weights(hd_all, headings, heading_weights):
    if headings is None:
        idx = np.arange(hd_all.size)
    else:
        hs = _numbers("headings", headings, "headings (rad) of the hs_limit table")
        if hs.size == 0:
            raise ValueError(f"headings = {list(headings)!r}: give at least one heading of the hs_limit table "
                             f"({np.round(hd_all, 6).tolist()})")
        _distinct_directions("headings", hs)
        idx = []
        for h in hs:
            d = np.abs(np.angle(np.exp(1j * (hd_all - h))))
            j = int(np.argmin(d))
            if not d[j] <= 1e-9:
                raise ValueError(f"headings: {h!r} rad is not a heading of the hs_limit table "
                                 f"({np.round(hd_all, 6).tolist()})")
            idx.append(j)
        idx = np.asarray(idx)
    if heading_weights is None:
        w = np.ones(idx.size)
    else:
        w = _numbers("heading_weights", heading_weights, "one per heading")
        if w.shape != idx.shape:
            raise ValueError(f"heading_weights has {w.size} values for {idx.size} headings")
        if not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise ValueError("heading_weights must be finite, non-negative and not all zero")
    return idx, w / w.sum()


def operability(hs_limit, scatter, gamma: float = 3.3, headings: Sequence[float] | None = None,
                heading_weights: Sequence[float] | None = None, partial: bool = False) -> "xr.Dataset":
    """Percentage of time the operation is possible over a scatter table, per heading and overall.

    hs_limit         the limiting-Hs Dataset of ``osom.operability`` (its ``hs_limit``), a
                     DataArray with dims ``(tp, heading)`` in m (NaN where a cell failed), or
                     a number: one limit (m) at every Tp and heading (the result then has the
                     one heading 0).
    scatter          a scatter table: anything :func:`load_scatter` reads (a CSV path, a
                     DataFrame, a DataArray with dims ``(hs, tz)`` or ``(hs, tp)``).
    gamma            JONSWAP peak enhancement used to map Tz classes to Tp (1 <= gamma < 7;
                     unused when the table is in Tp).
    headings         headings (rad) of the table to use (default: all); each must be one of
                     the table's headings.
    heading_weights  probability of each heading (normalised; default uniform).
    partial          count the fraction of an Hs class below the limit (uniform within the
                     class) instead of requiring the whole class below it.

    Returns an ``xarray.Dataset`` with ``operability`` (heading, %), ``operability_total`` (%,
    weighted by ``heading_weight``), ``workable`` (heading, hs, period: the share of each cell
    that is workable, 0 or 1 unless ``partial``), ``hs_limit_cell`` (heading, period: the limit
    at each column's Tp, NaN outside the computed Tp range), ``tp_cell`` (period) and
    ``not_covered`` (heading, %: the share of sea states whose limit is unknown).
    """
    xr = _xr()
    partial = _check_bool("partial", partial)
    constant = _is_number(hs_limit)
    if constant:
        # one limit for every Tp and heading (e.g. an operation's design limit OP_LIM)
        value = _number("hs_limit", hs_limit, 0, math.inf, hi_open=True, unit="m")
        if headings is not None or heading_weights is not None:
            raise ValueError("headings and heading_weights need an hs_limit table per heading: a number "
                             "is the same limit at every heading")
        hd_all = np.array([0.0])
    else:
        tp_grid, hd_all, lim = _limit_table(hs_limit)
    sc = load_scatter(scatter)
    p = "tz" if "tz" in sc.dims else "tp"
    sc = sc.transpose("hs", p)
    pc = np.asarray(sc[p].values, dtype=float)
    tp_col = tz_to_tp(pc, gamma) if p == "tz" else pc
    idx, w = _heading_weights(hd_all, headings, heading_weights)
    if constant:
        cell = np.full((tp_col.size, 1), value)
    else:
        cell = _interp_nan(tp_col, tp_grid, lim[:, idx])        # (n_period, n_heading)
    lo = np.asarray(sc["hs_lo"].values, float)[None, :, None]    # (1, n_hs, 1)
    hi = np.asarray(sc["hs_hi"].values, float)[None, :, None]
    L = cell.T[:, None, :]                                       # (n_heading, 1, n_period)
    with np.errstate(invalid="ignore"):
        if partial:
            frac = np.clip((L - lo) / (hi - lo), 0.0, 1.0)
        else:
            frac = (hi <= L).astype(float)
    frac = np.where(np.isnan(L), 0.0, frac)
    prob = np.asarray(sc.values, float) / float(sc.values.sum())
    op = 100.0 * np.einsum("hij,ij->h", frac, prob)
    uncovered = 100.0 * np.einsum("hj,j->h", np.isnan(cell.T).astype(float), prob.sum(axis=0))
    hd = hd_all[idx]
    ds = xr.Dataset(
        {"operability": ("heading", op, {"units": "%", "long_name": "share of time the operation is possible"}),
         "operability_total": ((), float(np.dot(w, op)), {"units": "%", "long_name": "over the heading distribution"}),
         "heading_weight": ("heading", w, {"units": "1"}),
         "workable": (("heading", "hs", p), frac, {"units": "1", "long_name": "workable share of the cell"}),
         "hs_limit_cell": (("heading", p), cell.T, {"units": "m", "long_name": "limiting Hs at the column's Tp"}),
         "tp_cell": (p, tp_col, {"units": "s", "long_name": "peak period of the column"}),
         "not_covered": ("heading", uncovered, {"units": "%", "long_name": "sea states outside the computed limits"}),
         "occurrence": (("hs", p), np.asarray(sc.values, float), dict(sc.attrs))},
        coords={"heading": ("heading", hd, {"units": "rad"}), "hs": sc["hs"], p: sc[p],
                "hs_lo": sc["hs_lo"], "hs_hi": sc["hs_hi"], f"{p}_lo": sc[f"{p}_lo"], f"{p}_hi": sc[f"{p}_hi"]},
        attrs={"gamma": float(gamma) if p == "tz" else np.nan, "period": p,
               "cell_rule": "fraction of the class below the limit" if partial else "whole class at or below the limit",
               "tp_interpolation": "linear in Tp; NaN outside the computed Tp range",
               "tz_to_tp": "Tz/Tp = 0.6673 + 0.05037 g - 0.006230 g^2 + 0.0003341 g^3 (DNV-RP-C205 3.5.5)",
               "scatter_source": str(sc.attrs.get("source", ""))})
    return ds


# ---- alpha factors ------------------------------------------------------------------------

_ALPHA_CACHE: dict[str, pd.DataFrame] = {}


def alpha_table(forecast_level: str = "C") -> pd.DataFrame:
    """DNV's alpha factors for waves of one forecast level: index T_POP bound (h), columns the
    design Hs (1, 2, 4, 6 m); attrs['table'] names the DNV-OS-H101 (2011) table."""
    if forecast_level not in FORECAST_LEVELS:
        raise ValueError(f"forecast_level = {forecast_level!r} is unknown: allowed {', '.join(FORECAST_LEVELS)}")
    if "all" not in _ALPHA_CACHE:
        _ALPHA_CACHE["all"] = pd.read_csv(ALPHA_TABLE, comment="#")
    df = _ALPHA_CACHE["all"]
    rows = df[df["level"] == forecast_level].sort_values("tpop_max_h")
    out = rows[["hs_1", "hs_2", "hs_4", "hs_6"]].set_axis([1.0, 2.0, 4.0, 6.0], axis=1)
    out.index = rows["tpop_max_h"].to_numpy(dtype=float)
    out.index.name, out.columns.name = "tpop_max_h", "hs_design_m"
    out.attrs["table"] = f"DNV-OS-H101 (2011) Table {rows['table'].iloc[0]}"
    return out


def _seconds(name: str, v: Any, lo: float, hi: float, lo_open: bool) -> float:
    if isinstance(v, (_dt.timedelta, pd.Timedelta, np.timedelta64)):
        v = pd.Timedelta(v).total_seconds()
    return _number(name, v, lo, hi, lo_open=lo_open, hi_open=math.isinf(hi), unit="s")


def alpha_factor(t_pop, hs_design, forecast_level: str = "C", below_table: str = "raise"):
    """DNV alpha factor for waves, vectorised over ``hs_design`` (OP_LIM, m).

    ``t_pop`` (s or timedelta) selects the first row "T_POP <= x h" with x >= T_POP; the factor
    is linear in ``hs_design`` between the 1, 2, 4 and 6 m columns and constant above 6 m.
    T_POP beyond the table raises ValueError; NaN design heights give NaN.  Below 1 m the
    standard sets alpha case by case: ``below_table="raise"`` (default) raises ValueError,
    ``"nan"`` returns NaN there.
    """
    if below_table not in ("raise", "nan"):
        raise ValueError(f"below_table = {below_table!r} is unknown: allowed 'raise', 'nan'")
    tab = alpha_table(forecast_level)
    t = _seconds("t_pop", t_pop, 0.0, T_POP_MAX, lo_open=True)
    bounds = tab.index.to_numpy() * _HOUR
    if t > bounds[-1]:
        note = {"monitored": " (the standard: use Table 4-1 or 4-2 beyond 24 h)",
                "A-monitored": " (the standard: use Table 4-3, forecast_level='A', beyond 24 h)"}
        raise ValueError(f"t_pop = {t:g} s is out of range for forecast_level {forecast_level!r}: allowed "
                         f"(0, {bounds[-1]:g}] s{note.get(forecast_level, '')}")
    row = tab.iloc[int(np.searchsorted(bounds, t, side="left"))].to_numpy(dtype=float)
    h = np.asarray(hs_design, dtype=float)
    if np.any(np.isinf(h)):
        raise ValueError("hs_design (OP_LIM) must be finite metres")
    with np.errstate(invalid="ignore"):
        below = h < 1.0
    if below_table == "raise" and np.any(below):
        raise ValueError(f"hs_design (OP_LIM) = {float(np.min(h[below])):g} m is out of range: DNV's alpha "
                         "table starts at 1 m (below it alpha is set case by case); pass alpha= explicitly")
    cols = np.array([1.0, 2.0, 4.0, 6.0])
    a = _interp_nan(np.minimum(h, 6.0), cols, row)
    return float(a) if a.ndim == 0 else a


# ---- time series --------------------------------------------------------------------------

def _read_series(series):
    """(time ns int64, hs, tp or None, frame) from a CSV/netCDF path, DataFrame or Dataset."""
    if isinstance(series, (str, Path)):
        path = Path(series)
        if not path.is_file():
            raise ValueError(f"series = {str(series)!r}: no such file")
        if path.suffix.lower() in (".nc", ".nc4", ".cdf", ".netcdf"):
            _xr()
            series = read_netcdf(path, "series")
        else:
            try:                    # an empty, binary or ragged file: pandas' error names no file
                df = pd.read_csv(path, comment="#")
            except ValueError as e:         # EmptyDataError, ParserError, UnicodeDecodeError
                raise ValueError(f"series = {str(series)!r}: not a CSV table of time, hs (and tp, heading): "
                                 f"{e}") from None
            series = df.set_index(df.columns[0])
    if type(series).__module__.startswith("xarray") and type(series).__name__ == "Dataset":
        if "time" not in series.dims:
            raise ValueError(f"series Dataset needs a 'time' dimension (it has {tuple(series.dims)})")
        names = {str(k).lower(): k for k in series.data_vars}
        keep = [names[k] for k in ("hs", "tp", "heading") if k in names]
        if any(series[k].dims != ("time",) for k in keep):
            raise ValueError("series variables hs, tp (and heading) must have the one dim 'time'")
        series = series[keep].to_dataframe()
    if not isinstance(series, pd.DataFrame):
        raise ValueError(f"series must be a CSV or netCDF path, a pandas.DataFrame or an xarray.Dataset, "
                         f"not {type(series).__name__}")
    df = series
    if not isinstance(df.index, pd.DatetimeIndex):
        if "time" in (c.lower() for c in map(str, df.columns)):
            tcol = next(c for c in df.columns if str(c).lower() == "time")
            df = df.set_index(tcol)
        if df.index.dtype.kind in "iuf":        # to_datetime takes them as nanoseconds since 1970
            first = ", ".join(f"{v:g}" for v in df.index[:3])
            raise ValueError(f"series times are numbers ({first}, ...), not dates: give dates (ISO 8601 in a CSV, "
                             f"a time with CF units in a netCDF, a DatetimeIndex or a 'time' column of dates)")
        try:
            try:
                times = pd.to_datetime(df.index)
            except ValueError:      # the format of the first time for all: ISO 8601 dates of mixed precision
                times = pd.to_datetime(df.index, format="ISO8601")         # ('2000-01-01', '2000-01-01 03:00')
            df = df.set_axis(times, axis=0)
        except (ValueError, TypeError, OverflowError) as e:       # OverflowError: beyond 1677-2262
            raise ValueError(f"series times could not be read as dates: {e}") from None
    cols = {}
    for c in df.columns:
        k = str(c).lower()
        if k in ("hs", "tp", "heading") and k in cols:
            raise ValueError(f"series has two columns for {k}: {str(cols[k])!r} and {str(c)!r} (the names are "
                             f"read without case)")
        cols[k] = c
    if "hs" not in cols:
        raise ValueError(f"series needs an 'hs' column or variable (m); it has {list(df.columns)}")
    idx = df.index
    if idx.tz is not None:
        idx = idx.tz_convert("UTC").tz_localize(None)
    try:                # to_numpy(datetime64[ns]) wraps a time beyond 1677-2262 around without a word
        t = idx.as_unit("ns").asi8.copy()
    except (ValueError, OverflowError) as e:                       # OutOfBoundsDatetime
        raise ValueError(f"series times could not be read as dates: {e} (allowed {pd.Timestamp.min} to "
                         f"{pd.Timestamp.max}, nanosecond times)") from None

    def numbers(k):
        """column k as floats: empty cells and NaN unknown, a text an error naming its cell"""
        raw = df[cols[k]]
        v = pd.to_numeric(raw, errors="coerce")
        bad = np.flatnonzero(v.isna().to_numpy() & raw.notna().to_numpy())
        if bad.size:
            raise ValueError(f"series {k} at {idx[bad[0]]}: {raw.iloc[bad[0]]!r} is not a number (leave the cell "
                             f"empty or NaN where unknown)")
        return v.to_numpy(dtype=float)

    hs = numbers("hs")
    tp = numbers("tp") if "tp" in cols else None
    hd = numbers("heading") if "heading" in cols else None
    if t.size < 2:
        raise ValueError(f"series has {t.size} samples: at least 2 are needed")
    if np.any(idx.isna()):
        raise ValueError("series has samples without a time")
    order = np.argsort(t, kind="stable")
    t = t[order]
    if np.any(np.diff(t) == 0):
        dup = pd.Timestamp(int(t[1:][np.diff(t) == 0][0]))
        raise ValueError(f"series has two samples at {dup}: times must be distinct")
    hs = hs[order]
    if np.any((hs < 0) | np.isinf(hs)):                # NaN (unknown) compares False
        raise ValueError("series hs must be non-negative metres (NaN where unknown)")
    tp = tp[order] if tp is not None else None
    if tp is not None and np.any((tp <= 0) | np.isinf(tp)):
        raise ValueError("series tp must be positive seconds (NaN where unknown)")
    hd = hd[order] if hd is not None else None
    if hd is not None and np.any(np.isinf(hd)):
        raise ValueError("series heading must be finite radians (NaN where unknown)")
    return t, hs, tp, hd


def _heading_interp(h, grid, values):
    """Linear interpolation in heading (rad) of values (n_t, n_grid) at headings h (n_t,).
    Wraps round the circle only when the grid covers it (its wrap gap is no larger than its
    largest inner gap); elsewhere outside the grid's span is NaN."""
    g = np.mod(grid, 2 * np.pi)
    order = np.argsort(g)
    g, values = g[order], values[:, order]
    hq = np.mod(np.asarray(h, dtype=float), 2 * np.pi)
    if g.size == 1:
        d = np.abs(np.angle(np.exp(1j * (hq - g[0]))))
        return np.where(d <= 1e-9, values[:, 0], np.nan)
    inner = np.max(np.diff(g))
    wrap = 2 * np.pi - (g[-1] - g[0])
    if wrap <= inner + 1e-9:
        g = np.concatenate([g, [g[0] + 2 * np.pi]])
        values = np.concatenate([values, values[:, :1]], axis=1)
        hq = np.where(hq < g[0], hq + 2 * np.pi, hq)
    rows = np.arange(values.shape[0])
    i = np.clip(np.searchsorted(g, hq, side="right") - 1, 0, g.size - 2)
    w = (hq - g[i]) / (g[i + 1] - g[i])
    a, b = values[rows, i], values[rows, i + 1]
    with np.errstate(invalid="ignore"):
        out = np.where(w == 0, a, np.where(w == 1, b, a + w * (b - a)))
    near_first = np.abs(np.angle(np.exp(1j * (hq - g[0])))) <= 1e-9
    out = np.where(near_first, values[:, 0], out)
    ok = ((hq >= g[0]) & (hq <= g[-1])) | near_first
    return np.where(ok, out, np.nan)


def _merge(starts, ends):
    """Union of half-open intervals [s, e) (int64 ns), as sorted disjoint arrays."""
    if starts.size == 0:
        return starts, ends
    o = np.argsort(starts, kind="stable")
    s, e = starts[o], ends[o]
    run_end = np.maximum.accumulate(e)
    new = np.ones(s.size, dtype=bool)
    new[1:] = s[1:] > run_end[:-1]
    first = np.flatnonzero(new)
    last = np.concatenate([first[1:] - 1, [s.size - 1]])
    return s[first], run_end[last]


@dataclass(frozen=True)
class WeatherWindows:
    """Result of :func:`weather_windows`.

    windows   DataFrame: ``start``, ``end`` (Timestamps), ``duration_s`` and ``latest_start``
              (the last moment the operation can begin and still finish inside the window).
    gaps      DataFrame: ``start``, ``end``, ``duration_s`` of the unknown-weather intervals.
    monthly   DataFrame indexed by calendar month (1-12, pooled over the years): waiting times
              from a random start to the next window start, ``wait_mean_s``, ``wait_p<q>_s`` (the
              requested percentiles; ``wait_p50_s`` is the median), ``start_share`` (share of time
              the operation can start at once), ``window_share`` (share of time inside a
              window), ``gap_share``, ``censored_share`` (starts after the last window of the
              record, left out of the waiting statistics), ``n_windows`` (windows starting in
              the month) and ``record_s`` (time of the record in that month).
    limit     DataFrame per sample: ``op_lim`` (m), ``alpha``, ``op_wf`` (m), ``hs``, ``workable``.
    meta      dict: t_pop_s, t_c_s, t_r_s, forecast_level, alpha_source, max_gap_s, step_s,
              n_samples, n_unknown (unknown weather), n_limit_unknown (known weather whose
              OP_WF is unknown: Tp outside the computed limits, a failed cell, or OP_LIM < 1 m).
    """

    windows: pd.DataFrame
    gaps: pd.DataFrame
    monthly: pd.DataFrame
    limit: pd.DataFrame
    meta: dict = field(default_factory=dict)


def _months(t0: int, t1: int):
    """Calendar-month segments [a, b) (ns) covering [t0, t1), with their month numbers."""
    p0 = pd.Timestamp(t0).to_period("M")
    p1 = pd.Timestamp(t1 - 1).to_period("M")
    out = []
    for per in pd.period_range(p0, p1, freq="M"):
        a = max(t0, per.start_time.value)
        b = min(t1, (per + 1).start_time.value)
        if b > a:
            out.append((per.month, a, b))
    return out


def _overlap(s, e, a, b):
    """Total length of the intervals [s_i, e_i) inside [a, b)."""
    return float(np.sum(np.clip(np.minimum(e, b) - np.maximum(s, a), 0, None)))


def _quantiles(atom: float, lo: np.ndarray, hi: np.ndarray, mass: np.ndarray, qs):
    """Quantiles of a mixture: an atom at 0 and uniform pieces [lo_k, hi_k] of mass_k."""
    total = atom + mass.sum()
    if total <= 0:
        return [np.nan] * len(qs)
    br = np.unique(np.concatenate([[0.0], lo, hi]))
    span = np.where(hi > lo, hi - lo, 1.0)
    F = (atom + np.sum(mass[None, :] * np.clip((br[:, None] - lo[None, :]) / span[None, :], 0, 1), axis=1)) / total
    out = []
    for q in qs:
        q = q / 100.0
        if q <= F[0]:
            out.append(0.0)
            continue
        j = min(int(np.searchsorted(F, q, side="left")), br.size - 1)
        f0, f1 = F[j - 1], F[j]
        frac = min(1.0, (q - f0) / (f1 - f0)) if f1 > f0 else 1.0
        out.append(float(br[j - 1] + (br[j] - br[j - 1]) * frac))
    return out


def weather_windows(series, hs_limit, t_pop, t_c, forecast_level: str = "C", *, heading=None,
                    alpha: float | None = None, max_gap=None,
                    percentiles: Sequence[float] = (10, 50, 90)) -> WeatherWindows:
    """Weather windows for an operation with reference period T_R = T_POP + T_C in a hindcast.

    series          Hs and Tp over time: a CSV file (first column the time, columns ``hs``, ``tp``),
                    a netCDF file or ``xarray.Dataset`` (dim ``time``, variables ``hs``, ``tp``),
                    or a ``pandas.DataFrame`` (DatetimeIndex or a ``time`` column).  Regular or
                    irregular steps; gaps are allowed and reported.  An optional ``heading``
                    column (rad) gives a time-varying wave heading.
    hs_limit        OP_LIM: a number (m), or the limiting-Hs Dataset/DataArray (tp, heading),
                    interpolated at each sample's Tp (linear, NaN outside the computed range).
    t_pop, t_c      planned operation period and contingency time (s, or timedelta); T_POP <= 72 h,
                    T_C <= 5e9 s.
    forecast_level  DNV alpha table: 'A', 'B', 'C', 'monitored' or 'A-monitored' (see
                    ``data/dnv_alpha_waves.csv``); ignored when ``alpha`` is given.
    heading         wave heading (rad) of the limiting-Hs table, or the name of a series column;
                    may be omitted when the table has one heading.
    alpha           a fixed alpha factor in (0, 1] instead of DNV's table.
    max_gap         a step longer than this (s, <= 5e9) is a gap (default 1.5 x the median step).
    percentiles     waiting-time percentiles reported per month.

    A sample is workable when Hs <= OP_WF = alpha(T_POP, OP_LIM) x OP_LIM.  A window is a run of
    workable time at least T_R long; the operation may start anywhere in its first
    (duration - T_R).  The waiting time from a start time u is 0 inside such a start interval,
    else the time to the next one.
    """
    t, hs, tp, hd_col = _read_series(series)
    tpop_s = _seconds("t_pop", t_pop, 0.0, T_POP_MAX, lo_open=True)
    tc_s = _seconds("t_c", t_c, 0.0, _SPAN_MAX, lo_open=False)
    tr_ns = int(round((tpop_s + tc_s) * _NS))
    if isinstance(percentiles, (str, bytes)) or not np.iterable(percentiles):
        raise ParamTypeError(f"percentiles = {_shown(percentiles)} has the wrong type: allowed a sequence of numbers "
                             f"in [0, 100] (e.g. (10, 50, 90))")
    qs = [float(_number("percentiles", q, 0, 100)) for q in percentiles]

    # OP_LIM per sample
    if _is_number(hs_limit):
        op_lim = np.full(t.size, _number("hs_limit", hs_limit, 0, math.inf, lo_open=True, hi_open=True, unit="m"))
        if heading is not None:
            raise ValueError(f"heading = {heading!r} needs an hs_limit table per heading: a number is the same "
                             "limit at every heading")
        needs_tp = False
    else:
        tp_grid, hd_grid, lim = _limit_table(hs_limit)
        if tp is None:
            raise ValueError("series needs a 'tp' column (s) to interpolate the hs_limit table at its Tp")
        at_tp = _interp_nan(tp, tp_grid, lim)                 # (n_t, n_heading)
        if isinstance(heading, str):
            if hd_col is None or heading.lower() != "heading":
                raise ValueError(f"heading = {heading!r}: the series has no such column (use 'heading')")
            hq = hd_col
        elif heading is None:
            if hd_grid.size != 1:
                raise ValueError(f"heading is needed: the hs_limit table has {hd_grid.size} headings")
            hq = np.full(t.size, hd_grid[0])
        else:
            hq = np.full(t.size, _number("heading", heading, -math.inf, math.inf, lo_open=True,
                                         hi_open=True, unit="rad"))
        op_lim = _heading_interp(hq, hd_grid, at_tp)
        needs_tp = True

    # alpha and OP_WF
    if alpha is not None:
        a = np.full(t.size, _number("alpha", alpha, 0, 1, lo_open=True))
        alpha_src = "user"
    else:
        # a constant limit below 1 m raises; a table's limit below 1 m at some Tp leaves those
        # samples without an alpha (the standard: case by case), so they are not workable
        a = alpha_factor(tpop_s, op_lim, forecast_level, below_table="nan" if needs_tp else "raise")
        a = a * np.ones(t.size)
        alpha_src = alpha_table(forecast_level).attrs["table"]
        with np.errstate(invalid="ignore"):
            n_below = int(np.sum(op_lim < 1.0))
        if n_below:
            warnings.warn(f"{n_below} of {t.size} samples have OP_LIM below 1 m, where DNV's alpha table "
                          "leaves alpha to be set case by case: they count as not workable (pass alpha= "
                          "to set one)", UserWarning, stacklevel=2)
    op_wf = a * op_lim

    # coverage of each sample and the gaps
    dt = np.diff(t)
    step = int(np.median(dt))
    gap_ns = (int(round(_seconds("max_gap", max_gap, 0.0, _SPAN_MAX, lo_open=True) * _NS))
              if max_gap is not None else int(1.5 * step))
    hold = np.append(np.where(dt <= gap_ns, dt, min(step, gap_ns)), min(step, gap_ns))
    known = np.isfinite(hs) & (np.isfinite(tp) if needs_tp else True)
    cov_s, cov_e = _merge(t[known], t[known] + hold[known])
    t_end = int(t[-1] + hold[-1])
    edges = np.concatenate([[t[0]], cov_e])
    nxt = np.concatenate([cov_s, [t_end]])
    gmask = nxt > edges
    gap_s, gap_e = edges[gmask], nxt[gmask]
    with np.errstate(invalid="ignore"):
        work = known & (hs <= op_wf)
    run_s, run_e = _merge(t[work], t[work] + hold[work])
    keep = (run_e - run_s) >= tr_ns
    win_s, win_e = run_s[keep], run_e[keep]
    st_s, st_e = win_s, win_e - tr_ns            # feasible starts [st_s, st_e] (closed)

    def stamp(x):
        return pd.to_datetime(np.asarray(x, dtype=np.int64))

    windows = pd.DataFrame({"start": stamp(win_s), "end": stamp(win_e),
                            "duration_s": (win_e - win_s) / _NS, "latest_start": stamp(st_e)})
    gaps = pd.DataFrame({"start": stamp(gap_s), "end": stamp(gap_e), "duration_s": (gap_e - gap_s) / _NS})

    # waiting times per calendar month (exact: an atom at 0 and uniform pieces)
    acc: dict[int, dict] = {}
    prev_e = np.concatenate([[np.iinfo(np.int64).min // 2], st_e[:-1]]) if st_s.size else np.array([], np.int64)
    last_start_end = st_e[-1] if st_s.size else None
    for month, m0, m1 in _months(int(t[0]), t_end):
        d = acc.setdefault(month, dict(atom=0.0, lo=[], hi=[], mass=[], cens=0.0, rec=0.0, win=0.0,
                                       gap=0.0, n=0))
        d["rec"] += (m1 - m0)
        d["win"] += _overlap(win_s, win_e, m0, m1)
        d["gap"] += _overlap(gap_s, gap_e, m0, m1)
        d["n"] += int(np.sum((win_s >= m0) & (win_s < m1)))
        if last_start_end is None:
            d["cens"] += (m1 - m0)
            continue
        d["atom"] += _overlap(st_s, st_e, m0, m1)          # closed ends have zero measure
        a0 = np.maximum(prev_e, m0)
        b0 = np.minimum(st_s, m1)
        ok = b0 > a0
        d["lo"].append((st_s - b0)[ok] / _NS)
        d["hi"].append((st_s - a0)[ok] / _NS)
        d["mass"].append((b0 - a0)[ok] / _NS)
        d["cens"] += max(0, m1 - max(m0, int(last_start_end)))
    rows = {}
    for month, d in sorted(acc.items()):
        lo = np.concatenate(d["lo"]) if d["lo"] else np.array([])
        hi = np.concatenate(d["hi"]) if d["hi"] else np.array([])
        mass = np.concatenate(d["mass"]) if d["mass"] else np.array([])
        atom = d["atom"] / _NS
        total = atom + mass.sum()
        row = {"wait_mean_s": float(np.sum(mass * 0.5 * (lo + hi)) / total) if total > 0 else np.nan}
        for q, v in zip(qs, _quantiles(atom, lo, hi, mass, qs)):
            row[f"wait_p{q:g}_s"] = v
        rec = d["rec"]
        row.update(start_share=d["atom"] / rec, window_share=d["win"] / rec, gap_share=d["gap"] / rec,
                   censored_share=d["cens"] / rec, n_windows=d["n"], record_s=rec / _NS)
        rows[month] = row
    monthly = pd.DataFrame.from_dict(rows, orient="index")
    monthly.index.name = "month"
    limit = pd.DataFrame({"hs": hs, "op_lim": op_lim, "alpha": a, "op_wf": op_wf, "workable": work},
                         index=stamp(t))
    meta = dict(t_pop_s=tpop_s, t_c_s=tc_s, t_r_s=tr_ns / _NS, forecast_level=forecast_level if alpha is None else None,
                alpha_source=alpha_src, max_gap_s=gap_ns / _NS, step_s=step / _NS,
                n_samples=int(t.size), n_unknown=int(np.sum(~known)),
                n_limit_unknown=int(np.sum(known & ~np.isfinite(op_wf))),
                rule="Hs <= OP_WF = alpha x OP_LIM over T_R = T_POP + T_C")
    return WeatherWindows(windows, gaps, monthly, limit, meta)


# ---- figures ------------------------------------------------------------------------------

def _new_axes(ax, polar: bool = False, figsize=(6.0, 4.5)):
    if ax is not None:
        return ax.figure, ax
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot(projection="polar" if polar else None)


def plot_operability(result, kind: str = "polar", ax=None, title: str | None = None) -> "Figure":
    """Operability (%) per heading from :func:`operability`, as a polar or a bar chart."""
    if kind not in ("polar", "bar"):
        raise ValueError(f"kind = {kind!r} is unknown: allowed 'polar', 'bar'")
    hd = np.asarray(result["heading"].values, float)
    op = np.asarray(result["operability"].values, float)
    fig, ax = _new_axes(ax, polar=(kind == "polar"))
    steps = np.diff(np.unique(np.mod(hd, 2 * np.pi)))
    width = 0.8 * float(np.min(steps)) if steps.size else 0.3
    if kind == "polar":
        ax.bar(np.mod(hd, 2 * np.pi), op, width=width, color="tab:blue", alpha=0.75, edgecolor="k")
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(-1)
        ax.set_ylim(0, 100)
        ax.set_rlabel_position(22.5)
    else:
        ax.bar(np.degrees(hd), op, width=np.degrees(width), color="tab:blue", alpha=0.75, edgecolor="k")
        ax.set_xlabel("wave heading [deg]")
        ax.set_ylabel("operability [%]")
        ax.set_ylim(0, 100)
        ax.grid(True, alpha=0.3)
    total = float(result["operability_total"])
    ax.set_title(title or f"operability per heading (overall {total:.1f} %)")
    return fig


def plot_waiting_times(ww: WeatherWindows, ax=None, title: str | None = None) -> "Figure":
    """Waiting time to the next window start per month (mean bar, p10-p90 bar, median dot),
    with the share of time a window is open on a second axis."""
    m = ww.monthly
    fig, ax = _new_axes(ax, figsize=(7.5, 4.5))
    day = 86400.0
    x = m.index.to_numpy()
    ax.bar(x, m["wait_mean_s"] / day, color="tab:blue", alpha=0.7, label="mean waiting time")
    lo_c = next((c for c in m.columns if c == "wait_p10_s"), None)
    hi_c = next((c for c in m.columns if c == "wait_p90_s"), None)
    if lo_c and hi_c:
        ax.vlines(x, m[lo_c] / day, m[hi_c] / day, color="k", lw=2, label="p10-p90")
    if "wait_p50_s" in m:
        ax.plot(x, m["wait_p50_s"] / day, "o", color="k", ms=4, label="median")
    ax.set_xticks(range(1, 13))
    ax.set_xlim(0.4, 12.6)
    ax.set_xlabel("month")
    ax.set_ylabel("waiting time to the next window [days]")
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(x, 100 * m["window_share"], "s--", color="tab:green", ms=4, label="time in windows")
    ax2.set_ylabel("time in windows [%]")
    ax2.set_ylim(0, 100)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize="small")
    tr_h = ww.meta.get("t_r_s", np.nan) / _HOUR
    ax.set_title(title or f"weather windows for T_R = {tr_h:g} h")
    return fig
