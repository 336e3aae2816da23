"""Validation of the inflow models against NACA TN-2474 (Castles & Gray 1951, 6-ft rotor, 1200 rpm).

Data: ``physics/data/validation/castles_gray_tn2474_6ft_1200rpm.csv`` (the report's Table I,
provenance in ``SOURCE.md`` beside it).  The rotor: 3 blades, R = 0.914 m, c = 0.0479 m, root
cut-out 0.155 m, untwisted, NACA 0015, tested in vertical descent at sea level.

For every run point (descent rate V/(Omega R) and thrust coefficient C_T), each inflow model is
asked for the collective pitch that gives the measured thrust at the measured descent rate:

* thrust: T = rho A (Omega R)^2 C_T with, by default, the report's nominal C_T (the C_T held
  during the run); or (``thrust="derived"``) the C_T its own lambda_2 = V/v_h implies,
  C_T = 2 (V/(Omega R) / lambda_2)^2.  The two differ by more than 4 % at 35 of the 64 points
  (4-7 %, and 13 % at run 3, V/(Omega R) 0.0762: :func:`thrust_discrepancy`);
* the product's :class:`~autorotation.physics.rotor.Rotor` with the model and options, the
  weight (used by ``paper`` only) set to the measured thrust; at the solution T is the measured
  thrust, so ``paper`` and ``momentum`` give the same point (the same curve at the same v_h) and
  lambda_1 = v_i/v_h is the model's curve at the measured lambda_2 (times the tip-loss area
  factor when that option is on);
* pitch: theta at 0.75 R solved (Brent) so that the rotor's thrust equals the measured thrust;
  the blade-element torque then gives
  delta C_Q = C_Q - C_Q(T = 0, hover) with C_Q = Q_shaft / (rho A (Omega R)^2 R).

The errors model - measurement are averaged per regime of lambda_2: < 1.7 (hover and vortex ring
state), 1.7-2.0 (turbulent wake state around autorotation), >= 2.0 (windmill brake state).

Airfoil (``polar``): by default ``"naca0015"``, the test rotor's section: the packaged NACA 0015
database (NeuralFoil below the stall, the NACA 0012 tables' wind-tunnel rows and post-stall model
above; ``build_tools/build_polars.py --airfoil naca0015``); ``"naca0012"`` is the project's
default polar (the thesis tables), used before the NACA 0015 table existed.  The lambda_1 errors do
not depend on the polar (v_i at the measured thrust is the curve's value); theta and delta C_Q do.
Air: ISA sea level, rho = 1.225 kg/m^3, mu = 1.789e-5 Pa s (the report's tests were near sea level).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, replace
from importlib import resources

import numpy as np

from ..physics import inflow
from ..physics.polars import PACKAGED_POLARS, Polar, packaged_polar  # noqa: F401 (re-exported)
from ..physics.rotor import Rotor, RotorGeometry, prandtl_tip_loss_factor

DATA = "data/validation/castles_gray_tn2474_6ft_1200rpm.csv"
RHO_KG_M3 = 1.225
MU_PA_S = 1.789e-5
ROTOR = dict(nb=3, radius_m=0.914, chord_m=0.0479, root_cutout_m=0.155)
DEFAULT_POLAR = "naca0015"   # the TN-2474 rotor's section
REGIMES = (("lambda2 < 1.7", 0.0, 1.7), ("1.7 <= lambda2 < 2.0", 1.7, 2.0),
           ("lambda2 >= 2.0", 2.0, math.inf))


@dataclass(frozen=True)
class ModelConfig:
    """An inflow configuration to validate: model name and options.  ``blade_tip_loss``: the tip
    loss on the blade (:func:`autorotation.physics.rotor.blade_tip_weights`): None, a factor B,
    ``"wheatley"`` (B = 1 - c/(2R)) or ``"prandtl"`` (B = 1 - sqrt(2 C_T)/N_b at each point's
    measured C_T, :func:`autorotation.physics.rotor.prandtl_tip_loss_factor`)."""

    inflow: str = "momentum"
    tip_loss: bool = False
    induced_power_factor: float = 1.0
    blade_tip_loss: object = None

    @property
    def label(self) -> str:
        s = "measured lambda_1 imposed" if self.inflow == "measured" else self.inflow
        if self.tip_loss:
            s += " + tip loss"
        if self.induced_power_factor != 1.0:
            s += f", kappa {self.induced_power_factor:g}"
        if self.blade_tip_loss is not None:
            b = self.blade_tip_loss
            s += f" + blade tip {b}" if isinstance(b, str) else f" + blade tip B {b:g}"
        return s


REFERENCE_CONFIG = ModelConfig("measured")
DEFAULT_CONFIGS = (ModelConfig("paper"), ModelConfig("momentum"), ModelConfig("johnson"),
                   ModelConfig("johnson", tip_loss=True),
                   ModelConfig("johnson", tip_loss=True, induced_power_factor=1.15),
                   ModelConfig(inflow.CASTLES_GRAY_CALIBRATED))
BLADE_TIP_OPTIONS = (None, "wheatley", "prandtl")
THRUST_SOURCES = ("nominal", "derived")
DEFAULT_THRUST = "nominal"


def all_configs(models=DEFAULT_CONFIGS + (REFERENCE_CONFIG,), blade_tip=BLADE_TIP_OPTIONS):
    """Every configuration of ``models`` with every blade tip-loss option of ``blade_tip``."""
    return tuple(replace(m, blade_tip_loss=b) for m in models for b in blade_tip)


def load_points() -> dict:
    """The TN-2474 run points as a dict of float arrays (blank cells are nan)."""
    with resources.as_file(resources.files("autorotation.physics") / DATA) as p:
        with open(p, newline="") as f:
            rows = list(csv.DictReader(f))
    cols = rows[0].keys()
    return {k: np.array([float(r[k]) if r[k] != "" else math.nan for r in rows]) for k in cols}


def regime_of(lambda2):
    """Index (0, 1, 2) of the lambda_2 regime of :data:`REGIMES`."""
    lam = np.asarray(lambda2, dtype=float)
    return np.where(lam < 1.7, 0, np.where(lam < 2.0, 1, 2))


def measured_thrust_coefficient(d: dict, thrust: str = DEFAULT_THRUST):
    """C_T of every point: ``"nominal"``, the report's C_T held during the run (CT_nominal); or
    ``"derived"``, the one its lambda_2 implies, C_T = 2 (V/(Omega R) / lambda_2)^2 (the nominal C_T
    in hover, lambda_2 = 0).  They differ by more than 4 % at 35 of the 64 points (4-7 %) and by
    13 % at run 3, V/(Omega R) 0.0762 (:func:`thrust_discrepancy`)."""
    if thrust not in THRUST_SOURCES:
        raise ValueError(f"thrust must be one of {THRUST_SOURCES}, got {thrust!r}")
    lam2, mu_adv = d["lambda2"], d["V_over_OmegaR"]
    derived = np.where(lam2 > 0, 2.0 * (mu_adv / np.where(lam2 > 0, lam2, 1.0)) ** 2, d["CT_nominal"])
    return d["CT_nominal"] if thrust == "nominal" else derived


def thrust_discrepancy() -> np.ndarray:
    """derived C_T / nominal C_T - 1 at every point (:func:`measured_thrust_coefficient`)."""
    d = load_points()
    return measured_thrust_coefficient(d, "derived") / d["CT_nominal"] - 1.0


def _rotor_for(config, geom, polar, B=None):
    blade = B if config.blade_tip_loss == "prandtl" else config.blade_tip_loss
    return Rotor(geom, "momentum" if config.inflow == "measured" else config.inflow, polar=polar,
                 tip_loss=config.tip_loss, induced_power_factor=config.induced_power_factor,
                 blade_tip_loss=blade)


def compare(config: ModelConfig, n_sections: int = 40, polar: str | Polar = DEFAULT_POLAR,
            thrust: str = DEFAULT_THRUST, forward: bool = True) -> dict:
    """Model vs measurement at every TN-2474 point.

    Inverse (the report's own reduction): theta and lambda_1 at the measured thrust and descent
    rate -- arrays theta_deg, dCQ, lambda1 (model and measured) and their errors.  Forward (what a
    user of the rotor relies on, ``forward``): C_T and delta C_Q at the measured theta_0.75R and
    V/(Omega R) -- arrays CT, CT_measured, CT_error_rel (model / measured - 1), dCQ_forward,
    dCQ_forward_error.  ``thrust``: the measured C_T, ``"nominal"`` or ``"derived"``
    (:func:`measured_thrust_coefficient`).  Plus the regime index and the per-regime mean absolute
    errors.  polar: a name of :data:`~autorotation.physics.polars.PACKAGED_POLARS` or a Polar."""
    from scipy.optimize import brentq

    polar_name = polar if isinstance(polar, str) else "custom"
    if isinstance(polar, str):
        polar = packaged_polar(polar)
    d = load_points()
    geom = RotorGeometry.create(n_sections=n_sections, **ROTOR)
    R, A = ROTOR["radius_m"], float(geom.disk_area_m2)
    omega = d["rpm"] * 2.0 * math.pi / 60.0
    tip_speed = omega * R
    mu_adv = d["V_over_OmegaR"]
    lam2 = d["lambda2"]
    ct = measured_thrust_coefficient(d, thrust)
    T = RHO_KG_M3 * A * tip_speed ** 2 * ct
    V = mu_adv * tip_speed
    vh = inflow.hover_induced_velocity(T, RHO_KG_M3, A)
    v_meas = d["lambda1_thrust"] * vh
    B = prandtl_tip_loss_factor(ct, ROTOR["nb"])
    shared = None if config.blade_tip_loss == "prandtl" else _rotor_for(config, geom, polar)

    def coeff_q(Q, w):
        return -Q / (RHO_KG_M3 * A * (w * R) ** 2 * R)   # shaft torque: -Q (our Q drives the rotor)

    n = V.size
    theta, cq, cq0, vi = (np.empty(n) for _ in range(4))
    ct_fwd, cq_fwd = np.empty(n), np.empty(n)
    measured = config.inflow == "measured"
    for k in range(n):
        rotor = shared if shared is not None else _rotor_for(config, geom, polar, float(B[k]))

        def loads(th):
            if measured:   # the measured v_i imposed: BET only
                return (*rotor.thrust_torque(V[k] - v_meas[k], omega[k], th, RHO_KG_M3, MU_PA_S),
                        v_meas[k])
            # the product's rotor: thrust-consistent inflow (weight = measured thrust for 'paper')
            T_, Q_, v_, _ = rotor.loads(V[k], omega[k], th, RHO_KG_M3, MU_PA_S, T[k])
            return float(T_), float(Q_), float(v_)
        theta[k] = brentq(lambda th: loads(th)[0] - T[k], math.radians(-15.0), math.radians(25.0),
                          xtol=1e-10)
        _, Q, vi[k] = loads(theta[k])
        cq[k] = coeff_q(Q, omega[k])
        # zero thrust in hover: v_i = 0 for every model, theta = 0 (symmetric section)
        cq0[k] = coeff_q(float(rotor.thrust_torque(0.0, omega[k], 0.0, RHO_KG_M3, MU_PA_S)[1]),
                         omega[k])
        if forward:
            Tf, Qf, _ = loads(math.radians(d["theta_075R_deg"][k]))
            ct_fwd[k] = Tf / (RHO_KG_M3 * A * tip_speed[k] ** 2)
            cq_fwd[k] = coeff_q(Qf, omega[k]) - cq0[k]
    out = dict(
        label=config.label, polar=polar_name, thrust=thrust, run=d["run"], lambda2=lam2,
        regime=regime_of(lam2),
        theta_deg=np.degrees(theta), theta_deg_measured=d["theta_075R_deg"],
        dCQ=cq - cq0, dCQ_measured=d["dCQ"],
        lambda1=vi / vh, lambda1_measured=d["lambda1_thrust"],
    )
    out["theta_error_deg"] = out["theta_deg"] - out["theta_deg_measured"]
    out["lambda1_error"] = out["lambda1"] - out["lambda1_measured"]
    out["dCQ_error"] = out["dCQ"] - out["dCQ_measured"]
    if forward:
        out.update(CT=ct_fwd, CT_measured=ct, CT_error_rel=ct_fwd / ct - 1.0, dCQ_forward=cq_fwd,
                   dCQ_forward_error=cq_fwd - d["dCQ"])
    out["regimes"] = regime_errors(out)
    return out


def _mae(a):
    a = a[np.isfinite(a)]
    return (float(np.mean(np.abs(a))) if a.size else math.nan), int(a.size)


def regime_errors(result: dict) -> list[dict]:
    """Mean |error| per lambda_2 regime: inverse lambda_1, theta (deg), delta C_Q; forward (when
    computed) C_T (relative) and delta C_Q."""
    rows = []
    for i, (name, _, _) in enumerate(REGIMES):
        m = result["regime"] == i
        row = dict(regime=name, n=int(m.sum()),
                   lambda1_mae=_mae(result["lambda1_error"][m])[0],
                   theta_mae_deg=_mae(result["theta_error_deg"][m])[0])
        row["dCQ_mae"], row["n_dCQ"] = _mae(result["dCQ_error"][m])
        if "CT_error_rel" in result:
            row["CT_mae_rel"] = _mae(result["CT_error_rel"][m])[0]
            row["dCQ_forward_mae"] = _mae(result["dCQ_forward_error"][m])[0]
        rows.append(row)
    return rows


def error_table(results: list[dict], forward: bool = False) -> str:
    """Markdown table of :func:`regime_errors` for several configurations: inverse cells
    lambda_1 / theta / delta C_Q, or (``forward``) C_T % / delta C_Q."""
    head = "| model | " + " | ".join(r["regime"] + f" (n={r['n']})" for r in results[0]["regimes"]) + " |"
    lines = [head, "| --- |" + " --- |" * len(REGIMES)]
    for res in results:
        if forward:
            cells = [f"{r['CT_mae_rel'] * 100:.1f} % / {r['dCQ_forward_mae'] * 1e6:.0f}e-6"
                     for r in res["regimes"]]
        else:
            cells = [f"{r['lambda1_mae']:.2f} / {r['theta_mae_deg']:.2f} deg / {r['dCQ_mae'] * 1e6:.0f}e-6"
                     for r in res["regimes"]]
        lines.append(f"| {res['label']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def band_configs(quick: bool = False) -> tuple:
    """The inflow configurations of the inflow band: :data:`DEFAULT_CONFIGS` with and without
    Wheatley's blade tip loss (12; ``"prandtl"`` needs a measured C_T and is left out); ``quick``:
    the paper model and the calibrated curve (the band's two ends for the GA design)."""
    if quick:
        return (ModelConfig("paper"), ModelConfig(inflow.CASTLES_GRAY_CALIBRATED))
    return all_configs(DEFAULT_CONFIGS, (None, "wheatley"))


def scenario_for(config: ModelConfig, scenario):
    """``scenario`` with the inflow model and options of ``config``."""
    return replace(scenario, inflow=config.inflow, tip_loss=config.tip_loss,
                   induced_power_factor=config.induced_power_factor, blade_tip_loss=config.blade_tip_loss)


def touchdown_band(design, scenario, configs=None, rtol: float = 1e-5) -> dict:
    """Touchdown speed (m/s) of ``design`` in ``scenario`` under every validated inflow
    configuration (default: :data:`DEFAULT_CONFIGS` with and without Wheatley's blade tip loss;
    ``"prandtl"`` needs a measured C_T and is left out): dict label -> speed, plus ``band``
    (min, max) over them.  The inflow model's uncertainty carried into the answer."""
    from ..simulation.descent import simulate_descent

    if configs is None:
        configs = band_configs()
    out = {}
    for c in configs:
        out[c.label] = float(simulate_descent(design, scenario_for(c, scenario), rtol=rtol).summary["touchdown_speed_m_s"])
    speeds = list(out.values())
    out["band"] = (min(speeds), max(speeds))
    return out


def committed_robust_optimum():
    """The robust optimum (N_b, R m, c m, theta deg) of the committed robust_design study
    (docs/results/robust_design.json of the checkout the package runs from), or None."""
    import json
    from pathlib import Path

    doc = Path(__file__).resolve().parents[3] / "docs" / "results" / "robust_design.json"
    if not doc.exists():
        return None
    return next((n["ours"] for n in json.loads(doc.read_text())["report"]["numbers"]
                 if n["quantity"] == "robust optimum N_b, R, c, theta"), None)
