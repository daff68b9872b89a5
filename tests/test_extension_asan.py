"""The extension osom._core driven hard: many simulators, bad arguments of every
kind, forced solver failure, pickling.  Fast enough for the ordinary test run;
.ci/asan.sh runs this file again against an AddressSanitizer/UBSan build of
the extension (OSOM_ASAN_CORE then names the package directory it must load)."""
import gc
import math
import os
import pickle
import sys
import threading
import time

import numpy as np
import pytest

import osom
from osom import Simulator, _core

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fifo_hold as fh  # noqa: E402
import bem_synthetic  # noqa: E402

CASES = {
    "single_cylinder": lambda: osom.cases.single_cylinder(),
    "relief_valve": lambda: osom.cases.relief_valve(),
    "swing_motor": lambda: osom.cases.swing_motor(),
    "osom_crane": lambda: osom.cases.osom_crane(nw=10),
    "winch_load": lambda: osom.cases.winch_load(nw=10, wire_segments=3),
    "osom_crane_bem": lambda: osom.cases.osom_crane(nw=10, hydro="bem", hydro_db=bem_synthetic.database(drift=True)),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    return CASES[request.param]()


def test_loads_the_expected_extension():
    """Under .ci/asan.sh the sanitized build must be the one imported."""
    want = os.environ.get("OSOM_ASAN_CORE")
    if not want:
        pytest.skip("not running under .ci/asan.sh")
    assert os.path.realpath(_core.__file__).startswith(os.path.realpath(want)), _core.__file__


# -- many simulators ------------------------------------------------------------------

def test_many_simulators_built_run_and_dropped(case):
    ref = None
    for k in range(25):
        sim = Simulator(case)
        res = sim.run(0.02, 0.01)
        assert len(res) == 3 and np.all(np.isfinite(res.data))
        if ref is None:
            ref = res.data
        else:
            assert np.array_equal(res.data, ref)      # independent, deterministic
        if k % 5 == 0:
            sim.step(0.01)                             # run again, continuing
            assert sim.t == pytest.approx(0.03)
        del sim
    gc.collect()


def test_many_simulators_alive_at_once(case):
    sims = [Simulator(case) for _ in range(20)]
    for i, s in enumerate(sims):
        s.run(0.005 * (1 + i % 3), 0.005)
    t = [s.t for s in sims]
    assert t[:3] == pytest.approx([0.005, 0.01, 0.015])
    del sims
    gc.collect()


def test_raw_core_simulators_and_name_tables():
    case = osom.cases.relief_valve()
    args = case.to_core()
    for _ in range(50):
        c = _core.Simulator(*args)
        assert len(c.state_names) == len(c.state) == len(c.state_units)
        assert len(c.signal_names) == len(c.signal_units)
        assert c.initial_state().shape == c.state.shape
        assert c.state_scale().shape == c.state.shape
        stats = c.stats()
        assert set(stats) == {"steps", "rhs_evals", "jac_evals", "err_test_fails", "nonlin_fails"}
    for _ in range(20):
        types = _core.component_types()
        assert "cylinder" in types and types["controller"]["link_out"] == "position"
        assert all(len(e) == 4 and e[3] for e in types["crane_vessel"]["signals"])   # (name, unit, scale, doc)
        nv = _core.node_variables()
        assert [e[0] for e in nv["states"]] == ["p", "v_comp", "e_comp"] and len(nv["signals"]) == 2


def test_raw_core_bad_hydro_tuples():
    """The BEM database's C path (build.c set_hydro, hydro_db.c): every malformed tuple a
    ValueError, none a crash or a leak; the good one builds many times."""
    case = osom.cases.vessel_in_waves(hydro="bem", hydro_db=bem_synthetic.database(drift=True), nw=5)
    nodes, comps, fluid, sea, hydro = case.to_core()
    for _ in range(20):
        _core.Simulator(nodes, comps, fluid, sea, hydro).run(0.01, 0.01)
    bad = [hydro[:9], "no", tuple(np.zeros(3) for _ in range(10))]
    for i, v in ((0, np.array([1.0, np.nan] + [2.0] * 58)), (1, hydro[1][::-1].copy()), (2, np.zeros(7)),
                 (4, np.zeros(5)), (7, np.zeros((7, 7))), (9, np.full(36, np.inf)), (3, "x")):
        h = list(hydro)
        h[i] = v
        bad.append(tuple(h))
    for h in bad:
        with pytest.raises((ValueError, TypeError)):
            _core.Simulator(nodes, comps, fluid, sea, h)


def test_simulators_in_threads(case):
    ref = Simulator(case).run(0.02, 0.01).data
    out = [None] * 4

    def work(i):
        out[i] = Simulator(case).run(0.02, 0.01).data

    th = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in th:
        t.start()
    for t in th:
        t.join()
    for o in out:
        assert np.array_equal(o, ref)


# -- rhs / signals / set_state: shapes and values --------------------------------------

def _bad_states(n):
    return [
        np.zeros(n - 1),
        np.zeros(n + 1),
        np.zeros(0),
        np.zeros((n, 1)),
        np.zeros((1, n)),
        np.zeros((2, n)),
        np.float64(1.0),
        [],
    ]


def test_rhs_and_signals_wrong_shapes_raise(case):
    sim = Simulator(case)
    n = len(sim.state)
    for y in _bad_states(n):
        with pytest.raises(ValueError, match="shape"):
            sim.rhs(0.0, y)
        with pytest.raises(ValueError, match="shape"):
            sim.signals(0.0, y)
        with pytest.raises(ValueError, match="shape"):
            sim._core.rhs(0.0, y)
        with pytest.raises(ValueError, match="shape"):
            sim.set_state(y)
    # non-numeric content
    with pytest.raises((ValueError, TypeError)):
        sim._core.rhs(0.0, ["a"] * n)
    with pytest.raises((ValueError, TypeError)):
        sim._core.rhs(0.0, None)
    with pytest.raises(TypeError):
        sim._core.rhs("zero", sim.state)
    with pytest.raises(TypeError):
        sim._core.rhs(0.0)


def test_rhs_and_signals_non_finite_raise(case):
    sim = Simulator(case)
    y0 = sim.state
    for bad in (np.nan, np.inf, -np.inf):
        for i in (0, len(y0) // 2, len(y0) - 1):
            y = y0.copy()
            y[i] = bad
            with pytest.raises(ValueError, match="not finite") as e:
                sim.rhs(0.0, y)
            assert sim.state_names[i] in str(e.value)
            with pytest.raises(ValueError, match="not finite"):
                sim.signals(0.0, y)
            with pytest.raises(ValueError, match="not finite"):
                sim.set_state(y)
    with pytest.raises(ValueError, match="not finite"):
        sim.set_state(y0, t=float("nan"))
    # the failed calls left the simulator alone
    assert np.array_equal(sim.state, y0) and sim.t == 0.0


def test_rhs_accepts_any_layout_and_dtype(case):
    sim = Simulator(case)
    y0 = sim.state
    f = sim.rhs(0.0, y0)
    assert f.shape == y0.shape and np.all(np.isfinite(f))
    strided = np.empty(2 * len(y0))
    strided[::2] = y0
    assert np.array_equal(sim._core.rhs(0.0, strided[::2]), f)
    assert np.array_equal(sim._core.rhs(0.0, list(y0)), f)
    assert np.array_equal(sim._core.rhs(0.0, y0.astype(np.float32).astype(np.float64)),
                          sim._core.rhs(0.0, y0.astype(np.float32)))
    s = sim.signals(0.0, y0)
    assert set(s) == set(sim.signal_names) and all(math.isfinite(v) for v in s.values())
    # pure: rhs leaves the state and time alone
    assert np.array_equal(sim.state, y0) and sim.t == 0.0


def test_set_state_round_trip(case):
    sim = Simulator(case)
    y = sim.state * 1.0
    y[0] *= 1.01
    sim.set_state(y, t=0.5)
    assert sim.t == 0.5 and np.array_equal(sim.state, y)
    state = sim.state
    state[0] = -123.0                 # a copy: changing it does not touch the simulator
    assert sim.state[0] == y[0]
    with pytest.raises(TypeError):
        sim._core.set_state(0.0)
    with pytest.raises(TypeError):
        sim._core.set_state("t", y)


# -- inputs -----------------------------------------------------------------------------

def test_set_input_bad_names_and_values(case):
    sim = Simulator(case)
    names = sim.input_names
    for bad in ("nope", "", "valve.", ".u", "valve.u.x", "VALVE.U", "valve.u " ):
        with pytest.raises(ValueError, match="unknown input"):
            sim.set_input(bad, 1.0)
        with pytest.raises(ValueError, match="unknown input"):
            sim.get_input(bad)
    with pytest.raises(TypeError):
        sim._core.set_input(1, 1.0)
    with pytest.raises(TypeError):
        sim._core.set_input("x")
    for name in names:
        with pytest.raises(ValueError, match="not finite"):
            sim.set_input(name, float("nan"))
        with pytest.raises(ValueError, match="not finite"):
            sim.set_input(name, float("inf"))
        sim.set_input(name, 1e-6)
        assert sim.get_input(name) == 1e-6
        sim.set_input(name, 0.0)
    with pytest.raises((TypeError, ValueError)):
        sim.set_input(names[0] if names else "x", "abc")


# -- solver settings and run arguments --------------------------------------------------

def test_set_solver_arguments():
    sim = Simulator(osom.cases.relief_valve())
    with pytest.raises(ValueError, match="method"):
        sim._core.set_solver("magic")
    with pytest.raises(ValueError, match="rtol"):
        sim._core.set_solver("bdf", 0.0)
    with pytest.raises(ValueError, match="rtol"):
        sim._core.set_solver("bdf", float("nan"))
    with pytest.raises(ValueError, match="atol_scale"):
        sim._core.set_solver("bdf", 1e-6, -1.0)
    with pytest.raises(ValueError, match="h"):
        sim._core.set_solver("rk4", 1e-6, 1.0, 0.0)
    with pytest.raises(ValueError, match="h"):
        sim._core.set_solver("bdf", 1e-6, 1.0, float("inf"))
    with pytest.raises(ValueError, match="max_steps"):
        sim._core.set_solver("bdf", 1e-6, 1.0, 0.0, 0)
    for method, h in (("bdf", 0.0), ("adams", 0.0), ("rk4", 2e-6), ("euler", 1e-6), ("bdf", 1e-4), ("mri", 0.0)):
        sim._core.set_solver(method, 1e-6, 1.0, h, 100000)
        res = sim.run(sim.t + 2e-4, 1e-4)
        assert len(res) == 3 and np.all(np.isfinite(res.data))


def test_bad_run_arguments(case):
    sim = Simulator(case)
    with pytest.raises(ValueError, match="dt_out"):
        sim.run(0.1, 0.0)
    with pytest.raises(ValueError, match="dt_out"):
        sim.run(0.1, -1.0)
    with pytest.raises(ValueError, match="dt_out"):
        sim.run(0.1, float("nan"))
    with pytest.raises(ValueError, match="t_end"):
        sim.run(float("inf"), 0.1)
    with pytest.raises(ValueError, match="t_end"):
        sim.run(-1.0, 0.1)
    with pytest.raises(ValueError, match="rows"):
        sim.run(1e6, 1e-6)
    sim.step(0.01)
    with pytest.raises(ValueError, match="t_end"):
        sim.run(0.005, 0.001)                  # before the current time
    res = sim.run(0.01, 0.001)                 # zero span: one row
    assert len(res) == 1 and res.t[0] == pytest.approx(0.01)


# -- forced solver failure ----------------------------------------------------------------

def test_forced_solver_failure_keeps_rows(case):
    bad = case.with_params({"solver.max_steps": 5})
    sim = Simulator(bad)
    with pytest.raises(osom.SolverError) as e:
        sim.run(0.5, 0.01)
    err = e.value
    assert isinstance(err, RuntimeError)
    res = err.results
    assert res is not None and len(res) >= 1
    assert res.data.shape[1] == 1 + len(sim.state_names) + len(sim.signal_names)
    assert np.all(np.isfinite(res.data))
    assert res.t[0] == 0.0 and res.t[-1] <= err.t + 1e-12
    assert 0.0 <= err.t < 0.5 and sim.t == pytest.approx(err.t)
    assert "TOO_MUCH_WORK" in str(err) and "t =" in str(err)
    # the simulator survives: again with the same settings, then with sane ones
    with pytest.raises(osom.SolverError):
        sim.run(0.5, 0.01)
    sim._core.set_solver("bdf", 1e-6, 1.0, 0.0, 500000)
    t0 = sim.t
    res2 = sim.run(t0 + 0.02, 0.01)
    assert res2.t[0] == pytest.approx(t0) and np.all(np.isfinite(res2.data))


def test_forced_failure_many_times():
    bad = osom.cases.single_cylinder().with_params({"solver.max_steps": 5})
    for _ in range(20):
        with pytest.raises(osom.SolverError) as e:
            Simulator(bad).run(1.0, 0.1)
        assert len(e.value.results) >= 1
    with pytest.raises(osom.SolverError):
        Simulator(bad).step(0.1)


def test_multirate_solver_lifecycle(case):
    """ARKODE MRIStep: made, reset (set_state, breakpoints), replaced by CVODE and made
    again, out of range, and forced to fail (the simulator then sits at the last completed
    slow step, no later than the failure)."""
    sim = Simulator(case)
    with pytest.raises(ValueError, match="h_slow"):
        sim._core.set_solver("mri", 1e-6, 1.0, 0.0, 1000, 0.0)
    with pytest.raises(ValueError, match="h_slow"):
        sim._core.set_solver("mri", h_slow=float("nan"))
    sim._core.set_solver("mri", 1e-6, 1.0, 0.0, 500000, 0.005)
    res = sim.run(0.02, 0.01)
    assert len(res) == 3 and np.all(np.isfinite(res.data))
    steps = sim.stats()["steps"]
    sim.set_state(sim.state)                               # a restart: MRIStepReset
    res = sim.run(0.04, 0.01)
    assert np.all(np.isfinite(res.data)) and sim.stats()["steps"] > steps
    sim._core.set_solver("bdf")
    sim.run(0.05, 0.01)
    sim._core.set_solver("mri")
    res = sim.run(0.06, 0.01)
    assert np.all(np.isfinite(res.data))
    bad = Simulator(case.with_params({"solver.method": "mri", "solver.max_steps": 3}))
    with pytest.raises(osom.SolverError, match="MRIStep.*solver.max_steps = 3") as e:
        bad.run(0.5, 0.01)
    assert 0.0 <= bad.t <= e.value.t < 0.5 and np.all(np.isfinite(bad.state))
    assert len(e.value.results) >= 1 and np.all(np.isfinite(e.value.results.data))
    bad._core.set_solver("mri", 1e-6, 1.0, 0.0, 500000, 0.01)
    res = bad.run(bad.t + 0.02, 0.01)
    assert np.all(np.isfinite(res.data))


def test_assembled_jacobian_lifecycle(case):
    """The assembled Jacobian: with closed-form partials and with every component differenced
    alone, bad arguments, and runs with solver.jacobian = 'analytic' (dense or sparse matrix),
    restarted and replaced by another choice."""
    sim = Simulator(case)
    n = len(sim.jacobian_pattern()["states"])
    J = sim.jacobian()
    assert J.shape == (n, n) and np.all(np.isfinite(J))
    D = sim.jacobian(local_dq=True)
    assert D.shape == (n, n) and np.all(np.isfinite(D))
    with pytest.raises(ValueError):
        sim._core.jacobian(0.0, np.zeros(3))
    with pytest.raises(TypeError):
        sim._core.jacobian("t", sim.state)
    y = sim.state
    y[-1] = np.inf
    with pytest.raises(ValueError):
        sim._core.jacobian(0.0, y)
    sim._core.set_solver("bdf", jacobian="analytic")
    res = sim.run(0.05, 0.01)
    assert np.all(np.isfinite(res.data))
    sim.set_state(sim.state)
    res = sim.run(0.1, 0.01)
    assert np.all(np.isfinite(res.data)) and sim.stats()["jac_evals"] >= 1
    sim._core.set_solver("bdf", jacobian="sparse" if _core.have_sparse() else "dense")
    res = sim.run(0.15, 0.01)
    assert np.all(np.isfinite(res.data))
    with pytest.raises(ValueError, match="analytic"):
        sim._core.set_solver("bdf", jacobian="exact")


def test_assembled_jacobian_of_the_crane_operation():
    """The crane operation exercises what the small cases do not: the joint actuators'
    six-wide links, the crane vessel's nine-wide links (most of them skipped), the columns
    that wait for a higher-level source, and the sparse matrix."""
    case = osom.cases.crane_operation(hs=2.5, t_end=0.05)
    sim = Simulator(case.with_params({"solver.jacobian": "analytic"}))
    res = sim.run(dt_out=0.01)
    assert np.all(np.isfinite(res.data)) and res.stats["jac_evals"] >= 1
    for local in (False, True):
        J = sim.jacobian(local_dq=local)
        assert np.all(np.isfinite(J))


def test_fixed_step_divergence_is_a_solver_error():
    case = osom.cases.relief_valve().with_params({"solver.method": "euler", "solver.h": 1e-2})
    sim = Simulator(case)
    with pytest.raises(osom.SolverError, match="Euler") as e:
        sim.run(5.0, 0.05)
    assert len(e.value.results) >= 1


# -- pickling ---------------------------------------------------------------------------------

def test_pickle_simulator(case):
    sim = Simulator(case)
    sim.step(0.01)
    for name in sim.input_names[:1]:
        sim.set_input(name, 1e-5)
    for proto in range(2, pickle.HIGHEST_PROTOCOL + 1):
        blob = pickle.dumps(sim, protocol=proto)
        clone = pickle.loads(blob)
        assert isinstance(clone, Simulator) and clone is not sim
        assert clone.t == sim.t
        assert np.array_equal(clone.state, sim.state)
        assert clone.state_names == sim.state_names
        for name in sim.input_names:
            assert clone.get_input(name) == sim.get_input(name)
        a = clone.run(clone.t + 0.01, 0.005)
        assert np.all(np.isfinite(a.data))
    # the original is untouched by its clones
    assert sim.t == pytest.approx(0.01)
    # pickles of pickles
    c2 = pickle.loads(pickle.dumps(pickle.loads(pickle.dumps(sim))))
    assert np.array_equal(c2.state, sim.state)


def test_raw_core_simulator_is_not_picklable_silently():
    """The raw extension object has no pickle support of its own: it must refuse, not
    produce a broken object."""
    c = _core.Simulator(*osom.cases.relief_valve().to_core())
    with pytest.raises(TypeError):
        pickle.dumps(c)


# -- the raw constructor ----------------------------------------------------------------------

def _args():
    return osom.cases.relief_valve().to_core()


def test_core_constructor_bad_input():
    nodes, comps, fluid, _sea, _hydro = _args()
    bad_calls = [
        ((), TypeError),
        ((nodes,), TypeError),
        ((5, comps, fluid), TypeError),
        ((nodes, 5, fluid), TypeError),
        ((nodes, comps, 5), TypeError),
        ((nodes, comps, {"rho": "heavy"}), ValueError),
        ((nodes, comps, {"density": 870.0}), ValueError),
        ((nodes, comps, {"rho": float("nan")}), ValueError),
        ((nodes, comps, {1: 2.0}), TypeError),
        (([("tank", True, 0.0)], comps, fluid), TypeError),
        (([("tank", True, 0.0, "p")], comps, fluid), TypeError),
        (([(1, True, 0.0, 1e5)], comps, fluid), TypeError),
        ((nodes + [nodes[0]], comps, fluid), ValueError),                      # duplicate node
        ((nodes, comps + [comps[0]], fluid), ValueError),                      # duplicate component
        ((nodes, [("pump", "p", [0, 1], [], {}, {}, "extra")], fluid), TypeError),
        ((nodes, [("pump", "p", [0, 1], [], [], {})], fluid), TypeError),      # params not a dict
        ((nodes, [("nosuch", "p", [0, 1], [], {}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0], [], {}, {})], fluid), ValueError),        # port count
        ((nodes, [("pump", "p", [0, 1, 0, 1, 0], [], {}, {})], fluid), ValueError),  # too many
        ((nodes, [("pump", "p", [0, 7], [], {}, {})], fluid), ValueError),     # no such node
        ((nodes, [("pump", "p", [0, -1], [], {}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", ["a", 1], [], {}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", 3, [], {}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [0], {}, {})], fluid), ValueError),    # pump takes no links
        ((nodes, [("pump", "p", [0, 1], list(range(9)), {}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [], {"q_nom": "x"}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [], {"q_nom": [1.0, 2.0]}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [], {"q_nom": None}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [], {"q_nom": float("nan")}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [], {"nope": 1.0}, {})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [], {}, {"nope": 1.0})], fluid), ValueError),
        ((nodes, [("pump", "p", [0, 1], [], {}, {"volume": "x"})], fluid), (ValueError, TypeError)),
        ((nodes, [("controller", "c", [], [], {"schedule_t": list(range(17))}, {})], fluid), ValueError),
        ((nodes, [("controller", "c", [], [], {"schedule_t": [1.0, "a"]}, {})], fluid), ValueError),
    ]
    for args, exc in bad_calls:
        with pytest.raises(exc):
            _core.Simulator(*args)
    # messages name the parameter
    with pytest.raises(ValueError, match=r"p\.q_nom"):
        _core.Simulator(nodes, [("pump", "p", [0, 1], [], {"q_nom": -1.0}, {})], fluid)
    with pytest.raises(ValueError, match="nope"):
        _core.Simulator(nodes, [("pump", "p", [0, 1], [], {"nope": 1.0}, {})], fluid)
    with pytest.raises(ValueError, match="fluid.rho"):
        _core.Simulator(nodes, comps, {"rho": -1.0})


def test_core_double_init_and_uninitialised():
    nodes, comps, fluid, _sea, _hydro = _args()
    c = _core.Simulator(nodes, comps, fluid)
    with pytest.raises(RuntimeError, match="already"):
        c.__init__(nodes, comps, fluid)
    assert len(c.state) == len(c.state_names)    # still intact
    raw = _core.Simulator.__new__(_core.Simulator)
    for call in (lambda: raw.state, lambda: raw.t, lambda: raw.state_names,
                 lambda: raw.run(1.0, 0.1), lambda: raw.rhs(0.0, [0.0]), lambda: raw.stats(),
                 lambda: raw.set_input("x", 1.0), lambda: raw.initial_state()):
        with pytest.raises(RuntimeError, match="not initialised"):
            call()
    del raw
    # a failed __init__ leaves an unusable but safe object
    broken = _core.Simulator.__new__(_core.Simulator)
    with pytest.raises(ValueError):
        broken.__init__(nodes, [("nosuch", "p", [0, 1], [], {}, {})], fluid)
    with pytest.raises(RuntimeError):
        broken.state
    broken.__init__(nodes, comps, fluid)          # and can then be initialised properly
    assert len(broken.state) == len(broken.state_names)


def test_core_run_return_value():
    c = _core.Simulator(*_args())
    rec, err, t_fail, io_err, scene, stats = c.run(0.01, 0.005)
    assert io_err is None and scene is None and stats == c.stats()
    assert err is None and rec.shape == (3, 1 + len(c.state_names) + len(c.signal_names))
    assert rec.flags["C_CONTIGUOUS"] and rec.dtype == np.float64
    c.set_solver("bdf", 1e-6, 1.0, 0.0, 5)
    c.set_state(0.0, c.initial_state())
    rec, err, t_fail, io_err, scene, stats = c.run(0.5, 0.01)
    assert isinstance(err, str) and "CVODE" in err
    assert 1 <= rec.shape[0] < 51 and 0.0 <= t_fail < 0.5


# -- the wave bindings (waves.h) ---------------------------------------------------------

def _wave_args(n=40, seed=3):
    return _core.discretise(("jonswap", 2.0, 8.0, 3.3), "equal", n, 0.3, 3.0, True, "cos2s", 5.0, 3, 0.2, seed)


def test_wave_fields_built_evaluated_and_dropped():
    w, a, ph, d = _wave_args()
    ref = None
    for k in range(200):
        f = _core.WaveField(w, a, ph, d, 30.0 if k % 2 else math.inf)
        x = np.linspace(-50, 50, 17)
        eta = f.elevation(x, x * 0.5, np.full(17, 0.1 * k))
        p = f.pressure(x, x, np.abs(x) / 10, np.zeros(17), 1025.0)
        assert eta.shape == (17,) and np.all(np.isfinite(eta)) and np.all(np.isfinite(p))
        if k == 0:
            ref = eta
        del f
    assert f"{ref.sum():.3e}"
    # empty inputs, 2-d inputs, non-contiguous and integer inputs
    f = _core.WaveField(w, a, ph, d)
    assert f.elevation(np.empty(0), np.empty(0), np.empty(0)).shape == (0,)
    g = np.arange(12, dtype=np.int64).reshape(3, 4)
    assert f.elevation(g, g, g).shape == (3, 4)
    big = np.linspace(0, 10, 40)[::2]
    assert np.array_equal(f.elevation(big, big, big), f.elevation(big.copy(), big.copy(), big.copy()))
    assert f.n == len(w) and f.k.shape == w.shape and f.depth == math.inf and f.g == pytest.approx(9.81)
    gc.collect()


def test_wave_bindings_bad_input():
    w, a, ph, d = _wave_args()
    with pytest.raises(TypeError):
        _core.WaveField(w, a, ph)
    for bad in (lambda: _core.WaveField(w, a[:-1], ph, d),
                lambda: _core.WaveField(w, -a, ph, d),
                lambda: _core.WaveField([], [], [], []),
                lambda: _core.WaveField(w, a, ph, d, -1.0),
                lambda: _core.WaveField(w, a, ph, d, float("nan")),
                lambda: _core.WaveField("x", a, ph, d),
                lambda: _core.WaveField(np.full_like(w, np.nan), a, ph, d),
                lambda: _core.jonswap([1.0], -1.0, 8.0),
                lambda: _core.jonswap([[1.0, np.inf]], 1.0, 8.0),
                lambda: _core.jonswap(object(), 1.0, 8.0),
                lambda: _core.spectrum(("table", [0.1], [1.0]), 0.5),
                lambda: _core.spectrum(("table", [0.1, 0.2], [1.0]), 0.5),
                lambda: _core.spectrum(("nope", 1, 2), 0.5),
                lambda: _core.spectrum("jonswap", 0.5),
                lambda: _core.spectrum(("jonswap", "a", 8.0), 0.5),
                lambda: _core.spectrum_moment(("jonswap", 1.0, 8.0, 3.3), 1.0, 0.5),
                lambda: _core.spectrum_moment(("jonswap", 1.0, 8.0, 3.3), 0.1, 0.5, 9),
                lambda: _core.spreading("cos2s", 0.0, [0.0]),
                lambda: _core.spreading("none", 1.0, [0.0]),
                lambda: _core.wave_number([1.0], 0.0),
                lambda: _core.wave_number([-1.0]),
                lambda: _core.discretise(("jonswap", 1.0, 8.0, 3.3), "fft", 10, 0.1, 1.0, True, None, 1.0, 1, 0.0, 0),
                lambda: _core.discretise(("jonswap", 1.0, 8.0, 3.3), "equal", 0, 0.1, 1.0, True, None, 1.0, 1, 0.0, 0),
                lambda: _core.discretise(("jonswap", 1.0, 8.0, 3.3), "equal", 10, 0.1, 1.0, True, "x", 1.0, 1, 0.0, 0),
                lambda: _core.discretise(("jonswap", 1.0, 8.0, 3.3), "equal", 10, 0.1, 1.0, True, None, 1.0, 1, 0.0, -1),
                lambda: _core.discretise(("jonswap", 1.0, 8.0, 3.3), "equal", 10, 0.1, 1.0, True, None, 1.0, 1, 0.0, 2**64),
                lambda: _core.discretise(("jonswap", 1.0, 8.0, 3.3), "equal", 10, 0.1, 1.0, True, None, 1.0, 1, 0.0, 1.5),
                lambda: _core.discretise(("table", [0.1, 0.2], [0.0, 0.0]), "equal_energy", 10, 0.1, 0.2, True, None,
                                         1.0, 1, 0.0, 0),
                lambda: _core.rng_uniform(-1, 3),
                lambda: _core.rng_raw(0, -3)):
        with pytest.raises(ValueError):
            bad()
    f = _core.WaveField(w, a, ph, d)
    for bad in (lambda: f.elevation([0.0, 1.0], [0.0], [0.0, 1.0]),
                lambda: f.elevation([np.nan], [0.0], [0.0]),
                lambda: f.pressure([0.0], [0.0], [0.0], [0.0], -1.0),
                lambda: f.pressure([0.0], [0.0], [np.inf], [0.0])):
        with pytest.raises(ValueError):
            bad()
    with pytest.raises(RuntimeError, match="already"):
        f.__init__(w, a, ph, d)
    raw = _core.WaveField.__new__(_core.WaveField)
    for call in (lambda: raw.elevation([0.0], [0.0], [0.0]), lambda: raw.m0(), lambda: raw.k):
        with pytest.raises(RuntimeError, match="not initialised"):
            call()
    del raw
    with pytest.raises(TypeError):
        pickle.dumps(f)


def test_wave_fields_in_threads_and_pickled_seas():
    sea = osom.waves.Sea(hs=2.0, tp=8.0, nw=200, seed=5, spreading="cosn", nd=5)
    t = np.linspace(0, 300, 5000)
    ref = sea.elevation(10.0, -3.0, t)
    out = [None] * 4

    def job(i):
        out[i] = sea.elevation(10.0, -3.0, t)

    th = [threading.Thread(target=job, args=(i,)) for i in range(4)]
    for x in th:
        x.start()
    for x in th:
        x.join()
    assert all(np.array_equal(o, ref) for o in out)
    for _ in range(20):
        s2 = pickle.loads(pickle.dumps(sea))
        assert np.array_equal(s2.elevation(10.0, -3.0, t[:100]), ref[:100])
    table = osom.waves.Sea.from_spectrum(np.linspace(0.2, 3.0, 300), osom.waves.jonswap(np.linspace(0.2, 3.0, 300), 2, 8),
                                         nw=80, discretisation="equal_energy")
    assert abs(table.m0_components() / table.m0_spectrum() - 1) < 1e-12


def test_core_sea_argument_bad_input():
    """The sea tuple (omega, amplitude, phase, direction, depth) is checked, never crashes."""
    nodes, comps, fluid, *_ = _args()
    ok = ([0.8], [1.0], [0.0], [0.0], float("inf"))
    _core.Simulator(nodes, comps, fluid, ok)
    for bad in [(1, 2), ([0.8], [1.0], [0.0], [0.0, 1.0], float("inf")), ([], [], [], [], float("inf")),
                ([0.8], [-1.0], [0.0], [0.0], float("inf")), ([float("nan")], [1.0], [0.0], [0.0], 10.0),
                ([0.8], [1.0], [0.0], [0.0], -5.0), "sea"]:
        with pytest.raises((ValueError, TypeError)):
            _core.Simulator(nodes, comps, fluid, bad)


def test_poses_of_every_body(case):
    sim = Simulator(case)
    poses = sim.poses()
    for name, (R, r) in poses.items():
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and np.all(np.isfinite(r)), name
    with pytest.raises(ValueError):
        sim._core.poses(0.0, np.zeros(len(sim.state) + 1))


@pytest.mark.parametrize("detached", [True, False])
def test_scene_export_streams(tmp_path, detached):
    """The VTF writer, the writer thread and the ParaView series, both methods (run
    under ASan by .ci/asan.sh)."""
    case = osom.cases.crane_slewing(t_end=0.6, t_move=0.1, nw=10) if "nw" in \
        osom.cases.crane_slewing.__code__.co_varnames else osom.cases.crane_slewing(t_end=0.6, t_move=0.1)
    for method in ("transformations", "displacement"):
        res = Simulator(case).run(vtf=tmp_path / f"{method}.vtf", vtk=tmp_path / method, fps=20,
                                  vtf_method=method, vtf_detached=detached, carpet=(100, 50, 8, 4))
        assert res.stats["export"]["frames"] == 13
        assert (tmp_path / method / "scene.pvd").exists()
    with pytest.raises(OSError):
        Simulator(case).run(vtf=tmp_path / "no" / "x.vtf", vtf_detached=detached)


# -- one call at a time (issue 14, item 1) ------------------------------------------------

def _second_calls(sim, case, tmp):
    """Every call that reads or changes the data of a Simulator, each to be refused."""
    y0 = sim.initial_state()
    u = sim.input_names[0]
    return {
        "run": lambda: sim.run(0.5, 0.05),
        "run with export": lambda: sim.run(0.5, 0.05, vtf=tmp / "second.vtf"),
        "step": lambda: sim.step(0.01),
        "set_state": lambda: sim.set_state(y0, 0.0),
        "set_input": lambda: sim.set_input(u, 0.0),
        "get_input": lambda: sim.get_input(u),
        "rhs": lambda: sim.rhs(0.0, y0),
        "signals": lambda: sim.signals(0.0, y0),
        "jacobian": lambda: sim.jacobian(0.0, y0),
        "poses": lambda: sim.poses(0.0, y0),
        "state": lambda: sim.state,
        "t": lambda: sim.t,
        "stats": lambda: sim.stats(),
        "set_solver": lambda: sim._core.set_solver("bdf"),
        "pickle": lambda: pickle.dumps(sim),
        "core __init__": lambda: sim._core.__init__(*case.to_core()),
        "__init__": lambda: sim.__init__(case),
    }


@pytest.mark.parametrize("where", ["opening the export", "integrating"])
def test_a_second_call_on_a_running_simulator_raises_at_once(tmp_path, where):
    """Thread A runs the crane operation with a VTF export; thread B calls every method
    of the same Simulator meanwhile: each raises RuntimeError at once, and A's rows are
    exactly the ones it asked for (bitwise those of a run without export).  A is held by
    a FIFO (fifo_hold.py), so B's calls land inside A's call for certain: while A sets up
    its export with the GIL released (today's main let them through there: a segfault,
    a heap-buffer-overflow under ASan, or wrong rows), or while it integrates."""
    case = osom.cases.crane_operation(hs=0.0)
    t_end, dt = 1.0, 0.05
    ref = Simulator(case).run(t_end, dt)
    sim = Simulator(case)
    if where == "opening the export":
        hold = fh.StlHold(tmp_path / "payload.stl")
        kw = dict(stl={"vessel.payload": hold.path})
    else:
        hold = fh.VtuHold(tmp_path / "pv")
        kw = dict(vtk=tmp_path / "pv")
    a = fh.Background(lambda: sim.run(t_end, dt, vtf=tmp_path / "a.vtf", **kw))
    outcome = {}
    try:
        if where == "opening the export":
            hold.wait_reader()
        else:
            fh.wait_for(lambda: fh.has_geometry(tmp_path / "a.vtf"), "A's export to open")

        def second():
            for name, call in _second_calls(sim, case, tmp_path).items():
                t0 = time.monotonic()
                try:
                    call()
                    outcome[name] = "returned"
                except RuntimeError as e:
                    outcome[name] = (str(e), time.monotonic() - t0)
        b = fh.Background(second).join()
        assert b.error is None, b.error
    finally:
        hold.release()
        a.join()
    for name, got in outcome.items():
        assert got != "returned", f"{name} went through while another thread was running"
        msg, took = got
        assert ("already initialised" if name == "core __init__" else "already running") in msg, (name, msg)
        assert took < 5.0, (name, took)     # refused, not waited for (it does no work: microseconds)
    assert a.error is None, a.error
    res = a.result
    assert res.t[0] == 0.0 and res.t[-1] == t_end and len(res) == len(ref)
    assert np.array_equal(res.data, ref.data)
    assert not sim.running and sim.t == t_end
    assert sim.run(t_end + 0.1, dt).t[-1] == pytest.approx(t_end + 0.1)    # free again


def test_live_runs_started_stopped_and_dropped_in_every_state():
    """The paced run's thread, queue and claim (csrc/core/live.c, csrc/python/live_type.c):
    stopped paused, running, twice, dropped while running without a stop, and refused
    arguments straight to _core.Live; the Simulator is free after each."""
    sim = Simulator(osom.cases.single_cylinder())
    core = sim._core
    for bad, match in (((core, 1.0, 25.0, [10 ** 6], 4, math.inf, False), "signal index"),
                       ((core, 1.0, 25.0, [], 0, math.inf, False), "queue = 0"),
                       ((core, math.nan, 25.0, [], 4, math.inf, False), "speed = nan"),
                       ((core, 1.0, 25.0, [], 4, 0.0, False), "t_end = 0")):
        with pytest.raises(ValueError, match=match):
            _core.Live(*bad)
        assert not core.running
    for paused in (True, False):
        lv = _core.Live(core, 50.0, 200.0, [0, len(core.state_names)], 2, math.inf, paused)
        lv.step(); lv.step(); lv.step()
        lv.set_input(0, 1e-4) if core.input_names else None
        time.sleep(0.05)
        assert lv.wait(0, 1.0) >= 1
        rows = lv.pop()
        assert rows.shape[1] == 2 + 12 * 0 + 2 and len(rows) <= 2
        assert lv.latest() is not None
        rec, lags, err, stats = lv.stop()
        assert err is None and rec.shape[0] == len(lags) + 1 and lv.stop()[0].shape == rec.shape
        assert not lv.running and not core.running
        with pytest.raises(ValueError, match="input index"):
            lv.set_input(10 ** 6, 0.0)
    lv = _core.Live(core, 1.0, 25.0, [], 1, math.inf, False)
    time.sleep(0.05)
    del lv                        # dropped running: stops and joins in its deallocation
    gc.collect()
    assert not core.running and sim.run(sim.t + 0.01, 0.01).data.shape[0] == 2
    lv = _core.Live(core, 100.0, 1000.0, [], 4, sim.t + 0.05, False)   # ends by itself at t_end
    deadline = time.monotonic() + 10
    while lv.running and time.monotonic() < deadline:
        time.sleep(0.01)
    rec = lv.stop()[0]
    assert rec[-1, 0] == pytest.approx(sim.t, abs=1e-12) and not lv.running


def test_live_estop_sea_and_recording(tmp_path):
    """The e-stop (valve43's hold, the lists handed to C), the sea ramp (osom_sea_retune
    from the live thread) and the recording (CSV rows, frames, the VTF scene) in a paced
    run, with bad arguments straight to _core.Live, a torn CSV row and a replay."""
    sim = Simulator(osom.cases.single_cylinder())
    with sim.live(speed=50.0, fps=100.0, record=tmp_path / "c") as live:
        live.estop()
        time.sleep(0.05)
        assert live.stats()["estop"] and live.set_input("valve.hold", 0.0) is False
        live.estop(False)
        time.sleep(0.05)
        assert live.sea_elevation(0.0, 0.0, 1.0, 3, 0.0, 1.0, 3) is None         # no sea
    sim = Simulator(osom.cases.osom_crane(nw=10))
    prefix = tmp_path / "s"
    live = sim.live(speed=20.0, fps=50.0, record=prefix)
    live.set_sea(hs=1.0, ramp=0.2)
    live.set_dp(north=1.0)
    live.estop()
    time.sleep(0.3)
    live.estop(False)
    for bad in ((True, [10 ** 6], [], []), (True, [], [], [0, 1])):
        with pytest.raises(ValueError, match="estop"):
            live._live.estop(*bad)
    for args in (([1.0], [0.0], 1.0), (np.ones(10), np.zeros(10), math.nan), (np.full(10, -1.0), np.zeros(10), 1.0)):
        with pytest.raises(ValueError):
            live._live.set_sea(*args)
    # the live sea on a grid (osom_live_sea_grid) while the thread retunes it, and bad grids
    eta = live.sea_elevation(0.5, -10.0, 2.0, 7, 5.0, 3.0, 4)
    assert eta.shape == (4, 7) and np.isfinite(eta).all()
    for bad in ((0.0, 0.0, 1.0, 0, 0.0, 1.0, 1), (0.0, 0.0, 1.0, 5000, 0.0, 1.0, 5000)):
        with pytest.raises(ValueError, match="sea_grid"):
            live._live.sea_grid(*bad)
    time.sleep(0.2)
    res = live.stop()
    assert live._live.sea_grid(0.0, 0.0, 1.0, 2, 0.0, 1.0, 2).shape == (2, 2)     # stopped: the sea stays
    assert osom.Results.from_csv(f"{prefix}.csv").data.shape == res.data.shape
    with open(f"{prefix}.csv", "r+b") as f:           # a row torn by a killed writer
        f.truncate(os.path.getsize(f"{prefix}.csv") - 7)
    assert osom.Results.from_csv(f"{prefix}.csv").data.shape[0] == len(res) - 1
    assert osom.vtf.read(f"{prefix}.vtf").frames == len(res)
    with osom.live.replay(prefix, speed=100.0, fps=50.0) as rp:
        assert len(list(rp.frames(timeout=1.0))) == len(res) - 1
        # the recorded sea (PREFIX.sea: the start and the ramp) on a grid (WaveField.grid)
        eta = rp.sea_elevation(rp.latest().t, -10.0, 2.0, 7, 5.0, 3.0, 4)
        assert eta.shape == (4, 7) and np.isfinite(eta).all()
    with open(f"{prefix}.sea", "r+b") as f:           # a sea record torn by a killed writer
        f.truncate(os.path.getsize(f"{prefix}.sea") - 5)
    with osom.live.replay(prefix, speed=100.0, fps=50.0) as rp:
        assert rp.sea_elevation(0.1, 0.0, 1.0, 2, 0.0, 1.0, 2).shape == (2, 2)
    field = osom._core.WaveField([0.8], [1.0], [0.0], [0.0])
    for bad in ((0.0, 0.0, 1.0, 0, 0.0, 1.0, 1), (0.0, 0.0, 1.0, 5000, 0.0, 1.0, 5000)):
        with pytest.raises(ValueError, match="grid"):
            field.grid(*bad)
