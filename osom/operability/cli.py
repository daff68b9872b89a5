"""``osom operability CASE``: the limiting-Hs table of a case on the command line.

    osom operability crane_operation --tp 6 8 10 --heading 0 90 180 --seeds 3 --out out
        [--t-end 60] [--set key=value ...] [--tol 0.1] [--hs-max 4] [--estimator mpm]
        [--workers N | --threads N | --scheduler ADDRESS] [--cache DIR] [--no-screening]
        [--scatter TABLE]

Writes ``OUT/operability_<case>.nc`` (the Dataset), ``OUT/plots/operability_polar.png`` and
``operability_heatmap.png``, and prints the table.  With ``--scatter`` (a scatter table
``osom.weather.load_scatter`` reads: a CSV file, or ``north_atlantic``, DNV-RP-C205's North
Atlantic Hs-Tz table shipped with osom) and ``osom.weather`` available, it also prints the
operability per heading and overall and writes ``operability_scatter.png``.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers):
    """Register ``operability`` on an argparse subparsers object."""
    p = subparsers.add_parser("operability", help="limiting Hs per (Tp, heading): criteria, screening, bisection")
    p.add_argument("name", help="case name (osom cases); its criteria: the crane operation's set")
    p.add_argument("--tp", type=float, nargs="+", default=[6.0, 8.0, 10.0], help="peak periods (s; default 6 8 10)")
    p.add_argument("--heading", type=float, nargs="+", default=[0.0, 90.0, 180.0],
                   help="wave headings (deg; going-to, from the bow towards starboard: 0 following, 180 head seas; "
                        "default 0 90 180)")
    p.add_argument("--seeds", type=int, default=3, help="realisations per sea state (default 3)")
    p.add_argument("--estimator", default="mpm",
                   help="extreme over seeds: mpm, mean, max or qNN (the NN %% Gumbel quantile, e.g. q90; default mpm)")
    p.add_argument("--tol", type=float, default=0.1, help="Hs tolerance (m, default 0.1)")
    p.add_argument("--hs-max", type=float, default=4.0, help="largest Hs studied (m, default 4)")
    p.add_argument("--hs-min", type=float, default=0.0,
                   help="smallest wave Hs studied (m, default 0): a cell failing there reports 'below hs_min'")
    p.add_argument("--t-end", type=float, default=None, help="operation's duration (s, default the case's)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="set a case parameter (repeatable)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, default=None, help="processes of osom's own pool (default one per CPU)")
    g.add_argument("--threads", type=int, default=None, help="run on a pool of this many threads instead")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run on a Dask cluster (scheduler address)")
    p.add_argument("--cache", default=None, metavar="DIR", help="run cache: an interrupted study resumes from it")
    p.add_argument("--no-screening", action="store_true", help="no frequency-domain start estimate")
    p.add_argument("--no-predict", action="store_true",
                   help="no series predictor: the search fits the levels' margins alone (the runs store no series)")
    p.add_argument("--no-neighbours", action="store_true",
                   help="every cell from the screening's start (no waves started from the finished neighbours)")
    p.add_argument("--no-early-stop", action="store_true",
                   help="every level's runs to the end (no lock-step seeds stopped once a criterion certainly fails)")
    p.add_argument("--scatter", default=None, metavar="TABLE",
                   help="scatter table for the operability percentage: a CSV file (osom.weather.load_scatter's "
                        "format) or a shipped table's name: north_atlantic (DNV-RP-C205 App. C / IACS Rec. 34, "
                        "Hs-Tz), example (synthetic)")
    p.add_argument("--out", default="out", help="output folder (default out/)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(fn=run)
    return p


def _estimator(text: str):
    t = text.strip().lower()
    if t in ("mpm", "mean", "max"):
        return t
    if t.startswith("q"):
        try:
            return ("quantile", float(t[1:]) / 100.0)
        except ValueError:
            pass
    raise ValueError(f"--estimator = {text!r} is unknown: allowed mpm, mean, max, qNN (e.g. q90)")


def _cell_text(lim: float, fail: float, governing: str) -> str:
    """One cell of the printed table: [pass, fail) m and the governing criterion in full."""
    if math.isnan(lim):
        return "failed"
    hi = "inf" if not math.isfinite(fail) else f"{fail:.2f}"
    return f"[{lim:.2f}, {hi}) {governing}".rstrip()


def run(args) -> int:
    import numpy as np
    from .. import cases as _cases
    from ..cli import parse_sets
    from .criteria import crane_operation_criteria
    from .plots import plot_heatmap, plot_polar
    from .study import Study, to_netcdf
    executor, client, pool = None, None, None
    try:
        import importlib.util
        missing = [m for m in ("xarray", "scipy") if importlib.util.find_spec(m) is None]
        if missing:                     # the study's Dataset and netCDF need them: say so before it runs
            raise ImportError(f"osom operability needs {' and '.join(missing)} (the table is an xarray Dataset "
                              "written to netCDF): pip install 'osom[operability]'")
        case = _cases.get(args.name)
        sets = parse_sets(args.set, case)
        if args.t_end is not None:
            sets["t_end"] = args.t_end
        if "hs" in case.args and case.args.get("hs", 0) == 0:
            sets.setdefault("hs", 1.0)                 # any sea: the study sets Hs per run
        if sets:
            case = case.with_params(sets)
        if not any(c.type == "crane_vessel" for c in case.components):
            raise ValueError(f"case {args.name!r} has no crane: the command line has criteria for the crane "
                             "operation only; build others in Python (osom.operability)")
        crit = crane_operation_criteria(case)
        # the outputs' folder and the scatter table before the study, which may take hours
        out = Path(args.out)
        plots = out / "plots"
        plots.mkdir(parents=True, exist_ok=True)
        weather, scatter = None, None
        if args.scatter:
            try:
                from .. import weather
            except ImportError:
                pass
            else:
                scatter = weather.load_scatter(args.scatter)
        bad = [h for h in args.heading if not (math.isfinite(h) and -360.0 <= h <= 360.0)]
        if bad:                          # degrees here: the study's own check speaks of radians
            raise ValueError(f"--heading = {bad[0]:g} is out of range: allowed [-360, 360] deg")
        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers = {args.workers} is out of range: allowed >= 1")
        if args.threads is not None:
            from concurrent.futures import ThreadPoolExecutor
            if args.threads < 1:
                raise ValueError(f"--threads = {args.threads} is out of range: allowed >= 1")
            pool = executor = ThreadPoolExecutor(args.threads)
        elif args.scheduler:
            from distributed import Client
            client = Client(args.scheduler)
            executor = client.get_executor()
        study = Study(case, crit, args.tp, np.radians(args.heading), seeds=args.seeds,
                      estimator=_estimator(args.estimator), tol=args.tol, hs_max=args.hs_max,
                      hs_min=args.hs_min, screening=not args.no_screening, executor=executor, max_workers=args.workers,
                      cache=args.cache, progress=not args.no_progress, predict=not args.no_predict,
                      neighbours=not args.no_neighbours, early_stop=not args.no_early_stop)
    except (ValueError, ImportError, OSError) as e:
        print(f"osom: error: {e}", file=sys.stderr)
        return 2
    try:
        ds = study.run()
    finally:
        if pool is not None:
            pool.shutdown()
        if client is not None:
            client.close()
    nc = to_netcdf(ds, out / f"operability_{case.name}.nc")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    files = [nc]
    for name, fn in (("operability_polar.png", plot_polar), ("operability_heatmap.png", plot_heatmap)):
        fig = fn(ds)
        fig.savefig(plots / name, dpi=110, bbox_inches="tight")
        plt.close(fig)
        files.append(plots / name)
    print(f"osom operability {case.name}: limiting Hs (m) as [the largest level that passed, the smallest that "
          f"failed) and the governing criterion; {ds.attrs['estimator']} of {len(study.seeds)} seeds, tol "
          f"{study.tol:g} m, Hs from {study.hs_min:g} up to {study.hs_max:g} m")
    texts = [[_cell_text(float(ds.hs_limit.values[i, j]), float(ds.hs_fail.values[i, j]), str(ds.governing.values[i, j]))
              for j in range(ds.sizes["heading"])] for i in range(ds.sizes["tp"])]
    width = max([len(t) for row in texts for t in row] + [6])
    corner = "Tp (s) \\ heading (deg)"
    print(f"  {corner:>22}  " + "  ".join(f"{np.degrees(h):>{width}.0f}" for h in ds.heading.values))
    for tp, row in zip(ds.tp.values, texts):
        print(f"  {tp:>22g}  " + "  ".join(f"{t:<{width}}" for t in row))
    bad = [f"Tp {ds.tp.values[i]:g} s, heading {np.degrees(ds.heading.values[j]):.0f} deg: {s}"
           for i in range(ds.sizes["tp"]) for j in range(ds.sizes["heading"])
           for s in [str(ds.status.values[i, j])] if s not in ("ok", "above hs_max")]
    for b in bad:
        print(f"  note: {b}")
    print(f"  runs: {study.runs} simulated ({study.sim_seconds:.0f} s simulated), {study.cached} from the cache; "
          f"wall {study.wall.get('total', float('nan')):.1f} s")
    if args.scatter:
        if weather is None:
            print("  osom.weather is not available in this installation: no scatter-table operability")
        else:
            res = weather.operability(ds, scatter)
            for h, v in zip(res.heading.values, res["operability"].values):
                print(f"  operability heading {np.degrees(h):.0f} deg: {float(v):.1f} %")
            print(f"  operability overall: {float(res['operability_total']):.1f} %")
            fig = weather.plot_operability(res)
            fig.savefig(plots / "operability_scatter.png", dpi=110, bbox_inches="tight")
            plt.close(fig)
            files.append(plots / "operability_scatter.png")
    print("  wrote: " + ", ".join(str(f) for f in files))
    return 0
