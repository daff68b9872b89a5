"""A BEM vessel database checked and converted to what osom's C model takes.

The C model (``vessel.hydro_model = 1``, csrc/marine/hydro_db.h) is the Cummins equation

    (M_RB + A_inf) nu' + mu + C eta_h = tau_exc + tau_drift + ...,
    mu = rad_C x_r,  x_r' = rad_A x_r + rad_B nu,

with everything about the vessel's own origin o_b in osom's body frame (x forward, y
starboard, z down).  A database (``osom.hydro.VesselHydro``, or any object with its
attributes, or a dict with its keys) is about its ``ref_point``; :func:`to_core` refers it to
o_b (the point the vessel's eta is of) and hands C its arrays.  Fields (the contract of
issue 17): ``omega`` (nw,) rad/s; ``heading`` (nb,) rad, the waves' propagation direction
relative to the body x axis, in [-pi, pi); ``excitation`` (nb, nw, 6) complex, per metre of
amplitude, Re{X a exp(i(w t - k.x + phase))}; ``added_mass`` and ``radiation_damping``
(nw, 6, 6); ``added_mass_inf`` (6, 6); ``hydrostatic_stiffness`` (6, 6); ``rad_A``,
``rad_B``, ``rad_C`` (nr, nr), (nr, 6), (6, nr); ``drift`` (nb, nw, 6) or None; ``ref_point``
(3,) m; ``rho``, ``g``, ``depth`` (inf: deep); ``attrs`` (provenance).

Equilibrium: osom's eta = 0 is the calm-water equilibrium of the vessel (as for the panel
model), so the hydrostatics act as C eta_h with eta_h = (0, 0, D, phi, theta, 0): the heave,
roll and pitch block of C about o_b; the database's C must hold the vessel's own weight terms
for the mass and centre of gravity the case gives the vessel (its ``attrs`` say which).
"""
from __future__ import annotations

import math

import numpy as np

from . import _core

__all__ = ["FIELDS", "check", "load", "radiation_states", "scale_realisation", "summary", "to_core", "wave_number"]

#: field -> (shape with names, dtype kind); shapes use nw, nb, nr
FIELDS = {
    "omega": (("nw",), "f"),
    "heading": (("nb",), "f"),
    "excitation": (("nb", "nw", 6), "c"),
    "added_mass": (("nw", 6, 6), "f"),
    "radiation_damping": (("nw", 6, 6), "f"),
    "added_mass_inf": ((6, 6), "f"),
    "hydrostatic_stiffness": ((6, 6), "f"),
    "rad_A": (("nr", "nr"), "f"),
    "rad_B": (("nr", 6), "f"),
    "rad_C": ((6, "nr"), "f"),
    "drift": (("nb", "nw", 6), "f"),
    "ref_point": ((3,), "f"),
}
_OPTIONAL = {"drift"}
#: the relative asymmetry of A_inf the conversion symmetrises (BEM's are symmetric to a few 1e-3)
ASYM_MAX = 1e-2
#: the largest step between neighbouring headings, across the +-pi wrap too (rad): linear
#: interpolation over a wider step would blend loads of unrelated headings (a half circle
#: of 0..pi would be interpolated through the unknown port side)
GAP_MAX = math.pi / 2
#: the most radiation-memory states the C model takes (csrc/marine/hydro_db.h OSOM_RAD_MAX), read from
#: the C name table: the radiation component's range of its parameter ``states``
RAD_MAX = int(next(p["hi"] for p in _core.component_types()["radiation"]["params"] if p["name"] == "states"))


def _get(db, key):
    if isinstance(db, dict):
        return db.get(key)
    return getattr(db, key, None)


def _array(db, key, dims):
    """The field as an array of the shape its contract gives (dims fills nw, nb, nr)."""
    shape_spec, kind = FIELDS[key]
    v = _get(db, key)
    if v is None:
        if key in _OPTIONAL:
            return None
        raise ValueError(f"hydro_db.{key} is missing: a VesselHydro needs it, shape {_shape_text(shape_spec)}")
    a = np.asarray(v)
    if kind == "f" and np.iscomplexobj(a):
        raise ValueError(f"hydro_db.{key} must be real, got a complex array")
    try:
        a = a.astype(complex if kind == "c" else float)
    except (TypeError, ValueError):
        raise ValueError(f"hydro_db.{key} must be an array of numbers, got {type(v).__name__}") from None
    if a.ndim != len(shape_spec):
        raise ValueError(f"hydro_db.{key} has shape {a.shape}: allowed {_shape_text(shape_spec)}")
    for s, n in zip(shape_spec, a.shape):
        if isinstance(s, str):
            if s not in dims:
                dims[s] = n
            want = dims[s]
        else:
            want = s
        if n != want:
            raise ValueError(f"hydro_db.{key} has shape {a.shape}: allowed {_shape_text(shape_spec, dims)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"hydro_db.{key} holds {int(np.sum(~np.isfinite(a)))} values that are not finite: "
                         "allowed finite numbers")
    return a


def _shape_text(spec, dims=None):
    dims = dims or {}
    return "(" + ", ".join(f"{s}={dims[s]}" if s in dims else str(s) for s in spec) + ")"


def _scalar(db, key, lo, allow_inf=False, unit=""):
    v = _get(db, key)
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"hydro_db.{key} = {v!r} must be a number ({unit})") from None
    if not (x > lo) or (math.isinf(x) and not allow_inf) or math.isnan(x):
        raise ValueError(f"hydro_db.{key} = {x!r} is out of range: allowed ({lo}, {'inf]' if allow_inf else 'inf)'} "
                         f"{unit}")
    return x


def check(db) -> dict:
    """The database's fields as arrays, each checked (shape, finite, ranges, a stable rad_A,
    a positive semi-definite A_inf); ValueError naming the field and what is allowed."""
    if db is None:
        raise ValueError("hydro_db is None: hydro='bem' needs a VesselHydro (or a dict with its fields)")
    dims: dict = {}
    out = {k: _array(db, k, dims) for k in FIELDS}
    w, b = out["omega"], out["heading"]
    if w.size < 1 or not np.all(w > 0) or not np.all(np.diff(w) > 0):
        raise ValueError(f"hydro_db.omega = {w!r}: allowed > 0 and strictly increasing (rad/s)")
    if b.size < 1 or not np.all(b >= -math.pi) or not np.all(b < math.pi) or not np.all(np.diff(b) > 0):
        raise ValueError(f"hydro_db.heading = {b!r}: allowed strictly increasing in [-pi, pi) (rad)")
    gap = float(np.max(np.diff(np.append(b, b[0] + 2 * math.pi))))
    if gap > GAP_MAX:
        raise ValueError(f"hydro_db.heading leaves a gap of {math.degrees(gap):.4g} deg (the C model interpolates "
                         f"periodically between neighbours): allowed headings covering [-pi, pi) at most "
                         f"{math.degrees(GAP_MAX):.4g} deg apart (mirror a half-circle database of a symmetric hull "
                         "first)")
    nr = out["rad_A"].shape[0]
    if nr > RAD_MAX:
        raise ValueError(f"hydro_db.rad_A has {nr} states: allowed at most {RAD_MAX} (csrc/marine/hydro_db.h OSOM_RAD_MAX)")
    if nr:
        ev = np.linalg.eigvals(out["rad_A"])
        if not np.all(ev.real < 0):
            raise ValueError(f"hydro_db.rad_A is not stable: eigenvalue {ev[np.argmax(ev.real)]:.4g} has a real part "
                             ">= 0; allowed all eigenvalues in the open left half-plane")
    A = out["added_mass_inf"]
    big = max(np.max(np.abs(A)), 1e-300)
    asym = np.max(np.abs(A - A.T)) / big
    if asym > ASYM_MAX:
        raise ValueError(f"hydro_db.added_mass_inf is not symmetric (largest |A_ij - A_ji| / max |A| = {asym:.3g}): "
                         f"allowed at most {ASYM_MAX}")
    lam = np.linalg.eigvalsh(0.5 * (A + A.T))
    if lam.min() < -1e-9 * big:
        raise ValueError(f"hydro_db.added_mass_inf is not positive semi-definite (eigenvalue {lam.min():.4g}): "
                         "allowed A_inf with M_RB + A_inf positive definite for every mass")
    out["rho"] = _scalar(db, "rho", 0.0, unit="kg/m^3")
    out["g"] = _scalar(db, "g", 0.0, unit="m/s^2")
    out["depth"] = _scalar(db, "depth", 0.0, allow_inf=True, unit="m (inf: deep water)")
    return out


def wave_number(omega, g, depth):
    """Wave numbers (rad/m) of the linear dispersion relation w^2 = g k tanh(k h) (deep: w^2 / g)."""
    w = np.asarray(omega, float)
    k = w * w / g
    if math.isinf(depth):
        return k
    for _ in range(100):                         # Newton on f(k) = g k tanh(k h) - w^2
        th = np.tanh(k * depth)
        f = g * k * th - w * w
        df = g * th + g * k * depth * (1.0 - th * th)
        k = k - f / df
    return k


def _transfer(r):
    """H with nu_ref = H nu_o for the point r (3,) of {b}: [[I, -S(r)], [0, I]]."""
    S = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    H = np.eye(6)
    H[:3, 3:] = -S
    return H


def to_core(db) -> tuple:
    """The tuple osom._core.Simulator(hydro=...) takes: (omega, heading, exc_re, exc_im, drift or None,
    A_inf, C, rad_A, rad_B, rad_C), checked (:func:`check`) and referred to o_b:
    with H = [[I, -S(r)], [0, I]] (r the ref_point), A, C -> H^T A H, X -> H^T X exp(-i k.r)
    (the phase moves from the reference point to o_b), drift -> H^T D, rad_B -> rad_B H,
    rad_C -> H^T rad_C.  A_inf is symmetrised.  The radiation states are scaled
    (:func:`scale_realisation`) so that in each block of rad_A the rate per unit velocity
    (rad_B) and the acceleration per unit state (rad_C / A_inf) are of one size; the transfer function rad_C (sI - rad_A)^-1 rad_B is the
    same, and the C side gives each state the absolute tolerance of the force it makes."""
    d = check(db)
    r = d["ref_point"]
    H = _transfer(r)
    Ht = H.T
    A = Ht @ d["added_mass_inf"] @ H
    A = 0.5 * (A + A.T)
    C = Ht @ d["hydrostatic_stiffness"] @ H
    k = wave_number(d["omega"], d["g"], d["depth"])
    kr = k[None, :] * (np.cos(d["heading"])[:, None] * r[0] + np.sin(d["heading"])[:, None] * r[1])
    X = np.einsum("ij,bwj->bwi", Ht, d["excitation"]) * np.exp(-1j * kr)[:, :, None]
    drift = None if d["drift"] is None else np.einsum("ij,bwj->bwi", Ht, d["drift"])
    rA, rB, rC = scale_realisation(d["rad_A"], d["rad_B"] @ H, Ht @ d["rad_C"], np.diag(A))
    f = lambda a: np.ascontiguousarray(a, dtype=float)
    return (f(d["omega"]), f(d["heading"]), f(X.real), f(X.imag), None if drift is None else f(drift),
            f(A), f(C), f(rA), f(rB), f(rC))


def _blocks(A) -> np.ndarray:
    """The block of every state: the connected parts of A's nonzero pattern (a fit's 1 x 1
    and 2 x 2 blocks), numbered from 0 by their first state."""
    n = A.shape[0]
    adj = (A != 0) | (A.T != 0)
    blk = np.full(n, -1)
    nb = 0
    for r in range(n):
        if blk[r] >= 0:
            continue
        blk[r], todo = nb, [r]
        while todo:
            q = todo.pop()
            for j in np.flatnonzero(adj[q] & (blk < 0)):
                blk[j] = nb
                todo.append(j)
        nb += 1
    return blk


def scale_realisation(A, B, C, inertia) -> tuple:
    """The state space x' = A x + B nu, mu = C x with its states scaled, z = x / s, one s
    per block of A (its connected part, so A is unchanged), chosen so that the block's rate
    per unit velocity and the acceleration per unit state it makes are of one size:
    max|B| / s = max|C| s / m_i, m_i = ``inertia[i]`` (A_inf's diagonal) of the mode i of the
    block's largest C entry (where m_i is not > 0: max|B| / s = 1).  C (sI - A)^-1 B is
    unchanged (a similarity), the physics too.

    Why: in the Newton matrix I - gamma J a memory state's row holds 1 - gamma A_rr and
    -gamma B_rj, its column -gamma M^-1 C in the accelerations.  With the states in N (the
    old realisation, C's columns of largest entry 1) B was 1e10 on the shipped hull: the
    velocity entries dwarfed the diagonal, the sparse LU's pivot test failed and a quarter of
    the factorisations fell back to a dense LU of every unknown.  With B of order 1 the gain
    moves into the accelerations' rows and their pivots fail instead (3 of 945 in 10 s);
    balanced, both stay of the size gamma sqrt(|B| |C| / m).  Each state's absolute tolerance
    follows its scale (radiation_type.c: that of the force the state makes), so CVODE's error
    test is the same in exact arithmetic."""
    A, B, C = (np.asarray(a, float) for a in (A, B, C))
    if not A.shape[0]:
        return A, B, C
    blk = _blocks(A)
    s = np.ones(A.shape[0])
    for b in range(blk.max() + 1):
        m = blk == b
        bm, cm = np.abs(B[m]).max(), np.abs(C[:, m]).max()
        if bm == 0 or cm == 0:
            continue
        mi = inertia[int(np.argmax(np.abs(C[:, m]).max(axis=1)))]
        s[m] = math.sqrt(bm * mi / cm) if mi > 0 else bm
    return A, B / s[:, None], C * s[None, :]


def radiation_states(db) -> int:
    """How many radiation-memory states the database's state-space model has (its rad_A order)."""
    return int(np.asarray(_get(db, "rad_A")).shape[0])


def load(source):
    """The database ``source`` names: a VesselHydro or a dict as it is, a path (str or
    os.PathLike) read by ``osom.hydro.VesselHydro.from_netcdf``."""
    import os
    if isinstance(source, (str, os.PathLike)):
        try:
            from .hydro import VesselHydro           # osom.hydro: the database module (issue 17)
        except ImportError as e:
            raise ValueError(f"hydro_db = {str(source)!r}: reading a netCDF database needs osom.hydro "
                             f"({e}); pass a VesselHydro or a dict of its fields") from None
        return VesselHydro.from_netcdf(source)
    if source is None:
        raise ValueError("hydro_db is None: hydro='bem' needs a VesselHydro, a dict of its fields or a netCDF path")
    if isinstance(source, dict) and "database" in source and "omega" not in source:
        raise ValueError(f"hydro_db is a run's provenance summary of its database ({source.get('attrs')}), not the "
                         "database: the run was given it as an object, so pass that database (or its netCDF path) "
                         "again, e.g. Case.from_provenance(...) cannot rebuild it")
    return source


def summary(db) -> dict:
    """What a run's provenance records of a database given as an object: its sizes, reference
    point and attrs (provenance; the arrays stay out)."""
    attrs = _get(db, "attrs") or {}
    out = {"database": type(db).__name__, "nw": int(np.size(_get(db, "omega"))),
           "nb": int(np.size(_get(db, "heading"))), "nr": radiation_states(db),
           "ref_point": [float(x) for x in np.ravel(_get(db, "ref_point"))],
           "drift": _get(db, "drift") is not None}
    out["attrs"] = {str(k): (v if isinstance(v, (str, int, float, bool)) or v is None else repr(v))
                    for k, v in dict(attrs).items()}
    return out
