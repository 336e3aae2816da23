"""The stage and its rotor as one rigid body with a spinning rotor (a gyrostat), against ``xp``.

Frames (design/architecture.md, "Six degrees of freedom"): earth (x east, y north, h up), body
(z_b along the stage axis towards the hub; at the identity attitude the body axes are the earth
axes), hub = body axes translated to the hub, r_hub = (0, 0, hub_above_cg) from the centre of mass.
The attitude is the unit quaternion q = (q0, q1, q2, q3), body to earth: v_earth = C(q) v_body.

Equations (the gyrostat: a rigid body carrying a symmetric rotor spinning about z_b at the absolute
rate Omega, angular momentum h = I_rotor Omega along z_b; P. C. Hughes, *Spacecraft Attitude
Dynamics*, Wiley 1986, ch. 4 / Dover 2004, "gyrostats"; H. Schaub & J. Junkins, *Analytical
Mechanics of Space Systems*, AIAA 2003, sec. 4.4):

    m dv_e/dt           = C(q) F_b + m (0, 0, -g)
    dq/dt               = 1/2 q (x) (0, omega_b)                     (Hamilton product)
    J' d omega_b/dt     = M_b - Q z_b - omega_b x (J' omega_b + h z_b)
    I_rotor dOmega/dt   = Q

F_b, M_b: the external force and moment about the centre of mass in body axes (rotor and stage
aerodynamics); Q the shaft torque of the air on the rotor (it spins the rotor, not the body: the
rotor runs on a free bearing); J' = J - I_rotor z_b z_b the inertia of the whole (stage, rotor,
control mass) about the centre of mass less the rotor's spin inertia.  Without F, M and Q the
angular momentum C(q)(J' omega_b + h z_b) and the energy 1/2 omega_b.J' omega_b + 1/2 I_rotor
Omega^2 are conserved exactly (tests/test_six_dof.py).  Omega is the rotor speed the blade elements
see (today's ``omega``); at zero body rates it is the rotor speed relative to the stage too.

Mass properties (:func:`mass_properties`): the stage a uniform solid cylinder of its length L and
diameter D (an ASSUMPTION: the thesis gives the stage's mass and size, not its inertia; a stage
with its motor casing and propellant gone is closer to a thin-walled tube, whose transverse inertia
differs by (3 r^2 -> 6 r^2)/12 in the radial term, negligible at L/D = 22.6, and whose mass
distribution along the axis is unknown: ``stage_inertia_kg_m2`` overrides it); the rotor's blades
and control mass as a point mass at the hub plus the rotor's transverse inertia I_rotor / 2 (a thin
disk); the hub ``rotor_height_m`` above the stage's base (the ground-effect option's figure, the
stage length by default: the rotor on top of the stage).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .backend import NUMPY


def quat_to_matrix(q0, q1, q2, q3):
    """C(q) (rows of xp scalars), body to earth, for a quaternion of any norm (divided by |q|^2)."""
    n = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    s = 2.0 / n
    return [[1.0 - s * (q2 * q2 + q3 * q3), s * (q1 * q2 - q0 * q3), s * (q1 * q3 + q0 * q2)],
            [s * (q1 * q2 + q0 * q3), 1.0 - s * (q1 * q1 + q3 * q3), s * (q2 * q3 - q0 * q1)],
            [s * (q1 * q3 - q0 * q2), s * (q2 * q3 + q0 * q1), 1.0 - s * (q1 * q1 + q2 * q2)]]


def quat_rate(q0, q1, q2, q3, p, q, r):
    """dq/dt = 1/2 q (x) (0, p, q, r) for body rates (p, q, r) rad/s."""
    return (0.5 * (-q1 * p - q2 * q - q3 * r), 0.5 * (q0 * p + q2 * r - q3 * q),
            0.5 * (q0 * q - q1 * r + q3 * p), 0.5 * (q0 * r + q1 * q - q2 * p))


def quat_from_euler(phi, theta_b, psi_b, xp=math):
    """The quaternion of the roll-pitch-yaw (z-y-x) angles phi, theta_b, psi_b (rad); ``xp`` any
    namespace with cos and sin (math: floats; the casadi backend: the rotor FMU's generated C)."""
    cr, sr = xp.cos(phi / 2), xp.sin(phi / 2)
    cp, sp = xp.cos(theta_b / 2), xp.sin(theta_b / 2)
    cy, sy = xp.cos(psi_b / 2), xp.sin(psi_b / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def quat_to_euler(q0, q1, q2, q3, xp=NUMPY):
    """(phi, theta_b, psi_b) rad, the roll-pitch-yaw (z-y-x) angles of a unit quaternion (the inverse
    of :func:`quat_from_euler`; theta_b in [-pi/2, pi/2], by atan2 of its sine and cosine)."""
    sp = xp.minimum(xp.maximum(2.0 * (q0 * q2 - q3 * q1), -1.0), 1.0)
    return (xp.arctan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2)),
            xp.arctan2(sp, xp.sqrt(xp.maximum(1.0 - sp * sp, 0.0))),
            xp.arctan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3)))


def tilt_rad(q0, q1, q2, q3, xp=NUMPY):
    """Angle between the stage axis z_b and the vertical (rad)."""
    C = quat_to_matrix(q0, q1, q2, q3)
    return xp.arccos(xp.minimum(xp.maximum(C[2][2], -1.0), 1.0))


def mat_vec(C, v):
    return [C[i][0] * v[0] + C[i][1] * v[1] + C[i][2] * v[2] for i in range(3)]


def mat_t_vec(C, v):
    return [C[0][i] * v[0] + C[1][i] * v[1] + C[2][i] * v[2] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


@dataclass(frozen=True)
class MassProperties:
    """Mass (kg), centre of mass above the stage's base (m), the hub above the centre of mass (m),
    the inertia about the centre of mass J' (kg m^2, transverse Jt about x_b and y_b, axial Ja about
    z_b, the rotor's spin inertia excluded) and the rotor's spin inertia I_rotor (kg m^2)."""

    mass_kg: float
    cg_above_base_m: float
    hub_above_cg_m: float
    transverse_kg_m2: float
    axial_kg_m2: float
    rotor_inertia_kg_m2: float


def mass_properties(stage_mass_kg, stage_length_m, stage_diameter_m, rotor_mass_kg, rotor_inertia_kg_m2,
                    rotor_height_m, mass_factor=1.0, stage_inertia_kg_m2=None, ballast_kg=0.0,
                    ballast_above_base_m=0.0, stage_cg_above_base_m=None) -> MassProperties:
    """:class:`MassProperties` of the stage (uniform solid cylinder unless ``stage_inertia_kg_m2`` =
    (transverse about its own centre, axial) is given), the rotor + control mass at the hub
    (module docstring) and an optional ballast, a point mass ``ballast_kg`` at ``ballast_above_base_m``
    (added to the total; 0 by default); ``stage_cg_above_base_m``: the stage's own centre of mass
    above its base (default L/2, the uniform cylinder's; its inertia about that centre as given or
    the cylinder's).  ``mass_factor`` scales the stage + rotor mass as
    :class:`~.scenario.Scenario`'s does (the stage's share; the rotor inertia unchanged).  Plain
    arithmetic on the inputs, so casadi symbols may stand for any of them (the stability map)."""
    m_r = rotor_mass_kg
    m_sr = (stage_mass_kg + m_r) * mass_factor
    m_s = m_sr - m_r                       # the scenario's mass factor lands on the stage
    m_bal, z_bal = ballast_kg, ballast_above_base_m
    m = m_sr + m_bal
    L, D = stage_length_m, stage_diameter_m
    z_s = 0.5 * L if stage_cg_above_base_m is None else stage_cg_above_base_m
    z_h = rotor_height_m
    z_cg = (m_s * z_s + m_r * z_h + m_bal * z_bal) / m
    if stage_inertia_kg_m2 is None:
        It_s = m_s * (3.0 * (D / 2) ** 2 + L * L) / 12.0
        Ia_s = m_s * (D / 2) ** 2 / 2.0
    else:
        It_s, Ia_s = stage_inertia_kg_m2
    I_r = rotor_inertia_kg_m2
    Jt = It_s + m_s * (z_s - z_cg) ** 2 + m_r * (z_h - z_cg) ** 2 + m_bal * (z_bal - z_cg) ** 2 + 0.5 * I_r
    return MassProperties(m, z_cg, z_h - z_cg, Jt, Ia_s, I_r)


def gyrostat_rates(mp: MassProperties, quat, w_b, Omega, F_b, M_b, Q, g):
    """(dv_e/dt (3), dq/dt (4), d omega_b/dt (3), dOmega/dt) of the module docstring's equations,
    for lists of xp scalars: quat (4), body rates w_b (3), force F_b and moment M_b (3, body axes,
    about the centre of mass, the shaft torque Q included in M_b's z or not: it is removed here as
    Q z_b only if ``M_b`` holds it - pass M_b without it and Q separately), g (m/s^2)."""
    C = quat_to_matrix(*quat)
    F_e = mat_vec(C, F_b)
    a = [F_e[0] / mp.mass_kg, F_e[1] / mp.mass_kg, F_e[2] / mp.mass_kg - g]
    Jt, Ja, h = mp.transverse_kg_m2, mp.axial_kg_m2, mp.rotor_inertia_kg_m2 * Omega
    H = [Jt * w_b[0], Jt * w_b[1], Ja * w_b[2] + h]
    gyro = cross(w_b, H)
    dw = [(M_b[0] - gyro[0]) / Jt, (M_b[1] - gyro[1]) / Jt, (M_b[2] - gyro[2]) / Ja]
    return a, quat_rate(*quat, *w_b), dw, Q / mp.rotor_inertia_kg_m2


def heights(s, cg_above_base_m, hub_above_cg_m, stage_length_m):
    """(base, hub, mid-stage) heights (m) of the 6-DOF state ``s`` (position h of the centre of
    mass at s[2], quaternion at s[6:10]; xp scalars or floats): h plus C_33 times the body-axis
    offsets of those points from the centre of mass."""
    C33 = quat_to_matrix(s[6], s[7], s[8], s[9])[2][2]
    return (s[2] - C33 * cg_above_base_m, s[2] + C33 * hub_above_cg_m,
            s[2] + C33 * (0.5 * stage_length_m - cg_above_base_m))
