"""Radiation memory: the retardation functions K(t) and their state-space fit.

The Cummins equation's memory term mu(t) = int_0^t K(t - s) nu(s) ds has the retardation
matrix K(t) = (2/pi) int_0^inf B(w) cos(w t) dw (Ogilvie 1964), whose Fourier transform is
K(jw) = B(w) + jw (A(w) - A_inf).

* :func:`retardation_numerical` evaluates K(t) from B(w) by quadrature (the tail handled).
* :func:`fit_radiation` identifies, for every coupled mode pair (i, j), a strictly proper
  rational K_ij(s) = c (sI - A)^-1 b of the lowest order that matches the database's
  K_ij(jw) to a stated error, by **vector fitting** (Gustavsen & Semlyen 1999, "Rational
  approximation of frequency domain responses by vector fitting", IEEE Trans. Power Delivery
  14(3): iterated pole relocation with a fixed denominator basis, then residues by least
  squares).  Unstable poles are reflected into the left half-plane at every relocation
  (stable by construction); on the diagonal Re K_ii(jw) >= 0 is enforced on a dense grid by
  refitting the residues as a quadratic programme (:func:`make_passive`); the passivity of the whole matrix (the
  Hermitian part of the fitted K(jw) positive semi-definite) is checked there and reported.  The pairs' models
  are stacked block-diagonally: x' = rad_A x + rad_B nu, mu = rad_C x.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..params import _check_bool

__all__ = ["retardation_numerical", "vector_fit", "make_passive", "RationalFit", "RadiationFit", "fit_radiation",
           "kernel_frequency", "tail_exponent", "tail_damping"]


def kernel_frequency(omega, added_mass, radiation_damping, added_mass_inf):
    """K(jw) = B(w) + jw (A(w) - A_inf), (nw, 6, 6) complex."""
    w = np.asarray(omega, float)[:, None, None]
    return np.asarray(radiation_damping, float) + 1j * w * (np.asarray(added_mass, float) - added_mass_inf)


#: the power-law tail's reach: B(w) = B_N (w_N / w)^p on w_N .. TAIL_REACH w_N, then B ~ w^-2
TAIL_REACH = 20.0


def tail_exponent(omega, B, *, n_last: int = 4, p_min: float = 2.0, p_max: float = 8.0):
    """The exponent p of the power-law tail B(w) ~ B_N (w_N / w)^p that continues a table above
    its last frequency w_N, per column of ``B`` ((nw, ...)): the least-squares slope of
    log |B| against log w over the last ``n_last`` samples, clipped to [``p_min``, ``p_max``]
    (p_min when those samples change sign or one is zero).  p >= 2 because a state-space
    model's K(jw) = c (jwI - A)^-1 b has Re K ~ w^-2 (relative degree 1): a slower tail is one
    no fit can follow (Perez & Fossen 2008, "Time- vs. frequency-domain identification of
    parametric radiation force models for marine structures at zero speed", MIC 29(1): the
    asymptotic properties of K).  The form is the one used to extrapolate B(w) beyond a
    truncated table (Taghipour, Perez & Moan 2008, "Hybrid frequency-time domain models for
    dynamic response analysis of marine structures", Ocean Engineering 35: a tail beta / w^p
    fitted to the last frequencies)."""
    w = np.asarray(omega, float)[-n_last:]
    Bv = np.asarray(B, float)
    shape = Bv.shape[1:]
    Bl = Bv.reshape(len(omega), -1)[-n_last:]
    p = np.full(Bl.shape[1], float(p_min))
    lw = np.log(w) - np.log(w).mean()
    for k in range(Bl.shape[1]):
        b = Bl[:, k]
        if np.all(b > 0) or np.all(b < 0):
            lb = np.log(np.abs(b))
            p[k] = min(max(-float(lw @ (lb - lb.mean()) / (lw @ lw)), p_min), p_max)
    return p.reshape(shape)


def _si_tail(wN, t):
    """int_wN^inf cos(w t) / w^2 dw = cos(w_N t) / w_N - t (pi/2 - Si(w_N t))."""
    from scipy.special import sici
    return np.cos(wN * t) / wN - t * (0.5 * math.pi - sici(wN * t)[0])


def retardation_numerical(t, omega, B, *, dw: float | None = None, tail_exponent=2.0):
    """K(t) = (2/pi) int_0^inf B(w) cos(w t) dw for B(w) given at ``omega`` (the first axis of
    ``B``: (nw, ...)), at the times ``t`` (s).

    B is interpolated (monotone cubic, PCHIP) on a uniform grid (``dw``, default
    min(0.1 min(diff(omega)), pi / (20 t_max))), joined linearly to B(0) = 0 below the first
    frequency (a radiating body's damping vanishes in the zero-frequency limit) and integrated
    by the trapezoid rule.  Above the last frequency w_N the tail is B(w_N) (w_N / w)^p with
    p = ``tail_exponent`` (a scalar or one per column of B, e.g. :func:`tail_exponent`'s),
    on w_N .. 20 w_N (``TAIL_REACH``), then continued as w^-2.  p = 2 (the default) is the
    decay of any K(t) continuous at t = 0+ (K(jw) ~ K(0+) / (jw) + K'(0+) / (jw)^2, so B ~
    w^-2; it is also a strictly proper rational fit's), integrated exactly:
    int_wN^inf cos(w t) / w^2 dw = cos(w_N t) / w_N - t (pi/2 - Si(w_N t)); another p adds the
    difference from it on w_N .. 20 w_N by the trapezoid rule, and beyond exactly."""
    from scipy.interpolate import PchipInterpolator
    t = np.atleast_1d(np.asarray(t, float))
    w = np.asarray(omega, float)
    Bv = np.asarray(B, float)
    shape = Bv.shape[1:]
    Bv = Bv.reshape(len(w), -1)
    pexp = np.broadcast_to(np.asarray(tail_exponent, float), shape).reshape(-1)
    tmax = max(float(t.max()), 1e-9)
    if dw is None:
        dw = min(0.1 * float(np.min(np.diff(w))) if len(w) > 1 else 0.1 * w[0], math.pi / (20 * tmax))
    w0, wN = float(w[0]), float(w[-1])
    grid_lo = np.linspace(0.0, w0, max(2, int(math.ceil(w0 / dw)) + 1))
    grid_mid = np.linspace(w0, wN, max(2, int(math.ceil((wN - w0) / dw)) + 1))
    f_lo = Bv[0][None, :] * (grid_lo / w0)[:, None]
    f_mid = PchipInterpolator(w, Bv, axis=0)(grid_mid)
    out = np.zeros((len(t), Bv.shape[1]))
    grids = [(grid_lo, f_lo, slice(None)), (grid_mid, f_mid, slice(None))]
    other = np.flatnonzero(pexp != 2.0)
    wR = TAIL_REACH * wN
    if len(other):                                   # (w_N / w)^p - (w_N / w)^2 on w_N .. w_R
        g = np.linspace(wN, wR, max(2, int(math.ceil((wR - wN) / dw)) + 1))
        x = (wN / g)[:, None]
        grids.append((g, Bv[-1][other][None, :] * (x ** pexp[other][None, :] - x**2), other))
    for g, f, cols in grids:
        wts = np.full(len(g), g[1] - g[0])           # trapezoid weights on the uniform grid
        wts[0] = wts[-1] = 0.5 * (g[1] - g[0])
        for k in range(0, len(t), 32):               # (32, ng) cosines at a time
            out[k:k + 32, cols] += (np.cos(np.outer(t[k:k + 32], g)) * wts) @ f
    out += (wN ** 2 * _si_tail(wN, t))[:, None] * Bv[-1][None, :]
    if len(other):                                   # beyond w_R: B(w_R) (w_R / w)^2 - B_N (w_N / w)^2
        amp = Bv[-1][other] * ((wN / wR) ** pexp[other] * wR**2 - wN**2)
        out[:, other] += _si_tail(wR, t)[:, None] * amp[None, :]
    return (2.0 / math.pi) * out.reshape((len(t),) + shape)


def tail_damping(omega_n, b_n, p, omega):
    """The tail of :func:`retardation_numerical` at ``omega`` (> omega_n): b_n (omega_n /
    omega)^p up to 20 omega_n, then w^-2."""
    w = np.asarray(omega, float)
    wR = TAIL_REACH * omega_n
    return np.where(w <= wR, b_n * (omega_n / w) ** p, b_n * (omega_n / wR) ** p * (wR / w) ** 2)


@dataclass
class RationalFit:
    """A strictly proper real rational function c (sI - A)^-1 b in real block form: a real
    pole a gives the 1 x 1 block [a] with b = 1; a complex pair alpha +- j beta the block
    [[alpha, beta], [-beta, alpha]] with b = (2, 0).  ``poles`` lists one pole per real pole
    and the upper one (beta > 0) per pair."""
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    poles: np.ndarray
    #: with ``s_term``: the coefficient e of the fitted e s beside the rational part (not in
    #: __call__ or the state space: for a kernel, the correction to A_inf)
    e: float = 0.0

    @property
    def order(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    def __call__(self, s):
        """The function at complex frequencies ``s`` (array)."""
        s = np.atleast_1d(np.asarray(s, complex))
        out = np.zeros(s.shape, complex)
        for k, (phi, _) in enumerate(_basis(self.poles, s)):
            out += self.c[k] * phi
        return out

    def impulse(self, t):
        """The impulse response c exp(A t) b at times ``t`` (s)."""
        t = np.atleast_1d(np.asarray(t, float))
        out, k = np.zeros(t.shape), 0
        for a in self.poles:
            if a.imag == 0:
                out += self.c[k] * np.exp(a.real * t)
                k += 1
            else:
                r = self.c[k] + 1j * self.c[k + 1]
                out += 2.0 * (r * np.exp(a * t)).real
                k += 2
        return out


def _basis(poles, s):
    """The real basis functions of the pole set at ``s``: (phi, (is_pair, part)) per state."""
    out = []
    for a in poles:
        if a.imag == 0:
            out.append((1.0 / (s - a.real), (False, 0)))
        else:
            p, q = 1.0 / (s - a), 1.0 / (s - np.conj(a))
            out += [(p + q, (True, 0)), (1j * p - 1j * q, (True, 1))]
    return out


def _blocks(poles):
    n = sum(1 if a.imag == 0 else 2 for a in poles)
    A, b, k = np.zeros((n, n)), np.zeros(n), 0
    for a in poles:
        if a.imag == 0:
            A[k, k], b[k] = a.real, 1.0
            k += 1
        else:
            A[k:k + 2, k:k + 2] = [[a.real, a.imag], [-a.imag, a.real]]
            b[k] = 2.0
            k += 2
    return A, b


def _sort_poles(eigs, scale):
    """Eigenvalues -> one entry per real pole / conjugate pair (upper), reflected stable."""
    eigs = np.where(eigs.real > 0, -eigs.real + 1j * eigs.imag, eigs)
    eigs = np.where(eigs.real == 0, -1e-6 * scale + 1j * eigs.imag, eigs)
    tol = 1e-9 * scale
    real = sorted(e.real for e in eigs if abs(e.imag) <= tol)
    pairs = sorted((e for e in eigs if e.imag > tol), key=lambda z: z.imag)
    return np.array([complex(r, 0.0) for r in real] + list(pairs))


def _stack(M, rhs, real_only=None):
    """The real rows of complex equations M x = rhs: real parts, then the imaginary parts of
    the rows not in ``real_only`` (a boolean mask; those samples are known in real part only)."""
    keep = slice(None) if real_only is None else ~np.asarray(real_only, bool)
    return np.vstack([M.real, M.imag[keep]]), np.concatenate([rhs.real, rhs.imag[keep]])


def _lstsq(M, rhs, real_only=None):
    """Real least squares on stacked real and imaginary parts, columns scaled to unit norm."""
    R, r = _stack(M, rhs, real_only)
    norm = np.linalg.norm(R, axis=0)
    norm[norm == 0] = 1.0
    x = np.linalg.lstsq(R / norm, r, rcond=None)[0]
    return x / norm


def vector_fit(omega, f, n_pairs: int, *, iterations: int = 30, weight=None, s_term: bool = False,
               real_only=None) -> RationalFit:
    """Fit a strictly proper stable real rational function of order 2 ``n_pairs`` to samples
    ``f`` (complex) at s = j ``omega`` by vector fitting (Gustavsen & Semlyen 1999): start
    from complex pairs -w/100 +- jw spread log-uniformly over the band, relocate the poles
    ``iterations`` times (the zeros of the fitted scaling function sigma(s) = 1 + sum
    c~_k phi_k(s), poles in the right half-plane reflected), then solve the residues with the
    poles fixed.  ``weight`` (per sample, default 1) weights the least squares.  ``s_term``:
    fit f(s) = rational(s) + e s, e real (Gustavsen & Semlyen's proper part, its constant term
    left out), returned as ``e``: on a kernel K(jw) = B + jw (A - A_inf), e is the correction
    to A_inf that makes the rest strictly proper (A_inf estimated inside the fit, as in Perez &
    Fossen 2008, "Joint identification of infinite-frequency added mass and fluid-memory
    models of marine structures", Modeling, Identification and Control 29(3)).  ``real_only``
    (a boolean mask over the samples): those samples' imaginary parts are unknown and left
    out of the least squares (a table's continuation by a damping tail, B(w) = Re K(jw) only:
    the fit's imaginary part there follows from its real part, as a causal K's does)."""
    w = np.asarray(omega, float)
    f = np.asarray(f, complex)
    s = 1j * w
    wt = np.ones_like(w) if weight is None else np.asarray(weight, float)
    scale = float(w.max())
    beta = np.geomspace(max(w.min(), 1e-3 * scale), w.max(), n_pairs)
    poles = np.array([complex(-b / 100.0, b) for b in beta])
    extra = s[:, None] if s_term else np.zeros((len(s), 0))
    for _ in range(iterations):
        phis = [p for p, _ in _basis(poles, s)]
        Phi = np.stack(phis, axis=1)                      # (nw, n)
        M = np.hstack([Phi, extra, -f[:, None] * Phi]) * wt[:, None]
        x = _lstsq(M, f * wt, real_only)
        n = Phi.shape[1] + extra.shape[1]
        ct = x[n:]
        A, b = _blocks(poles)
        new = _sort_poles(np.linalg.eigvals(A - np.outer(b, ct)), scale)
        if len(new) == len(poles) and np.allclose(new, poles, rtol=1e-10, atol=1e-12 * scale):
            poles = new
            break
        poles = new
    Phi = np.stack([p for p, _ in _basis(poles, s)], axis=1)
    c = _lstsq(np.hstack([Phi, extra]) * wt[:, None], f * wt, real_only)
    A, b = _blocks(poles)
    return RationalFit(A=A, b=b, c=c[:Phi.shape[1]], poles=poles, e=float(c[Phi.shape[1]]) if s_term else 0.0)


def _pole_points(poles, grid_top: float):
    """Frequencies around each complex pole's resonance, beta + sigma (0, +-1/4, +-1/2, +-1, +-2,
    +-4), in (0, ``grid_top``]: a lightly damped pole's lobe in Re K(jw) is a few sigma wide and
    falls between the points of a uniform grid coarser than that."""
    k = np.array([-4.0, -2.0, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 2.0, 4.0])
    pts = [a.imag + max(-a.real, 0.0) * k for a in poles if a.imag > 0]
    pts = np.concatenate(pts) if pts else np.zeros(0)
    return pts[(pts > 0) & (pts <= grid_top)]


def _ldp(E, h):
    """min |y| subject to E y >= h, exactly, by non-negative least squares (Lawson & Hanson 1974,
    "Solving Least Squares Problems", ch. 23, the LDP algorithm: u >= 0 minimising |[E^T; h^T] u -
    e_{n+1}|, then y = -r[:n] / r[n] from its residual r).  The problem is homogeneous in h, so h
    is scaled to max |h| = 1 first and y scaled back (a residual r[n] of round-off size when a
    large |y| is needed is no infeasibility).  Returns y, or None when it reads as infeasible (or
    NNLS stops at its iteration limit)."""
    from scipy.optimize import nnls
    hs = float(np.abs(h).max())
    if hs == 0.0:
        return np.zeros(E.shape[1])
    F = np.vstack([E.T, (h / hs)[None, :]])
    d = np.zeros(F.shape[0])
    d[-1] = 1.0
    try:
        u, _ = nnls(F, d, maxiter=50 * F.shape[1])
    except RuntimeError:                            # SciPy >= 1.12 raises at its iteration limit
        return None
    r = F @ u - d
    if abs(r[-1]) < 1e-12:
        return None
    return -hs * r[:-1] / r[-1]


#: frequencies above a passivity grid's top, as multiples of it, where Re K >= 0 is also imposed
#: (Re K ~ w^-2 there: 1e3 x the top reads the asymptote's sign)
_BEYOND = np.geomspace(1.05, 1e3, 40)


def make_passive(fit: RationalFit, omega, f, grid, *, iterations: int = 5, real_only=None,
                 weight=None) -> tuple:
    """Enforce Re fit(jw) >= 0 by refitting the residues (Gustavsen & Semlyen 2001, "Enforcing
    passivity for admittance matrices approximated by rational functions", IEEE Trans. Power
    Systems 16(1): the poles stay, so does stability; the residues solve a quadratic programme).
    Here Re fit(jw) is linear in the residues c, so the programme is exact, not linearised: c
    minimises the weighted least squares of the fit's last step, |W (Phi c - f)| over the samples
    ``f`` at j``omega`` (``weight`` W per sample, default 1, and ``real_only`` as in
    :func:`vector_fit`; the s term ``fit.e``, which has no real part, is kept), subject to
    Re fit(jw) >= 0 at w = 0, at every frequency of ``grid``, at points around each complex pole's
    resonance (:func:`_pole_points`) and at 40 frequencies from 1.05 to 1000 times the grid's top,
    solved as a least-distance programme (:func:`_ldp`) after a singular-value decomposition of
    the column-scaled least squares.  Up to ``iterations`` times the result is checked on those
    frequencies and their midpoints, and the local minima found negative join the constraints.
    Returns (fit, passive): the input fit and True when it already passes that check; else the
    refitted fit and whether it passes it (Re >= -1e-9 max |f| at the check frequencies: between
    them the sampling guarantees nothing finer); the input fit and False if the least-distance
    step fails numerically (the programme itself is always feasible: c = 0 satisfies it).

    Why a programme and not equality constraints at the negative minima: a vector fit may put a
    nearly undamped pole between a table's tail samples (seen on the box barge's heave and
    pitch: damping ratio 2e-4 at 2.53 rad/s); pinning Re K to a small value at the minima found
    one iteration after another then over-constrains the residues, which collapse (the fit off
    by 30-100 % of its peak), where the programme's optimum keeps it within 1.5-3 %."""
    s = 1j * np.asarray(omega, float)
    grid = np.asarray(grid, float)
    fmax = float(np.abs(f).max())
    floor = -1e-9 * fmax
    top = float(grid.max())
    pts = np.unique(np.concatenate([[0.0], grid, _pole_points(fit.poles, top), top * _BEYOND]))

    def re_basis(w):
        return np.stack([p for p, _ in _basis(fit.poles, 1j * w)], axis=1).real
    mid = 0.5 * (pts[1:] + pts[:-1])
    check = np.sort(np.concatenate([pts, mid]))
    Pc = re_basis(check)
    if (Pc @ fit.c).min() >= floor:
        return fit, True
    wt = np.ones(len(s)) if weight is None else np.asarray(weight, float)
    f = (np.asarray(f, complex) - fit.e * s) * wt   # the s term (if any) stays
    Phi = np.stack([p for p, _ in _basis(fit.poles, s)], axis=1) * wt[:, None]
    R, r = _stack(Phi, f, real_only)
    nrm = np.linalg.norm(R, axis=0)
    nrm[nrm == 0] = 1.0
    U, sv, Vt = np.linalg.svd(R / nrm, full_matrices=False)
    keep = sv > 1e-12 * sv[0]                       # directions the samples do not see stay at 0
    U, sv, Vt = U[:, keep], sv[keep], Vt[keep]
    ur = U.T @ r
    # x = V S^-1 (y + U^T r) in the scaled unknowns x = nrm c: |R c - r|^2 = |y|^2 + const
    T = (Vt.T / sv) / nrm[:, None]                  # c = T (y + U^T r)
    cons = pts
    for _ in range(max(int(iterations), 1)):
        E = re_basis(cons) @ T                      # Re fit(jw) = E (y + U^T r) >= 0
        h = -E @ ur
        rn = np.linalg.norm(E, axis=1)
        rn[rn == 0] = 1.0
        y = _ldp(E / rn[:, None], h / rn)
        if y is None:
            return fit, False
        c = T @ (y + ur)
        re = Pc @ c
        if re.min() >= floor:
            break
        neg = np.flatnonzero((re < floor) & (re <= np.roll(re, 1)) & (re <= np.roll(re, -1)))
        cons = np.unique(np.concatenate([cons, check[neg]]))
    return RationalFit(A=fit.A, b=fit.b, c=c, poles=fit.poles, e=fit.e), bool(re.min() >= floor)


@dataclass
class RadiationFit:
    """The radiation-memory model of all the pairs: ``A`` (nr, nr), ``B`` (nr, 6), ``C``
    (6, nr) block-diagonal, and per fitted pair (i, j) its :class:`RationalFit`, order,
    frequency-domain error (max |K_fit - K| / max |K| over the database's frequencies) and
    time-domain error (max |K_fit(t) - K_num(t)| / max |K_num(t)|); ``skipped``: the pairs
    below ``negligible``; ``passivity``: the smallest eigenvalue of the Hermitian part of
    the fitted K(jw) over the dense grid, relative to the largest eigenvalue seen there
    (>= 0: passive), and the smallest Re K_ii(jw) likewise."""
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    pairs: dict = field(default_factory=dict)
    skipped: list = field(default_factory=list)
    passivity: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    #: the infinite-frequency added mass the fit's K goes with (the given one, or with
    #: ``estimate_a_inf`` the given one plus each pair's identified correction)
    a_inf: np.ndarray | None = None

    def kernel(self, s):
        """The fitted K(s), (len(s), 6, 6) complex (symmetric pairs filled both ways)."""
        s = np.atleast_1d(np.asarray(s, complex))
        K = np.zeros((len(s), 6, 6), complex)
        for (i, j), p in self.pairs.items():
            K[:, i, j] = p["fit"](s)
            K[:, j, i] = K[:, i, j]
        return K

    def impulse(self, t):
        """The fitted K(t), (len(t), 6, 6)."""
        t = np.atleast_1d(np.asarray(t, float))
        K = np.zeros((len(t), 6, 6))
        for (i, j), p in self.pairs.items():
            K[:, i, j] = K[:, j, i] = p["fit"].impulse(t)
        return K

    def report(self) -> dict:
        """A JSON-able summary: method, tolerance, per pair (i, j) its order and errors,
        skipped pairs, passivity, the number of states."""
        return {"method": "vector fitting (Gustavsen & Semlyen 1999), unstable poles reflected, diagonal "
                          "passivity by the residues refitted under Re K >= 0 (a quadratic programme); K(jw) = B(w) + jw (A(w) - A_inf) per coupled "
                          "mode pair" + (", B(w) continued above the table's last frequency w_N by the power "
                                         "law B_N (w_N/w)^p (p per pair, pairs[..]['tail_exponent']) up to "
                                         "20 w_N, then w^-2, in both the fit and the numerical K(t)"
                                         if self.settings.get("tail") else "")
                          + ("; A_inf identified with the memory (Perez & Fossen 2008): K(jw) + jw dA fitted"
                             if self.settings.get("estimate_a_inf") else ""),
                **self.settings, "states": int(self.A.shape[0]),
                "pairs": {f"{i + 1}{j + 1}": {"order": p["fit"].order, "error_freq": p["error_freq"],
                                              "error_time": p["error_time"], "passive": p["passive"],
                                              "tail_exponent": p["tail_exponent"]}
                          for (i, j), p in self.pairs.items()},
                "skipped": [f"{i + 1}{j + 1}" for i, j in self.skipped], "passivity": self.passivity}


def _fit_settings(tol, max_order, max_order_coupling, negligible, t_max, tol_time, settle, tail_weight) -> tuple:
    """fit_radiation's settings checked, each refused naming it and its range (tol 0 divided
    by zero, a NaN one or a NaN settle stopped a search with StopIteration, a negative t_max
    or a NaN negligible were used as given): (tol, negligible, settle, tail_weight) as floats."""
    from ..waves import _number

    def number(name, v, lo, hi=math.inf, lo_open=True, hi_open=True, unit=""):
        return _number(f"fit_radiation: {name}", v, lo, hi, lo_open=lo_open, hi_open=hi_open, unit=unit)
    for name, v in (("max_order", max_order), ("max_order_coupling", max_order_coupling)):
        if (v is not None or name == "max_order") and (isinstance(v, bool) or not isinstance(v, (int, np.integer))
                                                       or v < 2):
            raise ValueError(f"fit_radiation: {name} = {v!r}; allowed: an integer >= 2 (the orders tried are "
                             f"2, 4, .. {name}){' or None (max_order)' if name != 'max_order' else ''}")
    for name, v in (("t_max", t_max), ("tol_time", tol_time)):
        if v is not None:
            number(name, v, 0.0, unit="s" if name == "t_max" else "")
    weights = [tail_weight] if np.ndim(tail_weight) == 0 else list(tail_weight)
    if not weights:
        raise ValueError("fit_radiation: tail_weight = []: allowed a weight > 0 or a non-empty list of them")
    return (number("tol", tol, 0.0), number("negligible", negligible, 0.0, 1.0, lo_open=False, hi_open=False),
            number("settle", settle, 0.0, lo_open=False),
            [number(f"tail_weight[{k}]", x, 0.0) for k, x in enumerate(weights)] if np.ndim(tail_weight)
            else number("tail_weight", tail_weight, 0.0))


def fit_radiation(omega, added_mass, radiation_damping, added_mass_inf, *, tol: float = 0.01,
                  max_order: int = 20, negligible: float = 1e-3, t_max: float | None = None,
                  tail: bool = False, tol_time: float | None = None, estimate_a_inf: bool = False,
                  max_order_coupling: int | None = None, tail_weight=1.0, settle: float = 0.0) -> RadiationFit:
    """Fit the radiation memory of a database: for each pair i <= j whose K_ij(jw) is not
    negligible (max |K_ij| >= ``negligible`` sqrt(max |K_ii| max |K_jj|)), the lowest even
    order (2, 4, .. ``max_order``) whose vector fit has max |K_fit - K| <= ``tol`` max |K| over
    the database's frequencies, with ``tol_time`` also max |K_fit(t) - K_num(t)| <=
    ``tol_time`` max |K_num| on 0 .. ``t_max``, and, on the diagonal, Re K_ii(jw) >= 0 on the
    passivity grid (if none does, the lowest passive order whose score, the larger of the two
    errors relative to their tolerances, is within ``settle`` (a fraction, default 0: the
    smallest) of the smallest passive score, else of the smallest score; the report says
    which).
    ``tail`` (off by default): the table's damping continued above its last frequency w_N by
    the power law B_N (w_N / w)^p of :func:`tail_exponent` (p per pair, fitted to the last 4
    frequencies, at least 2), in both the numerical K(t) (:func:`retardation_numerical`) and
    the fit, which sees 16 samples of it on 1.1 .. 20 w_N in real part only (B = Re K; the
    fit's imaginary part there follows from its real part), weighted ``tail_weight`` against
    the table's samples (a sequence: each tried at every order, the best kept).  A table that ends before B(w) has decayed leaves a vector fit free
    to put a resonance just above it and the numerical K(t) undefined near t = 0; the tail is
    the stated continuation both then share (the exponents are in the report).
    ``estimate_a_inf``: each pair's fit also takes a term jw dA_ij (:func:`vector_fit`'s
    ``s_term``), the correction to the given A_inf that makes the rest strictly proper
    (Perez & Fossen 2008: A_inf identified with the memory); the errors are then against
    K = B + jw (A - A_inf - dA), and ``RadiationFit.a_inf`` is A_inf + dA (a BEM's A_inf at
    omega = inf is not the limit a table ending at a finite frequency approaches: on the
    shipped hull its heave fit missed by 17-44 % against the solver's A_inf).
    ``max_order_coupling`` (default ``max_order``): the highest order of an off-diagonal pair
    (each counts twice in nr).
    K_ij and K_ji share the fit (A and B symmetric); each gets its own states, so nr = sum of
    orders over the pairs, counted twice off the diagonal.  Also evaluates the time-domain
    error against :func:`retardation_numerical` on 0 .. ``t_max`` (default 2 pi / min(omega))
    and the passivity on w = 0 and 2000 frequencies up to 10 max(omega)."""
    tol, negligible, settle, tail_weight = _fit_settings(tol, max_order, max_order_coupling, negligible, t_max,
                                                         tol_time, settle, tail_weight)
    tail, estimate_a_inf = _check_bool("fit_radiation: tail", tail), _check_bool("fit_radiation: estimate_a_inf",
                                                                                 estimate_a_inf)
    w = np.asarray(omega, float)
    Bt = np.asarray(radiation_damping, float)
    K = kernel_frequency(w, added_mass, radiation_damping, added_mass_inf)
    peak = np.abs(K).max(axis=0)
    t_max = 2 * math.pi / w[0] if t_max is None else float(t_max)
    t = np.linspace(0.0, t_max, 400)
    p_tail = tail_exponent(w, Bt) if tail else np.full((6, 6), 2.0)
    Knum = retardation_numerical(t, w, Bt, tail_exponent=p_tail)
    wd = np.linspace(0.0, 10 * w[-1], 2001)[1:]          # the passivity grid
    w_tail = w[-1] * np.geomspace(1.1, TAIL_REACH, 16)
    pairs, skipped = {}, []
    for i in range(6):
        for j in range(i, 6):
            if peak[i, j] == 0 or peak[i, j] < negligible * math.sqrt(peak[i, i] * peak[j, j]):
                skipped.append((i, j))
                continue
            f = K[:, i, j]
            wf, ff, ro, weights = w, f, None, [None]
            top = max_order if i == j or max_order_coupling is None else max_order_coupling
            if tail:
                wf = np.concatenate([w, w_tail])
                ff = np.concatenate([f, tail_damping(w[-1], Bt[-1, i, j], p_tail[i, j], w_tail)])
                ro = np.arange(len(wf)) >= len(w)
                weights = [np.where(ro, tw, 1.0) for tw in np.atleast_1d(np.asarray(tail_weight, float))]
            scale_t = float(np.abs(Knum[:, i, j]).max())
            cands = []                 # (passive, score, order, fit, err, et)
            for order in range(2, top + 1, 2):
                trial = []
                for wt in weights:
                    fit = vector_fit(wf, ff, order // 2, s_term=estimate_a_inf, real_only=ro, weight=wt)
                    passive = True
                    if i == j:
                        fit, passive = make_passive(fit, wf, ff, wd, real_only=ro, weight=wt)
                    g = f - 1j * w * fit.e                         # the kernel with A_inf + dA
                    err = float(np.abs(fit(1j * w) - g).max() / np.abs(g).max())
                    et = float(np.abs(fit.impulse(t) - Knum[:, i, j]).max() / scale_t) if scale_t > 0 else float("nan")
                    score = max(err / tol, et / tol_time if tol_time else 0.0)
                    trial.append((not passive, score, order, fit, err, et))
                best = min(trial, key=lambda c: c[:2])
                cands.append((not best[0],) + best[1:])
                if cands[-1][0] and cands[-1][1] <= 1.0:
                    break
            ok = [c for c in cands if c[0] and c[1] <= 1.0]
            pool = ok or [c for c in cands if c[0]] or cands
            floor = min(c[1] for c in pool)
            # none within the tolerances: the lowest order within ``settle`` of the best score
            passive, _, _, fit, err, et = ok[0] if ok else next(c for c in pool if c[1] <= (1 + settle) * floor)
            pairs[(i, j)] = {"fit": fit, "error_freq": err, "error_time": et, "passive": bool(passive),
                             "tail_exponent": float(p_tail[i, j])}
    # stack: pair (i, j) drives mu_i from nu_j (and, off the diagonal, mu_j from nu_i)
    blocks = []
    for (i, j), p in pairs.items():
        blocks.append((i, j, p["fit"]))
        if i != j:
            blocks.append((j, i, p["fit"]))
    nr = sum(fb.order for _, _, fb in blocks)
    A, Bm, C = np.zeros((nr, nr)), np.zeros((nr, 6)), np.zeros((6, nr))
    k = 0
    for i, j, fb in blocks:
        n = fb.order
        A[k:k + n, k:k + n] = fb.A
        Bm[k:k + n, j] = fb.b
        C[i, k:k + n] = fb.c
        k += n
    a_inf = np.array(added_mass_inf, dtype=float)
    for (i, j), p in pairs.items():
        a_inf[i, j] += p["fit"].e
        if i != j:
            a_inf[j, i] += p["fit"].e
    out = RadiationFit(A=A, B=Bm, C=C, pairs=pairs, skipped=skipped, a_inf=a_inf,
                       settings={"tol": tol, "max_order": max_order, "negligible": negligible,
                                 "t_max": t_max, "tail": bool(tail), "tol_time": tol_time, "settle": settle, "tail_weight": np.atleast_1d(np.asarray(tail_weight, float)).tolist(), "estimate_a_inf": bool(estimate_a_inf),
                                 "max_order_coupling": max_order if max_order_coupling is None
                                 else int(max_order_coupling)})
    Kd = out.kernel(1j * np.concatenate([[0.0], wd]))       # w = 0 too: w = 0 is a frequency like any other
    H = 0.5 * (Kd + np.conj(Kd.transpose(0, 2, 1)))
    ev = np.linalg.eigvalsh(H)
    top = float(np.abs(ev).max()) or 1.0
    diag = np.diagonal(Kd.real, axis1=1, axis2=2)
    dmax = np.abs(diag).max(axis=0)
    dmax[dmax == 0] = 1.0
    out.passivity = {"min_eig_rel": float(ev.min() / top), "min_re_diag_rel": float((diag / dmax).min()),
                     "grid": [0.0, float(10 * w[-1]), 2000]}
    return out


# numpy >= 2 has trapezoid; the runtime pin (numpy >= 1.26) still allows numpy 1, which calls it trapz
_trapezoid = getattr(np, "trapezoid", None) or np.trapz


def kramers_kronig_residual(omega, A, B, p) -> float:
    """max_w w |R(w) - median R| / max_w |K(jw)| for R(w) = A(w) - (2/pi) P int_0^inf B(u) / (u^2 -
    w^2) du, which a causal K makes the constant A_inf (Ogilvie 1964: A(w) = A_inf - (1/w) int_0^inf
    K(t) sin(w t) dt with K(t) = (2/pi) int_0^inf B cos(w t) dw); B as retardation_numerical takes
    it (PCHIP on the table, linear to B(0) = 0, the power-law tail B_N (w_N / u)^p to 20 w_N, then
    u^-2; the integral cut at 200 w_N), the
    principal value by subtracting B(w) (P int_0^U du / (u^2 - w^2) = ln|(U - w) / (U + w)| / 2w).
    w |R - A_inf| is the part of |K| = |B + jw (A - A_inf)| no causal K can match.  ``A``, ``B``:
    one pair's tables (nw,); ``p``: the tail's exponent (:func:`tail_exponent`)."""
    from scipy.interpolate import PchipInterpolator
    omega, A, B = (np.asarray(x, float) for x in (omega, A, B))
    wN = omega[-1]
    u = np.concatenate([np.linspace(0, omega[0], 50, endpoint=False), np.linspace(omega[0], wN, 20000, endpoint=False),
                        wN * np.geomspace(1, 200, 20000)])
    Bu = B[0] * u / omega[0]
    mid = (u >= omega[0]) & (u <= wN)
    Bu[mid] = PchipInterpolator(omega, B)(u[mid])
    Bu[u > wN] = tail_damping(wN, B[-1], p, u[u > wN])
    R = []
    for x in omega:
        Bx = np.interp(x, u, Bu)
        f = np.divide(Bu - Bx, u**2 - x**2, out=np.zeros_like(u), where=~np.isclose(u, x))
        R.append(_trapezoid(f, u) + Bx * math.log(abs((u[-1] - x) / (u[-1] + x))) / (2 * x))
    R = A - (2 / math.pi) * np.array(R)
    peak = np.abs(B + 1j * omega * (A - np.median(R))).max()
    return float(np.max(omega * np.abs(R - np.median(R))) / peak)
