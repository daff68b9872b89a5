"""Reliability of the public surface against bad input (task fix13; the FMU as a host sees it
is tests/test_fmu_host.py): each test says what it checks and, where it was seen failing
before its fix, what it raised or did then; a test without that note guards what a fix must
keep (it passed before as after)."""
import numpy as np
import pytest

from osom.params import ParamTypeError

BOX = dict(tz=7.0, mass=40e3, volume=9.0, a33=1e4, cs=5.0, cd=1.0, slam_area=9.0, drag_area=9.0,
           waterplane_area=9.0, depth=0.5, v_crane_tip=0.6, a_crane_tip=0.5, eta_crane_tip=0.7)


# -- splash.simplified_method: NumPy numbers are numbers -----------------------------------

@pytest.mark.parametrize("hs", [np.int64(2), np.float32(2.0), np.array(2.0), np.array([2.0])[0]])
def test_simplified_method_takes_numpy_numbers(hs):
    """simplified_method(hs=np.int64(2)) (a NumPy float32, a 0-d array): the result of hs=2.0,
    its values plain floats.  Seen failing: 'simplified_method: hs = np.int64(2), allowed a
    finite number >= 0' (only int and float were numbers)."""
    from osom.splash import simplified_method
    ref = simplified_method(hs=2.0, **BOX)
    got = simplified_method(hs=hs, **BOX)
    assert got == ref
    assert type(got["f_hyd"]) is float and type(got["zeta_a"]) is float


@pytest.mark.parametrize("bad, err, match", [
    (dict(hs=True), ParamTypeError, r"^simplified_method: hs = True \(bool\) has the wrong type: allowed a number$"),
    (dict(tz="7"), ParamTypeError, r"^simplified_method: tz = '7' \(str\) has the wrong type"),
    (dict(mass=np.array([4e4, 5e4])), ParamTypeError, r"^simplified_method: mass = .* of shape \(2,\)\) has the wrong"),
    (dict(depth=np.float64("nan")), ValueError, r"^simplified_method: depth = nan, allowed a finite number >= 0$"),
    (dict(tz=np.int64(0)), ValueError, r"^simplified_method: tz = 0.0, allowed a finite number > 0$"),
])
def test_simplified_method_refuses_what_is_no_number_naming_it(bad, err, match):
    """A bool, a text, an array of two: ParamTypeError naming the argument; NaN and 0 where
    > 0 is needed: ValueError with the range.  Seen failing: hs=True ran as hs = 1 m."""
    from osom.splash import simplified_method
    with pytest.raises(err, match=match):
        simplified_method(**{"hs": 2.0, **BOX, **bad})


# -- weather.tz_to_tp: an empty array is an empty result ------------------------------------

def test_tz_to_tp_of_an_empty_array_is_an_empty_array_of_its_shape():
    """tz_to_tp is elementwise over an array of periods (as NumPy's ufuncs are): an empty one
    gives an empty float array of the same shape, as its docstring says (the decision of
    this round: a legitimate empty result, not an error; its one caller in osom, the scatter
    table's period classes, never passes an empty one)."""
    from osom import weather
    for tz, shape in (([], (0,)), (np.zeros((2, 0)), (2, 0))):
        out = weather.tz_to_tp(tz)
        assert isinstance(out, np.ndarray) and out.shape == shape and out.dtype == float
    assert "empty" in weather.tz_to_tp.__doc__


# -- the live server's messages: a huge integer, Infinity ----------------------------------

@pytest.mark.parametrize("text, match", [
    ('{"cmd":"lever","name":"slew","value":1' + "0" * 400 + "}", r"^lever\.value = inf is out of range"),
    ('{"cmd":"dp","north":-1' + "0" * 400 + "}", r"^dp\.north = -inf is out of range: allowed a number in "
                                                 r"\[-10000, 10000\] m$"),
    ('{"cmd":"sea","hs":1' + "0" * 400 + "}", r"^hs = inf is out of range: allowed \[0, 25\] m$"),
    ('{"cmd":"dp","north":Infinity}', r"^dp\.north = inf is out of range"),
    ('{"cmd":"dp","east":-Infinity}', r"^dp\.east = -inf is out of range"),
    ('{"cmd":"dp","east":NaN}', r"^dp\.east = nan is out of range"),
], ids=["lever-10**400", "dp-north--10**400", "sea-hs-10**400", "Infinity", "-Infinity", "NaN"])
def test_live_message_with_a_huge_integer_or_infinity_is_a_protocol_error(text, match):
    """A message of 1 KB at most may hold an integer of 400 digits, which no float holds:
    parse refuses it as ProtocolError (the server's error reply to that client) naming the
    field, as inf.  Seen failing: OverflowError ('int too large to convert to float'),
    which the server's reader takes for a broken connection: the client was dropped with no
    reply.  JSON's Infinity was named 'nan' in the message (now inf, -inf, nan as sent)."""
    from osom.live_server.protocol import ProtocolError, parse
    with pytest.raises(ProtocolError, match=match):
        parse(text, {"slew": 0.1, "boom": 0.1, "jib": 0.1, "winch": 0.5})


def test_live_check_sea_names_an_integer_beyond_the_floats():
    """osom.live.check_sea (Live.set_sea's check) given 10**400: ValueError naming hs and its
    range.  Seen failing: OverflowError."""
    from osom.live import check_sea
    with pytest.raises(ValueError, match=r"^hs = inf is out of range: allowed \[0, 25\] m$"):
        check_sea("hs", 10 ** 400)
    assert check_sea("hs", 3) == 3.0


# -- weather.weather_windows: a hindcast series edited by hand ------------------------------

def _series_csv(tmp_path, rows, header="time,hs,tp"):
    p = tmp_path / "s.csv"
    p.write_text(header + "\n" + "\n".join(rows) + "\n")
    return p


def _times(n=40):
    import pandas as pd
    return [str(x) for x in pd.date_range("2000-01-01", periods=n, freq="3h")]


@pytest.mark.parametrize("edit, match", [
    (lambda r: r[:5] + [r[5].replace(",1.0,", ",1,5,")] + r[6:], None),      # a decimal comma: one cell too many
    (lambda r: r[:5] + [r[5].replace(",1.0,", ",1.0m,")] + r[6:], r"series hs at 2000-01-01 15:00:00: '1.0m' is not "
                                                                   r"a number \(leave the cell empty or NaN where "
                                                                   r"unknown\)"),
    (lambda r: r[:7] + [r[7].replace(",8.0", ",x")] + r[8:], r"series tp at 2000-01-01 21:00:00: 'x' is not a number"),
], ids=["decimal-comma", "hs-unit", "tp-text"])
def test_windows_refuse_a_text_in_a_number_column_naming_the_cell(tmp_path, edit, match):
    """A hindcast CSV with a text where a number belongs ('1.0m', 'x'): ValueError naming
    the column, the sample's time and the text; an empty cell stays NaN (unknown).  Seen
    failing: the text was taken as NaN without a word (a column of '1,5' decimal commas in
    quotes would have been all unknown)."""
    from osom import weather
    rows = [f"{t},1.0,8.0" for t in _times()]
    rows_e = edit(rows)
    p = _series_csv(tmp_path, rows_e)
    if match is None:            # pandas refuses the ragged line itself
        with pytest.raises(ValueError, match="not a CSV table"):
            weather.weather_windows(p, 2.0, 6 * 3600.0, 0.0)
        return
    with pytest.raises(ValueError, match=match):
        weather.weather_windows(p, 2.0, 6 * 3600.0, 0.0)
    rows[5] = rows[5].replace(",1.0,", ",,")              # empty: unknown, taken
    weather.weather_windows(_series_csv(tmp_path, rows), 2.0, 6 * 3600.0, 0.0)


def test_windows_refuse_times_that_are_numbers(tmp_path):
    """A series whose times are numbers (0, 1, 2 in a CSV's first column; a DataFrame with no
    time column and its default RangeIndex; a netCDF time without CF units): ValueError
    saying dates are wanted.  Seen failing: the numbers were read as nanoseconds since
    1970 (40 samples 1 ns apart) and the windows computed over them."""
    import pandas as pd
    from osom import weather
    p = _series_csv(tmp_path, [f"{i},1.0,8.0" for i in range(40)])
    for series in (p, pd.DataFrame({"hs": np.ones(40), "tp": 8.0})):
        with pytest.raises(ValueError, match=r"series times are numbers \(0, 1, 2, \.\.\.\), not dates"):
            weather.weather_windows(series, 2.0, 6 * 3600.0, 0.0)


def test_windows_refuse_times_beyond_the_calendar_naming_them(tmp_path):
    """Dates outside 1677-2262 (pandas' nanosecond times): ValueError naming the series'
    times and the range.  Seen failing: 1000-01-01 and 3000-01-01 wrapped around to 2169
    and 1830 (pandas 3 reads them in microseconds, to_numpy(datetime64[ns]) wraps), then an
    OverflowError ('Python int too large to convert to C long'); dates a few centuries
    out ran on the wrapped times."""
    from osom import weather
    for rows in (["1000-01-01,1,8", "3000-01-01,1,8"], ["1600-01-01 00:00,1,8", "1600-01-01 03:00,1,8"]):
        with pytest.raises(ValueError, match=r"series times could not be read as dates: .*\(allowed 1677-09-21"):
            weather.weather_windows(_series_csv(tmp_path, rows), 2.0, 6 * 3600.0, 0.0)


def test_windows_refuse_two_columns_of_one_name(tmp_path):
    """Columns 'hs' and 'Hs' (the names are read without case): ValueError naming both.
    Seen failing: the last one was used without a word."""
    from osom import weather
    p = _series_csv(tmp_path, [f"{t},1.0,3.0" for t in _times()], header="time,hs,Hs")
    with pytest.raises(ValueError, match=r"series has two columns for hs: 'hs' and 'Hs'"):
        weather.weather_windows(p, 2.0, 6 * 3600.0, 0.0)


def test_windows_read_iso_dates_of_mixed_precision(tmp_path):
    """A CSV whose first time is a date and the others dates and times ('2000-01-01',
    '2000-01-01 03:00', ISO 8601 both): read as such.  Seen failing: 'series times could not
    be read as dates: unconverted data remains ... passing format=...' (pandas takes the
    first one's format for all; weather_windows has no format to pass)."""
    from osom import weather
    rows = [f"{t},1.0,8.0" for t in _times()]
    ref = weather.weather_windows(_series_csv(tmp_path, rows), 2.0, 6 * 3600.0, 0.0)
    rows[0] = rows[0].replace(" 00:00:00", "")
    assert rows[0].startswith("2000-01-01,")
    got = weather.weather_windows(_series_csv(tmp_path, rows), 2.0, 6 * 3600.0, 0.0)
    assert got.windows.equals(ref.windows) and len(ref.windows) == 1


# -- osom.report: the case and the run it is given -----------------------------------------

@pytest.fixture(scope="module")
def cylinder_run():
    import osom
    case = osom.cases.single_cylinder()
    return case, osom.Simulator(case).run(0.05, 0.01)


@pytest.mark.parametrize("fn", ["summary", "setup", "plots", "start"])
def test_report_refuses_a_run_of_another_case_and_what_is_no_case_or_run(cylinder_run, tmp_path, fn):
    """report.summary / setup / plots / Plotter.start given the results of another case: a
    ValueError naming both cases, no figure written; given None or a case's name for the
    case or the results: ParamTypeError naming the argument.  Seen failing: a vessel's
    summary and figures ('osom_vessel_cylinder.png') were made of the cylinder's run without
    a word; None and 'single_cylinder' raised AttributeError ('... has no attribute')."""
    import osom
    from osom import report
    case, res = cylinder_run
    other = osom.cases.get("osom_vessel")
    if fn == "start":
        p = report.Plotter()
        call = lambda c, r: p.start(c, r, tmp_path)           # noqa: E731
    elif fn == "plots":
        call = lambda c, r: report.plots(c, r, tmp_path)      # noqa: E731
    else:
        call = getattr(report, fn)
    with pytest.raises(ValueError, match=r"^res = the results of case 'single_cylinder', not of case "
                                         r"'osom_vessel' \(the case given\)$"):
        call(other, res)
    with pytest.raises(ParamTypeError, match=r"^case = None \(NoneType\) has the wrong type: allowed an osom\.Case"):
        call(None, res)
    with pytest.raises(ParamTypeError, match=r"^res = 'single_cylinder' \(str\) has the wrong type: allowed an "
                                             r"osom\.Results"):
        call(case, "single_cylinder")
    assert list(tmp_path.iterdir()) == []


# -- weather.operability: headings, weights and partial ------------------------------------

def _two_heading_limit():
    import xarray as xr
    return xr.DataArray(np.full((3, 2), 2.0), dims=("tp", "heading"),
                        coords={"tp": [6.0, 8.0, 10.0], "heading": [0.0, 1.0]})


@pytest.mark.parametrize("kw, err, match", [
    (dict(headings=[]), ValueError, r"^headings = \[\]: give at least one heading of the hs_limit table \(\[0\.0, 1\.0\]\)"),
    (dict(headings=[0.0, 2 * np.pi]), ValueError, r"^headings .*one direction"),
    (dict(heading_weights="ab"), ParamTypeError, r"^heading_weights = 'ab' \(str\) has the wrong type: allowed "
                                                 r"numbers, one per heading"),
    (dict(partial="no"), ParamTypeError, r"^partial = 'no' \(str\) has the wrong type: allowed True or False"),
], ids=["headings-empty", "heading-twice", "weights-text", "partial-text"])
def test_operability_refuses_headings_weights_and_partial_that_mean_nothing(kw, err, match):
    """weather.operability(headings=[]) (one heading twice, heading_weights='ab',
    partial='no'): an error naming the argument.  Seen failing: IndexError ('arrays used
    as indices must be of integer type'); 0 and 2 pi counted as two headings (their weight
    twice); "could not convert string to float: 'ab'" naming nothing; partial='no' ran as
    partial=True (a non-empty text is true)."""
    from osom import weather
    with pytest.raises(err, match=match):
        weather.operability(_two_heading_limit(), "north_atlantic", **kw)


@pytest.mark.parametrize("bad", [50, "50", None], ids=["number", "text", "None"])
def test_windows_percentiles_not_a_sequence_of_numbers_is_refused_naming_it(bad):
    """weather_windows(percentiles=50 | '50' | None): ParamTypeError naming percentiles and
    asking for a sequence.  Seen failing: 50 a TypeError ('int' object is not iterable), '50'
    'percentiles must be a number, not str ('5')' (its first character), None a TypeError."""
    import pandas as pd
    from osom import weather
    t = pd.date_range("2000-01-01", periods=40, freq="3h")
    df = pd.DataFrame({"hs": np.ones(40), "tp": 8.0}, index=t)
    with pytest.raises(ParamTypeError, match=r"^percentiles = .* has the wrong type: allowed a sequence of numbers "
                                             r"in \[0, 100\] \(e\.g\. \(10, 50, 90\)\)$"):
        weather.weather_windows(df, 2.0, 6 * 3600.0, 0.0, percentiles=bad)


# -- osom.fmu.export(outputs=[]) -------------------------------------------------------------

@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_fmu_with_no_outputs_validates(tmp_path, version):
    """fmu.export(case, outputs=[]) (an FMU for its inputs and its VTF stream only): its
    modelDescription.xml validates against the standard's schema.  Seen failing (2.0): empty
    <Outputs/> and <InitialUnknowns/> elements, which the schema refuses ('Missing child
    element(s)'): an FMU FMPy's validation and strict importers reject."""
    pytest.importorskip("fmpy")
    from fmpy.validation import validate_fmu
    import osom
    from osom import fmu
    p = fmu.export(osom.cases.single_cylinder(t_end=1.0), tmp_path / "a.fmu", outputs=[], fmi_version=version)
    assert validate_fmu(str(p)) == []
