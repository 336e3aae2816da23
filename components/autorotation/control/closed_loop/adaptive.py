"""An adaptive tracking law for the flare: the optimal schedule tracked with an integral of the
speed error and a rotor-speed term, to take out the model-form error of the inflow model that the
schedule was optimised for (docs/closed_loop.md, "Adapting to the inflow model").

The schedule theta*(h), v*(h), omega*(h) is the optimal flare's (:class:`.controllers.Tracking`'s
tables and its trigger, the optimal problem's flare height on the *sensed* height).  Once fired:

    e_v = v_est - v*(h_est)                      (m/s; > 0: descending faster than planned)
    e_w = omega_meas - omega*(h_est)             (rad/s; > 0: more rotor energy than planned)
    I  <- clip(I + e_v dt, -I_max, I_max)        (m; anti-windup)
    theta = theta*(h_est - v_est dt) + k_v e_v + k_i I + k_w e_w

The integral is the adaptation: a rotor whose inflow makes it deliver less thrust at a pitch than
the schedule expects keeps e_v > 0, and I raises the pitch until the speed follows v*(h); it adapts
the pitch offset the model error needs (the deceleration's pitch sensitivity, ~10 m/s^2 per
degree at the flare's start, makes a constant thrust bias a constant pitch offset).  The
rotor-speed term schedules on omega: a rotor spinning faster than planned holds kinetic energy
that the flare may spend (more pitch), a slower one less.

Tuning: k_v = 1 deg per m/s (the tracking law's), k_i = 2 deg per (m/s s), k_w = 0, I_max = 3 m.
Screened with perfect sensors and the nominal servo, one flight per inflow model (touchdown m/s,
paper / momentum / johnson): k_i = 0 (the tracking law) 0.118 / 0.869 / 1.147; k_i = 2: 0.125 /
0.221 / 0.165; k_i = 5: 0.170 / 0.188 / 0.165; k_i = 2 with k_w = 0.1 deg per rad/s: 0.151 / 0.225
/ 0.206.  k_i = 2 takes out most of the model-form error at the least cost on the paper inflow; the
rotor-speed term did not help and is off by default.  The Monte Carlo with the inflow model drawn:
studies/closed_loop_flare.ipynb, ``benchmark_closed_loop.py adapt``.
"""
from __future__ import annotations

import math

import numpy as np

from .controllers import Tracking


class AdaptiveTracking(Tracking):
    """The law of the module docstring; ``result`` an :class:`OptimalFlareResult`.  Gains in
    degrees: ``k_v_deg_per_m_s`` (proportional on the speed error), ``k_i_deg_per_m`` (integral of
    the speed error, deg per m/s s), ``k_w_deg_s_per_rad`` (rotor-speed error, deg per rad/s) and
    ``integral_max_m`` (the anti-windup bound on the integral, m)."""

    name = "adaptive"

    def __init__(self, result, k_v_deg_per_m_s: float = 1.0, k_i_deg_per_m: float = 2.0,
                 k_w_deg_s_per_rad: float = 0.0, integral_max_m: float = 3.0):
        super().__init__(result, k_v_deg_per_m_s)
        hs = np.maximum.accumulate(np.asarray(result.h, dtype=float)[::-1])
        keep = np.concatenate([[True], np.diff(hs) > 0.0])
        self.p.update(omega_tab=np.asarray(result.omega, dtype=float)[::-1][keep],
                      k_i=math.radians(k_i_deg_per_m), k_w=math.radians(k_w_deg_s_per_rad),
                      i_max=float(integral_max_m))

    def init(self, n, trigger_offset_m=0.0):
        return dict(super().init(n, trigger_offset_m), integral=np.zeros(n))

    @staticmethod
    def command(state, est, p, xp=np):
        fired = xp.logical_or(state["fired"], est["h"] <= state["trigger"])
        h_next = est["h"] - est["v"] * est["dt"]
        ff = xp.interp(h_next, p["h_tab"], p["theta_tab"])
        e_v = est["v"] - xp.interp(est["h"], p["h_tab"], p["v_tab"])
        e_w = est["omega"] - xp.interp(est["h"], p["h_tab"], p["omega_tab"])
        integral = xp.where(fired, xp.clip(state["integral"] + e_v * est["dt"], -p["i_max"], p["i_max"]), 0.0)
        theta = xp.where(fired, ff + p["k_v"] * e_v + p["k_i"] * integral + p["k_w"] * e_w, p["theta_design"])
        return theta, dict(state, fired=fired, integral=integral)
