/* hydro_db.h - the vessel's hydrodynamic database (BEM: A_inf, C, excitation,
 * drift, radiation state space) as the C model holds it, and the Cummins terms. */
/* One osom_hydro per model (core/model.c owns it), built once at model build
 * from the arrays Python validated (osom/vessel_hydro.py) and the model's sea;
 * immutable afterwards, read by every vessel whose hydro_model = 1 (bem) and
 * by the radiation component (radiation_type.c).
 *
 * Frames and signs: osom's body frame {b} at o_b (vessel.h), everything
 * already referred to o_b by Python (ref_point transformed away).  The wave
 * heading beta is the propagation direction relative to the body x axis,
 * from x towards y: beta = dir_c - psi for the sea component c (waves.h).
 * For one component of amplitude a, elevation a cos(w t - k.x + phi) at o_b's
 * horizontal position x, the excitation is Re{X(w, beta) a e^{i(w t - k.x + phi)}}.
 *
 * Cummins (Cummins 1962; Fossen 2011 sec. 5.4, Perez & Fossen 2008):
 *   (M_RB + A_inf) nu' + mu + C eta_h = tau_exc + tau_drift + ...,
 *   mu = rad_C x_r,  x_r' = rad_A x_r + rad_B nu,
 * eta_h = [0, 0, D, phi, theta, 0]: the heave-roll-pitch block of C acts on
 * the pose about the calm-water equilibrium eta = 0 (as the panel model's
 * restoring, vessel.c); the surge, sway and yaw rows and columns of C are
 * not used (a free-floating hull has none).                                  */
#ifndef OSOM_HYDRO_DB_H
#define OSOM_HYDRO_DB_H

#include <stddef.h>
#include "waves.h"

#define OSOM_RAD_MAX 160        /* most radiation-memory states (radiation_type.c's table) */

/* the database as Python hands it over (all arrays row-major, borrowed) */
typedef struct osom_hydro_db_s {
    int nw, nb, nr;
    const double *omega;        /* (nw) rad/s, strictly increasing, > 0          */
    const double *heading;      /* (nb) rad, strictly increasing, in [-pi, pi)     */
    const double *exc_re, *exc_im;  /* (nb, nw, 6) per metre of amplitude        */
    const double *drift;        /* (nb, nw, 6) per metre^2 of amplitude, or NULL  */
    const double *A_inf, *C;    /* (6, 6)                                        */
    const double *rad_A, *rad_B, *rad_C;  /* (nr, nr), (nr, 6), (6, nr)          */
} osom_hydro_db;

typedef struct osom_hydro_s {
    int nr;                     /* radiation states                              */
    int nc, nb;                 /* sea components bound, headings                */
    int has_drift;
    double A_inf[36], C[36];
    double *heading;            /* (nb + 1): the headings, then heading[0] + 2 pi  */
    /* rad_A, rad_B, rad_C (osom_hydro_db) as their nonzeros by rows (CSR: row i's are k = ptr[i] .. ptr[i + 1] - 1,
     * column col[k], value val[k], columns ascending): a fit is block-diagonal
     * (1 x 1 and 2 x 2 blocks per mode pair), so the memory's rate and force
     * cost O(nr), not O(nr^2), and its Jacobian pattern is as sparse        */
    int *a_ptr, *a_col, *b_ptr, *b_col, *c_ptr, *c_col;   /* (nr + 1), (nr + 1), (7) */
    double *a_val, *b_val, *c_val;
    /* per sea component c and heading j: a_c X(w_c, heading_j) (6 complex) and
     * a_c^2 D(w_c, heading_j) (6), index (c nb + j) 6 + i                       */
    double *xr, *xi, *dr;
} osom_hydro;

/* Copy db into one allocation and bind it to the sea (may be NULL: calm
 * water, no excitation): the excitation and drift interpolated linearly in
 * omega at each component's frequency (below the first frequency the first
 * value, above the last zero), scaled by the amplitude.  NULL and a message
 * naming the field on bad input (Python checks first; this is the guard).  */
osom_hydro *osom_hydro_new(const osom_hydro_db *db, const osom_sea *sea, char *err, size_t n);
void osom_hydro_free(osom_hydro *h);

/* Wave excitation tau (6) and mean drift fd (6, may be NULL) in {b} about o_b
 * at time t and pose eta (6): every component at its relative heading
 * dir_c - psi, linearly interpolated between the bound headings, periodic. */
void osom_hydro_excitation(const osom_hydro *h, const osom_sea *sea, double t, const double eta[6],
                           double tau[6], double fd[6]);

/* ---- cummins.c: the Cummins terms ------------------------------------------ */

/* the radiation force mu (6) = rad_C x_r */
void osom_cummins_radiation_force(const osom_hydro *h, const double *xr, double mu[6]);
/* the radiation states' derivative xr' (nr) = rad_A x_r + rad_B nu */
void osom_cummins_radiation_rate(const osom_hydro *h, const double *xr, const double nu[6], double *dxr);
/* hydrostatic restoring (left-hand side) g (6) = C eta_h (heave, roll, pitch block), and its potential */
void osom_cummins_restoring(const osom_hydro *h, const double eta[6], double g[6]);
double osom_cummins_potential(const osom_hydro *h, const double eta[6]);

#endif
