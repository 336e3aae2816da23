"""Cross-check of the parachute descent in a wind against RocketPy (issue 20a, item 5; docs/wind.md).

The same case for both: 36.65 kg under a canopy of C_D S = 20 m^2, released at rest at 2953 m
(RocketPy's Flight started from that state, the canopy open from the start), the same wind table
(u, v against height, linear between the rows, held beyond), the ISA for the air.  RocketPy's
canopy phase is a 3-DOF point mass with drag -1/2 rho C_D S |V_rel| V_rel; its added mass and the
Coriolis term are switched off (toolchain notes), so the two models are the same physics integrated
by two codes.  Differences that remain: gravity (RocketPy's WGS84 model against our universal
gravitation with the thesis' constants, ~0.1 %) and the two ISA implementations.
Targets: descent time within 2 %, drift within 5 % or 20 m.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from autorotation.physics.body import Stage
from autorotation.physics.wind import WindProfile
from autorotation.simulation.descent import Scenario
from autorotation.simulation.parachute_descent import simulate_parachute

rocketpy = pytest.importorskip("rocketpy", reason="rocketpy is not installed (pip install -e '.[test]')")

MASS_KG, CDS_M2, H0_M = 36.65, 20.0, 2953.0
ROWS = [(0.0, 0.0, 0.0), (500.0, 5.0, -0.5), (3000.0, 12.0, -3.0)]  # height m, wind_u, wind_v m/s


def rocketpy_descent(rows, mass_kg=MASS_KG, cds=CDS_M2, h0=H0_M):
    env = rocketpy.Environment(latitude=0, longitude=0, elevation=0)
    env.set_atmospheric_model(type="custom_atmosphere", wind_u=[[h, u] for h, u, _ in rows],
                              wind_v=[[h, v] for h, _, v in rows])
    env.earth_rotation_vector = [0, 0, 0]
    rocket = rocketpy.PointMassRocket(radius=0.0665, mass=mass_kg, center_of_mass_without_motor=0,
                                      power_off_drag=0.0, power_on_drag=0.0)
    chute = rocket.add_parachute("main", cd_s=cds, trigger=lambda p, h, y: True, sampling_rate=100, lag=0)
    chute.added_mass_coefficient = 0.0
    # start at t = -1 ms (a trigger firing at t = 0 merges the phases: toolchain notes)
    f = rocketpy.Flight(rocket, env, rail_length=1, max_time=3000, simulation_mode="3 DOF",
                        initial_solution=[-1e-3, 0, 0, h0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0])
    return f.t_final, f.x_impact, f.y_impact


DOC_ROWS = {"table": "| table (0, 0), (500 m: 5, -0.5), (3000 m: 12, -3) m/s |",
            "constant": "| constant 10 m/s from the west |"}


def doc_figures(row_id):
    """docs/wind.md's RocketPy row ``row_id``: ((t, x, y) RocketPy, (t, x, y) ours) as printed (strings)."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "wind.md").read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith(DOC_ROWS[row_id]))
    cells = [c.strip() for c in line.strip("|").split("|")][1:3]
    return [re.fullmatch(r"([-\d.]+) s, \(([-\d.]+), ([-\d.]+)\) m", c).groups() for c in cells]


def within_printed(printed: str, value: float) -> bool:
    """value rounds to the printed figure: within half a unit of its last digit."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(float(printed) - value) <= 0.5 * 10.0 ** -decimals + 1e-9


@pytest.mark.parametrize("rows", [ROWS, [(0.0, 10.0, 0.0), (3000.0, 10.0, 0.0)]], ids=["table", "constant"])
def test_parachute_descent_matches_rocketpy(rows, request):
    t_rp, x_rp, y_rp = rocketpy_descent(rows)
    sc = Scenario(h0_m=H0_M, t_deploy_s=0.0, atmosphere="isa", wind=WindProfile("table", table=rows),
                  stage=Stage())
    ours = simulate_parachute(CDS_M2, MASS_KG, sc)
    # docs/wind.md prints this run: every figure of its row rounds from these numbers
    printed_rp, printed_ours = doc_figures(request.node.callspec.id)
    for printed, value in zip(printed_rp + printed_ours, (t_rp, x_rp, y_rp, ours["touchdown_time_s"],
                                                          ours["landing_x_m"], ours["landing_y_m"])):
        assert within_printed(printed, value), (request.node.callspec.id, printed, value)
    assert ours["touchdown_time_s"] == pytest.approx(t_rp, rel=0.02)
    drift_rp = math.hypot(x_rp, y_rp)
    assert abs(ours["drift_m"] - drift_rp) <= max(0.05 * drift_rp, 20.0)
    # the same direction too: the landing points within the same tolerance
    assert math.hypot(ours["landing_x_m"] - x_rp, ours["landing_y_m"] - y_rp) <= max(0.05 * drift_rp, 20.0)

