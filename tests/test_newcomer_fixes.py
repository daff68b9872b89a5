"""What a newcomer met on the command line and in the documents (this session's read-only
review): each test says what it checks and was seen failing before its fix."""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import osom


class _Stop(Exception):
    pass


def _argv(tmp_path, *extra):
    return ["operability", "crane_operation", "--tp", "8", "--heading", "0", "--seeds", "1", "--workers", "1",
            "--no-progress", "--out", str(tmp_path / "out"), *extra]


def test_osom_operability_set_takes_values_in_the_parameters_types(tmp_path, monkeypatch):
    """``osom operability --set payload_mass=25e3 --set seed=3``: the study gets a case with
    a 25 t payload and seed 3.  Seen failing: every --set value reached with_params as text
    ("payload_mass = '25e3' (str) has the wrong type"), exit 2, for any parameter."""
    from osom.cli import main
    from osom.operability.study import Study
    seen = {}

    def grab(self):
        seen["args"] = dict(self.base.args)
        raise _Stop
    monkeypatch.setattr(Study, "run", grab)
    with pytest.raises(_Stop):
        main(_argv(tmp_path, "--set", "payload_mass=25e3", "--set", "seed=3"))
    assert seen["args"]["payload_mass"] == 25e3 and seen["args"]["seed"] == 3


def test_osom_operability_without_xarray_says_so_before_the_study(tmp_path, monkeypatch, capsys):
    """Without xarray (not a base dependency: the extra ``osom[operability]``), exit 2 naming
    the extra before the study.  Seen failing: the whole study ran, then a traceback
    (ModuleNotFoundError in Study.dataset) and nothing written."""
    from osom.cli import main
    from osom.operability.study import Study

    def no_study(self):
        raise AssertionError("the study ran before the missing xarray was reported")
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "xarray" else real(name, *a))
    monkeypatch.setattr(Study, "run", no_study)
    assert main(_argv(tmp_path)) == 2
    assert "pip install 'osom[operability]'" in capsys.readouterr().err


def test_the_printed_table_gives_the_bracket_and_the_whole_criterion_name():
    """A cell of ``osom operability``'s table: the bracket [hs_limit, hs_fail) and the
    governing criterion in full.  Seen failing: names cut to 7 characters (relief_hp_relief
    and relief_lp_relief both "relief_") and a cell failing at 1 m below the range printed
    "0.00 [cavitat]", read as a failure in calm water."""
    from osom.operability.cli import _cell_text
    assert _cell_text(0.0, 1.0, "cavitation") == "[0.00, 1.00) cavitation"
    assert _cell_text(1.5, 1.75, "relief_hp_relief") == "[1.50, 1.75) relief_hp_relief"
    assert _cell_text(4.0, float("nan"), "") == "[4.00, inf)"
    assert _cell_text(float("nan"), float("nan"), "") == "failed"


def test_a_wave_heading_in_degrees_is_refused_wherever_a_sea_takes_one(tmp_path, capsys):
    """A sea's heading is in rad within one turn either way, as the case factories' angles:
    ``--set sea.heading=180``, ``Case.with_params({"sea.heading": 180})``, ``Sea(heading=180)``
    and a Study's headings of 180 are refused naming the range; 2 pi and -pi are taken.  Seen
    failing: sea.heading's range was (-inf, inf), so 180 (meant as degrees) ran as 180 rad
    (28.6 turns: a sea from 193 deg) without a word."""
    from osom.cli import main
    from osom.operability import PayloadSwing, Study
    assert main(["run", "crane_operation", "--set", "sea.heading=180", "--t-end", "0.1", "--out",
                 str(tmp_path / "out"), "--no-plots"]) == 2
    assert "sea.heading = 180" in capsys.readouterr().err
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=20.0)
    with pytest.raises(ValueError, match=r"sea.heading = 180.* allowed \[-6.28319, 6.28319\] rad"):
        case.with_params({"sea.heading": 180.0})
    with pytest.raises(ValueError, match=r"^heading = 180.* allowed \[-6.28319, 6.28319\] rad"):
        osom.waves.Sea(hs=1.0, tp=8.0, heading=180.0)
    with pytest.raises(ValueError, match=r"^heading = 180.0 is out of range"):
        Study(case, [PayloadSwing(limit=0.5)], tp=[8.0], heading=[180.0])
    assert case.with_params({"sea.heading": 2 * np.pi}).sea.heading == 2 * np.pi
    assert osom.waves.Sea(hs=1.0, tp=8.0, heading=-np.pi).heading == -np.pi


@pytest.mark.parametrize("name", ["fmudir/", "nosuffix", "model.zip"])
def test_fmu_export_refuses_a_path_that_names_no_fmu_file(tmp_path, capsys, name):
    """``osom fmu CASE -o fmudir/`` (a folder not there yet), ``-o nosuffix``, ``-o model.zip``:
    exit 2 naming the path and the .fmu file to give, nothing written.  Seen failing: a zip
    named ``fmudir`` (the slash dropped) or ``nosuffix`` was written, which FMI importers do
    not take for an FMU."""
    from osom.cli import main
    target = str(tmp_path / name) + ("/" if name.endswith("/") else "")
    assert main(["fmu", "single_cylinder", "-o", target]) == 2
    err = capsys.readouterr().err
    assert repr(target) in err and ".fmu" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("option,value,key", [("--dt-out", "2e6", "dt_out"), ("--t-end", "2e6", "t_end"),
                                              ("--t-end", "0", "t_end")])
def test_osom_run_holds_t_end_and_dt_out_to_the_ranges_set_holds(tmp_path, monkeypatch, capsys, option, value, key):
    """``osom run --dt-out 2e6`` and ``--t-end 2e6`` are refused as ``--set dt_out=2e6`` is,
    naming the option and the declared range (0, 1e+06] s, before the run.  Seen failing:
    --dt-out 2e6 ran, and --t-end's message said (0, inf)."""
    from osom.cli import main

    def no_run(*a, **k):
        raise AssertionError("the case ran")
    monkeypatch.setattr(osom.Simulator, "run", no_run)
    assert main(["run", "single_cylinder", option, value, "--out", str(tmp_path / "out"), "--no-plots"]) == 2
    assert f"{option}: {key} = " in capsys.readouterr().err


def test_osom_cases_lines_up_every_name(capsys):
    """``osom cases``: every description starts in one column, the longest name's width + 1.
    Seen failing: names padded to 18, so splash_zone_lowering (20) pushed its line out."""
    from osom.cli import main
    assert main(["cases"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()]
    names = osom.cases.list_cases()
    width = max(len(n) for n in names)
    assert len(lines) == len(names)
    for ln, n in zip(lines, names):
        assert ln.startswith(n) and ln[len(n):width + 1].strip() == "" and ln[width + 1] != " "


def test_rotary_friction_is_in_rotary_units():
    """The motor's and the joint (slew) motor's friction acts on an angular velocity and gives a
    torque: their friction_* parameters are in N m, rad/s, N m s/rad, N m/rad, and the joint
    motor's LuGre state z in rad (the joint cylinder's stays in m, its friction in N, m/s);
    the names and values are unchanged.  Seen failing: both motors took the linear block (N s/m,
    m/s, N/m) and the joint motor shared the cylinder's state table (slew_motor.z [m])."""
    from osom.model import component_types
    t = component_types()
    for kind in ("motor", "joint_motor"):
        units = {p["name"]: p["unit"] for p in t[kind]["params"]}
        assert (units["friction_fc"], units["friction_vs"], units["friction_b"], units["friction_sigma0"],
                units["friction_sigma1"]) == ("N m", "rad/s", "N m s/rad", "N m/rad", "N m s/rad"), kind
    assert dict((n, u) for n, u, *_ in t["joint_motor"]["states"])["z"] == "rad"
    assert dict((n, u) for n, u, *_ in t["joint_cylinder"]["states"])["z"] == "m"
    units = {p["name"]: p["unit"] for p in t["joint_cylinder"]["params"]}
    assert (units["friction_b"], units["friction_vs"]) == ("N s/m", "m/s")
    res = osom.Simulator(osom.cases.crane_operation(hs=0.0, t_end=0.1)).run()
    assert res.units["slew_motor.z"] == "rad" and res.units["boom_cyl.z"] == "m"


def test_a_study_brings_the_vessel_plus_wave_heading_within_one_turn():
    """A ship heading 3.5 rad in head seas (pi): the study's sea heading 3.5 + pi - 2 pi (the
    same direction within sea.heading's one turn); a sum inside the turn is kept bit for bit
    (the cache keys of earlier studies).  Seen failing (the review, after sea.heading got its
    range): the study refused 'sea.heading = 6.64', a value the user never typed."""
    import math
    from osom.operability import PayloadSwing, Study
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=20.0)
    st = Study(case, [PayloadSwing(limit=0.5)], tp=[8.0], heading=[math.pi], vessel_heading=3.5)
    assert st.case_for(1.0, 8.0, math.pi, 0).sea.heading == pytest.approx(3.5 + math.pi - 2 * math.pi, abs=1e-15)
    st = Study(case, [PayloadSwing(limit=0.5)], tp=[8.0], heading=[math.pi], vessel_heading=1.0)
    assert st.case_for(1.0, 8.0, math.pi, 0).sea.heading == 1.0 + math.pi


def test_headings_in_degrees_and_the_live_pages_dp_heading_are_checked_where_given(tmp_path, capsys):
    """``osom operability --heading 400`` (degrees there) names --heading and [-360, 360] deg
    (it said radians); the live page's dp heading is held to dp.psi_set's range, one turn
    (it took 4 pi, then Live.set_dp refused it)."""
    from osom.cli import main
    from osom.live_server.protocol import ProtocolError, parse
    argv = _argv(tmp_path)
    argv[argv.index("--heading") + 1] = "400"
    assert main(argv) == 2
    assert "--heading = 400 is out of range: allowed [-360, 360] deg" in capsys.readouterr().err
    with pytest.raises(ProtocolError, match="heading"):
        parse('{"cmd": "dp", "heading": 7.0}')
    assert parse('{"cmd": "dp", "heading": 6.0}')["heading"] == 6.0


def test_the_subpackages_the_readme_calls_are_there_after_import_osom():
    """``import osom; osom.fmu.export(...)`` and ``osom.live_server.start(...)`` as the README
    writes them (a review of the FMU and live features: AttributeError, module 'osom' has no
    attribute 'fmu', seen failing); each subpackage is imported on first use, in a fresh
    interpreter so that no other test's import hides it; an unknown name is still an
    AttributeError."""
    import subprocess
    import sys
    code = ("import osom, sys\n"
            "assert 'osom.fmu' not in sys.modules\n"
            "print(osom.fmu.export.__name__, osom.live_server.start.__name__, osom.weather.load_scatter.__name__,"
            " osom.operability.Study.__name__, osom.splash.simplified_method.__name__)\n"
            "try:\n    osom.nosuch\nexcept AttributeError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["export start load_scatter Study simplified_method",
                                           "module 'osom' has no attribute 'nosuch'"]


def test_osom_live_without_websockets_says_to_install_the_live_extra(monkeypatch, capsys):
    """Without ``websockets`` (or ``wsproto``) uvicorn serves the page but answers its WebSocket
    with 404, so the page never connects (seen failing: ``osom live`` started and said
    nothing); it now stops at once naming the live extra."""
    import sys
    from osom.cli import main
    monkeypatch.setitem(sys.modules, "websockets", None)
    monkeypatch.setitem(sys.modules, "wsproto", None)         # uvicorn takes either
    assert main(["live", "crane_operation", "--t-end", "0.1", "--port", "0"]) == 2
    assert "pip install 'osom[live]'" in capsys.readouterr().err
