"""The flare's control laws: each a pure step ``command(state, est, p) -> (theta_cmd, state)`` on
arrays over Monte Carlo samples (state and est dicts of (N,) arrays, p a dict of numbers and
tables), so that the step could be generated to C; ``est`` carries the estimated height h (m), the
vertical speed v (m/s down), the vertical acceleration a_v (m/s^2 up), the measured rotor speed
omega (rad/s) and the period dt (s).

(a) :class:`StepFlare`: the paper's flare (section 3.4.1) fired on the *sensed* height: theta =
    theta_flare once h_est <= h_trigger (latched), the design pitch before.
(b) :class:`Tracking`: the optimal flare's schedule tracked by feedback, gain-scheduled on the
    estimated height: latched at h_est <= the optimal problem's flare height, then
        theta = theta*(h_est - v_est dt) + k_v (v_est - v*(h_est))
    with theta*(h), v*(h) the optimal solution's pitch and speed against height (the feed-forward
    taken at the height at the end of the period, over which the servo ramps).  Tuning: k_v =
    1.0 deg per m/s, the largest of (0, 0.5, 1, 2, 4) with no sample over the 2.24 g limit in the
    nominal Monte Carlo (``build_tools/benchmark_closed_loop.py tune``: p95 3.61, 1.86, 0.99,
    0.79, 0.74 m/s; P(g > 2.24) 0, 0, 0, 0.006, 0.026; 500 samples).
(c) :class:`.mpc.MPC`: the casadi flare problem re-solved on the estimated state every 0.2 s on a
    shrinking horizon to touchdown, warm-started (its own module, :mod:`.mpc`).
(d) :class:`ConstantDeceleration`: an explicit law from the kinematics alone: the deceleration that
    brings v to v_td at h_0 at a constant rate is a* = (v |v| - v_td^2) / (2 (h - h_0)); the flare
    fires once a* >= a_fire and then a PI loop on the deceleration error drives the pitch:
        theta = theta_design + k_p (a* - a_v) + k_i int (a* - a_v) dt
    with a* capped at a_max, and held once h_est < h_0 + h_hold.  Tuning: v_td = 0.3 m/s, h_0 =
    0.3 m (three altimeter biases), a_fire = 0.8 m/s^2 (it fires near 45 m), a_max = 0.9 g,
    k_p = 0 (integral only), k_i = 2 deg per m/s^2 s, h_hold = 0.2 m: from a grid over k_p in
    (0, 0.1, 0.2, 0.5), k_i in (0.5 .. 4), a_fire in (0.6 .. 2.5) with perfect sensors and the
    nominal servo (touchdown 0.33 m/s, peak 0.27 g).  The pitch acts on the deceleration at once
    (about 10 m/s^2 per degree at the flare's start: the step flare's 2.8 deg give 2.8 g), so a
    proportional path closes an algebraic loop: k_p = 0.1 is stable behind the nominal servo but
    diverges with an instant one (11 m/s touchdown), k_p = 0.5 diverges behind both.
"""
from __future__ import annotations

import math

import numpy as np

from ...simulation.scenario import G0


class StepFlare:
    name = "step"

    def __init__(self, theta_design: float, trigger_m: float = 20.0, theta_flare: float = 0.0):
        self.p = dict(theta_design=float(theta_design), trigger_m=float(trigger_m),
                      theta_flare=float(theta_flare))

    def init(self, n, trigger_offset_m=0.0):
        return dict(fired=np.zeros(n, dtype=bool), trigger=self.p["trigger_m"] + trigger_offset_m)

    @staticmethod
    def command(state, est, p, xp=np):
        fired = xp.logical_or(state["fired"], est["h"] <= state["trigger"])
        theta = xp.where(fired, p["theta_flare"], p["theta_design"])
        return theta, dict(state, fired=fired)


class Tracking:
    """(b) of the module docstring; ``result`` an :class:`OptimalFlareResult`."""

    name = "tracking"

    def __init__(self, result, k_v_deg_per_m_s: float = 1.0):
        hs = np.maximum.accumulate(np.asarray(result.h, dtype=float)[::-1])
        keep = np.concatenate([[True], np.diff(hs) > 0.0])
        self.p = dict(theta_design=float(result.design.theta_rad),
                      trigger_m=float(result.start["h"]), h_tab=hs[keep],
                      theta_tab=np.asarray(result.theta, dtype=float)[::-1][keep],
                      v_tab=np.asarray(result.v, dtype=float)[::-1][keep],
                      k_v=math.radians(k_v_deg_per_m_s))

    def init(self, n, trigger_offset_m=0.0):
        return dict(fired=np.zeros(n, dtype=bool), trigger=self.p["trigger_m"] + trigger_offset_m)

    @staticmethod
    def command(state, est, p, xp=np):
        fired = xp.logical_or(state["fired"], est["h"] <= state["trigger"])
        h_next = est["h"] - est["v"] * est["dt"]
        ff = xp.interp(h_next, p["h_tab"], p["theta_tab"])
        fb = p["k_v"] * (est["v"] - xp.interp(est["h"], p["h_tab"], p["v_tab"]))
        theta = xp.where(fired, ff + fb, p["theta_design"])
        return theta, dict(state, fired=fired)


class ConstantDeceleration:
    """(d) of the module docstring."""

    name = "decel"

    def __init__(self, theta_design: float, v_td_m_s: float = 0.3, h0_m: float = 0.3,
                 a_fire_m_s2: float = 0.8, a_max_g: float = 0.9, k_p_deg: float = 0.0,
                 k_i_deg: float = 2.0, h_hold_m: float = 0.2, trigger_m: float = 20.0):
        self.p = dict(theta_design=float(theta_design), v_td=float(v_td_m_s), h0=float(h0_m),
                      a_fire=float(a_fire_m_s2), a_max=float(a_max_g) * G0,
                      k_p=math.radians(k_p_deg), k_i=math.radians(k_i_deg), h_hold=float(h_hold_m),
                      trigger_m=float(trigger_m))

    def init(self, n, trigger_offset_m=0.0):
        # no trigger height of its own (it fires on a* >= a_fire): the trigger offset does not apply
        return dict(fired=np.zeros(n, dtype=bool), integral=np.zeros(n), h0=np.full(n, self.p["h0"]),
                    hold=np.full(n, np.nan))

    @staticmethod
    def command(state, est, p, xp=np):
        above = est["h"] - state["h0"]
        # v |v|: climbing (v < 0) asks for less deceleration, not more (a* = v^2/2h alone would
        # raise the pitch on a stage that balloons up and make it climb further)
        a_req = (est["v"] * xp.abs(est["v"]) - p["v_td"] ** 2) / (2.0 * xp.maximum(above, 1e-3))
        a_req = xp.clip(xp.where(above > 0.0, a_req, p["a_max"]), 0.0, p["a_max"])
        fired = xp.logical_or(state["fired"], xp.logical_and(a_req >= p["a_fire"], est["h"] <= p["trigger_m"] * 3.0))
        err = xp.where(fired, a_req - est["a_v"], 0.0)
        integral = state["integral"] + err * est["dt"]
        theta = p["theta_design"] + p["k_p"] * err + p["k_i"] * integral
        holding = xp.logical_and(fired, above < p["h_hold"])
        hold = xp.where(xp.logical_and(holding, xp.isnan(state["hold"])), theta, state["hold"])
        theta = xp.where(holding, hold, xp.where(fired, theta, p["theta_design"]))
        return theta, dict(state, fired=fired, integral=xp.where(holding, state["integral"], integral),
                           hold=hold)





class OpenLoopSchedule:
    """The optimal pitch against the time since the (sensed) flare height was crossed, with no
    feedback: the open-loop replay of :func:`autorotation.control.replay_fast` (``mode="time"``) in
    this loop, the reference the tracking controller is checked against."""

    name = "open-loop"

    def __init__(self, result):
        self.p = dict(theta_design=float(result.design.theta_rad), trigger_m=float(result.start["h"]),
                      t_tab=np.asarray(result.t, dtype=float), theta_tab=np.asarray(result.theta, dtype=float))

    def init(self, n, trigger_offset_m=0.0):
        return dict(fired=np.zeros(n, dtype=bool), t_fire=np.full(n, np.inf),
                    trigger=self.p["trigger_m"] + trigger_offset_m)

    @staticmethod
    def command(state, est, p, xp=np):
        now = xp.logical_and(xp.logical_not(state["fired"]), est["h"] <= state["trigger"])
        # the crossing time, back-interpolated from this sample's height and speed
        t_cross = est["t"] - (state["trigger"] - est["h"]) / xp.maximum(est["v"], 1e-6)
        t_fire = xp.where(now, t_cross, state["t_fire"])
        fired = xp.logical_or(state["fired"], now)
        tau = xp.where(fired, est["t"] + est["dt"] - t_fire, 0.0)
        theta = xp.where(fired, xp.interp(tau, p["t_tab"], p["theta_tab"]), p["theta_design"])
        return theta, dict(state, fired=fired, t_fire=t_fire)
CONTROLLERS = ("step", "tracking", "decel", "open-loop", "adaptive", "mpc")   # adaptive: .adaptive; "mpc": (c), in .mpc
