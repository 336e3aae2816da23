/* body.fmu's shared step machinery (fmu_body.c) and its six-degree-of-freedom mode (fmu_body6.c). */
#ifndef FMU_BODY_H
#define FMU_BODY_H

#include "fmu_core.h"

#define FMU_BODY_MAX_NS 13 /* dof = 6: x, y, h, v_x, v_y, v_h, q0..q3, p, q, r (dof = 3: 6) */
#define FMU_BODY6_N_PRM 8  /* body6_expressions.PRM_NAMES */
#define FMU_BODY6_N_AUX 15 /* body6_expressions.AUX_NAMES */

/* what a step holds: the mass, the cross-flow drag area, the thrust and the density (the inputs,
 * corrected for a master that hands over the previous communication point's outputs) */
typedef struct { double m, cna, thrust, rho; } FmuBodyHeld;

/* dof = 6 (fmu_body6.c): the parameters' checks, the initial state, the inputs' checks, the outputs,
 * the state vector in and out of the FMU's variables, the rates and the base height of a state */
int fmu_body6_parameters(FmuInstance *fi, char *err, size_t n_err);
void fmu_body6_initialize(FmuInstance *fi);
int fmu_body6_check_inputs(FmuInstance *fi, char *err, size_t n_err);
int fmu_body6_outputs(FmuInstance *fi, char *err, size_t n_err);
int fmu_body6_load(FmuInstance *fi, double y[FMU_BODY_MAX_NS], char *err, size_t n_err);
int fmu_body6_store(FmuInstance *fi, const double y[FMU_BODY_MAX_NS]);
void fmu_body6_touchdown(FmuInstance *fi, const double y[FMU_BODY_MAX_NS]);
void fmu_body6_rates(FmuInstance *fi, const double *y, const FmuBodyHeld *k, double *dy);
double fmu_body6_height(FmuInstance *fi, const double *y);
#endif
