/* autorotation native kernel: the compiled descent's integrators (no model in here: the rates are
 * ard_rates, ar_descent_model.c): Dormand-Prince 5(4) as scipy's RK45, the Rosenbrock-W method
 * ROS34PW2, the automatic switch between them, and one segment's integration with its events. */
#include "ar_descent_internal.h"
#include "ar_rk45.h"
#include "ar_ros_step.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* ------------------------------------------------------------------ Dormand-Prince 5(4), scipy */
static double rms_norm(const Model *m, const double *x, const double *scale) {
    double s = 0.;
    int k;
    for (k = 0; k < m->ny; ++k) { /* the active states, in increasing order */
        int i = m->active[k];
        s += (x[i] / scale[i]) * (x[i] / scale[i]);
    }
    return sqrt(s / m->ny);
}

/* scipy.integrate._ivp.common.select_initial_step for an error estimator of order `order` (RK45: 4,
 * Rodas4: 3) */
static double initial_step(Model *m, const double *y0, const double *f0, double interval, double rtol,
                           double atol, int order) {
    double scale[NY], d0, d1, d2, h0, h1, y1[NY], f1[NY], df[NY];
    int i;
    if (interval == 0.) return 0.;
    for (i = 0; i < NY; ++i) scale[i] = atol + fabs(y0[i]) * rtol;
    d0 = rms_norm(m, y0, scale);
    d1 = rms_norm(m, f0, scale);
    h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > interval) h0 = interval;
    for (i = 0; i < NY; ++i) y1[i] = y0[i] + h0 * f0[i];
    ard_rates(m, y1, f1);
    for (i = 0; i < NY; ++i) df[i] = f1[i] - f0[i];
    d2 = rms_norm(m, df, scale) / h0;
    if (d1 <= 1e-15 && d2 <= 1e-15) h1 = fmax(1e-6, h0 * 1e-3);
    else h1 = pow(0.01 / fmax(d1, d2), 1.0 / (order + 1.0));
    return fmin(fmin(100 * h0, h1), interval);
}

/* RK45._step_impl: one accepted step towards t_bound (returns 0 when the step size underflows) */
static int rk_step(Model *m, Solver *S, double t_bound, double rtol, double atol, long *n_rejected) {
    double K[7][NY], yn[NY], fn[NY], ys[NY], scale[NY], err[NY], h, t_new, h_abs, err_norm, factor;
    double min_step = 10. * fabs(nextafter(S->t, INFINITY) - S->t);
    int i, j, k, rejected = 0;
    h_abs = S->h_abs < min_step ? min_step : S->h_abs;
    for (;;) {
        if (h_abs < min_step) return 0;
        h = h_abs;
        t_new = S->t + h;
        if (t_new - t_bound > 0) t_new = t_bound;
        h = t_new - S->t;
        h_abs = fabs(h);
        for (i = 0; i < NY; ++i) K[0][i] = S->f[i];
        for (k = 1; k < 6; ++k) {
            for (i = 0; i < NY; ++i) {
                double dy = 0.;
                for (j = 0; j < k; ++j) dy += K[j][i] * AR_RK_A[k][j];
                ys[i] = S->y[i] + dy * h;
            }
            ard_rates(m, ys, K[k]);
        }
        for (i = 0; i < NY; ++i) {
            double dy = 0.;
            for (j = 0; j < 6; ++j) dy += K[j][i] * AR_RK_B[j];
            yn[i] = S->y[i] + h * dy;
        }
        ard_rates(m, yn, fn);
        for (i = 0; i < NY; ++i) K[6][i] = fn[i];
        for (i = 0; i < NY; ++i) {
            double e = 0.;
            for (j = 0; j < 7; ++j) e += K[j][i] * AR_RK_E[j];
            err[i] = e * h;
            scale[i] = atol + fmax(fabs(S->y[i]), fabs(yn[i])) * rtol;
        }
        err_norm = rms_norm(m, err, scale);
        if (m->failed || !isfinite(err_norm)) { /* rates failed at a stage: reject, as scipy does a NaN */
            m->failed = 0;
            err_norm = INFINITY;
        }
        if (err_norm < 1.) {
            factor = err_norm == 0. ? AR_RK_MAX_FACTOR
                                    : fmin(AR_RK_MAX_FACTOR, AR_RK_SAFETY * pow(err_norm, -0.2));
            if (rejected) factor = fmin(1., factor);
            h_abs *= factor;
            break;
        }
        h_abs *= fmax(AR_RK_MIN_FACTOR, AR_RK_SAFETY * pow(err_norm, -0.2));
        rejected = 1;
        ++*n_rejected;
    }
    { /* Hairer's stiffness estimate (DOPRI5): rho = |f(y_1) - f(Y_6)| / |y_1 - Y_6|, both at t + h */
        double num = 0., den = 0., d;
        for (i = 0; i < NY; ++i) {
            d = fn[i] - K[5][i]; num += d * d;
            d = yn[i] - ys[i]; den += d * d;
        }
        S->rho = den > 0. ? sqrt(num / den) : 0.;
    }
    /* dense output Q = K^T P (RkDenseOutput) */
    S->last.t_old = S->t;
    S->last.h = h;
    for (i = 0; i < NY; ++i) {
        S->last.y_old[i] = S->y[i];
        for (k = 0; k < 4; ++k) {
            double q = 0.;
            for (j = 0; j < 7; ++j) q += K[j][i] * AR_RK_P[j][k];
            S->last.Q[i][k] = q;
        }
    }
    S->t = t_new;
    for (i = 0; i < NY; ++i) { S->y[i] = yn[i]; S->f[i] = fn[i]; }
    S->h_abs = h_abs;
    return 1;
}

/* RkDenseOutput._call_impl: y_old + h Q (x, x^2, x^3, x^4), x = (t - t_old)/h */
void ard_dense(const Step *st, double t, double *y) {
    double x = (t - st->t_old) / st->h, p[4];
    int i;
    p[0] = x; p[1] = x * x; p[2] = p[1] * x; p[3] = p[2] * x;
    for (i = 0; i < NY; ++i)
        y[i] = st->h * (st->Q[i][0] * p[0] + st->Q[i][1] * p[1] + st->Q[i][2] * p[2] + st->Q[i][3] * p[3])
               + st->y_old[i];
}

/* ------------------------------------------------------------------------------ Rosenbrock */
/* ROS34PW2 (Rang & Angermann, BIT 45 (2005) 761-787), a linearly implicit Rosenbrock-W method for
 * the stiff stretches of a descent (Hairer & Wanner, Solving ODEs II, 2nd ed., sec. IV.7 and IV.11),
 * in the transformed variables k_i of their rodas.f (tableau: ar_rosenbrock.h, written by codegen
 * from the published coefficients):
 *     (I/(h gamma) - J) k_i = f(y + sum_j<i A_ij k_j) + sum_j<i (C_ij / h) k_j,   i = 1..4,
 *     y_1 = y + sum m_i k_i,   err = sum E_i k_i   (order 3, embedded order 2).
 * L-stable and stiffly accurate; f(y_1), the next step's first stage, is the step's fourth rate
 * evaluation.  The rates are autonomous within a segment (theta is constant), so the df/dt terms
 * vanish.  A W-method keeps its order with any matrix J: here the forward-difference Jacobian of the
 * same rates (one implementation of the physics) in its (v, omega) columns, 2 rate evaluations per
 * step; the h column (d rates / dh through the air density, ~1e-4 s^-2) is neither stiff nor needed.
 * (Reusing one Jacobian for 3 steps, as a W-method may, cost more: the rejections rose by 25 %.)
 * Dense output: the cubic Hermite interpolant of (y_0, f_0, y_1, f_1) (order 3, as the method).
 * Step control as rodas.f: h_new = h / max(1/6, min(5, err^(1/3) / 0.9)) with Gustafsson's
 * predictive controller, no increase right after a rejection; a stage whose rates fail (e.g. no
 * momentum root at a far stage argument) rejects the step like a too large error.
 * (Rodas4, order 4(3) with 6 stages and an exact Jacobian, took as many rate evaluations here: the
 * bilinear polar table makes the rates only piecewise smooth, which caps the order that pays.) */

/* forward differences J_ij = (f_i(y + d_j e_j) - f_i(y)) / d_j for the columns j >= first,
 * d_j = sqrt(eps) max(|y_j|, 1) (m, m/s, rad/s, m/s: the states' natural scales) of the active states
 * (v_i only with the dynamic inflow), the other columns 0;
 * 0 if a shifted evaluation fails */
static int jacobian(Model *m, const double *y, const double *f, int first, double J[NY][NY]) {
    double yd[NY], fd[NY];
    int i, j;
    for (j = 0; j < NY; ++j) {
        double d = 1.4901161193847656e-08 * fmax(fabs(y[j]), 1.0);
        /* the (v, omega, v_i) columns only: inactive v_i and the horizontal states (not stiff: their
           relaxation times are seconds) get 0, which a W-method allows */
        if (j < first || j >= IX || !m->on[j]) { for (i = 0; i < NY; ++i) J[i][j] = 0.; continue; }
        memcpy(yd, y, sizeof yd);
        yd[j] = y[j] + d;
        d = yd[j] - y[j]; /* the representable step */
        ard_rates(m, yd, fd);
        if (m->failed) return 0;
        for (i = 0; i < NY; ++i) J[i][j] = (fd[i] - f[i]) / d;
    }
    return 1;
}


/* the rates for ar_ros_step: nonzero (the failure cleared) if they failed */
static int ros_rates(void *ctx, const double *y, double *f) {
    Model *m = (Model *)ctx;
    ard_rates(m, y, f);
    if (!m->failed) return 0;
    m->failed = 0;
    return 1;
}

/* one accepted ROS34PW2 step towards t_bound (ar_ros_step.c) with the forward-difference W matrix
 * (0 when the step size underflows or the Jacobian's rates fail) */
static int ros_step(Model *m, Solver *S, double t_bound, double rtol, double atol, long *n_rejected) {
    double J[NY][NY], yn[NY], fn[NY], t_new, h;
    ArRos r;
    int i;
    if (!jacobian(m, S->y, S->f, 1, J)) return 0;
    { /* spectral radius of the (v, omega) block: the stiffness estimate of the automatic method */
        double tr = J[1][1] + J[2][2], det = J[1][1] * J[2][2] - J[1][2] * J[2][1], disc = 0.25 * tr * tr - det;
        S->rho = disc >= 0. ? fmax(fabs(0.5 * tr + sqrt(disc)), fabs(0.5 * tr - sqrt(disc))) : sqrt(det);
    }
    memset(&r, 0, sizeof r);
    r.n = NY; r.norm_idx = m->active; r.n_norm = m->ny; r.rates = ros_rates; r.ctx = m;
    r.rtol = rtol; r.atol = atol; r.h_abs = S->h_abs; r.h_acc = S->h_acc; r.err_acc = S->err_acc;
    r.n_accepted = S->n_accepted; r.n_rejected = n_rejected;
    if (ar_ros_step(&r, &J[0][0], NY, S->t, t_bound, S->y, S->f, yn, fn, &t_new, &h, S->last.Q) != 1) return 0;
    S->h_abs = r.h_abs; S->h_acc = r.h_acc; S->err_acc = r.err_acc; S->n_accepted = r.n_accepted;
    S->last.t_old = S->t;
    S->last.h = h;
    for (i = 0; i < NY; ++i) S->last.y_old[i] = S->y[i];
    S->t = t_new;
    for (i = 0; i < NY; ++i) { S->y[i] = yn[i]; S->f[i] = fn[i]; }
    return 1;
}

static double height_minus(const Step *st, double t, double level) {
    double y[NY];
    ard_dense(st, t, y);
    return y[0] - level;
}

typedef struct { const Step *st; double level; } HeightLevel;

static double height_level(void *ctx, double t) {
    const HeightLevel *c = (const HeightLevel *)ctx;
    return height_minus(c->st, t, c->level);
}

/* the time in [xa, xb] at which h(t) = level on the step's dense output (ar_brentq) */
static double brentq_height(const Step *st, double level, double xa, double xb, double xtol, double rtol) {
    HeightLevel c;
    c.st = st; c.level = level;
    return ar_brentq(height_level, &c, xa, xb, xtol, rtol);
}


void ard_fail(ArDescentResult *out, int status, const char *msg, double t) {
    out->status = status;
    snprintf(out->message, sizeof out->message, msg, t);
}

/* AR_METHOD_AUTO: RK45 while its steps are set by accuracy, the Rosenbrock method once they
 * are set by stability (h rho > AR_STIFF_ENTER, near DOPRI5's stability boundary ~3.3 on the
 * negative real axis, for AR_STIFF_STEPS steps in a row: Hairer's stiffness detection in DOPRI5
 * with a shorter run), and back to RK45 when the Rosenbrock steps fall to h rho < AR_STIFF_LEAVE
 * (RK45 could take them) twice in a row, judged on the step ROS34PW2's controller proposes next and
 * only after AR_STIFF_MIN_STEPS steps (its first steps after the switch, at rtol / 100 below, are
 * short and still growing: judged on the steps taken from the first one, a loose rtol made the two
 * methods take turns every few steps).  Every segment starts with RK45.  The ROS34PW2 steps are
 * controlled at AR_STIFF_TOL x (rtol, atol): where RK45's step is set by stability its local error
 * lies far below the tolerance, while ROS34PW2's steps at the same tolerance, 10-15x longer, let
 * the error grow along the slowly unstable stalled glide of designs near the stall boundary (the GA
 * optimum: touchdown speed 5 % off at rtol 1e-5, and at rtol 1e-4 the GA finds designs whose stall
 * exit is numerical); at rtol / 10 random designs are as accurate as with RK45 but near-boundary
 * ones 3x less (worst case), at rtol / 100 both sets are as close to the rtol 1e-10 reference as
 * RK45's at rtol (median, 99th percentile and worst of 200 designs each, rtol 1e-4 and 1e-5), and
 * the GA study finds RK45's optimum: rtol keeps its meaning, only the cost falls. */
#define AR_STIFF_TOL 0.01
#define AR_STIFF_ENTER 2.5
#define AR_STIFF_STEPS 3
#define AR_STIFF_LEAVE 1.5
#define AR_STIFF_MIN_STEPS 4
static void switch_method(Solver *S) { /* after each accepted step */
    double hr = fabs(S->last.h) * S->rho; /* RK45's step taken */
    if (!S->stiff) {
        S->n_hint = hr > AR_STIFF_ENTER ? S->n_hint + 1 : 0;
        if (S->n_hint >= AR_STIFF_STEPS) { S->stiff = 1; S->n_hint = 0; S->n_accepted = 0; }
    } else if (S->n_accepted >= AR_STIFF_MIN_STEPS) { /* judged on the step proposed next */
        S->n_hint = S->h_abs * S->rho < AR_STIFF_LEAVE ? S->n_hint + 1 : 0;
        if (S->n_hint >= 2) { /* back to RK45, from a step inside its stability region */
            S->stiff = 0;
            S->n_hint = 0;
            if (S->rho > 0. && S->h_abs * S->rho > AR_STIFF_LEAVE) S->h_abs = AR_STIFF_LEAVE / S->rho;
        }
    }
}

/* Integrate one segment from (S->t, S->y) to t_bound with the terminal events h = 0 and, if
 * flare_level is finite, h = flare_level (both crossed downwards, solve_ivp's event logic).
 * Returns 0 at t_bound, 1 touchdown, 2 flare, -1 failure. */
int ard_segment(Model *m, Solver *S, double t_bound, double flare_level, Steps *store, ArDescentResult *out,
                   int track_decel) {
    const double rtol = m->s->rtol, atol = m->s->atol, tol = 4 * DBL_EPSILON;
    double g_td = S->y[0], g_fl = S->y[0] - flare_level;
    int with_flare = isfinite(flare_level);
    ard_rates(m, S->y, S->f);
    if (m->failed) return -1;
    S->h_abs = initial_step(m, S->y, S->f, t_bound - S->t, rtol, atol, S->method == AR_METHOD_ROS34PW2 ? 2 : 4);
    S->n_accepted = 0;
    S->stiff = 0;
    S->n_hint = 0;
    while (S->t < t_bound) {
        double a_v0 = -S->f[1], gn_td, gn_fl, t_td = INFINITY, t_fl = INFINITY, te;
        if (out->n_steps >= (m->s->max_steps > 0 ? m->s->max_steps : AR_MAX_STEPS)) {
            ard_fail(out, AR_ENUMERIC, "the step budget was used up at t = %.3f s", S->t);
            return -1;
        }
        int use_ros = S->method == AR_METHOD_ROS34PW2 || S->stiff;
        double tf = S->stiff ? AR_STIFF_TOL : 1.; /* AR_METHOD_AUTO's ROS34PW2 steps: rtol / 100 */
        if (!(use_ros ? ros_step(m, S, t_bound, rtol * tf, atol * tf, &out->n_rejected)
                      : rk_step(m, S, t_bound, rtol, atol, &out->n_rejected))) {
            ard_fail(out, AR_ENUMERIC, m->failed ? "the rates failed (non-finite) at t = %.3f s"
                                             : "step size underflow at t = %.3f s", S->t);
            return -1;
        }
        ++out->n_steps;
        if (use_ros) ++out->n_steps_stiff;
        if (S->method == AR_METHOD_AUTO) switch_method(S);
        if (track_decel && a_v0 > out->max_decel_steps) out->max_decel_steps = a_v0;
        gn_td = S->y[0];
        gn_fl = S->y[0] - flare_level;
        if (g_td >= 0 && gn_td <= 0) t_td = brentq_height(&S->last, 0., S->last.t_old, S->t, tol, tol);
        if (with_flare && g_fl >= 0 && gn_fl <= 0)
            t_fl = brentq_height(&S->last, flare_level, S->last.t_old, S->t, tol, tol);
        if (isfinite(t_td) || isfinite(t_fl)) { /* the first terminal event ends the segment */
            te = t_td <= t_fl ? t_td : t_fl;
            ard_dense(&S->last, te, S->y);
            S->t = te;
            if (store && !ard_push_step(store, &S->last, S->t)) { ard_fail(out, AR_ENUMERIC, "out of memory at t = %.3f s", te); return -1; }
            return t_td <= t_fl ? 1 : 2;
        }
        if (store && !ard_push_step(store, &S->last, S->t)) { ard_fail(out, AR_ENUMERIC, "out of memory at t = %.3f s", S->t); return -1; }
        g_td = gn_td;
        g_fl = gn_fl;
    }
    return 0;
}

/* one row of DescentModel.outputs at (t, y) */
