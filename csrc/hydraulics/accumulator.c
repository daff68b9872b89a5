/* accumulator.c - bladder accumulator, polytropic gas (thesis 5.1.2, eq. 5.3).
 *
 * Gas volume V_g = V0 (p_pre / p)^(1/kappa) while p > p_pre (the bladder
 * fully expanded, V_g = V0, below the pre-charge); oil volume V0 - V_g.
 * It adds the capacitance dV_oil/dp = V_g / (kappa p) to its node, so the
 * node pressure stays the state and no algebraic loop arises.
 * Port: p.  No state of its own.                                             */
#include <math.h>
#include "../physics.h"

enum { A_V0, A_PPRE, A_KAPPA };

static const osom_param_spec acc_params[] = {
    {"volume", "m^3", 0.2, 0, 1e3, 1, 1, "total (gas) volume V0 at the pre-charge"},
    {"p_pre", "Pa", 20e5, 0, 1e10, 1, 1, "gas pre-charge pressure (absolute)"},
    {"kappa", "-", 1.4, 1.0, 2.0, 0, 1, "polytropic index (1 isothermal, 1.4 isentropic air/N2)"},
};
static const char *const acc_ports[] = {"p"};
static const osom_var_spec acc_signals[] = {
    {"p", "Pa", 1e5}, {"v_oil", "m^3", 1e-3}, {"v_gas", "m^3", 1e-3},
};

double osom_accumulator_gas_volume(double v0, double p_pre, double kappa, double p)
{
    if (p <= p_pre) return v0;
    return v0 * pow(p_pre / p, 1.0 / kappa);
}

static void acc_eval(osom_io *io)
{
    const double *p = io->p;
    double pr = io->pn[0];
    double vg = osom_accumulator_gas_volume(p[A_V0], p[A_PPRE], p[A_KAPPA], pr);
    io->q[0] = 0.0;
    /* the oil it holds is counted by its capacitance, not as node volume */
    io->cap[0] = pr > p[A_PPRE] ? vg / (p[A_KAPPA] * pr) : 0.0;
    if (io->sig) { io->sig[0] = pr; io->sig[1] = p[A_V0] - vg; io->sig[2] = vg; }
}

const osom_comp_type osom_type_accumulator = {
    .name = "accumulator", .doc = "bladder accumulator with polytropic gas and pre-charge",
    .nports = 1, .ports = acc_ports,
    .np = 3, .params = acc_params,
    .nsig = 3, .signals = acc_signals,
    .eval = acc_eval,
};
