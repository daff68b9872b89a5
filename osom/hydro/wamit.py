"""WAMIT output files (``.1``, ``.3``, ``.hst``) to and from :class:`VesselHydro`.

WAMIT's numeric output files (WAMIT User Manual, Version 7.4, Chapter 5 "Output files":
Section 5.2 for the ``.1`` and ``.3`` files, Section 5.6 for ``.hst``; the definitions of
Chapter 3, Sections 3.1-3.3) are non-dimensional with the length ULEN = L, the density rho
and gravity g:

* ``.1``: lines ``PER I J Abar [Bbar]``, with Abar_ij = A_ij / (rho L^k) and
  Bbar_ij = B_ij / (rho L^k omega), k = 3 for i, j <= 3, 5 for i, j >= 4, 4 otherwise;
  PER the period in s, PER = -1 the infinite period (omega = 0: no B) and PER = 0 the zero
  period (omega = inf: A_inf).
* ``.3``: lines ``PER BETA I |Xbar| phase Re(Xbar) Im(Xbar)``, BETA the heading in degrees,
  Xbar_i = X_i / (rho g A L^m) per wave amplitude A, m = 2 for i <= 3, 3 for i >= 4.
* ``.hst``: lines ``I J Cbar``, Cbar_ij = C_ij / (rho g L^k), k = 2 for i, j <= 3, 4 for
  i, j >= 4, 3 otherwise.

WAMIT's axes are x forward, y port, z up, its time factor exp(+i omega t) and BETA the
direction the waves travel towards, from x towards y (port); so to osom's frame: T = diag(1,
-1, -1, 1, -1, -1) (T M T, T X), heading = -BETA, and no conjugate.  Missing (i, j) lines are
zeros (WAMIT omits the zero couplings of a symmetric body); as these are zero by the body's
symmetry, they are the same at every period: a period (of a ``.1`` file) or a period and
heading (of a ``.3`` file) without a line the others hold (and, in ``.1``, the PER = 0 block
holds) is a file cut short, refused naming the file, the period and what is missing.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .._files import atomic_write

from .database import VesselHydro, capytaine_to_osom, wrap_heading

__all__ = ["read_wamit", "write_wamit", "length_power"]


def length_power(i: int, j: int | None = None, kind: str = "radiation") -> int:
    """WAMIT's length exponent for mode i (and j), 0-based: ``radiation`` (A, B) 3 + (i >= 3) +
    (j >= 3); ``hydrostatics`` 2 + (i >= 3) + (j >= 3); ``excitation`` 2 + (i >= 3)."""
    r = int(i >= 3) + (0 if j is None else int(j >= 3))
    return {"radiation": 3, "hydrostatics": 2, "excitation": 2}[kind] + r


def _rows(path, ncol_min, name):
    """The rows of numbers of a WAMIT output file: ValueError naming the file and the line for
    a line that is not (at least ``ncol_min``) finite numbers, and for a file that is not text."""
    rows = []
    with open(path) as f:
        try:
            lines = list(f)
        except UnicodeDecodeError as e:
            raise ValueError(f"read_wamit: {path}: not a WAMIT {name} file of text ({e})") from None
    for n, line in enumerate(lines, 1):
        s = line.split()
        if not s:
            continue
        try:
            rows.append([float(x) for x in s])
        except ValueError:
            raise ValueError(f"read_wamit: {path}:{n}: not a {name} line of numbers: {line.strip()!r}") from None
        if len(rows[-1]) < ncol_min:
            raise ValueError(f"read_wamit: {path}:{n}: {len(rows[-1])} columns, a {name} line has >= {ncol_min}")
        if not all(math.isfinite(x) for x in rows[-1]):
            raise ValueError(f"read_wamit: {path}:{n}: a {name} line of finite numbers holds nan or inf: "
                             f"{line.strip()!r}")
    if not rows:
        raise ValueError(f"read_wamit: {path} has no data")
    return rows


def _shown_pairs(pairs):
    return ", ".join(f"({i + 1}, {j + 1})" for i, j in sorted(pairs))


def _others(pairs, missing):
    """Which blocks of a ``.1`` file hold the ``missing`` (i, j) pairs, for a message."""
    per = sorted(p for p, got in pairs.items() if missing & got)
    return "the PER = 0 lines" if per == [0.0] else f"{len(per)} other blocks of the file"


def _mode(v, path):
    i = int(v) - 1
    if not (0 <= i < 6 and v == i + 1):
        raise ValueError(f"read_wamit: {path}: mode index {v}; allowed 1..6 (one rigid body)")
    return i


def read_wamit(base, *, rho: float = 1025.0, g: float = 9.81, ulen: float = 1.0, depth: float = math.inf,
               ref_point=(0.0, 0.0, 0.0)) -> VesselHydro:
    """Read ``base.1``, ``base.3`` and ``base.hst`` (``base`` is the path without the suffix)
    into a :class:`VesselHydro` in osom's frame, dimensional with ``rho`` (kg/m^3), ``g``
    (m/s^2) and WAMIT's length ``ulen`` (m; ULEN of the run's ``.cfg``, 1 by default).

    The ``.1`` file must hold PER = 0 (A_inf); its frequencies must equal the ``.3`` file's.
    ``ref_point`` (osom's body frame) is the origin WAMIT's results are about (its body
    coordinates' origin); ``depth`` the water depth (WAMIT's ``.pot``; inf: deep)."""
    from ..params import _real
    base = str(base)
    for v, name in ((rho, "rho"), (g, "g"), (ulen, "ulen")):
        v = _real(f"read_wamit: {name}", v)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"read_wamit: {name} = {v}; allowed: > 0")
    paths = {ext: base + ext for ext in (".1", ".3", ".hst")}
    for p in paths.values():
        if not os.path.isfile(p):
            raise ValueError(f"read_wamit: no file {p!r}")
    L = float(ulen)
    # .1
    a_inf = np.zeros((6, 6))
    seen_inf = False
    A, B = {}, {}
    pairs = {}                                        # period -> the (i, j) its lines hold
    for r in _rows(paths[".1"], 4, ".1"):
        per, i, j = r[0], _mode(r[1], paths[".1"]), _mode(r[2], paths[".1"])
        scale = rho * L ** length_power(i, j)
        if per >= 0:
            pairs.setdefault(per, set()).add((i, j))
        if per == 0.0:
            a_inf[i, j] = r[3] * scale
            seen_inf = True
        elif per < 0:
            continue                                  # -1: zero frequency, not tabulated
        else:
            if len(r) < 5:
                raise ValueError(f"read_wamit: {paths['.1']}: PER {per} has no damping column")
            w = 2 * math.pi / per
            A.setdefault(w, np.zeros((6, 6)))[i, j] = r[3] * scale
            B.setdefault(w, np.zeros((6, 6)))[i, j] = r[4] * scale * w
    if not seen_inf:
        raise ValueError(f"read_wamit: {paths['.1']} has no PER = 0 lines (the infinite-frequency added mass)")
    omega = np.array(sorted(A))
    held = set().union(*pairs.values())
    for per, got in pairs.items():
        if per > 0 and got != held:
            raise ValueError(f"read_wamit: {paths['.1']}: period {per:g} s has no lines for (I, J) = "
                             f"{_shown_pairs(held - got)}, which {_others(pairs, held - got)} hold (WAMIT writes "
                             "the same couplings at every period): the file is cut short or edited")
    # .3
    X, betas = {}, set()
    modes = {}                                        # (period, heading) -> the modes its lines hold
    for r in _rows(paths[".3"], 7, ".3"):
        per, beta, i = r[0], r[1], _mode(r[2], paths[".3"])
        if per <= 0:
            continue
        modes.setdefault((per, beta), set()).add(i)
        w = 2 * math.pi / per
        X.setdefault((round(w, 12), beta), np.zeros(6, complex))[i] = complex(r[5], r[6]) * rho * g * L ** length_power(i, kind="excitation")
        betas.add(beta)
    betas = sorted(betas)
    w3 = sorted({k[0] for k in X})
    if len(w3) != len(omega) or not np.allclose(w3, omega, rtol=1e-6):
        raise ValueError(f"read_wamit: {paths['.3']} has other frequencies than {paths['.1']}")
    for b in betas:
        held = set().union(*(m for (per, bb), m in modes.items() if bb == b))
        for (per, bb), got in modes.items():
            if bb == b and got != held:
                raise ValueError(f"read_wamit: {paths['.3']}: period {per:g} s, heading {b:g} deg has no lines "
                                 f"for I = {', '.join(str(i + 1) for i in sorted(held - got))}, which the "
                                 "heading's other periods hold (WAMIT writes the same modes at every period): "
                                 "the file is cut short or edited")
    Xa = np.zeros((len(betas), len(omega), 6), complex)
    for bi, b in enumerate(betas):
        for wi, w in enumerate(w3):
            if (w, b) not in X:
                raise ValueError(f"read_wamit: {paths['.3']}: no lines for period {2 * math.pi / w:g} s, heading {b:g} deg")
            Xa[bi, wi] = X[(w, b)]
    # .hst
    C = np.zeros((6, 6))
    for r in _rows(paths[".hst"], 3, ".hst"):
        i, j = _mode(r[0], paths[".hst"]), _mode(r[1], paths[".hst"])
        C[i, j] = r[2] * rho * g * L ** length_power(i, j, "hydrostatics")
    beta = wrap_heading(np.radians(betas))
    if len(np.unique(beta)) != len(beta):
        raise ValueError(f"read_wamit: {paths['.3']}: two headings are the same direction ({betas} deg)")
    # WAMIT is exp(+i w t) already: conjugate once here so that the one conversion (which
    # conjugates, for Capytaine's exp(-i w t)) leaves the phases as WAMIT wrote them
    Am = np.array([A[w] for w in omega])
    Bm = np.array([B[w] for w in omega])
    h, Xo, Ao, Bo, Ainf, Co, _ = capytaine_to_osom(beta, np.conj(Xa), Am, Bm, a_inf, C)
    return VesselHydro(omega=omega, heading=h, excitation=Xo, added_mass=Ao, radiation_damping=Bo,
                       added_mass_inf=Ainf, hydrostatic_stiffness=Co, ref_point=ref_point, rho=rho, g=g,
                       depth=depth, attrs={"source": "wamit", "files": [str(Path(p)) for p in paths.values()],
                                           "ulen": L})


def write_wamit(db: VesselHydro, base, *, ulen: float = 1.0) -> list:
    """Write ``db`` as WAMIT's ``base.1``, ``base.3``, ``base.hst`` (the formats and
    non-dimensionalisation of the module docstring, length ``ulen``), every coefficient with
    17 significant digits (they read back bit for bit up to the scaling's rounding); the
    periods in descending order as WAMIT writes them, headings in degrees in [-180, 180).
    Each file is written beside its path and renamed over it.  Returns the paths."""
    L = float(ulen)
    rho, g = db.rho, db.g
    beta, X, A, B, Ainf, C, _ = capytaine_to_osom(db.heading, db.excitation, db.added_mass,
                                                  db.radiation_damping, db.added_mass_inf,
                                                  db.hydrostatic_stiffness)
    X = np.conj(X)                                   # back to exp(+i w t), as WAMIT
    order = range(len(db.omega))                     # ascending omega: descending period
    lines1 = [f"{0.0: .17E} {i + 1:5d} {j + 1:5d} {Ainf[i, j] / (rho * L ** length_power(i, j)): .17E}\n"
              for i in range(6) for j in range(6)]
    lines3 = []
    for k in order:
        w = db.omega[k]
        per = 2 * math.pi / w
        for i in range(6):
            for j in range(6):
                s = rho * L ** length_power(i, j)
                lines1.append(f"{per: .17E} {i + 1:5d} {j + 1:5d} {A[k, i, j] / s: .17E} {B[k, i, j] / (s * w): .17E}\n")
        for bi in range(len(beta)):
            for i in range(6):
                x = X[bi, k, i] / (rho * g * L ** length_power(i, kind="excitation"))
                lines3.append(f"{per: .17E} {math.degrees(beta[bi]): .17E} {i + 1:5d} {abs(x): .17E} "
                              f"{math.degrees(np.angle(x)): .17E} {x.real: .17E} {x.imag: .17E}\n")
    linesh = [f"{i + 1:5d} {j + 1:5d} {C[i, j] / (rho * g * L ** length_power(i, j, 'hydrostatics')): .17E}\n"
              for i in range(6) for j in range(6)]
    out = []
    for ext, lines in ((".1", lines1), (".3", lines3), (".hst", linesh)):
        path = Path(str(base) + ext)
        out.append(atomic_write(path, lambda tmp, text="".join(lines): tmp.write_text(text)))
    return out
