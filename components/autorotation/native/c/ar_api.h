/* autorotation native kernel: a flat API over ar_model for foreign callers (Python ctypes).
 * One ArContext holds the tables and one work area: use one per thread. */
#ifndef AR_API_H
#define AR_API_H
#include "ar_model.h"
#include "ar_descent.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ArContext {
    ArTables tables;
    ArWork work;
} ArContext;

/* load the tables from dir; NULL on failure with the reason in err */
ArContext *ar_context_new(const char *dir, char *err, size_t n_err);
void ar_context_free(ArContext *c);

/* Rotor.performance at n operating points for one design; out is (n, 8): thrust, torque, v_i, U_P,
 * CdR, lambda_axial, stalled_fraction, domega_dt; height (m, rotor above the ground, for the ground
 * effect) may be NULL.  Returns the number of points that failed (their rows are NaN). */
int ar_api_rotor_performance(ArContext *c, const ArRotor *r, int n, const double *V_c, const double *omega,
                             const double *theta, const double *rho, const double *mu, const double *weight,
                             const double *height, double *out);
/* the same at one point, the inputs by value (the cheapest call from a foreign caller); out[8] */
int ar_api_rotor_performance_one(ArContext *c, const ArRotor *r, double V_c, double omega, double theta,
                                 double rho, double mu, double weight, double *out);
/* the atmosphere at n heights; out is (n, 6): rho, T, p, mu, a, g; returns the number of failures */
int ar_api_atmosphere(ArContext *c, int model, int n, const double *h, double *out);
/* ar_rotor_init through the context's work area */
int ar_api_rotor_init(ArContext *c, ArRotor *r, double nb, double radius, double chord, double root_cutout,
                      int n_sections, int inflow, char *err, size_t n_err);
/* ar_rotor_set_options */
int ar_api_rotor_set_options(ArRotor *r, int tip_loss, double kappa, int ground_effect, char *err, size_t n_err);
/* ar_rotor_set_blade_tip_loss through the context's work area */
int ar_api_rotor_set_blade_tip_loss(ArContext *c, ArRotor *r, double B, char *err, size_t n_err);
/* Rotor.dynamic_inflow_rate at n points; out is (n, 3): thrust, torque, d v_i/dt (height may be NULL) */
int ar_api_rotor_dynamic_inflow(ArContext *c, const ArRotor *r, int n, const double *V_c, const double *v_i,
                                const double *omega, const double *theta, const double *rho, const double *mu,
                                const double *weight, const double *height, double *out);
double ar_api_stage_drag_area(ArContext *c, double length, double diameter);
/* the generated equations of motion (ar_eom_rates / ar_eom_outputs) on n rows of their inputs */
int ar_api_eom(ArContext *c, int row, int n, const double *in, double *out);
int ar_api_sizeof_eom(int row);
void ar_api_body(ArContext *c, double thrust, double rho, double v, double mass, double g, double CdA,
                 double *drag, double *a_v);
/* Rotor.performance along a sequence of n operating points with the momentum inflow warm-started
 * from one point to the next (ar_rotor_performance_from); out as ar_api_rotor_performance; the
 * number of warm and cold solves in n_warm_cold[2] */
int ar_api_rotor_performance_warm(ArContext *c, const ArRotor *r, int n, const double *V_c, const double *omega,
                                  const double *theta, const double *rho, const double *mu,
                                  const double *weight, const double *height, double *out,
                                  long *n_warm_cold);
/* one descent (ar_descent_run) with the context's tables and work area */
int ar_api_descent(ArContext *c, const ArRotor *r, double theta, const ArScenario *s, ArDescentResult *out);
void ar_api_descent_free(ArDescentResult *out);
/* the free fall only (ar_descent_stowed) with the context's tables and work area */
int ar_api_descent_stowed(ArContext *c, const ArRotor *r, const ArScenario *s, ArDescentResult *out);
/* ar_descent_batch with the context's tables */
int ar_api_descent_batch_scenarios(ArContext *c, int n, const double *nb, const double *radius,
                                   const double *chord, const double *theta, double root_cutout, int n_sections,
                                   int inflow, const ArScenario *scenarios, int n_threads, double *summary);
int ar_api_descent_batch(ArContext *c, int n, const double *nb, const double *radius, const double *chord,
                         const double *theta, double root_cutout, int n_sections, int inflow,
                         const ArScenario *s, int n_threads, double *summary);
/* 1: this context's rotor evaluations take casadi's per-element functions, 0 (default): the section
 * loop of ar_sections.c (ArWork.reference_sections; for the tests) */
void ar_api_set_reference_sections(ArContext *c, int on);
/* the blade-element sweeps counted in the context's work area since the last call (benchmarks) */
long ar_api_take_sweeps(ArContext *c);
/* sizeof of the structs, so that a caller can check its layouts */
int ar_api_sizeof_scenario(void);
int ar_api_sizeof_descent_result(void);
/* sizeof(ArRotor), so that a caller can check its struct layout */
int ar_api_sizeof_rotor(void);

#ifdef __cplusplus
}
#endif
#endif
