"""The loops of the co-simulation master: fixed communication steps, and adaptive steps.

Both advance a :class:`~.master.CoSimulation` ``m`` (its clock ``m.t``, coupling cache ``m.cache``,
event flags and result rows) through its FMU set, and apply the events (:mod:`.events`):
deployment (a time event hit exactly), flare start and touchdown (state events).

:class:`FixedStepping`
    communication points t_k = k H (the step that contains the deployment time is cut so that
    t_deploy is hit exactly); the flare switch happens at the first point below the flare height
    (no location), the touchdown is interpolated linearly between the last two points (or taken
    from the body's own interpolation).  Every step is checked by a
    :class:`~.step_control.DivergenceMonitor`.
:class:`AdaptiveStepping`
    step doubling (one step H, rollback, two steps H/2) with the error estimate and the PI rules
    of :class:`~.step_control.StepSizeController`; a component's fmi2Discard is a retry with a
    shorter step; flare start and touchdown located by :class:`~.events.EventLocator`.
"""
from __future__ import annotations

import math

from . import events as _events
from .component import CosimError
from .coupling import coupled_state
from .step_control import DivergenceMonitor

T_MAX_S = 1e5  # a descent that has not reached the ground by then is an error


class _Stepping:
    """What both loops do to the master at an accepted point: count it, deploy, flare, land."""

    def __init__(self, m):
        self.m = m

    def crossed(self, c):
        m = self.m
        return _events.crossed(c, m.scenario.flare_height_m, m.flare_t is not None)

    def accept(self, hit_deploy):
        m = self.m
        m.n_accepted += 1
        if hit_deploy:
            m.t = m.scenario.t_deploy_s  # exactly
            m.deployed = True

    def start_flare(self):
        m = self.m
        m.flare_t = m.t
        m.theta = m.scenario.flare_theta_rad

    def land(self, t_td, v_td, h):
        m = self.m
        m.landed = True
        m.touchdown = (t_td, v_td)
        m.t = t_td
        m.cache["h"], m.cache["v"] = h, v_td
        m._record()
        m._fill_atmosphere()

    def check_time(self):
        if self.m.t > T_MAX_S:
            raise RuntimeError("co-simulation did not reach the ground within 1e5 s")


class FixedStepping(_Stepping):
    """Fixed communication step ``H`` (s) until touchdown (module docstring)."""

    def run(self, H):
        m = self.m
        monitor = DivergenceMonitor(m.mass_kg, m.inertia_kg_m2)
        while not m.landed:
            step, hit = _events.deploy_limit(m.t, H, m.scenario.t_deploy_s, m.deployed)
            prev = (m.t, dict(m.cache))
            m._coupled_step(m.t, step)
            m.recorder.fill_air_from(prev[0], m.cache)
            monitor.check(coupled_state(prev[1], m.t)[:3], m._y(m.t + step)[:3], m.cache["g"],
                          m.t + step, step)
            m.t = m.t + step
            self.accept(hit)
            ev = self.crossed(m.cache)
            if ev == "touchdown":
                c = m.cache
                if c["touched_down"] and "touchdown_time" in c:
                    t_td, v_td = c["touchdown_time"], c["touchdown_speed"]
                else:
                    (tp, cp) = prev
                    fr = cp["h"] / (cp["h"] - c["h"])
                    t_td, v_td = tp + fr * (m.t - tp), cp["v"] + fr * (c["v"] - cp["v"])
                self.land(t_td, v_td, h=0.0)
            else:
                m._record()
                if ev == "flare":
                    self.start_flare()
                if self.tilted(m.cache):
                    return
            self.check_time()

    def tilted(self, c) -> bool:
        """6-DOF (the cache carries the body's tilt): the descent stops, as the in-process 6-DOF's,
        once the tilt reaches TILT_LIMIT_DEG (outside the model's small-angle range); the master's
        ``attitude_diverged`` records (t s, h m, x m, y m) there."""
        from ..simulation.six_dof_descent import TILT_LIMIT_DEG

        if c.get("tilt", 0.0) < math.radians(TILT_LIMIT_DEG):
            return False
        self.m.attitude_diverged = (self.m.t, c["h"], c.get("x", 0.0), c.get("y", 0.0))
        return True


class AdaptiveStepping(_Stepping):
    """Adaptive communication steps under the master's :class:`~.step_control.StepSizeController`
    ``m.stepper`` (module docstring)."""

    def __init__(self, m):
        super().__init__(m)
        self.locator = _events.EventLocator(m)

    def locate(self, event, snap, t, H):
        """Locate ``event`` in the step [t, t + H] from ``snap``; touchdown: lands."""
        m = self.m
        tau = self.locator.locate(event, snap, t, H)
        if event == "touchdown":
            c = m.cache
            if c["touched_down"] and "touchdown_time" in c:
                self.land(c["touchdown_time"], c["touchdown_speed"], h=0.0)
            else:
                self.land(t + tau, c["v"], h=c["h"])
        return tau

    def advance_to(self, t_target):
        """Adaptive steps until m.t == t_target (hit exactly) or touchdown.  Returns m.t."""
        m = self.m
        ctl = m.stepper
        while not m.landed and m.t < t_target - 1e-12:
            t = m.t
            H_prop = ctl.proposal()
            H, hit_deploy = _events.deploy_limit(t, H_prop, m.scenario.t_deploy_s, m.deployed)
            hit_target = False
            if t + H >= t_target - 1e-9 * max(1.0, abs(t_target)):
                H, hit_target, hit_deploy = t_target - t, True, hit_deploy and \
                    abs(t_target - m.scenario.t_deploy_s) < 1e-12
            snap = m._snapshot()
            try:
                try:  # step doubling: one step H, then from the same states two steps H/2
                    m._coupled_step(t, H)
                    m.recorder.fill_air_from(t, m.cache)
                    y1 = m._y(t + H)
                    m._restore(snap)
                    m._coupled_step(t, 0.5 * H)
                    mid_ev = self.crossed(m.cache)
                    if not m.cache["touched_down"]:
                        m._coupled_step(t + 0.5 * H, 0.5 * H)
                    y2 = m._y(t + H)
                except CosimError as e:
                    if e.status != 2 or not ctl.can_shrink(H):
                        raise
                    m._restore(snap)
                    m.n_rejected += 1
                    ctl.discarded(H)
                    continue
                err = ctl.error(y1, y2)
                if err > 1.0 and ctl.can_shrink(H):
                    m._restore(snap)
                    m.n_rejected += 1
                    ctl.rejected(H, err)
                    continue
                # accepted (the two-half-step solution)
                ev = self.crossed(m.cache) or mid_ev
                if ev is not None:
                    H_full = H
                    H = self.locate(ev, snap, t, H)
                    if H != H_full:
                        hit_deploy = hit_target = False
                ctl.accepted(H, err, H_prop, hit_target)
            finally:
                m._free(snap)
            if m.landed:
                break
            m.t = t_target if hit_target else t + H
            self.accept(hit_deploy)
            m._record()
            if ev == "flare":
                self.start_flare()
            self.check_time()
        return m.t
