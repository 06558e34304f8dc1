/* SPDX-License-Identifier: MIT */
/* ------------------------------------------------------------------------------
 * GENERATED FILE - DO NOT EDIT. msrm_sym vector layouts, double precision (host build: casadi_real = double, casadi_int = long long). Roles emitted: kinematics, dynamics, control.
 * Regenerate with `make codegen` (msrm_sym/layout.py is the source); edits here are lost.
 * Source hash 6a8662c453d03428, CasADi 3.8.2.
 *
 * Index macros give the flat (0-based) index of an element in a vector argument of the
 * generated functions: params[MSRM_PARAM_MASS(i)] is the mass of module i (0 .. N-1),
 * state[MSRM_STATE_Q_R(j)] is coordinate j (0 .. MSRM_NQ-1) of q_r, where q = [kappa_1, phi_1,
 * ..., kappa_n, phi_n] and a unit "A | B" means A on kappa rows, B on phi rows. Each macro's
 * comment gives the unit, the valid range and the default. Generalized forces on kappa
 * (1/m) are in N m^2 (their work is in J), on phi (rad) in N m.
 * ------------------------------------------------------------------------------ */
#ifndef MSRM_LAYOUT_HOST_H
#define MSRM_LAYOUT_HOST_H

/* The index macros are the same in both precisions: defined once per translation unit. */
#ifndef MSRM_LAYOUT_INDICES
#define MSRM_LAYOUT_INDICES

#define MSRM_N_MODULES 2 /* modules of this build (structure) */
#define MSRM_NQ 4 /* configuration coordinates, 2 n */

/* ---- params: physical parameters, one block per module, then g (19 elements: 9 per module x 2, then 1) */
#define MSRM_PARAM_SIZE 19
#define MSRM_PARAM_STRIDE 9 /* elements per module */
#define MSRM_PARAM_TENDON_RADIUS(i) (9 * (i) + 0) /* i: module 0..1. [m]; distance r of the tendons from the backbone (Table 3: R); range [0.0001, 1]; default 0.03 */
#define MSRM_PARAM_LENGTH(i) (9 * (i) + 1) /* i: module 0..1. [m]; arc length l of one module; range [0.001, 10]; default 0.15 */
#define MSRM_PARAM_MASS(i) (9 * (i) + 2) /* i: module 0..1. [kg]; lumped mass m of one module; range [0.0001, 1000]; default 0.25 */
#define MSRM_PARAM_K_PSI(i) (9 * (i) + 3) /* i: module 0..1. [N m/rad]; bending stiffness on theta = kappa l; range [0.0001, 10000]; default 0.5 */
#define MSRM_PARAM_K_PHI(i) (9 * (i) + 4) /* i: module 0..1. [N m/rad]; torsional stiffness on phi; range [0.0001, 10000]; default 1.0 */
#define MSRM_PARAM_J_PSI(i) (9 * (i) + 5) /* i: module 0..1. [kg m^2]; bending inertia on theta; range [1e-08, 100]; default 0.0045 */
#define MSRM_PARAM_J_PHI(i) (9 * (i) + 6) /* i: module 0..1. [kg m^2]; torsional inertia on phi; range [1e-08, 100]; default 0.0009 */
#define MSRM_PARAM_DAMPING_PSI(i) (9 * (i) + 7) /* i: module 0..1. [N m s]; viscous damping on theta (0: conservative); range [0, 10000]; default 0.0 */
#define MSRM_PARAM_DAMPING_PHI(i) (9 * (i) + 8) /* i: module 0..1. [N m s]; viscous damping on phi (0: conservative); range [0, 10000]; default 0.0 */
#define MSRM_PARAM_GRAVITY 18 /* [m/s^2]; g; gravity acts along world +z (the robot hangs down); range [0, 100]; default 9.81 */

/* ---- gains: gains of the controller step (Table 1) (13 elements) */
#define MSRM_GAIN_SIZE 13
#define MSRM_GAIN_K_P 0 /* [1/s^2]; PD position gain (Eq. 25); range (0, inf); default 125.0 */
#define MSRM_GAIN_K_D 1 /* [1/s]; PD velocity gain (Eq. 25); range (0, inf); default 5.0 */
#define MSRM_GAIN_EPS 2 /* [1/s]; epsilon of sigma = eps e_p (Eq. 12); range (0, inf); default 2.9 */
#define MSRM_GAIN_NU 3 /* [1/s]; sliding gain nu (Eq. 20; SM uses 1); range (0, inf); default 1.9 */
#define MSRM_GAIN_GAMMA 4 /* [1/(m s) | rad/s]; switching gain gamma (Eq. 20); range (0, inf); default 1.1 */
#define MSRM_GAIN_LAMBDA 5 /* [1/s]; sliding surface s = lambda e_p + e_v (Eq. 12); range (0, inf); default 10.5 */
#define MSRM_GAIN_DELTA 6 /* [1/(m s) | rad/s]; boundary layer of tanh(s / delta) (Eq. 20); range (0, inf); default 0.05 */
#define MSRM_GAIN_ETA 7 /* [1/s]; adaptation rate (Eq. 20; acceleration units by default); range (0, inf); default 1000.0 */
#define MSRM_GAIN_K_I 8 /* [1/s]; momentum observer gain (Eq. 40; not in the paper, docs/design.md §4); range (0, inf); default 200.0 */
#define MSRM_GAIN_RHO 9 /* [m^2]; regularisation of J^T J + rho I (task-space impedance only; 0 is regular in the curvature-vector chart, singular at kappa = 0 in kappa, phi); range [0, inf); default 0.0001 */
#define MSRM_GAIN_SIGMA 10 /* [1/s]; leakage of the adaptation, Dhat_dot = -eta s - sigma Dhat (sigma-modification; 0: the paper's law); range [0, inf); default 0.0 */
#define MSRM_GAIN_DHAT_MAX 11 /* [Dhat units]; projection bound: every Dhat entry kept in [-dhat_max, dhat_max] (0: no bound, the paper's law); range [0, inf); default 0.0 */
#define MSRM_GAIN_DT 12 /* [s]; controller period (zero-order hold); range (0, inf); default 0.001 */

/* ---- options: controller choice and 0/1 flags of the step (7 elements) */
#define MSRM_OPTION_SIZE 7
#define MSRM_OPTION_CONTROLLER 0 /* [1]; control law: ABSM (Eq. 20), SM (Eq. 24), PD (Eq. 25); values {absm=0, sm=1, pd=2} */
#define MSRM_CONTROLLER_ABSM 0 /* options[MSRM_OPTION_CONTROLLER] = 0: absm */
#define MSRM_CONTROLLER_SM 1 /* options[MSRM_OPTION_CONTROLLER] = 1: sm */
#define MSRM_CONTROLLER_PD 2 /* options[MSRM_OPTION_CONTROLLER] = 2: pd */
#define MSRM_OPTION_ADAPT_TORQUE_UNITS 1 /* [1]; 1: the paper's literal adaptation law in torque units; flag 0/1; default 0.0 */
#define MSRM_OPTION_COMP_OBSERVER 2 /* [1]; 1: subtract the observer's load estimate r; flag 0/1; default 1.0 */
#define MSRM_OPTION_COMP_IDEAL 3 /* [1]; 1: use and subtract the measured load tau_meas instead; flag 0/1; default 0.0 */
#define MSRM_OPTION_OBSERVER_CORIOLIS 4 /* [1]; 1: observer with the C^T qd term (Eq. 39); 0: Eq. 40; flag 0/1; default 1.0 */
#define MSRM_OPTION_REALISED_FORCE 5 /* [1]; 1: the actuators apply the allocation (tendons): the observer integrates the realised force tau - tau_unrealised; flag 0/1; default 0.0 */
#define MSRM_OPTION_ADAPT_HOLD_SATURATED 6 /* [1]; 1 (with realised_force): no adaptation in a module whose cables saturated this period (anti-windup); flag 0/1; default 0.0 */

/* ---- actuators: actuator limits of the force allocation (9 elements) */
#define MSRM_ACT_SIZE 9
#define MSRM_ACT_T_MIN 0 /* [N]; cable pretension: lower bound of every tension (pull only); range [0, 100000]; default 2.0 */
#define MSRM_ACT_T_MAX 1 /* [N]; maximum cable tension; range [0, 100000]; default 60.0 */
#define MSRM_ACT_CHAMBERS 2 /* [1]; 1: the chambers share the load with the cables; flag 0/1; default 0.0 */
#define MSRM_ACT_CHAMBER_SHARE 3 /* [1]; fraction of the demanded force given to the chambers first (their saturated remainder goes to the cables); range [0, 1]; default 0.5 */
#define MSRM_ACT_CHAMBER_ARM 4 /* [m]; distance a of the chamber lines from the backbone; range [0.0001, 1]; default 0.025 */
#define MSRM_ACT_CHAMBER_AREA 5 /* [m^2]; effective area A of a chamber pair (push force = A p); range [1e-08, 1]; default 7.85e-05 */
#define MSRM_ACT_P_MAX 6 /* [Pa]; maximum chamber pressure (push only: p in [0, p_max]); range [0, 1e+08]; default 200000.0 */
#define MSRM_ACT_RANK_TOL 7 /* [1]; a module's chart Jacobian with reciprocal condition below this is reported rank deficient and solved by damped least squares; range (0, 1]; default 0.001 */
#define MSRM_ACT_PRIORITISED 8 /* [1]; 1: a saturated module realises its curvature force first and the bending-plane force from what the spread leaves; 0: the whole demand scaled; flag 0/1; default 0.0 */

/* ---- profile: impedance profile parameters (Eq. 27, Table 2) (11 elements) */
#define MSRM_PROFILE_SIZE 11
#define MSRM_PROFILE_M0 0 /* [kg m^2]; mean of the impedance inertia M_d; default 15.0 */
#define MSRM_PROFILE_M1 1 /* [kg m^2]; amplitude of M_d; default 10.0 */
#define MSRM_PROFILE_WM 2 /* [rad/s]; angular frequency of M_d; default 0.6283185307179586 */
#define MSRM_PROFILE_C0 3 /* [N m s]; mean of the independent damping; default 0.0 */
#define MSRM_PROFILE_C1 4 /* [N m s]; amplitude of the independent damping; default 0.0 */
#define MSRM_PROFILE_WC 5 /* [rad/s]; angular frequency of the independent damping; default 0.0 */
#define MSRM_PROFILE_BETA 6 /* [1]; 1: C_d also has Mdot + alpha M (Table 2); 0: independent C_d; flag 0/1; default 1.0 */
#define MSRM_PROFILE_ALPHA 7 /* [1/s]; alpha of Theorem 2 (C = Mdot + alpha M); range (0, inf); default 1.0 */
#define MSRM_PROFILE_K0 8 /* [N m]; mean of the impedance stiffness K_d; default 30.0 */
#define MSRM_PROFILE_K1 9 /* [N m]; amplitude of K_d; default 20.0 */
#define MSRM_PROFILE_WK 10 /* [rad/s]; angular frequency of K_d; default 1.5707963267948966 */

/* ---- trajectory: set-point trajectory: minimum-jerk moves, then a harmonic term (0: the constant set point q0) (35 elements: 2 per move x 4, then 6) */
#define MSRM_TRAJ_SIZE 35
#define MSRM_TRAJ_STRIDE 2 /* elements per move */
#define MSRM_TRAJ_START(i) (2 * (i) + 0) /* i: move 0..3. [s]; start of the minimum-jerk move; range [0, inf); default 0.0 */
#define MSRM_TRAJ_DURATION(i) (2 * (i) + 1) /* i: move 0..3. [s]; duration of the move; range (0, inf); default 1.0 */
#define MSRM_TRAJ_DELTA(j) (8 + (j)) /* j: 0..15. [1/m | rad]; change of q* over each move: move i's 2n entries at 2n i .. 2n i + 2n - 1; default 0.0 */
#define MSRM_TRAJ_DELTA_SIZE 16
#define MSRM_TRAJ_H_START 24 /* [s]; time the harmonic term starts; range [0, inf); default 0.0 */
#define MSRM_TRAJ_H_RAMP 25 /* [s]; duration of its minimum-jerk envelope; range (0, inf); default 1.0 */
#define MSRM_TRAJ_H_OMEGA 26 /* [rad/s]; angular frequency of the harmonic term; default 0.0 */
#define MSRM_TRAJ_H_COS(j) (27 + (j)) /* j: 0..3. [1/m | rad]; amplitude of cos(omega (t - h_start)); default 0.0 */
#define MSRM_TRAJ_H_COS_SIZE 4
#define MSRM_TRAJ_H_SIN(j) (31 + (j)) /* j: 0..3. [1/m | rad]; amplitude of sin(omega (t - h_start)); default 0.0 */
#define MSRM_TRAJ_H_SIN_SIZE 4

/* ---- state: controller state (initial_state gives the first) (20 elements) */
#define MSRM_STATE_SIZE 20
#define MSRM_STATE_I(j) (0 + (j)) /* j: 0..3. [N m^2 s | N m s]; observer integral of tau_c - N - D qd + C^T qd + r (Eq. 40); default 0.0 */
#define MSRM_STATE_I_SIZE 4
#define MSRM_STATE_P0(j) (4 + (j)) /* j: 0..3. [N m^2 s | N m s]; generalized momentum M qd at the first sample (Eq. 40); default 0.0 */
#define MSRM_STATE_P0_SIZE 4
#define MSRM_STATE_DHAT(j) (8 + (j)) /* j: 0..3. [1/(m s^2) | rad/s^2]; adaptation estimate (acceleration units; with adapt_torque_units: N m^2 | N m); default 0.0 */
#define MSRM_STATE_DHAT_SIZE 4
#define MSRM_STATE_Q_R(j) (12 + (j)) /* j: 0..3. [1/m | rad]; impedance reference configuration (Eq. 27); default 0.0 */
#define MSRM_STATE_Q_R_SIZE 4
#define MSRM_STATE_QD_R(j) (16 + (j)) /* j: 0..3. [1/(m s) | rad/s]; velocity of the impedance reference; default 0.0 */
#define MSRM_STATE_QD_R_SIZE 4

/* ---- log: signals logged by the controller step (68 elements) */
#define MSRM_LOG_SIZE 68
#define MSRM_LOG_R(j) (0 + (j)) /* j: 0..3. [N m^2 | N m]; momentum observer residual (Eq. 40) */
#define MSRM_LOG_R_SIZE 4
#define MSRM_LOG_TAU_HAT_E(j) (4 + (j)) /* j: 0..3. [N m^2 | N m]; load estimate subtracted by the law */
#define MSRM_LOG_TAU_HAT_E_SIZE 4
#define MSRM_LOG_Q_R(j) (8 + (j)) /* j: 0..3. [1/m | rad]; impedance reference configuration */
#define MSRM_LOG_Q_R_SIZE 4
#define MSRM_LOG_QD_R(j) (12 + (j)) /* j: 0..3. [1/(m s) | rad/s]; its velocity */
#define MSRM_LOG_QD_R_SIZE 4
#define MSRM_LOG_QDD_R(j) (16 + (j)) /* j: 0..3. [1/(m s^2) | rad/s^2]; its acceleration (Eq. 27) */
#define MSRM_LOG_QDD_R_SIZE 4
#define MSRM_LOG_S(j) (20 + (j)) /* j: 0..3. [1/(m s) | rad/s]; sliding variable s = lambda e_p + e_v (Eq. 12) */
#define MSRM_LOG_S_SIZE 4
#define MSRM_LOG_E_P(j) (24 + (j)) /* j: 0..3. [1/m | rad]; tracking error q - q_r */
#define MSRM_LOG_E_P_SIZE 4
#define MSRM_LOG_E_P_DOT(j) (28 + (j)) /* j: 0..3. [1/(m s) | rad/s]; its derivative */
#define MSRM_LOG_E_P_DOT_SIZE 4
#define MSRM_LOG_DHAT(j) (32 + (j)) /* j: 0..3. [1/(m s^2) | rad/s^2]; adaptation estimate (as in the state) */
#define MSRM_LOG_DHAT_SIZE 4
#define MSRM_LOG_VDOT_EQ32 36 /* [1/s (V units)]; impedance Lyapunov derivative as printed (Eq. 32) */
#define MSRM_LOG_VDOT_EXACT 37 /* [1/s (V units)]; exact derivative of the impedance Lyapunov V */
#define MSRM_LOG_V2 38 /* [q units^2]; 0.5 |e_p|^2 + 0.5 |s|^2 */
#define MSRM_LOG_M_D 39 /* [kg m^2]; impedance inertia profile M_d(t) */
#define MSRM_LOG_C_D 40 /* [N m s]; impedance damping profile C_d(t) */
#define MSRM_LOG_K_D 41 /* [N m]; impedance stiffness profile K_d(t) */
#define MSRM_LOG_TENSION(j) (42 + (j)) /* j: 0..5. [N]; allocated cable tensions (module i, cables 1-3; the step's tension output) */
#define MSRM_LOG_TENSION_SIZE 6
#define MSRM_LOG_PRESSURE(j) (48 + (j)) /* j: 0..5. [Pa]; allocated chamber pressures (0 without chambers) */
#define MSRM_LOG_PRESSURE_SIZE 6
#define MSRM_LOG_TAU_UNREALISED(j) (54 + (j)) /* j: 0..3. [N m^2 | N m]; demanded minus realised generalized force (saturation or rank loss) */
#define MSRM_LOG_TAU_UNREALISED_SIZE 4
#define MSRM_LOG_SATURATED(j) (58 + (j)) /* j: 0..1. [1]; per module: 1 when its demand was scaled to the limits */
#define MSRM_LOG_SATURATED_SIZE 2
#define MSRM_LOG_RANK_DEFICIENT(j) (60 + (j)) /* j: 0..1. [1]; per module: 1 when its chart Jacobian lost rank (rcond < rank_tol; kappa = 0 in (kappa, phi)) */
#define MSRM_LOG_RANK_DEFICIENT_SIZE 2
#define MSRM_LOG_RCOND(j) (62 + (j)) /* j: 0..1. [1]; per module: reciprocal condition of the scaled chart Jacobian */
#define MSRM_LOG_RCOND_SIZE 2
#define MSRM_LOG_Q_DES(j) (64 + (j)) /* j: 0..3. [1/m | rad]; set point q*(t) of the trajectory (q0 without one) */
#define MSRM_LOG_Q_DES_SIZE 4


/* ---- time. With the default (constant) trajectory the step depends on t only
 * through the impedance profile, which is periodic: it gives the same result at t and
 * at t mod T. A float clock (t += dt) drifts and, past 2^24 dt, stops advancing; keep
 * an unsigned tick count k instead and pass
 * t = (float)(k % MSRM_PROFILE_DEFAULT_PERIOD_TICKS) * gains[MSRM_GAIN_DT]
 * (tests/c/long_run.c runs this at t = 1e5 s). A trajectory's moves are not periodic:
 * with one, pass the time since its start (k * dt) while it runs. */
#define MSRM_PROFILE_DEFAULT_PERIOD_TICKS 20000UL /* T = 20.0 s of msrm_profile_defaults in periods dt of msrm_gains_defaults */

#endif /* MSRM_LAYOUT_INDICES */

/* Default params vector: Table 3. Copy it, then change entries by macro. */
static const double msrm_params_defaults[MSRM_PARAM_SIZE] = {
    0.03, /* MSRM_PARAM_TENDON_RADIUS(0) */
    0.15, /* MSRM_PARAM_LENGTH(0) */
    0.25, /* MSRM_PARAM_MASS(0) */
    0.5, /* MSRM_PARAM_K_PSI(0) */
    1.0, /* MSRM_PARAM_K_PHI(0) */
    0.0045, /* MSRM_PARAM_J_PSI(0) */
    0.0009, /* MSRM_PARAM_J_PHI(0) */
    0.0, /* MSRM_PARAM_DAMPING_PSI(0) */
    0.0, /* MSRM_PARAM_DAMPING_PHI(0) */
    0.03, /* MSRM_PARAM_TENDON_RADIUS(1) */
    0.15, /* MSRM_PARAM_LENGTH(1) */
    0.25, /* MSRM_PARAM_MASS(1) */
    0.5, /* MSRM_PARAM_K_PSI(1) */
    1.0, /* MSRM_PARAM_K_PHI(1) */
    0.0045, /* MSRM_PARAM_J_PSI(1) */
    0.0009, /* MSRM_PARAM_J_PHI(1) */
    0.0, /* MSRM_PARAM_DAMPING_PSI(1) */
    0.0, /* MSRM_PARAM_DAMPING_PHI(1) */
    9.81, /* MSRM_PARAM_GRAVITY */
};

/* Default gains vector: Table 1. Copy it, then change entries by macro. */
static const double msrm_gains_defaults[MSRM_GAIN_SIZE] = {
    125.0, /* MSRM_GAIN_K_P */
    5.0, /* MSRM_GAIN_K_D */
    2.9, /* MSRM_GAIN_EPS */
    1.9, /* MSRM_GAIN_NU */
    1.1, /* MSRM_GAIN_GAMMA */
    10.5, /* MSRM_GAIN_LAMBDA */
    0.05, /* MSRM_GAIN_DELTA */
    1000.0, /* MSRM_GAIN_ETA */
    200.0, /* MSRM_GAIN_K_I */
    0.0001, /* MSRM_GAIN_RHO */
    0.0, /* MSRM_GAIN_SIGMA */
    0.0, /* MSRM_GAIN_DHAT_MAX */
    0.001, /* MSRM_GAIN_DT */
};

/* Default options vector: ABSM, observer compensation, Eq. 39 observer. Copy it, then change entries by macro. */
static const double msrm_options_defaults[MSRM_OPTION_SIZE] = {
    0.0, /* MSRM_OPTION_CONTROLLER */
    0.0, /* MSRM_OPTION_ADAPT_TORQUE_UNITS */
    1.0, /* MSRM_OPTION_COMP_OBSERVER */
    0.0, /* MSRM_OPTION_COMP_IDEAL */
    1.0, /* MSRM_OPTION_OBSERVER_CORIOLIS */
    0.0, /* MSRM_OPTION_REALISED_FORCE */
    0.0, /* MSRM_OPTION_ADAPT_HOLD_SATURATED */
};

/* Default actuators vector: actuator limits (msrm_sym.layout.actuators). Copy it, then change entries by macro. */
static const double msrm_actuators_defaults[MSRM_ACT_SIZE] = {
    2.0, /* MSRM_ACT_T_MIN */
    60.0, /* MSRM_ACT_T_MAX */
    0.0, /* MSRM_ACT_CHAMBERS */
    0.5, /* MSRM_ACT_CHAMBER_SHARE */
    0.025, /* MSRM_ACT_CHAMBER_ARM */
    7.85e-05, /* MSRM_ACT_CHAMBER_AREA */
    200000.0, /* MSRM_ACT_P_MAX */
    0.001, /* MSRM_ACT_RANK_TOL */
    0.0, /* MSRM_ACT_PRIORITISED */
};

/* Default profile vector: Table 2, variable, alpha = 1. Copy it, then change entries by macro. */
static const double msrm_profile_defaults[MSRM_PROFILE_SIZE] = {
    15.0, /* MSRM_PROFILE_M0 */
    10.0, /* MSRM_PROFILE_M1 */
    0.6283185307179586, /* MSRM_PROFILE_WM */
    0.0, /* MSRM_PROFILE_C0 */
    0.0, /* MSRM_PROFILE_C1 */
    0.0, /* MSRM_PROFILE_WC */
    1.0, /* MSRM_PROFILE_BETA */
    1.0, /* MSRM_PROFILE_ALPHA */
    30.0, /* MSRM_PROFILE_K0 */
    20.0, /* MSRM_PROFILE_K1 */
    1.5707963267948966, /* MSRM_PROFILE_WK */
};

/* Default trajectory vector: the constant set point q0 (no move, no harmonic term). Copy it, then change entries by macro. */
static const double msrm_trajectory_defaults[MSRM_TRAJ_SIZE] = {
    0.0, /* MSRM_TRAJ_START(0) */
    1.0, /* MSRM_TRAJ_DURATION(0) */
    0.0, /* MSRM_TRAJ_START(1) */
    1.0, /* MSRM_TRAJ_DURATION(1) */
    0.0, /* MSRM_TRAJ_START(2) */
    1.0, /* MSRM_TRAJ_DURATION(2) */
    0.0, /* MSRM_TRAJ_START(3) */
    1.0, /* MSRM_TRAJ_DURATION(3) */
    0.0, /* MSRM_TRAJ_DELTA(0) */
    0.0, /* MSRM_TRAJ_DELTA(1) */
    0.0, /* MSRM_TRAJ_DELTA(2) */
    0.0, /* MSRM_TRAJ_DELTA(3) */
    0.0, /* MSRM_TRAJ_DELTA(4) */
    0.0, /* MSRM_TRAJ_DELTA(5) */
    0.0, /* MSRM_TRAJ_DELTA(6) */
    0.0, /* MSRM_TRAJ_DELTA(7) */
    0.0, /* MSRM_TRAJ_DELTA(8) */
    0.0, /* MSRM_TRAJ_DELTA(9) */
    0.0, /* MSRM_TRAJ_DELTA(10) */
    0.0, /* MSRM_TRAJ_DELTA(11) */
    0.0, /* MSRM_TRAJ_DELTA(12) */
    0.0, /* MSRM_TRAJ_DELTA(13) */
    0.0, /* MSRM_TRAJ_DELTA(14) */
    0.0, /* MSRM_TRAJ_DELTA(15) */
    0.0, /* MSRM_TRAJ_H_START */
    1.0, /* MSRM_TRAJ_H_RAMP */
    0.0, /* MSRM_TRAJ_H_OMEGA */
    0.0, /* MSRM_TRAJ_H_COS(0) */
    0.0, /* MSRM_TRAJ_H_COS(1) */
    0.0, /* MSRM_TRAJ_H_COS(2) */
    0.0, /* MSRM_TRAJ_H_COS(3) */
    0.0, /* MSRM_TRAJ_H_SIN(0) */
    0.0, /* MSRM_TRAJ_H_SIN(1) */
    0.0, /* MSRM_TRAJ_H_SIN(2) */
    0.0, /* MSRM_TRAJ_H_SIN(3) */
};

#endif /* MSRM_LAYOUT_HOST_H */
