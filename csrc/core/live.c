/* live.c - the paced run (live.h): its thread, the wall clock, the inputs
 * handed over at each frame, the frame queue and the statistics.          */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <fcntl.h>
#include <unistd.h>

#include "live.h"
#include "live_test.h"
#include "sim_internal.h"

struct osom_live {
    osom_data *d;
    osom_live_opts o;
    int *sig;
    int nbody, fsize, nrow_w;     /* frame and record widths (doubles)           */
    double dt;                    /* frame interval, s of simulated time         */
    pthread_t thread;
    int started, joined;
    pthread_mutex_t mu;
    pthread_mutex_t gmu;          /* sea_grid's own: sgrid, ga, gd (taken before mu) */
    pthread_cond_t cv;            /* wakes the thread: pause, resume, step, stop */
    pthread_cond_t fcv;           /* wakes the consumer: a new frame             */
    /* under mu */
    int stop, paused, steps, done, failed, rebase;
    int poke;                     /* an input arrived: compute the next frame now */
    double *u_new; unsigned char *u_set; double *rate;
    double *u_prev;               /* the thread's own: the inputs before the frame under way */
    double *ring; int head, count; /* queue: oldest at head                      */
    double *latest;
    /* the emergency stop: inputs held at 1 (valves centred) and at 0 (the
     * winch) while on, and (input, reference, measurement) triples: the
     * input moved each frame so the reference follows the measurement   */
    int estop, nhold, nzero, nfol;
    int *hold, *zero, *fol;
    /* the sea ramp: amplitudes and directions blended from a0, d0 (the sea
     * when it was asked) to a1, d1 over [sea_t0, sea_t0 + sea_ramp]        */
    int sea_state;                /* 0 none, 1 asked, 2 ramping               */
    double *a0, *d0, *a1, *d1, *ab, *db, sea_t0, sea_ramp;
    double *ak, *dk;              /* the sea of the last frame, while a frame of a ramp runs */
    /* the sea's log: its records (live.h's opts.sea: t0, ramp, a0, d0, a1, d1, of
     * 2 + 4 n doubles), the start's and each ramp's as the thread began it, for
     * sea_grid (the sea of a frame, blended in sgrid, ga, gd) and the recording */
    double *slog; long nslog, slog_cap;
    osom_sea *sgrid; double *ga, *gd;
    osom_live_stats st;
    char err[OSOM_ERRLEN];
    /* the recording (the thread's own while it runs) */
    int csv_fd, frames_fd, sea_fd;
    char *line;
    /* the thread's own */
    double *rows, *lags; long nrows, cap;
    volatile int halt;            /* read by the solver's poll                   */
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static struct timespec abs_ts(double t)
{
    struct timespec ts;
    ts.tv_sec = (time_t)floor(t);
    ts.tv_nsec = (long)((t - floor(t)) * 1e9);
    if (ts.tv_nsec > 999999999L) ts.tv_nsec = 999999999L;
    return ts;
}

int osom_live_frame_size(const osom_live *L) { return L->fsize; }

/* the solver's poll: a stop halts the step under way */
static int live_poll(void *ctx) { return ((osom_live *)ctx)->halt; }

int osom_live_stopping(const osom_live *L) { return L->halt; }

void *(*osom_live_realloc)(void *p, size_t n) = realloc;

static int grow_rows(osom_live *L)
{
    if (L->nrows < L->cap) return 0;
    long cap = L->cap ? 2 * L->cap : 1024;
    double *r = osom_live_realloc(L->rows, (size_t)cap * L->nrow_w * sizeof(double));
    if (!r) return -1;
    L->rows = r;
    double *g = osom_live_realloc(L->lags, (size_t)cap * sizeof(double));
    if (!g) return -1;
    L->lags = g;
    L->cap = cap;
    return 0;
}

static int put_all(int fd, const char *b, size_t n)
{
    while (n > 0) {
        ssize_t k = write(fd, b, n);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return -1;
        b += k; n -= (size_t)k;
    }
    return 0;
}

/* one record row (w doubles) as a CSV line, in one write() */
static int csv_row(osom_live *L, const double *r)
{
    char *p = L->line;
    for (int i = 0; i < L->nrow_w; i++) p += sprintf(p, i ? ",%.17g" : "%.17g", r[i]);
    *p++ = '\n';
    return put_all(L->csv_fd, L->line, (size_t)(p - L->line));
}

/* the size of a sea record (doubles) */
static size_t sea_rec_size(const osom_live *L) { return 2 + 4 * (size_t)L->d->m->sea->n; }

/* room for one more record in the sea's log (its capacity doubles): the record's
 * place (not yet counted in nslog), or NULL when out of memory               */
static double *sea_log_room(osom_live *L)
{
    if (L->nslog == L->slog_cap) {
        long cap = L->slog_cap ? 2 * L->slog_cap : 8;
        double *p = osom_live_realloc(L->slog, (size_t)cap * sea_rec_size(L) * sizeof(double));
        if (!p) return NULL;
        L->slog = p;
        L->slog_cap = cap;
    }
    return L->slog + (size_t)L->nslog * sea_rec_size(L);
}

/* the sea's last record (live.h's opts.sea), in one write(); 0 or -1 with err */
static int sea_record(osom_live *L, char *err)
{
    const double *r = L->slog + (size_t)(L->nslog - 1) * sea_rec_size(L);
    if (put_all(L->sea_fd, (const char *)r, sea_rec_size(L) * sizeof(double))) {
        snprintf(err, OSOM_ERRLEN, "recording %s: %s", L->o.sea, strerror(errno));
        return -1;
    }
    return 0;
}

/* the recording of one frame: its record row, the frame, the sea record when the
 * frame began a ramp (sea) and the scene; 0 or -1 with err */
static int record(osom_live *L, const double *row, const double *frame, int sea, char *err)
{
    if (L->csv_fd >= 0 && csv_row(L, row)) { snprintf(err, OSOM_ERRLEN, "recording %s: %s", L->o.csv, strerror(errno)); return -1; }
    if (L->frames_fd >= 0 && put_all(L->frames_fd, (const char *)frame, (size_t)L->fsize * sizeof(double))) {
        snprintf(err, OSOM_ERRLEN, "recording %s: %s", L->o.frames, strerror(errno));
        return -1;
    }
    if (sea && L->sea_fd >= 0 && sea_record(L, err)) return -1;
    if (L->o.on_frame && L->o.on_frame(L->o.frame_ctx, L->d, L->d->t, L->d->y, err)) return -1;
    return 0;
}

/* open the recording's files and write their heads and the start; 0 or -1 with err */
static int record_open(osom_live *L, char *err)
{
    const osom_live_opts *o = &L->o;
    if (o->csv) {
        L->line = malloc((size_t)L->nrow_w * 26 + 2);
        L->csv_fd = open(o->csv, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (!L->line || L->csv_fd < 0 || put_all(L->csv_fd, o->csv_head, strlen(o->csv_head)) || csv_row(L, L->rows)) {
            snprintf(err, OSOM_ERRLEN, "record: cannot write %s: %s", o->csv, strerror(errno));
            return -1;
        }
    }
    if (o->frames) {
        L->frames_fd = open(o->frames, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (L->frames_fd < 0 || put_all(L->frames_fd, o->frames_head, strlen(o->frames_head))) {
            snprintf(err, OSOM_ERRLEN, "record: cannot write %s: %s", o->frames, strerror(errno));
            return -1;
        }
    }
    if (o->sea) {
        const osom_sea *sea = L->d->m->sea;
        if (!sea) { snprintf(err, OSOM_ERRLEN, "record: the run has no sea for %s (calm water)", o->sea); return -1; }
        /* the first record: the log's, the sea as it stands at the start */
        L->sea_fd = open(o->sea, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (L->sea_fd < 0 || put_all(L->sea_fd, o->sea_head ? o->sea_head : "", o->sea_head ? strlen(o->sea_head) : 0)
            || sea_record(L, err)) {
            snprintf(err, OSOM_ERRLEN, "record: cannot write %s: %s", o->sea, strerror(errno));
            return -1;
        }
    }
    return 0;
}

/* close the recording (idempotent); 0 or -1 with err */
static int record_close(osom_live *L, char *err)
{
    int rc = 0;
    char e[OSOM_ERRLEN] = "";
    if (L->csv_fd >= 0 && close(L->csv_fd) && !rc) { rc = -1; snprintf(e, sizeof e, "closing %s: %s", L->o.csv, strerror(errno)); }
    if (L->frames_fd >= 0 && close(L->frames_fd) && !rc) { rc = -1; snprintf(e, sizeof e, "closing %s: %s", L->o.frames, strerror(errno)); }
    if (L->sea_fd >= 0 && close(L->sea_fd) && !rc) { rc = -1; snprintf(e, sizeof e, "closing %s: %s", L->o.sea, strerror(errno)); }
    L->csv_fd = L->frames_fd = L->sea_fd = -1;
    if (rc && err) snprintf(err, OSOM_ERRLEN, "%s", e);
    return rc;
}

/* the frame at d's time into f (t, lag, poses, values); sigall: the row's states then signals */
static void make_frame(osom_live *L, double lag, double *f, double *sigall)
{
    osom_data *d = L->d;
    f[0] = d->t; f[1] = lag;
    if (L->nbody) osom_poses(d, d->t, d->y, f + 2);
    for (int i = 0; i < L->o.nsig; i++) f[2 + 12 * L->nbody + i] = sigall[L->sig[i]];
}

/* the blend of a ramp from t0 over ramp s at the frame ending at t1: its share
 * s = (t1 - t0) / ramp, linear, 1 from the ramp's end on (and for ramp 0);
 * a = a0 + s (a1 - a0), d likewise (osom.live's replay blends as this does) */
static double sea_blend(int n, double t0, double ramp, const double *a0, const double *d0, const double *a1,
                        const double *d1, double t1, double *a, double *d)
{
    double sh = ramp > 0 ? (t1 - t0) / ramp : 1.0;
    if (sh >= 1.0) sh = 1.0;
    for (int i = 0; i < n; i++) {
        a[i] = a0[i] + sh * (a1[i] - a0[i]);
        d[i] = d0[i] + sh * (d1[i] - d0[i]);
    }
    return sh;
}

/* the sea for the frame that ends at t1 (under mu): a new ramp starts from
 * the sea as it stands (and is logged, in the room sea_log_room made: rec);
 * the blend as sea_blend.  The solver restarts (the forcing changed).     */
static int sea_frame(osom_live *L, double t1, double *rec)
{
    osom_sea *sea = L->d->m->sea;
    int n = sea->n;
    if (L->sea_state == 1) {
        memcpy(L->a0, sea->amp, (size_t)n * sizeof(double));
        memcpy(L->d0, sea->dir, (size_t)n * sizeof(double));
        L->sea_t0 = L->d->t;
        L->sea_state = 2;
        rec[0] = L->sea_t0; rec[1] = L->sea_ramp;
        memcpy(rec + 2, L->a0, (size_t)n * sizeof(double));
        memcpy(rec + 2 + n, L->d0, (size_t)n * sizeof(double));
        memcpy(rec + 2 + 2 * n, L->a1, (size_t)n * sizeof(double));
        memcpy(rec + 2 + 3 * n, L->d1, (size_t)n * sizeof(double));
        L->nslog++;
    }
    if (sea_blend(n, L->sea_t0, L->sea_ramp, L->a0, L->d0, L->a1, L->d1, t1, L->ab, L->db) >= 1.0) L->sea_state = 0;
    L->d->need_init = 1;
    return osom_sea_retune(sea, L->ab, L->db, L->err);
}

static void *live_thread(void *arg)
{
    osom_live *L = arg;
    osom_data *d = L->d;
    const osom_model *m = d->m;
    int w = L->nrow_w;
    double two[2 * w];
    double frame[L->fsize];
    osom_data_set_poll(d, live_poll, L);
    double t0 = d->t, w0 = now_s();
    long k = 0;                             /* frames since the last rebase */
    /* just in time: frame k+1 (t_k -> t_k+1) is computed from the wall time of t_k+1 less a
     * margin, three times the recent peak of a frame's computation (wake-up included),
     * within [4 ms, one frame]; an input that arrives meanwhile pokes the thread, which
     * then computes the frame at once (not before the wall time of t_k, so simulated time
     * never leads the wall clock by more than one frame, as before)                     */
    double dtw = L->dt / L->o.speed, cpk = 0.0;
    pthread_mutex_lock(&L->mu);
    for (;;) {
        while (L->paused && !L->stop && L->steps == 0) pthread_cond_wait(&L->cv, &L->mu);
        if (L->stop) break;
        /* a resume rebases the clock: paused time is not made up */
        if (L->rebase) { L->rebase = 0; t0 = d->t; k = 0; w0 = now_s(); }
        int stepping = L->paused;
        double begin = 0;
        if (stepping) L->steps--;
        else {
            double margin = fmin(dtw, fmax(0.004, 3.0 * cpk)), t_in = now_s(), due = 0;
            int rc = 0;
            while (!L->stop && !L->paused && rc != ETIMEDOUT) {
                due = L->poke ? w0 + k * dtw : w0 + (k + 1) * dtw - margin;
                struct timespec ts = abs_ts(due);
                rc = pthread_cond_timedwait(&L->cv, &L->mu, &ts);
            }
            if (L->stop) break;
            if (L->paused) continue;
            /* the computation's start: the due time if the thread was waiting for it */
            begin = due > t_in ? due : now_s();
        }
        double t1 = t0 + (k + 1) * L->dt;
        if (t1 > L->o.t_end) t1 = L->o.t_end;
        if (!(t1 > d->t)) { L->done = 1; break; }
        if (L->estop) {
            /* the reference held on the measurement: nothing jumps at the release */
            const double *last = L->rows + (size_t)(L->nrows - 1) * w + 1;
            for (int j = 0; j < L->nfol; j++) {
                int in = L->fol[3 * j];
                L->u_new[in] = (L->u_set[in] ? L->u_new[in] : d->u[in]) + last[L->fol[3 * j + 2]] - last[L->fol[3 * j + 1]];
                L->u_set[in] = 1;
            }
        }
        /* a frame of a sea ramp: the sea as of the last frame kept, put back if the frame is dropped */
        int sea_moved = L->sea_state, sea_state0 = L->sea_state;
        double sea_t00 = L->sea_t0;
        if (sea_moved) {
            double *room = sea_state0 == 1 ? sea_log_room(L) : NULL;   /* a ramp begins: its record */
            if (sea_state0 == 1 && !room) {
                L->failed = 1;
                snprintf(L->err, sizeof L->err, "out of memory for the live run's log of the sea");
                break;
            }
            memcpy(L->ak, m->sea->amp, (size_t)m->sea->n * sizeof(double));
            memcpy(L->dk, m->sea->dir, (size_t)m->sea->n * sizeof(double));
            if (sea_frame(L, t1, room)) {
                L->failed = 1;
                break;
            }
        }
        /* a frame that began a ramp: its record (the log's last) to the recording too */
        int sea_rec = sea_state0 == 1;
        int sea_state1 = L->sea_state;    /* as sea_frame left it: a set_sea during the frame changes it */
        memcpy(L->u_prev, d->u, (size_t)m->ninput * sizeof(double));
        for (int i = 0; i < m->ninput; i++) {
            double v = L->u_set[i] ? L->u_new[i] : d->u[i];
            if (L->rate[i] != 0.0) v += L->rate[i] * (t1 - d->t);
            L->u_set[i] = 0;
            if (v != d->u[i]) osom_data_set_input(d, i, v);
        }
        L->poke = 0;
        pthread_mutex_unlock(&L->mu);
        long nr = 0; double tf = d->t; char err[OSOM_ERRLEN] = "";
        int rc = osom_run(d, t1, t1 - d->t, two, 2, &nr, &tf, err);
        double wall = now_s();
        /* simulated time this frame stands for minus the wall time now */
        double lag = stepping ? NAN : (t1 - t0) - L->o.speed * (wall - w0);
        if (!stepping) cpk = fmax(wall - begin, 0.95 * cpk);   /* decays over ~20 frames */
        int grew = rc == 0 ? grow_rows(L) : 0, rec = 0;
        if (rc == 0 && !grew) {
            memcpy(L->rows + L->nrows * w, two + w, (size_t)w * sizeof(double));
            L->lags[L->nrows - 1] = lag;
            L->nrows++;
            make_frame(L, lag, frame, two + w + 1);
            rec = record(L, two + w, frame, sea_rec, err);
        }
        pthread_mutex_lock(&L->mu);
        if (rc || grew || rec) {
            if (!L->halt || rec) {
                L->failed = 1;
                snprintf(L->err, sizeof L->err, "%s", grew ? "out of memory for the live run's records" : err);
            }
            if (rc || grew) {
                /* the frame under way is not in the records (stopped within it, a solver
                 * failure, no memory to keep it): dropped, as a frame never published, and
                 * the Simulator back to the last frame (the records' last row), its inputs
                 * and its sea, so that the two agree                                      */
                const double *last = L->rows + (size_t)(L->nrows - 1) * w;
                osom_data_set_state(d, last[0], last + 1);
                for (int i = 0; i < m->ninput; i++) osom_data_set_input(d, i, L->u_prev[i]);
                if (sea_moved) {
                    char e[OSOM_ERRLEN];
                    osom_sea_retune(m->sea, L->ak, L->dk, e);   /* the sea's own values: valid */
                    if (sea_rec) L->nslog--;                    /* the ramp's record: not begun */
                    if (L->sea_state == sea_state1) {           /* no new set_sea asked meanwhile */
                        L->sea_state = sea_state0;
                        L->sea_t0 = sea_t00;
                    }
                }
            }
            break;
        }
        k++;
        if (L->count == L->o.queue) { L->head = (L->head + 1) % L->o.queue; L->count--; L->st.dropped++; }
        memcpy(L->ring + (size_t)((L->head + L->count) % L->o.queue) * L->fsize, frame, (size_t)L->fsize * sizeof(double));
        L->count++;
        memcpy(L->latest, frame, (size_t)L->fsize * sizeof(double));
        L->st.frames++;
        L->st.t = d->t;
        if (!stepping) {
            if (lag < 0) L->st.late++;
            if (L->st.frames == 1 || lag < L->st.lag_min) L->st.lag_min = lag;
            if (L->st.frames == 1 || lag > L->st.lag_max) L->st.lag_max = lag;
        }
        pthread_cond_broadcast(&L->fcv);
        if (d->t >= L->o.t_end) { L->done = 1; break; }
    }
    L->st.running = 0;
    pthread_cond_broadcast(&L->fcv);
    pthread_mutex_unlock(&L->mu);
    osom_data_set_poll(d, NULL, NULL);
    return NULL;
}

osom_live *osom_live_start(osom_data *d, const osom_live_opts *o, char *err)
{
    const osom_model *m = d->m;
    if (!(o->speed > 0 && o->speed <= 100)) {
        snprintf(err, OSOM_ERRLEN, "speed = %g is out of range: allowed (0, 100] simulated seconds per wall second", o->speed);
        return NULL;
    }
    if (!(o->fps > 0 && o->fps <= 1000)) {
        snprintf(err, OSOM_ERRLEN, "fps = %g is out of range: allowed (0, 1000] frames per simulated second", o->fps);
        return NULL;
    }
    if (!(o->t_end > d->t)) {
        snprintf(err, OSOM_ERRLEN, "t_end = %g is out of range: allowed (t = %g, inf] s", o->t_end, d->t);
        return NULL;
    }
    if (o->queue < 1 || o->queue > 100000) {
        snprintf(err, OSOM_ERRLEN, "queue = %d is out of range: allowed [1, 100000] frames", o->queue);
        return NULL;
    }
    for (int i = 0; i < o->nsig; i++)
        if (o->sig[i] < 0 || o->sig[i] >= m->nstate + m->nsignal) {
            snprintf(err, OSOM_ERRLEN, "signal index %d is out of range: allowed [0, %d) (states, then signals)",
                     o->sig[i], m->nstate + m->nsignal);
            return NULL;
        }
    osom_live *L = calloc(1, sizeof *L);
    if (!L) goto oom;
    L->d = d; L->o = *o;
    L->csv_fd = L->frames_fd = L->sea_fd = -1;
    /* the paths are the run's own (the heads are written at the start only) */
    L->o.csv = o->csv ? strdup(o->csv) : NULL;
    L->o.frames = o->frames ? strdup(o->frames) : NULL;
    L->o.sea = o->sea ? strdup(o->sea) : NULL;
    if ((o->csv && !L->o.csv) || (o->frames && !L->o.frames) || (o->sea && !L->o.sea)) goto oom;
    L->nbody = osom_model_nbody(m);
    L->fsize = 2 + 12 * L->nbody + o->nsig;
    L->nrow_w = 1 + m->nstate + m->nsignal;
    L->dt = 1.0 / o->fps;
    L->paused = o->paused;
    L->st.running = 1;
    L->sig = calloc((size_t)o->nsig + 1, sizeof(int));
    L->u_new = calloc((size_t)m->ninput + 1, sizeof(double));
    L->u_set = calloc((size_t)m->ninput + 1, 1);
    L->rate = calloc((size_t)m->ninput + 1, sizeof(double));
    L->u_prev = calloc((size_t)m->ninput + 1, sizeof(double));
    L->ring = calloc((size_t)o->queue * L->fsize, sizeof(double));
    L->latest = calloc((size_t)L->fsize, sizeof(double));
    int nsea = d->m->sea ? d->m->sea->n : 0;
    double *sb = calloc(10 * (size_t)nsea + 1, sizeof(double));
    if (sb) {
        L->a0 = sb; L->d0 = sb + nsea; L->a1 = sb + 2 * nsea; L->d1 = sb + 3 * nsea; L->ab = sb + 4 * nsea; L->db = sb + 5 * nsea;
        L->ak = sb + 6 * nsea; L->dk = sb + 7 * nsea; L->ga = sb + 8 * nsea; L->gd = sb + 9 * nsea;
    }
    if (!L->sig || !L->u_new || !L->u_set || !L->rate || !L->u_prev || !L->ring || !L->latest || !sb || grow_rows(L)) goto oom;
    if (nsea) {
        /* the sea's log starts with the sea as it stands (ramp 0); sea_grid's own copy of it */
        const osom_sea *sea = d->m->sea;
        double *r = sea_log_room(L);
        L->sgrid = osom_sea_new(nsea, sea->omega, sea->amp, sea->phase, sea->dir, sea->depth, sea->g, err);
        if (!r || !L->sgrid) goto oom;
        r[0] = d->t; r[1] = 0.0;
        for (int k = 0; k < 2; k++) {
            memcpy(r + 2 + (2 * k) * (size_t)nsea, sea->amp, (size_t)nsea * sizeof(double));
            memcpy(r + 2 + (2 * k + 1) * (size_t)nsea, sea->dir, (size_t)nsea * sizeof(double));
        }
        L->nslog = 1;
    }
    if (o->nsig) memcpy(L->sig, o->sig, (size_t)o->nsig * sizeof(int));   /* sig may be NULL with nsig 0 */
    L->o.sig = L->sig;
    /* the first row: where the run starts */
    L->rows[0] = d->t;
    memcpy(L->rows + 1, d->y, (size_t)m->nstate * sizeof(double));
    osom_rhs(d, d->t, d->y, NULL, L->rows + 1 + m->nstate);
    L->nrows = 1;
    if (record_open(L, err)) {
        osom_live_free(L);
        return NULL;
    }
    pthread_mutex_init(&L->mu, NULL);
    pthread_mutex_init(&L->gmu, NULL);
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_cond_init(&L->cv, &ca);
    pthread_cond_init(&L->fcv, &ca);
    pthread_condattr_destroy(&ca);
    if (pthread_create(&L->thread, NULL, live_thread, L)) {
        snprintf(err, OSOM_ERRLEN, "cannot start the live run's thread");
        osom_live_free(L);
        return NULL;
    }
    L->started = 1;
    return L;
oom:
    snprintf(err, OSOM_ERRLEN, "out of memory starting a live run");
    osom_live_free(L);
    return NULL;
}

static int in_list(int i, const int *v, int n)
{
    for (int k = 0; k < n; k++)
        if (v[k] == i) return 1;
    return 0;
}

/* a new input (under mu): the waiting thread computes the next frame now */
static void poke(osom_live *L)
{
    L->poke = 1;
    pthread_cond_broadcast(&L->cv);
}

int osom_live_set_input(osom_live *L, int i, double v)
{
    pthread_mutex_lock(&L->mu);
    int held = L->estop && (in_list(i, L->hold, L->nhold) || in_list(i, L->zero, L->nzero));
    if (!held) { L->u_new[i] = v; L->u_set[i] = 1; poke(L); }
    pthread_mutex_unlock(&L->mu);
    return held;
}

int osom_live_set_rate(osom_live *L, int i, double rate)
{
    pthread_mutex_lock(&L->mu);
    int held = L->estop;
    if (!held) { L->rate[i] = rate; poke(L); }
    pthread_mutex_unlock(&L->mu);
    return held;
}

int osom_live_estop(osom_live *L, int on, int nhold, const int *hold, int nzero, const int *zero, int nfol,
                    const int *fol)
{
    const osom_model *m = L->d->m;
    int ni = m->ninput, nv = m->nstate + m->nsignal;
    for (int k = 0; k < nhold; k++) if (hold[k] < 0 || hold[k] >= ni) return -1;
    for (int k = 0; k < nzero; k++) if (zero[k] < 0 || zero[k] >= ni) return -1;
    for (int k = 0; k < 3 * nfol; k++) if (fol[k] < 0 || fol[k] >= (k % 3 ? nv : ni)) return -1;
    int *h = NULL, *z = NULL, *f = NULL;
    if (on) {
        h = malloc(((size_t)nhold + 1) * sizeof(int));
        z = malloc(((size_t)nzero + 1) * sizeof(int));
        f = malloc((3 * (size_t)nfol + 1) * sizeof(int));
        if (!h || !z || !f) { free(h); free(z); free(f); return -1; }
        memcpy(h, hold, (size_t)nhold * sizeof(int));
        memcpy(z, zero, (size_t)nzero * sizeof(int));
        memcpy(f, fol, 3 * (size_t)nfol * sizeof(int));
    }
    pthread_mutex_lock(&L->mu);
    if (on && !L->estop) {
        L->estop = 1;
        free(L->hold); free(L->zero); free(L->fol);
        L->hold = h; L->zero = z; L->fol = f; h = z = f = NULL;
        L->nhold = nhold; L->nzero = nzero; L->nfol = nfol;
        for (int i = 0; i < ni; i++) L->rate[i] = 0.0;       /* the levers let go */
        for (int k = 0; k < nhold; k++) { L->u_new[L->hold[k]] = 1.0; L->u_set[L->hold[k]] = 1; }
        for (int k = 0; k < nzero; k++) { L->u_new[L->zero[k]] = 0.0; L->u_set[L->zero[k]] = 1; }
        poke(L);
    } else if (!on && L->estop) {
        /* released: the valves back under their controllers, the levers at rest */
        L->estop = 0;
        for (int k = 0; k < L->nhold; k++) { L->u_new[L->hold[k]] = 0.0; L->u_set[L->hold[k]] = 1; }
        poke(L);
    }
    pthread_mutex_unlock(&L->mu);
    free(h); free(z); free(f);
    return 0;
}

int osom_live_set_sea(osom_live *L, const double *amp, const double *dir, double ramp, char *err)
{
    osom_sea *sea = L->d->m->sea;
    if (!sea) { snprintf(err, OSOM_ERRLEN, "the run has no sea to change (a calm-water case has no wave components)"); return -1; }
    if (L->d->m->hydro) {
        snprintf(err, OSOM_ERRLEN, "the sea cannot change while running with a hydrodynamic database (hydro='bem' binds "
                 "the wave excitation to the sea's amplitudes at the build)");
        return -1;
    }
    if (!(ramp >= 0 && ramp <= 1e6)) { snprintf(err, OSOM_ERRLEN, "ramp = %g is out of range: allowed [0, 1e6] s", ramp); return -1; }
    if (osom_sea_retune_check(sea, amp, dir, err)) return -1;   /* the retune's own check, at the ask */
    pthread_mutex_lock(&L->mu);
    memcpy(L->a1, amp, (size_t)sea->n * sizeof(double));
    memcpy(L->d1, dir, (size_t)sea->n * sizeof(double));
    L->sea_ramp = ramp;
    L->sea_state = 1;
    pthread_mutex_unlock(&L->mu);
    return 0;
}

int osom_live_sea_size(const osom_live *L) { return L->d->m->sea ? L->d->m->sea->n : 0; }

int osom_live_sea_grid(osom_live *L, double t, double x0, double dx, int nx, double y0, double dy, int ny, double *eta)
{
    const osom_sea *sea = L->d->m->sea;
    if (!sea) return -1;
    /* the grid's own buffers under gmu (callers in several threads); the run's mutex mu
     * only while the sea's log is read (the thread logs the ramps under mu): the grid,
     * n components at nx ny points, is summed without holding up the run's frames     */
    pthread_mutex_lock(&L->gmu);
    pthread_mutex_lock(&L->mu);
    /* the sea of the frame ending at t: the last record begun before t (the start's for
     * t at or before it), blended at t (sgrid, retuned to it: valid values)         */
    size_t w = sea_rec_size(L), n = (size_t)sea->n;
    long r = 0;
    while (r + 1 < L->nslog && L->slog[(size_t)(r + 1) * w] < t) r++;
    const double *rec = L->slog + (size_t)r * w;
    sea_blend(sea->n, rec[0], rec[1], rec + 2, rec + 2 + n, rec + 2 + 2 * n, rec + 2 + 3 * n, t, L->ga, L->gd);
    pthread_mutex_unlock(&L->mu);
    char e[OSOM_ERRLEN];
    osom_sea_retune(L->sgrid, L->ga, L->gd, e);
    osom_sea_elevation_grid(L->sgrid, t, x0, dx, nx, y0, dy, ny, eta);
    pthread_mutex_unlock(&L->gmu);
    return 0;
}

void osom_live_pause(osom_live *L)
{
    pthread_mutex_lock(&L->mu);
    L->paused = 1;
    pthread_cond_broadcast(&L->cv);
    pthread_mutex_unlock(&L->mu);
}

void osom_live_resume(osom_live *L)
{
    pthread_mutex_lock(&L->mu);
    if (L->paused) { L->paused = 0; L->steps = 0; L->rebase = 1; }
    pthread_cond_broadcast(&L->cv);
    pthread_mutex_unlock(&L->mu);
}

void osom_live_step(osom_live *L)
{
    pthread_mutex_lock(&L->mu);
    if (L->paused) L->steps++;
    pthread_cond_broadcast(&L->cv);
    pthread_mutex_unlock(&L->mu);
}

int osom_live_stop(osom_live *L, char *err)
{
    if (L->started && !L->joined) {
        pthread_mutex_lock(&L->mu);
        L->stop = 1;
        L->halt = 1;
        pthread_cond_broadcast(&L->cv);
        pthread_mutex_unlock(&L->mu);
        pthread_join(L->thread, NULL);
        L->joined = 1;
        char e[OSOM_ERRLEN];
        if (record_close(L, e) && !L->failed) { L->failed = 1; snprintf(L->err, sizeof L->err, "%s", e); }
    }
    if (L->failed && err) snprintf(err, OSOM_ERRLEN, "%s", L->err);
    return L->failed ? -1 : 0;
}

int osom_live_pop(osom_live *L, double *buf, int max)
{
    pthread_mutex_lock(&L->mu);
    int n = 0;
    while (n < max && L->count > 0) {
        memcpy(buf + (size_t)n * L->fsize, L->ring + (size_t)L->head * L->fsize, (size_t)L->fsize * sizeof(double));
        L->head = (L->head + 1) % L->o.queue;
        L->count--;
        n++;
    }
    pthread_mutex_unlock(&L->mu);
    return n;
}

int osom_live_latest(osom_live *L, double *buf)
{
    pthread_mutex_lock(&L->mu);
    int have = L->st.frames > 0;
    if (have) memcpy(buf, L->latest, (size_t)L->fsize * sizeof(double));
    pthread_mutex_unlock(&L->mu);
    return have;
}

long osom_live_wait(osom_live *L, long seen, double timeout)
{
    struct timespec ts = abs_ts(now_s() + (timeout > 0 ? timeout : 0));
    pthread_mutex_lock(&L->mu);
    int rc = 0;
    while (L->st.frames <= seen && L->st.running && rc != ETIMEDOUT) rc = pthread_cond_timedwait(&L->fcv, &L->mu, &ts);
    long n = L->st.frames;
    pthread_mutex_unlock(&L->mu);
    return n;
}

void osom_live_stats_get(osom_live *L, osom_live_stats *s)
{
    pthread_mutex_lock(&L->mu);
    *s = L->st;
    s->paused = L->paused;
    s->estop = L->estop;
    s->sea_ramp = L->sea_state != 0;
    pthread_mutex_unlock(&L->mu);
}

const double *osom_live_rows(const osom_live *L, long *nrows) { *nrows = L->nrows; return L->rows; }
const double *osom_live_lags(const osom_live *L, long *n) { *n = L->nrows - 1; return L->lags; }

void osom_live_free(osom_live *L)
{
    if (!L) return;
    if (L->started) {
        osom_live_stop(L, NULL);
        pthread_mutex_destroy(&L->mu);
        pthread_mutex_destroy(&L->gmu);
        pthread_cond_destroy(&L->cv);
        pthread_cond_destroy(&L->fcv);
    }
    free(L->sig); free(L->u_new); free(L->u_set); free(L->rate); free(L->u_prev); free(L->ring); free(L->latest);
    free(L->rows); free(L->lags);
    record_close(L, NULL);
    free(L->hold); free(L->zero); free(L->fol); free(L->a0); free(L->line); free(L->slog);
    osom_sea_free(L->sgrid);
    free((char *)L->o.csv); free((char *)L->o.frames); free((char *)L->o.sea);
    free(L);
}
