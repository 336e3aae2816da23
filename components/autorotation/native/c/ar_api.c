/* autorotation native kernel: flat API for foreign callers, see ar_api.h */
#include "ar_api.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

ArContext *ar_context_new(const char *dir, char *err, size_t n_err) {
    ArContext *c = (ArContext *)calloc(1, sizeof(ArContext));
    if (!c) return NULL;
    if (ar_tables_load(&c->tables, dir, 1, 1, err, n_err) != AR_OK) { free(c); return NULL; }
    if (ar_work_init(&c->work) != AR_OK) { ar_tables_free(&c->tables); free(c); return NULL; }
    return c;
}

void ar_context_free(ArContext *c) {
    if (!c) return;
    ar_work_free(&c->work);
    ar_tables_free(&c->tables);
    free(c);
}

int ar_api_rotor_performance(ArContext *c, const ArRotor *r, int n, const double *V_c, const double *omega,
                             const double *theta, const double *rho, const double *mu, const double *weight,
                             const double *height, double *out) {
    int i, k, failed = 0;
    for (i = 0; i < n; ++i) {
        ArRotorOut o;
        double *row = out + 8 * i;
        if (ar_rotor_performance(&c->tables, &c->work, r, V_c[i], omega[i], theta[i], rho[i], mu[i],
                                 weight[i], height ? height[i] : NAN, &o) != AR_OK) {
            for (k = 0; k < 8; ++k) row[k] = NAN;
            ++failed;
            continue;
        }
        row[0] = o.thrust; row[1] = o.torque; row[2] = o.v_i; row[3] = o.U_P;
        row[4] = o.CdR; row[5] = o.lambda_axial; row[6] = o.stalled_fraction; row[7] = o.domega_dt;
    }
    return failed;
}

int ar_api_rotor_performance_one(ArContext *c, const ArRotor *r, double V_c, double omega, double theta,
                                 double rho, double mu, double weight, double *out) {
    return ar_api_rotor_performance(c, r, 1, &V_c, &omega, &theta, &rho, &mu, &weight, NULL, out);
}

int ar_api_atmosphere(ArContext *c, int model, int n, const double *h, double *out) {
    int i, k, failed = 0;
    for (i = 0; i < n; ++i) {
        ArAtmosphereOut o;
        double *row = out + 6 * i;
        if (ar_atmosphere(&c->tables, &c->work, model, h[i], &o, NULL, 0) != AR_OK) {
            for (k = 0; k < 6; ++k) row[k] = NAN;
            ++failed;
            continue;
        }
        row[0] = o.rho; row[1] = o.T; row[2] = o.p; row[3] = o.mu; row[4] = o.a; row[5] = o.g;
    }
    return failed;
}

int ar_api_rotor_init(ArContext *c, ArRotor *r, double nb, double radius, double chord, double root_cutout,
                      int n_sections, int inflow, char *err, size_t n_err) {
    return ar_rotor_init(r, &c->work, nb, radius, chord, root_cutout, n_sections, inflow, err, n_err);
}

int ar_api_rotor_set_options(ArRotor *r, int tip_loss, double kappa, int ground_effect, char *err, size_t n_err) {
    return ar_rotor_set_options(r, tip_loss, kappa, ground_effect, err, n_err);
}

int ar_api_rotor_set_blade_tip_loss(ArContext *c, ArRotor *r, double B, char *err, size_t n_err) {
    return ar_rotor_set_blade_tip_loss(r, &c->work, B, err, n_err);
}

int ar_api_rotor_dynamic_inflow(ArContext *c, const ArRotor *r, int n, const double *V_c, const double *v_i,
                                const double *omega, const double *theta, const double *rho, const double *mu,
                                const double *weight, const double *height, double *out) {
    int i, failed = 0;
    for (i = 0; i < n; ++i) {
        double *row = out + 3 * i;
        if (ar_rotor_dynamic_inflow(&c->tables, &c->work, r, V_c[i], v_i[i], omega[i], theta[i], rho[i], mu[i],
                                    weight[i], height ? height[i] : NAN, row, row + 1, row + 2) != AR_OK) {
            row[0] = row[1] = row[2] = NAN;
            ++failed;
        }
    }
    return failed;
}

double ar_api_stage_drag_area(ArContext *c, double length, double diameter) {
    return ar_stage_drag_area(&c->work, length, diameter);
}

void ar_api_body(ArContext *c, double thrust, double rho, double v, double mass, double g, double CdA,
                 double *drag, double *a_v) {
    ar_body(&c->work, thrust, rho, v, mass, g, CdA, drag, a_v);
}

/* the generated equations of motion on n rows of inputs (ArEomIn or, row != 0, ArEomRowIn fields in
 * order): n x AR_EOM_N_RATES rates or n x AR_DESCENT_N_COLS output rows; the number of failed rows */
int ar_api_eom(ArContext *c, int row, int n, const double *in, double *out) {
    int i, failed = 0;
    for (i = 0; i < n; ++i) {
        ArEomIn e;
        ArEomRowIn r;
        if (row) memcpy(&r, in + (size_t)i * (sizeof r / sizeof(double)), sizeof r);
        else memcpy(&e, in + (size_t)i * (sizeof e / sizeof(double)), sizeof e);
        failed += (row ? ar_eom_outputs(&c->work, &r, out + (size_t)i * AR_DESCENT_N_COLS)
                       : ar_eom_rates(&c->work, &e, out + (size_t)i * AR_EOM_N_RATES)) != AR_OK;
    }
    return failed;
}

int ar_api_sizeof_eom(int row) { return (int)(row ? sizeof(ArEomRowIn) : sizeof(ArEomIn)); }

int ar_api_sizeof_rotor(void) { return (int)sizeof(ArRotor); }

int ar_api_rotor_performance_warm(ArContext *c, const ArRotor *r, int n, const double *V_c, const double *omega,
                                  const double *theta, const double *rho, const double *mu,
                                  const double *weight, const double *height, double *out,
                                  long *n_warm_cold) {
    ArInflowGuess g = {NAN, 0., 0, 0};
    int i, k, failed = 0;
    for (i = 0; i < n; ++i) {
        ArRotorOut o;
        double *row = out + 8 * i;
        if (ar_rotor_performance_from(&c->tables, &c->work, r, V_c[i], omega[i], theta[i], rho[i], mu[i],
                                      weight[i], height ? height[i] : NAN, &g, &o) != AR_OK) {
            for (k = 0; k < 8; ++k) row[k] = NAN;
            ++failed;
            g.v_i = NAN;
            continue;
        }
        row[0] = o.thrust; row[1] = o.torque; row[2] = o.v_i; row[3] = o.U_P;
        row[4] = o.CdR; row[5] = o.lambda_axial; row[6] = o.stalled_fraction; row[7] = o.domega_dt;
    }
    n_warm_cold[0] = g.n_warm;
    n_warm_cold[1] = g.n_cold;
    return failed;
}

int ar_api_descent(ArContext *c, const ArRotor *r, double theta, const ArScenario *s, ArDescentResult *out) {
    return ar_descent_run(&c->tables, &c->work, r, theta, s, out);
}

void ar_api_descent_free(ArDescentResult *out) { ar_descent_free(out); }

int ar_api_descent_stowed(ArContext *c, const ArRotor *r, const ArScenario *s, ArDescentResult *out) {
    return ar_descent_stowed(&c->tables, &c->work, r, s, out);
}

int ar_api_descent_batch(ArContext *c, int n, const double *nb, const double *radius, const double *chord,
                         const double *theta, double root_cutout, int n_sections, int inflow,
                         const ArScenario *s, int n_threads, double *summary) {
    return ar_descent_batch(&c->tables, n, nb, radius, chord, theta, root_cutout, n_sections, inflow, s,
                            n_threads, summary);
}

int ar_api_descent_batch_scenarios(ArContext *c, int n, const double *nb, const double *radius,
                                   const double *chord, const double *theta, double root_cutout, int n_sections,
                                   int inflow, const ArScenario *scenarios, int n_threads, double *summary) {
    return ar_descent_batch_scenarios(&c->tables, n, nb, radius, chord, theta, root_cutout, n_sections, inflow,
                                      scenarios, n_threads, summary);
}

void ar_api_set_reference_sections(ArContext *c, int on) { c->work.reference_sections = on != 0; }

long ar_api_take_sweeps(ArContext *c) {
    long n = c->work.n_sweeps;
    c->work.n_sweeps = 0;
    return n;
}

int ar_api_sizeof_scenario(void) { return (int)sizeof(ArScenario); }
int ar_api_sizeof_descent_result(void) { return (int)sizeof(ArDescentResult); }
