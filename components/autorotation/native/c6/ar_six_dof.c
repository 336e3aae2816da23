/* autorotation native kernel: the six-degree-of-freedom descent, see ar_six_dof.h */
#include "ar_six_dof.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ar_rk45.h"
#include "ar_six_dof_generated.h"
#include "ar_six_dof_ros.h"

#define EPS 2.220446049250313e-16
#define DEG_PER_RAD 57.29577951308232   /* 180 / pi, numpy.degrees */
#define N_STAGES 6
#define RK_ORDER 4   /* the error estimator's order (scipy's RK45.error_estimator_order) */
#define INFLOW_TOL 1e-13
#define INFLOW_MAX_ITER 60
/* ROS34PW2 for the flap dynamics (ar_six_dof_ros.c): the W matrix is the forward-difference Jacobian
 * in all 20 columns, re-evaluated every ROS_JACOBIAN_STEPS accepted steps (and after a rejection with
 * an older one).  Measured on the default design's still-air descent at rtol 1e-6 (rate
 * evaluations, steps): RK45 23,224 / 3,132; ROS34PW2 with the 6 flap columns only, every step
 * 18,596 / 1,787 (the stiff modes couple the flap to the body rates and the rotor speed); all 20
 * columns every step 6,382 / 305; every 10 steps 2,995 / 317, every 30 2,751 / 324. */
#define ROS_JACOBIAN_STEPS 10

typedef int (*SdxFn)(const double **arg, double **res, long long int *iw, double *w, int mem);

struct ArSixDof {
    ArTables tables;
    ArWork work;                       /* the kernel's (atmosphere, wind) */
    const double *arg[SDX_SZ_ARG];
    double *res[SDX_SZ_RES];
    long long int iw[SDX_SZ_IW + 1];
    double *w;                         /* SDX_SZ_W doubles */
    const double *p, *x, *tw, *polar;
    double p_run[SDX_N_PARAMS];        /* p with the flare's theta once flared */
    ArSixDofConfig cfg;
    long n_rhs, n_residuals;
    int failed;
};

ArSixDof *ar_six_dof_new(const char *dir, char *err, size_t n_err) {
    ArSixDof *c = (ArSixDof *)calloc(1, sizeof(ArSixDof));
    if (!c) return NULL;
    if (ar_tables_load(&c->tables, dir, 0, 1, err, n_err) != AR_OK) { free(c); return NULL; }
    if (ar_work_init(&c->work) != AR_OK) { ar_tables_free(&c->tables); free(c); return NULL; }
    c->w = (double *)malloc((SDX_SZ_W + 1) * sizeof(double));
    if (!c->w) { ar_six_dof_free(c); if (err && n_err) snprintf(err, n_err, "out of memory"); return NULL; }
    return c;
}

void ar_six_dof_free(ArSixDof *c) {
    if (!c) return;
    ar_work_free(&c->work);
    ar_tables_free(&c->tables);
    free(c->w);
    free(c);
}

void ar_six_dof_set_model(ArSixDof *c, const double *p, const double *x, const double *tw, const double *polar,
                          const ArSixDofConfig *cfg) {
    c->p = p; c->x = x; c->tw = tw; c->polar = polar;
    memcpy(c->p_run, p, sizeof c->p_run);
    if (cfg) c->cfg = *cfg;
}

/* one generated call: the 7 standard inputs (s, v_i, env, p, x, tw, polar), up to 2 outputs */
static int call7(ArSixDof *c, SdxFn f, const double *s, double v_i, const double *env, double *o0, double *o1) {
    c->arg[0] = s; c->arg[1] = &v_i; c->arg[2] = env; c->arg[3] = c->p_run; c->arg[4] = c->x;
    c->arg[5] = c->tw; c->arg[6] = c->polar;
    c->res[0] = o0; c->res[1] = o1;
    return f(c->arg, c->res, c->iw, c->w, 0);
}

static SdxFn residual_fn(int kind) {
    return kind == SDX_RIGID ? sdx_rigid_residual : kind == SDX_QS ? sdx_qs_residual : sdx_dyn_residual;
}

static SdxFn rates_fn(int kind) {
    return kind == SDX_RIGID ? sdx_rigid_rates : kind == SDX_QS ? sdx_qs_rates : sdx_dyn_rates;
}

/* (base, hub, mid-stage height, tilt rad) of the generated sdx_geometry */
static void geometry(ArSixDof *c, const double *s, double *g) {
    c->arg[0] = s; c->arg[1] = c->p_run;
    c->res[0] = g;
    sdx_geometry(c->arg, c->res, c->iw, c->w, 0);
}

/* SixDofModel.environment: rho, mu, g at the base's height (>= 0), the wind at the hub and mid-stage */
static int environment(ArSixDof *c, const double *s, double *env) {
    double g[4];
    ArAtmosphereOut a;
    const ArSixDofConfig *k = &c->cfg;
    geometry(c, s, g);
    if (ar_atmosphere_unchecked(&c->tables, &c->work, k->atmosphere, fmax(g[0], 0.0), &a) != AR_OK) return AR_ENUMERIC;
    if (ar_atmosphere_offset_day(&c->work, k->temperature_offset, &a) != AR_OK) return AR_ENUMERIC;
    env[0] = a.rho; env[1] = a.mu; env[2] = a.g;
    env[3] = env[4] = env[5] = env[6] = 0.0;
    if (k->wind_kind != AR_WIND_KIND_NONE) {
        if (ar_wind(&c->work, k->wind_kind, k->wind_p, k->wind_n, k->wind_table, fmax(g[1], 0.0), env + 3, env + 4)
                != AR_OK
            || ar_wind(&c->work, k->wind_kind, k->wind_p, k->wind_n, k->wind_table, fmax(g[2], 0.0), env + 5,
                       env + 6) != AR_OK)
            return AR_ENUMERIC;
    }
    return AR_OK;
}

static double residual(ArSixDof *c, int kind, const double *s, double v_i, const double *env) {
    double r;
    ++c->n_residuals;
    if (call7(c, residual_fn(kind), s, v_i, env, &r, NULL)) c->failed = 1;
    return r;
}

/* SixDofModel.solve_inflow: a direct step from the axial value, then the secant method */
static double solve_inflow(ArSixDof *c, int kind, const double *s, const double *env) {
    double v0, v1, r0, r1;
    int i;
    c->arg[0] = s; c->arg[1] = env; c->arg[2] = c->p_run;
    c->res[0] = &v0;
    sdx_guess(c->arg, c->res, c->iw, c->w, 0);
    r0 = residual(c, kind, s, v0, env);
    v1 = v0 - r0;
    for (i = 0; i < INFLOW_MAX_ITER; ++i) {
        if (fabs(v1 - v0) <= INFLOW_TOL * fmax(1.0, fabs(v1))) return v1;
        r1 = residual(c, kind, s, v1, env);
        if (r1 == r0) return v1;
        {
            double v2 = v1 - r1 * (v1 - v0) / (r1 - r0);
            v0 = v1; v1 = v2; r0 = r1;
        }
    }
    return v1;
}

int ar_six_dof_rates(ArSixDof *c, int kind, const double *s, double *xdot, double *v_i, double *env) {
    double e[SDX_N_ENV], r, vi;
    int n = kind == SDX_DYN ? 20 : 14, i;
    ++c->n_rhs;
    if (environment(c, s, e) != AR_OK) { c->failed = 1; return AR_ENUMERIC; }
    vi = solve_inflow(c, kind, s, e);
    if (call7(c, rates_fn(kind), s, vi, e, xdot, &r)) c->failed = 1;
    if (v_i) *v_i = vi;
    if (env) memcpy(env, e, sizeof e);
    for (i = 0; i < n; ++i) if (!isfinite(xdot[i])) { c->failed = 1; return AR_ENUMERIC; }
    return AR_OK;
}

int ar_six_dof_outputs(ArSixDof *c, int kind, const double *s, double *out) {
    double e[SDX_N_ENV], vi;
    SdxFn f = kind == SDX_RIGID ? sdx_rigid_outputs : kind == SDX_QS ? sdx_qs_outputs : sdx_dyn_outputs;
    if (environment(c, s, e) != AR_OK) return AR_ENUMERIC;
    vi = solve_inflow(c, kind, s, e);
    return call7(c, f, s, vi, e, out, NULL) ? AR_ENUMERIC : AR_OK;
}

/* ------------------------------------------------------------------ Dormand-Prince 5(4), scipy's RK45 */
typedef struct {
    ArSixDof *c;
    int kind, n;
    double t_old, h, y_old[SDX_MAX_STATES], Q[SDX_MAX_STATES][4];
    int event;   /* the event Brent's method is locating */
} Stepper;

static double rms_norm(const double *v, int n) {
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) s += v[i] * v[i];
    return sqrt(s / n);
}

static void dense(const Stepper *st, double t, double *y) {
    double x = (t - st->t_old) / st->h, p[4];
    int i;
    p[0] = x; p[1] = x * x; p[2] = p[1] * x; p[3] = p[2] * x;
    for (i = 0; i < st->n; ++i)
        y[i] = st->y_old[i] + st->h * (st->Q[i][0] * p[0] + st->Q[i][1] * p[1] + st->Q[i][2] * p[2]
                                       + st->Q[i][3] * p[3]);
}

#define N_EVENTS 5   /* ground, tilt, stopped, spun up, flare (six_dof_descent.py's) */
static const int EVENT_DIRECTION[N_EVENTS] = {-1, 1, -1, 1, -1};
static const int EVENT_END[N_EVENTS] = {SDX_END_GROUND, SDX_END_TILT, SDX_END_STOPPED, SDX_END_SPUN_UP,
                                        SDX_END_FLARE};

static double event_value(ArSixDof *c, int e, const double *y) {
    double g[4];
    switch (e) {
    case 0: geometry(c, y, g); return g[0];
    case 1: geometry(c, y, g); return g[3] * DEG_PER_RAD - c->cfg.max_tilt_deg;
    case 2: return y[13] + 1e-9;
    case 3: return c->cfg.spin_up_ratio * y[13] * c->p_run[SDX_P_RADIUS] + y[5];
    default: geometry(c, y, g); return g[0] - c->cfg.h_flare;
    }
}

static double event_at(void *ctx, double t) {
    Stepper *st = (Stepper *)ctx;
    double y[SDX_MAX_STATES];
    dense(st, t, y);
    return event_value(st->c, st->event, y);
}

/* the rates for ar_ros_step: 1 (the failure cleared, a rejected step there) if not finite */
static int ros_rates(void *ctx, const double *y, double *f) {
    Stepper *st = (Stepper *)ctx;
    if (ar_six_dof_rates(st->c, st->kind, y, f, NULL, NULL) == AR_OK) return 0;
    st->c->failed = 0;
    return 1;
}

static int push_step(ArSixDofResult *r, long *cap, const Stepper *st) {
    double *row;
    int i, j;
    if (r->n_steps >= *cap) {
        long nc = *cap ? 2 * *cap : 1024;
        double *nb = (double *)realloc(r->steps, (size_t)nc * SDX_STEP_WIDTH * sizeof(double));
        if (!nb) return AR_ENUMERIC;
        r->steps = nb; *cap = nc;
    }
    row = r->steps + r->n_steps * SDX_STEP_WIDTH;
    memset(row, 0, SDX_STEP_WIDTH * sizeof(double));
    row[0] = st->t_old; row[1] = st->h;
    for (i = 0; i < st->n; ++i) {
        row[2 + i] = st->y_old[i];
        for (j = 0; j < 4; ++j) row[2 + SDX_MAX_STATES + 4 * i + j] = st->Q[i][j];
    }
    ++r->n_steps;
    return AR_OK;
}

/* one segment from (t, y) with flap kind until an active event (active[e]) or t_max: scipy's RK45
 * (initial step, step control, dense output), with flap dynamics the Rosenbrock-W ROS34PW2
 * (ar_six_dof_ros.c: the flap modes make the explicit steps ~1/Omega), with solve_ivp's event
 * location (Brent, 4 eps) */
static int segment(ArSixDof *c, int kind, double *t_io, double *y, const int *active, ArSixDofResult *r,
                   long *cap, long *n_total, int *end) {
    const ArSixDofConfig *k = &c->cfg;
    int n = kind == SDX_DYN ? 20 : 14, i, j, s, e;
    double t = *t_io, f[SDX_MAX_STATES], K[N_STAGES + 1][SDX_MAX_STATES], yn[SDX_MAX_STATES], tmp[SDX_MAX_STATES];
    double ge[N_EVENTS], gn[N_EVENTS], h_abs, scale[SDX_MAX_STATES];
    int all[SDX_MAX_STATES];   /* the error norm's states: all */
    Stepper st;
    SdxRos ros;
    st.c = c; st.kind = kind; st.n = n;
    if (ar_six_dof_rates(c, kind, y, f, NULL, NULL) != AR_OK) { *end = SDX_END_FAILED; return AR_OK; }
    for (e = 0; e < N_EVENTS; ++e) if (active[e]) ge[e] = event_value(c, e, y);
    {   /* scipy.integrate._ivp.common.select_initial_step */
        double d0, d1, d2, h0, h1, f1[SDX_MAX_STATES];
        for (i = 0; i < n; ++i) scale[i] = k->atol + fabs(y[i]) * k->rtol;
        for (i = 0; i < n; ++i) tmp[i] = y[i] / scale[i];
        d0 = rms_norm(tmp, n);
        for (i = 0; i < n; ++i) tmp[i] = f[i] / scale[i];
        d1 = rms_norm(tmp, n);
        h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        h0 = fmin(h0, k->t_max - t);
        for (i = 0; i < n; ++i) yn[i] = y[i] + h0 * f[i];
        if (ar_six_dof_rates(c, kind, yn, f1, NULL, NULL) != AR_OK) { *end = SDX_END_FAILED; return AR_OK; }
        for (i = 0; i < n; ++i) tmp[i] = (f1[i] - f[i]) / scale[i];
        d2 = rms_norm(tmp, n) / h0;
        h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / fmax(d1, d2), 1.0 / (RK_ORDER + 1));
        h_abs = fmin(100 * h0, h1);
    }
    memset(&ros, 0, sizeof ros);
    for (i = 0; i < n; ++i) all[i] = i;
    ros.step.n = n; ros.step.norm_idx = all; ros.step.n_norm = n; ros.step.rates = ros_rates; ros.step.ctx = &st;
    ros.step.rtol = k->rtol; ros.step.atol = k->atol; ros.step.h_abs = h_abs; ros.step.n_rejected = &r->n_rejected;
    ros.step.n_tried = n_total; ros.step.max_tried = k->max_steps;
    ros.first = 0; ros.jac_steps = ROS_JACOBIAN_STEPS; ros.jac_age = ROS_JACOBIAN_STEPS;
    for (;;) {
        int accepted = 0, rejected = 0;
        double h = 0.0, t_new = t, err_norm;
        if (t >= k->t_max) { *end = SDX_END_T_MAX; break; }
        if (kind == SDX_DYN) {   /* the flap dynamics: ROS34PW2, its own dense output */
            if (!sdx_ros_step(&ros, t, k->t_max, y, f, yn, K[N_STAGES], &t_new, &h, st.Q)) {
                *end = SDX_END_FAILED;
                goto done;
            }
            st.t_old = t; st.h = h;
            memcpy(st.y_old, y, n * sizeof(double));
            accepted = 1;
        }
        while (!accepted) {
            double min_step = 10.0 * fabs(nextafter(t, INFINITY) - t);
            if (k->max_steps > 0 && *n_total >= k->max_steps) { *end = SDX_END_FAILED; goto done; }
            ++*n_total;
            if (h_abs < min_step) { *end = SDX_END_FAILED; goto done; }
            h = h_abs;
            t_new = t + h;
            if (t_new > k->t_max) t_new = k->t_max;
            h = t_new - t;
            h_abs = fabs(h);
            for (i = 0; i < n; ++i) K[0][i] = f[i];
            for (s = 1; s < N_STAGES; ++s) {
                for (i = 0; i < n; ++i) {
                    double dy = 0.0;
                    for (j = 0; j < s; ++j) dy += K[j][i] * AR_RK_A[s][j];
                    tmp[i] = y[i] + h * dy;
                }
                if (ar_six_dof_rates(c, kind, tmp, K[s], NULL, NULL) != AR_OK) break;
            }
            if (s == N_STAGES) {
                for (i = 0; i < n; ++i) {
                    double dy = 0.0;
                    for (j = 0; j < N_STAGES; ++j) dy += K[j][i] * AR_RK_B[j];
                    yn[i] = y[i] + h * dy;
                }
                if (ar_six_dof_rates(c, kind, yn, K[N_STAGES], NULL, NULL) != AR_OK) s = -1;
            }
            if (s != N_STAGES) {   /* a non-finite rate: retry shorter, as a rejected step */
                c->failed = 0;
                h_abs *= AR_RK_MIN_FACTOR;
                rejected = 1;
                ++r->n_rejected;
                continue;
            }
            for (i = 0; i < n; ++i) {
                double ev = 0.0;
                for (j = 0; j <= N_STAGES; ++j) ev += K[j][i] * AR_RK_E[j];
                tmp[i] = ev * h / (k->atol + fmax(fabs(y[i]), fabs(yn[i])) * k->rtol);
            }
            err_norm = rms_norm(tmp, n);
            if (err_norm < 1.0) {
                double factor = err_norm == 0.0 ? AR_RK_MAX_FACTOR
                                                : fmin(AR_RK_MAX_FACTOR, AR_RK_SAFETY * pow(err_norm, -1.0 / (RK_ORDER + 1)));
                if (rejected) factor = fmin(1.0, factor);
                h_abs *= factor;
                accepted = 1;
            } else {
                h_abs *= fmax(AR_RK_MIN_FACTOR, AR_RK_SAFETY * pow(err_norm, -1.0 / (RK_ORDER + 1)));
                rejected = 1;
                ++r->n_rejected;
            }
        }
        /* dense output of the RK45 step: Q = K^T P */
        for (i = 0; kind != SDX_DYN && i < n; ++i) {
            st.y_old[i] = y[i];
            for (j = 0; j < 4; ++j) {
                double q = 0.0;
                for (s = 0; s <= N_STAGES; ++s) q += K[s][i] * AR_RK_P[s][j];
                st.Q[i][j] = q;
            }
        }
        if (kind != SDX_DYN) { st.t_old = t; st.h = h; }
        if (push_step(r, cap, &st) != AR_OK) return AR_ENUMERIC;
        {   /* events: solve_ivp's find_active_events, the earliest root */
            double t_hit = INFINITY;
            int hit = -1;
            for (e = 0; e < N_EVENTS; ++e) {
                int up, down;
                if (!active[e]) continue;
                gn[e] = event_value(c, e, yn);
                up = ge[e] <= 0.0 && gn[e] >= 0.0;
                down = ge[e] >= 0.0 && gn[e] <= 0.0;
                if ((EVENT_DIRECTION[e] > 0 && up) || (EVENT_DIRECTION[e] < 0 && down)) {
                    double root;
                    st.event = e;
                    root = ar_brentq(event_at, &st, t, t_new, 4 * EPS, 4 * EPS);
                    if (root < t_hit) { t_hit = root; hit = e; }
                }
                ge[e] = gn[e];
            }
            if (hit >= 0) {
                dense(&st, t_hit, y);
                t = t_hit;
                *end = EVENT_END[hit];
                break;
            }
        }
        t = t_new;
        for (i = 0; i < n; ++i) { y[i] = yn[i]; f[i] = K[N_STAGES][i]; }
        for (i = 0; i < n; ++i) if (!isfinite(y[i])) { *end = SDX_END_FAILED; goto done; }
    }
done:
    *t_io = t;
    return AR_OK;
}

static int push_segment(ArSixDofResult *r, int kind, double theta, double t0, double t1, long step0, int n, int end) {
    double *nb = (double *)realloc(r->segments, (size_t)(r->n_segments + 1) * SDX_SEG_WIDTH * sizeof(double));
    double *row;
    if (!nb) return AR_ENUMERIC;
    r->segments = nb;
    row = nb + r->n_segments * SDX_SEG_WIDTH;
    row[0] = kind; row[1] = theta; row[2] = t0; row[3] = t1; row[4] = (double)step0;
    row[5] = (double)(r->n_steps - step0); row[6] = n; row[7] = end;
    ++r->n_segments;
    return AR_OK;
}

/* with_flap_states: the quasi-steady harmonics at the 14-state, zero rates */
static int with_flap_states(ArSixDof *c, double *y) {
    double out[SDX_N_OUTPUTS];
    if (ar_six_dof_outputs(c, SDX_QS, y, out) != AR_OK) return AR_ENUMERIC;
    y[14] = out[0]; y[15] = out[1]; y[16] = out[2];
    y[17] = y[18] = y[19] = 0.0;
    return AR_OK;
}

int ar_six_dof_descent(ArSixDof *c, const double *s0, double t0, ArSixDofResult *r) {
    double y[SDX_MAX_STATES], t = t0;
    int kind = SDX_RIGID, flared = 0, active[N_EVENTS], e, end = SDX_END_FAILED;
    long cap = 0, n_total = 0;
    memset(r, 0, sizeof *r);
    r->spin_up_time = r->flare_time = NAN;
    memcpy(c->p_run, c->p, sizeof c->p_run);
    c->n_rhs = c->n_residuals = 0;
    c->failed = 0;
    memset(y, 0, sizeof y);
    memcpy(y, s0, 14 * sizeof(double));
    if (event_value(c, 3, y) >= 0.0) {   /* already spun up */
        kind = c->cfg.flap;
        r->spin_up_time = t;
        if (kind == SDX_DYN && with_flap_states(c, y) != AR_OK) goto failed;
    }
    for (;;) {
        long step0 = r->n_steps;
        double ts = t;
        int n = kind == SDX_DYN ? 20 : 14;
        active[0] = active[1] = active[2] = 1;
        active[3] = kind == SDX_RIGID;
        active[4] = c->cfg.flare && !flared && event_value(c, 4, y) > 0.0;
        if (segment(c, kind, &t, y, active, r, &cap, &n_total, &end) != AR_OK) goto failed;
        if (push_segment(r, kind, c->p_run[SDX_P_THETA], ts, t, step0, n, end) != AR_OK) goto failed;
        if (end == SDX_END_SPUN_UP) {
            kind = c->cfg.flap;
            r->spin_up_time = t;
            if (kind == SDX_DYN && with_flap_states(c, y) != AR_OK) goto failed;
        } else if (end == SDX_END_FLARE) {
            flared = 1;
            r->flare_time = t;
            c->p_run[SDX_P_THETA] = c->cfg.theta_flare;
        } else {
            break;
        }
    }
    (void)e;
    r->end = end;
    r->t_end = t;
    memcpy(r->y_end, y, sizeof y);
    r->n_rhs = c->n_rhs;
    r->n_residuals = c->n_residuals;
    r->status = AR_OK;
    if (end == SDX_END_FAILED) snprintf(r->message, sizeof r->message, "a non-finite rate or the step size underflowed");
    return AR_OK;
failed:
    r->status = AR_ENUMERIC;
    snprintf(r->message, sizeof r->message, "out of memory or a non-finite flap state");
    return AR_ENUMERIC;
}

void ar_six_dof_result_free(ArSixDofResult *r) {
    if (!r) return;
    free(r->segments);
    free(r->steps);
    r->segments = NULL;
    r->steps = NULL;
}
