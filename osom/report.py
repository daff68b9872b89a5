"""What ``osom run`` reports of a run: the summary table and the figures.

:func:`summary` starts with the run's setup (the sea, the solver, the duration and the
output interval), then the key figures, each physical quantity once, named for what it is,
with its unit in the name, and beside a pressure the relief setting it is held under.
:func:`plots` draws the figures that fit the case; :class:`Plotter` draws them in a worker
process that loads matplotlib while the solver runs and draws while the table is written
(on two cores in two processes: it forks a copy of itself for the last figures).
"""
from __future__ import annotations

import json
import math
import os
import signal
import sys
import threading
from pathlib import Path

import numpy as np

from .circuit import circuit

__all__ = ["summary", "setup", "plots", "Plotter"]

_SOLVERS = {"bdf": "CVODE BDF", "adams": "CVODE Adams", "euler": "explicit Euler", "rk4": "explicit RK4",
            "mri": "ARKODE MRIStep multirate"}
_VESSELS = ("vessel", "crane_vessel")


def _check_run(case, res) -> None:
    """case an osom.Case and res an osom.Results of it (ParamTypeError for another type,
    ValueError for the results of another case: its summary and figures would be the
    other case's numbers under this one's name)."""
    from .model import Case
    from .params import ParamTypeError, _shown
    from .results import Results
    for name, v, cls in (("case", case, Case), ("res", res, Results)):
        if not isinstance(v, cls):
            raise ParamTypeError(f"{name} = {_shown(v)} has the wrong type: allowed an osom.{cls.__name__}")
    if res.case and res.case != case.name:          # results read back without a case name: not checked
        raise ValueError(f"res = the results of case {res.case!r}, not of case {case.name!r} (the case given)")


def setup(case, res) -> dict:
    """The run's setup by name: the sea (Hs, Tp, gamma, heading, seed) for a case with a
    vessel, the solver (method, rtol, Newton matrix), the duration and the output interval."""
    _check_run(case, res)
    s: dict = {}
    if any(c.type in _VESSELS for c in case.components):
        sea = case.sea
        if sea is None:
            s["sea"] = "calm water"
            s["Hs [m]"] = 0.0
        else:
            spread = "long-crested" if sea.spreading is None else f"{sea.spreading} spreading"
            s["sea"] = f"JONSWAP, {len(sea)} components, {spread}" if sea.hs is not None else \
                f"{len(sea)} components"
            if sea.hs is not None:
                s["Hs [m]"] = float(sea.hs)
                s["Tp [s]"] = float(sea.tp)
                s["gamma [-]"] = float(sea.gamma)
            s["wave heading [deg] (travelling towards, from north)"] = float(np.degrees(sea.heading))
            s["wave seed"] = int(sea.seed)
    method = case.solver.method
    s["solver"] = f"{method} ({_SOLVERS.get(method, method)})"
    if method in ("euler", "rk4"):
        s["solver step h [s]"] = float(case.solver.h)
    else:
        s["solver rtol"] = float(case.solver.rtol)
        if method == "mri":
            s["solver slow step h_slow [s]"] = float(case.solver.h_slow)
            s["solver Jacobian"] = "MRIStep's own Newton matrix"
        else:
            lu = res.stats.get("newton_lu")
            used = f"sparse LU, {lu['nnz']} nonzeros" if lu else "dense LU"
            s["solver Jacobian"] = f"{case.solver.jacobian} ({used})"
    run = res.provenance.get("run", {})
    t0 = run.get("t_start", float(res.t[0]) if len(res) else 0.0)
    s["duration [s]"] = float(run.get("t_end", res.t[-1] if len(res) else math.nan) - t0)
    s["output interval [s]"] = float(run.get("dt_out", res.t[1] - res.t[0] if len(res) > 1 else math.nan))
    return s


def _bar_g(p) -> float:
    return float((np.max(p) - 1e5) / 1e5)


def _hydraulics(case, res) -> dict:
    """Each node's pressure once, named for what the node is, with the relief settings; the
    oil the pumps delivered and the relief valves passed."""
    s: dict = {}
    circ = circuit(case)
    for node, label in circ.label.items():
        if f"{node}.p" in res:
            s[f"{label} pressure max [bar g]"] = _bar_g(res[f"{node}.p"])
        for r in circ.relief_of.get(node, ()):
            if f"{r.name}.p_crack" in res:
                s[f"{r.name} cracking pressure [bar g] (the limit of {node})"] = _bar_g(res[f"{r.name}.p_crack"])
    for p in circ.pumps:
        if f"{p.name}.volume" in res:
            s[f"{p.name} oil delivered [m^3]"] = float(res[f"{p.name}.volume"][-1])
    for r in circ.reliefs:
        if f"{r.name}.volume" in res:
            s[f"{r.name} oil passed to tank [m^3]"] = float(res[f"{r.name}.volume"][-1])
    return s


def summary(case, res) -> dict:
    """The run's setup (:func:`setup`) and key figures by name (units in the names): what
    ``osom run`` prints and writes as ``CASE_summary.json`` (with ``provenance``)."""
    _check_run(case, res)
    s = {"case": case.name}
    s.update(setup(case, res))
    # the run as it went: the time it reached (below duration when it stopped early), its
    # rows, the solver's own wall time (Simulator.run: the whole command takes longer) and
    # simulated seconds per second of that, its steps
    s.update({"time reached [s]": float(res.t[-1]) if len(res) else math.nan, "rows recorded": len(res),
              "solver wall time [s]": res.wall_time,
              "realtime factor (simulated s per solver wall s)": res.realtime_factor,
              "solver steps": res.stats.get("steps", 0)})
    for name in res.names:
        unit = res.units.get(name, "")
        if name.endswith((".x", ".theta")) and ("cylinder" in name or "motor" in name):
            s[f"{name} max [{unit}]"] = float(res[name].max())
        if name.endswith((".v", ".omega")) and ("cylinder" in name or "motor" in name):
            s[f"{name} peak |.| [{unit}]"] = float(abs(res[name]).max())
    s.update(_hydraulics(case, res))
    if "vessel.N" in res:
        s["vessel horizontal excursion from the start max [m]"] = float(np.hypot(res["vessel.N"] - res["vessel.N"][0],
                                                                  res["vessel.E"] - res["vessel.E"][0]).max())
        s["vessel heading deviation from the start max [deg]"] = float(np.degrees(np.abs(res["vessel.psi"] - res["vessel.psi"][0]).max()))
        s["vessel heave std [m]"] = float(np.std(res["vessel.D"]))
        s["vessel roll std [deg]"] = float(np.degrees(np.std(res["vessel.phi"])))
        s["vessel pitch std [deg]"] = float(np.degrees(np.std(res["vessel.theta"])))
        if "dp.power" in res:
            s["DP power max [kW]"] = float(res["dp.power"].max() / 1e3)
    if "vessel.q1" in res and "vessel.tension" in res:
        for k, name in ((1, "slew"), (2, "boom"), (3, "jib")):
            s[f"crane {name} q{k} final [deg]"] = float(np.degrees(res[f"vessel.q{k}"][-1]))
        s["wire tension min [kN]"] = float(res["vessel.tension"].min() / 1e3)
        s["wire tension max [kN]"] = float(res["vessel.tension"].max() / 1e3)
        # the rows with a slack wire segment, each taken for its output interval
        slack = res["vessel.slack"][:-1] > 0
        s["wire slack time, sampled at the rows [s]"] = float(np.diff(res.t)[slack].sum()) if len(res) > 1 else 0.0
        if "vessel.payload_N" in res:
            off = np.hypot(res["vessel.payload_N"] - res["vessel.tip_N"], res["vessel.payload_E"] - res["vessel.tip_E"])
            s["payload horizontal offset from the crane tip max [m]"] = float(off.max())
    return s


# -- figures ------------------------------------------------------------------------------------
class Plotter:
    """:func:`plots` in a worker process, so that matplotlib's import (about 1.4 s) overlaps
    the solver's run and the figures are drawn while the caller writes the table:

        plotter = Plotter()                    # starts the worker: it loads matplotlib
        res = Simulator(case).run(t_end)       # meanwhile
        plotter.start(case, res, folder)       # the case and records go to the worker
        res.to_csv(path)                       # while it draws
        files = plotter.files()                # waits for it: the figures' paths

    The worker is ``sys.executable`` importing the same osom (run in the folder that holds
    the package); on a machine of two cores or more it draws in two processes
    (:func:`plots` with ``processes=2``).  If it cannot start or fails, :meth:`files` draws the figures here
    (saying why on stderr), so a run always gets its figures.  :meth:`close` (or the end of
    the caller) stops a worker that got nothing to draw."""

    def __init__(self):
        import subprocess
        self._args = None
        self.times: dict = {}                       # the worker's own phases [s], once files() returned
        self._sender = None
        self._send_error = None
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-c", "from osom.report import _worker; _worker()"],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                cwd=Path(__file__).resolve().parents[1])
        except OSError as e:
            self._proc, self._why = None, f"the plot worker did not start ({e})"

    def _send(self, message) -> bool:
        """Pickle ``message`` to the worker's input in a thread (the pipe holds 64 kB until the
        worker reads) and end the input.  False (and the worker stopped) if it does not pickle."""
        import pickle
        try:
            data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
        except (pickle.PicklingError, TypeError, AttributeError) as e:
            self._stop(f"the case or the records do not pickle ({e})")
            return False
        stdin = self._proc.stdin

        def send():
            try:
                stdin.write(len(data).to_bytes(8, "little") + data)      # a length, then the pickle
                stdin.flush()
                stdin.close()
            except (OSError, ValueError) as e:      # the worker died: files() sees its exit and says why
                self._send_error = e
        self._proc.stdin = None                     # communicate() must not touch it
        self._sender = threading.Thread(target=send, name="osom-plot-worker-input", daemon=True)
        self._sender.start()
        return True

    def start(self, case, res, folder, dpi: int = 100) -> None:
        """Send the case and the records to the worker, which draws :func:`plots` of them."""
        from .viz import _check_dpi
        dpi = _check_dpi(dpi)                        # here, not in the worker: the error is the caller's
        _check_run(case, res)
        self._folder = Path(folder)
        self._args = (case, res, self._folder.resolve(), dpi)      # the worker runs elsewhere
        if self._proc is not None:
            self._send(("draw", *self._args))

    def files(self) -> list:
        """The figures' paths, once drawn (here, if the worker failed)."""
        if self._args is None:
            raise RuntimeError("Plotter.files() before Plotter.start()")
        if self._proc is not None:
            self._sender.join()
            out, err = self._proc.communicate()
            lines = out.decode(errors="replace").strip().splitlines()
            if self._proc.returncode == 0 and lines and lines[-1].startswith("FILES "):
                self._proc = None
                self.times = next((json.loads(x[6:]) for x in lines if x.startswith("TIMES ")), {})
                return [self._folder / Path(p).name for p in json.loads(lines[-1][6:])]
            tail = err.decode(errors="replace").strip().splitlines()[-3:]
            self._stop(f"the plot worker failed (exit {self._proc.returncode}: {' | '.join(tail)})")
        print(f"osom: {self._why}; drawing the figures in this process", file=sys.stderr)
        return plots(self._args[0], self._args[1], self._folder, self._args[3])

    def _stop(self, why: str) -> None:
        self._why = why
        self.close()

    def close(self) -> None:
        """Stop the worker if it still runs (nothing to draw, or an error)."""
        proc, self._proc = getattr(self, "_proc", None), None
        if proc is not None:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            for f in (proc.stdin, proc.stdout, proc.stderr):
                if f is not None:
                    try:
                        f.close()
                    except OSError:                 # a sender thread's pipe, broken
                        pass

    def __del__(self):
        self.close()


def _worker() -> None:
    """The plot worker: loads matplotlib, reads ``("draw", case, res, folder, dpi)`` on stdin
    (:func:`_receive`), draws (in two processes where the machine has two cores:
    :func:`plots`) and prints ``TIMES {phase: s}`` and ``FILES [paths]`` (JSON).  Exits
    quietly on an input that ends before the message."""
    import time
    clock = time.perf_counter
    times, t = {}, clock()
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from . import viz  # noqa: F401
    fig = Figure(figsize=(1, 1))                 # the first text drawn loads the font
    fig.text(0.5, 0.5, "0")
    FigureCanvasAgg(fig).draw()
    times["import matplotlib"], t = clock() - t, clock()
    msg = _receive(sys.stdin.fileno())
    if msg is None:
        return
    times["waited for the records"], t = clock() - t, clock()
    cpu, cpu2 = time.process_time(), _children_cpu()
    files = plots(*msg[1:], processes=2 if (os.cpu_count() or 1) > 1 else 1)
    times["figures"], times["figures (CPU)"] = clock() - t, time.process_time() - cpu
    times["figures, second process (CPU)"] = _children_cpu() - cpu2
    print("TIMES " + json.dumps(times))
    print("FILES " + json.dumps([str(p) for p in files]), flush=True)


def _children_cpu() -> float:
    """The CPU time [s] of this process's children that ended (0 where it cannot be told)."""
    try:
        import resource
    except ImportError:
        return 0.0
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _receive(fd: int):
    """The next message on the file descriptor (8 bytes of length, then a pickle); None at
    its end."""
    import os
    import pickle
    chunks, need, header = [], 8, None
    while True:
        b = os.read(fd, min(need, 1 << 20))
        if not b:
            return None
        chunks.append(b)
        need -= len(b)
        if need == 0:
            if header is not None:
                return pickle.loads(b"".join(chunks))
            header, need, chunks = b"".join(chunks), int.from_bytes(b"".join(chunks), "little"), []


def _plan(case, names) -> list:
    """The figures :func:`plots` draws for a run of ``case`` that records the signals
    ``names`` (its Results): (file-name suffix, panels, figure size or None, titled,
    fill(res, title, axes)) each."""
    from . import viz
    plan = []

    def add(name, plot, n, *args, titled=True, figsize=None, **kw):
        def fill(res, title, axes):
            plot(*(res if a is _RES else a for a in args), axes=axes, **({"title": title} if titled else {}), **kw)
        plan.append((name, n, figsize, titled, fill))

    if "cylinder.x" in names:
        add("cylinder", viz.plot_cylinder, 3, _RES)
    if "motor.theta" in names:
        add("motor", viz.plot_motor, 3, _RES)
    if "relief.p_in" in names and "cylinder.x" not in names and "motor.theta" not in names:
        plan.append(("relief", 1, (8.0, 4.0), True,
                     lambda res, title, axes: viz.plot_relief({case.name: res}, title=title, ax=axes[0])))
    if "vessel.N" in names:
        add("position", viz.plot_vessel_position, 2, _RES, titled=False)
        add("attitude", viz.plot_vessel_attitude, 3, _RES, titled=False)
        if "dp.power" in names:
            add("dp", viz.plot_dp, 4, _RES, titled=False)
        if "vessel.q1" in names and "vessel.tension" in names:
            add("crane", viz.plot_crane, 4, _RES, case=case)
    if circuit(case).actuators:                 # a circuit that drives something (the rigs of 6.1-6.2 have their own)
        add("hydraulics", viz.plot_hydraulics, 4, _RES, case)
    if "line.p" in names and "relief.p_in" not in names:
        def line(res, title, axes):
            ax = axes[0]
            ax.plot(res.t, (res["line.p"] - viz.P_ATM) / viz.BAR, label="line")
            ax.set_xlabel("time [s]")
            ax.set_ylabel("pressure [bar g]")
            ax.grid(True)
            if title:
                ax.figure.suptitle(title)
        plan.append(("pressure", 1, (7.0, 3.5), True, line))
    return plan


_RES = object()         # in a plan's arguments: the run's Results


def _panels(n, figsize, titled):
    """:func:`osom.viz.panels` with lean value axes: at most 6 intervals (MaxNLocator, the
    1-2-2.5-5 steps of matplotlib's default), not the default's up to 9 labels per panel."""
    from matplotlib.ticker import MaxNLocator
    from . import viz
    fig, axes = viz.panels(n, figsize=figsize, title=titled)
    for ax in axes:
        ax.yaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
    return fig, axes


def plots(case, res, folder: Path, dpi: int = 100, processes: int = 1) -> list:
    """Draw the figures that fit the case's signals into ``folder`` (PNG at ``dpi``, on the
    fixed margins of :func:`osom.viz.panels`): the rig (cylinder, motor, relief valve), the
    vessel (position, attitude, DP), the crane and the hydraulic circuit
    (:func:`osom.viz.plot_hydraulics`) where the case has them; returns their paths.
    A figure is drawn into the previous one of its shape, saved and emptied
    (:func:`_emptied`), or made here.
    ``processes``: 2 draws the plan's last figures in a forked copy of this process
    (:func:`_halves`: the two halves' panels about equal) while this one draws the first;
    the same PNGs, pixel for pixel (where ``os.fork`` is missing, one process draws all).
    A second process that fails raises RuntimeError (this one's figures are written)."""
    from .viz import _check_dpi
    dpi = _check_dpi(dpi)
    _check_run(case, res)
    if isinstance(processes, bool) or not isinstance(processes, (int, np.integer)) or processes < 1:
        raise ValueError(f"processes = {processes!r}: allowed 1 or 2 (a whole number >= 1)")
    import matplotlib
    matplotlib.use("Agg")
    plan = _plan(case, res)
    if processes > 1 and len(plan) > 1 and hasattr(os, "fork"):
        first, last = _halves(plan)
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:                             # the second process: the last figures, then out
            code = 1
            try:
                _end_with(parent)
                _draw(case, res, folder, dpi, last)
                code = 0
            except BaseException:
                import traceback
                traceback.print_exc()
            finally:
                sys.stderr.flush()
                os._exit(code)
        try:
            files = _draw(case, res, folder, dpi, first)
        except BaseException:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise
        status = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
        if status != 0:
            raise RuntimeError(f"the second plot process failed (exit {status}) drawing "
                               f"{', '.join(name for name, *_ in last)}")
        return files + [Path(folder) / f"{case.name}_{name}.png" for name, *_ in last]
    return _draw(case, res, folder, dpi, plan)


def _end_with(parent: int) -> None:
    """Have the kernel kill this (forked) process when its parent ends (Linux's
    PR_SET_PDEATHSIG), so that a plot worker stopped by :meth:`Plotter.close` (Ctrl-C, an
    error) takes its second process along; elsewhere the second process ends by itself after
    its figures."""
    if sys.platform.startswith("linux"):
        import ctypes
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)     # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            return
    if os.getppid() != parent:                   # the parent ended before that
        os._exit(1)


def _halves(plan) -> tuple:
    """``plan`` split in two in its order, the two parts' panels as near equal as can be (a
    figure's cost goes about with its panels; the main job's 2+3+4 against 4+4 panels, the
    two 4-panel figures of the second half drawn into one set of panels)."""
    total = sum(n for _, n, *_ in plan)
    cut = min(range(1, len(plan)), key=lambda k: abs(total - 2 * sum(n for _, n, *_ in plan[:k])))
    return plan[:cut], plan[cut:]


def _draw(case, res, folder, dpi, plan) -> list:
    """:func:`plots` of the figures in ``plan`` in this process."""
    from . import viz
    folder = Path(folder)
    files = []
    title = case.description or None
    # zlib's fastest level (0.07 s less per figure than 6, files ~1.5x) and its run-length strategy
    # (Pillow's compress_type 3, Z_RLE: a quarter less time again on these flat-coloured plots, the
    # same size; lossless, so the same pixels)
    png = {"pil_kwargs": {"compress_level": 1, "compress_type": 3}}
    saved = {}                                   # (panels, size): a figure saved, to draw the next of its shape into
    for name, n, figsize, titled, fill in plan:
        fig_axes = None
        if (n, figsize) in saved:
            fig_axes = _emptied(*saved.pop((n, figsize)), n, titled and bool(title))
        fig, axes = fig_axes or _panels(n, figsize, titled and bool(title))
        fill(res, title if titled else None, axes)
        files.append(viz.save(fig, folder / f"{case.name}_{name}.png", dpi=dpi, **png))
        saved[(n, figsize)] = (fig, axes)
    return files


def _emptied(fig, axes, n: int, titled: bool):
    """(fig, axes) of a saved figure of :func:`_panels`, emptied to be drawn into again, as a
    new one would be, with its suptitle margin for ``titled``: the lines, texts, legends,
    labels, data limits and colour cycle go; the panels and their tick objects stay (making
    them is a third of a figure's cost; the PNG drawn into it is pixel for pixel a new
    figure's, tests/test_outputs.py::test_figures_drawn_into_emptied_ones_are_the_same)."""
    from . import viz
    if fig._suptitle is not None:
        fig._suptitle.remove()
        fig._suptitle = None
    viz._margins(fig, n, titled)
    for ax in axes:
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        for artist in [*ax.lines, *ax.texts, *ax.patches, *ax.collections]:
            artist.remove()
        ax.set_prop_cycle(None)
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.relim()
        ax.set_autoscale_on(True)
    return fig, axes
