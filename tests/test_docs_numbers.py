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
(tests/test_wind_rocketpy.py).  Not mapped yet: the benchmark tables (docs/speed.md, fmi_benchmarks.md,
the cost tables of inflow.md and wind.md: measurements of one run on a shared machine, dated
beside them) and the prose of docs/stability.md, gusts.md, structure.md, closed_loop.md and
oblique.md, whose figures come from their build_tools scripts rather than from docs/results.
"""
from __future__ import annotations

import json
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
    Claim("docs/highlights.md", r"finds N_b 7, R ([\d.]+) m, c ([\d.]+) m,\s+theta (-[\d.]+) deg at [\d.]+ m/s "
          r"\(([\d.]+) m/s worst case",
          lambda: (number("ga_optimisation", "structural-mass GA optimum R [m]"),
                   number("ga_optimisation", "structural-mass GA optimum c [m]"),
                   number("ga_optimisation", "structural-mass GA optimum theta [deg]"),
                   number("ga_optimisation", "structural-mass GA optimum: objective J")), "structural GA optimum"),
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
                  "the studies (docs/studies.md) use these numbers", "17.9 m/s at 12 m/s", "246.6 s"):
        hits = [p.name for p, t in pages.items() if wrong in " ".join(t.split())]
        assert not hits, f"{wrong!r} is still quoted in {hits}"
