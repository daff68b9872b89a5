"""The limiting-Hs study's two savings of simulated seconds (issue 16, seventh round):
cells started from their finished neighbours (waves), and failing levels stopped early
with their seeds in lock step, exactly (the same verdict as the finished runs)."""
from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import osom
from osom.operability import CellSearch, Study, estimate
from osom.operability.stats import monotone
from osom.operability.study import STOPPED, _Extremes, _Level, _run_level
from test_operability import _drive, _short_study
from test_operability_search import HS_MAX, TOL, _criterion, _limit_for


@pytest.fixture(scope="module")
def osc():
    from test_operability import Oscillator
    return Oscillator()


def _started(osc, exact, start, hs_min=0.0):
    crit = _criterion(_limit_for(osc, exact, 0.0))
    s = CellSearch([crit], {"heave": 0.0}, {"heave": 0.3 * exact}, tol=TOL, hs_max=HS_MAX, hs_min=hs_min,
                   start=start)
    _drive(s, lambda h: {"heave": [h * u for u in osc.unit_max]})
    return s


@pytest.mark.parametrize("exact", [0.8, 1.7, 2.6])
@pytest.mark.parametrize("offset", [-0.99, -0.5, 0.0, 0.5, 0.99])
def test_a_start_within_tol_of_the_limit_closes_in_two_levels(osc, exact, offset):
    """A neighbours' start h0 with the limit in [h0 - tol, h0 + tol): h0, then h0 + tol after a
    pass or h0 - tol after a fail, and the bracket is closed: two wave levels."""
    s = _started(osc, exact, exact - offset * TOL)
    assert s.final_status == "ok" and s.lo <= exact < s.hi and s.hi - s.lo <= TOL + 1e-9
    assert len(s.order) - 1 == 2
    assert s.order[1] == pytest.approx(exact - offset * TOL, abs=1e-3)


@pytest.mark.parametrize("exact", [1.3, 1.7, 2.1])
def test_a_start_far_below_the_limit_is_followed_by_the_cells_own_prediction(osc, exact):
    """A neighbours' start more than tol below the limit passes; the next level is the
    cell's own prediction from it (exact for the oscillator: the limit plus tol/2, a fail;
    below the margins' fit's upward cap UP x start here), not start + tol, and the level tol
    below that closes the bracket: three wave levels (four before this round, the second at start + tol; the crane operation's Tp 10 s and
    14 s / 0 deg, started at 1.104 m below limits of 1.5-1.75 m, took 4 and 5 levels at
    tol 0.25 and now take 3)."""
    start = 0.9
    s = _started(osc, exact, start)
    assert s.final_status == "ok" and s.lo <= exact < s.hi and s.hi - s.lo <= TOL + 1e-9
    assert s.order[1] == pytest.approx(start, abs=1e-3)
    assert s.order[2] > start + TOL + 1e-6 and s.order[2] == pytest.approx(exact + TOL / 2, abs=0.02)
    assert len(s.order) - 1 == 3


@pytest.mark.parametrize("exact", [1.05, 1.08])
def test_a_convex_response_just_above_a_start_closes_in_three_levels(exact):
    """The price of following the prediction after a start passes: a response growing as
    Hs^2 with its limit within tol above the start is extrapolated from that one level as a
    line, which puts the crossing too high; the next level overshoots and fails, and the
    bracket closes below it: three or four wave levels (two with start + tol, the seventh
    round's rule); the limit is found either way."""
    crit = _criterion(1.0)
    s = CellSearch([crit], {"heave": 0.0}, None, tol=TOL, hs_max=HS_MAX, start=1.0)
    _drive(s, lambda h: {"heave": [(h / exact) ** 2 * u for u in (0.9, 1.0, 1.1)]})
    assert s.final_status == "ok" and s.lo <= exact < s.hi and s.hi - s.lo <= TOL + 1e-9
    assert s.order[1] == 1.0 and s.order[2] > 1.0 + TOL and 3 <= len(s.order) - 1 <= 4


@pytest.mark.parametrize("start", [0.2, 3.5])
def test_a_wrong_start_still_finds_the_limit(osc, start):
    s = _started(osc, 1.7, start)
    assert s.final_status == "ok" and s.lo <= 1.7 < s.hi and s.hi - s.lo <= TOL + 1e-9
    for (lo0, hi0), (lo1, hi1) in zip(s.brackets, s.brackets[1:]):      # nested brackets
        assert lo1 >= lo0 and (hi0 is None or (hi1 is not None and hi1 <= hi0))
    assert len(s.order) - 1 <= 7


def test_a_start_below_hs_min_is_the_one_level_hs_min(osc):
    s = _started(osc, 0.3, 0.4, hs_min=0.5)
    assert s.order == [0.0, 0.5] and s.final_status == "below hs_min"
    with pytest.raises(ValueError, match="start"):
        CellSearch([_criterion(1.0)], {"heave": 0.0}, None, start=-1.0)


def test_waves_cover_the_table_and_start_each_cell_from_earlier_neighbours():
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=6.0)
    from osom.operability import PayloadSwing
    tp, hd = [6.0, 8.0, 10.0, 12.0], np.radians([0.0, 60.0, 120.0, 180.0, 240.0, 300.0])
    st = Study(case, [PayloadSwing(limit=0.05, window=(2.0, 6.0))], tp=tp, heading=hd, progress=False,
               screening=False)
    wave, before = st.waves()
    assert set(wave) == {(t, h) for t in tp for h in hd}
    assert {c for c, w in wave.items() if w == 0} == {(t, h) for t in (6.0, 10.0) for h in hd[::2]}
    for c, w in wave.items():
        assert all(wave[n] < w for n in before[c]) and (w == 0) == (not before[c])
    # the headings go round the circle: 300 deg is next to 0 deg
    assert (8.0, hd[5]) in st._adjacent()[(8.0, hd[0])]
    assert max(wave.values()) == 2


@pytest.fixture(scope="module")
def plain():
    """The short crane operation's study as before this round: no waves, no early stop."""
    off = _short_study(executor=ThreadPoolExecutor(2), early_stop=False, neighbours=False)
    return off, off.run()


def test_a_neighbour_started_study_needs_fewer_levels_and_turns_off(plain):
    """The short crane operation's two cells (following and head seas, limits 0.3-0.5 m):
    the head-sea cell starts from the following sea's bracket and closes in two levels;
    neighbours=False searches both from the screening's start, as before."""
    on = _short_study(executor=ThreadPoolExecutor(2), early_stop=False)
    ds = on.run()
    off, do = plain
    assert list(ds.wave.values.ravel()) == [0, 1] and list(do.wave.values.ravel()) == [0, 0]
    assert np.isnan(ds.start.values[0, 0]) and ds.start.values[0, 1] == pytest.approx(
        0.5 * (ds.hs_limit.values[0, 0] + ds.hs_fail.values[0, 0]), abs=1e-3)
    assert ds.n_levels.values[0, 1] == 2 < do.n_levels.values[0, 1]
    assert on.sim_seconds < off.sim_seconds
    lo, hi = ds.hs_limit.values, ds.hs_fail.values
    assert np.all((do.hs_limit.values < hi) & (lo < do.hs_fail.values))      # the brackets overlap


def test_the_estimators_that_may_stop_a_level():
    assert [monotone("mpm", n) for n in range(1, 7)] == [True] * 4 + [False] * 2
    assert monotone("mean", 9) and monotone("max", 9) and not monotone(("quantile", 0.9), 3)
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=6.0)
    from osom.operability import PayloadSwing
    st = Study(case, [PayloadSwing(limit=0.05)], tp=[8.0], heading=[0.0], seeds=5, progress=False)
    assert not st.early_stop                               # the MPM over 5 seeds is not monotone


def _level(st, h, stop=True):
    cases = [st.case_for(h, 8.0, 0.0, s) for s in st.seeds]
    crit = st.criteria if stop else []
    return _Level(cases, [None] * len(cases), crit, st.estimator)


def test_a_stopped_level_fails_as_the_finished_runs_do_in_fewer_seconds():
    """The short crane operation's following sea at Hs 1.5 m (the swing fails): its seeds in
    lock step stop at the first piece whose extremes so far fail, with the verdict of the
    whole runs and each extreme so far within the whole run's; at 0.25 m (every criterion
    holds) the level runs to the end and its extremes are one run's, to rounding."""
    st = _short_study()
    m = _Extremes(st.criteria)
    full = _run_level(_level(st, 1.5, stop=False), 6.0, 0.05, m)["seeds"]
    assert all(r.get("stopped") is None and r["error"] is None for r in full)
    ests = {c.name: estimate([r[f"x.{c.name}"] for r in full], st.estimator, c.sense)[0] for c in st.criteria}
    fails = {c.name for c in st.criteria if not c.holds(ests[c.name])}
    stopped = _run_level(_level(st, 1.5), 6.0, 0.05, m)["seeds"]
    t = [r["stopped"] for r in stopped]
    assert all(0 < x < 6.0 for x in t) and len(set(t)) == 1
    assert set(stopped[0]["failing"]) <= fails and stopped[0]["failing"]
    for r, f in zip(stopped, full):
        for c in st.criteria:
            v = r.get(f"x.{c.name}")
            if v is not None:                         # a bound: the whole run is at or beyond it
                assert (v <= f[f"x.{c.name}"] + 1e-12) if c.sense == "max" else (v >= f[f"x.{c.name}"] - 1e-12)
    calm = _run_level(_level(st, 0.25), 6.0, 0.05, m)["seeds"]
    one = [osom.Simulator(st.case_for(0.25, 8.0, 0.0, s)).run() for s in st.seeds]
    for r, res in zip(calm, one):
        assert r.get("stopped") is None
        for c in st.criteria:
            assert r[f"x.{c.name}"] == pytest.approx(c.value(res), rel=1e-9, abs=1e-12)


def test_early_stopping_counts_its_seconds_caches_apart_and_resumes(plain, tmp_path):
    """A study with early stopping simulates fewer seconds than without it, its brackets
    overlapping; its stopped runs are cached under their own keys (no reader of finished
    runs, such as the brute force, takes them), and the study run again takes every level
    from the cache."""
    off, do = plain
    on = _short_study(executor=ThreadPoolExecutor(2), neighbours=False, cache=tmp_path)
    ds = on.run()
    assert on.sim_seconds < off.sim_seconds
    stopped = list(tmp_path.glob(f"*{STOPPED}.json"))
    assert stopped and not [p for p in stopped if (tmp_path / p.name.replace(STOPPED, "")).exists()]
    assert np.all((do.hs_limit.values < ds.hs_fail.values) & (ds.hs_limit.values < do.hs_fail.values))
    again = _short_study(executor=ThreadPoolExecutor(2), neighbours=False, cache=tmp_path)
    d2 = again.run()
    assert again.runs == 1 and again.cached == int(d2.n_levels.sum()) * 2      # the calm-water run alone
    np.testing.assert_array_equal(d2.levels.values, ds.levels.values)
    np.testing.assert_array_equal(d2.passed.values, ds.passed.values)


def test_cli_turns_both_off():
    import argparse
    from osom.operability import cli
    p = argparse.ArgumentParser()
    cli.add_parser(p.add_subparsers())
    args = p.parse_args(["operability", "crane_operation"])
    assert not args.no_neighbours and not args.no_early_stop
    args = p.parse_args(["operability", "crane_operation", "--no-neighbours", "--no-early-stop"])
    assert args.no_neighbours and args.no_early_stop


def test_levels_stopped_by_one_criterion_do_not_bring_back_the_screening(osc):
    """A start far above the limit whose two levels are stopped by the heave criterion: the
    other criterion, never estimated at a wave level, has only its screening estimate (0.05
    m here, as the crane operation's 0.04-0.25 m); it is not taken for a prediction, so the
    search goes on below the stopped levels (before this was fixed it fell back to hs_min
    and climbed again: the crane operation's Tp 10 s / 180 deg at tol 0.1, 10 levels)."""
    from osom.operability import Channel, Criterion
    exact = 1.7
    heave = _criterion(_limit_for(osc, exact, 0.0))
    other = Criterion("other", limit=1e9, unit="m", stat="absmax", channels=(Channel("y", (("y", 1.0),)),))
    s = CellSearch([heave, other], {"heave": 0.0, "other": 0.0}, {"heave": 0.5, "other": 0.05}, tol=TOL,
                   hs_max=HS_MAX, hs_min=0.5, start=2.5)
    while True:
        levels = s.propose()
        if not levels:
            break
        got = {h: {"heave": [h * u for u in osc.unit_max], "other": [0.0] * 3} for h in levels}
        stop = {h: ["heave"] for h in levels if not heave.holds(estimate(got[h]["heave"], "mpm")[0])}
        for h in stop:
            got[h]["other"] = [math.nan] * 3          # unknown: the level stopped before its window
        s.record(got, stopped=stop)
    assert s.final_status == "ok" and s.lo <= exact < s.hi and s.hi - s.lo <= TOL + 1e-9
    assert min(s.order[1:]) > 1.0 and len(s.order) - 1 <= 5


def test_a_level_past_the_model_range_resumes_from_the_cache(tmp_path):
    """A level with a run stopped at the model's range (its other seeds stopped with it) is
    taken whole from the cache again: the study run again simulates only calm water."""
    first = _short_study({"vessel.angle_limit": 0.0812}, executor=ThreadPoolExecutor(2), cache=tmp_path)
    ds = first.run()
    assert set(ds.governing.values.ravel()) == {"model range"}
    again = _short_study({"vessel.angle_limit": 0.0812}, executor=ThreadPoolExecutor(2), cache=tmp_path)
    d2 = again.run()
    assert again.runs == 1
    np.testing.assert_array_equal(d2.hs_limit.values, ds.hs_limit.values)


def test_pieces_keep_one_runs_records_when_dt_out_does_not_divide_two_seconds():
    """dt_out 0.3 s (not a divisor of the 2 s piece): the pieces are a whole number of dt_out
    (2.1 s), so a level run in pieces records at one run's times and its extremes are one
    run's to rounding (with 2 s pieces it recorded at 2.0, 2.3, .. against 1.8, 2.1, 2.4, ..,
    and the least chamber pressure read 85.9 kPa against one run's 121.6 kPa: a stop could
    then rest on a sample no whole run has)."""
    st = _short_study()
    m = _Extremes(st.criteria)
    level = _run_level(_level(st, 0.25), 6.0, 0.3, m)["seeds"]
    for r, s in zip(level, st.seeds):
        res = osom.Simulator(st.case_for(0.25, 8.0, 0.0, s)).run(6.0, 0.3)
        assert r.get("stopped") is None
        for c in st.criteria:
            assert r[f"x.{c.name}"] == pytest.approx(c.value(res), rel=1e-9, abs=1e-12), c.name


def test_a_norm_criterion_of_the_least_value_is_the_least_norm_and_bounds_it_so_far():
    """A clearance-type criterion (stat 'min' over the norm of two channels, sense 'min'):
    its value is the least norm over the window (it was the largest, the stat ignored), and
    its extreme so far only falls as the records grow, at or above the whole run's value."""
    from osom.operability.criteria import Channel, Criterion
    from osom.results import Results
    t = np.linspace(0.0, 6.0, 601)
    rec = np.column_stack([t, 1.0 + np.sin(t), np.cos(t)])
    res = Results(rec, ["a", "b"], ["m", "m"], [], [])
    crit = Criterion("clearance", limit=0.5, unit="m", sense="min", stat="min", combine="norm",
                     channels=(Channel("a", (("a", 1.0),)), Channel("b", (("b", 1.0),))))
    full = crit.value(res)
    assert full == pytest.approx(np.min(np.hypot(1.0 + np.sin(t), np.cos(t))), rel=1e-12) and full < 0.02
    so_far = [crit.extreme_so_far(Results(rec[:k], ["a", "b"], ["m", "m"], [], [])) for k in (50, 200, 400, 601)]
    assert all(a >= b for a, b in zip(so_far, so_far[1:])) and so_far[-1] == pytest.approx(full)
    assert all(v >= full for v in so_far)


def test_a_range_stop_cached_by_a_study_without_early_stopping_decides_its_level(tmp_path):
    """A cache filled by a study without early stopping (each run on its own) holds a
    model-range row for each seed that left the range; with only the first such row of
    each level left (its other seeds' rows removed), a study with early stopping takes those
    levels from that one row (the level fails whatever its other seeds do) and simulates
    nothing but calm water (before, the other seeds were simulated again: the row's error
    was dropped when it was handed to the level's job)."""
    import os
    from osom.operability.study import run_key
    first = _short_study({"vessel.angle_limit": 0.0812}, executor=ThreadPoolExecutor(2), cache=tmp_path,
                         early_stop=False)
    ds = first.run()
    assert set(ds.governing.values.ravel()) == {"model range"}
    removed = 0
    for i, tp in enumerate(ds.tp.values):
        for j, hd in enumerate(ds.heading.values):
            for h in ds.levels.values[i, j]:
                if not (np.isfinite(h) and h > 0):
                    continue
                files = [tmp_path / (run_key(first.case_for(float(h), float(tp), float(hd), s), first.criteria)
                                     + ".json") for s in first.seeds]
                rows = [first.cache.get(f.name[:-5]) for f in files]
                hit = [k for k, r in enumerate(rows) if r is not None and r.get("error")]
                if hit:
                    for k, f in enumerate(files):
                        if k != hit[0] and f.exists():
                            os.remove(f)
                            removed += 1
    assert removed >= 1
    again = _short_study({"vessel.angle_limit": 0.0812}, executor=ThreadPoolExecutor(2), cache=tmp_path)
    d2 = again.run()
    assert again.runs == 1                           # calm water only
    np.testing.assert_array_equal(d2.hs_limit.values, ds.hs_limit.values)
    assert set(d2.governing.values.ravel()) == {"model range"}


def test_seeds_finishing_the_last_piece_keep_finished_rows_when_another_fails_there(monkeypatch):
    """One seed of a level fails in the level's last piece (made to: its run raises the
    model-range error there): the other seeds have run to t_end and keep their finished
    rows (the whole run's extremes, no 'stopped'), equal to one run's; before, they were
    stored as stopped at t_end with bounds."""
    import osom.simulator as simmod
    st = _short_study()
    real = simmod.Simulator

    class Failing(real):
        def run(self, t_end=None, dt_out=None, *a, **k):
            last = t_end is not None and t_end >= 6.0 - 1e-9
            if last and self.case.sea is not None and self.case.sea.seed == st.seeds[0]:
                raise simmod.SolverError(f"the vessel's roll at t = {t_end:g} s is outside the model's range")
            return super().run(t_end, dt_out, *a, **k)

    monkeypatch.setattr(simmod, "Simulator", Failing)
    level = _run_level(_level(st, 0.25), 6.0, 0.05, _Extremes(st.criteria))["seeds"]
    monkeypatch.setattr(simmod, "Simulator", real)
    assert "outside the model's range" in level[0]["error"]
    for r, s in zip(level[1:], st.seeds[1:]):
        assert r.get("stopped") is None and r["error"] is None
        res = osom.Simulator(st.case_for(0.25, 8.0, 0.0, s)).run(6.0, 0.05)
        for c in st.criteria:
            assert r[f"x.{c.name}"] == pytest.approx(c.value(res), rel=1e-9, abs=1e-12), c.name


def test_a_piece_ends_at_each_criterion_windows_first_record():
    """The level's checks: every 2 s and at the first record of each criterion's window (the
    crane operation's hold window starts at 50.6555 s: a check at 50.70 s, where the hold
    criteria's extremes so far first exist, not only at 52 s); all multiples of dt_out (one
    run's record times), increasing, ending at t_end; a window starting at 0 or a criterion
    without one adds nothing."""
    from osom.operability.study import _piece_ends
    from osom.operability import PayloadSwing
    crit = [PayloadSwing(limit=0.5, window=(50.65550123735209, 60.0)), PayloadSwing(limit=0.5, window=(0.0, 60.0)),
            PayloadSwing(limit=0.5)]
    for dt in (0.05, 0.3):
        ends = _piece_ends(60.0, dt, crit)
        assert ends[-1] == 60.0 and all(b > a for a, b in zip(ends, ends[1:]))
        assert all(abs(t / dt - round(t / dt)) < 1e-9 for t in ends)
        first = math.ceil(50.65550123735209 / dt) * dt
        assert any(abs(t - first) < 1e-9 for t in ends)
        piece = dt * round(2.0 / dt)
        regular = [t for t in ends if abs(t - first) > 1e-9]
        assert all(abs(t / piece - round(t / piece)) < 1e-9 or t == 60.0 for t in regular)
    assert _piece_ends(60.0, 0.05, crit)[24:27] == pytest.approx([50.0, 50.7, 52.0])
    # a window starting on a record time whose multiple of dt_out rounds below it (3 x 0.3 =
    # 0.8999999999999999 < 0.9): the check is at the first record the window's mask takes
    ends = _piece_ends(6.0, 0.3, [PayloadSwing(limit=0.5, window=(0.9, 6.0))])
    assert ends[0] >= 0.9 and ends[0] == pytest.approx(1.2) and ends[1] == pytest.approx(2.1)


def test_the_linearisation_takes_its_pose_from_the_calm_water_run():
    """The screening's pose from the study's calm-water run (the same case run to t_pose:
    the same solver steps, the same state) gives the same linearisation bit for bit as
    running the calm case again, and the study counts those seconds once (the crane
    operation's table: 120 s for calm water and the screening, 180 s before); a pose at
    another time or of another size is refused naming it."""
    from dataclasses import replace
    from osom.operability.linear import Linearisation
    wave = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=6.0)
    sim = osom.Simulator(replace(wave, sea=None))
    sim.run(6.0, 0.05)
    a = Linearisation(wave, 6.0, settle=2.0)
    b = Linearisation(wave, 6.0, settle=2.0, pose=(sim.t, sim.state))
    assert np.array_equal(a.y0, b.y0) and np.array_equal(a.A, b.A) and a.t0 == b.t0
    assert (a.simulated, b.simulated) == (8.0, 2.0)
    with pytest.raises(ValueError, match="pose must be"):
        Linearisation(wave, 6.0, settle=2.0, pose=(5.0, sim.state))
    with pytest.raises(ValueError, match="pose must be"):
        Linearisation(wave, 6.0, settle=2.0, pose=(6.0, sim.state[:-1]))
    st = _short_study(screening=True)
    st.screen()
    assert st.sim_seconds == pytest.approx(6.0 + 60.0)         # calm water, then the settle alone


def test_a_fixed_step_calm_run_does_not_lend_its_pose():
    """With a fixed-step method the calm-water run's steps are clipped at its record times,
    so its final state is not that of one run to t_pose (4.9e-17 apart, measured): no pose
    is lent, and the screening simulates the calm case to t_pose again; nor for another
    t_pose or another case."""
    from dataclasses import replace
    from osom.operability.study import _calm_pose
    wave = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=6.0)
    calm = replace(wave, sea=None)
    y = np.zeros(3)
    assert _calm_pose((calm, 6.0, y), wave, None) == (6.0, y)
    assert _calm_pose((calm, 6.0, y), wave, 5.0) is None
    assert _calm_pose((calm.with_params({"vessel.payload_mass": 1e4}), 6.0, y), wave, None) is None
    rk4 = {"solver.method": "rk4", "solver.h": 1e-4}
    assert _calm_pose((calm.with_params(rk4), 6.0, y), wave.with_params(rk4), None) is None
