"""osom.hydro.bem: meshes (osom's hull cut at the waterline, a box barge, a user's file),
Capytaine's solution on coarse meshes in osom's convention, and the disk cache.

Capytaine is the ``bem`` extra, not in ``test`` (it pins pandas < 3): the tests that solve
skip without it.  The first Capytaine solve on a machine builds Capytaine's Green-function
table (about 45 s, once; Capytaine caches it on disk)."""
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from osom.hydro import bem

RHO, G = 1025.0, 9.81
ROOT = Path(__file__).resolve().parents[1]


def _extra(name):
    text = (ROOT / "pyproject.toml").read_text()
    line = re.search(rf"^{name} = \[(.*)\]$", text, re.M).group(1)
    return [re.split(r"[<>=\[ ]", s.strip().strip('"'))[0] for s in line.split(",")]


def test_capytaine_is_the_bem_extra_and_kept_out_of_the_test_extra():
    """``pip install "osom[bem]"`` brings Capytaine; the ``test`` extra does not, because
    Capytaine 3.0.0 pins pandas < 3 and osom's CSV round trips are tested on pandas 3.  CI
    runs the Capytaine tests in a stage of their own (.ci/bem.sh, in a venv with Capytaine),
    where OSOM_REQUIRE_CAPYTAINE=1 turns a missing Capytaine into a failure, not a skip."""
    assert "capytaine" in _extra("bem")
    assert "capytaine" not in _extra("test")
    ci = (Path(__file__).resolve().parents[1] / ".ci")
    if ci.is_dir():                              # a source checkout: the stage is wired into CI
        assert "bash .ci/bem.sh" in (ci / "run").read_text()
        assert "OSOM_REQUIRE_CAPYTAINE=1" in (ci / "bem.sh").read_text()


def test_capytaine_is_there_when_ci_requires_it():
    """In .ci/bem.sh's stage the Capytaine tests must run, not skip."""
    if os.environ.get("OSOM_REQUIRE_CAPYTAINE") != "1":
        pytest.skip("only in the CI stage .ci/bem.sh (OSOM_REQUIRE_CAPYTAINE=1)")
    import capytaine  # noqa: F401  (an ImportError here fails the stage)


def test_hull_mesh_is_the_wetted_part_of_the_vtf_hull():
    import osom
    case = osom.cases.osom_vessel()
    p = case.params()
    T = p["vessel.mass"] / (p["vessel.rho_water"] * p["vessel.block_coeff"] * p["vessel.length"] * p["vessel.beam"])
    nodes, faces = bem.hull_mesh(case)
    assert 300 <= len(faces) <= 600                                   # "a few hundred panels"
    assert nodes[:, 2].min() == pytest.approx(0.0, abs=1e-9) and nodes[:, 2].max() == pytest.approx(T)
    assert np.ptp(nodes[:, 0]) <= p["vessel.length"] + 1e-9 and np.ptp(nodes[:, 1]) <= p["vessel.beam"] + 1e-9
    awp, xf, yf, vol = bem.waterplane(nodes, faces)
    # outward normals: positive volume; the hull's fullness is near the vessel's C_w and C_b
    # (the parametric lines are not fitted to them: 10 % stated)
    assert awp == pytest.approx(p["vessel.waterplane_coeff"] * p["vessel.length"] * p["vessel.beam"], rel=0.1)
    assert vol == pytest.approx(p["vessel.mass"] / p["vessel.rho_water"], rel=0.1)
    assert yf == pytest.approx(0.0, abs=1e-9)


def test_box_mesh_waterplane_and_volume():
    nodes, faces = bem.box_mesh(40.0, 10.0, 2.0, 8, 2, 1)
    awp, xf, yf, vol = bem.waterplane(nodes, faces)
    assert (awp, vol) == (pytest.approx(400.0), pytest.approx(800.0))
    with pytest.raises(ValueError, match="draft"):
        bem.box_mesh(40.0, 10.0, -2.0)


def test_box_hydrostatics_and_the_kg_for_a_stated_gm():
    """A 40 x 10 x 2 m box (osom's frame, z down): V = L B T, z_b = T / 2, x_b = 0, I_xx =
    L B^3 / 12, I_yy = B L^3 / 12 (exact: the faces are planar); the CoG for GM_t = 1 m at
    m = rho V is GM_t - (BM_t - KB_below_wl) = 1 - (B^2 / (12 T) - T / 2) below the
    waterline (z_g, negative: above it), i.e. KG = T + ... from the textbook GM = KB + BM - KG."""
    nodes, faces = bem.box_mesh(L, B, T, 8, 2, 1)
    h = bem.hull_hydrostatics(nodes, faces)
    assert h["volume"] == pytest.approx(L * B * T) and h["z_b"] == pytest.approx(T / 2)
    assert h["x_b"] == pytest.approx(0.0, abs=1e-9) and h["awp"] == pytest.approx(L * B)
    assert (h["i_xx"], h["i_yy"]) == (pytest.approx(L * B**3 / 12), pytest.approx(B * L**3 / 12))
    cog = bem.cog_for_gm(nodes, faces, mass=RHO * L * B * T, gm_t=1.0, rho=RHO)
    kg = T - cog[2]                                     # above the keel
    assert T / 2 + B**2 / (12 * T) - kg == pytest.approx(1.0)
    with pytest.raises(ValueError, match="mass"):
        bem.cog_for_gm(nodes, faces, mass=-1.0, gm_t=1.0)


def test_hydrostatic_stiffness_takes_the_kg_and_the_stated_gm_l():
    """At the CoG from cog_for_gm the roll stiffness is m g GM_t (both exact on the box's
    planar faces: 1e-9); gm_l= sets C55 = m g GM_l and records the mesh's own (GM_l = KB + BM_l
    - KG); C33 = rho g L B; C35 = 0 (the waterplane's centre on the origin)."""
    nodes, faces = bem.box_mesh(L, B, T, 8, 2, 1)
    m = RHO * L * B * T
    cog = bem.cog_for_gm(nodes, faces, mass=m, gm_t=1.0, rho=RHO)
    C, info = bem.hydrostatic_stiffness(nodes, faces, mass=m, cog=cog, rho=RHO, g=G, gm_l=50.0)
    assert C[3, 3] == pytest.approx(m * G * 1.0, rel=1e-9)
    assert C[4, 4] == pytest.approx(m * G * 50.0, rel=1e-12)
    assert C[2, 2] == pytest.approx(RHO * G * L * B, rel=1e-12) and C[2, 4] == pytest.approx(0.0, abs=1e-6)
    assert info["C55_mesh"] == pytest.approx(m * G * (T / 2 + L**2 / (12 * T) - (T - cog[2])), rel=1e-9)
    with pytest.raises(ValueError, match="gm_l"):
        bem.hydrostatic_stiffness(nodes, faces, mass=m, cog=cog, gm_l=0.0)


def test_hydrostatic_stiffness_has_capytaines_terms():
    """On a sheared, curved 40 x 10 x 2 m box (3200 bottom panels), about an off-centre point,
    with an off-centre CoG, osom's hydrostatic stiffness equals Capytaine's
    compute_hydrostatic_stiffness (in osom's axes) to 2e-3 of the largest term (Capytaine's
    one-point waterplane quadrature against the exact projections)."""
    cpt = pytest.importorskip("capytaine")
    from osom.hydro.database import _T
    nodes, faces = bem.box_mesh(L, B, T, 80, 20, 4)
    nodes = nodes.copy()
    nodes[:, 1] += 0.05 * nodes[:, 0] + 0.3
    nodes[:, 0] += 0.05 * nodes[:, 1] ** 2
    cog, ref, m = np.array([1.0, 0.5, -3.0]), np.array([2.0, 0.1, 0.0]), 7e5
    C, _ = bem.hydrostatic_stiffness(nodes, faces, mass=m, cog=cog, ref_point=ref, rho=RHO, g=G)
    flip = np.array([1.0, -1.0, -1.0])
    body = cpt.FloatingBody(mesh=cpt.Mesh(nodes * flip, faces), dofs=cpt.rigid_body_dofs(rotation_center=ref * flip),
                            center_of_mass=cog * flip, mass=m)
    Cc = np.asarray(body.compute_hydrostatic_stiffness(rho=RHO, g=G).values) * np.outer(_T, _T)
    assert np.abs(C - Cc).max() < 2e-3 * np.abs(C).max()


def test_read_mesh_clips_a_user_file_at_the_waterline(tmp_path):
    cpt = pytest.importorskip("capytaine")
    meshio = pytest.importorskip("meshio")
    # a closed box 40 x 10 x 3 m from z = -2 to +1 (z up), written as STL triangles
    box = cpt.mesh_parallelepiped(size=(40.0, 10.0, 3.0), center=(0.0, 0.0, -0.5), resolution=(8, 2, 3))
    q = np.asarray(box.faces)
    tri = np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
    z_up = np.asarray(box.vertices)
    path = tmp_path / "box.stl"
    meshio.write(str(path), meshio.Mesh(z_up, [("triangle", np.array(tri))]), binary=True)
    nodes, faces = bem.read_mesh(path)
    awp, xf, yf, vol = bem.waterplane(nodes, faces)
    assert (awp, vol) == (pytest.approx(400.0), pytest.approx(800.0))   # 40 x 10, 2 m under water
    assert nodes[:, 2].max() == pytest.approx(2.0) and nodes[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="frame"):
        bem.read_mesh(path, frame="y_up")
    with pytest.raises(ValueError, match="no file"):
        bem.read_mesh(tmp_path / "none.stl")


L, B, T = 40.0, 10.0, 2.0
OMEGA = [0.1, 0.8, 1.6]
HEADING = [-math.pi / 2, 0.0, math.pi / 2]


@pytest.fixture(scope="module")
def box_db(tmp_path_factory):
    pytest.importorskip("capytaine")
    nodes, faces = bem.box_mesh(L, B, T, 8, 2, 1)
    cache = tmp_path_factory.mktemp("hydro_cache")
    db = bem.solve(nodes, faces, OMEGA, HEADING, mass=RHO * L * B * T, cog=[0.0, 0.0, -1.0],
                   cache_dir=cache, fit=False, name="box")
    return db, nodes, faces, cache


def test_capytaine_box_in_osoms_convention(box_db):
    """Coarse box (36 panels, 3 frequencies): hydrostatics and the signs of the conversion.

    * C33 = rho g L B exactly (the box's waterplane); C44 = rho g (I_xx - V (T/2 - z_g))
      with osom's z_g = -1 m (CoG 1 m above the waterline: KG = T + 1 = 3 m, KB = 1 m).
    * long waves (0.1 rad/s, 1.4 % of the box's length per radian): heave force follows the
      elevation, X3 ~ -(rho g Awp - w^2 (rho V + A33)) (Froude-Krylov with the displaced water's
      acceleration, plus diffraction's -w^2 A33: the body moves with the water), 2 %;
    * beam waves travelling to starboard (heading +pi/2) push to starboard: the sway force
      leads the elevation by 90 deg in exp(+i w t), X2 ~ +i w^2 (rho V + A22); the mirror
      heading -pi/2 gives its conjugate sign; head/following waves give no sway.
    * A(w), B(w), A_inf symmetrised; the asymmetry removed is a discretisation error, recorded:
      under 10 % of the diagonal's scale for A and A_inf on this 36-panel box (surge-pitch, one
      panel over the draft); B's roll-sway pair, whose roll damping is tiny, is far off here."""
    db, nodes, faces, _ = box_db
    V = L * B * T
    C = db.hydrostatic_stiffness
    assert C[2, 2] == pytest.approx(RHO * G * L * B, rel=1e-9)
    Ixx = L * B**3 / 12                         # exact (osom's hydrostatic_stiffness; Capytaine's midpoint
    assert C[3, 3] == pytest.approx(RHO * G * (Ixx - V * (T / 2 + 1.0)), rel=1e-9)   # rule: 3/4 of it here)
    w = OMEGA[0]
    i0 = list(db.heading).index(0.0)
    X3 = db.excitation[i0, 0, 2]
    ref = -(RHO * G * L * B - w**2 * (RHO * V + db.added_mass[0, 2, 2]))
    assert abs(X3 / ref - 1) < 0.02 and abs(X3.imag) < 0.02 * abs(X3)
    ip, im = list(db.heading).index(math.pi / 2), list(db.heading).index(-math.pi / 2)
    X2 = db.excitation[ip, 0, 1]
    assert X2.imag > 0 and abs(X2 / (1j * w**2 * (RHO * V + db.added_mass[0, 1, 1])) - 1) < 0.1
    assert db.excitation[im, 0, 1].imag < 0
    assert abs(db.excitation[i0, 0, 1]) < 1e-6 * abs(X2)
    for M in (*db.added_mass, *db.radiation_damping, db.added_mass_inf):
        np.testing.assert_array_equal(M, M.T)
    asym = db.attrs["asymmetry"]
    assert db.attrs["symmetrised"] and 0 < asym["added_mass"] < 0.1 and 0 < asym["added_mass_inf"] < 0.1
    assert asym["radiation_damping"] > 0
    assert db.attrs["lid_panels"] > 0 and db.attrs["capytaine_version"]


def test_the_cache_returns_the_same_database_without_solving(box_db, monkeypatch):
    db, nodes, faces, cache = box_db
    files = list(cache.iterdir())
    assert [p.suffix for p in files] == [".nc"]
    monkeypatch.setattr(bem, "_run_capytaine", lambda *a, **k: pytest.fail("solved again"))
    again = bem.solve(nodes, faces, OMEGA, HEADING, mass=RHO * L * B * T, cog=[0.0, 0.0, -1.0],
                      cache_dir=cache, fit=False, name="box")
    np.testing.assert_array_equal(again.excitation, db.excitation)
    np.testing.assert_array_equal(again.added_mass_inf, db.added_mass_inf)
    k1 = bem.cache_key(nodes, faces, {"omega": OMEGA})
    assert k1 != bem.cache_key(nodes, faces, {"omega": OMEGA[:2]})
    assert k1 != bem.cache_key(nodes * 1.001, faces, {"omega": OMEGA})


def test_a_symmetric_mesh_is_solved_as_one_to_the_same_tables(monkeypatch):
    """A mesh that is its own mirror image in xOz (the box, 2 panels across) is solved as
    Capytaine's ReflectionSymmetricMesh (attrs["symmetry"]); without a lid the same mesh solved
    whole (the symmetry search disabled) gives the same A, B, X to 1e-6 of each table's largest
    entry (the same linear system, reordered).  With a lid (the section lid) the symmetric mesh's
    is its half-section's, mirrored (so its panels differ from the whole mesh's lid, the whole
    section's), ``lid_depth`` m down (attrs["lid_z"]).  A mesh with a row of panels on y = 0 is
    not split."""
    pytest.importorskip("capytaine")
    nodes, faces = bem.box_mesh(L, B, T, 4, 2, 1)
    assert len(bem._half_faces(nodes, faces)) == len(faces) // 2
    assert bem._half_faces(*bem.box_mesh(L, B, T, 4, 3, 1)) is None
    args = dict(omega=[0.8, 1.2], heading=[0.0, math.pi / 3], mass=RHO * L * B * T, cog=[0.0, 0.0, -1.0],
                cache_dir=False, fit=False)
    lidded = bem.solve(nodes, faces, lid_depth=0.4, **args)
    assert lidded.attrs["symmetry"].startswith("xOz") and lidded.attrs["lid_z"] == -0.4
    assert lidded.attrs["lid_panels"] > 0 and lidded.attrs["lid_panels"] % 2 == 0
    sym = bem.solve(nodes, faces, lid=False, **args)
    monkeypatch.setattr(bem, "_half_faces", lambda *a: None)
    whole = bem.solve(nodes, faces, lid=False, **args)
    assert sym.attrs["symmetry"].startswith("xOz") and whole.attrs["symmetry"] == "none"
    whole_lid = bem.solve(nodes, faces, lid_depth=0.4, **args).attrs
    assert whole_lid["symmetry"] == "none" and whole_lid["lid_kind"] == "section" and whole_lid["lid_panels"] > 0
    for k in ("added_mass", "radiation_damping", "added_mass_inf", "excitation"):
        a, b = getattr(sym, k), getattr(whole, k)
        assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max(), k


@pytest.mark.parametrize("kw, words", [({"omega": [0.5]}, "omega"), ({"heading": [0.0, 2 * math.pi]}, "heading"),
                                       ({"mass": 0.0}, "mass"), ({"depth": -1.0}, "depth"),
                                       ({"lid_depth": T}, "lid_depth"), ({"lid_depth": 0.0}, "lid_depth"),
                                       ({"lid_kind": "staircase"}, "lid_kind")])
def test_solve_refuses_bad_settings(kw, words):
    nodes, faces = bem.box_mesh(L, B, T, 2, 1, 1)
    args = dict(omega=OMEGA, heading=HEADING, mass=1.0, cog=[0, 0, 0], cache_dir=False, fit=False)
    args.update(kw)
    with pytest.raises(ValueError, match=words):
        bem.solve(nodes, faces, **args)


def test_subdivide_keeps_the_surface_and_bounds_the_panels():
    nodes, faces = bem.hull_mesh()
    fine_n, fine_f = bem.subdivide(nodes, faces, 3.0)
    edges = [np.linalg.norm(fine_n[f[(k + 1) % len(f)]] - fine_n[f[k]]) for f in fine_f for k in range(len(f))]
    assert max(edges) <= 3.0 + 1e-9 and len(fine_f) > 2 * len(faces)
    # bilinear splitting keeps each (non-planar) quad's projected area exactly; the centre of
    # flotation, from face centroids (node averages), to the centroid rule's error (1e-3)
    (a1, x1, *_), (a0, x0, *_) = bem.waterplane(fine_n, fine_f), bem.waterplane(nodes, faces)
    assert a1 == pytest.approx(a0, rel=1e-12) and x1 == pytest.approx(x0, rel=1e-3)
    with pytest.raises(ValueError, match="max_panel"):
        bem.subdivide(nodes, faces, 0.0)


def _cylinder(R, T, nt, nz, nr):
    """A vertical circular cylinder of radius R and draft T (m), osom's frame (z down, normals
    out): nt panels around, nz down the side, nr rings on the bottom (the centre's triangles)."""
    nodes, faces = [], []
    node = bem._node_index(nodes)
    th = np.linspace(0.0, 2 * np.pi, nt + 1)

    def P(r, t, z):
        return np.array([r * math.cos(t), r * math.sin(t), z])
    for i in range(nt):
        for j in range(nz):
            z0, z1 = T * j / nz, T * (j + 1) / nz
            faces.append([node(P(R, th[i], z0)), node(P(R, th[i + 1], z0)), node(P(R, th[i + 1], z1)),
                          node(P(R, th[i], z1))])
        for j in range(nr):
            r0, r1 = R * (nr - j) / nr, R * (nr - j - 1) / nr
            q = [node(P(r0, th[i], T)), node(P(r0, th[i + 1], T)), node(P(r1, th[i + 1], T)), node(P(r1, th[i], T))]
            faces.append([a for k, a in enumerate(q) if a != q[k - 1]])
    return np.array(nodes), faces


def _section_area(nodes, faces, z):
    """The area of the wetted surface's section at depth z by the divergence theorem, apart
    from osom.hydro.bem's section: the faces clipped to their part below z (Sutherland-Hodgman
    on one plane) close, with the section, a volume, so sum n_z dS over them is the section's
    area (projected area vectors, exact for any planar polygon)."""
    total = 0.0
    for f in faces:
        p = np.asarray(nodes, float)[f]
        keep = []
        for k in range(len(p)):
            a, b = p[k], p[(k + 1) % len(p)]
            if a[2] >= z:
                keep.append(a)
            if (a[2] >= z) != (b[2] >= z):
                keep.append(a + (z - a[2]) / (b[2] - a[2]) * (b - a))
        if len(keep) >= 3:
            q = np.array(keep)
            total += 0.5 * np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1])
    return total


def test_the_section_lid_covers_the_section_with_no_gap_and_no_panel_outside():
    """osom's lid (section_lid) on osom's 1.2 m-panel hull (its starboard half, as solve() gives
    it on the symmetric mesh) 0.3 m down, and on a 24-sided cylinder:

    * its area is the section's: the hull's against the section's area by the divergence theorem
      on the faces clipped below the lid (_section_area, computed apart from the lid's loops),
      to 1e-9 (both exact for planar polygons: rounding only); the cylinder's against the
      24-gon's (12 R^2 sin(2 pi / 24)) to 1e-12.  Capytaine's generate_lid covered 92.4 % of
      this hull's section (benchmarks/RESULTS.md, issue 17);
    * every panel's centroid inside the section (the half's loop, closed along y = 0), its
      nodes at the lid's depth: with the areas equal, no gap along the hull and no panel outside;
    * every normal +z in osom's frame (down, away from the free surface; -z in Capytaine's, the
      direction Capytaine turns a lid's normals to);
    * panels about the hull's: no edge longer than 1.5x the median longest edge of the cut
      faces (a strip's cell is at most that wide and high; its slanted sides the section's)."""
    nodes, faces = bem.hull_mesh(max_panel=1.2)
    half = bem._half_faces(nodes, faces)
    d = 0.3
    ln, lf = bem.section_lid(nodes, half, d)
    av, cen = bem._face_vectors(ln, lf)
    section = _section_area(nodes, half, d)
    assert 900 < section < 1100 and av[:, 2].sum() == pytest.approx(section, rel=1e-9)
    (loop,) = bem._section_loops(nodes, half, d)
    assert bem.polygon_area([loop]) == pytest.approx(section, rel=1e-9)
    assert np.all(np.abs(loop[[0, -1], 1]) < 1e-9)           # the half's chain ends on y = 0
    assert all(bem._in_loop(c[:2], loop) for c in cen) and np.all(ln[:, 2] == d)
    assert np.all(av[:, 2] > 0) and np.abs(av[:, :2]).max() < 1e-9 * np.abs(av[:, 2]).max()
    cut = [max(np.linalg.norm(nodes[f[(k + 1) % len(f)]] - nodes[f[k]]) for k in range(len(f)))
           for f in half if np.any(nodes[f, 2] >= d) and np.any(nodes[f, 2] < d)]
    edges = [np.linalg.norm(ln[f[(k + 1) % len(f)]] - ln[f[k]]) for f in lf for k in range(len(f))]
    assert max(edges) <= 1.5 * np.median(cut)
    cn, cf = _cylinder(1.0, 1.0, 24, 4, 3)
    ln, lf = bem.section_lid(cn, cf, 0.3)
    av, cen = bem._face_vectors(ln, lf)
    assert av[:, 2].sum() == pytest.approx(12 * math.sin(2 * math.pi / 24), rel=1e-12)
    assert np.all(np.hypot(cen[:, 0], cen[:, 1]) < 1.0) and np.all(av[:, 2] > 0)
    n0, f0 = bem.section_lid(cn, cf, 2.0)              # below the keel: no lid
    assert f0 == [] and n0.shape == (0, 3)
    with pytest.raises(ValueError, match="panel"):
        bem.section_lid(cn, cf, 0.3, panel=0.0)


def test_the_section_lid_removes_the_cylinders_irregular_frequency():
    """A vertical cylinder, radius and draft 1 m (168 panels, xOz-symmetric: solved as half), in
    heave: its first irregular frequency is the interior Dirichlet problem's lowest axisymmetric
    mode, J0(k R) = 0 (k = 2.405 / R) with w^2 = g k coth(k T): 4.90 rad/s (e.g. Newman's Marine
    Hydrodynamics; the box's in scripts/make_hydro_db.py likewise).  Heave damping above its peak
    falls monotonically with the frequency and stays positive.  Without a lid the solution
    shows the irregular frequency (B33 not monotone over 4.0-6.0 rad/s: the test can see it);
    with osom's section lid 0.3 m down B33 is positive and strictly decreasing over the same
    frequencies, the spike gone.  (Capytaine's grid lid, solve()'s before the section lid, removes
    the spike too but left B33 < 0 at 5.6 and 6.0 rad/s on this mesh, -38 and -3.6 kg/s:
    benchmarks/RESULTS.md, issue 17.)"""
    pytest.importorskip("capytaine")
    nodes, faces = _cylinder(1.0, 1.0, 24, 4, 3)
    k = 2.4048
    w_irr = math.sqrt(G * k / math.tanh(k))
    omega = np.array([4.0, 4.4, 4.7, 4.8, 4.85, w_irr, 4.95, 5.0, 5.2, 5.6, 6.0])
    args = dict(mass=RHO * math.pi, cog=[0.0, 0.0, 0.0], cache_dir=False, fit=False)
    bare = bem.solve(nodes, faces, omega, [0.0], lid=False, **args).radiation_damping[:, 2, 2]
    assert np.any(np.diff(bare) >= 0) or np.any(bare <= 0)
    db = bem.solve(nodes, faces, omega, [0.0], lid_depth=0.3, **args)
    assert db.attrs["lid_kind"] == "section" and db.attrs["lid_panels"] > 0
    assert db.attrs["symmetry"].startswith("xOz")
    b33 = db.radiation_damping[:, 2, 2]
    assert np.all(b33 > 0) and np.all(np.diff(b33) < 0), b33


def test_the_section_lid_removes_the_box_barges_irregular_frequencies():
    """The box barge's 2.5 m-panel mesh (100 x 20 x 5 m, 512 panels, bem.box_mesh(..., 40, 8, 2); the
    shipped table's until it moved to 1.25 m panels, scripts/make_hydro_db.py) at
    solve()'s default lid depth (Capytaine's lowest_lid_position for the top frequency, 1.80 m
    down): its first irregular frequencies, the interior Dirichlet modes w^2 = g k coth(k T) with
    k = pi n / 20 m, are 1.53, 1.83 and 2.17 rad/s (scripts/make_hydro_db.py).  Heave damping
    above its peak falls monotonically: with osom's section lid B33 is positive and strictly
    decreasing at 9 frequencies 1.3-2.25 rad/s through all three.  (Capytaine's grid lid, solve()'s before the
    section lid, at the same depth: B33 -43.9e6 kg/s at 2.0 rad/s, < 0 at 2.1 and 2.25; without a
    lid B33 < 0 at 2.1-2.25 rad/s and 0.15e6 at 1.53: benchmarks/RESULTS.md, issue 17.)  Roll's
    damping is still negative at 2.17-2.25 rad/s with the section lid on this mesh: solve() warns
    of it (test_solve_warns_of_negative_damping_and_the_cache_keeps_saying_it)."""
    pytest.importorskip("capytaine")
    nodes, faces = bem.box_mesh(100.0, 20.0, 5.0, 40, 8, 2)
    omega = np.array([1.3, 1.53, 1.75, 1.83, 1.9, 2.0, 2.1, 2.17, 2.25])
    db = bem.solve(nodes, faces, omega, [0.0], mass=RHO * 100.0 * 20.0 * 5.0, cog=[0.0, 0.0, 0.0],
                   cache_dir=False, fit=False)
    assert db.attrs["lid_kind"] == "section"
    b33 = db.radiation_damping[:, 2, 2]
    assert np.all(b33 > 0) and np.all(np.diff(b33) < 0), b33
    assert list(db.attrs["negative_damping"]) == ["Roll"]


def test_negative_damping_names_the_modes_and_frequencies():
    """A passive body has B_ii(w) >= 0: bem.negative_damping reports each mode whose damping
    falls below -0.1 % of its peak (where and how far), and nothing for the solver's rounding."""
    omega = np.linspace(0.5, 3.0, 6)
    B = np.zeros((6, 6, 6))
    B[:, 2, 2] = [5.0, 4.0, 3.0, -0.5, -1.0, 2.0]          # heave dips to -20 % of its 5.0 peak
    B[:, 3, 3] = [1.0, 1.0, -0.0009, 1.0, 1.0, 1.0]        # roll -0.09 %: rounding, not reported
    B[:, 0, 1] = -9.0                                       # a coupling may be negative
    got = bem.negative_damping(omega, B)
    assert list(got) == ["Heave"]
    assert got["Heave"]["omega"] == [2.0, 2.5] and got["Heave"]["min"] == pytest.approx(-0.2)
    B[:, 2, 2] = np.abs(B[:, 2, 2])
    assert bem.negative_damping(omega, B) == {}


def test_solve_warns_of_negative_damping_and_the_cache_keeps_saying_it(tmp_path, monkeypatch):
    """The box barge's coarse mesh (2.5 m panels) at 2.8 rad/s, above what it resolves and past
    irregular frequencies the lid does not remove: heave, roll and pitch damping come out < 0
    (measured: -100 % of each mode's peak, i.e. its largest value is the negative one).  solve()
    says so in a UserWarning naming the modes, records it in attrs['negative_damping'], and says it
    again when the same tables come from its cache; it returned them silently before."""
    pytest.importorskip("capytaine")
    nodes, faces = bem.box_mesh(100.0, 20.0, 5.0, 40, 8, 2)
    args = dict(mass=RHO * 100.0 * 20.0 * 5.0, cog=[0.0, 0.0, 0.0], cache_dir=tmp_path, fit=False)
    with pytest.warns(UserWarning, match=r"negative radiation damping \(Heave .*Roll .*Pitch"):
        db = bem.solve(nodes, faces, np.array([2.0, 2.8]), [0.0], **args)
    neg = db.attrs["negative_damping"]
    assert set(neg) == {"Heave", "Roll", "Pitch"} and all(v["omega"] == [2.8, 2.8] for v in neg.values())
    monkeypatch.setattr(bem, "_run_capytaine", lambda *a, **k: pytest.fail("solved again"))
    with pytest.warns(UserWarning, match="negative radiation damping"):
        again = bem.solve(nodes, faces, np.array([2.0, 2.8]), [0.0], **args)
    assert again.attrs["negative_damping"] == neg
