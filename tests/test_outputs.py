"""The main job says what it ran and shows the hydraulics (issue 15, section 3).

The summary starts with the run's setup and names each node's pressure once; a run's
provenance (summary JSON, CSV header, netCDF attributes) names every parameter and rebuilds
the case bit for bit; the CSV keeps its units and comments; the crane plot's references are
the controllers'; the hydraulics figure shows gauge pressures; the DP power axis fits the
power.  Runs are short (2-20 s simulated)."""
from __future__ import annotations

import json
import math
import os
import sys

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

import osom  # noqa: E402
from osom import Simulator, cases, report, viz  # noqa: E402
from osom.cases import BOOM_CYLINDER, JIB_CYLINDER, cylinder_length  # noqa: E402

pytest.importorskip("matplotlib")


def bits(a):
    return np.ascontiguousarray(a).view(np.uint64)


@pytest.fixture(scope="module")
def op():
    """20 s of the main job in its default sea: the boom rises from 2 s, the slew starts at 15 s."""
    case = cases.crane_operation(t_end=20.0)
    return case, Simulator(case).run(dt_out=0.05)


@pytest.fixture(scope="module")
def cyl():
    case = cases.single_cylinder(t_end=8.0)
    return case, Simulator(case).run(dt_out=0.02)


# -- the sea and the setup ----------------------------------------------------------------------

def test_the_main_job_runs_in_waves_and_the_summary_starts_with_its_setup(op):
    case, res = op
    assert case.sea is not None and (case.sea.hs, case.sea.tp) == (2.5, 8.0)
    s = report.summary(case, res)
    keys = list(s)
    setup = ["case", "sea", "Hs [m]", "Tp [s]", "gamma [-]", "wave heading [deg] (travelling towards, from north)",
             "wave seed", "solver", "solver rtol", "solver Jacobian", "duration [s]", "output interval [s]"]
    assert keys[:len(setup)] == setup
    assert (s["Hs [m]"], s["Tp [s]"], s["gamma [-]"], s["wave seed"]) == (2.5, 8.0, 3.0, 0)
    assert s["wave heading [deg] (travelling towards, from north)"] == 0.0
    assert s["solver"].startswith("bdf") and s["solver rtol"] == 1e-6 and s["solver Jacobian"].startswith("auto")
    assert (s["duration [s]"], s["output interval [s]"]) == (20.0, 0.05)
    calm = cases.crane_operation(hs=0.0, t_end=0.2)
    s0 = report.summary(calm, Simulator(calm).run())
    assert (s0["sea"], s0["Hs [m]"]) == ("calm water", 0.0) and "Tp [s]" not in s0


def test_each_node_pressure_is_printed_once_in_gauge_bar_with_the_relief_limit(op):
    """hp_accumulator.p, hp_relief.p_in and hp_supply.p are one node: one line.  Every
    non-tank node has exactly one pressure line, its value the node's maximum in bar g; the
    relief settings it is held under are named (250 bar abs = 249 bar g for hp)."""
    case, res = op
    s = report.summary(case, res)
    pressures = {k: v for k, v in s.items() if "pressure max" in k}
    assert all(k.endswith("[bar g]") for k in pressures)
    assert not any(k.startswith(("hp_accumulator.p", "hp_relief.p_in", "boom_cyl.p_a")) for k in s)
    nodes = [n.name for n in case.nodes if not n.tank]
    assert len(pressures) == len(nodes) == 10
    maxima = sorted((res[f"{n}.p"].max() - 1e5) / 1e5 for n in nodes)
    assert sorted(pressures.values()) == maxima                      # each node once, exactly
    assert [k for k in pressures if "hp_supply" in k] == ["hp_supply (accumulator hp_accumulator) pressure max [bar g]"]
    assert "boom_cyl chamber A (piston side) pressure max [bar g]" in pressures
    # the limits: p_crack = tank + k x0 / A = p_relief (absolute), 1 bar less in gauge
    assert s["hp_relief cracking pressure [bar g] (the limit of hp_supply)"] == pytest.approx(249.0, rel=1e-12)
    assert s["lp_relief cracking pressure [bar g] (the limit of lp_supply)"] == pytest.approx(59.0, rel=1e-12)


# -- provenance ---------------------------------------------------------------------------------

def test_the_cli_writes_provenance_and_its_json_and_netcdf_rebuild_the_run_bit_for_bit(tmp_path, capsys):
    """`osom run` (a factory argument and a direct setting changed) prints its setup first and
    writes the provenance into the summary JSON and the CSV; the JSON, the CSV and a netCDF
    of the same records name every parameter of the case, and each gives back the case:
    rerun, the records are bitwise the same."""
    from osom.cli import main
    argv = ["run", "crane_operation", "--t-end", "1.5", "--dt-out", "0.1", "--out", str(tmp_path),
            "--set", "payload_mass=15000", "--set", "solver.rtol=1e-7"]
    assert main(argv) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[1].split() == ["case", "crane_operation"] and printed[3].split() == ["Hs", "[m]", "2.5"]
    summary_path = tmp_path / "crane_operation_summary.json"
    summary = json.loads(summary_path.read_text())
    assert str(tmp_path / "plots" / "crane_operation_hydraulics.png") in summary["files"]
    prov = summary["provenance"]
    case = cases.crane_operation(payload_mass=15000.0).with_params({"solver.rtol": 1e-7})
    assert set(prov["parameters"]) == set(case.param_names())
    assert prov["command"] == "osom " + " ".join(argv) and prov["factory"] == "crane_operation"
    assert prov["arguments"]["payload_mass"] == 15000.0 and prov["overrides"] == {"solver.rtol": 1e-7}
    assert prov["run"] == {"t_start": 0.0, "t_end": 1.5, "dt_out": 0.1} and prov["seed"] == 0
    assert prov["solver"]["rtol"] == 1e-7 and prov["osom_version"] and prov["date"]
    assert {"python", "numpy", "os", "cpu"} <= set(prov["platform"])
    recorded = osom.Results.from_csv(tmp_path / "crane_operation.csv")
    assert recorded.provenance == prov
    recorded.to_netcdf(tmp_path / "run.nc")
    import xarray as xr
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert set(json.loads(ds.attrs["provenance"])["parameters"]) == set(case.param_names())
        assert ds.attrs["parameters.payload_mass"] == 15000.0 and ds.attrs["solver.rtol"] == 1e-7
    for source in (summary_path, tmp_path / "run.nc", tmp_path / "crane_operation.csv"):
        again = Simulator(osom.Case.from_provenance(source)).run()
        assert np.array_equal(bits(again.data), bits(recorded.data)), source
    # the route by hand: the factory with its arguments, then every recorded parameter
    params = {k: v for k, v in prov["parameters"].items() if v is not None and k not in prov["arguments"]}
    by_hand = cases.get(prov["factory"], **prov["arguments"]).with_params(params)
    again = Simulator(by_hand).run(prov["run"]["t_end"], prov["run"]["dt_out"])
    assert np.array_equal(bits(again.data), bits(recorded.data))


@pytest.mark.parametrize("name", list(cases.list_cases()))
def test_every_case_s_provenance_names_its_parameters_and_rebuilds_it(name):
    """0.2 s of each factory's default case (visualization_case has an argument called name,
    which osom.cases.get cannot pass on)."""
    case = cases.get(name) if name != "visualization_case" else cases.visualization_case()
    res = Simulator(case).run(0.2)
    prov = json.loads(json.dumps(res.provenance))                   # as a JSON file holds it
    assert set(prov["parameters"]) == set(case.param_names())
    again = Simulator(osom.Case.from_provenance(prov)).run()
    assert np.array_equal(bits(again.data), bits(res.data))


def test_a_provenance_osom_builds_differently_is_refused_naming_the_parameter(op):
    case, res = op
    prov = json.loads(json.dumps(res.provenance))
    prov["parameters"]["boom_cyl.d_piston"] = 0.5
    with pytest.raises(ValueError, match="boom_cyl.d_piston"):
        osom.Case.from_provenance(prov)
    hand = osom.Case("hand", case.nodes, case.components)
    with pytest.raises(ValueError, match="not built by an osom.cases factory"):
        osom.Case.from_provenance(Simulator(hand).run(0.01, 0.01))


# -- CSV, netCDF, keys ----------------------------------------------------------------------------

def test_the_csv_has_a_units_row_and_provenance_comments_that_read_back(cyl, tmp_path):
    import pandas as pd
    _, res = cyl
    path = res.to_csv(tmp_path / "r.csv")
    head = path.read_text().splitlines()
    n_comments = next(i for i, line in enumerate(head) if not line.startswith("#"))
    assert n_comments > len(res.provenance["parameters"])                     # one line per parameter
    assert head[n_comments].split(",")[:2] == ["t", res.names[0]]
    assert head[n_comments + 1].split(",")[:2] == ["s", res.units[res.names[0]]]
    df = pd.read_csv(path, comment="#", header=[0, 1], index_col=0)           # the documented pandas way
    assert [u for _, u in df.columns] == [res.units[n] for n in res.names]
    assert [n for n, _ in df.columns] == list(res.names)
    assert np.array_equal(bits(df.to_numpy()), bits(res.data[:, 1:]))          # 17 digits: every bit
    back = osom.Results.from_csv(path)
    assert np.array_equal(bits(back.data), bits(res.data))
    assert back.units == res.units and back.state_names == res.state_names and back.case == res.case
    assert back.provenance == json.loads(json.dumps(res.provenance))
    assert not list(tmp_path.glob("*.tmp"))


def test_keys_iteration_and_netcdf(cyl, tmp_path, monkeypatch):
    import xarray as xr
    _, res = cyl
    assert list(res) == list(res.keys()) == list(res.names) and "t" not in res.keys()
    assert set(dict(res)) == set(res.names) and np.array_equal(dict(res)["cylinder.x"], res["cylinder.x"])
    path = res.to_netcdf(tmp_path / "r.nc")
    with xr.open_dataset(path) as ds:
        assert np.array_equal(bits(ds["cylinder.p_a"].values), bits(res["cylinder.p_a"]))
        assert ds["cylinder.p_a"].attrs["units"] == "Pa" and ds["t"].attrs["units"] == "s"
        assert ds.attrs["case"] == "single_cylinder" and ds.attrs["parameters.load"] == 30e3
    before = path.read_bytes()

    def torn(self, target, *a, **k):        # a write that dies half way
        with open(target, "wb") as f:
            f.write(b"CDF\x02 half a file")
        raise OSError("disk full")
    monkeypatch.setattr(xr.Dataset, "to_netcdf", torn)
    with pytest.raises(OSError, match="disk full"):
        res.to_netcdf(path)
    assert path.read_bytes() == before and not list(tmp_path.glob("*.tmp"))


# -- figures --------------------------------------------------------------------------------------

def _dashed(ax):
    return {ln.get_label(): ln for ln in ax.get_lines() if ln.get_linestyle() == "--"}


def test_the_crane_plot_draws_the_controllers_references(op):
    """In hydraulic actuation the dashed references are the position controllers': the slew
    controller's in rad (drawn in deg), the cylinders' rod extensions turned into joint
    angles.  Checked the other way round: eq. 5.23 of the drawn angle gives back the
    controller's signal (to 1e-9 m), and the references move (the vessel's unused ones
    stayed at 90 and 0 deg)."""
    case, res = op
    for fig in (viz.plot_crane(res, case=case), viz.plot_crane(res)):          # case given, or from provenance
        lines = _dashed(fig.axes[0])
        assert set(lines) == {"ref. slew_ctrl", "ref. boom_ctrl", "ref. jib_ctrl"}
        slew = np.asarray(lines["ref. slew_ctrl"].get_ydata())
        assert np.array_equal(slew, np.degrees(res["slew_ctrl.ref_f"]))
        for name, geo in (("boom", BOOM_CYLINDER), ("jib", JIB_CYLINDER)):
            q = np.radians(np.asarray(lines[f"ref. {name}_ctrl"].get_ydata()))
            rod = np.array([cylinder_length(geo, x) for x in q]) - geo[4]
            assert np.abs(rod - res[f"{name}_ctrl.ref_f"]).max() < 1e-9, name
        boom = np.asarray(lines["ref. boom_ctrl"].get_ydata())
        assert boom[0] == pytest.approx(0.0, abs=1e-6) and boom.max() > 40.0
        assert slew.max() > 90.0 + 10.0


def test_the_hydraulics_figure_shows_gauge_pressures(op, cyl, tmp_path):
    for case, res, supply, chamber in ((*op, "hp_supply", "boom_cyl"), (*cyl, "supply", "cylinder")):
        fig = viz.plot_hydraulics(res, case)
        ax_s, ax_c, ax_u, ax_q = fig.axes
        assert all("[bar g]" in ax.get_ylabel() for ax in (ax_s, ax_c))
        lines = {ln.get_label(): ln for ln in ax_s.get_lines() + ax_c.get_lines()}
        assert np.array_equal(lines[supply].get_ydata(), (res[f"{supply}.p"] - 1e5) / 1e5)
        assert np.array_equal(lines[f"{chamber} A"].get_ydata(), (res[f"{chamber}.p_a"] - 1e5) / 1e5)
        assert np.array_equal(lines[f"{chamber} B"].get_ydata(), (res[f"{chamber}.p_b"] - 1e5) / 1e5)
        relief = "hp_relief" if supply == "hp_supply" else "relief"
        assert np.array_equal(lines[f"{relief} opens"].get_ydata(), (res[f"{relief}.p_crack"] - 1e5) / 1e5)
        assert ax_u.get_lines() and ax_q.get_lines()
    # osom run draws it (for crane_operation: test_the_cli_writes_provenance...)
    assert tmp_path / "single_cylinder_hydraulics.png" in report.plots(*cyl, tmp_path)
    with pytest.raises(ValueError, match="no hydraulic circuit"):
        viz.plot_hydraulics(res, cases.osom_vessel(t_end=1.0))


def test_the_dp_power_axis_fits_the_power(op):
    """The power (kilowatts here) sets the axis, not the 3.5 MW limit (named in the legend)."""
    _, res = op
    ax = viz.plot_dp(res).axes[3]
    p = res["dp.power"] / 1e3
    lo, hi = ax.get_ylim()
    assert lo == 0.0 and p.max() <= hi < 1.2 * p.max()                 # matplotlib's 5 % margin
    assert "3.5 MW" in ax.get_legend().get_texts()[0].get_text()


def test_the_plot_worker_falls_back_to_drawing_here(cyl, tmp_path, monkeypatch, capsys):
    """A worker that cannot start: the figures are drawn in this process, saying why."""
    case, res = cyl
    monkeypatch.setattr(report.sys, "executable", str(tmp_path / "no-python"))
    p = report.Plotter()
    p.start(case, res, tmp_path)
    files = p.files()
    assert (tmp_path / "single_cylinder_cylinder.png") in files and all(f.exists() for f in files)
    assert "drawing the figures in this process" in capsys.readouterr().err


def test_the_plot_worker_draws_what_is_drawn_here(cyl, tmp_path):
    """The plot worker (Plotter: started before the run, the records sent after it) draws
    the figures drawn here, pixel for pixel; close() stops a worker that got nothing."""
    from matplotlib.image import imread
    case, res = cyl
    p = report.Plotter()
    p.start(case, res, tmp_path / "worker")
    files = p.files()
    here = report.plots(case, res, tmp_path / "here")
    assert [f.name for f in files] == [f.name for f in here]
    for a, b in zip(files, here):
        assert np.array_equal(imread(a), imread(b)), a.name
    idle = report.Plotter()
    proc = idle._proc
    idle.close()
    assert proc.returncode is not None


def test_figures_drawn_into_emptied_ones_are_the_same(op, tmp_path, monkeypatch):
    """report.plots draws a figure into the previous one of its shape, emptied (the main job's
    DP, crane and hydraulics figures are all four panels): every PNG is pixel for pixel the
    one drawn into a new figure, also where the emptied one had no suptitle and a fixed y
    range (the DP's power from 0) that the next has not."""
    from matplotlib.image import imread
    case, res = op
    reused = report.plots(case, res, tmp_path / "reused")
    made = []
    monkeypatch.setattr(report, "_emptied", lambda *a: made.append(a[2]) or None)   # a new figure each time
    fresh = report.plots(case, res, tmp_path / "fresh")
    assert made == [4, 4], "the DP, crane and hydraulics figures share one figure"
    assert [p.name for p in reused] == [p.name for p in fresh]
    for a, b in zip(fresh, reused):
        assert np.array_equal(imread(a), imread(b)), a.name


def test_figures_drawn_in_two_processes_are_the_same(op, tmp_path, monkeypatch):
    """report.plots(processes=2), as the plot worker draws them: the plan's last figures in a
    forked second process (the main job's crane and hydraulics, 4+4 panels, against the
    position, attitude and DP, 2+3+4), every PNG pixel for pixel the one-process one."""
    from matplotlib.image import imread
    case, res = op
    one = report.plots(case, res, tmp_path / "one")
    log, save = tmp_path / "drawn_by", viz.save

    def logged(fig, path, **kw):                 # which process saved which figure
        with open(log, "a") as f:
            f.write(f"{path.stem.split('_')[-1]} {os.getpid()}\n")
        return save(fig, path, **kw)
    monkeypatch.setattr(viz, "save", logged)
    two = report.plots(case, res, tmp_path / "two", processes=2)
    assert [p.name for p in two] == [p.name for p in one]
    for a, b in zip(one, two):
        assert np.array_equal(imread(a), imread(b)), a.name
    by = dict(line.split() for line in log.read_text().splitlines())
    here = str(os.getpid())
    assert {k for k, v in by.items() if v == here} == {"position", "attitude", "dp"}
    assert {k for k, v in by.items() if v != here} == {"crane", "hydraulics"}


def test_a_failing_second_plot_process_is_a_clear_error(cyl, tmp_path, monkeypatch):
    """The second process dies: plots says so, naming the figures it did not draw, after this
    process wrote its own (the worker then fails and Plotter draws all in the caller)."""
    case, res = cyl
    here, save = os.getpid(), viz.save

    def save_here_only(fig, path, **kw):
        if os.getpid() != here:
            raise OSError("disk full (a test)")
        return save(fig, path, **kw)
    monkeypatch.setattr(viz, "save", save_here_only)
    with pytest.raises(RuntimeError, match=r"second plot process failed \(exit 1\) drawing hydraulics"):
        report.plots(case, res, tmp_path, processes=2)
    assert (tmp_path / "single_cylinder_cylinder.png").exists()
    assert not (tmp_path / "single_cylinder_hydraulics.png").exists()



_DRAW_SLOWLY = """
import os, sys, time
from pathlib import Path
from osom import Simulator, cases, report, viz
case = cases.single_cylinder(t_end=1.0)
res = Simulator(case).run(dt_out=0.1)
here, save, out = os.getpid(), viz.save, Path(sys.argv[1])
def slow(fig, path, **kw):
    if os.getpid() != here:
        (out / "second.pid").write_text(str(os.getpid()))
        time.sleep(60)
    return save(fig, path, **kw)
viz.save = slow
report.plots(case, res, out, processes=2)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_killed_plot_process_takes_its_second_process_along(tmp_path):
    """A plot worker killed while it draws (Plotter.close: Ctrl-C or an error in the caller)
    takes its forked second process along, which does not draw on after the command ended:
    here a process drawing with processes=2 whose second process sleeps 60 s in its figure
    is killed; the second process is gone within 10 s (it ends at once; 10 s for a loaded
    machine)."""
    import signal
    import subprocess
    import time
    proc = subprocess.Popen([sys.executable, "-c", _DRAW_SLOWLY, str(tmp_path)], cwd=tmp_path)
    pid_file, t0 = tmp_path / "second.pid", time.monotonic()
    while not pid_file.exists() and proc.poll() is None and time.monotonic() - t0 < 60:
        time.sleep(0.05)
    assert pid_file.exists(), "the second process did not start drawing"
    second = int(pid_file.read_text())
    proc.send_signal(signal.SIGKILL)
    proc.wait()

    def alive(pid):
        try:
            with open(f"/proc/{pid}/stat") as f:
                return f.read().rsplit(")", 1)[1].split()[0] != "Z"     # a zombie has ended
        except FileNotFoundError:
            return False
    t0 = time.monotonic()
    while alive(second) and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert not alive(second)


def test_a_file_that_cannot_be_written_is_named_not_its_temporary(tmp_path):
    """Every writer goes through osom._files.atomic_write; its errors name the user's path:
    a missing folder said "No such file or directory: '/x/.out.fmu.<pid>.tmp'" (the hidden
    temporary), now it names the file and the folder that is missing, and a failed write
    leaves neither file nor temporary behind."""
    from osom._files import atomic_write
    target = tmp_path / "no" / "such" / "out.nc"
    with pytest.raises(FileNotFoundError) as e:
        atomic_write(target, lambda p: p.write_text("x"))
    assert str(target) in str(e.value) and ".tmp" not in str(e.value) and e.value.filename == str(target)

    def refuse(p):
        raise PermissionError(13, "Permission denied", str(p))
    target = tmp_path / "out.nc"
    with pytest.raises(PermissionError) as e:
        atomic_write(target, refuse)
    assert str(target) in str(e.value) and ".tmp" not in str(e.value)
    assert list(tmp_path.iterdir()) == [tmp_path / "no"] or list(tmp_path.iterdir()) == []
