"""3D export (issue 5): the VTF file and the ParaView series of a run, checked by a reader
written separately from the writer (tests/vtf_reader.py) and by meshio."""
import math
import os
import signal
import struct
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import osom
from osom import Simulator, cases

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import vtf_reader as vr  # noqa: E402

S = np.diag([1.0, -1.0, -1.0])        # NED -> the files' z-up frame (x north, y west, z up)


def short_case(t_end=3.0):
    return cases.crane_slewing(t_end=t_end, t_move=0.5, seed=3)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    d = tmp_path_factory.mktemp("export")
    case = short_case()
    fps = 20.0
    sim = Simulator(case)
    res = sim.run(dt_out=1.0 / fps, vtf=d / "run.vtf", vtk=d / "pv", fps=fps)
    ref = Simulator(case).run(dt_out=1.0 / fps)
    return dict(dir=d, case=case, sim=sim, res=res, ref=ref, fps=fps, vtf=vr.read_vtf(str(d / "run.vtf")))


def test_the_file_passes_the_independent_reader(exported):
    """Every block, #id reference, element node count, result row count and step of the
    file is checked by the reader (strict mode); one step per frame, at 20 fps."""
    f = exported["vtf"]
    n_frames = int(round(exported["case"].t_end * exported["fps"])) + 1
    assert f.nsteps == n_frames == exported["res"].stats["export"]["frames"]
    assert f.step_names[0] == "t = 0 s" and f.step_names[-1] == "t = 3 s"
    assert len(f.nodes) == 5 + 2                                   # 5 bodies, the carpet and the wire
    carpet = f.find("GLVIEWVECTOR", "Displacement")
    assert len(carpet.steps) == n_frames


def test_export_does_not_change_the_results(exported):
    """Frames come from the solver's dense output: the records are bit-for-bit the same."""
    assert np.array_equal(exported["res"].data, exported["ref"].data)


def test_matrices_applied_to_the_nodes_give_the_simulated_poses(exported):
    """For every body and frame, [x0 y0 z0 1] M of the written matrices applied to the
    written nodes equals the body's world pose from sim.poses at that time (turned to the
    z-up frame) applied to the same nodes, within 1e-6 m (10 significant digits in the file)."""
    f, sim, res = exported["vtf"], exported["sim"], exported["res"]
    names = [n for n in sim.poses(0.0, res.states[0])]
    # element blocks: "<body> triangles|quads", all bodies' blocks in the transformation
    by_body = {}
    for eb in f.elements.values():
        body = eb.name.rsplit(" ", 1)[0]
        if body in names:
            by_body.setdefault(body, []).append(eb)
    assert set(by_body) == set(names)
    worst = 0.0
    for step in range(0, f.nsteps, 7):
        P = sim.poses(res.t[step], res.states[step])
        for body, blocks in by_body.items():
            R, r = P[body]
            Rz, rz = S @ R @ S, S @ r
            for eb in blocks:
                nodes = np.array(f.nodes[eb.nodes_id].coords)[:: max(1, len(f.nodes[eb.nodes_id]) // 40)]
                M = f.transforms[step][eb.id]
                got = np.array([vr.apply_transform(M, x) for x in nodes])
                want = nodes @ Rz.T + rz
                worst = max(worst, np.abs(got - want).max())
    assert worst < 1e-6


def test_the_carpet_shows_the_sea_and_the_wire_follows_the_payload(exported):
    """The carpet's vectors are the sea elevation at its nodes (5 significant digits), and
    the wire's last node sits at the payload (start position plus displacement)."""
    f, res, case = exported["vtf"], exported["res"], exported["case"]
    from osom import _core  # noqa: F401
    sea = case.sea
    blk = f.find("GLVIEWVECTOR", "Displacement")
    nodes_id = f.results[blk.steps[0].ids[0]].target
    xyz = np.array(f.nodes[nodes_id].coords)
    k = f.nsteps - 1
    vec = np.array(f.results[blk.steps[k].ids[0]].rows)
    eta = sea.elevation(xyz[:, 0], -xyz[:, 1], res.t[k])
    assert np.abs(vec[:, 2] - eta).max() < 1e-4 * max(1.0, np.abs(eta).max())
    assert np.abs(vec[:, :2]).max() == 0.0
    wblk = f.find("GLVIEWVECTOR", "Wire displacement")
    wnodes = np.array(f.nodes[f.results[wblk.steps[0].ids[0]].target].coords)
    wvec = np.array(f.results[wblk.steps[k].ids[0]].rows)
    pay = np.array([res[f"vessel.payload_{c}"][k] for c in "NED"])
    assert np.abs(wnodes[-1] + wvec[-1] - S @ pay).max() < 1e-3


def test_paraview_series_reads_back_with_meshio(exported):
    """scene.pvd lists one .vtu per frame with its time; meshio reads them, with the
    bodies, carpet and wire, and the hull's points at the simulated pose."""
    meshio = pytest.importorskip("meshio")
    d = exported["dir"] / "pv"
    root = ET.parse(d / "scene.pvd").getroot()
    sets = root.find("Collection").findall("DataSet")
    f = exported["vtf"]
    assert len(sets) == f.nsteps
    times = [float(s.get("timestep")) for s in sets]
    assert times == pytest.approx(list(exported["res"].t))
    m = meshio.read(d / sets[-1].get("file"))
    n_cells = sum(len(c.data) for c in m.cells)
    kinds = {c.type for c in m.cells}
    assert {"triangle", "quad", "line"} <= kinds
    assert len(m.cell_data["body"][0]) + sum(len(x) for x in m.cell_data["body"][1:]) == n_cells
    # the hull's first node: VTF node block of the hull moved by the last matrix
    hull = next(eb for eb in f.elements.values() if eb.name.startswith("vessel.hull"))
    x0 = f.nodes[hull.nodes_id].coords[0]
    want = vr.apply_transform(f.transforms[-1][hull.id], x0)
    assert np.abs(np.array(m.points[0]) - np.array(want)).max() < 1e-6


def test_displacement_method_is_consistent_and_much_larger(exported, tmp_path):
    """The displacement method (every node moved per frame) shows the same scene: start
    positions plus displacements equal the transformations' node positions (to the 5
    significant digits of the vectors); the file is several times larger (thesis 4.7.4)."""
    path = tmp_path / "disp.vtf"
    Simulator(exported["case"]).run(dt_out=1.0 / exported["fps"], vtf=path, fps=exported["fps"],
                                    vtf_method="displacement")
    g = vr.read_vtf(str(path))
    f = exported["vtf"]
    assert g.nsteps == f.nsteps
    jib_t = next(eb for eb in f.elements.values() if eb.name.startswith("vessel.jib"))
    blk = g.find("GLVIEWDISPLACEMENT", "vessel.jib displacement")
    rid = blk.steps[-1].ids[0]
    start = np.array(g.nodes[g.results[rid].target].coords)
    moved = start + np.array(g.results[rid].rows)
    ref = np.array([vr.apply_transform(f.transforms[-1][jib_t.id], x) for x in f.nodes[jib_t.nodes_id].coords])
    assert np.abs(moved - ref).max() < 1e-3
    assert os.path.getsize(path) > 3 * os.path.getsize(exported["dir"] / "run.vtf")


def test_stl_replaces_a_body(tmp_path):
    """A binary STL (a 2 m cube written here) replaces the payload's mesh, scaled."""
    tri = []
    v = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    for a, b, c, d in faces:
        tri += [(v[a], v[b], v[c]), (v[a], v[c], v[d])]
    path = tmp_path / "cube.stl"
    with open(path, "wb") as fh:
        fh.write(b"osom test cube".ljust(80, b" ") + struct.pack("<I", len(tri)))
        for t in tri:
            fh.write(struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0")
    out = tmp_path / "stl.vtf"
    Simulator(short_case(0.5)).run(vtf=out, fps=10, stl={"vessel.payload": (path, 2.0, (-1.0, -1.0, -1.0))})
    f = vr.read_vtf(str(out))
    pay = next(eb for eb in f.elements.values() if eb.name.startswith("vessel.payload"))
    xyz = np.array(f.nodes[pay.nodes_id].coords)
    assert len(xyz) == 8 and np.abs(xyz).max() == pytest.approx(1.0)
    with pytest.raises(OSError, match="vessel.nope"):
        Simulator(short_case(0.5)).run(vtf=tmp_path / "x.vtf", stl={"vessel.nope": (path, 1.0, (0, 0, 0))})
    with pytest.raises(OSError, match="stl|STL|cannot"):
        Simulator(short_case(0.5)).run(vtf=tmp_path / "y.vtf", stl={"vessel.payload": (tmp_path / "missing.stl", 1.0, (0, 0, 0))})


def test_write_errors_raise_oserror(tmp_path):
    """A bad path, a path through a file, and a full disk raise OSError naming the file."""
    for bad in ("/nonexistent-folder/run.vtf", str(tmp_path / "plain"), "/dev/full"):
        if bad.endswith("plain"):
            (tmp_path / "plain").write_text("x")
            bad = str(tmp_path / "plain" / "run.vtf")
        with pytest.raises(OSError) as e:
            Simulator(short_case(0.5)).run(vtf=bad, fps=10)
        assert bad.split("/")[-1] in str(e.value) or "plain" in str(e.value) or "full" in str(e.value) \
            or "space" in str(e.value)
    with pytest.raises(ValueError, match="fps"):
        Simulator(short_case(0.5)).run(vtf=tmp_path / "z.vtf", fps=0.0)
    with pytest.raises(ValueError, match="vtf_method"):
        Simulator(short_case(0.5)).run(vtf=tmp_path / "z.vtf", vtf_method="movie")
    with pytest.raises(ValueError, match="carpet"):
        Simulator(short_case(0.5)).run(vtf=tmp_path / "z.vtf", carpet=(100, 50, 0.5, 3))


def test_a_full_disk_mid_run_keeps_the_rows_and_a_valid_file(tmp_path):
    """The file-size limit (RLIMIT_FSIZE) hit during the run: OSError with the rows so far
    in .results, and the file on disk is valid with the frames committed before."""
    script = textwrap.dedent(f"""
        import resource, signal, sys
        sys.path.insert(0, {HERE!r})
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (3_000_000, 3_000_000))
        import osom, vtf_reader as vr
        try:
            osom.Simulator(osom.cases.crane_slewing(t_end=20.0)).run(vtf={str(tmp_path / 'f.vtf')!r}, fps=50)
        except OSError as e:
            f = vr.read_vtf({str(tmp_path / 'f.vtf')!r})
            print("OSERROR", len(e.results.t), f.nsteps, e)
    """)
    r = subprocess.run([sys.executable, "-P", "-c", script], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(osom.__file__))))
    assert "OSERROR" in r.stdout, r.stdout + r.stderr
    rows, steps, *msg = r.stdout.split("OSERROR")[1].split()
    assert int(rows) > 1 and int(steps) >= 1
    assert "File too large" in " ".join(msg) or "EFBIG" in " ".join(msg) or "large" in " ".join(msg)


def test_a_run_killed_with_sigkill_leaves_a_valid_file(tmp_path):
    """A long run streaming to VTF is killed with SIGKILL once the file holds some frames:
    the reader accepts the file, with consecutive steps, at least as many as were seen
    before the kill.  (No carpet, so the pure-Python reader can poll the file quickly.)"""
    path = tmp_path / "kill.vtf"
    script = textwrap.dedent(f"""
        import osom
        osom.Simulator(osom.cases.winch_load(t_end=3000.0, nw=50)).run(vtf={str(path)!r}, fps=50,
                                                                        carpet=(0, 0, 0, 0))
    """)
    p = subprocess.Popen([sys.executable, "-P", "-c", script],
                         env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(osom.__file__))))
    try:
        seen, t0 = 0, time.time()
        while time.time() - t0 < 60:
            time.sleep(0.3)
            try:
                seen = vr.read_vtf(str(path)).nsteps
            except (vr.VTFError, FileNotFoundError, OSError):
                continue                       # between the open and the first commit
            if seen >= 20:
                break
        assert seen >= 20, "the run did not stream frames"
        time.sleep(0.4)
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=10)
    finally:
        if p.poll() is None:
            p.kill()
    f = vr.read_vtf(str(path))
    assert f.nsteps >= seen
    assert [s.number for s in f.find("GLVIEWTRANSFORMATION", "Rigid bodies").steps] == list(range(1, f.nsteps + 1))
