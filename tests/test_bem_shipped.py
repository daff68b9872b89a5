"""The C Cummins model (hydro="bem") on the shipped hull database (osom/data/hydro/
supply_vessel.nc), not a synthetic one: its wave loads beside the panel model's, heave, roll
and pitch RAOs from the time domain against the frequency domain, heave and pitch decay
periods, and the visualisation case 1.1 beside the panel model (roll, heading swing)."""
import math

import numpy as np
import pytest

import osom
import osom.hydro
from osom import Simulator, cases
from osom.waves import Sea
from test_bem_vessel import rao_of_run

DB = osom.hydro.shipped("supply_vessel")
P = cases.vessel_in_waves(hydro="bem", hydro_db=DB).params()
M = np.diag([P["vessel.mass"]] * 3 + [P["vessel.mass"] * P[f"vessel.r_{a}"] ** 2 for a in ("xx", "yy", "zz")])
#: the C model's linear damping in bem mode: the panel model's surge, sway and yaw time
#: constants stay (low-frequency viscous damping); heave and pitch damping are the database's
D_LF = np.diag([M[0, 0] * (1 + P["vessel.a11"]) / P["vessel.t_surge"], M[1, 1] * (1 + P["vessel.a22"]) / P["vessel.t_sway"],
                0.0, 0.0, 0.0, M[5, 5] * (1 + P["vessel.a66"]) / P["vessel.t_yaw"]])
#: viscous roll damping, 20 % of critical: the hull's radiation roll damping is 0.4 % of
#: critical at its 17 s roll period, so a free roll transient would outlast any run
B44 = 0.2 * 2 * math.sqrt(DB.hydrostatic_stiffness[3, 3] * (M[3, 3] + DB.added_mass_inf[3, 3]))
#: the restoring the C model applies: C eta_h with eta_h = (0, 0, D, phi, theta, 0)
C_H = DB.hydrostatic_stiffness.copy()
C_H[:, [0, 1, 5]] = 0.0


def _case(sea, t_end, **params):
    case = cases.vessel_in_waves(hydro="bem", hydro_db=DB, current=0.0, t_end=t_end)
    case.sea = sea
    case.component("vessel").params.update({"cd_x": 0.0, "cd_y": 0.0, **params})
    return case


def _K_fit(w):
    n = DB.nr
    return DB.rad_C @ np.linalg.solve(1j * w * np.eye(n) - DB.rad_A, DB.rad_B)


def _rao_reference(w, heading, table):
    """Heave, roll, pitch per metre of wave from [-w^2 (M + A) + i w (B + D) + C_h] xi = X:
    ``table``: the database's A(w), B(w) (linear in w); else what the C model carries,
    A_inf and the fitted K(iw)."""
    j = int(np.argmin(abs(DB.heading - heading)))
    X = np.array([np.interp(w, DB.omega, DB.excitation[j, :, i].real)
                  + 1j * np.interp(w, DB.omega, DB.excitation[j, :, i].imag) for i in range(6)])
    D = D_LF.copy()
    D[3, 3] = B44
    if table:
        A = np.array([[np.interp(w, DB.omega, DB.added_mass[:, i, k]) for k in range(6)] for i in range(6)])
        B = np.array([[np.interp(w, DB.omega, DB.radiation_damping[:, i, k]) for k in range(6)] for i in range(6)])
        Z = -w**2 * (M + A) + 1j * w * (B + D) + C_H
    else:
        Z = -w**2 * (M + DB.added_mass_inf) + 1j * w * (_K_fit(w) + D) + C_H
    return np.linalg.solve(Z, X)[[2, 3, 4]]


def _rao_time_domain(w, heading, amp=0.005):
    """A regular 5 mm wave (linear response): settle 150 s, then c + a cos + b sin fitted over
    4 periods; (a - i b) / amp."""
    t_end = 150.0 + 4 * 2 * math.pi / w
    return rao_of_run(_case(Sea.from_components([w], [amp], [0.0], heading), t_end, roll_damping_lin=B44), w, amp)


OMEGAS, HEADINGS = (0.6, 1.0, 1.7), (5 * math.pi / 6, 2 * math.pi / 3)


@pytest.fixture(scope="module")
def raos():
    return {(w, b): _rao_time_domain(w, b) for b in HEADINGS for w in OMEGAS}


def test_raos_of_the_shipped_hull_against_the_frequency_domain(raos):
    """Heave, roll, pitch RAOs at 3 frequencies x 2 headings (150, 120 deg) from the time
    domain against the frequency-domain solution of the model the C side carries (A_inf, the
    fitted K, C, X; the low-frequency damping and 20 % roll damping of both): 2 %
    (measured: at most 0.7 %).  This checks the C path on the real database (its couplings:
    sway-roll-yaw through A_inf and K, heave-pitch through C35)."""
    for (w, b), td in raos.items():
        ref = _rao_reference(w, b, table=False)
        err = np.abs(td - ref) / np.abs(ref)
        assert np.all(err < 0.02), (w, math.degrees(b), err)


def test_raos_of_the_shipped_hull_against_the_tables(raos):
    """The same against the frequency domain with the database's own A(w), B(w): 2 % (measured
    on the 1.2 m-panel tables to 3.2 rad/s: heave up to 1.15 %, roll 0.94 %, pitch 0.87 %; 1.4 /
    1.0 / 1.5 % on the 1.5 m tables to 3.0 rad/s; the fit's error is the difference; on the 3 m
    tables to 2.5 rad/s pitch missed by 2.6 % at 0.6 rad/s, and with the lid at half the draft
    heave by 2.3-6.9 %)."""
    for (w, b), td in raos.items():
        ref = _rao_reference(w, b, table=True)
        err = np.abs(td - ref) / np.abs(ref)
        assert np.all(err < 0.02), (w, math.degrees(b), err)


def _linear_decay(i, x0, t):
    """The free decay of the linear model the C side carries, exactly: eta' = nu, (M + A_inf)
    nu' = -C_h eta - D nu - rad_C x, x' = rad_A x + rad_B nu, from eta_i(0) = x0, by the
    matrix exponential; returns eta(t) (len(t), 6)."""
    from scipy.linalg import expm
    n = DB.nr
    Mi = np.linalg.inv(M + DB.added_mass_inf)
    S = np.zeros((12 + n, 12 + n))
    S[:6, 6:12] = np.eye(6)
    S[6:12, :6] = -Mi @ C_H
    S[6:12, 6:12] = -Mi @ D_LF
    S[6:12, 12:] = -Mi @ DB.rad_C
    S[12:, 6:12] = DB.rad_B
    S[12:, 12:] = DB.rad_A
    z = np.zeros(12 + n)
    z[i] = x0
    E = expm(S * (t[1] - t[0]))
    out = []
    for _ in t:
        out.append(z[:6].copy())
        z = E @ z
    return np.array(out)


def _coupled_periods():
    """The heave-pitch natural periods: det(C - w^2 (M + A(w))) = 0 on the (heave, pitch)
    block with the tables' A(w) (the hull's centre of flotation is 7.3 m aft of the origin:
    C35 couples them), scanned on 0.3 .. 2 rad/s."""
    s = [2, 4]
    C = DB.hydrostatic_stiffness[np.ix_(s, s)]
    w = np.linspace(0.3, 2.0, 1701)
    d = [np.linalg.det(C - x**2 * (M[np.ix_(s, s)] + np.array([[np.interp(x, DB.omega, DB.added_mass[:, i, k])
                                                                 for k in s] for i in s]))) for x in w]
    return [2 * math.pi / w[k] for k in range(len(w) - 1) if d[k] * d[k + 1] < 0]


@pytest.mark.parametrize("state, i, x0", [("D", 2, 0.05), ("theta", 4, 0.002)])
def test_free_decay_of_the_shipped_hull_is_the_linear_models(state, i, x0):
    """Heave and pitch free decay in calm water (40 s) against the exact solution of the
    linear model the C side carries (A_inf, the fitted memory, C_h, the low-frequency
    damping): heave and pitch each within 1 % of its own peak (the residual: the rigid-body
    kinematics' second-order terms at 0.05 m and 2 mrad, and the solver's tolerance; 0.1 m
    left the coupled pitch 1.06 % off).  The decay periods are not the single-mode
    C_ii / (M_ii + A_ii(w_n)) ones here: heave and pitch are coupled (C35, A35) into two
    modes (9.0 s and 5.6 s from the tables' A(w), _coupled_periods) damped at 20-35 % of
    critical, so the zero-crossing periods (heave 4.8 s, pitch 10.5 s measured) are neither."""
    case = _case(None, 40.0)
    case.dt_out = 0.05
    case.solver.rtol = 1e-8
    case.component("vessel").init[state] = x0
    r = Simulator(case).run()
    ref = _linear_decay(i, x0, r.t)
    for k, name in ((2, "D"), (4, "theta")):
        assert np.abs(r[f"vessel.{name}"] - ref[:, k]).max() < 0.01 * np.abs(ref[:, k]).max(), name
    periods = _coupled_periods()
    assert len(periods) == 2 and periods[0] == pytest.approx(9.0, abs=0.1) and periods[1] == pytest.approx(5.6, abs=0.1)


def test_visualisation_case_1_1_beside_the_panel_model():
    """Case 1.1 (Hs 6 m, Tp 8 s, heading 0.2 rad, DP) over 120 s, statistics after 20 s, both
    models (measured: roll std panels 4.29 deg, bem 1.38 deg; heading swing panels 10.9 deg,
    bem 2.23 deg on the 1.2 m tables, as on the 1.5 m ones, 2.25 on the 3 m ones; 0.7 and 0.5 s
    of wall time).  The
    roll difference is the roll added inertia:
    the BEM's A44 is 2.6-2.8 times the rigid body's roll inertia at 0.4-0.7 rad/s (a wide
    flat hull carries the water beside it; a flat plate's (pi/8) rho (B/2)^4 per metre gives
    the same order), the panel model's a44 = 0.3 of it, so the roll period is 17.0 s on the
    BEM (C44 / (I44 + A44(w)) = w^2) against 10.2 s on the panels, and the 8 s sea's energy
    sits away from the BEM's roll resonance.  Asserted: the BEM's roll natural frequency
    (from the database) and the panel model's as stated (1 %), and both runs' roll and
    heading swing in the stated order (bem below the panels, by at least 2x)."""
    I44 = M[3, 3]
    w = 0.36
    for _ in range(50):                                 # C44 = w^2 (I44 + A44(w)), fixed point
        w = math.sqrt(DB.hydrostatic_stiffness[3, 3] / (I44 + np.interp(w, DB.omega, DB.added_mass[:, 3, 3])))
    assert 2 * math.pi / w == pytest.approx(17.0, rel=0.01)
    w_panels = math.sqrt(P["vessel.mass"] * DB.g * P["vessel.gm_t"] / (I44 * (1 + P["vessel.a44"])))
    assert 2 * math.pi / w_panels == pytest.approx(10.2, rel=0.01)
    stats = {}
    for hydro in ("panels", "bem"):
        r = Simulator(cases.visualization_case("1.1", hydro=hydro, hydro_db=DB if hydro == "bem" else None,
                                               t_end=120.0)).run()
        m = r.t >= 20.0
        stats[hydro] = (np.degrees(r["vessel.phi"][m]).std(), np.degrees(np.ptp(r["vessel.psi"][m])))
    assert stats["bem"][0] < 0.5 * stats["panels"][0] and stats["bem"][1] < 0.5 * stats["panels"][1], stats


def test_crane_operation_in_waves_runs_on_the_shipped_hull():
    """The hydraulic crane operation in waves (Hs 2.5 m) for 5 s with hydro="bem" on the
    shipped database (128 radiation states linked to the crane vessel): finite, moving, the
    memory active."""
    r = Simulator(cases.crane_operation(hydro="bem", hydro_db=DB, t_end=5.0)).run()
    assert np.all(np.isfinite(r["vessel.D"])) and np.ptp(r["vessel.D"]) > 1e-3
    assert np.any(r["vessel_rad.mu_z"] != 0.0)


def test_the_memory_adds_a_sparse_block_to_the_newton_matrix():
    """The radiation memory's Jacobian pattern is its matrices' nonzeros (radiation_type.c's
    state_deps/out_deps): x_r' row r reads its fit block's 1 or 2 states and the 6 velocities,
    the force mu_i the states of rad_C's row i, so the crane operation's sparse Newton matrix
    grows by at most 20 entries per memory state (2 own + 6 velocities in its row, the crane
    vessel's acceleration rows in its column: measured 17.4), not by the dense nr x nr block
    and the links' fill (124 per state before, 15304 entries against the panel model's 2160)."""
    nnz = {}
    for hydro in ("panels", "bem"):
        case = cases.crane_operation(hydro=hydro, hydro_db=DB if hydro == "bem" else None, t_end=0.2)
        case.solver.jacobian = "sparse"
        sim = Simulator(case)
        sim.run()
        nnz[hydro] = sim.stats()["newton_lu"]["nnz"]
    assert nnz["bem"] - nnz["panels"] <= 20 * DB.nr, (nnz, DB.nr)


def test_auto_assembles_the_analytic_jacobian_with_a_memory():
    """solver.jacobian = 'auto' with a radiation memory is the analytic assembly (the same run,
    step for step, as 'analytic'); without one it stays the coloured differences ('sparse' on
    the panel crane operation).  The memory's columns all reach the vessel's accelerations, so
    the differences took one right-hand side per memory state and Jacobian (crane operation
    8 s, load 8: analytic 0.80 of sparse's wall time, best of 3 each; 9209 against 23821
    right-hand sides in 5 s)."""
    def stats(hydro, jac):
        case = cases.crane_operation(hydro=hydro, hydro_db=DB if hydro == "bem" else None, t_end=0.3)
        case.solver.jacobian = jac
        sim = Simulator(case)
        sim.run()
        s = sim.stats()
        return s["steps"], s["rhs_evals"], s["jac_evals"]
    assert stats("bem", "auto") == stats("bem", "analytic") != stats("bem", "sparse")
    assert stats("panels", "auto") == stats("panels", "sparse")
