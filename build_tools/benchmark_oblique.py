"""Cost of one oblique-flow rotor evaluation against the axial one, side by side in one process.

    python build_tools/benchmark_oblique.py [--repeat 5] [--points 2000] [--blade-tip-loss B|wheatley]

At the GA-like design's terminal state (4 blades, R 1.9213 m, c 0.0926 m, 20 sections, theta
-2.8123 deg, V_c 8 m/s, omega 45 rad/s, weight 700 N) with an in-plane air speed of 5 m/s:

* the compiled kernel (one batch call of ``--points`` operating points, per point): the axial
  ``ar_rotor_performance`` against ``ar_rotor_oblique`` with n_psi = 12 and 24 (uniform inflow and
  Drees), for the paper, momentum and johnson inflow models, and the blade-element sweeps per point;
* numpy (one call per point, Python overhead included): ``Rotor.performance`` against
  ``oblique.oblique_performance``.

``--blade-tip-loss``: the same with the blade tip loss on (both rotors; run it beside a run without
to see its cost).  Best of ``--repeat`` wall times; prints the machine (nproc, load average, CPU model) and a markdown
table with the ratios oblique / axial.
"""
from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from autorotation.native import library
from autorotation.physics import oblique
from autorotation.physics.rotor import Rotor, RotorGeometry

DESIGN = (4, 1.9213, 0.0926, 0.1, 20)
STATE = dict(V_c=8.0, omega=45.0, theta=math.radians(-2.8123), rho=1.2, mu=1.8e-5, weight=700.0)
V_H = 5.0


def machine() -> str:
    model = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"nproc {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}, CPU {model}"


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--points", type=int, default=2000)
    ap.add_argument("--blade-tip-loss", default=None, metavar="B|wheatley",
                    type=lambda v: v if v == "wheatley" else float(v))
    args = ap.parse_args(argv)
    k = library.load()
    n = args.points
    rng = np.random.default_rng(1)
    V_c = STATE["V_c"] * (1 + 0.01 * rng.standard_normal(n))   # distinct points (no caching anywhere)
    s = STATE
    print(machine() + f", blade_tip_loss {args.blade_tip_loss}")
    rows = ["| inflow | evaluation | per point | ratio to axial | sweeps per point |", "| --- | --- | ---: | ---: | ---: |"]
    for inflow in ("paper", "momentum", "johnson"):
        r = k.rotor(*DESIGN, inflow=inflow, blade_tip_loss=args.blade_tip_loss)
        k.take_sweeps()
        t_ax = best(lambda: k.rotor_performance(r, V_c, s["omega"], s["theta"], s["rho"], s["mu"], s["weight"]),
                    args.repeat) / n
        sw = k.take_sweeps() / (n * args.repeat)
        rows.append(f"| {inflow} | C axial ar_rotor_performance | {t_ax * 1e6:.2f} us | 1 | {sw:.1f} |")
        for n_psi in (12, 24):
            for grad in (None, "drees"):
                t = best(lambda: k.rotor_oblique(r, V_c, V_H, s["omega"], s["theta"], s["rho"], s["mu"],
                                                 s["weight"], n_psi=n_psi, inflow_gradient=grad), args.repeat) / n
                sw = k.take_sweeps() / (n * args.repeat)
                rows.append(f"| {inflow} | C oblique n_psi={n_psi} {grad or 'uniform'} | {t * 1e6:.2f} us | "
                            f"{t / t_ax:.1f} | {sw:.1f} (x {n_psi} azimuths) |")
        # along a trajectory: the inflow solve warm-started from the previous point (axial and oblique)
        traj_vc = np.linspace(8.5, 7.5, n)
        t_ax_w = best(lambda: k.lib.ar_api_rotor_performance_warm, 1)  # (resolve the symbol once)
        counts = (library.ctypes.c_long * 2)()
        flat = [np.ascontiguousarray(np.broadcast_to(v, (n,)), dtype=float)
                for v in (traj_vc, s["omega"], s["theta"], s["rho"], s["mu"], s["weight"])]
        out = np.empty((n, 8))
        k.lib.ar_api_rotor_performance_warm.argtypes = [library.ctypes.c_void_p, library.ctypes.POINTER(library.ArRotor),
                                                        library.ctypes.c_int] + [library._P] * 8 + \
            [library.ctypes.POINTER(library.ctypes.c_long)]
        t_ax_w = best(lambda: k.lib.ar_api_rotor_performance_warm(
            k._ctx, library.ctypes.byref(r), n, *(library._ptr(a) for a in flat), None, library._ptr(out), counts),
            args.repeat) / n
        sw = k.take_sweeps() / (n * args.repeat)
        rows.append(f"| {inflow} | C axial, warm-started along a trajectory | {t_ax_w * 1e6:.2f} us | 1 | {sw:.1f} |")
        for n_psi in (12, 24):
            t = best(lambda: k.rotor_oblique(r, traj_vc, V_H, s["omega"], s["theta"], s["rho"], s["mu"], s["weight"],
                                             n_psi=n_psi, warm=True), args.repeat) / n
            sw = k.take_sweeps() / (n * args.repeat)
            rows.append(f"| {inflow} | C oblique n_psi={n_psi} uniform, warm-started | {t * 1e6:.2f} us | "
                        f"{t / t_ax_w:.1f} | {sw:.1f} |")
        rotor = Rotor(RotorGeometry.create(*DESIGN), inflow, blade_tip_loss=args.blade_tip_loss)
        m = 20
        t_np_ax = best(lambda: [rotor.performance(v, s["omega"], s["theta"], s["rho"], s["mu"], s["weight"])
                                for v in V_c[:m]], max(1, args.repeat // 2)) / m
        t_np_ob = best(lambda: [oblique.oblique_performance(rotor, v, V_H, s["omega"], s["theta"], s["rho"],
                                                            s["mu"], s["weight"]) for v in V_c[:m]],
                       max(1, args.repeat // 2)) / m
        rows.append(f"| {inflow} | numpy axial Rotor.performance | {t_np_ax * 1e3:.2f} ms | 1 | - |")
        rows.append(f"| {inflow} | numpy oblique n_psi=12 | {t_np_ob * 1e3:.2f} ms | {t_np_ob / t_np_ax:.1f} | - |")
    print("\n".join(rows))
    print(machine())


if __name__ == "__main__":
    main()
