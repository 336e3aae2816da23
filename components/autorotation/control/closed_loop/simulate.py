"""The closed-loop flare in-process: sensors -> estimator -> control law -> servo -> plant, stepped
at the controller's period over N Monte Carlo samples at once (numpy arrays over N), from a steady
descent at ``h_start_m`` to touchdown; and the statistics of the touchdown speed and peak g.

One period dt (all samples alike):
  1. the plant's rates at the period's start (the accelerometer's specific force, a_v);
  2. the sensors: a rangefinder reading when its sample clock ticks (the height ``latency`` ago,
     linear between the stored heights; lost with the dropout probability), the accelerometer and
     the rotor-speed sensor every period (:mod:`.sensors`);
  3. the Kalman update, the estimate to the law, the law's command (:mod:`.estimator`,
     :mod:`.controllers`), the servo's step (:mod:`.actuator`), the blade pitch = the servo's
     output + the rigging offset;
  4. one fixed step of the plant (explicit midpoint by default, RK4 on request) with the pitch ramping over the period (:mod:`.plant`), the Kalman
     prediction with the accelerometer reading;
  5. touchdown where h crosses 0 (speed and time interpolated linearly in the step); a landed
     sample is frozen.

Start: the no-flare descent's state at ``h_start_m`` (:func:`autorotation.control.no_flare_descent`,
still air) relaxed per sample at that height for ``settle_s`` (RK4, h held): the steady descent of
each sample's own mass, day, inflow model and rigging, shifted by the nominal descent's departure
from its own steady state there (so the nominal sample starts at the descent's state exactly).  The estimator starts at the first
altimeter reading, the nominal descent speed, zero accelerometer bias.
Random numbers: the dispersions from their own streams (:mod:`.dispersion`); sensor biases from
(seed, 50), the noise and dropouts from (seed, 51, chunk) and the VRS fluctuation from (seed, 52,
chunk), one draw per sample of the chunk per period, so the same seed gives the same numbers.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...simulation.descent import G0, Design, Scenario
from . import actuator as act
from . import estimator as kf
from . import sensors as sen
from .controllers import CONTROLLERS, ConstantDeceleration, OpenLoopSchedule, StepFlare, Tracking
from .dispersion import NOMINAL as NOMINAL_DISPERSION, ClosedLoopDispersion
from .plant import STEPPERS, VRS_REVS_PER_SHEDDING, Plant, gust_up, rk4_step, vrs_weight

DEFAULT_RATE_HZ = 50.0
DEFAULT_START_M = 50.0
DEFAULT_MAX_G = 2.24   # the paper's step-flare peak, the optimal flare's default limit
TOUCHDOWN_LIMIT_M_S = 3.0


@dataclass
class ClosedLoopResult:
    """Per-sample outcomes ((N,) arrays, SI units) and their statistics (:func:`statistics`);
    ``trajectories``: the first ``record`` samples' time series (dict of (steps, record) arrays)."""

    controller: str
    touchdown_speed_m_s: np.ndarray
    peak_g: np.ndarray
    touchdown_time_s: np.ndarray
    omega_touchdown_rad_s: np.ndarray
    landed: np.ndarray
    samples: dict
    stats: dict = field(default_factory=dict)
    trajectories: dict = field(default_factory=dict)
    wall_time_s: float = math.nan


def make_controller(name: str, design: Design = Design(), scenario: Scenario = Scenario(), flare=None,
                    **tuning):
    """The control law ``name`` (:data:`controllers.CONTROLLERS`); ``flare``: the optimal-flare
    result the tracking and open-loop laws follow (solved here, in still air, if None)."""
    if name not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {name!r}")
    if name == "step":
        return StepFlare(design.theta_rad, **tuning)
    if name == "decel":
        return ConstantDeceleration(design.theta_rad, **tuning)
    if name == "mpc":
        from .mpc import MPC

        return MPC(design, scenario, flare=flare, **tuning)
    if flare is None:
        from ..solve import solve_optimal_flare, still_air

        flare = solve_optimal_flare(design, still_air(scenario))
        if not flare.converged:
            raise RuntimeError(f"the optimal flare to track did not solve: {flare.message}")
    if name == "adaptive":
        from .adaptive import AdaptiveTracking

        return AdaptiveTracking(flare, **tuning)
    return Tracking(flare, **tuning) if name == "tracking" else OpenLoopSchedule(flare)


def statistics(v_td, peak_g, landed, max_g=DEFAULT_MAX_G, v_limit=TOUCHDOWN_LIMIT_M_S) -> dict:
    """Median, p95, p99 of the touchdown speed (a sample that never landed counts as infinitely
    fast), p50 and p99 of the peak g, P(v > v_limit), P(g > max_g)."""
    v = np.where(landed, v_td, np.inf)
    q = lambda a, p: float(np.percentile(a, p))
    return dict(samples=int(v.size), touchdown_speed_p50_m_s=q(v, 50), touchdown_speed_p95_m_s=q(v, 95),
                touchdown_speed_p99_m_s=q(v, 99), touchdown_speed_max_m_s=float(np.max(v)),
                g_p50=q(peak_g, 50), g_p99=q(peak_g, 99),
                p_touchdown_above_limit=float(np.mean(v > v_limit)), touchdown_limit_m_s=float(v_limit),
                p_g_above_limit=float(np.mean(peak_g > max_g)), g_limit=float(max_g),
                not_landed=int(np.sum(~np.asarray(landed))))


def _start_state(design, scenario, h_start_m):
    from ..references import no_flare_descent
    from ..solve import still_air

    _, st = no_flare_descent(design, still_air(scenario), float(h_start_m))
    return st


def _settle(plant, x, theta, settle_s, dt=0.2):
    """(v, omega) after ``settle_s`` at the fixed height x[0] (RK4, step dt): the steady descent."""
    h, v, w = x
    zero = np.zeros_like(v)
    for _ in range(int(round(settle_s / dt))):
        _, v, w = rk4_step(plant, (h, v, w), theta, theta, dt, lambda hh: zero, zero)
    return v, w


def _settled_start(plant, design, scenario, st, h_start_m, theta, settle_s):
    """The samples' start (h, v, omega): each settled at h_start (its own steady descent), shifted by
    the nominal descent's own departure from the steady state there (the descent lags the density
    change: the nominal sample starts exactly at the no-flare descent's state)."""
    n = plant.n
    h = np.full(n, float(h_start_m))
    x0 = (h, np.full(n, st["v"]), np.full(n, st["omega"]))
    if settle_s <= 0.0:
        return x0
    v, w = _settle(plant, x0, theta, settle_s)
    nominal = Plant(design, scenario, dict(mass_factor=np.ones(1), temperature_offset_K=np.zeros(1)))
    vn, wn = _settle(nominal, tuple(a[:1] for a in x0), np.full(1, design.theta_rad), settle_s)
    return h, v + (st["v"] - vn[0]), w + (st["omega"] - wn[0])


CHUNK = 1000   # samples per chunk: the unit of work of a worker and of the per-period noise streams


@dataclass(frozen=True)
class LoopSetup:
    """What every chunk of a closed-loop Monte Carlo shares (:func:`simulate_closed_loop`'s
    arguments and the nominal start state)."""

    design: Design
    scenario: Scenario
    sensors: sen.SensorSpec
    actuator: act.ActuatorSpec
    dispersion: ClosedLoopDispersion
    rate_hz: float
    h_start_m: float
    settle_s: float
    t_max_s: float
    start: dict
    integrator: str = "midpoint"


def simulate_closed_loop(controller, design: Design = Design(), scenario: Scenario = Scenario(),
                         n: int = 1000, seed: int = 0, sensors: sen.SensorSpec = sen.NOMINAL,
                         actuator: act.ActuatorSpec = act.NOMINAL,
                         dispersion: ClosedLoopDispersion = NOMINAL_DISPERSION,
                         rate_hz: float = DEFAULT_RATE_HZ, h_start_m: float = DEFAULT_START_M,
                         settle_s: float = 6.0, t_max_s: float = 30.0, max_g: float = DEFAULT_MAX_G,
                         record: int = 0, workers: int = 1, integrator: str = "midpoint",
                         progress=None) -> ClosedLoopResult:
    """Fly ``controller`` (a law of :mod:`.controllers`, or its name) over ``n`` samples (module
    docstring), in chunks of :data:`CHUNK` samples (each with its own noise streams (seed, 51, c),
    (seed, 52, c), so the numbers do not depend on ``workers``, the processes the chunks run on;
    they do depend on n, the per-descent draws being streams of length n).
    ``record``: how many of the first samples' time series to keep; ``integrator``: the plant's
    fixed step, ``"midpoint"`` (default: 2 rate evaluations per period) or ``"rk4"`` (4;
    :mod:`.plant`); ``progress``: a callable taking the fraction of chunks done (a progress bar)."""
    import time

    if isinstance(controller, str):
        controller = make_controller(controller, design, scenario)
    n = int(n)
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n!r}")
    if not (math.isfinite(rate_hz) and 1.0 <= rate_hz <= 1000.0):
        raise ValueError(f"rate_hz must lie in [1, 1000] Hz, got {rate_hz!r}")
    if integrator not in STEPPERS:
        raise ValueError(f"integrator must be one of {tuple(STEPPERS)}, got {integrator!r}")
    if not (math.isfinite(h_start_m) and 1.0 <= h_start_m <= 120.0):
        raise ValueError(f"h_start_m must lie in [1, 120] m, got {h_start_m!r}")
    t_wall = time.perf_counter()
    smp = dispersion.sample(n, seed)
    smp.update(sen.draw_biases(sensors, n, np.random.default_rng([int(seed), 50])))
    setup = LoopSetup(design, scenario, sensors, actuator, dispersion, float(rate_hz), float(h_start_m),
                      float(settle_s), float(t_max_s), _start_state(design, scenario, h_start_m), integrator)
    jobs = [(controller, setup, {k: a[i:i + CHUNK] for k, a in smp.items()}, int(seed), c,
             record if c == 0 else 0) for c, i in enumerate(range(0, n, CHUNK))]
    outs = []
    if int(workers) > 1 and len(jobs) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(int(workers), mp_context=multiprocessing.get_context("fork")) as pool:
            for out in pool.map(_fly_job, jobs):
                outs.append(out)
                if progress is not None:
                    progress(len(outs) / len(jobs))
    else:
        for job in jobs:
            outs.append(_fly_job(job))
            if progress is not None:
                progress(len(outs) / len(jobs))
    cat = lambda k: np.concatenate([o[k] for o in outs])
    v_td = cat("v_td")
    landed = ~np.isnan(v_td)
    res = ClosedLoopResult(controller=controller.name, touchdown_speed_m_s=v_td, peak_g=cat("peak_g"),
                           touchdown_time_s=cat("t_td"), omega_touchdown_rad_s=cat("w_td"), landed=landed,
                           samples=smp, trajectories=outs[0]["trajectories"])
    res.stats = statistics(v_td, res.peak_g, landed, max_g)
    res.wall_time_s = time.perf_counter() - t_wall
    res.stats.update(wall_time_s=res.wall_time_s, controller=controller.name)
    return res


def _fly_job(job):
    return _fly(*job)


def _fly(controller, setup: LoopSetup, smp: dict, seed: int, chunk: int, record: int) -> dict:
    """One chunk of samples through the loop (module docstring); returns the per-sample arrays
    v_td, t_td, w_td, peak_g and the recorded trajectories."""
    design, sensors, dispersion = setup.design, setup.sensors, setup.dispersion
    n = len(smp["mass_factor"])
    record = min(int(record), n)
    dt = 1.0 / setup.rate_hz
    st = setup.start
    plant = Plant(design, setup.scenario, smp)
    rig = smp["rigging_rad"]
    th_servo = np.full(n, design.theta_rad)
    th = th_servo + rig
    h, v, w = _settled_start(plant, design, setup.scenario, st, setup.h_start_m, th, setup.settle_s)
    gust = lambda hh: gust_up(hh, smp["gust_amplitude_m_s"], smp["gust_top_m"], dispersion.gust_length_m)
    rng_noise = np.random.default_rng([int(seed), 51, int(chunk)])
    rng_vrs = np.random.default_rng([int(seed), 52, int(chunk)])
    gain = kf.steady_gain(sensors, dt)
    servo = setup.actuator.params(dt)
    lat_steps = 0.0 if sensors.perfect else sensors.alt_latency_s / dt
    n_hist = int(math.ceil(lat_steps)) + 2
    hist = np.repeat(h[None, :], n_hist, axis=0)   # hist[j]: the height j periods ago
    x_hat = (h + smp["alt_bias_m"], np.full(n, st["v"]), np.zeros(n))
    cstate = controller.init(n, smp["trigger_offset_m"])
    vrs_n = rng_vrs.standard_normal(n)
    active = np.ones(n, dtype=bool)
    v_td, t_td, w_td = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    peak = np.full(n, -np.inf)
    rec = {k: [] for k in ("t", "h", "v", "omega", "theta", "h_est", "v_est", "a_v")} if record else None
    alt_every = 1.0 / sensors.alt_rate_hz
    k, t = 0, 0.0
    while active.any() and t < setup.t_max_s:
        # 1. the VRS fluctuation over this period, the rates at its start
        omega_rev = np.maximum(w, 1.0) / (2.0 * math.pi)
        a = np.exp(-dt * 2.0 * math.pi * omega_rev / VRS_REVS_PER_SHEDDING)
        vrs_n = a * vrs_n + np.sqrt(1.0 - a * a) * rng_vrs.standard_normal(n)
        gu = gust(h)
        eps = dispersion.vrs_sigma * vrs_weight((v + gu) / plant.v_h) * vrs_n
        r = plant.rates(h, v, w, th, gu, eps)
        k1, a_v, f = r[:3], r[3], r[4]
        peak = np.where(active, np.maximum(peak, a_v / G0), peak)
        # 2.-3. sensors, estimate, law, servo
        hist = np.roll(hist, 1, axis=0)
        hist[0] = h
        noise = rng_noise.standard_normal((3, n))
        lost = rng_noise.random(n) < sensors.alt_dropout
        if sensors.perfect:
            est = dict(h=h, v=v, a_v=a_v, omega=w, t=t, dt=dt)
            f_m = f
        else:
            tick = math.floor(t / alt_every + 1e-9) != math.floor((t - dt) / alt_every + 1e-9) or k == 0
            j = int(math.floor(lat_steps))
            frac = lat_steps - j
            h_del = (1.0 - frac) * hist[j] + frac * hist[j + 1]
            z, valid = sen.altimeter(h_del, smp["alt_bias_m"], noise[0], lost, sensors)
            if tick:
                x_hat = kf.update(x_hat, z, valid, gain)
            f_m = sen.accelerometer(f, smp["accel_bias_m_s2"], noise[1], sensors, dt)
            est = dict(h=x_hat[0], v=x_hat[1], a_v=f_m - x_hat[2] - G0,
                       omega=sen.rotor_speed(w, noise[2], sensors), t=t, dt=dt)
        cmd, cstate = controller.command(cstate, est, controller.p)
        th_servo = act.servo_step(th_servo, cmd, servo, smp["servo_rate_scale"])
        th_new = th_servo + rig
        if rec is not None:
            for key, val in (("t", np.full(record, t)), ("h", h), ("v", v), ("omega", w), ("theta", th),
                             ("h_est", est["h"]), ("v_est", est["v"]), ("a_v", a_v)):
                rec[key].append(np.array(val[:record], dtype=float))
        # 4. the plant, the prediction
        h1, v1, w1 = STEPPERS[setup.integrator](plant, (h, v, w), th, th_new, dt, gust, eps, k1)
        if not sensors.perfect:
            x_hat = kf.predict(x_hat, f_m, G0, dt)
        # 5. touchdown
        down = active & (h1 <= 0.0)
        if down.any():
            s = h[down] / np.maximum(h[down] - h1[down], 1e-12)
            v_td[down] = v[down] + s * (v1[down] - v[down])
            w_td[down] = w[down] + s * (w1[down] - w[down])
            t_td[down] = t + s * dt
            active &= ~down
        h, v, w, th = (np.where(active, new, old) for new, old in ((h1, h), (v1, v), (w1, w), (th_new, th)))
        k += 1
        t = k * dt
    return dict(v_td=v_td, t_td=t_td, w_td=w_td, peak_g=peak,
                trajectories={} if rec is None else {kk: np.array(vv) for kk, vv in rec.items()})
