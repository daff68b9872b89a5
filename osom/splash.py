"""Slack wire and snap loads of a lift through the splash zone (issue 18).

The crane vessel reports, per output time, ``slack`` (the number of slack wire segments),
``tension`` (the hook load, N), ``wire_v_snap`` (the elongation rate of the top segment,
m/s: at re-tension the relative velocity v_snap of DNV-RP-H103 4.7) and
``payload_added_mass`` (kg).  From a run's :class:`osom.Results` these functions list the
slack intervals and, at each re-tension, the snap load against the standard's

    F_snap = v_snap sqrt(K (M + A33)),   K = EA / l

(DNV-RP-H103 (2011) 4.7.2; K the wire's stiffness over its paid-out length l, M the
payload's mass, A33 its added mass at that instant).  The sampling is the run's dt_out:
an interval shorter than it may be missed, and v_snap is read at the last slack sample,
so a fine dt_out (1 ms) makes the comparison sharp.  F_snap is the dynamic term: an undamped linear wire under a static
load W (M g less the buoyancy) peaks at W + sqrt(W^2 + F_snap^2), W + F_snap where W << F_snap;
other loads in the pulse (the wire's damping, slamming, drag) are outside the formula;
:func:`snap_peaks_forced` adds the recorded slamming, drag and buoyancy history of the pulse
to the undamped spring (Duhamel's integral).
"""
from __future__ import annotations

import math

import numpy as np

from .params import _real
from .waves import _number

DEG = math.pi / 180

__all__ = ["slack_intervals", "snap_events", "snap_peaks_forced", "simplified_method", "harmonic_amplitude", "phc_params", "ahc_kp_limit", "ahc_kp_with_phc", "regular_wave_hold", "compensation_over_tp",
           "MODES"]


def slack_intervals(res, comp: str = "vessel") -> list:
    """The slack intervals of a run: a list of (t_start, t_end) in seconds, t_start the
    first output time with a slack wire segment and t_end the first taut one after it
    (``math.nan`` if the wire is still slack at the end of the run)."""
    slack = np.asarray(res[f"{comp}.slack"]) > 0
    t = np.asarray(res.t)
    out = []
    i, n = 0, len(t)
    while i < n:
        if slack[i]:
            j = i
            while j < n and slack[j]:
                j += 1
            out.append((float(t[i]), float(t[j]) if j < n else math.nan))
            i = j
        else:
            i += 1
    return out


def _check_wire(fn: str, ea: float, mass: float) -> None:
    """The wire's EA and the payload's mass, checked; ``fn`` names the caller in the error."""
    if not (ea > 0 and mass > 0):
        raise ValueError(f"{fn} needs ea > 0 N and mass > 0 kg, got ea = {ea!r}, mass = {mass!r}")


def _retensions(slack) -> list:
    """(k, end) per re-tension of a slack wire: k its last slack output, end the first slack
    output after it (or the run's length)."""
    out = []
    for k in np.flatnonzero(slack[:-1] & ~slack[1:]):
        nxt = np.flatnonzero(slack[k + 1:])
        out.append((k, k + 1 + (nxt[0] if len(nxt) else len(slack) - k - 1)))
    return out


def snap_events(res, *, ea: float, mass: float, comp: str = "vessel") -> list:
    """One dict per re-tension of a slack wire: ``t`` (s, the first taut output time),
    ``v_snap`` (m/s, the elongation rate at the last slack sample), ``stiffness``
    K = EA / l (N/m), ``added_mass`` (kg), ``f_snap`` (N, DNV-RP-H103 4.7.2's
    v_snap sqrt(K (M + A33))), ``tension_peak`` (N, the largest hook load until the wire
    next goes slack or the run ends) and ``static`` (N, the hook load at the end of the
    run, for comparison).  ``ea`` is the wire's EA (N) and ``mass`` the payload's (kg),
    as given to the case."""
    _check_wire("snap_events", ea, mass)
    slack = np.asarray(res[f"{comp}.slack"]) > 0
    spans = _retensions(slack)
    t = np.asarray(res.t)
    tension = np.asarray(res[f"{comp}.tension"])
    vs = np.asarray(res[f"{comp}.wire_v_snap"])
    length = np.asarray(res[f"{comp}.wire_length"])
    a33 = np.asarray(res[f"{comp}.payload_added_mass"])
    out = []
    for k, end in spans:
        j = k + 1
        K = ea / length[k]
        out.append({"t": float(t[j]), "v_snap": float(vs[k]), "stiffness": float(K), "added_mass": float(a33[k]),
                    "f_snap": float(abs(vs[k]) * math.sqrt(K * (mass + a33[k]))),
                    "tension_peak": float(tension[j:end].max()), "static": float(tension[-1])})
    return out


def snap_peaks_forced(res, *, ea: float, mass: float, comp: str = "vessel") -> list:
    """The peak hook load (N) of each re-tension of :func:`snap_events` (same order) for an
    undamped linear wire that carries splash-zone loads during the pulse: the payload's
    elongation e of the wire (K e = T, K = EA / l) from the last slack sample on obeys

        m e'' + K e = F(t),   m = M + A33 (at re-tension),
        F(t) = M g - F_buoy - F_slam + F_exit - F_drag - m a_tip

    with the run's own recorded loads (``payload_f_*``; a_tip the crane tip's vertical
    acceleration, the second difference of ``tip_D``), e(0) = 0, e'(0) = v_snap.
    Duhamel's integral of the oscillator's impulse response (superposition holds while the
    linear wire is taut) gives, with w = sqrt(K / m),

        e(t) = (v_snap / w) sin wt + (sin wt C(t) - cos wt S(t)) / (m w),
        C(t) = int_0^t F cos w tau d tau,  S(t) = int_0^t F sin w tau d tau

    (trapezoidal sums over the outputs), and the peak is K max e until the wire next goes
    slack.  With F constant (no splash loads, the tip still) it is W + sqrt(W^2 + F_snap^2),
    the undamped spring's closed form.  Left out: the change of A33 during the pulse and the
    wire's inclination (its vertical component is used).  The wire must be undamped
    (wire_c = 0), as DNV-RP-H103 4.7.2's formula assumes, and dt_out fine (1 ms)."""
    _check_wire("snap_peaks_forced", ea, mass)
    col = lambda k: np.asarray(res[f"{comp}.{k}"], dtype=float)     # noqa: E731
    spans = _retensions(col("slack") > 0)
    g = 9.81
    t = np.asarray(res.t, dtype=float)
    tip = col("tip_D")
    a_tip = np.gradient(np.gradient(tip, t), t)
    force = (mass * g - col("payload_f_buoy") - col("payload_f_slam") + col("payload_f_exit")
             - col("payload_f_drag"))
    length, a33, vs = col("wire_length"), col("payload_added_mass"), col("wire_v_snap")
    out = []
    for k, end in spans:
        K, m = ea / length[k], mass + a33[k]
        w = math.sqrt(K / m)
        tau = t[k:end] - t[k]
        F = force[k:end] - m * a_tip[k:end]
        c, s = F * np.cos(w * tau), F * np.sin(w * tau)
        C = np.concatenate([[0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * np.diff(tau))])
        S = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(tau))])
        e = abs(vs[k]) / w * np.sin(w * tau) + (np.sin(w * tau) * C - np.cos(w * tau) * S) / (m * w)
        out.append(float(K * e.max()))
    return out


def harmonic_amplitude(t, y, omega: float, t_from: float = 0.0) -> float:
    """Amplitude of the harmonic at ``omega`` (rad/s) in the series y(t) from ``t_from`` on:
    a least-squares fit of sin, cos, a constant and a linear trend (so a start transient
    cut off by t_from and a slow drift do not count)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    omega = _number("omega", omega, 0.0, math.inf, lo_open=True, hi_open=True, unit="rad/s")
    if t.ndim != 1 or t.shape != y.shape:
        raise ValueError(f"harmonic_amplitude: t and y must be 1-d series of one length, got shapes {t.shape} "
                         f"and {y.shape}")
    m = t >= t_from
    if m.sum() < 8:
        raise ValueError(f"harmonic_amplitude needs at least 8 samples from t_from = {t_from} s, got {m.sum()}")
    if not (np.all(np.isfinite(t[m])) and np.all(np.isfinite(y[m]))):
        raise ValueError(f"harmonic_amplitude: t and y must be finite from t_from = {t_from} s (a NaN or inf "
                         "sample leaves the fit undefined)")
    tt = t[m]
    A = np.c_[np.sin(omega * tt), np.cos(omega * tt), np.ones_like(tt), tt]
    c = np.linalg.lstsq(A, y[m], rcond=None)[0]
    return float(math.hypot(c[0], c[1]))


def phc_params(payload_mass: float, payload_volume: float, period: float = 16.0, stroke: float = 4.0,
               area: float = 0.05, n: float = 1.2, rod_mass: float = 500.0, zeta: float = 0.1,
               rho: float = 1025.0, ca: float = 1.0, g: float = 9.81) -> dict:
    """crane_vessel parameters of a passive heave compensator (phc = 1, csrc/crane/phc.h) for a
    payload held submerged: the gas charged so that the static stroke is the middle of
    `stroke` under the submerged weight (payload_mass - rho V) g, its volume so that the
    payload with its added mass (ca rho V) swings at `period` (s) on the gas spring,
    k_gas = n p A^2 / V = (m + ca rho V) (2 pi / period)^2, its damping the fraction `zeta` of
    critical, 2 zeta sqrt(k_gas (m + ca rho V)).  Every argument is checked (ValueError naming
    it): the masses, ``period``, ``stroke``, ``area``, ``n``, ``rho`` and ``g`` finite and
    > 0, ``payload_volume``, ``zeta`` and ``ca`` finite and >= 0."""
    for name, v, unit in (("payload_mass", payload_mass, "kg"), ("period", period, "s"), ("stroke", stroke, "m"),
                          ("area", area, "m^2"), ("n", n, ""), ("rod_mass", rod_mass, "kg"),
                          ("rho", rho, "kg/m^3"), ("g", g, "m/s^2")):
        _number(name, v, 0.0, math.inf, lo_open=True, hi_open=True, unit=unit)
    for name, v, unit in (("payload_volume", payload_volume, "m^3"), ("zeta", zeta, ""), ("ca", ca, "")):
        _number(name, v, 0.0, math.inf, hi_open=True, unit=unit)
    w = 2 * math.pi / period
    tension = (payload_mass - rho * payload_volume) * g
    if tension <= 0:
        raise ValueError(f"payload_mass = {payload_mass} kg floats in the water (volume {payload_volume} m^3): "
                         "no static stroke")
    p_static = (tension + rod_mass * g) / area + 1e5
    m_eff = payload_mass + ca * rho * payload_volume
    v_static = n * p_static * area ** 2 / (m_eff * w * w)
    v0 = v_static + area * stroke / 2
    return {"phc": 1, "phc_area": area, "phc_gas_volume": v0, "phc_p0": p_static * (v_static / v0) ** n, "phc_n": n,
            "phc_stroke": stroke, "phc_mass": rod_mass, "phc_damping": 2 * zeta * m_eff * w}


def ahc_kp_with_phc() -> float:
    """The AHC's default depth gain with the passive compensator (1/s): half of
    :func:`ahc_kp_limit`, the stable limit of the loop around its gas spring."""
    return 0.5 * ahc_kp_limit()


def ahc_kp_limit(period: float = 16.0, zeta: float = 0.1) -> float:
    """The largest stable AHC depth gain (1/s) with a passive compensator of natural period
    `period` (s) and damping ratio `zeta` in the wire path (phc_params's), the AHC's depth
    estimate including the compensator's stroke.  The winch pays out y' = kp (ref - x), the
    payload x hangs on the gas spring below it, M x'' = k (y - x) + c (y' - x') with
    k = M w^2, c = 2 zeta M w: the loop's characteristic polynomial is
    M s^3 + c s^2 + (k + kp c) s + kp k, stable by Routh-Hurwitz iff c (k + kp c) > M kp k,
    kp < 2 zeta w / (1 - 4 zeta^2) (0.082 1/s at 16 s and 10 %: the crane vessel's default
    0.1 is beyond it; the payload's drag, left out here, adds damping)."""
    if not (period > 0 and 0 < zeta < 0.5):
        raise ValueError(f"ahc_kp_limit: period = {period!r} s must be > 0 and zeta = {zeta!r} in (0, 0.5)")
    w = 2 * math.pi / period
    return 2 * zeta * w / (1 - 4 * zeta * zeta)


def regular_wave_hold(period: float = 8.0, amplitude: float = 1.0, ahc: bool = True, mru_delay: float = 0.0,
                      depth: float = 30.0, payload_mass: float = 20e3, t_end: float = 80.0, phc: bool = False,
                      **params):
    """A case: the Table 3.1 vessel (free, no DP) with the Appendix E crane over the
    starboard side (slew 90, boom 30, jib -30 deg) holding a steel payload (volume
    m / 7850) about `depth` m below the surface in a regular wave of `period` (s) and
    `amplitude` (m) going north (the way the bow points), with or without the winch's
    active heave compensation (a 50 ms winch, MRU delay `mru_delay` s), or with the passive
    compensator of :func:`phc_params` (`phc`, natural period 16 s, 4 m stroke; with `ahc`
    both, the AHC's depth estimate adding the compensator's stroke and its gain half of
    :func:`ahc_kp_limit`).  Extra keyword arguments are crane_vessel parameters."""
    from .model import Case, Component, Fluid, SolverSettings
    from .waves import Sea
    from .params import _check_bool
    period = _number("period", period, 0.0, math.inf, lo_open=True, hi_open=True, unit="s")
    ahc, phc = _check_bool("ahc", ahc), _check_bool("phc", phc)      # "no" would switch it on
    # below the surface, as the docstring says (a negative depth held the payload in the air);
    # the wire is 13 m longer than the depth, within crane_vessel's wire_length (<= 3000 m)
    depth = _number("depth", depth, 0.0, 3000.0 - 13.0, unit="m below the surface")
    payload_mass = _number("payload_mass", payload_mass, 0.0, math.inf, lo_open=True, hi_open=True, unit="kg")
    sea = Sea.from_components([2 * math.pi / period], [amplitude], [0.0], 0.0)
    p = dict(q1_init=90 * DEG, q2_init=30 * DEG, q3_init=-30 * DEG, payload_mass=payload_mass,
             payload_volume=payload_mass / 7850, wire_length=depth + 13.0, ahc=1 if ahc else 0, current_speed=0.0,
             winch_tau=0.05, mru_delay=mru_delay)
    if phc:
        p.update(phc_params(payload_mass, payload_mass / 7850))
        if ahc:
            p["ahc_kp"] = ahc_kp_with_phc()
    p.update(params)
    return Case("regular_wave_hold", [], [Component("crane_vessel", "vessel", params=p)], Fluid(), SolverSettings(),
                t_end=t_end, dt_out=0.05, sea=sea,
                description=f"the crane holding a payload at {depth} m in a regular {period} s wave, AHC {ahc}, "
                            f"PHC {phc}")


MODES = ("off", "passive", "active", "combined")


def compensation_over_tp(periods, amplitude: float = 1.0, mru_delay: float = 0.0, t_end: float = 80.0,
                         modes=("off", "active"), criteria=None) -> dict:
    """The payload's heave amplitude in regular waves of each period (s) of ``periods`` for
    each of ``modes`` (from ``MODES``: 'off' no compensation, 'passive' the gas-spring
    compensator of :func:`phc_params`, 'active' the AHC, 'combined' both; :func:`regular_wave_hold`, harmonic
    amplitudes over the last half of the run): a dict of arrays ``period`` and, per mode,
    its amplitude (m) under the mode's name and, with 'off' among them, ``reduction_<mode>``
    (1 - amplitude / off's).  'active' is also given as ``on`` and ``reduction`` (the
    first study's keys).

    ``criteria``: osom.operability criteria (e.g. ``WireSlack()``, ``MaxTension(swl=...)``),
    each bound to every run and evaluated over its last half (unless it has a window): the
    result then has ``table``, one row per (period, mode, criterion): a dict of lists
    ``period``, ``mode``, ``criterion``, ``value``, ``limit``, ``unit``, ``holds``."""
    from dataclasses import replace
    from .simulator import Simulator
    if isinstance(modes, str):                     # "off" would be the modes 'o', 'f', 'f'
        raise ValueError(f"modes = {modes!r}: allowed a list of {', '.join(MODES)}, e.g. ({modes!r},)")
    modes = tuple(modes)
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        raise ValueError(f"modes = {modes!r}: allowed a non-empty selection of {', '.join(MODES)}")
    try:                                           # "8" would be the period 8 s, 8 no list
        if isinstance(periods, (str, bytes)):
            raise TypeError
        periods = list(periods)
    except TypeError:
        raise ValueError(f"periods = {periods!r}: allowed a list of wave periods in (0, inf) s, e.g. [6, 8, 10]") from None
    if not periods:
        raise ValueError("periods = []: allowed a non-empty list of wave periods in (0, inf) s")
    periods = [_number(f"periods[{i}]", T, 0.0, math.inf, lo_open=True, hi_open=True, unit="s")
               for i, T in enumerate(periods)]        # all checked before the first run
    for i, c in enumerate(criteria or ()):
        if isinstance(c, type) or not all(callable(getattr(c, a, None)) for a in ("bind", "value", "holds")):
            raise ValueError(f"criteria[{i}] = {c!r:.60}: allowed osom.operability criteria (with bind, value and "
                             "holds), e.g. WireSlack()")
    amp = {m: [] for m in modes}
    table = {k: [] for k in ("period", "mode", "criterion", "value", "limit", "unit", "holds")}
    for T in periods:
        for m in modes:
            case = regular_wave_hold(T, amplitude, m in ("active", "combined"), mru_delay, t_end=t_end,
                                     phc=m in ("passive", "combined"))
            r = Simulator(case).run()
            amp[m].append(harmonic_amplitude(r.t, r["vessel.payload_D"], 2 * math.pi / T, t_end / 2))
            for c in criteria or ():
                c = c.bind(case)
                if c.window is None:
                    c = replace(c, window=(t_end / 2, t_end))
                v = c.value(r)
                for k, x in (("period", T), ("mode", m), ("criterion", c.name), ("value", v), ("limit", c.limit),
                             ("unit", c.unit), ("holds", c.holds(v))):
                    table[k].append(x)
    out = {"period": np.array(periods)}
    for m in modes:
        out[m] = np.array(amp[m])
    if "off" in modes:
        for m in modes:
            if m != "off":
                out[f"reduction_{m}"] = 1.0 - out[m] / out["off"]
    if "active" in modes:
        out["on"] = out["active"]
        if "off" in modes:
            out["reduction"] = out["reduction_active"]
    if criteria:
        out["table"] = table
    return out


def simplified_method(*, hs: float, tz: float, mass: float, volume: float, a33: float, cs: float, cd: float,
                      slam_area: float, drag_area: float, waterplane_area: float, depth: float,
                      v_crane_tip: float, a_crane_tip: float, eta_crane_tip: float, v_lowering: float = 0.5,
                      rho: float = 1025.0, g: float = 9.81) -> dict:
    """The characteristic hydrodynamic force of a lift through the splash zone by
    DNV-RP-H103 (2011) 4.3, the simplified method (regular design wave, vertical relative
    motion only, the object small against the wave length; the crane tip's motion given).
    Of the clause numbers, 4.3 (the simplified method) and 4.3.2 (wave periods: the Tz range
    below, whose lower end follows from its guidance note's design wave H_max = 1.8 Hs =
    lambda / 7, lambda = g Tz^2 / (2 pi)) were checked against an excerpt of the 2011 text;
    the others could not be checked, so the parts are named by their subject, not a number.

    Wave kinematics: the characteristic wave amplitude ``zeta_a = 0.9 Hs``
    (the design wave height 1.8 Hs), and at ``depth`` d (m, the still water surface to the
    centre of the submerged part; 0 at the surface)

        v_w = zeta_a (2 pi / Tz) exp(-4 pi^2 d / (Tz^2 g)),
        a_w = zeta_a (2 pi / Tz)^2 exp(-4 pi^2 d / (Tz^2 g)).

    The standard asks for Tz over 8.9 sqrt(Hs / g) <= Tz <= 13 s (the upper 13 s not checked); the result's
    ``tz_range`` gives that range, the function evaluates any Tz > 0.

    Relative velocity: ``v_r = v_c + sqrt(v_ct^2 + v_w^2)`` with v_c the
    lowering speed ``v_lowering`` and v_ct, a_ct, eta_ct the crane tip's characteristic
    single-amplitude vertical velocity, acceleration and motion (``v_crane_tip``,
    ``a_crane_tip``, ``eta_crane_tip``, from the vessel's RAOs); the slamming impact
    velocity ``v_s`` is the same with v_w at the surface (d = 0).

    Forces (N):
      - slamming: ``F_slam = 0.5 rho C_s A_s v_s^2``, ``slam_area`` A_s;
      - varying buoyancy: ``F_rho = rho g dV``,
        ``dV = A_w sqrt(zeta_a^2 + eta_ct^2)``, ``waterplane_area`` A_w the mean waterplane
        area in the surface zone (0 for an object deep under it);
      - mass force:
        ``F_M = sqrt(((M + A33) a_ct)^2 + ((rho V + A33) a_w)^2)``;
      - drag: ``F_D = 0.5 rho C_D A_p v_r^2``, ``drag_area`` A_p;
      - their combination: ``F_hyd = sqrt((F_D + F_slam)^2 + (F_M - F_rho)^2)``.

    The slack sling criterion: ``F_hyd <= 0.9
    F_static_min``, ``F_static_min = M g - rho V g`` the static weight at the position;
    ``margin = 0.9 F_static_min - F_hyd`` (N, >= 0 where the wire stays taut).

    No coefficient is assumed: ``cs`` (C_s), ``cd`` (C_D) and ``a33`` (A33, kg, at the
    position) are the payload's own, as crane_vessel's payload_cs, payload_cd and its
    payload_added_mass signal; ``mass`` M (kg) and ``volume`` V (m^3, displaced at the
    position).  Returns a dict of ``zeta_a``, ``v_w``, ``a_w``, ``v_r``, ``v_s``,
    ``f_slam``, ``f_rho``, ``f_mass``, ``f_drag``, ``f_hyd``, ``f_static_min``,
    ``slack`` (the criterion fails), ``margin`` and ``tz_range``."""
    args = dict(hs=hs, tz=tz, mass=mass, volume=volume, a33=a33, cs=cs, cd=cd, slam_area=slam_area,
                drag_area=drag_area, waterplane_area=waterplane_area, depth=depth, v_crane_tip=v_crane_tip,
                a_crane_tip=a_crane_tip, eta_crane_tip=eta_crane_tip, v_lowering=v_lowering, rho=rho, g=g)
    positive = ("tz", "mass", "rho", "g")
    for k, x in args.items():        # a NumPy scalar or a 0-d array is a number; a bool, a text or an array no
        x = args[k] = _real(f"simplified_method: {k}", x)
        if not (math.isfinite(x) and (x > 0 if k in positive else x >= 0)):
            raise ValueError(f"simplified_method: {k} = {x!r}, allowed a finite number "
                             f"{'> 0' if k in positive else '>= 0'}")
    (hs, tz, mass, volume, a33, cs, cd, slam_area, drag_area, waterplane_area, depth, v_crane_tip, a_crane_tip,
     eta_crane_tip, v_lowering, rho, g) = args.values()
    f_static = (mass - rho * volume) * g
    if f_static <= 0:
        raise ValueError(f"simplified_method: mass = {mass} kg floats with volume = {volume} m^3 "
                         f"(needs mass > rho volume = {rho * volume:g} kg)")
    za = 0.9 * hs
    w = 2 * math.pi / tz
    decay = math.exp(-4 * math.pi ** 2 * depth / (tz * tz * g))
    vw, aw, vw0 = za * w * decay, za * w * w * decay, za * w
    vr = v_lowering + math.hypot(v_crane_tip, vw)
    vs = v_lowering + math.hypot(v_crane_tip, vw0)
    f_slam = 0.5 * rho * cs * slam_area * vs * vs
    f_rho = rho * g * waterplane_area * math.hypot(za, eta_crane_tip)
    f_mass = math.hypot((mass + a33) * a_crane_tip, (rho * volume + a33) * aw)
    f_drag = 0.5 * rho * cd * drag_area * vr * vr
    f_hyd = math.hypot(f_drag + f_slam, f_mass - f_rho)
    margin = 0.9 * f_static - f_hyd
    return {"zeta_a": za, "v_w": vw, "a_w": aw, "v_r": vr, "v_s": vs, "f_slam": f_slam, "f_rho": f_rho,
            "f_mass": f_mass, "f_drag": f_drag, "f_hyd": f_hyd, "f_static_min": f_static, "slack": margin < 0,
            "margin": margin, "tz_range": (8.9 * math.sqrt(hs / g), 13.0)}
