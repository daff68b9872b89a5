/* crane_vessel.h - the crane vessel's private layout, shared by its two files:
 * crane_type.c (the type: its tables, checks, start state, bodies and hooks)
 * and crane_rhs.c (everything evaluated per right-hand side, and the static
 * osom_crane_vessel_hang of the wire and payload the start state and the ballast need).       */
#ifndef OSOM_CRANE_VESSEL_H
#define OSOM_CRANE_VESSEL_H

#include "crane.h"
#include "base/physics.h"       /* OSOM_FRICTION_NP */
#include "marine/vessel_type.h"
#include "splash.h"
#include "phc.h"

#define CV_MAXSEG 16
#define CV_LINKW 11            /* read from each link: fx..mz, tau1..tau3, f_winch, m_winch */
#define DEG (3.14159265358979323846 / 180.0)

enum {
    CV_FIXED = V_NP, CV_GRAV, CV_MX, CV_MY, CV_MZ, CV_L0, CV_L1, CV_L2, CV_C0, CV_C1, CV_C2,
    CV_M0, CV_M1, CV_M2, CV_RAD0, CV_RAD1, CV_RAD2,
    CV_Q10, CV_Q20, CV_Q30, CV_Q1MIN, CV_Q1MAX, CV_Q2MIN, CV_Q2MAX, CV_Q3MIN, CV_Q3MAX,
    CV_KSTOP, CV_CSTOP,
    CV_KP1, CV_KP2, CV_KP3, CV_KI1, CV_KI2, CV_KI3, CV_KD1, CV_KD2, CV_KD3,
    CV_TMAX1, CV_TMAX2, CV_TMAX3, CV_VMAX1, CV_VMAX2, CV_VMAX3, CV_TAUREF, CV_GFF, CV_ACT,
    CV_FR1, CV_FR2 = CV_FR1 + OSOM_FRICTION_NP, CV_FR3 = CV_FR2 + OSOM_FRICTION_NP,
    CV_PAYLOAD = CV_FR3 + OSOM_FRICTION_NP, CV_WL, CV_WLMIN, CV_WN, CV_WEA, CV_WC, CV_WMU, CV_WAW, CV_WCDD,
    CV_WTS, CV_WVMAX, CV_WAMAX, CV_WTAU, CV_PM, CV_PV, CV_PH, CV_PCD, CV_PA, CV_PCA, CV_STATIC, CV_BALLAST,
    CV_SHAPE, CV_PLEN, CV_PWID, CV_PCS, CV_PCE,
    CV_AHC, CV_AKP, CV_ATON, CV_MDEL, CV_MRATE, CV_MNZ, CV_MNW, CV_MBZ, CV_MBW, CV_MSEED, CV_WDRIVE,
    CV_PHC, CV_PHCA, CV_PHCV0, CV_PHCP0, CV_PHCN, CV_PHCS, CV_PHCM, CV_PHCC, CV_PHCFC, CV_PHCKS, CV_PHCCS,
    CV_NSCALAR
};
/* array parameters (offsets in the parameter vector: 1 + len slots each) */
#define CV_ARR (OSOM_MAX_ARRAY + 1)
enum { O_Q1T = CV_NSCALAR, O_Q1X = O_Q1T + CV_ARR, O_Q2T = O_Q1X + CV_ARR, O_Q2X = O_Q2T + CV_ARR,
       O_Q3T = O_Q2X + CV_ARR, O_Q3X = O_Q3T + CV_ARR, O_WT = O_Q3X + CV_ARR, O_WV = O_WT + CV_ARR,
       O_I0 = O_WV + CV_ARR, O_I1 = O_I0 + 4, O_I2 = O_I1 + 4 };

/* outputs: eta, nu, q, q' (states), then the winch's wire length, speed and
 * speed command (what a hydraulic winch, csrc/hydraulics/winch.c, reads) */
enum { CV_OUT_WL = 18, CV_OUT_WCMD = 20, CV_NOUT = 21 };

/* state layout */
enum { S_ETA = 0, S_NU = 6, S_Q = 12, S_QD = 15, S_RF = 18, S_IE = 21, S_Z = 24, S_L = 27, S_LD = 28,
       S_PX = 29, S_PV = 32, S_MRU = 35, S_AREF = 39, S_PHC = 40, S_NODE = 42 };
/* S_MRU: the MRU delay's Pade states (tip z: 2, tip w: 2), S_AREF: the AHC's
 * depth reference; used with ahc = 1, phc = 1 or wire_segments > 1 (a
 * prefix); S_PHC: the passive compensator's stroke and its rate (phc.h),
 * used with phc = 1 or wire_segments > 1                                    */
#define CV_NX_CRANE S_L
#define CV_NX_MAX (S_NODE + 6 * (CV_MAXSEG - 1))

enum { G_TIPB = 0, G_TIPN = 3, G_TENS = 6, G_TMAX, G_HOOK, G_SLACK = 11, G_SUB, G_STRETCH,
       G_TAU, G_REF = G_TAU + 3, G_FRIC = G_REF + 3, G_STOP = G_FRIC + 3, G_KE = G_STOP + 3,
       G_PE, G_E, G_MOM, G_ANG = G_MOM + 3, G_FCRANE = G_ANG + 3, G_WAVE = G_FCRANE + 6,
       G_ELEV = G_WAVE + 6, G_DRAFT, G_SUBM, G_SVOL, G_AMASS, G_FBUOY, G_FSLAM, G_FEXIT, G_FDRAG,
       G_VSNAP, G_MRUZ, G_MRUW, G_WCMD, G_AERR, G_NSIG };

/* crane_rhs.c ----------------------------------------------------------------- */

/* the crane's parameters (crane.h) from the component's parameter vector p */
void osom_crane_vessel_crane_par(const double *p, osom_crane_par *c);
/* the payload's splash-zone shape from p (payload_shape > 0) */
void osom_crane_vessel_splash_par(const double *p, osom_splash_par *sp);
/* the passive heave compensator's parameters from p (phc = 1) */
void osom_crane_vessel_phc_par(const double *p, osom_phc_par *c);
/* the wire's length below the compensator, l + s (phc = 1), and its rate */
double osom_crane_vessel_wire_length(const double *p, const double *x);
/* the states an instance uses (a prefix of the table: the wire's n segments) */
int osom_crane_vessel_nstates(const double *p);
/* tip position rtip_b in {b}, in {n} and its inertial velocity in {n}, and the
 * tip Jacobian J (3 x 9), at the vessel pose eta (R its rotation), link poses T
 * and velocities v9 */
void osom_crane_vessel_tip(const osom_crane_par *c, const double *eta, const double R[9], const osom_crane_pose T[3],
                           const double v9[9], double rtip_b[3], double tip_n[3], double vtip_n[3], double J[27]);
/* osom_crane_vessel_hang the wire and payload still below the tip at the pose in x (calm water;
 * the payload's position too if place_payload): the top tension (N), or -1 if
 * the payload floats */
double osom_crane_vessel_hang(const double *p, const osom_crane_par *c, double *x, int place_payload);
/* the scratch doubles the kinematics the outputs keep for eval take (winch_drive = 1) */
int osom_crane_vessel_nwork_kin(const double *p);
/* the ballast buoyancy (N) of the parameters p (ballast = 1) */
double osom_crane_vessel_ballast(const double *p);
/* the type's hooks: eval, outputs, poses and the wire's polyline */
void osom_crane_vessel_eval(osom_io *io);
void osom_crane_vessel_outputs(osom_io *io);
void osom_crane_vessel_poses(const osom_io *io, double *pose);
void osom_crane_vessel_line(const osom_io *io, double *xyz);

#endif
