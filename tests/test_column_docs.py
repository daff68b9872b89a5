"""Every recorded column says what it is (docs13): the C name table gives each state,
signal, output and input of every component type a one-line doc (csrc/base/comp.h's
osom_var_spec.doc), osom.component_types() carries it as the 4th item of each
(name, unit, scale, doc) tuple, Simulator.describe_columns() lists a run's columns with
their units and docs, and ``osom params CASE --columns`` prints them.  A new type
without docs fails the first test; a few docs are checked against what the code
computes."""
import json

import numpy as np
import pytest

import osom
from osom import _core
from osom.cli import main

SECTIONS = ("states", "signals", "outputs", "inputs")


def _entries():
    for tname, T in osom.component_types().items():
        for sect in SECTIONS:
            for e in T[sect]:
                yield tname, sect, e
    for sect, entries in _core.node_variables().items():
        for e in entries:
            yield "node", sect, e


def test_every_variable_of_every_type_has_a_doc():
    missing = [f"{t}.{s}.{e[0]}" for t, s, e in _entries()
               if len(e) != 4 or not isinstance(e[3], str) or not e[3].strip()]
    assert not missing, f"no doc in the C name table (osom_var_spec.doc): {missing}"
    # every section of every type was looked at, and the tuples keep their first three items
    n = sum(1 for _ in _entries())
    assert n > 500
    cyl = osom.component_types()["cylinder"]
    assert cyl["states"][0][:3] == ("x", "m", 1e-2)
    assert cyl["signals"][0][3].startswith("chamber A (piston side) pressure, absolute")


@pytest.fixture(scope="module")
def crane_run():
    sim = osom.Simulator(osom.cases.crane_operation())
    cols = sim.describe_columns()
    res = osom.Simulator(osom.cases.crane_operation()).run(t_end=0.1, dt_out=0.1)
    return cols, res


def test_crane_operation_columns_are_the_results(crane_run):
    cols, res = crane_run
    assert tuple(cols["name"]) == res.names
    assert len(cols) == 334                                   # the CSV's 335 columns less t
    assert list(cols["unit"]) == [res.units[n] for n in res.names]
    assert all(isinstance(d, str) and d.strip() for d in cols["doc"])
    assert set(cols["kind"]) == {"state", "signal"}
    assert tuple(cols.loc[cols["kind"] == "state", "name"]) == res.state_names
    by = dict(zip(cols["name"], cols["doc"]))
    assert by["vessel.slack"].startswith("number of slack wire segments")
    assert by["boom_ctrl.ie"].startswith("integral of the error r_f - y_f")
    assert by["dp.alloc_flag"].startswith("thrust allocation: 0 met")
    assert by["boom_a.p"].startswith("node pressure, absolute")
    u = dict(zip(cols["name"], cols["unit"]))
    assert u["boom_ctrl.r_f"] == "m" and u["slew_ctrl.r_f"] == "rad"          # [link] resolved


def test_params_columns_command(crane_run, capsys):
    cols, _ = crane_run
    assert main(["params", "crane_operation", "--columns", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == list(cols["name"])
    assert [(r["unit"], r["doc"]) for r in rows] == list(zip(cols["unit"], cols["doc"]))
    assert main(["params", "crane_operation", "--columns"]) == 0
    out = capsys.readouterr().out
    assert "vessel.tension_max" in out and "largest tension over the wire's segments" in out


def test_params_states_use_the_docs(capsys):
    assert main(["params", "single_cylinder", "--states", "--format", "json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    doc = rows["controller.init.r_f"]["doc"]
    assert doc.startswith("initial r_f: filtered reference") and "initial r_f (None" not in doc


def test_docs_match_what_the_code_computes():
    """A few docs against the numbers of a short single_cylinder run (cheap closed forms)."""
    case = osom.cases.single_cylinder()
    res = osom.Simulator(case).run(t_end=2.0, dt_out=0.1)
    g = {n: res.data[:, 1 + i] for i, n in enumerate(res.names)}
    types = osom.component_types()
    doc = {(t, e[0]): e[3] for t, T in types.items() for s in ("signals",) for e in T[s]}
    # "chamber A (piston side) pressure, absolute: its port node's pressure"
    assert "chamber A (piston side) pressure, absolute" in doc[("cylinder", "p_a")]
    np.testing.assert_array_equal(g["cylinder.p_a"], g["cyl_a.p"])
    np.testing.assert_array_equal(g["cylinder.p_b"], g["cyl_b.p"])
    # "chamber A volume, v0_a + A_a x"
    cyl = case.component("cylinder")
    p = {s["name"]: cyl.params.get(s["name"], s["default"]) for s in types["cylinder"]["params"]}
    aa = np.pi / 4 * p["d_piston"] ** 2
    np.testing.assert_allclose(g["cylinder.v_a"], p["v0_a"] + aa * g["cylinder.x"], rtol=1e-12)
    # "hydraulic force on the piston, p_a A_a - p_b A_b - p_tank (A_a - A_b)"
    ab = np.pi / 4 * (p["d_piston"] ** 2 - p["d_rod"] ** 2)
    f = g["cylinder.p_a"] * aa - g["cylinder.p_b"] * ab - case.fluid.p_tank * (aa - ab)
    np.testing.assert_allclose(g["cylinder.f_hyd"], f, rtol=1e-9, atol=1e-6)
    # the controller: "filtered reference (the state r_f)", "control error r_f - y_f"
    np.testing.assert_array_equal(g["controller.ref_f"], g["controller.r_f"])
    np.testing.assert_array_equal(g["controller.meas_f"], g["controller.y_f"])
    np.testing.assert_allclose(g["controller.error"], g["controller.r_f"] - g["controller.y_f"], rtol=0, atol=1e-15)
    # the pump: "net hydraulic power delivered to the circuit, q (p_out - p_in)" (the in port is the tank)
    np.testing.assert_allclose(g["pump.power"], g["pump.q"] * (g["pump_out.p"] - case.fluid.p_tank), rtol=1e-12)
    assert "absolute: the out node's pressure" in doc[("pump", "p_out")]
    np.testing.assert_array_equal(g["pump.p_out"], g["pump_out.p"])
    # the accumulator: "oil volume held, volume - v_gas"
    acc = case.component("accumulator")
    v0 = acc.params.get("volume", next(s["default"] for s in types["accumulator"]["params"] if s["name"] == "volume"))
    np.testing.assert_allclose(g["accumulator.v_oil"], v0 - g["accumulator.v_gas"], rtol=0, atol=1e-15)
    # the 4/3 valve's P and T volumes integrate its path flows: its states start at 0
    assert g["valve.volume_p"][0] == 0.0


def test_crane_docs_match_the_run(crane_run):
    """The crane vessel's: slack is a count; energy = kinetic + potential; q1_ref_f is
    the filtered reference and the controller's error is r_f - y_f."""
    _, res = crane_run
    g = {n: res.data[:, 1 + i] for i, n in enumerate(res.names)}
    assert np.all(g["vessel.slack"] == np.round(g["vessel.slack"])) and np.all(g["vessel.slack"] >= 0)
    np.testing.assert_allclose(g["vessel.energy"], g["vessel.kinetic_energy"] + g["vessel.potential_energy"],
                               rtol=1e-12)
    assert np.all(g["vessel.tension_max"] >= g["vessel.tension"] - 1e-9)
    # "force of the wire on the crane tip": the top segment's tension along it, pulling the tip down
    hook = np.sqrt(g["vessel.hook_N"] ** 2 + g["vessel.hook_E"] ** 2 + g["vessel.hook_D"] ** 2)
    np.testing.assert_allclose(hook, g["vessel.tension"], rtol=1e-12)
    assert np.all(g["vessel.hook_D"] > 0)
    np.testing.assert_allclose(g["boom_ctrl.error"], g["boom_ctrl.r_f"] - g["boom_ctrl.y_f"], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(g["boom_cyl.p_a"], g["boom_a.p"])


def test_the_fmus_variables_carry_the_column_docs():
    """The FMU's modelDescription.xml describes each output and input with its doc from the C
    name tables (what Simulator.describe_columns() and component_types() give), after the
    kind of variable.  Seen failing: every output's description was "recorded state NAME",
    every input's "external input, held over a step", with nothing on what they are."""
    import xml.etree.ElementTree as ET
    from osom import fmu
    case = osom.cases.single_cylinder()
    cols = osom.Simulator(case).describe_columns().set_index("name")["doc"]
    for version in ("2.0", "3.0"):
        root = ET.fromstring(fmu.model_description(case, fmu.describe(case), fmi_version=version))
        desc = {v.get("name"): v.get("description") for v in root.iter() if v.get("valueReference") is not None}
        assert desc["cylinder.x"] == f"recorded state cylinder.x: {cols['cylinder.x']}"
        assert desc["cylinder.p_a"] == f"recorded signal cylinder.p_a: {cols['cylinder.p_a']}"
        u = dict((n, d) for n, _u, _s, d in osom.component_types()["valve43"]["inputs"])["u"]
        assert desc["valve.u"] == f"external input, held over a step: {u}"
        # the signal named as the input (exported as valve.u.signal) keeps its own doc
        assert desc["valve.u.signal"] == f"recorded signal valve.u: {cols['valve.u']}" != desc["valve.u"]
