/* pump.c - hydraulic power unit (thesis 5.1.1 and eq. 6.1). */
/* mode 0: constant flow q_nom (eq. 5.1 at fixed speed) less a laminar
 *         leakage c_leak (p_out - p_in) (the MR element of Figure 5.4);
 * mode 1: pressure-compensated variable pump, eq. 6.1:
 *         Q = q_nom (p_set - p_out) / dp_reg, limited to [0, q_nom],
 *         less the same leakage.
 * Ports: in (tank side), out.  States: delivered and leaked volumes, and two
 * energy quadratures (J): work = int (p_out - p_in) Q_d dt, the work of the
 * displacement flow Q_d (the shaft's hydraulic work), and loss_leak =
 * int (p_out - p_in) Q_leak dt, so the network receives work - loss_leak.   */
#include "hydraulics.h"

enum { P_MODE, P_QNOM, P_LEAK, P_PSET, P_DPREG };

static const osom_param_spec pump_params[] = {
    {"mode", "-", 0, 0, 1, 0, 1, "0 constant flow, 1 pressure compensated (eq. 6.1)"},
    {"q_nom", "m^3/s", 0.03, 0, 1e3, 0, 1, "nominal (maximum) displacement flow"},
    {"leakage", "m^3/(s Pa)", 5e-12, 0, 1e-3, 0, 1, "leakage coefficient"},
    {"p_set", "Pa", 150e5, 0, 1e10, 1, 1, "controlled pressure of the compensated pump"},
    {"dp_reg", "Pa", 5e5, 0, 1e10, 1, 1, "pressure band over which the compensated pump regulates"},
};
static const char *const pump_ports[] = {"in", "out"};
static const osom_var_spec pump_states[] = {
    {"volume", "m^3", 1e-3, "integral of the net flow q delivered from port in to port out", 1},
    {"leak_volume", "m^3", 1e-3, "integral of the leakage flow q_leak", 1},
    {"work", "J", 1e5, "integral of (p_out - p_in) times the displacement flow (q + q_leak): the shaft's hydraulic work", 1},
    {"loss_leak", "J", 1e3, "integral of (p_out - p_in) q_leak: energy lost to the leakage", 1},
};
static const osom_var_spec pump_signals[] = {
    {"q", "m^3/s", 1e-3, "net flow delivered from port in to port out: displacement flow less q_leak"},
    {"q_leak", "m^3/s", 1e-3, "leakage flow, leakage (p_out - p_in)"},
    {"power", "W", 1e3, "net hydraulic power delivered to the circuit, q (p_out - p_in)"},
    {"p_out", "Pa", 1e5, "outlet pressure, absolute: the out node's pressure"},
};

static void pump_init(const double *p, double *x) { (void)p; x[0] = x[1] = x[2] = x[3] = 0.0; }

/* the delivered flow Q_d = q_nom, or for the compensated pump q_nom r with
 * r = (p_set - p_out) / dp_reg clamped to [0, 1] (eq. 6.1), and its slope
 * dQ_d/dp_out (or NULL): -q_nom / dp_reg where it regulates, else 0        */
static double pump_delivery(const double *p, double pout, double *slope)
{
    double qd = p[P_QNOM];
    if (slope) *slope = 0.0;
    if (p[P_MODE] != 0.0) {
        double r = (p[P_PSET] - pout) / p[P_DPREG];
        if (slope && r >= 0.0 && r <= 1.0) *slope = -p[P_QNOM] / p[P_DPREG];
        if (r < 0.0) r = 0.0;
        if (r > 1.0) r = 1.0;
        qd *= r;
    }
    return qd;
}

static void pump_eval(osom_io *io)
{
    const double *p = io->p;
    double pin = io->pn[0], pout = io->pn[1];
    double qd = pump_delivery(p, pout, NULL);
    double ql = p[P_LEAK] * (pout - pin);
    double q = qd - ql;
    io->q[0] = q;
    io->q[1] = -q;
    io->dx[0] = q;
    io->dx[1] = ql;
    io->dx[2] = (pout - pin) * qd;
    io->dx[3] = (pout - pin) * ql;
    if (io->sig) {
        io->sig[0] = q; io->sig[1] = ql; io->sig[2] = q * (pout - pin); io->sig[3] = pout;
    }
}

/* Q = Q_d(p_out) - c (p_out - p_in); Q_d' = -q_nom / dp_reg where the
 * compensated pump regulates (0 <= r <= 1, the unclamped branch), else 0.
 * Its four states are quadratures: their rows stay zero.                  */
static void pump_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    double dqd;
    pump_delivery(p, io->pn[1], &dqd);
    double d_in = p[P_LEAK], d_out = dqd - p[P_LEAK];
    OSOM_J(jl, OSOM_JR_Q(jl, 0), OSOM_JC_P(jl, 0)) = d_in;
    OSOM_J(jl, OSOM_JR_Q(jl, 0), OSOM_JC_P(jl, 1)) = d_out;
    OSOM_J(jl, OSOM_JR_Q(jl, 1), OSOM_JC_P(jl, 0)) = -d_in;
    OSOM_J(jl, OSOM_JR_Q(jl, 1), OSOM_JC_P(jl, 1)) = -d_out;
}

const osom_comp_type osom_type_pump = {
    .name = "pump", .doc = "constant-flow or pressure-compensated pump with leakage",
    .nports = 2, .ports = pump_ports,
    .np = 5, .params = pump_params,
    .nx = 4, .states = pump_states,
    .nsig = 4, .signals = pump_signals,
    .init = pump_init, .eval = pump_eval, .jac = pump_jac,
};
