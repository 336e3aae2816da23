"""The closed-loop flare through the FMUs: atmosphere.fmu, rotor.fmu and body.fmu coupled by our
master's Gauss-Seidel pass (:class:`autorotation.fmi.coupling.Coupling`, the one
:mod:`autorotation.fmi.master` steps), with
controller.fmu commanding the collective -- the co-simulation twin of the in-process loop
:func:`autorotation.control.closed_loop.simulate_closed_loop` (and of fmus/closed_loop.ssp in an
external tool).

Start: as the in-process loop's nominal sample, the no-flare descent's state (h, v, omega) at
``h_start_m`` (:func:`autorotation.control.no_flare_descent`, still air); the rotor deployed from
t = 0 at that omega (parameter omega0, input deployed), the body at (h0, v0).  One communication
step H = 1/rate_hz per control period, t_k = k H:

    controller inputs h, v, a_v (body), g (atmosphere), omega (rotor) at t_k -> theta (the period's
    servo position, direct feedthrough of h, v, omega); the Gauss-Seidel pass over [t_k, t_k + H]
    with that theta (atmosphere -> rotor -> body); the controller's doStep commits the period.

Touchdown: the body's own (located inside its RK4 substep); the peak g is the largest a_v / g0 of
the communication points (the in-process loop's: a_v at each period's start).  The MPC is not
here: it stays master-side Python (``--controller mpc`` in-process only; docs/closed_loop.md).
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from ...fmi.component import Component, _LogSink
from ...fmi.fmu_set import FmuSet, default_fmu_dir
from ...simulation.descent import G0, Design, Scenario
from .fmu_spec import LAW_NAMES

CONTROLLER_INPUTS = ("h", "v", "a_v", "g", "omega")


def start_state(design: Design, scenario: Scenario, h_start_m: float) -> dict:
    """The no-flare descent's state at h_start_m (the in-process loop's nominal start)."""
    from ..references import no_flare_descent
    from ..solve import still_air

    return no_flare_descent(design, still_air(scenario), float(h_start_m))[1]


def simulate_closed_loop_cosim(law: str = "tracking", design: Design = Design(), scenario: Scenario = Scenario(),
                               fmu_dir=None, controller_fmu=None, controller_parameters=None,
                               h_start_m: float = 50.0, rate_hz: float = 50.0, t_max_s: float = 30.0,
                               start=None, record: bool = False) -> dict:
    """One closed-loop descent through the FMUs (module docstring).  ``controller_parameters``:
    controller.fmu parameters by name (e.g. ``perfect_sensors``, ``seed``, the servo's);
    ``controller_fmu``: its path (default ``fmu_dir/controller.fmu``); ``start``: the start state
    dict (h, v, omega; default :func:`start_state`).  Returns touchdown_speed_m_s,
    touchdown_time_s, peak_g, landed and, with ``record``, the time series (t, h, v, theta,
    h_est, v_est)."""
    if law not in LAW_NAMES:
        raise ValueError(f"law must be one of {LAW_NAMES}, got {law!r}")
    fmu_dir = Path(fmu_dir) if fmu_dir is not None else default_fmu_dir()
    st = start if start is not None else start_state(design, scenario, h_start_m)
    sc = replace(scenario, h0_m=float(st["h"]), v0_m_s=float(st["v"]))
    t_now = [0.0]
    sink = _LogSink()
    fmus = FmuSet(fmu_dir, sink, lambda: t_now[0])
    ctrl = None
    try:
        cache = fmus.setup(design, sc, "gs", overrides={"rotor": {"omega0": float(st["omega"])}})
        link = fmus.link
        ctrl = Component("controller", Path(controller_fmu) if controller_fmu else fmu_dir / "controller.fmu",
                         sink, lambda: t_now[0])
        params = dict(law=LAW_NAMES.index(law), rate_hz=float(rate_hz), theta_design=float(design.theta_rad))
        params.update(controller_parameters or {})
        for name, value in params.items():
            ctrl.set(name, value)
        ctrl.initialize(0.0)
        c_in, c_out = ctrl.port(list(CONTROLLER_INPUTS)), ctrl.port(["theta", "h_est", "v_est"])
        H = 1.0 / float(rate_hz)
        cache["rho"], cache["mu"], cache["g"] = link.air_at(cache["h"], 0.0)
        cache["omega"] = float(st["omega"])
        peak = -math.inf
        rec = {k: [] for k in ("t", "h", "v", "theta", "h_est", "v_est")} if record else None
        k = 0
        while not cache.get("touched_down") and k * H < t_max_s:
            t = k * H
            t_now[0] = t
            ctrl.set_port(c_in, [cache["h"], cache["v"], cache["a_v"], cache["g"], cache["omega"]])
            theta, h_est, v_est = ctrl.get_port(c_out)
            if k > 0:
                peak = max(peak, cache["a_v"] / G0)
            if rec is not None:
                for key, val in zip(rec, (t, cache["h"], cache["v"], theta, h_est, v_est)):
                    rec[key].append(val)
            link.step(cache, t, H, theta, True)
            ctrl.do_step(t, H)
            k += 1
        bod = fmus.comp["body"]
        landed = bool(cache.get("touched_down"))
        out = dict(law=law, landed=landed, touchdown_speed_m_s=bod.get("touchdown_speed") if landed else math.nan,
                   touchdown_time_s=bod.get("touchdown_time") if landed else math.nan, peak_g=peak, steps=k)
        if rec is not None:
            out["trajectories"] = rec
        return out
    finally:
        if ctrl is not None:
            ctrl.free()
        fmus.close()
