"""Where a rotor lands: one function for one descent's landing, whatever the model (issue 27, item 7).

:func:`rotor_landing` is the one place the footprints (:mod:`.footprint`, per sample), the recovery
trade (:func:`autorotation.studies.trade.rotor_drift`) and the wind study (studies/wind_drift.ipynb)
get the rotor's landing from, so that they give the same drift for the same design and scenario.
The engine follows ``Scenario.dof``, as the translation-only path's follows ``backend``:

* ``dof=3``: :func:`~.descent.simulate_descent` (the translation-only model, the disk held
  horizontal; compiled or numpy by ``backend``);
* ``dof=6``: :func:`~.six_dof_descent.simulate_six_dof_descent` (the rigid stage with its flapping
  rotor after deployment): ``backend`` "native" the compiled 6-DOF (:mod:`.six_dof_compiled`),
  "numpy" scipy DOP853 on the numpy model, "auto" the compiled one where a C compiler is
  (:data:`SIX_DOF_ENGINES`).

The landing fields (SI): landing_x_m, landing_y_m (m east, north of the start's ground track),
drift_m, touchdown_time_s, touchdown_speed_m_s (vertical, > 0 down), touchdown_horizontal_speed_m_s
(the ground speed's horizontal part at touchdown), attitude_diverged (always False for dof 3) and,
for a 6-DOF descent that left the model's attitude range (tilt > 15 deg, rotor stopped, failed
integration), where it did: diverged_time_s, diverged_height_m, diverged_x_m, diverged_y_m,
diverged_horizontal_speed_m_s (the landing fields are then NaN: no landing point from outside the
model's range), and max_tilt_deg (0 for dof 3).

:func:`handover_landing` (build_tools/six_dof_drift.py, studies/stability.ipynb): the same stage
landed twice from one hand-over state of the translation-only descent, by the translation-only
model (its own continuation) and by the 6-DOF model (:func:`~.six_dof.simulate_six_dof`, upright,
no body rates, the hand-over's position, velocity and rotor speed): the drift and horizontal
touchdown speed six degrees of freedom against the disk held horizontal (docs/wind.md).
"""
from __future__ import annotations

import math

from .descent import Design, Scenario, simulate_descent

LANDING_KEYS = ("landing_x_m", "landing_y_m", "drift_m", "touchdown_time_s", "touchdown_speed_m_s",
                "touchdown_horizontal_speed_m_s")
DIVERGED_KEYS = ("diverged_time_s", "diverged_height_m", "diverged_x_m", "diverged_y_m",
                 "diverged_horizontal_speed_m_s")
SIX_DOF_ENGINES = ("auto", "numpy", "native")   # simulate_six_dof_descent's backends


def _six_dof_engine(backend: str) -> str:
    if backend not in SIX_DOF_ENGINES:
        raise ValueError(f"backend {backend!r} has no 6-DOF descent here (available: "
                         f"{', '.join(SIX_DOF_ENGINES)}); use backend='numpy' or 'auto'")
    return backend


def rotor_landing(design: Design = Design(), scenario: Scenario = Scenario(), rtol: float = 1e-5,
                  backend: str = "auto", output_dt: float = 1.0, **six_dof_kw) -> dict:
    """The landing fields (module docstring) of ``design`` in ``scenario``, by the engine of
    ``scenario.dof``; ``six_dof_kw`` (hub, flap, max_tilt_deg, stage_cn_alpha, ...) go to
    :func:`~.six_dof_descent.simulate_six_dof_descent` (refused for dof 3)."""
    sc = scenario.validate()
    if sc.dof == 3:
        if six_dof_kw:
            raise ValueError(f"{', '.join(sorted(six_dof_kw))}: options of the 6-DOF descent, but the "
                             "scenario has dof=3")
        s = simulate_descent(design, sc, rtol=rtol, output_dt=output_dt, backend=backend).summary
        out = {k: float(s[k]) for k in LANDING_KEYS}
        out.update(attitude_diverged=False, max_tilt_deg=0.0, **{k: math.nan for k in DIVERGED_KEYS})
        return out
    from .six_dof_descent import simulate_six_dof_descent, six_dof_landing   # they build on .descent

    fast = six_dof_landing(design, sc, rtol=rtol, output_dt=output_dt, backend=_six_dof_engine(backend),
                           **six_dof_kw)
    if fast is not None:   # the compiled kernel, no table: the same fields
        return fast
    s = simulate_six_dof_descent(design, sc, rtol=rtol, output_dt=output_dt, backend=_six_dof_engine(backend),
                                 **six_dof_kw).summary
    diverged = bool(s["attitude_diverged"])
    nan_or = lambda v: math.nan if v is None else float(v)
    out = {k: nan_or(s[k]) for k in LANDING_KEYS}
    out.update(attitude_diverged=diverged, max_tilt_deg=float(s["max_tilt_deg"]))
    out.update({k: nan_or(s.get(f"attitude_{k}")) if diverged else math.nan for k in DIVERGED_KEYS})
    return out


def handover_landing(design: Design, scenario: Scenario, t_handover_s: float, model, rtol: float = 1e-5) -> dict:
    """Both landings of :func:`handover_landing` (module docstring) from the translation-only
    descent of ``design`` in ``scenario`` (dof 3, rtol 1e-7, 0.05 s rows) at ``t_handover_s``:
    ``model`` the :class:`~.six_dof.SixDofModel` that continues (its collective the scenario's after
    a flare event, which must lie above the hand-over); ``rtol`` (= atol) the 6-DOF's.  A dict of
    handover (t_s, h_m, x_m, v_x_m_s, omega_rad_s), translation_only and six_dof (LANDING_KEYS in
    m east / north of the release's ground track, m/s, s; the 6-DOF's max_tilt_deg,
    touchdown_tilt_deg, wall_s, n_rhs)."""
    import time

    import numpy as np

    from .six_dof import axial_state, simulate_six_dof
    r3 = simulate_descent(design, scenario, rtol=1e-7, output_dt=0.05)
    tab, s3 = r3.table, r3.summary
    i = int(np.argmin(np.abs(tab["t"] - t_handover_s)))
    if scenario.flare_height_m is not None and tab["h"][i] > scenario.flare_height_m:
        raise ValueError(f"hand-over at {t_handover_s:g} s: the stage is above the flare height there")
    s0 = axial_state(float(tab["h"][i]), float(tab["v"][i]), float(tab["omega"][i]), model)
    s0[0], s0[1], s0[3], s0[4] = tab["x"][i], tab["y"][i], tab["v_x"][i], tab["v_y"][i]
    wall = time.perf_counter()
    sol, s6 = simulate_six_dof(model, s0, 5000.0, rtol=rtol, atol=rtol)
    keys = ("landing_x_m", "landing_y_m", "touchdown_speed_m_s", "touchdown_horizontal_speed_m_s")
    t6 = None if s6["touchdown_time_s"] is None else float(tab["t"][i]) + s6["touchdown_time_s"]
    return dict(handover=dict(t_s=float(tab["t"][i]), h_m=float(tab["h"][i]), x_m=float(tab["x"][i]),
                              v_x_m_s=float(tab["v_x"][i]), omega_rad_s=float(tab["omega"][i])),
                translation_only={k: float(s3[k]) for k in keys + ("touchdown_time_s", "drift_m")},
                six_dof=dict({k: s6[k] for k in keys + ("max_tilt_deg", "touchdown_tilt_deg")}, touchdown_time_s=t6,
                             drift_m=math.hypot(s6["landing_x_m"], s6["landing_y_m"]),
                             wall_s=time.perf_counter() - wall, n_rhs=int(sol.nfev)))
