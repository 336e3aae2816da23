"""``autorotation closed-loop-flare``: the flare flown by a control law on sensed states, through a
servo, over a Monte Carlo of the dispersions (:mod:`autorotation.control.closed_loop`), registered
by :mod:`autorotation.cli`.

Prints the touchdown-speed percentiles (p50, p95, p99), the peak-g percentiles, P(v > 3 m/s) and
P(g > limit); ``--json`` one JSON object with ``touchdown_speed_p50_m_s``, ``touchdown_speed_p95_m_s``,
``touchdown_speed_p99_m_s``, ``g_p99`` and the rest.  The paper's design and scenario (still air);
invalid input: one line ``autorotation: error: ...``, exit 2.  A tqdm bar on stderr (a terminal
only) over the chunks of 1,000 samples.
"""
from __future__ import annotations

import json
import math

from .cli_output import UsageError

DESCRIPTION = ("Fly the last part of the descent (from a steady descent at --start-height to "
               "touchdown) with a flare control law on sensed states -- a laser altimeter and an "
               "accelerometer fused by a Kalman filter, a rotor-speed sensor -- through a collective "
               "servo with rate limit, bandwidth, deadband and travel, over a Monte Carlo of the "
               "dispersions (mass, day, rigging, servo rate, trigger, a vertical gust in the last 50 m, "
               "the vortex-ring-state thrust fluctuation, sensor biases and noise).  Controllers: step "
               "(the paper's flare fired on the sensed height), tracking (the optimal flare's schedule "
               "by feedback, gain-scheduled on height), decel (constant-deceleration law), open-loop "
               "(the optimal schedule against time, no feedback), adaptive (tracking plus the integral of the "
               "speed error, against the inflow model's model-form error), mpc (the optimal flare re-solved on the "
               "estimated state every 0.2 s to touchdown, warm-started SQP; about 1.2 s of CPU per sample).  docs/closed_loop.md.")


def register(sub):
    from .control.closed_loop.controllers import CONTROLLERS

    p = sub.add_parser("closed-loop-flare", help="the flare by feedback on sensed states, Monte Carlo "
                                                 "of touchdown speed and peak g", description=DESCRIPTION)
    p.add_argument("--controller", choices=CONTROLLERS, default="tracking",
                   help="the control law (default %(default)s)")
    p.add_argument("--samples", type=int, default=1000, metavar="N",
                   help="Monte Carlo samples, 1..1000000 (default %(default)s)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default %(default)s)")
    p.add_argument("--workers", type=int, default=1, metavar="W",
                   help="processes over the chunks of 1000 samples, 1..64; the numbers do not depend "
                        "on it (default %(default)s)")
    p.add_argument("--rate-hz", type=float, default=50.0, metavar="HZ",
                   help="controller (and accelerometer) rate, 10..1000 Hz (default %(default)s)")
    p.add_argument("--start-height", type=float, default=50.0, metavar="M",
                   help="where the closed loop starts, in a steady descent, 25..120 m (default %(default)s)")
    p.add_argument("--sensor-grade", type=float, default=1.0, metavar="G",
                   help="every sensor error (noise, bias, latency, dropouts) times G, 0..10 "
                        "(default %(default)s: the datasheet figures)")
    p.add_argument("--perfect-sensors", action="store_true", help="the estimator sees the true state")
    p.add_argument("--ideal-actuator", action="store_true",
                   help="the servo follows the command within one period, no limits")
    p.add_argument("--no-dispersion", action="store_true",
                   help="no mass, day, rigging, servo, trigger, gust or vortex-ring dispersion")
    p.add_argument("--max-g", type=float, default=2.24, metavar="G",
                   help="the peak-g limit of P(g > limit), 0.1..20 (default %(default)s: the paper's "
                        "step-flare peak)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_closed_loop)


def _check(name, value, lo, hi):
    if not (math.isfinite(value) and lo <= value <= hi):
        raise UsageError(f"{name} {value:g}: must lie in [{lo:g}, {hi:g}]")


def cmd_closed_loop(a):
    _check("--samples", a.samples, 1, 1_000_000)
    _check("--workers", a.workers, 1, 64)
    _check("--rate-hz", a.rate_hz, 10.0, 1000.0)
    _check("--start-height", a.start_height, 25.0, 120.0)
    _check("--sensor-grade", a.sensor_grade, 0.0, 10.0)
    _check("--max-g", a.max_g, 0.1, 20.0)
    from .control.closed_loop import actuator as act
    from .control.closed_loop import dispersion as dsp
    from .control.closed_loop import sensors as sen
    from .control.closed_loop import make_controller, simulate_closed_loop
    import sys

    from tqdm import tqdm

    from .simulation.flags import quiet

    sensors = sen.PERFECT if a.perfect_sensors else sen.NOMINAL.scaled(a.sensor_grade)
    # a bar where stderr is a terminal only (tqdm's disable=None)
    bar = tqdm(total=-(-a.samples // 1000), desc="closed-loop chunks", disable=None, file=sys.stderr,
               ncols=90)
    done = [0]

    def progress(frac):
        n = round(frac * bar.total)
        bar.update(n - done[0])
        done[0] = n

    with quiet():
        ctrl = make_controller(a.controller)
        res = simulate_closed_loop(ctrl, n=a.samples, seed=a.seed, sensors=sensors,
                                   actuator=act.IDEAL if a.ideal_actuator else act.NOMINAL,
                                   dispersion=dsp.NONE if a.no_dispersion else dsp.NOMINAL,
                                   rate_hz=a.rate_hz, h_start_m=a.start_height, max_g=a.max_g,
                                   workers=a.workers, progress=progress)
    bar.close()
    out = dict(res.stats, seed=a.seed, rate_hz=a.rate_hz, start_height_m=a.start_height,
               sensor_grade=None if a.perfect_sensors else a.sensor_grade,
               perfect_sensors=a.perfect_sensors, ideal_actuator=a.ideal_actuator,
               dispersion=not a.no_dispersion)
    if a.json:
        print(json.dumps(out))
        return 0
    s = out
    print(f"closed-loop flare, controller {s['controller']}: {s['samples']} samples (seed {a.seed}) "
          f"in {s['wall_time_s']:.1f} s")
    print(f"  touchdown speed   p50 {s['touchdown_speed_p50_m_s']:.3f}  p95 {s['touchdown_speed_p95_m_s']:.3f}"
          f"  p99 {s['touchdown_speed_p99_m_s']:.3f}  max {s['touchdown_speed_max_m_s']:.3f} m/s")
    print(f"  peak g            p50 {s['g_p50']:.3f}  p99 {s['g_p99']:.3f}")
    print(f"  P(v > {s['touchdown_limit_m_s']:g} m/s) = {s['p_touchdown_above_limit']:.4f}   "
          f"P(g > {s['g_limit']:g}) = {s['p_g_above_limit']:.4f}   not landed: {s['not_landed']}")
    return 0
