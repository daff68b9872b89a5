"""Pipes, friction models and the position controller in running networks."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import osom
from osom import Case, Component, Fluid, Node, Simulator, SolverSettings

RHO, NU = 870.0, 4.6e-5


def _pipe_between_tanks(dp, length=10.0, d=0.02):
    nodes = [Node("hi", tank=True, p0=1e5 + dp), Node("lo", tank=True, p0=1e5)]
    comps = [Component("pipe", "pipe", ("hi", "lo"), params={"length": length, "diameter": d})]
    return Case("pipe", nodes, comps, Fluid(rho=RHO, nu=NU), SolverSettings(rtol=1e-10), t_end=20.0)


def test_pipe_laminar_steady_flow_is_hagen_poiseuille():
    """Small pressure difference: Q = pi d^4 dp / (128 mu l) (eq. 5.12, k = 64/Re). 1e-6 relative."""
    dp, length, d = 200.0, 10.0, 0.02
    res = Simulator(_pipe_between_tanks(dp, length, d)).run(20.0, 0.1)
    q = math.pi * d ** 4 * dp / (128 * RHO * NU * length)
    assert res["pipe.reynolds"][-1] < 1000
    assert res["pipe.q"][-1] == pytest.approx(q, rel=1e-6)


def test_pipe_turbulent_steady_flow_follows_blasius():
    """Large pressure difference: dp = 0.316 Re^-1/4 rho l v^2 / (2 d) (eq. 5.12 turbulent),
    solved for v independently; 1e-6 relative."""
    dp, length, d = 2e6, 10.0, 0.02

    def resid(v):
        re = v * d / NU
        return 0.316 * re ** -0.25 * RHO * length * v * v / (2 * d) - dp

    v = brentq(resid, 1e-3, 100.0)
    res = Simulator(_pipe_between_tanks(dp, length, d)).run(20.0, 0.1)
    assert res["pipe.reynolds"][-1] > 4000
    assert res["pipe.q"][-1] == pytest.approx(v * math.pi * d ** 2 / 4, rel=1e-6)


def test_pipe_fluid_inertia():
    """From rest the oil column accelerates at A dp / (rho l) (eq. 5.13) before friction builds."""
    dp, length, d = 2e5, 10.0, 0.02
    res = Simulator(_pipe_between_tanks(dp, length, d)).run(1e-4, 1e-5)
    a = math.pi * d ** 2 / 4
    slope = res["pipe.q"][1] / res.t[1]
    assert slope == pytest.approx(a * dp / (RHO * length), rel=1e-3)


def test_pipes_have_minor_effect_table_6_5():
    """Table 6.5: fluid inertia and pipe friction have a minor effect.  Pipes of 5 m sized for
    5 m/s in every working line change the lift by under 5 % of the stroke and the peak
    chamber pressure by under 2 %."""
    a = Simulator(osom.cases.single_cylinder(t_end=16.0)).run()
    b = Simulator(osom.cases.single_cylinder(pipes=True, t_end=16.0)).run()
    assert np.max(np.abs(a["cylinder.x"] - b["cylinder.x"])) < 0.05 * 2.5
    assert b["cylinder.p_a"].max() == pytest.approx(a["cylinder.p_a"].max(), rel=0.02)
    assert b["pipe_a.q"].max() > 0.01      # the pipes really carry the lift flow


def _horizontal_cylinder(model, force_rate=2e4, **fric):
    """A horizontal cylinder (gravity 0) with both chambers open to tank, pushed by an external
    force ramp set through the f_ext input at each output step."""
    nodes = [Node("tank", tank=True), Node("a", volume=1e-3), Node("b", volume=1e-3)]
    params = {"gravity": 0.0, "load": 1000.0, "x_init": 0.5, "stroke": 1.0, "friction_model": model}
    params.update({f"friction_{k}": v for k, v in fric.items()})
    comps = [Component("cylinder", "cyl", ("a", "b"), params=params),
             Component("orifice", "oa", ("a", "tank"), params={"area": 1e-2}),
             Component("orifice", "ob", ("b", "tank"), params={"area": 1e-2})]
    return Case("fric", nodes, comps, Fluid(), SolverSettings(rtol=1e-8))


def _breakaway_force(model, **fric):
    sim = Simulator(_horizontal_cylinder(model, **fric))
    f = 0.0
    while f < 20e3:
        f += 20.0
        sim.set_input("cyl.f_ext", f)
        sim.step(0.01)
        v = dict(zip(sim.state_names, sim.state))["cyl.v"]
        if v > 1e-2:              # gross sliding (LuGre pre-slides at ~1 mm/s on this ramp)
            return f
    return math.inf


def test_stribeck_and_lugre_break_away_at_the_static_friction_level():
    """A slowly rising push starts the piston moving once it passes the static level fs
    (5 kN here; the Coulomb level is 3 kN).  Stribeck (smooth sign with v_eps = 1 mm/s) and
    LuGre both break away within 10 % above fs; viscous-only friction moves almost at once."""
    fr = dict(fc=3e3, fs=5e3, vs=0.01, b=100.0, v_eps=1e-4)
    f_strib = _breakaway_force(3, **fr)
    f_lugre = _breakaway_force(4, **fr, sigma0=1e7, sigma1=2e3)
    f_visc = _breakaway_force(2, b=100.0)
    assert 5e3 * 0.95 <= f_strib <= 5e3 * 1.1
    assert 5e3 * 0.95 <= f_lugre <= 5e3 * 1.1
    assert f_visc < 1e3          # only inertia and b v resist: far below fs


def test_integral_action_removes_steady_state_error():
    """Inner leakage across the piston needs a steady valve opening to hold position: the P
    controller keeps an offset e = u_hold / kp; integral action removes it on average (the
    loop then keeps a small limit cycle around zero, so the mean error over 5 s is compared:
    at least 10 times smaller)."""
    def hold_error(ki):
        case = osom.cases.single_cylinder(target=1.0, t_lower=100.0, t_end=40.0, kp=0.002)
        case = case.with_params({"cylinder.leakage": 2e-10, "controller.ki": ki})
        res = Simulator(case).run()
        return abs(res.window("controller.error", 35.0, 40.0).mean())

    e_p, e_pi = hold_error(0.0), hold_error(0.002)
    assert e_p > 5e-3
    assert e_pi < 0.1 * e_p


def test_derivative_gain_changes_command_by_kd_times_error_rate():
    """With kd > 0 the command adds kd de/dt (filtered with td): just after the set-point step,
    when the error ramps, the PD command exceeds the P command."""
    p = Simulator(osom.cases.single_cylinder(kp=0.001, t_end=10.5)).run(10.5, 0.01)
    pd = Simulator(osom.cases.single_cylinder(kp=0.001, t_end=10.5).with_params({"controller.kd": 0.002})).run(10.5, 0.01)
    assert pd.at("valve.u", 10.2) > p.at("valve.u", 10.2)
