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

/* what ar_flap and ar_flap_azimuth share: the sections, the air, attitude, rates and hub inputs, the
 * blade's flap inertia and first moment */
typedef struct {
    double x[AR_MAX_SECTIONS], dx[AR_MAX_SECTIONS], air[3], att[3], rates[3], hub[4], I_b, S_b, nb, chord, theta;
} FlapInputs;

static int flap_inputs(FmuInstance *fi, double V_c, FlapInputs *f, char *err, size_t n_err) {
    static const char *const MASS_MODELS[] = {"thesis", "structural"};
    const char *mm = MASS_MODELS[0];
    double radius = fi->rotor.radius, r_root = fi->rotor.root_cutout, e = V(hinge_offset), m_rot = fi->rotor.m_rot;
    const double *in[5];
    double *out[2];
    int j, n = fi->rotor.n_sections;
    if (!(isfinite(V(p)) && isfinite(V(q)) && isfinite(V(r)) && isfinite(V(phi)) && isfinite(V(theta_b)) &&
          isfinite(V(psi_b)))) {
        snprintf(err, n_err, "inputs p, q, r, phi, theta_b, psi_b must be finite, got (%g, %g, %g) rad/s, "
                 "(%g, %g, %g) rad", V(p), V(q), V(r), V(phi), V(theta_b), V(psi_b));
        return AR_EINPUT;
    }
    fmu_twin_choice(fi, VR_mass_model_index, "mass_model_index", VR_mass_model, "mass_model", MASS_MODELS, 2, &mm,
                    err, n_err); /* checked in parameters() */
    f->nb = fi->rotor.nb; f->chord = fi->rotor.chord; f->theta = V(theta);
    in[0] = &m_rot; in[1] = &f->nb; in[2] = &radius; in[3] = &r_root; in[4] = &e;
    out[0] = &f->I_b; out[1] = &f->S_b;
    if (ar_call_generated(strcmp(mm, "structural") == 0 ? ar_flap_blade_structural : ar_flap_blade_thesis,
                          &fi->work, in, 5, out, 2) != 0) {
        snprintf(err, n_err, "the blade's flap inertia could not be evaluated");
        return AR_ENUMERIC;
    }
    for (j = 0; j < AR_MAX_SECTIONS; ++j) { /* RotorGeometry.x_m, dx_m; padding of width 0 */
        f->x[j] = j < n ? r_root + (j + 0.5) * fi->rotor.dx : 0.;
        f->dx[j] = j < n ? fi->rotor.dx : 0.;
    }
    f->air[0] = V(V_h_x); f->air[1] = V(V_h_y); f->air[2] = V_c; /* V_c > 0 down: the air goes up the shaft */
    f->att[0] = V(phi); f->att[1] = V(theta_b); f->att[2] = V(psi_b);
    f->rates[0] = V(p); f->rates[1] = V(q); f->rates[2] = V(r);
    f->hub[0] = e; f->hub[1] = V(flap_spring); f->hub[2] = V(precone); f->hub[3] = tan(V(delta3));
    return AR_OK;
}

/* ar_flap at rotor speed omega, induced velocity v_i, density rho: (beta_0, beta_1c, beta_1s, M_x, M_y, tilt) */
static int flap_at(FmuInstance *fi, FlapInputs *f, double omega, double v_i, double rho, double res[6], char *err,
                   size_t n_err) {
    double lift_slope = fi->airfoil_loaded == 1 ? FMU_LIFT_SLOPE_1 : FMU_LIFT_SLOPE_0;
    const double *in[15];
    double *out[1];
    int k;
    in[0] = f->air; in[1] = f->att; in[2] = f->rates; in[3] = &v_i; in[4] = &omega; in[5] = &f->theta; in[6] = &rho;
    in[7] = &lift_slope; in[8] = &f->chord; in[9] = &f->nb; in[10] = f->x; in[11] = f->dx; in[12] = f->hub;
    in[13] = &f->I_b; in[14] = &f->S_b;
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
    return AR_OK;
}

/* the flap outputs (generated ar_flap_blade_<mass model>, ar_flap) at the current state and inputs:
 * the FMU's sections as AR_MAX_SECTIONS mid-points, the unused of width 0; 0 stowed, parked or at
 * omega <= 0 */
int fmu_rotor_flap_outputs(FmuInstance *fi, double rho, char *err, size_t n_err) {
    FlapInputs f;
    double res[6];
    int status;
    V(beta_0) = V(beta_1c) = V(beta_1s) = V(flap_hub_moment_x) = V(flap_hub_moment_y) = V(tpp_tilt) = 0.;
    if (!(V(rotor_deployed) != 0 || V(deployed) != 0) || V(landed) != 0 || !(V(omega) > 0.)) return AR_OK;
    if ((status = flap_inputs(fi, V(V_c), &f, err, n_err)) != AR_OK ||
        (status = flap_at(fi, &f, V(omega), V(v_i), rho, res, err, n_err)) != AR_OK)
        return status;
    V(beta_0) = res[0]; V(beta_1c) = res[1]; V(beta_1s) = res[2];
    V(flap_hub_moment_x) = res[3]; V(flap_hub_moment_y) = res[4]; V(tpp_tilt) = res[5];
    return AR_OK;
}

/* flapped_loads: the azimuth mean of ar_flap_azimuth (flapping.flapped_blade_loads, SixDofModel.core's
 * step 4) at psi_k = 2 pi (k + 1/2) / n_psi (oblique.azimuth_groups' azimuths), the flap harmonics
 * of ar_flap at (omega, v_i), or 0 (rigid blades) while V_c > SPIN_UP_INFLOW_RATIO omega R (the
 * in-process spin-up) or omega <= 0: (H_x, H_y, thrust N, torque, BET moment x, y N m), hub axes */
int fmu_rotor_flapped_loads(FmuInstance *fi, double omega, double v_i, double V_c, double rho, double loads[6],
                            char *err, size_t n_err) {
    FlapInputs f;
    double res[6] = {0., 0., 0., 0., 0., 0.}, tw[AR_MAX_SECTIONS], x[AR_MAX_SECTIONS], one[6], c, sn, mu = V(mu);
    const double *in[20];
    double *out[1];
    int j, k, n = fi->rotor.n_sections, n_psi = (int)V(n_psi);
    if (flap_inputs(fi, V_c, &f, err, n_err) != AR_OK) return AR_EINPUT;
    if (omega > 0. && !(V_c > FMU_SPIN_UP_INFLOW_RATIO * omega * fi->rotor.radius) &&
        flap_at(fi, &f, omega, v_i, rho, res, err, n_err) != AR_OK)
        return AR_ENUMERIC;
    for (j = 0; j < AR_MAX_SECTIONS; ++j) { /* the unused sections: weight and width 0 at a finite radius */
        tw[j] = j < n ? ar_rotor_blade_tip_weight(&fi->rotor, j) : 0.;
        x[j] = j < n ? f.x[j] : f.x[n - 1];
    }
    in[0] = &c; in[1] = &sn; in[2] = res; in[3] = f.air; in[4] = f.att; in[5] = f.rates; in[6] = &v_i;
    in[7] = &omega; in[8] = &f.theta; in[9] = &rho; in[10] = &mu; in[11] = &f.chord; in[12] = &f.nb; in[13] = x;
    in[14] = f.dx; in[15] = f.hub; in[16] = tw; in[17] = fi->tables.polar;
    out[0] = one;
    for (j = 0; j < 6; ++j) loads[j] = 0.;
    /* oblique.azimuth_groups: psi with psi + pi (even n_psi, the second's cos and sin the exact negatives),
     * the in-plane loads of a group summed first, so that they cancel exactly in axisymmetric flow (an
     * upright descent in still air stays upright), thrust and torque azimuth by azimuth (core's order) */
    for (k = 0; k < (n_psi % 2 ? n_psi : n_psi / 2); ++k) {
        double a = 2.0 * 3.14159265358979323846 * (k + 0.5) / n_psi, tot[6] = {0., 0., 0., 0., 0., 0.};
        int m, n_group = n_psi % 2 ? 1 : 2;
        for (m = 0; m < n_group; ++m) {
            c = m ? -cos(a) : cos(a);
            sn = m ? -sin(a) : sin(a);
            if (ar_call_generated(ar_flap_azimuth, &fi->work, in, 18, out, 1) != 0) {
                snprintf(err, n_err, "the flapped blade loads could not be evaluated at omega = %g rad/s", omega);
                return AR_ENUMERIC;
            }
            for (j = 0; j < 6; ++j) tot[j] += one[j];
            loads[2] += one[2] / n_psi;
            loads[3] += one[3] / n_psi;
        }
        loads[0] += tot[0] / n_psi; loads[1] += tot[1] / n_psi; loads[4] += tot[4] / n_psi; loads[5] += tot[5] / n_psi;
    }
    for (j = 0; j < 6; ++j)
        if (!isfinite(loads[j])) {
            snprintf(err, n_err, "the flapped blade loads are not finite at omega = %g rad/s", omega);
            return AR_ENUMERIC;
        }
    return AR_OK;
}
