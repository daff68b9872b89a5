/* crane_type.c - the crane vessel: the 6-DOF vessel, the 3-DOF crane on its
 * deck, the winch, the wire and the payload as ONE component (issue 4; thesis
 * 2.1-2.3, 3.2.2-3.2.4, Appendix E): its tables, checks, start state, bodies
 * and hooks here; its right-hand side in crane_rhs.c (crane_vessel.h). */
/* Why one component: the vessel and the crane share one mass matrix.  With
 * v = [nu; q'] (crane.h) the equations of motion are
 *   (diag(M_RB + M_A, 0) + B(q)) v' = [f_vessel; tau_joint] + J_tip^T F_wire - h(q, v, g_b)
 * where f_vessel is the vessel's own right-hand side (vessel_type.h: waves,
 * drift, current, damping, Coriolis, restoring, inputs and the DP's thrust),
 * B and h the crane links' mass matrix and bias (crane.c: Coriolis,
 * centrifugal and gravity) and F_wire the wire's pull on the jib tip.  The
 * 9x9 system is solved by Cholesky at every evaluation: crane motion moves the
 * vessel and vessel motion moves the crane.  The payload is a point mass in
 * {n} joined to the tip by the elastic wire (wire.h), so the full mass matrix
 * is block diagonal, diag(M_9x9, m_payload I_3, m_node I_3 ...), and only the
 * 9x9 block needs the factorisation.
 *
 * Vessel held fixed (vessel_fixed = 1): eta stays at its initial value, nu = 0,
 * and only the 3x3 joint block B_qq q'' = tau - h_q is solved.
 *
 * Joints: end stops at [q_min, q_max] (stiff spring-dampers that only push,
 * osom_end_stop), joint friction (Coulomb / viscous / Stribeck / LuGre,
 * friction.c), and the OSOM actuation of thesis Figures 3.6-3.7: a reference
 * schedule per joint (linear ramps), a rate-limited first-order reference
 * filter (its speed limit is the joint's speed limit), and PID joint torques
 *   tau_i = kp e + ki int e + kd (r_f' - q_i') + tau_ff,   e = r_f - q_i,
 * saturated at torque_max, with an optional static feed-forward tau_ff (the
 * gravity and wire-load torques at the current pose, gravity_ff = 1).  The
 * input hold (0 by default; 1: the emergency stop of the PID-driven crane)
 * scales every r_f' by 1 - hold, so held the references stand still and the
 * PIDs bring the joints to rest there.
 * External torques (inputs tau1..tau3) add to them; the hydraulic actuators
 * of issue 6 drive the same joint-torque rows.
 *
 * Winch at the jib tip: paid-out length l and its rate are states, driven by
 * a speed schedule plus the input winch_speed with the smooth speed and
 * acceleration limits of wire.h; with ahc = 1 the active heave compensation
 * adds to the command from ahc_t_on (crane_rhs.c: the MRU's delayed tip heave
 * rate as feed-forward, feedback on the payload's depth).  The payload is
 * today's prism (payload_shape = 0) or a box, cylinder or sphere with the
 * DNV-RP-H103 splash-zone loads of splash.h.
 *
 * States (a prefix of the table is used, see osom_crane_vessel_nstates): eta (6), nu (6),
 * q (3), q' (3), r_f (3), int e (3), LuGre z (3); with a payload: l, l',
 * payload position and velocity in {n} (6), the MRU's Pade states (4) and the
 * AHC's depth reference (with ahc = 1 or wire_segments > 1), and 6 per
 * interior wire node.
 * Outputs: eta, nu (for the DP), q, q'.
 *
 * Signals energy / kinetic_energy / potential_energy: the rigid bodies (with
 * the hull's added mass), gravity, hydrostatic restoring and ballast, wire
 * strain and end stops.  Not included: the payload's and wire's buoyancy
 * potential and added-mass energy, so in water they are a bookkeeping aid,
 * conserved only in air.  With vessel_fixed = 1 the vessel's own loads and any
 * linked force provider (a DP) are not applied: the hull does not move.     */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "crane_vessel.h"
#include "base/physics.h"
#include "marine/vessel.h"
#include "marine/vessel_type.h"
#include "marine/waves.h"
#include "wire.h"
#include "crane_mesh.h"

static const osom_param_spec cv_params[] = {
    OSOM_VESSEL_PARAM_ENTRIES
    {"vessel_fixed", "-", 0, 0, 1, 0, 1, "1: the vessel is held at its initial pose (crane on a fixed base)"},
    {"gravity", "m/s^2", 9.81, 0, 100, 0, 1, "gravity on the crane, wire and payload (0 for free-body tests)"},
    {"mount_x", "m", 0.0, -1e4, 1e4, 0, 1, "slew bearing from o_b, forward"},
    {"mount_y", "m", 8.0, -1e4, 1e4, 0, 1, "slew bearing from o_b, to starboard (default 3 m inboard of the side)"},
    {"mount_z", "m", -3.0, -1e4, 1e4, 0, 1, "slew bearing from o_b, down (deck 3 m above the waterline)"},
    {"column_height", "m", 6.0, 0, 1e3, 1, 1, "column height (Appendix E)"},
    {"boom_length", "m", 8.0, 0, 1e3, 1, 1, "boom length (Appendix E)"},
    {"jib_length", "m", 6.0, 0, 1e3, 1, 1, "jib length (Appendix E)"},
    {"column_cog", "m", 3.0, -1e3, 1e3, 0, 1, "column COG above the slew bearing"},
    {"boom_cog", "m", 3.0, -1e3, 1e3, 0, 1, "boom COG from its joint (Appendix E)"},
    {"jib_cog", "m", 2.0, -1e3, 1e3, 0, 1, "jib COG from its joint (Appendix E)"},
    {"column_mass", "kg", 5.5e3, 0, 1e9, 1, 1, "column mass (Appendix E)"},
    {"boom_mass", "kg", 2.5e3, 0, 1e9, 1, 1, "boom mass (Appendix E)"},
    {"jib_mass", "kg", 1.0e3, 0, 1e9, 1, 1, "jib mass (Appendix E)"},
    {"column_radius", "m", 0.6, 0, 1e2, 0, 1, "radius of the solid cylinder that gives the column's inertia"},
    {"boom_radius", "m", 0.3, 0, 1e2, 0, 1, "radius of the solid cylinder that gives the boom's inertia"},
    {"jib_radius", "m", 0.2, 0, 1e2, 0, 1, "radius of the solid cylinder that gives the jib's inertia"},
    {"q1_init", "rad", 0.0, -1e3, 1e3, 0, 1, "initial slew angle (0: boom forward, + towards starboard)"},
    {"q2_init", "rad", 0.0, -1e3, 1e3, 0, 1, "initial boom elevation"},
    {"q3_init", "rad", 0.0, -1e3, 1e3, 0, 1, "initial jib angle relative to the boom"},
    {"q1_min", "rad", -1e3, -1e3, 1e3, 0, 1, "slew end stop, low (-1e3: none)"},
    {"q1_max", "rad", 1e3, -1e3, 1e3, 0, 1, "slew end stop, high (1e3: none)"},
    {"q2_min", "rad", 0.0, -1e3, 1e3, 0, 1, "boom end stop, low (0 deg)"},
    {"q2_max", "rad", 60.0 * DEG, -1e3, 1e3, 0, 1, "boom end stop, high (60 deg)"},
    {"q3_min", "rad", -150.0 * DEG, -1e3, 1e3, 0, 1, "jib end stop, low (-150 deg)"},
    {"q3_max", "rad", 0.0, -1e3, 1e3, 0, 1, "jib end stop, high (0 deg)"},
    {"stop_k", "N m/rad", 1e9, 0, 1e15, 0, 1, "end-stop stiffness"},
    {"stop_c", "N m s/rad", 2e7, 0, 1e15, 0, 1, "end-stop damping (acts only while in the stop)"},
    {"kp1", "N m/rad", 2e7, 0, 1e14, 0, 1, "slew PID: proportional gain"},
    {"kp2", "N m/rad", 2e7, 0, 1e14, 0, 1, "boom PID: proportional gain"},
    {"kp3", "N m/rad", 1e7, 0, 1e14, 0, 1, "jib PID: proportional gain"},
    {"ki1", "N m/(rad s)", 2e6, 0, 1e14, 0, 1, "slew PID: integral gain"},
    {"ki2", "N m/(rad s)", 2e6, 0, 1e14, 0, 1, "boom PID: integral gain"},
    {"ki3", "N m/(rad s)", 1e6, 0, 1e14, 0, 1, "jib PID: integral gain"},
    {"kd1", "N m s/rad", 1e7, 0, 1e14, 0, 1, "slew PID: derivative gain"},
    {"kd2", "N m s/rad", 1e7, 0, 1e14, 0, 1, "boom PID: derivative gain"},
    {"kd3", "N m s/rad", 4e6, 0, 1e14, 0, 1, "jib PID: derivative gain"},
    {"torque_max1", "N m", 1e8, 0, 1e14, 1, 1, "slew torque limit"},
    {"torque_max2", "N m", 1e8, 0, 1e14, 1, 1, "boom torque limit"},
    {"torque_max3", "N m", 1e8, 0, 1e14, 1, 1, "jib torque limit"},
    {"v_max1", "rad/s", 0.1, 0, 1e3, 1, 1, "slew speed limit of the reference", 1},
    {"v_max2", "rad/s", 0.1, 0, 1e3, 1, 1, "boom speed limit of the reference", 1},
    {"v_max3", "rad/s", 0.1, 0, 1e3, 1, 1, "jib speed limit of the reference", 1},
    {"tau_ref", "s", 1.0, 0, 1e4, 1, 1, "reference filter time constant"},
    {"gravity_ff", "-", 1, 0, 1, 0, 1, "1: add the static gravity and wire torques at the current pose"},
    {"actuation", "-", 0, 0, 1, 0, 1, "0: PID joint torques on the schedules; 1: only linked actuators and inputs"},
    OSOM_JOINT_FRICTION_PARAMS("slew_friction", 0.0, 1e4),
    OSOM_JOINT_FRICTION_PARAMS("boom_friction", 0.0, 1e4),
    OSOM_JOINT_FRICTION_PARAMS("jib_friction", 0.0, 1e4),
    {"payload", "-", 1, 0, 1, 0, 1, "1: winch, wire and payload at the jib tip"},
    {"wire_length", "m", 10.0, 0, 1e5, 1, 1, "initial paid-out wire length"},
    {"wire_min_length", "m", 1.0, 0, 1e5, 1, 1, "the winch stops hauling in smoothly near this length"},
    {"wire_segments", "-", 1, 1, CV_MAXSEG, 0, 1, "lumped wire segments (n - 1 interior nodes)"},
    {"wire_ea", "N", 5e8, 0, 1e14, 1, 1, "axial stiffness EA"},
    {"wire_c", "N s", 5e6, 0, 1e14, 0, 1, "damping on the strain rate"},
    {"wire_mu", "kg/m", 10.0, 0, 1e5, 0, 1, "wire mass per length (interior nodes; > 0 when n > 1)"},
    {"wire_area", "m^2", 1.3e-3, 0, 1e3, 0, 1, "wire displaced volume per length (buoyancy)"},
    {"wire_cd_d", "m", 0.05, 0, 1e3, 0, 1, "wire drag coefficient times diameter"},
    {"wire_t_smooth", "N", 0.0, 0, 1e9, 0, 1, "0: tension max(0, T); > 0: smooth width of the slack law"},
    {"winch_v_max", "m/s", 1.0, 0, 1e3, 1, 1, "winch speed limit", 1},
    {"winch_a_max", "m/s^2", 0.5, 0, 1e3, 1, 1, "winch acceleration limit", 1},
    {"winch_tau", "s", 0.5, 0, 1e4, 1, 1, "winch speed response time constant", 1},
    {"payload_mass", "kg", 20e3, 0, 1e9, 1, 1, "payload mass"},
    {"payload_volume", "m^3", 2.5, 0, 1e6, 0, 1, "payload volume (buoyancy, added mass)"},
    {"payload_height", "m", 2.0, 0, 1e3, 0, 1, "payload height (splash-zone ramp)"},
    {"payload_cd", "-", 1.0, 0, 100, 0, 1, "payload drag coefficient"},
    {"payload_area", "m^2", 4.0, 0, 1e6, 0, 1, "payload drag area"},
    {"payload_ca", "-", 1.0, 0, 100, 0, 1, "payload added-mass coefficient (rho Ca V)"},
    {"start_static", "-", 1, 0, 1, 0, 1, "1: start in static equilibrium (heave, heel, trim; hanging payload)"},
    {"ballast", "-", 1, 0, 1, 0, 1, "1: the calm-water draft carries the crane and payload weight (a vertical buoyancy at o_b)"},
    {"payload_shape", "-", 0, 0, OSOM_SHAPE_N - 1, 0, 1, "0: prism (payload_volume, _height, _ca, _area); DNV-RP-H103 "
     "splash-zone loads on 1: box, 2: vertical cylinder, 3: horizontal cylinder, 4: sphere (splash.h)"},
    {"payload_length", "m", 2.0, 0, 1e3, 1, 1, "box length, horizontal cylinder length (shapes 1, 3)"},
    {"payload_width", "m", 2.0, 0, 1e3, 1, 1, "box width, vertical cylinder diameter (shapes 1, 2); height: "
     "payload_height (the diameter of shapes 3, 4)"},
    {"payload_cs", "-", 0.0, 0, 100, 0, 1, "slamming coefficient C_s (0: DNV-RP-H103 4.3's slamming minimum, 3 for the "
     "horizontal cylinder, 5 otherwise); never below the momentum term's"},
    {"payload_ce", "-", 0.0, 0, 100, 0, 1, "water-exit suction coefficient (0: none)"},
    {"ahc", "-", 0, 0, 1, 0, 1, "1: active heave compensation of the winch from the MRU (from ahc_t_on)"},
    {"ahc_kp", "1/s", 0.1, 0, 100, 0, 1, "AHC feedback gain on the payload's depth error (m/s per m)"},
    {"ahc_t_on", "s", 0.0, 0, 1e9, 0, 1, "time the AHC switches on (before: the winch follows its schedule)"},
    {"mru_delay", "s", 0.0, 0, 10, 0, 1, "MRU measurement delay (a 2nd-order Pade approximation, 2 states per signal)"},
    {"mru_rate", "Hz", 0.0, 0, 1e4, 0, 1, "MRU sample rate (0: continuous); the zero-order hold adds 1/(2 rate) to the delay"},
    {"mru_noise_z", "m", 0.0, 0, 10, 0, 1, "MRU heave noise (standard deviation, held per sample; needs mru_rate)"},
    {"mru_noise_w", "m/s", 0.0, 0, 10, 0, 1, "MRU heave-rate noise (standard deviation, held per sample; needs mru_rate)"},
    {"mru_bias_z", "m", 0.0, -100, 100, 0, 1, "MRU heave bias"},
    {"mru_bias_w", "m/s", 0.0, -10, 10, 0, 1, "MRU heave-rate bias"},
    {"mru_seed", "-", 0.0, 0, 9007199254740992.0, 0, 1, "seed of the MRU noise (osom's SplitMix64)"},
    {"winch_drive", "-", 0, 0, 1, 0, 1, "0: the ideal winch (winch_v_max, _a_max, _tau); 1: a linked hydraulic winch "
     "(type winch) drives the drum: l'' = (T + f_winch) / m_winch"},
    {"phc", "-", 0, 0, 1, 0, 1, "1: a passive heave compensator in the wire path (a cylinder on a gas accumulator, phc.h)"},
    {"phc_area", "m^2", 0.05, 0, 100, 1, 1, "compensator's piston area"},
    {"phc_gas_volume", "m^3", 0.5, 0, 1e4, 1, 1, "its accumulator's gas volume with the rod retracted (s = 0)"},
    {"phc_p0", "Pa", 30e5, 0, 1e9, 1, 1, "its gas pressure with the rod retracted (absolute)"},
    {"phc_n", "-", 1.2, 1, 2, 0, 1, "polytropic exponent of the gas (1 isothermal, 1.4 adiabatic)"},
    {"phc_stroke", "m", 3.0, 0, 100, 1, 1, "compensator's stroke"},
    {"phc_mass", "kg", 500.0, 0, 1e7, 1, 1, "its rod and sheave mass"},
    {"phc_damping", "N s/m", 1e4, 0, 1e12, 0, 1, "its viscous damping"},
    {"phc_friction", "N", 0.0, 0, 1e9, 0, 1, "its Coulomb friction (smoothed over 0.01 m/s)"},
    {"phc_k_stop", "N/m", 1e8, 0, 1e14, 1, 1, "stiffness of its end stops at 0 and the stroke"},
    {"phc_c_stop", "N s/m", 1e6, 0, 1e12, 0, 1, "damping of its end stops"},
    {"q1_t", "s", 0.0, 0, 1e9, 0, OSOM_MAX_ARRAY, "slew reference breakpoint times"},
    {"q1_x", "rad", 0.0, -1e3, 1e3, 0, OSOM_MAX_ARRAY, "slew reference breakpoint angles (linear ramps)"},
    {"q2_t", "s", 0.0, 0, 1e9, 0, OSOM_MAX_ARRAY, "boom reference breakpoint times"},
    {"q2_x", "rad", 0.0, -1e3, 1e3, 0, OSOM_MAX_ARRAY, "boom reference breakpoint angles"},
    {"q3_t", "s", 0.0, 0, 1e9, 0, OSOM_MAX_ARRAY, "jib reference breakpoint times"},
    {"q3_x", "rad", 0.0, -1e3, 1e3, 0, OSOM_MAX_ARRAY, "jib reference breakpoint angles"},
    {"winch_t", "s", 0.0, 0, 1e9, 0, OSOM_MAX_ARRAY, "winch speed breakpoint times"},
    {"winch_v", "m/s", 0.0, -1e3, 1e3, 0, OSOM_MAX_ARRAY, "winch speed breakpoints (+ pays out; linear ramps)"},
    {"column_inertia", "kg m^2", 0.0, 0, 1e12, 0, 3, "optional [Ixx, Iyy, Izz] about the COG in link axes"},
    {"boom_inertia", "kg m^2", 0.0, 0, 1e12, 0, 3, "optional [Ixx, Iyy, Izz] of the boom"},
    {"jib_inertia", "kg m^2", 0.0, 0, 1e12, 0, 3, "optional [Ixx, Iyy, Izz] of the jib"},
};
#define CV_NP ((int)(sizeof cv_params / sizeof cv_params[0]))

/* interior wire node k (1 .. wire_segments - 1, counted from the crane tip):
 * one doc for the family */
#define NODE_STATES(k) \
    {"wire" #k "_N", "m", 1.0, "interior wire node k (counted from the crane tip) north position in {n}"}, \
    {"wire" #k "_E", "m", 1.0, "interior wire node k east position in {n}"}, \
    {"wire" #k "_D", "m", 1.0, "interior wire node k down position in {n} (NED, positive down)"}, \
    {"wire" #k "_vN", "m/s", 1e-1, "interior wire node k north velocity in {n}"}, \
    {"wire" #k "_vE", "m/s", 1e-1, "interior wire node k east velocity in {n}"}, \
    {"wire" #k "_vD", "m/s", 1e-1, "interior wire node k down velocity in {n}"}
static const osom_var_spec cv_states[] = {
    OSOM_VESSEL_STATE_ENTRIES,
    {"q1", "rad", 1e-1, "slew angle about z_b, positive from the bow towards starboard (0: boom forward)"},
    {"q2", "rad", 1e-1, "boom elevation above the deck plane, positive up"},
    {"q3", "rad", 1e-1, "jib angle relative to the boom, 0 straight on, negative folds down"},
    {"q1_dot", "rad/s", 1e-2, "slew rate dq1/dt"}, {"q2_dot", "rad/s", 1e-2, "boom rate dq2/dt"},
    {"q3_dot", "rad/s", 1e-2, "jib rate dq3/dt"},
    {"q1_ref_f", "rad", 1e-1, "slew reference q1_ref through the rate-limited reference filter (tau_ref, v_max1; stopped on hold)"},
    {"q2_ref_f", "rad", 1e-1, "boom reference q2_ref through the rate-limited reference filter"},
    {"q3_ref_f", "rad", 1e-1, "jib reference q3_ref through the rate-limited reference filter"},
    {"q1_int", "rad s", 1e-1, "integral of the slew PID error q1_ref_f - q1 (held while the torque is clipped at torque_max1 the way the error pushes; 0 with ki1 = 0 or actuation = 1)"},
    {"q2_int", "rad s", 1e-1, "integral of the boom PID error q2_ref_f - q2"},
    {"q3_int", "rad s", 1e-1, "integral of the jib PID error q3_ref_f - q3"},
    {"z1", "rad", 1e-6, "LuGre friction bristle deflection of the slew joint"},
    {"z2", "rad", 1e-6, "LuGre friction bristle deflection of the boom joint"},
    {"z3", "rad", 1e-6, "LuGre friction bristle deflection of the jib joint"},
    {"wire_length", "m", 1.0, "paid-out wire length l at the winch (with phc the wire below is l + phc_stroke)"},
    {"wire_speed", "m/s", 1e-1, "winch speed dl/dt, positive paying out"},
    {"payload_N", "m", 1.0, "payload north position in {n}"}, {"payload_E", "m", 1.0, "payload east position in {n}"},
    {"payload_D", "m", 1.0, "payload down position in {n} (NED, positive down)"},
    {"payload_vN", "m/s", 1e-1, "payload north velocity in {n}"}, {"payload_vE", "m/s", 1e-1, "payload east velocity in {n}"},
    {"payload_vD", "m/s", 1e-1, "payload down velocity in {n}"},
    {"mru_z_pade1", "m", 1.0, "MRU delay (2nd-order Pade) state x1 of the tip heave tip_D"},
    {"mru_z_pade2", "m/s", 1e-1, "MRU delay (2nd-order Pade) state x2 = dx1/dt of the tip heave"},
    {"mru_w_pade1", "m/s", 1e-1, "MRU delay (2nd-order Pade) state x1 of the tip heave rate"},
    {"mru_w_pade2", "m/s^2", 1e-1, "MRU delay (2nd-order Pade) state x2 = dx1/dt of the tip heave rate"},
    {"ahc_ref", "m", 1.0, "AHC reference for the payload depth estimate mru_z + wire length (+ phc_stroke with phc): tracks the estimate before ahc_t_on, then moves at the winch schedule's speed plus the input winch_speed"},
    {"phc_stroke", "m", 1.0, "passive heave compensator rod stroke s in [0, stroke], paying out wire"},
    {"phc_speed", "m/s", 1e-1, "passive heave compensator stroke rate ds/dt"},
    NODE_STATES(1), NODE_STATES(2), NODE_STATES(3), NODE_STATES(4), NODE_STATES(5),
    NODE_STATES(6), NODE_STATES(7), NODE_STATES(8), NODE_STATES(9), NODE_STATES(10),
    NODE_STATES(11), NODE_STATES(12), NODE_STATES(13), NODE_STATES(14), NODE_STATES(15),
};
_Static_assert(sizeof cv_states / sizeof cv_states[0] == CV_NX_MAX, "state table");


static const osom_var_spec cv_signals[] = {
    {"tip_x", "m", 1.0, "jib tip position in the body frame {b}, x forward from o_b"},
    {"tip_y", "m", 1.0, "jib tip position in {b}, y starboard"},
    {"tip_z", "m", 1.0, "jib tip position in {b}, z down (negative above the waterline)"},
    {"tip_N", "m", 1.0, "jib tip north position in {n}"}, {"tip_E", "m", 1.0, "jib tip east position in {n}"},
    {"tip_D", "m", 1.0, "jib tip down position in {n} (NED, positive down)"},
    {"tension", "N", 1e3, "wire tension of the top segment (at the tip): the hook load"},
    {"tension_max", "N", 1e3, "largest tension over the wire's segments"},
    {"hook_N", "N", 1e3, "force of the wire on the crane tip, north component in {n}"},
    {"hook_E", "N", 1e3, "force of the wire on the crane tip, east component in {n}"},
    {"hook_D", "N", 1e3, "force of the wire on the crane tip, down component in {n} (positive: pulls the tip down)"},
    {"slack", "-", 1.0, "number of slack wire segments (0: the whole wire is taut)"},
    {"submerged", "-", 1.0, "submerged fraction of the payload, 0 (dry) to 1"},
    {"stretch", "m", 1e-3, "sum of the segment lengths minus the unstretched wire length"},
    {"tau1", "N m", 1e3, "drive torque on the slew joint: the PID's (with gravity_ff, clipped at torque_max1; 0 with actuation = 1) + input tau1 + linked actuators' torques; friction and end stop not included"},
    {"tau2", "N m", 1e3, "drive torque on the boom joint: the PID's + input tau2 + linked actuators' torques (as tau1)"},
    {"tau3", "N m", 1e3, "drive torque on the jib joint: the PID's + input tau3 + linked actuators' torques (as tau1)"},
    {"q1_ref", "rad", 1.0, "slew reference of the schedule (linear ramps; q1_init before its first breakpoint), before the filter"},
    {"q2_ref", "rad", 1.0, "boom reference of the schedule, before the filter"},
    {"q3_ref", "rad", 1.0, "jib reference of the schedule, before the filter"},
    {"t_friction1", "N m", 1e3, "slew joint friction torque, subtracted from tau1"},
    {"t_friction2", "N m", 1e3, "boom joint friction torque, subtracted from tau2"},
    {"t_friction3", "N m", 1e3, "jib joint friction torque, subtracted from tau3"},
    {"t_stop1", "N m", 1e3, "slew end-stop torque (positive pushes q1 up, at q1 < q1_min)"},
    {"t_stop2", "N m", 1e3, "boom end-stop torque (positive pushes q2 up)"},
    {"t_stop3", "N m", 1e3, "jib end-stop torque (positive pushes q3 up)"},
    {"kinetic_energy", "J", 1e3, "kinetic energy of hull (with added mass), crane links, wire nodes and payload"},
    {"potential_energy", "J", 1e3, "hydrostatics and ballast, gravity of links, nodes and payload, wire strain, end stops (not buoyancy)"},
    {"energy", "J", 1e3, "kinetic_energy + potential_energy: conserved only in air without losses"},
    {"momentum_N", "N s", 1e3, "linear momentum of hull (with added mass), crane, wire nodes and payload, north in {n}"},
    {"momentum_E", "N s", 1e3, "linear momentum, east in {n}"},
    {"momentum_D", "N s", 1e3, "linear momentum, down in {n}"},
    {"ang_momentum_N", "N m s", 1e3, "angular momentum about the origin of {n}, north component"},
    {"ang_momentum_E", "N m s", 1e3, "angular momentum about the origin of {n}, east component"},
    {"ang_momentum_D", "N m s", 1e3, "angular momentum about the origin of {n}, down component"},
    {"crane_fx", "N", 1e3, "the crane's load on the hull at o_b along x_b (the foundation load with vessel_fixed)"},
    {"crane_fy", "N", 1e3, "the crane's load on the hull at o_b along y_b"},
    {"crane_fz", "N", 1e3, "the crane's load on the hull at o_b along z_b (down)"},
    {"crane_mx", "N m", 1e3, "the crane's moment on the hull about x_b at o_b"},
    {"crane_my", "N m", 1e3, "the crane's moment on the hull about y_b at o_b"},
    {"crane_mz", "N m", 1e3, "the crane's moment on the hull about z_b at o_b"},
    {"fx_wave", "N", 1e3, "first-order wave force on the hull at o_b along x_b (0 with vessel_fixed)"},
    {"fy_wave", "N", 1e3, "first-order wave force along y_b"},
    {"fz_wave", "N", 1e3, "first-order wave force along z_b (down); with hydro_model = 1 and drift_loads = 1 the database's mean drift heave part is added"},
    {"mx_wave", "N m", 1e3, "first-order wave moment about x_b (with the database's mean drift part, as fz_wave)"},
    {"my_wave", "N m", 1e3, "first-order wave moment about y_b (with the database's mean drift part, as fz_wave)"},
    {"mz_wave", "N m", 1e3, "first-order wave moment about z_b (with the database's mean drift part, as fz_wave)"},
    {"sea_elevation", "m", 1.0, "sea surface elevation at the vessel's N, E (positive up)"},
    {"draft", "m", 1.0, "calm-water draft, mass / (rho C_b L B) (a constant)"},
    {"payload_submergence", "m", 1.0, "depth of the payload's lowest point below the local sea surface (negative: above it)"},
    {"payload_submerged_volume", "m^3", 1.0, "payload's submerged volume"},
    {"payload_added_mass", "kg", 1e3, "payload's added mass at its current submergence"},
    {"payload_f_buoy", "N", 1e3, "buoyancy on the payload, positive up"},
    {"payload_f_slam", "N", 1e3, "slamming force on water entry, positive up (payload_shape > 0; else 0)"},
    {"payload_f_exit", "N", 1e3, "water-exit suction force, positive down (payload_shape > 0; else 0)"},
    {"payload_f_drag", "N", 1e3, "vertical drag on the payload, positive up"},
    {"wire_v_snap", "m/s", 1e-1, "elongation rate of the top segment (its length rate less the unstretched rate): the re-tension speed (DNV-RP-H103 4.7)"},
    {"mru_z", "m", 1.0, "tip heave (down in {n}) as the MRU measures it: delayed, biased, noisy (0 unless ahc)"},
    {"mru_w", "m/s", 1e-1, "tip heave rate as the MRU measures it (0 unless ahc)"},
    {"winch_cmd", "m/s", 1e-1, "winch speed command: schedule + input winch_speed (+ AHC terms), faded hauling in near wire_min_length; positive paying out"},
    {"ahc_error", "m", 1.0, "AHC depth error, ahc_ref - (mru_z + wire length) (0 unless ahc)"},
};
_Static_assert(sizeof cv_signals / sizeof cv_signals[0] == G_NSIG, "signal table");

static const osom_var_spec cv_outs[] = {
    OSOM_VESSEL_OUT_ENTRIES,
    {"q1", "rad", 1.0, "slew angle (state q1)"}, {"q2", "rad", 1.0, "boom angle (state q2)"},
    {"q3", "rad", 1.0, "jib angle (state q3)"},
    {"q1_dot", "rad/s", 1.0, "slew rate (state q1_dot)"}, {"q2_dot", "rad/s", 1.0, "boom rate (state q2_dot)"},
    {"q3_dot", "rad/s", 1.0, "jib rate (state q3_dot)"},
    {"wire_length", "m", 1.0, "paid-out wire length at the winch (state wire_length; 0 without a payload)"},
    {"wire_speed", "m/s", 1.0, "winch speed, positive paying out (0 without a payload)"},
    {"winch_cmd", "m/s", 1.0, "winch speed command for a linked hydraulic winch (winch_drive = 1; else 0)"},
};
_Static_assert(sizeof cv_outs / sizeof cv_outs[0] == CV_NOUT, "output table");
static const osom_var_spec cv_inputs[] = {
    OSOM_VESSEL_INPUT_ENTRIES,
    {"tau1", "N m", 1e3, "external torque on the slew joint, added to its drive torque"},
    {"tau2", "N m", 1e3, "external torque on the boom joint"},
    {"tau3", "N m", 1e3, "external torque on the jib joint"},
    {"winch_speed", "m/s", 1.0, "winch speed added to the schedule's, positive paying out"},
    {"hold", "-", 1.0, "1: the joints' reference filters stopped (emergency stop)", 0, 0, 0.0, 1.0},
};

extern const osom_comp_type osom_type_crane_vessel;

static int cv_check(const double *p, char *err, size_t n)
{
    /* the enum above must follow the table: a cheap guard on its three joints */
    const osom_comp_type *T = &osom_type_crane_vessel;
    if (osom_param_offset(T, osom_param_index(T, "ballast")) != CV_BALLAST ||
        osom_param_offset(T, osom_param_index(T, "q1_t")) != O_Q1T ||
        osom_param_offset(T, osom_param_index(T, "jib_inertia")) != O_I2 || osom_param_size(T) != O_I2 + 4) {
        snprintf(err, n, "internal error: the crane_vessel parameter table and its indices disagree");
        return -1;
    }
    if (osom_vessel_type_check(p, err, n)) return -1;
    osom_crane_par c;
    osom_crane_vessel_crane_par(p, &c);
    if (osom_crane_check(&c, err, n)) return -1;
    static const char *jn[3] = {"q1", "q2", "q3"};
    for (int i = 0; i < 3; i++) {
        double lo = p[CV_Q1MIN + 2 * i], hi = p[CV_Q1MAX + 2 * i], q0 = p[CV_Q10 + i];
        if (!(lo < hi)) {
            snprintf(err, n, "joint limits inverted: %s_min = %g rad must be below %s_max = %g rad",
                     jn[i], lo, jn[i], hi);
            return -1;
        }
        if (q0 < lo || q0 > hi) {
            snprintf(err, n, "%s_init = %g rad is outside the joint limits [%s_min, %s_max] = [%g, %g] rad",
                     jn[i], q0, jn[i], jn[i], lo, hi);
            return -1;
        }
        const int ot[3] = {O_Q1T, O_Q2T, O_Q3T};
        char tn[8], xn[8];
        snprintf(tn, sizeof tn, "%s_t", jn[i]);
        snprintf(xn, sizeof xn, "%s_x", jn[i]);
        if (osom_schedule_check(p + ot[i], tn, p + ot[i] + CV_ARR, xn, err, n)) return -1;
        for (int k = 0; k < (int)p[ot[i] + CV_ARR]; k++) {
            double r = p[ot[i] + CV_ARR + 1 + k];
            if (r < lo || r > hi) {
                snprintf(err, n, "%s_x[%d] = %g rad is outside the joint limits [%s_min, %s_max] = [%g, %g] rad",
                         jn[i], k, r, jn[i], jn[i], lo, hi);
                return -1;
            }
        }
        const int oi[3] = {O_I0, O_I1, O_I2};
        static const char *ln[3] = {"column", "boom", "jib"};
        int ni = (int)p[oi[i]];
        if (ni != 0 && ni != 3) {
            snprintf(err, n, "%s_inertia takes 3 numbers [Ixx, Iyy, Izz] (or none), got %d", ln[i], ni);
            return -1;
        }
    }
    if (osom_schedule_check(p + O_WT, "winch_t", p + O_WV, "winch_v", err, n)) return -1;
    static const struct { int i; const char *name; } flags[] = {
        {CV_FIXED, "vessel_fixed"}, {CV_GFF, "gravity_ff"}, {CV_ACT, "actuation"}, {CV_PAYLOAD, "payload"}, {CV_STATIC, "start_static"},
        {CV_BALLAST, "ballast"}, {CV_AHC, "ahc"}, {CV_WDRIVE, "winch_drive"}, {CV_PHC, "phc"}, {V_HYDRO, "hydrostatics"}, {V_WAVES, "wave_loads"}, {V_SIDES, "side_loads"},
        {V_DRIFT, "drift_loads"}, {V_PANELSUM, "panel_sum"}};
    for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++)
        if (p[flags[k].i] != 0.0 && p[flags[k].i] != 1.0) {
            snprintf(err, n, "%s = %g is a switch: allowed 0 or 1", flags[k].name, p[flags[k].i]);
            return -1;
        }
    if (p[CV_PAYLOAD] == 0.0 && (int)p[O_WT] > 0) {
        snprintf(err, n, "winch_t/winch_v schedule given but payload = 0 (no winch): set payload = 1 or drop the schedule");
        return -1;
    }
    /* the wire's retardation time c / EA: steel rope's is of the order 0.01 s (the
     * default's); beyond a second the dashpot, not the rope, sets the tension
     * T = max(0, EA eps + c deps/dt), which then goes slack and taut again on every
     * small motion: osom_crane with wire_c = 1e14 N s on EA = 5e8 N (2e5 s) needed
     * steps of 2e-8 s and a Newton failure every third step (42 s of wall time for
     * 0.3 s), where 1e13 N s and EA = c = 1e14 ran at once */
    if (p[CV_PAYLOAD] != 0.0 && p[CV_WC] > p[CV_WEA] * 1.0) {
        snprintf(err, n, "wire_c = %g N s is out of range for wire_ea = %g N: allowed [0, %g] N s, the wire's "
                 "retardation time wire_c / wire_ea at most 1 s (steel rope about 0.01 s; beyond, the tension is "
                 "a dashpot's, switching slack and taut on every small motion)", p[CV_WC], p[CV_WEA], p[CV_WEA]);
        return -1;
    }
    if (p[CV_PAYLOAD] != 0.0 && p[CV_WL] < p[CV_WLMIN]) {
        snprintf(err, n, "wire_length = %g m is below wire_min_length = %g m: allowed wire_length >= wire_min_length",
                 p[CV_WL], p[CV_WLMIN]);
        return -1;
    }
    if (p[CV_SHAPE] != floor(p[CV_SHAPE])) {
        snprintf(err, n, "payload_shape must be a whole number in [0, %d] (0 prism, 1 box, 2 vertical cylinder, "
                 "3 horizontal cylinder, 4 sphere), got %g", OSOM_SHAPE_N - 1, p[CV_SHAPE]);
        return -1;
    }
    if (p[CV_MSEED] != floor(p[CV_MSEED])) {
        snprintf(err, n, "mru_seed must be a whole number, got %g", p[CV_MSEED]);
        return -1;
    }
    if ((p[CV_MNZ] > 0.0 || p[CV_MNW] > 0.0) && !(p[CV_MRATE] > 0.0)) {
        snprintf(err, n, "mru_noise_z = %g m, mru_noise_w = %g m/s are held per sample: they need mru_rate > 0 Hz "
                 "(got %g)", p[CV_MNZ], p[CV_MNW], p[CV_MRATE]);
        return -1;
    }
    if (p[CV_WDRIVE] != 0.0 && p[CV_PAYLOAD] == 0.0) {
        snprintf(err, n, "winch_drive = 1 drives the winch's drum, but payload = 0 (no winch): set payload = 1");
        return -1;
    }
    if (p[CV_PHC] != 0.0 && p[CV_PAYLOAD] == 0.0) {
        snprintf(err, n, "phc = 1 compensates passively in the wire path: it needs payload = 1 (got payload = %g)",
                 p[CV_PAYLOAD]);
        return -1;
    }
    if (p[CV_PHC] != 0.0 && !(p[CV_PHCV0] > p[CV_PHCA] * p[CV_PHCS])) {
        snprintf(err, n, "phc_gas_volume = %g m^3 must exceed phc_area * phc_stroke = %g m^3 (the stroke would "
                 "compress all the gas)", p[CV_PHCV0], p[CV_PHCA] * p[CV_PHCS]);
        return -1;
    }
    if (p[CV_AHC] != 0.0 && p[CV_PAYLOAD] == 0.0) {
        snprintf(err, n, "ahc = 1 compensates the winch, but payload = 0 (no winch): set payload = 1");
        return -1;
    }
    if (p[CV_WN] != floor(p[CV_WN])) {
        snprintf(err, n, "wire_segments must be a whole number in [1, %d], got %g", CV_MAXSEG, p[CV_WN]);
        return -1;
    }
    if (p[CV_PAYLOAD] != 0.0 && p[CV_WN] > 1 && !(p[CV_WMU] > 0.0)) {
        snprintf(err, n, "wire_mu = %g kg/m must be > 0 when wire_segments = %g > 1 (interior nodes need mass)",
                 p[CV_WMU], p[CV_WN]);
        return -1;
    }
    return 0;
}

/* the vessel's, the ballast's two (ballast_force) and the kinematics kept for eval */
static int cv_nwork(const double *p) { return osom_vessel_type_nwork(p) + 2 + osom_crane_vessel_nwork_kin(p); }

static void cv_init(const double *p, double *x)
{
    int nx = osom_crane_vessel_nstates(p);
    for (int i = 0; i < nx; i++) x[i] = 0.0;
    for (int i = 0; i < 3; i++) { x[S_Q + i] = p[CV_Q10 + i]; x[S_RF + i] = p[CV_Q10 + i]; }
    if (p[CV_PAYLOAD] != 0.0) x[S_L] = p[CV_WL];
}

/* The start state around the user's initial values.  Static equilibrium in
 * calm water (start_static = 1, hull free, hydrostatics on): the heave, heel
 * and trim at which the restoring balances the crane's and payload's weight,
 *   rho g A_wp D = Z,  rho g V GM_T sin(phi) = K,  rho g V GM_L sin(theta) = M,
 * with Z, K, M the body-frame load and moments about o_b of the weights, the
 * hook load and the ballast, iterated since they depend on the attitude; and
 * the payload and wire nodes hanging still below the tip.  States the user
 * set are kept.                                                             */
static int cv_settle(const double *p, double *x, const unsigned char *set, char *err, size_t n)
{
    static const char *jn[3] = {"q1", "q2", "q3"};
    for (int i = 0; i < 3; i++)
        if (set[S_Q + i]) {
            snprintf(err, n, "set the initial joint angle with the parameter %s_init, not the state %s "
                     "(the reference schedule starts from it)", jn[i], jn[i]);
            return -1;
        }
    int payload = p[CV_PAYLOAD] != 0.0;
    if (payload && set[S_L]) {
        snprintf(err, n, "set the initial wire length with the parameter wire_length, not the state");
        return -1;
    }
    osom_crane_par c;
    osom_crane_vessel_crane_par(p, &c);
    osom_vessel_par v;
    osom_vessel_from_params(p, &v);
    int iters = (p[CV_STATIC] != 0.0 && p[CV_FIXED] == 0.0 && p[V_HYDRO] != 0.0) ? 60 : 0;
    int place = payload && !(set[S_PX] || set[S_PX + 1] || set[S_PX + 2]);
    double fb = osom_crane_vessel_ballast(p), T = 0.0;
    for (int it = 0; it < iters; it++) {
        double R[9], rt[3], tip[3], vt[3], J[27], v9[9] = {0}, Q[9] = {0}, h[9];
        osom_crane_pose P[3];
        osom_rot_zyx(x + S_ETA + 3, R);
        osom_crane_poses(&c, x + S_Q, P);
        osom_crane_vessel_tip(&c, x, R, P, v9, rt, tip, vt, J);
        if (payload) {
            T = osom_crane_vessel_hang(p, &c, x, place);
            if (T > 0.0) {
                double fn[3] = {0, 0, T}, fbd[3];
                for (int i = 0; i < 3; i++) fbd[i] = R[i] * fn[0] + R[3 + i] * fn[1] + R[6 + i] * fn[2];
                osom_crane_point_force_T(P, 2, rt, fbd, Q);
            }
        }
        double zero[6] = {0}, qd0[3] = {0}, gb[3] = {R[6] * p[CV_GRAV], R[7] * p[CV_GRAV], R[8] * p[CV_GRAV]};
        osom_crane_bias_T(&c, P, zero, qd0, gb, h);
        double rg = v.rho * v.g;
        double fzb = Q[2] - h[2] - fb * R[8];              /* heave restoring acts along z_b */
        double s4 = (Q[3] - h[3]) / (rg * v.V * v.GM_T), s5 = (Q[4] - h[4]) / (rg * v.V * v.GM_L);
        if (fabs(s4) > 0.3 || fabs(s5) > 0.3) {
            snprintf(err, n, "the static start heels the hull by asin(%.3g) and trims it by asin(%.3g), beyond the "
                     "small-angle hydrostatics (|sin| <= 0.3): lighter payload_mass (%g kg), less outreach "
                     "(q1_init, q2_init, q3_init) or a larger gm_t", s4, s5, p[CV_PM]);
            return -1;
        }
        if (!set[S_ETA + 2]) x[S_ETA + 2] = fzb / (rg * v.A_wp);
        if (!set[S_ETA + 3]) x[S_ETA + 3] = asin(s4);
        if (!set[S_ETA + 4]) x[S_ETA + 4] = asin(s5);
    }
    if (payload && p[CV_PHC] != 0.0 && !set[S_PHC]) {
        /* the compensator's static stroke under the hanging load: the gas force
         * (and an end stop's spring, osom_phc_static_stroke) equals the top tension
         * and the rod's weight (the hang depends on l + s) */
        osom_phc_par ph;
        osom_crane_vessel_phc_par(p, &ph);
        x[S_PHC] = 0.5 * ph.stroke;
        for (int it = 0; it < 4; it++) {
            double t0 = osom_crane_vessel_hang(p, &c, x, place);
            if (t0 > 0.0) x[S_PHC] = osom_phc_static_stroke(&ph, t0 + ph.mass * p[CV_GRAV]);
        }
    }
    if (payload) {
        T = osom_crane_vessel_hang(p, &c, x, place);
        if (!(T > 0.0) && p[CV_GRAV] > 0.0) {
            double vol = p[CV_PV];
            if (p[CV_SHAPE] != 0.0) {
                osom_splash_par sp;
                osom_crane_vessel_splash_par(p, &sp);
                vol = osom_splash_volume(&sp);
            }
            snprintf(err, n, "the payload floats (%s %g m^3 times rho_water %g kg/m^3 is at least "
                     "payload_mass %g kg, or the wire's buoyancy wins): no taut start; allowed payload_mass > "
                     "rho_water * volume", p[CV_SHAPE] != 0.0 ? "the volume of payload_shape's "
                     "payload_length x payload_width x payload_height" : "payload_volume", vol, p[V_RHO], p[CV_PM]);
            return -1;
        }
    }
    for (int i = 0; i < 3; i++)
        if (!set[S_RF + i]) x[S_RF + i] = x[S_Q + i];
    if (payload && p[CV_AHC] != 0.0) {
        /* the MRU's delay states at rest on the start tip, the AHC's depth
         * reference on the start estimate, z + l (+ the stroke with phc = 1;
         * no error at the start) */
        double R[9], rt[3], tip[3], vt[3], J[27], v9[9] = {0};
        osom_crane_pose P[3];
        osom_rot_zyx(x + S_ETA + 3, R);
        osom_crane_poses(&c, x + S_Q, P);
        osom_crane_vessel_tip(&c, x, R, P, v9, rt, tip, vt, J);
        if (!set[S_MRU]) x[S_MRU] = tip[2];
        if (!set[S_AREF]) x[S_AREF] = tip[2] + p[CV_MBZ] + osom_crane_vessel_wire_length(p, x);
    }
    return 0;
}

static int cv_check_sea(const double *p, const double *x, const struct osom_sea_s *sea, char *err, size_t n)
{
    if (p[CV_FIXED] == 0.0 && osom_vessel_type_check_pose(p, x + S_ETA, sea ? sea->depth : INFINITY, err, n))
        return -1;
    if (!sea || !isfinite(sea->depth) || p[CV_PAYLOAD] == 0.0) return 0;
    double bottom = x[S_PX + 2] + 0.5 * p[CV_PH];
    if (bottom > sea->depth) {
        snprintf(err, n, "wire_length = %g m puts the payload's bottom at %g m depth, below the sea floor at "
                 "%g m: allowed wire_length up to about %g m", p[CV_WL], bottom, sea->depth,
                 p[CV_WL] - (bottom - sea->depth));
        return -1;
    }
    return 0;
}

static const char *const cv_bodies[] = {"hull", "column", "boom", "jib", "payload"};

static int cv_nbodies(const double *p) { return p[CV_PAYLOAD] != 0.0 ? 5 : 4; }

static int cv_body_mesh(const double *p, int k, void *body, char *err, size_t n)
{
    if (k == 0) return osom_vessel_type_hull_mesh(p, body, err, n);
    osom_body *b = body;
    osom_mesh m;
    osom_mesh_init(&m, "", 0.9f, 0.6f, 0.1f);
    int rc;
    if (k <= 3) {
        rc = osom_mesh_crane_part(k - 1, p[CV_L0 + k - 1], p[CV_RAD0 + k - 1], &m, err, n);
    } else {
        /* a box of the payload's volume and height (a 2 m cube if it has none) */
        double h = p[CV_PH] > 0.0 ? p[CV_PH] : 2.0, a = p[CV_PV] > 0.0 ? sqrt(p[CV_PV] / h) : 2.0;
        double size[3] = {a, a, h};
        if (p[CV_SHAPE] != 0.0) {        /* the shape's bounding box */
            int sh = (int)p[CV_SHAPE];
            size[0] = sh == OSOM_SHAPE_BOX || sh == OSOM_SHAPE_HCYL ? p[CV_PLEN] : sh == OSOM_SHAPE_VCYL ? p[CV_PWID] : h;
            size[1] = sh == OSOM_SHAPE_BOX || sh == OSOM_SHAPE_VCYL ? p[CV_PWID] : h;
        }
        rc = osom_mesh_payload(size, &m, err, n);
    }
    if (rc == 0 && osom_body_take(b, &m) < 0) { snprintf(err, n, "out of memory"); rc = -1; }
    osom_mesh_free(&m);
    return rc;
}

/* the wire drawn from the jib tip through its nodes to the payload */
static int cv_nline(const double *p) { return p[CV_PAYLOAD] != 0.0 ? (int)p[CV_WN] + 1 : 0; }

static int cv_breaks(const double *p, double *tb, int max)
{
    const int ot[4] = {O_Q1T, O_Q2T, O_Q3T, O_WT};
    int k = 0;
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < (int)p[ot[j]] && k < max; i++) tb[k++] = p[ot[j] + 1 + i];
    if (p[CV_AHC] != 0.0 && p[CV_ATON] > 0.0 && k < max) tb[k++] = p[CV_ATON];
    return k;
}

/* Jacobian structure.  The accelerations (vessel, joints, wire nodes and
 * payload) read the mechanical states, the joint controllers' states when
 * the PID acts, the bristle states of LuGre joints, and the links (actuator
 * torques, DP thrust).  The kinematics, filters, integrals, friction states
 * and the winch read own states alone; every output is a state.         */
static int cv_state_deps(const double *p, const struct osom_hydro_s *hydro, int r, unsigned char *own)
{
    (void)hydro;
    const int nx = osom_crane_vessel_nstates(p);
    int acc = (r >= S_NU && r < S_NU + 6) || (r >= S_QD && r < S_QD + 3) || (r >= S_PV && r < S_PV + 3) ||
              (r >= S_NODE && (r - S_NODE) % 6 >= 3) || (r == S_LD && p[CV_WDRIVE] != 0.0);
    if (!acc) {
        for (int q = 0; q < nx; q++) own[q] = 1;
        return 0;
    }
    for (int q = 0; q < nx; q++) own[q] = q < S_RF || q >= S_L;
    if (p[CV_ACT] == 0.0)
        for (int j = 0; j < 3; j++) own[S_RF + j] = own[S_IE + j] = 1;
    for (int j = 0; j < 3; j++)
        if ((int)p[CV_FR1 + j * OSOM_FRICTION_NP] == OSOM_FRIC_LUGRE) own[S_Z + j] = 1;
    return 1;
}

static int cv_out_deps(const double *p, const struct osom_hydro_s *hydro, int k, unsigned char *own)
{
    (void)hydro;
    if (k < CV_OUT_WL) {
        own[k] = 1;                  /* eta, nu, q, q_dot: outputs 0..17 are states 0..17 */
    } else if (p[CV_PAYLOAD] != 0.0 && k < CV_OUT_WCMD) {
        own[S_L + k - CV_OUT_WL] = 1;            /* wire_length, wire_speed */
    } else if (p[CV_PAYLOAD] != 0.0 && p[CV_WDRIVE] != 0.0) {
        /* the command: the tip's heave and its rate (the pose and velocities),
         * the length (the fade near wire_min_length), the MRU and the reference */
        int nx = osom_crane_vessel_nstates(p);
        for (int q = 0; q < nx && q < S_NODE; q++) own[q] = q < S_RF || q == S_L || q >= S_MRU;
    }
    return 0;
}

static const int cv_limits[OSOM_VESSEL_NLIMIT][2] = OSOM_VESSEL_LIMITS;   /* the hull's roll and pitch */

const osom_comp_type osom_type_crane_vessel = {
    .name = "crane_vessel",
    .doc = "vessel + 3-DOF crane + winch, wire and payload in one mass matrix",
    .nports = 0, .ports = NULL,
    .np = CV_NP, .params = cv_params,
    .nx = CV_NX_MAX, .states = cv_states,
    .nsig = G_NSIG, .signals = cv_signals,
    .nout = CV_NOUT, .outs = cv_outs,
    .nu = 11, .inputs = cv_inputs,
    .min_links = 0, .max_links = OSOM_MAX_LINKS, .link_out = "fx", .link_width = CV_LINKW,
    .check = cv_check, .init = cv_init, .outputs = osom_crane_vessel_outputs, .eval = osom_crane_vessel_eval,
    .breaks = cv_breaks, .nwork = cv_nwork, .nstates = osom_crane_vessel_nstates, .settle = cv_settle,
    .check_sea = cv_check_sea, .check_hydro = osom_vessel_type_check_hydro,
    .nbody_max = 5, .bodies = cv_bodies, .nbodies = cv_nbodies, .poses = osom_crane_vessel_poses,
    .body_mesh = cv_body_mesh, .nline = cv_nline, .line = osom_crane_vessel_line,
    .state_deps = cv_state_deps, .out_deps = cv_out_deps,
    .nlimit = OSOM_VESSEL_NLIMIT, .limits = cv_limits,
};
