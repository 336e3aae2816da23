"""The design objectives (autorotation.optimisation): the GA's worst case over deploy altitudes and
pitch neighbours, and the structural mass model's strength constraint in the GA and robust objectives.

A blade that breaks must rank as infeasible, not fast: at N_b 5, R 3 m, theta -3.2 deg from 3000 m a
0.10 m chord fails the root flap bending check at the deployment peak (margin -0.49 with the default
laminate, physics/structure.py) while a 0.30 m chord passes it (+0.56: the peak itself grows with the
chord, 17 -> 50 m/s^2, since the resting blades are flat plates; 0.22 m is marginal, +0.14, and breaks in
the heavier or later-deploying corners of the robust training set); under the chord-free thesis model the
same designs carry no strength check at all.
"""
from __future__ import annotations

import numpy as np
import pytest

from autorotation.optimisation.population import INFEASIBLE_PENALTY_M_S, PopulationEvaluator
from autorotation.optimisation.robust import RobustEvaluator
from autorotation.physics.structure import D_SPAR_CARBON, structural_margins
from autorotation.simulation.descent import Scenario, simulate_batch
from autorotation.studies.robust import Uncertainty

# rows N_b, R [m], c [m], theta [deg]: a too-narrow blade, a feasible one
X = np.array([[5, 5], [3.0, 3.0], [0.10, 0.30], [-3.2, -3.2]])


def test_objective_is_the_worst_case_over_altitudes_and_pitch():
    ev = PopulationEvaluator(Scenario(), altitudes_m=(3000.0, 6000.0), pitch_offsets_deg=(-0.05, 0.0, 0.05))
    e = ev.evaluate(X)
    assert e["speeds"].shape == (2, 2, 3)
    assert np.all(e["n_transient"] == 0) and np.all(e["n_infeasible"] == 0)   # thesis model: no strength check
    np.testing.assert_allclose(e["J"], e["speeds"].reshape(2, -1).max(axis=1), rtol=0, atol=0)
    # the nominal speed is the first altitude's at dtheta = 0, one simulate_batch of the same designs
    b = simulate_batch(X[0], X[1], X[2], np.radians(X[3]), Scenario(h0_m=3000.0), rtol=ev.rtol)
    np.testing.assert_allclose(e["nominal"], b["touchdown_speed_m_s"], rtol=1e-12)


def test_structural_objective_ranks_a_breaking_blade_infeasible():
    # the D-spar that passes the checks of issue 29 (the default 1 mm UD skin wrinkles at any chord here)
    sc = Scenario(mass_model="structural", structure=D_SPAR_CARBON)
    ev = PopulationEvaluator(sc, altitudes_m=(3000.0,), pitch_offsets_deg=(0.0,))
    e = ev.evaluate(X)
    # the same verdict as the margins computed from the batch's own outputs
    b = simulate_batch(X[0], X[1], X[2], np.radians(X[3]), sc, rtol=ev.rtol)
    m = structural_margins(sc.structure, X[0], X[1], X[2], 0.1, b["omega_touchdown_rad_s"], b["max_decel_m_s2"],
                           b["total_mass_kg"])
    assert not m["feasible"][0] and m["feasible"][1]
    assert e["n_infeasible"].tolist() == [1, 0]
    assert e["J"][0] == pytest.approx(e["speeds"][0].max() + INFEASIBLE_PENALTY_M_S)
    assert e["J"][1] == pytest.approx(e["speeds"][1].max())
    # the wider blade is heavier under the structural model (the chord costs mass)
    assert b["total_mass_kg"][1] > b["total_mass_kg"][0]


def test_robust_objective_counts_infeasible_training_points():
    sc = Scenario(mass_model="structural", structure=D_SPAR_CARBON)
    ev = RobustEvaluator(Uncertainty(), sc, altitudes_m=(3000.0,), stall_margin_deg=0.0)
    e = ev.evaluate(X)
    n_tol = len(ev.scenarios) * len(ev.pitch_levels)
    assert e["n_infeasible"][0] == n_tol            # the narrow blade breaks in every training point
    assert e["n_infeasible"][1] == 0
    assert e["J"][0] >= INFEASIBLE_PENALTY_M_S * n_tol


def test_screening_the_robust_trials_keeps_the_optimiser_s_answer_and_runs_fewer_descents():
    """Item 8 (issue 29): a trial whose J bound over a few training scenarios already exceeds its
    parent's J is rejected by differential_evolution whatever its exact J, so screening changes the
    work, not the answer: the same optimum (bitwise) with fewer descents; every screened trial's
    returned J is <= its exact J and > its parent's."""
    from scipy.optimize import differential_evolution

    sc = Scenario(h0_m=300.0, mass_model="structural")
    unc = Uncertainty(pitch_deg=0.25, atmospheres=("thesis", "isa"), temperature_K=15.0, mass_fraction=0.05,
                      deploy_s=0.0, inflow_models=())
    runs = {}
    for k in (0, 3):
        ev = RobustEvaluator(unc, sc, altitudes_m=(300.0,), screen_scenarios=k)
        o = differential_evolution(ev, [(2, 8), (1.0, 3.0), (0.05, 0.40), (-6.0, -2.0)],
                                   integrality=[True, False, False, False], vectorized=True, updating="deferred",
                                   popsize=2, maxiter=3, tol=0.0, atol=0.0, mutation=(0.5, 1.0),
                                   recombination=0.7, seed=1, polish=False, init="sobol", callback=ev.callback())
        runs[k] = (o, ev)
    (o0, ev0), (o3, ev3) = runs[0], runs[3]
    assert len(ev0.scenarios) == 9 and ev0.n_screened == 0
    np.testing.assert_array_equal(o3.x, o0.x)
    assert o3.fun == o0.fun
    assert ev3.n_screened > 0 and ev3.n_simulations < ev0.n_simulations
    h0, h3 = np.asarray(ev0.history), np.asarray(ev3.history)
    np.testing.assert_array_equal(h3[:, :4], h0[:, :4])          # the same trials, in the same order
    screened = h3[:, -1] == 0
    assert screened.any() and np.all(h3[screened, 4] <= h0[screened, 4])   # a lower bound of the exact J
    members = len(h0) // 4                     # the initial population, then 3 generations
    assert not screened[:members].any()        # the initial population has no parents: run in full
    assert screened[members:2 * members].any()  # the first generation is screened against it
    np.testing.assert_array_equal(h3[~screened, 4], h0[~screened, 4])      # the others exact
