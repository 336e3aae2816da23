"""Speed of the robust-design study's two workloads, numpy path against the compiled path side by side.

    python build_tools/benchmark_robust.py [--samples 200] [--mc 10000] [--workers 2]

* Monte Carlo descents (``robust.dispersion_task``: one ``simulate_descent`` per sample of the
  uncertainty model -- pitch offset, thesis/ISA atmosphere, ISA+dT, mass factor, deployment time):
  ``--samples`` of them in this process with ``backend="numpy"`` and with the compiled kernel
  (ratio), then ``--mc`` of them (table 1 design) on the sweep executor with ``--workers``
  processes, the figure of the issue's target (10,000 descents <= 60 s on 2 cores).
* The robust objective (``RobustEvaluator``): one generation-sized call (64 designs x 68 training
  points, one ``simulate_batch`` per training scenario), compiled path; x 17 calls (the initial
  population and 16 generations of the full-size study) it estimates the optimisation's wall time
  (target <= 5 min; the notebook measures the real one).

* ``--ga POPSIZE MAXITER [--screen K ...]``: the robust optimisation itself (the notebook's training
  set, structural mass model, both inflow models, ``differential_evolution`` as the notebook calls it)
  once per screening value K (0: every trial at every training point; K > 0: trials bounded first over
  K scenarios, :class:`~autorotation.optimisation.robust.RobustEvaluator`): wall and CPU time (with
  ``--workers 1`` the descents run in this process, so the CPU time is the work, less sensitive to
  the machine's load than the wall time), descents run, trials screened out and the optimum, which
  must not depend on K; ``--seed`` the optimiser's seed (another seed checks that the optimum is
  no artefact of one).

The machine's load average is printed next to the figures: on a shared machine they move with it.
"""
from __future__ import annotations

import argparse
import os
import time
import numpy as np

from autorotation.optimisation.robust import RobustEvaluator
from autorotation.studies import robust as rb

TABLE1 = dict(nb=4, radius_m=1.9213, chord_m=0.0926, theta_deg=-2.8123)


def robust_ga(popsize: int, maxiter: int, screens, workers: int = 1, seed: int = 1):
    """The robust optimisation at the notebook's training set for each screening value (module docstring)."""
    from scipy.optimize import differential_evolution

    from autorotation.simulation.descent import Scenario
    from autorotation.studies import execution as exe
    base = Scenario(h0_m=3000.0, mass_model="structural")
    u = rb.Uncertainty(pitch_deg=0.25, atmospheres=("thesis", "isa"), temperature_K=15.0, mass_fraction=0.05,
                       deploy_s=0.5, inflow_models=("paper", "castles_gray-calibrated"))
    bounds = [(2, 8), (1.0, 3.0), (0.05, 0.40), (-6.0, -2.0)]
    print(f"seed {seed}, population {popsize} x 4, {maxiter} generations")
    print("| screen K | designs | descents run | of all | trials screened | wall [s] | CPU [s] | load at start | optimum | J [m/s] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    sweeper = exe.Sweeper(workers, "", progress=False) if workers > 1 else None
    try:
        for k in screens:
            ev = RobustEvaluator(u, base, rtol=1e-4, altitudes_m=(3000.0, 6000.0), screen_scenarios=k,
                                 executor=sweeper.executor if sweeper else None)
            load = os.getloadavg()[0]
            t, cpu = time.perf_counter(), time.process_time()
            o = differential_evolution(ev, bounds, integrality=[True, False, False, False], vectorized=True,
                                       updating="deferred", popsize=popsize, maxiter=maxiter, tol=0.0, atol=0.0,
                                       mutation=(0.5, 1.0), recombination=0.7, seed=seed, polish=False, init="sobol",
                                       callback=ev.callback())
            wall, cpu = time.perf_counter() - t, time.process_time() - cpu
            every = ev.n_evaluations * ev.n_points
            print(f"| {k} | {ev.n_evaluations} | {ev.n_simulations} | {ev.n_simulations / every:.3f} | {ev.n_screened} "
                  f"| {wall:.1f} | {cpu:.1f} | {load:.2f} | {[round(float(v), 5) for v in o.x]} | {o.fun:.6f} |", flush=True)
    finally:
        if sweeper:
            sweeper.close()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ga", nargs=2, type=int, metavar=("POPSIZE", "MAXITER"),
                    help="run the robust optimisation instead (module docstring)")
    ap.add_argument("--screen", nargs="+", type=int, default=[4], help="with --ga: screening values K")
    ap.add_argument("--seed", type=int, default=1, help="with --ga: the optimiser's seed (the notebook's: 1)")
    ap.add_argument("--samples", type=int, default=200, help="in-process descents per path (ratio)")
    ap.add_argument("--mc", type=int, default=10000, help="Monte Carlo descents on the executor")
    ap.add_argument("--workers", type=int, default=2, help="worker processes of the Monte Carlo")
    args = ap.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f} (2 cores)")
    if args.ga:
        robust_ga(*args.ga, args.screen, args.workers, args.seed)
        return
    u = rb.Uncertainty()
    s = u.sample(args.samples, seed=7)
    chunk = dict(designs=[TABLE1], samples=s)
    warm = dict(designs=[TABLE1], samples={k: v[:1] for k, v in s.items()})
    rb.dispersion_task(warm)  # the kernel's first use in this process: its build check and table load
    rb.dispersion_task(dict(warm, backend="numpy"))
    t = time.perf_counter()
    fast = rb.dispersion_task(chunk)
    t_fast = time.perf_counter() - t
    t = time.perf_counter()
    ref = rb.dispersion_task(dict(chunk, backend="numpy"))
    t_np = time.perf_counter() - t
    dv = np.nanmax(np.abs(fast["touchdown_speed_m_s"] / ref["touchdown_speed_m_s"] - 1))
    print("| workload | numpy | compiled | ratio |\n| --- | --- | --- | --- |")
    print(f"| {args.samples} Monte Carlo descents, one process | {t_np:.2f} s ({1e3 * t_np / args.samples:.1f} ms each) "
          f"| {t_fast:.2f} s ({1e3 * t_fast / args.samples:.2f} ms each) | {t_np / t_fast:.0f}x |")
    print(f"(largest touchdown-speed difference between the paths at rtol 1e-4: {dv:.1e} relative)")

    if args.mc > 0:
        big = u.sample(args.mc, seed=11)
        mc = rb.run_dispersion([TABLE1], big, max_workers=args.workers, progress=True, desc="Monte Carlo")
        print(f"| {args.mc} Monte Carlo descents, {args.workers} processes | | {mc['wall_s']:.1f} s "
              f"({1e4 * mc['wall_s'] / args.mc:.1f} s per 10,000; target 60 s) | |")

    ev = RobustEvaluator(u)
    rng = np.random.default_rng(3)
    x = np.vstack([rng.integers(2, 6, 64), rng.uniform(1.0, 3.0, 64), rng.uniform(0.05, 0.15, 64),
                   rng.uniform(-6.0, -2.0, 64)])
    t = time.perf_counter()
    ev(x)
    t_gen = time.perf_counter() - t
    print(f"| robust objective, 64 designs x {ev.n_points} points ({ev.n_simulations} descents), one process "
          f"| | {t_gen:.1f} s; x 17 calls = {17 * t_gen:.0f} s (target 300 s) | |")
    print(f"load average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
