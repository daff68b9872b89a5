/* integrate_cvode.c - SUNDIALS CVODES (BDF, Adams) for integrate.c's run: the
 * solver block (vectors with osom's compiled kernels, the dense or sparse
 * Newton matrix: CVODE's quotients, coloured quotients over the pattern, or
 * the assembled Jacobian), its restarts at breakpoints and its messages. */
/* The bookkeeping integrals (volumes passed, compression volumes) are CVODES
 * quadratures, integrated on the steps of the dynamic states but outside the
 * Newton system and the error test (their integrands are smooth functions of
 * those states), so the implicit system holds only what the dynamics need.
 * Compatible with SUNDIALS 6.x and 7.x.                                     */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sundials/sundials_types.h>
#ifdef OSOM_HAVE_KLU
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunlinsol/sunlinsol_klu.h>
#endif
#include <float.h>

#include "sim.h"
#include "sim_internal.h"
#include "sunfast.h"

/* smallest system that the automatic choice gives to the sparse solver */
#ifndef OSOM_SPARSE_MIN
#define OSOM_SPARSE_MIN 40
#endif

typedef struct {
    SUNContext      ctx;
    void           *mem;
    N_Vector        y, atol;     /* dynamic states                          */
    N_Vector        yq, atolq;   /* quadratures (NULL when there are none)  */
    SUNMatrix       A;
    SUNLinearSolver LS;
    int             method;      /* method the memory was made for          */
    int             rhs_fail;    /* a non-finite derivative was seen        */
    int             sparse;      /* sparse matrix, coloured quotients; splu or KLU */
    long            jac_rhs;     /* right-hand sides spent on the Jacobian  */
    double          t_init;      /* time of the last (re)start              */
    double         *inc;         /* per-column increments and saved y (2n)  */
} cvode_block;

int osom_have_sparse(void)
{
#ifdef OSOM_HAVE_KLU
    return 1;
#else
    return 0;
#endif
}

void osom_cvode_free(void *block)
{
    cvode_block *b = block;
    if (!b) return;
    if (b->mem) CVodeFree(&b->mem);
    if (b->LS) SUNLinSolFree(b->LS);
    if (b->A) SUNMatDestroy(b->A);
    if (b->y) N_VDestroy(b->y);
    if (b->atol) N_VDestroy(b->atol);
    if (b->yq) N_VDestroy(b->yq);
    if (b->atolq) N_VDestroy(b->atolq);
    if (b->ctx) SUNContext_Free(&b->ctx);
    free(b->inc);
    free(b);
}

void osom_cvode_stats(const osom_data *d, long stats[5])
{
    const cvode_block *b = d->solver;
    if (b && b->mem) {
        long v;
        if (CVodeGetNumSteps(b->mem, &v) == 0) stats[0] += v;
        if (CVodeGetNumRhsEvals(b->mem, &v) == 0) stats[1] += v;
        if (CVodeGetNumLinRhsEvals(b->mem, &v) == 0) stats[1] += v;      /* DQ Jacobian */
        stats[1] += b->jac_rhs;                                             /* coloured DQ */
        if (b->yq && CVodeGetQuadNumRhsEvals(b->mem, &v) == 0) stats[1] += v;
        if (CVodeGetNumJacEvals(b->mem, &v) == 0) stats[2] += v;
        if (CVodeGetNumErrTestFails(b->mem, &v) == 0) stats[3] += v;
        if (CVodeGetNumNonlinSolvConvFails(b->mem, &v) == 0) stats[4] += v;
    }
}

int osom_cvode_lu_stats(const osom_data *d, long lu[4])
{
#ifdef OSOM_HAVE_KLU
    const cvode_block *b = d->solver;
    osom_splu_info info;
    if (b && b->sparse && b->LS && osom_splu_solver_info(b->LS, &info) == 0) {
        lu[0] = info.nnz_a; lu[1] = info.nnz_lu; lu[2] = info.factors; lu[3] = info.dense;
        return 0;
    }
#endif
    (void)d;
    lu[0] = lu[1] = lu[2] = lu[3] = 0;
    return -1;
}

/* ---- CVODE -------------------------------------------------------------- */

/* full state from the solver's dynamic part; quadrature entries are taken
 * from d->y (no derivative depends on them) */
static double *full_state(osom_data *d, N_Vector y)
{
    const osom_model *m = d->m;
    const double *v = N_VGetArrayPointer(y);
    double *full = d->ytmp;
    memcpy(full, d->y, (size_t)m->nstate * sizeof(double));
    for (int i = 0; i < m->ndyn; i++) full[m->dyn_idx[i]] = v[i];
    return full;
}

static int finite_or_flag(osom_data *d, const double *v, int n)
{
    if (osom_finite(v, n)) return 0;
    ((cvode_block *)d->solver)->rhs_fail = 1;
    return 1;                                /* recoverable: CVODES cuts the step */
}

/* the full right-hand side at the solver's y, gathered at n indices into out */
static int rhs_gather(osom_data *d, sunrealtype t, N_Vector y, N_Vector out, const int *idx, int n)
{
    osom_rhs(d, t, full_state(d, y), d->k1, NULL);
    double *v = N_VGetArrayPointer(out);
    for (int i = 0; i < n; i++) v[i] = d->k1[idx[i]];
    return finite_or_flag(d, v, n);
}

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud)
{
    osom_data *d = ud;
    /* unrecoverable: CVODE keeps its last step */
    if (--d->watch_left <= 0 &&
        osom_watch_solver(d, ((cvode_block *)d->solver)->mem, CVodeGetNumSteps, CVodeGetCurrentTime, CVodeSetMaxNumSteps))
        return -1;
    /* the range-limited states (two compares for the vessel): evaluated past its
     * range, CVODE ends the step under way and osom_cvode_advance checks the
     * state it accepted (CVODE has no per-step hook; its root finding costs
     * an interpolation of every state a step, ~600 instructions here)       */
    if (d->m->nlim && osom_limit_find_dyn(d->m, N_VGetArrayPointer(y)) >= 0 && !d->stop) {
        d->stop = OSOM_STOP_LIMIT;
        CVodeSetMaxNumSteps(((cvode_block *)d->solver)->mem, 1);
    }
    return rhs_gather(d, t, y, ydot, d->m->dyn_idx, d->m->ndyn);
}

/* the quadratures: osom_rhs_quad leaves out the components that cannot touch
 * them (no quadrature state, no port), such as the vessel and its waves */
static int cv_rhsq(sunrealtype t, N_Vector y, N_Vector yqdot, void *ud)
{
    osom_data *d = ud;
    osom_rhs_quad(d, t, full_state(d, y), d->k1);
    double *v = N_VGetArrayPointer(yqdot);
    for (int i = 0; i < d->m->nquad; i++) v[i] = d->k1[d->m->quad_idx[i]];
    return finite_or_flag(d, v, d->m->nquad);
}

/* copy between d->y and the solver vectors */
static void to_solver(osom_data *d, cvode_block *b)
{
    const osom_model *m = d->m;
    double *v = N_VGetArrayPointer(b->y);
    for (int i = 0; i < m->ndyn; i++) v[i] = d->y[m->dyn_idx[i]];
    if (b->yq) {
        double *q = N_VGetArrayPointer(b->yq);
        for (int i = 0; i < m->nquad; i++) q[i] = d->y[m->quad_idx[i]];
    }
}

static void from_solver(osom_data *d, cvode_block *b)
{
    const osom_model *m = d->m;
    const double *v = N_VGetArrayPointer(b->y);
    for (int i = 0; i < m->ndyn; i++) d->y[m->dyn_idx[i]] = v[i];
    if (b->yq) {
        const double *q = N_VGetArrayPointer(b->yq);
        for (int i = 0; i < m->nquad; i++) d->y[m->quad_idx[i]] = q[i];
    }
}


#if SUNDIALS_VERSION_MAJOR < 7
static void cv_silent(int code, const char *mod, const char *fn, char *msg, void *ud)
{
    (void)code; (void)mod; (void)fn; (void)msg; (void)ud;
}
#endif

#ifdef OSOM_HAVE_KLU
/* Difference-quotient increments of the sparse Jacobian: CVODE's rule
 * (cvLsDenseDQJac), max(sqrt(eps) |y_j|, min_inc / w_j) (with h from
 * CVodeGetCurrentStep, the step to be attempted), and a floor of
 * sqrt(eps) times the state's typical magnitude.  Without it a state resting
 * near zero gets an increment far below what its equation's rounding
 * resolves: at rtol 1e-9 the relief disc on its seat (v ~ 0, forces ~ 1e5 N)
 * got ~1e-15 m/s, its Jacobian column was rounding noise, and the crane
 * operation took every other step as a Newton failure (33375 steps for 4.5 s,
 * 5356 with the floor).  The dense solver keeps CVODE's own quotients.     */
/* the model's structural pattern as the indices of the CSC matrix J (which
 * SUNMatZero clears), and J's values in that order */
static double *pattern_values(const osom_model *m, SUNMatrix J)
{
    sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
    for (int j = 0; j <= m->ndyn; j++) cp[j] = m->jac_colptr[j];
    for (int k = 0; k < m->jac_nnz; k++) ri[k] = m->jac_rowind[k];
    return SUNSparseMatrix_Data(J);
}

static int dq_prepare(osom_data *d, N_Vector fy, N_Vector w, double *min_inc)
{
    cvode_block *b = d->solver;
    if (CVodeGetErrWeights(b->mem, w) != CV_SUCCESS) return -1;
    sunrealtype h = 0;
    CVodeGetCurrentStep(b->mem, &h);
    *min_inc = osom_dq_min_inc(h, d->m->ndyn, N_VWrmsNorm(fy, w));
    return 0;
}

/* The Jacobian over the model's structural pattern, one right-hand side per
 * colour: the columns of a colour share no row, so perturbing them together
 * separates exactly. */
static int cv_jac_sparse(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud,
                         N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    (void)tmp3;
    osom_data *d = ud;
    cvode_block *b = d->solver;
    const osom_model *m = d->m;
    int n = m->ndyn;
    double *val = pattern_values(m, J);
    double min_inc;
    if (dq_prepare(d, fy, tmp1, &min_inc)) return -1;
    double *yv = N_VGetArrayPointer(y), *fv = N_VGetArrayPointer(fy), *fp = N_VGetArrayPointer(tmp2);
    const double *ew = N_VGetArrayPointer(tmp1);
    for (int c = 0; c < m->jac_ncolor; c++) {
        const int *cols = m->jac_color_cols + m->jac_color_start[c];
        int nc = m->jac_color_start[c + 1] - m->jac_color_start[c];
        for (int a = 0; a < nc; a++) {
            int j = cols[a];
            double yj = yv[j];
            yv[j] = yj + osom_dq_inc(yj, m->state_scale[m->dyn_idx[j]], min_inc, ew[j]);
            b->inc[j] = yv[j] - yj;                     /* the increment actually made */
            b->inc[n + j] = yj;
        }
        int rc = cv_rhs(t, y, tmp2, d);
        b->jac_rhs++;
        for (int a = 0; a < nc; a++) yv[cols[a]] = b->inc[n + cols[a]];
        if (rc) return rc;
        for (int a = 0; a < nc; a++) {
            int j = cols[a];
            double r = 1.0 / b->inc[j];
            for (int k = m->jac_colptr[j]; k < m->jac_colptr[j + 1]; k++)
                val[k] = (fp[m->jac_rowind[k]] - fv[m->jac_rowind[k]]) * r;
        }
    }
    return 0;
}
#endif

/* The assembled Jacobian (osom_jacobian): one right-hand side and the
 * components' local derivatives instead of a difference quotient per colour */
static int analytic_rc(osom_data *d, int rc)
{
    cvode_block *b = d->solver;
    b->jac_rhs++;
    if (rc > 0) b->rhs_fail = 1;         /* recoverable: CVODES cuts the step */
    return rc;
}

static int cv_jac_analytic_dense(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud,
                                 N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    (void)fy; (void)tmp1; (void)tmp2; (void)tmp3;
    osom_data *d = ud;
    return analytic_rc(d, osom_jacobian(d, t, full_state(d, y), 0, SM_DATA_D(J), 0, NULL));
}

#ifdef OSOM_HAVE_KLU
static int cv_jac_analytic_sparse(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud,
                                  N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    (void)fy; (void)tmp1; (void)tmp2; (void)tmp3;
    osom_data *d = ud;
    return analytic_rc(d, osom_jacobian(d, t, full_state(d, y), 0, NULL, 0, pattern_values(d->m, J)));
}
#endif

/* keep the counters of the solver memory that CVodeReInit will zero */
static void bank_stats(osom_data *d)
{
    long s[5];
    for (int i = 0; i < 5; i++) s[i] = 0;
    osom_cvode_stats(d, s);
    for (int i = 0; i < 5; i++) d->stats[i] += s[i];
}

static int cvode_start(osom_data *d, char *err)
{
    cvode_block *b = d->solver;
    const osom_model *m = d->m;
    int n = m->ndyn, nq = m->nquad;
    if (b && b->mem && b->method == d->opts.method) {
        bank_stats(d);                   /* CVodeReInit zeroes the counters */
        b->jac_rhs = 0;                  /* banked with them */
        to_solver(d, b);
        if (CVodeReInit(b->mem, d->t, b->y) != CV_SUCCESS) goto fail;
        if (b->yq && CVodeQuadReInit(b->mem, b->yq) != CV_SUCCESS) goto fail;
        b->rhs_fail = 0;
        b->t_init = d->t;
        d->need_init = 0;
        return 0;
    }
    if (b) { bank_stats(d); osom_cvode_free(b); d->solver = NULL; }
    b = calloc(1, sizeof *b);
    if (!b) goto oom;
    d->solver = b;
    b->method = d->opts.method;
    b->t_init = d->t;
    if (SUNContext_Create(OSOM_COMM_NULL, &b->ctx)) goto fail;
#if SUNDIALS_VERSION_MAJOR >= 7
    SUNContext_ClearErrHandlers(b->ctx);
#endif
    b->y = N_VNew_Serial(n, b->ctx);
    b->atol = N_VNew_Serial(n, b->ctx);
    if (!b->y || !b->atol) goto oom;
    osom_fast_vector_ops(b->y);                  /* CVODE's own vectors are clones of y */
    osom_fast_vector_ops(b->atol);
    double tolf = d->opts.rtol * d->opts.atol_scale;
    double *at = N_VGetArrayPointer(b->atol);
    for (int i = 0; i < n; i++) at[i] = tolf * m->state_scale[m->dyn_idx[i]];
    if (nq > 0) {
        b->yq = N_VNew_Serial(nq, b->ctx);
        b->atolq = N_VNew_Serial(nq, b->ctx);
        if (!b->yq || !b->atolq) goto oom;
        osom_fast_vector_ops(b->yq);
        osom_fast_vector_ops(b->atolq);
        double *aq = N_VGetArrayPointer(b->atolq);
        for (int i = 0; i < nq; i++) aq[i] = tolf * m->state_scale[m->quad_idx[i]];
    }
    to_solver(d, b);
    b->mem = CVodeCreate(d->opts.method == OSOM_ADAMS ? CV_ADAMS : CV_BDF, b->ctx);
    if (!b->mem) goto oom;
#if SUNDIALS_VERSION_MAJOR < 7
    CVodeSetErrHandlerFn(b->mem, cv_silent, NULL);
#else
    /* 7.x sends CV_WARNING ("t + h = t") to the SUNLogger, which prints
     * warnings to stdout by default, not to the error handlers cleared above */
    CVodeSetMaxHnilWarns(b->mem, -1);
#endif
    if (CVodeInit(b->mem, cv_rhs, d->t, b->y) != CV_SUCCESS) goto fail;
    if (CVodeSetUserData(b->mem, d) != CV_SUCCESS) goto fail;
    if (CVodeSVtolerances(b->mem, d->opts.rtol, b->atol) != CV_SUCCESS) goto fail;
    if (nq > 0) {
        if (CVodeQuadInit(b->mem, cv_rhsq, b->yq) != CV_SUCCESS) goto fail;
        if (CVodeQuadSVtolerances(b->mem, d->opts.rtol, b->atolq) != CV_SUCCESS) goto fail;
        if (CVodeSetQuadErrCon(b->mem, SUNFALSE) != CV_SUCCESS) goto fail;
    }
    if (CVodeSetMaxNumSteps(b->mem, d->opts.max_steps) != CV_SUCCESS) goto fail;
    if (d->opts.h > 0 && CVodeSetMaxStep(b->mem, d->opts.h) != CV_SUCCESS) goto fail;
    if (d->opts.h_min > 0 && CVodeSetMinStep(b->mem, d->opts.h_min) != CV_SUCCESS) goto fail;
    /* a fixed first step: CVODES would otherwise size it from the first output
     * time, and the results would depend on dt_out */
    if (CVodeSetInitStep(b->mem, 1e-9) != CV_SUCCESS) goto fail;
    /* up to 20 error test failures in one step (CVODES: 7).  A bumper's
     * damping engages with a jump in force at contact (osom_end_stop), and
     * the step across it can need more: the crane operation with Coulomb
     * friction in the actuators failed at a compensator disc's landing on
     * its seat (h = 1.3e-7 s after 7 failures) and passes with 20.          */
    if (CVodeSetMaxErrTestFails(b->mem, 20) != CV_SUCCESS) goto fail;
    /* 'auto' with a radiation memory: the analytic assembly.  The memory's nr
     * columns all reach the vessel's accelerations (mu = rad_C x_r), so a
     * difference quotient needs a colour, a right-hand side, for each of them
     * (the bem crane operation: 121 per Jacobian); the memory's partials are
     * closed-form (radiation_type.c).  Models without one: unchanged.       */
    int analytic = d->opts.jacobian == OSOM_JAC_ANALYTIC ||
                   (d->opts.jacobian == OSOM_JAC_AUTO && m->hydro && m->hydro->nr > 0);
    if (analytic && osom_jac_prepare(d)) goto oom;
    b->sparse = d->opts.jacobian == OSOM_JAC_SPARSE ||
                ((d->opts.jacobian == OSOM_JAC_AUTO || analytic) && osom_have_sparse() && n >= OSOM_SPARSE_MIN &&
                 m->jac_nnz <= 0.5 * (double)n * n);
#ifdef OSOM_HAVE_KLU
    if (b->sparse) {
        b->inc = calloc(2 * (size_t)n, sizeof(double));
        if (!b->inc) goto oom;
        b->A = SUNSparseMatrix(n, n, m->jac_nnz, CSC_MAT, b->ctx);
        if (!b->A) goto oom;
        osom_fast_matrix_ops(b->A);              /* and CVODE's saved Jacobian a clone of A */
        /* up to OSOM_SPLU_MAX states, splu.c's fixed-pattern LU; above, KLU */
        b->LS = n <= OSOM_SPLU_MAX ? osom_splu_solver(b->ctx) : SUNLinSol_KLU(b->y, b->A, b->ctx);
        if (!b->LS) goto oom;
        if (CVodeSetLinearSolver(b->mem, b->LS, b->A) != CV_SUCCESS) goto fail;
        if (CVodeSetJacFn(b->mem, analytic ? cv_jac_analytic_sparse : cv_jac_sparse) != CV_SUCCESS) goto fail;
        /* KLU with AMD fill-reducing ordering: about 8 % less per step than its
         * default COLAMD on the crane operation (37.7 against 41.5 us in waves) */
        if (n > OSOM_SPLU_MAX && SUNLinSol_KLUSetOrdering(b->LS, 0) != 0) goto fail;
    } else
#endif
    {
        b->sparse = 0;
        b->A = SUNDenseMatrix(n, n, b->ctx);
        if (!b->A) goto oom;
        osom_fast_matrix_ops(b->A);
        b->LS = SUNLinSol_Dense(b->y, b->A, b->ctx);
        if (!b->LS) goto oom;
        osom_fast_dense_solver(b->LS);
        if (CVodeSetLinearSolver(b->mem, b->LS, b->A) != CV_SUCCESS) goto fail;
        if (analytic && CVodeSetJacFn(b->mem, cv_jac_analytic_dense) != CV_SUCCESS) goto fail;
    }
    d->need_init = 0;
    return 0;
oom:
    if (err) snprintf(err, OSOM_ERRLEN, "out of memory creating the CVODES solver");
    goto drop;
fail:
    if (err) snprintf(err, OSOM_ERRLEN, "could not set up CVODES");
drop:
    /* a half-built solver is not reused: the next start builds a new one
     * (its counts were banked before a restart, a new one has none) */
    osom_cvode_free(d->solver);
    d->solver = NULL;
    d->need_init = 1;
    return -1;
}

/* why CVODE stopped (flag < 0), with what it knows: step size, failure
 * counts, the states with the largest weighted local errors */
static void cv_explain(osom_data *d, cvode_block *b, int flag, double tret, double t_from, double target, char *err)
{
    if (!err) return;
    if (d->stop == OSOM_STOP_POLL) {
        snprintf(err, OSOM_ERRLEN, "interrupted at t = %.9g s (the last completed step)", tret);
        return;
    }
    const osom_model *m = d->m;
    sunrealtype h = 0, hlast = 0;
    long nst = 0, netf = 0, ncf = 0;
    CVodeGetCurrentStep(b->mem, &h);
    CVodeGetLastStep(b->mem, &hlast);
    CVodeGetNumSteps(b->mem, &nst);
    CVodeGetNumErrTestFails(b->mem, &netf);
    CVodeGetNumNonlinSolvConvFails(b->mem, &ncf);
    char worst[200] = "?";
    N_Vector ele = N_VClone(b->y), ew = N_VClone(b->y);
    if (ele && ew && CVodeGetEstLocalErrors(b->mem, ele) == CV_SUCCESS && CVodeGetErrWeights(b->mem, ew) == CV_SUCCESS)
        osom_worst_states(m, N_VGetArrayPointer(ele), N_VGetArrayPointer(ew), m->dyn_idx, m->ndyn, worst, sizeof worst);
    if (ele) N_VDestroy(ele);
    if (ew) N_VDestroy(ew);
    char facts[360];
    snprintf(facts, sizeof facts, "step size h = %.3g s (last completed %.3g s); %ld error-test and %ld Newton failures "
             "in %ld steps since the solver's start at t = %.9g s; largest weighted local errors (above 1 fails the "
             "test): %s", (double)h, (double)hlast, netf, ncf, nst, b->t_init, worst);
    const char *cause = osom_stall_cause(b->rhs_fail, tret, h, nst, netf + ncf);
    if (d->stop == OSOM_STOP_STALL)
        snprintf(err, OSOM_ERRLEN, "CVODE made no progress at t = %.9g s: %ld steps advanced the time by %.3g s (the "
                 "rule: %d steps must advance it by %d x max(1e-12 s, 16 eps |t|)); %s. Likely cause: %s",
                 tret, d->stall_n, d->stall_dt, OSOM_STALL_STEPS, OSOM_STALL_STEPS, facts, cause);
    else if (d->opts.h_min > 0 && (flag == CV_ERR_FAILURE || flag == CV_CONV_FAILURE)
             && fabs(h) <= d->opts.h_min * (1.0 + 1e-9))
        snprintf(err, OSOM_ERRLEN, "CVODE's step fell to solver.h_min = %g s at t = %.9g s and failed there (%s): the "
                 "model needs smaller steps; %s. Lower solver.h_min (0: none) if it should take them; likely cause: %s",
                 d->opts.h_min, tret, flag == CV_ERR_FAILURE ? "its error test" : "its Newton iteration", facts, cause);
    else if (flag == CV_TOO_MUCH_WORK)
        snprintf(err, OSOM_ERRLEN, "CVODE took solver.max_steps = %ld steps from t = %.9g s and stopped at t = %.9g s "
                 "short of the next output at %.9g s (CV_TOO_MUCH_WORK); %s. Raise solver.max_steps if the model "
                 "needs such steps; likely cause: %s", d->opts.max_steps, t_from, tret, target, facts, cause);
    else if (d->jac_level_comp >= 0) {
        const char *name = CVodeGetReturnFlagName(flag);
        snprintf(err, OSOM_ERRLEN, "CVODE failed at t = %.9g s: %s (the assembled Jacobian found that the "
                 "outputs of '%s' read a link of its own or a higher level, which the level rule forbids; "
                 "use solver.jacobian = 'sparse' or 'dense')", tret, name, m->comp[d->jac_level_comp].name);
        free((void *)name);
    } else {
        const char *name = CVodeGetReturnFlagName(flag);
        snprintf(err, OSOM_ERRLEN, "CVODE failed at t = %.9g s: %s%s; %s. Likely cause: %s", tret, name,
                 b->rhs_fail ? " (the right-hand side returned non-finite values)" : "", facts, cause);
        free((void *)name);
    }
}

/* integrate from d->t to tout with CVODE, restarting at breakpoints */
int osom_cvode_advance(osom_data *d, double tout, double *t_fail, char *err)
{
    /* a range check's false alarm (a Newton iterate past a limit) ends a CVode call
     * and the next goes on with the same steps: solver.max_steps counts the steps of
     * the whole stretch from t_from, not those of each call (else a run whose
     * iterates keep passing a limit never stops: visualization_case at
     * solver.atol_scale = 1e-44 took 457000 steps in 10 s at max_steps 20000) */
    int resumed = 0;
    long nst_start = 0;
    double t_from = d->t;
    while (d->t < tout) {
        if (d->need_init && cvode_start(d, err)) { *t_fail = d->t; return -1; }
        cvode_block *b = d->solver;
        double tb = osom_next_break(d->m, d->t);
        double target = tout < tb ? tout : tb;
        /* a stop time stays set across CVodeReInit in SUNDIALS 6: always set one */
        if (CVodeSetStopTime(b->mem, isfinite(tb) ? tb : 1e300) != CV_SUCCESS) {
            if (err) snprintf(err, OSOM_ERRLEN, "CVODE refused the stop time %g s at t = %g s", tb, d->t);
            *t_fail = d->t;
            return -1;
        }
        sunrealtype tret = d->t;
        long left = d->opts.max_steps;
        if (!resumed) {
            t_from = d->t;
            CVodeGetNumSteps(b->mem, &nst_start);
        } else {
            long nst = 0;
            CVodeGetNumSteps(b->mem, &nst);
            left -= nst - nst_start;
        }
        b->rhs_fail = 0;
        d->jac_level_comp = -1;              /* set only by this call's Jacobians */
        int flag = CV_TOO_MUCH_WORK;         /* the stretch's steps spent: stop here */
        if (left > 0) {
            if (resumed) CVodeSetMaxNumSteps(b->mem, left);
            flag = CVode(b->mem, target, b->y, &tret, CV_NORMAL);
            if (resumed) CVodeSetMaxNumSteps(b->mem, d->opts.max_steps);
        }
        resumed = 0;
        if (flag >= 0 && b->yq) {
            sunrealtype tq;
            if (CVodeGetQuad(b->mem, &tq, b->yq) < 0) flag = CV_ILL_INPUT;
        }
        if (d->stop == OSOM_STOP_LIMIT) {    /* a state evaluated past its range: at the step's end? */
            CVodeSetMaxNumSteps(b->mem, d->opts.max_steps);   /* it had been lowered to 1 */
            d->stop = OSOM_STOP_NONE;
            if (flag >= 0 || flag == CV_TOO_MUCH_WORK) {
                if (b->yq && flag < 0) { sunrealtype tq; CVodeGetQuad(b->mem, &tq, b->yq); }   /* else fetched above */
                int k = osom_limit_find_dyn(d->m, N_VGetArrayPointer(b->y));
                from_solver(d, b);
                d->t = tret;
                if (k >= 0) {                /* yes: the run stops there, the state kept */
                    *t_fail = tret;
                    osom_limit_explain(d->m, k, tret, d->y[d->m->lim_state[k]], err);
                    d->need_init = 1;
                    return -1;
                }
                if (flag == CV_TOO_MUCH_WORK) {   /* no (a Newton iterate): on, the same steps */
                    resumed = 1;
                    continue;
                }
            }
        }
        if (d->stop) {                       /* the watch ended the run (stall or poll) */
            CVodeSetMaxNumSteps(b->mem, d->opts.max_steps);   /* it had lowered it to 1 */
            if (flag >= 0) flag = CV_TOO_MUCH_WORK;            /* the target came first: stop there */
        }
        if (flag < 0) {
            /* CVODES returns its last good state at tret: keep time and state together */
            if (b->yq) { sunrealtype tq; CVodeGetQuad(b->mem, &tq, b->yq); }
            if (osom_finite(N_VGetArrayPointer(b->y), d->m->ndyn)) from_solver(d, b);
            else tret = d->t;
            *t_fail = tret;
            d->t = tret;
            cv_explain(d, b, flag, tret, t_from, target, err);
            d->need_init = 1;
            return -1;
        }
        from_solver(d, b);
        d->t = tret;
        if (tret >= tb * (1.0 - 1e-14)) { d->t = tb; d->need_init = 1; }
    }
    return 0;
}
