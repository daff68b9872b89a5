/* pipe.c - one pipe segment with C, R and I (thesis 5.1.8, eqs. 5.11-5.14). */
/* The fluid volume pi d^2/4 l is added half to each end node (the C element);
 * the flow Q (a -> b) is a state of the I element:
 *   rho l / A  dQ/dt = p_a - p_b - dp_f(Q)
 *   dp_f = k rho l v |v| / (2 d),  k = max(64/Re, 0.316 Re^-1/4)  (Darcy-
 * Weisbach; laminar below Re ~ 1190 where the two laws cross, Blasius above).
 * Ports: a, b.  States: q, volume passed, loss = int dp_f Q dt (J, friction).
 * Energy: (p_a - p_b) Q = dp_f Q + d/dt e_kin, e_kin = rho l Q^2 / (2 A) the
 * oil's kinetic energy (a signal).                                          */
#include <math.h>
#include "hydraulics.h"

enum { PI_L, PI_D };

static const osom_param_spec pipe_params[] = {
    {"length", "m", 5.0, 0, 1e5, 1, 1, "segment length"},
    {"diameter", "m", 0.05, 0, 10, 1, 1, "inner diameter"},
};
static const char *const pipe_ports[] = {"a", "b"};
static const osom_var_spec pipe_states[] = {
    {"q", "m^3/s", 1e-3, "flow from a to b (the fluid inertia's state)"},
    {"volume", "m^3", 1e-3, "integral of q: oil volume passed from a to b", 1},
    {"loss", "J", 1e3, "integral of dp_friction q: energy dissipated by wall friction", 1},
};
static const osom_var_spec pipe_signals[] = {
    {"dp_friction", "Pa", 1e5, "friction pressure drop from a to b (Darcy-Weisbach: laminar or Blasius), signed as q"},
    {"reynolds", "-", 1e3, "Reynolds number |v| diameter / nu of the mean flow velocity"},
    {"e_kin", "J", 1e3, "kinetic energy of the oil in the segment, rho length q^2 / (2 A)"},
};

/* friction pressure drop for mean velocity v (signed), written so that v = 0
 * is regular: k v|v| = v max(64 nu/d, 0.316 |v|^0.75 (nu/d)^0.25).          */
double osom_pipe_friction(double v, double rho, double nu, double l, double d)
{
    double lam = 64.0 * nu / d;
    double tur = 0.316 * pow(fabs(v), 0.75) * pow(nu / d, 0.25);
    return rho * l / (2.0 * d) * v * (lam > tur ? lam : tur);
}

/* d dp_f / dv of osom_pipe_friction: rho l / (2 d) times 64 nu / d (laminar)
 * or 1.75 times the turbulent factor (it grows as |v|^0.75); the slope jumps
 * by 1.75 where the two laws cross                                          */
static double pipe_dfriction(double v, double rho, double nu, double l, double d)
{
    double lam = 64.0 * nu / d;
    double tur = 0.316 * pow(fabs(v), 0.75) * pow(nu / d, 0.25);
    return rho * l / (2.0 * d) * (lam > tur ? lam : 1.75 * tur);
}

static void pipe_eval(osom_io *io)
{
    const double *p = io->p;
    double a = 0.25 * M_PI * p[PI_D] * p[PI_D];
    double q = io->x[0];
    double v = q / a;
    double dpf = osom_pipe_friction(v, io->fluid->rho, io->fluid->nu, p[PI_L], p[PI_D]);
    io->dx[0] = a / (io->fluid->rho * p[PI_L]) * (io->pn[0] - io->pn[1] - dpf);
    io->dx[1] = q;
    io->dx[2] = dpf * q;
    io->q[0] = q; io->q[1] = -q;
    io->vol[0] = io->vol[1] = 0.5 * a * p[PI_L];
    if (io->sig) {
        io->sig[0] = dpf; io->sig[1] = fabs(v) * p[PI_D] / io->fluid->nu;
        io->sig[2] = 0.5 * io->fluid->rho * p[PI_L] * q * q / a;
    }
}

/* rho l / A Q' = p_a - p_b - dp_f(Q / A); ports take +-Q; volumes are constant */
static void pipe_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    double a = 0.25 * M_PI * p[PI_D] * p[PI_D];
    double g = a / (io->fluid->rho * p[PI_L]);
    double dfv = pipe_dfriction(io->x[0] / a, io->fluid->rho, io->fluid->nu, p[PI_L], p[PI_D]);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_X(jl, 0)) = -g * dfv / a;
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_P(jl, 0)) = g;
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_P(jl, 1)) = -g;
    OSOM_J(jl, OSOM_JR_Q(jl, 0), OSOM_JC_X(jl, 0)) = 1.0;
    OSOM_J(jl, OSOM_JR_Q(jl, 1), OSOM_JC_X(jl, 0)) = -1.0;
}

const osom_comp_type osom_type_pipe = {
    .name = "pipe", .doc = "pipe segment with compliance, friction and fluid inertia",
    .nports = 2, .ports = pipe_ports,
    .np = 2, .params = pipe_params,
    .nx = 3, .states = pipe_states,
    .nsig = 3, .signals = pipe_signals,
    .eval = pipe_eval, .jac = pipe_jac,
};
