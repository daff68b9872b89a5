"""Operability criteria: named, picklable checks of a run's :class:`osom.Results`.

A criterion reduces the records of one run, over its phase (a time window ``(t0, t1)`` in
simulated seconds, or all of the run), to one number, the run's *extreme*, and holds when
that extreme is at most its ``limit`` (``sense = "max"``) or at least it (``"min"``).

Most criteria are built from *channels*: linear combinations of recorded states and
signals (``Channel``), reduced by a statistic over the window:

``"max"``     the largest value;                       ``"min"``   the smallest value;
``"absmax"``  the largest absolute value;               ``"dev"``   the largest absolute
              deviation from the window's mean (motion about a held pose).

Several channels are either checked each against the same limit (``combine = "each"``:
the worst channel counts) or combined into their Euclidean norm (``"norm"``: e.g. the
horizontal offset of the payload from the crane tip).  The same channels are what the
frequency-domain screening (:mod:`osom.operability.linear`) linearises, so a criterion
with channels has a screening estimate; a :class:`Custom` criterion (any callable) has
none.  ``linear`` says whether the criterion's extreme follows from the linear response
(``True``: screenable in the frequency domain) or involves a nonlinearity that only the
time domain resolves (a slack wire, an end stop, a relief valve, cavitation, thruster
saturation).  The search confirms every criterion in the time domain.

Criteria that depend on the case (the static hook load, the relief settings, the end
stops, the thruster capacities) are resolved for one case by :meth:`Criterion.bind`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

__all__ = ["Channel", "Criterion", "Custom", "WireSlack", "MaxTension", "PayloadSwing", "PayloadVelocity",
           "CraneTipMotion", "EndStops", "ReliefMargin", "Cavitation", "DPPosition", "DPHeading",
           "ThrusterUtilisation", "relief_criteria", "crane_operation_criteria", "bind_all", "moves_end"]

_STATS = ("max", "min", "absmax", "dev")
_SENSES = ("max", "min")


def _finite(name: str, v, unit: str = "") -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, not {type(v).__name__}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} = {x!r} is out of range: allowed a finite number{' ' + unit if unit else ''}")
    return x


def _positive(name: str, v, allow_zero: bool = False) -> float:
    x = _finite(name, v)
    if x < 0 or (x == 0 and not allow_zero):
        raise ValueError(f"{name} = {x!r} is out of range: allowed {'[0' if allow_zero else '(0'}, inf)")
    return x


def _window(window):
    if window is None:
        return None
    try:
        t0, t1 = (float(w) for w in window)
    except (TypeError, ValueError):
        raise ValueError(f"window = {window!r} must be None or a pair (t0, t1) of times in s") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and 0 <= t0 < t1):
        raise ValueError(f"window = {window!r} is out of range: allowed 0 <= t0 < t1 < inf (s)")
    return (t0, t1)


@dataclass(frozen=True)
class Channel:
    """A linear combination of recorded states or signals: ``(sum c_i res[name_i] - offset) / scale``."""

    label: str
    terms: tuple                    # ((name, coefficient), ...)
    scale: float = 1.0
    offset: float = 0.0

    def series(self, res, mask=None) -> np.ndarray:
        """The channel's values over the run's records (those where ``mask`` is true)."""
        x = 0.0
        for name, c in self.terms:
            v = res[name]
            x = x + c * (v if mask is None else v[mask])
        return (np.asarray(x, dtype=float) - self.offset) / self.scale

    def names(self) -> list:
        """The recorded names the channel combines."""
        return [n for n, _ in self.terms]


def _one(name: str, label: str | None = None, scale: float = 1.0, offset: float = 0.0) -> Channel:
    return Channel(label or name, ((name, 1.0),), scale, offset)


def _diff(a: str, b: str, label: str) -> Channel:
    return Channel(label, ((a, 1.0), (b, -1.0)))


@dataclass(frozen=True)
class Criterion:
    """A named check of one run, with its threshold ``limit`` in ``unit``.

    ``channels`` and ``stat`` define the run's extreme (see the module's docstring);
    ``window`` the phase it is taken over (None: the whole run); ``source`` where the
    threshold comes from.  Subclasses fill these in from a few physical arguments and,
    where they depend on the case, in :meth:`bind`."""

    name: str
    limit: float = math.nan
    unit: str = ""
    sense: str = "max"
    stat: str = "max"
    channels: tuple = ()
    combine: str = "each"
    window: tuple | None = None
    linear: bool = True
    source: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"criterion name {self.name!r} must be an identifier (letters, digits, _), "
                             "it names the Dataset variable limit_<name>")
        if self.sense not in _SENSES:
            raise ValueError(f"sense = {self.sense!r} is unknown: allowed 'max' (extreme <= limit), "
                             "'min' (extreme >= limit)")
        if self.stat not in _STATS:
            raise ValueError(f"stat = {self.stat!r} is unknown: allowed " + ", ".join(map(repr, _STATS)))
        if self.combine not in ("each", "norm"):
            raise ValueError(f"combine = {self.combine!r} is unknown: allowed 'each', 'norm'")
        object.__setattr__(self, "window", _window(self.window))

    # -- binding to a case -----------------------------------------------------------
    @property
    def bound(self) -> bool:
        """True once the criterion has a finite limit and what to evaluate (see :meth:`bind`)."""
        return math.isfinite(self.limit) and (bool(self.channels) or type(self).value is not Criterion.value)

    def bind(self, case) -> "Criterion":
        """This criterion with the case-dependent limits and channels filled in."""
        return self

    # -- the time domain -------------------------------------------------------------
    def _mask(self, res):
        if self.window is None:
            return None
        t = res.t
        m = (t >= self.window[0]) & (t <= self.window[1])
        if not m.any():
            raise ValueError(f"criterion {self.name!r}: its window {self.window} s holds no record of the run "
                             f"(t = {t[0]:g}..{t[-1]:g} s)")
        return m

    def _reduce(self, x: np.ndarray) -> float:
        if self.stat == "max":
            return float(np.max(x))
        if self.stat == "min":
            return float(np.min(x))
        if self.stat == "absmax":
            return float(np.max(np.abs(x)))
        return float(np.max(np.abs(x - np.mean(x))))

    def value(self, res) -> float:
        """The run's extreme of this criterion over its window."""
        return self.reduce(self.series(res))

    def series(self, res) -> np.ndarray | None:
        """The channels' records over the window, one row a channel (what :meth:`reduce`
        turns into the extreme); None for a criterion without channels (:class:`Custom`).
        The search predicts a run at another Hs from these (:mod:`osom.operability.search`)."""
        if not self.channels:
            raise ValueError(f"criterion {self.name!r} is not bound to a case: call .bind(case) first")
        m = self._mask(res)
        return np.vstack([c.series(res, m) for c in self.channels])

    def reduce(self, x: np.ndarray) -> float:
        """The extreme of channel records ``x`` (rows as :meth:`series` gives them)."""
        if self.combine == "norm":
            parts = list(x)
            if self.stat == "dev":
                parts = [p - p.mean() for p in parts]
            nrm = np.sqrt(sum(p * p for p in parts))
            return float(np.min(nrm) if self.stat == "min" else np.max(nrm))
        vals = [self._reduce(p) for p in x]
        return max(vals) if self.stat != "min" else min(vals)

    def extreme_so_far(self, res) -> float | None:
        """From the records of a run so far (``res`` up to some time t): a value the whole
        run's extreme (:meth:`value`) is certain to reach or pass in the failing direction
        (at least it for sense 'max', at most it for 'min'), or None when the records give
        none (before the window; a statistic not monotone in time in the failing direction,
        such as stat 'min' for sense 'max'; a :class:`Custom` criterion).  Stats 'max',
        'absmax' (and their norm) only grow and 'min' only falls as the run goes on, so their
        extreme so far is such a value; for 'dev' (the largest distance from the window's
        mean, not known before the window ends) it is half the largest range of a channel so
        far, since no mean is nearer than that to both ends of the range."""
        if any(getattr(type(self), f) is not getattr(Criterion, f) for f in ("series", "value", "reduce")) \
                or not self.channels:
            return None
        if not ((self.sense == "max" and self.stat in ("max", "absmax", "dev"))
                or (self.sense == "min" and self.stat == "min")):
            return None
        t = res.t
        m = np.ones(t.size, dtype=bool) if self.window is None else (t >= self.window[0]) & (t <= self.window[1])
        if not m.any():
            return None
        x = np.vstack([c.series(res, m) for c in self.channels])
        if self.stat == "dev":
            return float(np.max(0.5 * (x.max(axis=1) - x.min(axis=1))))
        return self.reduce(x)

    def holds(self, value: float) -> bool:
        """Whether a value of this criterion is within its limit (<= for 'max', >= for 'min')."""
        return value <= self.limit if self.sense == "max" else value >= self.limit

    def headroom(self, value: float) -> float:
        """How far ``value`` is inside the limit (negative: violated)."""
        return self.limit - value if self.sense == "max" else value - self.limit

    # -- the frequency domain --------------------------------------------------------
    def fd_parts(self) -> list:
        """The groups of channels the screening combines: each group's responses add in
        quadrature (one group per channel, or one group of all for ``combine = 'norm'``),
        with whether both tails count (an absolute value or a deviation)."""
        two = self.stat in ("absmax", "dev") or self.combine == "norm"
        if self.combine == "norm":
            return [(tuple(self.channels), True)]
        return [((c,), two) for c in self.channels]

    def calm_margins(self, res) -> list:
        """Per screening group: the margin to the limit of that group's extreme in the
        calm-water run (the reference the wave response adds to)."""
        m = self._mask(res)
        out = []
        for group, _ in self.fd_parts():
            parts = [c.series(res, m) for c in group]
            if self.combine == "norm":
                if self.stat == "dev":
                    parts = [p - p.mean() for p in parts]
                v = float(np.max(np.sqrt(sum(p * p for p in parts))))
            else:
                v = self._reduce(parts[0])
            out.append(self.headroom(v))
        return out

    def describe(self) -> str:
        """One line: the criterion, its statistic, its window and its limit with the unit."""
        w = "the whole run" if self.window is None else f"t = {self.window[0]:g}..{self.window[1]:g} s"
        rel = "<=" if self.sense == "max" else ">="
        return f"{self.name}: {self.stat} over {w} {rel} {self.limit:g} {self.unit}".strip()

    def fingerprint(self) -> str:
        """What a cached run's value of this criterion depends on."""
        return repr((type(self).__name__, self.name, self.limit, self.sense, self.stat, self.channels,
                     self.combine, self.window))


def _vessel(case):
    """The crane_vessel component of the case (name), or a clear error."""
    for c in case.components:
        if c.type == "crane_vessel":
            return c
    raise ValueError(f"case {case.name!r} has no crane_vessel component (the criterion needs its crane, wire "
                     "and payload signals)")


def _param(case, comp, name):
    return case.params()[f"{comp.name}.{name}"]


@dataclass(frozen=True)
class Custom(Criterion):
    """Any picklable callable ``fn(results) -> float`` against ``limit`` (a finite number,
    required; a module-level function on process pools and Dask; a lambda only with
    threads).  No screening
    estimate: the search brackets it in the time domain alone."""

    fn: Callable | None = None
    linear: bool = False

    def __post_init__(self):
        super().__post_init__()
        if not callable(self.fn):
            raise ValueError(f"Custom criterion {self.name!r}: fn must be a callable results -> float")
        object.__setattr__(self, "limit", _finite("limit", self.limit, "in the unit of fn's value"))

    @property
    def bound(self) -> bool:
        return True

    def value(self, res) -> float:
        return float(self.fn(res))

    def series(self, res):
        return None

    def fd_parts(self) -> list:
        return []

    def calm_margins(self, res) -> list:
        return []

    def fingerprint(self) -> str:
        fn = self.fn
        return repr(("Custom", self.name, self.limit, self.sense, getattr(fn, "__module__", None),
                     getattr(fn, "__qualname__", repr(fn))))


@dataclass(frozen=True)
class WireSlack(Criterion):
    """Wire slack and snap loads: the smallest wire tension stays at least ``fraction`` of
    the static hook load.

    DNV-RP-H103 (April 2011), 3.4.4 "Slack sling criterion": snap loads are avoided when
    the hydrodynamic force does not exceed 0.9 of the static weight, F_hyd <= 0.9
    F_static-min, i.e. the tension never falls below 10 % of the static load (the issue
    quotes the same 10 %; the clause number is from the 2011 edition as we know it: its
    text could not be checked against a copy of the standard here).  ``static_load``
    (N) defaults to the payload's weight in air, ``payload_mass * gravity`` of the crane
    (the hook load of a load held above the water)."""

    name: str = "slack"
    fraction: float = 0.1
    static_load: float | None = None
    unit: str = "N"
    sense: str = "min"
    stat: str = "min"
    linear: bool = False
    source: str = "DNV-RP-H103 (2011) 3.4.4: minimum tension >= 10 % of the static hook load"

    def bind(self, case):
        v = _vessel(case)
        load = self.static_load
        if load is None:
            load = _param(case, v, "payload_mass") * _param(case, v, "gravity")
        load = _positive("static_load", load)
        f = _positive("fraction", self.fraction)
        if f >= 1:
            raise ValueError(f"fraction = {f!r} is out of range: allowed (0, 1) of the static hook load")
        return replace(self, limit=f * load, static_load=load, channels=(_one(f"{v.name}.tension", "tension"),))


@dataclass(frozen=True)
class MaxTension(Criterion):
    """The largest wire tension (any segment) stays within ``dynamic_factor * swl``.

    ``swl`` (N) is the crane's safe working load; ``dynamic_factor`` the dynamic
    amplification its rating allows (1: the SWL already is the dynamic hook load).  The
    check is DNV-ST-N001's lifting capacity check in the form F_dyn = DAF F_static <=
    capacity, with the simulated tension in place of DAF F_static."""

    name: str = "max_tension"
    swl: float | None = None
    dynamic_factor: float = 1.0
    unit: str = "N"
    source: str = "crane SWL x dynamic factor (lifting capacity check, DNV-ST-N001 sec. 16)"

    def bind(self, case):
        if self.swl is None:
            raise ValueError("MaxTension needs swl, the crane's safe working load in N")
        v = _vessel(case)
        lim = _positive("swl", self.swl) * _positive("dynamic_factor", self.dynamic_factor)
        return replace(self, limit=lim, channels=(_one(f"{v.name}.tension_max", "tension_max"),))


@dataclass(frozen=True)
class PayloadSwing(Criterion):
    """The payload's horizontal offset from the crane tip (m): sqrt(dN^2 + dE^2) <= limit."""

    name: str = "swing"
    unit: str = "m"
    stat: str = "absmax"
    combine: str = "norm"
    source: str = "operation-specific (clearances to the structure the load passes)"

    def bind(self, case):
        v = _vessel(case).name
        lim = _positive("limit", self.limit)
        return replace(self, limit=lim, channels=(_diff(f"{v}.payload_N", f"{v}.tip_N", "swing_N"),
                                       _diff(f"{v}.payload_E", f"{v}.tip_E", "swing_E")))


@dataclass(frozen=True)
class PayloadVelocity(Criterion):
    """The payload's vertical velocity (m/s, in the NED frame): |v_D| <= limit (a landing
    or a splash-zone crossing speed)."""

    name: str = "payload_velocity"
    unit: str = "m/s"
    stat: str = "absmax"
    source: str = "operation-specific (landing speed)"

    def bind(self, case):
        v = _vessel(case).name
        lim = _positive("limit", self.limit)
        return replace(self, limit=lim, channels=(_one(f"{v}.payload_vD", "payload_vD"),))


@dataclass(frozen=True)
class CraneTipMotion(Criterion):
    """The crane tip's motion (m) about its mean position over the window: ``direction``
    'vertical' (tip_D), 'horizontal' (the norm of tip_N, tip_E) or 'total' (all three).
    Meant for a phase in which the crane holds its pose."""

    name: str = "tip_motion"
    direction: str = "vertical"
    unit: str = "m"
    stat: str = "dev"
    source: str = "operation-specific (motion at the hook)"

    def bind(self, case):
        v = _vessel(case).name
        lim = _positive("limit", self.limit)
        axes = {"vertical": ("D",), "horizontal": ("N", "E"), "total": ("N", "E", "D")}.get(self.direction)
        if axes is None:
            raise ValueError(f"direction = {self.direction!r} is unknown: allowed 'vertical', 'horizontal', 'total'")
        ch = tuple(_one(f"{v}.tip_{a}", f"tip_{a}") for a in axes)
        return replace(self, limit=lim, channels=ch, combine="norm" if len(ch) > 1 else "each")


@dataclass(frozen=True)
class EndStops(Criterion):
    """Joint end-stop contact: every crane joint stays at least ``margin`` (rad) inside
    its end stops (q_min, q_max of the crane; joints without stops are skipped).  A
    negative extreme means the joint was in its stop (contact)."""

    name: str = "end_stops"
    margin: float = 0.0
    unit: str = "rad"
    sense: str = "min"
    stat: str = "min"
    linear: bool = False
    source: str = "crane geometry (end stops of the case)"

    def bind(self, case):
        v = _vessel(case)
        ch = []
        for j in (1, 2, 3):
            lo, hi = _param(case, v, f"q{j}_min"), _param(case, v, f"q{j}_max")
            q = f"{v.name}.q{j}"
            if lo > -999.0:
                ch.append(Channel(f"q{j}-q{j}_min", ((q, 1.0),), 1.0, lo))
            if hi < 999.0:
                ch.append(Channel(f"q{j}_max-q{j}", ((q, -1.0),), 1.0, -hi))
        if not ch:
            raise ValueError(f"case {case.name!r}: the crane has no end stops to check")
        return replace(self, limit=_finite("margin", self.margin, "rad"), channels=tuple(ch))


def _circuits(case) -> dict:
    """Hydraulic circuits: node name -> set of the non-tank nodes connected to it through
    components (a tank joins nothing)."""
    tanks = {n.name for n in case.nodes if n.tank}
    adj = {n.name: set() for n in case.nodes if not n.tank}
    for c in case.components:
        ports = [p for p in c.ports if p not in tanks]
        for a in ports:
            adj[a].update(p for p in ports if p != a)
    out = {}
    for start in adj:
        seen, todo = {start}, [start]
        while todo:
            for b in adj[todo.pop()]:
                if b not in seen:
                    seen.add(b)
                    todo.append(b)
        out[start] = seen
    return out


def _initial_signal(case, name: str) -> float:
    from ..simulator import Simulator
    sim = Simulator(case)
    return float(sim.signals(sim.t, sim.state)[name])


@dataclass(frozen=True)
class ReliefMargin(Criterion):
    """Every pressure (absolute) of the circuit that relief valve ``valve`` protects stays
    ``margin`` (Pa) below its cracking pressure (the valve's ``p_crack`` signal): the
    circuit is every node connected to the valve's inlet through components, the tank
    excluded, so it includes the actuators' chambers."""

    name: str = ""
    valve: str = ""
    margin: float = 10e5
    unit: str = "Pa"
    linear: bool = False
    source: str = "relief setting of the case less a margin"

    def __post_init__(self):
        if not self.name:
            object.__setattr__(self, "name", f"relief_{self.valve}" if self.valve else "relief")
        super().__post_init__()

    def bind(self, case):
        comp = case.component(self.valve)
        if comp.type != "relief_valve":
            raise ValueError(f"valve = {self.valve!r} is a {comp.type}, not a relief_valve")
        nodes = sorted(_circuits(case)[comp.ports[0]])
        p_crack = _initial_signal(case, f"{self.valve}.p_crack")
        return replace(self, limit=p_crack - _positive("margin", self.margin, allow_zero=True),
                       channels=tuple(_one(f"{n}.p") for n in nodes))


def relief_criteria(case, margin: float = 10e5, window=None) -> list:
    """One :class:`ReliefMargin` per relief valve of the case."""
    return [ReliefMargin(valve=c.name, margin=margin, window=window).bind(case)
            for c in case.components if c.type == "relief_valve"]


@dataclass(frozen=True)
class Cavitation(Criterion):
    """The smallest absolute pressure of every hydraulic node stays at least ``p_min``
    (Pa; default the fluid's ``p_cav``, below which osom's fluid modulus collapses)."""

    name: str = "cavitation"
    p_min: float | None = None
    unit: str = "Pa"
    sense: str = "min"
    stat: str = "min"
    linear: bool = False
    source: str = "fluid.p_cav of the case (where the modelled bulk modulus collapses)"

    def bind(self, case):
        p = case.fluid.p_cav if self.p_min is None else _positive("p_min", self.p_min)
        nodes = [n.name for n in case.nodes if not n.tank]
        if not nodes:
            raise ValueError(f"case {case.name!r} has no hydraulic nodes")
        return replace(self, limit=float(p), p_min=float(p), channels=tuple(_one(f"{n}.p") for n in nodes))


def _dp(case):
    for c in case.components:
        if c.type == "dp":
            return c
    raise ValueError(f"case {case.name!r} has no dp component")


@dataclass(frozen=True)
class DPPosition(Criterion):
    """DP position excursion (m): the vessel origin's horizontal distance from the DP
    set point (n_set, e_set)."""

    name: str = "dp_position"
    unit: str = "m"
    stat: str = "absmax"
    combine: str = "norm"
    source: str = "DP footprint of the operation"

    def bind(self, case):
        v, d = _vessel(case).name, _dp(case)
        p = case.params()
        lim = _positive("limit", self.limit)
        return replace(self, limit=lim, channels=(Channel("N", ((f"{v}.N", 1.0),), 1.0, p[f"{d.name}.n_set"]),
                                       Channel("E", ((f"{v}.E", 1.0),), 1.0, p[f"{d.name}.e_set"])))


@dataclass(frozen=True)
class DPHeading(Criterion):
    """DP heading excursion (rad): |psi - psi_set|."""

    name: str = "dp_heading"
    unit: str = "rad"
    stat: str = "absmax"
    source: str = "DP footprint of the operation"

    def bind(self, case):
        v, d = _vessel(case).name, _dp(case)
        lim = _positive("limit", self.limit)
        return replace(self, limit=lim, channels=(Channel("psi", ((f"{v}.psi", 1.0),), 1.0,
                                               case.params()[f"{d.name}.psi_set"]),))


@dataclass(frozen=True)
class ThrusterUtilisation(Criterion):
    """Thruster saturation: each thruster's thrust over its capacity stays at most
    ``limit`` (default 1: saturation; thrust1, thrust2 the azimuths, thrust3 the tunnel)."""

    name: str = "thrusters"
    limit: float = 1.0
    unit: str = "-"
    stat: str = "absmax"
    linear: bool = False
    source: str = "thruster capacities of the case"

    def bind(self, case):
        d = _dp(case)
        lim = _positive("limit", self.limit)
        p = case.params()
        az, tu = p[f"{d.name}.thrust_azimuth"], p[f"{d.name}.thrust_tunnel"]
        return replace(self, limit=lim, channels=(_one(f"{d.name}.thrust1", "thrust1", az), _one(f"{d.name}.thrust2", "thrust2", az),
                                       _one(f"{d.name}.thrust3", "thrust3", tu)))


def bind_all(criteria, case) -> list:
    """Bind every criterion to the case; names must be unique."""
    out = [c.bind(case) for c in criteria]
    names = [c.name for c in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"criterion names must be unique, repeated: {', '.join(dup)}")
    for c in out:
        if not c.bound:
            raise ValueError(f"criterion {c.name!r} has no limit: give limit=")
    return out


def moves_end(case) -> float:
    """When the case's scheduled moves end: the last breakpoint of every controller's
    schedule (``schedule_t``) and of the crane's own joint schedules, 0 if none."""
    end = 0.0
    for c in case.components:
        for k in ("schedule_t", "q1_t", "q2_t", "q3_t", "winch_t"):
            v = c.params.get(k)
            if v is not None:
                end = max(end, float(np.max(np.atleast_1d(v))))
    return end


def crane_operation_criteria(case, hold: tuple | None = None, lift: tuple | None = None) -> list:
    """A criteria set for :func:`osom.cases.crane_operation`.

    ``lift`` (default 5 s to the end of the run): the wire (DNV-RP-H103's slack
    criterion, 10 %) and each relief setting less 10 bar.  ``hold`` (default from 3 s
    after the last scheduled move, when the reference filters have settled, to the end):
    the payload's swing from the tip (0.5 m), its vertical speed (0.5 m/s), the crane
    tip's vertical motion (0.5 m), the end stops, cavitation (fluid.p_cav, 0.5 bar), the
    DP's position (2 m) and heading (1 deg).  End stops and cavitation are checked in the
    hold only because the crane operation meets both in calm water during its moves:
    the jib rests 0.6 mrad from its upper stop until it folds at 40 s, and its rod side
    falls to 0.014 bar absolute while the boom rises (t = 13 s), the boom's to 0.2 bar
    while the jib folds (42 s), so over the moves either check fails at any Hs.  The
    thresholds are an example of an operation's limits, not a standard's (except the
    slack criterion)."""
    t_end = float(case.t_end)
    settle = moves_end(case) + 3.0
    lift = lift or (5.0, t_end)
    if hold is None:
        if settle > t_end - 5.0:
            raise ValueError(f"the case's moves end at {settle - 3.0:g} s and it ends at t_end = {t_end:g} s: give "
                             f"t_end >= {settle + 5.0:g} s for a hold phase, or hold=(t0, t1)")
        hold = (settle, t_end)
    crit = [WireSlack(window=lift),
            *[ReliefMargin(valve=c.name, window=lift) for c in case.components if c.type == "relief_valve"],
            EndStops(window=hold), Cavitation(window=hold),
            PayloadSwing(limit=0.5, window=hold), PayloadVelocity(limit=0.5, window=hold),
            CraneTipMotion(limit=0.5, window=hold), DPPosition(limit=2.0, window=hold),
            DPHeading(limit=math.radians(1.0), window=hold)]
    return bind_all(crit, case)
