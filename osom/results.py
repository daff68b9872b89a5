"""Results of a run: time, states and signals by name, with units and provenance."""
from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import numpy as np

from ._files import atomic_write
from .params import _real

__all__ = ["Results"]

_CSV_README = ("osom results.  After these comments (key: JSON) a row names the columns, the next gives their "
               "units, then one row per output time.  Read back with osom.Results.from_csv(path), or with "
               "pandas.read_csv(path, comment='#', header=[0, 1], index_col=0) (columns (name, unit)).")
_CSV_KEY = re.compile(r"[\w.]+$")


def _no_column(name, names) -> KeyError:
    """The KeyError for a name that is no column: the closest names as a hint."""
    import difflib
    close = difflib.get_close_matches(str(name), list(names), n=3, cutoff=0.5)
    hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    return KeyError(f"no signal {name!r} in the results{hint}")


class _Units(dict):
    """Results.units: {column: SI unit}; an unknown column names itself and the closest
    ones, as Results[name] does (a bare KeyError('nosuch') said neither)."""

    def __missing__(self, name):
        raise _no_column(name, [k for k in self if k != "t"])


class Results:
    """Recorded output of a run: ``res.t``, ``res["cylinder.x"]``, ``res.units["cylinder.p_a"]``.

    ``res.names`` (or ``res.keys()``, or ``for name in res``) are the recorded columns: the
    states, then the signals; ``"t"`` (the time, s) is the index, always there.
    ``res.provenance`` says what the run was (osom version, date, every parameter of the
    case, solver settings, seed, platform; :mod:`osom.provenance`), and goes with the
    records into :meth:`to_csv`, :meth:`to_netcdf`, :meth:`to_xarray` and
    :meth:`to_dataframe`."""

    def __init__(self, records, state_names, state_units, signal_names, signal_units,
                 case: str = "", wall_time: float = float("nan"), stats: dict | None = None,
                 provenance: dict | None = None):
        self.data = np.asarray(records)
        self.names = tuple(state_names) + tuple(signal_names)
        self.state_names = tuple(state_names)
        self.units = _Units(zip(self.names, tuple(state_units) + tuple(signal_units)))
        self.units["t"] = "s"
        self._index = {n: i + 1 for i, n in enumerate(self.names)}
        self.case = case
        self.wall_time = wall_time
        self.stats = stats or {}
        self.provenance = dict(provenance or {})

    @property
    def t(self) -> np.ndarray:
        """The output times (s), the table's first column."""
        return self.data[:, 0]

    @property
    def states(self) -> np.ndarray:
        """States as rows (len(t) x nstate)."""
        return self.data[:, 1:1 + len(self.state_names)]

    def __len__(self) -> int:
        return self.data.shape[0]

    def keys(self) -> tuple:
        """The recorded names (states, then signals), as ``res.names``; ``"t"`` is the index.
        With ``res[name]`` this makes ``dict(res)`` a name -> array mapping."""
        return self.names

    def __iter__(self):
        """Iterate over the recorded names: ``for name in res: res[name]``."""
        return iter(self.names)

    def __contains__(self, name) -> bool:
        return name in self._index or name == "t"

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        try:
            return self.data[:, self._index[name]]
        except (KeyError, TypeError):           # TypeError: a list of names (unhashable)
            raise _no_column(name, self.names) from None

    def at(self, name: str, t: float) -> float:
        """Value of a signal at time t (linear interpolation between the rows); ValueError for
        a t outside the recorded times (no value there: np.interp would hold the end's)."""
        y = self[name]
        t = _real("t", t)
        if not len(self) or not self.t[0] <= t <= self.t[-1]:
            span = f"[{self.t[0]:g}, {self.t[-1]:g}] s" if len(self) else "no time (no rows)"
            raise ValueError(f"t = {t!r} s is out of range: allowed the recorded times {span}")
        return float(np.interp(t, self.t, y))

    def window(self, name: str, t0: float, t1: float) -> np.ndarray:
        """The values of signal ``name`` at the output times t0 <= t <= t1 (s; t1 may be inf);
        ValueError for t0 > t1 or a NaN bound (a window that cannot hold a time)."""
        t0, t1 = _real("t0", t0), _real("t1", t1)
        if not t0 <= t1:
            raise ValueError(f"t0 = {t0!r} s, t1 = {t1!r} s is out of range: allowed t0 <= t1 (s)")
        m = (self.t >= t0) & (self.t <= t1)
        return self[name][m]

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second of the run (inf for a run of no time)."""
        span = self.t[-1] - self.t[0] if len(self) else 0.0
        return span / self.wall_time if self.wall_time > 0 else float("inf")

    # -- tables -------------------------------------------------------------------------
    def to_dataframe(self):
        """A pandas DataFrame indexed by time; units in ``df.attrs['units']``, the run's
        provenance in ``df.attrs['provenance']``."""
        import pandas as pd
        df = pd.DataFrame(self.data[:, 1:], columns=list(self.names), index=pd.Index(self.t, name="t"))
        df.attrs["units"] = dict(self.units)
        df.attrs["case"] = self.case
        df.attrs["provenance"] = self.provenance
        return df

    def to_xarray(self):
        """An xarray Dataset with one variable per signal, units as attributes.

        Its attributes are the run's provenance, ready for netCDF: ``provenance`` (all of it,
        as JSON, exact: ``osom.Case.from_provenance`` reads it) and the same flattened for
        the eye, one attribute per item (``osom_version``, ``date``, ``solver.rtol``,
        ``platform.cpu``, ``parameters.<dotted name>``, ...; numbers as numbers, anything
        else as its JSON text)."""
        import xarray as xr
        attrs = {"case": self.case}
        if self.provenance:
            attrs.update(_flat_attrs(self.provenance))
            attrs["provenance"] = json.dumps(self.provenance)
        ds = xr.Dataset(
            {n: ("t", self.data[:, i + 1], {"units": self.units[n]}) for i, n in enumerate(self.names)},
            coords={"t": ("t", self.t, {"units": "s"})},
            attrs=attrs,
        )
        return ds

    def to_netcdf(self, path) -> Path:
        """Write :meth:`to_xarray` to a netCDF file (xarray's default engine: netCDF4 or
        h5netcdf when installed, else SciPy's netCDF 3).  The file is written beside
        ``path`` and renamed over it, so an interrupted write never leaves a torn file.
        Read it with ``xarray.open_dataset(path)``; returns the path."""
        return atomic_write(path, self.to_xarray().to_netcdf)

    def _csv_head(self) -> str:
        """The CSV's head: the comment lines, the row of names and the row of units (to_csv's;
        a live session's recording streams its rows after it, csrc/core/live.c)."""
        head = io.StringIO()
        head.write(f"# {_CSV_README}\n")
        meta = {"case": self.case, "states": len(self.state_names), "wall_time": self.wall_time}
        prov = dict(self.provenance)
        params = prov.pop("parameters", {})
        for key, value in meta.items():
            head.write(f"# {key}: {json.dumps(value)}\n")
        for key, value in prov.items():
            head.write(f"# provenance.{key}: {json.dumps(value)}\n")
        for key, value in params.items():
            head.write(f"# parameters.{key}: {json.dumps(value)}\n")
        w = csv.writer(head, lineterminator="\n")
        w.writerow(("t",) + self.names)
        w.writerow(tuple(self.units[n] for n in ("t",) + self.names))
        return head.getvalue()

    def to_csv(self, path) -> Path:
        """Write the records as CSV: ``#`` comment lines with the provenance (one item per
        line, ``# key: JSON``; the parameters one per line), a row of names (``t`` first), a
        row of units, then the rows, every number with 17 significant digits (it reads back
        bit for bit).  Written beside ``path`` and renamed over it (an interrupted write
        leaves no torn file).  Read it with :meth:`from_csv`, or with pandas:
        ``pandas.read_csv(path, comment="#", header=[0, 1], index_col=0)``.  Returns the path."""
        path = Path(path)
        head = self._csv_head()
        row = ",".join(["%.17g"] * self.data.shape[1]) + "\n"

        def write(tmp):
            with open(tmp, "w", newline="") as f:
                f.write(head)
                f.writelines(row % tuple(r) for r in self.data.tolist())
        return atomic_write(path, write)

    @classmethod
    def from_csv(cls, path) -> "Results":
        """Read a CSV written by :meth:`to_csv` (``osom run``'s ``CASE.csv``, a live session's
        recording): the records bit for bit, names, units, which columns are states, and the
        provenance.  A last row without its newline (torn by a killed writer) is left out."""
        path = Path(path)
        try:
            return cls._from_csv(path)
        except UnicodeDecodeError as e:
            raise ValueError(f"{path}: not a CSV of text written by osom.Results.to_csv ({e})") from None

    @classmethod
    def _from_csv(cls, path: Path) -> "Results":
        meta, prov, params = {}, {}, {}
        with open(path, newline="") as f:
            line = f.readline()
            while line.startswith("#"):
                key, sep, value = line[1:].strip().partition(": ")
                if sep and _CSV_KEY.match(key):
                    try:
                        v = json.loads(value)
                    except ValueError:
                        raise ValueError(f"{path}: the comment line {line.strip()!r} is not 'key: JSON'") from None
                    if key.startswith("provenance."):
                        prov[key[11:]] = v
                    elif key.startswith("parameters."):
                        params[key[11:]] = v
                    else:
                        meta[key] = v
                line = f.readline()
            rows = csv.reader([line, f.readline()])
            names, units = next(rows), next(rows)
            if not names or names[0] != "t" or len(units) != len(names):
                raise ValueError(f"{path}: expected a row of names starting with 't' and a row of as many units "
                                 "after the comments (a CSV written by osom.Results.to_csv)")
            body = f.read()
        # a row not ended by its newline is one a killed writer tore (a live session's
        # recording streams its rows): the whole rows before it are the file
        if body and not body.endswith("\n"):
            body = body[:body.rfind("\n") + 1]
        try:
            data = (np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2, dtype=float) if body.strip()
                    else np.empty((0, len(names))))
        except ValueError as e:                 # a row of other length, a word among the numbers
            raise ValueError(f"{path}: {e}") from None
        if data.shape[1] != len(names):
            raise ValueError(f"{path}: {data.shape[1]} values in a row but {len(names)} names")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"{path}: the columns {', '.join(map(repr, twice))} are named twice (res[name] would "
                             "pick one of them)")
        t = data[:, 0]
        bad = np.flatnonzero(~np.isfinite(t) | np.r_[False, t[1:] < t[:-1]]) if t.size else ()
        if len(bad):
            raise ValueError(f"{path}: the time column t must be finite and not decrease (a run's rows in their "
                             f"order), but row {bad[0] + 1} after the units has t = {float(t[bad[0]])!r}")
        ns = meta.get("states", 0)
        if isinstance(ns, bool) or not isinstance(ns, int) or not 0 <= ns < len(names):
            raise ValueError(f"{path}: '# states: {json.dumps(ns)}' is out of range: allowed a whole number in "
                             f"[0, {len(names) - 1}], how many of the columns after t are states")
        names, units = names[1:], units[1:]
        if params:
            prov["parameters"] = params
        wall = meta.get("wall_time", float("nan"))
        if isinstance(wall, bool) or not isinstance(wall, (int, float)):
            raise ValueError(f"{path}: '# wall_time: {json.dumps(wall)}' is not a number of seconds")
        return cls(data, names[:ns], units[:ns], names[ns:], units[ns:], case=meta.get("case", ""),
                   wall_time=float(wall), provenance=prov)

    def __repr__(self) -> str:
        if len(self) == 0:
            return f"<osom.Results case={self.case!r} empty>"
        return (f"<osom.Results case={self.case!r} t={self.t[0]:g}..{self.t[-1]:g} s, "
                f"{len(self)} rows, {len(self.names)} signals>")


def _flat_attrs(prov: dict, prefix: str = "") -> dict:
    """The provenance flattened to netCDF-safe attributes: nested keys joined by '.',
    numbers as numbers (an int beyond 32 bits, which netCDF 3 cannot hold, as text), lists
    of numbers as arrays, anything else (text, None, booleans, empty or mixed lists) as
    its JSON text."""
    out = {}
    for key, v in prov.items():
        name = f"{prefix}{key}"
        if isinstance(v, dict):
            out.update(_flat_attrs(v, name + "."))
        elif isinstance(v, str):
            out[name] = v
        elif isinstance(v, float) or (isinstance(v, int) and not isinstance(v, bool) and -2**31 <= v < 2**31):
            out[name] = v
        elif (isinstance(v, list) and v and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                for x in v)):
            out[name] = np.asarray(v, dtype=float)
        else:
            out[name] = json.dumps(v)
    return out
