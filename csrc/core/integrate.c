/* integrate.c - the data and the run: osom_data's life, inputs and solver
 * settings, the solver statistics, and the recording run loop, which
 * dispatches each stretch to its integrator (integrate_cvode.c: CVODES BDF
 * and Adams; integrate_mri.c: ARKODE MRIStep; integrate_fixed.c: Euler and
 * RK4) and calls the frames at their times from the solver's dense output. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"
#include "sim_internal.h"

void osom_solver_defaults(osom_solver_opts *o)
{
    o->method = OSOM_BDF;
    o->rtol = 1e-6;
    o->atol_scale = 1.0;
    o->h = 0.0;
    o->max_steps = 500000;
    o->jacobian = OSOM_JAC_AUTO;
    o->h_slow = 0.01;
    o->h_min = 0.0;
}

osom_data *osom_data_new(const osom_model *m, char *err)
{
    if (!m->finalized) {
        if (err) snprintf(err, OSOM_ERRLEN, "model is not finalized");
        return NULL;
    }
    osom_data *d = calloc(1, sizeof *d);
    if (!d) goto oom;
    d->m = m;
    size_t ns = (size_t)m->nstate + 1, nn = (size_t)m->nnode + 1;
    d->y = calloc(ns, sizeof(double));
    d->u = calloc((size_t)m->ninput + 1, sizeof(double));
    d->pn = calloc(nn, sizeof(double)); d->qn = calloc(nn, sizeof(double));
    d->vn = calloc(nn, sizeof(double)); d->dvn = calloc(nn, sizeof(double));
    d->cn = calloc(nn, sizeof(double));
    d->out = calloc((size_t)m->nout + 1, sizeof(double));
    d->in = calloc((size_t)m->nin + 1, sizeof(double));
    int maxnx = 1;
    for (int c = 0; c < m->ncomp; c++)
        if (m->comp[c].type->nx > maxnx) maxnx = m->comp[c].type->nx;
    d->dx_scratch = calloc((size_t)maxnx, sizeof(double));
    d->k1 = calloc(ns, sizeof(double)); d->k2 = calloc(ns, sizeof(double));
    d->k3 = calloc(ns, sizeof(double)); d->k4 = calloc(ns, sizeof(double));
    d->ytmp = calloc(ns, sizeof(double));
    d->yprev = calloc(ns, sizeof(double));
    d->work = calloc((size_t)m->nwork + 1, sizeof(double));
    if (!d->work || !d->yprev || !d->y || !d->u || !d->pn || !d->qn || !d->vn || !d->dvn || !d->cn || !d->out ||
        !d->in || !d->dx_scratch || !d->k1 || !d->k2 || !d->k3 || !d->k4 || !d->ytmp) {
        osom_data_free(d);
        goto oom;
    }
    memcpy(d->y, m->y0, (size_t)m->nstate * sizeof(double));
    d->t = 0.0;
    osom_solver_defaults(&d->opts);
    d->need_init = 1;
    d->jac_bad_row = d->jac_bad_comp = d->jac_level_comp = -1;
    osom_watch_reset(d);
    return d;
oom:
    if (err) snprintf(err, OSOM_ERRLEN, "out of memory creating simulator data");
    return NULL;
}

void osom_data_free(osom_data *d)
{
    if (!d) return;
    osom_cvode_free(d->solver);
    osom_mri_free(d->mri);
    free(d->y); free(d->u); free(d->pn); free(d->qn); free(d->vn); free(d->dvn); free(d->cn);
    free(d->out); free(d->in); free(d->dx_scratch);
    free(d->k1); free(d->k2); free(d->k3); free(d->k4); free(d->ytmp); free(d->yprev); free(d->work);
    osom_jac_free(d);
    free(d);
}

double osom_data_time(const osom_data *d) { return d->t; }
const double *osom_data_state(const osom_data *d) { return d->y; }

void osom_data_set_state(osom_data *d, double t, const double *y)
{
    d->t = t;
    memcpy(d->y, y, (size_t)d->m->nstate * sizeof(double));
    d->need_init = 1;
}

void osom_data_set_input(osom_data *d, int i, double v)
{
    if (d->u[i] != v) d->need_init = 1;   /* an input jump restarts the solver */
    d->u[i] = v;
}

double osom_data_get_input(const osom_data *d, int i) { return d->u[i]; }

int osom_data_tune_param(osom_data *d, osom_model *m, int comp, const char *pname, double v, char *err)
{
    if (m != d->m) return osom_model_fail(err, "the model given for %s is not the data's%s", pname, "");
    int rc = osom_model_tune_param(m, comp, pname, v, err);
    if (rc < 0) return -1;
    if (rc) d->need_init = 1;             /* the right-hand side changed: restart there */
    return 0;
}

/* keep the counters of the solver blocks that are about to be freed */
static void bank_stats(osom_data *d)
{
    long s[5];
    for (int i = 0; i < 5; i++) s[i] = 0;
    osom_data_stats(d, s);
    for (int i = 0; i < 5; i++) d->stats[i] = s[i];
}

int osom_data_set_solver(osom_data *d, const osom_solver_opts *o, char *err)
{
    if (o->method < OSOM_BDF || o->method > OSOM_MRI) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.method %d unknown", o->method);
        return -1;
    }
    if (!(o->rtol > 0 && o->rtol < 1)) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.rtol = %g is out of range: allowed (0, 1)", o->rtol);
        return -1;
    }
    if (!(o->atol_scale > 0 && isfinite(o->atol_scale))) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.atol_scale = %g is out of range: allowed (0, inf)", o->atol_scale);
        return -1;
    }
    int fixed = o->method == OSOM_EULER || o->method == OSOM_RK4;
    if (!(o->h == 0 && !fixed) && !(o->h >= OSOM_H_MIN && isfinite(o->h))) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.h = %g s is out of range: allowed [%g, inf) s%s (a smaller step "
                          "needs over 1e9 steps a simulated second and is lost in the time's rounding)", o->h,
                          OSOM_H_MIN, fixed ? " for a fixed-step method" : ", or 0 for no maximum step");
        return -1;
    }
    if (!(o->h_min >= 0 && isfinite(o->h_min)) || (fixed && o->h_min > 0) || (o->h > 0 && o->h_min > o->h)) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.h_min = %g s is out of range: allowed %s", o->h_min,
                          fixed ? "0 for a fixed-step method (its steps are solver.h)"
                                : o->h > 0 ? "[0, solver.h] s (solver.h is the largest step)" : "[0, inf) s");
        return -1;
    }
    if (o->max_steps < 1) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.max_steps = %ld is out of range: allowed >= 1", o->max_steps);
        return -1;
    }
    if (o->jacobian < OSOM_JAC_AUTO || o->jacobian > OSOM_JAC_ANALYTIC) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.jacobian %d unknown: allowed auto, dense, sparse, analytic", o->jacobian);
        return -1;
    }
    if (o->jacobian == OSOM_JAC_SPARSE && !osom_have_sparse()) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.jacobian = 'sparse' needs SUNDIALS' KLU solver, which this build "
                                            "does not have (install libsuitesparse-dev and rebuild)");
        return -1;
    }
    if (!(o->h_slow >= OSOM_H_MIN && isfinite(o->h_slow))) {
        if (err) snprintf(err, OSOM_ERRLEN, "solver.h_slow = %g s is out of range: allowed [%g, inf) s (the multirate "
                          "slow step)", o->h_slow, OSOM_H_MIN);
        return -1;
    }
    d->opts = *o;
    if (d->solver || d->mri) bank_stats(d);   /* keep the counts of the old solver */
    osom_cvode_free(d->solver);
    d->solver = NULL;
    osom_mri_free(d->mri);
    d->mri = NULL;
    d->need_init = 1;
    return 0;
}

void osom_data_stats(const osom_data *d, long stats[5])
{
    for (int i = 0; i < 5; i++) stats[i] = d->stats[i];
    osom_cvode_stats(d, stats);
    osom_mri_stats(d, stats);
}

int osom_data_lu_stats(const osom_data *d, long lu[4]) { return osom_cvode_lu_stats(d, lu); }

/* ---- recording run ------------------------------------------------------ */

long osom_run_rows(const osom_data *d, double t_end, double dt_out)
{
    if (!(t_end >= d->t) || !(dt_out > 0)) return -1;
    double span = t_end - d->t;
    double r = floor(span / dt_out * (1.0 + 1e-12) + 1e-9);
    if (!(r < 1e15)) return -1;                 /* far too many rows (and no UB cast) */
    long n = (long)r;
    double last = d->t + n * dt_out;
    if (t_end - last > 1e-9 * dt_out) n += 1;   /* a short last interval */
    return n + 1;
}

/* the row at d->t: time, states, signals; 0, or -1 with err naming the first
 * value that is not finite (a state or signal the model cannot give there: the
 * run stops, so that NaN or inf is never returned as if it were a result) */
static int write_row(osom_data *d, double *row, char *err)
{
    const osom_model *m = d->m;
    int ns = m->nstate, w = 1 + m->nstate + m->nsignal;
    row[0] = d->t;
    memcpy(row + 1, d->y, (size_t)ns * sizeof(double));
    osom_rhs(d, d->t, d->y, NULL, row + 1 + ns);
    for (int i = 1; i < w; i++) {
        if (isfinite(row[i])) continue;
        if (err) {
            const char *name = i <= ns ? m->state_name[i - 1] : m->signal_name[i - 1 - ns];
            snprintf(err, OSOM_ERRLEN, "%s = %g at t = %.9g s is not a finite number: a parameter or state of its "
                     "component outside the range its model can compute (a value so small or so large that the "
                     "arithmetic overflows); the run stops there, with the rows computed so far (this one "
                     "included) and the Simulator at that time and state", name, isnan(row[i]) ? NAN : row[i], d->t);
        }
        return -1;
    }
    return 0;
}

int osom_run(osom_data *d, double t_end, double dt_out, double *rec, long max_rows,
             long *nrows, double *t_fail, char *err)
{
    return osom_run_frames(d, t_end, dt_out, rec, max_rows, nrows, t_fail, err, 0.0, NULL, NULL, NULL);
}

/* advance to t (CVODE: its dense output, the steps are not changed) */
static int advance_to(osom_data *d, double t, double *t_fail, char *err)
{
    int rc = (d->opts.method == OSOM_EULER || d->opts.method == OSOM_RK4)
                 ? osom_fixed_advance(d, t, t_fail, err)
             : d->opts.method == OSOM_MRI ? osom_mri_advance(d, t, t_fail, err)
                 : osom_cvode_advance(d, t, t_fail, err);
    if (rc == 0) d->t = t;
    return rc;
}

int osom_run_frames(osom_data *d, double t_end, double dt_out, double *rec, long max_rows,
                    long *nrows, double *t_fail, char *err, double dt_frame, osom_frame_fn frame,
                    void *ctx, int *frame_failed)
{
    *nrows = 0;
    *t_fail = d->t;
    if (frame_failed) *frame_failed = 0;
    if (!isfinite(t_end) || t_end < d->t) {
        if (err) snprintf(err, OSOM_ERRLEN, "t_end = %g is out of range: allowed [t = %g, inf) s", t_end, d->t);
        return -1;
    }
    if (!(dt_out > 0) || !isfinite(dt_out)) {
        if (err) snprintf(err, OSOM_ERRLEN, "dt_out = %g is out of range: allowed (0, inf) s", dt_out);
        return -1;
    }
    if (frame && (!(dt_frame > 0) || !isfinite(dt_frame))) {
        if (err) snprintf(err, OSOM_ERRLEN, "the frame interval %g s is out of range: allowed (0, inf) s", dt_frame);
        return -1;
    }
    long n = osom_run_rows(d, t_end, dt_out);
    if (n > max_rows) {
        if (err) snprintf(err, OSOM_ERRLEN, "record buffer holds %ld rows, the run needs %ld", max_rows, n);
        return -1;
    }
    long w = 1 + d->m->nstate + d->m->nsignal;
    double t0 = d->t;
    osom_watch_reset(d);
    *nrows = 1;
    if (rec && write_row(d, rec, err)) return -1;
    int lk = osom_limit_find(d->m, d->y);
    if (lk >= 0) {                       /* a run may not start outside a state's range */
        osom_limit_explain(d->m, lk, d->t, d->y[d->m->lim_state[lk]], err);
        return -1;
    }
    /* frames at t0 + j dt_frame up to t_end, from the solver's dense output */
    long j = 0;
    double feps = frame ? 1e-9 * dt_frame : 0.0;
#define FRAME_AT(tf) do { \
        if (frame(ctx, d, (tf), d->y, err)) { if (frame_failed) *frame_failed = 1; *t_fail = d->t; return -1; } \
        j++; } while (0)
    if (frame) FRAME_AT(t0);
    for (long k = 1; k < n; k++) {
        double tout = (k == n - 1) ? t_end : t0 + k * dt_out;
        /* an output within rounding of a breakpoint is taken at it, so the solver
         * restarts at the same place whatever dt_out is */
        for (int i = 0; i < d->m->nbreak; i++)
            if (fabs(tout - d->m->breaks[i]) <= 1e-9 * dt_out) { tout = d->m->breaks[i]; break; }
        while (frame && t0 + j * dt_frame < tout - feps) {
            double tf = t0 + j * dt_frame;
            if (advance_to(d, tf, t_fail, err)) return -1;
            FRAME_AT(tf);
        }
        if (advance_to(d, tout, t_fail, err)) return -1;
        *nrows = k + 1;
        if (rec && write_row(d, rec + k * w, err)) { *t_fail = d->t; return -1; }
        if (frame && fabs(t0 + j * dt_frame - tout) <= feps) FRAME_AT(tout);
    }
#undef FRAME_AT
    return 0;
}
