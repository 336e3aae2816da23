"""The stowed phase of the 6-DOF descent with its attitude free: the stage with its folded rotor as
a free rigid body under gravity and its own aerodynamics, from the separation to the deployment.

The rates are those of :func:`autorotation.physics.six_dof_body.body_rates` (the deployed 6-DOF's
steps 6-7, the same Python against ``xp``) with the rotor not turning (Omega = 0, no shaft torque,
no hub moment) and, as the rotor's load at the hub, the folded rotor's drag

    F_hub = 1/2 rho (C_D A)_folded |u_hub| u_hub,   u_hub = C^T (wind(hub) - v_e) - omega_b x r_hub

(body axes; an isotropic drag area, default FOLDED_ROTOR_DRAG_AREA_M2 = 0: the translation-only
stowed fall has none, paper eq. 14 has the stage's drag only; a positive value, e.g. the folded
blades' bundle side-on, moves the centre of pressure towards the hub).  The stage's loads are those
of :func:`autorotation.physics.stage_aero.stage_loads`: axial drag, the slender-body normal force at
the windward end (the base in a fall) and the cross-flow drag along the stage, each at the wind of
the mid-stage height.  The mass properties are the deployed model's (the folded rotor and the
control mass at the hub).

**Weathervane.**  Falling base first, the stage's relative wind comes from below; its normal force
acts at the base and its cross-flow drag at mid-length, both below the centre of mass (the rotor
and control mass at the top raise it above mid-length): the centre of pressure is on the leading
side, so the stowed stage is statically unstable base-first; its stable trim is nose (hub) first,
the relative wind from the hub's end.  :func:`moment_budget` prints the moments at a state.

**Identity.**  Upright in still air, with no horizontal velocity, the rates are exactly the
translation-only stowed fall's (:meth:`autorotation.simulation.model.DescentModel.rates`,
deployed False): the stage's axial drag 1/2 rho Cd A v|v|, no lateral force, no moment.  The
descent then keeps the translation-only phase (:func:`.six_dof_phases.deployment`), so today's
summaries are unchanged in still air.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics.backend import NUMPY
from ..physics.rigid_body import cross, mat_t_vec, quat_to_matrix
from ..physics.six_dof_body import body_rates, wind_up
from ..physics.stage_aero import stage_loads

FOLDED_ROTOR_DRAG_AREA_M2 = 0.0
STOWED_OPTIONS = ("free", "upright")


@dataclass(frozen=True)
class StowedPhase:
    """The stowed phase's options: ``attitude`` "free" (this module's free body, default) or
    "upright" (the translation-only fall, the attitude held upright: the model before this one);
    the attitude at the separation (body-to-earth quaternion, q0 first; default upright) and body
    rates (rad/s); the folded rotor's drag area (m^2, module docstring)."""

    attitude: str = "free"
    quaternion: tuple = (1.0, 0.0, 0.0, 0.0)
    body_rates_rad_s: tuple = (0.0, 0.0, 0.0)
    folded_drag_area_m2: float = FOLDED_ROTOR_DRAG_AREA_M2

    def __post_init__(self):
        if self.attitude not in STOWED_OPTIONS:
            raise ValueError(f"stowed attitude must be one of {STOWED_OPTIONS}, got {self.attitude!r}")
        q = tuple(float(v) for v in self.quaternion)
        w = tuple(float(v) for v in self.body_rates_rad_s)
        if len(q) != 4 or len(w) != 3 or not all(map(math.isfinite, q + w)) or math.hypot(*q) < 1e-12:
            raise ValueError("the separation attitude needs a non-zero quaternion (4) and body rates (3), finite")
        A = float(self.folded_drag_area_m2)
        if not (math.isfinite(A) and 0.0 <= A <= 10.0):
            raise ValueError(f"folded_drag_area_m2 must lie in [0, 10] m^2, got {self.folded_drag_area_m2!r}")
        object.__setattr__(self, "quaternion", q)
        object.__setattr__(self, "body_rates_rad_s", w)


def folded_rotor_force(m6, s, rho, wind_hub, drag_area_m2, xp=NUMPY):
    """The folded rotor's drag (3, N, body axes) at the hub (module docstring)."""
    C = quat_to_matrix(s[6], s[7], s[8], s[9])
    air = mat_t_vec(C, [wind_hub[0] - s[3], wind_hub[1] - s[4], wind_up(wind_hub) - s[5]])
    wxr = cross([s[10], s[11], s[12]], list(m6.r_hub))
    u = [air[i] - wxr[i] for i in range(3)]
    k = 0.5 * rho * drag_area_m2 * xp.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    return [k * u[0], k * u[1], k * u[2]]


def stowed_core(m6, s, rho, g, wind_hub, wind_body, drag_area_m2=FOLDED_ROTOR_DRAG_AREA_M2, xp=NUMPY):
    """d state/dt (14: the 6-DOF's layout, omega held) of the stowed free body (module docstring)."""
    F = folded_rotor_force(m6, s, rho, wind_hub, drag_area_m2, xp)
    xdot, _, _ = body_rates(m6.mass, m6.r_hub, m6.stage.length_m, m6.stage.diameter_m, m6.drag_area_m2,
                            m6.crossflow_cd, m6.stage_cn_alpha, [s[3], s[4], s[5]], [s[6], s[7], s[8], s[9]],
                            [s[10], s[11], s[12]], 0.0, F, [0.0, 0.0, 0.0], 0.0, wind_body, rho, g, xp)
    return [*xdot, 0.0 * s[13]]


PARAMETERS = ("mass_kg", "transverse_kg_m2", "axial_kg_m2", "rotor_inertia_kg_m2", "cg_above_base_m",
              "hub_above_cg_m", "stage_length_m", "stage_diameter_m", "drag_area_m2", "crossflow_cd",
              "stage_cn_alpha", "folded_drag_area_m2")
_FUNCTION = []


def stowed_function():
    """:func:`stowed_core` as one casadi Function of the vector (s (14), rho, g, the wind at the hub
    (3) and at mid-stage (3), :data:`PARAMETERS`) -> d state/dt (14): the same expressions, built
    once per process: 90 us a call against 0.6-0.7 ms on the numpy scalars (measured)."""
    if _FUNCTION:
        return _FUNCTION[0]
    import casadi as ca
    from types import SimpleNamespace

    from ..physics.backend import CASADI
    x = ca.SX.sym("x", 22 + len(PARAMETERS))
    v = [x[i] for i in range(x.shape[0])]
    p = dict(zip(PARAMETERS, v[22:]))
    m6 = SimpleNamespace(mass=SimpleNamespace(**{k: p[k] for k in PARAMETERS[:5]}), r_hub=(0.0, 0.0, p["hub_above_cg_m"]),
                         stage=SimpleNamespace(length_m=p["stage_length_m"], diameter_m=p["stage_diameter_m"]),
                         drag_area_m2=p["drag_area_m2"], crossflow_cd=p["crossflow_cd"],
                         stage_cn_alpha=p["stage_cn_alpha"])
    out = stowed_core(m6, v[:14], v[14], v[15], v[16:19], v[19:22], p["folded_drag_area_m2"], CASADI)
    _FUNCTION.append(ca.Function("stowed_rates", [x], [ca.vertcat(*out)]))
    return _FUNCTION[0]


def stowed_parameters(m6, drag_area_m2):
    """The :data:`PARAMETERS` of the model ``m6`` (SI units) for :func:`stowed_function`."""
    mp = m6.mass
    return [mp.mass_kg, mp.transverse_kg_m2, mp.axial_kg_m2, mp.rotor_inertia_kg_m2, mp.cg_above_base_m,
            m6.r_hub[2], m6.stage.length_m, m6.stage.diameter_m, m6.drag_area_m2, m6.crossflow_cd,
            m6.stage_cn_alpha, drag_area_m2]


class StowedRates:
    """solve_ivp's rate function of the stowed free body (:func:`stowed_function` at the numpy
    model's environment, :meth:`~.six_dof.SixDofModel.environment`), counting evaluations."""

    def __init__(self, m6, drag_area_m2=FOLDED_ROTOR_DRAG_AREA_M2):
        self.m6, self.drag_area_m2, self.n = m6, float(drag_area_m2), 0
        self.fn, self.x = stowed_function(), np.zeros(22 + len(PARAMETERS))
        self.x[22:] = [float(v) for v in stowed_parameters(m6, self.drag_area_m2)]

    def __call__(self, t, s):
        x = self.x
        x[:14] = s
        rho, mu, g, wh, wm = self.m6.environment(x[:14], t)
        x[14:22] = rho, g, wh[0], wh[1], wind_up(wh), wm[0], wm[1], wind_up(wm)
        self.n += 1
        return self.fn(x).full().ravel()


def needs_free_phase(sc, quaternion, body_rates_rad_s) -> bool:
    """True unless the stowed fall is the translation-only one exactly: still air, no horizontal
    start velocity, upright, no body rates (module docstring, Identity)."""
    upright = tuple(float(v) for v in quaternion) == (1.0, 0.0, 0.0, 0.0)
    return sc.horizontal or not upright or any(float(v) != 0.0 for v in body_rates_rad_s)


def stowed_free_fall(m6, sc, rtol, quaternion=(1.0, 0.0, 0.0, 0.0), body_rates_rad_s=(0.0, 0.0, 0.0),
                     drag_area_m2=FOLDED_ROTOR_DRAG_AREA_M2):
    """The stowed free body from the separation (the scenario's h0, v0, vx0, vy0 at the base; the
    given attitude and body rates) to t_deploy or the ground: (solve_ivp solution of the 14-state,
    landed, the rate function).  scipy DOP853, rtol = atol."""
    from scipy.integrate import solve_ivp

    q = np.asarray(quaternion, dtype=float)
    q = q / np.linalg.norm(q)
    C33 = 1.0 - 2.0 * (q[1] ** 2 + q[2] ** 2)
    s0 = np.array([0.0, 0.0, sc.h0_m + C33 * m6.mass.cg_above_base_m, sc.vx0_m_s, sc.vy0_m_s, -sc.v0_m_s,
                   *q, *(float(v) for v in body_rates_rad_s), 0.0])
    rhs = StowedRates(m6, drag_area_m2)

    def ground(t, s):
        return float(m6.base_height(s))
    ground.terminal, ground.direction = True, -1
    sol = solve_ivp(rhs, (0.0, sc.t_deploy_s), s0, method="DOP853", rtol=rtol, atol=rtol, events=ground,
                    dense_output=True)
    return sol, sol.status == 1, rhs


def moment_budget(m6, s, t=None, flap="rigid") -> dict:
    """The moments about the centre of mass (N m, body axes x_b, y_b) at the deployed model's state
    ``s``: the rotor's hub force through the hub's lever (r_hub x F_hub), the hub moment, the stage's
    aerodynamic moment, their sum; the forces (N) and the stage's centre of pressure (m above the
    centre of mass, M_y / F_x for the body-x force: M_y = z F_x, nan without one); the air's angle to the axis
    at the centre of mass (deg)."""
    s = np.asarray(s, dtype=float)
    o = m6.outputs(s, t=t, flap=flap)
    rho, mu, g, wh, wm = m6.environment(s, t)
    C = quat_to_matrix(*s[6:10])
    u = mat_t_vec(C, [wm[0] - s[3], wm[1] - s[4], wind_up(wm) - s[5]])
    F_s, M_s = stage_loads(u, s[10:13], rho, m6.stage.length_m, m6.stage.diameter_m, m6.mass.cg_above_base_m,
                           m6.drag_area_m2, m6.crossflow_cd, NUMPY, m6.stage_cn_alpha)
    F_hub = [o["H_x"], o["H_y"], o["thrust"]]
    rF = cross(list(m6.r_hub), F_hub)
    M_hub = [o["hub_moment_x"], o["hub_moment_y"]]
    total = [float(rF[i] + M_hub[i] + M_s[i]) for i in range(2)]
    fx = float(F_s[0])
    return dict(rotor_H_x_N=float(F_hub[0]), rotor_H_y_N=float(F_hub[1]), thrust_N=float(F_hub[2]),
                hub_above_cg_m=float(m6.r_hub[2]), rotor_force_moment_N_m=[float(rF[0]), float(rF[1])],
                hub_moment_N_m=[float(v) for v in M_hub], stage_force_N=[float(F_s[0]), float(F_s[1])],
                stage_moment_N_m=[float(M_s[0]), float(M_s[1])], total_moment_N_m=total,
                stage_cp_above_cg_m=(float(M_s[1]) / fx) if abs(fx) > 1e-12 else math.nan,
                air_angle_to_axis_deg=math.degrees(math.atan2(math.hypot(u[0], u[1]), abs(u[2]))),
                omega_rad_s=float(s[13]))
