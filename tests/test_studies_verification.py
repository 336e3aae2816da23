"""studies/verification.ipynb (paper 2.2.2-2.2.3) at quick size: the two acceleration peaks, the stall
states, the mesh and tolerance study, the inflow models and the FMU co-simulation (tests/studies_helpers.py
runs it once for this file).
"""
from __future__ import annotations

from studies_helpers import (agrees, check_figures_recorded, check_verdicts_current, cosimulation_expected,
                             notebook_fixture, verdicts)

verification = notebook_fixture("verification")


def test_verification_two_peaks_and_stall_states(verification):
    r = verification["results"]
    d = r["descent"]
    assert d["two_a_v_peaks"] and d["two_a_ang_peaks"]
    assert d["second_a_v_peak"]["t_s"] > d["first_a_v_peak"]["t_s"] + 30
    # paper: 100 % stalled between the peaks, partially at max a_v, ~30 % (model 15 %) at the end
    sa = r["spanwise_alpha"]
    assert sa["between the peaks"]["stalled_fraction"] > 0.99
    assert 0.2 < sa["at max a_v"]["stalled_fraction"] < 0.9
    assert sa["end (touchdown)"]["stalled_fraction"] < 0.35
    # CdR rises steeply below lambda ~0.35 (paper: partially stalled for lambda < 0.5)
    assert r["cdr_lambda"]["lambda_at_a_v_rise"] < 0.5
    assert r["cdr_lambda"]["cdr_max"] > r["cdr_lambda"]["cdr_final"] > 0.5
    # fig. 7 by the sign and origin of dQ: stall (axis to D), driving (D to B, dQ > 0), driven (B to tip)
    reg = r["regions_end"]
    assert reg["root_cutout_fraction_of_R"] < reg["D_r_over_R"] < reg["B_r_over_R"] < 1.0
    assert abs(reg["driven_fraction_of_R"] - 0.30) < 0.075          # the paper's ~30 % at the tip
    assert reg["driving_torque_Nm"] > 0 > reg["driven_torque_Nm"]
    # autorotation: driving and driven torques balance; the stalled root carries ~no torque
    assert abs(reg["driving_torque_Nm"] + reg["driven_torque_Nm"] + reg["stall_torque_Nm"]) < 0.05 * reg["driving_torque_Nm"]
    assert abs(reg["stall_torque_Nm"]) < 0.05 * reg["driving_torque_Nm"]
    assert reg["stall_alpha_stalled_share"] == 1.0
    # T follows a_v, Q follows a_ang (Q = I a_ang)
    tq = r["thrust_torque"]
    assert tq["corr_torque_a_ang"] > 0.999 and tq["corr_thrust_a_v"] > 0.9
    assert abs(tq["max_thrust_t_s"] - d["second_a_v_peak"]["t_s"]) < 5
    v = verdicts(verification)
    assert agrees(verification, "two-peaks") and agrees(verification, "alpha-between-peaks")
    assert agrees(verification, "fig7-driven-30") and not agrees(verification, "fig7-stall-25-decelerates")
    # ref. [11]'s textbook values are labelled as such, not as the paper's results; alpha-end names its design
    for vid in ("fig7-driven-30", "fig7-driving-25-70", "fig7-stall-25-decelerates"):
        assert "ref. [11]" in v[vid]["section"] and "not a result of the paper" in v[vid]["claim"]
    assert "R 1.9213 m" in v["alpha-end"]["claim"] and "unstated" in v["alpha-end"]["claim"]
    assert set(v) >= {"dx-0.1", "dt-0.1", "dt-0.01-mandatory", "T-Q-second-peak", "cdr-rise-lambda-0.5", "alpha-end"}
    assert "T-Q-follow" not in v   # an identity of the equations of motion (Q = I a_ang), not a claim to judge


def test_verification_mesh_study_converges(verification):
    m = verification["results"]["mesh"]
    by_n = {x["n_sections"]: x for x in m["n_sections"]}
    assert by_n[max(by_n)]["rel_error_vs_finest"] == 0
    fine = [x for x in m["n_sections"] if x["n_sections"] >= 15]
    assert all(x["rel_error_vs_finest"] < 2e-3 for x in fine)
    assert by_n[min(by_n)]["rel_error_vs_finest"] > 0.1  # 5 sections are too coarse: stays stalled
    tight = [x for x in m["rtol"] if x["rtol"] <= 1e-4]
    assert all(x["rel_error_vs_tightest"] < 1e-4 for x in tight)
    evals = [x["n_rhs_evaluations"] for x in sorted(m["rtol"], key=lambda x: x["rtol"])]
    assert evals == sorted(evals, reverse=True)
    assert all(x["rel_diff_vs_adaptive"] < 1e-3 for x in m["fixed_step"])
    # the paper's "dt <= 0.01 s is mandatory with v_i": both inflow models converge at dt = 0.1 s here
    assert m["fixed_step_momentum"] and all(x["rel_diff_vs_adaptive"] < 1e-3 for x in m["fixed_step_momentum"])
    # what the time step changes is the sampled acceleration peaks, not the terminal speed: they converge
    # as dt shrinks, and at dt = 0.1 s they are beyond the 1 % tolerance of the dt verdicts
    worst = {x["dt_s"]: x["peak_rel_diff_vs_adaptive"]["worst"] for x in m["fixed_step"]}
    assert [worst[d] for d in sorted(worst, reverse=True)] == sorted(worst.values(), reverse=True)
    assert worst[max(worst)] > m["tolerances"]["fixed_step_peaks_rel"] > worst[min(worst)]
    assert not agrees(verification, "dt-0.1")
    # the coarsest mesh never transitions: no second peak is reported for it
    coarse = by_n[min(by_n)]
    assert coarse["n_a_v_peaks"] == 1
    # the transition time (second a_v peak, 2 ms grid) converges from above, more slowly than the touchdown speed:
    # dx-0.1 is judged on both, and the transition time is not converged at dx ~ 0.1 m
    tr = [x["transition_time_s"] for x in m["n_sections"] if x["transition_time_s"] is not None]
    assert len(tr) >= 3 and tr == sorted(tr, reverse=True)
    o = m["transition_order"]
    assert o["monotone"] and 0 < o["p"] < 8 and abs(o["extrapolated"] - tr[-1]) < 0.05 * tr[-1]
    v = verdicts(verification)["dx-0.1"]
    assert "transition" in v["claim"] and v["verdict"] == "disagree" and "transition time is not" in v["reason"]
    assert m["tolerances"] == dict(touchdown_speed_rel=2e-3, transition_time_rel=1e-2, fixed_step_peaks_rel=1e-2)


def test_verification_inflow_and_cosimulation(verification):
    r = verification["results"]
    assert r["inflow"]["touchdown_speed_rel_diff"] < 0.01
    cs = r["cosimulation"]
    if cosimulation_expected():   # the committed FMUs run here: "not available" is a failure
        assert cs["available"], cs["reason"]
    if cs["available"]:
        assert abs(cs["touchdown_speed_diff_m_s"]) < 0.05
        assert abs(cs["touchdown_time_diff_s"]) < 2.0
    else:
        assert cs["reason"]


def test_verification_quick_run_records_the_committed_verdicts_and_figures(verification):
    """The quick run of studies/verification.ipynb against docs/results/verification.json (studies_helpers)."""
    check_verdicts_current(verification)
    check_figures_recorded(verification)
