/* autorotation native kernel: the model-independent numerical methods of the glue (see ar_model.h):
 * numpy's pairwise summation, scipy's Chandrupatla root finder and brentq, the secant warm start
 * of the momentum inflow's root, and the LU factorisation of the Rosenbrock steps.  No physics here. */
#include "ar_model.h"

#include <float.h>
#include <math.h>

/* --------------------------------------------------------------------------------- summation */
/* numpy/core/src/umath/loops_utils.h.src: pairwise_sum with PW_BLOCKSIZE 128, 8 accumulators */
double ar_pairwise_sum(const double *a, int n) {
    if (n < 8) {
        double res = 0.;
        int i;
        for (i = 0; i < n; ++i) res += a[i];
        return res;
    } else if (n <= 128) {
        double r[8], res;
        int i;
        for (i = 0; i < 8; ++i) r[i] = a[i];
        for (i = 8; i < n - (n % 8); i += 8) {
            r[0] += a[i + 0]; r[1] += a[i + 1]; r[2] += a[i + 2]; r[3] += a[i + 3];
            r[4] += a[i + 4]; r[5] += a[i + 5]; r[6] += a[i + 6]; r[7] += a[i + 7];
        }
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) res += a[i];
        return res;
    } else {
        int n2 = n / 2;
        n2 -= n2 % 8;
        return ar_pairwise_sum(a, n2) + ar_pairwise_sum(a + n2, n - n2);
    }
}

/* ------------------------------------------------------------------------------ root finding */
static double sign(double x) { return (x > 0) - (x < 0); }

/* scipy.optimize._chandrupatla._chandrupatla for one element, same steps and tolerances (see ar_model.h) */
double ar_chandrupatla(double (*f)(void *ctx, double x), void *ctx, const int *failed, double x1, double f1,
                       double x2, double f2, int *status) {
    double x3 = 0., f3 = 0., t = 0.5, xmin, fmin, dx, tol;
    int nit = 0;
    for (;;) {
        /* check_termination */
        if (fabs(f1) < fabs(f2)) { xmin = x1; fmin = f1; } else { xmin = x2; fmin = f2; }
        if (fabs(fmin) <= DBL_MIN) { *status = AR_OK; return xmin; }
        if (sign(f1) == sign(f2)) { *status = AR_ENUMERIC; return NAN; }
        if (!isfinite(x1) || !isfinite(x2) || (isnan(f1) && isnan(f2))) { *status = AR_ENUMERIC; return NAN; }
        dx = fabs(x2 - x1);
        tol = fabs(xmin) * AR_MOMENTUM_XRTOL + AR_MOMENTUM_XATOL;
        if (dx < tol) { *status = AR_OK; return xmin; }
        if (nit >= AR_MOMENTUM_MAX_ITER) { *status = AR_OK; return xmin; } /* scipy returns xmin too */
        if (nit > 0) { /* post_termination_check: inverse quadratic step if safe, else bisection */
            double xi1 = (x1 - x2) / (x3 - x2), phi1 = (f1 - f2) / (f3 - f2), alpha = (x3 - x1) / (x2 - x1);
            double tl = 0.5 * tol / dx;
            t = 0.5;
            if ((1 - sqrt(1 - xi1)) < phi1 && phi1 < sqrt(xi1))
                t = f1 / (f1 - f2) * f3 / (f3 - f2) - alpha * f1 / (f3 - f1) * f2 / (f2 - f3);
            t = t < tl ? tl : (t > 1 - tl ? 1 - tl : t);
        }
        { /* pre_func_eval, func, post_func_eval */
            double x = x1 + t * (x2 - x1), fx = f(ctx, x);
            if (*failed) { *status = AR_ENUMERIC; return NAN; }
            x3 = x2; f3 = f2;
            if (sign(fx) == sign(f1)) { x3 = x1; f3 = f1; } else { x2 = x1; f2 = f1; }
            x1 = x; f1 = fx;
        }
        ++nit;
    }
}

/* The warm start of the momentum inflow: a secant iteration from the previous root (g->v_i, with the
 * residual's slope there, g->slope) to the same termination as the bracketed solve (a step below
 * |x| AR_MOMENTUM_XRTOL + AR_MOMENTUM_XATOL; the last evaluated iterate is returned, its error is
 * below that step at superlinear convergence), at most AR_WARM_MAX_ITER residuals; 0 if it does not
 * converge, is not finite or leaves v_i >= 0 (one-sided momentum residual; the caller then solves
 * from the cold bracket). */
#define AR_WARM_MAX_ITER 8
int ar_secant(double (*f)(void *ctx, double x), void *ctx, const int *failed, int allow_negative,
              ArInflowGuess *g, double *root) {
    double x0 = g->v_i, f0, x1, f1, x2, slope = g->slope;
    int k;
    if (!isfinite(x0) || (x0 < 0. && !allow_negative)) return 0; /* v_i < 0 only with the general curve */
    f0 = f(ctx, x0);
    if (*failed || !isfinite(f0)) return 0;
    if (f0 == 0.) { *root = x0; return 1; }
    if (!(slope > 0.1 && slope < 1e3)) slope = 1.0; /* r'(v_i) = 1 + (dv_i/dT)(-dT/dU_P): ~1..3 */
    x1 = x0 - f0 / slope;
    for (k = 0; k < AR_WARM_MAX_ITER; ++k) {
        if (!isfinite(x1) || (x1 < 0. && !allow_negative)) return 0;
        f1 = f(ctx, x1);
        if (*failed || !isfinite(f1)) return 0;
        if (f1 == 0.) { *root = x1; return 1; }
        if (f1 == f0) return 0;
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        g->slope = (f1 - f0) / (x1 - x0);
        if (fabs(x2 - x1) < fabs(x1) * AR_MOMENTUM_XRTOL + AR_MOMENTUM_XATOL) { *root = x1; return 1; }
        x0 = x1; f0 = f1; x1 = x2;
    }
    return 0;
}

/* scipy.optimize.brentq (scipy/optimize/Zeros/brentq.c): a root of f on [xa, xb] with
 * f(xa) f(xb) <= 0, to xtol + rtol |x|, at most 100 iterations (the same steps as scipy) */
double ar_brentq(double (*f)(void *ctx, double x), void *ctx, double xa, double xb, double xtol, double rtol) {
    double xpre = xa, xcur = xb, xblk = 0., fpre, fcur, fblk = 0., spre = 0., scur = 0., sbis, delta, stry, dpre, dblk;
    int i;
    fpre = f(ctx, xpre);
    fcur = f(ctx, xcur);
    if (fpre == 0.) return xpre;
    if (fcur == 0.) return xcur;
    for (i = 0; i < 100; ++i) {
        if (fpre != 0. && fcur != 0. && (signbit(fpre) != signbit(fcur))) {
            xblk = xpre; fblk = fpre; spre = scur = xcur - xpre;
        }
        if (fabs(fblk) < fabs(fcur)) {
            xpre = xcur; xcur = xblk; xblk = xpre;
            fpre = fcur; fcur = fblk; fblk = fpre;
        }
        delta = (xtol + rtol * fabs(xcur)) / 2;
        sbis = (xblk - xcur) / 2;
        if (fcur == 0. || fabs(sbis) < delta) return xcur;
        if (fabs(spre) > delta && fabs(fcur) < fabs(fpre)) {
            if (xpre == xblk) stry = -fcur * (xcur - xpre) / (fcur - fpre); /* interpolate */
            else { /* extrapolate */
                dpre = (fpre - fcur) / (xpre - xcur);
                dblk = (fblk - fcur) / (xblk - xcur);
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre));
            }
            if (2 * fabs(stry) < fmin(fabs(spre), 3 * fabs(sbis) - delta)) { spre = scur; scur = stry; }
            else { spre = sbis; scur = sbis; }
        } else {
            spre = sbis; scur = sbis;
        }
        xpre = xcur; fpre = fcur;
        if (fabs(scur) > delta) xcur += scur;
        else xcur += (sbis > 0 ? delta : -delta);
        fcur = f(ctx, xcur);
    }
    return xcur;
}

/* ------------------------------------------------------------------------------ LU (pivoted) */
int ar_lu(int n, double *a, int lda, int *piv) {
    int i, j, k;
    for (k = 0; k < n; ++k) {
        int p = k;
        for (i = k + 1; i < n; ++i) if (fabs(a[i * lda + k]) > fabs(a[p * lda + k])) p = i;
        piv[k] = p;
        if (a[p * lda + k] == 0.) return 0;
        if (p != k)
            for (j = 0; j < n; ++j) { double tmp = a[k * lda + j]; a[k * lda + j] = a[p * lda + j]; a[p * lda + j] = tmp; }
        for (i = k + 1; i < n; ++i) {
            a[i * lda + k] /= a[k * lda + k];
            for (j = k + 1; j < n; ++j) a[i * lda + j] -= a[i * lda + k] * a[k * lda + j];
        }
    }
    return 1;
}

void ar_lu_solve(int n, const double *a, int lda, const int *piv, double *b) {
    int i, j;
    for (i = 0; i < n; ++i) { /* forward: L (unit diagonal) with the row swaps */
        if (piv[i] != i) { double tmp = b[i]; b[i] = b[piv[i]]; b[piv[i]] = tmp; }
        for (j = 0; j < i; ++j) b[i] -= a[i * lda + j] * b[j];
    }
    for (i = n - 1; i >= 0; --i) {
        for (j = i + 1; j < n; ++j) b[i] -= a[i * lda + j] * b[j];
        b[i] /= a[i * lda + i];
    }
}
