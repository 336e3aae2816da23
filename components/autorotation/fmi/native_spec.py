"""The interface of the native FMUs (atmosphere, rotor, body, descent): one table per FMU, the single source of
their modelDescription.xml (FMI 2.0 and 3.0) and of the C variable table ``fmu_model.h``
(build_tools/build_fmus.py writes both from here).

Names, value references, causalities, variabilities, units, descriptions and start values are those
of the former pythonfmu slaves of ``fmi/slaves/`` (users' scripts and descent.ssp depend on them;
recorded in tests/data/released_fmu_interface.json and released_descent_interface.json); added
variables get new value references.  Outputs whose initial value follows from parameters or inputs
are ``initial="calculated"`` (FMI forbids a start value on them; ``value0`` is only the C table's fill
before the first evaluation, equal to the old start value), listed in InitialUnknowns; ``deps``
names the inputs an output depends on directly (``()``: none, e.g. the states h, v, omega, so the
rotor-body loop is not algebraic).
"""
from __future__ import annotations

import math

from ..physics.atmosphere import get_atmosphere
from ..physics.body import STAGE_DIAMETER_M, STAGE_LENGTH_M, STAGE_MASS_KG, recovery_mass
from ..physics.rotor import RotorGeometry
from ..physics.structure import BladeStructure
from .fmu_variables import Var, input_variable as _i, output_variable as _o, parameter as _p
from .body6_spec import HUB_AIR_DEPS, SIX_DOF_LOAD_DEPS, body6_variables
from .rotor_flap_spec import flap_constants, flap_variables

MODEL_IDENTIFIERS = {"atmosphere": "AutorotationAtmosphere", "rotor": "AutorotationRotor",
                     "body": "AutorotationBody", "descent": "DescentCosim"}
DESCRIPTIONS = {
    "atmosphere": "Atmosphere of the autorotation core (autorotation.physics.atmosphere): density, temperature, "
                  "pressure, viscosity, gravity and speed of sound at height h",
    "rotor": "BET rotor of the autorotation core (autorotation.physics.rotor) with its spin dynamics "
             "d omega/dt = Q / I_rotor integrated over each communication step",
    "body": "Rocket stage of the autorotation core (autorotation.physics.body) in vertical flight: "
            "h, v integrated under rotor thrust, stage drag and gravity, touchdown held; with dof = 6 the "
            "rigid stage and rotor in six degrees of freedom (autorotation.physics.six_dof_body)",
    "descent": "Autorotative descent of a sounding-rocket stage, axial or in a horizontal wind, in C without "
               "Python: the compiled descent of the autorotation core (ar_descent.c: Dormand-Prince 5(4) / "
               "ROS34PW2 over the generated model, deployment, flare and touchdown located exactly) run at "
               "initialisation, its dense output sampled at each communication point",
}
DEFAULT_EXPERIMENTS = {"atmosphere": (0.0, 1.0, 0.1), "rotor": (0.0, 10.0, 0.05), "body": (0.0, 40.0, 0.1),
                       "descent": (0.0, 400.0, 0.1)}
TABLES = {"atmosphere": ("atmosphere_thesis.bin", "atmosphere_isa.bin"),
          "rotor": ("polar.bin", "polar_naca0015.bin"), "body": (),
          "descent": ("polar.bin", "atmosphere_thesis.bin", "atmosphere_isa.bin")}


def header_constants(component: str) -> dict:
    """Constants of the Python core that a model file needs, written into its fmu_model.h as
    ``#define FMU_<NAME> value`` (descent: the scenario's defaults, so the C and the core agree)."""
    if component == "rotor":
        return flap_constants()
    if component != "descent":
        return {}
    from ..native.descent import T_MAX_S
    from ..physics.oblique import DEFAULT_N_PSI

    return {"STAGE_MASS_KG": STAGE_MASS_KG, "STAGE_LENGTH_M": STAGE_LENGTH_M,
            "STAGE_DIAMETER_M": STAGE_DIAMETER_M, "T_MAX_S": T_MAX_S, "N_PSI": DEFAULT_N_PSI}


def _density_inputs(vr: int, use: str) -> list[Var]:
    """drho_dh (value reference vr) and rho_height (vr + 1): the inputs with which a consumer of
    atmosphere.rho corrects it to its own height (issue 30); ``use`` says how."""
    return [_i("drho_dh", vr, 0.0, "density gradient at the height rho was evaluated at (connect "
                                   "atmosphere.drho_dh; 0: rho used as given) [kg/m4]", "kg/m4"),
            _i("rho_height", vr + 1, 0.0, f"the height rho was evaluated at (connect atmosphere.h_evaluated): "
                                          f"{use} [m]", "m")]


def variables(component: str) -> list[Var]:
    """The variables of one native FMU, in value-reference order."""
    air = get_atmosphere("thesis")(3000.0)  # input start values: the scenario's apogee
    rho, mu, g = float(air.rho), float(air.mu), float(air.g)
    m_rec = float(recovery_mass(4, 1.9213))
    if component == "atmosphere":
        deps = ("h",)
        return [
            _p("model", 0, "String", "thesis", "atmosphere model: 'thesis' (table, 0..200 km) or 'isa' (-5..81 km) [1]"),
            _i("h", 1, 3000.0, "height above ground [m]", "m"),
            _o("rho", 2, rho, "air density [kg/m3]", "kg/m3", deps=deps),
            _o("temperature", 3, float(air.temperature), "air temperature [K]", "K", deps=deps),
            _o("pressure", 4, float(air.pressure), "static pressure, ideal gas p = rho R T [Pa]", "Pa", deps=deps),
            _o("mu", 5, mu, "dynamic viscosity, Sutherland's law [Pa.s]", "Pa.s", deps=deps),
            _o("g", 6, g, "gravitational acceleration, universal gravitation [m/s2]", "m/s2", deps=deps),
            _o("speed_of_sound", 7, float(air.speed_of_sound), "speed of sound sqrt(gamma R T) [m/s]", "m/s",
               deps=deps),
            _p("temperature_offset", 8, "Real", 0.0, "off-standard day ISA+dT: the model's temperature + dT at "
                                                    "its own pressure, rho T/(T + dT) (-100..100) [K]", "K"),
            # the horizontal wind (physics/wind.py; issue 20a), still air by default
            _p("wind_profile", 9, "String", "none", "wind profile: 'none' (still air), 'constant', 'power_law' "
                                                    "(w_ref (h/h_ref)^alpha) or 'logarithmic' (w_ref ln(h/z0) / "
                                                    "ln(h_ref/z0)) [1]"),
            _p("wind_speed", 10, "Real", 0.0, "wind speed at the reference height h_ref (0..200) [m/s]", "m/s"),
            _p("wind_direction", 11, "Real", 1.5 * math.pi, "direction the wind blows FROM, clockwise from "
                                                            "north (0..2 pi; 3 pi/2 = 270 deg: a west wind, "
                                                            "towards east) [rad]", "rad"),
            _p("wind_h_ref", 12, "Real", 10.0, "reference (anemometer) height of wind_speed [m]", "m"),
            _p("wind_alpha", 13, "Real", 1.0 / 7.0, "power-law exponent (0..1; 1/7 neutral, open terrain) [1]"),
            _p("wind_z0", 14, "Real", 0.03, "roughness length of the logarithmic profile (< wind_h_ref) [m]", "m"),
            _o("wind_u", 15, 0.0, "wind towards east at h [m/s]", "m/s", deps=deps),
            _o("wind_v", 16, 0.0, "wind towards north at h [m/s]", "m/s", deps=deps),
            _p("wind_profile_index", 17, "Integer", -1, "wind profile as an index: -1 = as the String parameter "
                                                        "wind_profile, 0 = 'none', 1 = 'constant', "
                                                        "2 = 'power_law', 3 = 'logarithmic' [1]"),
            # issue 21: the model as an Integer (SSP tools without String bindings, e.g. OMSimulator;
            # its Python API also reserves the name 'model'); the released String 'model' stays
            _p("atmosphere_model", 30, "Integer", -1, "atmosphere model as an index: -1 = as the String "
                                                      "parameter model, 0 = 'thesis', 1 = 'isa' [1]"),
            # issue 30: for fixed-step external masters (libcosim, ecos, OMSimulator), which hand over
            # the atmosphere of the previous height, the consumers correct rho to their own (docs/fmi.md)
            _o("drho_dh", 31, float(_drho_dh(air_model="thesis", h=3000.0)), "density gradient d rho/dh at h "
                                                                           "(connect rotor.drho_dh, body.drho_dh) "
                                                                           "[kg/m4]", "kg/m4", deps=deps),
            _o("h_evaluated", 32, 3000.0, "the height the outputs are evaluated at, = h (connect "
                                          "rotor.rho_height, body.rho_height) [m]", "m", deps=deps),
        ]
    if component == "rotor":
        geometry = RotorGeometry.create(4, 1.9213, 0.0926, 0.1, 20)
        st = BladeStructure().mass_parameters()
        loads = ("V_c", "rho", "mu", "theta", "weight", "deployed", "landed", "h", "V_h_x", "V_h_y",
                 "drho_dh", "rho_height")  # h: ground effect and the rho correction
        oblique = loads
        flap = loads
        return [
            _p("nb", 0, "Integer", 4, "number of blades N_b [1]"),
            _p("radius", 1, "Real", 1.9213, "blade radius R [m]", "m"),
            _p("chord", 2, "Real", 0.0926, "blade chord c [m]", "m"),
            _p("root_cutout", 3, "Real", 0.1, "root cut-out radius, BET sections start there [m]", "m"),
            _p("n_sections", 4, "Integer", 20, "BET blade elements per blade (1..1000) [1]"),
            _p("inflow", 5, "String", "paper", "inflow model: 'paper' (v_h from the weight), "
                                               "'momentum' (v_h from the BET thrust), 'johnson' "
                                               "(W. Johnson's empirical curve, v_h from the BET thrust "
                                               "of either sign) or 'castles_gray-calibrated' (Castles & "
                                               "Gray's curve fitted to TN-2474, likewise) [1]"),
            _p("omega0", 6, "Real", 0.0, "rotor speed at deployment [rad/s]", "rad/s"),
            _p("t_deploy", 7, "Real", 3.09, "deployment time, the rotor deploys when time >= t_deploy [s]", "s"),
            _p("dt_internal", 8, "Real", 0.05, "largest RK4 substep of the omega integration "
                                               "(at most 10000 substeps per doStep) [s]", "s"),
            _i("V_c", 9, 30.0, "descent airspeed through the rotor, positive down [m/s]", "m/s"),
            _i("rho", 10, rho, "air density [kg/m3]", "kg/m3"),
            _i("mu", 11, mu, "air dynamic viscosity [Pa.s]", "Pa.s"),
            _i("theta", 12, math.radians(-2.8123), "collective pitch, negative in autorotation [rad]", "rad"),
            _i("weight", 13, (STAGE_MASS_KG + m_rec) * g,
               "weight m g of the whole vehicle, used by the paper inflow model [N]", "N"),
            _i("deployed", 14, False, "deploy command: the rotor deploys when true (latched) [1]", "1", "Boolean"),
            _o("omega", 15, 0.0, "rotor speed (state) [rad/s]", "rad/s"),
            _o("rotor_deployed", 16, False, "the rotor is deployed (state, latched) [1]", typ="Boolean"),
            _o("thrust", 17, 0.0, "rotor thrust T, upward (eqs. 8, 10) [N]", "N", deps=loads),
            _o("torque", 18, 0.0, "rotor torque Q, > 0 accelerates the rotor (eqs. 9, 11) [N.m]", "N.m", deps=loads),
            _o("domega_dt", 19, 0.0, "rotor angular acceleration Q / I_rotor (eq. 19) [rad/s2]", "rad/s2",
               deps=loads),
            _o("v_i", 20, 0.0, "induced velocity, momentum theory (eqs. 23-24) [m/s]", "m/s", deps=loads),
            _o("U_P", 21, 30.0, "inflow through the disk V_c - v_i (eq. 1) [m/s]", "m/s", deps=loads),
            _o("CdR", 22, 0.0, "rotor drag coefficient T / (1/2 rho U_P^2 A) (eq. 21) [1]", deps=loads),
            _o("lambda_axial", 23, 0.0, "axial advance ratio U_P / (omega R) (eq. 22) [1]", deps=loads),
            _o("stalled_fraction", 24, 1.0, "fraction of the blade span beyond the stall angle [1]", deps=loads),
            _o("m_recovery", 25, float(geometry.recovery_mass_kg),
               "recovery-system mass N_b 0.4 R^2.6 + 2.75 R^1.8 (mass_model 'thesis'), "
               "or blades + 2.75 R^1.8 ('structural') [kg]", "kg", variability="discrete"),
            _o("I_rotor", 26, float(geometry.inertia_kg_m2), "rotor inertia (c^2 + 4 R^2) m_rot / 12 ('thesis'), "
               "or N_b m' (R^3 - r0^3)/3 + m_mech r0^2/2 ('structural') [kg.m2]",
               "kg.m2", variability="discrete"),
            _i("landed", 27, False, "the stage has landed (connect body.touched_down): while true the rotor is "
                                    "parked, omega held and the loads 0 [1]", "1", "Boolean"),
            # inflow options (docs/inflow.md), all off by default
            _p("tip_loss", 28, "Boolean", False, "Prandtl's tip loss in the momentum balance ('momentum' "
                                                 "and 'johnson' inflow only) [1]"),
            _p("induced_power_factor", 29, "Real", 1.0, "induced-power factor kappa of the 'johnson' "
                                                        "inflow, in [1, 2] [1]"),
            _p("ground_effect", 30, "Boolean", False, "Cheeseman-Bennett ground effect on v_i at the rotor "
                                                      "height h + rotor_height (needs the input h) [1]"),
            _p("rotor_height", 31, "Real", STAGE_LENGTH_M, "rotor disk above the stage's lowest point "
                                                           "(ground effect) [m]", "m"),
            _i("h", 32, 3000.0, "height of the stage above the ground, used by the ground effect and the "
                                "density correction (drho_dh) only (connect body.h) [m]", "m"),
            _p("dynamic_inflow", 33, "Boolean", False, "one-state dynamic inflow: v_i becomes a state (0 at "
                                                       "deployment) lagging the model's quasi-steady value "
                                                       "with tau = 2 R / (3 pi v_h), integrated with omega [1]"),
            # the rotor's mass model (physics/structure.py; 'thesis' by default, the paper's)
            _p("mass_model", 34, "String", "thesis", "rotor mass and inertia (m_recovery, I_rotor): 'thesis' "
                                                     "(N_b 0.4 R^2.6 + 2.75 R^1.8, chord-free) or 'structural' "
                                                     "(blade mass from its section, the structure_* "
                                                     "parameters; the default D-spar's walls, foam and "
                                                     "balance slug as equivalent core and skin densities, "
                                                     "BladeStructure.mass_parameters) [1]"),
            _p("structure_core_density", 35, "Real", st[0], "structural model: core density rho_core "
                                                            "(= the skin's for a solid section) [kg/m3]", "kg/m3"),
            _p("structure_skin_density", 36, "Real", st[1], "structural model: skin (laminate) density "
                                                            "rho_skin [kg/m3]", "kg/m3"),
            _p("structure_thickness_ratio", 37, "Real", st[2], "structural model: section thickness ratio "
                                                               "t/c [1]"),
            _p("structure_skin_thickness", 38, "Real", st[3], "structural model: skin thickness t_s (0 for a "
                                                              "solid section) [m]", "m"),
            _p("structure_k_A", 39, "Real", st[4], "structural model: section area / (t c) of the NACA 00xx "
                                                   "section at t/c (BladeStructure.constants) [1]"),
            _p("structure_k_P", 40, "Real", st[5], "structural model: section perimeter / c at t/c "
                                                   "(BladeStructure.constants) [1]"),
            # the tip loss on the blade (physics/rotor.py blade_tip_weights; issue 19), off by default
            _p("blade_tip_loss", 41, "Real", 1.0, "blade tip-loss factor B in [0.5, 1]: the blade loads "
                                                  "outboard of B R dropped (1: off; Wheatley's "
                                                  "1 - c/(2R) is the usual value) [1]"),
            _p("airfoil", 42, "String", "naca0012", "blade section polar: 'naca0012' (the thesis tables, the "
                                                     "default) or 'naca0015' (NeuralFoil below the stall, the "
                                                     "NACA TN-2474 test rotor's section) [1]"),
            # the rotor in oblique flow (physics/oblique.py, docs/oblique.md): 0 inputs = the axial model
            _i("V_h_x", 50, 0.0, "in-plane velocity of the air relative to the rotor hub, east component "
                                 "(the disk is horizontal; wind minus the hub's horizontal velocity) [m/s]", "m/s"),
            _i("V_h_y", 51, 0.0, "in-plane velocity of the air relative to the rotor hub, north component "
                                 "[m/s]", "m/s"),
            _p("n_psi", 52, "Integer", 12, "azimuth sectors of the oblique-flow blade-element sweep "
                                           "(1..360) [1]"),
            _p("inflow_gradient", 53, "String", "none", "oblique flow: 'none' (uniform induced velocity) or "
                                                        "'drees' (Drees' longitudinal and lateral gradient) [1]"),
            _o("H_x", 54, 0.0, "in-plane hub force, east component: the H-force along the relative air "
                               "motion plus the side force (0 without an in-plane velocity) [N]", "N",
               deps=oblique),
            _o("H_y", 55, 0.0, "in-plane hub force, north component [N]", "N", deps=oblique),
            _o("advance_ratio", 56, 0.0, "edgewise advance ratio mu = |V_h| / (omega R) [1]", deps=oblique),
            _o("rolling_moment", 57, 0.0, "hub rolling moment about the relative air motion, > 0 lifts the "
                                          "advancing side (rotor counter-clockwise seen from above) [N.m]",
               "N.m", deps=oblique),
            _o("hub_moment_x", 58, 0.0, "in-plane hub moment, east component [N.m]", "N.m", deps=oblique),
            _o("hub_moment_y", 59, 0.0, "in-plane hub moment, north component [N.m]", "N.m", deps=oblique),
            # issue 21: Integer twins of the String parameters (SSP tools without String bindings,
            # e.g. OMSimulator); the released Strings stay
            _p("inflow_model", 60, "Integer", -1, "inflow model as an index: -1 = as the String parameter "
                                                  "inflow, 0 = 'paper', 1 = 'momentum', 2 = 'johnson', "
                                                  "3 = 'castles_gray-calibrated' [1]"),
            _p("mass_model_index", 61, "Integer", -1, "mass model as an index: -1 = as the String parameter "
                                                      "mass_model, 0 = 'thesis', 1 = 'structural' [1]"),
            _p("airfoil_index", 62, "Integer", -1, "blade section polar as an index: -1 = as the String "
                                                   "parameter airfoil, 0 = 'naca0012', 1 = 'naca0015' [1]"),
            _p("inflow_gradient_index", 63, "Integer", -1, "oblique-flow inflow gradient as an index: -1 = as the "
                                                           "String parameter inflow_gradient, 0 = 'none', "
                                                           "1 = 'drees' [1]"),
            # issue 30: what a fixed-step external master (libcosim, ecos, OMSimulator), which hands
            # over the outputs of the communication point, needs to give the body the thrust our
            # Gauss-Seidel master gives it (docs/fmi.md, "Fixed-step external masters"); the
            # derivatives are off by default: nothing changes
            _p("output_rates", 64, "Boolean", False, "compute thrust_rate, dthrust_dV_c and dthrust_dh (two or "
                                                     "three more rotor evaluations per output update) [1]"),
            _o("thrust_rate", 65, 0.0, "d thrust/dt along the rotor's state rates (omega; v_i with the dynamic "
                                       "inflow), the inputs held; 0 unless output_rates, stowed or parked "
                                       "(connect body.thrust_rate) [N/s]", "N/s", deps=loads),
            _o("output_time", 66, 0.0, "the time the outputs hold at: the rotor's current time (connect "
                                       "body.thrust_time) [s]", "s"),
            *_density_inputs(67, "the rotor uses rho + drho_dh (h - rho_height), h its input h"),
            _o("dthrust_dV_c", 70, 0.0, "d thrust/d V_c, the other inputs and the state held; 0 unless "
                                        "output_rates, stowed or parked (connect body.dthrust_dV_c) [N.s/m]",
               "N.s/m", deps=loads),
            _o("thrust_V_c", 71, 30.0, "the descent speed the outputs are evaluated at, = V_c (connect "
                                       "body.thrust_V_c) [m/s]", "m/s", deps=("V_c",)),
            _o("dthrust_dh", 72, 0.0, "d thrust/dh through the density (drho_dh), the rest held; 0 unless "
                                      "output_rates, stowed or parked (connect body.dthrust_dh) [N/m]", "N/m",
               deps=loads),
            _o("deployment_time", 74, 0.0, "when the rotor deployed: t_deploy, or the step start at which the "
                                           "input deployed was true (0 before; latched state; connect "
                                           "body.deployment_time) [s]", "s", variability="discrete"),
            _o("thrust_h", 73, 3000.0, "the height the outputs' density is evaluated at, = h (connect "
                                       "body.thrust_h) [m]", "m", deps=("h",)),
            *flap_variables(flap),
        ]
    if component == "body":
        mass = STAGE_MASS_KG + m_rec
        air_in = ("thrust", "rho", "g", "m_recovery") + SIX_DOF_LOAD_DEPS
        return [
            _p("stage_mass", 0, "Real", STAGE_MASS_KG, "stage mass without the recovery system [kg]", "kg"),
            _p("stage_length", 1, "Real", STAGE_LENGTH_M, "stage length (cylinder) [m]", "m"),
            _p("stage_diameter", 2, "Real", STAGE_DIAMETER_M, "stage diameter (cylinder) [m]", "m"),
            _p("h0", 3, "Real", 3000.0, "initial height above ground [m]", "m"),
            _p("v0", 4, "Real", 0.0, "initial descent speed, positive down [m/s]", "m/s"),
            _p("dt_internal", 5, "Real", 0.05, "largest RK4 substep of the (h, v) integration "
                                               "(at most 10000 substeps per doStep) [s]", "s"),
            _i("thrust", 6, 0.0, "rotor thrust, upward [N]", "N"),
            _i("rho", 7, rho, "air density [kg/m3]", "kg/m3"),
            _i("g", 8, g, "gravitational acceleration [m/s2]", "m/s2"),
            _i("m_recovery", 9, m_rec, "recovery-system mass [kg]", "kg"),
            _o("h", 10, 3000.0, "height above ground (state) [m]", "m"),
            _o("v", 11, 0.0, "descent speed, positive down (state; 0 once landed) [m/s]", "m/s"),
            _o("touched_down", 12, False, "the stage has landed (state) [1]", typ="Boolean", initial="exact"),
            _o("touchdown_speed", 13, 0.0, "descent speed at touchdown (0 before) [m/s]", "m/s",
               variability="discrete", initial="exact"),
            _o("touchdown_time", 14, 0.0, "time of touchdown (0 before) [s]", "s", variability="discrete",
               initial="exact"),
            _o("a_v", 15, -g, "vertical acceleration (T + D_stage)/m - g, positive upward (eq. 16) [m/s2]", "m/s2",
               deps=air_in),
            _o("g_load", 16, -g / 9.80665, "a_v / 9.80665 [1]", deps=air_in),
            _o("stage_drag", 17, 0.0, "stage drag 1/2 rho Cd A v|v|, upward when descending (eq. 14) [N]", "N",
               deps=("rho", "wind_u", "wind_v")),
            _o("mass", 18, mass, "total mass (stage_mass + m_recovery) mass_factor [kg]", "kg", deps=("m_recovery",)),
            _o("weight", 19, mass * g, "total weight mass g [N]", "N", deps=("g", "m_recovery")),
            _p("mass_factor", 20, "Real", 1.0, "dispersion of the total mass: mass = (stage_mass + m_recovery) "
                                              "x mass_factor (0.1..10) [1]"),
            # translation east / north (issue 20a): the disk held horizontal, the stage's cross-flow drag
            _p("vx0", 21, "Real", 0.0, "initial velocity towards east [m/s]", "m/s"),
            _p("vy0", 22, "Real", 0.0, "initial velocity towards north [m/s]", "m/s"),
            _i("wind_u", 23, 0.0, "wind towards east at h (connect atmosphere.wind_u) [m/s]", "m/s"),
            _i("wind_v", 24, 0.0, "wind towards north at h (connect atmosphere.wind_v) [m/s]", "m/s"),
            _i("rotor_force_x", 25, 0.0, "in-plane hub force of the rotor towards east (its H-force along the "
                                         "relative wind) [N]", "N"),
            _i("rotor_force_y", 26, 0.0, "in-plane hub force of the rotor towards north [N]", "N"),
            _o("x", 27, 0.0, "position east of the start (state) [m]", "m"),
            _o("y", 28, 0.0, "position north of the start (state) [m]", "m"),
            _o("v_x", 29, 0.0, "velocity towards east (state; 0 once landed) [m/s]", "m/s"),
            _o("v_y", 30, 0.0, "velocity towards north (state; 0 once landed) [m/s]", "m/s"),
            _o("crossflow_drag_x", 31, 0.0, "cross-flow drag of the stage towards east, -1/2 rho Cd_n L D |V_h| "
                                            "V_h with V_h the velocity relative to the air [N]", "N",
               deps=("rho", "wind_u", "wind_v")),
            _o("crossflow_drag_y", 32, 0.0, "cross-flow drag of the stage towards north [N]", "N",
               deps=("rho", "wind_u", "wind_v")),
            _o("landing_x", 33, 0.0, "x at touchdown (0 before) [m]", "m", variability="discrete", initial="exact"),
            _o("landing_y", 34, 0.0, "y at touchdown (0 before) [m]", "m", variability="discrete", initial="exact"),
            _o("air_velocity_x", 35, 0.0, "in-plane air velocity relative to the stage (and the hub) towards east, "
                                          "wind_u - v_x (connect rotor.V_h_x) [m/s]", "m/s", deps=("wind_u",) + HUB_AIR_DEPS),
            _o("air_velocity_y", 36, 0.0, "the same towards north, wind_v - v_y (connect rotor.V_h_y) [m/s]", "m/s",
               deps=("wind_v",) + HUB_AIR_DEPS),
            # issue 30: the inputs held over a step, for fixed-step external masters (libcosim, ecos,
            # OMSimulator; docs/fmi.md); at their defaults nothing changes
            _i("thrust_rate", 37, 0.0, "d thrust/dt of the rotor (connect rotor.thrust_rate): over a step "
                                       "[t, t + H] the held thrust adds thrust_rate (t + H - thrust_time) "
                                       "[N/s]", "N/s"),
            _i("thrust_time", 38, 0.0, "the time the thrust input holds at (connect rotor.output_time) [s]", "s"),
            *_density_inputs(39, "over a step the body holds rho + drho_dh (h - rho_height), h at the step start"),
            _i("dthrust_dV_c", 41, 0.0, "d thrust/d V_c of the rotor (connect rotor.dthrust_dV_c): the held "
                                        "thrust adds dthrust_dV_c (v - thrust_V_c), v at the step start "
                                        "[N.s/m]", "N.s/m"),
            _i("thrust_V_c", 42, 0.0, "the descent speed the thrust input is evaluated at (connect "
                                      "rotor.thrust_V_c) [m/s]", "m/s"),
            _i("dthrust_dh", 43, 0.0, "d thrust/dh of the rotor (connect rotor.dthrust_dh): the held thrust adds "
                                      "dthrust_dh (h - thrust_h), h at the step start [N/m]", "N/m"),
            _i("thrust_h", 44, 0.0, "the height the thrust input's density is evaluated at (connect "
                                    "rotor.thrust_h) [m]", "m"),
            # the deployment as an event: a master that did not cut its step at t_deploy handed the body
            # no thrust over [deployment_time, t]; the body's next step carries that impulse
            _i("rotor_deployed", 45, False, "the rotor is deployed (connect rotor.rotor_deployed) [1]", "1",
               "Boolean"),
            _i("deployment_time", 46, 0.0, "when the rotor deployed (connect rotor.deployment_time) [s]", "s"),
            _o("deployment_carried", 47, False, "the body has taken the rotor's deployment into account: the "
                                                "first step after it, starting after deployment_time, adds the "
                                                "thrust of [deployment_time, t] that the previous step lacked "
                                                "(state) [1]", typ="Boolean", initial="exact"),
            *body6_variables(),
        ]
    if component == "descent":
        return descent_variables()
    raise ValueError(f"unknown component {component!r}")


def descent_variables() -> list[Var]:
    """descent.fmu: the variables of the former pythonfmu descent.fmu (names, value references 0-36,
    types, causalities and variabilities kept; its outputs now initial="calculated" where they follow
    from the parameters), then ``stage_mass`` and ``v0`` (issue 30)."""
    theta = math.radians(-2.8123)
    g = float(get_atmosphere("thesis")(3000.0).g)
    rows = [_p("nb", 0, "Integer", 4, "number of blades N_b [1]")]
    for name, vr, start, desc, unit in (
            ("radius", 1, 1.9213, "blade radius R [m]", "m"),
            ("chord", 2, 0.0926, "blade chord c [m]", "m"),
            ("theta", 3, theta, "collective pitch before the flare, negative in autorotation (|theta| <= 30 deg) "
                                "[rad]", "rad"),
            ("flare_height", 4, 20.0, "the flare starts where h falls to flare_height (< h0); <= 0: no flare; "
                                      "NaN refused [m]", "m"),
            ("flare_theta", 5, 0.0, "collective pitch during the flare [rad]", "rad"),
            ("h0", 6, 3000.0, "height at the start (release) [m]", "m"),
            ("t_deploy", 7, 3.09, "free-fall time before the rotor deploys (>= 0; the stage must not land "
                                  "before it) [s]", "s"),
            ("rtol", 8, 1e-5, "relative tolerance of the internal integrator (atol = rtol in m, m/s, rad/s), "
                              "[1e-12, 0.1]; simulate_descent's default [1]", "1")):
        rows.append(_p(name, vr, "Real", start, desc, unit))
    for name, vr, value0, desc, unit in (
            ("h", 9, 3000.0, "height above ground [m]", "m"),
            ("v", 10, 0.0, "descent speed, positive down [m/s]", "m/s"),
            ("a_v", 11, -g, "vertical acceleration, positive up [m/s2]", "m/s2"),
            ("omega", 12, 0.0, "rotor speed [rad/s]", "rad/s"),
            ("thrust", 13, 0.0, "rotor thrust [N]", "N"),
            ("torque", 14, 0.0, "rotor torque [N.m]", "N.m"),
            ("CdR", 15, 0.0, "rotor drag coefficient (eq. 21) [1]", "1"),
            ("lambda_axial", 16, 0.0, "axial advance ratio (eq. 22) [1]", "1"),
            ("touchdown_speed", 17, 0.0, "descent speed at touchdown (0 before) [m/s]", "m/s"),
            ("touchdown_time", 18, 0.0, "time of touchdown (0 before) [s]", "s"),
            ("pitch", 19, theta, "collective pitch theta now: the parameter theta, flare_theta from the flare "
                                 "start on [rad]", "rad")):
        rows.append(_o(name, vr, value0, desc, unit))
    rows += [
        _o("touched_down", 20, False, "true once h = 0 was reached [1]", typ="Boolean"),
        _o("deployed", 21, False, "true once the rotor is deployed (t >= t_deploy) [1]", typ="Boolean"),
        _o("n_steps_accepted", 22, 0, "accepted steps of the internal integrator (Dormand-Prince / ROS34PW2) "
                                      "up to now [1]", typ="Integer", variability="discrete"),
        _o("n_steps_rejected", 23, 0, "rejected steps of the internal integrator up to now [1]", typ="Integer",
           variability="discrete"),
        _p("wind_profile", 24, "String", "none", "horizontal wind: 'none' (still air), 'constant', 'power_law' or "
                                                 "'logarithmic' (as atmosphere.fmu); a wind_speed != 0 needs one [1]"),
        _p("wind_speed", 25, "Real", 0.0, "wind speed at wind_h_ref (0..200) [m/s]", "m/s"),
        _p("wind_direction", 26, "Real", 1.5 * math.pi, "direction the wind blows FROM, clockwise from north "
                                                        "(0..2 pi; 3 pi/2: a west wind) [rad]", "rad"),
        _p("wind_h_ref", 27, "Real", 10.0, "reference height of wind_speed [m]", "m"),
        _p("wind_alpha", 28, "Real", 1.0 / 7.0, "power-law exponent (wind_profile 'power_law', 0..1) [1]"),
        _p("wind_z0", 29, "Real", 0.03, "roughness length (wind_profile 'logarithmic', < wind_h_ref) [m]", "m"),
        _p("vx0", 30, "Real", 0.0, "horizontal velocity towards east at the start [m/s]", "m/s"),
        _p("vy0", 31, "Real", 0.0, "horizontal velocity towards north at the start [m/s]", "m/s"),
    ]
    for name, vr, desc in (("x", 32, "position east of the start's ground track [m]"),
                           ("y", 33, "position north of the start's ground track [m]"),
                           ("landing_x", 34, "landing point east (0 before touchdown) [m]"),
                           ("landing_y", 35, "landing point north (0 before touchdown) [m]"),
                           ("drift", 36, "distance of the landing point from the start's ground track "
                                         "(0 before touchdown) [m]")):
        rows.append(_o(name, vr, 0.0, desc, "m"))
    rows += [
        _p("stage_mass", 37, "Real", 0.0, "total mass at deployment: the stage with its rotor and recovery "
                                          "system, > the rotor's recovery-system mass; 0 (default): the paper's "
                                          f"stage, {STAGE_MASS_KG:g} kg + the rotor's recovery-system mass "
                                          f"({STAGE_MASS_KG + float(recovery_mass(4, 1.9213)):.2f} kg with the default rotor) [kg]", "kg"),
        _p("v0", 38, "Real", 0.0, "descent speed at the start, positive down (-500..500) [m/s]", "m/s"),
    ]
    return rows


COMPONENTS = ("atmosphere", "rotor", "body")  # the component FMUs (descent.fmu: DESCENT)
DESCENT = "descent"


def _drho_dh(air_model: str, h: float, dh: float = 0.5) -> float:
    """What atmosphere.fmu's drho_dh computes (fmu_atmosphere.c): the central difference over
    h -+ dh, one-sided where one side leaves the model's range, 0 if both do."""
    air = get_atmosphere(air_model)

    def rho(x):
        try:
            return float(air(x).rho)
        except ValueError:
            return None

    lo, mid, hi = rho(h - dh), rho(h), rho(h + dh)
    if lo is not None and hi is not None:
        return (hi - lo) / (2 * dh)
    if hi is not None:
        return (hi - mid) / dh
    return (mid - lo) / dh if lo is not None else 0.0


def _text(x) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    return f"{x:g}" if isinstance(x, float) else str(x)


def markdown_table(component: str, vars_=None) -> str:
    """The variables of one native FMU as the markdown table of docs/fmi.md (build_tools/build_fmus.py
    writes it there; tests/test_fmus.py checks it is current): name, value reference, causality,
    variability, type, unit, start (or "calculated" with the C table's value at the defaults),
    the inputs an output depends on, and the description without its trailing unit.  ``vars_``: the
    variables (default :func:`variables` of ``component``; controller.fmu's live in the control layer,
    :mod:`autorotation.control.closed_loop.fmu_spec`)."""
    rows = ["| name | VR | causality | variability | type | unit | start / initial | depends on (outputs) | "
            "description |", "| --- | ---: | --- | --- | --- | --- | --- | --- | --- |"]
    for v in variables(component) if vars_ is None else vars_:
        if v.causality == "output" and v.initial == "calculated":
            start = f"calculated ({_text(v.value0)}" + (" at the defaults)" if v.type == "Real" else ")")
        else:
            start = _text(v.start)
            if v.unit == "rad" and isinstance(v.start, float):
                start += f" ({math.degrees(v.start):g} deg)"
        deps = "-" if v.causality != "output" else (", ".join(v.deps) if v.deps else "none (state)")
        desc = v.description.rsplit(" [", 1)[0].replace("|", "\\|")
        rows.append(f"| {v.name} | {v.vr} | {v.causality} | {v.variability} | {v.type} | {v.unit} | {start} | "
                    f"{deps} | {desc} |")
    return "\n".join(rows)
