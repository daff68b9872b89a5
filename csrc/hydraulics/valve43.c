/* valve43.c - 4/3 directional control valve (thesis 5.1.6, eq. 5.8). */
/* Signed command u (m^2 of opening, from a linked controller plus the input
 * "u", times 1 - hold: the input "hold", 0 by default, 1 centres the spool,
 * the crane's emergency stop, so only leakage passes): u > 0 opens P->A and B->T, u < 0 opens P->B and A->T, each with area
 * min(|u|, area_max) (the spool stroke limit); closed paths pass the leakage
 * area.  The valve dynamics are taken as instantaneous (as in the thesis).
 * load_check = 1 adds the load-drop check valves of a load-sensing section:
 * the P->A and P->B paths' area becomes leak + (a - leak) s(p_P - p_work), s
 * the check valve's smoothstep share (osom_check_valve_fraction) from 0 at
 * p_P <= p_work to 1 at check_p_open above it, so only leakage runs back from
 * a work port into P.  Without them (the thesis's valve) a load pressure
 * above the supply drives oil back into P, and a boom held by it sinks.
 * Simplifications: a real section has one check ahead of both metering
 * edges, opening on the drop across it alone against a light spring; here
 * each supply path's check opens on that path's whole drop, from zero, and a
 * shut check passes the spool's leakage area.
 * Ports: P, T, A, B.  States: volume in at P, volume out at T, and loss =
 * int sum dp Q dt over the four paths (J, throttling and leakage).          */
#include <math.h>
#include <stdio.h>
#include "hydraulics.h"

enum { V_CD, V_AMAX, V_LEAK, V_LCHECK, V_CHKOPEN, V_NP };

static const osom_param_spec v43_params[] = {
    {"cd", "-", 0.9, 0, 1, 1, 1, "discharge coefficient (Appendix E)"},
    {"area_max", "m^2", 5e-3, 0, 10, 1, 1, "largest opening, set by the spool stroke"},
    {"area_leak", "m^2", 1e-8, 0, 10, 0, 1, "leakage area of a closed path"},
    {"load_check", "-", 0, 0, 1, 0, 1, "1: load-drop check valves in P->A and P->B (only leakage back into P)"},
    {"check_p_open", "Pa", 0.5e5, 0, 1e8, 1, 1, "pressure drop at which a load check is fully open"},
};
static const char *const v43_ports[] = {"P", "T", "A", "B"};
static const osom_var_spec v43_states[] = {
    {"volume_p", "m^3", 1e-3, "integral of q_pa + q_pb: oil volume taken in at port P", 1},
    {"volume_t", "m^3", 1e-3, "integral of q_bt + q_at: oil volume returned out of port T", 1},
    {"loss", "J", 1e3, "integral of the sum over the four paths of their pressure drop times flow: throttling and leakage loss", 1},
};
static const osom_var_spec v43_signals[] = {
    {"u", "m^2", 1e-3, "signed spool command (input u plus the linked controller's u) times (1 - hold): > 0 opens P->A and B->T, < 0 P->B and A->T"},
    {"q_pa", "m^3/s", 1e-3, "flow from P to A"},
    {"q_bt", "m^3/s", 1e-3, "flow from B to T"},
    {"q_pb", "m^3/s", 1e-3, "flow from P to B"},
    {"q_at", "m^3/s", 1e-3, "flow from A to T"},
};
static const osom_var_spec v43_inputs[] = {
    {"u", "m^2", 1e-3, "spool opening command added to the linked controller's (> 0 opens P->A and B->T)"},
    {"hold", "-", 1.0, "1: spool centred (emergency stop), only leakage passes; 0: the command", 0, 0, 0.0, 1.0},
};

static int v43_check(const double *p, char *err, size_t n)
{
    if (p[V_LEAK] > p[V_AMAX]) {
        snprintf(err, n, "area_leak (%g m^2) must not exceed area_max (%g m^2)", p[V_LEAK], p[V_AMAX]);
        return -1;
    }
    if (p[V_LCHECK] != 0.0 && p[V_LCHECK] != 1.0) {
        snprintf(err, n, "load_check must be 0 or 1 (got %g)", p[V_LCHECK]);
        return -1;
    }
    return 0;
}

/* opening of the path pair selected by the sign of u */
void osom_valve43_areas(double u, double amax, double leak, double a[4])
{
    double open = fabs(u) < amax ? fabs(u) : amax;
    if (open < leak) open = leak;
    /* a = {P->A, B->T, P->B, A->T} */
    a[0] = a[1] = u > 0 ? open : leak;
    a[2] = a[3] = u < 0 ? open : leak;
}

/* the command u ((input plus linked controller) x (1 - hold)) and the four path areas */
static double v43_command(const osom_io *io, double a[4])
{
    double u = io->u[0];
    for (int i = 0; i < io->nin; i++) u += io->in[i];
    u *= 1.0 - io->u[1];
    osom_valve43_areas(u, io->p[V_AMAX], io->p[V_LEAK], a);
    return u;
}

/* Path k (P->A, B->T, P->B, A->T) runs from port from[k] to port to[k]. */
static const int v43_from[4] = {0, 3, 0, 2}, v43_to[4] = {2, 1, 3, 1};

/* Path k's flow area A[k] from the spool's a[k] of v43_command: with the load
 * checks, leak + (a - leak) s(dp) on the supply paths, with s and its slope
 * in s[k], ds[k] (1 and 0 on the other paths); and its pressure drop dp[k]. */
static void v43_path_areas(const osom_io *io, const double a[4], double A[4], double dp[4], double s[4],
                           double ds[4])
{
    const double *p = io->p;
    for (int k = 0; k < 4; k++) {
        dp[k] = io->pn[v43_from[k]] - io->pn[v43_to[k]];
        A[k] = a[k]; s[k] = 1.0; ds[k] = 0.0;
        if (p[V_LCHECK] != 0.0 && (k == 0 || k == 2)) {
            s[k] = osom_check_valve_fraction(0.0, p[V_CHKOPEN], dp[k], &ds[k]);
            A[k] = p[V_LEAK] + (a[k] - p[V_LEAK]) * s[k];
        }
    }
}

static void v43_eval(osom_io *io)
{
    const double *p = io->p;
    const osom_fluid *f = io->fluid;
    double a[4], A[4], dp[4], s[4], ds[4], q[4];
    double u = v43_command(io, a);
    v43_path_areas(io, a, A, dp, s, ds);
    for (int k = 0; k < 4; k++) q[k] = osom_orifice_q(p[V_CD], A[k], dp[k], f->rho, f->dp_lam);
    double qpa = q[0], qbt = q[1], qpb = q[2], qat = q[3];
    io->q[0] = qpa + qpb;
    io->q[1] = -(qbt + qat);
    io->q[2] = qat - qpa;
    io->q[3] = qbt - qpb;
    io->dx[0] = qpa + qpb;
    io->dx[1] = qbt + qat;
    io->dx[2] = qpa * dp[0] + qbt * dp[1] + qpb * dp[2] + qat * dp[3];
    if (io->sig) {
        io->sig[0] = u; io->sig[1] = qpa; io->sig[2] = qbt; io->sig[3] = qpb; io->sig[4] = qat;
    }
}

/* Q_k = A_k q1(dp_k), q1 the flow per unit area, A_k = a_k(u) without a load
 * check and leak + (a_k(u) - leak) s(dp_k) with one: dQ_k/ddp_k = A_k q1' +
 * (a_k - leak) s' q1, dQ_k/du = a_k' s q1 with a_k' = sign(u) on the opened
 * pair while leak <= |u| < area_max, else 0; u = (u_input + in)(1 - hold),
 * so d/din = (1 - hold) d/du.  The states are quadratures.                                        */
static void v43_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    const osom_fluid *f = io->fluid;
    double a[4], A[4], dp[4], s[4], ds[4];
    double u = v43_command(io, a);
    v43_path_areas(io, a, A, dp, s, ds);
    double open = fabs(u) < p[V_AMAX] ? fabs(u) : p[V_AMAX];
    double dopen = fabs(u) < p[V_AMAX] && !(open < p[V_LEAK]) ? (u > 0 ? 1.0 : -1.0) : 0.0;
    for (int k = 0; k < 4; k++) {
        int i = v43_from[k], o = v43_to[k];
        double q1 = osom_orifice_q(p[V_CD], 1.0, dp[k], f->rho, f->dp_lam);
        double g = osom_orifice_dq(p[V_CD], A[k], dp[k], f->rho, f->dp_lam) + (a[k] - p[V_LEAK]) * ds[k] * q1;
        double da = (k < 2 ? u > 0 : u < 0) ? dopen : 0.0;
        double gu = a[k] > 0.0 ? da * s[k] * q1 * (1.0 - io->u[1]) : 0.0;
        /* Q_k leaves node i (q_i += Q_k) and enters node o (q_o -= Q_k) */
        osom_jac_path(jl, i, o, g);
        for (int c = 0; c < io->nin; c++) {
            OSOM_J(jl, OSOM_JR_Q(jl, i), OSOM_JC_IN(jl, c)) += gu;
            OSOM_J(jl, OSOM_JR_Q(jl, o), OSOM_JC_IN(jl, c)) -= gu;
        }
    }
}

const osom_comp_type osom_type_valve43 = {
    .name = "valve43", .doc = "4/3 directional valve with four orifice paths",
    .nports = 4, .ports = v43_ports,
    .np = V_NP, .params = v43_params,
    .nx = 3, .states = v43_states,
    .nsig = 5, .signals = v43_signals,
    .nu = 2, .inputs = v43_inputs,
    .min_links = 0, .max_links = 1, .link_out = "u",
    .check = v43_check, .eval = v43_eval, .jac = v43_jac,
};
