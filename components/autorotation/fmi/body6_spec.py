"""body.fmu's six-degree-of-freedom variables (issue 27, item 8; VR 48-78; :mod:`.native_spec` lists
them in the body's table): the parameter ``dof`` (3, the default: today's translation-only body,
bit for bit; 6: the rigid body of :func:`autorotation.physics.six_dof_body.body_rates`, the same
Python as the in-process ``Scenario(dof=6)``, generated C ``ar_body6``,
:mod:`autorotation.native.body6_expressions`), the rotor's hub loads in body axes as inputs, the
attitude, body rates, tilt and the hub's air velocity as outputs.

Frames as :mod:`autorotation.physics.rigid_body`: earth x east, y north, h up; body z_b along the
stage towards the hub; the Z-Y-X Euler angles (phi, theta_b, psi_b) as rotor.fmu's inputs (which
descent6.ssp leaves at 0: the body hands the rotor the hub's air velocity in hub axes).  With
dof = 6 the position x, y and the velocities are the centre of mass's, h is the stage's base
(touchdown at h = 0), v = -v_h the centre of mass's descent speed, and the rotor's thrust (the
input ``thrust``, held over the step with the issue-30 corrections as in dof = 3) acts along z_b.
"""
from __future__ import annotations

from ..physics.body import STAGE_LENGTH_M
from ..physics.stage_aero import SLENDER_BODY_CN_ALPHA
from .fmu_variables import Var, input_variable as _i, output_variable as _o, parameter as _p

DOF_CHOICES = (3, 6)


# the inputs that the released outputs a_v, g_load, stage_drag (the stage's air velocity and the hub
# force rotated into earth axes) and air_velocity_x/y (the hub's wind) depend on with dof = 6, too
SIX_DOF_LOAD_DEPS = ("hub_force_x", "hub_force_y", "wind_u", "wind_v")
HUB_AIR_DEPS = ("wind_hub_u", "wind_hub_v")


def body6_variables() -> list[Var]:
    """The 6-DOF variables (module docstring)."""
    return [
        _p("dof", 48, "Integer", 3, "degrees of freedom: 3 (translation, the disk held horizontal: the released "
                                   "body) or 6 (the rigid stage and rotor, attitude and body rates states; "
                                   "docs/fmi.md) [1]"),
        _p("rotor_height", 49, "Real", STAGE_LENGTH_M, "dof = 6: the hub above the stage's base (the rotor and "
                                                       "control mass there) [m]", "m"),
        _p("stage_cn_alpha", 50, "Real", SLENDER_BODY_CN_ALPHA, "dof = 6: the stage's windward-end normal-force "
                                                                "slope (Barrowman; 0..10, 0: none) [1/rad]", "1/rad"),
        _p("phi0", 51, "Real", 0.0, "dof = 6: roll angle (Z-Y-X) at the deployment [rad]", "rad"),
        _p("theta0", 52, "Real", 0.0, "dof = 6: pitch angle at the deployment [rad]", "rad"),
        _p("psi0", 53, "Real", 0.0, "dof = 6: yaw angle at the deployment [rad]", "rad"),
        _i("hub_force_x", 54, 0.0, "dof = 6: the rotor's in-plane force on the hub along x_b (its H-force, body "
                                   "axes; the force along z_b is the input thrust) [N]", "N"),
        _i("hub_force_y", 55, 0.0, "dof = 6: the rotor's in-plane force on the hub along y_b [N]", "N"),
        _i("hub_moment_x", 56, 0.0, "dof = 6: the rotor's moment on the hub about x_b (connect "
                                    "rotor.flap_hub_moment_x) [N.m]", "N.m"),
        _i("hub_moment_y", 57, 0.0, "dof = 6: the rotor's moment on the hub about y_b (connect "
                                    "rotor.flap_hub_moment_y) [N.m]", "N.m"),
        _i("omega", 58, 0.0, "dof = 6: rotor speed, its angular momentum I_rotor omega along z_b (connect "
                             "rotor.omega) [rad/s]", "rad/s"),
        _i("I_rotor", 59, 0.0, "dof = 6: the rotor's spin inertia (connect rotor.I_rotor; > 0) [kg.m2]", "kg.m2"),
        _i("wind_hub_u", 60, 0.0, "dof = 6: wind towards east at the hub (connect an atmosphere at h_hub); "
                                  "wind_u, wind_v are then the wind at mid-stage (an atmosphere at h_mid) [m/s]",
           "m/s"),
        _i("wind_hub_v", 61, 0.0, "dof = 6: wind towards north at the hub [m/s]", "m/s"),
        _o("phi", 62, 0.0, "roll angle of the Z-Y-X attitude (0 with dof = 3) [rad]", "rad"),
        _o("theta_b", 63, 0.0, "pitch angle [rad]", "rad"),
        _o("psi_b", 64, 0.0, "yaw angle (connect rotor.psi_b) [rad]", "rad"),
        _o("p", 65, 0.0, "body roll rate about x_b (state; connect rotor.p) [rad/s]", "rad/s"),
        _o("q", 66, 0.0, "body pitch rate about y_b (state; connect rotor.q) [rad/s]", "rad/s"),
        _o("r", 67, 0.0, "body yaw rate about z_b (state; connect rotor.r) [rad/s]", "rad/s"),
        _o("tilt", 68, 0.0, "angle of the stage axis z_b from the vertical [rad]", "rad"),
        _o("max_tilt", 69, 0.0, "largest tilt so far, over the RK4 substeps (state) [rad]", "rad"),
        _o("h_hub", 70, 3000.0 + STAGE_LENGTH_M, "height of the hub (dof = 3: h + rotor_height) [m]", "m"),
        _o("h_mid", 71, 3000.0 + 0.5 * STAGE_LENGTH_M, "height of the stage's mid-length [m]", "m"),
        _o("hub_air_up", 72, 0.0, "air velocity relative to the hub along the shaft z_b (connect rotor.V_c; dof "
                                  "= 3: v; with dof = 6 air_velocity_x/y are the hub's along x_b, y_b, omega_b x "
                                  "r_hub included: rotor.fmu then works in the hub frame, its attitude inputs 0) "
                                  "[m/s]", "m/s", deps=HUB_AIR_DEPS),
        *[_o(f"quat{k}", 73 + k, 1.0 if k == 0 else 0.0, f"attitude quaternion component q{k}, body to earth "
                                                          "(state) [1]") for k in range(4)],
        _o("h_cg", 77, 0.0, "dof = 6: height of the centre of mass (state; set at the deployment from h and "
                            "the attitude phi0, theta0, psi0, with the mass properties of the inputs then) [m]", "m"),
        _o("attitude_free", 78, False, "dof = 6: the attitude is a state, from the first step with the input "
                                       "rotor_deployed on (before: the stowed fall, translation only, upright, "
                                       "as the in-process 6-DOF's; state) [1]", typ="Boolean", initial="exact"),
    ]
