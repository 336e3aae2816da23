"""The plant of the closed loop: the descent model's axial loads (:meth:`DescentModel.axial_loads`:
the same rotor, stage and atmosphere as ``simulate_descent``; no new physics) and its axial rates
(:func:`autorotation.physics.equations.axial_rates`, eqs. 14, 16, 19) over N Monte Carlo samples at
once, with the disturbances of the last 50 m:

    dh/dt = -v,   dv/dt = -((T (1 + eps_T) + D_stage)/m - g),   d omega/dt = Q / I
with T, Q, D_stage at the *axial airspeed* v_air = v + w_up (a vertical gust w_up blowing up
through the disk raises the inflow; ``axial_rates(..., airspeed=v_air)``).  Per sample: mass
(``mass_factor`` on the descent's mass), off-standard day (temperature offset, K), inflow model and
atmosphere model (samples are grouped by (inflow, atmosphere), one :class:`DescentModel` each,
since these are choices of the model, not numbers).

Disturbances:

* vertical gust: a 1 - cos gust in height, w_up(h) = A/2 (1 - cos(2 pi (h_g - h)/L)) for h_g - L
  <= h <= h_g (the discrete-gust shape of MIL-F-8785C, here in height), A ~ U(-A_max, A_max), h_g ~
  U(L, 50 m); A_max and L typical, unverified;
* vortex-ring-state thrust fluctuation eps_T = sigma_vrs w(v_air / v_h) n(t), n a unit-variance
  first-order Gauss-Markov process with correlation time tau.  Stack, Caradonna & Savas
  (DTIC ADA529846, "Flow visualizations and extended thrust time histories of rotor vortex wakes
  in descent") measured peak-to-peak thrust fluctuations up to 95 % of the mean, ring shedding
  every 20-50 rotor revolutions: sigma_vrs = 0.16 (their +-47.5 % extreme taken as 3 sigma) and
  tau = 1 / (2 pi f) with f = omega / (2 pi 35) (one shedding every 35 revolutions, mid-band).
  The weight w is a parabola 1 - ((r - 1.05)/0.75)^2 clipped at 0, r = v_air / v_h, v_h =
  sqrt(m g / (2 rho A)): the vortex ring state on 0.3 < r < 1.8 (typical boundaries, unverified);
  the torque is left unperturbed (no published torque fluctuation found).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...physics.equations import axial_rates
from ...physics.inflow import hover_induced_velocity
from ...simulation.descent import Design, DescentModel, Scenario

VRS_SIGMA = 0.16
VRS_REVS_PER_SHEDDING = 35.0
VRS_CENTRE, VRS_HALF_WIDTH = 1.05, 0.75


def vrs_weight(r, xp=np):
    """Weight (0..1) of the vortex-ring-state fluctuation at r = v_air / v_h (module docstring)."""
    return xp.clip(1.0 - ((r - VRS_CENTRE) / VRS_HALF_WIDTH) ** 2, 0.0, 1.0)


def gust_up(h, amplitude, top_m, length_m, xp=np):
    """Upward gust speed (m/s) at height h of the 1 - cos gust (module docstring)."""
    s = (top_m - h) / length_m
    inside = xp.logical_and(s >= 0.0, s <= 1.0)
    return xp.where(inside, 0.5 * amplitude * (1.0 - xp.cos(2.0 * np.pi * s)), 0.0)


class Plant:
    """The N-sample plant (module docstring).  ``samples``: dict of (N,) arrays mass_factor,
    temperature_offset_K, and optionally inflow, atmosphere (names)."""

    def __init__(self, design: Design, scenario: Scenario, samples: dict):
        geom = design.geometry()
        n = len(samples["mass_factor"])
        self.n = n
        inflow = np.asarray(samples.get("inflow", np.full(n, scenario.inflow)))
        atm = np.asarray(samples.get("atmosphere", np.full(n, scenario.atmosphere)))
        self.groups = []
        self.mass_kg = np.empty(n)
        self.inertia = np.empty(n)
        self.disk_area = float(geom.disk_area_m2)
        for key in sorted(set(zip(inflow.tolist(), atm.tolist()))):
            idx = np.flatnonzero((inflow == key[0]) & (atm == key[1]))
            m = DescentModel(geom, replace(scenario, inflow=key[0], atmosphere=key[1], wind=None))
            m.mass_kg = m.mass_kg * np.asarray(samples["mass_factor"], dtype=float)[idx]
            m.temperature_offset_K = m.temperature_offset_K + np.asarray(samples["temperature_offset_K"],
                                                                          dtype=float)[idx]
            self.groups.append((idx, m))
            self.mass_kg[idx] = m.mass_kg
            self.inertia[idx] = m.rotor.inertia
            self.drag_area_m2 = m.drag_area_m2   # the stage's, the same in every group
        rho0, _, g0 = self.atmosphere(np.zeros(n))
        self.v_h = hover_induced_velocity(self.mass_kg * g0, rho0, self.disk_area)

    def atmosphere(self, h):
        """(rho, mu, g) per sample at heights h (N,)."""
        out = [np.empty(self.n) for _ in range(3)]
        for idx, m in self.groups:
            vals = m.atmosphere.rho_mu_g(np.maximum(h[idx], 0.0), check=False,
                                         temperature_offset_K=m.temperature_offset_K)
            for o, v in zip(out, vals):
                o[idx] = v
        return tuple(out)

    def loads(self, h, v_air, omega, theta):
        """(T, Q, rho, g) per sample (:meth:`DescentModel.axial_loads` of each group)."""
        out = [np.empty(self.n) for _ in range(4)]
        for idx, m in self.groups:
            vals = m.axial_loads(h[idx], v_air[idx], omega[idx], theta[idx])
            for o, v in zip(out, vals):
                o[idx] = v
        return tuple(out)

    def rates(self, h, v, omega, theta, w_up, eps_t):
        """(dh/dt, dv/dt, d omega/dt, a_v, f): the rates, the vertical acceleration a_v (up, m/s^2)
        and the specific force f = a_v + g that an accelerometer on the axis senses."""
        v_air = v + w_up
        T, Q, rho, g = self.loads(h, v_air, omega, theta)
        dh, dv, domega, a_v, _ = axial_rates(v, T * (1.0 + eps_t), Q, rho, g, self.mass_kg, self.inertia,
                                             self.drag_area_m2, True, airspeed=v_air)
        return dh, dv, domega, a_v, a_v + g


def _rates3(plant, gust, eps_t):
    def f(hh, vv, ww, th):
        r = plant.rates(hh, vv, ww, th, gust(hh), eps_t)
        return r[0], r[1], r[2]
    return f


def rk4_step(plant: Plant, x, theta0, theta1, dt, gust, eps_t, k1=None):
    """One classical Runge-Kutta step of (h, v, omega) over dt with theta linear from theta0 to
    theta1 (the servo's ramp) and the gust a function of height; ``k1`` the rates at the start if
    already evaluated.  Returns the new state."""
    f = _rates3(plant, gust, eps_t)
    h, v, w = x
    k1 = f(h, v, w, theta0) if k1 is None else k1
    tm = 0.5 * (theta0 + theta1)
    k2 = f(h + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1], w + 0.5 * dt * k1[2], tm)
    k3 = f(h + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1], w + 0.5 * dt * k2[2], tm)
    k4 = f(h + dt * k3[0], v + dt * k3[1], w + dt * k3[2], theta1)
    return tuple(s + dt / 6.0 * (a + 2.0 * b + 2.0 * c + d)
                 for s, a, b, c, d in zip(x, k1, k2, k3, k4))


def midpoint_step(plant: Plant, x, theta0, theta1, dt, gust, eps_t, k1=None):
    """One explicit midpoint (second-order Runge-Kutta) step, arguments as :func:`rk4_step`: half
    its rate evaluations.  At the loop's 50 Hz it lands within 1e-4 m/s of RK4 for the step,
    open-loop and tracking laws and within 0.02 m/s for the constant-deceleration law (perfect
    sensors, nominal servo; the plant's fastest time constant, the descent speed's, is ~0.5 s)."""
    f = _rates3(plant, gust, eps_t)
    h, v, w = x
    k1 = f(h, v, w, theta0) if k1 is None else k1
    k2 = f(h + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1], w + 0.5 * dt * k1[2], 0.5 * (theta0 + theta1))
    return h + dt * k2[0], v + dt * k2[1], w + dt * k2[2]


STEPPERS = {"rk4": rk4_step, "midpoint": midpoint_step}
