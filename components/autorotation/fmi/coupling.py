"""The coupling of the three component FMUs over one communication step [t, t + H].

Gauss-Seidel (``"gs"``, first order), in the order that gives every component the freshest values::

    atmosphere(h(t))                  -> rho, mu, g
    rotor(V_c = v(t), rho, mu, theta, weight = m g, deployed, h)  integrates omega -> thrust, ...
    body(thrust, rho, g, m_recovery)  integrates h, v            -> h(t + H), v(t + H)

Inputs are held constant over the step (zero-order hold); the body gets the rotor's thrust at the
end of the rotor's step.  With horizontal motion (``horizontal=True``: a wind or a horizontal start
velocity) the same pass carries the six horizontal channels, in the order of descent.ssp's wiring::

    atmosphere(h(t))                  -> wind_u, wind_v                  (also rho, mu, g)
    body.wind_u, wind_v <- the wind;  body.air_velocity_x/y = wind - (v_x, v_y) at t (feedthrough)
    rotor(..., V_h_x, V_h_y = the air velocity)  integrates omega  -> thrust, H_x, H_y
    body(thrust, rotor_force_x/y = H_x, H_y, wind_u, wind_v)  integrates h, v, x, y, v_x, v_y

so the rotor's in-plane force reaches the body from the end of the rotor's step, like the thrust.
The predictor-corrector's corrector holds the wind at h_mid, V_h at that wind less the midpoint
ground velocity, and the body's H-force at the trapezoidal mean of the H-force at t and at t + H.
In still air none of these channels is touched and the pass is the axial one, bit for bit.  Predictor-corrector (``"pc"``, second order): a Gauss-Seidel predictor
pass, a rollback of all three FMUs (fmi2SetFMUstate), and a corrector pass with the inputs held at
the midpoint height and speed and the body's thrust at the trapezoidal mean of the thrust at t and
t + H.  Details and the error orders: :mod:`autorotation.fmi.master`.

The coupling owns the pre-built ports (value-reference arrays) of the interface variables; it
reads and writes the master's ``cache`` dict (h, v, omega, thrust, rho, ... at the current point).
"""
from __future__ import annotations

from .coupling6 import SixDofChannels

COUPLINGS = ("gs", "pc")  # plain Gauss-Seidel (order 1), predictor-corrector Gauss-Seidel (order 2)

ROTOR_INPUTS = ("V_c", "rho", "mu", "theta", "weight", "h")  # h: ground effect (native rotor only)
ROTOR_OUTPUTS = ("omega", "thrust", "torque", "domega_dt", "v_i", "U_P", "CdR", "lambda_axial",
                 "stalled_fraction")
BODY_INPUTS = ("thrust", "rho", "g", "m_recovery")
BODY_OUTPUTS = ("h", "v", "a_v", "stage_drag", "touchdown_speed", "touchdown_time")
# the horizontal channels (issue 20, wired only with horizontal motion: still air keeps the axial path)
WIND_OUTPUTS = ("wind_u", "wind_v")                          # atmosphere -> body
AIR_VELOCITY = ("air_velocity_x", "air_velocity_y")          # body -> rotor V_h_x, V_h_y
ROTOR_H_INPUTS, ROTOR_H_OUTPUTS = ("V_h_x", "V_h_y"), ("H_x", "H_y")   # rotor H_x, H_y -> body
BODY_H_INPUTS = ("wind_u", "wind_v", "rotor_force_x", "rotor_force_y")
BODY_H_OUTPUTS = ("x", "y", "v_x", "v_y")


def coupled_state(c: dict, t_end: float):
    """Coupled state (h, v, omega) of the cache ``c`` at time t_end, for error estimates and
    event functions; with horizontal motion (the cache holds ``v_x``) followed by the ground
    velocity (v_x, v_y), so that the step control also governs the horizontal coupling.  Once the
    body has landed inside the step (it then holds h = 0, v = 0) its touchdown speed stands for v
    and the height is extrapolated below ground from the touchdown time, so the estimate stays
    continuous across the touchdown."""
    xy = (c["v_x"], c["v_y"]) if "v_x" in c else ()
    if c["touched_down"] and "touchdown_time" in c:
        v = c.get("touchdown_speed", c["v"])
        return (-max(v, 0.1) * max(t_end - c["touchdown_time"], 0.0), v, c.get("omega", 0.0)) + xy
    return (c["h"], c["v"], c.get("omega", 0.0)) + xy


class Coupling:
    """Gauss-Seidel (``kind="gs"``) or predictor-corrector (``"pc"``) coupling of ``comps``
    (``{"atmosphere": Component, "rotor": ..., "body": ...}``, initialised).

    ``input_hook(component, t, inputs)``, if given, may modify the inputs about to be set on a
    component at the start of a step (fault injection in tests).  ``n_passes`` counts the
    Gauss-Seidel passes (every trial, predictor and corrector included)."""

    def __init__(self, comps: dict, kind: str = "gs", input_hook=None, horizontal: bool = False,
                 six_dof: bool = False):
        if kind not in COUPLINGS:
            raise ValueError(f"coupling must be one of {COUPLINGS}, got {kind!r}")
        if six_dof and (kind != "gs" or not horizontal):
            raise ValueError("the 6-DOF coupling is Gauss-Seidel (coupling='gs') with the horizontal channels")
        self.horizontal = bool(horizontal)
        self._H_start = (0.0, 0.0)  # the rotor's H-force at the start of a predictor pass (pc)
        self.kind = kind
        self.comp = comps
        self.input_hook = input_hook
        self.n_passes = 0
        self.mass_kg = self.m_recovery = None  # set by the master (bind)
        atm, rot, bod = comps["atmosphere"], comps["rotor"], comps["body"]
        self.atm_in = atm.port(["h"])
        self.atm_out = atm.port(["rho", "mu", "g"])
        self.rot_in = rot.port([n for n in ROTOR_INPUTS if rot.has(n)])
        self.rot_dep = rot.port(["deployed"]) if rot.has("deployed") else None
        self.rot_out = rot.port([n for n in ROTOR_OUTPUTS if rot.has(n)])
        self.rot_thrust = rot.port(["thrust"])
        self.rot_const = rot.port([n for n in ("m_recovery", "I_rotor") if rot.has(n)])
        self.bod_in = bod.port([n for n in BODY_INPUTS if bod.has(n)])
        self.bod_out = bod.port([n for n in BODY_OUTPUTS if bod.has(n)])
        self.bod_td = bod.port(["touched_down"]) if bod.has("touched_down") else None
        if self.horizontal:
            need = [(atm, WIND_OUTPUTS), (rot, ROTOR_H_INPUTS + ROTOR_H_OUTPUTS),
                    (bod, BODY_H_INPUTS + BODY_H_OUTPUTS + AIR_VELOCITY)]
            missing = [f"{c.name}.{n}" for c, names in need for n in names if not c.has(n)]
            if missing:
                raise ValueError(f"the FMUs lack the horizontal channels {', '.join(missing)} (wind): rebuild fmus/")
            self.atm_wind = atm.port(list(WIND_OUTPUTS))
            self.bod_wind = bod.port(["wind_u", "wind_v"])
            self.bod_air = bod.port(list(AIR_VELOCITY))
            self.rot_in = rot.port(list(self.rot_in[3]) + list(ROTOR_H_INPUTS))
            self.rot_H = rot.port(list(ROTOR_H_OUTPUTS))
            self.bod_in = bod.port(list(self.bod_in[3]) + list(BODY_H_INPUTS))
            self.bod_xy = bod.port(list(BODY_H_OUTPUTS))
        self.six = SixDofChannels(comps) if six_dof else None   # coupling6.py

    def bind(self, mass_kg: float, m_recovery: float):
        """The vehicle's total mass (weight input of the rotor) and the recovery mass (body)."""
        self.mass_kg, self.m_recovery = float(mass_kg), float(m_recovery)

    # --- reading outputs -------------------------------------------------------------------
    def rotor_constants(self) -> dict:
        rot = self.comp["rotor"]
        return dict(zip(self.rot_const[3], rot.get_port(self.rot_const)))

    def read_rotor(self, out: dict) -> dict:
        out.update(zip(self.rot_out[3], self.comp["rotor"].get_port(self.rot_out)))
        return out

    def read_body(self, out: dict) -> dict:
        bod = self.comp["body"]
        out.update(zip(self.bod_out[3], bod.get_port(self.bod_out)))
        out["touched_down"] = self.bod_td is not None and bool(bod.get_port(self.bod_td)[0])
        if self.horizontal:
            x, y, vx, vy = bod.get_port(self.bod_xy)
            out["x"], out["y"] = x, y
            if not out["touched_down"] or "v_x" not in out:
                out["v_x"], out["v_y"] = vx, vy
            # landed inside the step: body.fmu parks v_x = v_y = 0; the cache keeps the ground speed at
            # the step's start (the touchdown row's horizontal speed, to within the step's change)
        return out

    def wind_at(self, h: float):
        """(wind_u, wind_v) m/s at height h from the atmosphere FMU (direct feedthrough, no step)."""
        atm = self.comp["atmosphere"]
        atm.set_port(self.atm_in, [max(h, 0.0)])
        return tuple(atm.get_port(self.atm_wind))

    def air_at(self, h: float, t: float):
        """(rho, mu, g) at height h from the atmosphere FMU: its outputs are direct feedthrough of h
        (read after setting h, without a step, so the FMU's time stays where it is; ``t`` only
        names the time in an error message)."""
        atm = self.comp["atmosphere"]
        atm.set_port(self.atm_in, [max(h, 0.0)])
        return tuple(atm.get_port(self.atm_out))

    # --- one step ----------------------------------------------------------------------------
    def step(self, cache: dict, t: float, H: float, theta: float, deployed: bool):
        """One coupled step [t, t + H] from the state in ``cache`` (updated in place)."""
        if self.kind == "gs":
            self.gs_pass(cache, t, H, theta, deployed)
            return
        c0 = dict(cache)
        comps = list(self.comp.values())
        states = tuple(c.get_state() for c in comps)
        try:
            T_start = self.gs_pass(cache, t, H, theta, deployed, want_start_thrust=True)  # predictor
            h1, v1 = coupled_state(cache, t + H)[:2]
            corrector = dict(h_mid=max(0.5 * (c0["h"] + h1), 0.0), v_mid=0.5 * (c0["v"] + v1), v_end=v1,
                             h_end=max(h1, 0.0), T_start=T_start)
            if self.horizontal:  # the ground velocity at the midpoint and at the end, the H-force at t
                vx1, vy1 = cache["v_x"], cache["v_y"]
                corrector.update(vxy_mid=(0.5 * (c0["v_x"] + vx1), 0.5 * (c0["v_y"] + vy1)),
                                 vxy_end=(vx1, vy1), H_start=self._H_start)
            for comp, st in zip(comps, states):
                comp.set_state(st)
            cache.clear()
            cache.update(c0)
            self.gs_pass(cache, t, H, theta, deployed, corrector=corrector)
        finally:
            for comp, st in zip(comps, states):
                comp.free_state(st)

    def _hook(self, cname, t, names, values):
        d = dict(zip(names, values))
        self.input_hook(cname, t, d)
        return [d[n] for n in names]

    def gs_pass(self, c: dict, t, H, theta, deployed, want_start_thrust=False, corrector=None):
        """Gauss-Seidel pass atmosphere -> rotor -> body over [t, t + H]; updates ``c``.

        Inputs are held over the step.  Plain pass: at their values at t (h, v from the body, the
        atmosphere at h(t)), except the body's thrust, which is the rotor's output at the end of
        its step (the freshest value).  Corrector pass (``corrector`` from a predictor pass): held
        at the midpoint values h_mid, v_mid, and the body's thrust held at the trapezoidal mean of
        the thrust at t and at t + H (rotor output after its step, read with V_c = v_end)."""
        atm, rot, bod = self.comp["atmosphere"], self.comp["rotor"], self.comp["body"]
        hook = self.input_hook
        self.n_passes += 1
        # 1. atmosphere at h(t) (corrector: at the midpoint height)
        vals = [c["h"] if corrector is None else corrector["h_mid"]]
        if hook:
            vals = self._hook("atmosphere", t, self.atm_in[3], vals)
        atm.set_port(self.atm_in, vals)
        atm.do_step(t, H)
        rho, mu, g = atm.get_port(self.atm_out)
        c["rho"], c["mu"], c["g"] = rho, mu, g
        c["h_atm"] = vals[0]
        if self.horizontal:  # the wind at h(t) into the body, its air velocity (feedthrough) into the rotor
            c["wind_u"], c["wind_v"] = wu, wv = atm.get_port(self.atm_wind)
            bod.set_port(self.bod_wind, [wu, wv])
            if self.six is not None:   # 6-DOF: the winds at mid-stage and at the hub instead
                self.six.winds(c)
            if corrector is None:
                c["V_h_x"], c["V_h_y"] = bod.get_port(self.bod_air)
            else:  # the air velocity at the midpoint: the wind at h_mid less the midpoint ground velocity
                c["V_h_x"], c["V_h_y"] = wu - corrector["vxy_mid"][0], wv - corrector["vxy_mid"][1]
        # 2. rotor with V_c = v(t) (corrector: v_mid), theta, weight, deployment flag
        src = {"V_c": c["v"] if corrector is None else corrector["v_mid"], "rho": rho, "mu": mu,
               "theta": theta, "weight": self.mass_kg * g, "h": vals[0]}
        if self.horizontal:
            src.update(V_h_x=c["V_h_x"], V_h_y=c["V_h_y"])
        if self.six is not None:   # the hub's air velocity and the body's attitude and rates
            self.six.rotor_inputs(src)
        vals = [src[n] for n in self.rot_in[3]]
        if hook:
            vals = self._hook("rotor", t, self.rot_in[3], vals)
        rot.set_port(self.rot_in, vals)
        if self.rot_dep is not None:
            rot.set_port(self.rot_dep, [float(deployed)])
        T_start = rot.get_port(self.rot_thrust)[0] if want_start_thrust else None
        if want_start_thrust and self.horizontal:
            self._H_start = tuple(rot.get_port(self.rot_H))
        rot.do_step(t, H)
        if corrector is not None:
            # the thrust at t + H: omega(t + H), the predicted v(t + H) and the air at the
            # predicted h(t + H) (direct feedthrough, read without stepping the atmosphere)
            atm.set_port(self.atm_in, [corrector["h_end"]])
            rho1, mu1, g1 = atm.get_port(self.atm_out)
            src.update(V_c=corrector["v_end"], rho=rho1, mu=mu1, weight=self.mass_kg * g1,
                       h=corrector["h_end"])
            if self.horizontal:
                wu1, wv1 = atm.get_port(self.atm_wind)
                src.update(V_h_x=wu1 - corrector["vxy_end"][0], V_h_y=wv1 - corrector["vxy_end"][1])
            rot.set_port(self.rot_in, [src[n] for n in self.rot_in[3]])
        self.read_rotor(c)
        if self.horizontal:  # the H-force at the step's end (corrector: the trapezoidal mean over it)
            c["H_x"], c["H_y"] = rot.get_port(self.rot_H)
            if corrector is not None:
                c["H_x"], c["H_y"] = (0.5 * (a + b) for a, b in zip(corrector["H_start"], (c["H_x"], c["H_y"])))
        # 3. body with the fresh thrust (corrector: the mean over the step)
        thrust = c.get("thrust", 0.0) if corrector is None else \
            0.5 * (corrector["T_start"] + c.get("thrust", 0.0))
        src = {"thrust": thrust, "rho": rho, "g": g, "m_recovery": self.m_recovery}
        if self.horizontal:
            src.update(wind_u=c["wind_u"], wind_v=c["wind_v"], rotor_force_x=c["H_x"], rotor_force_y=c["H_y"])
        vals = [src[n] for n in self.bod_in[3]]
        if hook:
            vals = self._hook("body", t, self.bod_in[3], vals)
        bod.set_port(self.bod_in, vals)
        if self.six is not None:   # the rotor's hub loads of its step's end
            self.six.body_inputs()
        bod.do_step(t, H)
        self.read_body(c)
        if self.six is not None:
            self.six.read(c)
        return T_start
