"""rotor.fmu's blade-flapping variables (issue 27, VR 75-90; :mod:`.native_spec` lists them in the
rotor's table) and the flapping constants of its ``fmu_model.h``.

The flapping is :func:`autorotation.physics.flapping.quasi_steady_flapping` with the hub moment and
tip-path-plane tilt of the same module, evaluated by the generated ``ar_flap``
(:mod:`autorotation.native.flap_expressions`); the hub parameters default to :class:`HubFlap`'s,
the 6-DOF model's (a central hinge, no spring, no precone, no delta_3), the rates and attitude to 0.
"""
from __future__ import annotations

from ..physics.flapping import DELTA3_LIMIT_RAD, HINGE_OFFSET_MAX_FRACTION, PRECONE_LIMIT_RAD, HubFlap
from .fmu_variables import Var, input_variable, output_variable, parameter

FLAP_INPUTS = ("p", "q", "phi", "theta_b", "psi_b")   # the new inputs the flap outputs depend on (r does not)


def flap_variables(loads: tuple) -> list[Var]:
    """The flapping's variables; ``loads``: the inputs the rotor's loads depend on (the flap outputs
    depend on them and on FLAP_INPUTS)."""
    flap = tuple(loads) + FLAP_INPUTS
    hub = HubFlap()
    return [
        input_variable("p", 75, 0.0, "body roll rate about x_b (the 6-DOF table's p) [rad/s]", "rad/s"),
        input_variable("q", 76, 0.0, "body pitch rate about y_b [rad/s]", "rad/s"),
        input_variable("r", 77, 0.0, "body yaw rate about z_b (the shaft; does not enter the quasi-steady "
                                     "flapping) [rad/s]", "rad/s"),
        input_variable("phi", 78, 0.0, "roll angle of the Z-Y-X attitude, earth x east, y north, z up (the "
                                       "6-DOF table's roll) [rad]", "rad"),
        input_variable("theta_b", 79, 0.0, "pitch angle of the Z-Y-X attitude (the 6-DOF table's pitch) [rad]",
                       "rad"),
        input_variable("psi_b", 80, 0.0, "yaw angle of the Z-Y-X attitude (the 6-DOF table's yaw) [rad]", "rad"),
        parameter("hinge_offset", 81, "Real", hub.hinge_offset_m, "flap hinge offset e from the shaft, in "
                                                                  "[0, R/2) [m]", "m"),
        parameter("flap_spring", 82, "Real", hub.flap_spring_N_m_rad, "flap spring K_beta per blade, >= 0 "
                                                                      "[N.m/rad]", "N.m/rad"),
        parameter("precone", 83, "Real", hub.precone_rad, "precone beta_p, the spring's neutral angle, in "
                                                          "[-20, 20] deg [rad]", "rad"),
        parameter("delta3", 84, "Real", hub.delta3_rad, "pitch-flap coupling delta_3, theta reduced by "
                                                        "tan(delta_3) (beta - beta_p), in [-75, 75] deg [rad]", "rad"),
        output_variable("beta_0", 85, 0.0, "coning angle of the quasi-steady flapping, positive up (0 stowed, "
                                           "parked or at omega = 0) [rad]", "rad", deps=flap),
        output_variable("beta_1c", 86, 0.0, "longitudinal flap harmonic, beta = beta_0 + beta_1c cos psi + "
                                            "beta_1s sin psi, psi from x_b [rad]", "rad", deps=flap),
        output_variable("beta_1s", 87, 0.0, "lateral flap harmonic [rad]", "rad", deps=flap),
        output_variable("flap_hub_moment_x", 88, 0.0, "the flapping blades' moment on the hub about x_b: "
                                                      "(N_b/2)(K_beta + e S_b omega^2) beta_1s + N_b (I_b + "
                                                      "e S_b) omega q [N.m]", "N.m", deps=flap),
        output_variable("flap_hub_moment_y", 89, 0.0, "the flapping blades' moment on the hub about y_b: "
                                                      "-(N_b/2)(K_beta + e S_b omega^2) beta_1c - N_b (I_b + "
                                                      "e S_b) omega p [N.m]", "N.m", deps=flap),
        output_variable("tpp_tilt", 90, 0.0, "tilt of the tip-path plane's normal from the shaft, "
                                             "atan(sqrt(beta_1c^2 + beta_1s^2)) [rad]", "rad", deps=flap),
        # issue 27 item 8: the flapped blades' loads (six degrees of freedom)
        parameter("flapped_loads", 91, "Boolean", False, "thrust, torque, H_x, H_y and hub_moment_x/y from the "
                                                         "flapped blades (flapping.flapped_blade_loads over n_psi "
                                                         "azimuths in the hub frame, SixDofModel.core's step 4; "
                                                         "blades rigid while V_c > 0.2 omega R, as the in-process "
                                                         "spin-up); false: the rigid disk's, as released [1]"),
        *(output_variable(f"hub_force_{k}", 92 + i, 0.0, f"the rotor's force on the hub along {k}_b, body (hub) "
                                                         "axes: (H_x, H_y, thrust) when the air velocity inputs "
                                                         "are in hub axes (descent6.ssp) [N]", "N", deps=flap)
          for i, k in enumerate("xyz")),
    ]


def flap_constants() -> dict:
    """The rotor's flapping constants: HubFlap's limits and the flapping's lift slope of each airfoil
    (codegen.AIRFOIL_TABLES order; six_dof.polar_lift_slope, as SixDofModel takes it)."""
    from ..native.codegen import AIRFOIL_TABLES
    from ..physics.polars import packaged_polar
    from ..simulation.six_dof import polar_lift_slope

    from ..simulation.six_dof_descent import SPIN_UP_INFLOW_RATIO

    out = {"PRECONE_LIMIT_RAD": PRECONE_LIMIT_RAD, "DELTA3_LIMIT_RAD": DELTA3_LIMIT_RAD,
           "HINGE_OFFSET_MAX_FRACTION": HINGE_OFFSET_MAX_FRACTION, "SPIN_UP_INFLOW_RATIO": SPIN_UP_INFLOW_RATIO}
    for i, name in enumerate(AIRFOIL_TABLES):
        out[f"LIFT_SLOPE_{i}"] = polar_lift_slope(packaged_polar(name))
    return out
