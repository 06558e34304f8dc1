/* SPDX-License-Identifier: MIT */
/* One program with the host (double) and the float build linked together (issue 12): each
 * build is used in its own translation unit; their linker symbols differ (float ones end in
 * _f), so both link. */
#ifndef LINK_BOTH_H
#define LINK_BOTH_H
int host_mass_matrix(const double* q, double* m);
int float_mass_matrix(const float* q, float* m);
#endif
