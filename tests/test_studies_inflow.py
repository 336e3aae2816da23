"""studies/inflow_validation.ipynb at quick size: the TN-2474 comparison and the consequences of the new
inflow models (tests/studies_helpers.py runs it once for this file).
"""
from __future__ import annotations

from studies_helpers import check_figures_recorded, notebook_fixture

inflow_validation = notebook_fixture("inflow_validation")


def test_inflow_validation_findings(inflow_validation):
    r = inflow_validation["results"]
    tn = r["tn2474"]
    assert r["tn2474_polar"] == "naca0015" and r["tn2474"] == r["tn2474_by_polar"]["naca0015"]
    mom, jon, floor = tn["momentum"], tn["johnson"], tn["measured lambda_1 imposed"]
    assert [row["n"] for row in mom] == [44, 14, 6]
    # VRS/hover: Johnson's model cuts the gap to the measured pitch; 1.7-2.0: it is worse in
    # lambda_1 than Leishman's polynomial; windmill brake: both far from the data (docs/inflow.md)
    assert jon[0]["theta_mae_deg"] < 1.0 < mom[0]["theta_mae_deg"]
    assert mom[1]["lambda1_mae"] < 0.2 < 0.5 < jon[1]["lambda1_mae"]
    assert min(mom[2]["lambda1_mae"], jon[2]["lambda1_mae"]) > 0.45
    # the floor (measured lambda_1 imposed): lower with the test rotor's NACA 0015 than the 0012
    floor_12 = r["tn2474_by_polar"]["naca0012"]["measured lambda_1 imposed"]
    assert all(0.3 < row["theta_mae_deg"] < 0.8 for row in floor)
    assert all(a["theta_mae_deg"] < b["theta_mae_deg"] - 0.2 for a, b in zip(floor, floor_12))
    # the 3 g step-flare spike: with the paper inflow (v_i fixed by the weight) and with the
    # dynamic inflow (v_i lagging), not with a quasi-steady thrust-consistent inflow
    steps = r["step_flare"]
    assert steps["paper"]["max_g"] > 2.5 and steps["johnson+tip+ground+dynamic"]["max_g"] > 2.5
    assert steps["johnson+tip+ground"]["max_g"] < 1.0
    # the GA design's touchdown speed moves by < 1 m/s (it descends in the windmill brake state,
    # where the new model is momentum theory too)
    d = r["descent"]
    assert abs(d["johnson+tip+ground"]["touchdown_speed_m_s"] - d["paper"]["touchdown_speed_m_s"]) < 1.0


def test_inflow_validation_quick_run_records_the_committed_figures(inflow_validation):
    """The quick run of studies/inflow_validation.ipynb against docs/results/inflow_validation.json (studies_helpers)."""
    check_figures_recorded(inflow_validation)
