"""Speed and error budget of the closed-loop flare (autorotation.control.closed_loop, issue 28).

    python build_tools/benchmark_closed_loop.py speed   [--samples 10000] [--workers 2]
    python build_tools/benchmark_closed_loop.py sources [--samples 1000] [--controller tracking]
    python build_tools/benchmark_closed_loop.py grade   [--samples 1000] [--controller tracking]
    python build_tools/benchmark_closed_loop.py tune    [--samples 500]

speed: the nominal Monte Carlo of each non-MPC controller (step, tracking, decel), wall and CPU time
(process_time of this process plus its workers' children) and the statistics; the target is
10,000 samples in <= 60 s on 2 cores.
sources: the limiting error source, one at a time: perfect sensors, ideal servo and no dispersion,
then each error source alone at its nominal size, then all of them (nominal); p50/p95/p99 of the
touchdown speed and p99 g of each.
grade: p95 against the sensor grade (every sensor error x G, the servo and dispersions nominal).
tune: the tracking law's speed gain k_v against p95 (nominal everything).
mpc: the MPC law (control/closed_loop/mpc.py) in the loop: its solve time per re-solve (CPU =
process_time, and wall), p50/p99/max against its period, SQP iterations and failures, from the
perfect-knowledge flight and a nominal Monte Carlo of --samples (default 20) samples; the touchdown
statistics of both; the CPU time per sample and the projection to 10,000 samples on 2 workers.
The optimal flare the tracking law follows is solved once (still air, default settings).  One JSON
line per row on stdout.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace


def _row(label, res, **extra):
    s = res.stats
    keys = ("touchdown_speed_p50_m_s", "touchdown_speed_p95_m_s", "touchdown_speed_p99_m_s", "g_p99",
            "p_touchdown_above_limit", "p_g_above_limit", "not_landed", "wall_time_s")
    print(json.dumps(dict(case=label, controller=s["controller"], samples=s["samples"],
                          **{k: (round(s[k], 4) if isinstance(s[k], float) else s[k]) for k in keys}, **extra)),
          flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", choices=("speed", "sources", "grade", "tune", "mpc"))
    ap.add_argument("--samples", type=int, default=None)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--controller", default="tracking")
    ap.add_argument("--mpc-max-iter", type=int, default=None)
    ap.add_argument("--mpc-elements", type=int, default=None)
    ap.add_argument("--mpc-period", type=float, default=None)
    a = ap.parse_args(argv)

    from autorotation.control.closed_loop import actuator as act
    from autorotation.control.closed_loop import dispersion as dsp
    from autorotation.control.closed_loop import sensors as sen
    from autorotation.control.closed_loop import make_controller, simulate_closed_loop
    from autorotation.control.solve import solve_optimal_flare
    from autorotation.simulation.descent import Design, Scenario

    flare = None if a.mode == "mpc" else solve_optimal_flare(Design(), Scenario())
    ctrl = lambda name, **kw: make_controller(name, flare=flare, **kw)
    kw = dict(seed=a.seed, workers=a.workers)
    if a.mode == "speed":
        n = a.samples or 10_000
        for name in ("step", "tracking", "decel"):
            c = ctrl(name)
            w0, c0 = time.perf_counter(), time.process_time()
            ch0 = os.times()
            res = simulate_closed_loop(c, n=n, **kw)
            ch1 = os.times()
            cpu = time.process_time() - c0 + (ch1.children_user - ch0.children_user) \
                + (ch1.children_system - ch0.children_system)
            _row("nominal", res, workers=a.workers, wall_s=round(time.perf_counter() - w0, 2),
                 cpu_s=round(cpu, 2), loadavg=os.getloadavg()[0])
        return
    if a.mode == "mpc":
        _mpc(a, sen, act, dsp, simulate_closed_loop)
        return
    n = a.samples or 1000
    c = ctrl(a.controller)
    if a.mode == "tune":
        for k_v in (0.0, 0.5, 1.0, 2.0, 4.0):
            _row(f"k_v {k_v} deg per m/s", simulate_closed_loop(ctrl("tracking", k_v_deg_per_m_s=k_v), n=n, **kw),
                 k_v_deg_per_m_s=k_v)
        return
    if a.mode == "grade":
        for g in (0.0, 0.5, 1.0, 2.0, 4.0):
            _row(f"sensor grade {g}", simulate_closed_loop(c, n=n, sensors=sen.NOMINAL.scaled(g), **kw),
                 sensor_grade=g)
        return
    zero_s = sen.NOMINAL.scaled(0.0)
    none = dsp.NONE
    _row("perfect (true state, ideal servo, no dispersion)",
         simulate_closed_loop(c, n=n, sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=none, **kw))
    _row("estimator with error-free sensors", simulate_closed_loop(c, n=n, sensors=zero_s, actuator=act.IDEAL,
                                                                  dispersion=none, **kw))
    N = sen.NOMINAL
    sensor_cases = {"altimeter noise": dict(alt_noise_m=N.alt_noise_m), "altimeter bias": dict(alt_bias_m=N.alt_bias_m),
                    "altimeter latency": dict(alt_latency_s=N.alt_latency_s),
                    "altimeter dropouts": dict(alt_dropout=N.alt_dropout),
                    "accelerometer noise": dict(accel_noise_density=N.accel_noise_density),
                    "accelerometer bias": dict(accel_bias_m_s2=N.accel_bias_m_s2)}
    for label, f in sensor_cases.items():
        _row(label, simulate_closed_loop(c, n=n, sensors=replace(zero_s, **f), actuator=act.IDEAL,
                                         dispersion=none, **kw))
    _row("servo (rate, bandwidth, deadband, travel)",
         simulate_closed_loop(c, n=n, sensors=sen.PERFECT, actuator=replace(act.NOMINAL, rigging_deg=0.0),
                              dispersion=none, **kw))
    D = dsp.NOMINAL
    disp_cases = {"mass": dict(mass_fraction=D.mass_fraction), "temperature": dict(temperature_K=D.temperature_K),
                  "rigging": dict(rigging_deg=D.rigging_deg), "trigger": dict(trigger_m=D.trigger_m),
                  "gust": dict(gust_m_s=D.gust_m_s), "vortex ring state": dict(vrs_sigma=D.vrs_sigma),
                  "inflow model (paper, momentum, johnson)": dict(inflow_models=("paper", "momentum", "johnson"))}
    for label, f in disp_cases.items():
        _row(label, simulate_closed_loop(c, n=n, sensors=sen.PERFECT, actuator=act.IDEAL,
                                         dispersion=replace(none, **f), **kw))
    _row("all (nominal sensors, servo, dispersions)", simulate_closed_loop(c, n=n, **kw))


def _mpc(a, sen, act, dsp, simulate_closed_loop):

    from autorotation.control.closed_loop.mpc import MPC, solve_time_stats

    tuning = {k: v for k, v in (("max_iter", a.mpc_max_iter), ("n_elements", a.mpc_elements),
                                ("period_s", a.mpc_period)) if v is not None}
    t0 = time.perf_counter()
    c = MPC(**tuning)
    c.problem
    setup = time.perf_counter() - t0
    s = c.settings
    info = dict(period_s=s.period_s, n_elements=s.n_elements, degree=s.degree, max_iter=s.max_iter,
                setup_wall_s=round(setup, 2), cpu_model=_cpu_model(), cores=os.cpu_count())
    for label, n, kw in (("perfect (true state, ideal servo, no dispersion)", 1,
                          dict(sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=dsp.NONE)),
                         ("nominal (sensors, servo, dispersions)", a.samples or 20, {})):
        c.log.clear()
        c0 = time.process_time()
        res = simulate_closed_loop(c, n=n, seed=a.seed, **kw)
        cpu = time.process_time() - c0
        st = solve_time_stats(c.log)
        _row(label, res, **info, **{k: (round(v, 4) if isinstance(v, float) else v) for k, v in st.items()},
             cpu_s=round(cpu, 2), cpu_per_sample_s=round(cpu / n, 4),
             projected_10000_on_2_cores_s=round(cpu / n * 10_000 / 2, 0),
             cpu_p99_within_period=bool(st["cpu_p99_s"] <= s.period_s), loadavg=os.getloadavg()[0])


def _cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return "unknown"


if __name__ == "__main__":
    main()
