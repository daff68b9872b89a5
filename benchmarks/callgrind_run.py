"""The crane operation's run loop for callgrind: instructions of the solver alone.

    valgrind --tool=callgrind --toggle-collect=osom_run_frames python3 -P benchmarks/callgrind_run.py HS T_END [WINCH [HYDRO]]

counts only what runs inside ``osom_run_frames`` (the run loop: right-hand side, Jacobian,
linear algebra, output), so Python's start-up and imports do not blur a before/after
comparison of the C core.  Prints the solver's step and evaluation counts: two builds that
take the same steps did the same work, and their instruction counts compare the cost of it.
WINCH: the case's winch, ``ideal`` (the default) or ``hydraulic`` (winch_drive = 1).
HYDRO: the vessel's hydrodynamics, ``panels`` (the default) or ``bem`` (the shipped hull's database).
"""
import sys

import osom
import osom.hydro

hs, t_end = float(sys.argv[1]), float(sys.argv[2])
winch = sys.argv[3] if len(sys.argv) > 3 else "ideal"
hydro = sys.argv[4] if len(sys.argv) > 4 else "panels"
db = osom.hydro.shipped("supply_vessel") if hydro == "bem" else None
s = osom.Simulator(osom.cases.crane_operation(hs=hs, t_end=t_end, winch=winch, hydro=hydro, hydro_db=db))
s.run(dt_out=0.1)
st = s.stats()
print("steps", st["steps"], "rhs", st["rhs_evals"], "jac", st["jac_evals"], "states", len(s.state_names))
