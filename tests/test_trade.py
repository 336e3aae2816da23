"""The parachute and wind physics of the rotor-versus-parachute trade, and its notebook at quick size.

physics.parachute: terminal descent, sizing with the canopy's own mass, Pflanz's opening load
(closed form against a direct integration of the same model); physics.wind: the profiles, the
meteorological direction convention and the drift integral; studies.trade: the assembly; and
studies/recovery_trade.ipynb run through build_tools/run_studies.py with every declared parameter.
"""
from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from autorotation.physics import parachute as pc
from autorotation.physics import wind as wd
from autorotation.physics.atmosphere import get_atmosphere
from autorotation.physics.body import Stage
from autorotation.simulation.descent import Design
from autorotation.studies import trade as tr

ROOT = Path(__file__).resolve().parents[1]
RHO, G = 1.225, 9.80665


# --------------------------------------------------------------------------------------------
# canopy
# --------------------------------------------------------------------------------------------
def test_terminal_speed_scales_as_one_over_sqrt_area():
    s = np.array([1.0, 4.0, 16.0, 100.0])
    v = pc.terminal_speed(20.0, 0.78, s, RHO, G)
    np.testing.assert_allclose(v[1:] / v[:-1], np.sqrt(s[:-1] / s[1:]), rtol=1e-14)
    # drag = weight at that speed
    np.testing.assert_allclose(0.5 * RHO * v ** 2 * 0.78 * s, 20.0 * G, rtol=1e-14)
    # the stage's own drag area only lowers it
    assert np.all(pc.terminal_speed(20.0, 0.78, s, RHO, G, 0.05) < v)


def test_area_for_speed_with_own_mass_lands_stage_and_canopy_at_the_speed():
    st = Stage()
    for v in (3.0, 5.95, 8.5, 15.0):
        for sigma in (pc.CLOTH_MASS_PER_AREA, 0.1, 0.3):
            s0 = float(pc.area_for_speed_with_own_mass(st.mass_kg, v, 0.775, RHO, G, sigma, st.drag_area_m2))
            m = st.mass_kg + pc.canopy_mass(s0, sigma)
            assert float(pc.terminal_speed(m, 0.775, s0, RHO, G, st.drag_area_m2)) == pytest.approx(v, rel=1e-12)
            # more than the area sized for the stage's mass alone, the more so the heavier the cloth
            assert s0 > float(pc.area_for_speed(st.mass_kg, v, 0.775, RHO, G, st.drag_area_m2))


def test_no_canopy_lands_slower_than_its_own_cloth_allows():
    sigma, cd0 = 0.1, 0.775
    v_min = math.sqrt(2 * G * sigma / (RHO * cd0))       # Cd0 = 2 g sigma / (rho v^2)
    assert math.isnan(float(pc.area_for_speed_with_own_mass(19.0, 0.99 * v_min, cd0, RHO, G, sigma)))
    s_near = float(pc.area_for_speed_with_own_mass(19.0, 1.01 * v_min, cd0, RHO, G, sigma))
    assert s_near > 5e3                                   # finite, but enormous just above it
    with pytest.raises(ValueError, match="speed_m_s"):
        pc.area_for_speed(19.0, 0.0, cd0, RHO, G)


def test_mass_volume_area_round_trips():
    s0 = 11.0
    m = pc.canopy_mass(s0, 0.1)
    vol = pc.packed_volume(m, pc.PACK_DENSITY["pressure"])
    assert float(pc.area_for_mass(m, 0.1)) == pytest.approx(s0)
    assert float(pc.area_for_packed_volume(vol, pc.PACK_DENSITY["pressure"], 0.1)) == pytest.approx(s0)
    assert pc.PACK_DENSITY["hand"] < pc.PACK_DENSITY["pressed_15psi"] < pc.PACK_DENSITY["pressure"] < 1140.0


# --------------------------------------------------------------------------------------------
# opening load (Pflanz)
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("j", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("a", [0.02, 0.3, 3.0, 50.0])
def test_pflanz_closed_form_matches_the_integrated_inflation(a, j):
    """X_1 in closed form is the peak of F / (q_s (C_D S)_o) of m dv/dt = -q (C_D S)_o (t/t_f)^j."""
    m, cds, vs = 20.0, 8.0, 30.0
    tf = 2.0 * m / (RHO * cds * vs * a)        # the t_f that gives this ballistic parameter
    assert float(pc.ballistic_parameter(m, RHO, cds, vs, tf)) == pytest.approx(a)
    hist = pc.inflation_history(m, RHO, cds, vs, tf, g=0.0, j=j, n=4001)
    assert float(pc.pflanz_x1(a, j)) == pytest.approx(float(np.max(hist["x"])), rel=2e-4)
    # gravity along the vertical path keeps the speed up: a larger peak
    assert np.max(pc.inflation_history(m, RHO, cds, vs, tf, g=G, j=j)["x"]) > np.max(hist["x"])


def test_pflanz_x1_limits_and_monotonicity():
    a = np.geomspace(1e-4, 1e6, 200)
    for j in (0.5, 1.0, 2.0):
        x1 = pc.pflanz_x1(a, j)
        assert np.all(np.diff(x1) > 0) and np.all((x1 > 0) & (x1 <= 1.0))
        assert x1[-1] > 0.999                         # infinite mass: C_x alone
    # light load, j = 1: tau*^2 = 2A/3, X_1 = (9/16) sqrt(2A/3)
    assert float(pc.pflanz_x1(1e-4, 1.0)) == pytest.approx(9 / 16 * math.sqrt(2e-4 / 3), rel=1e-3)
    with pytest.raises(ValueError, match="ballistic parameter"):
        pc.pflanz_x1(-1.0)


def test_opening_force_exceeds_steady_drag_by_cx_x1():
    cds, vs, cx = 8.6, 30.2, 1.7
    x1 = float(pc.pflanz_x1(0.17, 1.0))
    f = float(pc.opening_force(cds, 0.9, vs, cx, x1))
    assert f / (0.5 * 0.9 * vs * vs * cds) == pytest.approx(cx * x1, rel=1e-14)
    canopy = tr.canopy_for_speed(5.95)
    o = tr.opening_load(canopy, dict(h_m=2953.3, v_m_s=30.18))
    assert o["force_N"] / o["steady_drag_N"] == pytest.approx(o["cx"] * o["x1"], rel=1e-12)
    assert o["force_N"] < o["infinite_mass_force_N"] and o["load_with_gravity_g"] > o["load_g"]
    # a larger fill constant (slower opening) lowers the finite-mass load
    slow = tr.opening_load(canopy, dict(h_m=2953.3, v_m_s=30.18), fill_constant=14.0, with_gravity=False)
    assert slow["load_g"] < o["load_g"] and slow["load_with_gravity_g"] is None


# --------------------------------------------------------------------------------------------
# wind
# --------------------------------------------------------------------------------------------
def _descent(h_top, n=500):
    """A made-up descent h(t) on an uneven time grid (speed falling from 15 to 6 m/s)."""
    t = np.sort(np.random.default_rng(3).uniform(0.0, 1.0, n)) ** 1.3
    t = np.concatenate([[0.0], t, [1.0]])
    h = h_top * (1.0 - t) ** 1.4
    return 200.0 * t, h


def test_drift_in_a_constant_wind_is_speed_times_descent_time():
    t, h = _descent(3000.0)
    w = wd.WindProfile("constant", 7.3)
    assert w.drift_m(t, h) == pytest.approx(7.3 * (t[-1] - t[0]), rel=1e-14)


def test_power_law_drift_against_the_constant_wind():
    const = wd.WindProfile("constant", 5.0)
    for alpha in (0.1, 1 / 7, 0.3):
        law = wd.WindProfile("power_law", 5.0, alpha=alpha)
        t, h = _descent(9.0)            # the whole descent below h_ref = 10 m: less drift
        assert law.drift_m(t, h) < const.drift_m(t, h)
        t, h = _descent(3000.0)
        high = h > law.h_ref_m          # where the stage is above h_ref, the power law blows harder
        assert np.all(law.speed(h[high]) > 5.0)
        assert law.drift_m(t, h) > const.drift_m(t, h)
        # held above h_top: bounded by the speed there
        capped = wd.WindProfile("power_law", 5.0, alpha=alpha, h_top_m=300.0)
        assert capped.drift_m(t, h) < law.drift_m(t, h)
        assert np.max(capped.speed(h)) == pytest.approx(5.0 * 30.0 ** alpha)
    flat = wd.WindProfile("power_law", 5.0, alpha=0.0)
    t, h = _descent(3000.0)
    assert flat.drift_m(t[:-1], h[:-1]) == pytest.approx(const.drift_m(t[:-1], h[:-1]), rel=1e-14)


def test_profiles_pass_the_reference_speed_and_vanish_at_the_ground():
    for kind in (k for k in wd.KINDS if k != "table"):   # the analytic profiles (a table has its rows)
        w = wd.WindProfile(kind, 6.0)
        assert float(w.speed(10.0)) == pytest.approx(6.0)
        if kind != "constant":
            assert float(w.speed(0.0)) == 0.0
            hs = np.linspace(0.5, 3000.0, 50)
            assert np.all(np.diff(w.speed(hs)) > 0)
    assert float(wd.WindProfile("logarithmic", 6.0).speed(wd.Z0_OPEN_M)) == 0.0


def test_direction_is_where_the_wind_blows_from():
    east, north = wd.WindProfile("constant", 4.0, direction_from_deg=270.0).velocity(100.0)
    assert float(east) == pytest.approx(4.0) and abs(float(north)) < 1e-12      # a west wind blows east
    east, north = wd.WindProfile("constant", 4.0, direction_from_deg=0.0).velocity(100.0)
    assert float(north) == pytest.approx(-4.0) and abs(float(east)) < 1e-12     # a north wind blows south


@pytest.mark.parametrize("kw, message", [
    (dict(kind="gusty"), "wind kind must be one of"),
    (dict(speed_ref_m_s=-1.0), "speed_ref_m_s must be"),
    (dict(direction_from_deg=400.0), "direction_from_deg must lie"),
    (dict(z0_m=20.0), "z0_m"),
])
def test_bad_wind_input_names_the_parameter(kw, message):
    with pytest.raises(ValueError, match=message):
        wd.WindProfile(**kw)


def test_quasi_steady_descent_time_between_its_end_speeds():
    atm = get_atmosphere("thesis")
    d = pc.quasi_steady_descent(2953.0, 20.0, 8.6, atm)
    v_top, v_ground = d["v"][0], d["v"][-1]
    assert v_top > v_ground                              # thinner air aloft: faster
    assert 2953.0 / v_top < d["duration_s"] < 2953.0 / v_ground
    assert np.all(np.diff(d["t"]) > 0)


# --------------------------------------------------------------------------------------------
# the assembly
# --------------------------------------------------------------------------------------------
def test_blade_volume_and_settings():
    d = Design()
    v = tr.blade_stowed_volume_m3(d)
    assert v == pytest.approx(4 * 0.0926 * 0.12 * 0.0926 * (1.9213 - 0.1))
    assert tr.blade_stowed_volume_m3(Design(chord_m=2 * d.chord_m)) == pytest.approx(4 * v)
    assert tr.stage_volume_m3() == pytest.approx(0.0417, abs=1e-4)
    with pytest.raises(ValueError, match="canopy must be one of"):
        tr.ChuteSettings(canopy="ringsail")
    with pytest.raises(ValueError, match="mass_per_area"):
        tr.ChuteSettings(mass_per_area=0.0)
    assert tr.lower_is_better(17.6, 0.53) == "parachute" and tr.lower_is_better(0.7, 4.9) == "rotor"
    assert tr.lower_is_better(math.inf, 1.1) == "parachute" and tr.lower_is_better(1.0, 1.005) == "equal"


def test_canopy_for_speed_reports_infeasible_and_heavier_cloth_costs_area():
    assert tr.canopy_for_speed(0.1)["feasible"] is False
    light = tr.canopy_for_speed(5.95, tr.ChuteSettings(mass_per_area=0.04))
    heavy = tr.canopy_for_speed(5.95, tr.ChuteSettings(mass_per_area=0.3))
    assert light["s0_m2"] < heavy["s0_m2"] and light["touchdown_speed_m_s"] == pytest.approx(5.95)


# --------------------------------------------------------------------------------------------
# the notebook at quick size
# --------------------------------------------------------------------------------------------
_spec = importlib.util.spec_from_file_location("run_studies", ROOT / "build_tools" / "run_studies.py")
run_studies = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(run_studies)


@pytest.fixture(scope="module")
def trade_study(tmp_path_factory):
    pytest.importorskip("papermill")
    from autorotation.studies import report as rp

    out = tmp_path_factory.mktemp("recovery_trade")
    declared = rp.parameter_cell(ROOT / "studies" / "recovery_trade.ipynb")
    args = ["--quick", "--no-html", "--only", "recovery_trade", "--out", str(out)]
    for k, p in declared.items():
        if k not in ("quick", "results_json"):
            args += ["-p", f"{k}={p['default']!r}"]
    assert run_studies.main(args) == 0, (out / "summary.json").read_text()
    doc = json.loads((out / "recovery_trade_results.json").read_text())
    assert set(declared) <= set(doc["parameters"])
    doc["figures_dir"] = str(out / "figures")
    return doc


def test_trade_notebook_rows_and_invariants(trade_study):
    r = trade_study["results"]
    bases = {row["basis"].split(")")[0] + ")" for row in r["table"]}
    assert bases == {"(a)", "(b)", "(c)", "(d)", "(e)", "(f)"}
    rotor = r["rotor"]
    goal = r["same_speed"]["paper goal"]
    assert goal["touchdown_speed_m_s"] == pytest.approx(trade_study["parameters"]["goal_speed_m_s"], rel=1e-9)
    # sized for stage + canopy: the total mass is the stage's plus the canopy's
    assert goal["total_mass_kg"] == pytest.approx(19.0 + goal["mass_kg"])
    # the rotor's drift is its descent simulated in the wind (simulation.landing.rotor_landing): in a
    # constant wind it starts at rest and never overtakes the air, so it stays below the wind speed
    # times its time in the air; it catches up by touchdown (within 5 % of w, below), but slowly while
    # the rotor is stalled after deployment, where the radial flow's drag is friction only: 913 m in
    # 5 m/s over 222.8 s, 0.82 of w x descent time (simulate_descent, numpy and compiled alike)
    w = trade_study["parameters"]["wind_ref_m_s"]
    d_rotor = r["drift"]["rotor"]["drift_m"]["constant"]
    assert 0.7 * w * rotor["descent_time_s"] < d_rotor < w * (rotor["descent_time_s"] + rotor["deploy"]["t_s"])
    assert r["drift"]["rotor"]["touchdown_horizontal_speed_m_s"]["constant"] == pytest.approx(w, rel=0.05)
    for k, d in r["drift"].items():
        assert d["drift_m"]["power law"] > d["drift_m"]["constant"]    # the descents start far above 10 m
    # the canopies flown through the winds (simulation.parachute_descent): the quasi-steady drift (moving
    # with the air from deployment) within 1 % of the simulated one for one canopy (measured 0.25 %), 3 % for
    # the drogue + main (its main's transient at 300 m and the drogue's; measured 2.1 %); in the constant
    # wind they land at its speed; under the power law (0 at the ground) they lag the shear: between
    # 0 and the wind at 10 m
    for lab, tol in (("goal canopy", 0.01), ("dual deployment", 0.03)):
        d = r["drift"][lab]
        for k in ("constant", "power law"):
            assert d["simulated_drift_m"][k] == pytest.approx(d["drift_m"][k], rel=tol)
        assert d["touchdown_horizontal_speed_m_s"]["constant"] == pytest.approx(w, rel=1e-3)
        assert 0.5 * w < d["touchdown_horizontal_speed_m_s"]["power law"] < w
    o = r["opening"]["goal canopy"]
    assert o["force_N"] == pytest.approx(o["cx"] * o["x1"] * o["steady_drag_N"], rel=1e-12)
    assert r["opening_vs_rotor"]["parachute_a_v_g"] > r["opening_vs_rotor"]["rotor_max_g"]
    assert rotor["deploy"]["h_m"] == pytest.approx(2953.27, abs=0.05)
    figs = {f["name"] for f in r["report"]["figures"]}
    assert figs == {"same-speed", "same-mass-volume", "opening-load", "descent-drift", "flare"}
    assert all((Path(trade_study["figures_dir"]) / f"recovery_trade-{n}.png").exists() for n in figs)
    # (f) the structural-mass GA optimum: heavier than the thesis table 1 rotor, its simulated drift in a constant
    # wind below the wind speed times its time in the air, and the canopy for its speed lands at that speed
    sr = r["structural_rotor"]
    assert sr["rotor"]["recovery_mass_kg"] > rotor["recovery_mass_kg"]
    # (about 100 s to 80 % of the wind speed with the D-spar's structural masses at 31-34 rad/s;
    # 0.82 of w x t measured from 3000 m)
    assert 0.6 * w * sr["rotor"]["descent_time_s"] < sr["drift_rotor_m"]["constant"] \
        < w * (sr["rotor"]["descent_time_s"] + sr["rotor"]["deploy"]["t_s"])
    assert sr["canopy"]["touchdown_speed_m_s"] == pytest.approx(sr["rotor"]["touchdown_speed_m_s"], rel=1e-9)


def test_trade_notebook_rejects_bad_parameters(tmp_path):
    papermill = pytest.importorskip("papermill")
    with pytest.raises(papermill.PapermillExecutionError) as exc:
        papermill.execute_notebook(str(ROOT / "studies" / "recovery_trade.ipynb"), str(tmp_path / "o.ipynb"),
                                   parameters=dict(quick=True, canopy="ringsail",
                                                   results_json=str(tmp_path / "r.json")),
                                   kernel_name="python3", cwd=str(tmp_path), progress_bar=False)
    assert exc.value.ename == "ParameterError" and "ringsail" in str(exc.value.evalue)
    assert not (tmp_path / "r.json").exists()


def test_band_text_gives_the_range_and_its_count():
    assert tr.band_text([8.4846, 9.4601, 8.55]) == " (8.48-9.46 over 3 inflow models)"
    assert tr.band_text([8.48], ".2f") == "" and tr.band_text([None, 8.48]) == ""
    assert tr.band_text([0.53, 0.42], ".2f", "models") == " (0.42-0.53 over 2 models)"


def test_horizontal_touchdown_text_is_zero_by_construction_only_in_still_air():
    """Still air, no horizontal start: the rotor's descent has no horizontal state (its summary says 0)
    and a non-zero value would break the construction; in a wind the value is printed as it is."""
    from autorotation.physics.wind import WindProfile
    from autorotation.simulation.descent import Scenario, landing_fields

    still = Scenario()
    assert not still.horizontal
    v0 = landing_fields({"t": [0.0, 1.0]})["touchdown_horizontal_speed_m_s"]
    assert tr.horizontal_touchdown_text(v0, still) == "0.00 m/s across (still air: 0 by construction)"
    with pytest.raises(ValueError, match="still-air"):
        tr.horizontal_touchdown_text(0.3, still)
    windy = Scenario(wind=WindProfile("constant", 5.0, 270.0))
    assert tr.horizontal_touchdown_text(4.846, windy) == "4.85 m/s across"
