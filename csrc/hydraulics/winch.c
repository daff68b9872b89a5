/* winch.c - the hydraulic winch (issue 18): drum, brake and a hydraulic motor
 * through a gearbox (winch), and its speed controller (winch_control). */
/* winch: a motor of displacement D (m^3/rad) turns the drum (radius r) through a
 * gearbox n:1 (motor turns per drum turn) of efficiency eta, as the motor of
 * thesis 5.1.7 (motor.c) turns its load.  It links to the crane_vessel, whose
 * wire it hauls: it reads the wire's paid-out length l, its speed l' (paying
 * out positive) and the winch's speed command (crane_vessel's outputs
 * wire_length, wire_speed, winch_cmd: the schedule, the input and the AHC).
 * The drum turns at w = l' / r (paying out positive), the motor at n w.  Port A
 * is the hoisting side: p_a > p_b hauls in.
 *   hydraulic torque at the drum, hauling in:  tau_h = n D (p_a - p_b)
 *   gearbox loss:   T_g = (1 - eta) |tau_h| tanh(w / w_s)
 *   brake:          T_b = b T_hold tanh(w / w_b)
 *   drum torque, paying out:  tau = -tau_h - T_g - T_b
 *   flows: q_A = -D n w + c (p_a - p_b) drawn from A, returned into B
 * The losses oppose the drum's turning (T_g w >= 0, T_b w >= 0); w_s and w_b
 * are the slip speeds that make them smooth (a brake holds a load below T_hold
 * creeping at w_b atanh(T / T_hold)).  The drum and the motor's rotor are the
 * crane's to move: the outputs f_winch = tau / r (the drum's force along the
 * wire, paying out positive) and m_winch = (J_drum + n^2 J_motor) / r^2 (their
 * inertia reflected onto the wire) give crane_vessel (winch_drive = 1)
 *   m_winch l'' = T_wire + f_winch.
 * Brake: b in [0, 1] engages towards 1 when the command and the wire are still
 * (|v_cmd| and |l'| below brake_v_on; once past b = 1/2, while the command is)
 * or the input estop is 1, and releases
 * towards 0 otherwise, with time constant brake_tau (its spring and release
 * piston).  On estop the speed command passed on (v_cmd) is 0.
 * Chamber volumes fixed (v0_a, v0_b: the motor and its lines).
 * States: b, leak volume, and energy quadratures (J): work = int tau w dt, the
 * work on the drum and the wire (what the crane receives), loss_friction =
 * int T_g w dt (the gearbox), loss_brake = int T_b w dt, loss_leak =
 * int (p_a - p_b) Q_leak dt.  With gauge pressures (core/rhs.c) the oil gives
 * (p_a - p_b) q_A, the sum of the four rates.
 *
 * winch_control: the speed controller (thesis 5.1.9's structure for a speed):
 * the command v_cmd clipped to +-v_max, a rate-limited first-order reference
 * filter (osom_rate_filter: time constant tau_ref, acceleration at most a_max)
 * giving v_ref, and a valve command of feed-forward plus proportional feedback
 *   u = -(1 - b) clip(u_ff v_ref + kp e + ki int e dt, u_max),  e = v_ref - l'
 * (the integral is conditional: it stops while the clipped command pushes
 * the way e does, and while the brake holds, b > 1/2)
 * with u_ff paying out (v_ref >= 0) and u_ff_in hauling in: the valve's
 * metering drops differ with the direction under a load (the minus: u > 0 opens the 4/3 valve's P->A, hauling in; (1 - b): the
 * valve stays shut while the brake holds).  It links to its winch (outputs
 * velocity, v_cmd, brake).  States: v_ref, the integral of e.                                   */
#include <math.h>
#include "hydraulics.h"

/* ---- winch ------------------------------------------------------------------- */

enum { W_R, W_J, W_D, W_N, W_ETA, W_JM, W_LEAK, W_V0A, W_V0B, W_TB, W_WB, W_TAUB, W_VON, W_WS, W_NP };

static const osom_param_spec w_params[] = {
    {"drum_radius", "m", 0.5, 0, 100, 1, 1, "drum radius at the wire's working layer"},
    {"drum_inertia", "kg m^2", 2000.0, 0, 1e9, 0, 1, "drum inertia about its axis"},
    {"displacement", "m^3/rad", 5e-4, 0, 10, 1, 1, "motor displacement per radian"},
    {"gear_ratio", "-", 20.0, 0, 1e6, 1, 1, "motor turns per drum turn"},
    {"efficiency", "-", 0.95, 0, 1, 1, 1, "gearbox efficiency: its loss is (1 - efficiency) of the hydraulic torque"},
    {"j_motor", "kg m^2", 0.5, 0, 1e6, 0, 1, "motor rotor inertia"},
    {"leakage", "m^3/(s Pa)", 5e-12, 0, 1e-3, 0, 1, "inner leakage coefficient A <-> B"},
    {"v0_a", "m^3", 0.005, 0, 100, 1, 1, "volume of chamber A (hoisting side) with its line"},
    {"v0_b", "m^3", 0.005, 0, 100, 1, 1, "volume of chamber B with its line"},
    {"brake_torque", "N m", 4e5, 0, 1e12, 0, 1, "brake holding torque at the drum"},
    {"brake_slip", "rad/s", 1e-3, 0, 1e3, 1, 1, "drum speed at which the brake gives 0.76 of its torque"},
    {"brake_tau", "s", 0.2, 0, 1e3, 1, 1, "brake engagement and release time constant"},
    {"brake_v_on", "m/s", 1e-4, 0, 10, 0, 1, "the brake engages when the command and the wire speed are below this"},
    {"gear_slip", "rad/s", 1e-2, 0, 1e3, 1, 1, "drum speed at which the gearbox loss reaches 0.76 of its value"},
};
static const char *const w_ports[] = {"A", "B"};
static const osom_var_spec w_states[] = {
    {"brake", "-", 1.0, "brake engagement b in [0, 1]: first-order (brake_tau) towards 1 when holding or on estop, else 0"},
    {"leak_volume", "m^3", 1e-3, "integral of the inner leakage flow from A to B, leakage (p_a - p_b)", 1},
    {"work", "J", 1e5, "integral of the drum torque (paying out) times the drum speed: work on the drum and wire, what the crane receives", 1},
    {"loss_friction", "J", 1e3, "integral of t_gear times the drum speed: the gearbox loss", 1},
    {"loss_brake", "J", 1e3, "integral of t_brake times the drum speed: energy dissipated in the brake", 1},
    {"loss_leak", "J", 1e3, "integral of (p_a - p_b) times the leakage flow: energy lost to the inner leakage", 1},
};
static const osom_var_spec w_signals[] = {
    {"p_a", "Pa", 1e5, "port A (hoisting side) pressure, absolute: its node's pressure"},
    {"p_b", "Pa", 1e5, "port B pressure, absolute: its node's pressure"},
    {"torque", "N m", 1e3, "hydraulic torque at the drum, gear_ratio displacement (p_a - p_b), positive hauling in"},
    {"t_gear", "N m", 1e3, "gearbox loss torque at the drum, (1 - efficiency) |torque| tanh(w / gear_slip), signed as the drum speed"},
    {"t_brake", "N m", 1e3, "brake torque at the drum, brake brake_torque tanh(w / brake_slip), signed as the drum speed"},
    {"flow", "m^3/s", 1e-3, "displacement flow drawn from A, -displacement gear_ratio w (positive hauling in; leakage not included)"},
    {"omega_motor", "rad/s", 1.0, "motor shaft speed, gear_ratio w (positive paying out)"},
    {"power", "W", 1e3, "power delivered to the drum and wire, drum torque (paying out) times w"},
};
/* fx..tau3 (zero) and f_winch, m_winch: what the crane_vessel reads from every link */
static const osom_var_spec w_outs[] = {
    OSOM_ZERO_HULL_LOADS(1.0), OSOM_ZERO_JOINT_TORQUES(1.0),
    {"f_winch", "N", 1e3, "drum force along the wire, drum torque / drum_radius, positive paying out"},
    {"m_winch", "kg", 1e3, "drum and rotor inertia reflected onto the wire, (drum_inertia + gear_ratio^2 j_motor) / drum_radius^2"},
    {"velocity", "m/s", 1.0, "wire speed (the crane's wire_speed, paying out positive)"},
    {"v_cmd", "m/s", 1.0, "the crane's winch speed command passed on (0 on estop)"},
    {"brake", "-", 1.0, "brake engagement (the state brake)"},
    {"load_pressure", "Pa", 1e5, "|p_a - p_b|"},
};
enum { WO_F = 9, WO_M, WO_V, WO_CMD, WO_B, WO_LP, WO_N };
static const osom_var_spec w_inputs[] = { {"estop", "-", 1.0, "1: emergency stop, the brake engages and v_cmd is 0", 0, 0, 0.0, 1.0} };

static void w_init(const double *p, double *x)
{
    (void)p;
    x[0] = 1.0;                                    /* the brake holds at the start */
    for (int i = 1; i < 6; i++) x[i] = 0.0;
}

/* the drum's speed w, the load pressure dp = p_a - p_b, the torques and the
 * drum torque paying out: what w_outputs, w_eval and w_jac all read         */
typedef struct { double w, dp, tau_h, th_g, th_b, tg, tb, tau; } w_torques;  /* th_*: the tanh laws */

static w_torques w_eval_torques(const osom_io *io)
{
    const double *p = io->p;
    w_torques t;
    t.w = io->in[1] / p[W_R];                /* the wire's speed l' (one link: nin = 3) */
    t.dp = io->pn[0] - io->pn[1];
    t.tau_h = p[W_N] * p[W_D] * t.dp;
    t.th_g = tanh(t.w / p[W_WS]);
    t.th_b = tanh(t.w / p[W_WB]);
    t.tg = (1.0 - p[W_ETA]) * fabs(t.tau_h) * t.th_g;
    t.tb = io->x[0] * p[W_TB] * t.th_b;
    t.tau = -t.tau_h - t.tg - t.tb;
    return t;
}

static int w_estop(const osom_io *io) { return io->u[0] >= 0.5; }

static void w_outputs(osom_io *io)
{
    const double *p = io->p;
    w_torques t = w_eval_torques(io);
    for (int i = 0; i < WO_F; i++) io->out[i] = 0.0;
    io->out[WO_F] = t.tau / p[W_R];
    io->out[WO_M] = (p[W_J] + p[W_N] * p[W_N] * p[W_JM]) / (p[W_R] * p[W_R]);
    io->out[WO_V] = io->in[1];
    io->out[WO_CMD] = !w_estop(io) ? io->in[2] : 0.0;
    io->out[WO_B] = io->x[0];
    io->out[WO_LP] = fabs(t.dp);
}

static void w_eval(osom_io *io)
{
    const double *p = io->p;
    w_torques t = w_eval_torques(io);
    double ql = p[W_LEAK] * t.dp, qm = -p[W_D] * p[W_N] * t.w;
    double ld = io->in[1], vc = io->in[2];
    /* engages when the command and the wire are still, and once engaged holds
     * while the command is still (the wire's creep under the brake does not
     * release it) */
    int hold = w_estop(io) || (fabs(vc) < p[W_VON] && (fabs(ld) < p[W_VON] || io->x[0] > 0.5));
    io->q[0] = qm + ql;
    io->q[1] = -(qm + ql);
    io->vol[0] = p[W_V0A];
    io->vol[1] = p[W_V0B];
    io->dvol[0] = io->dvol[1] = 0.0;
    io->dx[0] = ((hold ? 1.0 : 0.0) - io->x[0]) / p[W_TAUB];
    io->dx[1] = ql;
    io->dx[2] = t.tau * t.w;
    io->dx[3] = t.tg * t.w;
    io->dx[4] = t.tb * t.w;
    io->dx[5] = ql * t.dp;
    if (io->sig) {
        double *s = io->sig;
        s[0] = io->pn[0]; s[1] = io->pn[1]; s[2] = t.tau_h; s[3] = t.tg; s[4] = t.tb; s[5] = qm;
        s[6] = p[W_N] * t.w; s[7] = t.tau * t.w;
    }
}

/* with w = l' / r: the drum's force f = tau / r and its partials in p_a, p_b
 * (the hydraulic torque and the gearbox loss's |tau_h|), l' (the losses'
 * tanh laws) and b (the brake); q_A = -q_B = -D n w + c (p_a - p_b); v = l',
 * v_cmd, b and |p_a - p_b| passed on; b' = (hold - b) / brake_tau with hold
 * piecewise constant                                                        */
static void w_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    w_torques t = w_eval_torques(io);
    double nd = p[W_N] * p[W_D], r = p[W_R];
    double dtau_dp = -nd - (1.0 - p[W_ETA]) * osom_dabs(t.tau_h) * nd * t.th_g;     /* d tau / d p_a */
    double dtau_dw = -(1.0 - p[W_ETA]) * fabs(t.tau_h) * (1.0 - t.th_g * t.th_g) / p[W_WS] -
                     io->x[0] * p[W_TB] * (1.0 - t.th_b * t.th_b) / p[W_WB];
    int rf = OSOM_JR_OUT(jl, WO_F);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_X(jl, 0)) = -1.0 / p[W_TAUB];
    OSOM_J(jl, rf, OSOM_JC_P(jl, 0)) = dtau_dp / r;
    OSOM_J(jl, rf, OSOM_JC_P(jl, 1)) = -dtau_dp / r;
    OSOM_J(jl, rf, OSOM_JC_X(jl, 0)) = -p[W_TB] * t.th_b / r;
    OSOM_J(jl, OSOM_JR_OUT(jl, WO_B), OSOM_JC_X(jl, 0)) = 1.0;
    osom_jac_leak_load_pressure(io, jl, p[W_LEAK], WO_LP);
    int cv = OSOM_JC_IN(jl, 1);
    OSOM_J(jl, rf, cv) = dtau_dw / (r * r);
    OSOM_J(jl, OSOM_JR_OUT(jl, WO_V), cv) = 1.0;
    if (!w_estop(io)) OSOM_J(jl, OSOM_JR_OUT(jl, WO_CMD), OSOM_JC_IN(jl, 2)) = 1.0;
    OSOM_J(jl, OSOM_JR_Q(jl, 0), cv) = -nd / r;
    OSOM_J(jl, OSOM_JR_Q(jl, 1), cv) = nd / r;
}

const osom_comp_type osom_type_winch = {
    .name = "winch",
    .doc = "hydraulic winch: drum, brake and motor through a gearbox, hauling the crane_vessel's wire",
    .level = 1,
    .nports = 2, .ports = w_ports,
    .np = W_NP, .params = w_params,
    .nx = 6, .states = w_states,
    .nsig = sizeof w_signals / sizeof w_signals[0], .signals = w_signals,
    .nout = WO_N, .outs = w_outs,
    .nu = 1, .inputs = w_inputs,
    .min_links = 1, .max_links = 1, .link_out = "wire_length", .link_width = 3,
    .init = w_init, .outputs = w_outputs, .eval = w_eval, .jac = w_jac,
};

/* ---- winch_control ------------------------------------------------------------ */

enum { WC_KP, WC_KI, WC_UFF, WC_UFFIN, WC_TAU, WC_AMAX, WC_VMAX, WC_UMAX, WC_NP };

static const osom_param_spec wc_params[] = {
    {"kp", "m^2 s/m", 2e-4, 0, 1e3, 0, 1, "proportional gain: valve opening per m/s of speed error"},
    {"ki", "m^2/m", 0.0, 0, 1e3, 0, 1, "integral gain: valve opening per m of the integrated speed error"},
    {"u_ff", "m^2 s/m", 1.4e-4, 0, 1e3, 0, 1, "feed-forward: valve opening per m/s of reference speed, paying out"},
    {"u_ff_in", "m^2 s/m", 2.7e-4, 0, 1e3, 0, 1, "feed-forward: valve opening per m/s of reference speed, hauling in"},
    {"tau_ref", "s", 0.05, 0, 1e4, 1, 1, "reference filter time constant"},
    {"a_max", "m/s^2", 0.5, 0, 1e3, 1, 1, "acceleration limit of the reference"},
    {"v_max", "m/s", 1.0, 0, 1e3, 1, 1, "speed limit of the reference"},
    {"u_max", "m^2", 5e-4, 0, 1e3, 1, 1, "saturation of the valve command"},
};
static const osom_var_spec wc_states[] = {
    {"v_ref", "m/s", 1e-1, "speed reference: v_cmd through the rate-limited first-order filter tau_ref, a_max (paying out positive)"},
    {"ie", "m", 1e-2, "integral of the speed error (held while the command clips the way the error pushes, or the brake holds; 0 with ki = 0)"},
};
static const osom_var_spec wc_signals[] = {
    {"v_cmd", "m/s", 1e-1, "the winch's speed command clipped to +-v_max (paying out positive)"},
    {"error", "m/s", 1e-1, "speed error v_ref - wire speed"},
    {"u", "m^2", 1e-4, "valve command -(1 - brake) clip(u_ff v_ref + kp error + ki ie, u_max), u_ff_in in place of u_ff when v_ref < 0 (hauling in): > 0 opens P->A, hauling in"},
};
static const osom_var_spec wc_outs[] = { {"u", "m^2", 1e-4, "valve command (the signal u), read by the linked 4/3 valve"} };

/* the controller at a state, what wc_outputs, wc_eval and wc_jac all read:
 * the speed command clipped to +-v_max (vc), the speed error e = v_ref - v,
 * the command before the clip and the brake's factor (raw = u_ff v_ref + kp e
 * + ki ie), the valve command u = -(1 - b) clip(raw), and whether the clip
 * holds the integral (hold: clipped the way e pushes)                       */
typedef struct { double vc, e, raw, u; int hold; } wc_cmd;

static wc_cmd wc_command(const osom_io *io)
{
    const double *p = io->p;
    double v = io->in[0], b = io->in[2], vr = io->x[0];
    wc_cmd c;
    c.e = vr - v;
    c.vc = fmax(-p[WC_VMAX], fmin(p[WC_VMAX], io->in[1]));
    c.raw = (vr >= 0.0 ? p[WC_UFF] : p[WC_UFFIN]) * vr + p[WC_KP] * c.e + p[WC_KI] * io->x[1];
    c.u = -(1.0 - b) * osom_clip_command(c.raw, p[WC_UMAX], c.e, &c.hold);
    return c;
}

static void wc_outputs(osom_io *io) { io->out[0] = wc_command(io).u; }

static void wc_eval(osom_io *io)
{
    const double *p = io->p;
    wc_cmd c = wc_command(io);
    io->dx[0] = osom_rate_filter(c.vc, io->x[0], p[WC_TAU], p[WC_AMAX]);
    /* conditional integration: not while the command is clipped in the error's
     * direction, nor while the brake holds */
    io->dx[1] = (p[WC_KI] > 0.0 && !c.hold && io->in[2] < 0.5) ? c.e : 0.0;
    if (io->sig) {
        io->sig[0] = c.vc; io->sig[1] = c.e; io->sig[2] = c.u;
    }
}

/* u = -(1 - b) clip(u_ff v_ref + kp (v_ref - v) + ki ie): its partials where it
 * is not clipped (flat where it is), and in b; v_ref' = the rate filter's of
 * the command clipped to +-v_max (flat beyond); ie' = v_ref - v while it
 * integrates                                                                */
static void wc_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    double vr = io->x[0], b = io->in[2];
    wc_cmd c = wc_command(io);
    double uc = fmax(-p[WC_UMAX], fmin(p[WC_UMAX], c.raw));  /* the clipped command before the brake's factor */
    int ro = OSOM_JR_OUT(jl, 0);
    if (fabs(c.raw) < p[WC_UMAX]) {
        OSOM_J(jl, ro, OSOM_JC_X(jl, 0)) = -(1.0 - b) * ((vr >= 0.0 ? p[WC_UFF] : p[WC_UFFIN]) + p[WC_KP]);
        OSOM_J(jl, ro, OSOM_JC_X(jl, 1)) = -(1.0 - b) * p[WC_KI];
        OSOM_J(jl, ro, OSOM_JC_IN(jl, 0)) = (1.0 - b) * p[WC_KP];
    }
    OSOM_J(jl, ro, OSOM_JC_IN(jl, 2)) = uc;
    double g = osom_rate_filter_d(c.vc, vr, p[WC_TAU], p[WC_AMAX]);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_X(jl, 0)) = -g;
    if (fabs(io->in[1]) < p[WC_VMAX]) OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_IN(jl, 1)) = g;
    if (p[WC_KI] > 0.0 && !c.hold && b < 0.5) {
        OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 0)) = 1.0;
        OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_IN(jl, 0)) = -1.0;
    }
}

const osom_comp_type osom_type_winch_control = {
    .name = "winch_control",
    .doc = "speed controller of a hydraulic winch: rate-limited reference, feed-forward and P on its 4/3 valve",
    .level = 2,
    .nports = 0, .ports = NULL,
    .np = WC_NP, .params = wc_params,
    .nx = 2, .states = wc_states,
    .nsig = sizeof wc_signals / sizeof wc_signals[0], .signals = wc_signals,
    .nout = 1, .outs = wc_outs,
    .nu = 0, .inputs = NULL,
    .min_links = 1, .max_links = 1, .link_out = "velocity", .link_width = 3,
    .outputs = wc_outputs, .eval = wc_eval, .jac = wc_jac,
};
