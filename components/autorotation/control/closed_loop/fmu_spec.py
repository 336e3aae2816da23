"""controller.fmu's interface (issue 28 item 4): the closed-loop flare controller of
:mod:`autorotation.control.closed_loop` -- sensors, Kalman filter, control law, servo -- as a native
FMU (its C: ``fmi/c/fmu_controller.c`` over the casadi-generated period of :mod:`.loop_codegen`).
The table of :mod:`autorotation.fmi.native_spec`'s kind, kept here in the control layer because its
defaults are the in-process loop's nominal figures, taken from their dataclasses and the laws'
constructors (nothing is restated); build_tools/fmu_specs.py adds it to native_spec's for the build.

Value references: parameters 0-36, inputs 40-44, outputs 50-57.  References 60-95 have no
variable: fmu_controller.c keeps the loop's state there (the filter, the servo, the law's state,
the period counter, the sensor biases, the last outputs and the altimeter's latency buffer), so
that fmi2Get/SetFMUstate and their serialisation carry it with the variables.
"""
from __future__ import annotations

import inspect
import math

from ...fmi.fmu_variables import Var, input_variable as _i, output_variable as _o, parameter as _p

MODEL_IDENTIFIER = "FlareController"
DESCRIPTION = ("Closed-loop flare controller of the autorotation core (autorotation.control.closed_loop): "
               "altimeter, accelerometer and rotor-speed sensors with seeded noise, bias, latency and "
               "dropouts, a steady-state Kalman filter, the control law (step, tracking, decel, open-loop, adaptive) "
               "and the collective servo, one casadi-generated period every 1/rate_hz")
DEFAULT_EXPERIMENT = (0.0, 10.0, 0.02)
LAW_NAMES = ("step", "tracking", "decel", "open-loop", "adaptive")   # the Integer parameter law's values
PRIVATE_VR = 60   # the first value reference of the loop's state (fmu_controller.c)


def _default(cls, name):
    return inspect.signature(cls.__init__).parameters[name].default


def header_constants() -> dict:
    """fmu_model.h's constants: the first private value reference, the tick's parameter count."""
    from .loop_codegen import PARAMETERS

    return {"PRIVATE_VR": PRIVATE_VR, "N_PARAMS": len(PARAMETERS)}


def controller_variables() -> list[Var]:
    """The variables of controller.fmu, in value-reference order."""
    from ...simulation.descent import Design
    from . import actuator as act
    from . import estimator as kf
    from . import sensors as sen
    from .adaptive import AdaptiveTracking
    from .controllers import ConstantDeceleration, StepFlare, Tracking
    from .simulate import DEFAULT_RATE_HZ

    s, a = sen.NOMINAL, act.NOMINAL
    gain = kf.steady_gain(s, 1.0 / DEFAULT_RATE_HZ)
    dec = lambda n: float(_default(ConstantDeceleration, n))
    ada = lambda n: float(_default(AdaptiveTracking, n))
    outs = ("h", "v", "omega")   # a_v and g enter one period late (fmu_controller.c): no algebraic loop
    return [
        _p("law", 0, "Integer", 1, "control law: 0 = step flare on the sensed height, 1 = the optimal schedule "
                                   "tracked by feedback, 2 = constant deceleration (PI), 3 = the open-loop "
                                   "schedule (autorotation.control.closed_loop.controllers), 4 = the "
                                   "schedule tracked with an integral of the speed error (adaptive.py) [1]"),
        _p("seed", 1, "Integer", 0, "seed of the sensor noise, dropouts and biases (counter-based: the same "
                                    "seed gives the same numbers) [1]"),
        _p("rate_hz", 2, "Real", float(DEFAULT_RATE_HZ), "control rate 1/dt, [1, 1000] [Hz]", "Hz"),
        _p("perfect_sensors", 3, "Boolean", False, "the law sees the true h, v, a_v, omega (no sensor, no "
                                                   "filter) [1]"),
        _p("alt_noise", 4, "Real", s.alt_noise_m, "altimeter noise sigma_h, >= 0 [m]", "m"),
        _p("alt_bias", 5, "Real", s.alt_bias_m, "altimeter bias half-width b: b_h ~ U(-b, b) per run, >= 0 [m]", "m"),
        _p("alt_rate", 6, "Real", s.alt_rate_hz, "altimeter sample rate, (0, 1000] [Hz]", "Hz"),
        _p("alt_latency", 7, "Real", s.alt_latency_s, "altimeter latency, >= 0, at most 15 control periods "
                                                      "(the latency buffer) [s]", "s"),
        _p("alt_dropout", 8, "Real", s.alt_dropout, "probability that an altimeter reading is lost, [0, 1) [1]"),
        _p("alt_range", 9, "Real", s.alt_range_m, "altimeter range: a reading beyond it is invalid, > 0 [m]", "m"),
        _p("accel_noise_density", 10, "Real", s.accel_noise_density, "accelerometer noise density, >= 0 "
                                                                     "[m/s2/sqrt(Hz)]", "m/s2/sqrt(Hz)"),
        _p("accel_bias", 11, "Real", s.accel_bias_m_s2, "accelerometer bias half-width: b_a ~ U(-b, b) per run, "
                                                        ">= 0 [m/s2]", "m/s2"),
        _p("omega_noise", 12, "Real", s.omega_noise, "rotor-speed sensor relative noise sigma_w, >= 0 [1]"),
        _p("kalman_gain_h", 13, "Real", float(gain[0]), "steady-state Kalman gain on h (estimator.steady_gain "
                                                        "of the nominal sensors at 50 Hz) [1]"),
        _p("kalman_gain_v", 14, "Real", float(gain[1]), "steady-state Kalman gain on v [1/s]", "1/s"),
        _p("kalman_gain_b", 15, "Real", float(gain[2]), "steady-state Kalman gain on the accelerometer bias "
                                                        "[1/s2]", "1/s2"),
        _p("servo_rate_limit", 16, "Real", a.rate_limit_deg_s, "servo rate limit, 0: none, >= 0 [deg/s]", "deg/s"),
        _p("servo_bandwidth", 17, "Real", a.bandwidth_hz, "servo first-order bandwidth, 0: instant, >= 0 [Hz]",
           "Hz"),
        _p("servo_deadband", 18, "Real", a.deadband_deg, "servo deadband (full width), >= 0 [deg]", "deg"),
        _p("servo_theta_min", 19, "Real", a.theta_min_deg, "servo travel, lower end (< servo_theta_max) [deg]",
           "deg"),
        _p("servo_theta_max", 20, "Real", a.theta_max_deg, "servo travel, upper end [deg]", "deg"),
        _p("rigging_offset", 21, "Real", 0.0, "blade pitch minus servo position (rigging error) [rad]", "rad"),
        _p("theta_design", 22, "Real", float(Design().theta_rad), "collective before the flare (the design "
                                                                  "pitch) [rad]", "rad"),
        _p("trigger_height", 23, "Real", float(_default(StepFlare, "trigger_m")),
           "step law: the sensed height that fires the flare; decel: it fires below 3 x this [m]", "m"),
        _p("trigger_offset", 24, "Real", 0.0, "error of the trigger height (step, tracking, open-loop: added to "
                                              "it) [m]", "m"),
        _p("theta_flare", 25, "Real", float(_default(StepFlare, "theta_flare")), "step law: the flare pitch [rad]",
           "rad"),
        _p("k_v", 26, "Real", float(_default(Tracking, "k_v_deg_per_m_s")),
           "tracking and adaptive laws: feedback gain on the speed error [deg/(m/s)]", "deg.s/m"),
        _p("v_td", 27, "Real", dec("v_td_m_s"), "decel law: target touchdown speed [m/s]", "m/s"),
        _p("h0", 28, "Real", dec("h0_m"), "decel law: height the target speed is aimed at [m]", "m"),
        _p("a_fire", 29, "Real", dec("a_fire_m_s2"), "decel law: required deceleration that fires it [m/s2]",
           "m/s2"),
        _p("a_max", 30, "Real", dec("a_max_g"), "decel law: cap of the required deceleration, in g [1]"),
        _p("k_p", 31, "Real", dec("k_p_deg"), "decel law: proportional gain [deg/(m/s2)]", "deg.s2/m"),
        _p("k_i", 32, "Real", dec("k_i_deg"), "decel law: integral gain [deg/(m/s2 s)]", "deg.s/m"),
        _p("h_hold", 33, "Real", dec("h_hold_m"), "decel law: the pitch is held below h0 + h_hold [m]", "m"),
        _p("adaptive_k_i", 34, "Real", ada("k_i_deg_per_m"), "adaptive law: gain on the integral of the speed "
                                                            "error [deg/m]", "deg/m"),
        _p("integral_max", 35, "Real", ada("integral_max_m"), "adaptive law: anti-windup bound on the integral of "
                                                             "the speed error, >= 0 [m]", "m"),
        _p("k_w", 36, "Real", ada("k_w_deg_s_per_rad"), "adaptive law: gain on the rotor-speed error "
                                                       "[deg/(rad/s)]", "deg.s/rad"),
        _i("h", 40, 50.0, "true height above ground (connect body.h) [m]", "m"),
        _i("v", 41, 10.0, "true descent speed, positive down (connect body.v) [m/s]", "m/s"),
        _i("a_v", 42, 0.0, "true vertical acceleration, positive up (connect body.a_v): the accelerometer "
                           "senses a_v + g, one control period late [m/s2]", "m/s2"),
        _i("g", 43, 9.80665, "gravitational acceleration (connect atmosphere.g) [m/s2]", "m/s2"),
        _i("omega", 44, 100.0, "true rotor speed (connect rotor.omega) [rad/s]", "rad/s"),
        _o("theta", 50, float(Design().theta_rad), "collective pitch to the rotor: the servo's mean "
                                                   "position over the period (it ramps from the period's "
                                                   "start to theta_servo) + rigging_offset (connect "
                                                   "rotor.theta) [rad]", "rad", deps=outs),
        _o("theta_servo", 51, float(Design().theta_rad), "servo position at the end of the period [rad]", "rad",
           deps=outs),
        _o("theta_cmd", 52, float(Design().theta_rad), "the law's command this period [rad]", "rad", deps=outs),
        _o("h_est", 53, 50.0, "estimated height (Kalman filter; the true one with perfect_sensors) [m]", "m",
           deps=outs),
        _o("v_est", 54, 10.0, "estimated descent speed [m/s]", "m/s", deps=outs),
        _o("a_v_est", 55, 0.0, "estimated vertical acceleration (accelerometer less the estimated bias and g) "
                               "[m/s2]", "m/s2", deps=outs),
        _o("omega_est", 56, 100.0, "measured rotor speed [rad/s]", "rad/s", deps=outs),
        _o("fired", 57, False, "the law has fired its flare (latched) [1]", typ="Boolean", deps=outs),
    ]


