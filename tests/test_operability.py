"""Operability (issue 16): criteria, seed statistics, the Hs search, the screening's
extremes, and the study on process pools, threads and Dask with its cache.

The search is tested against a model with a closed-form answer: a linear oscillator
(natural period 9 s, damping ratio 0.05) driven by the sea's elevation, whose per-seed
largest displacement scales exactly with Hs (the same seeds at every Hs), so its limiting
Hs is limit / (the estimator at Hs = 1 m)."""
from __future__ import annotations

import math
import os
import pickle
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import osom
from osom.operability import (Cavitation, Channel, CellSearch, Criterion, Custom, DPHeading, DPPosition, EndStops,
                              MaxTension, PayloadSwing, ReliefMargin, Study, WireSlack, crane_operation_criteria,
                              estimate, rice_mpm, to_netcdf)
from osom.operability.stats import EULER_GAMMA
from osom.results import Results


# -- seed statistics ----------------------------------------------------------------------

def test_gumbel_estimators_and_their_standard_error():
    x = [1.0, 2.0, 4.0]
    m, s = np.mean(x), np.std(x, ddof=1)
    beta = s * math.sqrt(6) / math.pi
    assert estimate(x, "mpm")[0] == pytest.approx(m - EULER_GAMMA * beta, rel=1e-12)
    assert estimate(x, ("quantile", 0.9))[0] == pytest.approx(m - EULER_GAMMA * beta - beta * math.log(-math.log(0.9)),
                                                              rel=1e-12)
    assert estimate(x, "max") == (4.0, pytest.approx(math.nan, nan_ok=True))
    assert estimate(x, "mean")[0] == pytest.approx(m)
    # minima: the Gumbel fit to -x
    assert estimate(x, "mpm", sense="min")[0] == pytest.approx(m + EULER_GAMMA * beta, rel=1e-12)
    assert math.isnan(estimate([3.0], "mpm")[1]) and estimate([3.0], "mpm")[0] == 3.0
    with pytest.raises(ValueError, match="quantile"):
        estimate(x, ("quantile", 1.5))
    # over 4000 repetitions of n = 10 Gumbel(5, 2) draws: the estimator's mean is the mode 5
    # plus the known bias of s (E s = c4 sigma), within 4 Monte Carlo errors; its spread is
    # the delta-method standard error within 10 % (first order at n = 10: a few %; the
    # Monte Carlo error of a spread from 4000 draws is 1.1 %)
    rng = np.random.default_rng(1)
    n = 10
    draws = rng.gumbel(5.0, 2.0, size=(4000, n))
    ests = np.array([estimate(d, "mpm")[0] for d in draws])
    ses = np.array([estimate(d, "mpm")[1] for d in draws])
    sigma = 2.0 * math.pi / math.sqrt(6)
    c4 = math.sqrt(2 / (n - 1)) * math.gamma(n / 2) / math.gamma((n - 1) / 2)
    bias = EULER_GAMMA * math.sqrt(6) / math.pi * sigma * (1 - c4)
    assert abs(np.mean(ests) - (5.0 + bias)) < 4 * np.std(ests) / math.sqrt(len(ests))
    assert np.sqrt(np.mean(ses ** 2)) == pytest.approx(np.std(ests), rel=0.10)


# -- criteria -----------------------------------------------------------------------------

def _results(t, **series):
    names = list(series)
    rec = np.column_stack([t] + [series[n] for n in names])
    return Results(rec, (), (), names, ["-"] * len(names), case="synthetic")


def test_criteria_statistics_windows_and_norm():
    t = np.linspace(0, 10, 1001)
    res = _results(t, a=np.sin(t), b=2 + np.cos(t), c=np.where(t > 5, 3.0, 0.0))
    ch = lambda n: Channel(n, ((n, 1.0),))          # noqa: E731
    assert Criterion("x", 1.0, stat="max", channels=(ch("a"),)).value(res) == pytest.approx(1.0, abs=1e-4)
    assert Criterion("x", 1.0, stat="min", channels=(ch("b"),)).value(res) == pytest.approx(1.0, abs=1e-4)
    assert Criterion("x", 1.0, stat="max", channels=(ch("c"),), window=(0, 4)).value(res) == 0.0
    dev = Criterion("x", 1.0, stat="dev", channels=(ch("b"),), window=(0, 2 * math.pi)).value(res)
    assert dev == pytest.approx(1.0, abs=2e-3)                      # about the window's mean, 2
    nrm = Criterion("x", 1.0, stat="absmax", combine="norm", channels=(ch("a"), Channel("b", (("b", 1.0),), 1.0, 2.0)))
    assert nrm.value(res) == pytest.approx(1.0, abs=1e-9)           # sqrt(sin^2 + cos^2)
    each = Criterion("x", 0.5, stat="absmax", channels=(ch("a"), ch("c")))
    assert each.value(res) == 3.0 and not each.holds(3.0) and each.headroom(3.0) == -2.5
    low = Criterion("x", 1.5, sense="min", stat="min", channels=(ch("b"),))
    assert low.holds(1.6) and not low.holds(1.4)
    with pytest.raises(ValueError, match="window"):
        Criterion("x", 1.0, channels=(ch("a"),), window=(5, 2))
    with pytest.raises(ValueError, match="holds no record"):
        Criterion("x", 1.0, channels=(ch("a"),), window=(20, 30)).value(res)
    with pytest.raises(ValueError, match="identifier"):
        Criterion("bad name", 1.0)


def _peak_a(res):
    return float(np.max(res["a"]))


def test_custom_criterion_and_pickling():
    t = np.linspace(0, 1, 11)
    res = _results(t, a=t * 2)
    c = Custom("peak", limit=1.5, fn=_peak_a)
    assert c.value(res) == 2.0 and not c.holds(2.0) and c.fd_parts() == [] and not c.linear
    assert pickle.loads(pickle.dumps(c)).value(res) == 2.0


def test_crane_operation_criteria_bind_to_the_case():
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=60.0)
    crit = {c.name: c for c in crane_operation_criteria(case)}
    assert crit["slack"].limit == pytest.approx(0.1 * 20e3 * 9.81)              # DNV-RP-H103: 10 % of m g
    hp = crit["relief_hp_relief"]
    assert hp.limit == pytest.approx(250e5 - 10e5, rel=1e-9)                    # p_crack less 10 bar
    assert {c.label for c in hp.channels} == {f"{n}.p" for n in ("hp_pump_out", "hp_supply", "boom_a", "boom_b",
                                                                 "jib_a", "jib_b")}
    assert {c.label for c in crit["relief_lp_relief"].channels} == {"lp_pump_out.p", "lp_supply.p", "slew_a.p",
                                                                    "slew_b.p"}
    # the crane operation's stops: boom 0..60 deg, jib -90..0 deg (the slew has none)
    assert sorted(c.label for c in crit["end_stops"].channels) == ["q2-q2_min", "q2_max-q2", "q3-q3_min", "q3_max-q3"]
    assert crit["cavitation"].limit == case.fluid.p_cav
    assert crit["swing"].linear and not crit["slack"].linear and not crit["end_stops"].linear
    assert crit["swing"].window[0] == pytest.approx(47.6555 + 3.0, abs=1e-3)   # 3 s after the jib's schedule ends
    assert pickle.loads(pickle.dumps(list(crit.values())))[0].limit == crit["slack"].limit
    with pytest.raises(ValueError, match="swl"):
        MaxTension().bind(case)
    with pytest.raises(ValueError, match="not a relief_valve"):
        ReliefMargin(valve="hp_pump").bind(case)
    with pytest.raises(ValueError, match="fraction"):
        WireSlack(fraction=1.5).bind(case)
    with pytest.raises(ValueError, match="t_end"):
        crane_operation_criteria(osom.cases.crane_operation(hs=1.0, t_end=40.0))


# -- extremes of the screening --------------------------------------------------------------

def test_rice_mpm_is_rayleighs_for_a_stationary_response():
    sigma, period, T, dt = 0.7, 8.0, 3600.0, 0.5
    n = int(T / dt)
    x = rice_mpm(np.full(n, sigma), np.full(n, sigma * 2 * math.pi / period), dt)
    assert x == pytest.approx(sigma * math.sqrt(2 * math.log(T / period)), rel=1e-9)
    x2 = rice_mpm(np.full(n, sigma), np.full(n, sigma * 2 * math.pi / period), dt, sides=2)
    assert x2 == pytest.approx(sigma * math.sqrt(2 * math.log(2 * T / period)), rel=1e-9)
    assert rice_mpm(np.full(4, sigma), np.full(4, sigma * 2 * math.pi / period), dt) == sigma   # < 1.65 crossings


# -- the search against a closed-form answer ------------------------------------------------

class Oscillator:
    """x'' + 2 zeta wn x' + wn^2 x = wn^2 eta(t): heave of a buoy following the waves,
    steady state for a seeded JONSWAP sea of 60 components over 1200 s."""

    def __init__(self, tp=8.0, tn=9.0, zeta=0.05, T=1200.0, seeds=(0, 1, 2)):
        self.wn, self.zeta, self.T = 2 * math.pi / tn, zeta, T
        t = np.arange(0.0, T, 0.1)
        self.unit_max, self.unit_series = [], []          # per seed: |x| max, x(t) at Hs 1 m
        for s in seeds:
            sea = osom.waves.Sea(hs=1.0, tp=tp, nw=60, seed=s, discretisation="equal_energy")
            c = sea.components
            H = self.rao(c["omega"])
            x = np.zeros_like(t)
            for w, a, ph, h in zip(c["omega"], c["amplitude"], c["phase"], H):
                x += a * np.abs(h) * np.cos(w * t + ph + np.angle(h))
            self.unit_max.append(float(np.max(np.abs(x))))
            self.unit_series.append(x)
        
    def rao(self, w):
        return self.wn ** 2 / (self.wn ** 2 - w ** 2 + 2j * self.zeta * self.wn * w)

    def extremes(self, hs):
        return [hs * m for m in self.unit_max]

    def fd_estimate(self, limit):
        """Rayleigh MPM of |x| over T from the RAO and the JONSWAP spectrum."""
        w = np.linspace(0.2, 4.0, 4000)
        S = osom.waves.jonswap(w, 1.0, 8.0)
        m0 = np.trapezoid(S * np.abs(self.rao(w)) ** 2, w)
        m2 = np.trapezoid(w ** 2 * S * np.abs(self.rao(w)) ** 2, w)
        N = 2 * self.T / (2 * math.pi * math.sqrt(m0 / m2))
        return limit / (math.sqrt(m0) * math.sqrt(2 * math.log(N)))


def _drive(search, value_of):
    while True:
        levels = search.propose()
        if not levels:
            return
        search.record({h: value_of(h) for h in levels})


@pytest.mark.parametrize("screening", [True, False])
def test_search_finds_the_closed_form_limit_within_tol(screening):
    osc = Oscillator()
    crit = Criterion("heave", limit=1.2, unit="m", stat="absmax", channels=(Channel("x", (("x", 1.0),)),))
    exact = crit.limit / estimate(osc.unit_max, "mpm")[0]
    fd = {"heave": osc.fd_estimate(crit.limit)} if screening else None
    s = CellSearch([crit], {"heave": 0.0}, fd, tol=0.1, hs_max=4.0)
    _drive(s, lambda h: {"heave": osc.extremes(h)})
    assert s.final_status == "ok"
    assert s.lo <= exact < s.hi and s.hi - s.lo <= 0.1 + 1e-9        # the bracket holds the answer, to tol
    assert s.hs_limit == s.lo and s.governing == "heave"
    for (lo0, hi0), (lo1, hi1) in zip(s.brackets, s.brackets[1:]):  # monotone: nested brackets
        assert lo1 >= lo0 and (hi0 is None or (hi1 is not None and hi1 <= hi0))
    x, bracketed = s.crossing("heave")
    assert bracketed and x == pytest.approx(exact, rel=1e-9)        # exactly linear in Hs
    if screening:                                                   # the Rayleigh estimate is close
        assert abs(fd["heave"] - exact) < 0.25 * exact
        assert len(s.order) - 1 <= 3


def test_search_reports_a_pass_above_a_fail():
    """A criterion that fails in a pocket 1.0 <= Hs < 1.5 and passes above it up to 2.5:
    the screening's estimate 1.5 puts the first pair across the pocket's upper edge."""
    crit = Criterion("pocket", limit=1.0, stat="max", channels=(Channel("x", (("x", 1.0),)),))

    def value(h):
        v = 2.0 if 1.0 <= h < 1.5 else (0.5 if h < 2.5 else 2.0)
        return {"pocket": [v, v]}

    s = CellSearch([crit], {"pocket": 0.0}, {"pocket": 1.5}, tol=0.1, hs_max=4.0)
    _drive(s, value)
    assert s.non_monotone and s.non_monotone[0][0] > s.non_monotone[0][1]
    assert s.final_status.startswith("non-monotone: pass at 1.55 m above a fail at 1.45 m")
    assert s.hs_limit < 1.0 <= s.hi and s.hi - s.lo <= 0.1 + 1e-9   # the limit below the pocket


def test_search_ends_above_range_and_in_calm_water():
    crit = Criterion("x", limit=1.0, stat="max", channels=(Channel("x", (("x", 1.0),)),))
    s = CellSearch([crit], {"x": 0.0}, {"x": 9.0}, tol=0.1, hs_max=4.0)
    _drive(s, lambda h: {"x": [0.1 * h]})
    assert s.final_status == "above hs_max" and s.hs_limit == 4.0 and s.governing == "" and s.order == [0.0, 4.0]
    s = CellSearch([crit], {"x": 2.0}, None, tol=0.1, hs_max=4.0)
    assert s.done and s.hs_limit == 0.0 and s.final_status == "fails in calm water" and s.governing == "x"
    # an estimate near calm water: no level below tol/2 (nor 1 cm, calm water for osom's cases)
    s = CellSearch([crit], {"x": 0.0}, {"x": 0.052}, tol=0.1, hs_max=4.0)
    assert s.propose() == [0.05, 0.102]


# -- the study on osom runs ---------------------------------------------------------------

def _short_study(params=None, **kw):
    """The crane operation cut to the start of its boom lift (6 s), following and head seas,
    2 seeds (calm water passes every criterion; the swing governs near 1 m); ``params``
    overrides the case's parameters."""
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=6.0)
    if params:
        case = case.with_params(params)
    crit = [PayloadSwing(limit=0.05, window=(2.0, 6.0)), DPPosition(limit=0.05, window=(2.0, 6.0)),
            Cavitation(p_min=0.1e5, window=(2.0, 6.0)), EndStops(window=(4.0, 6.0)), WireSlack(window=(2.0, 6.0)),
            DPHeading(limit=1e-3, window=(2.0, 6.0))]
    kw.setdefault("progress", False)
    kw.setdefault("screening", False)           # the screening is tested on the crane's hold, not here
    return Study(case, crit, tp=[8.0], heading=[0.0, math.pi], seeds=2, tol=0.25, hs_max=3.0, **kw)


_INTERRUPT = {"after": None, "calls": 0}


def _interrupting(res):
    _INTERRUPT["calls"] += 1
    if _INTERRUPT["after"] is not None and _INTERRUPT["calls"] > _INTERRUPT["after"]:
        raise KeyboardInterrupt
    return 0.0


@pytest.mark.slow
def test_study_same_table_on_pool_threads_dask_and_resumes_from_its_cache(tmp_path):
    distributed = pytest.importorskip("distributed")
    ref = _short_study()
    ds = ref.run()
    assert np.isfinite(ds.hs_limit.values).all() and set(ds.governing.values.ravel()) <= {c.name for c in ref.criteria}
    assert (ds.n_levels.values >= 1).all() and ref.runs == int(ds.n_levels.sum()) * 2 + 1   # + the calm run
    with ThreadPoolExecutor(2) as ex:
        dt = _short_study(executor=ex).run()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        dd = _short_study(executor=client.get_executor()).run()
    for other in (dt, dd):
        for v in ("hs_limit", "hs_fail", "levels", "passed", "extreme", "fd_limit"):
            np.testing.assert_array_equal(ds[v].values, other[v].values)
        assert (ds.governing.values == other.governing.values).all()
    # the cache: an interrupted study resumes without rerunning what finished
    def with_custom(**kw):
        st = _short_study(cache=tmp_path / "cache", executor=ThreadPoolExecutor(1), **kw)
        st.criteria.append(Custom("zero", limit=1.0, fn=_interrupting))
        st.metrics.criteria = st.criteria
        return st
    _INTERRUPT.update(after=5, calls=0)                               # the calm run and 4 wave runs
    first = with_custom()
    with pytest.raises(KeyboardInterrupt):
        first.run()
    stored = len(list((tmp_path / "cache").glob("*.json")))
    # every finished wave run, not the calm one (at least the 4 whose metrics ran before the
    # interrupt; with early stopping a stopped run calls no metrics, so more may have run)
    assert stored == first.runs - 1 >= 4
    _INTERRUPT.update(after=None, calls=0)
    second = with_custom()
    d2 = second.run()
    assert second.cached == stored and second.runs == 1 + int(d2.n_levels.sum()) * 2 - stored
    third = with_custom()
    d3 = third.run()
    assert third.runs == 1 and third.cached == int(d3.n_levels.sum()) * 2   # only the calm-water reference
    np.testing.assert_array_equal(d2.hs_limit.values, d3.hs_limit.values)
    np.testing.assert_array_equal(d2.hs_limit.values, ds.hs_limit.values)
    # netCDF round trip (written atomically)
    path = to_netcdf(d3, tmp_path / "table.nc")
    import xarray as xr
    with xr.open_dataset(path) as back:
        np.testing.assert_array_equal(back.hs_limit.values, d3.hs_limit.values)
        assert list(back.governing.values.ravel()) == list(d3.governing.values.ravel())
        assert back.heading.attrs["units"] == "rad" and back.hs_limit.attrs["units"] == "m"
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]


def test_a_failed_run_fails_its_cell_not_the_study():
    st = _short_study(executor=ThreadPoolExecutor(2))
    st.criteria.append(Custom("boom", limit=1.0, fn=_fails_at_high_sea))
    st.metrics.criteria = st.criteria
    ds = st.run()
    status = ds.status.values.ravel()
    failed = [s for s in status if s.startswith("failed")]
    assert failed and all("sea too rough for this test" in s for s in failed)
    assert np.isnan(ds.hs_limit.values.ravel()[[s.startswith("failed") for s in status]]).all()


def test_a_run_past_the_model_range_fails_its_level_not_its_cell():
    """A run stopped at vessel.angle_limit is a sea state that is not operable, not a failed
    study: the level fails with the governing criterion "model range" and the run's message
    kept, in the search and in the brute force alike.  The short crane operation heels
    0.0799 rad in calm water (the payload on the boom) and its largest |roll| grows by about
    0.004 rad per metre of Hs (measured: 0.0818 rad at Hs 0.5 m, 0.0838 at 1 m), so an angle
    limit of 0.0812 rad stops runs from about Hs 0.3 m: the levels from 0.5 m fail by it (the
    swing would fail at 0.5 m too; a level with a seed past the model's range is not
    estimated over, its outcome is the model's range) and the limit is 0.25 m, the search's
    and the brute force's."""
    from osom.operability import MODEL_RANGE
    st = _short_study({"vessel.angle_limit": 0.0812}, executor=ThreadPoolExecutor(2))
    ds = st.run()
    status, gov = ds.status.values.ravel(), ds.governing.values.ravel()
    assert not [s for s in status if s.startswith("failed")], status
    assert list(gov) == [MODEL_RANGE] * 2
    assert all("outside the model's range" in m and "vessel.angle_limit" in m for m in ds.model_range.values.ravel())
    lim, fail = ds.hs_limit.values.ravel(), ds.hs_fail.values.ravel()
    assert np.all((lim > 0.1) & (lim < 0.5) & (fail - lim <= 0.25 + 1e-9))     # found to tol (0.25 m)
    # a stopped run counts the seconds it simulated (less than the 6 s of a whole one)
    assert 0 < st.sim_seconds < 6.0 * st.runs
    bf = st.brute_force([0.25, 0.5, 0.75, 1.0])
    # the brute force's runs past the range count their seconds up to there, as the search's
    n_bf = 2 * 4 * 2
    assert 6.0 * 2 * 2 < bf.attrs["simulated_seconds_all_runs"] < 6.0 * n_bf
    assert bf.attrs["simulated_seconds_all_runs"] == pytest.approx(bf.attrs["simulated_seconds"])   # none cached
    assert np.isfinite(bf.hs_limit.values).all()                             # no cell failed
    assert (bf.passed.values[..., 1:] == 0).all()                            # from 0.5 m: out of range
    np.testing.assert_array_less(np.abs(bf.hs_limit.values.ravel() - lim), 0.25 + 1e-9)


def _fails_at_high_sea(res):
    if np.max(np.abs(res["vessel.sea_elevation"])) > 0.3:
        raise RuntimeError("sea too rough for this test")
    return 0.0


def test_study_checks_its_arguments():
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=6.0)
    crit = [PayloadSwing(limit=0.05)]
    with pytest.raises(ValueError, match="tp"):
        Study(case, crit, tp=[-1.0], heading=[0.0])
    with pytest.raises(ValueError, match="tol"):
        Study(case, crit, tp=[8.0], heading=[0.0], tol=0.0)
    with pytest.raises(ValueError, match="hs_max"):
        Study(case, crit, tp=[8.0], heading=[0.0], hs_max=0.05)
    with pytest.raises(ValueError, match="seeds"):
        Study(case, crit, tp=[8.0], heading=[0.0], seeds=0)
    with pytest.raises(ValueError, match="estimator"):
        Study(case, crit, tp=[8.0], heading=[0.0], estimator="median")
    with pytest.raises(ValueError, match="hs"):                    # crane_operation's declared hs range
        Study(case, crit, tp=[8.0], heading=[0.0], hs_max=1e6)
    with pytest.raises(ValueError, match="unique"):
        Study(case, [PayloadSwing(limit=0.05), PayloadSwing(limit=0.1)], tp=[8.0], heading=[0.0])


# -- the screening's linear response against the time domain ----------------------------------

_FDTD_CHANNELS = {"heave": (("vessel.D", 1.0),), "roll": (("vessel.phi", 1.0),), "pitch": (("vessel.theta", 1.0),),
                  "tip_D": (("vessel.tip_D", 1.0),),
                  "swing_N": (("vessel.payload_N", 1.0), ("vessel.tip_N", -1.0)),
                  "slew_b.p": (("slew_b.p", 1.0),)}
_FDTD_T, _FDTD_SKIP = 90.0, 10.0


@pytest.fixture(scope="module")
def fd_td():
    """Per channel and heading: the linear model's response and the run's, Hs 1 m, Tp 8 s,
    the case's 50 wave components, the crane held at the operation's critical pose (the
    Linearisation's pose: the calm state at 60 s with the payload hung at rest, settled
    60 s, hung again) for 120 s, the first 10 s dropped; in head seas also Hs 0.5 m.

    The linear side is the linearised model's response to the same components from the
    same start (Linearisation.series: the realisation, not its expectation), so what is
    compared is the linearisation and nothing else: no sampling error of 50 components
    over a finite window (their beats) is left between the two."""
    from osom.operability import Linearisation
    chs = {k: Channel(k, v) for k, v in _FDTD_CHANNELS.items()}
    base = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=60.0)
    lin = Linearisation(base, 60.0)
    times = np.arange(0.0, _FDTD_T + 1e-9, base.dt_out)
    m = times >= _FDTD_SKIP
    out = {}
    for deg, hs in ((0.0, 1.0), (150.0, 1.0), (180.0, 1.0), (180.0, 0.5)):
        case = base.with_params({"hs": hs}).with_params({"sea.heading": math.radians(deg)})
        y_lin = lin.series(list(chs.values()), case.sea.components, times)[m]
        sim = osom.Simulator(case)
        sim.set_state(lin.y0, lin.t0)
        r = sim.run(lin.t0 + _FDTD_T, base.dt_out)
        assert np.allclose(r.t - lin.t0, times, atol=1e-9)
        for k, ch in enumerate(chs.values()):
            td = ch.series(r)[m]
            td, yl = td - td.mean(), y_lin[:, k] - y_lin[:, k].mean()
            out[(ch.label, deg, hs)] = {"std_ratio": float(np.std(td) / np.std(yl)),
                                        "residual": float(np.std(td - yl) / np.std(yl))}
    return out


@pytest.mark.slow
@pytest.mark.parametrize("channel", ["heave", "roll", "pitch", "tip_D"])
def test_linear_response_matches_the_time_domain_within_10_percent(fd_td, channel):
    """10 %: the issue's figure, on the standard deviation over the window in three headings.
    Measured (120 s): within 2 % (the weak nonlinearity of the hull's waves, e.g. heave's
    sample-by-sample residual 10 % at Hs 1 m, 5 % at 0.5 m)."""
    for deg in (0.0, 150.0, 180.0):
        assert fd_td[(channel, deg, 1.0)]["std_ratio"] == pytest.approx(1.0, abs=0.10), (channel, deg)


@pytest.mark.slow
@pytest.mark.parametrize("channel", ["swing_N", "slew_b.p"])
def test_swing_and_chamber_pressure_are_not_linear_at_hs_1(fd_td, channel):
    """The payload's swing and the slew chamber's pressure are not linear at Hs 1 m: the run
    departs from the linear model's response to the same waves by a residual that shrinks
    faster than Hs, so the linearisation is right (a wrong A or b would leave a residual
    in proportion to the response, the same fraction at every Hs) and the response is
    not linear at 1 m.

    Measured, residual = std(run - linear) / std(linear): in following seas over 300 s the
    swing's 0.80 at Hs 1 m, 0.39 at 0.5 m, 0.19 at 0.25 m (second order; the run's
    standard deviation 1.25, 1.19, 1.07 times the linear one; the residual lies at the
    pendulum's 1.57 rad/s, twice the spectral peak of Tp 8 s); in head seas over this
    test's 90 s the swing's 0.36 at 1 m and 0.064 at 0.5 m, the pressure's 0.58 and 0.17
    (benchmarks/RESULTS.md).  Asserted: at Hs 1 m at least 0.15 (beyond the 10 % the
    linear channels meet), and at 0.5 m at most 0.6 of that (linear: 1)."""
    r1 = fd_td[(channel, 180.0, 1.0)]["residual"]
    r05 = fd_td[(channel, 180.0, 0.5)]["residual"]
    assert r1 >= 0.15, (channel, r1)
    assert r05 / r1 <= 0.6, (channel, r1, r05)
