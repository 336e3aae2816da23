"""The six-degree-of-freedom channels of the Gauss-Seidel pass (``Scenario(dof=6)``: body.fmu with
``dof = 6``, issue 27 item 8), in the order of fmus/descent6.ssp's wiring (build_tools/build_ssp.py)::

    atmosphere(h_mid), atmosphere(h_hub)  -> body.wind_u/v (mid-stage), body.wind_hub_u/v (hub)
    body (feedthrough at t)  -> rotor.V_c = hub_air_up, V_h_x/y = air_velocity_x/y (the hub's air
                                velocity in hub axes), rotor.p, q, r (its phi, theta_b, psi_b
                                stay 0: the rotor works in the hub frame)
    rotor (after its step)   -> body.hub_force_x/y, hub_moment_x/y = flap_hub_moment_x/y, omega,
                                I_rotor, rotor_deployed, deployment_time (the body's attitude
                                is a state from the deployment on); the thrust along z_b
                                (body.thrust) as in dof = 3

The winds at the hub and mid-stage are the atmosphere's outputs at those heights, read as direct
feedthrough without a step (as :meth:`~.coupling.Coupling.wind_at`); rho, mu, g stay those at the
stage's base (h), as in the in-process 6-DOF.  Given the hub-frame air velocity, rotor.fmu works in
the hub frame: its thrust acts along z_b, its H_x, H_y along x_b, y_b; with ``flapped_loads`` (bound
for ``Scenario(dof=6)``, fmu_set.py) they are the flapped blades' (SixDofModel.core's step 4, rigid
blades while V_c > 0.2 omega R), the flap hub moment the quasi-steady flapping's.
"""
from __future__ import annotations

BODY_ATTITUDE = ("p", "q", "r")                                     # body -> rotor, same names
BODY_HUB_AIR = ("hub_air_up", "air_velocity_x", "air_velocity_y")   # body -> rotor V_c, V_h_x, V_h_y
ROTOR_LOADS = ("H_x", "H_y", "flap_hub_moment_x", "flap_hub_moment_y", "omega", "I_rotor", "deployment_time")
BODY_LOADS = ("hub_force_x", "hub_force_y", "hub_moment_x", "hub_moment_y", "omega", "I_rotor", "deployment_time")
BODY_HEIGHTS = ("h_mid", "h_hub")
BODY_STATE = ("tilt", "max_tilt", "phi", "theta_b", "psi_b", "p", "q", "r")
ROTOR_ATTITUDE = ("phi", "theta_b", "psi_b")   # left at 0: the rotor works in the hub frame


class SixDofChannels:
    """The ports of the 6-DOF channels of ``comps`` (atmosphere, rotor, body FMUs; ValueError if the
    FMUs lack one: a body.fmu without ``dof``)."""

    def __init__(self, comps: dict):
        atm, rot, bod = comps["atmosphere"], comps["rotor"], comps["body"]
        need = [(bod, BODY_ATTITUDE + BODY_HUB_AIR + BODY_LOADS + BODY_HEIGHTS + ("dof", "wind_hub_u", "rotor_deployed")),
                (rot, BODY_ATTITUDE + ROTOR_LOADS + ("rotor_deployed",))]
        missing = [f"{c.name}.{n}" for c, names in need for n in names if not c.has(n)]
        if missing:
            raise ValueError(f"the FMUs lack the 6-DOF channels {', '.join(missing)}: rebuild fmus/")
        self.atm, self.rot, self.bod = atm, rot, bod
        self.atm_h, self.atm_wind = atm.port(["h"]), atm.port(["wind_u", "wind_v"])
        self.bod_heights, self.bod_wind = bod.port(list(BODY_HEIGHTS)), bod.port(["wind_u", "wind_v", "wind_hub_u",
                                                                                 "wind_hub_v"])
        self.bod_att, self.rot_att = bod.port(list(BODY_ATTITUDE)), rot.port(list(BODY_ATTITUDE))
        self.bod_air = bod.port(list(BODY_HUB_AIR))
        self.rot_loads, self.bod_loads = rot.port(list(ROTOR_LOADS)), bod.port(list(BODY_LOADS))
        self.rot_dep, self.bod_dep = rot.port(["rotor_deployed"]), bod.port(["rotor_deployed"])
        self.bod_state = bod.port(list(BODY_STATE))

    def winds(self, c: dict):
        """The winds at mid-stage and at the hub into the body (and ``c``: wind_u/v mid-stage)."""
        h_mid, h_hub = self.bod.get_port(self.bod_heights)
        w = []
        for h in (h_mid, h_hub):
            self.atm.set_port(self.atm_h, [max(h, 0.0)])
            w += list(self.atm.get_port(self.atm_wind))
        self.bod.set_port(self.bod_wind, w)
        c["wind_u"], c["wind_v"], c["wind_hub_u"], c["wind_hub_v"] = w

    def rotor_inputs(self, src: dict):
        """The body's attitude, rates and hub air velocity at t (feedthrough) into the rotor; ``src``
        (the rotor's other inputs) gets V_c, V_h_x, V_h_y."""
        self.rot.set_port(self.rot_att, self.bod.get_port(self.bod_att))
        src["V_c"], src["V_h_x"], src["V_h_y"] = self.bod.get_port(self.bod_air)

    def body_inputs(self):
        """The rotor's hub loads, speed and inertia after its step into the body."""
        self.bod.set_port(self.bod_loads, self.rot.get_port(self.rot_loads))
        self.bod.set_port(self.bod_dep, self.rot.get_port(self.rot_dep))

    def read(self, c: dict):
        """The body's attitude state into ``c``."""
        c.update(zip(BODY_STATE, self.bod.get_port(self.bod_state)))
