"""studies/stability.ipynb at quick size: the six-degree-of-freedom trim and modes of the paper's designs,
the ballast boundary and the stability maps (tests/studies_helpers.py runs it once for this file).
"""
from __future__ import annotations

import numpy as np

from studies_helpers import notebook_fixture

stability = notebook_fixture("stability")


def test_stability_study_findings(stability):
    """studies/stability.ipynb (quick): table 1 as designed diverges (the drift / pendulum mode,
    doubling in ~3 s); the ballast at the base found by bisection is a boundary where the
    simulated nonlinear response neither grows nor decays (tilt within 1 % after 20 s) while the
    stable case decays and the design as built grows; the one-build map agrees with a
    stability_analysis and costs a fraction of it per point."""
    res = stability["results"]
    t1 = res["designs"][next(iter(res["designs"]))]
    assert t1["stable"] is False and t1["least_damped"]["name"].startswith("drift / pendulum")
    assert t1["least_damped"]["eigenvalue"][0] > 0.1
    assert 30.0 < t1["boundary_ballast_kg"] < 100.0 and t1["stable_ballast_kg"]
    r = res["responses"]
    tilt = lambda k: np.asarray(r[k]["tilt_deg"])
    assert tilt("table 1 as designed")[-1] > 3.0 * tilt("table 1 as designed")[0]
    assert abs(tilt("on the ballast boundary")[-1] / tilt("on the ballast boundary")[0] - 1.0) < 0.01
    assert tilt("stable case")[-1] < 0.95 * tilt("stable case")[0] and r["stable case"]["stable"]
    assert res["timing"]["map_s_per_point"] < 0.5 * res["timing"]["stability_analysis_s"]
    flat = np.asarray(res["maps"]["inertia_ratio"]["max_real"])
    assert np.ptp(flat) < 1e-9 * np.max(np.abs(flat))
