/* crane_rhs.c - the crane vessel's right-hand side (crane_type.c has the type
 * and its equations): the 9x9 mass matrix of hull and crane solved at every
 * evaluation, the joints (stops, friction, references, PID or linked torques),
 * winch, wire and payload, the deck weights' yaw balance and the ballast, the
 * energies and momenta, the outputs, the bodies' poses and the wire's line. */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <string.h>
#include "crane_vessel.h"
#include "base/physics.h"
#include "marine/vessel.h"
#include "marine/vessel_type.h"
#include "marine/waves.h"
#include "wire.h"

/* ---- parameters ---------------------------------------------------------- */

void osom_crane_vessel_crane_par(const double *p, osom_crane_par *c)
{
    memset(c, 0, sizeof *c);
    c->r_mount[0] = p[CV_MX]; c->r_mount[1] = p[CV_MY]; c->r_mount[2] = p[CV_MZ];
    const int io[3] = {O_I0, O_I1, O_I2};
    for (int i = 0; i < 3; i++) {
        double L = p[CV_L0 + i], m = p[CV_M0 + i], a = p[CV_RAD0 + i];
        c->length[i] = L; c->cog[i] = p[CV_C0 + i]; c->mass[i] = m;
        /* solid cylinder about its COG: axial m a^2/2, transverse m (L^2/12 + a^2/4);
         * the column's axis is its z, the boom's and jib's their x */
        double ax = 0.5 * m * a * a, tr = m * (L * L / 12.0 + a * a / 4.0);
        double d[3] = {i == 0 ? tr : ax, tr, i == 0 ? ax : tr};
        if ((int)p[io[i]] == 3) for (int k = 0; k < 3; k++) d[k] = p[io[i] + 1 + k];
        for (int k = 0; k < 3; k++) c->I[i][4 * k] = d[k];
    }
}

/* the payload's splash-zone shape (payload_shape > 0, splash.h) */
void osom_crane_vessel_splash_par(const double *p, osom_splash_par *sp)
{
    sp->shape = (int)p[CV_SHAPE];
    sp->length = p[CV_PLEN]; sp->width = p[CV_PWID]; sp->height = p[CV_PH];
    sp->cs = p[CV_PCS] > 0.0 ? p[CV_PCS] : osom_splash_cs_min(sp->shape);
    sp->ce = p[CV_PCE]; sp->cd = p[CV_PCD];
}

/* sp: room for the splash shape the payload points at (payload_shape > 0) */
static void winch_from_params(const double *p, osom_winch_par *wi)
{
    wi->vmax = p[CV_WVMAX]; wi->amax = p[CV_WAMAX]; wi->tau = p[CV_WTAU];
}

static void wire_from_params(const double *p, osom_wire_par *w, osom_payload_par *pl, osom_winch_par *wi,
                             osom_splash_par *sp)
{
    w->n = (int)p[CV_WN]; w->ea = p[CV_WEA]; w->c = p[CV_WC]; w->mu = p[CV_WMU];
    w->area_w = p[CV_WAW]; w->cd_d = p[CV_WCDD]; w->t_smooth = p[CV_WTS];
    pl->m = p[CV_PM]; pl->vol = p[CV_PV]; pl->height = p[CV_PH]; pl->cd = p[CV_PCD];
    pl->area = p[CV_PA]; pl->ca = p[CV_PCA];
    pl->splash = NULL; pl->a33_full = 0.0;
    if (p[CV_SHAPE] != 0.0) {
        osom_crane_vessel_splash_par(p, sp);
        pl->splash = sp;
        pl->a33_full = osom_splash_added_mass(sp, p[V_RHO]);
        pl->vol = osom_splash_volume(sp);
    }
    winch_from_params(p, wi);
}

int osom_crane_vessel_nstates(const double *p)
{
    if (p[CV_PAYLOAD] == 0.0) return CV_NX_CRANE;
    int one = (int)p[CV_WN] == 1, phc = p[CV_PHC] != 0.0;
    if (p[CV_AHC] == 0.0 && one && !phc) return S_MRU;
    if (one && !phc) return S_PHC;
    return S_NODE + 6 * ((int)p[CV_WN] - 1);
}

void osom_crane_vessel_phc_par(const double *p, osom_phc_par *c)
{
    c->area = p[CV_PHCA]; c->v0 = p[CV_PHCV0]; c->p0 = p[CV_PHCP0]; c->n = p[CV_PHCN]; c->stroke = p[CV_PHCS];
    c->mass = p[CV_PHCM]; c->c = p[CV_PHCC]; c->fc = p[CV_PHCFC]; c->k_stop = p[CV_PHCKS]; c->c_stop = p[CV_PHCCS];
}

double osom_crane_vessel_wire_length(const double *p, const double *x)
{
    return p[CV_PHC] != 0.0 ? x[S_L] + x[S_PHC] : x[S_L];
}

/* v plus the rate of osom_crane_vessel_wire_length, the wire's paid-out speed
 * below the compensator: v + l' (+ s' with phc = 1), summed in that order.
 * v = -0.0 gives the rate itself bit for bit (x + -0.0 == x for every x; +0.0
 * would turn a -0.0 speed into +0.0).                                        */
static double plus_wire_rate(const double *p, const double *x, double v)
{
    v += x[S_LD];
    return p[CV_PHC] != 0.0 ? v + x[S_PHC + 1] : v;
}
/* ---- kinematics shared by init, eval and the checks ---------------------- */

/* tip position and inertial velocity in {n} */
void osom_crane_vessel_tip(const osom_crane_par *c, const double *eta, const double R[9], const osom_crane_pose T[3],
                      const double v9[9], double rtip_b[3], double tip_n[3], double vtip_n[3], double J[27])
{
    osom_crane_tip_T(c, T, rtip_b);
    osom_crane_tip_jacobian_T(c, T, J);
    double vb[3] = {0, 0, 0};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 9; k++) vb[i] += J[9 * i + k] * v9[k];
    for (int i = 0; i < 3; i++) {
        tip_n[i] = eta[i] + R[3 * i] * rtip_b[0] + R[3 * i + 1] * rtip_b[1] + R[3 * i + 2] * rtip_b[2];
        vtip_n[i] = R[3 * i] * vb[0] + R[3 * i + 1] * vb[1] + R[3 * i + 2] * vb[2];
    }
}

/* The crane's kinematics at a state: the hull's rotation R, the links' poses
 * T, the tip in {b} and {n} and its inertial velocity vt in {n}, from the
 * first 18 states (eta, nu, q, qd).  With winch_drive = 1 the outputs, which
 * the hydraulic winch reads and which core/rhs.c and core/jacobian.c run
 * before eval at the same state, need the tip too: they keep these in the
 * component's scratch (after the ballast's two doubles) with the states they
 * came from, and cv_rhs takes them from there where its states are the same
 * bit for bit (the same function of the same numbers: no number changes;
 * the parameters they read, the crane's geometry and vessel_fixed, are fixed
 * ones), computing them itself otherwise (winch_drive = 0, or any caller
 * that evaluates without the outputs first).                                */
#define CV_KIN_KEY 18                     /* x[S_ETA .. S_QD + 2]: what the kinematics read */
typedef struct {
    double valid, key[CV_KIN_KEY];        /* valid = 1 once computed; the states they are of */
    double R[9], tip_b[3], tip_n[3], vt[3];
    osom_crane_pose T[3];
} cv_kin;
_Static_assert(S_ETA == 0 && S_NU == 6 && S_Q == 12 && S_QD == 15, "the kinematics' key is x[0 .. 17]");

int osom_crane_vessel_nwork_kin(const double *p)
{
    return p[CV_WDRIVE] != 0.0 ? (int)((sizeof(cv_kin) + sizeof(double) - 1) / sizeof(double)) : 0;
}

static void cv_kinematics(const osom_crane_par *c, const double *x, int fixed, cv_kin *k)
{
    double v9[9], J[27];
    for (int i = 0; i < 6; i++) v9[i] = fixed ? 0.0 : x[S_NU + i];
    for (int i = 0; i < 3; i++) v9[6 + i] = x[S_QD + i];
    osom_rot_zyx(x + S_ETA + 3, k->R);
    osom_crane_poses(c, x + S_Q, k->T);
    osom_crane_vessel_tip(c, x + S_ETA, k->R, k->T, v9, k->tip_b, k->tip_n, k->vt, J);
}

/* where the scratch keeps them (winch_drive = 1: osom_crane_vessel_nwork_kin) */
static cv_kin *kin_scratch(const osom_io *io)
{
    return (cv_kin *)(void *)(io->work + osom_vessel_type_nwork(io->p) + 2);
}

/* joint reference of the schedule (linear ramps); before the first
 * breakpoint it holds the initial angle */
static double joint_ref(const double *p, int j, double t)
{
    const int ot[3] = {O_Q1T, O_Q2T, O_Q3T};
    int n = (int)p[ot[j]];
    if (n == 0 || t < p[ot[j] + 1]) return p[CV_Q10 + j];
    return osom_schedule(n, p + ot[j] + 1, p + ot[j] + CV_ARR + 1, 1, t);
}

static double winch_cmd(const double *p, const double *u, double t)
{
    int n = (int)p[O_WT];
    double v = (n == 0 || t < p[O_WT + 1]) ? 0.0 : osom_schedule(n, p + O_WT + 1, p + O_WV + 1, 1, t);
    return v + u[9];
}

/* Hang the wire and payload below the tip at the pose in x (calm water):
 * returns the top tension (N), or -1 if the payload floats (no taut state). */
double osom_crane_vessel_hang(const double *p, const osom_crane_par *c, double *x, int place_payload)
{
    int n = (int)p[CV_WN];
    osom_wire_par w; osom_payload_par pl; osom_winch_par wi; osom_splash_par sp;
    wire_from_params(p, &w, &pl, &wi, &sp);
    osom_wire_env env = {p[CV_GRAV], p[V_RHO], NULL, NULL, 0.0};
    double R[9], rt[3], tip[3], vt[3], J[27], v9[9] = {0}, xn[3 * CV_MAXSEG];
    osom_crane_pose P[3];
    osom_rot_zyx(x + S_ETA + 3, R);
    osom_crane_poses(c, x + S_Q, P);
    osom_crane_vessel_tip(c, x, R, P, v9, rt, tip, vt, J);
    double T = osom_wire_hang(&w, &pl, &env, osom_crane_vessel_wire_length(p, x), tip, xn);
    if (place_payload)
        for (int k = 0; k < 3; k++) x[S_PX + k] = xn[3 * (n - 1) + k];
    for (int j = 1; j < n; j++)
        for (int k = 0; k < 3; k++) x[S_NODE + 6 * (j - 1) + k] = xn[3 * (j - 1) + k];
    return T;
}

/* The ballast buoyancy (N).  With ballast = 1 (and hydrostatics on) the
 * hull's calm-water displacement also carries the crane links and the static
 * hook load (the payload's weight less its buoyancy, and the wire's lumped
 * weight) with the crane upright at its initial joint angles: a constant
 * buoyancy through o_b, vertical in {n}, like the weights it balances.  eta
 * = 0 then stays the heave equilibrium and the weights on deck only heel and
 * trim the hull.  Computed once per run (it is a function of the parameters)
 * and kept in the component's scratch.                                     */
double osom_crane_vessel_ballast(const double *p)
{
    if (p[CV_BALLAST] == 0.0 || p[V_HYDRO] == 0.0) return 0.0;
    double f = (p[CV_M0] + p[CV_M1] + p[CV_M2]) * p[CV_GRAV];
    if (p[CV_PAYLOAD] != 0.0) {
        double x[CV_NX_MAX] = {0};
        osom_crane_par c;
        osom_crane_vessel_crane_par(p, &c);
        for (int i = 0; i < 3; i++) x[S_Q + i] = p[CV_Q10 + i];
        x[S_L] = p[CV_WL];
        double T = osom_crane_vessel_hang(p, &c, x, 1);
        if (T > 0.0) f += T;
    }
    return f;
}

static double ballast_force(const osom_io *io)
{
    double *cache = io->work + osom_vessel_type_nwork(io->p);
    if (cache[0] != 1.0) { cache[1] = osom_crane_vessel_ballast(io->p); cache[0] = 1.0; }
    return cache[1];
}
/* The hull's hydrostatics (vessel.c) act about its own axes, consistent with
 * the bottom-panel wave loads.  The weights on deck are vertical in {n}, so on
 * a heeled or trimmed hull their moment about o_b has a component about z_b,
 * which real hydrostatics (buoyancy, vertical too) balances and the body-axis
 * restoring cannot.  This returns that balancing yaw moment (N m, about z_b):
 * minus the z_b moment of the links' weights and of the vertical part of the
 * hook load.  Zero on an even keel; the horizontal (swinging) part of the hook
 * load and all inertial loads are left alone.                             */
static double deck_yaw_balance(const osom_crane_par *c, const osom_crane_pose T[3], const double R[9], double g,
                               const double rtip[3], const double f_tip_n[3])
{
    double m = 0.0;
    for (int i = 0; i < 3; i++)
        m += c->mass[i] * g * (T[i].r_cog[0] * R[7] - T[i].r_cog[1] * R[6]);
    m += f_tip_n[2] * (rtip[0] * R[7] - rtip[1] * R[6]);
    return -m;
}
/* ---- the right-hand side ------------------------------------------------- */

typedef struct {
    double tau[3], ref[3], fric[3], stop[3], Qw[9], tip_b[3], tip_n[3];
    double mru_z, mru_w, wcmd, aerr;
    osom_wire_out wo;
} cv_diag;

/* A standard normal draw for MRU sample k of channel ch: Box-Muller on two
 * SplitMix64 outputs from (seed, k, ch), so the noise is a function of the
 * sample (held over it) and the same for a seed, bit for bit.            */
static double mru_noise(double seed, double k, int ch)
{
    uint64_t x = (uint64_t)seed * 0x9E3779B97F4A7C15ull ^ ((uint64_t)(int64_t)k << 1 | (uint64_t)ch);
    double u1 = ((double)(osom_splitmix64(&x) >> 11) + 1.0) * 0x1.0p-53;   /* (0, 1] */
    double u2 = (double)(osom_splitmix64(&x) >> 11) * 0x1.0p-53;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* The MRU (issue 18): the tip's vertical position z and velocity w in {n}
 * as measured: delayed by tau = mru_delay + 1 / (2 mru_rate) (the sample
 * rate's zero-order hold taken as its mean delay of half a sample) through
 * the 2nd-order Pade approximation (1 - a s + b s^2) / (1 + a s + b s^2),
 * a = tau / 2, b = tau^2 / 12, realised per signal u as
 *   x1' = x2,  x2' = (u - x1 - a x2) / b,  y = u - 2 a x2,
 * plus a bias and a noise held per sample (when mru_rate > 0).  Writes the
 * Pade states' derivatives into dx (4, from S_MRU) and returns y.          */
static void mru_measure(const double *p, const double *x, double t, double z, double w, double *dx, double *zm,
                        double *wm)
{
    double rate = p[CV_MRATE], tau = p[CV_MDEL] + (rate > 0.0 ? 0.5 / rate : 0.0);
    const double u[2] = {z, w};
    double y[2];
    for (int c = 0; c < 2; c++) {
        const double *xs = x + S_MRU + 2 * c;
        if (tau > 0.0) {
            double a = 0.5 * tau, b = tau * tau / 12.0;
            dx[2 * c] = xs[1];
            dx[2 * c + 1] = (u[c] - xs[0] - a * xs[1]) / b;
            y[c] = u[c] - 2.0 * a * xs[1];
        } else {
            dx[2 * c] = dx[2 * c + 1] = 0.0;
            y[c] = u[c];
        }
    }
    y[0] += p[CV_MBZ];
    y[1] += p[CV_MBW];
    if (rate > 0.0 && (p[CV_MNZ] > 0.0 || p[CV_MNW] > 0.0)) {
        double k = floor(t * rate);
        if (p[CV_MNZ] > 0.0) y[0] += p[CV_MNZ] * mru_noise(p[CV_MSEED], k, 0);
        if (p[CV_MNW] > 0.0) y[1] += p[CV_MNW] * mru_noise(p[CV_MSEED], k, 1);
    }
    *zm = y[0];
    *wm = y[1];
}

/* The winch's speed command (m/s): the schedule plus the input winch_speed,
 * with ahc = 1 the active heave compensation's terms from ahc_t_on (below),
 * faded near wire_min_length.  Writes the MRU's and the AHC reference's
 * derivatives into dx (the component's, or scratch) and dg's MRU signals;
 * tip_z, tip_w: the tip's heave and its rate in {n}.                        */
static double winch_command(const osom_io *io, const osom_winch_par *wi, double tip_z, double tip_w, double *dx,
                            cv_diag *dg)
{
    const double *p = io->p, *x = io->x;
    /* hauling in stops smoothly near wire_min_length: the command fades over
     * twice the winch's stopping distance vmax tau + vmax^2 / (2 amax) (at least 1 m) */
    double vc = winch_cmd(p, io->u, io->t);
    dg->mru_z = dg->mru_w = dg->aerr = 0.0;
    if (p[CV_AHC] != 0.0) {
        /* active heave compensation: the winch pays out what the tip rises
         * (feed-forward on the measured w, so the payload stays still in {n})
         * plus ahc_kp times the error of the payload depth estimated from the
         * MRU and the paid-out length, z_m + l, against its reference, which
         * follows the winch schedule while the AHC is on and tracks the
         * estimate before; the winch's own smooth limits saturate the sum */
        double zm, wm;
        mru_measure(p, x, io->t, tip_z, tip_w, dx + S_MRU, &zm, &wm);
        /* with a passive compensator in the wire path (phc = 1) its measured stroke
         * is in the paid-out length: the estimate is z_m + l + s */
        double e = x[S_AREF] - (zm + osom_crane_vessel_wire_length(p, x));
        if (io->t >= p[CV_ATON]) {
            dx[S_AREF] = vc;
            vc += -wm + p[CV_AKP] * e;
        } else {
            dx[S_AREF] = plus_wire_rate(p, x, wm);           /* w_m + l' (+ s') */
        }
        dg->mru_z = zm; dg->mru_w = wm; dg->aerr = e;
    } else if (osom_crane_vessel_nstates(p) > S_MRU) {
        for (int i = S_MRU; i < S_PHC; i++) dx[i] = 0.0;
    }
    if (vc < 0.0) {
        double ramp = fmax(1.0, 2.0 * (wi->vmax * wi->tau + 0.5 * wi->vmax * wi->vmax / wi->amax));
        double s = (x[S_L] - p[CV_WLMIN]) / ramp;
        vc *= s <= 0.0 ? 0.0 : s >= 1.0 ? 1.0 : s;     /* exponential approach, time constant ramp / vmax */
    }
    dg->wcmd = vc;
    return vc;
}

static void cv_rhs(osom_io *io, cv_diag *dg, double *B, double *h, double *Mv)
{
    const double *p = io->p, *x = io->x;
    double *dx = io->dx;
    const int fixed = p[CV_FIXED] != 0.0, payload = p[CV_PAYLOAD] != 0.0, n = (int)p[CV_WN];
    const double *eta = x + S_ETA, *q = x + S_Q, *qd = x + S_QD, *rf = x + S_RF, *ie = x + S_IE,
                 *z = x + S_Z;
    double nu[6];
    for (int i = 0; i < 6; i++) nu[i] = fixed ? 0.0 : x[S_NU + i];
    osom_crane_par c;
    osom_crane_vessel_crane_par(p, &c);
    osom_vessel_par v;
    osom_vessel_type_par(io, &v);                    /* bem: A_inf in the vessel's block */
    cv_kin own;                                      /* the outputs' where they are of this state */
    const cv_kin *K = p[CV_WDRIVE] != 0.0 ? kin_scratch(io) : NULL;
    if (!K || K->valid != 1.0 || memcmp(K->key, x, sizeof K->key) != 0) {
        cv_kinematics(&c, x, fixed, &own);
        K = &own;
    }
    const double *R = K->R, *vt = K->vt;
    const osom_crane_pose *T = K->T;                 /* the links' poses, for all of the below */
    memcpy(dg->tip_b, K->tip_b, sizeof dg->tip_b);
    memcpy(dg->tip_n, K->tip_n, sizeof dg->tip_n);
    const double g = p[CV_GRAV];
    double gb[3] = {R[6] * g, R[7] * g, R[8] * g};

    /* winch, wire and payload */
    for (int i = 0; i < 9; i++) dg->Qw[i] = 0.0;
    memset(&dg->wo, 0, sizeof dg->wo);
    dg->mru_z = dg->mru_w = dg->wcmd = dg->aerr = 0.0;
    if (payload) {
        osom_wire_par w; osom_payload_par pl; osom_winch_par wi; osom_splash_par sp;
        wire_from_params(p, &w, &pl, &wi, &sp);
        double xn[3 * CV_MAXSEG], vn[3 * CV_MAXSEG], dxn[3 * CV_MAXSEG], dvn[3 * CV_MAXSEG], el[CV_MAXSEG];
        for (int j = 1; j < n; j++)
            for (int k = 0; k < 3; k++) {
                xn[3 * (j - 1) + k] = x[S_NODE + 6 * (j - 1) + k];
                vn[3 * (j - 1) + k] = x[S_NODE + 6 * (j - 1) + 3 + k];
            }
        for (int k = 0; k < 3; k++) { xn[3 * (n - 1) + k] = x[S_PX + k]; vn[3 * (n - 1) + k] = x[S_PV + k]; }
        /* a node higher above the mean surface than the highest crest can be
         * (the sum of the amplitudes) by half its size is dry whatever the sea
         * does there: its submerged fraction is 0 with the bound as with the
         * elevation, so the sum over the components is not needed */
        const int phc = p[CV_PHC] != 0.0;
        const double lw = osom_crane_vessel_wire_length(p, x);   /* below the compensator: l + s */
        if (io->sea) {
            double dry = -0.5 * fmax(pl.height, lw > 1e-6 ? lw : 1e-6) - io->sea->amp_sum;
            for (int j = 0; j < n; j++)
                el[j] = xn[3 * j + 2] < dry ? io->sea->amp_sum
                                            : osom_sea_elevation(io->sea, xn[3 * j], xn[3 * j + 1], io->t);
        }
        osom_wire_env env = {g, p[V_RHO], NULL, io->sea ? el : NULL, 0.0};
        /* the surface's rate at a splash shape in the wave zone (its entry speed
         * is relative to the surface): a central difference over 1 ms, whose
         * error (w dt)^2 / 6 is below 1e-6 for waves longer than 2 s */
        double hs = io->sea ? xn[3 * n - 1] + el[n - 1] + 0.5 * pl.height : 0.0;
        if (pl.splash && io->sea && hs > 0.0 && hs < pl.height) {
            const double *xp = xn + 3 * (n - 1), dt = 1e-3;
            env.eta_dot = (osom_sea_elevation(io->sea, xp[0], xp[1], io->t + dt) -
                           osom_sea_elevation(io->sea, xp[0], xp[1], io->t - dt)) / (2.0 * dt);
        }
        double l = lw > 1e-6 ? lw : 1e-6;                  /* the wire never vanishes */
        osom_wire_deriv(&w, &pl, &env, l, plus_wire_rate(p, x, -0.0), dg->tip_n, vt, xn, vn, dxn, dvn, &dg->wo);
        if (phc) {
            osom_phc_par ph;
            osom_crane_vessel_phc_par(p, &ph);
            dx[S_PHC] = x[S_PHC + 1];
            dx[S_PHC + 1] = osom_phc_accel(&ph, x[S_PHC], x[S_PHC + 1], dg->wo.tension_top, g);
        } else if (osom_crane_vessel_nstates(p) > S_PHC) {
            dx[S_PHC] = dx[S_PHC + 1] = 0.0;
        }
        for (int j = 1; j < n; j++)
            for (int k = 0; k < 3; k++) {
                dx[S_NODE + 6 * (j - 1) + k] = dxn[3 * (j - 1) + k];
                dx[S_NODE + 6 * (j - 1) + 3 + k] = dvn[3 * (j - 1) + k];
            }
        for (int k = 0; k < 3; k++) { dx[S_PX + k] = dxn[3 * (n - 1) + k]; dx[S_PV + k] = dvn[3 * (n - 1) + k]; }
        double vc = winch_command(io, &wi, dg->tip_n[2], vt[2], dx, dg);
        if (p[CV_WDRIVE] != 0.0) {
            /* the hydraulic winch's drum (winch.c): its force along the wire,
             * paying out positive, and the drum's and motor's inertia reflected
             * onto the wire; the top segment's tension pays out */
            double fw = 0.0, mw = 0.0;
            for (int k = 0; k + CV_LINKW <= io->nin; k += CV_LINKW) { fw += io->in[k + 9]; mw += io->in[k + 10]; }
            dx[S_L] = x[S_LD];
            dx[S_LD] = mw > 0.0 ? (dg->wo.tension_top + fw) / mw : NAN;   /* no winch linked: caught */
        } else {
            osom_winch_deriv(&wi, x[S_LD], vc, &dx[S_L], &dx[S_LD]);
        }
        double fb[3];
        const double *fn = dg->wo.f_tip;
        for (int i = 0; i < 3; i++) fb[i] = R[i] * fn[0] + R[3 + i] * fn[1] + R[6 + i] * fn[2];
        osom_crane_point_force_T(T, 2, dg->tip_b, fb, dg->Qw);
    }

    /* joints: reference filter, PID, feed-forward, end stops, friction */
    double zero6[6] = {0}, zero3[3] = {0}, hs[9];
    const int pid = p[CV_ACT] == 0.0;
    int ff = pid && p[CV_GFF] != 0.0;
    if (ff) osom_crane_bias_T(&c, T, zero6, zero3, gb, hs);
    double tq[3];
    for (int j = 0; j < 3; j++) {
        double r = joint_ref(p, j, io->t);
        double drf = osom_rate_filter(r, rf[j], p[CV_TAUREF], p[CV_VMAX1 + j]) * (1.0 - io->u[10]);
        double e = rf[j] - q[j];
        double u = pid ? p[CV_KP1 + j] * e + p[CV_KI1 + j] * ie[j] + p[CV_KD1 + j] * (drf - qd[j]) : 0.0;
        if (ff) u += hs[6 + j] - dg->Qw[6 + j];
        double um = p[CV_TMAX1 + j];
        int sat;
        u = osom_clip_command(u, um, e, &sat);
        dx[S_RF + j] = drf;
        dx[S_IE + j] = (pid && p[CV_KI1 + j] > 0.0 && !sat) ? e : 0.0;
        double dz;
        double fr = osom_friction_at(p + CV_FR1 + j * OSOM_FRICTION_NP, qd[j], z[j], &dz);
        dx[S_Z + j] = dz;
        double st = osom_end_stop(q[j], qd[j], p[CV_Q1MIN + 2 * j], p[CV_Q1MAX + 2 * j], p[CV_KSTOP], p[CV_CSTOP]);
        double linked = 0.0;                            /* hydraulic actuators, ... */
        for (int k = 0; k + CV_LINKW <= io->nin; k += CV_LINKW) linked += io->in[k + 6 + j];
        dg->tau[j] = u + io->u[6 + j] + linked;
        dg->ref[j] = r;
        dg->fric[j] = fr;
        dg->stop[j] = st;
        tq[j] = dg->tau[j] - fr + st;
    }

    /* the coupled mass matrix and bias */
    osom_crane_mass_matrix_T(&c, T, B);
    osom_crane_bias_T(&c, T, nu, qd, gb, h);
    osom_vessel_mass(&v, Mv);
    double a[9], L[81];
    if (!fixed) {
        double f[6], tw[6], fd[2];
        osom_vessel_type_rhs(io, &v, eta, nu, CV_LINKW, f, tw, fd);
        double A[81], b[9];
        memcpy(A, B, sizeof A);
        for (int i = 0; i < 6; i++)
            for (int k = 0; k < 6; k++) A[9 * i + k] += Mv[6 * i + k];
        double fb = ballast_force(io);                   /* -fb along z_n, in {b} */
        for (int i = 0; i < 3; i++) f[i] -= fb * R[6 + i];
        if (p[V_HYDRO] != 0.0) f[5] += deck_yaw_balance(&c, T, R, g, dg->tip_b, dg->wo.f_tip);
        for (int i = 0; i < 6; i++) b[i] = f[i] + dg->Qw[i] - h[i];
        for (int j = 0; j < 3; j++) b[6 + j] = tq[j] + dg->Qw[6 + j] - h[6 + j];
        if (osom_solve_spd(A, 9, b, a, L) != 0)
            for (int i = 0; i < 9; i++) a[i] = NAN;             /* caught by the solver */
        if (osom_eta_dot(eta, nu, dx + S_ETA) != 0)
            for (int i = 0; i < 6; i++) dx[S_ETA + i] = NAN;
        for (int i = 0; i < 6; i++) dx[S_NU + i] = a[i];
        if (io->sig)
            for (int i = 0; i < 6; i++) io->sig[G_WAVE + i] = tw[i];
    } else {
        double A[9], b[3];
        for (int i = 0; i < 3; i++) {
            for (int k = 0; k < 3; k++) A[3 * i + k] = B[9 * (6 + i) + 6 + k];
            b[i] = tq[i] + dg->Qw[6 + i] - h[6 + i];
        }
        for (int i = 0; i < 6; i++) a[i] = 0.0;
        if (osom_solve_spd(A, 3, b, a + 6, L) != 0)
            for (int i = 0; i < 3; i++) a[6 + i] = NAN;
        for (int i = 0; i < 12; i++) dx[i] = 0.0;
        if (io->sig)
            for (int i = 0; i < 6; i++) io->sig[G_WAVE + i] = 0.0;
    }
    if (io->sig) {
        /* the crane's load on the hull at o_b: the vessel rows of the crane's
         * part of the equations, F = J^T F_wire - h - (B v')  (with the hull
         * free this is M_v nu' - f, what the crane adds to the vessel's own
         * equation; with it fixed, the foundation load) */
        for (int i = 0; i < 6; i++) {
            double Ba = 0.0;
            for (int k = 0; k < 9; k++) Ba += B[9 * i + k] * a[k];
            io->sig[G_FCRANE + i] = dg->Qw[i] - h[i] - Ba;
        }
    }
    for (int j = 0; j < 3; j++) { dx[S_Q + j] = qd[j]; dx[S_QD + j] = a[6 + j]; }
}

/* kinetic and potential energy, momentum about the origin of {n} */
static void cv_energy(const osom_io *io, const double *B, const double *Mv, double *ke, double *pe,
                      double mom[3], double ang[3])
{
    const double *p = io->p, *x = io->x;
    const int fixed = p[CV_FIXED] != 0.0, payload = p[CV_PAYLOAD] != 0.0, n = (int)p[CV_WN];
    const double *eta = x, *q = x + S_Q, g = p[CV_GRAV];
    double v9[9], R[9];
    for (int i = 0; i < 6; i++) v9[i] = fixed ? 0.0 : x[S_NU + i];
    for (int i = 0; i < 3; i++) v9[6 + i] = x[S_QD + i];
    osom_rot_zyx(eta + 3, R);
    double Bv[9] = {0}, pv[6];
    for (int i = 0; i < 9; i++)
        for (int k = 0; k < 9; k++) Bv[i] += B[9 * i + k] * v9[k];
    double Mn[6];
    osom_mat6_mulv(Mv, v9, Mn);
    *ke = 0.0;
    for (int i = 0; i < 9; i++) *ke += 0.5 * v9[i] * Bv[i];
    for (int i = 0; i < 6; i++) { *ke += 0.5 * v9[i] * Mn[i]; pv[i] = Bv[i] + Mn[i]; }
    /* generalised momentum [linear; angular about o_b] in {b} -> {n} */
    double P[3], H[3];
    for (int i = 0; i < 3; i++) {
        P[i] = R[3 * i] * pv[0] + R[3 * i + 1] * pv[1] + R[3 * i + 2] * pv[2];
        H[i] = R[3 * i] * pv[3] + R[3 * i + 1] * pv[4] + R[3 * i + 2] * pv[5];
    }
    ang[0] = H[0] + eta[1] * P[2] - eta[2] * P[1];
    ang[1] = H[1] + eta[2] * P[0] - eta[0] * P[2];
    ang[2] = H[2] + eta[0] * P[1] - eta[1] * P[0];
    for (int i = 0; i < 3; i++) mom[i] = P[i];
    /* potential: hydrostatics, gravity of the links, end stops */
    osom_vessel_par v;
    osom_vessel_from_params(p, &v);
    *pe = fixed ? 0.0 : osom_vessel_type_potential(io, &v, eta) + ballast_force(io) * eta[2];
    osom_crane_par c;
    osom_crane_vessel_crane_par(p, &c);
    osom_crane_pose T[3];
    osom_crane_poses(&c, q, T);
    for (int i = 0; i < 3; i++) {
        double zn = eta[2] + R[6] * T[i].r_cog[0] + R[7] * T[i].r_cog[1] + R[8] * T[i].r_cog[2];
        *pe -= c.mass[i] * g * zn;
    }
    for (int j = 0; j < 3; j++) {
        double lo = p[CV_Q1MIN + 2 * j], hi = p[CV_Q1MAX + 2 * j], pen = 0.0;
        if (q[j] < lo) pen = lo - q[j];
        if (q[j] > hi) pen = q[j] - hi;
        *pe += 0.5 * p[CV_KSTOP] * pen * pen;
    }
    if (!payload) return;
    /* payload and interior nodes: kinetic energy, gravity, momentum; wire strain */
    double lw = osom_crane_vessel_wire_length(p, x);
    double l0 = (lw > 1e-6 ? lw : 1e-6) / n, mnode = p[CV_WMU] * l0;
    double rt[3], tip[3], vt[3], J[27];
    osom_crane_vessel_tip(&c, eta, R, T, v9, rt, tip, vt, J);   /* T: the poses above */
    const double *prev = tip;
    for (int s = 1; s <= n; s++) {
        const double *xs = s == n ? x + S_PX : x + S_NODE + 6 * (s - 1);
        const double *vs = s == n ? x + S_PV : xs + 3;
        double m = s == n ? p[CV_PM] : mnode;
        double d2 = 0.0;
        for (int k = 0; k < 3; k++) d2 += (xs[k] - prev[k]) * (xs[k] - prev[k]);
        double ext = sqrt(d2) - l0;
        if (ext > 0.0) *pe += 0.5 * p[CV_WEA] / l0 * ext * ext;
        *ke += 0.5 * m * (vs[0] * vs[0] + vs[1] * vs[1] + vs[2] * vs[2]);
        *pe -= m * g * xs[2];
        for (int k = 0; k < 3; k++) mom[k] += m * vs[k];
        ang[0] += m * (xs[1] * vs[2] - xs[2] * vs[1]);
        ang[1] += m * (xs[2] * vs[0] - xs[0] * vs[2]);
        ang[2] += m * (xs[0] * vs[1] - xs[1] * vs[0]);
        prev = xs;
    }
}

void osom_crane_vessel_eval(osom_io *io)
{
    cv_diag dg;
    double B[81], h[9], Mv[36];
    cv_rhs(io, &dg, B, h, Mv);
    if (!io->sig) return;
    double *s = io->sig;
    const double *p = io->p, *x = io->x;
    for (int i = 0; i < 3; i++) {
        s[G_TIPB + i] = dg.tip_b[i];
        s[G_TIPN + i] = dg.tip_n[i];
        s[G_HOOK + i] = dg.wo.f_tip[i];
        s[G_TAU + i] = dg.tau[i];
        s[G_REF + i] = dg.ref[i];
        s[G_FRIC + i] = dg.fric[i];
        s[G_STOP + i] = dg.stop[i];
    }
    s[G_TENS] = dg.wo.tension_top;
    s[G_TMAX] = dg.wo.tension_max;
    s[G_SLACK] = dg.wo.slack;
    s[G_SUB] = dg.wo.submerged;
    s[G_STRETCH] = dg.wo.stretch;
    double ke, pe, mom[3], ang[3];
    cv_energy(io, B, Mv, &ke, &pe, mom, ang);
    s[G_KE] = ke;
    s[G_PE] = pe;
    s[G_E] = ke + pe;
    for (int i = 0; i < 3; i++) { s[G_MOM + i] = mom[i]; s[G_ANG + i] = ang[i]; }
    s[G_ELEV] = io->sea ? osom_sea_elevation(io->sea, x[0], x[1], io->t) : 0.0;
    s[G_DRAFT] = p[V_M] / (p[V_RHO] * p[V_CB] * p[V_L] * p[V_B]);
    s[G_SUBM] = dg.wo.submergence;
    s[G_SVOL] = dg.wo.vol;
    s[G_AMASS] = dg.wo.added_mass;
    s[G_FBUOY] = dg.wo.sz.f_buoy;
    s[G_FSLAM] = dg.wo.sz.f_slam;
    s[G_FEXIT] = dg.wo.sz.f_exit;
    s[G_FDRAG] = dg.wo.sz.f_drag;
    s[G_VSNAP] = dg.wo.v_snap;
    s[G_MRUZ] = dg.mru_z;
    s[G_MRUW] = dg.mru_w;
    s[G_WCMD] = dg.wcmd;
    s[G_AERR] = dg.aerr;
}

void osom_crane_vessel_outputs(osom_io *io)
{
    const int fixed = io->p[CV_FIXED] != 0.0;
    for (int i = 0; i < 6; i++) io->out[i] = io->x[i];
    for (int i = 6; i < 12; i++) io->out[i] = fixed ? 0.0 : io->x[i];
    for (int i = 0; i < 6; i++) io->out[12 + i] = io->x[S_Q + i];
    const double *p = io->p, *x = io->x;
    io->out[CV_OUT_WL] = io->out[CV_OUT_WL + 1] = io->out[CV_OUT_WCMD] = 0.0;
    if (p[CV_PAYLOAD] == 0.0) return;
    io->out[CV_OUT_WL] = x[S_L];
    io->out[CV_OUT_WL + 1] = x[S_LD];
    if (p[CV_WDRIVE] == 0.0) return;
    /* the command a hydraulic winch follows: the tip's heave and its rate for the
     * AHC, from the kinematics kept for cv_rhs (cv_kin)                         */
    osom_crane_par c;
    osom_crane_vessel_crane_par(p, &c);
    cv_kin *K = kin_scratch(io);
    cv_kinematics(&c, x, fixed, K);
    memcpy(K->key, x, sizeof K->key);
    K->valid = 1.0;
    double dxs[CV_NX_MAX];
    osom_winch_par wi;                  /* the winch's limits only: no wire, payload or splash set-up here */
    winch_from_params(p, &wi);
    cv_diag dg;
    io->out[CV_OUT_WCMD] = winch_command(io, &wi, K->tip_n[2], K->vt[2], dxs, &dg);
}
void osom_crane_vessel_poses(const osom_io *io, double *pose)
{
    const double *p = io->p, *x = io->x;
    double R[9];
    osom_rot_zyx(x + 3, R);
    memcpy(pose, R, sizeof R);
    for (int i = 0; i < 3; i++) pose[9 + i] = x[i];
    osom_crane_par c;
    osom_crane_vessel_crane_par(p, &c);
    osom_crane_pose T[3];
    osom_crane_poses(&c, x + S_Q, T);
    for (int b = 0; b < 3; b++) {
        double *P = pose + 12 * (b + 1);
        osom_mat3_mul(R, T[b].R, P);
        for (int i = 0; i < 3; i++)
            P[9 + i] = x[i] + R[3 * i] * T[b].p_joint[0] + R[3 * i + 1] * T[b].p_joint[1] +
                       R[3 * i + 2] * T[b].p_joint[2];
    }
    if (p[CV_PAYLOAD] != 0.0) {
        double *P = pose + 48;
        for (int i = 0; i < 9; i++) P[i] = (i % 4 == 0) ? 1.0 : 0.0;
        for (int i = 0; i < 3; i++) P[9 + i] = x[S_PX + i];
    }
}
void osom_crane_vessel_line(const osom_io *io, double *xyz)
{
    const double *p = io->p, *x = io->x;
    int n = (int)p[CV_WN];
    osom_crane_par c;
    osom_crane_vessel_crane_par(p, &c);
    double R[9], rt[3], vt[3], J[27], v9[9] = {0};
    osom_crane_pose P[3];
    osom_rot_zyx(x + 3, R);
    osom_crane_poses(&c, x + S_Q, P);
    osom_crane_vessel_tip(&c, x, R, P, v9, rt, xyz, vt, J);
    for (int j = 1; j < n; j++)
        for (int k = 0; k < 3; k++) xyz[3 * j + k] = x[S_NODE + 6 * (j - 1) + k];
    for (int k = 0; k < 3; k++) xyz[3 * n + k] = x[S_PX + k];
}
