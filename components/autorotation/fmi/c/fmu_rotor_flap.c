/* rotor.fmu's blade flapping (issue 27, VR 75-90), split from fmu_rotor.c by concern: the hub
 * parameters' checks and the flap outputs.
 *
 * From the body rates (p, q, r) and the Z-Y-X attitude (phi, theta_b, psi_b) inputs and the hub
 * parameters (hinge_offset, flap_spring, precone, delta3): the quasi-steady flap harmonics beta_0,
 * beta_1c, beta_1s, the flapping blades' moment on the hub (flap_hub_moment_x/y, body axes) and the
 * tip-path-plane tilt, evaluated by the generated ar_flap (native/flap_expressions.py over
 * physics/flapping.py; the air velocity relative to the hub is (V_h_x, V_h_y, V_c up) in earth axes,
 * v_i the model's own).  No physics formula here. */
#include "fmu_core.h"
#define FMU_MODEL_VRS_ONLY /* the variable table and token are fmu_rotor.c's */
#include "fmu_model.h"
#include "ar_generated.h"
#include "fmu_rotor_flap.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define V(name) (fi->d.v[VR_##name])

/* the hub's flapping parameters within HubFlap's domain (physics/flapping.py) */
int fmu_rotor_flap_parameters(FmuInstance *fi, char *err, size_t n_err) {
    double e = V(hinge_offset), K = V(flap_spring), bp = V(precone), d3 = V(delta3);
    if (!(isfinite(e) && e >= 0. && e < FMU_HINGE_OFFSET_MAX_FRACTION * V(radius))) {
        snprintf(err, n_err, "parameter hinge_offset must lie in [0, %g R) = [0, %g) m, got %g",
                 FMU_HINGE_OFFSET_MAX_FRACTION, FMU_HINGE_OFFSET_MAX_FRACTION * V(radius), e);
        return AR_EINPUT;
    }
    if (!(isfinite(K) && K >= 0.)) {
        snprintf(err, n_err, "parameter flap_spring must be finite and >= 0 N.m/rad, got %g", K);
        return AR_EINPUT;
    }
    if (!(isfinite(bp) && fabs(bp) <= FMU_PRECONE_LIMIT_RAD)) {
        snprintf(err, n_err, "parameter precone must lie in [-%g, %g] rad, got %g", FMU_PRECONE_LIMIT_RAD,
                 FMU_PRECONE_LIMIT_RAD, bp);
        return AR_EINPUT;
    }
    if (!(isfinite(d3) && fabs(d3) <= FMU_DELTA3_LIMIT_RAD)) {
        snprintf(err, n_err, "parameter delta3 must lie in [-%g, %g] rad, got %g", FMU_DELTA3_LIMIT_RAD,
                 FMU_DELTA3_LIMIT_RAD, d3);
        return AR_EINPUT;
    }
    return AR_OK;
}

/* the flap outputs (generated ar_flap_blade_<mass model>, ar_flap) at the current state and inputs:
 * the FMU's sections as AR_MAX_SECTIONS mid-points, the unused of width 0; 0 stowed, parked or at
 * omega <= 0 */
int fmu_rotor_flap_outputs(FmuInstance *fi, double rho, char *err, size_t n_err) {
    static const char *const MASS_MODELS[] = {"thesis", "structural"};
    const char *mm = MASS_MODELS[0];
    double x[AR_MAX_SECTIONS], dx[AR_MAX_SECTIONS], air[3], att[3], rates[3], hub[4], I_b, S_b, res[6], e;
    double v_i = V(v_i), omega = V(omega), theta = V(theta), nb = fi->rotor.nb, m_rot;
    double radius = fi->rotor.radius, r_root = fi->rotor.root_cutout, chord = fi->rotor.chord;
    double lift_slope = fi->airfoil_loaded == 1 ? FMU_LIFT_SLOPE_1 : FMU_LIFT_SLOPE_0;
    const double *in[19];
    double *out[2];
    int j, n = fi->rotor.n_sections, k;
    V(beta_0) = V(beta_1c) = V(beta_1s) = V(flap_hub_moment_x) = V(flap_hub_moment_y) = V(tpp_tilt) = 0.;
    if (!(V(rotor_deployed) != 0 || V(deployed) != 0) || V(landed) != 0 || !(omega > 0.)) return AR_OK;
    if (!(isfinite(V(p)) && isfinite(V(q)) && isfinite(V(r)) && isfinite(V(phi)) && isfinite(V(theta_b)) &&
          isfinite(V(psi_b)))) {
        snprintf(err, n_err, "inputs p, q, r, phi, theta_b, psi_b must be finite, got (%g, %g, %g) rad/s, "
                 "(%g, %g, %g) rad", V(p), V(q), V(r), V(phi), V(theta_b), V(psi_b));
        return AR_EINPUT;
    }
    fmu_twin_choice(fi, VR_mass_model_index, "mass_model_index", VR_mass_model, "mass_model", MASS_MODELS, 2, &mm,
                    err, n_err); /* checked in parameters() */
    e = V(hinge_offset);
    m_rot = fi->rotor.m_rot;
    in[0] = &m_rot; in[1] = &nb; in[2] = &radius; in[3] = &r_root; in[4] = &e;
    out[0] = &I_b; out[1] = &S_b;
    if (ar_call_generated(strcmp(mm, "structural") == 0 ? ar_flap_blade_structural : ar_flap_blade_thesis,
                          &fi->work, in, 5, out, 2) != 0) {
        snprintf(err, n_err, "the blade's flap inertia could not be evaluated");
        return AR_ENUMERIC;
    }
    for (j = 0; j < AR_MAX_SECTIONS; ++j) { /* RotorGeometry.x_m, dx_m; padding of width 0 */
        x[j] = j < n ? r_root + (j + 0.5) * fi->rotor.dx : 0.;
        dx[j] = j < n ? fi->rotor.dx : 0.;
    }
    air[0] = V(V_h_x); air[1] = V(V_h_y); air[2] = V(V_c); /* V_c > 0 down: the air goes up the shaft */
    att[0] = V(phi); att[1] = V(theta_b); att[2] = V(psi_b);
    rates[0] = V(p); rates[1] = V(q); rates[2] = V(r);
    hub[0] = e; hub[1] = V(flap_spring); hub[2] = V(precone); hub[3] = tan(V(delta3));
    in[0] = air; in[1] = att; in[2] = rates; in[3] = &v_i; in[4] = &omega; in[5] = &theta; in[6] = &rho;
    in[7] = &lift_slope; in[8] = &chord; in[9] = &nb; in[10] = x; in[11] = dx; in[12] = hub; in[13] = &I_b;
    in[14] = &S_b;
    out[0] = res;
    if (ar_call_generated(ar_flap, &fi->work, in, 15, out, 1) != 0) {
        snprintf(err, n_err, "the flapping could not be evaluated at omega = %g rad/s", omega);
        return AR_ENUMERIC;
    }
    for (k = 0; k < 6; ++k)
        if (!isfinite(res[k])) {
            snprintf(err, n_err, "the quasi-steady flapping has no finite solution at omega = %g rad/s", omega);
            return AR_ENUMERIC;
        }
    V(beta_0) = res[0]; V(beta_1c) = res[1]; V(beta_1s) = res[2];
    V(flap_hub_moment_x) = res[3]; V(flap_hub_moment_y) = res[4]; V(tpp_tilt) = res[5];
    return AR_OK;
}
