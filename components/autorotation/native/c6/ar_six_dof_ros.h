/* autorotation native kernel: the 6-DOF's flap dynamics step, ROS34PW2 (native/c/ar_ros_step.c)
 * with its W matrix: the forward-difference Jacobian of the rates in the columns [first, n),
 * re-evaluated every jac_steps accepted steps and after a rejection with an older one.  No model. */
#ifndef AR_SIX_DOF_ROS_H
#define AR_SIX_DOF_ROS_H

#include "ar_ros_step.h"

#define SDX_ROS_MAX AR_ROS_MAX

typedef struct {
    ArRos step;               /* the step's options and controller (n, rates, ctx, rtol, atol, h_abs, ...) */
    int first;                /* the Jacobian's finite-difference columns [first, n), the others 0 */
    int jac_steps;            /* re-evaluated after this many accepted steps (1: every step) */
    int jac_age;              /* accepted steps since it was evaluated (start: >= jac_steps) */
    double J[SDX_ROS_MAX][SDX_ROS_MAX];
} SdxRos;

/* one accepted step from (t, y), f = f(y), not beyond t_bound (ar_ros_step's outputs); 0 if the step
 * size underflows, the step budget is used up or the Jacobian's rates fail */
int sdx_ros_step(SdxRos *r, double t, double t_bound, const double *y, const double *f, double *yn, double *fn,
                 double *t_new, double *h_out, double Q[][4]);

#endif
