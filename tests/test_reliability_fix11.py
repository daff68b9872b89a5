"""Reliability of the public surface against bad input (task fix11): each test says what it
checks and, where it was seen failing before its fix, what it raised or did then; a test
without that note guards what a fix must keep (it passed before as after)."""
import math
import os

import numpy as np
import pytest

import osom
from osom.params import ParamTypeError


# -- Simulator.set_input and the live session's inputs: numbers, not texts or bools ----------

@pytest.mark.parametrize("value", ["1.5", True, None, [1.0]], ids=["str", "bool", "none", "list"])
def test_set_input_refuses_a_text_or_bool_naming_the_input(value):
    """Simulator.set_input("cylinder.f_ext", "1.5") (and True, None, [1.0]): ParamTypeError
    naming the input, the input unchanged.  Seen failing: "1.5" and True went through
    float() and were set (1.5 N, 1 N); None and [1.0] raised float()'s TypeError naming no
    input."""
    sim = osom.Simulator(osom.cases.single_cylinder())
    with pytest.raises(ParamTypeError, match=r"^input cylinder\.f_ext = .* has the wrong type: allowed a number"):
        sim.set_input("cylinder.f_ext", value)
    assert sim.get_input("cylinder.f_ext") == 0.0


def test_set_input_still_takes_numbers_and_a_bool_for_a_hold():
    """A NumPy float for a force, and a bool for valve.hold (an input of range [0, 1], as a
    0/1 switch parameter takes one) are taken."""
    sim = osom.Simulator(osom.cases.single_cylinder())
    sim.set_input("cylinder.f_ext", np.float64(2.5))
    sim.set_input("valve.hold", True)
    assert sim.get_input("cylinder.f_ext") == 2.5 and sim.get_input("valve.hold") == 1.0
    with pytest.raises(ValueError, match=r"valve\.hold = 5 is out of range"):
        sim.set_input("valve.hold", 5)


@pytest.mark.parametrize("how", ["set_input", "set_rate", "set_lever"])
def test_live_inputs_refuse_a_text_or_bool_naming_the_input(how):
    """Live.set_input(name, "1.5"), set_rate(name, True), set_lever("slew", "1.5"): a
    ParamTypeError naming the input.  Seen failing: all three accepted (float("1.5"),
    float(True)) and returned True, the lever moving at 1.5 rad/s."""
    session = osom.Simulator(osom.cases.crane_operation()).live(speed=1.0, paused=True)
    try:
        call = {"set_input": lambda: session.set_input("slew_valve.u", "1.5"),
                "set_rate": lambda: session.set_rate("slew_ctrl.ref_offset", True),
                "set_lever": lambda: session.set_lever("slew", "1.5")}[how]
        with pytest.raises(ParamTypeError, match=r"^input slew_\w+\.\w+ (rate )?= .* has the wrong type"):
            call()
        assert session.set_input("slew_valve.hold", False) and session.set_lever("slew", np.float64(0.01))
    finally:
        session.stop()


# -- Simulator.run's export options without an export ------------------------------------------

@pytest.mark.parametrize("kw", [dict(fps=10.0), dict(stl={"vessel.hull": "hull.stl"}), dict(carpet=(10, 10, 2, 2)),
                                dict(vtf_method="displacement"), dict(vtf_detached=False)],
                         ids=["fps", "stl", "carpet", "vtf_method", "vtf_detached"])
def test_export_options_without_vtf_or_vtk_are_refused_naming_them(kw):
    """Simulator.run(fps=10) (or stl=, carpet=, vtf_method=, vtf_detached=) without vtf or
    vtk: ValueError naming the option and saying vtf or vtk is needed, before the run.
    Seen failing: the run went on and the option was ignored without a word (no animation,
    the missing STL file never looked at)."""
    sim = osom.Simulator(osom.cases.single_cylinder())
    name = next(iter(kw))
    with pytest.raises(ValueError, match=rf"^{name}: export options, which apply to a 3D export only: give vtf=PATH"):
        sim.run(0.02, 0.01, **kw)
    assert sim.t == 0.0


@pytest.mark.parametrize("kw, what", [
    (dict(fps="20"), r"^fps = '20' \(str\) has the wrong type"),
    (dict(fps=True), r"^fps = True \(bool\) has the wrong type"),
    (dict(vtf_detached="no"), r"^vtf_detached = 'no' \(str\) has the wrong type: allowed True or False"),
    (dict(carpet="abcd"), r"^carpet = 'abcd': allowed \(length, width, nx, ny\)"),
    (dict(carpet=5), r"^carpet = 5: allowed \(length, width, nx, ny\)"),
    (dict(carpet=(10, "a", 2, 2)), r"^carpet\[1\] = 'a' \(str\) has the wrong type"),
    (dict(stl=["hull.stl"]), r"^stl = \['hull.stl'\]: allowed a dict of body name"),
    (dict(stl={"vessel.hull": ("hull.stl",)}), r"^stl\['vessel.hull'\] = \('hull.stl',\): allowed a path or"),
    (dict(stl={"vessel.hull": ("hull.stl", "x", (0, 0, 0))}), r"^stl\['vessel.hull'\] scale = 'x' \(str\)"),
], ids=["fps_text", "fps_bool", "detached_text", "carpet_text", "carpet_number", "carpet_item_text", "stl_list",
        "stl_tuple_short", "stl_scale_text"])
def test_export_options_of_the_wrong_shape_name_the_option(tmp_path, kw, what):
    """run(vtf=..., fps="20" / True), vtf_detached="no", a carpet or stl of the wrong shape:
    an error naming the option, and no VTF file.  Seen failing: fps "20" and True ran (at 20
    and 1 frames a second), "no" ran detached (bool of a non-empty text); carpet "abcd"
    raised "could not convert string to float: 'a'", carpet 5 TypeError "'int' object is
    not iterable", the stl list "dictionary update sequence element #0 has length 8; 2 is
    required", the short tuple IndexError "tuple index out of range", the text scale
    "could not convert string to float: 'x'", none naming the option."""
    sim = osom.Simulator(osom.cases.crane_operation(t_end=0.1))
    with pytest.raises(ValueError, match=what):
        sim.run(0.1, 0.05, vtf=tmp_path / "a.vtf", **kw)
    assert list(tmp_path.iterdir()) == []


def test_export_options_with_a_vtf_still_shape_it(tmp_path):
    """fps, carpet and a path-alone stl still reach the export: 0.5 s at 10 fps is 6 frames."""
    import struct
    stl = tmp_path / "box.stl"
    tri = [0.0, 0.0, -1.0, 0, 0, 0, 10, 0, 0, 0, 10, 0]
    stl.write_bytes(b"\0" * 80 + struct.pack("<I", 1) + struct.pack("<12fH", *tri, 0))
    res = osom.Simulator(osom.cases.crane_operation(t_end=0.5)).run(
        0.5, 0.1, vtf=tmp_path / "a.vtf", fps=10, carpet=(20, 10, 2, 2), stl={"vessel.hull": stl})
    assert res.stats["export"]["frames"] == 6
    assert osom.vtf.read(tmp_path / "a.vtf").frames == 6


# -- osom run: export options without an export, --out a file ---------------------------------

@pytest.mark.parametrize("opts, what", [(["--fps", "10"], "--fps applies"),
                                        (["--vtf-method", "displacement"], "--vtf-method applies"),
                                        (["--fps", "10", "--vtf-method", "displacement"], "--fps and --vtf-method apply")],
                         ids=["fps", "vtf_method", "both"])
def test_osom_run_export_options_without_vtf_or_vtk_are_a_usage_error(tmp_path, capsys, opts, what):
    """`osom run CASE --fps 10` (or --vtf-method) without --vtf or --vtk: exit 2 saying the
    option needs one, before the run, nothing written.  Seen failing: the run went on (exit
    0), the option ignored without a word."""
    from osom.cli import main
    assert main(["run", "single_cylinder", "--t-end", "0.02", "--out", str(tmp_path / "out"), *opts]) == 2
    assert f"{what} to the 3D export only: give --vtf PATH or --vtk DIR" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_osom_run_out_naming_a_file_says_it_must_be_a_folder(tmp_path, capsys):
    """`osom run CASE --out FILE` (an existing regular file), and --out under a file: exit 2
    naming --out and saying it names a folder.  Seen failing: "osom: error: [Errno 17] File
    exists: 'afile'" and "[Errno 20] Not a directory: 'afile/sub'", naming no option."""
    from osom.cli import main
    (tmp_path / "afile").write_text("keep")
    assert main(["run", "single_cylinder", "--t-end", "0.02", "--out", str(tmp_path / "afile")]) == 2
    err = capsys.readouterr().err
    assert "--out " in err and "afile': File exists and is not a folder: --out names the folder" in err
    assert main(["run", "single_cylinder", "--t-end", "0.02", "--no-plots", "--out", str(tmp_path / "afile" / "s")]) == 2
    assert "--out " in (err := capsys.readouterr().err) and "cannot be made: Not a directory" in err
    assert (tmp_path / "afile").read_text() == "keep"


# -- osom.fmu.export: outputs and fmi_version of the wrong type --------------------------------

@pytest.mark.parametrize("outputs, what", [(3, r"^outputs = 3: allowed a list of state or signal names, e\.g\. \['"),
                                           (b"cylinder.x", r"^outputs = b'cylinder.x': allowed a list .* \['cylinder.x'\]"),
                                           (["cylinder.x", 3, "nosuch"], r"^outputs: 3, 'nosuch' are no state or signal")],
                         ids=["int", "bytes", "mixed"])
def test_fmu_outputs_not_a_list_of_names_is_refused_naming_outputs(tmp_path, outputs, what):
    """fmu.export(outputs=3), outputs=b"cylinder.x", outputs=["cylinder.x", 3, "nosuch"]:
    ValueError naming outputs, no file.  Seen failing: TypeError "'int' object is not
    iterable" from deep inside, the bytes taken byte by byte ("outputs: 46, 99, 100, ... are
    no state or signal") and the mixed list TypeError "'<' not supported between instances
    of 'str' and 'int'" (sorting the unknown names)."""
    from osom import fmu
    with pytest.raises(ValueError, match=what):
        fmu.export(osom.cases.single_cylinder(), tmp_path / "a.fmu", outputs=outputs)
    assert not (tmp_path / "a.fmu").exists()


def test_fmu_version_of_the_wrong_type_names_fmi_version(tmp_path):
    """fmu.export(fmi_version=["2.0"]): ValueError naming fmi_version.  Seen failing:
    TypeError "unhashable type: 'list'"."""
    from osom import fmu
    with pytest.raises(ValueError, match=r"^fmi_version = \['2.0'\]: allowed '2.0' or '3.0'"):
        fmu.export(osom.cases.single_cylinder(), tmp_path / "a.fmu", fmi_version=["2.0"])


# -- a live recording's header edited out of shape, a replay's queue, the sea's grid ------------

@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A live session of the crane operation in waves (0.3 s at 100x) recorded to PREFIX."""
    import time
    prefix = tmp_path_factory.mktemp("rec") / "rec"
    session = osom.Simulator(osom.cases.crane_operation(hs=1.0)).live(speed=100.0, t_end=0.3, record=str(prefix))
    time.sleep(0.3)
    session.stop()
    return prefix


def _edited_recording(src, dst, frames=None, sea=None):
    """A copy of recording ``src`` at prefix ``dst`` with its frames' (and sea's) header
    items changed (None: removed)."""
    import json
    import shutil
    out = {}
    for ext, edit in ((".frames", frames), (".sea", sea)):
        with open(f"{src}{ext}", "rb") as f:
            head, raw = json.loads(f.readline()), f.read()
        for k, v in (edit or {}).items():
            head.pop(k) if v is None else head.__setitem__(k, v)
        if ext == ".frames":
            head["sea"] = f"{dst.name}.sea"
        out[ext] = (json.dumps(head) + "\n").encode() + raw
    for ext, data in out.items():
        dst.with_name(dst.name + ext).write_bytes(data)
    shutil.copy(f"{src}.csv", f"{dst}.csv")
    return dst


_F = r"e\.frames is not a live recording osom wrote: its header's"
_S = r"e\.sea is not a live recording osom wrote: its header's"


@pytest.mark.parametrize("frames, sea, what", [
    (dict(frame_size=0), None, _F + r" 'frame_size' is 0: allowed 2 \+ 12 x 5 bodies \+ 0 signals = 62"),
    (dict(frame_size=5), None, _F + r" 'frame_size' is 5: allowed"),
    (dict(frame_size=None), None, _F + r" 'frame_size' is missing"),
    (dict(bodies=3), None, _F + r" 'bodies' is 3: allowed a list of body names"),
    (None, dict(record_size=0), _S + r" 'record_size' is 0: allowed 2 \+ 4 x n = "),
    (None, dict(n=0), _S + r" 'n' is 0: allowed a whole number >= 1"),
    (None, dict(omega=None), _S + r" 'omega' is missing"),
    (None, dict(depth="deep"), _S + r" 'depth' is 'deep': allowed None \(deep water\)"),
], ids=["frame_size_0", "frame_size_5", "frame_size_missing", "bodies_number", "sea_record_size_0", "sea_n_0",
        "sea_omega_missing", "sea_depth_text"])
def test_a_recording_whose_header_was_edited_is_refused_naming_the_file_and_the_item(recording, tmp_path, frames,
                                                                                       sea, what):
    """live.replay of a recording whose PREFIX.frames or PREFIX.sea header was edited (or
    written by another program): ValueError naming the file and the header's item.  Seen
    failing: ZeroDivisionError "integer division or modulo by zero" (frame_size 0, sea
    record_size 0), KeyError 'frame_size' and 'omega', TypeError "'int' object is not
    iterable", "could not convert string to float: 'deep'", NumPy's shape errors, and
    frame_size 5 replayed as a recording of no frames, without a word."""
    from osom import live
    assert len(list(live.replay(_edited_recording(recording, tmp_path / "ok"), speed=100.0).frames(0.5))) > 0
    with pytest.raises(ValueError, match=what):
        live.replay(_edited_recording(recording, tmp_path / "e", frames, sea), speed=100.0)


@pytest.mark.parametrize("queue", [0, -1, 1.5, "a"])
def test_a_replays_queue_out_of_range_is_refused_as_lives_is(recording, queue):
    """live.replay(PREFIX, queue=0) (and -1, 1.5, "a"): ValueError naming queue and its
    range, as Simulator.live's.  Seen failing: queue 0 replayed into a queue that holds
    nothing (frames() yielded no frame, every one counted dropped), -1 raised deque's
    "maxlen must be non-negative", 1.5 and "a" "an integer is required"."""
    from osom import live
    with pytest.raises(ValueError, match=r"^queue = .* is out of range: allowed whole numbers in \[1, 100000\] frames"):
        live.replay(recording, speed=100.0, queue=queue)


@pytest.mark.parametrize("bad, what", [(dict(t=math.nan), r"^t = nan is not a finite number"),
                                       (dict(dx=math.inf), r"^dx = inf is not a finite number"),
                                       (dict(nx=2.5), r"^nx = 2.5 is out of range: allowed a whole number >= 1")],
                         ids=["t_nan", "dx_inf", "nx_fraction"])
def test_sea_elevation_refuses_a_grid_that_is_no_grid(recording, bad, what):
    """Replay.sea_elevation (and Live's) at t = NaN, with dx = inf, nx = 2.5: ValueError
    naming the argument.  Seen failing: a grid of NaN returned as if fine (t NaN, dx inf)
    and nx 2.5 taken as 2 (a (3, 2) grid)."""
    from osom import live
    grid = dict(t=0.1, x0=0.0, dx=1.0, nx=3, y0=0.0, dy=1.0, ny=3)
    with live.replay(recording, speed=100.0) as rep:
        assert np.isfinite(rep.sea_elevation(**grid)).all()
        with pytest.raises(ValueError, match=what):
            rep.sea_elevation(**{**grid, **bad})
    session = osom.Simulator(osom.cases.crane_operation(hs=1.0)).live(speed=1.0, paused=True)
    try:
        assert session.sea_elevation(**grid).shape == (3, 3)
        with pytest.raises(ValueError, match=what):
            session.sea_elevation(**{**grid, **bad})
    finally:
        session.stop()


# -- Results.at outside the run, a list of names ------------------------------------------------

@pytest.fixture(scope="module")
def short_run():
    return osom.Simulator(osom.cases.single_cylinder()).run(0.05, 0.01)


@pytest.mark.parametrize("t", [1e9, 0.06, -1.0, math.nan])
def test_results_at_a_time_outside_the_run_is_refused_naming_t_and_the_span(short_run, t):
    """res.at("cylinder.x", t) for a t the run did not reach (or NaN): ValueError naming t
    and the recorded span.  Seen failing: np.interp held the last (or first) row's value, so
    a run a SolverError cut at 5 s gave its 5 s value as the one "at 14.2 s" (the payload
    notebook's metric), as if fine; NaN returned NaN."""
    with pytest.raises(ValueError, match=r"^t = .* s is out of range: allowed the recorded times \[0, 0.05\] s"):
        short_run.at("cylinder.x", t)


def test_results_at_still_interpolates_within_the_run(short_run):
    """Inside the run (its ends too) at() interpolates between the rows; a text time is a
    ParamTypeError naming t (was np.interp's own error)."""
    x, t = short_run["cylinder.x"], short_run.t
    assert short_run.at("cylinder.x", t[0]) == x[0] and short_run.at("cylinder.x", t[-1]) == x[-1]
    assert short_run.at("cylinder.x", 0.5 * (t[1] + t[2])) == pytest.approx(0.5 * (x[1] + x[2]), rel=1e-12)
    with pytest.raises(ParamTypeError, match=r"^t = '0.01' \(str\) has the wrong type"):
        short_run.at("cylinder.x", "0.01")


def test_results_indexed_by_a_list_of_names_says_no_such_signal(short_run):
    """res[["cylinder.x"]] (pandas' way to take columns): a KeyError naming it.  Seen
    failing: TypeError "unhashable type: 'list'"."""
    with pytest.raises(KeyError, match=r"no signal \['cylinder.x'\] in the results"):
        short_run[["cylinder.x"]]


# -- with_params given something other than a mapping ---------------------------------------------

@pytest.mark.parametrize("params", ["load=3", "", 0, 3, [1, 2]], ids=["text", "empty_text", "zero", "number", "list"])
def test_with_params_of_a_non_mapping_is_refused(params):
    """case.with_params("load=3") (and "", 0, 3, [1, 2]): ParamTypeError saying a dict is
    wanted.  Seen failing: "" and 0 were taken as no change (dict(params or {})), the case
    returned unchanged as if the setting had been made; "load=3" raised "dictionary update
    sequence element #0 has length 1; 2 is required", 3 "'int' object is not iterable"."""
    with pytest.raises(ParamTypeError, match=r"^params = .* has the wrong type: allowed a dict of parameter name"):
        osom.cases.single_cylinder().with_params(params)


def test_with_params_still_takes_a_mapping_pairs_or_a_series():
    """A dict, a list of (name, value) pairs and a pandas Series (a sweep table's row) set
    the parameters; None and {} change nothing.  Seen failing (the Series): "The truth value
    of a Series is ambiguous" (from ``params or {}``)."""
    pd = pytest.importorskip("pandas")
    case = osom.cases.single_cylinder()
    assert case.with_params({"load": 1e3}).args["load"] == 1e3
    assert case.with_params([("load", 2e3)]).args["load"] == 2e3
    assert case.with_params(pd.Series({"load": 3e3})).args["load"] == 3e3
    assert case.with_params(None).args == case.with_params({}).args == case.args


# -- a case built by hand from its fields: the fields' types -------------------------------------

def _hand(**kw):
    from dataclasses import replace
    base = osom.cases.single_cylinder()
    return replace(osom.Case("hand", list(base.nodes), list(base.components)), **kw)


def _with_node(**kw):
    base = osom.cases.single_cylinder()
    return osom.Case("hand", [osom.Node("extra", **kw)] + list(base.nodes), list(base.components))


def _with_component(**kw):
    base = osom.cases.single_cylinder()
    return osom.Case("hand", list(base.nodes), list(base.components) + [
        osom.Component(**{"type": "pump", "name": "extra", "ports": ("tank", "supply"), **kw})])


@pytest.mark.parametrize("make, what", [
    (lambda: _with_node(tank="no"), r"^extra\.tank = 'no' \(str\) has the wrong type: allowed True or False"),
    (lambda: osom.Case("hand", [osom.Node(3)], []), r"^case 'hand': nodes\[0\]\.name = 3 \(int\) has the wrong type"),
    (lambda: _with_component(type=3), r"^case 'hand': components\[8\]\.type = 3 \(int\) has the wrong type"),
    (lambda: _with_component(params=[1]), r"^component 'extra': params = \[1\] \(list\) has the wrong type: allowed a dict"),
    (lambda: _with_component(init=[1]), r"^component 'extra': init = \[1\] \(list\) has the wrong type"),
    (lambda: _hand(nodes={"tank": osom.Node("tank", tank=True)}), r"^case 'hand': nodes = .* \(dict\) has the wrong "
                                                                   r"type: allowed a list of osom\.Node"),
    (lambda: _hand(components=["pump"]), r"^case 'hand': components\[0\] = 'pump' \(str\) has the wrong type: allowed "
                                         r"an osom\.Component"),
    (lambda: _hand(fluid=None), r"^case 'hand': fluid = None \(NoneType\) has the wrong type: allowed an osom\.Fluid"),
    (lambda: _hand(solver=None), r"^case 'hand': solver = None \(NoneType\) has the wrong type"),
    (lambda: _hand(sea="calm"), r"^case 'hand': sea = 'calm' \(str\) has the wrong type: allowed an osom\.waves\.Sea "
                                r"or None"),
    (lambda: _hand(name=3), r"^case name = 3 \(int\) has the wrong type: allowed a str"),
], ids=["tank_text", "node_name_int", "type_int", "params_list", "init_list", "nodes_dict", "component_text",
        "fluid_none", "solver_none", "sea_text", "name_int"])
def test_a_hand_built_case_with_a_field_of_the_wrong_type_is_refused_naming_it(make, what):
    """osom.Simulator of a case built from its fields with one of the wrong type: a
    ParamTypeError naming the field.  Seen failing: Node(tank="no") was taken as a tank
    (bool of a non-empty text), a node named 3 and a component type 3 gave the C layer's
    "argument 1 must be str, not int", params/init as a list, nodes as a dict, fluid and
    solver None and a text sea AttributeErrors ("'list' object has no attribute 'items'",
    "'str' object has no attribute 'name'", "... 'as_dict'", "... 'apply'", "...
    'components'"), and a case named 3 was built (its FMU export then failed)."""
    with pytest.raises(ParamTypeError, match=what):
        osom.Simulator(make())


def test_a_hand_built_case_of_lists_or_tuples_still_runs():
    """Nodes and components as tuples, and a numpy bool for a tank, are taken."""
    base = osom.cases.single_cylinder()
    nodes = tuple(osom.Node(n.name, n.volume, n.p0, np.bool_(n.tank)) for n in base.nodes)
    res = osom.Simulator(osom.Case("hand", nodes, tuple(base.components))).run(0.02, 0.01)
    assert np.array_equal(res.data, osom.Simulator(base).run(0.02, 0.01).data)


# -- a user's hull mesh: panels beyond any solve, no volume, faces outside the nodes ---------------

def test_subdividing_into_more_panels_than_any_solve_is_refused_at_once():
    """bem.subdivide(box, max_panel=1e-3) (a 10 m box into 1 mm panels, 4e7 of them):
    ValueError naming max_panel and the bound, at once.  Seen failing: it ran on (a Python
    loop making each of the 4e7 panels; stopped after 10 s and again after 20 s, far from
    done); a BEM solve cannot hold even 1e5 panels' matrices."""
    import time
    from osom.hydro import bem
    nodes, faces = bem.box_mesh(10.0, 4.0, 2.0)
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"^subdivide: max_panel = 0.001 m would make more than 100000 panels"):
        bem.subdivide(nodes, faces, 1e-3)
    assert time.perf_counter() - t0 < 5.0
    n2, f2 = bem.subdivide(nodes, faces, 0.5)             # a fine mesh still subdivides
    assert len(f2) > len(faces) and bem.hull_hydrostatics(n2, f2)["volume"] == pytest.approx(80.0, rel=1e-9)


@pytest.mark.parametrize("mesh, what", [
    ("empty", r"encloses a volume of 0 m\^3: allowed > 0"),
    ("z_up", r"encloses a volume of -80 m\^3: allowed > 0 \(outward normals, osom's frame with z down"),
    ("face_beyond", r"face 0 = \[0, 1, 1000000\]: allowed 3 or 4 node indices in \[0, 165\)"),
], ids=["empty", "z_up", "face_beyond"])
def test_hydrostatics_of_a_mesh_without_volume_or_with_stray_faces_is_refused(mesh, what):
    """bem.hull_hydrostatics, cog_for_gm and hydrostatic_stiffness of a mesh with no face,
    one in z-up axes (its volume negative) or a face naming a node beyond the nodes:
    ValueError naming the function and the fault.  Seen failing: NaN centres of buoyancy and
    a NaN CoG returned with only NumPy's RuntimeWarning (no face), V = -80 m^3 and z_b = -1
    m returned as if fine (z up: the CoG and the 6x6 stiffness computed from them), and
    IndexError "index 1000000 is out of bounds for axis 0 with size 165"."""
    from osom.hydro import bem
    nodes, faces = bem.box_mesh(10.0, 4.0, 2.0)
    nodes, faces = {"empty": (np.zeros((0, 3)), []), "z_up": (nodes * [1.0, 1.0, -1.0], faces),
                    "face_beyond": (nodes, [[0, 1, 10**6]])}[mesh]
    for fn, call in (("hull_hydrostatics", lambda: bem.hull_hydrostatics(nodes, faces)),
                     ("hull_hydrostatics", lambda: bem.cog_for_gm(nodes, faces, mass=8.2e4, gm_t=1.0)),
                     ("hydrostatic_stiffness", lambda: bem.hydrostatic_stiffness(nodes, faces, mass=8.2e4,
                                                                                 cog=[0, 0, 0]))):
        with pytest.raises(ValueError, match=rf"^{fn}: .*{what}"):
            call()


def test_hydrostatic_stiffness_names_a_cog_that_is_no_point():
    """hydrostatic_stiffness(cog=[0, 0]): ValueError naming cog.  Seen failing: NumPy's
    "operands could not be broadcast together with shapes (2,) (3,)"."""
    from osom.hydro import bem
    nodes, faces = bem.box_mesh(10.0, 4.0, 2.0)
    with pytest.raises(ValueError, match=r"^hydrostatic_stiffness: cog = \[0, 0\]; allowed: \(x, y, z\)"):
        bem.hydrostatic_stiffness(nodes, faces, mass=8.2e4, cog=[0, 0])
    assert bem.hydrostatic_stiffness(nodes, faces, mass=8.2e4, cog=[0, 0, 0])[0].shape == (6, 6)


# -- studies: sensitivity's factors and delta, lag's levels and arrays --------------------------

@pytest.mark.parametrize("kw, what", [
    (dict(delta="0.2"), r"^delta = '0.2' \(str\) has the wrong type: allowed a number"),
    (dict(factors=["cylinder.load"]), r"^factors = \['cylinder.load'\]: allowed a dict of factor name"),
    (dict(factors={"x": "controller.schedule_x"}), r"^sensitivity factor 'x': parameter 'controller.schedule_x' is "
                                                   r"\[.*\] \(list\), not a number to scale"),
    (dict(factors={"x": "tau_ref"}), r"^sensitivity factor 'x': parameter 'tau_ref' is None \(NoneType\)"),
], ids=["delta_text", "factors_list", "list_parameter", "none_parameter"])
def test_sensitivity_refuses_what_it_cannot_scale_before_any_run(monkeypatch, kw, what):
    """studies.sensitivity with delta "0.2", factors as a list, or a factor naming a list or
    None parameter: ValueError naming it, before any run.  Seen failing: TypeError "'<' not
    supported between instances of 'int' and 'str'", AttributeError "'list' object has no
    attribute 'items'", TypeError "can't multiply sequence by non-int of type 'float'" and
    "unsupported operand type(s) for *: 'NoneType' and 'float'"."""
    import sys
    from osom import studies

    def no_run(*a, **k):
        raise AssertionError("a run started before the bad argument was refused")
    monkeypatch.setattr(sys.modules["osom.sweep"], "run_table", no_run)    # osom.sweep is the function
    args = {"factors": {"x": "cylinder.load"}, **kw}
    with pytest.raises(ValueError, match=what):
        studies.sensitivity(studies.sensitivity_base(t_end=0.01), **args)


@pytest.mark.parametrize("kw, what", [(dict(levels=[]), r"^lag: levels = \[\]: allowed one or more fractions in \[0, 1\]"),
                                      (dict(levels=[2.0]), r"^lag: levels = \[2.0\]: allowed"),
                                      (dict(x=[0.0, 1.0]), r"^lag: t, ref and x must be 1-d arrays of one length")],
                         ids=["no_levels", "level_2", "x_shorter"])
def test_lag_refuses_no_levels_or_arrays_of_other_lengths(kw, what):
    """studies.lag with no levels, a level beyond the range (2), or x shorter than t:
    ValueError.  Seen failing: no levels and level 2 returned 0.0 s (no delay: nothing was
    measured), x shorter than t NumPy's IndexError "boolean index did not match"."""
    from osom import studies
    args = {"t": [0.0, 1.0, 2.0, 3.0], "ref": [0.0, 1.0, 2.0, 2.0], "x": [0.0, 0.0, 1.0, 2.0], **kw}
    with pytest.raises(ValueError, match=what):
        studies.lag(**args)
    assert studies.lag([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 2.0], [0.0, 0.0, 1.0, 2.0]) == 1.0


# -- Simulator's time and state arguments: numbers, not texts or bools ---------------------------

@pytest.mark.parametrize("call, what", [
    (lambda s, y: s.set_state(y, "1"), r"^t = '1' \(str\) has the wrong type: allowed a number"),
    (lambda s, y: s.set_state(y, True), r"^t = True \(bool\) has the wrong type"),
    (lambda s, y: s.set_state("abc"), r"^state y = 'abc' \(str\) has the wrong type: allowed an array"),
    (lambda s, y: s.rhs("0", y), r"^t = '0' \(str\) has the wrong type"),
    (lambda s, y: s.signals(True, y), r"^t = True \(bool\) has the wrong type"),
    (lambda s, y: s.poses("0"), r"^t = '0' \(str\) has the wrong type"),
    (lambda s, y: s.jacobian(local_dq="no"), r"^local_dq = 'no' \(str\) has the wrong type: allowed True or False"),
], ids=["set_state_t_text", "set_state_t_bool", "set_state_text", "rhs_t_text", "signals_t_bool", "poses_t_text",
        "jacobian_local_dq_text"])
def test_simulator_time_state_and_flags_refuse_texts_and_bools(call, what):
    """set_state(y, "1"), set_state(y, True), set_state("abc"), rhs("0", y), signals(True, y),
    poses("0"), jacobian(local_dq="no"): ParamTypeError naming the argument, the Simulator
    left at t = 0.  Seen failing: the texts and bools went through float()/bool(): the
    Simulator moved to t = 1 s, the Jacobian took local differences for "no"; set_state("abc")
    raised "could not convert string to float: 'abc'" naming nothing."""
    sim = osom.Simulator(osom.cases.single_cylinder())
    with pytest.raises(ParamTypeError, match=what):
        call(sim, sim.state)
    assert sim.t == 0.0
    sim.set_state(sim.state, np.float64(0.5))
    assert sim.t == 0.5 and sim.jacobian(local_dq=np.bool_(True)).shape == sim.jacobian().shape


# -- weather: a CSV hindcast or scatter table that is empty, binary or ragged -------------------

@pytest.mark.parametrize("data", [b"", b"\xff\xfe\x00abc", b"time,hs,tp\n2020-01-01,1,8\n2020-01-02,1,8,5,5\n"],
                         ids=["empty", "binary", "ragged"])
def test_a_csv_series_or_scatter_that_is_no_table_names_the_file(tmp_path, data):
    """weather_windows and load_scatter on an empty, a binary or a ragged CSV file:
    ValueError naming the argument and the file.  Seen failing: pandas' EmptyDataError "No
    columns to parse from file", a UnicodeDecodeError and a ParserError "Error tokenizing
    data. C error: Expected 3 fields in line 3, saw 5", none naming the file."""
    from osom import weather
    path = tmp_path / "bad.csv"
    path.write_bytes(data)
    with pytest.raises(ValueError, match=r"^series = '.*bad\.csv': not a CSV table of time, hs"):
        weather.weather_windows(path, 2.0, 3600, 3600)
    with pytest.raises(ValueError, match=r"^scatter = '.*bad\.csv': not a CSV scatter table"):
        weather.load_scatter(path)


# -- figures of a sea: a calm case's None, a bin count that is no count ---------------------------

@pytest.mark.parametrize("call, what", [
    (lambda viz, sea: viz.plot_spectrum(None), r"^plot_spectrum: sea = None is not an osom\.waves\.Sea \(None: the "
                                               r"case is in calm water"),
    (lambda viz, sea: viz.plot_wave_elevation(None), r"^plot_wave_elevation: sea = None is not an osom\.waves\.Sea"),
    (lambda viz, sea: viz.plot_spectrum(sea, bins=2.5), r"^bins = 2.5 is out of range: allowed whole numbers in "
                                                        r"\[1, 100000\]"),
], ids=["spectrum_calm", "elevation_calm", "bins_fraction"])
def test_sea_figures_refuse_a_calm_case_and_a_fractional_bin_count(call, what):
    """viz.plot_spectrum(case.sea) and plot_wave_elevation of a calm-water case (sea None),
    and plot_spectrum(bins=2.5): ValueError saying why.  Seen failing: AttributeError
    "'NoneType' object has no attribute 'components'" (and "... 'elevation'"); bins 2.5 drawn
    as 2 bins."""
    import matplotlib
    matplotlib.use("Agg")
    from osom import viz
    sea = osom.cases.crane_operation().sea
    with pytest.raises(ValueError, match=what):
        call(viz, sea)
    assert viz.plot_spectrum(sea, bins=np.int64(5)) is not None


# -- sweep: a metric named as a grid column, arguments of the wrong kind --------------------------

def _metric_named_load(res):
    return {"load": 5.0, "x_end": float(res["cylinder.x"][-1])}


def _metric_echoing_load(res):
    return {"load": 1e3, "x_end": float(res["cylinder.x"][-1])}


def test_a_metric_named_as_a_grid_column_does_not_overwrite_the_grid_value():
    """sweep over load with metrics returning {"load": 5.0, ...}: the row keeps the grid's
    load (1000) and its error says the metric clashed; a metric equal to the grid's value is
    no error.  Seen failing: the table's load column said 5.0 for the run made at 1000 kg,
    without a word (the metrics overwrote the label)."""
    from concurrent.futures import ThreadPoolExecutor
    case = osom.cases.single_cylinder(t_end=0.02)
    with ThreadPoolExecutor(1) as ex:
        df = osom.sweep(case, {"load": [1e3]}, metrics=_metric_named_load, executor=ex, progress=False)
        same = osom.sweep(case, {"load": [1e3]}, metrics=_metric_echoing_load, executor=ex, progress=False)
    assert df["load"].tolist() == [1e3] and list(df.columns[:2]) == ["load", "x_end"]
    assert df["error"][0].startswith("metrics returned 'load' = 5.0, a column of the table (this case's 'load' = "
                                     "1000.0)")
    assert same["load"].tolist() == [1e3] and same["error"].tolist() == [None]


@pytest.mark.parametrize("kw, what", [
    (dict(metrics=3), r"^metrics = 3: allowed a function Results -> dict of numbers, or None"),
    (dict(progress="no"), r"^progress = 'no' \(str\) has the wrong type: allowed True or False"),
    (dict(executor=3), r"^executor = 3: allowed None \(osom's own process pool\) or a concurrent\.futures\.Executor"),
    (dict(case="single_cylinder"), r"^case = 'single_cylinder': allowed an osom\.Case"),
], ids=["metrics_number", "progress_text", "executor_number", "case_name"])
def test_sweep_refuses_arguments_of_the_wrong_kind_before_any_run(monkeypatch, kw, what):
    """sweep(metrics=3), (progress="no"), (executor=3), sweep("single_cylinder", ...):
    ValueError naming the argument, before any run.  Seen failing: metrics 3 ran every case
    and then gave each row the error "'int' object is not callable"; progress "no" showed
    the bar; executor 3 AttributeError "'int' object has no attribute 'submit'"; the case's
    name AttributeError "'str' object has no attribute 'with_params'"."""
    def no_run(*a, **k):
        raise AssertionError("a case ran before the bad argument was refused")
    monkeypatch.setattr(osom.Simulator, "run", no_run)
    args = {"case": osom.cases.single_cylinder(t_end=0.02), "grid": {"load": [1e3]}, "progress": False, **kw}
    with pytest.raises(ValueError, match=what):
        osom.sweep(**args)


def test_results_window_with_its_ends_swapped_or_nan_is_refused(short_run):
    """res.window(name, t0, t1) with t0 > t1 or a NaN bound: ValueError naming t0 and t1.
    Seen failing: an empty array returned as if the run had no time there (its .mean()
    then NaN with a RuntimeWarning); an inf t1 still takes the run's end."""
    with pytest.raises(ValueError, match=r"^t0 = 0.04 s, t1 = 0.01 s is out of range: allowed t0 <= t1"):
        short_run.window("cylinder.x", 0.04, 0.01)
    with pytest.raises(ValueError, match=r"^t0 = nan s, t1 = 0.01 s is out of range"):
        short_run.window("cylinder.x", math.nan, 0.01)
    assert len(short_run.window("cylinder.x", 0.02, math.inf)) == 4


def test_parse_param_of_a_number_and_describe_states_of_a_text_are_refused():
    """case.parse_param("load", 3) (a number where the command line's text belongs) and
    case.describe(states="no"): ParamTypeError naming them.  Seen failing: AttributeError
    "'int' object has no attribute 'strip'"; states "no" listed the initial states (bool of
    a non-empty text)."""
    case = osom.cases.single_cylinder()
    with pytest.raises(ParamTypeError, match=r"^parse_param\('load', 3\): the value must be the text of a value"):
        case.parse_param("load", 3)
    with pytest.raises(ParamTypeError, match=r"^states = 'no' \(str\) has the wrong type: allowed True or False"):
        case.describe(states="no")
    assert case.parse_param("load", "3") == 3.0 and len(case.describe(states=True)) > len(case.describe())


# -- the live page's protocol: a command or lever name that is a list or an object ------------------

@pytest.mark.parametrize("text", ['{"cmd": [1]}', '{"cmd": {"a": 1}}', '{"cmd": "lever", "name": [1], "value": 0}'],
                         ids=["cmd_list", "cmd_object", "lever_name_list"])
def test_a_command_or_lever_named_by_a_list_is_a_protocol_error(text):
    """protocol.parse of a message whose cmd (or lever name) is a JSON list or object:
    ProtocolError (the server answers that client with an error and goes on).  Seen
    failing: TypeError "unhashable type: 'list'" (and 'dict'), which the server's receive
    loop (server.py's _ws, as read there) takes for a broken connection: that browser is
    dropped without an error message."""
    from osom.live_server.protocol import ProtocolError, parse
    with pytest.raises(ProtocolError, match=r"(cmd|lever name) = .* is unknown: allowed"):
        parse(text, {"slew": 0.1, "boom": 0.1, "jib": 0.1, "winch": 0.5})


def test_fmu_export_to_a_folder_names_the_path():
    """fmu.export (and `osom fmu -o`) given a folder: a ValueError naming the path and the
    file name to give (it was "[Errno 21] Is a directory" from the rename); nothing written."""
    from osom import fmu
    import tempfile
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=0.5)
    with tempfile.TemporaryDirectory() as d:
        with pytest.raises(ValueError, match=r"path = .* is a folder: export writes one \.fmu file"):
            fmu.export(case, d)
        assert os.listdir(d) == []


def test_from_provenance_with_an_argument_the_factory_does_not_take_names_it():
    """A provenance whose factory arguments hold one this osom's factory does not take (an
    edited file, or another version's): a ValueError naming the argument and the ones the
    factory takes (it was the factory's TypeError)."""
    import copy
    res = osom.Simulator(osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=0.2)).run()
    prov = copy.deepcopy(res.provenance)
    prov["arguments"]["bogus"] = 1
    with pytest.raises(ValueError, match=r"argument\(s\) \['bogus'\].*does not take"):
        osom.Case.from_provenance(prov)
    prov["arguments"].pop("bogus")
    again = osom.Case.from_provenance(prov)                                   # the untouched one rebuilds
    assert again.factory == "crane_operation" and again.args["t_end"] == 0.2
