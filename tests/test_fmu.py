"""osom.fmu: a case as an FMI 2.0 co-simulation FMU, run by FMPy (issue 19).

The FMU's library advances the same integrator to each communication point the way
``Simulator.run`` advances to each output row (CVODE's dense output between its own steps,
which the grid does not change; the input breakpoints stop both), so on the same grid the
FMU's outputs are osom's rows bit for bit: the tests assert equality, not a tolerance.  The
one place they differ is a restored FMU state: restoring restarts the integrator, as
``Simulator.set_state`` does, so a restored run equals osom's run restarted at the same point
(bit for bit) and the uninterrupted run to the solver's tolerance (see that test).
"""
from __future__ import annotations

import copy
import json
import os
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import osom
from osom import fmu

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE  # noqa: E402
from fmpy.fmi3 import FMU3Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

T_END, DT = 12.0, 0.01          # the lift starts at t_lift = 10 s: 2 s of motion


@pytest.fixture(scope="module", params=["2.0", "3.0"])
def cylinder(request, tmp_path_factory):
    case = osom.cases.single_cylinder(t_end=T_END)
    path = fmu.export(case, tmp_path_factory.mktemp("fmu") / "single_cylinder.fmu", fmi_version=request.param)
    return case, path


class Slave:
    """One FMU instance (FMI 2.0 or 3.0) through FMPy's low-level API, with the messages
    its logger got.  ``unzipped``: an FMU already extracted there."""

    def __init__(self, path, tmpdir, name="a", unzipped=None, instantiate=True):
        self.md = read_model_description(str(path))
        self.v3 = self.md.fmiVersion == "3.0"
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]
        self.messages = []
        self.dir = unzipped or extract(str(path), unzipdir=str(tmpdir / name))
        kw = dict(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier,
                  instanceName=name)
        self.s = FMU3Slave(**kw) if self.v3 else FMU2Slave(**kw)
        if instantiate:
            self.instantiate()

    def instantiate(self):
        if self.v3:
            self.s.instantiate(logMessage=lambda env, status, category, message:
                               self.messages.append(message.decode()))
            return
        def log(env, instance, status, category, message):
            self.messages.append(message.decode())
        self._cb = fmi2CallbackFunctions()
        self._cb.logger = fmi2CallbackLoggerTYPE(log)
        self._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        self.s.instantiate(callbacks=self._cb)

    def enter_init(self):
        if self.v3:
            self.s.enterInitializationMode(startTime=0.0)
        else:
            self.s.setupExperiment(startTime=0.0)
            self.s.enterInitializationMode()

    def set(self, params):
        (self.s.setFloat64 if self.v3 else self.s.setReal)([self.vr[k] for k in params], list(params.values()))

    def start(self, **params):
        self.enter_init()
        if params:
            self.set(params)
        self.s.exitInitializationMode()
        self.t = 0.0
        return self

    def get(self, names=None):
        names = self.outputs if names is None else names
        return np.array((self.s.getFloat64 if self.v3 else self.s.getReal)([self.vr[n] for n in names]))

    def run(self, t_end, dt=DT, names=None):
        """Rows of the outputs at t, t + dt, ... up to t_end (the grid of Simulator.run)."""
        n = int(round((t_end - self.t) / dt))
        t0, rows = self.t, [self.get(names)]
        for k in range(1, n + 1):
            t = t_end if k == n else t0 + k * dt
            self.s.doStep(self.t, t - self.t)
            self.t = t
            rows.append(self.get(names))
        return np.array(rows)

    def save(self) -> bytes:
        state = self.s.getFMUState() if self.v3 else self.s.getFMUstate()
        blob = self.s.serializeFMUState(state) if self.v3 else self.s.serializeFMUstate(state)
        (self.s.freeFMUState if self.v3 else self.s.freeFMUstate)(state)
        return blob

    def restore(self, blob: bytes, t: float) -> None:
        state = self.s.deserializeFMUState(blob) if self.v3 else self.s.deSerializeFMUstate(blob)
        (self.s.setFMUState if self.v3 else self.s.setFMUstate)(state)
        (self.s.freeFMUState if self.v3 else self.s.freeFMUstate)(state)
        self.t = t

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def _osom_rows(res, names):
    return np.column_stack([res[n] for n in names])


def _out_names(slave):
    """The outputs' osom names (a signal named as a parameter is NAME.signal in the FMU)."""
    return [n[:-len(".signal")] if n.endswith(".signal") else n for n in slave.outputs]


def test_model_description_validates_and_declares_the_name_table(cylinder, tmp_path):
    case, path = cylinder
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    by = {v.name: v for v in md.modelVariables}
    load = by["cylinder.load"]
    assert (load.causality, load.variability, load.unit, float(load.start)) == ("parameter", "fixed", "kg", 30e3)
    spec = next(p for p in osom.component_types()["cylinder"]["params"] if p["name"] == "load")
    assert load.description == spec["doc"] and float(load.max) == spec["hi"]
    assert by["controller.schedule_x[1]"].start == "2.0"          # the target, entry 1 of the schedule
    sim = osom.Simulator(case)
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert len(outs) == len(sim.state_names) + len(sim.signal_names)
    assert by["cylinder.x"].unit == "m" and by["supply.volume.signal"].causality == "output"
    assert {v.name for v in md.modelVariables if v.causality == "input"} == set(sim.input_names)
    # the inputs carry the name table's units and allowed ranges (valve.hold in [0, 1], the
    # controller's reference offset in the unit of the output it controls, the piston's m),
    # and start at the value the model starts with
    assert (by["valve.hold"].unit, float(by["valve.hold"].min), float(by["valve.hold"].max)) == ("-", 0.0, 1.0)
    assert by["cylinder.f_ext"].unit == "N" and by["cylinder.f_ext"].min is None
    assert by["controller.ref_offset"].unit == "m"
    assert all(float(by[n].start) == sim.get_input(n) for n in sim.input_names)
    assert {u.name for u in md.unitDefinitions} >= {"kg", "m", "Pa", "m^3/s"}
    # the GUID is the description's: another load, another GUID
    other = fmu.export(case.with_params(load=20e3), tmp_path / "other.fmu", fmi_version=md.fmiVersion)
    assert read_model_description(str(other)).guid != md.guid
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    platform = {"2.0": "linux64", "3.0": "x86_64-linux"}[md.fmiVersion]
    assert f"binaries/{platform}/single_cylinder.so" in names and "resources/case.osom" in names
    if md.fmiVersion == "3.0":
        assert by["time"].causality == "independent"
    assert "documentation/licenses/fmi-standard.txt" in names


def test_simulate_fmu_equals_osom_run(cylinder):
    """FMPy's own co-simulation loop on the case's grid gives osom's rows bit for bit."""
    case, path = cylinder
    names = ["cylinder.x", "cylinder.v", "cyl_a.p", "supply.p", "valve.u.signal", "supply.volume.signal"]
    r = fmpy.simulate_fmu(str(path), stop_time=T_END, output_interval=DT, output=names)
    res = osom.Simulator(case).run(T_END, dt_out=DT)
    assert len(r) == len(res["cylinder.x"])
    assert np.array_equal(np.column_stack([r[n] for n in names]), _osom_rows(res, [n.replace(".signal", "")
                                                                                  for n in names]))
    assert res["cylinder.x"][-1] > 0.1             # it did lift


def test_every_output_equals_osom_and_a_parameter_acts_as_with_params(cylinder, tmp_path):
    case, path = cylinder
    a = Slave(path, tmp_path).start(**{"cylinder.load": 20e3})
    rows = a.run(T_END)
    a.close()
    names = _out_names(a)
    lighter = osom.Simulator(case.with_params({"cylinder.load": 20e3})).run(T_END, dt_out=DT)
    assert np.array_equal(rows, _osom_rows(lighter, names))
    default = osom.Simulator(case).run(T_END, dt_out=DT)
    assert not np.array_equal(rows, _osom_rows(default, names))     # the load changed the run


def test_restored_state_continues_as_the_run_does(cylinder, tmp_path):
    """Save the state at 10.5 s (in the lift), run on to 12 s, restore, run again.

    The restored run restarts the integrator at 10.5 s (first step 1e-9 s), as osom's
    ``set_state`` does: it equals osom's run restarted there bit for bit, and the
    uninterrupted run to the solver's tolerance: rtol = 1e-6 on a rod position of order
    1 m with a 2 m stroke; the bound 1e-4 m is 100 rtol, the local errors of the steps
    after the restart accumulated over 1.5 s (measured 2.4e-6 m)."""
    case, path = cylinder
    t1, names = 10.5, ["cylinder.x", "cylinder.v", "cyl_a.p"]
    a = Slave(path, tmp_path).start()
    a.run(t1, names=names)
    blob = a.save()
    straight = a.run(T_END, names=names)
    a.restore(blob, t1)
    again = a.run(T_END, names=names)
    a.close()
    sim = osom.Simulator(case)
    sim.run(t1, dt_out=DT)
    sim.set_state(sim.state, t=sim.t)            # osom's restart at the same point
    ref = _osom_rows(sim.run(T_END, dt_out=DT), names)
    assert np.array_equal(again, ref)
    assert np.max(np.abs(again[:, 0] - straight[:, 0])) < 1e-4
    assert not np.array_equal(again, straight)   # it was a restart, not a replay


def test_a_bad_parameter_is_the_python_message_and_an_error_status(cylinder, tmp_path):
    case, path = cylinder
    bad = copy.deepcopy(case)
    bad.component("cylinder").params["d_piston"] = -1.0
    with pytest.raises(ValueError) as e:
        osom.Simulator(bad)
    a = Slave(path, tmp_path)
    a.enter_init()
    a.set({"cylinder.d_piston": -1.0})
    with pytest.raises(Exception, match="ExitInitializationMode failed with status 3"):
        a.s.exitInitializationMode()
    assert str(e.value) in a.messages
    with pytest.raises(Exception):               # no step after a failed initialisation
        a.s.doStep(0.0, DT)
    a.s.freeInstance()


def test_an_input_outside_its_range_is_refused_as_simulator_set_input_refuses_it(cylinder, tmp_path):
    """An input's allowed range is the name table's (valve.hold, the e-stop's spool hold, in
    [0, 1]): set through FMI after initialisation it is refused with an error status and
    Simulator.set_input's message; set before, initialisation fails with it; 1.0 is taken."""
    case, path = cylinder
    with pytest.raises(ValueError) as e:
        osom.Simulator(case).set_input("valve.hold", 2.0)
    a = Slave(path, tmp_path).start()
    with pytest.raises(Exception, match="status 3"):
        a.set({"valve.hold": 2.0})
    assert str(e.value) in a.messages[-1], (str(e.value), a.messages[-1:])
    a.s.freeInstance()
    b = Slave(path, tmp_path, name="b")
    b.enter_init()
    b.set({"valve.hold": 2.0})
    with pytest.raises(Exception, match="status 3"):
        b.s.exitInitializationMode()
    assert str(e.value) in b.messages[-1]
    b.s.freeInstance()
    c = Slave(path, tmp_path, name="c").start()
    c.set({"valve.hold": 1.0})
    assert np.isfinite(c.run(1.0, names=["cylinder.x"])).all()
    c.s.terminate()
    c.s.freeInstance()


def test_fmu_runs_without_sundials_on_the_library_path(cylinder, tmp_path):
    """The FMU's library needs no libsundials (linked in): ldd lists none, SuiteSparse's KLU
    comes from the FMU's own folder, and a process without osom that simulates the FMU maps
    no libsundials at all."""
    _, path = cylinder
    unzipped = extract(str(path), unzipdir=str(tmp_path / "x"))
    platform = {"2.0": "linux64", "3.0": "x86_64-linux"}[read_model_description(str(path)).fmiVersion]
    lib = os.path.join(unzipped, "binaries", platform, "single_cylinder.so")
    ldd = subprocess.run(["ldd", lib], capture_output=True, text=True, check=True).stdout
    assert "libsundials" not in ldd and "not found" not in ldd
    for line in ldd.splitlines():
        if "libklu" in line:
            assert os.path.join(unzipped, "binaries", platform) in line
    code = (f"import fmpy, json\n"
            f"maps = []\n"
            f"def seen(t, rec):\n"
            f"    maps.append(open('/proc/self/maps').read())\n"      # while the FMU is loaded
            f"    return True\n"
            f"r = fmpy.simulate_fmu({str(path)!r}, stop_time=1.0, output_interval=0.1, output=['cylinder.x'],\n"
            f"                      step_finished=seen)\n"
            f"print(json.dumps([len(r), 'libsundials' in maps[-1], 'single_cylinder.so' in maps[-1]]))\n")
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "LD_PRELOAD")}
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, env=env, check=True)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [11, False, True]


def test_cli_writes_the_fmu_with_sets(tmp_path, capsys):
    from osom.cli import main
    out = tmp_path / "sc.fmu"
    assert main(["fmu", "single_cylinder", "--set", "load=20e3", "--set", "t_end=2", "-o", str(out),
                 "--fmi-version", "3.0"]) == 0
    md = read_model_description(str(out))
    assert md.fmiVersion == "3.0"
    assert float(next(v for v in md.modelVariables if v.name == "cylinder.load").start) == 20e3
    assert float(md.defaultExperiment.stopTime) == 2.0
    assert main(["fmu", "single_cylinder", "--set", "load=-1", "-o", str(out)]) == 2
    assert "load" in capsys.readouterr().err


def test_cli_fmu_says_what_it_wrote_and_takes_outputs(tmp_path, capsys):
    """``osom fmu`` printed only the path (a review); it now says the FMI version and the
    counts of inputs, outputs and parameters (tunable among them), each as the model
    description declares them, and ``--outputs`` declares only those (export's outputs=,
    which the CLI lacked; seen failing)."""
    from osom.cli import main
    out = tmp_path / "sc.fmu"
    assert main(["fmu", "single_cylinder", "-o", str(out), "--outputs", "cylinder.x", "cylinder.v"]) == 0
    said = capsys.readouterr().out
    md = read_model_description(str(out))
    count = lambda c, v=None: sum(x.causality == c and (v is None or x.variability == v)   # noqa: E731
                                  for x in md.modelVariables)
    assert [x.name for x in md.modelVariables if x.causality == "output"] == ["cylinder.x", "cylinder.v"]
    assert said.startswith(f"{out}: FMI 2.0 co-simulation of single_cylinder: {count('input')} inputs, 2 outputs, "
                           f"{count('parameter')} parameters ({count('parameter', 'tunable')} tunable between steps)")
    assert count("parameter", "tunable") > 0


@pytest.mark.parametrize("name, version", [("osom_vessel", "2.0"), ("crane_operation", "2.0"),
                                           ("crane_operation", "3.0")])
def test_vessel_on_dp_and_crane_operation_in_waves_equal_osom(name, version, tmp_path):
    """2 s of the vessel on DP in Hs 6 m and of the crane operation in Hs 2.5 m (146 states,
    sparse Newton matrix) through simulate_fmu on the case's own grid: osom's rows bit for bit."""
    case = osom.cases.get(name)
    path = fmu.export(case, tmp_path / f"{name}.fmu", fmi_version=version)
    assert validate_fmu(str(path)) == []
    sim = osom.Simulator(case)
    names = list(sim.state_names[:4]) + [n for n in sim.signal_names if n.startswith("dp.")][:4]
    r = fmpy.simulate_fmu(str(path), stop_time=2.0, output_interval=case.dt_out, output=names)
    res = sim.run(2.0, dt_out=case.dt_out)
    assert np.array_equal(np.column_stack([r[n] for n in names]), _osom_rows(res, names))
    assert case.sea is not None and np.ptp(res["vessel.D"]) > 0      # it moved in the waves


def test_a_solver_failure_is_the_python_message_and_an_error_status(tmp_path):
    case = osom.cases.single_cylinder(t_end=T_END).with_params({"solver.max_steps": 3})
    with pytest.raises(osom.SolverError) as e:
        osom.Simulator(case).run(T_END, dt_out=DT)
    a = Slave(fmu.export(case, tmp_path / "sc.fmu"), tmp_path).start()
    with pytest.raises(Exception, match="fmi2DoStep failed with status 3"):
        a.run(T_END)
    assert str(e.value) in a.messages
    assert a.s.getReal([a.vr["cylinder.x"]])[0] == pytest.approx(0.0, abs=1e-6)   # the last completed step's
    a.s.freeInstance()


def test_a_parameter_that_changes_the_state_count_is_refused(tmp_path):
    case = osom.cases.get("osom_crane")
    a = Slave(fmu.export(case, tmp_path / "crane.fmu"), tmp_path)
    a.enter_init()
    a.set({"vessel.wire_segments": case.component("vessel").params.get("wire_segments", 1) + 2})
    with pytest.raises(Exception, match="status 3"):
        a.s.exitInitializationMode()
    assert any("must be set at export (osom fmu --set)" in m for m in a.messages)
    a.s.freeInstance()


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace("\nend\n", "\n"), "ends before its 'end' line"),
    (lambda t: t.replace("fluid rho ", "fluid rho x", 1), "fluid needs KEY VALUE"),
    (lambda t: t.replace("osom-case 1", "osom-case 2"), "not an osom case description of version 1"),
    (lambda t: t.replace("comp cylinder cylinder 2 ", "comp cylinder cylinder 9 ", 1), "comp needs TYPE NAME"),
    (lambda t: "", "ends before"),
    (lambda t: re.sub(r"(?m)^(solver .*)$", r"\1 7", t, count=1), "solver needs METHOD RTOL ATOL_SCALE H MAX_STEPS "
                                                                  "JACOBIAN H_SLOW [H_MIN]"),
])
def test_a_damaged_description_is_an_error_not_a_crash(cylinder, tmp_path, edit, message):
    _, path = cylinder
    unzipped = extract(str(path), unzipdir=str(tmp_path / "x"))
    res = os.path.join(unzipped, "resources", "case.osom")
    with open(res) as fh:
        text = fh.read()
    assert edit(text) != text
    with open(res, "w") as fh:
        fh.write(edit(text))
    a = Slave(path, tmp_path, unzipped=unzipped, instantiate=False)
    with pytest.raises(Exception, match="(?i)failed to instantiate"):
        a.instantiate()
    assert any(message in m for m in a.messages), a.messages
    a.s.freeLibrary()


def test_resources_of_another_export_are_refused(cylinder, tmp_path):
    """The description carries the GUID (instantiation token) of its modelDescription.xml:
    an FMU whose resources were swapped for another export's does not instantiate."""
    case, path = cylinder
    version = read_model_description(str(path)).fmiVersion
    other = fmu.export(case.with_params(load=20e3), tmp_path / "other.fmu", fmi_version=version)
    unzipped = extract(str(path), unzipdir=str(tmp_path / "x"))
    with zipfile.ZipFile(other) as z:
        swapped = z.read("resources/case.osom")
    with open(os.path.join(unzipped, "resources", "case.osom"), "wb") as fh:
        fh.write(swapped)
    a = Slave(path, tmp_path, unzipped=unzipped, instantiate=False)
    with pytest.raises(Exception, match="(?i)failed to instantiate"):
        a.instantiate()
    assert any("are of different exports" in m for m in a.messages), a.messages
    a.s.freeLibrary()


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_vtf_from_inside_the_fmu_is_osom_run_s(version, tmp_path):
    """The String parameter vtf streams the scene of the crane operation in waves (hull,
    crane links, payload, wire, wave carpet) while the FMU runs: the file equals the one
    Simulator.run(vtf=..., fps=...) writes over the same time byte for byte (the same
    frames from the same dense output, the same writer), with steps of 0.03 s that are no
    multiple of the frames' 0.05 s."""
    case = osom.cases.crane_operation()
    path = fmu.export(case, tmp_path / "crane.fmu", fmi_version=version)
    ours, ref = tmp_path / "fmu.vtf", tmp_path / "osom.vtf"
    a = Slave(path, tmp_path)
    a.enter_init()
    a.s.setString([a.vr["vtf"]], [str(ours)])
    a.set({"vtf_fps": 20.0})
    a.s.exitInitializationMode()
    a.t = 0.0
    a.run(1.0, dt=0.03, names=["vessel.N"])
    a.close()
    osom.Simulator(case).run(1.0, dt_out=0.03, vtf=ref, fps=20.0)
    assert ours.read_bytes() == ref.read_bytes()
    text = ours.read_bytes()
    assert text.count(b"*TRANSFORMATIONRESULT") > 0 and b'%STEPNAME "t = 1 s"' in text


def test_a_vtf_file_that_cannot_be_opened_is_the_python_message(cylinder, tmp_path):
    case, path = cylinder
    bad = str(tmp_path / "no_such_folder" / "x.vtf")
    with pytest.raises(OSError) as e:
        osom.Simulator(case).run(0.1, vtf=bad)
    a = Slave(path, tmp_path)
    a.enter_init()
    a.s.setString([a.vr["vtf"]], [bad])
    with pytest.raises(Exception, match="ExitInitializationMode failed with status 3"):
        a.s.exitInitializationMode()
    assert str(e.value) in a.messages
    a.s.freeInstance()


def test_libcosim_runs_the_fmu_as_osom_does(tmp_path):
    """The Open Simulation Platform's engine (libcosim, through libcosimpy) runs the FMI 2.0
    FMU with a parameter set as an initial value.  Its communication times are integer
    nanoseconds, within a few rounding units of osom's k dt; CVODE's steps do not depend on
    them (dense output), so the outputs differ from osom's rows only by the interpolation at
    points that many ulps apart: measured 9e-16 m on a 0.64 m stroke, bound 1e-12 m."""
    cosim = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.ERROR)
    case = osom.cases.single_cylinder(t_end=T_END)
    path = str(fmu.export(case, tmp_path / "single_cylinder.fmu"))
    vr = {v.name: v.valueReference for v in read_model_description(path).modelVariables}
    ex = cosim.CosimExecution.from_step_size(step_size=int(round(DT * 1e9)))
    i = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=path, instance_name="cylinder"))
    ex.real_initial_value(i, vr["cylinder.load"], 20e3)
    obs = CosimObserver.create_time_series()
    ex.add_observer(observer=obs)
    obs.start_time_series(i, value_reference=vr["cylinder.x"], variable_type=CosimVariableType.REAL)
    assert ex.simulate_until(target_time=int(round(T_END * 1e9)))
    times, steps, x = (np.asarray(a) for a in obs.time_series_real_samples(i, vr["cylinder.x"], from_step=0,
                                                                          sample_count=2000))
    ref = osom.Simulator(case.with_params({"cylinder.load": 20e3})).run(T_END, dt_out=DT)
    n = len(x)
    assert n >= 1000 and np.array_equal(times, np.round(ref.t[:n] * 1e9).astype(times.dtype))
    assert np.max(np.abs(x - ref["cylinder.x"][:n])) < 1e-12 and x[-1] > 0.5


_OPERATOR = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Operator(Fmi2Slave):
    author = "osom tests"
    description = "a DP operator: the north set-point steps to `north` m at t_step s"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.t_step, self.north, self.n_ref = 10.0, 5.0, 0.0
        self.register_variable(Real("t_step", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("north", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("n_ref", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.n_ref = self.north if current_time + step_size >= self.t_step - 1e-9 else 0.0
        return True
'''


def test_two_fmus_in_libcosim_vessel_on_dp_and_an_operator(tmp_path):
    """A co-simulation of two FMUs in libcosim: the vessel on DP in Hs 6 m (osom's FMU) and an
    operator written in Python (pythonfmu) whose output, the north set-point, steps by 5 m at
    10 s and is connected to the vessel's input dp.n_ref; 0.1 s communication steps.  libcosim
    hands each output on at the next communication point, and the FMU advances to the
    master's own points (integer nanoseconds), so the vessel's motion equals osom's own run
    with the same set-point set at the same points, bit for bit."""
    cosim = pytest.importorskip("libcosimpy.CosimExecution")
    pytest.importorskip("pythonfmu")
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.ERROR)
    (tmp_path / "dp_operator.py").write_text(_OPERATOR)      # not operator.py: the stdlib has one
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(tmp_path / "dp_operator.py"), "--dest",
                    str(tmp_path)], check=True, capture_output=True)
    h_ns, t_end = 100_000_000, 30.0
    case = osom.cases.osom_vessel(t_end=t_end)
    vessel = str(fmu.export(case, tmp_path / "vessel.fmu"))
    operator = str(tmp_path / "Operator.fmu")
    vv = {v.name: v.valueReference for v in read_model_description(vessel).modelVariables}
    vo = {v.name: v.valueReference for v in read_model_description(operator).modelVariables}
    ex = cosim.CosimExecution.from_step_size(step_size=h_ns)
    iv = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=vessel, instance_name="vessel"))
    io = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=operator, instance_name="operator"))
    ex.connect_real_variables(io, vo["n_ref"], iv, vv["dp.n_ref"])
    obs = CosimObserver.create_time_series()
    ex.add_observer(observer=obs)
    names = ["vessel.N", "vessel.E", "vessel.psi"]
    for n in names:
        obs.start_time_series(iv, value_reference=vv[n], variable_type=CosimVariableType.REAL)
    assert ex.simulate_until(target_time=int(t_end * 1e9))
    got = np.column_stack([np.asarray(obs.time_series_real_samples(iv, vv[n], from_step=0, sample_count=1000)[2])
                           for n in names])
    sim = osom.Simulator(case)
    idx = [sim.state_names.index(n) for n in names]
    ref = [sim.state[idx]]
    for k in range(int(round(t_end * 1e9 / h_ns))):
        sim.set_input("dp.n_ref", 5.0 if sim.t >= 10.0 - 1e-9 else 0.0)
        sim.run((k + 1) * h_ns / 1e9, dt_out=h_ns / 1e9)
        ref.append(sim.state[idx])
    ref = np.array(ref)[:len(got)]
    assert len(got) >= 250 and np.array_equal(got, ref)
    assert ref[-1, 0] - ref[100, 0] > 0.5              # the vessel moved north after the step


@pytest.mark.parametrize("version, drift", [("2.0", False), ("3.0", True)])
def test_a_bem_case_carries_its_database_and_equals_osom(version, drift, tmp_path):
    """A case on the BEM vessel model (hydro='bem': the Cummins equation with a radiation
    memory of 6 states) carries its database in resources/case.osom (the `hydro` record:
    the arrays the extension takes, in Python's repr, so they read back bit for bit), with
    the mean-drift table too where the database has one; simulate_fmu equals osom's rows bit
    for bit on the case's grid (2 s in Hs 6 m), and another database is another GUID."""
    import bem_synthetic
    db = bem_synthetic.database(drift=drift)
    case = osom.cases.vessel_in_waves(hydro="bem", hydro_db=db, t_end=2.0)
    if drift:
        case = case.with_params({"vessel.drift_loads": 1})
    path = str(fmu.export(case, tmp_path / "v.fmu", fmi_version=version))
    assert validate_fmu(path) == []
    with zipfile.ZipFile(path) as z:
        text = z.read("resources/case.osom").decode()
    assert re.search(rf"^hydro 60 12 6 {int(drift)}$", text, re.M)
    sim = osom.Simulator(case)
    names = ["vessel.N", "vessel.D", "vessel.phi", "vessel.theta", "vessel_rad.x0", "vessel_rad.x1"]
    r = fmpy.simulate_fmu(path, stop_time=2.0, output_interval=case.dt_out, output=names)
    res = sim.run(2.0, dt_out=case.dt_out)
    assert np.array_equal(np.column_stack([r[n] for n in names]), _osom_rows(res, names))
    assert np.ptp(res["vessel.D"]) > 0.1 and np.ptp(res["vessel_rad.x0"]) > 0      # waves and memory acted
    other = osom.cases.vessel_in_waves(hydro="bem", hydro_db=bem_synthetic.database(nw=40), t_end=2.0)
    assert (read_model_description(str(fmu.export(other, tmp_path / "o.fmu"))).guid
            != read_model_description(path).guid)


#: the internal DP's set-points of the external-DP comparison: a move of 5 m north, 3 m east
#: and 0.05 rad (2.9 deg) of heading from the start, so the reference model, the PID and the
#: allocation all act; the reference starts at the vessel's start (the case's dp.init)
_DP_SETS = {"dp.n_set": 5.0, "dp.e_set": 3.0, "dp.psi_set": 0.05, "dp.init.psi_d": 0.0}


def _dp_controller():
    pytest.importorskip("pythonfmu")
    import dp_controller_fmu
    return dp_controller_fmu


def _dp_params(case):
    """The internal DP's parameters in case (the name table's defaults, the case's values
    over them), as the external controller's parameters."""
    p = {s["name"]: s["default"] for s in osom.model.component_types()["dp"]["params"]}
    dp = next(c for c in case.components if c.name == "dp")
    return dict(p, **dp.params, init_psi_d=dp.init.get("psi_d", 0.0))


def test_the_external_dp_law_is_the_internal_dp_s():
    """The pythonfmu controller's rates (reference model, PID integrals, thrust lags after
    allocation, saturation and the power limit) equal the C model's DP rates
    (Simulator.rhs) at 200 random vessel and DP states, a tenth to ten times a typical DP
    error, so saturated and unsaturated thrusters alike: the same law, to rounding (the
    pseudo-inverse is LAPACK's there, Jacobi rotations in C): measured 1.3e-13 relative,
    bound 1e-9; 158 of the 200 states saturate a thruster."""
    dp = _dp_controller()
    case = osom.cases.osom_vessel(t_end=5.0).with_params(_DP_SETS)
    sim = osom.Simulator(case)
    names = sim.state_names
    idx = [i for i, n in enumerate(names) if n.startswith("dp.")]
    vel = [names.index("vessel." + n) for n in dp.INPUTS]
    ctl = dp.DPController.__new__(dp.DPController)          # the law alone, no FMU instance
    ctl.__dict__.update(_dp_params(case))
    rng = np.random.default_rng(1)
    typical = np.array([5, 5, .1, .3, .3, .01, .03, .03, .003, 20, 20, 1, 1e5, 1e5, 1e5, 1e5, 4e4])
    worst, saturated = 0.0, 0
    for _ in range(200):
        y = sim.initial_state().copy()
        scale = 10.0 ** rng.uniform(-1, 1)
        y[vel] = rng.normal(size=6) * np.array([5, 5, 0.1, 0.5, 0.5, 0.01]) * scale
        y[idx] = rng.normal(size=17) * typical * scale
        want = sim.rhs(0.0, y)[idx]
        got = ctl.deriv(y[idx], y[vel][:3], y[vel][3:])
        worst = max(worst, np.max(np.abs(got - want) / (np.abs(want) + 1e-3 * np.max(np.abs(want)))))
        saturated += sim.signals(0.0, y)["dp.alloc_flag"] > 0
    assert worst < 1e-9 and 20 < saturated < 180


def test_an_external_dp_fmu_drives_the_vessel_as_the_internal_dp_does(tmp_path):
    """Two FMUs in libcosim: the vessel (osom_vessel in Hs 2 m, its internal DP switched off:
    dp=False) and osom's DP law as a pythonfmu FMU (tests/dp_controller_fmu.py), the
    vessel's N, E, psi, u, v, r into the controller and the thrusters' force and moment
    (after allocation and the thrust lags: fx, fy, mx, my, mz at o_b) into the vessel's
    external-load inputs.  libcosim holds each output over the next step (zero-order
    hold), so the motion differs from osom's run with the internal DP by a coupling error
    of first order in the communication step h.  20 s at h = 0.4, 0.2, 0.1 s: measured
    position errors 2.6, 1.2, 0.6 cm (on a 0.95 m move north), heading 1.8e-4, 8.6e-5,
    4.2e-5 rad (on 0.009 rad); each halving of h halves both within 10 % (measured ratios
    2.03-2.07: the hold's second-order term), which also bounds an error that does not
    vanish with h (a different law or an offset would bring the ratio towards 1).  The controller's RK4
    sub-steps (0.02 s) and osom's rtol are far below these (the ratios show it)."""
    _dp_controller()
    cosim = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.ERROR)
    src = os.path.join(os.path.dirname(__file__), "dp_controller_fmu.py")
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", src, "--dest", str(tmp_path)], check=True,
                   capture_output=True)
    t_end, hs, grid = 20.0, 2.0, 0.4
    internal = osom.cases.osom_vessel(t_end=t_end, hs=hs).with_params(_DP_SETS)
    ref = osom.Simulator(internal).run(t_end, dt_out=grid)
    vessel = str(fmu.export(osom.cases.osom_vessel(t_end=t_end, hs=hs, dp=False), tmp_path / "vessel.fmu"))
    ctl = str(tmp_path / "DPController.fmu")
    vv = {v.name: v.valueReference for v in read_model_description(vessel).modelVariables}
    vc = {v.name: v.valueReference for v in read_model_description(ctl).modelVariables}
    names = ["vessel.N", "vessel.E", "vessel.psi"]
    want = np.column_stack([ref[n] for n in names])
    errors = []
    for h in (0.4, 0.2, 0.1):
        h_ns = int(round(h * 1e9))
        ex = cosim.CosimExecution.from_step_size(step_size=h_ns)
        iv = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=vessel, instance_name="vessel"))
        ic = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=ctl, instance_name="dp"))
        for k, v in _dp_params(internal).items():
            ex.real_initial_value(ic, vc[k], float(v))
        for n in _dp_controller().INPUTS:
            ex.connect_real_variables(iv, vv["vessel." + n], ic, vc[n])
        for n in _dp_controller().OUTPUTS:
            ex.connect_real_variables(ic, vc[n], iv, vv["vessel." + n])
        obs = CosimObserver.create_time_series()
        ex.add_observer(observer=obs)
        for n in names:
            obs.start_time_series(iv, value_reference=vv[n], variable_type=CosimVariableType.REAL)
        assert ex.simulate_until(target_time=int(round(t_end * 1e9)))
        series = [obs.time_series_real_samples(iv, vv[n], from_step=0, sample_count=1000) for n in names]
        times = np.asarray(series[0][0])
        got = np.column_stack([np.asarray(s[2]) for s in series])[::int(round(grid / h))]
        assert times[0] == 0 and len(got) >= t_end / grid - 1
        assert np.array_equal(times[::int(round(grid / h))], np.arange(len(got)) * int(round(grid * 1e9)))
        d = np.abs(got - want[:len(got)])
        errors.append((np.max(np.hypot(d[:, 0], d[:, 1])), np.max(d[:, 2])))
    errors = np.array(errors)
    assert np.ptp(want[:, 0]) > 0.5 and np.ptp(want[:, 2]) > 0.005          # the DP moved the vessel
    assert errors[-1, 0] < 0.01 * np.ptp(want[:, 0]) and errors[-1, 1] < 0.01 * np.ptp(want[:, 2])
    ratios = errors[:-1] / errors[1:]
    assert np.all(np.abs(ratios - 2.0) < 0.2), ratios


def test_tunable_parameters_are_declared_from_the_name_table(cylinder):
    """Parameters the name table marks tunable (read at each evaluation only) are declared
    variability="tunable"; the rest (schedules, geometry, initial values, the fluid, the
    nodes) stay "fixed"."""
    case, path = cylinder
    by = {v.name: v for v in read_model_description(str(path)).modelVariables}
    tunable = {v.name for v in by.values() if v.variability == "tunable"}
    assert all(by[n].causality == "parameter" for n in tunable)
    spec = {p["name"]: p for p in osom.component_types()["controller"]["params"]}
    declared = [n for n in by if n.startswith("controller.") and n[11:] in spec]      # its scalars
    assert len(declared) >= 10
    for n in declared:
        assert (by[n].variability == "tunable") == spec[n[11:]]["tunable"], n
    assert {"controller.kp", "controller.tau_ref", "controller.v_max", "controller.u_max"} <= tunable
    for fixed in ("cylinder.load", "controller.schedule_x[1]", "fluid.beta", "supply.volume", "supply.p0"):
        assert by[fixed].variability == "fixed", fixed
    assert not any(n.startswith("cylinder.") for n in tunable)


def test_a_tunable_parameter_set_between_steps_acts_as_osom_restarted_with_it(cylinder, tmp_path):
    """controller.kp halved at t = 10.5 s, in the lift: the FMU's run from there equals
    osom's run restarted at 10.5 s (set_state) with the case's kp halved, bit for bit (the
    change restarts the integrator there, as an input jump does), and differs from the run
    that kept kp.  Set after initialisation, the fixed cylinder.load and an out-of-range kp
    are refused with an error status and a message naming them, and change nothing."""
    case, path = cylinder
    t1, names = 10.5, ["cylinder.x", "cylinder.v", "cyl_a.p", "valve.u.signal"]
    kp = case.component("controller").params["kp"]
    a = Slave(path, tmp_path).start()
    a.run(t1, names=names)
    for bad, match in ((("cylinder.load", 20e3), "parameter cylinder.load is fixed"),
                       (("controller.kp", -1.0), r"controller.kp = -1 is out of range: allowed \[0, ")):
        with pytest.raises(Exception, match="status 3"):
            a.set(dict([bad]))
        assert re.search(match, a.messages[-1]), a.messages[-1]
    assert a.get(["cylinder.load", "controller.kp"]).tolist() == [30e3, kp]
    a.set({"controller.kp": kp / 2})
    got = a.run(T_END, names=names)
    assert a.get(["controller.kp"])[0] == kp / 2
    a.close()
    sim = osom.Simulator(case)
    sim.run(t1, dt_out=DT)
    tuned = osom.Simulator(case.with_params({"controller.kp": kp / 2}))
    tuned.set_state(sim.state, t=sim.t)
    assert np.array_equal(got, _osom_rows(tuned.run(T_END, dt_out=DT), [n.replace(".signal", "") for n in names]))
    sim.set_state(sim.state, t=sim.t)
    assert np.max(np.abs(got[:, 0] - sim.run(T_END, dt_out=DT)["cylinder.x"])) > 1e-3     # kp acted


def test_a_dp_set_point_tuned_between_steps_and_the_state_restores_it(tmp_path):
    """The vessel on DP (FMI 3.0): dp.n_set moved to 5 m at t = 2 s through the FMU equals
    osom's run restarted at 2 s with n_set 5 m, bit for bit.  The FMU state holds the
    parameters: a state saved before the change and restored brings n_set back to 0 and
    the run on equals the untuned one restarted there."""
    case = osom.cases.osom_vessel(t_end=4.0)
    a = Slave(fmu.export(case, tmp_path / "vessel.fmu", fmi_version="3.0"), tmp_path).start()
    names, dt, t1 = ["vessel.N", "vessel.E", "vessel.psi", "dp.x_cmd"], 0.1, 2.0
    a.run(t1, dt=dt, names=names)
    blob = a.save()
    a.set({"dp.n_set": 5.0})
    got = a.run(4.0, dt=dt, names=names)
    a.restore(blob, t1)
    assert a.get(["dp.n_set"])[0] == 0.0
    back = a.run(4.0, dt=dt, names=names)
    a.close()
    sim = osom.Simulator(case)
    sim.run(t1, dt_out=dt)
    tuned = osom.Simulator(case.with_params({"dp.n_set": 5.0}))
    tuned.set_state(sim.state, t=sim.t)
    assert np.array_equal(got, _osom_rows(tuned.run(4.0, dt_out=dt), names))
    sim.set_state(sim.state, t=sim.t)
    assert np.array_equal(back, _osom_rows(sim.run(4.0, dt_out=dt), names))
    assert got[-1, 3] - back[-1, 3] > 1e4             # the set-point pulled: surge command (N)


def test_an_export_builds_its_case_once_and_writes_what_describe_and_model_description_give(tmp_path, monkeypatch):
    """The description and the model description read one Simulator of the case (before,
    export built it twice, once for each); the files are the public functions' output."""
    case = osom.cases.single_cylinder(t_end=1.0)
    text, xml = fmu.describe(case), fmu.model_description(case, fmu.describe(case))
    builds = []
    init = osom.Simulator.__init__

    def counted(self, c):
        builds.append(c.name)
        init(self, c)

    monkeypatch.setattr(osom.Simulator, "__init__", counted)
    path = fmu.export(case, tmp_path / "cyl.fmu")
    assert builds == ["single_cylinder"]
    with zipfile.ZipFile(path) as z:
        assert z.read("resources/case.osom").decode() == text and z.read("modelDescription.xml").decode() == xml


def test_an_fmu_says_which_case_it_is_and_documents_its_inputs(tmp_path):
    """Two FMUs of one factory with different arguments told themselves apart by nothing a
    host shows (a review: the calm and the Hs 2.5 m crane operations had the same
    modelName and description; no documentation/index.html; seen failing): the
    description now names the factory call (the arguments that differ from its defaults,
    the settings made after it), and documentation/index.html (FMI's entry point of an
    FMU's documentation) lists every argument with its value and unit and every input
    with its unit, start value and doc.  Both still validate."""
    from html.parser import HTMLParser
    calm = osom.cases.single_cylinder(t_end=T_END, load=5000.0)
    tuned = osom.cases.single_cylinder(t_end=T_END).with_params(**{"controller.kp": 0.002})
    cells = {}
    for name, case in (("calm", calm), ("tuned", tuned)):
        path = fmu.export(case, tmp_path / f"{name}.fmu")
        assert validate_fmu(str(path)) == []
        cells[name] = (read_model_description(str(path)).description,
                       zipfile.ZipFile(path).read("documentation/index.html").decode())
    assert cells["calm"][0].endswith(f"; made from osom.cases.single_cylinder(load=5000.0, t_end={T_END!r})")
    assert cells["tuned"][0].endswith(f"single_cylinder(t_end={T_END!r}) with controller.kp=0.002")

    class Rows(HTMLParser):
        def __init__(self):
            super().__init__()
            self.rows, self._row, self._cell = [], None, None

        def handle_starttag(self, tag, attrs):
            if tag == "tr":
                self._row = []
            elif tag == "td" and self._row is not None:
                self._cell = ""

        def handle_data(self, data):
            if self._cell is not None:
                self._cell += data

        def handle_endtag(self, tag):
            if tag == "td" and self._cell is not None:
                self._row.append(self._cell)
                self._cell = None
            elif tag == "tr" and self._row:
                self.rows.append(self._row)
                self._row = None

    p = Rows()
    p.feed(cells["calm"][1])
    by_name = {r[0]: r for r in p.rows}
    for k, v in calm.args.items():                   # every argument, its value and unit
        assert by_name[k][1] == str(v) and by_name[k][2] == osom.cases.arguments(calm.factory)[k].unit
    sim = osom.Simulator(calm)
    for n, u in zip(sim.input_names, sim.input_units):
        assert by_name[n][1] == u and float(by_name[n][2]) == sim.get_input(n) and by_name[n][3]
    # what the page says of the outputs and the solver is what the FMU does (a review: it
    # said every state and signal after --outputs, and CVODE for any method)
    doc = fmu.documentation(calm, ["cylinder.x", "cylinder.v"])
    assert "2 of the " in doc and "Every recorded state" not in doc and "solver.method = bdf" in doc
    rk4 = calm.with_params(**{"solver.method": "rk4", "solver.h": 1e-3})
    assert "Runge-Kutta at the fixed step" in fmu.documentation(rk4) and "CVODE" not in fmu.documentation(rk4)
    # an object argument (a hydrodynamic database) is named by its type, not dumped
    bem = osom.cases.vessel_in_waves(hydro="bem", hydro_db=osom.hydro.shipped())
    how = fmu.built_with(bem)
    assert "hydro_db=<VesselHydro>" in how and "\n" not in how and len(how) < 300
