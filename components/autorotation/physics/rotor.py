"""Rotor in axial flight by Blade Element Theory (paper section 2.1, eqs. 1-11, 12-13, 19-22).

Each blade is cut into ``n_sections`` elements of width dx = (R - r_root)/n from the root cut-out
r_root to the tip, evaluated at their mid-points x_j (midpoint rule for eqs. 10-11).  At a section:

    U_P = V_c - v_i                       (eq. 1, > 0: air going up through the disk)
    U_T = omega x                         (eq. 2)
    phi = atan2(U_P, U_T)                 (eq. 4; the signed form, so that U_P < 0 in the vortex
                                           ring state or in climb gives phi < 0)
    alpha = phi + theta                   (eq. 5, theta < 0 in autorotation)
    Re = rho |U| c / mu                   (eq. 15)
    dL, dD = 1/2 rho |U|^2 c dx (Cl, Cd)  (eqs. 6-7)
    dT = N_b (dL cos phi + dD sin phi)        = N_b 1/2 rho c dx |U| (Cl U_T + Cd U_P)   (eq. 8)
    dQ = N_b (dL sin phi - dD cos phi) x      = N_b 1/2 rho c dx |U| (Cl U_P - Cd U_T) x (eq. 9)

(the right-hand forms use cos phi = U_T/|U|, sin phi = U_P/|U| and need no trigonometry).
Q > 0 accelerates the rotor: d omega / dt = Q / I_rotor (eq. 19), with the thesis' thin-plate
inertia I = (c^2 + 4 R^2) m_rot / 12.  Performance figures: solidity sigma = N_b c / (pi R)
(eq. 12), disk loading DL = m / (pi R^2) (eq. 13), rotor drag coefficient
CdR = T / (1/2 rho U_P^2 A) (eq. 21) and axial advance ratio lambda = U_P / (omega R) (eq. 22).

The functions take the array namespace ``xp`` (``backend.NUMPY`` or casadi) and a polar callable,
so that the optimal-flare problem evaluates the very same expressions symbolically.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import body, inflow
from .backend import NUMPY, SCALAR, asarray
from .polars import default_polar, friction_drag_coefficient

THETA_LIMIT_RAD = math.radians(30.0)


def blade_element_loads(U_P, omega, theta, rho, mu, nb, chord, x, dx, polar_fn, xp=NUMPY,
                        tip_weight=None, U_R=None):
    """Section kinematics and loads (eqs. 1-9) for all blade elements.

    Scalar-per-rotor quantities (U_P m/s, omega rad/s, theta rad, rho kg/m^3, mu Pa s, nb, chord m,
    dx m) must broadcast against the section positions ``x`` (m, sections on the last axis).
    ``polar_fn(alpha_rad, Re) -> (Cl, Cd)``.  ``tip_weight`` (None: 1): the blade tip loss, the
    per-section fraction of each element that carries load (:func:`blade_tip_weights`), multiplying
    dT and dQ.  Returns a dict of per-section arrays: U_T, phi, alpha, Re, cl, cd, dT (N), dQ (N m).

    ``U_R`` (m/s, None: no radial flow): the radial air speed along the blade (outward > 0; in an
    edgewise flow V_h it is V_h cos psi, :mod:`.oblique`).  The lift and the section's coefficients
    stay those of the flow normal to the blade, (U_T, U_P) (the independence principle for the
    yawed blade).  The profile drag's skin-friction part acts along the element's whole resultant
    velocity (U_T, U_R, U_P) with the dynamic pressure of |U_3| = sqrt(U_T^2 + U_R^2 + U_P^2)
    (W. Johnson, *Helicopter Theory*, 1980, sec. 5.2 and 5.4, the radial drag force; Leishman,
    *Principles of Helicopter Aerodynamics*, 2006, sec. 5.4.1, the yawed-flow profile power), its
    pressure part (the rest of cd, the separated flow of a stalled section) in the plane normal to
    the blade, as the lift: a spanwise flow over a plate adds friction only (S. F. Hoerner,
    *Fluid-Dynamic Drag*, 1965, ch. 3, yawed plates).  The friction part is cd_R = min(cd, cd_f(Re))
    (:func:`.polars.friction_drag_coefficient`, 0.0093 at Re = 1e6, above the attached NACA 0012's
    cd: there the whole cd is along the resultant, Johnson's form; a stalled cd ~ 2 is not):

        dD = N_b 1/2 rho c dx [(cd - cd_R) |U| (U_T, 0, U_P) + cd_R |U_3| (U_T, U_R, U_P)]

    (dT += dD_P, dQ -= dD_T x, ``dR`` = dD_R N outward, times ``tip_weight``; ``cd_R`` returned too).
    U_R = 0 gives the axial element bit for bit (|U_3| = |U|)."""
    U_T = omega * x
    U = xp.sqrt(U_P * U_P + U_T * U_T)
    phi = xp.arctan2(U_P, U_T)
    alpha = phi + theta
    Re = xp.maximum(rho * U * chord / mu, 1.0)  # U = 0 (rotor at rest in still air): no load anyway
    cl, cd = polar_fn(alpha, Re)
    q = (0.5 * nb) * rho * chord * dx * U
    out = dict(U_T=U_T, phi=phi, alpha=alpha, Re=Re, cl=cl, cd=cd)
    if U_R is None:   # the axial element's expressions, unchanged to the last bit
        dT = q * (cl * U_T + cd * U_P)
        dQ = q * (cl * U_P - cd * U_T) * x
    else:   # the drag's dynamic pressure and direction with the radial flow (docstring)
        # the axial expressions plus (q_d - q), 0.0 exactly at U_R = 0 (the axial element's bits)
        q_d = (0.5 * nb) * rho * chord * dx * xp.sqrt(U_P * U_P + U_T * U_T + U_R * U_R)
        dq = q_d - q
        cd_R = xp.minimum(cd, friction_drag_coefficient(Re, xp))
        dT = q * (cl * U_T + cd * U_P) + dq * cd_R * U_P
        dQ = (q * (cl * U_P - cd * U_T) - dq * cd_R * U_T) * x
        dR = q_d * cd_R * U_R
        out["dR"] = dR if tip_weight is None else dR * tip_weight
        out["cd_R"] = cd_R
    if tip_weight is not None:
        dT, dQ = dT * tip_weight, dQ * tip_weight
    out.update(dT=dT, dQ=dQ)
    return out


def thrust_torque(U_P, omega, theta, rho, mu, nb, chord, x, dx, polar_fn, xp=NUMPY, tip_weight=None):
    """Rotor thrust T (N) and torque Q (N m), eqs. 10-11, summed over the sections (``tip_weight``)."""
    e = blade_element_loads(U_P, omega, theta, rho, mu, nb, chord, x, dx, polar_fn, xp, tip_weight)
    return xp.sum_sections(e["dT"]), xp.sum_sections(e["dQ"])


# the design space every entry point accepts (CLI, API, FMUs: the C kernel's work areas are sized by these)
MAX_BLADES = 64         # N_b
MAX_SECTIONS = 1000     # blade elements per blade
# The design envelope of the command line and the studies' notebooks (check_design_envelope): bounds
# with a physical reason, tighter than the kernel's MAX_BLADES and the geometry's own checks
MAX_RADIUS_M = 10.0     # the thesis' mass fit, extrapolated beyond (check_design_envelope)
MAX_CHORD_M = 1.0       # the polar's Reynolds-number range at the tip speeds seen
MAX_SOLIDITY = 1.0      # sigma = N_b c / (pi R): above 1 the blades cover more than the disk


def check_design_envelope(nb, radius_m, chord_m, typed=None):
    """Refuse (ValueError naming the parameter, its value and the reason) a design outside what the
    model can honestly compute; the geometry itself is :meth:`RotorGeometry.create`'s to check.
    ``typed``: the values' text as the user gave it, by parameter name (the command line's).

    * ``radius_m`` <= 10 m.  The rotor's mass is the thesis' fit m_rot = N_b 0.4 R^2.6,
      m_control = 2.75 R^1.8 (kg), made for rotors on the 19 kg, 3 m Baltasar stage (the paper's GA
      searched 1-3 m).  At 10 m a 4-blade rotor weighs 810 kg, 43x the stage, and lands from the
      paper's 3000 m at 35 m/s, out of its terminal equilibrium (its inertia grows as R^4.6);
      beyond, the fit is extrapolated without meaning (R = 1e10 m: 1.6e26 kg).
    * ``chord_m`` <= 1 m.  The section polar's tables end at Re = 2e7 (edge values held beyond),
      which a 1 m chord reaches at ~290 m/s at sea level, above the 90-190 m/s tip speeds of the
      descents computed here.
    * the solidity N_b c / (pi R) <= 1, which caps N_b (the kernel's MAX_BLADES = 64 is a
      work-area bound, not a physical one): the blades' planform N_b c R would exceed the disk's
      pi R^2, so they would overlap.  The paper's design has 0.061; 64 of its blades, 0.98."""
    typed = typed or {}
    nb, R, c = (np.asarray(x, dtype=float) for x in (nb, radius_m, chord_m))
    text = lambda name, x: typed.get(name, f"{np.max(x):g}")
    _require(R <= MAX_RADIUS_M, f"radius_m must be <= {MAX_RADIUS_M:g} m, got {text('radius_m', R)}: the "
             "thesis mass model (N_b 0.4 R^2.6 + 2.75 R^1.8 kg, fitted to rotors of the 19 kg Baltasar stage) "
             "gives 810 kg with 4 blades at 10 m, landing at 35 m/s out of equilibrium; beyond, the fit is "
             "extrapolated without meaning")
    _require(c <= MAX_CHORD_M, f"chord_m must be <= {MAX_CHORD_M:g} m, got {text('chord_m', c)}: the "
             "section polar's tables end at Re = 2e7, which a 1 m chord reaches at ~290 m/s")
    sigma = nb * c / (np.pi * R)
    _require(sigma <= MAX_SOLIDITY, f"the solidity N_b c / (pi R) must be <= {MAX_SOLIDITY:g}, got "
             f"{np.max(sigma):.3g} with nb {text('nb', nb)}, chord_m {text('chord_m', c)}, radius_m "
             f"{typed.get('radius_m', f'{np.min(R):g}')}: the blades would cover more than the disk and overlap")


BLADE_TIP_LOSS_FORMS = ("wheatley",)
BLADE_TIP_LOSS_MIN = 0.5   # B below 0.5 is no tip loss but a different rotor


def wheatley_tip_loss_factor(chord_m, radius_m):
    """Wheatley's tip-loss factor B = 1 - c / (2 R) (J. B. Wheatley, "An aerodynamic analysis of the
    autogiro rotor with a comparison between calculated and experimental results", NACA Report 487,
    1934; Gessow & Myers, *Aerodynamics of the Helicopter*, 1952, ch. 5): the lift of the outer half
    chord of the blade is lost to the tip vortex.  0.974 for the TN-2474 rotor."""
    return 1.0 - chord_m / (2.0 * radius_m)


def prandtl_tip_loss_factor(thrust_coefficient, nb, xp=NUMPY):
    """Prandtl's tip-loss factor in Gessow & Myers' form, B = 1 - sqrt(2 C_T) / N_b (C_T =
    T / (rho A (Omega R)^2); Gessow & Myers 1952 ch. 5; W. Johnson, *Helicopter Theory*, 1980,
    section 2.4.4: Prandtl's F averaged over the tip at the hover inflow lambda = sqrt(C_T / 2)).
    It needs the thrust coefficient, so it is a per-operating-point factor (the validation evaluates
    it at the measured C_T); pass the resulting number as ``blade_tip_loss``."""
    return 1.0 - xp.sqrt(2.0 * xp.maximum(thrust_coefficient, 0.0)) / nb


def check_blade_tip_loss(blade_tip_loss, chord_m=None, radius_m=None):
    """The blade tip-loss option as a factor B (float) or None (off): None/False -> None;
    a number B in [0.5, 1] (1: no loss); ``"wheatley"`` -> :func:`wheatley_tip_loss_factor` of the
    design (needs the chord and radius; an array for a batch of designs)."""
    if blade_tip_loss is None or blade_tip_loss is False:
        return None
    if isinstance(blade_tip_loss, str):
        if blade_tip_loss not in BLADE_TIP_LOSS_FORMS:
            raise ValueError(f"blade_tip_loss must be None, a factor B in [{BLADE_TIP_LOSS_MIN}, 1] or "
                             f"one of {BLADE_TIP_LOSS_FORMS}, got {blade_tip_loss!r}")
        if chord_m is None:
            return blade_tip_loss
        return wheatley_tip_loss_factor(np.asarray(chord_m, dtype=float),
                                        np.asarray(radius_m, dtype=float))
    if isinstance(blade_tip_loss, bool):
        raise ValueError(f"blade_tip_loss must be None, a factor B or a form name, got {blade_tip_loss!r}")
    try:
        B = float(blade_tip_loss)
    except (TypeError, ValueError):
        raise ValueError(f"blade_tip_loss must be None, a factor B in [{BLADE_TIP_LOSS_MIN}, 1] or one "
                         f"of {BLADE_TIP_LOSS_FORMS}, got {blade_tip_loss!r}") from None
    if not (np.isfinite(B) and BLADE_TIP_LOSS_MIN <= B <= 1.0):
        raise ValueError(f"blade_tip_loss factor B must lie in [{BLADE_TIP_LOSS_MIN}, 1], got {blade_tip_loss!r}")
    return B


def blade_tip_weights(x, dx, radius_m, tip_factor, xp=NUMPY):
    """Per-section weights of the blade tip loss: the fraction of each element
    [x - dx/2, x + dx/2] inboard of the effective radius B R, min(max((B R - x + dx/2)/dx, 0), 1).

    The classical tip-loss factor (Prandtl; Wheatley, NACA Report 487, 1934; Gessow & Myers 1952
    ch. 5; Johnson, *Helicopter Theory* 1980 section 2.4.4) drops the blade's lift outboard of
    r = B R, where the tip vortex unloads it.  Here the element's whole load (lift and profile
    drag) outboard of B R is dropped, i.e. the blade is aerodynamically B R long; the profile drag
    of the last (1 - B) R, 2.6 % of the span of the TN-2474 rotor, is the difference to the
    lift-only form.  Unlike Prandtl's F at the local inflow angle it does not depend on the flow,
    so a rotor at rest (deployment) keeps its full inboard lift."""
    return xp.minimum(xp.maximum((tip_factor * radius_m - x + 0.5 * dx) / dx, 0.0), 1.0)


def _require(cond, message):
    """Raise ValueError(message) unless every cond holds; ``message`` may be a callable returning the
    text, so that a batch's arrays are formatted only on failure (formatting them on every call
    took 6 % of the robust optimisation's time)."""
    if not np.all(cond):
        raise ValueError(message() if callable(message) else message)


def check_tip_loss(tip_loss, inflow_model) -> bool:
    """Prandtl's tip loss acts on the momentum balance, so it needs an inflow model whose v_h
    follows the BET thrust (:data:`autorotation.physics.inflow.THRUST_CONSISTENT_MODELS`)."""
    if tip_loss and inflow_model not in inflow.THRUST_CONSISTENT_MODELS:
        raise ValueError(f"tip_loss needs a thrust-consistent inflow model "
                         f"({', '.join(map(repr, inflow.THRUST_CONSISTENT_MODELS))}), got {inflow_model!r}")
    return bool(tip_loss)


def check_theta(theta_rad, name="theta"):
    """Collective pitch must be finite and |theta| <= 30 deg."""
    th = np.asarray(theta_rad, dtype=float)
    _require(np.isfinite(th), lambda: f"{name} must be finite, got {theta_rad!r}")
    _require(np.abs(th) <= THETA_LIMIT_RAD + 1e-12,
             lambda: f"{name} must lie in [-30, 30] deg, got {np.degrees(th)} deg")
    return th


@dataclass(frozen=True)
class RotorGeometry:
    """Blade geometry of one rotor or of N rotors (arrays of shape (N,)), SI units.

    Parameters: nb (number of blades, integer in [1, MAX_BLADES]), radius_m (R), chord_m (c,
    0 < c < R - r_root: a blade longer than wide), root_cutout_m (r_root, 0 <= r_root < R) and
    n_sections (blade elements per blade, in [1, MAX_SECTIONS]).
    """

    nb: np.ndarray
    radius_m: np.ndarray
    chord_m: np.ndarray
    root_cutout_m: np.ndarray
    n_sections: int

    @classmethod
    def create(cls, nb, radius_m, chord_m, root_cutout_m=0.1, n_sections=20):
        nb_a = np.asarray(nb, dtype=float)
        R = np.asarray(radius_m, dtype=float)
        c = np.asarray(chord_m, dtype=float)
        r0 = np.asarray(root_cutout_m, dtype=float)
        for name, val in (("nb", nb_a), ("radius_m", R), ("chord_m", c), ("root_cutout_m", r0)):
            _require(np.isfinite(val), lambda: f"{name} must be finite, got {val}")
        _require((nb_a >= 1) & (nb_a <= MAX_BLADES) & (nb_a == np.round(nb_a)),
                 lambda: f"nb must be an integer in [1, {MAX_BLADES}], got {nb}")
        _require(R > 0, lambda: f"radius_m must be > 0 m, got {radius_m}")
        _require(c > 0, lambda: f"chord_m must be > 0 m, got {chord_m}")
        _require((r0 >= 0) & (r0 < R),
                 lambda: f"root_cutout_m must lie in [0, R), got {root_cutout_m} (R={radius_m})")
        # blade-element theory cuts the blade into spanwise strips: a blade wider than it is long
        # (chord >= span R - r_root) is outside the model, whatever number it returns
        _require(c < R - r0, lambda: f"chord_m must be shorter than the blade span R - r_root (got c={chord_m}, "
                                     f"R={radius_m}, r_root {root_cutout_m} m)")
        if isinstance(n_sections, bool) or int(n_sections) != n_sections \
                or not 1 <= int(n_sections) <= MAX_SECTIONS:
            raise ValueError(f"n_sections must be an integer in [1, {MAX_SECTIONS}], got {n_sections!r}")
        return cls(nb_a, R, c, r0, int(n_sections))

    def subset(self, idx) -> "RotorGeometry":
        """The rotors ``idx`` of a batch of N."""
        return RotorGeometry(self.nb[idx], self.radius_m[idx], self.chord_m[idx],
                             self.root_cutout_m[idx], self.n_sections)

    # --- derived geometry (cheap; cached by the Rotor that owns it) ------------------------
    @property
    def dx_m(self):
        """Blade element width (R - r_root)/n in m."""
        return (self.radius_m - self.root_cutout_m) / self.n_sections

    @property
    def x_m(self):
        """Section mid-point radii in m, shape (..., n_sections)."""
        j = np.arange(self.n_sections) + 0.5
        return self.root_cutout_m[..., None] + j * self.dx_m[..., None]

    @property
    def disk_area_m2(self):
        return np.pi * self.radius_m ** 2

    @property
    def solidity(self):
        """sigma = N_b c / (pi R), eq. 12."""
        return self.nb * self.chord_m / (np.pi * self.radius_m)

    @property
    def blade_mass_kg(self):
        return body.blade_mass(self.nb, self.radius_m)

    @property
    def recovery_mass_kg(self):
        return body.recovery_mass(self.nb, self.radius_m)

    @property
    def inertia_kg_m2(self):
        return body.rotor_inertia(self.nb, self.radius_m, self.chord_m)


class Rotor:
    """A BET rotor (one design, or N designs with arrays of shape (N,)) with its inflow model.

    ``loads(V_c, omega, theta, rho, mu, weight)`` gives thrust, torque, v_i and U_P; inputs
    broadcast against the design arrays.  ``inflow_model``: ``"paper"`` (v_h from the weight),
    ``"momentum"`` (v_h from the BET thrust) or ``"johnson"`` (Johnson's empirical curve, v_h from
    the BET thrust, either sign of thrust), see :mod:`autorotation.physics.inflow`.

    Options (all off by default, which is the paper's model):
    ``tip_loss``: Prandtl's tip loss in the momentum balance (thrust-consistent models only,
    :func:`autorotation.physics.inflow.tip_loss_area_fraction`); ``induced_power_factor``: kappa of the
    ``johnson`` model (1 = ideal; only that model has it); ``ground_effect``: the
    Cheeseman-Bennett factor on v_i, which needs the rotor's height above the ground
    (``height_m`` of :meth:`loads`; None = out of ground effect); ``blade_tip_loss``: the tip loss
    on the blade, the loads outboard of B R dropped (:func:`blade_tip_weights`; None = off, a
    factor B in [0.5, 1], or ``"wheatley"``, B = 1 - c/(2R)), with every inflow model; it
    combines with ``tip_loss`` (which acts on the momentum balance, not on the blade).
    """

    def __init__(self, geometry: RotorGeometry, inflow_model: str = "paper", polar=None,
                 tip_loss: bool = False, induced_power_factor: float = 1.0,
                 ground_effect: bool = False, blade_tip_loss=None):
        self.geometry = geometry
        self.inflow_model = inflow.check_inflow_model(inflow_model)
        self.tip_loss = check_tip_loss(tip_loss, inflow_model)
        self.induced_power_factor = check_induced_power_factor(induced_power_factor, inflow_model)
        self.ground_effect = bool(ground_effect)
        self.polar = polar if polar is not None else default_polar()
        g = geometry
        # section arrays with a trailing section axis, so per-rotor inputs broadcast as (..., 1)
        self.x = g.x_m
        self.dx = g.dx_m[..., None]
        self.nb = g.nb[..., None]
        self.chord = g.chord_m[..., None]
        self.disk_area = g.disk_area_m2
        self.radius = g.radius_m
        self.inertia = g.inertia_kg_m2
        self._tip_radius = g.radius_m[..., None] if self.tip_loss else None
        self.blade_tip_factor = check_blade_tip_loss(blade_tip_loss, g.chord_m, g.radius_m)
        self.tip_weights = None if self.blade_tip_factor is None else blade_tip_weights(
            self.x, self.dx, g.radius_m[..., None],
            np.asarray(self.blade_tip_factor, dtype=float)[..., None])
        self._polar_fn = lambda a, re: self.polar.coefficients(a, re, check=False)
        self._span = g.radius_m - g.root_cutout_m

    def elements(self, U_P, omega, theta, rho, mu):
        """Per-section dict (see :func:`blade_element_loads`) for per-rotor inputs."""
        e = lambda a: np.asarray(a, dtype=float)[..., None]
        return blade_element_loads(e(U_P), e(omega), e(theta), e(rho), e(mu), self.nb,
                                   self.chord, self.x, self.dx, self._polar_fn,
                                   tip_weight=self.tip_weights)

    def thrust_torque(self, U_P, omega, theta, rho, mu):
        el = self.elements(U_P, omega, theta, rho, mu)
        return el["dT"].sum(axis=-1), el["dQ"].sum(axis=-1)

    def _ground_factor(self, height_m):
        if not self.ground_effect or height_m is None:
            return None
        return inflow.ground_effect_factor(np.asarray(height_m, dtype=float), self.radius)

    def induced_velocity(self, V_c, omega, theta, rho, mu, weight_N, height_m=None):
        """v_i in m/s for the chosen inflow model (``height_m``: rotor height above the ground,
        used by the ground-effect option only)."""
        k_ground = self._ground_factor(height_m)
        if self.inflow_model == "paper":
            scalar = np.ndim(V_c) == 0 and np.ndim(weight_N) == 0 and np.ndim(rho) == 0 \
                and self.radius.ndim == 0
            xp = SCALAR if scalar else NUMPY
            if scalar:
                V_c, weight_N, rho = float(V_c), float(weight_N), float(rho)
            vh = inflow.hover_induced_velocity(weight_N, rho, float(self.disk_area) if scalar
                                               else self.disk_area, xp)
            v_i = inflow.induced_velocity(V_c, vh, xp)
            return v_i if k_ground is None else k_ground * v_i
        V_c = np.asarray(V_c, dtype=float)
        shape = np.broadcast_shapes(V_c.shape, np.shape(omega), np.shape(theta), np.shape(rho),
                                    np.shape(self.radius), np.shape(k_ground if k_ground is not None else 1.0))
        flat = lambda a: np.broadcast_to(np.asarray(a, dtype=float), shape).ravel()
        Vf, wf, thf, rf, mf = (flat(a) for a in (V_c, omega, theta, rho, mu))
        x = np.broadcast_to(self.x, shape + self.x.shape[-1:]).reshape(-1, self.x.shape[-1])
        bshape = shape + (1,)
        dx, nb, ch = (np.broadcast_to(a, bshape).reshape(-1, 1) for a in (self.dx, self.nb, self.chord))
        tip = None if self._tip_radius is None else \
            np.broadcast_to(self._tip_radius, bshape).reshape(-1, 1)
        area = np.broadcast_to(self.disk_area, shape).ravel()
        tw = None if self.tip_weights is None else \
            np.broadcast_to(self.tip_weights, x.shape[:0] + shape + self.x.shape[-1:]).reshape(x.shape)

        def thrust_of_vi(v_i, idx):
            el = blade_element_loads((Vf[idx] - v_i)[:, None], wf[idx, None], thf[idx, None],
                                     rf[idx, None], mf[idx, None], nb[idx], ch[idx], x[idx],
                                     dx[idx], self._polar_fn,
                                     tip_weight=None if tw is None else tw[idx])
            return el["dT"].sum(axis=-1)

        def area_of(v_i, idx):
            """Disk area of the momentum balance: A, or A times Prandtl's mean F (tip loss)."""
            if tip is None:
                return area[idx]
            return area[idx] * inflow.tip_loss_area_fraction(
                (Vf[idx] - v_i)[:, None], wf[idx, None], x[idx], dx[idx], tip[idx], nb[idx])

        vh_w = inflow.hover_induced_velocity(np.broadcast_to(weight_N, shape).ravel(), rf, area)
        kg = None if k_ground is None else flat(k_ground)
        def curve(V, T, idx, v_i):
            return self.inflow_curve(V, T, rf[idx], None, area_of(v_i, idx), None if kg is None else kg[idx])

        needs_curve = self.inflow_model in inflow.SIGNED_CURVE_MODELS or kg is not None or tip is not None
        vi = inflow.solve_momentum_inflow(Vf, thrust_of_vi, rf, area, vh_w, curve=curve if needs_curve else None)
        return vi.reshape(shape)

    def inflow_curve(self, V_c, thrust_N, rho, weight_N, area_m2, k_ground=None):
        """The model's quasi-steady v_i (m/s) at a given thrust T (N): ``paper`` from the weight,
        ``momentum`` from T (v_h = 0 for T <= 0), ``johnson`` from T of either sign; ``area_m2``
        the momentum-balance area (A, or A times the tip-loss fraction), ``k_ground`` the
        ground-effect factor (None: 1).  The thrust-consistent v_i is its fixed point."""
        load = weight_N if self.inflow_model == "paper" else thrust_N
        return inflow.inflow_curve(self.inflow_model, V_c, load, rho, area_m2,
                                   kappa=self.induced_power_factor, k_ground=k_ground)

    def momentum_area(self, U_P, omega):
        """Disk area of the momentum balance (m^2): A, or A times Prandtl's area-weighted F."""
        if self._tip_radius is None:
            return self.disk_area
        e = lambda a: np.asarray(a, dtype=float)[..., None]
        return self.disk_area * inflow.tip_loss_area_fraction(e(U_P), e(omega), self.x, self.dx,
                                                              self._tip_radius, self.nb)

    def dynamic_inflow_rate(self, V_c, v_i, omega, theta, rho, mu, weight_N, height_m=None):
        """(T N, Q N m, d v_i/dt m/s^2) with v_i a state (one-state dynamic inflow,
        :func:`autorotation.physics.inflow.dynamic_inflow_rate`): the loads at U_P = V_c - v_i and
        the lag of v_i towards the model's quasi-steady value at that thrust."""
        U_P = np.asarray(V_c, dtype=float) - v_i
        T, Q = self.thrust_torque(U_P, omega, theta, rho, mu)
        v_qs = self.inflow_curve(V_c, T, rho, weight_N, self.momentum_area(U_P, omega),
                                 self._ground_factor(height_m))
        return T, Q, inflow.dynamic_inflow_rate_at_thrust(v_i, v_qs, T, rho, self.disk_area,
                                                          self.radius)

    def loads(self, V_c, omega, theta, rho, mu, weight_N, height_m=None):
        """(T N, Q N m, v_i m/s, U_P m/s) at descent speed V_c, rotor speed omega, pitch theta."""
        v_i = self.induced_velocity(V_c, omega, theta, rho, mu, weight_N, height_m)
        U_P = np.asarray(V_c, dtype=float) - v_i
        T, Q = self.thrust_torque(U_P, omega, theta, rho, mu)
        return T, Q, v_i, U_P

    def performance(self, V_c, omega, theta, rho, mu, weight_N, height_m=None, v_i=None):
        """All rotor outputs as a dict: T, Q, v_i, U_P, CdR, lambda_axial, stalled_fraction,
        domega_dt, plus the per-section distributions under ``sections``.  ``v_i``: given (a
        dynamic-inflow state) instead of the model's quasi-steady value."""
        if v_i is None:
            v_i = self.induced_velocity(V_c, omega, theta, rho, mu, weight_N, height_m)
        U_P = np.asarray(V_c, dtype=float) - v_i
        el = self.elements(U_P, omega, theta, rho, mu)
        T, Q = el["dT"].sum(axis=-1), el["dQ"].sum(axis=-1)
        stall = stalled_span(el["alpha"], self.polar.stall_angle_rad(el["Re"]), self.dx)
        stalled_fraction = stall.sum(axis=-1) / self._span
        return dict(
            thrust=T, torque=Q, v_i=v_i, U_P=U_P,
            CdR=drag_coefficient(T, rho, U_P, self.disk_area),
            lambda_axial=advance_ratio(U_P, omega, self.radius),
            stalled_fraction=stalled_fraction,
            domega_dt=Q / self.inertia,
            sections=el,
        )


def check_induced_power_factor(kappa, inflow_model="johnson"):
    """kappa must be finite, in [1, 2]; other than 1 only with the ``johnson`` model (the only
    one that has the factor)."""
    k = float(kappa)
    if not (np.isfinite(k) and 1.0 <= k <= 2.0):
        raise ValueError(f"induced_power_factor must lie in [1, 2], got {kappa!r}")
    if k != 1.0 and inflow_model != "johnson":
        raise ValueError(f"induced_power_factor applies to the 'johnson' inflow only (got "
                         f"{kappa!r} with {inflow_model!r})")
    return k


def drag_coefficient(thrust_N, rho, U_P, disk_area_m2, xp=NUMPY):
    """Rotor drag coefficient CdR = T / (1/2 rho U_P^2 A) (eq. 21); U_P^2 floored at 1e-6 m^2/s^2
    so that U_P -> 0 (vortex ring state) gives a large finite number, not inf."""
    return thrust_N / (0.5 * rho * xp.maximum(asarray(U_P) ** 2, 1e-6) * disk_area_m2)


def advance_ratio(U_P, omega, radius_m, xp=NUMPY):
    """Axial advance ratio lambda = U_P / (omega R) (eq. 22); omega R floored at 1e-6 m/s so that
    a rotor at rest (just deployed) gives a large finite number, not inf."""
    return asarray(U_P) / xp.maximum(asarray(omega) * radius_m, 1e-6)


def stalled_span(alpha, stall_angle, dx, xp=NUMPY):
    """Span (m) of the blade elements past the stall: |alpha| > alpha_crit(Re) (paper section 2.2),
    per section; summed over the sections and divided by R - r_root it is the stalled fraction."""
    return xp.where(xp.abs(alpha) > stall_angle, 1.0, 0.0) * dx
