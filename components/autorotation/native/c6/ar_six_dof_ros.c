/* autorotation native kernel: the 6-DOF's flap dynamics step (see ar_six_dof_ros.h).  The flap modes
 * (|lambda| ~ Omega, coupled to the body rates and the rotor speed) hold an explicit method to
 * steps of ~1/Omega on the whole glide; ROS34PW2 (a W-method: its order holds with any matrix J)
 * takes steps set by the accuracy.  d_j = sqrt(eps) max(|y_j|, 1), as the translation-only
 * descent's Jacobian (ar_integrators.c). */
#include "ar_six_dof_ros.h"

#include <math.h>
#include <string.h>

/* the W matrix: forward differences in the columns [first, n), the others 0; 0 if the rates fail */
static int jacobian(SdxRos *r, const double *y, const double *f) {
    double ys[SDX_ROS_MAX], fs[SDX_ROS_MAX];
    int n = r->step.n, i, j;
    for (j = 0; j < n; ++j) {
        double d = 1.4901161193847656e-08 * fmax(fabs(y[j]), 1.0);
        if (j < r->first) { for (i = 0; i < n; ++i) r->J[i][j] = 0.; continue; }
        memcpy(ys, y, n * sizeof *ys);
        ys[j] = y[j] + d;
        d = ys[j] - y[j];
        if (r->step.rates(r->step.ctx, ys, fs)) return 0;
        for (i = 0; i < n; ++i) r->J[i][j] = (fs[i] - f[i]) / d;
    }
    r->jac_age = 0;
    return 1;
}

int sdx_ros_step(SdxRos *r, double t, double t_bound, const double *y, const double *f, double *yn, double *fn,
                 double *t_new, double *h_out, double Q[][4]) {
    if (r->jac_age >= r->jac_steps && !jacobian(r, y, f)) return 0;
    for (;;) {
        int st;
        r->step.stop_on_reject = r->jac_age > 0;   /* rejected with an older W matrix: a fresh one first */
        st = ar_ros_step(&r->step, &r->J[0][0], SDX_ROS_MAX, t, t_bound, y, f, yn, fn, t_new, h_out, Q);
        if (st == 2) {
            if (!jacobian(r, y, f)) return 0;
            continue;
        }
        if (st == 1) ++r->jac_age;
        return st;
    }
}
