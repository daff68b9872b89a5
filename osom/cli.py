"""Command line: ``osom cases`` and ``osom run NAME [--t-end T] [--set key=value ...] [--plots DIR]``.

The run prints a short summary table, and writes the results (CSV), the
summary (JSON) and plots of the thesis's figure types.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from . import cases as _cases
from .simulator import Simulator, SolverError


def _parse_value(text: str):
    text = text.strip()
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    if text.startswith("[") and text.endswith("]"):
        return [float(v) for v in text[1:-1].split(",") if v.strip()]
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"value {text!r} is not a number, a boolean or a [list] of numbers") from None


def parse_sets(items) -> dict:
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set {item!r}: expected key=value, e.g. --set load=20e3")
        try:
            out[key.strip()] = _parse_value(value)
        except ValueError as e:
            raise ValueError(f"--set {key.strip()}: {e}") from None
    return out


def _summary(case, res) -> dict:
    def g(name, f):
        return float(f(res[name])) if name in res else float("nan")

    s = {"case": case.name, "t_end_s": float(res.t[-1]), "rows": len(res),
         "wall_time_s": res.wall_time, "realtime_factor": res.realtime_factor,
         "solver_steps": res.stats.get("steps", 0)}
    for name in res.names:
        unit = res.units.get(name, "")
        if name.endswith((".x", ".theta")) and ("cylinder" in name or "motor" in name):
            s[f"{name} max [{unit}]"] = g(name, lambda v: v.max())
        if name.endswith((".v", ".omega")) and ("cylinder" in name or "motor" in name):
            s[f"{name} peak |.| [{unit}]"] = g(name, lambda v: abs(v).max())
        if name.endswith((".p_a", ".p_b", "accumulator.p", "relief.p_in")) or name == "line.p":
            s[f"{name} max [bar g]"] = g(name, lambda v: (v.max() - 1e5) / 1e5)
        if name.endswith(("relief.volume", "pump.volume")):
            s[f"{name} [m^3]"] = g(name, lambda v: v[-1])
    if "vessel.N" in res:
        import numpy as np
        s["vessel horizontal excursion max [m]"] = float(np.hypot(res["vessel.N"] - res["vessel.N"][0],
                                                                  res["vessel.E"] - res["vessel.E"][0]).max())
        s["vessel heading deviation max [deg]"] = float(np.degrees(np.abs(res["vessel.psi"] - res["vessel.psi"][0]).max()))
        s["vessel heave std [m]"] = float(np.std(res["vessel.D"]))
        s["vessel roll std [deg]"] = float(np.degrees(np.std(res["vessel.phi"])))
        s["vessel pitch std [deg]"] = float(np.degrees(np.std(res["vessel.theta"])))
        if "dp.power" in res:
            s["DP power max [kW]"] = float(res["dp.power"].max() / 1e3)
    for node in ("hp_supply", "lp_supply", "boom_a", "jib_a", "slew_a", "slew_b"):
        if f"{node}.p" in res and "vessel.q1" in res:
            s[f"{node} pressure max [bar g]"] = float((res[f"{node}.p"].max() - 1e5) / 1e5)
    if "vessel.q1" in res and "vessel.tension" in res:
        import numpy as np
        for k, name in ((1, "slew"), (2, "boom"), (3, "jib")):
            s[f"crane {name} q{k} final [deg]"] = float(np.degrees(res[f"vessel.q{k}"][-1]))
        s["wire tension min [kN]"] = float(res["vessel.tension"].min() / 1e3)
        s["wire tension max [kN]"] = float(res["vessel.tension"].max() / 1e3)
        s["wire slack samples"] = int((res["vessel.slack"] > 0).sum())
        if "vessel.payload_N" in res:
            off = np.hypot(res["vessel.payload_N"] - res["vessel.tip_N"], res["vessel.payload_E"] - res["vessel.tip_E"])
            s["payload swing max [m]"] = float(off.max())
    return s


def _plots(case, res, folder: Path) -> list:
    import matplotlib
    matplotlib.use("Agg")
    from . import viz
    files = []
    if "cylinder.x" in res:
        files.append(viz.save(viz.plot_cylinder(res, title=case.description), folder / f"{case.name}_cylinder.png"))
    if "motor.theta" in res:
        files.append(viz.save(viz.plot_motor(res, title=case.description), folder / f"{case.name}_motor.png"))
    if "relief.p_in" in res and "cylinder.x" not in res and "motor.theta" not in res:
        files.append(viz.save(viz.plot_relief({case.name: res}, title=case.description),
                              folder / f"{case.name}_relief.png"))
    if "vessel.N" in res:
        files.append(viz.save(viz.plot_vessel_position(res), folder / f"{case.name}_position.png"))
        files.append(viz.save(viz.plot_vessel_attitude(res), folder / f"{case.name}_attitude.png"))
        if "dp.power" in res:
            files.append(viz.save(viz.plot_dp(res), folder / f"{case.name}_dp.png"))
        if "vessel.q1" in res and "vessel.tension" in res:
            files.append(viz.save(viz.plot_crane(res, title=case.description), folder / f"{case.name}_crane.png"))
    if "line.p" in res and "relief.p_in" not in res:
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(res.t, (res["line.p"] - 1e5) / 1e5)
        ax.set_xlabel("t [s]"); ax.set_ylabel("pressure [bar g]"); ax.grid(True)
        ax.set_title(case.description)
        files.append(viz.save(fig, folder / f"{case.name}_pressure.png"))
    return files


def cmd_cases(args) -> int:
    for name, doc in _cases.list_cases().items():
        print(f"{name:18s} {doc}")
    return 0


def cmd_studies(args) -> int:
    from . import studies
    print(studies.report())
    return 0


def cmd_run(args) -> int:
    try:
        sets = parse_sets(args.set)
        case = _cases.get(args.name)
        if sets:
            case = case.with_params(sets)          # every error before the run starts
        t_end = case.t_end if args.t_end is None else args.t_end
        if not (t_end > 0 and math.isfinite(t_end)):
            raise ValueError(f"--t-end = {t_end} is out of range: allowed (0, inf) s")
        if (args.vtf or args.vtk) and not (0 < args.fps <= 1e4):
            raise ValueError(f"--fps = {args.fps} is out of range: allowed (0, 1e4] frames per simulated second")
    except ValueError as e:
        print(f"osom: error: {e}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    failed = None
    dt_out = case.dt_out if args.dt_out is None else args.dt_out
    export = {}
    if args.vtf or args.vtk:
        export = dict(vtf=args.vtf, vtk=args.vtk, fps=args.fps, vtf_method=args.vtf_method)
    try:
        res = Simulator(case).run(t_end, dt_out, **export)
    except SolverError as e:
        res, failed = e.results, str(e)
    except ValueError as e:
        print(f"osom: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        if getattr(e, "results", None) is None:
            print(f"osom: error: {e}", file=sys.stderr)
            return 2
        res, failed = e.results, str(e)
    csv = out / f"{case.name}.csv"
    res.to_dataframe().to_csv(csv.with_suffix(".csv.tmp"))
    os.replace(csv.with_suffix(".csv.tmp"), csv)
    summary = _summary(case, res)
    summary["parameters_set"] = sets
    if failed:
        summary["error"] = failed
    plots = _plots(case, res, Path(args.plots) if args.plots else out / "plots")
    summary["files"] = [str(csv)] + [str(p) for p in plots]
    if "export" in res.stats:
        ex = res.stats["export"]
        summary["animation frames"] = ex["frames"]
        if args.vtf:
            summary["files"].append(str(args.vtf))
            summary["VTF size [MB]"] = ex["vtf_bytes"] / 1e6
        if args.vtk:
            summary["files"].append(str(Path(args.vtk) / "scene.pvd"))
    with open(out / f"{case.name}_summary.json.tmp", "w") as f:
        json.dump(summary, f, indent=2, default=str)
    os.replace(out / f"{case.name}_summary.json.tmp", out / f"{case.name}_summary.json")
    width = max(len(k) for k in summary)
    print(f"osom run {case.name}: {case.description}")
    for k, v in summary.items():
        if k in ("files", "parameters_set"):
            continue
        print(f"  {k:<{width}}  {v:.6g}" if isinstance(v, float) else f"  {k:<{width}}  {v}")
    print("  wrote: " + ", ".join(summary["files"] + [str(out / f'{case.name}_summary.json')]))
    if failed:
        print(f"osom: solver failed: {failed}", file=sys.stderr)
        return 1
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="osom", description="Offshore Ship Operation Model")
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("cases", help="list the cases").set_defaults(fn=cmd_cases)
    sub.add_parser("studies", help="run the thesis's hydraulic studies, print osom beside the thesis"
                   ).set_defaults(fn=cmd_studies)
    r = sub.add_parser("run", help="run a case, print a summary, write results and plots")
    r.add_argument("name")
    r.add_argument("--t-end", type=float, default=None, help="end time (s)")
    r.add_argument("--dt-out", type=float, default=None, help="output interval (s)")
    r.add_argument("--set", action="append", metavar="KEY=VALUE", help="set a parameter (repeatable)")
    r.add_argument("--out", default="out", help="folder for results and summary (default out/)")
    r.add_argument("--plots", default=None, help="folder for plots (default OUT/plots)")
    r.add_argument("--vtf", default=None, metavar="PATH",
                   help="stream a GLview VTF animation of the scene to PATH during the run")
    r.add_argument("--vtk", default=None, metavar="DIR", help="write a ParaView time series (scene.pvd) to DIR")
    r.add_argument("--fps", type=float, default=50.0, help="animation frames per simulated second (default 50)")
    r.add_argument("--vtf-method", default="transformations", choices=("transformations", "displacement"),
                   help="VTF: one matrix per body and frame (default) or every node moved")
    r.set_defaults(fn=cmd_run)
    args = p.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
