"""The shipped hydrodynamic databases (osom/data/hydro/*.nc, made by scripts/make_hydro_db.py
with Capytaine): their physics, checked without Capytaine, and their radiation fits."""
import math
from pathlib import Path

import numpy as np
import pytest

import osom
from osom.hydro import VesselHydro
from osom.hydro import bem
from osom.hydro.retardation import kernel_frequency, kramers_kronig_residual, retardation_numerical
from osom.vessel_hydro import RAD_MAX

DATA = Path(osom.__file__).parent / "data" / "hydro"
NAMES = ["supply_vessel", "box_barge"]
#: the tail exponents over which the heave tables' causality is judged
HEAVE_TAIL_P = (2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0)


@pytest.fixture(scope="module", params=NAMES)
def shipped(request):
    return request.param, VesselHydro.from_netcdf(DATA / f"{request.param}.nc")


def _mesh(name, db):
    if name == "supply_vessel":
        return bem.hull_mesh(osom.cases.osom_vessel(), max_panel=db.attrs["max_panel"])   # the file's mesh
    box = db.attrs["box"]
    return bem.box_mesh(box["length"], box["beam"], box["draft"], *box["panels"])


def test_the_files_are_small_and_say_where_they_come_from():
    """Both files together under 1 MB, each naming its source, command and fit; the mesh each
    names is the one solved (the hull 3998 panels of 1.2 m, the box barge 2048 of 1.25 m, its lid
    osom's section lid 0.5 m below the waterline: scripts/make_hydro_db.py's BOX, BOX_LID_*)."""
    files = sorted(DATA.glob("*.nc"))
    assert [f.stem for f in files] == sorted(NAMES)
    assert sum(f.stat().st_size for f in files) < 1_000_000
    for f in files:
        a = VesselHydro.from_netcdf(f).attrs
        assert a["source"] == "capytaine" and a["capytaine_version"] and a["panels"] > 100
        assert "make_hydro_db.py" in a["command"] and a["radiation_fit"]["method"].startswith("vector fitting")
        assert a["mass"] > 0 and len(a["cog"]) == 3
    hull = VesselHydro.from_netcdf(DATA / "supply_vessel.nc").attrs       # the mesh it names is the one solved
    assert len(bem.hull_mesh(osom.cases.osom_vessel(), max_panel=hull["max_panel"])[1]) == hull["panels"] == 3998
    box = VesselHydro.from_netcdf(DATA / "box_barge.nc")                 # 1.25 m panels, osom's section lid 0.5 m down
    assert len(_mesh("box_barge", box)[1]) == box.attrs["panels"] == 2048
    assert box.attrs["lid_kind"] == "section" and box.attrs["lid_z"] == pytest.approx(-0.5)


def test_tables_cover_the_stated_frequencies_and_headings(shipped):
    """The hull: 46 frequencies 0.1..3.2 rad/s; the box: 45 on 0.1..2.08 rad/s (through its first
    irregular frequencies, 1.53 and 1.83 rad/s, which its section lid removes: B_ii >= 0 below);
    both: headings every 30 deg over the full circle."""
    name, db = shipped
    top, n = (3.2, 46) if name == "supply_vessel" else (2.08, 45)
    assert db.omega[0] == pytest.approx(0.1) and db.omega[-1] == pytest.approx(top) and len(db.omega) == n
    np.testing.assert_allclose(np.degrees(db.heading), np.arange(-180, 180, 30), atol=1e-9)


def test_added_mass_and_damping_are_symmetric_and_damping_dissipates(shipped):
    """A and B symmetric (symmetrised; the asymmetry Capytaine left, a discretisation error,
    is recorded and below 10 % of the diagonal's scale for A), B_ii >= 0 at every frequency
    (a body cannot gain energy by radiating waves)."""
    _, db = shipped
    for M in (*db.added_mass, *db.radiation_damping, db.added_mass_inf):
        np.testing.assert_array_equal(M, M.T)
    assert db.attrs["asymmetry"]["added_mass"] < 0.1
    assert np.all(np.diagonal(db.radiation_damping, axis1=1, axis2=2) >= 0)


def test_added_mass_approaches_its_infinite_frequency_limit(shipped):
    """|A_ii(w) - A_ii(inf)| at the highest frequency is below its value at the lowest, for
    every mode (A(w) -> A_inf as w -> inf)."""
    _, db = shipped
    d = np.abs(np.diagonal(db.added_mass - db.added_mass_inf, axis1=1, axis2=2))
    assert np.all(d[-1] < d[0]), (d[0], d[-1])


def test_heave_stiffness_is_rho_g_awp_of_the_mesh(shipped):
    """C33 = rho g A_wp, A_wp the projected area of the mesh (osom.hydro.bem.waterplane): to
    0.1 % (Capytaine integrates the waterplane with one point per face of the non-planar
    quads, waterplane() their exact projection)."""
    name, db = shipped
    nodes, faces = _mesh(name, db)
    awp = bem.waterplane(nodes, faces)[0]
    assert db.hydrostatic_stiffness[2, 2] == pytest.approx(db.rho * db.g * awp, rel=1e-3)


def test_the_hull_restoring_is_the_vessels_gm():
    """The shipped hull's roll and pitch stiffness are the Table 3.1 vessel's: C44 = rho g V
    GM_t and C55 = rho g V GM_l (rho V = the vessel's mass; GM_t 3 m, GM_l 400 m) within 1 %.
    C44 comes from the hull's KG (the CoG the database records, from GM_t): recomputed here
    from the mesh, rho g (I_xx - V z_b) + m g z_g (osom.hydro.bem.hull_hydrostatics), it is
    the database's (1e-9 measured; 1 % asserted, a regenerated file may come from another
    quadrature); the hull's own C55 at that KG (GM_l 660 m, BM_l 651 m) is recorded beside
    the vessel's: one KG cannot give both of Table 3.1's GM_t and GM_l to this hull."""
    db = VesselHydro.from_netcdf(DATA / "supply_vessel.nc")
    case = osom.cases.osom_vessel()
    mp = bem.vessel_mass_properties(case)
    mg = mp["mass"] * db.g
    C = db.hydrostatic_stiffness
    assert C[3, 3] == pytest.approx(mg * mp["gm_t"], rel=0.01)
    assert C[4, 4] == pytest.approx(mg * mp["gm_l"], rel=0.01)
    nodes, faces = _mesh("supply_vessel", db)
    h = bem.hull_hydrostatics(nodes, faces)
    z_g = db.attrs["cog"][2]
    assert db.attrs["mass"] == mp["mass"]
    assert db.rho * db.g * (h["i_xx"] - h["volume"] * h["z_b"]) + mg * z_g == pytest.approx(C[3, 3], rel=0.01)
    assert db.attrs["C55_mesh"] > 1.5 * C[4, 4]


def test_heave_excitation_follows_the_elevation_in_long_waves(shipped):
    """At 0.1 rad/s (waves 6 km long) the heave force per metre of amplitude is real and
    negative (upward, in phase with the crest) in osom's z-down axes, at every heading:
    X3 ~ -(rho g A_wp - w^2 (rho V + A33)) (Froude-Krylov with the displaced water's
    acceleration, plus diffraction's -w^2 A33), within 1 % of rho g A_wp."""
    name, db = shipped
    nodes, faces = _mesh(name, db)
    awp, _, _, vol = bem.waterplane(nodes, faces)
    w = db.omega[0]
    ref = -(db.rho * db.g * awp - w**2 * (db.rho * vol + db.added_mass[0, 2, 2]))
    X3 = db.excitation[:, 0, 2]
    assert np.all(np.abs(X3 - ref) <= 0.01 * db.rho * db.g * awp), X3 / ref


def _box_fk(db, k):
    """The closed-form bottom-pressure Froude-Krylov heave force and pitch moment of the box
    (osom's frame, exp(+i w t), waves along +x, heading 0): p = rho g e^{-kT} e^{-ikx} on the
    bottom z = T; X3 = -int p dA = -rho g e^{-kT} B 2 sin(ka) / k; X5 = int x p dA = rho g
    e^{-kT} B (-2i) (sin(ka) / k^2 - a cos(ka) / k), a = L / 2."""
    b = db.attrs["box"]
    L, B, T = b["length"], b["beam"], b["draft"]
    a = L / 2
    c = db.rho * db.g * np.exp(-k * T) * B
    return -c * 2 * np.sin(k * a) / k, c * (-2j) * (np.sin(k * a) / k**2 - a * np.cos(k * a) / k)


def test_box_barge_excitation_approaches_the_bottom_pressure_froude_krylov_loads():
    """The thesis model's loads (Froude-Krylov pressure on the bottom only) against the BEM's
    (Froude-Krylov on the whole hull plus diffraction), 100 x 20 x 5 m box, following sea.

    Heave: the sides are vertical, so the bottom carries the whole Froude-Krylov heave force;
    the difference is diffraction, which in long waves is the added-mass force of the water's
    vertical acceleration, X3_diff ~ +w^2 A33 e^{-kT} sinc (a fraction w^2 A33 / (rho g L B) of
    X3_FK): X3 / X3_FK = 1 - w^2 A33 / (rho g L B) within 1 % where k L <= 0.3 (the two lowest
    frequencies, 0.1 and 0.14 rad/s, waves 3-6 km long; the approximation's error grows as
    (kL)^2), and X3 -> X3_FK as w -> 0.
    Pitch: the same, plus the end faces' horizontal pressure (a moment arm T/2 on a force
    ~k T/L of the bottom's): X5 / X5_FK = 1 - w^2 A55 / C55_wp within 3 %, C55_wp = rho g B L^3
    / 12 the waterplane's pitch stiffness."""
    db = VesselHydro.from_netcdf(DATA / "box_barge.nc")
    b = db.attrs["box"]
    L, B = b["length"], b["beam"]
    i0 = int(np.argmin(np.abs(db.heading)))
    for n in range(len(db.omega)):
        w = db.omega[n]
        k = w**2 / db.g
        if k * L > 0.3:
            break
        X3fk, X5fk = _box_fk(db, k)
        r3 = db.excitation[i0, n, 2] / X3fk
        r5 = db.excitation[i0, n, 4] / X5fk
        assert abs(r3 - (1 - w**2 * db.added_mass[n, 2, 2] / (db.rho * db.g * L * B))) < 0.01, (w, r3)
        assert abs(r5 - (1 - w**2 * db.added_mass[n, 4, 4] / (db.rho * db.g * B * L**3 / 12))) < 0.03, (w, r5)


def test_the_radiation_fit_is_stable_and_passive(shipped):
    """Every eigenvalue of rad_A in the open left half-plane; Re K_ii(jw) >= 0 on 0..25 rad/s
    (the fit's report); the state-space model reproduces the report's fitted K(jw)."""
    _, db = shipped
    assert db.nr > 0 and np.max(np.linalg.eigvals(db.rad_A).real) < 0
    rep = db.attrs["radiation_fit"]
    assert rep["passivity"]["min_re_diag_rel"] >= -1e-9
    assert all(p["passive"] for k, p in rep["pairs"].items() if k[0] == k[1])


def test_the_shipped_fits_run_in_the_c_model(shipped):
    """Each shipped fit has at most RAD_MAX = 160 radiation states (OSOM_RAD_MAX, csrc/marine/hydro_db.h;
    the hull's first fit had 228 and the C model refused it) and drives a 2 s vessel_in_waves
    run with hydro="bem" (finite motion)."""
    name, db = shipped
    assert 0 < db.nr <= RAD_MAX
    res = osom.Simulator(osom.cases.vessel_in_waves(hydro="bem", hydro_db=db, t_end=2.0)).run()
    assert res.t[-1] == pytest.approx(2.0) and np.all(np.isfinite(res["vessel.D"])) and np.all(np.isfinite(res["vessel.phi"]))


def test_the_hulls_heave_tables_are_kramers_kronig_consistent():
    """A33(w) and B33(w) of the shipped hull are one causal kernel's to 2 % of its peak
    (kramers_kronig_residual) for a power-law continuation of B33 above the table's top with an
    exponent p of 2 .. 8: the smallest residual over p in HEAVE_TAIL_P.  Above its top a table says
    nothing of B(w); p >= 2 is the decay of a kernel continuous at t = 0+ (tail_exponent's floor).
    At one p the verdict is the continuation's as much as the table's: on these 1.2 m tables the
    residual is 2.13 / 1.80 / 1.53 / 1.28 / 1.14 / 1.74 % at p = 2 / 2.5 / 3 / 4 / 5 / 6 (2.03 % at the
    fit's 2.14, the last 4 samples' slope), and 1.0 m panels, which move B33 by 0.38 % of its
    peak, give 3.40 % at their slope (benchmarks/RESULTS.md 4h, 4k).  Tables that are not causal
    fail at every p: the 3 m tables solved with the lid at half the draft (0.7 m above this 1.39
    m-draft hull's bottom; A33 falling towards the table's top) 26.3 % at best (35.3 % at their
    slope); here, a bump of 3 % of the peak added to w A33(w) about 1.5 rad/s (B33 unchanged)
    2.39 % at best (measured; a 2 % bump reads 1.76 %, which the smallest over p lets through)."""
    db = VesselHydro.from_netcdf(DATA / "supply_vessel.nc")
    w, A, B = db.omega, db.added_mass[:, 2, 2], db.radiation_damping[:, 2, 2]
    r = min(kramers_kronig_residual(w, A, B, p) for p in HEAVE_TAIL_P)
    assert r < 0.02, r
    peak = float(np.abs(kernel_frequency(w, db.added_mass, db.radiation_damping, db.added_mass_inf)[:, 2, 2]).max())
    bump = A + 0.03 * peak / w * np.exp(-((w - 1.5) / 0.3) ** 2)
    assert min(kramers_kronig_residual(w, bump, B, p) for p in HEAVE_TAIL_P) > 0.02




def test_the_box_barges_tables_are_kramers_kronig_consistent():
    """Every fitted pair of the shipped box barge: A_ij(w) and B_ij(w) are one causal kernel's to
    2 % of the pair's peak (kramers_kronig_residual with the fit's tail exponent; 0.5-1.6 % measured
    on the 1.25 m panels to 2.08 rad/s with the section lid 0.5 m down).  The lid's depth decides
    it: at solve()'s default for this top (2.14 m down) heave's and pitch's residuals were 12.0 and
    11.2 %; the 512-panel table to 1.4 rad/s with Capytaine's grid lid left sway-roll's at 19.1 %
    (benchmarks/RESULTS.md 4i, issue 17)."""
    db = VesselHydro.from_netcdf(DATA / "box_barge.nc")
    for key, v in db.attrs["radiation_fit"]["pairs"].items():
        i, j = int(key[0]) - 1, int(key[1]) - 1
        r = kramers_kronig_residual(db.omega, db.added_mass[:, i, j], db.radiation_damping[:, i, j], v["tail_exponent"])
        assert r < 0.02, (key, r)


def _fit_errors(db):
    """(frequency-domain, time-domain) error per fitted pair, recomputed from rad_A/B/C:
    max |K_fit(jw) - K(jw)| / max |K| over the database's frequencies, and max |K_fit(t) -
    K_num(t)| / max |K_num| on 0..2 pi / w_min against the numerical transform of B with the
    power-law tail the fit states per pair (attrs["radiation_fit"]["pairs"][..]["tail_exponent"])."""
    K = kernel_frequency(db.omega, db.added_mass, db.radiation_damping, db.added_mass_inf)
    n = db.nr
    Kfit = np.stack([db.rad_C @ np.linalg.solve(1j * w * np.eye(n) - db.rad_A, db.rad_B) for w in db.omega])
    t = np.linspace(0.0, 2 * math.pi / db.omega[0], 200)
    from scipy.linalg import expm
    dt = t[1] - t[0]
    Y, Ed = db.rad_B, expm(db.rad_A * dt)           # Y = exp(rad_A t) rad_B
    Kt = []
    for _ in t:
        Kt.append(db.rad_C @ Y)
        Y = Ed @ Y
    Kt = np.array(Kt)
    pairs = db.attrs["radiation_fit"]["pairs"]
    p = np.full((6, 6), 2.0)
    for key, v in pairs.items():
        i, j = int(key[0]) - 1, int(key[1]) - 1
        p[i, j] = p[j, i] = v["tail_exponent"]
    Knum = retardation_numerical(t, db.omega, db.radiation_damping, tail_exponent=p)
    out = {}
    for key in pairs:
        i, j = int(key[0]) - 1, int(key[1]) - 1
        out[key] = (float(np.abs(Kfit[:, i, j] - K[:, i, j]).max() / np.abs(K[:, i, j]).max()),
                    float(np.abs(Kt[:, i, j] - Knum[:, i, j]).max() / np.abs(Knum[:, i, j]).max()))
    return out


#: per shipped database, the pairs its fit models (the rest below 2 % of the diagonals' scale, left out)
FITTED = {"supply_vessel": ["11", "13", "15", "22", "24", "26", "33", "35", "44", "46", "55", "66"],
          "box_barge": ["11", "15", "22", "24", "33", "44", "55", "66"]}
_HOW = ("the fit of scripts/make_hydro_db.py: B(w) continued by a power-law tail in both the fit and the "
        "transform, A_inf identified with the memory")
#: the pairs not yet within 2 % (a strict xfail each, with its measured errors): none since the 1.2 m hull
#: tables and the 1.25 m box tables (benchmarks/RESULTS.md 4i, 4k); kept for a regenerated file that loses one
MISSING = {}


_ERRORS = {}


def _shipped_fit_errors(name):
    if name not in _ERRORS:
        db = VesselHydro.from_netcdf(DATA / f"{name}.nc")
        assert sorted(db.attrs["radiation_fit"]["pairs"]) == FITTED[name]
        _ERRORS[name] = db.attrs["radiation_fit"]["pairs"], _fit_errors(db)
    return _ERRORS[name]


@pytest.mark.parametrize("name, pair", [
    pytest.param(n, k, marks=pytest.mark.xfail(strict=True, reason=f"not reached ({_HOW}): {MISSING[n, k]}"))
    if (n, k) in MISSING else (n, k) for n in NAMES for k in FITTED[n]])
def test_the_radiation_fit_matches_the_database_within_two_percent(name, pair):
    """The issue's first show item, per fitted pair: the fitted K(jw) within 2 % (of its peak)
    of the database's, and the fit's K(t) within 2 % of the numerical transform's peak (the
    errors recomputed from the state-space model, the frequency error equal to the fit's report).
    On the hull's 1.2 m-panel tables to 3.2 rad/s all 12 pairs pass (surge-heave at order 18,
    1.997 / 1.84 %; 10 of 12 on the 1.5 m tables to 3.0 rad/s, 5 of 12 on the 3 m tables to 2.5
    rad/s; benchmarks/RESULTS.md 4d, 4f, 4k, issue 17); the box's 8 of 8 on 1.25 m panels to 2.08
    rad/s with the section lid 0.5 m down (5 of 8 on the 2.5 m panels to 1.4 rad/s with Capytaine's
    grid lid: surge-pitch, sway and sway-roll missed; RESULTS.md 4i)."""
    rep, err = _shipped_fit_errors(name)
    ef, et = err[pair]
    assert ef <= 0.02 and et <= 0.02, f"pair {pair} beyond 2 % (frequency, time): {ef:.4f}, {et:.4f}"


@pytest.mark.parametrize("name", NAMES)
def test_the_fits_reported_errors_are_the_state_space_models(name):
    """The shipped database's fitted pairs are FITTED's, and each pair's frequency error in
    its fit report equals the one recomputed from its state-space model (to 1e-6), the
    strict xfails' pairs included (outside them, so a broken recomputation or a changed set
    of pairs cannot pass as an expected failure)."""
    rep, err = _shipped_fit_errors(name)
    for pair in FITTED[name]:
        assert err[pair][0] == pytest.approx(rep[pair]["error_freq"], rel=1e-6, abs=1e-9), pair


def _refit_below(db, top):
    """The database cut at ``top`` (rad/s) and fitted again with the settings its file states."""
    from dataclasses import replace
    n = int(np.sum(db.omega <= top + 1e-9))
    cut = replace(db, omega=db.omega[:n], added_mass=db.added_mass[:n], radiation_damping=db.radiation_damping[:n],
                  excitation=db.excitation[:, :n], rad_A=None, rad_B=None, rad_C=None)
    keys = ("tol", "max_order", "negligible", "tail", "tol_time", "settle", "tail_weight", "estimate_a_inf",
            "max_order_coupling")
    rep = db.attrs["radiation_fit"]
    return cut.with_radiation_fit(**{k: rep[k] for k in keys})


@pytest.mark.parametrize("top", [1.99, 2.035])
def test_the_box_barges_fit_holds_on_its_table_cut_below_the_top(top):
    """The 2 % fit is no accident of the table's last frequency: the box's tables cut one and two
    frequencies below 2.08 rad/s and fitted again with the file's settings keep all 8 pairs within
    2 % in frequency and time (with the passivity step before the quadratic programme 7 of 8 at
    both: pitch 2.16 / 0.87 % and 9.64 / 6.51 %; on the 2.8 rad/s tables the box was solved to,
    8 of 8 at every top from 1.99 to 2.35 rad/s, benchmarks/RESULTS.md 4l)."""
    db = VesselHydro.from_netcdf(DATA / "box_barge.nc")
    fit = _refit_below(db, top)
    assert fit.omega[-1] == pytest.approx(top, abs=1e-3)
    err = _fit_errors(fit)
    assert sorted(err) == FITTED["box_barge"]
    bad = {k: (round(100 * ef, 2), round(100 * et, 2)) for k, (ef, et) in err.items() if ef > 0.02 or et > 0.02}
    assert not bad, f"pairs beyond 2 % (frequency, time %) at top {top}: {bad}"
    assert fit.attrs["radiation_fit"]["passivity"]["min_re_diag_rel"] >= -1e-9
