"""osom.hydro.retardation: the numerical K(t) transform, vector fitting, passivity
enforcement and the assembled state-space model, on rational kernels whose K(t) is known in
closed form (so every tolerance is the method's, not the data's)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from osom.hydro.retardation import fit_radiation, make_passive, retardation_numerical, vector_fit


def _kernel(r, zeta, wn):
    """K(s) = sum r s / (s^2 + 2 zeta wn s + wn^2): stable, strictly proper, K(0) = 0 and
    passive (Re K(jw) = sum 2 r zeta wn w^2 / |wn^2 - w^2 + 2j zeta wn w|^2 >= 0).
    Its impulse response: r e^{-sigma t} (cos wd t - sigma / wd sin wd t)."""
    def K(s):
        s = np.asarray(s, complex)
        return sum(ri * s / (s**2 + 2 * zi * wi * s + wi**2) for ri, zi, wi in zip(r, zeta, wn))

    def Kt(t):
        out = 0.0
        for ri, zi, wi in zip(r, zeta, wn):
            sg, wd = zi * wi, wi * math.sqrt(1 - zi**2)
            out = out + ri * np.exp(-sg * t) * (np.cos(wd * t) - sg / wd * np.sin(wd * t))
        return out
    return K, Kt


W = np.linspace(0.1, 2.5, 36)          # the shipped database's frequencies


def test_numerical_transform_against_the_closed_form():
    """K(t) from B(w) = Re K(jw) sampled on 0.05..20 rad/s (400 points; the w^-2 tail beyond,
    integrated exactly) against the closed form: within 0.2 % of the peak on 0..60 s (the
    residual is PCHIP's interpolation error and the tail's departure from w^-2)."""
    K, Kt = _kernel([1.0, 0.5], [0.3, 0.15], [0.8, 1.6])
    w = np.linspace(0.05, 20.0, 400)
    t = np.linspace(0.0, 60.0, 301)
    num = retardation_numerical(t, w, K(1j * w).real)
    exact = Kt(t)
    assert np.abs(num - exact).max() <= 2e-3 * np.abs(exact).max()


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(0.2, 3.0), st.floats(0.08, 0.7), st.floats(0.3, 2.2)),
                min_size=1, max_size=2))
def test_vector_fitting_recovers_a_random_stable_passive_kernel(terms):
    """Any stable passive K of order 2 or 4, sampled at the database's 36 frequencies: the fit
    of the same order reproduces K(jw) to 1e-6 of its peak, its K(t) to 1e-5 of the closed
    form's peak, has every pole in the left half-plane and stays passive on 0..25 rad/s."""
    r, z, wn = zip(*terms)
    if len(wn) == 2 and abs(wn[0] - wn[1]) < 0.05:
        return                                   # two coincident modes are one mode
    K, Kt = _kernel(r, z, wn)
    f = K(1j * W)
    fit = vector_fit(W, f, len(terms))
    fit, passive = make_passive(fit, W, f, np.linspace(0.0, 25.0, 2001)[1:])
    assert passive and np.all(fit.poles.real < 0)
    assert np.abs(fit(1j * W) - f).max() <= 1e-6 * np.abs(f).max()
    t = np.linspace(0.0, 60.0, 201)
    assert np.abs(fit.impulse(t) - Kt(t)).max() <= 1e-5 * np.abs(Kt(t)).max()


@pytest.mark.parametrize("da", [-0.3, 0.05, 0.4])
def test_the_infinite_frequency_added_mass_is_identified_with_the_memory(da):
    """A kernel given with a wrong A_inf, K(jw) + jw dA (Perez & Fossen 2008's setting: the
    solver's A_inf is not the table's limit): the fit with ``s_term`` returns dA to 1e-6 and
    the rational part to 1e-6 of its peak; fit_radiation(estimate_a_inf=True) puts A_inf + dA
    in ``a_inf`` and measures its error against the corrected kernel (1e-6).  Without the term
    the same order misses by more than 2 % (what the shipped tables showed)."""
    K, _ = _kernel([1.0, 0.5], [0.3, 0.15], [0.8, 1.6])
    f = K(1j * W) + 1j * W * da
    fit = vector_fit(W, f, 2, s_term=True)
    assert fit.e == pytest.approx(da, abs=1e-6)
    assert np.abs(fit(1j * W) - K(1j * W)).max() <= 1e-6 * np.abs(K(1j * W)).max()
    plain = vector_fit(W, f, 2)
    assert np.abs(plain(1j * W) - f).max() > 0.02 * np.abs(f).max()
    A = np.zeros((len(W), 6, 6))
    B = np.zeros((len(W), 6, 6))
    A[:, 2, 2] = (K(1j * W) / (1j * W)).real + 7.0 + da          # A(w) - (A_inf + da) = Im K / w
    B[:, 2, 2] = K(1j * W).real
    A_inf = np.diag([1.0, 1.0, 7.0, 1.0, 1.0, 1.0])
    rf = fit_radiation(W, A, B, A_inf, estimate_a_inf=True, max_order=4)
    assert rf.a_inf[2, 2] == pytest.approx(7.0 + da, abs=1e-5)
    assert rf.pairs[(2, 2)]["error_freq"] < 1e-6


def test_unstable_poles_are_reflected():
    """Data of an unstable resonance (pole 0.1 + 1j): the fit's poles are all stable."""
    s = 1j * W
    f = s / ((s - 0.1) ** 2 + 1.0)
    fit = vector_fit(W, f, 2)
    assert np.all(fit.poles.real < 0)


def test_passivity_is_restored_by_refitting_the_residues():
    """A fit of a passive kernel made non-passive by a residue error: make_passive restores
    Re K(jw) >= 0 on the grid, keeps the poles, and stays within 1 % of the data."""
    K, _ = _kernel([1.0], [0.2], [1.0])
    f = K(1j * W)
    fit = vector_fit(W, f, 2)
    fit.c = fit.c + np.array([0.0, 0.0, 0.0, 0.05])      # spoil the second pair's residue
    grid = np.linspace(0.0, 25.0, 2001)[1:]
    assert fit(1j * grid).real.min() < 0
    fixed, passive = make_passive(fit, W, f, grid)
    assert passive and fixed(1j * grid).real.min() >= -1e-9
    np.testing.assert_array_equal(fixed.poles, fit.poles)
    assert np.abs(fixed(1j * W) - f).max() <= 0.01 * np.abs(f).max()


def _re_basis(fit, w):
    from osom.hydro.retardation import _basis
    return np.stack([p for p, _ in _basis(fit.poles, 1j * np.asarray(w, float))], axis=1).real


def test_the_passivity_step_is_the_least_squares_optimum_under_re_k_nonnegative():
    """The passive residues solve min |Phi c - f|^2 subject to Re K(jw) >= 0: every constraint
    holds; the Karush-Kuhn-Tucker conditions, which for this convex programme certify the
    optimum, hold to the solver's precision (the gradient 2 R^T (R c - r) a non-negative
    combination of the active constraints' rows, by NNLS, within 1e-4 of |2 R^T r|: measured
    4e-7); and an independent solver (SciPy's SLSQP on the same constraints, started from the
    unconstrained fit) reaches the same least squares within 1e-5 (measured 1.5e-8).  The data: a passive one-mode kernel with a dip of 10 % of
    its peak taken out of its real part at 2.2 rad/s, where Re K is 5 % of the peak (data no
    passive function matches, as a table with a non-causal wiggle near its top), fitted with
    three pairs: the unconstrained fit follows the dip below zero."""
    from scipy.optimize import nnls
    from osom.hydro.retardation import _BEYOND, _basis, _pole_points
    K, _ = _kernel([1.0], [0.2], [1.0])
    f = K(1j * W)
    f = f - 0.1 * np.abs(f).max() * np.exp(-(((W - 2.2) / 0.15) ** 2))
    fit = vector_fit(W, f, 3)
    grid = np.linspace(0.0, 25.0, 2001)[1:]
    fixed, passive = make_passive(fit, W, f, grid)
    assert passive
    Phi = np.stack([p for p, _ in _basis(fit.poles, 1j * W)], axis=1)
    R, r = np.vstack([Phi.real, Phi.imag]), np.concatenate([f.real, f.imag])
    g = 2 * R.T @ (R @ fixed.c - r)
    pts = np.unique(np.concatenate([[0.0], grid, _pole_points(fit.poles, 25.0), 25.0 * _BEYOND]))
    re = _re_basis(fixed, pts) @ fixed.c
    assert re.min() >= -1e-9 * np.abs(f).max()
    active = re <= 1e-7 * np.abs(f).max()
    assert active.any() and (_re_basis(fit, pts) @ fit.c).min() < 0   # the optimum touches Re K = 0
    G = _re_basis(fixed, pts[active])
    lam, res = nnls(G.T, g)
    assert res <= 1e-4 * np.linalg.norm(2 * R.T @ r)
    from scipy.optimize import minimize
    nrm = np.linalg.norm(R, axis=0)
    Rs, Gs, scale = R / nrm, _re_basis(fit, pts) / nrm, np.abs(f).max()
    ref = minimize(lambda x: np.sum((Rs @ x - r) ** 2), fit.c * nrm, jac=lambda x: 2 * Rs.T @ (Rs @ x - r),
                   constraints=[{"type": "ineq", "fun": lambda x: Gs @ x / scale, "jac": lambda x: Gs / scale}],
                   method="SLSQP", options={"maxiter": 1000, "ftol": 1e-14})
    assert ref.success and (Gs @ ref.x).min() >= -1e-9 * scale
    assert np.sum((R @ fixed.c - r) ** 2) == pytest.approx(ref.fun, rel=1e-5)


def test_a_nearly_undamped_pole_does_not_collapse_the_passive_fit():
    """A fit of a passive one-mode kernel that also carries a nearly undamped pair above the
    band (damping ratio 2e-4 at 3 rad/s, as a vector fit put on the box barge's pitch between its
    tail samples) with a dispersive residue, so Re K(jw) < 0 beside it: the constrained optimum
    drops that pair's residues and keeps the fit to the data within 1e-4 of its peak.  The pole's
    lobe is 1.2e-3 rad/s wide, under the grid's 0.0125 rad/s step: the previous step, which
    checked the grid alone, called this fit passive with Re K at -16 % of the peak beside it."""
    K, _ = _kernel([1.0], [0.2], [1.0])
    f = K(1j * W)
    base = vector_fit(W, f, 1)
    from osom.hydro.retardation import RationalFit, _blocks
    poles = np.concatenate([base.poles, [complex(-6e-4, 3.0)]])
    A, b = _blocks(poles)
    fit = RationalFit(A=A, b=b, c=np.concatenate([base.c, [0.0, 1e-3]]), poles=poles)
    grid = np.linspace(0.0, 25.0, 2001)[1:]
    fine = np.linspace(2.9, 3.1, 4001)
    assert (_re_basis(fit, fine) @ fit.c).min() < -0.1 * np.abs(f).max()
    fixed, passive = make_passive(fit, W, f, grid)
    assert passive and (_re_basis(fixed, fine) @ fixed.c).min() >= -1e-9 * np.abs(f).max()
    assert np.abs(fixed(1j * W) - f).max() <= 1e-4 * np.abs(f).max()
    assert np.abs(fixed.c[2:]).max() <= 1e-6 * np.abs(fixed.c[:2]).max()     # the pair's residues dropped


def _database(pairs):
    """A, B, A_inf with K_ij = the given kernels (symmetric), others zero."""
    nw = len(W)
    Ainf = np.diag([1e6, 2e6, 3e6, 4e8, 5e9, 6e9])
    A, B = np.broadcast_to(Ainf, (nw, 6, 6)).copy(), np.zeros((nw, 6, 6))
    for (i, j), K in pairs.items():
        k = K(1j * W)
        for a, b in ((i, j), (j, i)):
            B[:, a, b] = k.real
            A[:, a, b] = Ainf[a, b] + k.imag / W
    return A, B, Ainf


def test_fit_radiation_assembles_the_pairs_into_one_state_space_model():
    """Heave (3,3), roll (4,4) and a sway-roll coupling (2,4) with (2,2): the assembled
    x' = A x + B nu, mu = C x has C (sI - A)^-1 B = the fitted K(s) (both (2,4) and (4,2)), is
    stable, its frequency errors are within the tolerance (1 %), and the uncoupled pairs are
    skipped."""
    K33, _ = _kernel([2e6], [0.4], [0.9])
    K44, _ = _kernel([5e7, 2e7], [0.1, 0.3], [0.6, 1.5])
    K22, _ = _kernel([1e6], [0.5], [1.2])
    K24, _ = _kernel([3e5], [0.5], [1.2])
    A, B, Ainf = _database({(2, 2): K33, (3, 3): K44, (1, 1): K22, (1, 3): K24})
    fit = fit_radiation(W, A, B, Ainf)
    rep = fit.report()
    assert set(rep["pairs"]) == {"22", "24", "33", "44"} and "11" in rep["skipped"]
    assert all(p["error_freq"] <= 0.01 for p in rep["pairs"].values())
    assert np.max(np.linalg.eigvals(fit.A).real) < 0
    assert rep["passivity"]["min_re_diag_rel"] >= -1e-9
    s = np.array([0.3j, 1.1j, 0.2 + 2.0j])
    ss = np.stack([fit.C @ np.linalg.solve(si * np.eye(fit.A.shape[0]) - fit.A, fit.B) for si in s])
    np.testing.assert_allclose(ss, fit.kernel(s), rtol=1e-9, atol=1e-9 * np.abs(ss).max())
    assert abs(ss[1, 1, 3]) > 0 and ss[1, 1, 3] == pytest.approx(ss[1, 3, 1])
    assert rep["states"] == sum(p["order"] * (1 if k[0] == k[1] else 2) for k, p in rep["pairs"].items())


def test_the_power_law_tail_continues_a_truncated_table():
    """A table ending just above a mode (modes at 1.2 and 2.2 rad/s, the shipped hull's 36
    frequencies up to 2.5 rad/s) leaves the numerical K(t) to the tail: the w^-2 tail from the
    last value misses the closed form by 35 % of its peak (measured), the power law with the
    exponent fitted to the last 4 frequencies (tail_exponent: 3.40, the mode's fall-off) by
    3.1 %; asserted 5 % and 30 %.  fit_radiation(tail=True) fits to the same continuation:
    its K(t) within 2 % of that transform (tol_time) and, like the transform, within 5 % of the
    closed form (measured 3.7 %, order 14; 2.8 % at order 16 before Re K >= 0 was imposed at w = 0
    and above the passivity grid, where that fit was not passive: Re K(0) -5e-5 of the peak)."""
    from osom.hydro.retardation import tail_exponent
    K, Kt = _kernel([1.0, 0.6], [0.25, 0.2], [1.2, 2.2])
    t = np.linspace(0.0, 2 * math.pi / W[0], 400)
    B = K(1j * W).real
    exact = np.abs(Kt(t)).max()
    p = float(tail_exponent(W, B))
    assert p == pytest.approx(3.40, abs=0.01)
    assert np.abs(retardation_numerical(t, W, B, tail_exponent=p) - Kt(t)).max() < 0.05 * exact
    assert np.abs(retardation_numerical(t, W, B) - Kt(t)).max() > 0.30 * exact
    A = np.zeros((len(W), 6, 6))
    Bm = np.zeros((len(W), 6, 6))
    for i in range(6):
        A[:, i, i], Bm[:, i, i] = K(1j * W).imag / W, B
    fit = fit_radiation(W, A, Bm, np.zeros((6, 6)), tail=True, tol=0.02, tol_time=0.02)
    pair = fit.pairs[(0, 0)]
    assert pair["tail_exponent"] == pytest.approx(p) and pair["error_time"] <= 0.02
    assert np.abs(pair["fit"].impulse(t) - Kt(t)).max() < 0.05 * exact
