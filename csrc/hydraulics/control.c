/* control.c - position controller of thesis 5.1.9 (Figure 5.17). */
/* reference schedule -> rate-limited first-order filter (eqs. 5.15, 5.17)
 * measurement        -> first-order filter (eq. 5.15)
 * error = r_f - y_f  -> P or PID (eq. 5.16) with a first-order filtered
 *                       derivative and conditional integration
 * output             -> signed valve opening command (m^2 of orifice area for
 *                       a 4/3 valve, as the thesis's gains imply), saturated.
 *
 * States: r_f (filtered reference), y_f (filtered measurement),
 *         ie  (integral of the error), d_f (filtered derivative state).
 * Links:  exactly one actuator; it reads that actuator's "position" output.
 * Units:  the reference, measurement, error and their states are in the unit
 *         of that position ("[link]", comp.h's OSOM_UNIT_LINK): m on a rod,
 *         rad on a motor or the slew; the gains are per that unit.
 */
#include <math.h>
#include <string.h>
#include <stdio.h>
#include "hydraulics.h"

/* parameter indices (scalar offsets; the two arrays come last) */
enum { C_KP, C_KI, C_KD, C_TD, C_TAU_REF, C_VMAX, C_TAU_MEAS, C_UMAX,
       C_MODE, C_X0, C_SCALE, C_T, C_X = C_T + 1 + OSOM_MAX_ARRAY };

/* The filters' time constants (td, tau_ref, tau_meas) from 1e-9 s, osom's smallest step
 * (OSOM_H_MIN, CVODE's first step and solver.h's floor): a filter faster than any step
 * a run takes filters nothing.  Below it the filter's 1/tau reaches the Newton matrix:
 * the crane operation ran with td = 1e-20 s, failed in CVODE after 1.8 s of wall time
 * at 1e-50 and at 1e-100 took 20 s of wall time for its first 0.014 s (a Newton
 * failure and a new Jacobian at nearly every step; tau_meas = 1e-50: 13 s) */
static const osom_param_spec ctrl_params[] = {
    {"kp", "m^2/[link]", 0.01, 0, 1e12, 0, 1, "proportional gain (valve opening per unit error)", 1},
    {"ki", "m^2/([link] s)", 0.0, 0, 1e12, 0, 1, "integral gain (1/s times kp units)", 1},
    {"kd", "m^2 s/[link]", 0.0, 0, 1e12, 0, 1, "derivative gain (s times kp units)", 1},
    {"td", "s", 0.01, 1e-9, 1e3, 0, 1, "time constant of the derivative filter", 1},
    {"tau_ref", "s", 1.0, 1e-9, 1e4, 0, 1, "reference filter time constant (eq. 5.15)", 1},
    {"v_max", "[link]/s", INFINITY, 0, INFINITY, 1, 1, "velocity limit on the filtered reference (eq. 5.17)", 1},
    {"tau_meas", "s", 0.01, 1e-9, 1e4, 0, 1, "measurement filter time constant", 1},
    {"u_max", "m^2", 5e-3, 0, 1e3, 1, 1, "saturation of the output command", 1},
    {"mode", "-", 0, 0, 1, 0, 1, "schedule: 0 steps, 1 linear ramps"},
    {"x_init", "[link]", 0.0, -1e9, 1e9, 0, 1, "initial reference and measurement"},
    {"scale", "-", 1.0, -1e9, 1e9, 0, 1, "factor applied to the measured position", 1},
    {"schedule_t", "s", 0.0, 0, 1e9, 0, OSOM_MAX_ARRAY, "breakpoint times, increasing"},
    {"schedule_x", "[link]", 0.0, -1e9, 1e9, 0, OSOM_MAX_ARRAY, "breakpoint targets"},
};

static const osom_var_spec ctrl_states[] = {
    {"r_f", "[link]", 1.0, "filtered reference: the schedule (plus ref_offset) through the rate-limited first-order filter tau_ref, v_max (eqs. 5.15, 5.17)"},
    {"y_f", "[link]", 1.0, "filtered measurement: scale times the linked actuator's position through the first-order filter tau_meas"},
    {"ie", "[link] s", 1.0, "integral of the error r_f - y_f (held while the command is clipped the way the error pushes; stays 0 with ki = 0)"},
    {"d_f", "[link]", 1.0, "derivative filter state: the error through a first-order filter td; de/dt = (error - d_f) / td"},
};
static const osom_var_spec ctrl_signals[] = {
    {"ref", "[link]", 1.0, "reference: the schedule at t (x_init before its first breakpoint) plus the input ref_offset"},
    {"ref_f", "[link]", 1.0, "filtered reference (the state r_f)"},
    {"meas_f", "[link]", 1.0, "filtered measurement (the state y_f)"},
    {"error", "[link]", 1.0, "control error r_f - y_f"},
    {"u", "m^2", 1e-3, "valve opening command kp e + ki ie + kd de/dt, saturated at +-u_max (signed: > 0 opens P->A)"},
};
static const osom_var_spec ctrl_outs[] = { {"u", "m^2", 1e-3, "valve opening command (the signal u), read by the linked valve"} };
static const osom_var_spec ctrl_inputs[] = { {"ref_offset", "[link]", 1.0, "offset added to the scheduled reference"} };

static int ctrl_check(const double *p, char *err, size_t n)
{
    return osom_schedule_check(p + C_T, "schedule_t", p + C_X, "schedule_x", err, n);
}

static void ctrl_init(const double *p, double *x)
{
    x[0] = p[C_X0]; x[1] = p[C_X0]; x[2] = 0.0; x[3] = 0.0;
}

static double ctrl_reference(const osom_io *io)
{
    const double *p = io->p;
    int n = (int)p[C_T];
    /* before the first breakpoint the reference stays where the run started */
    double r = (n == 0 || io->t < p[C_T + 1]) ? p[C_X0]
             : osom_schedule(n, p + C_T + 1, p + C_X + 1, (int)p[C_MODE], io->t);
    return r + io->u[0];
}

/* u = kp e + ki ie + kd de/dt, de/dt from the filter state d_f:
 * d_f' = (e - d_f)/td, de/dt ~ (e - d_f)/td.                               */
static double ctrl_unsaturated(const osom_io *io, double *e_out)
{
    const double *p = io->p, *x = io->x;
    double e = x[0] - x[1];
    double de = (e - x[3]) / p[C_TD];
    *e_out = e;
    return p[C_KP] * e + p[C_KI] * x[2] + p[C_KD] * de;
}

/* the same, saturated at +-u_max, and whether the integrator is held */
static double ctrl_command(const osom_io *io, double *e_out, int *hold)
{
    double e;
    int h;
    double ur = ctrl_unsaturated(io, &e);
    double u = osom_clip_command(ur, io->p[C_UMAX], e, &h);
    if (e_out) *e_out = e;
    if (hold) *hold = h;
    return u;
}

static void ctrl_outputs(osom_io *io) { io->out[0] = ctrl_command(io, NULL, NULL); }

static void ctrl_eval(osom_io *io)
{
    const double *p = io->p, *x = io->x;
    double ref = ctrl_reference(io);
    double meas = io->nin > 0 ? p[C_SCALE] * io->in[0] : 0.0;
    double e;
    int sat;
    double u = ctrl_command(io, &e, &sat);
    io->dx[0] = osom_rate_filter(ref, x[0], p[C_TAU_REF], p[C_VMAX]);
    io->dx[1] = (meas - x[1]) / p[C_TAU_MEAS];
    /* conditional integration: stop integrating into a saturated output */
    io->dx[2] = (p[C_KI] > 0 && !sat) ? e : 0.0;
    io->dx[3] = (e - x[3]) / p[C_TD];
    if (io->sig) {
        io->sig[0] = ref; io->sig[1] = x[0]; io->sig[2] = x[1];
        io->sig[3] = e;   io->sig[4] = u;
    }
}

/* u = sat(kp e + ki ie + kd (e - d_f)/td), e = r_f - y_f (flat when saturated);
 * r_f' = rate filter, y_f' = (scale y - y_f)/tau_meas, ie' = e or 0, d_f' = (e - d_f)/td */
static void ctrl_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    double e, um = p[C_UMAX];
    int sat;                                               /* as ctrl_eval's integrator */
    double ur = ctrl_unsaturated(io, &e);
    osom_clip_command(ur, um, e, &sat);
    int lin = !(ur > um || ur < -um);                      /* the command is not clipped */
    double du[4] = { p[C_KP] + p[C_KD] / p[C_TD], -(p[C_KP] + p[C_KD] / p[C_TD]), p[C_KI], -p[C_KD] / p[C_TD] };
    for (int k = 0; k < 4; k++)
        OSOM_J(jl, OSOM_JR_OUT(jl, 0), OSOM_JC_X(jl, k)) = lin ? du[k] : 0.0;
    OSOM_J(jl, OSOM_JR_DX(jl, 0), OSOM_JC_X(jl, 0)) =
        -osom_rate_filter_d(ctrl_reference(io), io->x[0], p[C_TAU_REF], p[C_VMAX]);
    OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_X(jl, 1)) = -1.0 / p[C_TAU_MEAS];
    if (io->nin > 0)
        OSOM_J(jl, OSOM_JR_DX(jl, 1), OSOM_JC_IN(jl, 0)) = p[C_SCALE] / p[C_TAU_MEAS];
    if (p[C_KI] > 0 && !sat) {
        OSOM_J(jl, OSOM_JR_DX(jl, 2), OSOM_JC_X(jl, 0)) = 1.0;
        OSOM_J(jl, OSOM_JR_DX(jl, 2), OSOM_JC_X(jl, 1)) = -1.0;
    }
    OSOM_J(jl, OSOM_JR_DX(jl, 3), OSOM_JC_X(jl, 0)) = 1.0 / p[C_TD];
    OSOM_J(jl, OSOM_JR_DX(jl, 3), OSOM_JC_X(jl, 1)) = -1.0 / p[C_TD];
    OSOM_J(jl, OSOM_JR_DX(jl, 3), OSOM_JC_X(jl, 3)) = -1.0 / p[C_TD];
}

static int ctrl_breaks(const double *p, double *tb, int max)
{
    /* steps jump and ramps kink at every breakpoint */
    int n = (int)p[C_T];
    if (n > max) n = max;
    for (int i = 0; i < n; i++) tb[i] = p[C_T + 1 + i];
    return n;
}

const osom_comp_type osom_type_controller = {
    .name = "controller",
    .doc = "position controller: schedule, filters, velocity limit, P/PID to a valve",
    .level = 1,
    .nports = 0, .ports = NULL,
    .np = sizeof ctrl_params / sizeof ctrl_params[0], .params = ctrl_params,
    .nx = 4, .states = ctrl_states,
    .nsig = 5, .signals = ctrl_signals,
    .nout = 1, .outs = ctrl_outs,
    .nu = 1, .inputs = ctrl_inputs,
    .min_links = 1, .max_links = 1, .link_out = "position",
    .check = ctrl_check, .init = ctrl_init,
    .outputs = ctrl_outputs, .eval = ctrl_eval, .breaks = ctrl_breaks, .jac = ctrl_jac,
};
