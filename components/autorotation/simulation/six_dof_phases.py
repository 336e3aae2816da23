"""The 6-DOF descent's shared parts (both engines of :mod:`.six_dof_descent`): the stowed phase
(translation-only, or the free stowed body of :mod:`.six_dof_stowed`), the output table on the segments' dense outputs (the translation-only table's
columns at the 6-DOF's state, the attitude columns; :mod:`.six_dof_descent`'s docstring), the
attitude and divergence summary fields, and the summary."""
from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from ..physics.structure import summary_fields
from .descent import DescentResult, output_times, summarise
from .model import DescentModel
from .six_dof import SixDofModel
from .six_dof_stowed import StowedPhase, needs_free_phase, stowed_free_fall

FD_STEP_S = 1e-3   # central differences of the dense output for a_v and a_ang (numpy path)


def euler_deg(q0, q1, q2, q3):
    """(roll, pitch, yaw) in deg, Z-Y-X, of the body-to-earth quaternion (arrays)."""
    roll = np.arctan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    pitch = np.arcsin(np.clip(2.0 * (q0 * q2 - q3 * q1), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))
    return np.degrees(roll), np.degrees(pitch), np.degrees(yaw)


def tilt_deg(q0, q1, q2, q3):
    """The angle of the body z axis from the vertical (deg), C_33 = 1 - 2 (q1^2 + q2^2)."""
    c33 = np.clip(1.0 - 2.0 * (q1 * q1 + q2 * q2), -1.0, 1.0)
    return np.degrees(np.arccos(c33))


def _stowed_phase(design, sc, rtol):
    """The translation-only free fall to t_deploy: (t, states (h, v, omega, x, y, v_x, v_y), sol, landed)."""
    model = DescentModel(design.geometry(), sc)
    if sc.horizontal:
        fun = lambda t, y: model.rates_3d(y[0], y[1], y[2], y[5], y[6], design.theta_rad, False)
    else:
        fun = lambda t, y: (*model.rates(y[0], y[1], y[2], design.theta_rad, False), 0.0, 0.0, 0.0, 0.0)
    ground = lambda t, y: y[0]
    ground.terminal, ground.direction = True, -1
    y0 = np.array([sc.h0_m, sc.v0_m_s, 0.0, 0.0, 0.0, sc.vx0_m_s, sc.vy0_m_s])
    sol = solve_ivp(fun, (0.0, sc.t_deploy_s), y0, method="DOP853", rtol=rtol, atol=rtol,
                    events=ground, dense_output=True)
    return model, sol, sol.status == 1


class _FallEnds:
    """A stowed fall known at its ends only (the compiled one, :func:`autorotation.native.descent.stowed`):
    solve_ivp's ``t``, ``y`` (h, v, omega, x, y, v_x, v_y) and ``nfev``, no dense output."""

    def __init__(self, y0, fall):
        self.t = np.array([0.0, fall["t"]])
        self.y = np.column_stack([y0, [fall[k] for k in ("h", "v", "omega", "x", "y", "v_x", "v_y")]])
        self.nfev = int(fall["n_rhs"])


def deployment(design, sc, m_auto: SixDofModel, rtol, fall=None, stowed: StowedPhase = StowedPhase(),
               max_tilt_deg=90.0):
    """The stowed phase to the deployment (none if t_deploy = 0): (segments with its stowed segment,
    the deployment time, landed already, rate evaluations, the translation-only model, the 6-DOF
    14-state at the deployment, None or the divergence reason: the tilt at the deployment beyond
    ``max_tilt_deg``).  The stowed segment is the translation-only fall (kind "3": upright, no
    rates) where that is exact or ``stowed.attitude`` is "upright", else the free stowed body of
    :mod:`.six_dof_stowed` (kind "s", numpy DOP853 on both paths: the compiled stowed fall,
    ar_descent_stowed, is the translation-only model's).  ``fall``: None (scipy DOP853 on the numpy
    model, with its dense output for the table) or a function (design, scenario, rtol) -> the
    fall's end (:func:`autorotation.native.descent.stowed`: its segment has no dense output, for the
    landing without a table); the rotor at rest or as it was."""
    z_cg = m_auto.mass.cg_above_base_m
    segments, t, landed, n_rhs = [], 0.0, False, 0
    h, v, om, x, y, vx, vy = sc.h0_m, sc.v0_m_s, 0.0, 0.0, 0.0, sc.vx0_m_s, sc.vy0_m_s
    axial = m_auto.axial
    free = stowed.attitude == "free" and needs_free_phase(sc, stowed.quaternion, stowed.body_rates_rad_s)
    if sc.t_deploy_s > 0 and free:
        sol, landed, rhs = stowed_free_fall(m_auto, sc, rtol, stowed.quaternion, stowed.body_rates_rad_s,
                                            stowed.folded_drag_area_m2)
        n_rhs += rhs.n
        segments.append(["s", sol, 0.0, float(sol.t[-1]), design.theta_rad, rhs, 0.0, True])
        t = float(sol.t[-1])
        s = sol.y[:, -1].copy()
        s[13] = 0.0
    else:
        if sc.t_deploy_s > 0:
            if fall is None:
                axial, sol, landed = _stowed_phase(design, sc, rtol)
            else:
                r = fall(design, sc, rtol)
                sol, landed = _FallEnds([h, v, om, x, y, vx, vy], r), r["landed"]
            n_rhs += sol.nfev
            segments.append(["3", sol, 0.0, float(sol.t[-1]), design.theta_rad, None, 0.0, True])
            t = float(sol.t[-1])
            h, v, om, x, y, vx, vy = sol.y[:, -1]
        s = np.array([x, y, h + z_cg, vx, vy, -v, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, max(om, 0.0)])
    tilt0 = float(tilt_deg(*s[6:10]))
    diverged = None
    if not landed and tilt0 >= max_tilt_deg:
        diverged = f"tilt {tilt0:.1f} deg at the deployment, beyond the {max_tilt_deg:g} deg limit"
    return segments, t, landed, n_rhs, axial, s, diverged


def finish(design, sc, segments, axial, m_auto, output_dt, landed, flare_t, s_end, diverged, max_tilt_deg,
           fields, wall) -> DescentResult:
    """The table of the segments and the summary (both engines): the translation-only summary of the
    table, the attitude fields, ``fields`` (flap, n_rhs_evaluations, spin_up_end_time_s, integrator)
    and the mass model's."""
    table = _table(segments, axial, m_auto, output_dt, landed)
    summary = summarise(table, float(axial.mass_kg), sc.t_deploy_s, flare_t)
    summary.update(_attitude_fields(table, s_end, diverged, max_tilt_deg))
    summary.update(dof=6, **fields, inertia_kg_m2=float(axial.rotor.inertia),
                   wall_time_s=time.perf_counter() - wall)
    summary.update(summary_fields(sc.mass_model, sc.structure, design, axial.masses["blade_mass_kg"],
                                  axial.mass_kg, np.max(table["omega"]), summary["max_decel_m_s2"]))
    return DescentResult(table=table, summary=summary, design=design, scenario=sc)


def _states(kind, sol, t0, t1, output_dt, grid0, end_row):
    """The times and 14-states (the 6-DOF's layout; a stowed segment's upright) of one segment on the
    table's grid (output_times from ``grid0``), the states exact at the segment's ends; ``end_row``
    False: none at t1 (the spin-up's end, inside the grid)."""
    ts = output_times(grid0, t1, output_dt)
    ts = ts[(ts >= t0) if grid0 == t0 else (ts > t0)]
    ts = ts if end_row else ts[:-1]
    ys = sol.sol(ts)
    if grid0 == t0:
        ys[:, 0] = sol.y[:, 0]
    if end_row:
        ys[:, -1] = sol.y[:, -1]
    return ts, (_upright(*ys) if kind == "3" else ys)


def _upright(h, v, om, x, y, vx, vy):
    """A stowed state (h, v, omega, x, y, v_x, v_y; arrays or numbers) in the 6-DOF's layout, upright."""
    z = np.zeros_like(np.asarray(h, dtype=float))
    return np.array([x, y, h, vx, vy, -v, z + 1.0, z, z, z, z, z, z, om])


def _rows(kind, sol, t0, t1, output_dt, rhs, grid0, end_row):
    """The rows of one segment (:func:`_states`) with a_v and a_ang (None for a stowed segment)."""
    ts, ys = _states(kind, sol, t0, t1, output_dt, grid0, end_row)
    if kind == "3":
        return ts, ys, None, None
    if hasattr(sol, "derivative"):   # the compiled path's dense output (six_dof_compiled.DenseSegment)
        d = sol.derivative(ts)
    else:
        lo, hi = np.maximum(ts - FD_STEP_S, t0), np.minimum(ts + FD_STEP_S, t1)
        d = (sol.sol(hi) - sol.sol(lo)) / np.maximum(hi - lo, 1e-300)
    for i in ([0] if grid0 == t0 else []) + ([-1] if end_row else []):   # the segment's ends exactly
        d[:, i] = rhs(ts[i], ys[:, i])[:len(d)]
    return ts, ys, d[5], d[13]   # dv_h/dt = a_v, d omega/dt = a_ang


def landing_of(segments, m6: SixDofModel, output_dt, landed, diverged) -> dict:
    """:func:`autorotation.simulation.landing.rotor_landing`'s fields of the segments without the
    table: the table's last row (the last segment's end: h 0 if landed, else the base's height
    s_z - C_33 z_cg, :func:`_table`'s), max_tilt_deg over the table's rows (:func:`_states`, a stowed
    row upright: 0), the diverged fields of :func:`_attitude_fields`; the same numbers as the
    table's, operation for operation."""
    tilt = 0.0
    for kind, sol, t0, t1, th, rhs, grid0, end_row in segments:
        if kind != "3":
            ts, ys = _states(kind, sol, t0, t1, output_dt, grid0, end_row)
            tilt = max(tilt, float(np.max(tilt_deg(*ys[6:10]))) if ts.size else tilt)
    kind, sol, t_end = segments[-1][0], segments[-1][1], float(segments[-1][3])   # the last row: its end
    e = _upright(*sol.y[:, -1]) if kind == "3" else sol.y[:, -1]   # "3": landed in the stowed fall
    C33 = 1.0 - 2.0 * (e[7] ** 2 + e[8] ** 2)
    h = 0.0 if landed else float(e[2] - C33 * m6.mass.cg_above_base_m if kind != "3" else e[2])
    vxy = math.hypot(float(e[3]), float(e[4]))
    nan = math.nan
    out = dict(attitude_diverged=diverged is not None, max_tilt_deg=tilt)
    if diverged is None:
        x, y = float(e[0]), float(e[1])
        out.update(landing_x_m=x, landing_y_m=y, drift_m=math.hypot(x, y), touchdown_time_s=t_end,
                   touchdown_speed_m_s=float(-e[5]), touchdown_horizontal_speed_m_s=vxy, diverged_time_s=nan,
                   diverged_height_m=nan, diverged_x_m=nan, diverged_y_m=nan, diverged_horizontal_speed_m_s=nan)
        return out
    out.update(landing_x_m=nan, landing_y_m=nan, drift_m=nan, touchdown_time_s=nan, touchdown_speed_m_s=nan,
               touchdown_horizontal_speed_m_s=nan, diverged_time_s=t_end, diverged_height_m=h,
               diverged_x_m=float(e[0]), diverged_y_m=float(e[1]), diverged_horizontal_speed_m_s=vxy)
    return out


def _table(segments, axial: DescentModel, m6: SixDofModel, output_dt, landed):
    cols = {k: [] for k in ("t", "s", "theta", "deployed", "a_v", "a_ang", "six")}
    for kind, sol, t0, t1, th, rhs, grid0, end_row in segments:
        dep = kind == "6"
        ts, ys, av, aang = _rows(kind, sol, t0, t1, output_dt, rhs, grid0, end_row)
        six = kind != "3"   # "s": the free stowed body, a 6-DOF state with the rotor stowed
        cols["t"].append(ts)
        cols["s"].append(ys[:14])
        cols["theta"].append(np.full_like(ts, th))
        cols["deployed"].append(np.full_like(ts, float(dep)))
        cols["a_v"].append(np.zeros_like(ts) if av is None else av)
        cols["a_ang"].append(np.zeros_like(ts) if aang is None else aang)
        cols["six"].append(np.full_like(ts, float(six)))
    c = {k: np.concatenate(v, axis=-1) for k, v in cols.items()}
    s, six = c["s"], c["six"] > 0
    C33 = 1.0 - 2.0 * (s[7] ** 2 + s[8] ** 2)
    h = np.where(six, s[2] - C33 * m6.mass.cg_above_base_m, s[2])
    if landed:
        h[-1] = 0.0
    v = -s[5]
    table = axial.outputs(c["t"], h, v, s[13], c["theta"], c["deployed"] > 0,
                          horizontal=(s[0], s[1], s[3], s[4]) if axial.horizontal else None)
    table["theta"] = c["theta"]
    if axial.horizontal:
        axial.oblique_columns(table)
    table["a_v"] = np.where(six, c["a_v"], table["a_v"])
    table["g_load"] = table["a_v"] / 9.80665
    table["a_ang"] = np.where(six, c["a_ang"], table["a_ang"])
    if "x" not in table:
        table.update(x=s[0], y=s[1], v_x=s[3], v_y=s[4])
    roll, pitch, yaw = euler_deg(*s[6:10])
    table.update(tilt_deg=tilt_deg(*s[6:10]), roll_deg=roll, pitch_deg=pitch, yaw_deg=yaw,
                 p=s[10], q=s[11], r=s[12])
    return table


def _attitude_fields(table, s_end, diverged, max_tilt_deg):
    """max_tilt_deg, the touchdown attitude and rates, the divergence status (module docstring)."""
    roll, pitch, yaw = (float(a) for a in euler_deg(*s_end[6:10]))
    end = dict(tilt_deg=float(tilt_deg(*s_end[6:10])), roll_deg=roll, pitch_deg=pitch, yaw_deg=yaw,
               p_deg_s=math.degrees(s_end[10]), q_deg_s=math.degrees(s_end[11]),
               r_deg_s=math.degrees(s_end[12]))
    out = dict(max_tilt_deg=float(np.max(table["tilt_deg"])), tilt_limit_deg=float(max_tilt_deg),
               attitude_diverged=diverged is not None)
    if diverged is None:
        out.update({f"touchdown_{k}": v for k, v in end.items()})
        out.update(attitude_diverged_time_s=None, attitude_diverged_height_m=None,
                   attitude_diverged_reason=None)
        return out
    out.update({f"touchdown_{k}": None for k in end})
    out.update(attitude_diverged_time_s=float(table["t"][-1]),
               attitude_diverged_height_m=float(table["h"][-1]),
               attitude_diverged_reason=diverged,
               attitude_diverged_x_m=float(table["x"][-1]), attitude_diverged_y_m=float(table["y"][-1]),
               attitude_diverged_speed_m_s=float(table["v"][-1]),
               attitude_diverged_horizontal_speed_m_s=float(np.hypot(table["v_x"][-1], table["v_y"][-1])),
               **{f"attitude_diverged_{k}": v for k, v in end.items() if k != "tilt_deg"})
    for k in ("touchdown_time_s", "touchdown_speed_m_s", "omega_touchdown_rad_s", "landing_x_m",
              "landing_y_m", "drift_m", "touchdown_horizontal_speed_m_s"):
        out[k] = None
    return out
