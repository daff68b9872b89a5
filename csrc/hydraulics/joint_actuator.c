/* joint_actuator.c - hydraulic actuators that drive the crane's joints (issue 6;
 * thesis 5.1.11, eqs. 5.20-5.24, and 5.2). */
/* joint_cylinder: a double-acting cylinder between two points of neighbouring
 * crane links, at distances L_B1 and L_B2 from the joint.  With the joint
 * angle q (crane_vessel's q1..q3) the triangle gives the rod length (cosine
 * rule, eq. 5.23) and its rate:
 *   B = B0 + s q,   L(q) = sqrt(L_B1^2 + L_B2^2 - 2 L_B1 L_B2 cos B),
 *   dL/dq = s L_B1 L_B2 sin B / L   (the moment arm r of eq. 5.22),
 * so the cylinder is a transformer between piston force and joint torque and
 * between joint rate and piston speed:
 *   L' = (dL/dq) q',   tau = F (dL/dq),
 *   F = p_a A_a - p_b A_b - p_amb (A_a - A_b) - F_fric(L').
 * Chambers: V_a = V0_a + A_a (L - L_0), V_b = V0_b + A_b (L_0 + S - L), L_0
 * the closed length and S the stroke; inner leakage c (p_a - p_b).  The
 * piston's own mass is left out (it is small against the links').
 *
 * joint_motor: the swing motor on the slew through a gearbox n:1 (thesis
 * 5.1.7): motor speed n q1', flow D n q1', torque tau = n D (p_a - p_b) -
 * T_fric, leakage c (p_a - p_b); chamber volumes fixed.
 *
 * Both link to the crane_vessel (reading q1..q3, q1'..q3') and provide the
 * outputs fx..mz (zero: the actuator's forces are internal to the crane) and
 * tau1..tau3 (its torque on its joint) that the crane reads, plus position,
 * velocity (of the rod, or of the slew) and load_pressure for the position
 * controller and the compensator's logic box.
 *
 * States (both): z (LuGre), leak volume, and energy quadratures (J): work =
 * int tau q' dt, the mechanical work delivered to the crane's joint (F L' for
 * the cylinder, the same by the transformer), loss_friction = int F_fric L' dt
 * (T_fric q1' for the motor), loss_leak = int (p_a - p_b) Q_leak dt.  With
 * gauge pressures (core/rhs.c) the oil gives (p_a - p_tank)(q_a + dV_a/dt) +
 * (p_b - p_tank)(q_b + dV_b/dt), which is the sum of the three rates.       */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "hydraulics.h"

/* ---- shared ------------------------------------------------------------- */

static const char *const ja_ports[] = {"A", "B"};
/* the outputs: forces on the hull (zero), a joint torque, a winch's drum force
 * and reflected mass (zero: the crane_vessel reads these 11 from every link,
 * csrc/hydraulics/winch.c gives the last two), the actuator's position and
 * velocity (the rod's extension in m, or the slew's angle in rad) and the load
 * pressure */
#define JA_OUTS(pos_unit, vel_unit, pos_doc, vel_doc)                                                 \
    OSOM_ZERO_HULL_LOADS(1.0),                    /* the actuator's forces are internal to the crane */ \
    {"tau1", "N m", 1.0, "its torque on crane joint 1 (slew), zero unless it drives that joint"},   \
    {"tau2", "N m", 1.0, "its torque on crane joint 2 (boom), zero unless it drives that joint"},    \
    {"tau3", "N m", 1.0, "its torque on crane joint 3 (jib), zero unless it drives that joint"},     \
    OSOM_ZERO_WINCH(1.0),                                                                            \
    {"position", pos_unit, 1.0, pos_doc}, {"velocity", vel_unit, 1.0, vel_doc},                     \
    {"load_pressure", "Pa", 1e5, "|p_a - p_b| (the compensator's logic box)"}
enum { JA_POS = 11 };                    /* the index of the output "position" */
static const osom_var_spec jc_outs[] = {
    JA_OUTS("m", "m/s", "rod extension from fully retracted, length - l_closed", "rod extension rate dL/dt"),
};
static const osom_var_spec jm_outs[] = {
    JA_OUTS("rad", "rad/s", "slew angle q1 of the linked crane", "slew rate q1_dot of the linked crane"),
};
/* the states both actuators have: the LuGre bristle deflection z (m on the
 * rod, rad on the slew) and the bookkeeping quadratures */
#define JA_STATES(z_unit, rate)                                                                       \
    {"z", z_unit, 1e-6, "LuGre friction bristle deflection (on the " rate ")"},                     \
    {"leak_volume", "m^3", 1e-3, "integral of the inner leakage flow from A to B, leakage (p_a - p_b)", 1}, \
    {"work", "J", 1e5, "integral of the joint torque times the joint rate: mechanical work delivered to the crane's joint", 1}, \
    {"loss_friction", "J", 1e3, "integral of the friction force (torque) times the " rate ": energy dissipated by friction", 1}, \
    {"loss_leak", "J", 1e3, "integral of (p_a - p_b) times the inner leakage flow: energy dissipated by the leakage", 1}
static const osom_var_spec jc_states[] = { JA_STATES("m", "rod speed") };
static const osom_var_spec jm_states[] = { JA_STATES("rad", "slew rate") };

/* the outputs both actuators give: a torque on one joint (1..3), position,
 * velocity, and |p_a - p_b| for the compensator's logic box */
static void ja_outputs(osom_io *io, int joint, double tau, double pos, double vel)
{
    for (int i = 0; i < JA_POS; i++) io->out[i] = 0.0;
    io->out[6 + joint - 1] = tau;
    io->out[JA_POS] = pos;
    io->out[JA_POS + 1] = vel;
    io->out[JA_POS + 2] = fabs(io->pn[0] - io->pn[1]);
}

/* the states both actuators share: the bristle state z, and the bookkeeping
 * of the inner leakage ql (volume and its loss ql dp), the work delivered
 * to the joint and the friction loss */
static void ja_states_dot(osom_io *io, double dz, double ql, double work_rate, double friction_rate)
{
    io->dx[0] = dz;
    io->dx[1] = ql;
    io->dx[2] = work_rate;
    io->dx[3] = friction_rate;
    io->dx[4] = ql * (io->pn[0] - io->pn[1]);
}

/* ---- joint_cylinder ------------------------------------------------------- */

enum { JC_JOINT, JC_D, JC_DROD, JC_L1, JC_L2, JC_B0, JC_SIGN, JC_L0, JC_S, JC_V0A, JC_V0B, JC_LEAK, JC_FRIC };

static const osom_param_spec jc_params[] = {
    {"joint", "-", 2, 1, 3, 0, 1, "crane joint it drives: 2 boom, 3 jib"},
    {"d_piston", "m", 0.4, 0, 10, 1, 1, "piston diameter (Table 6.2)"},
    {"d_rod", "m", 0.2, 0, 10, 0, 1, "rod diameter"},
    {"l_b1", "m", 2.0, 0, 1e3, 1, 1, "joint to the cylinder's foot, L_B1 (eq. 5.23)"},
    {"l_b2", "m", 3.0, 0, 1e3, 1, 1, "joint to the rod's end on the driven link, L_B2"},
    {"b0", "rad", 1.2, -10, 10, 0, 1, "triangle angle B at q = 0 (B = b0 + sign q, eq. 5.23)"},
    {"sign", "-", 1, -1, 1, 0, 1, "+1: B grows with q; -1: B shrinks"},
    {"l_closed", "m", 1.5, 0, 1e3, 1, 1, "rod length (pin to pin) fully retracted, L_0"},
    {"stroke", "m", 3.0, 0, 1e3, 1, 1, "stroke S"},
    {"v0_a", "m^3", 0.005, 0, 100, 1, 1, "dead volume of chamber A (Appendix E)"},
    {"v0_b", "m^3", 0.005, 0, 100, 1, 1, "dead volume of chamber B"},
    {"leakage", "m^3/(s Pa)", 5e-12, 0, 1e-3, 0, 1, "inner leakage coefficient A <-> B"},
    OSOM_FRICTION_PARAMS(0.0, 1e4),
};
static const osom_var_spec jc_signals[] = {
    {"p_a", "Pa", 1e5, "chamber A (piston side) pressure, absolute: its port node's pressure"},
    {"p_b", "Pa", 1e5, "chamber B (rod side) pressure, absolute: its port node's pressure"},
    {"length", "m", 1.0, "rod length pin to pin, L(q) by the cosine rule (eq. 5.23)"},
    {"arm", "m", 1.0, "moment arm dL/dq (eq. 5.22): joint torque per unit rod force"},
    {"force", "N", 1e3, "net rod force p_a A_a - p_b A_b - p_tank (A_a - A_b) - f_friction, positive extending"},
    {"torque", "N m", 1e3, "torque on the driven joint, force arm"},
    {"f_friction", "N", 1e3, "friction force on the rod (at the rod speed), subtracted in force"},
    {"power", "W", 1e3, "mechanical power delivered to the joint, force dL/dt"},
    {"v_a", "m^3", 1e-3, "chamber A volume, v0_a + A_a (length - l_closed) (floored at 0.1 v0_a)"},
    {"v_b", "m^3", 1e-3, "chamber B volume, v0_b + A_b (l_closed + stroke - length) (floored at 0.1 v0_b)"},
};

static double jc_aa(const double *p) { return 0.25 * M_PI * p[JC_D] * p[JC_D]; }
static double jc_ab(const double *p) { return 0.25 * M_PI * (p[JC_D] * p[JC_D] - p[JC_DROD] * p[JC_DROD]); }

/* rod length and dL/dq at joint angle q */
void osom_joint_cylinder_geometry(const double *p, double q, double *L, double *dLdq)
{
    double B = p[JC_B0] + p[JC_SIGN] * q, l1 = p[JC_L1], l2 = p[JC_L2];
    double L2 = l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * cos(B);
    *L = sqrt(L2 > 0.0 ? L2 : 0.0);
    *dLdq = *L > 1e-12 ? p[JC_SIGN] * l1 * l2 * sin(B) / *L : 0.0;
}

static int jc_check(const double *p, char *err, size_t n)
{
    if (!(p[JC_DROD] < p[JC_D])) {
        snprintf(err, n, "d_rod (%g m) must be smaller than d_piston (%g m)", p[JC_DROD], p[JC_D]);
        return -1;
    }
    if (p[JC_JOINT] != floor(p[JC_JOINT])) {
        snprintf(err, n, "joint = %g must be 1, 2 or 3", p[JC_JOINT]);
        return -1;
    }
    if (p[JC_SIGN] != 1.0 && p[JC_SIGN] != -1.0) {
        snprintf(err, n, "sign = %g must be +1 or -1", p[JC_SIGN]);
        return -1;
    }
    double lmax = p[JC_L1] + p[JC_L2], lmin = fabs(p[JC_L1] - p[JC_L2]);
    if (p[JC_L0] < lmin || p[JC_L0] + p[JC_S] > lmax) {
        snprintf(err, n, "l_closed = %g m and stroke = %g m do not fit the triangle: the rod length can only be in "
                 "[|l_b1 - l_b2|, l_b1 + l_b2] = [%g, %g] m", p[JC_L0], p[JC_S], lmin, lmax);
        return -1;
    }
    return 0;
}

static void jc_kin(const osom_io *io, double *L, double *dLdq, double *Ld)
{
    int j = (int)io->p[JC_JOINT] - 1;
    double q = io->nin >= 6 ? io->in[j] : 0.0, qd = io->nin >= 6 ? io->in[3 + j] : 0.0;
    osom_joint_cylinder_geometry(io->p, q, L, dLdq);
    *Ld = *dLdq * qd;
}

static double jc_force(const osom_io *io, double Ld, double *ffr, double *dz)
{
    const double *p = io->p;
    double aa = jc_aa(p), ab = jc_ab(p);
    *ffr = osom_friction_at(p + JC_FRIC, Ld, io->x[0], dz);
    return io->pn[0] * aa - io->pn[1] * ab - io->fluid->p_tank * (aa - ab) - *ffr;
}

/* the chamber volumes at rod length L, V_a = V0_a + A_a (L - L_0) and
 * V_b = V0_b + A_b (L_0 + S - L), and their slopes dV/dL (or NULL): a rod
 * driven past its stroke keeps a small positive chamber, 0.1 V0 (the joint's
 * end stops are the crane's, not the cylinder's), where the slope is 0     */
static void jc_chambers(const double *p, double L, double vol[2], double dvdL[2])
{
    double aa = jc_aa(p), ab = jc_ab(p);
    double va = p[JC_V0A] + aa * (L - p[JC_L0]), vb = p[JC_V0B] + ab * (p[JC_L0] + p[JC_S] - L);
    vol[0] = va > 0.1 * p[JC_V0A] ? va : 0.1 * p[JC_V0A];
    vol[1] = vb > 0.1 * p[JC_V0B] ? vb : 0.1 * p[JC_V0B];
    if (dvdL) {
        dvdL[0] = va > 0.1 * p[JC_V0A] ? aa : 0.0;
        dvdL[1] = vb > 0.1 * p[JC_V0B] ? -ab : 0.0;
    }
}

static void jc_outputs(osom_io *io)
{
    double L, dLdq, Ld, ffr, dz;
    jc_kin(io, &L, &dLdq, &Ld);
    double F = jc_force(io, Ld, &ffr, &dz);
    ja_outputs(io, (int)io->p[JC_JOINT], F * dLdq, L - io->p[JC_L0], Ld);
}

static void jc_eval(osom_io *io)
{
    const double *p = io->p;
    double L, dLdq, Ld, ffr, dz;
    jc_kin(io, &L, &dLdq, &Ld);
    double F = jc_force(io, Ld, &ffr, &dz);
    double aa = jc_aa(p), ab = jc_ab(p), ql = p[JC_LEAK] * (io->pn[0] - io->pn[1]);
    jc_chambers(p, L, io->vol, NULL);
    io->dvol[0] = aa * Ld;
    io->dvol[1] = -ab * Ld;
    io->q[0] = ql;
    io->q[1] = -ql;
    ja_states_dot(io, dz, ql, F * Ld, ffr * Ld);
    if (io->sig) {
        double *s = io->sig;
        s[0] = io->pn[0]; s[1] = io->pn[1]; s[2] = L; s[3] = dLdq; s[4] = F; s[5] = F * dLdq;
        s[6] = ffr; s[7] = F * Ld; s[8] = io->vol[0]; s[9] = io->vol[1];
    }
}

/* d(dL/dq)/dq = (s^2 l1 l2 cos B - (dL/dq)^2) / L, 0 where the geometry takes dL/dq = 0 */
static double jc_d2L(const double *p, double q, double L, double dLdq)
{
    double B = p[JC_B0] + p[JC_SIGN] * q;
    return L > 1e-12 ? (p[JC_SIGN] * p[JC_SIGN] * p[JC_L1] * p[JC_L2] * cos(B) - dLdq * dLdq) / L : 0.0;
}

/* with the rod speed v = L'(q) q' and F = p_a A_a - p_b A_b - ... - F_fric(v, z):
 * tau = F L', z' = dz(v, z), V_a = V0_a + A_a (L - L_0) above its floor,
 * V_b = V0_b + A_b (L_0 + S - L) above its floor, dV_a = A_a v, dV_b = -A_b v */
static void jc_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    int j = (int)p[JC_JOINT] - 1, cq = OSOM_JC_IN(jl, j), cqd = OSOM_JC_IN(jl, 3 + j);
    int rtau = OSOM_JR_OUT(jl, 6 + j), cz = OSOM_JC_X(jl, 0);
    double L, dL, Ld, ffr, dz;
    jc_kin(io, &L, &dL, &Ld);
    double F = jc_force(io, Ld, &ffr, &dz), aa = jc_aa(p), ab = jc_ab(p);
    osom_friction_partials fr;
    osom_friction_at_d(p + JC_FRIC, Ld, io->x[0], &fr);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), cz) = fr.dz_z;
    OSOM_J(jl, rtau, cz) = -fr.f_z * dL;
    OSOM_J(jl, rtau, OSOM_JC_P(jl, 0)) = aa * dL;
    OSOM_J(jl, rtau, OSOM_JC_P(jl, 1)) = -ab * dL;
    osom_jac_leak_load_pressure(io, jl, p[JC_LEAK], JA_POS + 2);
    if (io->nin < 6)
        return;                                          /* q = q' = 0, no link */
    double d2L = jc_d2L(p, io->in[j], L, dL);
    double v_q = d2L * io->in[3 + j], v_qd = dL;         /* dv/dq, dv/dq' */
    double vol[2], dvdL[2];
    jc_chambers(p, L, vol, dvdL);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), cq) = fr.dz_v * v_q;
    OSOM_J(jl, OSOM_JR_DX(jl, 0), cqd) = fr.dz_v * v_qd;
    OSOM_J(jl, rtau, cq) = -fr.f_v * v_q * dL + F * d2L;
    OSOM_J(jl, rtau, cqd) = -fr.f_v * v_qd * dL;
    OSOM_J(jl, OSOM_JR_OUT(jl, JA_POS), cq) = dL;
    OSOM_J(jl, OSOM_JR_OUT(jl, JA_POS + 1), cq) = v_q;
    OSOM_J(jl, OSOM_JR_OUT(jl, JA_POS + 1), cqd) = v_qd;
    OSOM_J(jl, OSOM_JR_VOL(jl, 0), cq) = dvdL[0] * dL;
    OSOM_J(jl, OSOM_JR_VOL(jl, 1), cq) = dvdL[1] * dL;
    OSOM_J(jl, OSOM_JR_DVOL(jl, 0), cq) = aa * v_q;
    OSOM_J(jl, OSOM_JR_DVOL(jl, 0), cqd) = aa * v_qd;
    OSOM_J(jl, OSOM_JR_DVOL(jl, 1), cq) = -ab * v_q;
    OSOM_J(jl, OSOM_JR_DVOL(jl, 1), cqd) = -ab * v_qd;
}

const osom_comp_type osom_type_joint_cylinder = {
    .name = "joint_cylinder",
    .doc = "cylinder driving a crane joint through the triangle of eqs. 5.20-5.24",
    .level = 1,
    .nports = 2, .ports = ja_ports,
    .np = sizeof jc_params / sizeof jc_params[0], .params = jc_params,
    .nx = 5, .states = jc_states,
    .nsig = sizeof jc_signals / sizeof jc_signals[0], .signals = jc_signals,
    .nout = sizeof jc_outs / sizeof jc_outs[0], .outs = jc_outs,
    .nu = 0, .inputs = NULL,
    .min_links = 1, .max_links = 1, .link_out = "q1", .link_width = 6,
    .check = jc_check, .outputs = jc_outputs, .eval = jc_eval, .jac = jc_jac,
};

/* ---- joint_motor (the swing motor on the slew) ----------------------------- */

enum { JM_D, JM_N, JM_LEAK, JM_V0A, JM_V0B, JM_FRIC };

static const osom_param_spec jm_params[] = {
    {"displacement", "m^3/rad", 0.005, 0, 10, 1, 1, "volume displacement per radian (Appendix E)"},
    {"gear_ratio", "-", 40.0, 0, 1e6, 1, 1, "motor turns per slew turn (40:1)"},
    {"leakage", "m^3/(s Pa)", 5e-12, 0, 1e-3, 0, 1, "inner leakage coefficient A <-> B"},
    {"v0_a", "m^3", 0.01, 0, 100, 1, 1, "volume of chamber A with its line"},
    {"v0_b", "m^3", 0.01, 0, 100, 1, 1, "volume of chamber B with its line"},
    OSOM_JOINT_FRICTION_PARAMS("friction", 0.0, 1e5),     /* on the slew rate: N m, rad/s */
};
static const osom_var_spec jm_signals[] = {
    {"p_a", "Pa", 1e5, "port A pressure, absolute: its node's pressure"},
    {"p_b", "Pa", 1e5, "port B pressure, absolute: its node's pressure"},
    {"torque", "N m", 1e3, "net torque on the slew, gear_ratio displacement (p_a - p_b) - t_friction"},
    {"t_friction", "N m", 1e3, "friction torque at the slew rate, subtracted in torque"},
    {"flow", "m^3/s", 1e-3, "displacement flow from A through the motor to B, displacement gear_ratio q1_dot (leakage not included)"},
    {"power", "W", 1e3, "mechanical power delivered to the slew, torque q1_dot"},
};

static void jm_torque(const osom_io *io, double *tau, double *tfr, double *dz, double *w)
{
    const double *p = io->p;
    *w = io->nin >= 6 ? io->in[3] : 0.0;                    /* slew rate q1' */
    *tfr = osom_friction_at(p + JM_FRIC, *w, io->x[0], dz);
    *tau = p[JM_N] * p[JM_D] * (io->pn[0] - io->pn[1]) - *tfr;
}

static void jm_outputs(osom_io *io)
{
    double tau, tfr, dz, w;
    jm_torque(io, &tau, &tfr, &dz, &w);
    ja_outputs(io, 1, tau, io->nin >= 6 ? io->in[0] : 0.0, w);   /* position: the slew angle (rad) */
}

static void jm_eval(osom_io *io)
{
    const double *p = io->p;
    double tau, tfr, dz, w;
    jm_torque(io, &tau, &tfr, &dz, &w);
    double qm = p[JM_D] * p[JM_N] * w, ql = p[JM_LEAK] * (io->pn[0] - io->pn[1]);
    io->q[0] = qm + ql;
    io->q[1] = -(qm + ql);
    io->vol[0] = p[JM_V0A];
    io->vol[1] = p[JM_V0B];
    io->dvol[0] = io->dvol[1] = 0.0;
    ja_states_dot(io, dz, ql, tau * w, tfr * w);
    if (io->sig) {
        double *s = io->sig;
        s[0] = io->pn[0]; s[1] = io->pn[1]; s[2] = tau; s[3] = tfr; s[4] = qm; s[5] = tau * w;
    }
}

/* with the slew rate w = q1': tau = n D (p_a - p_b) - T_fric(w, z), z' = dz(w, z),
 * q_A = -q_B = D n w + c (p_a - p_b); position q1, velocity w */
static void jm_jac(osom_io *io, osom_jac_local *jl)
{
    const double *p = io->p;
    int rtau = OSOM_JR_OUT(jl, 6), cz = OSOM_JC_X(jl, 0), cw = OSOM_JC_IN(jl, 3);
    double nD = p[JM_N] * p[JM_D];
    osom_friction_partials fr;
    osom_friction_at_d(p + JM_FRIC, io->nin >= 6 ? io->in[3] : 0.0, io->x[0], &fr);
    OSOM_J(jl, OSOM_JR_DX(jl, 0), cz) = fr.dz_z;
    OSOM_J(jl, rtau, cz) = -fr.f_z;
    OSOM_J(jl, rtau, OSOM_JC_P(jl, 0)) = nD;
    OSOM_J(jl, rtau, OSOM_JC_P(jl, 1)) = -nD;
    osom_jac_leak_load_pressure(io, jl, p[JM_LEAK], JA_POS + 2);
    if (io->nin < 6)
        return;                                          /* q1 = w = 0, no link */
    OSOM_J(jl, OSOM_JR_DX(jl, 0), cw) = fr.dz_v;
    OSOM_J(jl, rtau, cw) = -fr.f_v;
    OSOM_J(jl, OSOM_JR_OUT(jl, JA_POS), OSOM_JC_IN(jl, 0)) = 1.0;
    OSOM_J(jl, OSOM_JR_OUT(jl, JA_POS + 1), cw) = 1.0;
    OSOM_J(jl, OSOM_JR_Q(jl, 0), cw) = p[JM_D] * p[JM_N];
    OSOM_J(jl, OSOM_JR_Q(jl, 1), cw) = -p[JM_D] * p[JM_N];
}

const osom_comp_type osom_type_joint_motor = {
    .name = "joint_motor",
    .doc = "swing motor driving the crane's slew through a gearbox (5.1.7)",
    .level = 1,
    .nports = 2, .ports = ja_ports,
    .np = sizeof jm_params / sizeof jm_params[0], .params = jm_params,
    .nx = 5, .states = jm_states,
    .nsig = sizeof jm_signals / sizeof jm_signals[0], .signals = jm_signals,
    .nout = sizeof jm_outs / sizeof jm_outs[0], .outs = jm_outs,
    .nu = 0, .inputs = NULL,
    .min_links = 1, .max_links = 1, .link_out = "q1", .link_width = 6,
    .outputs = jm_outputs, .eval = jm_eval, .jac = jm_jac,
};
