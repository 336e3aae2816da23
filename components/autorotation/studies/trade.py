"""The rotor against a parachute on the bases a recovery engineer uses (studies/recovery_trade.ipynb).

Each basis is one row group of one table (:func:`trade_table`):

(a) the same touchdown-speed requirement -- the paper's goal (5.95 m/s) and the rotor's own
    touchdown speed: the canopy sized for the stage *plus its own mass*
    (:func:`~autorotation.physics.parachute.area_for_speed_with_own_mass`), its mass and packed
    volume (:func:`canopy_for_speed`);
(b) the same packed mass (the rotor's recovery mass) or the same packed volume (the rotor blades'
    stowed volume, and the stage's own 41.7 l): which canopy that is and where it lands
    (:func:`canopy_of_area`);
(c) the opening load at the descent's own deployment state by Pflanz's method against the rotor's
    deployment peak (:func:`opening_load`);
(d) descent time and wind drift: the parachute moving with the air (:func:`descent_and_drift`), the
    rotor's descent simulated in the wind (:func:`rotor_drift`, the footprints' and the wind
    study's function), with its horizontal touchdown speed (:func:`rotor_landing_in`);
(e) the rotor with the collective flare: the step flare, and the optimal flare flown closed loop
    (sensors, estimator, servo and the dispersions of :mod:`autorotation.control.closed_loop`: its
    p95 touchdown speed, not the perfect-knowledge replay), beside the parachute sized for the
    same touchdown speed.

Every row with a touchdown speed gives the horizontal one too (:func:`horizontal_touchdown_text`):
in still air with no horizontal start (``Scenario.horizontal`` False) it is 0 by construction, not
a result -- the rotor's descent then carries no horizontal state
(:func:`autorotation.simulation.descent.landing_fields`), and the canopy's point-mass drag
(:func:`autorotation.physics.parachute.canopy_acceleration`) has no horizontal component without a
relative wind, so both land straight down; in a wind both come from simulations (rows (d)).

Every rotor number carries the inflow band (:func:`inflow_band`: the same descent under every
validated inflow configuration, :func:`autorotation.studies.validation.band_configs`).  What is not
modelled is listed (:data:`NOT_MODELLED`): the rotor's deployment (unfolding) load above all.

The physics is in :mod:`autorotation.physics.parachute` (canopy) and :mod:`autorotation.physics.wind`
(profiles, drift); the rotor numbers come from :func:`~autorotation.simulation.descent.simulate_descent`
and :mod:`autorotation.control`.  Here: the assembly, the rotor's stowage bound and the table.

Rotor stowed volume (:func:`blade_stowed_volume_m3`): N_b blades of chord c, thickness t = 0.12 c
(NACA 0012, the model's section) over the span R - r0, stacked without gaps, N_b c t (R - r0): a
*lower bound* -- hub, pitch actuator, control system and folding hinges are not in it, and the thesis
mass model (body.py) says nothing about their volume.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..physics import parachute as pc
from ..physics.atmosphere import get_atmosphere
from ..physics.body import Stage
from ..physics.wind import WindProfile
from ..simulation.descent import G0, Design, Scenario, simulate_descent
from ..simulation.landing import rotor_landing
from .validation import scenario_for

__all__ = ["NACA0012_THICKNESS_RATIO", "ChuteSettings", "blade_stowed_volume_m3", "stage_volume_m3",
           "rotor_reference", "canopy_for_speed", "canopy_of_area", "opening_load",
           "opening_load_sensitivity", "descent_and_drift", "horizontal_touchdown_text", "rotor_drift", "rotor_landing_in", "air_travel_m", "lower_is_better", "trade_table",
           "markdown_table"]

NACA0012_THICKNESS_RATIO = 0.12  # t/c of the NACA 0012 section (the model's polar, polars.py)


@dataclass(frozen=True)
class ChuteSettings:
    """The parachute's stated assumptions (sources: :mod:`autorotation.physics.parachute`)."""

    canopy: str = "flat_circular"
    mass_per_area: float = pc.PARACHUTE_MASS_PER_AREA      # kg/m^2 of S0
    pack_density_hand: float = pc.PACK_DENSITY["hand"]     # kg/m^3
    pack_density_pressure: float = pc.PACK_DENSITY["pressure"]  # kg/m^3
    fill_constant: float = pc.FILL_CONSTANT               # n in t_f = n D0 / v_s
    inflation_exponent: float = pc.INFLATION_EXPONENT     # j of Pflanz's drag-area growth
    atmosphere: str = "thesis"

    def __post_init__(self):
        if self.canopy not in pc.CANOPIES:
            raise ValueError(f"canopy must be one of {tuple(pc.CANOPIES)}, got {self.canopy!r}")
        for name in ("mass_per_area", "pack_density_hand", "pack_density_pressure", "fill_constant",
                     "inflation_exponent"):
            x = getattr(self, name)
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not (math.isfinite(x) and x > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {x!r}")

    @property
    def canopy_type(self) -> pc.CanopyType:
        return pc.CANOPIES[self.canopy]


def blade_stowed_volume_m3(design: Design, thickness_ratio: float = NACA0012_THICKNESS_RATIO) -> float:
    """Lower bound of the rotor's stowed volume in m^3: N_b c (t/c) c (R - r0) (module docstring)."""
    return float(design.nb * design.chord_m * thickness_ratio * design.chord_m
                 * (design.radius_m - design.root_cutout_m))


def stage_volume_m3(stage: Stage = Stage()) -> float:
    """The stage's own volume in m^3, pi D^2 / 4 L (41.7 l for the Baltasar stage)."""
    return float(stage.base_area_m2 * stage.length_m)


def rotor_reference(design: Design = Design(), scenario: Scenario = Scenario(), rtol: float = 1e-5,
                    output_dt: float = 0.05) -> dict:
    """The rotor's descent (simulate_descent) reduced to what the trade needs: summary numbers,
    its recovery mass, stowed-volume bound, deployment state, the (t, h) of the descent from
    the deployment on, and the peaks in g.  ``output_dt`` (s): the output grid the peaks and the
    largest thrust are sampled on (the studies' 2 ms, ``analyses.FINE_DT``, for sharp peaks)."""
    r = simulate_descent(design, scenario, rtol=rtol, output_dt=output_dt)
    s, tab = r.summary, r.table
    stage = scenario.stage
    on = tab["t"] >= s["deploy_time_s"] - 1e-12
    peaks = [(t, a / G0) for t, a in s["a_v_peaks"]]
    i_t = int(np.argmax(tab["thrust"]))
    return dict(
        design=design, scenario=scenario, rtol=rtol,
        summary=s, total_mass_kg=s["total_mass_kg"], recovery_mass_kg=s["total_mass_kg"] - stage.mass_kg,
        stowed_volume_m3=blade_stowed_volume_m3(design), touchdown_speed_m_s=s["touchdown_speed_m_s"],
        deploy=dict(t_s=s["deploy_time_s"], h_m=s["deploy_height_m"], v_m_s=s["deploy_speed_m_s"]),
        descent_time_s=s["touchdown_time_s"] - s["deploy_time_s"],
        peak_g=s["max_g"], deploy_peak_g=peaks[0][1] if peaks else None, a_v_peaks_g=peaks,
        max_thrust_N=float(tab["thrust"][i_t]), max_thrust_t_s=float(tab["t"][i_t]),
        t=tab["t"][on], h=tab["h"][on], v=tab["v"][on], a_v_g=tab["a_v"][on] / G0)


NOT_MODELLED = (
    ("rotor deployment (unfolding) load", "the descent starts with the blades unfolded and at rest; the "
     "unfolding dynamics and the hub's snatch load are not modelled (the structural checks bound the deployment "
     "with a dynamic amplification factor of 2, Biggs 1964: physics/blade_checks.py)"),
    ("parachute snatch and line stretch", "Pflanz's method starts at line stretch; the snatch force before "
     "inflation is not modelled"),
    ("rotor hub, actuator and folding hinges", "not in the thesis mass model's mass or the stowed-volume bound"),
)


def inflow_band(design: Design, scenario: Scenario, configs, rtol: float = 1e-5, output_dt: float = 0.05) -> dict:
    """:func:`rotor_reference` of ``design`` under each inflow configuration of ``configs``
    (:class:`autorotation.studies.validation.ModelConfig`, e.g. ``validation.band_configs()``):
    label -> reference.  The inflow model's uncertainty (docs/inflow.md: no model fits TN-2474 in
    every regime) carried into every rotor number of the trade."""
    return {c.label: rotor_reference(design, scenario_for(c, scenario), rtol, output_dt) for c in configs}


def band_text(values, spec: str = ".2f", what: str = "inflow models") -> str:
    """`` (lo-hi over n <what>)`` of ``values`` (the band a number carries), '' for fewer than two."""
    v = [float(x) for x in values if x is not None]
    if len(v) < 2:
        return ""
    return f" ({min(v):{spec}}-{max(v):{spec}} over {len(v)} {what})"


def _air(settings: ChuteSettings, h_m=0.0, scenario: Scenario = Scenario()):
    rho, _, g = get_atmosphere(settings.atmosphere).rho_mu_g(
        float(h_m), temperature_offset_K=scenario.temperature_offset_K)
    return float(rho), float(g)


def canopy_of_area(s0_m2: float, settings: ChuteSettings = ChuteSettings(), stage: Stage = Stage(),
                   cd0: float | None = None) -> dict:
    """A canopy of nominal area S0 under the stage: its mass, packed volumes and touchdown speed
    (stage + canopy mass, ground air of the settings' atmosphere)."""
    ct = settings.canopy_type
    cd0 = ct.cd0 if cd0 is None else cd0
    rho, g = _air(settings)
    m_p = float(pc.canopy_mass(s0_m2, settings.mass_per_area))
    m = stage.mass_kg + m_p
    return dict(canopy=ct.name, s0_m2=float(s0_m2), d0_m=float(pc.nominal_diameter(s0_m2)), cd0=cd0,
                mass_kg=m_p, total_mass_kg=m,
                volume_hand_l=1e3 * float(pc.packed_volume(m_p, settings.pack_density_hand)),
                volume_pressure_l=1e3 * float(pc.packed_volume(m_p, settings.pack_density_pressure)),
                drag_area_m2=cd0 * float(s0_m2) + stage.drag_area_m2,
                touchdown_speed_m_s=float(pc.terminal_speed(m, cd0, s0_m2, rho, g, stage.drag_area_m2)))


def canopy_for_speed(speed_m_s: float, settings: ChuteSettings = ChuteSettings(), stage: Stage = Stage(),
                     cd0: float | None = None, mass_per_area: float | None = None) -> dict:
    """The canopy that lands the stage and itself at ``speed_m_s`` (ground air): :func:`canopy_of_area`
    of the area from area_for_speed_with_own_mass; S0 NaN where no canopy can (see there)."""
    ct = settings.canopy_type
    cd0 = ct.cd0 if cd0 is None else cd0
    sigma = settings.mass_per_area if mass_per_area is None else mass_per_area
    rho, g = _air(settings)
    s0 = float(pc.area_for_speed_with_own_mass(stage.mass_kg, speed_m_s, cd0, rho, g, sigma,
                                               stage.drag_area_m2))
    if not math.isfinite(s0):
        return dict(canopy=ct.name, s0_m2=math.nan, feasible=False, required_speed_m_s=float(speed_m_s))
    row = canopy_of_area(s0, replace(settings, mass_per_area=sigma), stage, cd0)
    row.update(feasible=True, required_speed_m_s=float(speed_m_s))
    return row


def opening_load(canopy_row: dict, deploy: dict, settings: ChuteSettings = ChuteSettings(),
                 fill_constant: float | None = None, j: float | None = None, cx: float | None = None,
                 scenario: Scenario = Scenario(), with_gravity: bool = True, history_s: float = 5.0) -> dict:
    """Peak opening load of ``canopy_row`` opened at the deployment state ``deploy`` (h_m, v_m_s):
    Pflanz's X_1, F_o = C_x X_1 q_s (C_D S)_o, in N and in g (F / (m g0) and the net deceleration
    a_v = F/m - g), beside the infinite-mass load (X_1 = 1) and the same inflation integrated with
    gravity (:func:`~autorotation.physics.parachute.inflation_history`; ``with_gravity=False``
    skips that integration: its fields are then None; ``history`` covers max(t_f, history_s) from
    the snatch, the canopy fully open after t_f)."""
    n = settings.fill_constant if fill_constant is None else fill_constant
    j = settings.inflation_exponent if j is None else j
    cx = settings.canopy_type.cx if cx is None else cx
    rho, g = _air(settings, deploy["h_m"], scenario)
    vs = float(deploy["v_m_s"])
    m = canopy_row["total_mass_kg"]
    cds = canopy_row["cd0"] * canopy_row["s0_m2"]
    tf = float(pc.fill_time(canopy_row["d0_m"], vs, n))
    a = float(pc.ballistic_parameter(m, rho, cds, vs, tf))
    x1 = float(pc.pflanz_x1(a, j))
    f = float(pc.opening_force(cds, rho, vs, cx, x1))
    f_inf = float(pc.opening_force(cds, rho, vs, cx, 1.0))
    q_s = 0.5 * rho * vs * vs
    if with_gravity:
        hist = pc.inflation_history(m, rho, cds, vs, tf, g=g, j=j, n=801,
                                    t_end_factor=max(1.0, history_s / tf))
        x_g = float(np.max(hist["x"]))
        # the drag history of the inflation model (C_x, the overinflation at the peak, not applied)
        history = dict(t=hist["t"], load_g=hist["force_N"] / (m * G0))
    else:
        x_g = history = None
    return dict(rho_kg_m3=rho, snatch_speed_m_s=vs, snatch_height_m=float(deploy["h_m"]),
                q_Pa=q_s, drag_area_m2=cds, fill_constant=n, inflation_exponent=j, cx=cx,
                fill_time_s=tf, ballistic_parameter=a, mass_ratio=float(pc.mass_ratio(rho, cds, m)),
                x1=x1, force_N=f, load_g=f / (m * G0), a_v_g=(f / m - g) / G0,
                steady_drag_N=q_s * cds,
                infinite_mass_force_N=f_inf, infinite_mass_load_g=f_inf / (m * G0),
                x1_with_gravity=x_g, load_with_gravity_g=None if x_g is None else cx * x_g * q_s * cds / (m * G0),
                history=history)


def opening_load_sensitivity(canopy_row, deploy, settings: ChuteSettings = ChuteSettings(),
                             fill_constants=(4.0, 8.0, 14.0), exponents=(0.5, 1.0, 2.0),
                             scenario: Scenario = Scenario()) -> dict:
    """Opening load in g over the fill constants x inflation exponents x the canopy's C_x range."""
    ct = settings.canopy_type
    grid = []
    for n in fill_constants:
        for jj in exponents:
            for cx in sorted(set(ct.cx_range)):
                o = opening_load(canopy_row, deploy, settings, n, jj, cx, scenario, history_s=0.0)
                grid.append(dict(fill_constant=n, inflation_exponent=jj, cx=cx, load_g=o["load_g"],
                                 load_with_gravity_g=o["load_with_gravity_g"], x1=o["x1"]))
    loads = [x["load_g"] for x in grid] + [x["load_with_gravity_g"] for x in grid]
    return dict(grid=grid, min_load_g=min(loads), max_load_g=max(loads))


def rotor_landing_in(rotor: dict, wind: WindProfile, **six_dof_kw) -> dict:
    """The rotor's landing fields (:func:`autorotation.simulation.landing.rotor_landing`: drift_m,
    landing point, vertical and horizontal touchdown speeds, in m, m/s) for its design and scenario
    of :func:`rotor_reference` with ``wind``: the descent simulated in that wind, by the same
    function as the footprints and the wind study (the scenario's ``dof`` chooses the model)."""
    return rotor_landing(rotor["design"], replace(rotor["scenario"], wind=wind), rtol=rotor["rtol"], **six_dof_kw)


def rotor_drift(rotor: dict, wind: WindProfile, **six_dof_kw) -> float:
    """The rotor's drift in m from the start's ground track to touchdown under ``wind``
    (:func:`rotor_landing_in`).  It used to be the air's own travel over the still-air descent,
    integral of w(h(t)) dt from deployment: the rotor does not move with the air (its small
    H-force and the stage's cross-flow drag take minutes to bring it up to the wind's speed, and in
    a power law it keeps the stronger wind's speed from aloft), so the two differ
    (docs/wind.md)."""
    return rotor_landing_in(rotor, wind, **six_dof_kw)["drift_m"]


def air_travel_m(rotor: dict, wind: WindProfile) -> float:
    """How far the air moves (m) along the still-air descent from deployment to touchdown,
    integral of w(h(t)) dt: the drift of a body that moves with the air (the parachute's model,
    :func:`descent_and_drift`); the rotor's own drift is :func:`rotor_drift`."""
    return wind.drift_m(rotor["t"], rotor["h"])


def descent_and_drift(canopy_row: dict, deploy: dict, winds: dict, settings: ChuteSettings = ChuteSettings(),
                      scenario: Scenario = Scenario()) -> dict:
    """The canopy's quasi-steady descent from the deployment height (its terminal speed in the local
    air) and its drift in m under each of ``winds`` ({name: WindProfile})."""
    d = pc.quasi_steady_descent(deploy["h_m"], canopy_row["total_mass_kg"], canopy_row["drag_area_m2"],
                                get_atmosphere(settings.atmosphere),
                                temperature_offset_K=scenario.temperature_offset_K)
    return dict(descent_time_s=d["duration_s"], speed_at_deploy_height_m_s=float(d["v"][0]),
                touchdown_speed_m_s=float(d["v"][-1]), t=d["t"], h=d["h"],
                drift_m={k: w.drift_m(d["t"], d["h"]) for k, w in winds.items()})


def horizontal_touchdown_text(speed_m_s: float, scenario: Scenario) -> str:
    """``"<v> m/s across"`` (the horizontal touchdown speed over the ground, m/s), marked "0 by
    construction" in a scenario without horizontal motion (module docstring); ValueError if such a
    scenario reports a non-zero one (the construction would be broken)."""
    v = float(speed_m_s)
    if scenario.horizontal:
        return f"{v:.2f} m/s across"
    if v != 0.0:
        raise ValueError(f"a still-air descent reports {v!r} m/s across: it should have no horizontal motion")
    return f"{v:.2f} m/s across (still air: 0 by construction)"


# --------------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------------
def lower_is_better(rotor_value: float, parachute_value: float, rtol: float = 0.01) -> str:
    """Which system wins on a quantity where less is better (mass, volume, speed, load, time, drift):
    "rotor", "parachute", or "equal" within ``rtol``; math.inf stands for a requirement not met."""
    a, b = float(rotor_value), float(parachute_value)
    if math.isnan(a) or math.isnan(b):
        raise ValueError(f"cannot compare {rotor_value!r} with {parachute_value!r}")
    if a == b or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= rtol * max(abs(a), abs(b))):
        return "equal"
    return "rotor" if a < b else "parachute"


def trade_table(rows: list) -> list:
    """Validate the table rows: dicts with basis, quantity, rotor, parachute, better, source."""
    keys = ("basis", "quantity", "rotor", "parachute", "better", "source")
    for r in rows:
        missing = [k for k in keys if k not in r]
        if missing:
            raise ValueError(f"trade row {r.get('quantity')!r} lacks {missing}")
        if r["better"] not in ("rotor", "parachute", "neither", "equal"):
            raise ValueError(f"trade row {r['quantity']!r}: better must be rotor/parachute/neither/equal, "
                             f"got {r['better']!r}")
    return [{k: r[k] for k in keys} for r in rows]


def markdown_table(rows: list) -> str:
    cell = lambda x: str(x).replace("|", "\\|").replace("\n", " ")
    out = ["| basis | quantity | rotor | parachute | better | source / assumption |",
           "| --- | --- | --- | --- | --- | --- |"]
    for r in trade_table(rows):
        out.append("| " + " | ".join(cell(r[k]) for k in ("basis", "quantity", "rotor", "parachute", "better",
                                                         "source")) + " |")
    return "\n".join(out)
