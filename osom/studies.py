"""The thesis's hydraulic studies (Chapter 6) as functions returning tables.

Each study runs the rigs of :mod:`osom.cases`, computes its metrics from the
results and puts the thesis's figure beside osom's.  Pressures in the tables
are gauge (above the 1 bar tank), in bar, as the thesis reports them.
"""
from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numpy as np

from . import cases
from .model import _real
from .simulator import Simulator

__all__ = ["THESIS", "relief_study", "speed_limit_study", "gain_study", "bulk_modulus_study",
           "payload_study", "max_load", "liftable", "pump_buildup", "lag", "gauge_bar", "tracking_metrics",
           "relief_steady_pressure", "SENSITIVITY_FACTORS", "sensitivity", "sensitivity_base",
           "sensitivity_metrics", "report"]

P_TANK = 1e5

#: figures the thesis reports (Tables 6.1-6.3, sections 6.3-6.5)
THESIS = {
    "relief_maintained_bar": {0.02: 281.6, 0.08: 152.7, 0.082: 149.7},
    "relief_opening_bar": {0.02: 150.0, 0.08: 150.0, 0.082: 144.2},
    "peak_speed": {1.0: (0.585, 0.633), 0.5: (0.451, 0.476)},   # (lift, lower) m/s
    "gain_lag_s": {0.001: 11.0, 0.01: 0.3},
    "bulk_modulus_rel_diff": {"cylinder": 0.0821, "motor": 0.1791},
    "bulk_modulus_mean_diff_bar": {"cylinder": 3.0, "motor": 2.4},
    "max_load_t": 170.0,
    "max_load_theory_t": 192.3,
}


def gauge_bar(p):
    """Absolute pressure ``p`` (Pa, a number or an array) as gauge bar above the 1 bar tank."""
    return (np.asarray(p) - P_TANK) / 1e5


def lag(t, ref, x, levels=np.linspace(0.1, 0.9, 9), t0: float = 0.0, t1: float = np.inf) -> float:
    """Largest delay (s) between the reference reaching a level and x reaching it, over
    levels given as fractions of the reference's range in [t0, t1] (rising phase).

    t, ref, x: arrays of one run (time in s, reference and response in the same unit).
    Returns 0 for a constant reference and inf if x never reaches a level in the window;
    ValueError for a window [t0, t1] that holds none of the run's times."""
    t, ref, x = np.asarray(t), np.asarray(ref), np.asarray(x)
    if not t.ndim == ref.ndim == x.ndim == 1 or not t.size == ref.size == x.size:
        raise ValueError(f"lag: t, ref and x must be 1-d arrays of one length (one run), not of shapes "
                         f"{t.shape}, {ref.shape}, {x.shape}")
    fractions = np.asarray(levels, dtype=float).ravel()
    if not fractions.size or not ((fractions >= 0) & (fractions <= 1)).all():
        raise ValueError(f"lag: levels = {levels!r}: allowed one or more fractions in [0, 1] of the "
                         "reference's range")
    m = (t >= t0) & (t <= t1)
    if not m.any():
        span = f"[{t.min():g}, {t.max():g}] s" if t.size else "no time (no rows)"
        raise ValueError(f"lag: the window t0 = {t0!r} s to t1 = {t1!r} s holds none of the run's times "
                         f"(the run spans {span}): allowed a window t0 <= t1 that overlaps the run")
    t, ref, x = t[m], ref[m], x[m]
    lo, hi = ref.min(), ref.max()
    if hi - lo <= 0:
        return 0.0
    worst = 0.0
    for f in fractions:
        level = lo + f * (hi - lo)
        ir = np.argmax(ref >= level)
        if ref[ir] < level:
            continue
        ix = np.argmax(x >= level)
        if x[ix] < level:
            return math.inf            # never reached within the window
        worst = max(worst, t[ix] - t[ir])
    return worst


def tracking_metrics(res, target: float, t_lift: float = 10.0, t_lower: float = 20.0) -> dict:
    """Metrics of one single-cylinder run (``Results`` of :func:`osom.cases.single_cylinder`):
    target (m) is the lift's end position, t_lift and t_lower (s) the reference's steps.

    Returns a dict: ``peak_speed_lift``, ``peak_speed_lower`` (m/s), ``lag_s`` (:func:`lag`;
    NaN for a run without a row in the lift, as the other means of the lift),
    ``t95_s`` (s from t_lift to 95 % of target; inf if not reached before t_lower), ``x_max``
    (m), and in gauge bar ``p_a_peak_bar``, ``p_a_hold_bar`` (mean of the 2 s before t_lower),
    ``p_acc_mean_bar`` (accumulator, during the lift), ``p_acc_peak_bar`` and ``p_osc_bar``
    (std of chamber A's pressure about its 0.5 s moving mean during the lift)."""
    from .waves import _number
    target = _number("tracking_metrics: target", target, 0.0, math.inf, lo_open=True, hi_open=True, unit="m")
    t_lift = _number("tracking_metrics: t_lift", t_lift, 0.0, math.inf, hi_open=True, unit="s")
    t_lower = _number("tracking_metrics: t_lower", t_lower, t_lift, math.inf, lo_open=True, hi_open=True,
                      unit="s (after t_lift)")
    t, x, v = res.t, res["cylinder.x"], res["cylinder.v"]
    lift = (t >= t_lift) & (t < t_lower)
    lower = t >= t_lower
    reached = np.nonzero(lift & (x >= 0.95 * target))[0]
    pa = res["cylinder.p_a"]
    hold = (t >= t_lower - 2.0) & (t < t_lower)
    # pressure oscillation: std of p_a about its 0.5 s moving mean during the lift
    win = max(1, int(round(0.5 / max(t[1] - t[0], 1e-9)))) if t.size > 1 else 1
    kern = np.ones(win) / win
    pa_l = pa[lift]
    osc = float(np.std(pa_l - np.convolve(pa_l, kern, mode="same"))[()] / 1e5) if pa_l.size > 2 * win else 0.0
    return {
        "peak_speed_lift": float(v[lift].max()) if lift.any() else 0.0,
        "peak_speed_lower": float(-v[lower].min()) if lower.any() else 0.0,
        "lag_s": lag(t, res["controller.ref_f"], x, t0=t_lift, t1=t_lower) if lift.any() else float("nan"),
        "t95_s": float(t[reached[0]] - t_lift) if reached.size else math.inf,
        "x_max": float(x.max()),
        "p_a_peak_bar": float(gauge_bar(pa.max())),
        "p_a_hold_bar": float(gauge_bar(pa[hold].mean())) if hold.any() else float("nan"),
        "p_acc_mean_bar": float(gauge_bar(res["accumulator.p"][lift].mean())) if lift.any() else float("nan"),
        "p_acc_peak_bar": float(gauge_bar(res["accumulator.p"].max())),
        "p_osc_bar": osc,
    }


#: Table 6.5's factors made quantitative: name -> the case parameter perturbed.
#: "pipe inertia" perturbs the pipes' length (inertia rho L / A, and their friction and
#: compliance with it); "pipe friction" the oil's viscosity (the Hagen-Poiseuille and
#: Blasius laws of the pipes; the orifices do not depend on it).
SENSITIVITY_FACTORS = {
    "pump flow": "q_pump",
    "bulk modulus": "fluid.beta",
    "P gain": "kp",
    "friction": "cylinder.friction_b",
    "inner leakage": "cylinder.leakage",
    "valve spring stiffness": "relief.k_spring",
    "accumulator volume": "accumulator_volume",
    "valve nozzle area": "valve.area_max",
    "flow coefficient": "valve.cd",
    "pipe inertia": "pipe_length",
    "pipe friction": "fluid.nu",
}


def sensitivity_metrics(res) -> dict:
    """Metrics of the sensitivity study on the single cylinder (lift 10-20 s to 2 m):
    time to 95 % of the target (inf: not reached in the lift), peak system (accumulator)
    pressure, supply-pressure oscillation amplitude during the lift, and the RMS
    tracking error of the rod against the filtered reference during the lift.  Returns a
    dict: ``t95_s`` (s), ``p_peak_bar`` and ``p_osc_bar`` (bar), ``tracking_rms_m`` (m)."""
    m = tracking_metrics(res, target=2.0)
    t = res.t
    lift = (t >= 10.0) & (t < 20.0)
    err = res["cylinder.x"][lift] - res["controller.ref_f"][lift]
    # supply-pressure oscillation amplitude: half the peak-to-peak of the accumulator
    # pressure during the lift
    pa = res["accumulator.p"][lift]
    osc = float(0.5 * np.ptp(pa) / 1e5) if pa.size else float("nan")
    return {"t95_s": m["t95_s"], "p_peak_bar": m["p_acc_peak_bar"], "p_osc_bar": osc,
            "tracking_rms_m": float(np.sqrt(np.mean(err ** 2))) if err.size else float("nan")}


def sensitivity_base(pipes: bool = True, t_end: float = 25.0):
    """The base case of the sensitivity study: Table 6.2's single cylinder (30 t) with a
    pipe in each working line, an inner leakage of 5e-12 m^3/(s Pa), and the 4/3 valve's
    discharge coefficient at 0.75 (so that +20 % stays below 1).  pipes: the pipe segments;
    t_end (s).  Returns the :class:`osom.Case`."""
    from .cases import single_cylinder
    return single_cylinder(pipes=pipes, t_end=t_end).with_params({"cylinder.leakage": 5e-12, "valve.cd": 0.75})


def sensitivity(base=None, factors: dict | None = None, delta: float = 0.2, executor=None,
                metrics=sensitivity_metrics):
    """One-at-a-time sensitivity (thesis Table 6.5 made quantitative): every factor at
    (1 - delta) and (1 + delta) times its base value, all else at the base.  Runs on a
    local process pool or on ``executor`` (any concurrent.futures.Executor, e.g. a Dask
    client's ``get_executor()``).

    base: the case (default :func:`sensitivity_base`); factors: name -> the parameter it
    perturbs (default :data:`SENSITIVITY_FACTORS`); delta in (0, 1); metrics: a picklable
    function Results -> dict (default :func:`sensitivity_metrics`).  Returns a DataFrame,
    one row per run: factor, parameter, scale, value and the metrics (the base run has
    factor "base").  ValueError for a delta out of range or a factor naming no parameter of
    the case, before any run; failures and Ctrl-C as in :func:`osom.sweep`."""
    from .sweep import run_table
    base = sensitivity_base() if base is None else base
    factors = SENSITIVITY_FACTORS if factors is None else factors
    if not (0 < _real("delta", delta) < 1):
        raise ValueError(f"delta = {delta} is out of range: allowed (0, 1)")
    if not isinstance(factors, Mapping):
        raise ValueError(f"factors = {factors!r}: allowed a dict of factor name -> the parameter it perturbs, "
                         "e.g. {'load': 'cylinder.load'}")
    values = base.params()
    meta, cases = [("base", None, 1.0, None)], [base]
    for name, param in factors.items():
        if param not in values:
            raise ValueError(f"sensitivity factor {name!r}: the case has no parameter {param!r}")
        v0 = values[param]
        if isinstance(v0, bool) or not isinstance(v0, numbers.Real):
            raise ValueError(f"sensitivity factor {name!r}: parameter {param!r} is {v0!r} "
                             f"({type(v0).__name__}), not a number to scale by 1 -/+ delta")
        for s in (1 - delta, 1 + delta):
            meta.append((name, param, s, v0 * s))
            cases.append(base.with_params({param: v0 * s}))     # every error before any run
    return run_table(cases, [dict(factor=f, parameter=p, scale=s, value=v) for f, p, s, v in meta], metrics,
                     executor=executor)


def _df(rows):
    import pandas as pd
    return pd.DataFrame(rows)


def relief_study(t_end: float = 1.0):
    """Table 6.1: three relief valve designs (disc radius 0.02, 0.08 and 0.082 m) under a
    0.1 m^3/s pump, each run for ``t_end`` s.  Returns a DataFrame, one row per design: the
    spring (N/m), opening, maintained (mean of the second half) and peak pressures in gauge
    bar, beside the thesis's."""
    rows = []
    for r, k in [(0.02, None), (0.08, None), (0.082, 3015000.0)]:
        case = cases.relief_valve(r_disc=r, k_spring=k, t_end=t_end)
        res = Simulator(case).run(t_end, 1e-3)
        p = res["relief.p_in"]
        rows.append({
            "r_disc": r, "k_spring": case.component("relief").params["k_spring"],
            "opening_bar": float(gauge_bar(res["relief.p_crack"][0])),
            "maintained_bar": float(gauge_bar(res.window("relief.p_in", 0.5 * t_end, t_end).mean())),
            "peak_bar": float(gauge_bar(p.max())),
            "thesis_opening_bar": THESIS["relief_opening_bar"][r],
            "thesis_maintained_bar": THESIS["relief_maintained_bar"][r],
        })
    return _df(rows)


def relief_steady_pressure(r_disc, k_spring, x0=0.1, q=0.1, cd=0.9, k_flow=0.4, rho=870.0):
    """Independent steady state of the relief poppet (returns gauge Pa): solve
    p A = k (x0 + x) + k_flow rho Q^2 / A_op with Q = cd A_op sqrt(2 p / rho), A_op = 2 pi r x.

    r_disc (m), k_spring (N/m), x0 the spring's pre-compression (m), q the flow (m^3/s), rho
    (kg/m^3); needs scipy."""
    from scipy.optimize import brentq
    from .waves import _number
    for name, v, unit in (("r_disc", r_disc, "m"), ("k_spring", k_spring, "N/m"), ("q", q, "m^3/s"), ("cd", cd, "-"),
                          ("rho", rho, "kg/m^3")):
        _number(f"relief_steady_pressure: {name}", v, 0.0, math.inf, lo_open=True, hi_open=True, unit=unit)
    for name, v, unit in (("x0", x0, "m"), ("k_flow", k_flow, "-")):
        _number(f"relief_steady_pressure: {name}", v, 0.0, math.inf, hi_open=True, unit=unit)
    area = math.pi * r_disc ** 2

    def residual(p):
        aop = q / (cd * math.sqrt(2 * p / rho))
        x = aop / (2 * math.pi * r_disc)
        return p * area - k_spring * (x0 + x) - k_flow * rho * q * q / aop

    if residual(1e5) * residual(1e9) > 0:
        raise ValueError(f"relief_steady_pressure: no steady state between 1 and 10 000 bar for r_disc = {r_disc:g} m, "
                         f"k_spring = {k_spring:g} N/m, x0 = {x0:g} m, q = {q:g} m^3/s")
    return brentq(residual, 1e5, 1e9)


def _some(name, values) -> list:
    """A study's values as a list, or ValueError naming them when they are none or no list
    (a study of none would return an empty table)."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ValueError(f"{name} = {values!r}: allowed a list of values, e.g. [{values!r}]")
    out = list(values)
    if not out:
        raise ValueError(f"{name} = {values!r} holds no values: allowed one or more")
    return out


def speed_limit_study(v_max_values=(1.0, 0.5), **kw):
    """Section 6.3: speed limitation 1 and 0.5 m/s (``v_max_values``) on the 30 t single
    cylinder; ``kw`` go to :func:`osom.cases.single_cylinder`.  Returns a DataFrame, one row
    per limit: :func:`tracking_metrics` beside the thesis's peak speeds (m/s)."""
    rows = []
    v_max_values = _some("speed_limit_study: v_max_values", v_max_values)
    for vm in v_max_values:
        res = Simulator(cases.single_cylinder(v_max=vm, **kw)).run()
        m = tracking_metrics(res, 2.0)
        thesis = THESIS["peak_speed"].get(vm, (math.nan, math.nan))
        rows.append({"v_max": vm, **m, "thesis_peak_lift": thesis[0], "thesis_peak_lower": thesis[1]})
    return _df(rows)


def gain_study(gains=(0.001, 0.005, 0.01, 0.1), **kw):
    """Section 6.3: P gains 0.001 ... 0.1 (``gains``, m^2 of valve opening per m of error)
    on the 30 t single cylinder; ``kw`` go to :func:`osom.cases.single_cylinder`.  Returns a
    DataFrame, one row per gain: :func:`tracking_metrics` beside the thesis's lag (s)."""
    rows = []
    gains = _some("gain_study: gains", gains)
    for kp in gains:
        res = Simulator(cases.single_cylinder(kp=kp, **kw)).run()
        m = tracking_metrics(res, 2.0)
        # velocity oscillation during the lift: std of v about its moving mean
        rows.append({"kp": kp, **m, "thesis_lag_s": THESIS["gain_lag_s"].get(kp, math.nan)})
    return _df(rows)


def _motion_pressures(res, pa_name, t0=10.0, t1=25.0):
    m = (res.t >= t0) & (res.t <= t1)
    pa = gauge_bar(res[pa_name][m])
    return float(pa.mean()), float(pa.max())


def bulk_modulus_study(**kw):
    """Section 6.4: constant vs variable (eq. 6.4) bulk modulus on the cylinder and the swing motor.

    Returns a DataFrame, one row per rig: chamber A's mean and peak pressures over 10-25 s
    (gauge bar) with either modulus, their differences, the variable modulus's minimum and
    mean (GPa), beside the thesis's differences.  ``kw`` is accepted and unused."""
    rows = []
    for rig, make, pname in (("cylinder", cases.single_cylinder, "cylinder.p_a"),
                             ("motor", cases.swing_motor, "motor.p_a")):
        r_c = Simulator(make(variable_beta=False)).run()
        r_v = Simulator(make(variable_beta=True)).run()
        mc, pc = _motion_pressures(r_c, pname)
        mv, pv = _motion_pressures(r_v, pname)
        node = "cyl_a" if rig == "cylinder" else "mot_a"
        m = (r_v.t >= 10) & (r_v.t <= 25)
        rows.append({
            "rig": rig, "mean_const_bar": mc, "mean_var_bar": mv, "peak_const_bar": pc, "peak_var_bar": pv,
            "mean_diff_bar": mv - mc, "rel_diff": (mv - mc) / mc if mc else math.nan,
            "peak_rel_diff": (pv - pc) / pc if pc else math.nan,
            "beta_var_min_GPa": float(r_v[f"{node}.beta"][m].min() / 1e9),
            "beta_var_mean_GPa": float(r_v[f"{node}.beta"][m].mean() / 1e9),
            "thesis_rel_diff": THESIS["bulk_modulus_rel_diff"][rig],
            "thesis_mean_diff_bar": THESIS["bulk_modulus_mean_diff_bar"][rig],
        })
    return _df(rows)


def payload_study(loads=(10e3, 20e3, 30e3, 35e3), variable_beta=True, doubled_at=35e3):
    """Section 6.5: the single cylinder lifting each of ``loads`` (kg) with the accumulator of
    0.2 m^3, then ``doubled_at`` (kg; None for none) again with it doubled (0.4 m^3).
    Returns a DataFrame, one row per run: load (t), accumulator (m^3), :func:`tracking_metrics`."""
    rows = []
    runs = [(l, 0.2) for l in loads] + ([(doubled_at, 0.4)] if doubled_at else [])
    for load, acc in runs:
        res = Simulator(cases.single_cylinder(load=load, variable_beta=variable_beta,
                                              accumulator_volume=acc)).run()
        rows.append({"load_t": load / 1e3, "accumulator_m3": acc, **tracking_metrics(res, 2.0)})
    return _df(rows)


def liftable(load, t_end=20.0, **kw) -> bool:
    """True if the single cylinder lifts ``load`` (kg) to 95 % of its 2 m target before
    t = ``t_end`` (s); ``kw`` go to :func:`osom.cases.single_cylinder`."""
    res = Simulator(cases.single_cylinder(load=load, t_end=t_end, **kw)).run(t_end, 0.05)
    x = res["cylinder.x"]
    return bool(x.max() >= 0.95 * 2.0)


def max_load(lo=100e3, hi=None, tol=2e3, **kw) -> float:
    """Largest liftable load (kg) by bisection (thesis: about 170 t; theory A p_max / g = 192.3 t).

    lo: a liftable lower bracket (kg; ValueError if it is not liftable); hi: the upper
    bracket, by default the heaviest load single_cylinder accepts, what its relief valve
    holds on the piston (182.8 t on the 0.4 m piston), returned if it is liftable; tol: the
    bracket's final width (kg).  ``kw`` go to :func:`liftable`.  ValueError, before any run,
    for a tol that is not a positive width (the bisection would never end) or a bracket
    whose lo is not below hi."""
    for name, v in (("lo", lo), ("hi", hi), ("tol", tol)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Real)):
            raise ValueError(f"max_load: {name} = {v!r} ({type(v).__name__}) is not a number of kg")
    if not (math.isfinite(tol) and tol > 0):
        raise ValueError(f"max_load: tol = {tol!r} kg is out of range: allowed (0, inf) kg, the bracket's "
                         "final width (at 0 or below the bisection never ends)")
    if hi is None:
        table = cases.arguments("single_cylinder")
        args = {name: arg.default for name, arg in table.items()}
        args.update(kw, load=lo)
        hi = table["load"].bounds(args)[1]
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"max_load: the bracket lo = {lo!r} kg, hi = {hi!r} kg is out of range: allowed finite "
                         "loads with lo < hi")
    if not liftable(lo, **kw):
        raise ValueError(f"lo = {lo} kg is not liftable; choose a lower bracket")
    if liftable(hi, **kw):
        return hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if liftable(mid, **kw):
            lo = mid
        else:
            hi = mid
    return lo


def pump_buildup(**kw):
    """Section 6.1: pressure build-up of the pressure-compensated pump (eq. 6.1).  ``kw`` go to
    :func:`osom.cases.variable_pump`.  Returns (case, results)."""
    case = cases.variable_pump(**kw)
    res = Simulator(case).run()
    return case, res


def report() -> str:
    """Chapter 6's studies as markdown tables, osom beside the thesis (used by ``osom studies``):
    relief valve, speed limitation, controller gain, bulk modulus, payload, largest load and
    the pump; not the sensitivity study (Table 6.5, :func:`sensitivity`)."""
    pd_opts = dict(index=False, floatfmt=".4g")

    def md(df):
        try:
            return df.to_markdown(**pd_opts)
        except ImportError:          # tabulate missing: plain text
            return "```\n" + df.to_string(index=False) + "\n```"

    out = ["### Relief valve, Table 6.1 (gauge bar)", md(relief_study())]
    out += ["### Speed limitation, section 6.3 (m/s, s)",
            md(speed_limit_study()[["v_max", "peak_speed_lift", "thesis_peak_lift", "peak_speed_lower",
                                    "thesis_peak_lower", "lag_s", "t95_s"]])]
    out += ["### Controller gain, section 6.3",
            md(gain_study()[["kp", "lag_s", "thesis_lag_s", "t95_s", "x_max", "p_a_peak_bar", "p_a_hold_bar"]])]
    out += ["### Bulk modulus, section 6.4 (chamber A, gauge bar, 10-25 s)", md(bulk_modulus_study())]
    out += ["### Payload, section 6.5 (variable bulk modulus)",
            md(payload_study()[["load_t", "accumulator_m3", "t95_s", "peak_speed_lift", "p_a_hold_bar",
                                "p_acc_mean_bar", "p_a_peak_bar", "p_osc_bar"]])]
    m = max_load(variable_beta=True)
    out += ["### Largest liftable load, section 6.5",
            f"osom: {m / 1e3:.1f} t; bound A p_crack / g with the 0.082 m relief valve (142.7 bar): "
            f"{math.pi * 0.2 ** 2 * 3015000 * 0.1 / (math.pi * 0.082 ** 2) / 9.81 / 1e3:.1f} t; "
            f"thesis simulation {THESIS['max_load_t']} t, thesis theory (150 bar) {THESIS['max_load_theory_t']} t."]
    case, res = pump_buildup()
    p = res["line.p"]
    i = int(np.argmax(p >= 0.99 * (case.args["p_set"] - P_TANK) + P_TANK))
    out += ["### Pressure-compensated pump, section 6.1",
            f"p_set {case.args['p_set'] / 1e5:.0f} bar abs; reached 99 % of the rise at t = {res.t[i]:.3f} s; "
            f"final {p[-1] / 1e5:.3f} bar abs (closed form without accumulator: tests/test_physics.py)."]
    return "\n\n".join(out) + "\n"
