/* body.fmu: the stage in vertical flight, states h and v (model of the shared FMI layer, fmu_core.h).
 *
 * As autorotation/fmi/slaves/body_fmu.py: dh/dt = -v, dv/dt = -a_v with a_v and the stage drag from
 * the generated equations of motion (ar_eom_rates, physics/equations.py; eqs. 14 and 16), m = (stage_mass + m_recovery) mass_factor, the inputs held
 * over the step;
 * classical RK4 in equal substeps of at most dt_internal.  Touchdown: when h would cross 0 inside a
 * substep, the crossing is located on that RK4 substep (Brent's method, as scipy's brentq, on h(s)
 * of one RK4 step of length s, xtol 1e-13), h is clamped to 0, touchdown_speed and touchdown_time
 * are recorded, touched_down becomes true, and from then on the stage stays landed: h = v = 0,
 * a_v = g_load = stage_drag = 0; later steps integrate nothing.  No physics formula here.
 * Translation east / north (issue 20a; the disk held horizontal): states x, y, v_x, v_y with
 * d(v_x, v_y)/dt = (cross-flow drag + rotor_force) / m (ar_eom_rates, equations.horizontal_rates),
 * the wind inputs held over the step; the vertical states do not depend on them, so without wind the
 * (h, v) results are the axial ones bit for bit.  At touchdown landing_x, landing_y are recorded.
 * Issue 30, the inputs held over a step [t, t + H]: the thrust
 *     thrust + thrust_rate (t + H - thrust_time) + dthrust_dV_c (v(t) - thrust_V_c) + dthrust_dh (h(t) - thrust_h)
 * and the density rho + drho_dh (h(t) - rho_height).  Our Gauss-Seidel master (the rotor stepped
 * first) hands the body the rotor's thrust of the step end, evaluated at v(t) and h(t), and rho at
 * h(t): every correction vanishes.  An external tool's fixed-step master hands over the outputs as
 * they are at the communication point (libcosim, ecos: all of the step start, the rotor's evaluated
 * at the previous inputs; OMSimulator: the feedthrough updated first): connected to the rotor's
 * derivatives and evaluation point and to the atmosphere's drho_dh / h_evaluated, the body holds
 * what ours gives it, to first order in the corrections, the deployment included (the rotor's first
 * output after deploying carries its rates at omega0).  At the defaults (all derivatives 0) the held
 * values are the inputs bit for bit.
 * Issue 27, six degrees of freedom (parameter dof = 6, fmu_body6.c): the same RK4 and touchdown over
 * the rigid body's 13 states from the deployment on; dof = 3 (the default) is the above bit for bit. */
#include "fmu_core.h"
#include "fmu_model.h"
#include "fmu_body.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define V(name) (fi->d.v[VR_##name])

static int parameters(FmuInstance *fi, char *err, size_t n_err) {
    static const struct { unsigned vr; const char *name; } positive[] = {
        {VR_stage_mass, "stage_mass"}, {VR_stage_length, "stage_length"}, {VR_stage_diameter, "stage_diameter"},
        {VR_h0, "h0"}, {VR_dt_internal, "dt_internal"}};
    size_t k;
    for (k = 0; k < sizeof positive / sizeof positive[0]; ++k) {
        double x = fi->d.v[positive[k].vr];
        if (!isfinite(x) || !(x > 0)) {
            snprintf(err, n_err, "parameter %s must be finite and > 0, got %g", positive[k].name, x);
            return AR_EINPUT;
        }
    }
    if (!isfinite(V(mass_factor)) || V(mass_factor) < 0.1 || V(mass_factor) > 10.) {
        snprintf(err, n_err, "parameter mass_factor must lie in [0.1, 10], got %g", V(mass_factor));
        return AR_EINPUT;
    }
    if (!isfinite(V(v0))) { snprintf(err, n_err, "parameter v0 must be finite, got %g", V(v0)); return AR_EINPUT; }
    if (!isfinite(V(vx0)) || !isfinite(V(vy0)) || hypot(V(vx0), V(vy0)) > 500.) {
        snprintf(err, n_err, "parameters vx0, vy0 must be finite with a speed <= 500 m/s, got %g", hypot(V(vx0), V(vy0)));
        return AR_EINPUT;
    }
    fi->drag_area = ar_stage_drag_area(&fi->work, V(stage_length), V(stage_diameter));
    if (!isfinite(fi->drag_area)) {
        snprintf(err, n_err, "parameters stage_length / stage_diameter give no finite drag area");
        return AR_EINPUT;
    }
    if (V(dof) != 3 && V(dof) != 6) {
        snprintf(err, n_err, "parameter dof must be 3 or 6, got %g", V(dof));
        return AR_EINPUT;
    }
    return V(dof) == 6 ? fmu_body6_parameters(fi, err, n_err) : AR_OK;
}

static void initialize(FmuInstance *fi) {
    V(h) = V(h0);
    V(v) = V(v0);
    V(touched_down) = 0.;
    V(touchdown_speed) = V(touchdown_time) = 0.;
    V(x) = V(y) = 0.;
    V(v_x) = V(vx0);
    V(v_y) = V(vy0);
    V(landing_x) = V(landing_y) = 0.;
    V(deployment_carried) = 0.;
    fmu_body6_initialize(fi);
}

static int check_inputs(FmuInstance *fi, char *err, size_t n_err) {
    static const struct { unsigned vr; const char *name; } in[] = {
        {VR_thrust, "thrust"}, {VR_rho, "rho"}, {VR_g, "g"}, {VR_m_recovery, "m_recovery"},
        {VR_wind_u, "wind_u"}, {VR_wind_v, "wind_v"}, {VR_rotor_force_x, "rotor_force_x"},
        {VR_rotor_force_y, "rotor_force_y"}, {VR_thrust_rate, "thrust_rate"}, {VR_thrust_time, "thrust_time"},
        {VR_drho_dh, "drho_dh"}, {VR_rho_height, "rho_height"}, {VR_dthrust_dV_c, "dthrust_dV_c"},
        {VR_thrust_V_c, "thrust_V_c"}, {VR_dthrust_dh, "dthrust_dh"}, {VR_thrust_h, "thrust_h"},
        {VR_deployment_time, "deployment_time"}, {VR_hub_force_x, "hub_force_x"}, {VR_hub_force_y, "hub_force_y"},
        {VR_hub_moment_x, "hub_moment_x"}, {VR_hub_moment_y, "hub_moment_y"}, {VR_omega, "omega"},
        {VR_wind_hub_u, "wind_hub_u"}, {VR_wind_hub_v, "wind_hub_v"}};
    size_t k;
    for (k = 0; k < sizeof in / sizeof in[0]; ++k)
        if (!isfinite(fi->d.v[in[k].vr])) {
            snprintf(err, n_err, "input %s must be finite, got %g", in[k].name, fi->d.v[in[k].vr]);
            return AR_EINPUT;
        }
    if (!(V(rho) >= 0)) { snprintf(err, n_err, "input rho must be >= 0 kg/m3, got %g", V(rho)); return AR_EINPUT; }
    if (!(V(g) > 0)) { snprintf(err, n_err, "input g must be > 0 m/s2, got %g", V(g)); return AR_EINPUT; }
    if (!(V(m_recovery) >= 0)) {
        snprintf(err, n_err, "input m_recovery must be >= 0 kg, got %g", V(m_recovery));
        return AR_EINPUT;
    }
    return V(dof) == 6 ? fmu_body6_check_inputs(fi, err, n_err) : AR_OK;
}

static double crossflow_area(FmuInstance *fi) {
    return ar_crossflow_area(&fi->work, V(stage_length), V(stage_diameter));
}

static double mass(FmuInstance *fi) { return (V(stage_mass) + V(m_recovery)) * V(mass_factor); }

static int outputs(FmuInstance *fi, char *err, size_t n_err) {
    double drag = 0., a_v = 0., m;
    if (check_inputs(fi, err, n_err) != AR_OK) return AR_EINPUT;
    if (V(attitude_free) != 0) return fmu_body6_outputs(fi, err, n_err);
    m = mass(fi);
    if (V(touched_down) == 0) ar_body(&fi->work, V(thrust), V(rho), V(v), m, V(g), fi->drag_area, &drag, &a_v);
    if (!isfinite(drag) || !isfinite(a_v)) { snprintf(err, n_err, "non-finite acceleration"); return AR_ENUMERIC; }
    V(mass) = m;
    V(weight) = m * V(g);
    V(stage_drag) = drag;
    V(a_v) = a_v;
    V(g_load) = a_v / AR_G0;
    {
        double ax, ay, dx = 0., dy = 0.;
        if (V(touched_down) == 0)
            ar_horizontal(&fi->work, V(rho), V(v_x), V(v_y), V(wind_u), V(wind_v), crossflow_area(fi), m, 0., 0.,
                          &ax, &ay, &dx, &dy);
        V(crossflow_drag_x) = dx;
        V(crossflow_drag_y) = dy;
        V(air_velocity_x) = V(touched_down) == 0 ? V(wind_u) - V(v_x) : 0.;
        V(air_velocity_y) = V(touched_down) == 0 ? V(wind_v) - V(v_y) : 0.;
    }
    V(hub_air_up) = V(v); /* upright: the hub's air comes up at the descent speed */
    V(h_hub) = V(h) + V(rotor_height);
    V(h_mid) = V(h) + 0.5 * V(stage_length);
    return AR_OK;
}

#define NS 6 /* dof = 3: the states (h, v, x, y, v_x, v_y) */
#define NMAX FMU_BODY_MAX_NS

typedef FmuBodyHeld Held;
typedef void (*Rates)(FmuInstance *fi, const double *y, const Held *k, double *dy);

/* the rates of (h, v, x, y, v_x, v_y) with the inputs held: the descent's generated equations of
 * motion (ar_eom_rates, physics/equations.py) with the rotor's thrust and in-plane force as inputs
 * (deployed: the rotor FMU's outputs are 0 while it is stowed; no rotor torque, omega is not a state
 * here) */
static void rates(FmuInstance *fi, const double *y, const Held *k, double *dy) {
    ArEomIn e;
    double r[AR_EOM_N_RATES];
    int j;
    memset(&e, 0, sizeof e);
    e.v = y[1]; e.v_x = y[4]; e.v_y = y[5];
    e.T = k->thrust; e.F_x = V(rotor_force_x); e.F_y = V(rotor_force_y);
    e.rho = k->rho; e.g = V(g); e.wind_u = V(wind_u); e.wind_v = V(wind_v);
    e.mass = k->m; e.inertia = 1.; e.drag_area = fi->drag_area; e.crossflow_area = k->cna;
    e.deployed = 1.;
    if (ar_eom_rates(&fi->work, &e, r) != AR_OK) for (j = 0; j < AR_EOM_N_RATES; ++j) r[j] = NAN;
    dy[0] = r[0]; /* dh/dt */
    dy[1] = r[1]; /* dv/dt */
    dy[2] = r[4]; /* dx/dt */
    dy[3] = r[5]; /* dy/dt */
    dy[4] = r[6]; /* dv_x/dt */
    dy[5] = r[7]; /* dv_y/dt */
}

/* the number of states, their rates and the height of the stage's base of a state: translation only
 * (dof = 3, and dof = 6 before the deployment) or the rigid body (attitude_free) */
static int n_states(FmuInstance *fi) { return V(attitude_free) != 0 ? NMAX : NS; }
static Rates rates_of(FmuInstance *fi) { return V(attitude_free) != 0 ? fmu_body6_rates : rates; }
static double base_height(FmuInstance *fi, const double *y) {
    return V(attitude_free) != 0 ? fmu_body6_height(fi, y) : y[0];
}

/* one classical RK4 step of length s from y (autorotation.fmi.fmu_support.rk4 with one substep) */
static void rk4_step(FmuInstance *fi, const double *y, double s, const Held *k, double *out) {
    double k1[NMAX], k2[NMAX], k3[NMAX], k4[NMAX], t[NMAX];
    int j, n = n_states(fi);
    Rates f = rates_of(fi);
    f(fi, y, k, k1);
    for (j = 0; j < n; ++j) t[j] = y[j] + 0.5 * s * k1[j];
    f(fi, t, k, k2);
    for (j = 0; j < n; ++j) t[j] = y[j] + 0.5 * s * k2[j];
    f(fi, t, k, k3);
    for (j = 0; j < n; ++j) t[j] = y[j] + s * k3[j];
    f(fi, t, k, k4);
    for (j = 0; j < n; ++j) out[j] = y[j] + s / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
}

static double height_after(FmuInstance *fi, const double *y, double s, const Held *k) {
    double out[NMAX];
    rk4_step(fi, y, s, k, out);
    return base_height(fi, out);
}

typedef struct { FmuInstance *fi; const double *y; const Held *k; } HeightAfter;

static double height_after_ctx(void *ctx, double s) {
    const HeightAfter *c = (const HeightAfter *)ctx;
    return height_after(c->fi, c->y, s, c->k);
}

/* the substep length s in [xa, xb] at which h(s) = 0 (scipy's brentq: ar_brentq) */
static double brentq(FmuInstance *fi, const double *y, const Held *k, double xa, double xb, double xtol) {
    HeightAfter c;
    c.fi = fi; c.y = y; c.k = k;
    return ar_brentq(height_after_ctx, &c, xa, xb, xtol, 4 * 2.220446049250313e-16);
}

static int step(FmuInstance *fi, double t, double h, char *err, size_t n_err) {
    double y[NMAX], y1[NMAX], dt, tau;
    Held k;
    int n, i, j, ns;
    if (check_inputs(fi, err, n_err) != AR_OK) return AR_EINPUT;
    if (V(touched_down) != 0) return AR_OK; /* landed: nothing integrates */
    dt = fmu_rk4_substeps(h, V(dt_internal), &n);
    if (n > FMU_MAX_SUBSTEPS) {
        snprintf(err, n_err, "the step of %g s needs more than %d RK4 substeps of at most dt_internal = %g s "
                 "(the documented bound): shorten the step or raise dt_internal", h, FMU_MAX_SUBSTEPS,
                 V(dt_internal));
        return AR_EINPUT;
    }
    k.m = mass(fi);
    k.cna = crossflow_area(fi);
    /* the thrust of the step end at v(t), h(t), and rho at h(t) (the inputs themselves, bit for bit,
     * while the derivatives are 0) */
    k.thrust = V(thrust);
    if (V(thrust_rate) != 0.) k.thrust += V(thrust_rate) * (t + h - V(thrust_time));
    if (V(dthrust_dV_c) != 0.) k.thrust += V(dthrust_dV_c) * (V(v) - V(thrust_V_c));
    if (V(dthrust_dh) != 0.) k.thrust += V(dthrust_dh) * (V(h) - V(thrust_h));
    k.rho = V(drho_dh) == 0. ? V(rho) : V(rho) + V(drho_dh) * (V(h) - V(rho_height));
    /* the deployment as an event: the first step that starts after the rotor's deployment_time adds,
     * spread over this step, the thrust of [deployment_time, t] that the previous step lacked (a
     * master that cut its step at t_deploy, like ours, has deployment_time = t: nothing to add) */
    if (V(rotor_deployed) != 0 && V(deployment_carried) == 0) {
        double missed = t - V(deployment_time);
        if (isfinite(missed) && missed > 1e-9 * fmax(1.0, fabs(t)) && missed < h + 1e-9 * fmax(1.0, fabs(t)))
            k.thrust += (k.thrust + V(thrust_rate) * (V(deployment_time) - t)) * missed / h;
        V(deployment_carried) = 1.;
    }
    if (!isfinite(k.thrust) || !(k.rho >= 0)) {
        snprintf(err, n_err, "the held thrust %g N or density %g kg/m3 (thrust_rate, drho_dh) is not valid",
                 k.thrust, k.rho);
        return AR_EINPUT;
    }
    if (V(dof) == 6 && V(rotor_deployed) != 0) V(attitude_free) = 1.; /* the 6-DOF from the deployment on */
    ns = n_states(fi);
    if (V(attitude_free) != 0) {
        if (fmu_body6_load(fi, y, err, n_err) != AR_OK) return AR_ENUMERIC;
    } else {
        y[0] = V(h);
        y[1] = V(v);
        y[2] = V(x); y[3] = V(y); y[4] = V(v_x); y[5] = V(v_y);
    }
    for (i = 0; i < n; ++i) {
        int bad = 0;
        rk4_step(fi, y, dt, &k, y1);
        for (j = 0; j < ns; ++j) bad |= !isfinite(y1[j]);
        if (bad) {
            snprintf(err, n_err, "the state (h, v) became (%g, %g); try a smaller step", y1[0], y1[1]);
            return AR_ENUMERIC;
        }
        if (base_height(fi, y1) <= 0.0) { /* touchdown inside this substep: locate it on the same RK4 step */
            double td[NMAX];
            tau = brentq(fi, y, &k, 0.0, dt, 1e-13);
            rk4_step(fi, y, tau, &k, td);
            V(touchdown_time) = t + i * dt + tau;
            V(touched_down) = 1.;
            if (V(attitude_free) != 0) { fmu_body6_touchdown(fi, td); return AR_OK; }
            V(touchdown_speed) = td[1];
            V(h) = 0.;
            V(v) = 0.;
            V(x) = V(landing_x) = td[2];
            V(y) = V(landing_y) = td[3];
            V(v_x) = V(v_y) = 0.;
            return AR_OK;
        }
        for (j = 0; j < ns; ++j) y[j] = y1[j];
        if (V(attitude_free) != 0 && fmu_body6_store(fi, y) != AR_OK) {
            snprintf(err, n_err, "the 6-DOF state's outputs are not finite; try a smaller step");
            return AR_ENUMERIC;
        }
    }
    if (V(attitude_free) != 0) return AR_OK;
    V(h) = y[0];
    V(v) = y[1];
    V(x) = y[2]; V(y) = y[3]; V(v_x) = y[4]; V(v_y) = y[5];
    return AR_OK;
}

const FmuModel fmu_model = {"body", fmu_vars, FMU_N_VARS, 0, 0, parameters, initialize, outputs, step};
