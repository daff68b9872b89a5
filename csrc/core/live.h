/* live.h - a paced run: the solver in its own thread in step with the wall
 * clock (speed, pause, resume, single step, stop), the operator's inputs at
 * each frame, the frames (time, lag, poses, chosen values) in a bounded queue
 * that drops its oldest when full, and a latest-frame slot.                */
/* Frame k is at simulated time t_k = t0 + k/fps.  The thread waits until the
 * wall clock reaches the frame's start, w_k = w0 + (t_k - t0)/speed (rebased
 * at every resume), applies the inputs and lever rates set since, advances
 * the solver to t_{k+1} and publishes it.  Its lag is the simulated time it
 * stands for minus the wall time it is published at, in simulated seconds:
 * (t_{k+1} - t0) - speed (w_pub - w0), up to one frame interval minus the
 * compute time; negative (late, a missed frame) when the solver took over one
 * frame interval.  A slow consumer never slows the solver.
 *
 * While it runs the thread owns d (osom_data); the functions below are the
 * only way to reach it and are safe from any thread.                        */
#ifndef OSOM_LIVE_H
#define OSOM_LIVE_H

#include "sim.h"

typedef struct osom_live osom_live;

typedef struct {
    double speed;        /* simulated seconds per wall second, (0, 100]          */
    double fps;          /* frames per simulated second, (0, 1000]               */
    double t_end;        /* stop at this simulated time (INFINITY: never)        */
    int    queue;        /* frames the queue holds, [1, 100000]                  */
    int    nsig;         /* states or signals published with each frame          */
    const int *sig;      /* their indices (copied): states first, then signals   */
    int    paused;       /* start paused                                         */
    /* recording (each NULL: none): csv, the records (t, states, signals) as
     * CSV rows after the text csv_head, one write() a row (%.17g: bit for
     * bit); frames, each published frame's doubles (native order) after the
     * text frames_head; on_frame(frame_ctx, d, t, y, err), when set, after
     * every frame (the caller's scene export: the same streaming VTF as a
     * batch run's, osom_run's frame callback).  A killed session leaves
     * whole rows and frames (but a last one torn by a write the kernel cut
     * short).                                                              */
    const char *csv, *csv_head, *frames, *frames_head;
    int (*on_frame)(void *ctx, osom_data *d, double t, const double *y, char *err);
    void *frame_ctx;
    /* sea (NULL: none; a run with a sea only), the sea's changes after the
     * text sea_head: records of 2 + 4 n doubles (native order, one write()
     * each; n = osom_live_sea_size), t0, ramp, a0, d0, a1, d1: from t0 the
     * sea blends from amplitudes a0 and directions d0 to a1, d1 over ramp
     * s, the frame ending at t1 > t0 having a0 + s (a1 - a0) with s =
     * min(1, (t1 - t0) / ramp) (1 when ramp is 0), until the next record.
     * The first, at the start, is the sea as it stands (ramp 0, a1 = a0);
     * then one for each frame that began a ramp, with that frame.          */
    const char *sea, *sea_head;
} osom_live_opts;

typedef struct {
    long   frames;       /* frames computed                                      */
    long   dropped;      /* frames the queue dropped (the consumer fell behind)  */
    long   late;         /* frames published later than their time (lag < 0)     */
    double lag_min, lag_max;   /* s of simulated time                            */
    double t;            /* simulated time of the last frame                     */
    int    running, paused;
    int    estop;        /* the emergency stop is on                             */
    int    sea_ramp;     /* a change of the sea state is under way               */
} osom_live_stats;

/* the size of one frame in doubles: t, lag, nbody x 12 pose, nsig signals */
int osom_live_frame_size(const osom_live *L);

/* Start a paced run of d from its current time.  NULL with err set. */
osom_live *osom_live_start(osom_data *d, const osom_live_opts *o, char *err);
/* input i to v at the next frame; rate: input i changes by rate x frame
 * interval at each frame (a lever), 0 to hold.  Both return 1 (nothing
 * done) during an emergency stop for the inputs it holds (every rate), else 0. */
int osom_live_set_input(osom_live *L, int i, double v);
int osom_live_set_rate(osom_live *L, int i, double rate);
/* The emergency stop on (on = 1) or released (0), from the next frame.  On:
 * every lever rate to 0, the nhold inputs hold[] to 1 (the 4/3 valves'
 * "hold": spools centred), the nzero inputs zero[] to 0 (the winch speed),
 * and at every frame input fol[3k] moved by (value fol[3k+2] - value
 * fol[3k+1]) of the last record (indices into states then signals): a
 * controller's reference offset, so its reference follows its measurement
 * and nothing jumps at the release.  Released: hold[] back to 0; the rates
 * and zero[] stay 0 (the levers at rest).  -1 on a bad index (nothing done). */
int osom_live_estop(osom_live *L, int on, int nhold, const int *hold, int nzero, const int *zero, int nfol,
                    const int *fol);
/* The sea state changed while running: the sea's component amplitudes and
 * directions (osom_live_sea_size of each) blended linearly in simulated time
 * from the sea as it stands at the next frame to amp, dir over ramp s, one
 * step a frame (the frequencies, phases and wave numbers stay; the solver
 * restarts each frame of the ramp).  -1 with err when the run has no sea, a
 * hydrodynamic database (its excitation is bound to the amplitudes), a ramp
 * outside [0, 1e6] s or a bad value. */
int osom_live_set_sea(osom_live *L, const double *amp, const double *dir, double ramp, char *err);
int osom_live_sea_size(const osom_live *L);
/* The run's wave elevation on a regular grid at time t (osom_sea_elevation_grid:
 * x_i = x0 + i dx, y_j = y0 + j dy into eta[j nx + i]) with the sea of the
 * frame ending at t however late it is asked: the ramps the thread has begun
 * (the records of opts.sea, kept for this) blended at t as the thread blends
 * them, so a frame's own sea (after its frame, a later t: as far as the
 * ramps begun so far take it).  -1 when the run has no sea (eta untouched). */
int osom_live_sea_grid(osom_live *L, double t, double x0, double dx, int nx, double y0, double dy, int ny, double *eta);
void osom_live_pause(osom_live *L);
void osom_live_resume(osom_live *L);
/* paused: compute one frame now */
void osom_live_step(osom_live *L);
/* stop within the solver step under way and join the thread (idempotent);
 * -1 if the solver failed (err set), else 0 */
int osom_live_stop(osom_live *L, char *err);
/* up to max frames from the queue, oldest first, into buf; returns how many */
int osom_live_pop(osom_live *L, double *buf, int max);
/* the latest frame into buf: 1, or 0 when there is none yet */
int osom_live_latest(osom_live *L, double *buf);
/* wait up to timeout s for a frame newer than `seen` frames; the count now */
long osom_live_wait(osom_live *L, long seen, double timeout);
void osom_live_stats_get(osom_live *L, osom_live_stats *s);
/* after stop: the records (one row a frame, t0 first: t, states, signals) and
 * each frame's lag (nrows - 1 of them) */
const double *osom_live_rows(const osom_live *L, long *nrows);
const double *osom_live_lags(const osom_live *L, long *n);
/* stop and free (NULL is fine) */
void osom_live_free(osom_live *L);

#endif
