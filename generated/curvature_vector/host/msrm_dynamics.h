/* SPDX-License-Identifier: MIT */
/* ------------------------------------------------------------------------------
 * GENERATED FILE - DO NOT EDIT. msrm_sym dynamics functions,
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
#ifndef MSRM_CV_DYNAMICS_HOST_H
#define MSRM_CV_DYNAMICS_HOST_H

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
typedef char msrm_dynamics_host_h_needs_casadi_real_double[(sizeof(casadi_real) == sizeof(double)) ? 1 : -1];

#define msrm_dynamics_kinetic_energy msrm_cv_dynamics_kinetic_energy
#define msrm_dynamics_kinetic_energy_checkout msrm_cv_dynamics_kinetic_energy_checkout
#define msrm_dynamics_kinetic_energy_release msrm_cv_dynamics_kinetic_energy_release
#define msrm_dynamics_kinetic_energy_incref msrm_cv_dynamics_kinetic_energy_incref
#define msrm_dynamics_kinetic_energy_decref msrm_cv_dynamics_kinetic_energy_decref
#define msrm_dynamics_kinetic_energy_n_in msrm_cv_dynamics_kinetic_energy_n_in
#define msrm_dynamics_kinetic_energy_n_out msrm_cv_dynamics_kinetic_energy_n_out
#define msrm_dynamics_kinetic_energy_default_in msrm_cv_dynamics_kinetic_energy_default_in
#define msrm_dynamics_kinetic_energy_name_in msrm_cv_dynamics_kinetic_energy_name_in
#define msrm_dynamics_kinetic_energy_name_out msrm_cv_dynamics_kinetic_energy_name_out
#define msrm_dynamics_kinetic_energy_sparsity_in msrm_cv_dynamics_kinetic_energy_sparsity_in
#define msrm_dynamics_kinetic_energy_sparsity_out msrm_cv_dynamics_kinetic_energy_sparsity_out
#define msrm_dynamics_kinetic_energy_work msrm_cv_dynamics_kinetic_energy_work
#define msrm_dynamics_kinetic_energy_work_bytes msrm_cv_dynamics_kinetic_energy_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_kinetic_energy
 *
 * Kinetic energy T (paper: Eq. 7).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] qd         4x1     [1/m/s, 1/m/s] configuration velocity
 *   arg[2] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] T          scalar  [J] kinetic energy
 * Operations: 379 arithmetic (415 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 3 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * msrm_dynamics_kinetic_energy_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_kinetic_energy(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_kinetic_energy_checkout(void);
void msrm_dynamics_kinetic_energy_release(int mem);
void msrm_dynamics_kinetic_energy_incref(void);
void msrm_dynamics_kinetic_energy_decref(void);
casadi_int msrm_dynamics_kinetic_energy_n_in(void);
casadi_int msrm_dynamics_kinetic_energy_n_out(void);
casadi_real msrm_dynamics_kinetic_energy_default_in(casadi_int i);
const char* msrm_dynamics_kinetic_energy_name_in(casadi_int i);
const char* msrm_dynamics_kinetic_energy_name_out(casadi_int i);
const casadi_int* msrm_dynamics_kinetic_energy_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_kinetic_energy_sparsity_out(casadi_int i);
int msrm_dynamics_kinetic_energy_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_kinetic_energy_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_kinetic_energy_SZ_ARG 3
#define msrm_dynamics_kinetic_energy_SZ_RES 1
#define msrm_dynamics_kinetic_energy_SZ_IW 0
#define msrm_dynamics_kinetic_energy_SZ_W 0
#define MSRM_DYNAMICS_KINETIC_ENERGY_SZ_ARG msrm_dynamics_kinetic_energy_SZ_ARG
#define MSRM_DYNAMICS_KINETIC_ENERGY_SZ_RES msrm_dynamics_kinetic_energy_SZ_RES
#define MSRM_DYNAMICS_KINETIC_ENERGY_SZ_IW msrm_dynamics_kinetic_energy_SZ_IW
#define MSRM_DYNAMICS_KINETIC_ENERGY_SZ_W msrm_dynamics_kinetic_energy_SZ_W
#define MSRM_DYNAMICS_KINETIC_ENERGY_IN_Q 0
#define MSRM_DYNAMICS_KINETIC_ENERGY_IN_Q_SIZE 4
#define MSRM_DYNAMICS_KINETIC_ENERGY_IN_QD 1
#define MSRM_DYNAMICS_KINETIC_ENERGY_IN_QD_SIZE 4
#define MSRM_DYNAMICS_KINETIC_ENERGY_IN_PARAMS 2
#define MSRM_DYNAMICS_KINETIC_ENERGY_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_KINETIC_ENERGY_OUT_T 0
#define MSRM_DYNAMICS_KINETIC_ENERGY_OUT_T_SIZE 1

#define msrm_dynamics_kinetic_energy_batch msrm_cv_dynamics_kinetic_energy_batch
#define msrm_dynamics_kinetic_energy_batch_checkout msrm_cv_dynamics_kinetic_energy_batch_checkout
#define msrm_dynamics_kinetic_energy_batch_release msrm_cv_dynamics_kinetic_energy_batch_release
#define msrm_dynamics_kinetic_energy_batch_incref msrm_cv_dynamics_kinetic_energy_batch_incref
#define msrm_dynamics_kinetic_energy_batch_decref msrm_cv_dynamics_kinetic_energy_batch_decref
#define msrm_dynamics_kinetic_energy_batch_n_in msrm_cv_dynamics_kinetic_energy_batch_n_in
#define msrm_dynamics_kinetic_energy_batch_n_out msrm_cv_dynamics_kinetic_energy_batch_n_out
#define msrm_dynamics_kinetic_energy_batch_default_in msrm_cv_dynamics_kinetic_energy_batch_default_in
#define msrm_dynamics_kinetic_energy_batch_name_in msrm_cv_dynamics_kinetic_energy_batch_name_in
#define msrm_dynamics_kinetic_energy_batch_name_out msrm_cv_dynamics_kinetic_energy_batch_name_out
#define msrm_dynamics_kinetic_energy_batch_sparsity_in msrm_cv_dynamics_kinetic_energy_batch_sparsity_in
#define msrm_dynamics_kinetic_energy_batch_sparsity_out msrm_cv_dynamics_kinetic_energy_batch_sparsity_out
#define msrm_dynamics_kinetic_energy_batch_work msrm_cv_dynamics_kinetic_energy_batch_work
#define msrm_dynamics_kinetic_energy_batch_work_bytes msrm_cv_dynamics_kinetic_energy_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_kinetic_energy_batch
 *
 * msrm_dynamics_kinetic_energy for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 9 pointers, res 3; iw unused: pass NULL; w: casadi_real[123]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_kinetic_energy_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_kinetic_energy_batch_checkout(void);
void msrm_dynamics_kinetic_energy_batch_release(int mem);
void msrm_dynamics_kinetic_energy_batch_incref(void);
void msrm_dynamics_kinetic_energy_batch_decref(void);
casadi_int msrm_dynamics_kinetic_energy_batch_n_in(void);
casadi_int msrm_dynamics_kinetic_energy_batch_n_out(void);
casadi_real msrm_dynamics_kinetic_energy_batch_default_in(casadi_int i);
const char* msrm_dynamics_kinetic_energy_batch_name_in(casadi_int i);
const char* msrm_dynamics_kinetic_energy_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_kinetic_energy_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_kinetic_energy_batch_sparsity_out(casadi_int i);
int msrm_dynamics_kinetic_energy_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_kinetic_energy_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_kinetic_energy_batch_SZ_ARG 9
#define msrm_dynamics_kinetic_energy_batch_SZ_RES 3
#define msrm_dynamics_kinetic_energy_batch_SZ_IW 0
#define msrm_dynamics_kinetic_energy_batch_SZ_W 123
#define MSRM_DYNAMICS_KINETIC_ENERGY_BATCH_SZ_ARG msrm_dynamics_kinetic_energy_batch_SZ_ARG
#define MSRM_DYNAMICS_KINETIC_ENERGY_BATCH_SZ_RES msrm_dynamics_kinetic_energy_batch_SZ_RES
#define MSRM_DYNAMICS_KINETIC_ENERGY_BATCH_SZ_IW msrm_dynamics_kinetic_energy_batch_SZ_IW
#define MSRM_DYNAMICS_KINETIC_ENERGY_BATCH_SZ_W msrm_dynamics_kinetic_energy_batch_SZ_W

#define msrm_dynamics_potential_energy msrm_cv_dynamics_potential_energy
#define msrm_dynamics_potential_energy_checkout msrm_cv_dynamics_potential_energy_checkout
#define msrm_dynamics_potential_energy_release msrm_cv_dynamics_potential_energy_release
#define msrm_dynamics_potential_energy_incref msrm_cv_dynamics_potential_energy_incref
#define msrm_dynamics_potential_energy_decref msrm_cv_dynamics_potential_energy_decref
#define msrm_dynamics_potential_energy_n_in msrm_cv_dynamics_potential_energy_n_in
#define msrm_dynamics_potential_energy_n_out msrm_cv_dynamics_potential_energy_n_out
#define msrm_dynamics_potential_energy_default_in msrm_cv_dynamics_potential_energy_default_in
#define msrm_dynamics_potential_energy_name_in msrm_cv_dynamics_potential_energy_name_in
#define msrm_dynamics_potential_energy_name_out msrm_cv_dynamics_potential_energy_name_out
#define msrm_dynamics_potential_energy_sparsity_in msrm_cv_dynamics_potential_energy_sparsity_in
#define msrm_dynamics_potential_energy_sparsity_out msrm_cv_dynamics_potential_energy_sparsity_out
#define msrm_dynamics_potential_energy_work msrm_cv_dynamics_potential_energy_work
#define msrm_dynamics_potential_energy_work_bytes msrm_cv_dynamics_potential_energy_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_potential_energy
 *
 * Potential energy U (springs and gravity) (paper: Eq. 6).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] U          scalar  [J] potential energy
 * Operations: 151 arithmetic (184 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * msrm_dynamics_potential_energy_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_potential_energy(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_potential_energy_checkout(void);
void msrm_dynamics_potential_energy_release(int mem);
void msrm_dynamics_potential_energy_incref(void);
void msrm_dynamics_potential_energy_decref(void);
casadi_int msrm_dynamics_potential_energy_n_in(void);
casadi_int msrm_dynamics_potential_energy_n_out(void);
casadi_real msrm_dynamics_potential_energy_default_in(casadi_int i);
const char* msrm_dynamics_potential_energy_name_in(casadi_int i);
const char* msrm_dynamics_potential_energy_name_out(casadi_int i);
const casadi_int* msrm_dynamics_potential_energy_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_potential_energy_sparsity_out(casadi_int i);
int msrm_dynamics_potential_energy_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_potential_energy_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_potential_energy_SZ_ARG 2
#define msrm_dynamics_potential_energy_SZ_RES 1
#define msrm_dynamics_potential_energy_SZ_IW 0
#define msrm_dynamics_potential_energy_SZ_W 0
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_SZ_ARG msrm_dynamics_potential_energy_SZ_ARG
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_SZ_RES msrm_dynamics_potential_energy_SZ_RES
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_SZ_IW msrm_dynamics_potential_energy_SZ_IW
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_SZ_W msrm_dynamics_potential_energy_SZ_W
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_IN_Q 0
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_IN_Q_SIZE 4
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_IN_PARAMS 1
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_OUT_U 0
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_OUT_U_SIZE 1

#define msrm_dynamics_potential_energy_batch msrm_cv_dynamics_potential_energy_batch
#define msrm_dynamics_potential_energy_batch_checkout msrm_cv_dynamics_potential_energy_batch_checkout
#define msrm_dynamics_potential_energy_batch_release msrm_cv_dynamics_potential_energy_batch_release
#define msrm_dynamics_potential_energy_batch_incref msrm_cv_dynamics_potential_energy_batch_incref
#define msrm_dynamics_potential_energy_batch_decref msrm_cv_dynamics_potential_energy_batch_decref
#define msrm_dynamics_potential_energy_batch_n_in msrm_cv_dynamics_potential_energy_batch_n_in
#define msrm_dynamics_potential_energy_batch_n_out msrm_cv_dynamics_potential_energy_batch_n_out
#define msrm_dynamics_potential_energy_batch_default_in msrm_cv_dynamics_potential_energy_batch_default_in
#define msrm_dynamics_potential_energy_batch_name_in msrm_cv_dynamics_potential_energy_batch_name_in
#define msrm_dynamics_potential_energy_batch_name_out msrm_cv_dynamics_potential_energy_batch_name_out
#define msrm_dynamics_potential_energy_batch_sparsity_in msrm_cv_dynamics_potential_energy_batch_sparsity_in
#define msrm_dynamics_potential_energy_batch_sparsity_out msrm_cv_dynamics_potential_energy_batch_sparsity_out
#define msrm_dynamics_potential_energy_batch_work msrm_cv_dynamics_potential_energy_batch_work
#define msrm_dynamics_potential_energy_batch_work_bytes msrm_cv_dynamics_potential_energy_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_potential_energy_batch
 *
 * msrm_dynamics_potential_energy for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 6 pointers, res 3; iw unused: pass NULL; w: casadi_real[105]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_potential_energy_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_potential_energy_batch_checkout(void);
void msrm_dynamics_potential_energy_batch_release(int mem);
void msrm_dynamics_potential_energy_batch_incref(void);
void msrm_dynamics_potential_energy_batch_decref(void);
casadi_int msrm_dynamics_potential_energy_batch_n_in(void);
casadi_int msrm_dynamics_potential_energy_batch_n_out(void);
casadi_real msrm_dynamics_potential_energy_batch_default_in(casadi_int i);
const char* msrm_dynamics_potential_energy_batch_name_in(casadi_int i);
const char* msrm_dynamics_potential_energy_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_potential_energy_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_potential_energy_batch_sparsity_out(casadi_int i);
int msrm_dynamics_potential_energy_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_potential_energy_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_potential_energy_batch_SZ_ARG 6
#define msrm_dynamics_potential_energy_batch_SZ_RES 3
#define msrm_dynamics_potential_energy_batch_SZ_IW 0
#define msrm_dynamics_potential_energy_batch_SZ_W 105
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_BATCH_SZ_ARG msrm_dynamics_potential_energy_batch_SZ_ARG
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_BATCH_SZ_RES msrm_dynamics_potential_energy_batch_SZ_RES
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_BATCH_SZ_IW msrm_dynamics_potential_energy_batch_SZ_IW
#define MSRM_DYNAMICS_POTENTIAL_ENERGY_BATCH_SZ_W msrm_dynamics_potential_energy_batch_SZ_W

#define msrm_dynamics_mass_matrix msrm_cv_dynamics_mass_matrix
#define msrm_dynamics_mass_matrix_checkout msrm_cv_dynamics_mass_matrix_checkout
#define msrm_dynamics_mass_matrix_release msrm_cv_dynamics_mass_matrix_release
#define msrm_dynamics_mass_matrix_incref msrm_cv_dynamics_mass_matrix_incref
#define msrm_dynamics_mass_matrix_decref msrm_cv_dynamics_mass_matrix_decref
#define msrm_dynamics_mass_matrix_n_in msrm_cv_dynamics_mass_matrix_n_in
#define msrm_dynamics_mass_matrix_n_out msrm_cv_dynamics_mass_matrix_n_out
#define msrm_dynamics_mass_matrix_default_in msrm_cv_dynamics_mass_matrix_default_in
#define msrm_dynamics_mass_matrix_name_in msrm_cv_dynamics_mass_matrix_name_in
#define msrm_dynamics_mass_matrix_name_out msrm_cv_dynamics_mass_matrix_name_out
#define msrm_dynamics_mass_matrix_sparsity_in msrm_cv_dynamics_mass_matrix_sparsity_in
#define msrm_dynamics_mass_matrix_sparsity_out msrm_cv_dynamics_mass_matrix_sparsity_out
#define msrm_dynamics_mass_matrix_work msrm_cv_dynamics_mass_matrix_work
#define msrm_dynamics_mass_matrix_work_bytes msrm_cv_dynamics_mass_matrix_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_mass_matrix
 *
 * Mass matrix M = d^2T/dqd^2 (paper: Eq. 8).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] M          4x4     [kg m^4] symmetric positive definite
 *          column-major: element (i, j) is res[0][i + 4*j] (not a C [4][4] array)
 * Operations: 546 arithmetic (593 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * msrm_dynamics_mass_matrix_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_mass_matrix(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_mass_matrix_checkout(void);
void msrm_dynamics_mass_matrix_release(int mem);
void msrm_dynamics_mass_matrix_incref(void);
void msrm_dynamics_mass_matrix_decref(void);
casadi_int msrm_dynamics_mass_matrix_n_in(void);
casadi_int msrm_dynamics_mass_matrix_n_out(void);
casadi_real msrm_dynamics_mass_matrix_default_in(casadi_int i);
const char* msrm_dynamics_mass_matrix_name_in(casadi_int i);
const char* msrm_dynamics_mass_matrix_name_out(casadi_int i);
const casadi_int* msrm_dynamics_mass_matrix_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_mass_matrix_sparsity_out(casadi_int i);
int msrm_dynamics_mass_matrix_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_mass_matrix_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_mass_matrix_SZ_ARG 2
#define msrm_dynamics_mass_matrix_SZ_RES 1
#define msrm_dynamics_mass_matrix_SZ_IW 0
#define msrm_dynamics_mass_matrix_SZ_W 0
#define MSRM_DYNAMICS_MASS_MATRIX_SZ_ARG msrm_dynamics_mass_matrix_SZ_ARG
#define MSRM_DYNAMICS_MASS_MATRIX_SZ_RES msrm_dynamics_mass_matrix_SZ_RES
#define MSRM_DYNAMICS_MASS_MATRIX_SZ_IW msrm_dynamics_mass_matrix_SZ_IW
#define MSRM_DYNAMICS_MASS_MATRIX_SZ_W msrm_dynamics_mass_matrix_SZ_W
#define MSRM_DYNAMICS_MASS_MATRIX_IN_Q 0
#define MSRM_DYNAMICS_MASS_MATRIX_IN_Q_SIZE 4
#define MSRM_DYNAMICS_MASS_MATRIX_IN_PARAMS 1
#define MSRM_DYNAMICS_MASS_MATRIX_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_MASS_MATRIX_OUT_M 0
#define MSRM_DYNAMICS_MASS_MATRIX_OUT_M_SIZE 16

#define msrm_dynamics_mass_matrix_batch msrm_cv_dynamics_mass_matrix_batch
#define msrm_dynamics_mass_matrix_batch_checkout msrm_cv_dynamics_mass_matrix_batch_checkout
#define msrm_dynamics_mass_matrix_batch_release msrm_cv_dynamics_mass_matrix_batch_release
#define msrm_dynamics_mass_matrix_batch_incref msrm_cv_dynamics_mass_matrix_batch_incref
#define msrm_dynamics_mass_matrix_batch_decref msrm_cv_dynamics_mass_matrix_batch_decref
#define msrm_dynamics_mass_matrix_batch_n_in msrm_cv_dynamics_mass_matrix_batch_n_in
#define msrm_dynamics_mass_matrix_batch_n_out msrm_cv_dynamics_mass_matrix_batch_n_out
#define msrm_dynamics_mass_matrix_batch_default_in msrm_cv_dynamics_mass_matrix_batch_default_in
#define msrm_dynamics_mass_matrix_batch_name_in msrm_cv_dynamics_mass_matrix_batch_name_in
#define msrm_dynamics_mass_matrix_batch_name_out msrm_cv_dynamics_mass_matrix_batch_name_out
#define msrm_dynamics_mass_matrix_batch_sparsity_in msrm_cv_dynamics_mass_matrix_batch_sparsity_in
#define msrm_dynamics_mass_matrix_batch_sparsity_out msrm_cv_dynamics_mass_matrix_batch_sparsity_out
#define msrm_dynamics_mass_matrix_batch_work msrm_cv_dynamics_mass_matrix_batch_work
#define msrm_dynamics_mass_matrix_batch_work_bytes msrm_cv_dynamics_mass_matrix_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_mass_matrix_batch
 *
 * msrm_dynamics_mass_matrix for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 6 pointers, res 3; iw unused: pass NULL; w: casadi_real[1097]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_mass_matrix_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_mass_matrix_batch_checkout(void);
void msrm_dynamics_mass_matrix_batch_release(int mem);
void msrm_dynamics_mass_matrix_batch_incref(void);
void msrm_dynamics_mass_matrix_batch_decref(void);
casadi_int msrm_dynamics_mass_matrix_batch_n_in(void);
casadi_int msrm_dynamics_mass_matrix_batch_n_out(void);
casadi_real msrm_dynamics_mass_matrix_batch_default_in(casadi_int i);
const char* msrm_dynamics_mass_matrix_batch_name_in(casadi_int i);
const char* msrm_dynamics_mass_matrix_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_mass_matrix_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_mass_matrix_batch_sparsity_out(casadi_int i);
int msrm_dynamics_mass_matrix_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_mass_matrix_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_mass_matrix_batch_SZ_ARG 6
#define msrm_dynamics_mass_matrix_batch_SZ_RES 3
#define msrm_dynamics_mass_matrix_batch_SZ_IW 0
#define msrm_dynamics_mass_matrix_batch_SZ_W 1097
#define MSRM_DYNAMICS_MASS_MATRIX_BATCH_SZ_ARG msrm_dynamics_mass_matrix_batch_SZ_ARG
#define MSRM_DYNAMICS_MASS_MATRIX_BATCH_SZ_RES msrm_dynamics_mass_matrix_batch_SZ_RES
#define MSRM_DYNAMICS_MASS_MATRIX_BATCH_SZ_IW msrm_dynamics_mass_matrix_batch_SZ_IW
#define MSRM_DYNAMICS_MASS_MATRIX_BATCH_SZ_W msrm_dynamics_mass_matrix_batch_SZ_W

#define msrm_dynamics_coriolis_matrix msrm_cv_dynamics_coriolis_matrix
#define msrm_dynamics_coriolis_matrix_checkout msrm_cv_dynamics_coriolis_matrix_checkout
#define msrm_dynamics_coriolis_matrix_release msrm_cv_dynamics_coriolis_matrix_release
#define msrm_dynamics_coriolis_matrix_incref msrm_cv_dynamics_coriolis_matrix_incref
#define msrm_dynamics_coriolis_matrix_decref msrm_cv_dynamics_coriolis_matrix_decref
#define msrm_dynamics_coriolis_matrix_n_in msrm_cv_dynamics_coriolis_matrix_n_in
#define msrm_dynamics_coriolis_matrix_n_out msrm_cv_dynamics_coriolis_matrix_n_out
#define msrm_dynamics_coriolis_matrix_default_in msrm_cv_dynamics_coriolis_matrix_default_in
#define msrm_dynamics_coriolis_matrix_name_in msrm_cv_dynamics_coriolis_matrix_name_in
#define msrm_dynamics_coriolis_matrix_name_out msrm_cv_dynamics_coriolis_matrix_name_out
#define msrm_dynamics_coriolis_matrix_sparsity_in msrm_cv_dynamics_coriolis_matrix_sparsity_in
#define msrm_dynamics_coriolis_matrix_sparsity_out msrm_cv_dynamics_coriolis_matrix_sparsity_out
#define msrm_dynamics_coriolis_matrix_work msrm_cv_dynamics_coriolis_matrix_work
#define msrm_dynamics_coriolis_matrix_work_bytes msrm_cv_dynamics_coriolis_matrix_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_coriolis_matrix
 *
 * Coriolis matrix C from Christoffel symbols (paper: Eq. 8, 38).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] qd         4x1     [1/m/s, 1/m/s] configuration velocity
 *   arg[2] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] C          4x4     [generalized] Mdot - 2C skew-symmetric
 *          column-major: element (i, j) is res[0][i + 4*j] (not a C [4][4] array)
 * Operations: 1989 arithmetic (2041 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 3 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * msrm_dynamics_coriolis_matrix_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_coriolis_matrix(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_coriolis_matrix_checkout(void);
void msrm_dynamics_coriolis_matrix_release(int mem);
void msrm_dynamics_coriolis_matrix_incref(void);
void msrm_dynamics_coriolis_matrix_decref(void);
casadi_int msrm_dynamics_coriolis_matrix_n_in(void);
casadi_int msrm_dynamics_coriolis_matrix_n_out(void);
casadi_real msrm_dynamics_coriolis_matrix_default_in(casadi_int i);
const char* msrm_dynamics_coriolis_matrix_name_in(casadi_int i);
const char* msrm_dynamics_coriolis_matrix_name_out(casadi_int i);
const casadi_int* msrm_dynamics_coriolis_matrix_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_coriolis_matrix_sparsity_out(casadi_int i);
int msrm_dynamics_coriolis_matrix_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_coriolis_matrix_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_coriolis_matrix_SZ_ARG 3
#define msrm_dynamics_coriolis_matrix_SZ_RES 1
#define msrm_dynamics_coriolis_matrix_SZ_IW 0
#define msrm_dynamics_coriolis_matrix_SZ_W 0
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_SZ_ARG msrm_dynamics_coriolis_matrix_SZ_ARG
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_SZ_RES msrm_dynamics_coriolis_matrix_SZ_RES
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_SZ_IW msrm_dynamics_coriolis_matrix_SZ_IW
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_SZ_W msrm_dynamics_coriolis_matrix_SZ_W
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_IN_Q 0
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_IN_Q_SIZE 4
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_IN_QD 1
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_IN_QD_SIZE 4
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_IN_PARAMS 2
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_OUT_C 0
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_OUT_C_SIZE 16

#define msrm_dynamics_coriolis_matrix_batch msrm_cv_dynamics_coriolis_matrix_batch
#define msrm_dynamics_coriolis_matrix_batch_checkout msrm_cv_dynamics_coriolis_matrix_batch_checkout
#define msrm_dynamics_coriolis_matrix_batch_release msrm_cv_dynamics_coriolis_matrix_batch_release
#define msrm_dynamics_coriolis_matrix_batch_incref msrm_cv_dynamics_coriolis_matrix_batch_incref
#define msrm_dynamics_coriolis_matrix_batch_decref msrm_cv_dynamics_coriolis_matrix_batch_decref
#define msrm_dynamics_coriolis_matrix_batch_n_in msrm_cv_dynamics_coriolis_matrix_batch_n_in
#define msrm_dynamics_coriolis_matrix_batch_n_out msrm_cv_dynamics_coriolis_matrix_batch_n_out
#define msrm_dynamics_coriolis_matrix_batch_default_in msrm_cv_dynamics_coriolis_matrix_batch_default_in
#define msrm_dynamics_coriolis_matrix_batch_name_in msrm_cv_dynamics_coriolis_matrix_batch_name_in
#define msrm_dynamics_coriolis_matrix_batch_name_out msrm_cv_dynamics_coriolis_matrix_batch_name_out
#define msrm_dynamics_coriolis_matrix_batch_sparsity_in msrm_cv_dynamics_coriolis_matrix_batch_sparsity_in
#define msrm_dynamics_coriolis_matrix_batch_sparsity_out msrm_cv_dynamics_coriolis_matrix_batch_sparsity_out
#define msrm_dynamics_coriolis_matrix_batch_work msrm_cv_dynamics_coriolis_matrix_batch_work
#define msrm_dynamics_coriolis_matrix_batch_work_bytes msrm_cv_dynamics_coriolis_matrix_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_coriolis_matrix_batch
 *
 * msrm_dynamics_coriolis_matrix for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 9 pointers, res 3; iw unused: pass NULL; w: casadi_real[1196]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_coriolis_matrix_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_coriolis_matrix_batch_checkout(void);
void msrm_dynamics_coriolis_matrix_batch_release(int mem);
void msrm_dynamics_coriolis_matrix_batch_incref(void);
void msrm_dynamics_coriolis_matrix_batch_decref(void);
casadi_int msrm_dynamics_coriolis_matrix_batch_n_in(void);
casadi_int msrm_dynamics_coriolis_matrix_batch_n_out(void);
casadi_real msrm_dynamics_coriolis_matrix_batch_default_in(casadi_int i);
const char* msrm_dynamics_coriolis_matrix_batch_name_in(casadi_int i);
const char* msrm_dynamics_coriolis_matrix_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_coriolis_matrix_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_coriolis_matrix_batch_sparsity_out(casadi_int i);
int msrm_dynamics_coriolis_matrix_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_coriolis_matrix_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_coriolis_matrix_batch_SZ_ARG 9
#define msrm_dynamics_coriolis_matrix_batch_SZ_RES 3
#define msrm_dynamics_coriolis_matrix_batch_SZ_IW 0
#define msrm_dynamics_coriolis_matrix_batch_SZ_W 1196
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_BATCH_SZ_ARG msrm_dynamics_coriolis_matrix_batch_SZ_ARG
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_BATCH_SZ_RES msrm_dynamics_coriolis_matrix_batch_SZ_RES
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_BATCH_SZ_IW msrm_dynamics_coriolis_matrix_batch_SZ_IW
#define MSRM_DYNAMICS_CORIOLIS_MATRIX_BATCH_SZ_W msrm_dynamics_coriolis_matrix_batch_SZ_W

#define msrm_dynamics_potential_forces msrm_cv_dynamics_potential_forces
#define msrm_dynamics_potential_forces_checkout msrm_cv_dynamics_potential_forces_checkout
#define msrm_dynamics_potential_forces_release msrm_cv_dynamics_potential_forces_release
#define msrm_dynamics_potential_forces_incref msrm_cv_dynamics_potential_forces_incref
#define msrm_dynamics_potential_forces_decref msrm_cv_dynamics_potential_forces_decref
#define msrm_dynamics_potential_forces_n_in msrm_cv_dynamics_potential_forces_n_in
#define msrm_dynamics_potential_forces_n_out msrm_cv_dynamics_potential_forces_n_out
#define msrm_dynamics_potential_forces_default_in msrm_cv_dynamics_potential_forces_default_in
#define msrm_dynamics_potential_forces_name_in msrm_cv_dynamics_potential_forces_name_in
#define msrm_dynamics_potential_forces_name_out msrm_cv_dynamics_potential_forces_name_out
#define msrm_dynamics_potential_forces_sparsity_in msrm_cv_dynamics_potential_forces_sparsity_in
#define msrm_dynamics_potential_forces_sparsity_out msrm_cv_dynamics_potential_forces_sparsity_out
#define msrm_dynamics_potential_forces_work msrm_cv_dynamics_potential_forces_work
#define msrm_dynamics_potential_forces_work_bytes msrm_cv_dynamics_potential_forces_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_potential_forces
 *
 * Potential forces N = dU/dq (paper: Eq. 8).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] N          4x1     [N m^2] gradient of U
 * Operations: 294 arithmetic (330 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: N may be the memory of q; no other output may overlap an input (checked on this code).
 * msrm_dynamics_potential_forces_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_potential_forces(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_potential_forces_checkout(void);
void msrm_dynamics_potential_forces_release(int mem);
void msrm_dynamics_potential_forces_incref(void);
void msrm_dynamics_potential_forces_decref(void);
casadi_int msrm_dynamics_potential_forces_n_in(void);
casadi_int msrm_dynamics_potential_forces_n_out(void);
casadi_real msrm_dynamics_potential_forces_default_in(casadi_int i);
const char* msrm_dynamics_potential_forces_name_in(casadi_int i);
const char* msrm_dynamics_potential_forces_name_out(casadi_int i);
const casadi_int* msrm_dynamics_potential_forces_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_potential_forces_sparsity_out(casadi_int i);
int msrm_dynamics_potential_forces_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_potential_forces_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_potential_forces_SZ_ARG 2
#define msrm_dynamics_potential_forces_SZ_RES 1
#define msrm_dynamics_potential_forces_SZ_IW 0
#define msrm_dynamics_potential_forces_SZ_W 0
#define MSRM_DYNAMICS_POTENTIAL_FORCES_SZ_ARG msrm_dynamics_potential_forces_SZ_ARG
#define MSRM_DYNAMICS_POTENTIAL_FORCES_SZ_RES msrm_dynamics_potential_forces_SZ_RES
#define MSRM_DYNAMICS_POTENTIAL_FORCES_SZ_IW msrm_dynamics_potential_forces_SZ_IW
#define MSRM_DYNAMICS_POTENTIAL_FORCES_SZ_W msrm_dynamics_potential_forces_SZ_W
#define MSRM_DYNAMICS_POTENTIAL_FORCES_IN_Q 0
#define MSRM_DYNAMICS_POTENTIAL_FORCES_IN_Q_SIZE 4
#define MSRM_DYNAMICS_POTENTIAL_FORCES_IN_PARAMS 1
#define MSRM_DYNAMICS_POTENTIAL_FORCES_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_POTENTIAL_FORCES_OUT_N 0
#define MSRM_DYNAMICS_POTENTIAL_FORCES_OUT_N_SIZE 4

#define msrm_dynamics_potential_forces_batch msrm_cv_dynamics_potential_forces_batch
#define msrm_dynamics_potential_forces_batch_checkout msrm_cv_dynamics_potential_forces_batch_checkout
#define msrm_dynamics_potential_forces_batch_release msrm_cv_dynamics_potential_forces_batch_release
#define msrm_dynamics_potential_forces_batch_incref msrm_cv_dynamics_potential_forces_batch_incref
#define msrm_dynamics_potential_forces_batch_decref msrm_cv_dynamics_potential_forces_batch_decref
#define msrm_dynamics_potential_forces_batch_n_in msrm_cv_dynamics_potential_forces_batch_n_in
#define msrm_dynamics_potential_forces_batch_n_out msrm_cv_dynamics_potential_forces_batch_n_out
#define msrm_dynamics_potential_forces_batch_default_in msrm_cv_dynamics_potential_forces_batch_default_in
#define msrm_dynamics_potential_forces_batch_name_in msrm_cv_dynamics_potential_forces_batch_name_in
#define msrm_dynamics_potential_forces_batch_name_out msrm_cv_dynamics_potential_forces_batch_name_out
#define msrm_dynamics_potential_forces_batch_sparsity_in msrm_cv_dynamics_potential_forces_batch_sparsity_in
#define msrm_dynamics_potential_forces_batch_sparsity_out msrm_cv_dynamics_potential_forces_batch_sparsity_out
#define msrm_dynamics_potential_forces_batch_work msrm_cv_dynamics_potential_forces_batch_work
#define msrm_dynamics_potential_forces_batch_work_bytes msrm_cv_dynamics_potential_forces_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_potential_forces_batch
 *
 * msrm_dynamics_potential_forces for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 6 pointers, res 3; iw unused: pass NULL; w: casadi_real[333]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_potential_forces_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_potential_forces_batch_checkout(void);
void msrm_dynamics_potential_forces_batch_release(int mem);
void msrm_dynamics_potential_forces_batch_incref(void);
void msrm_dynamics_potential_forces_batch_decref(void);
casadi_int msrm_dynamics_potential_forces_batch_n_in(void);
casadi_int msrm_dynamics_potential_forces_batch_n_out(void);
casadi_real msrm_dynamics_potential_forces_batch_default_in(casadi_int i);
const char* msrm_dynamics_potential_forces_batch_name_in(casadi_int i);
const char* msrm_dynamics_potential_forces_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_potential_forces_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_potential_forces_batch_sparsity_out(casadi_int i);
int msrm_dynamics_potential_forces_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_potential_forces_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_potential_forces_batch_SZ_ARG 6
#define msrm_dynamics_potential_forces_batch_SZ_RES 3
#define msrm_dynamics_potential_forces_batch_SZ_IW 0
#define msrm_dynamics_potential_forces_batch_SZ_W 333
#define MSRM_DYNAMICS_POTENTIAL_FORCES_BATCH_SZ_ARG msrm_dynamics_potential_forces_batch_SZ_ARG
#define MSRM_DYNAMICS_POTENTIAL_FORCES_BATCH_SZ_RES msrm_dynamics_potential_forces_batch_SZ_RES
#define MSRM_DYNAMICS_POTENTIAL_FORCES_BATCH_SZ_IW msrm_dynamics_potential_forces_batch_SZ_IW
#define MSRM_DYNAMICS_POTENTIAL_FORCES_BATCH_SZ_W msrm_dynamics_potential_forces_batch_SZ_W

#define msrm_dynamics_damping_forces msrm_cv_dynamics_damping_forces
#define msrm_dynamics_damping_forces_checkout msrm_cv_dynamics_damping_forces_checkout
#define msrm_dynamics_damping_forces_release msrm_cv_dynamics_damping_forces_release
#define msrm_dynamics_damping_forces_incref msrm_cv_dynamics_damping_forces_incref
#define msrm_dynamics_damping_forces_decref msrm_cv_dynamics_damping_forces_decref
#define msrm_dynamics_damping_forces_n_in msrm_cv_dynamics_damping_forces_n_in
#define msrm_dynamics_damping_forces_n_out msrm_cv_dynamics_damping_forces_n_out
#define msrm_dynamics_damping_forces_default_in msrm_cv_dynamics_damping_forces_default_in
#define msrm_dynamics_damping_forces_name_in msrm_cv_dynamics_damping_forces_name_in
#define msrm_dynamics_damping_forces_name_out msrm_cv_dynamics_damping_forces_name_out
#define msrm_dynamics_damping_forces_sparsity_in msrm_cv_dynamics_damping_forces_sparsity_in
#define msrm_dynamics_damping_forces_sparsity_out msrm_cv_dynamics_damping_forces_sparsity_out
#define msrm_dynamics_damping_forces_work msrm_cv_dynamics_damping_forces_work
#define msrm_dynamics_damping_forces_work_bytes msrm_cv_dynamics_damping_forces_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_damping_forces
 *
 * Viscous damping forces d(Rayleigh)/d qd (paper: Sec. 2.2 (damping is an option; 0 in the paper)).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] qd         4x1     [1/m/s, 1/m/s] configuration velocity
 *   arg[2] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] D          4x1     [N m^2] damping forces
 * Operations: 14 arithmetic (27 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 3 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: D may be the memory of q; no other output may overlap an input (checked on this code).
 * msrm_dynamics_damping_forces_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_damping_forces(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_damping_forces_checkout(void);
void msrm_dynamics_damping_forces_release(int mem);
void msrm_dynamics_damping_forces_incref(void);
void msrm_dynamics_damping_forces_decref(void);
casadi_int msrm_dynamics_damping_forces_n_in(void);
casadi_int msrm_dynamics_damping_forces_n_out(void);
casadi_real msrm_dynamics_damping_forces_default_in(casadi_int i);
const char* msrm_dynamics_damping_forces_name_in(casadi_int i);
const char* msrm_dynamics_damping_forces_name_out(casadi_int i);
const casadi_int* msrm_dynamics_damping_forces_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_damping_forces_sparsity_out(casadi_int i);
int msrm_dynamics_damping_forces_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_damping_forces_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_damping_forces_SZ_ARG 3
#define msrm_dynamics_damping_forces_SZ_RES 1
#define msrm_dynamics_damping_forces_SZ_IW 0
#define msrm_dynamics_damping_forces_SZ_W 0
#define MSRM_DYNAMICS_DAMPING_FORCES_SZ_ARG msrm_dynamics_damping_forces_SZ_ARG
#define MSRM_DYNAMICS_DAMPING_FORCES_SZ_RES msrm_dynamics_damping_forces_SZ_RES
#define MSRM_DYNAMICS_DAMPING_FORCES_SZ_IW msrm_dynamics_damping_forces_SZ_IW
#define MSRM_DYNAMICS_DAMPING_FORCES_SZ_W msrm_dynamics_damping_forces_SZ_W
#define MSRM_DYNAMICS_DAMPING_FORCES_IN_Q 0
#define MSRM_DYNAMICS_DAMPING_FORCES_IN_Q_SIZE 4
#define MSRM_DYNAMICS_DAMPING_FORCES_IN_QD 1
#define MSRM_DYNAMICS_DAMPING_FORCES_IN_QD_SIZE 4
#define MSRM_DYNAMICS_DAMPING_FORCES_IN_PARAMS 2
#define MSRM_DYNAMICS_DAMPING_FORCES_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_DAMPING_FORCES_OUT_D 0
#define MSRM_DYNAMICS_DAMPING_FORCES_OUT_D_SIZE 4

#define msrm_dynamics_damping_forces_batch msrm_cv_dynamics_damping_forces_batch
#define msrm_dynamics_damping_forces_batch_checkout msrm_cv_dynamics_damping_forces_batch_checkout
#define msrm_dynamics_damping_forces_batch_release msrm_cv_dynamics_damping_forces_batch_release
#define msrm_dynamics_damping_forces_batch_incref msrm_cv_dynamics_damping_forces_batch_incref
#define msrm_dynamics_damping_forces_batch_decref msrm_cv_dynamics_damping_forces_batch_decref
#define msrm_dynamics_damping_forces_batch_n_in msrm_cv_dynamics_damping_forces_batch_n_in
#define msrm_dynamics_damping_forces_batch_n_out msrm_cv_dynamics_damping_forces_batch_n_out
#define msrm_dynamics_damping_forces_batch_default_in msrm_cv_dynamics_damping_forces_batch_default_in
#define msrm_dynamics_damping_forces_batch_name_in msrm_cv_dynamics_damping_forces_batch_name_in
#define msrm_dynamics_damping_forces_batch_name_out msrm_cv_dynamics_damping_forces_batch_name_out
#define msrm_dynamics_damping_forces_batch_sparsity_in msrm_cv_dynamics_damping_forces_batch_sparsity_in
#define msrm_dynamics_damping_forces_batch_sparsity_out msrm_cv_dynamics_damping_forces_batch_sparsity_out
#define msrm_dynamics_damping_forces_batch_work msrm_cv_dynamics_damping_forces_batch_work
#define msrm_dynamics_damping_forces_batch_work_bytes msrm_cv_dynamics_damping_forces_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_damping_forces_batch
 *
 * msrm_dynamics_damping_forces for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 9 pointers, res 3; iw unused: pass NULL; w: casadi_real[260]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_damping_forces_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_damping_forces_batch_checkout(void);
void msrm_dynamics_damping_forces_batch_release(int mem);
void msrm_dynamics_damping_forces_batch_incref(void);
void msrm_dynamics_damping_forces_batch_decref(void);
casadi_int msrm_dynamics_damping_forces_batch_n_in(void);
casadi_int msrm_dynamics_damping_forces_batch_n_out(void);
casadi_real msrm_dynamics_damping_forces_batch_default_in(casadi_int i);
const char* msrm_dynamics_damping_forces_batch_name_in(casadi_int i);
const char* msrm_dynamics_damping_forces_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_damping_forces_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_damping_forces_batch_sparsity_out(casadi_int i);
int msrm_dynamics_damping_forces_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_damping_forces_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_damping_forces_batch_SZ_ARG 9
#define msrm_dynamics_damping_forces_batch_SZ_RES 3
#define msrm_dynamics_damping_forces_batch_SZ_IW 0
#define msrm_dynamics_damping_forces_batch_SZ_W 260
#define MSRM_DYNAMICS_DAMPING_FORCES_BATCH_SZ_ARG msrm_dynamics_damping_forces_batch_SZ_ARG
#define MSRM_DYNAMICS_DAMPING_FORCES_BATCH_SZ_RES msrm_dynamics_damping_forces_batch_SZ_RES
#define MSRM_DYNAMICS_DAMPING_FORCES_BATCH_SZ_IW msrm_dynamics_damping_forces_batch_SZ_IW
#define MSRM_DYNAMICS_DAMPING_FORCES_BATCH_SZ_W msrm_dynamics_damping_forces_batch_SZ_W

#define msrm_dynamics_bias_forces msrm_cv_dynamics_bias_forces
#define msrm_dynamics_bias_forces_checkout msrm_cv_dynamics_bias_forces_checkout
#define msrm_dynamics_bias_forces_release msrm_cv_dynamics_bias_forces_release
#define msrm_dynamics_bias_forces_incref msrm_cv_dynamics_bias_forces_incref
#define msrm_dynamics_bias_forces_decref msrm_cv_dynamics_bias_forces_decref
#define msrm_dynamics_bias_forces_n_in msrm_cv_dynamics_bias_forces_n_in
#define msrm_dynamics_bias_forces_n_out msrm_cv_dynamics_bias_forces_n_out
#define msrm_dynamics_bias_forces_default_in msrm_cv_dynamics_bias_forces_default_in
#define msrm_dynamics_bias_forces_name_in msrm_cv_dynamics_bias_forces_name_in
#define msrm_dynamics_bias_forces_name_out msrm_cv_dynamics_bias_forces_name_out
#define msrm_dynamics_bias_forces_sparsity_in msrm_cv_dynamics_bias_forces_sparsity_in
#define msrm_dynamics_bias_forces_sparsity_out msrm_cv_dynamics_bias_forces_sparsity_out
#define msrm_dynamics_bias_forces_work msrm_cv_dynamics_bias_forces_work
#define msrm_dynamics_bias_forces_work_bytes msrm_cv_dynamics_bias_forces_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_bias_forces
 *
 * h = C qd + N + damping, by AD (no C formed) (paper: Eq. 8).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] qd         4x1     [1/m/s, 1/m/s] configuration velocity
 *   arg[2] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] h          4x1     [N m^2] bias forces
 * Operations: 1060 arithmetic (1105 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 3 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: h may be the memory of q; h may be the memory of qd; no other output may overlap an input (checked on this code).
 * msrm_dynamics_bias_forces_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_bias_forces(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_bias_forces_checkout(void);
void msrm_dynamics_bias_forces_release(int mem);
void msrm_dynamics_bias_forces_incref(void);
void msrm_dynamics_bias_forces_decref(void);
casadi_int msrm_dynamics_bias_forces_n_in(void);
casadi_int msrm_dynamics_bias_forces_n_out(void);
casadi_real msrm_dynamics_bias_forces_default_in(casadi_int i);
const char* msrm_dynamics_bias_forces_name_in(casadi_int i);
const char* msrm_dynamics_bias_forces_name_out(casadi_int i);
const casadi_int* msrm_dynamics_bias_forces_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_bias_forces_sparsity_out(casadi_int i);
int msrm_dynamics_bias_forces_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_bias_forces_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_bias_forces_SZ_ARG 3
#define msrm_dynamics_bias_forces_SZ_RES 1
#define msrm_dynamics_bias_forces_SZ_IW 0
#define msrm_dynamics_bias_forces_SZ_W 0
#define MSRM_DYNAMICS_BIAS_FORCES_SZ_ARG msrm_dynamics_bias_forces_SZ_ARG
#define MSRM_DYNAMICS_BIAS_FORCES_SZ_RES msrm_dynamics_bias_forces_SZ_RES
#define MSRM_DYNAMICS_BIAS_FORCES_SZ_IW msrm_dynamics_bias_forces_SZ_IW
#define MSRM_DYNAMICS_BIAS_FORCES_SZ_W msrm_dynamics_bias_forces_SZ_W
#define MSRM_DYNAMICS_BIAS_FORCES_IN_Q 0
#define MSRM_DYNAMICS_BIAS_FORCES_IN_Q_SIZE 4
#define MSRM_DYNAMICS_BIAS_FORCES_IN_QD 1
#define MSRM_DYNAMICS_BIAS_FORCES_IN_QD_SIZE 4
#define MSRM_DYNAMICS_BIAS_FORCES_IN_PARAMS 2
#define MSRM_DYNAMICS_BIAS_FORCES_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_BIAS_FORCES_OUT_H 0
#define MSRM_DYNAMICS_BIAS_FORCES_OUT_H_SIZE 4

#define msrm_dynamics_bias_forces_batch msrm_cv_dynamics_bias_forces_batch
#define msrm_dynamics_bias_forces_batch_checkout msrm_cv_dynamics_bias_forces_batch_checkout
#define msrm_dynamics_bias_forces_batch_release msrm_cv_dynamics_bias_forces_batch_release
#define msrm_dynamics_bias_forces_batch_incref msrm_cv_dynamics_bias_forces_batch_incref
#define msrm_dynamics_bias_forces_batch_decref msrm_cv_dynamics_bias_forces_batch_decref
#define msrm_dynamics_bias_forces_batch_n_in msrm_cv_dynamics_bias_forces_batch_n_in
#define msrm_dynamics_bias_forces_batch_n_out msrm_cv_dynamics_bias_forces_batch_n_out
#define msrm_dynamics_bias_forces_batch_default_in msrm_cv_dynamics_bias_forces_batch_default_in
#define msrm_dynamics_bias_forces_batch_name_in msrm_cv_dynamics_bias_forces_batch_name_in
#define msrm_dynamics_bias_forces_batch_name_out msrm_cv_dynamics_bias_forces_batch_name_out
#define msrm_dynamics_bias_forces_batch_sparsity_in msrm_cv_dynamics_bias_forces_batch_sparsity_in
#define msrm_dynamics_bias_forces_batch_sparsity_out msrm_cv_dynamics_bias_forces_batch_sparsity_out
#define msrm_dynamics_bias_forces_batch_work msrm_cv_dynamics_bias_forces_batch_work
#define msrm_dynamics_bias_forces_batch_work_bytes msrm_cv_dynamics_bias_forces_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_bias_forces_batch
 *
 * msrm_dynamics_bias_forces for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 9 pointers, res 3; iw unused: pass NULL; w: casadi_real[388]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_bias_forces_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_bias_forces_batch_checkout(void);
void msrm_dynamics_bias_forces_batch_release(int mem);
void msrm_dynamics_bias_forces_batch_incref(void);
void msrm_dynamics_bias_forces_batch_decref(void);
casadi_int msrm_dynamics_bias_forces_batch_n_in(void);
casadi_int msrm_dynamics_bias_forces_batch_n_out(void);
casadi_real msrm_dynamics_bias_forces_batch_default_in(casadi_int i);
const char* msrm_dynamics_bias_forces_batch_name_in(casadi_int i);
const char* msrm_dynamics_bias_forces_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_bias_forces_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_bias_forces_batch_sparsity_out(casadi_int i);
int msrm_dynamics_bias_forces_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_bias_forces_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_bias_forces_batch_SZ_ARG 9
#define msrm_dynamics_bias_forces_batch_SZ_RES 3
#define msrm_dynamics_bias_forces_batch_SZ_IW 0
#define msrm_dynamics_bias_forces_batch_SZ_W 388
#define MSRM_DYNAMICS_BIAS_FORCES_BATCH_SZ_ARG msrm_dynamics_bias_forces_batch_SZ_ARG
#define MSRM_DYNAMICS_BIAS_FORCES_BATCH_SZ_RES msrm_dynamics_bias_forces_batch_SZ_RES
#define MSRM_DYNAMICS_BIAS_FORCES_BATCH_SZ_IW msrm_dynamics_bias_forces_batch_SZ_IW
#define MSRM_DYNAMICS_BIAS_FORCES_BATCH_SZ_W msrm_dynamics_bias_forces_batch_SZ_W

#define msrm_dynamics_forward_dynamics msrm_cv_dynamics_forward_dynamics
#define msrm_dynamics_forward_dynamics_checkout msrm_cv_dynamics_forward_dynamics_checkout
#define msrm_dynamics_forward_dynamics_release msrm_cv_dynamics_forward_dynamics_release
#define msrm_dynamics_forward_dynamics_incref msrm_cv_dynamics_forward_dynamics_incref
#define msrm_dynamics_forward_dynamics_decref msrm_cv_dynamics_forward_dynamics_decref
#define msrm_dynamics_forward_dynamics_n_in msrm_cv_dynamics_forward_dynamics_n_in
#define msrm_dynamics_forward_dynamics_n_out msrm_cv_dynamics_forward_dynamics_n_out
#define msrm_dynamics_forward_dynamics_default_in msrm_cv_dynamics_forward_dynamics_default_in
#define msrm_dynamics_forward_dynamics_name_in msrm_cv_dynamics_forward_dynamics_name_in
#define msrm_dynamics_forward_dynamics_name_out msrm_cv_dynamics_forward_dynamics_name_out
#define msrm_dynamics_forward_dynamics_sparsity_in msrm_cv_dynamics_forward_dynamics_sparsity_in
#define msrm_dynamics_forward_dynamics_sparsity_out msrm_cv_dynamics_forward_dynamics_sparsity_out
#define msrm_dynamics_forward_dynamics_work msrm_cv_dynamics_forward_dynamics_work
#define msrm_dynamics_forward_dynamics_work_bytes msrm_cv_dynamics_forward_dynamics_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_forward_dynamics
 *
 * qdd = M^-1 (tau - C qd - N - damping) (paper: Eq. 8).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] qd         4x1     [1/m/s, 1/m/s] configuration velocity
 *   arg[2] tau        4x1     [N m^2] generalized force on q
 *   arg[3] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] qdd        4x1     [1/m/s^2, 1/m/s^2] configuration acceleration
 * Operations: 1274 arithmetic (1325 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 4 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: qdd may be the memory of q; qdd may be the memory of qd; qdd may be the memory of tau; no other output may overlap an input (checked on this code).
 * msrm_dynamics_forward_dynamics_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_forward_dynamics(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_forward_dynamics_checkout(void);
void msrm_dynamics_forward_dynamics_release(int mem);
void msrm_dynamics_forward_dynamics_incref(void);
void msrm_dynamics_forward_dynamics_decref(void);
casadi_int msrm_dynamics_forward_dynamics_n_in(void);
casadi_int msrm_dynamics_forward_dynamics_n_out(void);
casadi_real msrm_dynamics_forward_dynamics_default_in(casadi_int i);
const char* msrm_dynamics_forward_dynamics_name_in(casadi_int i);
const char* msrm_dynamics_forward_dynamics_name_out(casadi_int i);
const casadi_int* msrm_dynamics_forward_dynamics_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_forward_dynamics_sparsity_out(casadi_int i);
int msrm_dynamics_forward_dynamics_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_forward_dynamics_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_forward_dynamics_SZ_ARG 4
#define msrm_dynamics_forward_dynamics_SZ_RES 1
#define msrm_dynamics_forward_dynamics_SZ_IW 0
#define msrm_dynamics_forward_dynamics_SZ_W 0
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_ARG msrm_dynamics_forward_dynamics_SZ_ARG
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_RES msrm_dynamics_forward_dynamics_SZ_RES
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_IW msrm_dynamics_forward_dynamics_SZ_IW
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_SZ_W msrm_dynamics_forward_dynamics_SZ_W
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_Q 0
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_Q_SIZE 4
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_QD 1
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_QD_SIZE 4
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_TAU 2
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_TAU_SIZE 4
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_PARAMS 3
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_OUT_QDD 0
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_OUT_QDD_SIZE 4

#define msrm_dynamics_forward_dynamics_batch msrm_cv_dynamics_forward_dynamics_batch
#define msrm_dynamics_forward_dynamics_batch_checkout msrm_cv_dynamics_forward_dynamics_batch_checkout
#define msrm_dynamics_forward_dynamics_batch_release msrm_cv_dynamics_forward_dynamics_batch_release
#define msrm_dynamics_forward_dynamics_batch_incref msrm_cv_dynamics_forward_dynamics_batch_incref
#define msrm_dynamics_forward_dynamics_batch_decref msrm_cv_dynamics_forward_dynamics_batch_decref
#define msrm_dynamics_forward_dynamics_batch_n_in msrm_cv_dynamics_forward_dynamics_batch_n_in
#define msrm_dynamics_forward_dynamics_batch_n_out msrm_cv_dynamics_forward_dynamics_batch_n_out
#define msrm_dynamics_forward_dynamics_batch_default_in msrm_cv_dynamics_forward_dynamics_batch_default_in
#define msrm_dynamics_forward_dynamics_batch_name_in msrm_cv_dynamics_forward_dynamics_batch_name_in
#define msrm_dynamics_forward_dynamics_batch_name_out msrm_cv_dynamics_forward_dynamics_batch_name_out
#define msrm_dynamics_forward_dynamics_batch_sparsity_in msrm_cv_dynamics_forward_dynamics_batch_sparsity_in
#define msrm_dynamics_forward_dynamics_batch_sparsity_out msrm_cv_dynamics_forward_dynamics_batch_sparsity_out
#define msrm_dynamics_forward_dynamics_batch_work msrm_cv_dynamics_forward_dynamics_batch_work
#define msrm_dynamics_forward_dynamics_batch_work_bytes msrm_cv_dynamics_forward_dynamics_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_forward_dynamics_batch
 *
 * msrm_dynamics_forward_dynamics for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 12 pointers, res 3; iw unused: pass NULL; w: casadi_real[390]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_forward_dynamics_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_forward_dynamics_batch_checkout(void);
void msrm_dynamics_forward_dynamics_batch_release(int mem);
void msrm_dynamics_forward_dynamics_batch_incref(void);
void msrm_dynamics_forward_dynamics_batch_decref(void);
casadi_int msrm_dynamics_forward_dynamics_batch_n_in(void);
casadi_int msrm_dynamics_forward_dynamics_batch_n_out(void);
casadi_real msrm_dynamics_forward_dynamics_batch_default_in(casadi_int i);
const char* msrm_dynamics_forward_dynamics_batch_name_in(casadi_int i);
const char* msrm_dynamics_forward_dynamics_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_forward_dynamics_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_forward_dynamics_batch_sparsity_out(casadi_int i);
int msrm_dynamics_forward_dynamics_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_forward_dynamics_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_forward_dynamics_batch_SZ_ARG 12
#define msrm_dynamics_forward_dynamics_batch_SZ_RES 3
#define msrm_dynamics_forward_dynamics_batch_SZ_IW 0
#define msrm_dynamics_forward_dynamics_batch_SZ_W 390
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_BATCH_SZ_ARG msrm_dynamics_forward_dynamics_batch_SZ_ARG
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_BATCH_SZ_RES msrm_dynamics_forward_dynamics_batch_SZ_RES
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_BATCH_SZ_IW msrm_dynamics_forward_dynamics_batch_SZ_IW
#define MSRM_DYNAMICS_FORWARD_DYNAMICS_BATCH_SZ_W msrm_dynamics_forward_dynamics_batch_SZ_W

#define msrm_dynamics_linearized_dynamics msrm_cv_dynamics_linearized_dynamics
#define msrm_dynamics_linearized_dynamics_checkout msrm_cv_dynamics_linearized_dynamics_checkout
#define msrm_dynamics_linearized_dynamics_release msrm_cv_dynamics_linearized_dynamics_release
#define msrm_dynamics_linearized_dynamics_incref msrm_cv_dynamics_linearized_dynamics_incref
#define msrm_dynamics_linearized_dynamics_decref msrm_cv_dynamics_linearized_dynamics_decref
#define msrm_dynamics_linearized_dynamics_n_in msrm_cv_dynamics_linearized_dynamics_n_in
#define msrm_dynamics_linearized_dynamics_n_out msrm_cv_dynamics_linearized_dynamics_n_out
#define msrm_dynamics_linearized_dynamics_default_in msrm_cv_dynamics_linearized_dynamics_default_in
#define msrm_dynamics_linearized_dynamics_name_in msrm_cv_dynamics_linearized_dynamics_name_in
#define msrm_dynamics_linearized_dynamics_name_out msrm_cv_dynamics_linearized_dynamics_name_out
#define msrm_dynamics_linearized_dynamics_sparsity_in msrm_cv_dynamics_linearized_dynamics_sparsity_in
#define msrm_dynamics_linearized_dynamics_sparsity_out msrm_cv_dynamics_linearized_dynamics_sparsity_out
#define msrm_dynamics_linearized_dynamics_work msrm_cv_dynamics_linearized_dynamics_work
#define msrm_dynamics_linearized_dynamics_work_bytes msrm_cv_dynamics_linearized_dynamics_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_linearized_dynamics
 *
 * A = df/dx, B = df/dtau of x_dot = (qd, qdd), x = (q, qd) (paper: Eq. 8 (linearised)).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, 1/m] configuration [kappa_x_1, kappa_y_1, ..., kappa_x_n, kappa_y_n]
 *   arg[1] qd         4x1     [1/m/s, 1/m/s] configuration velocity
 *   arg[2] tau        4x1     [N m^2] generalized force on q
 *   arg[3] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] A          8x8     [1/s, 1/s^2 (per unit of x)] state matrix [[0, I], [dqdd/dq, dqdd/dqd]]
 *          column-major: element (i, j) is res[0][i + 8*j] (not a C [8][8] array)
 *   res[1] B          8x4     [(1/m, 1/m)/s^2 per (N m^2, N m^2)] input matrix [[0], [M^-1]]
 *          column-major: element (i, j) is res[1][i + 8*j] (not a C [8][4] array)
 * Operations: 5470 arithmetic (5617 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 4 pointers, res 2; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * msrm_dynamics_linearized_dynamics_batch: the same for 64 items at once (below).
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_linearized_dynamics(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_linearized_dynamics_checkout(void);
void msrm_dynamics_linearized_dynamics_release(int mem);
void msrm_dynamics_linearized_dynamics_incref(void);
void msrm_dynamics_linearized_dynamics_decref(void);
casadi_int msrm_dynamics_linearized_dynamics_n_in(void);
casadi_int msrm_dynamics_linearized_dynamics_n_out(void);
casadi_real msrm_dynamics_linearized_dynamics_default_in(casadi_int i);
const char* msrm_dynamics_linearized_dynamics_name_in(casadi_int i);
const char* msrm_dynamics_linearized_dynamics_name_out(casadi_int i);
const casadi_int* msrm_dynamics_linearized_dynamics_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_linearized_dynamics_sparsity_out(casadi_int i);
int msrm_dynamics_linearized_dynamics_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_linearized_dynamics_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_linearized_dynamics_SZ_ARG 4
#define msrm_dynamics_linearized_dynamics_SZ_RES 2
#define msrm_dynamics_linearized_dynamics_SZ_IW 0
#define msrm_dynamics_linearized_dynamics_SZ_W 0
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_SZ_ARG msrm_dynamics_linearized_dynamics_SZ_ARG
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_SZ_RES msrm_dynamics_linearized_dynamics_SZ_RES
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_SZ_IW msrm_dynamics_linearized_dynamics_SZ_IW
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_SZ_W msrm_dynamics_linearized_dynamics_SZ_W
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_Q 0
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_Q_SIZE 4
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_QD 1
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_QD_SIZE 4
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_TAU 2
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_TAU_SIZE 4
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_PARAMS 3
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_IN_PARAMS_SIZE 19
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_OUT_A 0
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_OUT_A_SIZE 64
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_OUT_B 1
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_OUT_B_SIZE 32

#define msrm_dynamics_linearized_dynamics_batch msrm_cv_dynamics_linearized_dynamics_batch
#define msrm_dynamics_linearized_dynamics_batch_checkout msrm_cv_dynamics_linearized_dynamics_batch_checkout
#define msrm_dynamics_linearized_dynamics_batch_release msrm_cv_dynamics_linearized_dynamics_batch_release
#define msrm_dynamics_linearized_dynamics_batch_incref msrm_cv_dynamics_linearized_dynamics_batch_incref
#define msrm_dynamics_linearized_dynamics_batch_decref msrm_cv_dynamics_linearized_dynamics_batch_decref
#define msrm_dynamics_linearized_dynamics_batch_n_in msrm_cv_dynamics_linearized_dynamics_batch_n_in
#define msrm_dynamics_linearized_dynamics_batch_n_out msrm_cv_dynamics_linearized_dynamics_batch_n_out
#define msrm_dynamics_linearized_dynamics_batch_default_in msrm_cv_dynamics_linearized_dynamics_batch_default_in
#define msrm_dynamics_linearized_dynamics_batch_name_in msrm_cv_dynamics_linearized_dynamics_batch_name_in
#define msrm_dynamics_linearized_dynamics_batch_name_out msrm_cv_dynamics_linearized_dynamics_batch_name_out
#define msrm_dynamics_linearized_dynamics_batch_sparsity_in msrm_cv_dynamics_linearized_dynamics_batch_sparsity_in
#define msrm_dynamics_linearized_dynamics_batch_sparsity_out msrm_cv_dynamics_linearized_dynamics_batch_sparsity_out
#define msrm_dynamics_linearized_dynamics_batch_work msrm_cv_dynamics_linearized_dynamics_batch_work
#define msrm_dynamics_linearized_dynamics_batch_work_bytes msrm_cv_dynamics_linearized_dynamics_batch_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_dynamics_linearized_dynamics_batch
 *
 * msrm_dynamics_linearized_dynamics for 64 items at once: every input and output is the horizontal
 * concatenation of 64 items (column-major).
 * Work: arg needs 12 pointers, res 6; iw unused: pass NULL; w: casadi_real[6536]; mem: pass 0.
 * ------------------------------------------------------------------------------ */
int msrm_dynamics_linearized_dynamics_batch(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_dynamics_linearized_dynamics_batch_checkout(void);
void msrm_dynamics_linearized_dynamics_batch_release(int mem);
void msrm_dynamics_linearized_dynamics_batch_incref(void);
void msrm_dynamics_linearized_dynamics_batch_decref(void);
casadi_int msrm_dynamics_linearized_dynamics_batch_n_in(void);
casadi_int msrm_dynamics_linearized_dynamics_batch_n_out(void);
casadi_real msrm_dynamics_linearized_dynamics_batch_default_in(casadi_int i);
const char* msrm_dynamics_linearized_dynamics_batch_name_in(casadi_int i);
const char* msrm_dynamics_linearized_dynamics_batch_name_out(casadi_int i);
const casadi_int* msrm_dynamics_linearized_dynamics_batch_sparsity_in(casadi_int i);
const casadi_int* msrm_dynamics_linearized_dynamics_batch_sparsity_out(casadi_int i);
int msrm_dynamics_linearized_dynamics_batch_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_dynamics_linearized_dynamics_batch_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_dynamics_linearized_dynamics_batch_SZ_ARG 12
#define msrm_dynamics_linearized_dynamics_batch_SZ_RES 6
#define msrm_dynamics_linearized_dynamics_batch_SZ_IW 0
#define msrm_dynamics_linearized_dynamics_batch_SZ_W 6536
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_BATCH_SZ_ARG msrm_dynamics_linearized_dynamics_batch_SZ_ARG
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_BATCH_SZ_RES msrm_dynamics_linearized_dynamics_batch_SZ_RES
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_BATCH_SZ_IW msrm_dynamics_linearized_dynamics_batch_SZ_IW
#define MSRM_DYNAMICS_LINEARIZED_DYNAMICS_BATCH_SZ_W msrm_dynamics_linearized_dynamics_batch_SZ_W

/* Configuration this file was compiled with (CasADi version, sizes of the C types). */
void msrm_cv_dynamics__casadi_version(int* major, int* minor, int* patch);
int msrm_cv_dynamics__casadi_int_size(void);
int msrm_cv_dynamics__casadi_real_size(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* MSRM_CV_DYNAMICS_HOST_H */
