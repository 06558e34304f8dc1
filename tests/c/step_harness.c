/* Runs the float controller step (generated/float/msrm_control.c) in closed form over a
 * recorded trajectory: the state is fed back by the harness itself, as firmware would.
 * Input: one line "state q0 params gains options profile", then one line per tick "t q qd tau_meas".
 * Output: one line per tick with tau. */
#include <stdio.h>

#include "msrm_control.h"
#include "msrm_layout.h"

#define F MSRM_CONTROL_STEP
#define NX MSRM_CONTROL_STEP_IN_STATE_SIZE

static int read_vec(FILE* f, float* v, int n) {
  int i;
  for (i = 0; i < n; ++i) {
    double x;
    if (fscanf(f, "%lf", &x) != 1) return 0;
    v[i] = (float)x;
  }
  return 1;
}

int main(int argc, char** argv) {
  static float state[NX], next[NX], q0[MSRM_CONTROL_STEP_IN_Q0_SIZE];
  static float params[MSRM_CONTROL_STEP_IN_PARAMS_SIZE];
  static float gains[MSRM_CONTROL_STEP_IN_GAINS_SIZE];
  static float options[MSRM_CONTROL_STEP_IN_OPTIONS_SIZE];
  static float profile[MSRM_CONTROL_STEP_IN_PROFILE_SIZE];
  static float t[1], q[MSRM_CONTROL_STEP_IN_Q_SIZE], qd[MSRM_CONTROL_STEP_IN_QD_SIZE];
  static float tau_meas[MSRM_CONTROL_STEP_IN_TAU_MEAS_SIZE];
  static float tau[MSRM_CONTROL_STEP_OUT_TAU_SIZE], log_[MSRM_CONTROL_STEP_OUT_LOG_SIZE];
  static float w[MSRM_CONTROL_STEP_SZ_W + 1];
  static int iw[MSRM_CONTROL_STEP_SZ_IW + 1];
  const float* arg[MSRM_CONTROL_STEP_SZ_ARG];
  float* res[MSRM_CONTROL_STEP_SZ_RES];
  FILE* f;
  int i;
  if (argc != 2 || !(f = fopen(argv[1], "r"))) return 2;
  if (!read_vec(f, state, NX) || !read_vec(f, q0, MSRM_CONTROL_STEP_IN_Q0_SIZE) ||
      !read_vec(f, params, MSRM_CONTROL_STEP_IN_PARAMS_SIZE) ||
      !read_vec(f, gains, MSRM_CONTROL_STEP_IN_GAINS_SIZE) ||
      !read_vec(f, options, MSRM_CONTROL_STEP_IN_OPTIONS_SIZE) ||
      !read_vec(f, profile, MSRM_CONTROL_STEP_IN_PROFILE_SIZE)) return 3;
  arg[MSRM_CONTROL_STEP_IN_T] = t;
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
  res[MSRM_CONTROL_STEP_OUT_STATE_NEXT] = next;
  res[MSRM_CONTROL_STEP_OUT_LOG] = log_;
  res[MSRM_CONTROL_STEP_OUT_TENSION] = NULL;
  res[MSRM_CONTROL_STEP_OUT_PRESSURE] = NULL;
  while (read_vec(f, t, 1) && read_vec(f, q, MSRM_CONTROL_STEP_IN_Q_SIZE) &&
         read_vec(f, qd, MSRM_CONTROL_STEP_IN_QD_SIZE) &&
         read_vec(f, tau_meas, MSRM_CONTROL_STEP_IN_TAU_MEAS_SIZE)) {
    if (msrm_control_step(arg, res, iw, w, 0) != 0) return 4;
    for (i = 0; i < MSRM_CONTROL_STEP_OUT_TAU_SIZE; ++i) printf("%.9e ", (double)tau[i]);
    printf("\n");
    for (i = 0; i < NX; ++i) state[i] = next[i];
  }
  fclose(f);
  return 0;
}
