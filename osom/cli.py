"""Command line: the cases, their parameters, a run, a VTF file.

    osom --version
    osom cases
    osom params CASE [--set KEY=VALUE ...] [--format table|csv|json] [--states | --columns]
    osom run CASE [--t-end T] [--dt-out DT] [--set KEY=VALUE ...] [--out DIR] [--plots DIR]
                  [--no-plots] [--format csv|netcdf|parquet|none]
                  [--vtf PATH] [--vtk DIR] [--fps F] [--vtf-method transformations|displacement]
    osom run CASE --help          (the options, then every parameter of CASE)
    osom info FILE.vtf
    osom studies
    osom live CASE [--set KEY=VALUE ...] [--port N] [--host H] [--speed S] [--fps F] [--t-end T]
    osom live --replay PREFIX [--port N] [--host H] [--speed S] [--fps F]
                                    (a paced run in the browser: http://127.0.0.1:8765/)
    osom fmu CASE [--set KEY=VALUE ...] [-o CASE.fmu] [--fmi-version 2.0|3.0]   (a co-simulation FMU)
    osom operability CASE [--tp S ...] [--heading DEG ...] [--seeds N] [--tol M] [--scatter TABLE]
                     [--out DIR] ...   (limiting Hs per Tp and heading: osom operability --help)

``--set`` takes each value in its parameter's declared type (``Case.parse_param``): an
int for ``seed=3``, a choice for ``name=1.2`` or ``solver.method=mri``, ``true``/``false``,
``none`` where None is allowed, ``[0, 1, 2]`` for a list parameter, a number elsewhere.
An unknown name gets a suggestion and a bad value the parameter's allowed range; both
exit with code 2 before anything runs.  The run prints a summary, and writes the results
table, the summary (JSON) and the plots; every file is written to a temporary name and
then renamed, so an interrupted run never leaves half a file.  A run that the solver stops
(exit code 1) or Ctrl-C stops (130; no plots then) writes the table and summary of the rows
it computed, the summary's ``error`` saying why it ended.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shlex
import sys
from pathlib import Path

from . import __version__
from . import cases as _cases
from ._files import atomic_write
from .report import Plotter as _Plotter, summary as _summary
from .simulator import Simulator, SolverError

__all__ = ["main", "parse_sets", "write_table", "TABLE_FORMATS"]

#: --format of ``osom run``: the results table's file suffix, and what writes it
TABLE_FORMATS = {"csv": ".csv", "netcdf": ".nc", "parquet": ".parquet", "none": None}
_EXIT_BAD_INPUT = 2
_EXIT_INTERRUPTED = 130                 # the shell's code of a command ended by Ctrl-C (128 + SIGINT)


class _Usage(Exception):
    """Bad input on the command line: printed as ``osom: error: ...``, exit code 2."""


def parse_sets(items, case=None) -> dict:
    """``["key=value", ...]`` -> {key: value}, each value in the declared type of the
    parameter of ``case`` (:meth:`osom.Case.parse_param`); without a case, the text."""
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"--set {item!r}: expected key=value, e.g. --set payload_mass=20e3")
        out[key] = value if case is None else case.parse_param(key, value)
    return out


def _case_with_sets(name: str, sets_text) -> tuple:
    """(case, sets): the case ``name`` with the --set values applied (every error before a run)."""
    case = _cases.get(name)
    sets = parse_sets(sets_text, case)
    if sets:
        case = case.with_params(sets)
    return case, sets


# -- osom cases / studies ----------------------------------------------------------------

def _cmd_cases(args) -> int:
    listing = _cases.list_cases()
    width = max(len(n) for n in listing)
    for name, doc in listing.items():
        print(f"{name:{width}s} {doc}")
    return 0


def _cmd_studies(args) -> int:
    from . import studies
    print(studies.report())
    return 0


# -- osom params --------------------------------------------------------------------------

def _value_text(v) -> str:
    """A value as ``--set`` takes it back: true/false, none, [a, b], repr of a float."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if v is None:
        return "none"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value_text(x) for x in v) + "]"
    return repr(v) if isinstance(v, float) else str(v)


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_short(x) for x in v) + "]"
    return str(v)


def _params_text(case, fmt: str = "table", states: bool = False) -> str:
    """Every parameter of ``case`` (the rows of ``case.describe()``) as a table, CSV (values
    as ``--set`` takes them) or JSON (a list of row objects)."""
    df = case.describe(states=states)
    rows = df.to_dict("records")
    if fmt == "json":
        return json.dumps(rows, indent=1) + "\n"
    if fmt == "csv":
        import csv
        import io
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(df.columns), lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow(dict(r, value=_value_text(r["value"])))
        return buf.getvalue()
    cols = ("name", "value", "unit", "range", "doc")
    cells = [[r["name"], _short(r["value"]), r["unit"], r["range"], r["doc"]] for r in rows]
    width = [min(40, max([len(c)] + [len(row[i]) for row in cells])) for i, c in enumerate(cols[:-1])]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols[:-1], width)) + "  doc"]
    group = None
    for r, row in zip(rows, cells):
        if r["group"] != group:
            group = r["group"]
            lines.append(f"# {_GROUP_TITLES.get(group, group)}")
        lines.append("  ".join(c.ljust(w) for c, w in zip(row[:-1], width)) + "  " + row[-1])
    return "\n".join(lines) + "\n"


_GROUP_TITLES = {"argument": "factory arguments", "case": "case settings", "solver": "solver settings",
                 "sea": "the sea (osom.waves.Sea)", "component": "component parameters (the C name table)",
                 "state": "initial states (None: the model's own)", "node": "hydraulic nodes", "fluid": "fluid"}


def _columns_text(case, fmt: str = "table") -> str:
    """Every column a run of ``case`` records (``Simulator.describe_columns()``: name,
    kind, unit, doc, component, type) as a table, CSV or JSON."""
    from .simulator import Simulator
    df = Simulator(case).describe_columns()
    rows = df.to_dict("records")
    if fmt == "json":
        return json.dumps(rows, indent=1) + "\n"
    if fmt == "csv":
        return df.to_csv(index=False, lineterminator="\n")
    cols = ("name", "unit")
    width = [max([len(c)] + [len(r[c]) for r in rows]) for c in cols]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, width)) + "  doc"]
    kind = None
    for r in rows:
        if r["kind"] != kind:
            kind = r["kind"]
            lines.append("# states" if kind == "state" else "# signals")
        lines.append("  ".join(r[c].ljust(w) for c, w in zip(cols, width)) + "  " + r["doc"])
    return "\n".join(lines) + "\n"


def _cmd_params(args) -> int:
    case, _ = _case_with_sets(args.name, args.set)
    if args.columns:
        sys.stdout.write(_columns_text(case, args.format))
        return 0
    sys.stdout.write(_params_text(case, args.format, args.states))
    return 0


# -- osom info ------------------------------------------------------------------------------

def _cmd_info(args) -> int:
    from . import vtf
    try:
        f, cut = vtf.read(args.file), None
    except vtf.VTFIndexError as e:                 # a cut file: say so, then what it holds
        f, cut = e.partial, e
    s = f.summary()
    t0, t1 = f.time_span
    if cut is None:
        print(f"{s['file']}: {s['size_bytes'] / 1e6:.3g} MB, {f.frames} frames, t = {t0:g} .. {t1:g} s"
              + (f", {f.method} method" if f.method else ""))
    else:
        print(f"{s['file']}: {s['size_bytes'] / 1e6:.3g} MB, CUT SHORT: {str(cut).removeprefix(s['file'] + ': ')}")
    width = max(len(m["name"]) for m in s["meshes"]) if s["meshes"] else 4
    print(f"  {'mesh':<{width}}  {'nodes':>7}  {'elements':>8}")
    for m in s["meshes"]:
        print(f"  {m['name']:<{width}}  {m['nodes']:>7}  {m['elements']:>8}" + ("  body" if m["body"] else ""))
    for r in s["results"]:
        print(f"  result {r['name']!r}: {r['kind']} on {r['mesh']}")
    return 0 if cut is None else 1


# -- osom run -------------------------------------------------------------------------------

def _importable(module: str) -> bool:
    """``module`` can be imported (importlib's find_spec; False for one blocked in sys.modules)."""
    try:
        return importlib.util.find_spec(module) is not None
    except ValueError:                       # sys.modules[module] is None (or has no spec)
        return False


def _check_table_format(fmt: str) -> None:
    """Refuse, before the run, a table format whose library is missing (naming the extra)."""
    if fmt == "netcdf":
        if not _importable("xarray"):
            raise _Usage("--format netcdf needs xarray: pip install 'osom[netcdf]' (xarray and scipy)")
        if not any(map(_importable, ("scipy", "netCDF4", "h5netcdf"))):
            raise _Usage("--format netcdf needs a netCDF writer for xarray: pip install 'osom[netcdf]' "
                         "(scipy), or netCDF4 or h5netcdf")
    elif fmt == "parquet":
        if not any(map(_importable, ("pyarrow", "fastparquet"))):
            raise _Usage("--format parquet needs pyarrow or fastparquet: pip install 'osom[parquet]'")


def write_table(res, path: Path, fmt: str) -> Path | None:
    """The results table of a run in ``fmt`` ('csv', 'netcdf', 'parquet', or 'none' for no
    file) at ``path`` (its suffix set by the format), written atomically; returns the path."""
    suffix = TABLE_FORMATS[fmt]
    if suffix is None:
        return None
    path = Path(path).with_suffix(suffix)
    if fmt == "csv":            # units row and provenance comments; atomic itself
        return res.to_csv(path)
    if fmt == "netcdf":         # provenance in the attributes; atomic itself
        return res.to_netcdf(path)
    return atomic_write(path, lambda tmp: res.to_dataframe().to_parquet(tmp))


def _folder(option: str, path, what: str) -> Path:
    """The folder ``path`` of a command-line ``option``, made if missing; a usage error
    naming the option when it is an existing file or cannot be made."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise _Usage(f"{option} {str(path)!r}: File exists and is not a folder: {option} names the folder "
                     f"{what} are written to") from None
    except OSError as e:
        raise _Usage(f"{option} {str(path)!r}: the folder for {what} cannot be made: "
                     f"{e.strerror or e}") from None
    return path


def _cmd_run(args) -> int:
    case, sets = _case_with_sets(args.name, args.set)
    from .model import CASE_SETTINGS
    for option, key in (("--t-end", "t_end"), ("--dt-out", "dt_out")):
        given = getattr(args, key)
        if given is not None:                 # the ranges --set t_end= / dt_out= are held to
            try:
                CASE_SETTINGS[key].check(given)
            except ValueError as e:
                raise _Usage(f"{option}: {e}") from None
    t_end = case.t_end if args.t_end is None else args.t_end
    if not (args.vtf or args.vtk):
        shaping = [o for o, v in (("--fps", args.fps), ("--vtf-method", args.vtf_method)) if v is not None]
        if shaping:
            raise _Usage(f"{' and '.join(shaping)} {'applies' if len(shaping) == 1 else 'apply'} to the 3D export "
                         "only: give --vtf PATH or --vtk DIR too (without either it would be ignored)")
    fps = 50.0 if args.fps is None else args.fps
    if (args.vtf or args.vtk) and not (0 < fps <= 1e4):
        raise _Usage(f"--fps = {fps} is out of range: allowed (0, 1e4] frames per simulated second")
    _check_table_format(args.format)
    out = _folder("--out", args.out, "the results table and the summary")
    plots_dir = Path(args.plots) if args.plots else out / "plots"
    if not args.no_plots:                               # before the run: a bad folder costs no run
        plots_dir = _folder("--plots" if args.plots else "--out", plots_dir, "the plots")
    failed = interrupted = None
    dt_out = case.dt_out if args.dt_out is None else args.dt_out
    export = {}
    if args.vtf or args.vtk:
        export = dict(vtf=args.vtf, vtk=args.vtk, fps=fps, vtf_method=args.vtf_method)
    plotter = None if args.no_plots else _Plotter()   # a worker process: matplotlib loads while the solver runs
    try:
        res = Simulator(case).run(t_end, dt_out, **export)
    except SolverError as e:
        res, failed = e.results, str(e)
    except OSError as e:
        if getattr(e, "results", None) is None:
            if plotter:
                plotter.close()
            raise _Usage(str(e)) from None
        res, failed = e.results, str(e)
    except KeyboardInterrupt as e:      # Ctrl-C: keep the rows so far (table and summary; no plots)
        if plotter:
            plotter.close()
        if getattr(e, "results", None) is None:
            raise
        res, plotter = e.results, None
        failed = interrupted = f"interrupted (Ctrl-C) at t = {res.t[-1]:g} s" if len(res) else "interrupted (Ctrl-C)"
    except BaseException:
        if plotter:
            plotter.close()
        raise
    if plotter:
        plotter.start(case, res, plots_dir)   # it draws while the table is written
    res.provenance["command"] = "osom " + shlex.join(getattr(args, "argv", None) or sys.argv[1:])
    table = write_table(res, out / case.name, args.format)
    summary = _summary(case, res)
    summary["parameters_set"] = sets
    if failed:
        summary["error"] = failed
    plots = plotter.files() if plotter else []
    summary["files"] = [str(p) for p in [table] + plots if p is not None]
    if "export" in res.stats:
        ex = res.stats["export"]
        summary["animation frames"] = ex["frames"]
        if args.vtf:
            summary["files"].append(str(args.vtf))
            summary["VTF size [MB]"] = ex["vtf_bytes"] / 1e6
        if args.vtk:
            summary["files"].append(str(Path(args.vtk) / "scene.pvd"))
    summary["provenance"] = res.provenance
    summary_path = out / f"{case.name}_summary.json"

    def dump(tmp):
        with open(tmp, "w") as f:
            json.dump(summary, f, indent=2, default=str)
    atomic_write(summary_path, dump)
    width = max(len(k) for k in summary)
    print(f"osom run {case.name}: {case.description}")
    for k, v in summary.items():
        if k in ("files", "parameters_set", "provenance"):
            continue
        print(f"  {k:<{width}}  {v:.6g}" if isinstance(v, float) else f"  {k:<{width}}  {v}")
    print("  wrote: " + ", ".join(summary["files"] + [str(summary_path)]))
    if interrupted:
        print(f"osom: run {interrupted}: the rows so far are written", file=sys.stderr)
        return _EXIT_INTERRUPTED
    if failed:
        print(f"osom: solver failed: {failed}", file=sys.stderr)
        return 1
    return 0


def _cmd_live(args) -> int:
    if (args.name is None) == (args.replay is None):
        raise _Usage("osom live: give a CASE to run, or --replay PREFIX to play a recording (not both)")
    if args.replay is not None and (args.set or args.t_end is not None or args.record is not None):
        raise _Usage("osom live --replay: --set, --t-end and --record do not apply to a recording (it replays to its end)")
    case = None if args.name is None else _case_with_sets(args.name, args.set)[0]
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
        if not any(map(_importable, ("websockets", "wsproto"))):
            # without one uvicorn serves the page and refuses its WebSocket (404)
            raise ImportError("no WebSocket library for uvicorn: websockets (or wsproto)")

        from .live_server import serve, serve_replay
    except ImportError as e:
        raise _Usage(f"osom live needs the live extra: pip install 'osom[live]' ({e})") from None
    if args.replay is not None:
        res = serve_replay(args.replay, host=args.host, port=args.port, speed=args.speed, fps=args.fps)
        print(f"osom live: replay of {args.replay} stopped: {len(res.t)} recorded rows to t = {res.t[-1]:.2f} s")
        return 0
    res = serve(case, host=args.host, port=args.port, speed=args.speed, fps=args.fps, t_end=args.t_end,
                record=args.record)
    st = res.stats["live"]
    print(f"osom live: stopped at t = {st['t']:.2f} s: {st['frames']} frames, {st['late']} late, "
          f"{st['dropped']} dropped by the queue"
          + ("" if args.record is None else f"; recorded to {args.record}.csv / .frames / .vtf (.sea in waves; osom live --replay "
                                            f"{args.record})"))
    return 0


def _cmd_fmu(args) -> int:
    import xml.etree.ElementTree as ET
    import zipfile

    from .fmu import export
    case, _ = _case_with_sets(args.name, args.set)
    path = export(case, args.output or f"{case.name}.fmu", outputs=args.outputs, fmi_version=args.fmi_version)
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    kinds = [(v.get("causality"), v.get("variability")) for v in root.find("ModelVariables")]
    n = lambda c, var=None: sum(k == c and (var is None or v == var) for k, v in kinds)   # noqa: E731
    print(f"{path}: FMI {args.fmi_version} co-simulation of {case.name}: {n('input')} inputs, {n('output')} outputs, "
          f"{n('parameter')} parameters ({n('parameter', 'tunable')} tunable between steps); "
          "documentation/index.html inside says what they are")
    return 0


def _run_epilog(name: str | None) -> str:
    """The run's --help epilog: every parameter of case ``name`` (or how to list them)."""
    tail = ("--set NAME=VALUE takes a value in the parameter's type: numbers, true/false, none where\n"
            "None is allowed, a choice (name=1.2, solver.method=mri), [0, 1, 2] for a list.")
    if not name:
        return tail + "\n`osom run CASE --help` or `osom params CASE` lists the parameters of CASE."
    try:
        case = _cases.get(name)
    except ValueError as e:
        return f"{tail}\n({e})"
    return (f"{tail}\n\nThe parameters of {name} (also `osom params {name} --format csv|json`):\n\n"
            + _params_text(case))


def _parser(run_epilog: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="osom", description="Offshore Ship Operation Model: marine crane "
                                "operations on DP vessels, with the crane's hydraulics, in one C solver")
    p.add_argument("--version", action="version", version=f"osom {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("cases", help="list the cases").set_defaults(fn=_cmd_cases)
    sub.add_parser("studies", help="run the thesis's hydraulic studies, print osom beside the thesis"
                   ).set_defaults(fn=_cmd_studies)
    q = sub.add_parser("params", help="print every parameter of a case: name, value, unit, range, doc")
    q.add_argument("name", metavar="CASE")
    q.add_argument("--set", action="append", metavar="KEY=VALUE", help="set a parameter first (repeatable)")
    q.add_argument("--format", choices=("table", "csv", "json"), default="table", help="default: table")
    cols = q.add_mutually_exclusive_group()
    cols.add_argument("--states", action="store_true", help="also the components' initial states (NAME.init.STATE)")
    cols.add_argument("--columns", action="store_true",
                      help="instead: every column a run records (states and signals): name, unit, doc")
    q.set_defaults(fn=_cmd_params)
    i = sub.add_parser("info", help="describe a VTF file: bodies, nodes, elements, frames, time span")
    i.add_argument("file", metavar="FILE.vtf")
    i.set_defaults(fn=_cmd_info)
    r = sub.add_parser("run", help="run a case, print a summary, write results and plots", epilog=run_epilog,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("name", metavar="CASE")
    r.add_argument("--t-end", type=float, default=None, help="end time (s; default the case's t_end, osom params CASE)")
    r.add_argument("--dt-out", type=float, default=None, help="output interval (s; default the case's dt_out)")
    r.add_argument("--set", action="append", metavar="KEY=VALUE", help="set a parameter (repeatable)")
    r.add_argument("--out", default="out", help="folder for results and summary (default out/)")
    r.add_argument("--plots", default=None, help="folder for plots (default OUT/plots)")
    r.add_argument("--no-plots", action="store_true", help="draw no plots")
    r.add_argument("--format", choices=tuple(TABLE_FORMATS), default="csv",
                   help="the results table: OUT/CASE.csv (default), .nc (netCDF, needs osom[netcdf]), "
                        ".parquet (needs osom[parquet]) or none")
    r.add_argument("--vtf", default=None, metavar="PATH",
                   help="stream a GLview VTF animation of the scene to PATH during the run")
    r.add_argument("--vtk", default=None, metavar="DIR", help="write a ParaView time series (scene.pvd) to DIR")
    r.add_argument("--fps", type=float, default=None,
                   help="animation frames per simulated second (default 50; with --vtf or --vtk)")
    r.add_argument("--vtf-method", default=None, choices=("transformations", "displacement"),
                   help="VTF: one matrix per body and frame (default) or every node moved (with --vtf)")
    r.set_defaults(fn=_cmd_run)
    from .operability.cli import add_parser as _operability_parser
    _operability_parser(sub)
    lv = sub.add_parser("live", help="run a case paced to the clock, drawn live in a browser (needs osom[live])",
                        description="Start a paced run of CASE and serve it to browsers: the 3D scene, the "
                        "panels with the operability limits, keyboard and gamepad levers.  The server binds to "
                        "127.0.0.1 (this machine only) unless --host says otherwise: binding elsewhere exposes "
                        "the simulator, its levers and its e-stop to anyone who can reach that address (there "
                        "is no login).")
    lv.add_argument("name", metavar="CASE", nargs="?", help="the case to run (or --replay PREFIX)")
    lv.add_argument("--replay", default=None, metavar="PREFIX",
                    help="serve a recording (Simulator.live(record=PREFIX): PREFIX.frames, .csv) instead of a run: "
                    "pause, resume and step work, the levers, e-stop, sea and DP are refused")
    lv.add_argument("--set", action="append", metavar="KEY=VALUE", help="set a parameter (repeatable)")
    lv.add_argument("--port", type=int, default=8765, help="TCP port (default 8765; 0: any free port)")
    lv.add_argument("--host", default="127.0.0.1",
                    help="address to bind (default 127.0.0.1; another address exposes the simulator to its network)")
    lv.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second, (0, 100] (default 1)")
    lv.add_argument("--fps", type=float, default=25.0, help="frames per simulated second, (0, 1000] (default 25)")
    lv.add_argument("--t-end", type=float, default=None, help="stop at this simulated time (s; default: run until Ctrl-C)")
    lv.add_argument("--record", default=None, metavar="PREFIX",
                    help="record the session (PREFIX.csv, .frames, .vtf, and .sea in waves) for --replay PREFIX")
    lv.set_defaults(fn=_cmd_live)
    f = sub.add_parser("fmu", help="export a case as an FMI 2.0 or 3.0 co-simulation FMU (osom.fmu)")
    f.add_argument("name", metavar="CASE")
    f.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="set a parameter (repeatable); factory arguments are frozen in the FMU")
    f.add_argument("-o", "--output", default=None, metavar="PATH", help="the FMU file (default CASE.fmu)")
    f.add_argument("--fmi-version", choices=("2.0", "3.0"), default="2.0", help="default: 2.0")
    f.add_argument("--outputs", nargs="+", default=None, metavar="NAME",
                   help="the states and signals declared as outputs (default: every one; osom params CASE --columns lists them)")
    f.set_defaults(fn=_cmd_fmu)
    return p


def _help_case(argv) -> str | None:
    """The case named by ``osom run CASE ... --help`` (None if that is not the command line)."""
    if len(argv) < 2 or argv[0] != "run" or not {"-h", "--help"} & set(argv):
        return None
    takes_value = {"--t-end", "--dt-out", "--set", "--out", "--plots", "--format", "--vtf", "--vtk", "--fps",
                   "--vtf-method"}
    skip = False
    for a in argv[1:]:
        if skip:
            skip = False
        elif a in takes_value:
            skip = True
        elif not a.startswith("-"):
            return a
    return None


def main(argv=None) -> int:
    """The ``osom`` command; returns its exit code (0 ok, 1 the solver failed, 2 bad input, 130
    a run stopped by Ctrl-C: its rows so far written as the table and the summary)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    p = _parser(_run_epilog(_help_case(argv)))
    try:
        args = p.parse_args(argv)
        args.argv = argv
    except SystemExit as e:             # --help, --version (0) and argparse's usage errors (2)
        return int(e.code or 0)
    try:
        return args.fn(args)
    except (_Usage, ValueError) as e:   # osom's bad-parameter errors are ValueErrors (ParamTypeError too)
        print(f"osom: error: {e}", file=sys.stderr)
        return _EXIT_BAD_INPUT
    except BrokenPipeError:             # `osom params CASE | head`: the reader has gone; stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as e:                # a file that cannot be read (osom info) or a folder not made
        print(f"osom: error: {e}", file=sys.stderr)
        return _EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
