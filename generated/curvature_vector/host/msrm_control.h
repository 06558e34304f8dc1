/* SPDX-License-Identifier: MIT */
/* ------------------------------------------------------------------------------
 * GENERATED FILE - DO NOT EDIT. msrm_sym control functions,
 * double precision (host build: casadi_real = double, casadi_int = long long). Roles emitted: kinematics, dynamics, control.
 * chart curvature_vector, q = [kappa_x, kappa_y]; linker symbols msrm_cv_*.
 * Regenerate with `make codegen` (msrm_sym/codegen); edits here are lost.
 * Source hash 30d462bbc171d77a, CasADi 3.8.2.
 *
 * Calling convention (CasADi): int f(const casadi_real** arg, casadi_real** res,
 *   casadi_int* iw, casadi_real* w, int mem); returns 0 on success. arg[k] points to
 *   input k, res[k] to output k, all dense; matrices are stored column-major.
 *   iw and w are work arrays of at least <F>_SZ_IW and <F>_SZ_W elements (0: may be
 *   NULL). No heap, no global state: reentrant and thread-safe.
 * ------------------------------------------------------------------------------ */
#ifndef MSRM_CV_CONTROL_HOST_H
#define MSRM_CV_CONTROL_HOST_H

#ifdef __cplusplus
extern "C" {
#endif

#if defined(MSRM_FLOAT_BUILD_TYPES)
#error "msrm host header after an msrm float header: casadi_real is already that build's type, so these prototypes would be wrong. Use the host and the float build in separate translation units."
#endif
#ifndef casadi_real
#define casadi_real double
#endif
#ifndef casadi_int
#define casadi_int long long int
#endif
#define MSRM_HOST_BUILD_TYPES 1
/* casadi_real must be double for these prototypes (compile error otherwise). */
typedef char msrm_control_host_h_needs_casadi_real_double[(sizeof(casadi_real) == sizeof(double)) ? 1 : -1];

#define msrm_control_step msrm_cv_control_step
#define msrm_control_step_checkout msrm_cv_control_step_checkout
#define msrm_control_step_release msrm_cv_control_step_release
#define msrm_control_step_incref msrm_cv_control_step_incref
#define msrm_control_step_decref msrm_cv_control_step_decref
#define msrm_control_step_n_in msrm_cv_control_step_n_in
#define msrm_control_step_n_out msrm_cv_control_step_n_out
#define msrm_control_step_default_in msrm_cv_control_step_default_in
#define msrm_control_step_name_in msrm_cv_control_step_name_in
#define msrm_control_step_name_out msrm_cv_control_step_name_out
#define msrm_control_step_sparsity_in msrm_cv_control_step_sparsity_in
#define msrm_control_step_sparsity_out msrm_cv_control_step_sparsity_out
#define msrm_control_step_work msrm_cv_control_step_work
#define msrm_control_step_work_bytes msrm_cv_control_step_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_step
 *
 * One controller period (observer, configuration-space variable impedance, the law selected by options[MSRM_OPTION_CONTROLLER] = MSRM_CONTROLLER_ABSM, _SM or _PD, adaptation, allocation to cable tensions and chamber pressures), zero-order hold (paper: Eq. 12-25, 27/47, 40; Sec. 2).
 *
 * Inputs:
 *   arg[0] t          scalar  [s] time since the start of the run; it enters only the periodic profile, so firmware passes t mod the profile period from a tick count (MSRM_PROFILE_DEFAULT_PERIOD_TICKS in msrm_layout.h)
 *   arg[1] q          4x1     [1/m] measured configuration
 *   arg[2] qd         4x1     [1/m/s] measured configuration velocity
 *   arg[3] state      20x1    [mixed] controller state: I [N m^2 s | N m s], p0 [N m^2 s | N m s], Dhat [1/(m s^2) | rad/s^2], q_r [1/m | rad], qd_r [1/(m s) | rad/s] (2n each; MSRM_STATE_* in msrm_layout.h)
 *   arg[4] q0         4x1     [1/m] set point (Omega_d); with a trajectory its start q*(0)
 *   arg[5] params     19x1    [SI] nominal model parameters (MSRM_PARAM_* in msrm_layout.h)
 *   arg[6] gains      13x1    [mixed] gains (MSRM_GAIN_* in msrm_layout.h)
 *   arg[7] options    7x1     [1] controller choice and 0/1 flags (MSRM_OPTION_* in msrm_layout.h)
 *   arg[8] profile    11x1    [mixed] impedance profile parameters (MSRM_PROFILE_* in msrm_layout.h)
 *   arg[9] tau_meas   4x1     [N m^2 | N m] measured external load (used only with ideal compensation)
 *   arg[10] actuators  9x1     [mixed] actuator limits of the allocation (MSRM_ACT_* in msrm_layout.h)
 *   arg[11] trajectory 35x1    [mixed] set-point trajectory q*(t) around q0: minimum-jerk moves and a harmonic term, all 0 for the constant set point (MSRM_TRAJ_* in msrm_layout.h)
 * Outputs:
 *   res[0] tau        4x1     [N m^2 | N m] actuation torque tau_c (generalized force)
 *   res[1] state_next 20x1    [mixed] state after one period
 *   res[2] log        68x1    [mixed] r, tau_hat_e, q_r, qd_r, qdd_r, s, e_p, e_p_dot, Dhat, vdot_eq32, vdot_exact, V2, M_d, C_d, K_d, tension, pressure, tau_unrealised, saturated, rank_deficient, rcond, q_des (MSRM_LOG_* in msrm_layout.h)
 *   res[3] tension    6x1     [N] cable tensions T_ij in [T_min, T_max] (module i, cable j): what firmware sends to the cable drives; on a physical robot run the curvature-vector chart's step (the (kappa, phi) model's k_phi spring is anisotropic, docs/model.md)
 *   res[4] pressure   6x1     [Pa] chamber pressures in [0, p_max] (zeros unless actuators[MSRM_ACT_CHAMBERS] = 1)
 * Operations: 3526 arithmetic (3799 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 12 pointers, res 5; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: tau may be the memory of q; tau may be the memory of qd; state_next may be the memory of state; tau may be the memory of q0; tau may be the memory of tau_meas; no other output may overlap an input (checked on this code).
 * msrm_control_step_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_control_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_step_checkout(void);
void msrm_control_step_release(int mem);
void msrm_control_step_incref(void);
void msrm_control_step_decref(void);
casadi_int msrm_control_step_n_in(void);
casadi_int msrm_control_step_n_out(void);
casadi_real msrm_control_step_default_in(casadi_int i);
const char* msrm_control_step_name_in(casadi_int i);
const char* msrm_control_step_name_out(casadi_int i);
const casadi_int* msrm_control_step_sparsity_in(casadi_int i);
const casadi_int* msrm_control_step_sparsity_out(casadi_int i);
int msrm_control_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_step_SZ_ARG 12
#define msrm_control_step_SZ_RES 5
#define msrm_control_step_SZ_IW 0
#define msrm_control_step_SZ_W 0
#define MSRM_CONTROL_STEP_SZ_ARG msrm_control_step_SZ_ARG
#define MSRM_CONTROL_STEP_SZ_RES msrm_control_step_SZ_RES
#define MSRM_CONTROL_STEP_SZ_IW msrm_control_step_SZ_IW
#define MSRM_CONTROL_STEP_SZ_W msrm_control_step_SZ_W
#define MSRM_CONTROL_STEP_IN_T 0
#define MSRM_CONTROL_STEP_IN_T_SIZE 1
#define MSRM_CONTROL_STEP_IN_Q 1
#define MSRM_CONTROL_STEP_IN_Q_SIZE 4
#define MSRM_CONTROL_STEP_IN_QD 2
#define MSRM_CONTROL_STEP_IN_QD_SIZE 4
#define MSRM_CONTROL_STEP_IN_STATE 3
#define MSRM_CONTROL_STEP_IN_STATE_SIZE 20
#define MSRM_CONTROL_STEP_IN_Q0 4
#define MSRM_CONTROL_STEP_IN_Q0_SIZE 4
#define MSRM_CONTROL_STEP_IN_PARAMS 5
#define MSRM_CONTROL_STEP_IN_PARAMS_SIZE 19
#define MSRM_CONTROL_STEP_IN_GAINS 6
#define MSRM_CONTROL_STEP_IN_GAINS_SIZE 13
#define MSRM_CONTROL_STEP_IN_OPTIONS 7
#define MSRM_CONTROL_STEP_IN_OPTIONS_SIZE 7
#define MSRM_CONTROL_STEP_IN_PROFILE 8
#define MSRM_CONTROL_STEP_IN_PROFILE_SIZE 11
#define MSRM_CONTROL_STEP_IN_TAU_MEAS 9
#define MSRM_CONTROL_STEP_IN_TAU_MEAS_SIZE 4
#define MSRM_CONTROL_STEP_IN_ACTUATORS 10
#define MSRM_CONTROL_STEP_IN_ACTUATORS_SIZE 9
#define MSRM_CONTROL_STEP_IN_TRAJECTORY 11
#define MSRM_CONTROL_STEP_IN_TRAJECTORY_SIZE 35
#define MSRM_CONTROL_STEP_OUT_TAU 0
#define MSRM_CONTROL_STEP_OUT_TAU_SIZE 4
#define MSRM_CONTROL_STEP_OUT_STATE_NEXT 1
#define MSRM_CONTROL_STEP_OUT_STATE_NEXT_SIZE 20
#define MSRM_CONTROL_STEP_OUT_LOG 2
#define MSRM_CONTROL_STEP_OUT_LOG_SIZE 68
#define MSRM_CONTROL_STEP_OUT_TENSION 3
#define MSRM_CONTROL_STEP_OUT_TENSION_SIZE 6
#define MSRM_CONTROL_STEP_OUT_PRESSURE 4
#define MSRM_CONTROL_STEP_OUT_PRESSURE_SIZE 6

/* Typed entry point of msrm_control_step: one named pointer per port instead of arg[]/res[] (units,
 * NULL and in-place rules as in the block above); iw and w as stated there (NULL when
 * unused). Returns what msrm_control_step returns (0: success). */
typedef struct msrm_control_step_in {
  const casadi_real* t; /* 1 element(s) [s] */
  const casadi_real* q; /* 4 element(s) [1/m] */
  const casadi_real* qd; /* 4 element(s) [1/m/s] */
  const casadi_real* state; /* 20 element(s) [mixed] */
  const casadi_real* q0; /* 4 element(s) [1/m] */
  const casadi_real* params; /* 19 element(s) [SI] */
  const casadi_real* gains; /* 13 element(s) [mixed] */
  const casadi_real* options; /* 7 element(s) [1] */
  const casadi_real* profile; /* 11 element(s) [mixed] */
  const casadi_real* tau_meas; /* 4 element(s) [N m^2 | N m] */
  const casadi_real* actuators; /* 9 element(s) [mixed] */
  const casadi_real* trajectory; /* 35 element(s) [mixed] */
} msrm_control_step_in;
typedef struct msrm_control_step_out {
  casadi_real* tau; /* 4 element(s) [N m^2 | N m] */
  casadi_real* state_next; /* 20 element(s) [mixed] */
  casadi_real* log; /* 68 element(s) [mixed] */
  casadi_real* tension; /* 6 element(s) [N] */
  casadi_real* pressure; /* 6 element(s) [Pa] */
} msrm_control_step_out;
static inline int msrm_control_step_call(const msrm_control_step_in* in, const msrm_control_step_out* out,
                                 casadi_int* iw, casadi_real* w) {
  const casadi_real* arg[MSRM_CONTROL_STEP_SZ_ARG];
  casadi_real* res[MSRM_CONTROL_STEP_SZ_RES];
  arg[MSRM_CONTROL_STEP_IN_T] = in->t;
  arg[MSRM_CONTROL_STEP_IN_Q] = in->q;
  arg[MSRM_CONTROL_STEP_IN_QD] = in->qd;
  arg[MSRM_CONTROL_STEP_IN_STATE] = in->state;
  arg[MSRM_CONTROL_STEP_IN_Q0] = in->q0;
  arg[MSRM_CONTROL_STEP_IN_PARAMS] = in->params;
  arg[MSRM_CONTROL_STEP_IN_GAINS] = in->gains;
  arg[MSRM_CONTROL_STEP_IN_OPTIONS] = in->options;
  arg[MSRM_CONTROL_STEP_IN_PROFILE] = in->profile;
  arg[MSRM_CONTROL_STEP_IN_TAU_MEAS] = in->tau_meas;
  arg[MSRM_CONTROL_STEP_IN_ACTUATORS] = in->actuators;
  arg[MSRM_CONTROL_STEP_IN_TRAJECTORY] = in->trajectory;
  res[MSRM_CONTROL_STEP_OUT_TAU] = out->tau;
  res[MSRM_CONTROL_STEP_OUT_STATE_NEXT] = out->state_next;
  res[MSRM_CONTROL_STEP_OUT_LOG] = out->log;
  res[MSRM_CONTROL_STEP_OUT_TENSION] = out->tension;
  res[MSRM_CONTROL_STEP_OUT_PRESSURE] = out->pressure;
  return msrm_control_step(arg, res, iw, w, 0);
}

#define msrm_control_step_batch msrm_cv_control_step_batch
#define msrm_control_step_batch_checkout msrm_cv_control_step_batch_checkout
#define msrm_control_step_batch_release msrm_cv_control_step_batch_release
#define msrm_control_step_batch_incref msrm_cv_control_step_batch_incref
#define msrm_control_step_batch_decref msrm_cv_control_step_batch_decref
#define msrm_control_step_batch_n_in msrm_cv_control_step_batch_n_in
#define msrm_control_step_batch_n_out msrm_cv_control_step_batch_n_out
#define msrm_control_step_batch_default_in msrm_cv_control_step_batch_default_in
#define msrm_control_step_batch_name_in msrm_cv_control_step_batch_name_in
#define msrm_control_step_batch_name_out msrm_cv_control_step_batch_name_out
#define msrm_control_step_batch_sparsity_in msrm_cv_control_step_batch_sparsity_in
#define msrm_control_step_batch_sparsity_out msrm_cv_control_step_batch_sparsity_out
#define msrm_control_step_batch_work msrm_cv_control_step_batch_work
#define msrm_control_step_batch_work_bytes msrm_cv_control_step_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_step_batch
 *
 * msrm_control_step for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 36 pointers, res 15; iw unused: pass NULL; w: casadi_real[6998]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_control_step_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_step_batch_checkout(void);
void msrm_control_step_batch_release(int mem);
void msrm_control_step_batch_incref(void);
void msrm_control_step_batch_decref(void);
casadi_int msrm_control_step_batch_n_in(void);
casadi_int msrm_control_step_batch_n_out(void);
casadi_real msrm_control_step_batch_default_in(casadi_int i);
const char* msrm_control_step_batch_name_in(casadi_int i);
const char* msrm_control_step_batch_name_out(casadi_int i);
const casadi_int* msrm_control_step_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_control_step_batch_sparsity_out(casadi_int i);
int msrm_control_step_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_step_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_step_batch_SZ_ARG 36
#define msrm_control_step_batch_SZ_RES 15
#define msrm_control_step_batch_SZ_IW 0
#define msrm_control_step_batch_SZ_W 6998
#define MSRM_CONTROL_STEP_BATCH_SZ_ARG msrm_control_step_batch_SZ_ARG
#define MSRM_CONTROL_STEP_BATCH_SZ_RES msrm_control_step_batch_SZ_RES
#define MSRM_CONTROL_STEP_BATCH_SZ_IW msrm_control_step_batch_SZ_IW
#define MSRM_CONTROL_STEP_BATCH_SZ_W msrm_control_step_batch_SZ_W

#define msrm_control_step_task msrm_cv_control_step_task
#define msrm_control_step_task_checkout msrm_cv_control_step_task_checkout
#define msrm_control_step_task_release msrm_cv_control_step_task_release
#define msrm_control_step_task_incref msrm_cv_control_step_task_incref
#define msrm_control_step_task_decref msrm_cv_control_step_task_decref
#define msrm_control_step_task_n_in msrm_cv_control_step_task_n_in
#define msrm_control_step_task_n_out msrm_cv_control_step_task_n_out
#define msrm_control_step_task_default_in msrm_cv_control_step_task_default_in
#define msrm_control_step_task_name_in msrm_cv_control_step_task_name_in
#define msrm_control_step_task_name_out msrm_cv_control_step_task_name_out
#define msrm_control_step_task_sparsity_in msrm_cv_control_step_task_sparsity_in
#define msrm_control_step_task_sparsity_out msrm_cv_control_step_task_sparsity_out
#define msrm_control_step_task_work msrm_cv_control_step_task_work
#define msrm_control_step_task_work_bytes msrm_cv_control_step_task_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_step_task
 *
 * One controller period (observer, task-space variable impedance, the law selected by options[MSRM_OPTION_CONTROLLER] = MSRM_CONTROLLER_ABSM, _SM or _PD, adaptation, allocation to cable tensions and chamber pressures), zero-order hold (paper: Eq. 12-25, 27/47, 40; Sec. 2).
 *
 * Inputs:
 *   arg[0] t          scalar  [s] time since the start of the run; it enters only the periodic profile, so firmware passes t mod the profile period from a tick count (MSRM_PROFILE_DEFAULT_PERIOD_TICKS in msrm_layout.h)
 *   arg[1] q          4x1     [1/m] measured configuration
 *   arg[2] qd         4x1     [1/m/s] measured configuration velocity
 *   arg[3] state      20x1    [mixed] controller state: I [N m^2 s | N m s], p0 [N m^2 s | N m s], Dhat [1/(m s^2) | rad/s^2], q_r [1/m | rad], qd_r [1/(m s) | rad/s] (2n each; MSRM_STATE_* in msrm_layout.h)
 *   arg[4] q0         4x1     [1/m] set point (Omega_d); with a trajectory its start q*(0)
 *   arg[5] params     19x1    [SI] nominal model parameters (MSRM_PARAM_* in msrm_layout.h)
 *   arg[6] gains      13x1    [mixed] gains (MSRM_GAIN_* in msrm_layout.h)
 *   arg[7] options    7x1     [1] controller choice and 0/1 flags (MSRM_OPTION_* in msrm_layout.h)
 *   arg[8] profile    11x1    [mixed] impedance profile parameters (MSRM_PROFILE_* in msrm_layout.h)
 *   arg[9] tau_meas   4x1     [N m^2 | N m] measured external load (used only with ideal compensation)
 *   arg[10] actuators  9x1     [mixed] actuator limits of the allocation (MSRM_ACT_* in msrm_layout.h)
 *   arg[11] trajectory 35x1    [mixed] set-point trajectory q*(t) around q0: minimum-jerk moves and a harmonic term, all 0 for the constant set point (MSRM_TRAJ_* in msrm_layout.h)
 * Outputs:
 *   res[0] tau        4x1     [N m^2 | N m] actuation torque tau_c (generalized force)
 *   res[1] state_next 20x1    [mixed] state after one period
 *   res[2] log        68x1    [mixed] r, tau_hat_e, q_r, qd_r, qdd_r, s, e_p, e_p_dot, Dhat, vdot_eq32, vdot_exact, V2, M_d, C_d, K_d, tension, pressure, tau_unrealised, saturated, rank_deficient, rcond, q_des (MSRM_LOG_* in msrm_layout.h)
 *   res[3] tension    6x1     [N] cable tensions T_ij in [T_min, T_max] (module i, cable j): what firmware sends to the cable drives; on a physical robot run the curvature-vector chart's step (the (kappa, phi) model's k_phi spring is anisotropic, docs/model.md)
 *   res[4] pressure   6x1     [Pa] chamber pressures in [0, p_max] (zeros unless actuators[MSRM_ACT_CHAMBERS] = 1)
 * Operations: 6179 arithmetic (6453 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 12 pointers, res 5; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: tau may be the memory of q; tau may be the memory of qd; state_next may be the memory of state; tau may be the memory of q0; tau may be the memory of tau_meas; no other output may overlap an input (checked on this code).
 * msrm_control_step_task_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_control_step_task(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_step_task_checkout(void);
void msrm_control_step_task_release(int mem);
void msrm_control_step_task_incref(void);
void msrm_control_step_task_decref(void);
casadi_int msrm_control_step_task_n_in(void);
casadi_int msrm_control_step_task_n_out(void);
casadi_real msrm_control_step_task_default_in(casadi_int i);
const char* msrm_control_step_task_name_in(casadi_int i);
const char* msrm_control_step_task_name_out(casadi_int i);
const casadi_int* msrm_control_step_task_sparsity_in(casadi_int i);
const casadi_int* msrm_control_step_task_sparsity_out(casadi_int i);
int msrm_control_step_task_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_step_task_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_step_task_SZ_ARG 12
#define msrm_control_step_task_SZ_RES 5
#define msrm_control_step_task_SZ_IW 0
#define msrm_control_step_task_SZ_W 0
#define MSRM_CONTROL_STEP_TASK_SZ_ARG msrm_control_step_task_SZ_ARG
#define MSRM_CONTROL_STEP_TASK_SZ_RES msrm_control_step_task_SZ_RES
#define MSRM_CONTROL_STEP_TASK_SZ_IW msrm_control_step_task_SZ_IW
#define MSRM_CONTROL_STEP_TASK_SZ_W msrm_control_step_task_SZ_W
#define MSRM_CONTROL_STEP_TASK_IN_T 0
#define MSRM_CONTROL_STEP_TASK_IN_T_SIZE 1
#define MSRM_CONTROL_STEP_TASK_IN_Q 1
#define MSRM_CONTROL_STEP_TASK_IN_Q_SIZE 4
#define MSRM_CONTROL_STEP_TASK_IN_QD 2
#define MSRM_CONTROL_STEP_TASK_IN_QD_SIZE 4
#define MSRM_CONTROL_STEP_TASK_IN_STATE 3
#define MSRM_CONTROL_STEP_TASK_IN_STATE_SIZE 20
#define MSRM_CONTROL_STEP_TASK_IN_Q0 4
#define MSRM_CONTROL_STEP_TASK_IN_Q0_SIZE 4
#define MSRM_CONTROL_STEP_TASK_IN_PARAMS 5
#define MSRM_CONTROL_STEP_TASK_IN_PARAMS_SIZE 19
#define MSRM_CONTROL_STEP_TASK_IN_GAINS 6
#define MSRM_CONTROL_STEP_TASK_IN_GAINS_SIZE 13
#define MSRM_CONTROL_STEP_TASK_IN_OPTIONS 7
#define MSRM_CONTROL_STEP_TASK_IN_OPTIONS_SIZE 7
#define MSRM_CONTROL_STEP_TASK_IN_PROFILE 8
#define MSRM_CONTROL_STEP_TASK_IN_PROFILE_SIZE 11
#define MSRM_CONTROL_STEP_TASK_IN_TAU_MEAS 9
#define MSRM_CONTROL_STEP_TASK_IN_TAU_MEAS_SIZE 4
#define MSRM_CONTROL_STEP_TASK_IN_ACTUATORS 10
#define MSRM_CONTROL_STEP_TASK_IN_ACTUATORS_SIZE 9
#define MSRM_CONTROL_STEP_TASK_IN_TRAJECTORY 11
#define MSRM_CONTROL_STEP_TASK_IN_TRAJECTORY_SIZE 35
#define MSRM_CONTROL_STEP_TASK_OUT_TAU 0
#define MSRM_CONTROL_STEP_TASK_OUT_TAU_SIZE 4
#define MSRM_CONTROL_STEP_TASK_OUT_STATE_NEXT 1
#define MSRM_CONTROL_STEP_TASK_OUT_STATE_NEXT_SIZE 20
#define MSRM_CONTROL_STEP_TASK_OUT_LOG 2
#define MSRM_CONTROL_STEP_TASK_OUT_LOG_SIZE 68
#define MSRM_CONTROL_STEP_TASK_OUT_TENSION 3
#define MSRM_CONTROL_STEP_TASK_OUT_TENSION_SIZE 6
#define MSRM_CONTROL_STEP_TASK_OUT_PRESSURE 4
#define MSRM_CONTROL_STEP_TASK_OUT_PRESSURE_SIZE 6

/* Typed entry point of msrm_control_step_task: one named pointer per port instead of arg[]/res[] (units,
 * NULL and in-place rules as in the block above); iw and w as stated there (NULL when
 * unused). Returns what msrm_control_step_task returns (0: success). */
typedef struct msrm_control_step_task_in {
  const casadi_real* t; /* 1 element(s) [s] */
  const casadi_real* q; /* 4 element(s) [1/m] */
  const casadi_real* qd; /* 4 element(s) [1/m/s] */
  const casadi_real* state; /* 20 element(s) [mixed] */
  const casadi_real* q0; /* 4 element(s) [1/m] */
  const casadi_real* params; /* 19 element(s) [SI] */
  const casadi_real* gains; /* 13 element(s) [mixed] */
  const casadi_real* options; /* 7 element(s) [1] */
  const casadi_real* profile; /* 11 element(s) [mixed] */
  const casadi_real* tau_meas; /* 4 element(s) [N m^2 | N m] */
  const casadi_real* actuators; /* 9 element(s) [mixed] */
  const casadi_real* trajectory; /* 35 element(s) [mixed] */
} msrm_control_step_task_in;
typedef struct msrm_control_step_task_out {
  casadi_real* tau; /* 4 element(s) [N m^2 | N m] */
  casadi_real* state_next; /* 20 element(s) [mixed] */
  casadi_real* log; /* 68 element(s) [mixed] */
  casadi_real* tension; /* 6 element(s) [N] */
  casadi_real* pressure; /* 6 element(s) [Pa] */
} msrm_control_step_task_out;
static inline int msrm_control_step_task_call(const msrm_control_step_task_in* in, const msrm_control_step_task_out* out,
                                 casadi_int* iw, casadi_real* w) {
  const casadi_real* arg[MSRM_CONTROL_STEP_TASK_SZ_ARG];
  casadi_real* res[MSRM_CONTROL_STEP_TASK_SZ_RES];
  arg[MSRM_CONTROL_STEP_TASK_IN_T] = in->t;
  arg[MSRM_CONTROL_STEP_TASK_IN_Q] = in->q;
  arg[MSRM_CONTROL_STEP_TASK_IN_QD] = in->qd;
  arg[MSRM_CONTROL_STEP_TASK_IN_STATE] = in->state;
  arg[MSRM_CONTROL_STEP_TASK_IN_Q0] = in->q0;
  arg[MSRM_CONTROL_STEP_TASK_IN_PARAMS] = in->params;
  arg[MSRM_CONTROL_STEP_TASK_IN_GAINS] = in->gains;
  arg[MSRM_CONTROL_STEP_TASK_IN_OPTIONS] = in->options;
  arg[MSRM_CONTROL_STEP_TASK_IN_PROFILE] = in->profile;
  arg[MSRM_CONTROL_STEP_TASK_IN_TAU_MEAS] = in->tau_meas;
  arg[MSRM_CONTROL_STEP_TASK_IN_ACTUATORS] = in->actuators;
  arg[MSRM_CONTROL_STEP_TASK_IN_TRAJECTORY] = in->trajectory;
  res[MSRM_CONTROL_STEP_TASK_OUT_TAU] = out->tau;
  res[MSRM_CONTROL_STEP_TASK_OUT_STATE_NEXT] = out->state_next;
  res[MSRM_CONTROL_STEP_TASK_OUT_LOG] = out->log;
  res[MSRM_CONTROL_STEP_TASK_OUT_TENSION] = out->tension;
  res[MSRM_CONTROL_STEP_TASK_OUT_PRESSURE] = out->pressure;
  return msrm_control_step_task(arg, res, iw, w, 0);
}

#define msrm_control_step_task_batch msrm_cv_control_step_task_batch
#define msrm_control_step_task_batch_checkout msrm_cv_control_step_task_batch_checkout
#define msrm_control_step_task_batch_release msrm_cv_control_step_task_batch_release
#define msrm_control_step_task_batch_incref msrm_cv_control_step_task_batch_incref
#define msrm_control_step_task_batch_decref msrm_cv_control_step_task_batch_decref
#define msrm_control_step_task_batch_n_in msrm_cv_control_step_task_batch_n_in
#define msrm_control_step_task_batch_n_out msrm_cv_control_step_task_batch_n_out
#define msrm_control_step_task_batch_default_in msrm_cv_control_step_task_batch_default_in
#define msrm_control_step_task_batch_name_in msrm_cv_control_step_task_batch_name_in
#define msrm_control_step_task_batch_name_out msrm_cv_control_step_task_batch_name_out
#define msrm_control_step_task_batch_sparsity_in msrm_cv_control_step_task_batch_sparsity_in
#define msrm_control_step_task_batch_sparsity_out msrm_cv_control_step_task_batch_sparsity_out
#define msrm_control_step_task_batch_work msrm_cv_control_step_task_batch_work
#define msrm_control_step_task_batch_work_bytes msrm_cv_control_step_task_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_step_task_batch
 *
 * msrm_control_step_task for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 36 pointers, res 15; iw unused: pass NULL; w: casadi_real[7155]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_control_step_task_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_step_task_batch_checkout(void);
void msrm_control_step_task_batch_release(int mem);
void msrm_control_step_task_batch_incref(void);
void msrm_control_step_task_batch_decref(void);
casadi_int msrm_control_step_task_batch_n_in(void);
casadi_int msrm_control_step_task_batch_n_out(void);
casadi_real msrm_control_step_task_batch_default_in(casadi_int i);
const char* msrm_control_step_task_batch_name_in(casadi_int i);
const char* msrm_control_step_task_batch_name_out(casadi_int i);
const casadi_int* msrm_control_step_task_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_control_step_task_batch_sparsity_out(casadi_int i);
int msrm_control_step_task_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_step_task_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_step_task_batch_SZ_ARG 36
#define msrm_control_step_task_batch_SZ_RES 15
#define msrm_control_step_task_batch_SZ_IW 0
#define msrm_control_step_task_batch_SZ_W 7155
#define MSRM_CONTROL_STEP_TASK_BATCH_SZ_ARG msrm_control_step_task_batch_SZ_ARG
#define MSRM_CONTROL_STEP_TASK_BATCH_SZ_RES msrm_control_step_task_batch_SZ_RES
#define MSRM_CONTROL_STEP_TASK_BATCH_SZ_IW msrm_control_step_task_batch_SZ_IW
#define MSRM_CONTROL_STEP_TASK_BATCH_SZ_W msrm_control_step_task_batch_SZ_W

#define msrm_control_initial_state msrm_cv_control_initial_state
#define msrm_control_initial_state_checkout msrm_cv_control_initial_state_checkout
#define msrm_control_initial_state_release msrm_cv_control_initial_state_release
#define msrm_control_initial_state_incref msrm_cv_control_initial_state_incref
#define msrm_control_initial_state_decref msrm_cv_control_initial_state_decref
#define msrm_control_initial_state_n_in msrm_cv_control_initial_state_n_in
#define msrm_control_initial_state_n_out msrm_cv_control_initial_state_n_out
#define msrm_control_initial_state_default_in msrm_cv_control_initial_state_default_in
#define msrm_control_initial_state_name_in msrm_cv_control_initial_state_name_in
#define msrm_control_initial_state_name_out msrm_cv_control_initial_state_name_out
#define msrm_control_initial_state_sparsity_in msrm_cv_control_initial_state_sparsity_in
#define msrm_control_initial_state_sparsity_out msrm_cv_control_initial_state_sparsity_out
#define msrm_control_initial_state_work msrm_cv_control_initial_state_work
#define msrm_control_initial_state_work_bytes msrm_cv_control_initial_state_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_initial_state
 *
 * Controller state at the first sample: I = 0, p0 = M(q) qd, Dhat = 0, q_r = q0, qd_r = 0 (paper: Eq. 40, 27).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m] measured configuration
 *   arg[1] qd         4x1     [1/m/s] measured configuration velocity
 *   arg[2] q0         4x1     [1/m] set point (Omega_d); with a trajectory its start q*(0)
 *   arg[3] params     19x1    [SI] nominal model parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] state      20x1    [mixed] initial controller state
 * Operations: 574 arithmetic (634 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 4 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * msrm_control_initial_state_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_control_initial_state(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_initial_state_checkout(void);
void msrm_control_initial_state_release(int mem);
void msrm_control_initial_state_incref(void);
void msrm_control_initial_state_decref(void);
casadi_int msrm_control_initial_state_n_in(void);
casadi_int msrm_control_initial_state_n_out(void);
casadi_real msrm_control_initial_state_default_in(casadi_int i);
const char* msrm_control_initial_state_name_in(casadi_int i);
const char* msrm_control_initial_state_name_out(casadi_int i);
const casadi_int* msrm_control_initial_state_sparsity_in(casadi_int i);
const casadi_int* msrm_control_initial_state_sparsity_out(casadi_int i);
int msrm_control_initial_state_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_initial_state_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_initial_state_SZ_ARG 4
#define msrm_control_initial_state_SZ_RES 1
#define msrm_control_initial_state_SZ_IW 0
#define msrm_control_initial_state_SZ_W 0
#define MSRM_CONTROL_INITIAL_STATE_SZ_ARG msrm_control_initial_state_SZ_ARG
#define MSRM_CONTROL_INITIAL_STATE_SZ_RES msrm_control_initial_state_SZ_RES
#define MSRM_CONTROL_INITIAL_STATE_SZ_IW msrm_control_initial_state_SZ_IW
#define MSRM_CONTROL_INITIAL_STATE_SZ_W msrm_control_initial_state_SZ_W
#define MSRM_CONTROL_INITIAL_STATE_IN_Q 0
#define MSRM_CONTROL_INITIAL_STATE_IN_Q_SIZE 4
#define MSRM_CONTROL_INITIAL_STATE_IN_QD 1
#define MSRM_CONTROL_INITIAL_STATE_IN_QD_SIZE 4
#define MSRM_CONTROL_INITIAL_STATE_IN_Q0 2
#define MSRM_CONTROL_INITIAL_STATE_IN_Q0_SIZE 4
#define MSRM_CONTROL_INITIAL_STATE_IN_PARAMS 3
#define MSRM_CONTROL_INITIAL_STATE_IN_PARAMS_SIZE 19
#define MSRM_CONTROL_INITIAL_STATE_OUT_STATE 0
#define MSRM_CONTROL_INITIAL_STATE_OUT_STATE_SIZE 20

/* Typed entry point of msrm_control_initial_state: one named pointer per port instead of arg[]/res[] (units,
 * NULL and in-place rules as in the block above); iw and w as stated there (NULL when
 * unused). Returns what msrm_control_initial_state returns (0: success). */
typedef struct msrm_control_initial_state_in {
  const casadi_real* q; /* 4 element(s) [1/m] */
  const casadi_real* qd; /* 4 element(s) [1/m/s] */
  const casadi_real* q0; /* 4 element(s) [1/m] */
  const casadi_real* params; /* 19 element(s) [SI] */
} msrm_control_initial_state_in;
typedef struct msrm_control_initial_state_out {
  casadi_real* state; /* 20 element(s) [mixed] */
} msrm_control_initial_state_out;
static inline int msrm_control_initial_state_call(const msrm_control_initial_state_in* in, const msrm_control_initial_state_out* out,
                                 casadi_int* iw, casadi_real* w) {
  const casadi_real* arg[MSRM_CONTROL_INITIAL_STATE_SZ_ARG];
  casadi_real* res[MSRM_CONTROL_INITIAL_STATE_SZ_RES];
  arg[MSRM_CONTROL_INITIAL_STATE_IN_Q] = in->q;
  arg[MSRM_CONTROL_INITIAL_STATE_IN_QD] = in->qd;
  arg[MSRM_CONTROL_INITIAL_STATE_IN_Q0] = in->q0;
  arg[MSRM_CONTROL_INITIAL_STATE_IN_PARAMS] = in->params;
  res[MSRM_CONTROL_INITIAL_STATE_OUT_STATE] = out->state;
  return msrm_control_initial_state(arg, res, iw, w, 0);
}

#define msrm_control_initial_state_batch msrm_cv_control_initial_state_batch
#define msrm_control_initial_state_batch_checkout msrm_cv_control_initial_state_batch_checkout
#define msrm_control_initial_state_batch_release msrm_cv_control_initial_state_batch_release
#define msrm_control_initial_state_batch_incref msrm_cv_control_initial_state_batch_incref
#define msrm_control_initial_state_batch_decref msrm_cv_control_initial_state_batch_decref
#define msrm_control_initial_state_batch_n_in msrm_cv_control_initial_state_batch_n_in
#define msrm_control_initial_state_batch_n_out msrm_cv_control_initial_state_batch_n_out
#define msrm_control_initial_state_batch_default_in msrm_cv_control_initial_state_batch_default_in
#define msrm_control_initial_state_batch_name_in msrm_cv_control_initial_state_batch_name_in
#define msrm_control_initial_state_batch_name_out msrm_cv_control_initial_state_batch_name_out
#define msrm_control_initial_state_batch_sparsity_in msrm_cv_control_initial_state_batch_sparsity_in
#define msrm_control_initial_state_batch_sparsity_out msrm_cv_control_initial_state_batch_sparsity_out
#define msrm_control_initial_state_batch_work msrm_cv_control_initial_state_batch_work
#define msrm_control_initial_state_batch_work_bytes msrm_cv_control_initial_state_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_initial_state_batch
 *
 * msrm_control_initial_state for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 12 pointers, res 3; iw unused: pass NULL; w: casadi_real[1355]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_control_initial_state_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_initial_state_batch_checkout(void);
void msrm_control_initial_state_batch_release(int mem);
void msrm_control_initial_state_batch_incref(void);
void msrm_control_initial_state_batch_decref(void);
casadi_int msrm_control_initial_state_batch_n_in(void);
casadi_int msrm_control_initial_state_batch_n_out(void);
casadi_real msrm_control_initial_state_batch_default_in(casadi_int i);
const char* msrm_control_initial_state_batch_name_in(casadi_int i);
const char* msrm_control_initial_state_batch_name_out(casadi_int i);
const casadi_int* msrm_control_initial_state_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_control_initial_state_batch_sparsity_out(casadi_int i);
int msrm_control_initial_state_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_initial_state_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_initial_state_batch_SZ_ARG 12
#define msrm_control_initial_state_batch_SZ_RES 3
#define msrm_control_initial_state_batch_SZ_IW 0
#define msrm_control_initial_state_batch_SZ_W 1355
#define MSRM_CONTROL_INITIAL_STATE_BATCH_SZ_ARG msrm_control_initial_state_batch_SZ_ARG
#define MSRM_CONTROL_INITIAL_STATE_BATCH_SZ_RES msrm_control_initial_state_batch_SZ_RES
#define MSRM_CONTROL_INITIAL_STATE_BATCH_SZ_IW msrm_control_initial_state_batch_SZ_IW
#define MSRM_CONTROL_INITIAL_STATE_BATCH_SZ_W msrm_control_initial_state_batch_SZ_W

#define msrm_control_allocate msrm_cv_control_allocate
#define msrm_control_allocate_checkout msrm_cv_control_allocate_checkout
#define msrm_control_allocate_release msrm_cv_control_allocate_release
#define msrm_control_allocate_incref msrm_cv_control_allocate_incref
#define msrm_control_allocate_decref msrm_cv_control_allocate_decref
#define msrm_control_allocate_n_in msrm_cv_control_allocate_n_in
#define msrm_control_allocate_n_out msrm_cv_control_allocate_n_out
#define msrm_control_allocate_default_in msrm_cv_control_allocate_default_in
#define msrm_control_allocate_name_in msrm_cv_control_allocate_name_in
#define msrm_control_allocate_name_out msrm_cv_control_allocate_name_out
#define msrm_control_allocate_sparsity_in msrm_cv_control_allocate_sparsity_in
#define msrm_control_allocate_sparsity_out msrm_cv_control_allocate_sparsity_out
#define msrm_control_allocate_work msrm_cv_control_allocate_work
#define msrm_control_allocate_work_bytes msrm_cv_control_allocate_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_allocate
 *
 * Pull-only cable tensions and push-only chamber pressures for a demanded generalized force, with the saturation and rank-loss report (control/allocation.py) (paper: Sec. 2, Eq. 3 (virtual work)).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration
 *   arg[1] tau        4x1     [N m^2 | N m] demanded generalized force
 *   arg[2] actuators  9x1     [mixed] actuator limits (MSRM_ACT_* in msrm_layout.h)
 *   arg[3] params     19x1    [SI] nominal model parameters
 * Outputs:
 *   res[0] tension    6x1     [N] cable tensions T_ij in [T_min, T_max] (module i, cable j): what firmware sends to the cable drives; on a physical robot run the curvature-vector chart's step (the (kappa, phi) model's k_phi spring is anisotropic, docs/model.md)
 *   res[1] pressure   6x1     [Pa] chamber pressures in [0, p_max] (zeros unless actuators[MSRM_ACT_CHAMBERS] = 1)
 *   res[2] tau_unrealised 4x1     [N m^2 | N m] demanded minus realised generalized force
 *   res[3] saturated  2x1     [1] 1: the module's demand was scaled
 *   res[4] rank_deficient 2x1     [1] 1: the module's chart Jacobian lost rank (rcond < rank_tol)
 *   res[5] rcond      2x1     [1] reciprocal condition of the scaled chart Jacobian
 * Operations: 829 arithmetic (887 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 4 pointers, res 6; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: tau_unrealised may be the memory of q; tau_unrealised may be the memory of tau; no other output may overlap an input (checked on this code).
 * msrm_control_allocate_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_control_allocate(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_allocate_checkout(void);
void msrm_control_allocate_release(int mem);
void msrm_control_allocate_incref(void);
void msrm_control_allocate_decref(void);
casadi_int msrm_control_allocate_n_in(void);
casadi_int msrm_control_allocate_n_out(void);
casadi_real msrm_control_allocate_default_in(casadi_int i);
const char* msrm_control_allocate_name_in(casadi_int i);
const char* msrm_control_allocate_name_out(casadi_int i);
const casadi_int* msrm_control_allocate_sparsity_in(casadi_int i);
const casadi_int* msrm_control_allocate_sparsity_out(casadi_int i);
int msrm_control_allocate_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_allocate_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_allocate_SZ_ARG 4
#define msrm_control_allocate_SZ_RES 6
#define msrm_control_allocate_SZ_IW 0
#define msrm_control_allocate_SZ_W 0
#define MSRM_CONTROL_ALLOCATE_SZ_ARG msrm_control_allocate_SZ_ARG
#define MSRM_CONTROL_ALLOCATE_SZ_RES msrm_control_allocate_SZ_RES
#define MSRM_CONTROL_ALLOCATE_SZ_IW msrm_control_allocate_SZ_IW
#define MSRM_CONTROL_ALLOCATE_SZ_W msrm_control_allocate_SZ_W
#define MSRM_CONTROL_ALLOCATE_IN_Q 0
#define MSRM_CONTROL_ALLOCATE_IN_Q_SIZE 4
#define MSRM_CONTROL_ALLOCATE_IN_TAU 1
#define MSRM_CONTROL_ALLOCATE_IN_TAU_SIZE 4
#define MSRM_CONTROL_ALLOCATE_IN_ACTUATORS 2
#define MSRM_CONTROL_ALLOCATE_IN_ACTUATORS_SIZE 9
#define MSRM_CONTROL_ALLOCATE_IN_PARAMS 3
#define MSRM_CONTROL_ALLOCATE_IN_PARAMS_SIZE 19
#define MSRM_CONTROL_ALLOCATE_OUT_TENSION 0
#define MSRM_CONTROL_ALLOCATE_OUT_TENSION_SIZE 6
#define MSRM_CONTROL_ALLOCATE_OUT_PRESSURE 1
#define MSRM_CONTROL_ALLOCATE_OUT_PRESSURE_SIZE 6
#define MSRM_CONTROL_ALLOCATE_OUT_TAU_UNREALISED 2
#define MSRM_CONTROL_ALLOCATE_OUT_TAU_UNREALISED_SIZE 4
#define MSRM_CONTROL_ALLOCATE_OUT_SATURATED 3
#define MSRM_CONTROL_ALLOCATE_OUT_SATURATED_SIZE 2
#define MSRM_CONTROL_ALLOCATE_OUT_RANK_DEFICIENT 4
#define MSRM_CONTROL_ALLOCATE_OUT_RANK_DEFICIENT_SIZE 2
#define MSRM_CONTROL_ALLOCATE_OUT_RCOND 5
#define MSRM_CONTROL_ALLOCATE_OUT_RCOND_SIZE 2

/* Typed entry point of msrm_control_allocate: one named pointer per port instead of arg[]/res[] (units,
 * NULL and in-place rules as in the block above); iw and w as stated there (NULL when
 * unused). Returns what msrm_control_allocate returns (0: success). */
typedef struct msrm_control_allocate_in {
  const casadi_real* q; /* 4 element(s) [1/m, rad] */
  const casadi_real* tau; /* 4 element(s) [N m^2 | N m] */
  const casadi_real* actuators; /* 9 element(s) [mixed] */
  const casadi_real* params; /* 19 element(s) [SI] */
} msrm_control_allocate_in;
typedef struct msrm_control_allocate_out {
  casadi_real* tension; /* 6 element(s) [N] */
  casadi_real* pressure; /* 6 element(s) [Pa] */
  casadi_real* tau_unrealised; /* 4 element(s) [N m^2 | N m] */
  casadi_real* saturated; /* 2 element(s) [1] */
  casadi_real* rank_deficient; /* 2 element(s) [1] */
  casadi_real* rcond; /* 2 element(s) [1] */
} msrm_control_allocate_out;
static inline int msrm_control_allocate_call(const msrm_control_allocate_in* in, const msrm_control_allocate_out* out,
                                 casadi_int* iw, casadi_real* w) {
  const casadi_real* arg[MSRM_CONTROL_ALLOCATE_SZ_ARG];
  casadi_real* res[MSRM_CONTROL_ALLOCATE_SZ_RES];
  arg[MSRM_CONTROL_ALLOCATE_IN_Q] = in->q;
  arg[MSRM_CONTROL_ALLOCATE_IN_TAU] = in->tau;
  arg[MSRM_CONTROL_ALLOCATE_IN_ACTUATORS] = in->actuators;
  arg[MSRM_CONTROL_ALLOCATE_IN_PARAMS] = in->params;
  res[MSRM_CONTROL_ALLOCATE_OUT_TENSION] = out->tension;
  res[MSRM_CONTROL_ALLOCATE_OUT_PRESSURE] = out->pressure;
  res[MSRM_CONTROL_ALLOCATE_OUT_TAU_UNREALISED] = out->tau_unrealised;
  res[MSRM_CONTROL_ALLOCATE_OUT_SATURATED] = out->saturated;
  res[MSRM_CONTROL_ALLOCATE_OUT_RANK_DEFICIENT] = out->rank_deficient;
  res[MSRM_CONTROL_ALLOCATE_OUT_RCOND] = out->rcond;
  return msrm_control_allocate(arg, res, iw, w, 0);
}

#define msrm_control_allocate_batch msrm_cv_control_allocate_batch
#define msrm_control_allocate_batch_checkout msrm_cv_control_allocate_batch_checkout
#define msrm_control_allocate_batch_release msrm_cv_control_allocate_batch_release
#define msrm_control_allocate_batch_incref msrm_cv_control_allocate_batch_incref
#define msrm_control_allocate_batch_decref msrm_cv_control_allocate_batch_decref
#define msrm_control_allocate_batch_n_in msrm_cv_control_allocate_batch_n_in
#define msrm_control_allocate_batch_n_out msrm_cv_control_allocate_batch_n_out
#define msrm_control_allocate_batch_default_in msrm_cv_control_allocate_batch_default_in
#define msrm_control_allocate_batch_name_in msrm_cv_control_allocate_batch_name_in
#define msrm_control_allocate_batch_name_out msrm_cv_control_allocate_batch_name_out
#define msrm_control_allocate_batch_sparsity_in msrm_cv_control_allocate_batch_sparsity_in
#define msrm_control_allocate_batch_sparsity_out msrm_cv_control_allocate_batch_sparsity_out
#define msrm_control_allocate_batch_work msrm_cv_control_allocate_batch_work
#define msrm_control_allocate_batch_work_bytes msrm_cv_control_allocate_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_control_allocate_batch
 *
 * msrm_control_allocate for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 12 pointers, res 18; iw unused: pass NULL; w: casadi_real[1480]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_control_allocate_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_control_allocate_batch_checkout(void);
void msrm_control_allocate_batch_release(int mem);
void msrm_control_allocate_batch_incref(void);
void msrm_control_allocate_batch_decref(void);
casadi_int msrm_control_allocate_batch_n_in(void);
casadi_int msrm_control_allocate_batch_n_out(void);
casadi_real msrm_control_allocate_batch_default_in(casadi_int i);
const char* msrm_control_allocate_batch_name_in(casadi_int i);
const char* msrm_control_allocate_batch_name_out(casadi_int i);
const casadi_int* msrm_control_allocate_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_control_allocate_batch_sparsity_out(casadi_int i);
int msrm_control_allocate_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_control_allocate_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_control_allocate_batch_SZ_ARG 12
#define msrm_control_allocate_batch_SZ_RES 18
#define msrm_control_allocate_batch_SZ_IW 0
#define msrm_control_allocate_batch_SZ_W 1480
#define MSRM_CONTROL_ALLOCATE_BATCH_SZ_ARG msrm_control_allocate_batch_SZ_ARG
#define MSRM_CONTROL_ALLOCATE_BATCH_SZ_RES msrm_control_allocate_batch_SZ_RES
#define MSRM_CONTROL_ALLOCATE_BATCH_SZ_IW msrm_control_allocate_batch_SZ_IW
#define MSRM_CONTROL_ALLOCATE_BATCH_SZ_W msrm_control_allocate_batch_SZ_W

/* Configuration this file was compiled with (CasADi version, sizes of the C types). */
void msrm_cv_control__casadi_version(int* major, int* minor, int* patch);
int msrm_cv_control__casadi_int_size(void);
int msrm_cv_control__casadi_real_size(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* MSRM_CV_CONTROL_HOST_H */
