/* SPDX-License-Identifier: MIT */
/* ------------------------------------------------------------------------------
 * GENERATED FILE - DO NOT EDIT. msrm_sym kinematics functions,
 * single precision (firmware build: casadi_real = float, casadi_int = int; float literals and float math functions; linker symbols end in _f). Roles emitted: kinematics, dynamics, control. Firmware compiles only msrm_control.c, msrm_control.h, msrm_layout.h (roles: control); the other roles are for host and on-target tests.
 * chart kappa_phi, q = [kappa, phi]; linker symbols msrm_*.
 * Regenerate with `make codegen` (msrm_sym/codegen); edits here are lost.
 * Source hash 6a8662c453d03428, CasADi 3.8.2.
 *
 * Calling convention (CasADi): int f(const casadi_real** arg, casadi_real** res,
 *   casadi_int* iw, casadi_real* w, int mem); returns 0 on success. arg[k] points to
 *   input k, res[k] to output k, all dense; matrices are stored column-major.
 *   iw and w are work arrays of at least <F>_SZ_IW and <F>_SZ_W elements (0: may be
 *   NULL). No heap, no global state: reentrant and thread-safe.
 * ------------------------------------------------------------------------------ */
#ifndef MSRM_KINEMATICS_FLOAT_H
#define MSRM_KINEMATICS_FLOAT_H

#ifdef __cplusplus
extern "C" {
#endif

#if defined(MSRM_HOST_BUILD_TYPES)
#error "msrm float header after an msrm host (double) header: casadi_real is already that build's type, so these prototypes would be wrong. Use the host and the float build in separate translation units."
#endif
#ifndef casadi_real
#define casadi_real float
#endif
#ifndef casadi_int
#define casadi_int int
#endif
#define MSRM_FLOAT_BUILD_TYPES 1
/* casadi_real must be float for these prototypes (compile error otherwise). */
typedef char msrm_kinematics_float_h_needs_casadi_real_float[(sizeof(casadi_real) == sizeof(float)) ? 1 : -1];

#define msrm_kinematics_tip_pose msrm_kinematics_tip_pose_f
#define msrm_kinematics_tip_pose_checkout msrm_kinematics_tip_pose_f_checkout
#define msrm_kinematics_tip_pose_release msrm_kinematics_tip_pose_f_release
#define msrm_kinematics_tip_pose_incref msrm_kinematics_tip_pose_f_incref
#define msrm_kinematics_tip_pose_decref msrm_kinematics_tip_pose_f_decref
#define msrm_kinematics_tip_pose_n_in msrm_kinematics_tip_pose_f_n_in
#define msrm_kinematics_tip_pose_n_out msrm_kinematics_tip_pose_f_n_out
#define msrm_kinematics_tip_pose_default_in msrm_kinematics_tip_pose_f_default_in
#define msrm_kinematics_tip_pose_name_in msrm_kinematics_tip_pose_f_name_in
#define msrm_kinematics_tip_pose_name_out msrm_kinematics_tip_pose_f_name_out
#define msrm_kinematics_tip_pose_sparsity_in msrm_kinematics_tip_pose_f_sparsity_in
#define msrm_kinematics_tip_pose_sparsity_out msrm_kinematics_tip_pose_f_sparsity_out
#define msrm_kinematics_tip_pose_work msrm_kinematics_tip_pose_f_work
#define msrm_kinematics_tip_pose_work_bytes msrm_kinematics_tip_pose_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_tip_pose
 *
 * Homogeneous transform of the last module tip in the base frame (paper: Eq. 2, 4).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] pose       4x4     [m (translation)] 4x4 homogeneous transform
 *          column-major: element (i, j) is res[0][i + 4*j] (not a C [4][4] array)
 * Operations: 237 arithmetic (281 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 112 B, worst in-file call chain 112 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_tip_pose(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_tip_pose_checkout(void);
void msrm_kinematics_tip_pose_release(int mem);
void msrm_kinematics_tip_pose_incref(void);
void msrm_kinematics_tip_pose_decref(void);
casadi_int msrm_kinematics_tip_pose_n_in(void);
casadi_int msrm_kinematics_tip_pose_n_out(void);
casadi_real msrm_kinematics_tip_pose_default_in(casadi_int i);
const char* msrm_kinematics_tip_pose_name_in(casadi_int i);
const char* msrm_kinematics_tip_pose_name_out(casadi_int i);
const casadi_int* msrm_kinematics_tip_pose_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_tip_pose_sparsity_out(casadi_int i);
int msrm_kinematics_tip_pose_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_tip_pose_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_tip_pose_SZ_ARG 2
#define msrm_kinematics_tip_pose_SZ_RES 1
#define msrm_kinematics_tip_pose_SZ_IW 0
#define msrm_kinematics_tip_pose_SZ_W 0
#define MSRM_KINEMATICS_TIP_POSE_SZ_ARG msrm_kinematics_tip_pose_SZ_ARG
#define MSRM_KINEMATICS_TIP_POSE_SZ_RES msrm_kinematics_tip_pose_SZ_RES
#define MSRM_KINEMATICS_TIP_POSE_SZ_IW msrm_kinematics_tip_pose_SZ_IW
#define MSRM_KINEMATICS_TIP_POSE_SZ_W msrm_kinematics_tip_pose_SZ_W
#define MSRM_KINEMATICS_TIP_POSE_IN_Q 0
#define MSRM_KINEMATICS_TIP_POSE_IN_Q_SIZE 4
#define MSRM_KINEMATICS_TIP_POSE_IN_PARAMS 1
#define MSRM_KINEMATICS_TIP_POSE_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_TIP_POSE_OUT_POSE 0
#define MSRM_KINEMATICS_TIP_POSE_OUT_POSE_SIZE 16

#define msrm_kinematics_module_tip_positions msrm_kinematics_module_tip_positions_f
#define msrm_kinematics_module_tip_positions_checkout msrm_kinematics_module_tip_positions_f_checkout
#define msrm_kinematics_module_tip_positions_release msrm_kinematics_module_tip_positions_f_release
#define msrm_kinematics_module_tip_positions_incref msrm_kinematics_module_tip_positions_f_incref
#define msrm_kinematics_module_tip_positions_decref msrm_kinematics_module_tip_positions_f_decref
#define msrm_kinematics_module_tip_positions_n_in msrm_kinematics_module_tip_positions_f_n_in
#define msrm_kinematics_module_tip_positions_n_out msrm_kinematics_module_tip_positions_f_n_out
#define msrm_kinematics_module_tip_positions_default_in msrm_kinematics_module_tip_positions_f_default_in
#define msrm_kinematics_module_tip_positions_name_in msrm_kinematics_module_tip_positions_f_name_in
#define msrm_kinematics_module_tip_positions_name_out msrm_kinematics_module_tip_positions_f_name_out
#define msrm_kinematics_module_tip_positions_sparsity_in msrm_kinematics_module_tip_positions_f_sparsity_in
#define msrm_kinematics_module_tip_positions_sparsity_out msrm_kinematics_module_tip_positions_f_sparsity_out
#define msrm_kinematics_module_tip_positions_work msrm_kinematics_module_tip_positions_f_work
#define msrm_kinematics_module_tip_positions_work_bytes msrm_kinematics_module_tip_positions_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_module_tip_positions
 *
 * Positions of every module tip in the base frame (paper: Eq. 4).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] positions  2x3     [m] row i = tip of module i
 *          column-major: element (i, j) is res[0][i + 2*j] (not a C [2][3] array)
 * Operations: 174 arithmetic (207 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 104 B, worst in-file call chain 104 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_module_tip_positions(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_module_tip_positions_checkout(void);
void msrm_kinematics_module_tip_positions_release(int mem);
void msrm_kinematics_module_tip_positions_incref(void);
void msrm_kinematics_module_tip_positions_decref(void);
casadi_int msrm_kinematics_module_tip_positions_n_in(void);
casadi_int msrm_kinematics_module_tip_positions_n_out(void);
casadi_real msrm_kinematics_module_tip_positions_default_in(casadi_int i);
const char* msrm_kinematics_module_tip_positions_name_in(casadi_int i);
const char* msrm_kinematics_module_tip_positions_name_out(casadi_int i);
const casadi_int* msrm_kinematics_module_tip_positions_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_module_tip_positions_sparsity_out(casadi_int i);
int msrm_kinematics_module_tip_positions_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_module_tip_positions_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_module_tip_positions_SZ_ARG 2
#define msrm_kinematics_module_tip_positions_SZ_RES 1
#define msrm_kinematics_module_tip_positions_SZ_IW 0
#define msrm_kinematics_module_tip_positions_SZ_W 0
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_SZ_ARG msrm_kinematics_module_tip_positions_SZ_ARG
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_SZ_RES msrm_kinematics_module_tip_positions_SZ_RES
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_SZ_IW msrm_kinematics_module_tip_positions_SZ_IW
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_SZ_W msrm_kinematics_module_tip_positions_SZ_W
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_IN_Q 0
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_IN_Q_SIZE 4
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_IN_PARAMS 1
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_OUT_POSITIONS 0
#define MSRM_KINEMATICS_MODULE_TIP_POSITIONS_OUT_POSITIONS_SIZE 6

#define msrm_kinematics_cable_lengths msrm_kinematics_cable_lengths_f
#define msrm_kinematics_cable_lengths_checkout msrm_kinematics_cable_lengths_f_checkout
#define msrm_kinematics_cable_lengths_release msrm_kinematics_cable_lengths_f_release
#define msrm_kinematics_cable_lengths_incref msrm_kinematics_cable_lengths_f_incref
#define msrm_kinematics_cable_lengths_decref msrm_kinematics_cable_lengths_f_decref
#define msrm_kinematics_cable_lengths_n_in msrm_kinematics_cable_lengths_f_n_in
#define msrm_kinematics_cable_lengths_n_out msrm_kinematics_cable_lengths_f_n_out
#define msrm_kinematics_cable_lengths_default_in msrm_kinematics_cable_lengths_f_default_in
#define msrm_kinematics_cable_lengths_name_in msrm_kinematics_cable_lengths_f_name_in
#define msrm_kinematics_cable_lengths_name_out msrm_kinematics_cable_lengths_f_name_out
#define msrm_kinematics_cable_lengths_sparsity_in msrm_kinematics_cable_lengths_f_sparsity_in
#define msrm_kinematics_cable_lengths_sparsity_out msrm_kinematics_cable_lengths_f_sparsity_out
#define msrm_kinematics_cable_lengths_work msrm_kinematics_cable_lengths_f_work
#define msrm_kinematics_cable_lengths_work_bytes msrm_kinematics_cable_lengths_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_cable_lengths
 *
 * Cable lengths from the configuration (actuator space) (paper: Eq. 3 (forward)).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] cables     2x3     [m] cable lengths, row i = module i, tendons 1-3
 *          column-major: element (i, j) is res[0][i + 2*j] (not a C [2][3] array)
 * Operations: 42 arithmetic (62 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 56 B, worst in-file call chain 56 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_cable_lengths(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_cable_lengths_checkout(void);
void msrm_kinematics_cable_lengths_release(int mem);
void msrm_kinematics_cable_lengths_incref(void);
void msrm_kinematics_cable_lengths_decref(void);
casadi_int msrm_kinematics_cable_lengths_n_in(void);
casadi_int msrm_kinematics_cable_lengths_n_out(void);
casadi_real msrm_kinematics_cable_lengths_default_in(casadi_int i);
const char* msrm_kinematics_cable_lengths_name_in(casadi_int i);
const char* msrm_kinematics_cable_lengths_name_out(casadi_int i);
const casadi_int* msrm_kinematics_cable_lengths_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_cable_lengths_sparsity_out(casadi_int i);
int msrm_kinematics_cable_lengths_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_cable_lengths_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_cable_lengths_SZ_ARG 2
#define msrm_kinematics_cable_lengths_SZ_RES 1
#define msrm_kinematics_cable_lengths_SZ_IW 0
#define msrm_kinematics_cable_lengths_SZ_W 0
#define MSRM_KINEMATICS_CABLE_LENGTHS_SZ_ARG msrm_kinematics_cable_lengths_SZ_ARG
#define MSRM_KINEMATICS_CABLE_LENGTHS_SZ_RES msrm_kinematics_cable_lengths_SZ_RES
#define MSRM_KINEMATICS_CABLE_LENGTHS_SZ_IW msrm_kinematics_cable_lengths_SZ_IW
#define MSRM_KINEMATICS_CABLE_LENGTHS_SZ_W msrm_kinematics_cable_lengths_SZ_W
#define MSRM_KINEMATICS_CABLE_LENGTHS_IN_Q 0
#define MSRM_KINEMATICS_CABLE_LENGTHS_IN_Q_SIZE 4
#define MSRM_KINEMATICS_CABLE_LENGTHS_IN_PARAMS 1
#define MSRM_KINEMATICS_CABLE_LENGTHS_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_CABLE_LENGTHS_OUT_CABLES 0
#define MSRM_KINEMATICS_CABLE_LENGTHS_OUT_CABLES_SIZE 6

#define msrm_kinematics_configuration_from_cables msrm_kinematics_configuration_from_cables_f
#define msrm_kinematics_configuration_from_cables_checkout msrm_kinematics_configuration_from_cables_f_checkout
#define msrm_kinematics_configuration_from_cables_release msrm_kinematics_configuration_from_cables_f_release
#define msrm_kinematics_configuration_from_cables_incref msrm_kinematics_configuration_from_cables_f_incref
#define msrm_kinematics_configuration_from_cables_decref msrm_kinematics_configuration_from_cables_f_decref
#define msrm_kinematics_configuration_from_cables_n_in msrm_kinematics_configuration_from_cables_f_n_in
#define msrm_kinematics_configuration_from_cables_n_out msrm_kinematics_configuration_from_cables_f_n_out
#define msrm_kinematics_configuration_from_cables_default_in msrm_kinematics_configuration_from_cables_f_default_in
#define msrm_kinematics_configuration_from_cables_name_in msrm_kinematics_configuration_from_cables_f_name_in
#define msrm_kinematics_configuration_from_cables_name_out msrm_kinematics_configuration_from_cables_f_name_out
#define msrm_kinematics_configuration_from_cables_sparsity_in msrm_kinematics_configuration_from_cables_f_sparsity_in
#define msrm_kinematics_configuration_from_cables_sparsity_out msrm_kinematics_configuration_from_cables_f_sparsity_out
#define msrm_kinematics_configuration_from_cables_work msrm_kinematics_configuration_from_cables_f_work
#define msrm_kinematics_configuration_from_cables_work_bytes msrm_kinematics_configuration_from_cables_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_configuration_from_cables
 *
 * Configuration from the cable lengths (atan2 quadrant, docs/design.md §2) (paper: Eq. 3 (inverse)).
 *
 * Inputs:
 *   arg[0] cables     2x3     [m] cable lengths, row i = module i, tendons 1-3
 *          column-major: element (i, j) is arg[0][i + 2*j] (not a C [2][3] array)
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 * Operations: 42 arithmetic (57 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 48 B, worst in-file call chain 48 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_configuration_from_cables(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_configuration_from_cables_checkout(void);
void msrm_kinematics_configuration_from_cables_release(int mem);
void msrm_kinematics_configuration_from_cables_incref(void);
void msrm_kinematics_configuration_from_cables_decref(void);
casadi_int msrm_kinematics_configuration_from_cables_n_in(void);
casadi_int msrm_kinematics_configuration_from_cables_n_out(void);
casadi_real msrm_kinematics_configuration_from_cables_default_in(casadi_int i);
const char* msrm_kinematics_configuration_from_cables_name_in(casadi_int i);
const char* msrm_kinematics_configuration_from_cables_name_out(casadi_int i);
const casadi_int* msrm_kinematics_configuration_from_cables_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_configuration_from_cables_sparsity_out(casadi_int i);
int msrm_kinematics_configuration_from_cables_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_configuration_from_cables_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_configuration_from_cables_SZ_ARG 2
#define msrm_kinematics_configuration_from_cables_SZ_RES 1
#define msrm_kinematics_configuration_from_cables_SZ_IW 0
#define msrm_kinematics_configuration_from_cables_SZ_W 0
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_SZ_ARG msrm_kinematics_configuration_from_cables_SZ_ARG
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_SZ_RES msrm_kinematics_configuration_from_cables_SZ_RES
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_SZ_IW msrm_kinematics_configuration_from_cables_SZ_IW
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_SZ_W msrm_kinematics_configuration_from_cables_SZ_W
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_IN_CABLES 0
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_IN_CABLES_SIZE 6
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_IN_PARAMS 1
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_OUT_Q 0
#define MSRM_KINEMATICS_CONFIGURATION_FROM_CABLES_OUT_Q_SIZE 4

#define msrm_kinematics_tip_jacobian msrm_kinematics_tip_jacobian_f
#define msrm_kinematics_tip_jacobian_checkout msrm_kinematics_tip_jacobian_f_checkout
#define msrm_kinematics_tip_jacobian_release msrm_kinematics_tip_jacobian_f_release
#define msrm_kinematics_tip_jacobian_incref msrm_kinematics_tip_jacobian_f_incref
#define msrm_kinematics_tip_jacobian_decref msrm_kinematics_tip_jacobian_f_decref
#define msrm_kinematics_tip_jacobian_n_in msrm_kinematics_tip_jacobian_f_n_in
#define msrm_kinematics_tip_jacobian_n_out msrm_kinematics_tip_jacobian_f_n_out
#define msrm_kinematics_tip_jacobian_default_in msrm_kinematics_tip_jacobian_f_default_in
#define msrm_kinematics_tip_jacobian_name_in msrm_kinematics_tip_jacobian_f_name_in
#define msrm_kinematics_tip_jacobian_name_out msrm_kinematics_tip_jacobian_f_name_out
#define msrm_kinematics_tip_jacobian_sparsity_in msrm_kinematics_tip_jacobian_f_sparsity_in
#define msrm_kinematics_tip_jacobian_sparsity_out msrm_kinematics_tip_jacobian_f_sparsity_out
#define msrm_kinematics_tip_jacobian_work msrm_kinematics_tip_jacobian_f_work
#define msrm_kinematics_tip_jacobian_work_bytes msrm_kinematics_tip_jacobian_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_tip_jacobian
 *
 * Geometric tip Jacobian J_CT: rows 0-2 linear, 3-5 angular velocity (world) (paper: J_CT, Sec. 2.1).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] jacobian   6x4     [m, rad per unit of q] tip twist / qd
 *          column-major: element (i, j) is res[0][i + 6*j] (not a C [6][4] array)
 * Operations: 705 arithmetic (757 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 336 B, worst in-file call chain 336 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_tip_jacobian(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_tip_jacobian_checkout(void);
void msrm_kinematics_tip_jacobian_release(int mem);
void msrm_kinematics_tip_jacobian_incref(void);
void msrm_kinematics_tip_jacobian_decref(void);
casadi_int msrm_kinematics_tip_jacobian_n_in(void);
casadi_int msrm_kinematics_tip_jacobian_n_out(void);
casadi_real msrm_kinematics_tip_jacobian_default_in(casadi_int i);
const char* msrm_kinematics_tip_jacobian_name_in(casadi_int i);
const char* msrm_kinematics_tip_jacobian_name_out(casadi_int i);
const casadi_int* msrm_kinematics_tip_jacobian_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_tip_jacobian_sparsity_out(casadi_int i);
int msrm_kinematics_tip_jacobian_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_tip_jacobian_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_tip_jacobian_SZ_ARG 2
#define msrm_kinematics_tip_jacobian_SZ_RES 1
#define msrm_kinematics_tip_jacobian_SZ_IW 0
#define msrm_kinematics_tip_jacobian_SZ_W 0
#define MSRM_KINEMATICS_TIP_JACOBIAN_SZ_ARG msrm_kinematics_tip_jacobian_SZ_ARG
#define MSRM_KINEMATICS_TIP_JACOBIAN_SZ_RES msrm_kinematics_tip_jacobian_SZ_RES
#define MSRM_KINEMATICS_TIP_JACOBIAN_SZ_IW msrm_kinematics_tip_jacobian_SZ_IW
#define MSRM_KINEMATICS_TIP_JACOBIAN_SZ_W msrm_kinematics_tip_jacobian_SZ_W
#define MSRM_KINEMATICS_TIP_JACOBIAN_IN_Q 0
#define MSRM_KINEMATICS_TIP_JACOBIAN_IN_Q_SIZE 4
#define MSRM_KINEMATICS_TIP_JACOBIAN_IN_PARAMS 1
#define MSRM_KINEMATICS_TIP_JACOBIAN_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_TIP_JACOBIAN_OUT_JACOBIAN 0
#define MSRM_KINEMATICS_TIP_JACOBIAN_OUT_JACOBIAN_SIZE 24

#define msrm_kinematics_tip_jacobian_dot_qd msrm_kinematics_tip_jacobian_dot_qd_f
#define msrm_kinematics_tip_jacobian_dot_qd_checkout msrm_kinematics_tip_jacobian_dot_qd_f_checkout
#define msrm_kinematics_tip_jacobian_dot_qd_release msrm_kinematics_tip_jacobian_dot_qd_f_release
#define msrm_kinematics_tip_jacobian_dot_qd_incref msrm_kinematics_tip_jacobian_dot_qd_f_incref
#define msrm_kinematics_tip_jacobian_dot_qd_decref msrm_kinematics_tip_jacobian_dot_qd_f_decref
#define msrm_kinematics_tip_jacobian_dot_qd_n_in msrm_kinematics_tip_jacobian_dot_qd_f_n_in
#define msrm_kinematics_tip_jacobian_dot_qd_n_out msrm_kinematics_tip_jacobian_dot_qd_f_n_out
#define msrm_kinematics_tip_jacobian_dot_qd_default_in msrm_kinematics_tip_jacobian_dot_qd_f_default_in
#define msrm_kinematics_tip_jacobian_dot_qd_name_in msrm_kinematics_tip_jacobian_dot_qd_f_name_in
#define msrm_kinematics_tip_jacobian_dot_qd_name_out msrm_kinematics_tip_jacobian_dot_qd_f_name_out
#define msrm_kinematics_tip_jacobian_dot_qd_sparsity_in msrm_kinematics_tip_jacobian_dot_qd_f_sparsity_in
#define msrm_kinematics_tip_jacobian_dot_qd_sparsity_out msrm_kinematics_tip_jacobian_dot_qd_f_sparsity_out
#define msrm_kinematics_tip_jacobian_dot_qd_work msrm_kinematics_tip_jacobian_dot_qd_f_work
#define msrm_kinematics_tip_jacobian_dot_qd_work_bytes msrm_kinematics_tip_jacobian_dot_qd_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_tip_jacobian_dot_qd
 *
 * Time derivative of the tip Jacobian times qd (twist acceleration bias) (paper: d/dt J_CT qd).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 *   arg[1] qd         4x1     [1/m/s, rad/s] configuration velocity
 *   arg[2] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] jdot_qd    6x1     [m/s^2, rad/s^2] Jdot qd
 * Operations: 1814 arithmetic (1854 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 3 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 504 B, worst in-file call chain 504 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_tip_jacobian_dot_qd(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_tip_jacobian_dot_qd_checkout(void);
void msrm_kinematics_tip_jacobian_dot_qd_release(int mem);
void msrm_kinematics_tip_jacobian_dot_qd_incref(void);
void msrm_kinematics_tip_jacobian_dot_qd_decref(void);
casadi_int msrm_kinematics_tip_jacobian_dot_qd_n_in(void);
casadi_int msrm_kinematics_tip_jacobian_dot_qd_n_out(void);
casadi_real msrm_kinematics_tip_jacobian_dot_qd_default_in(casadi_int i);
const char* msrm_kinematics_tip_jacobian_dot_qd_name_in(casadi_int i);
const char* msrm_kinematics_tip_jacobian_dot_qd_name_out(casadi_int i);
const casadi_int* msrm_kinematics_tip_jacobian_dot_qd_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_tip_jacobian_dot_qd_sparsity_out(casadi_int i);
int msrm_kinematics_tip_jacobian_dot_qd_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_tip_jacobian_dot_qd_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_tip_jacobian_dot_qd_SZ_ARG 3
#define msrm_kinematics_tip_jacobian_dot_qd_SZ_RES 1
#define msrm_kinematics_tip_jacobian_dot_qd_SZ_IW 0
#define msrm_kinematics_tip_jacobian_dot_qd_SZ_W 0
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_SZ_ARG msrm_kinematics_tip_jacobian_dot_qd_SZ_ARG
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_SZ_RES msrm_kinematics_tip_jacobian_dot_qd_SZ_RES
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_SZ_IW msrm_kinematics_tip_jacobian_dot_qd_SZ_IW
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_SZ_W msrm_kinematics_tip_jacobian_dot_qd_SZ_W
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_IN_Q 0
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_IN_Q_SIZE 4
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_IN_QD 1
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_IN_QD_SIZE 4
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_IN_PARAMS 2
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_OUT_JDOT_QD 0
#define MSRM_KINEMATICS_TIP_JACOBIAN_DOT_QD_OUT_JDOT_QD_SIZE 6

#define msrm_kinematics_actuator_jacobian msrm_kinematics_actuator_jacobian_f
#define msrm_kinematics_actuator_jacobian_checkout msrm_kinematics_actuator_jacobian_f_checkout
#define msrm_kinematics_actuator_jacobian_release msrm_kinematics_actuator_jacobian_f_release
#define msrm_kinematics_actuator_jacobian_incref msrm_kinematics_actuator_jacobian_f_incref
#define msrm_kinematics_actuator_jacobian_decref msrm_kinematics_actuator_jacobian_f_decref
#define msrm_kinematics_actuator_jacobian_n_in msrm_kinematics_actuator_jacobian_f_n_in
#define msrm_kinematics_actuator_jacobian_n_out msrm_kinematics_actuator_jacobian_f_n_out
#define msrm_kinematics_actuator_jacobian_default_in msrm_kinematics_actuator_jacobian_f_default_in
#define msrm_kinematics_actuator_jacobian_name_in msrm_kinematics_actuator_jacobian_f_name_in
#define msrm_kinematics_actuator_jacobian_name_out msrm_kinematics_actuator_jacobian_f_name_out
#define msrm_kinematics_actuator_jacobian_sparsity_in msrm_kinematics_actuator_jacobian_f_sparsity_in
#define msrm_kinematics_actuator_jacobian_sparsity_out msrm_kinematics_actuator_jacobian_f_sparsity_out
#define msrm_kinematics_actuator_jacobian_work msrm_kinematics_actuator_jacobian_f_work
#define msrm_kinematics_actuator_jacobian_work_bytes msrm_kinematics_actuator_jacobian_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_actuator_jacobian
 *
 * J_AC = dq/d(cables); singular at zero curvature (phi undefined there) (paper: J_AC, Sec. 2.1).
 *
 * Inputs:
 *   arg[0] cables     2x3     [m] cable lengths, row i = module i, tendons 1-3
 *          column-major: element (i, j) is arg[0][i + 2*j] (not a C [2][3] array)
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] jacobian   4x6     [per m] columns l_11, l_12, l_13, l_21, ...
 *          column-major: element (i, j) is res[0][i + 4*j] (not a C [4][6] array)
 * Operations: 108 arithmetic (146 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 56 B, worst in-file call chain 56 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_actuator_jacobian(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_actuator_jacobian_checkout(void);
void msrm_kinematics_actuator_jacobian_release(int mem);
void msrm_kinematics_actuator_jacobian_incref(void);
void msrm_kinematics_actuator_jacobian_decref(void);
casadi_int msrm_kinematics_actuator_jacobian_n_in(void);
casadi_int msrm_kinematics_actuator_jacobian_n_out(void);
casadi_real msrm_kinematics_actuator_jacobian_default_in(casadi_int i);
const char* msrm_kinematics_actuator_jacobian_name_in(casadi_int i);
const char* msrm_kinematics_actuator_jacobian_name_out(casadi_int i);
const casadi_int* msrm_kinematics_actuator_jacobian_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_actuator_jacobian_sparsity_out(casadi_int i);
int msrm_kinematics_actuator_jacobian_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_actuator_jacobian_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_actuator_jacobian_SZ_ARG 2
#define msrm_kinematics_actuator_jacobian_SZ_RES 1
#define msrm_kinematics_actuator_jacobian_SZ_IW 0
#define msrm_kinematics_actuator_jacobian_SZ_W 0
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_SZ_ARG msrm_kinematics_actuator_jacobian_SZ_ARG
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_SZ_RES msrm_kinematics_actuator_jacobian_SZ_RES
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_SZ_IW msrm_kinematics_actuator_jacobian_SZ_IW
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_SZ_W msrm_kinematics_actuator_jacobian_SZ_W
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_IN_CABLES 0
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_IN_CABLES_SIZE 6
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_IN_PARAMS 1
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_OUT_JACOBIAN 0
#define MSRM_KINEMATICS_ACTUATOR_JACOBIAN_OUT_JACOBIAN_SIZE 24

#define msrm_kinematics_actuator_tip_jacobian msrm_kinematics_actuator_tip_jacobian_f
#define msrm_kinematics_actuator_tip_jacobian_checkout msrm_kinematics_actuator_tip_jacobian_f_checkout
#define msrm_kinematics_actuator_tip_jacobian_release msrm_kinematics_actuator_tip_jacobian_f_release
#define msrm_kinematics_actuator_tip_jacobian_incref msrm_kinematics_actuator_tip_jacobian_f_incref
#define msrm_kinematics_actuator_tip_jacobian_decref msrm_kinematics_actuator_tip_jacobian_f_decref
#define msrm_kinematics_actuator_tip_jacobian_n_in msrm_kinematics_actuator_tip_jacobian_f_n_in
#define msrm_kinematics_actuator_tip_jacobian_n_out msrm_kinematics_actuator_tip_jacobian_f_n_out
#define msrm_kinematics_actuator_tip_jacobian_default_in msrm_kinematics_actuator_tip_jacobian_f_default_in
#define msrm_kinematics_actuator_tip_jacobian_name_in msrm_kinematics_actuator_tip_jacobian_f_name_in
#define msrm_kinematics_actuator_tip_jacobian_name_out msrm_kinematics_actuator_tip_jacobian_f_name_out
#define msrm_kinematics_actuator_tip_jacobian_sparsity_in msrm_kinematics_actuator_tip_jacobian_f_sparsity_in
#define msrm_kinematics_actuator_tip_jacobian_sparsity_out msrm_kinematics_actuator_tip_jacobian_f_sparsity_out
#define msrm_kinematics_actuator_tip_jacobian_work msrm_kinematics_actuator_tip_jacobian_f_work
#define msrm_kinematics_actuator_tip_jacobian_work_bytes msrm_kinematics_actuator_tip_jacobian_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_actuator_tip_jacobian
 *
 * J = J_CT J_AC: tip twist per cable rate; singular at zero curvature (paper: J, Sec. 2.1).
 *
 * Inputs:
 *   arg[0] cables     2x3     [m] cable lengths, row i = module i, tendons 1-3
 *          column-major: element (i, j) is arg[0][i + 2*j] (not a C [2][3] array)
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] jacobian   6x6     [m/m, rad/m] tip twist / cable rates
 *          column-major: element (i, j) is res[0][i + 6*j] (not a C [6][6] array)
 * Operations: 919 arithmetic (991 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 1; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 440 B, worst in-file call chain 440 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_actuator_tip_jacobian(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_actuator_tip_jacobian_checkout(void);
void msrm_kinematics_actuator_tip_jacobian_release(int mem);
void msrm_kinematics_actuator_tip_jacobian_incref(void);
void msrm_kinematics_actuator_tip_jacobian_decref(void);
casadi_int msrm_kinematics_actuator_tip_jacobian_n_in(void);
casadi_int msrm_kinematics_actuator_tip_jacobian_n_out(void);
casadi_real msrm_kinematics_actuator_tip_jacobian_default_in(casadi_int i);
const char* msrm_kinematics_actuator_tip_jacobian_name_in(casadi_int i);
const char* msrm_kinematics_actuator_tip_jacobian_name_out(casadi_int i);
const casadi_int* msrm_kinematics_actuator_tip_jacobian_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_actuator_tip_jacobian_sparsity_out(casadi_int i);
int msrm_kinematics_actuator_tip_jacobian_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_actuator_tip_jacobian_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_actuator_tip_jacobian_SZ_ARG 2
#define msrm_kinematics_actuator_tip_jacobian_SZ_RES 1
#define msrm_kinematics_actuator_tip_jacobian_SZ_IW 0
#define msrm_kinematics_actuator_tip_jacobian_SZ_W 0
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_SZ_ARG msrm_kinematics_actuator_tip_jacobian_SZ_ARG
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_SZ_RES msrm_kinematics_actuator_tip_jacobian_SZ_RES
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_SZ_IW msrm_kinematics_actuator_tip_jacobian_SZ_IW
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_SZ_W msrm_kinematics_actuator_tip_jacobian_SZ_W
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_IN_CABLES 0
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_IN_CABLES_SIZE 6
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_IN_PARAMS 1
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_OUT_JACOBIAN 0
#define MSRM_KINEMATICS_ACTUATOR_TIP_JACOBIAN_OUT_JACOBIAN_SIZE 36

#define msrm_kinematics_backbone msrm_kinematics_backbone_f
#define msrm_kinematics_backbone_checkout msrm_kinematics_backbone_f_checkout
#define msrm_kinematics_backbone_release msrm_kinematics_backbone_f_release
#define msrm_kinematics_backbone_incref msrm_kinematics_backbone_f_incref
#define msrm_kinematics_backbone_decref msrm_kinematics_backbone_f_decref
#define msrm_kinematics_backbone_n_in msrm_kinematics_backbone_f_n_in
#define msrm_kinematics_backbone_n_out msrm_kinematics_backbone_f_n_out
#define msrm_kinematics_backbone_default_in msrm_kinematics_backbone_f_default_in
#define msrm_kinematics_backbone_name_in msrm_kinematics_backbone_f_name_in
#define msrm_kinematics_backbone_name_out msrm_kinematics_backbone_f_name_out
#define msrm_kinematics_backbone_sparsity_in msrm_kinematics_backbone_f_sparsity_in
#define msrm_kinematics_backbone_sparsity_out msrm_kinematics_backbone_f_sparsity_out
#define msrm_kinematics_backbone_work msrm_kinematics_backbone_f_work
#define msrm_kinematics_backbone_work_bytes msrm_kinematics_backbone_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_backbone
 *
 * Points at normalised arc length s of every module's arc, their frames and the tendon routing points (world frame; exact at zero curvature) (paper: Eq. 2, 4).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 *   arg[1] s          scalar  [1] normalised arc length in [0, 1]
 *   arg[2] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] points     2x3     [m] row i = module i at s
 *          column-major: element (i, j) is res[0][i + 2*j] (not a C [2][3] array)
 *   res[1] frames     6x3     [1] rows 3i..3i+2 = rotation of module i at s
 *          column-major: element (i, j) is res[1][i + 6*j] (not a C [6][3] array)
 *   res[2] tendons    6x3     [m] row 3i+j = tendon j of module i at s
 *          column-major: element (i, j) is res[2][i + 6*j] (not a C [6][3] array)
 * Operations: 407 arithmetic (484 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 3 pointers, res 3; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 168 B, worst in-file call chain 168 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_backbone(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_backbone_checkout(void);
void msrm_kinematics_backbone_release(int mem);
void msrm_kinematics_backbone_incref(void);
void msrm_kinematics_backbone_decref(void);
casadi_int msrm_kinematics_backbone_n_in(void);
casadi_int msrm_kinematics_backbone_n_out(void);
casadi_real msrm_kinematics_backbone_default_in(casadi_int i);
const char* msrm_kinematics_backbone_name_in(casadi_int i);
const char* msrm_kinematics_backbone_name_out(casadi_int i);
const casadi_int* msrm_kinematics_backbone_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_backbone_sparsity_out(casadi_int i);
int msrm_kinematics_backbone_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_backbone_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_backbone_SZ_ARG 3
#define msrm_kinematics_backbone_SZ_RES 3
#define msrm_kinematics_backbone_SZ_IW 0
#define msrm_kinematics_backbone_SZ_W 0
#define MSRM_KINEMATICS_BACKBONE_SZ_ARG msrm_kinematics_backbone_SZ_ARG
#define MSRM_KINEMATICS_BACKBONE_SZ_RES msrm_kinematics_backbone_SZ_RES
#define MSRM_KINEMATICS_BACKBONE_SZ_IW msrm_kinematics_backbone_SZ_IW
#define MSRM_KINEMATICS_BACKBONE_SZ_W msrm_kinematics_backbone_SZ_W
#define MSRM_KINEMATICS_BACKBONE_IN_Q 0
#define MSRM_KINEMATICS_BACKBONE_IN_Q_SIZE 4
#define MSRM_KINEMATICS_BACKBONE_IN_S 1
#define MSRM_KINEMATICS_BACKBONE_IN_S_SIZE 1
#define MSRM_KINEMATICS_BACKBONE_IN_PARAMS 2
#define MSRM_KINEMATICS_BACKBONE_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_BACKBONE_OUT_POINTS 0
#define MSRM_KINEMATICS_BACKBONE_OUT_POINTS_SIZE 6
#define MSRM_KINEMATICS_BACKBONE_OUT_FRAMES 1
#define MSRM_KINEMATICS_BACKBONE_OUT_FRAMES_SIZE 18
#define MSRM_KINEMATICS_BACKBONE_OUT_TENDONS 2
#define MSRM_KINEMATICS_BACKBONE_OUT_TENDONS_SIZE 18

#define msrm_kinematics_output_matrices msrm_kinematics_output_matrices_f
#define msrm_kinematics_output_matrices_checkout msrm_kinematics_output_matrices_f_checkout
#define msrm_kinematics_output_matrices_release msrm_kinematics_output_matrices_f_release
#define msrm_kinematics_output_matrices_incref msrm_kinematics_output_matrices_f_incref
#define msrm_kinematics_output_matrices_decref msrm_kinematics_output_matrices_f_decref
#define msrm_kinematics_output_matrices_n_in msrm_kinematics_output_matrices_f_n_in
#define msrm_kinematics_output_matrices_n_out msrm_kinematics_output_matrices_f_n_out
#define msrm_kinematics_output_matrices_default_in msrm_kinematics_output_matrices_f_default_in
#define msrm_kinematics_output_matrices_name_in msrm_kinematics_output_matrices_f_name_in
#define msrm_kinematics_output_matrices_name_out msrm_kinematics_output_matrices_f_name_out
#define msrm_kinematics_output_matrices_sparsity_in msrm_kinematics_output_matrices_f_sparsity_in
#define msrm_kinematics_output_matrices_sparsity_out msrm_kinematics_output_matrices_f_sparsity_out
#define msrm_kinematics_output_matrices_work msrm_kinematics_output_matrices_f_work
#define msrm_kinematics_output_matrices_work_bytes msrm_kinematics_output_matrices_f_work_bytes
/* ------------------------------------------------------------------------------
 * msrm_kinematics_output_matrices
 *
 * C_tip = d p_tip/dx and C_cables = d l/dx of the linearised outputs (paper: Eq. 3, 4).
 *
 * Inputs:
 *   arg[0] q          4x1     [1/m, rad] configuration [kappa_1, phi_1, ..., kappa_n, phi_n]
 *   arg[1] params     19x1    [SI] physical parameters (MSRM_PARAM_* in msrm_layout.h)
 * Outputs:
 *   res[0] C_tip      3x8     [m per unit of x] [J_lin, 0]
 *          column-major: element (i, j) is res[0][i + 3*j] (not a C [3][8] array)
 *   res[1] C_cables   6x8     [m per unit of x] [dl/dq, 0], rows l_11, l_12, l_13, l_21, ...
 *          column-major: element (i, j) is res[1][i + 6*j] (not a C [6][8] array)
 * Operations: 458 arithmetic (566 CasADi instructions with inputs, outputs and constants).
 * Work: arg needs 2 pointers, res 2; iw unused: pass NULL; w unused: pass NULL; mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).
 * NULL: any input may be NULL (it reads as zeros); any output may be NULL (it is not written).
 * In place: no output may overlap an input (checked on this code).
 * Stack (arm-none-eabi-gcc 12.2.1 -mcpu=cortex-m4 -O2, make firmware-check): own frame 280 B, worst in-file call chain 280 B (library calls such as sinf not included).
 * ------------------------------------------------------------------------------ */
int msrm_kinematics_output_matrices(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int msrm_kinematics_output_matrices_checkout(void);
void msrm_kinematics_output_matrices_release(int mem);
void msrm_kinematics_output_matrices_incref(void);
void msrm_kinematics_output_matrices_decref(void);
casadi_int msrm_kinematics_output_matrices_n_in(void);
casadi_int msrm_kinematics_output_matrices_n_out(void);
casadi_real msrm_kinematics_output_matrices_default_in(casadi_int i);
const char* msrm_kinematics_output_matrices_name_in(casadi_int i);
const char* msrm_kinematics_output_matrices_name_out(casadi_int i);
const casadi_int* msrm_kinematics_output_matrices_sparsity_in(casadi_int i);
const casadi_int* msrm_kinematics_output_matrices_sparsity_out(casadi_int i);
int msrm_kinematics_output_matrices_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int msrm_kinematics_output_matrices_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define msrm_kinematics_output_matrices_SZ_ARG 2
#define msrm_kinematics_output_matrices_SZ_RES 2
#define msrm_kinematics_output_matrices_SZ_IW 0
#define msrm_kinematics_output_matrices_SZ_W 0
#define MSRM_KINEMATICS_OUTPUT_MATRICES_SZ_ARG msrm_kinematics_output_matrices_SZ_ARG
#define MSRM_KINEMATICS_OUTPUT_MATRICES_SZ_RES msrm_kinematics_output_matrices_SZ_RES
#define MSRM_KINEMATICS_OUTPUT_MATRICES_SZ_IW msrm_kinematics_output_matrices_SZ_IW
#define MSRM_KINEMATICS_OUTPUT_MATRICES_SZ_W msrm_kinematics_output_matrices_SZ_W
#define MSRM_KINEMATICS_OUTPUT_MATRICES_IN_Q 0
#define MSRM_KINEMATICS_OUTPUT_MATRICES_IN_Q_SIZE 4
#define MSRM_KINEMATICS_OUTPUT_MATRICES_IN_PARAMS 1
#define MSRM_KINEMATICS_OUTPUT_MATRICES_IN_PARAMS_SIZE 19
#define MSRM_KINEMATICS_OUTPUT_MATRICES_OUT_C_TIP 0
#define MSRM_KINEMATICS_OUTPUT_MATRICES_OUT_C_TIP_SIZE 24
#define MSRM_KINEMATICS_OUTPUT_MATRICES_OUT_C_CABLES 1
#define MSRM_KINEMATICS_OUTPUT_MATRICES_OUT_C_CABLES_SIZE 48

/* Configuration this file was compiled with (CasADi version, sizes of the C types). */
void msrm_kinematics_f__casadi_version(int* major, int* minor, int* patch);
int msrm_kinematics_f__casadi_int_size(void);
int msrm_kinematics_f__casadi_real_size(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* MSRM_KINEMATICS_FLOAT_H */
