/* poppet.c - dynamic poppet valves: pressure relief valve (thesis 5.1.4) and
 * bypass pressure compensator (5.1.5). */
/* The disc of radius r (area A = pi r^2) sits on a spring of stiffness k,
 * pre-compressed by x0.  With lift x in [0, x_max] (end-stop bumpers) the
 * curtain area A_op = 2 pi r x passes Q by the orifice law (eq. 5.5), and the
 * jet pushes the disc closed with the flow force F = k_flow rho Q^2 / A_op
 * (eq. 5.6).  The disc moves by
 *   m x'' = A (p_in - p_ref) - k (x0 + x) - c x' - F_flow + F_stop
 * where p_ref is the outlet pressure (relief valve) or the pilot pressure
 * (compensator): p_pilot = p_tank + max over the linked actuators of their
 * load pressure |p_a - p_b| - the logic box.  The relief valve opens at
 * k x0 / A (eq. 6.2); the compensator holds its inlet dp_set above the pilot.
 * Ports: in, out (tank).  States: x, v, volume discharged, and loss =
 * int (p_in - p_out) Q dt (J), the throttling loss in the curtain: all the
 * power the oil gives the valve.  The disc displaces no oil in this model (no
 * chamber volume A x), so its kinetic and spring energy and its damping and
 * bumper losses are not drawn from the network and are not in its balance. */
#include <math.h>
#include <stdio.h>
#include "hydraulics.h"

enum { R_RDISC, R_K, R_X0, R_MASS, R_DAMP, R_CD, R_KFLOW, R_XMAX, R_KSTOP, R_CSTOP, R_NP };

/* r_disc from 0.1 mm: a tenth of the relief_valve factory's own lower bound (1 mm)
 * and far below any poppet seat made; below ~1e-154 m pi r^2 underflows to 0 and
 * the cracking pressure p_out + k x0 / (pi r^2) of eq. 6.2 is inf (it was reached
 * from r = 1e-160 m, which the range (0, 10] took) */
#define POPPET_COMMON(r_def, k_def, x0_def, c_def) \
    {"r_disc", "m", r_def, 1e-4, 10, 0, 1, "disc (seat) radius"}, \
    {"k_spring", "N/m", k_def, 0, 1e12, 1, 1, "spring stiffness"}, \
    {"x0", "m", x0_def, 0, 100, 1, 1, "spring pre-compression"}, \
    {"mass", "kg", 0.5, 0, 1e4, 1, 1, "moving mass of disc and spring"}, \
    {"damping", "N s/m", c_def, 0, 1e9, 0, 1, "viscous damping of the disc motion"}, \
    {"cd", "-", 0.9, 0, 1, 1, 1, "discharge coefficient (Appendix E)"}, \
    {"k_flow", "-", 0.4, 0, 10, 0, 1, "flow-force coefficient of eq. 5.6 (cos 69 deg / cd)"}, \
    {"x_max", "m", 0.1, 0, 10, 1, 1, "lift at the upper bumper (Appendix E: 0.1 m)"}, \
    {"k_stop", "N/m", 1e8, 0, 1e14, 1, 1, "bumper stiffness"}, \
    {"c_stop", "N s/m", 1e4, 0, 1e12, 0, 1, "bumper damping"}

static const osom_param_spec relief_params[] = {
    /* opens at 150 bar: k x0 = 150e5 pi 0.08^2 (eq. 6.2, case 6.2.2) */
    /* damping 1e4 N s/m: below ~5e3 the disc chatters against the line volume */
    POPPET_COMMON(0.08, 3015000.0, 0.1, 1e4),
};
static const osom_param_spec comp_params[] = {
    /* a soft spring: 3 bar at x0 = 0.3 m on a 0.05 m disc, +1 bar at full lift */
    /* damping 1e4 N s/m (a damping orifice): much lighter, the open disc
     * chatters against the accumulator and costs the solver many steps */
    POPPET_COMMON(0.05, 7854.0, 0.3, 1e4),
};
static const char *const poppet_ports[] = {"in", "out"};
static const osom_var_spec poppet_states[] = {
    {"x", "m", 1e-3, "disc lift off the seat (open for x > 0; slightly negative pressed into the seat bumper)"},
    {"v", "m/s", 1e-2, "disc velocity dx/dt, positive opening"},
    {"volume", "m^3", 1e-3, "integral of q: oil volume discharged from in to out", 1},
    {"loss", "J", 1e3, "integral of (p_in - p_out) q: throttling loss in the curtain", 1},
};
static const osom_var_spec relief_signals[] = {
    {"q", "m^3/s", 1e-3, "flow from in to out through the curtain area 2 pi r_disc x"},
    {"p_in", "Pa", 1e5, "inlet pressure, absolute: the in node's pressure"},
    {"f_flow", "N", 1e3, "flow (jet) force on the disc, k_flow rho q^2 / A_op, positive closing for forward flow (eq. 5.6)"},
    {"p_crack", "Pa", 1e5, "cracking pressure, absolute: p_out + k_spring x0 / (pi r_disc^2) (eq. 6.2)"},
};
static const osom_var_spec comp_signals[] = {
    {"q", "m^3/s", 1e-3, "bypass flow from in to out through the curtain area 2 pi r_disc x"},
    {"p_in", "Pa", 1e5, "inlet pressure, absolute: the in node's pressure"},
    {"f_flow", "N", 1e3, "flow (jet) force on the disc, k_flow rho q^2 / A_op, positive closing for forward flow (eq. 5.6)"},
    {"p_pilot", "Pa", 1e5, "pilot pressure, absolute: p_tank + the largest load pressure of the linked actuators (the logic box)"},
};

double osom_poppet_area(double r, double x) { return x > 0.0 ? 2.0 * M_PI * r * x : 0.0; }

/* Flow and flow force through the curtain; F = k_flow rho Q (Q / A_op), with
 * Q / A_op taken from the orifice law so that it stays finite at x = 0.  */
static double poppet_flow(const double *p, const osom_fluid *f, double x, double dp, double *fflow)
{
    double a = osom_poppet_area(p[R_RDISC], x);
    double q = osom_orifice_q(p[R_CD], a, dp, f->rho, f->dp_lam);
    double vel = osom_orifice_q(p[R_CD], 1.0, dp, f->rho, f->dp_lam);   /* Q / A_op */
    *fflow = a > 0.0 ? p[R_KFLOW] * f->rho * q * vel : 0.0;
    if (q < 0.0) *fflow = -*fflow;   /* sign(Q) rho Q^2/A: closing for forward flow */
    return q;
}

static void poppet_motion(osom_io *io, double p_ref, double *q_out, double *ff_out)
{
    const double *p = io->p, *x = io->x;
    double area = M_PI * p[R_RDISC] * p[R_RDISC];
    double ff, dp = io->pn[0] - io->pn[1];
    double q = poppet_flow(p, io->fluid, x[0], dp, &ff);
    double f = area * (io->pn[0] - p_ref) - p[R_K] * (p[R_X0] + x[0]) - p[R_DAMP] * x[1] - ff
             + osom_end_stop(x[0], x[1], 0.0, p[R_XMAX], p[R_KSTOP], p[R_CSTOP]);
    io->dx[0] = x[1];
    io->dx[1] = f / p[R_MASS];
    io->dx[2] = q;
    io->dx[3] = dp * q;
    io->q[0] = q; io->q[1] = -q;
    *q_out = q; *ff_out = ff;
}

/* start pressed into the seat bumper by the spring preload (no pressure yet),
 * so a run does not open with a stiff settling transient */
static void poppet_init(const double *p, double *x)
{
    x[0] = -p[R_K] * p[R_X0] / (p[R_K] + p[R_KSTOP]);
    x[1] = 0.0; x[2] = 0.0; x[3] = 0.0;
}

static void relief_eval(osom_io *io)
{
    double q, ff;
    poppet_motion(io, io->pn[1], &q, &ff);
    if (io->sig) {
        const double *p = io->p;
        io->sig[0] = q; io->sig[1] = io->pn[0]; io->sig[2] = ff;
        io->sig[3] = io->pn[1] + p[R_K] * p[R_X0] / (M_PI * p[R_RDISC] * p[R_RDISC]);
    }
}

/* which load pressure the logic box picks: the first largest above 0, -1 none */
static int logic_box_pick(int n, const double *load_pressures)
{
    double m = 0.0;
    int k = -1;
    for (int i = 0; i < n; i++)
        if (load_pressures[i] > m) { m = load_pressures[i]; k = i; }
    return k;
}

/* the logic box: the largest load pressure among the linked actuators (0 if none is positive) */
double osom_logic_box(int n, const double *load_pressures)
{
    int k = logic_box_pick(n, load_pressures);
    return k >= 0 ? load_pressures[k] : 0.0;
}

static void comp_eval(osom_io *io)
{
    double pilot = io->fluid->p_tank + osom_logic_box(io->nin, io->in);
    double q, ff;
    poppet_motion(io, pilot, &q, &ff);
    if (io->sig) { io->sig[0] = q; io->sig[1] = io->pn[0]; io->sig[2] = ff; io->sig[3] = pilot; }
}

/* the poppet's partials, p_ref a constant: m v' = A (p_in - p_ref) - k (x0 + x)
 * - c v - F(x, dp) + F_stop(x, v), Q = A_op(x) q1(dp) with q1 = Q / A_op, and
 * F = k_flow rho sign(Q) Q q1; the rows of volume and loss stay zero        */
static void poppet_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p, *x = io->x;
    const osom_fluid *fl = io->fluid;
    double dp = io->pn[0] - io->pn[1];
    double a = osom_poppet_area(p[R_RDISC], x[0]);
    double q1 = osom_orifice_q(p[R_CD], 1.0, dp, fl->rho, fl->dp_lam);
    double dq_dx = a > 0.0 ? 2.0 * M_PI * p[R_RDISC] * q1 : 0.0;
    double dq_ddp = osom_orifice_dq(p[R_CD], a, dp, fl->rho, fl->dp_lam);
    double df_dx = 0.0, df_ddp = 0.0;               /* of the flow force */
    if (a > 0.0) {
        double q = osom_orifice_q(p[R_CD], a, dp, fl->rho, fl->dp_lam);
        double kr = (q < 0.0 ? -1.0 : 1.0) * p[R_KFLOW] * fl->rho;
        df_dx = kr * dq_dx * q1;
        df_ddp = kr * (dq_ddp * q1 + q * osom_orifice_dq(p[R_CD], 1.0, dp, fl->rho, fl->dp_lam));
    }
    double ds_dx, ds_dv;
    osom_end_stop_d(x[0], x[1], 0.0, p[R_XMAX], p[R_KSTOP], p[R_CSTOP], &ds_dx, &ds_dv);
    double area = M_PI * p[R_RDISC] * p[R_RDISC], m = p[R_MASS];
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_X(jl, 1)) = 1.0;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 0)) = (-p[R_K] - df_dx + ds_dx) / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 1)) = (-p[R_DAMP] + ds_dv) / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_P(jl, 0)) = (area - df_ddp) / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_P(jl, 1)) = df_ddp / m;
    OSOM_J(jl, OSOM_JR_Q(jl, 0), OSOM_JC_X(jl, 0)) = dq_dx;   /* port b takes -Q */
    OSOM_J(jl, OSOM_JR_Q(jl, 1), OSOM_JC_X(jl, 0)) = -dq_dx;
    osom_jac_path(jl, 0, 1, dq_ddp);
}

/* relief valve: p_ref = p_out adds -A / m to d v' / d p_out */
static void relief_jac(osom_io *io, osom_jac_local *jl)
{
    poppet_jac(io, jl);
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_P(jl, 1)) -= M_PI * io->p[R_RDISC] * io->p[R_RDISC] / io->p[R_MASS];
}

/* compensator: p_ref = p_tank + the picked load pressure, d v' / d in_k = -A / m */
static void comp_jac(osom_io *io, osom_jac_local *jl)
{
    poppet_jac(io, jl);
    int k = logic_box_pick(io->nin, io->in);
    if (k >= 0)
        OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_IN(jl, k)) = -M_PI * io->p[R_RDISC] * io->p[R_RDISC] / io->p[R_MASS];
}

const osom_comp_type osom_type_relief_valve = {
    .name = "relief_valve", .doc = "pressure relief valve as a dynamic poppet with flow force",
    .nports = 2, .ports = poppet_ports,
    .np = R_NP, .params = relief_params,
    .nx = 4, .states = poppet_states,
    .nsig = 4, .signals = relief_signals,
    .init = poppet_init, .eval = relief_eval, .jac = relief_jac,
};

const osom_comp_type osom_type_compensator = {
    .name = "compensator", .doc = "bypass pressure compensator piloted by the logic box",
    .nports = 2, .ports = poppet_ports,
    .np = R_NP, .params = comp_params,
    .nx = 4, .states = poppet_states,
    .nsig = 4, .signals = comp_signals,
    .min_links = 1, .max_links = OSOM_MAX_LINKS, .link_out = "load_pressure",
    .init = poppet_init, .eval = comp_eval, .jac = comp_jac,
};
