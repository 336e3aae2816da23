/* autorotation native kernel: the rotor in oblique flow, see ar_oblique.h.  No physics formula here. */
#include "ar_oblique.h"
#include "ar_api.h"
#include "ar_generated.h"
#include "ar_oblique_sections.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define call ar_call_generated

/* the element arrays on a cache line, so that the vectorised section loop needs no scalar peel to
 * align its stores; not on Windows, where GCC does not realign the stack for locals above 16 bytes
 * (GCC bug 54412: aligned AVX moves would fault) */
#if (defined(__GNUC__) || defined(__clang__)) && !defined(_WIN32)
#define AR_ALIGNED __attribute__((aligned(64)))
#else
#define AR_ALIGNED
#endif

int ar_oblique_check(int n_psi, int gradient, double V_h, char *err, size_t n_err) {
    if (n_psi < 1 || n_psi > AR_MAX_AZIMUTHS) {
        if (err && n_err) snprintf(err, n_err, "n_psi must be an integer in [1, %d], got %d", AR_MAX_AZIMUTHS, n_psi);
        return AR_EINPUT;
    }
    if (gradient != AR_GRADIENT_NONE && gradient != AR_GRADIENT_DREES) {
        if (err && n_err) snprintf(err, n_err, "inflow gradient must be 'none' (0) or 'drees' (1), got %d", gradient);
        return AR_EINPUT;
    }
    if (!isfinite(V_h)) {
        if (err && n_err) snprintf(err, n_err, "input V_h must be finite, got %g", V_h);
        return AR_EINPUT;
    }
    return AR_OK;
}

/* the hub sums of one oblique sweep: mean over psi of the (pairwise) section sums, in ArObliqueOut's
 * order thrust, torque, H, side force, rolling, pitching moment, (index 6) the profile power and
 * (index 7) the stalled span */
#define N_SUMS 8
#define N_FORCES 4 /* thrust, torque, H, side force: what the descent's rates need */
static int sweep(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                 double V_h, double omega, double theta, double rho, double mu, double v_i, int forces_only,
                 double hub[N_SUMS]) {
    double el[N_SUMS][AR_MAX_SECTIONS] AR_ALIGNED, kx = 0., ky = 0., U_P0 = V_c - v_i;
    const double *sp, *cp, *wt;
    double tip_w[AR_MAX_SECTIONS];
    const int n = r->n_sections, per_call = AR_MAX_SECTIONS / r->n_sections, tip = r->tip_n_full < n;
    const int n_sums = forces_only ? N_FORCES : N_SUMS;
    int j, k, m, sym, n_az = 0, first;
    ++wk->n_sweeps;
    /* the blade tip loss: the sections' weights, the same at every azimuth */
    for (j = 0; tip && j < n; ++j) tip_w[j] = ar_rotor_blade_tip_weight(r, j);
    if (gradient == AR_GRADIENT_DREES) {
        const double *in[4] = {&U_P0, &V_h, &omega, &r->radius};
        double *out[2] = {&kx, &ky};
        if (call(arx_drees, wk, in, 4, out, 2)) return AR_ENUMERIC;
    }
    /* with uniform inflow the elements at psi and pi - psi see the same velocities (sin psi equal):
     * on an even grid each such pair is swept once, weight 2 (self-paired psi = pi/2, 3 pi/2: 1), and
     * its side force and pitching moment, which cancel, are 0 */
    sym = gradient == AR_GRADIENT_NONE && n_psi % 2 == 0;
    if (wk->az_n_psi != n_psi || wk->az_sym != sym) { /* the swept azimuths, once per n_psi */
        for (k = 0; k < n_psi; ++k) {
            int partner = k < n_psi / 2 ? n_psi / 2 - 1 - k : 3 * n_psi / 2 - 1 - k;
            /* oblique.azimuths: psi_k = 2 pi (k + 1/2) / n_psi */
            double psi = 2.0 * M_PI * ((double)k + 0.5) / (double)n_psi, w = 1.0;
            if (sym) {
                if (partner < k) continue;
                w = partner > k ? 2.0 : 1.0;
            }
            wk->az_sin[n_az] = sin(psi);
            wk->az_cos[n_az] = cos(psi);
            wk->az_w[n_az++] = w;
        }
        wk->az_n_psi = n_psi;
        wk->az_sym = sym;
        wk->az_n = n_az;
    }
    n_az = wk->az_n;
    sp = wk->az_sin;
    cp = wk->az_cos;
    wt = wk->az_w;
    for (m = 0; m < N_SUMS; ++m) hub[m] = 0.;
    /* the swept azimuths per_call at a time in one loop over their elements (full vector lanes),
     * then each azimuth's section sums in azimuth order */
    for (first = 0; first < n_az; first += per_call) {
        const int nk = n_az - first < per_call ? n_az - first : per_call;
        if (forces_only && tip)
            ar_oblique_sections_forces_tip(nk, n, U_P0, v_i, omega, V_h, sp + first, cp + first, theta, rho, mu,
                                           r->nb, r->chord, r->dx, r->radius, kx, ky, r->root_cutout, tip_w, t->polar,
                                           el[0], el[1], el[2], el[3]);
        else if (forces_only)
            ar_oblique_sections_forces(nk, n, U_P0, v_i, omega, V_h, sp + first, cp + first, theta, rho, mu, r->nb,
                                       r->chord, r->dx, r->radius, kx, ky, r->root_cutout, t->polar, el[0], el[1],
                                       el[2], el[3]);
        else if (tip)
            ar_oblique_sections_tip(nk, n, U_P0, v_i, omega, V_h, sp + first, cp + first, theta, rho, mu, r->nb,
                                    r->chord, r->dx, r->radius, kx, ky, r->root_cutout, tip_w, t->polar, el[0],
                                    el[1], el[2], el[3], el[4], el[5], el[6], el[7]);
        else
            ar_oblique_sections(nk, n, U_P0, v_i, omega, V_h, sp + first, cp + first, theta, rho, mu, r->nb,
                                r->chord, r->dx, r->radius, kx, ky, r->root_cutout, t->polar, el[0], el[1], el[2],
                                el[3], el[4], el[5], el[6], el[7]);
        for (k = 0; k < nk; ++k)
            for (m = 0; m < n_sums; ++m)
                if (!(sym && (m == 3 || m == 5))) hub[m] += wt[first + k] * ar_pairwise_sum(el[m] + k * n, n);
    }
    for (m = 0; m < N_SUMS; ++m) {
        if (m >= n_sums) { hub[m] = NAN; continue; } /* not computed (forces_only) */
        hub[m] = (sym && (m == 3 || m == 5)) ? 0. : hub[m] / (double)n_psi;
        if (!isfinite(hub[m])) return AR_ENUMERIC;
    }
    return AR_OK;
}

typedef struct {
    const ArTables *t; ArWork *wk; const ArRotor *r;
    int n_psi, gradient, forces_only;
    double V_c, V_h, omega, theta, rho, mu, weight, kg;
    int failed;
    int swept;                 /* a residual has swept the blade: its v_i and hub sums below */
    double swept_v_i, swept_hub[N_SUMS];
} Oblique;

/* oblique._solve_inflow's residual: v_i - oblique_inflow_curve(V_c, V_h, load, rho, A_eff, v_i) with the
 * azimuth-mean BET thrust as the load (the weight for paper) */
static double residual(void *ctx, double v_i) {
    Oblique *p = (Oblique *)ctx;
    const ArRotor *r = p->r;
    double hub[N_SUMS], load = p->weight, A = r->area, v = NAN;
    double *out[1] = {&v};
    if (r->inflow != AR_INFLOW_PAPER) {
        if (sweep(p->t, p->wk, r, p->n_psi, p->gradient, p->V_c, p->V_h, p->omega, p->theta, p->rho, p->mu,
                  v_i, p->forces_only, hub) != AR_OK) { p->failed = 1; return NAN; }
        p->swept = 1;
        p->swept_v_i = v_i;
        memcpy(p->swept_hub, hub, sizeof hub);
        load = hub[0];
        A = ar_rotor_momentum_area(p->wk, r, p->V_c - v_i, p->omega);
        if (!isfinite(A)) { p->failed = 1; return NAN; }
    }
    if (r->inflow == AR_INFLOW_JOHNSON) {
        const double *in[7] = {&p->V_c, &p->V_h, &load, &p->rho, &A, &r->kappa, &p->kg};
        if (call(arx_oblique_curve_johnson, p->wk, in, 7, out, 1)) { p->failed = 1; return NAN; }
    } else {
        const double *in[7] = {&p->V_c, &p->V_h, &load, &p->rho, &A, &v_i, &p->kg};
        if (call(arx_oblique_curve_momentum, p->wk, in, 7, out, 1)) { p->failed = 1; return NAN; }
    }
    return v_i - v;
}

/* inflow.solve_momentum_inflow with a curve: [-w, w] grown on each side until the residual has its
 * sign there (w = |V_c| + 2 max(v_h(W), floor)), then Chandrupatla */
static int solve(Oblique *p, ArInflowGuess *guess, double *v_i) {
    double v_h_w = ar_hover_induced_velocity(p->wk, p->weight, p->rho, p->r->area), width, lo, hi, r_lo, r_hi;
    int k, status = AR_OK;
    if (guess && ar_secant(residual, p, &p->failed, 1, guess, v_i)) { /* warm: from the previous root */
        guess->v_i = *v_i;
        guess->n_warm += 1;
        return AR_OK;
    }
    p->failed = 0;
    width = fabs(p->V_c) + 2.0 * (v_h_w > AR_MOMENTUM_FLOOR ? v_h_w : AR_MOMENTUM_FLOOR);
    hi = width;
    r_hi = residual(p, hi);
    for (k = 0; !p->failed && r_hi <= 0. && k < AR_MOMENTUM_DOUBLINGS; ++k) r_hi = residual(p, hi *= 2.0);
    lo = -width;
    r_lo = residual(p, lo);
    for (k = 0; !p->failed && r_lo >= 0. && k < AR_MOMENTUM_DOUBLINGS; ++k) r_lo = residual(p, lo *= 2.0);
    if (p->failed || !(r_hi > 0.) || !(r_lo < 0.)) return AR_ENUMERIC;
    *v_i = ar_chandrupatla(residual, p, &p->failed, lo, r_lo, hi, r_hi, &status);
    if (status != AR_OK || !isfinite(*v_i)) return AR_ENUMERIC;
    if (guess) { guess->v_i = *v_i; guess->n_cold += 1; }
    return AR_OK;
}

/* ArObliqueOut from the hub sums of a sweep at v_i */
static int finish(ArWork *wk, const ArRotor *r, double V_c, double V_h, double omega, double v_i,
                  const double hub[N_SUMS], ArObliqueOut *o) {
    o->thrust = hub[0]; o->torque = hub[1]; o->H = hub[2]; o->side_force = hub[3];
    o->rolling_moment = hub[4]; o->pitching_moment = hub[5]; o->profile_power = hub[6];
    o->stalled_fraction = hub[7] / (r->radius - r->root_cutout); /* as ar_model.c's performance */
    o->v_i = v_i;
    o->U_P = V_c - v_i;
    {
        const double *in[3] = {&V_h, &omega, &r->radius};
        double *out[1] = {&o->mu};
        if (call(arx_oblique_mu, wk, in, 3, out, 1)) return AR_ENUMERIC;
    }
    o->domega_dt = ar_rotor_spin_rate(wk, r, o->torque);
    o->CdR = o->lambda_axial = NAN; /* derived(), once the thrust is final */
    return isfinite(o->domega_dt) ? AR_OK : AR_ENUMERIC;
}

/* CdR and lambda_axial of a finished result (ar_oblique_derived) */
static int derived(ArWork *wk, const ArRotor *r, double omega, double rho, ArObliqueOut *o) {
    return ar_oblique_derived(wk, r, o, omega, rho, &o->CdR, &o->lambda_axial);
}

static int oblique_at(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                      double V_h, double omega, double theta, double rho, double mu, double v_i, int forces_only,
                      ArObliqueOut *o) {
    double hub[N_SUMS];
    int s = sweep(t, wk, r, n_psi, gradient, V_c, V_h, omega, theta, rho, mu, v_i, forces_only, hub);
    if (s != AR_OK) return s;
    s = finish(wk, r, V_c, V_h, omega, v_i, hub, o);
    return s != AR_OK ? s : derived(wk, r, omega, rho, o);
}

int ar_rotor_oblique_at(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                        double V_h, double omega, double theta, double rho, double mu, double v_i,
                        ArObliqueOut *o) {
    return oblique_at(t, wk, r, n_psi, gradient, V_c, V_h, omega, theta, rho, mu, v_i, 0, o);
}

int ar_rotor_oblique(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                     double V_h, double omega, double theta, double rho, double mu, double weight,
                     double height, ArObliqueOut *o) {
    return ar_rotor_oblique_from(t, wk, r, n_psi, gradient, V_c, V_h, omega, theta, rho, mu, weight, height,
                                 NULL, o);
}

static int oblique_from(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                        double V_h, double omega, double theta, double rho, double mu, double weight,
                        double height, ArInflowGuess *guess, int forces_only, ArObliqueOut *o) {
    double v_i;
    int s;
    if (ar_oblique_check(n_psi, gradient, V_h, NULL, 0) != AR_OK) return AR_EINPUT;
    if (V_h == 0.) { /* the axial model's own inflow, thrust and torque (oblique_performance) */
        ArRotorOut ax;
        s = ar_rotor_performance_from(t, wk, r, V_c, omega, theta, rho, mu, weight, height, guess, &ax);
        if (s != AR_OK) return s;
        s = oblique_at(t, wk, r, n_psi, gradient, V_c, V_h, omega, theta, rho, mu, ax.v_i, forces_only, o);
        if (s != AR_OK) return s;
        o->thrust = ax.thrust; o->torque = ax.torque; o->domega_dt = ax.domega_dt;
        return derived(wk, r, omega, rho, o);
    }
    {
        Oblique p;
        memset(&p, 0, sizeof p);
        p.t = t; p.wk = wk; p.r = r; p.n_psi = n_psi; p.gradient = gradient; p.forces_only = forces_only;
        p.V_c = V_c; p.V_h = V_h; p.omega = omega; p.theta = theta; p.rho = rho; p.mu = mu; p.weight = weight;
        p.kg = ar_rotor_ground_factor(wk, r, height);
        if (!isfinite(p.kg)) return AR_ENUMERIC;
        s = solve(&p, guess, &v_i);
        if (s != AR_OK) return s;
        /* the root is, as a rule, the last point a residual swept (the secant returns its last
         * iterate): that sweep's sums are the loads at the root, the same bits, no further sweep */
        if (p.swept && p.swept_v_i == v_i) {
            s = finish(wk, r, V_c, V_h, omega, v_i, p.swept_hub, o);
            return s != AR_OK ? s : derived(wk, r, omega, rho, o);
        }
    }
    return oblique_at(t, wk, r, n_psi, gradient, V_c, V_h, omega, theta, rho, mu, v_i, forces_only, o);
}

int ar_rotor_oblique_from(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                          double V_h, double omega, double theta, double rho, double mu, double weight,
                          double height, ArInflowGuess *guess, ArObliqueOut *o) {
    return oblique_from(t, wk, r, n_psi, gradient, V_c, V_h, omega, theta, rho, mu, weight, height, guess, 0, o);
}

int ar_rotor_oblique_forces_from(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient,
                                 double V_c, double V_h, double omega, double theta, double rho, double mu,
                                 double weight, double height, ArInflowGuess *guess, ArObliqueOut *o) {
    return oblique_from(t, wk, r, n_psi, gradient, V_c, V_h, omega, theta, rho, mu, weight, height, guess, 1, o);
}

void ar_oblique_frame(ArWork *wk, const ArObliqueOut *o, double V_x, double V_y, double F[2], double M[2]) {
    const double *in[6] = {&o->H, &o->side_force, &o->rolling_moment, &o->pitching_moment, &V_x, &V_y};
    double *out[4] = {F, F + 1, M, M + 1};
    call(arx_oblique_frame, wk, in, 6, out, 4);
}

int ar_oblique_derived(ArWork *wk, const ArRotor *r, const ArObliqueOut *o, double omega, double rho,
                       double *CdR, double *lambda_axial) {
    double domega;
    const double *in[8] = {&o->thrust, &o->torque, &o->U_P, &omega, &rho, &r->radius, &r->area, &r->inertia};
    double *out[3] = {CdR, lambda_axial, &domega};
    if (call(arx_rotor_derived, wk, in, 8, out, 3)) return AR_ENUMERIC;
    return (isfinite(*CdR) && isfinite(*lambda_axial)) ? AR_OK : AR_ENUMERIC;
}

/* ------------------------------------------------------------------ flat API (ctypes, ar_api.h) */
int ar_api_rotor_oblique(ArContext *c, const ArRotor *r, int n_psi, int gradient, int n, const double *V_c,
                         const double *V_h, const double *omega, const double *theta, const double *rho,
                         const double *mu, const double *weight, const double *height, double *out,
                         long *n_warm_cold) {
    int i, k, failed = 0;
    ArInflowGuess g = {NAN, 0., 0, 0};
    for (i = 0; i < n; ++i) {
        ArObliqueOut o;
        double *row = out + AR_OBLIQUE_N_OUT * i;
        if (ar_rotor_oblique_from(&c->tables, &c->work, r, n_psi, gradient, V_c[i], V_h[i], omega[i], theta[i],
                                  rho[i], mu[i], weight[i], height ? height[i] : NAN, n_warm_cold ? &g : NULL,
                                  &o) != AR_OK) {
            for (k = 0; k < AR_OBLIQUE_N_OUT; ++k) row[k] = NAN;
            ++failed;
            continue;
        }
        memcpy(row, &o, sizeof o);
    }
    if (n_warm_cold) { n_warm_cold[0] = g.n_warm; n_warm_cold[1] = g.n_cold; }
    return failed;
}
