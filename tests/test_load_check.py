"""The 4/3 valve's load-drop check valves (``valve43.load_check``) and what they do for the
crane operation in waves.

A load-sensing valve section has a check valve between its supply gallery and the spool,
so that a load pressure above the supply cannot drive oil back from the cylinder into P.
The thesis's valve (eq. 5.8) has none, and osom keeps that as the default of the type; the
crane-operation case turns them on (``load_check=True``)."""
import math

import numpy as np
import pytest

import osom
from osom import Simulator, cases
from osom.model import Case, Component, Fluid, Node, SolverSettings

CD, RHO, DP_LAM, LEAK, P_OPEN = 0.9, 870.0, 1e3, 1e-8, 0.5e5


def orifice(area, dp):
    """Q = cd A sqrt(2/rho) dp / (dp^2 + dp_lam^2)^(1/4) (fluid.c), written out here"""
    return CD * area * math.sqrt(2.0 / RHO) * dp / (dp * dp + DP_LAM * DP_LAM) ** 0.25


def smoothstep(dp):
    s = min(max(dp / P_OPEN, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def valve_alone(u, p, load_check):
    """a 4/3 valve between three closed volumes and the tank, its flows at pressures p"""
    nodes = [Node("T", tank=True, p0=1e5)] + [Node(k, volume=1e-3, p0=p[k]) for k in ("P", "A", "B")]
    comps = [Component("valve43", "valve", ("P", "T", "A", "B"),
                       params={"area_leak": LEAK, "area_max": 5e-3, "load_check": load_check,
                               "check_p_open": P_OPEN})]
    sim = Simulator(Case("valve", nodes, comps, Fluid(), SolverSettings(), t_end=1.0, dt_out=0.1))
    sim.set_input("valve.u", u)
    s = sim.signals(0.0, sim.state)
    return {k: s[f"valve.q_{k}"] for k in ("pa", "bt", "pb", "at")}


@pytest.mark.parametrize("u", [2e-3, -2e-3])
@pytest.mark.parametrize("dp_supply", [10e5, 0.4e5, 0.25e5, 0.1e5, -5e5])
def test_load_check_flows_against_the_orifice_law(u, dp_supply):
    """The supply path of the opened pair passes the orifice law at the area
    leak + (a - leak) s(p_P - p_work), s = 3 x^2 - 2 x^3, x = dp / check_p_open clipped to
    [0, 1]: the full spool area from check_p_open on, the leakage area alone when the work
    port is above P (oil cannot run back into the supply).  The ramp points x = 0.2 and 0.8
    tell the smoothstep from a straight ramp (0.104 against 0.2, 0.896 against 0.8).  The
    return paths and the closed supply path are the valve's without checks.  Exact to
    rounding (rel 1e-12)."""
    work = "A" if u > 0 else "B"
    p = {"P": 150e5, "A": 60e5, "B": 40e5}
    p[work] = p["P"] - dp_supply
    with_check, without = valve_alone(u, p, 1.0), valve_alone(u, p, 0.0)
    a = abs(u)
    path = "pa" if u > 0 else "pb"
    expect = orifice(LEAK + (a - LEAK) * smoothstep(dp_supply), dp_supply)
    assert with_check[path] == pytest.approx(expect, rel=1e-12, abs=1e-300)
    assert without[path] == pytest.approx(orifice(a, dp_supply), rel=1e-12, abs=1e-300)
    for k in ("pa", "bt", "pb", "at"):
        if k != path:
            assert with_check[k] == without[k]
    if dp_supply < 0:
        # back-flow through the check is leakage only: ~1e-8/2e-3 of the open valve's
        assert 0 > with_check[path] > 1e-5 * without[path]


def test_load_check_is_0_or_1():
    with pytest.raises(ValueError, match="load_check"):
        Simulator(cases.single_cylinder().with_params({"valve.load_check": 0.5}))
    with pytest.raises(ValueError, match="check_p_open"):
        Simulator(cases.single_cylinder().with_params({"valve.check_p_open": 0.0}))


def boom_run(load_check):
    res = Simulator(cases.crane_operation(hs=2.5, load_check=load_check)).run(dt_out=0.05)
    t = np.asarray(res.t)
    return t, res


def test_the_boom_holds_in_waves_with_load_checks_and_sinks_without():
    """Crane operation in waves (Hs 2.5 m, Tp 8 s), 60 s.  The boom rises from t = 2 s and
    passes 44.5 deg at about 22 s; the jib folds from t = 40 s, moving the 20 t load out.
    Without load checks the wave loads push the piston-side pressure above the supply, oil
    runs back from boom_a into the supply through the open P->A path (up to 13 l/s
    measured), and the boom sinks to 35 deg (measured; it ends at 37 deg).  With them the
    back-flow is leakage (at most 1.2e-6 m^3/s measured, asserted below 1e-5) and from
    t = 30 s the boom stays within 1 deg of 45 deg (measured 0.62 deg: what is left is the
    P controller's error under the wave loads, kp = 3e-3)."""
    t, res = boom_run(True)
    late = t >= 30.0
    q2 = np.degrees(np.asarray(res["vessel.q2"]))
    assert np.abs(q2[late] - 45.0).max() < 1.0
    back = np.asarray(res["boom_valve.q_pa"])
    assert back.min() > -1e-5
    # whenever boom_a is above the supply, P->A passes at most the leakage area's flow
    dp = np.asarray(res["hp_supply.p"]) - np.asarray(res["boom_a.p"])
    rev = dp < 0
    assert rev.any()
    bound = np.array([orifice(LEAK, d) for d in dp[rev]])
    assert np.all(back[rev] >= bound * (1 + 1e-9))

    t0, res0 = boom_run(False)
    q20 = np.degrees(np.asarray(res0["vessel.q2"]))
    assert q20[t0 >= 30.0].min() < 40.0
    assert np.asarray(res0["boom_valve.q_pa"]).min() < -1e-3
