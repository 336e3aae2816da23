"""The collective servo: deadband, first-order bandwidth, rate limit and travel, as one pure
discrete step over the control period dt (arrays over Monte Carlo samples).

    e = theta_cmd - theta,  e' = 0 where |e| <= deadband/2 (the servo does not move for an error
    inside its deadband), else e
    d theta = clip(e' (1 - exp(-dt/tau)), -r dt, +r dt),  tau = 1/(2 pi f_bw)
    theta+ = clip(theta + d theta, theta_min, theta_max)

(the exact step of the first-order lag d theta/dt = (theta_cmd - theta)/tau, then the rate limit
and the travel).  The plant sees theta move linearly from theta to theta+ over the period (the
servo's ramp).  A rate limit of 0 or a bandwidth of 0 mean "no limit" / "instant"
(:data:`IDEAL`).

Nominal figures (:data:`NOMINAL`): rate limit 60 deg/s (issue 28's example of a collective servo;
typical, unverified), bandwidth 5 Hz (typical of a small digital servo, unverified), deadband
0.1 deg (typical, unverified), travel -10 .. 20 deg (the optimal flare's own pitch bounds,
:class:`autorotation.control.problem.FlareSettings`), rigging offset +-0.25 deg (the robust
study's pitch tolerance, :mod:`autorotation.simulation.footprint`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

DEG = math.pi / 180.0   # rad per degree: x * DEG is math.radians(x) bit for bit (CPython's degToRad)

def check_numbers(spec, nonnegative=True, skip=()):
    """ValueError naming the first field of the dataclass ``spec`` (not in ``skip``, not a tuple)
    that is not a finite number (or, with ``nonnegative``, is below 0)."""
    for f in fields(spec):
        v = getattr(spec, f.name)
        if f.name in skip or isinstance(v, tuple):
            continue
        if isinstance(v, bool) or not math.isfinite(float(v)) or (nonnegative and float(v) < 0.0):
            raise ValueError(f"{f.name} must be a finite number{' >= 0' if nonnegative else ''}, got {v!r}")


@dataclass(frozen=True)
class ActuatorSpec:
    """Collective servo figures (degrees as named, else SI).  rate_limit_deg_s 0: no rate limit;
    bandwidth_hz 0: instant (no lag); rigging_deg: half-width of the uniform pitch offset."""

    rate_limit_deg_s: float = 60.0
    bandwidth_hz: float = 5.0
    deadband_deg: float = 0.1
    theta_min_deg: float = -10.0
    theta_max_deg: float = 20.0
    rigging_deg: float = 0.25

    def __post_init__(self):
        check_numbers(self, nonnegative=False)
        check_numbers(self, skip=("theta_min_deg", "theta_max_deg"))
        if not self.theta_min_deg < self.theta_max_deg:
            raise ValueError(f"theta_min_deg ({self.theta_min_deg:g}) must be < theta_max_deg "
                             f"({self.theta_max_deg:g})")

    def params(self, dt: float, xp=None) -> dict:
        """The step's constants for the period dt (rad, rad per step); ``xp`` None: numbers (math),
        else a namespace with exp and where (the generated C: the fields may be casadi symbols)."""
        if xp is None:
            alpha = 1.0 if self.bandwidth_hz == 0 else 1.0 - math.exp(-2.0 * math.pi * self.bandwidth_hz * dt)
            step = math.inf if self.rate_limit_deg_s == 0 else self.rate_limit_deg_s * DEG * dt
        else:
            alpha = xp.where(self.bandwidth_hz == 0, 1.0, 1.0 - xp.exp(-2.0 * math.pi * self.bandwidth_hz * dt))
            step = xp.where(self.rate_limit_deg_s == 0, math.inf, self.rate_limit_deg_s * DEG * dt)
        return dict(alpha=alpha, max_step=step, half_deadband=0.5 * (self.deadband_deg * DEG),
                    lo=self.theta_min_deg * DEG, hi=self.theta_max_deg * DEG)


NOMINAL = ActuatorSpec()
IDEAL = ActuatorSpec(rate_limit_deg_s=0.0, bandwidth_hz=0.0, deadband_deg=0.0, rigging_deg=0.0,
                     theta_min_deg=-30.0, theta_max_deg=30.0)


def servo_step(theta, theta_cmd, p: dict, rate_scale=1.0, xp=np):
    """theta+ (rad) after one period (module docstring); ``rate_scale`` multiplies the rate limit
    (a per-sample dispersion)."""
    e = theta_cmd - theta
    e = xp.where(xp.abs(e) <= p["half_deadband"], 0.0, e)
    lim = p["max_step"] * rate_scale
    d = xp.clip(e * p["alpha"], -lim, lim)
    return xp.clip(theta + d, p["lo"], p["hi"])
