/* hydro_db.c - the BEM database in C: one allocation, bound to the sea's
 * components at build, and the wave excitation and mean drift per step.    */
/* Per step only the relative heading beta_c = dir_c - psi and the phase
 * w_c t + phi_c - k_c.x move; the frequency interpolation is done once here
 * (the components' frequencies are fixed), so a step is, per component, one
 * heading lookup, a linear blend of two 6-vectors and one cos/sin pair.    */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hydro_db.h"

#define TWO_PI 6.28318530717958647692

#define RAD_MAX_TEXT_(x) #x
#define RAD_MAX_TEXT RAD_MAX_TEXT_(OSOM_RAD_MAX)   /* "160": the limit in the error message */

static osom_hydro *bad(char *err, size_t n, const char *what, double v, const char *range)
{
    if (err && n) snprintf(err, n, "hydro_db.%s = %g is out of range: allowed %s", what, v, range);
    return NULL;
}

static int finite_all(const double *a, size_t k)
{
    for (size_t i = 0; i < k; i++)
        if (!isfinite(a[i])) return 0;
    return 1;
}

/* weights of the linear interpolation of w in omega (nw): the result is
 * wa f[ia] + wb f[ia + 1]; above the last frequency both 0 */
static void omega_weights(const osom_hydro_db *db, double w, int *ia, double *wa, double *wb)
{
    int nw = db->nw;
    if (w <= db->omega[0] || nw == 1) {
        *ia = 0; *wa = w <= db->omega[0] ? 1.0 : 0.0; *wb = 0.0;
        if (nw == 1 && w > db->omega[0]) *wa = 0.0;
        return;
    }
    if (w > db->omega[nw - 1]) { *ia = 0; *wa = *wb = 0.0; return; }
    int lo = 0, hi = nw - 1;                     /* omega[lo] < w <= omega[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (db->omega[mid] < w) lo = mid; else hi = mid;
    }
    double s = (w - db->omega[lo]) / (db->omega[hi] - db->omega[lo]);
    *ia = lo; *wa = 1.0 - s; *wb = s;
}

static size_t count_nonzero(const double *a, size_t n)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) k += a[i] != 0.0;
    return k;
}

/* the nonzeros of the row-major (rows x cols) matrix a by rows */
static void to_csr(const double *a, int rows, int cols, int *ptr, int *col, double *val)
{
    int k = 0;
    for (int i = 0; i < rows; i++) {
        ptr[i] = k;
        for (int j = 0; j < cols; j++)
            if (a[(size_t)i * cols + j] != 0.0) { col[k] = j; val[k++] = a[(size_t)i * cols + j]; }
    }
    ptr[rows] = k;
}

osom_hydro *osom_hydro_new(const osom_hydro_db *db, const osom_sea *sea, char *err, size_t n)
{
    if (db->nw < 1 || db->nw > 100000) return bad(err, n, "omega (length)", db->nw, "1 to 1e5 frequencies");
    if (db->nb < 1 || db->nb > 100000) return bad(err, n, "heading (length)", db->nb, "1 to 1e5 headings");
    if (db->nr < 0 || db->nr > OSOM_RAD_MAX) return bad(err, n, "rad_A (order)", db->nr, "0 to " RAD_MAX_TEXT " states");
    for (int i = 0; i < db->nw; i++)
        if (!(isfinite(db->omega[i]) && db->omega[i] > 0 && (i == 0 || db->omega[i] > db->omega[i - 1])))
            return bad(err, n, "omega", db->omega[i], "finite, > 0, strictly increasing (rad/s)");
    for (int j = 0; j < db->nb; j++)
        if (!(db->heading[j] >= -M_PI && db->heading[j] < M_PI && (j == 0 || db->heading[j] > db->heading[j - 1])))
            return bad(err, n, "heading", db->heading[j], "[-pi, pi), strictly increasing (rad)");
    size_t nx = (size_t)db->nb * db->nw * 6;
    if (!finite_all(db->exc_re, nx) || !finite_all(db->exc_im, nx))
        return bad(err, n, "excitation", NAN, "finite");
    if (db->drift && !finite_all(db->drift, nx)) return bad(err, n, "drift", NAN, "finite");
    if (!finite_all(db->A_inf, 36)) return bad(err, n, "added_mass_inf", NAN, "finite");
    if (!finite_all(db->C, 36)) return bad(err, n, "hydrostatic_stiffness", NAN, "finite");
    int nr = db->nr, nc = sea ? sea->n : 0, nb = db->nb;
    if (!finite_all(db->rad_A, (size_t)nr * nr) || !finite_all(db->rad_B, (size_t)nr * 6)
        || !finite_all(db->rad_C, (size_t)nr * 6))
        return bad(err, n, "rad_A, rad_B, rad_C", NAN, "finite");
    size_t nza = count_nonzero(db->rad_A, (size_t)nr * nr), nzb = count_nonzero(db->rad_B, (size_t)nr * 6),
           nzc = count_nonzero(db->rad_C, (size_t)nr * 6);
    size_t nd = (size_t)(nb + 1) + 3 * (size_t)nc * nb * 6 + nza + nzb + nzc;
    size_t ni = 2 * ((size_t)nr + 1) + 7 + nza + nzb + nzc;
    osom_hydro *h = calloc(1, sizeof *h + nd * sizeof(double) + ni * sizeof(int));
    if (!h) {
        if (err && n) snprintf(err, n, "out of memory for the hydrodynamic database (%zu doubles)", nd);
        return NULL;
    }
    double *q = (double *)(h + 1);
    h->nr = nr; h->nc = nc; h->nb = nb; h->has_drift = db->drift != NULL;
    memcpy(h->A_inf, db->A_inf, sizeof h->A_inf);
    memcpy(h->C, db->C, sizeof h->C);
    h->heading = q; q += nb + 1;
    h->xr = q; q += (size_t)nc * nb * 6;
    h->xi = q; q += (size_t)nc * nb * 6;
    h->dr = q; q += (size_t)nc * nb * 6;
    h->a_val = q; q += nza;
    h->b_val = q; q += nzb;
    h->c_val = q; q += nzc;
    int *iq = (int *)q;
    h->a_ptr = iq; iq += nr + 1;
    h->b_ptr = iq; iq += nr + 1;
    h->c_ptr = iq; iq += 7;
    h->a_col = iq; iq += nza;
    h->b_col = iq; iq += nzb;
    h->c_col = iq;
    memcpy(h->heading, db->heading, (size_t)nb * sizeof(double));
    h->heading[nb] = db->heading[0] + TWO_PI;
    /* the state space kept as its nonzeros only (every reader uses them) */
    to_csr(db->rad_A, nr, nr, h->a_ptr, h->a_col, h->a_val);
    to_csr(db->rad_B, nr, 6, h->b_ptr, h->b_col, h->b_val);
    to_csr(db->rad_C, 6, nr, h->c_ptr, h->c_col, h->c_val);
    for (int c = 0; c < nc; c++) {
        int ia;
        double wa, wb, a = sea->amp[c];
        omega_weights(db, sea->omega[c], &ia, &wa, &wb);
        int ib = ia + 1 < db->nw ? ia + 1 : ia;
        for (int j = 0; j < nb; j++)
            for (int i = 0; i < 6; i++) {
                size_t k0 = ((size_t)j * db->nw + ia) * 6 + i, k1 = ((size_t)j * db->nw + ib) * 6 + i;
                size_t o = ((size_t)c * nb + j) * 6 + i;
                h->xr[o] = a * (wa * db->exc_re[k0] + wb * db->exc_re[k1]);
                h->xi[o] = a * (wa * db->exc_im[k0] + wb * db->exc_im[k1]);
                if (db->drift) h->dr[o] = a * a * (wa * db->drift[k0] + wb * db->drift[k1]);
            }
    }
    return h;
}

void osom_hydro_free(osom_hydro *h) { free(h); }

/* the bound headings j, j + 1 (mod nb) around beta and the weight of j + 1 */
static void heading_weights(const osom_hydro *h, double beta, int *j0, int *j1, double *s)
{
    int nb = h->nb;
    const double *hd = h->heading;
    double b = beta - hd[0];
    b -= TWO_PI * floor(b / TWO_PI);             /* [0, 2 pi) from the first heading */
    b += hd[0];
    if (!(b < hd[nb])) b = hd[0];                /* rounding at the top end */
    int lo = 0, hi = nb;                         /* hd[lo] <= b < hd[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (hd[mid] <= b) lo = mid; else hi = mid;
    }
    *j0 = lo;
    *j1 = hi == nb ? 0 : hi;
    *s = (b - hd[lo]) / (hd[hi] - hd[lo]);
}

void osom_hydro_excitation(const osom_hydro *h, const osom_sea *sea, double t, const double eta[6],
                           double tau[6], double fd[6])
{
    for (int i = 0; i < 6; i++) {
        tau[i] = 0.0;
        if (fd) fd[i] = 0.0;
    }
    if (!sea || h->nc != sea->n) return;
    const int nb = h->nb, drift = fd && h->has_drift;
    /* components of one direction share their weights (a long-crested sea: all) */
    double last_dir = NAN, s = 0.0;
    int j0 = 0, j1 = 0;
    for (int c = 0; c < h->nc; c++) {
        if (sea->dir[c] != last_dir) {
            heading_weights(h, sea->dir[c] - eta[5], &j0, &j1, &s);
            last_dir = sea->dir[c];
        }
        double th = sea->omega[c] * t + sea->phase[c] - sea->kx[c] * eta[0] - sea->ky[c] * eta[1];
        double ct = cos(th), st = sin(th);
        size_t o0 = ((size_t)c * nb + j0) * 6, o1 = ((size_t)c * nb + j1) * 6;
        for (int i = 0; i < 6; i++) {
            double xr = (1.0 - s) * h->xr[o0 + i] + s * h->xr[o1 + i];
            double xi = (1.0 - s) * h->xi[o0 + i] + s * h->xi[o1 + i];
            tau[i] += xr * ct - xi * st;         /* Re{X a e^{i th}} */
            if (drift) fd[i] += (1.0 - s) * h->dr[o0 + i] + s * h->dr[o1 + i];
        }
    }
}
