/* vessel_type.c - the 6-DOF vessel as a component of the model (thesis 3.2.1,
 * eqs. 3.1-3.22 and 4.8-4.11), built on the rigid-body functions of vessel.c. */
/* States eta = [N, E, D, phi, theta, psi] (NED, Euler zyx) and nu = [u, v, w,
 * p, q, r] (body frame {b}: origin o_b at midship on the centreline in the
 * calm waterline, x forward, y starboard, z down).
 *   eta' = J(eta) nu
 *   (M_RB + M_A) nu' = tau_wave + tau_ext - C_RB(nu) nu - C_A(nu_r) nu_r
 *                      - D(nu_r) nu_r - g(eta) + M_A nu_c'
 * The hull is a box-like body of length L, beam B and draft T = V / (C_b L B),
 * V = m / rho: waterplane area C_w L B, metacentric heights given.  Its
 * bottom, at the keel z = T, is cut into ni x nj panels that move with the
 * vessel; the sea's linear dynamic pressure at their centres gives the wave
 * force, z down, on the bottom normal -z_b (eq. 4.8-4.9):
 *   Z = -sum p dA,  K = -sum y p dA,  M = +sum x p dA.
 * Optionally (side_loads) the walls too, from waterline to keel: the surge,
 * sway and yaw Froude-Krylov loads the bottom cannot give; and (drift_loads)
 * the slowly varying wave drift force of Newman's approximation.
 * Hydrostatics are the small-angle restoring of vessel.c (eta = 0 is the
 * calm-water equilibrium).  Damping: linear (damping ratios in heave, roll
 * and pitch, time constants in surge, sway and yaw) plus quadratic drag on
 * the velocity relative to the current (eq. 4.10-4.11).
 * Inputs: an external force and moment at o_b in {b}; links: components whose
 * outputs fx..mz (at o_b, in {b}) add to it (the DP's thrusters, later the crane).
 * Outputs: eta and nu, for the DP.  No ports.                                                                  */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "base/physics.h"
#include "vessel.h"
#include "waves.h"
#include "hydro_db.h"
#include "vessel_type.h"
#include "hull_mesh.h"
#include "base/fastmath.h"
#include "base/simd.h"


static const osom_param_spec vessel_params[] = { OSOM_VESSEL_PARAM_ENTRIES };
static const osom_var_spec vessel_states[] = { OSOM_VESSEL_STATE_ENTRIES };
static const osom_var_spec vessel_signals[] = {
    {"fx_wave", "N", 1e3, "first-order wave force at o_b along x_b (panel Froude-Krylov or the BEM excitation; 0 without waves)"},
    {"fy_wave", "N", 1e3, "first-order wave force along y_b (starboard)"},
    {"fz_wave", "N", 1e3, "first-order wave force along z_b (down; BEM drift loads add their heave, roll, pitch and yaw parts to fz..mz)"},
    {"mx_wave", "N m", 1e3, "first-order wave moment about x_b"},
    {"my_wave", "N m", 1e3, "first-order wave moment about y_b"},
    {"mz_wave", "N m", 1e3, "first-order wave moment about z_b"},
    {"fx_drift", "N", 1e3, "wave drift force along x_b (drift_loads = 1): Newman's slowly varying force, or with hydro_model = 1 and a database drift table its mean drift (steady for a fixed heading)"},
    {"fy_drift", "N", 1e3, "wave drift force along y_b (as fx_drift)"},
    {"sea_elevation", "m", 1.0, "sea surface elevation at the vessel's N, E (positive up)"},
    {"draft", "m", 1.0, "calm-water draft, mass / (rho C_b L B) (a constant)"},
    {"kinetic_energy", "J", 1e3, "hull kinetic energy, nu^T (M_RB + M_A) nu / 2"},
    {"potential_energy", "J", 1e3, "hydrostatic restoring potential energy (0 without hydrostatics)"},
};
static const osom_var_spec vessel_outs[] = { OSOM_VESSEL_OUT_ENTRIES };
static const osom_var_spec vessel_inputs[] = { OSOM_VESSEL_INPUT_ENTRIES };

static double draft(const double *p) { return p[V_M] / (p[V_RHO] * p[V_CB] * p[V_L] * p[V_B]); }

/* the rigid-body and hydrodynamic parameters from the component's parameters */
void osom_vessel_from_params(const double *p, osom_vessel_par *v)
{
    memset(v, 0, sizeof *v);
    double m = p[V_M], T = draft(p);
    v->m = m;
    v->rho = p[V_RHO];
    v->g = OSOM_G;
    v->V = m / p[V_RHO];
    v->A_wp = p[V_CW] * p[V_L] * p[V_B];
    v->GM_T = p[V_GMT];
    v->GM_L = p[V_GML];
    double Ig[3] = {m * p[V_RXX] * p[V_RXX], m * p[V_RYY] * p[V_RYY], m * p[V_RZZ] * p[V_RZZ]};
    v->I_g[0] = Ig[0]; v->I_g[4] = Ig[1]; v->I_g[8] = Ig[2];
    v->r_g[0] = p[V_XG]; v->r_g[1] = p[V_YG]; v->r_g[2] = p[V_ZG];
    double rb[6] = {m, m, m, Ig[0], Ig[1], Ig[2]};
    double A[6];
    for (int i = 0; i < 6; i++) {
        A[i] = p[V_A11 + i] * rb[i];
        v->M_A[i * 7] = A[i];
    }
    /* linear damping: time constants in the horizontal plane, damping ratios of
     * the hydrostatic modes (heave, roll, pitch) */
    double k3 = p[V_RHO] * OSOM_G * v->A_wp;
    double k4 = p[V_RHO] * OSOM_G * v->V * p[V_GMT];
    double k5 = p[V_RHO] * OSOM_G * v->V * p[V_GML];
    v->D_l[0 * 7] = isinf(p[V_TSU]) ? 0.0 : (m + A[0]) / p[V_TSU];
    v->D_l[1 * 7] = isinf(p[V_TSW]) ? 0.0 : (m + A[1]) / p[V_TSW];
    v->D_l[2 * 7] = 2.0 * p[V_ZH] * sqrt(k3 * (m + A[2]));
    v->D_l[3 * 7] = 2.0 * p[V_ZR] * sqrt(k4 * (Ig[0] + A[3])) + p[V_B44L];
    v->D_l[4 * 7] = 2.0 * p[V_ZP] * sqrt(k5 * (Ig[1] + A[4]));
    v->D_l[5 * 7] = isinf(p[V_TYW]) ? 0.0 : (Ig[2] + A[5]) / p[V_TYW];
    /* quadratic (vortex shedding, eq. 4.11): 0.5 rho Cd A_proj; yaw from sway's
     * drag along the hull, integral of x^2 |x| over the length: L^4 / 32 */
    double L = p[V_L];
    v->d_q[0] = 0.5 * p[V_RHO] * p[V_CDX] * p[V_B] * T;
    v->d_q[1] = 0.5 * p[V_RHO] * p[V_CDY] * L * T;
    v->d_q[3] = p[V_B44Q];
    v->d_q[5] = 0.5 * p[V_RHO] * p[V_CDY] * T * L * L * L * L / 32.0;
}

void osom_vessel_type_par(const osom_io *io, osom_vessel_par *v)
{
    const double *p = io->p;
    osom_vessel_from_params(p, v);
    if (p[V_HMODEL] == 0.0 || !io->hydro) return;
    memcpy(v->M_A, io->hydro->A_inf, sizeof v->M_A);
    v->D_l[2 * 7] = v->D_l[4 * 7] = 0.0;
    v->D_l[3 * 7] = p[V_B44L];
}

int osom_vessel_type_check_hydro(const double *p, const struct osom_hydro_s *h, char *err, size_t n)
{
    if (p[V_HMODEL] != 0.0 && p[V_HMODEL] != 1.0) {
        snprintf(err, n, "hydro_model = %g is a switch: allowed 0 (panels) or 1 (bem)", p[V_HMODEL]);
        return -1;
    }
    if (p[V_HMODEL] == 1.0 && !h) {
        snprintf(err, n, "hydro_model = 1 (bem) needs a hydrodynamic database (hydro_db); the model has none");
        return -1;
    }
    return 0;
}

static int vessel_check_hydro(const double *p, const struct osom_hydro_s *h, char *err, size_t n)
{
    return osom_vessel_type_check_hydro(p, h, err, n);
}

/* The hull's draft T = m / (rho C_b L B) must lie in [B/100, B].  Ships and
 * barges have beam-to-draft ratios B/T of about 2 to 20 (the thesis vessel,
 * Table 3.1: 22 m / 1.39 m = 15.8).  Below B/100 the hull is a raft: the
 * waves' pressure on its bottom is ~ rho g a per metre of wave amplitude a,
 * its weight rho g T per unit area, so it accelerates at ~ g a / T and
 * leaves the water in any sea, where the model's wetted bottom and linear
 * hydrostatics do not hold (measured: the vessel_in_waves hull at 50 t,
 * B/T = 740, took 30000 steps for 1.4 s; at 3 kg, 1e7, no 0.04 s in 25 s).
 * Above T = B the hull would be deeper than it is wide, deeper than any
 * wall-sided ship of that beam (depth-to-beam ratios of ships are below 1):
 * no box of this length and beam floats that mass.  The rule is stated in
 * the mass the user sets, with the range it allows for the hull.          */
static int draft_check(const double *p, char *err, size_t n)
{
    double T = draft(p), B = p[V_B], per_m = p[V_M] / T;     /* kg per metre of draft */
    if (T >= 0.01 * B && T <= B) return 0;
    snprintf(err, n, "mass = %g kg gives the hull (length %g m, beam %g m, block_coeff %g, rho_water %g kg/m^3) a draft "
             "of %.3g m, %s: allowed drafts [beam/100, beam] = [%g, %g] m, mass in [%.4g, %.4g] kg (ships and barges "
             "have beam/draft 2-20)", p[V_M], p[V_L], B, p[V_CB], p[V_RHO], T,
             T < 0.01 * B ? "a raft that any sea lifts out of the water (the model needs its bottom wet)"
                          : "deeper than the hull is wide (no such box floats this mass)",
             0.01 * B, B, 0.01 * B * per_m, B * per_m);
    return -1;
}

int osom_vessel_type_check(const double *p, char *err, size_t n)
{
    if (p[V_NI] != floor(p[V_NI]) || p[V_NJ] != floor(p[V_NJ])) {
        snprintf(err, n, "panels_x and panels_y must be whole numbers (got %g, %g)", p[V_NI], p[V_NJ]);
        return -1;
    }
    if (draft_check(p, err, n)) return -1;
    osom_vessel_par v;
    osom_vessel_from_params(p, &v);
    return osom_vessel_check(&v, err, n);
}

/* The initial pose must keep the whole bottom in the water: every corner of
 * the keel, (+-L/2, +-B/2, T) in {b}, below the calm surface (z > 0 in {n},
 * z down) and above a finite sea floor.  The small-angle hydrostatics,
 * restoring rho g V GM sin(angle) with the full waterplane A_wp, hold only
 * while the waterline crosses the hull's walls: the wall-sided condition
 * that neither bilge nor keel end emerges (e.g. Rawson & Tupper, Basic Ship
 * Theory, ch. 4, the wall-sided formula).  Upright at D = 0 this allows
 * |phi| < atan(2 T / B) and |theta| < atan(2 T / L): for the thesis vessel
 * 7.2 deg of roll and 1.5 deg of pitch.  A run may go beyond (waves lift the
 * ends; the dry-panel correction handles that), a start may not.           */
int osom_vessel_type_check_pose(const double *p, const double *eta, double depth, char *err, size_t n)
{
    double R[9], L = p[V_L], B = p[V_B], T = draft(p), zmin = INFINITY, zmax = -INFINITY;
    osom_rot_zyx(eta + 3, R);
    for (int c = 0; c < 4; c++) {
        double x = c & 1 ? 0.5 * L : -0.5 * L, y = c & 2 ? 0.5 * B : -0.5 * B;
        double z = eta[2] + R[6] * x + R[7] * y + R[8] * T;
        zmin = fmin(zmin, z);
        zmax = fmax(zmax, z);
    }
    if (!(zmin > 0.0)) {
        snprintf(err, n, "the initial pose init.D = %g m, init.phi = %g rad, init.theta = %g rad lifts a corner of the "
                 "bottom %.3g m out of the calm water; the small-angle hydrostatics need the whole bottom wet: allowed "
                 "(upright, at D = 0) |phi| < %.4g rad, |theta| < %.4g rad, and D in (-%.4g, inf) m (draft %.3g m)",
                 eta[2], eta[3], eta[4], -zmin, atan(2.0 * T / B), atan(2.0 * T / L), T, T);
        return -1;
    }
    if (zmax >= depth) {
        snprintf(err, n, "the initial pose puts the keel at %.4g m depth, below the sea floor at %g m: the draft is "
                 "%.3g m (mass = %g kg); allowed a keel above the sea floor", zmax, depth, T, p[V_M]);
        return -1;
    }
    return 0;
}

static int vessel_check_sea(const double *p, const double *x0, const struct osom_sea_s *sea, char *err, size_t n)
{
    return osom_vessel_type_check_pose(p, x0, sea ? sea->depth : INFINITY, err, n);
}

static int side_count(const double *p) { return 2 * ((int)p[V_NI] + (int)p[V_NJ]) * (int)p[V_NK]; }

/* scratch: the panel points, then a cache of the last wave and drift loads */
#define V_CACHE 16
static int panel_work(const double *p)
{
    int n = (int)p[V_NI] * (int)p[V_NJ], m = side_count(p);
    return 4 * (n > m ? n : m);
}

int osom_vessel_type_nwork(const double *p) { return panel_work(p) + V_CACHE; }

/* Froude-Krylov loads on the four walls of the box hull, from the waterline to
 * the keel: panel centres b, outward normals n, force -p n dA, moment b x F.
 * Adds to tau (body frame, about o_b).                                      */
static void side_loads(const osom_io *io, const double *eta, const double R[9], double tau[6])
{
    const double *p = io->p;
    int ni = (int)p[V_NI], nj = (int)p[V_NJ], nk = (int)p[V_NK], n = side_count(p);
    double L = p[V_L], B = p[V_B], T = draft(p);
    double dx = L / ni, dy = B / nj, dz = T / nk;
    double *x = io->work, *y = x + n, *z = y + n, *pr = z + n;
    /* the panels in a fixed order: starboard, port (along x), bow, stern (along y) */
    int k = 0;
    for (int w = 0; w < 4; w++) {
        int na = w < 2 ? ni : nj;
        for (int a = 0; a < na; a++)
            for (int c = 0; c < nk; c++, k++) {
                double b[3];
                b[2] = (c + 0.5) * dz;
                if (w < 2) { b[0] = -0.5 * L + (a + 0.5) * dx; b[1] = w == 0 ? 0.5 * B : -0.5 * B; }
                else       { b[1] = -0.5 * B + (a + 0.5) * dy; b[0] = w == 2 ? 0.5 * L : -0.5 * L; }
                x[k] = eta[0] + R[0] * b[0] + R[1] * b[1] + R[2] * b[2];
                y[k] = eta[1] + R[3] * b[0] + R[4] * b[1] + R[5] * b[2];
                z[k] = eta[2] + R[6] * b[0] + R[7] * b[1] + R[8] * b[2];
            }
    }
    osom_sea_eval_at(io->sea, io->t, n, x, y, z, p[V_RHO], NULL, pr);
    k = 0;
    for (int w = 0; w < 4; w++) {
        int na = w < 2 ? ni : nj;
        double dA = (w < 2 ? dx : dy) * dz;
        for (int a = 0; a < na; a++)
            for (int c = 0; c < nk; c++, k++) {
                double bz = (c + 0.5) * dz, f = pr[k] * dA;
                if (w < 2) {                   /* normal +-y: force -+ f along y */
                    double bx = -0.5 * L + (a + 0.5) * dx, Fy = w == 0 ? -f : f;
                    tau[1] += Fy; tau[3] -= bz * Fy; tau[5] += bx * Fy;
                } else {                       /* normal +-x: force -+ f along x */
                    double by = -0.5 * B + (a + 0.5) * dy, Fx = w == 2 ? -f : f;
                    tau[0] += Fx; tau[4] += bz * Fx; tau[5] -= by * Fx;
                }
            }
    }
}

/* The same sums, factorised.  A panel centre b = (x_i, y_j, T) sits at
 * p_n = eta_pos + R b, so for component c the phase w t + phi - k.p_n and the
 * decay -k z_n are linear in x_i and in y_j: every term is A_c X_ci Y_cj, and
 *   sum_ij p = rho g sum_c a_c Re[A_c (sum_i X_ci) (sum_j Y_cj)],
 * with x_i and y_j weights for the moments.  The X and Y are geometric in i
 * and j.  Finite depth is two such terms (cosh = two exponentials).  Valid
 * while the clamps of osom_sea_pressure do not act (0 <= z_n <= depth at
 * every panel), which the caller checks at the grid's corners, and, in
 * floating point, while each term's factors stay near the size of the panel
 * terms they make (wl_k_direct; the components beyond it are summed panel by
 * panel, wl_direct).
 * The geometric sums of up to WL_CHUNK terms (component and depth branch) run
 * side by side, in arrays of real and imaginary parts, which the compiler
 * vectorises: the terms are independent.                                   */
#define WL_CHUNK 32
typedef struct {
    int n;                                        /* terms held               */
    double ar[WL_CHUNK], ai[WL_CHUNK], f[WL_CHUNK];   /* A_c, a_c / (1 + e2kh) */
    double xr[WL_CHUNK], xi[WL_CHUNK], qxr[WL_CHUNK], qxi[WL_CHUNK];   /* X_c0, ratio */
    double yr[WL_CHUNK], yi[WL_CHUNK], qyr[WL_CHUNK], qyi[WL_CHUNK];
    double w[WL_CHUNK];                           /* the depth branch's weight */
    /* the exponents of A_c / w, e^{z/2} of x and of y (fastmath.c takes them) */
    double er[3][WL_CHUNK], ei[3][WL_CHUNK];
} wl_terms;

/* sum_i e_i and sum_i (x0 + i d) e_i of e_i = e_0 q^i, i < n, for every term,
 * as e_0 G_n and e_0 (x0 G_n + d H_n) with G_m = sum_{i<m} q^i and
 * H_m = sum_{i<m} i q^i, built along the binary digits of n from the top
 * (P = q^m):
 *   doubling   H_2m = H_m + P (H_m + m G_m),  G_2m = G_m (1 + P),  P <- P^2
 *   plus one   G_m+1 = G_m + P,  H_m+1 = H_m + m P,  P <- P q
 * 3 complex multiplications a binary digit instead of one per term of the
 * series: for n = 20, 13 against 20, and no chain of 20 dependent ones.
 * |q| is near 1, so G, H and P stay bounded and the rounding grows with
 * log n (the moment x0 G + d H cancels as the direct sum did).  n >= 1 (the
 * panel counts are checked).                                                */
OSOM_AVX2_CLONES
static void wl_geometric(int nt, int n, double x0, double d, const double *restrict er,
                         const double *restrict ei, const double *restrict qr, const double *restrict qi,
                         double *restrict sr, double *restrict si, double *restrict mr, double *restrict mi)
{
    double gr[WL_CHUNK], gi[WL_CHUNK], hr[WL_CHUNK], hi[WL_CHUNK], pr[WL_CHUNK], pi[WL_CHUNK];
    for (int t = 0; t < nt; t++) {                /* m = 1: G = 1, H = 0, P = q */
        gr[t] = 1.0; gi[t] = 0.0; hr[t] = hi[t] = 0.0;
        pr[t] = qr[t]; pi[t] = qi[t];
    }
    int top = 0;
    while ((n >> (top + 1)) > 0) top++;
    double m = 1.0;
    for (int b = top - 1; b >= 0; b--) {
        for (int t = 0; t < nt; t++) {            /* doubling */
            double ar = hr[t] + m * gr[t], ai = hi[t] + m * gi[t];
            hr[t] += pr[t] * ar - pi[t] * ai;
            hi[t] += pr[t] * ai + pi[t] * ar;
            double g1r = 1.0 + pr[t], g1i = pi[t];
            double nr = gr[t] * g1r - gi[t] * g1i;
            gi[t] = gr[t] * g1i + gi[t] * g1r;
            gr[t] = nr;
            double p2r = pr[t] * pr[t] - pi[t] * pi[t];
            pi[t] = 2.0 * pr[t] * pi[t];
            pr[t] = p2r;
        }
        m *= 2.0;
        if ((n >> b) & 1) {
            for (int t = 0; t < nt; t++) {        /* plus one */
                gr[t] += pr[t]; gi[t] += pi[t];
                hr[t] += m * pr[t]; hi[t] += m * pi[t];
                double nr = pr[t] * qr[t] - pi[t] * qi[t];
                pi[t] = pr[t] * qi[t] + pi[t] * qr[t];
                pr[t] = nr;
            }
            m += 1.0;
        }
    }
    for (int t = 0; t < nt; t++) {
        double ur = x0 * gr[t] + d * hr[t], ui = x0 * gi[t] + d * hi[t];
        sr[t] = er[t] * gr[t] - ei[t] * gi[t];
        si[t] = er[t] * gi[t] + ei[t] * gr[t];
        mr[t] = er[t] * ur - ei[t] * ui;
        mi[t] = er[t] * ui + ei[t] * ur;
    }
}

/* From h = e^{z/2} (held in er, ei) the ratio q = h^2 and the first term
 * e_0 = e^{-z (n-1)/2} = (1/h)^(n-1), by repeated squaring: one complex
 * exponential per axis and term instead of two.                            */
OSOM_AVX2_CLONES
static void wl_start(int nt, int n, double *restrict er, double *restrict ei, double *restrict qr,
                     double *restrict qi)
{
    double br[WL_CHUNK], bi[WL_CHUNK];
    for (int t = 0; t < nt; t++) {
        double hr = er[t], hi = ei[t], h2 = hr * hr + hi * hi;
        qr[t] = hr * hr - hi * hi; qi[t] = 2.0 * hr * hi;
        br[t] = hr / h2; bi[t] = -hi / h2;          /* 1/h */
        er[t] = 1.0; ei[t] = 0.0;
    }
    for (int k = n - 1; k; k >>= 1) {
        if (k & 1)
            for (int t = 0; t < nt; t++) {
                double r = er[t] * br[t] - ei[t] * bi[t];
                ei[t] = er[t] * bi[t] + ei[t] * br[t];
                er[t] = r;
            }
        if (k > 1)
            for (int t = 0; t < nt; t++) {
                double r = br[t] * br[t] - bi[t] * bi[t];
                bi[t] = 2.0 * br[t] * bi[t];
                br[t] = r;
            }
    }
}

/* add the held terms' f Re[A sx sy], f Re[A sx syy], f Re[A sxx sy] to s[3] */
OSOM_AVX2_CLONES
static void wl_flush(wl_terms *w, int ni, int nj, double x0, double dx, double y0, double dy, double s[3])
{
    double sxr[WL_CHUNK], sxi[WL_CHUNK], mxr[WL_CHUNK], mxi[WL_CHUNK];
    double syr[WL_CHUNK], syi[WL_CHUNK], myr[WL_CHUNK], myi[WL_CHUNK];
    int nt = w->n;
    osom_cexp_batch(nt, w->er[0], w->ei[0], w->ar, w->ai);
    osom_cexp_batch(nt, w->er[1], w->ei[1], w->xr, w->xi);
    osom_cexp_batch(nt, w->er[2], w->ei[2], w->yr, w->yi);
    for (int t = 0; t < nt; t++) { w->ar[t] *= w->w[t]; w->ai[t] *= w->w[t]; }
    wl_start(nt, ni, w->xr, w->xi, w->qxr, w->qxi);
    wl_start(nt, nj, w->yr, w->yi, w->qyr, w->qyi);
    wl_geometric(nt, ni, x0, dx, w->xr, w->xi, w->qxr, w->qxi, sxr, sxi, mxr, mxi);
    wl_geometric(nt, nj, y0, dy, w->yr, w->yi, w->qyr, w->qyi, syr, syi, myr, myi);
    for (int t = 0; t < nt; t++) {
        double complex a = CMPLX(w->ar[t], w->ai[t]);
        double complex asx = a * CMPLX(sxr[t], sxi[t]);
        s[0] += w->f[t] * creal(asx * CMPLX(syr[t], syi[t]));
        s[1] += w->f[t] * creal(asx * CMPLX(myr[t], myi[t]));
        s[2] += w->f[t] * creal(a * CMPLX(mxr[t], mxi[t]) * CMPLX(syr[t], syi[t]));
    }
    w->n = 0;
}

/* The bound of the factorised sums.  They are exact in floating point only
 * while no factor of a term is far larger than the panel terms it stands for
 * (the rounding of every sum and product is relative to its factors):
 *  - dry growth: above the mean surface (z < 0) the series carry the depth law
 *    as it stands, e^{k |z|}, where the pressure takes 1 (z = 0), and the
 *    dry-panel correction subtracts the difference panel by panel.  Both carry
 *    rounding e^{k |z_min|} times the true terms': at k |z_min| = 176 (31 rad/s,
 *    1.8 m of lift) that is 1e76 and the heave force came out as 1e48 N.  So
 *    k |z_min| <= WL_DRY_GROWTH = ln 1024: at most 10 bits given up.
 *  - range: A_c is taken at the grid's centre, e^{-+k z_c}, the first terms of
 *    the series at its edges, e^{-+k R[6] (L - dx)/2} and e^{-+k R[7] (B - dy)/2},
 *    the powers of the ratio up to e^{+-k R[6] L}, e^{+-k R[7] B}: every factor
 *    lies within e^{+-k span}, span = |z_c| + |R[6]| L + |R[7]| B.  With
 *    k span <= WL_EXP_SPAN = 600 none overflows or leaves the normal range
 *    (e^{+-708}, with room for the panel counts' factors n^2 <= 1e6);
 *    beyond it a short wave on a pitched hull gives inf * 0.
 * Inside both, the factorised sums agree with the point-by-point sum to 1e-12
 * of the absolute sum of the panel terms (tests/test_vessel_model.py measures
 * 7e-13 over wave numbers 1e-3..200 rad/m, pitches to 0.2 rad and half the
 * panels dry; 1e-15 at the wave numbers of a sea's energy).  Returns the wave
 * number above which a component is summed panel by panel (wl_direct)
 * instead: only short waves on a pitched, heeled or lifted hull, each at the
 * cost of panel_sum = 1 for that component alone.                          */
#define WL_DRY_GROWTH 6.931471805599453      /* ln 1024 */
#define WL_EXP_SPAN 600.0
static double wl_k_direct(const double *p, const double *eta, const double R[9], double zmin)
{
    double T = draft(p);
    double span = fabs(eta[2] + R[8] * T) + fabs(R[6]) * p[V_L] + fabs(R[7]) * p[V_B];
    double k = WL_EXP_SPAN / span;               /* inf for span 0 */
    return zmin < 0.0 ? fmin(k, WL_DRY_GROWTH / -zmin) : k;
}

/* Component c summed panel by panel with the law of osom_sea_pressure (z
 * clamped at the surface): adds sum_n a f(z_n) cos(th_n), weighted by 1, y_n
 * and x_n (body frame), to s.  x, y, z: the panel points in the order
 * i nj + j, z clamped at 0 (the caller has checked z <= depth).             */
static void wl_direct(const osom_sea *sea, int c, double t, int ni, int nj, const double *x, const double *y,
                      const double *z, double x0, double dx, double y0, double dy, double s[3])
{
    double k = sea->k[c], e2 = sea->e2kh[c], th0 = sea->omega[c] * t + sea->phase[c];
    double kx = sea->kx[c], ky = sea->ky[c], a = sea->amp[c];
    int n = ni * nj, i = 0, j = 0;
    for (int n0 = 0; n0 < n; n0 += WL_CHUNK) {
        int m = n - n0 < WL_CHUNK ? n - n0 : WL_CHUNK;
        double dn[WL_CHUNK], up[WL_CHUNK], th[WL_CHUNK], cd[WL_CHUNK], cu[WL_CHUNK];
        for (int q = 0; q < m; q++) {
            dn[q] = -k * z[n0 + q];
            th[q] = th0 - kx * x[n0 + q] - ky * y[n0 + q];
        }
        osom_expcos_batch(m, dn, th, cd);
        if (e2 > 0.0) {                          /* e^{-k (2h - z)}: one exponent, no overflow */
            double k2h = 2.0 * k * sea->depth;
            for (int q = 0; q < m; q++) up[q] = k * z[n0 + q] - k2h;
            osom_expcos_batch(m, up, th, cu);
            for (int q = 0; q < m; q++) cd[q] = (cd[q] + cu[q]) / (1.0 + e2);
        }
        for (int q = 0; q < m; q++) {
            double f = a * cd[q];
            s[0] += f;
            s[1] += (y0 + j * dy) * f;
            s[2] += (x0 + i * dx) * f;
            if (++j == nj) { j = 0; i++; }
        }
    }
}

/* the factorised terms of components c0 .. c1-1 into w, flushed into s when full */
static inline void wl_add(const osom_io *io, const double *eta, const double R[9], int c0, int c1,
                          wl_terms *restrict w, int ni, int nj, double x0, double dx, double y0, double dy,
                          double s[3])
{
    const osom_sea *sea = io->sea;
    double T = draft(io->p), t = io->t, zc = eta[2] + R[8] * T;
    for (int c = c0; c < c1; c++) {
        double kx = sea->kx[c], ky = sea->ky[c], k = sea->k[c];
        double al = kx * R[0] + ky * R[3], be = kx * R[1] + ky * R[4], ga = kx * R[2] + ky * R[5];
        double th0 = sea->omega[c] * t + sea->phase[c] - kx * eta[0] - ky * eta[1] - ga * T;
        double f = sea->amp[c] / (1.0 + sea->e2kh[c]);
        for (int branch = 0; branch < (sea->e2kh[c] > 0.0 ? 2 : 1); branch++) {
            /* deep-water branch e^{-k z}, and at finite depth e2kh e^{+k z} */
            double sgn = branch ? 1.0 : -1.0;
            int q = w->n++;
            w->w[q] = branch ? sea->e2kh[c] : 1.0;
            w->f[q] = f;
            /* A_c = w e^{sgn k zc + i th0}; e^{z/2} of each axis, z = (sgn k R[6] - i al) dx
             * (wl_start takes it from there) */
            w->er[0][q] = sgn * k * zc;               w->ei[0][q] = th0;
            w->er[1][q] = 0.5 * (sgn * k * R[6] * dx); w->ei[1][q] = -0.5 * (al * dx);
            w->er[2][q] = 0.5 * (sgn * k * R[7] * dy); w->ei[2][q] = -0.5 * (be * dy);
            if (w->n == WL_CHUNK) wl_flush(w, ni, nj, x0, dx, y0, dy, s);
        }
    }
}

/* The factorised sums (the components up to k_direct) and the panel-by-panel
 * ones (above it) into Z, K, M                                              */
static void wave_loads_factorised(const osom_io *io, const double *eta, const double R[9], double k_direct,
                                  double *Z, double *K, double *M)
{
    const double *p = io->p;
    const osom_sea *sea = io->sea;
    int ni = (int)p[V_NI], nj = (int)p[V_NJ], direct = sea->k_max > k_direct;
    double L = p[V_L], B = p[V_B], T = draft(p);
    double dx = L / ni, dy = B / nj, x0 = -0.5 * L + 0.5 * dx, y0 = -0.5 * B + 0.5 * dy;
    double s[3] = {0.0, 0.0, 0.0};                /* sum for Z, K, M */
    wl_terms w;
    w.n = 0;
    if (!direct)
        wl_add(io, eta, R, 0, sea->n, &w, ni, nj, x0, dx, y0, dy, s);
    else
        for (int c = 0; c < sea->n; c++)          /* the runs of components up to k_direct */
            if (sea->k[c] <= k_direct) {
                int c1 = c + 1;
                while (c1 < sea->n && sea->k[c1] <= k_direct) c1++;
                wl_add(io, eta, R, c, c1, &w, ni, nj, x0, dx, y0, dy, s);
                c = c1;                           /* above k_direct, or the end */
            }
    if (w.n) wl_flush(&w, ni, nj, x0, dx, y0, dy, s);
    if (direct) {
        int n = ni * nj;
        double *px = io->work, *py = px + n, *pz = py + n;
        for (int i = 0, q = 0; i < ni; i++)       /* the panel points, z clamped at the surface */
            for (int j = 0; j < nj; j++, q++) {
                double bx = x0 + i * dx, by = y0 + j * dy;
                px[q] = eta[0] + R[0] * bx + R[1] * by + R[2] * T;
                py[q] = eta[1] + R[3] * bx + R[4] * by + R[5] * T;
                pz[q] = fmax(eta[2] + R[6] * bx + R[7] * by + R[8] * T, 0.0);
            }
        for (int c = 0; c < sea->n; c++)
            if (sea->k[c] > k_direct) wl_direct(sea, c, io->t, ni, nj, px, py, pz, x0, dx, y0, dy, s);
    }
    double scale = p[V_RHO] * sea->g * dx * dy;
    *Z = -scale * s[0]; *K = -scale * s[1]; *M = scale * s[2];
}

/* sum_c a (f(0) - f(z)) cos th at one dry panel (x, y, z): a (cos th - e^{-kz}
 * cos th), and at finite depth f = (e^{-kz} + e2 e^{kz}) / (1 + e2), the
 * products by fastmath.c, in chunks.  masked: the components above k_direct
 * (summed panel by panel, nothing to correct) get exponent 0, so no e^{k |z|}
 * overflows, and weight 0.  Inlined with a constant masked, so the loops carry
 * no test when no component is above k_direct.                              */
static inline double dry_panel_dp(const osom_sea *sea, double t, double x, double y, double z, double k_direct,
                                  const int masked)
{
    double dp = 0.0;
    for (int c0 = 0; c0 < sea->n; c0 += WL_CHUNK) {
        int nc = sea->n - c0 < WL_CHUNK ? sea->n - c0 : WL_CHUNK, deep = 1;
        double zero[WL_CHUNK], dn[WL_CHUNK], up[WL_CHUNK], th[WL_CHUNK];
        double c_0[WL_CHUNK], c_dn[WL_CHUNK], c_up[WL_CHUNK];
        for (int a = 0; a < nc; a++) {
            int c = c0 + a;
            double kz = !masked || sea->k[c] <= k_direct ? sea->k[c] * z : 0.0;
            zero[a] = 0.0;
            dn[a] = -kz;
            up[a] = kz;
            th[a] = sea->omega[c] * t + sea->phase[c] - sea->kx[c] * x - sea->ky[c] * y;
            deep &= sea->e2kh[c] == 0.0;
        }
        osom_expcos_batch(nc, zero, th, c_0);
        osom_expcos_batch(nc, dn, th, c_dn);
        if (!deep) osom_expcos_batch(nc, up, th, c_up);
        for (int a = 0; a < nc; a++) {
            int c = c0 + a;
            double e2 = sea->e2kh[c];                /* 0 in deep water: the second branch is nil */
            double fc = e2 > 0.0 ? (c_dn[a] + e2 * c_up[a]) / (1.0 + e2) : c_dn[a];
            dp += (!masked || sea->k[c] <= k_direct ? sea->amp[c] : 0.0) * (c_0[a] - fc);
        }
    }
    return dp;
}

/* The factorised sums evaluate every panel with the depth law as it stands;
 * osom_sea_pressure evaluates a panel above the mean surface (z < 0) at
 * z = 0.  For each such panel add the difference, rho g a (f(0) - f(z)) cos,
 * for the components the factorised sums hold (k <= k_direct), so the result
 * equals the point-by-point sum (only the dry panels cost).                 */
static void dry_panel_correction(const osom_io *io, const double *eta, const double R[9], double k_direct,
                                 double tau[6])
{
    const double *p = io->p;
    const osom_sea *sea = io->sea;
    int ni = (int)p[V_NI], nj = (int)p[V_NJ], masked = sea->k_max > k_direct;
    double L = p[V_L], B = p[V_B], T = draft(p);
    double dx = L / ni, dy = B / nj, dA = dx * dy, rg = p[V_RHO] * sea->g;
    for (int i = 0; i < ni; i++)
        for (int j = 0; j < nj; j++) {
            double bx = -0.5 * L + (i + 0.5) * dx, by = -0.5 * B + (j + 0.5) * dy;
            double z = eta[2] + R[6] * bx + R[7] * by + R[8] * T;
            if (z >= 0.0) continue;
            double x = eta[0] + R[0] * bx + R[1] * by + R[2] * T;
            double y = eta[1] + R[3] * bx + R[4] * by + R[5] * T;
            double dp = masked ? dry_panel_dp(sea, io->t, x, y, z, k_direct, 1)
                               : dry_panel_dp(sea, io->t, x, y, z, k_direct, 0);
            double df = rg * dp * dA;            /* pressure force to add on this panel */
            tau[2] -= df;
            tau[3] -= by * df;
            tau[4] += bx * df;
        }
}

/* wave force on the bottom panels (body frame, about o_b) */
static void wave_loads(const osom_io *io, const double *eta, double tau[6])
{
    const double *p = io->p;
    int ni = (int)p[V_NI], nj = (int)p[V_NJ], n = ni * nj;
    double L = p[V_L], B = p[V_B], T = draft(p);
    double dx = L / ni, dy = B / nj, dA = dx * dy;
    double R[9];
    osom_rot_zyx(eta + 3, R);
    tau[0] = tau[1] = tau[5] = 0.0;
    if (p[V_PANELSUM] == 0.0) {
        /* factorised sums, corrected for the panels above the mean surface;
         * z_n is linear on the grid, so its extremes are at the corners */
        double zmin = INFINITY, zmax = -INFINITY;
        for (int ci = 0; ci < 2; ci++)
            for (int cj = 0; cj < 2; cj++) {
                double bx = ci ? 0.5 * L - 0.5 * dx : -0.5 * L + 0.5 * dx;
                double by = cj ? 0.5 * B - 0.5 * dy : -0.5 * B + 0.5 * dy;
                double zc = eta[2] + R[6] * bx + R[7] * by + R[8] * T;
                zmin = fmin(zmin, zc); zmax = fmax(zmax, zc);
            }
        if (zmax <= io->sea->depth) {
            double k_direct = wl_k_direct(p, eta, R, zmin);
            wave_loads_factorised(io, eta, R, k_direct, &tau[2], &tau[3], &tau[4]);
            if (zmin < 0.0) dry_panel_correction(io, eta, R, k_direct, tau);
            if (p[V_SIDES] != 0.0) side_loads(io, eta, R, tau);
            return;
        }
    }
    double *x = io->work, *y = x + n, *z = y + n, *pr = z + n;
    for (int i = 0; i < ni; i++)
        for (int j = 0; j < nj; j++) {
            double b[3] = {-0.5 * L + (i + 0.5) * dx, -0.5 * B + (j + 0.5) * dy, T};
            int k = i * nj + j;
            x[k] = eta[0] + R[0] * b[0] + R[1] * b[1] + R[2] * b[2];
            y[k] = eta[1] + R[3] * b[0] + R[4] * b[1] + R[5] * b[2];
            z[k] = eta[2] + R[6] * b[0] + R[7] * b[1] + R[8] * b[2];
        }
    osom_sea_eval_at(io->sea, io->t, n, x, y, z, p[V_RHO], NULL, pr);
    double Z = 0.0, K = 0.0, M = 0.0;
    for (int i = 0; i < ni; i++)
        for (int j = 0; j < nj; j++) {
            double f = pr[i * nj + j] * dA;
            Z -= f;
            K -= (-0.5 * B + (j + 0.5) * dy) * f;
            M += (-0.5 * L + (i + 0.5) * dx) * f;
        }
    tau[2] = Z; tau[3] = K; tau[4] = M;
    if (p[V_SIDES] != 0.0) side_loads(io, eta, R, tau);
}

/* Slowly varying wave drift force by Newman's approximation.  Component c
 * (amplitude a, direction th, wave number k) alone pushes the hull along th
 * with the mean force a^2 T_c, T_c = 1/2 rho g C (1 - e^{-2 k T}) b(th):
 * C the drift coefficient (squared reflection coefficient), 1 - e^{-2kT} the
 * share of the deep-water energy flux the draft T intercepts, b the hull's
 * width across the waves, B |cos(th - psi)| + L |sin(th - psi)|.  Newman's
 * T_ij = sqrt(T_i T_j) then makes the difference-frequency force the squared
 * envelope F(t) = |sum_c a_c sqrt(T_c) e^{i theta_c}|^2, theta_c the phase at
 * the body origin, acting along the energy-weighted mean direction.  Returns
 * the force in {b}; no yaw moment (the hull's drift centre is at o_b).      */
static void drift_loads(const osom_io *io, const double *eta, double fb[2])
{
    const double *p = io->p;
    const osom_sea *sea = io->sea;
    double T = draft(p), L = p[V_L], B = p[V_B];
    double complex S = 0.0;
    double cx = 0.0, cy = 0.0;
    for (int c = 0; c < sea->n; c++) {
        double rel = sea->dir[c] - eta[5];
        double width = B * fabs(cos(rel)) + L * fabs(sin(rel));
        double Tc = 0.5 * p[V_RHO] * sea->g * p[V_CDRIFT] * (1.0 - exp(-2.0 * sea->k[c] * T)) * width;
        double th = sea->omega[c] * io->t + sea->phase[c] - sea->kx[c] * eta[0] - sea->ky[c] * eta[1];
        S += sea->amp[c] * sqrt(Tc) * cexp(I * th);
        double e = sea->amp[c] * sea->amp[c];
        cx += e * cos(sea->dir[c]);
        cy += e * sin(sea->dir[c]);
    }
    double F = creal(S) * creal(S) + cimag(S) * cimag(S);
    double mean = atan2(cy, cx) - eta[5];
    fb[0] = F * cos(mean);
    fb[1] = F * sin(mean);
}

/* hydro_model = 1: the database's excitation, and its mean drift (x, y as
 * the drift signals, heave to yaw added to the wave loads) where it has one,
 * else Newman's approximation of drift_loads above                        */
static void bem_loads(const osom_io *io, const double *eta, double tw[6], double fd[2])
{
    const double *p = io->p;
    if (!io->sea) return;
    double d6[6];
    int drift = p[V_DRIFT] != 0.0, db_drift = drift && io->hydro->has_drift;
    if (p[V_WAVES] != 0.0 || db_drift) osom_hydro_excitation(io->hydro, io->sea, io->t, eta, tw, d6);
    if (p[V_WAVES] == 0.0)
        for (int i = 0; i < 6; i++) tw[i] = 0.0;
    if (db_drift) {
        fd[0] = d6[0]; fd[1] = d6[1];
        for (int i = 2; i < 6; i++) tw[i] += d6[i];
    } else if (drift) {
        drift_loads(io, eta, fd);
    }
}

void osom_vessel_type_rhs(const osom_io *io, const osom_vessel_par *v, const double eta[6],
                          const double nu[6], int width, double f[6], double tw[6], double fd[2])
{
    const double *p = io->p;
    const int bem = p[V_HMODEL] != 0.0 && io->hydro;
    for (int i = 0; i < 6; i++) tw[i] = 0.0;
    fd[0] = fd[1] = 0.0;
    /* The wave loads depend only on (t, eta): a difference-quotient Jacobian column
     * for any other state repeats the last evaluation, so it is kept (bitwise
     * equal inputs give the stored result; a pure function, nothing else cached). */
    double *c = io->work + panel_work(p);        /* [valid, t, eta(6), tw(6), fd(2)] */
    int hit = c[0] == 1.0 && c[1] == io->t;
    for (int i = 0; hit && i < 6; i++) hit = c[2 + i] == eta[i];
    if (hit) {
        memcpy(tw, c + 8, 6 * sizeof(double));
        fd[0] = c[14]; fd[1] = c[15];
    } else {
        if (bem) {
            bem_loads(io, eta, tw, fd);
        } else {
            if (io->sea && p[V_WAVES] != 0.0) wave_loads(io, eta, tw);
            if (io->sea && p[V_DRIFT] != 0.0) drift_loads(io, eta, fd);
        }
        c[0] = 1.0; c[1] = io->t;
        memcpy(c + 2, eta, 6 * sizeof(double));
        memcpy(c + 8, tw, 6 * sizeof(double));
        c[14] = fd[0]; c[15] = fd[1];
    }
    double tau[6], nu_c[6];
    for (int i = 0; i < 6; i++) tau[i] = tw[i] + io->u[i];
    tau[0] += fd[0];
    tau[1] += fd[1];
    for (int j = 0; j + width <= io->nin; j += width)  /* linked force providers (DP) */
        for (int i = 0; i < 6; i++) tau[i] += io->in[j + i];
    osom_vessel_current_body(p[V_UC], p[V_DIRC], eta[5], nu_c);
    osom_vessel_par vh = *v;
    if (p[V_HYDRO] == 0.0 || bem) vh.A_wp = vh.GM_T = vh.GM_L = 0.0;
    if (bem && p[V_HYDRO] != 0.0) {                /* C eta_h of the database */
        double g[6];
        osom_cummins_restoring(io->hydro, eta, g);
        for (int i = 0; i < 6; i++) tau[i] -= g[i];
    }
    osom_vessel_rhs(&vh, eta, nu, nu_c, tau, f);
}

static void vessel_eval(osom_io *io)
{
    const double *p = io->p, *eta = io->x, *nu = io->x + 6;
    osom_vessel_par v;
    osom_vessel_type_par(io, &v);
    double tw[6], fd[2], f[6];
    osom_vessel_type_rhs(io, &v, eta, nu, 6, f, tw, fd);
    double M[36];
    osom_vessel_mass(&v, M);
    if (osom_mat6_solve_spd(M, f, io->dx + 6) != 0)
        for (int i = 0; i < 6; i++) io->dx[6 + i] = NAN;       /* caught by the solver */
    if (osom_eta_dot(eta, nu, io->dx) != 0)
        for (int i = 0; i < 6; i++) io->dx[i] = NAN;           /* pitch at +-90 deg */
    if (io->sig) {
        double *s = io->sig, Mn[6], ke = 0.0;
        for (int i = 0; i < 6; i++) s[i] = tw[i];
        s[6] = fd[0];
        s[7] = fd[1];
        s[8] = io->sea ? osom_sea_elevation(io->sea, eta[0], eta[1], io->t) : 0.0;
        s[9] = draft(p);
        osom_mat6_mulv(M, nu, Mn);
        for (int i = 0; i < 6; i++) ke += 0.5 * nu[i] * Mn[i];
        s[10] = ke;
        s[11] = osom_vessel_type_potential(io, &v, eta);
    }
}

double osom_vessel_type_potential(const osom_io *io, const osom_vessel_par *v, const double eta[6])
{
    const double *p = io->p;
    if (p[V_HYDRO] == 0.0) return 0.0;
    if (p[V_HMODEL] != 0.0 && io->hydro) return osom_cummins_potential(io->hydro, eta);
    return osom_vessel_potential(v, eta);
}

static void vessel_outputs(osom_io *io)
{
    for (int i = 0; i < 12; i++) io->out[i] = io->x[i];
}

/* Jacobian structure: every output is its state (the accelerations read
 * everything, the default).  Without it the pattern had every link reading
 * every input of the vessel: with a radiation memory (hydro = "bem") its
 * rows all read all 116 memory states, 12415 entries of 145^2, so 'auto'
 * chose the dense LU for the Table 3.1 case.                               */
static int vessel_out_deps(const double *p, const struct osom_hydro_s *hydro, int k, unsigned char *own)
{
    (void)p; (void)hydro;
    own[k] = 1;
    return 0;
}

static const char *const vessel_bodies[] = {"hull"};
static const int vessel_limits[OSOM_VESSEL_NLIMIT][2] = OSOM_VESSEL_LIMITS;

static void vessel_poses(const osom_io *io, double *pose)
{
    osom_rot_zyx(io->x + 3, pose);
    for (int i = 0; i < 3; i++) pose[9 + i] = io->x[i];
}

/* the hull of the animation: the parametric supply vessel of hull_mesh.c, sized
 * from the hull's length, beam and draft, the main deck 3 m above the waterline */
int osom_vessel_type_hull_mesh(const double *p, void *body, char *err, size_t n)
{
    double T = draft(p);
    return osom_mesh_hull(p[V_L], p[V_B], T, T + OSOM_HULL_FREEBOARD, (osom_body *)body, err, n);
}

static int vessel_body_mesh(const double *p, int k, void *body, char *err, size_t n)
{
    (void)k;
    return osom_vessel_type_hull_mesh(p, body, err, n);
}

const osom_comp_type osom_type_vessel = {
    .name = "vessel", .doc = "6-DOF vessel: rigid body, hydrostatics, damping, current, wave loads",
    .nports = 0, .ports = NULL,
    .np = V_NP, .params = vessel_params,
    .nx = 12, .states = vessel_states,
    .nsig = 12, .signals = vessel_signals,
    .nout = 12, .outs = vessel_outs,
    .nu = 6, .inputs = vessel_inputs,
    .min_links = 0, .max_links = 4, .link_out = "fx", .link_width = 6,
    .check = osom_vessel_type_check, .outputs = vessel_outputs, .eval = vessel_eval, .nwork = osom_vessel_type_nwork,
    .check_sea = vessel_check_sea, .check_hydro = vessel_check_hydro,
    .nbody_max = 1, .bodies = vessel_bodies, .poses = vessel_poses, .body_mesh = vessel_body_mesh,
    .out_deps = vessel_out_deps,
    .nlimit = OSOM_VESSEL_NLIMIT, .limits = vessel_limits,
};
