/* orifice.c - fixed restriction between two nodes (eq. 5.7).
 * Ports: a, b.  States: volume passed a -> b, loss = int (p_a - p_b) Q dt (J). */
#include "hydraulics.h"

static const osom_param_spec orf_params[] = {
    {"cd", "-", 0.7, 0, 1, 1, 1, "discharge coefficient"},
    {"area", "m^2", 1e-4, 0, 10, 0, 1, "flow area"},
};
static const char *const orf_ports[] = {"a", "b"};
static const osom_var_spec orf_states[] = {
    {"volume", "m^3", 1e-3, "integral of q: oil volume passed from a to b", 1},
    {"loss", "J", 1e3, "integral of (p_a - p_b) q: energy dissipated in the orifice", 1},
};
static const osom_var_spec orf_signals[] = { {"q", "m^3/s", 1e-3, "flow from a to b (orifice law, eq. 5.7)"} };

static void orf_eval(osom_io *io)
{
    double dp = io->pn[0] - io->pn[1];
    double q = osom_orifice_q(io->p[0], io->p[1], dp, io->fluid->rho, io->fluid->dp_lam);
    io->q[0] = q; io->q[1] = -q; io->dx[0] = q; io->dx[1] = dp * q;
    if (io->sig) io->sig[0] = q;
}

/* Q(p_a - p_b): dQ/dp_a = -dQ/dp_b = Q'; port b takes -Q */
static void orf_jac(osom_io *io, osom_jac_local *jl)
{
    double g = osom_orifice_dq(io->p[0], io->p[1], io->pn[0] - io->pn[1], io->fluid->rho, io->fluid->dp_lam);
    osom_jac_path(jl, 0, 1, g);
}

const osom_comp_type osom_type_orifice = {
    .name = "orifice", .doc = "fixed turbulent orifice",
    .nports = 2, .ports = orf_ports, .np = 2, .params = orf_params,
    .nx = 2, .states = orf_states, .nsig = 1, .signals = orf_signals,
    .eval = orf_eval, .jac = orf_jac,
};
