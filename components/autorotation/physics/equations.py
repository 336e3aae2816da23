"""The translation-only descent's equations of motion, written once against ``xp``.

The one definition of the states, rates and output channels of the axial, dynamic-inflow and 3-DOF
(horizontal) descents; numpy evaluates it (:class:`autorotation.simulation.model.DescentModel`,
``xp=SCALAR`` for one state, ``NUMPY`` for arrays), casadi builds the optimal flare's rates from it
(:mod:`autorotation.control.dynamics`) and casadi writes it as C for the compiled descent and the
FMUs (:mod:`autorotation.native.expressions`, the ``arx_eom_*`` functions, called by
``native/c/ar_descent_model.c``, ``fmi/c/fmu_body.c`` and ``fmi/c/fmu_rotor.c``).

States (SI units, names of the paper and of docs/architecture.md):

* axial: ``h`` m (height above ground), ``v`` m/s (descent speed, positive down), ``omega`` rad/s;
* dynamic inflow: the axial states and ``v_i`` m/s (the induced velocity, a state);
* 3-DOF: the axial states and ``x``, ``y`` m (east / north), ``v_x``, ``v_y`` m/s.

Rates (paper eqs. 14, 16, 19; body.py's cross-flow drag):

    dh/dt = -v,   dv/dt = -a_v,   a_v = (T + D_stage)/m - g,   D_stage = 1/2 rho Cd A v|v|,
    d omega/dt = Q / I_rotor,     d v_i/dt = the dynamic-inflow lag (inflow.dynamic_inflow_rate),
    dx/dt = v_x, dy/dt = v_y,     d(v_x, v_y)/dt = (D_h + F_rotor) / m.

Inputs: the state, the atmosphere outputs at h (``rho``, ``mu``, ``g``, and the wind ``wind_u``,
``wind_v``), the rotor's loads from the solve (``T`` N, ``Q`` N m, the in-plane hub force ``F_x``,
``F_y`` N) and the ``deployed`` flag.  The stowed rotor (deployed false) carries no load: T, Q, F and
every rotor rate are masked to 0 here (the mask is part of the model, not of the caller; a caller may
skip the rotor's evaluation and pass zeros).  The rotor solve itself (the momentum inflow's root)
sits between :func:`rotor_inputs` (the assembly before it: the weight m g of the paper inflow's v_h
and the rotor's height above the ground for the ground effect) and the rate functions (after it); it
stays a generic solver (numpy: ``Rotor.loads``, C: ``ar_model.c``'s root finder over generated
residuals).
"""
from __future__ import annotations

from .backend import NUMPY
from .body import horizontal_acceleration, stage_drag, vertical_acceleration

G0 = 9.80665  # m/s^2, standard gravity of the g-load channel (the paper's "g's")

AXIAL_STATES = ("h", "v", "omega")
DYNAMIC_STATES = AXIAL_STATES + ("v_i",)
HORIZONTAL_STATES = AXIAL_STATES + ("x", "y", "v_x", "v_y")

# the rotor's output channels with their value while the rotor is stowed (None: the descent speed v,
# the airflow through the stowed disk)
ROTOR_CHANNELS = (("thrust", 0.0), ("torque", 0.0), ("v_i", 0.0), ("U_P", None), ("CdR", 0.0),
                  ("lambda_axial", 0.0), ("stalled_fraction", 1.0))


def ground_height(h, xp=NUMPY):
    """The height the atmosphere and the rotor are evaluated at, m: max(h, 0) (the integrator may
    step a little below the ground before the touchdown event)."""
    return xp.maximum(h, 0.0)


def rotor_inputs(h, g, mass_kg, rotor_height_m):
    """The assembly before the rotor solve: (weight m g in N, the rotor disk's height above the ground
    h + rotor_height_m in m for the ground effect).  ``h`` is the clamped height
    (:func:`ground_height`); pass rotor_height_m None without the ground effect (height None)."""
    return mass_kg * g, (None if rotor_height_m is None else h + rotor_height_m)


def masked(deployed, value, stowed, xp=NUMPY):
    """``value`` with the rotor deployed, ``stowed`` with it stowed (the stowed-rotor mask)."""
    return xp.where(deployed, value, stowed)


def axial_rates(v, T, Q, rho, g, mass_kg, inertia_kg_m2, drag_area_m2, deployed, xp=NUMPY, airspeed=None):
    """(dh/dt m/s, dv/dt m/s^2, d omega/dt rad/s^2, a_v m/s^2, D_stage N) of the axial descent
    (eqs. 14, 16, 19) at descent speed v with the rotor's thrust T and torque Q (masked to 0 with the
    rotor stowed).  ``airspeed``: the axial airspeed (m/s, down) the stage's drag sees, where a
    vertical gust makes it differ from v (the closed loop's plant); None: v (still air)."""
    T = masked(deployed, T, 0.0, xp)
    drag = stage_drag(rho, v if airspeed is None else airspeed, drag_area_m2, xp)
    a_v = vertical_acceleration(T, drag, mass_kg, g)
    return -v, -a_v, masked(deployed, Q / inertia_kg_m2, 0.0 * v, xp), a_v, drag


def inflow_rate(dvi_dt, deployed, xp=NUMPY):
    """d v_i/dt of the dynamic-inflow state: the rotor's lag rate (``inflow.dynamic_inflow_rate``),
    0 with the rotor stowed (v_i stays 0 until the deployment)."""
    return masked(deployed, dvi_dt, 0.0, xp)


def horizontal_rates(v_x, v_y, rho, wind_u, wind_v, F_x, F_y, crossflow_area_m2, mass_kg, deployed,
                     xp=NUMPY):
    """(dx/dt, dy/dt m/s, dv_x/dt, dv_y/dt m/s^2) of the horizontal states: the stage's cross-flow
    drag at the relative wind plus the rotor's in-plane hub force (F_x, F_y) N, masked to 0 with the
    rotor stowed (body.horizontal_acceleration)."""
    ax, ay, _, _ = horizontal_acceleration(rho, v_x, v_y, wind_u, wind_v, crossflow_area_m2, mass_kg,
                                           masked(deployed, F_x, 0.0, xp), masked(deployed, F_y, 0.0, xp), xp)
    return v_x, v_y, ax, ay


def rotor_channels(v, deployed, rho, g, rotor, mass_kg, inertia_kg_m2, drag_area_m2, xp=NUMPY):
    """The rotor's output channels (:data:`ROTOR_CHANNELS`, masked while stowed) and the body's
    (a_v m/s^2, g_load = a_v / g0, a_ang = Q / I rad/s^2, stage_drag N) from the rotor's performance
    ``rotor`` (a mapping with the keys of ROTOR_CHANNELS)."""
    out = {k: masked(deployed, rotor[k], v if stowed is None else stowed, xp) for k, stowed in ROTOR_CHANNELS}
    _, _, a_ang, a_v, drag = axial_rates(v, out["thrust"], out["torque"], rho, g, mass_kg, inertia_kg_m2,
                                         drag_area_m2, deployed, xp)
    out.update(a_v=a_v, g_load=a_v / G0, a_ang=a_ang, stage_drag=drag)
    return out


# the output table's channels, in the order of the compiled table's columns (native/descent.py);
# the last six only with horizontal motion
OUTPUT_CHANNELS = ("t", "h", "v", "a_v", "g_load", "omega", "a_ang", "thrust", "torque", "v_i", "U_P", "CdR",
                   "lambda_axial", "stalled_fraction", "theta", "rho", "mu", "g", "stage_drag", "deployed",
                   "x", "y", "v_x", "v_y", "wind_u", "wind_v")
HORIZONTAL_CHANNELS = OUTPUT_CHANNELS[-6:]


def output_channels(t, h, v, omega, theta, deployed, rho, mu, g, rotor, mass_kg, inertia_kg_m2, drag_area_m2,
                    horizontal=None, wind=None, xp=NUMPY):
    """Every output channel (:data:`OUTPUT_CHANNELS`) at time t s and state (h, v, omega) with pitch
    theta rad, the atmosphere (rho, mu, g) at the clamped height and the rotor's performance ``rotor``
    (:func:`rotor_channels`); ``horizontal``: the states (x, y, v_x, v_y) and ``wind`` (wind_u,
    wind_v) m/s at h, which add the last six channels (None: the axial table without them).
    ``deployed`` is returned as 1.0 / 0.0."""
    ch = rotor_channels(v, deployed, rho, g, rotor, mass_kg, inertia_kg_m2, drag_area_m2, xp)
    out = dict(t=t, h=h, v=v, omega=omega, theta=theta, rho=rho, mu=mu, g=g,
               deployed=masked(deployed, 1.0, 0.0, xp), **ch)
    if horizontal is not None:
        out.update(zip(HORIZONTAL_CHANNELS, (*horizontal, *wind)))
    return {k: out[k] for k in OUTPUT_CHANNELS if k in out}
