"""Reliability of the public surface against bad input (task fix12): each test says what it
checks and, where it was seen failing before its fix, what it raised or did then; a test
without that note guards what a fix must keep (it passed before as after)."""
import math

import numpy as np
import pytest

import osom
import osom.hydro
from osom.params import ParamTypeError


# -- WAMIT files cut inside a period's block ------------------------------------------------

def _wamit_db():
    rng = np.random.default_rng(1)
    nw = 3
    S = rng.normal(size=(nw, 6, 6))
    return osom.hydro.VesselHydro(
        omega=np.array([0.4, 0.8, 1.2]), heading=np.radians([0.0, 90.0]),
        excitation=rng.normal(size=(2, nw, 6)) * 1e5 + 1j * rng.normal(size=(2, nw, 6)) * 1e5,
        added_mass=(S + S.transpose(0, 2, 1)) * 1e6, radiation_damping=np.abs(S) * 1e5,
        added_mass_inf=np.eye(6) * 1e6, hydrostatic_stiffness=np.diag([0, 0, 1e7, 1e9, 1e10, 0.0]))


@pytest.fixture
def wamit_files(tmp_path):
    db = _wamit_db()
    osom.hydro.write_wamit(db, tmp_path / "w")
    return db, tmp_path / "w"


def _cut(path, n_lines):
    lines = path.read_text().splitlines(True)
    path.write_text("".join(lines[:len(lines) - n_lines]))


@pytest.mark.parametrize("ext, drop, what", [
    (".1", 10, r"w\.1: period 5\.23599 s has no lines for \(I, J\) = \(5, 3\), .*\(6, 6\), which 3 other blocks "
               r"of the file hold .*cut short"),
    (".1", 36 * 3 - 1, r"w\.1: period 15\.708 s has no lines for \(I, J\) = \(1, 2\), .*\(6, 6\), which the "
                       r"PER = 0 lines hold"),
    (".3", 2, r"w\.3: period 5\.23599 s, heading 0 deg has no lines for I = 5, 6, which the heading's other "
              r"periods hold .*cut short"),
], ids=["1_last_period", "1_only_one_line_of_a_period", "3_last_heading"])
def test_a_wamit_file_cut_inside_a_period_is_refused_naming_what_is_missing(wamit_files, ext, drop, what):
    """read_wamit of a .1 file whose last period lacks its last 10 (i, j) lines (or holds only
    the first line of its first period), or of a .3 file whose last period and heading lacks
    modes 5 and 6: ValueError naming the file, the period (and heading) and the missing
    entries.  WAMIT omits a coupling that the body's symmetry makes zero, so the same one at
    every period (the module docstring): a period without lines the others hold is a cut.
    Seen failing: the file was read, the missing entries zeros (A, B, X silently wrong)."""
    db, base = wamit_files
    back = osom.hydro.read_wamit(base, rho=db.rho, g=db.g)          # whole: read back
    np.testing.assert_allclose(back.added_mass, db.added_mass, rtol=1e-12)
    _cut(base.with_suffix(ext), drop)
    with pytest.raises(ValueError, match=what):
        osom.hydro.read_wamit(base, rho=db.rho, g=db.g)


def test_a_wamit_file_omitting_the_same_couplings_at_every_period_still_reads(wamit_files):
    """A .1 and a .3 file without the lines of couplings and modes that are zero at every
    period (as WAMIT writes a symmetric body) read, those entries zero."""
    db, base = wamit_files
    for ext, keep in ((".1", lambda s: (s[1], s[2]) not in (("1", "2"), ("2", "1"))),
                      (".3", lambda s: s[2] != "6")):
        p = base.with_suffix(ext)
        p.write_text("".join(line for line in p.read_text().splitlines(True) if keep(line.split())))
    back = osom.hydro.read_wamit(base, rho=db.rho, g=db.g)
    assert back.added_mass[:, 0, 1].tolist() == [0.0] * 3 and back.added_mass_inf[0, 1] == 0.0
    assert back.added_mass[:, 2, 2] == pytest.approx(db.added_mass[:, 2, 2], rel=1e-12)
    assert not back.excitation[..., 5].any() and back.excitation[..., 4].all()


# -- osom info / osom.vtf.read of a VTF cut inside its closing index ----------------------

@pytest.fixture(scope="module")
def vtf_text(tmp_path_factory):
    path = tmp_path_factory.mktemp("vtf12") / "a.vtf"
    osom.Simulator(osom.cases.crane_operation()).run(0.1, 0.01, vtf=path, fps=50)
    return path.read_text()


def _index_start(text):
    return text.index("\n*GLVIEWTRANSFORMATION") + 1


@pytest.mark.parametrize("where, why", [
    (lambda t: _index_start(t), "it has no index blocks"),
    (lambda t: _index_start(t) + 40, r"in no frame of its index \(the first: \*TRANSFORMATIONRESULT 1\)"),
    (lambda t: t.index("%STEP 4", _index_start(t)) + 8, r"it ends inside \*GLVIEWTRANSFORMATION 1 .*step 4 lists"),
    (lambda t: t.index("*GLVIEWVECTOR 2"), r"6 of its result blocks are in no frame of its index"),
    (lambda t: t.rindex("%STEP 6") + 8, r"it ends inside \*GLVIEWVECTOR 2 .*step 6 lists no results"),
], ids=["before_the_index", "in_its_first_block", "inside_a_step", "before_the_last_block", "in_the_last_step"])
def test_a_vtf_cut_in_its_index_says_so_and_osom_info_reports_what_it_holds(vtf_text, tmp_path, capsys, where, why):
    """osom.vtf.read of a VTF cut before or inside its closing index (the *GLVIEW... blocks
    listing each frame's results and times, written last): VTFIndexError (a VTFError) saying
    the index is missing or cut, its ``partial`` the meshes, its ``frames_found`` the 6
    frames a scan of the result blocks finds; ``osom info`` prints that (exit 1), then the
    meshes.  Seen failing: cut before the index or between two of its blocks it read as a
    file of 0 frames (osom info: "0 frames, t = nan .. nan s", exit 0) or as one without
    the last result (the wire's displacement gone, not a word); cut inside a block, a bare
    error naming a line ("step 4 lists no results") and no report."""
    cut = tmp_path / "cut.vtf"
    cut.write_text(vtf_text[:where(vtf_text)])
    with pytest.raises(osom.vtf.VTFIndexError, match=rf"the closing index, .* is missing or cut: .*{why}.* 6 complete frames") as e:
        osom.vtf.read(cut)
    assert e.value.frames_found == 6 and "vessel.hull" in e.value.partial.meshes
    from osom.cli import main
    assert main(["info", str(cut)]) == 1
    out = capsys.readouterr().out
    assert "CUT SHORT: the closing index" in out and "nan" not in out and "vessel.hull" in out


def test_a_whole_vtf_still_reads_with_its_frames(vtf_text, tmp_path, capsys):
    """The whole file: 6 frames, t = 0 .. 0.1 s, osom info exit 0."""
    whole = tmp_path / "whole.vtf"
    whole.write_text(vtf_text)
    f = osom.vtf.read(whole)
    assert f.frames == 6 and f.time_span == (0.0, 0.1) and len(f.results) == 2
    from osom.cli import main
    assert main(["info", str(whole)]) == 0
    assert "6 frames, t = 0 .. 0.1 s" in capsys.readouterr().out


# -- a NumPy 0-d array is the scalar it holds ----------------------------------------------

@pytest.mark.parametrize("key", ["accumulator.volume", "load", "t_end", "solver.rtol", "cylinder.init.x"])
def test_with_params_takes_a_numpy_0d_array_as_its_number(key):
    """with_params({key: np.array(0.2)}) for a component parameter, a factory argument, a
    case setting, a solver setting and an initial state: the case takes 0.2 (a float), as
    for 0.2.  Seen failing: ParamTypeError "... = array(0.2) (ndarray) has the wrong type"."""
    case = osom.cases.single_cylinder()
    want = case.with_params({key: 0.2})
    got = case.with_params({key: np.array(0.2)})
    assert got.overrides == want.overrides and got.args == want.args
    assert [type(v) for v in (*got.overrides.values(), *got.args.values())] == \
        [type(v) for v in (*want.overrides.values(), *want.args.values())]
    assert got.t_end == want.t_end and got.solver == want.solver and got.components == want.components


@pytest.mark.parametrize("value, what", [
    (np.array([0.2]), r"= array\(\[0\.2\]\) \(ndarray of shape \(1,\)\) has the wrong type: allowed a number"),
    (np.ones((2, 2)), r"= array\(\[\[1\., 1\.\], \[1\., 1\.\]\]\) \(ndarray of shape \(2, 2\)\) has the wrong type"),
    (np.array(True), r"= True \(bool\) has the wrong type"),
    (np.array(0.2 + 0j), r"= \(0\.2\+0j\) \(complex\) has the wrong type"),
], ids=["1d", "2d", "0d_bool", "0d_complex"])
def test_with_params_still_refuses_an_array_naming_its_shape(value, what):
    """An array of ndim >= 1, and a 0-d array of a bool or a complex: ParamTypeError naming
    the parameter (and the array's shape, on one line).  Seen failing in its message only:
    it named no shape, a 2-D array's repr spread over two lines, and the 0-d arrays were
    shown as array(True) (ndarray), array(0.2+0.j) (ndarray), not as what they hold."""
    with pytest.raises(ParamTypeError, match=r"^accumulator\.volume " + what):
        osom.cases.single_cylinder().with_params({"accumulator.volume": value})


def test_run_takes_0d_arrays_as_its_times():
    """Simulator.run(np.array(0.05), np.array(0.01)) runs to 0.05 s, as with floats.
    Seen failing: ParamTypeError "t_end = array(0.05) (ndarray) has the wrong type"."""
    res = osom.Simulator(osom.cases.single_cylinder()).run(np.array(0.05), np.array(0.01))
    assert res.t[-1] == pytest.approx(0.05) and len(res.t) == 6


# -- splash.compensation_over_tp's periods --------------------------------------------------

@pytest.mark.parametrize("periods, what", [
    ([], r"^periods = \[\]: allowed a non-empty list of wave periods in \(0, inf\) s"),
    (np.array([]), r"^periods = \[\]: allowed a non-empty list"),
    ("8", r"^periods = '8': allowed a list of wave periods in \(0, inf\) s"),
    (8.0, r"^periods = 8\.0: allowed a list of wave periods"),
    ([8.0, math.nan], r"^periods\[1\] = nan is out of range: allowed \(0, inf\) s"),
    ([8.0, -3.0], r"^periods\[1\] = -3\.0 is out of range: allowed \(0, inf\) s"),
    ([math.inf], r"^periods\[0\] = inf is out of range"),
], ids=["empty", "empty_array", "str", "float", "nan", "negative", "inf"])
def test_compensation_over_tp_refuses_periods_that_are_none_before_any_run(monkeypatch, periods, what):
    """compensation_over_tp([]) (an empty array, the text "8", one float, a list with nan,
    a negative or inf period): ValueError naming periods (the item) and the allowed range,
    before any run.  Seen failing: [] returned empty arrays; "8" ran the period 8 s; 8.0
    raised float's TypeError "'float' object is not iterable"; [8, nan] and [8, -3] ran the
    8 s periods (two 80 s runs) before the error; [inf] was refused naming period, not
    periods[0], from within the first run's case."""
    from osom import splash

    def no_run(*a, **k):
        raise AssertionError("a run started")
    monkeypatch.setattr(splash, "regular_wave_hold", no_run)
    with pytest.raises(ValueError, match=what):
        splash.compensation_over_tp(periods)
