"""studies/flare.ipynb (the paper's step flare, section 3.4.1) and studies/optimal_flare.ipynb at quick size
(tests/studies_helpers.py runs each once for this file).
"""
from __future__ import annotations

import numpy as np

from studies_helpers import agrees, check_figures_recorded, check_verdicts_current, notebook_fixture

flare = notebook_fixture("flare")
optimal_flare = notebook_fixture("optimal_flare")


def test_flare_lowers_touchdown_speed(flare):
    r = flare["results"]
    p = r["paper_flare"]
    assert p["flare_touchdown_speed_m_s"] < p["no_flare_touchdown_speed_m_s"]
    assert p["reduction_vs_no_flare_percent"] > 10
    sw = r["sweep"]
    v = np.array(sw["touchdown_speed_m_s"], dtype=float)
    assert v.shape == (len(sw["heights_m"]), len(sw["thetas_deg"]))
    assert sw["best"]["touchdown_speed_m_s"] <= p["flare_touchdown_speed_m_s"]
    # a steeper flare pitch decelerates harder at the switch
    g = np.array(sw["peak_g"], dtype=float)
    assert np.all(np.diff(g[:, :3], axis=1) > 0)
    # climb-and-drop cells (v < 0 after the flare start): the steep pitches, flagged and never the "best"
    climb = np.array(sw["climb_and_drop"], dtype=bool)
    steep = np.array(sw["thetas_deg"]) >= 4.0
    assert climb.any() and np.array_equal(climb, np.broadcast_to(steep, climb.shape))
    assert all(c["climb_m"] > 0 for c in sw["climb_and_drop_cells"])
    b = sw["best"]
    assert not climb[sw["heights_m"].index(b["height_m"]), sw["thetas_deg"].index(b["theta_deg"])]
    assert sw["best_including_climb_and_drop"]["touchdown_speed_m_s"] <= b["touchdown_speed_m_s"]
    # the paper's 3.89 m/s is the thesis script's vortex-ring bug: emulated, the same flare lands near it
    assert abs(p["thesis_vrs_bug"]["touchdown_speed_m_s"] - 3.89) < 0.5
    assert p["flare_touchdown_speed_m_s"] > p["thesis_vrs_bug"]["touchdown_speed_m_s"] + 2.0
    assert not p["meets_goal"] and not agrees(flare, "flare-meets-goal")
    vr = p["vortex_ring_entry"]
    assert vr and 0 <= vr["t_s"] - p["flare_start_time_s"] < 1.0 and vr["v_m_s"] < 2 * vr["v_h_m_s"] + 0.05
    o = r["optimal_flare"]
    # the optimal flare needs autorotation.control (casadi, a hard dependency): it must be available and
    # solve; a flare that fails is a failure here, not a skipped check
    assert o["available"] and o.get("success"), o
    if o["available"] and o.get("success"):
        assert 0.3 < o["vortex_ring_entry"]["t_s"] - p["flare_start_time_s"] < 2.0   # the a_v kink of the optimal flare
        assert o["replay_touchdown_speed_m_s"] < p["flare_touchdown_speed_m_s"]
        assert o["replay_peak_g"] <= o["max_g"] * 1.05


def test_optimal_flare_beats_the_step_flare(optimal_flare):
    """(Once also tests/test_flare.py's own quick run of the same notebook, with the same defaults.)"""
    r = optimal_flare["results"]
    t = r["table"]
    assert t["optimal_flare"]["touchdown_speed_m_s"] < t["step_flare"]["touchdown_speed_m_s"] \
        < t["no_flare"]["touchdown_speed_m_s"]
    assert len(r["sensitivity_g"]["max_g"]) >= 2 and len(r["sensitivity_rate"]["rate_limit_deg_s"]) >= 2
    assert t["optimal_flare_replay"]["touchdown_speed_m_s"] < t["step_flare"]["touchdown_speed_m_s"] - 2.0
    assert t["optimal_flare_replay"]["peak_g"] <= optimal_flare["parameters"]["max_g"] * 1.05
    nums = {n["quantity"]: n for n in r["report"]["numbers"]}
    assert nums["touchdown speed, step flare"]["paper"] == 3.89


def test_flare_quick_run_records_the_committed_verdicts_and_figures(flare):
    """The quick run of studies/flare.ipynb against docs/results/flare.json (studies_helpers)."""
    check_verdicts_current(flare)
    check_figures_recorded(flare)


def test_optimal_flare_quick_run_records_the_committed_figures(optimal_flare):
    """The quick run of studies/optimal_flare.ipynb against docs/results/optimal_flare.json (studies_helpers)."""
    check_figures_recorded(optimal_flare)
