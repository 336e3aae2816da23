"""``autorotation descent --dof 6`` (:mod:`autorotation.simulation.six_dof_descent`, the compiled
kernel where it can be built, else numpy): the options the 6-DOF model does not take (refused in
one line), the gust and turbulence options (``--gust``, ``--gust-shape``, ``--turbulence``,
``--seed``; docs/gusts.md; numpy only), a progress bar (tqdm, on a terminal, numpy path) and the
one-line warning when the attitude leaves the model's range; the attitude options (``--max-tilt``,
``--stowed``, ``--folded-drag-area``: :mod:`autorotation.simulation.six_dof_stowed`)."""
from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from .cli_output import UsageError, check_result, print_summary, warn, write_outputs
from .simulation.six_dof_descent import TILT_LIMIT_DEG

UNSUPPORTED = (  # (flag, attribute, is it set)
    ("--inflow (other than paper)", "inflow", lambda v: v != "paper"),
    ("--tip-loss", "tip_loss", bool),
    ("--ground-effect", "ground_effect", bool),
    ("--dynamic-inflow", "dynamic_inflow", bool),
)
KEYS = ("deploy_height_m", "touchdown_time_s", "touchdown_speed_m_s", "touchdown_horizontal_speed_m_s",
        "landing_x_m", "landing_y_m", "drift_m", "max_tilt_deg", "touchdown_tilt_deg",
        "touchdown_roll_deg", "touchdown_pitch_deg", "touchdown_yaw_deg", "touchdown_p_deg_s",
        "touchdown_q_deg_s", "touchdown_r_deg_s", "attitude_diverged_time_s",
        "attitude_diverged_height_m", "wall_time_s")
RESPONSE_KEYS = ("max_abs_p_deg_s", "max_abs_q_deg_s", "max_abs_r_deg_s", "beta_0_min_deg", "beta_0_max_deg",
                 "max_abs_beta_1c_deg", "max_abs_beta_1s_deg", "min_blade_flap_deg", "blade_strike_angle_deg",
                 "blade_strike_margin_deg")
GUST_DEFAULT_LENGTH_M, GUST_DEFAULT_HEIGHT_M = 30.0, 100.0


def add_disturbance_options(p):
    """The gust and turbulence options of ``descent`` (with ``--dof 6`` only)."""
    g = p.add_argument_group("gusts and turbulence (with --dof 6; docs/gusts.md)")
    g.add_argument("--gust", action="append", default=None, metavar="AMPL@DIR[:LENGTH][@HEIGHT]",
                   help="a 1-cosine gust (MIL-F-8785C): AMPL m/s, DIR where it blows from in deg "
                        "(270: from the west) or up / down, LENGTH its half-length d_m in m (default "
                        f"{GUST_DEFAULT_LENGTH_M:g}), HEIGHT where it begins, m above the ground (default "
                        f"{GUST_DEFAULT_HEIGHT_M:g}); e.g. 3@270:40@500, 2@up:20@300; repeat for more")
    g.add_argument("--gust-shape", choices=("pulse", "ramp"), default="pulse",
                   help="pulse: up to AMPL at d_m and back to 0 at 2 d_m (default); ramp: up to AMPL "
                        "at d_m and held")
    g.add_argument("--turbulence", choices=("light", "moderate", "severe"), default=None,
                   help="Dryden continuous turbulence, MIL-F-8785C scales and intensities (W_20 = "
                        "15 / 30 / 45 kt below 1000 ft, exceedance 1e-2 / 1e-3 / 1e-5 above 2000 ft)")
    g.add_argument("--seed", type=int, default=None, metavar="N",
                   help="the turbulence's random seed, an integer >= 0 (default 0)")


def add_attitude_options(p):
    """The attitude options of ``descent`` (with ``--dof 6`` only; docs/stability.md)."""
    g = p.add_argument_group("attitude (with --dof 6; docs/stability.md)")
    g.add_argument("--max-tilt", type=float, default=None, metavar="DEG",
                   help=f"stop the descent (attitude_diverged) when the tilt from the vertical reaches DEG, "
                        f"in (0, 90) (default {TILT_LIMIT_DEG:g}: the small-angle range of the flapping, "
                        "inflow and stage models; beyond it the numbers are outside the model)")
    g.add_argument("--stowed", choices=("free", "upright"), default=None,
                   help="the stowed fall before deployment: free (default: the stage a free rigid body "
                        "with its aerodynamics) or upright (translation only, the attitude held)")
    g.add_argument("--folded-drag-area", type=float, default=None, metavar="M2",
                   help="the folded rotor's drag area at the hub in the stowed fall, m^2 in [0, 10] "
                        "(default 0, as the translation-only fall)")


def stowed_phase(a):
    """(StowedPhase, max_tilt_deg) of the attitude options; UsageError naming what was typed."""
    import math

    from .simulation.six_dof_stowed import StowedPhase

    tilt = TILT_LIMIT_DEG if a.max_tilt is None else a.max_tilt
    if not (math.isfinite(tilt) and 0.0 < tilt < 90.0):
        raise UsageError(f"--max-tilt {a.max_tilt:g}: must lie in (0, 90) deg")
    area = 0.0 if a.folded_drag_area is None else a.folded_drag_area
    if not (math.isfinite(area) and 0.0 <= area <= 10.0):
        raise UsageError(f"--folded-drag-area {a.folded_drag_area:g}: must lie in [0, 10] m^2")
    return StowedPhase(a.stowed or "free", folded_drag_area_m2=area), tilt


def parse_gust(text, shape="pulse"):
    """The :class:`~autorotation.physics.gust.OneMinusCosineGust` of ``--gust`` TEXT; UsageError
    naming what was typed."""
    import math

    from .physics.gust import OneMinusCosineGust

    form = f"--gust {text}: expected AMPL@DIR[:LENGTH][@HEIGHT], e.g. 3@270:40@500 or 2@up"
    ampl, at, rest = text.partition("@")
    dirlen, _, height = rest.partition("@")
    direction, colon, length = dirlen.partition(":")
    try:
        ampl = float(ampl)
        direction = direction.strip().lower() if direction.strip().lower() in ("up", "down") else float(direction)
        length = float(length) if colon else GUST_DEFAULT_LENGTH_M
        height = float(height) if height else GUST_DEFAULT_HEIGHT_M
    except ValueError:
        raise UsageError(form) from None
    if not at:
        raise UsageError(form)
    if not (math.isfinite(ampl) and 0.0 < abs(ampl) <= 100.0):
        raise UsageError(f"--gust {text}: the amplitude must be a number with 0 < |AMPL| <= 100 m/s")
    if not isinstance(direction, str) and not (math.isfinite(direction) and 0.0 <= direction <= 360.0):
        raise UsageError(f"--gust {text}: the direction must lie in [0, 360] deg (where it blows from), or be up / down")
    if not (math.isfinite(length) and 0.0 < length <= 1e4):
        raise UsageError(f"--gust {text}: the length d_m must lie in (0, 1e4] m")
    if not (math.isfinite(height) and 0.0 <= height <= 2e5):
        raise UsageError(f"--gust {text}: the height must lie in [0, 2e5] m above the ground")
    return OneMinusCosineGust(ampl, direction, length, onset_height_m=height, shape=shape)


def disturbances(a, sc):
    """The gusts and turbulence of the flags (a tuple); UsageError naming what was typed."""
    import math

    gusts = [parse_gust(t, a.gust_shape) for t in (a.gust or [])]
    if a.seed is not None and a.turbulence is None:
        raise UsageError(f"--seed {a.seed} needs --turbulence light|moderate|severe")
    if a.turbulence is None:
        return tuple(gusts)
    seed = 0 if a.seed is None else a.seed
    if seed < 0:
        raise UsageError(f"--seed {seed}: must be an integer >= 0")
    from .physics.turbulence import DrydenTurbulence
    w = sc.wind
    if w is None or w.calm:
        wind_from = 270.0
    elif w.kind == "table":   # the u axis along the sounding's wind at 10 m
        u, v = (float(x) for x in w.velocity(10.0))
        wind_from = math.degrees(math.atan2(-u, -v)) % 360.0
    else:
        wind_from = w.direction_from_deg
    top = sc.h0_m + sc.rotor_height_m + 10.0
    return tuple(gusts) + (DrydenTurbulence(a.turbulence, seed, top, wind_from),)


def check_options(a):
    bad = [flag for flag, attr, on in UNSUPPORTED if on(getattr(a, attr, None))]
    if bad:
        raise UsageError(f"--dof 6 does not take {', '.join(bad)}: the 6-DOF model has the paper "
                         "inflow only (docs/stability.md, Assumptions)")


def run_descent(a, design, sc):
    from .simulation.six_dof_descent import simulate_six_dof_descent

    check_options(a)
    stowed, max_tilt = stowed_phase(a)
    sc = replace(sc, dof=6)
    dist = disturbances(a, sc)
    from .native.library import find_compiler
    # the compiled 6-DOF kernel where a C compiler is (built on first use, cached), else numpy with
    # the progress bar (the compiled path has none: it takes a fraction of a second once built);
    # gusts and turbulence run on the numpy model
    numpy_path = bool(dist) or find_compiler() is None
    bar = _progress_bar(sc.h0_m) if numpy_path else None
    try:
        res = simulate_six_dof_descent(design, sc, rtol=a.rtol, progress=bar and bar.progress,
                                       disturbances=dist, backend="numpy" if numpy_path else "auto",
                                       stowed=stowed, max_tilt_deg=max_tilt)
    finally:
        if bar:
            bar.close()
    s = res.summary
    if not s["attitude_diverged"]:
        check_result(res, a)   # the translation-only descent's checks and warnings (cli_output.py)
    else:
        warn(f"attitude_diverged: {s['attitude_diverged_reason']} at t = {s['attitude_diverged_time_s']:.2f} s, "
             f"h = {s['attitude_diverged_height_m']:.1f} m (x {s['attitude_diverged_x_m']:.1f} m, "
             f"y {s['attitude_diverged_y_m']:.1f} m): the descent stops there, outside the model's "
             "range; no touchdown is reported")
        if a.plot:   # the plot's panels and title are those of a descent to the ground
            warn(f"--plot {a.plot}: not written, the descent has no touchdown (the --csv has its rows)")
            a = argparse.Namespace(**{**vars(a), "plot": None})
    write_outputs(res, a)
    if a.json:
        print_summary(s, True, "")
        return 0
    print(f"descent ({s['integrator']}, {s['n_rhs_evaluations']} rate evaluations)")
    for k in KEYS + (RESPONSE_KEYS if dist else ()):
        v = s.get(k)
        print(f"  {k:32s} {'n/a' if v is None else format(v, '.4f'):>12s}")
    print(f"  {'attitude_diverged':32s} {str(s['attitude_diverged']).lower():>12s}")
    return 0


class _Bar:
    def __init__(self, tqdm, h0):
        self.bar, self.done = tqdm(total=round(h0), unit="m", desc="6-DOF descent", leave=False,
                                   file=sys.stderr), 0

    def progress(self, t, h):
        n = int(self.bar.total - max(h, 0.0))
        if n > self.done:
            self.bar.update(n - self.done)
            self.done = n

    def close(self):
        self.bar.close()


def _progress_bar(h0):
    """A tqdm bar of the height descended on stderr, when tqdm is installed and stderr a terminal."""
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return _Bar(tqdm, h0) if sys.stderr.isatty() else None
