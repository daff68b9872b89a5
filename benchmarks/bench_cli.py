#!/usr/bin/env python3
"""Benchmark of the whole main job: `osom run crane_operation` against its solver (issue 15).

    python3 benchmarks/bench_cli.py [--repeat N] [--markdown] [--python EXE ...] [--set KEY=VALUE ...]

Runs the README's main-job command, `osom run crane_operation --out OUT --vtf
OUT/crane_operation.vtf` (60 s in Hs 2.5 m, Tp 8 s, with the GLview animation), N times
(default 3), each in a fresh Python process, and measures:

1. the ratio: the whole command's wall time (process start to exit: imports, case, run,
   CSV, summary JSON, figures) over the solver's own wall time in that same process
   (``solver wall time [s]`` of its summary: ``Simulator.run`` with the VTF export); the goal is 2
   or less; best (lowest) of N, and the median;
2. the same whole time over the solver's time in a process that only runs the solver
   (best of N): matplotlib loads in a thread beside the solver in ``osom run``, and on a
   busy machine that thread may slow the solver, which would flatter ratio 1;
3. the CPU time of the whole command (it and every process it starts: the plot worker,
   the VTF writer) over the solver's CPU time alone: the work, which is what the ratio
   tends to when every core is busy with other jobs;
4. where the time goes, once, in-process: the time in each phase (imports, the run, the
   CSV, the summary, the wait for the figures, each figure where they are drawn in-process)
   and the plot worker's own phases (matplotlib's import, the wait for the
   records, the figures) where it reports them.

``--python`` runs another interpreter or osom; given more than once, the runs of each
interpreter alternate (1 and 2 measured back to back in turns, so a before and an after
see the same load of a shared machine). ``--set`` adds ``--set`` options to the command,
e.g. ``--set hs=2.5`` for an osom whose crane operation defaults to calm water.  Prints a
table per interpreter (``--markdown``: the RESULTS.md section) and the load average at the
start and the end, and writes benchmarks/results_cli.json.  No timed assertions anywhere.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.append(os.path.dirname(os.path.abspath(__file__)))     # _common, also under python -P
from _common import HERE, load_average, machine_info, markdown_table  # noqa: E402

CASE = "crane_operation"

# in the child: osom's own command line, or the solver alone, or the command with each phase timed
_CLI = "import sys; from osom.cli import main; sys.exit(main())"
_SOLVER = """
import sys, time, json, osom
case = osom.cases.get({case!r}).with_params({sets!r})
sim = osom.Simulator(case)
t0, c0 = time.perf_counter(), time.process_time()
res = sim.run(vtf=sys.argv[1])
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({{"solver_s": wall, "solver_cpu_s": cpu, "steps": res.stats["steps"]}}))
"""
_PHASES = """
import sys, time, json
T0 = time.perf_counter()
phases = {}
def timed(owner, name, key=None):
    f = getattr(owner, name, None)
    if f is None:                   # an osom without it (an older one)
        return
    def wrap(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            label = key(a) if key else name
            phases[label] = phases.get(label, 0.0) + time.perf_counter() - t
    setattr(owner, name, wrap)
import osom, osom.cli, osom.report, osom.viz, osom.results, osom.simulator
phases["import osom"] = time.perf_counter() - T0
timed(osom.simulator.Simulator, "run", lambda a: "solver run (with the VTF)")
timed(osom.results.Results, "to_csv", lambda a: "CSV")
timed(osom.cli, "_summary", lambda a: "summary")
timed(osom.cli, "_plots", lambda a: "figures (all)")
timed(osom.viz, "save", lambda a: "  savefig " + str(a[1]).rsplit("_", 1)[-1])
files = getattr(getattr(osom.report, "Plotter", None), "files", None)
def worker_files(self):
    out = files(self)
    for k, v in getattr(self, "times", {}).items():
        phases["  plot worker: " + k] = v
    return out
if hasattr(osom.report, "Plotter"):
    osom.report.Plotter.files = worker_files
    timed(osom.report.Plotter, "files", lambda a: "waiting for the figures")
rc = osom.cli.main(sys.argv[1:])
phases["whole (in-process)"] = time.perf_counter() - T0
print("PHASES " + json.dumps(phases))
"""


def command(out: str, sets) -> list:
    cmd = ["run", CASE, "--out", out, "--vtf", os.path.join(out, f"{CASE}.vtf")]
    for s in sets:
        cmd += ["--set", s]
    return cmd


def child(python, code, args, cwd):
    """Run `python -c code args` in cwd (outside the source tree, so the installed osom is
    imported); returns (wall time, CPU time of it and every process it waited for, stdout)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([python, "-c", code, *args], cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"{python} -c ... {' '.join(args)} failed ({p.returncode}):\n{p.stderr[-3000:]}")
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime), p.stdout


def summarise(python, runs, solo, phases, sets, repeat) -> dict:
    """The measures of one interpreter's runs (see the module's docstring)."""
    best = min(runs, key=lambda r: r["ratio"])
    whole_best = min(r["whole_s"] for r in runs)
    solo_best = min(r["solver_s"] for r in solo)
    cpu_best = min(r["whole_cpu_s"] for r in runs)
    solo_cpu_best = min(r["solver_cpu_s"] for r in solo)
    return {"command": "osom " + " ".join(command("out", sets)), "python": python, "repeat": repeat,
            "runs": runs, "solo_solver": solo, "phases": phases,
            "ratio_best": best["ratio"], "ratio_median": statistics.median(r["ratio"] for r in runs),
            "whole_best_s": whole_best, "solo_solver_best_s": solo_best, "ratio_whole_to_solo": whole_best / solo_best,
            "whole_cpu_best_s": cpu_best, "solo_solver_cpu_best_s": solo_cpu_best,
            "ratio_cpu": cpu_best / solo_cpu_best, "best": best}


def report(r, markdown: bool) -> None:
    best, n = r["best"], r["repeat"]
    print(f"\n{r['python']}: {r['command']}  ({best['sea']}, {best['figures']} figures)")
    print(f"ratio whole / solver (same process): best {best['ratio']:.2f} (whole {best['whole_s']:.2f} s, "
          f"solver {best['solver_s']:.2f} s), median {r['ratio_median']:.2f}")
    print(f"whole (best {r['whole_best_s']:.2f} s) / solver alone (best {r['solo_solver_best_s']:.2f} s): "
          f"{r['ratio_whole_to_solo']:.2f}")
    print(f"CPU: whole command, all its processes (best {r['whole_cpu_best_s']:.2f} s) / solver alone "
          f"(best {r['solo_solver_cpu_best_s']:.2f} s): {r['ratio_cpu']:.2f}")
    print("phases (one in-process run):")
    for k, v in r["phases"].items():
        print(f"  {k:32s} {v:6.3f} s")
    if markdown:
        print()
        print(markdown_table(("measure", "value"), [
            (f"whole command / solver in the same process, best of {n}",
             f"**{best['ratio']:.2f}** ({best['whole_s']:.2f} s / {best['solver_s']:.2f} s)"),
            (f"the same, median of {n}", f"{r['ratio_median']:.2f}"),
            ("whole command (best) / solver alone in its own process (best)",
             f"{r['ratio_whole_to_solo']:.2f} ({r['whole_best_s']:.2f} s / {r['solo_solver_best_s']:.2f} s)"),
            (f"CPU time: whole command with all its processes / solver alone (best of {n})",
             f"{r['ratio_cpu']:.2f} ({r['whole_cpu_best_s']:.2f} s / {r['solo_solver_cpu_best_s']:.2f} s)")]))
        print()
        print(markdown_table(("phase (one run, in-process)", "s"), [(k.strip(), f"{v:.3f}") for k, v in r["phases"].items()]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--python", action="append", default=[],
                    help="the interpreter (repeatable: the runs of each alternate, before and after under the same load)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", default=os.path.join(HERE, "results_cli.json"))
    a = ap.parse_args()
    pythons = a.python or [sys.executable]
    sets = {k: float(v) for k, v in (s.split("=", 1) for s in a.set)}
    runs, solo, phases = ({py: [] for py in pythons} for _ in range(3))
    load = {"start": load_average()}
    with tempfile.TemporaryDirectory(prefix="osom_bench_cli_") as tmp:
        for i in range(a.repeat):
            for k, py in enumerate(pythons):
                out = os.path.join(tmp, f"run{k}_{i}")
                wall, cpu, _ = child(py, _CLI, command(out, a.set), tmp)
                with open(os.path.join(out, f"{CASE}_summary.json")) as f:
                    s = json.load(f)
                runs[py].append({"whole_s": wall, "whole_cpu_s": cpu, "solver_s": s["solver wall time [s]"],
                                 "ratio": wall / s["solver wall time [s]"],
                                 "sea": {k: s.get(k) for k in ("sea", "Hs [m]", "Tp [s]")}, "steps": s["solver steps"],
                                 "figures": len([f for f in s["files"] if f.endswith(".png")])})
                shutil.rmtree(out)
                print(f"{os.path.basename(os.path.dirname(os.path.dirname(py))) or py} run {i}: whole {wall:6.2f} s, "
                      f"solver {s['solver wall time [s]']:5.2f} s, ratio {runs[py][-1]['ratio']:.2f}, load {load_average()}",
                      flush=True)
        for i in range(a.repeat):
            for k, py in enumerate(pythons):
                vtf = os.path.join(tmp, f"solo{k}_{i}.vtf")
                _, _, text = child(py, _SOLVER.format(case=CASE, sets=sets), [vtf], tmp)
                solo[py].append(json.loads(text.strip().splitlines()[-1]))
                os.remove(vtf)
        for k, py in enumerate(pythons):
            _, _, text = child(py, _PHASES, command(os.path.join(tmp, f"phases{k}"), a.set), tmp)
            phases[py] = json.loads(text.rsplit("PHASES ", 1)[1])
    load["end"] = load_average()
    results = [summarise(py, runs[py], solo[py], phases[py], a.set, a.repeat) for py in pythons]
    try:
        machine = machine_info()
    except Exception as e:                      # noqa: BLE001
        machine = {"error": repr(e)}
    out = dict(results[0], machine=machine, load_average=load) if len(results) == 1 else \
        {"interpreters": results, "machine": machine, "load_average": load}
    with open(a.json, "w") as f:
        json.dump(out, f, indent=2)
    for r in results:
        report(r, a.markdown)
    print(f"\nload average (1, 5, 15 min) at the start {load['start']}, at the end {load['end']}")


if __name__ == "__main__":
    main()
