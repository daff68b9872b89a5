"""The BEM vessel model (issue 17, C half): ``hydro = "bem"``, the Cummins equation in C.

Checked against closed forms on the synthetic database of tests/bem_synthetic.py (no BEM
solver needed): the database path and its errors; the excitation against the panel model's
Froude-Krylov integral (the same pressure, summed by the panels); the radiation force
against the convolution integral of the motion; heave and pitch free-decay periods against
C / (M + A(w_n)) = w_n^2; RAOs against the frequency-domain solution of the same M, A(w),
B(w), C, X; the analytic Jacobian against whole-model differences; the crane operation and a
visualisation case with the bem model; the panel model unchanged.
"""
import dataclasses
import math
import pickle

import numpy as np
import pytest

import bem_synthetic as bs
from osom import Simulator, _core, cases, vessel_hydro
from osom.waves import Sea


def _bem_case(db, sea=None, t_end=10.0, **params):
    case = cases.vessel_in_waves(hydro="bem", hydro_db=db, current=0.0, t_end=t_end)
    case.sea = sea
    case.component("vessel").params.update({"cd_x": 0.0, "cd_y": 0.0, **params})
    return case


def _regular(omega, amp, direction, phase=0.0):
    return Sea.from_components([omega], [amp], [phase], direction)


# ---- 1. the data path ------------------------------------------------------------------------

def _broken(field, value):
    db = bs.database()
    db[field] = value
    return db


BAD = {
    "excitation": (lambda db: db["excitation"][:, :-1], "hydro_db.excitation has shape"),
    "omega": (lambda db: np.where(np.arange(db["omega"].size) == 3, np.nan, db["omega"]), "hydro_db.omega"),
    "omega_order": (lambda db: db["omega"][::-1].copy(), "hydro_db.omega"),
    "heading": (lambda db: db["heading"] + 2 * math.pi, "hydro_db.heading"),
    "heading_half": (lambda db: np.linspace(0.0, math.pi, 12, endpoint=False), "hydro_db.heading leaves a gap of 195"),
    "rad_A": (lambda db: -db["rad_A"], "hydro_db.rad_A is not stable"),
    "rad_B": (lambda db: db["rad_B"][:, :5], "hydro_db.rad_B has shape"),
    "added_mass_inf": (lambda db: db["added_mass_inf"] - 2 * np.diag(np.diag(db["added_mass_inf"])),
                       "hydro_db.added_mass_inf is not positive semi-definite"),
    "hydrostatic_stiffness": (lambda db: np.full((6, 6), np.inf), "hydro_db.hydrostatic_stiffness holds"),
    "drift": (lambda db: np.zeros((3, 3, 6)), "hydro_db.drift has shape"),
    "depth": (lambda db: -1.0, "hydro_db.depth"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_database_names_the_field(name):
    make, msg = BAD[name]
    field = name.split("_order")[0].split("_half")[0]
    db = _broken(field, make(bs.database()))
    with pytest.raises(ValueError, match=msg.replace(".", r"\.")):
        cases.vessel_in_waves(hydro="bem", hydro_db=db, t_end=1.0)


def test_the_c_model_takes_rad_max_memory_states_and_python_refuses_one_more():
    """vessel_hydro.RAD_MAX (160) is the C model's OSOM_RAD_MAX (csrc/marine/hydro_db.h): a
    database with that many memory states (a stable diagonal rad_A, a weak coupling to the six
    velocities) runs 1 s in C with every state in the state vector; one more is refused in Python
    with the field and the limit named (the C model's own guard would say "0 to 160 states")."""
    n = vessel_hydro.RAD_MAX
    db = bs.database()
    rng = np.random.default_rng(0)
    db["rad_A"] = -np.diag(np.linspace(0.2, 5.0, n))
    db["rad_B"] = 1e-3 * rng.standard_normal((n, 6))
    db["rad_C"] = 1e-3 * rng.standard_normal((6, n))
    sim = Simulator(cases.vessel_in_waves(hydro="bem", hydro_db=db, t_end=1.0))
    assert sum(s.startswith("vessel_rad.") for s in sim.state_names) == n
    res = sim.run()
    assert res.t[-1] == pytest.approx(1.0) and np.all(np.isfinite(res["vessel.D"]))
    db["rad_A"] = -np.diag(np.linspace(0.2, 5.0, n + 1))
    db["rad_B"] = 1e-3 * rng.standard_normal((n + 1, 6))
    db["rad_C"] = 1e-3 * rng.standard_normal((6, n + 1))
    with pytest.raises(ValueError, match=rf"hydro_db\.rad_A has {n + 1} states: allowed at most {n}"):
        cases.vessel_in_waves(hydro="bem", hydro_db=db, t_end=1.0)


def test_missing_field_and_model_without_database():
    db = bs.database()
    del db["rad_C"]
    with pytest.raises(ValueError, match=r"hydro_db\.rad_C is missing"):
        cases.vessel_in_waves(hydro="bem", hydro_db=db)
    with pytest.raises(ValueError, match="hydro_db"):
        cases.vessel_in_waves(hydro="bem")                       # no database
    with pytest.raises(ValueError, match="hydro = 'panels'"):
        cases.vessel_in_waves(hydro_db=bs.database())            # a database the panels do not take
    # the C side's own guards: hydro_model = 1 without a database, a wrong state count
    case = cases.vessel_in_waves(hydro="bem", hydro_db=bs.database(), t_end=1.0)
    nodes, comps, fluid, sea, hydro = case.to_core()
    with pytest.raises(ValueError, match=r"hydro_model = 1 \(bem\) needs a hydrodynamic database"):
        _core.Simulator(nodes, comps, fluid, sea, None)
    comps[1][4]["states"] = 5
    with pytest.raises(ValueError, match="states = 5 but the database's rad_A is 6 x 6"):
        _core.Simulator(nodes, comps, fluid, sea, hydro)
    bad = list(hydro)
    bad[5] = np.zeros(35)
    with pytest.raises(ValueError, match=r"hydro_db\.added_mass_inf has 35 numbers"):
        _core.Simulator(nodes, case.to_core()[1], fluid, sea, tuple(bad))


def test_radiation_memory_without_a_database_stops_the_build_by_name():
    """A radiation component with no database (its vessel on the panel model, hydro_model =
    0, so that the vessel's own check passes): the build stops at the radiation memory's
    check_hydro with its message, in osom_model_finalize before the state scales and the
    Jacobian's pattern, so rad_state_scale, rad_state_deps and rad_out_deps, which read the
    database unguarded, never run without one (radiation_type.c)."""
    case = cases.vessel_in_waves(hydro="bem", hydro_db=bs.database(), t_end=1.0)
    comps = [dataclasses.replace(c, params=dict(c.params, hydro_model=0)) if c.type == "vessel" else c
             for c in case.components]
    assert any(c.type == "radiation" for c in comps)
    with pytest.raises(ValueError, match=r"radiation 'vessel_rad': the radiation memory needs a hydrodynamic "
                                         r"database \(hydro_db\); the model has none"):
        Simulator(dataclasses.replace(case, components=comps, hydro=None))


def test_warnings_name_the_database_not_the_panels():
    """A bem vessel's panels take no part: no panel-aliasing warning for it, but one naming
    hydro_db.omega when the sea reaches above the database's last frequency (3 rad/s)."""
    import warnings
    from osom import WaveWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error", WaveWarning)
        cases.vessel_in_waves(hydro="bem", hydro_db=bs.database(), panels_x=2, panels_y=1, t_end=1.0)
    with pytest.warns(WaveWarning, match=r"above hydro_db\.omega's last frequency 3 rad/s"):
        cases.vessel_in_waves(hydro="bem", hydro_db=bs.database(), t_dwn=1.5, t_end=1.0)


def test_simulator_pickles_with_the_database():
    """The case carries the database: a pickled Simulator continues bit for bit like the
    original restarted at the same state (test_api.py's pickle round trip)."""
    case = cases.vessel_in_waves(hydro="bem", hydro_db=bs.database(), t_end=2.0)
    sim = Simulator(case)
    sim.run(t_end=1.0)
    clone = pickle.loads(pickle.dumps(sim))
    assert np.array_equal(clone.state, sim.state)
    restarted = Simulator(sim.case)
    restarted.set_state(sim.state, sim.t)
    b, c = clone.run(t_end=2.0), restarted.run(t_end=2.0)
    assert np.array_equal(b.data, c.data)
    assert np.any(b["vessel_rad.x1"] != 0.0)


def test_reference_point_is_transformed_to_the_origin():
    """A database about a point r = (12, 3, -2) m of the body, made from the one about o_b by
    the inverse transformation, gives the same run (to rounding)."""
    db0 = bs.database()
    r = np.array([12.0, 3.0, -2.0])
    Hi = np.linalg.inv(vessel_hydro._transfer(r))
    k = db0["omega"] ** 2 / bs.G
    kr = k[None, :] * (np.cos(db0["heading"])[:, None] * r[0] + np.sin(db0["heading"])[:, None] * r[1])
    db1 = dict(db0, ref_point=r, added_mass_inf=Hi.T @ db0["added_mass_inf"] @ Hi,
               hydrostatic_stiffness=Hi.T @ db0["hydrostatic_stiffness"] @ Hi,
               excitation=np.einsum("ij,bwj->bwi", Hi.T, db0["excitation"]) * np.exp(1j * kr)[:, :, None],
               rad_B=db0["rad_B"] @ Hi, rad_C=Hi.T @ db0["rad_C"])
    sea = _regular(0.9, 0.5, 2.5)
    runs = []
    for db in (db0, db1):
        case = _bem_case(db, sea, t_end=20.0)
        case.solver.rtol = 1e-10        # the matrices differ by rounding: so do the step sequences
        runs.append(Simulator(case).run())
    a, b = runs
    for n in ("vessel.D", "vessel.phi", "vessel.theta"):
        assert np.allclose(a[n], b[n], rtol=0.0, atol=1e-6 * np.abs(a[n]).max()), n


# ---- 2./3. the model against closed forms ----------------------------------------------------

@pytest.mark.parametrize("omega, heading, psi", [(0.55, 2 * math.pi / 3, 0.0), (1.05, -math.pi / 6, 0.4),
                                                 (0.35, math.pi, -0.3)])
def test_excitation_is_the_panels_froude_krylov_integral(omega, heading, psi):
    """With the bottom's Froude-Krylov load as its excitation (bem_synthetic.froude_krylov), the
    bem model's wave load equals the panel model's sum over a fine bottom grid: the same
    pressure on the same bottom, so the phase convention (k.x at o_b, the heading relative
    to the bow) and the sign of every mode agree.  The panels' midpoint rule differs from
    the integral by about (k dx)^2 / 24 < 2e-4 here; 2e-3 of the largest load."""
    w = bs.database()["omega"]
    omega = w[np.argmin(abs(w - omega))]               # on the database's grid: no interpolation error
    sea = _regular(omega, 1.0, heading + psi, phase=0.7)
    bem = _bem_case(bs.database(), sea)
    bem.component("vessel").init.update({"psi": psi, "N": 30.0, "E": -12.0})
    panels = cases.vessel_in_waves(current=0.0, panels_x=200, panels_y=40)
    panels.sea = sea
    panels.component("vessel").init.update({"psi": psi, "N": 30.0, "E": -12.0})
    sb, sp = Simulator(bem), Simulator(panels)
    for t in (0.0, 1.3, 4.1):
        fb = sb.signals(t, sb.state)
        fp = sp.signals(t, sp.state)
        big = max(abs(fp[f"vessel.{n}_wave"]) for n in ("fz", "mx", "my"))
        for n in ("fz", "mx", "my"):
            assert abs(fb[f"vessel.{n}_wave"] - fp[f"vessel.{n}_wave"]) < 2e-3 * big, (n, t)


def test_excitation_interpolates_in_frequency_and_heading():
    """A short-crested sea of three components, at frequencies between the database's and
    headings between its 30-degree steps (one across the +-pi wrap), on a yawed vessel away
    from the origin: the wave load is sum_c Re{a_c X(w_c, beta_c) e^{i(w_c t - k_c.x + phi_c)}}
    with X linear in w and periodically linear in beta = dir_c - psi (hydro_db.h), computed
    here in NumPy; 1e-9 of the largest load (rounding)."""
    db = bs.database()
    omega, amp = np.array([0.61, 0.93, 1.27]), np.array([0.4, 0.3, 0.2])
    phase, direction = np.array([0.3, 2.0, -1.1]), np.array([3.05, 0.8, -2.0])
    psi, N, E = 0.25, 20.0, -7.0
    case = _bem_case(db, Sea.from_components(omega, amp, phase, direction))
    case.component("vessel").init.update({"psi": psi, "N": N, "E": E})
    sim = Simulator(case)
    hd = np.append(db["heading"], db["heading"][0] + 2 * math.pi)
    for t in (0.0, 2.7):
        want = np.zeros(6)
        for w, a, ph, d in zip(omega, amp, phase, direction):
            beta = (d - psi - hd[0]) % (2 * math.pi) + hd[0]
            j = np.searchsorted(hd, beta, side="right") - 1
            s = (beta - hd[j]) / (hd[j + 1] - hd[j])
            X = [(1 - s) * np.interp(w, db["omega"], db["excitation"][j % 12, :, i].real)
                 + s * np.interp(w, db["omega"], db["excitation"][(j + 1) % 12, :, i].real)
                 + 1j * ((1 - s) * np.interp(w, db["omega"], db["excitation"][j % 12, :, i].imag)
                         + s * np.interp(w, db["omega"], db["excitation"][(j + 1) % 12, :, i].imag))
                 for i in range(6)]
            k = w * w / bs.G
            th = w * t + ph - k * (math.cos(d) * N + math.sin(d) * E)
            want += (np.array(X) * a * np.exp(1j * th)).real
        sig = sim.signals(t, sim.state)
        got = np.array([sig[f"vessel.{n}_wave"] for n in ("fx", "fy", "fz", "mx", "my", "mz")])
        assert np.allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max()), (got, want)


def test_mean_drift_from_the_database():
    """drift_loads = 1 with a database that has drift: the mean drift force is
    sum_c a_c^2 D(w_c, beta_c) (on the database's grid here: exact to rounding); without
    drift_loads none."""
    db = bs.database(drift=True)
    j, i = 4, 17
    beta, w = db["heading"][j], db["omega"][i]
    for flag, want in ((1, 0.49 * db["drift"][j, i, 0]), (0, 0.0)):
        case = _bem_case(db, _regular(w, 0.7, beta), drift_loads=flag)
        sim = Simulator(case)
        got = sim.signals(0.5, sim.state)["vessel.fx_drift"]
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12)
    assert want == 0.0 and db["drift"][j, i, 0] != 0.0


def test_run_records_the_database_in_its_provenance(tmp_path):
    """A run with a database given as a dict records its summary (sizes, attrs), not its
    arrays, and the records write (the provenance is plain JSON)."""
    res = Simulator(cases.vessel_in_waves(hydro="bem", hydro_db=bs.database(), t_end=1.0)).run()
    rec = res.provenance["arguments"]["hydro_db"]
    assert rec["nr"] == 6 and rec["nw"] == 60 and rec["attrs"]["source"].startswith("tests/bem_synthetic.py")
    assert res.provenance["parameters"]["hydro"] == "bem"
    res.to_csv(tmp_path / "run.csv")
    assert (tmp_path / "run.csv").stat().st_size > 0
    with pytest.raises(ValueError, match="provenance summary of its database"):
        cases.vessel_in_waves(hydro="bem", hydro_db=rec)


def test_radiation_force_is_the_convolution_of_the_motion():
    """Heave free decay: the recorded radiation force mu_z(t) equals the convolution integral
    int_0^t K(t - s) w(s) ds of the recorded heave velocity with the retardation function
    K(t) = rad_C e^{rad_A t} rad_B (here k e^{-z w0 t} (cos w_d t - z / sqrt(1 - z^2) sin w_d t)),
    by the trapezoidal rule at dt = 5 ms: its error, ~dt^2 K'' / 12, is below 1e-3 of the peak;
    the tolerance 5e-3 of the peak."""
    db = bs.database()
    case = _bem_case(db, None, t_end=15.0)
    case.dt_out = 0.005
    case.solver.rtol = 1e-9
    case.component("vessel").init["D"] = 0.3
    r = Simulator(case).run()
    t, wv, mu = r.t, r["vessel.w"], r["vessel_rad.mu_z"]
    w0, z = bs.MEMORY[2]
    k = bs.memory({2: 0.2, 3: 0.02, 4: 0.2})[3][2]
    wd = w0 * math.sqrt(1 - z * z)
    K = k * np.exp(-z * w0 * t) * (np.cos(wd * t) - z / math.sqrt(1 - z * z) * np.sin(wd * t))
    dt = t[1] - t[0]
    def trapezoid(f):
        return dt * (f.sum() - 0.5 * (f[0] + f[-1])) if f.size > 1 else 0.0
    conv = np.array([trapezoid(K[:i + 1][::-1] * wv[:i + 1]) for i in range(len(t))])
    assert np.max(np.abs(conv - mu)) < 5e-3 * np.max(np.abs(mu))


def _natural_frequency(i, damping, mem=None):
    """w_n with C_ii = w_n^2 (M_ii + A_ii(w_n)), A(w) = A_inf + Im K(i w) / w (bisection)."""
    f = lambda w: bs.C_HYD[i, i] - w * w * (bs.M_RB[i, i] + bs.A_INF[i, i]
                                            + bs.retardation(1j * w, damping, mem)[i, i].imag / w)
    lo, hi = 0.05, 5.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("mode, state, x0", [(2, "D", 0.2), (4, "theta", 0.004)])
def test_free_decay_period(mode, state, x0):
    """Heave and pitch free decay in calm water: the period between zero crossings against
    2 pi / w_n from C / (M + A(w_n)) = w_n^2.  The memory here (retardations at 5 and
    4 rad/s, above the natural frequencies) makes A(w_n) so much larger than A_inf that
    the period with A_inf alone is 4.7 % shorter, while the damping at w_n stays at 2.9 %
    of critical, which lengthens the damped period by zeta^2 / 2 = 0.04 %; the zero
    crossings are interpolated between 5 ms samples: 0.5 %."""
    damping, mem = {2: 0.1, 3: 0.02, 4: 0.1}, {2: (5.0, 0.7), 3: (0.7, 0.5), 4: (4.0, 0.7)}
    db = bs.database(damping=damping, mem=mem)
    case = _bem_case(db, None, t_end=30.0)
    case.dt_out = 0.005
    case.solver.rtol = 1e-9
    case.component("vessel").init[state] = x0
    r = Simulator(case).run()
    x, t = r[f"vessel.{state}"], r.t
    up = np.where((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    period = np.mean(np.diff(tc))
    wn = _natural_frequency(mode, damping, mem)
    a_inf_only = 2 * math.pi / math.sqrt(bs.C_HYD[mode, mode] / (bs.M_RB[mode, mode] + bs.A_INF[mode, mode]))
    assert abs(period / (2 * math.pi / wn) - 1) < 5e-3, (period, 2 * math.pi / wn)
    assert abs(a_inf_only / (2 * math.pi / wn) - 1) > 4e-2             # the test tells A(w_n) from A_inf


ROLL_B44 = 0.2 * 2 * math.sqrt(bs.C_HYD[3, 3] * (bs.M_RB[3, 3] + bs.A_INF[3, 3]))   # 20 % of critical


def _rao_reference(db, omega, heading):
    """Heave, roll, pitch complex amplitudes per metre of wave, from
    [-w^2 (M + A_inf) + i w (K(i w) + B_visc) + C] xi = X(w, beta), X linear in w as the C side."""
    j = int(np.argmin(abs(db["heading"] - heading)))
    X = np.array([np.interp(omega, db["omega"], db["excitation"][j, :, i].real)
                  + 1j * np.interp(omega, db["omega"], db["excitation"][j, :, i].imag) for i in range(6)])
    K = bs.retardation(1j * omega, {2: 0.2, 3: 0.02, 4: 0.2})
    Bv = np.zeros((6, 6))
    Bv[3, 3] = ROLL_B44
    Z = -omega ** 2 * (bs.M_RB + bs.A_INF) + 1j * omega * (K + Bv) + bs.C_HYD
    s = [2, 3, 4]
    return np.linalg.solve(Z[np.ix_(s, s)], X[s])


def _rao_time_domain(db, omega, heading, amp=0.005):
    """The same from a run in a regular wave: settle 80 s (11 roll damping times), then a
    least-squares fit of c + a cos(w t) + b sin(w t) over 4 whole periods; complex amplitude
    (a - i b) / amp, relative to the elevation a cos(w t) at o_b.  A 5 mm wave keeps the
    model's second-order terms (Coriolis and Euler-angle kinematics: a sway drift that moves
    the phase k.x) below 1e-3 of the response (measured: 2e-4 at 5 mm, 2 % at 5 cm in roll,
    scaling with amp^2)."""
    t_end = 80.0 + 4 * 2 * math.pi / omega
    return rao_of_run(_bem_case(db, _regular(omega, amp, heading), t_end=t_end, roll_damping_lin=ROLL_B44), omega, amp)


def rao_of_run(case, omega, amp):
    """Run ``case`` (a regular wave of ``amp`` m at ``omega``, ending at case.t_end) and fit
    c + a cos(w t) + b sin(w t) to heave, roll and pitch over its last 4 periods: the complex
    amplitudes (a - i b) / amp."""
    period = 2 * math.pi / omega
    case.dt_out = period / 40
    case.solver.rtol = 1e-8
    r = Simulator(case).run()
    sel = r.t >= case.t_end - 4 * period - 1e-9
    t = r.t[sel]
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    out = []
    for n in ("D", "phi", "theta"):
        c = np.linalg.lstsq(basis, r[f"vessel.{n}"][sel], rcond=None)[0]
        out.append((c[1] - 1j * c[2]) / amp)
    return np.array(out)


def _resonant(omega, tol=0.15):
    return any(abs(omega / _natural_frequency(i, {2: 0.2, 3: 0.02, 4: 0.2}) - 1) < tol for i in (2, 3, 4))


def _check_raos(omegas, headings):
    db = bs.database()
    worst = 0.0
    for beta in headings:
        for w in omegas:
            ref, td = _rao_reference(db, w, beta), _rao_time_domain(db, w, beta)
            tol = 0.05 if _resonant(w) else 0.02
            for i, name in enumerate(("heave", "roll", "pitch")):
                scale = np.abs(ref[i])
                err = abs(td[i] - ref[i]) / scale
                worst = max(worst, err)
                assert err < tol, (name, w, beta, td[i], ref[i])
    return worst


def test_raos():
    """RAOs of heave, roll and pitch from osom's time domain against the frequency domain at
    20 frequencies (0.3-2.2 rad/s, between the database's) and 3 headings (150, 120 and
    60 deg: every mode excited), 2 % (5 % within 15 % of a natural frequency).  Measured:
    at most 0.2 % (4 s for the 60 runs, so not marked slow)."""
    worst = _check_raos(np.linspace(0.3, 2.2, 20), [5 * math.pi / 6, 2 * math.pi / 3, math.pi / 3])
    assert worst < 0.02


# ---- Jacobian, cases, the panel model ----------------------------------------------------------

def test_analytic_jacobian_with_radiation_states():
    """The assembled Jacobian (the vessel and its radiation component differenced alone, the
    links by the chain rule) against whole-model differences, as test_analytic_jacobian.py
    (its tolerance 1e-5, explained there)."""
    from test_analytic_jacobian import worst_mismatch
    case = cases.osom_vessel(hydro="bem", hydro_db=bs.database(drift=True), t_end=5.0)
    case.component("vessel").params["drift_loads"] = 1
    sim = Simulator(case)
    sim.run(t_end=3.0)
    e, where = worst_mismatch(sim, sim.t, sim.state)
    assert e < 1e-5, where


def test_crane_operation_and_visualisation_case_run_with_bem():
    """Short runs: the hydraulic crane operation in waves and visualisation case 1.1, the
    vessel on the bem model (A_inf in the crane vessel's 9x9 mass matrix, the memory linked)."""
    db = bs.database(drift=True)
    case = cases.crane_operation(hydro="bem", hydro_db=db, t_end=3.0)
    assert case.component("vessel").params["hydro_model"] == 1 and "vessel_rad" in case.component("vessel").links
    r = Simulator(case).run()
    assert np.all(np.isfinite(r["vessel.D"])) and np.ptp(r["vessel.D"]) > 1e-3
    assert np.any(r["vessel_rad.mu_z"] != 0.0)
    r = Simulator(cases.visualization_case("1.1", hydro="bem", hydro_db=db, t_end=5.0)).run()
    assert np.all(np.isfinite(r["vessel.psi"])) and np.ptp(r["vessel.theta"]) > 0


def test_crane_vessel_mass_matrix_takes_a_inf():
    """The crane vessel's vessel block is M_RB + A_inf in bem mode: an A_inf heave entry
    twice the panel model's a33 m slows the heave acceleration under the same
    force (the hull held still, a force input on it) in the ratio of the masses."""
    db = bs.database()
    db["added_mass_inf"] = db["added_mass_inf"].copy()
    db["added_mass_inf"][2, 2] = 2.0 * bs.MASS
    acc = {}
    for hydro in ("panels", "bem"):
        case = cases.osom_crane(hs=0.0, dp=False, hydro=hydro, hydro_db=db if hydro == "bem" else None)
        case.component("vessel").params.update({"payload": 0, "hydrostatics": 0})
        sim = Simulator(case)
        y = sim.state
        sim.set_input("vessel.fz", 1e6)
        f0 = sim.rhs(0.0, y)
        sim.set_input("vessel.fz", 0.0)
        acc[hydro] = (f0 - sim.rhs(0.0, y))[sim.state_names.index("vessel.w")]
    assert acc["panels"] / acc["bem"] == pytest.approx(3.0 / 2.0, rel=2e-3)   # (m + 2m) / (m + a33 m), a33 = 1


def test_panels_stay_the_default():
    """hydro='panels' (given or not) builds the same model as before the bem model existed:
    no radiation component, hydro_model 0, and bitwise the same run."""
    a = cases.crane_operation(t_end=1.0)
    b = cases.crane_operation(hydro="panels", t_end=1.0)
    assert [c.type for c in a.components] == [c.type for c in b.components]
    assert "radiation" not in [c.type for c in a.components]
    ra, rb = Simulator(a).run(), Simulator(b).run()
    assert all(np.array_equal(ra[n], rb[n]) for n in ra.names)
