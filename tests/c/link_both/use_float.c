/* SPDX-License-Identifier: MIT */
#include <stddef.h>

#include "both.h"
#include "msrm_dynamics.h"
#include "msrm_layout.h"

int float_mass_matrix(const float* q, float* m) {
  const float* arg[MSRM_DYNAMICS_MASS_MATRIX_SZ_ARG];
  float* res[MSRM_DYNAMICS_MASS_MATRIX_SZ_RES];
  arg[MSRM_DYNAMICS_MASS_MATRIX_IN_Q] = q;
  arg[MSRM_DYNAMICS_MASS_MATRIX_IN_PARAMS] = msrm_params_defaults_f;
  res[MSRM_DYNAMICS_MASS_MATRIX_OUT_M] = m;
  return msrm_dynamics_mass_matrix(arg, res, NULL, NULL, 0);
}
