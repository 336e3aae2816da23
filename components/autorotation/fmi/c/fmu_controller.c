/* controller.fmu: the closed-loop flare controller (model of the shared FMI layer, fmu_core.h).
 *
 * Every 1/rate_hz s (a "period", counted from the start time) one call of the casadi-generated
 * ctrl_<law>_tick (autorotation/control/closed_loop/loop_codegen.py): the sensors, the Kalman
 * update, the law's command, the servo step and the Kalman prediction, written once in Python
 * against xp (sensors.py, estimator.py, controllers.py, actuator.py) -- no formula of the loop here.
 * This file holds what is not the model:
 *   - the random numbers, counter-based: the draw for (seed, period k, channel c) is the SplitMix64
 *     finaliser (Steele, Lea & Flood, OOPSLA 2014) of the three, a uniform in (0, 1) from its top
 *     53 bits, a unit normal by Box-Muller from two such draws; the same seed gives the same
 *     numbers whatever the communication step, and a rollback (fmi2SetFMUstate) replays them;
 *   - the altimeter's sample clock (a reading when floor(t / T_alt) changes, t = k dt, as
 *     simulate.py) and its latency (the heights of past periods, interpolated linearly: hist);
 *   - the accelerometer input a_v (and g) is the one of the previous communication point that a
 *     period started at (one period late): the outputs then depend on h, v, omega only, which are
 *     states of body.fmu and rotor.fmu, so the loop controller -> rotor -> body -> controller has
 *     no algebraic loop (a_v depends on the thrust, the thrust on theta);
 *   - the checks: a bad parameter is fmi2Error at exitInitializationMode naming it, a non-finite
 *     input or output a discarded step naming it.
 * Outputs at a communication point where a period starts are that period's (evaluated with the
 * current inputs, committed by the next doStep); elsewhere those of the last period.  theta is the
 * servo's mean position over the period (the servo ramps from its position at the period's start
 * to theta_servo, which is what the in-process plant sees; a rotor holding theta over the
 * communication step gets the ramp's mean).
 * The loop's state lives in the value references PRIVATE_VR .. 95, which have no variable
 * (control/closed_loop/fmu_spec.py): FmuData carries it through the FMU states. */
#include "fmu_core.h"
#include "fmu_model.h"
#include "ctrl_generated.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define V(name) (fi->d.v[VR_##name])
#define PRIV ((int)FMU_PRIVATE_VR)
#define PV(k) (fi->d.v[PRIV + (k)])
/* the private slots: x (8), the period counter, the biases, the latched a_v and g, the last outputs,
   then the latency buffer */
enum { P_X = 0, P_K = 8, P_BH = 9, P_BA = 10, P_AV = 11, P_G = 12, P_OUT = 13, P_TH0 = 18, P_HIST = 19 };
#define N_HIST (FMU_MAX_VARS - PRIV - P_HIST)
#define N_X 8    /* loop_codegen.N_STATE */
#define N_OUT 5  /* loop_codegen.N_OUT */
#define N_P ((int)FMU_N_PARAMS)

typedef int (*CtrlFn)(const casadi_real **arg, casadi_real **res, casadi_int *iw, casadi_real *w, int mem);
/* indexed by the parameter law (fmu_spec.LAW_NAMES = loop_codegen.LAWS) */
static const CtrlFn INIT[5] = {ctrl_step_init, ctrl_tracking_init, ctrl_decel_init, ctrl_open_loop_init,
                               ctrl_adaptive_init};
static const CtrlFn TICK[5] = {ctrl_step_tick, ctrl_tracking_tick, ctrl_decel_tick, ctrl_open_loop_tick,
                               ctrl_adaptive_tick};

/* ------------------------------------------------------------------------- random numbers */
static uint64_t splitmix(uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double uniform(FmuInstance *fi, uint64_t k, uint64_t channel) {
    uint64_t z = splitmix(splitmix(splitmix((uint64_t)(int64_t)V(seed)) ^ k) ^ channel);
    return ((double)(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static double normal(FmuInstance *fi, uint64_t k, uint64_t channel) {
    double u1 = uniform(fi, k, 2 * channel), u2 = uniform(fi, k, 2 * channel + 1);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* ------------------------------------------------------------------------------ parameters */
static double dt_of(FmuInstance *fi) { return 1.0 / V(rate_hz); }

static int check(int ok, const char *name, double x, const char *what, char *err, size_t n_err) {
    if (ok) return 0;
    snprintf(err, n_err, "parameter %s must be %s, got %g", name, what, x);
    return 1;
}

static int parameters(FmuInstance *fi, char *err, size_t n_err) {
    static const struct { unsigned vr; const char *name; } nonneg[] = {
        {VR_alt_noise, "alt_noise"}, {VR_alt_bias, "alt_bias"}, {VR_alt_latency, "alt_latency"},
        {VR_accel_noise_density, "accel_noise_density"}, {VR_accel_bias, "accel_bias"},
        {VR_omega_noise, "omega_noise"}, {VR_servo_rate_limit, "servo_rate_limit"},
        {VR_servo_bandwidth, "servo_bandwidth"}, {VR_servo_deadband, "servo_deadband"}, {VR_v_td, "v_td"},
        {VR_h0, "h0"}, {VR_a_fire, "a_fire"}, {VR_a_max, "a_max"}, {VR_k_p, "k_p"}, {VR_k_i, "k_i"},
        {VR_h_hold, "h_hold"}, {VR_integral_max, "integral_max"}};
    static const struct { unsigned vr; const char *name; } finite[] = {
        {VR_kalman_gain_h, "kalman_gain_h"}, {VR_kalman_gain_v, "kalman_gain_v"},
        {VR_kalman_gain_b, "kalman_gain_b"}, {VR_servo_theta_min, "servo_theta_min"},
        {VR_servo_theta_max, "servo_theta_max"}, {VR_rigging_offset, "rigging_offset"},
        {VR_theta_design, "theta_design"}, {VR_trigger_height, "trigger_height"},
        {VR_trigger_offset, "trigger_offset"}, {VR_theta_flare, "theta_flare"}, {VR_k_v, "k_v"},
        {VR_adaptive_k_i, "adaptive_k_i"}, {VR_k_w, "k_w"}};
    size_t j;
    double x;
    if (check(V(law) >= 0 && V(law) <= 4, "law", V(law), "0 (step), 1 (tracking), 2 (decel), 3 (open-loop) or "
              "4 (adaptive)", err, n_err)) return AR_EINPUT;
    if (check(V(seed) >= 0, "seed", V(seed), ">= 0", err, n_err)) return AR_EINPUT;
    x = V(rate_hz);
    if (check(isfinite(x) && x >= 1.0 && x <= 1000.0, "rate_hz", x, "in [1, 1000] Hz", err, n_err)) return AR_EINPUT;
    x = V(alt_rate);
    if (check(isfinite(x) && x > 0.0 && x <= 1000.0, "alt_rate", x, "in (0, 1000] Hz", err, n_err)) return AR_EINPUT;
    x = V(alt_dropout);
    if (check(isfinite(x) && x >= 0.0 && x < 1.0, "alt_dropout", x, "in [0, 1)", err, n_err)) return AR_EINPUT;
    x = V(alt_range);
    if (check(isfinite(x) && x > 0.0, "alt_range", x, "finite and > 0 m", err, n_err)) return AR_EINPUT;
    for (j = 0; j < sizeof nonneg / sizeof nonneg[0]; ++j) {
        x = fi->d.v[nonneg[j].vr];
        if (check(isfinite(x) && x >= 0.0, nonneg[j].name, x, "finite and >= 0", err, n_err)) return AR_EINPUT;
    }
    for (j = 0; j < sizeof finite / sizeof finite[0]; ++j) {
        x = fi->d.v[finite[j].vr];
        if (check(isfinite(x), finite[j].name, x, "finite", err, n_err)) return AR_EINPUT;
    }
    if (check(V(servo_theta_min) < V(servo_theta_max), "servo_theta_min", V(servo_theta_min),
              "< servo_theta_max", err, n_err)) return AR_EINPUT;
    x = V(alt_latency) / dt_of(fi);
    if (check(floor(x) + 1 < N_HIST, "alt_latency", V(alt_latency), "shorter than the latency buffer "
              "(N_HIST - 2 control periods)", err, n_err)) return AR_EINPUT;
    return AR_OK;
}

/* the tick's parameter vector, in loop_codegen.PARAMETERS order */
static void param_vector(FmuInstance *fi, double p[32]) {
    const double q[] = {dt_of(fi), V(perfect_sensors), V(alt_noise), V(alt_range), V(accel_noise_density),
                           V(omega_noise), V(kalman_gain_h), V(kalman_gain_v), V(kalman_gain_b),
                           V(servo_rate_limit), V(servo_bandwidth), V(servo_deadband), V(servo_theta_min),
                           V(servo_theta_max), V(theta_design), V(trigger_height), V(trigger_offset),
                           V(theta_flare), V(k_v), V(v_td), V(h0), V(a_fire), V(a_max), V(k_p), V(k_i),
                           V(h_hold), V(adaptive_k_i), V(integral_max), V(k_w)};
    typedef char q_matches_loop_codegen[sizeof q == N_P * sizeof(double) ? 1 : -1];
    memcpy(p, q, sizeof q);
}

static int call(CtrlFn f, const double **arg, double **res) {
    casadi_int iw[64];
    double w[256];
    return f(arg, res, iw, w, 0);
}

static void initialize(FmuInstance *fi) {
    int j;
    for (j = PRIV; j < FMU_MAX_VARS; ++j) fi->d.v[j] = 0.0;
    /* the per-run sensor biases, uniform on their bands (period counter 2^63: no period's draws) */
    PV(P_BH) = V(alt_bias) * (2.0 * uniform(fi, 1ULL << 63, 0) - 1.0);
    PV(P_BA) = V(accel_bias) * (2.0 * uniform(fi, 1ULL << 63, 1) - 1.0);
}

static int check_inputs(FmuInstance *fi, char *err, size_t n_err) {
    static const struct { unsigned vr; const char *name; } in[] = {
        {VR_h, "h"}, {VR_v, "v"}, {VR_a_v, "a_v"}, {VR_g, "g"}, {VR_omega, "omega"}};
    size_t k;
    for (k = 0; k < sizeof in / sizeof in[0]; ++k)
        if (!isfinite(fi->d.v[in[k].vr])) {
            snprintf(err, n_err, "input %s must be finite, got %g", in[k].name, fi->d.v[in[k].vr]);
            return AR_EINPUT;
        }
    return AR_OK;
}

/* one period with the current inputs: x_next, out; committed (state advanced) if commit */
static int period(FmuInstance *fi, int commit, double xn[N_X], double out[N_OUT], double *servo0, char *err,
                  size_t n_err) {
    const int law = (int)V(law);
    const double dt = dt_of(fi), k = PV(P_K), t = k * dt, t_alt = 1.0 / V(alt_rate);
    const uint64_t kk = (uint64_t)k;
    double p[32], x[N_X], y[6], s[8], hist[N_HIST + 1], lat, frac;
    const double *arg[4];
    double *res[2];
    int j, i;
    if (check_inputs(fi, err, n_err) != AR_OK) return AR_EINPUT;
    param_vector(fi, p);
    if (k == 0) { /* the start: the filter at the first reading, the servo at the design pitch */
        double c0[4];
        arg[0] = p;
        res[0] = c0;
        if (call(INIT[law], arg, res) != 0) { snprintf(err, n_err, "the law's init failed"); return AR_ENUMERIC; }
        x[0] = V(h) + PV(P_BH); x[1] = V(v); x[2] = 0.0; x[3] = V(theta_design);
        for (j = 0; j < 4; ++j) x[4 + j] = c0[j];
        for (j = 0; j < N_HIST; ++j) PV(P_HIST + j) = V(h);
        PV(P_AV) = V(a_v);
        PV(P_G) = V(g);
    } else {
        for (j = 0; j < N_X; ++j) x[j] = PV(P_X + j);
    }
    /* the heights j periods ago: hist[0] now, hist[j] = buffer[j - 1] */
    hist[0] = V(h);
    for (j = 0; j < N_HIST; ++j) hist[j + 1] = PV(P_HIST + j);
    lat = V(perfect_sensors) != 0 ? 0.0 : V(alt_latency) / dt;
    i = (int)floor(lat);
    frac = lat - i;
    y[0] = V(h); y[1] = V(v); y[2] = PV(P_AV); y[3] = PV(P_G); y[4] = V(omega); y[5] = t;
    s[0] = normal(fi, kk, 0); s[1] = normal(fi, kk, 1); s[2] = normal(fi, kk, 2);
    s[3] = uniform(fi, kk, 6) < V(alt_dropout) ? 1.0 : 0.0;
    s[4] = (k == 0 || floor(t / t_alt + 1e-9) != floor((t - dt) / t_alt + 1e-9)) ? 1.0 : 0.0;
    s[5] = (1.0 - frac) * hist[i] + frac * hist[i + 1];
    s[6] = PV(P_BH); s[7] = PV(P_BA);
    arg[0] = y; arg[1] = s; arg[2] = x; arg[3] = p;
    res[0] = xn; res[1] = out;
    if (call(TICK[law], arg, res) != 0) { snprintf(err, n_err, "the law's period failed"); return AR_ENUMERIC; }
    for (j = 0; j < N_OUT; ++j)
        if (!isfinite(out[j])) {
            snprintf(err, n_err, "the period gave a non-finite output %d (state h_hat %g, v_hat %g)", j, x[0], x[1]);
            return AR_ENUMERIC;
        }
    if (!isfinite(xn[0]) || !isfinite(xn[1]) || !isfinite(xn[2]) || !isfinite(xn[3])) {
        snprintf(err, n_err, "the filter or the servo became non-finite (h_hat %g, v_hat %g)", xn[0], xn[1]);
        return AR_ENUMERIC;
    }
    *servo0 = x[3];
    if (commit) {
        PV(P_TH0) = x[3];
        for (j = 0; j < N_X; ++j) PV(P_X + j) = xn[j];
        for (j = N_HIST - 1; j > 0; --j) PV(P_HIST + j) = PV(P_HIST + j - 1);
        PV(P_HIST) = V(h);
        for (j = 0; j < N_OUT; ++j) PV(P_OUT + j) = out[j];
        PV(P_AV) = V(a_v);  /* the accelerometer sample of the next period */
        PV(P_G) = V(g);
        PV(P_K) = k + 1;
    }
    return AR_OK;
}

static double next_period_time(FmuInstance *fi) { return fi->start_time + PV(P_K) * dt_of(fi); }

/* theta: the servo's mean position over the period (it ramps from servo0 to xn[3], as the in-process
   plant sees it), which the rotor holds over the communication step */
static void set_outputs(FmuInstance *fi, const double xn[N_X], const double out[N_OUT], double servo0) {
    V(theta_servo) = xn[3];
    V(theta) = 0.5 * (servo0 + xn[3]) + V(rigging_offset);
    V(theta_cmd) = out[0];
    V(h_est) = out[1];
    V(v_est) = out[2];
    V(a_v_est) = out[3];
    V(omega_est) = out[4];
    V(fired) = xn[4] != 0.0 ? 1.0 : 0.0;
}

static int outputs(FmuInstance *fi, char *err, size_t n_err) {
    double xn[N_X], out[N_OUT], servo0;
    int j;
    if (next_period_time(fi) <= fi->d.time + 1e-6 * dt_of(fi)) { /* a period starts now */
        int s = period(fi, 0, xn, out, &servo0, err, n_err);
        if (s != AR_OK) return s;
    } else {
        for (j = 0; j < N_X; ++j) xn[j] = PV(P_X + j);
        for (j = 0; j < N_OUT; ++j) out[j] = PV(P_OUT + j);
        servo0 = PV(P_TH0);
    }
    set_outputs(fi, xn, out, servo0);
    return AR_OK;
}

static int step(FmuInstance *fi, double t, double h, char *err, size_t n_err) {
    double xn[N_X], out[N_OUT], servo0;
    long n = 0;
    (void)t;
    while (next_period_time(fi) < t + h - 1e-6 * dt_of(fi)) { /* every period starting inside [t, t + h) */
        int s = period(fi, 1, xn, out, &servo0, err, n_err);
        if (s != AR_OK) return s;
        if (++n > FMU_MAX_SUBSTEPS) {
            snprintf(err, n_err, "the step of %g s holds more than %d control periods", h, FMU_MAX_SUBSTEPS);
            return AR_EINPUT;
        }
    }
    return AR_OK;
}

const FmuModel fmu_model = {"controller", fmu_vars, FMU_N_VARS, 0, 0, parameters, initialize, outputs, step};
