"""The stowed phase of the 6-DOF descent as a free rigid body (simulation/six_dof_stowed.py)."""
import math

import numpy as np
import pytest

from autorotation.physics.rigid_body import quat_from_euler
from autorotation.physics.wind import WindProfile
from autorotation.simulation.scenario import Design, Scenario
from autorotation.simulation.six_dof import SixDofModel
from autorotation.simulation.six_dof_phases import deployment, tilt_deg
from autorotation.simulation.six_dof_stowed import (StowedPhase, moment_budget, needs_free_phase, stowed_core,
                                                     stowed_free_fall)

WIND = WindProfile("constant", 8.0, 270.0)   # from the west: blows towards +x (east)


@pytest.fixture(scope="module")
def model():
    return SixDofModel(Design(), Scenario(dof=6, wind=WIND))


def _state(m, v, tilt_rad=0.0, vx=0.0):
    """The stowed 14-state at 2000 m, descending at v, pitched by tilt_rad about body y (the hub
    towards +x, downwind: the base upwind)."""
    q = quat_from_euler(0.0, tilt_rad, 0.0)
    return [0.0, 0.0, 2000.0, vx, 0.0, -v, *q, 0.0, 0.0, 0.0, 0.0]


def test_upright_still_air_rates_equal_translation_only():
    """Identity: upright, still air, no rates: the free body's rates are the translation-only
    stowed fall's (dv/dt, the stage's axial drag only) to 1e-12, with no lateral force or moment;
    and the descent keeps the translation-only phase there (needs_free_phase False)."""
    sc = Scenario(dof=6).validate()
    m = SixDofModel(Design(), sc)
    s = _state(m, 25.0)
    rho, mu, g, wh, wm = m.environment(np.array(s))
    xdot = [float(v) for v in stowed_core(m, s, rho, g, wh, wm, drag_area_m2=0.0)]
    h_base = float(m.base_height(np.array(s)))
    dh, dv, dom = m.axial.rates(h_base, 25.0, 0.0, Design().theta_rad, False)
    assert xdot[5] == pytest.approx(-dv, rel=1e-12)
    assert max(abs(v) for v in xdot[3:5] + xdot[10:14]) < 1e-12
    assert not needs_free_phase(sc, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert needs_free_phase(Scenario(dof=6, wind=WIND).validate(), (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_aligned_with_relative_wind_no_moment_and_neutral_drag_area(model):
    """Closed forms.  Aligned with the relative wind (tilt atan(w/V), the base upwind) the body
    has no lateral air and no angular acceleration (< 1e-9 rad/s^2).  0.02 deg off it the pitching
    moment is the slender-body normal force at the base (1/2 C_N_alpha rho A V^2 alpha at
    -z_cg) against the folded rotor's side force at the hub (1/2 rho (C_D A) V^2 alpha at
    +z_hub); cross-flow drag is second order in the angle (at 0.5 deg it moved the sign change by more than 2 %): the moment changes sign at the neutral drag area
    C_N_alpha A z_cg / z_hub (0.079 m^2 for table 1) within 2 %."""
    m, V, w = model, 30.0, 8.0
    trim = math.atan2(w, V)   # the relative air (w, 0, V) up the axis of a stage tilted by trim about y
    s = _state(m, V, trim)
    rho, mu, g, wh, wm = m.environment(np.array(s))
    xdot = [float(v) for v in stowed_core(m, s, rho, g, wh, wm, 0.0)]
    assert abs(float(tilt_deg(*s[6:10])) - math.degrees(trim)) < 1e-9
    assert max(abs(v) for v in xdot[10:13]) < 1e-9
    A = math.pi * m.stage.diameter_m ** 2 / 4
    neutral = m.stage_cn_alpha * A * m.mass.cg_above_base_m / m.mass.hub_above_cg_m
    assert neutral == pytest.approx(0.0794, abs=5e-4)
    off = _state(m, V, trim + math.radians(0.02))   # the axis 0.02 deg further than the relative air
    q_dot = lambda area: float(stowed_core(m, off, rho, g, wh, wm, area)[11])
    assert q_dot(0.0) > 0.0                 # overturning: the tilt grows (base first is unstable)
    assert q_dot(1.02 * neutral) < 0.0 < q_dot(0.98 * neutral)


def test_stowed_stage_in_cross_wind(model):
    """In 8 m/s from 270 deg, from upright at rest, the stowed table-1 stage (no folded-rotor drag)
    overturns before the deployment (3.09 s: tilt > 90 deg, the base driven downwind); with the
    folded rotor's drag area at 5x neutral it weathervanes instead, a lightly damped oscillation
    about the relative wind (whose angle falls from 90 deg at rest to 12.6 deg at deployment): its
    tilt there is within 10 deg of atan(|w - v_x| / v) (measured 21.4 against 12.6 deg)."""
    sc = Scenario(dof=6, wind=WIND).validate()
    segs, t, landed, n, axial, s, diverged = deployment(Design(), sc, model, 1e-6, max_tilt_deg=15.0)
    assert segs[0][0] == "s" and t == pytest.approx(3.09)
    assert float(tilt_deg(*s[6:10])) > 90.0 and "at the deployment" in diverged
    sol, landed, rhs = stowed_free_fall(model, sc, 1e-6, drag_area_m2=0.4)
    e = sol.y[:, -1]
    closed = math.degrees(math.atan2(8.0 - e[3], -e[5]))
    assert float(tilt_deg(*e[6:10])) == pytest.approx(closed, abs=10.0) and float(tilt_deg(*e[6:10])) < 30.0
    with pytest.raises(ValueError, match="stowed attitude"):
        StowedPhase("tumbling")


@pytest.mark.parametrize("args, msg", [(["--dof", "6", "--max-tilt", "95"], "--max-tilt 95"),
                                       (["--dof", "6", "--folded-drag-area", "-1"], "--folded-drag-area -1"),
                                       (["--stowed", "upright"], "--stowed needs --dof 6")])
def test_cli_attitude_options_refused_in_one_line(capsys, args, msg):
    from autorotation.cli import main

    with pytest.raises(SystemExit) as e:
        main(["descent", *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and msg in err[0]
