"""The limiting-Hs search's cost (issue 16): levels counted on models with a closed-form
limit, and the range of a brute-force grid.

The model is tests/test_operability.py's oscillator (its per-seed largest displacement
scales exactly with Hs, the same seeds at every Hs), with an optional second-order part
b Hs^2 added to every seed's extreme: the estimator (mean + c s over seeds) of
Hs u_i + b Hs^2 is Hs M + b Hs^2 with M the estimator of the u_i, so the limit is the root
of b h^2 + M h = limit.  The screening's estimate is given as 0.3 of the exact limit: the
crane operation's screening is 0.05-0.8 of its limits (notes of issue 16), so the search
must not rely on it."""
from __future__ import annotations

import math

import numpy as np
import pytest

from osom.operability import CellSearch, Channel, Criterion, estimate
from test_operability import Oscillator, _drive

TOL, HS_MAX = 0.1, 4.0


@pytest.fixture(scope="module")
def osc():
    return Oscillator()


def _criterion(limit):
    return Criterion("heave", limit=limit, unit="m", stat="absmax", channels=(Channel("x", (("x", 1.0),)),))


def _limit_for(osc, exact, b):
    """The threshold whose closed-form limiting Hs is ``exact``."""
    return estimate(osc.unit_max, "mpm")[0] * exact + b * exact * exact


def _search(osc, exact, b=0.0, fd_factor=0.3, **kw):
    crit = _criterion(_limit_for(osc, exact, b))
    fd = None if fd_factor is None else {"heave": fd_factor * exact}
    s = CellSearch([crit], {"heave": 0.0}, fd, tol=TOL, hs_max=HS_MAX, **kw)
    proposed = []

    def value(h):
        proposed.append((h, s.lo, s.hi))
        return {"heave": [h * u + b * h * h for u in osc.unit_max]}

    _drive(s, value)
    return s, proposed


def _assert_found(s, exact):
    assert s.final_status == "ok"
    assert s.lo <= exact < s.hi and s.hi - s.lo <= TOL + 1e-9           # the bracket holds it, to tol
    for (lo0, hi0), (lo1, hi1) in zip(s.brackets, s.brackets[1:]):      # monotone: nested brackets
        assert lo1 >= lo0 and (hi0 is None or (hi1 is not None and hi1 <= hi0))


@pytest.mark.parametrize("exact", [1.3, 2.2, 2.7])
def test_no_level_is_extrapolated_far_above_the_largest_pass(osc, exact):
    """Upwards (no fail yet) a level is at most max(2.5 lo, lo + 2 tol): on today's main the
    line through the screening's low pair (0.3 of the limit) sent the search to 3.2 lo or
    higher (at the crane operation: to hs_max) before bisecting, the most expensive runs."""
    s, proposed = _search(osc, exact)
    _assert_found(s, exact)
    for h, lo, hi in proposed:
        if hi is None and lo > 0:
            assert h <= max(2.5 * lo, lo + 2 * TOL) + 1e-9, (h, lo)
    assert len(s.order) - 1 <= 5                     # wave levels: the pair, then at most three


@pytest.mark.parametrize("exact", [1.0, 2.2])
def test_a_second_order_response_is_bracketed_by_the_parabola(osc, exact):
    """Margins with a second-order part (as the payload's swing and the chamber pressures
    have, notes of issue 16): the parabola through three levels is the margin exactly, so
    the predicted crossing is the closed form (today's main interpolates linearly: 2e-4
    off at 1 m) and the search closes its bracket in at most 5 wave levels."""
    b = 0.3
    s, _ = _search(osc, exact, b=b)
    _assert_found(s, exact)
    x, bracketed = s.crossing("heave")
    # the closed form to 1e-9 relative: the parabola is the margin, only rounding is left
    assert bracketed and x == pytest.approx(exact, rel=1e-9)
    assert len(s.order) - 1 <= 5


def test_the_range_of_a_brute_force_grid_costs_one_level_outside_it(osc):
    """hs_min (the brute force's first grid level): a cell whose limit is below it is
    confirmed by the one level hs_min, with or without a screening estimate; a cell beyond
    hs_max by the one level hs_max; inside the range no level is below hs_min."""
    for fd_factor in (1.0, 0.3, None):
        s, _ = _search(osc, 0.3, fd_factor=fd_factor, hs_min=0.5)
        assert s.final_status == "below hs_min" and s.order == [0.0, 0.5]
        assert s.hs_limit == 0.0 and s.hi == 0.5 and s.governing == "heave"
    s = CellSearch([_criterion(1.0)], {"heave": 0.0}, {"heave": 9.0}, tol=TOL, hs_max=HS_MAX, hs_min=0.5)
    _drive(s, lambda h: {"heave": [0.1 * h]})
    assert s.final_status == "above hs_max" and s.order == [0.0, HS_MAX] and s.hs_limit == HS_MAX
    for exact in (0.55, 1.7):
        s, _ = _search(osc, exact, hs_min=0.5)
        _assert_found(s, exact)
        assert min(s.order[1:]) >= 0.5 and len(s.order) - 1 <= 4     # hs_min, then at most three
    with pytest.raises(ValueError, match="hs_min"):
        CellSearch([_criterion(1.0)], {"heave": 0.0}, None, tol=TOL, hs_max=HS_MAX, hs_min=HS_MAX)


def test_study_checks_hs_min():
    import osom
    from osom.operability import PayloadSwing, Study
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=6.0)
    for bad in (-0.1, 3.0, 4.0):
        with pytest.raises(ValueError, match=r"hs_min = .* allowed \[0, hs_max = 3\) m"):
            Study(case, [PayloadSwing(limit=0.05)], tp=[8.0], heading=[0.0], hs_max=3.0, hs_min=bad)


def test_cli_hs_min_reaches_the_study(capsys):
    import argparse
    from osom.operability import cli
    p = argparse.ArgumentParser()
    cli.add_parser(p.add_subparsers())
    args = p.parse_args(["operability", "crane_operation", "--hs-min", "0.5"])
    assert args.hs_min == 0.5 and p.parse_args(["operability", "crane_operation"]).hs_min == 0.0
    assert not args.no_predict and p.parse_args(["operability", "crane_operation", "--no-predict"]).no_predict
    args = p.parse_args(["operability", "crane_operation", "--hs-min", "9", "--no-progress"])
    assert args.fn(args) == 2                               # refused before any run
    assert "hs_min = 9.0 is out of range" in capsys.readouterr().err


# -- the series predictor: calm water + the wave part scaled with Hs -----------------------

def _series_model(osc, eps=0.0, cubic=0.0):
    """Per seed the channel's records at Hs h: a calm-water part C (a pendulum left swinging
    by the crane's moves, 0.15 m, not at the oscillator's period) plus the oscillator's
    linear wave part h u_i, plus optional weak nonlinearity: eps h^2 u_i^2 (a quadratic,
    drag-like part, which the parabola through two levels captures) and cubic h^3 u_i^3
    (which it does not)."""
    t = np.arange(0.0, osc.T, 0.1)
    C = 0.15 * np.cos(1.3 * t + 0.4)

    def records(h):
        return [(C + h * u + eps * (h * u) ** 2 + cubic * (h * u) ** 3)[None, :] for u in osc.unit_series]
    return C[None, :], records


def _exact_limit(crit, records, hs_max=HS_MAX):
    """The limiting Hs of the model itself: the first root of the estimator's margin over the
    seeds' true extremes, scanned in 5 mm steps and bisected to 1e-10 m."""
    m = lambda h: crit.headroom(estimate([crit.reduce(x) for x in records(h)], "mpm")[0])   # noqa: E731
    h = 0.005
    while m(h) >= 0:
        h += 0.005
        assert h < hs_max
    a, b = h - 0.005, h
    while b - a > 1e-10:
        a, b = (0.5 * (a + b), b) if m(0.5 * (a + b)) >= 0 else (a, 0.5 * (a + b))
    return 0.5 * (a + b)


def _series_search(osc, limit, calm, records, **kw):
    crit = _criterion(limit)
    s = CellSearch([crit], {"heave": crit.reduce(calm)}, {"heave": 0.3}, tol=TOL, hs_max=HS_MAX,
                   calm_series={"heave": calm}, **kw)
    while True:
        levels = s.propose()
        if not levels:
            return crit, s
        recs = {h: records(h) for h in levels}
        s.record({h: {"heave": [crit.reduce(x) for x in r]} for h, r in recs.items()},
                 {h: {"heave": r} for h, r in recs.items()})


@pytest.mark.parametrize("limit", [3.6, 6.0])          # m: limits near 1.2 and 2 m of Hs
def test_a_linear_wave_part_is_predicted_exactly_from_one_level(osc, limit):
    """A channel whose wave part is linear in Hs (the oscillator) on top of a calm-water part:
    from one level's records each seed's extreme at any Hs is C + (h/h_a)(x_a - C) reduced,
    the truth to rounding (1e-12 relative), so the search needs the level at hs_min and the
    two confirming levels around the predicted limit (a pass and a fail within tol), and its
    predicted crossing is the model's own limit to the bisection's 1e-4 m, from the first
    level already."""
    calm, records = _series_model(osc)
    crit = _criterion(limit)
    exact = _exact_limit(crit, records)
    assert 0.5 < exact < HS_MAX
    crit, s = _series_search(osc, limit, calm, records, hs_min=0.5)
    assert s.order[1] == 0.5                                    # the range's first level, then predicted
    for h in (0.7, 1.3, 2.9):
        got = s.predicted_extremes("heave", h, using=(0.5,))
        want = [crit.reduce(x) for x in records(h)]
        assert got == pytest.approx(want, rel=1e-12, abs=1e-14)
    _assert_found(s, exact)
    assert len(s.order) - 1 <= 3
    x, bracketed = s.crossing("heave")
    assert bracketed and abs(x - exact) < 2e-4
    assert all(e["error_hs"] < 1e-6 for e in s.errors)          # the measured error: rounding only
    # from the one level at 0.5 m alone the predicted limit is already the model's (a
    # 2.4-4x extrapolation), and the next level is placed tol/2 above it (a fail expected)
    s1 = CellSearch([crit], {"heave": crit.reduce(calm)}, None, tol=TOL, hs_max=HS_MAX, hs_min=0.5,
                    calm_series={"heave": calm})
    r = records(0.5)
    s1.record({0.5: {"heave": [crit.reduce(x) for x in r]}}, {0.5: {"heave": r}})
    x1, bracketed = s1.crossing("heave")
    assert not bracketed and abs(x1 - exact) < 2e-4
    assert s1.propose() == [round(x1 + TOL / 2, 3)]


@pytest.mark.parametrize("limit", [3.6, 6.0])
def test_a_weakly_nonlinear_wave_part_still_brackets_the_true_limit(osc, limit):
    """A wave part with quadratic and cubic terms (at the largest linear part there, about
    3.6 m at Hs 1.2 m and 6 m at 2 m: 5-9 % and 3-7 % of it): the prediction from one level misses (its error is measured against the next
    level and widens the margin), the parabola through two levels misses by the cubic part
    only, and the bracket still holds the model's true limit, to tol, in at most 4 wave
    levels."""
    eps, cubic = 0.015, 0.002
    calm, records = _series_model(osc, eps, cubic)
    crit = _criterion(limit)
    exact = _exact_limit(crit, records)
    crit, s = _series_search(osc, limit, calm, records, hs_min=0.5)
    _assert_found(s, exact)
    assert len(s.order) - 1 <= 4
    errs = [e["error_hs"] for e in s.errors]
    assert errs and max(errs) > 1e-4                            # nonlinear: the predictor is not exact
    # the parabola through two levels is closer than the line from one
    one = s.predicted_extremes("heave", s.hi, using=(0.5,))
    two = s.predicted_extremes("heave", s.hi, using=tuple(sorted(s.order[1:3])))
    true = [crit.reduce(x) for x in records(s.hi)]
    assert np.max(np.abs(np.subtract(two, true))) < np.max(np.abs(np.subtract(one, true)))


def test_cache_rows_keep_the_series_exactly_and_old_rows_still_read(tmp_path):
    """The cache's format 2 stores the series as base64 float64 (bit-exact); a format-1 row
    (extremes only, an older study's cache) is still read, and a search fed it falls back to
    the margins' fit for that level; so does a run whose records are on another time grid."""
    import json
    from osom.operability.study import _Cache
    cache = _Cache(tmp_path)
    x = np.random.default_rng(3).normal(size=(2, 7))
    cache.put("a", {"x.heave": 1.5, "s.heave": x, "error": None})
    back = cache.get("a")
    assert back["x.heave"] == 1.5 and np.array_equal(back["s.heave"], x) and "format" not in back
    assert json.loads((tmp_path / "a.json").read_text())["format"] == 2
    (tmp_path / "b.json").write_text(json.dumps({"x.heave": 0.25, "error": None}))      # format 1
    assert cache.get("b") == {"x.heave": 0.25, "error": None}
    crit = _criterion(1.0)
    s = CellSearch([crit], {"heave": 0.0}, None, tol=TOL, hs_max=HS_MAX, calm_series={"heave": np.zeros((1, 7))})
    s.record({1.0: {"heave": [0.25]}}, {1.0: {"heave": [None]}})         # no series: the margins' line
    assert not s.predicts and s.crossing("heave") == (pytest.approx(4.0), False)   # margin 1 - 0.25 h
    s.record({1.5: {"heave": [0.375]}}, {1.5: {"heave": [np.zeros((1, 6))]}})   # another time grid: ignored
    assert not s.predicts and s.series == {}
    for f in tmp_path.iterdir():
        f.unlink()


def test_the_benchmark_checks_each_cell_within_the_tables_own_tolerance():
    """benchmarks/bench_operability.py's compare(): a search limit 0.2 m below the brute
    force's bracket [1.0, 1.25) m is within one tolerance of a table run at tol 0.25 m and
    outside one of a table at tol 0.1 m (compare() had 0.1 m written in)."""
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_operability.py"
    spec = importlib.util.spec_from_file_location("bench_operability", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    brute = {"tp": [8.0], "headings_deg": [0.0], "grid": bench.GRID, "runs": 45, "wall_s": 450.0, "cpu_s": 450.0,
             "hs_limit": [[1.0]]}

    def table(tol):
        return {"tp": [8.0], "headings_deg": [0.0], "seeds": 3, "tol": tol, "hs_limit": [[0.8]], "n_levels": [[3]],
                "simulated_s": 3 * 3 * 60.0 + 180.0, "wall_s": 45.0, "cpu_s": 45.0}

    assert bench.compare(table(0.25), brute)["cells_within_one_tol"] == 1
    assert bench.compare(table(0.1), brute)["cells_within_one_tol"] == 0


def test_the_benchmarks_floor_counts_one_level_below_the_range_and_two_inside():
    """benchmarks/bench_operability.py's floor(): a cell below the range costs its one
    failing level, a cell inside it a passing level of every seed to t_end and its failing
    level, plus the calm water and screening once: 30 + (180 + 100) + (180 + 60) + 120 =
    670 s for a row of three cells with limits 0, 1.2 and 2.4 m."""
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_operability.py"
    spec = importlib.util.spec_from_file_location("bench_operability", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    total, below, inside, n = bench.floor([[0.0, 1.2, 2.4]], [[30.0, 100.0, 60.0]], pass_s=180.0, shared_s=120.0)
    assert (total, below, inside, n) == (670.0, 30.0, 520.0, 2)
    # a cell that passed up to hs_max (no failing level: 0 s) costs its one passing level
    assert bench.floor([[4.0]], [[0.0]], pass_s=180.0, shared_s=0.0) == (180.0, 0.0, 180.0, 1)


def test_the_cells_coordinates_are_refused_with_their_units(capsys):
    """A bad Tp or heading is named with its value as a plain number and its unit (the
    message showed the NumPy scalar's repr, np.float64(0.0), and no unit)."""
    import argparse
    import osom
    from osom.operability import PayloadSwing, Study, cli
    p = argparse.ArgumentParser()
    cli.add_parser(p.add_subparsers())
    args = p.parse_args(["operability", "crane_operation", "--tp", "0", "--no-progress"])
    assert args.fn(args) == 2
    assert "tp = 0.0 is out of range: allowed (0, inf) s" in capsys.readouterr().err
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=20.0)
    with pytest.raises(ValueError, match=r"^heading = nan is out of range: allowed \[-6.28319, 6.28319\] rad \(one turn"):
        Study(case, [PayloadSwing(limit=0.5)], tp=[8.0], heading=[float("nan")])


def test_a_pessimistic_prediction_falls_back_to_growing_steps_not_to_doubling():
    """A concave response (each seed's extreme as sqrt(Hs)): the margins' line through the
    last two levels calls a fail too early, three times a pass follows; the search then steps
    up by twice its last upward step (2.302 + 2 x 0.320 = 2.942 m, a fail), not to twice the
    last pass (4.0 m), and closes the bracket in 8 wave levels (10 with doubling: 4.0, 3.151,
    2.726, 2.514, 2.408, 2.355 m after the third pass)."""
    crit = _criterion(1.0)
    s = CellSearch([crit], {"heave": 0.0}, {"heave": 0.5}, tol=TOL, hs_max=HS_MAX, hs_min=0.5)
    _drive(s, lambda h: {"heave": [(h / 2.2) ** 0.5 * u for u in (0.95, 1.0, 1.05)]})
    assert s.final_status == "ok" and s.hi - s.lo <= TOL + 1e-9 and s._surprises == 3
    passes = [h for h in s.order[1:] if s.levels[h]["passed"]]
    third = passes[3]                                 # 0.5 m, then three surprising passes
    nxt = s.order[s.order.index(third) + 1]
    assert nxt == pytest.approx(third + 2 * (third - passes[2]), abs=1e-3) and nxt < 2 * third
    assert not s.levels[nxt]["passed"] and len(s.order) - 1 == 8
