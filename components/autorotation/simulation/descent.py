"""The descent scenario and its fast in-process simulation (paper sections 2.2 and 3.1).

Scenario: free fall from apogee h0 (default 3000 m, at rest) for t_deploy = 3.09 s with the rotor
stowed; instant deployment with omega = 0; autorotative descent; optionally a collective flare
(theta switches to theta_flare once h < h_flare, paper section 3.4.1); touchdown at h = 0.

State y = (h m, v m/s, omega rad/s) with
    dh/dt = -v,   dv/dt = -a_v = g - (T + D_stage)/m,   d omega/dt = Q / I_rotor   (eqs. 16, 19)
(T = Q = 0 and omega frozen before deployment).  In a horizontal wind (``Scenario.wind``, a
:class:`~autorotation.physics.wind.WindProfile`, or a horizontal start velocity) the state grows by
the translation east and north, (x, y, v_x, v_y):
    dx/dt = v_x,  dy/dt = v_y,  (dv_x/dt, dv_y/dt) = (D_h + H) / m     (physics.body.horizontal_acceleration)
with D_h the stage's cross-flow drag in the relative wind and H the rotor's in-plane force
(:meth:`DescentModel.in_plane_force`, the one call site of the rotor in oblique flow: 0 for the axial
rotor).  The rotor disk is held horizontal (the stage hangs below the hub; attitude dynamics are out
of scope), so the vertical equations keep their form and the axial airflow through the disk stays
V_c = v.  x = y = 0 is the start point's ground track.  In still air (wind None or calm, no
horizontal start velocity) the horizontal states are not integrated at all: every result is the
axial model's, bit for bit.  :func:`simulate_descent` integrates it, by
default, with the compiled fast path (:mod:`autorotation.native.descent`: scipy's Dormand-Prince
5(4) in C, switched to the Rosenbrock-W method ROS34PW2 where the spin dynamics make the problem
stiff, over the rates generated from the same physics core, events and output table in C), or
with scipy ``solve_ivp`` (``backend="numpy"``, the reference: LSODA, tolerance a parameter), one
segment per phase, with events for the flare height and touchdown located by the solver's root
finder, so the discontinuities of the scenario are hit exactly.  :func:`simulate_batch` runs many designs at once
through the very same rate function (module docstring of that function).  :func:`simulate_fixed_step`
steps the same rates with the thesis' explicit scheme (eqs. 17-18, 20) at a fixed dt, for
comparison.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..physics.rotor import RotorGeometry, check_theta
from ..physics.structure import summary_fields
from .batch_ode import integrate_independent
from .equilibrium import equilibrium_fields
from .flags import cdr_rows, flag_fields, quiet, warn_flags
from .model import DescentModel
from .scenario import G0, Design, Scenario

__all__ = ["G0", "Design", "Scenario", "DescentModel", "DescentResult", "simulate_descent", "simulate_batch",
           "simulate_fixed_step", "summarise", "landing_fields", "batch_landing_fields", "output_times"]


@dataclass
class DescentResult:
    """Time series (``table``: dict of equal-length arrays, SI units) and ``summary`` of a descent."""

    table: dict
    summary: dict
    design: Design
    scenario: Scenario

    def to_csv(self, path):
        cols = list(self.table)
        data = np.column_stack([self.table[c] for c in cols])
        np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")

    def plot(self, path=None):
        """The paper's four panels (figs. 13-16): v, a_v, omega, a_ang against t."""
        from .plotting import plot_descent

        return plot_descent(self, path)


def _peaks(t, y, min_prominence):
    from scipy.signal import find_peaks

    # pad with -inf so that a maximum right at deployment (instant deployment) counts as a peak
    idx, _ = find_peaks(np.concatenate([[-np.inf], y, [-np.inf]]), prominence=min_prominence)
    return [(float(t[i - 1]), float(y[i - 1])) for i in idx]


def summarise(table: dict, mass_kg: float, t_deploy: float, flare_t: float | None) -> dict:
    """Summary figures of a descent table (the fields of ``--json``), equilibrium ones included."""
    t, dep = table["t"], table["deployed"] > 0
    i_dep = int(np.argmax(dep)) if dep.any() else len(t) - 1
    # CdR before the flare only (the row at the flare instant already has theta_flare, and below
    # 2 v_h, the vortex ring state, U_P -> 0 makes eq. 21 meaningless), once the rotor autorotates
    # (flags.cdr_rows: U_P > 0, |lambda_axial| <= 1; not the spike of a rotor deployed at rest)
    rows = cdr_rows(table, flare_t)
    cdr = table["CdR"][rows]
    av, aang = table["a_v"], table["a_ang"]
    out = dict(
        deploy_time_s=float(t[i_dep]),
        deploy_height_m=float(table["h"][i_dep]),
        deploy_speed_m_s=float(table["v"][i_dep]),
        touchdown_time_s=float(t[-1]),
        touchdown_speed_m_s=float(table["v"][-1]),
        max_decel_m_s2=float(np.max(av)),
        max_g=float(np.max(av) / G0),
        omega_touchdown_rad_s=float(table["omega"][-1]),
        max_a_ang_rad_s2=float(np.max(aang)),
        cdr_max=float(np.max(cdr)) if cdr.size else None,   # None: the rotor never autorotated
        cdr_final=float(cdr[-1]) if cdr.size else None,
        total_mass_kg=float(mass_kg),
        flare_start_time_s=None if flare_t is None else float(flare_t),
        a_v_peaks=_peaks(t[dep], av[dep], 0.5),
        a_ang_peaks=_peaks(t[dep], aang[dep], 0.5),
        **landing_fields(table),
        **flag_fields(table, flare_t),   # stalled_descent, rotor_reversed (simulation/flags.py)
    )
    return {**out, **equilibrium_fields(table, flare_t, out["a_v_peaks"])}  # simulation/equilibrium.py


def landing_fields(table: dict) -> dict:
    """The landing point (m east / north of the start's ground track), its distance (the drift, m)
    and the horizontal ground speed at touchdown (m/s); 0 in still air (no horizontal columns)."""
    if "x" not in table:
        return dict(landing_x_m=0.0, landing_y_m=0.0, drift_m=0.0, touchdown_horizontal_speed_m_s=0.0)
    x, y = float(table["x"][-1]), float(table["y"][-1])
    return dict(landing_x_m=x, landing_y_m=y, drift_m=math.hypot(x, y),
                touchdown_horizontal_speed_m_s=math.hypot(float(table["v_x"][-1]), float(table["v_y"][-1])))


def _check_tolerance(rtol):
    if not (np.isfinite(rtol) and 1e-12 <= rtol <= 1e-1):
        raise ValueError(f"rtol must lie in [1e-12, 0.1], got {rtol!r}")


BACKENDS = ("auto", "native", "numpy")


def _use_native(backend, nb, n_sections, numpy_only_reason=None) -> bool:
    """Whether to take the compiled path: ``backend`` "numpy" never, "auto" (default) and "native"
    when it is available here (a warning once otherwise, :func:`autorotation.native.descent.available`),
    the design within the C kernel's bounds and nothing asks for the numpy path
    (``numpy_only_reason``: a Python ``theta_schedule`` or an explicit scipy ``method``)."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "numpy":
        return False
    from ..physics import inflow as _inflow

    # an in-process patch of the numpy inflow curve (studies.analyses.thesis_vrs_bug) is not in the
    # compiled kernel, which is generated from the unpatched core
    numpy_only_reason = getattr(_inflow.induced_velocity, "numpy_only", None) or numpy_only_reason
    if numpy_only_reason is not None:
        if backend == "native":
            raise ValueError(f"backend='native' cannot take {numpy_only_reason}; use backend='numpy'")
        return False
    from ..native import descent as native

    return native.supports(nb, n_sections) and native.available()


def simulate_descent(design: Design = Design(), scenario: Scenario = Scenario(), rtol: float = 1e-5,
                     method: str | None = None, output_dt: float = 0.05,
                     theta_schedule=None, backend: str = "auto") -> DescentResult:
    """Simulate one descent (module docstring) and return its table and summary.

    backend: ``"auto"`` (default) runs the compiled fast path (:mod:`autorotation.native.descent`:
    Dormand-Prince 5(4) in C, ROS34PW2 where stiff, over the generated rates, the same events and
    output table) when it is
    available and neither ``method`` nor ``theta_schedule`` is given, else the numpy reference
    (``"numpy"``: always; ``"native"``: the compiled path or an error).

    rtol: relative tolerance (atol = rtol in m, m/s, rad/s) of the compiled integrator or of
    ``solve_ivp``.  method: the ``solve_ivp`` integrator of the numpy path, LSODA by default because
    the coupled (v, omega) dynamics are mildly stiff over the ~200 s descent (time constants
    ~0.5 s): explicit RK45 needs 2x more rate evaluations there (build_tools/benchmark_descent.py);
    giving a method selects the numpy path.  output_dt: spacing of the output table in s (the
    solver's dense output is sampled there; events are included exactly).  theta_schedule: optional
    callable theta(t, h) in rad overriding the collective pitch after deployment (used to replay an
    optimal flare; numpy path only, a Python callable); it must be smooth between events.

    The summary (:func:`summarise`) carries ``stalled_descent`` and ``rotor_reversed`` with their
    reasons (:mod:`autorotation.simulation.flags`); either set also warns, as the CLI does, with a
    :class:`~autorotation.simulation.flags.DescentWarning` (``StalledDescentWarning``,
    ``RotorReversedWarning``).
    """
    _check_tolerance(rtol)
    if not (np.isfinite(output_dt) and output_dt > 0):
        raise ValueError(f"output_dt must be > 0 s, got {output_dt!r}")
    if scenario.dof == 6:   # not imported here: six_dof_descent builds on this module
        raise ValueError("a Scenario with dof=6 runs through simulate_six_dof_descent "
                         "(autorotation.simulation.six_dof_descent; numpy / DOP853)")
    geom = design.geometry()
    reason = ("a theta_schedule" if theta_schedule is not None else
              f"method={method!r}" if method is not None else None)
    if _use_native(backend, design.nb, design.n_sections, reason):
        sc = scenario.validate()
        sc.recovery_mass_kg(design.nb, design.radius_m, design.chord_m, design.root_cutout_m)  # finite (ValueError)
        res = _simulate_descent_native(design, sc, rtol, output_dt)
    else:
        res = _simulate_descent_numpy(design, scenario, rtol, method, output_dt, theta_schedule, geom)
    warn_flags(res.summary)   # stalled_descent, rotor_reversed: as the CLI warns (simulation/flags.py)
    return res


def _simulate_descent_numpy(design, scenario, rtol, method, output_dt, theta_schedule, geom) -> DescentResult:
    """simulate_descent's numpy reference path (its docstring): solve_ivp segment by segment."""
    method = "LSODA" if method is None else method
    model = DescentModel(geom, scenario)
    sc = model.scenario
    atol = rtol

    dynamic = model.dynamic_inflow
    horizontal = model.horizontal
    k = 3  # the horizontal states (x, y, v_x, v_y) follow (h, v, omega)

    def rhs_factory(theta, deployed):
        pitch = (lambda t, y: theta_schedule(t, y[0])) if theta_schedule is not None and deployed \
            else (lambda t, y: theta)
        if horizontal:   # y = (h, v, omega, x, y, v_x, v_y)
            return lambda t, y: model.rates_3d(y[0], y[1], y[2], y[5], y[6], pitch(t, y), deployed)
        if dynamic:   # y = (h, v, omega, v_i)
            return lambda t, y: model.dynamic_rates(y[0], y[1], y[2], y[3], pitch(t, y), deployed)
        return lambda t, y: model.rates(y[0], y[1], y[2], pitch(t, y), deployed)

    def touchdown(t, y):
        return y[0]
    touchdown.terminal, touchdown.direction = True, -1

    segments = []  # (sol, t0, t1, theta, deployed)
    y = np.array([sc.h0_m, sc.v0_m_s, 0.0] + ([0.0] if dynamic else [])
                 + ([0.0, 0.0, sc.vx0_m_s, sc.vy0_m_s] if horizontal else []))  # no dynamic inflow with them
    t = 0.0
    landed = False
    flare_t = None
    # phase 1: free fall
    if sc.t_deploy_s > 0:
        sol = solve_ivp(rhs_factory(design.theta_rad, False), (0.0, sc.t_deploy_s), y, method=method,
                        rtol=rtol, atol=atol, events=[touchdown], dense_output=True)
        segments.append((sol, 0.0, sol.t[-1], design.theta_rad, False))
        landed = sol.status == 1
        t, y = sol.t[-1], sol.y[:, -1]
    # phase 2 (and 3): deployed, optional flare
    theta = design.theta_rad
    t_end = t + 1e5
    while not landed:
        events = [touchdown]
        flare_pending = sc.flare_height_m is not None and flare_t is None and y[0] > sc.flare_height_m
        if flare_pending:
            def flare(t, y):
                return y[0] - sc.flare_height_m
            flare.terminal, flare.direction = True, -1
            events.append(flare)
        sol = solve_ivp(rhs_factory(theta, True), (t, t_end), y, method=method, rtol=rtol,
                        atol=atol, events=events, dense_output=True)
        if sol.status == -1:
            raise RuntimeError(f"descent integration failed at t = {sol.t[-1]:.3f} s: {sol.message}")
        if sol.status == 0:
            raise RuntimeError("descent did not reach the ground within 1e5 s")
        segments.append((sol, t, sol.t[-1], theta, True))
        t, y = sol.t[-1], sol.y[:, -1]
        if len(sol.t_events[0]):
            landed = True
        elif flare_pending and len(sol.t_events[1]):
            flare_t = t
            theta = sc.flare_theta_rad  # (a theta_schedule, if given, keeps control)

    # output table: dense output sampled on a uniform grid, plus every segment's end points
    cols = {key: [] for key in ("t", "h", "v", "omega", "theta", "deployed", "v_i", "hz")}
    for sol, t0, t1, th, dep in segments:
        ts = output_times(t0, t1, output_dt)
        ys = sol.sol(ts)
        ys[:, 0], ys[:, -1] = sol.y[:, 0], sol.y[:, -1]
        if theta_schedule is not None and dep:
            ths = np.array([theta_schedule(tt, hh) for tt, hh in zip(ts, ys[0])])
        else:
            ths = np.full_like(ts, th)
        for key, arr in (("t", ts), ("h", ys[0]), ("v", ys[1]), ("omega", ys[2]), ("theta", ths),
                       ("deployed", np.full_like(ts, float(dep))),
                       ("v_i", ys[3] if dynamic else np.zeros_like(ts)),
                       ("hz", ys[k:k + 4] if horizontal else np.zeros((4, ts.size)))):
            cols[key].append(arr)
    c = {key: np.concatenate(v, axis=-1) for key, v in cols.items()}
    c["h"][-1] = 0.0 if landed else c["h"][-1]
    table = model.outputs(c["t"], c["h"], c["v"], c["omega"], c["theta"], c["deployed"] > 0,
                          v_i=c["v_i"] if dynamic else None, horizontal=tuple(c["hz"]) if horizontal else None)
    table["theta"] = c["theta"]
    if horizontal:
        model.oblique_columns(table)
    summary = summarise(table, float(model.mass_kg), sc.t_deploy_s, flare_t)
    summary["n_rhs_evaluations"] = int(sum(s[0].nfev for s in segments))
    summary["integrator"] = f"numpy model, scipy {method}"
    summary["inertia_kg_m2"] = float(model.rotor.inertia)
    summary.update(summary_fields(sc.mass_model, sc.structure, design, model.masses["blade_mass_kg"],
                                  model.mass_kg, np.max(table["omega"]), summary["max_decel_m_s2"]))
    return DescentResult(table=table, summary=summary, design=design, scenario=sc)


def output_times(t0: float, t1: float, output_dt: float) -> np.ndarray:
    """The table's times in a segment [t0, t1] (s): t0 + i output_dt for i = 0, 1, 2, ... while below
    t1 (i = 0 always), then t1.  A uniform grid from the segment's start, so every row but the last is
    known once the integration has passed it (the compiled path evaluates the rows alongside the
    integration, ar_table.c; it builds the same times, operation for operation)."""
    m = max(int(math.ceil((t1 - t0) / output_dt)), 1)  # the last index below t1: m or a neighbour
    while m >= 1 and not (t0 + m * output_dt < t1):
        m -= 1
    while t0 + (m + 1) * output_dt < t1:
        m += 1
    return np.append(t0 + np.arange(m + 1, dtype=float) * output_dt, t1)


def _no_dynamic_inflow(scenario, where):
    if scenario.dof == 6:   # (and no 6-DOF: translation only here)
        raise ValueError(f"{where} is translation-only (dof=3); a dof=6 scenario runs through "
                         "simulate_six_dof_descent (autorotation.simulation.six_dof_descent)")
    if scenario.dynamic_inflow:
        raise ValueError(f"{where} has no dynamic inflow (a quasi-steady v_i only); use "
                         f"simulate_descent for a scenario with dynamic_inflow=True")


def _simulate_descent_native(design: Design, sc: Scenario, rtol: float, output_dt: float,
                             native_method: str | None = None) -> DescentResult:
    """simulate_descent through the compiled path: the table comes from C, the summary from
    :func:`summarise` (the same function as the numpy path); native_method: the C integrator
    (:data:`autorotation.native.descent.METHODS`, default ``"auto"``)."""
    from ..native import descent as native

    r = native.run(design, sc, rtol, output_dt, native_method)
    summary = summarise(r["table"], r["mass"], sc.t_deploy_s, r["flare_time"])
    summary["n_rhs_evaluations"] = int(r["n_rhs"])
    summary["integrator"] = "compiled C kernel, Dormand-Prince 5(4) / ROS34PW2"
    summary["inertia_kg_m2"] = float(r["inertia"])
    summary.update(summary_fields(sc.mass_model, sc.structure, design, r["blade_mass"], r["mass"],
                                  np.max(r["table"]["omega"]), summary["max_decel_m_s2"]))
    return DescentResult(table=r["table"], summary=summary, design=design, scenario=sc)


def simulate_fixed_step(design: Design = Design(), scenario: Scenario = Scenario(),
                        dt: float = 0.01) -> dict:
    """The same physics stepped as the thesis did: explicit update of eqs. 17-18 and 20 at fixed dt.

    v <- v - a_v dt,  h <- h - v dt + a_v dt^2 / 2,  omega <- omega + (Q/I) dt, with the rates of
    :meth:`DescentModel.rates` (without the thesis' one-step height lag).  The touchdown is
    interpolated linearly inside the last step.  Returns the summary fields it can give: the
    touchdown time and speed, the step count, and the a_v and a_ang peaks of the deployed steps
    (``a_v_peaks`` / ``a_ang_peaks``: (t, value) pairs, the same peak finder and prominence as
    :func:`summarise`), which is what the time step changes (the terminal speed does not depend on it).
    """
    if not (np.isfinite(dt) and 0 < dt <= 1.0):
        raise ValueError(f"dt must lie in (0, 1] s, got {dt!r}")
    model = DescentModel(design.geometry(), scenario)
    sc = model.scenario
    _no_dynamic_inflow(sc, "simulate_fixed_step")
    h, v, w, t = sc.h0_m, sc.v0_m_s, 0.0, 0.0
    theta = design.theta_rad
    n_deploy = int(round(sc.t_deploy_s / dt))
    k = 0
    rec = ([], [], [])  # t, a_v, a_ang of the deployed steps (at each step's start)

    def result(t_td, v_td, n):
        tt, av, aa = (np.asarray(x, dtype=float) for x in rec)
        return dict(touchdown_time_s=t_td, touchdown_speed_m_s=v_td, n_steps=n,
                    a_v_peaks=_peaks(tt, av, 0.5), a_ang_peaks=_peaks(tt, aa, 0.5))

    while h > 0.0:
        deployed = k >= n_deploy
        if deployed and sc.flare_height_m is not None and h < sc.flare_height_m:
            theta = sc.flare_theta_rad
        _, dv, dw = model.rates(h, v, w, theta, deployed)
        a_v = -float(dv)
        if deployed:
            rec[0].append(t), rec[1].append(a_v), rec[2].append(float(dw))
        h_new = h - v * dt + 0.5 * a_v * dt * dt
        v_new = v - a_v * dt
        if h_new <= 0.0:
            frac = h / (h - h_new)
            return result(t + frac * dt, v + frac * (v_new - v), k + 1)
        h, v, w, t, k = h_new, v_new, w + float(dw) * dt, t + dt, k + 1
        if t > 1e5:
            raise RuntimeError("fixed-step descent did not reach the ground within 1e5 s")
    return result(t, v, k)


def simulate_batch(nb, radius_m, chord_m, theta_rad, scenario: Scenario = Scenario(),
                   rtol: float = 1e-5, root_cutout_m: float = 0.1, n_sections: int = 20,
                   backend: str = "auto", threads: int | None = None) -> dict:
    """Simulate N designs at once (arrays of shape (N,) for nb, R, c, theta) through the same rates.

    backend ``"auto"`` (default) / ``"native"``: every design is one compiled descent
    (:func:`autorotation.native.descent.batch`: the same integrator, events and summary as the
    compiled :func:`simulate_descent`, in time, without the table), spread over ``threads`` worker
    threads (default $AUTOROTATION_THREADS or min(2, CPUs)); max_decel is the maximum of a_v over the
    starts of the accepted steps, as below; no design needs a fallback.  ``"numpy"``: the reference
    below.

    Free fall: one ``solve_ivp`` in time over the 2N stacked states up to t_deploy.  Deployed
    flight: the height is the independent variable, so that every design ends its segment at the
    same value with no per-design event: with sigma in [0, 1] mapping
    h = h_end + (1 - sigma)(h_start - h_end) over each segment (deploy -> flare height -> ground),
    the states (t, v, omega) obey
        dt/dsigma = (h_start - h_end)/v,  dv/dsigma = (dv/dt)(dt/dsigma),  d omega/dsigma = ...,
    valid while the stage descends (v > 0, always true in autorotation; a design whose v drops
    below 0.2 m/s is re-run by :func:`simulate_descent` and marked in ``fallback``).  Each design
    keeps its own adaptive Dormand-Prince step (:mod:`autorotation.simulation.batch_ode`), all designs share
    each vectorised rate evaluation.  max_decel is the maximum over the accepted steps (they
    cluster at the peaks; within ~1 % of the fast path's sampled maximum).

    Returns a dict of (N,) arrays: touchdown_speed_m_s, touchdown_time_s, deploy_height_m,
    deploy_speed_m_s, omega_touchdown_rad_s, max_decel_m_s2, total_mass_kg, fallback (bool).
    """
    _check_tolerance(rtol)
    arrs = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float))
                                 for a in (nb, radius_m, chord_m, theta_rad)))
    nb_a, R, c, th = (np.array(a) for a in arrs)
    check_theta(th, "theta")
    geom = RotorGeometry.create(nb_a, R, c, np.full_like(R, root_cutout_m), n_sections)
    _no_dynamic_inflow(scenario, "simulate_batch")
    if _use_native(backend, nb_a, n_sections):
        return _simulate_batch_native(nb_a, R, c, th, scenario.validate(), rtol, root_cutout_m, n_sections,
                                      threads)
    if scenario.horizontal:
        raise ValueError("simulate_batch's numpy path has no horizontal motion (wind); use the compiled "
                         "path or simulate_descent")
    model = DescentModel(geom, scenario)
    sc = model.scenario
    n = R.shape[0]

    # free fall, all designs together
    y0 = np.concatenate([np.full(n, sc.h0_m), np.full(n, sc.v0_m_s)])
    if sc.t_deploy_s > 0:
        def ff(t, y):
            dh, dv, _ = model.rates(y[:n], y[n:], 0.0, 0.0, False)
            return np.concatenate([dh, dv])
        sol = solve_ivp(ff, (0.0, sc.t_deploy_s), y0, rtol=rtol, atol=rtol)
        y0 = sol.y[:, -1]
    h_dep, v_dep = y0[:n].copy(), y0[n:].copy()
    if np.any(h_dep <= 0) or (sc.flare_height_m is not None and np.any(h_dep <= sc.flare_height_m)):
        raise ValueError("simulate_batch needs every design to deploy above the ground and the flare "
                         "height; use simulate_descent for such a scenario")

    bounds = [(h_dep, np.zeros(n) if sc.flare_height_m is None else np.full(n, sc.flare_height_m), th)]
    if sc.flare_height_m is not None:
        bounds.append((np.full(n, sc.flare_height_m), np.zeros(n), np.full(n, sc.flare_theta_rad)))
    z = np.column_stack([np.full(n, sc.t_deploy_s), v_dep, np.zeros(n)])
    min_v = np.full(n, np.inf)
    max_av = np.full(n, -np.inf)
    for h_start, h_end, theta in bounds:
        def make_fun(idx, h_start=h_start, h_end=h_end, theta=theta):
            sub = DescentModel(geom.subset(idx), sc) if len(idx) < n else model
            span, h_e, th_i = (h_start - h_end)[idx], h_end[idx], theta[idx]

            def fun(sigma, z):  # sigma = 1 - s runs 0 -> 1 from h_start down to h_end
                v, w = z[:, 1], z[:, 2]
                _, dv, dw = sub.rates(h_e + (1.0 - sigma) * span, v, w, th_i, True)
                dt_ds = span / np.maximum(v, 0.2)
                return np.column_stack([dt_ds, dv * dt_ds, dw * dt_ds])
            return fun

        def track(idx, sigma, z, f):
            np.minimum.at(min_v, idx, z[:, 1])
            np.maximum.at(max_av, idx, -f[:, 1] / f[:, 0])  # a_v = -dv/dt = -(dv/ds)/(dt/ds)

        z = integrate_independent(make_fun(np.arange(n)), make_fun, z, rtol=rtol, atol=rtol,
                                  on_accept=track)
    z = z.T.ravel()
    out = dict(
        touchdown_time_s=z[:n].copy(), touchdown_speed_m_s=z[n:2 * n].copy(),
        omega_touchdown_rad_s=z[2 * n:].copy(), deploy_height_m=h_dep, deploy_speed_m_s=v_dep,
        max_decel_m_s2=max_av, total_mass_kg=np.broadcast_to(model.mass_kg, (n,)).copy(),
        fallback=min_v < 0.2,
    )
    for i in np.flatnonzero(out["fallback"]):
        d = Design(nb=int(nb_a[i]), radius_m=float(R[i]), chord_m=float(c[i]), theta_rad=float(th[i]),
                   root_cutout_m=root_cutout_m, n_sections=n_sections)
        with quiet():
            s = simulate_descent(d, sc, rtol=rtol, backend="numpy").summary
        for k in ("touchdown_time_s", "touchdown_speed_m_s", "omega_touchdown_rad_s", "max_decel_m_s2"):
            out[k][i] = s[k]
    return out


def batch_landing_fields(r: dict) -> dict:
    """landing_x_m, landing_y_m, drift_m and touchdown_horizontal_speed_m_s (arrays) of a compiled
    batch's summary columns (:data:`autorotation.native.descent.BATCH_COLUMNS`)."""
    return dict(landing_x_m=r["landing_x_m"], landing_y_m=r["landing_y_m"],
                drift_m=np.hypot(r["landing_x_m"], r["landing_y_m"]),
                touchdown_horizontal_speed_m_s=np.hypot(r["touchdown_vx_m_s"], r["touchdown_vy_m_s"]))


def _simulate_batch_native(nb, R, c, th, sc, rtol, root_cutout_m, n_sections, threads) -> dict:
    from ..native import descent as native

    r = native.batch(nb, R, c, th, sc, rtol, root_cutout_m, n_sections, threads)
    bad = np.flatnonzero(r["status"] != 0)
    if bad.size:
        raise RuntimeError(f"descent integration failed for {bad.size} design(s), e.g. index {bad[0]}")
    keys = ("touchdown_time_s", "touchdown_speed_m_s", "omega_touchdown_rad_s", "deploy_height_m",
            "deploy_speed_m_s", "max_decel_m_s2", "total_mass_kg")
    out = {k: r[k] for k in keys}
    if sc.horizontal:
        out.update(batch_landing_fields(r))
    out["fallback"] = np.zeros(R.shape[0], dtype=bool)
    return out
