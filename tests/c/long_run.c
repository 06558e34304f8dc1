/* SPDX-License-Identifier: MIT */
/* Time that firmware can keep (issue 12): the float step at t near 1e5 s. With an integer
 * tick count k and t = (k mod MSRM_PROFILE_DEFAULT_PERIOD_TICKS) dt (msrm_layout.h) the
 * impedance profile keeps advancing; with a float clock t = k dt it does not.
 *
 * Usage: long_run K0 N wrapped|naive. Prints per tick k = K0 .. K0+N-1: k t M_d K_d. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "msrm_layout.h"
#include "msrm_control.h"

#define NQ MSRM_NQ

int main(int argc, char** argv) {
  float params[MSRM_PARAM_SIZE], gains[MSRM_GAIN_SIZE], options[MSRM_OPTION_SIZE];
  float profile[MSRM_PROFILE_SIZE];
  float state[MSRM_STATE_SIZE], next[MSRM_STATE_SIZE], log_out[MSRM_LOG_SIZE], tau[NQ];
  float q[NQ], qd[NQ], q0[NQ], t, dt;
  msrm_control_step_in in;
  msrm_control_step_out out;
  unsigned long k, k0, n;
  int i, wrapped;
  if (argc != 4) {
    fprintf(stderr, "usage: %s K0 N wrapped|naive\n", argv[0]);
    return 2;
  }
  k0 = strtoul(argv[1], NULL, 10);
  n = strtoul(argv[2], NULL, 10);
  wrapped = strcmp(argv[3], "wrapped") == 0;
  memcpy(params, msrm_params_defaults_f, sizeof params);
  memcpy(gains, msrm_gains_defaults_f, sizeof gains);
  memcpy(options, msrm_options_defaults_f, sizeof options);
  memcpy(profile, msrm_profile_defaults_f, sizeof profile);
  memset(state, 0, sizeof state);
  for (i = 0; i < NQ; ++i) q[i] = qd[i] = q0[i] = 0.0f;
  in.t = &t;
  in.q = q;
  in.qd = qd;
  in.state = state;
  in.q0 = q0;
  in.params = params;
  in.gains = gains;
  in.options = options;
  in.profile = profile;
  in.tau_meas = NULL; /* no measured load: reads as zeros */
  in.actuators = msrm_actuators_defaults_f;
  in.trajectory = msrm_trajectory_defaults_f; /* the constant set point q0 */
  out.tau = tau;
  out.state_next = next;
  out.log = log_out;
  out.tension = NULL;
  out.pressure = NULL;
  dt = gains[MSRM_GAIN_DT];
  for (k = k0; k < k0 + n; ++k) {
    t = wrapped ? (float)(k % MSRM_PROFILE_DEFAULT_PERIOD_TICKS) * dt : (float)k * dt;
    if (msrm_control_step_call(&in, &out, NULL, NULL) != 0) return 3; /* iw, w unused */
    printf("%lu %.9g %.9g %.9g\n", k, (double)t, (double)log_out[MSRM_LOG_M_D],
           (double)log_out[MSRM_LOG_K_D]);
  }
  return 0;
}
