/* autorotation native kernel: one ROS34PW2 step (Rosenbrock-W) for n <= SDX_ROS_MAX states and any
 * rates, see ar_six_dof_ros.c.  No model in here. */
#ifndef AR_SIX_DOF_ROS_H
#define AR_SIX_DOF_ROS_H

#define SDX_ROS_MAX 20

/* the rates f(y) of n states; 0 on success */
typedef int (*SdxRosRates)(void *ctx, const double *y, double *f);

typedef struct {
    int n, first;             /* states; the Jacobian's finite-difference columns [first, n) */
    SdxRosRates rates;
    void *ctx;
    double rtol, atol;
    double h_abs;             /* the step to try next (in: the first, out: the proposal) */
    double h_acc, err_acc;    /* Gustafsson's controller: the last accepted step and its error */
    long n_accepted;          /* accepted steps since the start (the controller's memory) */
    long *n_rejected, *n_total, max_steps;   /* counters: rejected, accepted + rejected (<= max_steps if > 0) */
    int jac_steps;            /* the W matrix is re-evaluated after this many accepted steps (1: every
                                 step) and after a rejected step with an older one */
    int jac_age;              /* accepted steps since it was evaluated (start: >= jac_steps) */
    double J[SDX_ROS_MAX][SDX_ROS_MAX];
} SdxRos;

/* one accepted step from (t, y) with f = f(y), not beyond t_bound: the end state yn, its rates fn,
 * the step taken h and the dense output Q (y(t + x h) = y + h sum_j Q[i][j] x^(j+1)); 0 if the step
 * size underflows, the step budget is used up or the Jacobian's rates fail */
int sdx_ros_step(SdxRos *r, double t, double t_bound, const double *y, const double *f, double *yn, double *fn,
                 double *h_out, double Q[][4]);

#endif
