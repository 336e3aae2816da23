"""The stage under a parachute in a horizontal wind: the landing point of the canopy, for one descent or
many at once (the parachute's side of the landing footprint, :mod:`.footprint`).

Scenario as the rotor's (:class:`~autorotation.simulation.descent.Scenario`): free fall from h0 with
the stage's own drag (axial on the vertical speed, cross-flow on the horizontal relative speed:
:mod:`autorotation.physics.body`) for t_deploy, then the canopy (drag area C_D S in m^2, the
canopy's Cd0 S0 plus whatever else the caller counts) opens at once and carries everything:
:func:`autorotation.physics.parachute.canopy_acceleration`.  The inflation transient (a fraction of
a second, :func:`~autorotation.physics.parachute.inflation_history`) is left out, as RocketPy does
without a lag.  State per sample (x, y, h, v_x, v_y, v): m east / north of the start, height above
ground, m/s east / north, descent speed positive down.

Two canopies (a drogue and a main, "dual deployment"): the canopy opened at deployment is the
drogue (``drag_area_m2``); the main (``main_drag_area_m2``) takes over at ``main_deploy_height_m``,
at once (its inflation and opening shock left out as the drogue's; the drag area after it is
whatever the caller counts: the main alone if the drogue is cut away, main + drogue if it stays).
A sample deployed at or below the main's height flies the main from its deployment (the single
canopy).  Typical sounding- and high-power-rocket practice: the drogue at apogee, descending at
17-21 m/s (55-70 ft/s), the main at 90-300 m (300-1000 ft) (payloadbay.com, "Dual deployment";
Stanford SSI wiki, "Dual deployment": 500-700 ft; Georgia Tech USLI recovery: 55 ft/s under the
drogue, main at 600 ft; MIT Rocket Team recovery: 55 ft/s, main at 700 ft).  The drogue phase runs
in height from the end of the opening phase down to the main's height (a phase boundary, so the
drag-area step is never inside a step of the integrator), then the main's phase to the ground.

Integration (:mod:`.batch_ode`, vectorised over the samples, a step per sample; rtol, default
1e-7, on every state): the free fall and the first OPENING_S = 5 s under the canopy in time by
Dormand-Prince 5(4), the rest with the height as the independent variable (h = h_dep (1 - sigma),
dt/dsigma = h_dep / v, v > 0 under a canopy), so that every sample ends exactly at the ground
without an event, by the Rosenbrock-W method ROS34PW2 (the compiled descent's, Rang & Angermann
2005).  That phase is stiff for an explicit method: under the canopy the speed relaxes to the
terminal speed with a time constant tau = v/(2g), 0.1 s at 2 m/s, so Dormand-Prince (stability
boundary h/tau ~ 3.3) is held to ~0.3 s steps over a descent of ~1,400 s whatever rtol asks.
Measured, 10,000 footprints under the 2 m/s canopy of build_tools/benchmark_wind.py at rtol 1e-7:
4,642 iterations (the slowest sample's steps, 6 rate evaluations each) with Dormand-Prince, 443
(8 evaluations each) with ROS34PW2, whose steps are then set by the accuracy (most of them in the
last 100 m, where the power-law wind's shear grows without bound); the landing points agree within
5 mm, the touchdown times within 7e-5 s.  integrator="dopri" keeps Dormand-Prince for comparisons.
"""
from __future__ import annotations

import numpy as np

from ..physics.atmosphere import get_atmosphere, gravity, temperature_offset
from ..physics.body import horizontal_acceleration, stage_drag, vertical_acceleration
from ..physics.parachute import canopy_acceleration
from .batch_ode import integrate_independent, integrate_rosenbrock

__all__ = ["simulate_parachute_batch", "simulate_parachute", "OPENING_S"]

OPENING_S = 5.0  # s after the deployment integrated in time, before the height takes over (v may be 0)


def _groups(models, index):
    """[(Atmosphere, slice)]: the samples of each model, ``index`` (the samples' model indices into
    models) sorted ascending, so that every model's samples are one contiguous slice."""
    b = np.searchsorted(index, np.arange(len(models) + 1))
    return [(get_atmosphere(name), slice(b[k], b[k + 1])) for k, name in enumerate(models) if b[k + 1] > b[k]]


def _air(groups, h, dT):
    """(rho, g) at heights h (arrays) for each sample's atmosphere model (groups: :func:`_groups`),
    on an ISA+dT day (atmosphere.temperature_offset)."""
    h = np.maximum(h, 0.0)
    if len(groups) == 1:
        r, T = groups[0][0].rho_temperature(h, check=False)
        return temperature_offset(r, T, dT)[0], gravity(h)
    rho = np.empty_like(h)
    for atm, sl in groups:
        r, T = atm.rho_temperature(h[sl], check=False)
        rho[sl], _ = temperature_offset(r, T, dT[sl])
    return rho, gravity(h)


def simulate_parachute_batch(drag_area_m2, mass_kg, wind_uv, h0_m=3000.0, v0_m_s=0.0, t_deploy_s=3.09,
                             stage_drag_area_m2=0.0, stage_crossflow_area_m2=0.0, vx0_m_s=0.0, vy0_m_s=0.0,
                             atmosphere=("thesis",), atmosphere_index=0, temperature_offset_K=0.0,
                             rtol=1e-7, stats=None, integrator="rosenbrock", main_drag_area_m2=None,
                             main_deploy_height_m=None) -> dict:
    """N parachute descents at once (module docstring); every argument broadcasts to (N,).

    drag_area_m2: the canopy's C_D S (m^2); mass_kg: everything under it (kg); wind_uv(h, idx) ->
    (wind_u, wind_v) in m/s at heights h (m) for the samples idx (indices into N; the same array
    object for as long as the working set does not change); atmosphere: the model names,
    atmosphere_index the model of each sample; temperature_offset_K: ISA+dT.  stats: a dict that
    receives each phase's iteration and step counts (:mod:`.batch_ode`).  integrator: the canopy
    phase's, "rosenbrock" (ROS34PW2, module docstring) or "dopri" (Dormand-Prince 5(4), as before
    it: the same model, ~6x slower, for comparisons).  main_drag_area_m2 (m^2) and
    main_deploy_height_m (m above ground), both or neither: the main canopy that replaces
    ``drag_area_m2`` (then the drogue's) at that height (module docstring).
    Returns dict of (N,) arrays: landing_x_m, landing_y_m, drift_m, touchdown_time_s,
    touchdown_speed_m_s (vertical), touchdown_horizontal_speed_m_s, deploy_height_m, deploy_speed_m_s,
    main_deploy_time_s and main_deploy_speed_m_s (the main's opening: the deployment's own for a
    sample that flies the main from its deployment, or a single canopy).
    """
    if not (np.isfinite(rtol) and 1e-12 <= rtol <= 1e-2):
        raise ValueError(f"rtol must lie in [1e-12, 1e-2], got {rtol!r}")
    if integrator not in ("rosenbrock", "dopri"):
        raise ValueError(f"integrator must be 'rosenbrock' or 'dopri', got {integrator!r}")
    arrs = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float)) for a in (
        drag_area_m2, mass_kg, h0_m, v0_m_s, t_deploy_s, stage_drag_area_m2, stage_crossflow_area_m2, vx0_m_s,
        vy0_m_s, atmosphere_index, temperature_offset_K)))
    if np.any(~np.isfinite(arrs[0])) or np.any(arrs[0] <= 0) or np.any(arrs[1] <= 0) or np.any(arrs[2] <= 0):
        raise ValueError("drag_area_m2, mass_kg and h0_m must be finite and > 0")
    if (main_drag_area_m2 is None) != (main_deploy_height_m is None):
        raise ValueError("main_drag_area_m2 and main_deploy_height_m go together (a main canopy and its height)")
    two = main_drag_area_m2 is not None
    mcds, hmain = np.broadcast_arrays(np.atleast_1d(np.asarray(main_drag_area_m2 if two else arrs[0], dtype=float)),
                                      np.atleast_1d(np.asarray(main_deploy_height_m if two else np.inf, dtype=float)),
                                      arrs[0])[:2]
    if np.any(~np.isfinite(mcds)) or np.any(mcds <= 0) or np.any(np.isnan(hmain)) or np.any(hmain < 0):
        raise ValueError("main_drag_area_m2 must be finite and > 0, main_deploy_height_m >= 0")
    if np.any((arrs[9] < 0) | (arrs[9] >= len(atmosphere)) | (arrs[9] != np.floor(arrs[9]))):
        raise ValueError(f"atmosphere_index must index the {len(atmosphere)} atmosphere model(s) given")
    order = np.argsort(arrs[9], kind="stable")   # the samples sorted by atmosphere model (:func:`_groups`)
    cds, m, h0, v0, tdep, cda, cna, vx0, vy0, ai, dT = (np.array(a, dtype=float)[order] for a in arrs)
    mcds, hmain = np.array(mcds, dtype=float)[order], np.array(hmain, dtype=float)[order]
    ai = ai.astype(int)
    n = cds.size
    stats = {} if stats is None else stats

    def phase_rates(idx, canopy, drag_area=cds):
        """rates(h, v_x, v_y, v) -> (dv_x/dt, dv_y/dt, dv/dt) of the samples idx (sorted positions),
        under the canopy of C_D S drag_area (sorted) if ``canopy``, else in free fall."""
        groups, dTi, cdsi, mi, cdai, cnai, widx = _groups(atmosphere, ai[idx]), dT[idx], drag_area[idx], m[idx], \
            cda[idx], cna[idx], order[idx]

        def rates(h, v_x, v_y, v):
            h = np.maximum(h, 0.0)
            rho, g = _air(groups, h, dTi)
            wu, wv = wind_uv(h, widx)
            if canopy:
                return canopy_acceleration(rho, g, v_x, v_y, v, wu, wv, cdsi, mi)
            ax, ay, _, _ = horizontal_acceleration(rho, v_x, v_y, wu, wv, cnai, mi)
            return ax, ay, -vertical_acceleration(0.0, stage_drag(rho, v, cdai), mi, g)
        return rates

    def in_time(duration, canopy, drag_area=cds):
        """make_fun of a phase integrated in time t = sigma duration, y = (x, y, h, v_x, v_y, v)."""
        def make_fun(idx):
            T, rates = duration[idx][:, None], phase_rates(idx, canopy, drag_area)

            def fun(sigma, s):
                ax, ay, dv = rates(s[:, 2], s[:, 3], s[:, 4], s[:, 5])
                return T * np.column_stack([s[:, 3], s[:, 4], -s[:, 5], ax, ay, dv])
            return fun
        return make_fun

    # phase 1, free fall for t_deploy
    y = np.column_stack([np.zeros(n), np.zeros(n), h0, vx0, vy0, v0])
    if np.any(tdep > 0):
        free_fall = in_time(tdep, False)
        y = integrate_independent(free_fall(np.arange(n)), free_fall, y, rtol=rtol, atol=rtol,
                                  stats=stats.setdefault("free_fall", {}))
    if np.any(y[:, 2] <= 0):
        raise ValueError("every parachute descent must deploy above the ground")
    out = dict(deploy_height_m=y[:, 2].copy(), deploy_speed_m_s=y[:, 5].copy())

    # phase 2a, the first OPENING_S under the canopy in time (the speed may start at 0, at apogee):
    # the drogue where the main opens lower down, else the main (or the single canopy)
    drogue = y[:, 2] > hmain
    cds_open = np.where(drogue, cds, mcds)
    opening = in_time(np.full(n, OPENING_S), True, cds_open)
    y = integrate_independent(opening(np.arange(n)), opening, y, rtol=rtol, atol=rtol,
                              stats=stats.setdefault("opening", {}))
    if np.any(y[:, 2] <= 0) or np.any(y[:, 5] <= 0.0):
        raise ValueError(f"every parachute descent must still be in the air, descending, {OPENING_S:g} s after "
                         "its deployment")
    if np.any(drogue & (y[:, 2] <= hmain)):
        raise ValueError(f"the main canopy's height must lie below the height {OPENING_S:g} s after the deployment "
                         "(the drogue's opening phase), or at or above the deployment height")

    # phases 2b (the drogue, down to the main's height) and 2c (the main, to the ground), the height
    # the independent variable: h = top - (top - bottom) sigma, the states z = (t, x, y, v_x, v_y, v),
    # dz/dsigma = (dz/dt) (dt/dsigma), dt/dsigma = (top - bottom) / v (v > 0 under a canopy: it only
    # descends).  Stiff (module docstring): ROS34PW2, its Jacobian in the velocity columns (the rates
    # do not depend on t, x, y)
    def canopy(top, bottom, drag_area, sub):
        """make_fun of a canopy phase of the samples sub (sorted positions) from top to bottom (m)."""
        def make_fun(idx):
            H0, dH, rates = top[idx], top[idx] - bottom[idx], phase_rates(sub[idx], True, drag_area)

            def fun(sigma, z):
                ax, ay, dv = rates(H0 - dH * sigma, z[:, 3], z[:, 4], z[:, 5])
                dt_ds = dH / np.maximum(z[:, 5], 1e-3)
                dz = np.empty_like(z)
                dz[:, 0] = dt_ds
                for k, rate in ((1, z[:, 3]), (2, z[:, 4]), (3, ax), (4, ay), (5, dv)):
                    dz[:, k] = dt_ds * rate
                return dz
            return fun
        return make_fun

    def fly(z, top, bottom, drag_area, sub, name):
        make_fun = canopy(top, bottom, drag_area, sub)
        if integrator == "dopri":
            return integrate_independent(make_fun(np.arange(sub.size)), make_fun, z, rtol=rtol, atol=rtol,
                                         stats=stats.setdefault(name, {}))
        return integrate_rosenbrock(make_fun(np.arange(sub.size)), make_fun, z, rtol=rtol, atol=rtol,
                                    columns=(3, 4, 5), stats=stats.setdefault(name, {}))

    z = np.column_stack([tdep + OPENING_S, y[:, 0], y[:, 1], y[:, 3], y[:, 4], y[:, 5]])
    top = y[:, 2].copy()
    out["main_deploy_time_s"], out["main_deploy_speed_m_s"] = tdep.copy(), out["deploy_speed_m_s"].copy()
    d = np.flatnonzero(drogue)
    if d.size:
        z[d] = fly(z[d], top[d], hmain[d], cds, d, "drogue")
        top[d] = hmain[d]
        out["main_deploy_time_s"][d], out["main_deploy_speed_m_s"][d] = z[d, 0], z[d, 5]
    z = fly(z, top, np.zeros(n), mcds, np.arange(n), "canopy")
    out["touchdown_time_s"] = z[:, 0]
    out["landing_x_m"], out["landing_y_m"] = z[:, 1], z[:, 2]
    out["touchdown_speed_m_s"] = z[:, 5]
    out["touchdown_horizontal_speed_m_s"] = np.hypot(z[:, 3], z[:, 4])
    out["drift_m"] = np.hypot(out["landing_x_m"], out["landing_y_m"])
    unsorted = {}
    for k, v in out.items():
        unsorted[k] = np.empty_like(v)
        unsorted[k][order] = v
    return unsorted


def simulate_parachute(drag_area_m2: float, mass_kg: float, scenario, rtol: float = 1e-7, **options) -> dict:
    """One parachute descent through a :class:`~autorotation.simulation.descent.Scenario` (its h0,
    v0, t_deploy, start velocity, atmosphere, temperature offset, stage and wind; mass_kg: the stage
    with its parachute, times the scenario's mass_factor here): the summary dict of
    :func:`simulate_parachute_batch` with floats (options: its stats, integrator)."""
    sc = scenario.validate()
    w = sc.wind

    def wind_uv(h, idx):
        if w is None:
            return np.zeros_like(h), np.zeros_like(h)
        return w.velocity(h)

    r = simulate_parachute_batch(drag_area_m2, mass_kg * sc.mass_factor, wind_uv, sc.h0_m, sc.v0_m_s, sc.t_deploy_s,
                                 sc.stage.drag_area_m2, sc.stage.crossflow_area_m2, sc.vx0_m_s, sc.vy0_m_s,
                                 (sc.atmosphere,), 0, sc.temperature_offset_K, rtol=rtol, **options)
    return {k: float(v[0]) for k, v in r.items()}
