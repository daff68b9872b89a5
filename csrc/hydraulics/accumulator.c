/* accumulator.c - bladder accumulator, polytropic gas (thesis 5.1.2, eq. 5.3). */
/* Gas volume V_g = V0 (p_pre / p)^(1/kappa) while p > p_pre (the bladder
 * fully expanded, V_g = V0, below the pre-charge); oil volume V0 - V_g.
 * It adds the capacitance dV_oil/dp = V_g / (kappa p) to its node, so the
 * node pressure stays the state and no algebraic loop arises.
 * Port: p.  No state of its own.
 * Energy (signals, closed forms of the gas law, J): e_gas = int p dV_oil, the
 * work done on the gas since the pre-charge state,
 *   e_gas = (p V_g - p_pre V0) / (kappa - 1)   (p_pre V0 ln(p / p_pre) at kappa = 1),
 * and e_stored = e_gas - p_tank V_oil = int (p - p_tank) dV_oil, what the
 * network (gauge pressures, see core/rhs.c) has given it.                         */
#include <math.h>
#include "hydraulics.h"

enum { A_V0, A_PPRE, A_KAPPA };

static const osom_param_spec acc_params[] = {
    {"volume", "m^3", 0.2, 0, 1e3, 1, 1, "total (gas) volume V0 at the pre-charge"},
    {"p_pre", "Pa", 20e5, 0, 1e10, 1, 1, "gas pre-charge pressure (absolute)"},
    {"kappa", "-", 1.4, 1.0, 2.0, 0, 1, "polytropic index (1 isothermal, 1.4 isentropic air/N2)"},
};
static const char *const acc_ports[] = {"p"};
static const osom_var_spec acc_signals[] = {
    {"p", "Pa", 1e5, "gas and oil pressure, absolute: its port node's pressure"},
    {"v_oil", "m^3", 1e-3, "oil volume held, volume - v_gas (0 at or below p_pre)"},
    {"v_gas", "m^3", 1e-3, "gas volume, volume (p_pre / p)^(1/kappa) above p_pre, else volume"},
    {"e_gas", "J", 1e3, "work done on the gas since the pre-charge state, int p dV_oil (closed form)"},
    {"e_stored", "J", 1e3, "energy the circuit has stored in it, e_gas - p_tank v_oil = int (p - p_tank) dV_oil"},
};

double osom_accumulator_gas_volume(double v0, double p_pre, double kappa, double p)
{
    if (p <= p_pre) return v0;
    return v0 * pow(p_pre / p, 1.0 / kappa);
}

/* int_{V_oil = 0}^{V_oil(p)} p dV_oil: the polytropic compression work */
static double gas_energy(double v0, double p_pre, double kappa, double p)
{
    if (p <= p_pre) return 0.0;
    double lr = log(p / p_pre);
    if (!isfinite(lr)) {
        /* p / p_pre overflows (a pre-charge of a few subnormal Pa): the same in logs,
         * p_pre^(1/kappa) p^((kappa-1)/kappa), where p_pre x lr above is 0 x inf */
        lr = log(p) - log(p_pre);
        if (kappa == 1.0) return p_pre * v0 * lr;
        return v0 * (exp((kappa - 1.0) / kappa * lr + log(p_pre)) - p_pre) / (kappa - 1.0);
    }
    if (kappa == 1.0) return p_pre * v0 * lr;
    /* (p V_g - p_pre V0)/(kappa - 1) = p_pre V0 ((p/p_pre)^((kappa-1)/kappa) - 1)/(kappa - 1) */
    return p_pre * v0 * expm1((kappa - 1.0) / kappa * lr) / (kappa - 1.0);
}

static void acc_eval(osom_io *io)
{
    const double *p = io->p;
    double pr = io->pn[0];
    double vg = osom_accumulator_gas_volume(p[A_V0], p[A_PPRE], p[A_KAPPA], pr);
    io->q[0] = 0.0;
    /* the oil it holds is counted by its capacitance, not as node volume */
    io->cap[0] = pr > p[A_PPRE] ? vg / (p[A_KAPPA] * pr) : 0.0;
    if (io->sig) {
        double eg = gas_energy(p[A_V0], p[A_PPRE], p[A_KAPPA], pr);
        io->sig[0] = pr; io->sig[1] = p[A_V0] - vg; io->sig[2] = vg;
        io->sig[3] = eg; io->sig[4] = eg - io->fluid->p_tank * (p[A_V0] - vg);
    }
}

/* C = V_g / (kappa p) with V_g ~ p^(-1/kappa): dC/dp = -(1 + 1/kappa) C / p
 * above the pre-charge, 0 below (C jumps from 0 to V0 / (kappa p_pre) there) */
static void acc_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    double pr = io->pn[0];
    if (!(pr > p[A_PPRE])) return;
    double cap = osom_accumulator_gas_volume(p[A_V0], p[A_PPRE], p[A_KAPPA], pr) / (p[A_KAPPA] * pr);
    OSOM_J(jl, OSOM_JR_CAP(jl, 0), OSOM_JC_P(jl, 0)) = -(1.0 + 1.0 / p[A_KAPPA]) * cap / pr;
}

const osom_comp_type osom_type_accumulator = {
    .name = "accumulator", .doc = "bladder accumulator with polytropic gas and pre-charge",
    .nports = 1, .ports = acc_ports,
    .np = 3, .params = acc_params,
    .nsig = 5, .signals = acc_signals,
    .eval = acc_eval, .jac = acc_jac,
};
