/* SPDX-License-Identifier: MIT */
/* The paper's closed loop on the float (firmware) build, written only from the generated
 * headers (issue 12, Must-show): the Table 3 parameters, Table 1 gains, the default options
 * and the Table 2 profile are copied from the static const defaults of msrm_layout.h, every
 * element is reached through its macro, and no number of the model is written here. Each tick runs the controller step
 * (msrm_control_step) at t = k dt, then integrates the plant M(q) qdd + h = tau over one period
 * dt with one classic RK4 step on the float forward dynamics (msrm_dynamics_forward_dynamics),
 * the torque held (zero-order hold), no external load, the nominal plant.
 *
 * Usage: closed_loop TICKS Q_1 ... Q_NQ   (initial configuration; zero velocity; set point 0)
 * Prints one line per tick k: k t q[NQ] qd[NQ] tau[NQ] q_r[NQ] (q, qd before the period). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "msrm_layout.h"
#include "msrm_control.h"
#include "msrm_dynamics.h"

#define NQ MSRM_NQ

/* Work arrays of the generated functions, at least one element (C has no empty arrays). */
#define AT_LEAST_ONE(n) ((n) > 0 ? (n) : 1)
static casadi_int iw_step[AT_LEAST_ONE(MSRM_CONTROL_STEP_SZ_IW)];
static casadi_int iw_init[AT_LEAST_ONE(MSRM_CONTROL_INITIAL_STATE_SZ_IW)];
static casadi_int iw_dyn[AT_LEAST_ONE(MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_IW)];
static float w_step[AT_LEAST_ONE(MSRM_CONTROL_STEP_SZ_W)];
static float w_init[AT_LEAST_ONE(MSRM_CONTROL_INITIAL_STATE_SZ_W)];
static float w_dyn[AT_LEAST_ONE(MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_W)];

static int forward_dynamics(const float* q, const float* qd, const float* tau,
                            const float* params, float* qdd) {
  const float* arg[MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_ARG];
  float* res[MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_RES];
  arg[MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_Q] = q;
  arg[MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_QD] = qd;
  arg[MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_TAU] = tau;
  arg[MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_PARAMS] = params;
  res[MSRM_DYNAMICS_FORWARD_DYNAMICS_OUT_QDD] = qdd;
  return msrm_dynamics_forward_dynamics(arg, res, iw_dyn, w_dyn, 0);
}

/* x = [q, qd]: dx/dt = [qd, qdd(q, qd, tau)]. */
static int derivative(const float* x, const float* tau, const float* params, float* dx) {
  memcpy(dx, x + NQ, sizeof(float) * NQ);
  return forward_dynamics(x, x + NQ, tau, params, dx + NQ);
}

/* One classic RK4 step of length h with tau held. */
static int rk4(float* x, const float* tau, const float* params, float h) {
  float k1[2 * NQ], k2[2 * NQ], k3[2 * NQ], k4[2 * NQ], y[2 * NQ];
  int i, err = derivative(x, tau, params, k1);
  for (i = 0; i < 2 * NQ; ++i) y[i] = x[i] + 0.5f * h * k1[i];
  err |= derivative(y, tau, params, k2);
  for (i = 0; i < 2 * NQ; ++i) y[i] = x[i] + 0.5f * h * k2[i];
  err |= derivative(y, tau, params, k3);
  for (i = 0; i < 2 * NQ; ++i) y[i] = x[i] + h * k3[i];
  err |= derivative(y, tau, params, k4);
  for (i = 0; i < 2 * NQ; ++i) x[i] += h / 6.0f * (k1[i] + 2.0f * k2[i] + 2.0f * k3[i] + k4[i]);
  return err;
}

static void print_vector(const float* v, int n) {
  int i;
  for (i = 0; i < n; ++i) printf(" %.9e", (double)v[i]);
}

int main(int argc, char** argv) {
  float params[MSRM_PARAM_SIZE], gains[MSRM_GAIN_SIZE], options[MSRM_OPTION_SIZE];
  float profile[MSRM_PROFILE_SIZE];
  float state[MSRM_STATE_SIZE], state_next[MSRM_STATE_SIZE], log_out[MSRM_LOG_SIZE];
  float x[2 * NQ], q0[NQ], tau[NQ], tau_meas[NQ], t, dt;
  msrm_control_step_in in;
  msrm_control_step_out out;
  msrm_control_initial_state_in init_in;
  msrm_control_initial_state_out init_out;
  long k, ticks;
  int i;
  if (argc != 2 + NQ) {
    fprintf(stderr, "usage: %s TICKS Q_1 ... Q_%d\n", argv[0], NQ);
    return 2;
  }
  ticks = strtol(argv[1], NULL, 10);
  memcpy(params, msrm_params_defaults_f, sizeof params);
  memcpy(gains, msrm_gains_defaults_f, sizeof gains);
  memcpy(options, msrm_options_defaults_f, sizeof options);
  memcpy(profile, msrm_profile_defaults_f, sizeof profile);
  options[MSRM_OPTION_CONTROLLER] = (float)MSRM_CONTROLLER_ABSM;
  for (i = 0; i < NQ; ++i) {
    x[i] = (float)strtod(argv[2 + i], NULL);
    x[NQ + i] = 0.0f;
    q0[i] = 0.0f;
    tau_meas[i] = 0.0f;
  }

  /* The typed entry points (msrm_control.h): named pointers instead of arg/res arrays. */
  init_in.q = x;
  init_in.qd = x + NQ;
  init_in.q0 = q0;
  init_in.params = params;
  init_out.state = state;
  if (msrm_control_initial_state_call(&init_in, &init_out, iw_init, w_init) != 0) return 3;
  in.t = &t;
  in.q = x;
  in.qd = x + NQ;
  in.state = state;
  in.q0 = q0;
  in.params = params;
  in.gains = gains;
  in.options = options;
  in.profile = profile;
  in.tau_meas = tau_meas;
  in.actuators = msrm_actuators_defaults_f;
  in.trajectory = msrm_trajectory_defaults_f; /* the constant set point q0 */
  out.tau = tau;
  out.state_next = state_next;
  out.log = log_out;
  out.tension = NULL; /* the allocation; also in the log */
  out.pressure = NULL;

  dt = gains[MSRM_GAIN_DT];
  for (k = 0; k < ticks; ++k) {
    t = (float)k * dt;
    if (msrm_control_step_call(&in, &out, iw_step, w_step) != 0) return 4;
    printf("%ld %.9e", k, (double)t);
    print_vector(x, 2 * NQ);
    print_vector(tau, NQ);
    print_vector(log_out + MSRM_LOG_Q_R(0), MSRM_LOG_Q_R_SIZE);
    printf("\n");
    if (rk4(x, tau, params, dt) != 0) return 5;
    memcpy(state, state_next, sizeof state);
  }
  return 0;
}
