"""body.fmu's six-degree-of-freedom mode (``dof = 6``) as casadi Functions of the Python 6-DOF itself
(written into the kernel's ``ar_generated.c`` by :func:`autorotation.native.codegen.write_kernel`).

Nothing is restated here: the rates are :func:`autorotation.physics.six_dof_body.body_rates` (the
stage's loads and the gyrostat, which :meth:`SixDofModel.core` calls for its steps 6-7), the mass
properties :func:`autorotation.physics.rigid_body.mass_properties` (the stage a uniform cylinder,
the rotor and control mass at the hub), the stage's drag areas those of :mod:`autorotation.physics.body`,
the heights :func:`~autorotation.physics.rigid_body.heights`, the hub's air velocity core's step 1:

``ar_body6``  (s (13: x, y, h of the centre of mass m, v_x, v_y, v_h m/s earth, q0..q3, p, q, r
              rad/s), hub (6: the rotor's force on the hub N and moment about the hub N m, body axes),
              omega rad/s, rho kg/m^3, g m/s^2, wind (4: u, v at mid-stage, u, v at the hub, m/s),
              prm (:data:`PRM_NAMES`)) -> (xdot (13), aux (:data:`AUX_NAMES`))

``ar_body6_start``  (euler (3: phi, theta_b, psi_b rad), h_base m, prm) -> (quaternion (4), h of the
              centre of mass m): the initial attitude (:func:`~autorotation.physics.rigid_body.quat_from_euler`)
              and the centre of mass above a base at h_base (the inverse of ``heights``)

``aux``: the heights of the stage's base, hub and mid-stage (m), the tilt of z_b from the vertical
and the Z-Y-X Euler angles (rad, :func:`~autorotation.physics.rigid_body.quat_to_euler`), the air
velocity relative to the hub in hub (body) axes, C^T (wind_hub - v_e) - omega_b x r_hub (m/s; core's
step 1: what rotor.fmu's V_h_x, V_h_y, V_c take, its attitude inputs then 0: the rotor in the hub
frame), the stage's aerodynamic force (N, body axes),
the total mass (kg) and the centre of mass above the base (m).
"""
from __future__ import annotations

from ..physics.backend import CASADI
from ..physics.body import cylinder_normal_cd, stage_drag_area
from ..physics.rigid_body import (cross, heights, mass_properties, mat_t_vec, quat_from_euler, quat_to_euler,
                                  quat_to_matrix, tilt_rad)
from ..physics.six_dof_body import body_rates

PRM_NAMES = ("stage_mass", "stage_length", "stage_diameter", "m_recovery", "I_rotor", "rotor_height", "mass_factor",
             "stage_cn_alpha")
AUX_NAMES = ("h_base", "h_hub", "h_mid", "tilt", "phi", "theta_b", "psi_b", "hub_air_x", "hub_air_y", "hub_air_up",
             "stage_force_x", "stage_force_y", "stage_force_z", "mass", "cg_above_base")


def _mass(p):
    """The mass properties and the hub from the centre of mass of the ``prm`` entries ``p``."""
    mp = mass_properties(p["stage_mass"], p["stage_length"], p["stage_diameter"], p["m_recovery"], p["I_rotor"],
                         p["rotor_height"], p["mass_factor"])
    return mp, (0.0, 0.0, mp.hub_above_cg_m)


def start_function():
    """``ar_body6_start`` (module docstring)."""
    import casadi as ca

    euler, h_base, prm_in = ca.MX.sym("euler", 3), ca.MX.sym("h_base"), ca.MX.sym("prm", len(PRM_NAMES))
    mp, _ = _mass(dict(zip(PRM_NAMES, ca.vertsplit(prm_in))))
    quat = quat_from_euler(*ca.vertsplit(euler), xp=ca)
    C33 = quat_to_matrix(*quat)[2][2]
    return ca.Function("ar_body6_start", [euler, h_base, prm_in], [ca.vertcat(*quat), h_base + C33 * mp.cg_above_base_m],
                       ["euler", "h_base", "prm"], ["quat", "h_cg"], {"cse": True})


def functions():
    """``ar_body6`` and ``ar_body6_start`` (module docstring)."""
    import casadi as ca

    sym = ca.MX.sym
    s_in, hub_in, omega, rho, g, wind_in, prm_in = (sym("s", 13), sym("hub", 6), sym("omega"), sym("rho"), sym("g"),
                                                    sym("wind", 4), sym("prm", len(PRM_NAMES)))
    s, hub, wind = ca.vertsplit(s_in), ca.vertsplit(hub_in), ca.vertsplit(wind_in)
    p = dict(zip(PRM_NAMES, ca.vertsplit(prm_in)))
    L, D = p["stage_length"], p["stage_diameter"]
    mp, r_hub = _mass(p)
    cd_n = cylinder_normal_cd(L / D, CASADI)
    v_e, quat, w_b = s[3:6], s[6:10], s[10:13]
    xdot, _, F_s = body_rates(mp, r_hub, L, D, stage_drag_area(L, D, CASADI), cd_n, p["stage_cn_alpha"], v_e, quat,
                              w_b, omega, hub[0:3], hub[3:6], 0.0, (wind[0], wind[1]), rho, g, CASADI)
    C = quat_to_matrix(*quat)
    wxr = cross(w_b, list(r_hub))
    air_b = mat_t_vec(C, [wind[2] - v_e[0], wind[3] - v_e[1], -v_e[2]])
    air_hub = [air_b[i] - wxr[i] for i in range(3)]
    aux = [*heights(s, mp.cg_above_base_m, mp.hub_above_cg_m, L), tilt_rad(*quat, xp=CASADI),
           *quat_to_euler(*quat, xp=CASADI), *air_hub, *F_s, mp.mass_kg, mp.cg_above_base_m]
    ins = [s_in, hub_in, omega, rho, g, wind_in, prm_in]
    return [ca.Function("ar_body6", ins, [ca.vertcat(*xdot), ca.vertcat(*aux)],
                        ["s", "hub", "omega", "rho", "g", "wind", "prm"], ["xdot", "aux"], {"cse": True}),
            start_function()]
