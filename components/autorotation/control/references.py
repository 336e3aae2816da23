"""The reference descents of the flare problem (numpy simulation): the descent without flare
(the state at the flare height, the problem's start) and the paper's step flare (section 3.4.1;
the solver's warm start), and the flare metrics of a descent."""
from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from ..simulation.descent import G0, Design, Scenario, simulate_descent

PAPER_FLARE_MAX_G = 2.24  # the paper's step-flare peak (section 3.4.1)
DEFAULT_FLARE_HEIGHT_M = 20.0
REFERENCE_RTOL = 1e-7  # tolerance of the reference (no-flare, step-flare) and replay simulations
REPLAY_MODE = "time"  # the pitch schedule is replayed against the time since the flare start


def _flare_scenario(scenario: Scenario, flare_height_m: float, theta_rad: float) -> Scenario:
    return replace(scenario, flare_height_m=float(flare_height_m), flare_theta_rad=float(theta_rad))


@functools.lru_cache(maxsize=32)
def no_flare_descent(design: Design, scenario: Scenario, flare_height_m: float,
                     rtol: float = REFERENCE_RTOL):
    """The descent without flare, with a (no-op) flare event at ``flare_height_m`` so that the
    state there is located exactly.  Returns (DescentResult, start) with start = dict(t, h, v,
    omega, theta, a_v, v_i) at the flare height."""
    # In still air the numpy path (scipy LSODA, 1.2 s, no Python schedule): the optimal flare's start
    # state and warm start, whose documented solutions stay as they were (IPOPT's local optimum of the
    # johnson + tip-loss flare moves with a 1e-7 change of the start: 3.35 s against 3.99 s flares,
    # both landing at 0 m/s).  With horizontal motion (only the comparison's no-flare row in a wind:
    # the solve refuses a wind) the compiled 3-D descent, whose numpy twin, the oblique rotor in
    # Python under LSODA, takes minutes.
    res = simulate_descent(design, _flare_scenario(scenario, flare_height_m, design.theta_rad),
                           rtol=rtol, backend="auto" if scenario.horizontal else "numpy")
    t_f = res.summary["flare_start_time_s"]
    if t_f is None:
        raise _no_flare_start(res, scenario, flare_height_m)
    i = int(np.flatnonzero(res.table["t"] == t_f)[0])
    start = {k: float(res.table[k][i]) for k in ("t", "h", "v", "omega", "theta", "a_v", "v_i")}
    return res, start


def _no_flare_start(res, scenario: Scenario, flare_height_m: float) -> ValueError:
    """Why a descent has no flare start (one line, in the core's parameter names, which the command
    line maps to its flags): the rotor must deploy above the flare height, and ``h0_m`` must exceed
    the flare height plus the drop of the free fall over ``t_deploy_s`` (h0_m less the deployment
    height where the rotor deployed, else the drag-free v0 t + g t^2 / 2, an upper bound)."""
    s, sc, hf = res.summary, scenario, float(flare_height_m)
    deployed = bool(np.any(np.asarray(res.table["deployed"]) > 0))
    drop = (sc.h0_m - s["deploy_height_m"] if deployed else
            sc.v0_m_s * sc.t_deploy_s + 0.5 * G0 * sc.t_deploy_s ** 2)
    fix = (f"h0_m must exceed ~{hf + drop:.1f} m (flare_height_m {hf:g} m + ~{drop:.1f} m of free fall "
           f"over t_deploy_s {sc.t_deploy_s:g} s), or t_deploy_s be shorter")
    if not deployed:
        return ValueError(f"h0_m {sc.h0_m:g} m: the stage lands after {s['touchdown_time_s']:.2f} s of free "
                          f"fall, before the rotor deploys, so the flare never starts: {fix}")
    if s["deploy_height_m"] <= hf:
        return ValueError(f"h0_m {sc.h0_m:g} m: the rotor deploys at {s['deploy_height_m']:.1f} m, below "
                          f"flare_height_m {hf:g} m, so the flare never starts: {fix}, or flare_height_m "
                          f"lie below {s['deploy_height_m']:.1f} m")
    return ValueError(f"the descent never reaches the flare height {hf:g} m (it ends at "
                      f"{float(res.table['h'][-1]):.1f} m after {s['touchdown_time_s']:.1f} s)")


@functools.lru_cache(maxsize=32)
def step_flare_descent(design: Design, scenario: Scenario, flare_height_m: float,
                       flare_theta_rad: float = 0.0, rtol: float = REFERENCE_RTOL):
    """The paper's flare: theta switches to ``flare_theta_rad`` below ``flare_height_m``."""
    return simulate_descent(design, _flare_scenario(scenario, flare_height_m, flare_theta_rad),
                            rtol=rtol)


def flare_metrics(res, t_start: float) -> dict:
    """Touchdown speed, peak g over the flare (t >= t_start), flare duration of a DescentResult."""
    t, av = res.table["t"], res.table["a_v"]
    on = t >= t_start - 1e-12
    return dict(touchdown_speed_m_s=float(res.table["v"][-1]),
                peak_g=float(np.max(av[on]) / G0),
                peak_g_whole_descent=float(np.max(av) / G0),
                flare_duration_s=float(t[-1] - t_start),
                omega_touchdown_rad_s=float(res.table["omega"][-1]))


# --------------------------------------------------------------------------------------------
