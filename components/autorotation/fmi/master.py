"""Co-simulation master over the three component FMUs (atmosphere, rotor, body) with fmpy.

Modules of the master (``autorotation.fmi``): :mod:`.component` (one FMU instance, its logger and
checked FMI calls), :mod:`.coupling` (one communication step over the three FMUs),
:mod:`.step_control` (adaptive step size, divergence check of fixed steps), :mod:`.events`
(deployment, flare start, touchdown, event location), :mod:`.state` (FMU-state snapshots, the
master's own state), :mod:`.fmu_set` (the three FMUs, their parameters and wiring),
:mod:`.stepping` (the fixed-step and adaptive loops), :mod:`.recording` (the result table); this
module holds :class:`CoSimulation`, which composes them, and re-exports the rest.

Each FMU is extracted once per process (cached by path, size and mtime) and instantiated through
:class:`fmpy.fmi2.FMU2Slave` with a unique instance name, so several masters (and the nested master
inside ``descent.fmu``) can coexist in one process.  Variable names, value references and types
are read from each ``modelDescription.xml``; nothing is hard-coded but the names of the interface.

Coupling (Gauss-Seidel, one communication step [t, t + H])::

    atmosphere(h(t))                  -> rho, mu, g
    rotor(V_c = v(t), rho, mu, theta, weight = m g, deployed)   integrates omega -> thrust, ...
    body(thrust, rho, g, m_recovery)  integrates h, v            -> h(t + H), v(t + H)

With a horizontal wind (``Scenario.wind``, constant / power_law / logarithmic: the profiles
atmosphere.fmu has; a 'table' is a ValueError) or a horizontal start velocity, the same pass also
carries wind_u, wind_v (atmosphere -> body), the body's air velocity (-> rotor V_h_x, V_h_y) and the
rotor's H_x, H_y (-> body rotor_force_x/y), and the step control's error norm adds (v_x, v_y);
in still air none of these is touched (:mod:`.coupling`).  The summary then carries
landing_x_m, landing_y_m and drift_m (:func:`autorotation.simulation.descent.landing_fields`).

The order atmosphere -> rotor -> body gives every component the freshest values available: the
atmosphere needs only h, known at t; the rotor needs the atmosphere at h(t) and the descent speed
v(t); the body then gets the rotor's thrust at the *end* of the step (omega(t + H)), not the one
of the previous step.  The only lag left is in V_c and in rho, mu, g, which are held at their
values of time t over the step (zero-order hold; no input extrapolation: pythonfmu FMUs cannot
interpolate inputs).  This coupling, ``coupling="gs"`` (the default), is therefore first order in
H, whatever the FMUs do inside: the local error of a step is O(H^2).

``coupling="pc"`` (optional, second order): each communication step is a predictor-corrector pair
of such Gauss-Seidel passes.  The predictor pass above gives h(t + H), v(t + H); all three FMUs are
rolled back (fmi2SetFMUstate) and the corrector pass holds the inputs at better constants: the
atmosphere at the midpoint height, V_c at the midpoint speed, and the body's thrust at the
trapezoidal mean of the thrust at t and at t + H (the rotor's output after its step, read with the
predicted V_c and air at t + H).  Inputs are still held constant over the step; the local error
is O(H^3), at twice the cost per step.  See build_tools/benchmark_cosim.py for when it pays.

Internal steps: in adaptive mode the master sets the components' ``dt_internal`` to H_max, i.e. one
RK4 substep of the rotor's omega and of the body's (h, v) per communication step, so the step-
doubling estimate measures the components' integration error together with the coupling error
and the step control governs both.  Deployment is commanded by the master through the rotor's
input ``deployed`` (the rotor's own ``t_deploy`` clock is disabled); theta is a rotor input set by
the master (the flare).

Modes (:meth:`CoSimulation.run`):

fixed step H
    communication points t_k = k H (the step that contains the deployment time is cut so that
    t_deploy is hit exactly; the grid then continues from there).  The flare switch happens at the
    first communication point below the flare height (no location), the touchdown is interpolated
    linearly between the last two points (or taken from the body's own interpolation).  Every
    step is checked for divergence (:class:`~.step_control.DivergenceMonitor`): the coupled system
    is passive, so a step in which the mechanical energy m g h + m v^2/2 + I omega^2/2 grows, a
    period-2 oscillation of v that does not decay, or a state that is not finite raises
    :class:`CosimDivergedError` (an explicit coupling beyond its stability limit oscillates with
    period 2 H and pumps energy or keeps a limit cycle).
adaptive (default)
    local error by step doubling: from the saved FMU states (fmi2GetFMUstate on all three) one
    step H, then roll back (fmi2SetFMUstate) and two steps H/2.  The difference of the coupled
    states (h, v, omega) is scaled componentwise by atol_i + rtol |y_i| and its max norm is the
    error estimate ``err``.  err <= 1: accept the more accurate two-half-step solution (the FMUs
    are already there).  err > 1: roll all three FMUs back and retry with a smaller H.  The next H
    follows a PI controller (Gustafsson, Hairer & Wanner II.4 with k = 2, the order of the local
    error of the first-order coupling; k = 3 for ``coupling="pc"``)::

        H_new = H min(fac_max, max(fac_min, 0.9 err^(-0.7/k) err_prev^(0.4/k)))

    within [H_min, H_max], and with no growth right after a rejection.  Events:

    * deployment, a time event: the step is shortened to land exactly on t_deploy;
    * flare start, a state event h = h_flare: on a sign change of h - h_flare inside an accepted
      step, roll back and locate the crossing by the Illinois (safeguarded secant) method on the
      step length to |h - h_flare| <= 1 cm, accept that shortened step, then switch the rotor
      input theta to the flare pitch;
    * touchdown h = 0: located the same way to |h| <= 1 mm (if the body already stopped itself at
      h = 0 inside a trial step, its own interpolated touchdown time and speed are used, i.e.
      "interpolated exactly").

    A component that answers fmi2Discard makes the master roll back and retry a shorter step
    (down to H_min); fmi2Error / fmi2Fatal stop the run at once.  Either way the failure raises a
    :class:`CosimError` that names the FMU, the simulation time and the FMU's own log message
    (captured through a logger callback passed to fmi2Instantiate, see
    :class:`~.component._LogSink`).

Results: a :class:`CosimResult`, a :class:`~autorotation.simulation.descent.DescentResult` whose table has
the fast path's columns (one row per accepted communication point; the rotor's outputs at a point
were computed with V_c and rho held from the start of the step ending there) and whose summary is
:func:`autorotation.simulation.descent.summarise` plus the step statistics ``n_steps_accepted``,
``n_steps_rejected``, ``n_fmu_steps`` (Gauss-Seidel passes over the three FMUs, every trial and
predictor included) and ``wall_time_s``.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from ..simulation.descent import Design, Scenario
from . import state as _state
from .component import _STATUS, Component, CosimError, _LogSink, _extract_once  # noqa: F401
from .coupling import COUPLINGS, Coupling, coupled_state  # noqa: F401
from .events import FLARE_TOL_M, TOUCHDOWN_TOL_M  # noqa: F401
from .fmu_set import (COMPONENTS, STRUCTURE_PARAMETERS, FmuSet, default_fmu_dir,  # noqa: F401
                      parameter_values)
from .recording import TABLE_COLUMNS, CosimResult, ResultRecorder  # noqa: F401
from .state import _Snapshot  # noqa: F401
from .step_control import (DEFAULT_RTOL, CosimDivergedError, DivergenceMonitor,  # noqa: F401
                           StepControl, StepSizeController)
from .stepping import AdaptiveStepping, FixedStepping

__all__ = ["COMPONENTS", "COUPLINGS", "DEFAULT_RTOL", "TABLE_COLUMNS", "Component", "CoSimulation",
           "CosimDivergedError", "CosimError", "CosimResult", "StepControl", "default_fmu_dir",
           "parameter_values", "simulate_cosim"]


class CoSimulation(_state.MasterState):
    """Master over atmosphere.fmu, rotor.fmu and body.fmu (module docstring).

    Composes :class:`~.fmu_set.FmuSet` (the FMUs, parameters, wiring, snapshots), the loops of
    :mod:`.stepping` (with :class:`~.step_control.StepSizeController` and
    :class:`~.events.EventLocator`) and :class:`~.recording.ResultRecorder`; holds the master's
    state: the clock ``t`` (s), the coupling ``cache`` (h, v, omega, rho, ... at ``t``), the pitch
    ``theta`` (rad), the event flags and the step counters (:data:`~.state.SCALARS`; saved and
    restored as a whole by :class:`~.state.MasterState`).

    ``fmu_dir`` holds the three FMUs (default :func:`default_fmu_dir`).  ``input_hook``, if given,
    is called as ``input_hook(component, t, inputs)`` with the dict of inputs about to be set on a
    component at the start of a step and may modify it (fault injection in tests).  Use as a
    context manager or call :meth:`close`.

    Incremental use (``descent.fmu``): :meth:`setup`, then :meth:`advance_to` (returns at the
    requested time or at touchdown), :meth:`outputs`, :meth:`result`.  :meth:`run` does it all.
    """

    def __init__(self, design: Design = Design(), scenario: Scenario = Scenario(), fmu_dir=None,
                 input_hook=None, log_echo=None, coupling: str = "gs"):
        if coupling not in COUPLINGS:
            raise ValueError(f"coupling must be one of {COUPLINGS}, got {coupling!r}")
        self.coupling = coupling
        self.design = design
        self.design.geometry()  # validates
        self.scenario = scenario.validate()
        self.fmu_dir = Path(fmu_dir) if fmu_dir is not None else default_fmu_dir()
        self.input_hook = input_hook
        self.t = 0.0
        self.sink = _LogSink(echo=log_echo)
        self.fmus = None
        self.fmus = FmuSet(self.fmu_dir, self.sink, lambda: self.t)
        self._ready = False
        self.stepper = None  # StepSizeController once configured
        self.recorder = ResultRecorder()

    # --- lifecycle --------------------------------------------------------------------------
    def close(self):
        if self.fmus is not None:
            self.fmus.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    @property
    def comp(self) -> dict:
        """{name: :class:`~.component.Component`} of the three FMUs (empty once closed)."""
        return self.fmus.comp if self.fmus is not None else {}

    @property
    def link(self) -> Coupling | None:
        return self.fmus.link if self.fmus is not None else None

    def setup(self, stop_time=None, internal_step=None):
        """Set parameters, initialise the three FMUs, read the initial state (t = 0).

        internal_step: the components' largest internal substep ``dt_internal`` (s); None keeps
        the FMUs' default (0.05 s)."""
        self.internal_step = internal_step
        self.cache = self.fmus.setup(self.design, self.scenario, self.coupling, self.input_hook,
                                     stop_time=stop_time, internal_step=internal_step)
        self.mass_kg, self.m_recovery = self.fmus.mass_kg, self.fmus.m_recovery
        self.inertia_kg_m2 = self.fmus.inertia_kg_m2
        self.t = 0.0
        self.theta = self.design.theta_rad
        self.deployed = self.scenario.t_deploy_s <= 0.0
        self.flare_t = None
        self.landed = False
        self.touchdown = None  # (t, v) once landed
        self.attitude_diverged = None  # 6-DOF: (t, h, x, y) where the tilt reached its limit (stepping.py)
        self.recorder = ResultRecorder()
        self.n_accepted = self.n_rejected = 0
        self._record()
        self._ready = True
        return self

    @property
    def rows(self) -> list:
        """The result table's rows so far (:class:`~.recording.ResultRecorder`)."""
        return self.recorder.rows

    @property
    def n_coupled(self) -> int:
        """Gauss-Seidel passes over the three FMUs so far (every trial and predictor included)."""
        return self.link.n_passes if self.link is not None else 0

    @n_coupled.setter
    def n_coupled(self, n):
        self.link.n_passes = int(n)

    # --- one coupled step, snapshots, records (the loops, tests and descent.fmu use them) ----
    def _coupled_step(self, t, H):
        """One coupled step [t, t + H] from the state in ``self.cache`` (updated)."""
        self.link.step(self.cache, t, H, self.theta, self.deployed)

    def _snapshot(self):
        return self.fmus.snapshot(self.cache)

    def _restore(self, snap):
        self.cache = self.fmus.restore(snap)

    def _free(self, snap):
        self.fmus.free(snap)

    def _y(self, t_end):
        return coupled_state(self.cache, t_end)

    def _record(self):
        self.recorder.record(self.t, self.cache, self.theta, self.deployed)

    def _fill_atmosphere(self):
        self.recorder.fill_air(self.cache, self.link, self.t)

    @property
    def control(self):
        """The adaptive :class:`StepControl` in use (None before :meth:`configure`)."""
        return self.stepper.control if self.stepper is not None else None

    # --- running ---------------------------------------------------------------------------------
    def run(self, fixed_step=None, control: StepControl | None = None, rtol=None,
            internal_step="auto") -> CosimResult:
        """Simulate the whole descent; fixed communication step ``fixed_step`` (s) or adaptive
        with ``control`` (or just ``rtol``).

        internal_step: the components' ``dt_internal`` (s).  "auto": in adaptive mode ``h_max``,
        i.e. one RK4 substep per communication step, so that the step-doubling estimate measures
        the components' integration error together with the coupling error and the step control
        governs both; in fixed-step mode the FMUs' default (0.05 s).  None: the FMUs' default.

        Raises :class:`CosimDivergedError` if a fixed-step run diverges (:class:`DivergenceMonitor`),
        :class:`CosimError` if a component fails."""
        t0 = time.perf_counter()
        if fixed_step is not None and not (np.isfinite(fixed_step) and 1e-4 <= fixed_step <= 10.0):
            raise ValueError(f"fixed step must lie in [1e-4, 10] s, got {fixed_step!r}")
        if fixed_step is None and self.scenario.dof == 6:
            raise ValueError("the 6-DOF co-simulation runs at a fixed step (fixed_step=...; coupling6.py)")
        if not self._ready:
            if internal_step == "auto":
                internal_step = None if fixed_step is not None else \
                    (control.h_max if control is not None else StepControl().h_max)
            self.setup(internal_step=internal_step)
        if fixed_step is not None:
            FixedStepping(self).run(float(fixed_step))
        else:
            control = control or StepControl()
            if rtol is not None:
                control = StepControl(**{**control.__dict__, "rtol": rtol})
            self.configure(control)
            while not self.landed:
                self.advance_to(math.inf)
        return self.result(wall_time_s=time.perf_counter() - t0,
                           mode="fixed" if fixed_step is not None else "adaptive",
                           fixed_step=fixed_step)

    def configure(self, control: StepControl | None = None):
        """Adaptive step control for :meth:`advance_to` (default :class:`StepControl`)."""
        self.stepper = StepSizeController(control or StepControl(), self.coupling)
        return self

    def advance_to(self, t_target):
        """Adaptive steps until t == t_target (hit exactly) or touchdown.  Returns self.t."""
        if self.stepper is None:
            self.configure()
        return AdaptiveStepping(self).advance_to(t_target)

    # --- results ---------------------------------------------------------------------------------
    def outputs(self) -> dict:
        """Current values (the master's cache at self.t): h, v, a_v, omega, thrust, ..."""
        c = dict(self.cache)
        c["t"] = self.t
        c["theta"] = self.theta
        c["deployed"] = self.deployed
        c["touched_down"] = self.landed
        if self.touchdown:
            c["touchdown_time"], c["touchdown_speed"] = self.touchdown
        return c

    def result(self, wall_time_s=math.nan, **extra) -> CosimResult:
        self._fill_atmosphere()
        stats = dict(n_steps_accepted=self.n_accepted, n_steps_rejected=self.n_rejected,
                     n_fmu_steps=self.n_coupled, wall_time_s=float(wall_time_s),
                     landed=self.landed, **extra)
        if "max_tilt" in self.cache:   # 6-DOF: body.fmu's attitude summary
            stats.update(max_tilt_deg=math.degrees(self.cache["max_tilt"]),
                         attitude_diverged=self.attitude_diverged is not None)
            if self.attitude_diverged is not None:   # no touchdown figures from outside the model's range
                stats.update(attitude_diverged_time_s=self.attitude_diverged[0], touchdown_time_s=None,
                             touchdown_speed_m_s=None)
        return self.recorder.result(self.design, self.scenario, self.mass_kg, self.m_recovery,
                                    self.flare_t, self.touchdown, stats)


def simulate_cosim(design: Design = Design(), scenario: Scenario = Scenario(), fixed_step=None,
                   rtol=DEFAULT_RTOL, fmu_dir=None, control: StepControl | None = None,
                   input_hook=None, internal_step="auto", coupling="gs") -> CosimResult:
    """One descent through the three FMUs (module docstring); returns a :class:`CosimResult`.

    ``fixed_step`` (s) selects the fixed-step mode, else adaptive with ``rtol`` (or ``control``).
    The wall time in the summary includes loading and instantiating the FMUs.  A fixed-step run
    that diverges raises :class:`CosimDivergedError`.
    """
    t0 = time.perf_counter()
    with CoSimulation(design, scenario, fmu_dir=fmu_dir, input_hook=input_hook,
                      coupling=coupling) as m:
        if control is None and fixed_step is None:
            control = StepControl(rtol=rtol)
        res = m.run(fixed_step=fixed_step, control=control, internal_step=internal_step)
    wall = time.perf_counter() - t0
    res.stats["wall_time_s"] = res.summary["wall_time_s"] = wall
    from ..simulation.flags import warn_flags

    warn_flags(res.summary)   # stalled_descent, rotor_reversed: as simulate_descent and the CLI
    return res
