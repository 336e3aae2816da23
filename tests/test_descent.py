"""Descent simulation: the paper's qualitative findings, convergence, batch mode, CLI, bad input."""
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from autorotation.cli import main as cli_main
from autorotation.simulation.descent import (Design, Scenario, simulate_batch, simulate_descent,
                                  simulate_fixed_step)

GA = Design()  # paper table 1


@pytest.fixture(scope="module")
def ga():
    return simulate_descent(GA, Scenario(), rtol=1e-7)


def test_deploy_state_of_the_freefall(ga):
    s = ga.summary
    # 3.09 s of free fall from 3000 m: v ~ g t, h ~ h0 - g t^2/2 (drag < 1 % of weight)
    assert 0.99 * 9.82 * 3.09 < s["deploy_speed_m_s"] < 9.82 * 3.09
    assert s["deploy_height_m"] == pytest.approx(3000 - 0.5 * 9.82 * 3.09 ** 2, abs=0.5)


def test_two_acceleration_peaks_with_the_blade_fully_stalled_between(ga):
    peaks = ga.summary["a_v_peaks"]
    assert len(peaks) == 2, peaks
    (t1, a1), (t2, a2) = peaks
    assert a1 > 0 and a2 > 0 and t2 - t1 > 30.0
    tb = ga.table
    between = (tb["t"] > t1 + 5) & (tb["t"] < t2 - 10)
    assert np.all(tb["stalled_fraction"][between] > 0.999)  # fully stalled (paper 2.2.2)
    end = tb["t"] > tb["t"][-1] - 5
    assert np.all(tb["stalled_fraction"][end] < 0.5)  # partially stalled at the end


def test_terminal_state_is_steady_autorotation(ga):
    """Before the ground: Q ~ 0 (a_ang ~ 0) and T + D ~ W (a_v ~ 0), section 2.1."""
    tb = ga.table
    last = tb["t"] > tb["t"][-1] - 20
    assert np.max(np.abs(tb["a_ang"][last])) < 0.05 * ga.summary["max_a_ang_rad_s2"]
    assert np.max(np.abs(tb["a_v"][last])) < 0.01 * 9.81


def test_paper_design_lands_in_its_terminal_equilibrium(ga):
    s = ga.summary
    assert s["terminal_equilibrium"] is True and s["equilibrium_window_s"] == 10.0
    assert s["max_rel_a_v_in_window_per_s"] <= s["equilibrium_rate_tol_per_s"]
    assert s["max_rel_a_ang_in_window_per_s"] <= s["equilibrium_rate_tol_per_s"]
    assert s["time_since_stall_exit_s"] > 60 and s["time_since_last_a_v_peak_s"] > 60
    assert s["equilibrium_window_end_s"] == s["touchdown_time_s"]


ISSUE18 = Design.from_deg(-2.7916217527957907, nb=4, radius_m=2.926155891965321,
                          chord_m=0.14925864915408146)


@pytest.mark.parametrize("backend", ["native", "numpy"])
def test_touchdown_mid_transition_is_not_an_equilibrium(backend):
    """Issue 18: from 3000 m this design lands ~7 s after its stall exit, still decelerating, at
    6.77 m/s (omega 26.8 rad/s); from 6000 m it has settled, at 7.27 m/s (omega 44.8 rad/s)."""
    if backend == "native":
        pytest.importorskip("autorotation.native.descent")
    lo = simulate_descent(ISSUE18, Scenario(h0_m=3000.0), backend=backend).summary
    hi = simulate_descent(ISSUE18, Scenario(h0_m=6000.0), backend=backend).summary
    assert lo["terminal_equilibrium"] is False and hi["terminal_equilibrium"] is True
    assert lo["time_since_stall_exit_s"] < lo["equilibrium_window_s"] < hi["time_since_stall_exit_s"]
    assert lo["max_rel_a_ang_in_window_per_s"] > 10 * lo["equilibrium_rate_tol_per_s"]
    # the transient's speed is the overshoot below the equilibrium (the "better" design was timing)
    assert lo["touchdown_speed_m_s"] < 0.95 * hi["touchdown_speed_m_s"]
    assert lo["omega_touchdown_rad_s"] < 0.7 * hi["omega_touchdown_rad_s"]


def test_flare_equilibrium_is_judged_before_the_flare_starts(ga):
    fl = simulate_descent(GA, Scenario().with_flare(20.0, 0.0)).summary
    assert fl["equilibrium_window_end_s"] == fl["flare_start_time_s"] < fl["touchdown_time_s"]
    assert fl["terminal_equilibrium"] is True   # the flare's own deceleration is not a transient


def test_batch_touchdown_state_flags_the_same_transient():
    from autorotation.simulation.touchdown import touchdown_state

    d = ISSUE18
    for h0, want in ((3000.0, False), (6000.0, True)):
        sc = Scenario(h0_m=h0)
        out = simulate_batch([d.nb], [d.radius_m], [d.chord_m], [d.theta_rad], sc)
        st = touchdown_state([d.nb], [d.radius_m], [d.chord_m], [d.theta_rad], sc,
                             out["touchdown_speed_m_s"], out["omega_touchdown_rad_s"])
        assert bool(st["equilibrium"][0]) is want, (h0, st)


def test_small_rotor_cannot_decelerate_and_heavy_rotor_is_worse():
    r04 = simulate_descent(Design(radius_m=0.4)).summary
    r2 = simulate_descent(Design(radius_m=2.0)).summary
    r3 = simulate_descent(Design(radius_m=3.0)).summary
    assert r04["touchdown_speed_m_s"] > 3 * r2["touchdown_speed_m_s"]
    assert r3["touchdown_speed_m_s"] > r2["touchdown_speed_m_s"]  # weight penalty (paper 3.2.1)


def test_theta_above_which_the_blade_stays_stalled():
    """Paper 3.2.3: above a pitch the blades never leave the fully stalled state (no 2nd peak)."""
    n_peaks = {th: len(simulate_descent(Design.from_deg(th)).summary["a_v_peaks"])
               for th in (-4.0, -3.0, -2.0)}
    assert n_peaks[-4.0] >= 2 and n_peaks[-3.0] >= 2
    assert n_peaks[-2.0] == 1
    stalled = simulate_descent(Design.from_deg(-2.0)).summary["touchdown_speed_m_s"]
    assert stalled > 1.5 * simulate_descent(Design.from_deg(-3.0)).summary["touchdown_speed_m_s"]


def test_touchdown_speed_converges_as_tolerance_tightens():
    ref = simulate_descent(GA, rtol=1e-9).summary["touchdown_speed_m_s"]
    errs = [abs(simulate_descent(GA, rtol=r).summary["touchdown_speed_m_s"] - ref)
            for r in (1e-4, 1e-6)]
    assert errs[1] < errs[0] and errs[1] < 1e-4


def test_fixed_step_thesis_scheme_converges_to_the_adaptive_solution(ga):
    ref = ga.summary["touchdown_time_s"]
    e1 = abs(simulate_fixed_step(GA, dt=0.1)["touchdown_time_s"] - ref)
    e2 = abs(simulate_fixed_step(GA, dt=0.025)["touchdown_time_s"] - ref)
    assert e2 < e1 / 2.5  # first order: ~4x smaller for a 4x smaller step
    assert e1 < 0.5  # s, and it converges to the adaptive solution


def test_flare_lowers_touchdown_speed_at_higher_load(ga):
    fl = simulate_descent(GA, Scenario().with_flare(20.0, 0.0)).summary
    assert fl["touchdown_speed_m_s"] < 0.8 * ga.summary["touchdown_speed_m_s"]
    assert fl["flare_start_time_s"] is not None
    assert fl["max_g"] > ga.summary["max_g"]


def test_momentum_inflow_model_runs_and_stays_close_to_paper_inflow(ga):
    m = simulate_descent(GA, Scenario(inflow="momentum")).summary
    assert m["touchdown_speed_m_s"] == pytest.approx(ga.summary["touchdown_speed_m_s"], rel=0.05)


def test_batch_mode_matches_single_descents():
    nb = np.array([3, 4, 5]); R = np.array([1.5, 1.9213, 2.2]); c = np.array([0.08, 0.0926, 0.1])
    th = np.radians([-3.5, -2.8123, -4.0])
    out = simulate_batch(nb, R, c, th, rtol=1e-7)
    for i in range(3):
        s = simulate_descent(Design(nb=int(nb[i]), radius_m=R[i], chord_m=c[i], theta_rad=th[i]),
                             rtol=1e-8).summary
        assert out["touchdown_speed_m_s"][i] == pytest.approx(s["touchdown_speed_m_s"], rel=1e-4)
        assert out["touchdown_time_s"][i] == pytest.approx(s["touchdown_time_s"], rel=1e-4)
        assert out["total_mass_kg"][i] == pytest.approx(s["total_mass_kg"], rel=1e-12)


@pytest.mark.parametrize("kw,name", [(dict(radius_m=0.0), "radius_m"), (dict(theta_rad=1.0), "theta"),
                                     (dict(n_sections=-3), "n_sections")])
def test_bad_design_rejected(kw, name):
    with pytest.raises(ValueError, match=name):
        simulate_descent(Design(**kw))


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")   # the numpy geometry's pi R^2 on the way
@pytest.mark.parametrize("backend", ["native", "numpy"])
@pytest.mark.parametrize("radius_m, field", [(1e200, "blade_mass_kg is inf"), (1e100, "inertia_kg_m2 is inf")])
def test_a_radius_that_overflows_the_mass_model_is_a_value_error(backend, radius_m, field):
    """The thesis fit N_b 0.4 R^2.6 overflows a float64 from R ~ 1e118 m, its inertia (~R^4.6) from
    ~1e67 m: once an IndexError (1e200: NaN rates, an empty table) or a rotor of infinite inertia
    that never turned (1e100), now a ValueError naming radius_m and its value before any integration."""
    if backend == "native":
        pytest.importorskip("autorotation.native.descent")
    with pytest.raises(ValueError, match=re.escape(f"radius_m must give a finite rotor mass, got {radius_m:g} m:")
                       + ".*" + field):
        simulate_descent(Design(radius_m=radius_m), backend=backend)


@pytest.mark.parametrize("kw,name", [(dict(h0_m=250_000.0), "h0_m"), (dict(h0_m=-5.0), "h0_m"),
                                     (dict(inflow="vortex"), "inflow"), (dict(t_deploy_s=-1.0), "t_deploy_s"),
                                     (dict(flare_height_m=5000.0), "flare_height_m")])
def test_bad_scenario_rejected(kw, name):
    with pytest.raises(ValueError, match=name):
        simulate_descent(GA, Scenario(**kw))


def test_cli_json_has_the_summary_fields(capsys):
    assert cli_main(["descent", "--json", "--flare-height", "20"]) == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("deploy_height_m", "deploy_speed_m_s", "touchdown_time_s", "touchdown_speed_m_s",
              "max_decel_m_s2", "max_g", "omega_touchdown_rad_s", "cdr_max", "cdr_final", "total_mass_kg"):
        assert math.isfinite(out[k]), k


def test_cli_bad_input_is_one_line_exit_2():
    p = subprocess.run([sys.executable, "-m", "autorotation.cli", "descent", "--radius", "-1"],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip().count("\n") == 0 and "--radius must be > 0 m" in p.stderr  # the flag
    assert "Traceback" not in p.stderr


def test_cli_writes_csv_and_plot(tmp_path):
    csv, png = tmp_path / "d.csv", tmp_path / "d.png"
    assert cli_main(["descent", "--csv", str(csv), "--plot", str(png)]) == 0
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert data["h"][-1] == 0.0 and data["t"][0] == 0.0
    assert png.stat().st_size > 10_000
