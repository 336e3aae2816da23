"""Where it lands, on one model (simulation/landing.py): the 6-DOF footprint, and one rotor drift for
the footprints, the recovery trade and the wind study."""
import math
from dataclasses import replace

import numpy as np
import pytest

from autorotation.physics.wind import WindProfile
from autorotation.simulation import footprint as fp
from autorotation.simulation.descent import Design, Scenario, simulate_descent
from autorotation.simulation.landing import rotor_landing
from autorotation.studies import trade as tr


def _same(a, b):
    return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)


def test_six_dof_footprint_is_seeded_and_reports_where_it_diverged():
    """Two samples in the default 8 m/s wind, twice with the same seed: the same arrays bit for bit.
    The GA design leaves the 6-DOF model's attitude range within seconds of deployment in that wind
    (docs/stability.md), so its samples have no landing point but the place they diverged."""
    base = Scenario(dof=6, h0_m=1500.0)
    runs = [fp.rotor_footprint(Design(), fp.sample(2, seed=11, base=base), base) for _ in range(2)]
    assert set(runs[0]) == set(runs[1])
    for k in runs[0]:
        assert _same(runs[0][k], runs[1][k]), k
    r = runs[0]
    st = fp.footprint_stats(r)
    assert st["n"] == 2 and st["diverged_fraction"] == np.mean(r["attitude_diverged"])
    div = r["attitude_diverged"]
    assert np.all(np.isnan(r["landing_x_m"][div])) and np.all(np.isfinite(r["diverged_x_m"][div]))
    assert np.all(r["diverged_height_m"][div] > 0.0) and np.all(r["max_tilt_deg"][div] >= 15.0 - 1e-4)
    # (1e-4 deg: the compiled engine, taken by backend "auto", locates the tilt event by Brent's
    # method on its dense output to a time tolerance, about 1e-5 deg of tilt here)
    other = fp.rotor_footprint(Design(), fp.sample(2, seed=12, base=base), base)
    assert not _same(other["diverged_time_s"], r["diverged_time_s"])   # the seed matters


def test_six_dof_landing_without_table_is_the_descents_summary_on_any_threads():
    """The 6-DOF footprint's landings (simulation/six_dof_compiled.compiled_landing: no table, the
    stowed fall in C where it is the translation-only one; here, in the
    samples' wind, the free stowed body in numpy on both) against the summary of the same descent with its table: deployed at the start
    (no stowed fall), every field equal bit for bit; deployed after 1 s, the fall by RK45 in C
    against scipy's DOP853, both at rtol 1e-8: the diverged state within 1e-8 relative (measured
    5e-12 .. 5.5e-10).  The samples on 1 and on 2 threads: the same arrays bit for bit."""
    from autorotation.simulation.six_dof_descent import simulate_six_dof_descent

    for t_deploy, tol in ((0.0, 0.0), (1.0, 1e-8)):
        base = Scenario(dof=6, h0_m=1500.0, v0_m_s=10.0, t_deploy_s=t_deploy)   # (at rest: no rates)
        samples = fp.sample(2, seed=11, dispersion=fp.Dispersion(deploy_s=0.0), base=base)
        runs = [fp.rotor_footprint(Design(), samples, base, rtol=1e-8, threads=n) for n in (1, 2)]
        for k in runs[0]:
            assert _same(runs[0][k], runs[1][k]), k
        for j in range(2):
            d = replace(Design(), theta_rad=Design().theta_rad + math.radians(samples["dtheta_deg"][j]))
            s = simulate_six_dof_descent(d, fp.scenario_of(base, samples, j), rtol=1e-8, output_dt=1.0,
                                         backend="native").summary
            assert s["attitude_diverged"] and runs[0]["attitude_diverged"][j]
            for k in ("time_s", "height_m", "x_m", "y_m", "horizontal_speed_m_s"):
                assert runs[0][f"diverged_{k}"][j] == pytest.approx(s[f"attitude_diverged_{k}"], rel=tol, abs=0.0), k
            assert runs[0]["max_tilt_deg"][j] == pytest.approx(s["max_tilt_deg"], rel=tol, abs=0.0)


def test_zero_wind_six_dof_footprint_sample_lands_as_the_translation_only_one():
    """Without wind an upright 6-DOF descent stays upright (no tilt, no drift) and lands as the
    translation-only model: touchdown time and speed within 1e-5 relative at rtol 1e-8 (DOP853
    against LSODA: the two integrators' own error), landing point (0, 0) to 1e-9 m."""
    base3 = Scenario(h0_m=120.0)
    samples = fp.sample(1, seed=5, wind=None, base=base3)
    r3 = fp.rotor_footprint(Design(), samples, base3, rtol=1e-8, backend="numpy")
    r6 = fp.rotor_footprint(Design(), samples, replace(base3, dof=6), rtol=1e-8)
    assert not r6["attitude_diverged"][0] and r6["max_tilt_deg"][0] == 0.0
    for k in ("touchdown_time_s", "touchdown_speed_m_s"):
        assert r6[k][0] == pytest.approx(r3[k][0], rel=1e-5), k
    assert abs(r6["landing_x_m"][0]) < 1e-9 and abs(r6["landing_y_m"][0]) < 1e-9
    assert r6["touchdown_horizontal_speed_m_s"][0] < 1e-9


def test_trade_and_wind_study_give_the_same_rotor_drift():
    """The recovery trade's rotor drift (studies/trade.py rotor_drift) is rotor_landing's, the
    function the wind study calls, and simulate_descent's in that wind; it is not the air's travel
    over the still-air descent from deployment (the trade's former figure): from 1000 m in this wind
    922 m against the simulated 957 m (the stage keeps the stronger wind's speed from aloft and
    drifts in the free fall before deployment)."""
    sc = Scenario(h0_m=1000.0)
    ref = tr.rotor_reference(Design(), sc)
    wind = WindProfile("power_law", 10.0, 270.0, alpha=1.0 / 7.0)
    d_trade = tr.rotor_drift(ref, wind)
    d_study = rotor_landing(Design(), replace(sc, wind=wind))["drift_m"]
    d_sim = simulate_descent(Design(), replace(sc, wind=wind)).summary["drift_m"]
    assert d_trade == d_study == pytest.approx(d_sim, rel=1e-12)
    assert abs(tr.air_travel_m(ref, wind) - d_trade) > 0.02 * d_trade
    land = tr.rotor_landing_in(ref, wind)
    assert land["touchdown_horizontal_speed_m_s"] > 0.0 and not land["attitude_diverged"]


def test_landing_refuses_six_dof_options_for_dof_3_and_unknown_engines():
    with pytest.raises(ValueError, match="dof=3"):
        rotor_landing(Design(), Scenario(), max_tilt_deg=10.0)
    with pytest.raises(ValueError, match="backend must be one of"):
        rotor_landing(Design(), Scenario(dof=6), backend="gpu")
    assert math.isnan(rotor_landing(Design(), Scenario(h0_m=200.0))["diverged_x_m"])
