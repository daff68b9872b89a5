"""Parameter sweeps over osom's own process pool or any concurrent.futures.Executor.

The own pool (``executor=None``) keeps one case per worker process at a time, so a
worker that dies is known by the case it ran: that case is rerun once in a fresh worker
and, if it dies again, its row records how (the signal or exit code); no other row is
touched.  Its workers ignore SIGINT: a Ctrl-C reaches the parent only, which stops them
(SIGTERM, then SIGKILL), reaps them and raises ``KeyboardInterrupt`` with the rows so far.
"""
from __future__ import annotations

import itertools
import math
import multiprocessing
import numbers
import os
import pickle
import signal
from collections import deque
from concurrent.futures import BrokenExecutor, Executor, as_completed
from multiprocessing.connection import wait as _wait
from typing import Any, Callable, Mapping, Sequence

__all__ = ["sweep", "run_cases", "run_table", "INTERRUPTED", "check_max_workers"]

INTERRUPTED = "interrupted (KeyboardInterrupt) before it finished"
_RERUNS = 1                # a case whose worker died is run at most this many more times


def _run_one(case, t_end, dt_out, metrics):
    from .simulator import Simulator, SolverError
    try:
        res = Simulator(case).run(t_end, dt_out)
    except SolverError as e:
        return {"error": str(e)}
    out = dict(metrics(res)) if metrics else {}
    out.setdefault("wall_time", res.wall_time)
    out.setdefault("error", None)
    return out


def _describe(e: BaseException) -> str:
    return f"{type(e).__name__}: {e}"


def sweep(case, grid: Mapping[str, Sequence[Any]], metrics: Callable | None = None,
          executor: Executor | None = None, mode: str = "product", t_end: float | None = None,
          dt_out: float | None = None, progress: bool = True, max_workers: int | None = None):
    """Run ``case`` for every point of ``grid`` and return one DataFrame row per point.

    grid: parameter name -> values (any name ``case.with_params`` accepts).
    mode: "product" (every combination) or "zip" (values taken side by side).
    metrics: picklable function Results -> dict of numbers (None: only ``wall_time``, s).
    executor: None for osom's own process pool of ``max_workers`` processes, or any
    Executor (a Dask client's ``client.get_executor()`` works unchanged).
    t_end, dt_out (s): the same for every run (default: each case's own).
    progress: a tqdm progress bar.

    Returns a pandas DataFrame: the grid's columns, the metrics, ``wall_time`` and ``error``.
    ValueError for a bad name or value in ``grid`` (as ``case.with_params`` raises it), a
    grid value that is not a sequence, a bad ``t_end`` or ``dt_out`` or an unknown ``mode``,
    before any run.

    All cases are built and checked before any run starts.  A case that fails keeps its
    row, with the message in the ``error`` column (dtype object: None for the rows that
    succeeded, so ``df[df.error.notna()]`` lists the failures): its solver failed, its
    metrics raised, or (own pool) its worker process died twice, see :func:`run_cases`.

    Ctrl-C (KeyboardInterrupt in the calling thread) cancels the pending cases, stops the
    own pool's workers at once and raises ``KeyboardInterrupt`` whose ``.results`` is this
    table so far: the finished rows, the others with ``error`` = "interrupted
    (KeyboardInterrupt) before it finished"."""
    from .model import Case
    from .params import _check_bool
    if not isinstance(case, Case):
        raise ValueError(f"case = {case!r:.60}: allowed an osom.Case (e.g. osom.cases.get({case!r:.40}))"
                         if isinstance(case, str) else f"case: allowed an osom.Case, not {type(case).__name__}")
    if not isinstance(grid, Mapping):
        raise ValueError(f"grid must be a mapping of parameter name -> values, not {type(grid).__name__}")
    _check_bool("progress", progress)                 # progress="no" would show the bar
    keys = list(grid)
    values = [_grid_values(k, grid[k]) for k in keys]       # each once: an iterator is read once
    if mode == "product":
        points = list(itertools.product(*values))
    elif mode == "zip":
        lens = {len(v) for v in values}
        if len(lens) > 1:
            raise ValueError(f"mode='zip' needs equally long value lists, got lengths {sorted(lens)}")
        points = list(zip(*values))
    else:
        raise ValueError(f"mode = {mode!r} is unknown: allowed 'product', 'zip'")
    cases = [case.with_params(dict(zip(keys, p))) for p in points]   # raises before any run
    return run_table(cases, [dict(zip(keys, p)) for p in points], metrics, executor=executor, t_end=t_end,
                     dt_out=dt_out, progress=progress, max_workers=max_workers, desc=f"sweep {case.name}")


def _grid_values(key, values) -> list:
    """The values of grid[key] as a list; ValueError for a single value (a number, a text, a
    NumPy 0-d array) and for no values (the sweep would run nothing and return no rows)."""
    from .params import _scalar
    values = _scalar(values)
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ValueError(f"grid[{key!r}] = {values!r}: allowed a sequence of values, e.g. [{values!r}]")
    out = list(values)
    if not out:
        raise ValueError(f"grid[{key!r}] = {values!r} holds no values: allowed one or more (none would run no case "
                         "and return an empty table)")
    return out


def run_table(cases, labels: Sequence[Mapping], metrics: Callable | None = None, **kw):
    """:func:`run_cases` as a DataFrame: row i is ``labels[i]`` followed by case i's metrics
    and its ``error`` (object column, None where the case succeeded).  On KeyboardInterrupt
    the exception's ``.results`` becomes this table of the rows so far."""
    import pandas  # noqa: F401 - imported now, not in the Ctrl-C path
    if metrics is not None and not callable(metrics):      # else every run, then every row an error
        raise ValueError(f"metrics = {metrics!r:.60}: allowed a function Results -> dict of numbers, or None")
    try:
        rows = run_cases(cases, metrics, **kw)
    except KeyboardInterrupt as e:
        e.results = _frame(labels, getattr(e, "results", None) or [{"error": INTERRUPTED}] * len(cases))
        raise
    return _frame(labels, rows)


def _clash(lab: Mapping, row: dict) -> dict:
    """``row`` (a case's metrics) under ``lab`` (its labels: the grid's values): the labels
    win, and a metric named as a label with another value is an error of that row (it would
    have put the metric's value in the label's column, as if the case had been run there)."""
    clash = [k for k in row if k in lab and k != "error" and not _same_value(row[k], lab[k])]
    out = {**lab, **{k: v for k, v in row.items() if k not in lab}}
    if clash and out.get("error") is None:
        k = clash[0]
        out["error"] = (f"metrics returned {k!r} = {row[k]!r}, a column of the table (this case's {k!r} = "
                        f"{lab[k]!r}): the table keeps the case's value; give the metric another name")
    return out


def _same_value(a, b) -> bool:
    try:
        return bool(a == b) or (a != a and b != b)         # NaN equals NaN here
    except (TypeError, ValueError):                        # arrays: not one truth value
        return False


def _frame(labels, rows):
    import pandas as pd
    rows = [_clash(dict(lab), r) for lab, r in zip(labels, rows)]
    df = pd.DataFrame(rows)
    # object, whatever the mix of rows (pandas would otherwise infer a string dtype whose
    # missing value is NaN); None where the case succeeded
    errors = [None if e is None or (isinstance(e, float) and math.isnan(e)) or e == "" else str(e)
              for e in (r.get("error") for r in rows)]
    df["error"] = pd.Series(errors, index=df.index, dtype=object)
    return df


def check_max_workers(max_workers) -> int | None:
    """``max_workers`` as the number of processes of osom's own pool (None: one per CPU), or
    ValueError naming it and its range (0 is refused, not taken for the default)."""
    if max_workers is None:
        return None
    if isinstance(max_workers, bool) or not isinstance(max_workers, numbers.Real) \
            or not float(max_workers).is_integer() or max_workers < 1:
        raise ValueError(f"max_workers = {max_workers!r} is out of range: allowed an integer >= 1 (None: one "
                         "process per CPU)")
    return int(max_workers)


def run_cases(cases, metrics: Callable | None = None, executor: Executor | None = None,
              t_end: float | None = None, dt_out: float | None = None, progress: bool = False,
              max_workers: int | None = None, desc: str = "cases", on_row: Callable | None = None,
              runner: Callable | None = None) -> list:
    """Run a list of cases (already built and checked) and return one dict of metrics per
    case, in order; a case that fails keeps its row with an ``error`` entry (None when it
    succeeded).  Each case runs to its own t_end and dt_out unless these fix them for all.
    ``on_row(i, row)``, if given, is called in the calling process as soon as case i's row
    is in (in the order the cases finish), e.g. to store it before the others end.

    executor None: osom's own pool of ``max_workers`` processes (default: one per CPU, at
    most one per case); ``metrics`` must then be picklable (a module-level function).
    A worker process that dies (a signal such as SIGKILL from the OOM killer, or an exit)
    fails no other case: its case is rerun once in a fresh worker, and if that one dies
    too the row's error says so, with the signal or exit code.

    ``runner(case, t_end, dt_out, metrics) -> row``, if given (picklable, as ``metrics``), runs
    each job in place of the default (one Simulator run, then ``metrics`` on its Results):
    e.g. several seeds of one sea state in lock step (:mod:`osom.operability.study`), the
    "case" then being whatever it takes, with ``t_end`` and ``dt_out`` attributes.

    Any other ``concurrent.futures.Executor`` runs the cases as it does: a Dask executor
    resubmits the tasks of a lost worker itself (up to its
    ``distributed.scheduler.allowed-failures``, then ``KilledWorker`` in the row); a
    ``ProcessPoolExecutor`` whose worker dies breaks, and every case it had not finished
    gets a ``BrokenProcessPool`` error (rerun those, or use executor=None).

    KeyboardInterrupt (Ctrl-C): the pending cases are cancelled and the exception is
    re-raised with ``.results``, the rows so far (unfinished ones: error "interrupted
    (KeyboardInterrupt) before it finished").  The own pool's workers ignore SIGINT (a
    terminal sends it to the whole process group) and are terminated and reaped before
    the exception propagates; on another executor the cases already running finish there
    (``executor.shutdown(cancel_futures=True)`` or the cluster's own tools stop them)."""
    from .model import CASE_SETTINGS
    t_end = None if t_end is None else CASE_SETTINGS["t_end"].check(t_end)     # before any run
    dt_out = None if dt_out is None else CASE_SETTINGS["dt_out"].check(dt_out)
    cases = list(cases)
    if not cases:
        return []
    jobs = [(c, c.t_end if t_end is None else t_end, c.dt_out if dt_out is None else dt_out) for c in cases]
    runner = _run_one if runner is None else runner
    bar = None
    if progress:
        try:
            from tqdm.auto import tqdm
            bar = tqdm(total=len(jobs), desc=desc, leave=False)
        except ImportError:
            pass
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ValueError(f"executor = {executor!r:.60}: allowed None (osom's own process pool) or a "
                         "concurrent.futures.Executor (one with submit)")
    try:
        if executor is None:
            n = check_max_workers(max_workers)
            return _own_pool(jobs, metrics, min(len(jobs), os.cpu_count() or 1) if n is None else n, bar, on_row,
                             runner)
        return _on_executor(executor, jobs, metrics, bar, on_row, runner)
    finally:
        if bar is not None:
            bar.close()


def _on_executor(executor, jobs, metrics, bar, on_row=None, runner=_run_one):
    futures = [executor.submit(runner, c, te, dt, metrics) for c, te, dt in jobs]
    index = {id(f): i for i, f in enumerate(futures)}
    rows = [None] * len(jobs)

    def row(f):
        try:
            return dict(f.result())
        except BrokenExecutor as e:
            return {"error": f"{_describe(e)} (the executor broke, e.g. one of its worker processes died; this "
                             "case need not be the cause: rerun it, or use executor=None, whose pool reruns "
                             "the case of a dead worker in a fresh one)"}
        except Exception as e:          # raised in the case, or the executor lost it
            return {"error": _describe(e)}

    try:
        for f in as_completed(futures):
            i = index[id(f)]
            rows[i] = row(f)
            if bar is not None:
                bar.update()
            if on_row is not None:
                on_row(i, rows[i])
    except KeyboardInterrupt as e:
        for f in futures:
            f.cancel()
        e.results = [r if r is not None else row(f) if f.done() and not f.cancelled() else {"error": INTERRUPTED}
                     for r, f in zip(rows, futures)]
        raise
    return rows


# -- osom's own pool ----------------------------------------------------------------------

def _sigint_blocked(block: bool) -> None:
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_BLOCK if block else signal.SIG_UNBLOCK, {signal.SIGINT})


def _worker(conn, metrics_blob: bytes) -> None:
    """A pool process: ignores SIGINT (the parent decides), runs one case per message
    (i, pickled (case, t_end, dt_out)) and answers (i, row); None or a closed pipe ends
    it, and so does the parent's death."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _sigint_blocked(False)           # blocked by the parent around the start
    try:
        (metrics, runner), bad = pickle.loads(metrics_blob), None
    except Exception as e:           # e.g. its module cannot be imported here
        metrics, runner, bad = None, None, f"the metrics function cannot be loaded in the worker: {_describe(e)}"
    parent = os.getppid()
    while True:
        if not conn.poll(1.0):
            if os.getppid() != parent:
                return
            continue
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        i, blob = msg
        try:
            row = {"error": bad} if bad else dict(runner(*pickle.loads(blob), metrics))
        except Exception as e:
            row = {"error": _describe(e)}
        try:
            conn.send((i, row))
        except Exception as e:       # a metric that does not pickle
            conn.send((i, {"error": f"the case's row cannot be sent back: {_describe(e)}"}))


def _how(exitcode) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit code {exitcode}"


class _Slot:
    def __init__(self, ctx, metrics_blob):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker, args=(child, metrics_blob), daemon=True,
                                name="osom-sweep-worker")
        _sigint_blocked(True)        # no SIGINT between the fork and the worker's SIG_IGN
        try:
            self.proc.start()
        finally:
            _sigint_blocked(False)
            child.close()
        self.task = None


def _own_pool(jobs, metrics, nworkers, bar, on_row=None, runner=_run_one):
    try:
        metrics_blob = pickle.dumps((metrics, runner))
    except Exception as e:
        raise TypeError(f"metrics must be picklable to run on a process pool (a module-level function, not a "
                        f"lambda or a nested function), got {metrics!r}: {_describe(e)}") from e
    ctx = multiprocessing.get_context()
    n = len(jobs)
    rows: list = [None] * n
    deaths: list[list[str]] = [[] for _ in range(n)]
    todo = deque(range(n))
    slots: list[_Slot] = []
    idle_deaths = 0
    interrupted = False

    def done(i, row):
        rows[i] = row
        if bar is not None:
            bar.update()
        if on_row is not None:
            on_row(i, row)

    def dead(s):
        nonlocal idle_deaths
        s.proc.join(5.0)
        if s.proc.is_alive():        # its pipe broke but it runs on: stop it
            s.proc.kill()
            s.proc.join()
        slots.remove(s)
        s.conn.close()
        i, s.task = s.task, None
        if i is None:
            idle_deaths += 1
            if idle_deaths > 2 * nworkers + 2:
                raise RuntimeError(f"osom's sweep workers keep dying between cases (last: {_how(s.proc.exitcode)})")
            return
        deaths[i].append(_how(s.proc.exitcode))
        if len(deaths[i]) <= _RERUNS:
            todo.append(i)
        else:
            done(i, {"error": f"the worker process running this case died ({deaths[i][0]}) and so did the fresh one "
                              f"it was rerun in ({'; '.join(deaths[i][1:])}); not rerun again"})

    try:
        while todo or any(s.task is not None for s in slots):
            while todo:              # give every idle worker a case, start workers as needed
                s = next((s for s in slots if s.task is None), None)
                if s is None:
                    if len(slots) >= nworkers:
                        break
                    s = _Slot(ctx, metrics_blob)
                    slots.append(s)
                i = todo.popleft()
                try:
                    blob = pickle.dumps(jobs[i])
                except Exception as e:
                    done(i, {"error": f"the case cannot be sent to a worker: {_describe(e)}"})
                    continue
                s.task = i
                try:
                    s.conn.send((i, blob))
                except OSError:      # the worker is already gone: its sentinel tells how
                    pass
            busy = [s for s in slots if s.task is not None]
            ready = set(_wait([s.conn for s in busy] + [s.proc.sentinel for s in slots]))
            for s in list(slots):
                if s.conn in ready or s.proc.sentinel in ready:
                    if s.task is not None:
                        try:
                            if s.conn.poll(0):
                                i, row = s.conn.recv()
                                s.task = None
                                done(i, row)
                        except (EOFError, OSError, pickle.UnpicklingError):
                            pass     # died while answering
                    if s.proc.sentinel in ready or (s.task is not None and not s.proc.is_alive()):
                        dead(s)
        return rows
    except KeyboardInterrupt as e:
        interrupted = True
        e.results = [r if r is not None else {"error": INTERRUPTED} for r in rows]
        raise
    finally:
        _stop(slots, graceful=not interrupted)


def _stop(slots, graceful: bool) -> None:
    """End every worker and reap it (no zombies), even through another Ctrl-C: politely
    when the pool is done, at once (SIGTERM, then SIGKILL) when it is interrupted."""
    while True:
        try:
            if graceful:
                for s in slots:
                    try:
                        s.conn.send(None)
                    except OSError:
                        pass
                for s in slots:
                    s.proc.join(5.0)
            for s in slots:
                if s.proc.is_alive():
                    s.proc.terminate()
            for s in slots:
                s.proc.join(1.0)
                if s.proc.is_alive():
                    s.proc.kill()
                    s.proc.join()
            for s in slots:
                s.conn.close()
            return
        except KeyboardInterrupt:
            graceful = False
