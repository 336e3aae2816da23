"""studies/ga_optimisation.ipynb at quick size (paper 3.4; tests/studies_helpers.py runs it once for this
file, with popsize 2: 8 designs per generation, not the quick 16, so that a passed parameter shows).
"""
from __future__ import annotations

import numpy as np
import pytest

from studies_helpers import agrees, check_figures_recorded, check_verdicts_current, cosimulation_expected, notebook_fixture

ga = notebook_fixture("ga_optimisation", popsize=2)   # 8 per generation (not the quick 16): popsize passes


def test_ga_optimum_no_worse_than_paper_design(ga):
    r = ga["results"]
    g = r["ga"]
    assert ga["parameters"]["popsize"] == 2                 # passed with -p through run_studies.py
    assert g["n_evaluations"] == 8 * 7 and g["n_failures"] == 0   # 4 x popsize, a power of 2 (Sobol init)
    obj = g["objective"]
    n_points = len(obj["altitudes_m"]) * len(obj["pitch_offsets_deg"])
    assert g["n_descents"] == g["n_evaluations"] * n_points == 56 * 6
    best = g["best"]
    assert best["nb"] in (2, 3, 4, 5) and 1.0 <= best["radius_m"] <= 3.0
    # the objective is the worst case over altitudes and pitch neighbours: never below the nominal speed
    assert best["objective_at_rtol_m_s"] >= r["optimum_descent"]["summary"]["touchdown_speed_m_s"] - 1e-9
    assert r["vs_paper"]["ours_objective_no_worse_than_paper_design"]
    p = r["paper_design"]
    assert abs(p["model_touchdown_speed_m_s"] - 8.24) < 0.5
    # table 1 lies ~0.045 deg below its stall boundary: its +0.05 deg neighbour lands stalled, ~2x faster
    assert 0.0 < p["stall_margin_deg"] < 0.05 and p["objective_worst_speed_m_s"] > 1.5 * p["model_touchdown_speed_m_s"]
    assert len(g["generations"]) == 6
    bests = [x["best_f"] for x in g["generations"]]
    assert bests == sorted(bests, reverse=True)
    # the bound test is relative to each bound's span
    for k, (lo, hi) in zip(("radius_m", "chord_m", "theta_deg"), (ga["parameters"][n] for n in
                                                                  ("radius_bounds_m", "chord_bounds_m", "theta_bounds_deg"))):
        near = min(best[k] - lo, hi - best[k]) <= 0.01 * (hi - lo)
        assert (g["at_bound"][k] is not None) == near, k
    # the verification re-runs: every altitude and pitch neighbour, and the targets computed from them
    runs = r["verification"]["runs"]
    assert len(runs) == n_points
    v = [x["touchdown_speed_m_s"] for x in runs]
    v0 = next(x["touchdown_speed_m_s"] for x in runs if x["dtheta_deg"] == 0.0 and x["h0_m"] == obj["altitudes_m"][0])
    assert r["verification"]["targets"]["pitch_neighbours_rel_spread"] == pytest.approx(max(abs(x / v0 - 1) for x in v))
    cs = r["cosimulation"]
    if cosimulation_expected():   # the committed FMUs run here: "not available" is a failure
        assert cs["available"], cs["reason"]
    if cs["available"]:
        # GA optima sit next to the stall boundary, where the transition time (and with it the
        # touchdown speed) is hypersensitive: agreement to 10 % only is asked of the FMU path here
        assert abs(cs["touchdown_speed_diff_m_s"]) < 0.1 * r["optimum_descent"]["summary"]["touchdown_speed_m_s"]
    # robustness: every point at rtol, the optimum (dtheta 0) included
    rob = {x["dtheta_deg"]: x["touchdown_speed_m_s"] for x in r["robustness"] if x["h0_m"] == obj["altitudes_m"][0]}
    assert 0.0 in rob and abs(rob[0.0] - r["optimum_descent"]["summary"]["touchdown_speed_m_s"]) < 0.05
    e = r["end_state"]["table 1 design (our model)"]
    assert abs(e["knee_lambda"] - 0.33) < 0.05 and abs(e["cdr_max"] - 1.45) < 0.1
    # table 1 lands in equilibrium in our model (the paper's lands before it settles)
    assert not agrees(ga, "no-time-for-equilibrium") and agrees(ga, "goal-not-met-without-flare")
    assert not agrees(ga, "ga-optimum-is-robust")
    assert {f["name"] for f in r["report"]["figures"]} >= {"convergence", "descent", "pitch-sensitivity"}


def test_ga_under_the_structural_mass_model(ga):
    """The GA's second run, under Scenario(mass_model="structural"): the chord costs mass there (the
    scan's total mass rises with the chord, while the thesis model's stays constant), a breaking blade is
    infeasible, and the optimum is checked like the first one."""
    s = ga["results"]["structural_ga"]
    cs = s["chord_scan"]
    m_struct, m_thesis = np.asarray(cs["structural"]["total_mass_kg"]), np.asarray(cs["thesis"]["total_mass_kg"])
    assert np.all(np.diff(cs["structural"]["chord_m"]) > 0)
    assert np.all(np.diff(m_struct) > 0)
    np.testing.assert_allclose(m_thesis, m_thesis[0], rtol=1e-12)
    # the narrowest chords of the scan break at the deployment peak: their best J carries the penalty
    assert cs["structural"]["n_infeasible"][0] > 0 and cs["structural"]["best_objective_m_s"][0] > 100
    assert all(n == 0 for n in cs["thesis"]["n_infeasible"])
    best = s["best"]
    lo, hi = ga["parameters"]["structural_chord_bounds_m"]
    assert lo <= best["chord_m"] <= hi
    runs = s["verification"]
    assert len(runs) == len(ga["results"]["ga"]["objective"]["altitudes_m"]) * len(
        ga["results"]["ga"]["objective"]["pitch_offsets_deg"])
    v = [r_["touchdown_speed_m_s"] for r_ in runs]
    assert best["objective_at_rtol_m_s"] >= max(v) - 1e-3 or not all(r_["structurally_feasible"] for r_ in runs)


def test_ga_quick_run_records_the_committed_verdicts_and_figures(ga):
    """The quick run of studies/ga_optimisation.ipynb against docs/results/ga_optimisation.json (studies_helpers)."""
    check_verdicts_current(ga)
    check_figures_recorded(ga)
