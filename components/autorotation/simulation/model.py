"""The descent's equations bound to the physics core: :class:`DescentModel` holds the rotor, the
stage and the atmosphere of one design (or N designs at once) in one scenario and evaluates the
rates of the state (h, v, omega[, x, y, v_x, v_y]) and the output table (module docstring of
:mod:`.descent`)."""
from __future__ import annotations

import numpy as np

from ..physics import equations as eom
from ..physics.atmosphere import get_atmosphere
from ..physics.backend import NUMPY, SCALAR
from ..physics.oblique import oblique_performance, oblique_performance_xy
from ..physics.rotor import Rotor, RotorGeometry
from ..physics.structure import mass_breakdown
from .scenario import Scenario


class DescentModel:
    """Design + scenario bound to the physics: the rate function and the output evaluation.

    Design arrays of shape (N,) give N rotors at once (batch mode); scalars give one.
    """

    def __init__(self, geometry: RotorGeometry, scenario: Scenario):
        self.scenario = scenario.validate()
        self.rotor = Rotor(geometry, scenario.inflow, tip_loss=scenario.tip_loss,
                           induced_power_factor=scenario.induced_power_factor,
                           ground_effect=scenario.ground_effect,
                           blade_tip_loss=scenario.blade_tip_loss)
        self._rotor_height = scenario.rotor_height_m if scenario.ground_effect else None
        self.dynamic_inflow = bool(scenario.dynamic_inflow)
        self.atmosphere = get_atmosphere(scenario.atmosphere)
        st = scenario.stage
        self.masses = mass_breakdown(scenario.mass_model, scenario.structure, geometry.nb, geometry.radius_m,
                                     geometry.chord_m, geometry.root_cutout_m)
        self.rotor.inertia = self.masses["inertia_kg_m2"]
        self.mass_kg = scenario.descending_mass_kg(self.masses["recovery_mass_kg"])
        self.drag_area_m2 = st.drag_area_m2
        self.crossflow_area_m2 = st.crossflow_area_m2
        self.temperature_offset_K = float(scenario.temperature_offset_K)
        self.horizontal = scenario.horizontal
        self.wind = scenario.wind

    def wind_uv(self, h):
        """(wind_u, wind_v) in m/s at height max(h, 0) (0 in still air)."""
        if self.wind is None:
            z = 0.0 * np.asarray(h, dtype=float)
            return z, z
        return self.wind.velocity(np.maximum(h, 0.0))

    def oblique_loads(self, v, omega, theta, rho, mu, g, rel_u, rel_v, h):
        """(T N, Q N m, F_x, F_y N) of the rotor in oblique flow: the axial airflow V_c = v and the
        in-plane air velocity relative to the hub (rel_u, rel_v) m/s east / north
        (:func:`autorotation.physics.oblique.oblique_performance_xy`: thrust, torque averaged over
        ``Scenario.n_psi`` azimuths, the in-plane hub force along the relative wind).  The one call
        site of the rotor in oblique flow."""
        p = oblique_performance_xy(self.rotor, v, rel_u, rel_v, omega, theta, rho, mu, *self._rotor_inputs(h, g),
                                   self.scenario.n_psi, self.scenario.inflow_gradient)
        return p["thrust"], p["torque"], p["F_x"], p["F_y"]

    def rates_3d(self, h, v, omega, vx, vy, theta, deployed):
        """(dh/dt, dv/dt, d omega/dt, dx/dt, dy/dt, dv_x/dt, dv_y/dt) with the horizontal states
        (module docstring): the rotor in oblique flow, the stage's cross-flow drag
        (:func:`~autorotation.physics.equations.axial_rates`, ``horizontal_rates``)."""
        h = eom.ground_height(float(h), SCALAR)
        rho, mu, g = self.atmosphere.rho_mu_g(h, check=False, temperature_offset_K=self.temperature_offset_K)
        wu, wv = self.wind_uv(h)
        T = Q = fx = fy = 0.0
        if deployed:
            T, Q, fx, fy = (float(a) for a in self.oblique_loads(v, omega, theta, rho, mu, g, wu - vx, wv - vy, h))
        dh, dv, domega, _, _ = eom.axial_rates(v, T, Q, rho, g, self.mass_kg, self.rotor.inertia,
                                               self.drag_area_m2, deployed, SCALAR)
        dx, dy, ax, ay = eom.horizontal_rates(vx, vy, rho, float(wu), float(wv), fx, fy, self.crossflow_area_m2,
                                              self.mass_kg, deployed, SCALAR)
        return dh, dv, domega, dx, dy, float(ax), float(ay)

    def _height(self, h):
        """Rotor height above the ground (ground-effect option), None without it."""
        return None if self._rotor_height is None else h + self._rotor_height

    def _rotor_inputs(self, h, g):
        """(weight N, rotor height m or None) of the rotor solve (equations.rotor_inputs)."""
        return eom.rotor_inputs(h, g, self.mass_kg, self._rotor_height)

    def dynamic_rates(self, h, v, omega, v_i, theta, deployed: bool):
        """(dh/dt, dv/dt, d omega/dt, d v_i/dt) with the induced velocity a state (dynamic inflow,
        :meth:`Rotor.dynamic_inflow_rate`); before deployment v_i stays 0."""
        h = eom.ground_height(float(h), SCALAR)
        rho, mu, g = self.atmosphere.rho_mu_g(h, check=False, temperature_offset_K=self.temperature_offset_K)
        T = Q = dvi = 0.0
        if deployed:
            T, Q, dvi = self.rotor.dynamic_inflow_rate(v, v_i, omega, theta, rho, mu, *self._rotor_inputs(h, g))
        dh, dv, domega, _, _ = eom.axial_rates(v, T, Q, rho, g, self.mass_kg, self.rotor.inertia,
                                               self.drag_area_m2, deployed, SCALAR)
        return dh, dv, domega, eom.inflow_rate(dvi, deployed, SCALAR)

    def axial_loads(self, h, v, omega, theta):
        """(T N, Q N m, rho kg/m^3, g m/s^2) of the deployed rotor at height h, axial airspeed v
        (down), rotor speed omega, pitch theta (arrays broadcast; ``mass_kg`` and
        ``temperature_offset_K`` may be arrays of the same shape: one sample each): the loads that
        :func:`~autorotation.physics.equations.axial_rates` turns into the rates."""
        xp = SCALAR if np.ndim(h) == 0 else NUMPY
        h = eom.ground_height(float(h) if xp is SCALAR else h, xp)
        rho, mu, g = self.atmosphere.rho_mu_g(h, check=False, temperature_offset_K=self.temperature_offset_K)
        T, Q, _, _ = self.rotor.loads(v, omega, theta, rho, mu, *self._rotor_inputs(h, g))
        return T, Q, rho, g

    def rates(self, h, v, omega, theta, deployed: bool):
        """(dh/dt, dv/dt, d omega/dt) at state (h, v, omega) with pitch theta (arrays broadcast)."""
        xp = SCALAR if np.ndim(h) == 0 else NUMPY
        h = eom.ground_height(float(h) if xp is SCALAR else h, xp)
        rho, mu, g = self.atmosphere.rho_mu_g(h, check=False, temperature_offset_K=self.temperature_offset_K)
        T = Q = 0.0
        if deployed:
            T, Q, _, _ = self.rotor.loads(v, omega, theta, rho, mu, *self._rotor_inputs(h, g))
        dh, dv, domega, _, _ = eom.axial_rates(v, T, Q, rho, g, self.mass_kg, self.rotor.inertia,
                                               self.drag_area_m2, deployed, xp)
        return dh, dv, domega + 0.0 * (v * omega)

    def outputs(self, t, h, v, omega, theta, deployed, v_i=None, horizontal=None):
        """All output channels at samples (arrays of equal shape), as a dict of arrays
        (``v_i``: the dynamic-inflow state, None: the quasi-steady model; ``horizontal``: the states
        (x, y, v_x, v_y), which add the columns x, y, v_x, v_y, wind_u, wind_v):
        :func:`autorotation.physics.equations.output_channels`."""
        hg = eom.ground_height(h)
        rho, mu, g = self.atmosphere.rho_mu_g(hg, check=False, temperature_offset_K=self.temperature_offset_K)
        perf = self.rotor.performance(v, omega, theta, rho, mu, *self._rotor_inputs(hg, g), v_i=v_i)
        on = np.asarray(deployed, dtype=bool)
        if horizontal is None:
            return eom.output_channels(t, h, v, omega, theta, on, rho, mu, g, perf, self.mass_kg,
                                       self.rotor.inertia, self.drag_area_m2)
        wu, wv = self.wind_uv(hg)
        x = horizontal[0]
        return eom.output_channels(t, h, v, omega, theta, on, rho, mu, g, perf, self.mass_kg, self.rotor.inertia,
                                   self.drag_area_m2, horizontal, (wu + 0.0 * x, wv + 0.0 * x))

    def oblique_columns(self, table):
        """The rotor columns of a table with horizontal motion in oblique flow: thrust, torque, v_i,
        U_P, CdR, lambda_axial, stalled_fraction (azimuth mean), a_v, g_load, a_ang at each row's
        relative wind (:func:`~autorotation.physics.oblique.oblique_performance`)."""
        on = table["deployed"] > 0
        p = oblique_performance(self.rotor, table["v"], np.hypot(table["wind_u"] - table["v_x"],
                                                                 table["wind_v"] - table["v_y"]),
                                table["omega"], table["theta"], table["rho"], table["mu"],
                                *self._rotor_inputs(eom.ground_height(table["h"]), table["g"]),
                                self.scenario.n_psi, self.scenario.inflow_gradient)
        ch = eom.rotor_channels(table["v"], on, table["rho"], table["g"], p, self.mass_kg, self.rotor.inertia,
                                self.drag_area_m2)
        table.update({k: ch[k] for k in ("thrust", "torque", "v_i", "U_P", "CdR", "lambda_axial",
                                         "stalled_fraction", "a_v", "g_load", "a_ang")})
        return table
