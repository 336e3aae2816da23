/* autorotation native kernel: the glue around the casadi-generated physics (ar_generated.c).
 *
 * Every formula of the physics is generated from the Python core (autorotation.physics) by
 * autorotation.native.codegen; this file only strings the generated functions together the way the
 * Python core does (the section sum of eqs. 10-11, the paper, momentum and johnson inflow models of
 * Rotor.induced_velocity with its options (tip-loss area, kappa, ground effect), the dynamic inflow rate, the order of DescentModel.rates) and holds the numerical methods that are
 * not physics: the bracketed Chandrupatla root solve of the momentum inflow (the same algorithm and
 * tolerances as scipy.optimize.elementwise.find_root in autorotation.physics.inflow) and numpy's
 * pairwise summation.  SI units everywhere.
 *
 * Thread safety: the tables are read-only and can be shared; an ArWork is per thread (per FMU
 * instance).  No function here allocates except ar_tables_load and ar_work_init.
 */
#ifndef AR_MODEL_H
#define AR_MODEL_H

#include <stddef.h>
#include "ar_constants.h"

#ifdef __cplusplus
extern "C" {
#endif

/* status codes */
#define AR_OK 0
#define AR_EINPUT 1   /* an input is out of its domain (message in err) */
#define AR_ENUMERIC 2 /* the computation failed (no root bracketed, non-finite result) */

/* the data tables (polar.bin, atmosphere_thesis.bin, atmosphere_isa.bin), read-only once loaded */
typedef struct {
    double *polar;   /* AR_POLAR_SIZE doubles */
    double *atm[2];  /* 2 * AR_ATM_<MODEL>_N doubles: (rho, T) rows */
} ArTables;

/* load the tables from directory dir (any of them may be skipped: need_polar/need_atm) */
int ar_tables_load(ArTables *t, const char *dir, int need_polar, int need_atm, char *err, size_t n_err);
void ar_tables_free(ArTables *t);
/* replace the loaded polar by the table `file` of directory dir (another airfoil on the same grid,
 * codegen.AIRFOIL_TABLES); the old one is kept if the new one cannot be read (AR_EINPUT, message) */
int ar_tables_load_polar(ArTables *t, const char *dir, const char *file, char *err, size_t n_err);

/* casadi work arrays of the generated functions (sized from their sz_arg/sz_res/sz_iw/sz_w) */
typedef struct {
    const double *arg[AR_SZ_ARG];
    double *res[AR_SZ_RES];
    long long int iw[AR_SZ_IW];
    double *w; /* AR_SZ_W doubles, heap */
    long n_sweeps; /* blade-element sweeps (ar_rotor_thrust_torque calls) through this work area */
    int reference_sections; /* 1: the sweeps call casadi's per-element functions (arx_element,
                               arx_element_loads) instead of the vectorisable section loop of
                               ar_sections.c (the tests compare the two) */
    /* the oblique sweep's azimuths (ar_oblique.c), kept for the n_psi and symmetry they were made
       for (az_n_psi 0: none yet): sin, cos and weight of the az_n swept ones */
    int az_n_psi, az_sym, az_n;
    double az_sin[AR_MAX_AZIMUTHS], az_cos[AR_MAX_AZIMUTHS], az_w[AR_MAX_AZIMUTHS];
} ArWork;

int ar_work_init(ArWork *wk);
void ar_work_free(ArWork *wk);

/* one rotor design (RotorGeometry) with its inflow model and derived quantities */
typedef struct {
    double nb, radius, chord, root_cutout; /* N_b, R m, c m, r_root m */
    int n_sections;
    int inflow;                            /* AR_INFLOW_PAPER, AR_INFLOW_MOMENTUM or AR_INFLOW_JOHNSON */
    /* derived by ar_rotor_init (ar_geometry): */
    double dx, area, sigma, m_rot, m_recovery, inertia;
    /* inflow options (Rotor's arguments; ar_rotor_init: all off, ar_rotor_set_options): */
    double kappa;                          /* induced-power factor of the johnson inflow, [1, 2] */
    int tip_loss;                          /* Prandtl's tip loss in the momentum balance */
    int ground_effect;                     /* Cheeseman-Bennett factor, needs the height argument */
    /* blade tip loss (Rotor(blade_tip_loss=B), rotor.blade_tip_weights; ar_rotor_set_blade_tip_loss):
     * B (1: off), the elements j < tip_n_full carry their full load, element tip_n_full the fraction
     * tip_w_partial, the others none */
    double blade_tip, tip_w_partial;
    int tip_n_full;
} ArRotor;

/* validate the design like RotorGeometry.create (+ the documented bounds AR_MAX_BLADES,
 * AR_MAX_SECTIONS) and derive the geometry; AR_EINPUT with a message naming the parameter */
int ar_rotor_init(ArRotor *r, ArWork *wk, double nb, double radius, double chord, double root_cutout,
                  int n_sections, int inflow, char *err, size_t n_err);

/* the structural mass model (Scenario(mass_model="structural"), the generated arx_structure):
 * overwrites r->m_rot (all blades), r->m_recovery (blades + mechanism) and r->inertia with
 * structure.rotor_mass_properties; p = BladeStructure.mass_parameters() (rho_core, rho_skin, t/c, t_s,
 * k_A, k_P); AR_EINPUT with a message if a parameter is out of its domain */
#define AR_MASS_THESIS 0
#define AR_MASS_STRUCTURAL 1
int ar_rotor_structure(ArRotor *r, ArWork *wk, const double p[6], char *err, size_t n_err);

/* the inflow options of Rotor(tip_loss, induced_power_factor, ground_effect), validated like
 * Rotor.__init__ (tip loss with a thrust-consistent model only, kappa in [1, 2] and != 1 with
 * johnson only); AR_EINPUT with a message naming the option */
int ar_rotor_set_options(ArRotor *r, int tip_loss, double kappa, int ground_effect, char *err, size_t n_err);

/* the blade tip loss of Rotor(blade_tip_loss=B): B in [0.5, 1] (1: off), the element weights from the
 * generated arx_blade_tip_weight; AR_EINPUT with a message if B is out of range */
int ar_rotor_set_blade_tip_loss(ArRotor *r, ArWork *wk, double B, char *err, size_t n_err);

/* the blade tip-loss weight of section j (blade_element_loads' tip_weight) as set by
 * ar_rotor_set_blade_tip_loss: 1 for j < tip_n_full, tip_w_partial for j == tip_n_full, else 0 */
double ar_rotor_blade_tip_weight(const ArRotor *r, int j);

/* Every inflow function below takes `height`, the rotor's height above the ground in m (the
 * ground-effect option; NAN, or the option off: out of ground effect). */

typedef struct {
    double thrust, torque, v_i, U_P, CdR, lambda_axial, stalled_fraction, domega_dt;
} ArRotorOut;

/* T N, Q N m and the stalled span fraction at inflow U_P (eqs. 1-11) */
int ar_rotor_thrust_torque(const ArTables *t, ArWork *wk, const ArRotor *r, double U_P, double omega,
                           double theta, double rho, double mu, double *T, double *Q, double *stalled);
/* v_i m/s of the rotor's inflow model (Rotor.induced_velocity) */
int ar_rotor_induced(const ArTables *t, ArWork *wk, const ArRotor *r, double V_c, double omega,
                     double theta, double rho, double mu, double weight, double height, double *v_i);
/* Warm start of the momentum inflow (state carried by a caller from one evaluation to the next, e.g.
 * along a trajectory): the previous root v_i and the residual's slope there; the counters report how
 * many solves took the warm (secant) and the cold (bracketed Chandrupatla) route.  Initialise with
 * v_i = NAN (cold start), slope = 0. */
typedef struct { double v_i, slope; long n_warm, n_cold; } ArInflowGuess;

/* v_i like ar_rotor_induced; with guess != NULL the momentum root is searched from guess->v_i first
 * (secant, same termination tolerance) and the bracketed solve is the fallback; guess is updated.
 * T, Q (may be NULL): the thrust and torque at the returned v_i when the solve evaluated them there,
 * NAN otherwise (paper inflow, cold solve). */
int ar_rotor_inflow(const ArTables *t, ArWork *wk, const ArRotor *r, double V_c, double omega,
                    double theta, double rho, double mu, double weight, double height,
                    ArInflowGuess *guess, double *v_i, double *T, double *Q);
/* Rotor.loads: T, Q and v_i (DescentModel.rates' needs), with an optional warm start */
int ar_rotor_loads(const ArTables *t, ArWork *wk, const ArRotor *r, double V_c, double omega,
                   double theta, double rho, double mu, double weight, double height,
                   ArInflowGuess *guess, double *T, double *Q, double *v_i);
/* every output of Rotor.performance at (V_c, omega, theta, rho, mu, weight) */
int ar_rotor_performance(const ArTables *t, ArWork *wk, const ArRotor *r, double V_c, double omega,
                         double theta, double rho, double mu, double weight, double height,
                         ArRotorOut *out);
/* ar_rotor_performance with an optional warm start of the momentum inflow (guess may be NULL) */
int ar_rotor_performance_from(const ArTables *t, ArWork *wk, const ArRotor *r, double V_c, double omega,
                              double theta, double rho, double mu, double weight, double height,
                              ArInflowGuess *guess, ArRotorOut *out);
/* the same with v_i given (a dynamic-inflow state) instead of the model's quasi-steady value */
int ar_rotor_performance_at(const ArTables *t, ArWork *wk, const ArRotor *r, double V_c, double omega,
                            double theta, double rho, double mu, double v_i, ArRotorOut *out);
/* Rotor.dynamic_inflow_rate: T, Q at U_P = V_c - v_i and d v_i/dt towards the model's quasi-steady
 * v_i at that thrust (one-state dynamic inflow) */
int ar_rotor_dynamic_inflow(const ArTables *t, ArWork *wk, const ArRotor *r, double V_c, double v_i,
                            double omega, double theta, double rho, double mu, double weight,
                            double height, double *T, double *Q, double *dvi_dt);
/* d omega/dt = Q / I_rotor (eq. 19, the generated arx_rotor_derived) */
double ar_rotor_spin_rate(ArWork *wk, const ArRotor *r, double Q);
/* check the rotor inputs like the rotor FMU (finite, rho, mu > 0, weight >= 0, |theta| <= 30 deg) */
int ar_rotor_check_inputs(double V_c, double omega, double theta, double rho, double mu, double weight,
                          char *err, size_t n_err);

typedef struct { double rho, T, p, mu, a, g; } ArAtmosphereOut;

/* atmosphere model AR_ATM_THESIS / AR_ATM_ISA at height h (AR_EINPUT outside its range) */
int ar_atmosphere(const ArTables *t, ArWork *wk, int model, double h, ArAtmosphereOut *out,
                  char *err, size_t n_err);
/* the same without the range check (Atmosphere.rho_mu_g(check=False): the end rows are extrapolated) */
int ar_atmosphere_unchecked(const ArTables *t, ArWork *wk, int model, double h, ArAtmosphereOut *out);
/* an ISA+dT day in place on a lookup's result (pressure and g kept; rho, T, p, mu, a at T + dT):
 * atmosphere.temperature_offset, a no-op for dT = 0 */
int ar_atmosphere_offset_day(ArWork *wk, double dT, ArAtmosphereOut *o);
double ar_atmosphere_h_min(int model);
double ar_atmosphere_h_max(int model);

/* stage drag area Cd_stage(L/D) pi D^2/4 (m2), eq. 14 */
double ar_stage_drag_area(ArWork *wk, double length, double diameter);
/* D_stage N (eq. 14) and a_v m/s2 (eq. 16) */
void ar_body(ArWork *wk, double thrust, double rho, double v, double mass, double g, double CdA,
             double *drag, double *a_v);

/* the wind (physics/wind.py) at height h: kind AR_WIND_KIND_*, p = (w_ref m/s, h_ref m, alpha, h_top m
 * (INFINITY: no cap), z0 m, direction it blows from deg); the table (kind AR_WIND_KIND_TABLE): n_rows
 * rows of (h m, wind_u, wind_v m/s), h increasing.  (u, v) m/s towards east / north. */
#define AR_WIND_KIND_NONE 0
#define AR_WIND_KIND_CONSTANT 1
#define AR_WIND_KIND_POWER_LAW 2
#define AR_WIND_KIND_LOG 3
#define AR_WIND_KIND_TABLE 4
int ar_wind(ArWork *wk, int kind, const double p[6], int n_rows, const double *table, double h,
            double *u, double *v);
/* Cd_n L D of the stage, m2 (body.crossflow_drag_area) */
double ar_crossflow_area(ArWork *wk, double length, double diameter);
/* body.horizontal_acceleration: (a_x, a_y) m/s2 and the cross-flow drag (D_x, D_y) N */
void ar_horizontal(ArWork *wk, double rho, double vx, double vy, double wu, double wv, double CdnA, double mass,
                   double Hx, double Hy, double *ax, double *ay, double *Dx, double *Dy);

/* ------------------------------------------------------------- the equations of motion */
/* The translation-only descent's rates and output row, generated from autorotation.physics.equations
 * (native/eom_expressions.py: arx_eom_rates, arx_eom_outputs); the fields in the order of the
 * generated functions' inputs.  The caller solves the rotor first (ar_rotor_loads, _dynamic_inflow,
 * the oblique rotor) and passes its loads; deployed 0 masks every rotor load and rate. */
/* the height the air and the rotor are evaluated at, max(h, 0) m (equations.ground_height) */
double ar_eom_ground(ArWork *wk, double h);
/* the assembly before the rotor's solve (equations.rotor_inputs): the weight m g N and the rotor's
 * height above the ground h_air + rotor_height m (rotor_height NAN without the ground effect) */
int ar_eom_rotor_inputs(ArWork *wk, double h_air, double g, double mass, double rotor_height, double *weight,
                        double *height);
typedef struct {
    double v, v_x, v_y;            /* m/s: descent speed (down), horizontal velocity east / north */
    double T, Q, F_x, F_y;         /* the rotor's thrust N, torque N m, in-plane hub force N */
    double vi_lag_rate;            /* the dynamic inflow's d v_i/dt m/s2 (0: quasi-steady inflow) */
    double rho, g, wind_u, wind_v; /* the air at h: kg/m3, m/s2, m/s */
    double mass, inertia, drag_area, crossflow_area; /* kg, kg m2, Cd A m2, Cd_n A m2 */
    double deployed;               /* 1 deployed, 0 stowed */
} ArEomIn;
#define AR_EOM_N_RATES 10 /* dh/dt, dv/dt, d omega/dt, d v_i/dt, dx/dt, dy/dt, dv_x/dt, dv_y/dt, a_v, D_stage */
int ar_eom_rates(ArWork *wk, const ArEomIn *in, double out[AR_EOM_N_RATES]);

typedef struct {
    double t, h, v, omega, x, y, v_x, v_y, theta, deployed; /* s, the state, rad, 1/0 */
    double rho, mu, g, wind_u, wind_v;                      /* the air at the clamped h */
    double T, Q, v_i, U_P, CdR, lambda_axial, stalled_fraction; /* the rotor's performance */
    double mass, inertia, drag_area;
} ArEomRowIn;
/* one row of the output table (physics.equations.OUTPUT_CHANNELS, AR_DESCENT_N_COLS doubles) */
int ar_eom_outputs(ArWork *wk, const ArEomRowIn *in, double *row);

/* numpy's pairwise summation (np.add.reduce on a contiguous axis), so sums agree to the last bit
 * with the numpy reference when the terms do */
double ar_pairwise_sum(const double *a, int n);

/* scipy.optimize.brentq: a root of f(ctx, x) on [xa, xb] with f(xa) f(xb) <= 0, to xtol + rtol |x|
 * (the body FMU's touchdown and the fast path's flare/touchdown events) */
double ar_brentq(double (*f)(void *ctx, double x), void *ctx, double xa, double xb, double xtol, double rtol);

/* LU factorisation with partial pivoting of the n x n matrix a (row i at a + i lda) in place; 0 if
 * singular (the Rosenbrock steps' W matrices, ar_integrators.c and c6/ar_six_dof_ros.c) */
int ar_lu(int n, double *a, int lda, int *piv);
/* solve (LU) x = b in place with ar_lu's factors and pivots */
void ar_lu_solve(int n, const double *a, int lda, const int *piv, double *b);

/* evaluate a casadi-generated function (ar_generated.h) on scalar or pointer inputs and outputs through
 * the work area (for glue outside ar_model.c); nonzero on failure */
typedef int (*ArGeneratedFn)(const double **arg, double **res, long long int *iw, double *w, int mem);
int ar_call_generated(ArGeneratedFn f, ArWork *wk, const double *const *in, int n_in, double *const *out,
                      int n_out);

/* scipy.optimize.elementwise.find_root's Chandrupatla iteration on the bracket (x1, f1), (x2, f2) of
 * opposite signs for f(ctx, x), to |x| AR_MOMENTUM_XRTOL + AR_MOMENTUM_XATOL (the momentum inflow's
 * solver, shared with the oblique rotor); *failed is checked after every evaluation */
double ar_chandrupatla(double (*f)(void *ctx, double x), void *ctx, const int *failed, double x1, double f1,
                       double x2, double f2, int *status);
/* the warm start of the momentum inflow (ar_rotor_inflow's): a secant iteration for the root of f from
 * g->v_i (slope g->slope, updated) to the same termination as ar_chandrupatla, at most 8 evaluations;
 * 1 with the root in *root, 0 if it does not converge (or leaves v_i >= 0 unless allow_negative) */
int ar_secant(double (*f)(void *ctx, double x), void *ctx, const int *failed, int allow_negative,
              ArInflowGuess *g, double *root);
/* Rotor.momentum_area (A, or with tip loss A times Prandtl's mean F) at inflow U_P; NAN on failure */
double ar_rotor_momentum_area(ArWork *wk, const ArRotor *r, double U_P, double omega);
/* the ground-effect factor at `height` (1: option off or height NAN) */
double ar_rotor_ground_factor(ArWork *wk, const ArRotor *r, double height);
/* v_h = sqrt(max(T, 0) / (2 rho A)), eq. 23 (the generated arx_hover) */
double ar_hover_induced_velocity(ArWork *wk, double T, double rho, double area);

#ifdef __cplusplus
}
#endif
#endif
