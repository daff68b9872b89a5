"""The limiting-Hs study: every (Tp, heading) cell searched on Hs (:mod:`.search`), started
from the frequency-domain screening (:mod:`.linear`) or from its finished neighbours, its
runs on osom's own process pool, threads or a Dask cluster (:func:`osom.sweep.run_cases`),
cached on disk, and the table as an xarray Dataset.

Two savings of simulated seconds, both on by default (``neighbours``, ``early_stop``):

* Waves (:meth:`Study.waves`): wave 0 is every other Tp and every other heading (by value),
  searched from the screening; each later wave's cells open once their neighbours of earlier
  waves (next Tp, next heading) are done, and start at the largest middle of those
  neighbours' brackets when every one of them has a limit above zero (a neighbour below
  hs_min or failing in calm water: the screening's start, hs_min in a brute-force range):
  a limit within tol below that start closes in two levels, one above it is reached by the
  cell's own prediction from that first level (:class:`.search.CellSearch`'s ``start``).
  The cells of a wave wait for the earlier ones: fewer runs at a time than searching every
  cell at once.
* Early stopping (:func:`_run_level`): one job a level, its seeds run in lock step in pieces
  of about :data:`PIECE` s (one ending at each criterion window's first record); once a
  criterion's estimator over the seeds' extremes so far
  (:meth:`~.criteria.Criterion.extreme_so_far`) fails, the finished runs' estimate would fail
  too, so the level stops there with the same verdict.  Exact for an estimator that never
  falls when a seed's extreme grows (:func:`.stats.monotone`: 'mean', 'max', 'mpm' up to 4
  seeds; Study turns it off for the others).  A stopped run counts the seconds it
  simulated; the cache keeps it under its own key (:data:`STOPPED`), never taken for a
  finished run.  A run in pieces takes the solver's same steps; its records are at the
  pieces' starts plus multiples of dt_out, one run's times to rounding (its extremes agree
  to 1.4e-12 relative, measured on the crane operation's 60 s runs).

Headings: ``heading`` is the direction the waves travel towards, relative to the vessel's
bow, positive towards starboard (rad): the convention of ``osom.waves.Sea.heading`` for a
vessel heading north.  0 = following seas (waves travelling from the stern to the bow),
pi/2 = beam seas from port (travelling towards starboard), pi = head seas.  A run's sea
gets ``sea.heading = vessel_heading + heading``, with ``vessel_heading`` the DP's heading
set point (0 for the crane operation).
"""
from __future__ import annotations

import base64
import datetime as _dt
import hashlib
import json
import math
import os
import re
import tempfile
import time
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from .._files import atomic_write, netcdf_engine
from ..waves import HEADING_RANGE, _distinct_directions

from .criteria import bind_all
from .search import MODEL_RANGE, CellSearch
from .stats import check_estimator, estimate, estimator_name, monotone

__all__ = ["Study", "limiting_hs", "CASE_SEA_KEYS"]

#: heading convention, written into every Dataset
HEADING_CONVENTION = ("direction the waves travel towards, relative to the vessel's bow, positive towards "
                      "starboard (osom.waves.Sea.heading for a vessel heading north): 0 following seas, "
                      "pi/2 beam seas from port, pi head seas")
CASE_SEA_KEYS = ("hs", "tp", "seed")

# a run stopped because a state left the model's range (the vessel's roll or pitch past
# vessel.angle_limit): the message osom_limit_explain (csrc/core/integrate_common.c) writes
_RANGE_STOP = re.compile(r"at t = (\S+) s is outside the model's range")


def range_stop(error) -> float | None:
    """The time (s) at which a run stopped at the model's range, from its error message;
    None for any other error (a solver failure) or none."""
    m = _RANGE_STOP.search(error) if isinstance(error, str) else None
    return float(m.group(1)) if m else None


class _Extremes:
    """The metrics of one run: each criterion's extreme ``x.<name>`` and, with ``series``,
    its channels' records over its window ``s.<name>`` (a 2-D array; what the search
    predicts other levels from) for the criteria that have channels (picklable: sent to
    the workers)."""

    def __init__(self, criteria, series: bool = False):
        self.criteria, self.series = list(criteria), bool(series)

    def __call__(self, res):
        out = {}
        for c in self.criteria:
            x = c.series(res)
            out[f"x.{c.name}"] = c.value(res) if x is None else c.reduce(x)
            if self.series and x is not None:
                out[f"s.{c.name}"] = x
        return out


#: early stopping: the seeds of a level run in lock step in pieces of this many simulated seconds
PIECE = 2.0


def _piece_ends(t_end: float, dt_out: float, criteria) -> list:
    """The times at which a level run in lock step is checked: every whole number of dt_out
    nearest :data:`PIECE` s, and each criterion window's first record (the first multiple
    of dt_out at or after its start), where its extreme so far first exists: a level failing
    there stops at once, not at the next piece's end.  All multiples of dt_out, so every
    piece records at one run's times; the last is t_end."""
    piece = dt_out * max(1, round(PIECE / dt_out))
    n = max(1, math.ceil(t_end / piece - 1e-9))
    ends = {min(t_end, j * piece) for j in range(1, n + 1)}
    for c in criteria:
        w0 = getattr(c, "window", None)
        if w0 is not None:
            k = math.ceil(w0[0] / dt_out - 1e-9)
            while k * dt_out < w0[0]:           # the record the window's mask (t >= start) takes
                k += 1
            t = k * dt_out
            if 0.0 < t < t_end - 1e-9 * t_end:
                ends.add(t)
    out = []
    for t in sorted(ends):                      # no two checks within rounding of each other
        if t_end - t < 1e-9 * t_end:
            t = t_end
        if not out or t - out[-1] > 1e-9 * t_end:
            out.append(t)
    return out
#: the suffix of a stopped run's cache key (its extremes so far: bounds, not a finished run's values)
STOPPED = ".stopped"
#: the row of a seed not run because another seed of its level left the model's range there
SKIPPED = {"skipped": "another seed of this level left the model's range", "error": None}


def _certain_fail(rows, criteria, estimator) -> list:
    """The criteria that certainly fail at a level whose seeds' rows are ``rows`` (each a
    finished run's extremes or a stopped run's extremes so far, 'x.<name>'): those whose
    estimator over the seeds' values fails (a monotone estimator, :func:`.stats.monotone`:
    the finished runs' estimate can only be further out); [] when none is certain."""
    out = []
    for c in criteria:
        vals = [r.get(f"x.{c.name}") for r in rows]
        if all(v is not None and math.isfinite(v) for v in vals) and not c.holds(estimate(vals, estimator, c.sense)[0]):
            out.append(c.name)
    return out


class _Level:
    """The runs of one level (one cell's sea state, every seed) for a worker: the seeds'
    cases (None where a finished run is known, ``known``), the criteria and the estimator
    that may stop it early (picklable)."""

    def __init__(self, cases, known, criteria, estimator):
        self.cases, self.known, self.criteria, self.estimator = list(cases), list(known), list(criteria), estimator
        first = next(c for c in self.cases if c is not None)
        self.t_end, self.dt_out = float(first.t_end), float(first.dt_out)


def _calm_pose(calm_end, wave, t_pose):
    """(t, state) of the calm-water run's end ``calm_end`` = (case, t, state) for the
    screening's linearisation of ``wave`` at ``t_pose`` (None: the case's t_end) when that
    run is the same case without its sea run to t_pose with CVODE, else None (simulated
    again: a fixed step is clipped at each record time, so a run recording every dt_out
    does not take the steps of one run to t_pose)."""
    case, t, y = calm_end
    t_pose = float(wave.t_end) if t_pose is None else float(t_pose)
    if abs(t - t_pose) <= 1e-9 * max(1.0, t_pose) and case.solver.method in ("bdf", "adams") \
            and run_key(case, []) == run_key(replace(wave, sea=None), []):
        return t, y
    return None


def _joined(parts):
    """One Results of a run's pieces (each piece's first row is the last one's end)."""
    from ..results import Results
    p0 = parts[0]
    rec = np.vstack([p0.data] + [p.data[1:] for p in parts[1:]])
    sn = p0.state_names
    sig = p0.names[len(sn):]
    return Results(rec, sn, [p0.units[n] for n in sn], sig, [p0.units[n] for n in sig], case=p0.case,
                   wall_time=sum(p.wall_time for p in parts), stats=parts[-1].stats, provenance=parts[0].provenance)


def _run_level(level, t_end, dt_out, metrics):
    """Every seed of ``level`` run in lock step, in pieces of about :data:`PIECE` simulated
    seconds, one also ending at each criterion window's first record (:func:`_piece_ends`;
    a run in pieces takes the solver's same steps; only its record times are those of the
    pieces' starts plus multiples of dt_out, equal to one run's to rounding).  After each
    piece the criteria's extremes so far (:meth:`Criterion.extreme_so_far`) over the running
    seeds, with the known seeds' extremes, are estimated: once a criterion's estimate fails,
    the finished runs' would too (a monotone estimator), so the level stops there: each
    running seed's row is its extremes so far with ``stopped`` (s, its simulated time) and
    ``failing``.  A seed whose run fails (the model's range, or a solver failure) stops the
    level as well: the level fails, or its cell does; in the last piece the others have
    finished and keep their finished rows.  Returns {"seeds": [row per seed]}."""
    from ..simulator import Simulator, SolverError
    n = len(level.cases)
    rows = [None if c is not None else dict(r) for c, r in zip(level.cases, level.known)]
    sims = {k: Simulator(c) for k, c in enumerate(level.cases) if c is not None}
    parts = {k: [] for k in sims}
    # multiples of dt_out: each piece's records fall on one run's
    ends = iter(_piece_ends(t_end, dt_out, level.criteria))
    while sims:
        t = next(ends)
        failed = False
        for k in list(sims):
            try:
                parts[k].append(sims[k].run(t, dt_out))
            except SolverError as e:
                rows[k] = {"error": str(e)}
                del sims[k]
                failed = True
        if t >= t_end:                   # the seeds still running finished (another may have failed
            for k in list(sims):         # in this last piece: its error row decides the level)
                res = _joined(parts[k])
                row = dict(metrics(res)) if metrics else {}
                row.setdefault("wall_time", res.wall_time)
                row.setdefault("error", None)
                rows[k] = row
            break
        bounds = {k: {f"x.{c.name}": c.extreme_so_far(_joined(parts[k])) for c in level.criteria}
                  for k in sims if parts[k]}
        if failed:
            failing = []
        else:
            failing = _certain_fail([bounds[k] if k in bounds else rows[k] for k in range(n)], level.criteria,
                                    level.estimator)
            if not failing:
                continue
        for k in list(sims):             # the level's verdict is known: the other seeds stop here
            row = {"stopped": float(sims[k].t), "failing": failing, "error": None}
            row.update({x: v for x, v in bounds.get(k, {}).items() if v is not None})
            rows[k] = row
            del sims[k]
    return {"seeds": rows, "error": None}


#: the cache's row format: 1 (no "format" entry): the extremes "x.<name>" alone; 2: also
#: the criteria's series "s.<name>" as {"shape": [rows, n], "f8": base64 of the
#: little-endian float64 values} (exact).  Every format is read: a row without series
#: gives the search its extremes only (its fit then falls back to the margins).
CACHE_FORMAT = 2


def _encode_row(row: dict) -> dict:
    out = {}
    for k, v in row.items():
        if k.startswith("s.") and isinstance(v, np.ndarray):
            a = np.ascontiguousarray(v, dtype="<f8")
            v = {"shape": list(a.shape), "f8": base64.b64encode(a.tobytes()).decode("ascii")}
        out[k] = v
    if any(k.startswith("s.") for k in out):
        out["format"] = CACHE_FORMAT
    return out


def _decode_row(row: dict) -> dict:
    out = {}
    for k, v in row.items():
        if k.startswith("s.") and isinstance(v, dict):
            v = np.frombuffer(base64.b64decode(v["f8"]), dtype="<f8").reshape(v["shape"]).astype(float)
        out[k] = v
    out.pop("format", None)
    return out


def _number_list(name, v, lo=0.0, lo_open=True, unit="", hi=math.inf):
    vals = np.atleast_1d(np.asarray(v, dtype=float)).ravel()
    if vals.size == 0:
        raise ValueError(f"{name} must hold at least one value")
    bad = [float(x) for x in vals if not math.isfinite(x) or (x <= lo if lo_open else x < lo) or x > hi]
    if bad:
        unit = f" {unit}" if unit else ""
        top = "inf)" if math.isinf(hi) else f"{hi:.6g}]"
        raise ValueError(f"{name} = {bad[0]!r} is out of range: allowed {'(' if lo_open else '['}{lo:.6g}, {top}{unit}")
    if len(set(vals.tolist())) != vals.size:
        raise ValueError(f"{name} has repeated values: {vals.tolist()}")
    return [float(x) for x in vals]


def _whole(name, v, lo: int) -> int:
    """v as an int if it is a whole number >= lo (not a bool), else ValueError naming it."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
        raise ValueError(f"{name} = {v!r} is out of range: allowed a whole number >= {lo}")
    return int(v)


def _jsonable(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    return v


def run_key(case, criteria) -> str:
    """The cache key of one run: a hash of the case's full parameter dict (every component,
    node, fluid and factory parameter), its solver settings, run length and record interval,
    its sea's parameters and seed, the criteria evaluated on it, and osom's version."""
    from .. import __version__
    sea = None
    if case.sea is not None:
        sea = {f.name: getattr(case.sea, f.name) for f in fields(case.sea) if not f.name.startswith("_")
               and f.name != "spectrum_table"}
        if case.sea.spectrum_table is not None or case.sea.band is None:
            sea["components"] = {k: v for k, v in case.sea.components.items()}
    blob = {"case": case.name, "params": case.params(), "overrides": case.overrides, "sea": sea,
            "solver": {f.name: getattr(case.solver, f.name) for f in fields(case.solver)},
            "t_end": case.t_end, "dt_out": case.dt_out, "criteria": [c.fingerprint() for c in criteria],
            "osom": __version__}
    text = json.dumps(_jsonable(blob), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


class _Cache:
    """One JSON file per finished run, written atomically (temporary file + rename)."""

    def __init__(self, path):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)

    def get(self, key):
        f = self.path / f"{key}.json"
        try:
            with open(f) as fh:
                return _decode_row(json.load(fh))
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, TypeError):        # unreadable: rerun it
            return None

    def put(self, key, row):
        fd, tmp = tempfile.mkstemp(dir=self.path, prefix=".tmp-", suffix=".json")
        try:
            with os.fdopen(fd, "w") as fh:
                json.dump(_jsonable(_encode_row(row)), fh)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path / f"{key}.json")
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise


class Study:
    """The limiting Hs of ``case`` per (Tp, heading) cell against ``criteria``.

    case        an osom Case whose sea the study sets: the factory arguments ``hs``, ``tp``
                and ``seed`` when the case has them (osom.cases.crane_operation), else
                ``sea.hs``, ``sea.tp``, ``sea.seed``; always ``sea.heading``.  Its t_end is
                the operation's duration, its dt_out the records the criteria see.
    criteria    Criterion objects (bound to the case here).
    tp, heading peak periods (s) and wave headings (rad, see the module docstring).
    seeds       the number of realisations (seeds 0..n-1) or a list of seeds; the same
                seeds at every Hs (common random numbers: a linear response scales with Hs).
    estimator   of the extreme over seeds: 'mpm', 'mean', 'max' or ('quantile', q)
                (:mod:`osom.operability.stats`).
    tol         the bracket width (m) the search closes to (default 0.1 m).
    hs_max      the largest Hs studied (m): a cell that passes there reports hs_max
                with status "above hs_max".
    hs_min      the smallest wave level studied (m, default 0: the whole range down to
                tol/2): no level below it is run; a cell whose screening estimate is
                below it is confirmed by one level at hs_min, and a cell that fails there
                reports limit 0 and hs_fail = hs_min with status "below hs_min" (the
                convention of :meth:`brute_force` when its grid's first level fails).
    screening   start each search from the frequency-domain estimate (default True);
                False: from hs_max / 2 and the time-domain levels alone.
    t_pose      the time (s) of the calm-water run at which the model is linearised
                (default the end of the operation, the critical pose), with the payload
                hung at rest there (:class:`~osom.operability.Linearisation`).
    fd_start    the time (s) from which the screening lets the linear response at that pose
                build up, for criteria whose window starts after it (default the end of
                the case's scheduled moves, when the crane reaches the pose; earlier
                windows from t = 0): a fixed pose from t = 0 would let the payload's
                nearly undamped pendulum (damping ratio 0.002) build up a resonance that
                the moving crane does not.
    executor    None (osom's own process pool of ``max_workers`` processes), any
                concurrent.futures Executor (threads, a Dask client's ``get_executor()``).
    cache       a folder: each finished run's extremes (and with ``predict`` its criteria's
                series, :data:`CACHE_FORMAT`) are stored there under :func:`run_key`, and a
                study run again (after an interruption) takes them from there instead of
                running them again; failed runs are not stored (a run stopped at the model's
                range is an outcome, not a failure: it is stored).
    predict     (default True) the runs return their criteria's records over the windows
                and the search predicts each seed's extreme at any Hs from them: the
                calm-water records plus the wave part scaled with Hs (the parabola through
                calm water and two levels once there are two), its error against each new
                level measured and used as the bracket's margin (:mod:`.search`); False:
                the margins' fit over the levels alone.
    neighbours  (default True) search the cells in waves, each later cell started from its
                finished neighbours (module docstring; the Dataset's ``wave`` and
                ``start``); False: every cell at once from the screening's start.
    early_stop  (default True) each level's seeds in lock step, stopped once a criterion
                certainly fails (module docstring; ``n_stopped``); off by itself for an
                estimator that is not monotone in the seeds' extremes.  A stopped level
                gives the search fewer estimates than a finished one, so the levels that
                follow it may differ from early_stop=False's: each level's verdict is the
                same, the table (later levels, the limit within tol, the governing criterion,
                ``model_range`` when a seed would have left the model's range after the
                stop) need not be.
    """

    def __init__(self, case, criteria, tp, heading, *, seeds=3, estimator="mpm", tol: float = 0.1,
                 hs_max: float = 4.0, hs_min: float = 0.0, screening: bool = True, t_pose: float | None = None,
                 vessel_heading: float | None = None, executor=None, max_workers: int | None = None,
                 cache=None, progress: bool = True, max_levels: int = 12, fd_dt: float = 0.25,
                 n_omega: int = 120, fd_start: float | None = None, predict: bool = True, neighbours: bool = True,
                 early_stop: bool = True):
        self.base = case
        self.tp = _number_list("tp", tp, unit="s")
        self.heading = _number_list("heading", heading, lo=HEADING_RANGE[0], lo_open=False,
                                    hi=HEADING_RANGE[1], unit="rad (one turn either way: degrees given "
                                    "as radians are out of it)")
        _distinct_directions("heading", self.heading)
        if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
            if seeds < 1:
                raise ValueError(f"seeds = {seeds!r} is out of range: allowed an integer >= 1 or a list of seeds")
            self.seeds = list(range(int(seeds)))
        else:
            given = list(seeds) if isinstance(seeds, (list, tuple, range, np.ndarray)) else None
            if (not given or any(isinstance(s, bool) or not isinstance(s, (int, float, np.integer, np.floating))
                                 or not float(s).is_integer() for s in given)
                    or len(set(map(int, given))) != len(given) or min(given) < 0):
                raise ValueError(f"seeds = {seeds!r}: give a number of seeds >= 1 or a list of distinct "
                                 "non-negative integers")
            self.seeds = [int(s) for s in given]
        self.estimator = check_estimator(estimator)
        self.tol = float(tol)
        if not (self.tol > 0 and math.isfinite(self.tol)):
            raise ValueError(f"tol = {tol!r} is out of range: allowed (0, inf) m")
        self.hs_max = float(hs_max)
        if not (self.hs_max > self.tol and math.isfinite(self.hs_max)):
            raise ValueError(f"hs_max = {hs_max!r} is out of range: allowed (tol = {self.tol:g}, inf) m")
        self.hs_min = float(hs_min)
        if not (0.0 <= self.hs_min < self.hs_max):
            raise ValueError(f"hs_min = {hs_min!r} is out of range: allowed [0, hs_max = {self.hs_max:g}) m")
        self.screening = bool(screening)
        self.t_pose = None if t_pose is None else float(t_pose)
        from ..sweep import check_max_workers
        max_workers = check_max_workers(max_workers)       # refused before any run
        self.executor, self.max_workers, self.progress = executor, max_workers, bool(progress)
        from .criteria import _positive, moves_end
        self.max_levels, self.n_omega = _whole("max_levels", max_levels, 1), _whole("n_omega", n_omega, 2)
        self.fd_dt = _positive("fd_dt", fd_dt)
        self.fd_start = moves_end(case) if fd_start is None else _positive("fd_start", fd_start, allow_zero=True)
        self.cache = None if cache is None else _Cache(cache)
        self._use_args = all(k in case.args for k in ("hs", "tp")) and case.factory
        if vessel_heading is None:
            vessel_heading = 0.0
            for c in case.components:
                if c.type == "dp":
                    vessel_heading = float(case.params()[f"{c.name}.psi_set"])
        self.vessel_heading = float(vessel_heading)
        # counts (what the study cost)
        self.runs = 0                # runs simulated
        self.cached = 0              # runs taken from the cache
        self.sim_seconds = 0.0       # simulated seconds of the runs simulated
        self.wall = {}
        # every case at hs_max is built and checked before any run
        probe = self.case_for(self.hs_max, self.tp[0], self.heading[0], self.seeds[0])
        for tp in self.tp:
            for hd in self.heading:
                self.case_for(self.hs_max, tp, hd, self.seeds[0])
        self.criteria = bind_all(criteria, replace(probe, sea=None))
        if not self.criteria:
            raise ValueError("criteria must hold at least one criterion")
        self.predict = bool(predict)
        self.neighbours = bool(neighbours)
        # early stopping needs an estimator that never falls when a seed's extreme grows
        self.early_stop = bool(early_stop) and monotone(self.estimator, len(self.seeds))
        self.metrics = _Extremes(self.criteria, series=self.predict)

    # -- cases -------------------------------------------------------------------------
    def _sea_heading(self, heading: float) -> float:
        """The sea's heading (from north) of a wave heading relative to the vessel: the vessel's
        heading plus it, brought within one turn (sea.heading's range) when the sum leaves it
        (a ship heading 200 deg in head seas); a sum inside the turn is kept as it is."""
        h = self.vessel_heading + heading
        return math.remainder(h, 2 * math.pi) if abs(h) > 2 * math.pi else h

    def case_for(self, hs: float, tp: float, heading: float, seed: int):
        """The case of one run (hs = 0: calm water, the same case without its sea)."""
        if hs == 0:
            return replace(self.case_for(min(1.0, self.hs_max), tp, heading, seed), sea=None)
        base = self.base
        if self._use_args:
            args = {"hs": hs, "tp": tp}
            if "seed" in base.args:
                args["seed"] = seed
            c = base.with_params(args)
            sea = {"sea.heading": self._sea_heading(heading)}
            if "seed" not in base.args:
                sea["sea.seed"] = seed
            return c.with_params(sea)
        if base.sea is None:
            raise ValueError(f"case {base.name!r} has no sea and no factory arguments hs, tp: the study cannot "
                             "set its sea state")
        return base.with_params({"sea.hs": hs, "sea.tp": tp, "sea.seed": seed,
                                 "sea.heading": self._sea_heading(heading)})

    # -- running -----------------------------------------------------------------------
    def _evaluate(self, jobs, bar=None, metrics=None):
        """Rows (dict: 'x.<criterion>' values, 's.<criterion>' series with ``predict``, or
        'error') for jobs [(hs, tp, heading, seed)]."""
        metrics = self.metrics if metrics is None else metrics
        from ..sweep import run_cases
        rows = [None] * len(jobs)
        cases, keys, todo = [], [], []
        for i, (hs, tp, hd, seed) in enumerate(jobs):
            try:
                case = self.case_for(hs, tp, hd, seed)
            except ValueError as e:
                rows[i] = {"error": f"the case cannot be built: {e}"}
                continue
            key = run_key(case, self.criteria)
            hit = self.cache.get(key) if self.cache else None
            if hit is not None:
                rows[i] = hit
                self.cached += 1
                if bar is not None:
                    bar.update()
                continue
            cases.append(case)
            keys.append(key)
            todo.append(i)

        def store(k, row):
            if bar is not None:
                bar.update()
            stop = range_stop(row.get("error"))
            if row.get("error") is None or stop is not None:     # finished, or stopped at the model's range
                self.runs += 1
                self.sim_seconds += float(cases[k].t_end) if stop is None else stop
                if self.cache:
                    self.cache.put(keys[k], row)

        if cases:
            got = run_cases(cases, metrics, executor=self.executor, max_workers=self.max_workers,
                            progress=False, on_row=store)
            for k, row in zip(todo, got):
                rows[k] = row
        return rows

    def _evaluate_levels(self, levels, bar=None) -> list:
        """Per level (hs, tp, heading): the rows of its seeds, in the seeds' order.  Without
        early stopping, one job a run (:meth:`_evaluate`).  With it, one job a level: its
        seeds in lock step (:func:`_run_level`), stopped once a criterion certainly fails;
        the cache holds each finished run under its key and each stopped one under the key
        + :data:`STOPPED` (its extremes so far, which no other reader takes for a run's), and
        a level is taken from it when every seed's run finished there, when the stopped
        ones with the finished ones certainly fail (the same verdict), or when one seed's
        cached run left the model's range (the level fails; its other seeds are not run:
        :data:`SKIPPED` rows)."""
        n = len(self.seeds)
        if not self.early_stop:
            rows = self._evaluate([(h, tp, hd, s) for h, tp, hd in levels for s in self.seeds], bar)
            return [rows[i * n:(i + 1) * n] for i in range(len(levels))]
        from ..sweep import run_cases
        out = [None] * len(levels)
        bundles, todo = [], []
        for i, (h, tp, hd) in enumerate(levels):
            try:
                cases = [self.case_for(h, tp, hd, s) for s in self.seeds]
            except ValueError as e:
                out[i] = [{"error": f"the case cannot be built: {e}"}] * n
                continue
            keys = [run_key(c, self.criteria) for c in cases]
            full = [self.cache.get(k) if self.cache else None for k in keys]
            rows = [f if f is not None else (self.cache.get(k + STOPPED) if self.cache else None)
                    for f, k in zip(full, keys)]
            # a run past the model's range (an error row: only those are cached) decides the
            # level whatever its other seeds do, run or not (a run cached by a study without
            # early stopping or by the brute force, its other seeds not run)
            past_range = any(f is not None and range_stop(f.get("error")) is not None for f in full)
            done = past_range or all(f is not None for f in full) or (all(r is not None for r in rows) and (
                any(r.get("error") is not None for r in rows) or _certain_fail(rows, self.criteria, self.estimator)))
            if done:
                out[i] = [r if r is not None else dict(SKIPPED) for r in rows]
                self.cached += sum(r is not None for r in rows)
                if bar is not None:
                    bar.update(n)
                continue
            known = [None if f is None else {k: v for k, v in f.items() if k.startswith("x.")} for f in full]
            bundles.append(_Level([None if f is not None else c for f, c in zip(full, cases)], known, self.criteria,
                                  self.estimator))
            todo.append((i, keys, cases, full))

        def seed_rows(got):                  # a level's job that failed as a whole: its error for every seed
            return got.get("seeds") or [{"error": got.get("error") or "the level's runs returned nothing"}] * n

        def store(j, got):
            i, keys, cases, full = todo[j]
            seeds = seed_rows(got)
            for row, key, case, known in zip(seeds, keys, cases, full):
                if known is not None:
                    continue
                if bar is not None:
                    bar.update()
                stop = range_stop(row.get("error"))
                if row.get("stopped") is not None:
                    self.runs += 1
                    self.sim_seconds += float(row["stopped"])
                    if self.cache:
                        self.cache.put(key + STOPPED, row)
                elif row.get("error") is None or stop is not None:
                    self.runs += 1
                    self.sim_seconds += float(case.t_end) if stop is None else stop
                    if self.cache:
                        self.cache.put(key, row)

        if bundles:
            got = run_cases(bundles, self.metrics, executor=self.executor, max_workers=self.max_workers,
                            progress=False, on_row=store, runner=_run_level)
            for (i, _, _, full), g in zip(todo, got):
                out[i] = [f if f is not None else r for f, r in zip(full, seed_rows(g))]
        return out

    def calm(self):
        """The calm-water run (the same case without waves): its Results."""
        from ..simulator import Simulator
        if getattr(self, "_calm", None) is None:
            case = self.case_for(0.0, self.tp[0], self.heading[0], self.seeds[0])
            sim = Simulator(case)
            res = sim.run()
            self.runs += 1
            self.sim_seconds += float(case.t_end)
            self._calm = res
            self._calm_end = (case, sim.t, sim.state.copy())
        return self._calm

    def screen(self) -> dict:
        """The frequency-domain estimates: {(tp, heading): {criterion: limiting Hs}}."""
        from ..waves import jonswap, spreading as _spreading
        from .linear import Linearisation, rice_mpm
        t = time.perf_counter()
        calm = self.calm()
        wave = self.case_for(min(1.0, self.hs_max), self.tp[0], self.heading[0], self.seeds[0])
        lin = Linearisation(wave, self.t_pose, pose=_calm_pose(self._calm_end, wave, self.t_pose))
        self.sim_seconds += lin.simulated
        self.linearisation = lin
        sea = wave.sea
        gamma = sea.gamma
        bands = {tp: self.case_for(1.0, tp, self.heading[0], self.seeds[0]).sea.band for tp in self.tp}
        lo = min(b[0] for b in bands.values())
        hi = max(b[1] for b in bands.values())
        t_end = float(wave.t_end)
        times = np.arange(self.fd_dt, t_end + 1e-9, self.fd_dt)
        omegas = lin.omega_grid((lo, hi), self.n_omega, t_window=t_end)
        trap = np.zeros_like(omegas)
        dw = np.diff(omegas)
        trap[:-1] += dw / 2
        trap[1:] += dw / 2
        weights = {}
        for tp, (b0, b1) in bands.items():
            S = np.asarray(jonswap(omegas, 1.0, tp, gamma))
            weights[tp] = np.where((omegas >= b0 - 1e-12) & (omegas <= b1 + 1e-12), S, 0.0) * trap
        groups = [(c, g, two) for c in self.criteria for g, two in c.fd_parts()]
        margins = {c.name: c.calm_margins(calm) for c in self.criteria}
        if sea.spreading is None:
            dirs = [(0.0, 1.0)]
        else:
            param = sea.s if sea.spreading == "cos2s" else sea.n
            param = (5.0 if sea.spreading == "cos2s" else 2.0) if param is None else param
            half = math.pi if sea.spreading == "cos2s" else math.pi / 2
            nd = sea.nd or 15
            th = np.linspace(-half, half, nd + 2)[1:-1]
            D = np.asarray(_spreading(sea.spreading, th, param, 0.0))
            dirs = list(zip(th, D / D.sum()))
        out = {}
        for hd in self.heading:
            sig2 = {tp: [np.zeros(times.size) for _ in groups] for tp in self.tp}
            sv2 = {tp: [np.zeros(times.size) for _ in groups] for tp in self.tp}
            for dth, wd in dirs:
                resp = lin.responses([g for _, g, _ in groups], self.vessel_heading + hd + dth, omegas, times)
                for gi, (G2, V2) in enumerate(resp):
                    aG = G2.sum(axis=1)                          # (nt, nw): a group's channels in quadrature
                    aV = V2.sum(axis=1)
                    for tp in self.tp:
                        sig2[tp][gi] += wd * (aG @ weights[tp])
                        sv2[tp][gi] += wd * (aV @ weights[tp])
            for tp in self.tp:
                est = {}
                for gi, (c, g, two) in enumerate(groups):
                    w0, w1 = c.window or (0.0, t_end)
                    start = self.fd_start if self.fd_start <= w0 else 0.0
                    m = (times >= w0 - start) & (times <= w1 - start)
                    if not m.any():
                        m = np.abs(times - w1) == np.abs(times - w1).min()
                    x1 = rice_mpm(np.sqrt(sig2[tp][gi][m]), np.sqrt(sv2[tp][gi][m]), self.fd_dt, 2 if two else 1)
                    k = [cc for cc, _, _ in groups[:gi + 1]].count(c) - 1
                    mg = margins[c.name][k]
                    h = 0.0 if mg < 0 else (mg / x1 if x1 > 0 else math.inf)
                    est[c.name] = min(est.get(c.name, math.inf), h)
                out[(tp, hd)] = est
        self.wall["screening"] = time.perf_counter() - t
        return out

    # -- the neighbours' starts -----------------------------------------------------------
    def _cells(self) -> list:
        return [(tp, hd) for tp in self.tp for hd in self.heading]

    def _adjacent(self) -> dict:
        """{cell: its neighbours}: the next Tp above and below (by value) at the same heading,
        and the next heading either way at the same Tp (round the circle when the headings
        go round it: the gap from the last to the first no wider than the widest step)."""
        tps = sorted(self.tp)
        way = sorted(self.heading, key=lambda h: h % (2 * math.pi))
        ang = [h % (2 * math.pi) for h in way]
        steps = [b - a for a, b in zip(ang, ang[1:])]
        ring = len(way) > 2 and (2 * math.pi - ang[-1] + ang[0]) <= max(steps) + 1e-9
        out = {}
        for i, tp in enumerate(tps):
            for j, hd in enumerate(way):
                nb = [(tps[k], hd) for k in (i - 1, i + 1) if 0 <= k < len(tps)]
                for k in (j - 1, j + 1):
                    if 0 <= k < len(way):
                        nb.append((tp, way[k]))
                    elif ring:
                        nb.append((tp, way[k % len(way)]))
                out[(tp, hd)] = list(dict.fromkeys(n for n in nb if n != (tp, hd)))
        return out

    def waves(self) -> tuple[dict, dict]:
        """({cell: wave}, {cell: its neighbours of earlier waves}).  Wave 0: every other Tp and
        every other heading (by value; the first of each), searched from the screening; wave
        k + 1: the cells next to a cell of wave k, each started from its neighbours of earlier
        waves once those are done (:meth:`_neighbours_start`)."""
        adj = self._adjacent()
        tps = sorted(self.tp)
        way = sorted(self.heading, key=lambda h: h % (2 * math.pi))
        wave = {(tp, hd): 0 for i, tp in enumerate(tps) for j, hd in enumerate(way) if i % 2 == 0 and j % 2 == 0}
        k = 0
        while len(wave) < len(adj):
            nxt = [c for c in self._cells() if c not in wave and any(wave.get(n) == k for n in adj[c])]
            k += 1
            for c in nxt:
                wave[c] = k
        before = {c: [n for n in adj[c] if wave[n] < wave[c]] for c in adj}
        return wave, before

    def _neighbours_start(self, cell, earlier) -> float | None:
        """The first level of a cell from its finished neighbours of earlier waves: the
        largest of the middles of their brackets [hs_limit, hs_fail) (hs_max for one above
        hs_max), or None (the screening's start, hs_min here) when there is none or any of
        them has limit 0 (below hs_min or failing in calm water: this cell may be too, and a
        level at hs_min is the cheapest check) or failed."""
        mids = []
        for n in earlier:
            s = self.searches[n]
            if s.status is None or s.status.startswith("failed") or s.status == "not converged":
                return None
            if s.hi is None:
                mids.append(s.lo)                      # above hs_max
            elif s.lo <= 0.0:
                return None
            else:
                mids.append(0.5 * (s.lo + s.hi))
        return max(mids) if mids else None

    def run(self):
        """Search every cell; returns the Dataset (see :meth:`dataset`)."""
        t_start = time.perf_counter()
        calm = self.calm()
        m = _Extremes(self.criteria, series=self.predict)(calm)
        calm_values = {c.name: m[f"x.{c.name}"] for c in self.criteria}
        calm_series = {c.name: m.get(f"s.{c.name}") for c in self.criteria} if self.predict else None
        fd = self.screen() if self.screening else {}
        self.fd = fd
        wave, before = self.waves() if self.neighbours else ({cell: 0 for cell in self._cells()}, {})
        self.wave = wave
        self.start = {}

        def open_cell(cell):
            start = self._neighbours_start(cell, before.get(cell, ()))
            self.start[cell] = start
            return CellSearch(self.criteria, calm_values, fd.get(cell), self.tol, self.hs_max, self.estimator,
                              self.max_levels, self.hs_min, calm_series, start=start)

        self.searches = {}
        bar = None
        if self.progress:
            try:
                from tqdm.auto import tqdm
                bar = tqdm(total=0, desc=f"operability {self.base.name}", unit="run", leave=False)
            except ImportError:
                bar = None
        try:
            while True:
                plan = {cell: s.propose() for cell, s in self.searches.items() if not s.done}
                opened = True
                while opened:                    # a cell opens once its earlier waves' neighbours are done
                    opened = False
                    for cell in self._cells():
                        if cell not in self.searches and all(n in self.searches and self.searches[n].done
                                                             for n in before.get(cell, ())):
                            self.searches[cell] = open_cell(cell)
                            plan[cell] = self.searches[cell].propose()
                            opened = True
                plan = {cell: hs for cell, hs in plan.items() if hs}
                if not plan:
                    break
                jobs = [(h, tp, hd, seed) for (tp, hd), hs in plan.items() for h in hs for seed in self.seeds]
                if bar is not None:
                    bar.total += len(jobs)
                    bar.refresh()
                levels = [(h, tp, hd) for (tp, hd), hs in plan.items() for h in hs]
                per_level = iter(self._evaluate_levels(levels, bar))
                for cell, hs in plan.items():
                    got, series, reason, out, stopped = {}, {}, None, {}, {}
                    for h in hs:
                        ext = {c.name: [] for c in self.criteria}
                        ser = {c.name: [] for c in self.criteria}
                        level_rows = next(per_level)
                        for row in level_rows:
                            if row.get("skipped"):          # not run: another seed left the model's range
                                continue
                            if row.get("stopped") is not None:          # stopped early: the level fails
                                # the criteria that fail under this study's estimator (a cached
                                # row's own list may come from another estimator or other seeds)
                                stopped[h] = (_certain_fail(level_rows, self.criteria, self.estimator)
                                              or list(row.get("failing") or []))
                                for c in self.criteria:
                                    ext[c.name].append(row.get(f"x.{c.name}", math.nan))
                                    ser[c.name].append(None)
                                continue
                            if range_stop(row.get("error")) is not None:
                                out.setdefault(h, row["error"])     # the level fails: not operable
                                continue
                            if row.get("error") is not None:
                                reason = reason or f"Hs {h:g} m: {row['error']}"
                                continue
                            for c in self.criteria:
                                ext[c.name].append(row[f"x.{c.name}"])
                                ser[c.name].append(row.get(f"s.{c.name}"))    # None: a format-1 cached row
                        got[h], series[h] = ext, ser
                    if reason:
                        self.searches[cell].fail(reason)
                    else:
                        self.searches[cell].record(got, series if self.predict else None, out,
                                                   {h: f for h, f in stopped.items() if h not in out})
        finally:
            if bar is not None:
                bar.close()
        self.wall["total"] = time.perf_counter() - t_start
        return self.dataset()

    # -- the table ---------------------------------------------------------------------
    def dataset(self):
        """The table as an xarray Dataset (dims tp, heading; criterion, seed, level)."""
        import xarray as xr
        from .. import __version__
        nt, nh, nc, ns = len(self.tp), len(self.heading), len(self.criteria), len(self.seeds)
        names = [c.name for c in self.criteria]
        nl = max(len(s.order) for s in self.searches.values())
        hs = np.full((nt, nh), np.nan)
        hf = np.full((nt, nh), np.nan)
        gov = np.full((nt, nh), "", dtype=object)
        status = np.full((nt, nh), "", dtype=object)
        lim = np.full((nt, nh, nc), np.nan)
        brk = np.zeros((nt, nh, nc), dtype=bool)
        fdl = np.full((nt, nh, nc), np.nan)
        ext = np.full((nt, nh, nc, ns), np.nan)
        est = np.full((nt, nh, nc), np.nan)
        spr = np.full((nt, nh, nc), np.nan)
        lev = np.full((nt, nh, nl), np.nan)
        passed = np.full((nt, nh, nl), -1, dtype=np.int8)
        nlev = np.zeros((nt, nh), dtype=np.int32)
        perr = np.full((nt, nh), np.nan)
        start = np.full((nt, nh), np.nan)
        wave = np.zeros((nt, nh), dtype=np.int32)
        nstop = np.zeros((nt, nh), dtype=np.int32)
        mrange = np.full((nt, nh), "", dtype=object)
        for i, tp in enumerate(self.tp):
            for j, hd in enumerate(self.heading):
                s = self.searches[(tp, hd)]
                hs[i, j] = s.hs_limit
                hf[i, j] = np.nan if s.hi is None or s.status.startswith("failed") else s.hi
                gov[i, j] = s.governing
                status[i, j] = s.final_status
                if s.model_range:
                    h0 = min(s.model_range)
                    mrange[i, j] = f"Hs {h0:g} m: {s.model_range[h0]}"
                nlev[i, j] = len(s.order) - 1
                start[i, j] = np.nan if s.start is None else s.start
                nstop[i, j] = sum(1 for lv in s.levels.values() if lv.get("stopped"))
                wave[i, j] = getattr(self, "wave", {}).get((tp, hd), 0)
                errs = [e["error_hs"] for e in s.errors if e.get("governing")]
                perr[i, j] = max(errs) if errs else np.nan
                for k, h in enumerate(s.order):
                    lev[i, j, k] = h
                    passed[i, j, k] = int(s.levels[h]["passed"])
                for k, c in enumerate(self.criteria):
                    x, b = s.crossing(c.name)
                    lim[i, j, k], brk[i, j, k] = x, b
                    fdl[i, j, k] = self.fd.get((tp, hd), {}).get(c.name, np.nan) if self.fd else np.nan
                    if not math.isnan(s.hs_limit):
                        lv = s.levels[s.hs_limit]
                        e = lv["extremes"][c.name]
                        ext[i, j, k, :] = e if len(e) == ns else e[0]
                        est[i, j, k], spr[i, j, k] = lv["estimate"][c.name]
        dims2 = ("tp", "heading")
        ds = xr.Dataset(
            {"hs_limit": (dims2, hs, {"units": "m", "long_name": "limiting significant wave height",
                                      "description": "the largest Hs evaluated at which every criterion held "
                                                     "(the limit lies in [hs_limit, hs_fail)); NaN where the cell "
                                                     "failed"}),
             "hs_fail": (dims2, hf, {"units": "m", "description": "the smallest Hs evaluated at which a criterion "
                                                                  "failed (NaN: none up to hs_max)"}),
             "governing": (dims2, gov.astype(str), {"units": "", "description": "the criterion failing at hs_fail "
                                                                               "('' when none failed)"}),
             "status": (dims2, status.astype(str), {"units": ""}),
             "model_range": (dims2, mrange.astype(str), {"units": "", "description": "the lowest level at which a "
                                                                                  "run left the model's range (roll or "
                                                                                  "pitch past vessel.angle_limit; the "
                                                                                  "level fails, governing "
                                                                                  f"'{MODEL_RANGE}'), with its message; "
                                                                                  "'' when none did"}),
             "n_levels": (dims2, nlev, {"units": "", "description": "wave levels evaluated (each with every seed)"}),
             "start": (dims2, start, {"units": "m", "description": "the first wave level taken from the cell's "
                                                                "finished neighbours (the largest middle of their "
                                                                "brackets); NaN: the screening's start"}),
             "wave": (dims2, wave, {"units": "", "description": "the wave in which the cell was searched (0: from "
                                                               "the screening; k: after its neighbours of waves < k)"}),
             "n_stopped": (dims2, nstop, {"units": "", "description": "wave levels stopped early (their seeds in lock "
                                                                   "step, once a criterion certainly failed)"}),
             "prediction_error": (dims2, perr, {"units": "m", "description": "the series predictor's largest error "
                                                                            "against a level it predicted, as Hs (of "
                                                                            "the criterion predicted to govern); NaN: "
                                                                            "no prediction made"}),
             "fd_limit": (dims2 + ("criterion",), fdl, {"units": "m", "description": "frequency-domain estimate of "
                                                                                  "each criterion's limiting Hs (the linearised "
                                                                                  "model's: where the search starts, not a limit; "
                                                                                  "for a criterion with linear=False, and for DP "
                                                                                  "drift, it can be far off either way)"}),
             "limit_bracketed": (dims2 + ("criterion",), brk.astype(np.int8),
                                 {"units": "", "description": "1: limit_<criterion> interpolated between evaluated "
                                                              "levels; 0: extrapolated (or the screening estimate)"}),
             "extreme": (dims2 + ("criterion", "seed"), ext, {"units": "criterion_unit",
                                                              "description": "each seed's extreme at hs_limit"}),
             "estimate": (dims2 + ("criterion",), est, {"units": "criterion_unit",
                                                        "description": f"estimator ({estimator_name(self.estimator)}) "
                                                                       "of the extreme at hs_limit"}),
             "spread": (dims2 + ("criterion",), spr, {"units": "criterion_unit",
                                                      "description": "standard error of the estimator"}),
             "levels": (dims2 + ("level",), lev, {"units": "m", "description": "Hs levels in the order evaluated "
                                                                             "(0: calm water), NaN padded"}),
             "passed": (dims2 + ("level",), passed, {"units": "", "description": "1 passed, 0 failed, -1 padding"}),
             },
            coords={"tp": ("tp", np.array(self.tp), {"units": "s", "long_name": "peak period"}),
                    "heading": ("heading", np.array(self.heading), {"units": "rad", "convention": HEADING_CONVENTION}),
                    "criterion": ("criterion", np.array(names, dtype=str)),
                    "seed": ("seed", np.array(self.seeds)),
                    "level": ("level", np.arange(nl)),
                    "criterion_limit": ("criterion", np.array([c.limit for c in self.criteria])),
                    "criterion_unit": ("criterion", np.array([c.unit for c in self.criteria], dtype=str)),
                    "criterion_sense": ("criterion", np.array([c.sense for c in self.criteria], dtype=str)),
                    "criterion_linear": ("criterion", np.array([int(c.linear) for c in self.criteria], dtype=np.int8)),
                    "criterion_window": ("criterion", np.array([json.dumps(c.window) for c in self.criteria],
                                                               dtype=str))})
        for k, c in enumerate(self.criteria):
            ds[f"limit_{c.name}"] = (dims2, lim[:, :, k], {"units": "m", "description": f"{c.describe()}; source: "
                                                                                       f"{c.source}"})
        ds.attrs.update({
            "title": f"osom operability: limiting Hs of {self.base.name}",
            "case": self.base.name, "factory_args": json.dumps(_jsonable(self.base.args), sort_keys=True),
            "overrides": json.dumps(_jsonable(self.base.overrides), sort_keys=True, default=repr),
            "t_end": float(self.base.t_end), "estimator": estimator_name(self.estimator), "tol": self.tol,
            "hs_max": self.hs_max, "hs_min": self.hs_min, "seeds": json.dumps(self.seeds), "heading_convention": HEADING_CONVENTION,
            "vessel_heading": self.vessel_heading, "screening": int(self.screening),
            "neighbours": int(self.neighbours),
            "t_pose": float(self.t_pose if self.t_pose is not None else self.base.t_end),
            "criteria": json.dumps([c.describe() for c in self.criteria]),
            "runs": self.runs, "runs_cached": self.cached, "simulated_seconds": self.sim_seconds,
            "wall_time_s": float(self.wall.get("total", math.nan)),
            "wall_time_screening_s": float(self.wall.get("screening", math.nan)),
            "osom_version": __version__, "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "units_hs_limit": "m", "units_tp": "s", "units_heading": "rad"})
        return ds

    # -- brute force -------------------------------------------------------------------
    def brute_force(self, hs_grid):
        """Every cell at every Hs of ``hs_grid`` with every seed, all in the time domain.

        A level at which a run stopped at the model's range (:func:`range_stop`) fails, as
        in the search; any other failed run leaves its cell's limit NaN.

        Returns a Dataset: ``passed`` (tp, heading, hs), ``estimate`` (tp, heading, hs,
        criterion), ``hs_limit`` (the largest grid level up to which every level passed; 0
        when the first fails) and ``non_monotone`` (a pass above a fail); attrs ``runs`` and
        ``simulated_seconds`` (the runs simulated here) and ``simulated_seconds_all_runs``
        (every run of the grid, cached ones too: a run stopped at the model's range counts
        its seconds up to there, as the search's do)."""
        import xarray as xr
        from .stats import estimate
        t = time.perf_counter()
        grid = sorted(_number_list("hs_grid", hs_grid, unit="m"))
        runs0, sim0 = self.runs, self.sim_seconds
        jobs = [(h, tp, hd, s) for tp in self.tp for hd in self.heading for h in grid for s in self.seeds]
        rows = self._evaluate(jobs, metrics=_Extremes(self.criteria))          # extremes only: no series
        t_run = float(self.base.t_end)
        whole = sum((range_stop(r.get("error")) if r.get("error") is not None else t_run) or 0.0 for r in rows)
        nt, nh, ng, nc = len(self.tp), len(self.heading), len(grid), len(self.criteria)
        passed = np.full((nt, nh, ng), -1, dtype=np.int8)
        estm = np.full((nt, nh, ng, nc), np.nan)
        lim = np.full((nt, nh), np.nan)
        nonmono = np.zeros((nt, nh), dtype=np.int8)
        k = 0
        for i in range(nt):
            for j in range(nh):
                ok = True
                for g in range(ng):
                    vals = {c.name: [] for c in self.criteria}
                    err = out_of_range = False
                    for _ in self.seeds:
                        row = rows[k]
                        k += 1
                        if range_stop(row.get("error")) is not None:
                            out_of_range = True       # the level fails, as in the search
                            continue
                        if row.get("error") is not None:
                            err = True
                            continue
                        for c in self.criteria:
                            vals[c.name].append(row[f"x.{c.name}"])
                    if err:
                        ok = False
                        continue
                    p = not out_of_range
                    for ci, c in enumerate(self.criteria):
                        if not vals[c.name]:
                            continue
                        v, _ = estimate(vals[c.name], self.estimator, c.sense)
                        estm[i, j, g, ci] = v
                        p = p and c.holds(v)
                    passed[i, j, g] = int(p)
                if ok:
                    first_fail = next((g for g in range(ng) if passed[i, j, g] == 0), None)
                    lim[i, j] = grid[-1] if first_fail is None else (0.0 if first_fail == 0 else grid[first_fail - 1])
                    if first_fail is not None and (passed[i, j, first_fail:] == 1).any():
                        nonmono[i, j] = 1
        return xr.Dataset(
            {"passed": (("tp", "heading", "hs"), passed, {"units": ""}),
             "estimate": (("tp", "heading", "hs", "criterion"), estm, {"units": "criterion_unit"}),
             "hs_limit": (("tp", "heading"), lim, {"units": "m", "description": "largest grid Hs up to which every "
                                                                              "level passed (0: the first failed)"}),
             "non_monotone": (("tp", "heading"), nonmono, {"units": ""})},
            coords={"tp": np.array(self.tp), "heading": np.array(self.heading), "hs": np.array(grid),
                    "criterion": np.array([c.name for c in self.criteria], dtype=str)},
            attrs={"runs": self.runs - runs0, "simulated_seconds": self.sim_seconds - sim0,
                   "simulated_seconds_all_runs": whole,
                   "wall_time_s": time.perf_counter() - t, "estimator": estimator_name(self.estimator)})


def limiting_hs(case, criteria, tp, heading, **kw):
    """:class:`Study` (``case, criteria, tp, heading`` and its keyword arguments) run:
    the limiting-Hs Dataset.  The Study itself (its run counts) is ``ds.attrs``' source."""
    return Study(case, criteria, tp, heading, **kw).run()


def to_netcdf(ds, path) -> Path:
    """Write the Dataset to a netCDF file atomically (a temporary file renamed into place,
    so an interrupted write leaves the old file or none, never a torn one)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine=netcdf_engine()))
