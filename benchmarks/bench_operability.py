"""Operability benchmark (issue 16): the crane operation's limiting-Hs table with the
frequency-domain screening against a brute-force grid, and the screening's linear response
against long time-domain runs.

    python benchmarks/bench_operability.py                      # the whole table + full brute force + FD/TD
    python benchmarks/bench_operability.py --parts table brute  # choose parts
    python benchmarks/bench_operability.py --parts table brute --tp 8 10 --headings 0 180 --workers 2
                                                                # a subset: table and brute force on 4 cells

The first command runs everything on a quiet machine (the full brute force is 42 x 45 =
1890 runs: hours on 2 cores, see RESULTS.md); ``--cache DIR`` lets an interrupted one resume.

* ``table``: osom.cases.crane_operation (60 s, its default moves) with
  ``crane_operation_criteria`` over 6 Tp x 7 headings, 3 seeds, tol ``--tol`` (default
  0.1 m; the brute force's grid step is 0.25 m, so 0.25 is the comparison at equal
  resolution), Hs from
  ``--hs-min`` (default 0.5 m, the brute-force grid's first level: the search's range is
  the brute force's, a cell below it reports "below hs_min" with limit 0 as the brute force
  does) up to 4 m, screening on, the cells in waves from their neighbours and failing
  levels stopped early (``--no-neighbours``, ``--no-early-stop``: the fourth round's search);
  records runs, simulated seconds, levels (stopped ones), wall and CPU time.
* ``brute``: the same cells at every Hs from 0.5 to 4 m in 0.25 m steps, all in the time
  domain (15 levels x 3 seeds a cell), and the check that the search's limit lies within
  one tolerance (the table's) of the brute-force bracket [largest passing grid level, next level).
* ``bias``: each criterion's screening estimate against its own brute-force limit, cell by
  cell (:func:`part_bias`; with ``--cache`` holding the brute force's runs nothing is
  simulated).
* ``floor``: the fewest simulated seconds of a search confirming each cell of the table
  written by ``--parts table --out OUT`` (read back from OUT_table.nc and ``--cache``) in the
  time domain, and the largest ratio to the brute force's seconds in OUT (:func:`part_floor`).
* ``fdtd``: in Hs 1 m, Tp 8 s, three headings, the screening's standard deviations (vessel
  heave, roll, pitch, crane tip, payload swing, chamber pressures) against 3 seeds of 400 s
  runs held at the critical pose (the first 100 s dropped), with 200 wave components.

Writes benchmarks/results_operability.json (merged with what is there: each part's entry is
replaced when it runs), with the machine's load average before and after each part.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

import osom
from osom import operability as op
from osom._files import atomic_write

sys.path.append(os.path.dirname(os.path.abspath(__file__)))     # _common, also under python -P
from _common import load_average as _load  # noqa: E402

HERE = Path(__file__).resolve().parent
TP = [6.0, 7.0, 8.0, 10.0, 12.0, 14.0]
HEADINGS_DEG = [0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0]
GRID = [0.5 + 0.25 * k for k in range(15)]           # 0.5 .. 4.0 m


def _git():
    import subprocess
    try:
        return subprocess.run(["git", "-C", str(HERE), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""




def _cpu():
    """CPU seconds of this process and its reaped children (the pool's workers, joined at
    the end of every batch): the work done, independent of the other processes' load."""
    import resource
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def _case():
    return osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=60.0)


_CACHE = None        # --cache: a folder of finished runs (an interrupted benchmark resumes)
_WORKERS = None      # --workers: processes of osom's pool (default one per CPU)


def _study(tp, headings_deg, tol=0.1, **kw):
    case = _case()
    return op.Study(case, op.crane_operation_criteria(case), tp, np.radians(headings_deg), seeds=3, tol=tol,
                    hs_max=4.0, cache=_CACHE, max_workers=_WORKERS, **kw)


def part_table(args):
    load0 = _load()
    st = _study(args.tp, args.headings, tol=args.tol, progress=not args.quiet, hs_min=args.hs_min,
                predict=not args.no_predict, neighbours=not args.no_neighbours, early_stop=not args.no_early_stop)
    t, cpu = time.perf_counter(), _cpu()
    ds = st.run()
    wall, cpu = time.perf_counter() - t, _cpu() - cpu
    out_json = Path(args.out)
    op.to_netcdf(ds, out_json.with_name(out_json.stem + "_table.nc"))   # beside --out
    out = {"tp": args.tp, "headings_deg": args.headings, "seeds": 3, "tol": args.tol, "hs_max": 4.0,
           "hs_min": args.hs_min, "predict": not args.no_predict, "neighbours": not args.no_neighbours,
           "early_stop": not args.no_early_stop, "git": _git(),
           "runs": st.runs, "simulated_s": st.sim_seconds, "wall_s": wall, "cpu_s": cpu, "screening_wall_s": st.wall["screening"],
           "load_before": load0, "load_after": _load(),
           "hs_limit": ds.hs_limit.values.tolist(), "hs_fail": ds.hs_fail.values.tolist(),
           "governing": ds.governing.values.tolist(), "status": ds.status.values.tolist(),
           "n_levels": ds.n_levels.values.tolist(), "levels": ds.levels.values.tolist(),
           "passed": ds.passed.values.tolist(), "prediction_error_m": ds.prediction_error.values.tolist(),
           "fd_min": np.nanmin(ds.fd_limit.values, axis=-1).tolist(), "wave": ds.wave.values.tolist(), "n_stopped": ds.n_stopped.values.tolist(),
           "start": ds.start.values.tolist()}
    print(f"table: {st.runs} runs, {st.sim_seconds:.0f} simulated s, {int(ds.n_levels.sum())} levels "
          f"({int(ds.n_stopped.sum())} stopped early), wall {wall:.0f} s, CPU {cpu:.0f} s "
          f"(screening {st.wall['screening']:.0f} s), load {load0} -> {out['load_after']}")
    for i, tp in enumerate(args.tp):
        print(f"  Tp {tp:5.1f}: " + "  ".join(f"{ds.hs_limit.values[i, j]:4.2f}/{ds.governing.values[i, j][:8]:<8}"
                                             for j in range(len(args.headings))))
    return out


def _brute_cells(args):
    """The brute force's Tp and headings (its own, else the table's)."""
    return args.brute_tp or args.tp, args.brute_headings or args.headings


def part_brute(args):
    load0 = _load()
    tp, hd = _brute_cells(args)
    st = _study(tp, hd, progress=False)
    t, cpu = time.perf_counter(), _cpu()
    bf = st.brute_force(GRID)
    wall, cpu = time.perf_counter() - t, _cpu() - cpu
    out = {"tp": tp, "headings_deg": hd, "grid": GRID, "runs": int(bf.attrs["runs"]),
           "simulated_s": float(bf.attrs["simulated_seconds"]),
           "simulated_s_all_runs": float(bf.attrs["simulated_seconds_all_runs"]), "wall_s": wall, "cpu_s": cpu, "load_before": load0,
           "load_after": _load(), "hs_limit": bf.hs_limit.values.tolist(),
           "non_monotone": bf.non_monotone.values.tolist(), "passed": bf.passed.values.tolist()}
    print(f"brute force: {out['runs']} runs, {out['simulated_s']:.0f} simulated s, wall {wall:.0f} s, "
          f"load {load0} -> {out['load_after']}")
    return out


def compare(table, brute):
    """The search against the brute force on the brute force's cells.

    The brute force's cost is that of every run of its grid (cells x 15 levels x 3 seeds,
    60 s each); when some of them came from a cache (an interrupted benchmark resumed),
    its wall and CPU time are those of the runs it simulated scaled to all of them.  The
    search's cost on those cells: its levels there x 3 seeds, plus the calm-water run and
    the linearisation's simulated seconds shared over the table's cells; its wall and CPU
    time the table's times x the cells' share of the table (1 when the table ran on the
    brute force's cells alone)."""
    tp, hd = brute["tp"], brute["headings_deg"]
    ti = [table["tp"].index(x) for x in tp]
    hi = [table["headings_deg"].index(x) for x in hd]
    scr = np.array(table["hs_limit"], dtype=float)[np.ix_(ti, hi)]
    lim = np.array(brute["hs_limit"], dtype=float)
    step = GRID[1] - GRID[0]
    # the brute force's bracket: [lim, lim + step), or [0, 0.5) when its first level fails,
    # or [4, inf) when every level passes
    lo = lim
    hi_b = np.where(lim >= GRID[-1], np.inf, np.where(lim == 0.0, GRID[0], lim + step))
    tol = table.get("tol", 0.1)                      # the table's own tolerance (0.1 m before --tol)
    ok = (scr >= lo - tol - 1e-9) & (scr <= hi_b + tol + 1e-9)
    lev = np.array(table["n_levels"])[np.ix_(ti, hi)]
    t_run = 60.0
    cells, cells_table = len(ti) * len(hi), len(table["tp"]) * len(table["headings_deg"])
    frac = cells / cells_table
    runs_scr = int(lev.sum()) * table["seeds"]
    shared_s = table["simulated_s"] - t_run * (int(np.array(table["n_levels"]).sum()) * table["seeds"])
    sim_scr = runs_scr * t_run + shared_s * frac
    runs_bf = cells * len(brute["grid"]) * table["seeds"]
    # the brute force's simulated seconds: its runs' own (one stopped at the model's range
    # counts up to there, as the search's do), or every run at t_run from a file without them
    sim_bf = brute.get("simulated_s_all_runs", runs_bf * t_run)
    scale = runs_bf / max(brute["runs"], 1)          # > 1 when some brute-force runs came from a cache
    wall_bf, cpu_bf = brute["wall_s"] * scale, brute.get("cpu_s", math.nan) * scale
    wall_scr, cpu_scr = table["wall_s"] * frac, table.get("cpu_s", math.nan) * frac
    out = {"tol": tol, "cells": int(ok.size), "cells_within_one_tol": int(ok.sum()), "within": ok.tolist(),
           "search_hs_limit": scr.tolist(), "brute_hs_limit": lim.tolist(),
           "search_runs_these_cells": runs_scr, "search_levels_per_cell": float(lev.mean()),
           "search_runs_per_cell": runs_scr / cells, "search_simulated_s": sim_scr,
           "brute_runs": runs_bf, "brute_runs_simulated": brute["runs"], "brute_simulated_s": sim_bf,
           "ratio_simulated_s": sim_bf / max(sim_scr, 1e-9),
           "search_wall_s": wall_scr, "brute_wall_s": wall_bf, "ratio_wall": wall_bf / max(wall_scr, 1e-9),
           "search_cpu_s": cpu_scr, "brute_cpu_s": cpu_bf, "ratio_cpu": cpu_bf / max(cpu_scr, 1e-9),
           "brute_wall_scaled_from_simulated_runs": scale != 1.0}
    print(f"compare on {out['cells']} cells: {out['cells_within_one_tol']} within one tolerance of the brute-force "
          f"bracket; simulated s brute {sim_bf:.0f} / search {sim_scr:.0f} = {out['ratio_simulated_s']:.1f}x "
          f"({out['search_levels_per_cell']:.2f} levels, {out['search_runs_per_cell']:.1f} runs a cell); wall brute "
          f"{wall_bf:.0f} s / search {wall_scr:.0f} s = {out['ratio_wall']:.1f}x; CPU brute {cpu_bf:.0f} s / search "
          f"{cpu_scr:.0f} s = {out['ratio_cpu']:.1f}x")
    for i, t in enumerate(tp):
        for j, h in enumerate(hd):
            print(f"  Tp {t:g} s, {h:g} deg: search {scr[i, j]:.3f} m, brute force [{lo[i, j]:g}, {hi_b[i, j]:g}) m "
                  f"{'ok' if ok[i, j] else 'OUTSIDE one tolerance'} ({lev[i, j]} levels)")
    return out


def floor(hs_limit, fail_s, pass_s=180.0, shared_s=0.0):
    """The simulated seconds of a search that confirms every cell's bracket in the time
    domain with the fewest levels: a cell below the range (limit 0) its one failing level
    at hs_min, a cell inside it one passing level (``pass_s``: every seed to t_end) and one
    failing level; ``fail_s[i][j]``: the seconds of the failing level that closed cell
    (i, j)'s bracket (its seeds stopped early or at the model's range; 0 for a cell that
    passed up to hs_max: one passing level), ``shared_s`` the calm-water run and the
    screening.  Returns (total, below, inside, cells inside)."""
    lim, fail = np.asarray(hs_limit, dtype=float), np.asarray(fail_s, dtype=float)
    inside = lim > 0
    below_s = float(fail[~inside].sum())
    inside_s = float((pass_s + fail[inside]).sum())
    return shared_s + below_s + inside_s, below_s, inside_s, int(inside.sum())


def part_floor(args):
    """The floor of the table written by ``--parts table --out OUT`` (its OUT_table.nc and
    its ``--cache``): per cell the failing level that closed its bracket, counted on its
    seeds' rows in the cache (a stopped run's seconds, a run stopped at the model's range up
    to there), under :func:`floor`; against the brute force's own simulated seconds in OUT
    when it has them, the largest ratio any such search could reach on this table."""
    import xarray as xr
    from osom.operability.study import STOPPED, range_stop
    if _CACHE is None:
        raise SystemExit("--parts floor needs --cache: the table's run cache")
    out_json = Path(args.out)
    ds = xr.open_dataset(out_json.with_name(out_json.stem + "_table.nc"))
    tp, hd = [float(x) for x in ds.tp.values], [float(x) for x in np.degrees(ds.heading.values)]
    st = _study(tp, hd, tol=float(ds.attrs["tol"]), hs_min=args.hs_min)

    cache = op.study._Cache(_CACHE)              # the study's own reader (a stopped run under key + STOPPED)

    def seconds(h, t, w):
        total = 0.0
        for seed in st.seeds:
            key = op.study.run_key(st.case_for(h, t, w, seed), st.criteria)
            row = cache.get(key + STOPPED) or cache.get(key)
            if row is None:
                raise SystemExit(f"the cache {_CACHE} has no run of Hs {h} m, Tp {t} s, {w} rad, seed {seed}")
            stop = row.get("stopped") if row.get("stopped") is not None else range_stop(row.get("error"))
            total += float(st.base.t_end if stop is None else stop)
        return total

    # a cell that passed up to hs_max has no failing level (hs_fail NaN): its floor is one passing level
    fail = [[0.0 if not np.isfinite(ds.hs_fail.values[i, j]) else
             seconds(float(ds.hs_fail.values[i, j]), t, float(ds.heading.values[j])) for j in range(len(hd))]
            for i, t in enumerate(tp)]
    st.screen()                                  # calm water and the screening: what every table simulates first
    shared = st.sim_seconds
    pass_s = len(st.seeds) * float(st.base.t_end)
    total, below, inside, n_in = floor(ds.hs_limit.values, fail, pass_s, shared)
    res = json.loads(out_json.read_text()) if out_json.exists() else {}
    bf = res.get("brute", {}).get("simulated_s_all_runs")
    out = {"floor_s": total, "below_s": below, "inside_s": inside, "cells_inside": n_in, "fail_level_s": fail,
           "table_s": res.get("table", {}).get("simulated_s"), "brute_s": bf,
           "ceiling_ratio": None if bf is None else bf / total}
    print(f"floor: {total:.0f} simulated s (calm water and screening {shared:.0f}, {len(tp) * len(hd) - n_in} "
          f"cells below the range {below:.0f}, {n_in} inside {inside:.0f})"
          + ("" if out["table_s"] is None else f"; the table {out['table_s']:.0f}")
          + ("" if bf is None else f"; brute force {bf:.0f}: at most {bf / total:.2f}x"))
    return out


def part_bias(args):
    """Each criterion's screening estimate against its own brute-force limit, per cell: the
    ratio of the brute force's bracket middle (the criterion alone, its first failing grid
    level) to the frequency-domain estimate, over the cells where that criterion's limit lies
    inside the grid.  It says how far a per-criterion calibration of the linear screening
    (one factor per criterion, learnt from finished cells) could place a cell's first pair:
    to close a bracket in one round the factor must be known to about tol / (2 limit).
    Needs the brute force's runs: with ``--cache`` holding them nothing is simulated (else
    this runs the whole brute force)."""
    st = _study(*_brute_cells(args), progress=False)
    bf = st.brute_force(GRID)
    fd = st.screen()
    est = bf.estimate.values
    out = {"runs_simulated": st.runs, "runs_cached": st.cached, "criteria": {}}
    for ci, c in enumerate(st.criteria):
        ratios = []
        for i, tp in enumerate(st.tp):
            for j, hd in enumerate(st.heading):
                e = est[i, j, :, ci]
                first = next((g for g in range(len(GRID)) if not np.isfinite(e[g]) or not c.holds(e[g])), None)
                f = fd[(tp, hd)].get(c.name, math.nan)
                if first is None or first == 0 or not (f > 0 and math.isfinite(f)):
                    continue
                ratios.append(0.5 * (GRID[first - 1] + GRID[first]) / f)
        if ratios:
            r = np.array(ratios)
            out["criteria"][c.name] = {"cells": len(r), "min": float(r.min()), "median": float(np.median(r)),
                                       "max": float(r.max())}
            print(f"  {c.name:18s} {len(r):2d} cells: brute force / screening min {r.min():.2f} "
                  f"median {np.median(r):.2f} max {r.max():.2f}")
    print(f"bias: {st.runs} runs simulated, {st.cached} from the cache")
    return out


def part_fdtd(args):
    from osom.operability.criteria import Channel
    from osom.waves import jonswap
    load0 = _load()
    out = {"load_before": load0, "headings_deg": args.fdtd_headings, "seeds": 3, "t_run_s": 400.0, "t_skip_s": 100.0,
           "nw": 200, "hs": 1.0, "tp": 8.0, "ratios": {}}
    names = {"heave": (("vessel.D", 1.0),), "roll": (("vessel.phi", 1.0),), "pitch": (("vessel.theta", 1.0),),
             "tip_D": (("vessel.tip_D", 1.0),),
             "swing_N": (("vessel.payload_N", 1.0), ("vessel.tip_N", -1.0)),
             "swing_E": (("vessel.payload_E", 1.0), ("vessel.tip_E", -1.0)),
             **{f"{n}.p": ((f"{n}.p", 1.0),) for n in ("boom_a", "boom_b", "jib_b", "slew_a", "slew_b")}}
    chs = {k: Channel(k, v) for k, v in names.items()}
    T, skip, dt = 400.0, 100.0, 0.5
    times = np.arange(dt, T + 1e-9, dt)
    m = times > skip
    for hd in args.fdtd_headings:
        beta = math.radians(hd)
        case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=60.0).with_params({"sea.heading": beta,
                                                                                   "sea.nw": 200})
        lin = op.Linearisation(case, 60.0)
        om = lin.omega_grid(case.sea.band, 160, T)
        resp = lin.responses([(c,) for c in chs.values()], beta, om, times)
        trap = np.zeros_like(om)
        d = np.diff(om)
        trap[:-1] += d / 2
        trap[1:] += d / 2
        w = np.asarray(jonswap(om, 1.0, 8.0, 3.0)) * trap
        fd = {k: float(np.sqrt((G2[:, 0, :] @ w)[m].mean())) for k, (G2, _) in zip(chs, resp)}
        var = {k: [] for k in chs}
        for s in range(3):
            c = case.with_params({"seed": s}).with_params({"sea.heading": beta})
            sim = osom.Simulator(c)
            sim.set_state(lin.y0, lin.t0)
            r = sim.run(lin.t0 + T, 0.1)
            mm = r.t > lin.t0 + skip
            for k, ch in chs.items():
                var[k].append(float(np.var(ch.series(r)[mm])))
        out["ratios"][str(hd)] = {k: {"fd_sigma": fd[k], "td_sigma": math.sqrt(np.mean(var[k])),
                                      "td_over_fd": math.sqrt(np.mean(var[k])) / fd[k]} for k in chs}
        print(f"fd/td heading {hd:g} deg: " + ", ".join(f"{k} {v['td_over_fd']:.3f}"
                                                        for k, v in out["ratios"][str(hd)].items()))
    out["load_after"] = _load()
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--parts", nargs="+", default=["table", "brute", "fdtd"], choices=["table", "brute", "fdtd", "compare", "bias", "floor"])
    p.add_argument("--tp", type=float, nargs="+", default=TP)
    p.add_argument("--headings", type=float, nargs="+", default=HEADINGS_DEG, help="deg")
    p.add_argument("--brute-tp", type=float, nargs="+", default=None)
    p.add_argument("--brute-headings", type=float, nargs="+", default=None)
    p.add_argument("--fdtd-headings", type=float, nargs="+", default=[0.0, 150.0, 180.0])
    p.add_argument("--out", default=str(HERE / "results_operability.json"))
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--cache", default=None, help="a folder for finished runs: a rerun takes them from there (the "
                                                 "times recorded are then those of the runs it simulated)")
    p.add_argument("--workers", type=int, default=None, help="processes of osom's pool (default one per CPU)")
    p.add_argument("--no-predict", action="store_true",
                   help="the table's search without the series predictor (the margins' fit alone: the baseline)")
    p.add_argument("--no-neighbours", action="store_true",
                   help="every cell started from the screening (no waves, no neighbours' starts: the fourth round's "
                        "search)")
    p.add_argument("--no-early-stop", action="store_true",
                   help="every level's runs to the end (no seeds in lock step stopped once a criterion certainly fails)")
    p.add_argument("--tol", type=float, default=0.1,
                   help="the table's bracket width (m; default 0.1, the issue's; the brute force resolves its grid "
                        "step, 0.25 m, so --tol 0.25 compares the two at equal resolution); compare checks each "
                        "cell within this tolerance of the brute-force bracket")
    p.add_argument("--hs-min", type=float, default=GRID[0],
                   help="the table's smallest wave level (m; default the brute-force grid's first, 0.5: the "
                        "search's range is the brute force's; 0 to search below it too)")
    args = p.parse_args(argv)
    global _CACHE, _WORKERS
    _CACHE, _WORKERS = args.cache, args.workers
    path = Path(args.out)
    res = json.loads(path.read_text()) if path.exists() else {}
    res["machine"] = {"cpus": os.cpu_count(), "python": sys.version.split()[0], "osom": osom.__version__}
    if "table" in args.parts:
        res["table"] = part_table(args)
        _write(path, res)
    if "brute" in args.parts:
        res["brute"] = part_brute(args)
        _write(path, res)
    if "table" in res and "brute" in res and ("table" in args.parts or "brute" in args.parts
                                             or "compare" in args.parts):
        res["compare"] = compare(res["table"], res["brute"])
        _write(path, res)
    if "fdtd" in args.parts:
        res["fdtd"] = part_fdtd(args)
        _write(path, res)
    if "bias" in args.parts:
        res["bias"] = part_bias(args)
        _write(path, res)
    if "floor" in args.parts:
        res["floor"] = part_floor(args)
        _write(path, res)
    return 0


def _write(path, res):
    """The results file, replaced whole (an interrupted write leaves the old file)."""
    atomic_write(path, lambda tmp: tmp.write_text(json.dumps(res, indent=1)))


if __name__ == "__main__":
    sys.exit(main())
