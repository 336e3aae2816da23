"""The FMU set of the co-simulation master: the three component FMUs, their parameters and wiring.

:class:`FmuSet` loads atmosphere.fmu, rotor.fmu and body.fmu (each a
:class:`~.component.Component`), sets the parameters of a design and scenario
(:func:`parameter_values`), initialises them, wires them into a :class:`~.coupling.Coupling` and
reads the rotor's mass properties (the vehicle mass m = (m_stage + m_recovery) * mass_factor, kg;
the rotor inertia I, kg m^2).  It also takes and restores the rollback snapshots of the three FMU
states (:mod:`.state`).  Variable names, value references and types are read from each
``modelDescription.xml``; nothing is hard-coded but the names of the interface.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

from . import state as _state
from .component import Component
from .coupling import Coupling

COMPONENTS = ("atmosphere", "rotor", "body")


def default_fmu_dir() -> Path:
    """``$AUTOROTATION_FMU_DIR`` if set, else the repository's ``fmus/`` directory."""
    env = os.environ.get("AUTOROTATION_FMU_DIR")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[3] / "fmus"


# rotor.fmu's parameters of BladeStructure.mass_parameters(), in its order (fmi/native_spec.py)
STRUCTURE_PARAMETERS = ("structure_core_density", "structure_skin_density", "structure_thickness_ratio",
                        "structure_skin_thickness", "structure_k_A", "structure_k_P")


def parameter_values(design: Design, scenario: Scenario, variables: dict, internal_step=None,
                     deploy_by_input: bool = True) -> dict:
    """The component parameters for ``design`` in ``scenario``: {component: {name: value}}.

    ``variables``: {component: {name: fmpy ModelVariable}} (from the model descriptions); names
    are matched against it, so older and newer FMU variants both work (e.g. the inflow model as a
    String ``inflow`` or an Integer index ``inflow_model``).  ``deploy_by_input``: the master
    commands the deployment through the rotor's Boolean input ``deployed`` (the rotor's own
    ``t_deploy`` is then disabled, set to 1e300); else (a tool without our master: libcosim, SSP)
    the rotor deploys itself at ``t_deploy``.  ``internal_step``: the components' ``dt_internal``
    (None: the FMUs' default).  Raises ValueError if an FMU lacks a parameter the case needs.
    """
    from ..physics.atmosphere import MODELS
    from ..physics.inflow import INFLOW_MODELS
    from ..physics.rotor import check_blade_tip_loss

    d, sc, st = design, scenario, scenario.stage
    by_input = deploy_by_input and "deployed" in variables["rotor"]
    blade_B = check_blade_tip_loss(sc.blade_tip_loss, d.chord_m, d.radius_m)   # the blade tip loss (issue 19)
    table = [  # (component, candidate names, value, required, choices)
        ("rotor", ("nb",), int(d.nb), True, None),
        ("rotor", ("radius",), float(d.radius_m), True, None),
        ("rotor", ("chord",), float(d.chord_m), True, None),
        ("rotor", ("root_cutout",), float(d.root_cutout_m), False, None),
        ("rotor", ("n_sections",), int(d.n_sections), False, None),
        ("rotor", ("inflow", "inflow_model"), sc.inflow, sc.inflow != "paper", INFLOW_MODELS),
        # inflow options: required when on, so that an FMU without them fails loudly
        ("rotor", ("tip_loss",), bool(sc.tip_loss), sc.tip_loss, None),
        ("rotor", ("induced_power_factor",), float(sc.induced_power_factor),
         sc.induced_power_factor != 1.0, None),
        ("rotor", ("ground_effect",), bool(sc.ground_effect), sc.ground_effect, None),
        ("rotor", ("rotor_height",), float(sc.rotor_height_m), sc.ground_effect, None),
        ("rotor", ("dynamic_inflow",), bool(sc.dynamic_inflow), sc.dynamic_inflow, None),
        ("rotor", ("blade_tip_loss",), 1.0 if blade_B is None else float(blade_B), blade_B is not None, None),
        # the mass model: required when structural (an FMU without it fails loudly)
        ("rotor", ("mass_model",), sc.mass_model, sc.mass_model != "thesis", None),
        *(("rotor", (name,), float(value), sc.mass_model != "thesis", None) for name, value in
          zip(STRUCTURE_PARAMETERS, sc.structure.mass_parameters())),
        ("rotor", ("omega0",), 0.0, False, None),
        ("rotor", ("t_deploy",), 1e300 if by_input else float(sc.t_deploy_s), not by_input, None),
        ("atmosphere", ("model", "atmosphere"), sc.atmosphere, sc.atmosphere != "thesis", MODELS),
        # dispersion options: required when on (an FMU without them fails loudly)
        ("atmosphere", ("temperature_offset",), float(sc.temperature_offset_K), sc.temperature_offset_K != 0.0,
         None),
        ("body", ("mass_factor",), float(sc.mass_factor), sc.mass_factor != 1.0, None),
        ("body", ("h0",), float(sc.h0_m), True, None),
        ("body", ("v0",), float(sc.v0_m_s), sc.v0_m_s != 0.0, None),
        # the stage mass, total_mass_kg less the rotor's (Scenario.stage_mass_kg): required then
        ("body", ("stage_mass", "m_stage"), float(stage_mass(d, sc)), sc.total_mass_kg is not None, None),
        ("body", ("stage_length", "length"), float(st.length_m), False, None),
        ("body", ("stage_diameter", "diameter"), float(st.diameter_m), False, None),
    ]
    if sc.dof == 6:  # six degrees of freedom (issue 27): required (a body.fmu without them fails loudly)
        table += [("body", ("dof",), 6, True, None), ("body", ("rotor_height",), float(sc.rotor_height_m), True, None),
                  ("rotor", ("flapped_loads",), True, True, None)]
    if sc.horizontal:  # the wind and the horizontal channels (issue 20): required, never silently dropped
        table += horizontal_parameters(sc)
    if internal_step is not None:
        table += [("rotor", ("dt_internal",), float(internal_step), False, None),
                  ("body", ("dt_internal",), float(internal_step), False, None)]
    out = {c: {} for c in variables}
    for cname, names, value, required, choices in table:
        vs = variables[cname]
        hit = [n for n in names if n in vs and vs[n].causality == "parameter"]
        if not hit:
            if required:
                raise ValueError(f"{cname}.fmu has no parameter {names[0]!r}, needed for {value!r}")
            continue
        if choices is not None and vs[hit[0]].type in ("Integer", "Enumeration"):
            value = list(choices).index(value)
        out[cname][hit[0]] = value
    return out



def stage_mass(design, scenario) -> float:
    """body.fmu's stage_mass (kg) for ``scenario``: :meth:`Scenario.stage_mass_kg` with the recovery
    mass of the design under the scenario's mass model (the rotor.fmu computes the same)."""
    if scenario.total_mass_kg is None:
        return float(scenario.stage.mass_kg)
    return float(scenario.stage_mass_kg(scenario.recovery_mass_kg(design.nb, design.radius_m, design.chord_m,
                                                        design.root_cutout_m)))


def wind_parameters(wind) -> dict:
    """atmosphere.fmu's wind parameters for a :class:`~autorotation.physics.wind.WindProfile`
    (None: 'none'): {name: value}, the direction in rad (the FMU's unit; the profile's deg where
    the wind blows from).  Raises ValueError for what the FMU cannot represent: a 'table' profile
    (a sounding: the FMU has no table) and a power-law cap ``h_top_m``."""
    if wind is None:
        return {"wind_profile": "none"}
    if wind.kind == "table":
        raise ValueError("the co-simulation's atmosphere.fmu has no wind table (profiles: constant, power_law, "
                         "logarithmic); use simulate_descent / 'autorotation descent --wind-profile' for a sounding")
    if wind.h_top_m is not None:
        raise ValueError(f"atmosphere.fmu's power law has no cap h_top_m (got {wind.h_top_m!r} m)")
    return {"wind_profile": wind.kind, "wind_speed": float(wind.speed_ref_m_s),
            "wind_direction": math.radians(float(wind.direction_from_deg)), "wind_h_ref": float(wind.h_ref_m),
            "wind_alpha": float(wind.alpha), "wind_z0": float(wind.z0_m)}


def horizontal_parameters(sc) -> list:
    """The :func:`parameter_values` rows of a scenario with horizontal motion: the atmosphere's wind
    (:func:`wind_parameters`), the oblique rotor's azimuth sectors and inflow gradient, the body's
    horizontal start velocity (m/s east, north); all required."""
    rows = [("atmosphere", (name,), value, True, None) for name, value in wind_parameters(sc.wind).items()]
    return rows + [("rotor", ("n_psi",), int(sc.n_psi), True, None),
                   ("rotor", ("inflow_gradient",), sc.inflow_gradient or "none", True, None),
                   ("body", ("vx0",), float(sc.vx0_m_s), True, None),
                   ("body", ("vy0",), float(sc.vy0_m_s), True, None)]


class FmuSet:
    """atmosphere.fmu, rotor.fmu and body.fmu from ``fmu_dir``, in :data:`COMPONENTS` order.

    ``sink``: the :class:`~.component._LogSink` of the master's instances; ``clock()``: the
    master time for error messages.  After :meth:`setup`: ``link`` (the :class:`Coupling`),
    ``mass_kg``, ``m_recovery`` (kg), ``inertia_kg_m2``."""

    def __init__(self, fmu_dir: Path, sink, clock):
        self.comp = {}
        self.link = None
        try:
            for name in COMPONENTS:
                self.comp[name] = Component(name, Path(fmu_dir) / f"{name}.fmu", sink, clock)
        except BaseException:
            self.close()
            raise

    def close(self):
        for c in list(self.comp.values())[::-1]:
            try:
                c.free()
            except Exception:
                pass
        self.comp = {}

    def setup(self, design, scenario, coupling: str, input_hook=None, stop_time=None,
              internal_step=None, overrides=None) -> dict:
        """Set the parameters of ``design`` in ``scenario``, initialise the FMUs at t = 0, wire
        them (``coupling`` "gs" or "pc") and return the initial coupling cache (h, v, omega, ...;
        rho, mu, g NaN until the atmosphere has been evaluated).  ``overrides``: {component:
        {name: value}} set after those (e.g. the rotor's omega0 of a start in mid-descent)."""
        import math

        values = parameter_values(design, scenario, {n: c.vars for n, c in self.comp.items()},
                                  internal_step=internal_step, deploy_by_input=True)
        for cname, params in (overrides or {}).items():
            values[cname].update(params)
        for cname, params in values.items():
            for name, value in params.items():
                self.comp[cname].set(name, value)
        for c in self.comp.values():
            c.initialize(0.0, stop_time)
        six = scenario.dof == 6
        self.link = Coupling(self.comp, coupling, input_hook, horizontal=scenario.horizontal or six, six_dof=six)
        const = self.link.rotor_constants()
        geometry = design.geometry()
        self.m_recovery = const.get("m_recovery", float(geometry.recovery_mass_kg))
        self.inertia_kg_m2 = const.get("I_rotor", float(geometry.inertia_kg_m2))
        self.mass_kg = float(scenario.descending_mass_kg(self.m_recovery))
        self.link.bind(self.mass_kg, self.m_recovery)
        if scenario.flare_height_m is not None and not self.comp["rotor"].has("theta"):
            raise ValueError("rotor.fmu has no input 'theta': the flare cannot be commanded")
        cache = self.link.read_rotor(self.link.read_body({}))
        cache.setdefault("omega", 0.0)
        cache["rho"], cache["mu"], cache["g"] = (math.nan,) * 3
        return cache

    # --- rollback snapshots of the three FMU states plus the coupling cache ---------------------
    def snapshot(self, cache) -> _state._Snapshot:
        return _state.snapshot(self.comp.values(), cache)

    def restore(self, snap) -> dict:
        """Set the FMU states of ``snap``; returns a copy of its cache."""
        return _state.restore(self.comp.values(), snap)

    def free(self, snap):
        _state.free(self.comp.values(), snap)
