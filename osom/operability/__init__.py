"""Operability: can this lift be done in this sea?  (issue 16)

* :mod:`.criteria`: named, picklable criteria evaluated on a run's Results over a phase
  (wire slack and snap loads, maximum tension, payload swing and vertical speed, crane-tip
  motion, end stops, relief margins, cavitation, DP excursions, thruster saturation, any
  callable), each linear (screenable in the frequency domain) or not;
* :mod:`.stats`: the extreme for the operation's duration from a few seeds (Gumbel MPM
  or quantile, mean, max) with its standard error;
* :mod:`.linear`: the frequency-domain screening (the model linearised at its critical
  pose, transfer functions from the wave elevation, Rice extremes over each window);
* :mod:`.search`: the monotone bracketing bisection on Hs of one cell;
* :mod:`.study`: the study over (Tp, heading) cells on a process pool, threads or Dask,
  with a run cache on disk, the Dataset and netCDF; :mod:`.plots`: its figures;
* ``osom operability`` on the command line (:mod:`.cli`).

>>> case = osom.cases.crane_operation(hs=1.0, tp=8.0, t_end=60.0)
>>> crit = crane_operation_criteria(case)
>>> ds = limiting_hs(case, crit, tp=[6, 8, 10], heading=np.radians([0, 90, 180]), seeds=3)
>>> ds.hs_limit, ds.governing
"""
from .criteria import (Cavitation, Channel, CraneTipMotion, Criterion, Custom, DPHeading, DPPosition, EndStops,
                       MaxTension, PayloadSwing, PayloadVelocity, ReliefMargin, ThrusterUtilisation, WireSlack,
                       bind_all, crane_operation_criteria, relief_criteria)
from .linear import Linearisation, hang_payload, rice_mpm
from .plots import plot_heatmap, plot_polar
from .search import MODEL_RANGE, CellSearch
from .stats import estimate
from .study import HEADING_CONVENTION, Study, limiting_hs, run_key, to_netcdf

__all__ = ["Cavitation", "Channel", "CraneTipMotion", "Criterion", "Custom", "DPHeading", "DPPosition", "EndStops",
           "MaxTension", "PayloadSwing", "PayloadVelocity", "ReliefMargin", "ThrusterUtilisation", "WireSlack",
           "bind_all", "crane_operation_criteria", "relief_criteria", "Linearisation", "hang_payload", "rice_mpm", "plot_heatmap",
           "plot_polar", "CellSearch", "MODEL_RANGE", "estimate", "HEADING_CONVENTION", "Study", "limiting_hs", "run_key",
           "to_netcdf"]
