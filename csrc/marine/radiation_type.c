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
/* one doc for the family x0 .. x{nr-1} */
#define RAD_X(k) {"x" #k, "-", 1e3, "radiation memory state k of the database's state-space realisation of Cummins's convolution, " \
                   "x_r' = rad_A x_r + rad_B nu (scaled per block: no one unit)"}
static const osom_var_spec rad_states[] = {
    RAD_X(0), RAD_X(1), RAD_X(2), RAD_X(3), RAD_X(4), RAD_X(5), RAD_X(6), RAD_X(7),
    RAD_X(8), RAD_X(9), RAD_X(10), RAD_X(11), RAD_X(12), RAD_X(13), RAD_X(14), RAD_X(15),
    RAD_X(16), RAD_X(17), RAD_X(18), RAD_X(19), RAD_X(20), RAD_X(21), RAD_X(22), RAD_X(23),
    RAD_X(24), RAD_X(25), RAD_X(26), RAD_X(27), RAD_X(28), RAD_X(29), RAD_X(30), RAD_X(31),
    RAD_X(32), RAD_X(33), RAD_X(34), RAD_X(35), RAD_X(36), RAD_X(37), RAD_X(38), RAD_X(39),
    RAD_X(40), RAD_X(41), RAD_X(42), RAD_X(43), RAD_X(44), RAD_X(45), RAD_X(46), RAD_X(47),
    RAD_X(48), RAD_X(49), RAD_X(50), RAD_X(51), RAD_X(52), RAD_X(53), RAD_X(54), RAD_X(55),
    RAD_X(56), RAD_X(57), RAD_X(58), RAD_X(59), RAD_X(60), RAD_X(61), RAD_X(62), RAD_X(63),
    RAD_X(64), RAD_X(65), RAD_X(66), RAD_X(67), RAD_X(68), RAD_X(69), RAD_X(70), RAD_X(71),
    RAD_X(72), RAD_X(73), RAD_X(74), RAD_X(75), RAD_X(76), RAD_X(77), RAD_X(78), RAD_X(79),
    RAD_X(80), RAD_X(81), RAD_X(82), RAD_X(83), RAD_X(84), RAD_X(85), RAD_X(86), RAD_X(87),
    RAD_X(88), RAD_X(89), RAD_X(90), RAD_X(91), RAD_X(92), RAD_X(93), RAD_X(94), RAD_X(95),
    RAD_X(96), RAD_X(97), RAD_X(98), RAD_X(99), RAD_X(100), RAD_X(101), RAD_X(102), RAD_X(103),
    RAD_X(104), RAD_X(105), RAD_X(106), RAD_X(107), RAD_X(108), RAD_X(109), RAD_X(110), RAD_X(111),
    RAD_X(112), RAD_X(113), RAD_X(114), RAD_X(115), RAD_X(116), RAD_X(117), RAD_X(118), RAD_X(119),
    RAD_X(120), RAD_X(121), RAD_X(122), RAD_X(123), RAD_X(124), RAD_X(125), RAD_X(126), RAD_X(127),
    RAD_X(128), RAD_X(129), RAD_X(130), RAD_X(131), RAD_X(132), RAD_X(133), RAD_X(134), RAD_X(135),
    RAD_X(136), RAD_X(137), RAD_X(138), RAD_X(139), RAD_X(140), RAD_X(141), RAD_X(142), RAD_X(143),
    RAD_X(144), RAD_X(145), RAD_X(146), RAD_X(147), RAD_X(148), RAD_X(149), RAD_X(150), RAD_X(151),
    RAD_X(152), RAD_X(153), RAD_X(154), RAD_X(155), RAD_X(156), RAD_X(157), RAD_X(158), RAD_X(159),
};
_Static_assert(sizeof rad_states / sizeof rad_states[0] == OSOM_RAD_MAX, "state table");
static const osom_var_spec rad_outs[] = {
    {"fx", "N", 1e3, "radiation memory force on the hull at o_b along x_b, -mu_x"},
    {"fy", "N", 1e3, "radiation memory force along y_b, -mu_y"},
    {"fz", "N", 1e3, "radiation memory force along z_b (down), -mu_z"},
    {"mx", "N m", 1e3, "radiation memory moment about x_b, -mu_k"},
    {"my", "N m", 1e3, "radiation memory moment about y_b, -mu_m"},
    {"mz", "N m", 1e3, "radiation memory moment about z_b, -mu_n"},
    OSOM_ZERO_JOINT_TORQUES(1e3), OSOM_ZERO_WINCH(1e3),   /* zero: what the crane_vessel reads from every link */
};
static const osom_var_spec rad_signals[] = {
    {"mu_x", "N", 1e3, "radiation memory force mu = rad_C x_r (Cummins's convolution of the velocity), surge; the hull gets -mu"},
    {"mu_y", "N", 1e3, "radiation memory force mu, sway"},
    {"mu_z", "N", 1e3, "radiation memory force mu, heave (z_b down)"},
    {"mu_k", "N m", 1e3, "radiation memory moment mu, roll"},
    {"mu_m", "N m", 1e3, "radiation memory moment mu, pitch"},
    {"mu_n", "N m", 1e3, "radiation memory moment mu, yaw"},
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
