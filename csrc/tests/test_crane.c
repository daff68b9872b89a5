/* test_crane.c - C unit tests of the floating-base crane (crane.c;
 * conventions in crane.h). */
/* Each property is checked against something computed independently here:
 * the geometry at hand-worked poses; a forward kinematics of our own by 4x4
 * homogeneous transforms; link velocities by central differences of the pose
 * functions (kinetic energy); finite differences of the tip in {b} and in
 * {n} along eta_dot = J(eta) nu (tip Jacobian); the fixed-base crane's joint
 * accelerations from a Lagrangian derivation done here (M(q) from our own
 * Jacobians, Coriolis by finite-difference Christoffel symbols, gravity by
 * differences of the potential); all nine rows of h against the
 * quasi-coordinate (Kirchhoff / Boltzmann-Hamel) Lagrange equations with
 * dB/dq by differences of B; and RK4 runs of the free vessel + crane that
 * must conserve kinetic energy (gravity off) and kinetic + potential energy
 * (gravity on, free fall in {n}).  The last line printed is
 * "N passed, M failed".                                                    */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <stdlib.h>

#include "crane/crane.h"
#include "crane/crane_vessel.h"
#include "core/names.h"
#include "marine/vessel.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define CHECK_SEED 0x243f6a8885a308d3ull
#include "check.h"

static void rand_q(double q[3])
{
    q[0] = urand(-M_PI, M_PI);
    q[1] = urand(-0.2, 1.3);
    q[2] = urand(-2.7, 0.2);
}
static void crossv(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* a crane with a full (non-diagonal) inertia and a COG off the default, to
 * catch mistakes the symmetric defaults would hide */
static void odd_crane(osom_crane_par *p)
{
    osom_crane_default(p);
    p->r_mount[0] = -12.0; p->r_mount[1] = 7.0; p->r_mount[2] = -2.5;
    p->cog[1] = 3.4;
    double A[3][9] = {{9000, 300, -200, 300, 8000, 150, -200, 150, 1500},
                      {900, 120, 80, 120, 14000, -60, 80, -60, 13500},
                      {60, -20, 10, -20, 3100, 40, 10, 40, 3000}};
    memcpy(p->I, A, sizeof A);
}

/* ---- independent forward kinematics by 4x4 homogeneous transforms --------- */
static void h_mul(const double A[16], const double B[16], double C[16])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++) s += A[4 * i + k] * B[4 * k + j];
            C[4 * i + j] = s;
        }
}
static void h_trans(double x, double y, double z, double H[16])
{
    memset(H, 0, 16 * sizeof H[0]);
    H[0] = H[5] = H[10] = H[15] = 1.0;
    H[3] = x; H[7] = y; H[11] = z;
}
/* rotation by angle a about the unit axis u (Rodrigues) */
static void h_rot(const double u[3], double a, double H[16])
{
    const double c = cos(a), s = sin(a), C = 1 - c;
    h_trans(0, 0, 0, H);
    H[0] = c + u[0] * u[0] * C;        H[1] = u[0] * u[1] * C - u[2] * s; H[2] = u[0] * u[2] * C + u[1] * s;
    H[4] = u[1] * u[0] * C + u[2] * s; H[5] = c + u[1] * u[1] * C;        H[6] = u[1] * u[2] * C - u[0] * s;
    H[8] = u[2] * u[0] * C - u[1] * s; H[9] = u[2] * u[1] * C + u[0] * s; H[10] = c + u[2] * u[2] * C;
}
typedef struct { double H[3][16]; double cog[3][3], joint[3][3], axis[3][3], tip[3]; } fk_t;
static void fk(const osom_crane_par *p, const double q[3], fk_t *o)
{
    static const double ez[3] = {0, 0, 1}, ey[3] = {0, 1, 0};
    double A[16], Bm[16], Cm[16], X[16];
    h_trans(p->r_mount[0], p->r_mount[1], p->r_mount[2], A);
    h_rot(ez, q[0], Bm);
    h_mul(A, Bm, o->H[0]);                               /* column frame at its foot */
    h_trans(0, 0, -p->length[0], A);
    h_mul(o->H[0], A, Cm);
    h_rot(ey, q[1], Bm);
    h_mul(Cm, Bm, o->H[1]);                              /* boom frame at its joint */
    h_trans(p->length[1], 0, 0, A);
    h_mul(o->H[1], A, Cm);
    h_rot(ey, q[2], Bm);
    h_mul(Cm, Bm, o->H[2]);                              /* jib frame at its joint */
    const double loc[3][3] = {{0, 0, -p->cog[0]}, {p->cog[1], 0, 0}, {p->cog[2], 0, 0}};
    for (int i = 0; i < 3; i++) {
        h_trans(loc[i][0], loc[i][1], loc[i][2], A);
        h_mul(o->H[i], A, X);
        for (int k = 0; k < 3; k++) {
            o->cog[i][k] = X[4 * k + 3];
            o->joint[i][k] = o->H[i][4 * k + 3];
            o->axis[i][k] = i == 0 ? o->H[0][4 * k + 2] : o->H[i][4 * k + 1];
        }
    }
    h_trans(p->length[2], 0, 0, A);
    h_mul(o->H[2], A, X);
    for (int k = 0; k < 3; k++) o->tip[k] = X[4 * k + 3];
}

/* fixed-base mass matrix (3x3) of our own: sum Jv^T m Jv + Jw^T R I R^T Jw */
static void fixed_mass(const osom_crane_par *p, const double q[3], double M[9])
{
    fk_t o;
    fk(p, q, &o);
    memset(M, 0, 9 * sizeof M[0]);
    for (int i = 0; i < 3; i++) {
        double Jv[3][3] = {{0}}, Jw[3][3] = {{0}}, Ib[9], R[9];   /* column j */
        for (int j = 0; j <= i; j++) {
            double d[3];
            for (int k = 0; k < 3; k++) d[k] = o.cog[i][k] - o.joint[j][k];
            crossv(o.axis[j], d, Jv[j]);
            memcpy(Jw[j], o.axis[j], sizeof Jw[j]);
        }
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) R[3 * a + b] = o.H[i][4 * a + b];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double s = 0;
                for (int k = 0; k < 3; k++)
                    for (int l = 0; l < 3; l++) s += R[3 * a + k] * p->I[i][3 * k + l] * R[3 * b + l];
                Ib[3 * a + b] = s;
            }
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double s = p->mass[i] * (Jv[a][0] * Jv[b][0] + Jv[a][1] * Jv[b][1] + Jv[a][2] * Jv[b][2]);
                for (int k = 0; k < 3; k++)
                    for (int l = 0; l < 3; l++) s += Jw[a][k] * Ib[3 * k + l] * Jw[b][l];
                M[3 * a + b] += s;
            }
    }
}
static double fixed_potential(const osom_crane_par *p, const double q[3], const double g_b[3])
{
    fk_t o;
    fk(p, q, &o);
    double V = 0;
    for (int i = 0; i < 3; i++)
        V -= p->mass[i] * (g_b[0] * o.cog[i][0] + g_b[1] * o.cog[i][1] + g_b[2] * o.cog[i][2]);
    return V;
}
static int solve3(const double A[9], const double b[3], double x[3])
{
    double d = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
    if (d == 0) return -1;
    for (int c = 0; c < 3; c++) {
        double T[9];
        memcpy(T, A, sizeof T);
        for (int r = 0; r < 3; r++) T[3 * r + c] = b[r];
        x[c] = (T[0] * (T[4] * T[8] - T[5] * T[7]) - T[1] * (T[3] * T[8] - T[5] * T[6]) + T[2] * (T[3] * T[7] - T[4] * T[6])) / d;
    }
    return 0;
}

/* ---- tests ------------------------------------------------------------------ */

static void test_geometry(void)
{
    SECTION("geometry");
    osom_crane_par p;
    char err[160];
    osom_crane_default(&p);
    CHECK(osom_crane_check(&p, err, sizeof err) == 0, "defaults valid: %s", err);
    osom_crane_par bad = p;
    bad.mass[1] = -1;
    CHECK(osom_crane_check(&bad, err, sizeof err) != 0 && strstr(err, "mass"), "negative mass rejected");
    bad = p;
    bad.I[2][0] = -5;
    CHECK(osom_crane_check(&bad, err, sizeof err) != 0, "indefinite inertia rejected");

    CHECK(p.r_mount[1] > 0, "default mount on the starboard side");
    double t[3], q0[3] = {0, 0, 0};
    osom_crane_tip(&p, q0, t);
    CHECK_CLOSE(t[0], p.r_mount[0] + 14.0, 0, 1e-12, "q=0 tip x: boom+jib forward");
    CHECK_CLOSE(t[1], p.r_mount[1], 0, 1e-12, "q=0 tip y");
    CHECK_CLOSE(t[2], p.r_mount[2] - 6.0, 0, 1e-12, "q=0 tip z: column top");

    double q1[3] = {M_PI / 2, 0, 0};                     /* slew to starboard */
    osom_crane_tip(&p, q1, t);
    CHECK_CLOSE(t[1], p.r_mount[1] + 14.0, 0, 1e-12, "q1=+90: tip to starboard");
    double q2[3] = {0, M_PI / 6, 0};                     /* boom up 30 deg */
    osom_crane_tip(&p, q2, t);
    CHECK_CLOSE(t[2], p.r_mount[2] - 6.0 - 14.0 * 0.5, 0, 1e-12, "q2=30: tip raised (z up is negative)");
    double q3[3] = {0, 0, -M_PI / 2};                    /* jib folded straight down */
    osom_crane_tip(&p, q3, t);
    CHECK_CLOSE(t[0], p.r_mount[0] + 8.0, 0, 1e-12, "q3=-90: tip above boom end");
    CHECK_CLOSE(t[2], p.r_mount[2] - 6.0 + 6.0, 0, 1e-12, "q3=-90: jib hangs down");

    osom_crane_pose T[3];
    osom_crane_poses(&p, q2, T);
    CHECK_CLOSE(T[0].r_cog[2], p.r_mount[2] - 3.0, 0, 1e-12, "column COG 3 m up");
    CHECK_CLOSE(T[1].r_cog[0], p.r_mount[0] + 3.0 * cos(M_PI / 6), 0, 1e-12, "boom COG x");
    CHECK_CLOSE(T[1].r_cog[2], p.r_mount[2] - 6.0 - 3.0 * 0.5, 0, 1e-12, "boom COG z");

    /* against homogeneous transforms, random q, odd crane */
    odd_crane(&p);
    double emax = 0;
    for (int n = 0; n < 50; n++) {
        double q[3];
        fk_t o;
        rand_q(q);
        osom_crane_poses(&p, q, T);
        fk(&p, q, &o);
        osom_crane_tip(&p, q, t);
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                emax = fmax(emax, fabs(T[i].r_cog[k] - o.cog[i][k]));
                emax = fmax(emax, fabs(T[i].p_joint[k] - o.joint[i][k]));
                emax = fmax(emax, fabs(T[i].axis[k] - o.axis[i][k]));
                for (int l = 0; l < 3; l++) emax = fmax(emax, fabs(T[i].R[3 * k + l] - o.H[i][4 * k + l]));
            }
        for (int k = 0; k < 3; k++) emax = fmax(emax, fabs(t[k] - o.tip[k]));
    }
    CHECK(emax < 1e-12, "poses, axes and tip match homogeneous transforms (max err %.3g)", emax);
}

static void test_mass_matrix(void)
{
    SECTION("mass matrix");
    osom_crane_par p;
    osom_vessel_par v;
    odd_crane(&p);
    memset(&v, 0, sizeof v);
    v.m = 30000.0;                                       /* light "vessel": strong coupling */
    v.I_g[0] = 2e5; v.I_g[4] = 6e5; v.I_g[8] = 7e5; v.I_g[1] = v.I_g[3] = 1e4;
    v.r_g[0] = 1.0; v.r_g[1] = -0.5; v.r_g[2] = 0.8;
    double Mrb[36];
    osom_vessel_mass_rb(&v, Mrb);

    double asym = 0, minq = 1e300;
    int spd_joint = 1, spd_total = 1, psd = 1;
    for (int n = 0; n < 200; n++) {
        double q[3], B[81];
        rand_q(q);
        osom_crane_mass_matrix(&p, q, B);
        for (int a = 0; a < 9; a++)
            for (int b = 0; b < 9; b++) asym = fmax(asym, fabs(B[9 * a + b] - B[9 * b + a]));
        /* joint block positive definite: leading minors */
        const double *J = B + 60;                         /* B[6][6] */
        double m1 = J[0], m2 = J[0] * J[10] - J[1] * J[9];
        double m3 = J[0] * (J[10] * J[20] - J[11] * J[19]) - J[1] * (J[9] * J[20] - J[11] * J[18])
                  + J[2] * (J[9] * J[19] - J[10] * J[18]);
        if (!(m1 > 0 && m2 > 0 && m3 > 0)) spd_joint = 0;
        /* v^T B v >= 0 */
        for (int r = 0; r < 20; r++) {
            double x[9], e = 0, nn = 0;
            urand_vec(x, 9, -1, 1);
            for (int a = 0; a < 9; a++) {
                nn += x[a] * x[a];
                for (int b = 0; b < 9; b++) e += x[a] * B[9 * a + b] * x[b];
            }
            minq = fmin(minq, e / nn);
            if (e < -1e-9 * nn * 1e5) psd = 0;
        }
        /* with the vessel's M_RB: SPD, and the solve satisfies A x = b */
        double A[81], b[9], x[9];
        memcpy(A, B, sizeof A);
        for (int a = 0; a < 6; a++)
            for (int c = 0; c < 6; c++) A[9 * a + c] += Mrb[6 * a + c];
        urand_vec(b, 9, -1, 1);
        if (osom_crane_solve_spd9(A, b, x) != 0) spd_total = 0;
        double res = 0;
        for (int a = 0; a < 9; a++) {
            double s = -b[a];
            for (int c = 0; c < 9; c++) s += A[9 * a + c] * x[c];
            res = fmax(res, fabs(s));
        }
        if (res > 1e-9) spd_total = 0;
    }
    CHECK(asym == 0.0, "B symmetric (max asym %.3g)", asym);
    CHECK(spd_joint, "3x3 joint block positive definite over random q");
    CHECK(psd, "B positive semi-definite (min Rayleigh quotient %.3g)", minq);
    CHECK(spd_total, "B + diag(M_RB, 0) positive definite; 9x9 Cholesky solves it");
    double Z[81] = {0}, b[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1}, x[9];
    CHECK(osom_crane_solve_spd9(Z, b, x) == -1 && x[0] == 0.0, "solve_spd9 rejects a singular matrix");

    /* kinetic energy against link velocities by differences of the poses */
    double emax = 0, jmax = 0;
    for (int n = 0; n < 50; n++) {
        double q[3], nu[6], qd[3];
        rand_q(q);
        urand_vec(nu, 3, -2, 2);
        urand_vec(nu + 3, 3, -0.3, 0.3);
        urand_vec(qd, 3, -0.5, 0.5);
        const double hh = 1e-6;
        double qp[3], qm[3];
        osom_crane_pose Tp[3], Tm[3], T[3];
        for (int k = 0; k < 3; k++) { qp[k] = q[k] + hh * qd[k]; qm[k] = q[k] - hh * qd[k]; }
        osom_crane_poses(&p, qp, Tp);
        osom_crane_poses(&p, qm, Tm);
        osom_crane_poses(&p, q, T);
        double ke = 0;
        for (int i = 0; i < 3; i++) {
            double vc[3], w[3], wxr[3], Rd[9], W[9], Ib[9];
            crossv(nu + 3, T[i].r_cog, wxr);
            for (int k = 0; k < 3; k++)
                vc[k] = nu[k] + wxr[k] + (Tp[i].r_cog[k] - Tm[i].r_cog[k]) / (2 * hh);
            for (int k = 0; k < 9; k++) Rd[k] = (Tp[i].R[k] - Tm[i].R[k]) / (2 * hh);
            for (int a = 0; a < 3; a++)                   /* W = Rdot R^T */
                for (int b2 = 0; b2 < 3; b2++)
                    W[3 * a + b2] = Rd[3 * a] * T[i].R[3 * b2] + Rd[3 * a + 1] * T[i].R[3 * b2 + 1] + Rd[3 * a + 2] * T[i].R[3 * b2 + 2];
            w[0] = nu[3] + 0.5 * (W[7] - W[5]);
            w[1] = nu[4] + 0.5 * (W[2] - W[6]);
            w[2] = nu[5] + 0.5 * (W[3] - W[1]);
            for (int a = 0; a < 3; a++)
                for (int b2 = 0; b2 < 3; b2++) {
                    double s = 0;
                    for (int k = 0; k < 3; k++)
                        for (int l = 0; l < 3; l++) s += T[i].R[3 * a + k] * p.I[i][3 * k + l] * T[i].R[3 * b2 + l];
                    Ib[3 * a + b2] = s;
                }
            double Iw[3];
            osom_mat3_mulv(Ib, w, Iw);
            ke += 0.5 * p.mass[i] * (vc[0] * vc[0] + vc[1] * vc[1] + vc[2] * vc[2])
                + 0.5 * (w[0] * Iw[0] + w[1] * Iw[1] + w[2] * Iw[2]);
            /* the link Jacobian gives the same velocities */
            double J[54], vv[9], jv[6];
            osom_crane_link_jacobian(&p, q, i, J);
            memcpy(vv, nu, 6 * sizeof nu[0]);
            memcpy(vv + 6, qd, 3 * sizeof qd[0]);
            for (int r = 0; r < 6; r++) {
                jv[r] = 0;
                for (int c = 0; c < 9; c++) jv[r] += J[9 * r + c] * vv[c];
            }
            for (int k = 0; k < 3; k++) {
                jmax = fmax(jmax, fabs(jv[k] - vc[k]) / (1 + fabs(vc[k])));
                jmax = fmax(jmax, fabs(jv[3 + k] - w[k]) / (1 + fabs(w[k])));
            }
        }
        const double kb = osom_crane_kinetic_energy(&p, q, nu, qd);
        emax = fmax(emax, fabs(kb - ke) / ke);
    }
    CHECK(emax < 1e-7, "1/2 v^T B v = sum of link energies from pose differences (max rel err %.3g)", emax);
    CHECK(jmax < 1e-7, "link Jacobians match pose differences (max err %.3g)", jmax);
}

static void test_tip_jacobian(void)
{
    SECTION("tip jacobian");
    osom_crane_par p;
    odd_crane(&p);
    double ejq = 0, ejn = 0, ef = 0;
    for (int n = 0; n < 50; n++) {
        double q[3], J[27], t[3], tp[3], tm[3], qp[3], qm[3];
        rand_q(q);
        osom_crane_tip_jacobian(&p, q, J);
        osom_crane_tip(&p, q, t);
        for (int j = 0; j < 3; j++) {                    /* joint columns */
            memcpy(qp, q, sizeof qp); memcpy(qm, q, sizeof qm);
            qp[j] += 1e-6; qm[j] -= 1e-6;
            osom_crane_tip(&p, qp, tp);
            osom_crane_tip(&p, qm, tm);
            for (int k = 0; k < 3; k++)
                ejq = fmax(ejq, fabs(J[9 * k + 6 + j] - (tp[k] - tm[k]) / 2e-6));
        }
        /* all 9 columns: tip in {n}, p + R(Theta) r_tip(q), moved along eta_dot = J(eta) nu */
        double eta[6], nu[6], qd[3], ed[6], v9[9];
        urand_vec(eta, 3, -10, 10);
        urand_vec(eta + 3, 3, -0.4, 0.4);
        urand_vec(nu, 6, -1, 1);
        urand_vec(qd, 3, -1, 1);
        osom_eta_dot(eta, nu, ed);
        double pn[2][3];
        for (int s = 0; s < 2; s++) {
            const double hh = s ? -1e-6 : 1e-6;
            double e2[6], q2[3], R[9], rt[3], Rr[3];
            for (int k = 0; k < 6; k++) e2[k] = eta[k] + hh * ed[k];
            for (int k = 0; k < 3; k++) q2[k] = q[k] + hh * qd[k];
            osom_rot_zyx(e2 + 3, R);
            osom_crane_tip(&p, q2, rt);
            osom_mat3_mulv(R, rt, Rr);
            for (int k = 0; k < 3; k++) pn[s][k] = e2[k] + Rr[k];
        }
        double vn[3], R[9], vb[3];
        for (int k = 0; k < 3; k++) vn[k] = (pn[0][k] - pn[1][k]) / 2e-6;
        osom_rot_zyx(eta + 3, R);
        for (int k = 0; k < 3; k++) vb[k] = R[k] * vn[0] + R[3 + k] * vn[1] + R[6 + k] * vn[2];   /* R^T vn */
        memcpy(v9, nu, sizeof nu); memcpy(v9 + 6, qd, sizeof qd);
        for (int k = 0; k < 3; k++) {
            double s = 0;
            for (int c = 0; c < 9; c++) s += J[9 * k + c] * v9[c];
            ejn = fmax(ejn, fabs(s - vb[k]));
        }
        /* J^T F: vessel rows are the force and its moment about o_b */
        double F[3], Q[9], rxF[3];
        urand_vec(F, 3, -1e4, 1e4);
        osom_crane_point_force(&p, q, 2, t, F, Q);
        crossv(t, F, rxF);
        for (int k = 0; k < 3; k++) {
            ef = fmax(ef, fabs(Q[k] - F[k]) / 1e4);
            ef = fmax(ef, fabs(Q[3 + k] - rxF[k]) / 1e5);
        }
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++) s += J[9 * k + 6 + j] * F[k];
            ef = fmax(ef, fabs(Q[6 + j] - s) / 1e5);
        }
    }
    CHECK(ejq < 1e-8, "tip Jacobian joint columns = d tip / dq (max err %.3g)", ejq);
    CHECK(ejn < 1e-7, "tip Jacobian x [nu; qd] = tip velocity in {n}, rotated to {b} (max err %.3g)", ejn);
    CHECK(ef < 1e-12, "point force J^T F: [F; r x F; joint moments] (max err %.3g)", ef);

    /* static holding torques at q = 0, crane and vessel at rest, g down */
    osom_crane_default(&p);
    double q0[3] = {0, 0, 0}, z[6] = {0}, g[3] = {0, 0, 9.81}, h[9];
    osom_crane_bias(&p, q0, z, z, g, h);
    const double mt = p.mass[0] + p.mass[1] + p.mass[2];
    CHECK_CLOSE(h[2], -mt * 9.81, 1e-14, 0, "at rest h_Z = -weight (left-hand side)");
    CHECK_CLOSE(h[0], 0, 0, 1e-9, "at rest h_X = 0");
    CHECK_CLOSE(h[6], 0, 0, 1e-9, "no slew torque from gravity on an even keel");
    CHECK_CLOSE(h[7], 9.81 * (2500 * 3 + 1000 * 10), 1e-14, 0, "boom holding torque (positive = lift)");
    CHECK_CLOSE(h[8], 9.81 * 1000 * 2, 1e-14, 0, "jib holding torque");
    /* heeled to starboard: gravity has a +y component in {b}, the crane's
     * weight heels further (roll moment K more positive about o_b) */
    double phi = 0.1, gb[3] = {0, 9.81 * sin(phi), 9.81 * cos(phi)}, hr[9];
    osom_crane_bias(&p, q0, z, z, gb, hr);
    CHECK_CLOSE(hr[1], -mt * 9.81 * sin(phi), 1e-14, 0, "heel: sway component of the weight");
}

static void test_fixed_base(void)
{
    SECTION("fixed base vs Lagrange");
    osom_crane_par p;
    odd_crane(&p);
    double emax = 0, mmax = 0;
    for (int n = 0; n < 40; n++) {
        double q[3], qd[3], tau[3], g[3];
        rand_q(q);
        urand_vec(qd, 3, -1, 1);
        urand_vec(tau, 3, -1e5, 1e5);
        g[0] = urand(-1, 1); g[1] = urand(-1, 1); g[2] = 9.81;
        /* crane.c: B33 qdd = tau - h[6..8] with nu = 0 */
        double B[81], h[9], nu0[6] = {0}, B3[9], rhs[3], a1[3];
        osom_crane_mass_matrix(&p, q, B);
        osom_crane_bias(&p, q, nu0, qd, g, h);
        for (int a = 0; a < 3; a++) {
            for (int b = 0; b < 3; b++) B3[3 * a + b] = B[9 * (6 + a) + 6 + b];
            rhs[a] = tau[a] - h[6 + a];
        }
        solve3(B3, rhs, a1);
        /* Lagrange: M qdd + C(q, qd) qd + dV/dq = tau */
        double M[9], dM[3][9], Cq[3] = {0}, G[3], a2[3];
        fixed_mass(&p, q, M);
        for (int a = 0; a < 9; a++) mmax = fmax(mmax, fabs(M[a] - B3[a]) / (1 + fabs(M[a])));
        const double hh = 1e-4;
        for (int k = 0; k < 3; k++) {
            double qq[3], M1[9], M2[9], M3[9], M4[9];
            const double off[4] = {2 * hh, hh, -hh, -2 * hh};
            double *Ms[4] = {M1, M2, M3, M4}, V[4];
            for (int s = 0; s < 4; s++) {
                memcpy(qq, q, sizeof qq);
                qq[k] += off[s];
                fixed_mass(&p, qq, Ms[s]);
                V[s] = fixed_potential(&p, qq, g);
            }
            for (int a = 0; a < 9; a++)
                dM[k][a] = (-M1[a] + 8 * M2[a] - 8 * M3[a] + M4[a]) / (12 * hh);
            G[k] = (-V[0] + 8 * V[1] - 8 * V[2] + V[3]) / (12 * hh);
        }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                for (int k = 0; k < 3; k++) {
                    const double c = 0.5 * (dM[k][3 * i + j] + dM[j][3 * i + k] - dM[i][3 * j + k]);
                    Cq[i] += c * qd[j] * qd[k];
                }
        for (int a = 0; a < 3; a++) rhs[a] = tau[a] - Cq[a] - G[a];
        solve3(M, rhs, a2);
        double nrm = fabs(a2[0]) + fabs(a2[1]) + fabs(a2[2]);
        for (int a = 0; a < 3; a++) emax = fmax(emax, fabs(a1[a] - a2[a]) / nrm);
    }
    CHECK(mmax < 1e-12, "joint block of B = fixed-base M(q) from our own Jacobians (max err %.3g)", mmax);
    CHECK(emax < 1e-7, "joint accelerations match Lagrange with FD Christoffel symbols (max rel err %.3g)", emax);
}

/* floating base: h (gravity off) against the Boltzmann-Hamel / Kirchhoff
 * equations with T = 1/2 v^T B(q) v, p = B v (Fossen 2011, eqs. 3.48-3.49):
 *   h = (dB/dt) v + [w x p_v; w x p_w + v_b x p_v; -1/2 v^T (dB/dq_j) v],
 * dB/dq by central differences of osom_crane_mass_matrix */
static void test_quasi_lagrange(void)
{
    SECTION("floating base vs Kirchhoff");
    osom_crane_par p;
    odd_crane(&p);
    double emax = 0;
    for (int n = 0; n < 40; n++) {
        double q[3], nu[6], qd[3], v[9], B[81], dB[3][81], h[9], z[3] = {0, 0, 0}, ref[9], pm[9];
        rand_q(q);
        urand_vec(nu, 6, -1, 1);
        urand_vec(qd, 3, -1, 1);
        memcpy(v, nu, sizeof nu); memcpy(v + 6, qd, sizeof qd);
        osom_crane_mass_matrix(&p, q, B);
        osom_crane_bias(&p, q, nu, qd, z, h);
        const double hh = 1e-4;
        for (int k = 0; k < 3; k++) {
            double qq[3], M1[81], M2[81], M3[81], M4[81];
            const double off[4] = {2 * hh, hh, -hh, -2 * hh};
            double *Ms[4] = {M1, M2, M3, M4};
            for (int s = 0; s < 4; s++) {
                memcpy(qq, q, sizeof qq);
                qq[k] += off[s];
                osom_crane_mass_matrix(&p, qq, Ms[s]);
            }
            for (int a = 0; a < 81; a++)
                dB[k][a] = (-M1[a] + 8 * M2[a] - 8 * M3[a] + M4[a]) / (12 * hh);
        }
        for (int a = 0; a < 9; a++) {
            pm[a] = 0;
            for (int b = 0; b < 9; b++) pm[a] += B[9 * a + b] * v[b];
        }
        for (int a = 0; a < 9; a++) {
            ref[a] = 0;
            for (int k = 0; k < 3; k++)
                for (int b = 0; b < 9; b++) ref[a] += dB[k][9 * a + b] * qd[k] * v[b];
        }
        double t1[3], t2[3], t3[3];
        crossv(nu + 3, pm, t1);
        crossv(nu + 3, pm + 3, t2);
        crossv(nu, pm, t3);
        for (int k = 0; k < 3; k++) {
            ref[k] += t1[k];
            ref[3 + k] += t2[k] + t3[k];
        }
        for (int j = 0; j < 3; j++) {
            double e = 0;
            for (int a = 0; a < 9; a++)
                for (int b = 0; b < 9; b++) e += v[a] * dB[j][9 * a + b] * v[b];
            ref[6 + j] -= 0.5 * e;
        }
        double nrm = 0;
        for (int a = 0; a < 9; a++) nrm = fmax(nrm, fabs(ref[a]));
        for (int a = 0; a < 9; a++) emax = fmax(emax, fabs(h[a] - ref[a]) / nrm);
    }
    CHECK(emax < 1e-8, "all 9 rows of h match the quasi-coordinate Lagrange equations (max rel err %.3g)", emax);
}

/* ---- free vessel + crane: RK4 energy checks -------------------------------- */
typedef struct { osom_crane_par c; osom_vessel_par v; double g; } sys_t;

/* state x (18) = [eta (6), q (3), nu (6), qd (3)] */
static int sys_rhs(const sys_t *s, const double x[18], double dx[18])
{
    const double *eta = x, *q = x + 6, *nu = x + 9, *qd = x + 15;
    double B[81], h[9], Mrb[36], C[36], Cn[6], gb[3], R[9], f[9], vd[9];
    if (osom_eta_dot(eta, nu, dx) != 0) return -1;
    memcpy(dx + 6, qd, 3 * sizeof qd[0]);
    osom_rot_zyx(eta + 3, R);
    for (int k = 0; k < 3; k++) gb[k] = R[6 + k] * s->g;          /* R^T [0 0 g] */
    osom_crane_mass_matrix(&s->c, q, B);
    osom_crane_bias(&s->c, q, nu, qd, gb, h);
    osom_vessel_mass_rb(&s->v, Mrb);
    osom_vessel_coriolis_rb(&s->v, nu, C);
    osom_mat6_mulv(C, nu, Cn);
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++) B[9 * a + b] += Mrb[6 * a + b];
    double Wv[3], rxW[3];
    for (int k = 0; k < 3; k++) Wv[k] = s->v.m * gb[k];              /* vessel's own weight at its CG */
    crossv(s->v.r_g, Wv, rxW);
    for (int a = 0; a < 9; a++) f[a] = -h[a];
    for (int a = 0; a < 6; a++) f[a] -= Cn[a];
    for (int k = 0; k < 3; k++) { f[k] += Wv[k]; f[3 + k] += rxW[k]; }
    if (osom_crane_solve_spd9(B, f, vd) != 0) return -1;
    memcpy(dx + 9, vd, 9 * sizeof vd[0]);
    return 0;
}
static void sys_energy(const sys_t *s, const double x[18], double *ke, double *pe)
{
    const double *eta = x, *q = x + 6, *nu = x + 9, *qd = x + 15;
    double Mrb[36], Mn[6], R[9];
    osom_vessel_mass_rb(&s->v, Mrb);
    osom_mat6_mulv(Mrb, nu, Mn);
    *ke = osom_crane_kinetic_energy(&s->c, q, nu, qd);
    for (int a = 0; a < 6; a++) *ke += 0.5 * nu[a] * Mn[a];
    /* potential -sum m g D_cog, D = down coordinate in {n} */
    osom_crane_pose T[3];
    osom_crane_poses(&s->c, q, T);
    osom_rot_zyx(eta + 3, R);
    double E = 0;
    for (int i = 0; i < 3; i++)
        E -= s->c.mass[i] * s->g * (eta[2] + R[6] * T[i].r_cog[0] + R[7] * T[i].r_cog[1] + R[8] * T[i].r_cog[2]);
    E -= s->v.m * s->g * (eta[2] + R[6] * s->v.r_g[0] + R[7] * s->v.r_g[1] + R[8] * s->v.r_g[2]);
    *pe = E;
}
static int rk4(const sys_t *s, double x[18], double dt)
{
    double k1[18], k2[18], k3[18], k4[18], y[18];
    if (sys_rhs(s, x, k1)) return -1;
    for (int i = 0; i < 18; i++) y[i] = x[i] + 0.5 * dt * k1[i];
    if (sys_rhs(s, y, k2)) return -1;
    for (int i = 0; i < 18; i++) y[i] = x[i] + 0.5 * dt * k2[i];
    if (sys_rhs(s, y, k3)) return -1;
    for (int i = 0; i < 18; i++) y[i] = x[i] + dt * k3[i];
    if (sys_rhs(s, y, k4)) return -1;
    for (int i = 0; i < 18; i++) x[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    return 0;
}

static void test_energy(void)
{
    SECTION("free-floating energy");
    sys_t s;
    odd_crane(&s.c);
    memset(&s.v, 0, sizeof s.v);
    s.v.m = 30000.0;
    s.v.I_g[0] = 2e5; s.v.I_g[4] = 6e5; s.v.I_g[8] = 7e5; s.v.I_g[1] = s.v.I_g[3] = 1e4;
    s.v.r_g[0] = 1.0; s.v.r_g[1] = -0.5; s.v.r_g[2] = 0.8;

    for (int run = 0; run < 2; run++) {
        s.g = run ? 9.81 : 0.0;
        double x[18] = {0};
        x[3] = 0.05; x[4] = -0.03; x[5] = 0.4;
        x[6] = 0.3; x[7] = 0.5; x[8] = -0.8;
        x[9] = 0.5; x[10] = -0.3; x[11] = 0.2; x[12] = 0.05; x[13] = -0.04; x[14] = 0.1;
        x[15] = 0.6; x[16] = -0.4; x[17] = 0.9;
        double ke0, pe0, ke, pe;
        sys_energy(&s, x, &ke0, &pe0);
        const double dt = 1e-3;
        int ok = 1;
        double qspan = 0;
        for (int n = 0; n < 10000 && ok; n++) {
            ok = rk4(&s, x, dt) == 0;
            qspan = fmax(qspan, fabs(x[8] + 0.8));
        }
        sys_energy(&s, x, &ke, &pe);
        CHECK(ok, "run %d integrates", run);
        if (run == 0) {
            CHECK_CLOSE(ke, ke0, 1e-8, 0, "gravity off, tau = 0: kinetic energy conserved over 10 s");
        } else {
            CHECK(fabs(pe - pe0) > 1e3 * fabs(ke0), "gravity on: the system really falls (dPE %.3g)", pe - pe0);
            CHECK_CLOSE(ke + pe, ke0 + pe0, 0, 1e-8 * fabs(pe - pe0),
                        "gravity on (g_b from the attitude): KE + PE conserved over 10 s");
        }
        CHECK(qspan > 0.1, "run %d: the jib really moved (%.3g rad)", run, qspan);
    }
}

/* With winch_drive = 1 the crane vessel's outputs keep the crane's kinematics
 * in its scratch for eval (crane_rhs.c, cv_kin), keyed by the states they are
 * of: an eval at a state other than the outputs' must compute its own.  Here
 * outputs at x1 then eval at x2 gives, bit for bit, the derivatives of
 * outputs then eval at x2 and of an eval at x2 with nothing kept, and those
 * differ from x1's (the check can tell a stale kinematics).               */
static void test_winch_drive_kinematics_kept(void)
{
    SECTION("winch_drive = 1: the kinematics the outputs keep for eval");
    const osom_comp_type *T = osom_comp_find("crane_vessel");
    CHECK(T != NULL, "crane_vessel registered");
    if (!T) return;
    double p[4096] = {0};
    int off = 0;
    for (int i = 0; i < T->np && off < 4000; i++) {
        osom_param_spec ps = T->params[i];
        if (ps.len > 1) off += 1 + ps.len;                      /* an empty array */
        else p[off++] = ps.def;
    }
    p[CV_WDRIVE] = 1.0;
    p[CV_PAYLOAD] = 1.0;
    int nw = T->nwork(p), nx = T->nstates(p);
    double *work = calloc((size_t)nw, sizeof(double));          /* exactly nwork: ASan sees an overrun */
    double x1[CV_NX_MAX] = {0}, x2[CV_NX_MAX], dxa[CV_NX_MAX], dxb[CV_NX_MAX], dxc[CV_NX_MAX], dx1[CV_NX_MAX];
    double in[CV_LINKW] = {0}, u[16] = {0}, out[CV_NOUT];
    in[9] = -2e5; in[10] = 3e4;                                 /* the winch's force and reflected mass */
    T->init(p, x1);
    for (int i = 0; i < 6; i++) x1[S_NU + i] = 0.01 * (i + 1);
    for (int j = 0; j < 3; j++) x1[S_QD + j] = 0.02 * (j + 1);
    memcpy(x2, x1, sizeof x2);
    x2[S_ETA + 4] += 0.01; x2[S_Q] += 0.1; x2[S_QD + 1] += 0.05;
    osom_io io;
    memset(&io, 0, sizeof io);
    io.p = p; io.in = in; io.nin = CV_LINKW; io.u = u; io.out = out; io.work = work;
    CHECK(work != NULL && nx <= CV_NX_MAX, "scratch %d doubles, %d states", nw, nx);
    if (!work) return;
    io.x = x2; io.dx = dxa;                                     /* nothing kept yet: eval computes */
    T->eval(&io);
    io.x = x1; io.dx = dx1;
    T->outputs(&io);
    T->eval(&io);                                               /* x1's, from the kept kinematics */
    T->outputs(&io);                                            /* x1's kept again ... */
    io.x = x2; io.dx = dxb;
    T->eval(&io);                                               /* ... and eval at x2 */
    T->outputs(&io);
    io.dx = dxc;
    T->eval(&io);                                               /* outputs then eval at x2 */
    CHECK(memcmp(dxb, dxc, (size_t)nx * sizeof(double)) == 0,
          "eval at x2 after outputs at x1: x2's derivatives bit for bit (q2'' %.17g, %.17g)", dxb[S_QD + 1],
          dxc[S_QD + 1]);
    CHECK(memcmp(dxa, dxc, (size_t)nx * sizeof(double)) == 0, "eval with nothing kept: the same bits");
    CHECK(dx1[S_QD] != dxc[S_QD] && dx1[S_NU + 4] != dxc[S_NU + 4], "x1's derivatives differ from x2's: "
          "q1'' %g against %g", dx1[S_QD], dxc[S_QD]);
    free(work);
}

int main(void)
{
    test_geometry();
    test_mass_matrix();
    test_tip_jacobian();
    test_fixed_base();
    test_quasi_lagrange();
    test_energy();
    test_winch_drive_kinematics_kept();
    return check_summary();
}
