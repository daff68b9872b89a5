/* sim.h - osom's C API: build a model from nodes and components, create data,
 * evaluate the right-hand side, integrate and record. */
/* Model vs data (as in MuJoCo): osom_model holds the immutable network and
 * parameters, built once; osom_data holds time, state, inputs, scratch and the
 * solver.  Several data may share one model, in several threads.
 * Every function returning int returns 0 on success and -1 on error, with a
 * message in err (at least OSOM_ERRLEN bytes).  Nothing here aborts.        */
#ifndef OSOM_SIM_H
#define OSOM_SIM_H

#include "base/comp.h"

typedef struct osom_model osom_model;
typedef struct osom_data  osom_data;

/* ---- model building ---------------------------------------------------- */

/* Create an empty model with the default fluid. */
osom_model *osom_model_new(void);
/* Free a model (NULL is fine). */
void osom_model_free(osom_model *m);

/* Set a fluid property: rho, nu, p_tank, variable_beta, beta, beta_f,
 * beta_wall, air_ratio, p_min, dp_lam. */
int osom_model_set_fluid(osom_model *m, const char *key, double value, char *err);

/* Add a hydraulic node.  tank = 1: fixed pressure p0 (no state); otherwise a
 * control volume of fixed volume (m^3, > 0) and initial pressure p0 (Pa).
 * Returns the node index or -1. */
int osom_model_add_node(osom_model *m, const char *name, int tank,
                        double volume, double p0, char *err);

/* Add a component of a registered type with its port nodes and links to
 * other components (by index).  Parameters start at their defaults.
 * Returns the component index or -1. */
int osom_model_add_comp(osom_model *m, const char *type, const char *name,
                        const int *ports, int nports, const int *links, int nlinks,
                        char *err);

/* Set one parameter (n = 1 for scalars, n entries for array parameters);
 * checks the name, finiteness and the allowed range. */
int osom_model_set_param(osom_model *m, int comp, const char *pname,
                         const double *vals, int n, char *err);

/* Override one initial state value of a component ("x", "v", ...). */
int osom_model_set_init(osom_model *m, int comp, const char *sname, double v, char *err);

/* Give the model a sea of n components (copied): frequency (rad/s),
 * amplitude (m), phase (rad), direction (rad, going-to, from north to east);
 * depth INFINITY for deep water.  Replaces any earlier sea. */
int osom_model_set_sea(osom_model *m, int n, const double *omega, const double *amp,
                       const double *phase, const double *dir, double depth, char *err);

/* Give the model a BEM vessel database (copied, marine/hydro_db.h), bound to
 * the sea set before it (set the sea first).  Replaces any earlier one.     */
struct osom_hydro_db_s;
int osom_model_set_hydro(osom_model *m, const struct osom_hydro_db_s *db, char *err);

/* Check cross-parameter rules and lay out the state vector. */
int osom_model_finalize(osom_model *m, char *err);

/* ---- introspection ----------------------------------------------------- */

int osom_model_nstate(const osom_model *m);          /* state vector length   */
int osom_model_nsignal(const osom_model *m);         /* recorded signals      */
int osom_model_ninput(const osom_model *m);          /* external inputs       */
/* name and unit of state i / signal i / input i (full dotted names) */
const char *osom_model_state_name(const osom_model *m, int i);
const char *osom_model_state_unit(const osom_model *m, int i);
const char *osom_model_signal_name(const osom_model *m, int i);
const char *osom_model_signal_unit(const osom_model *m, int i);
const char *osom_model_input_name(const osom_model *m, int i);
const char *osom_model_input_unit(const osom_model *m, int i);   /* OSOM_UNIT_LINK resolved */
/* input i's allowed range from its type's table: 1 with lo < hi, or 0 (any finite value) */
int osom_model_input_range(const osom_model *m, int i, double *lo, double *hi);
/* 0 if v is a value input i may take (finite, in its range), else -1 with err set */
int osom_model_input_check(const osom_model *m, int i, double v, char *err);
/* initial state (nstate) and absolute tolerance scale of each state */
void osom_model_initial_state(const osom_model *m, double *y0);
void osom_model_state_scale(const osom_model *m, double *scale);
/* 1 if state i is on the slow time scale (the multirate method's slow part:
 * the vessel's pose and the DP's states, flagged `slow` in their spec), else 0 */
int osom_model_state_slow(const osom_model *m, int i);
/* index of a parameter value inside the model: comp.param (scalars only) */
int osom_model_find_input(const osom_model *m, const char *name);

/* ---- data and evaluation ----------------------------------------------- */

enum { OSOM_BDF = 0, OSOM_ADAMS = 1, OSOM_EULER = 2, OSOM_RK4 = 3, OSOM_MRI = 4 };
/* Newton matrix of CVODE: chosen by size, dense LU with CVODE's own difference
 * quotients, sparse (KLU) with coloured difference quotients over the
 * model's structural pattern, or analytic: assembled by the chain rule from
 * the components' partial derivatives (sparse or dense as 'auto' chooses) */
enum { OSOM_JAC_AUTO = 0, OSOM_JAC_DENSE = 1, OSOM_JAC_SPARSE = 2, OSOM_JAC_ANALYTIC = 3 };
int osom_have_sparse(void);      /* 1 when built with SUNDIALS' KLU solver */

typedef struct {
    int    method;      /* OSOM_BDF (default), OSOM_ADAMS, OSOM_EULER, OSOM_RK4,
                           OSOM_MRI (ARKODE MRIStep multirate)                   */
    double rtol;        /* relative tolerance (CVODE; MRI's inner stepper)       */
    double atol_scale;  /* absolute tolerance = rtol * atol_scale * state scale  */
    double h;           /* fixed step (Euler, RK4); max (inner) step for CVODE
                           and MRI if > 0; 0 or >= OSOM_H_MIN                    */
    long   max_steps;   /* the most steps between two stops of a run (an output
                           row, a frame, an input breakpoint): CVODE's per call,
                           Euler's and RK4's, MRI's slow steps; MRI's inner
                           steps per slow stage                                  */
    double h_slow;      /* MRI: the fixed slow step (s), > 0                     */
    int    jacobian;    /* OSOM_JAC_AUTO (default), _DENSE, _SPARSE, _ANALYTIC  */
    double h_min;       /* the smallest step of CVODE and of MRI's inner stepper
                           (s): a step that must fall below it stops the run
                           (CVODE's hmin); 0 (default): none; not for Euler, RK4 */
} osom_solver_opts;

void osom_solver_defaults(osom_solver_opts *o);

/* The smallest step h and h_slow (s): CVODE's first step, 500 times below the
 * finest fixed step the project uses (5e-7 s); below it a simulated second
 * takes over 1e9 steps, and at t = 1e4 s the time's rounding is 0.2 % of it. */
#define OSOM_H_MIN 1e-9

/* Create data for a finalized model, at t = 0 and the initial state. */
osom_data *osom_data_new(const osom_model *m, char *err);
void osom_data_free(osom_data *d);

double        osom_data_time(const osom_data *d);
const double *osom_data_state(const osom_data *d);
/* Set time and state (restarts the solver). */
void osom_data_set_state(osom_data *d, double t, const double *y);
/* Set external input i. */
void osom_data_set_input(osom_data *d, int i, double v);
/* Change a tunable parameter (osom_param_spec.tunable) of component comp of
 * the model m of d (d's own, built) between steps; the solver restarts at
 * d's (t, y), as after an input jump.  0, or -1 with the message naming the
 * parameter (a fixed one, out of range, refused by the type's check, or m
 * not d's model) and nothing changed.                                      */
int osom_data_tune_param(osom_data *d, osom_model *m, int comp, const char *pname, double v, char *err);
/* (the same value again changes nothing and does not restart)              */
double osom_data_get_input(const osom_data *d, int i);
int  osom_data_set_solver(osom_data *d, const osom_solver_opts *o, char *err);

/* Right-hand side dy = f(t, y); sig (nsignal) may be NULL.  Pure: uses only
 * the model, the inputs and d's scratch. */
void osom_rhs(osom_data *d, double t, const double *y, double *dy, double *sig);

/* Rigid bodies of the model (for animation): how many, their names
 * ("component.body"), and their world poses at (t, y): 12 doubles each, R
 * (body -> {n}, row-major) then the body origin in {n}.  Components without
 * bodies contribute none.                                                   */
int osom_model_nbody(const osom_model *m);
const char *osom_model_body_name(const osom_model *m, int i);
void osom_poses(osom_data *d, double t, const double *y, double *pose);

/* The mesh of body i (an osom_body of base/mesh.h, in body coordinates). */
int osom_model_body_mesh(const osom_model *m, int i, void *body, char *err, size_t n);

/* Polylines to draw (wires): total points, and their positions in {n} at (t, y). */
int osom_model_nline(const osom_model *m);
void osom_lines(osom_data *d, double t, const double *y, double *xyz);

/* The model's sea (NULL: calm water). */
const struct osom_sea_s *osom_model_sea(const osom_model *m);

/* The model of a data block. */
const osom_model *osom_data_model(const osom_data *d);

/* Integrate from the current time to t_end, writing a row of
 * [t, states..., signals...] every dt_out into rec (room for max_rows rows,
 * the first row at the current time).  *nrows receives the rows written,
 * also on failure.  Returns 0, or -1 with err and *t_fail set.            */
int osom_run(osom_data *d, double t_end, double dt_out, double *rec, long max_rows,
             long *nrows, double *t_fail, char *err);

/* The same, calling frame(ctx, d, t, y, err) at t0, t0 + dt_frame, ... up to
 * t_end (for animation).  With CVODE the frames come from its dense output
 * and do not change the solver's steps, so the records are identical to a
 * run without frames; with Euler and RK4 a frame time ends a (shorter) step.
 * A frame returning nonzero stops the run (*frame_failed = 1, the rows so
 * far kept).  frame may be NULL.                                            */
typedef int (*osom_frame_fn)(void *ctx, osom_data *d, double t, const double *y, char *err);
int osom_run_frames(osom_data *d, double t_end, double dt_out, double *rec, long max_rows,
                    long *nrows, double *t_fail, char *err, double dt_frame, osom_frame_fn frame,
                    void *ctx, int *frame_failed);

/* A poll for long runs: the solvers call poll(ctx) from inside their steps,
 * at most every 2 ms of wall time (the clock is read every 16 evaluations of
 * the right-hand side); a nonzero return stops the run after the step under
 * way (or at once if that takes over 1024 evaluations or 0.1 s): osom_run
 * returns -1 ("interrupted"), d's time and state are the last completed
 * step's, the rows so far are kept, and a following run continues from
 * there.  A poll that takes long (it waits for a lock) is made rarer: the
 * next comes after 10 times its duration, at most 50 ms.  NULL: none.     */
typedef int (*osom_poll_fn)(void *ctx);
void osom_data_set_poll(osom_data *d, osom_poll_fn poll, void *ctx);

/* Number of rows osom_run will write for (t_end, dt_out). */
long osom_run_rows(const osom_data *d, double t_end, double dt_out);

/* Solver statistics since the data was created: steps, rhs calls, Jacobian
 * evaluations, error test failures, nonlinear failures. */
void osom_data_stats(const osom_data *d, long stats[5]);
/* the current CVODES solver's sparse LU (splu.c): entries of the Newton
 * matrix and of its factors, factorisations, of which dense after a pivot
 * failed its test.  0, or -1 when that solver is not in use.               */
int osom_data_lu_stats(const osom_data *d, long lu[4]);

#endif
