"""The closed-loop flare (autorotation.control.closed_loop): sensors, Kalman filter, servo, control
laws, the N-sample plant and the Monte Carlo (docs/closed_loop.md)."""
import math
from dataclasses import replace

import numpy as np
import pytest

from conftest import made_up_schedule

from autorotation import control as oc
from autorotation.control.closed_loop import (ActuatorSpec, ClosedLoopDispersion, SensorSpec,
                                              make_controller, simulate_closed_loop)
from autorotation.control.closed_loop import actuator as act
from autorotation.control.closed_loop import dispersion as dsp
from autorotation.control.closed_loop import estimator as kf
from autorotation.control.closed_loop import sensors as sen
from autorotation.control.closed_loop.plant import Plant, gust_up, vrs_weight
from autorotation.simulation.descent import Design, DescentModel, Scenario

DESIGN, SCENARIO = Design(), Scenario()
PERFECT = dict(sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=dsp.NONE)


@pytest.fixture(scope="module")
def flare():
    res = oc.solve_optimal_flare(DESIGN, SCENARIO)
    assert res.converged
    return res


@pytest.fixture(scope="module")
def replay(flare):
    return oc.replay_fast(flare).summary


# ------------------------------------------------------------------ sensors, filter, servo


def test_accelerometer_noise_follows_the_density():
    """230 ug/sqrt(Hz) white over the Nyquist band of 50 Hz: sigma = 230e-6 g0 sqrt(25)."""
    rng = np.random.default_rng(0)
    z = sen.accelerometer(np.zeros(200_000), 0.0, rng.standard_normal(200_000), sen.NOMINAL, 0.02)
    assert np.std(z) == pytest.approx(230e-6 * 9.80665 * 5.0, rel=0.01)


def test_altimeter_latency_bias_dropout_and_range():
    spec = SensorSpec(alt_range_m=40.0)
    z, ok = sen.altimeter(np.array([10.0, 50.0, 10.0]), 0.1, np.zeros(3), np.array([False, False, True]), spec)
    assert z.tolist() == pytest.approx([10.1, 50.1, 10.1])
    assert ok.tolist() == [True, False, False]   # beyond 40 m; lost


def test_kalman_filter_converges_and_estimates_the_accelerometer_bias():
    """A constant-speed descent seen by a biased accelerometer and a noise-free altimeter: the
    filter's speed error dies out and its bias state finds the accelerometer's bias."""
    spec = SensorSpec(alt_noise_m=0.0, alt_rate_hz=50.0)
    dt = 0.02
    gain = kf.steady_gain(spec, dt)
    tau = kf.time_constant_s(gain, dt)
    assert 0.05 < tau < 5.0
    h, v, bias = 50.0, 8.0, 0.3
    x = (np.array([h]), np.array([6.0]), np.array([0.0]))   # 2 m/s speed error at the start
    for _ in range(int(8 * tau / dt)):
        x = kf.update(x, np.array([h]), np.array([True]), gain)
        x = kf.predict(x, 9.80665 + bias, 9.80665, dt)   # the sensed force: g (steady) + the bias
        h -= v * dt
    assert abs(x[1][0] - v) < 0.02 and abs(x[2][0] - bias) < 0.01


def test_servo_rate_limit_deadband_and_travel():
    p = ActuatorSpec(rate_limit_deg_s=60.0, bandwidth_hz=0.0, deadband_deg=0.2).params(0.02)
    th = act.servo_step(np.zeros(3), np.radians([10.0, 0.05, -40.0]), p)
    assert np.degrees(th).tolist() == pytest.approx([1.2, 0.0, -1.2])   # 60 deg/s x 0.02 s; deadband
    th = np.zeros(1)
    for _ in range(200):
        th = act.servo_step(th, np.radians([-40.0]), p)
    assert math.degrees(th[0]) == pytest.approx(-10.0)                    # travel
    lag = ActuatorSpec(rate_limit_deg_s=0.0, bandwidth_hz=5.0, deadband_deg=0.0).params(0.02)
    th = act.servo_step(np.zeros(1), np.full(1, 0.1), lag)                # first order, exact step
    assert th[0] == pytest.approx(0.1 * (1.0 - math.exp(-2 * math.pi * 5.0 * 0.02)))


@pytest.mark.parametrize("bad", [dict(alt_noise_m=-1.0), dict(alt_rate_hz=0.0), dict(alt_dropout=1.0)])
def test_sensor_spec_refuses_bad_figures(bad):
    with pytest.raises(ValueError):
        SensorSpec(**bad)


# ------------------------------------------------------------------ plant


def test_plant_is_the_descent_model():
    """The N-sample plant with per-sample mass and temperature gives each sample's DescentModel
    rates (no second copy of the physics)."""
    smp = dict(mass_factor=np.array([0.95, 1.0, 1.05]), temperature_offset_K=np.array([-10.0, 0.0, 12.0]))
    plant = Plant(DESIGN, SCENARIO, smp)
    h, v, w, th = np.full(3, 30.0), np.array([8.0, 8.5, 9.0]), np.full(3, 79.0), np.full(3, DESIGN.theta_rad)
    _, dv, dw, _, _ = plant.rates(h, v, w, th, 0.0, 0.0)
    for j in range(3):
        m = DescentModel(DESIGN.geometry(), replace(SCENARIO, mass_factor=float(smp["mass_factor"][j]),
                                                    temperature_offset_K=float(smp["temperature_offset_K"][j])))
        _, dv_j, dw_j = m.rates(float(h[j]), float(v[j]), float(w[j]), float(th[j]), True)
        assert dv[j] == pytest.approx(dv_j, rel=1e-12) and dw[j] == pytest.approx(dw_j, rel=1e-12)


def test_disturbance_shapes():
    assert gust_up(np.array([45.0, 40.0, 35.0, 20.0]), 2.0, 45.0, 10.0).tolist() == pytest.approx([0, 2.0, 0, 0])
    w = vrs_weight(np.array([0.0, 1.05, 1.8, 3.0]))
    assert w.tolist() == pytest.approx([0.0, 1.0, 0.0, 0.0])


# ------------------------------------------------------------------ the loop


def test_open_loop_schedule_in_the_loop_reproduces_the_compiled_replay(flare, replay):
    """Perfect sensors and servo, no dispersion: the optimal schedule against time flown in this
    loop's fixed-step plant lands as the compiled replay (adaptive, rtol 1e-7) does."""
    res = simulate_closed_loop(make_controller("open-loop", flare=flare), n=1, rate_hz=100.0, **PERFECT)
    assert res.touchdown_speed_m_s[0] == pytest.approx(replay["touchdown_speed_m_s"], abs=0.01)


def test_tracking_with_perfect_knowledge_lands_as_the_optimum(flare, replay):
    """With perfect sensors and servo the tracking law (feed-forward scheduled on height, with and
    without its speed feedback) lands between the optimum (0 m/s in the OCP) and the open-loop
    replay + 0.05 m/s: scheduling the pitch on the height is already a feedback, and it takes out
    part of the replay's 0.14 m/s model gap (measured: 0.054 m/s feed-forward only, 0.037 m/s with
    the feedback, the replay 0.140 m/s; docs/closed_loop.md)."""
    ff = simulate_closed_loop(make_controller("tracking", flare=flare, k_v_deg_per_m_s=0.0), n=1, **PERFECT)
    fb = simulate_closed_loop(make_controller("tracking", flare=flare), n=1, **PERFECT)
    v_replay = replay["touchdown_speed_m_s"]
    for res in (ff, fb):
        assert 0.0 <= res.touchdown_speed_m_s[0] <= v_replay + 0.05
        assert res.peak_g[0] == pytest.approx(flare.peak_g, abs=0.05)


def test_step_flare_on_the_true_height_is_the_paper_flare():
    ref = oc.step_flare_descent(DESIGN, SCENARIO, 20.0, 0.0).summary["touchdown_speed_m_s"]
    res = simulate_closed_loop("step", n=1, **PERFECT)
    assert res.touchdown_speed_m_s[0] == pytest.approx(ref, abs=0.01)


def test_same_seed_same_numbers_and_another_seed_others(flare):
    c = make_controller("tracking", flare=flare)
    kw = dict(n=60, seed=7, t_max_s=15.0)
    a = simulate_closed_loop(c, **kw)
    b = simulate_closed_loop(c, **kw)
    other = simulate_closed_loop(c, n=60, seed=8, t_max_s=15.0)
    assert np.array_equal(a.touchdown_speed_m_s, b.touchdown_speed_m_s)
    assert not np.array_equal(a.touchdown_speed_m_s, other.touchdown_speed_m_s)
    assert a.stats["touchdown_speed_p95_m_s"] == b.stats["touchdown_speed_p95_m_s"]


def test_nominal_errors_spread_the_touchdown(flare):
    """Sensor errors and dispersions can only spread the landings of the perfect loop: the nominal
    Monte Carlo's p95 lies above the perfect-knowledge touchdown, and the step flare never gets
    below the paper's 6.6 m/s by much (its touchdown is set by its trigger, not by feedback)."""
    perfect = simulate_closed_loop(make_controller("tracking", flare=flare), n=1, **PERFECT)
    nominal = simulate_closed_loop(make_controller("tracking", flare=flare), n=100, seed=1)
    assert nominal.stats["touchdown_speed_p95_m_s"] > perfect.touchdown_speed_m_s[0]
    assert nominal.stats["not_landed"] == 0
    assert nominal.stats["p_g_above_limit"] == 0.0
    # issue 28's target with the nominal sensors, servo and dispersions (10,000 samples: 0.98 m/s)
    assert nominal.stats["touchdown_speed_p95_m_s"] <= 2.0


@pytest.mark.parametrize("field", ["gust_m_s", "vrs_sigma", "mass_fraction"])
def test_each_disturbance_reaches_the_plant(flare, field):
    """One dispersion alone (true state, ideal servo) spreads the touchdowns that are all alike
    without it."""
    c = make_controller("tracking", flare=flare)
    only = replace(dsp.NONE, **{field: getattr(dsp.NOMINAL, field)})
    res = simulate_closed_loop(c, n=40, seed=4, sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=only)
    base = simulate_closed_loop(c, n=1, sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=dsp.NONE)
    spread = np.ptp(res.touchdown_speed_m_s) + np.ptp(res.peak_g)
    assert spread > 1e-3
    assert np.min(res.peak_g) != np.max(res.peak_g) or field != "gust_m_s"
    assert base.touchdown_speed_m_s[0] == pytest.approx(np.median(res.touchdown_speed_m_s), abs=0.5)


def test_dispersion_factors_have_their_own_streams():
    a = ClosedLoopDispersion().sample(50, 3)
    b = ClosedLoopDispersion().without("mass_fraction").sample(50, 3)
    assert np.all(b["mass_factor"] == 1.0)
    assert np.array_equal(a["gust_amplitude_m_s"], b["gust_amplitude_m_s"])
    assert np.all(np.abs(a["mass_factor"] - 1.0) <= 0.05)


def test_unknown_controller_is_refused():
    with pytest.raises(ValueError, match="controller must be one of"):
        make_controller("pid")


# ------------------------------------------------------------------ command line


def test_cli_prints_the_percentiles(capsys):
    import json

    from autorotation.cli import main

    assert main(["closed-loop-flare", "--controller", "step", "--samples", "8", "--seed", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("touchdown_speed_p50_m_s", "touchdown_speed_p95_m_s", "touchdown_speed_p99_m_s", "g_p99"):
        assert math.isfinite(out[key])
    assert out["touchdown_speed_p50_m_s"] <= out["touchdown_speed_p95_m_s"] <= out["touchdown_speed_p99_m_s"]
    assert out["samples"] == 8 and out["controller"] == "step"


@pytest.mark.parametrize("argv, typed", [(["--samples", "0"], "--samples 0"),
                                         (["--sensor-grade", "-1"], "--sensor-grade -1"),
                                         (["--start-height", "500"], "--start-height 500")])
def test_cli_bad_input_exits_2_with_one_line(argv, typed, capsys):
    from autorotation.cli import main

    with pytest.raises(SystemExit) as e:
        main(["closed-loop-flare", *argv])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and typed in err[0]


# ------------------------------------------------------------------ through controller.fmu
@pytest.mark.parametrize("law", ["tracking", "adaptive"])
def test_law_through_controller_fmu_and_our_master_lands_as_in_process(flare, law):
    """controller.fmu (perfect sensors, ideal servo) commanding rotor.fmu through our master's
    Gauss-Seidel coupling (autorotation.control.closed_loop.cosim) lands within issue 28's 0.05 m/s of
    the in-process loop, with the same peak g to 0.05 g (measured, tracking: 0.0126 against 0.0370
    m/s, 0.4873 against 0.4867 g; adaptive: 0.0328
    against 0.0718 m/s, 0.4906 against 0.4863 g; law 4 run as the tracking law would miss by 0.059
    m/s)."""
    from autorotation.control.closed_loop.cosim import simulate_closed_loop_cosim
    from autorotation.fmi.fmu_set import default_fmu_dir

    if not (default_fmu_dir() / "controller.fmu").is_file():
        pytest.skip("fmus/controller.fmu not built (python build_tools/build_fmus.py --only controller)")
    ideal = dict(perfect_sensors=True, servo_rate_limit=act.IDEAL.rate_limit_deg_s,
                 servo_bandwidth=act.IDEAL.bandwidth_hz, servo_deadband=act.IDEAL.deadband_deg,
                 servo_theta_min=act.IDEAL.theta_min_deg, servo_theta_max=act.IDEAL.theta_max_deg)
    ip = simulate_closed_loop(make_controller(law, flare=flare), n=1, **PERFECT)
    co = simulate_closed_loop_cosim(law, controller_parameters=ideal)
    assert co["landed"] and ip.landed[0]
    assert co["touchdown_speed_m_s"] == pytest.approx(ip.touchdown_speed_m_s[0], abs=0.05)
    assert co["peak_g"] == pytest.approx(ip.peak_g[0], abs=0.05)


# ------------------------------------------------------------------ the plant's rates, the adaptive law, the study's analyses


def test_axial_rates_airspeed_moves_only_the_stage_drag():
    """physics.equations.axial_rates: without ``airspeed`` the drag sees v (bit-identical to
    airspeed = v); with a gust the drag is 1/2 rho Cd A v_air |v_air| and dh/dt stays -v."""
    from autorotation.physics import equations as eom
    from autorotation.physics.body import stage_drag

    v, T, Q, rho, g, m, inertia, cda = np.array([8.0, 9.0]), 2000.0, 40.0, 1.2, 9.80665, 250.0, 3.0, 0.05
    base = eom.axial_rates(v, T, Q, rho, g, m, inertia, cda, True)
    same = eom.axial_rates(v, T, Q, rho, g, m, inertia, cda, True, airspeed=v)
    assert all(np.array_equal(a, b) for a, b in zip(base, same))
    gust = eom.axial_rates(v, T, Q, rho, g, m, inertia, cda, True, airspeed=v + 2.0)
    assert np.array_equal(gust[0], -v) and np.array_equal(gust[2], base[2])
    assert gust[4] == pytest.approx(stage_drag(rho, v + 2.0, cda))
    assert gust[3] - base[3] == pytest.approx((stage_drag(rho, v + 2.0, cda) - stage_drag(rho, v, cda)) / m)


def test_adaptive_law_is_tracking_without_its_terms_and_integrates_the_speed_error():
    from autorotation.control.closed_loop.adaptive import AdaptiveTracking
    from autorotation.control.closed_loop.controllers import Tracking

    res = made_up_schedule()
    est = dict(h=np.array([25.0, 10.0, 10.0]), v=np.array([8.0, 4.25, 5.25]), omega=np.full(3, 75.0), dt=0.02)
    plain = Tracking(res)
    ref, _ = plain.command(plain.init(3), est, plain.p)
    off = AdaptiveTracking(res, k_i_deg_per_m=0.0, k_w_deg_s_per_rad=0.0)
    th, st = off.command(off.init(3), est, off.p)
    assert np.array_equal(th, ref)                        # no adaptation: the tracking law exactly
    law = AdaptiveTracking(res, k_i_deg_per_m=2.0, integral_max_m=0.5)
    st = law.init(3)
    for _ in range(50):                                   # 1 s with the errors (0, 0, +1 m/s) held
        th, st = law.command(st, est, law.p)
    assert st["integral"].tolist() == pytest.approx([0.0, 0.0, 0.5])   # unfired 0; on target 0; clipped
    assert np.degrees(th - ref) == pytest.approx([0.0, 0.0, 2.0 * 0.5])
    w = AdaptiveTracking(res, k_i_deg_per_m=0.0, k_w_deg_s_per_rad=0.1)
    th_w, _ = w.command(w.init(3), dict(est, omega=np.full(3, 75.0 + 10.0)), w.p)
    assert np.degrees(th_w - ref)[1:] == pytest.approx([1.0, 1.0])    # omega* (10 m) = 75 rad/s


def test_variance_ranking_and_sensor_grade_closed_forms():
    from autorotation.studies import closed_loop as cls

    cases = cls.error_sources(inflow=False)
    assert cls.INFLOW_LABEL not in cases and cls.INFLOW_LABEL in cls.error_sources(inflow=True)
    assert cases[cls.ALL_LABEL]["dispersion"] == dsp.NOMINAL and cases["mass"]["dispersion"].gust_m_s == 0.0
    rng = np.random.default_rng(0)
    a, b = rng.uniform(-1, 1, 4000), rng.uniform(-1, 1, 4000)
    v = {cls.NONE_LABEL: np.zeros(4000), cls.ESTIMATOR_LABEL: np.zeros(4000), "mass": 2.0 * a,
         "rigging": b, cls.ALL_LABEL: 2.0 * a + b}
    r = cls.variance_ranking(v, cases)
    # additive: Var(2a) : Var(b) = 4 : 1, the sum the whole variance
    assert r["shares"]["mass"] == pytest.approx(0.8, abs=0.02) and r["shares"]["rigging"] == pytest.approx(0.2, abs=0.02)
    assert r["ranked"][:2] == ["mass", "rigging"] and abs(r["interaction_share"]) < 0.05
    assert cls.grade_for_p95([0, 1, 2, 4], [0.5, 1.0, 1.5, 3.5], 2.0) == pytest.approx(2.5)
    assert cls.grade_for_p95([0, 1], [2.5, 3.0], 2.0) is None and cls.grade_for_p95([0, 1], [0.5, 1.0], 2.0) == 1.0
    by = cls.p95_by_model(np.r_[np.arange(100.0), np.full(100, np.nan)], np.repeat(["paper", "johnson"], 100))
    assert by["paper"] == pytest.approx(94.05) and by["johnson"] == math.inf
