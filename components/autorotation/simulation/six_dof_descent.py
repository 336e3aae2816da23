"""The whole descent in six degrees of freedom (``Scenario(dof=6)``, issue 27 item 8): the scenario
of :mod:`.descent` (free fall stowed, deployment at t_deploy, autorotation, optional flare,
touchdown at h = 0 located as an event) through :class:`~.six_dof.SixDofModel` (numpy, scipy DOP853).

Phases:

1. **Stowed free fall** (0 .. t_deploy): the stage with its folded rotor as a free rigid body
   (:mod:`.six_dof_stowed`: the deployed model's rigid body and stage aerodynamics with the rotor
   not turning, ``stowed=StowedPhase(...)``: the separation's attitude and rates, default upright
   at rest), or the translation-only model's fall (``DescentModel.rates`` / ``rates_3d``, upright,
   no rates) where that is exact (still air, no horizontal start velocity, upright) or with
   ``StowedPhase("upright")``; the 6-DOF starts at deployment from its state, the rotor at rest.
   A tilt at deployment beyond ``max_tilt_deg`` ends the descent there (``attitude_diverged``).
2. **Spin-up with rigid blades**: at omega -> 0 the flap equation loses its centrifugal stiffness
   (nu^2 Omega^2 -> 0) and the quasi-steady flapping is singular; and while the inflow ratio
   v / (Omega R) is large the blades are stalled, outside the flapping's linear aerodynamics.  The
   blades are held in the hub plane (``flap="rigid"``) until v <= SPIN_UP_INFLOW_RATIO Omega R
   (an event; at 0.2 the inflow angle at the tip is 11 deg, the polar's stall onset), then flap.
3. **Autorotation with flapping** (quasi-steady by default), the flare as an event on the base's
   height (the collective switches to the flare's), touchdown when the base reaches h = 0.

**The attitude's range.** The flap equation is first order in beta and in the hub rates, the
oblique rotor's inflow is the paper curve through Glauert's equivalent speed for small disk
incidence changes, and the stage's normal force is Barrowman's small-angle slope.  The descent is
stopped, with ``attitude_diverged: true`` and the time, height and place, when the tilt (the angle
of the stage's axis from the vertical) reaches ``max_tilt_deg`` (default TILT_LIMIT_DEG = 15 deg:
sin 15 deg differs from its angle by 1.2 %, cos 15 deg from 1 by 3.4 %), or when the rotor stops
(omega <= 0) or the integration fails.  Its touchdown fields are then None: no number from outside
the model's range.

**Gusts and turbulence** (``disturbances=`` of :class:`~.six_dof.SixDofModel`, docs/gusts.md): they
act from deployment on (the stowed fall sees the steady wind only), and
the summary then adds the response fields of :func:`.gust_response.response_fields` and
``disturbances`` (their descriptions).

The table has the translation-only table's columns at the 6-DOF's state (h is the base's height,
v = -v_h the descent speed); a_v and a_ang are the 6-DOF's own (central differences of the dense
output), the rotor columns (thrust, CdR, v_i, ...) are the axial / oblique rotor's at that state
(exact upright), plus tilt_deg, roll_deg, pitch_deg, yaw_deg (Z-Y-X angles, earth x east, y north,
z up) and p, q, r (rad/s).
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
from scipy.integrate import solve_ivp

from ..physics.flapping import HubFlap
from .descent import DescentResult
from .descent import output_times
from .gust_response import response_fields
from .scenario import Design, Scenario
from .six_dof import SixDofModel, with_flap_states
from .six_dof_phases import deployment, finish, tilt_deg
from .six_dof_stowed import StowedPhase

TILT_LIMIT_DEG = 15.0
SPIN_UP_INFLOW_RATIO = 0.2


BACKENDS = ("numpy", "native", "auto")
_WARNED = []


def _warn_numpy(reason):
    """The compiled 6-DOF path is unavailable: say why, once per process, and take the numpy path."""
    if not _WARNED:
        _WARNED.append(True)
        import warnings
        warnings.warn(f"autorotation: compiled 6-DOF path unavailable ({reason}); using the numpy path",
                      RuntimeWarning, stacklevel=3)


class _Phase:
    """One segment's rate function: a model and a flap option, counting evaluations."""

    def __init__(self, model: SixDofModel, flap, progress=None):
        self.model, self.flap, self.progress, self.n = model, flap, progress, 0

    def __call__(self, t, s):
        m = self.model
        env = m.environment(s, t)
        v_i = m.solve_inflow(s, env, flap=self.flap)
        xdot, _, _ = m.core(list(s), v_i, *env, flap=self.flap)
        self.n += 1
        if self.progress is not None:
            self.progress(float(t), float(m.base_height(s)))
        return np.array([float(v) for v in xdot])


def _models(design, scenario, max_tilt_deg, hub, flap, backend, model_kw):
    """The checked options: (validated scenario, the 6-DOF model, the flare's or None, the engine)."""
    if not (np.isfinite(max_tilt_deg) and 0.0 < max_tilt_deg < 90.0):
        raise ValueError(f"max_tilt_deg must lie in (0, 90) deg, got {max_tilt_deg!r}")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    sc = scenario.validate()
    m_auto = SixDofModel(design, sc, hub=hub, flap=flap, **model_kw)   # checks the inflow options it supports
    m_flare = None if sc.flare_height_m is None else SixDofModel(
        replace(design, theta_rad=sc.flare_theta_rad), sc, hub=hub, flap=flap, **model_kw)
    if backend == "native" and m_auto.disturbances:
        raise ValueError("the compiled 6-DOF descent takes no gusts or turbulence yet: use backend='numpy'")
    if backend == "auto" and m_auto.disturbances:
        backend = "numpy"   # gusts and turbulence: the numpy model only (docs/gusts.md)
    return sc, m_auto, m_flare, backend


def six_dof_landing(design: Design, scenario: Scenario, rtol: float, output_dt: float, backend: str,
                    max_tilt_deg: float = TILT_LIMIT_DEG, hub: HubFlap = HubFlap(), flap: str = "quasi-steady",
                    spin_up_inflow_ratio: float = SPIN_UP_INFLOW_RATIO, stowed: StowedPhase = StowedPhase(),
                    **model_kw) -> dict | None:
    """The landing fields of :func:`autorotation.simulation.landing.rotor_landing` by the compiled
    kernel without the table (:func:`.six_dof_compiled.compiled_landing`: the same numbers as
    :func:`simulate_six_dof_descent`'s summary with the same arguments); None where the compiled
    path is not taken (``backend`` "numpy", gusts or turbulence, "auto" without a C compiler): the
    caller runs :func:`simulate_six_dof_descent`."""
    sc, m_auto, _, backend = _models(design, scenario, max_tilt_deg, hub, flap, backend, model_kw)
    if backend == "numpy":
        return None
    from ..native.library import NativeUnavailable
    from .six_dof_compiled import compiled_landing
    try:
        return compiled_landing(design, sc, m_auto, rtol, output_dt, max_tilt_deg, flap, spin_up_inflow_ratio,
                                stowed)
    except NativeUnavailable as e:
        if backend == "native":
            raise
        _warn_numpy(e)
        return None


def simulate_six_dof_descent(design: Design = Design(), scenario: Scenario = Scenario(dof=6),
                             rtol: float = 1e-8, output_dt: float = 0.05,
                             max_tilt_deg: float = TILT_LIMIT_DEG, hub: HubFlap = HubFlap(),
                             flap: str = "quasi-steady", progress=None,
                             spin_up_inflow_ratio: float = SPIN_UP_INFLOW_RATIO, backend: str = "numpy",
                             stowed: StowedPhase = StowedPhase(), **model_kw) -> DescentResult:
    """The descent of the module docstring; ``progress``: optional callable (t, base height) at
    each rate evaluation (the CLI's progress bar); ``spin_up_inflow_ratio``: v / (Omega R) at which the
    blades start to flap (module docstring); ``hub``, ``flap`` and ``model_kw`` (e.g.
    ``stage_cn_alpha``, ``stage_inertia_kg_m2``) go to :class:`~.six_dof.SixDofModel`.  atol = rtol
    (m, m/s, rad, rad/s).  ``backend``: ``"numpy"`` (default: scipy DOP853 on the numpy model),
    ``"native"`` (the compiled kernel, :mod:`.six_dof_compiled`: the same model's casadi-generated C,
    Dormand-Prince 5(4)) or ``"auto"`` (the compiled kernel where it can be built, else numpy with a
    one-line warning of the reason); ``progress`` is called on the numpy path only; ``stowed``: the
    stowed phase's attitude model and separation attitude (:class:`.six_dof_stowed.StowedPhase`,
    default the free stowed body from upright at rest)."""
    wall = time.perf_counter()
    sc, m_auto, m_flare, backend = _models(design, scenario, max_tilt_deg, hub, flap, backend, model_kw)
    if backend != "numpy":
        from ..native.library import NativeUnavailable
        from .six_dof_compiled import compiled_descent
        try:
            return compiled_descent(design, sc, m_auto, rtol, output_dt, max_tilt_deg, flap, spin_up_inflow_ratio,
                                    wall, stowed)
        except NativeUnavailable as e:
            if backend == "native":
                raise
            _warn_numpy(e)
    R = design.radius_m
    # segments: [kind "3" stowed / "6", sol, t0, t1, theta, the 6-DOF's rates, grid start, end row]
    segments, t, landed, n_rhs, axial, s, diverged = deployment(design, sc, m_auto, rtol, stowed=stowed,
                                                                 max_tilt_deg=max_tilt_deg)

    def ground(t, s):
        return float(m_auto.base_height(s))
    ground.terminal, ground.direction = True, -1

    def tilted(t, s):
        return float(tilt_deg(*s[6:10])) - max_tilt_deg
    tilted.terminal, tilted.direction = True, 1

    def stopped(t, s):
        return float(s[13]) + 1e-9
    stopped.terminal, stopped.direction = True, -1

    def spun_up(t, s):
        return spin_up_inflow_ratio * float(s[13]) * R + float(s[5])   # v_h = -v
    spun_up.terminal, spun_up.direction = True, 1

    def flare(t, s):
        return float(m_auto.base_height(s)) - sc.flare_height_m
    flare.terminal, flare.direction = True, -1

    model, cur_flap, theta = m_auto, "rigid", design.theta_rad
    flare_t, reason, spin_t = None, None, None
    if spun_up(t, s) >= 0.0:
        cur_flap, spin_t = flap, t
        s = with_flap_states(model, s)
    t_end = t + 1e5
    while not landed and diverged is None:
        events = [ground, tilted, stopped]
        if cur_flap == "rigid":
            events.append(spun_up)
        flare_pending = m_flare is not None and flare_t is None and flare(t, s) > 0.0
        if flare_pending:
            events.append(flare)
        rhs = _Phase(model, None if cur_flap == "dynamic" else cur_flap, progress)
        with np.errstate(all="ignore"):
            try:
                sol = solve_ivp(rhs, (t, t_end), s, method="DOP853", rtol=rtol, atol=rtol,
                                events=events, dense_output=True)
            except (FloatingPointError, IndexError, ValueError) as e:   # a non-finite state in the polar
                sol, reason = None, f"integration failed ({type(e).__name__}: {str(e)[:80]})"
        n_rhs += rhs.n
        if sol is None or sol.status == -1 or not np.all(np.isfinite(sol.y[:, -1])):
            reason = reason or f"integration failed ({getattr(sol, 'message', '')})"
            diverged = reason
            if sol is None:
                break
        if sol.status == 0:
            raise RuntimeError("the 6-DOF descent did not reach the ground within 1e5 s")
        grid0 = segments[-1][6] if segments and not segments[-1][7] else t   # one grid across the spin-up
        segments.append(["6", sol, t, float(sol.t[-1]), theta, rhs, grid0, True])
        t, s = float(sol.t[-1]), sol.y[:, -1]
        hit = [len(e) > 0 for e in sol.t_events]
        if hit[0]:
            landed = True
        elif hit[1]:
            diverged = f"tilt reached {max_tilt_deg:g} deg"
        elif hit[2]:
            diverged = "rotor stopped (omega = 0)"
        elif cur_flap == "rigid" and hit[3]:
            cur_flap, spin_t = flap, t
            s = with_flap_states(model, s[:14])
            segments[-1][7] = False   # no table row at the spin-up's end: the grid runs on
        elif flare_pending and hit[-1]:
            flare_t, model, theta = t, m_flare, sc.flare_theta_rad
    segments[-1][7] = True   # the last segment's end is a row (a failure right after the spin-up)
    res = finish(design, sc, segments, axial, m_auto, output_dt, landed, flare_t, s, diverged, max_tilt_deg,
                  dict(flap=flap, n_rhs_evaluations=int(n_rhs), spin_up_end_time_s=spin_t,
                       integrator="numpy 6-DOF model (simulation/six_dof.py), scipy DOP853"), wall)
    if m_auto.disturbances:   # the gust / turbulence response (simulation/gust_response.py)
        res.summary.update(response_fields(_flapping_rows(segments, output_dt), m_auto))
        res.summary["disturbances"] = [d.describe() for d in m_auto.disturbances]
    return res


def _flapping_rows(segments, output_dt):
    """(model, flap option, t, state) on the output grid of every 6-DOF segment (rigid blades
    included: their flap angles are 0), each segment's ends exact."""
    for kind, sol, t0, t1, th, rhs, grid0, end_row in segments:
        if kind != "6":
            continue
        ts = np.unique(np.concatenate([output_times(t0, t1, output_dt), [t1]]))
        for t in ts:
            yield rhs.model, rhs.flap, float(t), sol.sol(t)
