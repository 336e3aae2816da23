/* autorotation native kernel: the descent scenario integrated in C (compiled fast path).
 *
 * The state y = (h m, v m/s, omega rad/s[, v_i, x, y, v_x, v_y]) obeys the descent's equations of
 * motion, generated from autorotation.physics.equations (arx_eom_*, called through ar_flight.c)
 * after the rotor's solve (ar_model.c; ar_descent_model.c gathers the inputs in DescentModel.rates'
 * order).  The hand-written files hold numerical methods only, one concern each: ar_integrators.c
 * the Dormand-Prince 5(4) pair with its free 4th-order dense output (the tableau, error estimate,
 * step control and initial step of scipy.integrate.RK45 / solve_ivp; Hairer, Norsett & Wanner,
 * Solving ODEs I, sec. II.4-II.6), the Rosenbrock-W method ROS34PW2 (Rang & Angermann 2005; Hairer
 * & Wanner, Solving ODEs II, sec. IV.7; its step in ar_ros_step.c) with a forward-difference
 * Jacobian of the same rates and a cubic Hermite dense output, the automatic switch between the two (AR_METHOD_AUTO: ROS34PW2 where
 * the RK45 step is set by stability) and the events (flare at h = h_flare and touchdown at h = 0
 * located on the dense output by Brent's method to 4 eps, as solve_ivp does); ar_descent.c the
 * segments (deployment at t_deploy as a segment end, the flare); ar_table.c the output table sampled
 * like simulate_descent (evaluated alongside the integration on a worker thread); ar_kept.c the
 * kept steps of descent.fmu; ar_batch.c the batch loop over designs on worker threads.
 */
#ifndef AR_DESCENT_H
#define AR_DESCENT_H

#include "ar_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* columns of the output table: the keys of DescentModel.outputs, in its order */
#define AR_DESCENT_N_COLS 26
#define AR_DESCENT_COLUMNS "t h v a_v g_load omega a_ang thrust torque v_i U_P CdR lambda_axial " \
                           "stalled_fraction theta rho mu g stage_drag deployed x y v_x v_y wind_u wind_v"

/* wind profiles of ArScenario.wind_kind (physics/wind.py; AR_WIND_NONE: still air, no horizontal
 * states unless the start has a horizontal velocity) */
#define AR_WIND_NONE 0
#define AR_WIND_CONSTANT 1
#define AR_WIND_POWER_LAW 2
#define AR_WIND_LOG 3
#define AR_WIND_TABLE 4

typedef struct {
    double h0, v0, t_deploy;       /* m, m/s, s */
    int flare;                     /* 1: theta -> theta_flare once h < h_flare */
    double h_flare, theta_flare;   /* m, rad */
    int atmosphere;                /* AR_ATM_THESIS or AR_ATM_ISA */
    double stage_mass, drag_area;  /* kg, Cd_stage A_base m2 */
    double rtol, atol;             /* error control of the integrator */
    double output_dt;              /* s, > 0: output table spacing; <= 0: no table */
    double t_max;                  /* s after deployment: give up (as simulate_descent's 1e5 s) */
    int table_threads;             /* >= 2: a worker thread evaluates the table's rows alongside the
                                      integration (then it and this thread share the rest); <= 1:
                                      this thread, after the integration */
    double temperature_offset;     /* K: an ISA+dT day on the atmosphere model (0: the model) */
    double mass_factor;            /* total mass = (stage_mass + recovery mass) x mass_factor */
    /* inflow options of Scenario (applied to the rotor by ar_rotor_set_options) */
    int tip_loss;                  /* Prandtl's tip loss in the momentum balance */
    double induced_power_factor;   /* kappa of the johnson inflow, [1, 2] */
    int ground_effect;             /* Cheeseman-Bennett factor at z = max(h, 0) + rotor_height */
    double rotor_height;           /* m, rotor disk above the stage's lowest point */
    int dynamic_inflow;            /* v_i a 4th state (one-state dynamic inflow), 0 at deployment */
    int method;                    /* the integrator: AR_METHOD_RK45, _ROS34PW2 or _AUTO */
    int mass_model;                /* AR_MASS_THESIS (0: the rotor's own m_recovery, inertia) or
                                      AR_MASS_STRUCTURAL (ar_rotor_structure with `structure`) */
    double structure[6];           /* BladeStructure.mass_parameters(): rho_core, rho_skin kg/m3, t/c,
                                      t_s m, k_A, k_P */
    double blade_tip_loss;         /* the blade tip-loss factor B (ar_rotor_set_blade_tip_loss), 1: off */
    /* horizontal motion (Scenario.wind, vx0_m_s, vy0_m_s): with horizontal = 1 the state grows by
       (x, y, v_x, v_y), m east / north of the start and m/s */
    int horizontal;
    int wind_kind;                 /* AR_WIND_* */
    double wind_ref, wind_h_ref, wind_alpha, wind_h_top, wind_z0, wind_direction; /* m/s, m, 1, m (INF: no
                                      cap), m, deg (where it blows from) */
    int wind_n;                    /* AR_WIND_TABLE: rows of wind_table (h m, wind_u, wind_v m/s), h increasing */
    const double *wind_table;
    double crossflow_area;         /* Cd_n L D of the stage, m2 */
    double vx0, vy0;               /* m/s east / north at the start */
    int n_psi, gradient;           /* the rotor in oblique flow (ar_oblique.h): azimuths, AR_GRADIENT_* */
    /* a collective-pitch schedule after the flare event (replaces theta_flare; AR_SCHEDULE_NONE: off):
       theta piecewise linear through schedule_n rows (x, theta rad) of `schedule`, x strictly
       increasing, held at the end values outside, against x = the time since the flare start (s) or
       the height (m) */
    int schedule_kind;             /* AR_SCHEDULE_* */
    int schedule_n;
    const double *schedule;
    long max_steps;                /* the integrator's step budget (<= 0: AR_MAX_STEPS); exceeded: AR_ENUMERIC */
} ArScenario;

#define AR_SCHEDULE_NONE 0
#define AR_SCHEDULE_TIME 1   /* x = t - t_flare, s */
#define AR_SCHEDULE_HEIGHT 2 /* x = h, m */
#define AR_MAX_STEPS 5000000L

/* integrators of ar_descent_run */
#define AR_METHOD_RK45 0     /* Dormand-Prince 5(4), scipy's RK45 to the bit */
#define AR_METHOD_ROS34PW2 1 /* ROS34PW2, order 3(2) L-stable Rosenbrock-W (Rang & Angermann 2005) */
#define AR_METHOD_AUTO 2     /* RK45, switched to ROS34PW2 where the steps are set by stability */

typedef struct {
    int status;                    /* AR_OK, AR_EINPUT, AR_ENUMERIC */
    char message[256];
    int landed, flared;
    double flare_time;             /* s (NAN without a flare) */
    long n_rhs, n_steps, n_rejected, n_warm, n_cold;
    long n_steps_stiff;            /* accepted steps taken by ROS34PW2 */
    /* summary (also without a table) */
    double deploy_time, deploy_height, deploy_speed, touchdown_time, touchdown_speed, omega_touchdown;
    double max_decel_steps;        /* max a_v over the starts of the accepted deployed steps */
    double total_mass;
    /* output table: n_rows x AR_DESCENT_N_COLS, row-major, malloc'ed (free with ar_descent_free) */
    int n_rows;
    double *table;
    /* the mass model's figures used by the descent: blade mass (all blades) kg, recovery mass kg,
       rotor inertia kg m2 */
    double blade_mass, recovery_mass, inertia;
    /* the landing point (m east / north of the start) and the horizontal velocity there (m/s) */
    double landing_x, landing_y, touchdown_vx, touchdown_vy;
} ArDescentResult;

/* one descent of rotor r (deployed with pitch theta) through scenario s */
int ar_descent_run(const ArTables *t, ArWork *wk, const ArRotor *r, double theta, const ArScenario *s,
                   ArDescentResult *out);
void ar_descent_free(ArDescentResult *out);
/* the scenario's free fall only, rotor stowed, from (h0, v0) to t_deploy or the ground (the 6-DOF
 * descent's first phase, simulation/six_dof_compiled.py): the state at its end in touchdown_time,
 * touchdown_speed, omega_touchdown, landing_x/y, touchdown_vx/vy; landed if it reached the ground;
 * no table */
int ar_descent_stowed(const ArTables *t, ArWork *wk, const ArRotor *r, const ArScenario *s, ArDescentResult *out);

/* The descent kept for sampling at any time (descent.fmu): ar_descent_run_kept runs as ar_descent_run
 * and, when it succeeds, keeps in *kept (else NULL) its accepted steps' dense output, its segments
 * (deployment, flare, touchdown) and its model, with copies of r (with the scenario's options) and s.
 * ar_descent_kept_row writes the row of the output table (AR_DESCENT_COLUMNS, as the table's rows:
 * DescentModel.outputs at the dense output's state) at any t in [0, ar_descent_kept_end(kept)], the
 * end of the run (its touchdown); at an event's instant, the state after the event.  AR_OK, or
 * AR_EINPUT for t outside.  The tables t and the work area wk passed to the run (and the scenario's
 * wind_table and pitch schedule, if any) must outlive kept; free it with ar_descent_kept_free. */
typedef struct ArDescentKept ArDescentKept;
int ar_descent_run_kept(const ArTables *t, ArWork *wk, const ArRotor *r, double theta, const ArScenario *s,
                        ArDescentResult *out, ArDescentKept **kept);
int ar_descent_kept_row(ArDescentKept *kept, double t, double *row);
double ar_descent_kept_end(const ArDescentKept *kept);
void ar_descent_kept_free(ArDescentKept *kept);

/* n designs (nb, R, c, theta arrays), same root cut-out, sections, inflow and scenario, on n_threads
 * threads (each its own work area); summary rows of AR_BATCH_N_COLS doubles per design: */
#define AR_BATCH_N_COLS 14
#define AR_BATCH_COLUMNS "touchdown_time_s touchdown_speed_m_s omega_touchdown_rad_s deploy_height_m " \
                         "deploy_speed_m_s max_decel_m_s2 total_mass_kg status n_rhs landed " \
                         "landing_x_m landing_y_m touchdown_vx_m_s touchdown_vy_m_s"
int ar_descent_batch(const ArTables *t, int n, const double *nb, const double *radius, const double *chord,
                     const double *theta, double root_cutout, int n_sections, int inflow,
                     const ArScenario *s, int n_threads, double *summary);
/* the same with a scenario per design (scenarios[i], each with output_dt <= 0 and table_threads 1) */
int ar_descent_batch_scenarios(const ArTables *t, int n, const double *nb, const double *radius,
                               const double *chord, const double *theta, double root_cutout, int n_sections,
                               int inflow, const ArScenario *scenarios, int n_threads, double *summary);

#ifdef __cplusplus
}
#endif
#endif
