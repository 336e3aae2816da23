"""The analyses the studies' figures use: the descent tasks (module level, so that they pickle to
worker processes / Dask workers), spanwise distributions at an instant and the blade's regions
(driving, driven, stalled), the stall boundary's bisection, and the flare study's vortex-ring-state
entry and the thesis script's inflow bug (a diagnostic)."""
from __future__ import annotations

import time
from dataclasses import asdict

import numpy as np

from ..simulation.descent import DescentModel, Scenario, simulate_descent, simulate_fixed_step

FINE_DT = 0.002  # s: output spacing of the descents whose sampled peaks (a_v, a_ang, g) a verdict decides on


def descent_task(case):
    """Run one descent.  ``case``: dict with ``design`` (Design), ``scenario`` (Scenario),
    optional ``rtol`` (1e-5), ``output_dt`` (table spacing, 0.05 s; :data:`FINE_DT` where a verdict
    decides on a sampled peak), ``columns`` (table columns to keep; default all), ``label``.

    Returns a dict: label, design, scenario (as dicts), summary, table (dict of arrays),
    wall_s, error (None, or the message if the simulation raised).
    """
    design = case["design"]
    scenario = case.get("scenario", Scenario())
    t0 = time.perf_counter()
    try:
        r = simulate_descent(design, scenario, rtol=case.get("rtol", 1e-5), output_dt=case.get("output_dt", 0.05))
    except (ValueError, RuntimeError) as exc:
        return dict(label=case.get("label"), design=asdict(design), scenario=_scenario_dict(scenario),
                    summary=None, table=None, wall_s=time.perf_counter() - t0,
                    error=f"{type(exc).__name__}: {exc}")
    cols = case.get("columns")
    table = r.table if cols is None else {k: r.table[k] for k in cols}
    return dict(label=case.get("label"), design=asdict(design), scenario=_scenario_dict(scenario),
                summary=r.summary, table=table, wall_s=time.perf_counter() - t0, error=None)


def fixed_step_task(case):
    """``simulate_fixed_step`` for ``case`` = dict(design, scenario, dt); adds wall_s and dt."""
    t0 = time.perf_counter()
    out = simulate_fixed_step(case["design"], case.get("scenario", Scenario()), dt=case["dt"])
    out.update(dt=case["dt"], wall_s=time.perf_counter() - t0)
    return out


def _scenario_dict(sc):
    d = asdict(sc)
    d.pop("stage", None)
    return d


# --------------------------------------------------------------------------------------------
# spanwise distributions and blade regions
# --------------------------------------------------------------------------------------------
def instant_index(table, t):
    """Index of the table row closest to time ``t`` (s)."""
    return int(np.argmin(np.abs(np.asarray(table["t"]) - t)))


def spanwise(design, scenario, table, index):
    """Per-section distributions at row ``index`` of a descent table.

    Evaluates ``DescentModel(design.geometry(), scenario).rotor.performance`` at that row's
    (V_c = v, omega, theta, rho, mu, g).  Returns a dict of arrays over the sections:
    x_m (radius), r_over_R, alpha_deg, stall_deg (critical angle at the local Re), phi_deg,
    Re, cl, cd, dT_N, dQ_Nm, stalled (bool); and scalars t_s, stalled_fraction, thrust_N, torque_Nm,
    lambda_axial, CdR.
    """
    m = DescentModel(design.geometry(), scenario)
    i = int(index)
    row = {k: float(np.asarray(table[k])[i]) for k in ("t", "v", "omega", "theta", "rho", "mu", "g")}
    p = m.rotor.performance(row["v"], row["omega"], row["theta"], row["rho"], row["mu"],
                            m.mass_kg * row["g"])
    s = p["sections"]
    x = np.asarray(m.rotor.x, dtype=float).reshape(-1)
    stall = np.degrees(m.rotor.polar.stall_angle_rad(np.asarray(s["Re"]).reshape(-1)))
    alpha = np.degrees(np.asarray(s["alpha"]).reshape(-1))
    return dict(
        t_s=row["t"], x_m=x, r_over_R=x / design.radius_m, alpha_deg=alpha, stall_deg=stall,
        phi_deg=np.degrees(np.asarray(s["phi"]).reshape(-1)), Re=np.asarray(s["Re"]).reshape(-1),
        cl=np.asarray(s["cl"]).reshape(-1), cd=np.asarray(s["cd"]).reshape(-1),
        dT_N=np.asarray(s["dT"]).reshape(-1), dQ_Nm=np.asarray(s["dQ"]).reshape(-1),
        stalled=np.abs(alpha) > stall,
        stalled_fraction=float(p["stalled_fraction"]), thrust_N=float(p["thrust"]),
        torque_Nm=float(p["torque"]), lambda_axial=float(p["lambda_axial"]), CdR=float(p["CdR"]),
    )


def blade_regions(span):
    """Classify the sections of a :func:`spanwise` result into the paper's regions (fig. 3, 7).

    stall: |alpha| above the critical angle; driving: unstalled with dQ > 0 (accelerates the
    rotor); driven: unstalled with dQ <= 0.  Returns the per-section labels and, for each region,
    its fraction of the blade span and its radial extent (r/R of its first and last section).
    """
    stalled = np.asarray(span["stalled"], dtype=bool)
    dq = np.asarray(span["dQ_Nm"])
    labels = np.where(stalled, "stall", np.where(dq > 0, "driving", "driven"))
    rr = np.asarray(span["r_over_R"])
    out = dict(labels=labels.tolist())
    n = len(labels)
    for name in ("driven", "driving", "stall"):
        sel = labels == name
        out[f"{name}_fraction"] = float(sel.sum() / n)
        out[f"{name}_extent_r_over_R"] = [float(rr[sel].min()), float(rr[sel].max())] if sel.any() else None
    return out


def _crossing(r0, q0, r1, q1):
    """r where the straight line through (r0, q0), (r1, q1) crosses q = 0."""
    return float(r0 + (r1 - r0) * q0 / (q0 - q1)) if q0 != q1 else float(0.5 * (r0 + r1))


def torque_regions(span, radius_m, root_cutout_m=0.1):
    """The paper's blade regions (section 2.1, figs. 3 and 7) from the sign and origin of dQ.

    Outward from the axis: the stall region (E) up to the equilibrium point D where dQ turns
    positive, the driving region (C, dQ > 0) up to the equilibrium point B where dQ turns
    negative, the driven region (A, dQ < 0 from the profile drag of unstalled sections) to the tip.
    D and B are the zero crossings of dQ, linearly interpolated between section centres, around
    the longest run of sections with dQ > 0.  Fractions are of the radius R (the stall region
    counted from the axis, as the paper's "remaining 25 %"; ``stall_blade_fraction_of_R`` without
    the root cut-out).  Per region: its torque (sum of the sections' dQ) and the share of its
    sections with alpha above the critical angle -- the origin of the stall region's dQ; stalled
    sections with dQ > 0 (they drive the rotor) are listed.
    """
    rr = np.asarray(span["r_over_R"], dtype=float)
    q = np.asarray(span["dQ_Nm"], dtype=float)
    stalled = np.asarray(span["stalled"], dtype=bool)
    rc = root_cutout_m / radius_m
    pos = q > 0
    runs, k = [], 0
    while k < len(q):
        if pos[k]:
            j = k
            while j + 1 < len(q) and pos[j + 1]:
                j += 1
            runs.append((k, j))
            k = j + 1
        else:
            k += 1
    out = dict(root_cutout_fraction_of_R=rc)
    if not runs:
        out.update(D_r_over_R=None, B_r_over_R=None, stall_fraction_of_R=None, driving_fraction_of_R=0.0,
                   driven_fraction_of_R=None, stalled_driving_r_over_R=[])
        return out
    i0, i1 = max(runs, key=lambda ij: ij[1] - ij[0])
    D = rc if i0 == 0 else _crossing(rr[i0 - 1], q[i0 - 1], rr[i0], q[i0])
    B = 1.0 if i1 == len(q) - 1 else _crossing(rr[i1], q[i1], rr[i1 + 1], q[i1 + 1])
    region = np.where(rr < D, "stall", np.where(rr <= B, "driving", "driven"))
    out.update(D_r_over_R=D, B_r_over_R=B, stall_fraction_of_R=D, stall_blade_fraction_of_R=D - rc,
               driving_fraction_of_R=B - D, driven_fraction_of_R=1.0 - B,
               driving_extent_r_over_R=[D, B], driven_extent_r_over_R=[B, 1.0] if B < 1.0 else None,
               stall_extent_r_over_R=[0.0, D], labels=region.tolist(),
               stalled_driving_r_over_R=[float(x) for x in rr[stalled & pos]],
               stalled_driving_dQ_Nm=[float(x) for x in q[stalled & pos]])
    for name in ("stall", "driving", "driven"):
        sel = region == name
        out[f"{name}_torque_Nm"] = float(q[sel].sum())
        out[f"{name}_n_sections"] = int(sel.sum())
        out[f"{name}_alpha_stalled_share"] = float(stalled[sel].mean()) if sel.any() else None
    out["max_abs_dQ_Nm"] = float(np.max(np.abs(q)))
    return out


# --------------------------------------------------------------------------------------------
# stall boundary
# --------------------------------------------------------------------------------------------
def has_second_peak(summary):
    """True if the descent shows a second a_v peak, i.e. the blade left the fully stalled state
    (paper section 2.2.2) before touchdown."""
    return summary is not None and len(summary["a_v_peaks"]) >= 2


def peak_differences(summary, reference):
    """Relative differences of a descent's acceleration peaks from a reference descent's: the first
    and last a_v peak values (deployment; transition), the last a_v peak's time (the transition
    time) and the first and last a_ang peak values.  ``summary``/``reference``: dicts with
    ``a_v_peaks`` and ``a_ang_peaks`` ((t, value) pairs, e.g. :func:`simulate_descent`'s summary on
    the :data:`FINE_DT` grid or :func:`simulate_fixed_step`'s result).  Returns the differences by
    name and their maximum (``worst``); a missing peak gives ``worst`` = inf."""
    out = {}
    for key, name in (("a_v_peaks", "a_v"), ("a_ang_peaks", "a_ang")):
        p, r = summary.get(key) or [], reference.get(key) or []
        if len(p) < 2 or len(r) < 2:
            out[f"{name}_peaks_missing"] = True
            continue
        out[f"first_{name}_peak"] = abs(p[0][1] / r[0][1] - 1)
        out[f"second_{name}_peak"] = abs(p[-1][1] / r[-1][1] - 1)
        if name == "a_v":
            out["transition_time"] = abs(p[-1][0] / r[-1][0] - 1)
    vals = [v for k, v in out.items() if not k.endswith("missing")]
    out["worst"] = float("inf") if any(k.endswith("missing") for k in out) else max(vals)
    return out


def bisect_boundary(predicate, lo, hi, tol, max_iter=60):
    """Locate the switch of a boolean ``predicate`` between ``lo`` and ``hi`` by bisection.

    ``predicate(lo) != predicate(hi)`` is required.  Returns dict(lo, hi, boundary (midpoint),
    n_evaluations, history [(x, value)...]) with hi - lo <= tol.
    """
    if not tol > 0:
        raise ValueError("tol must be > 0")
    p_lo, p_hi = predicate(lo), predicate(hi)
    hist = [(lo, p_lo), (hi, p_hi)]
    if p_lo == p_hi:
        raise ValueError(f"predicate is {p_lo} at both ends ({lo}, {hi}): no switch to locate")
    k = 0
    while abs(hi - lo) > tol and k < max_iter:
        mid = 0.5 * (lo + hi)
        p = predicate(mid)
        hist.append((mid, p))
        if p == p_lo:
            lo = mid
        else:
            hi = mid
        k += 1
    return dict(lo=lo, hi=hi, boundary=0.5 * (lo + hi), n_evaluations=len(hist), history=hist,
                value_at_lo=p_lo, value_at_hi=p_hi)



class thesis_vrs_bug:
    """Context manager emulating the thesis script's vortex-ring-state bug (thesis tables' README):
    the Leishman polynomial used as v_i in m/s instead of v_i / v_h.  A diagnostic to explain the
    paper's flare result, never a model option: it patches the inflow curve of
    :mod:`autorotation.physics.inflow` for the duration of the block, in this process only (run
    the descents in-process inside it, not on worker processes)."""

    def __enter__(self):
        from ..physics import inflow

        self._inflow, self._orig = inflow, inflow.induced_velocity
        orig = self._orig

        def buggy(V_c, v_h, xp=None):
            from ..physics.backend import NUMPY

            xp = xp or NUMPY
            vi = orig(V_c, v_h, xp)
            vrs = (np.asarray(V_c) >= 0) & (np.asarray(V_c) < 2 * np.asarray(v_h))
            return xp.where(vrs, vi / xp.maximum(v_h, 1e-12), vi)

        # the compiled kernel is generated from the unpatched curve: descents in the block take the
        # numpy path (simulation.descent._use_native reads this mark)
        buggy.numpy_only = "the thesis VRS bug emulation (a patched numpy inflow curve)"
        inflow.induced_velocity = buggy
        return self

    def __exit__(self, *exc):
        self._inflow.induced_velocity = self._orig
        return False


def vortex_ring_entry(table, mass_kg, radius_m, t_from=None):
    """First time (s) at or after ``t_from`` where the descent speed falls below 2 v_h, v_h =
    sqrt(m g / (2 rho pi R^2)) (the paper's hover induced velocity, from the weight): below it the
    rotor leaves the windmill-brake state for the vortex-ring state (Leishman's curve).  Returns
    dict(t_s, v_m_s, v_h_m_s, h_m) or None.  ``table`` needs t, v, rho, g (and h, optional)."""
    t = np.asarray(table["t"], dtype=float)
    v = np.asarray(table["v"], dtype=float)
    v_h = np.sqrt(mass_kg * np.asarray(table["g"], dtype=float)
                  / (2 * np.asarray(table["rho"], dtype=float) * np.pi * radius_m ** 2))
    sel = (t >= (t[0] if t_from is None else t_from)) & (v < 2 * v_h)
    if not sel.any():
        return None
    k = int(np.flatnonzero(sel)[0])
    return dict(t_s=float(t[k]), v_m_s=float(v[k]), v_h_m_s=float(v_h[k]),
                h_m=float(np.asarray(table["h"])[k]) if "h" in table else None)


# --------------------------------------------------------------------------------------------
# the knee of the CdR(lambda) curve
# --------------------------------------------------------------------------------------------
def cdr_knee_lambda(lambda_axial, cdr, lambda_max=1.5):
    """lambda_axial [-] at the knee of the rotor drag coefficient curve CdR(lambda_axial) (paper
    figs. 6 and 16: flat while the blade is fully stalled at high lambda, steep below the knee).

    The knee is found geometrically (the "Kneedle" rule, Satopaa, Albrecht, Irwin & Raghavan 2011,
    "Finding a 'kneedle' in a haystack", ICDCS workshops): on the branch from the CdR maximum to
    ``lambda_max``, both axes normalised to [0, 1], the point farthest from the straight chord
    between the branch's two ends.  It is the bend seen in the figure, unlike the lambda at which
    a_v starts rising again (which lies on the steep part).  ``lambda_axial``, ``cdr``: the deployed
    descent's samples in any order; None if the branch has fewer than 3 points."""
    lam, c = np.asarray(lambda_axial, float), np.asarray(cdr, float)
    ok = np.isfinite(lam) & np.isfinite(c) & (lam <= lambda_max)
    lam, c = lam[ok], c[ok]
    if lam.size < 3:
        return None
    branch = lam >= lam[np.argmax(c)]
    lam, c = lam[branch], c[branch]
    order = np.argsort(lam)
    lam, c = lam[order], c[order]
    if lam.size < 3 or lam[-1] <= lam[0] or np.ptp(c) <= 0.0:
        return None
    x = (lam - lam[0]) / (lam[-1] - lam[0])
    y = (c - c.min()) / np.ptp(c)
    x0, y0, x1, y1 = x[0], y[0], x[-1], y[-1]
    dist = np.abs((y1 - y0) * x - (x1 - x0) * y + x1 * y0 - y1 * x0) / np.hypot(x1 - x0, y1 - y0)
    return float(lam[int(np.argmax(dist))])
