/* autorotation native kernel: one step of the Rosenbrock-W method ROS34PW2 (Rang & Angermann 2005;
 * Hairer & Wanner, Solving ODEs II, sec. IV.7) for n <= AR_ROS_MAX states, any rates (a callback) and
 * a W matrix J given by the caller: the step of the translation-only descent (ar_integrators.c) and
 * of the 6-DOF's flap dynamics (c6/ar_six_dof_ros.c).  No model in here. */
#ifndef AR_ROS_STEP_H
#define AR_ROS_STEP_H

#define AR_ROS_MAX 20

/* the rates f(y); 0 on success, nonzero if they failed (the step is then rejected) */
typedef int (*ArRosRates)(void *ctx, const double *y, double *f);

typedef struct {
    int n;                        /* states */
    const int *norm_idx;          /* the states of the error norm, increasing */
    int n_norm;
    ArRosRates rates;
    void *ctx;
    double rtol, atol;
    double h_abs;                 /* the step to try (in), the next step's proposal (out, accepted) */
    double h_acc, err_acc;        /* Gustafsson's controller: the last accepted step and its error norm */
    long n_accepted;              /* accepted steps so far (the controller's memory) */
    long *n_rejected;             /* rejected steps (incremented) */
    long *n_tried, max_tried;     /* steps tried (incremented; optional, NULL); a budget if max_tried > 0 */
    int stop_on_reject;           /* 1: return 2 at the first rejection, h_abs unchanged (a fresh J?) */
} ArRos;

/* one step from (t, y), f = f(y), not beyond t_bound, with W matrix J (n x n, row i at J + i lda):
 * 1 accepted: the end (t_new, yn), its rates fn, the step h and the cubic Hermite dense output Q
 * (y(t + x h) = y + h sum_j Q[i][j] x^(j+1), Q[i][3] = 0); 2 rejected (stop_on_reject); 0 the step
 * size underflowed or the budget was used up */
int ar_ros_step(ArRos *r, const double *J, int lda, double t, double t_bound, const double *y, const double *f,
                double *yn, double *fn, double *t_new, double *h_out, double (*Q)[4]);

#endif
