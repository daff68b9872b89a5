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


@pytest.mark.parametrize("block, rows, frames", [("*TRANSFORMATIONRESULT 50\n", 3, 4), ("*RESULTS 55\n", 3, 4),
                                                 ("*TRANSFORMATIONRESULT 56\n", 3, 5), ("*RESULTS 66\n", 5, 6)])
def test_a_vtf_cut_in_its_results_counts_the_whole_frames(vtf_text, tmp_path, block, rows, frames):
    """A VTF cut among its frames' result blocks (after ``rows`` lines of ``block``; the file
    holds 6 frames of 9 matrices and 2 displacement results each): VTFIndexError counting the
    frames whose every block is whole (a cut block does not count; *RESULTS 66 with its 2
    node rows after its 3 directives is whole).  Seen failing: read as 0 frames, no word."""
    at = vtf_text.index(block)
    end = at + sum(len(line) + 1 for line in vtf_text[at:].split("\n")[:rows + 1])
    cut = tmp_path / "cut.vtf"
    cut.write_text(vtf_text[:end])
    with pytest.raises(osom.vtf.VTFIndexError, match=rf"it has no index blocks .* hold {frames} complete frames"):
        osom.vtf.read(cut)


@pytest.mark.parametrize("blocks, meshes", [(1, 0), (3, 1), (5, 2), (18, 6)],
                         ids=["in_elements_1", "in_nodes_2", "in_elements_4", "before_geometry_list"])
def test_a_vtf_cut_in_its_geometry_says_so_and_keeps_the_whole_blocks(vtf_text, tmp_path, capsys, blocks, meshes):
    """A VTF cut inside its geometry (in the block after the first ``blocks`` whole ones; or
    just before *GLVIEWGEOMETRY): VTFIndexError saying it has no index and ends inside the
    geometry, the partial file's meshes those of the whole blocks before the cut (the last
    one left out: it may be cut, at a block's end too), 0 frames; osom info says CUT SHORT,
    exit 1.  Seen failing: read as a file
    of 0 frames, the cut block's rows as the mesh (59 of the hull's 749 elements), osom info
    "0 frames, t = nan .. nan s", exit 0."""
    starts = [k for k in range(len(vtf_text)) if vtf_text.startswith("\n*", k)]
    end = starts[blocks] + (200 if blocks < 18 else 1)
    cut = tmp_path / "cut.vtf"
    cut.write_text(vtf_text[:end])
    with pytest.raises(osom.vtf.VTFIndexError, match=r"it has no index blocks .*nor the \*GLVIEWGEOMETRY .* ends "
                                                      r"inside the geometry") as e:
        osom.vtf.read(cut)
    assert len(e.value.partial.meshes) == meshes and e.value.frames_found == 0
    if meshes:
        assert e.value.partial.meshes["vessel.hull"].n_elements == 749
    from osom.cli import main
    assert main(["info", str(cut)]) == 1
    out = capsys.readouterr().out
    assert "CUT SHORT" in out and "nan" not in out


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


# -- osom.hydro.bem: solve's arguments and the user's mesh, before any Capytaine solve -------

class _Solved(Exception):
    """Raised in place of the Capytaine solve: the arguments got through every check."""


@pytest.fixture
def no_solve(monkeypatch):
    from osom.hydro import bem

    def solved(*a, **k):
        raise _Solved
    monkeypatch.setattr(bem, "_run_capytaine", solved)
    monkeypatch.setattr(bem, "cache_key", lambda *a: "key")     # Capytaine's version is part of it
    return bem


def _box():
    from osom.hydro import bem
    nodes, faces = bem.box_mesh(10.0, 4.0, 2.0, nx=4, ny=2, nz=1)
    return np.asarray(nodes), [list(f) for f in faces]


@pytest.mark.parametrize("edit, kw, what", [
    (None, dict(heading=[]), r"^solve: heading = \[\]: allowed one or more finite directions \(rad\)"),
    (None, dict(heading=[0.0, math.nan]), r"^solve: heading = \[0\.0, nan\]: allowed one or more finite"),
    (None, dict(depth=1.0), r"^solve: depth = 1 m; allowed: > the mesh's draft \(2 m; inf: deep water\)"),
    (None, dict(depth="30"), r"^solve: depth = '30' \(str\) has the wrong type: allowed a number"),
    (None, dict(mass="8e4"), r"^solve: mass = '8e4' \(str\) has the wrong type: allowed a number"),
    (None, dict(n_threads=0), r"^solve: n_threads = 0; allowed: None \(Capytaine's default\) or an integer >= 1"),
    (None, dict(n_threads="4"), r"^solve: n_threads = '4'; allowed: None"),
    (None, dict(lid="no"), r"^solve: lid = 'no' \(str\) has the wrong type: allowed True or False"),
    ("empty", {}, r"^solve: the mesh has no faces"),
    ("two_columns", {}, r"^solve: nodes must be an \(n, 3\) array of coordinates \(m\), not of shape \(27, 2\)"),
    ("z_up", {}, r"^solve: the mesh spans z = -2 \.\. 0 m: allowed 0 \.\. the draft \(osom's frame, z down"),
    ("whole_hull", {}, r"^solve: the mesh spans z = -1 \.\. 2 m: allowed 0 \.\. the draft"),
    ("open", {}, r"^solve: the wetted surface is not closed below the waterline: its faces' area vectors sum to "
                 r"\(8, 0\) m\^2 across x and y"),
    ("no_bottom_panel", {}, r"^solve: the wetted surface is not closed .* encloses 80, 80, 70 m\^3 by x, y, z"),
], ids=["heading_empty", "heading_nan", "depth_below_keel", "depth_str", "mass_str", "n_threads_0", "n_threads_str",
        "lid_str", "empty", "two_columns", "z_up", "whole_hull", "open", "no_bottom_panel"])
def test_solve_refuses_what_would_mislead_the_bem_before_solving(no_solve, edit, kw, what):
    """bem.solve with no heading or a NaN one, a depth above the keel or given as text, a mass
    as text, n_threads 0 or '4', lid='no'; or with a mesh that has no faces, nodes of two
    columns, a z-up one (z from -2 to 0 in osom's frame), a whole hull (deck above the
    waterline), one with an end missing, one without a bottom panel: ValueError (or
    ParamTypeError) naming solve, the argument and what is allowed, before Capytaine solves.
    Seen failing (probed with Capytaine 3.0.0): no heading, "from_capytaine: the dataset has
    no 'excitation_force'" after the radiation solve; NaN, pandas' "non-unique MultiIndex";
    depth 1 m under a 2 m draft returned A33 = 0 as if fine; depth '30' and mass '8e4' Python's
    TypeError; n_threads 0 or '4' solved every problem to NaN, then "VesselHydro.excitation:
    non-finite values"; lid='no' solved with a lid; no faces, NumPy's "zero-size array"; two
    columns reshaped into other points (a face error on 18 nodes); z up, "not enough values to
    unpack"; the open meshes were solved as if closed (a RuntimeWarning at most)."""
    bem = no_solve
    nodes, faces = _box()
    if edit == "empty":
        nodes, faces = np.zeros((0, 3)), []
    elif edit == "two_columns":
        nodes = nodes[:, :2]
    elif edit == "z_up":
        nodes = nodes * [1.0, -1.0, -1.0]
    elif edit == "whole_hull":
        nodes = nodes.copy()
        nodes[nodes[:, 2] == 0.0, 2] = -1.0                      # the sides up to a 1 m freeboard
    elif edit == "open":
        faces = [f for f in faces if not np.all(nodes[f, 0] == 5.0)]
    elif edit == "no_bottom_panel":
        faces = [f for f in faces if not (np.all(nodes[f, 2] == 2.0) and nodes[f, 0].min() == -5.0
                                          and nodes[f, 1].min() == -2.0)]
    args = dict(omega=[0.5, 1.0], heading=[0.0], mass=8.2e4, cog=(0.0, 0.0, 0.0), cache_dir=False, fit=False)
    args.update(kw)
    with pytest.raises(ValueError, match=what):
        bem.solve(nodes, faces, **args)


def test_solve_still_takes_closed_wetted_surfaces_with_t_junctions(no_solve):
    """The box, the shipped hull (3 m and 1 m panels), a box whose sides are one panel each
    along a bottom of two (T-junctions at the bottom's middle), with NumPy number settings
    too, get through every check to the solve."""
    bem = no_solve
    nodes, faces = bem.box_mesh(10.0, 4.0, 2.0, nx=2, ny=1, nz=1)
    nodes = np.asarray(nodes)
    merged = []
    for side in (-2.0, 2.0):
        two = [f for f in faces if np.all(nodes[f, 1] == side)]
        # the first panel with its nodes at x = 0 moved to the second's far end (same y, z)
        far = {tuple(nodes[i, 1:]): i for i in two[1] if nodes[i, 0] != 0.0}
        merged.append([far[tuple(nodes[i, 1:])] if nodes[i, 0] == 0.0 else i for i in two[0]])
        faces = [f for f in faces if f not in two]
    t_junctions = (nodes, faces + merged)
    assert len(t_junctions[1]) == 6 and bem.hull_hydrostatics(*t_junctions)["volume"] == pytest.approx(80.0)
    for n, f in (_box(), bem.hull_mesh(), bem.hull_mesh(max_panel=1.0), t_junctions):
        for kw in ({}, dict(n_threads=np.int64(2), depth=np.float64(50.0))):
            with pytest.raises(_Solved):
                bem.solve(n, f, [0.5, 1.0], [0.0], mass=8.2e4, cog=(0.0, 0.0, 0.0), cache_dir=False, fit=False, **kw)


def _stl(path, nodes, faces):
    with open(path, "w") as fh:
        fh.write("solid box\n")
        for q in faces:
            for t in ([q] if len(q) == 3 else [q[:3], [q[0], q[2], q[3]]]):
                fh.write(" facet normal 0 0 0\n  outer loop\n")
                fh.writelines(f"   vertex {float(nodes[k][0])!r} {float(nodes[k][1])!r} {float(nodes[k][2])!r}\n"
                              for k in t)
                fh.write("  endloop\n endfacet\n")
        fh.write("endsolid box\n")
    return path


@pytest.mark.parametrize("content, what", [
    (b"", r"is not a mesh file Capytaine or meshio reads"),
    (b"solid x\nendsolid x\n", r"is not a mesh file Capytaine or meshio reads"),
    (bytes(range(256)) * 8, r"is not a mesh file Capytaine or meshio reads \(UnicodeDecodeError"),
    ("cut", r"is not a mesh file Capytaine or meshio reads"),
    ("nan", r"is not a mesh file .*NaN"),
    ("inside_out", r"\(frame 'z_up'\): the wetted surface encloses a volume of -80 m\^3: allowed > 0"),
    ("open", r"\(frame 'z_up'\): the wetted surface is not closed below the waterline"),
], ids=["empty", "no_facets", "binary_garbage", "cut", "nan_vertex", "inside_out", "open"])
def test_read_mesh_refuses_a_file_that_is_no_closed_hull_naming_it(tmp_path, content, what):
    """read_mesh of an empty STL, one without facets, binary garbage, an STL cut in half, one
    with a NaN vertex, an inside-out or an open box: ValueError naming read_mesh and the file.
    Seen failing (Capytaine 3.0.0): IndexError "too many indices for array" (empty, no facets),
    UnicodeDecodeError, "could not convert string to float: 'endface'" and "Mesh is invalid:
    vertices coordinates contains NaN values" naming no file; the inside-out and the open box
    were returned as if fine (the open one's hydrostatics too: its volume by z n_z is right)."""
    pytest.importorskip("capytaine")
    from osom.hydro import bem
    # a closed box 10 x 4 x 3 m from z = -2 to +1, z up
    N = np.array([[x, y, z] for x in (-5.0, 5.0) for y in (-2.0, 2.0) for z in (-2.0, 1.0)])
    i = {tuple(p): k for k, p in enumerate(N.tolist())}
    F = [[i[p] for p in q] for q in (
        ((-5, -2, -2), (-5, 2, -2), (5, 2, -2), (5, -2, -2)), ((-5, -2, 1), (5, -2, 1), (5, 2, 1), (-5, 2, 1)),
        ((-5, -2, -2), (5, -2, -2), (5, -2, 1), (-5, -2, 1)), ((-5, 2, -2), (-5, 2, 1), (5, 2, 1), (5, 2, -2)),
        ((-5, -2, -2), (-5, -2, 1), (-5, 2, 1), (-5, 2, -2)), ((5, -2, -2), (5, 2, -2), (5, 2, 1), (5, -2, 1)))]
    nodes, faces = bem.read_mesh(_stl(tmp_path / "box.stl", N, F))
    assert bem.hull_hydrostatics(nodes, faces)["volume"] == pytest.approx(80.0)
    path = tmp_path / "bad.stl"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content == "cut":
        text = (tmp_path / "box.stl").read_text()
        path.write_text(text[:len(text) // 2])
    elif content == "nan":
        N2 = N.copy()
        N2[0, 0] = np.nan
        _stl(path, N2, F)
    else:
        _stl(path, N, [q[::-1] for q in F] if content == "inside_out" else F[:-1])
    with pytest.raises(ValueError, match=rf"^read_mesh: '{path}' {what}"):
        bem.read_mesh(path)


# -- fit_radiation's settings ---------------------------------------------------------------

@pytest.mark.parametrize("kw, what", [
    (dict(tol=0.0), r"tol = 0\.0 is out of range: allowed \(0, inf\)"),
    (dict(tol=-1), r"tol = -1\.0 is out of range"),
    (dict(tol=math.nan), r"tol = nan is out of range"),
    (dict(tol="0.01"), r"tol must be a number, not str"),
    (dict(max_order=0), r"max_order = 0; allowed: an integer >= 2"),
    (dict(max_order=2.5), r"max_order = 2\.5; allowed: an integer >= 2"),
    (dict(max_order_coupling=0), r"max_order_coupling = 0; allowed: an integer >= 2 .* or None"),
    (dict(negligible=-1), r"negligible = -1\.0 is out of range: allowed \[0, 1\]"),
    (dict(negligible=math.nan), r"negligible = nan is out of range"),
    (dict(t_max=0.0), r"t_max = 0\.0 is out of range: allowed \(0, inf\) s"),
    (dict(t_max=-5), r"t_max = -5\.0 is out of range"),
    (dict(tol_time=0.0), r"tol_time = 0\.0 is out of range: allowed \(0, inf\)"),
    (dict(tol_time=math.nan), r"tol_time = nan is out of range"),
    (dict(settle=-0.5), r"settle = -0\.5 is out of range: allowed \[0, inf\)"),
    (dict(settle=math.nan), r"settle = nan is out of range"),
    (dict(tail=True, tail_weight=[]), r"tail_weight = \[\]: allowed a weight > 0 or a non-empty list"),
    (dict(tail=True, tail_weight=[1.0, -1.0]), r"tail_weight\[1\] = -1\.0 is out of range"),
    (dict(tail="no"), r"tail = 'no' \(str\) has the wrong type: allowed True or False"),
], ids=lambda v: str(v) if not isinstance(v, dict) else "-".join(f"{k}={v[k]}" for k in v))
def test_fit_radiation_refuses_a_setting_that_means_nothing_naming_it(kw, what):
    """fit_radiation (and VesselHydro.with_radiation_fit) with tol 0, negative, NaN or text,
    max_order(_coupling) 0 or 2.5, negligible -1 or NaN, t_max 0 or -5, tol_time 0 or NaN,
    settle -0.5 or NaN, no tail weights or a negative one, tail='no': ValueError naming
    fit_radiation, the setting and its range, before any fit.  Seen failing on the shipped
    hull's table: tol 0 ZeroDivisionError, tol NaN and settle -0.5 or NaN StopIteration,
    max_order 0 "min() arg is an empty sequence", 2.5 "cannot be interpreted as an integer",
    text a TypeError; tol -1, negligible -1 or NaN, t_max 0 or -5 (the time-domain check on
    no time), tol_time 0 (taken as off), [] or negative tail weights, tail='no' (on) were
    fitted and returned."""
    db = osom.hydro.shipped("supply_vessel")
    with pytest.raises(ValueError, match=r"^fit_radiation: " + what):
        db.with_radiation_fit(**kw)


# -- figures: dpi and processes -------------------------------------------------------------

@pytest.fixture(scope="module")
def cylinder_run():
    case = osom.cases.single_cylinder()
    return case, osom.Simulator(case).run(0.05, 0.01)


@pytest.mark.parametrize("kw, err, what", [
    (dict(dpi=0), ValueError, r"^dpi = 0 is out of range: allowed \[10, 1000\] dots per inch"),
    (dict(dpi=math.nan), ValueError, r"^dpi = nan is out of range"),
    (dict(dpi=10**6), ValueError, r"^dpi = 1000000 is out of range"),
    (dict(dpi="100"), ParamTypeError, r"^dpi = '100' \(str\) has the wrong type"),
    (dict(processes=0), ValueError, r"^processes = 0: allowed 1 or 2"),
    (dict(processes="2"), ValueError, r"^processes = '2': allowed 1 or 2"),
], ids=["dpi_0", "dpi_nan", "dpi_1e6", "dpi_str", "processes_0", "processes_str"])
def test_report_plots_refuses_a_dpi_or_processes_that_means_nothing(cylinder_run, tmp_path, kw, err, what):
    """report.plots(dpi=0 | nan | 10**6 | '100', processes=0 | '2'): ValueError naming the
    argument and its range, no figure written.  Seen failing: matplotlib's "dpi must be
    positive", "cannot convert float NaN to integer", a MemoryError (std::bad_alloc) at 10**6,
    "can't multiply sequence by non-int"; processes '2' a TypeError, 0 drew as 1."""
    from osom import report
    case, res = cylinder_run
    with pytest.raises(err, match=what):
        report.plots(case, res, tmp_path, **kw)
    assert list(tmp_path.iterdir()) == []


def test_viz_save_and_the_plot_worker_refuse_a_dpi_out_of_range(cylinder_run, tmp_path):
    """viz.save(fig, path, dpi=1e6) and Plotter.start(..., dpi=0): the same ValueError, at
    once (not in the worker), no file.  Seen failing: save handed 1e6 to matplotlib (where
    report.plots at 10**6 dpi ran out of memory); start took dpi=0 without a word."""
    from osom import report, viz
    case, res = cylinder_run
    with pytest.raises(ValueError, match=r"^dpi = 1000000\.0 is out of range"):
        viz.save(viz.plot_cylinder(res), tmp_path / "c.png", dpi=1e6)
    p = report.Plotter()
    try:
        with pytest.raises(ValueError, match=r"^dpi = 0 is out of range"):
            p.start(case, res, tmp_path, dpi=0)
    finally:
        p.close()
    assert list(tmp_path.iterdir()) == []
    assert viz.save(viz.plot_cylinder(res), tmp_path / "c.png", dpi=np.int64(80)).stat().st_size > 0


# -- a text where a number is wanted; a shipped database by a path --------------------------

@pytest.mark.parametrize("tz", ["5", b"5", True, ["5"]], ids=["str", "bytes", "bool", "list_of_str"])
def test_tz_to_tp_refuses_a_text_or_bool(tz):
    """weather.tz_to_tp("5") (bytes, True, ["5"]): ValueError naming tz.  Seen failing: NumPy's
    float conversion took them, "5" gave Tp = 6.43 s and True 1.29 s."""
    from osom import weather
    with pytest.raises(ValueError, match=r"^tz = .* must be a number or an array of numbers \(s\)"):
        weather.tz_to_tp(tz)
    assert weather.tz_to_tp([5.0, 6.0]) == pytest.approx(weather.tz_to_tp(np.array([5, 6])))


def test_read_wamit_names_rho_given_as_text(wamit_files):
    """read_wamit(base, rho="1025"): ParamTypeError naming read_wamit's rho.  Seen failing:
    math.isfinite's TypeError "must be real number, not str"."""
    _, base = wamit_files
    with pytest.raises(ParamTypeError, match=r"^read_wamit: rho = '1025' \(str\) has the wrong type"):
        osom.hydro.read_wamit(base, rho="1025")


@pytest.mark.parametrize("name", ["../hydro/supply_vessel", "supply_vessel.nc", "../../data/hydro/box_barge"])
def test_shipped_takes_a_database_name_not_a_path(name):
    """osom.hydro.shipped('../hydro/supply_vessel') (or '../../data/hydro/box_barge', or a file
    name): ValueError listing the shipped names.  Seen failing: the two relative paths were
    read as the files they led to (and one leading elsewhere listed "shipped: []", the folder
    it led to); 'supply_vessel.nc' was refused before as after."""
    with pytest.raises(ValueError, match=r"^osom\.hydro\.shipped: no database .*; shipped: \['box_barge', "
                                         r"'supply_vessel'\]"):
        osom.hydro.shipped(name)


def test_param_names_lists_each_name_once():
    """Case.param_names() of every case: each name once (t_end, a factory argument and a
    case setting, with its range either way).  Seen failing: 't_end' twice for
    single_cylinder (and every factory taking t_end)."""
    for name in osom.cases.CASES:
        names = osom.cases.get(name).param_names()
        assert len(names) == len(set(names)), name
    assert "t_end" in osom.cases.single_cylinder().param_names()


# -- sweep: a grid's values -------------------------------------------------------------------

@pytest.mark.parametrize("values, what", [
    ([], r"^grid\['load'\] = \[\] holds no values: allowed one or more"),
    (np.array([]), r"^grid\['load'\] = array\(\[\], dtype=float64\) holds no values"),
    (np.array(1e3), r"^grid\['load'\] = 1000\.0: allowed a sequence of values, e.g. \[1000\.0\]"),
], ids=["empty_list", "empty_array", "0d_array"])
def test_sweep_refuses_a_grid_value_list_that_is_empty_or_one_value(monkeypatch, values, what):
    """osom.sweep(case, {"load": []}) (an empty array; a 0-d array): ValueError naming the
    grid's key, before any run.  Seen failing: [] and an empty array returned an empty table
    (no row, no word), as compensation_over_tp([]) did; np.array(1e3) raised NumPy's
    TypeError "iteration over a 0-d array"."""
    import importlib
    sweep_module = importlib.import_module("osom.sweep")      # osom.sweep is the function

    def no_run(*a, **k):
        raise AssertionError("a run started")
    monkeypatch.setattr(sweep_module, "run_table", no_run)
    with pytest.raises(ValueError, match=what):
        osom.sweep(osom.cases.single_cylinder(), {"load": values}, t_end=0.02, dt_out=0.01)


# -- osom.studies' helpers --------------------------------------------------------------------

@pytest.mark.parametrize("kw, what", [
    (dict(r_disc=0.0), r"r_disc = 0\.0 is out of range: allowed \(0, inf\) m"),
    (dict(k_spring=-1.0), r"k_spring = -1\.0 is out of range: allowed \(0, inf\) N/m"),
    (dict(r_disc=math.nan), r"r_disc = nan is out of range"),
    (dict(q=0.0), r"q = 0\.0 is out of range: allowed \(0, inf\) m\^3/s"),
    (dict(rho=0.0), r"rho = 0\.0 is out of range"),
    (dict(x0=-1.0), r"x0 = -1\.0 is out of range: allowed \[0, inf\) m"),
    (dict(r_disc=0.001, k_spring=1e9, x0=1.0), r"no steady state between 1 and 10 000 bar"),
], ids=["r_disc_0", "k_negative", "r_disc_nan", "q_0", "rho_0", "x0_negative", "no_root"])
def test_relief_steady_pressure_names_the_argument_that_means_nothing(kw, what):
    """studies.relief_steady_pressure with a zero disc radius, flow or density, a negative
    spring rate or pre-compression, NaN, or no steady state in its bracket: ValueError naming
    the argument.  Seen failing: ZeroDivisionError (r_disc, q, rho 0), SciPy's "The function
    value at x=100000.0 is NaN" and "f(a) and f(b) must have different signs"; k_spring = -1
    N/m returned 228 bar as if fine."""
    pytest.importorskip("scipy")
    from osom import studies
    args = dict(r_disc=0.01, k_spring=1e5)
    args.update(kw)
    with pytest.raises(ValueError, match=r"^relief_steady_pressure: " + what):
        studies.relief_steady_pressure(**args)
    assert studies.relief_steady_pressure(0.01, 1e5) > 1e5


@pytest.mark.parametrize("call, what", [
    (lambda s: s.speed_limit_study(()), r"^speed_limit_study: v_max_values = \(\) holds no values"),
    (lambda s: s.gain_study([]), r"^gain_study: gains = \[\] holds no values"),
    (lambda s: s.gain_study(0.01), r"^gain_study: gains = 0\.01: allowed a list of values"),
], ids=["speed_limit_empty", "gain_empty", "gain_one_number"])
def test_a_study_of_no_values_is_refused(monkeypatch, call, what):
    """speed_limit_study(()) and gain_study([]): ValueError (as compensation_over_tp([]));
    gain_study(0.01) names gains.  Seen failing: an empty DataFrame without a word; 0.01
    "'float' object is not iterable"."""
    from osom import studies
    monkeypatch.setattr(studies, "Simulator", None)             # no run may start
    with pytest.raises(ValueError, match=what):
        call(studies)


@pytest.mark.parametrize("args, what", [
    ((math.nan,), r"target = nan is out of range: allowed \(0, inf\) m"),
    ((0.0,), r"target = 0\.0 is out of range"),
    ((2.0, 10.0, 5.0), r"t_lower = 5\.0 is out of range: allowed \(10, inf\) s \(after t_lift\)"),
    ((2.0, math.nan), r"t_lift = nan is out of range"),
], ids=["target_nan", "target_0", "lower_before_lift", "t_lift_nan"])
def test_tracking_metrics_refuses_a_target_or_times_that_mean_nothing(cylinder_run, args, what):
    """tracking_metrics(res, nan) (0; t_lower before t_lift; a NaN t_lift): ValueError naming
    it.  Seen failing: a dict of NaN and inf metrics returned as if fine (lag_s nan, t95_s
    inf; with t_lower < t_lift no row in the lift: every lift metric NaN or 0)."""
    from osom import studies
    with pytest.raises(ValueError, match=r"^tracking_metrics: " + what):
        studies.tracking_metrics(cylinder_run[1], *args)


@pytest.mark.parametrize("call, err, what", [
    (lambda sp: sp.regular_wave_hold(ahc="yes"), ParamTypeError, r"^ahc = 'yes' \(str\) has the wrong type"),
    (lambda sp: sp.regular_wave_hold(phc="no"), ParamTypeError, r"^phc = 'no' \(str\) has the wrong type"),
    (lambda sp: sp.compensation_over_tp([8.0], modes="off"), ValueError, r"^modes = 'off': allowed a list of off, "
                                                                         r"passive, active, combined, e\.g\. \('off',\)"),
    (lambda sp: sp.compensation_over_tp([8.0], criteria=[3]), ValueError, r"^criteria\[0\] = 3: allowed "
                                                                          r"osom\.operability criteria"),
    (lambda sp: sp.compensation_over_tp([8.0], criteria=[osom.operability.WireSlack]), ValueError,
     r"^criteria\[0\] = <class .*WireSlack'>: allowed osom\.operability criteria"),
], ids=["ahc_text", "phc_text", "modes_text", "criteria_number", "criteria_class"])
def test_splash_studies_refuse_a_switch_mode_or_criterion_that_is_none(monkeypatch, call, err, what):
    """regular_wave_hold(ahc="yes" | phc="no"), compensation_over_tp(modes="off",
    criteria=[3] | [WireSlack]): refused naming the argument, before any run.  Seen failing:
    "no" switched the passive compensator on (a text is true), "off" was refused as the
    modes ('o', 'f', 'f'); a criterion that is none (a number, the class not an instance)
    got through to c.bind, after the first run (the class: TypeError "bind() missing 1
    required positional argument")."""
    import osom.operability  # noqa: F401  (criteria_class)
    from osom import splash
    monkeypatch.setattr(splash, "harmonic_amplitude", None)         # no run may get this far
    import osom.simulator
    monkeypatch.setattr(osom.simulator, "Simulator", None)
    with pytest.raises(err, match=what):
        call(splash)


# -- the lead, from this round's "left" list ----------------------------------------------------

def test_a_sea_of_components_refuses_a_zero_frequency_and_a_table():
    """Sea.from_components with omega 0 (a constant level, no wave), negative or NaN, or with
    2-D arrays (a table flattened into components) is refused naming the argument and (0,
    inf) rad/s.  Seen failing: omega 0 and a (2, 2) table were taken (as a component, as
    four), NaN named [0, inf)."""
    from osom.waves import Sea
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match=r"omega\[0\] = (0|-1|nan) is out of range: allowed \(0, inf\) rad/s"):
            Sea.from_components([bad, 1.0], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(ValueError, match=r"amplitude must be a 1-d sequence .* shape \(2, 2\)"):
        Sea.from_components([0.5, 0.6, 0.7, 0.8], np.ones((2, 2)), np.zeros(4))
    assert Sea.from_components([0.5], [1.0], [0.0]).components["omega"].tolist() == [0.5]


def test_results_units_of_an_unknown_column_names_it_and_the_closest():
    """res.units["cylinder.pa"]: a KeyError naming the column and the closest ones, as
    res["cylinder.pa"] gives.  Seen failing: a bare KeyError('cylinder.pa')."""
    res = osom.Simulator(osom.cases.single_cylinder(t_end=0.1)).run()
    with pytest.raises(KeyError, match=r"no signal 'cylinder.pa' in the results; did you mean 'cylinder.p_a'"):
        res.units["cylinder.pa"]
    assert res.units["cylinder.p_a"] == "Pa" and res.units["t"] == "s"


def test_the_dp_heading_setpoint_is_held_to_one_turn_either_way():
    """dp.psi_set (rad) within [-2 pi, 2 pi], as a sea's heading and the factories' angles:
    90 (meant as degrees) is refused naming the range.  Seen failing: its range was
    [-1000, 1000] rad, so 90 ran as a setpoint 14.3 turns round."""
    case = osom.cases.crane_operation(hs=0.0, t_end=1.0)
    with pytest.raises(ValueError, match=r"dp.psi_set = 90 is out of range: allowed \[-6.28319, 6.28319\] rad"):
        case.with_params({"dp.psi_set": 90.0})
    assert case.with_params({"dp.psi_set": -np.pi}) is not None


def test_regular_wave_hold_holds_the_payload_below_the_surface():
    """splash.regular_wave_hold(depth=-5) (a payload 'held at -5 m' with an 8 m wire: in the
    air) and depth NaN are refused naming depth and [0, 2987] m (below the surface, the wire
    13 m longer within 3000 m); payload_mass as text names itself.  Seen failing: depth -5 and
    NaN built cases, payload_mass '2e4' a TypeError deep inside."""
    from osom import splash
    for bad in (-5.0, float("nan"), 3000.0):
        with pytest.raises(ValueError, match=r"^depth = .* allowed \[0, 2987\] m below the surface"):
            splash.regular_wave_hold(depth=bad)
    with pytest.raises(ValueError, match=r"^payload_mass must be a number"):
        splash.regular_wave_hold(payload_mass="2e4")
    assert splash.regular_wave_hold(depth=0.0).components[0].params["wire_length"] == 13.0
