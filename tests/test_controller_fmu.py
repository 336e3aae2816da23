"""controller.fmu (issue 28 item 4): the closed loop's period generated to C from the in-process
loop's own functions (autorotation.control.closed_loop.loop_codegen), its seeded sensor noise, its
parameter checks and its FMI behaviour; the closed loop through our master's coupling is in
tests/test_closed_loop.py (it shares that module's optimal flare), OMSimulator on closed_loop.ssp
in tests/test_external_tools.py."""
import math

import numpy as np
import pytest

from conftest import DISCARD, ERROR, OK, fmu_path, made_up_schedule

from autorotation.control.closed_loop import actuator as act
from autorotation.control.closed_loop import estimator as kf
from autorotation.control.closed_loop import loop_codegen as lc
from autorotation.control.closed_loop import sensors as sen
from autorotation.control.closed_loop.adaptive import AdaptiveTracking
from autorotation.control.closed_loop.controllers import ConstantDeceleration, StepFlare
from autorotation.simulation.descent import G0, Design

CONTROLLER = fmu_path("controller", 2)
needs_fmu = pytest.mark.skipif(not CONTROLLER.is_file(), reason="fmus/controller.fmu not built "
                               "(python build_tools/build_fmus.py --only controller)")


def _nominal_parameters(dt):
    s, a = sen.NOMINAL, act.NOMINAL
    gain = kf.steady_gain(s, dt)
    return dict(dt=dt, perfect=0.0, alt_noise=s.alt_noise_m, alt_range=s.alt_range_m,
                accel_noise_density=s.accel_noise_density, omega_noise=s.omega_noise, kalman_gain_h=gain[0],
                kalman_gain_v=gain[1], kalman_gain_b=gain[2], servo_rate_limit=a.rate_limit_deg_s,
                servo_bandwidth=a.bandwidth_hz, servo_deadband=a.deadband_deg, servo_theta_min=a.theta_min_deg,
                servo_theta_max=a.theta_max_deg, theta_design=Design().theta_rad, trigger_height=20.0,
                trigger_offset=0.0, theta_flare=0.0, k_v=1.0, v_td=0.3, h0=0.3, a_fire=0.8, a_max=0.9, k_p=0.1,
                k_i=2.0, h_hold=0.2, adaptive_k_i=2.0, integral_max=0.5, k_w=0.1), gain


def _law(law, P, schedule):
    """The numpy law with the figures of P (as controller.fmu's parameters)."""
    if law == "step":
        return StepFlare(P["theta_design"])
    if law == "decel":
        return ConstantDeceleration(P["theta_design"], k_p_deg=P["k_p"])
    return AdaptiveTracking(schedule, k_v_deg_per_m_s=P["k_v"], k_i_deg_per_m=P["adaptive_k_i"],
                            k_w_deg_s_per_rad=P["k_w"], integral_max_m=P["integral_max"])


@pytest.mark.parametrize("law", ["step", "decel", "adaptive"])
def test_generated_period_is_the_in_process_loops_step(law):
    """ctrl_<law>_tick (casadi, before C) against the numpy functions simulate._fly calls, over 40
    random periods with nominal sensors and servo: the same estimate, command and servo position
    to 1e-12 (one formula, two evaluators).  The adaptive law on a made-up schedule with every
    term on (k_w 0.1 deg per rad/s; integral_max 0.5 m, below the drawn integrals' range: the
    anti-windup clip acts)."""
    dt = 0.02
    P, gain = _nominal_parameters(dt)
    pv = [P[k] for k in lc.PARAMETERS]
    schedule = made_up_schedule()
    init, tick = lc.functions(schedule, (law,))
    rng = np.random.default_rng(3)
    ctrl = _law(law, P, schedule)
    servo = act.NOMINAL.params(dt)
    keys = lc.STATE_KEYS[law]
    c0 = np.array(init(pv)).ravel()
    st = ctrl.init(1)
    assert [float(st[k][0]) if np.ndim(st[k]) else float(st[k]) for k in keys] == \
        pytest.approx(list(c0[:len(keys)]), nan_ok=True)
    for _ in range(40):
        h, v, a_v, w = rng.uniform(0.5, 40), rng.uniform(-1, 12), rng.uniform(-3, 15), rng.uniform(60, 120)
        noise, lost, tick_on = rng.standard_normal(3), rng.random() < 0.3, rng.random() < 0.5
        h_del, b_h, b_a = h + rng.uniform(-0.5, 0.5), rng.uniform(-0.1, 0.1), rng.uniform(-0.5, 0.5)
        x = [h + rng.normal(0, 0.3), v + rng.normal(0, 0.3), rng.normal(0, 0.05), rng.uniform(-0.1, 0.2),
             float(rng.random() < 0.5), rng.uniform(-1, 1) if law == "decel" else 20.0,
             rng.uniform(-1, 1) if law == "adaptive" else 0.3,
             rng.uniform(-0.1, 0.1) if rng.random() < 0.5 else math.nan]
        xn, out = (np.array(a).ravel() for a in tick([h, v, a_v, G0, w, 1.0],
                                                      [*noise, lost, tick_on, h_del, b_h, b_a], x, pv))
        # the numpy loop (simulate._fly, one sample)
        one = lambda a: np.array([a], dtype=float)
        z, valid = sen.altimeter(one(h_del), one(b_h), one(noise[0]), np.array([lost]), sen.NOMINAL)
        x_hat = (one(x[0]), one(x[1]), one(x[2]))
        if tick_on:
            x_hat = kf.update(x_hat, z, valid, gain)
        f_m = sen.accelerometer(one(a_v + G0), one(b_a), one(noise[1]), sen.NOMINAL, dt)
        est = dict(h=x_hat[0], v=x_hat[1], a_v=f_m - x_hat[2] - G0,
                   omega=sen.rotor_speed(one(w), one(noise[2]), sen.NOMINAL), t=1.0, dt=dt)
        state = {k: (one(x[4 + i]).astype(bool) if k == "fired" else one(x[4 + i])) for i, k in enumerate(keys)}
        cmd, new = ctrl.command(state, est, ctrl.p)
        th = act.servo_step(one(x[3]), cmd, servo)
        pred = kf.predict(x_hat, f_m, G0, dt)
        assert out == pytest.approx([cmd[0], est["h"][0], est["v"][0], est["a_v"][0], est["omega"][0]],
                                    rel=1e-12, abs=1e-12)
        assert xn[:4] == pytest.approx([pred[0][0], pred[1][0], pred[2][0], th[0]], rel=1e-12, abs=1e-12)
        assert xn[4:4 + len(keys)] == pytest.approx([float(new[k][0]) for k in keys], rel=1e-12, nan_ok=True)


# ---------------------------------------------------------------------------------- the FMU
def _fly(native, fmi=2, seconds=2.0, **parameters):
    """controller.fmu alone on a steady descent h = 40 - 8 t (v 8 m/s, a_v 0, omega 80): its outputs
    at every 0.02 s."""
    c = native("controller", fmi, **parameters)
    c.init(h=40.0, v=8.0, a_v=0.0, g=G0, omega=80.0)
    rows = []
    for k in range(int(round(seconds / 0.02))):
        c.set(h=40.0 - 8.0 * c.t, v=8.0)
        rows.append(c.get("h_est", "v_est", "theta", "theta_cmd"))
        c.step(0.02)
    return np.array(rows)


@needs_fmu
def test_same_seed_same_numbers_another_seed_others_fmi2_and_fmi3(native):
    """The counter-based noise: one seed gives the same estimate twice and through FMI 3 (the same
    C); another seed other numbers.  Once settled (after 1 s) the Kalman filter's height is the
    true one plus the reading's lag v x latency (0.4 m: the filter, as in-process, does not
    compensate the altimeter's latency) within 5 sigma of the altimeter noise plus its bias band."""
    a, b = _fly(native, seed=7), _fly(native, seed=7)
    c3 = _fly(native, 3, seed=7)
    other = _fly(native, seed=8)
    assert np.array_equal(a, b) and np.array_equal(a, c3)
    assert np.max(np.abs(a[:, 0] - other[:, 0])) > 1e-3
    t = np.arange(len(a)) * 0.02
    err = np.abs(a[50:, 0] - (40.0 - 8.0 * t[50:]) - 8.0 * sen.NOMINAL.alt_latency_s)
    assert np.max(err) < 5 * sen.NOMINAL.alt_noise_m + sen.NOMINAL.alt_bias_m
    assert np.all(np.isfinite(a))


@needs_fmu
def test_perfect_sensors_see_the_true_state_and_the_step_law_fires_at_its_height(native):
    rows = _fly(native, perfect_sensors=True, law=0, trigger_height=30.0, servo_rate_limit=0.0,
                servo_bandwidth=0.0, servo_deadband=0.0)
    t = np.arange(len(rows)) * 0.02
    assert rows[:, 0] == pytest.approx(40.0 - 8.0 * t, abs=1e-9)
    fired = rows[:, 3] == 0.0      # theta_flare 0 from the period the true h <= 30 m on
    assert np.array_equal(fired, 40.0 - 8.0 * t <= 30.0)


@needs_fmu
@pytest.mark.parametrize("name, value, words", [
    ("law", 7, "law must be 0"), ("rate_hz", 0.0, "rate_hz must be"), ("alt_dropout", 1.0, "alt_dropout"),
    ("alt_noise", -0.1, "alt_noise"), ("servo_theta_min", 25.0, "servo_theta_min"),
    ("alt_latency", 1.0, "alt_latency"), ("integral_max", -1.0, "integral_max")])
def test_a_bad_parameter_is_an_error_naming_it(native, name, value, words):
    c = native("controller", 2, **{name: value})
    c.fmu.enterInitializationMode()
    assert c.status_of(c.fmu.exitInitializationMode) == ERROR
    assert any(words in m for m in c.errors()), c.log_text()


@needs_fmu
def test_a_wrong_communication_point_is_an_error_and_a_nan_input_a_discard_without_nan(native):
    c = native("controller", 2).init(h=40.0, v=8.0)
    c.step(0.02)
    assert c.status_of(c.fmu.doStep, 0.5, 0.02) == ERROR
    assert any("expected currentCommunicationPoint" in m for m in c.errors())
    before = c.get("theta", "h_est")
    c.set(h=math.nan)
    assert c.status_of(c.fmu.doStep, c.t, 0.02) == DISCARD
    assert any("input h must be finite" in m for m in c.errors(DISCARD))
    assert all(math.isfinite(x) for x in c.get("theta", "h_est", "v_est")) and c.get("theta", "h_est") == before
    c.set(h=39.8)
    assert c.status_of(c.fmu.doStep, c.t, 0.02) == OK


@needs_fmu
def test_fmu_state_rollback_replays_the_loop_identically(native):
    """The loop's state (filter, servo, law, period counter, latency buffer) lives in FmuData's
    private value references: fmi2SetFMUstate rolls it back with the time and the noise replays."""
    c = native("controller", 2, seed=3, law=0, trigger_height=35.0).init(h=40.0, v=8.0, a_v=0.0, g=G0, omega=80.0)

    def run(n):
        rows = []
        for _ in range(n):
            c.set(h=40.0 - 8.0 * c.t, v=8.0)
            rows.append(c.get("h_est", "v_est", "theta", "theta_servo", "fired"))
            c.step(0.02)
        return rows

    run(30)
    state, t = c.fmu.getFMUstate(), c.t
    first = run(40)
    c.fmu.setFMUstate(state)
    c.t = t
    assert run(40) == first
    assert not first[0][4] and first[-1][4]   # the step law fired in between (at 35 m)
    c.fmu.freeFMUstate(state)
