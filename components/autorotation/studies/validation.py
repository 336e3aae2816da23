"""Validation of the inflow models against NACA TN-2474 (Castles & Gray 1951, 6-ft rotor, 1200 rpm).

Data: ``physics/data/validation/castles_gray_tn2474_6ft_1200rpm.csv`` (the report's Table I,
provenance in ``SOURCE.md`` beside it).  The rotor: 3 blades, R = 0.914 m, c = 0.0479 m, root
cut-out 0.155 m, untwisted, NACA 0015, tested in vertical descent at sea level.

For every run point (descent rate V/(Omega R) and thrust coefficient C_T), each inflow model is
asked for the collective pitch that gives the measured thrust at the measured descent rate:

* thrust: T = rho A (Omega R)^2 C_T with C_T from the report's own lambda_2 = V/v_h,
  C_T = 2 (V/(Omega R) / lambda_2)^2 (the thrust the report used to normalise; it differs from
  the nominal C_T by up to ~4 %), the nominal C_T in hover (lambda_2 = 0);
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
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..physics import inflow
from ..physics.polars import PACKAGED_POLARS, Polar, packaged_polar  # noqa: F401 (re-exported)
from ..physics.rotor import Rotor, RotorGeometry

DATA = "data/validation/castles_gray_tn2474_6ft_1200rpm.csv"
RHO_KG_M3 = 1.225
MU_PA_S = 1.789e-5
ROTOR = dict(nb=3, radius_m=0.914, chord_m=0.0479, root_cutout_m=0.155)
DEFAULT_POLAR = "naca0015"   # the TN-2474 rotor's section
REGIMES = (("lambda2 < 1.7", 0.0, 1.7), ("1.7 <= lambda2 < 2.0", 1.7, 2.0),
           ("lambda2 >= 2.0", 2.0, math.inf))


@dataclass(frozen=True)
class ModelConfig:
    """An inflow configuration to validate: model name and options."""

    inflow: str = "momentum"
    tip_loss: bool = False
    induced_power_factor: float = 1.0

    @property
    def label(self) -> str:
        s = "measured lambda_1 imposed" if self.inflow == "measured" else self.inflow
        if self.tip_loss:
            s += " + tip loss"
        if self.induced_power_factor != 1.0:
            s += f", kappa {self.induced_power_factor:g}"
        return s


REFERENCE_CONFIG = ModelConfig("measured")
DEFAULT_CONFIGS = (ModelConfig("paper"), ModelConfig("momentum"), ModelConfig("johnson"),
                   ModelConfig("johnson", tip_loss=True),
                   ModelConfig("johnson", tip_loss=True, induced_power_factor=1.15))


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


def compare(config: ModelConfig, n_sections: int = 40, polar: str | Polar = DEFAULT_POLAR) -> dict:
    """Model vs measurement at every TN-2474 point: arrays theta_deg, dCQ, lambda1 (model and
    measured), their errors, the regime index, plus the per-regime mean absolute errors.
    polar: a name of :data:`~autorotation.physics.polars.PACKAGED_POLARS` or a Polar."""
    from scipy.optimize import brentq

    polar_name = polar if isinstance(polar, str) else "custom"
    if isinstance(polar, str):
        polar = packaged_polar(polar)
    d = load_points()
    geom = RotorGeometry.create(n_sections=n_sections, **ROTOR)
    rotor = Rotor(geom, "momentum" if config.inflow == "measured" else config.inflow, polar=polar,
                  tip_loss=config.tip_loss,
                  induced_power_factor=config.induced_power_factor)
    R, A = ROTOR["radius_m"], float(geom.disk_area_m2)
    omega = d["rpm"] * 2.0 * math.pi / 60.0
    tip_speed = omega * R
    mu_adv = d["V_over_OmegaR"]
    lam2 = d["lambda2"]
    ct = np.where(lam2 > 0, 2.0 * (mu_adv / np.where(lam2 > 0, lam2, 1.0)) ** 2, d["CT_nominal"])
    T = RHO_KG_M3 * A * tip_speed ** 2 * ct
    V = mu_adv * tip_speed
    vh = inflow.hover_induced_velocity(T, RHO_KG_M3, A)
    v_meas = d["lambda1_thrust"] * vh

    def coeff_q(Q, w):
        return -Q / (RHO_KG_M3 * A * (w * R) ** 2 * R)   # shaft torque: -Q (our Q drives the rotor)

    theta = np.empty_like(V)
    cq = np.empty_like(V)
    cq0 = np.empty_like(V)
    vi = np.empty_like(V)
    measured = config.inflow == "measured"
    for k in range(V.size):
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
    v_i = vi
    out = dict(
        label=config.label, polar=polar_name, run=d["run"], lambda2=lam2, regime=regime_of(lam2),
        theta_deg=np.degrees(theta), theta_deg_measured=d["theta_075R_deg"],
        dCQ=cq - cq0, dCQ_measured=d["dCQ"],
        lambda1=v_i / vh, lambda1_measured=d["lambda1_thrust"],
    )
    out["theta_error_deg"] = out["theta_deg"] - out["theta_deg_measured"]
    out["lambda1_error"] = out["lambda1"] - out["lambda1_measured"]
    out["dCQ_error"] = out["dCQ"] - out["dCQ_measured"]
    out["regimes"] = regime_errors(out)
    return out


def regime_errors(result: dict) -> list[dict]:
    """Mean |error| of lambda_1, theta (deg) and delta C_Q per lambda_2 regime."""
    rows = []
    for i, (name, _, _) in enumerate(REGIMES):
        m = result["regime"] == i
        dq = result["dCQ_error"][m]
        dq = dq[np.isfinite(dq)]
        rows.append(dict(regime=name, n=int(m.sum()),
                         lambda1_mae=float(np.mean(np.abs(result["lambda1_error"][m]))),
                         theta_mae_deg=float(np.mean(np.abs(result["theta_error_deg"][m]))),
                         dCQ_mae=float(np.mean(np.abs(dq))) if dq.size else math.nan,
                         n_dCQ=int(dq.size)))
    return rows


def error_table(results: list[dict]) -> str:
    """Markdown table of :func:`regime_errors` for several configurations."""
    head = "| model | " + " | ".join(r["regime"] + f" (n={r['n']})" for r in results[0]["regimes"]) + " |"
    lines = [head, "| --- |" + " --- |" * len(REGIMES)]
    for res in results:
        cells = [f"{r['lambda1_mae']:.2f} / {r['theta_mae_deg']:.2f} deg / {r['dCQ_mae'] * 1e6:.0f}e-6"
                 for r in res["regimes"]]
        lines.append(f"| {res['label']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
