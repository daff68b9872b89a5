"""The Simulator: a compiled case with its state, and the Results of a run."""
from __future__ import annotations

import math
import numbers
import os
import time as _time
from collections.abc import Mapping

import numpy as np

from . import _core
from . import provenance as _provenance
from .model import Case, _input_value, _real
from .params import ParamTypeError, _check_bool
from .results import Results

__all__ = ["Simulator", "SolverError"]


class SolverError(RuntimeError):
    """The integrator failed.  ``t`` is where, ``results`` holds what was computed before.

    The message says why, with what the solver knew: its step size, its error-test and
    Newton failures, the states with the largest weighted local errors (above 1 fails the
    error test; for 'mri' the fast states that change most in one step against their
    tolerance) and the likely cause.  Every run ends: besides a failure of the solver it
    stops when

    * it takes ``solver.max_steps`` steps between two stops of the run (an output row, a
      VTF frame, an input breakpoint) without reaching the next (CVODE's steps over every call between them;
      the same for 'euler', 'rk4' and the slow steps of 'mri'; the inner steps of 'mri' per
      slow stage): the message names ``solver.max_steps``;
    * it makes no progress: 1000 consecutive steps advance the time by less than
      1000 x max(1e-12 s, 16 eps |t|) (a mean step below 1e-12 s, or below 16 rounding
      units of t: the step size has collapsed).  The project's runs advance at least
      7.7e-3 s in any 1000 steps (measured over the test suite), so it never trips on them;
    * a fixed step (``solver.h`` of 'euler'/'rk4', ``solver.h_slow`` of 'mri') is lost in
      the rounding of t (t + h - t more than 1 % away from h: at t = 1e7 s a step of
      1e-10 s does not move t);
    * a state leaves the range its model holds: the vessel's (or crane vessel's) roll or
      pitch passes ``vessel.angle_limit`` (default 30 deg, the small-angle model's range).
      The run stops at the end of the (slow) step that passes it, and a run that would
      start outside it does not start;
    * with ``solver.h_min`` set, the step must fall below it: the message names it;
    * a recorded row holds a value that is not finite (a state or signal the model cannot
      compute there, NaN or inf): the message names the first such column and its time;
      the row is kept, so that NaN or inf never comes back as if it were a result.

    The Simulator is left at the last completed step (time and state together), so a
    following ``run`` continues from there.

    It pickles with both (and any other attribute set on it), so it crosses process
    pools and Dask workers to the caller intact."""

    def __init__(self, message: str, t: float = math.nan, results: Results | None = None):
        super().__init__(message)
        self.t = t
        self.results = results

    def __reduce__(self):
        # BaseException's default calls the class with self.args (the message) alone
        return type(self), (self.args[0] if self.args else "", self.t, self.results), dict(self.__dict__)


class Simulator:
    """Compile a :class:`osom.Case` and integrate it.

    >>> sim = Simulator(osom.cases.single_cylinder())
    >>> res = sim.run(30.0, dt_out=0.01)

    One call at a time: while a call that reads or changes its time, state, inputs or
    solver is under way (``run``, ``step``, ``rhs``, ``state``, ... , and pickling), any
    other such call, from any thread, raises ``RuntimeError`` at once (``running`` tells).
    The names, units and the Jacobian pattern can be read at any time.  Use one Simulator
    per thread to run in parallel.
    """

    def __init__(self, case: Case):
        if not isinstance(case, Case):
            raise TypeError(f"Simulator needs an osom.Case, got {type(case).__name__}")
        if getattr(self, "_core", None) is not None and self._core.running:
            raise RuntimeError("Simulator is already running: it cannot be built again until the call returns")
        self.case = case
        self._core = _core.Simulator(*case.to_core())
        case.solver.apply(self._core)

    # -- state --------------------------------------------------------------------
    @property
    def running(self) -> bool:
        """True while a call on this Simulator (run, step, rhs, ...) is under way, in any thread."""
        return self._core.running

    @property
    def t(self) -> float:
        """The simulator's time (s)."""
        return self._core.t

    @property
    def state(self) -> np.ndarray:
        """A copy of the state vector at :attr:`t`, in the order of :attr:`state_names`
        (SI units, :attr:`state_units`); :meth:`set_state` changes it."""
        return self._core.state

    @property
    def state_names(self) -> tuple:
        """The states' dotted names (``"cylinder.x"``, ``"supply.p"``, ...), in state-vector order."""
        return self._core.state_names

    @property
    def state_units(self) -> tuple:
        """The states' SI units (``"m"``, ``"Pa"``, ...), in the order of :attr:`state_names`."""
        return self._core.state_units

    @property
    def signal_names(self) -> tuple:
        """The recorded signals' dotted names (the columns of a run's :class:`osom.Results`
        besides the states), in the order :meth:`signals` computes them."""
        return self._core.signal_names

    def describe_columns(self):
        """Every column a run records (the states, then the signals: the names of
        :class:`osom.Results`, ``Results.names``) as a pandas DataFrame, one row each:
        ``name`` (``component.name``, or ``node.name`` for a hydraulic node's ``p``,
        ``v_comp``, ``e_comp``, ``beta``, ``volume``), ``kind`` (``"state"`` or
        ``"signal"``), ``unit`` (as recorded: a controller's ``[link]`` resolved),
        ``doc`` (the C name table's one line: ``osom.component_types()``), ``component``
        and ``type`` (the component's type, or ``"node"``).  What ``osom params CASE
        --columns`` prints."""
        import pandas as pd
        types = _core.component_types()
        node = _core.node_variables()
        tables = {n.name: ("node", node) for n in self.case.nodes if not n.tank}
        tables.update({c.name: (c.type, types[c.type]) for c in self.case.components})
        rows = []
        for kind, names, units in (("state", self.state_names, self.state_units),
                                   ("signal", self.signal_names, self._core.signal_units)):
            for name, unit in zip(names, units):
                head, _, local = name.partition(".")
                ctype, table = tables[head]
                doc = next(d for n, _u, _s, d in table["states" if kind == "state" else "signals"] if n == local)
                rows.append({"name": name, "kind": kind, "unit": unit, "doc": doc, "component": head, "type": ctype})
        return pd.DataFrame(rows, columns=["name", "kind", "unit", "doc", "component", "type"])

    @property
    def input_names(self) -> tuple:
        """The external inputs :meth:`set_input` and :meth:`get_input` take (``"valve.u"``, ...)."""
        return self._core.input_names

    @property
    def input_units(self) -> tuple:
        """Each input's SI unit, in :attr:`input_names`' order (a controller's reference
        offset in the unit of the output it controls)."""
        return self._core.input_units

    @property
    def input_ranges(self) -> tuple:
        """Each input's allowed range ``(lo, hi)`` in :attr:`input_names`' order, or None
        where any finite value is allowed; :meth:`set_input` refuses values outside it."""
        return self._core.input_ranges

    @property
    def slow_states(self) -> tuple:
        """Names of the slow states: the vessel's and the DP's, the slow part of solver 'mri'."""
        return self._core.slow_states

    def set_state(self, y, t: float | None = None) -> None:
        """Set the state vector (and optionally the time); restarts the solver."""
        self._core.set_state(self.t if t is None else _real("t", t), _state_arg(y))

    def set_input(self, name: str, value: float) -> None:
        """Set an external input, e.g. ``"valve.u"`` or ``"cylinder.f_ext"`` (SI units; the
        names are :attr:`input_names`); ValueError for an unknown name, a value out of its
        :attr:`input_ranges`, or one that is not a number (a text; a bool but for a 0/1 input
        such as ``valve.hold``)."""
        core = self._core
        core.set_input(name, _input_value(core.input_names, core.input_ranges, name, value))

    def get_input(self, name: str) -> float:
        """The current value of external input ``name`` (SI units); ValueError naming the
        inputs if there is no such input."""
        return self._core.get_input(name)

    def rhs(self, t: float, y) -> np.ndarray:
        """The compiled right-hand side dy/dt = f(t, y), for other integrators."""
        return self._core.rhs(_real("t", t), _state_arg(y))

    def signals(self, t: float, y) -> dict:
        """Recorded signals at (t, y), by name."""
        v = self._core.signals(_real("t", t), _state_arg(y))
        return dict(zip(self._core.signal_names, v))

    def poses(self, t: float | None = None, y=None) -> dict:
        """World poses of the rigid bodies (hull, crane links, payload) at (t, y), default now.

        Returns ``{"vessel.hull": (R, r), ...}``: R (3x3) maps body axes to the NED frame
        {n}, r (3) is the body origin in {n} (hull: o_b; column: slew bearing; boom and
        jib: their joints; payload: its centre)."""
        t = self.t if t is None else _real("t", t)
        y = self.state if y is None else _state_arg(y)
        names, P = self._core.poses(t, y)
        return {n: (P[i, :9].reshape(3, 3).copy(), P[i, 9:].copy()) for i, n in enumerate(names)}

    def initial_state(self) -> np.ndarray:
        """The case's initial state vector (as built, before any run or :meth:`set_state`)."""
        return self._core.initial_state()

    def stats(self) -> dict:
        """The solver's counters, summed over every run and step of this Simulator: ``steps``,
        ``rhs_evals``, ``jac_evals``, ``err_test_fails`` and ``nonlin_fails``."""
        return self._core.stats()

    def jacobian(self, t: float | None = None, y=None, *, local_dq: bool = False) -> np.ndarray:
        """The Jacobian d(dy/dt)/dy over the dynamic states at (t, y), default now.

        Rows and columns follow ``jacobian_pattern()["states"]`` (the bookkeeping integrals
        are left out).  It is assembled by the chain rule, as ``solver.jacobian =
        'analytic'`` uses it: each component's partial derivatives (closed-form where its
        type has them; with ``local_dq`` or without them, forward differences of that
        component alone) carried through the links and the nodes' pressure law.  Its
        eigenvalues are the linearised system's modes (hydraulic natural frequencies,
        vessel periods)."""
        t = self.t if t is None else _real("t", t)
        y = self.state if y is None else _state_arg(y)
        return self._core.jacobian(t, y, _check_bool("local_dq", local_dq))

    def modes(self, t: float | None = None, y=None, *, f_min: float = 0.0, f_max: float = math.inf,
              top: int = 3) -> list[dict]:
        """The oscillatory modes of the system linearised at (t, y), default now.

        The eigenvalues lambda of ``jacobian(t, y)`` with Im(lambda) > 0 (one of each conjugate
        pair) and a frequency in [f_min, f_max] Hz, lowest first.  A pair with Im(lambda) below
        1e-5 |lambda| is left out: it is a real double eigenvalue (the DP's critically damped
        reference model) split by rounding, not an oscillation.  Each mode is a dict: ``f_hz``
        and ``omega`` (Im lambda, rad/s), ``period_s``, ``zeta`` (the damping ratio
        -Re lambda / |lambda|; negative for a growing mode), ``eigenvalue``, and ``states``: up
        to `top` states that carry it, with their share of the eigenvector measured in the
        states' typical magnitudes (1 for the largest; states with no share left out)."""
        f_min, f_max = _real("f_min", f_min), _real("f_max", f_max)
        if not (0.0 <= f_min < f_max):
            raise ValueError(f"f_min = {f_min!r}, f_max = {f_max!r} Hz are out of range: allowed 0 <= f_min < f_max "
                             "(f_max may be inf)")
        if isinstance(top, bool) or not isinstance(top, numbers.Integral) or top < 1:
            raise ValueError(f"top = {top!r} is out of range: allowed a whole number >= 1 (states shown per mode)")
        idx = np.asarray(self._core.jacobian_pattern()["states"])
        names = self.state_names
        scale = self._core.state_scale()[idx]
        J = self.jacobian(t, y) * scale[None, :] / scale[:, None]
        lam, vec = np.linalg.eig(J)
        out = []
        for i in np.argsort(lam.imag):
            f = lam[i].imag / (2 * math.pi)
            if lam[i].imag <= 1e-5 * abs(lam[i]) or not f_min <= f <= f_max:
                continue
            v = np.abs(vec[:, i])
            k = [j for j in np.argsort(v)[::-1][:top] if v[j] > 0.0]
            out.append({"f_hz": f, "omega": lam[i].imag, "period_s": 1.0 / f,
                        "zeta": float(-lam[i].real / abs(lam[i])), "eigenvalue": complex(lam[i]),
                        "states": [(names[idx[j]], float(v[j] / v.max())) for j in k]})
        return out

    def jacobian_pattern(self) -> dict:
        """The structural Jacobian pattern behind the sparse Newton matrix (``solver.jacobian``).

        Returns ``states`` (names of the dynamic states, the bookkeeping integrals left out),
        ``pattern`` (a boolean matrix: ``pattern[i, j]`` when the derivative of state i may
        depend on state j), ``color`` (each column's colour: columns of one colour share no
        row, and one right-hand side evaluates them together) and ``ncolor``."""
        p = self._core.jacobian_pattern()
        idx = np.asarray(p["states"])
        n = idx.size
        pattern = np.zeros((n, n), dtype=bool)
        colptr, rowind = np.asarray(p["colptr"]), np.asarray(p["rowind"])
        for j in range(n):
            pattern[rowind[colptr[j]:colptr[j + 1]], j] = True
        names = self.state_names
        return {"states": tuple(names[i] for i in idx), "pattern": pattern,
                "color": np.asarray(p["color"]), "ncolor": int(p["ncolor"])}

    # -- integration ----------------------------------------------------------------
    def run(self, t_end: float | None = None, dt_out: float | None = None, *, vtf=None, vtk=None,
            fps: float | None = None, vtf_method: str | None = None, carpet=None, stl=None,
            vtf_detached: bool | None = None) -> Results:
        """Integrate to ``t_end`` (default the case's), recording every ``dt_out``.

        3D export, streamed while the run goes on (issue 5):

        * ``vtf``: path of a GLview ASCII VTF file.  Every body (hull, crane links,
          payload) is moved by one 4x3 matrix per frame (``vtf_method="transformations"``,
          the default, the thesis's first method) or every node is moved (``"displacement"``); the sea
          is a wave carpet and the wire a line of beams.  The file is valid after every
          committed frame, so a viewer can reload it during the run and a killed run
          leaves every committed frame (``vtf_detached``, default True: the file is written by a
          helper process, so even SIGKILL cannot tear a write).
        * ``vtk``: folder for a ParaView time series (``scene.pvd`` + one ``.vtu`` a frame).
        * ``fps``: frames per simulated second (default 50), from the solver's dense output:
          the records are the same with or without export.
        * ``carpet``: (length, width, nx, ny) of the wave carpet in metres and quads,
          default (320, 160, 32, 16) around the vessel; (0, 0, 0, 0) for none.
        * ``stl``: {"vessel.hull": (path, scale, (x, y, z))} replaces a body's mesh by an
          ASCII or binary STL file (body coordinates, z down, scaled then offset); a path
          alone is scale 1, offset 0.

        ``fps``, ``vtf_method``, ``carpet``, ``stl`` and ``vtf_detached`` shape the export: given
        without ``vtf`` or ``vtk`` they would do nothing, and ValueError says so.

        Coordinates in the files: x north, y west, z up (NED turned 180 deg about north).
        One run per file or folder: each is locked for the run, and a second run given the
        same path (another thread, Simulator or process) gets ``OSError`` without touching
        it.  An export that cannot be opened (a full disk) leaves no VTF file behind.

        The :class:`Results` carry ``provenance`` (:mod:`osom.provenance`): osom version, date,
        every parameter of the case, solver settings, seed, platform, and this call's start,
        ``t_end`` and ``dt_out``.

        Raises :class:`SolverError` (with the results so far) if the solver fails, and
        ``OSError`` (with ``.results``, the rows so far, once the run has started) if an
        export file cannot be written; ``ValueError`` for a path holding a NUL byte, or
        when the records (rows x columns x 8 bytes) would not fit in the machine's physical
        memory; ``RuntimeError`` if this Simulator is already running.

        On the main thread the run takes the GIL every few milliseconds to run Python's signal
        handlers: Ctrl-C raises ``KeyboardInterrupt`` within a few ms (any exception a handler
        raises propagates the same way), with ``.results``: the rows computed so far.  The
        Simulator is then at the last completed solver step (time and state together, just
        after the last row), and a following ``run`` continues from there."""
        core, case = self._core, self.case     # the ones this run uses, whatever happens to self
        t_end = _real("t_end", case.t_end if t_end is None else t_end)      # a number: not "1", not True
        dt_out = _real("dt_out", case.dt_out if dt_out is None else dt_out)  # (the case's too: a field set by hand)
        kw = _export_args(vtf, vtk, fps, vtf_method, carpet, stl, vtf_detached)
        try:
            t_start = core.t                    # for the provenance: where this run starts
        except RuntimeError:                    # a call under way: core.run below says so
            t_start = math.nan
        wall = _time.perf_counter()
        try:
            rec, err, t_fail, io_err, scene, stats = core.run(t_end, dt_out, **kw)[:6]
        except BaseException as e:        # a signal handler's exception (KeyboardInterrupt): keep the rows
            rec = e.__dict__.pop("_osom_records", None)
            if rec is not None:
                try:
                    stats = core.stats()
                except RuntimeError:      # another thread has started a call on it since
                    stats = {}
                e.results = self._results(core, case, rec, _time.perf_counter() - wall, stats, None,
                                          t_start, t_end, dt_out)
            raise
        res = self._results(core, case, rec, _time.perf_counter() - wall, stats, scene, t_start, t_end, dt_out)
        if io_err is not None:
            e = OSError(f"{io_err} (case {case.name!r}, t = {t_fail:g} s)")
            e.results = res
            raise e
        if err is not None:
            raise SolverError(f"{err} (case {case.name!r})", t_fail, res)
        return res

    @staticmethod
    def _results(core, case, rec, wall: float, stats: dict, scene, t_start, t_end, dt_out) -> Results:
        if scene is not None:
            stats["export"] = scene
        return Results(rec, core.state_names, core.state_units, core.signal_names, core.signal_units,
                       case=case.name, wall_time=wall, stats=stats,
                       provenance=_provenance.of_run(case, t_start, t_end, dt_out))

    def live(self, speed: float = 1.0, fps: float = 25.0, signals=(), *, queue: int = 256,
             t_end: float = math.inf, paused: bool = False, record=None):
        """Start a paced run (:class:`osom.live.Live`): from the current time, the solver
        advances in step with the wall clock (``speed`` simulated seconds a wall second,
        (0, 100]) in its own thread, ``fps`` frames per simulated second ((0, 1000]), each
        frame carrying the poses and the chosen ``signals`` (state or signal names); ``queue`` frames are held for
        the consumer ([1, 100000]); it ends at ``t_end`` or at ``stop()``.  Until then the
        Simulator is claimed: its own calls raise ``RuntimeError``.  ``record=PREFIX`` streams
        the session while it runs: PREFIX.csv (the records, as :meth:`osom.Results.to_csv`
        writes them: read it with :meth:`osom.Results.from_csv`), PREFIX.vtf (the scene, the
        streaming export of ``run(vtf=...)``: :func:`osom.vtf.read`) and PREFIX.frames (the
        published frames: :func:`osom.live.replay`); a session killed midway leaves files
        that read back up to their last whole row, frame and VTF commit (at least every 0.5 s)."""
        from .live import Live
        return Live(self, speed=speed, fps=fps, signals=signals, queue=queue, t_end=t_end, paused=paused,
                    record=record, _error=SolverError)

    def step(self, dt: float) -> None:
        """Advance by dt without recording.

        Interrupted (Ctrl-C: ``KeyboardInterrupt``) or failed (:class:`SolverError`), it leaves
        the Simulator at the last completed solver step, as :meth:`run` does."""
        dt = _real("dt", dt)
        if not 0.0 < dt < math.inf:
            raise ValueError(f"dt = {dt!r} is out of range: allowed (0, inf) s")
        try:
            err, t_fail = self._core.run(self.t + dt, dt)[1:3]
        except BaseException as e:
            e.__dict__.pop("_osom_records", None)
            raise
        if err is not None:
            raise SolverError(err, t_fail, None)

    # -- pickling: the case and the current state ---------------------------------------
    def __reduce__(self):
        inputs = {n: self.get_input(n) for n in self.input_names}
        return (_restore, (self.case, self.t, self.state, inputs))

    def __repr__(self) -> str:
        try:
            now = f"t={self.t:g} s"
        except RuntimeError:                   # its time belongs to a call under way
            now = "running"
        return f"<osom.Simulator case={self.case.name!r} {now}, {len(self.state_names)} states>"


def _state_arg(y) -> np.ndarray:
    """A state vector as a float array (the C layer checks its shape and values), or ValueError
    naming it when it holds no numbers (a text, None)."""
    try:
        return np.asarray(y, dtype=float)
    except (TypeError, ValueError):
        raise ParamTypeError(f"state y = {y!r:.60} ({type(y).__name__}) has the wrong type: allowed an array of "
                             "the state's numbers (Simulator.state_names)") from None


def _export_args(vtf, vtk, fps, vtf_method, carpet, stl, detached) -> dict:
    """The export's keywords for the C run, each checked naming its argument; {} without
    vtf or vtk (then an export option given is refused: it would be ignored)."""
    given = {"fps": fps, "vtf_method": vtf_method, "carpet": carpet, "stl": stl, "vtf_detached": detached}
    if vtf is None and vtk is None:
        if any(v is not None for v in given.values()):
            names = ", ".join(k for k, v in given.items() if v is not None)
            raise ValueError(f"{names}: export options, which apply to a 3D export only: give vtf=PATH or "
                             "vtk=FOLDER too (without either they would be ignored)")
        return {}
    kw = dict(vtf=None if vtf is None else os.fspath(vtf), vtk=None if vtk is None else os.fspath(vtk),
              fps=50.0 if fps is None else _real("fps", fps),
              vtf_method="transformations" if vtf_method is None else vtf_method,
              detached=True if detached is None else _check_bool("vtf_detached", detached))
    if not isinstance(kw["vtf_method"], str):
        raise ParamTypeError(f"vtf_method = {vtf_method!r} ({type(vtf_method).__name__}) has the wrong type: "
                             "allowed 'transformations' or 'displacement'")
    if carpet is not None:
        if isinstance(carpet, (str, bytes)) or not hasattr(carpet, "__len__") or len(carpet) != 4:
            raise ValueError(f"carpet = {carpet!r}: allowed (length, width, nx, ny) in metres and quad counts, "
                             "or None for the default (320, 160, 32, 16)")
        kw["carpet"] = tuple(_real(f"carpet[{i}]", c) for i, c in enumerate(carpet))
    if stl is not None:
        if not isinstance(stl, Mapping):
            raise ValueError(f"stl = {stl!r}: allowed a dict of body name -> path or (path, scale, (x, y, z)), "
                             "e.g. {'vessel.hull': 'hull.stl'}")
        kw["stl"] = {}
        for k, v in stl.items():
            if isinstance(v, (str, bytes, os.PathLike)):
                v = (v, 1.0, (0.0, 0.0, 0.0))
            if not (isinstance(v, (tuple, list)) and len(v) == 3 and isinstance(v[0], (str, bytes, os.PathLike))
                    and isinstance(v[2], (tuple, list)) and len(v[2]) == 3):
                raise ValueError(f"stl[{k!r}] = {v!r}: allowed a path or (path, scale, (x, y, z)) (the offset in "
                                 "body coordinates, m)")
            kw["stl"][str(k)] = (os.fspath(v[0]), _real(f"stl[{k!r}] scale", v[1]),
                                 tuple(_real(f"stl[{k!r}] offset", c) for c in v[2]))
    return kw


def _restore(case, t, y, inputs):
    sim = Simulator(case)
    sim.set_state(y, t)
    for k, v in inputs.items():
        sim.set_input(k, v)
    return sim
