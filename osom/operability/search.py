"""The limiting-Hs search of one (Tp, heading) cell: a bracketing bisection on Hs, started
from a prediction and kept monotone.

Every evaluated level h (all seeds) gives each criterion's estimator of the extreme
(:mod:`osom.operability.stats`); the level passes when every criterion holds.  Calm water
(h = 0) is the first level.  The search keeps ``lo``, the largest level that passed, and
``hi``, the smallest that failed, and proposes the next levels from a predicted crossing:
before any wave level the frequency-domain estimate (the smallest over the criteria),
afterwards each criterion's margin fitted over the evaluated levels (the same seeds at
every level, so a linear response's margin is a line in Hs and one with a second-order
part a parabola): between a pass and a fail the root of the parabola through them and the
nearest third level, above the last level the smaller root of the line through the last
two and the parabola through the last three (:meth:`CellSearch.crossing`), the smallest
over the criteria.

Rounds.  The first: with ``hs_min`` > 0 (the range of a brute-force grid) and an estimate
below hs_min + tol/2, the one level hs_min (a cell that fails there is "below hs_min", limit
0); else the pair p -/+ tol/2 around the estimate p (one level when p is within tol/2 of lo
or hs_max; no level below max(tol/2, 1 cm, hs_min)), so a good screening estimate closes
the bracket in one round.  Later rounds evaluate one level each (two levels in one round
cost as many runs as two rounds of one, and the second round's level is chosen knowing
the first's outcome): while no level has failed p + tol/2 (a fail expected; lo + tol when
p is within tol of lo) but no higher than max(UP lo, lo + 2 tol), UP = 2.5 (an extrapolation from
low levels is wild, and the highest levels cost the most); inside a bracket the side of p
that leaves the smaller bracket (lo + tol or hi - tol when p is within tol of an end), and
once an outcome went against the time-domain prediction never closer to an end than a
fifth of a bracket wider than 3 tol.  After three outcomes against it (the screening's
first-round misses do not count: it is only a start) the search falls back to plain
bisection, and upwards to steps twice the last one (at least 2 tol; doubling Hs when
nothing predicts a crossing).  No level is proposed at or above a level that failed.  It ends when hi - lo <=
tol (status "ok"), when hs_max passes ("above hs_max": the limit is at least hs_max), when
calm water already fails ("fails in calm water", limit 0), when hs_min fails ("below
hs_min", limit 0), after ``max_levels`` levels ("not converged"), or when a run fails
("failed: <reason>", a solver failure).  A run that stops because the model leaves its range
(the vessel's roll or pitch past ``vessel.angle_limit``) is no failure of the study: that sea
state is certainly not operable, so its level fails, with :data:`MODEL_RANGE` as a
criterion that failed there (the governing one when it is the lowest fail) and the run's
message kept (:attr:`CellSearch.model_range`).

A start from outside (``start``: the :class:`~osom.operability.Study` gives a cell the limits
of its finished neighbours) replaces the first round: the one level ``start`` (its miss is
no surprise).  After a fail there, start - tol (not below hs_min), so a limit within tol
below the start closes in two levels.  After a pass the cell's own prediction from that
level takes over (the upward round above: start + tol when the predicted crossing is below
it, else the crossing plus the margin), since a neighbour's limit low by more than tol would
otherwise be climbed in steps of tol; a limit within tol above the start then closes in two
levels when the prediction from one level is right, and in three when it overshoots (a
response growing faster than linearly in Hs, extrapolated as a line from one level).

A level stopped early (``record(..., stopped=)``: its seeds run in lock step were stopped
once a criterion's estimate over their extremes so far failed, which the finished runs'
estimate would too) fails with the criteria known to fail by then; only those criteria's
estimates (over the extremes so far: bounds, the finished runs' margins being at least as
negative) enter the fits, so the governing criterion of such a level is the lowest crossing
among the criteria that had failed when it stopped.

Bisection assumes that a level above a failing one fails too.  A pass above a fail (the
two levels of a pair, or any later level) is reported, not hidden: the status becomes
"non-monotone: pass at X m above a fail at Y m", the bracket is narrowed below the lowest
failing level, and the reported limit is the largest passing level below every fail.
"""
from __future__ import annotations

import math

import numpy as np

from .stats import estimate

__all__ = ["CellSearch", "MODEL_RANGE"]

#: the name of the outcome of a level at which a run left the model's range (a criterion-like
#: fail: the roll or pitch passed vessel.angle_limit)
MODEL_RANGE = "model range"

_ROUND = 1e-3            # m: levels are rounded to this (stable cache keys, no near-duplicates)
HS_FLOOR = 0.01          # m: no level below it (osom's cases take a sea below 1 cm for calm water)
UP = 2.5                 # upwards (no fail yet) no level above max(UP lo, lo + 2 tol)


def _r(h: float) -> float:
    return round(round(h / _ROUND) * _ROUND, 6)


def _first_fail(pts) -> int | None:
    """The index of the first (lowest) level of ``pts`` [(hs, margin), ...] that fails (margin < 0)."""
    return next((i for i, (_, m) in enumerate(pts) if m < 0), None)


def _bracket(pts) -> tuple:
    """(the highest passing level below the first failing one of ``pts`` [(hs, margin), ...]
    by hs, or None when the lowest fails; that failing level, or None when none fails: then
    the first is the highest level)."""
    f = _first_fail(pts)
    if f is None:
        return pts[-1][0], None
    return (pts[f - 1][0] if f > 0 else None), pts[f][0]


def _parabola_root(p0, p1, p2, a, b):
    """The smallest root in [a, b] of the parabola through the points (h, margin) p0, p1,
    p2 (a straight line when its curvature is negligible); None when it has none there."""
    (x0, y0), (x1, y1), (x2, y2) = sorted((p0, p1, p2))
    if not (x0 < x1 < x2):
        return None
    d01, d12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
    c2 = (d12 - d01) / (x2 - x0)
    # about x1: y = y1 + c1 (x - x1) + c2 (x - x1)^2
    c1 = d01 + c2 * (x1 - x0)
    w = x2 - x0
    if abs(c2) * w * w <= 1e-9 * (abs(c1) * w + abs(y1)):
        roots = [x1 - y1 / c1] if c1 != 0 else []
    else:
        disc = c1 * c1 - 4.0 * c2 * y1
        if disc < 0:
            return None
        q = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
        roots = ([q / c2] if q != 0 else []) + ([y1 / q] if q != 0 else [])
        roots = [x1 + r for r in roots]
    ok = [r for r in roots if a - 1e-12 <= r <= b + 1e-12 and math.isfinite(r)]
    return min(ok) if ok else None


class CellSearch:
    """The search state of one cell.  ``criteria``: bound criteria (name, limit, sense);
    ``calm``: {name: calm-water extreme}; ``fd``: {name: predicted limiting Hs (NaN/inf
    when none)}."""

    def __init__(self, criteria, calm: dict, fd: dict | None, tol: float = 0.1, hs_max: float = 4.0,
                 estimator="mpm", max_levels: int = 12, hs_min: float = 0.0, calm_series: dict | None = None,
                 start: float | None = None):
        self.criteria = list(criteria)
        self._criterion = {c.name: c for c in self.criteria}
        if len(self._criterion) < len(self.criteria):
            raise ValueError(f"criterion names must be unique, got {[c.name for c in self.criteria]}")
        # the series predictor: {criterion: calm-water records}, {h: {criterion: [records per seed]}}
        self.calm_series = {k: np.asarray(v, dtype=float) for k, v in (calm_series or {}).items() if v is not None}
        self.series: dict[float, dict] = {}
        self.errors: list[dict] = []          # the predictor against each level it predicted
        self._series_ok: dict[str, bool] = {}  # per criterion: the series predictor beat the margins' fit
        self._error_of: dict[int, float] = {}  # the latest measured error (m) per fit: from 1 or 2 levels
        self._memo: dict = {}
        self.tol, self.hs_max, self.estimator, self.max_levels = float(tol), float(hs_max), estimator, int(max_levels)
        self.hs_min = float(hs_min)
        if not (0.0 <= self.hs_min < self.hs_max):
            raise ValueError(f"hs_min = {hs_min!r} is out of range: allowed [0, hs_max = {self.hs_max:g}) m")
        self.fd = dict(fd or {})
        self.hs_floor = max(self.tol / 2, HS_FLOOR, self.hs_min)
        if start is not None and not (math.isfinite(float(start)) and float(start) >= 0):
            raise ValueError(f"start = {start!r} is out of range: allowed [0, inf) m or None")
        self.start = None if start is None else _r(min(max(float(start), self.hs_floor), self.hs_max))
        self.levels: dict[float, dict] = {}
        self.order: list[float] = []          # levels in the order they were evaluated
        self.brackets: list[tuple] = []       # (lo, hi) after each round: nested
        self.lo, self.hi = 0.0, None
        self.status: str | None = None
        self.non_monotone: list[tuple] = []
        self._expect: dict[float, bool] = {}
        self._surprises = 0
        self.model_range: dict[float, str] = {}   # {h: the message of a run stopped at the model's range}
        self._add(0.0, {c.name: [calm[c.name]] for c in self.criteria})
        if not self.levels[0.0]["passed"]:
            self.hi = 0.0
            self.status = "fails in calm water"

    # -- bookkeeping -------------------------------------------------------------------
    def _add(self, h: float, extremes: dict, out_of_range: str | None = None, stopped: list | None = None) -> None:
        est, failing = {}, []
        if stopped:
            # stopped early: the failing criteria's estimates over the seeds' extremes so
            # far (bounds: the finished runs' margins would be at least as negative), the
            # others unknown
            for name in stopped:
                c = self._criterion[name]
                est[name] = estimate(extremes[name], self.estimator, c.sense)
            failing = list(stopped)
        elif out_of_range is not None:
            # the level fails; its finished seeds' extremes are kept but not estimated over:
            # an estimate without the seed that left the range is not comparable with the
            # other levels' (the margins' fit and the predictor leave this level out)
            failing.append(MODEL_RANGE)
            self.model_range[h] = out_of_range
        else:
            for c in self.criteria:
                v, se = estimate(extremes[c.name], self.estimator, c.sense)
                est[c.name] = (v, se)
                if not c.holds(v):
                    failing.append(c.name)
        self.levels[h] = {"extremes": {k: list(map(float, v)) for k, v in extremes.items()}, "estimate": est,
                          "failing": failing, "passed": not failing, "stopped": bool(stopped)}
        self.order.append(h)
        self._memo.clear()

    # -- the series predictor ----------------------------------------------------------
    def _using(self, name: str):
        """The wave levels a criterion's series are predicted from: the criterion's own
        bracket's ends (its largest passing level below its first failing one, and that
        failing one) when it failed somewhere, else its two highest levels; only levels
        whose every seed's series is there, and only when the calm water's is."""
        if name not in self.calm_series:
            return ()
        pts = self.margins(name)
        lo, hi = _bracket(pts)
        if hi is None:
            cand = [h for h, _ in pts][-2:]
        else:
            cand = [hi] if lo is None else [lo, hi]
        return tuple(h for h in cand if h > 0 and name in self.series.get(h, {}))

    def _coefficients(self, name: str, using: tuple):
        """Per seed (a, b) of the records' wave part X(h) - C = a h + b h^2 through the
        levels ``using`` (one level: b = 0, the wave part scaled by h / h_a; two: the
        parabola through calm water and both, exact for a second-order response)."""
        key = ("coef", name, using)
        if key not in self._memo:
            C = self.calm_series[name]
            out = []
            for i in range(len(self.series[using[0]][name])):
                D = [self.series[h][name][i] - C for h in using]
                if len(using) == 1:
                    out.append((D[0] / using[0], 0.0))
                else:
                    (ha, hb), (Da, Db) = using, D
                    b = (Db / hb - Da / ha) / (hb - ha)
                    out.append((Da / ha - b * ha, b))
            self._memo[key] = out
        return self._memo[key]

    def _trusted(self, name: str) -> tuple:
        """The levels the series predictor uses for ``name``, () while the margins' fit is
        the better predictor: each new level measures both (:meth:`_measure`), and the
        criterion's crossing comes from the one whose latest error was the smaller (the
        series predictor until a level has measured it)."""
        return self._using(name) if self._series_ok.get(name, True) else ()

    def _governor(self) -> str:
        """The criterion whose crossing is the lowest: the one that governs the limit."""
        return min((c.name for c in self.criteria), key=lambda n: self.crossing(n)[0])

    @property
    def predicts(self) -> bool:
        """True when the governing criterion's (lowest) crossing comes from the series predictor."""
        if not any(self._trusted(c.name) for c in self.criteria):
            return False
        return bool(self._trusted(self._governor()))

    def _margin_fit(self, name: str, h: float) -> float:
        """The margins' fit at ``h``: the parabola through the three evaluated levels
        nearest to h (the line through two, when there are two)."""
        pts = sorted(self.margins(name), key=lambda p: abs(p[0] - h))[:3]
        out = 0.0
        for i, (xi, yi) in enumerate(pts):
            w = 1.0
            for j, (xj, _) in enumerate(pts):
                if j != i:
                    w *= (h - xj) / (xi - xj)
            out += w * yi
        return out

    @property
    def _margin(self) -> float:
        """The safety margin (m) a level is placed beyond a predicted limit: tol/2, or the
        series predictor's measured error (:meth:`_measure`) when that is larger: the
        latest error of the same kind of fit (from one level, or the parabola through two)
        as the one that predicts the governing criterion now, capped at 2 tol (a wilder
        level costs more than the miss it avoids).  A fit's error before this level is no
        guide to the next kind's: the parabola's first prediction gets tol/2."""
        if not self.predicts:
            return self.tol / 2
        name = self._governor()
        e = self._error_of.get(len(self._trusted(name)), 0.0)
        return min(max(self.tol / 2, e), 2 * self.tol)

    def predicted_extremes(self, name: str, h: float, using: tuple | None = None) -> list | None:
        """Each seed's extreme of criterion ``name`` at Hs ``h`` predicted from its records
        at the levels ``using`` (default :meth:`_using`): the calm-water records C (the
        crane's operation itself, the same at every Hs) plus the wave part, which scales
        with Hs in the linear range (the same seeds, so the same phases: the same
        realisation scaled), X(h) = C + a h + b h^2; None without series."""
        using = self._using(name) if using is None else tuple(using)
        if not using:
            return None
        c = self._criterion[name]
        C = self.calm_series[name]
        return [c.reduce(C + h * (a + b * h)) for a, b in self._coefficients(name, using)]

    def predicted_margin(self, name: str, h: float, using: tuple | None = None) -> float | None:
        """The margin of the estimator over the seeds' predicted extremes at ``h``."""
        x = self.predicted_extremes(name, h, using)
        if x is None:
            return None
        c = self._criterion[name]
        return c.headroom(estimate(x, self.estimator, c.sense)[0])

    def _series_crossing(self, name: str):
        """(the first Hs above the criterion's own last pass where its predicted margin is
        negative, bracketed?) or None without series: scanned in steps of tol/4 from that
        pass up to its first fail (or hs_max), then bisected to a tenth of a mm."""
        using = self._trusted(name)
        if not using:
            return None
        key = ("cross", name, using)
        if key in self._memo:
            return self._memo[key]
        lo, hi = _bracket(self.margins(name))
        bracketed = hi is not None
        top = hi if bracketed else self.hs_max
        a = top if lo is None else lo           # failing at its lowest level: no scan
        mg = lambda x: self.predicted_margin(name, x, using)         # noqa: E731
        step = self.tol / 4
        x0, x1, root = a, a, None
        while x0 < top - 1e-12:
            x1 = min(top, x0 + step)
            if mg(x1) < 0:
                root = x1
                break
            x0 = x1
        if root is None:
            out = (top if bracketed else math.inf), bracketed
        else:
            lo_, hi_ = x0, root
            while hi_ - lo_ > 1e-4:
                mid = 0.5 * (lo_ + hi_)
                if mg(mid) < 0:
                    hi_ = mid
                else:
                    lo_ = mid
            out = (hi_ if mg(lo_) >= 0 else lo_), bracketed
        self._memo[key] = out
        return out

    def _measure(self, h: float, extremes: dict) -> None:
        """The predictor against the real runs at a new level h (before it joins the fit):
        per criterion with series the predicted and the real margin, and that error as Hs
        (divided by the predicted margin's slope there): the bracket's safety margin is the
        error of the criterion predicted to govern (the lowest crossing), at least tol/2.
        The margins' fit is measured too: a criterion whose series prediction missed by
        more than the fit takes its crossing from the fit until a later level says
        otherwise (a response far from linear in Hs, e.g. a pressure clipped at
        cavitation, or a swing that saturates)."""
        pred = {}
        for c in self.criteria:
            using = self._using(c.name)
            if not using:
                continue
            pm = self.predicted_margin(c.name, h, using)
            am = c.headroom(estimate(extremes[c.name], self.estimator, c.sense)[0])
            d = self.tol / 10
            slope = (self.predicted_margin(c.name, h + d, using) - self.predicted_margin(c.name, max(h - d, 0.0), using)) \
                / (h + d - max(h - d, 0.0))
            dh = abs(am - pm) / abs(slope) if slope != 0 else math.inf
            fm = self._margin_fit(c.name, h)
            pred[c.name] = {"h": h, "criterion": c.name, "from": using, "predicted_margin": pm, "margin": am,
                            "error_hs": dh, "fit_margin": fm, "crossing": self.crossing(c.name)[0]}
        for name, e in pred.items():
            self._series_ok[name] = abs(e["margin"] - e["predicted_margin"]) <= abs(e["margin"] - e["fit_margin"])
        if pred:
            gov = min(pred.values(), key=lambda e: e["crossing"])
            gov["governing"] = True
            self.errors.extend(pred.values())
            if math.isfinite(gov["error_hs"]):       # per kind of fit (from one level or two)
                self._error_of[len(gov["from"])] = gov["error_hs"]

    @property
    def done(self) -> bool:
        """True when the cell's search has ended (found, out of range, or failed)."""
        return self.status is not None

    def margins(self, name: str) -> list[tuple[float, float]]:
        """(h, margin of the estimator to the limit) over the evaluated levels, by h."""
        c = self._criterion[name]
        return sorted((h, c.headroom(lv["estimate"][name][0])) for h, lv in self.levels.items()
                      if name in lv["estimate"])

    def crossing(self, name: str) -> tuple[float, bool]:
        """(Hs at which criterion ``name`` reaches its limit, bracketed?) from the
        evaluated levels, or its screening estimate with calm water alone.

        Between two levels that straddle the limit: the root there of the parabola through
        them and the nearest third level (the linear interpolation when there is no third
        level or the parabola is nearly straight); above the last level: the smaller of the
        roots beyond it of the line through the last two levels and of the parabola through
        the last three.  With the same seeds at every level a linear response's margin is
        linear in Hs (the parabola is then that line) and a response with a second-order
        part is a parabola to first order, so three levels predict it."""
        pts = self.margins(name)
        if pts[0][1] < 0:
            return 0.0, True
        sc = self._series_crossing(name)
        if sc is not None:
            return sc
        for i, ((h0, m0), (h1, m1)) in enumerate(zip(pts, pts[1:])):
            if m1 < 0 <= m0:
                lin = h0 + (h1 - h0) * m0 / (m0 - m1)
                near = [pts[j] for j in (i - 1, i + 2) if 0 <= j < len(pts)]
                if not near:
                    return lin, True
                third = min(near, key=lambda p: min(abs(p[0] - h0), abs(p[0] - h1)))
                r = _parabola_root((h0, m0), (h1, m1), third, h0, h1)
                return (lin if r is None else r), True
        if len(pts) == 1:
            if len(self.levels) > 1:
                # wave levels were run but none estimated this criterion (stopped early by
                # another, or past the model's range): nothing is known of it, and the
                # screening's estimate, only a start, is not brought back
                return math.inf, False
            v = self.fd.get(name, math.nan)
            return (v if v is not None and not math.isnan(v) else math.inf), False
        (h0, m0), (h1, m1) = pts[-2], pts[-1]
        lin = math.inf if m1 >= m0 else h1 + (h1 - h0) * m1 / (m0 - m1)
        r = _parabola_root(pts[-3], pts[-2], pts[-1], h1, math.inf) if len(pts) >= 3 else None
        return (lin if r is None else min(r, lin)), False

    def prediction(self) -> float:
        """The lowest Hs at which any criterion is predicted to reach its limit (m)."""
        return min((self.crossing(c.name)[0] for c in self.criteria), default=math.inf)

    # -- the search ------------------------------------------------------------------
    def propose(self) -> list[float]:
        """The levels to evaluate next (all seeds each); [] when the search has ended."""
        if self.done:
            return []
        lo, hi, tol = self.lo, self.hi, self.tol
        if hi is not None and hi - lo <= tol + 1e-9:
            self.status = self.status or "ok"
            return []
        if hi is None and lo >= self.hs_max - 1e-9:
            self.status = "above hs_max"
            return []
        if len(self.levels) >= self.max_levels:
            self.status = "not converged"
            return []
        if hi is not None and hi <= self.hs_min + 1e-9:
            self.status = "below hs_min"                 # the range's first level failed
            return []
        top = self.hs_max if hi is None else hi
        first = len(self.levels) == 1
        if self.start is not None and len(self.levels) <= 2:
            # a start from outside (the limits of the cell's neighbours, Study): one level
            # there (its miss is no surprise); after a fail one tol below it, so a limit
            # within tol below closes in two levels; after a pass the upward round below
            if first:
                return self._levels([self.start], lo, hi, top, count=False)
            if hi is not None:
                return self._levels([max(hi - tol, self.hs_min)], lo, hi, top, count=False)
        p = self.prediction()
        fallback = not math.isfinite(p) or self._surprises >= 3
        if first and self.hs_min > 0 and (not math.isfinite(p) or p - tol / 2 <= self.hs_min):
            cand = [self.hs_min]            # the range's first level: it fails where the estimate says
        elif first and math.isfinite(p):
            # the screening's estimate: a pair around it closes the bracket in one round
            if p + tol / 2 >= self.hs_max:
                cand = [self.hs_max] if p - tol / 2 <= lo else [p - tol / 2, self.hs_max]
            elif p - tol / 2 <= lo:
                cand = [lo + tol]
            else:
                cand = [p - tol / 2, p + tol / 2]
        elif hi is None:
            # upwards no more than to max(UP lo, lo + 2 tol): an extrapolation of the margins
            # from low levels is wild, and the highest levels cost the most (the runs take
            # the most steps); the series predictor's is not capped (its error is measured)
            cap = self.hs_max if self.predicts else min(self.hs_max, max(UP * lo, lo + 2 * tol))
            if fallback and math.isfinite(p) and lo > 0:
                # the prediction kept calling a fail that passed: steps twice the last
                # upward one (at least 2 tol), growing while they pass; doubling lo would
                # leap far above a limit the passes have just approached
                below = [h for h in self.order if 0 < h < lo and self.levels[h]["passed"]]
                step = lo - max(below) if below else lo
                cand = [min(self.hs_max, lo + max(2 * step, 2 * tol))]
            elif fallback:
                cand = [min(self.hs_max, max(2 * lo, lo + 2 * tol)) if lo > 0 else 0.5 * self.hs_max]
            elif p < lo + tol:
                cand = [lo + tol]                                            # a fail closes it
            else:
                cand = [min(cap, p + self._margin)]                          # a fail expected
        else:
            w = hi - lo
            if fallback:
                h = 0.5 * (lo + hi)
            elif p < lo + tol:
                h = lo + tol                                               # a fail expected
            elif p > hi - tol:
                h = hi - tol                                               # a pass expected
            else:                                  # the side that leaves the smaller bracket
                h = p + self._margin if p - lo < hi - p else p - self._margin
            if w > 3 * tol and self._surprises:    # after an outcome against the prediction:
                # at least a fifth of the bracket goes
                h = min(max(h, lo + 0.2 * w), hi - 0.2 * w)
            cand = [h]
        return self._levels(cand, lo, hi, top, count=not first, p=p)

    def _levels(self, cand, lo, hi, top, count: bool, p: float = math.nan) -> list[float]:
        """The candidate levels ``cand`` kept inside the bracket (lo, hi) and the range,
        rounded, new; with ``count`` each one's expected outcome (a pass below the
        prediction ``p``) is recorded against the time-domain predictor."""
        out = []
        for h in cand:
            h = max(h, self.hs_floor)
            h = _r(min(max(h, lo + _ROUND), top - (_ROUND if hi is not None else 0.0)))
            if lo < h and (hi is None or h < hi) and h not in self.levels and h not in out:
                out.append(h)
        if not out:                          # nothing strictly inside the bracket is left
            self.status = self.status or "ok"
            return []
        if count:                            # the time-domain predictor's record (the screening's
            for h in out:                    # estimate is only a start: its misses do not count)
                self._expect[h] = h < p
        return out

    def record(self, results: dict, series: dict | None = None, out_of_range: dict | None = None,
               stopped: dict | None = None) -> None:
        """Feed one round's outcomes: {h: {criterion: [extreme per seed]}}, and optionally
        the runs' records {h: {criterion: [records per seed]}} (:meth:`Criterion.series`)
        for the series predictor, and {h: message} for the levels at which a run stopped at
        the model's range (those fail; their other seeds' extremes are kept, their records
        are not used: a seed is missing), and {h: [criteria]} for the levels stopped early
        because those criteria certainly fail (their extremes so far are bounds)."""
        out_of_range = out_of_range or {}
        stopped = stopped or {}
        for h in sorted(results):
            if h in stopped and h not in out_of_range:
                self._add(h, results[h], stopped=stopped[h])
                if self._expect.pop(h, False):       # a pass was expected
                    self._surprises += 1
                continue
            if h in out_of_range:
                self._add(h, results[h], out_of_range[h])
                if self._expect.pop(h, False):       # a pass was expected
                    self._surprises += 1
                continue
            self._measure(h, results[h])
            self._add(h, results[h])
            got = {k: [np.asarray(x, dtype=float) for x in v] for k, v in ((series or {}).get(h) or {}).items()
                   if k in self.calm_series and v is not None and all(x is not None for x in v)}
            # records on another time grid than calm water's (a run cut short) predict nothing
            got = {k: v for k, v in got.items() if all(x.shape == self.calm_series[k].shape for x in v)}
            if got:
                self.series[h] = got
                self._memo.clear()
            exp = self._expect.pop(h, None)
            if exp is not None and exp != self.levels[h]["passed"]:
                self._surprises += 1
        fails = sorted(h for h, lv in self.levels.items() if not lv["passed"])
        passes = sorted(h for h, lv in self.levels.items() if lv["passed"])
        if fails:
            low_fail = fails[0]
            above = [h for h in passes if h > low_fail]
            for h in above:
                pair = (h, low_fail)
                if pair not in self.non_monotone:
                    self.non_monotone.append(pair)
            self.hi = low_fail
            self.lo = max((h for h in passes if h < low_fail), default=0.0)
        else:
            self.lo = max(passes)
        self.brackets.append((self.lo, self.hi))

    def fail(self, reason: str) -> None:
        """End the cell's search as failed, with the reason (a failed run)."""
        self.status = f"failed: {reason}"

    # -- the answer ------------------------------------------------------------------
    @property
    def hs_limit(self) -> float:
        """The largest Hs found to pass every criterion (m); NaN while running or failed."""
        if self.status is None or self.status.startswith("failed"):
            return math.nan
        return self.lo

    @property
    def final_status(self) -> str:
        """How the search ended, with the first non-monotone pair if one was seen."""
        s = self.status or "running"
        if self.non_monotone and not s.startswith("failed"):
            h, f = self.non_monotone[0]
            return f"non-monotone: pass at {h:g} m above a fail at {f:g} m ({s})"
        return s

    @property
    def governing(self) -> str:
        """The criterion that fails at the smallest failing level (of those failing there,
        the one whose own crossing is lowest; :data:`MODEL_RANGE` when a run left the
        model's range there); "" when none failed (limit >= hs_max)."""
        if self.hi is None or self.status is None or self.status.startswith("failed"):
            return ""
        failing = self.levels[self.hi]["failing"]
        if MODEL_RANGE in failing:
            return MODEL_RANGE
        return min(failing, key=lambda n: self.crossing(n)[0])
