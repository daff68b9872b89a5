"""Physics of the hydraulic network: conservation laws, closed forms, independent derivations."""
import math

import numpy as np
import pytest

import osom
from osom import Case, Component, Fluid, Node, Simulator
from osom.studies import gauge_bar, relief_steady_pressure

G = 9.81
P_TANK = 1e5


def test_oil_volume_conservation_single_cylinder():
    """Every m^3 the pump displaces is found again: in the chambers, the accumulator,
    the relief and compensator flows, the leakage, the returns to tank and the
    compression of the oil.  Flows are integrated as independent states, the
    accumulator's oil comes from its gas law and the chambers from the piston
    position, so a sign error or a flow counted twice breaks the balance.  The
    residual is integration error (6e-7 at rtol 1e-6, 6e-11 at 1e-10, 2e-12 at
    1e-12), so the test runs at rtol 1e-10 and asks for 1e-6."""
    case = osom.cases.single_cylinder()
    sim = Simulator(case.with_params({"solver.rtol": 1e-10}))
    res = sim.run(30.0, 0.05)
    end, start = -1, 0

    def d(name):
        return res[name][end] - res[name][start]

    pumped = d("pump.volume") + d("pump.leak_volume")            # gross displacement
    out = d("pump.leak_volume") + d("relief.volume") + d("compensator.volume") + d("valve.volume_t")
    stored = (d("cylinder.v_a") + d("cylinder.v_b") + d("accumulator.v_oil")
              + sum(d(n) for n in res.names if n.endswith(".v_comp")))
    assert pumped > 0.5   # the pump ran for 30 s at 0.03 m^3/s
    assert abs(pumped - out - stored) / pumped < 1e-6


def test_holding_pressure_equals_load_over_area():
    """Lift 1 m and hold: (p_a - p_b) A = (m_load + m_piston) g on average.  At 30 t the
    P-controlled piston on its load-sensing supply keeps a small limit cycle (about 1 mm/s,
    0.03 bar), so the balance is taken as the mean over 5 s, where the mean acceleration
    and the mean viscous friction vanish; tolerance 0.1 %."""
    for load in (10e3, 30e3):
        res = Simulator(osom.cases.single_cylinder(load=load, target=1.0, t_lower=100.0, t_end=40.0)).run()
        area = math.pi * 0.4 ** 2 / 4
        m = (res.t > 35.0) & (res.t < 40.0)
        dp = (res["cylinder.p_a"] - res["cylinder.p_b"])[m].mean()
        assert abs(res["cylinder.v"][m].mean()) < 1e-4
        assert np.abs(res["cylinder.v"][m]).max() < 5e-3
        assert dp * area == pytest.approx((load + 50.0) * G, rel=1e-3)


def _blocked_cylinder(beta=1.6e9, m_load=10e3, v0=5e-3, x0=1.0, line=1e-3, vel=0.01):
    nodes = [Node("a", volume=line, p0=50e5), Node("b", volume=line, p0=50e5)]
    comps = [Component("cylinder", "cyl", ("a", "b"),
                       params={"load": m_load, "m_piston": 50.0, "gravity": 0.0, "friction_model": 0,
                               "v0_a": v0, "v0_b": v0, "x_init": x0, "stroke": 2.0},
                       init={"v": vel})]
    return Case("blocked", nodes, comps, Fluid(beta=beta))


def test_natural_frequency_of_blocked_cylinder():
    """Ports blocked: the oil columns are springs, omega = sqrt(beta A^2 (1/V_a + 1/V_b) / m)
    (small oscillation).  Measured from the zero crossings of the velocity over 20
    periods; 0.2 % allows for the amplitude (the chamber volumes change by ~0.1 %)."""
    case = _blocked_cylinder().with_params({"solver.rtol": 1e-9})
    res = Simulator(case).run(2.0, 1e-4)
    area = math.pi * 0.4 ** 2 / 4
    va = vb = 1e-3 + 5e-3 + area * 1.0
    omega = math.sqrt(1.6e9 * area ** 2 * (1 / va + 1 / vb) / 10050.0)
    v = res["cyl.v"]
    t = res.t
    s = np.sign(v)
    idx = np.nonzero(s[1:] * s[:-1] < 0)[0]
    tc = t[idx] - v[idx] * (t[idx + 1] - t[idx]) / (v[idx + 1] - v[idx])   # interpolated crossings
    period = 2 * np.mean(np.diff(tc))
    assert len(tc) > 20
    assert 2 * math.pi / period == pytest.approx(omega, rel=2e-3)


def test_accumulator_polytropic_law():
    """Pump a known volume into an accumulator: the oil it holds is q t less what the
    oil in the line compressed, and its pressure follows p = p_pre (V0 / (V0 - V_oil))^kappa.
    Solved here by a fixed-point iteration independent of the model's capacitance ODE;
    1e-6 relative."""
    q, t_end, V0, p_pre, kappa, line = 0.01, 5.0, 0.2, 20e5, 1.4, 1e-3
    nodes = [Node("tank", tank=True), Node("line", volume=line, p0=p_pre)]
    comps = [Component("pump", "pump", ("tank", "line"), params={"q_nom": q, "leakage": 0.0}),
             Component("accumulator", "acc", ("line",), params={"volume": V0, "p_pre": p_pre, "kappa": kappa})]
    case = Case("acc", nodes, comps, Fluid(beta=1.6e9), osom.SolverSettings(rtol=1e-9))
    res = Simulator(case).run(t_end, 0.1)
    p = p_pre
    for _ in range(50):
        v_oil = q * t_end - line * (p - p_pre) / 1.6e9
        p = p_pre * (V0 / (V0 - v_oil)) ** kappa
    assert res["line.p"][-1] == pytest.approx(p, rel=1e-6)
    assert res["acc.v_oil"][-1] == pytest.approx(v_oil, rel=1e-6)


def test_relief_valve_table_6_1():
    """Table 6.1.  The steady pressure of each design equals the independent force balance
    of the poppet (spring + flow force eq. 5.6 against the disc, orifice law eq. 5.5)
    to 0.1 %.  The thesis's maintained pressures were 281.6, 152.7 and 149.7 bar; its
    flow-force coefficient is not given, ours is 0.4 (cos 69 deg / cd), so we assert the
    design lesson it drew: the 0.02 m disc holds far above 150 bar, the 0.08 m disc a
    few bar above, and the 0.082 m disc opens near 143 bar and holds under 150 bar."""
    rows = osom.studies.relief_study()
    for _, r in rows.iterrows():
        expect = relief_steady_pressure(r.r_disc, r.k_spring) / 1e5
        assert r.maintained_bar == pytest.approx(expect, rel=1e-3)
    small, mid, final = rows.maintained_bar
    assert small > 180.0
    assert 150.0 < mid < 160.0
    assert final < 150.0
    # Table 6.1's final design keeps k = 3 015 000 N/m on the 0.082 m disc: opens at 142.7 bar
    assert rows.opening_bar[2] == pytest.approx(3015000.0 * 0.1 / (math.pi * 0.082 ** 2) / 1e5, rel=1e-9)


def test_pressure_compensated_pump_closed_form():
    """Eq. 6.1 into a closed volume (constant beta): full flow until p_set - dp_reg,
    then p = p_set - dp_reg exp(-beta q_max t / (V dp_reg)).  1e-5 relative, at rtol 1e-9
    (the kink where regulation starts costs the default rtol 1e-6 about 2e-5)."""
    V, b, q, dp, ps = 0.05, 1.6e9, 0.04, 10e5, 150e5
    case = osom.cases.variable_pump(accumulator_volume=0.0, t_end=0.05).with_params({"solver.rtol": 1e-9})
    res = Simulator(case).run()
    t1 = (ps - dp - P_TANK) * V / (b * q)
    t = res.t
    expect = np.where(t < t1, P_TANK + b * q * t / V, ps - dp * np.exp(-(t - t1) * b * q / (V * dp)))
    assert np.max(np.abs(res["line.p"] - expect)) / ps < 1e-5


def test_variable_bulk_modulus_eq_6_4():
    """The node modulus signal follows 1/b = 1/b_wall + 1/b_f + n/(1.4 p) (eq. 6.4 with n)."""
    res = Simulator(osom.cases.single_cylinder(variable_beta=True)).run(12.0, 0.1)
    p = res["cyl_a.p"]
    expect = 1 / (1 / 200e9 + 1 / 1.6e9 + 3e-4 / (1.4 * p))
    assert np.max(np.abs(res["cyl_a.beta"] / expect - 1)) < 1e-12


def test_no_negative_absolute_pressure_when_lowering():
    """Lowering drains chamber B faster than it fills (the thesis has no counterbalance valve):
    it cavitates, and the modulus collapse keeps its absolute pressure above -0.01 bar."""
    res = Simulator(osom.cases.single_cylinder()).run()
    for n in ("cyl_a.p", "cyl_b.p", "supply.p", "pump_out.p"):
        assert res[n].min() > -1e3


def test_max_liftable_load():
    """Largest load lifted to 95 % of 2 m (section 6.5).  The relief valve of the final design
    opens at 142.7 bar, so the hydraulic bound is A p_crack / g = 182.8 t (the thesis's theory
    uses 150 bar: 192.3 t; its simulation found about 170 t).  osom's bisection must land
    within 3 % below that bound: the compensator margin and valve drops take the rest."""
    area = math.pi * 0.2 ** 2
    bound = area * (150e5 * (0.08 / 0.082) ** 2) / G
    m = osom.studies.max_load(variable_beta=True)
    assert 0.97 * bound <= m <= bound
    assert osom.studies.THESIS["max_load_t"] * 1e3 < m < osom.studies.THESIS["max_load_theory_t"] * 1e3


def test_payload_pressures_follow_load():
    """Section 6.5: accumulator and chamber pressures rise with the load, and chamber A
    carries at least the load (its exact balance with chamber B: test above)."""
    df = osom.studies.payload_study(loads=(10e3, 20e3, 30e3, 35e3), doubled_at=None)
    area = math.pi * 0.2 ** 2
    assert np.all(np.diff(df.p_acc_mean_bar) > 0)
    assert np.all(np.diff(df.p_a_hold_bar) > 0)
    for _, r in df.iterrows():
        assert r.p_a_hold_bar * 1e5 >= (r.load_t * 1e3 + 50) * G / area * (1 - 1e-3)


def test_speed_limitation():
    """Section 6.3: the filtered reference never moves faster than v_max (eq. 5.17), so the
    piston's peak speed falls with v_max.  The thesis's peaks were 0.585/0.633 m/s (1 m/s)
    and 0.451/0.476 m/s (0.5 m/s); osom's lift is bounded by what a 0.03 m^3/s pump and the
    accumulator can feed a 0.4 m piston under load-sensing control (see RESULTS.md)."""
    df = osom.studies.speed_limit_study()
    fast, slow = df.iloc[0], df.iloc[1]
    assert slow.peak_speed_lift < fast.peak_speed_lift
    assert slow.peak_speed_lower < fast.peak_speed_lower
    assert slow.peak_speed_lift <= 0.5 * 1.02
    assert slow.peak_speed_lower <= 0.5 * 1.02
    res = Simulator(osom.cases.single_cylinder(v_max=0.5)).run()
    vref = np.gradient(res["controller.ref_f"], res.t)
    assert np.max(np.abs(vref)) <= 0.5 * (1 + 1e-3)


def test_controller_gain_study():
    """Section 6.3: a higher P gain tracks faster; kp = 0.001 does not reach the 2 m stroke
    before lowering (as in the thesis); kp = 0.1 makes the chamber pressure oscillate
    (peak more than twice the hold pressure, as the thesis's Figure 6.9 shows)."""
    df = osom.studies.gain_study()
    assert np.all(np.diff(df.t95_s.replace(np.inf, 1e9)) < 0)
    assert df.x_max[0] < 0.95 * 2.0
    assert df.p_a_peak_bar[3] > 2 * df.p_a_hold_bar[3]


def test_bulk_modulus_study():
    """Section 6.4.  With eq. 6.4 the modulus at the motor's few-bar pressures is far below
    the cylinder's (so the low-pressure circuit feels the variable modulus more, the thesis's
    conclusion), while the mean pressure while moving is set by the load and barely changes
    (the thesis reported +8.2 % and +17.9 %; osom finds under 1 %: see RESULTS.md)."""
    df = osom.studies.bulk_modulus_study().set_index("rig")
    assert df.loc["motor", "beta_var_min_GPa"] < 0.5 * df.loc["cylinder", "beta_var_min_GPa"]
    assert abs(df.loc["motor", "peak_rel_diff"]) > abs(df.loc["cylinder", "peak_rel_diff"])
    assert abs(df.loc["cylinder", "rel_diff"]) < 0.01
