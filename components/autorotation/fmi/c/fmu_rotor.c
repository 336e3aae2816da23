/* rotor.fmu: the BET rotor with its spin state omega (model of the shared FMI layer, fmu_core.h).
 *
 * Same semantics as the pythonfmu slave autorotation/fmi/slaves/rotor_fmu.py: the outputs are the
 * kernel's Rotor.performance at the current state and inputs (direct feedthrough); doStep
 * integrates d omega/dt (the kernel's domega_dt) with the inputs held, classical RK4 in equal
 * substeps of at most dt_internal; the rotor deploys when the input `deployed` is true or the time
 * reaches t_deploy (latched in rotor_deployed; a step that straddles t_deploy integrates from
 * t_deploy on); stowed, thrust = torque = v_i = CdR = lambda_axial = domega_dt = 0, U_P = V_c,
 * stalled_fraction = 1.  Added: while the input `landed` is true (connect body.touched_down) the
 * rotor is parked: omega is held and the outputs are the stowed ones, so that a landed stage's rotor
 * does not integrate the airborne model into nonsense.
 * Oblique flow (VR 50-59): with a non-zero in-plane air velocity (V_h_x, V_h_y) relative to the hub the
 * loads are the oblique rotor's (ar_oblique.h: blade elements over n_psi azimuths, the torque averaged
 * over azimuth drives omega), with the in-plane hub force (H_x, H_y), the advance ratio and the hub
 * moments as outputs; CdR and lambda_axial from its thrust and U_P, stalled_fraction the stalled
 * share of the span averaged over the azimuths.  (0, 0), the default, is the axial path unchanged.
 * The blade tip loss (blade_tip_loss = B < 1) acts in oblique flow as in axial flow (the oblique
 * sweep weights the elements, ar_oblique.c).  The dynamic inflow is axial only: with dynamic_inflow
 * on, a non-zero in-plane velocity is an input error.  No physics formula here: ar_model.h,
 * ar_oblique.h.
 * Issue 30, for masters that hold each output over the next step (Jacobi: libcosim, ecos,
 * OMSimulator; docs/fmi.md): the density used is rho + drho_dh (h - rho_height) (inputs from the
 * atmosphere's drho_dh and h_evaluated, h from the body: rho at the stage's current height; the
 * defaults drho_dh = 0 leave rho as given); the outputs say where they are evaluated (output_time,
 * thrust_V_c, thrust_h) and, with output_rates on, carry the thrust's derivatives along the state
 * (thrust_rate), in V_c and in h through rho (dthrust_dV_c, dthrust_dh), so that the body can hold
 * the thrust of its own step end, at its own V_c and height, as our Gauss-Seidel master gives it.
 * Issue 27, blade flapping (VR 75-90): from the body rates (p, q, r) and the Z-Y-X attitude (phi,
 * theta_b, psi_b) inputs and the hub parameters (hinge_offset, flap_spring, precone, delta3), the
 * quasi-steady flap harmonics beta_0, beta_1c, beta_1s, the flapping blades' moment on the hub
 * (flap_hub_moment_x/y, body axes) and the tip-path-plane tilt, evaluated by the generated ar_flap
 * (native/flap_expressions.py over physics/flapping.py; the air velocity relative to the hub is
 * (V_h_x, V_h_y, V_c up) in earth axes, v_i the model's own).  Additional outputs only: the thrust,
 * torque and H-force stay the rigid horizontal disk's, so the defaults give the same bits; 0 while
 * stowed, parked or at omega = 0 (the quasi-steady flap equation is singular there). */
#include "fmu_core.h"
#include "fmu_model.h"
#include "ar_oblique.h"
#include "ar_generated.h"
#include "fmu_rotor_flap.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define V(name) (fi->d.v[VR_##name])

static const char *const GRADIENTS[] = {"none", "drees"}; /* inflow_gradient, AR_GRADIENT_* order */

static int parameters(FmuInstance *fi, char *err, size_t n_err) {
    char msg[400];
    double ns = V(n_sections);
    static const char *const INFLOWS[] = {"paper", "momentum", "johnson", "castles_gray-calibrated"};
    static const char *const MASS_MODELS[] = {"thesis", "structural"};
    const char *inflow = fi->d.s[VR_inflow], *mass_model = fi->d.s[VR_mass_model];
    int model;
    /* the Integer twins (issue 21): -1 defers to the String parameter */
    if (fmu_twin_choice(fi, VR_inflow_model, "inflow_model", VR_inflow, "inflow", INFLOWS, 4, &inflow, err,
                        n_err) != AR_OK ||
        fmu_twin_choice(fi, VR_mass_model_index, "mass_model_index", VR_mass_model, "mass_model", MASS_MODELS, 2,
                        &mass_model, err, n_err) != AR_OK)
        return AR_EINPUT;
    if (strcmp(inflow, "paper") == 0) model = AR_INFLOW_PAPER;
    else if (strcmp(inflow, "momentum") == 0) model = AR_INFLOW_MOMENTUM;
    else if (strcmp(inflow, "johnson") == 0) model = AR_INFLOW_JOHNSON;
    else if (strcmp(inflow, "castles_gray-calibrated") == 0) model = AR_INFLOW_CASTLES_GRAY;
    else {
        snprintf(err, n_err, "parameter inflow must be 'paper', 'momentum', 'johnson' or "
                 "'castles_gray-calibrated', got '%s'", inflow);
        return AR_EINPUT;
    }
    if (!(ns >= 1 && ns <= AR_MAX_SECTIONS)) {
        snprintf(err, n_err, "parameter n_sections must be an integer in [1, %d], got %g", AR_MAX_SECTIONS, ns);
        return AR_EINPUT;
    }
    if (ar_rotor_init(&fi->rotor, &fi->work, V(nb), V(radius), V(chord), V(root_cutout), (int)ns, model, msg,
                      sizeof msg) != AR_OK) {
        snprintf(err, n_err, "parameter %s", msg);
        return AR_EINPUT;
    }
    if (ar_rotor_set_options(&fi->rotor, V(tip_loss) != 0, V(induced_power_factor), V(ground_effect) != 0, msg,
                             sizeof msg) != AR_OK) {
        snprintf(err, n_err, "parameter %s", msg);
        return AR_EINPUT;
    }
    { /* the airfoil's polar table (codegen.AIRFOIL_TABLES), loaded when it changes */
        const char *airfoil = fi->d.s[VR_airfoil], *file;
        static const char *const names[2] = {"naca0012", "naca0015"};
        static const char *const files[2] = {"polar.bin", "polar_naca0015.bin"};
        int k;
        if (fmu_twin_choice(fi, VR_airfoil_index, "airfoil_index", VR_airfoil, "airfoil", names, 2, &airfoil, err,
                            n_err) != AR_OK)
            return AR_EINPUT;
        k = strcmp(airfoil, names[0]) == 0 ? 0 : strcmp(airfoil, names[1]) == 0 ? 1 : -1;
        if (k < 0) {
            snprintf(err, n_err, "parameter airfoil must be 'naca0012' or 'naca0015', got '%s'", airfoil);
            return AR_EINPUT;
        }
        file = files[k];
        if (fi->airfoil_loaded != k) {
            if (ar_tables_load_polar(&fi->tables, fi->resources, file, msg, sizeof msg) != AR_OK) {
                snprintf(err, n_err, "parameter airfoil '%s': %s", airfoil, msg);
                return AR_EINPUT;
            }
            fi->airfoil_loaded = k;
        }
    }
    if (ar_rotor_set_blade_tip_loss(&fi->rotor, &fi->work, V(blade_tip_loss), msg, sizeof msg) != AR_OK) {
        snprintf(err, n_err, "parameter %s", msg);
        return AR_EINPUT;
    }
    if (strcmp(mass_model, "structural") == 0) { /* physics/structure.py, arx_structure */
        double p[6];
        p[0] = V(structure_core_density); p[1] = V(structure_skin_density); p[2] = V(structure_thickness_ratio);
        p[3] = V(structure_skin_thickness); p[4] = V(structure_k_A); p[5] = V(structure_k_P);
        if (ar_rotor_structure(&fi->rotor, &fi->work, p, msg, sizeof msg) != AR_OK) {
            snprintf(err, n_err, "parameter %s", msg);
            return AR_EINPUT;
        }
    } else if (strcmp(mass_model, "thesis") != 0) {
        snprintf(err, n_err, "parameter mass_model must be 'thesis' or 'structural', got '%s'", mass_model);
        return AR_EINPUT;
    }
    if (!isfinite(V(rotor_height)) || !(V(rotor_height) >= 0)) {
        snprintf(err, n_err, "parameter rotor_height must be finite and >= 0 m, got %g", V(rotor_height));
        return AR_EINPUT;
    }
    if (ar_oblique_check((int)V(n_psi), 0, 0., msg, sizeof msg) != AR_OK || V(n_psi) != floor(V(n_psi))) {
        snprintf(err, n_err, "parameter n_psi must be an integer in [1, %d], got %g", AR_MAX_AZIMUTHS, V(n_psi));
        return AR_EINPUT;
    }
    {
        const char *g;
        if (fmu_twin_choice(fi, VR_inflow_gradient_index, "inflow_gradient_index", VR_inflow_gradient,
                            "inflow_gradient", GRADIENTS, 2, &g, err, n_err) != AR_OK)
            return AR_EINPUT;
        if (strcmp(g, GRADIENTS[0]) != 0 && strcmp(g, GRADIENTS[1]) != 0) {
            snprintf(err, n_err, "parameter inflow_gradient must be 'none' or 'drees', got '%s'", g);
            return AR_EINPUT;
        }
    }
    if (fmu_rotor_flap_parameters(fi, err, n_err) != AR_OK) return AR_EINPUT;
    if (V(flapped_loads) != 0 && V(dynamic_inflow) != 0) {
        snprintf(err, n_err, "parameter flapped_loads needs dynamic_inflow off (the flapped loads take the "
                 "quasi-steady inflow)");
        return AR_EINPUT;
    }
    fi->model_index = model;
    if (!isfinite(V(omega0))) { snprintf(err, n_err, "parameter omega0 must be finite, got %g", V(omega0)); return AR_EINPUT; }
    if (!isfinite(V(t_deploy))) { snprintf(err, n_err, "parameter t_deploy must be finite, got %g", V(t_deploy)); return AR_EINPUT; }
    if (!isfinite(V(dt_internal)) || !(V(dt_internal) > 0)) {
        snprintf(err, n_err, "parameter dt_internal must be finite and > 0 s, got %g", V(dt_internal));
        return AR_EINPUT;
    }
    return AR_OK;
}

static void initialize(FmuInstance *fi) {
    V(omega) = V(omega0);
    V(v_i) = 0.; /* the dynamic-inflow state starts at 0 (deployment) */
    V(rotor_deployed) = (V(deployed) != 0 || fi->start_time >= V(t_deploy)) ? 1. : 0.;
    V(deployment_time) = V(rotor_deployed) != 0 ? fi->start_time : 0.;
    V(m_recovery) = fi->rotor.m_recovery;
    V(I_rotor) = fi->rotor.inertia;
}

/* the in-plane air speed |V_h| relative to the hub (m/s; 0: axial) */
static double edgewise(FmuInstance *fi) { return hypot(V(V_h_x), V(V_h_y)); }

/* the air density at the stage's height h: rho + drho_dh (h - rho_height); rho itself (bit for bit)
 * while drho_dh is 0, its default */
static double air_density(FmuInstance *fi) {
    return V(drho_dh) == 0. ? V(rho) : V(rho) + V(drho_dh) * (V(h) - V(rho_height));
}

static int gradient(FmuInstance *fi) { /* its Integer twin first (-1: the String); checked in parameters() */
    const char *g = GRADIENTS[0];
    char err[200];
    fmu_twin_choice(fi, VR_inflow_gradient_index, "inflow_gradient_index", VR_inflow_gradient, "inflow_gradient",
                    GRADIENTS, 2, &g, err, sizeof err);
    return strcmp(g, "drees") == 0 ? AR_GRADIENT_DREES : AR_GRADIENT_NONE;
}

static int check_inputs(FmuInstance *fi, char *err, size_t n_err) {
    if (!isfinite(V(V_h_x)) || !isfinite(V(V_h_y))) {
        snprintf(err, n_err, "inputs V_h_x, V_h_y must be finite, got (%g, %g) m/s", V(V_h_x), V(V_h_y));
        return AR_EINPUT;
    }
    if (V(dynamic_inflow) != 0 && edgewise(fi) != 0.) {
        snprintf(err, n_err, "inputs V_h_x, V_h_y = (%g, %g) m/s: the dynamic inflow is axial only (set them "
                 "to 0 or dynamic_inflow to false)", V(V_h_x), V(V_h_y));
        return AR_EINPUT;
    }
    if (fi->rotor.ground_effect && !isfinite(V(h))) {
        snprintf(err, n_err, "input h must be finite (ground_effect is on), got %g", V(h));
        return AR_EINPUT;
    }
    if (!isfinite(V(drho_dh)) || !isfinite(V(rho_height)) || (V(drho_dh) != 0. && !isfinite(V(h)))) {
        snprintf(err, n_err, "inputs drho_dh, rho_height and h must be finite, got %g kg/m4, %g m, %g m",
                 V(drho_dh), V(rho_height), V(h));
        return AR_EINPUT;
    }
    return ar_rotor_check_inputs(V(V_c), V(omega), V(theta), air_density(fi), V(mu), V(weight), err, n_err);
}

/* DescentModel._height: the rotor's height above the ground, max(h, 0) + rotor_height (NAN without
 * the ground-effect option: out of ground effect) */
static double rotor_height(FmuInstance *fi) {
    return fi->rotor.ground_effect ? fmax(V(h), 0.) + V(rotor_height) : NAN;
}

/* the oblique rotor at the current state and inputs (ar_rotor_oblique), into the outputs */
static int oblique_outputs(FmuInstance *fi, char *err, size_t n_err) {
    ArObliqueOut o;
    double F[2], M[2];
    if (ar_rotor_oblique(&fi->tables, &fi->work, &fi->rotor, (int)V(n_psi), gradient(fi), V(V_c), edgewise(fi),
                         V(omega), V(theta), air_density(fi), V(mu), V(weight), rotor_height(fi), &o) != AR_OK ||
        !(isfinite(o.CdR) && isfinite(o.lambda_axial) && isfinite(o.stalled_fraction))) {
        snprintf(err, n_err, "the oblique rotor model has no finite solution at omega = %g rad/s, V_h = %g m/s",
                 V(omega), edgewise(fi));
        return AR_ENUMERIC;
    }
    ar_oblique_frame(&fi->work, &o, V(V_h_x), V(V_h_y), F, M);
    if (!(isfinite(F[0]) && isfinite(F[1]) && isfinite(M[0]) && isfinite(M[1]) && isfinite(o.mu))) {
        snprintf(err, n_err, "the oblique rotor model has no finite hub loads at omega = %g rad/s", V(omega));
        return AR_ENUMERIC;
    }
    V(thrust) = o.thrust; V(torque) = o.torque; V(domega_dt) = o.domega_dt; V(v_i) = o.v_i; V(U_P) = o.U_P;
    V(CdR) = o.CdR; V(lambda_axial) = o.lambda_axial; V(stalled_fraction) = o.stalled_fraction;
    V(H_x) = F[0]; V(H_y) = F[1]; V(advance_ratio) = fabs(o.mu); V(rolling_moment) = o.rolling_moment;
    V(hub_moment_x) = M[0]; V(hub_moment_y) = M[1];
    return AR_OK;
}

static int eom_rates(FmuInstance *fi, double Q, double vi_lag_rate, double *domega, double *dvi);

/* the rigid disk's loads (the released rotor) */
static int disk_loads(FmuInstance *fi, char *err, size_t n_err) {
    ArRotorOut o;
    if (check_inputs(fi, err, n_err) != AR_OK) return AR_EINPUT;
    V(H_x) = V(H_y) = V(advance_ratio) = V(rolling_moment) = V(hub_moment_x) = V(hub_moment_y) = 0.;
    if (!(V(rotor_deployed) != 0 || V(deployed) != 0) || V(landed) != 0) { /* stowed or parked */
        V(thrust) = V(torque) = V(domega_dt) = V(v_i) = V(CdR) = V(lambda_axial) = 0.;
        V(U_P) = V(V_c);
        V(stalled_fraction) = 1.;
        return AR_OK;
    }
    if (edgewise(fi) != 0.) return oblique_outputs(fi, err, n_err);
    if ((V(dynamic_inflow) != 0 ? /* v_i the state */
         ar_rotor_performance_at(&fi->tables, &fi->work, &fi->rotor, V(V_c), V(omega), V(theta), air_density(fi), V(mu),
                                 V(v_i), &o) :
         ar_rotor_performance(&fi->tables, &fi->work, &fi->rotor, V(V_c), V(omega), V(theta), air_density(fi), V(mu),
                              V(weight), rotor_height(fi), &o)) != AR_OK ||
        !(isfinite(o.thrust) && isfinite(o.torque) && isfinite(o.domega_dt) && isfinite(o.v_i) &&
          isfinite(o.U_P) && isfinite(o.CdR) && isfinite(o.lambda_axial) && isfinite(o.stalled_fraction))) {
        snprintf(err, n_err, "the rotor model has no finite solution at omega = %g rad/s", V(omega));
        return AR_ENUMERIC;
    }
    V(thrust) = o.thrust; V(torque) = o.torque; V(domega_dt) = o.domega_dt; V(v_i) = o.v_i;
    V(U_P) = o.U_P; V(CdR) = o.CdR; V(lambda_axial) = o.lambda_axial; V(stalled_fraction) = o.stalled_fraction;
    return AR_OK;
}

/* the loads: the disk's, with flapped_loads those of the flapped blades (fmu_rotor_flap.c) instead */
static int loads(FmuInstance *fi, char *err, size_t n_err) {
    double L[6];
    int status = disk_loads(fi, err, n_err);
    if (status == AR_OK && V(flapped_loads) != 0 && (V(rotor_deployed) != 0 || V(deployed) != 0) && V(landed) == 0) {
        if ((status = fmu_rotor_flapped_loads(fi, V(omega), V(v_i), V(V_c), air_density(fi), L, err, n_err)) != AR_OK)
            return status;
        V(H_x) = L[0]; V(H_y) = L[1]; V(thrust) = L[2]; V(torque) = L[3];
        V(hub_moment_x) = L[4]; V(hub_moment_y) = L[5];
        if (eom_rates(fi, L[3], 0., &V(domega_dt), NULL) != AR_OK) {
            snprintf(err, n_err, "the flapped rotor's d omega/dt is not finite at omega = %g rad/s", V(omega));
            return AR_ENUMERIC;
        }
    }
    V(hub_force_x) = V(H_x); V(hub_force_y) = V(H_y); V(hub_force_z) = V(thrust);
    return status;
}

static int dynamic_rates(FmuInstance *fi, double omega, double v_i, double *domega, double *dvi,
                         char *err, size_t n_err);

/* the thrust at the state (omega, v_i), descent speed V_c and density rho, the other inputs as they are
 * (the model the outputs use) */
static int thrust_at(FmuInstance *fi, double omega, double v_i, double V_c, double rho, double *thrust) {
    int status;
    if (edgewise(fi) != 0.) {
        ArObliqueOut ob;
        status = ar_rotor_oblique(&fi->tables, &fi->work, &fi->rotor, (int)V(n_psi), gradient(fi), V_c,
                                  edgewise(fi), omega, V(theta), rho, V(mu), V(weight), rotor_height(fi), &ob);
        *thrust = ob.thrust;
        v_i = ob.v_i;
    } else {
        ArRotorOut o;
        status = V(dynamic_inflow) != 0 ?
            ar_rotor_performance_at(&fi->tables, &fi->work, &fi->rotor, V_c, omega, V(theta), rho, V(mu), v_i, &o) :
            ar_rotor_performance(&fi->tables, &fi->work, &fi->rotor, V_c, omega, V(theta), rho, V(mu), V(weight),
                                 rotor_height(fi), &o);
        *thrust = o.thrust;
        v_i = o.v_i;
    }
    if (status == AR_OK && V(flapped_loads) != 0) { /* the flapped blades' thrust at that v_i */
        double L[6];
        char err[200];
        status = fmu_rotor_flapped_loads(fi, omega, v_i, V_c, rho, L, err, sizeof err);
        *thrust = L[2];
    }
    return status == AR_OK && isfinite(*thrust) ? AR_OK : AR_ENUMERIC;
}

/* the outputs (loads), then where they are evaluated (output_time, thrust_V_c, thrust_h) and, with
 * output_rates on, the thrust's derivatives: thrust_rate along the state's rates (omega, v_i; forward
 * difference over 1e-4 s), dthrust_dV_c (over 1e-3 m/s) and dthrust_dh = d thrust/d rho drho_dh (over
 * 1e-6 rho); 0 stowed or parked */
static int outputs(FmuInstance *fi, char *err, size_t n_err) {
    const double ds = 1e-4, dV = 1e-3;
    double dv = 0., rho, t_state, t_V, t_rho = 0.;
    int status = loads(fi, err, n_err);
    if (status != AR_OK) return status;
    if ((status = fmu_rotor_flap_outputs(fi, air_density(fi), err, n_err)) != AR_OK) return status;
    V(output_time) = fi->d.time;
    V(thrust_V_c) = V(V_c);
    V(thrust_h) = V(h);
    V(thrust_rate) = V(dthrust_dV_c) = V(dthrust_dh) = 0.;
    if (V(output_rates) == 0 || !(V(rotor_deployed) != 0 || V(deployed) != 0) || V(landed) != 0) return AR_OK;
    if (V(dynamic_inflow) != 0) {
        double dw;
        if (dynamic_rates(fi, V(omega), V(v_i), &dw, &dv, err, n_err) != AR_OK) return AR_ENUMERIC;
    }
    rho = air_density(fi);
    if (thrust_at(fi, V(omega) + ds * V(domega_dt), V(v_i) + ds * dv, V(V_c), rho, &t_state) != AR_OK ||
        thrust_at(fi, V(omega), V(v_i), V(V_c) + dV, rho, &t_V) != AR_OK ||
        (V(drho_dh) != 0. && thrust_at(fi, V(omega), V(v_i), V(V_c), rho * (1. + 1e-6), &t_rho) != AR_OK)) {
        snprintf(err, n_err, "the rotor model has no finite thrust near omega = %g rad/s, V_c = %g m/s (the "
                 "derivatives of output_rates)", V(omega), V(V_c));
        return AR_ENUMERIC;
    }
    V(thrust_rate) = (t_state - V(thrust)) / ds;
    V(dthrust_dV_c) = (t_V - V(thrust)) / dV;
    if (V(drho_dh) != 0.) V(dthrust_dh) = (t_rho - V(thrust)) / (rho * 1e-6) * V(drho_dh);
    return AR_OK;
}

/* d omega/dt (and d v_i/dt) of the rotor's states from the descent's generated equations of motion
 * (ar_eom_rates, physics/equations.py: Q / I_rotor and the dynamic inflow's lag rate, the rotor
 * deployed); AR_ENUMERIC if not finite */
static int eom_rates(FmuInstance *fi, double Q, double vi_lag_rate, double *domega, double *dvi) {
    ArEomIn e;
    double r[AR_EOM_N_RATES];
    memset(&e, 0, sizeof e);
    e.Q = Q; e.vi_lag_rate = vi_lag_rate; e.inertia = fi->rotor.inertia;
    e.mass = 1.; e.deployed = 1.; /* the body's rates (mass, drag) are not the rotor's: unused */
    if (ar_eom_rates(&fi->work, &e, r) != AR_OK) return AR_ENUMERIC;
    *domega = r[2];
    if (dvi) *dvi = r[3];
    return isfinite(r[2]) && isfinite(r[3]) ? AR_OK : AR_ENUMERIC;
}

/* with flapped_loads, *Q becomes the flapped blades' torque at (omega, v_i) */
static int flapped_torque(FmuInstance *fi, double omega, double v_i, double *Q, char *err, size_t n_err) {
    double L[6];
    if (V(flapped_loads) == 0) return AR_OK;
    if (fmu_rotor_flapped_loads(fi, omega, v_i, V(V_c), air_density(fi), L, err, n_err) != AR_OK) return AR_ENUMERIC;
    *Q = L[3];
    return AR_OK;
}

static int domega(FmuInstance *fi, double omega, double *rate, char *err, size_t n_err) {
    ArRotorOut o;
    if (!isfinite(omega)) {
        snprintf(err, n_err, "omega became %g inside the step (the coupling or the internal integration "
                 "diverged); try a smaller step", omega);
        return AR_ENUMERIC;
    }
    if (edgewise(fi) != 0.) { /* the azimuth-averaged torque of the oblique rotor */
        ArObliqueOut ob;
        if (ar_rotor_oblique_forces_from(&fi->tables, &fi->work, &fi->rotor, (int)V(n_psi), gradient(fi), V(V_c),
                                         edgewise(fi), omega, V(theta), air_density(fi), V(mu), V(weight), rotor_height(fi),
                                         NULL, &ob) != AR_OK ||
            flapped_torque(fi, omega, ob.v_i, &ob.torque, err, n_err) != AR_OK ||
            eom_rates(fi, ob.torque, 0., rate, NULL) != AR_OK) {
            snprintf(err, n_err, "the oblique rotor model has no finite solution at omega = %g rad/s; try a "
                     "smaller step", omega);
            return AR_ENUMERIC;
        }
        return AR_OK;
    }
    if (ar_rotor_performance(&fi->tables, &fi->work, &fi->rotor, V(V_c), omega, V(theta), air_density(fi), V(mu),
                             V(weight), rotor_height(fi), &o) != AR_OK ||
        flapped_torque(fi, omega, o.v_i, &o.torque, err, n_err) != AR_OK ||
        eom_rates(fi, o.torque, 0., rate, NULL) != AR_OK) {
        snprintf(err, n_err, "the rotor model has no finite solution at omega = %g rad/s; try a smaller step",
                 omega);
        return AR_ENUMERIC;
    }
    return AR_OK;
}

/* the dynamic inflow: (d omega/dt, d v_i/dt) at the state (omega, v_i) (Rotor.dynamic_inflow_rate) */
static int dynamic_rates(FmuInstance *fi, double omega, double v_i, double *domega, double *dvi,
                         char *err, size_t n_err) {
    double T, Q, lag;
    if (!isfinite(omega) || !isfinite(v_i)) {
        snprintf(err, n_err, "the state (omega, v_i) became (%g, %g) inside the step; try a smaller step",
                 omega, v_i);
        return AR_ENUMERIC;
    }
    if (ar_rotor_dynamic_inflow(&fi->tables, &fi->work, &fi->rotor, V(V_c), v_i, omega, V(theta), air_density(fi), V(mu),
                                V(weight), rotor_height(fi), &T, &Q, &lag) != AR_OK ||
        eom_rates(fi, Q, lag, domega, dvi) != AR_OK) {
        snprintf(err, n_err, "the rotor model has no finite solution at omega = %g rad/s, v_i = %g m/s; try a "
                 "smaller step", omega, v_i);
        return AR_ENUMERIC;
    }
    return AR_OK;
}

/* the rates of the step's states: (d omega/dt, d v_i/dt) with the dynamic inflow, else d omega/dt of
 * the quasi-steady inflow and d v_i/dt = 0 (v_i then an output, not a state) */
static int rates(FmuInstance *fi, double omega, double v_i, double *dw, double *dv, char *err, size_t n_err) {
    if (V(dynamic_inflow) != 0) return dynamic_rates(fi, omega, v_i, dw, dv, err, n_err);
    *dv = 0.;
    return domega(fi, omega, dw, err, n_err);
}

static int step(FmuInstance *fi, double t, double h, char *err, size_t n_err) {
    double t_end = t + h, t_on, w = V(omega), v = V(v_i), dt, kw[4], kv[4];
    int n, i;
    if (check_inputs(fi, err, n_err) != AR_OK) return AR_EINPUT;
    if (V(landed) != 0) return AR_OK; /* parked: omega held */
    if (V(rotor_deployed) != 0 || V(deployed) != 0) t_on = t;
    else if (t_end >= V(t_deploy) - 1e-9 * fmax(1.0, fabs(V(t_deploy)))) t_on = fmax(t, V(t_deploy));
    else return AR_OK;
    if (t_end > t_on) {
        dt = fmu_rk4_substeps(t_end - t_on, V(dt_internal), &n);
        if (n > FMU_MAX_SUBSTEPS) {
            snprintf(err, n_err, "the step of %g s needs more than %d RK4 substeps of at most dt_internal = %g s "
                     "(the documented bound): shorten the step or raise dt_internal", h, FMU_MAX_SUBSTEPS,
                     V(dt_internal));
            return AR_EINPUT;
        }
        for (i = 0; i < n; ++i) { /* autorotation.fmi.fmu_support.rk4, same operations, over (omega, v_i) */
            if (rates(fi, w, v, kw, kv, err, n_err) ||
                rates(fi, w + 0.5 * dt * kw[0], v + 0.5 * dt * kv[0], kw + 1, kv + 1, err, n_err) ||
                rates(fi, w + 0.5 * dt * kw[1], v + 0.5 * dt * kv[1], kw + 2, kv + 2, err, n_err) ||
                rates(fi, w + dt * kw[2], v + dt * kv[2], kw + 3, kv + 3, err, n_err))
                return AR_ENUMERIC;
            w = w + dt / 6.0 * (kw[0] + 2.0 * kw[1] + 2.0 * kw[2] + kw[3]);
            v = v + dt / 6.0 * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3]);
        }
        if (!isfinite(w) || !isfinite(v)) {
            if (V(dynamic_inflow) != 0)
                snprintf(err, n_err, "the state (omega, v_i) became (%g, %g); try a smaller step", w, v);
            else
                snprintf(err, n_err, "omega became %g; try a smaller step", w);
            return AR_ENUMERIC;
        }
    }
    V(omega) = w;
    if (V(dynamic_inflow) != 0) V(v_i) = v;
    if (V(rotor_deployed) == 0) V(deployment_time) = t_on;
    V(rotor_deployed) = 1.;
    return AR_OK;
}

const FmuModel fmu_model = {"rotor", fmu_vars, FMU_N_VARS, 1, 0, parameters, initialize, outputs, step};
