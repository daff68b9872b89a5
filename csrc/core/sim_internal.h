/* sim_internal.h - the core's private interface: the layouts of osom_model and
 * osom_data, and what the core's files share (model.c, layout.c, pattern.c,
 * rhs.c, jacobian.c, the integrators and the extension).                   */
#ifndef OSOM_SIM_INTERNAL_H
#define OSOM_SIM_INTERNAL_H

#include <math.h>
#include <stddef.h>
#include "base/comp.h"
#include "sim.h"
#include "marine/waves.h"
#include "marine/hydro_db.h"

typedef struct {
    char   name[64];
    int    tank;          /* 1: fixed pressure, no state                     */
    double volume;        /* fixed fluid volume (m^3)                        */
    double p0;            /* initial (or fixed) pressure (Pa)                */
    int    state;         /* index of p in the state vector, -1 for a tank   */
    int    sig;           /* index of its first signal                       */
} osom_node;

typedef struct {
    const osom_comp_type *type;
    char     name[64];
    int      ports[OSOM_MAX_PORTS];
    int      nlinks;
    int      links[OSOM_MAX_LINKS];     /* linked component indices         */
    int      link_out[OSOM_MAX_LINKS];  /* which output of each is read     */
    double  *p;                         /* parameter vector                 */
    double  *x0;                        /* initial-state overrides          */
    unsigned char *x0_set;              /* x0_set[k]: x0[k] given            */
    int      nx;                        /* states of this instance           */
    int      nbody, bodyoff;            /* rigid bodies and their first index */
    int      xoff, sigoff, outoff, inoff, uoff, workoff;
    int      quad_free;                 /* no quadrature state and no port   */
    size_t   jrow, jcol, jloc;          /* its local Jacobian's rows, columns and
                                           entries in the assembled Jacobian's
                                           workspace (pattern.c)                */
} osom_comp;

struct osom_model {
    osom_fluid fluid;
    int        nnode, ncomp;
    osom_node *node;
    osom_comp *comp;
    int        finalized;
    int        nstate, nsignal, nout, nin, ninput;
    char     **state_name, **signal_name, **input_name;
    const osom_var_spec **input_spec;   /* each input's entry in its type's table */
    const char **input_unit;           /* each input's unit, OSOM_UNIT_LINK resolved */
    const char **state_unit, **signal_unit;
    char     **unit_own;           /* the units made from OSOM_UNIT_LINK ... */
    int        nunit_own;          /* ... (layout.c), owned                  */
    double    *state_scale;        /* typical magnitude of each state        */
    int       *state_quad;         /* 1: quadrature (bookkeeping) state      */
    int        ndyn, nquad;        /* counts of dynamic and quadrature states*/
    int       *dyn_idx, *quad_idx; /* their indices in the state vector      */
    int       *state_slow;         /* 1: slow time scale (multirate: slow part) */
    double    *y0;                 /* initial state                          */
    int       *order;              /* components in output (level) order     */
    int       *in_src;             /* each linked input: its output's index  */
    double    *breaks;             /* sorted times where inputs jump         */
    int        nbreak;
    osom_sea  *sea;                /* the sea (owned), NULL for calm water   */
    osom_hydro *hydro;             /* the BEM database (owned), NULL: none   */
    int        nwork;              /* scratch doubles all components need    */
    int        nbody;              /* rigid bodies (animation)               */
    char     **body_name;
    /* structural pattern of the Jacobian over the dynamic states (CSC, with
     * the diagonal), and a column colouring: columns of one colour share no
     * row, so one perturbed evaluation gives all of them (pattern.c)     */
    int        jac_nnz, jac_ncolor;
    int       *jac_colptr;         /* ndyn + 1                               */
    int       *jac_rowind;         /* jac_nnz, sorted within each column     */
    int       *jac_color_start;    /* jac_ncolor + 1, into jac_color_cols    */
    int       *jac_color_cols;     /* ndyn columns grouped by colour         */
    int       *jac_rowptr;         /* the pattern by rows (CSR): ndyn + 1,    */
    int       *jac_rowcol;         /* each entry's column                     */
    int       *jac_rowk;           /* and its place in the CSC values         */
    int       *dyn_pos;            /* nstate: index among the dynamic states, -1 */
    int       *node_port_start;    /* nnode + 1: each node's ports in ...    */
    int       *node_ports;         /* ... (component * OSOM_MAX_PORTS + port) */
    size_t     jac_nrows, jac_ncols, jac_nloc;  /* the components' local rows, columns, entries */
    int        jac_maxrows;        /* one component's most local rows        */
    /* the range-limited states (osom_comp_type.limits): each one's index in
     * the state vector and among the dynamic states, its component, the
     * parameter holding its bound and the bound (a fixed parameter: read at
     * finalize, the same for the model's life)                               */
    int        nlim;
    int       *lim_state, *lim_dyn, *lim_comp, *lim_par;
    double    *lim_bound;
};

struct osom_data {
    const osom_model *m;
    double   t;
    double  *y;                    /* state (nstate)                          */
    double  *u;                    /* external inputs (ninput)                */
    /* scratch, allocated once */
    double  *pn, *qn, *vn, *dvn, *cn;   /* per node: p, net inflow, V, dV, C  */
    double  *out, *in;             /* component outputs and gathered inputs  */
    double   port_p[OSOM_MAX_PORTS], port_q[OSOM_MAX_PORTS], port_v[OSOM_MAX_PORTS],
             port_dv[OSOM_MAX_PORTS], port_c[OSOM_MAX_PORTS];
    double  *dx_scratch;           /* dx sink when only outputs are wanted   */
    double  *k1, *k2, *k3, *k4, *ytmp;  /* fixed-step work vectors           */
    double  *yprev;                /* last finite state of a fixed step      */
    double  *work;                 /* components' scratch (model nwork)      */
    osom_io  io;
    /* solver */
    osom_solver_opts opts;
    void    *solver;               /* integrate_cvode.c's CVODE block        */
    void    *mri;                  /* integrate_mri.c's MRIStep block        */
    int      need_init;            /* restart the solver before next step    */
    long     stats[5];
    /* the assembled Jacobian (osom_jacobian, jacobian.c), made on first use */
    int      jac_ready;            /* the workspace below exists             */
    double  *jac_f;                /* nstate: f at the point                 */
    double  *jac_loc;              /* the components' local Jacobians        */
    double  *jac_r0;               /* the components' base results (rows)    */
    double  *jac_r1;               /* one component's perturbed results      */
    double  *jac_lin;              /* the components' inputs (columns)       */
    unsigned char *jac_colstate;   /* per column: done, or waiting for its link */
    double  *jac_g;                /* ndyn: the sparse accumulator's values  */
    int     *jac_touch, jac_ntouch;/* the entries it holds                   */
    unsigned char *jac_mark;       /* ndyn: entry held                       */
    size_t  *jac_dout_start;       /* nout: each output's derivative row ...  */
    int     *jac_dout_len;         /* ... its length ...                     */
    int     *jac_dout_idx;         /* ... and its entries (nout x ndyn pool) */
    double  *jac_dout_val;
    int      jac_bad_row;          /* first state whose row (or value) is not finite, -1 */
    int      jac_bad_comp;         /* or the component whose outputs' derivatives are not */
    int      jac_level_comp;       /* a component whose outputs read a link of
                                      its own or a higher level (-2), or -1   */
    /* the run's watch (osom_watch, integrate_common.c) */
    int      watch_left;           /* evaluations (fixed step: steps) to the next watch */
    int      stop;                 /* why the watch stopped the solver: OSOM_STOP_* */
    long     win_n;                /* the progress window: its first step ... */
    double   win_t;                /* ... and that step's time                */
    long     stop_evals;           /* interrupted: evaluations since, ...     */
    double   stop_wall;            /* ... and the wall time of the poll       */
    long     stall_n;              /* a stall: the window's steps ...         */
    double   stall_dt;             /* ... and the time they advanced          */
    osom_poll_fn poll;             /* osom_data_set_poll, or NULL             */
    void    *poll_ctx;
    double   poll_next;            /* monotonic wall time (s) of the next poll */
};

/* values read per link (consecutive outputs of the linked component) */
static inline int osom_link_width(const osom_comp_type *T) { return T->link_width > 0 ? T->link_width : 1; }
/* a component's local Jacobian: rows (states, 4 per port, outputs) and
 * columns (states, ports, linked inputs) */
static inline int osom_comp_rows(const osom_comp *C) { return C->nx + 4 * C->type->nports + C->type->nout; }
static inline int osom_comp_cols(const osom_comp *C)
{
    return C->nx + C->type->nports + C->nlinks * osom_link_width(C->type);
}

/* -1, with err (OSOM_ERRLEN bytes, may be NULL) formatted from fmt and the two
 * strings a, b (model.c) */
int osom_model_fail(char *err, const char *fmt, const char *a, const char *b);
/* Change the tunable scalar parameter pname of component comp of a finalized
 * model (before finalize: osom_model_set_param): its range and the type's
 * check as at finalize; a fixed parameter is refused naming it.  1 if the
 * value changed (the data must restart: osom_data_tune_param does both), 0
 * if it was already v, -1 with the message.                                */
int osom_model_tune_param(osom_model *m, int comp, const char *pname, double v, char *err);

/* the structural Jacobian pattern and its colouring, and the assembled
 * Jacobian's layout, made by osom_model_finalize (pattern.c); 0, or -1 out of
 * memory */
int osom_jac_pattern(osom_model *m);
int osom_jac_layout(osom_model *m);

/* The run's watch.  The solvers call it every OSOM_WATCH_EVERY-th evaluation
 * of the right-hand side (the fixed-step loop: every OSOM_WATCH_EVERY-th
 * step) with their step count nst and time tn; it tests the solver's progress
 * and, at most every OSOM_POLL_S of wall time, calls the poll.  Returns 0; 2
 * when the solver must stop after the step under way (d->stop says why: a
 * stall or the poll), so that it keeps that step's state exactly (CVODE's
 * restore after a failed step is rounded); 1 when it must stop at once (the
 * caller returns an unrecoverable failure): the step an interrupt waits for
 * took over 1024 more evaluations or 0.1 s.
 * No progress (OSOM_STOP_STALL): OSOM_STALL_STEPS consecutive steps advance
 * the time by less than OSOM_STALL_STEPS * osom_stall_h(t), a mean step below
 * 1e-12 s or below 16 rounding units of t (16 DBL_EPSILON |t|).  Measured
 * over the whole test suite (crane operation, vessel cases, hydraulic rigs,
 * CVODE and the inner steps of MRI) the runs advance at least 7.7e-3 s in
 * any 1000 consecutive steps (the crane operation near t = 0.44 s), seven
 * million times the 1e-9 s the rule asks.                                   */
#define OSOM_WATCH_EVERY 16
#define OSOM_STALL_STEPS 1000
#define OSOM_POLL_S      2e-3
enum { OSOM_STOP_NONE = 0, OSOM_STOP_POLL = 1, OSOM_STOP_STALL = 2, OSOM_STOP_LIMIT = 3 };
int    osom_watch(osom_data *d, long nst, double tn);
/* the watch for a SUNDIALS integrator mem (CVODE, ARKStep) through its step
 * count, current time and max-steps functions: a stop sets its max steps to
 * 1, so it ends after the step under way, with that step's state and error
 * estimates (its caller restores opts.max_steps); returns 1 to stop at once */
int    osom_watch_solver(osom_data *d, void *mem, int (*nsteps)(void *, long *), int (*tnow)(void *, double *),
                         int (*setmax)(void *, long));
double osom_stall_h(double t);
/* the watch's state at the start of a run */
void   osom_watch_reset(osom_data *d);
/* The range-limited states (osom_comp_type.limits): the first entry k of
 * m->lim_* whose state in the full state vector y is not strictly inside
 * its bound (|y| < bound; NaN is outside), or -1.  A few loads and compares
 * per limited state: the fixed-step and MRI loops call it after each step,
 * CVODE's right-hand side (osom_limit_find_dyn) on each evaluation, every
 * run at its start.  osom_limit_explain writes the error.                 */
static inline double osom_limit_bound(const osom_model *m, int k) { return m->lim_bound[k]; }
static inline int osom_limit_find(const osom_model *m, const double *y)
{
    for (int k = 0; k < m->nlim; k++)
        if (!(fabs(y[m->lim_state[k]]) < m->lim_bound[k])) return k;
    return -1;
}
/* the same over the solver's vector v of the dynamic states */
static inline int osom_limit_find_dyn(const osom_model *m, const double *v)
{
    for (int k = 0; k < m->nlim; k++)
        if (!(fabs(v[m->lim_dyn[k]]) < m->lim_bound[k])) return k;
    return -1;
}
void osom_limit_explain(const osom_model *m, int k, double t, double v, char *err);
/* the likely cause of a stall or of too many steps, from whether the
 * right-hand side returned non-finite values, the time t, the step size h,
 * and the steps and failed steps since the solver's start */
const char *osom_stall_cause(int rhs_fail, double t, double h, long steps, long fails);
/* "a (12), b (3.4), c (1.1)": the n dynamic states with the largest |v_i w_i|
 * (weighted local errors: v the estimated local errors, w the error weights),
 * idx the states' indices in the state vector (n entries of v, w) */
void   osom_worst_states(const osom_model *m, const double *v, const double *w, const int *idx, int n,
                         char *buf, size_t len);

/* The Jacobian workspace of d (jacobian.c): made on first use, or ahead by
 * prepare (0, or -1: out of memory); freed with the data.                  */
int  osom_jac_prepare(osom_data *d);
void osom_jac_free(osom_data *d);

/* The Jacobian of the dynamic states' derivatives at (t, y), assembled by
 * the chain rule from each component's local partial derivatives (its jac
 * hook, or local_dq = 1 or no hook: forward differences of the component
 * alone) and the nodes' pressure law.  Written to dense (ndyn x ndyn,
 * row-major if rowmajor, else column-major; zeroed first) and/or to csc
 * (the values of the structural pattern, CSC as jac_colptr/jac_rowind);
 * either may be NULL.  Evaluates f(t, y) into d->jac_f first.  Returns 0;
 * 1 when a value is not finite (d->jac_bad_row: the first such state, or
 * d->jac_bad_comp: a component whose outputs' derivatives are not); -1
 * out of memory; -2 when a component's outputs read a link to its own or a
 * higher level (d->jac_level_comp), which the level rule forbids.          */
int osom_jacobian(osom_data *d, double t, const double *y, int local_dq, double *dense, int rowmajor,
                  double *csc);

/* osom_rhs for the quadratures only: the derivatives at quad_idx are those of
 * osom_rhs; the evals of quad_free components are skipped (their entries of
 * dy are left as they were).                                               */
void osom_rhs_quad(osom_data *d, double t, const double *y, double *dy);

/* all n values finite (the integrators and the Jacobian, every evaluation) */
static inline int osom_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++) if (!isfinite(v[i])) return 0;
    return 1;
}

/* integrate_common.c, shared by the integrators: the difference-quotient
 * increments of SUNDIALS' dense DQ Jacobians, the smallest 1000 |h| eps n
 * ||f||_wrms (1 when f = 0) and a column's max(sqrt(eps) max(|y_j|, typ),
 * min_inc / w_j), typ a floor (0: none); the first breakpoint after t
 * (INFINITY: none) */
double osom_dq_min_inc(double h, int n, double fnorm);
double osom_dq_inc(double yj, double typ, double min_inc, double w);
double osom_next_break(const osom_model *m, double t);

/* CVODES, BDF and Adams (integrate_cvode.c): advance integrates from d->t to
 * tout (dense output; restarts at the model's breakpoints); 0, or -1 with err
 * and *t_fail, d->t and d->y the last good time and state.  free takes its
 * block (d->solver); stats adds its counts; lu_stats gives its sparse LU's
 * (sim.h, osom_data_lu_stats).                                              */
int  osom_cvode_advance(osom_data *d, double tout, double *t_fail, char *err);
void osom_cvode_free(void *block);
void osom_cvode_stats(const osom_data *d, long stats[5]);
int  osom_cvode_lu_stats(const osom_data *d, long lu[4]);

/* the fixed-step explicit methods, Euler and RK4 (integrate_fixed.c): as
 * osom_cvode_advance, with the last finite state kept when a step diverges */
int  osom_fixed_advance(osom_data *d, double tout, double *t_fail, char *err);

/* the multirate method (integrate_mri.c): ARKODE MRIStep, the slow states
 * (the vessel's pose, the DP) explicit at the fixed step opts.h_slow,
 * everything else in an adaptive implicit inner ARKStep.  advance
 * integrates from d->t to tout (dense output; restarts at the model's
 * breakpoints); 0, or -1 with err and *t_fail, d->t and d->y the last good
 * time and state.                                                           */
int  osom_mri_advance(osom_data *d, double tout, double *t_fail, char *err);
void osom_mri_free(void *block);
void osom_mri_stats(const osom_data *d, long stats[5]);   /* adds its counts */

#endif
