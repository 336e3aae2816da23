"""The figures README.md and docs/*.md quote as results are the results files' (docs/results/*.json).

docs/studies.md's tables are rendered from those files (build_tools/render_studies_docs.py;
tests/test_studies.py checks the rendering), and docs/reproduction.md's table and stall-boundary
block are their scripts' output (tests/test_docs.py).  The prose elsewhere quotes results by
hand: :data:`CLAIMS` maps each such quotation -- a regular expression over one page, one capture
group per figure -- to the number of a results file it quotes.  A figure agrees when the results
file's value rounds to it: within half a unit of its last printed digit (``8.48`` for 8.4846,
``-2.767`` for -2.76699; a percentage or a difference the same way).  A quotation that is no longer
on its page fails too: a claim is edited with its page, never dropped silently.  Text and JSON
only (no simulation): the figures come from the committed full-size runs.

docs/wind.md's RocketPy table is checked against the RocketPy run itself
(tests/test_wind_rocketpy.py).  docs/stability.md, gusts.md, structure.md, closed_loop.md and
oblique.md quote stability.json, blade_structure.json, closed_loop_flare.json, ga_optimisation.json
and wind_drift.json (mapped below); their other figures are a command's output: a paragraph whose
figures were "re-run for this page" names its command, and closed_loop.md's benchmark tables name
their build_tools command (:func:`test_rerun_figures_name_their_command`,
:func:`test_script_tables_name_their_command`).  Not mapped: the benchmark tables (docs/speed.md,
fmi_benchmarks.md, the cost tables of inflow.md and wind.md: measurements of one run on a shared
machine, dated beside them).
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


def _results(study: str) -> dict:
    return json.loads((RESULTS / f"{study}.json").read_text())


def number(study: str, quantity: str, index: int | None = None):
    """The value (``ours``) of the report number ``quantity`` of docs/results/<study>.json; its
    element ``index`` if it is a list."""
    rows = [n for n in _results(study)["report"]["numbers"] if n["quantity"] == quantity]
    assert len(rows) == 1, f"{study}.json has {len(rows)} numbers named {quantity!r}"
    v = rows[0]["ours"]
    return v[index] if index is not None else v


def note(study: str, quantity: str, pattern: str) -> float:
    """A figure of the note of a report number (the notebooks write a number's companions there,
    from the same run): the first capture group of ``pattern``."""
    rows = [n for n in _results(study)["report"]["numbers"] if n["quantity"] == quantity]
    assert len(rows) == 1, f"{study}.json has {len(rows)} numbers named {quantity!r}"
    m = re.search(pattern, rows[0]["note"])
    assert m, f"{study}.json {quantity!r}: no {pattern!r} in its note {rows[0]['note']!r}"
    return float(m.group(1))


@dataclass(frozen=True)
class Claim:
    """``pattern`` (a regular expression over ``doc``, whitespace matching any run of spaces and
    line breaks) captures the figures that ``values`` (a callable: the results files' numbers, one
    per group) says they quote."""

    doc: str
    pattern: str
    values: object
    what: str


SB = lambda: number("stall_boundary", "stall boundary, ours")
# the momentum inflow's step flare: its own peak, the descent's largest a_v, the deployment peak [g]
MOMENTUM_PEAKS = lambda: (number("inflow_validation", "step flare, momentum", 1),
                          note("inflow_validation", "touchdown speed, momentum", r"largest a_v ([\d.]+) g"),
                          note("inflow_validation", "touchdown speed, momentum", r"at deployment ([\d.]+) g"))
V = lambda q, i=None: (lambda: number("verification", q, i))

CLAIMS = [
    # the stall boundary: one value, stall_boundary.json's 0.002 deg bisection
    Claim("README.md", r"the GA's -2\.8123 deg sits ([\d.]+) deg below the stall boundary \((-[\d.]+) deg",
          lambda: (SB() + 2.8123, SB()), "table 1's distance to the boundary, the boundary"),
    Claim("docs/cli.md", r"theta\* =\s+(-[\d.]+) deg in our model", lambda: (SB(),), "stall boundary"),
    Claim("docs/highlights.md", r"above theta = (-[\d.]+) deg \(bisected to 0\.002 deg", lambda: (SB(),), "stall boundary"),
    Claim("docs/highlights.md", r"the theta study's\s+0\.01 deg bisection gives (-[\d.]+), the inflow study's 0\.02 deg "
          r"bisection (-[\d.]+)\)",
          lambda: (number("theta_sweep", "stall boundary (blade stays fully stalled above)"),
                   number("inflow_validation", "stall boundary, paper")), "the coarser bisections"),
    Claim("docs/reproduction.md", r"ours is at (-[\d.]+) deg, ([\d.]+) deg above the midpoint of the paper's bracket",
          lambda: (SB(), number("stall_boundary", "shift onto the paper's boundary")), "stall boundary and its shift"),
    Claim("docs/inflow.md", r"`build_tools/stall_boundary\.py` puts it at (-[\d.]+) deg", lambda: (SB(),), "stall boundary"),
    Claim("docs/inflow.md", r"\): (-[\d.]+) deg with `paper`,\s+`momentum` and `johnson`",
          lambda: (number("inflow_validation", "stall boundary, paper"),), "the inflow study's boundary"),
    # the verification descent (table 1's design), the studies' 2 ms grid
    Claim("docs/reproduction.md", r"the second a_ang peak is ([\d.]+) rad/s2 and the second a_v peak\s+([\d.]+) m/s2",
          lambda: (V("second a_ang peak")(), V("second a_v peak")()), "second peaks on the 2 ms grid"),
    Claim("docs/reproduction.md", r"\*\*Touchdown speed ([\d.]+) vs 8\.24 m/s \(\+(\d+) %\)\*\*, CdR at the end ([\d.]+)",
          lambda: (V("touchdown speed")(), 100 * (V("touchdown speed")() / 8.24 - 1), V("CdR at the end")()),
          "touchdown speed, its excess over the paper's, CdR at the end"),
    Claim("docs/reproduction.md", r"the stalled span at the end (\d+) % vs 16 %", V("stalled span at the end"),
          "stalled span at the end"),
    Claim("docs/reproduction.md", r"\*\*The transition timing \((\d+) s vs 160 s", V("time between the a_v peaks"),
          "time between the peaks"),
    Claim("docs/reproduction.md", r"reaches its equilibrium \((\d+) rad/s\)", V("omega at touchdown"), "omega at touchdown"),
    Claim("docs/reproduction.md", r"\*\*First a_v peak ([\d.]+) vs 6\.9 m/s\^2", V("first a_v peak"), "first a_v peak"),
    Claim("docs/wind.md", r"takes [\d.]+ s against ([\d.]+) s in still air", V("touchdown time"), "still-air touchdown time"),
    # the flare
    Claim("docs/reproduction.md", r"\*\*The flare, ([\d.]+) vs 3\.89 m/s\.\*\*",
          lambda: (number("flare", "touchdown speed with the flare"),), "step flare touchdown"),
    Claim("docs/reproduction.md", r"With that\s+bug emulated our model gives ([\d.]+) m/s",
          lambda: (note("flare", "touchdown speed with the flare", r"bug emulated: ([\d.]+) m/s"),), "bug-emulated flare"),
    Claim("docs/reproduction.md", r"settles within 0\.2 s onto a new quasi-equilibrium at ([\d.]+) m/s\. The ([\d.]+) g",
          lambda: (number("flare", "touchdown speed with the flare"), number("flare", "peak deceleration of the flare")),
          "step flare touchdown and peak"),
    Claim("docs/reproduction.md", r"with the momentum inflow the same step peaks at ([\d.]+) g \(below that\s+descent's "
          r"largest a_v, ([\d.]+) g at the end of the stalled phase; its deployment peak is ([\d.]+) g\)",
          MOMENTUM_PEAKS,
          "the momentum step flare's own peak, the descent's largest a_v, its deployment peak"),
    Claim("docs/inflow.md", r"with `momentum` the flare peaks at ([\d.]+) g,\s+below the descent's own largest a_v, "
          r"([\d.]+) g at the end of the stalled phase; its deployment peak\s+is ([\d.]+) g\)",
          MOMENTUM_PEAKS,
          "as in reproduction.md"),
    Claim("docs/inflow.md", r"with `dynamic_inflow` the spike is back \(([\d.]+) g",
          lambda: (number("inflow_validation", "step flare, johnson+tip+ground+dynamic", 1),), "dynamic-inflow step peak"),
    Claim("docs/inflow.md", r"the deployment peak of a_v rises from ([\d.]+) to ([\d.]+) g \(`johnson` \+\s+tip loss \+ "
          r"ground effect\)",
          lambda: (note("inflow_validation", "touchdown speed, johnson+tip+ground", r"at deployment ([\d.]+) g"),
                   note("inflow_validation", "touchdown speed, johnson+tip+ground+dynamic", r"at deployment ([\d.]+) g")),
          "deployment peak without and with the dynamic inflow"),
    Claim("docs/inflow.md", r"the touchdown speed is unchanged\s+\(([\d.]+) m/s\)",
          lambda: (number("inflow_validation", "touchdown speed, johnson+tip+ground+dynamic"),), "dynamic-inflow touchdown"),
    Claim("docs/inflow.md", r"\| paper \| 0\.000 \(([\d.]+)\) m/s, ([\d.]+) g,",
          lambda: (number("optimal_flare", "touchdown speed, optimal flare (replayed)"),
                   number("optimal_flare", "peak deceleration, optimal flare (replayed)")), "optimal flare, paper inflow"),
    Claim("docs/inflow.md", r"\| momentum \| 0\.000 \([\d.]+\) m/s, ([\d.]+) g,",
          lambda: (number("inflow_validation", "optimal flare, momentum", 1),), "optimal flare peak, momentum"),
    Claim("docs/inflow.md", r"\| johnson \+ tip loss \+ ground effect \| 0\.000 \([\d.]+\) m/s, ([\d.]+) g, [\d.]+ s \| "
          r"0\.000 \([\d.]+\) m/s, ([\d.]+) g,",
          lambda: (number("inflow_validation", "optimal flare, johnson+tip+ground", 1),
                   number("inflow_validation", "optimal flare, johnson+tip+ground+dynamic", 1)),
          "optimal flare peaks, johnson + options, quasi-steady and dynamic"),
    Claim("docs/flare.md", r"the optimum also lands at 0 m/s, with a\s+peak of ([\d.]+) g",
          lambda: (number("inflow_validation", "optimal flare, momentum", 1),), "optimal flare peak, momentum"),
    Claim("docs/flare.md", r"That model's step flare peaks at only\s+([\d.]+) g \(([\d.]+) m/s\)",
          lambda: (number("inflow_validation", "step flare, momentum", 1), number("inflow_validation", "step flare, momentum", 0)),
          "momentum step flare"),
    Claim("docs/flare.md", r"\| rate limit \[deg/s\] \| 30 \|[^\n]*\n[^\n]*\n[^\n]*\n\| touchdown, replay \[m/s\] \| ([\d.]+) \|",
          lambda: (number("optimal_flare", "touchdown speed, optimal flare (replayed)"),), "optimal flare replay"),
    # the blades, the GA
    Claim("docs/reproduction.md", r"N_b = 5 at theta = -2\.8123 deg stays\s+fully stalled \(([\d.]+) m/s\)",
          lambda: (number("blades_sweep", "touchdown speed, theta = -2.8123 deg, N_b = 5"),), "N_b 5 stalled"),
    Claim("docs/highlights.md", r"-2\.808 deg, landing at ([\d.]+) m/s from 3000 and 6000 m",
          lambda: (number("ga_optimisation", "our optimum from 3000 m at dtheta +0 deg"),), "GA optimum"),
    Claim("docs/highlights.md", r"the paper's table 1 design gives ([\d.]+) m/s in our model",
          lambda: (number("ga_optimisation", "touchdown speed of table 1's design"),), "table 1's touchdown"),
    Claim("docs/highlights.md", r"finds N_b (\d), R ([\d.]+) m, c ([\d.]+) m,\s+theta (-[\d.]+) deg at [\d.]+ m/s "
          r"\(([\d.]+) m/s worst case; seed 2: the same design, J \+([\d.]+) %",
          lambda: (number("ga_optimisation", "structural-mass GA optimum N_b"),
                   number("ga_optimisation", "structural-mass GA optimum R [m]"),
                   number("ga_optimisation", "structural-mass GA optimum c [m]"),
                   number("ga_optimisation", "structural-mass GA optimum theta [deg]"),
                   number("ga_optimisation", "structural-mass GA optimum: objective J"),
                   note("ga_optimisation", "structural-mass GA optimum: objective J", r"seed 2: \+([\d.]+) %")),
          "structural GA optimum"),
    # the inflow band of the two optima
    Claim("README.md", r"the GA design lands at ([\d.]+)-([\d.]+) m/s, the robust optimum at ([\d.]+)-([\d.]+) m/s",
          lambda: (*number("inflow_validation", "touchdown speed band over the validated inflow models, GA design"),
                   *number("inflow_validation", "touchdown speed band over the validated inflow models, robust optimum")),
          "the inflow bands"),
    Claim("docs/reproduction.md", r"the GA design lands at ([\d.]+)-([\d.]+) m/s and the robust optimum of\s+"
          r"docs/results/robust_design\.json \(which is trained on that model-form uncertainty\) at ([\d.]+)-([\d.]+) m/s",
          lambda: (*number("inflow_validation", "touchdown speed band over the validated inflow models, GA design"),
                   *number("inflow_validation", "touchdown speed band over the validated inflow models, robust optimum")),
          "the inflow bands"),
    # the momentum inflow lands as the paper inflow does
    Claim("README.md", r"with the thesis atmosphere it lands at ([\d.]+) m/s, as the paper inflow does",
          lambda: (number("inflow_validation", "touchdown speed, momentum"),), "momentum touchdown"),
    # the wind
    Claim("docs/wind.md", r"the stage catches up with a constant\s+10 m/s wind \(95 % of it\) only after (\d+) s and its "
          r"drift \((\d+) m\) is (\d+) % short of\s+w x \(t_touchdown - t_deploy\) = (\d+) m",
          lambda: (lambda c: (c[3], c[0], 100 * (1 - c[0] / c[2]), c[2]))(
              number("wind_drift", "GA optimum (paper table 1), constant 10 m/s: drift, touchdown time, "
                                   "w (t_touchdown - t_deploy), time to 95 % of the wind's speed")),
          "constant-wind catch-up, drift, shortfall, air travel"),
    Claim("docs/wind.md", r"The descent in that wind takes ([\d.]+) s against",
          lambda: (number("wind_drift", "GA optimum (paper table 1), constant 10 m/s: drift, touchdown time, "
                                        "w (t_touchdown - t_deploy), time to 95 % of the wind's speed", 1),),
          "constant-wind touchdown time"),
    Claim("docs/wind.md", r"at 12 m/s \(power law\) the GA rotor drifts ([\d.]+) km in (\d+) s, a parachute\s+sized for the "
          r"paper's 5\.95 m/s goal ([\d.]+) km in (\d+) s; the 2-sigma footprint ellipses \(2000 samples\)\s+are ([\d.]+) x "
          r"([\d.]+) km \(rotor\) and ([\d.]+) x ([\d.]+) km \(parachute\); (\d+) % of the rotor's landings and (\d+) % of the"
          r"\s+parachute's fall within 1 km of their mean landing point\. A canopy sized for the rotor's own\s+still-air "
          r"([\d.]+) m/s \(the same samples\) spreads ([\d.]+) x ([\d.]+) km \((\d+) % within 1 km\)",
          lambda: (lambda r, c, er, ec, eo: (r[0] / 1e3, r[1], c[0] / 1e3, c[1], er[0] / 1e3, er[1] / 1e3, ec[0] / 1e3,
                                             ec[1] / 1e3, 100 * er[2], 100 * ec[2], number("verification", "touchdown speed"),
                                             eo[0] / 1e3, eo[1] / 1e3, 100 * eo[2]))(
              number("wind_drift", "GA optimum (paper table 1): drift at 12 m/s (power law), time in the air"),
              number("wind_drift", "parachute: drift at 12 m/s (power law), time in the air"),
              number("wind_drift", "GA optimum (paper table 1): 2-sigma ellipse semi-axes, P(within 1000 m)"),
              number("wind_drift", "parachute: 2-sigma ellipse semi-axes, P(within 1000 m)"),
              number("wind_drift", "parachute for the rotor's 8.48 m/s: 2-sigma ellipse semi-axes, P(within 1000 m)")),
          "the wind study's drift, time in the air, footprints"),
    # the drogue + main of the footprint (issue 29 item 5: a two-stage canopy in the parachute batch)
    Claim("docs/wind.md", r"main of a drogue \+ main \(a ([\d.]+) m\^2 drogue for 20 m/s\s+opened at deployment, the main at "
          r"300 m\) drifts ([\d.]+) km in (\d+) s at 12 m/s and spreads\s+([\d.]+) x ([\d.]+) km \((\d+) % within 1 km\): "
          r"less than the rotor, because it spends (\d+) s in the air\s+against the rotor's (\d+) s and the single canopy's (\d+) s",
          lambda: (lambda s0, d, e, r, c: (s0[0], d[0] / 1e3, d[1], e[0] / 1e3, e[1] / 1e3, 100 * e[2], d[1], r[1], c[1]))(
              number("wind_drift", "drogue + main: drogue S0, its C_D S, main S0 (the goal canopy), main height, speed at "
                                   "the main's opening (still air), mass under them"),
              number("wind_drift", "drogue + main: drift at 12 m/s (power law), time in the air"),
              number("wind_drift", "drogue + main: 2-sigma ellipse semi-axes, P(within 1000 m)"),
              number("wind_drift", "GA optimum (paper table 1): drift at 12 m/s (power law), time in the air"),
              number("wind_drift", "parachute: drift at 12 m/s (power law), time in the air")),
          "the drogue + main's drift, time in the air and footprint"),
    Claim("docs/wind.md", r"lands with a large horizontal ground speed \(([\d.]+) m/s at 10 m/s at\s+10 m, ([\d.]+) m/s at "
          r"12 m/s\)",
          lambda: (lambda v: (v[-2], v[-1]))(
              number("wind_drift", "GA optimum (paper table 1): touchdown speed across (horizontal, over the ground) at "
                                   "0, 2, 4, 6, 8, 10, 12 m/s (power law)")), "horizontal touchdown speeds"),
]


# the 6-DOF stability study (studies/stability.ipynb; docs/results/stability.json)
ST = lambda q, i=None: number("stability", q, i)
T2 = lambda q: math.log(2.0) / ST(q, 0)                                      # time to double [s]
ZETA = lambda q: -ST(q, 0) / math.hypot(ST(q, 0), ST(q, 1))                  # damping ratio
LAM = "least-damped mode, Re / Im of lambda"
BAL = "ballast at the base on the stability boundary"
TRIM = "on the ballast boundary: descent speed, tip Mach number"
STABLE_POINTS = lambda m: number("stability", f"map {m}: stable points with tip Mach <= 0.8, most negative max Re", 0)
GUST = "table 1 as designed, 1-cosine 2 m/s from 270 deg: max tilt, max |q|, blade-strike margin"
GUST_UP = "table 1 as designed, 1-cosine 2 m/s up: max tilt, max |q|, blade-strike margin"
TURB = "table 1 as designed, Dryden moderate, seed 1: max tilt, max |q|, blade-strike margin"
MS = "most stable: 60 kg ballast, K_beta 500 N m/rad, "
MS_GUST, MS_UP, MS_TURB = (MS + d + ": max tilt, max |q|, blade-strike margin"
                           for d in ("1-cosine 2 m/s from 270 deg", "1-cosine 2 m/s up", "Dryden moderate, seed 1"))
TO15 = lambda q: note("stability", q, r"15 deg at ([\d.]+) s")
LANDING = "landing from the hand-over: drift translation-only / 6-DOF"
ACROSS = "horizontal touchdown speed translation-only / 6-DOF"


def _design_row(name):
    """lambda, its imaginary part, damping ratio, time to double, the ballast boundary, its
    descent speed and tip Mach number of one design of stability.md's "Which designs" table."""
    return lambda: (ST(f"{name}: {LAM}", 0), ST(f"{name}: {LAM}", 1), ZETA(f"{name}: {LAM}"), T2(f"{name}: {LAM}"),
                    ST(f"{name}: {BAL}"), ST(f"{name} {TRIM}", 0), ST(f"{name} {TRIM}", 1))


# (page, the table row's or sentence's pattern, ..., the quantity)
ROW = r"\| \*\*unstable\*\* \| drift / pendulum \| \+([\d.]+) \+- ([\d.]+)i \| (-[\d.]+) \| ([\d.]+) s \| ([\d.]+) kg "
CLAIMS += [
    Claim("docs/stability.md", r"\| table 1 \(the paper's GA optimum\) \| thesis " + ROW +
          r"\(then [\d.]+ kg descending at ([\d.]+) m/s, [\d.]+ rad/s, tip Mach ([\d.]+)\) \|",
          _design_row("table 1 (paper's GA optimum)"), "table 1's modes, ballast boundary and its trim"),
    Claim("docs/stability.md", r"\| our GA optimum \(N_b 5, R 2\.597 m, c 0\.1498 m, theta -2\.808 deg\) \| thesis " + ROW +
          r"\(then [\d.]+ kg at ([\d.]+) m/s, tip Mach ([\d.]+)\) \|", _design_row("our GA optimum"),
          "our GA optimum's modes, ballast boundary and its trim"),
    Claim("docs/stability.md", r"\| robust optimum \(5, 2\.946 m, 0\.2748 m, -3\.203 deg\) \| structural " + ROW +
          r"\(then [\d.]+ kg at ([\d.]+) m/s, tip Mach ([\d.]+)\) \|", _design_row("robust optimum"),
          "the robust optimum's modes, ballast boundary and its trim"),
    Claim("docs/stability.md", r"\| structural optimum \(7, 2\.967 m, 0\.190 m, -2\.803 deg\) \| structural \| "
          r"\*\*unstable\*\* \| drift / pendulum \| \+([\d.]+) \+- ([\d.]+)i \| (-[\d.]+) \| ([\d.]+) s \| none up to 300 kg \|",
          lambda: (ST(f"structural optimum: {LAM}", 0), ST(f"structural optimum: {LAM}", 1),
                   ZETA(f"structural optimum: {LAM}"), T2(f"structural optimum: {LAM}")), "the structural optimum's modes"),
    Claim("docs/stability.md", r"\| table 1 \(the paper's GA optimum; thesis masses\) \| \(none\) \| [^|]+\| drift / pendulum "
          r"divergence, lambda = \+([\d.]+) \+- ([\d.]+)i \| ([\d.]+) s \|",
          lambda: (ST(f"table 1 (paper's GA optimum): {LAM}", 0), ST(f"table 1 (paper's GA optimum): {LAM}", 1),
                   T2(f"table 1 (paper's GA optimum): {LAM}")), "first answers: table 1 (the CLI's figures)"),
    Claim("docs/stability.md", r"neutral at ([\d.]+) kg \(period", lambda: (ST(f"table 1 (paper's GA optimum): {BAL}"),),
          "table 1's ballast boundary"),
    Claim("docs/stability.md", r"\(8\.52 m/s\s+as designed, ([\d.]+) m/s at the ([\d.]+) kg boundary, [\d.]+ m/s at 60 kg\) "
          r"and with it the rotor speed\s+and the blade tip Mach number \(([\d.]+) as designed, ([\d.]+) at the boundary",
          lambda: (ST(f"table 1 (paper's GA optimum) {TRIM}", 0), ST(f"table 1 (paper's GA optimum): {BAL}"),
                   note("stability", f"table 1 (paper's GA optimum) {TRIM}", r"tip Mach ([\d.]+)"),
                   ST(f"table 1 (paper's GA optimum) {TRIM}", 1)), "the price of the ballast"),
    Claim("docs/stability.md", r"of\s+the stable points, (\d+) of the ballast x K_beta map, (\d+) of N_b x ballast, (\d+) of "
          r"theta x ballast, (\d+)\s+of ballast x C_N_alpha, (\d+) of ballast x hub height, (\d+) of delta_3 x ballast and "
          r"(\d+) of R x ballast lie\s+inside it",
          lambda: tuple(STABLE_POINTS(m) for m in ("ballast_x_spring", "nb_x_ballast", "theta_x_ballast", "ballast_x_cn_alpha",
                                                   "ballast_x_hub", "delta3_x_ballast", "radius_x_ballast")),
          "stable points inside the tip-Mach range, per map"),
    Claim("docs/stability.md", r"the most stable point of the ballast x K_beta map inside the model's tip-Mach range "
          r"\((\d+) stable points\) is 60 kg with 500 N m/rad \((-[\d.]+) \+-",
          lambda: (STABLE_POINTS("ballast_x_spring"),
                   number("stability", "map ballast_x_spring: stable points with tip Mach <= 0.8, most negative max Re", 1)),
          "the most stable point of the ballast x K_beta map"),
    Claim("docs/stability.md", r"trim tilts \(([\d.]+)e-3 deg at 100 m, ([\d.]+)e-3 deg at 20 m\)[^.]*\. The weak pendulum "
          r"oscillation that remains once the divergence is gone changes by up\s+to ([\d.]+) \(100 m\) and ([\d.]+) 1/s \(20 m\)",
          lambda: (1e3 * note("stability", "power-law wind 10 m/s at 10 m, trim at 100 m: max change of max Re over the "
                                            "ballast x hub map", r"tilt ([\d.e+-]+) deg"),
                   1e3 * note("stability", "power-law wind 10 m/s at 10 m, trim at 20 m: max change of max Re over the "
                                            "ballast x hub map", r"tilt ([\d.e+-]+) deg"),
                   ST("power-law wind 10 m/s at 10 m, trim at 100 m: max change of max Re over the ballast x hub map"),
                   ST("power-law wind 10 m/s at 10 m, trim at 20 m: max change of max Re over the ballast x hub map")),
          "the frozen power-law wind: trim tilt, change of max Re"),
    Claim("docs/stability.md", r"tips table 1 as designed to\s+15 deg in ([\d.]+) s and moderate Dryden turbulence \(seed 1\) in "
          r"([\d.]+) s;[^;]*takes the same gust with ([\d.]+) deg of tilt and lands upright,\s+and in the turbulence tilts to "
          r"([\d.]+) deg by the ground; a vertical gust tilts neither\. The blade-strike\s+margin stays above ([\d.]+) deg",
          lambda: (TO15(GUST), TO15(TURB), ST(MS_GUST, 0), ST(MS_TURB, 0),
                   min(ST(q, 2) for q in (GUST, GUST_UP, TURB, MS_GUST, MS_UP, MS_TURB))), "gust responses"),
    Claim("docs/stability.md", r"handed over at 140 s \([\d.]+ m, 2524 m east\) to the stable K_beta 3000 N m/rad, "
          r"theta \+2 deg configuration, the 6-DOF stage lands (\d+) m east at "
          r"([\d.]+) m/s across and\s+[\d.]+ m/s down \(max tilt ([\d.]+) deg\), the translation-only one (\d+) m east at "
          r"([\d.]+) m/s across",
          lambda: (ST(LANDING, 1), ST(ACROSS, 1),
                   note("stability", ACROSS, r"max tilt ([\d.]+) deg"), ST(LANDING, 0), ST(ACROSS, 0)),
          "the hand-over landing"),
    Claim("docs/stability.md", r"doubling in ([\d.]+)-([\d.]+) s \(with the radial drag in the blade elements",
          lambda: (lambda t: (min(t), max(t)))([T2(f"{d}: {LAM}") for d in ("table 1 (paper's GA optimum)", "our GA optimum",
                                                                              "robust optimum", "structural optimum")]),
          "the designs' doubling times"),
    Claim("docs/stability.md", r"or (\d+) kg without a spring \(our GA optimum (\d+) kg,\s+the robust optimum (\d+) kg",
          lambda: (ST(f"table 1 (paper's GA optimum): {BAL}"), ST(f"our GA optimum: {BAL}"), ST(f"robust optimum: {BAL}")),
          "the answer's ballasts"),
    # gusts.md's table of the merged model (the same runs)
    *[Claim("docs/gusts.md", r"\| " + cfg + r" \| " + dist + r" \| ([\d.]+) \| " + to15 +
            r" \| [\d.]+ / ([\d.]+) \| [^|]+\| [^|]+\| [^|]+\| ([\d.]+) \|",
            (lambda q: lambda: tuple(ST(q)))(q), f"gust table: {q}")
      for cfg, dist, to15, q in (
          (r"GA \(table 1\)", "2 m/s from 270", r"[\d.]+", GUST),
          (r"GA \(table 1\)", "2 m/s up", r"not in the window \(25 s\)", GUST_UP),
          (r"GA \(table 1\)", "moderate turbulence, seed 1", r"[\d.]+", TURB),
          (r"GA \+ 60 kg ballast, K_beta 500 N m/rad", "2 m/s from 270", r"not reached \([\d.]+ s, ground\)", MS_GUST),
          (r"GA \+ 60 kg ballast, K_beta 500 N m/rad", "2 m/s up", r"not reached \([\d.]+ s, ground\)", MS_UP),
          (r"GA \+ 60 kg ballast, K_beta 500 N m/rad", "moderate turbulence, seed 1", r"not reached \([\d.]+ s, ground\)",
           MS_TURB))],
    Claim("docs/gusts.md", r"\| GA \(table 1\) \| 2 m/s from 270 \| [\d.]+ \| ([\d.]+) \|[^\n]*\n\| GA \(table 1\) \| 2 m/s up "
          r"\|[^\n]*\n\| GA \(table 1\) \| moderate turbulence, seed 1 \| [\d.]+ \| ([\d.]+) \|",
          lambda: (TO15(GUST), TO15(TURB)), "gust table: times to 15 deg"),
    Claim("docs/gusts.md", r"The horizontal gust tips the GA design over in ([\d.]+) s \(its divergence \+([\d.]+) 1/s\), "
          r"turbulence in\s+([\d.]+) s;",
          lambda: (TO15(GUST), ST(f"table 1 (paper's GA optimum): {LAM}", 0), TO15(TURB)), "gust times, divergence"),
    Claim("docs/gusts.md", r"model's tip-Mach range, 60 kg at the base with K_beta 500 N m/rad \((-[\d.]+) \+- ",
          lambda: (number("stability", "map ballast_x_spring: stable points with tip Mach <= 0.8, most negative max Re", 1),),
          "the most stable point's max Re"),
    # closed_loop.md's notebook table (docs/results/closed_loop_flare.json)
    *[Claim("docs/closed_loop.md", r"\| " + law + r" \| ([\d.]+) / \*?\*?([\d.]+)\*?\*? / ([\d.]+), ([\d.]+) \| [\d.]+ / "
            r"\*?\*?([\d.]+)\*?\*? / ([\d.]+), ([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|",
            (lambda k: lambda: (*number("closed_loop_flare", f"{k}: touchdown p50, p95, p99"),
                                number("closed_loop_flare", f"{k}: peak g p99, P(v > 3 m/s), P(g > limit)", 0),
                                *number("closed_loop_flare", f"{k}, inflow model drawn: touchdown p95, p99, g p99"),
                                *(note("closed_loop_flare", f"{k}, inflow model drawn: touchdown p95, p99, g p99",
                                       m + r" ([\d.]+)") for m in ("paper", "momentum", "johnson"))))(k),
            f"closed-loop Monte Carlo: {k}")
      for law, k in (("tracking", "tracking"), ("decel", "decel"), (r"\*\*adaptive\*\*", "adaptive"))],
    Claim("docs/closed_loop.md", r"the adaptive law meets issue 28's target: p95 ([\d.]+) m/s \(tracking\s+([\d.]+) m/s\), "
          r"p99 ([\d.]+) m/s, p99 peak g ([\d.]+) under the 2\.24 g limit[^(]*\(tracking\s+[\d.]+ %\)\. It is also the best "
          r"law of the nominal set \(p95 ([\d.]+) against the tracking law's ([\d.]+) m/s\),\s+at a slightly higher peak g "
          r"\(p99 ([\d.]+) against ([\d.]+)\)",
          lambda: (*number("closed_loop_flare", "adaptive, inflow model drawn: touchdown p95, p99, g p99")[:1],
                   number("closed_loop_flare", "tracking, inflow model drawn: touchdown p95, p99, g p99", 0),
                   *number("closed_loop_flare", "adaptive, inflow model drawn: touchdown p95, p99, g p99")[1:],
                   number("closed_loop_flare", "adaptive: touchdown p50, p95, p99", 1),
                   number("closed_loop_flare", "tracking: touchdown p50, p95, p99", 1),
                   number("closed_loop_flare", "adaptive: peak g p99, P(v > 3 m/s), P(g > limit)", 0),
                   number("closed_loop_flare", "tracking: peak g p99, P(v > 3 m/s), P(g > limit)", 0)),
          "the adaptive law against the target"),
    *[Claim("docs/closed_loop.md", r"\| " + k + r" \| [\d.]+ / [\d.]+ / [\d.]+ / [\d.]+ / [\d.]+ \| ([\d.]+) \| ([\d.]+) \|",
            (lambda k: lambda: (number("closed_loop_flare", f"{k}: largest sensor grade with p95 <= 1 m/s", 0),
                                number("closed_loop_flare", f"{k}: largest sensor grade with p95 <= 2 m/s", 0)))(k),
            f"sensor grades: {k}") for k in ("tracking", "adaptive")],
]


# docs/structure.md: docs/results/blade_structure.json (no report numbers: its fields by path)
def blade(*path):
    """The field of docs/results/blade_structure.json at ``path`` (keys and list indices)."""
    v = json.loads((RESULTS / "blade_structure.json").read_text())
    for k in path:
        v = v[k]
    return v


def margins(*path) -> dict:
    return {c["name"]: c["margin"] for c in blade(*path, "structure_checks")}


def scan_row(lamina: str, foam: str, t_mm: int) -> dict:
    rows = [r for r in blade("scan", "scan") if r["spar_lamina"] == lamina and r["core_foam"] == foam
            and abs(r["spar_thickness_m"] - t_mm * 1e-3) < 1e-9]
    assert len(rows) == 1, (lamina, foam, t_mm, len(rows))
    return rows[0]


OLD = ("scan", "old_section")
CLAIMS += [
    Claim("docs/structure.md", r"Same mass as before \(([\d.]+) kg of blades, ([\d.]+) m/s, a_max ([\d.]+) m/s\^2, "
          r"Omega_max ([\d.]+) rad/s\)",
          lambda: (blade(*OLD, "blade_mass_kg"), blade(*OLD, "touchdown_speed_m_s"), blade(*OLD, "max_decel_m_s2"),
                   blade(*OLD, "omega_max_rad_s")), "issue 18's optimum under the checks: its descent"),
    Claim("docs/structure.md", r"\| face_compression \| deployment \| (-[\d.]+) \|\s+\| root_tension \| autorotation \| "
          r"\+([\d.]+) \|\s+\| face_wrinkling \| deployment \| \*\*(-[\d.]+)\*\* \|\s+\| skin_shear \| deployment \| "
          r"\+([\d.]+) \|\s+\| chordwise_cg \| section \| (-[\d.]+) \(CG at 0\.48 c\) \|\s+\| tip_deflection \| "
          r"deployment \| \*\*(-[\d.]+)\*\* \([^)]*\) \|\s+\| flap_frequency \| autorotation \| \+([\d.]+) \|\s+"
          r"\| torsion_frequency \| autorotation \| \+([\d.]+) \|",
          lambda: tuple(margins(*OLD)[k] for k in ("face_compression", "root_tension", "face_wrinkling", "skin_shear",
                                                   "chordwise_cg", "tip_deflection", "flap_frequency", "torsion_frequency")),
          "issue 18's optimum under the checks: the margins"),
    *[Claim("docs/structure.md", r"\| \*?\*?" + name + r"\*?\*? \| \*?\*?" + foam_txt + r" WF\*?\*? \| \*?\*?" + str(t)
            + r"\*?\*? \| \*?\*?([\d.]+)\*?\*? \| \*?\*?([\d.]+)\*?\*? \| \*?\*?" + r"[a-z_]+",
            (lambda la, fo, t: lambda: (scan_row(la, fo, t)["chord_m"], scan_row(la, fo, t)["blade_mass_kg"]))(lamina, foam, t),
            f"scan row {lamina} {foam} {t} mm")
      for name, lamina, foam_txt, foam, t in (
          ("E-glass", "e_glass", "51", "51WF", 3), ("E-glass", "e_glass", "71", "71WF", 4), ("carbon", "carbon", "51", "51WF", 2),
          ("carbon", "carbon", "51", "51WF", 4), ("carbon", "carbon", "71", "71WF", 3), ("carbon", "carbon", "71", "71WF", 4),
          ("carbon", "carbon", "71", "71WF", 6), ("carbon", "carbon", "110", "110WF", 3), ("carbon", "carbon", "110", "110WF", 4))],
    Claim("docs/structure.md", r"the heavier rotor lands at ([\d.]+) m/s \(not [\d.]+\), its deployment peak falls to "
          r"([\d.]+) m/s\^2,\s+and every check passes \(smallest margins: chordwise_cg \+([\d.]+), set by the slug; "
          r"face_wrinkling \+([\d.]+);\s+web_shear \+([\d.]+); tip_deflection \+([\d.]+)\)",
          lambda: (blade("scan", "lightest_descent", "touchdown_speed_m_s"), blade("scan", "lightest_descent", "max_decel_m_s2"),
                   *(margins("scan", "lightest_descent")[k] for k in ("chordwise_cg", "face_wrinkling", "web_shear",
                                                                      "tip_deflection"))),
          "the lightest feasible section's own descent"),
    Claim("docs/structure.md", r"Its optimum: \*\*N_b (\d), R ([\d.]+) m, c ([\d.]+) m, theta (-[\d.]+) deg\*\*, J\s+"
          r"([\d.]+) m/s, ([\d.]+) m/s from 3000 m \(rtol 1e-5\), every check passing; the binding one is face wrinkling\s+"
          r"\(\+([\d.]+)\)\.\s+\*\*Rotor mass\*\*: blades ([\d.]+) kg \+ mechanism ([\d.]+) kg = ([\d.]+) kg; the thesis "
          r"model at the\s+same N_b and R gives ([\d.]+) \+",
          lambda: (*blade("ga", "x"), blade("ga", "J"), blade("ga", "touchdown_speed_m_s"), blade("ga", "checks", "face_wrinkling"),
                   blade("ga", "blade_mass_kg"), blade("ga", "mechanism_mass_kg"),
                   blade("ga", "blade_mass_kg") + blade("ga", "mechanism_mass_kg"), blade("ga", "thesis_blade_mass_kg")),
          "the structural GA's quick optimum"),
    Claim("docs/structure.md", r"agrees: N_b (\d), R ([\d.]+) m, c ([\d.]+) m, theta\s+(-[\d.]+) deg, J ([\d.]+) m/s "
          r"\(seed 2: the same design, J \+([\d.]+) %\), ([\d.]+) kg total with ([\d.]+) kg of blades",
          lambda: (number("ga_optimisation", "structural-mass GA optimum N_b"),
                   number("ga_optimisation", "structural-mass GA optimum R [m]"),
                   number("ga_optimisation", "structural-mass GA optimum c [m]"),
                   number("ga_optimisation", "structural-mass GA optimum theta [deg]"),
                   number("ga_optimisation", "structural-mass GA optimum: objective J"),
                   note("ga_optimisation", "structural-mass GA optimum: objective J", r"seed 2: \+([\d.]+) %"),
                   *number("ga_optimisation", "structural-mass GA optimum: total mass / blade mass")),
          "the ga_optimisation notebook's structural optimum"),
]


# docs/oblique.md: the GA design's descent in the 1/7 power-law wind of 10 m/s (docs/results/wind_drift.json)
CLAIMS += [
    Claim("docs/oblique.md", r"power-law wind of 10 m/s at 10 m: ([\d.]+) s, [\d.]+ m/s down and ([\d.]+) m/s across at touchdown",
          lambda: (number("wind_drift", "GA optimum (paper table 1): time in the air at 0, 2, 4, 6, 8, 10, 12 m/s (power law)", 5),
                   number("wind_drift", "GA optimum (paper table 1): touchdown speed across (horizontal, over the ground) at "
                                        "0, 2, 4, 6, 8, 10, 12 m/s (power law)", 5)),
          "the descent in the power-law wind with the radial drag"),
    Claim("docs/oblique.md", r"as in still air:\s+[\d.]+ s instead of ([\d.]+) s\)",
          lambda: (number("wind_drift", "GA optimum (paper table 1): time in the air at 0, 2, 4, 6, 8, 10, 12 m/s "
                                              "(power law)", 0)), "still-air time in the air (the second figure)"),
]


def decimals(printed: str) -> int:
    return len(printed.split(".")[1]) if "." in printed else 0


def test_every_claim_is_on_its_page_once():
    """Each quotation is found exactly once: a page edited without its claim fails here."""
    for c in CLAIMS:
        text = (ROOT / c.doc).read_text()
        found = re.findall(c.pattern.replace(" ", r"\s+"), text)
        assert len(found) == 1, f"{c.doc}: {len(found)} matches for the claim {c.what!r} ({c.pattern!r})"


@pytest.mark.parametrize("claim", CLAIMS, ids=[f"{c.doc.split('/')[-1]}:{c.what}" for c in CLAIMS])
def test_claim_rounds_from_its_results_file(claim):
    """Every figure of the claim is its results file's value to the printed precision."""
    text = (ROOT / claim.doc).read_text()
    m = re.search(claim.pattern.replace(" ", r"\s+"), text)
    assert m, f"{claim.doc}: the claim {claim.what!r} is not on the page"
    values = claim.values()
    values = tuple(values) if isinstance(values, (list, tuple)) else (values,)
    assert len(values) == len(m.groups()), (claim.what, m.groups(), values)
    for printed, value in zip(m.groups(), values):
        tol = 0.5 * 10.0 ** -decimals(printed) + 1e-9
        assert abs(float(printed) - float(value)) <= tol, (
            f"{claim.doc} quotes {printed} for {claim.what!r}; the results file gives {value!r} "
            f"(tolerance {tol:g})")


def test_a_quotation_that_drifts_fails():
    """The rule can fail: the stall boundary one digit off, or a figure from another grid."""
    tol = lambda printed: 0.5 * 10.0 ** -decimals(printed) + 1e-9
    assert abs(float("-2.766") - SB()) > tol("-2.766")      # the theta study's coarser bisection
    assert abs(float("14.14") - V("second a_ang peak")()) > tol("14.14")   # the 0.05 s grid's peak


def test_the_retired_figures_are_gone():
    """The figures a referee found wrong (issue 29's list) are quoted nowhere any more."""
    pages = {p: p.read_text() for p in [ROOT / "README.md", *(ROOT / "docs").glob("*.md")]}
    for wrong in ("-2.850 deg", "5073 m (toolchain notes)", "0.66 g, the deployment peak", "14.14 rad/s2",
                  "the studies (docs/studies.md) use these numbers", "17.9 m/s at 12 m/s", "246.6 s",
                  # the 6-DOF pages' figures from before the radial drag in the blade elements
                  "+0.2352", "73.65 kg", "69.42 kg", "0.23525", "+0.2398", "+0.3631", "**9.05 s**",
                  "1720.6 m instead of 1565.8 m"):
        hits = [p.name for p, t in pages.items() if wrong in " ".join(t.split())]
        assert not hits, f"{wrong!r} is still quoted in {hits}"


# Figures with no results file: a paragraph that says its figures were "re-run for this page" names
# the command that produces them; closed_loop.md's benchmark tables name their build_tools command.
RERUN_PAGES = ("docs/stability.md", "docs/gusts.md", "docs/oblique.md")
COMMAND = re.compile(r"`(autorotation [a-z-]+|python |\.venv/bin/python |MapEvaluator|boundary\()")
SCRIPT_TABLES = [  # (page, the words before the table, the command the same paragraph names)
    ("docs/closed_loop.md", "**Monte Carlo, nominal sensors, servo and dispersions** (10,000 samples",
     "benchmark_closed_loop.py speed --samples 10000"),
    ("docs/closed_loop.md", "**The error budget of the tracking law, one source at a time**",
     "benchmark_closed_loop.py sources --samples 1000"),
    ("docs/closed_loop.md", "**Sensor grade** (every sensor error x G", "benchmark_closed_loop.py grade"),
    ("docs/closed_loop.md", "**The tracking gain**", "benchmark_closed_loop.py tune --samples 500"),
    ("docs/closed_loop.md", "**Results** (", "benchmark_closed_loop.py mpc --samples 100"),
]


def _paragraphs(doc: str) -> list[str]:
    return [" ".join(p.split()) for p in re.split(r"\n\s*\n", (ROOT / doc).read_text())]


def test_rerun_figures_name_their_command():
    """Every paragraph of the 6-DOF pages whose figures were re-run rather than read from a results
    file names the command (CLI or function) that produced them."""
    marked = [(doc, p) for doc in RERUN_PAGES for p in _paragraphs(doc) if "re-run for this page" in p]
    assert len(marked) >= 6, f"only {len(marked)} re-run paragraphs: the marks were edited away"
    for doc, p in marked:
        assert COMMAND.search(p), f"{doc}: a re-run paragraph names no command: {p[:120]!r}"


@pytest.mark.parametrize("doc,anchor,command", SCRIPT_TABLES, ids=[t[2] for t in SCRIPT_TABLES])
def test_script_tables_name_their_command(doc, anchor, command):
    """A benchmark table with no results file names the build_tools command of its figures."""
    hits = [p for p in _paragraphs(doc) if p.startswith(anchor)]
    assert len(hits) == 1, f"{doc}: {len(hits)} paragraphs open with {anchor!r}"
    assert command in hits[0], f"{doc}: the paragraph {anchor!r} does not name {command!r}"
