"""Scatter-diagram operability and weather windows (osom.weather, issue 16).

Every expected number here is worked out by hand from the construction of the input (stated
next to each assert); tolerances are float rounding unless a comment says otherwise.
"""
import math

import numpy as np
import pandas as pd
import pytest

xr = pytest.importorskip("xarray")

import osom.weather as ow  # noqa: E402
from osom import waves  # noqa: E402

H = 3600.0
HEADINGS = np.array([0.0, np.pi / 2, np.pi])


def limit_table(value, tp=(4.0, 6.0, 8.0, 12.0, 16.0, 20.0), headings=HEADINGS):
    """A hand-made limiting-Hs DataArray of the shape osom.operability returns."""
    v = np.broadcast_to(np.asarray(value, dtype=float), (len(tp), len(headings))).copy()
    return xr.DataArray(v, dims=("tp", "heading"), coords={"tp": list(tp), "heading": list(headings)},
                        name="hs_limit", attrs={"units": "m"})


# ---- alpha factors ------------------------------------------------------------------------

def test_alpha_table_structure():
    # The shipped table has every level, and the structure of DNV-OS-H101 (2011) Tables 4-1..4-5:
    # each row rises with the design Hs, each column falls (or stays) with T_POP, 0 < alpha <= 1.
    for level in ow.FORECAST_LEVELS:
        tab = ow.alpha_table(level)
        v = tab.to_numpy()
        assert list(tab.columns) == [1.0, 2.0, 4.0, 6.0]
        assert np.all(np.diff(v, axis=1) >= 0), level
        assert np.all(np.diff(v, axis=0) <= 0), level
        assert np.all((v > 0) & (v <= 1)), level
        assert tab.attrs["table"].startswith("DNV-OS-H101 (2011) Table 4-")
    # transcription spot checks against the source's Table 4-1 (base case), first and last rows
    c = ow.alpha_table("C")
    assert c.loc[12.0].tolist() == [0.65, 0.76, 0.79, 0.80]
    assert c.loc[72.0].tolist() == [0.55, 0.63, 0.68, 0.72]
    # a better forecast never lowers alpha: A >= B >= C cell by cell
    assert np.all(ow.alpha_table("A").to_numpy() >= ow.alpha_table("B").to_numpy())
    assert np.all(ow.alpha_table("B").to_numpy() >= c.to_numpy())


def test_alpha_interpolation_and_range():
    # 3.5 m at T_POP 12 h: between the 2 m (0.76) and 4 m (0.79) columns, 0.76 + 0.75 * 0.03
    assert ow.alpha_factor(12 * H, 3.5) == pytest.approx(0.7825, abs=1e-15)
    # T_POP 6 h and 12 h read the row "T_POP <= 12"; 13 h reads "T_POP <= 24" (2 m: 0.73)
    assert ow.alpha_factor(6 * H, 2.0) == ow.alpha_factor(12 * H, 2.0) == 0.76
    assert ow.alpha_factor(pd.Timedelta("13h"), 2.0) == 0.73
    # at and above the ">= 6 m" column: its value; vectorised with NaN passing through
    a = ow.alpha_factor(12 * H, [6.0, 9.0, np.nan], forecast_level="B")
    assert a[0] == a[1] == 0.84 and np.isnan(a[2])
    # outside the table
    with pytest.raises(ValueError, match="hs_design"):
        ow.alpha_factor(12 * H, 0.9)
    assert np.isnan(ow.alpha_factor(12 * H, 0.9, below_table="nan"))
    with pytest.raises(ValueError, match="t_pop"):
        ow.alpha_factor(73 * H, 2.0)
    with pytest.raises(ValueError, match="t_pop"):
        ow.alpha_factor(30 * H, 2.0, forecast_level="monitored")   # its rows stop at 24 h
    with pytest.raises(ValueError, match="forecast_level"):
        ow.alpha_factor(12 * H, 2.0, forecast_level="D")


# ---- Tz -> Tp -----------------------------------------------------------------------------

def test_tz_tp_relation_matches_spectral_moments():
    # DNV-RP-C205's Tz/Tp polynomial is a fit of Tz = 2 pi sqrt(m0/m2) of the JONSWAP spectrum.
    # osom's own spectral moments over [0, 500 wp] (the m2 tail beyond holds < 1e-5 of it) give
    # the exact ratio; the fit agrees to 0.2 % over 1 <= gamma < 7 (largest, 0.197 %, at
    # gamma = 1, where the exact Pierson-Moskowitz ratio is 0.71037).  Asserted to 0.25 %.
    tp = 10.0
    wp = 2 * math.pi / tp
    for g in (1.0, 1.5, 2.0, 3.3, 4.0, 5.0, 6.0, 6.99):
        m0 = waves.spectrum_m0(1.0, tp, g, omega_hi=500 * wp)
        m2 = waves.spectrum_m0(1.0, tp, g, omega_hi=500 * wp, order=2)
        exact = 2 * math.pi * math.sqrt(m0 / m2) / tp
        assert ow.tz_over_tp(g) == pytest.approx(exact, rel=2.5e-3), g
    assert ow.tz_to_tp(7.777, 3.3) == pytest.approx(7.777 / 0.7776828517, rel=1e-12)
    with pytest.raises(ValueError, match="gamma"):
        ow.tz_over_tp(7.0)


# ---- scatter tables -----------------------------------------------------------------------

def test_load_scatter_formats(tmp_path):
    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    assert sc.dims == ("hs", "tz") and sc.shape == (8, 10)
    assert float(sc.sum()) == 1000.0 and "SYNTHETIC" in sc.attrs["source"]
    assert sc["hs_lo"].values.tolist() == list(range(8)) and sc["tz_hi"].values[-1] == 13.0
    # the same table given by class centres, as a CSV and as a DataFrame: same bounds
    df = pd.read_csv(ow.EXAMPLE_SCATTER, comment="#", index_col=0)
    df.index = np.arange(8) + 0.5
    df.columns = np.arange(3, 13) + 0.5
    df.index.name = "Hs / Tz"
    path = tmp_path / "centres.csv"
    df.to_csv(path)
    for src in (path, df):
        c = ow.load_scatter(src)
        assert np.array_equal(c.values, sc.values)
        assert np.array_equal(c["hs_hi"].values, sc["hs_hi"].values)
        assert np.array_equal(c["tz_lo"].values, sc["tz_lo"].values)
    # a DataArray round trip, and a Tp table named by the period argument
    assert ow.load_scatter(sc).equals(sc)
    df.index.name = None
    assert ow.load_scatter(df, period="tp").dims == ("hs", "tp")
    with pytest.raises(ValueError, match="Tz or Tp"):
        ow.load_scatter(df)
    bad = df.copy()
    bad.iloc[0, 0] = -1
    with pytest.raises(ValueError, match="non-negative"):
        ow.load_scatter(bad, period="tz")
    with pytest.raises(ValueError, match="no such file"):
        ow.load_scatter(tmp_path / "missing.csv")


# DNV-RP-C205 Appendix C / IACS Rec. 34's North Atlantic table: its printed totals (sea states
# per 100 000, rounded to whole ones), per Hs class 0-1 .. 16-17 m and per Tz class 1-2 .. 18-19 s
NA_ROW_TOTALS = [3050, 22575, 23810, 19128, 13289, 8328, 4806, 2586, 1309, 626, 285, 124, 51, 21, 8, 3, 1]
NA_COLUMN_TOTALS = [0, 0, 1, 165, 2091, 9280, 19922, 24879, 20870, 12898, 6245, 2479, 837, 247, 66, 16, 3, 1]


def test_the_north_atlantic_table_matches_its_printed_totals():
    """The shipped North Atlantic Hs-Tz table (osom/data/scatter_north_atlantic.csv), checked
    as transcribed: every Hs row and Tz column sums to the table's printed total within that
    total's rounding (0.5 sea state; one mistyped digit of 1 or more in a cell shows in both
    its row and its column), the cells to 100 000.0 (a slip of 0.1 shows there); by name and
    by path the same table, its source line kept."""
    sc = ow.load_scatter("north_atlantic")
    assert sc.dims == ("hs", "tz") and sc.shape == (17, 18)
    assert sc["hs_lo"].values.tolist() == list(range(17)) and sc["tz_lo"].values.tolist() == list(range(1, 19))
    assert np.all(np.abs(sc.values.sum(axis=1) - NA_ROW_TOTALS) <= 0.5 + 1e-9)
    assert np.all(np.abs(sc.values.sum(axis=0) - NA_COLUMN_TOTALS) <= 0.5 + 1e-9)
    assert float(sc.values.sum()) == pytest.approx(100000.0, abs=1e-6)
    assert "DNV-RP-C205" in sc.attrs["source"] and "North Atlantic" in sc.attrs["source"]
    assert ow.load_scatter(ow.NORTH_ATLANTIC).equals(sc)
    with pytest.raises(ValueError, match="shipped tables by name: 'north_atlantic'"):
        ow.load_scatter("north_atlantik")


def test_the_north_atlantic_table_follows_the_standards_joint_model():
    """DNV-RP-C205's joint model fitted to the North Atlantic table, as an independent check
    of the transcription: the Hs classes' shares against its 3-parameter Weibull (alpha 3.041
    m, beta 1.484, gamma 0.661 m) within 4 % from 1-2 m to 13-14 m (measured -3.3 % to +3.6 %;
    the 0-1 m class is 24 % off, that Weibull's misfit at small Hs, and the classes above 14 m
    hold fewer than 10 sea states each, cells given to 0.1: neither is checked),
    and each Hs row's median Tz (linear within the classes) against exp(0.70 + 1.27 Hs^0.131)
    within 0.05 s for 0.5-15.5 m (measured 0.00-0.03 s; the 16.5 m row, 1 sea state, 0.15 s)."""
    from math import exp
    sc = ow.load_scatter("north_atlantic")
    a, b, g = 3.041, 1.484, 0.661
    F = lambda h: 0.0 if h <= g else 1.0 - exp(-((h - g) / a) ** b)     # noqa: E731
    rows = sc.values.sum(axis=1)
    for k in range(1, 14):
        assert (F(k + 1) - F(k)) * 1e5 == pytest.approx(rows[k], rel=0.04)
    edges = np.arange(1, 20, dtype=float)
    for k in range(16):
        c = np.concatenate([[0.0], np.cumsum(sc.values[k]) / rows[k]])
        median = float(np.interp(0.5, c, edges))
        assert median == pytest.approx(exp(0.70 + 1.27 * (k + 0.5) ** 0.131), abs=0.05)


def test_operability_over_the_north_atlantic_is_the_share_of_its_hs_classes():
    """A limit of 2 m at every Tz the table maps into (Tp 1 .. 25 s covers its Tz 1.5 .. 18.5 s, Tp 1.93 .. 23.8 s
    for gamma 3.3): the workable sea states are the Hs classes 0-1 and 1-2 m, (3050.4 +
    22575.4) / 100 000 = 25.6258 % of the cells as shipped; 100 % for a limit above 17 m."""
    sc = ow.load_scatter("north_atlantic")
    res = ow.operability(limit_table(2.0, tp=[1.0, 25.0]).to_dataset(), sc, gamma=3.3)
    assert float(res["operability_total"]) == pytest.approx(100.0 * sc.values[:2].sum() / sc.values.sum(), abs=1e-9)
    assert float(res["operability_total"]) == pytest.approx(25.6258, abs=1e-4)
    res = ow.operability(limit_table(17.0, tp=[1.0, 25.0]).to_dataset(), sc, gamma=3.3)
    assert float(res["operability_total"]) == pytest.approx(100.0, abs=1e-9)


def _share(sc, rows):
    return 100.0 * float(sc.values[rows].sum()) / float(sc.values.sum())


def test_operability_always_feasible_and_never_feasible():
    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    # Tz 3.5 .. 12.5 s maps to Tp 4.50 .. 16.07 s for gamma 3.3: inside the table's 4 .. 20 s
    res = ow.operability(limit_table(100.0).to_dataset(), sc, gamma=3.3)
    assert np.allclose(res["operability"].values, 100.0, rtol=0, atol=1e-12)
    assert float(res["operability_total"]) == pytest.approx(100.0, abs=1e-12)
    assert np.all(res["not_covered"].values == 0)
    # a limit below every class's upper bound (the first class ends at 1 m): nothing is workable
    res = ow.operability(limit_table(0.99), sc)
    assert np.all(res["operability"].values == 0.0) and float(res["operability_total"]) == 0.0


def test_operability_at_a_class_boundary_is_the_cumulative_share():
    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    # Hs_limit = 3 m on the boundary of the 2-3 and 3-4 m classes: exactly the classes 0-1, 1-2,
    # 2-3 m are workable, (65 + 236 + 260) / 1000 = 56.1 %
    res = ow.operability(limit_table(3.0), sc)
    assert _share(sc, slice(0, 3)) == pytest.approx(56.1, abs=1e-12)
    assert np.allclose(res["operability"].values, 56.1, rtol=0, atol=1e-12)
    assert res["workable"].sel(heading=0.0).values[:3].all() and not res["workable"].values[:, 3:].any()
    # partial classes: 2.5 m takes half of the 2-3 m class, (65 + 236 + 130) / 1000 = 43.1 %
    res = ow.operability(limit_table(2.5), sc, partial=True)
    assert np.allclose(res["operability"].values, 43.1, rtol=0, atol=1e-12)
    # ... and the whole-class rule gives 30.1 % for the same limit
    assert np.allclose(ow.operability(limit_table(2.5), sc)["operability"].values, 30.1, rtol=0, atol=1e-12)


def test_operability_of_one_limit_for_every_sea_state():
    """A number is one limit at every Tp and heading (the message asked for "a number" and
    refused every one): the class-boundary figures above (56.1 % at 3 m, 30.1 % at 2.5 m)
    follow from a number as from the table; nonsense limits are refused with the range."""
    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    assert float(ow.operability(3.0, sc)["operability_total"]) == pytest.approx(56.1, abs=1e-12)
    assert float(ow.operability(np.float64(2.5), sc)["operability_total"]) == pytest.approx(30.1, abs=1e-12)
    assert float(ow.operability(2, sc, partial=True)["operability_total"]) == pytest.approx(30.1, abs=1e-12)
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match=r"hs_limit = .* is out of range: allowed \[0, inf\) m"):
            ow.operability(bad, sc)
    with pytest.raises(ValueError, match="a number is the same limit at every heading"):
        ow.operability(3.0, sc, headings=[0.0])
    for bad in (0.0, -3.0, float("nan")):
        with pytest.raises(ValueError, match=r"tz = .* is out of range: allowed \(0, inf\) s"):
            ow.tz_to_tp(bad)
    with pytest.raises(ValueError, match=r"tz = 0.0 is out of range"):
        ow.tz_to_tp([7.0, 0.0])


def test_operability_headings_weights_and_coverage():
    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    # head seas always workable, beam seas never, stern seas up to 3 m (56.1 %)
    lim = limit_table(np.array([100.0, 0.0, 3.0]))
    res = ow.operability(lim, sc)
    assert np.allclose(res["operability"].values, [100.0, 0.0, 56.1], rtol=0, atol=1e-12)
    assert float(res["operability_total"]) == pytest.approx((100.0 + 0.0 + 56.1) / 3, abs=1e-12)
    res = ow.operability(lim, sc, headings=[0.0, np.pi], heading_weights=[3, 1])
    assert float(res["operability_total"]) == pytest.approx(0.75 * 100 + 0.25 * 56.1, abs=1e-12)
    assert res["heading"].values.tolist() == [0.0, np.pi]
    with pytest.raises(ValueError, match="headings"):
        ow.operability(lim, sc, headings=[0.3])
    with pytest.raises(ValueError, match="heading_weights"):
        ow.operability(lim, sc, heading_weights=[1, 1])
    # limits computed only for Tp 4 .. 8 s: Tz columns above 8 * 0.7777 = 6.22 s (the 6-7 s class,
    # centre 6.5 s, maps to Tp 8.36 s) are not covered and not workable, whatever the limit
    res = ow.operability(limit_table(100.0, tp=(4.0, 6.0, 8.0)), sc)
    covered = float(sc.values[:, :3].sum()) / 10.0           # Tz 3-4, 4-5, 5-6 s columns, in %
    assert np.allclose(res["operability"].values, covered, rtol=0, atol=1e-12)
    assert np.allclose(res["not_covered"].values, 100.0 - covered, rtol=0, atol=1e-12)


def test_a_limit_table_with_one_direction_twice_is_refused():
    """Headings 0 and 2 pi (or -pi and pi) are one direction: a table holding both would count it
    twice in the heading distribution (uniform weights: 2 of 4 columns for one way), so
    operability and weather_windows refuse it, naming the headings, as Study does."""
    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    for hd in ([0.0, np.pi / 2, np.pi, 2 * np.pi], [-np.pi, 0.0, np.pi]):
        lim = limit_table(2.0, headings=hd)
        with pytest.raises(ValueError, match="heading has two values of one direction"):
            ow.operability(lim, sc)
    ok = ow.operability(limit_table(2.0, headings=[-np.pi / 2, 0.0, np.pi / 2, np.pi]), sc)
    assert ok["heading"].size == 4
    with pytest.raises(ValueError, match="heading has two values of one direction"):
        ow.weather_windows(square_wave(), limit_table(2.0, headings=[0.0, 2 * np.pi]), t_pop=4 * H, t_c=2 * H)


def test_operability_interpolates_the_limit_linearly_in_tp():
    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    tp = (4.0, 8.0, 12.0, 20.0)
    lim = limit_table(np.array([[1.0], [3.0], [2.0], [4.0]]) * np.ones((1, 3)), tp=tp)
    lim[2, 1] = np.nan                                     # a failed cell at Tp 12 s, beam seas
    res = ow.operability(lim, sc, gamma=1.0)
    tpc = res["tp_cell"].values
    expect = np.interp(tpc, tp, [1.0, 3.0, 2.0, 4.0])
    assert np.allclose(res["hs_limit_cell"].sel(heading=0.0).values, expect, rtol=1e-14)
    beam = res["hs_limit_cell"].sel(heading=np.pi / 2).values
    assert np.all(np.isnan(beam[(tpc > 8.0) & (tpc < 20.0)]))   # both neighbours of 12 s use it
    assert np.all(np.isfinite(beam[tpc <= 8.0]))


# ---- weather windows ----------------------------------------------------------------------

def square_wave(start="2021-01-01", end="2021-04-01", calm_h=12, period_h=24, calm=3.0, rough=3.5,
                step="1h"):
    """Hourly Hs: calm for calm_h hours from every period's start, rough for the rest."""
    t = pd.date_range(start, end, freq=step, inclusive="left")
    hours = (t - t[0]) / pd.Timedelta("1h")
    hs = np.where((hours % period_h) < calm_h, calm, rough)
    return pd.DataFrame({"hs": hs, "tp": 9.0}, index=t)


def test_windows_square_wave_known_by_construction():
    # Calm 3.0 m for 12 h, rough 3.5 m for 12 h, every day from midnight.  Hs_limit 4 m with
    # level C and T_POP 4 h: alpha = 0.79 (Table 4-1, T_POP <= 12 h, 4 m), OP_WF = 3.16 m, so
    # calm is workable (3.0 <= 3.16) and rough is not (3.5 > 3.16 although below 4 m).
    # T_R = 4 + 2 = 6 h: one 12 h window a day; starts possible in its first 6 h.
    ww = ow.weather_windows(square_wave(), 4.0, t_pop=4 * H, t_c=2 * H, forecast_level="C")
    assert np.allclose(ww.limit["alpha"], 0.79) and np.allclose(ww.limit["op_wf"], 3.16)
    w = ww.windows
    assert len(w) == 31 + 28 + 31
    assert (w["duration_s"] == 12 * H).all()
    assert (w["start"].dt.hour == 0).all() and (w["latest_start"].dt.hour == 6).all()
    assert ww.gaps.empty and ww.meta["t_r_s"] == 6 * H
    # A start time u uniform over a day: W = 0 for 6 h (p0 = 1/4); otherwise W is uniform on
    # (0, 18 h], so F(w) = 1/4 + w / 24 h.  Mean = 18^2 / (2 * 24) = 6.75 h, median = 6 h,
    # p90 = (0.9 - 0.25) * 24 = 15.6 h, p10 = 0.  January and February hold whole days only
    # (March's last 18 h come after the record's last window start and are censored).
    m = ww.monthly
    for month in (1, 2):
        r = m.loc[month]
        assert r["wait_mean_s"] == pytest.approx(6.75 * H, rel=1e-12)
        assert r["wait_p50_s"] == pytest.approx(6.0 * H, rel=1e-12)
        assert r["wait_p90_s"] == pytest.approx(15.6 * H, rel=1e-12)
        assert r["wait_p10_s"] == 0.0
        assert r["start_share"] == pytest.approx(0.25, rel=1e-12)
        assert r["window_share"] == pytest.approx(0.5, rel=1e-12)
        assert r["censored_share"] == 0.0 and r["gap_share"] == 0.0
    assert m.loc[1, "n_windows"] == 31 and m.loc[2, "n_windows"] == 28
    assert m.loc[3, "censored_share"] == pytest.approx(18 / (31 * 24), rel=1e-12)


def test_windows_longer_than_the_calm_spell_never_fit():
    # T_R = 12.5 h does not fit in 12 h calm spells: no window, every start censored
    ww = ow.weather_windows(square_wave(end="2021-01-11"), 4.0, t_pop=10 * H, t_c=2.5 * H)
    assert ww.windows.empty
    assert (ww.monthly["censored_share"] == 1.0).all() and np.isnan(ww.monthly.loc[1, "wait_mean_s"])


def test_windows_gaps_irregular_steps_and_month_boundaries(tmp_path):
    base = square_wave(start="2021-01-25", end="2021-02-05")
    # (a) drop the calm hours of 28 Jan 03:00-08:00: a 6 h gap (03:00 .. 09:00, the step after
    # 02:00 is 7 h > 1.5 h, so 02:00 holds one hour) that splits that day's window into 0-3 h
    # and 9-12 h runs, both shorter than T_R = 6 h
    t_drop = pd.date_range("2021-01-28 03:00", "2021-01-28 08:00", freq="1h")
    ww = ow.weather_windows(base.drop(t_drop), 4.0, t_pop=4 * H, t_c=2 * H)
    assert len(ww.gaps) == 1
    g = ww.gaps.iloc[0]
    assert g["start"] == pd.Timestamp("2021-01-28 03:00") and g["end"] == pd.Timestamp("2021-01-28 09:00")
    assert pd.Timestamp("2021-01-28") not in set(ww.windows["start"])
    assert len(ww.windows) == 11 - 1
    # NaN Hs is unknown weather too: the same gap
    nan = base.copy()
    nan.loc[t_drop, "hs"] = np.nan
    assert ow.weather_windows(nan, 4.0, t_pop=4 * H, t_c=2 * H).gaps.equals(ww.gaps)
    # (b) irregular steps: the rough hours sampled every 3 h instead of hourly give the same
    # windows once max_gap admits 3 h steps
    rough = base["hs"] > 3.2
    thin = base[~rough | (base.index.hour % 3 == 0)]
    assert ow.weather_windows(thin, 4.0, t_pop=4 * H, t_c=2 * H, max_gap=3 * H).windows.equals(
        ow.weather_windows(base, 4.0, t_pop=4 * H, t_c=2 * H).windows)
    # (c) a window across a month boundary: calm from 31 Jan 18:00 to 1 Feb 08:00 (14 h)
    t = pd.date_range("2021-01-31 00:00", "2021-02-02 00:00", freq="1h", inclusive="left")
    hs = np.where((t >= "2021-01-31 18:00") & (t < "2021-02-01 08:00"), 1.0, 3.5)
    ww = ow.weather_windows(pd.DataFrame({"hs": hs}, index=t), 2.0, t_pop=4 * H, t_c=2 * H)
    assert len(ww.windows) == 1
    assert ww.windows.iloc[0]["start"] == pd.Timestamp("2021-01-31 18:00")
    assert ww.windows.iloc[0]["end"] == pd.Timestamp("2021-02-01 08:00")
    m = ww.monthly
    assert m.loc[1, "n_windows"] == 1 and m.loc[2, "n_windows"] == 0
    # January (24 h recorded): W = 18 h - u for u < 18 h, W = 0 for 18-24 h: mean = 18^2/(2*24)
    assert m.loc[1, "wait_mean_s"] == pytest.approx(6.75 * H, rel=1e-12)
    # February: starts until 02:00 (= 8 h - 6 h) wait nothing; later starts are censored
    assert m.loc[2, "start_share"] == pytest.approx(2 / 24, rel=1e-12)
    assert m.loc[2, "wait_mean_s"] == 0.0
    assert m.loc[2, "censored_share"] == pytest.approx(22 / 24, rel=1e-12)
    assert m.loc[1, "window_share"] == pytest.approx(6 / 24) and m.loc[2, "window_share"] == pytest.approx(8 / 24)


def test_windows_limit_from_the_table_at_the_series_tp():
    # Tp alternates 6 h at 8 s (limit 4 m in head seas, 2 m in beam seas) and 6 h at 16 s (limit
    # 1.5 m in head seas); Hs is 2.5 m throughout.  Head seas (alpha=1): workable only at 8 s.
    t = pd.date_range("2021-06-01", "2021-06-11", freq="1h", inclusive="left")
    tp = np.where((np.arange(t.size) % 12) < 6, 8.0, 16.0)
    df = pd.DataFrame({"hs": 2.5, "tp": tp}, index=t)
    lim = limit_table(np.array([[4.0, 2.0, 4.0], [1.5, 1.5, 1.5]]), tp=(8.0, 16.0))
    ww = ow.weather_windows(df, lim, t_pop=3 * H, t_c=1 * H, heading=0.0, alpha=1.0)
    assert np.array_equal(ww.limit["op_lim"].to_numpy(), np.where(tp == 8.0, 4.0, 1.5))
    assert len(ww.windows) == 20 and (ww.windows["duration_s"] == 6 * H).all()
    # beam seas: 2.5 m > 2 m, never workable; 45 deg: halfway between 4 and 2 m, 3 m, workable
    assert ow.weather_windows(df, lim, t_pop=3 * H, t_c=H, heading=np.pi / 2, alpha=1.0).windows.empty
    ww45 = ow.weather_windows(df, lim, t_pop=3 * H, t_c=H, heading=np.pi / 4, alpha=1.0)
    assert np.allclose(ww45.limit["op_lim"].to_numpy()[tp == 8.0], 3.0)
    assert len(ww45.windows) == 20
    # the DNV alpha at the series' own limit: T_POP 3 h, level C, OP_LIM 4 m -> 0.79 (3.16 m)
    ww = ow.weather_windows(df, lim, t_pop=3 * H, t_c=H, heading=0.0)
    assert np.allclose(ww.limit["op_wf"].to_numpy()[tp == 8.0], 3.16)
    # outside the computed Tp range: known weather, unknown limit, not workable, counted
    df2 = df.assign(tp=np.where(tp == 8.0, 8.0, 25.0))
    ww = ow.weather_windows(df2, lim, t_pop=3 * H, t_c=H, heading=0.0, alpha=1.0)
    assert ww.meta["n_limit_unknown"] == int(np.sum(tp == 16.0)) and ww.gaps.empty
    # limits below 1 m from the table leave alpha undefined there: warned, not workable
    low = limit_table(np.array([[4.0, 2.0, 4.0], [0.8, 0.8, 0.8]]), tp=(8.0, 16.0))
    with pytest.warns(UserWarning, match="below 1 m"):
        ww = ow.weather_windows(df, low, t_pop=3 * H, t_c=H, heading=0.0)
    assert not ww.limit["workable"].to_numpy()[tp == 16.0].any()


def test_windows_read_csv_and_netcdf_the_same(tmp_path):
    df = square_wave(end="2021-01-15")
    ref = ow.weather_windows(df, 4.0, t_pop=4 * H, t_c=2 * H)
    csv = tmp_path / "hindcast.csv"
    df.rename_axis("time").to_csv(csv)
    nc = tmp_path / "hindcast.nc"
    xr.Dataset.from_dataframe(df.rename_axis("time")).to_netcdf(nc, engine="scipy")
    for src in (csv, nc, xr.open_dataset(nc).load()):
        out = ow.weather_windows(src, 4.0, t_pop=4 * H, t_c=2 * H)
        assert out.windows.equals(ref.windows), src
        pd.testing.assert_frame_equal(out.monthly, ref.monthly)


def test_windows_bad_input_names_the_parameter():
    df = square_wave(end="2021-01-05")
    lim = limit_table(3.0)
    with pytest.raises(ValueError, match="t_pop"):
        ow.weather_windows(df, 4.0, t_pop=80 * H, t_c=0)
    with pytest.raises(ValueError, match="t_c"):
        ow.weather_windows(df, 4.0, t_pop=4 * H, t_c=-1)
    with pytest.raises(ValueError, match="hs_design"):
        ow.weather_windows(df, 0.8, t_pop=4 * H, t_c=0)            # a constant limit below 1 m
    with pytest.raises(ValueError, match="heading"):
        ow.weather_windows(df, lim, t_pop=4 * H, t_c=0)            # three headings, none chosen
    with pytest.raises(ValueError, match="'hs'"):
        ow.weather_windows(df.rename(columns={"hs": "swh"}), 4.0, t_pop=4 * H, t_c=0)
    # a negative or infinite Tp, an infinite Hs and a heading for a single limit were taken
    for col, v, what in (("tp", -9.0, "series tp must be positive"), ("tp", np.inf, "series tp must be positive"),
                         ("hs", np.inf, "series hs must be non-negative")):
        bad = df.copy()
        bad.iloc[3, bad.columns.get_loc(col)] = v
        with pytest.raises(ValueError, match=what):
            ow.weather_windows(bad, lim, t_pop=4 * H, t_c=0, heading=0.0)
    with pytest.raises(ValueError, match="heading = 'x' needs an hs_limit table per heading"):
        ow.weather_windows(df, 4.0, t_pop=4 * H, t_c=0, heading="x")
    with pytest.raises(ValueError, match="distinct"):
        ow.weather_windows(pd.concat([df, df.iloc[:1]]), 4.0, t_pop=4 * H, t_c=0)
    with pytest.raises(ValueError, match="alpha"):
        ow.weather_windows(df, 4.0, t_pop=4 * H, t_c=0, alpha=1.2)
    with pytest.raises(ValueError, match="non-negative"):
        ow.weather_windows(df.assign(hs=-1.0), 4.0, t_pop=4 * H, t_c=0)
    with pytest.raises(ValueError, match="tp"):
        ow.weather_windows(df.drop(columns="tp"), lim, t_pop=4 * H, t_c=0, heading=0.0)


# ---- figures ------------------------------------------------------------------------------

def test_figures():
    from matplotlib.figure import Figure

    sc = ow.load_scatter(ow.EXAMPLE_SCATTER)
    res = ow.operability(limit_table(np.array([100.0, 0.0, 3.0])), sc)
    for kind in ("polar", "bar"):
        fig = ow.plot_operability(res, kind=kind)
        assert isinstance(fig, Figure)
        heights = [p.get_height() for p in fig.axes[0].patches]
        assert np.allclose(heights, [100.0, 0.0, 56.1])
    ww = ow.weather_windows(square_wave(), 4.0, t_pop=4 * H, t_c=2 * H)
    fig = ow.plot_waiting_times(ww)
    bars = [p.get_height() for p in fig.axes[0].patches]
    assert np.allclose(bars[:2], 6.75 / 24)                      # days, January and February
    with pytest.raises(ValueError, match="kind"):
        ow.plot_operability(res, kind="pie")
