/* autorotation native kernel: the rotor in oblique flow (autorotation.physics.oblique), glue only.
 *
 * The blade elements over n_psi azimuths come from the generated loop ar_oblique_sections.c, the
 * inflow curves, Drees' coefficients, the advance ratio and the frame rotation from the generated
 * arx_drees, arx_oblique_curve_momentum / _johnson, arx_oblique_mu and arx_oblique_frame; this file
 * sums the sections (numpy's pairwise summation), averages over the azimuths and solves the
 * momentum balance for the mean induced velocity with the same two-sided bracket and Chandrupatla
 * iteration as oblique._solve_inflow (inflow.solve_momentum_inflow).  SI units.
 *
 * Conventions (oblique.py): V_c > 0 descent (air up through the disk), V_h the signed in-plane
 * speed of the air relative to the hub along the frame's x axis; H along +x, the side force along
 * +y = z x x, the rolling moment about +x (> 0: advancing side lifted; rotor counter-clockwise seen
 * from above), the pitching moment about +y.  At V_h == 0 thrust, torque, v_i and U_P are those of
 * ar_rotor_performance (the axial model), as oblique_performance returns Rotor.loads there. */
#ifndef AR_OBLIQUE_H
#define AR_OBLIQUE_H

#include "ar_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* oblique_performance's outputs (N, N m, m/s, W, rad/s^2; CdR and lambda_axial from this thrust and U_P,
 * stalled_fraction the azimuth mean of the stalled span over R - r_root) */
typedef struct {
    double thrust, torque, H, side_force, rolling_moment, pitching_moment, v_i, U_P, mu, profile_power,
        domega_dt, stalled_fraction, CdR, lambda_axial;
} ArObliqueOut;
#define AR_OBLIQUE_N_OUT 14

/* check the oblique options and input: n_psi in [1, AR_MAX_AZIMUTHS], gradient AR_GRADIENT_NONE or
 * AR_GRADIENT_DREES, V_h finite; AR_EINPUT with a message naming it */
int ar_oblique_check(int n_psi, int gradient, double V_h, char *err, size_t n_err);

/* oblique_performance: every output at (V_c, V_h, omega, theta, rho, mu, weight, height); height m
 * (ground effect; NAN: none) */
int ar_rotor_oblique(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                     double V_h, double omega, double theta, double rho, double mu, double weight,
                     double height, ArObliqueOut *out);

/* ar_rotor_oblique with a warm start of the inflow solve (guess as for ar_rotor_inflow, may be NULL: the
 * previous root and slope, updated; a secant from it, the bracketed solve as the fallback) */
int ar_rotor_oblique_from(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                          double V_h, double omega, double theta, double rho, double mu, double weight,
                          double height, ArInflowGuess *guess, ArObliqueOut *out);

/* ar_rotor_oblique_from for thrust, torque, H and side force (and v_i, U_P, mu, domega_dt, CdR,
 * lambda_axial) alone: the moments, the profile power and the stalled fraction are not computed (NAN);
 * the same bits for what it gives (the descent's rates need no more) */
int ar_rotor_oblique_forces_from(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient,
                                 double V_c, double V_h, double omega, double theta, double rho, double mu,
                                 double weight, double height, ArInflowGuess *guess, ArObliqueOut *out);

/* the same at a given mean induced velocity v_i (no inflow solve, no axial dispatch) */
int ar_rotor_oblique_at(const ArTables *t, ArWork *wk, const ArRotor *r, int n_psi, int gradient, double V_c,
                        double V_h, double omega, double theta, double rho, double mu, double v_i,
                        ArObliqueOut *out);

/* hub_loads_xy: the in-plane force (F_x, F_y) N and hub moment (M_x, M_y) N m in the fixed frame of the
 * in-plane air velocity (V_x, V_y) relative to the hub, from an ar_rotor_oblique result at
 * V_h = hypot(V_x, V_y) */
void ar_oblique_frame(ArWork *wk, const ArObliqueOut *o, double V_x, double V_y, double F[2], double M[2]);

/* CdR (eq. 21) and lambda_axial (eq. 22) from an oblique result's thrust and U_P (arx_rotor_derived) */
int ar_oblique_derived(ArWork *wk, const ArRotor *r, const ArObliqueOut *o, double omega, double rho,
                       double *CdR, double *lambda_axial);

/* ar_rotor_oblique at n points for one design (ArContext of ar_api.h); out is (n, AR_OBLIQUE_N_OUT) in
 * ArObliqueOut's order; height may be NULL; n_warm_cold != NULL: the inflow solve warm-started from one
 * point to the next (ar_rotor_oblique_from), the numbers of warm and cold solves written there; returns
 * the number of failed points (rows NaN) */
struct ArContext;
int ar_api_rotor_oblique(struct ArContext *c, const ArRotor *r, int n_psi, int gradient, int n, const double *V_c,
                         const double *V_h, const double *omega, const double *theta, const double *rho,
                         const double *mu, const double *weight, const double *height, double *out,
                         long *n_warm_cold);

#ifdef __cplusplus
}
#endif
#endif
