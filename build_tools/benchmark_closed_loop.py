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
mpc: the solve time of the casadi flare problem re-solved on line (the MPC of issue 28, not built
as a law): from the states of the nominal tracking flight (true state) every 0.2 s below 20 m,
each solve warm-started from the previous optimum; wall and CPU time per solve, their p99 and
IPOPT's iterations.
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
    a = ap.parse_args(argv)

    from autorotation.control.closed_loop import actuator as act
    from autorotation.control.closed_loop import dispersion as dsp
    from autorotation.control.closed_loop import sensors as sen
    from autorotation.control.closed_loop import make_controller, simulate_closed_loop
    from autorotation.control.solve import solve_optimal_flare
    from autorotation.simulation.descent import Design, Scenario

    flare = solve_optimal_flare(Design(), Scenario())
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
    n = a.samples or 1000
    c = ctrl(a.controller)
    if a.mode == "mpc":
        _mpc(flare, ctrl("tracking"), sen, act, dsp, simulate_closed_loop)
        return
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


def _mpc(flare, ctrl, sen, act, dsp, simulate_closed_loop):
    import numpy as np

    from autorotation.control.collocation import flare_nlp

    st = flare.settings
    run = simulate_closed_loop(ctrl, n=1, sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=dsp.NONE,
                               record=1)
    tr = {k: v[:, 0] for k, v in run.trajectories.items()}
    nlp = flare_nlp(flare.design, flare.scenario, st.flare_height_m, int(st.n_elements), int(st.degree),
                    float(st.smooth_width))
    solver = nlp.solver(st.max_iter, st.tol, st.max_cpu_time_s)
    X = np.vstack([flare.h, flare.v, flare.omega, flare.theta])[:, 1:]
    w = nlp.pack(X, flare.theta_dot, flare.flare_duration_s)
    rows = []
    idx = [i for i in range(len(tr["t"])) if 1.0 < tr["h"][i] <= st.flare_height_m][::10]  # every 0.2 s
    for i in idx:
        x0 = np.array([tr["h"][i], tr["v"][i], tr["omega"][i], tr["theta"][i]])
        t_left = tr["h"][i] / max(tr["v"][i], 0.1)
        lbx, ubx, lbg, ubg = nlp.bounds(st, x0, t_left)
        p = np.concatenate([x0, [st.regularisation, st.rate_limit_rad_s]])
        w0, c0 = time.perf_counter(), time.process_time()
        sol = solver(x0=np.clip(w, lbx, ubx), p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        stats = solver.stats()
        w = np.asarray(sol["x"], dtype=float).ravel()
        rows.append((wall, cpu))
        print(json.dumps(dict(h_m=round(float(x0[0]), 3), v_m_s=round(float(x0[1]), 3), wall_s=round(wall, 3),
                              cpu_s=round(cpu, 3), iterations=int(stats.get("iter_count", 0)),
                              status=str(stats.get("return_status")))), flush=True)
    walls, cpus = np.array(rows).T
    print(json.dumps(dict(case="mpc solve time", solves=len(rows), wall_p50_s=float(np.percentile(walls, 50)),
                          wall_p99_s=float(np.percentile(walls, 99)), cpu_p50_s=float(np.percentile(cpus, 50)),
                          cpu_p99_s=float(np.percentile(cpus, 99)), loadavg=os.getloadavg()[0])), flush=True)


if __name__ == "__main__":
    main()
