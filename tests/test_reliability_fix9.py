"""Reliability of the public surface against bad input (task fix9): each test says what it
checks and, where it was seen failing before its fix, what it raised then; a test without
that note guards what a fix must keep (it passed before as after)."""
import json
import math

import numpy as np
import pytest

import osom

xr = pytest.importorskip("xarray")

SHIPPED_DB = "box_barge.nc"


def _shipped_db():
    from importlib.resources import files
    return files("osom") / "data" / "hydro" / SHIPPED_DB


def _cut(src, dst, n):
    """``dst``: the first ``n`` bytes of ``src`` (a copy or a write that stopped)."""
    data = src.read_bytes()
    dst.write_bytes(data[:n] if n >= 0 else data[:len(data) // 2])
    return dst


# -- netCDF inputs: a file cut short or empty names the argument and the path ---------------

@pytest.mark.parametrize("n", [0, 10, -1], ids=["empty", "10_bytes", "half"])
def test_a_cut_or_empty_hydro_database_names_its_path(tmp_path, n):
    """VesselHydro.from_netcdf (and a case's hydro_db path) on an empty, a 10-byte and a
    half-written database: a ValueError naming the path.  Seen failing: "cannot mmap an
    empty file", "Unexpected header." and "When changing to a larger dtype, its size must
    be a divisor ..." (SciPy's reader), none naming the file."""
    from osom.hydro import VesselHydro
    bad = _cut(_shipped_db(), tmp_path / "db.nc", n)
    with pytest.raises(ValueError, match=r"db\.nc.*not a readable netCDF file"):
        VesselHydro.from_netcdf(bad)
    with pytest.raises(ValueError, match=r"db\.nc.*not a readable netCDF file"):
        osom.Simulator(osom.cases.crane_operation(hydro="bem", hydro_db=str(bad)))


def test_a_missing_hydro_database_is_still_file_not_found(tmp_path):
    """The wrapper leaves a missing file a FileNotFoundError (no ValueError in its place)."""
    from osom.hydro import VesselHydro
    with pytest.raises(FileNotFoundError):
        VesselHydro.from_netcdf(tmp_path / "nosuch.nc")


@pytest.mark.parametrize("drop", ["var", "attr"])
def test_a_database_without_a_variable_or_attribute_names_it(tmp_path, drop):
    """A netCDF database in osom's convention without ``excitation_force`` or without its
    ``rho`` attribute: ValueError naming what is missing.  Seen failing: TypeError "'NoneType'
    object is not subscriptable" and KeyError 'rho'."""
    from osom.hydro import VesselHydro
    with xr.open_dataset(_shipped_db()) as f:
        ds = f.load()
    if drop == "var":
        ds, what = ds.drop_vars("excitation_force"), "excitation_force"
    else:
        del ds.attrs["rho"]
        what = "attrs\\['rho'\\]"
    with pytest.raises(ValueError, match=f"has no {what}"):
        VesselHydro.from_xarray(ds)
    ds.to_netcdf(tmp_path / "db.nc")
    with pytest.raises(ValueError, match=f"has no {what}"):
        VesselHydro.from_netcdf(tmp_path / "db.nc")


def test_a_cut_netcdf_series_names_series_and_its_path(tmp_path):
    """weather_windows on a netCDF hindcast cut short: ValueError naming ``series`` and the
    path.  Seen failing: "buffer size must be a multiple of element size"."""
    from osom import weather
    t = np.arange("2020-01-01", "2020-01-03", np.timedelta64(3, "h"), dtype="datetime64[ns]")
    ds = xr.Dataset({"hs": ("time", np.full(t.size, 1.0)), "tp": ("time", np.full(t.size, 8.0))},
                    coords={"time": t})
    ds.to_netcdf(tmp_path / "ok.nc")
    assert len(weather.weather_windows(tmp_path / "ok.nc", 2.0, 3600, 3600).windows) == 1
    bad = _cut(tmp_path / "ok.nc", tmp_path / "cut.nc", -1)
    with pytest.raises(ValueError, match=r"series = .*cut\.nc.*not a readable netCDF file"):
        weather.weather_windows(bad, 2.0, 3600, 3600)


def test_a_cut_provenance_file_names_its_path(tmp_path):
    """Case.from_provenance on a cut .nc and a cut .json: ValueError naming the file.  Seen
    failing: IndexError "index 0 is out of bounds for axis 0 with size 0" and a
    JSONDecodeError naming no file."""
    res = osom.Simulator(osom.cases.single_cylinder()).run(0.02, 0.01)
    res.to_netcdf(tmp_path / "r.nc")
    assert osom.Case.from_provenance(tmp_path / "r.nc").name == "single_cylinder"
    _cut(tmp_path / "r.nc", tmp_path / "cut.nc", 200)
    with pytest.raises(ValueError, match=r"cut\.nc.*not a readable netCDF file"):
        osom.Case.from_provenance(tmp_path / "cut.nc")
    text = json.dumps({"provenance": res.provenance})
    (tmp_path / "cut.json").write_text(text[:len(text) // 2])
    with pytest.raises(ValueError, match=r"cut\.json: not an osom summary"):
        osom.Case.from_provenance(tmp_path / "cut.json")


# -- weather windows: spans beyond the 64-bit nanosecond clock ------------------------------

def _hindcast():
    import pandas as pd
    t = pd.date_range("2020-01-01", periods=8, freq="3h")
    return pd.DataFrame({"hs": [1.0, 1.5, 3.0, 1.0, 1.0, 1.0, 3.0, 1.0], "tp": 8.0}, index=t)


@pytest.mark.parametrize("arg", ["t_c", "max_gap"])
def test_a_contingency_or_gap_beyond_the_clock_is_refused_naming_it(arg):
    """weather_windows with t_c or max_gap = 1e30 s: ValueError naming the argument and its
    range.  Seen failing: OverflowError "Python int too large to convert to C long" (t_c from
    9.3e9 s on).  5e9 s, the bound, still runs and gives what a day would."""
    from osom import weather

    def windows(value):
        kw = {"t_c": value} if arg == "t_c" else {"t_c": 3600.0, "max_gap": value}
        return weather.weather_windows(_hindcast(), 2.0, 3600, **kw).windows
    with pytest.raises(ValueError, match=rf"{arg} = 1e\+30 is out of range: allowed .*5e\+09\] s"):
        windows(1e30)
    assert len(windows(5e9)) == len(windows(86400.0 * 365 if arg == "t_c" else 86400.0))


# -- splash zone helpers: Python's own arguments ---------------------------------------------

@pytest.mark.parametrize("kw, name", [({"period": 0.0}, "period"), ({"area": 0.0}, "area"),
                                      ({"period": math.nan}, "period"), ({"payload_mass": math.nan}, "payload_mass"),
                                      ({"zeta": -0.1}, "zeta"), ({"rho": math.inf}, "rho")])
def test_phc_params_refuses_a_bad_argument_naming_it(kw, name):
    """splash.phc_params with period or area 0, a NaN period or mass, a negative zeta, an
    infinite rho: ValueError naming the argument and its range.  Seen failing:
    ZeroDivisionError "float division by zero" for 0, and for NaN a dict of NaN parameters
    (phc_gas_volume, phc_p0, phc_damping) returned as if fine."""
    from osom import splash
    args = {"payload_mass": 20e3, "payload_volume": 2.5, **kw}
    with pytest.raises(ValueError, match=rf"^{name} = .* is out of range: allowed [\[(]0, inf\)"):
        splash.phc_params(**args)
    assert splash.phc_params(20e3, 2.5)["phc_gas_volume"] > 0


def test_a_regular_wave_of_period_zero_names_period():
    """splash.regular_wave_hold(period=0) and compensation_over_tp([0]): ValueError naming
    ``period``.  Seen failing: ZeroDivisionError "float division by zero"."""
    from osom import splash
    with pytest.raises(ValueError, match=r"^period = 0.0 is out of range: allowed \(0, inf\) s"):
        splash.regular_wave_hold(period=0.0)
    with pytest.raises(ValueError, match=r"^periods\[0\] = 0.0 is out of range"):    # the argument's item (fix12)
        splash.compensation_over_tp([0.0], t_end=1.0)


def test_harmonic_amplitude_refuses_nan_omega_mismatched_and_nan_series():
    """splash.harmonic_amplitude with omega NaN, y shorter than t, and a NaN sample:
    ValueError saying which.  Seen failing: numpy's LinAlgError "SVD did not converge in
    Linear Least Squares" (with LAPACK's "DLASCL parameter number 4" on stderr) and an
    IndexError "boolean index did not match"."""
    from osom import splash
    t = np.linspace(0.0, 10.0, 101)
    y = 0.5 * np.sin(2.0 * t)
    assert splash.harmonic_amplitude(t, y, 2.0) == pytest.approx(0.5, rel=1e-9)
    with pytest.raises(ValueError, match=r"^omega = nan is out of range: allowed \(0, inf\) rad/s"):
        splash.harmonic_amplitude(t, y, math.nan)
    with pytest.raises(ValueError, match="one length"):
        splash.harmonic_amplitude(t, y[:50], 2.0)
    y[60] = math.nan
    with pytest.raises(ValueError, match="must be finite"):
        splash.harmonic_amplitude(t, y, 2.0)
    assert splash.harmonic_amplitude(t, y, 2.0, t_from=6.5) == pytest.approx(0.5, rel=1e-9)


# -- operability criteria: a limit that would fail or pass every run -------------------------

def _one_value(res):
    return 1.0


@pytest.mark.parametrize("limit", [None, math.inf, "abc"], ids=["no_limit", "inf", "text"])
def test_a_custom_criterion_needs_a_finite_number_as_its_limit(limit):
    """Custom without a limit, with limit inf or "abc": ValueError naming ``limit``.  Seen
    failing: no limit (NaN) passed bind_all, so every run failed the criterion (1 <= nan is
    False) and the study's limiting Hs came out as if the operation were never possible;
    inf passed every run; "abc" raised float()'s "could not convert string to float"."""
    from osom.operability import Custom
    kw = {} if limit is None else {"limit": limit}
    with pytest.raises(ValueError, match=r"^limit (= (nan|inf) is out of range: allowed a finite number|must be)"):
        Custom("x", fn=_one_value, **kw)


def test_a_custom_criterion_keeps_its_limit_as_a_number():
    """Custom(limit="3"): the limit is the number 3.0.  Seen failing: it was kept as the text
    "3", and ``holds`` raised TypeError "'<=' not supported between instances of 'float' and
    'str'"."""
    from osom.operability import Custom
    c = Custom("x", fn=_one_value, limit="3")
    assert c.limit == 3.0 and c.holds(c.value(None)) and not c.holds(4.0)


def test_thruster_and_end_stop_criteria_refuse_a_limit_that_means_nothing():
    """ThrusterUtilisation(limit=-1) (every run fails) and "a" (TypeError "must be real
    number, not str" when bound) and EndStops(margin=inf) ("has no limit: give limit=",
    naming the wrong argument) and margin "a" ("could not convert string to float"): a
    ValueError naming limit or margin.  Seen failing as quoted; limit=-1 was taken."""
    from osom import operability as op
    case = osom.cases.crane_operation(t_end=60.0)
    with pytest.raises(ValueError, match=r"^limit = -1.0 is out of range: allowed \(0, inf\)"):
        op.bind_all([op.ThrusterUtilisation(limit=-1)], case)
    with pytest.raises(ValueError, match=r"^limit must be a number, not str"):
        op.bind_all([op.ThrusterUtilisation(limit="a")], case)
    with pytest.raises(ValueError, match=r"^margin = inf is out of range: allowed a finite number rad"):
        op.bind_all([op.EndStops(margin=math.inf)], case)
    with pytest.raises(ValueError, match=r"^margin must be a number, not str"):
        op.bind_all([op.EndStops(margin="a")], case)
    ok = op.bind_all([op.ThrusterUtilisation(), op.EndStops(margin=-0.01)], case)
    assert [c.limit for c in ok] == [1.0, -0.01]


# -- sweep: the grid and the run settings, before any run -------------------------------------

def test_a_zip_sweep_over_generators_runs_every_point():
    """sweep(mode="zip") with generators as the grid's values runs both points.  Seen
    failing: the length check read the generators, so the sweep ran nothing and returned an
    empty table as if fine."""
    from concurrent.futures import ThreadPoolExecutor
    case = osom.cases.single_cylinder(t_end=0.02)
    with ThreadPoolExecutor(1) as ex:
        df = osom.sweep(case, {"load": (x for x in [10e3, 20e3]), "kp": iter([0.01, 0.02])}, mode="zip",
                        executor=ex, progress=False)
    assert df["load"].tolist() == [10e3, 20e3] and df["kp"].tolist() == [0.01, 0.02]
    assert df["error"].isna().all()


@pytest.mark.parametrize("grid, what", [({"load": 10e3}, r"grid\['load'\] = 10000.0: allowed a sequence"),
                                        ({"load": "10e3"}, r"grid\['load'\] = '10e3': allowed a sequence"),
                                        ([("load", [10e3])], "grid must be a mapping")])
def test_a_sweep_grid_that_is_not_name_to_values_is_refused(grid, what):
    """A single number or a text as a grid's values, or a list of pairs as the grid:
    ValueError saying what a grid is.  Seen failing: TypeError "'float' object is not
    iterable", a sweep over the characters '1', '0', 'e', '3' (refused only by with_params as
    a str load), and TypeError "list indices must be integers or slices, not tuple"."""
    with pytest.raises(ValueError, match=what):
        osom.sweep(osom.cases.single_cylinder(t_end=0.02), grid, progress=False)


@pytest.mark.parametrize("kw, what", [({"t_end": math.nan}, r"^t_end = nan is not a finite number"),
                                      ({"t_end": -1.0}, r"^t_end = -1 s is out of range"),
                                      ({"t_end": "abc"}, r"^t_end = 'abc' \(str\) has the wrong type"),
                                      ({"dt_out": 0.0}, r"^dt_out = 0 s is out of range")])
def test_a_sweeps_t_end_and_dt_out_are_checked_before_any_run(kw, what):
    """sweep(t_end=nan / -1 / "abc", dt_out=0): ValueError naming the setting and its range,
    raised before any run.  Seen failing: the sweep started its workers and every row ended
    with the error in its error column ("could not convert string to float: 'abc'" for the
    text), a table returned as if the sweep had run."""
    with pytest.raises(ValueError, match=what):
        osom.sweep(osom.cases.single_cylinder(t_end=0.02), {"load": [10e3]}, progress=False, **kw)


# -- the command line: an output or input that cannot work is refused before the computation --

def _no_study(self):
    raise AssertionError("the study ran before the bad argument was refused")


@pytest.mark.parametrize("bad", ["scatter_missing", "scatter_cut", "out_is_a_file"])
def test_osom_operability_refuses_a_bad_scatter_or_out_before_the_study(tmp_path, monkeypatch, capsys, bad):
    """``osom operability`` with a missing or cut --scatter table, or --out an existing
    file: exit 2 with the reason, before the study runs.  Seen failing: the study ran (15 s
    for one cell here, hours for a real table) and only then the command ended with "scatter
    = 'nosuch.csv': no such file", or with "[Errno 17] File exists" and the study's table
    unwritten, its runs lost."""
    from osom.cli import main
    from osom.operability.study import Study
    monkeypatch.setattr(Study, "run", _no_study)
    (tmp_path / "afile").write_text("")
    (tmp_path / "cut.csv").write_text("hs/tz,4-5\n")
    argv = ["operability", "crane_operation", "--tp", "8", "--heading", "0", "--seeds", "1", "--workers", "1",
            "--no-progress", "--out", str(tmp_path / ("afile" if bad == "out_is_a_file" else "out"))]
    if bad != "out_is_a_file":
        argv += ["--scatter", str(tmp_path / ("nosuch.csv" if bad == "scatter_missing" else "cut.csv"))]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert {"scatter_missing": "no such file", "scatter_cut": "scatter hs", "out_is_a_file": "afile"}[bad] in err


def test_osom_run_refuses_a_plots_folder_that_is_a_file_before_the_run(tmp_path, monkeypatch, capsys):
    """``osom run --plots FILE``: exit 2 before the run.  Seen failing: the case ran, the
    plot worker failed with a traceback excerpt, the summary JSON was not written."""
    from osom.cli import main

    def no_run(*a, **k):
        raise AssertionError("the case ran before the bad --plots was refused")
    monkeypatch.setattr(osom.Simulator, "run", no_run)
    (tmp_path / "afile").write_text("")
    assert main(["run", "single_cylinder", "--t-end", "0.02", "--out", str(tmp_path / "out"),
                 "--plots", str(tmp_path / "afile")]) == 2
    assert "File exists" in capsys.readouterr().err


# -- Results.from_csv: an edited or damaged table ---------------------------------------------

@pytest.fixture(scope="module")
def csv_text(tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "r.csv"
    osom.Simulator(osom.cases.single_cylinder()).run(0.05, 0.01).to_csv(path)
    return path.read_text()


@pytest.mark.parametrize("states", ["-3", "400", "2.5", "true"])
def test_from_csv_refuses_a_states_count_that_does_not_fit_the_columns(tmp_path, csv_text, states):
    """A CSV whose ``# states:`` line was edited to -3, 400, 2.5 or true: ValueError naming
    the line and the allowed range.  Seen failing: -3 read 82 of the 85 columns as states,
    400 all of them (the signals taken for states, no error); 2.5 became 2."""
    assert "# states: 40\n" in csv_text
    path = tmp_path / "r.csv"
    path.write_text(csv_text.replace("# states: 40\n", f"# states: {states}\n"))
    with pytest.raises(ValueError, match=r"r\.csv: '# states: .*' is out of range: allowed a whole number in \[0, 85\]"):
        osom.Results.from_csv(path)


def test_from_csv_names_the_file_of_a_bad_row_and_reads_a_table_without_rows_quietly(tmp_path, csv_text):
    """A row cut short but ended by a newline: ValueError naming the file.  Seen failing:
    numpy's "the number of columns changed from 86 to 3 at row 3; use `usecols` ..." alone.
    A table of no rows reads back as 0 rows without numpy's UserWarning "input contained no
    data" (seen before)."""
    import warnings
    lines = csv_text.splitlines(True)
    head = next(i for i, line in enumerate(lines) if line.startswith("t,")) + 2
    (tmp_path / "cut.csv").write_text("".join(lines[:head + 2]) + lines[head + 2][:40] + "\n")
    with pytest.raises(ValueError, match=r"cut\.csv: the number of columns changed"):
        osom.Results.from_csv(tmp_path / "cut.csv")
    (tmp_path / "none.csv").write_text("".join(lines[:head]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = osom.Results.from_csv(tmp_path / "none.csv")
    assert len(r) == 0 and len(r.state_names) == 40 and r.data.shape == (0, 86)


# -- Simulator: the run's own arguments -------------------------------------------------------

@pytest.mark.parametrize("kw", [{"t_end": True}, {"t_end": "1"}, {"t_end": 0.02, "dt_out": "0.01"}],
                         ids=["t_end_bool", "t_end_text", "dt_out_text"])
def test_run_takes_numbers_not_bools_or_text_as_its_times(kw):
    """Simulator.run(True), run("1"), run(0.02, dt_out="0.01"): ParamTypeError (a TypeError
    and a ValueError) naming the argument.  Seen failing: True ran to t = 1 s and "1" to 1 s,
    as if numbers (the Python contract: bools are bools, numbers are numbers); a NumPy
    float is still a number."""
    from osom.params import ParamTypeError
    sim = osom.Simulator(osom.cases.single_cylinder())
    name = next(iter(k for k, v in kw.items() if not isinstance(v, float)))
    with pytest.raises(ParamTypeError, match=rf"^{name} = .* has the wrong type: allowed a number"):
        sim.run(**kw)
    assert sim.t == 0.0 and len(sim.run(np.float64(0.02), np.float64(0.01))) == 3


@pytest.mark.parametrize("dt", [-1.0, 0.0, math.nan, "0.1"])
def test_step_names_dt(dt):
    """Simulator.step(-1 / 0 / nan / "0.1"): an error naming ``dt``.  Seen failing: step(-1)
    and step(nan) said "t_end = ... is out of range: allowed [0, inf) s (the current time
    onwards)", step(0) "dt_out = 0 is out of range", and "0.1" stepped 0.1 s."""
    sim = osom.Simulator(osom.cases.single_cylinder())
    with pytest.raises(ValueError, match=r"^dt = "):
        sim.step(dt)
    assert sim.t == 0.0


@pytest.mark.parametrize("kw", [{"f_min": math.nan}, {"f_min": 10.0, "f_max": 1.0}, {"f_max": -1.0},
                                {"top": 0}], ids=["f_min_nan", "f_min_above_f_max", "f_max_negative", "top_0"])
def test_modes_refuses_a_band_that_holds_nothing(kw):
    """Simulator.modes(f_min=nan), (f_min=10, f_max=1), (f_max=-1), (top=0): ValueError
    naming the arguments.  Seen failing: an empty list of modes, as if the system had no
    oscillatory mode in the band (top=0: modes without the states that carry them)."""
    sim = osom.Simulator(osom.cases.single_cylinder())
    with pytest.raises(ValueError, match=r"^(f_min = .*f_max = .* Hz are out of range|top = 0 is out of range)"):
        sim.modes(**kw)
    assert sim.modes(f_max=1e4)


# -- a live recording cut at its start --------------------------------------------------------

@pytest.mark.parametrize("keep", [0, 10], ids=["empty", "cut_header"])
def test_a_replay_of_a_recording_cut_in_its_header_names_the_file(tmp_path, keep):
    """osom.live.replay of a recording whose PREFIX.frames is empty or cut inside its JSON
    header (a session killed at its start): ValueError naming the file.  Seen failing:
    json's "Expecting value: line 1 column 1 (char 0)", naming no file.  The whole
    recording replays."""
    from osom import live
    prefix = tmp_path / "rec"
    import time
    session = osom.Simulator(osom.cases.single_cylinder()).live(speed=100.0, t_end=0.2, record=str(prefix))
    time.sleep(0.2)                                  # 2 ms of wall time at 100x: the session has ended
    session.stop()
    whole = prefix.with_suffix(".frames").read_bytes()
    assert len(live.replay(prefix, speed=100.0).stop()) > 0
    prefix.with_suffix(".frames").write_bytes(whole[:keep])
    with pytest.raises(ValueError, match=r"rec\.frames is not a live recording's frames: its first line is no whole"):
        live.replay(prefix)


# -- operability Study: its own arguments ------------------------------------------------------

@pytest.fixture(scope="module")
def study_case():
    from osom.operability import crane_operation_criteria
    case = osom.cases.crane_operation(t_end=60.0, hs=1.0)
    return case, crane_operation_criteria(case)


@pytest.mark.parametrize("kw, what", [
    ({"seeds": [1.5]}, r"^seeds = \[1.5\]: give a number of seeds >= 1 or a list"),
    ({"seeds": 1.5}, r"^seeds = 1.5: give a number of seeds >= 1 or a list"),
    ({"heading": [0.0, 2 * math.pi]}, r"^heading has two values of one direction"),
    ({"fd_dt": 0.0}, r"^fd_dt = 0.0 is out of range: allowed \(0, inf\)"),
    ({"fd_dt": math.nan}, r"^fd_dt = nan is out of range"),
    ({"n_omega": 0}, r"^n_omega = 0 is out of range: allowed a whole number >= 2"),
    ({"max_levels": 0}, r"^max_levels = 0 is out of range: allowed a whole number >= 1"),
    ({"fd_start": math.nan}, r"^fd_start = nan is out of range")],
    ids=["seeds_list_1.5", "seeds_1.5", "heading_0_and_2pi", "fd_dt_0", "fd_dt_nan", "n_omega_0", "max_levels_0",
         "fd_start_nan"])
def test_a_study_refuses_arguments_that_would_mislead_it(study_case, kw, what):
    """Study with seeds [1.5] or 1.5, headings 0 and 2 pi, fd_dt 0 or NaN, n_omega 0,
    max_levels 0, fd_start NaN: ValueError naming the argument, at construction.  Seen
    failing: seeds [1.5] ran seed 1 (truncated), 1.5 raised TypeError "'float' object is not
    iterable", 0 and 2 pi became two cells of one direction (weather.operability then
    counts that direction twice), screen() raised ZeroDivisionError (fd_dt 0) or NumPy's
    "arange: cannot compute length" (NaN), n_omega 0 screened over no frequency and
    max_levels 0 and fd_start NaN were taken as given."""
    from osom.operability import Study
    case, crit = study_case
    args = {"tp": [8.0], "heading": [0.0], "progress": False, **kw}
    with pytest.raises(ValueError, match=what):
        Study(case, crit, **args)


def test_a_study_still_takes_whole_float_and_numpy_seeds(study_case):
    """Seeds 2.0 and NumPy integers stay seeds (the check refuses only what is not whole)."""
    from osom.operability import Study
    case, crit = study_case
    st = Study(case, crit, [8.0], [0.0, math.pi], seeds=[np.int64(3), 2.0], progress=False)
    assert st.seeds == [3, 2] and all(type(s) is int for s in st.seeds)


# -- a factory argument masked by a direct setting of the sea ---------------------------------

def test_a_direct_sea_setting_masking_a_factory_argument_is_refused():
    """crane_operation with sea.hs set directly, then hs changed (or both at once): ValueError
    naming sea.hs, as for a component's parameter (tests/test_review_fixes.py).  Seen
    failing: accepted, the run in Hs 1 m while the case's arguments and provenance said
    hs = 3 (the check compared Case.params(), which holds no sea.* key); an operability
    Study, which sets hs through the factory, would have run every level in the same sea.
    A direct sea setting that the argument does not change (sea.heading) still combines."""
    case = osom.cases.crane_operation()
    with pytest.raises(ValueError, match=r"'hs' changes 'sea.hs', which is set directly to 1.0"):
        case.with_params({"sea.hs": 1.0}).with_params({"hs": 3.0})
    with pytest.raises(ValueError, match=r"'hs' changes 'sea.hs'"):
        case.with_params({"sea.hs": 1.0, "hs": 2.0})
    with pytest.raises(ValueError, match=r"'seed' changes 'sea.seed'"):
        case.with_params({"sea.seed": 7}).with_params({"seed": 3})
    c = case.with_params({"sea.heading": 1.0}).with_params({"hs": 3.0})
    assert (c.sea.hs, c.sea.heading, c.args["hs"]) == (3.0, 1.0, 3.0)


# -- a fixed step that blows the state up without overflowing it -------------------------------

@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_a_fixed_step_blow_up_that_stays_finite_is_a_divergence(method):
    """Euler (and RK4) at solver.h = 1 s on the single cylinder, 3 s: a SolverError naming
    the state that ran away, keeping the rows before it and a state within 1e15 of its
    scale.  Seen failing (Euler): the run returned as if fine with states of 4.6e77 (a
    pressure of 1e77 Pa) after 5 s, finite, so the divergence check let them pass; RK4
    stopped at inf (4.5 s) but kept as its "last finite state" one beyond 1e15 times its
    scale.  A step the model can take still runs."""
    case = osom.cases.single_cylinder().with_params({"solver.method": method, "solver.h": 1.0})
    sim = osom.Simulator(case)
    with pytest.raises(osom.SolverError, match=rf"fixed-step {'Euler' if method == 'euler' else 'RK4'} diverged at") as e:
        sim.run(3.0 if method == "euler" else 5.0, 0.5)
    scale = sim._core.state_scale()
    assert np.all(np.abs(sim.state) <= 1e15 * scale) and np.all(np.abs(e.value.results.states) <= 1e15 * scale)
    assert len(osom.Simulator(case.with_params({"solver.h": 1e-7})).run(1e-4, 5e-5)) == 3


def test_fmu_outputs_given_as_one_name_says_a_list_is_wanted(tmp_path):
    """osom.fmu.export(outputs="cylinder.x"): ValueError saying a list is wanted, and no
    file.  Seen failing: "outputs: '.', 'c', 'd', 'e', 'i', 'l', 'n', 'r', 'x', 'y' are no
    state or signal", the text taken letter by letter."""
    from osom import fmu
    with pytest.raises(ValueError, match=r"^outputs = 'cylinder.x': allowed a list of state or signal names"):
        fmu.export(osom.cases.single_cylinder(), tmp_path / "a.fmu", outputs="cylinder.x")
    assert not (tmp_path / "a.fmu").exists()


# -- a live session's set-point and e-stop ------------------------------------------------------

def test_live_set_dp_and_estop_refuse_what_the_case_would_refuse():
    """Live.set_dp(north=1e9) and Live.estop("false"): a ValueError naming the argument and
    the range of dp.n_set, a ParamTypeError for the text.  Seen failing: both accepted, the
    DP sent 1e9 m north (the case's own dp.n_set allows +-1e7 m) and estop("false")
    engaged the e-stop (a non-empty text is true).  A set-point in range still moves it."""
    from osom.params import ParamTypeError
    session = osom.Simulator(osom.cases.crane_operation()).live(speed=1.0, paused=True)
    try:
        with pytest.raises(ValueError, match=r"^north = 1000000000.0 m is out of range: allowed \[-1e\+07, 1e\+07\] m "
                                             r"\(the range of dp.n_set"):
            session.set_dp(north=1e9)
        with pytest.raises(ParamTypeError, match=r"^on = 'false' \(str\) has the wrong type: allowed True or False"):
            session.estop("false")
        assert not session.stats()["estop"]
        session.set_dp(north=5.0, heading=0.1)
        session.estop(np.bool_(True))
        assert session.stats()["estop"]
    finally:
        session.stop()
