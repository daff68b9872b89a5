/* radiation_type.c - the radiation memory of a BEM vessel (hydro_model = 1)
 * as a component: its states x_r, linked to the vessel whose velocity drives them. */
/* Cummins's convolution mu(t) = int K(t - s) nu(s) ds by the database's state
 * space (hydro_db.h): x_r' = rad_A x_r + rad_B nu, mu = rad_C x_r.  The link
 * reads the vessel's (or crane vessel's) outputs u..r; the outputs fx..mz are
 * the force on the hull, -mu, read by the vessel as a force provider (its
 * links), and tau1..tau3 zero (the crane vessel reads nine per link).  The
 * outputs depend on the own states only, so the loop vessel -> radiation ->
 * vessel has no algebraic part.  A separate component because the crane
 * vessel's states end with its wire's variable number of nodes, and the
 * state tables are prefixes (comp.h nstates).
 * States: x0..x{nr-1} (nr = the parameter states, set from the database by
 * osom/vessel_hydro.py, which scales each block of the realisation so that
 * its rad_B entries and the accelerations its rad_C makes are of one size:
 * the states have no one unit, "-").  Each state's tolerance is that of the
 * force it makes (rad_state_scale), whatever the scaling.                    */
#include <math.h>
#include <stdio.h>
#include "hydro_db.h"
#include "base/comp.h"

static const osom_param_spec rad_params[] = {
    {"states", "-", 0, 0, OSOM_RAD_MAX, 0, 1, "radiation-memory states nr (from the database: rad_A is nr x nr)"},
};
static const osom_var_spec rad_states[] = {
    {"x0", "-", 1e3}, {"x1", "-", 1e3}, {"x2", "-", 1e3}, {"x3", "-", 1e3}, {"x4", "-", 1e3}, {"x5", "-", 1e3},
    {"x6", "-", 1e3}, {"x7", "-", 1e3}, {"x8", "-", 1e3}, {"x9", "-", 1e3}, {"x10", "-", 1e3}, {"x11", "-", 1e3},
    {"x12", "-", 1e3}, {"x13", "-", 1e3}, {"x14", "-", 1e3}, {"x15", "-", 1e3}, {"x16", "-", 1e3}, {"x17", "-", 1e3},
    {"x18", "-", 1e3}, {"x19", "-", 1e3}, {"x20", "-", 1e3}, {"x21", "-", 1e3}, {"x22", "-", 1e3}, {"x23", "-", 1e3},
    {"x24", "-", 1e3}, {"x25", "-", 1e3}, {"x26", "-", 1e3}, {"x27", "-", 1e3}, {"x28", "-", 1e3}, {"x29", "-", 1e3},
    {"x30", "-", 1e3}, {"x31", "-", 1e3}, {"x32", "-", 1e3}, {"x33", "-", 1e3}, {"x34", "-", 1e3}, {"x35", "-", 1e3},
    {"x36", "-", 1e3}, {"x37", "-", 1e3}, {"x38", "-", 1e3}, {"x39", "-", 1e3}, {"x40", "-", 1e3}, {"x41", "-", 1e3},
    {"x42", "-", 1e3}, {"x43", "-", 1e3}, {"x44", "-", 1e3}, {"x45", "-", 1e3}, {"x46", "-", 1e3}, {"x47", "-", 1e3},
    {"x48", "-", 1e3}, {"x49", "-", 1e3}, {"x50", "-", 1e3}, {"x51", "-", 1e3}, {"x52", "-", 1e3}, {"x53", "-", 1e3},
    {"x54", "-", 1e3}, {"x55", "-", 1e3}, {"x56", "-", 1e3}, {"x57", "-", 1e3}, {"x58", "-", 1e3}, {"x59", "-", 1e3},
    {"x60", "-", 1e3}, {"x61", "-", 1e3}, {"x62", "-", 1e3}, {"x63", "-", 1e3}, {"x64", "-", 1e3}, {"x65", "-", 1e3},
    {"x66", "-", 1e3}, {"x67", "-", 1e3}, {"x68", "-", 1e3}, {"x69", "-", 1e3}, {"x70", "-", 1e3}, {"x71", "-", 1e3},
    {"x72", "-", 1e3}, {"x73", "-", 1e3}, {"x74", "-", 1e3}, {"x75", "-", 1e3}, {"x76", "-", 1e3}, {"x77", "-", 1e3},
    {"x78", "-", 1e3}, {"x79", "-", 1e3}, {"x80", "-", 1e3}, {"x81", "-", 1e3}, {"x82", "-", 1e3}, {"x83", "-", 1e3},
    {"x84", "-", 1e3}, {"x85", "-", 1e3}, {"x86", "-", 1e3}, {"x87", "-", 1e3}, {"x88", "-", 1e3}, {"x89", "-", 1e3},
    {"x90", "-", 1e3}, {"x91", "-", 1e3}, {"x92", "-", 1e3}, {"x93", "-", 1e3}, {"x94", "-", 1e3}, {"x95", "-", 1e3},
    {"x96", "-", 1e3}, {"x97", "-", 1e3}, {"x98", "-", 1e3}, {"x99", "-", 1e3}, {"x100", "-", 1e3}, {"x101", "-", 1e3},
    {"x102", "-", 1e3}, {"x103", "-", 1e3}, {"x104", "-", 1e3}, {"x105", "-", 1e3}, {"x106", "-", 1e3}, {"x107", "-", 1e3},
    {"x108", "-", 1e3}, {"x109", "-", 1e3}, {"x110", "-", 1e3}, {"x111", "-", 1e3}, {"x112", "-", 1e3}, {"x113", "-", 1e3},
    {"x114", "-", 1e3}, {"x115", "-", 1e3}, {"x116", "-", 1e3}, {"x117", "-", 1e3}, {"x118", "-", 1e3}, {"x119", "-", 1e3},
    {"x120", "-", 1e3}, {"x121", "-", 1e3}, {"x122", "-", 1e3}, {"x123", "-", 1e3}, {"x124", "-", 1e3}, {"x125", "-", 1e3},
    {"x126", "-", 1e3}, {"x127", "-", 1e3}, {"x128", "-", 1e3}, {"x129", "-", 1e3}, {"x130", "-", 1e3}, {"x131", "-", 1e3},
    {"x132", "-", 1e3}, {"x133", "-", 1e3}, {"x134", "-", 1e3}, {"x135", "-", 1e3}, {"x136", "-", 1e3}, {"x137", "-", 1e3},
    {"x138", "-", 1e3}, {"x139", "-", 1e3}, {"x140", "-", 1e3}, {"x141", "-", 1e3}, {"x142", "-", 1e3}, {"x143", "-", 1e3},
    {"x144", "-", 1e3}, {"x145", "-", 1e3}, {"x146", "-", 1e3}, {"x147", "-", 1e3}, {"x148", "-", 1e3}, {"x149", "-", 1e3},
    {"x150", "-", 1e3}, {"x151", "-", 1e3}, {"x152", "-", 1e3}, {"x153", "-", 1e3}, {"x154", "-", 1e3}, {"x155", "-", 1e3},
    {"x156", "-", 1e3}, {"x157", "-", 1e3}, {"x158", "-", 1e3}, {"x159", "-", 1e3},
};
_Static_assert(sizeof rad_states / sizeof rad_states[0] == OSOM_RAD_MAX, "state table");
static const osom_var_spec rad_outs[] = {
    {"fx", "N", 1e3}, {"fy", "N", 1e3}, {"fz", "N", 1e3},
    {"mx", "N m", 1e3}, {"my", "N m", 1e3}, {"mz", "N m", 1e3},
    {"tau1", "N m", 1e3}, {"tau2", "N m", 1e3}, {"tau3", "N m", 1e3},
    {"f_winch", "N", 1e3}, {"m_winch", "kg", 1e3},   /* zero: what the crane_vessel reads from every link */
};
static const osom_var_spec rad_signals[] = {
    {"mu_x", "N", 1e3}, {"mu_y", "N", 1e3}, {"mu_z", "N", 1e3},
    {"mu_k", "N m", 1e3}, {"mu_m", "N m", 1e3}, {"mu_n", "N m", 1e3},
};

static int rad_nstates(const double *p) { return (int)p[0]; }

static int rad_check(const double *p, char *err, size_t n)
{
    if (p[0] != (int)p[0]) {
        snprintf(err, n, "states = %g must be a whole number in [0, %d]", p[0], OSOM_RAD_MAX);
        return -1;
    }
    return 0;
}

/* Run by osom_model_finalize (core/layout.c) before this component's state
 * scales and the Jacobian's pattern, and a failure ends the build: so
 * rad_state_scale, rad_state_deps and rad_out_deps see h set and h->nr ==
 * states (neither changes after: osom_model_set_hydro refuses a finalized
 * model, and states is a fixed parameter).                                 */
static int rad_check_hydro(const double *p, const struct osom_hydro_s *h, char *err, size_t n)
{
    if (!h) {
        snprintf(err, n, "the radiation memory needs a hydrodynamic database (hydro_db); the model has none");
        return -1;
    }
    if ((int)p[0] != h->nr) {
        snprintf(err, n, "states = %g but the database's rad_A is %d x %d: allowed states = %d", p[0], h->nr, h->nr,
                 h->nr);
        return -1;
    }
    return 0;
}

/* the force scale the vessel's inputs have (1e3 N, 1e3 N m) */
#define RAD_FORCE_SCALE 1e3

/* the floor of a state's rad_C column, relative to the largest entry of rad_C:
 * a state whose force per unit state is below 1e-12 of the strongest state's
 * is, for the force, as good as none (six orders below the solver's relative
 * tolerance, 1e-6); the shipped hull's weakest column is 7.9e-8 of rad_C's
 * largest entry, above the floor, which leaves it alone                    */
#define RAD_C_FLOOR 1e-12
/* a rad_C whose largest entry is below this counts as none (1e-290 N per unit
 * state is no force on any hull; it keeps 1e3 / (1e-12 c) finite)         */
#define RAD_C_NONE 1e-290

/* state k's typical magnitude: a force of RAD_FORCE_SCALE through the largest
 * entry of its rad_C column, so that its tolerance is that of the force it
 * makes and does not depend on how the realisation is scaled (a diagonal
 * scaling of the states scales the tolerance with them: CVODE's error test
 * and Newton iteration are the same in exact arithmetic).  The column's
 * entry is floored at RAD_C_FLOOR times the largest of rad_C: a state that
 * makes (next to) no force would otherwise get a scale of 1e3 / c, which
 * overflows to inf for a subnormal c (an infinite absolute tolerance: CVODE's
 * weight 0, an infinite difference-quotient increment).  Against 1e3 / c the
 * floor only tightens: the force such a state's tolerance allows stays within
 * the force tolerance (c_k * 1e3 / max(c_k, floor) <= 1e3), and its scale is
 * at most 1e12 times the strongest state's.  A column that is exactly zero
 * gets the floor's scale (it had 1e3): such a state makes no force itself, but
 * in a modal pair it drives its partner, so its tolerance would better be its
 * block's (as osom.vessel_hydro.scale_realisation scales per block); no
 * shipped database has such a column.  No rad_C (RAD_C_NONE): RAD_FORCE_SCALE.
 * h: the database rad_check_hydro passed, k < h->nr.                        */
static double rad_state_scale(const double *p, const struct osom_hydro_s *h, int k)
{
    (void)p;
    double c = 0.0, cmax = 0.0;
    for (int i = 0; i < 6; i++)
        for (int q = h->c_ptr[i]; q < h->c_ptr[i + 1]; q++) {
            double v = fabs(h->c_val[q]);
            if (v > cmax) cmax = v;
            if (h->c_col[q] == k && v > c) c = v;
        }
    if (!(cmax >= RAD_C_NONE)) return RAD_FORCE_SCALE;
    return RAD_FORCE_SCALE / fmax(c, RAD_C_FLOOR * cmax);
}

static void rad_outputs(osom_io *io)
{
    double mu[6];
    osom_cummins_radiation_force(io->hydro, io->x, mu);
    for (int i = 0; i < 6; i++) io->out[i] = -mu[i];
    io->out[6] = io->out[7] = io->out[8] = io->out[9] = io->out[10] = 0.0;
}

static void rad_eval(osom_io *io)
{
    osom_cummins_radiation_rate(io->hydro, io->x, io->in, io->dx);
    if (io->sig)                              /* mu: rad_outputs put -mu in out before eval */
        for (int i = 0; i < 6; i++) io->sig[i] = -io->out[i];
}

/* the closed-form partials (the model is linear): dx_r'/dx_r = rad_A,
 * dx_r'/dnu = rad_B, d out / dx_r = -rad_C (tau1..tau3 none), their nonzeros */
static void rad_jac(osom_io *io, osom_jac_local *jl)
{
    const struct osom_hydro_s *h = io->hydro;
    for (int r = 0; r < h->nr; r++) {
        for (int k = h->a_ptr[r]; k < h->a_ptr[r + 1]; k++)
            OSOM_J(jl, OSOM_JR_DX(jl, r), OSOM_JC_X(jl, h->a_col[k])) = h->a_val[k];
        for (int k = h->b_ptr[r]; k < h->b_ptr[r + 1]; k++)
            if (h->b_col[k] < jl->nin) OSOM_J(jl, OSOM_JR_DX(jl, r), OSOM_JC_IN(jl, h->b_col[k])) = h->b_val[k];
    }
    for (int i = 0; i < 6; i++)
        for (int k = h->c_ptr[i]; k < h->c_ptr[i + 1]; k++)
            OSOM_J(jl, OSOM_JR_OUT(jl, i), OSOM_JC_X(jl, h->c_col[k])) = -h->c_val[k];
}

/* Jacobian structure (core/pattern.c): x_r' row r reads the states of rad_A's
 * row r and, where rad_B's row r has a nonzero, the link (the velocities);
 * the forces read rad_C's row's states alone, tau1.. and the winch's nothing.
 * A fit's blocks are 1 x 1 or 2 x 2, so the memory adds O(nr) entries to the
 * Newton matrix, not nr^2 (and its colouring a few colours, not nr).  h:
 * the database rad_check_hydro passed.                                      */
static int rad_state_deps(const double *p, const struct osom_hydro_s *h, int r, unsigned char *own)
{
    (void)p;
    for (int k = h->a_ptr[r]; k < h->a_ptr[r + 1]; k++) own[h->a_col[k]] = 1;
    return h->b_ptr[r + 1] > h->b_ptr[r];
}

static int rad_out_deps(const double *p, const struct osom_hydro_s *h, int k, unsigned char *own)
{
    (void)p;
    if (k < 6)
        for (int q = h->c_ptr[k]; q < h->c_ptr[k + 1]; q++) own[h->c_col[q]] = 1;
    return 0;
}

const osom_comp_type osom_type_radiation = {
    .name = "radiation", .doc = "radiation memory of a BEM vessel: Cummins's convolution as a state-space model",
    .nports = 0, .ports = NULL,
    .np = 1, .params = rad_params,
    .nx = OSOM_RAD_MAX, .states = rad_states,
    .nsig = 6, .signals = rad_signals,
    .nout = 11, .outs = rad_outs,
    .nu = 0, .inputs = NULL,
    .min_links = 1, .max_links = 1, .link_out = "u", .link_width = 6,
    .check = rad_check, .outputs = rad_outputs, .eval = rad_eval, .nstates = rad_nstates,
    .check_hydro = rad_check_hydro, .state_scale = rad_state_scale, .jac = rad_jac, .state_deps = rad_state_deps, .out_deps = rad_out_deps,
};
