"""A paced run: the Simulator advanced in step with the wall clock (issue 20's first part).

>>> live = osom.Simulator(osom.cases.crane_operation()).live(speed=1.0, fps=25, signals=["slew_ctrl.ref"])
>>> live.set_lever("slew", 0.05)          # rad/s through the slew controller's reference
>>> for f in live.frames(timeout=2.0): ...
>>> res = live.stop()                      # the Results of what it computed

The solver runs in its own C thread without the GIL (``csrc/core/live.c``); these methods
only hand over inputs and take frames.  A frame is published into a bounded queue
(``frames()``; a full queue drops its oldest frame, counted in ``stats()["dropped"]``) and
into a latest-frame slot (``latest()``), so a slow consumer never slows the solver.
Each frame is computed just in time: shortly before the wall time of its end (a margin of
three times the recent frames' computation, within [4 ms, one frame]), with the inputs
standing then; an input set while the thread waits (``set_input``, ``set_lever``,
``estop``) has the next frame computed at once, so it shows within that frame's computation
rather than at the next frame's time.  Simulated time never leads the wall clock by more
than one frame.

While it runs, the Simulator is claimed: any call on it raises ``RuntimeError``; only this
handle's methods work.  ``stop()`` (also the emergency stop: it halts within the solver step
under way) releases it and returns the :class:`osom.Results` of every frame computed.
"""
from __future__ import annotations

import math
import numbers
import os
import time as _time
from dataclasses import dataclass

import numpy as np

from . import _core
from .model import _input_value, _real
from .params import _check_bool, _cut
from .results import Results

__all__ = ["Live", "Frame", "LEVERS", "SEA_RANGES", "check_sea", "Replay", "replay"]

#: the first line (JSON) of a recording's PREFIX.frames names this format; 2 adds the key
#: "sea" (PREFIX.sea's file name, beside it, or None in calm water); 1 (no sea kept) is read
FRAMES_FORMAT = "osom live frames 2"
_FRAMES_FORMATS = ("osom live frames 1", FRAMES_FORMAT)
#: the first line (JSON) of PREFIX.sea: the sea's fixed part (omega, phase, depth, g) and
#: the size of its records (csrc/core/live.h's opts.sea: t0, ramp, a0, d0, a1, d1)
SEA_FORMAT = "osom live sea 1"

#: The operator's levers: lever -> (input, how).  "rate": the lever's value (the input's
#: unit per second) moves the controller's reference offset at each frame, and the
#: controller's own speed-limited reference filter (v_max, tau_ref) follows it; "value":
#: the lever sets the input itself (the winch speed, m/s).
LEVERS = {"slew": ("slew_ctrl.ref_offset", "rate"), "boom": ("boom_ctrl.ref_offset", "rate"),
          "jib": ("jib_ctrl.ref_offset", "rate"), "winch": ("vessel.winch_speed", "value")}


#: what :meth:`Live.set_sea` (and the page's sea command, osom.live_server.protocol) takes:
#: name -> (low, high, unit), each checked once, by :func:`check_sea`.  hs 0 is calm (every
#: amplitude 0); 25 m is beyond the largest significant wave height measured (about 20 m);
#: tp 1 to 40 s spans wind sea and swell; headings within two turns either way.
SEA_RANGES = {"hs": (0.0, 25.0, "m"), "tp": (1.0, 40.0, "s"), "heading": (-4 * math.pi, 4 * math.pi, "rad"),
              "ramp": (0.0, 1e6, "s of simulated time")}


def _as_float(v):
    """``v`` (an int or a float, not a bool) as a float, an int beyond the floats as -inf or
    inf (a JSON message may hold 400 digits); anything else as it is, for the caller's
    message."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return v
    try:
        return float(v)
    except OverflowError:
        return math.inf if v > 0 else -math.inf


def check_sea(name: str, v) -> float:
    """``v`` as the float :meth:`Live.set_sea` takes for ``name`` (:data:`SEA_RANGES`), or
    ValueError naming it and its allowed range (the one message of that check)."""
    lo, hi, unit = SEA_RANGES[name]
    x = _as_float(v)
    if not isinstance(x, float) or not lo <= x <= hi:       # NaN fails the comparison
        def g(b):
            return f"{b:g}".replace("e+0", "e").replace("e+", "e")
        raise ValueError(f"{name} = {x!r} is out of range: allowed [{g(lo)}, {g(hi)}] {unit}")
    return x


def _check_pace(speed, fps, what: str) -> None:
    """The speed ((0, 100] ``what`` seconds a wall second) and the frame rate ((0, 1000] frames
    a ``what`` second) of a paced run or a replay: ValueError naming the one out of range."""
    for name, v, hi, unit in (("speed", speed, 100, f"{what} seconds per wall second"),
                              ("fps", fps, 1000, f"frames per {what} second")):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v <= hi:
            raise ValueError(f"{name} = {v!r} is out of range: allowed (0, {hi}] {unit}")


def _grid_args(t, x0, dx, nx, y0, dy, ny) -> tuple:
    """sea_elevation's arguments checked: finite numbers for the time and the grid's origin
    and spacing, whole numbers for its counts (the C grid checks their range)."""
    out = [_real(n, v, finite=True) for n, v in (("t", t), ("x0", x0), ("dx", dx))]
    for n, v in (("nx", nx), ("ny", ny)):
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise ValueError(f"{n} = {v!r} is out of range: allowed a whole number >= 1 (grid points)")
    out.insert(3, int(nx))
    return (*out, _real("y0", y0, finite=True), _real("dy", dy, finite=True), int(ny))


def _check_queue(queue) -> None:
    """The frames a paced run or a replay holds for its consumer: a whole number in [1, 100000]."""
    if isinstance(queue, bool) or not isinstance(queue, int) or not 1 <= queue <= 100000:
        raise ValueError(f"queue = {queue!r} is out of range: allowed whole numbers in [1, 100000] frames")


def _head_field(path, head: dict, key: str, ok, allowed: str):
    """``head[key]`` of a recording's header if ``ok(value)``, else ValueError naming the file,
    the field and what osom writes there (a header edited or written by another program)."""
    v = head.get(key)
    try:
        good = key in head and ok(v)
    except (TypeError, ValueError):
        good = False
    if not good:
        raise ValueError(f"{path} is not a live recording osom wrote: its header's {key!r} is "
                         f"{_cut(v) if key in head else 'missing'}: allowed {allowed}")
    return v


def _names(v) -> bool:
    return isinstance(v, list) and all(isinstance(x, str) for x in v)


def _numbers(n):
    return lambda v: (isinstance(v, list) and len(v) == n
                      and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v))


def _recording(path, what: str) -> tuple:
    """(header, the bytes after it) of a recording's file ``path`` (PREFIX.frames, its sea):
    ValueError naming the file when its first line is not a whole JSON header (an empty
    file, or one a session killed at its start cut inside the header)."""
    import json
    with open(path, "rb") as f:
        line = f.readline()
        raw = f.read()
    try:
        head = json.loads(line) if line.endswith(b"\n") else None
    except ValueError:
        head = None
    if not isinstance(head, dict):
        raise ValueError(f"{path} is not a live recording's {what}: its first line is no whole JSON header "
                         f"({len(line)} bytes: empty, or cut before the header ended)")
    return head, raw


@dataclass(frozen=True)
class Frame:
    """One published frame: simulated time ``t`` (s), ``lag`` (s of simulated time: the
    time it stands for minus the wall time it was published at, scaled by the speed;
    negative when late), ``poses`` as :meth:`osom.Simulator.poses` gives them, and the
    chosen ``signals`` (states or signals by name)."""
    t: float
    lag: float
    poses: dict
    signals: dict


class Live:
    """A paced run of a Simulator; made by :meth:`osom.Simulator.live`."""

    def __init__(self, sim, *, speed: float = 1.0, fps: float = 25.0, signals=(), queue: int = 256,
                 t_end: float = math.inf, paused: bool = False, record=None, _error=RuntimeError):
        core = sim._core
        self._error_type = _error          # osom.SolverError (given by Simulator.live: no import cycle)
        names = core.state_names + core.signal_names
        if isinstance(signals, str):            # a string is a sequence too: of one-letter names
            raise ValueError(f"signals = {signals!r}: allowed a list of state or signal names, e.g. [{signals!r}]")
        _check_bool("paused", paused)
        t_end = _real("t_end", t_end)           # a number: not True, not "10"
        idx = []
        for s in signals:
            if s not in names:
                raise ValueError(f"signals: unknown signal {s!r} (allowed the Simulator's state_names and "
                                 "signal_names)")
            idx.append(names.index(s))
        _check_pace(speed, fps, "simulated")
        _check_queue(queue)
        self._sim, self._case = sim, sim.case
        self._inputs, self._input_ranges = core.input_names, core.input_ranges
        self._signals = tuple(signals)
        self._t_start = core.t                  # raises RuntimeError when a call is under way
        self._bodies = tuple(core.poses(self._t_start, core.state)[0])
        self._dt = 1.0 / float(fps)
        self._estop_lists = self._estop_map(core, sim.case)
        sea = sim.case.sea
        self._sea = None if sea is None else {"hs": sea.hs, "tp": sea.tp, "heading": sea.heading}
        rec = {} if record is None else self._record_args(sim, record, float(fps))
        self._wall = _time.perf_counter()
        self._live = _core.Live(core, float(speed), float(fps), idx, queue, float(t_end), bool(paused), **rec)
        self._results, self._err = None, None
        self._sea_log: list = []

    def _record_args(self, sim, prefix, fps: float) -> dict:
        """The recording's files and heads: PREFIX.csv (the records, Results.to_csv's form),
        PREFIX.frames (the published frames, for :func:`replay`), PREFIX.vtf (the scene) and,
        in waves, PREFIX.sea (the sea at the start and each :meth:`set_sea` ramp as the run
        began it: its time, ramp, start and target amplitudes and directions)."""
        from pathlib import Path
        if not isinstance(prefix, (str, Path)) or not str(prefix):
            raise ValueError(f"record = {prefix!r} must be a path prefix (PREFIX.csv, .frames and .vtf are written, and .sea in waves)")
        if os.path.basename(str(prefix)) in ("", ".", ".."):     # 'out/', 'out/.': PREFIX.csv would be out/.csv
            raise ValueError(f"record = {str(prefix)!r} names a folder, not a path prefix: the files are PREFIX.csv, "
                             f".frames, .vtf (and .sea in waves), e.g. {os.path.join(str(prefix), 'session')!r}")
        core = sim._core
        empty = np.empty((0, 1 + len(core.state_names) + len(core.signal_names)))
        head = sim._results(core, self._case, empty, math.nan, {}, None, self._t_start, math.inf, self._dt)._csv_head()
        meta = {"format": FRAMES_FORMAT, "case": self._case.name, "fps": fps, "bodies": list(self._bodies),
                "signals": list(self._signals), "frame_size": 2 + 12 * len(self._bodies) + len(self._signals)}
        import json
        p = str(prefix)
        out = {"csv": p + ".csv", "csv_head": head, "frames": p + ".frames", "vtf": p + ".vtf"}
        sea = self._case.sea
        meta["sea"] = None if sea is None else Path(p + ".sea").name
        if sea is not None:
            from .waves import G
            c = sea.components
            n = len(c["omega"])
            out["sea"] = p + ".sea"
            out["sea_head"] = json.dumps({"format": SEA_FORMAT, "n": n, "record_size": 2 + 4 * n,
                                          "omega": [float(v) for v in c["omega"]],
                                          "phase": [float(v) for v in c["phase"]],
                                          "depth": None if sea.depth is None else float(sea.depth), "g": G}) + "\n"
        out["frames_head"] = json.dumps(meta) + "\n"
        return out

    # -- inputs ---------------------------------------------------------------------
    def _input(self, name: str) -> int:
        if name not in self._inputs:
            raise ValueError(f"unknown input {name!r} (inputs: {self._inputs!r})")
        return self._inputs.index(name)

    def set_input(self, name: str, value: float) -> bool:
        """Set an input (:attr:`osom.Simulator.input_names`) at the next frame; False (nothing
        done) for an input the emergency stop holds while it is on."""
        i = self._input(name)
        return self._live.set_input(i, _input_value(self._inputs, self._input_ranges, name, value))

    def set_rate(self, name: str, rate: float) -> bool:
        """Move an input by ``rate`` (its unit per second of simulated time) at every frame; 0
        holds it.  False (nothing done) while the emergency stop is on."""
        return self._live.set_rate(self._input(name), _real(f"input {name} rate", rate))

    def set_lever(self, lever: str, value: float) -> bool:
        """An operator lever (:data:`LEVERS`): slew, boom or jib as a rate of the controller's
        reference (rad/s of slew, m/s of cylinder stroke), winch as its speed (m/s).  False
        (nothing done) while the emergency stop is on."""
        if lever not in LEVERS:
            raise ValueError(f"lever = {lever!r} is unknown: allowed {sorted(LEVERS)}")
        name, how = LEVERS[lever]
        return (self.set_rate if how == "rate" else self.set_input)(name, value)

    # -- the emergency stop, the sea and the DP ---------------------------------------
    @staticmethod
    def _estop_map(core, case):
        """What the emergency stop holds: each 4/3 valve's and crane vessel's ``hold`` and each
        hydraulic winch's ``estop`` (its brake; to 1),
        the winch speed (to 0), and each lever controller's (ref_offset, ref, meas_f) for the
        follow."""
        inputs, names = core.input_names, core.state_names + core.signal_names
        held = {"valve43": "hold", "crane_vessel": "hold", "winch": "estop"}   # the hydraulic winch's brake
        hold = [inputs.index(f"{c.name}.{held[c.type]}") for c in case.components
                if c.type in held and f"{c.name}.{held[c.type]}" in inputs]
        zero = [inputs.index(n) for n, how in LEVERS.values() if how == "value" and n in inputs]
        follow = []
        for n, how in LEVERS.values():
            ctrl = n.split(".")[0]
            if how == "rate" and n in inputs and f"{ctrl}.ref" in names and f"{ctrl}.meas_f" in names:
                follow += [inputs.index(n), names.index(f"{ctrl}.ref"), names.index(f"{ctrl}.meas_f")]
        return hold, zero, follow

    def estop(self, on: bool = True) -> None:
        """The crane's emergency stop, from the next frame: every 4/3 valve's spool centred
        (its input ``hold`` = 1: only leakage passes, so the cylinders and the slew motor lock
        up to the oil's compliance), every lever let go (rates 0) and the winch speed 0,
        while the vessel, the waves, the DP and the payload keep moving.  While it is on,
        the levers and the inputs it holds refuse new values (they return False), and each
        lever controller's reference is held on its measured position, so ``estop(False)``
        releases without a jump: the valves back under their controllers, which stand where
        the crane stands, the levers at rest.  ``stats()["estop"]`` says the state.

        The ideal crane of :func:`osom.cases.osom_crane` (PID joint torques on its schedules,
        no valves, no levers) is stopped by the crane vessel's input ``hold``: its joints'
        reference filters stand still, so the PIDs bring the joints to rest where the
        references stand (within the reference's lag behind the schedule, a few
        hundredths of a radian at the 0.1 rad/s speed limit); released, the references
        go on towards the schedules at their speed limits."""
        _check_bool("on", on)                     # estop("false") would have engaged it
        hold, zero, follow = self._estop_lists
        self._live.estop(bool(on), hold, zero, follow)

    def set_sea(self, hs: float | None = None, tp: float | None = None, heading: float | None = None,
                ramp: float = 10.0) -> None:
        """Change the sea state while running, ramped over ``ramp`` s of simulated time
        ([0, 1e6]; 0: at the next frame): ``hs`` (m, [0, 25]; 0: calm), ``tp`` (s, [1, 40]) of
        the case's JONSWAP sea and the ``heading`` the waves travel towards (rad from north,
        [-4 pi, 4 pi]: the spreading's centre); None keeps the present value.  A value out of
        its range (:data:`SEA_RANGES`) raises ValueError naming it and the range
        (:func:`check_sea`, the page's one check too).

        Method: the case's components keep their frequencies, phases and wave numbers;
        their amplitudes become a_i sqrt(S_new(w_i) / S_case(w_i)), the new spectrum at the
        same frequencies with the case's bin widths, scaled so that sum a_i^2/2 is the new
        spectrum's m0 over the case's band (so Hs = 4 sqrt(m0)); every direction turns by the
        change of heading.  Amplitudes and directions are blended linearly from the sea as
        it stands to these over the ramp, one step a frame (the solver restarts at each), so
        the elevation changes by at most sum |da_i| / (ramp fps) at a frame.  Limits: the
        frequencies stay those of the case's discretisation (a truly new sea, e.g. a tp far
        from the case's, would need new components: the new spectrum is only sampled where
        the case's components are, and energy outside the case's band is lost); gamma,
        spreading and band stay; a sea built from components or a table takes only a new
        heading.  The Simulator keeps the sea of its last frame after :meth:`stop` (a frame
        the stop drops leaves the sea as it was); its ``case`` does not say so (the
        record's ``stats["live_sea"]`` lists the changes asked; a recording's PREFIX.sea keeps
        each ramp as the run began it, for :func:`replay`).  Refused (ValueError) for a
        calm-water case (no components) and with ``hydro='bem'`` (its excitation is
        bound to the amplitudes at the build)."""
        from . import waves
        sea0 = self._case.sea
        if sea0 is None:
            raise ValueError("set_sea: the case has no sea (calm water has no wave components to ramp; a new sea "
                             "would need new components: build the case with hs > 0)")
        asked = {k: check_sea(k, v) for k, v in (("hs", hs), ("tp", tp), ("heading", heading), ("ramp", ramp))
                 if v is not None}
        ramp = asked.get("ramp", 10.0)
        new = {k: asked.get(k, v) for k, v in self._sea.items()}   # the ones not given: as they stand
        c = sea0.components
        w, a0 = np.asarray(c["omega"]), np.asarray(c["amplitude"])
        if (hs is not None or tp is not None) and (sea0.hs is None or sea0.tp is None):
            raise ValueError("set_sea: hs and tp need a JONSWAP sea (this case's sea is built from a table or "
                             "components); heading alone can change")
        h = new["heading"]
        if sea0.hs is not None:
            hs_n, tp_n, gamma = new["hs"], new["tp"], sea0.gamma
            if hs_n == 0.0:
                a = np.zeros_like(a0)
            else:
                S0, S1 = sea0.spectrum(w), waves.jonswap(w, hs_n, tp_n, gamma)
                a = a0 * np.sqrt(np.divide(S1, S0, out=np.zeros_like(S1), where=S0 > 0))
                m0 = 0.5 * float(np.sum(a * a))
                if not m0 > 0:
                    raise ValueError(f"set_sea: the spectrum with hs = {hs_n!r} m, tp = {tp_n!r} s has no energy at "
                                     "the case's wave frequencies (a new sea would need new components)")
                a *= math.sqrt(waves.spectrum_m0(hs_n, tp_n, gamma, *sea0.band) / m0)
        else:
            a = a0
        d = np.asarray(c["direction"]) + (h - sea0.heading)
        self._live.set_sea(a, d, float(ramp))
        self._sea = new
        self._sea_log.append({"t": self.stats()["t"], "ramp": float(ramp), **new})

    def sea_state(self) -> dict | None:
        """The sea state as last asked (``hs`` m, ``tp`` s, ``heading`` rad the waves travel
        towards from north; the case's until a :meth:`set_sea`, whose ramp may still be
        under way: ``stats()["sea_ramp"]``), None for a calm-water case; ``hs`` and ``tp``
        None for a sea built from a table or components."""
        return None if self._sea is None else dict(self._sea)

    def sea_elevation(self, t: float, x0: float, dx: float, nx: int, y0: float, dy: float, ny: int):
        """The run's wave elevation (m, up) at time ``t`` on the regular grid x_i = x0 + i dx
        (north, m; i < nx), y_j = y0 + j dy (east, m; j < ny), as an (ny, nx) array: the sea
        of the frame that ends at ``t``, however late it is asked (each :meth:`set_sea`
        ramp the run has begun, blended at ``t`` as the solver had it; beyond the last
        frame, as far as the ramps begun so far take it), the same, bit for bit, as a
        replay's (:meth:`Replay.sea_elevation`).  None for a calm-water case."""
        return self._live.sea_grid(*_grid_args(t, x0, dx, nx, y0, dy, ny))

    def set_dp(self, north: float | None = None, east: float | None = None, heading: float | None = None) -> None:
        """The DP's set-point while running, from the next frame: ``north``, ``east`` (m) and
        ``heading`` (rad) in the earth frame (None keeps one); the DP component's inputs
        ``n_ref``, ``e_ref``, ``psi_ref`` become these minus its parameters n_set, e_set,
        psi_set, and its own reference filter moves the vessel there.  ValueError for a case
        without a DP, or a value outside the range of n_set, e_set or psi_set."""
        from .model import component_types
        dp = next((c for c in self._case.components if c.type == "dp"), None)
        if dp is None:
            raise ValueError("set_dp: the case has no DP (no component of type 'dp')")
        spec = {p["name"]: p for p in component_types()["dp"]["params"]}
        for name, v, inp, par in (("north", north, "n_ref", "n_set"), ("east", east, "e_ref", "e_set"),
                                  ("heading", heading, "psi_ref", "psi_set")):
            if v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{name} = {v!r} is not a finite number")
            lo, hi, unit = spec[par]["lo"], spec[par]["hi"], spec[par]["unit"]
            if not lo <= v <= hi:                 # the set-point's range: the C table's for dp.<par>
                raise ValueError(f"{name} = {v!r} {unit} is out of range: allowed [{lo:g}, {hi:g}] {unit} (the "
                                 f"range of {dp.name}.{par}, the set-point the case starts from)")
            self.set_input(f"{dp.name}.{inp}", float(v) - float(dp.params.get(par, 0.0)))

    # -- the clock ------------------------------------------------------------------
    def pause(self) -> None:
        """Stop simulated time (the frame under way completes)."""
        self._live.pause()

    def resume(self) -> None:
        """Go on, in step with the wall clock from now (paused time is not made up)."""
        self._live.resume()

    def step(self) -> None:
        """While paused: compute one frame."""
        self._live.step()

    # -- frames ---------------------------------------------------------------------
    def _frame(self, row) -> Frame:
        nb = len(self._bodies)
        P = row[2:2 + 12 * nb].reshape(nb, 12)
        poses = {n: (P[i, :9].reshape(3, 3).copy(), P[i, 9:].copy()) for i, n in enumerate(self._bodies)}
        sig = dict(zip(self._signals, (float(v) for v in row[2 + 12 * nb:])))
        return Frame(float(row[0]), float(row[1]), poses, sig)

    def frames(self, timeout: float = 1.0):
        """Yield the queued frames, oldest first, waiting up to ``timeout`` s for the next;
        ends when none comes in time or the run has ended.  Ctrl-C stops the run and raises
        ``KeyboardInterrupt`` with ``.results``."""
        try:
            while True:
                got = self._live.pop()
                yield from (self._frame(row) for row in got)
                if len(got):
                    continue
                seen, deadline = self._live.stats()["frames"], _time.monotonic() + timeout
                # short waits, so that Ctrl-C is seen at once
                while self._live.wait(seen, min(0.05, max(0.0, deadline - _time.monotonic()))) <= seen:
                    if not self._live.running or _time.monotonic() >= deadline:
                        yield from (self._frame(row) for row in self._live.pop())
                        return
        except KeyboardInterrupt as e:
            e.results = self.stop()
            raise

    def latest(self) -> Frame | None:
        """The latest frame (None before the first)."""
        row = self._live.latest()
        return None if row is None else self._frame(row)

    def wait_until(self, t: float, timeout: float = 60.0) -> Frame | None:
        """Wait (Ctrl-C stops the run, as in :meth:`frames`) until a frame at simulated time
        >= t or the run ends or ``timeout`` s pass; the latest frame."""
        deadline = _time.monotonic() + timeout
        try:
            while _time.monotonic() < deadline:
                f = self.latest()
                if (f is not None and f.t >= t) or not self._live.running:
                    return f
                self._live.wait(self._live.stats()["frames"], 0.05)
            return self.latest()
        except KeyboardInterrupt as e:
            e.results = self.stop()
            raise

    @property
    def running(self) -> bool:
        """True while the paced run goes (not stopped, not ended at t_end, not failed)."""
        return self._live.running

    def stats(self) -> dict:
        """``frames``, ``dropped`` (by the queue), ``late`` (published after their time:
        missed), ``lag_min`` and ``lag_max`` (s of simulated time), ``t``, ``running``,
        ``paused``, ``estop`` (the emergency stop is on), ``sea_ramp`` (a change of the sea
        state is under way)."""
        return self._live.stats()

    def stop(self) -> Results:
        """Stop (within the solver step under way: the emergency stop), release the
        Simulator and return the Results: one row a frame from the start (every state and
        signal, about 2.7 kB a frame for the crane operation: 240 MB an hour at 25 fps), the
        lag of each frame in ``results.stats["live_lags"]`` (NaN for a single-stepped
        frame), the paced run's ``stats()`` in ``results.stats["live"]``.  The Simulator is
        left where the Results end: the last frame's time, states and inputs (a frame under
        way at the stop is dropped).  Again: the
        same Results.  A solver failure during the run raises :class:`osom.SolverError`
        with them.  A run that ended by itself (at ``t_end``, or a failure) keeps the
        Simulator claimed until this is called (or the handle is dropped)."""
        if self._results is None:
            rec, lags, err, stats = self._live.stop()
            stats["live"] = self._live.stats()
            stats["live_lags"] = lags
            stats["live_sea"] = list(self._sea_log)
            self._results = self._sim._results(self._sim._core, self._case, rec, _time.perf_counter() - self._wall,
                                               stats, None, self._t_start, float(rec[-1, 0]), self._dt)
            self._err = err
        if self._err is not None:
            raise self._error_type(f"{self._err} (case {self._case.name!r}, live run)", float(self._results.data[-1, 0]),
                              self._results)
        return self._results

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._results is None:
            try:
                self.stop()
            except Exception:
                if exc[0] is None:
                    raise
        return False


class Replay:
    """A recorded live session played back in step with the wall clock; made by
    :func:`replay`.  The same frames() / latest() / stats() / pause() / resume() / step() /
    stop() as :class:`Live`, fed from the recording (no solver): frame k of the recording is
    published at w0 + (t_k - t_0) / speed (rebased at each resume), by a Python thread.
    ``stop()`` returns the recorded :class:`osom.Results` (PREFIX.csv)."""

    def __init__(self, prefix, speed: float = 1.0, fps: float = 25.0, queue: int = 256):
        import threading
        from collections import deque
        _check_pace(speed, fps, "recorded")
        self._prefix = str(prefix)
        meta, raw = _recording(self._prefix + ".frames", "frames")
        if meta.get("format") not in _FRAMES_FORMATS:
            raise ValueError(f"{self._prefix}.frames is not a live recording (format {meta.get('format')!r})")
        _check_queue(queue)
        path = self._prefix + ".frames"
        bodies = _head_field(path, meta, "bodies", _names, "a list of body names")
        signals = _head_field(path, meta, "signals", _names, "a list of signal names")
        n = 2 + 12 * len(bodies) + len(signals)
        _head_field(path, meta, "frame_size", lambda v: v == n and type(v) is int,
                    f"2 + 12 x {len(bodies)} bodies + {len(signals)} signals = {n} (numbers a frame)")
        self._sea = _RecordedSea.read(self._prefix, meta.get("sea"))
        whole = len(raw) // (8 * n)                  # a torn last frame is left out
        rows = np.frombuffer(raw[:whole * 8 * n], dtype=float).reshape(whole, n)
        # frames at the replay's rate: the recorded frame at or before each of its times
        if whole:
            t = rows[:, 0]
            want = np.arange(t[0], t[-1] + 1e-9, 1.0 / fps)
            k = np.unique(np.clip(np.searchsorted(t, want + 1e-9) - 1, 0, whole - 1))
            rows = rows[k]
        self._rows = rows
        self._bodies, self._signals = tuple(bodies), tuple(signals)
        self._speed = float(speed)
        self._q = deque(maxlen=queue)
        self._cv = threading.Condition()
        self._k, self._latest, self._dropped = 0, None, 0
        self._paused, self._stopped, self._steps = False, False, 0
        self._w0, self._k0 = _time.monotonic(), 0
        self._results = None
        self._thread = threading.Thread(target=self._run, name="osom-replay", daemon=True)
        self._thread.start()

    def _run(self):
        with self._cv:
            while not self._stopped and self._k < len(self._rows):
                if self._paused and self._steps == 0:
                    self._cv.wait()
                    continue
                if self._paused:
                    self._steps -= 1
                else:
                    due = self._w0 + (self._rows[self._k, 0] - self._rows[self._k0, 0]) / self._speed
                    now = _time.monotonic()
                    if now < due:
                        self._cv.wait(due - now)
                        continue
                row = self._rows[self._k]
                if len(self._q) == self._q.maxlen:
                    self._dropped += 1
                self._q.append(row)
                self._latest = row
                self._k += 1
                self._cv.notify_all()
            self._stopped = True
            self._cv.notify_all()

    _frame = Live._frame

    def sea_elevation(self, t: float, x0: float, dx: float, nx: int, y0: float, dy: float, ny: int):
        """The recorded run's wave elevation (m, up) at time ``t`` on :meth:`Live.sea_elevation`'s
        grid, (ny, nx): the sea the run had over the frame that ends at ``t`` (after each
        ``set_sea``, its ramp as the run blended it), by the sum the live run's carpet takes;
        None for a recording without its sea (format 1, or calm water: the page then shows
        the case's sea)."""
        return None if self._sea is None else self._sea.grid(*_grid_args(t, x0, dx, nx, y0, dy, ny))

    @property
    def bodies(self) -> tuple:
        """The recorded bodies' names (the frames' ``poses``)."""
        return self._bodies

    @property
    def signals(self) -> tuple:
        """The recorded signals' names (the frames' ``signals``)."""
        return self._signals

    def frames(self, timeout: float = 1.0):
        """Yield the queued frames, oldest first, waiting up to ``timeout`` s for the next;
        ends when none comes in time or the recording has ended."""
        while True:
            with self._cv:
                if not self._q:
                    self._cv.wait_for(lambda: self._q or self._stopped, timeout)
                if not self._q:
                    return
                got = list(self._q)
                self._q.clear()
            yield from (self._frame(r) for r in got)

    def latest(self) -> Frame | None:
        """The latest frame (None before the first)."""
        with self._cv:
            return None if self._latest is None else self._frame(self._latest)

    @property
    def running(self) -> bool:
        """True while frames remain to be played and stop() has not been called."""
        return not self._stopped

    def stats(self) -> dict:
        """``frames`` (published), ``total`` (in the recording at this rate), ``dropped``,
        ``t``, ``running``, ``paused``, ``sea_ramp`` (the latest frame's within a recorded
        ramp of the sea); ``late``, ``lag_min``, ``lag_max``, ``estop`` as Live's (no solver
        here: 0, NaN and False)."""
        with self._cv:
            return {"frames": self._k, "total": len(self._rows), "dropped": self._dropped, "late": 0,
                    "lag_min": math.nan, "lag_max": math.nan,
                    "t": float(self._latest[0]) if self._latest is not None else math.nan,
                    "running": not self._stopped, "paused": self._paused, "estop": False,
                    "sea_ramp": self._latest is not None and self._sea is not None
                    and self._sea.ramping(float(self._latest[0]))}

    def pause(self) -> None:
        """Stop the playback's clock at the frame it stands at."""
        with self._cv:
            self._paused = True
            self._cv.notify_all()

    def resume(self) -> None:
        """Go on from the frame it stands at, in step with the wall clock from now."""
        with self._cv:
            if self._paused:
                self._paused, self._steps = False, 0
                self._w0, self._k0 = _time.monotonic(), min(self._k, max(len(self._rows) - 1, 0))
            self._cv.notify_all()

    def step(self) -> None:
        """While paused: publish the next frame."""
        with self._cv:
            if self._paused:
                self._steps += 1
            self._cv.notify_all()

    def stop(self) -> Results:
        """Stop the playback; the recorded Results (PREFIX.csv; a torn last row left out)."""
        with self._cv:
            self._stopped = True
            self._cv.notify_all()
        self._thread.join()
        if self._results is None:
            self._results = Results.from_csv(self._prefix + ".csv")
        return self._results

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False


class _RecordedSea:
    """A recording's PREFIX.sea: the sea's fixed part and its records (t0, ramp, a0, d0, a1,
    d1 each; csrc/core/live.h's opts.sea), the sea of a frame ending at t blended from them
    as the live thread blends it (live.c's sea_frame), so that the grid is the live one's."""

    def __init__(self, head: dict, recs: np.ndarray):
        self.omega, self.phase = np.asarray(head["omega"], float), np.asarray(head["phase"], float)
        self.depth = math.inf if head["depth"] is None else float(head["depth"])
        self.g, self.n, self.recs = float(head["g"]), int(head["n"]), recs
        self._field = (None, None)      # (key, WaveField) of the last frame asked

    @classmethod
    def read(cls, prefix: str, name):
        """None for a recording without its sea (name None: format 1, calm water)."""
        if name is None:
            return None
        from pathlib import Path
        path = Path(prefix + ".frames").with_name(name)
        if not path.is_file():
            raise ValueError(f"replay: {path} not found (the recording's sea, written beside {prefix}.frames)")
        head, raw = _recording(path, "sea")
        if head.get("format") != SEA_FORMAT:
            raise ValueError(f"{path} is not a live recording's sea (format {head.get('format')!r})")
        n = _head_field(path, head, "n", lambda v: type(v) is int and v >= 1, "a whole number >= 1 (wave components)")
        m = _head_field(path, head, "record_size", lambda v: type(v) is int and v == 2 + 4 * n,
                        f"2 + 4 x n = {2 + 4 * n} (numbers a record)")
        for key in ("omega", "phase"):
            _head_field(path, head, key, _numbers(n), f"a list of n = {n} finite numbers")
        _head_field(path, head, "depth", lambda v: v is None or _numbers(1)([v]) and v > 0,
                    "None (deep water) or a depth > 0 m")
        _head_field(path, head, "g", lambda v: _numbers(1)([v]) and v > 0, "a gravity > 0 m/s^2")
        whole = len(raw) // (8 * m)                  # a torn last record is left out
        if whole == 0:
            raise ValueError(f"{path} holds no record of the sea (a recording cut before its start)")
        return cls(head, np.frombuffer(raw[:whole * 8 * m], dtype=float).reshape(whole, m))

    def _at(self, t: float):
        """(record index, blend share) of the frame ending at t: the last record begun
        before t (the first for t at or before the start)."""
        r = max(int(np.searchsorted(self.recs[:, 0], t, side="left")) - 1, 0)
        t0, ramp = self.recs[r, 0], self.recs[r, 1]
        sh = (t - t0) / ramp if ramp > 0 else 1.0
        return r, min(sh, 1.0)

    def ramping(self, t: float) -> bool:
        """a ramp under way at the frame ending at t (live.c's sea_ramp after that frame)"""
        return self._at(t)[1] < 1.0

    def grid(self, t, x0, dx, nx, y0, dy, ny):
        key = self._at(float(t))
        if self._field[0] != key:
            r, sh = key
            n, rec = self.n, self.recs[r]
            a0, d0, a1, d1 = (rec[2 + i * n:2 + (i + 1) * n] for i in range(4))
            amp, dirs = a0 + sh * (a1 - a0), d0 + sh * (d1 - d0)       # as live.c's sea_frame
            self._field = (key, _core.WaveField(self.omega, amp, self.phase, dirs, self.depth, self.g))
        return self._field[1].grid(float(t), float(x0), float(dx), int(nx), float(y0), float(dy), int(ny))


def replay(path, speed: float = 1.0, fps: float = 25.0, queue: int = 256) -> Replay:
    """Play back a live session recorded with ``Simulator.live(..., record=PREFIX)``: ``path``
    is that PREFIX (PREFIX.frames, PREFIX.csv and, in waves, PREFIX.sea: the replay's
    :meth:`Replay.sea_elevation` is the sea the run had, ``set_sea`` ramps included; a
    recording of format 1, made before the sea was kept, shows the case's sea).  ``speed`` recorded seconds a wall second
    ((0, 100]), ``fps`` frames a recorded second ((0, 1000]; frames at the recording's own
    rate or below it: the recorded frame at or before each replay time).  Returns a
    :class:`Replay` with Live's frames() / latest() / stats() / pause() / resume() / step() /
    stop() interface."""
    return Replay(path, speed=speed, fps=fps, queue=queue)
