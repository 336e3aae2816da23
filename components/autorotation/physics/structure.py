"""A blade mass with the chord in it: the rotor's structural mass model and its structural checks.

The thesis mass model (:mod:`autorotation.physics.body`, m_rot = N_b 0.4 R^2.6) has no chord term, so
a wider blade costs nothing.  Here the blade mass follows from its section (``Scenario(mass_model=
"structural")``; the thesis model stays the default, for the paper's reproduction).

Section (NACA 4-digit symmetric, thickness ratio t/c; thickness distribution of Abbott & von
Doenhoff, *Theory of Wing Sections*, Dover 1959, sec. 6.4, eq. 6.2:
y_t/c = (t/c)/0.2 (0.29690 sqrt(x) - 0.12600 x - 0.35160 x^2 + 0.28430 x^3 - 0.10150 x^4), x = x/c),
two kinds (:class:`BladeStructure` ``section``):

* ``"skin_core"`` (default): a laminate skin of constant thickness t_s over the section's contour
  (perimeter P = k_P c) with a foam core filling the rest; the skin carries every load (the core
  only stabilises it).  Mass per unit span
      m' = rho_core k_A (t/c) c^2 + (rho_skin - rho_core) k_P c t_s            (kg/m)
  load-bearing area A_s = k_P c t_s, flap second moment I_s = t_s * contour integral of y^2 ds
  (thin wall, = k_J t_s c^3).
* ``"solid"``: the whole section of the laminate: m' = rho_skin k_A (t/c) c^2 (the formula above with
  t_s = 0 and rho_core = rho_skin), A_s = k_A (t/c) c^2, I_s = k_I (t/c)^3 c^4.

k_A = A / (t c) (0.6851 for the 4-digit family), k_P = P / c, k_I = I / (c t^3) and k_J are integrals of
eq. 6.2 (:func:`section_constants`, Gauss-Legendre in u = sqrt(x), which removes the nose's square
root); the section modulus is Z = I_s / (t/2) (extreme fibre at the maximum thickness).

Blade (uniform section from the root cut-out r0 to the tip R), hub and deployment mechanism:
    m_blades = N_b m' (R - r0)
    m_mech   = 2.75 R^1.8     (the thesis' control mass, :func:`autorotation.physics.body.control_mass`,
                               kept for the hub and the deployment mechanism: we have no better
                               published figure for this small folding hub; it is chord-free)
    I_rotor  = N_b m' (R^3 - r0^3) / 3 + m_mech r0^2 / 2
(blades as rods from r0 to R, i.e. the integral of m' r^2 dr; the chordwise extent adds m' c^2/12 per
unit span, < 0.1 % at c/R < 0.1, neglected; the whole mechanism counted as a disk of radius r0 that
rotates is an upper bound on the hub's share, < 1 % of the blades').

Checks (:func:`structural_margins`, issue 29): every check of :mod:`autorotation.physics.blade_checks`
(strength of the UD face in compression and tension, face and skin wrinkling, shear, chordwise CG,
balance slug, tip deflection, first flap and torsion frequencies), each a margin >= 0 with its load
case (deployment at rest with Hoerner's finite-aspect-ratio C_N, uniform load, inertia relief and the
dynamic factor 2 of a step load; autorotation at the maximum rotor speed), at design allowables
(:mod:`autorotation.physics.blade_materials`: mean x 0.8 basis x 0.8 hot-wet, ultimate factor 1.5).
The default section (issue 29) is ``"d_spar"``: a carbon (AS4/3501-6) UD D-spar 4 mm thick wrapped
round the nose to a +-45 deg E-glass web at 0.30 c, a 0.5 mm +-45 deg E-glass skin, ROHACELL 71 WF
foam and a tungsten balance slug that puts the chordwise CG at 0.25 c
(:mod:`autorotation.physics.blade_section`), the layout that passes the checks; its
m' = a2 c^2 + a1 c enters the formula below through equivalent values
(:meth:`BladeStructure.mass_parameters`).  Issue 18's section, a 1 mm unidirectional E-glass skin on
ROHACELL 51 WF (``"skin_core"``, :data:`SKIN_CORE_ISSUE_18`), stays selectable: it fails face
wrinkling, the CG and the tip deflection.  Until issue 29 the checks were the root centrifugal stress
and the root flap bending at the deployment peak with the centre of pressure at 0.75 of the span
against the mean 620 MPa / 1.5; the sources and results are in docs/structure.md.

Materials (:mod:`autorotation.physics.blade_materials`): Daniel & Ishai, *Engineering Mechanics of
Composite Materials*, 2nd ed., OUP 2006, table A.4 (E-glass/epoxy UD 1970 kg/m^3, V_f = 0.55;
AS4/3501-6 1600 kg/m^3), ROHACELL WF foams (Evonik product information).  The skin_core section's
skin thickness t_s = 1.0 mm: a design choice (four 0.25 mm plies), not a material property.

Every expression here is written against plain arithmetic or the array namespace ``xp``, so numpy,
casadi (:mod:`autorotation.native.expressions`) and the generated C evaluate the same formula.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from . import body
from .blade_materials import CS27_ULTIMATE_FACTOR, E_GLASS_EPOXY, FOAMS
from .blade_section import NACA_THICKNESS

SECTIONS = ("skin_core", "solid", "d_spar")
MASS_MODELS = ("thesis", "structural")
G0 = 9.80665  # m/s^2, the load factor's reference (standard gravity)

# NACA 4-digit thickness coefficients (Abbott & von Doenhoff 1959, eq. 6.2; open trailing edge)
E_GLASS_EPOXY_DENSITY_KG_M3 = E_GLASS_EPOXY.density_kg_m3       # Daniel & Ishai 2006, table A.4
ROHACELL_51_DENSITY_KG_M3 = FOAMS["51WF"].density_kg_m3          # Evonik ROHACELL 51 WF


def naca_half_thickness(x, thickness_ratio):
    """Half thickness y_t / c of a NACA 4-digit symmetric section at x = x/c (Abbott & von
    Doenhoff eq. 6.2)."""
    a0, a1, a2, a3, a4 = NACA_THICKNESS
    return thickness_ratio / 0.2 * (a0 * np.sqrt(x) + x * (a1 + x * (a2 + x * (a3 + x * a4))))


@functools.lru_cache(maxsize=64)
def section_constants(thickness_ratio: float, n: int = 200) -> dict:
    """Shape constants of the NACA 00xx section (unit chord), from eq. 6.2 by Gauss-Legendre
    quadrature in u = sqrt(x) (x = u^2, dx = 2u du):

    k_A = A / (t c); k_P = P / c (perimeter); k_I = I / (c t^3) (solid, about the chord line);
    k_J = contour integral of y^2 ds / c^3 (thin skin: I_s = k_J t_s c^3)."""
    tc = float(thickness_ratio)
    u, w = np.polynomial.legendre.leggauss(n)
    u, w = 0.5 * (u + 1.0), 0.5 * w
    a0, a1, a2, a3, a4 = NACA_THICKNESS
    y = tc / 0.2 * (a0 * u + u * u * (a1 + u * u * (a2 + u * u * (a3 + u * u * a4))))
    dy_du = tc / 0.2 * (a0 + 2 * u * (a1 + u * u * (2 * a2 + u * u * (3 * a3 + u * u * 4 * a4))))
    dx_du = 2.0 * u
    ds_du = np.sqrt(dx_du ** 2 + dy_du ** 2)
    area = 2.0 * np.sum(w * y * dx_du)
    inertia = 2.0 * np.sum(w * y ** 3 / 3.0 * dx_du)
    return dict(k_A=area / tc, k_P=2.0 * np.sum(w * ds_du), k_I=inertia / tc ** 3,
                k_J=2.0 * np.sum(w * y * y * ds_du))


@dataclass(frozen=True)
class BladeStructure:
    """Blade material, section and design rules of the structural mass model (module docstring;
    the section: :mod:`autorotation.physics.blade_section`, the checks:
    :mod:`autorotation.physics.blade_checks`, the materials: :mod:`autorotation.physics.blade_materials`).

    section: ``"d_spar"`` (the buildable layout of issue 29, the default), ``"skin_core"`` (issue
    18's UD skin on foam: :data:`SKIN_CORE_ISSUE_18`) or ``"solid"``; thickness_ratio: t/c of the NACA 00xx section.
    skin_core / solid: material_density_kg_m3 (the UD laminate's), core_density_kg_m3, skin_thickness_m.
    d_spar: spar_thickness_m (UD D-spar t_sp), spar_web_fraction (x_w / c), web_thickness_m,
    pm45_skin_thickness_m, cg_target_fraction (where the balance slug puts the CG).
    Materials: skin_lamina (the UD skin of skin_core, the +-45 fabric's lamina of d_spar),
    spar_lamina, core_foam (:data:`~autorotation.physics.blade_materials.FOAMS`; the d_spar's core
    mass is its foam's density, the skin_core's is core_density_kg_m3, which is core_foam's (None:
    taken from it; another value is refused).  Design rules: factor_of_safety (ultimate factor), basis_factor and
    environment_factor (the allowables' knock-downs), dynamic_amplification (deployment step load),
    cg_limit_fraction, tip_deflection_limit (fraction of the span), frequency_separation.
    """

    section: str = "d_spar"
    thickness_ratio: float = 0.12
    material_density_kg_m3: float = E_GLASS_EPOXY_DENSITY_KG_M3
    core_density_kg_m3: float | None = None
    skin_thickness_m: float = 1.0e-3
    factor_of_safety: float = CS27_ULTIMATE_FACTOR
    skin_lamina: str = "e_glass"
    spar_lamina: str = "carbon"
    core_foam: str = "71WF"
    spar_thickness_m: float = 4.0e-3
    spar_web_fraction: float = 0.30
    web_thickness_m: float = 1.0e-3
    pm45_skin_thickness_m: float = 0.5e-3
    cg_target_fraction: float = 0.25
    basis_factor: float = 0.80
    environment_factor: float = 0.80
    dynamic_amplification: float = 2.0
    cg_limit_fraction: float = 0.30
    tip_deflection_limit: float = 0.10
    frequency_separation: float = 0.10

    def __post_init__(self):
        from . import blade_materials as mat
        if self.section not in SECTIONS:
            raise ValueError(f"section must be one of {SECTIONS}, got {self.section!r}")
        for name, options in (("skin_lamina", mat.LAMINAE), ("spar_lamina", mat.LAMINAE),
                              ("core_foam", mat.FOAMS)):
            if getattr(self, name) not in options:
                raise ValueError(f"BladeStructure {name} must be one of {tuple(options)}, got {getattr(self, name)!r}")
        if self.core_density_kg_m3 is None:  # the core foam's own density
            object.__setattr__(self, "core_density_kg_m3", mat.FOAMS[self.core_foam].density_kg_m3)
        checks = (("thickness_ratio", 0.01, 0.40), ("material_density_kg_m3", 1.0, 25000.0),
                  ("core_density_kg_m3", 0.0, 25000.0),
                  ("skin_thickness_m", 1e-5, 0.05), ("factor_of_safety", 1.0, 10.0),
                  ("spar_thickness_m", 1e-5, 0.05), ("spar_web_fraction", 0.12, 0.60),
                  ("web_thickness_m", 1e-5, 0.05), ("pm45_skin_thickness_m", 1e-5, 0.05),
                  ("cg_target_fraction", 0.12, 0.50), ("basis_factor", 0.1, 1.0),
                  ("environment_factor", 0.1, 1.0), ("dynamic_amplification", 1.0, 3.0),
                  ("cg_limit_fraction", 0.05, 1.0), ("tip_deflection_limit", 1e-3, 1.0),
                  ("frequency_separation", 0.0, 0.5))
        for name, lo, hi in checks:
            val = getattr(self, name)
            if isinstance(val, bool) or not isinstance(val, (int, float, np.floating, np.integer)) \
                    or not (np.isfinite(val) and lo <= val <= hi):
                raise ValueError(f"BladeStructure {name} must be a number in [{lo:g}, {hi:g}], got {val!r}")
        if self.section == "skin_core" and self.core_density_kg_m3 != mat.FOAMS[self.core_foam].density_kg_m3:
            raise ValueError(f"BladeStructure core_density_kg_m3 must be core_foam {self.core_foam!r}'s density "
                             f"{mat.FOAMS[self.core_foam].density_kg_m3:g} kg/m^3 (the wrinkling check uses that "
                             f"foam's moduli), got {self.core_density_kg_m3!r}")
        if self.section == "skin_core" and self.core_density_kg_m3 > self.material_density_kg_m3:
            raise ValueError(f"BladeStructure core_density_kg_m3 must be <= material_density_kg_m3 "
                             f"(a core lighter than its skin), got {self.core_density_kg_m3!r}")

    @property
    def constants(self) -> dict:
        return section_constants(float(self.thickness_ratio))

    def mass_parameters(self) -> tuple:
        """(rho_core, rho_skin, t/c, t_s, k_A, k_P): the inputs of :func:`mass_per_length` (and of the
        generated ``arx_structure``); a solid section is the skin-less case rho_core = rho_skin.
        The d_spar section's m' = a2 c^2 + a1 c (:func:`autorotation.physics.blade_section.
        mass_coefficients`, walls, core and balance slug) is passed in the same form, as equivalent
        values: rho_core = a2 / (k_A t/c), t_s = the +-45 skin's thickness, rho_skin = rho_core +
        a1 / (k_P t_s), so the compiled paths evaluate the same mass without a new parameter."""
        k = self.constants
        rho = float(self.material_density_kg_m3)
        if self.section == "solid":
            return rho, rho, float(self.thickness_ratio), 0.0, k["k_A"], k["k_P"]
        if self.section == "d_spar":
            from .blade_section import mass_coefficients
            mc = mass_coefficients(self)
            tc, ts = float(self.thickness_ratio), float(self.pm45_skin_thickness_m)
            rc = mc["a2"] / (k["k_A"] * tc)
            return rc, rc + mc["a1"] / (k["k_P"] * ts), tc, ts, k["k_A"], k["k_P"]
        return (float(self.core_density_kg_m3), rho, float(self.thickness_ratio),
                float(self.skin_thickness_m), k["k_A"], k["k_P"])


# the default: the lightest D-spar of the chord/spar scan (docs/structure.md), carbon 4 mm on ROHACELL 71 WF
D_SPAR_CARBON = BladeStructure()
# issue 18's section: a 1 mm UD E-glass skin on ROHACELL 51 WF (52 kg/m^3), no web, no balance mass
SKIN_CORE_ISSUE_18 = BladeStructure(section="skin_core", core_foam="51WF", spar_lamina="e_glass")
# the command line's --blade-section
BLADE_SECTIONS = {"d_spar": D_SPAR_CARBON, "skin_core": SKIN_CORE_ISSUE_18}


def mass_per_length(chord_m, rho_core, rho_skin, thickness_ratio, skin_thickness_m, k_A, k_P):
    """Blade mass per unit span m' (kg/m) = rho_core k_A (t/c) c^2 + (rho_skin - rho_core) k_P c t_s
    (module docstring; the solid section: rho_core = rho_skin)."""
    c = chord_m
    return rho_core * k_A * thickness_ratio * c * c + (rho_skin - rho_core) * k_P * c * skin_thickness_m


def rotor_mass_properties(nb, radius_m, chord_m, root_cutout_m, rho_core, rho_skin, thickness_ratio,
                          skin_thickness_m, k_A, k_P):
    """(m_blades kg, m_mech kg, m_recovery kg, I_rotor kg m^2) of the structural model (module
    docstring): N_b m' (R - r0), 2.75 R^1.8, their sum, N_b m' (R^3 - r0^3)/3 + m_mech r0^2/2."""
    R, r0 = radius_m, root_cutout_m
    m1 = mass_per_length(chord_m, rho_core, rho_skin, thickness_ratio, skin_thickness_m, k_A, k_P)
    m_blades = nb * m1 * (R - r0)
    m_mech = body.control_mass(R)
    inertia = nb * m1 * (R * R * R - r0 * r0 * r0) / 3.0 + m_mech * r0 * r0 / 2.0
    return m_blades, m_mech, m_blades + m_mech, inertia


def mass_properties(structure: BladeStructure, nb, radius_m, chord_m, root_cutout_m) -> dict:
    """The structural model's mass breakdown for (arrays of) designs, numpy: blade_mass_kg (all
    blades), mechanism_mass_kg, recovery_mass_kg, inertia_kg_m2, mass_per_length_kg_m."""
    p = structure.mass_parameters()
    a = [np.asarray(v, dtype=float) for v in (nb, radius_m, chord_m, root_cutout_m)]
    mb, mm, mr, inertia = rotor_mass_properties(*a, *p)
    return dict(blade_mass_kg=mb, mechanism_mass_kg=mm, recovery_mass_kg=mr, inertia_kg_m2=inertia,
                mass_per_length_kg_m=mass_per_length(a[2], *p))


def mass_breakdown(mass_model: str, structure: BladeStructure, nb, radius_m, chord_m, root_cutout_m) -> dict:
    """blade_mass_kg, mechanism_mass_kg, recovery_mass_kg, inertia_kg_m2 of (arrays of) designs under
    ``mass_model``: "thesis" (:mod:`autorotation.physics.body`, chord-free) or "structural" (this
    module, ``structure``).  ValueError naming ``radius_m`` where a mass or the inertia is not
    finite (the thesis fit grows as R^2.6, its inertia as R^4.6: they overflow a float64 from
    R ~ 1e67 m), instead of the NaN rates that would follow."""
    check_mass_model(mass_model, structure)
    R = np.asarray(radius_m, dtype=float)   # numpy floats: an overflow gives inf, checked below
    with np.errstate(over="ignore", invalid="ignore"):
        if mass_model == "structural":
            out = mass_properties(structure, nb, R, chord_m, root_cutout_m)
            out.pop("mass_per_length_kg_m")
            return _finite_masses(out, mass_model, R)
        shape = np.broadcast_shapes(*(np.shape(v) for v in (nb, R, chord_m, root_cutout_m)))
        out = dict(blade_mass_kg=body.blade_mass(nb, R), mechanism_mass_kg=body.control_mass(R),
                   recovery_mass_kg=body.recovery_mass(nb, R), inertia_kg_m2=body.rotor_inertia(nb, R, chord_m))
    return _finite_masses({k: np.broadcast_to(v, shape) if shape else v for k, v in out.items()}, mass_model, R)


def _finite_masses(out: dict, mass_model: str, radius_m) -> dict:
    """``out`` (kg, kg m^2) if every mass and the inertia are finite, else ValueError naming the
    largest ``radius_m`` (m) and the first non-finite field."""
    for name, value in out.items():
        if not np.all(np.isfinite(value)):
            raise ValueError(f"radius_m must give a finite rotor mass, got {np.max(radius_m):g} m: the "
                             f"{mass_model!r} mass model's {name} is {np.max(value):g} there (the command "
                             "line and the studies take radius_m <= 10 m, check_design_envelope)")
    return out


def summary_fields(mass_model: str, structure: BladeStructure, design, blade_mass_kg, total_mass_kg,
                   omega_max_rad_s, max_decel_m_s2) -> dict:
    """The descent summary's mass fields: mass_model, blade_mass_kg (all blades, from the path that
    ran the descent), mechanism_mass_kg (2.75 R^1.8 in both models) and, for the structural model,
    ``structure_checks`` (every check's name, margin, load case; :mod:`autorotation.physics.blade_checks`)
    at the descent's maximum rotor speed and deceleration peak, the binding check, the root stresses
    (MPa) and margins of the face in tension and compression, and ``structurally_feasible`` (every
    check >= 0)."""
    mb = float(blade_mass_kg)
    out = dict(mass_model=mass_model, blade_mass_kg=mb,
               mechanism_mass_kg=float(body.control_mass(float(design.radius_m))))
    if mass_model == "structural":
        from .blade_checks import summary_checks
        m = structural_margins(structure, design.nb, design.radius_m, design.chord_m, design.root_cutout_m,
                               omega_max_rad_s, max_decel_m_s2, total_mass_kg)
        out.update(blade_section=structure.section,
                   sigma_cf_MPa=float(m["sigma_cf_Pa"]) / 1e6, sigma_flap_MPa=float(m["sigma_flap_Pa"]) / 1e6,
                   margin_cf=float(m["margin_cf"]), margin_flap=float(m["margin_flap"]),
                   structure_checks=summary_checks(m["checks"]), structure_binding_check=str(m["binding"]),
                   structurally_feasible=bool(m["feasible"]))
    return out


def structural_margins(structure: BladeStructure, nb, radius_m, chord_m, root_cutout_m,
                       omega_max_rad_s, max_decel_m_s2, total_mass_kg) -> dict:
    """Every structural check of (arrays of) designs (:func:`autorotation.physics.blade_checks.
    structure_checks`), numpy, vectorised: omega_max_rad_s the rotor speed of the autorotation load
    case and the frequency checks, max_decel_m_s2 the peak a_v of the deployment, total_mass_kg the
    descending mass.  Returns ``checks`` (the full result), sigma_cf_Pa (the face's centrifugal
    stress), sigma_flap_Pa (the face's compression under the deployment limit load), margin_cf (the
    root_tension check), margin_flap (face_compression), ``binding`` (the smallest margin's name) and
    feasible (every check >= 0).  The GA and the robust objectives take their feasibility from here
    (:func:`autorotation.optimisation.population.batch_feasible`).

    simulate_batch reports omega_touchdown_rad_s, not the descent's maximum (simulate_descent's summary
    uses the table's maximum): a GA passing it takes the touchdown value as the rotor speed."""
    from .blade_checks import structure_checks
    w, a, m = (np.asarray(v, dtype=float) for v in (omega_max_rad_s, max_decel_m_s2, total_mass_kg))
    if np.any(~np.isfinite(w)) or np.any(w < 0):
        raise ValueError(f"omega_max_rad_s must be finite and >= 0, got {omega_max_rad_s!r}")
    if np.any(~np.isfinite(a)) or np.any(~np.isfinite(m)) or np.any(m <= 0):
        raise ValueError(f"max_decel_m_s2 and total_mass_kg must be finite (mass > 0), got "
                         f"{max_decel_m_s2!r}, {total_mass_kg!r}")
    r = structure_checks(structure, nb, radius_m, chord_m, root_cutout_m, w, a, m)
    return dict(checks=r, sigma_cf_Pa=r["stresses"]["centrifugal_Pa"],
                sigma_flap_Pa=r["stresses"]["face_compression_Pa"], margin_cf=r["margins"]["root_tension"],
                margin_flap=r["margins"]["face_compression"], binding=r["binding"], feasible=r["feasible"])


def check_mass_model(mass_model, structure=None):
    """mass_model must be one of MASS_MODELS and structure a BladeStructure."""
    if mass_model not in MASS_MODELS:
        raise ValueError(f"mass_model must be one of {MASS_MODELS}, got {mass_model!r}")
    if structure is not None and not isinstance(structure, BladeStructure):
        raise ValueError(f"structure must be a BladeStructure, got {type(structure).__name__}")
    return mass_model
