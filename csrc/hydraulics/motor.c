/* motor.c - hydraulic motor with leakage and gearbox (thesis 5.1.7). */
/* Displacement D (m^3/rad) at the motor shaft, gearbox ratio n (motor turns
 * per load turn), load inertia J on the output side (plus the rotor inertia
 * reflected, n^2 J_m):
 *   J_eff w' = n D (p_a - p_b) - T_fric(w) + T_ext,   theta' = w
 *   flows: Q_a = D n w + c (p_a - p_b) drawn from A, returned into B
 * The chamber volumes V0_a, V0_b are fixed (no bumper: the slew turns freely).
 * Ports: A, B.  States: theta, w (output side), z (LuGre), leak volume, and
 * energy quadratures (J): work = int (n D (p_a - p_b) - T_fric) w dt, the work
 * done on the load, loss_friction = int T_fric w dt, loss_leak =
 * int (p_a - p_b) Q_leak dt; their rates add up to (p_a - p_b) Q_a.         */
#include <math.h>
#include "hydraulics.h"

enum { M_D, M_N, M_J, M_JM, M_LEAK, M_V0A, M_V0B, M_TH0, M_FRIC };

static const osom_param_spec mot_params[] = {
    {"displacement", "m^3/rad", 0.005, 0, 10, 1, 1, "volume displacement per radian (Appendix E)"},
    {"gear_ratio", "-", 40.0, 0, 1e6, 1, 1, "motor turns per output turn (40:1)"},
    {"inertia", "kg m^2", 1e6, 0, 1e12, 1, 1, "load inertia on the output side"},
    {"j_motor", "kg m^2", 0.0, 0, 1e9, 0, 1, "rotor inertia on the motor side"},
    {"leakage", "m^3/(s Pa)", 5e-12, 0, 1e-3, 0, 1, "inner leakage coefficient A <-> B"},
    {"v0_a", "m^3", 0.01, 0, 100, 1, 1, "volume of chamber A with its line"},
    {"v0_b", "m^3", 0.01, 0, 100, 1, 1, "volume of chamber B with its line"},
    {"theta_init", "rad", 0.0, -1e6, 1e6, 0, 1, "initial output angle"},
    OSOM_JOINT_FRICTION_PARAMS("friction", 0.0, 1e5),     /* on the output speed omega: N m, rad/s */
};
static const char *const mot_ports[] = {"A", "B"};
static const osom_var_spec mot_states[] = {
    {"theta", "rad", 1e-2, "output shaft angle (load side of the gearbox)"},
    {"omega", "rad/s", 1e-2, "output shaft speed dtheta/dt; positive when the motor draws oil from A and returns it to B"},
    {"z", "rad", 1e-6, "LuGre friction bristle deflection (on the output speed)"},
    {"leak_volume", "m^3", 1e-3, "integral of the inner leakage flow q_leak from A to B", 1},
    {"work", "J", 1e5, "integral of (torque - t_friction) omega: work done on the load", 1},
    {"loss_friction", "J", 1e3, "integral of t_friction omega: energy dissipated by friction", 1},
    {"loss_leak", "J", 1e3, "integral of (p_a - p_b) q_leak: energy dissipated by the inner leakage", 1},
};
static const osom_var_spec mot_signals[] = {
    {"p_a", "Pa", 1e5, "port A pressure, absolute: its node's pressure"},
    {"p_b", "Pa", 1e5, "port B pressure, absolute: its node's pressure"},
    {"torque", "N m", 1e3, "hydraulic torque on the output shaft, gear_ratio displacement (p_a - p_b)"},
    {"t_friction", "N m", 1e3, "friction torque on the output shaft, subtracted from torque"},
    {"q_leak", "m^3/s", 1e-3, "inner leakage flow from A to B, leakage (p_a - p_b)"},
    {"omega_motor", "rad/s", 1.0, "motor shaft speed, gear_ratio omega"},
};
static const osom_var_spec mot_outs[] = {
    {"position", "rad", 1.0, "output shaft angle theta"},
    {"velocity", "rad/s", 1.0, "output shaft speed omega"},
    {"load_pressure", "Pa", 1e5, "|p_a - p_b|"},
};
static const osom_var_spec mot_inputs[] = { {"t_ext", "N m", 1e3, "external torque on the output shaft, positive along omega"} };

static void mot_init(const double *p, double *x)
{
    x[0] = p[M_TH0]; x[1] = 0.0; x[2] = 0.0; x[3] = 0.0;
    x[4] = x[5] = x[6] = 0.0;
}

static void mot_outputs(osom_io *io)
{
    io->out[0] = io->x[0];
    io->out[1] = io->x[1];
    io->out[2] = fabs(io->pn[0] - io->pn[1]);
}

static void mot_eval(osom_io *io)
{
    const double *p = io->p, *x = io->x;
    double pa = io->pn[0], pb = io->pn[1];
    double n = p[M_N], D = p[M_D];
    double jeff = p[M_J] + n * n * p[M_JM];
    double dz;
    double tfr = osom_friction_at(p + M_FRIC, x[1], x[2], &dz);
    double tq = n * D * (pa - pb);
    double ql = p[M_LEAK] * (pa - pb);
    double qm = D * n * x[1];
    io->dx[0] = x[1];
    io->dx[1] = (tq - tfr + io->u[0]) / jeff;
    io->dx[2] = dz;
    io->dx[3] = ql;
    io->dx[4] = (tq - tfr) * x[1];
    io->dx[5] = tfr * x[1];
    io->dx[6] = ql * (pa - pb);
    io->q[0] = qm + ql;
    io->q[1] = -(qm + ql);
    io->vol[0] = p[M_V0A];
    io->vol[1] = p[M_V0B];
    if (io->sig) {
        double *s = io->sig;
        s[0] = pa; s[1] = pb; s[2] = tq; s[3] = tfr; s[4] = ql; s[5] = n * x[1];
    }
}

/* theta' = w, J_eff w' = n D (p_a - p_b) - T_fric(w, z) + T_ext, z' = dz(w, z);
 * q_A = -q_B = D n w + c (p_a - p_b) */
static void mot_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    double n = p[M_N], D = p[M_D], jeff = p[M_J] + n * n * p[M_JM];
    osom_friction_partials fr;
    osom_friction_at_d(p + M_FRIC, io->x[1], io->x[2], &fr);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_X(jl, 1)) = 1.0;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 1)) = -fr.f_v / jeff;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 2)) = -fr.f_z / jeff;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_P(jl, 0)) = n * D / jeff;
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_P(jl, 1)) = -n * D / jeff;
    OSOM_J(jl, OSOM_JR_DX(jl, 2), OSOM_JC_X(jl, 1)) = fr.dz_v;
    OSOM_J(jl, OSOM_JR_DX(jl, 2), OSOM_JC_X(jl, 2)) = fr.dz_z;
    osom_jac_leak_load_pressure(io, jl, p[M_LEAK], 2);
    OSOM_J(jl, OSOM_JR_Q(jl, 0), OSOM_JC_X(jl, 1)) = D * n;
    OSOM_J(jl, OSOM_JR_Q(jl, 1), OSOM_JC_X(jl, 1)) = -D * n;
    OSOM_J(jl, OSOM_JR_OUT(jl, 0), OSOM_JC_X(jl, 0)) = 1.0;
    OSOM_J(jl, OSOM_JR_OUT(jl, 1), OSOM_JC_X(jl, 1)) = 1.0;
}

const osom_comp_type osom_type_motor = {
    .name = "motor", .doc = "hydraulic motor with displacement, leakage and gearbox",
    .nports = 2, .ports = mot_ports,
    .np = M_FRIC + OSOM_FRICTION_NP, .params = mot_params,
    .nx = 7, .states = mot_states,
    .nsig = 6, .signals = mot_signals,
    .nout = 3, .outs = mot_outs,
    .nu = 1, .inputs = mot_inputs,
    .init = mot_init, .outputs = mot_outputs, .eval = mot_eval, .jac = mot_jac,
};
