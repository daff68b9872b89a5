/* instance.c - one FMU instance (instance.h): the case from resources/
 * case.osom (describe.c), built when initialisation ends; parameters, inputs
 * held over a step, states and signals; a step is osom_run to the
 * communication point; the VTF scene; the FMU state.  Errors are logged.    */
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "instance.h"
#include "core/describe.h"
#include "core/sim.h"
#include "export/scene.h"

enum { PH_INSTANTIATED, PH_INIT, PH_STEP, PH_TERMINATED, PH_ERROR };

struct osom_fmu {
    char        *name;
    osom_fmu_log_fn log;
    void        *env;
    int          logging;
    osom_desc   *desc;
    double      *values0;          /* the description's numbers as exported (Reset) */
    double      *values_before;    /* scratch: the numbers before a state's restore */
    int          nvalue, nstate, nsignal, ninput;
    osom_model  *m;
    osom_data   *d;
    int          dirty;            /* a parameter changed since the model was built */
    double       t_start, rtol;    /* the experiment's; rtol 0: the case's          */
    double      *u;                /* inputs (held over a step)                     */
    double      *sig;              /* signals at the current (t, y) when sig_ok     */
    int          sig_ok, phase;
    char        *vtf;              /* the VTF file to stream the scene to ("" none) */
    double       fps;              /* its frames per simulated second               */
    osom_scene  *scene;            /* open from initialisation's end to terminate   */
    long         frame;            /* the next frame's index: at t_start + frame/fps */
};

typedef struct fmu_state {
    struct fmu_state *next;        /* the registry of live states (below)                          */
    const osom_fmu *owner;         /* the instance that made it: freed with it                     */
    double t;
    int    nstate, ninput, nvalue;
    double v[];                    /* y (nstate), u (ninput), the parameters (nvalue: tunable ones may differ) */
} fmu_state;

/* Every live FMU state of every instance of this library: a state pointer the
 * host gives is looked up here before it is read, so a freed one, one freed
 * twice, one of another FMU or an uninitialised pointer is an error status,
 * never a read of memory that is not a state (instances may live in several
 * threads: the list has a lock).                                            */
static pthread_mutex_t states_mu = PTHREAD_MUTEX_INITIALIZER;
static fmu_state *states;

static int state_live(const void *st)
{
    int found = 0;
    pthread_mutex_lock(&states_mu);
    for (const fmu_state *s = states; s && !found; s = s->next) found = s == st;
    pthread_mutex_unlock(&states_mu);
    return found;
}

/* unlink and free st (every state of owner when st is NULL); 0, or -1 when st is not live */
static int state_drop(const void *st, const osom_fmu *owner)
{
    int found = 0;
    pthread_mutex_lock(&states_mu);
    for (fmu_state **p = &states; *p;) {
        fmu_state *s = *p;
        if (st ? s == st : s->owner == owner) {
            *p = s->next;
            free(s);
            found = 1;
            if (st) break;
        } else {
            p = &s->next;
        }
    }
    pthread_mutex_unlock(&states_mu);
    return found ? 0 : -1;
}

static const char NOT_LIVE[] = "the FMU state given is not one this FMU made and has not freed (freed already, "
                               "freed with its instance, or a pointer not initialised to NULL)";

#define SERIAL_MAGIC "osom-fmu-state-2"

static void logf_(osom_fmu *f, int error, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void logf_(osom_fmu *f, int error, const char *fmt, ...)
{
    if (!f || !f->log || (!error && !f->logging)) return;
    char msg[OSOM_ERRLEN + 256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    f->log(f->env, f->name, error, error ? "logStatusError" : "logAll", msg);
}

int osom_fmu_error(osom_fmu *f, const char *fmt, const char *a)
{
    char msg[OSOM_ERRLEN + 256];
    snprintf(msg, sizeof msg, fmt, a);
    logf_(f, 1, "%s", msg);
    return -1;
}

void osom_fmu_set_logging(osom_fmu *f, int on) { f->logging = on != 0; }

/* ---- the model from the description ------------------------------------ */

/* close the scene (committing every frame); 0, or -1 with the error logged */
static int close_scene(osom_fmu *f)
{
    char err[OSOM_ERRLEN];
    if (!f->scene) return 0;
    int rc = osom_scene_close(f->scene, NULL, err, sizeof err);
    f->scene = NULL;
    return rc ? osom_fmu_error(f, "%s", err) : 0;
}

static void drop_model(osom_fmu *f)
{
    close_scene(f);
    osom_data_free(f->d);
    osom_model_free(f->m);
    f->d = NULL;
    f->m = NULL;
    f->sig_ok = 0;
}

/* (re)build the model and its data at t_start when a parameter changed */
static int ensure_built(osom_fmu *f)
{
    char err[OSOM_ERRLEN];
    if (f->m && !f->dirty) return 0;
    drop_model(f);
    f->m = osom_desc_build(f->desc, err);
    if (!f->m) return osom_fmu_error(f, "%s", err);
    if (osom_model_nstate(f->m) != f->nstate || osom_model_nsignal(f->m) != f->nsignal ||
        osom_model_ninput(f->m) != f->ninput) {
        logf_(f, 1, "the parameters set give a model of %d states, %d signals and %d inputs; the FMU was exported "
              "with %d, %d and %d: a parameter that changes them (such as a wire's segments) must be set at export "
              "(osom fmu --set)", osom_model_nstate(f->m), osom_model_nsignal(f->m), osom_model_ninput(f->m),
              f->nstate, f->nsignal, f->ninput);
        drop_model(f);
        return -1;
    }
    f->d = osom_data_new(f->m, err);
    if (!f->d) { drop_model(f); return osom_fmu_error(f, "%s", err); }
    osom_solver_opts o = *osom_desc_solver(f->desc);
    if (f->rtol > 0) o.rtol = f->rtol;
    if (osom_data_set_solver(f->d, &o, err)) { drop_model(f); return osom_fmu_error(f, "%s", err); }
    if (f->t_start != 0.0) {
        double *y0 = malloc((size_t)f->nstate * sizeof(double) + 1);
        if (!y0) { drop_model(f); return osom_fmu_error(f, "%s", "out of memory"); }
        osom_model_initial_state(f->m, y0);
        osom_data_set_state(f->d, f->t_start, y0);
        free(y0);
    }
    for (int i = 0; i < f->ninput; i++) {            /* inputs set before the model existed */
        if (osom_model_input_check(f->m, i, f->u[i], err)) { drop_model(f); return osom_fmu_error(f, "%s", err); }
        osom_data_set_input(f->d, i, f->u[i]);
    }
    f->dirty = 0;
    return 0;
}

/* ---- life ---------------------------------------------------------------- */

static char *read_file(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return NULL;
    char *buf = NULL;
    long n = -1;
    if (fseek(fp, 0, SEEK_END) == 0) n = ftell(fp);
    if (n >= 0 && fseek(fp, 0, SEEK_SET) == 0 && (buf = malloc((size_t)n + 1))) {
        if (fread(buf, 1, (size_t)n, fp) != (size_t)n) { free(buf); buf = NULL; }
        else buf[n] = '\0';
    }
    fclose(fp);
    return buf;
}

void osom_fmu_free(osom_fmu *f)
{
    if (!f) return;
    state_drop(NULL, f);                 /* its FMU states go with it */
    drop_model(f);
    osom_desc_free(f->desc);
    free(f->values0); free(f->values_before); free(f->u); free(f->sig); free(f->name); free(f->vtf);
    free(f);
}

osom_fmu *osom_fmu_new(const char *name, const char *resource_dir, const char *token, osom_fmu_log_fn log,
                       void *env, int logging)
{
    char err[OSOM_ERRLEN];
    osom_fmu *f = calloc(1, sizeof *f);
    if (!f) return NULL;
    f->log = log;
    f->env = env;
    f->logging = logging != 0;
    f->name = strdup(name ? name : "osom");
    size_t n = resource_dir ? strlen(resource_dir) : 0;
    char *path = malloc(n + 16);
    if (!f->name || !path) { free(path); osom_fmu_free(f); return NULL; }
    memcpy(path, resource_dir ? resource_dir : "", n);
    while (n > 0 && path[n - 1] == '/') n--;
    strcpy(path + n, "/case.osom");
    char *text = read_file(path);
    if (!text) {
        osom_fmu_error(f, "cannot read the case description %s", path);
        free(path);
        osom_fmu_free(f);
        return NULL;
    }
    free(path);
    f->desc = osom_desc_parse(text, err);
    free(text);
    if (!f->desc) { osom_fmu_error(f, "%s", err); osom_fmu_free(f); return NULL; }
    const char *own = osom_desc_token(f->desc);
    if (*own && (!token || strcmp(token, own))) {
        char b[200];
        snprintf(b, sizeof b, "%s is not this FMU's token %s", token ? token : "(none)", own);
        osom_fmu_error(f, "the GUID (instantiation token) %s: modelDescription.xml and resources/case.osom are of "
                       "different exports", b);
        osom_fmu_free(f);
        return NULL;
    }
    f->nvalue = osom_desc_nvalue(f->desc);
    osom_desc_counts(f->desc, &f->nstate, &f->nsignal, &f->ninput);
    f->values0 = malloc((size_t)f->nvalue * sizeof(double) + 1);
    f->values_before = malloc((size_t)f->nvalue * sizeof(double) + 1);
    f->u = calloc((size_t)f->ninput + 1, sizeof(double));
    f->sig = calloc((size_t)f->nsignal + 1, sizeof(double));
    if (!f->values0 || !f->values_before || !f->u || !f->sig) { osom_fmu_error(f, "%s", "out of memory"); osom_fmu_free(f); return NULL; }
    memcpy(f->values0, osom_desc_values(f->desc), (size_t)f->nvalue * sizeof(double));
    f->vtf = strdup("");
    f->fps = 50.0;
    if (!f->vtf) { osom_fmu_error(f, "%s", "out of memory"); osom_fmu_free(f); return NULL; }
    f->phase = PH_INSTANTIATED;
    f->dirty = 1;
    return f;
}

int osom_fmu_setup(osom_fmu *f, int tol_defined, double tol, double t0)
{
    if (f->phase != PH_INSTANTIATED && f->phase != PH_INIT)
        return osom_fmu_error(f, "%s", "the experiment (start time, tolerance) is set before initialisation ends");
    if (!isfinite(t0)) return osom_fmu_error(f, "%s", "startTime must be finite");
    if (tol_defined && !(tol >= 1e-14 && tol < 1)) {     /* solver.rtol's range (osom.model.SOLVER_SETTINGS) */
        char b[32];
        snprintf(b, sizeof b, "%g", tol);
        return osom_fmu_error(f, "the tolerance = %s is out of range: allowed [1e-14, 1) (solver.rtol's range; "
                              "below about 100 machine epsilons no step can meet it)", b);
    }
    f->t_start = t0;
    f->rtol = tol_defined ? tol : 0.0;
    f->dirty = 1;
    return 0;
}

int osom_fmu_enter_init(osom_fmu *f)
{
    if (f->phase != PH_INSTANTIATED) return osom_fmu_error(f, "%s", "initialisation starts only after instantiation");
    f->phase = PH_INIT;
    return 0;
}

int osom_fmu_exit_init(osom_fmu *f)
{
    if (f->phase != PH_INIT) return osom_fmu_error(f, "%s", "not in initialisation mode");
    if (ensure_built(f)) { f->phase = PH_ERROR; return -1; }
    if (*f->vtf) {
        char err[OSOM_ERRLEN];
        osom_scene_opts o;
        osom_scene_defaults(&o);          /* as Simulator.run's: transformations, the carpet, detached */
        o.vtf = f->vtf;
        f->scene = osom_scene_open(f->d, osom_data_time(f->d), osom_data_state(f->d), &o, err, sizeof err);
        if (!f->scene) { f->phase = PH_ERROR; return osom_fmu_error(f, "%s", err); }
        f->frame = 0;
    }
    f->phase = PH_STEP;
    return 0;
}

int osom_fmu_terminate(osom_fmu *f)
{
    f->phase = PH_TERMINATED;
    return close_scene(f);
}

int osom_fmu_reset(osom_fmu *f)
{
    drop_model(f);
    memcpy(osom_desc_values(f->desc), f->values0, (size_t)f->nvalue * sizeof(double));
    memset(f->u, 0, (size_t)f->ninput * sizeof(double));
    f->vtf[0] = '\0';
    f->fps = 50.0;
    f->t_start = 0.0;
    f->rtol = 0.0;
    f->dirty = 1;
    f->phase = PH_INSTANTIATED;
    return 0;
}

/* ---- values ------------------------------------------------------------- */

/* n > 0 values asked or given through a NULL array: an error, not a crash */
static int null_arrays(osom_fmu *f, size_t n, const void *vr, const void *v)
{
    if (!n || (vr && v)) return 0;
    char b[64];
    snprintf(b, sizeof b, "%zu", n);
    return osom_fmu_error(f, !vr ? "the array of value references is NULL for %s variables"
                                 : "the array of values is NULL for %s variables", b);
}

static int no_such(osom_fmu *f, unsigned vr, const char *what)
{
    char b[96];
    snprintf(b, sizeof b, "value reference %u is not %s", vr, what);
    return osom_fmu_error(f, "%s", b);
}

int osom_fmu_get(osom_fmu *f, const unsigned *vr, size_t nvr, double *value)
{
    const double *vals = osom_desc_values(f->desc);
    size_t nout = (size_t)f->nstate + (size_t)f->nsignal;
    if (null_arrays(f, nvr, vr, value)) return -1;
    for (size_t i = 0; i < nvr; i++) {
        size_t r = vr[i];
        if (r < (size_t)f->nvalue) { value[i] = vals[r]; continue; }
        r -= (size_t)f->nvalue;
        if (r < (size_t)f->ninput) { value[i] = f->u[r]; continue; }
        r -= (size_t)f->ninput;
        if (r == nout + 2) { value[i] = f->fps; continue; }
        if (r > nout) return no_such(f, vr[i], "a Real variable of this FMU");
        if (f->phase == PH_ERROR && !f->d) return osom_fmu_error(f, "%s", "the model could not be built");
        if (ensure_built(f)) {            /* before initialisation ends the parameters may still be mended */
            if (f->phase != PH_INSTANTIATED && f->phase != PH_INIT) f->phase = PH_ERROR;
            return -1;
        }
        if (r == nout) { value[i] = osom_data_time(f->d); continue; }
        if (r < (size_t)f->nstate) { value[i] = osom_data_state(f->d)[r]; continue; }
        if (!f->sig_ok) {
            osom_rhs(f->d, osom_data_time(f->d), osom_data_state(f->d), NULL, f->sig);
            f->sig_ok = 1;
        }
        value[i] = f->sig[r - (size_t)f->nstate];
    }
    return 0;
}

/* value r (a parameter) to v in the built model between steps: a tunable
 * parameter changes there and the solver restarts (osom_data_tune_param);
 * a fixed one is refused naming it                                          */
static int tune(osom_fmu *f, int r, double v)
{
    char err[OSOM_ERRLEN];
    int ci;
    const char *key;
    if (osom_desc_value_param(f->desc, r, &ci, &key))
        return osom_fmu_error(f, "parameter %s is fixed: set it before initialisation ends",
                              osom_desc_value_name(f->desc, r));
    if (osom_data_tune_param(f->d, f->m, ci, key, v, err)) return osom_fmu_error(f, "%s", err);
    osom_desc_values(f->desc)[r] = v;
    f->sig_ok = 0;
    return 0;
}

int osom_fmu_set(osom_fmu *f, const unsigned *vr, size_t nvr, const double *value)
{
    double *vals = osom_desc_values(f->desc);
    if (null_arrays(f, nvr, vr, value)) return -1;
    for (size_t i = 0; i < nvr; i++) {
        size_t r = vr[i];
        if (r < (size_t)f->nvalue) {
            const char *name = osom_desc_value_name(f->desc, (int)r);
            if (isnan(value[i])) return osom_fmu_error(f, "parameter %s: NaN is not a value", name);
            if (f->phase == PH_STEP && f->d && !f->dirty) {      /* between steps: tunable ones only */
                if (tune(f, (int)r, value[i])) return -1;          /* a fixed one refused, even unchanged */
                continue;
            }
            if (f->phase != PH_INSTANTIATED && f->phase != PH_INIT)
                return osom_fmu_error(f, "parameter %s is fixed: set it before initialisation ends", name);
            if (vals[r] != value[i]) f->dirty = 1;
            vals[r] = value[i];
            continue;
        }
        r -= (size_t)f->nvalue;
        if (r < (size_t)f->ninput) {
            if (f->phase == PH_TERMINATED)
                return osom_fmu_error(f, "%s", "no input is set after terminate (reset first)");
            if (!isfinite(value[i]) && !f->m) {
                char b[80];
                snprintf(b, sizeof b, "(value reference %u) = %g", vr[i], value[i]);
                return osom_fmu_error(f, "input %s is not finite", b);
            }
            if (f->m) {                               /* its allowed range, as Simulator.set_input checks */
                char err[OSOM_ERRLEN];
                if (osom_model_input_check(f->m, (int)r, value[i], err)) return osom_fmu_error(f, "%s", err);
            }
            f->u[r] = value[i];
            if (f->d) { osom_data_set_input(f->d, (int)r, value[i]); f->sig_ok = 0; }
            continue;
        }
        r -= (size_t)f->ninput;
        if (r == (size_t)f->nstate + (size_t)f->nsignal + 2) {
            if (f->phase != PH_INSTANTIATED && f->phase != PH_INIT)
                return osom_fmu_error(f, "%s", "parameter vtf_fps is fixed: set it before initialisation ends");
            if (!(value[i] > 0 && value[i] <= 1e4)) {
                char b[64];
                snprintf(b, sizeof b, "%g", value[i]);
                return osom_fmu_error(f, "vtf_fps = %s is out of range: allowed (0, 1e4] frames per simulated "
                                      "second", b);
            }
            f->fps = value[i];
            continue;
        }
        return no_such(f, vr[i], "a parameter or an input");
    }
    return 0;
}

/* the one String variable, vtf */
static int is_vtf(const osom_fmu *f, unsigned vr)
{
    return (size_t)vr == (size_t)f->nvalue + f->ninput + f->nstate + f->nsignal + 1;
}

int osom_fmu_get_string(osom_fmu *f, const unsigned *vr, size_t n, const char **v)
{
    if (null_arrays(f, n, vr, v)) return -1;
    for (size_t i = 0; i < n; i++) {
        if (!is_vtf(f, vr[i])) return no_such(f, vr[i], "a String variable of this FMU");
        v[i] = f->vtf;
    }
    return 0;
}

int osom_fmu_set_string(osom_fmu *f, const unsigned *vr, size_t n, const char *const *v)
{
    if (null_arrays(f, n, vr, v)) return -1;
    for (size_t i = 0; i < n; i++) {
        if (!is_vtf(f, vr[i])) return no_such(f, vr[i], "a String variable of this FMU");
        if (f->phase != PH_INSTANTIATED && f->phase != PH_INIT)
            return osom_fmu_error(f, "%s", "parameter vtf is fixed: set it before initialisation ends");
        char *copy = strdup(v[i] ? v[i] : "");
        if (!copy) return osom_fmu_error(f, "%s", "out of memory");
        free(f->vtf);
        f->vtf = copy;
    }
    return 0;
}

/* ---- stepping ------------------------------------------------------------ */

int osom_fmu_time(const osom_fmu *f, double *t)
{
    if (!f->d) return -1;
    *t = osom_data_time(f->d);
    return 0;
}

/* advance the data to t (>= its time), recording no rows */
static int advance(osom_fmu *f, double t, char *err)
{
    long nrows;
    double t_fail, now = osom_data_time(f->d);
    return t > now ? osom_run(f->d, t, t - now, NULL, 2, &nrows, &t_fail, err) : 0;
}

int osom_fmu_step(osom_fmu *f, double t, double h)
{
    char err[OSOM_ERRLEN], b[160];
    if (f->phase != PH_STEP)
        return osom_fmu_error(f, "%s", "no step: not in step mode (after a failed step, reset or restore a state)");
    double now = osom_data_time(f->d);
    if (!(fabs(t - now) <= 1e-9 * fmax(1.0, fabs(now)))) {
        snprintf(b, sizeof b, "the communication point %.17g s is not the FMU's time %.17g s", t, now);
        return osom_fmu_error(f, "%s", b);
    }
    if (!(h > 0) || !isfinite(h)) {
        snprintf(b, sizeof b, "%g s", h);
        return osom_fmu_error(f, "the communication step size = %s is out of range: allowed (0, inf) s", b);
    }
    if (!(t + h > now)) {
        snprintf(b, sizeof b, "%g s is lost in the rounding of the time %g s", h, now);
        return osom_fmu_error(f, "the communication step size = %s (t + h == t): allowed a step that advances the "
                              "time", b);
    }
    /* to the master's point t + h (its own rounding of time: libcosim's nanoseconds), so an
     * input it changes there restarts the solver where the master says            */
    double end = t + h, dt_frame = 1.0 / f->fps;
    const char *name = osom_desc_name(f->desc);
    f->sig_ok = 0;
    /* the frames in (now, end] (and at the start) from the solver's dense output, at the
     * times of Simulator.run's: t_start + k / fps; they do not change the solver's steps */
    while (f->scene && f->t_start + (double)f->frame * dt_frame <= end + 1e-9 * dt_frame) {
        double tf = fmin(f->t_start + (double)f->frame * dt_frame, end);
        if (advance(f, tf, err)) goto solver_failed;
        if (osom_scene_frame(f->scene, f->d, osom_data_time(f->d), osom_data_state(f->d), err, sizeof err)) {
            f->phase = PH_ERROR;     /* as Simulator.run's OSError */
            snprintf(b, sizeof b, "t = %g s", osom_data_time(f->d));
            logf_(f, 1, "%s (case '%s', %s)", err, name, b);
            return -1;
        }
        f->frame++;
    }
    if (advance(f, end, err)) goto solver_failed;
    return 0;
solver_failed:
    f->phase = PH_ERROR;             /* the data stay at the last completed step: get reads them */
    logf_(f, 1, *name ? "%s (case '%s')" : "%s%s", err, name);      /* SolverError's message */
    return -1;
}

/* ---- FMU state: (t, y, u, parameters); restoring restarts the integrator there */

static fmu_state *new_state(const osom_fmu *f)
{
    fmu_state *s = malloc(sizeof *s + ((size_t)f->nstate + (size_t)f->ninput + (size_t)f->nvalue) * sizeof(double));
    if (!s) return NULL;
    s->nstate = f->nstate; s->ninput = f->ninput; s->nvalue = f->nvalue;
    s->owner = f;
    pthread_mutex_lock(&states_mu);
    s->next = states;
    states = s;
    pthread_mutex_unlock(&states_mu);
    return s;
}

static int of_this_model(const osom_fmu *f, const fmu_state *s)
{
    return s->nstate == f->nstate && s->ninput == f->ninput && s->nvalue == f->nvalue;
}

int osom_fmu_state_get(osom_fmu *f, void **out)
{
    if (!out) return osom_fmu_error(f, "%s", "no place for the FMU state given (FMUstate is NULL)");
    if (!f->d || f->dirty) return osom_fmu_error(f, "%s", "no FMU state before initialisation ends");
    if (*out && !state_live(*out)) return osom_fmu_error(f, "%s: pass a NULL one for a new state", NOT_LIVE);
    if (*out && !of_this_model(f, *out)) return osom_fmu_error(f, "%s", "the FMU state to update is of another model");
    fmu_state *s = *out ? *out : new_state(f);
    if (!s) return osom_fmu_error(f, "%s", "out of memory");
    s->t = osom_data_time(f->d);
    memcpy(s->v, osom_data_state(f->d), (size_t)f->nstate * sizeof(double));
    memcpy(s->v + f->nstate, f->u, (size_t)f->ninput * sizeof(double));
    memcpy(s->v + f->nstate + f->ninput, osom_desc_values(f->desc), (size_t)f->nvalue * sizeof(double));
    *out = s;
    return 0;
}

/* the time, the states and the inputs of s can be restored (a deserialised state may be damaged) */
static int check_state(osom_fmu *f, const fmu_state *s)
{
    char err[OSOM_ERRLEN], b[OSOM_ERRLEN + 64];
    if (!isfinite(s->t)) {
        snprintf(b, sizeof b, "%g s", s->t);
        return osom_fmu_error(f, "the FMU state's time = %s is not finite", b);
    }
    for (int i = 0; i < s->nstate; i++) {
        if (isfinite(s->v[i])) continue;
        snprintf(b, sizeof b, "entry %d (%s) = %g", i, osom_model_state_name(f->m, i), s->v[i]);
        return osom_fmu_error(f, "the FMU state's %s is not finite", b);
    }
    for (int i = 0; i < s->ninput; i++)
        if (osom_model_input_check(f->m, i, s->v[s->nstate + i], err)) {
            snprintf(b, sizeof b, "the FMU state's %s", err);
            return osom_fmu_error(f, "%s", b);
        }
    return 0;
}

int osom_fmu_state_set(osom_fmu *f, const void *st)
{
    const fmu_state *s = st;
    if (!s) return osom_fmu_error(f, "%s", "no FMU state given");
    if (!state_live(s)) return osom_fmu_error(f, "%s", NOT_LIVE);
    if (!f->d || f->dirty) return osom_fmu_error(f, "%s", "an FMU state is restored after initialisation ends");
    if (!of_this_model(f, s)) return osom_fmu_error(f, "%s", "a state of another model");
    if (f->scene) return osom_fmu_error(f, "%s", "no FMU state is restored while the VTF file is streamed (its "
                                                 "frames would go back in time)");
    if (check_state(f, s)) return -1;
    /* the tunable parameters as they were (a fixed one that differs: a state of another instance) */
    const double *pv = s->v + s->nstate + s->ninput;
    double *vals = osom_desc_values(f->desc);
    memcpy(f->values_before, vals, (size_t)f->nvalue * sizeof(double));
    for (int r = 0; r < f->nvalue; r++) {
        if (vals[r] == pv[r] || (isnan(vals[r]) && isnan(pv[r])) || !tune(f, r, pv[r])) continue;
        for (int k = 0; k < r; k++)                      /* undo the earlier ones: each was tunable */
            if (vals[k] != f->values_before[k]) tune(f, k, f->values_before[k]);
        return -1;
    }
    osom_data_set_state(f->d, s->t, s->v);
    for (int i = 0; i < f->ninput; i++) { f->u[i] = s->v[f->nstate + i]; osom_data_set_input(f->d, i, f->u[i]); }
    f->sig_ok = 0;
    if (f->phase == PH_ERROR) f->phase = PH_STEP;
    return 0;
}

int osom_fmu_state_free(osom_fmu *f, void *st)
{
    if (!st || !state_drop(st, NULL)) return 0;
    return osom_fmu_error(f, "%s", NOT_LIVE);
}

static size_t serial_size(int nstate, int ninput, int nvalue)
{
    return sizeof SERIAL_MAGIC + 3 * sizeof(int) +
           (1 + (size_t)nstate + (size_t)ninput + (size_t)nvalue) * sizeof(double);
}

static size_t state_count(const fmu_state *s) { return (size_t)s->nstate + (size_t)s->ninput + (size_t)s->nvalue; }

int osom_fmu_state_size(osom_fmu *f, const void *st, size_t *size)
{
    const fmu_state *s = st;
    if (!s || !size) return osom_fmu_error(f, "%s", !s ? "no FMU state given" : "no place for the size given (NULL)");
    if (!state_live(s)) return osom_fmu_error(f, "%s", NOT_LIVE);
    *size = serial_size(s->nstate, s->ninput, s->nvalue);
    return 0;
}

int osom_fmu_state_serialize(osom_fmu *f, const void *st, void *out, size_t size)
{
    const fmu_state *s = st;
    if (!s) return osom_fmu_error(f, "%s", "no FMU state given");
    if (!state_live(s)) return osom_fmu_error(f, "%s", NOT_LIVE);
    if (!out) return osom_fmu_error(f, "%s", "the buffer for the state is NULL");
    if (size < serial_size(s->nstate, s->ninput, s->nvalue))
        return osom_fmu_error(f, "%s", "the buffer for the state is too small");
    char *p = out;
    memcpy(p, SERIAL_MAGIC, sizeof SERIAL_MAGIC); p += sizeof SERIAL_MAGIC;
    memcpy(p, &s->nstate, sizeof(int)); p += sizeof(int);
    memcpy(p, &s->ninput, sizeof(int)); p += sizeof(int);
    memcpy(p, &s->nvalue, sizeof(int)); p += sizeof(int);
    memcpy(p, &s->t, sizeof(double)); p += sizeof(double);
    memcpy(p, s->v, state_count(s) * sizeof(double));
    return 0;
}

/* a new state in *st; or the one *st points to, overwritten, when it is a live state of this
 * model (as GetFMUstate updates one); any other pointer in *st is not read (an output only) */
int osom_fmu_state_deserialize(osom_fmu *f, const void *in, size_t size, void **st)
{
    int ns, ni, nv;
    const char *p = in;
    if (!st) return osom_fmu_error(f, "%s", "no place for the FMU state given (FMUstate is NULL)");
    if (!p || size < serial_size(0, 0, 0) || memcmp(p, SERIAL_MAGIC, sizeof SERIAL_MAGIC))
        return osom_fmu_error(f, "%s", "not a serialised state of an osom FMU");
    p += sizeof SERIAL_MAGIC;
    memcpy(&ns, p, sizeof(int)); p += sizeof(int);
    memcpy(&ni, p, sizeof(int)); p += sizeof(int);
    memcpy(&nv, p, sizeof(int)); p += sizeof(int);
    if (ns != f->nstate || ni != f->ninput || nv != f->nvalue || size != serial_size(ns, ni, nv))
        return osom_fmu_error(f, "%s", "a serialised state of another model");
    fmu_state *s = *st && state_live(*st) && of_this_model(f, *st) ? *st : new_state(f);
    if (!s) return osom_fmu_error(f, "%s", "out of memory");
    memcpy(&s->t, p, sizeof(double)); p += sizeof(double);
    memcpy(s->v, p, state_count(s) * sizeof(double));
    *st = s;
    return 0;
}
