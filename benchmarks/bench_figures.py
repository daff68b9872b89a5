#!/usr/bin/env python3
"""The figures of `osom run crane_operation` alone: CPU time of the plot worker's work after
the records arrive (issue 15).

    python3 benchmarks/bench_figures.py [--repeat N] [--python EXE ...]

Runs the main job's solver once (60 s in Hs 2.5 m, Tp 8 s, no VTF) with the first
interpreter and keeps its case and records; then, N times in turn for each interpreter
(default: this one), a fresh process does what the plot worker does: imports matplotlib
and draws one text, then draws and saves the five figures (``report.plots``).  Prints the
CPU seconds (``time.process_time``: the work, not the machine's other jobs' share) of each
phase, the median and best of N.  (osom once also built the figures' skeletons before
the records came, ``report.skeletons``; `osom run` never used them and they were removed:
benchmarks/RESULTS.md, issue 15.)  No timed assertions.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

_RUN = """
import pickle, sys, osom
case = osom.cases.get("crane_operation")
with open(sys.argv[1], "wb") as f:
    pickle.dump((case, osom.Simulator(case).run()), f, protocol=pickle.HIGHEST_PROTOCOL)
"""
_DRAW = """
import time, sys, json
c0 = time.process_time()
import pickle
import matplotlib
matplotlib.use("Agg")
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from osom import report
fig = Figure(figsize=(1, 1)); fig.text(0.5, 0.5, "0"); FigureCanvasAgg(fig).draw()
c1 = time.process_time()
with open(sys.argv[1], "rb") as f:
    case, res = pickle.load(f)
c2 = time.process_time()
files = report.plots(case, res, sys.argv[2])
c3 = time.process_time()
print(json.dumps({"import matplotlib": c1 - c0, "figures after the records": c3 - c2, "figures": len(files)}))
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--python", action="append", default=[])
    a = ap.parse_args()
    pythons = a.python or [sys.executable]
    with tempfile.TemporaryDirectory(prefix="osom_bench_figures_") as tmp:
        rec = os.path.join(tmp, "records.pkl")
        subprocess.run([pythons[0], "-c", _RUN, rec], cwd=tmp, check=True)
        rows = {}
        for _ in range(a.repeat):
            for py in pythons:
                out = subprocess.run([py, "-c", _DRAW, rec, os.path.join(tmp, "plots")], cwd=tmp,
                                     check=True, capture_output=True, text=True).stdout
                rows.setdefault(py, []).append(json.loads(out.strip().splitlines()[-1]))
    print(f"CPU seconds, median (best) of {a.repeat}; load average {os.getloadavg()[0]:.1f} at the end")
    for py, rs in rows.items():
        cells = ", ".join(f"{k} {statistics.median(r[k] for r in rs):.2f} ({min(r[k] for r in rs):.2f})"
                          for k in ("import matplotlib", "figures after the records"))
        print(f"{py} ({rs[0]['figures']} figures): {cells}")


if __name__ == "__main__":
    main()
