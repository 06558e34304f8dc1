/* SPDX-License-Identifier: MIT */
#include <stddef.h>

#include "both.h"
#include "msrm_dynamics.h"
#include "msrm_layout.h"

int host_mass_matrix(const double* q, double* m) {
  const double* arg[MSRM_DYNAMICS_MASS_MATRIX_SZ_ARG];
  double* res[MSRM_DYNAMICS_MASS_MATRIX_SZ_RES];
  arg[MSRM_DYNAMICS_MASS_MATRIX_IN_Q] = q;
  arg[MSRM_DYNAMICS_MASS_MATRIX_IN_PARAMS] = msrm_params_defaults;
  res[MSRM_DYNAMICS_MASS_MATRIX_OUT_M] = m;
  return msrm_dynamics_mass_matrix(arg, res, NULL, NULL, 0);
}
