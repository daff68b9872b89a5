"""Reliability of the public surface against bad input (task fix10): each test says what it
checks and, where it was seen failing before its fix, what it raised or did then; a test
without that note guards what a fix must keep (it passed before as after)."""
import json
import math
import re

import numpy as np
import pytest

import osom


# -- figures: an interrupted save leaves the previous file, never half a figure --------------

def test_an_interrupted_figure_save_leaves_the_old_file_and_no_torn_one(tmp_path):
    """osom.viz.save (the plots of ``osom run``) on a figure whose drawing fails half-way (an
    error, or Ctrl-C): the file at the path is the one before, whole, and no temporary stays.
    Seen failing: savefig wrote straight to the path, which held a torn SVG (its head and no
    end) after the error."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from osom import viz

    class Broken(Line2D):
        def draw(self, renderer):
            raise KeyboardInterrupt

    path = tmp_path / "fig.svg"
    fig = Figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    assert viz.save(fig, path) == path
    good = path.read_bytes()
    assert good.rstrip().endswith(b"</svg>")
    fig.axes[0].add_line(Broken([0, 1], [1, 0]))
    with pytest.raises(KeyboardInterrupt):
        viz.save(fig, path)
    assert path.read_bytes() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.svg"]


def test_a_saved_figure_keeps_its_format_from_the_suffix(tmp_path):
    """viz.save writes through a temporary file; the format still comes from the path's
    suffix (PNG, SVG, PDF), and missing folders are made."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from osom import viz
    fig = Figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    heads = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}
    for ext, head in heads.items():
        out = viz.save(fig, tmp_path / "a" / f"f.{ext}")
        assert out.read_bytes().startswith(head), ext
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["f.pdf", "f.png", "f.svg"]
    out = viz.save(fig, tmp_path / "noext")
    assert out == tmp_path / "noext" and out.read_bytes().startswith(b"\x89PNG")


# -- provenance: a summary or netCDF file edited into another shape names the file ---------

@pytest.fixture(scope="module")
def short_run():
    return osom.Simulator(osom.cases.single_cylinder()).run(0.02, 0.01)


@pytest.mark.parametrize("text, what", [
    ("3", "no osom provenance found"),
    ("null", "no osom provenance found"),
    ('{"provenance": 3}', "no osom provenance found"),
    ('{"parameters": [], "factory": "single_cylinder"}', "its 'parameters' is \\[\\] \\(list\\)"),
    ('{"parameters": {}, "factory": ["single_cylinder"]}', "its 'factory' is"),
    ('{"parameters": {}, "factory": "single_cylinder", "arguments": [1]}', "its 'arguments' is \\[1\\]"),
    ('{"parameters": {}, "factory": "single_cylinder", "overrides": [1]}', "its 'overrides' is \\[1\\]"),
    ('{"parameters": {}, "factory": "single_cylinder", "run": 5}', "its 'run' is 5 \\(int\\)"),
], ids=["number", "null", "provenance_number", "parameters_list", "factory_list", "arguments_list",
        "overrides_list", "run_number"])
def test_a_summary_of_another_shape_is_refused_naming_the_file_and_the_item(tmp_path, text, what):
    """Case.from_provenance on a summary .json that is JSON but not shaped as osom writes it
    (an edit gone wrong): ValueError naming the file and the item.  Seen failing: TypeError
    "argument of type 'int' is not iterable", "... argument after ** must be a mapping, not
    list", "cannot convert dictionary update sequence element #0 to a sequence", "unhashable
    type: 'list'" and AttributeError "'list' object has no attribute 'get'", none naming the
    file."""
    (tmp_path / "s.json").write_text(text)
    with pytest.raises(ValueError, match=rf"s\.json: {what}"):
        osom.Case.from_provenance(tmp_path / "s.json")


def test_a_netcdf_whose_provenance_attribute_is_not_json_names_the_file(tmp_path, short_run):
    """A results .nc whose 'provenance' attribute was edited or cut: ValueError naming the
    file and the attribute.  Seen failing: a bare JSONDecodeError ("Expecting property name
    enclosed in double quotes") naming neither."""
    pytest.importorskip("xarray")
    ds = short_run.to_xarray()
    ds.attrs["provenance"] = ds.attrs["provenance"][:40]
    ds.to_netcdf(tmp_path / "r.nc")
    with pytest.raises(ValueError, match=r"r\.nc: its attribute 'provenance' is not the JSON osom wrote"):
        osom.Case.from_provenance(tmp_path / "r.nc")


def test_a_whole_summary_still_rebuilds_its_case(tmp_path, short_run):
    """The shape checks take what osom writes: a summary, its provenance and a Results."""
    (tmp_path / "s.json").write_text(json.dumps({"provenance": short_run.provenance}))
    for src in (tmp_path / "s.json", short_run.provenance, short_run):
        assert osom.Case.from_provenance(src).name == "single_cylinder"


# -- studies: a bisection that cannot end, a window that holds no time ----------------------

def _fake_liftable(monkeypatch, heaviest=150e3):
    """studies.liftable replaced by a rule (lifts up to ``heaviest`` kg) that counts its calls
    and stops a bisection that would not end after 200 of them (no simulation runs)."""
    from osom import studies
    calls = []

    def liftable(load, **kw):
        calls.append(load)
        if len(calls) > 200:
            raise RuntimeError("the bisection does not end")
        return load <= heaviest
    monkeypatch.setattr(studies, "liftable", liftable)
    return calls


@pytest.mark.parametrize("kw, what", [
    (dict(tol=0.0), r"tol = 0.0 kg is out of range: allowed \(0, inf\) kg"),
    (dict(tol=-1.0), r"tol = -1.0 kg is out of range"),
    (dict(tol=math.nan), r"tol = nan kg is out of range"),
    (dict(tol="2e3"), r"tol = '2e3' \(str\) is not a number"),
    (dict(lo=100e3, hi=50e3), r"lo = 100000.0 kg, hi = 50000.0 kg is out of range: allowed finite loads with lo < hi"),
    (dict(hi=math.inf), r"hi = inf kg is out of range"),
], ids=["tol_0", "tol_negative", "tol_nan", "tol_text", "lo_above_hi", "hi_inf"])
def test_max_load_refuses_a_tol_or_bracket_that_means_nothing_before_any_run(monkeypatch, kw, what):
    """studies.max_load with tol <= 0 or NaN, a text tol, or a bracket with lo >= hi:
    ValueError naming it, before any run.  Seen failing: tol = 0 and tol < 0 bisected without
    end (a 20 s simulation each step, once the bracket was two adjacent floats), tol = NaN
    returned lo untested, lo > hi returned hi (50 t, below the liftable lo)."""
    from osom import studies
    calls = _fake_liftable(monkeypatch)
    with pytest.raises(ValueError, match=what):
        studies.max_load(**kw)
    assert calls == []


def test_max_load_still_bisects_to_tol(monkeypatch):
    """The checks leave a good bracket's bisection alone: within tol below the heaviest load."""
    from osom import studies
    calls = _fake_liftable(monkeypatch, heaviest=150e3)
    m = studies.max_load(lo=100e3, hi=180e3, tol=1e3)
    assert 149e3 <= m <= 150e3 and len(calls) < 20


def test_lag_in_a_window_without_samples_names_the_window_and_the_run():
    """studies.lag over a window the run does not reach (or t0 > t1): ValueError naming
    t0, t1 and the run's span.  Seen failing: "zero-size array to reduction operation
    minimum which has no identity"."""
    from osom import studies
    t = np.linspace(0.0, 5.0, 51)
    with pytest.raises(ValueError, match=r"t0 = 10 s to t1 = 20 s holds none of the run's times "
                                         r"\(the run spans \[0, 5\] s\)"):
        studies.lag(t, t, t, t0=10, t1=20)
    with pytest.raises(ValueError, match="t0 = 3 s to t1 = 1 s holds none"):
        studies.lag(t, t, t, t0=3, t1=1)
    assert studies.lag(t, np.minimum(t, 2.0), np.minimum(t - 0.5, 2.0)) == pytest.approx(0.5)


def test_tracking_metrics_of_a_run_that_ends_before_the_lift(short_run):
    """tracking_metrics (and sensitivity_metrics) of a run shorter than t_lift (a short
    probe, a run a SolverError cut): the lift's metrics NaN or 0 as documented, not an
    error.  Seen failing: "zero-size array to reduction operation minimum which has no
    identity" from lag."""
    from osom import studies
    m = studies.tracking_metrics(short_run, target=2.0)
    assert math.isnan(m["lag_s"]) and math.isnan(m["p_acc_mean_bar"]) and m["peak_speed_lift"] == 0.0
    assert math.isfinite(m["x_max"])
    s = studies.sensitivity_metrics(short_run)
    assert math.isnan(s["tracking_rms_m"])
    one = osom.Results(short_run.data[:1], short_run.state_names, [short_run.units[n] for n in short_run.state_names],
                       short_run.names[len(short_run.state_names):],
                       [short_run.units[n] for n in short_run.names[len(short_run.state_names):]])
    assert math.isnan(studies.tracking_metrics(one, target=2.0)["lag_s"])


# -- initial states the C core's range does not allow ----------------------------------------

@pytest.mark.parametrize("x", [-5.0, -1e-3, 2.6, 1e9])
def test_a_cylinder_started_outside_its_stroke_is_refused_naming_init_x_and_the_stroke(x):
    """cylinder.init.x (the state, set directly) outside [0, stroke]: ValueError naming
    init.x, its unit and the stroke, when the case is set, as x_init (the parameter) is.
    Seen failing: accepted; the run then stopped with "CVODE made no progress ... Likely
    cause: the time's rounding at this t ..." (a negative chamber volume), naming neither."""
    base = osom.cases.single_cylinder()
    with pytest.raises(ValueError, match=r"cylinder 'cylinder': init\.x = \S+ m is out of range: "
                                         r"allowed \[0, stroke = 2\.5 m\].*cylinder\.init\.x"):
        base.with_params({"cylinder.init.x": x})


def test_a_cylinder_started_within_its_stroke_starts_there():
    """init.x inside the stroke (its ends too) is taken: the run's first row holds it."""
    base = osom.cases.single_cylinder()
    for x in (0.0, 1.25, 2.5):
        res = osom.Simulator(base.with_params({"cylinder.init.x": x})).run(0.01, 0.01)
        assert res["cylinder.x"][0] == x


# -- WAMIT files: a line of nan/inf, a binary file ------------------------------------------

_PER = f"{2 * math.pi:.15f}"
_WAMIT = {".1": f"0.0 3 3 1.5\n{_PER} 3 3 2.0 0.5\n",
          ".3": f"{_PER} 90.0 3 0.5 180.0 -0.5 0.0\n",
          ".hst": "3 3 0.25\n"}


def _wamit(tmp_path, ext=None, text=None):
    for e, t in _WAMIT.items():
        data = text if e == ext else t
        (tmp_path / f"hand{e}").write_bytes(data if isinstance(data, bytes) else data.encode())
    return tmp_path / "hand"


@pytest.mark.parametrize("ext, line, shown", [
    (".1", f"{_PER} inf 3 2.0 0.5", "inf"),
    (".1", f"{_PER} 3 nan 2.0 0.5", "nan"),
    (".1", f"{_PER} 3 3 nan 0.5", "nan"),
    (".1", f"nan 3 3 2.0 0.5", "nan"),
    (".3", f"{_PER} 90.0 3 0.5 180.0 inf 0.0", "inf"),
    (".hst", "3 nan 0.25", "nan"),
    (".hst", "3 3 -inf", "-inf"),
], ids=["1_mode_inf", "1_mode_nan", "1_value_nan", "1_period_nan", "3_value_inf", "hst_mode_nan", "hst_value_inf"])
def test_a_wamit_line_with_nan_or_inf_names_the_file_and_the_line(tmp_path, ext, line, shown):
    """read_wamit on a file whose line (the second for .1, the first otherwise) holds nan or
    inf, as a mode index or a value: ValueError naming the file and the line.  Seen failing:
    OverflowError "cannot convert float infinity to integer", ValueError "cannot convert
    float NaN to integer" and "VesselHydro.added_mass: non-finite values", none naming the
    file or the line."""
    from osom.hydro.wamit import read_wamit
    assert read_wamit(_wamit(tmp_path)).omega.tolist() == [pytest.approx(1.0)]
    lines = _WAMIT[ext].splitlines()
    k = 1 if ext == ".1" else 0
    lines[k] = line
    base = _wamit(tmp_path, ext, "\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"read_wamit: .*hand{re.escape(ext)}:{k + 1}: .*holds nan or inf"):
        read_wamit(base)


def test_a_binary_file_given_as_wamit_output_names_the_file(tmp_path):
    """read_wamit where base.3 is not text (another program's binary output under that name):
    ValueError naming the file.  Seen failing: a bare UnicodeDecodeError ("'utf-8' codec can't
    decode byte 0xff ...") naming no file."""
    from osom.hydro.wamit import read_wamit
    base = _wamit(tmp_path, ".3", b"\xff\xfe\x00\x01binary")
    with pytest.raises(ValueError, match=r"read_wamit: .*hand\.3: not a WAMIT \.3 file of text"):
        read_wamit(base)


# -- a live recording's prefix that names a folder -------------------------------------------

@pytest.mark.parametrize("prefix", ["{d}/", "{d}/.", "{d}/.."], ids=["slash", "dot", "dotdot"])
def test_a_recording_prefix_naming_a_folder_is_refused_and_writes_nothing(tmp_path, prefix):
    """Simulator.live(record=...) with a prefix that names a folder ('out/', 'out/.'):
    ValueError naming record and saying a prefix inside it is wanted; no file written, the
    Simulator not left claimed.  Seen failing: accepted; the session wrote the hidden files
    out/.csv, .frames, .vtf (and '..csv' beside the folder for 'out/.')."""
    d = tmp_path / "out"
    d.mkdir()
    sim = osom.Simulator(osom.cases.single_cylinder())
    with pytest.raises(ValueError, match=r"record = .* names a folder, not a path prefix.*e\.g\. .*session"):
        sim.live(speed=100.0, t_end=0.05, record=prefix.format(d=d))
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["out"]
    assert sim.t == 0.0 and len(sim.run(0.01, 0.01)) == 2


# -- osom run stopped by Ctrl-C keeps its rows -----------------------------------------------

def test_osom_run_stopped_by_ctrl_c_writes_the_rows_so_far(tmp_path, capsys):
    """SIGINT 0.5 s into `osom run crane_operation --t-end 150`: exit code 130, the table and
    the summary of the rows computed written (the summary's error says it was interrupted),
    no plots.  Seen failing: the KeyboardInterrupt (with its .results) went out of main as a
    traceback and nothing was written: the rows were lost."""
    import signal
    import threading
    from osom import cli
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("SIGINT reaches the main thread only")
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, lambda: __import__("os").kill(__import__("os").getpid(), signal.SIGINT))
    try:
        timer.start()
        rc = cli.main(["run", "crane_operation", "--t-end", "150", "--dt-out", "0.1", "--out", str(tmp_path)])
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, old)
    err = capsys.readouterr().err
    assert rc == 130 and "interrupted (Ctrl-C) at t = " in err
    res = osom.Results.from_csv(tmp_path / "crane_operation.csv")
    assert 0.0 < res.t[-1] < 150.0 and len(res) > 1
    summary = json.loads((tmp_path / "crane_operation_summary.json").read_text())
    assert summary["error"].startswith("interrupted (Ctrl-C) at t = ") and summary["rows recorded"] == len(res)
    assert not list(tmp_path.glob("plots/*.png"))


# -- values Python converts but osom should not take: a bool or text wave height, 10**400 ----

@pytest.mark.parametrize("value", [True, "2", b"2"], ids=["bool", "str", "bytes"])
def test_a_sea_field_set_to_a_bool_or_text_is_refused_naming_it(value):
    """Case.with_params({"sea.hs": True}) (and "2"): ValueError naming sea.hs, as the factory's
    hs and every other parameter refuse a bool or a string.  Seen failing: accepted, the sea
    kept hs = True (a 1 m sea) or the string '2' (in the case, its listing and provenance)."""
    case = osom.cases.crane_operation()
    with pytest.raises(ValueError, match=r"sea\.hs must be a number, not"):
        case.with_params({"sea.hs": value})
    with pytest.raises(ValueError, match=r"hs must be a number, not"):
        osom.waves.Sea(hs=value, tp=8.0)
    assert case.with_params({"sea.hs": np.float64(2.0)}).sea.hs == 2.0


@pytest.mark.parametrize("where", ["factory_float", "factory_int", "t_end", "solver", "component", "node", "init",
                                   "fluid", "sea", "run"])
def test_an_integer_beyond_the_floats_is_refused_naming_the_parameter(where):
    """10**400 (a Python int no float holds) for a factory argument, a case setting, a
    component, node, fluid or sea parameter, an initial state, and Simulator.run's t_end:
    ValueError naming the parameter.  Seen failing: OverflowError "int too large to convert
    to float", naming nothing (and, from osom run --set, a traceback)."""
    big = 10**400
    case = osom.cases.single_cylinder()
    call, name = {
        "factory_float": (lambda: osom.cases.single_cylinder(load=big), "load"),
        "factory_int": (lambda: osom.cases.crane_operation(seed=big), "seed"),
        "t_end": (lambda: case.with_params(t_end=big), "t_end"),
        "solver": (lambda: case.with_params({"solver.rtol": big}), "solver.rtol"),
        "component": (lambda: case.with_params({"cylinder.load": big}), "cylinder.load"),
        "node": (lambda: case.with_params({"cyl_a.volume": big}), "cyl_a.volume"),
        "init": (lambda: case.with_params({"cylinder.init.v": big}), "cylinder.init.v"),
        "fluid": (lambda: case.with_params({"fluid.beta": big}), "fluid.beta"),
        "sea": (lambda: osom.cases.crane_operation().with_params({"sea.hs": big}), "sea.hs"),
        "run": (lambda: osom.Simulator(case).run(big), "t_end"),
    }[where]
    with pytest.raises(ValueError, match=rf"(?<![\w.]){re.escape(name)} = "):
        call()


def test_cli_set_of_an_integer_beyond_the_floats_is_a_usage_error(capsys):
    """`osom run single_cylinder --set seed...`: an int argument of 400 digits exits with
    code 2 and the parameter's range, not a traceback."""
    from osom import cli
    rc = cli.main(["params", "crane_operation", "--set", "seed=1" + "0" * 400])
    assert rc == 2 and "seed = 1e+400 is out of range" in capsys.readouterr().err


def test_a_list_parameter_given_as_a_generator_keeps_its_values():
    """with_params({"controller.schedule_x": (x for x in ...)}): the values the generator
    gives, as a list would.  Seen failing: the type check consumed the generator and the
    case got none of them: "schedule_t has 2 entries but schedule_x has 0"."""
    case = osom.cases.single_cylinder()
    want = list(case.params()["controller.schedule_x"])
    assert len(want) > 1
    got = case.with_params({"controller.schedule_x": (x for x in want)})
    assert list(got.params()["controller.schedule_x"]) == want
    assert got.params()["controller.schedule_x"] == case.with_params({"controller.schedule_x": want}).params()[
        "controller.schedule_x"]


# -- Results.from_csv on a table edited by hand ----------------------------------------------

def _edited_csv(tmp_path, run, edit):
    run.to_csv(tmp_path / "r.csv")
    lines = (tmp_path / "r.csv").read_text().split("\n")
    k = next(i for i, s in enumerate(lines) if s.startswith("t,"))     # the row of names
    edit(lines, k)
    (tmp_path / "e.csv").write_text("\n".join(lines))
    return tmp_path / "e.csv"


def _set_wall(value):
    def edit(lines, k):
        i = next(i for i, s in enumerate(lines) if s.startswith("# wall_time: "))
        lines[i] = f"# wall_time: {value}"
    return edit


def _rename(lines, k):
    lines[k] = lines[k].replace(",cylinder.x,", ",cylinder.v,", 1)


def _swap(lines, k):
    lines[k + 2], lines[k + 3] = lines[k + 3], lines[k + 2]


def _nan_t(lines, k):
    lines[k + 3] = "nan" + lines[k + 3][lines[k + 3].index(","):]


@pytest.mark.parametrize("edit, what", [
    (_set_wall("null"), r"'# wall_time: null' is not a number of seconds"),
    (_set_wall('"1 s"'), r"'# wall_time: \"1 s\"' is not a number of seconds"),
    (_rename, r"the columns 'cylinder.v' are named twice"),
    (_swap, r"the time column t must be finite and not decrease .* row 2 after the units has t = 0.0"),
    (_nan_t, r"the time column t must be finite .* row 2 after the units has t = nan"),
], ids=["wall_null", "wall_text", "name_twice", "rows_swapped", "t_nan"])
def test_from_csv_refuses_an_edited_table_naming_the_file(tmp_path, short_run, edit, what):
    """Results.from_csv on a table edited by hand: a wall_time that is no number, a column
    named twice, rows out of time order, a NaN time: ValueError naming the file.  Seen
    failing: TypeError "float() argument must be a string or a real number, not 'NoneType'"
    and "could not convert string to float: '1 s'" naming no file; the column named twice,
    the swapped rows and the NaN time were read without a word (res['cylinder.v'] the later
    column, res.at() interpolating over times out of order)."""
    with pytest.raises(ValueError, match=r"e\.csv: " + what):
        osom.Results.from_csv(_edited_csv(tmp_path, short_run, edit))


def test_from_csv_of_a_binary_file_names_the_file(tmp_path, short_run):
    """Results.from_csv of a file that is not UTF-8 text: ValueError naming it.  Seen failing:
    a bare UnicodeDecodeError."""
    short_run.to_csv(tmp_path / "r.csv")
    (tmp_path / "b.csv").write_bytes(b"\xff\xfe" + (tmp_path / "r.csv").read_bytes())
    with pytest.raises(ValueError, match=r"b\.csv: not a CSV of text written by osom"):
        osom.Results.from_csv(tmp_path / "b.csv")
    back = osom.Results.from_csv(tmp_path / "r.csv")
    assert np.array_equal(back.data, short_run.data) and back.wall_time == short_run.wall_time


# -- a hydrodynamic database edited or assembled by hand -------------------------------------

@pytest.fixture(scope="module")
def shipped_ds():
    xr = pytest.importorskip("xarray")
    from importlib.resources import files
    with xr.open_dataset(files("osom") / "data" / "hydro" / "box_barge.nc") as f:
        return f.load()


def _index_edit(name, value):
    def edit(ds):
        a = ds[name].values.copy()
        a[0] = value
        return ds.assign({name: ds[name].copy(data=a)})
    return edit


@pytest.mark.parametrize("edit, what", [
    (_index_edit("rad_A_row", -5), r"rad_A_row and rad_A_col must be whole indices in \[0, 78\)"),
    (_index_edit("rad_A_col", 10**6), r"rad_A_row and rad_A_col must be whole indices in \[0, 78\)"),
    (lambda ds: ds.isel(rad_state=slice(0, 70)),
     r"rad_A_row and rad_A_col must be whole indices in \[0, 70\) \(rad_state has 70"),
    (lambda ds: ds.isel(complex=[0]), r"complex dimension must hold the real and imaginary parts \(2\), not 1"),
    (lambda ds: ds.assign_attrs(rho="heavy"), r"attrs\['rho'\] = 'heavy' is not a number"),
    (lambda ds: ds.assign_attrs(osom_attrs="{cut"), r"attrs\['osom_attrs'\] is not the JSON osom wrote"),
    (lambda ds: ds.isel(radiating_dof=slice(0, 5)), r"radiating_dof must be the six rigid-body dofs"),
], ids=["row_negative", "col_beyond", "fewer_states", "complex_1", "rho_text", "attrs_json", "five_dofs"])
def test_a_database_edited_out_of_shape_is_refused_naming_what(shipped_ds, edit, what):
    """VesselHydro.from_xarray on osom's database edited by hand: a radiation-fit index below
    0 or beyond the states, fewer fit states than the indices use, a complex dimension of one,
    a text rho, attrs that are not JSON, five dofs: ValueError naming it.  Seen failing: the
    negative index was taken (NumPy counts it from the end: another matrix, silently);
    IndexError "index 1000000 is out of bounds ...", "could not convert string to float",
    JSONDecodeError; the five dofs a shape error of added_mass, not naming the dofs."""
    from osom.hydro import VesselHydro
    with pytest.raises(ValueError, match=r"VesselHydro\.(from_xarray: the dataset's )?" + what):
        VesselHydro.from_xarray(edit(shipped_ds.copy(deep=True)))


def test_a_database_with_its_dofs_in_another_order_reads_by_their_names(shipped_ds):
    """A dataset whose dof coordinates come in another order (an xarray selection, a
    database assembled by hand) is read by the dofs' names: the same database.  Seen
    failing: read by position, sway's rows taken for surge's."""
    from osom.hydro import VesselHydro
    want = VesselHydro.from_xarray(shipped_ds)
    order = [1, 0, 2, 5, 4, 3]
    got = VesselHydro.from_xarray(shipped_ds.isel(radiating_dof=order, influenced_dof=order[::-1]))
    for name in ("added_mass", "radiation_damping", "excitation", "added_mass_inf", "hydrostatic_stiffness",
                 "rad_B", "rad_C"):
        assert np.array_equal(getattr(got, name), getattr(want, name)), name


# -- a case built by hand from its fields ------------------------------------------------------

@pytest.mark.parametrize("what", ["ports", "links"])
def test_a_components_ports_or_links_given_as_one_string_are_refused_naming_them(what):
    """Component(..., ports="supply") (a string where a sequence of node names belongs):
    ParamTypeError naming the component and the field, with the tuple meant.  Seen failing:
    the string was taken letter by letter: "port node 's' is not a node of the case" (links:
    "linked component 'c' is not in the case")."""
    from dataclasses import replace
    base = osom.cases.single_cylinder()
    i = next(k for k, c in enumerate(base.components) if len(getattr(c, what)) == 1)
    comps = list(base.components)
    value = getattr(comps[i], what)[0]
    comps[i] = replace(comps[i], **{what: value})
    case = osom.Case("hand", base.nodes, comps)
    with pytest.raises(osom.params.ParamTypeError,
                       match=rf"component {comps[i].name!r}: {what} = {value!r} is a string, not a sequence"):
        osom.Simulator(case)


@pytest.mark.parametrize("field, value", [("t_end", "5"), ("dt_out", True)])
def test_a_case_field_set_by_hand_to_a_non_number_is_refused_by_run_naming_it(field, value):
    """Case(..., t_end="5") (a field set directly, not through with_params) run with the
    case's own t_end/dt_out: ParamTypeError naming the field.  Seen failing: TypeError "must
    be real number, not str" naming nothing, and dt_out = True run as 1 s."""
    from dataclasses import replace
    case = replace(osom.cases.single_cylinder(), **{field: value})
    with pytest.raises(osom.params.ParamTypeError, match=rf"{field} = {value!r} \(\w+\) has the wrong type"):
        osom.Simulator(case).run(**({"t_end": 0.02} if field == "dt_out" else {"dt_out": 0.01}))


# -- Simulator.live's arguments: as strict as run's ---------------------------------------------

@pytest.mark.parametrize("kw, err, what", [
    (dict(paused="no"), osom.params.ParamTypeError, r"paused = 'no' \(str\) has the wrong type: allowed True or False"),
    (dict(t_end=True), osom.params.ParamTypeError, r"t_end = True \(bool\) has the wrong type"),
    (dict(t_end="10"), osom.params.ParamTypeError, r"t_end = '10' \(str\) has the wrong type"),
    (dict(signals="cylinder.x"), ValueError, r"signals = 'cylinder.x': allowed a list of state or signal names, "
                                             r"e\.g\. \['cylinder.x'\]"),
], ids=["paused_text", "t_end_bool", "t_end_text", "signals_one_string"])
def test_live_refuses_a_bool_text_or_one_string_where_run_would(kw, err, what):
    """Simulator.live(paused="no"), (t_end=True), (t_end="10"), (signals="cylinder.x"): an
    error naming the argument, and the Simulator not claimed.  Seen failing: paused="no"
    started the session paused (bool of a non-empty string), t_end=True ran to 1 s, "10"
    gave "could not convert string to float" naming nothing, and the one string was taken
    letter by letter ("unknown signal 'c'")."""
    sim = osom.Simulator(osom.cases.single_cylinder())
    with pytest.raises(err, match=what):
        sim.live(speed=100.0, **kw)
    assert sim.t == 0.0 and len(sim.run(0.01, 0.01)) == 2
