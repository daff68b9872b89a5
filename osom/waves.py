"""Irregular seas: JONSWAP / Pierson-Moskowitz spectra, their discretisation
into linear wave components, directional spreading, dispersion, and the
surface elevation and dynamic pressure of the sea (all computed in C,
``csrc/marine/waves.c``; conventions in ``csrc/marine/waves.h``).

Frames follow DESIGN.md (NED): x north, y east, z down, z = 0 the mean
surface.  A component travels *towards* its direction theta, measured from
north (x) towards east (y)::

    eta(x, y, t) = sum a_i cos(w_i t - k_i (x cos th_i + y sin th_i) + phi_i)       (m, up)
    p(x, y, z, t) = rho g sum a_i f_i(z) cos(same)                                (Pa, dynamic)

with f(z) = exp(-k z) in deep water and cosh(k (h - z)) / cosh(k h) at depth h;
z < 0 is evaluated at z = 0 and z > h at the bed.  So p(z = 0) = rho g eta.

>>> sea = Sea(hs=2.0, tp=8.0, nw=200, seed=1)
>>> eta = sea.elevation(0.0, 0.0, np.arange(0, 600, 0.5))
>>> p = sea.pressure(10.0, 0.0, 5.0, 0.0)
"""
from __future__ import annotations

import math
import operator
import warnings
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from . import _core

__all__ = ["WaveWarning", "Sea", "jonswap", "pierson_moskowitz", "spectrum_m0", "wave_number",
           "spreading", "G", "GAMMA_MAX"]

G = 9.81                 # m/s^2, the wave model's gravity (= the C core's OSOM_WAVE_G)
GAMMA_MAX = 20.0         # upper end of the accepted JONSWAP gamma (A_g > 0 needs gamma < 32.6)
_SPREAD_MAX = 1000.0
_PERIODS = (1e-3, 1e5)   # s, the periods a sea's band may span: capillary ripples (0.1 s) to beyond tides
#: rad: a wave heading within one turn either way (a larger value is probably in degrees: 180
#: taken as radians is 28.6 turns); the case factories' angles hold the same range
HEADING_RANGE = (-2 * math.pi, 2 * math.pi)
_DISCRETISATIONS = ("equal", "equal_energy", "nodes")
_SPREADINGS = (None, "cos2s", "cosn")


class WaveWarning(UserWarning):
    """The wave components do not represent their spectrum (m0 off by more than 5 %), or some
    are shorter than two of a vessel's bottom panels (they alias on the panel grid; warned
    when a Case with that sea and vessel is built)."""


# ---- argument checks (ValueError naming the parameter and its allowed range) ------------

def _number(name: str, v: Any, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
            hi_open: bool = False, unit: str = "") -> float:
    if isinstance(v, (bool, np.bool_, str, bytes)):        # float() takes them: True as 1 m, "2" as 2
        raise ValueError(f"{name} must be a number, not {type(v).__name__} ({v!r})")
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, not {type(v).__name__}") from None
    except OverflowError:                                  # an int beyond the floats
        x = math.inf if v > 0 else -math.inf
    ok = not math.isnan(x) and (x > lo if lo_open else x >= lo) and (x < hi if hi_open else x <= hi)
    if not ok:
        lb, rb = ("(" if lo_open else "["), (")" if hi_open else "]")
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} = {x!r} is out of range: allowed {lb}{lo:g}, {hi:g}{rb}{u}")
    return x


def _distinct_directions(name: str, rad) -> None:
    """Refuse two values of ``rad`` (angles, rad) that are one direction modulo 2 pi (0 and 2 pi,
    -pi and pi): a table or a study with both counts that direction twice."""
    way = np.round(np.mod(np.asarray(rad, dtype=float).ravel(), 2 * math.pi), 12) % round(2 * math.pi, 12)
    if len(set(way.tolist())) != way.size:
        raise ValueError(f"{name} has two values of one direction (rad, modulo 2 pi): {np.asarray(rad).tolist()}")


def _integer(name: str, v: Any, lo: int, hi: int) -> int:
    if isinstance(v, bool):
        raise ValueError(f"{name} must be an integer, not bool")
    try:
        i = operator.index(v)
    except TypeError:
        raise ValueError(f"{name} = {v!r} must be an integer in [{lo}, {hi}]") from None
    if not lo <= i <= hi:
        raise ValueError(f"{name} = {i} is out of range: allowed [{lo}, {hi}]")
    return i


def _spectrum_args(hs, tp, gamma):
    return (_number("hs", hs, 0, math.inf, lo_open=True, hi_open=True, unit="m"),
            _number("tp", tp, 0, math.inf, lo_open=True, hi_open=True, unit="s"),
            _number("gamma", gamma, 1, GAMMA_MAX))


def _out(a: np.ndarray):
    return float(a) if a.ndim == 0 else a


# ---- spectra, dispersion, spreading -----------------------------------------------------

def jonswap(omega, hs: float, tp: float, gamma: float = 3.3):
    """JONSWAP spectrum S(omega) (m^2 s/rad), DNV-RP-C205 form, vectorised over omega (rad/s >= 0).

    S = A_g (5/16) Hs^2 wp^4 w^-5 exp(-1.25 (w/wp)^-4) gamma^exp(-(w - wp)^2 / (2 s^2 wp^2)),
    A_g = 1 - 0.287 ln(gamma), s = 0.07 (w <= wp) or 0.09, wp = 2 pi / Tp; gamma = 1 is
    Pierson-Moskowitz.  The A_g normalisation keeps Hs = 4 sqrt(m0) within 0.13 % for
    gamma in [1, 5] (0.9 % at 7; gamma is accepted up to 20).
    """
    hs, tp, gamma = _spectrum_args(hs, tp, gamma)
    return _out(_core.jonswap(np.asarray(omega, dtype=float), hs, tp, gamma))


def pierson_moskowitz(omega, hs: float, tp: float):
    """Pierson-Moskowitz spectrum: JONSWAP with gamma = 1."""
    return jonswap(omega, hs, tp, 1.0)


def spectrum_m0(hs: float, tp: float, gamma: float = 3.3, omega_lo: float = 0.0,
                omega_hi: float | None = None, order: int = 0) -> float:
    """Spectral moment int_{omega_lo}^{omega_hi} w^order S(w) dw of a JONSWAP spectrum.

    The default band is [0, 50 wp], which holds all but 3e-7 of m0.  Hs = 4 sqrt(m0).
    """
    hs, tp, gamma = _spectrum_args(hs, tp, gamma)
    wp = 2 * math.pi / tp
    lo = _number("omega_lo", omega_lo, 0, math.inf, hi_open=True, unit="rad/s")
    hi = 50 * wp if omega_hi is None else _number("omega_hi", omega_hi, lo, math.inf, lo_open=True,
                                                   hi_open=True, unit="rad/s")
    return _core.spectrum_moment(("jonswap", hs, tp, gamma), lo, hi, _integer("order", order, 0, 4))


def wave_number(omega, depth: float | None = None):
    """Wave number k (rad/m): deep water k = w^2/g, or the root of w^2 = g k tanh(k h)."""
    h = math.inf if depth is None else _number("depth", depth, 0, math.inf, lo_open=True, unit="m")
    return _out(_core.wave_number(np.asarray(omega, dtype=float), h, G))


def spreading(kind: str, theta, param: float, heading: float = 0.0):
    """Directional spreading D(theta) (1/rad), normalised to integrate to 1.

    kind 'cos2s': D ~ cos^(2s)((theta - heading)/2) over [-pi, pi], param = s;
    kind 'cosn':  D ~ cos^n(theta - heading) for |theta - heading| < pi/2, param = n.
    """
    if kind not in ("cos2s", "cosn"):
        raise ValueError(f"spreading = {kind!r} is unknown: allowed 'cos2s', 'cosn'")
    p = _number("s" if kind == "cos2s" else "n", param, 0, _SPREAD_MAX, lo_open=True)
    h = _number("heading", heading, *HEADING_RANGE, unit="rad")
    return _out(_core.spreading(kind, p, np.asarray(theta, dtype=float) - h))


# ---- the sea -----------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Sea:
    """An irregular sea: a spectrum (JONSWAP/PM, or a table) cut into linear components.

    hs, tp, gamma     JONSWAP parameters (m, s, -); gamma = 1 is Pierson-Moskowitz.
    nw                frequency components.
    t_up, t_dwn       longest and shortest period of the band (s): w in [2 pi/t_up, 2 pi/t_dwn];
                      default 2.5 tp and tp/5 (the band [0.4 wp, 5 wp] holds 99.7 % of m0 or more).
    seed              seed of osom's generator (phases, random frequencies): same seed, same sea,
                      bit for bit.
    heading           mean direction the waves travel towards (rad, from north towards east).
    spreading         None (long-crested), 'cos2s' (D ~ cos^2s((th - heading)/2), |dth| <= pi)
                      or 'cosn' (D ~ cos^n(th - heading), |dth| < pi/2); s (default 5) or n
                      (default 2) sets its width; nd directions (default 15 when spread, else 1).
    discretisation    'equal': nw bins of equal width dw, a = sqrt(2 S(w) dw), w at the bin centre
                      or (random_frequency) uniform in the bin;
                      'equal_energy': nw bins of equal m0, a = sqrt(2 m0 / nw), w at the bin's
                      energy centroid or (random_frequency) uniform in the bin;
                      'nodes': the public OSOM model's layout, w_i = w_lo + i dw, i = 0..nw-1,
                      dw = (w_hi - w_lo)/(nw - 1), a = sqrt(2 S(w_i) dw) (random_frequency
                      does not apply).  Kept to reproduce that model; it is not accurate.
    depth             water depth (m) for finite-depth dispersion and pressure; None = deep water.

    Building one warns (:class:`WaveWarning`) when the components' m0 = sum a^2/2 differs
    from the spectrum's m0 over the same band by more than 5 %.  Other constructors:
    :meth:`from_spectrum` (a tabulated S(w)) and :meth:`from_components`.
    """

    hs: float | None = None
    tp: float | None = None
    gamma: float = 3.3
    nw: int = 100
    t_up: float | None = None
    t_dwn: float | None = None
    seed: int = 0
    heading: float = 0.0
    spreading: str | None = None
    s: float | None = None
    n: float | None = None
    nd: int | None = None
    discretisation: str = "equal"
    random_frequency: bool = True
    depth: float | None = None
    spectrum_table: tuple | None = field(default=None, repr=False, compare=False)
    _components: dict | None = field(default=None, repr=False, compare=False)

    # -- construction --------------------------------------------------------------------

    def __post_init__(self):
        depth = math.inf if self.depth is None else _number("depth", self.depth, 0, math.inf, lo_open=True,
                                                              unit="m (None = deep water)")
        if self._components is not None:
            c = self._components
            self._set_field(c["omega"], c["amplitude"], c["phase"], c["direction"], depth)
            return
        spec, band = self._spectrum_and_band()
        if self.discretisation not in _DISCRETISATIONS:
            raise ValueError(f"discretisation = {self.discretisation!r} is unknown: allowed "
                             + ", ".join(repr(d) for d in _DISCRETISATIONS))
        if self.spreading not in _SPREADINGS:
            raise ValueError(f"spreading = {self.spreading!r} is unknown: allowed None, 'cos2s', 'cosn'")
        nw = _integer("nw", self.nw, 2 if self.discretisation == "nodes" else 1, 1_000_000)
        if self.spreading is None:
            if self.s is not None or self.n is not None:
                raise ValueError("s and n set the width of a spreading: give spreading='cos2s' or 'cosn' too")
            nd = 1 if self.nd is None else _integer("nd", self.nd, 1, 10_000)
            if nd != 1:
                raise ValueError(f"nd = {nd} directions need spreading='cos2s' or 'cosn' "
                                 "(a long-crested sea has nd = 1)")
            param = 1.0
        else:
            nd = 15 if self.nd is None else _integer("nd", self.nd, 1, 10_000)
            if self.spreading == "cos2s":
                if self.n is not None:
                    raise ValueError("n is the exponent of spreading='cosn'; 'cos2s' takes s")
                param = _number("s", 5.0 if self.s is None else self.s, 0, _SPREAD_MAX, lo_open=True)
            else:
                if self.s is not None:
                    raise ValueError("s is the exponent of spreading='cos2s'; 'cosn' takes n")
                param = _number("n", 2.0 if self.n is None else self.n, 0, _SPREAD_MAX, lo_open=True)
        heading = _number("heading", self.heading, *HEADING_RANGE, unit="rad (one turn either way: a larger value "
                          "is probably in degrees)")
        seed = _integer("seed", self.seed, 0, 2**64 - 1)
        if not isinstance(self.random_frequency, (bool, np.bool_)):
            raise ValueError(f"random_frequency must be True or False, not {self.random_frequency!r}")
        w, a, ph, d = _core.discretise(spec, self.discretisation, nw, band[0], band[1],
                                       bool(self.random_frequency), self.spreading, param, nd, heading, seed)
        self._set_field(w, a, ph, d, depth)
        object.__setattr__(self, "_spec", spec)
        object.__setattr__(self, "_band", band)
        self._check_energy()

    def _spectrum_and_band(self):
        if self.spectrum_table is not None:
            if self.hs is not None or self.tp is not None:
                raise ValueError("give either hs and tp (JONSWAP) or a spectrum table, not both")
            w, S = self.spectrum_table
            spec = ("table", np.asarray(w, dtype=float), np.asarray(S, dtype=float))
            _core.spectrum(spec, 0.0)                     # checks the table
            w_lo, w_hi = float(spec[1][0]), float(spec[1][-1])
        else:
            if self.hs is None or self.tp is None:
                raise ValueError("hs and tp are required (or use Sea.from_spectrum / Sea.from_components)")
            hs, tp, gamma = _spectrum_args(self.hs, self.tp, self.gamma)
            tp = _number("tp", tp, *_PERIODS, unit="s (water waves)")
            spec = ("jonswap", hs, tp, gamma)
            w_lo, w_hi = 2 * math.pi / (2.5 * tp), 2 * math.pi / (tp / 5)
        if self.t_up is not None:
            t_up = _number("t_up", self.t_up, *_PERIODS, unit="s (water waves)")
            w_lo = 2 * math.pi / t_up
        if self.t_dwn is not None:
            t_dwn = _number("t_dwn", self.t_dwn, *_PERIODS, unit="s (water waves)")
            w_hi = 2 * math.pi / t_dwn
        if not w_hi > w_lo:
            t_up = math.inf if w_lo == 0 else 2 * math.pi / w_lo
            raise ValueError(f"t_dwn = {2 * math.pi / w_hi!r} s is out of range: allowed (0, t_up = {t_up!r}) s "
                             "(t_dwn is the band's shortest period, t_up its longest)")
        return spec, (w_lo, w_hi)

    def _set_field(self, w, a, ph, d, depth):
        f = _core.WaveField(w, a, ph, d, depth, G)
        object.__setattr__(self, "_field", f)
        comps = {"omega": np.array(w, dtype=float), "amplitude": np.array(a, dtype=float),
                 "phase": np.array(ph, dtype=float), "direction": np.array(d, dtype=float), "k": f.k}
        for v in comps.values():
            v.flags.writeable = False
        object.__setattr__(self, "_comp", comps)

    def _check_energy(self):
        m0c, m0s = self.m0_components(), self.m0_spectrum()
        if abs(m0c / m0s - 1.0) > 0.05:
            lo, hi = self._band
            warnings.warn(
                f"the {len(self)} wave components carry Hs = {4 * math.sqrt(m0c):.3f} m but the spectrum's Hs "
                f"over the same band [{lo:.4g}, {hi:.4g}] rad/s is {4 * math.sqrt(m0s):.3f} m "
                f"(m0 differs by {100 * (m0c / m0s - 1):+.1f} %, more than 5 %): use more components, "
                "discretisation='equal_energy' or random_frequency=True",
                WaveWarning, stacklevel=4)

    @classmethod
    def from_spectrum(cls, omega_table, S_table, **kw) -> "Sea":
        """A sea from a tabulated spectrum S(omega) (m^2 s/rad), interpolated linearly, 0 outside.

        The band defaults to the table's range; every other Sea argument (nw, t_up, t_dwn,
        seed, spreading, discretisation, ...) applies as usual.
        """
        w = np.array(omega_table, dtype=float).ravel()
        S = np.array(S_table, dtype=float).ravel()
        w.flags.writeable = S.flags.writeable = False
        return cls(spectrum_table=(w, S), **kw)

    @classmethod
    def from_components(cls, omega, amplitude, phase, direction=0.0, depth: float | None = None) -> "Sea":
        """A sea of given components: omega (rad/s), amplitude (m), phase and direction (rad).

        direction (going-to, from north towards east) may be one number for all.
        """
        given = {"omega": omega, "amplitude": amplitude, "phase": phase, "direction": direction}
        for k, v in given.items():       # a 2-D table was flattened into components without a word
            if np.ndim(v) > 1:
                raise ValueError(f"{k} must be a 1-d sequence (one value per component), not an array of shape "
                                 f"{np.shape(v)}")
        w = np.array(omega, dtype=float).ravel()
        bad = np.flatnonzero(~((w > 0) & np.isfinite(w)))
        if bad.size:                     # a zero frequency is a constant level, no wave
            i = int(bad[0])
            raise ValueError(f"omega[{i}] = {w[i]:g} is out of range: allowed (0, inf) rad/s (a wave component "
                             "has a positive, finite frequency)")
        comps = {"omega": w, "amplitude": np.array(amplitude, dtype=float).ravel(),
                 "phase": np.array(phase, dtype=float).ravel(),
                 "direction": np.broadcast_to(np.asarray(direction, dtype=float), w.shape).copy()
                 if np.ndim(direction) == 0 else np.array(direction, dtype=float).ravel()}
        for k, v in comps.items():
            if v.shape != w.shape:
                raise ValueError(f"{k} has {v.size} entries, omega {w.size}: give one per component")
        return cls(depth=depth, _components=comps)

    # equal: the same settings and the same components, bit for bit
    def __eq__(self, other):
        if not isinstance(other, Sea):
            return NotImplemented
        names = [f.name for f in fields(self) if f.compare]
        return (all(getattr(self, k) == getattr(other, k) for k in names)
                and all(np.array_equal(v, other._comp[k]) for k, v in self._comp.items()))

    __hash__ = None

    # pickling: the C field is rebuilt from the components (no new draw, no warning)
    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "_field"}

    def __setstate__(self, state):
        self.__dict__.update(state)
        c = state["_comp"]
        depth = math.inf if state["depth"] is None else float(state["depth"])
        object.__setattr__(self, "_field", _core.WaveField(c["omega"], c["amplitude"], c["phase"],
                                                           c["direction"], depth, G))

    # -- what is in use ------------------------------------------------------------------

    @property
    def components(self) -> dict:
        """The components in use: omega (rad/s), amplitude (m), phase (rad), direction (rad), k (rad/m)."""
        return dict(self._comp)

    def to_dataframe(self):
        """The components as a pandas DataFrame."""
        import pandas as pd
        return pd.DataFrame(self.components)

    def __len__(self) -> int:
        return int(self._comp["omega"].size)

    @property
    def band(self) -> tuple[float, float] | None:
        """The discretised band (w_lo, w_hi) in rad/s (None for from_components)."""
        return getattr(self, "_band", None)

    def spectrum(self, omega):
        """This sea's spectrum S(omega) (m^2 s/rad)."""
        spec = getattr(self, "_spec", None)
        if spec is None:
            raise ValueError("a sea built from components has no spectrum")
        return _out(_core.spectrum(spec, np.asarray(omega, dtype=float)))

    def m0_components(self) -> float:
        """sum a^2 / 2 of the components (m^2): the variance of eta."""
        return self._field.m0()

    def hs_components(self) -> float:
        """4 sqrt(m0) of the components (m)."""
        return 4.0 * math.sqrt(self.m0_components())

    def m0_spectrum(self) -> float | None:
        """m0 of the spectrum over the band (m^2); None for from_components."""
        spec = getattr(self, "_spec", None)
        return None if spec is None else _core.spectrum_moment(spec, *self._band)

    def hs_spectrum(self) -> float | None:
        """4 sqrt(m0) of the spectrum over the band (m); None for from_components."""
        m0 = self.m0_spectrum()
        return None if m0 is None else 4.0 * math.sqrt(m0)

    # -- evaluation (C) -------------------------------------------------------------------

    def elevation(self, x, y, t):
        """Surface elevation eta (m, positive up) at (x, y) (m, NED) and time t (s), broadcast."""
        b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, t)))
        flat = [np.ascontiguousarray(v).ravel() for v in b]
        return _out(self._field.elevation(*flat).reshape(b[0].shape))

    def pressure(self, x, y, z, t, rho: float = 1025.0):
        """Linear dynamic pressure (Pa) at (x, y, z) (m, NED, z down from the mean surface), time t."""
        rho = _number("rho", rho, 0, math.inf, lo_open=True, hi_open=True, unit="kg/m^3")
        b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, z, t)))
        flat = [np.ascontiguousarray(v).ravel() for v in b]
        return _out(self._field.pressure(*flat, rho).reshape(b[0].shape))
