"""Results of a run: time, states and signals by name, with units."""
from __future__ import annotations

import numpy as np

__all__ = ["Results"]


class Results:
    """Recorded output.  ``res.t``, ``res["cylinder.x"]``, ``res.units["cylinder.p_a"]``."""

    def __init__(self, records, state_names, state_units, signal_names, signal_units,
                 case: str = "", wall_time: float = float("nan"), stats: dict | None = None):
        self.data = np.asarray(records)
        self.names = tuple(state_names) + tuple(signal_names)
        self.state_names = tuple(state_names)
        self.units = dict(zip(self.names, tuple(state_units) + tuple(signal_units)))
        self.units["t"] = "s"
        self._index = {n: i + 1 for i, n in enumerate(self.names)}
        self.case = case
        self.wall_time = wall_time
        self.stats = stats or {}

    @property
    def t(self) -> np.ndarray:
        return self.data[:, 0]

    @property
    def states(self) -> np.ndarray:
        """States as rows (len(t) x nstate)."""
        return self.data[:, 1:1 + len(self.state_names)]

    def __len__(self) -> int:
        return self.data.shape[0]

    def __contains__(self, name) -> bool:
        return name in self._index or name == "t"

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            import difflib
            close = difflib.get_close_matches(name, self.names, n=3, cutoff=0.5)
            hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
            raise KeyError(f"no signal {name!r} in the results{hint}") from None

    def at(self, name: str, t: float) -> float:
        """Value of a signal at time t (linear interpolation)."""
        return float(np.interp(t, self.t, self[name]))

    def window(self, name: str, t0: float, t1: float) -> np.ndarray:
        m = (self.t >= t0) & (self.t <= t1)
        return self[name][m]

    @property
    def realtime_factor(self) -> float:
        span = self.t[-1] - self.t[0] if len(self) else 0.0
        return span / self.wall_time if self.wall_time > 0 else float("inf")

    def to_dataframe(self):
        """A pandas DataFrame indexed by time; units in ``df.attrs['units']``."""
        import pandas as pd
        df = pd.DataFrame(self.data[:, 1:], columns=list(self.names), index=pd.Index(self.t, name="t"))
        df.attrs["units"] = dict(self.units)
        df.attrs["case"] = self.case
        return df

    def to_xarray(self):
        """An xarray Dataset with one variable per signal, units as attributes."""
        import xarray as xr
        ds = xr.Dataset(
            {n: ("t", self.data[:, i + 1], {"units": self.units[n]}) for i, n in enumerate(self.names)},
            coords={"t": ("t", self.t, {"units": "s"})},
            attrs={"case": self.case},
        )
        return ds

    def __repr__(self) -> str:
        if len(self) == 0:
            return f"<osom.Results case={self.case!r} empty>"
        return (f"<osom.Results case={self.case!r} t={self.t[0]:g}..{self.t[-1]:g} s, "
                f"{len(self)} rows, {len(self.names)} signals>")
