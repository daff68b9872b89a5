/* waves.h - irregular seas: a seeded random generator, wave spectra, their
 * discretisation into components, directional spreading, dispersion, and
 * the surface elevation and dynamic pressure of the resulting sea. */
/* Everything here is a pure function of its arguments (no globals, no
 * rand()).  Only osom_sea_new allocates; it is meant to be called once at
 * model build.  The osom_sea_* evaluators allocate nothing, write only their
 * output arrays and may be called from several threads on one osom_sea.
 * Functions returning int return 0 on success and -1 on bad input, with a
 * message naming the parameter and its allowed range in err (at least
 * OSOM_ERRLEN bytes, may be NULL).
 *
 * Frames and signs (DESIGN.md, Fossen's NED):
 *   x north, y east, z DOWN; z = 0 is the mean free surface, z > 0 below it.
 *   eta is the surface elevation, positive UP (the surface is at z = -eta).
 *   A component of angular frequency w (rad/s), amplitude a (m), phase phi
 *   (rad) and direction theta (rad) travels TOWARDS theta, measured from
 *   north (x) towards east (y) ("going-to" direction):
 *
 *     eta(x, y, t) = sum_i a_i cos(w_i t - k_i (x cos theta_i + y sin theta_i) + phi_i)
 *     p(x, y, z, t) = rho g sum_i a_i f_i(z) cos(same argument)
 *
 *   p is the linear dynamic pressure (gauge, the hydrostatic rho g z not
 *   included); f(z) = exp(-k z) in deep water and
 *   cosh(k (h - z)) / cosh(k h) at finite depth h.  So p(z = 0) = rho g eta.
 *   Outside the fluid's linear range z is clamped: z < 0 (above the mean
 *   surface, inside a crest) is evaluated at z = 0, and z > h at the bed.
 *   The thesis writes sin(w t - k x + eps) (eq. 4.1); that is this
 *   convention with phi = eps - pi/2, so its statistics are the same.
 */
#ifndef OSOM_WAVES_H
#define OSOM_WAVES_H

#include <stdint.h>
#include "base/comp.h"              /* OSOM_ERRLEN */

/* ---- rng.c: seeded generator ------------------------------------------------
 * xoshiro256** (Blackman & Vigna 2018) with its state filled by SplitMix64
 * from a 64-bit seed.  Integer arithmetic only, so a seed gives the same
 * numbers, bit for bit, on every platform and compiler.                     */

typedef struct {
    uint64_t s[4];             /* xoshiro256** state (never all zero)        */
} osom_rng;

/* One SplitMix64 step: advance *x and return the next output. */
uint64_t osom_splitmix64(uint64_t *x);

/* Seed: s[0..3] = the first four SplitMix64 outputs from x = seed. */
void osom_rng_seed(osom_rng *r, uint64_t seed);

/* Next 64-bit output of xoshiro256**. */
uint64_t osom_rng_next(osom_rng *r);

/* Uniform double in [0, 1): the top 53 bits of osom_rng_next times 2^-53. */
double osom_rng_uniform(osom_rng *r);

/* Jump ahead 2^128 steps: an independent stream for 2^128 draws. */
void osom_rng_jump(osom_rng *r);

/* ---- waves.c: spectra ------------------------------------------------------- */

#define OSOM_WAVE_G 9.81       /* gravity of the wave model (m/s^2), = OSOM_G */

/* JONSWAP, DNV-RP-C205 form (one-sided, m^2 s/rad):
 *   S(w) = A_g (5/16) Hs^2 wp^4 w^-5 exp(-1.25 (w/wp)^-4) gamma^exp(-(w-wp)^2/(2 s^2 wp^2))
 *   A_g = 1 - 0.287 ln(gamma), s = 0.07 for w <= wp and 0.09 above,
 *   wp = 2 pi / Tp.  gamma = 1 is Pierson-Moskowitz.  S = 0 for w <= 0.
 *   No argument checks (see osom_spectrum_check).                            */
double osom_jonswap(double w, double hs, double tp, double gamma);

enum { OSOM_SPEC_JONSWAP = 0, OSOM_SPEC_TABLE = 1 };

/* A wave spectrum: JONSWAP/PM, or a table interpolated linearly (0 outside). */
typedef struct {
    int           kind;        /* OSOM_SPEC_JONSWAP or OSOM_SPEC_TABLE        */
    double        hs, tp, gamma; /* JONSWAP: m, s, - (gamma in [1, 20])       */
    int           n;           /* table: number of points (>= 2)              */
    const double *w;           /* table: frequencies, strictly increasing, >= 0 (n) */
    const double *s;           /* table: spectral density, >= 0, m^2 s/rad (n) */
} osom_spectrum;

/* Check a spectrum's parameters (ranges, NaN, table order). */
int osom_spectrum_check(const osom_spectrum *sp, char *err);

/* S(w) of a spectrum (m^2 s/rad). */
double osom_spectrum_eval(const osom_spectrum *sp, double w);

/* Spectral moment m_order = int_{w_lo}^{w_hi} w^order S(w) dw, order 0..4.
 * JONSWAP: composite Simpson in ln(w) on each side of the peak (the sigma
 * switch), 4096 panels a side; tables: Simpson per table segment, exact for
 * order <= 2.  m0 is the variance of the surface elevation.                   */
double osom_spectrum_moment(const osom_spectrum *sp, double w_lo, double w_hi, int order);

/* Significant wave height of a band: Hs = 4 sqrt(m0). */
double osom_spectrum_hs(const osom_spectrum *sp, double w_lo, double w_hi);

/* ---- waves.c: directional spreading ------------------------------------------ */

enum { OSOM_SPREAD_NONE = 0, OSOM_SPREAD_COS2S = 1, OSOM_SPREAD_COSN = 2 };

/* Spreading function D(dtheta), dtheta = theta - theta0 (rad), normalised
 * so that its integral over its support is 1:
 *   COS2S: D = 2^(2s-1)/pi * Gamma(s+1)^2 / Gamma(2s+1) * cos^(2s)(dtheta/2), |dtheta| <= pi;
 *   COSN:  D = Gamma(n/2+1) / (sqrt(pi) Gamma(n/2+1/2)) * cos^n(dtheta), |dtheta| < pi/2, else 0.
 * dtheta is wrapped to (-pi, pi].  param = s or n (> 0).                      */
double osom_spreading(int kind, double param, double dtheta);

/* ---- waves.c: dispersion ----------------------------------------------------- */

/* Wave number k (rad/m) of angular frequency w >= 0: deep water k = w^2/g
 * when depth <= 0 or is infinite; otherwise the root of w^2 = g k tanh(k h),
 * by safeguarded Newton in x = k h from a bracket, to machine precision.     */
double osom_wave_number(double w, double depth, double g);

/* ---- waves.c: discretisation ---------------------------------------------------- */

enum {
    OSOM_DISC_EQUAL = 0,        /* nw equal bins of width dw = (w_hi - w_lo)/nw; w at the
                                   bin centre or uniform in the bin; a = sqrt(2 S(w) dw) */
    OSOM_DISC_EQUAL_ENERGY = 1, /* nw bins of equal m0; w at the bin's energy centroid
                                   (m1/m0 of the bin) or uniform in the bin; a = sqrt(2 m0/nw) */
    OSOM_DISC_NODES = 2         /* the public OSOM model's layout: w_i = w_lo + i dw,
                                   dw = (w_hi - w_lo)/(nw - 1), i = 0..nw-1 (both ends),
                                   a = sqrt(2 S(w_i) dw); random_frequency is ignored   */
};

/* How to turn a spectrum into components. */
typedef struct {
    int      method;           /* OSOM_DISC_*                                   */
    int      nw;               /* frequency components (>= 1; NODES >= 2)       */
    double   w_lo, w_hi;       /* band (rad/s), 0 <= w_lo < w_hi < inf           */
    int      random_frequency; /* 1: each component's w uniform in its bin       */
    int      spreading;        /* OSOM_SPREAD_*; NONE = long-crested (nd = 1)     */
    double   spread;           /* s (COS2S) or n (COSN), in (0, 1000]             */
    int      nd;               /* directions (>= 1) when spreading               */
    double   heading;          /* mean direction theta0 (rad), going-to          */
    uint64_t seed;             /* generator seed                                 */
} osom_wave_opts;

/* Number of components osom_waves_discretise writes: nw * nd (nd = 1 when
 * long-crested), or -1 if the options are bad. */
long osom_waves_count(const osom_wave_opts *o, char *err);

/* Discretise sp into osom_waves_count(o) components, written in the order
 * c = i * nd + j (frequency bin i, direction j): omega (rad/s), amplitude
 * (m), phase in [0, 2 pi), direction (rad).
 * Directions: nd equal bins over |theta - theta0| <= pi (COS2S) or < pi/2
 * (COSN), at the bin centres, weights W_j = D(theta_j) / sum_m D(theta_m),
 * so sum_j W_j = 1 and the components' energy sum a^2/2 does not depend on
 * the spreading; component (i, j) has amplitude a_i sqrt(W_j).
 * Randomness: one generator seeded with o->seed gives the phases, one
 * uniform per component in the order c, phase = 2 pi u; a copy jumped by
 * osom_rng_jump gives the random frequencies, one uniform per component in
 * the order c (each component its own frequency inside its bin).            */
int osom_waves_discretise(const osom_spectrum *sp, const osom_wave_opts *o, double *omega,
                          double *amplitude, double *phase, double *direction, char *err);

/* ---- waves.c: the sea (evaluation) -------------------------------------------- */

/* Components ready for evaluation.  Immutable once built (but for
 * osom_sea_retune); several threads may evaluate one sea at once.           */
typedef struct osom_sea_s {
    int     n;                 /* number of components                          */
    double  depth;             /* water depth h (m); INFINITY = deep water       */
    double  g;                 /* gravity (m/s^2)                                */
    double *omega;             /* angular frequency (rad/s)           (n)        */
    double *amp;               /* amplitude (m)                       (n)        */
    double *phase;             /* phase (rad)                         (n)        */
    double *dir;               /* direction, going-to (rad)           (n)        */
    double *k;                 /* wave number (rad/m)                 (n)        */
    double *kx, *ky;           /* k cos(dir), k sin(dir) (rad/m)      (n each)   */
    double *e2kh;              /* exp(-2 k h) (0 in deep water)       (n)        */
    double  amp_sum;           /* sum of the amplitudes: no elevation exceeds it */
    double  k_max;             /* the largest wave number (rad/m)                */
} osom_sea;

/* Build a sea from n >= 1 components (copied; k, kx, ky, e2kh derived).
 * depth: INFINITY for deep water, else a finite h > 0.  omega >= 0,
 * amplitude >= 0, phase and direction finite, g > 0.  Returns NULL on bad
 * input (message in err) or when out of memory.                             */
osom_sea *osom_sea_new(int n, const double *omega, const double *amplitude, const double *phase,
                       const double *direction, double depth, double g, char *err);

/* The one change of a built sea: new amplitudes and directions for its n
 * components (same frequencies, phases, wave numbers; kx, ky and amp_sum
 * derived again), for a sea state changed while running (core/live.c).
 * Only while no one evaluates the sea.  -1 on bad input (nothing changed). */
int osom_sea_retune(osom_sea *s, const double *amplitude, const double *direction, char *err);
/* osom_sea_retune's check of its arguments alone (nothing changed): 0, or -1
 * with err naming the first bad amplitude or direction                     */
int osom_sea_retune_check(const osom_sea *s, const double *amplitude, const double *direction, char *err);

/* Free a sea (NULL is fine). */
void osom_sea_free(osom_sea *s);

/* Variance of the components' elevation, m0 = sum a^2 / 2 (m^2). */
double osom_sea_m0(const osom_sea *s);

/* Surface elevation at one point and time (m). */
/* Elevation on a regular grid, x_i = x0 + i dx (i < nx), y_j = y0 + j dy (j < ny),
 * into eta[j nx + i]: the same sum as osom_sea_elevation, factorised (the phase
 * is linear on the grid), O(n (nx + ny)) cosines instead of O(n nx ny). */
void osom_sea_elevation_grid(const osom_sea *s, double t, double x0, double dx, int nx, double y0, double dy,
                             int ny, double *eta);
double osom_sea_elevation(const osom_sea *s, double x, double y, double t);

/* Dynamic pressure at one point (z down, m) and time (Pa), density rho. */
double osom_sea_pressure(const osom_sea *s, double x, double y, double z, double t, double rho);

/* Many points, one time: the vessel's right-hand side (panel points) and the
 * wave carpet.  eta[i] = elevation at (x[i], y[i]); p[i] = pressure at
 * (x[i], y[i], z[i]).  eta or p may be NULL; z may be NULL (all at z = 0).  */
void osom_sea_eval_at(const osom_sea *s, double t, long n, const double *x, const double *y,
                      const double *z, double rho, double *eta, double *p);

/* Many points, each with its own time t[i] (records, vectorised Python).
 * z may be NULL (surface, p = rho g eta); eta or p may be NULL.             */
void osom_sea_eval_points(const osom_sea *s, long n, const double *x, const double *y,
                          const double *z, const double *t, double rho, double *eta, double *p);

#endif
