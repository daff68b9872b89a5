/* dp_type.c - dynamic positioning with its thrusters as a component (thesis 3.2.4,
 * Figure 3.5), built on the pure functions of dp.c. */
/* Linked to one vessel, whose eta and nu it reads.  The reference model takes
 * the setpoint (parameters n_set, e_set, psi_set plus the inputs n_ref, e_ref,
 * psi_ref) to a smooth desired pose; a PID
 * on the body-frame error (gains from the bandwidth rule of dp.c with the
 * vessel's masses incl. added mass) commands tau = [X, Y, N]; the weighted
 * pseudo-inverse allocates it to the public OSOM layout (two azimuths aft,
 * one bow tunnel) with saturation, the total power is limited, and each
 * force component follows its command with a first-order lag.  Its outputs
 * fx..mz are the thrusters' actual force and moment at o_b in {b}, which the
 * vessel adds to its load when it links back to the DP.
 * States: reference (9), PID integrals (3), thruster forces (5).            */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "dp.h"
#include "base/physics.h"

enum { D_WB, D_ZETA, D_M1, D_M2, D_M6, D_RWN, D_RZETA, D_VMAX, D_AMAX, D_RMAX, D_RAMAX,
       D_TAZ, D_TTUN, D_TAUAZ, D_TAUTUN, D_PMAX, D_LREF, D_NSET, D_ESET, D_PSISET, D_NP };

static const osom_param_spec dp_params[] = {
    {"bandwidth", "rad/s", 0.1, 0, 100, 1, 1, "closed-loop bandwidth of the PID in surge, sway and yaw", 1},
    {"zeta", "-", 1.0, 0, 10, 1, 1, "relative damping of the closed loop", 1},
    {"mass_surge", "kg", 2467.5e3, 0, 1e12, 1, 1, "surge mass incl. added mass (Table 3.1 vessel: m (1 + a11))", 1},
    {"mass_sway", "kg", 3525e3, 0, 1e12, 1, 1, "sway mass incl. added mass (m (1 + a22))", 1},
    {"inertia_yaw", "kg m^2", 2.5224e9, 0, 1e16, 1, 1, "yaw inertia incl. added inertia (I_zz (1 + a66))", 1},
    {"ref_omega", "rad/s", 0.05, 0, 100, 1, 1, "natural frequency of the reference model", 1},
    {"ref_zeta", "-", 1.0, 0, 10, 1, 1, "relative damping of the reference model", 1},
    {"v_max", "m/s", 0.5, 0, INFINITY, 1, 1, "speed limit of the reference", 1},
    {"a_max", "m/s^2", 0.05, 0, INFINITY, 1, 1, "acceleration limit of the reference", 1},
    {"r_max", "rad/s", 0.035, 0, INFINITY, 1, 1, "yaw-rate limit of the reference (2 deg/s)", 1},
    {"ra_max", "rad/s^2", 0.005, 0, INFINITY, 1, 1, "yaw-acceleration limit of the reference", 1},
    {"thrust_azimuth", "N", 250e3, 0, 1e9, 0, 1, "largest thrust of each azimuth thruster", 1},
    {"thrust_tunnel", "N", 80e3, 0, 1e9, 0, 1, "largest thrust of the bow tunnel thruster", 1},
    /* the thrust lags from 1e-9 s, osom's smallest step (OSOM_H_MIN), as the controller's
     * filters (control.c); thrusters answer in seconds.  Below it 1/tau reaches the
     * Newton matrix: the crane operation ran at 1e-30 s, and at 1e-39 s tau_tunnel was
     * still running after 30 s of wall time (tau_azimuth: 7 s, then a CVODE failure) */
    {"tau_azimuth", "s", 2.0, 1e-9, 1e3, 0, 1, "thrust time constant of the azimuths", 1},
    {"tau_tunnel", "s", 1.5, 1e-9, 1e3, 0, 1, "thrust time constant of the tunnel thruster", 1},
    {"power_max", "W", 3.5e6, 0, 1e10, 1, 1, "total thruster power (Table 3.1: 3.5 MW)", 1},
    {"l_ref", "m", 50.0, 0, 1e4, 1, 1, "moment arm weighing yaw against force when tau cannot be met", 1},
    {"n_set", "m", 0.0, -1e7, 1e7, 0, 1, "setpoint north (the inputs n_ref, e_ref, psi_ref add to it)", 1},
    {"e_set", "m", 0.0, -1e7, 1e7, 0, 1, "setpoint east", 1},
    {"psi_set", "rad", 0.0, -2 * M_PI, 2 * M_PI, 0, 1, "setpoint heading (one turn either way: more is probably degrees)", 1},
};
/* all slow (reference model, integrals, thrust lags of seconds): the
 * multirate method's slow part, with the vessel */
static const osom_var_spec dp_states[] = {
    {"n_d", "m", 1.0, "desired north position in {n}: the reference model's smooth path to the setpoint", 0, 1},
    {"e_d", "m", 1.0, "desired east position in {n} (reference model)", 0, 1},
    {"psi_d", "rad", 1e-2, "desired heading (reference model)", 0, 1},
    {"n_d_dot", "m/s", 1e-2, "desired north velocity (reference model)", 0, 1},
    {"e_d_dot", "m/s", 1e-2, "desired east velocity (reference model)", 0, 1},
    {"psi_d_dot", "rad/s", 1e-3, "desired yaw rate (reference model)", 0, 1},
    {"n_d_ddot", "m/s^2", 1e-3, "desired north acceleration (reference model)", 0, 1},
    {"e_d_ddot", "m/s^2", 1e-3, "desired east acceleration (reference model)", 0, 1},
    {"psi_d_ddot", "rad/s^2", 1e-4, "desired yaw acceleration (reference model)", 0, 1},
    {"z_x", "m s", 1.0, "PID integral of the position error along x_b (forward): desired minus actual, in the body frame", 0, 1},
    {"z_y", "m s", 1.0, "PID integral of the position error along y_b (starboard)", 0, 1},
    {"z_psi", "rad s", 1e-2, "PID integral of the heading error psi_d - psi (wrapped)", 0, 1},
    {"f1x", "N", 1e3, "azimuth thruster 1 (aft, port) force along x_b: its command through a first-order lag", 0, 1},
    {"f1y", "N", 1e3, "azimuth thruster 1 (aft, port) force along y_b", 0, 1},
    {"f2x", "N", 1e3, "azimuth thruster 2 (aft, starboard) force along x_b", 0, 1},
    {"f2y", "N", 1e3, "azimuth thruster 2 (aft, starboard) force along y_b", 0, 1},
    {"f3y", "N", 1e3, "bow tunnel thruster force along y_b", 0, 1},
};
static const osom_var_spec dp_signals[] = {
    {"x_cmd", "N", 1e3, "PID command (with the reference's acceleration feed-forward): surge force along x_b"},
    {"y_cmd", "N", 1e3, "PID command: sway force along y_b"},
    {"n_cmd", "N m", 1e3, "PID command: yaw moment about z_b"},
    {"x_thr", "N", 1e3, "the thrusters' actual surge force along x_b"},
    {"y_thr", "N", 1e3, "the thrusters' actual sway force along y_b"},
    {"n_thr", "N m", 1e3, "the thrusters' actual yaw moment about z_b"},
    {"power", "W", 1e3, "total thruster power, sum of k_p |T|^1.5"},
    {"alloc_flag", "-", 1.0, "thrust allocation: 0 met with no thruster saturated, 1 met after redistributing, 2 command not met"},
    {"thrust1", "N", 1e3, "azimuth thruster 1 (aft, port) thrust magnitude, >= 0"},
    {"thrust2", "N", 1e3, "azimuth thruster 2 (aft, starboard) thrust magnitude, >= 0"},
    {"thrust3", "N", 1e3, "bow tunnel thruster thrust along y_b, signed"},
    {"azimuth1", "rad", 1.0, "azimuth thruster 1 thrust direction in {b}, atan2(f1y, f1x)"},
    {"azimuth2", "rad", 1.0, "azimuth thruster 2 thrust direction in {b}, atan2(f2y, f2x)"},
};
static const osom_var_spec dp_outs[] = {
    {"fx", "N", 1.0, "the thrusters' force on the hull at o_b along x_b"},
    {"fy", "N", 1.0, "the thrusters' force on the hull at o_b along y_b"},
    {"fz", "N", 1.0, "vertical thruster force: zero"},
    {"mx", "N m", 1.0, "the thrusters' roll moment about x_b at o_b"},
    {"my", "N m", 1.0, "the thrusters' pitch moment about y_b at o_b"},
    {"mz", "N m", 1.0, "the thrusters' yaw moment about z_b at o_b"},
    /* no joint torques: the DP sits beside the crane's actuators on its links */
    OSOM_ZERO_JOINT_TORQUES(1.0),
    /* nor a winch's drum force and reflected mass (the hydraulic winch's, issue 18) */
    OSOM_ZERO_WINCH(1.0),
};
static const osom_var_spec dp_inputs[] = {
    {"n_ref", "m", 1.0, "added to the setpoint n_set (north)"},
    {"e_ref", "m", 1.0, "added to the setpoint e_set (east)"},
    {"psi_ref", "rad", 1.0, "added to the setpoint psi_set (heading)"},
};

static void layout(const double *p, osom_thruster th[3])
{
    osom_thruster_osom_layout(th);
    th[0].T_max = th[1].T_max = p[D_TAZ];
    th[2].T_max = p[D_TTUN];
    th[0].T_tau = th[1].T_tau = p[D_TAUAZ];
    th[2].T_tau = p[D_TAUTUN];
}

static void refpar(const double *p, osom_dp_ref_par r[3])
{
    for (int i = 0; i < 3; i++) { r[i].omega_n = p[D_RWN]; r[i].zeta = p[D_RZETA]; }
    r[0].v_max = r[1].v_max = p[D_VMAX]; r[0].a_max = r[1].a_max = p[D_AMAX];
    r[2].v_max = p[D_RMAX]; r[2].a_max = p[D_RAMAX];
}

static int dp_check(const double *p, char *err, size_t n)
{
    osom_thruster th[3];
    layout(p, th);
    osom_dp_ref_par r[3];
    refpar(p, r);
    for (int i = 0; i < 3; i++)
        if (osom_dp_ref_check(&r[i], err, n)) return -1;
    return osom_thruster_check(th, 3, err, n);
}

static void dp_outputs(osom_io *io)
{
    osom_thruster th[3];
    layout(io->p, th);
    osom_thruster_tau6(th, 3, io->x + 12, io->out);
    io->out[6] = io->out[7] = io->out[8] = io->out[9] = io->out[10] = 0.0;
}

/* Jacobian structure: the outputs are the thrusters' forces (states 12..),
 * nothing else; the reference model reads its own states alone */
static int dp_out_deps(const double *p, const struct osom_hydro_s *hydro, int k, unsigned char *own)
{
    (void)p; (void)hydro; (void)k;
    for (int q = 12; q < (int)(sizeof dp_states / sizeof dp_states[0]); q++) own[q] = 1;
    return 0;
}

static void dp_eval(osom_io *io)
{
    const double *p = io->p, *x = io->x;
    osom_thruster th[3];
    layout(p, th);
    osom_dp_ref_par r[3];
    refpar(p, r);
    double eta3[3] = {io->in[0], io->in[1], io->in[5]};
    double nu3[3] = {io->in[6], io->in[7], io->in[11]};
    double sp[3] = {p[D_NSET] + io->u[0], p[D_ESET] + io->u[1], p[D_PSISET] + io->u[2]};
    osom_dp_ref_deriv3(r, x, sp, io->dx);
    osom_dp_pid_par pid;
    double m[3] = {p[D_M1], p[D_M2], p[D_M6]};
    double wb[3] = {p[D_WB], p[D_WB], p[D_WB]}, zt[3] = {p[D_ZETA], p[D_ZETA], p[D_ZETA]};
    osom_dp_pid_tune(m, wb, zt, &pid);
    double tau_cmd[3], tau_out[3], f_cmd[OSOM_THRUSTER_MAX_F];
    osom_dp_pid(&pid, eta3, nu3, x, x + 9, tau_cmd, io->dx + 9);
    int flag = osom_thruster_allocate(th, 3, tau_cmd, p[D_LREF], f_cmd, tau_out);
    osom_thruster_power_limit(th, 3, p[D_PMAX], f_cmd);
    osom_thruster_rates(th, 3, f_cmd, x + 12, io->dx + 12);
    if (io->sig) {
        double *s = io->sig, tau_thr[3], T[3], al[3], P[3];
        osom_thruster_tau3(th, 3, x + 12, tau_thr);
        osom_thruster_polar(th, 3, x + 12, T, al);
        s[0] = tau_cmd[0]; s[1] = tau_cmd[1]; s[2] = tau_cmd[2];
        s[3] = tau_thr[0]; s[4] = tau_thr[1]; s[5] = tau_thr[2];
        s[6] = osom_thruster_power(th, 3, x + 12, P);
        s[7] = flag;
        s[8] = T[0]; s[9] = T[1]; s[10] = T[2]; s[11] = al[0]; s[12] = al[1];
    }
}

const osom_comp_type osom_type_dp = {
    .name = "dp", .doc = "dynamic positioning: reference model, PID, thrust allocation, thrusters",
    .level = 0,
    .nports = 0, .ports = NULL,
    .np = D_NP, .params = dp_params,
    .nx = 17, .states = dp_states,
    .nsig = 13, .signals = dp_signals,
    .nout = 11, .outs = dp_outs,
    .nu = 3, .inputs = dp_inputs,
    .min_links = 1, .max_links = 1, .link_out = "N", .link_width = 12,
    .check = dp_check, .outputs = dp_outputs, .eval = dp_eval, .out_deps = dp_out_deps,
};
