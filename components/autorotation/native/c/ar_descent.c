/* autorotation native kernel: one descent integrated in C (see ar_descent.h): the scenario's checks,
 * the segments (free fall, deployed, after the flare) and the summary.  No physics formula is written
 * here: the rates are the generated equations of motion (ar_descent_model.c). */
#include "ar_descent_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int ard_run(const ArTables *t, ArWork *wk, const ArRotor *r, double theta, const ArScenario *s,
               ArDescentResult *out, ArDescentKept **kept, int stowed_only) {
    Model m;
    ArRotor rotor = *r;
    Solver S;
    Steps store = {NULL, 0, 0, NULL};
    Segment seg[3];
    Table tb;
    int n_seg = 0, code, want_table = s->output_dt > 0., flare_pending, table_open = 0;
    double t_end;
    memset(out, 0, sizeof *out);
    memset(&m, 0, sizeof m);
    memset(&S, 0, sizeof S);
    out->flare_time = NAN;
    out->max_decel_steps = -INFINITY;
    m.t = t; m.wk = wk; m.r = &rotor; m.s = s;
    if (ar_rotor_set_options(&rotor, s->tip_loss, s->induced_power_factor, s->ground_effect, out->message,
                             sizeof out->message) != AR_OK) {
        out->status = AR_EINPUT;
        goto done;
    }
    if (s->blade_tip_loss != 1.0 && ar_rotor_set_blade_tip_loss(&rotor, wk, s->blade_tip_loss, out->message,
                                                                 sizeof out->message) != AR_OK) {
        out->status = AR_EINPUT;
        goto done;
    }
    if (s->mass_model == AR_MASS_STRUCTURAL) {
        int st = ar_rotor_structure(&rotor, wk, s->structure, out->message, sizeof out->message);
        if (st != AR_OK) {
            if (st == AR_ENUMERIC) ard_fail(out, AR_ENUMERIC, "the structural mass model failed (%g)", 0.);
            out->status = st;
            goto done;
        }
    } else if (s->mass_model != AR_MASS_THESIS) {
        ard_fail(out, AR_EINPUT, "mass_model must be 0 (thesis) or 1 (structural), got %g", (double)s->mass_model);
        goto done;
    }
    out->blade_mass = rotor.m_rot; out->recovery_mass = rotor.m_recovery; out->inertia = rotor.inertia;
    m.mass = (s->stage_mass + rotor.m_recovery) * s->mass_factor; /* DescentModel.mass_kg */
    m.guess.v_i = NAN;
    m.oguess.v_i = NAN;
    out->total_mass = m.mass;
    if (s->method != AR_METHOD_RK45 && s->method != AR_METHOD_ROS34PW2 && s->method != AR_METHOD_AUTO) {
        ard_fail(out, AR_EINPUT, "method must be 0 (rk45), 1 (ros34pw2) or 2 (auto), got %g", (double)s->method);
        return out->status;
    }
    {
        int i;
        for (i = 0; i < NY; ++i) /* tau (IT) never: it is exact */
            m.on[i] = i < 3 || (i == 3 && s->dynamic_inflow) || (i >= IX && i < IT && s->horizontal);
        m.ny = 0;
        for (i = 0; i < NY; ++i) if (m.on[i]) m.active[m.ny++] = i;
    }
    m.wind_p[0] = s->wind_ref; m.wind_p[1] = s->wind_h_ref; m.wind_p[2] = s->wind_alpha;
    m.wind_p[3] = s->wind_h_top; m.wind_p[4] = s->wind_z0; m.wind_p[5] = s->wind_direction;
    if (s->horizontal && (ar_oblique_check(s->n_psi, s->gradient, 0., out->message, sizeof out->message) != AR_OK
                          || s->dynamic_inflow)) {
        if (s->dynamic_inflow) ard_fail(out, AR_EINPUT, "no dynamic inflow with horizontal motion (%g)", 0.);
        out->status = AR_EINPUT;
        goto done;
    }
    if (s->horizontal && (s->wind_kind < AR_WIND_NONE || s->wind_kind > AR_WIND_TABLE
                          || (s->wind_kind == AR_WIND_TABLE && (s->wind_n < 1 || !s->wind_table))
                          || !(s->crossflow_area >= 0.))) {
        ard_fail(out, AR_EINPUT, "bad wind or cross-flow parameters (kind %g)", (double)s->wind_kind);
        goto done;
    }
    if (s->schedule_kind != AR_SCHEDULE_NONE) {
        int i, ok = (s->schedule_kind == AR_SCHEDULE_TIME || s->schedule_kind == AR_SCHEDULE_HEIGHT)
                    && s->schedule_n >= 1 && s->schedule && s->flare;
        for (i = 0; ok && i < s->schedule_n; ++i)
            ok = isfinite(s->schedule[2 * i]) && isfinite(s->schedule[2 * i + 1])
                 && (i == 0 || s->schedule[2 * i] > s->schedule[2 * i - 2]);
        if (!ok) {
            ard_fail(out, AR_EINPUT, "bad pitch schedule (kind %g): it needs a flare and rows (x, theta) of "
                                 "finite numbers, x strictly increasing", (double)s->schedule_kind);
            goto done;
        }
    }
    S.method = s->method;
    if (want_table) { ard_table_start(&tb, &m, seg, &store, s->output_dt); table_open = 1; }
    S.t = 0.;
    S.y[0] = s->h0; S.y[1] = s->v0; S.y[2] = 0.; S.y[3] = 0.;
    S.y[IX] = 0.; S.y[IX + 1] = 0.; S.y[IX + 2] = s->horizontal ? s->vx0 : 0.; S.y[IX + 3] = s->horizontal ? s->vy0 : 0.;

    out->deploy_time = 0.; out->deploy_height = s->h0; out->deploy_speed = s->v0;
    /* phase 1: free fall, rotor stowed, up to t_deploy (or the ground) */
    if (s->t_deploy > 0) {
        m.deployed = 0;
        m.theta = theta;
        seg[0].t0 = 0.; memcpy(seg[0].y0, S.y, sizeof S.y); seg[0].theta = theta; seg[0].deployed = 0;
        seg[0].scheduled = 0;
        seg[0].k0 = 0;
        if (table_open) ard_table_segment(&tb, 0);
        code = ard_segment(&m, &S, s->t_deploy, NAN, (want_table || kept) ? &store : NULL, out, 0);
        if (code < 0) goto done;
        seg[0].t1 = S.t; memcpy(seg[0].y1, S.y, sizeof S.y); seg[0].k1 = store.n; seg[0].touchdown = code == 1;
        n_seg = 1;
        if (table_open) ard_table_segment(&tb, 1);
        out->landed = code == 1;
        out->deploy_time = S.t; out->deploy_height = S.y[0]; out->deploy_speed = S.y[1];
    }
    if (stowed_only) { /* ar_descent_stowed: the state at the free fall's end */
        out->touchdown_time = S.t; out->touchdown_speed = S.y[1]; out->omega_touchdown = S.y[2];
        out->landing_x = S.y[IX]; out->landing_y = S.y[IX + 1];
        out->touchdown_vx = S.y[IX + 2]; out->touchdown_vy = S.y[IX + 3];
        goto done;
    }
    /* phase 2 (and 3): deployed, optional flare */
    m.deployed = 1;
    m.theta = theta;
    t_end = S.t + s->t_max;
    flare_pending = s->flare;
    while (!out->landed) {
        double level = (flare_pending && S.y[0] > s->h_flare) ? s->h_flare : NAN;
        Segment *sg = seg + n_seg;
        if (n_seg >= 3) { ard_fail(out, AR_ENUMERIC, "too many segments at t = %.3f s", S.t); goto done; }
        if (!isfinite(level)) flare_pending = 0;
        sg->t0 = S.t; memcpy(sg->y0, S.y, sizeof S.y); sg->theta = m.theta; sg->deployed = 1; sg->k0 = store.n;
        sg->scheduled = m.scheduled;
        if (table_open) ard_table_segment(&tb, 0);
        m.guess.v_i = NAN;
        code = ard_segment(&m, &S, t_end, level, (want_table || kept) ? &store : NULL, out, 1);
        if (code < 0) goto done;
        sg->t1 = S.t; memcpy(sg->y1, S.y, sizeof S.y); sg->k1 = store.n; sg->touchdown = code == 1;
        ++n_seg;
        if (table_open) ard_table_segment(&tb, 1);
        if (code == 0) { ard_fail(out, AR_ENUMERIC, "the descent did not reach the ground within %g s", s->t_max); goto done; }
        if (code == 1) out->landed = 1;
        else { /* the flare: theta switches at h = h_flare */
            out->flared = 1;
            out->flare_time = S.t;
            flare_pending = 0;
            if (s->schedule_kind != AR_SCHEDULE_NONE) { m.scheduled = 1; S.y[IT] = 0.; }
            else m.theta = s->theta_flare;
        }
    }
    out->touchdown_time = S.t;
    out->touchdown_speed = S.y[1];
    out->omega_touchdown = S.y[2];
    out->landing_x = S.y[IX]; out->landing_y = S.y[IX + 1];
    out->touchdown_vx = S.y[IX + 2]; out->touchdown_vy = S.y[IX + 3];
    if (table_open) {
        table_open = 0;
        if (ard_table_finish(&tb, n_seg, 1, out) != AR_OK && out->status == AR_OK)
            ard_fail(out, AR_ENUMERIC, "out of memory for the table (%g)", 0.);
    }
    if (kept && out->status == AR_OK) ard_keep_descent(kept, &m, &rotor, s, &store, seg, n_seg, out);
done:
    if (table_open) ard_table_finish(&tb, n_seg, 0, out); /* the integration failed: the worker stops */
    free(store.steps);
    out->n_rhs = m.nfev;
    out->n_warm = m.guess.n_warm;
    out->n_cold = m.guess.n_cold;
    if (out->status != AR_OK) {
        free(out->table);
        out->table = NULL;
        out->n_rows = 0;
    }
    return out->status;
}

int ar_descent_run(const ArTables *t, ArWork *wk, const ArRotor *r, double theta, const ArScenario *s,
                   ArDescentResult *out) {
    return ard_run(t, wk, r, theta, s, out, NULL, 0);
}

int ar_descent_stowed(const ArTables *t, ArWork *wk, const ArRotor *r, const ArScenario *s, ArDescentResult *out) {
    ArScenario so = *s;
    so.output_dt = 0.; /* no table */
    return ard_run(t, wk, r, 0., &so, out, NULL, 1);
}

void ar_descent_free(ArDescentResult *out) {
    if (!out) return;
    free(out->table);
    out->table = NULL;
    out->n_rows = 0;
}
