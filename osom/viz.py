"""Plots of the thesis's figure types, drawn from :class:`osom.Results` (chapter 6:
the hydraulic rigs; chapters 3-4: the vessel, its DP and the sea, from an
:class:`osom.waves.Sea`).

    from osom import viz
    fig = viz.plot_cylinder(res, title="30 t, constant bulk modulus")
    viz.save(fig, "out/fig_6_11.png")

matplotlib is imported only when a plot is drawn, so ``import osom`` (and
``import osom.viz``) never pulls it in.  Every function returns the
:class:`matplotlib.figure.Figure` and never calls ``plt.show()``.  Without
``axes`` the figure is a bare ``matplotlib.figure.Figure`` (not registered
with pyplot, so nothing accumulates in pyplot's global state and a notebook
shows it once, as the cell's value or through ``display(fig)``); pass axes
from ``plt.subplots`` to draw into a figure of your own.

Axes use seconds and gauge bar, ``[bar g]`` (pressures in osom are absolute Pa; the
plots show p - 1 bar, above osom's atmosphere and tank pressure, as hydraulic gauges
read and as relief settings are given; only the bulk-modulus curve, a law of the
absolute pressure, keeps absolute bar), metres and degrees for the vessel, kN, kN m
and kW for the DP, with a grid on every panel and a legend for every labelled line: on
its panel, or once, on the top one, for panels that show the same entries (the DP's
commanded and delivered force and moment).

The figures are laid out by matplotlib's constrained layout; :func:`panels` gives
stacked panels on fixed margins instead, three times faster to save (``osom run``
draws into them through each function's ``axes``).
"""
from __future__ import annotations

import numbers
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .results import Results

__all__ = ["animate_scene", "plot_tornado", "plot_cylinder", "plot_motor", "plot_relief", "plot_payload", "plot_bulk_modulus",
           "plot_bulk_modulus_curve", "bulk_modulus", "beta_from_run", "plot_vessel_position",
           "plot_vessel_attitude", "plot_dp", "plot_crane", "plot_hydraulics", "joint_references",
           "plot_spectrum", "plot_wave_elevation", "panels", "save", "P_LIMIT", "P_ATM", "AIR_RATIOS",
           "DP_POWER_LIMIT"]

BAR = 1e5                       # Pa per bar
P_ATM = 1e5                     # Pa, the atmosphere (and tank) gauge pressures are read from
P_LIMIT = 150e5                 # Pa gauge, the thesis's system pressure limit (6.2: p_set above the tank)
AIR_RATIOS = (0.0, 1e-4, 3e-4, 1e-3)   # n = V_gas / V_fluid of Figure 6.10
DP_POWER_LIMIT = 3.5e6          # W, the thrusters' power saturation (Table 3.1)

# signal names of the two actuator rigs: (motion, velocity, chamber A, chamber B)
_ACTUATORS = {
    "cylinder": dict(x="cylinder.x", v="cylinder.v", p_a="cylinder.p_a", p_b="cylinder.p_b",
                     x_label="piston position [m]", v_label="piston velocity [m/s]",
                     what="piston"),
    "motor": dict(x="motor.theta", v="motor.omega", p_a="motor.p_a", p_b="motor.p_b",
                  x_label="swing angle [rad]", v_label="angular velocity [rad/s]",
                  what="motor"),
}


# -- helpers --------------------------------------------------------------------------------
def _figure(nrows: int, figsize=None, sharex: bool = True):
    from matplotlib.figure import Figure

    if figsize is None:
        figsize = (8.0, 2.3 * nrows + 0.8)
    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(nrows, 1, sharex=sharex, squeeze=False)[:, 0]
    return fig, list(axes)


def _axes(axes, n: int, figsize=None):
    """(fig, list of n axes): new ones, or the caller's (one Axes or a sequence of n)."""
    if axes is None:
        return _figure(n, figsize)
    if hasattr(axes, "plot"):           # a single Axes
        axes = [axes]
    axes = list(np.ravel(np.asarray(axes, dtype=object)))
    if len(axes) != n:
        raise ValueError(f"axes has {len(axes)} Axes: this plot needs {n}")
    return axes[0].figure, axes


def panels(nrows: int, figsize=None, title: bool = False):
    """(fig, axes): ``nrows`` stacked panels sharing the time axis on fixed margins (no
    layout engine: saving skips constrained layout's extra pass, about 3x faster), for the
    ``axes`` of the plot functions; ``title`` leaves room for a suptitle.  Sized as the
    plot functions' own figures by default (8 in wide, 2.3 in per panel)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize if figsize is not None else (8.0, 2.3 * nrows + 0.8))
    _margins(fig, nrows, title)
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, list(axes)


def _margins(fig: "Figure", nrows: int, title: bool) -> None:
    """The fixed margins of :func:`panels` (inches), with room for a suptitle if ``title``."""
    w, h = fig.get_size_inches()
    left, right, bottom, top, gap = 0.85, 0.2, 0.5, 0.2 + (0.35 if title else 0.0), 0.15   # inches
    ax_h = (h - top - bottom - (nrows - 1) * gap) / nrows
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        hspace=gap / ax_h)


def _bar(res: "Results", name: str) -> np.ndarray:
    """A pressure signal in gauge bar (p - P_ATM); refuses a signal that is not a pressure in Pa."""
    unit = res.units.get(name)
    if unit != "Pa":
        raise ValueError(f"signal {name!r} has unit {unit!r}, not Pa: it is not a pressure")
    return (np.asarray(res[name]) - P_ATM) / BAR


def _finish(ax: "Axes", ylabel: str, legend: bool = True, **legend_kw) -> None:
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.35)
    if legend and ax.get_legend_handles_labels()[0]:
        legend_kw.setdefault("fontsize", "small")
        legend_kw.setdefault("loc", "best")
        ax.legend(**legend_kw)


def _title(fig: "Figure", title: str | None) -> None:
    if title:
        fig.suptitle(title)


def _kind(res: "Results") -> str:
    for kind, sig in _ACTUATORS.items():
        if sig["x"] in res:
            return kind
    raise ValueError(f"results of case {res.case!r} have neither {_ACTUATORS['cylinder']['x']!r} "
                     f"nor {_ACTUATORS['motor']['x']!r}: not an actuator rig")


def _labelled(results) -> dict:
    """A label -> Results mapping from a mapping, a sequence or one Results."""
    if isinstance(results, Mapping):
        out = dict(results)
    elif hasattr(results, "names") and hasattr(results, "t"):     # one Results
        out = {results.case or "run": results}
    else:
        out = {}
        for i, r in enumerate(results):
            out[f"{r.case or 'run'} #{i}"] = r
    if not out:
        raise ValueError("no results to plot")
    return out


def _ref_lines(ax, res, t, color=None, schedule=True):
    if schedule and "controller.ref" in res:
        ax.plot(t, res["controller.ref"], color="0.55", lw=1.0, ls=":", drawstyle="steps-post",
                label="reference (schedule)")
    if "controller.ref_f" in res:
        ax.plot(t, res["controller.ref_f"], color=color or "k", lw=1.2, ls="--",
                label="reference (filtered)")


# -- actuator rigs (Figures 6.4-6.9, 6.11-6.19) -------------------------------------------------
def _plot_actuator(res, kind, title, axes):
    sig = _ACTUATORS[kind]
    fig, (ax_x, ax_v, ax_p) = _axes(axes, 3)
    t = res.t
    _ref_lines(ax_x, res, t)
    ax_x.plot(t, res[sig["x"]], color="C0", lw=1.6, label=f"measured {sig['what']}")
    _finish(ax_x, sig["x_label"])
    ax_v.plot(t, res[sig["v"]], color="C0", lw=1.4, label=sig["v_label"].split(" [")[0])
    _finish(ax_v, sig["v_label"])
    if "accumulator.p" in res:
        ax_p.plot(t, _bar(res, "accumulator.p"), color="C2", lw=1.4, label="accumulator")
    ax_p.plot(t, _bar(res, sig["p_a"]), color="C3", lw=1.4, label="chamber A")
    ax_p.plot(t, _bar(res, sig["p_b"]), color="C1", lw=1.4, label="chamber B")
    _finish(ax_p, "pressure [bar g]")
    ax_p.set_xlabel("time [s]")
    _title(fig, title)
    return fig


def plot_cylinder(res: "Results", title: str | None = None, axes=None) -> "Figure":
    """Single-cylinder rig (Figures 6.4-6.9, 6.11-6.12, 6.15-6.20), three stacked panels:
    reference (schedule and filtered) and measured piston position [m]; piston
    velocity [m/s]; accumulator and chamber A/B pressures [bar g]."""
    if "cylinder.x" not in res:
        raise ValueError(f"results of case {res.case!r} have no 'cylinder.x': not a cylinder rig")
    return _plot_actuator(res, "cylinder", title, axes)


def plot_motor(res: "Results", title: str | None = None, axes=None) -> "Figure":
    """Swing-motor rig (Figures 6.13-6.14), three stacked panels: reference and
    measured swing angle [rad]; angular velocity [rad/s]; accumulator and
    motor chamber A/B pressures [bar g]."""
    if "motor.theta" not in res:
        raise ValueError(f"results of case {res.case!r} have no 'motor.theta': not a motor rig")
    return _plot_actuator(res, "motor", title, axes)


# -- relief valve (Figures 6.2-6.3) -----------------------------------------------------------
def plot_relief(results_by_label, title: str | None = None, ax=None, p_limit: float = P_LIMIT,
                signal: str = "relief.p_in") -> "Figure":
    """Relief-valve inlet pressure [bar g] against time [s] for each labelled run,
    with the pressure limit (``p_limit``, Pa gauge, default 150 bar) as a dashed line."""
    runs = _labelled(results_by_label)
    fig, (ax,) = _axes(ax, 1, figsize=(8.0, 4.0))
    for i, (label, res) in enumerate(runs.items()):
        ax.plot(res.t, _bar(res, signal), color=f"C{i}", lw=1.5, label=str(label))
    if p_limit is not None:
        ax.axhline(p_limit / BAR, color="k", ls="--", lw=1.0, label=f"limit {p_limit / BAR:g} bar g")
    ax.set_xlabel("time [s]")
    _finish(ax, "inlet pressure [bar g]")
    _title(fig, title)
    return fig


# -- payload study (Figures 6.15-6.20) ------------------------------------------------------
def plot_payload(results_by_label, title: str | None = None, axes=None) -> "Figure":
    """Several single-cylinder runs overlaid, one colour per label, four panels:
    reference (dashed) and measured piston position [m]; velocity [m/s];
    accumulator pressure [bar g]; chamber A (solid) and B (dotted) pressure [bar g]."""
    from matplotlib.lines import Line2D

    runs = _labelled(results_by_label)
    fig, (ax_x, ax_v, ax_acc, ax_p) = _axes(axes, 4)
    for i, (label, res) in enumerate(runs.items()):
        c, t = f"C{i}", res.t
        if "controller.ref_f" in res:
            ax_x.plot(t, res["controller.ref_f"], color=c, lw=0.9, ls="--")
        ax_x.plot(t, res["cylinder.x"], color=c, lw=1.5, label=str(label))
        ax_v.plot(t, res["cylinder.v"], color=c, lw=1.3, label=str(label))
        ax_acc.plot(t, _bar(res, "accumulator.p"), color=c, lw=1.3, label=str(label))
        ax_p.plot(t, _bar(res, "cylinder.p_a"), color=c, lw=1.3)
        ax_p.plot(t, _bar(res, "cylinder.p_b"), color=c, lw=1.0, ls=":")
    _finish(ax_x, "piston position [m]", title="measured (solid), reference (dashed)")
    _finish(ax_v, "piston velocity [m/s]")
    _finish(ax_acc, "accumulator [bar g]")
    style = [Line2D([], [], color="0.3", lw=1.3, label="chamber A"),
             Line2D([], [], color="0.3", lw=1.0, ls=":", label="chamber B")]
    _finish(ax_p, "chamber pressure [bar g]", legend=False)
    ax_p.legend(handles=style, fontsize="small", loc="best")
    ax_p.set_xlabel("time [s]")
    _title(fig, title)
    return fig


# -- bulk modulus (Figures 6.10-6.14) --------------------------------------------------------
def plot_bulk_modulus(res_const: "Results", res_var: "Results", title: str | None = None, axes=None,
                      labels: Sequence[str] = ("constant β", "variable β")) -> "Figure":
    """Constant against variable bulk modulus on the same rig (cylinder or swing
    motor), three panels: reference and both measured motions; chamber A/B
    pressures [bar g] of both runs (constant solid, variable dashed); and the
    difference variable - constant [bar] of each chamber."""
    kind = _kind(res_const)
    if _kind(res_var) != kind:
        raise ValueError("res_const and res_var are runs of different rigs")
    sig = _ACTUATORS[kind]
    lc, lv = labels
    fig, (ax_x, ax_p, ax_d) = _axes(axes, 3)
    t = res_const.t
    _ref_lines(ax_x, res_const, t, schedule=False)
    ax_x.plot(t, res_const[sig["x"]], color="C0", lw=1.5, label=lc)
    ax_x.plot(res_var.t, res_var[sig["x"]], color="C1", lw=1.3, ls="--", label=lv)
    _finish(ax_x, sig["x_label"])
    for ch, c in (("p_a", "C3"), ("p_b", "C0")):
        name = sig[ch]
        chamber = ch[-1].upper()
        pc = _bar(res_const, name)
        pv = _bar(res_var, name)
        ax_p.plot(t, pc, color=c, lw=1.4, label=f"chamber {chamber}, {lc}")
        ax_p.plot(res_var.t, pv, color=c, lw=1.2, ls="--", alpha=0.85, label=f"chamber {chamber}, {lv}")
        pv_on_t = np.interp(t, res_var.t, pv)
        ax_d.plot(t, pv_on_t - pc, color=c, lw=1.2, label=f"chamber {chamber}")
    ax_d.axhline(0.0, color="k", lw=0.8)
    _finish(ax_p, "pressure [bar g]", ncol=2)
    _finish(ax_d, f"Δp ({lv} − {lc}) [bar]")
    ax_d.set_xlabel("time [s]")
    _title(fig, title)
    return fig


def bulk_modulus(p, air_ratio: float = 3e-4, beta_f: float = 1.6e9, beta_wall: float = 200e9) -> np.ndarray:
    """Eq. 6.4 (McCloy and Martin): 1/beta = 1/beta_wall + 1/beta_f + n/(1.4 p), p absolute [Pa]."""
    p = np.asarray(p, dtype=float)
    with np.errstate(divide="ignore"):
        return 1.0 / (1.0 / beta_wall + 1.0 / beta_f + air_ratio / (1.4 * p))


def beta_from_run(res: "Results", node: str) -> tuple[np.ndarray, np.ndarray]:
    """(pressure, bulk modulus) of a node as the solver used them, sorted by pressure [Pa]."""
    p = np.asarray(res[f"{node}.p"], dtype=float)
    beta = np.asarray(res[f"{node}.beta"], dtype=float)
    order = np.argsort(p, kind="stable")
    return p[order], beta[order]


def plot_bulk_modulus_curve(p=None, beta=None, title: str | None = None, ax=None,
                            air_ratios: Sequence[float] = AIR_RATIOS, beta_f: float = 1.6e9,
                            beta_wall: float = 200e9, **line_kw: Any) -> "Figure":
    """Bulk modulus [GPa] against absolute pressure [bar] (Figure 6.10).

    p: pressures [Pa], default 1..170 bar.  beta: None draws eq. 6.4 for each
    of ``air_ratios``; an array (same length as p) draws one curve; a mapping
    label -> array (on p) or label -> (p_i, beta_i) draws one curve each, for
    example ``{"n = 3e-4 (solver)": viz.beta_from_run(res, "line")}``.
    Extra keywords go to ``Axes.plot`` (``marker="o", ls="none"`` for points)."""
    fig, (ax,) = _axes(ax, 1, figsize=(7.5, 4.5))
    p = np.linspace(1e5, 170e5, 400) if p is None else np.asarray(p, dtype=float)
    if beta is None:
        curves = {f"n = {n:g}": (p, bulk_modulus(p, n, beta_f, beta_wall)) for n in air_ratios}
    elif isinstance(beta, Mapping):
        curves = {}
        for label, b in beta.items():
            if isinstance(b, tuple) and len(b) == 2:
                curves[str(label)] = (np.asarray(b[0], float), np.asarray(b[1], float))
            else:
                curves[str(label)] = (p, np.asarray(b, float))
    else:
        curves = {line_kw.pop("label", "β"): (p, np.asarray(beta, float))}
    for label, (pi, bi) in curves.items():
        if pi.shape != bi.shape:
            raise ValueError(f"curve {label!r}: {pi.size} pressures but {bi.size} bulk moduli")
        ax.plot(pi / BAR, bi / 1e9, label=label, **line_kw)
    ax.set_xlabel("absolute pressure [bar]")
    _finish(ax, "bulk modulus [GPa]")
    _title(fig, title)
    return fig


# -- vessel and DP (Figure 3.1, Figures 4.22-4.25 and 4.32-4.35) ------------------------------
def _need(res: "Results", names: Sequence[str], what: str) -> None:
    missing = [n for n in names if n not in res]
    if missing:
        raise ValueError(f"results of case {res.case!r} have no {missing[0]!r}: not {what}")


def plot_vessel_position(res: "Results", title: str | None = None, axes=None,
                         limit: float | None = None, limit_label: str | None = None) -> "Figure":
    """Position of the body origin o_b (midship, centreline, calm waterline; the COG
    when the CG offsets are zero), two panels: north N, east E and down D [m]
    against time; the horizontal excursion sqrt(N^2 + E^2) [m] from the origin of
    {n} (the start position and DP set point in osom's cases).  ``limit`` [m]
    draws a dashed line on the excursion panel (for example a station-keeping
    goal), labelled ``limit_label``."""
    _need(res, ("vessel.N", "vessel.E", "vessel.D"), "a vessel run")
    fig, (ax_p, ax_h) = _axes(axes, 2)
    t = res.t
    n, e, d = (np.asarray(res[f"vessel.{k}"], dtype=float) for k in "NED")
    ax_p.plot(t, n, color="C0", lw=1.3, label="north N")
    ax_p.plot(t, e, color="C1", lw=1.3, label="east E")
    ax_p.plot(t, d, color="C2", lw=1.1, label="down D (heave)")
    _finish(ax_p, "position of o_b [m]", ncol=3)
    h = np.hypot(n, e)
    ax_h.plot(t, h, color="C3", lw=1.3, label=f"√(N² + E²), max {h.max():.2f} m")
    if limit is not None:
        ax_h.axhline(limit, color="k", ls="--", lw=1.0, label=limit_label or f"{limit:g} m")
    ax_h.set_ylim(bottom=0.0)
    _finish(ax_h, "horizontal excursion [m]")
    ax_h.set_xlabel("time [s]")
    _title(fig, title)
    return fig


def plot_vessel_attitude(res: "Results", title: str | None = None, axes=None) -> "Figure":
    """Roll phi, pitch theta and yaw psi [deg] against time, three panels; the yaw
    panel also shows the DP's heading reference (dashed) when the run has a DP."""
    _need(res, ("vessel.phi", "vessel.theta", "vessel.psi"), "a vessel run")
    fig, axs = _axes(axes, 3)
    t = res.t
    for ax, (k, label, c) in zip(axs, (("phi", "roll φ", "C0"), ("theta", "pitch θ", "C1"),
                                      ("psi", "yaw ψ", "C2"))):
        y = np.degrees(np.asarray(res[f"vessel.{k}"], dtype=float))
        ax.plot(t, y, color=c, lw=1.3, label=label)
        if k == "psi" and "dp.psi_d" in res:
            ax.plot(t, np.degrees(res["dp.psi_d"]), color="k", lw=1.0, ls="--", label="DP reference ψ_d")
        _finish(ax, f"{label.split()[0]} [deg]")
    axs[-1].set_xlabel("time [s]")
    _title(fig, title)
    return fig


def plot_dp(res: "Results", title: str | None = None, axes=None,
            power_limit: float | None = DP_POWER_LIMIT) -> "Figure":
    """The DP's commanded (PID, dashed) against delivered (thrusters, solid) surge
    force X [kN], sway force Y [kN] and yaw moment N [kN m] (one legend for the three, on
    the surge panel), and the thrusters'
    total power [kW] on an axis scaled to it.  The power limit (default 3.5 MW,
    Table 3.1) is drawn dashed when the power comes within a quarter of it, and else
    named in the legend (a 3.5 MW line would flatten kilowatts into the axis)."""
    _need(res, ("dp.x_cmd", "dp.x_thr", "dp.y_cmd", "dp.y_thr", "dp.n_cmd", "dp.n_thr", "dp.power"),
          "a run with DP")
    fig, (ax_x, ax_y, ax_n, ax_w) = _axes(axes, 4)
    t = res.t
    for ax, k, name, unit in ((ax_x, "x", "surge force X", "kN"), (ax_y, "y", "sway force Y", "kN"),
                              (ax_n, "n", "yaw moment N", "kN m")):
        ax.plot(t, np.asarray(res[f"dp.{k}_cmd"]) / 1e3, color="0.45", lw=1.0, ls="--", label="commanded")
        ax.plot(t, np.asarray(res[f"dp.{k}_thr"]) / 1e3, color="C0", lw=1.3, label="delivered")
        _finish(ax, f"{name} [{unit}]", legend=ax is ax_x, ncol=2)      # the same two entries: one legend
    power = np.asarray(res["dp.power"]) / 1e3
    near = power_limit is not None and power.size and np.nanmax(power) >= 0.25 * power_limit / 1e3
    off = f" (limit {power_limit / 1e6:g} MW, off this scale)" if power_limit is not None and not near else ""
    ax_w.plot(t, power, color="C3", lw=1.3, label="total power" + off)
    if near:
        ax_w.axhline(power_limit / 1e3, color="k", ls="--", lw=1.0,
                     label=f"limit {power_limit / 1e6:g} MW")
    ax_w.set_ylim(bottom=0.0)
    _finish(ax_w, "thruster power [kW]")
    ax_w.set_xlabel("time [s]")
    _title(fig, title)
    return fig


def joint_references(case, res: "Results", component: str = "vessel") -> dict:
    """The reference each crane joint follows: joint k (1 slew, 2 boom, 3 jib) -> (angle
    [rad] per record, the signal it comes from).

    With ``actuation = 0`` the crane_vessel's own filtered schedules (``vessel.q1_ref_f``..).
    With ``actuation = 1`` the hydraulics move the joints and those schedules are unused:
    the references are the position controllers' (``<ctrl>.ref_f``) of the actuators linked
    to the crane.  A swing motor's controller works on the slew angle itself (rad); a joint
    cylinder's on its rod extension x = L - l_closed (m), turned into the joint angle by
    the triangle of eq. 5.23, L^2 = l_b1^2 + l_b2^2 - 2 l_b1 l_b2 cos(b0 + sign q), so
    q = (arccos((l_b1^2 + l_b2^2 - L^2) / (2 l_b1 l_b2)) - b0) / sign (one-valued while
    b0 + sign q stays within 0..180 deg, as a cylinder's triangle does)."""
    from .circuit import param
    vessel = case.component(component)
    if int(param(vessel, "actuation")) != 1:
        return {k: (np.asarray(res[f"{component}.q{k}_ref_f"]), f"{component}.q{k}_ref_f")
                for k in (1, 2, 3) if f"{component}.q{k}_ref_f" in res}
    acts = {a.name: a for a in case.components
            if a.type in ("joint_cylinder", "joint_motor") and component in a.links}
    out = {}
    for ctrl in case.components:
        act = acts.get(ctrl.links[0]) if ctrl.type == "controller" and ctrl.links else None
        if act is None or f"{ctrl.name}.ref_f" not in res:
            continue
        ref = np.asarray(res[f"{ctrl.name}.ref_f"], dtype=float)
        if act.type == "joint_motor":
            out[1] = (ref, f"{ctrl.name}.ref_f")
            continue
        l1, l2, b0, sign, l0 = (float(param(act, n)) for n in ("l_b1", "l_b2", "b0", "sign", "l_closed"))
        length = ref + l0
        cos_b = np.clip((l1 * l1 + l2 * l2 - length * length) / (2 * l1 * l2), -1.0, 1.0)
        out[int(param(act, "joint"))] = ((np.arccos(cos_b) - b0) / sign, f"{ctrl.name}.ref_f")
    return out


def plot_crane(res: "Results", title: str | None = None, axes=None, component: str = "vessel",
               case=None) -> "Figure":
    """The crane on the vessel: joint angles q1 (slew), q2 (boom), q3 (jib) [deg] with the
    references they follow (dashed, :func:`joint_references`: the crane's own schedules, or
    in hydraulic actuation the position controllers'), the wire tension (hook load) [kN],
    and the payload's horizontal offset from the jib tip [m] (its swing), four panels.
    ``case``: the case that was run (default: rebuilt from ``res.provenance``; without
    either, no references are drawn)."""
    c = component
    _need(res, (f"{c}.q1", f"{c}.q2", f"{c}.q3", f"{c}.tension"), "a crane_vessel run")
    if case is None and res.provenance.get("factory"):
        from .provenance import to_case
        try:
            case = to_case(res.provenance)
        except ValueError:                      # another osom built it differently: no references
            case = None
    refs = joint_references(case, res, c) if case is not None else {}
    fig, (ax_q, ax_t, ax_s, ax_d) = _axes(axes, 4)
    t = res.t
    for k, label, col in ((1, "slew q1", "C0"), (2, "boom q2", "C1"), (3, "jib q3", "C2")):
        ax_q.plot(t, np.degrees(res[f"{c}.q{k}"]), color=col, lw=1.3, label=label)
        if k in refs:
            ref, source = refs[k]
            who = "schedule" if source.startswith(f"{c}.") else source.split(".")[0]
            ax_q.plot(t, np.degrees(ref), color=col, lw=0.9, ls="--", label=f"ref. {who}")
    _finish(ax_q, "joint angle [deg]", ncol=3)
    ax_t.plot(t, np.asarray(res[f"{c}.tension"]) / 1e3, color="C3", lw=1.3, label="wire tension")
    _finish(ax_t, "hook load [kN]")
    if f"{c}.payload_N" in res:
        ax_s.plot(t, res[f"{c}.payload_N"] - res[f"{c}.tip_N"], lw=1.3, label="north")
        ax_s.plot(t, res[f"{c}.payload_E"] - res[f"{c}.tip_E"], lw=1.3, label="east")
        _finish(ax_s, "payload - tip [m]", ncol=2)
        ax_d.plot(t, res[f"{c}.payload_D"], color="C4", lw=1.3, label="payload depth (z down)")
        ax_d.plot(t, -np.asarray(res[f"{c}.sea_elevation"]) if f"{c}.sea_elevation" in res else 0 * t,
                  color="0.5", lw=0.8, label="surface at o_b")
        _finish(ax_d, "down [m]", ncol=2)
    ax_d.set_xlabel("time [s]")
    _title(fig, title)
    return fig


def plot_hydraulics(res: "Results", case, title: str | None = None, axes=None) -> "Figure":
    """The hydraulic circuit of a run (:func:`osom.circuit.circuit` of ``case``), four panels:

    * supply pressures [bar g], each with the cracking pressure of the relief valve that
      guards it (dashed, its ``p_crack``: the limit the supply is held under);
    * the actuators' chamber pressures [bar g], A solid and B dashed;
    * the 4/3 valves' spool positions u / area_max [-] (+1: P->A and B->T fully open,
      -1: P->B and A->T; the command ``u`` clipped to the spool's stroke);
    * flows [l/s]: the pumps' (solid), the relief valves' to tank (dashed) and the
      bypass compensators' (dotted).

    A panel the circuit has nothing for says so.  Raises ValueError for a case without
    hydraulics."""
    from .circuit import circuit, param

    circ = circuit(case)
    if not circ:
        raise ValueError(f"case {case.name!r} has no hydraulic circuit (no pump, supply or actuator)")
    fig, (ax_s, ax_c, ax_u, ax_q) = _axes(axes, 4)
    t = res.t
    for i, node in enumerate(circ.supplies):
        col = f"C{i}"
        if f"{node}.p" in res:
            ax_s.plot(t, _bar(res, f"{node}.p"), color=col, lw=1.3, label=node)
        for r in circ.relief_of.get(node, ()):
            if f"{r.name}.p_crack" in res:
                ax_s.plot(t, _bar(res, f"{r.name}.p_crack"), color=col, lw=1.0, ls="--", label=f"{r.name} opens")
    _finish(ax_s, "supply [bar g]", ncol=2)
    for i, a in enumerate(circ.actuators):
        col = f"C{i}"
        for ch, ls in (("a", "-"), ("b", "--")):
            if f"{a.name}.p_{ch}" in res:
                ax_c.plot(t, _bar(res, f"{a.name}.p_{ch}"), color=col, lw=1.2, ls=ls, label=f"{a.name} {ch.upper()}")
    _finish(ax_c, "chambers [bar g]", ncol=3)
    reach = 0.05
    for i, v in enumerate(circ.valves):
        if f"{v.name}.u" in res:
            pos = np.clip(np.asarray(res[f"{v.name}.u"], dtype=float) / float(param(v, "area_max")), -1.0, 1.0)
            ax_u.plot(t, pos, color=f"C{i}", lw=1.2, label=v.name)
            reach = max(reach, float(np.nanmax(np.abs(pos))) if pos.size else 0.0)
    ax_u.set_ylim(-1.15 * reach, 1.15 * reach)           # symmetric: opening either way reads alike
    _finish(ax_u, "spool u/area_max [-]", ncol=3)
    for comps, ls in ((circ.pumps, "-"), (circ.reliefs, "--"), (circ.compensators, ":")):
        for i, x in enumerate(comps):
            if f"{x.name}.q" in res:
                ax_q.plot(t, 1e3 * np.asarray(res[f"{x.name}.q"]), color=f"C{i}", lw=1.2, ls=ls, label=x.name)
    _finish(ax_q, "flow [l/s]", ncol=3)
    for ax, what in ((ax_s, "no supply node"), (ax_c, "no actuators"), (ax_u, "no 4/3 valves"),
                     (ax_q, "no pumps or valves")):
        if not ax.get_lines():
            ax.text(0.5, 0.5, what, transform=ax.transAxes, ha="center", va="center", color="0.5")
    ax_q.set_xlabel("time [s]")
    _title(fig, title)
    return fig


def animate_scene(sim, res: "Results", every: int = 5, carpet=(200.0, 100.0, 20, 10), figsize=(8, 6),
                  interval: float | None = None, view=(25.0, -60.0), zoom: float = 1.0):
    """A 3D matplotlib animation of the scene (hull, crane links, payload, wire and sea)
    for notebooks, drawn from a run's records: the bodies' meshes from the C name table
    (``sim._core.meshes()``) moved by ``sim.poses`` at every ``every``-th record.

    Returns a ``matplotlib.animation.FuncAnimation``: in a notebook show it with
    ``IPython.display.HTML(anim.to_jshtml())`` (no ffmpeg needed) or
    ``anim.to_html5_video()`` (ffmpeg); save a GIF with
    ``anim.save("scene.gif", writer=matplotlib.animation.PillowWriter(fps=10))``.
    Coordinates: x north, y west, z up, like the VTF and ParaView files."""
    import matplotlib.animation as animation
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    S = np.diag([1.0, -1.0, -1.0])
    meshes = sim._core.meshes()
    idx = np.arange(0, len(res.t), max(1, int(every)))
    fig = Figure(figsize=figsize)
    ax = fig.add_subplot(projection="3d")
    colours = {"hull": "#8a98a8", "column": "#e8a33d", "boom": "#f0b400", "jib": "#f0c800", "payload": "#c0392b"}
    polys = {}
    for name, (nodes, tri, quad) in meshes.items():
        faces = [f for f in tri] + [f for f in quad]
        pc = Poly3DCollection([], facecolor=colours.get(name.split(".")[-1], "0.6"), edgecolor="none", alpha=1.0)
        ax.add_collection3d(pc, autolim=False)
        polys[name] = (pc, nodes @ S.T, faces)
    sea, grid = getattr(sim.case, "sea", None), None
    if sea is not None and carpet and carpet[0] > 0:
        L, W, nx, ny = carpet
        x = np.linspace(-L / 2, L / 2, int(nx) + 1)
        y = np.linspace(-W / 2, W / 2, int(ny) + 1)
        X, Y = np.meshgrid(x, y)
        grid = (X, Y, Poly3DCollection([], facecolor="#3a7bd5", edgecolor="#2a5ba5", linewidth=0.2, alpha=0.45))
        ax.add_collection3d(grid[2], autolim=False)
    wire = Line3DCollection([[(0, 0, 0), (0, 0, 0)]], colors="k", linewidths=1.0)
    ax.add_collection3d(wire, autolim=False)
    names = list(sim.state_names)
    has_wire = "vessel.payload_N" in names

    def frame(k):
        i = idx[k]
        P = sim.poses(res.t[i], res.states[i])
        for name, (pc, nodes, faces) in polys.items():
            R, r = P[name]
            w = nodes @ (S @ R @ S).T + S @ r
            pc.set_verts([w[f] for f in faces])
        if grid is not None:
            X, Y, pc = grid
            x0, y0 = P[next(iter(P))][1][:2]
            Z = sea.elevation(X.ravel() + x0, Y.ravel() + y0, res.t[i]).reshape(X.shape)
            Xw, Yw, Zw = X + x0, -(Y + y0), Z
            quads = [[(Xw[a, b], Yw[a, b], Zw[a, b]), (Xw[a, b + 1], Yw[a, b + 1], Zw[a, b + 1]),
                      (Xw[a + 1, b + 1], Yw[a + 1, b + 1], Zw[a + 1, b + 1]), (Xw[a + 1, b], Yw[a + 1, b], Zw[a + 1, b])]
                     for a in range(X.shape[0] - 1) for b in range(X.shape[1] - 1)]
            pc.set_verts(quads)
        if has_wire:
            tip = np.array([res[f"vessel.tip_{c}"][i] for c in "NED"])
            pay = np.array([res[f"vessel.payload_{c}"][i] for c in "NED"])
            wire.set_segments([[S @ tip, S @ pay]])
        ax.set_title(f"t = {res.t[i]:.1f} s")
        return []

    # a fixed box around the vessel's start, equal scales
    P0 = sim.poses(res.t[0], res.states[0])
    c0 = S @ P0[next(iter(P0))][1]
    half = 60.0 / zoom
    ax.set_xlim(c0[0] - half, c0[0] + half)
    ax.set_ylim(c0[1] - half, c0[1] + half)
    ax.set_zlim(-half / 2, half / 2)
    ax.set_box_aspect((2, 2, 1))
    ax.view_init(*view)
    ax.set_xlabel("north [m]")
    ax.set_ylabel("west [m]")
    ax.set_zlabel("up [m]")
    dt = (res.t[idx[1]] - res.t[idx[0]]) if len(idx) > 1 else 0.1
    anim = animation.FuncAnimation(fig, frame, frames=len(idx), interval=1000 * dt if interval is None else interval,
                                   blit=False)
    return anim


def plot_tornado(df, metric: str, title: str | None = None, ax=None) -> "Figure":
    """Tornado chart of a one-at-a-time sensitivity study (``osom.studies.sensitivity``):
    for each factor the change of ``metric`` from the base run at -delta (left colour) and
    +delta (right colour), sorted by the larger effect.  A non-finite value (a target not
    reached) draws no bar."""
    base = float(df.loc[df.factor == "base", metric].iloc[0])
    rows = []
    for f, g in df[df.factor != "base"].groupby("factor", sort=False):
        lo, hi = g.loc[g.scale < 1, metric], g.loc[g.scale > 1, metric]
        lo = float(lo.iloc[0]) - base if len(lo) else float("nan")
        hi = float(hi.iloc[0]) - base if len(hi) else float("nan")
        rows.append((f, lo if np.isfinite(lo) else 0.0, hi if np.isfinite(hi) else 0.0))
    rows.sort(key=lambda r: max(abs(r[1]), abs(r[2])))
    fig, (a,) = _axes(ax, 1, figsize=(7, 0.45 * len(rows) + 1.5))
    y = np.arange(len(rows))
    a.barh(y, [r[1] for r in rows], color="C0", label="-20 %" if abs(df.scale.min() - 0.8) < 1e-9 else "low")
    a.barh(y, [r[2] for r in rows], color="C3", label="+20 %" if abs(df.scale.max() - 1.2) < 1e-9 else "high")
    a.set_yticks(y)
    a.set_yticklabels([r[0] for r in rows])
    a.axvline(0.0, color="k", lw=0.8)
    a.set_xlabel(f"change of {metric} from the base ({base:.4g})")
    a.legend(loc="lower right")
    _title(fig, title)
    return fig


def _sea(sea, what: str):
    """``sea`` if it is an osom.waves.Sea; ValueError for None (a calm-water case) or another object."""
    from .waves import Sea
    if not isinstance(sea, Sea):
        raise ValueError(f"{what}: sea = {sea!r:.60} is not an osom.waves.Sea"
                         + (" (None: the case is in calm water, it has no sea to draw)" if sea is None else ""))
    return sea


def plot_spectrum(sea, title: str | None = None, axes=None, bins: int | None = None) -> "Figure":
    """A sea's spectrum and its components, two panels sharing the frequency axis
    ω [rad/s]: the spectrum S(ω) [m² s/rad] over and a little beyond the
    discretised band, with the components' energy per frequency bin, Σ a²/2 / Δω
    over ``bins`` equal bins of the band (default about one per three
    components), as bars; and each component's amplitude a [m] at its frequency."""
    comp = _sea(sea, "plot_spectrum").components
    w, a = comp["omega"], comp["amplitude"]
    if w.size == 0:
        raise ValueError("the sea has no components")
    band = sea.band or (float(w.min()), float(w.max()))
    if bins is not None and (isinstance(bins, bool) or not isinstance(bins, numbers.Integral)
                             or not 1 <= bins <= 100_000):
        raise ValueError(f"bins = {bins!r} is out of range: allowed whole numbers in [1, 100000]")
    fig, (ax_s, ax_a) = _axes(axes, 2)
    nb = max(1, len(w) // 3) if bins is None else int(bins)
    edges = np.linspace(band[0], band[1], nb + 1)
    energy, _ = np.histogram(w, bins=edges, weights=0.5 * a ** 2)
    dw = np.diff(edges)
    ax_s.bar(edges[:-1], energy / dw, width=dw, align="edge", color="C0", alpha=0.35, edgecolor="C0",
             lw=0.6, label=f"components: Σ a²/2 / Δω ({nb} bins), Hs {sea.hs_components():.2f} m")
    try:
        lo, hi = band
        wg = np.linspace(max(0.0, lo - 0.25 * (hi - lo)), hi + 0.1 * (hi - lo), 600)
        hs_s = sea.hs_spectrum()
        ax_s.plot(wg, sea.spectrum(wg), color="C3", lw=1.6,
                  label="spectrum S(ω)" + (f", Hs {hs_s:.2f} m over the band" if hs_s else ""))
        for x in band:
            ax_s.axvline(x, color="0.5", ls=":", lw=1.0)
    except ValueError:                       # a sea built from components has no spectrum
        pass
    _finish(ax_s, "S(ω) [m² s/rad]")
    ax_a.vlines(w, 0.0, a, color="C0", lw=1.0)
    ax_a.plot(w, a, "o", color="C0", ms=3, label=f"{len(w)} components")
    ax_a.set_ylim(bottom=0.0)
    _finish(ax_a, "amplitude a [m]")
    ax_a.set_xlabel("ω [rad/s]")
    _title(fig, title)
    return fig


def plot_wave_elevation(sea, x: float = 0.0, y: float = 0.0, t=None, title: str | None = None,
                        ax=None) -> "Figure":
    """Surface elevation η [m] (positive up) of a sea at the point (x, y) [m, NED]
    against time [s], with ±Hs/2 of the components (= ±2 σ) dashed.  ``t``:
    the times [s], default 0..180 s every 0.1 s."""
    t = np.arange(0.0, 180.0 + 1e-9, 0.1) if t is None else np.asarray(t, dtype=float).ravel()
    eta = np.asarray(_sea(sea, "plot_wave_elevation").elevation(float(x), float(y), t), dtype=float).ravel()
    fig, (ax,) = _axes(ax, 1, figsize=(8.0, 3.5))
    ax.plot(t, eta, color="C0", lw=1.2, label=f"η at (x, y) = ({float(x):g}, {float(y):g}) m")
    hs = sea.hs_components()
    ax.axhline(hs / 2, color="k", ls="--", lw=0.9, label=f"±Hs/2 = ±{hs / 2:.2f} m")
    ax.axhline(-hs / 2, color="k", ls="--", lw=0.9)
    ax.axhline(0.0, color="0.6", lw=0.7)
    top = 1.4 * max(hs / 2, float(np.max(np.abs(eta))) if eta.size else 0.0, 1e-9)
    ax.set_ylim(-top, top)                   # room for the legend above the record
    ax.set_xlabel("time [s]")
    _finish(ax, "elevation η [m]", loc="upper right", ncol=2)
    _title(fig, title)
    return fig


# -- output -----------------------------------------------------------------------------------
#: the resolutions a figure is saved at, dots per inch: below 10 an 8 x 5 in figure is under 80 x 50
#: pixels, above 1000 it is 8000 x 5000 (160 MB of RGBA in memory; 10**6 dpi was a MemoryError)
_DPI_RANGE = (10, 1000)


def _check_dpi(dpi) -> float:
    """``dpi`` as a float in _DPI_RANGE, else ValueError (ParamTypeError for text) naming it."""
    from .params import _real
    v = _real("dpi", dpi)
    if not _DPI_RANGE[0] <= v <= _DPI_RANGE[1]:
        raise ValueError(f"dpi = {dpi!r} is out of range: allowed [{_DPI_RANGE[0]}, {_DPI_RANGE[1]}] dots per inch")
    return v


def save(fig: "Figure", path: str | os.PathLike, dpi: int = 150, **kw: Any) -> Path:
    """Write the figure (format from the suffix unless ``format`` is given), creating missing
    folders; returns the path.  Written beside ``path`` and renamed over it
    (:func:`osom._files.atomic_write`), so a save that fails or is interrupted leaves the
    previous file (or none), never a torn figure."""
    from ._files import atomic_write
    dpi = _check_dpi(dpi)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    import matplotlib
    fmt = kw.pop("format", None) or path.suffix[1:].lower() or matplotlib.rcParams["savefig.format"]
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, **kw))
