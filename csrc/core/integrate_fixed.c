/* integrate_fixed.c - the fixed-step explicit methods, Euler and RK4, from d->t
 * to an output time: steps of solver.h shortened to land on outputs and
 * breakpoints, the watch, max_steps, and the last finite state kept when a
 * step diverges (a state not finite, or beyond OSOM_RUNAWAY of its scale). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim.h"
#include "sim_internal.h"

/* A state this many times its typical magnitude (state_scale) is a step's blow-up, not a
 * state of the model: Euler at solver.h = 1 s on the single cylinder reached 4.6e77 Pa in
 * 5 s and stayed finite.  No run comes near it: the energy bookkeeping, the fastest
 * growing states, reach 1e4 scales in 20 s of the crane operation, so 1e9 in the 1e6 s a
 * run may last.                                                                         */
#define OSOM_RUNAWAY 1e15

/* The first state beyond OSOM_RUNAWAY times its scale, -1 if none. */
static int runaway(const osom_model *m, const double *y)
{
    for (int i = 0; i < m->nstate; i++)
        if (m->state_scale[i] > 0 && fabs(y[i]) > OSOM_RUNAWAY * m->state_scale[i]) return i;
    return -1;
}

/* The fixed-step loop from d->t to tout.  It stops with an error when the
 * watch says so (the poll), after opts.max_steps steps since the last stop
 * (an output, a frame or a breakpoint: as CVODE's steps per call), and when
 * a whole step h is lost in the rounding of t: t + h - t more than 1 % away
 * from h (at t = 1e7 s a step of 1e-10 s does not move t at all), and after
 * a step that leaves a range-limited state's range (osom_limit_find).      */
int osom_fixed_advance(osom_data *d, double tout, double *t_fail, char *err)
{
    int n = d->m->nstate;
    double h0 = d->opts.h;
    const char *name = d->opts.method == OSOM_EULER ? "Euler" : "RK4";
    long steps = 0;
    double t_from = d->t, tb_prev = osom_next_break(d->m, d->t);
    while (d->t < tout) {
        double h = h0;
        if (d->t + h > tout - 1e-12 * h0) h = tout - d->t;
        double tb = osom_next_break(d->m, d->t);
        if (d->t + h > tb) h = tb - d->t;
        double t = d->t, *y = d->y;
        if (tb != tb_prev) { steps = 0; t_from = t; tb_prev = tb; }   /* a breakpoint passed: a new stretch */
        if (--d->watch_left <= 0 && osom_watch(d, 0, t)) {
            *t_fail = t;
            if (err) snprintf(err, OSOM_ERRLEN, "interrupted at t = %.9g s (the last completed step)", t);
            return -1;
        }
        if (h == h0 && fabs((t + h) - t - h) > 0.01 * h) {
            *t_fail = t;
            if (err) snprintf(err, OSOM_ERRLEN, "fixed-step %s made no progress at t = %.9g s: the step solver.h = %g s "
                              "is lost in the time's rounding there (t + h - t = %g s); use a larger solver.h or "
                              "start the run nearer t = 0", name, t, h0, (t + h) - t);
            return -1;
        }
        if (++steps > d->opts.max_steps) {
            *t_fail = t;
            if (err) snprintf(err, OSOM_ERRLEN, "fixed-step %s took solver.max_steps = %ld steps of solver.h = %g s "
                              "from t = %.9g s and stopped at t = %.9g s, short of the next output at %.9g s: raise "
                              "solver.max_steps or solver.h, or shorten dt_out", name, d->opts.max_steps, h0, t_from,
                              t, tout);
            return -1;
        }
        memcpy(d->yprev, y, (size_t)n * sizeof(double));   /* last finite state */
        osom_rhs(d, t, y, d->k1, NULL);
        if (d->opts.method == OSOM_EULER) {
            for (int i = 0; i < n; i++) y[i] += h * d->k1[i];
        } else {
            for (int i = 0; i < n; i++) d->ytmp[i] = y[i] + 0.5 * h * d->k1[i];
            osom_rhs(d, t + 0.5 * h, d->ytmp, d->k2, NULL);
            for (int i = 0; i < n; i++) d->ytmp[i] = y[i] + 0.5 * h * d->k2[i];
            osom_rhs(d, t + 0.5 * h, d->ytmp, d->k3, NULL);
            for (int i = 0; i < n; i++) d->ytmp[i] = y[i] + h * d->k3[i];
            osom_rhs(d, t + h, d->ytmp, d->k4, NULL);
            for (int i = 0; i < n; i++)
                y[i] += h / 6.0 * (d->k1[i] + 2 * d->k2[i] + 2 * d->k3[i] + d->k4[i]);
            d->stats[1] += 3;
        }
        d->stats[0] += 1;
        d->stats[1] += 1;
        d->t = (h == tb - t) ? tb : t + h;
        int ra = osom_finite(y, n) ? runaway(d->m, y) : -2;
        if (ra != -1) {
            /* keep the last finite state and its time; report where it diverged */
            double v = ra >= 0 ? y[ra] : 0.0;
            memcpy(y, d->yprev, (size_t)n * sizeof(double));
            *t_fail = d->t;
            d->t = t;
            if (err && ra >= 0)
                snprintf(err, OSOM_ERRLEN, "fixed-step %s diverged at t = %.9g s: %s = %.3g %s, beyond %g times its "
                         "typical magnitude %g %s (solver.h = %g s is too large for this model)", name, *t_fail,
                         d->m->state_name[ra], v, d->m->state_unit[ra], OSOM_RUNAWAY, d->m->state_scale[ra],
                         d->m->state_unit[ra], h0);
            else if (err)
                snprintf(err, OSOM_ERRLEN,
                         "fixed-step %s diverged at t = %.9g s (solver.h = %g s is too large for this model)",
                         name, *t_fail, h0);
            return -1;
        }
        int k = osom_limit_find(d->m, y);
        if (k >= 0) {                      /* past a state's range: stop at this step */
            *t_fail = d->t;
            osom_limit_explain(d->m, k, d->t, y[d->m->lim_state[k]], err);
            return -1;
        }
    }
    return 0;
}
