"""The command line (issue 15, section 2): --set typed by the parameter table, osom params
and run --help, --version, osom info, --no-plots, --format, the source tree's import message.

The commands run in-process through osom.cli.main (its return value is the exit code);
one real `osom` subprocess checks the installed entry point."""
import csv
import importlib.metadata
import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import osom
from osom import Simulator, cases
from osom.cli import main, parse_sets

ROOT = Path(__file__).resolve().parents[1]
QUICK = ["--t-end", "0.05", "--no-plots", "--format", "none"]


def run(capsys, *argv):
    """(exit code, stdout, stderr) of `osom ARGV` in-process."""
    rc = main([str(a) for a in argv])
    out = capsys.readouterr()
    return rc, out.out, out.err


def summary(folder: Path, name: str) -> dict:
    return json.loads((folder / f"{name}_summary.json").read_text())


# -- --set takes its types from the parameter table ------------------------------------------

def test_set_takes_each_type_from_the_table():
    """int (seed, refused as 'must be an integer' before), str choices (solver.method,
    solver.jacobian, name), bool, float, list (a C-table array parameter), None."""
    op = cases.crane_operation()
    got = parse_sets(["seed=3", "dp=false", "payload_mass=15e3", "solver.method=mri",
                      "solver.jacobian=analytic", "boom_ctrl.schedule_x=[0, 1.5, 2]", "t_end=5",
                      "hp_relief.r_disc=0.02", "boom_ctrl.init.ie=0.5"], op)
    assert got == {"seed": 3, "dp": False, "payload_mass": 15e3, "solver.method": "mri",
                   "solver.jacobian": "analytic", "boom_ctrl.schedule_x": [0.0, 1.5, 2.0], "t_end": 5.0,
                   "hp_relief.r_disc": 0.02, "boom_ctrl.init.ie": 0.5}
    assert type(got["seed"]) is int and type(got["dp"]) is bool and type(got["t_end"]) is float
    vis = cases.visualization_case()
    assert parse_sets(["name=1.2", "hs=none", "nw=20", "sea.spreading=cos2s", "sea.nd=none", "sea.t_dwn=4"],
                      vis) == {"name": "1.2", "hs": None, "nw": 20, "sea.spreading": "cos2s", "sea.nd": None,
                               "sea.t_dwn": 4.0}


def test_typed_sets_run_end_to_end(tmp_path, capsys):
    """seed=3 (int), solver.jacobian=analytic (str) and dp=false (bool) reach the run."""
    rc, out, err = run(capsys, "run", "crane_operation", "--set", "seed=3", "--set", "solver.jacobian=analytic",
                       "--set", "dp=false", "--set", "boom_ctrl.kp=0.004", "--out", tmp_path, *QUICK)
    assert rc == 0, err
    assert summary(tmp_path, "crane_operation")["parameters_set"] == {
        "seed": 3, "solver.jacobian": "analytic", "dp": False, "boom_ctrl.kp": 0.004}


def test_set_name_1_2_runs_case_1_2(tmp_path, capsys):
    """`--set name=1.2` runs the thesis's case 1.2 (only 1.1 could run from the CLI): the CSV
    holds exactly the rows of visualization_case("1.2") run in-process, not 1.1's."""
    rc, out, err = run(capsys, "run", "visualization_case", "--set", "name=1.2", "--t-end", "0.5",
                       "--dt-out", "0.1", "--no-plots", "--out", tmp_path)
    assert rc == 0, err
    assert summary(tmp_path, "visualization_1_2")["case"] == "visualization_1_2"
    csv_df = pd.read_csv(tmp_path / "visualization_1_2.csv", comment="#", header=[0, 1], index_col=0)
    want = Simulator(cases.visualization_case("1.2")).run(0.5, 0.1).to_dataframe()
    other = Simulator(cases.visualization_case("1.1")).run(0.5, 0.1).to_dataframe()
    assert np.array_equal(csv_df.to_numpy(), want.to_numpy())             # CSV floats round-trip (repr)
    assert not np.array_equal(csv_df.to_numpy(), other.to_numpy())


@pytest.mark.parametrize("case, item, says", [
    ("crane_operation", "seed=3.5", ["seed = 3.5", "whole number", "[0, 18446744073709551615]"]),
    ("crane_operation", "seed=-1", ["seed = -1", "out of range", "[0, "]),
    ("crane_operation", "solver.method=rk5", ["solver.method = 'rk5'", "'bdf', 'adams', 'euler', 'rk4', 'mri'"]),
    ("crane_operation", "solver.jacobian=fast", ["solver.jacobian = 'fast'", "'analytic'"]),
    ("crane_operation", "dp=maybe", ["dp = 'maybe'", "true or false"]),
    ("crane_operation", "payload_mass=heavy", ["payload_mass = 'heavy'", "not a number", "kg"]),
    ("crane_operation", "boom_ctrl.kp=-1", ["boom_ctrl.kp = -1", "allowed [0, "]),
    ("crane_operation", "boom_ctrl.schedule_x=[0, a]", ["boom_ctrl.schedule_x[1] = ' a'", "not a number"]),
    ("crane_operation", "boom_ctrl.schedule_x=[" + ",".join(["1"] * 17) + "]",
     ["boom_ctrl.schedule_x takes at most 16 numbers, got 17"]),
    ("crane_operation", "fluid.rho=0", ["fluid.rho = 0", "[1, 100000] kg/m^3"]),
    ("crane_operation", "hp_supply.volume=0", ["hp_supply.volume = 0", "(0, 1e+06] m^3"]),
    ("crane_operation", "hss=1", ["unknown parameter 'hss'", "did you mean 'hs'"]),
    ("visualization_case", "name=3.3", ["name = '3.3' is unknown", "'1.1', '1.2', '2.1', '2.2'"]),
    ("visualization_case", "nw=none", ["nw = 'none'", "not a number"]),
])
def test_bad_values_exit_2_naming_the_parameter(tmp_path, capsys, case, item, says):
    """A bad value gets its parameter's declared message (name, value, allowed range), exit
    code 2, before anything runs or is written."""
    rc, out, err = run(capsys, "run", case, "--set", item, "--out", tmp_path / "out", *QUICK)
    assert rc == 2
    for s in says:
        assert s in err, (s, err)
    assert not (tmp_path / "out").exists()


# -- osom params, Case.describe, run --help ----------------------------------------------------

def test_describe_lists_every_parameter_once():
    """Every parameter of crane_operation appears once, in the order factory arguments, case,
    solver, components, nodes, fluid; the values are the case's."""
    case = cases.crane_operation()
    df = case.describe()
    assert list(df.columns) == ["name", "value", "unit", "range", "doc", "type", "group"]
    assert df["name"].is_unique
    import dataclasses
    sea = {f"sea.{f.name}" for f in dataclasses.fields(case.sea)          # the main job runs in waves
           if not f.name.startswith("_") and f.name != "spectrum_table"}   # a table, not a setting
    assert set(df["name"]) == set(case.params()) | {f"solver.{n}" for n in osom.model.SOLVER_SETTINGS} | sea
    groups = list(dict.fromkeys(df["group"]))
    assert groups == ["argument", "case", "solver", "sea", "component", "node", "fluid"]
    row = df.set_index("name")
    assert row.loc["seed", "type"] == "int" and row.loc["seed", "value"] == 0
    assert row.loc["payload_mass", "range"] == "[1, 29706.9]"          # resolved for the case's arguments
    assert row.loc["solver.method", "range"] == "'bdf', 'adams', 'euler', 'rk4', 'mri'"
    assert row.loc["boom_ctrl.schedule_x", "type"] == "list of up to 16 float"
    assert row.loc["boom_ctrl.schedule_x", "value"] == case.component("boom_ctrl").params["schedule_x"]
    assert row.loc["fluid.rho", "range"] == "[1, 100000]" and row.loc["fluid.rho", "unit"] == "kg/m^3"
    assert row.loc["t_end", "group"] == "argument"                      # the factory's t_end, once
    with_states = case.describe(states=True)
    assert "boom_ctrl.init.ie" in set(with_states["name"]) and len(with_states) > len(df)
    sea = cases.visualization_case().describe().set_index("name")
    assert sea.loc["sea.hs", "value"] == 6.0 and sea.loc["sea.discretisation", "group"] == "sea"


def test_params_in_three_formats(capsys):
    """The table names every parameter once; CSV (values as --set takes them) and JSON parse
    back to the rows of describe()."""
    case = cases.crane_operation()
    rows = case.describe().to_dict("records")
    rc, table, _ = run(capsys, "params", "crane_operation")
    assert rc == 0
    names = [line.split()[0] for line in table.splitlines()[1:] if not line.startswith("#")]
    assert names == [r["name"] for r in rows]
    rc, text, _ = run(capsys, "params", "crane_operation", "--format", "json")
    assert rc == 0 and json.loads(text) == rows
    rc, text, _ = run(capsys, "params", "crane_operation", "--format", "csv")
    back = list(csv.DictReader(io.StringIO(text)))
    assert rc == 0 and len(back) == len(rows)
    for got, want in zip(back, rows):
        assert case.parse_param(got["name"], got["value"]) == want["value"], got
        assert {k: v for k, v in got.items() if k != "value"} == {k: v for k, v in want.items() if k != "value"}


def test_params_applies_sets(capsys):
    rc, text, _ = run(capsys, "params", "visualization_case", "--set", "name=2.1", "--format", "json")
    rows = {r["name"]: r for r in json.loads(text)}
    assert rc == 0 and rows["name"]["value"] == "2.1" and rows["sea.hs"]["value"] == 10.0


def test_run_help_lists_the_parameters(capsys):
    rc, out, _ = run(capsys, "run", "crane_operation", "--help")
    assert rc == 0 and "--no-plots" in out and "--format" in out
    listed = {line.split()[0] for line in out.splitlines() if line and not line.startswith((" ", "#"))}
    assert set(cases.crane_operation().describe()["name"]) <= listed
    rc, out, _ = run(capsys, "run", "--help")
    assert rc == 0 and "osom params CASE" in out


def test_fluid_and_node_ranges_are_the_c_cores():
    """FLUID_SETTINGS and NODE_SETTINGS mirror csrc/sim.c's checks: each bound is accepted
    when closed and refused when open, and just beyond it is refused, by the C core."""
    from osom import _core
    base = cases.single_cylinder()

    def c_accepts(key, v) -> bool:
        head, _, field = key.partition(".")
        case = base.with_params({})                     # a deep copy
        if head == "fluid":
            setattr(case.fluid, field, v)
        else:
            setattr(case.node(head), field, v)
        try:
            _core.Simulator(*case.to_core())
            return True
        except ValueError:
            return False

    settings = [(f"fluid.{k}", a) for k, a in osom.model.FLUID_SETTINGS.items() if a.type is float]
    settings += [(f"supply.{k}", a) for k, a in osom.model.NODE_SETTINGS.items()]
    for key, a in settings:
        for bound, is_open, beyond in ((a.lo, a.lo_open, -1), (a.hi, a.hi_open, 1)):
            assert c_accepts(key, bound) is not is_open, (key, bound)
            step = max(abs(bound), 1.0) * 1e-9
            assert not c_accepts(key, bound + beyond * step), (key, bound)


# -- --version, osom info, --no-plots, --format --------------------------------------------

def test_version_from_one_place(capsys):
    """`osom --version` (the installed entry point) prints osom.__version__, which is the
    installed distribution's version: pyproject reads it from osom/__init__.py."""
    exe = Path(sys.executable).with_name("osom")
    exe = str(exe) if exe.exists() else shutil.which("osom")
    assert exe, "the osom entry point is not installed"
    p = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == f"osom {osom.__version__}"
    assert importlib.metadata.version("osom") == osom.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", osom.__version__)
    py = (ROOT / "pyproject.toml").read_text()
    assert 'dynamic = ["version"]' in py and 'input = "osom/__init__.py"' in py
    assert main(["--version"]) == 0 and capsys.readouterr().out.strip() == f"osom {osom.__version__}"


def test_info_describes_a_written_vtf(tmp_path, capsys):
    vtf = tmp_path / "op.vtf"
    rc, _, err = run(capsys, "run", "crane_operation", "--t-end", "0.5", "--vtf", vtf, "--fps", "10",
                     "--out", tmp_path, "--no-plots", "--format", "none")
    assert rc == 0, err
    frames = summary(tmp_path, "crane_operation")["animation frames"]
    rc, out, _ = run(capsys, "info", vtf)
    assert rc == 0
    assert f"{frames} frames, t = 0 .. 0.5 s" in out and frames == 6
    for body in ("vessel.hull", "vessel.column", "vessel.boom", "vessel.jib", "vessel.payload"):
        assert re.search(rf"^  {re.escape(body)} +\d+ +\d+  body$", out, re.M), body
    rc, _, err = run(capsys, "info", tmp_path / "nothing.vtf")
    assert rc == 2 and "nothing.vtf" in err


def test_no_plots_writes_no_png(tmp_path, capsys):
    args = ["run", "relief_valve", "--t-end", "0.2", "--format", "none"]
    assert run(capsys, *args, "--out", tmp_path / "a")[0] == 0
    assert list((tmp_path / "a").rglob("*.png"))                      # the control: it plots
    assert run(capsys, *args, "--out", tmp_path / "b", "--no-plots")[0] == 0
    assert not list((tmp_path / "b").rglob("*.png"))
    assert summary(tmp_path / "b", "relief_valve")["files"] == []


@pytest.mark.parametrize("fmt, suffix", [("csv", ".csv"), ("netcdf", ".nc"), ("parquet", ".parquet"),
                                         ("none", None)])
def test_each_format_writes_the_file_it_names(tmp_path, capsys, fmt, suffix):
    """The table in each format holds the run's arrays exactly; none writes no table; no
    temporary file is left behind."""
    if fmt == "netcdf":
        pytest.importorskip("xarray")
        pytest.importorskip("scipy")
    if fmt == "parquet":
        pytest.importorskip("pyarrow")
    rc, _, err = run(capsys, "run", "single_cylinder", "--t-end", "0.5", "--dt-out", "0.05", "--no-plots",
                     "--format", fmt, "--out", tmp_path)
    assert rc == 0, err
    files = sorted(p.name for p in tmp_path.iterdir())
    if suffix is None:
        assert files == ["single_cylinder_summary.json"]
        return
    assert files == [f"single_cylinder{suffix}", "single_cylinder_summary.json"]
    assert summary(tmp_path, "single_cylinder")["files"] == [str(tmp_path / f"single_cylinder{suffix}")]
    want = Simulator(cases.single_cylinder()).run(0.5, 0.05)
    path = tmp_path / files[0]
    if fmt == "netcdf":
        import xarray as xr
        with xr.open_dataset(path) as ds:
            assert np.array_equal(ds["t"].values, want.t)
            for name in want.names:
                assert np.array_equal(ds[name].values, want[name]), name
                assert ds[name].attrs["units"] == want.units[name]
        return
    if fmt == "csv":                            # names, then units, under the provenance comments
        df = pd.read_csv(path, comment="#", header=[0, 1], index_col=0)
        assert [u for _, u in df.columns] == [want.units[n] for n in want.names]
        df.columns = [n for n, _ in df.columns]
    else:
        df = pd.read_parquet(path)
    assert list(df.columns) == list(want.names)
    assert np.array_equal(df.index.to_numpy(), want.t) and np.array_equal(df.to_numpy(), want.data[:, 1:])


def test_a_missing_table_library_is_named_before_the_run(tmp_path, capsys, monkeypatch):
    import importlib.util
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name in ("pyarrow", "fastparquet") else real(name, *a))
    rc, _, err = run(capsys, "run", "single_cylinder", "--format", "parquet", "--out", tmp_path / "o")
    assert rc == 2 and "pip install 'osom[parquet]'" in err and "pyarrow" in err
    assert not (tmp_path / "o").exists()


def test_an_interrupted_write_keeps_the_previous_file(tmp_path, monkeypatch):
    """The table goes to a temporary name first: a write that dies half-way leaves the file
    as it was, and no temporary."""
    from osom import cli
    res = Simulator(cases.single_cylinder()).run(0.2, 0.05)
    path = cli.write_table(res, tmp_path / "r", "csv")
    before = path.read_bytes()

    import osom._files

    def dies(src, dst):                         # Ctrl-C after the rows, before the rename
        assert Path(src).read_bytes() != b"" and Path(dst) == path
        raise KeyboardInterrupt
    monkeypatch.setattr(osom._files.os, "replace", dies)
    with pytest.raises(KeyboardInterrupt):
        cli.write_table(res, tmp_path / "r", "csv")
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


# -- import osom from the source tree ----------------------------------------------------------

def test_import_from_the_source_tree_says_to_install(tmp_path):
    """`python -c 'import osom'` in the repository's root (its osom/ has no compiled _core)
    says to install osom and how to run it, not 'circular import'."""
    if list((ROOT / "osom").glob("_core*")):
        pytest.skip("this source tree holds a compiled _core (an in-place build)")
    p = subprocess.run([sys.executable, "-c", "import osom"], cwd=ROOT, capture_output=True, text=True,
                       timeout=60, env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert p.returncode != 0
    assert "pip install ." in p.stderr and "python -P" in p.stderr and "source tree" in p.stderr
    assert "circular import" not in p.stderr
