"""Case factories: every thesis rig and study has one.

All values in SI units; pressures absolute (the tank is at 1 bar).  Where the
thesis gives a number it is used and cited; where it is silent the choice is
stated next to it.

Every factory declares its arguments (type, unit, range, one-line doc, and where the
range comes from) in one table, an :class:`osom.params.Arg` per argument given to
:func:`osom.params.declare` above the function; ``arguments(name)`` returns it.  The
arguments are checked against it before the case is built, whether the factory is
called directly, through :func:`get` or through ``Case.with_params``.
"""
from __future__ import annotations

import math
from dataclasses import replace

from .model import CASE_SETTINGS, Case, Component, Fluid, Node, SolverSettings
from .params import Arg, Limit, declare

CASES = ["relief_valve", "single_cylinder", "swing_motor", "variable_pump", "vessel_in_waves", "osom_vessel",
         "visualization_case", "osom_crane", "crane_slewing", "winch_load", "crane_operation", "splash_zone_lowering"]
__all__ = CASES + ["list_cases", "get", "arguments", "VISUALIZATION_CASES", "BOOM_CYLINDER", "JIB_CYLINDER",
                   "cylinder_length", "cylinder_arm", "PAYLOAD_SHAPES", "payload_volume", "hydraulic_winch"]

G = 9.81
P_TANK = 1e5
DEG = math.pi / 180.0
JOINT_SPEED = 0.1        # rad/s, the crane_vessel default joint speed limits (v_max1..3)


def list_cases() -> dict:
    """Case name -> one-line description."""
    return {name: (globals()[name].__doc__ or "").strip().splitlines()[0] for name in CASES}


def _factory(name: str):
    if name not in CASES:
        import difflib
        close = difflib.get_close_matches(str(name), CASES, n=2)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"unknown case {name!r} (known: {', '.join(CASES)}){hint}")
    return globals()[name]


def get(name: str, **kw) -> Case:
    """The case a factory builds from keyword arguments (checked against its table)."""
    return _factory(name)(**kw)


def arguments(name: str) -> dict:
    """The declared arguments of factory ``name``: argument name -> :class:`osom.params.Arg`
    (type, unit, static range, dependent limits, doc, where the range comes from, default),
    in the order of the signature.  ``Arg.check(value, args)`` checks a value,
    ``Arg.parse(text, args)`` turns a command-line string into it, ``Arg.as_dict()`` is the
    row of a parameter listing."""
    return dict(_factory(name).arguments)


# -- declared arguments shared by several factories ---------------------------------------------
# Ranges are physical: what the thesis's rigs, the standards or the models' validity allow.
# A bound that depends on other arguments is a Limit (its reason names them).

P_HYD_MAX = 700e5
_P_WHY = ("700 bar is the pressure class of high-pressure hydraulic cylinders and tools; "
          "the thesis's circuits work at 150-250 bar")
T_END = CASE_SETTINGS["t_end"]
VARIABLE_BETA = Arg("variable_beta", bool, doc="bulk modulus of eq. 6.4 (oil, air, pipe wall) instead of "
                                              "the constant 1.6 GPa")
KP = Arg("kp", float, "m^2/m", 0.0, 1.0, doc="P gain of the position controller: valve opening per unit of error",
         why="at kp = 1 an error of 5 mm already opens the valve fully (u_max = 5e-3 m^2); section 6.3's "
             "gains are 1e-3 to 0.1")
Q_PUMP = Arg("q_pump", float, "m^3/s", 1e-4, 1.0, doc="pump flow",
             why="Tables 6.1-6.3 use 0.03-0.3 m^3/s; 1e-4 m^3/s is 6 l/min, a small power pack's, and 1 m^3/s "
                 "(60 000 l/min) is beyond any crane's pumps")
ACC_VOLUME = Arg("accumulator_volume", float, "m^3", 1e-4, 10.0, doc="accumulator gas volume at the pre-charge",
                 why="Tables 6.2-6.4 use 0.15-0.4 m^3; the smallest bottles hold 0.1 l, and 10 m^3 is a large "
                     "bank of them")
P_PRE = Arg("p_pre", float, "Pa", P_TANK, P_HYD_MAX, doc="accumulator gas pre-charge (absolute)",
            why="at least the atmosphere's 1 bar; " + _P_WHY)
T_LIFT = Arg("t_lift", float, "s", 0.0, 1e6, doc="time of the reference's step to target")
T_LOWER = Arg("t_lower", float, "s", 0.0, 1e6, doc="time of the reference's step back to 0",
              lo_limit=Limit(lambda a: a["t_lift"], "the step back comes after the step up at "
                                                     "t_lift = {t_lift} s", open=True))
PIPES = Arg("pipes", bool, doc="a pipe segment (eqs. 5.11-5.14) in each working line")
PIPE_LENGTH = Arg("pipe_length", float, "m", 0.01, 1000.0, doc="length of each pipe segment",
                  why="a crane's hydraulic lines are metres to tens of metres long")
PIPE_DIAMETER = Arg("pipe_diameter", float, "m", 1e-3, 1.0, optional=True,
                    doc="inner diameter of the pipes (None: 5 m/s at twice the pump flow)",
                    why="the default pipes are 0.04-0.2 m; 1 mm is a pilot line")

def _zero_or_at_least(name: str, minimum: float, why: str) -> Limit:
    """The lower bound of an argument for which 0 means 'none': exactly 0, or at least `minimum`."""
    return Limit(lambda a: minimum if 0 < a[name] < minimum else None, why)


HS_MIN = 0.01            # m, a lower sea is calm water
HS_SEA = Arg("hs", float, "m", HS_MIN, 30.0, doc="significant wave height",
             why="the highest significant wave height measured at sea is about 19 m (WMO, a North Atlantic "
                 "buoy, 2013), so 30 m bounds any design sea; a lower sea than 1 cm is calm water")
HS = replace(HS_SEA, lo=0.0, doc="significant wave height (0: calm water)", why=HS_SEA.why.rsplit(";", 1)[0],
             lo_limit=_zero_or_at_least("hs", HS_MIN, "a sea below 1 cm is calm water: give hs = 0"))


def _tp_min(a):
    """Shortest peak period of a sea of height hs below the breaking steepness 1/7."""
    hs = a.get("hs")
    return None if not hs else math.sqrt(2 * math.pi * 7.0 * hs / G)


_TP_STEEP = Limit(_tp_min, "at hs = {hs} m a shorter peak period makes the sea steeper than "
                           "2 pi Hs / (g Tp^2) = 1/7, Miche's breaking limit of a wave, past linear wave theory")
TP = Arg("tp", float, "s", 2.0, 30.0, doc="peak period of the JONSWAP spectrum", lo_limit=_TP_STEEP,
         why="a 2 s wave is 6 m long, short against the 107 m hull; ocean swell rarely exceeds 25 s")
GAMMA = Arg("gamma", float, "-", 1.0, 7.0, doc="JONSWAP peak enhancement (1: Pierson-Moskowitz)",
            why="measured seas span about 1 to 7 (the JONSWAP data; DNV-RP-C205's formula gives 1 to 5), and "
                "A_g = 1 - 0.287 ln(gamma) keeps Hs within 0.9 % up to 7 (osom.waves.jonswap)")


def _angle(name, doc):
    return Arg(name, float, "rad", -2 * math.pi, 2 * math.pi, doc=doc,
               why="one turn either way (a larger value is probably in degrees)")


def _degrees(name, lo, hi, doc, why, optional=False):
    return Arg(name, float, "deg", lo, hi, doc=doc, why=why, optional=optional)


CURRENT = Arg("current", float, "m/s", 0.0, 5.0, doc="current speed",
              why="the strongest ocean and tidal currents are a few m/s")
NW = Arg("nw", int, "-", 1, 2000, doc="number of wave components (equal energy each)",
         why="every component is summed over every hull panel in every right-hand side, so the cost grows "
             "with nw; 2000 is 40 times the thesis's 50 (its model's nw)")
SEED = Arg("seed", int, "-", 0, 2**64 - 1, doc="seed of osom's generator: same seed, same sea, bit for bit",
           why="a 64-bit seed")
PANELS_X = Arg("panels_x", int, "-", 1, 200, doc="bottom panels along the hull",
               why="the wave loads cost grows with panels_x panels_y nw; 200 panels are 0.5 m long")
PANELS_Y = Arg("panels_y", int, "-", 1, 100, doc="bottom panels across the hull",
               why="the wave loads cost grows with panels_x panels_y nw; 100 panels are 0.2 m wide")
DP = Arg("dp", bool, doc="dynamic positioning holds the start position and heading (3.5 MW of thrusters)")
BANDWIDTH = Arg("bandwidth", float, "rad/s", 1e-3, 1.0, doc="closed-loop bandwidth of the DP controller",
                why="the thrusters answer with a 1.5-2 s time constant, so a much faster loop cannot be followed; "
                    "a loop slower than 1e-3 rad/s (an hour and a half) holds nothing")

#: a coarse bound on the payload of the crane on the Table 3.1 vessel: at the crane's full outreach
#: over the side (mount 8 m + boom 8 m + jib 6 m from the centreline) it heels the 2350 t hull with
#: GM_T = 3 m (vessel.gm_t) by 10 deg, beyond the small-angle hydrostatics (Fossen 2011, 4.1).  The
#: binding limit depends on the crane's pose and is the model's own: the static start pose must keep
#: the whole bottom wet (heel below atan(2 T / B) = 7.2 deg for this hull, csrc's initial-pose check),
#: which every factory checks when it builds the case (about 35 t at full outreach over the side; the
#: error then names payload_mass).
PAYLOAD_MAX = 2350e3 * 3.0 * math.sin(10 * DEG) / 22.0
PAYLOAD = Arg("payload_mass", float, "kg", 1.0, PAYLOAD_MAX, doc="payload mass on the wire",
              why=f"at the crane's full outreach over the side {PAYLOAD_MAX / 1e3:.1f} t heels the 2350 t hull "
                  "(GM_T 3 m) by 10 deg, beyond the small-angle hydrostatics (Fossen 2011, 4.1); the start pose "
                  "must also keep the bottom wet (heel below 7.2 deg), which binds earlier over the side; "
                  "Table 3.1's winch load is 50 t (over the stern)")
WIRE_LENGTH = Arg("wire_length", float, "m", 1.0, 3000.0, doc="paid-out wire length at the start",
                  why="not below the winch's 1 m minimum (crane_vessel.wire_min_length); offshore cranes lower "
                      "loads to about 3000 m")
WIRE_SEGMENTS = Arg("wire_segments", int, "-", 1, 16, doc="lumped wire segments",
                    why="the name table's range (crane_vessel.wire_segments)")
_SLEW_WHY = "one turn either way (the slew has no end stops)"
_BOOM_WHY = "the boom's end stops, 0-60 deg (crane_vessel.q2_min, q2_max)"
_JIB_WHY = "the jib's end stops, -150-0 deg (crane_vessel.q3_min, q3_max)"
T_MOVE = Arg("t_move", float, "s", 0.0, 1e6, doc="start of the joint moves")
WINCH_SPEED = Arg("winch_speed", float, "m/s", -1.0, 1.0, doc="winch speed from t_winch on (+ pays out)",
                  why="the winch's speed limit (crane_vessel.winch_v_max, 1 m/s)")


WINCH = Arg("winch", str, choices=("ideal", "hydraulic"),
             doc="the winch: 'ideal' (a speed-limited drive) or 'hydraulic' (drum, brake, motor through a gearbox on "
                 "a circuit of its own, its 4/3 valve and speed controller: hydraulic_winch)")


def _winch(winch: str, nodes: list, comps: list, params: dict, hook_load: float) -> tuple:
    """With winch = 'hydraulic', add `hydraulic_winch` (and a tank node if there is none) to
    `nodes` and `comps`, set the crane vessel's `params` winch_drive = 1 and return the names
    it must link to; the winch's speed controller answers in the crane vessel's winch_tau
    (its default unless `params` set it).  With 'ideal', change nothing and return ()."""
    if winch != "hydraulic":
        return ()
    if not any(n.name == "tank" for n in nodes):
        nodes.append(Node("tank", tank=True, p0=P_TANK))
    params["winch_drive"] = 1
    return hydraulic_winch(nodes, comps, hook_load, tau=params.get("winch_tau", 0.5))


def _fluid(variable_beta: bool) -> Fluid:
    return Fluid(variable_beta=bool(variable_beta))


@declare(
    Arg("r_disc", float, "m", 1e-3, 0.2, doc="disc (seat) radius",
        why="Table 6.1's discs are 0.02-0.082 m; 1 mm is a pilot valve's seat, 0.2 m a large relief poppet"),
    Arg("k_spring", float, "N/m", 1.0, 1e12, optional=True,
        doc="spring stiffness (None: eq. 6.2, k x0 = p_set pi r_disc^2)",
        why="Table 6.1's springs are 2e5-3e6 N/m; 1e12 N/m is the name table's bound (relief_valve.k_spring)"),
    Arg("x0", float, "m", 0.01, 1.0, doc="spring pre-compression",
        why="Table 6.1's 0.1 m; from 0.01 m the eq. 6.2 spring stays within the name table's 1e12 N/m"),
    Arg("p_set", float, "Pa", 1e4, P_HYD_MAX, doc="cracking pressure above the tank (eq. 6.2)",
        why="from 0.1 bar; " + _P_WHY),
    replace(Q_PUMP, lo_open=False),
    Arg("volume", float, "m^3", 1e-5, 10.0, doc="oil volume of the line between pump and valve",
        why="a line's volume, 10 ml to 10 m^3 (0.02 m^3 by default)"),
    T_END)
def relief_valve(r_disc: float = 0.08, k_spring: float | None = None, x0: float = 0.1,
                 p_set: float = 150e5, q_pump: float = 0.1, volume: float = 0.02,
                 t_end: float = 1.0) -> Case:
    """Relief valve rig of Table 6.1: a 0.1 m^3/s pump into a volume guarded by the valve.

    The spring follows eq. 6.2, k x0 = p_set pi r^2, unless k_spring is given
    (Table 6.1's final design keeps the 0.08 m disc's spring on a 0.082 m disc).
    The 0.02 m^3 line volume is our choice (the thesis does not state it)."""
    if k_spring is None:
        k_spring = p_set * math.pi * r_disc ** 2 / x0
    nodes = [Node("tank", tank=True, p0=P_TANK), Node("line", volume=volume, p0=P_TANK)]
    comps = [
        Component("pump", "pump", ("tank", "line"), params={"q_nom": q_pump, "leakage": 0.0}),
        Component("relief_valve", "relief", ("line", "tank"),
                  params={"r_disc": r_disc, "k_spring": k_spring, "x0": x0}),
    ]
    return Case("relief_valve", nodes, comps, Fluid(), SolverSettings(), t_end=t_end, dt_out=1e-3,
                description="pump into a relief valve (thesis 6.2, Table 6.1)")


def _hpu(nodes, comps, q_pump, accumulator_volume, p_work, p_pre, relief_r, relief_k, actuators,
         pump_mode=0, prefix="", pump_params=None, p_out=None):
    """Pump -> check valve -> supply node with accumulator, relief valve and
    the bypass compensator fed by the logic box over ``actuators`` (Figure 5.2).
    Nodes and components are named ``prefix`` + pump_out, supply, pump, check,
    accumulator, relief, compensator; the compensator is returned, not added.
    ``pump_params``: more pump parameters (a pressure-compensated pump's p_set, dp_reg);
    ``p_out``: the pump outlet's start pressure (default 1 bar above p_work)."""
    # check valve sized for 1 bar at the rated flow (Appendix E's 2e-4 m^2 would
    # drop about 150 bar at 0.03 m^3/s); the compensator starts at the lift that
    # passes the whole pump flow, so the run starts near equilibrium.
    rho = 870.0
    check_area = q_pump / (0.8 * math.sqrt(2 * 1e5 / rho))
    comp_lift = q_pump / (0.9 * 2 * math.pi * 0.05 * math.sqrt(2 * max(p_work - P_TANK, 1e5) / rho))
    out, sup = f"{prefix}pump_out", f"{prefix}supply"
    nodes += [Node(out, volume=1e-3, p0=p_work + 1e5 if p_out is None else p_out), Node(sup, volume=5e-3, p0=p_work)]
    comps += [
        Component("pump", f"{prefix}pump", ("tank", out),
                  params={"q_nom": q_pump, "leakage": 5e-12, "mode": pump_mode, **(pump_params or {})}),
        Component("check_valve", f"{prefix}check", (out, sup), params={"area": check_area}),
        Component("accumulator", f"{prefix}accumulator", (sup,),
                  params={"volume": accumulator_volume, "p_pre": p_pre}),
        Component("relief_valve", f"{prefix}relief", (sup, "tank"),
                  params={"r_disc": relief_r, "k_spring": relief_k, "x0": 0.1}),
    ]
    return Component("compensator", f"{prefix}compensator", (sup, "tank"), links=tuple(actuators),
                     init={"x": comp_lift})


def _pipe_size(q_pump: float, speed: float = 5.0) -> float:
    """Diameter giving `speed` m/s at twice the pump flow."""
    return math.sqrt(4 * 2 * q_pump / (math.pi * speed))


def _valve_ports(nodes, comps, pipes, length, diameter, a_node, b_node, p_a, p_b, p_s):
    """Ports (P, T, A, B) of a 4/3 valve.  With pipes, a pipe segment (C, R, I of
    eqs. 5.11-5.14) sits in each of its three working lines: supply -> P,
    A -> chamber A and B -> chamber B; otherwise the valve connects directly."""
    if not pipes:
        return ("supply", "tank", a_node, b_node)
    if diameter is None:
        raise ValueError("pipe_diameter is needed with pipes=True")
    pv = 2e-4   # fitting volume at each valve port (m^3)
    nodes += [Node("valve_p", volume=pv, p0=p_s), Node("valve_a", volume=pv, p0=p_a),
              Node("valve_b", volume=pv, p0=p_b)]
    geo = {"length": length, "diameter": diameter}
    comps += [Component("pipe", "pipe_p", ("supply", "valve_p"), params=dict(geo)),
              Component("pipe", "pipe_a", ("valve_a", a_node), params=dict(geo)),
              Component("pipe", "pipe_b", ("valve_b", b_node), params=dict(geo))]
    return ("valve_p", "tank", "valve_a", "valve_b")


#: the relief valve of the rigs of Tables 6.2-6.3: Table 6.1's final design, the 0.08 m disc's
#: spring (3015000 N/m, x0 0.1 m) on a 0.082 m disc, cracking at 142.7 bar above the tank
RIG_RELIEF_R, RIG_RELIEF_K = 0.082, 3015000.0
RIG_P_CRACK = RIG_RELIEF_K * 0.1 / (math.pi * RIG_RELIEF_R ** 2)
M_PISTON = 50.0                 # kg, Table 6.2


def _load_max(a):
    """Heaviest load the rig's relief valve holds on the piston: A p_crack / g less the piston."""
    return math.pi * a["d_piston"] ** 2 / 4 * RIG_P_CRACK / G - M_PISTON


@declare(
    Arg("load", float, "kg", 0.0, _load_max({"d_piston": 2.0}), doc="payload mass on the rod",
        hi_limit=Limit(_load_max, "the rig's relief valve, cracking at 142.7 bar above the tank, holds at most "
                                  "A p_crack / g less the 50 kg piston on the d_piston = {d_piston} m piston"),
        why="Table 6.2: 30 t; what the relief valve holds on the largest (2 m) piston; 182.8 t on the 0.4 m one"),
    KP,
    Arg("v_max", float, "m/s", 1e-3, 5.0, doc="speed limit of the reference filter (eq. 5.17)",
        why="section 6.3's limits are 0.5 and 1 m/s; tau_ref = 1/v_max stays within 1000 s"),
    Arg("tau_ref", float, "s", 1e-3, 1000.0, optional=True,
        doc="time constant of the reference filter (None: 1 / v_max)",
        why="a filter slower than 1000 s does not reach its target in any run"),
    VARIABLE_BETA, ACC_VOLUME, Q_PUMP,
    Arg("target", float, "m", 0.0, 20.0, doc="rod position the reference steps to at t_lift",
        hi_limit=Limit(lambda a: a["stroke"], "the schedule may not ask for more than the stroke = {stroke} m")),
    T_LIFT, T_LOWER,
    Arg("stroke", float, "m", 0.01, 20.0, doc="cylinder stroke",
        why="Table 6.2: 2.5 m; long-stroke cylinders reach about 20 m"),
    Arg("d_piston", float, "m", 0.01, 2.0, doc="piston diameter",
        why="Table 6.2: 0.4 m; below 0.01 m the relief valve cannot hold even the 50 kg piston, above 2 m "
            "no hydraulic cylinder is built"),
    replace(P_PRE, optional=True, doc="accumulator pre-charge, absolute (None: 0.6 of the working pressure)"),
    PIPES, PIPE_LENGTH, PIPE_DIAMETER, T_END)
def single_cylinder(load: float = 30e3, kp: float = 0.01, v_max: float = 1.0, tau_ref: float | None = None,
                    variable_beta: bool = False, accumulator_volume: float = 0.2, q_pump: float = 0.03,
                    target: float = 2.0, t_lift: float = 10.0, t_lower: float = 20.0,
                    stroke: float = 2.5, d_piston: float = 0.4, p_pre: float | None = None,
                    pipes: bool = False, pipe_length: float = 5.0, pipe_diameter: float | None = None,
                    t_end: float = 30.0) -> Case:
    """Single vertical cylinder of Table 6.2: lift `load` to `target` at t_lift, hold, lower at t_lower.

    Table 6.2: pump 0.03 m^3/s, piston 0.4 m, stroke 2.5 m, piston 50 kg,
    accumulator 0.2 m^3, 150 bar limit, beta 1.6 GPa, 30 t.  The reference
    steps at t_lift and t_lower and passes the rate-limited filter of eq. 5.17
    with tau = 1/v_max (the thesis's 'speed limitation'), so v_max = 1 and 0.5
    m/s are its two cases.  The thesis gives no pre-charge: by default it is 0.6
    of the working (supply) pressure, absolute, so the accumulator holds oil at
    every load.  The run starts in equilibrium: the load held at x = 0 by chamber A.
    pipes=True puts a pipe segment in each working line (the thesis left them out
    as minor: Table 6.5), by default sized for 5 m/s at twice the pump flow."""
    tau = 1.0 / v_max if tau_ref is None else tau_ref
    area = math.pi * d_piston ** 2 / 4
    m = load + M_PISTON
    p_a = P_TANK + m * G / area
    # compensator equilibrium: supply ~ load pressure + 3 bar + flow-force margin
    p_work = p_a + 4e5
    nodes = [Node("tank", tank=True, p0=P_TANK)]
    comps: list = []
    comp = _hpu(nodes, comps, q_pump, accumulator_volume, p_work, 0.6 * p_work if p_pre is None else p_pre,
                relief_r=RIG_RELIEF_R, relief_k=RIG_RELIEF_K, actuators=("cylinder",))
    nodes += [Node("cyl_a", volume=1e-3, p0=p_a), Node("cyl_b", volume=1e-3, p0=P_TANK)]
    comps += [
        Component("cylinder", "cylinder", ("cyl_a", "cyl_b"),
                  params={"d_piston": d_piston, "stroke": stroke, "m_piston": M_PISTON, "load": load,
                          "v0_a": 0.005, "v0_b": 0.005}),
        Component("controller", "controller", links=("cylinder",),
                  params={"kp": kp, "tau_ref": tau, "v_max": v_max, "u_max": 5e-3,
                          "schedule_t": [t_lift, t_lower], "schedule_x": [target, 0.0]}),
        Component("valve43", "valve",
                  _valve_ports(nodes, comps, pipes, pipe_length, pipe_diameter or _pipe_size(q_pump), "cyl_a", "cyl_b",
                               p_a, P_TANK, p_work), links=("controller",)),
        comp,
    ]
    return Case("single_cylinder", nodes, comps, _fluid(variable_beta), SolverSettings(),
                t_end=t_end, dt_out=0.01,
                description="single hydraulic cylinder lifting a load (thesis 6.3-6.5, Table 6.2)")


@declare(
    VARIABLE_BETA,
    Arg("target", float, "rad", -2 * math.pi, 2 * math.pi, doc="output angle the reference steps to at t_lift",
        why="one turn either way"),
    replace(KP, unit="m^2/rad", why="at kp = 1 an error of 5 mrad already opens the valve fully "
                                   "(u_max = 5e-3 m^2); section 6.3's gains are 1e-3 to 0.1"),
    Arg("v_max", float, "rad/s", 1e-3, 2.0, doc="speed limit of the reference filter (eq. 5.17)",
        why="the crane's joint speed limit is 0.1 rad/s (crane_vessel.v_max1); tau_ref = 1/v_max stays "
            "within 1000 s"),
    Arg("inertia", float, "kg m^2", 1.0, 1e10, doc="load inertia on the output side",
        why="1e6 kg m^2 is the slewing crane with 20 t at 7 m; 1e10 is 1000 t at 100 m"),
    Q_PUMP, ACC_VOLUME,
    Arg("displacement", float, "m^3/rad", 1e-6, 0.05, doc="motor displacement per radian",
        why="Table 6.3: 0.005 m^3/rad (31 l/rev) is already a large radial-piston motor; 1e-6 m^3/rad is "
            "6 cm^3/rev, a small gear motor"),
    Arg("gear_ratio", float, "-", 1.0, 1000.0, doc="motor turns per output turn",
        why="Table 6.4: 40:1; slewing gears are 10:1 to a few hundred to one"),
    P_PRE, T_LIFT, T_LOWER, PIPES, PIPE_LENGTH, PIPE_DIAMETER, T_END)
def swing_motor(variable_beta: bool = False, target: float = 1.0, kp: float = 0.01, v_max: float = 0.5,
                inertia: float = 1e6, q_pump: float = 0.3, accumulator_volume: float = 0.15,
                displacement: float = 0.005, gear_ratio: float = 40.0, p_pre: float = 5e5,
                t_lift: float = 10.0, t_lower: float = 20.0, pipes: bool = False, pipe_length: float = 5.0,
                pipe_diameter: float | None = None, t_end: float = 30.0) -> Case:
    """Swing motor rig of Table 6.3: turn the crane base to `target` rad at 10 s, back at 20 s.

    Table 6.3: pump 0.3 m^3/s, displacement 0.005 m^3/rad, accumulator
    0.15 m^3, leakage factor 5e-9, beta 1.6 GPa, 150 bar.  The 40:1 gearbox is
    Table 6.4's.  The load inertia (1e6 kg m^2, about the slewing crane with a
    20 t load at 7 m) and the 5 bar pre-charge are our choices."""
    p_work = P_TANK + 5e5
    nodes = [Node("tank", tank=True, p0=P_TANK)]
    comps: list = []
    comp = _hpu(nodes, comps, q_pump, accumulator_volume, p_work, p_pre,
                relief_r=RIG_RELIEF_R, relief_k=RIG_RELIEF_K, actuators=("motor",))
    nodes += [Node("mot_a", volume=1e-3, p0=P_TANK), Node("mot_b", volume=1e-3, p0=P_TANK)]
    comps += [
        Component("motor", "motor", ("mot_a", "mot_b"),
                  params={"displacement": displacement, "gear_ratio": gear_ratio, "inertia": inertia,
                          "leakage": 5e-12}),
        Component("controller", "controller", links=("motor",),
                  params={"kp": kp, "tau_ref": 1.0 / v_max, "v_max": v_max, "u_max": 5e-3,
                          "schedule_t": [t_lift, t_lower], "schedule_x": [target, 0.0]}),
        Component("valve43", "valve",
                  _valve_ports(nodes, comps, pipes, pipe_length, pipe_diameter or _pipe_size(q_pump), "mot_a", "mot_b",
                               P_TANK, P_TANK, p_work), links=("controller",)),
        comp,
    ]
    return Case("swing_motor", nodes, comps, _fluid(variable_beta), SolverSettings(), t_end=t_end,
                dt_out=0.01, description="hydraulic swing motor with gearbox (thesis 6.4, Table 6.3)")


@declare(
    Arg("p_set", float, "Pa", P_TANK, P_HYD_MAX, lo_open=True, doc="pressure the pump regulates to (absolute)",
        why=_P_WHY),
    Arg("dp_reg", float, "Pa", 1e3, P_HYD_MAX, doc="pressure band over which the pump regulates",
        hi_limit=Limit(lambda a: a["p_set"] - P_TANK, "the band [p_set - dp_reg, p_set] must start above the "
                                                      "1 bar tank (p_set = {p_set} Pa)")),
    Arg("q_max", float, "m^3/s", 0.0, 1.0, doc="largest pump flow",
        why="the thesis's pumps are 0.03-0.3 m^3/s; 1 m^3/s is beyond any crane's"),
    Arg("volume", float, "m^3", 1e-5, 10.0, doc="oil volume of the closed circuit",
        why="a circuit's lines, 10 ml to 10 m^3 (0.05 m^3 by default)"),
    replace(ACC_VOLUME, lo=0.0, doc="accumulator gas volume at the pre-charge (0: no accumulator)",
            lo_limit=_zero_or_at_least("accumulator_volume", ACC_VOLUME.lo,
                                       "or exactly 0, which leaves the accumulator out")),
    P_PRE,
    Arg("leak_area", float, "m^2", 0.0, 0.01, doc="orifice to tank that loads the pump (0: none)",
        why="already 0.01 m^2 drains the default 0.04 m^3/s at 0.14 bar: the pump builds no pressure"),
    T_END)
def variable_pump(p_set: float = 150e5, dp_reg: float = 10e5, q_max: float = 0.04, volume: float = 0.05,
                  accumulator_volume: float = 0.1, p_pre: float = 50e5, leak_area: float = 0.0,
                  t_end: float = 10.0) -> Case:
    """Pressure-compensated pump of eq. 6.1 building up pressure in a closed circuit (Figure 6.1).

    Pressures absolute.  With accumulator_volume = 0 and no leak the pressure
    rises at beta q_max / V to p_set - dp_reg, then exponentially to p_set with
    time constant V dp_reg / (beta q_max).  An optional orifice to tank
    (leak_area) loads the pump, which then settles below p_set."""
    nodes = [Node("tank", tank=True, p0=P_TANK), Node("line", volume=volume, p0=P_TANK)]
    comps = [Component("pump", "pump", ("tank", "line"),
                       params={"mode": 1, "q_nom": q_max, "p_set": p_set, "dp_reg": dp_reg, "leakage": 0.0})]
    if accumulator_volume > 0:
        comps.append(Component("accumulator", "accumulator", ("line",),
                               params={"volume": accumulator_volume, "p_pre": p_pre}))
    if leak_area > 0:
        comps.append(Component("orifice", "load_orifice", ("line", "tank"), params={"area": leak_area, "cd": 0.7}))
    return Case("variable_pump", nodes, comps, Fluid(), SolverSettings(), t_end=t_end, dt_out=1e-3,
                description="pressure-compensated pump build-up (thesis 6.1, eq. 6.1)")


T_UP = Arg("t_up", float, "s", 2.0, 100.0, doc="longest wave period of the band",
           lo_limit=Limit(lambda a: a["t_dwn"], "the band's longest period must exceed its shortest, "
                                                "t_dwn = {t_dwn} s", open=True),
           why="Table 3.1: 21 s; a wind sea has no energy at periods beyond 100 s")
T_DWN = Arg("t_dwn", float, "s", 1.0, 100.0, doc="shortest wave period of the band",
            why="Table 3.1: 3 s; waves below 1 s (1.6 m long) do not move the 107 m hull")
_IN_BAND = "the spectrum's peak must lie inside the band of wave periods (t_dwn = {t_dwn} s, t_up = {t_up} s)"
TP_BAND = replace(TP, lo_limit=(_TP_STEEP, Limit(lambda a: a["t_dwn"], _IN_BAND, open=True)),
                  hi_limit=Limit(lambda a: a["t_up"], _IN_BAND, open=True))

HYDRO = Arg("hydro", str, choices=("panels", "bem"),
             doc="the vessel's hydrodynamics: 'panels' (the thesis: constant added mass, bottom-panel "
                 "Froude-Krylov) or 'bem' (Cummins: A_inf, radiation memory, BEM excitation, from hydro_db)")
HYDRO_DB = Arg("hydro_db", object, optional=True,
               doc="the BEM database of hydro='bem': an osom.hydro.VesselHydro, a dict of its fields, or its "
                   "netCDF path (osom.vessel_hydro names the fields)",
               why="a VesselHydro, a dict of its fields or a netCDF path (osom.vessel_hydro)")


def _use_hydro(comps: list, hydro: str, hydro_db):
    """hydro = 'bem': every vessel (and crane vessel) of comps takes hydro_model = 1 and a
    radiation component (its memory's states, linked both ways); returns the checked
    database for Case.hydro (None for 'panels').  ValueError naming hydro_db.<field>."""
    from . import vessel_hydro
    if hydro == "panels":
        if hydro_db is not None:
            raise ValueError("hydro_db is given but hydro = 'panels' (the panel model takes no database): "
                             "set hydro = 'bem' or drop hydro_db")
        return None
    db = vessel_hydro.load(hydro_db)
    vessel_hydro.check(db)
    nr = vessel_hydro.radiation_states(db)
    for c in [c for c in comps if c.type in ("vessel", "crane_vessel")]:
        c.params["hydro_model"] = 1
        if nr:
            comps.append(Component("radiation", f"{c.name}_rad", links=(c.name,), params={"states": nr}))
            c.links = tuple(c.links) + (f"{c.name}_rad",)
    return db


@declare(HS_SEA, TP_BAND, GAMMA, _angle("heading", "direction the waves travel towards, from north"), CURRENT,
         _angle("current_dir", "direction the current flows towards, from north"), T_UP, T_DWN, NW, SEED,
         PANELS_X, PANELS_Y, T_END, HYDRO, HYDRO_DB)
def vessel_in_waves(hs: float = 6.0, tp: float = 8.0, gamma: float = 3.0, heading: float = 0.2,
                    current: float = 0.2, current_dir: float = 0.0, t_up: float = 21.0, t_dwn: float = 3.0,
                    nw: int = 50, seed: int = 0, panels_x: int = 20, panels_y: int = 8,
                    t_end: float = 180.0, hydro: str = "panels", hydro_db=None) -> Case:
    """The Table 3.1 vessel (107 x 22 m, 2350 t) free in a JONSWAP sea, without DP.

    Table 3.1: Hs 6 m, Tp 8 s, gamma 3, wave periods 3-21 s, current 0.2 m/s, 180 s.  The
    waves travel towards `heading` (rad from north; the thesis's cases use 0.2 and 0 rad
    relative to the bow, which points north at the start).  The components share the energy
    equally (50 by default), so the sea's Hs matches the spectrum's.  No thrusters: the
    vessel drifts with the current (:func:`osom_vessel` is the same vessel on DP).
    hydro='bem' with hydro_db: the Cummins model of a BEM database instead of the panels."""
    from .waves import Sea
    sea = Sea(hs=hs, tp=tp, gamma=gamma, nw=nw, seed=seed, heading=heading, t_up=t_up, t_dwn=t_dwn,
              discretisation="equal_energy", random_frequency=True)
    comp = Component("vessel", "vessel", params={"current_speed": current, "current_dir": current_dir,
                                                 "panels_x": panels_x, "panels_y": panels_y})
    comps = [comp]
    db = _use_hydro(comps, hydro, hydro_db)
    return Case("vessel_in_waves", [], comps, Fluid(), SolverSettings(), t_end=t_end, dt_out=0.1,
                description="the Table 3.1 vessel free in irregular waves, without DP (thesis 3.2.1, 4.6)", sea=sea,
                hydro=db)


SHIP_HEADING = _angle("ship_heading", "the ship's heading at the start (and the DP's set-point), from north")


@declare(HS_SEA, TP_BAND, GAMMA, SHIP_HEADING, CURRENT,
         _angle("current_dir", "direction the current flows towards, from north"), T_UP, T_DWN, NW, SEED, DP,
         BANDWIDTH, PANELS_X, PANELS_Y, T_END, HYDRO, HYDRO_DB)
def osom_vessel(hs: float = 6.0, tp: float = 8.0, gamma: float = 3.0, ship_heading: float = 0.0,
                current: float = 0.2, current_dir: float = 0.0, t_up: float = 21.0, t_dwn: float = 3.0,
                nw: int = 50, seed: int = 0, dp: bool = True, bandwidth: float = 0.1,
                panels_x: int = 20, panels_y: int = 8, t_end: float = 180.0, hydro: str = "panels",
                hydro_db=None) -> Case:
    """The Table 3.1 vessel on DP in a JONSWAP sea (thesis 3.2, cases 1.1-2.2 of Tables 4.2-4.5).

    Table 3.1: 107 x 22 m, 2350 t, Hs 6 m, Tp 8 s, gamma 3, wave periods 3-21 s, current
    0.2 m/s, 180 s.  The waves travel north (towards 0 rad); the ship heads `ship_heading`
    (case 1.1: 0.2 rad, case 1.2: 0).  DP holds the start position and heading with the
    public OSOM thruster layout (two azimuths aft, one bow tunnel, 3.5 MW).  The
    components share the energy equally so the sea's Hs is the spectrum's.
    By default the waves act on the bottom panels only, as in the thesis; the hull-side
    Froude-Krylov loads (`vessel.side_loads`) and the slowly varying wave drift force
    (`vessel.drift_loads`, Newman's approximation) are options.  hydro='bem' with hydro_db:
    the Cummins model of a BEM database instead of the panels."""
    from .waves import Sea
    sea = Sea(hs=hs, tp=tp, gamma=gamma, nw=nw, seed=seed, heading=0.0, t_up=t_up, t_dwn=t_dwn,
              discretisation="equal_energy", random_frequency=True)
    vessel = Component("vessel", "vessel", links=("dp",) if dp else (),
                       params={"current_speed": current, "current_dir": current_dir,
                               "panels_x": panels_x, "panels_y": panels_y},
                       init={"psi": ship_heading})
    comps = [vessel]
    if dp:
        m = 2350e3
        comps.append(Component("dp", "dp", links=("vessel",),
                               params={"bandwidth": bandwidth, "mass_surge": m * 1.05, "mass_sway": m * 1.5,
                                       "inertia_yaw": m * 26.75 ** 2 * 1.5, "psi_set": ship_heading},
                               init={"psi_d": ship_heading}))
    db = _use_hydro(comps, hydro, hydro_db)
    return Case("osom_vessel", [], comps, Fluid(), SolverSettings(), t_end=t_end, dt_out=0.1,
                description="the Table 3.1 vessel on DP in irregular waves (thesis 3.2, Tables 4.2-4.5)", sea=sea,
                hydro=db)


#: Tables 4.2-4.5: ship heading (rad), Hs (m), Tp (s); gamma 3, wave periods 3-21 s
VISUALIZATION_CASES = {"1.1": (0.2, 6.0, 8.0), "1.2": (0.0, 6.0, 8.0), "2.1": (0.0, 10.0, 10.0),
                       "2.2": (0.0, 4.0, 10.0)}


_FROM_TABLE = " (None: the case's, Tables 4.2-4.5)"


@declare(Arg("name", str, choices=tuple(VISUALIZATION_CASES), doc="the thesis's case (Tables 4.2-4.5)"),
         replace(HS_SEA, optional=True, doc=HS_SEA.doc + _FROM_TABLE),
         replace(TP_BAND, optional=True, doc=TP_BAND.doc + _FROM_TABLE),
         replace(SHIP_HEADING, optional=True, doc="the ship's heading" + _FROM_TABLE),
         GAMMA, CURRENT, _angle("current_dir", "direction the current flows towards, from north"), T_UP, T_DWN, NW,
         SEED, DP, BANDWIDTH, PANELS_X, PANELS_Y, T_END, HYDRO, HYDRO_DB)
def visualization_case(name: str = "1.1", hs: float | None = None, tp: float | None = None,
                       ship_heading: float | None = None, gamma: float = 3.0, current: float = 0.2,
                       current_dir: float = 0.0, t_up: float = 21.0, t_dwn: float = 3.0, nw: int = 50,
                       seed: int = 0, dp: bool = True, bandwidth: float = 0.1, panels_x: int = 20,
                       panels_y: int = 8, t_end: float = 180.0, hydro: str = "panels", hydro_db=None) -> Case:
    """The thesis's visualisation cases 1.1, 1.2, 2.1 and 2.2 (Tables 4.2-4.5) on DP.

    1.1: heading 0.2 rad, Hs 6 m, Tp 8 s; 1.2: heading 0, Hs 6 m, Tp 8 s; 2.1: heading 0,
    Hs 10 m, Tp 10 s; 2.2: heading 0, Hs 4 m, Tp 10 s; gamma 3, periods 3-21 s, 180 s.
    hs, tp and ship_heading override the case's; the other arguments are osom_vessel's.
    The vessel carries no crane (:func:`osom_crane`, :func:`crane_slewing`, :func:`winch_load`
    and :func:`crane_operation` put the Appendix E crane on it)."""
    heading0, hs0, tp0 = VISUALIZATION_CASES[name]
    case = osom_vessel(hs=hs0 if hs is None else hs, tp=tp0 if tp is None else tp,
                       ship_heading=heading0 if ship_heading is None else ship_heading, gamma=gamma,
                       current=current, current_dir=current_dir, t_up=t_up, t_dwn=t_dwn, nw=nw, seed=seed, dp=dp,
                       bandwidth=bandwidth, panels_x=panels_x, panels_y=panels_y, t_end=t_end, hydro=hydro,
                       hydro_db=hydro_db)
    case.name = f"visualization_{name.replace('.', '_')}"
    return case


# -- the crane on the vessel (issue 4) ----------------------------------------------------------


def _crane_dp(ship_heading: float, bandwidth: float, payload_mass: float) -> Component:
    m = 2350e3
    return Component("dp", "dp", links=("vessel",),
                     params={"bandwidth": bandwidth, "mass_surge": m * 1.05, "mass_sway": m * 1.5,
                             "inertia_yaw": m * 26.75 ** 2 * 1.5, "psi_set": ship_heading},
                     init={"psi_d": ship_heading})


#: the crane cases' sea spans Table 3.1's wave periods, 3-21 s
TP_TABLE_BAND = replace(TP, lo=3.0, hi=21.0, lo_open=True, hi_open=True,
                        why="the spectrum's peak must lie inside Table 3.1's band of wave periods, 3-21 s")
_CRANE_ANGLES = (_degrees("slew", -360.0, 360.0, "slew angle at the start, from the bow towards starboard", _SLEW_WHY),
                 _degrees("boom", 0.0, 60.0, "boom elevation above the deck at the start", _BOOM_WHY),
                 _degrees("jib", -150.0, 0.0, "jib angle relative to the boom at the start (negative folds down)",
                          _JIB_WHY))


@declare(HS, TP_TABLE_BAND, GAMMA, SHIP_HEADING, CURRENT, NW, SEED, DP, BANDWIDTH, PAYLOAD, WIRE_LENGTH,
         WIRE_SEGMENTS, *_CRANE_ANGLES, Arg("vessel_fixed", bool, doc="the vessel held at its initial pose"),
         _degrees("slew_to", -360.0, 360.0, "slew angle to move to from t_move (None: no move)", _SLEW_WHY, True),
         _degrees("boom_to", 0.0, 60.0, "boom elevation to move to from t_move (None: no move)", _BOOM_WHY, True),
         _degrees("jib_to", -150.0, 0.0, "jib angle to move to from t_move (None: no move)", _JIB_WHY, True),
         T_MOVE, WINCH_SPEED, Arg("t_winch", float, "s", 0.0, 1e6, doc="time the winch starts"), WINCH, T_END, HYDRO,
         HYDRO_DB)
def osom_crane(hs: float = 2.5, tp: float = 8.0, gamma: float = 3.0, ship_heading: float = 0.0,
               current: float = 0.2, nw: int = 50, seed: int = 0, dp: bool = True, bandwidth: float = 0.1,
               payload_mass: float = 20e3, wire_length: float = 6.0, wire_segments: int = 1,
               slew: float = 90.0, boom: float = 30.0, jib: float = -30.0, vessel_fixed: bool = False,
               slew_to: float | None = None, boom_to: float | None = None, jib_to: float | None = None,
               t_move: float = 5.0, winch_speed: float = 0.0, t_winch: float = 5.0, winch: str = "ideal",
               t_end: float = 60.0, hydro: str = "panels", hydro_db=None) -> Case:
    """The Table 3.1 vessel on DP with the Appendix E crane holding a payload, in waves.

    Joint angles in degrees: slew from the bow towards starboard (90: over the starboard
    side), boom elevation above the deck, jib relative to the boom (negative folds down).
    The crane stands 3 m inboard of the starboard side, midships.  `slew_to`, `boom_to`
    and `jib_to` ramp the joint references from `t_move` on at the joint speed limit
    (0.1 rad/s); `winch_speed` (m/s, + pays out) runs the winch from `t_winch`, the
    crane vessel's ideal drive or (`winch` = 'hydraulic') `hydraulic_winch`.
    hs = 0 gives calm water.  The run starts in static equilibrium: heave, heel and trim
    under the crane's and payload's weight, and the payload hanging still."""
    from .waves import Sea
    sea = None
    if hs > 0:
        sea = Sea(hs=hs, tp=tp, gamma=gamma, nw=nw, seed=seed, heading=0.0, t_up=21.0, t_dwn=3.0,
                  discretisation="equal_energy", random_frequency=True)
    params = {"current_speed": current, "q1_init": slew * DEG, "q2_init": boom * DEG, "q3_init": jib * DEG,
              "payload_mass": payload_mass, "payload_volume": payload_mass / 7850.0,
              "wire_length": wire_length, "wire_segments": wire_segments,
              "vessel_fixed": 1 if vessel_fixed else 0}
    for j, to, start in ((1, slew_to, slew), (2, boom_to, boom), (3, jib_to, jib)):
        if to is not None:
            # a ramp at the joint's speed limit: the rate-limited reference filter then
            # starts smoothly (a faster ramp would make it jump to the limit speed)
            duration = max(1.0, abs(to - start) * DEG / JOINT_SPEED)
            params[f"q{j}_t"] = [t_move, t_move + duration]
            params[f"q{j}_x"] = [start * DEG, to * DEG]
    if winch_speed:
        params["winch_t"] = [t_winch, t_winch + 2.0]
        params["winch_v"] = [0.0, winch_speed]
    use_dp = dp and not vessel_fixed
    nodes, hyd = [], []
    # the hydraulic winch is sized for the static hook load (in air, or submerged on winch_load's 400 m)
    hook = _static_tension(params) if winch == "hydraulic" else 0.0
    links = (("dp",) if use_dp else ()) + _winch(winch, nodes, hyd, params, hook)
    vessel = Component("crane_vessel", "vessel", links=links, params=params, init={"psi": ship_heading})
    comps = [vessel]
    if use_dp:
        comps.append(_crane_dp(ship_heading, bandwidth, payload_mass))
    comps += hyd
    db = _use_hydro(comps, hydro, hydro_db)
    return Case("osom_crane", nodes, comps, Fluid(), SolverSettings(), t_end=t_end, dt_out=0.05,
                description="the Table 3.1 vessel on DP with the Appendix E crane and a payload (thesis 3.2.2-3.2.4)",
                sea=sea, hydro=db)


@declare(HS, TP_TABLE_BAND, PAYLOAD, replace(_CRANE_ANGLES[0], name="slew_from"),
         replace(_CRANE_ANGLES[0], name="slew_to", doc="slew angle to move to from t_move"), *_CRANE_ANGLES[1:],
         T_MOVE, DP, SEED, T_END)
def crane_slewing(hs: float = 2.5, tp: float = 8.0, payload_mass: float = 20e3, slew_from: float = 90.0,
                  slew_to: float = 180.0, boom: float = 30.0, jib: float = -30.0, t_move: float = 5.0,
                  dp: bool = True, seed: int = 0, t_end: float = 60.0) -> Case:
    """Slewing manoeuvre in waves: the payload from over the starboard side to the stern.

    The thesis's lift path (5.2, 6.6): slew 90 deg from starboard (slew_from = 90) towards
    the stern (slew_to = 180) at the 0.1 rad/s slew speed limit, boom and jib held, the
    vessel on DP in a JONSWAP sea (Hs 2.5 m, Tp 8 s by default)."""
    case = osom_crane(hs=hs, tp=tp, payload_mass=payload_mass, slew=slew_from, slew_to=slew_to, boom=boom,
                      jib=jib, t_move=t_move, dp=dp, seed=seed, t_end=t_end)
    case.name = "crane_slewing"
    case.description = "slewing manoeuvre in waves: the payload from starboard to the stern"
    return case


@declare(HS, TP_TABLE_BAND, PAYLOAD, WIRE_LENGTH, WINCH_SPEED, WIRE_SEGMENTS, NW, SEED, DP, WINCH, T_END)
def winch_load(hs: float = 6.0, tp: float = 8.0, payload_mass: float = 50e3, wire_length: float = 400.0,
               winch_speed: float = 0.0, wire_segments: int = 1, nw: int = 50, seed: int = 0, dp: bool = True,
               winch: str = "ideal", t_end: float = 180.0) -> Case:
    """The Table 3.1 winch load case: 50 t on 400 m of wire under the crane, on DP, Hs 6 m, Tp 8 s.

    Table 3.1: ship heading 0, winch load 50 t, wire 400 m, 180 s, JONSWAP Hs 6 m, Tp 8 s,
    gamma 3, periods 3-21 s, current 0.2 m/s.  The crane holds the load over the
    stern (slew 180 deg, boom 30 deg, jib -30 deg), 8 m to starboard of the centreline where
    the crane stands, so the hull heels about 3.7 deg; the payload (a steel body,
    volume m / 7850) hangs submerged, with buoyancy, drag and added mass.  `winch_speed`
    lowers (+) or hoists (-) it from 5 s on, on the ideal or (`winch`) the hydraulic winch."""
    case = osom_crane(hs=hs, tp=tp, payload_mass=payload_mass, wire_length=wire_length, slew=180.0, nw=nw,
                      wire_segments=wire_segments, winch_speed=winch_speed, seed=seed, dp=dp, winch=winch,
                      t_end=t_end)
    case.name = "winch_load"
    case.description = "Table 3.1: 50 t on 400 m of wire under the crane, on DP in Hs 6 m"
    case.dt_out = 0.1
    return case


# -- the whole OSOM: hydraulics drive the crane on the vessel (issue 6) --------------------------

#: default triangle geometry (eq. 5.23): (l_b1, l_b2, b0, sign, l_closed, stroke) per cylinder.
#: Boom: foot 2.5 m down the column, rod end 3 m along the boom; B = 90 deg + q2.
#: Jib: foot 2.5 m back along the boom, rod end 2 m along the jib; B = 150 deg + q3.
BOOM_CYLINDER = (2.5, 3.0, math.pi / 2, 1.0, 3.8, 1.6)
JIB_CYLINDER = (2.5, 2.0, 150.0 * math.pi / 180.0, 1.0, 2.0, 2.5)


def cylinder_length(geometry, q: float) -> float:
    """Pin-to-pin length of a joint cylinder at joint angle q (rad), eq. 5.23."""
    l1, l2, b0, s = geometry[:4]
    return math.sqrt(l1 * l1 + l2 * l2 - 2 * l1 * l2 * math.cos(b0 + s * q))


def cylinder_arm(geometry, q: float) -> float:
    """dL/dq (m/rad): the moment arm of eq. 5.22."""
    l1, l2, b0, s = geometry[:4]
    return s * l1 * l2 * math.sin(b0 + s * q) / cylinder_length(geometry, q)


def _circuit(prefix, nodes, comps, q_pump, accumulator_volume, p_work, p_relief, actuators, p_pre, **hpu):
    """One hydraulic power unit (`_hpu`, its keywords `hpu`) named prefix_*, its relief valve
    cracking at p_relief (spring k = (p_relief - p_tank) pi r^2 / x0 on the 0.082 m disc); its
    compensator is added to comps when there are actuators to feed it."""
    r_disc = 0.082
    k_spring = (p_relief - P_TANK) * math.pi * r_disc ** 2 / 0.1
    comp = _hpu(nodes, comps, q_pump, accumulator_volume, p_work, p_pre, r_disc, k_spring, actuators,
                prefix=f"{prefix}_", **hpu)
    if actuators:
        comps.append(comp)


#: crane_operation's cylinders (both): piston and rod areas (0.4 m bore, 0.2 m rod)
A_PISTON, A_ROD_SIDE = math.pi * 0.4 ** 2 / 4, math.pi * (0.4 ** 2 - 0.2 ** 2) / 4


def _cylinder_start_pressures(payload_mass: float) -> tuple:
    """Piston-side pressures (Pa, absolute) of the boom and jib cylinders holding the links
    (Appendix E: boom 2.5 t, COG 3 m, 8 m; jib 1 t, COG 2 m, 6 m) and the payload at the
    start pose (boom and jib straight out, q2 = q3 = 0, hull upright)."""
    m_b, m_j, c_b, c_j, L_b, L_j = 2.5e3, 1.0e3, 3.0, 2.0, 8.0, 6.0
    tau2 = G * (m_b * c_b + m_j * (L_b + c_j) + payload_mass * (L_b + L_j))
    tau3 = G * (m_j * c_j + payload_mass * L_j)
    a_pist, a_rod = A_PISTON, A_ROD_SIDE
    p_boom = P_TANK + (tau2 / cylinder_arm(BOOM_CYLINDER, 0.0) + P_TANK * (a_pist - a_rod)) / a_pist
    p_jib = P_TANK + (tau3 / cylinder_arm(JIB_CYLINDER, 0.0) + P_TANK * (a_pist - a_rod)) / a_pist
    return p_boom, p_jib


HP_MARGIN = 4e5      # Pa, the HP supply starts this far above the higher cylinder pressure


def _payload_max_hydraulic(a):
    """Heaviest payload whose start supply pressure (the higher cylinder's + 4 bar) stays
    below the HP relief setting (both pressures are linear in the payload)."""
    p0, p1 = _cylinder_start_pressures(0.0), _cylinder_start_pressures(1.0)
    return min((a["p_relief_hp"] - HP_MARGIN - q0) / (q1 - q0) for q0, q1 in zip(p0, p1))


_P_RELIEF = Arg("p_relief_hp", float, "Pa", P_TANK, P_HYD_MAX, lo_open=True,
                doc="cracking pressure of the high-pressure circuit's relief valve (absolute)", why=_P_WHY)


@declare(
    HS, TP_TABLE_BAND,
    replace(PAYLOAD, hi_limit=Limit(_payload_max_hydraulic,
                                    "the HP relief valve, cracking at p_relief_hp = {p_relief_hp:.6g} Pa, must hold "
                                    "the supply the boom and jib cylinders need at the start pose (4 bar above the "
                                    "higher of their piston pressures)")),
    WIRE_LENGTH,
    _degrees("boom_to", 0.0, 60.0, "boom elevation the boom moves to from t_boom", _BOOM_WHY),
    _degrees("slew_to", -360.0, 360.0, "slew angle the slew turns to from t_slew (from 90 deg)", _SLEW_WHY),
    _degrees("jib_to", -90.0, 0.0, "jib angle the jib folds to from t_jib",
             "crane_operation's jib end stop at -90 deg (vessel.q3_min), inside the jib cylinder's stroke"),
    Arg("t_boom", float, "s", 0.0, 1e6, doc="start of the boom's move"),
    Arg("t_slew", float, "s", 0.0, 1e6, doc="start of the slew's move"),
    Arg("t_jib", float, "s", 0.0, 1e6, doc="start of the jib's move"),
    replace(KP, name="kp_boom", doc="P gain of the boom cylinder's controller (valve opening per m of rod error)"),
    replace(KP, name="kp_jib", doc="P gain of the jib cylinder's controller (valve opening per m of rod error)"),
    replace(KP, name="kp_slew", unit="m^2/rad", doc="P gain of the slew motor's controller (per rad of error)",
            why="at kp = 1 an error of 5 mrad already opens the valve fully (u_max = 5e-3 m^2)"),
    Arg("v_cyl", float, "m/s", 1e-3, 1.0, doc="speed limit of the cylinder rods' references",
        why="0.1 m/s by default; section 6.3 limits the single cylinder to 0.5-1 m/s"),
    Arg("v_slew", float, "rad/s", 1e-3, 1.0, doc="speed limit of the slew's reference",
        why="0.1 rad/s by default, the crane's joint speed limit (crane_vessel.v_max1)"),
    replace(Q_PUMP, name="q_hp", doc="pump flow of the high-pressure circuit (cylinders)"),
    replace(Q_PUMP, name="q_lp", doc="pump flow of the low-pressure circuit (slew motor)"),
    replace(ACC_VOLUME, name="acc_hp", doc="accumulator H gas volume (Table 6.4: 0.4 m^3)"),
    replace(ACC_VOLUME, name="acc_lp", doc="accumulator L gas volume (Table 6.4: 0.35 m^3)"),
    _P_RELIEF,
    replace(_P_RELIEF, name="p_relief_lp", lo=P_TANK + 10e5,
            doc="cracking pressure of the low-pressure circuit's relief valve (absolute)",
            why="above the low-pressure supply's 11 bar at the start; " + _P_WHY),
    DP, Arg("load_check", bool, doc="load-drop check valves in each 4/3 valve (valve43.load_check)"),
    WINCH, SEED, T_END, HYDRO, HYDRO_DB)
def crane_operation(hs: float = 2.5, tp: float = 8.0, payload_mass: float = 20e3, wire_length: float = 4.0,
                    boom_to: float = 45.0, slew_to: float = 180.0, jib_to: float = -45.0,
                    t_boom: float = 2.0, t_slew: float = 15.0, t_jib: float = 40.0,
                    kp_boom: float = 3e-3, kp_jib: float = 2e-3, kp_slew: float = 2e-3,
                    v_cyl: float = 0.1, v_slew: float = 0.1, q_hp: float = 0.04, q_lp: float = 0.04,
                    acc_hp: float = 0.4, acc_lp: float = 0.35, p_relief_hp: float = 250e5, p_relief_lp: float = 60e5,
                    dp: bool = True, load_check: bool = True, winch: str = "ideal", seed: int = 0,
                    t_end: float = 60.0, hydro: str = "panels", hydro_db=None) -> Case:
    """The crane operation of Table 6.4 / 6.6 driven by its hydraulics on the moving vessel.

    Lift `payload_mass` (20 t) from the starboard side: the boom rises to 45 deg from
    t_boom, the slew turns 90 deg to the stern from t_slew, the jib folds 45 deg down to
    lower the load onto the deck from t_jib.  Two circuits as in 5.2: a high-pressure one
    for both cylinders (accumulator H 0.4 m^3, pump 0.04 m^3/s) and a low-pressure one for
    the swing motor (accumulator L 0.35 m^3, pump 0.04 m^3/s), each with check valve,
    relief valve, compensator fed by its logic box, and a 4/3 valve per actuator under
    P position controllers with speed limits (`v_cyl` m/s on the rods, `v_slew` rad/s
    on the slew).  Appendix E's gains (1.3e-2, 6e-3, 9e-3) drive the boom's rod to 2-3x and
    the slew to 1.3-1.9x these limits with the 20 t load and this cylinder geometry
    (measured, benchmarks/readme_figures.py), so the defaults are 3e-3, 2e-3 and 2e-3; pass
    kp_boom, kp_jib, kp_slew to use the thesis's.  The cylinders drive the boom and the
    jib through the triangles of eqs. 5.20-5.24 (BOOM_CYLINDER, JIB_CYLINDER), the motor
    the slew through the 40:1 gearbox.  Waves, vessel, DP, crane, wire, payload and
    hydraulics are one system in one solver.  The sea: JONSWAP (gamma 3, 50 components,
    waves travelling north, the way the bow points, so from astern; Table 3.1's 3-21 s
    band and 0.2 m/s current), by default Hs 2.5 m and Tp 8 s.  The thesis runs this
    operation in calm water (6.6: "the ship is operated in the calm sea water"; hs = 0
    gives that) and its seas (Hs 6 m, Table 3.1; 4-10 m, Tables 4.2-4.5) are beyond the
    sea states in which crane lifts at sea are planned, about Hs 2-2.5 m; so the default
    keeps Table 3.1's peak period with Hs 2.5 m, as osom's other crane cases (osom_crane,
    crane_slewing).  load_check: each 4/3 valve has the
    load-drop check valves of a load-sensing section (`valve43.load_check`), so only leakage
    runs back from a cylinder into the supply; without them (the thesis's valve) the wave
    loads push the boom's piston-side pressure above the supply and the boom sinks by
    about 10 deg over the run (measured; in calm water the final joint angles agree to
    0.001 deg, and the runs to 0.08 deg and 1.7 bar during the moves).  hydro='bem' with
    hydro_db: the vessel's Cummins model of a BEM database instead of the panels.
    `winch`: 'ideal' (the crane vessel's speed-limited drive, holding the wire) or 'hydraulic'
    (`hydraulic_winch` on a circuit of its own: its brake holds the wire)."""
    from .waves import Sea
    sea = None
    if hs > 0:
        sea = Sea(hs=hs, tp=tp, gamma=3.0, nw=50, seed=seed, heading=0.0, t_up=21.0, t_dwn=3.0,
                  discretisation="equal_energy", random_frequency=True)
    q1, q2, q3 = 90.0 * DEG, 0.0, 0.0
    geo_b, geo_j = BOOM_CYLINDER, JIB_CYLINDER
    p_boom, p_jib = _cylinder_start_pressures(payload_mass)     # holding links and load at the start
    p_hp = max(p_boom, p_jib) + HP_MARGIN
    p_lp = P_TANK + 10e5
    nodes = [Node("tank", tank=True, p0=P_TANK)]
    comps: list = []
    # pre-charges below each circuit's working range (the supply follows the load
    # pressure: 140-200 bar and 4-12 bar here), so the accumulators never run empty
    _circuit("hp", nodes, comps, q_hp, acc_hp, p_hp, p_relief_hp, ("boom_cyl", "jib_cyl"), p_pre=0.6 * p_hp)
    _circuit("lp", nodes, comps, q_lp, acc_lp, p_lp, p_relief_lp, ("slew_motor",), p_pre=P_TANK + 2e5)
    nodes += [Node("boom_a", volume=1e-3, p0=p_boom), Node("boom_b", volume=1e-3, p0=P_TANK),
              Node("jib_a", volume=1e-3, p0=p_jib), Node("jib_b", volume=1e-3, p0=P_TANK),
              Node("slew_a", volume=1e-3, p0=P_TANK), Node("slew_b", volume=1e-3, p0=P_TANK)]

    def cyl_params(geo, joint):
        l1, l2, b0, s, l0, stroke = geo
        return {"joint": joint, "l_b1": l1, "l_b2": l2, "b0": b0, "sign": s, "l_closed": l0, "stroke": stroke,
                "d_piston": 0.4, "d_rod": 0.2}

    x_b0, x_b1 = cylinder_length(geo_b, q2) - geo_b[4], cylinder_length(geo_b, boom_to * DEG) - geo_b[4]
    x_j0, x_j1 = cylinder_length(geo_j, q3) - geo_j[4], cylinder_length(geo_j, jib_to * DEG) - geo_j[4]
    ramp = lambda dx, v: max(1.0, abs(dx) / v)   # noqa: E731  (a ramp at the speed limit)
    comps += [
        Component("joint_cylinder", "boom_cyl", ("boom_a", "boom_b"), links=("vessel",), params=cyl_params(geo_b, 2)),
        Component("joint_cylinder", "jib_cyl", ("jib_a", "jib_b"), links=("vessel",), params=cyl_params(geo_j, 3)),
        Component("joint_motor", "slew_motor", ("slew_a", "slew_b"), links=("vessel",),
                  params={"displacement": 0.005, "gear_ratio": 40.0}),
        Component("controller", "boom_ctrl", links=("boom_cyl",),
                  params={"kp": kp_boom, "tau_ref": 1.0, "v_max": v_cyl, "u_max": 5e-3, "mode": 1, "x_init": x_b0,
                          "schedule_t": [t_boom, t_boom + ramp(x_b1 - x_b0, v_cyl)], "schedule_x": [x_b0, x_b1]}),
        Component("controller", "jib_ctrl", links=("jib_cyl",),
                  params={"kp": kp_jib, "tau_ref": 1.0, "v_max": v_cyl, "u_max": 5e-3, "mode": 1, "x_init": x_j0,
                          "schedule_t": [t_jib, t_jib + ramp(x_j1 - x_j0, v_cyl)], "schedule_x": [x_j0, x_j1]}),
        Component("controller", "slew_ctrl", links=("slew_motor",),
                  params={"kp": kp_slew, "tau_ref": 1.0, "v_max": v_slew, "u_max": 5e-3, "mode": 1, "x_init": q1,
                          "schedule_t": [t_slew, t_slew + ramp((slew_to - 90.0) * DEG, v_slew)],
                          "schedule_x": [q1, slew_to * DEG]}),
        *(Component("valve43", f"{a}_valve", (supply, "tank", f"{a}_a", f"{a}_b"), links=(f"{a}_ctrl",),
                    params={"load_check": float(bool(load_check))})
          for a, supply in (("boom", "hp_supply"), ("jib", "hp_supply"), ("slew", "lp_supply"))),
    ]
    params = {"current_speed": 0.2 if hs > 0 else 0.0, "q1_init": q1, "q2_init": q2, "q3_init": q3,
              "actuation": 1, "payload_mass": payload_mass,
              "payload_volume": payload_mass / 7850.0, "wire_length": wire_length,
              "q2_min": 0.0, "q3_min": -90.0 * DEG,
              "slew_friction_model": 2, "slew_friction_b": 1e5,
              "boom_friction_model": 2, "boom_friction_b": 1e5,
              "jib_friction_model": 2, "jib_friction_b": 1e5}
    links = ["boom_cyl", "jib_cyl", "slew_motor"] + (["dp"] if dp else [])
    links += _winch(winch, nodes, comps, params, payload_mass * G)      # the payload hangs in air
    vessel = Component("crane_vessel", "vessel", links=tuple(links), params=params)
    comps.append(vessel)
    if dp:
        comps.append(_crane_dp(0.0, 0.1, payload_mass))
    db = _use_hydro(comps, hydro, hydro_db)
    return Case("crane_operation", nodes, comps, _fluid(False), SolverSettings(), t_end=t_end, dt_out=0.05,
                description="the crane operation (Table 6.4, 6.6): hydraulics drive the crane on the vessel, one solver",
                sea=sea, hydro=db)


# -- lowering through the splash zone, with and without heave compensation (issue 18) -----------

#: payload_shape of crane_vessel for each shape name (csrc/crane/splash.h)
PAYLOAD_SHAPES = {"box": 1, "vertical_cylinder": 2, "horizontal_cylinder": 3, "sphere": 4}
RHO_SEA = 1025.0


def payload_volume(shape: str, length: float, width: float, height: float) -> float:
    """The closed volume (m^3) of a splash-zone payload: box length x width x height;
    vertical cylinder of diameter width and height height; horizontal cylinder of
    diameter height and length length; sphere of diameter height (crane_vessel's
    payload_length, payload_width, payload_height)."""
    if shape == "box":
        return length * width * height
    if shape == "vertical_cylinder":
        return math.pi * width ** 2 / 4 * height
    if shape == "horizontal_cylinder":
        return math.pi * height ** 2 / 4 * length
    if shape == "sphere":
        return math.pi * height ** 3 / 6
    raise ValueError(f"shape = {shape!r} is unknown: allowed {', '.join(PAYLOAD_SHAPES)}")


def _sinks(a):
    vol = payload_volume(a.get("shape", "box"), a.get("length", 2.5), a.get("width", 2.5), a.get("height", 2.0))
    return RHO_SEA * vol


_SIZE_WHY = "a lifted module is decimetres to about 20 m across"
#: the tip of the Appendix E crane at boom 30 deg, jib -30 deg: 3 m (mount) + 6 m (column)
#: + 8 sin 30 m (boom) above the calm waterline, the jib level
_TIP_HEIGHT = 3.0 + 6.0 + 8.0 * math.sin(30 * DEG)


#: the hydraulic winch's circuit (winch="hydraulic"): supply pressure, relief setting and the
#: motor's load pressure holding the static hook load (the displacement is sized for it)
WINCH_P_SUPPLY, WINCH_P_RELIEF, WINCH_DP_HOLD = 210e5, 250e5, 120e5
WINCH_DRUM_RADIUS, WINCH_GEAR_RATIO = 0.5, 20.0
KP_WINCH = 1.5          # the speed controller's gains in units of the paying-out feed-forward
KI_WINCH = 3.0          # 1/s: the integral's corner at 2 rad/s


def hydraulic_winch(nodes: list, comps: list, hook_load: float, crane: str = "vessel", v_max: float = 1.0,
                    a_max: float = 0.5, tau: float = 0.05, q_pump: float = 0.02, accumulator_volume: float = 0.2,
                    p_supply: float = WINCH_P_SUPPLY, p_relief: float = WINCH_P_RELIEF) -> tuple:
    """Add a hydraulic winch on a circuit of its own to `nodes` and `comps` and return the names
    of the components the crane vessel `crane` must link to (its `winch_drive` must be 1).

    The drum (radius 0.5 m, 2000 kg m^2) is turned by a motor through a 20:1 gearbox (95 %),
    its displacement sized so that `hook_load` (N) holds at 120 bar across the motor; a
    spring brake of 1.5 times that torque holds while the command and the wire are still.
    The circuit of its own (named winch_*): a pressure-compensated pump (eq. 6.1, at most
    `q_pump`, regulating over 10 bar to `p_supply`), check valve, accumulator (pre-charge 0.6
    of the supply), relief valve cracking at `p_relief`; a 4/3 valve with load checks; the speed controller (`winch_control`) with the crane's speed and acceleration
    limits and time constant `tau`, its feed-forward from the valve's orifice law with the
    static load (the metering drops: half the supply plus the holding pressure paying out,
    half the supply less it hauling in)."""
    r, n = WINCH_DRUM_RADIUS, WINCH_GEAR_RATIO
    nd = hook_load * r / WINCH_DP_HOLD                       # n D, m^3/rad
    # the crane circuits' power unit without a bypass compensator (the pump regulates itself)
    _circuit("winch", nodes, comps, q_pump, accumulator_volume, p_supply, p_relief, (), 0.6 * p_supply,
             pump_mode=1, pump_params={"p_set": p_supply + 1e5, "dp_reg": 10e5}, p_out=p_supply)
    nodes += [Node("winch_a", volume=1e-3, p0=P_TANK + WINCH_DP_HOLD), Node("winch_b", volume=1e-3, p0=P_TANK)]
    # lowering: the motor pumps out of A through A->T and draws from P->B, the same area on
    # both: p_a - p_tank = p_supply - p_b with p_a - p_b = the holding drop
    # hauling in, P->A and B->T: p_supply - p_a = p_b - p_tank
    def opening_per_speed(dp_meter):                          # m^2 per m/s
        return nd / r / (0.9 * math.sqrt(2 * dp_meter / 870.0))
    u_ff = opening_per_speed(0.5 * (p_supply - P_TANK + WINCH_DP_HOLD))
    u_ff_in = opening_per_speed(0.5 * (p_supply - P_TANK - WINCH_DP_HOLD))
    comps += [
        Component("winch", "winch", ("winch_a", "winch_b"), links=(crane,),
                  params={"drum_radius": r, "drum_inertia": 2000.0, "gear_ratio": n, "displacement": nd / n,
                          "efficiency": 0.95, "j_motor": 0.5, "brake_torque": 1.5 * hook_load * r}),
        Component("winch_control", "winch_ctrl", links=("winch",),
                  params={"kp": KP_WINCH * u_ff, "ki": KI_WINCH * u_ff, "u_ff": u_ff, "u_ff_in": u_ff_in, "tau_ref": tau, "a_max": a_max, "v_max": v_max,
                          "u_max": 4 * v_max * u_ff_in}),
        Component("valve43", "winch_valve", ("winch_supply", "tank", "winch_a", "winch_b"), links=("winch_ctrl",),
                  params={"load_check": 1.0}),
    ]
    return ("winch",)


def _static_tension(params: dict) -> float:
    """The hook load (N) of the crane vessel with `params` at its static start (calm water:
    the payload hanging still, its buoyancy and the wire's weight included)."""
    sim = _static_sim(params)
    return float(sim.signals(0.0, sim.initial_state())["vessel.tension"])


def _static_sim(params: dict):
    """A Simulator of the crane vessel alone with `params` (its static start is its initial state)."""
    from .simulator import Simulator
    return Simulator(Case("static", [], [Component("crane_vessel", "vessel", params=dict(params))], Fluid(),
                          SolverSettings()))


def _static_payload_depth(params: dict, wire_length: float) -> float:
    """Depth (m) of the payload's centre hanging still on wire_length over the side (the
    slew at its end, 90 deg), the hull in its static heave, heel and trim: the crane
    vessel's own static start (0.5 ms)."""
    p = {k: v for k, v in params.items() if k not in ("q1_t", "q1_x", "winch_t", "winch_v")}
    p.update(q1_init=90 * DEG, wire_length=wire_length, ahc=0)
    try:
        sim = _static_sim(p)
    except ValueError as e:             # the vessel names its pose: say which argument heeled it there
        if "lifts a corner of the bottom" not in str(e):
            raise
        raise ValueError(f"payload_mass = {p['payload_mass']:g} kg hung over the side (the slew's end, 90 deg) on "
                         f"{wire_length:.4g} m of wire heels the hull out of the small-angle hydrostatics' range: "
                         f"{e}; allowed a lighter payload (in air over the side the bottom stays wet up to about 35 t, "
                         "in the water more: the heel limit binds before PAYLOAD_MAX's 10 deg)") from None
    return float(sim.initial_state()[list(sim.state_names).index("vessel.payload_D")])


@declare(HS, TP_TABLE_BAND,
         replace(PAYLOAD, lo_limit=Limit(_sinks, "the payload must sink: heavier than the 1025 kg/m^3 sea water its "
                                                 "shape displaces (shape, length, width, height)", open=True)),
         Arg("shape", str, choices=tuple(PAYLOAD_SHAPES), doc="the payload's shape (DNV-RP-H103 splash-zone loads)"),
         Arg("ahc", bool, doc="active heave compensation of the winch from t_lower on"),
         Arg("length", float, "m", 0.1, 20.0, doc="box length, horizontal cylinder length", why=_SIZE_WHY),
         Arg("width", float, "m", 0.1, 20.0, doc="box width, vertical cylinder diameter", why=_SIZE_WHY),
         Arg("height", float, "m", 0.1, 20.0, doc="box and vertical cylinder height; horizontal cylinder and "
                                                 "sphere diameter", why=_SIZE_WHY),
         Arg("depth", float, "m", 10.0, 2000.0, doc="depth of the payload's centre to lower it to",
             why="at 10 m the payload is below the splash zone of the seas lifts are planned in (Hs up to about "
                 "3 m); offshore cranes lower to about 3000 m"),
         Arg("v_lower", float, "m/s", 0.05, 1.0, doc="lowering speed of the winch",
             why="the winch's speed limit (crane_vessel.winch_v_max, 1 m/s); below 5 cm/s the lowering takes hours"),
         Arg("mru_delay", float, "s", 0.0, 2.0, doc="the MRU's measurement delay",
             why="a compensator is useless beyond a quarter wave period's delay; 2 s is a quarter of Tp 8 s"),
         Arg("ahc_kp", float, "1/s", 0.0, 2.0, optional=True,
             doc="AHC feedback gain on the payload's depth error (None: 0.1, with phc half the gas spring's "
                 "stable limit, osom.splash.ahc_kp_limit)",
             why="at most 1 / (4 winch_tau) = 5 1/s with the 50 ms winch; 2 keeps the loop well damped"),
         Arg("t_lift", float, "s", 0.0, 1e4, doc="time the winch lifts the payload 1 m off the deck"),
         Arg("t_slew", float, "s", 0.0, 1e4, doc="time the slew turns the payload out over the side (0 to 90 deg)"),
         Arg("t_lower", float, "s", 0.0, 1e4, doc="time the lowering (and the AHC) starts",
             lo_limit=Limit(lambda a: a.get("t_slew", 10.0) + 90 * DEG / JOINT_SPEED + 2.0,
                            "the payload must be over the side first: t_slew = {t_slew} s plus the 15.7 s slew "
                            "at 0.1 rad/s and 2 s")),
         Arg("phc", bool, doc="a passive heave compensator in the wire path (osom.splash.phc_params: natural period "
                              "16 s with the payload submerged, 4 m stroke); with ahc the AHC's depth estimate "
                              "adds its measured stroke"),
         WINCH, NW, SEED, DP, T_END)
def splash_zone_lowering(hs: float = 2.5, tp: float = 8.0, payload_mass: float = 25e3, shape: str = "box",
                         ahc: bool = True, length: float = 2.5, width: float = 2.5, height: float = 2.0,
                         depth: float = 100.0, v_lower: float = 0.5, mru_delay: float = 0.0, ahc_kp: float | None = None,
                         t_lift: float = 2.0, t_slew: float = 10.0, t_lower: float = 30.0, phc: bool = False,
                         winch: str = "ideal", nw: int = 50, seed: int = 0, dp: bool = True, t_end: float = 360.0) -> Case:
    """Lowering a payload through the splash zone to 100 m, with or without active heave compensation.

    The Table 3.1 vessel on DP with the Appendix E crane (boom 30 deg, jib -30 deg) and a
    `shape` payload (box, vertical_cylinder, horizontal_cylinder, sphere; its
    DNV-RP-H103 splash-zone loads: slamming, varying buoyancy, added mass, drag,
    csrc/crane/splash.h) on 4 m of wire over the deck: the winch lifts it 1 m off the
    deck from t_lift, the slew turns it 90 deg out over the starboard side from t_slew,
    and from t_lower the winch lowers it at v_lower (2 s ramps) through the splash zone
    until its centre is `depth` below the calm surface (the length from the static
    hanging state at that depth, heel and sinkage included; with AHC, which holds the
    depth in the earth frame, the distance from its static depth over the side), where
    it holds.  With `ahc`
    the winch is actively compensated from t_lower on: the MRU measures the crane tip's
    heave (with `mru_delay`) and the winch pays out what the tip rises, plus `ahc_kp`
    times the payload's depth error (its depth estimated as tip + wire).  The winch
    answers in 50 ms (winch_tau), as a compensating winch must (with the default
    0.5 s a compensator removes only about 60 % of an 8 s heave); its limits stay 1 m/s
    and 0.5 m/s^2.  The sea: JONSWAP Hs `hs`, Tp `tp` (gamma 3, 3-21 s, waves going
    north, the way the bow points), 0.2 m/s current.  `winch`: 'ideal' (the crane vessel's
    speed-limited drive) or 'hydraulic' (`hydraulic_winch`: drum, brake and motor on a circuit
    of its own, its 4/3 valve under a speed controller with the same limits and 50 ms).
    `phc`: the passive compensator of osom.splash.phc_params in the wire path (sized for the
    submerged payload; in air the rod rests on its end stop), alone (ahc=False) or with the AHC
    (whose depth estimate is then tip + wire + the compensator's measured stroke; its depth
    loop around the gas spring is stable only for ahc_kp below osom.splash.ahc_kp_limit,
    0.082 1/s, so ahc_kp defaults to half of it there)."""
    from .waves import Sea
    if phc and ahc:
        from .splash import ahc_kp_limit, ahc_kp_with_phc
        kp_max = ahc_kp_limit()
        if ahc_kp is None:
            ahc_kp = ahc_kp_with_phc()
        elif ahc_kp >= kp_max:
            raise ValueError(f"splash_zone_lowering: ahc_kp = {ahc_kp} 1/s with phc = True: allowed below "
                             f"{kp_max:.4g} 1/s, the AHC's depth loop around the passive compensator's gas spring "
                             f"is unstable beyond it (osom.splash.ahc_kp_limit)")
    elif ahc_kp is None:
        ahc_kp = 0.1
    sea = None
    if hs > 0:
        sea = Sea(hs=hs, tp=tp, gamma=3.0, nw=nw, seed=seed, heading=0.0, t_up=21.0, t_dwn=3.0,
                  discretisation="equal_energy", random_frequency=True)
    l0, lift = 4.0, 1.0
    v_lift = 0.2
    params = {"current_speed": 0.2 if hs > 0 else 0.0, "q1_init": 0.0, "q2_init": 30 * DEG, "q3_init": -30 * DEG,
              "payload_mass": payload_mass, "payload_shape": PAYLOAD_SHAPES[shape], "payload_length": length,
              "payload_width": width, "payload_height": height, "wire_length": l0, "winch_tau": 0.05,
              "q1_t": [t_slew, t_slew + 90 * DEG / JOINT_SPEED], "q1_x": [0.0, 90 * DEG],
              "winch_t": [t_lift, t_lift + 1.0, t_lift + lift / v_lift, t_lift + 1.0 + lift / v_lift,
                          0.0, 0.0, 0.0, 0.0],
              "winch_v": [0.0, -v_lift, -v_lift, 0.0, 0.0, v_lower, v_lower, 0.0],
              "ahc": 1 if ahc else 0, "ahc_t_on": t_lower, "ahc_kp": ahc_kp, "mru_delay": mru_delay}
    if phc:
        from .splash import phc_params
        params.update(phc_params(payload_mass, payload_volume(shape, length, width, height), rho=RHO_SEA))
    if ahc:
        # the compensated winch holds the payload's depth in {n}, so it lowers by the depth
        # to go from where the payload is over the side (the tip rises a metre as the load
        # goes into the water and the hull heels back, which the AHC pays out)
        lower = depth - _static_payload_depth(params, l0 - lift)
    else:
        # the wire length that hangs the payload's centre at `depth` over the side in calm
        # water: from the tip's height on an upright hull, corrected twice by the static state
        # at the slewed pose (the heel and sinkage under the load lower the tip by 1-2 m)
        l_end = depth + _TIP_HEIGHT
        for _ in range(2):
            l_end += depth - _static_payload_depth(params, l_end)
        lower = l_end - (l0 - lift)
    params["winch_t"][4:] = [t_lower, t_lower + 2.0, t_lower + lower / v_lower, t_lower + 2.0 + lower / v_lower]
    nodes, comps = [], []
    links = (("dp",) if dp else ()) + _winch(winch, nodes, comps, params, payload_mass * G)
    vessel = Component("crane_vessel", "vessel", links=links, params=params)
    comps = [vessel] + ([_crane_dp(0.0, 0.1, payload_mass)] if dp else []) + comps
    return Case("splash_zone_lowering", nodes, comps, Fluid(), SolverSettings(), t_end=t_end, dt_out=0.1,
                description="lowering a payload from the deck through the splash zone to 100 m, with or without "
                            "active heave compensation (DNV-RP-H103 splash-zone loads)", sea=sea)
