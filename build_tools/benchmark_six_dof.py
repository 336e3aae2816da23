#!/usr/bin/env python
"""The compiled 6-DOF descent against the compiled translation-only one, side by side (issue 27).

    PYTHONPATH=components .venv/bin/python build_tools/benchmark_six_dof.py [--repeat 3] [--rtol 1e-6]
        [--footprint 10000] [--threads 2]

For each wind (still air, ``8@270`` uniform, the 1/7 power law of 8 m/s at 10 m from 270 deg) and
the same scenario otherwise (the default design and scenario), one process times in turn, best of
``--repeat`` (after one warm-up run that builds the cached libraries):

* the compiled translation-only descent (``simulate_descent(backend="native")``);
* the compiled 6-DOF descent, quasi-steady flapping, and with flap dynamics
  (``simulate_six_dof_descent(backend="native")``), each with the time spent in the C integration
  alone (the rest: the stowed phase and the output table, in Python);

and prints the ratios 6-DOF / translation-only beside the machine (cores, load average, CPU model):
of the wall times (the targets'), and of the process's CPU times beside them (steadier on a loaded
machine; the translation-only descent's table runs on a second thread, so its CPU time is the
larger).
Targets: quasi-steady <= 5x, dynamic <= 20x.  A 6-DOF descent that stops at the tilt limit is
shorter than the translation-only one: its line says so (the ratio is then per simulated second too).

``--footprint N``: then N Monte Carlo footprint samples in 6-DOF (``rotor_footprint`` with
``Scenario(dof=6)``, the default design, the 1/7 power-law wind of 8 m/s at 10 m, speed sigma 25 %,
direction 270 +- 20 deg, seed 1, rtol 1e-5 as the footprint's default, on ``--threads`` threads):
wall and CPU seconds, the landed and diverged counts, against the target of 10,000 in 120 s on 2
cores.
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace

from benchmark_cli import machine   # cores, load average, CPU model (/proc/cpuinfo)


def best(fn, repeat):
    """(best wall s, best CPU s of this process, the last result) over ``repeat`` runs."""
    out, times, cpus = None, [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    return min(times), min(cpus), out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--footprint", type=int, default=0, help="6-DOF footprint samples to time (0: none)")
    ap.add_argument("--threads", type=int, default=None, help="the footprint's threads (default: the batch's)")
    a = ap.parse_args(argv)
    from autorotation.native import six_dof_library
    from autorotation.physics.wind import WindProfile
    from autorotation.simulation.descent import simulate_descent
    from autorotation.simulation.scenario import Design, Scenario
    from autorotation.simulation.six_dof_descent import simulate_six_dof_descent

    winds = {"still air": None,
             "8@270": WindProfile(kind="constant", speed_ref_m_s=8.0, direction_from_deg=270.0),
             "1/7 power law, 8 m/s at 10 m": WindProfile(kind="power_law", speed_ref_m_s=8.0, h_ref_m=10.0,
                                                         alpha=1.0 / 7.0, direction_from_deg=270.0)}
    c_time = {}
    orig = six_dof_library.SixDofKernel.descent

    def timed(self, s0, t0):   # the C integration's own time
        t = time.perf_counter()
        r = orig(self, s0, t0)
        c_time["t"] = time.perf_counter() - t
        return r
    six_dof_library.SixDofKernel.descent = timed
    print(f"machine: {machine()}")
    print(f"rtol {a.rtol:g} (atol = rtol), best of {a.repeat}, default design and scenario")
    for name, w in winds.items():
        sc = Scenario(wind=w)
        run3 = lambda: simulate_descent(Design(), sc, rtol=a.rtol, backend="native").summary
        run3()
        t3, c3, s3 = best(run3, a.repeat)
        print(f"\n{name}: translation-only {t3 * 1e3:8.1f} ms (CPU {c3 * 1e3:7.1f} ms)  "
              f"({s3.get('n_rhs_evaluations', '?')} rate evaluations, "
              f"touchdown {s3['touchdown_time_s']:.2f} s)")
        for flap, target in (("quasi-steady", 5.0), ("dynamic", 20.0)):
            run6 = lambda: simulate_six_dof_descent(Design(), replace(sc, dof=6), rtol=a.rtol, flap=flap,
                                                    backend="native").summary
            run6()
            t6, c6, s6 = best(run6, a.repeat)
            end = (f"touchdown {s6['touchdown_time_s']:.2f} s" if not s6["attitude_diverged"] else
                   f"stopped at {s6['attitude_diverged_time_s']:.2f} s ({s6['attitude_diverged_reason']})")
            ratio = t6 / t3
            verdict = ("not comparable: the 6-DOF descent is the shorter one" if s6["attitude_diverged"] else
                       "met" if ratio <= target else "NOT met")
            print(f"  6-DOF {flap:12s} {t6 * 1e3:8.1f} ms (CPU {c6 * 1e3:7.1f} ms)  (C integration of the last run "
                  f"{c_time['t'] * 1e3:7.1f} ms, {s6['n_rhs_evaluations']} rate evaluations, {end})  ratio {ratio:5.2f}x "
                  f"(CPU {c6 / c3:5.2f}x)  target <= {target:g}x: {verdict}")
    if a.footprint:
        footprint(a.footprint, a.threads)
    print(f"\nmachine: {machine()}")
    return 0


def footprint(n, threads):
    """Time n 6-DOF footprint samples (module docstring)."""
    from autorotation.simulation.footprint import WindUncertainty, footprint_stats, rotor_footprint, sample
    from autorotation.simulation.scenario import Design, Scenario

    base = Scenario(dof=6)
    s = sample(n, 1, WindUncertainty(speed_m_s=8.0, profile="power_law", alpha_range=(1 / 7, 1 / 7)), base=base)
    rotor_footprint(Design(), {k: v[:2] for k, v in s.items()}, base)   # builds / loads the kernels
    t, c = time.perf_counter(), time.process_time()
    r = footprint_stats(rotor_footprint(Design(), s, base, threads=threads))
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    print(f"\n6-DOF footprint, {n} samples: {wall:.1f} s wall, {cpu:.1f} s CPU ({cpu / n * 1e3:.2f} ms each; "
          f"{n / wall:.0f} samples/s), {r['n_landed']} landed, diverged fraction {r['diverged_fraction']:.3f}; "
          f"10,000 at this rate: {1e4 / n * wall:.0f} s wall (target <= 120 s on 2 cores: "
          f"{'met' if 1e4 / n * wall <= 120 else 'NOT met'})")


if __name__ == "__main__":
    sys.exit(main())
