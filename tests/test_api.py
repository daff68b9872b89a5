"""The Python contract: cases, parameters, errors, results, pickling, sweeps, memory."""
import math
import pickle
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import osom
from osom import Simulator


def test_contract_basics():
    case = osom.cases.single_cylinder(load=30e3)
    case = case.with_params({"accumulator.volume": 0.4})
    assert case.component("accumulator").params["volume"] == 0.4
    sim = osom.Simulator(case)
    res = sim.run(12.0, dt_out=0.01)
    assert res.t[0] == 0.0 and res.t[-1] == pytest.approx(12.0)
    assert len(res.t) == 1201
    assert res.units["cylinder.p_a"] == "Pa" and res.units["cylinder.x"] == "m"
    df = res.to_dataframe()
    assert list(df.columns) == list(res.names) and df.index.name == "t"
    ds = res.to_xarray()
    assert ds["cylinder.x"].attrs["units"] == "m"
    assert sim.t == pytest.approx(12.0)
    assert len(sim.state) == len(sim.state_names)
    assert "valve.u" in sim.input_names


def test_factory_argument_rebuilds_case_and_keeps_overrides():
    case = osom.cases.single_cylinder().with_params({"accumulator.volume": 0.3})
    c2 = case.with_params({"load": 20e3})
    assert c2.component("cylinder").params["load"] == 20e3
    assert c2.component("accumulator").params["volume"] == 0.3
    assert c2.node("cyl_a").p0 < case.node("cyl_a").p0     # equilibrium pressure recomputed


def test_unknown_parameter_names_a_suggestion():
    case = osom.cases.single_cylinder()
    with pytest.raises(ValueError, match=r"accumulator\.volume"):
        case.with_params({"accumulator.volme": 0.4})
    with pytest.raises(ValueError, match="unknown parameter"):
        case.with_params({"nonsense": 1})


@pytest.mark.parametrize("key,value,needle", [
    ("accumulator.volume", 0.0, "accumulator.volume"),
    ("accumulator.volume", -0.1, "accumulator.volume"),
    ("cylinder.d_piston", 0.0, "cylinder.d_piston"),
    ("cylinder.m_piston", -5.0, "cylinder.m_piston"),
    ("cylinder.v0_a", 0.0, "cylinder.v0_a"),
    ("valve.area_max", -1e-3, "valve.area_max"),
    ("cylinder.load", float("nan"), "cylinder.load"),
    ("supply.volume", 0.0, "supply"),
    ("supply.volume", float("nan"), "supply"),
    ("fluid.beta", -1.0, "fluid.beta"),
    ("fluid.rho", float("nan"), "fluid.rho"),
    ("cylinder.x_init", 3.0, "x_init"),
    ("check.p_open", 0.5e5, "p_open"),
])
def test_bad_values_raise_value_error_naming_parameter_and_range(key, value, needle):
    with pytest.raises(ValueError, match=needle) as e:
        osom.cases.single_cylinder().with_params({key: value})
    msg = str(e.value)
    assert ("allowed" in msg) or ("must" in msg)


def test_stroke_shorter_than_target():
    with pytest.raises(ValueError, match="stroke"):
        osom.cases.single_cylinder(target=3.0, stroke=2.5)
    with pytest.raises(ValueError, match="stroke"):
        osom.cases.single_cylinder().with_params({"target": 2.6})


def test_bad_run_arguments():
    sim = Simulator(osom.cases.relief_valve())
    with pytest.raises(ValueError, match="dt_out"):
        sim.run(1.0, 0.0)
    with pytest.raises(ValueError, match=r"t_end = nan is out of range: allowed \[0, inf\) s"):
        sim.run(float("nan"), 0.01)
    with pytest.raises(ValueError, match="shape"):
        sim.rhs(0.0, np.zeros(3))
    with pytest.raises(ValueError, match="not finite"):
        y = sim.state
        y[0] = np.nan
        sim.set_state(y)
    with pytest.raises(ValueError, match="unknown input"):
        sim.set_input("nope.u", 1.0)
    with pytest.raises(ValueError, match="method"):
        Simulator(osom.cases.relief_valve().with_params({"solver.method": "magic"}))


def test_solver_failure_keeps_results():
    """Force CVODE to give up (at most 20 internal steps per output interval, too few for
    the valve opening at 10 s): SolverError carries the failure time and every row
    computed before it."""
    settled = Simulator(osom.cases.single_cylinder())
    settled.step(9.5)
    sim = Simulator(osom.cases.single_cylinder().with_params({"solver.max_steps": 20}))
    sim.set_state(settled.state, settled.t)
    with pytest.raises(osom.SolverError) as e:
        sim.run(30.0, 0.01)
    err = e.value
    assert 9.5 < err.t < 30.0
    res = err.results
    assert len(res) > 10 and res.t[-1] <= err.t + 1e-12
    assert res.t[0] == pytest.approx(9.5)
    assert np.all(np.isfinite(res["cylinder.x"]))
    assert "t =" in str(err)


def test_rhs_is_the_integrated_function():
    """sim.rhs at the initial state equals a centred difference of a short run."""
    case = osom.cases.variable_pump(accumulator_volume=0.0).with_params({"solver.rtol": 1e-10})
    sim = Simulator(case)
    y0 = sim.state
    f = sim.rhs(0.0, y0)
    h = 1e-6
    res = sim.run(h, h)
    fd = (res.states[-1] - y0) / h
    i = sim.state_names.index("line.p")
    assert fd[i] == pytest.approx(f[i], rel=1e-6)


def test_pickle_round_trip_continues_identically():
    """A pickle holds the case, time, state and inputs.  The clone restarts the solver, so it
    continues bit for bit like the original restarted at the same state, and within the
    solver tolerance of the original continuing its own step history."""
    sim = Simulator(osom.cases.single_cylinder())
    sim.step(11.0)
    clone = pickle.loads(pickle.dumps(sim))
    assert clone.t == sim.t
    assert np.array_equal(clone.state, sim.state)
    restarted = Simulator(sim.case)
    restarted.set_state(sim.state, sim.t)
    a = sim.run(13.0, 0.5)
    b = clone.run(13.0, 0.5)
    c = restarted.run(13.0, 0.5)
    assert np.array_equal(b.data, c.data)
    i = a.names.index("cylinder.x") + 1
    assert np.allclose(a.data[:, i], b.data[:, i], rtol=1e-4, atol=1e-5)


def test_set_state_and_step():
    sim = Simulator(osom.cases.single_cylinder())
    y0 = sim.state
    sim.step(11.0)
    assert sim.t == pytest.approx(11.0)
    sim.set_state(y0, t=0.0)
    assert sim.t == 0.0 and np.array_equal(sim.state, y0)


def test_manual_valve_input_moves_the_piston():
    """With the controller's gain at zero the valve follows set_input('valve.u')."""
    sim = Simulator(osom.cases.single_cylinder(kp=0.0))
    sim.set_input("valve.u", 2e-3)
    res = sim.run(3.0, 0.1)
    assert res["cylinder.x"][-1] > 0.3
    assert sim.get_input("valve.u") == 2e-3


def _metric(res):
    return {"x_max": float(res["cylinder.x"].max()), "p_peak": float(res["cylinder.p_a"].max())}


def test_sweep_process_pool_and_thread_executor_agree():
    case = osom.cases.single_cylinder(t_end=14.0)
    grid = {"load": [10e3, 20e3]}
    a = osom.sweep(case, grid, metrics=_metric, progress=False, max_workers=2)
    with ThreadPoolExecutor(2) as ex:
        b = osom.sweep(case, grid, metrics=_metric, executor=ex, progress=False)
    assert list(a.load) == [10e3, 20e3]
    assert np.array_equal(a.x_max.values, b.x_max.values)
    assert np.array_equal(a.p_peak.values, b.p_peak.values)
    assert a.error.isna().all()


def test_sweep_validates_grid_before_running_and_keeps_failed_rows():
    case = osom.cases.single_cylinder(t_end=12.0)
    with pytest.raises(ValueError, match="accumulator.volume"):
        osom.sweep(case, {"accumulator.volume": [0.2, -1.0]}, progress=False)
    with pytest.raises(ValueError, match="unknown parameter"):
        osom.sweep(case, {"lod": [1.0]}, progress=False)
    df = osom.sweep(case, {"solver.max_steps": [500000, 20]}, metrics=_metric, progress=False,
                    executor=ThreadPoolExecutor(1))
    assert df.error.isna().iloc[0]
    assert "CVODE" in df.error.iloc[1]
    assert np.isfinite(df.x_max.iloc[0])


def _rss_kb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def test_thousands_of_simulators_keep_memory_flat():
    """3000 simulators built, run and dropped: resident memory grows by less than 20 MB
    after the first 300 (allocator warm-up)."""
    case = osom.cases.single_cylinder(t_end=0.2)
    for _ in range(300):
        Simulator(case).run(0.2, 0.1)
    before = _rss_kb()
    for _ in range(2700):
        Simulator(case).run(0.2, 0.1)
    assert _rss_kb() - before < 20_000


def test_several_simulators_in_threads_give_identical_results():
    case = osom.cases.single_cylinder(t_end=12.0)
    ref = Simulator(case).run(12.0, 0.1).data
    with ThreadPoolExecutor(2) as ex:
        outs = list(ex.map(lambda _: Simulator(case).run(12.0, 0.1).data, range(4)))
    for o in outs:
        assert np.array_equal(o, ref)


def test_component_name_table_exposed():
    types = osom.component_types()
    assert {"pump", "accumulator", "check_valve", "relief_valve", "compensator", "valve43",
            "cylinder", "motor", "pipe", "controller"} <= set(types)
    p = {q["name"]: q for q in types["cylinder"]["params"]}
    assert p["d_piston"]["unit"] == "m" and p["d_piston"]["lo_open"]


def test_cli_run_writes_results_summary_and_plots(tmp_path):
    """`osom run` prints a summary, and writes the CSV, the JSON summary and the plots (the
    README's main command, on a short run)."""
    import json
    from osom.cli import main
    assert main(["run", "osom_vessel", "--t-end", "20", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "osom_vessel_summary.json").read_text())
    assert summary["vessel horizontal excursion from the start max [m]"] < 1.0
    assert (tmp_path / "osom_vessel.csv").stat().st_size > 1000
    assert {p.name for p in (tmp_path / "plots").iterdir()} == {
        "osom_vessel_position.png", "osom_vessel_attitude.png", "osom_vessel_dp.png"}
    assert main(["run", "single_cylinder", "--t-end", "12", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "plots" / "single_cylinder_cylinder.png").exists()
    assert main(["run", "single_cylinder", "--set", "lod=3", "--out", str(tmp_path)]) == 2
    assert main(["run", "single_cylinder", "--set", "load=-5", "--out", str(tmp_path)]) == 2
