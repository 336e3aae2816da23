"""The compiled six-degree-of-freedom descent (native/six_dof_codegen.py, native/c6/ar_six_dof.c,
simulation/six_dof_compiled.py) against the numpy model it is generated from."""
import math
from dataclasses import replace

import numpy as np
import pytest

from autorotation.physics.flapping import HubFlap
from autorotation.physics.wind import WindProfile
from autorotation.simulation.descent import simulate_descent
from autorotation.simulation.scenario import Design, Scenario
from autorotation.simulation.six_dof import SixDofModel, axial_state
from autorotation.simulation.six_dof_descent import simulate_six_dof_descent

six_dof_library = pytest.importorskip("autorotation.native.six_dof_library")
from autorotation.native import six_dof_codegen  # noqa: E402
from autorotation.native.expressions import polar_data  # noqa: E402
from autorotation.simulation.six_dof_compiled import config  # noqa: E402

SHORT = Scenario(h0_m=200.0, t_deploy_s=1.0)   # the stowed fall, the spin-up, touchdown (or the tilt limit)
WIND8 = WindProfile(kind="constant", speed_ref_m_s=8.0, direction_from_deg=270.0)
POWER = WindProfile(kind="power_law", speed_ref_m_s=8.0, direction_from_deg=200.0)
RTOL = 1e-8
# compiled (RK45) against numpy (DOP853), both at RTOL: the states' fields differ by the integrators'
# global errors, measured 1.3e-7 .. 1.3e-6 relative at 1e-8 (the polar table's kinks make the
# step control's local error accumulate): 1000 RTOL.  a_v, a_ang (max_decel, max_a_ang...): the
# numpy table differences its dense output over +-1 ms, the compiled one differentiates its
# interpolant: measured 3.6e-5 (still air) and 1.4e-4 (8 m/s wind, at the tilt limit); 1e-3.
TOL_STATE, TOL_RATE = 1000 * RTOL, 1e-3
STATE_FIELDS = ("deploy_height_m", "deploy_speed_m_s", "touchdown_time_s", "touchdown_speed_m_s",
                "omega_touchdown_rad_s", "cdr_max", "total_mass_kg", "landing_x_m", "landing_y_m",
                "touchdown_horizontal_speed_m_s", "max_tilt_deg", "attitude_diverged_time_s",
                "attitude_diverged_height_m", "attitude_diverged_x_m", "attitude_diverged_y_m",
                "spin_up_end_time_s")
RATE_FIELDS = ("max_decel_m_s2", "max_a_ang_rad_s2")


@pytest.fixture(scope="module")
def kernel_for():
    try:
        six_dof_library.kernel(SixDofModel(Design(), Scenario(dof=6)))
    except six_dof_library.NativeUnavailable as e:
        pytest.skip(f"no compiled 6-DOF kernel here: {e}")

    def make(model, sc):
        k = six_dof_library.kernel(model)
        k.set_model(six_dof_codegen.parameters(model), model.x_sec, six_dof_codegen.tip_weights(model),
                    polar_data(model.rotor.polar), config(sc, model.flap, 1e-8, 15.0, 0.2, 0.0))
        return k
    return make


def _perturbed(model, seed):
    rng = np.random.default_rng(seed)
    s = axial_state(800.0, 11.0, 70.0, model).copy()
    s[3:6] += rng.normal(0.0, 2.0, 3)
    q = np.array([1.0, *rng.normal(0.0, 0.05, 3)])
    s[6:10] = q / np.linalg.norm(q)
    s[10:13] = rng.normal(0.0, 0.1, 3)
    if model.flap == "dynamic":
        s[14:] += rng.normal(0.0, 0.01, 6)
    return s


@pytest.mark.parametrize("flap", ["quasi-steady", "dynamic"])
def test_generated_rates_are_the_numpy_cores(kernel_for, flap):
    """The C rates (environment, inflow fixed point, generated core) equal SixDofModel.rates at
    perturbed states (tilted, rotating, sideslipping, flap off equilibrium) to 1e-12 relative, for two
    designs of different chord, radius, pitch and hub (one library: only n_sections and n_psi are
    baked in, the rest are parameters) in a power-law wind."""
    folders = set()
    for design, hub in ((Design(), HubFlap()),
                        (replace(Design(), chord_m=0.11, radius_m=1.3, theta_rad=math.radians(-1.5)),
                         HubFlap(hinge_offset_m=0.08, flap_spring_N_m_rad=40.0, precone_rad=0.03,
                                 delta3_rad=0.4))):
        sc = Scenario(dof=6, wind=POWER)
        m = SixDofModel(design, sc, hub=hub, flap=flap)
        k = kernel_for(m, sc)
        folders.add(k.folder)
        for seed in range(3):
            s = _perturbed(m, seed)
            want, got = m.rates(0.0, s), k.rates(flap, s)[0]
            scale = np.maximum(np.abs(want), 1e-9 * np.max(np.abs(want)))
            assert np.max(np.abs(got - want) / scale) < 1e-12
            assert np.all(np.abs(want[10:12]) > 0)   # a state with real roll and pitch dynamics
    assert len(folders) == 1


def test_upright_state_has_exactly_zero_lateral_rates(kernel_for):
    """In still air an upright, rate-free state has no lateral force or moment in exact arithmetic;
    the azimuths are paired (psi, psi + pi, exactly negated cosines) so the round-off keeps it so:
    the lateral rates are 0.0, not 1e-16 (which the unstable mode grew to the tilt limit at 65 s)."""
    for flap in ("quasi-steady", "dynamic"):
        sc = Scenario(dof=6)
        m = SixDofModel(Design(), sc, flap=flap)
        s = axial_state(1500.0, 12.0, 60.0, m)
        lateral = [0, 1, 3, 4, 7, 8, 9, 10, 11, 12]
        assert np.all(m.rates(0.0, s)[lateral] == 0.0)
        assert np.all(kernel_for(m, sc).rates(flap, s)[0][lateral] == 0.0)


@pytest.mark.parametrize("wind, flap, ratio", [(None, "quasi-steady", 10.0), (WIND8, "dynamic", 10.0),
                                               (WIND8, "quasi-steady", 0.2)])
def test_compiled_descent_matches_numpy(kernel_for, wind, flap, ratio):
    """The whole descent (stowed fall, rigid spin-up, flapping, touchdown or the tilt limit) through
    the compiled kernel and through numpy/scipy, both at rtol 1e-8: every summary field within the
    tolerances derived above; the same end (touchdown in still air, the tilt limit in the 8 m/s
    wind: after the spin-up with flap dynamics, with the blades still rigid at ratio 0.2).  (With
    quasi-steady flapping from ratio 10 in this wind both paths fail alike 0.01 s after the spin-up,
    the quasi-steady flapping singular at omega ~ 2 rad/s.)"""
    sc = replace(SHORT, dof=6, wind=wind)
    kw = dict(rtol=RTOL, flap=flap, spin_up_inflow_ratio=ratio)
    c = simulate_six_dof_descent(Design(), sc, backend="native", **kw).summary
    n = simulate_six_dof_descent(Design(), sc, backend="numpy", **kw).summary
    assert c["integrator"].startswith("compiled") and n["integrator"].startswith("numpy")
    assert c["attitude_diverged"] == n["attitude_diverged"]
    assert c["attitude_diverged_reason"] == n["attitude_diverged_reason"]
    assert (wind is not None) == c["attitude_diverged"]   # the default design is unstable in wind
    # a position is compared on the scale of the horizontal displacement (the cross-wind y of a few
    # mm beside an x of metres carries the x's absolute error)
    for pre in ("landing", "attitude_diverged"):
        if n.get(f"{pre}_x_m") is not None:
            scale = math.hypot(n[f"{pre}_x_m"], n[f"{pre}_y_m"])
            for k in (f"{pre}_x_m", f"{pre}_y_m"):
                assert c[k] == pytest.approx(n[k], rel=TOL_STATE, abs=TOL_STATE * scale), k
    for fields, tol in ((STATE_FIELDS, TOL_STATE), (RATE_FIELDS, TOL_RATE)):
        for k in fields:
            if n.get(k) is None:
                assert c.get(k) is None, k
            elif not k.endswith(("_x_m", "_y_m")):
                assert c[k] == pytest.approx(n[k], rel=tol, abs=1e-9), k


def test_upright_compiled_descent_equals_the_compiled_translation_only_one(kernel_for):
    """Zero wind, upright, no rates: the compiled 6-DOF descent against the compiled translation-only
    one (flare included), both at rtol 1e-12.  The rates are the same to 1e-15 (above and
    tests/test_six_dof.py); the integrators are not (RK45 on 14 states against RK45/ROS34PW2 on 3,
    different step sequences), so the summaries differ by the integrators' global errors: measured
    3e-10 (touchdown time) .. 2.5e-9 (rotor speed at touchdown) for the states, 1.2e-8 .. 1e-7 for the
    angular acceleration's peaks (a_ang from the RK45 interpolant's derivative against the exact
    rates).  No lateral motion at all."""
    sc = replace(SHORT, flare_height_m=20.0, flare_theta_rad=math.radians(2.0))
    r3 = simulate_descent(Design(), sc, rtol=1e-12, backend="native").summary
    r6 = simulate_six_dof_descent(Design(), replace(sc, dof=6), rtol=1e-12, backend="native",
                                  spin_up_inflow_ratio=10.0).summary
    assert r6["attitude_diverged"] is False and r6["flare_start_time_s"] is not None
    for k in ("deploy_height_m", "deploy_speed_m_s", "total_mass_kg"):
        assert r6[k] == pytest.approx(r3[k], rel=1e-12), k
    for k in ("touchdown_time_s", "touchdown_speed_m_s", "flare_start_time_s"):
        assert r6[k] == pytest.approx(r3[k], rel=2e-9), k
    for k in ("omega_touchdown_rad_s", "cdr_max", "max_decel_m_s2"):
        assert r6[k] == pytest.approx(r3[k], rel=1e-8), k
    assert r6["max_a_ang_rad_s2"] == pytest.approx(r3["max_a_ang_rad_s2"], rel=1e-7)
    for k in ("landing_x_m", "landing_y_m", "drift_m", "touchdown_horizontal_speed_m_s", "max_tilt_deg",
              "touchdown_tilt_deg", "touchdown_p_deg_s", "touchdown_q_deg_s"):
        assert r6[k] == 0.0, k


def test_flap_dynamics_cost_about_the_quasi_steady_rate_evaluations(kernel_for):
    """The whole still-air descent of the default design at rtol 1e-6 with flap dynamics (the flap
    modes, |lambda| ~ Omega, integrated by ROS34PW2, native/c6/ar_six_dof_ros.c) takes at most 1.5x
    the rate evaluations of the quasi-steady flapping's (RK45): measured 2,995 against 2,602, where
    RK45 took 23,224 for the flap dynamics.  And it lands as the quasi-steady one: touchdown time and
    speed within 1e-4 relative (measured 3e-5 and 7e-6: the flap lag and the two integrators)."""
    run = lambda flap: simulate_six_dof_descent(Design(), Scenario(dof=6), rtol=1e-6, flap=flap, output_dt=1.0,
                                                backend="native").summary
    qs, dyn = run("quasi-steady"), run("dynamic")
    assert not dyn["attitude_diverged"] and not qs["attitude_diverged"]
    assert dyn["n_rhs_evaluations"] <= 1.5 * qs["n_rhs_evaluations"]
    for k in ("touchdown_time_s", "touchdown_speed_m_s", "omega_touchdown_rad_s"):
        assert dyn[k] == pytest.approx(qs[k], rel=1e-4), k


def test_unknown_backend_is_refused():
    with pytest.raises(ValueError, match="backend must be one of"):
        simulate_six_dof_descent(Design(), replace(SHORT, dof=6), backend="fortran")


def test_without_a_compiler_auto_falls_back_to_numpy_with_one_warning(monkeypatch, tmp_path):
    """No C compiler and an empty cache: "native" raises NativeUnavailable naming the reason, "auto"
    warns once with it and runs the numpy path."""
    import threading

    from autorotation.native import library
    from autorotation.simulation import six_dof_descent

    monkeypatch.setenv("AUTOROTATION_CACHE", str(tmp_path))
    monkeypatch.setattr(library, "find_compiler", lambda: None)
    monkeypatch.setattr(six_dof_library, "_local", threading.local())
    monkeypatch.setattr(six_dof_descent, "_WARNED", [])
    sc = Scenario(h0_m=15.0, t_deploy_s=0.3, dof=6)
    with pytest.raises(six_dof_library.NativeUnavailable, match="no C compiler"):
        simulate_six_dof_descent(Design(), sc, backend="native")
    with pytest.warns(RuntimeWarning, match="compiled 6-DOF path unavailable .no C compiler"):
        s = simulate_six_dof_descent(Design(), sc, backend="auto", rtol=1e-6).summary
    assert s["integrator"].startswith("numpy")
