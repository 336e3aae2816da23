"""Speed and error budget of the closed-loop flare (autorotation.control.closed_loop, issue 28).

    python build_tools/benchmark_closed_loop.py speed   [--samples 10000] [--workers 2]
    python build_tools/benchmark_closed_loop.py sources [--samples 1000] [--controller tracking]
    python build_tools/benchmark_closed_loop.py grade   [--samples 1000] [--controller tracking]
    python build_tools/benchmark_closed_loop.py tune    [--samples 500]
    python build_tools/benchmark_closed_loop.py adapt   [--samples 300]

speed: the nominal Monte Carlo of each non-MPC controller (step, tracking, decel, adaptive), wall and CPU time
(process_time of this process plus its workers' children) and the statistics; the target is
10,000 samples in <= 60 s on 2 cores.
sources: the limiting error source, one at a time (autorotation.studies.closed_loop.error_sources):
perfect sensors, ideal servo and no dispersion, then each error source alone at its nominal size,
then all of them (nominal); p50/p95/p99 of the touchdown speed and p99 g of each.
adapt: the adaptive law's gains (control/closed_loop/adaptive.py) against the tracking law with the
inflow model drawn: p95 overall and per inflow model.
grade: p95 against the sensor grade (every sensor error x G, the servo and dispersions nominal).
tune: the tracking law's speed gain k_v against p95 (nominal everything).
mpc: the MPC law (control/closed_loop/mpc.py) in the loop: its solve time per re-solve (CPU =
process_time, and wall), p50/p99/max against its period, SQP iterations and failures, from the
perfect-knowledge flight and a nominal Monte Carlo of --samples (default 20) samples; the touchdown
statistics of both; the CPU time per sample and the projection to 10,000 samples on 2 workers;
with --mpc-compare, the same rows first for the settings before the real-time safeguards (no CPU
budget, a re-solve every period), in the same run.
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
    ap.add_argument("mode", choices=("speed", "sources", "grade", "tune", "mpc", "adapt"))
    ap.add_argument("--samples", type=int, default=None)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--controller", default="tracking")
    ap.add_argument("--mpc-max-iter", type=int, default=None)
    ap.add_argument("--mpc-elements", type=int, default=None)
    ap.add_argument("--mpc-period", type=float, default=None)
    ap.add_argument("--mpc-cpu-budget", type=float, default=None, help="s of CPU per solve (inf: none)")
    ap.add_argument("--mpc-tube", type=float, nargs=2, default=None, metavar=("V_M_S", "H_M"),
                    help="re-solve only outside the plan's tube (0 0: every period)")
    ap.add_argument("--mpc-compare", action="store_true",
                    help="also run the settings without budget or tube, in the same run")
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
        for name in ("step", "tracking", "decel", "adaptive"):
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
    if a.mode == "adapt":
        _adapt(ctrl, a.samples or 300, kw, simulate_closed_loop, dsp)
        return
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
    from autorotation.studies.closed_loop import error_sources

    for label, case in error_sources(inflow=True).items():
        _row(label, simulate_closed_loop(c, n=n, sensors=case["sensors"], actuator=case["actuator"],
                                         dispersion=case["dispersion"], **kw))


def _adapt(ctrl, n, kw, simulate_closed_loop, dsp):
    """The adaptive law's gains with the inflow model drawn (paper, momentum, johnson), against the
    tracking law: p95 overall and per inflow model, g p99, P(g > limit)."""
    from autorotation.studies.closed_loop import INFLOW_MODELS, p95_by_model

    inflow = replace(dsp.NOMINAL, inflow_models=INFLOW_MODELS)
    grid = [("tracking", {})] + [("adaptive", dict(k_i_deg_per_m=ki, k_w_deg_s_per_rad=kw_))
                                 for ki, kw_ in ((1.0, 0.0), (2.0, 0.0), (4.0, 0.0), (2.0, 0.1))]
    for name, gains in grid:
        res = simulate_closed_loop(ctrl(name, **gains), n=n, dispersion=inflow, **kw)
        by = {k: round(v, 3) for k, v in p95_by_model(res.touchdown_speed_m_s, res.samples["inflow"]).items()}
        _row("inflow model drawn", res, **gains, p95_by_model=by)


def _mpc(a, sen, act, dsp, simulate_closed_loop):
    tuning = {k: v for k, v in (("max_iter", a.mpc_max_iter), ("n_elements", a.mpc_elements),
                                ("period_s", a.mpc_period), ("cpu_budget_s", a.mpc_cpu_budget))
              if v is not None}
    if a.mpc_tube is not None:
        tuning.update(tube_v_m_s=a.mpc_tube[0], tube_h_m=a.mpc_tube[1])
    if a.mpc_compare:
        _mpc_rows(a, dict(tuning, cpu_budget_s=float("inf"), tube_v_m_s=0.0, tube_h_m=0.0), sen, act, dsp,
                  simulate_closed_loop)
    _mpc_rows(a, tuning, sen, act, dsp, simulate_closed_loop)


def _mpc_rows(a, tuning, sen, act, dsp, simulate_closed_loop):
    from autorotation.control.closed_loop.mpc import MPC, solve_time_stats

    t0 = time.perf_counter()
    c = MPC(**tuning)
    c.problem
    setup = time.perf_counter() - t0
    s = c.settings
    info = dict(period_s=s.period_s, n_elements=s.n_elements, degree=s.degree, max_iter=s.max_iter,
                cpu_budget_s=s.cpu_budget_s if s.cpu_budget_s < float("inf") else None,
                tube_v_m_s=s.tube_v_m_s, tube_h_m=s.tube_h_m,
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
