"""The 6-DOF descent's rigid body under given rotor loads, against ``xp``: the stage's aerodynamics
and the gyrostat (steps 6 and 7 of :meth:`autorotation.simulation.six_dof.SixDofModel.core`, which
calls this function, and of body.fmu's ``dof = 6`` mode, whose C casadi generates from it:
:mod:`autorotation.native.body6_expressions`).

Given the rotor's force F_hub (N) on the hub and its moment M_hub (N m) about the hub, both in body
axes, and the rotor speed Omega (rad/s), the 13 rigid-body rates are

    dx_e/dt = v_e,    (dv_e/dt, dq/dt, d omega_b/dt) = gyrostat_rates(F_b, M_b)
    F_b = F_hub + F_s,     M_b = r_hub x F_hub + M_hub + M_s

with the stage's loads (F_s, M_s) of :func:`autorotation.physics.stage_aero.stage_loads` at the air
velocity relative to the centre of mass, C^T (wind - v_e) (body axes), ``wind`` the wind at
mid-stage; r_hub = (0, 0, hub_above_cg); the gyrostat of :mod:`autorotation.physics.rigid_body`
(Hughes 1986 ch. 4; the shaft torque spins only the rotor: dOmega/dt = Q / I_rotor).
"""
from __future__ import annotations

from .rigid_body import cross, gyrostat_rates, mat_t_vec, quat_to_matrix
from .stage_aero import stage_loads


def wind_up(wind):
    """The upward component (m/s) of a wind given as (u, v) (0: horizontal) or (u, v, w)."""
    return wind[2] if len(wind) > 2 else 0.0


def body_rates(mp, r_hub, stage_length_m, stage_diameter_m, drag_area_m2, crossflow_cd, cn_alpha, v_e, quat,
               w_b, Omega, F_hub, M_hub, Q, wind, rho, g, xp):
    """(xdot of (x, y, h, v_x, v_y, v_h, q0..q3, p, q, r) (13 xp scalars), dOmega/dt, F_s (3, N body
    axes)) of the module docstring: ``mp`` the :class:`~.rigid_body.MassProperties`, ``r_hub`` the hub
    from the centre of mass (3, m body axes), the stage's length, diameter (m), axial drag area
    Cd A (m^2), cross-flow Cd_n and windward normal-force slope (per rad), the earth velocity v_e (3,
    m/s), attitude quaternion (4), body rates w_b (3, rad/s), rotor speed Omega (rad/s), the rotor's
    F_hub (3, N) and M_hub (3, N m about the hub) in body axes, shaft torque Q (N m), the wind (u, v)
    or (u, v, w) at mid-stage (m/s east, north, up), rho (kg/m^3), g (m/s^2)."""
    C = quat_to_matrix(*quat)
    air_cg = mat_t_vec(C, [wind[0] - v_e[0], wind[1] - v_e[1], wind_up(wind) - v_e[2]])
    F_s, M_s = stage_loads(air_cg, w_b, rho, stage_length_m, stage_diameter_m, mp.cg_above_base_m, drag_area_m2,
                           crossflow_cd, xp, cn_alpha)
    rF = cross(list(r_hub), F_hub)
    F_b = [F_hub[i] + F_s[i] for i in range(3)]
    M_b = [rF[i] + M_hub[i] + M_s[i] for i in range(3)]
    a, dq, dw, dOm = gyrostat_rates(mp, quat, w_b, Omega, F_b, M_b, Q, g)
    return [v_e[0], v_e[1], v_e[2], a[0], a[1], a[2], *dq, *dw], dOm, F_s
