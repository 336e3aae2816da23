"""The landing footprint: Monte Carlo over the wind and the dispersion factors, for the rotor and for a
parachute from the same deploy state, and the ellipses and probabilities a recovery engineer reads.

Uncertainty model (all variables independent; :class:`WindUncertainty`, :class:`Dispersion`)
--------------------------------------------------------------------------------------------
=====================  ==========================================  ==================================
variable               distribution (defaults)                     what it stands for
=====================  ==========================================  ==================================
wind speed at 10 m     normal, mean 8 m/s, sigma 25 % of the        the launch-day forecast of the
                       mean, clipped at 0                           surface wind and its error
wind direction         normal, mean 270 deg (from the west),        the forecast direction's error
                       sigma 20 deg, wrapped to [0, 360)
profile exponent       uniform on [0.10, 0.25] (power law,          the stability of the surface
                       w(h) = w_10 (h / 10 m)^alpha)                layer (Peterson & Hennessey 1978:
                                                                    0.1-0.4, 1/7 neutral)
pitch offset           uniform on [-0.25, +0.25] deg                as studies.robust.Uncertainty (the
atmosphere             'thesis' or 'isa', 1/2 each                  robust-design study's dispersion
temperature offset     uniform on [-15, +15] K                      factors; the parachute takes all
mass factor            uniform on [0.95, 1.05]                      but the pitch)
deployment time        uniform on [t0 - 0.5, t0 + 0.5] s
=====================  ==========================================  ==================================

The wind is one profile per descent (no gusts, no turn with height): the footprint is spread by what
the wind is, not by turbulence during one descent.

Ellipses (:func:`ellipses`): from the sample mean and covariance C of the landing points, the
k-sigma ellipse is the set (p - mean)^T C^-1 (p - mean) = k^2 (Mahalanobis distance k): semi-axes
k sqrt(lambda_i) along C's eigenvectors.  For a bivariate normal it holds 1 - exp(-k^2/2) of the
landings (39.3 %, 86.5 %, 98.9 % for k = 1, 2, 3); the fraction of the samples inside each is
reported beside it, since the landing points need not be normal.  :func:`probability_within`: the
fraction of landings within a radius of a point, with its Wilson 95 % interval (E. B. Wilson,
J. Am. Stat. Assoc. 22 (1927) 209-212).

Rotor: the compiled batch with one scenario per sample (:func:`autorotation.native.descent.batch_scenarios`),
or :func:`~autorotation.simulation.descent.simulate_descent` one by one where the compiled path is
not available.  Parachute: :func:`autorotation.simulation.parachute_descent.simulate_parachute_batch`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..physics.inflow import check_inflow_model
from ..physics.wind import WindProfile, power_law, wind_components
from .descent import Design, Scenario, _use_native, batch_landing_fields, simulate_descent
from .parachute_descent import simulate_parachute_batch

__all__ = ["WindUncertainty", "Dispersion", "sample", "rotor_footprint", "parachute_footprint", "ellipses",
           "probability_within", "NORMAL_FRACTION"]


def NORMAL_FRACTION(k):
    """The fraction of a bivariate normal inside its k-sigma (Mahalanobis k) ellipse, 1 - exp(-k^2/2)."""
    return 1.0 - math.exp(-0.5 * k * k)


@dataclass(frozen=True)
class WindUncertainty:
    """The wind's distributions (module docstring): speed (m/s at 10 m, relative sigma), direction
    (deg from, sigma deg), power-law exponent range."""

    speed_m_s: float = 8.0
    speed_sigma_fraction: float = 0.25
    direction_deg: float = 270.0
    direction_sigma_deg: float = 20.0
    alpha_range: tuple = (0.10, 0.25)

    def __post_init__(self):
        for name in ("speed_m_s", "speed_sigma_fraction", "direction_sigma_deg"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        if not 0.0 <= self.direction_deg <= 360.0:
            raise ValueError(f"direction_deg must lie in [0, 360], got {self.direction_deg!r}")
        lo, hi = self.alpha_range
        if not 0.0 <= lo <= hi <= 1.0:
            raise ValueError(f"alpha_range must satisfy 0 <= low <= high <= 1, got {self.alpha_range!r}")

    def describe(self) -> dict:
        return dict(speed_m_s=dict(distribution="normal, clipped at 0", mean=self.speed_m_s,
                                   sigma=self.speed_sigma_fraction * self.speed_m_s, height_m=10.0),
                    direction_from_deg=dict(distribution="normal, wrapped", mean=self.direction_deg,
                                            sigma=self.direction_sigma_deg),
                    alpha=dict(distribution="uniform", low=self.alpha_range[0], high=self.alpha_range[1],
                               profile="power law w(h) = w_10 (h/10 m)^alpha"))


@dataclass(frozen=True)
class Dispersion:
    """The dispersion factors of the robust-design study (studies.robust.Uncertainty is this class
    with the training set's corners): half-widths of uniform bands and the atmosphere models drawn
    from."""

    pitch_deg: float = 0.25
    atmospheres: tuple = ("thesis", "isa")
    temperature_K: float = 15.0
    mass_fraction: float = 0.05
    deploy_s: float = 0.5
    inflow_models: tuple = ()   # model-form uncertainty: inflow model names; () = the base's only

    def __post_init__(self):
        for name in ("pitch_deg", "temperature_K", "mass_fraction", "deploy_s"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        if self.mass_fraction >= 0.9:
            raise ValueError(f"mass_fraction must be < 0.9, got {self.mass_fraction!r}")
        if not self.atmospheres:
            raise ValueError("atmospheres must name at least one model")
        object.__setattr__(self, "inflow_models", tuple(self.inflow_models))
        for m in self.inflow_models:
            check_inflow_model(m)

    def describe(self, base: Scenario = Scenario()) -> dict:
        """The distributions as plain data (for the results JSON and the docs)."""
        return dict(
            pitch_offset_deg=dict(distribution="uniform", low=-self.pitch_deg, high=self.pitch_deg),
            atmosphere=dict(distribution="discrete uniform", values=list(self.atmospheres)),
            temperature_offset_K=dict(distribution="uniform", low=-self.temperature_K, high=self.temperature_K,
                                      convention="ISA+dT: pressure held, rho T/(T+dT)"),
            mass_factor=dict(distribution="uniform", low=1 - self.mass_fraction, high=1 + self.mass_fraction,
                             applies_to="total descending mass; rotor inertia nominal"),
            t_deploy_s=dict(distribution="uniform", low=base.t_deploy_s - self.deploy_s,
                            high=base.t_deploy_s + self.deploy_s),
            inflow_model=dict(distribution="discrete uniform (model form)",
                              values=list(self.inflow_models) or [base.inflow]),
            independent=True)

    def sample(self, n: int, seed: int, base: Scenario = Scenario()) -> dict:
        """n independent draws (plain Monte Carlo, numpy PCG64 seeded with ``seed``)."""
        n = int(n)
        if n < 1:
            raise ValueError(f"n must be >= 1, got {n}")
        rng = np.random.default_rng(seed)
        u = lambda half: rng.uniform(-half, half, n) if half > 0 else np.zeros(n)
        out = dict(dtheta_deg=u(self.pitch_deg),
                   atmosphere=np.asarray(self.atmospheres)[rng.integers(0, len(self.atmospheres), n)],
                   temperature_offset_K=u(self.temperature_K),
                   mass_factor=1.0 + u(self.mass_fraction),
                   t_deploy_s=base.t_deploy_s + u(self.deploy_s))
        out["t_deploy_s"] = np.maximum(out["t_deploy_s"], 0.0)
        if self.inflow_models:   # drawn after the others: their streams are those without it
            out["inflow"] = np.asarray(self.inflow_models)[rng.integers(0, len(self.inflow_models), n)]
        return out


def sample(n: int, seed: int, wind: WindUncertainty = WindUncertainty(), dispersion: Dispersion = Dispersion(),
           base: Scenario = Scenario()) -> dict:
    """n independent draws (numpy PCG64: the dispersion factors seeded with ``seed``, the wind with
    (seed, 20)): dict of (n,) arrays wind_speed_m_s,
    wind_direction_deg, alpha, dtheta_deg, atmosphere (names), temperature_offset_K, mass_factor,
    t_deploy_s."""
    out = dispersion.sample(n, seed, base)   # validates n; the wind from a stream of its own
    rng = np.random.default_rng([int(seed), 20])
    n = int(n)
    lo, hi = wind.alpha_range
    out.update(
        wind_speed_m_s=np.maximum(rng.normal(wind.speed_m_s, wind.speed_sigma_fraction * wind.speed_m_s, n), 0.0),
        wind_direction_deg=np.mod(rng.normal(wind.direction_deg, wind.direction_sigma_deg, n), 360.0),
        alpha=rng.uniform(lo, hi, n))
    return out


def _scenarios(samples: dict, base: Scenario) -> list:
    return [replace(base, wind=WindProfile("power_law", float(w), float(d), alpha=float(a)), atmosphere=str(atm),
                    temperature_offset_K=float(dT), mass_factor=float(mf), t_deploy_s=float(td)).validate()
            for w, d, a, atm, dT, mf, td in zip(samples["wind_speed_m_s"], samples["wind_direction_deg"],
                                                samples["alpha"], samples["atmosphere"],
                                                samples["temperature_offset_K"], samples["mass_factor"],
                                                samples["t_deploy_s"])]


def rotor_footprint(design: Design, samples: dict, base: Scenario = Scenario(), rtol: float = 1e-5,
                    threads: int | None = None, backend: str = "auto") -> dict:
    """The rotor's landings for the samples of :func:`sample`: dict of (n,) arrays landing_x_m,
    landing_y_m, drift_m, touchdown_time_s, touchdown_speed_m_s, touchdown_horizontal_speed_m_s."""
    scen = _scenarios(samples, base)
    n = len(scen)
    theta = design.theta_rad + np.radians(samples["dtheta_deg"])
    if _use_native(backend, design.nb, design.n_sections):
        from ..native import descent as native

        r = native.batch_scenarios(np.full(n, float(design.nb)), np.full(n, design.radius_m),
                                   np.full(n, design.chord_m), theta, scen, rtol, design.root_cutout_m,
                                   design.n_sections, base.inflow, threads)
        bad = np.flatnonzero(r["status"] != 0)
        if bad.size:
            raise RuntimeError(f"descent integration failed for {bad.size} sample(s), e.g. index {bad[0]}")
        out = dict(touchdown_time_s=r["touchdown_time_s"], touchdown_speed_m_s=r["touchdown_speed_m_s"])
        out.update(batch_landing_fields(r))
        return out
    rows = [simulate_descent(replace(design, theta_rad=float(th)), sc, rtol=rtol, output_dt=1.0,
                             backend="numpy").summary for th, sc in zip(theta, scen)]
    keys = ("touchdown_time_s", "touchdown_speed_m_s", "landing_x_m", "landing_y_m", "drift_m",
            "touchdown_horizontal_speed_m_s")
    return {k: np.array([s[k] for s in rows]) for k in keys}


def parachute_footprint(drag_area_m2: float, mass_kg: float, samples: dict, base: Scenario = Scenario(),
                        rtol: float = 1e-7, **options) -> dict:
    """The parachute's landings (canopy C_D S in m^2, ``mass_kg`` the stage with its parachute, scaled by
    each sample's mass factor) from the same deploy state and winds as :func:`rotor_footprint`;
    options (stats, integrator) go to :func:`~.parachute_descent.simulate_parachute_batch`."""
    w, d, a = samples["wind_speed_m_s"], samples["wind_direction_deg"], samples["alpha"]
    models = tuple(dict.fromkeys(str(m) for m in samples["atmosphere"]))
    index = np.array([models.index(str(m)) for m in samples["atmosphere"]])

    east, north = wind_components(1.0, d)   # per unit speed: the wind's components are linear in it
    last = {}

    def wind_uv(h, idx):
        if last.get("idx") is not idx:   # the same working set as the last call: its samples' data
            last.update(idx=idx, w=w[idx], a=a[idx], east=east[idx], north=north[idx])
        speed = power_law(h, last["w"], 10.0, last["a"])
        return speed * last["east"], speed * last["north"]

    st = base.stage
    return simulate_parachute_batch(drag_area_m2, mass_kg * samples["mass_factor"], wind_uv, base.h0_m, base.v0_m_s,
                                    samples["t_deploy_s"], st.drag_area_m2, st.crossflow_area_m2, base.vx0_m_s,
                                    base.vy0_m_s, models, index, samples["temperature_offset_K"], rtol=rtol,
                                    **options)


def ellipses(x, y, ks=(1, 2, 3)) -> dict:
    """The k-sigma ellipses of landing points (x, y) in m (module docstring): dict(center (2,),
    covariance (2, 2), and per k: semi_major_m, semi_minor_m, angle_deg (of the major axis,
    counter-clockwise from east), fraction_inside (of the samples), normal_fraction)."""
    p = np.column_stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)])
    if p.shape[0] < 3 or not np.all(np.isfinite(p)):
        raise ValueError("ellipses need at least 3 finite landing points")
    c = p.mean(axis=0)
    cov = np.cov(p, rowvar=False)
    lam, vec = np.linalg.eigh(cov)
    lam = np.maximum(lam, 0.0)
    d = p - c
    with np.errstate(divide="ignore", invalid="ignore"):
        m2 = np.einsum("ni,ij,nj->n", d, np.linalg.pinv(cov), d)
    out = dict(center=c, covariance=cov, ellipses=[])
    for k in ks:
        out["ellipses"].append(dict(k=k, semi_major_m=float(k * math.sqrt(lam[1])),
                                    semi_minor_m=float(k * math.sqrt(lam[0])),
                                    angle_deg=float(math.degrees(math.atan2(vec[1, 1], vec[0, 1]))),
                                    fraction_inside=float(np.mean(m2 <= k * k)),
                                    normal_fraction=NORMAL_FRACTION(k)))
    return out


def ellipse_outline(center, covariance, k, n=181):
    """(x, y) arrays in m of the k-sigma ellipse's outline (for plots)."""
    lam, vec = np.linalg.eigh(np.asarray(covariance, dtype=float))
    t = np.linspace(0.0, 2.0 * math.pi, n)
    circle = np.vstack([np.cos(t), np.sin(t)]) * (k * np.sqrt(np.maximum(lam, 0.0)))[:, None]
    pts = vec @ circle
    return center[0] + pts[0], center[1] + pts[1]


def probability_within(x, y, radius_m: float, center=None, z: float = 1.96) -> dict:
    """The fraction of landings within ``radius_m`` of ``center`` (default: the mean landing point),
    with its Wilson interval at z (1.96: 95 %)."""
    if not (np.isfinite(radius_m) and radius_m > 0):
        raise ValueError(f"radius_m must be > 0 m, got {radius_m!r}")
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    c = (float(np.mean(x)), float(np.mean(y))) if center is None else (float(center[0]), float(center[1]))
    inside = np.hypot(x - c[0], y - c[1]) <= radius_m
    n, k = inside.size, int(inside.sum())
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return dict(probability=p, ci_low=max(0.0, mid - half), ci_high=min(1.0, mid + half), n=n,
                radius_m=float(radius_m), center=c)
