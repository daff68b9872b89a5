/* cylinder.c - double-acting hydraulic cylinder (thesis 5.1.7, eqs. 5.9-5.10). */
/* Chamber A (piston side, area A_a) and B (rod side, A_b) are the port nodes;
 * the cylinder adds their volumes V_a = V0_a + A_a x and V_b = V0_b + A_b (S - x)
 * and the rates A_a v, -A_b v to those nodes, whose pressures are states
 * (dp/dt = beta/V (sum Q - dV/dt)).  The piston with its load obeys
 *   (m_p + m_load) v' = p_a A_a - p_b A_b - p_amb (A_a - A_b) - F_fric
 *                       - (m_p + m_load) g + F_stop + f_ext
 * (pressures are absolute; the ambient pressure p_amb = p_tank acts on the rod)
 * with end-stop bumpers at 0 and S and inner leakage c (p_a - p_b).
 * Ports: A, B.  States: x, v, z (LuGre), leak volume, and energy quadratures
 * (J): work = int (F_hyd - F_fric) v dt, the work done on piston and load
 * (kinetic, potential, bumpers, f_ext), loss_friction = int F_fric v dt,
 * loss_leak = int (p_a - p_b) Q_leak dt.  With gauge pressures (core/rhs.c) the
 * chambers take (p_a - p_tank)(Q_leak + A_a v) - (p_b - p_tank)(Q_leak + A_b v)
 * = F_hyd v + (p_a - p_b) Q_leak: the sum of the three rates.
 * Outputs: position, velocity, load_pressure = |p_a - p_b| (logic box).     */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "hydraulics.h"

enum { Y_D, Y_DROD, Y_S, Y_V0A, Y_V0B, Y_MP, Y_ML, Y_G, Y_LEAK, Y_KSTOP, Y_CSTOP,
       Y_XINIT, Y_FRIC };

static const osom_param_spec cyl_params[] = {
    {"d_piston", "m", 0.4, 0, 10, 1, 1, "piston diameter (Table 6.2)"},
    {"d_rod", "m", 0.0, 0, 10, 0, 1, "rod diameter (0: equal areas, as eqs. 5.9-5.10)"},
    {"stroke", "m", 2.5, 0, 100, 1, 1, "maximum stroke S"},
    {"v0_a", "m^3", 0.005, 0, 100, 1, 1, "dead volume of chamber A (Appendix E)"},
    {"v0_b", "m^3", 0.005, 0, 100, 1, 1, "dead volume of chamber B"},
    {"m_piston", "kg", 50.0, 0, 1e9, 1, 1, "piston and rod mass"},
    {"load", "kg", 0.0, 0, 1e9, 0, 1, "payload mass carried by the rod"},
    {"gravity", "m/s^2", OSOM_G, -100, 100, 0, 1, "gravity along -x (0 for a horizontal cylinder)"},
    {"leakage", "m^3/(s Pa)", 0.0, 0, 1e-3, 0, 1, "inner leakage coefficient A <-> B"},
    {"k_stop", "N/m", 1e9, 0, 1e15, 1, 1, "end-stop bumper stiffness"},
    {"c_stop", "N s/m", 1e7, 0, 1e13, 0, 1, "end-stop bumper damping"},
    {"x_init", "m", 0.0, -1e3, 1e3, 0, 1, "initial piston position"},
    OSOM_FRICTION_PARAMS(0.0, 1000.0),
};
static const char *const cyl_ports[] = {"A", "B"};
static const osom_var_spec cyl_states[] = {
    {"x", "m", 1e-2, "piston position from the fully retracted end (0) towards the stroke S; chamber A grows with x"},
    {"v", "m/s", 1e-2, "piston velocity dx/dt (positive extending)"},
    {"z", "m", 1e-6, "LuGre friction bristle deflection"},
    {"leak_volume", "m^3", 1e-3, "integral of the inner leakage flow q_leak from A to B", 1},
    {"work", "J", 1e5, "integral of (f_hyd - f_friction) v: work done on the piston and its load", 1},
    {"loss_friction", "J", 1e3, "integral of f_friction v: energy dissipated by friction", 1},
    {"loss_leak", "J", 1e3, "integral of (p_a - p_b) q_leak: energy dissipated by the inner leakage", 1},
};
static const osom_var_spec cyl_signals[] = {
    {"p_a", "Pa", 1e5, "chamber A (piston side) pressure, absolute: its port node's pressure"},
    {"p_b", "Pa", 1e5, "chamber B (rod side) pressure, absolute: its port node's pressure"},
    {"f_hyd", "N", 1e3, "hydraulic force on the piston, p_a A_a - p_b A_b - p_tank (A_a - A_b), positive extending"},
    {"f_friction", "N", 1e3, "friction force on the piston at v, subtracted from f_hyd (positive opposes extending)"},
    {"f_stop", "N", 1e3, "end-stop bumper force (positive pushes towards extension, at x < 0; negative at x > S)"},
    {"q_leak", "m^3/s", 1e-3, "inner leakage flow from chamber A to B, leakage (p_a - p_b)"},
    {"v_a", "m^3", 1e-3, "chamber A volume, v0_a + A_a x"},
    {"v_b", "m^3", 1e-3, "chamber B volume, v0_b + A_b (S - x)"},
};
static const osom_var_spec cyl_outs[] = {
    {"position", "m", 1.0, "piston position x"},
    {"velocity", "m/s", 1.0, "piston velocity v"},
    {"load_pressure", "Pa", 1e5, "|p_a - p_b|"},
};
static const osom_var_spec cyl_inputs[] = { {"f_ext", "N", 1e3, "external force on the rod, positive extending"} };

static double area_a(const double *p) { return 0.25 * M_PI * p[Y_D] * p[Y_D]; }
static double area_b(const double *p) { return 0.25 * M_PI * (p[Y_D] * p[Y_D] - p[Y_DROD] * p[Y_DROD]); }

static int cyl_check(const double *p, char *err, size_t n)
{
    if (!(p[Y_DROD] < p[Y_D])) {
        snprintf(err, n, "d_rod (%g m) must be smaller than d_piston (%g m)", p[Y_DROD], p[Y_D]);
        return -1;
    }
    if (p[Y_XINIT] < 0.0 || p[Y_XINIT] > p[Y_S]) {
        snprintf(err, n, "x_init (%g m) must lie in [0, stroke = %g m]", p[Y_XINIT], p[Y_S]);
        return -1;
    }
    return 0;
}

static void cyl_init(const double *p, double *x)
{
    x[0] = p[Y_XINIT]; x[1] = 0.0; x[2] = 0.0; x[3] = 0.0;
    x[4] = x[5] = x[6] = 0.0;
}

/* the initial state as the user set it (init.x): the piston within its stroke, as
 * x_init (outside it a chamber's volume V0 + A x goes negative or the bumper starts
 * compressed by metres; the solver then fails without saying why)                 */
static int cyl_settle(const double *p, double *x, const unsigned char *set, char *err, size_t n)
{
    if (set[0] && (x[0] < 0.0 || x[0] > p[Y_S])) {
        snprintf(err, n, "init.x = %g m is out of range: allowed [0, stroke = %g m], the piston within its stroke",
                 x[0], p[Y_S]);
        return -1;
    }
    return 0;
}

static void cyl_outputs(osom_io *io)
{
    io->out[0] = io->x[0];
    io->out[1] = io->x[1];
    io->out[2] = fabs(io->pn[0] - io->pn[1]);
}

static void cyl_eval(osom_io *io)
{
    const double *p = io->p, *x = io->x;
    double aa = area_a(p), ab = area_b(p);
    double pa = io->pn[0], pb = io->pn[1];
    double m = p[Y_MP] + p[Y_ML];
    double dz;
    double ffr = osom_friction_at(p + Y_FRIC, x[1], x[2], &dz);
    double fst = osom_end_stop(x[0], x[1], 0.0, p[Y_S], p[Y_KSTOP], p[Y_CSTOP]);
    /* absolute pressures: the ambient (tank) pressure acts on the rod's area */
    double fh = pa * aa - pb * ab - io->fluid->p_tank * (aa - ab);
    double ql = p[Y_LEAK] * (pa - pb);
    io->dx[0] = x[1];
    io->dx[1] = (fh - ffr - m * p[Y_G] + fst + io->u[0]) / m;
    io->dx[2] = dz;
    io->dx[3] = ql;
    io->dx[4] = (fh - ffr) * x[1];
    io->dx[5] = ffr * x[1];
    io->dx[6] = ql * (pa - pb);
    io->q[0] = ql;   io->q[1] = -ql;
    io->vol[0] = p[Y_V0A] + aa * x[0];
    io->vol[1] = p[Y_V0B] + ab * (p[Y_S] - x[0]);
    io->dvol[0] = aa * x[1];
    io->dvol[1] = -ab * x[1];
    if (io->sig) {
        double *s = io->sig;
        s[0] = pa; s[1] = pb; s[2] = fh; s[3] = ffr; s[4] = fst; s[5] = ql;
        s[6] = io->vol[0]; s[7] = io->vol[1];
    }
}

/* x' = v, m v' = F_hyd(p_a, p_b) - F_fric(v, z) + F_stop(x, v) + ..., z' = dz(v, z);
 * V_a = V0_a + A_a x, V_b = V0_b + A_b (S - x), dV_a = A_a v, dV_b = -A_b v */
static void cyl_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p, *x = io->x;
    double aa = area_a(p), ab = area_b(p), m = p[Y_MP] + p[Y_ML];
    osom_friction_partials fr;
    double sx, sv;
    osom_friction_at_d(p + Y_FRIC, x[1], x[2], &fr);
    osom_end_stop_d(x[0], x[1], 0.0, p[Y_S], p[Y_KSTOP], p[Y_CSTOP], &sx, &sv);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_X(jl, 1)) = 1.0;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 0)) = sx / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 1)) = (sv - fr.f_v) / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 2)) = -fr.f_z / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_P(jl, 0)) = aa / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_P(jl, 1)) = -ab / m;
    OSOM_J(jl, OSOM_JR_DX(jl, 2), OSOM_JC_X(jl, 1)) = fr.dz_v;
    OSOM_J(jl, OSOM_JR_DX(jl, 2), OSOM_JC_X(jl, 2)) = fr.dz_z;
    OSOM_J(jl, OSOM_JR_VOL(jl, 0), OSOM_JC_X(jl, 0)) = aa;
    OSOM_J(jl, OSOM_JR_VOL(jl, 1), OSOM_JC_X(jl, 0)) = -ab;
    OSOM_J(jl, OSOM_JR_DVOL(jl, 0), OSOM_JC_X(jl, 1)) = aa;
    OSOM_J(jl, OSOM_JR_DVOL(jl, 1), OSOM_JC_X(jl, 1)) = -ab;
    OSOM_J(jl, OSOM_JR_OUT(jl, 0), OSOM_JC_X(jl, 0)) = 1.0;
    OSOM_J(jl, OSOM_JR_OUT(jl, 1), OSOM_JC_X(jl, 1)) = 1.0;
    osom_jac_leak_load_pressure(io, jl, p[Y_LEAK], 2);
}

const osom_comp_type osom_type_cylinder = {
    .name = "cylinder", .doc = "double-acting cylinder with dead volumes, bumpers, friction",
    .nports = 2, .ports = cyl_ports,
    .np = Y_FRIC + OSOM_FRICTION_NP, .params = cyl_params,
    .nx = 7, .states = cyl_states,
    .nsig = 8, .signals = cyl_signals,
    .nout = 3, .outs = cyl_outs,
    .nu = 1, .inputs = cyl_inputs,
    .check = cyl_check, .init = cyl_init, .settle = cyl_settle,
    .outputs = cyl_outputs, .eval = cyl_eval, .jac = cyl_jac,
};
