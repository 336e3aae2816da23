"""The closed-loop flare study's cases and analyses (studies/closed_loop_flare.ipynb,
build_tools/benchmark_closed_loop.py): the error sources one at a time, the variance ranking of
the sources, the sensor grade a target p95 needs, the p95 per inflow model.

One at a time (:func:`error_sources`): each source alone at its nominal size on an otherwise
perfect loop (true state or error-free sensors, ideal servo, no dispersion), the same seed for
every case, each factor from its own random stream (:mod:`autorotation.control.closed_loop.dispersion`),
so the cases compare like with like.  The variance ranking (:func:`variance_ranking`) takes each
source's touchdown-speed variance alone, less the variance of the case it is added to, as its
share of the sum over the sources: the first-order (additive) variance decomposition of
one-at-a-time designs (Saltelli et al., "Global Sensitivity Analysis: The Primer", Wiley 2008,
section 1.2.3: for an additive model the one-at-a-time variances sum to the total); the
interactions are what the sum misses against the all-sources run (``interaction_share``).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..control.closed_loop import actuator as act
from ..control.closed_loop import dispersion as dsp
from ..control.closed_loop import sensors as sen

INFLOW_MODELS = ("paper", "momentum", "johnson")
NONE_LABEL = "none (true state)"
ESTIMATOR_LABEL = "estimator (error-free sensors)"
ALL_LABEL = "all nominal sources"
INFLOW_LABEL = "inflow model (paper, momentum, johnson)"


def error_sources(inflow: bool = True) -> dict:
    """label -> dict(sensors=, actuator=, dispersion=, base=): the loop with that error source
    alone at its nominal size (module docstring); ``base`` names the case it is added to (the
    sensor errors to the estimator with error-free sensors, the others to the true-state loop).
    ``inflow``: include the inflow model's model-form factor (12x dearer per sample)."""
    zero_s = sen.NOMINAL.scaled(0.0)
    none = dict(actuator=act.IDEAL, dispersion=dsp.NONE)
    N, D = sen.NOMINAL, dsp.NOMINAL
    cases = {NONE_LABEL: dict(sensors=sen.PERFECT, **none, base=None),
             ESTIMATOR_LABEL: dict(sensors=zero_s, **none, base=NONE_LABEL)}
    sensor_fields = {"altimeter noise": "alt_noise_m", "altimeter bias": "alt_bias_m",
                     "altimeter latency": "alt_latency_s", "altimeter dropouts": "alt_dropout",
                     "accelerometer noise": "accel_noise_density", "accelerometer bias": "accel_bias_m_s2"}
    for label, f in sensor_fields.items():
        cases[label] = dict(sensors=replace(zero_s, **{f: getattr(N, f)}), **none, base=ESTIMATOR_LABEL)
    cases["servo (rate, bandwidth, deadband)"] = dict(sensors=sen.PERFECT, actuator=replace(act.NOMINAL, rigging_deg=0.0),
                                                      dispersion=dsp.NONE, base=NONE_LABEL)
    disp_fields = {"mass": ("mass_fraction",), "temperature": ("temperature_K",), "rigging": ("rigging_deg",),
                   "trigger height": ("trigger_m",), "vertical gust": ("gust_m_s",), "vortex ring state": ("vrs_sigma",)}
    if inflow:
        disp_fields[INFLOW_LABEL] = ("inflow_models",)
    for label, (f,) in disp_fields.items():
        value = INFLOW_MODELS if f == "inflow_models" else getattr(D, f)
        cases[label] = dict(sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=replace(dsp.NONE, **{f: value}),
                            base=NONE_LABEL, in_all=f != "inflow_models")
    cases[ALL_LABEL] = dict(sensors=sen.NOMINAL, actuator=act.NOMINAL, dispersion=D, base=None)
    return cases


def variance_ranking(v_by_case: dict, cases: dict) -> dict:
    """The sources' shares of the touchdown-speed variance (module docstring): ``v_by_case`` maps
    each label of ``cases`` (:func:`error_sources`) to its samples' touchdown speeds (m/s).
    Returns dict(shares={label: share}, ranked=[labels, largest first], sum_variance_m2_s2,
    all_variance_m2_s2, interaction_share = 1 - (sum over the sources the all-sources case holds,
    not the inflow model) / all: the part no single source explains; None without that case)."""
    var = {k: float(np.var(np.asarray(v, dtype=float))) for k, v in v_by_case.items()}
    own = {k: max(var[k] - (var[c["base"]] if c["base"] in var else 0.0), 0.0)
           for k, c in cases.items() if k in var and c["base"] is not None}
    total = sum(own.values())
    shares = {k: (x / total if total > 0.0 else 0.0) for k, x in own.items()}
    all_var = var.get(ALL_LABEL)
    in_all = sum(x for k, x in own.items() if cases[k].get("in_all", True))
    return dict(shares=shares, ranked=sorted(shares, key=shares.get, reverse=True), sum_variance_m2_s2=total,
                all_variance_m2_s2=all_var,
                interaction_share=None if not all_var else 1.0 - in_all / all_var)


def grade_for_p95(grades, p95_m_s, target_m_s):
    """The largest sensor grade G (every sensor error x G) whose p95 touchdown speed is within
    ``target_m_s``, by linear interpolation of p95 against G between the scanned grades (p95
    taken as rising with G); None if even the lowest grade misses the target, ``inf``-free: the
    largest scanned grade if every grade meets it (then the answer is ">= that grade")."""
    g = np.asarray(grades, dtype=float)
    p = np.asarray(p95_m_s, dtype=float)
    order = np.argsort(g)
    g, p = g[order], p[order]
    if p[0] > target_m_s:
        return None
    for i in range(1, g.size):
        if p[i] > target_m_s:
            return float(g[i - 1] + (target_m_s - p[i - 1]) * (g[i] - g[i - 1]) / (p[i] - p[i - 1]))
    return float(g[-1])


def p95_by_model(v_td_m_s, models) -> dict:
    """p95 touchdown speed (m/s) of the samples of each inflow model (``models``: each sample's)."""
    v, m = np.asarray(v_td_m_s, dtype=float), np.asarray(models)
    out = {}
    for k in INFLOW_MODELS:
        if np.any(m == k):   # a sample that never landed counts as infinitely fast (statistics())
            with np.errstate(invalid="ignore"):   # inf - inf between two never-landed samples
                q = float(np.percentile(np.where(np.isnan(v[m == k]), np.inf, v[m == k]), 95))
            out[k] = math.inf if math.isnan(q) else q
    return out
