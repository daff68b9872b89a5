"""Parameter sweeps over a local process pool or any concurrent.futures.Executor."""
from __future__ import annotations

import itertools
import os
from concurrent.futures import Executor, ProcessPoolExecutor
from typing import Any, Callable, Mapping, Sequence

__all__ = ["sweep", "run_cases"]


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


def sweep(case, grid: Mapping[str, Sequence[Any]], metrics: Callable | None = None,
          executor: Executor | None = None, mode: str = "product", t_end: float | None = None,
          dt_out: float | None = None, progress: bool = True, max_workers: int | None = None):
    """Run ``case`` for every point of ``grid`` and return one DataFrame row per point.

    grid: parameter name -> values (any name ``case.with_params`` accepts).
    mode: "product" (every combination) or "zip" (values taken side by side).
    metrics: picklable function Results -> dict of numbers.
    executor: None for a local process pool, or any Executor (a Dask client's
    ``client.get_executor()`` works unchanged).  All cases are built and
    checked before any run starts; a case whose solver fails keeps its row,
    with the message in the ``error`` column."""
    import pandas as pd
    keys = list(grid)
    if mode == "product":
        points = list(itertools.product(*(list(grid[k]) for k in keys)))
    elif mode == "zip":
        lens = {len(list(grid[k])) for k in keys}
        if len(lens) > 1:
            raise ValueError(f"mode='zip' needs equally long value lists, got lengths {sorted(lens)}")
        points = list(zip(*(list(grid[k]) for k in keys)))
    else:
        raise ValueError(f"mode = {mode!r} is unknown: allowed 'product', 'zip'")
    cases = [case.with_params(dict(zip(keys, p))) for p in points]   # raises before any run
    rows = run_cases(cases, metrics, executor=executor, t_end=t_end, dt_out=dt_out, progress=progress,
                     max_workers=max_workers, desc=f"sweep {case.name}")
    df = pd.DataFrame([{**dict(zip(keys, p)), **r} for p, r in zip(points, rows)])
    if "error" not in df:
        df["error"] = None
    return df


def run_cases(cases, metrics: Callable | None = None, executor: Executor | None = None,
              t_end: float | None = None, dt_out: float | None = None, progress: bool = False,
              max_workers: int | None = None, desc: str = "cases") -> list:
    """Run a list of cases (already built and checked) on ``executor`` (None: a local
    process pool; any ``concurrent.futures.Executor``, e.g. a Dask client's
    ``client.get_executor()``) and return one dict of metrics per case, in order.  A case
    whose solver fails, or whose worker dies, keeps its row with an ``error`` entry."""
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=max_workers or min(len(cases), os.cpu_count() or 1) or 1)
    try:
        # each case's own t_end and dt_out unless the caller fixes them for all
        futures = [executor.submit(_run_one, c, c.t_end if t_end is None else t_end,
                                   c.dt_out if dt_out is None else dt_out, metrics) for c in cases]
        it = futures
        if progress:
            try:
                from tqdm.auto import tqdm
                it = tqdm(futures, total=len(futures), desc=desc, leave=False)
            except ImportError:
                pass
        rows = []
        for f in it:
            try:
                rows.append(dict(f.result()))
            except Exception as e:   # a worker that died: keep the row
                rows.append({"error": f"{type(e).__name__}: {e}"})
    finally:
        if own:
            executor.shutdown()
    return rows
