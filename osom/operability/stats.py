"""Extremes over seeds: one estimator of a criterion's extreme for the operation's duration
from the extremes of a few realisations (seeds) of the same sea state.

Each seed's extreme x_i (i = 1..n) is one draw of the operation's extreme.  The estimators:

``"mpm"``          the most probable extreme: the mode of a Gumbel distribution fitted to the
                   x_i by the method of moments (scale beta = s sqrt(6) / pi, location
                   u = mean - 0.5772 beta: the mode is u);
``("quantile", q)`` the q-quantile of that Gumbel fit, u - beta ln(-ln q) (e.g. q = 0.9);
``"mean"``         the mean of the x_i (the expected extreme);
``"max"``          the largest x_i (the worst seed).

For a criterion whose extreme is a minimum (sense "min"), the fit is to -x_i (Gumbel for
minima), so "mpm" is the most probable minimum and ("quantile", 0.9) the value the minimum
stays above with probability 0.9.

The spread reported is the estimator's standard error: for the Gumbel estimators
mean + c s, the first-order (delta-method) error with the fitted Gumbel's skewness
(1.1395) and kurtosis (5.4): SE^2 = s^2 / n [1 + c gamma1 + c^2 (kappa - (n - 3) / (n - 1)) / 4];
for "mean" s / sqrt(n); for "max" none (NaN).  One seed gives its own extreme, spread NaN.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["estimate", "estimator_name", "check_estimator", "monotone"]

EULER_GAMMA = 0.5772156649015329
GUMBEL_SKEW = 1.1395470994046487        # 12 sqrt(6) zeta(3) / pi^3
GUMBEL_KURT = 5.4                        # 3 + 12/5


def check_estimator(est):
    """The estimator, checked: 'mpm', 'mean', 'max' or ('quantile', q) with 0 < q < 1."""
    if est in ("mpm", "mean", "max"):
        return est
    if isinstance(est, (tuple, list)) and len(est) == 2 and est[0] == "quantile":
        q = float(est[1])
        if not 0.0 < q < 1.0:
            raise ValueError(f"estimator = ('quantile', {q!r}): q is out of range: allowed (0, 1)")
        return ("quantile", q)
    raise ValueError(f"estimator = {est!r} is unknown: allowed 'mpm', 'mean', 'max', ('quantile', q)")


def estimator_name(est) -> str:
    est = check_estimator(est)
    return est if isinstance(est, str) else f"quantile {est[1]:g}"


def _coefficient(est) -> float:
    """c in mean + c s for the Gumbel estimators (maxima)."""
    beta = math.sqrt(6.0) / math.pi
    if est == "mpm":
        return -EULER_GAMMA * beta
    q = est[1]
    return beta * (-math.log(-math.log(q)) - EULER_GAMMA)


def monotone(est, n: int) -> bool:
    """Whether the estimator over ``n`` seeds never falls when one seed's extreme grows
    (so an estimate over lower bounds of the extremes is a lower bound of the estimate):
    'mean' and 'max' always; mean + c s when |c| <= 1/sqrt(n), since d/dx_i = 1/n +
    c (x_i - m) / ((n - 1) s) and |x_i - m| / s <= (n - 1)/sqrt(n): 'mpm' (c = -0.450) for
    n <= 4, not for n >= 5; ('quantile', 0.9) (c = 1.30) for no n >= 2."""
    est = check_estimator(est)
    if est in ("mean", "max") or n <= 1:
        return True
    return abs(_coefficient(est)) <= 1.0 / math.sqrt(n) + 1e-12


def estimate(values, est="mpm", sense: str = "max") -> tuple[float, float]:
    """(estimate, standard error) of the extreme from the seeds' extremes ``values``.

    NaN values (failed runs) are not allowed: the caller fails the cell instead."""
    est = check_estimator(est)
    x = np.asarray(values, dtype=float).ravel()
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError(f"the seeds' extremes must be finite numbers, got {x.tolist()}")
    sign = 1.0 if sense == "max" else -1.0
    y = sign * x
    n = y.size
    if est == "max":
        return float(sign * y.max()), math.nan
    m = float(y.mean())
    if n == 1:
        return float(sign * m), math.nan
    s = float(y.std(ddof=1))
    if est == "mean":
        return float(sign * m), s / math.sqrt(n)
    c = _coefficient(est)
    var = s * s / n * (1.0 + c * GUMBEL_SKEW + c * c * (GUMBEL_KURT - (n - 3.0) / (n - 1.0)) / 4.0)
    return float(sign * (m + c * s)), math.sqrt(max(var, 0.0))
