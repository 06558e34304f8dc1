/* SPDX-License-Identifier: MIT */
/* Prints M(q) at q = (0.1, 0.2, 0.3, 0.4) from both builds, one entry per line: host float. */
#include <stdio.h>

#include "both.h"

int main(void) {
  const double qh[4] = {0.1, 0.2, 0.3, 0.4};
  const float qf[4] = {0.1f, 0.2f, 0.3f, 0.4f};
  double mh[16];
  float mf[16];
  int i;
  if (host_mass_matrix(qh, mh) != 0 || float_mass_matrix(qf, mf) != 0) return 1;
  for (i = 0; i < 16; ++i) printf("%.17g %.9g\n", mh[i], (double)mf[i]);
  return 0;
}
