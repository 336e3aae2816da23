"""A solid-cloth parachute for the stage: terminal descent, size, mass, packed volume, opening load.

Steady descent (drag-area model, T. W. Knacke, *Parachute Recovery Systems Design Manual*, NWC TP
6575, 1991, chapters 4-5): under a canopy of nominal area S0 (the cloth area) the stage descends
at its terminal speed, where drag equals weight,

    v = sqrt(2 m g / (rho (Cd0 S0 + (Cd A)_stage)))                    (m: stage + parachute)

so v falls as 1/sqrt(S0).  The inverse gives S0 for a required speed; when the parachute's own
mass m_p = sigma S0 counts in m (:func:`area_for_speed_with_own_mass`) it is linear in S0:
S0 (Cd0 - 2 g sigma / (rho v^2)) = 2 g m_stage / (rho v^2) - (Cd A)_stage, impossible (no canopy
lands that slowly: it would have to carry more of its own cloth than it gains in drag) once
Cd0 <= 2 g sigma / (rho v^2).  Quasi-steady descent through the atmosphere
(:func:`quasi_steady_descent`): v(h) from rho(h), g(h), t = integral dh / v(h) (the transient
from the deployment speed to the terminal speed, a few seconds, is neglected: state it).

Canopy types (:data:`CANOPIES`; Knacke table 5-1, "solid textile parachutes", the preliminary
design data): Cd0 on S0 and the opening-force coefficient C_x at infinite mass (the peak opening
force over the steady drag at the snatch speed when the speed does not decay during the
inflation, i.e. wind-tunnel conditions):

===============  ===========  =======  ==================================================
canopy           Cd0          C_x      note
===============  ===========  =======  ==================================================
flat circular    0.75-0.80    ~1.7     oscillation +-10 to +-40 deg
conical          0.75-0.90    ~1.8     oscillation +-10 to +-30 deg
cross            0.60-0.85    1.1-1.2  oscillation 0 to +-3 deg; 1.15 used, the mid-value
===============  ===========  =======  ==================================================

(The table's values as the manual's table 5-1 is commonly reproduced; the flat-circular Cd0 range is
the one robust.py cites too.  They were not re-read from a scan of the manual for this module: check
them there before relying on the conical and cross rows.)

Mass per nominal area sigma (kg/m^2 of S0): the cloth alone is 1.1 oz/yd^2 = 0.0373 kg/m^2
(PIA-C-7020 type I, formerly MIL-C-7020 type I, the standard light ripstop canopy nylon), a hard
lower bound.  Lines, tapes, seams, vent and skirt bands, riser and swivel come on top.  One
published whole-parachute figure for this size class: a 6 ft (20 ft^2 = 1.86 m^2) cross canopy of
1.1 oz/yd^2 ripstop with 16 dacron lines, links and a 5 ft bridle, 5.9 oz = 0.167 kg, i.e.
0.090 kg/m^2 (Astrobee D project, rocketryonline.com, "Parachute specifications and
performance").  The default :data:`PARACHUTE_MASS_PER_AREA` = 0.10 kg/m^2 (2.7 x the cloth) is an
**assumption** near that point, and the studies show the trade from the cloth-only 0.037 to
0.30 kg/m^2.  (Knacke's manual gives weights and pack densities of built parachutes in its design
chapters; they could not be consulted for this module, so the pack densities below come from the
sources named with them.  Section numbers of the manual are not quoted where they were not
checked.)

Packed density (kg/m^3 of the pack: mass / volume; nylon fibre itself is ~1140 kg/m^3):
:data:`PACK_DENSITY` -- ``hand``: 320 kg/m^3 (20 lb/ft^3), an **assumption** for a canopy folded
and tamped into a bag by hand; ``pressed_15psi``: 481 kg/m^3 (30 lb/ft^3), reached by compressing
at 15 psi, and ``pressed_100psi``: 721 kg/m^3 (45 lb/ft^3) at 100 psi, which starts to damage the
nylon (T. Gene Engler, Fruity Chutes, "Parachute recovery technology", NARCON 2013, citing
published packing studies); ``pressure``: 641 kg/m^3 (40 lb/ft^3), hydraulic press plus vacuum
sealing as for NASA's Orion main parachutes (NASA, Orion parachute qualification test release,
July 2018).  Packed volume = m_p / density.

Opening load (Pflanz's method as Knacke gives it in chapter 5, "Parachute performance", opening forces; E. Pflanz, "Zur Bestimmung der
Verzoegerung beim Oeffnungsstoss von Lastenfallschirmen", ZWB FB 1706, 1942):

    F_o = C_x X_1 q_s (C_D S)_o,     q_s = rho v_s^2 / 2 at the snatch (line-stretch) state,

X_1 the force-reduction factor of a finite mass.  Pflanz takes the drag area growing as
(C_D S)(t) = (C_D S)_o (t/t_f)^j over the filling time t_f = n D0 / v_s (n the canopy fill
constant, Knacke chapter 5, "filling time") and neglects gravity during the inflation; then
m dv/dt = -q (C_D S)(t) integrates in closed form, v_s / v = 1 + tau^(j+1) / (A (j+1)) with
tau = t / t_f and the ballistic parameter A = 2 m / (rho (C_D S)_o v_s t_f), so

    F / (q_s (C_D S)_o) = tau^j / (1 + tau^(j+1) / (A (j+1)))^2,
    X_1 = that at tau* = min(1, (j (j+1) A / (j+2))^(1/(j+1)))          (:func:`pflanz_x1`)

(the maximum over 0 <= tau <= 1: interior when tau* < 1, the full-open instant otherwise), which
is the family of curves Knacke reproduces against A for j = 1/2, 1, 2; X_1 -> 1 as A -> infinity
(infinite mass: C_x alone) and X_1 -> 0 for a light load.  The fill constant n and the exponent j
are not tabulated for this canopy size and speed: n = 8 and j = 1 are **assumptions** (solid
cloth canopies fill in roughly 8 nominal diameters), and the studies show n = 4-14, j = 1/2-2.
:func:`inflation_history` integrates the same model with gravity along the (vertical) path, which
Pflanz neglects, to show what that leaves out.
Descent in a wind (:func:`canopy_acceleration`): the canopy's drag acts against the velocity
relative to the air, D = -1/2 rho (C_D S) |V_rel| V_rel with V_rel = (v_x - wind_u, v_y - wind_v,
-v) (v the descent speed, positive down), the point-mass model of RocketPy's parachute phase
(without its added mass and Coriolis terms); the canopy drifts with the wind once its horizontal
relative speed has decayed (a time constant of about v_terminal / g, under a second).

Two canopies (drogue + main, "dual deployment"): each descends at its own :func:`terminal_speed`
(the drag area of whatever is open, the mass of everything under it); the drogue is sized with
:func:`area_for_speed_with_own_mass` for a fast descent (17-21 m/s in rocketry practice) and the
main opens low (90-300 m); the switch between them, at the main's height, and its sources are in
:mod:`autorotation.simulation.parachute_descent`.

Knacke's mass ratio R_m = rho (C_D S)_o^(3/2) / m (:func:`mass_ratio`) says which regime applies:
R_m -> 0 is the infinite-mass case (the speed hardly decays during the inflation: C_x alone), R_m of order 1 and above a finite mass (X_1 well below 1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .backend import NUMPY

__all__ = ["CanopyType", "CANOPIES", "CLOTH_MASS_PER_AREA", "PARACHUTE_MASS_PER_AREA", "PACK_DENSITY",
           "FILL_CONSTANT", "INFLATION_EXPONENT", "terminal_speed", "area_for_speed",
           "area_for_speed_with_own_mass", "nominal_diameter", "canopy_mass", "packed_volume",
           "area_for_mass", "area_for_packed_volume", "fill_time", "ballistic_parameter",
           "pflanz_x1", "opening_force", "mass_ratio", "inflation_history", "quasi_steady_descent",
           "canopy_acceleration"]

OZ_PER_YD2 = 0.0339057  # kg/m^2 per oz/yd^2 (28.3495 g / 0.836127 m^2)
CLOTH_MASS_PER_AREA = 1.1 * OZ_PER_YD2   # kg/m^2, PIA-C-7020 type I canopy cloth (module docstring)
PARACHUTE_MASS_PER_AREA = 0.10           # kg/m^2 of S0, whole parachute: an assumption (docstring)
LB_FT3 = 16.0185                         # kg/m^3 per lb/ft^3
PACK_DENSITY = dict(hand=20.0 * LB_FT3,            # assumption (docstring)
                    pressed_15psi=30.0 * LB_FT3,   # Fruity Chutes, NARCON 2013
                    pressure=40.0 * LB_FT3,        # NASA Orion, press + vacuum, 2018
                    pressed_100psi=45.0 * LB_FT3)  # Fruity Chutes, NARCON 2013 (damages nylon)
FILL_CONSTANT = 8.0       # n in t_f = n D0 / v_s: an assumption for a solid cloth canopy (docstring)
INFLATION_EXPONENT = 1.0  # j in (C_D S)(t) ~ t^j (Pflanz): an assumption (docstring)


@dataclass(frozen=True)
class CanopyType:
    """Preliminary design data of a canopy type (Knacke table 5-1): Cd0 range on S0, C_x."""

    name: str
    cd0_range: tuple
    cx: float
    cx_range: tuple

    @property
    def cd0(self) -> float:
        """The mid-value of the Cd0 range."""
        return 0.5 * (self.cd0_range[0] + self.cd0_range[1])


CANOPIES = {
    "flat_circular": CanopyType("flat circular", (0.75, 0.80), 1.7, (1.7, 1.7)),
    "conical": CanopyType("conical", (0.75, 0.90), 1.8, (1.8, 1.8)),
    "cross": CanopyType("cross", (0.60, 0.85), 1.15, (1.1, 1.2)),
}


def _positive(name, x):
    a = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {x!r}")
    return a


def terminal_speed(mass_kg, cd0, s0_m2, rho, g, stage_drag_area_m2=0.0, xp=NUMPY):
    """Terminal descent speed in m/s, sqrt(2 m g / (rho (Cd0 S0 + (Cd A)_stage)))."""
    return xp.sqrt(2.0 * mass_kg * g / (rho * (cd0 * s0_m2 + stage_drag_area_m2)))


def area_for_speed(mass_kg, speed_m_s, cd0, rho, g, stage_drag_area_m2=0.0):
    """Nominal area S0 in m^2 that lands ``mass_kg`` (everything under the canopy) at ``speed_m_s``."""
    v = _positive("speed_m_s", speed_m_s)
    return (2.0 * np.asarray(mass_kg) * g / (rho * v * v) - stage_drag_area_m2) / cd0


def area_for_speed_with_own_mass(stage_mass_kg, speed_m_s, cd0, rho, g,
                                 mass_per_area=PARACHUTE_MASS_PER_AREA, stage_drag_area_m2=0.0):
    """S0 in m^2 for ``speed_m_s`` when the parachute's own mass sigma S0 is carried too (module
    docstring); NaN where no canopy can land that slowly (Cd0 <= 2 g sigma / (rho v^2))."""
    v = _positive("speed_m_s", speed_m_s)
    k = 2.0 * g / (rho * v * v)
    den = cd0 - k * mass_per_area
    num = k * np.asarray(stage_mass_kg, dtype=float) - stage_drag_area_m2
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)


def nominal_diameter(s0_m2, xp=NUMPY):
    """D0 = sqrt(4 S0 / pi) in m."""
    return xp.sqrt(4.0 * s0_m2 / math.pi)


def canopy_mass(s0_m2, mass_per_area=PARACHUTE_MASS_PER_AREA):
    """Parachute mass in kg, sigma S0."""
    return mass_per_area * s0_m2


def area_for_mass(mass_kg, mass_per_area=PARACHUTE_MASS_PER_AREA):
    """S0 in m^2 of a parachute of mass ``mass_kg``."""
    return np.asarray(mass_kg, dtype=float) / mass_per_area


def packed_volume(mass_kg, pack_density_kg_m3):
    """Packed volume in m^3 of a parachute of ``mass_kg`` at a pack density in kg/m^3."""
    return np.asarray(mass_kg, dtype=float) / pack_density_kg_m3


def area_for_packed_volume(volume_m3, pack_density_kg_m3, mass_per_area=PARACHUTE_MASS_PER_AREA):
    """S0 in m^2 of the parachute that fills ``volume_m3`` at the pack density."""
    return np.asarray(volume_m3, dtype=float) * pack_density_kg_m3 / mass_per_area


def fill_time(d0_m, snatch_speed_m_s, fill_constant=FILL_CONSTANT):
    """Filling time t_f = n D0 / v_s in s (Knacke chapter 5, "filling time")."""
    return fill_constant * np.asarray(d0_m) / _positive("snatch_speed_m_s", snatch_speed_m_s)


def ballistic_parameter(mass_kg, rho, drag_area_m2, snatch_speed_m_s, fill_time_s):
    """Pflanz's A = 2 m / (rho (C_D S)_o v_s t_f), dimensionless."""
    return 2.0 * np.asarray(mass_kg) / (rho * drag_area_m2 * snatch_speed_m_s * fill_time_s)


def pflanz_x1(a, j=INFLATION_EXPONENT):
    """Pflanz's force-reduction factor X_1(A, j) (module docstring; closed form, 0 < X_1 <= 1)."""
    a = _positive("ballistic parameter A", a)
    if not (math.isfinite(j) and j > 0):
        raise ValueError(f"inflation exponent j must be > 0, got {j!r}")
    tau = np.minimum(1.0, (j * (j + 1.0) * a / (j + 2.0)) ** (1.0 / (j + 1.0)))
    return tau ** j / (1.0 + tau ** (j + 1.0) / (a * (j + 1.0))) ** 2


def opening_force(drag_area_m2, rho, snatch_speed_m_s, cx, x1):
    """Peak opening force in N, F_o = C_x X_1 q_s (C_D S)_o (Knacke chapter 5, Pflanz's method)."""
    return cx * x1 * 0.5 * rho * np.asarray(snatch_speed_m_s) ** 2 * drag_area_m2


def mass_ratio(rho, drag_area_m2, mass_kg):
    """Descent in a wind (:func:`canopy_acceleration`): the canopy's drag acts against the velocity
relative to the air, D = -1/2 rho (C_D S) |V_rel| V_rel with V_rel = (v_x - wind_u, v_y - wind_v,
-v) (v the descent speed, positive down), the point-mass model of RocketPy's parachute phase
(without its added mass and Coriolis terms); the canopy drifts with the wind once its horizontal
relative speed has decayed (a time constant of about v_terminal / g, under a second).

Knacke's mass ratio R_m = rho (C_D S)_o^(3/2) / m (dimensionless)."""
    return rho * np.asarray(drag_area_m2) ** 1.5 / mass_kg


def inflation_history(mass_kg, rho, drag_area_m2, snatch_speed_m_s, fill_time_s, g=0.0,
                      j=INFLATION_EXPONENT, n=401, t_end_factor=1.0):
    """Pflanz's inflation model integrated numerically, optionally with gravity along the
    vertical path: m dv/dt = m g - q (C_D S)_o min(t/t_f, 1)^j, from v_s at t = 0 to
    t_end_factor t_f.  Returns dict(t s, v m/s, force_N, x = F / (q_s (C_D S)_o))."""
    from scipy.integrate import solve_ivp

    m, cds, vs, tf = float(mass_kg), float(drag_area_m2), float(snatch_speed_m_s), float(fill_time_s)
    _positive("fill_time_s", tf)

    def rhs(t, y):
        return [g - 0.5 * rho * y[0] * abs(y[0]) * cds * min(t / tf, 1.0) ** j / m]

    t = np.linspace(0.0, t_end_factor * tf, n)
    sol = solve_ivp(rhs, (0.0, t[-1]), [vs], t_eval=t, rtol=1e-10, atol=1e-10, max_step=tf / 200)
    v = sol.y[0]
    force = 0.5 * rho * v * v * cds * np.minimum(t / tf, 1.0) ** j
    return dict(t=t, v=v, force_N=force, x=force / (0.5 * rho * vs * vs * cds))


def quasi_steady_descent(h_top_m, mass_kg, drag_area_m2, atmosphere, n=4001, temperature_offset_K=0.0):
    """Descent at the local terminal speed from ``h_top_m`` to the ground under a total drag area
    (Cd0 S0 + (Cd A)_stage) in m^2: v(h) = sqrt(2 m g(h) / (rho(h) C_D S)), t(h) = integral dh / v.
    ``atmosphere``: an :class:`~autorotation.physics.atmosphere.Atmosphere`.  Returns dict(h m
    descending to 0, v m/s, t s from the top; duration_s)."""
    h = np.linspace(float(h_top_m), 0.0, n)
    rho, _, g = atmosphere.rho_mu_g(h, temperature_offset_K=temperature_offset_K)
    v = np.sqrt(2.0 * mass_kg * g / (rho * drag_area_m2))
    dt = 0.5 * (1.0 / v[1:] + 1.0 / v[:-1]) * (-np.diff(h))
    t = np.concatenate([[0.0], np.cumsum(dt)])
    return dict(h=h, v=v, t=t, duration_s=float(t[-1]))


def canopy_acceleration(rho, g, v_x, v_y, v, wind_u, wind_v, drag_area_m2, mass_kg, xp=NUMPY):
    """(dv_x/dt, dv_y/dt, dv/dt) in m/s^2 under a canopy of drag area C_D S (m^2) in a horizontal
    wind (module docstring): a = -1/2 rho C_D S |V_rel| V_rel / m + gravity, v positive down."""
    ru, rv = v_x - wind_u, v_y - wind_v
    k = 0.5 * rho * drag_area_m2 * xp.sqrt(ru * ru + rv * rv + v * v) / mass_kg
    return -k * ru, -k * rv, g - k * v
