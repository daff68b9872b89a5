/* test_vessel.c - C unit tests of the vessel's rigid-body physics
 * (kinematics.c, vessel.c; conventions in vessel.h). */
/* Each property is checked against something computed independently here:
 * elementary rotations multiplied out (thesis eqs. 2.10-2.12, 3.2), a finite
 * difference of R, Newton-Euler for the Coriolis terms, the kinetic energy
 * of the CG's translation plus the rotation about it (thesis eq. 3.4),
 * Fossen's closed-form C_A for a diagonal added mass, and free and damped
 * decays integrated by RK4 in this file.  Random cases come from a seeded
 * LCG of our own.  The last line printed is "N passed, M failed"; the exit
 * status is non-zero if anything failed.  Built by CMake with
 * -DOSOM_C_TESTS=ON (target test_vessel); run under AddressSanitizer and
 * LeakSanitizer by .ci/asan.sh.                                             */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "marine/vessel.h"
#include "marine/hydro_db.h"
#include "core/names.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define CHECK_SEED 0x9e3779b97f4a7c15ull
#include "check.h"



/* ---- independent reference algebra ------------------------------------------- */

static void ref_mul3(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++) s += A[3 * i + k] * B[3 * k + j];
            C[3 * i + j] = s;
        }
}
static void ref_mv3(const double A[9], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++) y[i] = A[3 * i] * x[0] + A[3 * i + 1] * x[1] + A[3 * i + 2] * x[2];
}
static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static double dot(const double *a, const double *b, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += a[i] * b[i];
    return s;
}
static double det3(const double A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6])
           + A[2] * (A[3] * A[7] - A[4] * A[6]);
}
static double maxabs(const double *a, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++) m = fmax(m, fabs(a[i]));
    return m;
}
static void mv6(const double A[36], const double x[6], double y[6])
{
    for (int i = 0; i < 6; i++) {
        y[i] = 0;
        for (int j = 0; j < 6; j++) y[i] += A[6 * i + j] * x[j];
    }
}

/* thesis eqs. 2.10-2.12: the elementary rotations */
static void ref_Rx(double a, double R[9])
{
    double r[9] = {1, 0, 0, 0, cos(a), -sin(a), 0, sin(a), cos(a)};
    memcpy(R, r, sizeof r);
}
static void ref_Ry(double a, double R[9])
{
    double r[9] = {cos(a), 0, sin(a), 0, 1, 0, -sin(a), 0, cos(a)};
    memcpy(R, r, sizeof r);
}
static void ref_Rz(double a, double R[9])
{
    double r[9] = {cos(a), -sin(a), 0, sin(a), cos(a), 0, 0, 0, 1};
    memcpy(R, r, sizeof r);
}
/* eq. 3.2: R = Rz(psi) Ry(theta) Rx(phi) */
static void ref_R(const double Th[3], double R[9])
{
    double X[9], Y[9], Z[9], ZY[9];
    ref_Rx(Th[0], X);
    ref_Ry(Th[1], Y);
    ref_Rz(Th[2], Z);
    ref_mul3(Z, Y, ZY);
    ref_mul3(ZY, X, R);
}

/* ---- the test vessel (Table 3.1: 107 m x 22 m, 2350 t) --------------------------- */

static void vessel_par(osom_vessel_par *p, int coupled)
{
    memset(p, 0, sizeof *p);
    const double L = 107.0, B = 22.0, m = 2350e3;
    p->m = m;
    p->rho = 1025.0;
    p->g = 9.81;
    p->V = m / p->rho;
    p->A_wp = 0.8 * L * B;
    p->GM_T = 2.0;
    p->GM_L = 150.0;
    const double Ixx = m * pow(0.35 * B, 2), Iyy = m * pow(0.26 * L, 2), Izz = Iyy;
    p->I_g[0] = Ixx;
    p->I_g[4] = Iyy;
    p->I_g[8] = Izz;
    const double A[6] = {0.05 * m, 0.8 * m, 1.0 * m, 0.25 * Ixx, 1.0 * Iyy, 0.6 * Izz};
    for (int i = 0; i < 6; i++) p->M_A[7 * i] = A[i];
    if (coupled) {                 /* CG off o_b, a product of inertia, coupled M_A */
        p->r_g[0] = -2.0; p->r_g[1] = 0.3; p->r_g[2] = -1.5;
        p->I_g[2] = p->I_g[6] = -0.03 * Ixx;
        p->M_A[6 * 1 + 5] = p->M_A[6 * 5 + 1] = 0.02 * m * L;   /* sway-yaw    */
        p->M_A[6 * 2 + 4] = p->M_A[6 * 4 + 2] = -0.01 * m * L;  /* heave-pitch */
        p->M_A[6 * 1 + 3] = p->M_A[6 * 3 + 1] = -0.05 * m * B;  /* sway-roll   */
    }
}

/* the vessel's damping: linear about 5 % of critical in heave, roll, pitch */
static void vessel_damping(osom_vessel_par *p)
{
    double M[36];
    osom_vessel_mass(p, M);
    const double rg = p->rho * p->g;
    const double k[6] = {0, 0, rg * p->A_wp, rg * p->V * p->GM_T, rg * p->V * p->GM_L, 0};
    for (int i = 0; i < 6; i++) {
        const double kk = k[i] > 0 ? k[i] : 1e5;
        p->D_l[7 * i] = 2 * 0.05 * sqrt(kk * M[7 * i]);
    }
    p->d_q[0] = 0.5 * p->rho * 1.0 * 22 * 5.0;      /* 0.5 rho C_D A_p, eq. 4.10 */
    p->d_q[1] = 0.5 * p->rho * 1.0 * 107 * 5.0;
    p->d_q[2] = 0.5 * p->rho * 1.0 * 107 * 22;
    p->d_q[3] = 1e8;
}

/* ---- rotations ---------------------------------------------------------------------- */

static void test_rotation(void)
{
    SECTION("rotation");
    double worst_orth = 0, worst_det = 0, worst_prod = 0;
    for (int n = 0; n < 500; n++) {
        double Th[3], R[9], Rr[9], RtR[9];
        urand_vec(Th, 3, -M_PI, M_PI);
        osom_rot_zyx(Th, R);
        ref_R(Th, Rr);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double s = 0;
                for (int k = 0; k < 3; k++) s += R[3 * k + i] * R[3 * k + j];
                RtR[3 * i + j] = s - (i == j);
            }
        worst_orth = fmax(worst_orth, maxabs(RtR, 9));
        worst_det = fmax(worst_det, fabs(det3(R) - 1));
        for (int k = 0; k < 9; k++) worst_prod = fmax(worst_prod, fabs(R[k] - Rr[k]));
    }
    CHECK(worst_orth < 1e-14, "R^T R = I over 500 random angles: worst %.3g", worst_orth);
    CHECK(worst_det < 1e-14, "det R = 1 over 500 random angles: worst %.3g", worst_det);
    CHECK(worst_prod < 1e-15, "R = Rz Ry Rx (eqs. 2.10-2.12, 3.2): worst %.3g", worst_prod);

    /* signs with z down: a positive heading turns the bow east, a positive roll
     * puts starboard down, a positive pitch lifts the bow */
    double R[9], x[3], e_x[3] = {1, 0, 0}, e_y[3] = {0, 1, 0};
    osom_rot_zyx((double[3]){0, 0, M_PI / 2}, R);
    ref_mv3(R, e_x, x);
    CHECK(fabs(x[0]) < 1e-15 && fabs(x[1] - 1) < 1e-15, "psi = 90 deg: bow points east");
    osom_rot_zyx((double[3]){0.1, 0, 0}, R);
    ref_mv3(R, e_y, x);
    CHECK(x[2] > 0, "phi > 0: starboard goes down (z %.3g)", x[2]);
    osom_rot_zyx((double[3]){0, 0.1, 0}, R);
    ref_mv3(R, e_x, x);
    CHECK(x[2] < 0, "theta > 0: bow goes up (z %.3g)", x[2]);
}

static void test_skew(void)
{
    SECTION("skew");
    double worst = 0, worst_t = 0;
    for (int n = 0; n < 100; n++) {
        double a[3], b[3], S[9], Sb[3], c[3];
        urand_vec(a, 3, -5, 5);
        urand_vec(b, 3, -5, 5);
        osom_skew(a, S);
        ref_mv3(S, b, Sb);
        cross(a, b, c);
        for (int i = 0; i < 3; i++) worst = fmax(worst, fabs(Sb[i] - c[i]));
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) worst_t = fmax(worst_t, fabs(S[3 * i + j] + S[3 * j + i]));
    }
    CHECK(worst < 1e-13, "S(a) b = a x b: worst %.3g", worst);
    CHECK(worst_t == 0, "S^T = -S: worst %.3g", worst_t);
}

static void test_euler_rates(void)
{
    SECTION("euler_rates");
    double worst_fd = 0, worst_inv = 0;
    const double h = 1e-5;
    for (int n = 0; n < 300; n++) {
        double Th[3], w[3], T[9], Tw[3], Rp[9], Rm[9], R[9], S[9], RS[9], Tp[3], Tm[3];
        urand_vec(Th, 3, -M_PI, M_PI);
        Th[1] = urand(-1.3, 1.3);
        urand_vec(w, 3, -1, 1);
        CHECK(osom_euler_rate_T(Th, T) == 0, "T regular at theta %.3f", Th[1]);
        ref_mv3(T, w, Tw);
        for (int i = 0; i < 3; i++) { Tp[i] = Th[i] + h * Tw[i]; Tm[i] = Th[i] - h * Tw[i]; }
        ref_R(Tp, Rp);
        ref_R(Tm, Rm);
        ref_R(Th, R);
        double wx[9] = {0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0};
        memcpy(S, wx, sizeof S);
        ref_mul3(R, S, RS);                            /* R_dot = R S(w) */
        for (int k = 0; k < 9; k++)
            worst_fd = fmax(worst_fd, fabs((Rp[k] - Rm[k]) / (2 * h) - RS[k]));
        /* T^-1 = [[1, 0, -s th], [0, c phi, c th s phi], [0, -s phi, c th c phi]] (eq. 3.1) */
        const double sp = sin(Th[0]), cp = cos(Th[0]), st = sin(Th[1]), ct = cos(Th[1]);
        double Ti[9] = {1, 0, -st, 0, cp, ct * sp, 0, -sp, ct * cp}, P[9];
        ref_mul3(Ti, T, P);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) worst_inv = fmax(worst_inv, fabs(P[3 * i + j] - (i == j)));
    }
    CHECK(worst_fd < 1e-8, "R_dot = R S(w) vs central difference of R along T w: worst %.3g", worst_fd);
    CHECK(worst_inv < 1e-12, "T^-1(Theta) T(Theta) = I: worst %.3g", worst_inv);

    /* the singularity is reported, the output stays finite */
    double T[9];
    const double sing[4] = {M_PI / 2, -M_PI / 2, M_PI / 2 + 1e-8, 3 * M_PI / 2};
    for (int k = 0; k < 4; k++) {
        int rc = osom_euler_rate_T((double[3]){0.2, sing[k], 0.1}, T);
        int finite = 1;
        for (int i = 0; i < 9; i++) finite &= isfinite(T[i]);
        CHECK(rc == -1 && finite, "theta = %.10f: rc %d (expected -1), finite %d", sing[k], rc, finite);
    }
    CHECK(osom_euler_rate_T((double[3]){0.2, M_PI / 2 - 1e-3, 0.1}, T) == 0, "theta 1 mrad off 90 deg is regular");
    CHECK(osom_euler_rate_T((double[3]){0, NAN, 0}, T) == -1, "theta NaN reported");

    /* eta_dot = [R v; T w] */
    double worst = 0;
    for (int n = 0; n < 100; n++) {
        double eta[6], nu[6], ed[6], R[9], T2[9], a[3], b[3];
        urand_vec(eta, 6, -2, 2);
        eta[4] = urand(-1.2, 1.2);
        urand_vec(nu, 6, -3, 3);
        CHECK(osom_eta_dot(eta, nu, ed) == 0, "eta_dot regular");
        ref_R(eta + 3, R);
        ref_mv3(R, nu, a);
        osom_euler_rate_T(eta + 3, T2);
        ref_mv3(T2, nu + 3, b);
        for (int i = 0; i < 3; i++) worst = fmax(worst, fmax(fabs(ed[i] - a[i]), fabs(ed[3 + i] - b[i])));
    }
    CHECK(worst < 1e-13, "eta_dot = [R v; T w]: worst %.3g", worst);
    double ed[6];
    CHECK(osom_eta_dot((double[6]){0, 0, 0, 0, M_PI / 2, 0}, (double[6]){1, 1, 1, 1, 1, 1}, ed) == -1,
          "eta_dot reports the singularity");
}

/* ---- linear algebra ----------------------------------------------------------------- */

static void test_cholesky(void)
{
    SECTION("cholesky");
    double worst = 0, worst_alias = 0;
    for (int n = 0; n < 200; n++) {
        double B[36], A[36], b[6], x[6], x2[6], Ax[6];
        urand_vec(B, 36, -1, 1);
        const double scale = pow(10.0, urand(-3, 9));  /* like a mass matrix: 1e6 .. 1e10 */
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                double s = i == j ? 0.05 : 0.0;
                for (int k = 0; k < 6; k++) s += B[6 * i + k] * B[6 * j + k];
                A[6 * i + j] = scale * s;
            }
        urand_vec(b, 6, -1e6, 1e6);
        CHECK(osom_mat6_solve_spd(A, b, x) == 0, "SPD solve");
        mv6(A, x, Ax);
        double r = 0, sA = maxabs(A, 36), sx = maxabs(x, 6);
        for (int i = 0; i < 6; i++) r = fmax(r, fabs(Ax[i] - b[i]));
        worst = fmax(worst, r / fmax(maxabs(b, 6), sA * sx));
        double L[36];
        CHECK(osom_mat6_chol(A, L) == 0, "factor");
        memcpy(x2, b, sizeof b);
        osom_mat6_chol_solve(L, x2, x2);               /* x aliasing b */
        for (int i = 0; i < 6; i++) worst_alias = fmax(worst_alias, fabs(x2[i] - x[i]) / sx);
    }
    CHECK(worst < 1e-12, "Cholesky residual |A x - b| / max(|b|, |A||x|): worst %.3g", worst);
    CHECK(worst_alias < 1e-15, "chol_solve with x aliasing b: worst %.3g", worst_alias);

    double A[36] = {0}, x[6], b[6] = {1, 1, 1, 1, 1, 1};
    for (int i = 0; i < 6; i++) A[7 * i] = 1;
    A[7 * 4] = -1;
    CHECK(osom_mat6_solve_spd(A, b, x) == -1 && maxabs(x, 6) == 0, "indefinite: -1 and x = 0");
    A[7 * 4] = 1;
    A[1] = A[6] = 2;                                    /* |off-diagonal| > diagonal */
    CHECK(osom_mat6_solve_spd(A, b, x) == -1, "not positive definite: -1");
    A[1] = A[6] = NAN;
    CHECK(osom_mat6_solve_spd(A, b, x) == -1, "NaN: -1");
    double y[6];
    A[1] = A[6] = 0.5;
    osom_mat6_mulv(A, b, y);
    mv6(A, b, x);
    CHECK(maxabs(y, 6) == maxabs(x, 6) && y[0] == x[0] && y[1] == x[1], "mat6_mulv");
}

/* ---- mass, kinetic energy, Coriolis ------------------------------------------------------ */

static void random_par(osom_vessel_par *p)
{
    vessel_par(p, 1);
    urand_vec(p->r_g, 3, -10, 10);
    double B[9];
    urand_vec(B, 9, -1, 1);
    for (int i = 0; i < 3; i++)                         /* I_g = m (B B^T + 0.1 I) * 100 m^2 */
        for (int j = 0; j < 3; j++) {
            double s = i == j ? 0.1 : 0.0;
            for (int k = 0; k < 3; k++) s += B[3 * i + k] * B[3 * j + k];
            p->I_g[3 * i + j] = p->m * 100.0 * s;
        }
}

static void test_mass_rb(void)
{
    SECTION("mass_rb");
    double worst_sym = 0, worst_ke = 0;
    int spd = 1;
    for (int n = 0; n < 300; n++) {
        osom_vessel_par p;
        random_par(&p);
        double M[36], L[36], nu[6], Mnu[6];
        osom_vessel_mass_rb(&p, M);
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) worst_sym = fmax(worst_sym, fabs(M[6 * i + j] - M[6 * j + i]));
        spd &= osom_mat6_chol(M, L) == 0;
        urand_vec(nu, 6, -3, 3);
        mv6(M, nu, Mnu);
        const double ke = 0.5 * dot(nu, Mnu, 6);
        /* eq. 3.4/3.6: v_cg = v + w x r_g; T = 1/2 m |v_cg|^2 + 1/2 w^T I_g w */
        double wr[3], vcg[3], Iw[3];
        cross(nu + 3, p.r_g, wr);
        for (int i = 0; i < 3; i++) vcg[i] = nu[i] + wr[i];
        ref_mv3(p.I_g, nu + 3, Iw);
        const double ke_ref = 0.5 * p.m * dot(vcg, vcg, 3) + 0.5 * dot(nu + 3, Iw, 3);
        worst_ke = fmax(worst_ke, fabs(ke - ke_ref) / ke_ref);
    }
    CHECK(worst_sym == 0, "M_RB symmetric: worst %.3g", worst_sym);
    CHECK(spd, "M_RB positive definite (Cholesky) for 300 random r_g, I_g");
    CHECK(worst_ke < 1e-12, "1/2 nu^T M_RB nu = 1/2 m |v + w x r_g|^2 + 1/2 w^T I_g w: worst rel %.3g", worst_ke);

    /* r_g = 0: M_RB = diag(m, m, m, I_g) */
    osom_vessel_par p;
    vessel_par(&p, 0);
    double M[36], Mt[36];
    osom_vessel_mass_rb(&p, M);
    int ok = 1;
    for (int i = 0; i < 36; i++) ok &= M[i] == (i == 0 || i == 7 || i == 14 ? p.m : 0.0) + (i == 21 ? p.I_g[0] : 0) + (i == 28 ? p.I_g[4] : 0) + (i == 35 ? p.I_g[8] : 0);
    CHECK(ok, "r_g = 0: M_RB = diag(m, m, m, Ixx, Iyy, Izz)");
    osom_vessel_mass(&p, Mt);
    ok = 1;
    for (int i = 0; i < 36; i++) ok &= Mt[i] == M[i] + p.M_A[i];
    CHECK(ok, "osom_vessel_mass = M_RB + M_A");
}

static void test_coriolis(void)
{
    SECTION("coriolis");
    double worst_skew = 0, worst_work = 0, worst_ne = 0, worst_ca = 0, worst_ca_work = 0;
    for (int n = 0; n < 300; n++) {
        osom_vessel_par p;
        random_par(&p);
        double nu[6], C[36], Cnu[6], M[36];
        urand_vec(nu, 6, -3, 3);
        osom_vessel_coriolis_rb(&p, nu, C);
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++)
                worst_skew = fmax(worst_skew, fabs(C[6 * i + j] + C[6 * j + i]) / maxabs(C, 36));
        double work = 0, wabs = 0;
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                work += nu[i] * C[6 * i + j] * nu[j];
                wabs += fabs(nu[i] * C[6 * i + j] * nu[j]);
            }
        worst_work = fmax(worst_work, fabs(work) / wabs);
        /* Newton-Euler about o_b: C_RB nu = [m w x (v + w x r_g); w x I_o w + m r_g x (w x v)] */
        mv6(C, nu, Cnu);
        const double *v = nu, *w = nu + 3;
        double wr[3], vw[3], f[3], wv[3], rwv[3], Iow[3], wIow[3], mom[3];
        cross(w, p.r_g, wr);
        for (int i = 0; i < 3; i++) vw[i] = p.m * (v[i] + wr[i]);
        cross(w, vw, f);
        osom_vessel_mass_rb(&p, M);
        for (int i = 0; i < 3; i++) Iow[i] = M[6 * (3 + i) + 3] * w[0] + M[6 * (3 + i) + 4] * w[1] + M[6 * (3 + i) + 5] * w[2];
        /* I_o independently: I_g + m (|r|^2 I - r r^T) (parallel axes) */
        double Io_ref[9], r2 = dot(p.r_g, p.r_g, 3);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                Io_ref[3 * i + j] = p.I_g[3 * i + j] + p.m * ((i == j) * r2 - p.r_g[i] * p.r_g[j]);
        ref_mv3(Io_ref, w, Iow);
        cross(w, Iow, wIow);
        cross(w, v, wv);
        cross(p.r_g, wv, rwv);
        for (int i = 0; i < 3; i++) mom[i] = wIow[i] + p.m * rwv[i];
        double sc = fmax(maxabs(Cnu, 6), 1.0), e = 0;
        for (int i = 0; i < 3; i++) e = fmax(e, fmax(fabs(Cnu[i] - f[i]), fabs(Cnu[3 + i] - mom[i])));
        worst_ne = fmax(worst_ne, e / sc);

        /* added mass: the m2c form of the (coupled) M_A is skew too */
        double CA[36];
        osom_vessel_coriolis_added(p.M_A, nu, CA);
        work = wabs = 0;
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                work += nu[i] * CA[6 * i + j] * nu[j];
                wabs += fabs(nu[i] * CA[6 * i + j] * nu[j]);
            }
        worst_ca_work = fmax(worst_ca_work, fabs(work) / wabs);
    }
    CHECK(worst_skew < 1e-15, "C_RB + C_RB^T = 0: worst %.3g", worst_skew);
    CHECK(worst_work < 1e-12, "nu^T C_RB(nu) nu = 0 (relative to sum |nu_i C_ij nu_j|): worst %.3g", worst_work);
    CHECK(worst_ne < 1e-12, "C_RB nu = Newton-Euler about o_b with CG offset: worst rel %.3g", worst_ne);
    CHECK(worst_ca_work < 1e-12, "nu_r^T C_A(nu_r) nu_r = 0: worst %.3g", worst_ca_work);

    /* diagonal M_A: Fossen's closed form (a_i = -A_ii nu_i in his X_udot sign) */
    osom_vessel_par p;
    vessel_par(&p, 0);
    for (int n = 0; n < 50; n++) {
        double nu[6], CA[36];
        urand_vec(nu, 6, -3, 3);
        osom_vessel_coriolis_added(p.M_A, nu, CA);
        double a1 = -p.M_A[0] * nu[0], a2 = -p.M_A[7] * nu[1], a3 = -p.M_A[14] * nu[2];
        double b1 = -p.M_A[21] * nu[3], b2 = -p.M_A[28] * nu[4], b3 = -p.M_A[35] * nu[5];
        const double ref[36] = {0, 0, 0, 0, -a3, a2,
                                0, 0, 0, a3, 0, -a1,
                                0, 0, 0, -a2, a1, 0,
                                0, -a3, a2, 0, -b3, b2,
                                a3, 0, -a1, b3, 0, -b1,
                                -a2, a1, 0, -b2, b1, 0};
        for (int k = 0; k < 36; k++) worst_ca = fmax(worst_ca, fabs(CA[k] - ref[k]) / maxabs(ref, 36));
    }
    CHECK(worst_ca < 1e-15, "C_A for a diagonal M_A = Fossen's closed form: worst %.3g", worst_ca);

    /* m2c uses the symmetric part of M */
    double M[36], Ms[36], nu[6], C1[36], C2[36];
    urand_vec(M, 36, -1, 1);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) Ms[6 * i + j] = 0.5 * (M[6 * i + j] + M[6 * j + i]);
    urand_vec(nu, 6, -1, 1);
    osom_coriolis_m2c(M, nu, C1);
    osom_coriolis_m2c(Ms, nu, C2);
    double e = 0;
    for (int k = 0; k < 36; k++) e = fmax(e, fabs(C1[k] - C2[k]));
    CHECK(e < 1e-15, "m2c(M) = m2c(sym(M)): %.3g", e);
}

/* ---- hydrostatics, damping, current -------------------------------------------------- */

static double ref_potential(const osom_vessel_par *p, const double eta[6])
{
    const double rg = p->rho * p->g;
    return 0.5 * rg * p->A_wp * eta[2] * eta[2] + rg * p->V * p->GM_T * (1 - cos(eta[3]))
           + rg * p->V * p->GM_L * (1 - cos(eta[4]));
}

static void test_restoring(void)
{
    SECTION("restoring");
    osom_vessel_par p;
    vessel_par(&p, 1);
    const double rg = p.rho * p.g;
    double g[6], gp[6], gm[6];
    osom_vessel_restoring(&p, (double[6]){0, 0, 0, 0, 0, 0}, g);
    CHECK(maxabs(g, 6) == 0, "g(0) = 0: a vessel at rest at eta = 0 is in equilibrium");
    osom_vessel_restoring(&p, (double[6]){120, -45, 0, 0, 0, 2.1}, g);
    CHECK(maxabs(g, 6) == 0, "g independent of N, E and heading");

    const double h = 1e-4;
    osom_vessel_restoring(&p, (double[6]){0, 0, h, 0, 0, 0}, gp);
    osom_vessel_restoring(&p, (double[6]){0, 0, -h, 0, 0, 0}, gm);
    CHECK_CLOSE((gp[2] - gm[2]) / (2 * h), rg * p.A_wp, 1e-12, 0, "heave stiffness rho g A_wp");
    CHECK(gp[2] > 0, "sunk deeper (D > 0): g_3 > 0, i.e. force -g_3 on the vessel points up");
    osom_vessel_restoring(&p, (double[6]){0, 0, 0, h, 0, 0}, gp);
    osom_vessel_restoring(&p, (double[6]){0, 0, 0, -h, 0, 0}, gm);
    CHECK_CLOSE((gp[3] - gm[3]) / (2 * h), rg * p.V * p.GM_T, 1e-8, 0, "roll stiffness rho g V GM_T");
    CHECK(gp[3] > 0 && gp[2] == 0 && gp[4] == 0, "roll: moment opposes phi, no heave or pitch coupling");
    osom_vessel_restoring(&p, (double[6]){0, 0, 0, 0, h, 0}, gp);
    osom_vessel_restoring(&p, (double[6]){0, 0, 0, 0, -h, 0}, gm);
    CHECK_CLOSE((gp[4] - gm[4]) / (2 * h), rg * p.V * p.GM_L, 1e-8, 0, "pitch stiffness rho g V GM_L");
    CHECK(gp[4] > 0, "pitch: moment opposes theta");
    osom_vessel_restoring(&p, (double[6]){0, 0, 0, 0.3, -0.2, 0}, g);
    CHECK_CLOSE(g[3], rg * p.V * p.GM_T * sin(0.3), 1e-14, 0, "roll moment rho g V GM_T sin(phi)");
    CHECK_CLOSE(g[4], rg * p.V * p.GM_L * sin(-0.2), 1e-14, 0, "pitch moment rho g V GM_L sin(theta)");

    /* g is the eta-gradient of osom_vessel_potential, which matches the formula */
    double eta[6] = {3, 4, 0.7, 0.2, -0.05, 1}, worst = 0;
    osom_vessel_restoring(&p, eta, g);
    for (int i = 0; i < 6; i++) {
        double e1[6], e2[6];
        memcpy(e1, eta, sizeof eta);
        memcpy(e2, eta, sizeof eta);
        e1[i] += 1e-5;
        e2[i] -= 1e-5;
        double d = (osom_vessel_potential(&p, e1) - osom_vessel_potential(&p, e2)) / 2e-5;
        worst = fmax(worst, fabs(d - g[i]) / maxabs(g, 6));
    }
    CHECK(worst < 1e-8, "g = grad_eta of the potential: worst %.3g", worst);
    CHECK_CLOSE(osom_vessel_potential(&p, eta), ref_potential(&p, eta), 1e-14, 0, "potential formula");
}

static void test_damping_current(void)
{
    SECTION("damping_current");
    osom_vessel_par p;
    vessel_par(&p, 1);
    vessel_damping(&p);
    p.D_l[6 * 1 + 5] = 1e5;                             /* an off-diagonal term */
    double nu[6] = {1.5, -0.4, 0.2, 0.03, -0.01, 0.02}, d[6], dm[6], mnu[6];
    osom_vessel_damping(&p, nu, d);
    double e = 0;
    for (int i = 0; i < 6; i++) {
        double s = p.d_q[i] * fabs(nu[i]) * nu[i];
        for (int j = 0; j < 6; j++) s += p.D_l[6 * i + j] * nu[j];
        e = fmax(e, fabs(d[i] - s) / fmax(fabs(s), 1e-300));
        mnu[i] = -nu[i];
    }
    CHECK(e < 1e-14, "d = D_l nu_r + d_q |nu_r| nu_r: worst rel %.3g", e);
    osom_vessel_damping(&p, mnu, dm);
    e = 0;
    for (int i = 0; i < 6; i++) e = fmax(e, fabs(d[i] + dm[i]));
    CHECK(e == 0, "damping is odd in nu_r");
    CHECK(d[0] > 0 && d[2] > 0, "damping opposes motion (left-hand side sign)");

    /* current in {b}: going towards direction, seen from heading psi */
    double c[6];
    osom_vessel_current_body(0.2, 0.7, 0.7, c);
    CHECK(close_to(c[0], 0.2, 1e-15, 0) && fabs(c[1]) < 1e-16 && c[2] == 0 && c[3] == 0 && c[4] == 0 && c[5] == 0,
          "current along the heading is pure surge");
    osom_vessel_current_body(0.2, M_PI / 2, 0, c);
    CHECK(fabs(c[0]) < 1e-16 && close_to(c[1], 0.2, 1e-15, 0), "current going east, heading north: from port to starboard (+v)");
    osom_vessel_current_body(0.2, 0, M_PI / 2, c);
    CHECK(fabs(c[0]) < 1e-16 && close_to(c[1], -0.2, 1e-15, 0), "current going north, heading east: towards port (-v)");
    double worst = 0;
    for (int n = 0; n < 100; n++) {
        double spd = urand(0, 2), dir = urand(-M_PI, M_PI), psi = urand(-M_PI, M_PI), R[9];
        double vn[3] = {spd * cos(dir), spd * sin(dir), 0}, vb[3];
        ref_Rz(psi, R);
        for (int i = 0; i < 3; i++) vb[i] = R[i] * vn[0] + R[3 + i] * vn[1] + R[6 + i] * vn[2];  /* Rz^T v_n */
        osom_vessel_current_body(spd, dir, psi, c);
        for (int i = 0; i < 3; i++) worst = fmax(worst, fabs(c[i] - vb[i]));
    }
    CHECK(worst < 1e-15, "nu_c = Rz(psi)^T v_c^n: worst %.3g", worst);
}

static void test_check(void)
{
    SECTION("check");
    osom_vessel_par p;
    char err[512];
    vessel_par(&p, 1);
    vessel_damping(&p);
    CHECK(osom_vessel_check(&p, err, sizeof err) == 0, "the test vessel is valid");
    osom_vessel_par q = p;
    q.m = -1;
    CHECK(osom_vessel_check(&q, err, sizeof err) == -1 && strstr(err, "vessel.m ") && strstr(err, "-1"),
          "m < 0 rejected: '%s'", err);
    q = p;
    q.I_g[1] = 1e5;
    CHECK(osom_vessel_check(&q, err, sizeof err) == -1 && strstr(err, "I_g"), "asymmetric I_g rejected: '%s'", err);
    q = p;
    q.I_g[0] = -1;
    CHECK(osom_vessel_check(&q, err, sizeof err) == -1 && strstr(err, "I_g"), "indefinite I_g rejected: '%s'", err);
    q = p;
    q.M_A[0] = -10 * p.m;
    CHECK(osom_vessel_check(&q, err, sizeof err) == -1 && strstr(err, "M_A"), "M_RB + M_A indefinite rejected: '%s'", err);
    q = p;
    q.d_q[3] = -1;
    CHECK(osom_vessel_check(&q, err, sizeof err) == -1 && strstr(err, "d_q"), "d_q < 0 rejected: '%s'", err);
    q = p;
    q.rho = 0;
    CHECK(osom_vessel_check(&q, err, sizeof err) == -1 && strstr(err, "rho"), "rho = 0 rejected: '%s'", err);
    q = p;
    q.A_wp = NAN;
    CHECK(osom_vessel_check(&q, NULL, 0) == -1, "NaN rejected with err = NULL");
}

/* ---- the equation of motion ------------------------------------------------------------- */

static void test_accel(void)
{
    SECTION("accel");
    osom_vessel_par p;
    vessel_par(&p, 1);
    vessel_damping(&p);
    const double zero[6] = {0, 0, 0, 0, 0, 0};
    double nd[6], f[6], M[36], Mnd[6];
    CHECK(osom_vessel_accel(&p, zero, zero, NULL, zero, nd) == 0 && maxabs(nd, 6) == 0,
          "at rest at eta = 0, calm water, no force: nu_dot = 0");

    double worst = 0;
    for (int n = 0; n < 100; n++) {
        double eta[6], nu[6], nc[6], tau[6], nd2[6];
        urand_vec(eta, 6, -0.5, 0.5);
        urand_vec(nu, 6, -2, 2);
        osom_vessel_current_body(urand(0, 1), urand(-M_PI, M_PI), eta[5], nc);
        urand_vec(tau, 6, -1e7, 1e7);
        CHECK(osom_vessel_accel(&p, eta, nu, nc, tau, nd) == 0, "accel");
        osom_vessel_rhs(&p, eta, nu, nc, tau, f);
        osom_vessel_mass(&p, M);
        mv6(M, nd, Mnd);
        double e = 0;
        for (int i = 0; i < 6; i++) e = fmax(e, fabs(Mnd[i] - f[i]));
        worst = fmax(worst, e / maxabs(f, 6));
        /* NULL current = zero current */
        osom_vessel_accel(&p, eta, nu, NULL, tau, nd);
        osom_vessel_accel(&p, eta, nu, zero, tau, nd2);
        int same = 1;
        for (int i = 0; i < 6; i++) same &= nd[i] == nd2[i];
        CHECK(same, "nu_c = NULL is no current");
    }
    CHECK(worst < 1e-12, "(M_RB + M_A) nu_dot = rhs: worst rel residual %.3g", worst);

    /* rhs written out: tau - C_RB nu - C_A nu_r - D nu_r - g (no turning current: w = 0) */
    {
        double eta[6] = {1, 2, 0.3, 0.05, -0.02, 0.4}, nu[6] = {2, 0.5, -0.1, 0, 0, 0}, nc[6], tau[6] = {1e5, -2e5, 3e5, 1e6, -2e6, 5e5};
        double nr[6], C[36], t1[6], t2[6], d[6], g[6], ref[6];
        osom_vessel_current_body(0.3, 1.0, eta[5], nc);
        for (int i = 0; i < 6; i++) nr[i] = nu[i] - nc[i];
        osom_vessel_coriolis_rb(&p, nu, C);
        mv6(C, nu, t1);
        osom_vessel_coriolis_added(p.M_A, nr, C);
        mv6(C, nr, t2);
        osom_vessel_damping(&p, nr, d);
        osom_vessel_restoring(&p, eta, g);
        for (int i = 0; i < 6; i++) ref[i] = tau[i] - t1[i] - t2[i] - d[i] - g[i];
        osom_vessel_rhs(&p, eta, nu, nc, tau, f);
        double e = 0;
        for (int i = 0; i < 6; i++) e = fmax(e, fabs(f[i] - ref[i]));
        CHECK(e <= 1e-12 * maxabs(ref, 6), "rhs = tau - C_RB nu - C_A nu_r - D nu_r - g: %.3g", e);
    }

    /* a pure heave force on a vessel with r_g = 0 and diagonal M_A */
    osom_vessel_par q;
    vessel_par(&q, 0);
    double tau[6] = {0, 0, -1e6, 0, 0, 0};
    osom_vessel_accel(&q, zero, zero, NULL, tau, nd);
    CHECK_CLOSE(nd[2], -1e6 / (q.m + q.M_A[14]), 1e-14, 0, "heave: w_dot = Z / (m + A33)");
    CHECK(nd[0] == 0 && nd[1] == 0 && nd[3] == 0 && nd[4] == 0 && nd[5] == 0, "heave force moves only heave");

    /* A vessel drifting with the current (nu_r = 0) while turning at a constant
     * yaw rate feels no hydrodynamic force, so it keeps moving with the water
     * in {n}: its body velocity turns, v_dot = -w x v_c, and w stays constant.
     * This needs the M_A nu_c_dot term.  (Translational damping on; the yaw
     * damping, which would spin it down, off.) */
    vessel_damping(&q);
    q.D_l[35] = q.d_q[5] = 0;
    double nc[6], nu[6], eta[6] = {0, 0, 0, 0, 0, 0.3};
    osom_vessel_current_body(0.5, 1.2, eta[5], nc);
    memcpy(nu, nc, sizeof nu);
    nu[5] = 0.02;
    CHECK(osom_vessel_accel(&q, eta, nu, nc, zero, nd) == 0, "accel");
    double wv[3];
    cross(nu + 3, nc, wv);
    double e = 0;
    for (int i = 0; i < 3; i++) e = fmax(e, fmax(fabs(nd[i] + wv[i]), fabs(nd[3 + i])));
    CHECK(e < 1e-12 * maxabs(wv, 3), "drifting with the current while turning: nu_dot = [-w x v_c; 0] (err %.3g)", e);

    /* a non-positive-definite mass is reported */
    q.M_A[0] = -2 * q.m;
    CHECK(osom_vessel_accel(&q, zero, zero, NULL, tau, nd) == -1 && maxabs(nd, 6) == 0,
          "M_RB + M_A not SPD: -1 and nu_dot = 0");
}

/* ---- decays integrated by RK4 --------------------------------------------------------------- */

/* y = [eta; nu] (12) */
static void rhs12(const osom_vessel_par *p, const double *y, double *dy)
{
    static const double zero[6] = {0, 0, 0, 0, 0, 0};
    osom_eta_dot(y, y + 6, dy);
    osom_vessel_accel(p, y, y + 6, NULL, zero, dy + 6);
}
static void rk4(const osom_vessel_par *p, double *y, double h)
{
    double k1[12], k2[12], k3[12], k4[12], t[12];
    rhs12(p, y, k1);
    for (int i = 0; i < 12; i++) t[i] = y[i] + 0.5 * h * k1[i];
    rhs12(p, t, k2);
    for (int i = 0; i < 12; i++) t[i] = y[i] + 0.5 * h * k2[i];
    rhs12(p, t, k3);
    for (int i = 0; i < 12; i++) t[i] = y[i] + h * k3[i];
    rhs12(p, t, k4);
    for (int i = 0; i < 12; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

/* Free decay of DOF k from y0; period from the upward zero crossings of y[k]
 * (linear interpolation) over n_per periods of the expected T0. Returns the
 * measured period; *other is the largest |y_i| for i not in {k, k + 6}. */
static double decay_period(const osom_vessel_par *p, int k, double x0, double T0, int n_per, double *other)
{
    double y[12] = {0}, h = T0 / 2000;
    y[k] = x0;
    double t = 0, prev = y[k], t_first = -1, t_last = -1;
    int n_cross = 0;
    *other = 0;
    const int steps = (int)(n_per * T0 / h);
    for (int s = 0; s < steps; s++) {
        rk4(p, y, h);
        t += h;
        if (prev < 0 && y[k] >= 0) {
            const double tc = t - h * y[k] / (y[k] - prev);
            if (n_cross == 0) t_first = tc;
            t_last = tc;
            n_cross++;
        }
        prev = y[k];
        for (int i = 0; i < 12; i++)
            if (i != k && i != k + 6) *other = fmax(*other, fabs(y[i]));
    }
    return n_cross > 1 ? (t_last - t_first) / (n_cross - 1) : NAN;
}

static void test_free_decay(void)
{
    SECTION("free_decay");
    osom_vessel_par p;
    vessel_par(&p, 0);                                  /* r_g = 0, diagonal M_A, no damping */
    const double rg = p.rho * p.g;
    double other;
    const double T3 = 2 * M_PI * sqrt((p.m + p.M_A[14]) / (rg * p.A_wp));
    const double Th = decay_period(&p, 2, 0.5, T3, 12, &other);
    CHECK_CLOSE(Th, T3, 1e-4, 0, "undamped heave period 2 pi sqrt((m + A33) / (rho g A_wp)) = %.4f s", T3);
    CHECK(other == 0, "pure heave stays pure heave (max other %.3g)", other);

    /* roll: small amplitude, so sin(phi) ~ phi (period shift phi0^2/16 = 6e-6) */
    const double T4 = 2 * M_PI * sqrt((p.I_g[0] + p.M_A[21]) / (rg * p.V * p.GM_T));
    const double Tr = decay_period(&p, 3, 0.01, T4, 6, &other);
    CHECK_CLOSE(Tr, T4, 1e-4, 0, "undamped roll period 2 pi sqrt((Ixx + A44) / (rho g V GM_T)) = %.4f s", T4);
    CHECK(other == 0, "pure roll stays pure roll (max other %.3g)", other);
}

/* total energy: 1/2 nu^T (M_RB + M_A) nu + restoring potential (own formula) */
static double energy(const osom_vessel_par *p, const double *y)
{
    double M[36], Mn[6];
    osom_vessel_mass(p, M);
    mv6(M, y + 6, Mn);
    return 0.5 * dot(y + 6, Mn, 6) + ref_potential(p, y);
}

/* damped decay from y0 over t_end; returns the number of steps in which the
 * energy rose by more than 1e-13 E0, and the final E / E0 */
static int damped_decay(const osom_vessel_par *p, const double y0[12], double t_end, double h, double *ratio)
{
    double y[12];
    memcpy(y, y0, sizeof y);
    const double E0 = energy(p, y);
    double E = E0;
    int rises = 0;
    for (int s = 0; s < (int)(t_end / h); s++) {
        rk4(p, y, h);
        const double En = energy(p, y);
        if (!(En <= E + 1e-13 * E0)) rises++;
        E = En;
    }
    *ratio = E / E0;
    return rises;
}

static void test_damped_decay(void)
{
    SECTION("damped_decay");
    osom_vessel_par p;
    vessel_par(&p, 0);
    vessel_damping(&p);
    double ratio;
    int r;
    /* single DOFs, where the small-angle restoring is exactly conservative */
    r = damped_decay(&p, (double[12]){0, 0, 0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0}, 30, 0.005, &ratio);
    CHECK(r == 0 && ratio < 0.2, "damped heave: energy decreases monotonically (%d rises, E/E0 = %.3g)", r, ratio);
    r = damped_decay(&p, (double[12]){0, 0, 0, 0.1, 0, 0, 0, 0, 0, 0, 0, 0}, 60, 0.01, &ratio);
    CHECK(r == 0 && ratio < 0.2, "damped roll: energy decreases monotonically (%d rises, E/E0 = %.3g)", r, ratio);
    r = damped_decay(&p, (double[12]){0, 0, 0, 0, 0.02, 0, 0, 0, 0, 0, 0, 0}, 30, 0.005, &ratio);
    CHECK(r == 0 && ratio < 0.2, "damped pitch: energy decreases monotonically (%d rises, E/E0 = %.3g)", r, ratio);
    /* all six DOFs coupled: CG offset, product of inertia, coupled M_A, off-diagonal
     * damping, small angles and a spin-up in every velocity.  Here the small-angle
     * restoring's power g^T nu differs from the potential's rate g^T J(eta) nu at
     * second order in the angles, far below the damping's dissipation at these
     * amplitudes (a large-angle case need not be monotonic). */
    osom_vessel_par q;
    vessel_par(&q, 1);
    vessel_damping(&q);
    q.D_l[6 * 1 + 5] = q.D_l[6 * 5 + 1] = 1e6;         /* symmetric, still positive definite */
    r = damped_decay(&q, (double[12]){0, 0, 0.3, 0.05, 0.01, 0.2, 0.5, 0.2, -0.2, 0.01, 0.005, 0.01}, 60, 0.005, &ratio);
    CHECK(r == 0 && ratio < 0.5, "damped coupled 6-DOF: energy decreases monotonically (%d rises, E/E0 = %.3g)", r, ratio);
}

/* hydro_db.c and cummins.c: the excitation interpolated linearly in omega at
 * build (zero above the last frequency) and periodically in the relative
 * heading per step, by hand; the radiation state space; a bad field named.  */
static void test_hydro_db(void)
{
    SECTION("hydro_db");
    const double omega[2] = {0.5, 1.0}, heading[2] = {-M_PI / 2, M_PI / 2};
    double xr[24], xi[24], A[36] = {0}, C[36] = {0};
    for (int k = 0; k < 24; k++) { xr[k] = 1.0 + k; xi[k] = 0.5 * k - 3.0; }   /* [j][w][i] */
    for (int i = 0; i < 6; i++) A[7 * i] = 1.0 + i;
    C[14] = 10.0; C[21] = 20.0; C[28] = 30.0; C[16] = 1.0;    /* C33, C44, C55, C35 */
    const double rA[1] = {-1.0}, rB[6] = {0, 0, 1, 0, 0, 0}, rC[6] = {0, 0, 2, 0, 0, 0};
    osom_hydro_db db = {2, 2, 1, omega, heading, xr, xi, NULL, A, C, rA, rB, rC};
    const double w[2] = {0.75, 2.0}, a[2] = {0.5, 1.0}, ph[2] = {0.3, 0.0}, dir[2] = {0.4, 0.4};
    char err[OSOM_ERRLEN];
    osom_sea *sea = osom_sea_new(2, w, a, ph, dir, INFINITY, 9.81, err);
    osom_hydro *h = sea ? osom_hydro_new(&db, sea, err, sizeof err) : NULL;
    CHECK(h != NULL, "database built: %s", err);
    if (!h) { osom_sea_free(sea); return; }
    const double psi = 0.1, eta[6] = {3.0, -2.0, 0.0, 0.0, 0.0, psi}, t = 1.7;
    double tau[6];
    osom_hydro_excitation(h, sea, t, eta, tau, NULL);
    /* component 0: beta = 0.3 between -pi/2 and pi/2, weight s of heading 1; w halfway */
    double s = (0.4 - psi + M_PI / 2) / M_PI, k = 0.75 * 0.75 / 9.81;
    double th = 0.75 * t + 0.3 - k * (cos(0.4) * eta[0] + sin(0.4) * eta[1]);
    for (int i = 0; i < 6; i++) {
        double re = 0.0, im = 0.0;
        for (int j = 0; j < 2; j++) {
            double wj = j ? s : 1.0 - s;
            re += wj * 0.5 * (xr[(j * 2 + 0) * 6 + i] + xr[(j * 2 + 1) * 6 + i]);
            im += wj * 0.5 * (xi[(j * 2 + 0) * 6 + i] + xi[(j * 2 + 1) * 6 + i]);
        }
        CHECK_CLOSE(tau[i], 0.5 * (re * cos(th) - im * sin(th)), 1e-12, 1e-12, "excitation %d", i);
    }
    /* across the wrap: beta = 0.4 - 3.4 = -3.0 lies between pi/2 and 3 pi/2 (heading 1, then 0) */
    double eta2[6] = {0, 0, 0, 0, 0, 3.4}, tau2[6];
    osom_hydro_excitation(h, sea, 0.0, eta2, tau2, NULL);
    double b = -3.0 + 2 * M_PI, s2 = (b - M_PI / 2) / M_PI, th2 = 0.3;
    double re = (1.0 - s2) * 0.5 * (xr[12 + 2] + xr[18 + 2]) + s2 * 0.5 * (xr[0 + 2] + xr[6 + 2]);
    double im = (1.0 - s2) * 0.5 * (xi[12 + 2] + xi[18 + 2]) + s2 * 0.5 * (xi[0 + 2] + xi[6 + 2]);
    CHECK_CLOSE(tau2[2], 0.5 * (re * cos(th2) - im * sin(th2)), 1e-12, 1e-12, "excitation across the wrap");
    /* the memory and the stiffness */
    double x = 2.0, nu[6] = {0, 0, 1.0, 0, 0, 0}, dx, mu[6], g[6], e3[6] = {0, 0, 0.1, 0.2, 0.3, 9.0};
    osom_cummins_radiation_rate(h, &x, nu, &dx);
    osom_cummins_radiation_force(h, &x, mu);
    CHECK(dx == -1.0 && mu[2] == 4.0 && mu[0] == 0.0, "radiation: dx %g, mu_z %g", dx, mu[2]);
    osom_cummins_restoring(h, e3, g);
    CHECK_CLOSE(g[2], 10.0 * 0.1 + 1.0 * 0.3, 1e-15, 0, "C33 D + C35 theta");
    CHECK(g[5] == 0.0 && g[0] == 0.0, "no surge or yaw restoring");
    osom_hydro_free(h);
    /* a bad field */
    const double bad_w[2] = {1.0, 0.5};
    db.omega = bad_w;
    h = osom_hydro_new(&db, sea, err, sizeof err);
    CHECK(h == NULL && strstr(err, "hydro_db.omega") != NULL, "decreasing omega refused: %s", err);
    osom_hydro_free(h);
    osom_sea_free(sea);
}

/* radiation_type.c's state scale (each memory state's tolerance is that of the
 * force it makes): 1e3 over the largest entry of the state's rad_C column,
 * the column floored at 1e-12 of rad_C's largest entry, so that a state that
 * makes no force (a zero or subnormal column: 1e3 / 1e-310 overflows to inf,
 * an infinite absolute tolerance) has a finite scale, 1e12 times that of the
 * strongest state, and one that makes a force keeps 1e3 / c exactly.       */
static void test_radiation_scale(void)
{
    SECTION("radiation state scale");
    const osom_comp_type *T = osom_comp_find("radiation");
    CHECK(T != NULL && T->state_scale != NULL, "the radiation component has a state scale");
    if (!T || !T->state_scale) return;
    const double omega[2] = {0.5, 1.0}, heading[2] = {-M_PI / 2, M_PI / 2};
    double xr[24] = {0}, xi[24] = {0}, A[36] = {0}, C[36] = {0};
    for (int i = 0; i < 6; i++) A[7 * i] = 1.0 + i;
    /* three 1 x 1 blocks; rad_C (6 x 3, row-major): state 0 makes 4 in heave,
     * state 1 a subnormal 1e-310, state 2 nothing                          */
    const double rA[9] = {-1.0, 0, 0, 0, -2.0, 0, 0, 0, -3.0};
    double rB[18] = {0}, rC[18] = {0};
    rB[0 * 6 + 2] = rB[1 * 6 + 2] = rB[2 * 6 + 2] = 1.0;
    rC[2 * 3 + 0] = -4.0; rC[2 * 3 + 1] = 1e-310;
    osom_hydro_db db = {2, 2, 3, omega, heading, xr, xi, NULL, A, C, rA, rB, rC};
    const double w[1] = {0.75}, a[1] = {0.5}, ph[1] = {0.0}, dir[1] = {0.0};
    char err[OSOM_ERRLEN];
    osom_sea *sea = osom_sea_new(1, w, a, ph, dir, INFINITY, 9.81, err);
    osom_hydro *h = sea ? osom_hydro_new(&db, sea, err, sizeof err) : NULL;
    CHECK(h != NULL, "database built: %s", err);
    if (!h) { osom_sea_free(sea); return; }
    const double p[1] = {3};
    double s0 = T->state_scale(p, h, 0), s1 = T->state_scale(p, h, 1), s2 = T->state_scale(p, h, 2);
    CHECK(s0 == 1e3 / 4.0, "a state that makes a force: 1e3 / |c| = %g", s0);
    CHECK(isfinite(s1) && s1 == 1e3 / (1e-12 * 4.0), "a subnormal column: floored, scale %g (finite, 1e12 x the strongest)", s1);
    CHECK(s2 == s1, "a zero column: floored as the subnormal one, scale %g", s2);
    osom_hydro_free(h);
    /* a rad_C with nothing above 1e-290 makes no force: the default scale 1e3 */
    rC[2 * 3 + 0] = 1e-300;
    h = osom_hydro_new(&db, sea, err, sizeof err);
    CHECK(h != NULL, "database built: %s", err);
    if (h) {
        double z = T->state_scale(p, h, 0);
        CHECK(z == 1e3, "no rad_C to speak of: the scale of the force inputs, %g", z);
    }
    osom_hydro_free(h);
    osom_sea_free(sea);
}

int main(void)
{
    test_rotation();
    test_skew();
    test_euler_rates();
    test_cholesky();
    test_mass_rb();
    test_coriolis();
    test_restoring();
    test_damping_current();
    test_check();
    test_accel();
    test_free_decay();
    test_damped_decay();
    test_hydro_db();
    test_radiation_scale();
    return check_summary();
}
