/* autorotation native kernel, private to the compiled descent (ar_descent*.c, ar_integrators.c,
 * ar_table.c, ar_kept.c, ar_batch.c): the state layout and the structs the files share (Model, Step,
 * Solver, Segment, Steps, Table).  Not installed, not part of the API (ar_descent.h). */
#ifndef AR_DESCENT_INTERNAL_H
#define AR_DESCENT_INTERNAL_H

#include "ar_descent.h"
#include "ar_oblique.h"

#if !defined(_WIN32) && !defined(AR_NO_THREADS) /* AR_NO_THREADS: descent.fmu, one thread */
#include <pthread.h>
#define AR_THREADS 1
#endif


/* y = (h, v, omega, v_i, x, y, v_x, v_y, tau): v_i is the dynamic-inflow state, 0 with a zero rate
 * without the option, (x, y, v_x, v_y) the horizontal states (m east / north of the start, m/s), 0 with
 * zero rates in still air, and tau the clock of a time schedule of the pitch (ArScenario.schedule_kind
 * AR_SCHEDULE_TIME: the time since the flare start, rate 1 after the flare, else 0 with a zero rate):
 * time as a state keeps the rates autonomous, so both integrators and the dense output carry it
 * exactly (it is linear) and need no stage times; a state that is off adds nothing to the error norms,
 * whose mean runs over the Model's active states only (in still air: h, v, omega, as before the
 * horizontal states; tau never: it is exact) */
#define NY 9
#define IX 4 /* index of x; y, v_x, v_y follow */
#define IT 8 /* index of tau */

/* -------------------------------------------------------------------------------- the model */
typedef struct {
    const ArTables *t;
    ArWork *wk;
    const ArRotor *r;              /* the caller's rotor with the scenario's inflow options */
    const ArScenario *s;
    double mass, theta;
    int deployed;
    int scheduled;                 /* 1 after the flare with a pitch schedule: theta = schedule_theta(y) */
    int ny;                        /* states in the error norms (the n_active of active[]) */
    int active[NY];                /* their indices, in increasing order */
    int on[NY];                    /* 1 for an active state */
    double wind_p[6];              /* ar_wind's parameters of the scenario's profile */
    ArInflowGuess guess;
    ArInflowGuess oguess;          /* the oblique rotor's warm start in the table rows (the rates use guess) */
    long nfev;
    int failed;
} Model;


/* the model's rates f (NY) at y (ar_descent_model.c): the generated equations of motion after the
 * rotor's solve; sets m->failed on a failure */
void ard_rates(Model *m, const double *y, double *f);
/* one row of the output table at (t, y) with pitch theta (ar_descent_model.c) */
int ard_output_row(Model *m, double t, const double *y, double theta, int deployed, double *row);
/* the scheduled pitch at state y (ArScenario.schedule) */
double ard_schedule_theta(const ArScenario *s, const double *y);

/* -------------------------------------------------------------------- integration (ar_integrators.c) */
typedef struct { double t_old, h, y_old[NY], Q[NY][4]; } Step; /* one step's dense output */

typedef struct {
    double t, y[NY], f[NY], h_abs;
    int method;                    /* AR_METHOD_RK45, AR_METHOD_ROS34PW2 or AR_METHOD_AUTO */
    long n_accepted;               /* accepted steps of this segment (Rodas4's predictive control) */
    double h_acc, err_acc;         /* the last accepted step and its error norm (ROS34PW2) */
    double rho;                    /* spectral radius estimate of the Jacobian at the last step, 1/s */
    int stiff, n_hint;             /* AR_METHOD_AUTO: ROS34PW2 is on; steps in a row hinting a switch */
    Step last;
} Solver;

typedef struct {
    double t0, t1, y0[NY], y1[NY], theta;
    int deployed, touchdown;       /* touchdown: the segment ended on the ground */
    int scheduled;                 /* theta from the pitch schedule (Model.scheduled), not `theta` */
    long k0, k1;                   /* its steps in the store */
} Segment;

struct Table;
typedef struct {
    Step *steps;
    long n, cap;
    struct Table *table;           /* the table evaluated alongside (push_step tells it), or NULL */
} Steps;

/* y at t on a step's dense output */
void ard_dense(const Step *st, double t, double *y);
/* Integrate one segment from (S->t, S->y) to t_bound with the terminal events h = 0 and, if
 * flare_level is finite, h = flare_level; returns 0 at t_bound, 1 touchdown, 2 flare, -1 failure */
int ard_segment(Model *m, Solver *S, double t_bound, double flare_level, Steps *store, ArDescentResult *out,
                int track_decel);
/* out's status and message (msg a format with one %g / %f of t) */
void ard_fail(ArDescentResult *out, int status, const char *msg, double t);

/* --------------------------------------------------------------------------- the table (ar_table.c) */
#define AR_TABLE_CHUNK 256
typedef struct Table {
    Model proto;                 /* the model; each thread its own work area and inflow guess */
    Segment *seg;                /* seg[q] for q < n_open: t0, y0, theta, deployed, k0; for q < n_closed
                                    also t1, y1, k1, touchdown */
    int n_open, n_closed;
    Steps *store;                /* steps [0, k_done) are final; the integration has reached t_done */
    long k_done;
    double t_done, dt;
    int finished;                /* 0 integrating, 1 done, -1 failed or abandoned */
    long n_claimed;              /* chunks taken so far (in order) */
    long n_chunks;               /* once finished: chunks of the table */
    double *rows;                /* the worker's rows, at their place in the table */
    long cap;                    /* rows the worker's buffer holds */
    long *mine, n_mine, cap_mine; /* the chunks the worker evaluated */
    int status, worker;          /* the worker's AR_OK / AR_ENUMERIC; 1 if it runs */
    int waiting;                 /* the worker sleeps on cv until t_done passes t_wanted (a grid row's
                                    time) or, t_wanted infinite, a segment opens, closes or all ends */
    double t_wanted;
#ifdef AR_THREADS
    pthread_mutex_t mu;
    pthread_cond_t cv;
    pthread_t thread;
#endif
} Table;

/* append a step to the store (and tell the table); 0 when out of memory */
int ard_push_step(Steps *s, const Step *st, double t_done);
/* a segment starts (closing 0) or ends (1) */
void ard_table_segment(Table *tb, int closing);
void ard_table_start(Table *tb, const Model *m, Segment *seg, Steps *store, double dt);
int ard_table_finish(Table *tb, int n_seg, int ok, ArDescentResult *out);

/* ----------------------------------------------------------------------- the kept descent (ar_kept.c) */
struct ArDescentKept { Model m; ArRotor rotor; ArScenario s; Steps store; Segment seg[3]; int n_seg; };
/* the run's steps, segments and model (with its own rotor and scenario) move into *kept */
void ard_keep_descent(ArDescentKept **kept, const Model *m, const ArRotor *rotor, const ArScenario *s,
                      Steps *store, const Segment *seg, int n_seg, ArDescentResult *out);
/* the descent (ar_descent.c), its steps kept if kept is not NULL; stowed_only: the free fall only */
int ard_run(const ArTables *t, ArWork *wk, const ArRotor *r, double theta, const ArScenario *s,
            ArDescentResult *out, ArDescentKept **kept, int stowed_only);

#endif
