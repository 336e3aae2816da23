"""studies/closed_loop_flare.ipynb at quick size: the flare flown in closed loop with sensors, a Kalman
filter, a servo and dispersions (tests/studies_helpers.py runs it once for this file).
"""
from __future__ import annotations

import json

from studies_helpers import agrees, figure_names, notebook_fixture, render_docs, verdicts

closed_loop_flare = notebook_fixture("closed_loop_flare")


def test_closed_loop_flare_study_findings(closed_loop_flare):
    """studies/closed_loop_flare.ipynb (quick): with perfect knowledge the tracking law lands no
    slower than the open-loop replay + 0.05 m/s; with the nominal sensors, servo and dispersions
    every feedback law lands under 2 m/s at p95 while the step flare lands over 3 m/s in every
    sample; the altimeter's bias (which the filter cannot see) is the largest of the quick run's
    error sources; the p95 rises with the sensor grade; the figures are the committed ones."""
    doc = closed_loop_flare
    r = doc["results"]
    pk = r["perfect_knowledge"]
    assert 0.0 <= pk["tracking"] <= pk["replay_m_s"] + 0.05 and 0.0 <= pk["adaptive"] <= pk["replay_m_s"] + 0.05
    nom = r["nominal"]
    for s in nom.values():
        assert s["touchdown_speed_p50_m_s"] <= s["touchdown_speed_p95_m_s"] <= s["touchdown_speed_p99_m_s"]
    for k in ("tracking", "decel", "adaptive"):
        assert nom[k]["touchdown_speed_p95_m_s"] < 2.0 and nom[k]["p_g_above_limit"] == 0.0, k
    assert nom["step"]["p_touchdown_above_limit"] == 1.0
    shift = r["sources"]["p95_shift_m_s"]
    assert max(shift, key=shift.get) == "altimeter bias", shift
    assert r["sources"]["variance"]["ranked"][0] == "altimeter bias"
    for law, stats in r["sensor_grade"]["stats"].items():
        p95 = [s["touchdown_speed_p95_m_s"] for s in stats]
        assert p95 == sorted(p95) and p95[-1] > 2.0 * p95[0], law
    assert agrees(doc, "tracking-reproduces-replay") and agrees(doc, "p95-target-nominal")
    committed = json.loads((render_docs.RESULTS / "closed_loop_flare.json").read_text())
    assert figure_names(doc) == figure_names(committed)
    assert set(verdicts(doc)) <= {v["id"] for v in committed["report"]["verdicts"]}   # quick: no inflow runs
