/* check_valve.c - one-way valve (thesis 5.1.3, 20-sim library behaviour). */
/* dp = p_in - p_out.  Closed below the cracking pressure p_close (only the
 * leakage area passes), fully open above p_open, the area rising smoothly
 * (C1 smoothstep) in between; flow by the orifice law.
 * Ports: in, out.  State: volume passed.                                     */
#include <stdio.h>
#include "hydraulics.h"

enum { K_PCLOSE, K_POPEN, K_CD, K_AREA, K_LEAK };

static const osom_param_spec cv_params[] = {
    {"p_close", "Pa", 1.0e5, 0, 1e9, 0, 1, "cracking pressure difference (no flow below)"},
    {"p_open", "Pa", 1.5e5, 0, 1e9, 1, 1, "pressure difference for full opening"},
    {"cd", "-", 0.8, 0, 1, 1, 1, "discharge coefficient"},
    {"area", "m^2", 4.0e-3, 0, 10, 1, 1, "flow area when fully open (Appendix E's 2e-4 would drop ~150 bar at 0.03 m^3/s)"},
    {"area_leak", "m^2", 1e-9, 0, 10, 0, 1, "leakage area when closed"},
};
static const char *const cv_ports[] = {"in", "out"};
static const osom_var_spec cv_states[] = {
    {"volume", "m^3", 1e-3, "integral of q: oil volume passed from in to out (negative: back through the leakage)", 1},
    {"loss", "J", 1e3, "integral of (p_in - p_out) q: energy dissipated in the valve", 1},
};
static const osom_var_spec cv_signals[] = {
    {"q", "m^3/s", 1e-3, "flow from in to out (orifice law on the open area)"},
    {"area", "m^2", 1e-4, "open flow area: area_leak below p_close, area above p_open, smoothstep between"},
};

static int cv_check(const double *p, char *err, size_t n)
{
    if (!(p[K_POPEN] > p[K_PCLOSE])) {
        snprintf(err, n, "p_open (%g Pa) must be greater than p_close (%g Pa)", p[K_POPEN], p[K_PCLOSE]);
        return -1;
    }
    if (p[K_LEAK] > p[K_AREA]) {
        snprintf(err, n, "area_leak (%g m^2) must not exceed area (%g m^2)", p[K_LEAK], p[K_AREA]);
        return -1;
    }
    return 0;
}

/* The opened share s of the way from the leakage area to the full area: 0 up
 * to p_close, 1 from p_open, the C1 smoothstep 3 s^2 - 2 s^3 between; *ds =
 * its slope ds/ddp.  Shared with the 4/3 valve's load checks.             */
double osom_check_valve_fraction(double p_close, double p_open, double dp, double *ds)
{
    double s = (dp - p_close) / (p_open - p_close);
    if (s <= 0.0 || s >= 1.0) {
        *ds = 0.0;
        return s <= 0.0 ? 0.0 : 1.0;
    }
    *ds = 6.0 * s * (1.0 - s) / (p_open - p_close);
    return s * s * (3.0 - 2.0 * s);
}

double osom_check_valve_area(double p_close, double p_open, double area, double leak, double dp)
{
    double s = (dp - p_close) / (p_open - p_close);
    if (s <= 0.0) return leak;
    if (s >= 1.0) return area;
    return leak + (area - leak) * s * s * (3.0 - 2.0 * s);
}

/* dA/ddp of osom_check_valve_area: the smoothstep's 6 s (1 - s) / (p_open - p_close) */
static double cv_darea(double p_close, double p_open, double area, double leak, double dp)
{
    double s = (dp - p_close) / (p_open - p_close);
    if (s <= 0.0 || s >= 1.0) return 0.0;
    return (area - leak) * 6.0 * s * (1.0 - s) / (p_open - p_close);
}

static void cv_eval(osom_io *io)
{
    const double *p = io->p;
    double dp = io->pn[0] - io->pn[1];
    double a = osom_check_valve_area(p[K_PCLOSE], p[K_POPEN], p[K_AREA], p[K_LEAK], dp);
    double q = osom_orifice_q(p[K_CD], a, dp, io->fluid->rho, io->fluid->dp_lam);
    io->q[0] = q; io->q[1] = -q;
    io->dx[0] = q;
    io->dx[1] = dp * q;
    if (io->sig) { io->sig[0] = q; io->sig[1] = a; }
}

/* Q = A(dp) q1(dp), q1 the orifice flow per unit area: dQ/ddp = A q1' + A' q1 */
static void cv_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    const osom_fluid *f = io->fluid;
    double dp = io->pn[0] - io->pn[1];
    double a = osom_check_valve_area(p[K_PCLOSE], p[K_POPEN], p[K_AREA], p[K_LEAK], dp);
    double g = osom_orifice_dq(p[K_CD], a, dp, f->rho, f->dp_lam)
             + cv_darea(p[K_PCLOSE], p[K_POPEN], p[K_AREA], p[K_LEAK], dp) * osom_orifice_q(p[K_CD], 1.0, dp, f->rho, f->dp_lam);
    osom_jac_path(jl, 0, 1, g);
}

const osom_comp_type osom_type_check_valve = {
    .name = "check_valve", .doc = "check valve with cracking and full-open pressures and leakage",
    .nports = 2, .ports = cv_ports,
    .np = 5, .params = cv_params,
    .nx = 2, .states = cv_states,
    .nsig = 2, .signals = cv_signals,
    .check = cv_check, .eval = cv_eval, .jac = cv_jac,
};
