"""The closed loop's controller period as casadi functions, generated to C for controller.fmu.

One period of the loop of :func:`.simulate._fly` (steps 2-3 and the Kalman prediction of step 4),
built symbolically from the very functions the in-process loop calls (no second copy of a
formula): the sensors (:func:`.sensors.altimeter`, :func:`.sensors.accelerometer`,
:func:`.sensors.rotor_speed`), the Kalman update and prediction (:func:`.estimator.update`,
:func:`.estimator.predict`), the law's ``command`` (:mod:`.controllers`) and the servo
(:meth:`.actuator.ActuatorSpec.params`, :func:`.actuator.servo_step`), evaluated with
``xp=`` :data:`CASADI_LOOP`.  Per law ``<law>`` (``open-loop`` as ``open_loop``):

``ctrl_<law>_init(p) -> x0``
    the controller's initial state (``Law.init`` on one sample) and nothing else of ``x``;
``ctrl_<law>_tick(y, s, x, p) -> (x+, out)``
    one period.  ``y`` = (h m, v m/s down, a_v m/s^2 up, g m/s^2, omega rad/s, t s) the true
    values at the period's start; ``s`` = (n_h, n_a, n_w unit normal draws, lost 0/1, tick 0/1:
    the altimeter's sample clock ticked, h_delayed m: the height ``latency`` ago, b_h m, b_a m/s^2:
    the sample's sensor biases); ``x`` = (h_hat, v_hat, b_hat, theta_servo rad, c_0 .. c_3 the
    law's state: :data:`STATE_KEYS`); ``p`` = :data:`PARAMETERS` (SI and the units named);
    ``out`` = (theta_cmd rad, h_est m, v_est m/s, a_v_est m/s^2, omega_est rad/s).  With
    ``perfect`` = 1 the law sees the true (h, v, a_v, omega) and the filter is not run (as
    :attr:`.sensors.SensorSpec.perfect`).

What stays in C (fmu_controller.c): the seeded counter-based random numbers, the altimeter's
sample clock and its latency buffer (the heights of past periods), the parameter checks.  The
tracking, open-loop and adaptive laws' schedules (the optimal flare of the nominal design in still air,
:func:`autorotation.control.solve_optimal_flare`) are tables inside the generated C.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ...physics.backend import Casadi
from ...simulation.scenario import G0
from . import actuator as act
from . import estimator as kf
from . import sensors as sen
from .adaptive import AdaptiveTracking
from .controllers import ConstantDeceleration, OpenLoopSchedule, StepFlare, Tracking

LAWS = ("step", "tracking", "decel", "open-loop", "adaptive")   # controller.fmu's law = the index
STATE_KEYS = {"step": ("fired", "trigger"), "tracking": ("fired", "trigger"),
              "decel": ("fired", "integral", "h0", "hold"), "open-loop": ("fired", "t_fire", "trigger"),
              "adaptive": ("fired", "trigger", "integral")}
N_STATE = 8   # h_hat, v_hat, b_hat, theta_servo, c_0 .. c_3
N_Y, N_S, N_OUT = 6, 8, 5
# the tick's parameter vector (names as controller.fmu's parameters, control/closed_loop/fmu_spec.py)
PARAMETERS = ("dt", "perfect", "alt_noise", "alt_range", "accel_noise_density", "omega_noise",
              "kalman_gain_h", "kalman_gain_v", "kalman_gain_b", "servo_rate_limit", "servo_bandwidth",
              "servo_deadband", "servo_theta_min", "servo_theta_max", "theta_design", "trigger_height",
              "trigger_offset", "theta_flare", "k_v", "v_td", "h0", "a_fire", "a_max", "k_p", "k_i", "h_hold",
              "adaptive_k_i", "integral_max", "k_w")
CLASSES = {"step": StepFlare, "tracking": Tracking, "decel": ConstantDeceleration, "open-loop": OpenLoopSchedule,
           "adaptive": AdaptiveTracking}


class CasadiLoop(Casadi):
    """The casadi namespace of :mod:`autorotation.physics.backend` with what the loop's steps use
    besides: the logical operations, clip, isnan (``not x <= inf``: true for NaN only; casadi would
    simplify ``x != x`` to 0) and the constant inf."""

    def __init__(self):
        super().__init__()
        ca = self._ca
        self.logical_or, self.logical_and, self.logical_not = ca.logic_or, ca.logic_and, ca.logic_not
        self.inf = math.inf

    def clip(self, x, lo, hi):
        return self._ca.fmin(self._ca.fmax(x, lo), hi)

    def isnan(self, x):
        return self._ca.logic_not(x <= math.inf)


def law_parameters(law: str, P: dict, flare=None) -> dict:
    """The law's ``p`` dict (as its class's constructor builds it, the degree figures to rad) from
    the symbolic parameters ``P``; ``flare``: the optimal-flare result of the schedule laws."""
    if law == "step":
        return dict(theta_design=P["theta_design"], trigger_m=P["trigger_height"], theta_flare=P["theta_flare"])
    if law == "decel":
        return dict(theta_design=P["theta_design"], v_td=P["v_td"], h0=P["h0"], a_fire=P["a_fire"],
                    a_max=P["a_max"] * G0, k_p=P["k_p"] * act.DEG, k_i=P["k_i"] * act.DEG, h_hold=P["h_hold"],
                    trigger_m=P["trigger_height"])
    tables = CLASSES[law](flare).p   # the schedule tables (numbers); the scalars from P
    gains = {}
    if law in ("tracking", "adaptive"):
        gains["k_v"] = P["k_v"] * act.DEG
    if law == "adaptive":
        gains.update(k_i=P["adaptive_k_i"] * act.DEG, k_w=P["k_w"] * act.DEG, i_max=P["integral_max"])
    return dict(tables, theta_design=P["theta_design"], **gains)


def _as_sx(v):
    import casadi as ca

    v = np.asarray(v).ravel()[0] if isinstance(v, np.ndarray) else v
    return ca.SX(float(v)) if isinstance(v, (bool, np.bool_, int, float, np.floating)) else v


def functions(flare=None, laws=LAWS) -> list:
    """The casadi Functions ``ctrl_<law>_init`` and ``ctrl_<law>_tick`` of every law (module
    docstring); ``flare``: the optimal-flare result the tracking, open-loop and adaptive laws follow."""
    import casadi as ca

    xp = _namespace()
    out = []
    for law in laws:
        cname = law.replace("-", "_")
        y, s, x, pv = (ca.SX.sym(n, k) for n, k in (("y", N_Y), ("s", N_S), ("x", N_STATE), ("p", len(PARAMETERS))))
        P = {n: pv[i] for i, n in enumerate(PARAMETERS)}
        p = law_parameters(law, P, flare)
        keys = STATE_KEYS[law]
        # the initial state: Law.init on one sample with the symbolic trigger offset
        law_obj = object.__new__(CLASSES[law])   # an instance with the symbolic p (init may call super())
        law_obj.p = p
        st0 = law_obj.init(1, P["trigger_offset"])
        x0 = [_as_sx(st0[k]) for k in keys]
        out.append(ca.Function(f"ctrl_{cname}_init", [pv], [ca.vertcat(*x0, *[ca.SX(0.0)] * (4 - len(keys)))],
                               ["p"], ["c0"]))
        # one period
        h, v, a_v, g, w, t = (y[i] for i in range(N_Y))
        n_h, n_a, n_w, lost, tick, h_del, b_h, b_a = (s[i] for i in range(N_S))
        dt = P["dt"]
        spec = SimpleNamespace(alt_noise_m=P["alt_noise"], alt_range_m=P["alt_range"],
                               accel_noise_density=P["accel_noise_density"], omega_noise=P["omega_noise"])
        spec.accel_sigma = lambda dt_s, xp_=math: sen.SensorSpec.accel_sigma(spec, dt_s, xp_)
        gain = (P["kalman_gain_h"], P["kalman_gain_v"], P["kalman_gain_b"])
        x_hat = (x[0], x[1], x[2])
        z, valid = sen.altimeter(h_del, b_h, n_h, lost > 0.5, spec, xp)
        upd = kf.update(x_hat, z, xp.logical_and(valid, tick > 0.5), gain, xp)
        f = a_v + g                                          # the specific force (plant.py)
        f_m = sen.accelerometer(f, b_a, n_a, spec, dt, xp)
        perfect = P["perfect"] > 0.5
        est = dict(h=xp.where(perfect, h, upd[0]), v=xp.where(perfect, v, upd[1]),
                   a_v=xp.where(perfect, a_v, f_m - upd[2] - G0),
                   omega=xp.where(perfect, w, sen.rotor_speed(w, n_w, spec)), t=t, dt=dt)
        cstate = {k: x[4 + i] for i, k in enumerate(keys)}
        cmd, cnew = CLASSES[law].command(cstate, est, p, xp)
        servo = act.ActuatorSpec.params(SimpleNamespace(
            rate_limit_deg_s=P["servo_rate_limit"], bandwidth_hz=P["servo_bandwidth"],
            deadband_deg=P["servo_deadband"], theta_min_deg=P["servo_theta_min"],
            theta_max_deg=P["servo_theta_max"]), dt, xp)
        th = act.servo_step(x[3], cmd, servo, 1.0, xp)
        pred = kf.predict(upd, f_m, G0, dt)   # the filter's g: standard gravity (simulate.py)
        x_new = [xp.where(perfect, x_hat[i], pred[i]) for i in range(3)] + [th]
        x_new += [_as_sx(cnew[k]) for k in keys] + [x[4 + i] for i in range(len(keys), 4)]
        out.append(ca.Function(f"ctrl_{cname}_tick", [y, s, x, pv],
                               [ca.vertcat(*x_new), ca.vertcat(cmd, est["h"], est["v"], est["a_v"], est["omega"])],
                               ["y", "s", "x", "p"], ["x_next", "out"]))
    return out


def write(directory, flare=None) -> list:
    """Write ``ctrl_generated.c`` / ``.h`` (casadi's C of :func:`functions`) into ``directory``;
    returns the file names."""
    import casadi as ca
    from pathlib import Path

    if flare is None:
        flare = nominal_flare()
    cg = ca.CodeGenerator("ctrl_generated.c", {"with_header": True, "with_export": False,
                                                "casadi_real": "double", "casadi_int": "long long int"})
    for fn in functions(flare):
        cg.add(fn)
    cg.generate(str(Path(directory)) + "/")
    return ["ctrl_generated.c", "ctrl_generated.h"]


def nominal_flare():
    """The optimal flare of the nominal design in still air (:func:`.simulate.make_controller`'s)."""
    from ...simulation.descent import Design, Scenario
    from ..solve import solve_optimal_flare, still_air

    flare = solve_optimal_flare(Design(), still_air(Scenario()))
    if not flare.converged:
        raise RuntimeError(f"the optimal flare to track did not solve: {flare.message}")
    return flare


CASADI_LOOP = None


def _namespace():
    global CASADI_LOOP
    if CASADI_LOOP is None:
        CASADI_LOOP = CasadiLoop()
    return CASADI_LOOP
