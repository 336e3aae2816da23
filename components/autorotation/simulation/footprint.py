"""The landing footprint: Monte Carlo over the wind and the dispersion factors, for the rotor and for a
parachute from the same deploy state, and the ellipses and probabilities a recovery engineer reads.

Uncertainty model (all variables independent; :class:`WindUncertainty`, :class:`Dispersion`)
--------------------------------------------------------------------------------------------
Every draw is applied on top of the base scenario (:func:`scenario_of`, the one place): a field that
no distribution names keeps the base's value (its start state, mass, stage, inflow, wind, ...).

=====================  ==========================================  ==================================
variable               distribution (defaults)                     applied to the base
=====================  ==========================================  ==================================
wind speed             normal, mean 8 m/s, sigma 25 % of the        replaces base.wind: constant with
                       mean, clipped at 0                           height (``profile="constant"``,
                                                                    default) or at 10 m of a power law
wind direction         normal, mean 270 deg (from the west),        (``profile="power_law"``); no
                       sigma 20 deg, wrapped to [0, 360)            WindUncertainty: base.wind kept
profile exponent       power_law only: uniform on [0.10, 0.25]      w(h) = w_10 (h / 10 m)^alpha
                       (Peterson & Hennessey 1978: 0.1-0.4)
pitch offset           uniform on [-0.25, +0.25] deg                added to the design's pitch
atmosphere             the base's; or drawn from ``atmospheres``    replaces base.atmosphere only
                       (discrete uniform) if the dispersion names   when named
                       some (the robust study: 'thesis', 'isa')
temperature offset     uniform on [-15, +15] K                      added to base.temperature_offset_K
mass factor            uniform on [0.95, 1.05]                      multiplies base.mass_factor (and
                                                                    so base.total_mass_kg if given)
deployment time        uniform on [-0.5, +0.5] s                    added to base.t_deploy_s, >= 0
inflow model           none; or drawn from ``inflow_models``        replaces base.inflow when named
=====================  ==========================================  ==================================

The parachute takes all but the pitch (its mass: the ``mass_kg`` given x base.mass_factor x the
sample's factor).  The wind is one profile per descent (no gusts, no turn with height): the
footprint is spread by what the wind is, not by turbulence during one descent.

Ellipses (:func:`ellipses`): from the sample mean and covariance C of the landing points, the
k-sigma ellipse is the set (p - mean)^T C^-1 (p - mean) = k^2 (Mahalanobis distance k): semi-axes
k sqrt(lambda_i) along C's eigenvectors.  For a bivariate normal it holds 1 - exp(-k^2/2) of the
landings (39.3 %, 86.5 %, 98.9 % for k = 1, 2, 3); the fraction of the samples inside each is
reported beside it, since the landing points need not be normal.  :func:`probability_within`: the
fraction of landings within a radius of a point, with its Wilson 95 % interval (E. B. Wilson,
J. Am. Stat. Assoc. 22 (1927) 209-212).

Rotor: the compiled batch with one scenario per sample (:func:`autorotation.native.descent.batch_scenarios`),
or :func:`~autorotation.simulation.landing.rotor_landing` one by one where the compiled path is
not available and always in six degrees of freedom (``base.dof == 6``: the 6-DOF descent per sample,
the attitude-diverged samples reported where they left the model's range).  Parachute: :func:`autorotation.simulation.parachute_descent.simulate_parachute_batch`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..physics.atmosphere import MODELS as ATMOSPHERE_MODELS
from ..physics.inflow import check_inflow_model
from ..physics.wind import WindProfile, power_law, wind_components
from .descent import Design, Scenario, _use_native, batch_landing_fields
from .flags import quiet
from .landing import DIVERGED_KEYS, LANDING_KEYS, rotor_landing
from .parachute_descent import simulate_parachute_batch

__all__ = ["WindUncertainty", "Dispersion", "sample", "applied", "scenario_of", "rotor_footprint",
           "footprint_stats", "parachute_footprint", "ellipses", "probability_within", "NORMAL_FRACTION"]


def NORMAL_FRACTION(k):
    """The fraction of a bivariate normal inside its k-sigma (Mahalanobis k) ellipse, 1 - exp(-k^2/2)."""
    return 1.0 - math.exp(-0.5 * k * k)


WIND_PROFILES = ("constant", "power_law")   # WindUncertainty.profile
DEFAULT_ALPHA_RANGE = (0.10, 0.25)


@dataclass(frozen=True)
class WindUncertainty:
    """The wind's distributions (module docstring): speed (m/s, relative sigma), direction (deg from,
    sigma deg) and the profile: ``"constant"`` (default: ``speed_m_s`` at every height) or
    ``"power_law"`` (``speed_m_s`` at 10 m, w(h) = w_10 (h / 10 m)^alpha with alpha uniform on
    ``alpha_range``, default (0.10, 0.25); an ``alpha_range`` needs ``profile="power_law"``)."""

    speed_m_s: float = 8.0
    speed_sigma_fraction: float = 0.25
    direction_deg: float = 270.0
    direction_sigma_deg: float = 20.0
    profile: str = "constant"
    alpha_range: tuple | None = None

    def __post_init__(self):
        for name in ("speed_m_s", "speed_sigma_fraction", "direction_sigma_deg"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        if not 0.0 <= self.direction_deg <= 360.0:
            raise ValueError(f"direction_deg must lie in [0, 360], got {self.direction_deg!r}")
        if self.profile not in WIND_PROFILES:
            raise ValueError(f"profile must be one of {WIND_PROFILES}, got {self.profile!r}")
        if self.profile == "constant":
            if self.alpha_range is not None:
                raise ValueError(f"alpha_range {self.alpha_range!r} needs profile='power_law' (the default "
                                 "profile is constant with height)")
            return
        if self.alpha_range is None:
            object.__setattr__(self, "alpha_range", DEFAULT_ALPHA_RANGE)
        lo, hi = self.alpha_range
        if not 0.0 <= lo <= hi <= 1.0:
            raise ValueError(f"alpha_range must satisfy 0 <= low <= high <= 1, got {self.alpha_range!r}")

    def describe(self) -> dict:
        power = self.profile == "power_law"
        out = dict(speed_m_s=dict(distribution="normal, clipped at 0", mean=self.speed_m_s,
                                  sigma=self.speed_sigma_fraction * self.speed_m_s,
                                  height_m=10.0 if power else "every height (constant profile)"),
                   direction_from_deg=dict(distribution="normal, wrapped", mean=self.direction_deg,
                                           sigma=self.direction_sigma_deg),
                   profile=self.profile)
        if power:
            out["alpha"] = dict(distribution="uniform", low=self.alpha_range[0], high=self.alpha_range[1],
                                profile="power law w(h) = w_10 (h/10 m)^alpha")
        return out


@dataclass(frozen=True)
class Dispersion:
    """The dispersion factors of the robust-design study (studies.robust.Uncertainty is this class
    with the training set's corners and its atmospheres): half-widths of uniform bands, applied on
    top of the base scenario (module docstring, :func:`scenario_of`); ``atmospheres`` and
    ``inflow_models`` the models drawn from, () (default): the base's only."""

    pitch_deg: float = 0.25
    atmospheres: tuple = ()     # () = the base's atmosphere only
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
        object.__setattr__(self, "atmospheres", tuple(self.atmospheres))
        for m in self.atmospheres:
            if m not in ATMOSPHERE_MODELS:
                raise ValueError(f"atmospheres: {m!r} is not one of {ATMOSPHERE_MODELS}")
        object.__setattr__(self, "inflow_models", tuple(self.inflow_models))
        for m in self.inflow_models:
            check_inflow_model(m)

    def describe(self, base: Scenario = Scenario()) -> dict:
        """The distributions as plain data (for the results JSON and the docs), applied to ``base``."""
        return dict(
            pitch_offset_deg=dict(distribution="uniform", low=-self.pitch_deg, high=self.pitch_deg),
            atmosphere=dict(distribution="discrete uniform", values=list(self.atmospheres or [base.atmosphere])),
            temperature_offset_K=dict(distribution="uniform", low=base.temperature_offset_K - self.temperature_K,
                                      high=base.temperature_offset_K + self.temperature_K,
                                      convention="ISA+dT: pressure held, rho T/(T+dT)"),
            mass_factor=dict(distribution="uniform", low=base.mass_factor * (1 - self.mass_fraction),
                             high=base.mass_factor * (1 + self.mass_fraction),
                             applies_to="total descending mass; rotor inertia nominal"),
            t_deploy_s=dict(distribution="uniform, clipped at 0", low=base.t_deploy_s - self.deploy_s,
                            high=base.t_deploy_s + self.deploy_s),
            inflow_model=dict(distribution="discrete uniform (model form)",
                              values=list(self.inflow_models) or [base.inflow]),
            independent=True)

    def sample(self, n: int, seed: int, base: Scenario = Scenario()) -> dict:
        """n independent draws (plain Monte Carlo, numpy PCG64 seeded with ``seed``): dict of (n,)
        arrays dtheta_deg, temperature_offset_K (the offset added to the base's), mass_factor (the
        factor on the base's), dt_deploy_s (added to the base's t_deploy_s) and t_deploy_s (= that for
        ``base``), atmosphere and inflow (names) only if drawn (:func:`scenario_of` applies them)."""
        n = int(n)
        if n < 1:
            raise ValueError(f"n must be >= 1, got {n}")
        rng = np.random.default_rng(seed)
        u = lambda half: rng.uniform(-half, half, n) if half > 0 else np.zeros(n)
        out = dict(dtheta_deg=u(self.pitch_deg))
        if self.atmospheres:
            out["atmosphere"] = np.asarray(self.atmospheres)[rng.integers(0, len(self.atmospheres), n)]
        out.update(temperature_offset_K=u(self.temperature_K), mass_factor=1.0 + u(self.mass_fraction),
                   dt_deploy_s=u(self.deploy_s))
        out["t_deploy_s"] = np.maximum(base.t_deploy_s + out["dt_deploy_s"], 0.0)
        if self.inflow_models:   # drawn after the others: their streams are those without it
            out["inflow"] = np.asarray(self.inflow_models)[rng.integers(0, len(self.inflow_models), n)]
        return out


def sample(n: int, seed: int, wind: WindUncertainty | None = WindUncertainty(),
           dispersion: Dispersion = Dispersion(), base: Scenario = Scenario()) -> dict:
    """n independent draws (numpy PCG64: the dispersion factors seeded with ``seed``, the wind with
    (seed, 20)): the dict of :meth:`Dispersion.sample` and wind_speed_m_s, wind_direction_deg and,
    for a power law, alpha ((n,) arrays); ``wind`` None: no wind draws (each descent keeps the
    base's wind)."""
    out = dispersion.sample(n, seed, base)   # validates n; the wind from a stream of its own
    if wind is None:
        return out
    rng = np.random.default_rng([int(seed), 20])
    n = int(n)
    out.update(
        wind_speed_m_s=np.maximum(rng.normal(wind.speed_m_s, wind.speed_sigma_fraction * wind.speed_m_s, n), 0.0),
        wind_direction_deg=np.mod(rng.normal(wind.direction_deg, wind.direction_sigma_deg, n), 360.0))
    if wind.profile == "power_law":
        out["alpha"] = rng.uniform(*wind.alpha_range, n)
    return out


def applied(samples: dict, base: Scenario) -> dict:
    """The samples applied on top of ``base`` (module docstring), as (n,) arrays: atmosphere (names),
    temperature_offset_K, mass_factor, t_deploy_s and, if drawn, inflow; the one place the rule lives
    (:func:`scenario_of`, the parachute's batch)."""
    n = len(samples["dtheta_deg"])
    dt = (np.asarray(samples["dt_deploy_s"], float) if "dt_deploy_s" in samples
          else np.asarray(samples["t_deploy_s"], float) - Scenario.t_deploy_s)   # absolute times of a default base
    out = dict(atmosphere=np.asarray(samples["atmosphere"]) if "atmosphere" in samples
               else np.full(n, base.atmosphere),
               temperature_offset_K=base.temperature_offset_K + np.asarray(samples["temperature_offset_K"], float),
               mass_factor=base.mass_factor * np.asarray(samples["mass_factor"], float),
               t_deploy_s=np.maximum(base.t_deploy_s + dt, 0.0))
    if "inflow" in samples:
        out["inflow"] = np.asarray(samples["inflow"])
    return out


def wind_of(samples: dict, j: int, base: Scenario):
    """The WindProfile of sample j: constant, or a power law if the samples have an alpha; base.wind
    if the samples have no wind."""
    if "wind_speed_m_s" not in samples:
        return base.wind
    w, d = float(samples["wind_speed_m_s"][j]), float(samples["wind_direction_deg"][j])
    if "alpha" in samples:
        return WindProfile("power_law", w, d, alpha=float(samples["alpha"][j]))
    return WindProfile("constant", w, d)


def scenario_of(base: Scenario, samples: dict, j: int, columns: dict | None = None) -> Scenario:
    """The validated Scenario of sample ``j`` on top of ``base`` (everything but the pitch offset;
    module docstring): ``columns`` the :func:`applied` arrays if already computed."""
    c = applied(samples, base) if columns is None else columns
    sc = replace(base, atmosphere=str(c["atmosphere"][j]), temperature_offset_K=float(c["temperature_offset_K"][j]),
                 mass_factor=float(c["mass_factor"][j]), t_deploy_s=float(c["t_deploy_s"][j]),
                 wind=wind_of(samples, j, base))
    return (replace(sc, inflow=str(c["inflow"][j])) if "inflow" in c else sc).validate()


def _scenarios(samples: dict, base: Scenario) -> list:
    c = applied(samples, base)
    return [scenario_of(base, samples, j, c) for j in range(len(samples["dtheta_deg"]))]


def rotor_footprint(design: Design, samples: dict, base: Scenario = Scenario(), rtol: float = 1e-5,
                    threads: int | None = None, backend: str = "auto", **six_dof_kw) -> dict:
    """The rotor's landings for the samples of :func:`sample`, each applied on top of ``base``
    (:func:`scenario_of`: the wind replaced if sampled, the pitch offset added to the design's, the
    temperature offset and deployment time added to the base's, the mass factor multiplying the
    base's, the atmosphere and inflow model replaced only if drawn; all else the base's): dict of
    (n,) arrays landing_x_m, landing_y_m, drift_m, touchdown_time_s, touchdown_speed_m_s,
    touchdown_horizontal_speed_m_s.

    ``base.dof == 6``: each sample through the six-degree-of-freedom descent
    (:func:`~autorotation.simulation.landing.rotor_landing`, the same function as the trade's and
    the wind study's; ``six_dof_kw``: hub, flap, ... of the 6-DOF), with attitude_diverged (bool),
    max_tilt_deg and, for the samples that left the model's attitude range, where they did
    (diverged_time_s, diverged_height_m, diverged_x_m, diverged_y_m, diverged_horizontal_speed_m_s;
    NaN for the others); those have no landing point (NaN in the landing fields).
    :func:`footprint_stats` summarises either."""
    scen = _scenarios(samples, base)
    n = len(scen)
    theta = design.theta_rad + np.radians(samples["dtheta_deg"])
    if base.dof == 3 and _use_native(backend, design.nb, design.n_sections):
        from ..native import descent as native

        out = {}
        for inflow in dict.fromkeys(sc.inflow for sc in scen):   # one compiled batch per inflow model
            idx = np.array([j for j, sc in enumerate(scen) if sc.inflow == inflow])
            r = native.batch_scenarios(np.full(idx.size, float(design.nb)), np.full(idx.size, design.radius_m),
                                       np.full(idx.size, design.chord_m), theta[idx], [scen[j] for j in idx], rtol,
                                       design.root_cutout_m, design.n_sections, inflow, threads)
            bad = np.flatnonzero(r["status"] != 0)
            if bad.size:
                raise RuntimeError(f"descent integration failed for {bad.size} sample(s), e.g. index {idx[bad[0]]}")
            part = dict(touchdown_time_s=r["touchdown_time_s"], touchdown_speed_m_s=r["touchdown_speed_m_s"],
                        **batch_landing_fields(r))
            for k, v in part.items():
                out.setdefault(k, np.empty(n))[idx] = v
        return out
    six = base.dof == 6
    land = lambda th, sc: rotor_landing(replace(design, theta_rad=float(th)), sc, rtol=rtol,
                                        backend="numpy" if not six else backend, **six_dof_kw)
    with quiet():   # a Monte Carlo: the flags are no business of each sample's
        if six and backend != "numpy" and n > 1:   # the compiled 6-DOF: its C releases the GIL
            from concurrent.futures import ThreadPoolExecutor
            from ..native.descent import default_threads
            with ThreadPoolExecutor(threads or default_threads()) as pool:   # a kernel per thread
                rows = list(pool.map(land, theta, scen))
        else:
            rows = [land(th, sc) for th, sc in zip(theta, scen)]
    keys = LANDING_KEYS + (("max_tilt_deg",) + DIVERGED_KEYS if six else ())
    out = {k: np.array([r[k] for r in rows], dtype=float) for k in keys}
    if six:
        out["attitude_diverged"] = np.array([r["attitude_diverged"] for r in rows], dtype=bool)
    return out


def footprint_stats(r: dict) -> dict:
    """Summary numbers of a footprint (:func:`rotor_footprint` or :func:`parachute_footprint`):
    n, the landed count and the diverged fraction (6-DOF; 0 otherwise), the mean landing point (m),
    the median and 95th-percentile drift (m), the mean and maximum vertical and horizontal
    touchdown speeds (m/s) over the landed samples, and for the diverged ones the mean height and
    time at which they left the model's range (NaN if none)."""
    n = len(r["landing_x_m"])
    div = np.asarray(r.get("attitude_diverged", np.zeros(n, bool)), dtype=bool)
    ok = ~div & np.isfinite(np.asarray(r["landing_x_m"], dtype=float))
    f = lambda fn, k, m=ok: float(fn(np.asarray(r[k], dtype=float)[m])) if np.any(m) else math.nan
    out = dict(n=n, n_landed=int(ok.sum()), diverged_fraction=float(div.mean()) if n else 0.0,
               mean_landing_x_m=f(np.mean, "landing_x_m"), mean_landing_y_m=f(np.mean, "landing_y_m"),
               drift_median_m=f(np.median, "drift_m"),
               drift_p95_m=f(lambda a: np.percentile(a, 95), "drift_m"),
               touchdown_speed_mean_m_s=f(np.mean, "touchdown_speed_m_s"),
               touchdown_speed_max_m_s=f(np.max, "touchdown_speed_m_s"),
               touchdown_horizontal_speed_mean_m_s=f(np.mean, "touchdown_horizontal_speed_m_s"),
               touchdown_horizontal_speed_max_m_s=f(np.max, "touchdown_horizontal_speed_m_s"))
    has = "diverged_height_m" in r
    out.update(diverged_height_mean_m=f(np.mean, "diverged_height_m", div) if has else math.nan,
               diverged_time_mean_s=f(np.mean, "diverged_time_s", div) if has else math.nan)
    return out


def parachute_footprint(drag_area_m2: float, mass_kg: float, samples: dict, base: Scenario = Scenario(),
                        rtol: float = 1e-7, **options) -> dict:
    """The parachute's landings (canopy C_D S in m^2, ``mass_kg`` the stage with its parachute) from
    the same deploy state and winds as :func:`rotor_footprint`, the samples applied on top of
    ``base`` as there (:func:`applied`): the mass ``mass_kg`` x base.mass_factor x the sample's factor,
    the base's start state (h0, v0, vx0, vy0) and stage, its wind if the samples have none; options
    (stats, integrator) go to :func:`~.parachute_descent.simulate_parachute_batch`."""
    c = applied(samples, base)
    models = tuple(dict.fromkeys(str(m) for m in c["atmosphere"]))
    index = np.array([models.index(str(m)) for m in c["atmosphere"]])
    wind_uv = _sampled_wind(samples, base)
    st = base.stage
    return simulate_parachute_batch(drag_area_m2, mass_kg * c["mass_factor"], wind_uv, base.h0_m, base.v0_m_s,
                                    c["t_deploy_s"], st.drag_area_m2, st.crossflow_area_m2, base.vx0_m_s,
                                    base.vy0_m_s, models, index, c["temperature_offset_K"], rtol=rtol, **options)


def _sampled_wind(samples: dict, base: Scenario):
    """wind_uv(h, idx) of the parachute batch: each sample's wind (:func:`wind_of`), vectorised."""
    if "wind_speed_m_s" not in samples:
        def base_wind(h, idx):
            if base.wind is None:
                return 0.0 * h, 0.0 * h
            return base.wind.velocity(np.maximum(h, 0.0))
        return base_wind
    w, d = samples["wind_speed_m_s"], samples["wind_direction_deg"]
    a = samples.get("alpha")
    east, north = wind_components(1.0, d)   # per unit speed: the wind's components are linear in it
    last = {}

    def wind_uv(h, idx):
        if last.get("idx") is not idx:   # the same working set as the last call: its samples' data
            last.update(idx=idx, w=w[idx], a=None if a is None else a[idx], east=east[idx], north=north[idx])
        speed = last["w"] + 0.0 * h if last["a"] is None else power_law(h, last["w"], 10.0, last["a"])
        return speed * last["east"], speed * last["north"]
    return wind_uv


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
