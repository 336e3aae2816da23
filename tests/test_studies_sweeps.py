"""The parametric studies at quick size: studies/radius_sweep.ipynb, blades_sweep.ipynb and theta_sweep.ipynb
(paper 3.1-3.3; tests/studies_helpers.py runs each once for this file).
"""
from __future__ import annotations

from pathlib import Path

from studies_helpers import agrees, check_figures_recorded, check_verdicts_current, notebook_fixture

PAPER_THETAS = [-10, -5, -4, -3, -2.9, -2.8, -2]
radius = notebook_fixture("radius_sweep")
blades = notebook_fixture("blades_sweep")
theta = notebook_fixture("theta_sweep")


def test_radius_sweep_findings(radius):
    f = radius["results"]["findings"]
    assert f["R0p4_positive_first_peak"] is False          # paper: R = 0.4 m cannot decelerate
    assert f["R0p4_speed_over_max_other"] > 2.0
    # paper: R = 3 m worse than R = 2 m (mass); ours lands slower too, but by less than the ordering rule's 1 %
    assert 0 < f["R3_minus_R2_m_s"] < 0.01 * 8.5 and f["R3_worse_than_R2"] is False
    assert not agrees(radius, "R3-worse-than-R2")
    assert f["R3_both_peaks_lower_than_R2"] is True
    assert f["speed_decreases_with_R"] and f["second_peak_later_with_R"]
    assert f["second_peak_decreases_with_R"] and f["max_a_ang_decreases_with_R"]
    assert f["omega_touchdown_decreases_with_R"]
    assert f["best_R_m"] == 2.0
    assert agrees(radius, "R3-peaks-lower-T-higher") and agrees(radius, "curves-converge-R")
    assert not agrees(radius, "first-peak-higher-R")   # R = 0.8 m: the first peak comes late, above R = 1 m's


def test_blades_sweep_findings(blades):
    r = blades["results"]
    # model, at the GA pitch: N_b = 4 best, N_b = 5 stays fully stalled (paper: N_b = 5 best)
    assert r["best_nb_main"] == 4
    rows = {(x["theta_deg"], x["nb"]): x for x in r["rows"]}
    assert rows[(-2.8123, 5)]["stays_fully_stalled"]
    # at theta = -3 deg the stall boundary is out of the way and N_b = 5 is best, as in the paper
    assert r["best_by_theta"]["-3"]["nb"] == 5
    speeds = [rows[(-3.0, n)]["touchdown_speed_m_s"] for n in (2, 3, 4, 5)]
    assert speeds == sorted(speeds, reverse=True)
    # fig. 9: CdR grows with sigma, nearly in proportion
    ratio = [rows[(-3.0, n)]["cdr_max_over_sigma"] for n in (2, 3, 4, 5)]
    assert max(ratio) / min(ratio) < 1.1
    assert r["trends_unstalled_main"]["cdr_max_increases_with_sigma"]
    # more blades do not delay the transition at table 1's pitch (N_b 2 transitions later than N_b 3)
    assert rows[(-2.8123, 2)]["second_peak_t_s"] > rows[(-2.8123, 3)]["second_peak_t_s"]
    assert not agrees(blades, "transition-later-nb@-2p8123") and agrees(blades, "transition-later-nb@-3")
    assert not agrees(blades, "nb5-best")


def test_theta_sweep_findings(theta):
    r = theta["results"]
    assert theta["parameters"]["thetas_deg"] == [float(x) for x in PAPER_THETAS]
    assert r["best_in_grid_interior"] and r["best_grid_theta_deg"] == -2.8
    assert r["stalled_thetas_deg"] == [-2.0]                # paper: -2.8 and -2 (boundary 0.03 deg apart)
    b = r["stall_boundary"]
    assert b["grid_bracket_deg"] == [-2.8, -2.0]
    assert b["hi_deg"] - b["lo_deg"] <= 0.01 + 1e-12
    assert -2.8 < b["boundary_deg"] < -2.7
    assert set(r["negative_a_v_period_thetas_deg"]) == {-10.0, -5.0}
    assert r["max_omega_star_theta_deg"] == -2.8 == r["highest_unstalled_theta_deg"]
    sp = r["spanwise"]
    assert sp["-2"]["stalled_fraction"] > 0.99 and sp["-4"]["stalled_fraction"] < 0.2
    assert sp["-10"]["stalled_fraction"] > sp["-4"]["stalled_fraction"]
    rows = {x["theta_deg"]: x for x in r["rows"]}
    assert rows[-2.0]["omega_star_end"] < 0.2 * rows[-2.8]["omega_star_end"]   # sudden drop (fig. 12)
    # lambda plateau before the transition (paper ~0.4) for -3 and -2.9 deg
    lp = r["lambda_plateau"]
    assert all(0.3 < lp[k]["lambda_plateau"] < 0.45 and lp[k]["duration_s"] > 5 for k in ("-3", "-2.9"))
    # the negative-a_v period of -10 / -5 deg comes after the second peak: an overshoot below the final speed
    for th in (-10.0, -5.0):
        assert rows[th]["v_min_after_second_peak_m_s"] < rows[th]["touchdown_speed_m_s"] - 1.0
    assert r["negative_a_v_between_peaks_thetas_deg"] == []
    # the second peak does not shrink with theta; the transition does come later
    assert not agrees(theta, "second-peak-smaller-with-theta") and agrees(theta, "second-peak-later-with-theta")
    c = r["study_comparison"]
    assert c["radius"]["best"] < c["theta"]["best"]      # on the paper's grids R edges out theta ...
    # ... by less than the stated tolerance: no study is distinguishably best, so the claim is not confirmed
    assert abs(c["theta_margin_rel"]) <= c["trend_tolerance"] and not agrees(theta, "theta-largest-reduction")
    # along theta a later transition means a lower speed; over all the parametric studies' designs it does not
    assert r["delay_vs_speed"]["theta_only_monotone"] and not r["delay_vs_speed"]["all_monotone"]
    assert not agrees(theta, "later-transition-lower-speed")
    assert {d["design"].split()[0] for d in r["delay_vs_speed"]["designs"]} == {"theta", "R", "nb"}
    # a pitch that lands during its transition (next to the stall boundary) is reported, never ranked:
    # the best evaluated pitch lands in equilibrium, the transients lie just below the boundary and look "better"
    tr = {float(k): v for k, v in r["transient_thetas"].items()}
    assert tr and all(b["boundary_deg"] - 0.05 < th < b["boundary_deg"] for th in tr)
    assert r["best_evaluated_theta_deg"] not in tr
    assert min(v["touchdown_speed_m_s"] for v in tr.values()) < r["best_evaluated_touchdown_speed_m_s"]
    # the a_ang peaks on the fine grid: the second peak from -2.9 to -2.8 deg is flat within 1 %
    fine = r["a_ang_peaks_fine"]
    assert r["a_ang_peaks_fine_output_dt_s"] <= 0.002
    assert abs(fine["-2.8"][1][1] / fine["-2.9"][1][1] - 1) < 0.01 and agrees(theta, "a_ang-omega-higher-lower-theta")
    assert {f["paper_figure"] for f in r["report"]["figures"]} >= {"fig. 10", "fig. 11", "fig. 12"}


def test_quick_run_cells_carry_no_progress_bars(radius):
    """item 9: a papermill kernel's stderr is the cell output: the sweeps' tqdm bars stay out of it
    (they show where stderr is a terminal), and the results JSON is beside the executed notebook."""
    import nbformat

    out = Path(radius["run_dir"])
    nb = nbformat.read(str(out / "radius_sweep.ipynb"), as_version=4)
    stderr = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs
                     if o.get("name") == "stderr")
    assert "it/s" not in stderr and "\r" not in stderr and "%|" not in stderr, stderr[:500]


def test_radius_quick_run_records_the_committed_verdicts_and_figures(radius):
    """The quick run of studies/radius_sweep.ipynb against docs/results/radius_sweep.json (studies_helpers)."""
    check_verdicts_current(radius)
    check_figures_recorded(radius)


def test_blades_quick_run_records_the_committed_verdicts_and_figures(blades):
    """The quick run of studies/blades_sweep.ipynb against docs/results/blades_sweep.json (studies_helpers)."""
    check_verdicts_current(blades)
    check_figures_recorded(blades)


def test_theta_quick_run_records_the_committed_verdicts_and_figures(theta):
    """The quick run of studies/theta_sweep.ipynb against docs/results/theta_sweep.json (studies_helpers)."""
    check_verdicts_current(theta)
    check_figures_recorded(theta)
