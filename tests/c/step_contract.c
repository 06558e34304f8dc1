/* SPDX-License-Identifier: MIT */
/* Checks the promises of the controller step's header block on the float build (issue 12):
 * the log output may be NULL, an input may be NULL (reads as zeros), and state_next may be the
 * memory of state. Each variant must give bit-identical tau and state_next to the plain call.
 * Prints "ok" or the first broken promise; exit status 0 only when all hold. */
#include <stdio.h>
#include <string.h>

#include "msrm_layout.h"
#include "msrm_control.h"

#define NQ MSRM_NQ

static float params[MSRM_PARAM_SIZE], gains[MSRM_GAIN_SIZE], options[MSRM_OPTION_SIZE];
static float profile[MSRM_PROFILE_SIZE];
static float q[NQ] = {0.02f, -0.01f, 0.01f, -0.03f}, qd[NQ] = {0.1f, 0.2f, -0.3f, 0.05f};
static float q0[NQ], zeros[NQ];

/* One step; `state_next == state` runs it in place, `log_out == NULL` skips the log,
 * `tau_meas == NULL` passes a NULL input. */
static int step(float t, float* state, float* tau, float* state_next, float* log_out,
                const float* tau_meas) {
  const float* arg[MSRM_CONTROL_STEP_SZ_ARG];
  float* res[MSRM_CONTROL_STEP_SZ_RES];
  arg[MSRM_CONTROL_STEP_IN_T] = &t;
  arg[MSRM_CONTROL_STEP_IN_Q] = q;
  arg[MSRM_CONTROL_STEP_IN_QD] = qd;
  arg[MSRM_CONTROL_STEP_IN_STATE] = state;
  arg[MSRM_CONTROL_STEP_IN_Q0] = q0;
  arg[MSRM_CONTROL_STEP_IN_PARAMS] = params;
  arg[MSRM_CONTROL_STEP_IN_GAINS] = gains;
  arg[MSRM_CONTROL_STEP_IN_OPTIONS] = options;
  arg[MSRM_CONTROL_STEP_IN_PROFILE] = profile;
  arg[MSRM_CONTROL_STEP_IN_TAU_MEAS] = tau_meas;
  arg[MSRM_CONTROL_STEP_IN_ACTUATORS] = msrm_actuators_defaults_f;
  arg[MSRM_CONTROL_STEP_IN_TRAJECTORY] = msrm_trajectory_defaults_f;
  res[MSRM_CONTROL_STEP_OUT_TAU] = tau;
  res[MSRM_CONTROL_STEP_OUT_STATE_NEXT] = state_next;
  res[MSRM_CONTROL_STEP_OUT_LOG] = log_out;
  res[MSRM_CONTROL_STEP_OUT_TENSION] = NULL; /* also in the log */
  res[MSRM_CONTROL_STEP_OUT_PRESSURE] = NULL;
  return msrm_control_step(arg, res, NULL, NULL, 0); /* header: iw, w unused */
}

int main(void) {
  float state[MSRM_STATE_SIZE], next[MSRM_STATE_SIZE], log_out[MSRM_LOG_SIZE], tau[NQ];
  float state2[MSRM_STATE_SIZE], tau2[NQ];
  const float* arg[MSRM_CONTROL_INITIAL_STATE_SZ_ARG];
  float* res[MSRM_CONTROL_INITIAL_STATE_SZ_RES];
  int k;
  memcpy(params, msrm_params_defaults_f, sizeof params);
  memcpy(gains, msrm_gains_defaults_f, sizeof gains);
  memcpy(options, msrm_options_defaults_f, sizeof options);
  memcpy(profile, msrm_profile_defaults_f, sizeof profile);
  arg[MSRM_CONTROL_INITIAL_STATE_IN_Q] = q;
  arg[MSRM_CONTROL_INITIAL_STATE_IN_QD] = qd;
  arg[MSRM_CONTROL_INITIAL_STATE_IN_Q0] = q0;
  arg[MSRM_CONTROL_INITIAL_STATE_IN_PARAMS] = params;
  res[MSRM_CONTROL_INITIAL_STATE_OUT_STATE] = state;
  if (msrm_control_initial_state(arg, res, NULL, NULL, 0) != 0) return 3;
  /* a state with every entry non-zero, so that aliasing mistakes show */
  for (k = 0; k < 5; ++k) {
    if (step(0.001f * (float)k, state, tau, next, log_out, zeros) != 0) return 4;
    memcpy(state, next, sizeof state);
  }

  if (step(0.5f, state, tau, next, log_out, zeros) != 0) return 4;
  memcpy(state2, state, sizeof state);
  if (step(0.5f, state2, tau2, state2, NULL, NULL) != 0) return 4; /* in place, NULLs */
  if (memcmp(tau, tau2, sizeof tau) != 0) {
    printf("tau differs with state_next = state, log = NULL, tau_meas = NULL\n");
    return 1;
  }
  if (memcmp(next, state2, sizeof next) != 0) {
    printf("state_next differs when computed in place\n");
    return 1;
  }
  printf("ok\n");
  return 0;
}
