/* vessel_type.h - what the vessel component shares with the crane vessel
 * (crane_type.c): its parameter table, the parameter-to-physics mapping and
 * the right-hand side of its own loads.  Internal to the C core.            */
#ifndef OSOM_VESSEL_TYPE_H
#define OSOM_VESSEL_TYPE_H

#include <stddef.h>
#include "base/comp.h"
#include "vessel.h"

/* parameter indices; the crane vessel's own parameters follow V_NP */
enum { V_M, V_L, V_B, V_CB, V_CW, V_GMT, V_GML, V_RXX, V_RYY, V_RZZ, V_XG, V_YG, V_ZG,
       V_A11, V_A22, V_A33, V_A44, V_A55, V_A66, V_ZH, V_ZR, V_ZP, V_TSU, V_TSW, V_TYW,
       V_CDX, V_CDY, V_RHO, V_UC, V_DIRC, V_NI, V_NJ, V_WAVES, V_PANELSUM, V_SIDES, V_NK, V_DRIFT, V_CDRIFT, V_HYDRO,
       V_HMODEL, V_B44L, V_B44Q, V_ALIM, V_NP };

/* the vessel's parameter entries, in the order of the enum above */
#define OSOM_VESSEL_PARAM_ENTRIES \
    {"mass", "kg", 2350e3, 0, 1e10, 1, 1, "displacement mass (Table 3.1: 2350 t)"}, \
    {"length", "m", 107.0, 0, 1e4, 1, 1, "hull length (Table 3.1)"}, \
    {"beam", "m", 22.0, 0, 1e4, 1, 1, "hull beam (Table 3.1)"}, \
    {"block_coeff", "-", 0.7, 0, 1, 1, 1, "block coefficient C_b: draft T = m / (rho C_b L B)"}, \
    {"waterplane_coeff", "-", 0.85, 0, 1, 1, 1, "waterplane coefficient C_w: A_wp = C_w L B"}, \
    {"gm_t", "m", 3.0, 0, 1e3, 1, 1, "transverse metacentric height"}, \
    {"gm_l", "m", 400.0, 0, 1e5, 1, 1, "longitudinal metacentric height"}, \
    {"r_xx", "m", 7.7, 0, 1e3, 1, 1, "roll radius of gyration (0.35 B)"}, \
    {"r_yy", "m", 26.75, 0, 1e4, 1, 1, "pitch radius of gyration (0.25 L)"}, \
    {"r_zz", "m", 26.75, 0, 1e4, 1, 1, "yaw radius of gyration (0.25 L)"}, \
    {"x_g", "m", 0.0, -1e4, 1e4, 0, 1, "CG from o_b, forward"}, \
    {"y_g", "m", 0.0, -1e4, 1e4, 0, 1, "CG from o_b, to starboard"}, \
    {"z_g", "m", 0.0, -1e4, 1e4, 0, 1, "CG from o_b, down"}, \
    {"a11", "-", 0.05, 0, 100, 0, 1, "surge added mass / mass"}, \
    {"a22", "-", 0.5, 0, 100, 0, 1, "sway added mass / mass"}, \
    {"a33", "-", 1.0, 0, 100, 0, 1, "heave added mass / mass"}, \
    {"a44", "-", 0.3, 0, 100, 0, 1, "roll added inertia / roll inertia"}, \
    {"a55", "-", 1.0, 0, 100, 0, 1, "pitch added inertia / pitch inertia"}, \
    {"a66", "-", 0.5, 0, 100, 0, 1, "yaw added inertia / yaw inertia"}, \
    {"zeta_heave", "-", 0.1, 0, 10, 0, 1, "linear heave damping, fraction of critical"}, \
    {"zeta_roll", "-", 0.05, 0, 10, 0, 1, "linear roll damping, fraction of critical"}, \
    {"zeta_pitch", "-", 0.1, 0, 10, 0, 1, "linear pitch damping, fraction of critical"}, \
    {"t_surge", "s", 100.0, 0, INFINITY, 1, 1, "surge damping time constant (m + A11) / D11 (inf: none)"}, \
    {"t_sway", "s", 50.0, 0, INFINITY, 1, 1, "sway damping time constant"}, \
    {"t_yaw", "s", 50.0, 0, INFINITY, 1, 1, "yaw damping time constant"}, \
    {"cd_x", "-", 0.5, 0, 100, 0, 1, "surge drag coefficient on B T (eq. 4.11)"}, \
    {"cd_y", "-", 1.0, 0, 100, 0, 1, "sway drag coefficient on L T (and yaw, integrated)"}, \
    {"rho_water", "kg/m^3", 1025.0, 0, 1e5, 1, 1, "sea water density"}, \
    {"current_speed", "m/s", 0.0, 0, 100, 0, 1, "current speed"}, \
    {"current_dir", "rad", 0.0, -1e3, 1e3, 0, 1, "current direction, going-to, from north to east"}, \
    {"panels_x", "-", 20, 1, 1000, 0, 1, "bottom panels along the hull (ni)"}, \
    {"panels_y", "-", 8, 1, 1000, 0, 1, "bottom panels across the hull (nj)"}, \
    {"wave_loads", "-", 1, 0, 1, 0, 1, "1: integrate the sea's pressure over the bottom"}, \
    {"panel_sum", "-", 0, 0, 1, 0, 1, "0: factorised sums with dry-panel correction (point by point for the short waves they cannot hold on a pitched or lifted hull), 1: point by point (same result)"}, \
    {"side_loads", "-", 0, 0, 1, 0, 1, "1: also the hull sides and ends (surge, sway, yaw Froude-Krylov)"}, \
    {"panels_z", "-", 4, 1, 1000, 0, 1, "side panels over the draft"}, \
    {"drift_loads", "-", 0, 0, 1, 0, 1, "1: slowly varying wave drift force (Newman's approximation)"}, \
    {"drift_coeff", "-", 0.5, 0, 1, 0, 1, "drift coefficient: squared reflection coefficient of the hull"}, \
    {"hydrostatics", "-", 1, 0, 1, 0, 1, "1: hydrostatic restoring (0 turns it off, for tests of the free body)"}, \
    {"hydro_model", "-", 0, 0, 1, 0, 1, "0: panels (the thesis: constant added mass, bottom-panel Froude-Krylov), 1: bem " \
     "(Cummins: A_inf, radiation memory, BEM excitation and drift, C of the model's hydro_db; zeta_heave, zeta_roll, " \
     "zeta_pitch, the panels and side_loads unused)"}, \
    {"roll_damping_lin", "N m s/rad", 0.0, 0, 1e15, 0, 1, "added viscous roll damping B44_lin p (both models)"}, \
    {"roll_damping_quad", "N m s^2/rad^2", 0.0, 0, 1e15, 0, 1, "added viscous roll damping B44_quad |p| p (both models)"}, \
    {"angle_limit", "rad", 0.52359877559829887, 0, INFINITY, 1, 1, "largest |phi| and |theta| of the small-angle " \
     "model, a run stops past it (30 deg: there its GM sin(angle) restoring lacks the wall-sided formula's " \
     "BM tan^2(angle)/2, about 5 m for the thesis vessel, over its GM; Rawson & Tupper, Basic Ship Theory, ch. 4; " \
     "inf: no limit)"},

/* the states the small-angle model holds only within vessel.angle_limit:
 * roll and pitch (osom_comp_type.limits); the crane vessel's too        */
#define OSOM_VESSEL_LIMITS {{3, V_ALIM}, {4, V_ALIM}}
#define OSOM_VESSEL_NLIMIT 2

/* eta is slow (periods of seconds: the multirate method's slow part); nu is
 * not: through the crane vessel's shared mass matrix it follows the crane's
 * joint accelerations (integrate_mri.c)                                     */
#define OSOM_VESSEL_STATE_ENTRIES \
    {"N", "m", 1.0, "north position of o_b (midship, centreline, calm waterline) in the earth frame {n} (NED)", 0, 1}, \
    {"E", "m", 1.0, "east position of o_b in {n} (NED)", 0, 1}, \
    {"D", "m", 1e-1, "heave: down position of o_b in {n} (NED, positive down; 0 the calm-water equilibrium)", 0, 1}, \
    {"phi", "rad", 1e-2, "roll (Euler zyx), positive starboard side down", 0, 1}, \
    {"theta", "rad", 1e-2, "pitch (Euler zyx), positive bow up", 0, 1}, \
    {"psi", "rad", 1e-2, "heading (yaw, Euler zyx) from north, positive towards east", 0, 1}, \
    {"u", "m/s", 1e-2, "surge velocity of o_b in the body frame {b} (x forward)"}, \
    {"v", "m/s", 1e-2, "sway velocity of o_b in {b} (y starboard)"}, \
    {"w", "m/s", 1e-2, "heave velocity of o_b in {b} (z down)"}, \
    {"p", "rad/s", 1e-3, "roll rate about x_b"}, \
    {"q", "rad/s", 1e-3, "pitch rate about y_b"}, \
    {"r", "rad/s", 1e-3, "yaw rate about z_b"}

#define OSOM_VESSEL_OUT_ENTRIES \
    {"N", "m", 1.0, "state N (NED)"}, {"E", "m", 1.0, "state E (NED)"}, {"D", "m", 1.0, "state D (NED, down)"}, \
    {"phi", "rad", 1.0, "state phi (roll)"}, {"theta", "rad", 1.0, "state theta (pitch)"}, \
    {"psi", "rad", 1.0, "state psi (heading)"}, {"u", "m/s", 1.0, "state u (surge, {b})"}, \
    {"v", "m/s", 1.0, "state v (sway, {b})"}, {"w", "m/s", 1.0, "state w (heave, {b})"}, \
    {"p", "rad/s", 1.0, "state p (roll rate)"}, {"q", "rad/s", 1.0, "state q (pitch rate)"}, \
    {"r", "rad/s", 1.0, "state r (yaw rate)"}

#define OSOM_VESSEL_INPUT_ENTRIES \
    {"fx", "N", 1e3, "external force at o_b along x_b (forward)"}, \
    {"fy", "N", 1e3, "external force at o_b along y_b (starboard)"}, \
    {"fz", "N", 1e3, "external force at o_b along z_b (down)"}, \
    {"mx", "N m", 1e3, "external moment about x_b (roll)"}, \
    {"my", "N m", 1e3, "external moment about y_b (pitch)"}, \
    {"mz", "N m", 1e3, "external moment about z_b (yaw)"}

/* the rigid-body and hydrodynamic parameters from the component's parameters */
void osom_vessel_from_params(const double *p, osom_vessel_par *v);
/* the same for an evaluation: with hydro_model = 1 (bem) the added mass is
 * the database's A_inf (io->hydro) and the linear heave, roll and pitch
 * damping only roll_damping_lin (radiation damping is the memory's)        */
void osom_vessel_type_par(const osom_io *io, osom_vessel_par *v);
/* the hydrostatic potential energy (J) of the model in use (0 without hydrostatics) */
double osom_vessel_type_potential(const osom_io *io, const osom_vessel_par *v, const double eta[6]);
/* hydro_model = 1 needs the model's database */
int osom_vessel_type_check_hydro(const double *p, const struct osom_hydro_s *h, char *err, size_t n);

/* the vessel's cross-parameter check (with the physical range of the draft)
 * and scratch size (panel points) */
int osom_vessel_type_check(const double *p, char *err, size_t n);
/* the initial pose eta (6) against the small-angle model's validity: the
 * whole bottom wet and above the sea floor at depth (INFINITY: deep) */
int osom_vessel_type_check_pose(const double *p, const double *eta, double depth, char *err, size_t n);
int osom_vessel_type_nwork(const double *p);

/* Right-hand side of the vessel's own loads, f (6) such that, alone,
 * (M_RB + M_A) nu' = f: wave and drift loads (written to tw (6) and fd (2)
 * for the signals), the inputs io->u[0..5], the linked force providers
 * (io->in, `width` per link, the first 6 read), current, damping, Coriolis and restoring.  eta and nu
 * are given (the crane vessel passes zeros for a fixed vessel).  The
 * hydrostatic restoring acts along the body axes, consistent with the
 * linear wave loads on the bottom (vessel.c).                               */
void osom_vessel_type_rhs(const osom_io *io, const osom_vessel_par *v, const double eta[6],
                          const double nu[6], int width, double f[6], double tw[6], double fd[2]);

/* the hull's animation mesh (an osom_body of base/mesh.h) */
int osom_vessel_type_hull_mesh(const double *p, void *body, char *err, size_t n);

#endif
