/* body.fmu with dof = 6: the stage and its rotor as one rigid body (issue 27, item 8).
 *
 * The 13 states (x, y, h of the centre of mass, v_x, v_y, v_h, the attitude quaternion q0..q3, the
 * body rates p, q, r; fmi/body6_spec.py) integrate under the generated ar_body6
 * (native/body6_expressions.py over physics/six_dof_body.body_rates, the stage's aerodynamics and the
 * gyrostat that SixDofModel.core itself calls): the rotor's force on the hub (hub_force_x,
 * hub_force_y, the held thrust along z_b) and its moment about the hub (hub_moment_x/y) in body axes,
 * the rotor speed omega (its angular momentum I_rotor omega along z_b), the density and gravity, the
 * wind at mid-stage (wind_u, wind_v) for the stage and at the hub (wind_hub_u/v) for the hub's air
 * velocity output; the mass properties from stage_mass, m_recovery, I_rotor, rotor_height and
 * mass_factor (physics/rigid_body.mass_properties).  fmu_body.c steps them (the same RK4, inputs
 * held, touchdown located by Brent's method, now on the stage base's height).  The initial state
 * Before the deployment (the input rotor_deployed off) the stage falls stowed, translation only and
 * upright (fmu_body.c's dof = 3 model), as the in-process 6-DOF's first phase; the first step with
 * rotor_deployed on frees the attitude (attitude_free): the 6-DOF state starts from the translation's
 * (ar_body6_start: the attitude phi0, theta0, psi0, the base at h, its velocities, no body rates).
 * No physics formula here. */
#include "fmu_core.h"
#define FMU_MODEL_VRS_ONLY /* the variable table and token are fmu_body.c's */
#include "fmu_model.h"
#include "fmu_body.h"
#include "ar_generated.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define V(name) (fi->d.v[VR_##name])

int fmu_body6_parameters(FmuInstance *fi, char *err, size_t n_err) {
    if (!(isfinite(V(rotor_height)) && V(rotor_height) >= 0.)) {
        snprintf(err, n_err, "parameter rotor_height must be finite and >= 0 m with dof = 6, got %g", V(rotor_height));
        return AR_EINPUT;
    }
    if (!(isfinite(V(stage_cn_alpha)) && V(stage_cn_alpha) >= 0. && V(stage_cn_alpha) <= 10.)) {
        snprintf(err, n_err, "parameter stage_cn_alpha must lie in [0, 10] per rad, got %g", V(stage_cn_alpha));
        return AR_EINPUT;
    }
    if (!(isfinite(V(phi0)) && isfinite(V(theta0)) && isfinite(V(psi0)))) {
        snprintf(err, n_err, "parameters phi0, theta0, psi0 must be finite, got (%g, %g, %g) rad", V(phi0),
                 V(theta0), V(psi0));
        return AR_EINPUT;
    }
    return AR_OK;
}

/* the attitude outputs of an upright stage, the attitude not yet a state (its quaternion 0 with
 * dof = 6: set at the deployment, fmu_body6_load) */
void fmu_body6_initialize(FmuInstance *fi) {
    V(phi) = V(theta_b) = V(psi_b) = V(p) = V(q) = V(r) = V(tilt) = V(max_tilt) = 0.;
    V(attitude_free) = 0.;
    V(quat0) = V(dof) == 6 ? 0. : 1.;
    V(quat1) = V(quat2) = V(quat3) = 0.;
    V(h_cg) = 0.;
    V(hub_air_up) = V(v);
    V(h_hub) = V(h) + V(rotor_height);
    V(h_mid) = V(h) + 0.5 * V(stage_length);
}

/* the 6-DOF inputs beyond fmu_body.c's finite checks (which cover the hub loads, omega, the hub wind) */
int fmu_body6_check_inputs(FmuInstance *fi, char *err, size_t n_err) {
    if ((V(attitude_free) != 0 || V(rotor_deployed) != 0) && !(isfinite(V(I_rotor)) && V(I_rotor) > 0.)) {
        snprintf(err, n_err, "input I_rotor must be > 0 kg.m2 with dof = 6 (connect rotor.I_rotor), got %g",
                 V(I_rotor));
        return AR_EINPUT;
    }
    return AR_OK;
}

static void parameters_vector(FmuInstance *fi, double prm[FMU_BODY6_N_PRM]) { /* PRM_NAMES order */
    prm[0] = V(stage_mass); prm[1] = V(stage_length); prm[2] = V(stage_diameter); prm[3] = V(m_recovery);
    prm[4] = V(I_rotor); prm[5] = V(rotor_height); prm[6] = V(mass_factor); prm[7] = V(stage_cn_alpha);
}

/* ar_body6 at the state y with the given thrust and density, the other inputs as they are */
static int evaluate(FmuInstance *fi, const double *y, double thrust, double rho, double *xdot, double *aux) {
    double hub[6], wind[4], prm[FMU_BODY6_N_PRM], omega = V(omega), g = V(g);
    const double *in[7];
    double *out[2];
    hub[0] = V(hub_force_x); hub[1] = V(hub_force_y); hub[2] = thrust;
    hub[3] = V(hub_moment_x); hub[4] = V(hub_moment_y); hub[5] = 0.;
    wind[0] = V(wind_u); wind[1] = V(wind_v); wind[2] = V(wind_hub_u); wind[3] = V(wind_hub_v);
    parameters_vector(fi, prm);
    in[0] = y; in[1] = hub; in[2] = &omega; in[3] = &rho; in[4] = &g; in[5] = wind; in[6] = prm;
    out[0] = xdot; out[1] = aux;
    return ar_call_generated(ar_body6, &fi->work, in, 7, out, 2) == 0 ? AR_OK : AR_ENUMERIC;
}

void fmu_body6_rates(FmuInstance *fi, const double *y, const FmuBodyHeld *k, double *dy) {
    double aux[FMU_BODY6_N_AUX];
    int j;
    if (evaluate(fi, y, k->thrust, k->rho, dy, aux) != AR_OK)
        for (j = 0; j < FMU_BODY_MAX_NS; ++j) dy[j] = NAN;
}

double fmu_body6_height(FmuInstance *fi, const double *y) {
    double xdot[FMU_BODY_MAX_NS], aux[FMU_BODY6_N_AUX];
    return evaluate(fi, y, V(thrust), V(rho), xdot, aux) == AR_OK ? aux[0] : NAN;
}

/* the state vector from the FMU's variables; the first time (the deployment), from the translation's
 * state (h the base's height, the centre of mass above it on the axis) and the attitude parameters
 * phi0, theta0, psi0 (ar_body6_start), no body rates */
int fmu_body6_load(FmuInstance *fi, double y[FMU_BODY_MAX_NS], char *err, size_t n_err) {
    if (V(quat0) == 0. && V(quat1) == 0. && V(quat2) == 0. && V(quat3) == 0.) {
        double euler[3], h0 = V(h), prm[FMU_BODY6_N_PRM], quat[4], h_cg;
        const double *in[3];
        double *out[2];
        euler[0] = V(phi0); euler[1] = V(theta0); euler[2] = V(psi0);
        parameters_vector(fi, prm);
        in[0] = euler; in[1] = &h0; in[2] = prm;
        out[0] = quat; out[1] = &h_cg;
        if (ar_call_generated(ar_body6_start, &fi->work, in, 3, out, 2) != 0 || !isfinite(h_cg)) {
            snprintf(err, n_err, "the initial 6-DOF state could not be evaluated");
            return AR_ENUMERIC;
        }
        V(quat0) = quat[0]; V(quat1) = quat[1]; V(quat2) = quat[2]; V(quat3) = quat[3];
        V(h_cg) = h_cg;
        V(p) = V(q) = V(r) = 0.;
    }
    y[0] = V(x); y[1] = V(y); y[2] = V(h_cg); y[3] = V(v_x); y[4] = V(v_y); y[5] = -V(v);
    y[6] = V(quat0); y[7] = V(quat1); y[8] = V(quat2); y[9] = V(quat3);
    y[10] = V(p); y[11] = V(q); y[12] = V(r);
    return AR_OK;
}

/* the state's outputs: attitude, heights, tilt (and the largest so far) */
static int geometry(FmuInstance *fi, const double *y, double *xdot, double *aux) {
    int j;
    if (evaluate(fi, y, V(thrust), V(rho), xdot, aux) != AR_OK) return AR_ENUMERIC;
    for (j = 0; j < FMU_BODY6_N_AUX; ++j) if (!isfinite(aux[j])) return AR_ENUMERIC;
    V(h) = aux[0]; V(h_hub) = aux[1]; V(h_mid) = aux[2]; V(tilt) = aux[3];
    V(phi) = aux[4]; V(theta_b) = aux[5]; V(psi_b) = aux[6];
    if (aux[3] > V(max_tilt)) V(max_tilt) = aux[3];
    return AR_OK;
}

int fmu_body6_store(FmuInstance *fi, const double y[FMU_BODY_MAX_NS]) {
    double xdot[FMU_BODY_MAX_NS], aux[FMU_BODY6_N_AUX];
    V(x) = y[0]; V(y) = y[1]; V(h_cg) = y[2]; V(v_x) = y[3]; V(v_y) = y[4]; V(v) = -y[5];
    V(quat0) = y[6]; V(quat1) = y[7]; V(quat2) = y[8]; V(quat3) = y[9];
    V(p) = y[10]; V(q) = y[11]; V(r) = y[12];
    return geometry(fi, y, xdot, aux);
}

/* touchdown at the state y (the base at h = 0): landed, at rest */
void fmu_body6_touchdown(FmuInstance *fi, const double y[FMU_BODY_MAX_NS]) {
    fmu_body6_store(fi, y);
    V(touchdown_speed) = -y[5];
    V(landing_x) = y[0];
    V(landing_y) = y[1];
    V(h) = 0.;
    V(v) = V(v_x) = V(v_y) = V(p) = V(q) = V(r) = 0.;
}

/* the outputs at the current state and inputs (landed: the loads 0, the attitude kept) */
int fmu_body6_outputs(FmuInstance *fi, char *err, size_t n_err) {
    double y[FMU_BODY_MAX_NS], xdot[FMU_BODY_MAX_NS], aux[FMU_BODY6_N_AUX];
    if (fmu_body6_load(fi, y, err, n_err) != AR_OK) return AR_ENUMERIC;
    if (geometry(fi, y, xdot, aux) != AR_OK) {
        snprintf(err, n_err, "the 6-DOF body has no finite outputs at h = %g m", V(h));
        return AR_ENUMERIC;
    }
    if (V(touched_down) != 0) V(h) = 0.;
    V(mass) = aux[13];
    V(weight) = aux[13] * V(g);
    V(a_v) = V(touched_down) == 0 ? xdot[5] : 0.;
    V(g_load) = V(a_v) / AR_G0;
    V(stage_drag) = V(touched_down) == 0 ? aux[12] : 0.;  /* body axes: axial, then cross-flow */
    V(crossflow_drag_x) = V(touched_down) == 0 ? aux[10] : 0.;
    V(crossflow_drag_y) = V(touched_down) == 0 ? aux[11] : 0.;
    V(air_velocity_x) = V(touched_down) == 0 ? aux[7] : 0.;
    V(air_velocity_y) = V(touched_down) == 0 ? aux[8] : 0.;
    V(hub_air_up) = V(touched_down) == 0 ? aux[9] : 0.;
    return AR_OK;
}
