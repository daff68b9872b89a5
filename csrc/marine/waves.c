/* waves.c - wave spectra, discretisation, spreading, dispersion and the
 * elevation and dynamic pressure of a sea of linear components.
 * Formulas and conventions are in waves.h.  Written from DNV-RP-C205 and
 * linear (Airy) wave theory, not from the thesis's listings (section 4.6.2,
 * whose JONSWAP sigma switch compares w with wp/w).                         */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "waves.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define JONSWAP_GAMMA_MAX 20.0     /* A_g = 1 - 0.287 ln(gamma) > 0 needs gamma < 32.6 */
#define SPREAD_MAX 1000.0
#define NW_MAX 1000000
#define ND_MAX 10000
#define SIMPSON_PANELS 4096         /* per side of the peak (even)               */
#define WALK_PANELS 65536           /* fine grid of the equal-energy walk         */

static int fail(char *err, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, OSOM_ERRLEN, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* ---- spectra ------------------------------------------------------------------ */

double osom_jonswap(double w, double hs, double tp, double gamma)
{
    if (!(w > 0)) return 0.0;
    const double wp = 2.0 * M_PI / tp;
    const double r = wp / w;                /* (w/wp)^-1 */
    const double r4 = (r * r) * (r * r);
    if (1.25 * r4 > 745.0) return 0.0;      /* exp underflows; avoids inf * 0 below */
    const double sig = w <= wp ? 0.07 : 0.09;
    const double d = (w - wp) / (sig * wp);
    const double ag = 1.0 - 0.287 * log(gamma);
    /* (5/16) Hs^2 wp^4 w^-5 = (5/16) Hs^2 r^5 / wp */
    const double pm = (5.0 / 16.0) * hs * hs * (r4 * r) / wp * exp(-1.25 * r4);
    return ag * pm * pow(gamma, exp(-0.5 * d * d));
}

int osom_spectrum_check(const osom_spectrum *sp, char *err)
{
    if (!sp) return fail(err, "spectrum is NULL");
    if (sp->kind == OSOM_SPEC_JONSWAP) {
        if (!(sp->hs > 0) || !isfinite(sp->hs))
            return fail(err, "hs = %g is out of range: allowed (0, inf) m", sp->hs);
        if (!(sp->tp > 0) || !isfinite(sp->tp))
            return fail(err, "tp = %g is out of range: allowed (0, inf) s", sp->tp);
        if (!(sp->gamma >= 1 && sp->gamma <= JONSWAP_GAMMA_MAX))
            return fail(err, "gamma = %g is out of range: allowed [1, %g] (1 = Pierson-Moskowitz)",
                        sp->gamma, JONSWAP_GAMMA_MAX);
        return 0;
    }
    if (sp->kind != OSOM_SPEC_TABLE) return fail(err, "spectrum kind %d is unknown: allowed 0 (JONSWAP), 1 (table)", sp->kind);
    if (sp->n < 2 || !sp->w || !sp->s)
        return fail(err, "spectrum table has %d points: allowed at least 2", sp->n);
    for (int i = 0; i < sp->n; i++) {
        if (!isfinite(sp->w[i]) || sp->w[i] < 0)
            return fail(err, "omega_table[%d] = %g is out of range: allowed [0, inf) rad/s", i, sp->w[i]);
        if (!isfinite(sp->s[i]) || sp->s[i] < 0)
            return fail(err, "S_table[%d] = %g is out of range: allowed [0, inf) m^2 s/rad", i, sp->s[i]);
        if (i > 0 && !(sp->w[i] > sp->w[i - 1]))
            return fail(err, "omega_table[%d] = %g must be greater than omega_table[%d] = %g (strictly increasing)",
                        i, sp->w[i], i - 1, sp->w[i - 1]);
    }
    return 0;
}

static double table_eval(const osom_spectrum *sp, double w)
{
    const double *x = sp->w;
    int n = sp->n;
    if (!(w >= x[0]) || !(w <= x[n - 1])) return 0.0;
    int lo = 0, hi = n - 1;                 /* x[lo] <= w <= x[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (x[mid] <= w) lo = mid;
        else hi = mid;
    }
    double f = (w - x[lo]) / (x[hi] - x[lo]);
    return sp->s[lo] + f * (sp->s[hi] - sp->s[lo]);
}

double osom_spectrum_eval(const osom_spectrum *sp, double w)
{
    if (sp->kind == OSOM_SPEC_TABLE) return table_eval(sp, w);
    return osom_jonswap(w, sp->hs, sp->tp, sp->gamma);
}

static double ipow(double w, int order)
{
    double r = 1.0;
    for (int i = 0; i < order; i++) r *= w;
    return r;
}

/* composite Simpson of w^order S(w) over [a, b] in u = ln w (dw = w du) */
static double simpson_log(const osom_spectrum *sp, double a, double b, int order)
{
    if (!(b > a) || !(a > 0)) return 0.0;
    const int n = SIMPSON_PANELS;
    const double la = log(a), h = (log(b) - la) / n;
    double sum = 0.0;
    for (int i = 0; i <= n; i++) {
        double w = i == 0 ? a : (i == n ? b : exp(la + i * h));
        double f = osom_spectrum_eval(sp, w) * ipow(w, order) * w;
        sum += f * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    return sum * h / 3.0;
}

double osom_spectrum_moment(const osom_spectrum *sp, double w_lo, double w_hi, int order)
{
    if (!(w_hi > w_lo) || order < 0 || order > 4) return 0.0;
    if (w_lo < 0) w_lo = 0;
    if (sp->kind == OSOM_SPEC_TABLE) {
        /* Simpson on each segment (clipped to the band): exact for a linear S
         * times w^order with order <= 2 (a cubic at most) */
        double sum = 0.0;
        for (int i = 0; i + 1 < sp->n; i++) {
            double a = fmax(sp->w[i], w_lo), b = fmin(sp->w[i + 1], w_hi);
            if (!(b > a)) continue;
            double m = 0.5 * (a + b);
            double fa = table_eval(sp, a) * ipow(a, order), fb = table_eval(sp, b) * ipow(b, order);
            double fm = table_eval(sp, m) * ipow(m, order);
            sum += (b - a) / 6.0 * (fa + 4.0 * fm + fb);
        }
        return sum;
    }
    const double wp = 2.0 * M_PI / sp->tp;
    /* below 0.15 wp, exp(-1.25 (wp/w)^4) < exp(-2469) = 0 in binary64 */
    double a = fmax(w_lo, 0.15 * wp), b = w_hi;
    if (!(b > a)) return 0.0;
    if (wp <= a || wp >= b) return simpson_log(sp, a, b, order);
    return simpson_log(sp, a, wp, order) + simpson_log(sp, wp, b, order);
}

double osom_spectrum_hs(const osom_spectrum *sp, double w_lo, double w_hi)
{
    return 4.0 * sqrt(osom_spectrum_moment(sp, w_lo, w_hi, 0));
}

/* ---- spreading ------------------------------------------------------------------- */

static double wrap_pi(double a)
{
    if (a > -M_PI && a <= M_PI) return a;
    a = fmod(a + M_PI, 2.0 * M_PI);         /* (-2pi, 2pi) */
    if (a <= 0) a += 2.0 * M_PI;            /* (0, 2pi] */
    return a - M_PI;                        /* (-pi, pi] */
}

/* un-normalised shape: cos^(2s)(d/2) or cos^n(d) on its support */
static double spread_shape(int kind, double p, double d)
{
    d = wrap_pi(d);
    if (kind == OSOM_SPREAD_COS2S) {
        double c = cos(0.5 * d);
        return c > 0 ? pow(c, 2.0 * p) : 0.0;
    }
    if (kind == OSOM_SPREAD_COSN) {
        if (fabs(d) >= 0.5 * M_PI) return 0.0;
        double c = cos(d);
        return c > 0 ? pow(c, p) : 0.0;
    }
    return 0.0;
}

double osom_spreading(int kind, double p, double dtheta)
{
    if (!(p > 0) || !isfinite(dtheta)) return 0.0;
    double lnc;
    if (kind == OSOM_SPREAD_COS2S)          /* 2^(2s-1)/pi Gamma(s+1)^2/Gamma(2s+1) */
        lnc = (2.0 * p - 1.0) * log(2.0) - log(M_PI) + 2.0 * lgamma(p + 1.0) - lgamma(2.0 * p + 1.0);
    else if (kind == OSOM_SPREAD_COSN)      /* Gamma(n/2+1)/(sqrt(pi) Gamma(n/2+1/2)) */
        lnc = lgamma(0.5 * p + 1.0) - 0.5 * log(M_PI) - lgamma(0.5 * p + 0.5);
    else
        return 0.0;
    return exp(lnc) * spread_shape(kind, p, dtheta);
}

/* ---- dispersion ----------------------------------------------------------------- */

double osom_wave_number(double w, double depth, double g)
{
    if (!(w > 0)) return 0.0;
    const double kd = w * w / g;
    if (!(depth > 0) || !isfinite(depth)) return kd;
    /* x = k h solves F(x) = x tanh(x) - y = 0, y = w^2 h / g; F is increasing.
     * Bracket: tanh x < 1 and tanh x <= x give x >= max(y, sqrt(y)); then
     * tanh x >= tanh(lo) gives x <= y / tanh(lo).                              */
    const double y = kd * depth;
    double lo = fmax(y, sqrt(y));
    double hi = y / tanh(lo);
    if (!(hi > lo)) return lo / depth;      /* deep: tanh(lo) == 1 in binary64 */
    /* Eckart's approximation as the start, clipped into the bracket */
    double x = y / sqrt(tanh(y));
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    for (int it = 0; it < 100; it++) {
        double th = tanh(x);
        double f = x * th - y;
        if (f == 0) break;
        if (f > 0) hi = x;
        else lo = x;
        double df = th + x * (1.0 - th * th);
        double xn = x - f / df;
        if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi);   /* Newton left the bracket: bisect */
        if (fabs(xn - x) <= 4e-16 * x) { x = xn; break; }
        x = xn;
    }
    return x / depth;
}

/* ---- discretisation ----------------------------------------------------------------- */

long osom_waves_count(const osom_wave_opts *o, char *err)
{
    if (!o) return fail(err, "options are NULL");
    if (o->method < OSOM_DISC_EQUAL || o->method > OSOM_DISC_NODES)
        return fail(err, "discretisation %d is unknown: allowed 0 (equal), 1 (equal_energy), 2 (nodes)", o->method);
    if (o->nw < 1 || o->nw > NW_MAX) return fail(err, "nw = %d is out of range: allowed [1, %d]", o->nw, NW_MAX);
    if (o->method == OSOM_DISC_NODES && o->nw < 2)
        return fail(err, "nw = %d is out of range for the nodes layout: allowed [2, %d]", o->nw, NW_MAX);
    if (!isfinite(o->w_lo) || o->w_lo < 0)
        return fail(err, "w_lo = %g is out of range: allowed [0, inf) rad/s", o->w_lo);
    if (!isfinite(o->w_hi) || !(o->w_hi > o->w_lo))
        return fail(err, "w_hi = %g is out of range: allowed (w_lo = %g, inf) rad/s", o->w_hi, o->w_lo);
    if (!isfinite(o->heading)) return fail(err, "heading = %g is not finite", o->heading);
    if (o->spreading == OSOM_SPREAD_NONE) return o->nw;
    if (o->spreading != OSOM_SPREAD_COS2S && o->spreading != OSOM_SPREAD_COSN)
        return fail(err, "spreading %d is unknown: allowed 0 (none), 1 (cos2s), 2 (cosn)", o->spreading);
    if (!(o->spread > 0 && o->spread <= SPREAD_MAX))
        return fail(err, "%s = %g is out of range: allowed (0, %g]",
                    o->spreading == OSOM_SPREAD_COS2S ? "s" : "n", o->spread, SPREAD_MAX);
    if (o->nd < 1 || o->nd > ND_MAX) return fail(err, "nd = %d is out of range: allowed [1, %d]", o->nd, ND_MAX);
    if ((long)o->nw * o->nd > 10L * NW_MAX)
        return fail(err, "nw * nd = %ld components is out of range: allowed at most %ld", (long)o->nw * o->nd, 10L * NW_MAX);
    return (long)o->nw * o->nd;
}

/* what the bins of a discretisation are turned into */
typedef struct {
    const osom_spectrum *sp;
    const osom_wave_opts *o;
    int nd;
    double half, dth, wsum;       /* direction bins: half-width, width, sum of shapes */
    double dw, m0;
    osom_rng fr;                  /* the random-frequency stream */
    double *omega, *amp, *dir;
} disc_ctx;

/* direction offset and weight W_j (sum over j is 1) of direction bin j */
static double dir_weight(const disc_ctx *c, int j, double *d)
{
    if (c->nd == 1) { *d = 0.0; return 1.0; }
    *d = -c->half + (j + 0.5) * c->dth;
    return spread_shape(c->o->spreading, c->o->spread, *d) / c->wsum;
}

/* frequency bin i = [lo, hi] with centroid cen: write its nd components */
static void emit_bin(disc_ctx *c, int i, double lo, double hi, double cen)
{
    const osom_wave_opts *o = c->o;
    for (int j = 0; j < c->nd; j++) {
        long n = (long)i * c->nd + j;
        double w;
        if (o->method == OSOM_DISC_NODES) w = lo;
        else if (o->random_frequency) w = lo + osom_rng_uniform(&c->fr) * (hi - lo);
        else w = o->method == OSOM_DISC_EQUAL ? 0.5 * (lo + hi) : cen;
        double d, W = dir_weight(c, j, &d);
        double e = o->method == OSOM_DISC_EQUAL_ENERGY ? c->m0 / o->nw
                                                       : osom_spectrum_eval(c->sp, w) * c->dw;
        c->omega[n] = w;
        c->amp[n] = sqrt(2.0 * e * W);
        c->dir[n] = o->heading + d;
    }
}

/* The equal-energy walk over a fine grid of the band.  With c == NULL it
 * returns the band's m0 on this grid; otherwise it closes nw bins of
 * m0 = total/nw each, in order, and hands each (edges, centroid m1/m0) to
 * emit_bin.  Within one fine panel the density is taken as uniform.         */
static double walk(const osom_spectrum *sp, double w_lo, double w_hi, int nw, double total, disc_ctx *c)
{
    const int N = WALK_PANELS;
    const double h = (w_hi - w_lo) / N;
    double cum = 0.0, bm0 = 0.0, bm1 = 0.0, blo = w_lo;
    int k = 0;
    double sa = osom_spectrum_eval(sp, w_lo);
    for (int i = 0; i < N; i++) {
        double a = w_lo + i * h, b = (i == N - 1) ? w_hi : w_lo + (i + 1) * h, m = 0.5 * (a + b);
        double sm = osom_spectrum_eval(sp, m), sb = osom_spectrum_eval(sp, b);
        double q0 = (b - a) / 6.0 * (sa + 4.0 * sm + sb);
        double q1 = (b - a) / 6.0 * (a * sa + 4.0 * m * sm + b * sb);
        sa = sb;
        if (!c) { cum += q0; continue; }
        double f0 = 0.0;                    /* fraction of this panel already used */
        while (k < nw - 1 && q0 > 0) {
            double target = (k + 1) * (total / nw);
            if (cum + (1.0 - f0) * q0 < target) break;
            double f = f0 + (target - cum) / q0;
            if (f > 1.0) f = 1.0;
            if (f < f0) f = f0;
            double edge = a + f * (b - a);
            bm0 += (f - f0) * q0;
            bm1 += (f - f0) * q1;
            emit_bin(c, k, blo, edge, bm0 > 0 ? bm1 / bm0 : 0.5 * (blo + edge));
            cum = target;
            bm0 = bm1 = 0.0;
            blo = edge;
            f0 = f;
            k++;
        }
        cum += (1.0 - f0) * q0;
        bm0 += (1.0 - f0) * q0;
        bm1 += (1.0 - f0) * q1;
    }
    if (c)
        for (; k < nw; k++) {               /* the last bin (and any rounding left over) */
            emit_bin(c, k, blo, w_hi, bm0 > 0 ? bm1 / bm0 : 0.5 * (blo + w_hi));
            bm0 = bm1 = 0.0;
            blo = w_hi;
        }
    return cum;
}

int osom_waves_discretise(const osom_spectrum *sp, const osom_wave_opts *o, double *omega,
                          double *amplitude, double *phase, double *direction, char *err)
{
    if (osom_spectrum_check(sp, err)) return -1;
    long nc = osom_waves_count(o, err);
    if (nc < 0) return -1;
    if (!omega || !amplitude || !phase || !direction) return fail(err, "output arrays are NULL");
    disc_ctx c = {0};
    c.sp = sp;
    c.o = o;
    c.nd = (int)(nc / o->nw);
    c.omega = omega;
    c.amp = amplitude;
    c.dir = direction;
    c.m0 = osom_spectrum_moment(sp, o->w_lo, o->w_hi, 0);
    if (!(c.m0 > 0)) return fail(err, "the spectrum has no energy in the band [%g, %g] rad/s", o->w_lo, o->w_hi);
    if (c.nd > 1) {
        c.half = o->spreading == OSOM_SPREAD_COS2S ? M_PI : 0.5 * M_PI;
        c.dth = 2.0 * c.half / c.nd;
        for (int j = 0; j < c.nd; j++) c.wsum += spread_shape(o->spreading, o->spread, -c.half + (j + 0.5) * c.dth);
        if (!(c.wsum > 0)) return fail(err, "the spreading function vanishes at every direction bin (nd = %d)", c.nd);
    }
    osom_rng ph;
    osom_rng_seed(&ph, o->seed);
    c.fr = ph;
    osom_rng_jump(&c.fr);

    const int nw = o->nw;
    if (o->method == OSOM_DISC_EQUAL_ENERGY) {
        double total = walk(sp, o->w_lo, o->w_hi, nw, 0.0, NULL);
        if (!(total > 0)) return fail(err, "the spectrum has no energy in the band [%g, %g] rad/s", o->w_lo, o->w_hi);
        walk(sp, o->w_lo, o->w_hi, nw, total, &c);
    } else {
        c.dw = o->method == OSOM_DISC_NODES ? (o->w_hi - o->w_lo) / (nw - 1) : (o->w_hi - o->w_lo) / nw;
        for (int i = 0; i < nw; i++) {
            double lo = o->w_lo + i * c.dw;
            double hi = i == nw - 1 && o->method == OSOM_DISC_EQUAL ? o->w_hi : lo + c.dw;
            emit_bin(&c, i, lo, hi, 0.5 * (lo + hi));
        }
    }
    for (long n = 0; n < nc; n++) phase[n] = 2.0 * M_PI * osom_rng_uniform(&ph);
    return 0;
}

/* ---- the sea ------------------------------------------------------------------------- */

osom_sea *osom_sea_new(int n, const double *omega, const double *amplitude, const double *phase,
                       const double *direction, double depth, double g, char *err)
{
    if (n < 1) { fail(err, "a sea needs at least 1 component, got %d", n); return NULL; }
    if (!omega || !amplitude || !phase || !direction) { fail(err, "component arrays are NULL"); return NULL; }
    if (!(g > 0) || !isfinite(g)) { fail(err, "g = %g is out of range: allowed (0, inf) m/s^2", g); return NULL; }
    if (!(depth > 0)) { fail(err, "depth = %g is out of range: allowed (0, inf] m (inf = deep water)", depth); return NULL; }
    for (int i = 0; i < n; i++) {
        if (!isfinite(omega[i]) || omega[i] < 0) { fail(err, "omega[%d] = %g is out of range: allowed [0, inf) rad/s", i, omega[i]); return NULL; }
        if (!isfinite(amplitude[i]) || amplitude[i] < 0) { fail(err, "amplitude[%d] = %g is out of range: allowed [0, inf) m", i, amplitude[i]); return NULL; }
        if (!isfinite(phase[i])) { fail(err, "phase[%d] = %g is not finite", i, phase[i]); return NULL; }
        if (!isfinite(direction[i])) { fail(err, "direction[%d] = %g is not finite", i, direction[i]); return NULL; }
    }
    osom_sea *s = calloc(1, sizeof *s);
    double *buf = malloc((size_t)n * 8 * sizeof(double));
    if (!s || !buf) { free(s); free(buf); fail(err, "out of memory for %d wave components", n); return NULL; }
    s->n = n;
    s->depth = isfinite(depth) ? depth : INFINITY;
    s->g = g;
    s->omega = buf;
    s->amp = buf + n;
    s->phase = buf + 2 * n;
    s->dir = buf + 3 * n;
    s->k = buf + 4 * n;
    s->kx = buf + 5 * n;
    s->ky = buf + 6 * n;
    s->e2kh = buf + 7 * n;
    for (int i = 0; i < n; i++) {
        s->omega[i] = omega[i];
        s->amp[i] = amplitude[i];
        s->phase[i] = phase[i];
        s->dir[i] = direction[i];
        s->k[i] = osom_wave_number(omega[i], s->depth, g);
        s->kx[i] = s->k[i] * cos(direction[i]);
        s->ky[i] = s->k[i] * sin(direction[i]);
        s->e2kh[i] = isfinite(s->depth) ? exp(-2.0 * s->k[i] * s->depth) : 0.0;
        s->amp_sum += s->amp[i];
        s->k_max = fmax(s->k_max, s->k[i]);
    }
    return s;
}

void osom_sea_free(osom_sea *s)
{
    if (!s) return;
    free(s->omega);
    free(s);
}

int osom_sea_retune_check(const osom_sea *s, const double *amplitude, const double *direction, char *err)
{
    for (int i = 0; i < s->n; i++) {
        if (!isfinite(amplitude[i]) || amplitude[i] < 0) return fail(err, "amplitude[%d] = %g is out of range: allowed [0, inf) m", i, amplitude[i]);
        if (!isfinite(direction[i])) return fail(err, "direction[%d] = %g is not finite", i, direction[i]);
    }
    return 0;
}

int osom_sea_retune(osom_sea *s, const double *amplitude, const double *direction, char *err)
{
    if (osom_sea_retune_check(s, amplitude, direction, err)) return -1;
    s->amp_sum = 0.0;
    for (int i = 0; i < s->n; i++) {
        s->amp[i] = amplitude[i];
        if (s->dir[i] != direction[i]) {
            s->dir[i] = direction[i];
            s->kx[i] = s->k[i] * cos(direction[i]);
            s->ky[i] = s->k[i] * sin(direction[i]);
        }
        s->amp_sum += s->amp[i];
    }
    return 0;
}

double osom_sea_m0(const osom_sea *s)
{
    double m0 = 0.0;
    for (int i = 0; i < s->n; i++) m0 += 0.5 * s->amp[i] * s->amp[i];
    return m0;
}

/* depth attenuation f(z) of component i, z clamped to [0, h]:
 *   deep: exp(-k z); finite: cosh(k(h - z))/cosh(k h)
 *   = (exp(-k z) + exp(-k (2h - z))) / (1 + exp(-2 k h)), overflow-free   */
static inline double attenuation(const osom_sea *s, int i, double z)
{
    double k = s->k[i];
    if (s->e2kh[i] == 0.0) return exp(-k * z);
    return (exp(-k * z) + exp(-k * (2.0 * s->depth - z))) / (1.0 + s->e2kh[i]);
}

static inline double clamp_z(const osom_sea *s, double z)
{
    if (!(z > 0)) return 0.0;
    return z > s->depth ? s->depth : z;
}

/* eta and p at one point; the attenuation only when p is wanted.  Every
 * evaluator goes through this one loop, so they agree bit for bit.          */
static inline void eval1(const osom_sea *s, double x, double y, double z, double t, double rho,
                         double *eta, double *p)
{
    double e = 0.0, q = 0.0;
    if (p) {
        z = clamp_z(s, z);
        for (int i = 0; i < s->n; i++) {
            double c = s->amp[i] * cos(s->omega[i] * t - s->kx[i] * x - s->ky[i] * y + s->phase[i]);
            e += c;
            q += c * (z == 0.0 ? 1.0 : attenuation(s, i, z));
        }
        *p = rho * s->g * q;
    } else {
        for (int i = 0; i < s->n; i++)
            e += s->amp[i] * cos(s->omega[i] * t - s->kx[i] * x - s->ky[i] * y + s->phase[i]);
    }
    if (eta) *eta = e;
}

void osom_sea_elevation_grid(const osom_sea *s, double t, double x0, double dx, int nx, double y0, double dy,
                             int ny, double *eta)
{
    /* eta_ij = Re sum_c A_c X_ci Y_cj, A_c = a_c e^{i(w t + phase - kx x0 - ky y0)},
     * X_ci = e^{-i kx dx i}, Y_cj = e^{-i ky dy j}: the phase is linear on the grid,
     * so no cosine per node (the rotations are carried by recurrence)        */
    for (long k = 0; k < (long)nx * ny; k++) eta[k] = 0.0;
    enum { CHUNK = 256 };
    double xr[CHUNK], xi[CHUNK];
    for (int c = 0; c < s->n; c++) {
        double th = s->omega[c] * t + s->phase[c] - s->kx[c] * x0 - s->ky[c] * y0;
        double ar = s->amp[c] * cos(th), ai = s->amp[c] * sin(th);
        double qxr = cos(s->kx[c] * dx), qxi = -sin(s->kx[c] * dx);
        double qyr = cos(s->ky[c] * dy), qyi = -sin(s->ky[c] * dy);
        for (int i0 = 0; i0 < nx; i0 += CHUNK) {
            int m = nx - i0 < CHUNK ? nx - i0 : CHUNK;
            /* X_ci for this chunk of columns, by recurrence from X_c,i0 */
            double a = cos(s->kx[c] * dx * i0), b = -sin(s->kx[c] * dx * i0);
            for (int i = 0; i < m; i++) {
                xr[i] = a; xi[i] = b;
                double r = a * qxr - b * qxi;
                b = a * qxi + b * qxr;
                a = r;
            }
            double br = ar, bi = ai;                   /* A_c Y_cj */
            for (int j = 0; j < ny; j++) {
                double *row = eta + (long)j * nx + i0;
                for (int i = 0; i < m; i++) row[i] += br * xr[i] - bi * xi[i];   /* Re(A Y X), vectorises */
                double r = br * qyr - bi * qyi;
                bi = br * qyi + bi * qyr;
                br = r;
            }
        }
    }
}

double osom_sea_elevation(const osom_sea *s, double x, double y, double t)
{
    double eta;
    eval1(s, x, y, 0.0, t, 0.0, &eta, NULL);
    return eta;
}

double osom_sea_pressure(const osom_sea *s, double x, double y, double z, double t, double rho)
{
    double p;
    eval1(s, x, y, z, t, rho, NULL, &p);
    return p;
}

void osom_sea_eval_at(const osom_sea *s, double t, long n, const double *x, const double *y,
                      const double *z, double rho, double *eta, double *p)
{
    for (long j = 0; j < n; j++)
        eval1(s, x[j], y[j], z ? z[j] : 0.0, t, rho, eta ? eta + j : NULL, p ? p + j : NULL);
}

void osom_sea_eval_points(const osom_sea *s, long n, const double *x, const double *y,
                          const double *z, const double *t, double rho, double *eta, double *p)
{
    for (long j = 0; j < n; j++)
        eval1(s, x[j], y[j], z ? z[j] : 0.0, t[j], rho, eta ? eta + j : NULL, p ? p + j : NULL);
}
