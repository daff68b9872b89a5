"""Sweeps that survive their workers (issue 14, items 13, 14, 15 and the sweep half of 5):
a worker killed by a signal fails only its own row, exceptions with attributes cross
process boundaries, the error column lists exactly the failures, and Ctrl-C stops the
pool at once and hands back the rows finished so far.

The metrics functions are module-level so that the pool's workers can unpickle them
(pytest puts tests/ on sys.path, and a worker imports this module by name)."""
import json
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import osom
from osom import Simulator, SolverError, studies
from osom.sweep import run_cases

HERE = os.path.dirname(os.path.abspath(__file__))
T_ENDS = [0.3, 0.4, 0.5, 0.6]        # the grid: each point is told apart by its last time


def _base():
    return osom.cases.single_cylinder(t_end=0.5)          # a run takes milliseconds


def _within(seconds, fn, *args, **kw):
    """fn(*args, **kw) in a thread; fail (instead of hanging the suite) if it takes longer."""
    out = {}

    def target():
        try:
            out["value"] = fn(*args, **kw)
        except BaseException as e:                        # noqa: BLE001 - handed to the test
            out["error"] = e

    th = threading.Thread(target=target, daemon=True)
    th.start()
    th.join(seconds)
    assert not th.is_alive(), f"{getattr(fn, '__name__', fn)} did not return within {seconds} s"
    if "error" in out:
        raise out["error"]
    return out["value"]


def _t_last(res):
    return round(float(res.t[-1]), 6)


def _metric(res):
    return {"x_end": float(res["cylinder.x"][-1]), "t_last": _t_last(res)}


def _kill_at_04(res):
    """SIGKILL the worker at the grid point t_end = 0.4, every time it is run."""
    if _t_last(res) == 0.4:
        with open(os.environ["OSOM_TEST_ATTEMPTS"], "a") as f:
            f.write(f"{os.getpid()}\n")
        os.kill(os.getpid(), signal.SIGKILL)
    return _metric(res)


def _kill_first_time_at_05(res):
    """SIGKILL the worker at t_end = 0.5 the first time only (a worker lost once, e.g. to
    the OOM killer): its rerun must succeed."""
    if _t_last(res) == 0.5:
        marker = os.environ["OSOM_TEST_ATTEMPTS"]
        if not os.path.exists(marker):
            open(marker, "w").close()
            os.kill(os.getpid(), signal.SIGKILL)
    return _metric(res)


def _raise_solver_error_at_04(res):
    """A SolverError raised inside a worker (as when a metrics function runs a simulation
    of its own that fails), with its t and results."""
    if _t_last(res) == 0.4:
        raise SolverError("metrics run failed", 0.125, res)
    return _metric(res)


# -- item 13: a worker that dies --------------------------------------------------------

def test_a_killed_worker_fails_only_its_row_after_one_rerun(tmp_path, monkeypatch):
    """The case that kills its worker every time is run twice (once more in a fresh worker),
    then its row records the death and the signal; every other row finishes."""
    attempts = tmp_path / "attempts"
    monkeypatch.setenv("OSOM_TEST_ATTEMPTS", str(attempts))
    df = _within(60, osom.sweep, _base(), {"t_end": T_ENDS}, metrics=_kill_at_04, progress=False,
                 max_workers=2)
    assert list(df.t_end) == T_ENDS
    failed = df[df.error.notna()]
    assert list(failed.t_end) == [0.4]
    msg = failed.error.iloc[0]
    assert "died" in msg and "SIGKILL" in msg, msg
    assert len(attempts.read_text().split()) == 2           # one rerun, not more
    ok = df[df.error.isna()]
    assert list(ok.t_last) == [0.3, 0.5, 0.6] and np.isfinite(ok.x_end).all()


def test_a_worker_lost_once_is_rerun_and_its_row_finishes(tmp_path, monkeypatch):
    monkeypatch.setenv("OSOM_TEST_ATTEMPTS", str(tmp_path / "killed_once"))
    df = _within(60, osom.sweep, _base(), {"t_end": T_ENDS}, metrics=_kill_first_time_at_05, progress=False,
                 max_workers=2)
    assert (tmp_path / "killed_once").exists()               # the worker was killed once
    assert df.error.isna().all(), df.error.tolist()
    assert list(df.t_last) == T_ENDS


def test_run_cases_names_the_exit_of_a_worker_that_exits():
    rows = _within(60, run_cases, [_base().with_params({"t_end": t}) for t in (0.3, 0.4)],
                   _exit_at_04, max_workers=1)
    assert rows[0]["error"] is None
    assert "died" in rows[1]["error"] and "exit code 3" in rows[1]["error"], rows[1]["error"]


def _exit_at_04(res):
    if _t_last(res) == 0.4:
        os._exit(3)
    return _metric(res)


# -- item 14: exceptions with attributes pickle -----------------------------------------

def test_solver_error_pickles_with_its_time_and_results():
    with pytest.raises(SolverError) as info:
        Simulator(_base().with_params({"solver.max_steps": 20})).run()
    e = info.value
    e2 = pickle.loads(pickle.dumps(e))
    assert type(e2) is SolverError and str(e2) == str(e) and "max_steps" not in repr(type(e2))
    assert e2.t == e.t and e.t > 0
    assert np.array_equal(e2.results.data, e.results.data) and len(e2.results) >= 1
    assert pickle.loads(pickle.dumps(SolverError("no results", 1.0, None))).results is None


def test_osom_exceptions_with_attributes_pickle():
    """The OSError of a failed export and the KeyboardInterrupt of an interrupted sweep
    carry ``.results`` across a process boundary too."""
    res = Simulator(_base()).run()
    for e in (OSError("vtf: write failed (case 'x', t = 0.1 s)"), KeyboardInterrupt("sweep interrupted")):
        e.results = res
        e2 = pickle.loads(pickle.dumps(e))
        assert type(e2) is type(e) and str(e2) == str(e)
        assert np.array_equal(e2.results.data, res.data)


def test_a_solver_error_raised_in_a_worker_reaches_its_row_only():
    """On the caller's own process pool the exception crosses the pool and lands in its
    row; before, it could not be unpickled and broke the pool for every row."""
    with ProcessPoolExecutor(2) as ex:
        df = _within(60, osom.sweep, _base(), {"t_end": T_ENDS}, metrics=_raise_solver_error_at_04,
                     executor=ex, progress=False)
    failed = df[df.error.notna()]
    assert list(failed.t_end) == [0.4]
    assert failed.error.iloc[0] == "SolverError: metrics run failed"
    assert list(df[df.error.isna()].t_last) == [0.3, 0.5, 0.6]
    # and on the default pool
    df = _within(60, osom.sweep, _base(), {"t_end": T_ENDS}, metrics=_raise_solver_error_at_04,
                 progress=False, max_workers=2)
    assert list(df[df.error.notna()].t_end) == [0.4]


def test_a_solver_error_future_keeps_its_t():
    with ProcessPoolExecutor(1) as ex:
        fut = ex.submit(_raise_solver_error_at_04, Simulator(_base()).run(0.4, 0.1))
        with pytest.raises(SolverError) as info:
            _within(60, fut.result)
    assert info.value.t == 0.125 and _t_last(info.value.results) == 0.4


# -- item 15: the error column ------------------------------------------------------------

@pytest.mark.parametrize("executor", [None, "threads"])
def test_error_column_is_object_with_none_for_successful_rows(executor):
    grid = {"solver.max_steps": [500000, 20, 500000]}
    ex = ThreadPoolExecutor(2) if executor else None
    try:
        df = _within(60, osom.sweep, _base(), grid, metrics=_metric, executor=ex, progress=False, max_workers=2)
        clean = _within(60, osom.sweep, _base(), {"load": [1e4, 2e4]}, executor=ex, progress=False,
                        max_workers=2)
    finally:
        if ex:
            ex.shutdown()
    assert df.error.dtype == object and clean.error.dtype == object
    assert list(df[df.error.notna()].index) == [1]
    assert df.error[0] is None and df.error[2] is None
    assert "CVODE" in df.error[1] or "max_steps" in df.error[1]
    assert clean.error.tolist() == [None, None]


def test_sensitivity_table_error_column_is_object():
    """studies.sensitivity builds its table the same way (its t_end x 0.8 row fails)."""
    with ThreadPoolExecutor(2) as ex:
        df = _within(60, studies.sensitivity, _base(), {"t_end": "t_end"}, executor=ex,
                     metrics=_raise_solver_error_at_04)
    assert df.error.dtype == object
    assert list(df.scale[df.error.notna()]) == [0.8] and df.error.tolist().count(None) == 2


# -- item 5 (sweeps): Ctrl-C --------------------------------------------------------------

CTRL_C_SCRIPT = r"""
import json, os, sys, time
import osom
sys.path.insert(0, sys.argv[2])
from test_reliability_sweep import _children

def mark(res):
    # quick rows leave a marker so that the test interrupts while only long rows run
    if res.t[-1] < 1.0:
        open(os.path.join(sys.argv[1], f"done-{os.getpid()}-{time.time_ns()}"), "w").close()
    return {"t_last": float(res.t[-1])}

if __name__ == "__main__":
    case = osom.cases.crane_operation(hs=0.0, t_end=0.2)
    grid = {"t_end": [0.2, 0.2, 900.0, 900.0, 900.0]}      # each long row: 10 s of work or more
    print("READY", flush=True)
    try:
        osom.sweep(case, grid, metrics=mark, progress=False, max_workers=2)
        print(json.dumps({"finished": True}), flush=True)
    except KeyboardInterrupt as e:
        caught = time.time()
        df = getattr(e, "results", None)
        print(json.dumps({"caught": caught, "children": _children(os.getpid()),
                          "rows": None if df is None else df[["t_end", "t_last", "error"]].to_dict("records")}),
              flush=True)
"""


def _children(pid):
    """The child processes of pid (zombies too), leaving out multiprocessing's own helpers
    (the resource tracker and the forkserver of the spawn and forkserver start methods)."""
    out = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{tid}/children") as f:
            for child in f.read().split():
                try:
                    with open(f"/proc/{child}/cmdline", "rb") as g:
                        cmd = g.read()
                except FileNotFoundError:
                    continue
                if b"multiprocessing.resource_tracker" not in cmd and b"multiprocessing.forkserver" not in cmd:
                    out.append(int(child))
    return out


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_stops_the_sweep_promptly_and_returns_finished_rows(tmp_path):
    """SIGINT to the whole process group (as a terminal's Ctrl-C sends it, to the parent and
    its workers alike) while two long cases run: the sweep raises KeyboardInterrupt within
    2 s, carrying the two finished rows and the unfinished ones marked; the workers are gone
    (not left computing, not zombies)."""
    script = tmp_path / "sweep_ctrl_c.py"
    script.write_text(textwrap.dedent(CTRL_C_SCRIPT))
    marks = tmp_path / "marks"
    marks.mkdir()
    p = subprocess.Popen([sys.executable, "-P", str(script), str(marks), HERE], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    workers = []
    try:
        assert p.stdout.readline().strip() == "READY"
        deadline = time.time() + 60
        while len(os.listdir(marks)) < 2 and time.time() < deadline and p.poll() is None:
            time.sleep(0.05)
        assert len(os.listdir(marks)) == 2, "the two quick rows did not finish"
        time.sleep(0.5)                                   # the long rows are running now
        # the workers: those that marked a quick row, and the script's children
        workers = sorted({int(m.split("-")[1]) for m in os.listdir(marks)} | set(_children(p.pid)))
        sent = time.time()
        os.killpg(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=20)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
        for w in workers:                                 # leave nothing behind if it failed
            if _alive(w):
                os.kill(w, signal.SIGKILL)
    report = json.loads(out.strip().splitlines()[-1])
    assert "caught" in report, (out, err)
    assert report["caught"] - sent < 2.0
    assert report["children"] == []                       # reaped: no zombies, none running
    assert not any(_alive(w) for w in workers)            # not computing in the background
    rows = report["rows"]
    assert rows is not None, "KeyboardInterrupt without .results"
    assert [r["t_end"] for r in rows] == [0.2, 0.2, 900.0, 900.0, 900.0]
    assert [r["error"] for r in rows[:2]] == [None, None] and [r["t_last"] for r in rows[:2]] == [0.2, 0.2]
    assert all("interrupted" in r["error"] for r in rows[2:]), rows


def test_zero_workers_is_refused_not_taken_for_the_default(capsys):
    """max_workers = 0 (or --workers 0) is nonsense and is refused with the parameter's name
    and range; it was taken for "one per CPU" (0 is falsy) and the sweep ran."""
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match=r"max_workers = .* is out of range: allowed an integer >= 1"):
            run_cases([_base()], max_workers=bad)
    from osom.operability import PayloadSwing, Study
    case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=60.0)
    with pytest.raises(ValueError, match=r"max_workers = 0 is out of range: allowed an integer >= 1"):
        Study(case, [PayloadSwing(limit=0.5)], tp=[8.0], heading=[0.0], max_workers=0)
    import argparse
    from osom.operability import cli
    p = argparse.ArgumentParser()
    cli.add_parser(p.add_subparsers())
    args = p.parse_args(["operability", "crane_operation", "--workers", "0", "--no-progress"])
    assert args.fn(args) == 2                                  # refused before any run
    assert "--workers = 0 is out of range: allowed >= 1" in capsys.readouterr().err
